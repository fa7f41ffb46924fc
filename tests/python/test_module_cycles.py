"""No crate of the workspace has a module import cycle (`module_cycles.py` says what counts),
and the check finds a cycle when there is one: toy crates with a cycle through a re-export, one
inside a nested module and one between two subtrees, and one without a cycle whose parent and
child name each other, whose module test uses a module that uses it, and whose comments and
strings name the other module."""

import pathlib

import module_cycles


def write(root: pathlib.Path, files: dict[str, str]) -> pathlib.Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


def cycles_of(root: pathlib.Path, files: dict[str, str]) -> list[str]:
    write(root, files)
    return module_cycles.Crate("toy", root / "src" / "lib.rs").cycles()


def test_no_module_cycle_in_the_workspace():
    cycles, targets = module_cycles.workspace_cycles()
    print(f"{targets} targets of {len(module_cycles.workspace_packages())} packages checked")
    assert targets > len(module_cycles.workspace_packages())
    assert not cycles, "module import cycles:\n" + "\n".join(cycles)


def test_a_cycle_through_a_re_export_is_found(tmp_path):
    cycles = cycles_of(
        tmp_path,
        {
            "src/lib.rs": "mod a;\nmod b;\npub use b::Thing;\n",
            "src/a.rs": "use crate::Thing;\npub fn f() -> Thing { Thing }\n",
            # A path written in code, inside a function body, back to `a`.
            "src/b.rs": "pub struct Thing;\nfn g() { let _ = super::a::f(); }\n",
        },
    )
    assert len(cycles) == 1, cycles
    assert "toy::(root): a → b → a" in cycles[0]
    assert "src/a.rs:1 `crate::Thing`" in cycles[0] and "src/b.rs:2 `super::a::f`" in cycles[0]


def test_a_cycle_inside_a_nested_module_and_between_subtrees_is_found(tmp_path):
    cycles = cycles_of(
        tmp_path,
        {
            "src/lib.rs": "pub mod outer;\nmod p;\nmod r;\n",
            # x ↔ y inside outer, through a group and a rename.
            "src/outer/mod.rs": "mod x;\nmod y;\n",
            "src/outer/x.rs": "use super::{y::{self as why}};\npub struct U;\nfn f(_: why::T) {}\n",
            "src/outer/y.rs": "pub struct T;\nfn f(_: crate::outer::x::U) {}\n",
            # p (through its child q) ↔ r (through an inline module).
            "src/p.rs": "mod q;\n",
            "src/p/q.rs": "pub struct S;\nfn f(_: crate::r::R) {}\n",
            "src/r.rs": "pub struct R;\nmod inner {\n    use crate::p::q::S;\n}\n",
        },
    )
    assert len(cycles) == 2, cycles
    assert any("toy::outer: x → y → x" in c for c in cycles), cycles
    assert any("toy::(root): p → r → p" in c for c in cycles), cycles


def test_a_crate_without_a_cycle_passes(tmp_path):
    cycles = cycles_of(
        tmp_path,
        {
            "src/lib.rs": "pub mod low;\npub mod high;\npub struct Root;\n",
            # The parent uses its child and the child its parent: the parent holds the child.
            "src/low/mod.rs": "mod part;\npub use part::Part;\npub struct Whole(pub Part);\n",
            "src/low/part.rs": (
                "use super::Whole;\npub struct Part;\nimpl Part { fn w(self) -> Whole { Whole(self) } }\n"
                # Another crate's module of the same name is not ours.
                "fn f(_: other_crate::high::Thing) {}\n"
            ),
            "src/high.rs": (
                "use crate::low::{Part, Whole};\nuse crate::Root;\n"
                "// crate::high is named from low only in its comments and strings\n"
                'const S: &str = "crate::high::X";\n'
            ),
        },
    )
    assert cycles == []
    # A module test of `low` uses `high`, which uses `low`: nothing imports a test.
    more = cycles_of(
        tmp_path,
        {
            "src/low/mod.rs": (
                "mod part;\npub use part::Part;\npub struct Whole(pub Part);\n"
                "/// Says crate::high::X in a doc comment.\n"
                "#[cfg(test)]\nmod tests {\n    use crate::high;\n    #[test]\n    fn t() {}\n}\n"
            ),
        },
    )
    assert more == []


def test_the_workspace_driver_finds_a_toy_workspace_cycle(tmp_path):
    write(
        tmp_path,
        {
            "Cargo.toml": '[workspace]\nmembers = [\n    ".",\n    "inner",\n]\n[package]\nname = "toy"\n',
            "src/lib.rs": "mod a;\n",
            "src/a.rs": "",
            "inner/Cargo.toml": '[package]\nname = "inner"\n',
            "inner/src/main.rs": "mod a;\nmod b;\n",
            "inner/src/a.rs": "use crate::b::B;\npub struct A;\n",
            "inner/src/b.rs": "use crate::a::A;\npub struct B;\n",
        },
    )
    cycles, targets = module_cycles.workspace_cycles(tmp_path)
    assert targets == 2
    assert len(cycles) == 1 and "main.rs::(root): a → b → a" in cycles[0], cycles
