"""The scope sweep on a dask LocalCluster (2 single-threaded worker processes, every case a
task through the Python package `slabtrack`) writes the files of the local `slabtrack scope`
sweep, and loses no case when a worker is killed.

The grid is small (L = 5 m; H = 0.1, 0.5, 3, 30 mm) and the passages short (the vehicle starts
7.5 m before the zone and stops 1 m past it, Δt = 2e-4 s, 120 rail modes): the machinery is
under test, not the figures. Both sides run the same library on the same numbers, so every
number of cases.csv and boundaries.json must agree to round-off (1e-12 relative), the wall
times aside."""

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

SETS = ["vehicle.x0=50", "run.run_out=1", "numerics.dt=2e-4", "numerics.rail_modes=120"]
REQUEST = {"wavelength": "5", "depth": "0.1e-3,0.5e-3,3e-3,30e-3", "speed": "300",
           "resolution": 0.1, "set": SETS}


@pytest.fixture(scope="module")
def local(slabtrack_bin, tmp_path_factory):
    """The reference: `slabtrack scope` on this machine, 2 threads."""
    out = tmp_path_factory.mktemp("scope-local")
    cmd = [slabtrack_bin, "scope", "--wavelength", REQUEST["wavelength"], "--depth",
           REQUEST["depth"], "--speed", REQUEST["speed"], "--resolution",
           str(REQUEST["resolution"]), "--threads", "2"]
    for s in SETS:
        cmd += ["--set", s]
    subprocess.run(cmd + ["--out", out], check=True, capture_output=True)
    return out


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def assert_same(local, out):
    assert_same_csv(local / "cases.csv", out / "cases.csv")
    assert_same_json(json.loads((local / "boundaries.json").read_text()),
                     json.loads((out / "boundaries.json").read_text()))


def test_the_dask_sweep_writes_the_local_sweeps_files(local, client, tmp_path):
    with open(local / "cases.csv", newline="") as f:
        scopes = {r["scope"] for r in csv.DictReader(f) if r["kind"] == "grid"}
    # The grid spans all three scopes, so both boundaries are searched.
    assert scopes == {"contact", "partial", "gapped"}, scopes
    plan = slabtrack_dask.scope(client, REQUEST)
    assert plan.next_batch() is None
    plan.write(tmp_path)
    assert_same(local, tmp_path)


def test_a_worker_killed_mid_sweep_loses_no_case(local, client, tmp_path):
    result = {}

    def target():
        result["plan"] = slabtrack_dask.scope(client, REQUEST)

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
    assert thread.is_alive(), "the sweep ended before the kill"
    thread.join(timeout=300)
    assert not thread.is_alive()
    # The nanny restarted the worker: a new process took over.
    client.wait_for_workers(2, timeout=60)
    assert before[victim] not in client.run(os.getpid).values()
    result["plan"].write(tmp_path)
    assert_same(local, tmp_path)
