"""The FMUs and the co-simulation master against the monolithic solver (default case).

1. SlabTrack alone under fmpy's `simulate_fmu`, driven by the wheel kinematics the monolithic
   solver recorded, reproduces the monolithic wheel forces and rail displacements (FMI 2.0 and
   3.0, bit-identical to each other).
2. `slabtrack cosim` (RailVehicle + SlabTrack) stays within a stated relative L2 error of the
   monolithic wheel force; with the wheel forces extrapolated linearly (the default system) the
   error is second order in the communication step. The table of every algorithm and step in
   docs/results.md comes from `examples/cosim_table.py`.
"""

import json
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import DT, ROOT, STATIC_WHEEL_LOAD, read_timeseries, relative_l2

WHEELS = range(1, 5)


def prescribed_wheel_inputs(mono: np.ndarray) -> np.ndarray:
    """fmpy input table for SlabTrack from a monolithic run.

    Row n holds x_n, z_n and the secant vz_n = (z_(n+1) − z_n) / Δt. With `input.timing = start`
    (SlabTrack's default) the track extrapolates z(τ) = z_n + vz_n τ inside [t_n, t_n + Δt], so the
    secant puts the wheel exactly at the monolithic z_(n+1) at the end of the step, where fmpy
    samples the outputs; x is extrapolated with the secant speed of the x inputs, which
    reproduces the monolithic x_(n+1) the same way. The last row repeats the last secant (it is
    only applied after the last step, which is never taken).

    The time column is n·Δt computed as fmpy computes its communication points (start +
    (n + 1)·output_interval, a product, not a running sum). The solver's own `time` column is a
    running sum (0.8444999999999233 at the end); using it would make fmpy interpolate between
    rows at every step. With exactly matching times fmpy's linear interpolation returns the
    row's values unchanged (weight 0 · v_(n−1) + 1 · v_n)."""
    n = len(mono)
    names = [("time", np.float64)]
    for k in WHEELS:
        names += [(f"wheel[{k}].{q}", np.float64) for q in ("x", "z", "vz")]
    table = np.zeros(n, dtype=names)
    table["time"] = np.arange(n) * DT
    for k in WHEELS:
        z = mono[f"wheel[{k}].z"]
        vz = np.empty(n)
        vz[:-1] = np.diff(z) / DT
        vz[-1] = vz[-2]
        table[f"wheel[{k}].x"] = mono[f"wheel[{k}].x"]
        table[f"wheel[{k}].z"] = z
        table[f"wheel[{k}].vz"] = vz
    return table


def test_slabtrack_with_prescribed_kinematics_reproduces_the_monolithic_solver(fmu_dir, monolithic):
    """simulate_fmu, communication step = output interval = Δt = 1e-4 s, the whole passage.

    Tolerance 1e-6 (max |ΔF| / static wheel load and max |Δrail_z| / max |rail_z|, every wheel):
    both solve the same Newmark step with the same matrices; what differs is round-off (the FMU
    rebuilds the wheel z from z_n + vz·Δt, one rounding of 1e-19 m, times K_H = 1.2e9 N/m) and
    the order of operations in the FMU's equilibrium at t = 0. Measured: 6.8e-12 in F, 1.5e-13
    in rail_z (under SlabTrack's default `initialization = static_load`; 6.0e-12 and 1.2e-13
    with `coupled`). The first row is checked separately: fmpy sets the t = 0 inputs in
    Initialization Mode (before exitInitializationMode, for FMI 2 and FMI 3); SlabTrack's
    initial state is the
    static equilibrium under the static wheel loads at the monolithic wheel positions and its
    F(0) is the static load (the monolithic solver's starting point too; SlabTrack ignores vz
    there).

    FMI 2.0 and FMI 3.0 run the same code behind two C interfaces: required equal to 1e-12
    relative (measured: bit-identical)."""
    inputs = prescribed_wheel_inputs(monolithic)
    steps = len(monolithic) - 1
    outputs = [f"wheel[{k}].{q}" for k in WHEELS for q in ("F", "rail_z")]
    results = {}
    for version in ("fmi2", "fmi3"):
        results[version] = simulate_fmu(
            fmu_dir / f"SlabTrack-{version}.fmu", start_time=0.0, stop_time=steps * DT,
            step_size=DT, output_interval=DT, input=inputs, output=outputs,
        )
    fmi2 = results["fmi2"]
    assert len(fmi2) == len(monolithic)
    # fmpy's grid against the solver's running-sum time column.
    np.testing.assert_allclose(fmi2["time"], monolithic["time"], rtol=0, atol=1e-12)
    worst_f = worst_rail = 0.0
    for k in WHEELS:
        force, rail = monolithic[f"wheel[{k}].F"], monolithic[f"wheel[{k}].rail_z"]
        assert abs(fmi2[f"wheel[{k}].F"][0] - force[0]) / STATIC_WHEEL_LOAD < 1e-12
        assert abs(fmi2[f"wheel[{k}].F"][0] - STATIC_WHEEL_LOAD) / STATIC_WHEEL_LOAD < 1e-12
        worst_f = max(worst_f, np.max(np.abs(fmi2[f"wheel[{k}].F"] - force)) / STATIC_WHEEL_LOAD)
        worst_rail = max(
            worst_rail, np.max(np.abs(fmi2[f"wheel[{k}].rail_z"] - rail)) / np.max(np.abs(rail))
        )
    print(f"max |dF|/P = {worst_f:.2e}, max |d rail_z|/max|rail_z| = {worst_rail:.2e}")
    assert worst_f < 1e-6
    assert worst_rail < 1e-6
    for name in outputs:
        a, b = fmi2[name], results["fmi3"][name]
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a)), name


