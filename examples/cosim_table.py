#!/usr/bin/env python3
"""The co-simulation table of docs/results.md: error against the monolithic solver and wall time of
`slabtrack cosim` (examples/default.ssd) for every algorithm, extrapolation and communication step.

    .venv/bin/python examples/cosim_table.py [--steps 1e-4,2e-4,5e-4,1e-3]

Needs the release build and target/fmu (cargo build --release --workspace &&
target/release/slabtrack fmu build). Error: relative L2 difference of wheel[1].F over the run,
the monolithic series (run at Δt = 1e-4 s, finer than the default 5e-4 s, so that the coupling's
error shows) interpolated linearly at the co-simulation's times; "dynamic": the same for F minus
its mean. A run that stops with an error, or whose force leaves 0…10 P, is
reported as unstable with its reason; iterative steps that hit the iteration cap are counted.
Wall times are those of the machine the script runs on (run it alone).
"""

import argparse
import json
import pathlib
import subprocess
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXE = ROOT / "target" / "release" / "slabtrack"
# (algorithm, extrapolation): the explicit schemes with the inputs held and extrapolated; the
# iterative scheme converges each step to its end and takes no extrapolation.
VARIANTS = [("jacobi", "none"), ("jacobi", "linear"), ("gauss-seidel", "none"),
            ("gauss-seidel", "linear"), ("iterative", None)]
STATIC_WHEEL_LOAD = 76027.5


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


def rel_l2(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", default="1e-4,2e-4,5e-4,1e-3")
    args = parser.parse_args()
    steps = [float(s) for s in args.steps.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        subprocess.run([EXE, "solve", "--set", "numerics.dt=1e-4", "--out", tmp / "solve"],
                       cwd=ROOT, check=True, capture_output=True)
        mono = read(tmp / "solve" / "timeseries.csv")
        mono_wall = json.loads((tmp / "solve" / "summary.json").read_text())["wall_s"]
        print(f"monolithic solver: Δt = 1e-4 s, {mono_wall:.2f} s wall\n")
        print("| algorithm | extrapolation | h (s) | rel. L2 of F | rel. L2 of F − mean | max F (N) | "
              "iterations/step (max) | wall (s) | status |")
        print("|---|---|---|---|---|---|---|---|---|")
        for algorithm, extrapolation in VARIANTS:
            for h in steps:
                out = tmp / f"{algorithm}-{extrapolation}-{h:g}"
                extra = [] if extrapolation is None else ["--extrapolation", extrapolation]
                proc = subprocess.run(
                    [EXE, "cosim", "--algorithm", algorithm, "--step", repr(h), *extra,
                     "--out", out],
                    cwd=ROOT, capture_output=True, text=True,
                )
                summary = json.loads((out / "summary.json").read_text())
                data = read(out / "timeseries.csv")
                t, force = data["time"], data["wheel[1].F"]
                wall = summary.get("wall_s", float("nan"))
                iters = summary.get("coupling_iterations_max", "–")
                status = "ok"
                unconverged = summary.get("unconverged_steps", 0)
                if proc.returncode != 0:
                    status = "unstable: " + summary.get("error", proc.stderr.strip()[-200:])
                elif not np.all(np.isfinite(force)) or np.max(np.abs(force)) > 10 * STATIC_WHEEL_LOAD:
                    status = f"unstable: diverged ({unconverged} unconverged steps)"
                elif unconverged:
                    status = f"{unconverged} steps hit the iteration cap"
                if status == "ok" or status.endswith("cap"):
                    ref = np.interp(t, mono["time"], mono["wheel[1].F"])
                    e = f"{rel_l2(force, ref):.1e}"
                    ed = f"{rel_l2(force - force.mean(), ref - ref.mean()):.1e}"
                    fmax = f"{np.max(force):,.0f}".replace(",", " ")
                else:
                    e = ed = fmax = "–"
                print(f"| {algorithm} | {extrapolation or '–'} | {h:g} | {e} | {ed} | {fmax} | "
                      f"{iters} | {wall:.2f} | {status} |", flush=True)


if __name__ == "__main__":
    main()
