"""The module graph of every crate of the workspace, and its cycles.

A crate's modules form a tree (`mod name;` and inline `mod name { … }`). At each node of the
tree its child modules, each taken with everything beneath it, are compared: child `a` depends
on its sibling `b` when code anywhere under `a` names an item anywhere under `b`. The check is
that this graph among siblings has no cycle, at every node of the tree (so at the crate's top,
`fe` ↔ `modal` is a cycle however deep the two paths start; a child naming its parent's items
through `super::` is not, the parent holding the child).

What counts as naming an item: every path of a `use` declaration (groups, globs and renames
expanded) and every path written in code that starts at `crate`, `$crate`, `super`, `self`, a
child module or a module brought in by `use`. A path is followed segment by segment through the
modules, and through `use` declarations where a segment is an item imported into a module (a
re-export such as `pub use master::Master` in lib.rs sends `crate::Master` to `master`).
Comments, doc comments and string literals are not code. Paths into other crates are not
followed.

Run as a script it prints each crate's cycles (none: nothing) and exits 1 if there is one.
"""

from __future__ import annotations

import bisect
import dataclasses
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


@dataclasses.dataclass
class Module:
    """One module: its path from the crate root (`()` for the root), where its code is, its
    children, and the names its `use` declarations bring in (name → full path, glob paths)."""

    path: tuple[str, ...]
    file: pathlib.Path
    children: dict[str, "Module"] = dataclasses.field(default_factory=dict)
    imports: dict[str, tuple[str, ...]] = dataclasses.field(default_factory=dict)
    globs: list[tuple[str, ...]] = dataclasses.field(default_factory=list)
    #: (line, path as written, starting module) of every path this module's own code names.
    references: list[tuple[int, tuple[str, ...]]] = dataclasses.field(default_factory=list)
    #: A `#[cfg(test)]` module: nothing imports it, so it is a leaf of its own, not part of its
    #: parent (a module test that compares two modules makes no cycle of them).
    test: bool = False


_LEXEME = re.compile(
    r"//[^\n]*"
    r"|/\*"
    r'|(?<![\w])b?r(?P<hashes>#*)"'
    r'|(?<![\w])b?"(?:\\.|[^"\\])*"'
    r"|'(?:\\u\{[0-9a-fA-F]+\}|\\x[0-9a-fA-F]{2}|\\.|[^\\'\n])'",
    re.S,
)


def strip(text: str) -> str:
    """The text with comments, string and character literals blanked (newlines kept, so line
    numbers and offsets stay), lifetimes kept."""
    out = []
    i, n = 0, len(text)

    def blank(s: str) -> str:
        return re.sub(r"[^\n]", " ", s)

    while True:
        m = _LEXEME.search(text, i)
        if not m:
            out.append(text[i:])
            break
        out.append(text[i : m.start()])
        if m.group(0) == "/*":
            depth, j = 1, m.end()
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
        elif m.group("hashes") is not None:
            close = '"' + m.group("hashes")
            j = text.find(close, m.end())
            j = n if j < 0 else j + len(close)
        else:
            j = m.end()
        out.append(blank(text[m.start() : j]))
        i = j
    return "".join(out)


def cfg_test(before: str) -> bool:
    """Whether the item that follows `before` carries `#[cfg(test)]` among its attributes."""
    attrs = re.search(r"((?:#\[[^\]]*\]\s*)*)(?:pub(?:\([^)]*\))?\s*)?$", before)
    return bool(attrs and re.search(r"#\[cfg\(test\)\]", attrs.group(1)))


def parse_use_tree(s: str, prefix: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], str | None]]:
    """Expands a use tree (the text between `use` and `;`) into (path, name bound) pairs; a
    glob's name is `*`, `self` in a group binds the group's prefix."""
    s = s.strip()
    items: list[tuple[tuple[str, ...], str | None]] = []
    # Split the top level of a `{a, b::{c, d}}` group.
    if s.startswith("{"):
        depth, start = 0, 1
        for k, ch in enumerate(s):
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
                if depth == 0:
                    part = s[start:k]
                    if part.strip():
                        items += parse_use_tree(part, prefix)
            elif ch == "," and depth == 1:
                items += parse_use_tree(s[start:k], prefix)
                start = k + 1
        return items
    if not s:
        return items
    segments = []
    rest = s
    while True:
        m = re.match(r"\s*(\$?" + IDENT + r"|\*)\s*", rest)
        if not m:
            if rest.strip().startswith("{"):
                return parse_use_tree(rest.strip(), prefix + tuple(segments))
            return items
        segments.append(m.group(1))
        rest = rest[m.end() :]
        if rest.startswith("::"):
            rest = rest[2:]
            if rest.strip().startswith("{"):
                return parse_use_tree(rest.strip(), prefix + tuple(segments))
            continue
        break
    alias = None
    if m2 := re.match(r"as\s+(" + IDENT + r")", rest.strip()):
        alias = m2.group(1)
    path = prefix + tuple(segments)
    if path and path[-1] == "self":
        path = path[:-1]
        name = alias or (path[-1] if path else None)
    elif path and path[-1] == "*":
        path, name = path[:-1], "*"
    else:
        name = alias or path[-1]
    return [(path, name)]


