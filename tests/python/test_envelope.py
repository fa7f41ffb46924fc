"""The envelopes along the track (envelope.csv) of SlabTrack and of `slabtrack cosim` against
those of the monolithic solver (`slabtrack solve`), default case at h = Δt = 1e-4 s.

1. SlabTrack alone under fmpy, driven by the wheel kinematics the monolithic solver recorded and
   asked for its envelopes with the string parameter `envelope.file`, writes the solver's
   envelope.csv: the same rows, and every value within 1e-8 of the column's largest magnitude
   (measured: 3.5e-11).
2. `slabtrack cosim --out DIR` (RailVehicle + SlabTrack) writes DIR/envelope.csv and
   DIR/envelope.png; its columns agree with the solver's to the accuracy of the coupling at
   h = Δt (test_cosim_accuracy.py): within 1 % (measured: 1.1e-3 at most).
"""

import csv
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import DEFAULT_SSD, DT, ROOT, read_timeseries
from test_cosim_accuracy import prescribed_wheel_inputs


def read_envelope(path):
    """The header and the rows of an envelope.csv (an empty cell NaN)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    values = np.array([[float(c) if c else np.nan for c in r] for r in rows[1:]])
    return rows[0], values


def column_errors(got, want):
    """Per column: max |got − want| over the rows, relative to the column's largest |want|
    (columns that are empty in both excluded); the empty cells must be the same."""
    assert np.array_equal(np.isnan(got), np.isnan(want)), "different empty cells"
    errors = {}
    for j in range(want.shape[1]):
        w = want[:, j][~np.isnan(want[:, j])]
        if w.size == 0:
            continue
        g = got[:, j][~np.isnan(got[:, j])]
        errors[j] = float(np.max(np.abs(g - w)) / max(np.max(np.abs(w)), 1e-300))
    return errors


@pytest.fixture(scope="module")
def solved(slabtrack_bin, tmp_path_factory):
    """`slabtrack solve` of the default case at Δt = DT: its output folder."""
    out = tmp_path_factory.mktemp("solve-envelope")
    subprocess.run([slabtrack_bin, "solve", "--set", f"numerics.dt={DT}", "--out", out],
                   cwd=ROOT, check=True, capture_output=True)
    return out


def test_slabtrack_with_prescribed_kinematics_writes_the_solvers_envelope(fmu_dir, solved,
                                                                         tmp_path):
    """Tolerance 1e-8 of each column's largest magnitude: both fold the same states (the
    static start, then every step) of the same Newmark steps; test_cosim_accuracy.py measures
    the fields' difference at 1e-11 (round-off of the prescribed z). Measured: 3.5e-11
    (rail_moment_min_Nm), the static columns (gravity alone, before the train: the same
    computation) equal."""
    mono = read_timeseries(solved / "timeseries.csv")
    inputs = prescribed_wheel_inputs(mono)
    steps = len(mono) - 1
    file = tmp_path / "envelope.csv"
    simulate_fmu(
        fmu_dir / "SlabTrack-fmi2.fmu", start_time=0.0, stop_time=steps * DT, step_size=DT,
        output_interval=DT, input=inputs, output=["wheel[1].F"],
        start_values={"envelope.file": str(file)},
    )
    header, got = read_envelope(file)
    want_header, want = read_envelope(solved / "envelope.csv")
    assert header == want_header
    assert got.shape == want.shape
    assert np.array_equal(got[:, 0], want[:, 0]), "the rows' x differ"
    errors = column_errors(got, want)
    worst = max(errors, key=errors.get)
    print(f"worst column {header[worst]}: {errors[worst]:.2e}")
    assert errors[worst] < 1e-8, header[worst]


def test_cosim_writes_the_envelope(slabtrack_bin, fmu_dir, solved, tmp_path):
    """`slabtrack cosim --out DIR` at h = Δt (the default system's Gauss-Seidel with the wheel
    forces extrapolated linearly, SlabTrack's envelope.file set by the master) writes
    envelope.csv and envelope.png. Against the solver's: the static columns are the same
    computation (1e-12; measured: equal); the passage's columns within 1 % of each column's
    largest magnitude, the co-simulation's coupling error at h = 1e-4 s (test_cosim_accuracy.py:
    with the forces held, the wheel force within 3e-4 relative L2 and its dynamic part within
    2.0 %; extrapolated, less). Measured: 1.1e-3 (rail_moment_min_Nm), 6.3e-4
    (fastener_force_max_N), the gaps 2.3e-6 (with the forces held: 1.1e-3, 1.6e-3, 1.5e-4). A
    one-step lag of the coupling or a missed fold gives more than 1 %."""
    proc = subprocess.run(
        [slabtrack_bin, "cosim", DEFAULT_SSD, "--step", repr(DT), "--out", tmp_path],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "envelope.png").stat().st_size > 0
    header, got = read_envelope(tmp_path / "envelope.csv")
    _, want = read_envelope(solved / "envelope.csv")
    assert got.shape == want.shape
    assert np.array_equal(got[:, 0], want[:, 0]), "the rows' x differ"
    errors = column_errors(got, want)
    for j, e in sorted(errors.items()):
        print(f"{header[j]}: {e:.2e}")
    for j, e in errors.items():
        limit = 1e-12 if header[j].endswith(("_static_Nm", "_static_Pa", "_static_N",
                                             "_static_m", "settled_surface_m")) else 0.01
        assert e < limit, f"{header[j]}: {e:.2e}"
