//! Every document the repository refers to is in the repository.
//!
//! Scans the source, test, build and documentation files (`*.rs`, `*.md`, `*.py`, `*.toml`,
//! `*.sh`, `*.ssd`, `*.c`, `.ci/run`; not `target/`, `out/`, `.venv/` or other hidden or
//! generated folders) for two kinds of reference and fails, naming file, line and reference, on
//! any that does not resolve:
//!
//! - a name ending in `.md` (`docs/model.md`, `README.md`): it must be a file relative to the
//!   referring file's folder, to the repository root or to `docs/`. A code expression such as
//!   `self.md` and a URL are not file names and are skipped.
//! - in Markdown files, a relative link `[text](path#anchor)`: the path relative to the file
//!   (Markdown's rule), and the anchor, when the target is a Markdown file, one of its headings
//!   (GitHub's slugs: lower case, punctuation dropped, spaces to hyphens).
//!
//! and, in the Markdown files other than the change log (which names files as they were), for
//! three kinds of code name, inside inline code spans and fenced code blocks:
//!
//! - a path under one of the repository's top-level folders (`src/fe/mod.rs`,
//!   `tests/python/test_ssp.py`, `examples/default.ssd`): it must exist. Patterns (`*`, `{a,b}`,
//!   `<name>`, `…`) are skipped.
//! - a bare file name of source, test or example kind (`passage.rs`, `test_ssp.py`,
//!   `roll.ssd`): some file of the repository must have that name.
//! - a test, function or key named in code: a name such as `the_static_state_is_gravity_alone`
//!   (letters, digits and at least two underscores) must occur as a word in the code, and the
//!   test target after `--test` must be a test file of some crate.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Folders of build products and run results, not of the repository's content.
const SKIP_DIRS: [&str; 4] = ["target", "out", "build", "__pycache__"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scanned(path: &Path) -> bool {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    matches!(ext, "rs" | "md" | "py" | "toml" | "sh" | "ssd" | "c")
        || (name == "run" && path.parent().and_then(|p| p.file_name()) == Some(".ci".as_ref()))
}

fn walk(dir: &Path, files: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().to_string();
        if path.is_dir() {
            let hidden = name.starts_with('.') && name != ".ci";
            let generated = SKIP_DIRS.contains(&name.as_str()) || name.ends_with(".egg-info");
            if !hidden && !generated {
                walk(&path, files);
            }
        } else if scanned(&path) {
            files.push(path);
        }
    }
}

/// The `.md` names on one line: maximal runs of path characters ending in `.md` and not going
/// on as an identifier, a call or a longer name.
fn md_names(line: &str) -> Vec<&str> {
    let path_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/' | '-');
    let mut names = Vec::new();
    let bytes: Vec<(usize, char)> = line.char_indices().collect();
    let mut i = 0;
    while i < bytes.len() {
        if !path_char(bytes[i].1) {
            i += 1;
            continue;
        }
        let start = bytes[i].0;
        let mut j = i;
        while j < bytes.len() && path_char(bytes[j].1) {
            j += 1;
        }
        let end = if j < bytes.len() {
            bytes[j].0
        } else {
            line.len()
        };
        let token = line[start..end].trim_end_matches('.');
        let next = line[start + token.len()..].chars().next();
        let goes_on = next.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == '(');
        if token.ends_with(".md")
            && token.len() > 3
            && !names.contains(&token)
            && !goes_on
            && !token.starts_with("self.")
            && !token.starts_with("//")
            && !token.ends_with("/.md")
        {
            names.push(token);
        }
        i = j;
    }
    names
}

/// The relative link targets of one Markdown line: `](target)` with no URL scheme.
fn md_links(line: &str) -> Vec<&str> {
    let mut links = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let Some(end) = rest.find(')') else { break };
        let target = rest[..end].split_whitespace().next().unwrap_or("");
        if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
            links.push(target);
        }
        rest = &rest[end..];
    }
    links
}

