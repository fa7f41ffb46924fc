"""The studies of `slabtrack scope` and `slabtrack allowable` on a dask.distributed cluster.

The search is the Rust library's (the Python package `slabtrack`): a plan hands out its cases
batch by batch (`plan.next_batch()`), each case is one task (`slabtrack.studies.run_case`, the
passages in the worker's process, no program started), the results go back to the plan
(`plan.feed`) until it is complete. Cases and results are plain dicts, so tasks are pure
functions of their arguments: a task lost with its worker is run again elsewhere.

    python -m slabtrack_dask --scheduler tcp://host:8786 --wavelength 5,10,20 --out out/scope
    python -m slabtrack_dask.allowable --scheduler tcp://host:8786 --wavelength 10 --out out/a

Without `--scheduler` a LocalCluster with one single-threaded worker process per core is
started. The request's `threads` (the sections of a search round, as `--threads` sets them for
the command) is the cluster's threads unless given, and a scenario file must be readable at the
same path on every worker.
"""

from __future__ import annotations

from typing import Any, Mapping, Optional

import slabtrack
from slabtrack.studies import run_case


def cluster_threads(client) -> int:
    """The threads of the cluster's workers."""
    return max(1, sum(client.nthreads().values()))


def drive(client, plan, retries: int = 2, progress=None):
    """Runs `plan` on `client`'s cluster, one batch after the other, every case of a batch a
    task (`retries` more tries for a task whose worker died); returns the plan, complete."""
    while (batch := plan.next_batch()):
        futures = client.map(run_case, batch, pure=False, retries=retries)
        plan.feed(client.gather(futures))
        if progress is not None:
            progress(len(batch))
    return plan


def _request(client, request: Mapping[str, Any], threads: Optional[int]) -> dict:
    r = dict(request)
    if r.get("threads") is None:
        r["threads"] = threads or cluster_threads(client)
    return r


def scope(client, request: Mapping[str, Any], threads: Optional[int] = None):
    """The scope sweep of `request` (the options of `slabtrack scope`) on the cluster."""
    return drive(client, slabtrack.studies.scope(_request(client, request, threads)))


def allowable(client, request: Mapping[str, Any], threads: Optional[int] = None):
    """The allowable map of `request` (the options of `slabtrack allowable`) on the cluster."""
    return drive(client, slabtrack.studies.allowable(_request(client, request, threads)))


__all__ = ["allowable", "cluster_threads", "drive", "scope"]
