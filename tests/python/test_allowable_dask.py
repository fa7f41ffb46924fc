"""The allowable map on a dask LocalCluster (2 single-threaded worker processes, every case a
task through the Python package `slabtrack`) writes the local `slabtrack allowable` map's
files, loses no case when a worker is killed, and reports a case that cannot run instead of
dropping it.

The map is small (L = 10 m at 350 km/h, both patterns, 12 grid depths from 0.5 to 300 mm,
resolution 5 %) and the passages short (the vehicle starts 7.5 m before the zone and stops 1 m
past it, Δt = 2e-4 s): the machinery is under test, not the figures. Both sides run the same
library on the same numbers, so every number of cases.csv, allowable.csv and allowable.json must
agree to round-off (1e-12 relative), the wall times aside. By default a failing passage ends
at its break, which gives the map of whole passages
(`test_failing_passages_cut_short_give_the_same_map`).
"""

import csv
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

from distributed import Client, LocalCluster  # noqa: E402

import slabtrack_dask  # noqa: E402
from maps import assert_same_csv, assert_same_json  # noqa: E402

SETS = ["vehicle.x0=47.5", "run.run_out=1", "numerics.dt=2e-4"]
DEPTH, POINTS, RESOLUTION = "0.5e-3..300e-3", 12, 0.05
INDICES = ["wheel_load_reduction_max", "carbody_acc_max_ms2", "sperling_vertical",
           "subgrade_stress_max_Pa", "rail_stress_max_Pa", "fastener_tension_max_N",
           "slab_stress_max_Pa", "base_stress_max_Pa", "mortar_pressure_max_Pa",
           "mortar_tension_max_Pa", "subgrade_stress_probe_max_Pa", "rail_displacement_max_m"]


def local_map(slabtrack_bin, out, sets=SETS, extra=()):
    cmd = [slabtrack_bin, "allowable", "--wavelength", "10", "--speed", "350",
           "--depth", DEPTH, "--points", str(POINTS), "--resolution", str(RESOLUTION),
           "--threads", "2", *extra]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd + ["--out", out], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    with open(out / "cases.csv", newline="") as f:
        cases = list(csv.DictReader(f))
    return cases, json.loads((out / "allowable.json").read_text())


