"""The Python package `slabtrack` (python/slabtrack-py): the parameter registry, `solve` against
the `slabtrack solve` program on the same scenario, refusals as exceptions, the studies as
plans, the packaged FMUs' paths.

`solve` and the program run the same library on the same scenario, and the program writes every
number in its shortest round-trip form, so the series must be equal to the last bit; the
summaries must agree on every key except the wall-clock ones."""

import csv
import json
import math
import pathlib
import pickle
import re
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

slabtrack = pytest.importorskip("slabtrack")

# A short passage (the vehicle starts 7.5 m before the zone, stops 1 m past it, Δt = 2e-4 s).
SET = {"vehicle.x0": 47.5, "run.run_out": 1, "numerics.dt": 2e-4}
SET_ITEMS = [f"{k}={v}" for k, v in SET.items()]
# Run facts that depend on the machine, not on the numbers.
WALL = {"wall_s", "realtime_factor", "peak_rss_mb"}


def cli_solve(slabtrack_bin, out, *args):
    cmd = [slabtrack_bin, "solve", *args]
    for item in SET_ITEMS:
        cmd += ["--set", item]
    subprocess.run(cmd + ["--out", out], check=True, capture_output=True)
    with open(out / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    series = {name: np.array([float(r[j]) for r in rows[1:]]) for j, name in enumerate(rows[0])}
    return rows[0], series, json.loads((out / "summary.json").read_text())


def assert_same_summary(mine, theirs):
    keys = {k for k in theirs if k not in WALL and not k.startswith("step_wall")}
    assert keys <= set(mine), sorted(keys - set(mine))
    for k in keys:
        assert mine[k] == theirs[k], k


def test_the_registry_is_the_programs(slabtrack_bin):
    listed = {}
    out = subprocess.run([slabtrack_bin, "params"], check=True, capture_output=True, text=True)
    for line in out.stdout.splitlines():
        m = re.match(r"(\S+) = (\S+) (.*?) ?\(in \[(\S+), (\S+)\]\)$", line)
        if m:
            listed[m[1]] = (float(m[2]), float(m[4]), float(m[5]))
    numeric = [p for p in slabtrack.parameters() if p["kind"] != "text"]
    assert {p["name"] for p in numeric} == set(listed)
    for p in numeric:
        default, lo, hi = listed[p["name"]]
        # The program prints 6 significant digits.
        assert math.isclose(p["default"], default, rel_tol=1e-5, abs_tol=1e-300), p["name"]
        assert (math.isclose(p["min"], lo, rel_tol=1e-5), math.isclose(p["max"], hi, rel_tol=1e-5)) \
            == (True, True), p["name"]
        assert p["unit"] and p["description"], p["name"]
    text = {p["name"]: p for p in slabtrack.parameters() if p["kind"] == "text"}
    assert text["settlement.pattern"]["default"] == "partial"
    assert "modal" in text["numerics.discretization"]["choices"]


def test_solve_equals_the_program(slabtrack_bin, tmp_path):
    columns, series, summary = cli_solve(slabtrack_bin, tmp_path / "cli")
    r = slabtrack.solve(set=SET)
    assert r.columns == columns
    for name in columns:
        a = r[name]
        assert isinstance(a, np.ndarray) and a.dtype == np.float64, name
        np.testing.assert_array_equal(a, series[name], err_msg=name)
    assert_same_summary(r.summary, summary)
    assert r.summary["steps"] == len(r["time"]) - 1


def test_a_scenario_as_file_text_or_dict_is_the_same(slabtrack_bin, tmp_path):
    text = "[settlement]\npattern = \"contact\"\nwavelength = 10\n[subgrade]\nstiffness = 2e8\n"
    path = tmp_path / "s.toml"
    path.write_text(text)
    _, series, summary = cli_solve(slabtrack_bin, tmp_path / "cli", str(path))
    runs = [
        slabtrack.solve(path, set=SET),
        slabtrack.solve(str(path), set=SET_ITEMS),
        slabtrack.solve(text, set=SET),
        slabtrack.solve({"settlement": {"pattern": "contact", "wavelength": 10},
                         "subgrade.stiffness": 2e8}, set=SET),
    ]
    for r in runs:
        np.testing.assert_array_equal(r["wheel[1].F"], series["wheel[1].F"])
        assert_same_summary(r.summary, summary)
    assert summary["pattern"] == "contact"


def test_refusals_are_exceptions_naming_the_parameter():
    with pytest.raises(slabtrack.ParameterError, match=r"vehicle.speed = 1000000 m/s: must be in "
                                                       r"\[0, 150\]") as e:
        slabtrack.solve(set={"vehicle.speed": 1e6})
    assert e.value.name == "vehicle.speed"
    with pytest.raises(slabtrack.ParameterError, match="did you mean `vehicle.speed`") as e:
        slabtrack.solve(set={"vehicle.sped": 80})
    assert e.value.name == "vehicle.sped"
    with pytest.raises(slabtrack.ParameterError, match="must be a whole number") as e:
        slabtrack.solve({"numerics": {"rail_modes": 10.5}})
    assert e.value.name == "numerics.rail_modes"
    with pytest.raises(slabtrack.ScenarioError, match="No such file"):
        slabtrack.solve("no/such/scenario.toml")
    with pytest.raises(slabtrack.ScenarioError):
        slabtrack.solve("[settlement\nwavelength = 1")
    # A passage that cannot run at all (one contact iteration on the modal track without a
    # fallback) is a SolveError, not a crash.
    with pytest.raises(slabtrack.SolveError):
        slabtrack.solve(set={**SET, "numerics.discretization": "modal",
                             "numerics.max_iterations": 1, "numerics.rail_modes": 120})
    with pytest.raises(slabtrack.StudyError, match="--wavelength"):
        slabtrack.studies.allowable({"wavelength": "-3"})
    with pytest.raises(slabtrack.StudyError, match="no_such_option|no-such-option"):
        slabtrack.studies.scope({"no_such_option": 1})
    assert issubclass(slabtrack.ParameterError, slabtrack.ScenarioError)
    assert all(issubclass(c, slabtrack.Error) for c in
               (slabtrack.ScenarioError, slabtrack.SolveError, slabtrack.StudyError))


def test_solve_releases_the_gil():
    """Another Python thread keeps running while a passage is computed."""
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.05)
    start = time.perf_counter()
    slabtrack.solve(set=SET)
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # At 1 ms per tick the thread ticks many times during a passage of several 0.1 s; with
    # the GIL held it could not tick at all.
    assert end - start > 0.1
    assert len(during) > 0.2 * (end - start) / 0.001, (len(during), end - start)


