"""Comparing a study's files written two ways (the command, the dask cluster): every number to
round-off (1e-12 relative), every text exactly, the wall times aside."""

import csv
import math

# What depends on the machine and the scheduling, not on the numbers.
TIMING = {"wall_s"}


def same_number(a: float, b: float) -> bool:
    return a == b or math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)


def assert_same_csv(a, b):
    with open(a, newline="") as f:
        ra = list(csv.reader(f))
    with open(b, newline="") as f:
        rb = list(csv.reader(f))
    assert ra[0] == rb[0], "the columns differ"
    assert len(ra) == len(rb), (len(ra), len(rb))
    skip = {j for j, c in enumerate(ra[0]) if c in TIMING}
    for i, (x, y) in enumerate(zip(ra[1:], rb[1:]), 1):
        for j, (u, v) in enumerate(zip(x, y)):
            if j in skip or u == v:
                continue
            try:
                ok = same_number(float(u), float(v))
            except ValueError:
                ok = False
            assert ok, (a.name, i, ra[0][j], u, v)


def assert_same_json(a, b, path="$"):
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), (path, sorted(set(a) ^ set(b)))
        for k in a:
            if k not in TIMING:
                assert_same_json(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_json(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert same_number(float(a), float(b)), (path, a, b)
    else:
        assert a == b, (path, a, b)