class Crate:
    """The module tree of one crate (one root file) and the references of its modules."""

    def __init__(self, name: str, root: pathlib.Path):
        self.name = name
        self.root = self._load(root, (), root.parent, is_dir_owner=True)

    def _load(self, file: pathlib.Path, path: tuple[str, ...], directory: pathlib.Path, is_dir_owner: bool) -> Module:
        module = Module(path, file)
        raw = file.read_text()
        text = strip(raw)
        # The directory a file module's children live in: `a.rs` → `a/`, `a/mod.rs` or the
        # crate root → its own directory.
        child_dir = directory if is_dir_owner else directory / file.stem
        self._scan(raw, text, module, child_dir, file)
        return module

    def _scan(self, raw: str, text: str, top: Module, child_dir: pathlib.Path, file: pathlib.Path) -> None:
        """Walks the text once, keeping a stack of inline modules by brace depth."""
        stack: list[tuple[Module, int, pathlib.Path]] = [(top, 0, child_dir)]
        depth = 0
        i, n = 0, len(text)
        token = re.compile(
            r"(?P<mod>\bmod\s+(?P<mname>" + IDENT + r")\s*(?P<mend>[;{]))"
            r"|(?P<use>\buse\s+(?P<tree>[^;]*);)"
            r"|(?P<path>(?<![\w$:])(?:\$crate|" + IDENT + r")(?:\s*::\s*(?:" + IDENT + r"))+)"
            r"|(?P<open>\{)|(?P<close>\})"
        )
        newlines = [k for k, ch in enumerate(text) if ch == "\n"]
        for m in token.finditer(text):
            module, _, cdir = stack[-1]
            line = bisect.bisect_left(newlines, m.start()) + 1
            if m.group("mod"):
                name = m.group("mname")
                if m.group("mend") == ";":
                    attr = re.search(r'#\[path\s*=\s*"([^"]*)"\]\s*(pub(\([^)]*\))?\s*)?$', raw[: m.start()])
                    if attr:
                        # Outside an inline module, relative to the file's own directory.
                        child_file = (file.parent if len(stack) == 1 else cdir) / attr.group(1)
                    elif (cdir / f"{name}.rs").exists():
                        child_file = cdir / f"{name}.rs"
                    else:
                        child_file = cdir / name / "mod.rs"
                    child = self._load(child_file, module.path + (name,), child_file.parent, child_file.name == "mod.rs")
                    if module.test or cfg_test(text[: m.start()]):
                        for c in Crate._subtree(child):
                            c.test = True
                    module.children[name] = child
                else:
                    depth += 1
                    child = Module(module.path + (name,), file)
                    child.test = module.test or cfg_test(text[: m.start()])
                    module.children[name] = child
                    stack.append((child, depth, cdir / name))
            elif m.group("use"):
                for path, name in parse_use_tree(m.group("tree")):
                    if not path:
                        continue
                    if name == "*":
                        module.globs.append(path)
                    elif name is not None and name != "_":
                        module.imports[name] = path
                    module.references.append((line, path))
            elif m.group("path"):
                segments = tuple(s.strip() for s in m.group("path").split("::"))
                module.references.append((line, segments))
            elif m.group("open"):
                depth += 1
            elif m.group("close"):
                if len(stack) > 1 and stack[-1][1] == depth:
                    stack.pop()
                depth -= 1

    @staticmethod
    def _subtree(module: Module):
        todo = [module]
        while todo:
            m = todo.pop()
            yield m
            todo.extend(m.children.values())

    def modules(self):
        todo = [self.root]
        while todo:
            m = todo.pop()
            yield m
            todo.extend(m.children.values())

    def module(self, path: tuple[str, ...]) -> Module | None:
        m = self.root
        for seg in path:
            m = m.children.get(seg)
            if m is None:
                return None
        return m

    def resolve(self, start: Module, segments: tuple[str, ...], seen: frozenset = frozenset()) -> Module | None:
        """The module the item a path names lives in (starting at `start`), or None for a path
        outside the crate."""
        key = (start.path, segments)
        if key in seen:
            return None
        seen = seen | {key}
        first, rest = segments[0], segments[1:]
        if first in ("crate", "$crate"):
            here = self.root
        elif first == "super":
            here = self.module(start.path[:-1])
        elif first == "self":
            here = start
        elif first in start.children:
            here, rest = start.children[first], rest
        elif first in start.imports:
            return self.resolve(start, start.imports[first] + rest, seen)
        else:
            return None
        if here is None:
            return None
        for k, seg in enumerate(rest):
            if seg == "super":
                here = self.module(here.path[:-1])
                if here is None:
                    return None
            elif seg == "self":
                continue
            elif seg in here.children:
                here = here.children[seg]
            elif seg in here.imports:
                return self.resolve(here, here.imports[seg] + rest[k + 1 :], seen)
            else:
                for glob in here.globs:
                    target = self.resolve(here, glob + (seg,), seen)
                    if target is not None and target is not here:
                        return target
                return here
        return here

    def sibling_edges(self):
        """Every dependency between siblings: (parent path, from child, to child) → the
        (file, line, path) that makes it."""
        edges: dict[tuple[tuple[str, ...], str, str], tuple[pathlib.Path, int, str]] = {}
        for module in self.modules():
            if module.test:
                continue
            for line, segments in module.references:
                target = self.resolve(module, segments)
                if target is None:
                    continue
                a, b = module.path, target.path
                k = 0
                while k < len(a) and k < len(b) and a[k] == b[k]:
                    k += 1
                if k == len(a) or k == len(b):
                    continue  # one holds the other
                edges.setdefault((a[:k], a[k], b[k]), (module.file, line, "::".join(segments)))
        return edges

    def cycles(self) -> list[str]:
        """Each cycle among siblings, written as `parent: a → b → a` with the reference that
        makes each step."""
        edges = self.sibling_edges()
        graphs: dict[tuple[str, ...], dict[str, set[str]]] = {}
        for parent, a, b in edges:
            graphs.setdefault(parent, {}).setdefault(a, set()).add(b)
        found = []
        for parent, graph in sorted(graphs.items()):
            for component in strongly_connected(graph):
                if len(component) < 2:
                    continue
                cycle = one_cycle(graph, component)
                where = "; ".join(
                    f"{x} → {y} ({rel(edges[(parent, x, y)][0])}:{edges[(parent, x, y)][1]} "
                    f"`{edges[(parent, x, y)][2]}`)"
                    for x, y in zip(cycle, cycle[1:])
                )
                found.append(
                    f"{self.name}::{'::'.join(parent) or '(root)'}: {' → '.join(cycle)}: {where}"
                    + (f" (all of {', '.join(component)} reach each other)" if len(component) > 2 else "")
                )
        return found


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            out.append(sorted(comp))

    for v in sorted(set(graph) | {w for ws in graph.values() for w in ws}):
        if v not in index:
            visit(v)
    return out


