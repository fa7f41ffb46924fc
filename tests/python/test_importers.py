"""RailVehicle and SlabTrack, default parameters, in the importers users have: fmpy's
`container_fmu`, libcosim (libcosimpy, C API and SSP), ecos (ecospy) and a plain Jacobi loop on
fmpy's FMU classes; FMI 2 and FMI 3; h = 1e-4 and 5e-4 s (`importers.py` runs them).

None of these iterates the initialization. The pair starts in static equilibrium in one pass
because of the default `initialization = static_load` of both FMUs: RailVehicle seats itself on
a rigid rail, SlabTrack solves its equilibrium under its `wheel[k].static_load` at the given
wheel x and, at its first step, takes each wheel's offset between the z it is given and the z
that equilibrium needs. So F(0) = P0 whatever the importer exchanged before the first step.

Measures (wheel forces of all four wheels, N; P0 = 76 027.5 N, the default static wheel load):

* start transient: max |F − P0| / P0 over t < 0.05 s. Limit 0.02 (required). It is not zero:
  the track responds to the load moving from its static position, and our master, which starts
  from the coupled static equilibrium, shows the same 0.0126 at 1e-4 s (the monolithic solver
  likewise). Measured 0.0126–0.0127 at 1e-4 s, 0.0130–0.0140 at 5e-4 s. Before the change the
  same importers showed 0.18 (container) to 9.8 (ecos), with lift-off.
* lift-off: the least wheel force over t < 0.05 s must be positive (measured ≥ 74 960 N).
* agreement: max |F₁ − F₁,master| / P0 over t ≥ 0.2 s, F₁ = `wheel[1].F`, against
  `slabtrack cosim --algorithm jacobi` at the same step and FMI version, the master's series
  interpolated linearly at the importer's communication points. Limit 1e-3 at 1e-4 s
  (required). The container and the Jacobi loop do what the master's Jacobi does (outputs
  sampled after the exchange) and agree to round-off (measured 5e-11); ecos and libcosim differ
  by their exchange conventions (libcosim records the track's force before the vehicle's new z
  reaches it), measured 1.3e-5 and 1.7e-5. At 5e-4 s the same conventions weigh five times
  more: measured 4.2e-4 (ecos) and 5.5e-4 (libcosim), limit 2e-3 (before the change: 1.5e-2).

libcosim 0.0.6 imports FMI 2 only: its FMI 3 cases are skipped with that reason. libcosim and
ecos cannot set enumeration parameters at all (libcosim does not list them, ecos skips them
as of unsupported type), which is why the one-pass start has to be the default.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import importers
from conftest import ROOT, STATIC_WHEEL_LOAD, read_timeseries

STOP = 0.3
STEPS = (1e-4, 5e-4)
CASES = [
    ("container", 2), ("container", 3),
    ("libcosim", 2), ("libcosim", 3), ("libcosim-ssp", 2),
    ("ecos", 2), ("ecos", 3),
    ("jacobi", 2), ("jacobi", 3),
]
AGREEMENT = {1e-4: 1e-3, 5e-4: 2e-3}


@pytest.fixture(scope="module")
def master(slabtrack_bin, fmu_dir, tmp_path_factory):
    """`slabtrack cosim --algorithm jacobi` to STOP with the inputs held, as the other importers
    hold them, memoized per (FMI version, step)."""
    runs = {}

    def run(version, step):
        if (version, step) not in runs:
            out = tmp_path_factory.mktemp(f"master-{version}-{step:g}")
            proc = subprocess.run(
                [slabtrack_bin, "cosim", "--algorithm", "jacobi", "--step", repr(step),
                 "--extrapolation", "none", "--stop", repr(STOP), "--fmi", str(version), "--out", out],
                cwd=ROOT, capture_output=True, text=True, timeout=300,
            )
            assert proc.returncode == 0, proc.stderr
            runs[(version, step)] = read_timeseries(out / "timeseries.csv")
        return runs[(version, step)]

    return run


def run_importer(name, version, step, fmu_dir, work):
    if name.startswith("libcosim") and version != 2:
        pytest.skip("libcosim (libcosimpy 0.0.6) imports FMI 2 only")
    if name == "libcosim-ssp":
        return importers.run_libcosim(fmu_dir, version, step, STOP, work, source="ssp")
    return importers.RUNNERS[name](fmu_dir, version, step, STOP, work)


@pytest.mark.parametrize("step", STEPS)
@pytest.mark.parametrize("name, version", CASES)
def test_pair_starts_in_static_equilibrium(name, version, step, fmu_dir, master, tmp_path):
    run = run_importer(name, version, step, fmu_dir, tmp_path)
    p0 = STATIC_WHEEL_LOAD
    assert run.time[-1] == pytest.approx(STOP, abs=1e-9)
    transient = run.start_transient(p0)
    least = run.least_start_force()
    reference = master(version, step)
    master_transient = max(
        np.max(np.abs(reference[f"wheel[{k}].F"][reference["time"] < 0.05] - p0)) / p0
        for k in importers.WHEELS
    )
    late = run.time >= 0.2
    expected = np.interp(run.time[late], reference["time"], reference["wheel[1].F"])
    agreement = float(np.max(np.abs(run.force[1][late] - expected))) / p0
    print(f"{name} FMI {version} h={step:g}: start transient {transient:.4f} "
          f"(master {master_transient:.4f}), least force {least:.0f} N, "
          f"after 0.2 s {agreement:.1e}")
    assert transient < 0.02
    assert least > 0.0
    assert agreement < AGREEMENT[step]


def test_coupled_start_needs_an_iterating_master(fmu_dir, tmp_path):
    """The old start, `initialization = coupled` on both FMUs, in the plain Jacobi loop (the
    one importer here that can set enumeration parameters through its own API besides the
    container): the vehicle seats on rail_z = 0, the track presses the wheels to that z, which
    is above its statically deflected rail, and the wheels lift off. This is what the
    `static_load` default removes; `coupled` is for a master that iterates the initialization
    (ours sets it and starts within 1.1e-14 of P0, see test_cosim_accuracy)."""
    parameters = {("RailVehicle", "initialization"): 2, ("SlabTrack", "initialization"): 2}
    run = importers.run_jacobi(fmu_dir, 2, 1e-4, 0.05, tmp_path, parameters=parameters)
    print(f"coupled in one pass: start transient {run.start_transient(STATIC_WHEEL_LOAD):.2f}, "
          f"least force {run.least_start_force():.0f} N")
    assert run.least_start_force() == 0.0
    assert run.start_transient(STATIC_WHEEL_LOAD) > 0.5


@pytest.mark.parametrize("version", (2, 3))
def test_a_static_load_mismatch_is_reported_with_both_values(fmu_dir, tmp_path, version):
    """SlabTrack's `wheel[1].static_load` set to 70 000 N, RailVehicle's parameters left at the
    default (76 027.5 N): the track starts in equilibrium under its own load, the vehicle
    receives 70 000 N at its first step and logs a Warning naming both values; the start then
    carries the 8 % difference (measured 0.080 over the first 0.05 s)."""
    log = []
    parameters = {("SlabTrack", "wheel[1].static_load"): 70000.0}
    run = importers.run_jacobi(fmu_dir, version, 1e-4, 0.05, tmp_path,
                               parameters=parameters, log=log)
    warnings = [m for c, status, m in log if c == "RailVehicle" and status == 1]
    assert len(warnings) == 1, log
    assert "wheel[1].F = 70000 N" in warnings[0]
    assert "76027.5 N" in warnings[0]
    assert "wheel[2]" not in warnings[0]
    assert run.force[1][0] == 70000.0
    assert not [m for c, s, m in log if s >= 1 and c != "RailVehicle"]


def test_matching_loads_log_no_warning(fmu_dir, tmp_path):
    """Default parameters: the forces at the first step equal the vehicle's static load, no
    message at Warning or above."""
    log = []
    importers.run_jacobi(fmu_dir, 3, 1e-4, 0.01, tmp_path, log=log)
    assert not [entry for entry in log if entry[1] >= 1], log


@pytest.mark.parametrize("name", ("ecos", "libcosim"))
def test_a_heavier_vehicle_starts_cleanly_with_its_static_load_declared(name, fmu_dir, tmp_path):
    """RailVehicle with vehicle.carbody.mass = 30 000 kg instead of 23 900 kg, its static wheel
    load P = g (m_c / 4 + m_b / 2 + m_w) = 90 987.75 N given to SlabTrack's wheel[k].static_load
    (Real parameters, which ecos and libcosim can set): the start is as clean as the default
    pair's (limit 0.02 of P, no lift-off). Left at the default 76 027.5 N instead, the
    start carries the 16 % mismatch (measured 0.164 and 0.165; required > 0.1)."""
    g = 9.81
    p = g * (30000.0 / 4 + 1750.0 / 2 + 900.0)
    vehicle = {("RailVehicle", "vehicle.carbody.mass"): 30000.0}
    loads = {("SlabTrack", f"wheel[{k}].static_load"): p for k in importers.WHEELS}
    runner = importers.RUNNERS[name]
    good = runner(fmu_dir, 2, 1e-4, 0.05, tmp_path, parameters={**vehicle, **loads})
    bad = runner(fmu_dir, 2, 1e-4, 0.05, tmp_path, parameters=vehicle)
    print(f"{name}: declared {good.start_transient(p):.4f}, not declared "
          f"{bad.start_transient(p):.4f} of P = {p} N")
    assert good.start_transient(p) < 0.02
    assert good.least_start_force() > 0.0
    assert bad.start_transient(p) > 0.1


STANDIN_RUN = """
import json, pathlib, sys
sys.path.insert(0, {tests!r})
import importers
run = importers.run_jacobi(pathlib.Path({fmus!r}), 2, 1e-4, 0.1, pathlib.Path({work!r}),
                           vehicle_fmu=pathlib.Path({standin!r}))
