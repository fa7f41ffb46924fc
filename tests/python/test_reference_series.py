"""Results do not move under a change that should not move them: the default monolithic passage
and the first 0.05 s of the default co-simulation (`examples/default.ssd`, Gauss–Seidel with
the inputs extrapolated at 5e-4 s) against series stored in tests/reference/, bit for bit.

Every column of a stored series must be in the new output with the same values to the last bit
(the CSV holds each number in its shortest round-trip form, so parsing returns the exact
double); columns the new output adds are not compared. A change that is meant to move results
regenerates the references, and says so:

    target/release/slabtrack solve --out out/ref && cp out/ref/timeseries.csv tests/reference/solve-default.csv
    target/release/slabtrack cosim --stop 0.05 --out out/ref-cosim && \\
        cp out/ref-cosim/timeseries.csv tests/reference/cosim-default-50ms.csv
"""

import subprocess

import numpy as np

from conftest import ROOT, read_timeseries

REFERENCE = ROOT / "tests" / "reference"


def assert_same(new, reference, what):
    assert len(new) == len(reference), f"{what}: {len(new)} rows, reference {len(reference)}"
    for name in reference.dtype.names:
        assert name in new.dtype.names, f"{what}: column {name} is gone"
        a, b = new[name], reference[name]
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        if not same.all():
            i = int(np.argmin(same))
            raise AssertionError(f"{what}: {name} row {i}: {a[i]!r} against {b[i]!r}")


def test_the_monolithic_passage_is_unchanged(slabtrack_bin, tmp_path):
    subprocess.run([slabtrack_bin, "solve", "--out", tmp_path], cwd=ROOT, check=True,
                   capture_output=True)
    assert_same(read_timeseries(tmp_path / "timeseries.csv"),
                read_timeseries(REFERENCE / "solve-default.csv"), "solve")


def test_the_default_cosimulation_is_unchanged(slabtrack_bin, fmu_dir, tmp_path):
    subprocess.run([slabtrack_bin, "cosim", "--stop", "0.05", "--out", tmp_path], cwd=ROOT,
                   check=True, capture_output=True)
    assert_same(read_timeseries(tmp_path / "timeseries.csv"),
                read_timeseries(REFERENCE / "cosim-default-50ms.csv"), "cosim")
