"""The command lines of `python -m slabtrack_dask` (scope) and `python -m
slabtrack_dask.allowable`: the options of `slabtrack scope` / `slabtrack allowable` (passed
through as the request, so their defaults and refusals are the command's) plus the cluster's."""

from __future__ import annotations

import argparse
import os
import sys

import slabtrack


def main(study: str, argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m slabtrack_dask" + (".allowable" if study == "allowable" else ""),
        description=f"slabtrack {study} on a dask.distributed cluster; the scenario file (read "
        f"by every worker) and every other option are `slabtrack {study}`'s (`slabtrack {study} "
        "--help`), e.g. --wavelength 5,10 --set numerics.dt=2e-4",
    )
    ap.add_argument("--scheduler", help="scheduler address, e.g. tcp://10.0.0.1:8786")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="workers of the LocalCluster (without --scheduler)")
    ap.add_argument("--out", default=f"out/{study}-dask")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    a, rest = ap.parse_known_args(argv)
    # The rest is the command's: [SCENARIO.toml] --NAME VALUE | --NAME=VALUE | --FLAG.
    request = {"scenario": None, "set": a.set}
    i = 0
    while i < len(rest):
        opt = rest[i]
        if not opt.startswith("--"):
            if request["scenario"] is not None:
                ap.error(f"{opt}: one scenario file at most; options are --NAME VALUE")
            request["scenario"] = opt
            i += 1
            continue
        key, eq, value = opt[2:].partition("=")
        key = key.replace("-", "_")
        if eq:
            request[key] = value
            i += 1
        elif i + 1 < len(rest) and not rest[i + 1].startswith("--"):
            request[key] = rest[i + 1]
            i += 2
        else:
            request[key] = True
            i += 1
    make = slabtrack.studies.scope if study == "scope" else slabtrack.studies.allowable
    from distributed import Client, LocalCluster

    from . import cluster_threads, drive

    if a.scheduler:
        client, cluster = Client(a.scheduler), None
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    try:
        request.setdefault("threads", str(cluster_threads(client)))
        try:
            plan = make(request)
        except slabtrack.StudyError as e:
            print(f"slabtrack_dask: {e}", file=sys.stderr)
            return 2
        drive(client, plan)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    plan.write(a.out)
    result = plan.result()
    for e in result.get("entries", result.get("boundaries", [])):
        depth = "-" if e["depth_m"] is None else f"{e['depth_m'] * 1e3:.3f} mm"
        what = e.get("pattern") or e.get("boundary")
        said = " ".join(x for x in (e.get("status"), depth, e.get("governing")) if x)
        print(f"L = {e['wavelength_m']} m, {e['speed_kmh']} km/h, {what}: {said}")
    print(f"{len(result['cases'])} cases -> {a.out}")
    return 0