/// GitHub's anchor of a heading: lower case, only letters, digits, `-`, `_` and spaces kept,
/// spaces to hyphens.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown file's headings (outside fenced code), duplicates numbered.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced || !line.starts_with('#') {
            continue;
        }
        let base = slug(line.trim_start_matches('#'));
        let mut s = base.clone();
        let mut n = 0;
        while out.contains(&s) {
            n += 1;
            s = format!("{base}-{n}");
        }
        out.insert(s);
    }
    out
}

/// A name resolves relative to the referring file's folder, to the repository root, or to
/// `docs/` (whose pages name each other by file name, also in the code that generates one).
fn resolves(file: &Path, name: &str) -> bool {
    let name = name.trim_start_matches("./");
    let dir = file.parent().unwrap_or(Path::new("."));
    [dir.to_path_buf(), root(), root().join("docs")]
        .iter()
        .any(|d| d.join(name).exists())
}

/// The repository's top-level folders whose paths the documents name.
const TOP_DIRS: [&str; 8] = [
    "src/",
    "tests/",
    "fmu-build/",
    "examples/",
    "docs/",
    "python/",
    "modelDescription/",
    ".ci/",
];

/// The code spans of a Markdown text, with their line numbers: the inline spans of every line
/// outside fences, and every line of a fenced block whole.
fn code_spans(text: &str) -> Vec<(usize, &str)> {
    let mut spans = Vec::new();
    let mut fenced = false;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            spans.push((n + 1, line));
            continue;
        }
        let mut parts = line.split('`');
        parts.next();
        while let (Some(code), Some(_)) = (parts.next(), parts.next()) {
            spans.push((n + 1, code));
        }
    }
    spans
}

/// What a code span names: paths, bare file names, identifiers and `--test` targets, each
/// stripped of the punctuation around it.
#[derive(Debug, PartialEq)]
enum CodeName<'a> {
    Path(&'a str),
    File(&'a str),
    Ident(&'a str),
    TestTarget(&'a str),
}

fn code_names(span: &str) -> Vec<CodeName<'_>> {
    let mut out = Vec::new();
    let mut after_test = false;
    for raw in span.split(|c: char| {
        c.is_whitespace() || matches!(c, ',' | ';' | '(' | ')' | '"' | '\'' | '=' | '[' | ']')
    }) {
        let token = raw.trim_matches(|c: char| matches!(c, ':' | '.' | '`'));
        if token.is_empty() {
            continue;
        }
        if after_test {
            after_test = false;
            if token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                out.push(CodeName::TestTarget(token));
                continue;
            }
        }
        if token == "--test" {
            after_test = true;
            continue;
        }
        // A placeholder in capitals (`SYSTEM.ssd`, `NAME_phase_deg`) names no file or word.
        let placeholder = token
            .split(['.', '_'])
            .next()
            .is_some_and(|w| w.len() > 1 && w.chars().all(|c| c.is_ascii_uppercase()));
        let pattern = placeholder || token.contains(['*', '{', '}', '<', '>', '…', '$', '#', '%']);
        if pattern {
            continue;
        }
        if TOP_DIRS.iter().any(|d| token.starts_with(d)) {
            // `path:line` and `path::item` name the path.
            let path = token.split("::").next().unwrap_or(token);
            let path = path.split(':').next().unwrap_or(path);
            out.push(CodeName::Path(path));
        } else if !token.contains('/') {
            let ext = token.rsplit_once('.').map(|(_, e)| e);
            if matches!(ext, Some("rs" | "py" | "ssd" | "sh"))
                && token
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_alphanumeric())
            {
                out.push(CodeName::File(token));
            } else if token.matches('_').count() >= 2
                && token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && token
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_alphabetic())
            {
                out.push(CodeName::Ident(token));
            }
        }
    }
    out
}

