"""Shared fixtures: locate the built binaries, build them if missing."""

import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TARGET = ROOT / "target" / "release"


@pytest.fixture(scope="session")
def slabtrack_bin() -> pathlib.Path:
    """The release `slabtrack` binary, built on first use."""
    exe = TARGET / "slabtrack"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--workspace"], cwd=ROOT, check=True
        )
    return exe