print(json.dumps({{"transient": run.start_transient({p0!r}), "least": run.least_start_force(),
                  "first": run.force[1][0]}}))
"""


def test_a_third_party_vehicle_seated_on_a_rigid_rail_starts_in_equilibrium(
        fmu_dir, tmp_path):
    """A vehicle FMU we did not write (pythonfmu, `cosim_fmus/WheelStandIn.py`: four unsprung
    masses preloaded with P0), in the plain Jacobi loop: nothing is exchanged in Initialization
    Mode, so it seats itself on a rigid rail (its rail_z input at 0), as a multibody vehicle
    equilibrated on its own would be. SlabTrack's start takes the rail's sag into its offsets:
    F(0) = P0 and the start is as clean as RailVehicle's (limit 0.02; measured 0.0125, no
    lift-off). Run in a child process: pythonfmu's embedded interpreter is loaded once per
    process."""
    standin = tmp_path / "standin"
    subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f",
         ROOT / "tests" / "python" / "cosim_fmus" / "WheelStandIn.py", "--handle-state",
         "-d", standin],
        check=True, capture_output=True,
    )
    script = STANDIN_RUN.format(tests=str(ROOT / "tests" / "python"), fmus=str(fmu_dir),
                                work=str(tmp_path), standin=str(standin / "WheelStandIn.fmu"),
                                p0=STATIC_WHEEL_LOAD)
    env = dict(os.environ)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    print(f"stand-in: start transient {result['transient']:.4f}, least {result['least']:.0f} N")
    assert result["first"] == STATIC_WHEEL_LOAD
    assert result["transient"] < 0.02
    assert result["least"] > 0.0