@pytest.fixture(scope="module")
def local(slabtrack_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp("allowable-local")
    return out, local_map(slabtrack_bin, out)


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def request(sets=SETS, **more):
    return {"wavelength": "10", "speed": 350, "depth": DEPTH, "points": POINTS,
            "resolution": RESOLUTION, "set": sets, **more}


def assert_same(local_dir, out):
    for f in ("cases.csv", "allowable.csv"):
        assert_same_csv(local_dir / f, out / f)
    assert_same_json(json.loads((local_dir / "allowable.json").read_text()),
                     json.loads((out / "allowable.json").read_text()))


def test_the_dask_map_writes_the_local_maps_files(local, client, tmp_path):
    local_dir, (cases, doc) = local
    assert {e["status"] for e in doc["entries"]} == {"found"}, doc["entries"]
    plan = slabtrack_dask.allowable(client, request())
    plan.write(tmp_path)
    assert_same(local_dir, tmp_path)
    result = plan.result()
    assert [e["status"] for e in result["entries"]] == [e["status"] for e in doc["entries"]]
    assert len(result["cases"]) == len(cases)


def test_a_worker_killed_mid_map_loses_no_case(local, client, tmp_path):
    local_dir, _ = local
    result = {}

    def target():
        result["plan"] = slabtrack_dask.allowable(client, request())

    before = client.run(os.getpid)
    thread = threading.Thread(target=target)
    thread.start()
    victim = None
    deadline = time.monotonic() + 60
    while victim is None and time.monotonic() < deadline:
        busy = [w for w, tasks in client.processing().items() if tasks]
        if busy:
            victim = busy[0]
        else:
            time.sleep(0.05)
    assert victim is not None, "no task ever ran"
    os.kill(before[victim], signal.SIGKILL)
    assert thread.is_alive(), "the map ended before the kill"
    thread.join(timeout=300)
    assert not thread.is_alive()
    client.wait_for_workers(2, timeout=60)
    assert before[victim] not in client.run(os.getpid).values()
    result["plan"].write(tmp_path)
    assert_same(local_dir, tmp_path)


def test_a_case_that_cannot_run_is_reported(client, slabtrack_bin, tmp_path):
    """A case whose run fails is recorded with its message by both programs and left out of the
    brackets, never dropped: the modal discretization has no contact fallback, so with one
    contact iteration allowed every partial-pattern passage fails in its static start, while
    the contact pattern runs as long as no wheel lifts off (a wheel's contact is an iterated
    set too). The partial entry is then `unknown`, the contact one is found as usual."""
    sets = SETS + ["numerics.discretization=modal", "numerics.max_iterations=1",
                   "numerics.rail_modes=120"]
    cases, doc = local_map(slabtrack_bin, tmp_path / "local", sets=sets)
    bad = [r for r in cases if r["pattern"] == "partial"]
    assert len(bad) == POINTS and all(r["error"] for r in bad), bad[:1]
    assert any(not r["error"] for r in cases if r["pattern"] == "contact")
    status = {e["pattern"]: e["status"] for e in doc["entries"]}
    assert status == {"partial": "unknown", "contact": "found"}
    partial = next(e for e in doc["entries"] if e["pattern"] == "partial")
    assert len(partial["failed_cases"]) == POINTS
    assert doc["failed_cases"] == sum(bool(r["error"]) for r in cases)
    plan = slabtrack_dask.allowable(client, request(sets))
    plan.write(tmp_path / "dask")
    assert_same(tmp_path / "local", tmp_path / "dask")


def test_the_dask_map_over_seeds_equals_the_local_one(client, slabtrack_bin, tmp_path):
    """On the Chinese spectrum with two rails per case (seeds 1 and 2, the 95th percentile)."""
    sets = SETS + ["irregularity.spectrum=cn-hsr"]
    _, doc = local_map(slabtrack_bin, tmp_path / "local", sets=sets, extra=["--seeds", "2"])
    assert all(e["seeds"] == [1, 2] for e in doc["entries"])
    plan = slabtrack_dask.allowable(client, request(sets, seeds=2))
    plan.write(tmp_path / "dask")
    assert_same(tmp_path / "local", tmp_path / "dask")


def key(row):
    return row["pattern"], row["kind"], float(row["wavelength_m"]), float(row["depth_m"])


def test_failing_passages_cut_short_give_the_same_map(local, slabtrack_bin, tmp_path):
    """A failing passage ended at the row where an index broke its limit (the default) gives
    the map of whole passages: every entry (status, depth, bracket, governing index), every
    case's verdict, and every passing case's indices to the last digit; a failing case runs
    fewer steps, and the failing case at each bracket's deep end its whole passage."""
    _, (cut_cases, cut_doc) = local
    cases, doc = local_map(slabtrack_bin, tmp_path / "whole", extra=("--whole-passages",))
    assert cut_doc["entries"] == doc["entries"]
    whole = {key(r): r for r in cases}
    cut = {key(r): r for r in cut_cases}
    assert set(cut) == set(whole)
    for k, r in whole.items():
        c = cut[k]
        assert (c["error"], c["pass"]) == (r["error"], r["pass"]), k
        if r["pass"] == "true":
            assert {col: c[col] for col in INDICES + ["steps"]} == \
                {col: r[col] for col in INDICES + ["steps"]}, k
        elif not r["error"]:
            assert int(c["steps"]) <= int(r["steps"]), k
    assert sum(int(c["steps"]) for c in cut_cases) < sum(int(r["steps"]) for r in cases)
