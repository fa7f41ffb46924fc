"""`python -m slabtrack_dask.allowable`: the allowable-settlement map on a dask.distributed
cluster (see `cli.py`); `slabtrack_dask.allowable(client, request)` from Python."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main("allowable"))