/// Every file name of the repository, and every word of its code files (`.rs`, `.py`, `.toml`,
/// `.ssd`, `.sh`), for the code names the documents mention.
fn code_index(files: &[PathBuf]) -> (BTreeSet<String>, BTreeSet<String>) {
    let mut names = BTreeSet::new();
    let mut words = BTreeSet::new();
    for file in files {
        if let Some(name) = file.file_name().and_then(|n| n.to_str()) {
            names.insert(name.to_owned());
        }
        let code = file.extension().is_some_and(|e| e != "md");
        if !code {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(file) else {
            continue;
        };
        for word in text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            if word.contains('_') {
                words.insert(word.to_owned());
            }
        }
    }
    (names, words)
}

/// The test targets of every crate: the file stems under each crate's `tests/`.
fn test_targets(files: &[PathBuf]) -> BTreeSet<String> {
    files
        .iter()
        .filter(|f| {
            f.extension().is_some_and(|e| e == "rs")
                && f.parent()
                    .and_then(|p| p.file_name())
                    .is_some_and(|n| n == "tests")
        })
        .filter_map(|f| f.file_stem().and_then(|s| s.to_str()).map(str::to_owned))
        .collect()
}

/// The scanned files of the repository, sorted; fails if there are too few to mean anything.
fn repository_files() -> Vec<PathBuf> {
    let root = root();
    let mut files = Vec::new();
    walk(&root, &mut files);
    files.sort();
    assert!(
        files.len() > 50,
        "only {} files found under {}",
        files.len(),
        root.display()
    );
    files
}