def one_cycle(graph: dict[str, set[str]], component: list[str]) -> list[str]:
    """A shortest cycle through the component's first node, first node repeated at the end."""
    start, members = component[0], set(component)
    previous = {start: None}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph.get(v, ())):
                if w == start:
                    path = [v]
                    while previous[path[-1]] is not None:
                        path.append(previous[path[-1]])
                    return path[::-1] + [start]
                if w in members and w not in previous:
                    previous[w] = v
                    nxt.append(w)
        frontier = nxt
    return component + [component[0]]


def rel(path: pathlib.Path) -> str:
    try:
        return str(path.relative_to(ROOT))
    except ValueError:
        return str(path)


def crate_roots(package: pathlib.Path) -> list[pathlib.Path]:
    """The root files of a package's targets: its library and binaries, its integration tests,
    examples and benches."""
    manifest = (package / "Cargo.toml").read_text()
    roots = [package / p for p in re.findall(r'^\s*path\s*=\s*"([^"]+\.rs)"', manifest, re.M)]
    for default in ("src/lib.rs", "src/main.rs"):
        if (package / default).exists():
            roots.append(package / default)
    for folder in ("src/bin", "tests", "examples", "benches"):
        roots += sorted((package / folder).glob("*.rs"))
    return sorted(set(r.resolve() for r in roots))


def workspace_packages(root: pathlib.Path = ROOT) -> list[pathlib.Path]:
    manifest = (root / "Cargo.toml").read_text()
    members = re.search(r"^members\s*=\s*\[(.*?)\]", manifest, re.S | re.M)
    assert members, "the workspace's Cargo.toml lists no members"
    return [root / m for m in re.findall(r'"([^"]+)"', members.group(1))]


def workspace_cycles(root: pathlib.Path = ROOT) -> tuple[list[str], int]:
    """Every cycle in every target of every workspace package, and the number of targets
    checked."""
    found, count = [], 0
    for package in workspace_packages(root):
        for file in crate_roots(package):
            crate = Crate(f"{rel(package)}:{file.relative_to(package.resolve())}", file)
            found += crate.cycles()
            count += 1
    return found, count


if __name__ == "__main__":
    cycles, targets = workspace_cycles()
    print("\n".join(cycles) or f"no module cycle in {targets} targets")
    sys.exit(1 if cycles else 0)
