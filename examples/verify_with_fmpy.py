"""Verify the SlabTrack FMU under fmpy against the Python package's monolithic solve.

    .venv/bin/python examples/verify_with_fmpy.py     # after `slabtrack fmu build`

`slabtrack.solve()` runs the default passage (vehicle and track in one system); the SlabTrack
FMU (FMI 3.0, found by `slabtrack.fmu_path`) is then driven under fmpy by the wheels' recorded
kinematics — x, z and the secant vz = (z_(n+1) − z_n) / Δt, so that with SlabTrack's
`input.timing = start` the wheel is at the solver's z_(n+1) at the end of each step — and its
wheel–rail forces are compared with the solver's, relative to the static wheel load. Both solve
the same Newmark steps with the same matrices, so they agree to round-off; the script fails
above 1e-6 (tests/python/test_cosim_accuracy.py holds the FMU to the same bound against the
`slabtrack solve` program).
"""

import sys

import numpy as np
from fmpy import simulate_fmu

import slabtrack

run = slabtrack.solve()
dt = next(p["default"] for p in slabtrack.parameters()
          if p["name"] == "numerics.dt")
wheels = sorted({c.split("]")[0] + "]" for c in run.columns if c.startswith("wheel[")})
n = len(run["time"])

table = np.zeros(n, dtype=[("time", np.float64)] + [
    (f"{w}.{q}", np.float64) for w in wheels for q in ("x", "z", "vz")])
# fmpy's communication points are start + (n + 1)·Δt, a product: the table's times must be too.
table["time"] = np.arange(n) * dt
for w in wheels:
    z = run[f"{w}.z"]
    table[f"{w}.x"] = run[f"{w}.x"]
    table[f"{w}.z"] = z
    table[f"{w}.vz"][:-1] = np.diff(z) / dt
    table[f"{w}.vz"][-1] = table[f"{w}.vz"][-2]

fmu = slabtrack.fmu_path("SlabTrack", fmi=3)
result = simulate_fmu(fmu, start_time=0.0, stop_time=(n - 1) * dt, step_size=dt,
                      output_interval=dt, input=table, output=[f"{w}.F" for w in wheels])

load = run.summary["static_wheel_load_N"]
worst = max(np.max(np.abs(result[f"{w}.F"] - run[f"{w}.F"])) / load for w in wheels)
print(f"{fmu.name} under fmpy against slabtrack.solve: {n - 1} steps of {dt} s, "
      f"{len(wheels)} wheels, max |ΔF| / P0 = {worst:.2e}")
sys.exit(0 if worst < 1e-6 else 1)