/// Every code name of the documents that names nothing in the repository, as
/// `file:line: name`.
fn dangling_code_names() -> Vec<String> {
    let root = root();
    let files = repository_files();
    let (names, words) = code_index(&files);
    let targets = test_targets(&files);
    let mut bad = Vec::new();
    for file in &files {
        let markdown = file.extension().is_some_and(|e| e == "md");
        let history = file.file_name().is_some_and(|n| n == "CHANGELOG.md");
        if !markdown || history {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(file) else {
            continue;
        };
        let shown = file
            .strip_prefix(&root)
            .unwrap_or(file)
            .display()
            .to_string();
        for (line, span) in code_spans(&text) {
            for name in code_names(span) {
                let found = match name {
                    CodeName::Path(p) => root.join(p).exists(),
                    CodeName::File(f) => names.contains(f),
                    CodeName::Ident(i) => words.contains(i),
                    CodeName::TestTarget(t) => targets.contains(t),
                };
                if !found {
                    bad.push(format!("{shown}:{line}: {name:?}"));
                }
            }
        }
    }
    bad
}

/// Every dangling reference of the repository, as `file:line: reference`.
fn dangling() -> Vec<String> {
    let root = root();
    let files = repository_files();
    let mut bad = Vec::new();
    for file in &files {
        let Ok(text) = std::fs::read_to_string(file) else {
            continue;
        };
        let shown = file
            .strip_prefix(&root)
            .unwrap_or(file)
            .display()
            .to_string();
        let markdown = file.extension().is_some_and(|e| e == "md");
        for (n, line) in text.lines().enumerate() {
            for name in md_names(line) {
                if !resolves(file, name) {
                    bad.push(format!("{shown}:{}: {name}", n + 1));
                }
            }
            if !markdown {
                continue;
            }
            for link in md_links(line) {
                let (path, anchor) = link.split_once('#').unwrap_or((link, ""));
                let target = if path.is_empty() {
                    file.clone()
                } else {
                    file.parent().unwrap_or(&root).join(path)
                };
                if !target.exists() {
                    bad.push(format!("{shown}:{}: link {link}", n + 1));
                } else if !anchor.is_empty() && target.extension().is_some_and(|e| e == "md") {
                    let text = std::fs::read_to_string(&target).unwrap_or_default();
                    if !anchors(&text).contains(anchor) {
                        bad.push(format!("{shown}:{}: anchor {link}", n + 1));
                    }
                }
            }
        }
    }
    bad
}

#[test]
fn every_referenced_document_exists() {
    let bad = dangling();
    assert!(
        bad.is_empty(),
        "references to files that are not in the repository:\n  {}",
        bad.join("\n  ")
    );
}

#[test]
fn every_file_test_and_name_the_documents_mention_exists() {
    let bad = dangling_code_names();
    assert!(
        bad.is_empty(),
        "code names in the documents that name nothing in the repository:\n  {}",
        bad.join("\n  ")
    );
}

/// The code-name scanner sorts what a span names, so that a clean scan means something.
#[test]
fn the_code_name_scanner_finds_names() {
    use CodeName::*;
    assert_eq!(
        code_names("cargo test --release -p slabtrack --test closed_forms -- --nocapture"),
        [TestTarget("closed_forms")]
    );
    assert_eq!(
        code_names("tests/python/test_ssp.py, `test_examples.py`; src/fe/mod.rs:120"),
        [
            Path("tests/python/test_ssp.py"),
            File("test_examples.py"),
            Path("src/fe/mod.rs")
        ]
    );
    assert_eq!(
        code_names("the_static_state_is_gravity_alone rail.theory fmu-build/fmus/*/src"),
        [Ident("the_static_state_is_gravity_alone")]
    );
    assert!(code_names("SYSTEM.ssd NAME_mag_m_per_N").is_empty());
    let spans = code_spans("a `x` b `y z`\n```sh\nrun it\n```\nc");
    assert_eq!(spans, [(1, "x"), (1, "y z"), (3, "run it")]);
    let files = [root().join("tests/docs_links.rs")];
    let (names, words) = code_index(&files);
    assert!(names.contains("docs_links.rs"));
    assert!(words.contains("the_code_name_scanner_finds_names"));
    assert!(!words.contains("a_name_no_code_has_at_all".replace('a', "b").as_str()));
    assert!(test_targets(&files).contains("docs_links"));
}

/// The scanner finds what it is meant to find, so that a clean scan means something. (The
/// examples spell `.md` as `.@` so that this file holds no dangling reference itself.)
#[test]
fn the_scanner_finds_references() {
    let x = |s: &str| s.replace(".@", ".md");
    let names =
        |s: &str| -> Vec<String> { md_names(&x(s)).into_iter().map(str::to_owned).collect() };
    assert_eq!(
        names("see MODEL.@ §4 and docs/model.@."),
        [x("MODEL.@"), x("docs/model.@")]
    );
    assert_eq!(names("(FMI.@, rule 3)"), [x("FMI.@")]);
    assert_eq!(names("[a.@](a.@)"), [x("a.@")]);
    assert!(names("let md = &self.@;").is_empty());
    assert!(names("self.@.fmiVersion and x.@_file and f.@() <https://x.org/a.@>").is_empty());
    assert_eq!(
        md_links(&x(
            "a [b](model.@#the-scopes) and [c](https://x.org/a.@) [d](#start)"
        )),
        [x("model.@#the-scopes").as_str(), "#start"]
    );
    assert_eq!(
        slug(" The scopes: contact, partial, gapped"),
        "the-scopes-contact-partial-gapped"
    );
    assert_eq!(slug("`numerics.dt` (s)"), "numericsdt-s");
    let a = anchors("# A\n## B c\n```\n# not a heading\n```\n## B c\n");
    assert!(a.contains("a") && a.contains("b-c") && a.contains("b-c-1"));
    assert!(!a.contains("not-a-heading"));
    assert!(!resolves(&root().join("src/lib.rs"), &x("MODEL.@")));
    assert!(resolves(&root().join("src/lib.rs"), &x("README.@")));
    assert!(resolves(&root().join("src/fe/mod.rs"), "mesh.rs"));
}
