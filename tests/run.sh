#!/usr/bin/env bash
# The whole test suite: formatting, lints, Rust tests, FMU packaging, the Python package, Python
# tests under fmpy.
# Builds everything once, in the release profile the FMUs ship in.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== rustfmt"
cargo fmt --all -- --check

echo "== clippy"
cargo clippy --release --workspace --all-targets -- -D warnings

echo "== cargo doc"
# rustdoc's warnings are errors by RUSTDOCFLAGS; cargo's own (an output filename collision, …)
# are not, so its output is kept and any warning fails the step.
doc_log=$(mktemp)
trap 'rm -f "$doc_log"' EXIT
RUSTDOCFLAGS="-D warnings" cargo doc --release --workspace --no-deps 2>"$doc_log" || {
    cat "$doc_log" >&2
    exit 1
}
if grep -qi "warning" "$doc_log"; then
    cat "$doc_log" >&2
    echo "cargo doc warned (above)" >&2
    exit 1
fi

echo "== cargo build"
# The FMU libraries and the command, which some Rust tests package and run (cargo test builds
# test harnesses, not the cdylibs); the tests below reuse this build.
cargo build --release --workspace

echo "== cargo test"
cargo test --release --workspace

echo "== python tests (fmpy)"
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

echo "== python package"
# The wheel of the Python package `slabtrack`: maturin packages the extension module the
# workspace build above made (.cargo/config.toml gives both builds one PyO3 configuration), so
# it compiles nothing.
rm -rf target/wheels
.venv/bin/maturin build --release --manifest-path python/slabtrack-py/Cargo.toml \
    --interpreter .venv/bin/python --out target/wheels
.venv/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps \
    target/wheels/slabtrack-*.whl

.venv/bin/python -m pytest tests/python