SCOPE = {"wavelength": "5", "depth": "0.1e-3,3e-3", "speed": "300", "resolution": 0.3,
         "threads": 2, "set": SET_ITEMS + ["numerics.rail_modes=120"]}


def test_a_plan_driven_by_hand_equals_run_and_its_cases_pickle():
    by_hand = slabtrack.studies.scope(SCOPE)
    batches = 0
    while (batch := by_hand.next_batch()):
        batch = pickle.loads(pickle.dumps(batch))
        results = [slabtrack.studies.run_case(c) for c in reversed(batch)][::-1]
        by_hand.feed(pickle.loads(pickle.dumps(results)))
        batches += 1
    assert batches >= 2  # the grid, then a search round
    with pytest.raises(slabtrack.StudyError):
        by_hand.feed([])
    at_once = slabtrack.studies.scope(SCOPE)
    with pytest.raises(slabtrack.StudyError, match="pending"):
        at_once.result()
    at_once.run()
    a, b = by_hand.result(), at_once.result()
    assert a["boundaries"] == b["boundaries"]
    strip = lambda cs: [{k: v for k, v in c.items() if k not in ("partial", "contact", "gapped")}
                        for c in cs]  # noqa: E731
    assert strip(a["cases"]) == strip(b["cases"])
    for x, y in zip(a["cases"], b["cases"]):
        for p in ("partial", "contact", "gapped"):
            if x[p] is not None and "wall_s" in x[p]:
                x[p].pop("wall_s"), y[p].pop("wall_s")
            assert x[p] == y[p]


def test_fmu_path(fmu_dir):
    p = slabtrack.fmu_path("SlabTrack", fmi=3)
    assert p == fmu_dir / "SlabTrack-fmi3.fmu" and p.is_file()
    assert slabtrack.fmu_path("RailVehicle", fmi=2).name == "RailVehicle-fmi2.fmu"
    with pytest.raises(FileNotFoundError, match="slabtrack fmu build"):
        slabtrack.fmu_path("NoSuchModel")
    with pytest.raises(ValueError):
        slabtrack.fmu_path("SlabTrack", fmi=1)


def test_the_fmpy_example_verifies_the_fmu(fmu_dir):
    """examples/verify_with_fmpy.py: SlabTrack under fmpy against `slabtrack.solve`, within the
    script's own bound of 1e-6 of the static load (measured 1.7e-11)."""
    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "verify_with_fmpy.py"
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    worst = float(re.search(r"max \|ΔF\| / P0 = (\S+)", proc.stdout)[1])
    assert worst < 1e-6
