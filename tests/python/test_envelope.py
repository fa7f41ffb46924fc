"""The envelopes along the track (envelope.csv) of SlabTrack and of `slabtrack cosim` against
those of the monolithic solver (`slabtrack solve`), default case at h = Δt = 1e-4 s.

1. SlabTrack alone under fmpy, driven by the wheel kinematics the monolithic solver recorded and
   asked for its envelopes with the string parameter `envelope.file`, writes the solver's
   envelope.csv: the same rows, and every value within 1e-8 of the column's largest magnitude
   (measured: 3.5e-11).
2. `slabtrack cosim --out DIR` (RailVehicle + SlabTrack) writes DIR/envelope.csv and
   DIR/envelope.png; its columns agree with the solver's to the accuracy of the coupling at
   h = Δt (test_cosim_accuracy.py): within 1 % (measured: 1.1e-3 at most).
3. A state saved, stepped past and restored takes the envelopes back: the steps undone do not
   count (bit for bit the undisturbed run's).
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


def run_slabtrack(fmu_dir, work, inputs, envelope, detour=None):
    """SlabTrack (FMI 2) alone on fmpy's FMU class, stepped at DT through the wheel kinematics
    `inputs`, its envelopes written to `envelope`. With `detour = (n, steps, dz)`: after step n
    the state is saved and serialized, `steps` steps are taken with every wheel `dz` further
    down (z is positive downwards), and the state is restored from its serialized bytes
    before the run goes on. Returns the largest wheel[1].F of the run and of the detour."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    path = fmu_dir / "SlabTrack-fmi2.fmu"
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, work / "unzip"),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="track")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setString([vr["envelope.file"]], [str(envelope)])
    names = [n for n in inputs.dtype.names if n != "time"]
    refs = [vr[n] for n in names]
    z_columns = [i for i, n in enumerate(names) if n.endswith(".z")]
    force = vr["wheel[1].F"]
    fmu.setReal(refs, list(inputs[0][names]))
    fmu.exitInitializationMode()
    run_max, detour_max = -np.inf, -np.inf
    for n in range(len(inputs) - 1):
        fmu.setReal(refs, list(inputs[n][names]))
        fmu.doStep(currentCommunicationPoint=n * DT, communicationStepSize=DT)
        run_max = max(run_max, fmu.getReal([force])[0])
        if detour is not None and n == detour[0]:
            saved = fmu.serializeFMUstate(fmu.getFMUstate())
            for m in range(n + 1, n + 1 + detour[1]):
                row = list(inputs[m][names])
                for i in z_columns:
                    row[i] += detour[2]
                fmu.setReal(refs, row)
                fmu.doStep(currentCommunicationPoint=m * DT, communicationStepSize=DT)
                detour_max = max(detour_max, fmu.getReal([force])[0])
            fmu.setFMUstate(fmu.deSerializeFMUstate(saved))
    fmu.terminate()
    fmu.freeInstance()
    return run_max, detour_max


def test_restoring_a_state_takes_the_envelopes_back(fmu_dir, solved, tmp_path):
    """An importer that saves SlabTrack's state, steps on and restores it (an iterative
    coupling, a rejected step) must get the envelopes of the passage it kept: the steps it
    undid do not count. After 30 steps pressed 0.1 mm deeper — their wheel force above the
    passage's largest, so they would widen the envelopes were they kept — and the state
    restored from its serialized bytes, envelope.csv is the undisturbed run's, every value the
    same bit for bit (both fold the same states in the same order)."""
    mono = read_timeseries(solved / "timeseries.csv")
    inputs = prescribed_wheel_inputs(mono)
    plain, straight = tmp_path / "plain", tmp_path / "detour"
    plain.mkdir()
    straight.mkdir()
    run_max, _ = run_slabtrack(fmu_dir, plain, inputs, plain / "envelope.csv")
    middle = len(inputs) // 2
    _, detour_max = run_slabtrack(fmu_dir, straight, inputs, straight / "envelope.csv",
                                  detour=(middle, 30, 1e-4))
    print(f"largest wheel[1].F: passage {run_max:.0f} N, detour {detour_max:.0f} N")
    assert detour_max > 1.2 * run_max, "the detour would not have widened the envelopes"
    header, want = read_envelope(plain / "envelope.csv")
    _, got = read_envelope(straight / "envelope.csv")
    assert got.shape == want.shape
    same = np.array_equal(got, want, equal_nan=True)
    if not same:
        errors = column_errors(got, want)
        worst = max(errors, key=errors.get)
        pytest.fail(f"{header[worst]} differs by {errors[worst]:.2e} of its largest value")
