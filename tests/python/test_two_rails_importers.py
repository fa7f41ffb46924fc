"""The roll car on two rails in the importers users have: RailVehicleRollForce on
SlabTrackForceTwoRail (examples/roll.ssd's pair: eight wheels, per wheelset left then right,
x and F to the track, rail_z and rail_vz back), default parameters, one pass, no iteration,
in fmpy's `container_fmu`, libcosim (libcosimpy, C API and SSP; FMI 2 only), ecos (ecospy) and
a plain Jacobi loop on fmpy's FMU classes, FMI 2 and 3 (`importers.py`, coupling "roll").

The pair starts in the static equilibrium in one pass: the track solves it under the forces it
is given in Initialization Mode (the vehicle's static loads, which it reports until its first
step), set moving at vehicle.speed, and measures rail_z from it, the vehicle seats its wheels on that rail_z at its first
step. h = 2e-5 s, as for the one-rail force pair (test_force_coupling.py): an explicit
exchange of the force coupling holds to 3e-5 s in the importers that read the force one
exchange behind (docs/fmi.md, "Step and algorithm each coupling needs").

Measured (wheel forces of all eight wheels, P0 = 76 027.5 N, the roll car's static wheel load):

* F(0) = P0 to 1e-9 of P0 (measured 0 in the container, ecos and the loop; libcosim records the
  first value after the first step: limit 1e-5, measured 2.6e-7).
* At rest (`vehicle.speed = 0` on both FMUs, where the importer can set parameters: libcosim,
  ecos, the loop) the forces stay P0 to 1e-9 of it over 0.01 s, the round-off of the static
  solve carried through the steps (measured 3.4e-11 in ecos and the loop, 1.3e-10 in
  libcosim): the start is the pair's static equilibrium, nothing moves.
* Moving at the default speed: the track starts in its steady moving state under the loads
  (`TrackSim::equilibrate_loads`, docs/fmi.md), so what is left is the response to the load
  starting to move, as for the one-rail force pair: at most 1 % over the first five steps
  (measured 0.73 % in the loop, 0.75 % in the others) and a start transient max |F − P0|/P0 over
  t < 0.05 s below 0.02, the limit of the one-rail importer tests (measured 0.0153 in the loop,
  0.0163 in libcosim, 0.0164 in the container and ecos; 0.036 to 0.038 from a static start;
  the one-rail force pair 0.012). No wheel lifts off (least force 75 192 N), and the left and
  right wheel of each wheelset carry the same force to 1e-6 N (measured 1.3e-10 N: the trough
  is level across the track).
"""

import os

import numpy as np
import pytest

import importers
from conftest import STATIC_WHEEL_LOAD

H = 2e-5
STOP = 0.05
CASES = [
    ("container", 2), ("container", 3),
    ("libcosim", 2), ("libcosim", 3), ("libcosim-ssp", 2),
    ("ecos", 2), ("ecos", 3),
    ("jacobi", 2), ("jacobi", 3),
]
AT_REST = {("RailVehicle", "vehicle.speed"): 0.0, ("SlabTrack", "vehicle.speed"): 0.0}


def run_roll(name, version, stop, work, fmu_dir, parameters=None):
    if name.startswith("libcosim") and version != 2:
        pytest.skip("libcosim (libcosimpy 0.0.6) imports FMI 2 only")
    try:
        if name == "libcosim-ssp":
            return importers.run_libcosim(fmu_dir, version, H, stop, work, parameters,
                                          source="ssp", coupling="roll")
        return importers.RUNNERS[name](fmu_dir, version, H, stop, work, parameters,
                                       coupling="roll")
    except RuntimeError as e:
        if name == "ecos" and "does not load" in str(e) and not os.environ.get("CI"):
            pytest.skip(str(e))
        raise


def deviation(run):
    """|F − P0| / P0, wheels × points."""
    return np.abs(np.array([run.force[k] for k in sorted(run.force)]) - STATIC_WHEEL_LOAD) \
        / STATIC_WHEEL_LOAD


@pytest.mark.parametrize("name, version", CASES)
def test_roll_pair_starts_in_static_equilibrium(name, version, fmu_dir, tmp_path):
    run = run_roll(name, version, STOP, tmp_path, fmu_dir)
    assert sorted(run.force) == list(range(1, 9))
    dev = deviation(run)
    first = dev[:, 0].max()
    five = dev[:, :5].max()
    transient = run.start_transient(STATIC_WHEEL_LOAD)
    forces = np.array([run.force[k] for k in sorted(run.force)])
    left_right = np.abs(forces[0::2] - forces[1::2]).max()
    print(f"roll pair, {name} FMI {version} h={H:g}: first point {first:.1e}, first five "
          f"{five:.2e}, start transient {transient:.4f}, least force "
          f"{run.least_start_force():.0f} N, max |F_L - F_R| {left_right:.1e} N")
    assert first < (1e-5 if name.startswith("libcosim") else 1e-9)
    assert five < 0.01
    assert transient < 0.02
    assert run.least_start_force() > 0.0
    assert left_right < 1e-6


@pytest.mark.parametrize("name, version", [c for c in CASES if c[0] != "container"])
def test_roll_pair_at_rest_stays_in_static_equilibrium(name, version, fmu_dir, tmp_path):
    """The container runner takes default parameters only: it is in the test above."""
    run = run_roll(name, version, 0.01, tmp_path, fmu_dir, AT_REST)
    drift = deviation(run).max()
    print(f"roll pair at rest, {name} FMI {version}: max |F - P0| / P0 {drift:.1e}")
    assert drift < 1e-9


def test_libcosim_lists_the_wheels_rails(fmu_dir):
    """`wheel[k].rail` is an Integer so that importers which cannot set enumerations (libcosim
    lists none) can give a vehicle's wheel order: libcosim lists it for every wheel."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    ex = CosimExecution.from_step_size(step_size=round(H * 1e9))
    track = ex.add_local_slave(CosimLocalSlave(
        str(importers.fmu_path(fmu_dir, "SlabTrackForceTwoRail", 2)), "SlabTrack"))
    names = {v.name.decode() for v in ex.slave_variables(track)}
    assert {f"wheel[{k}].rail" for k in range(1, 9)} <= names
