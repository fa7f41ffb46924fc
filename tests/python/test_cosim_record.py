"""`slabtrack cosim --record` records only the outputs asked for: the columns it keeps hold the
same values to the last bit as a run recording every output (leaving SlabTrack's structure
outputs unread spares their recovery but moves nothing else), the structure's figures in the
summary are those of the track at rest, and a name that matches no output is refused before
the run."""

import json
import subprocess

import numpy as np

from conftest import ROOT, read_timeseries

LEAVE_OUT = "-track.*,-zone.void_*"


def cosim(slabtrack_bin, out, *extra):
    return subprocess.run([slabtrack_bin, "cosim", "--stop", "0.05", "--out", out, *extra],
                          cwd=ROOT, capture_output=True, text=True)


def test_the_kept_columns_are_those_of_the_full_run(slabtrack_bin, fmu_dir, tmp_path):
    full = cosim(slabtrack_bin, tmp_path / "full")
    assert full.returncode == 0, full.stderr
    part = cosim(slabtrack_bin, tmp_path / "part", f"--record={LEAVE_OUT}")
    assert part.returncode == 0, part.stderr
    a = read_timeseries(tmp_path / "full" / "timeseries.csv")
    b = read_timeseries(tmp_path / "part" / "timeseries.csv")
    gone = [n for n in a.dtype.names if n.startswith("track.") or n.startswith("zone.void_")]
    assert len(gone) == 16
    assert list(b.dtype.names) == [n for n in a.dtype.names if n not in gone]
    assert len(a) == len(b)
    for name in b.dtype.names:
        same = (a[name] == b[name]) | (np.isnan(a[name]) & np.isnan(b[name]))
        assert same.all(), name
    # The structure's figures are left with the track at rest (SlabTrack's static.* outputs).
    summary = json.loads((tmp_path / "part" / "summary.json").read_text())
    whole = json.loads((tmp_path / "full" / "summary.json").read_text())
    assert summary["base_stress_max_Pa"] == summary["static_base_stress_max_Pa"]
    assert whole["base_stress_max_Pa"] > whole["static_base_stress_max_Pa"]
    assert summary["wheel_force_max_N"] == whole["wheel_force_max_N"]


def test_only_the_named_outputs(slabtrack_bin, fmu_dir, tmp_path):
    run = cosim(slabtrack_bin, tmp_path, "--record", "wheel[*].F,carbody.a")
    assert run.returncode == 0, run.stderr
    names = read_timeseries(tmp_path / "timeseries.csv").dtype.names
    assert list(names) == ["time", "carbody.a"] + [f"wheel[{k}].F" for k in range(1, 5)] + [
        "cosim.iterations"]


def test_a_name_matching_no_output_is_refused(slabtrack_bin, fmu_dir, tmp_path):
    run = cosim(slabtrack_bin, tmp_path, "--record", "wheel[*].F,wheel[*].G")
    assert run.returncode == 1
    assert "--record wheel[*].G: no output of the system has that name" in run.stderr
    assert not (tmp_path / "timeseries.csv").exists()
