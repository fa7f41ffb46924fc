"""The command-line program answers for itself."""

import subprocess


def test_version(slabtrack_bin):
    out = subprocess.run(
        [slabtrack_bin, "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.startswith("slabtrack ")
