"""`python -m slabtrack_dask`: the scope sweep on a dask.distributed cluster (see `cli.py`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main("scope"))
