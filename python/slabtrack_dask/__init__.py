"""The settlement scope sweep of `slabtrack scope`, mapped onto a dask.distributed cluster.

Each case is one run of the `slabtrack` command line program on a worker
(`slabtrack solve --pattern P --wavelength L --depth H [--speed V] --set ... --out TMP`), read
back from its `summary.json` and the first row of its `timeseries.csv` (the static start). The
grid, the classification into scopes and the boundary search are the same as the Rust
subcommand's (`fmu-build/studies/src/scope.rs`, `search.rs`), number for number, so that both give the
same cases, scopes, peaks and boundaries.

    python -m slabtrack_dask --scheduler tcp://host:8786 --wavelength 5,10,20 --out out/scope

Without `--scheduler` a LocalCluster with one single-threaded worker process per core is
started.

`slabtrack_dask.allowable` does the same for the allowable-settlement map of `slabtrack
allowable` (`python -m slabtrack_dask.allowable`, docs/assessment.md).
"""

from .core import (
    BOUNDARIES,
    Bracket,
    Located,
    bracket,
    classify,
    depth_grid,
    locate,
    parse_list,
    rounds_needed,
    section_points,
)
from .runner import run_pattern
from .sweep import Series, Sweep, case_columns, plan_series, sweep

__all__ = [
    "BOUNDARIES",
    "Bracket",
    "Located",
    "Series",
    "Sweep",
    "bracket",
    "case_columns",
    "classify",
    "depth_grid",
    "locate",
    "parse_list",
    "plan_series",
    "rounds_needed",
    "run_pattern",
    "section_points",
    "sweep",
]
