"""The allowable map on a dask LocalCluster (2 single-threaded worker processes) gives the local
`slabtrack allowable` map's cases, indices and depths, loses no case when a worker is killed,
and reports a case that cannot run instead of dropping it.

The map is small (L = 10 m at 350 km/h, both patterns, 12 grid depths from 0.5 to 300 mm,
resolution 5 %) and the passages short (the vehicle starts 7.5 m before the zone and stops 1 m
past it, Δt = 2e-4 s): the machinery is under test, not the figures. Both sides run the same
program on the same numbers, so the indices must agree to round-off (1e-12 relative). The dask
map runs every passage to its end (`slabtrack solve`), so the local map it is compared with does
too (`--whole-passages`); by default the local map ends a failing passage at its break, which
gives the same map (`test_failing_passages_cut_short_give_the_same_map`).
"""

import csv
import json
import math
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

from slabtrack_dask import allowable as al  # noqa: E402
from slabtrack_dask.core import depth_grid  # noqa: E402

SETS = ["vehicle.x0=47.5", "run.run_out=1", "numerics.dt=2e-4"]
DEPTH, POINTS, RESOLUTION = "0.5e-3..300e-3", 12, 0.05
INDICES = list(al.ASSESSED) + ["subgrade_stress_probe_max_Pa", "rail_displacement_max_m"]


def local_map(slabtrack_bin, out, sets=SETS, wavelength="10", extra=("--whole-passages",)):
    cmd = [slabtrack_bin, "allowable", "--wavelength", wavelength, "--speed", "350",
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
    return local_map(slabtrack_bin, tmp_path_factory.mktemp("allowable-local"))


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def run_dask(client, slabtrack_bin, sets=SETS, wavelengths=(10.0,), seeds=()):
    return al.allowable_map(client, str(slabtrack_bin),
                            al.plan_series(list(wavelengths), [350.0], ["partial", "contact"]),
                            depth_grid(DEPTH, POINTS), resolution=RESOLUTION, sets=sets,
                            seeds=seeds)


def key(row):
    return row["pattern"], row["kind"], float(row["wavelength_m"]), float(row["depth_m"])


def assert_same(local, m):
    cases, doc = local
    ref = {key(r): r for r in cases}
    got = {key(r): r for r in al.case_rows(m)}
    assert set(got) == set(ref)
    assert len(m.cases) == len(cases)
    for k, r in ref.items():
        g = got[k]
        for col in ("error", "pass", "governing", "exceeded"):
            assert g[col] == r[col], (k, col)
        for col in INDICES:
            a, b = r[col], g[col]
            assert (a == "") == (b == ""), (k, col, a, b)
            if a:
                assert math.isclose(float(a), float(b), rel_tol=1e-12), (k, col, a, b)
    mine = al.entries_json(m)
    assert len(mine) == len(doc["entries"])
    for re, ge in zip(doc["entries"], mine):
        for f in ("pattern", "status", "governing", "bracket_mm", "grid_monotone", "rounds"):
            assert ge[f] == re[f], f
        assert ge["depth_mm"] == re["depth_mm"]


def test_the_dask_map_equals_the_local_one(local, client, slabtrack_bin, tmp_path):
    cases, doc = local
    assert {e["status"] for e in doc["entries"]} == {"found"}, doc["entries"]
    m = run_dask(client, slabtrack_bin)
    assert_same(local, m)
    columns = al.case_columns(str(slabtrack_bin))
    al.write(m, str(tmp_path), columns)
    with open(tmp_path / "cases.csv", newline="") as f:
        assert next(csv.reader(f)) == list(cases[0])
    with pytest.raises(ValueError, match="new_column"):
        al.write(m, str(tmp_path / "drift"), columns + ["new_column"])


def test_a_worker_killed_mid_map_loses_no_case(local, client, slabtrack_bin):
    result = {}

    def target():
        result["map"] = run_dask(client, slabtrack_bin)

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
    assert_same(local, result["map"])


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
    m = run_dask(client, slabtrack_bin, sets=sets)
    assert_same((cases, doc), m)


def test_the_dask_map_over_seeds_equals_the_local_one(client, slabtrack_bin, tmp_path):
    """On the Chinese spectrum with two rails per case (seeds 1 and 2, the 95th percentile):
    the dask map's per-case reduction (`over_seeds`) gives the local map's indices, verdicts
    and depths (the percentile is the same linear one on the same numbers)."""
    sets = SETS + ["irregularity.spectrum=cn-hsr"]
    local = local_map(slabtrack_bin, tmp_path / "local", sets=sets,
                      extra=["--seeds", "2", "--whole-passages"])
    assert all(e["seeds"] == [1, 2] for e in local[1]["entries"])
    m = run_dask(client, slabtrack_bin, sets=sets, seeds=[1, 2])
    assert_same(local, m)
    assert all(e["seeds"] == [1, 2] for e in al.entries_json(m))


def test_failing_passages_cut_short_give_the_same_map(local, slabtrack_bin, tmp_path):
    """A failing passage ended at the row where an index broke its limit (the default) gives
    the map of whole passages: every entry (status, depth, bracket, governing index), every
    case's verdict, and every passing case's indices to the last digit; a failing case runs
    fewer steps, and the failing case at each bracket's deep end its whole passage."""
    cases, doc = local
    cut_cases, cut_doc = local_map(slabtrack_bin, tmp_path / "cut", extra=())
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