@pytest.mark.parametrize(
    "algorithm, step, limit",
    [("jacobi", 1e-4, 0.01), ("gauss-seidel", 1e-4, 0.01), ("gauss-seidel", 1e-3, 0.05)],
)
def test_master_against_the_monolithic_solver(default_cosim, monolithic, algorithm, step, limit):
    """Relative L2 difference of wheel[1].F over the passage, the monolithic series interpolated
    (linearly, at Δt = 1e-4 s) at the co-simulation's communication points.

    Limits: 1 % at h = 1e-4 s, 5 % at h = 1e-3 s with the better explicit algorithm
    (Gauss–Seidel). Measured: 2.9e-4 (jacobi) and 3.0e-4 (gauss-seidel) at 1e-4 s, 2.6e-3
    (gauss-seidel) at 1e-3 s (jacobi: 6.2e-3). These compare the whole force, dominated by the
    static load; the dynamic part (F minus its mean) is the sharper measure and is printed:
    2.0 % at 1e-4 s, 17.6 % at 1e-3 s (gauss-seidel; jacobi 42 %). The limits leave room for
    round-off and platform differences, not for a change of algorithm: a one-step lag of the
    force at 1e-4 s already gives ~2e-3."""
    data, _ = default_cosim(algorithm, step)
    t = data["time"]
    assert t[-1] == pytest.approx(monolithic["time"][-1], abs=1e-9)
    force = data["wheel[1].F"]
    reference = np.interp(t, monolithic["time"], monolithic["wheel[1].F"])
    error = relative_l2(force, reference)
    dynamic = relative_l2(force - force.mean(), reference - reference.mean())
    print(f"{algorithm} h={step:g}: relative L2 {error:.2e}, dynamic part {dynamic:.2e}")
    assert error < limit
    # The coupled initialization starts both from the same static equilibrium.
    assert force[0] == pytest.approx(STATIC_WHEEL_LOAD, rel=1e-9)


def force_error(data, monolithic, k=1):
    """Relative L2 difference of wheel[k].F against the monolithic run at Δt = 1e-4 s,
    interpolated linearly at the co-simulation's communication points."""
    reference = np.interp(data["time"], monolithic["time"], monolithic[f"wheel[{k}].F"])
    return relative_l2(data[f"wheel[{k}].F"], reference)


def test_linear_extrapolation_is_second_order(default_cosim, monolithic):
    """Gauss–Seidel with `--extrapolation linear` (RailVehicle steps on the wheel forces
    extrapolated to the step's end from the last two communication points) against the
    monolithic run at Δt = 1e-4 s, at h = 2.5e-4, 5e-4 and 1e-3 s.

    RailVehicle's Newmark step (average acceleration, one substep at h ≤ its Δt) satisfies the
    equation of motion at the step's end with the force it holds, so a force held at its value
    at the step's start lags by h (first order) and one extrapolated to the step's end errs by
    O(h²). The error also holds SlabTrack's own Δt error (second order: the monolithic solver
    at Δt = 5e-4 s against 1e-4 s, 3.4e-4). Required: each halving of h divides the error by
    at least 3 (second order gives 4, first order 2; measured 3.43 from 5e-4 to 2.5e-4 s and
    4.15 from 1e-3 to 5e-4 s, against 2.35 and 2.32 with the forces held), and the error at the
    default system's 5e-4 s within 1e-3 on every wheel (measured 4.1e-4 for wheel 1, 5.8e-4
    at most). Extrapolating to the step's midpoint instead was measured first order (4.0e-4,
    8.9e-4, 1.7e-3)."""
    steps = (2.5e-4, 5e-4, 1e-3)
    linear = [force_error(default_cosim("gauss-seidel", h, "linear")[0], monolithic)
              for h in steps]
    held = [force_error(default_cosim("gauss-seidel", h)[0], monolithic) for h in steps]
    for h, e, e0 in zip(steps, linear, held):
        print(f"gauss-seidel h={h:g}: linear {e:.3e}, held {e0:.3e}")
    assert linear[1] / linear[0] > 3, linear
    assert linear[2] / linear[1] > 3, linear
    # The forces held: first order, the ratios near 2 (a check that the comparison can fail).
    assert held[1] / held[0] < 3 and held[2] / held[1] < 3, held
    data, _ = default_cosim("gauss-seidel", 5e-4, "linear")
    for k in WHEELS:
        assert force_error(data, monolithic, k) < 1e-3, k


def test_the_default_system_is_within_1e_3_of_the_monolithic_force(slabtrack_bin, fmu_dir,
                                                                      monolithic, tmp_path):
    """The README's main job as it stands (`slabtrack cosim`, examples/default.ssd at its own
    step and algorithm): the wheel force within 1e-3 relative L2 of the monolithic run at
    Δt = 1e-4 s on every wheel (measured: 4.1e-4 for wheel 1, 5.8e-4 at most), and the run's
    summary says what it ran."""
    proc = subprocess.run([slabtrack_bin, "cosim", "--out", tmp_path], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert (summary["algorithm"], summary["step"], summary["extrapolation"]) == (
        "gauss-seidel", 5e-4, "linear")
    data = read_timeseries(tmp_path / "timeseries.csv")
    for k in WHEELS:
        assert force_error(data, monolithic, k) < 1e-3, k
