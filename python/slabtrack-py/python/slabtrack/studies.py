"""The scope and allowable studies as plans any scheduler drives.

A plan is made from a request — the options of `slabtrack scope` or `slabtrack allowable` as a
dict (`{"wavelength": "10", "speed": 350, "set": ["numerics.dt=2e-4"], "whole_passages": True}`),
the command's defaults for the rest — and hands out its cases batch by batch::

    plan = slabtrack.studies.allowable({"wavelength": "10", "speed": 350})
    while (batch := plan.next_batch()):
        plan.feed([slabtrack.studies.run_case(c) for c in batch])
    result = plan.result()

The search itself (grid, brackets, k-section, retries) is the Rust library's; the caller only
runs the cases of a batch, in any order and anywhere: cases and results are plain dicts, so a
cluster may ship them (`slabtrack_dask`). `plan.run()` runs the whole study on this machine's
threads instead, `plan.write(dir)` writes the files the command writes.
"""

from ._slabtrack import AllowablePlan, ScopePlan, allowable, run_case, scope

__all__ = ["AllowablePlan", "ScopePlan", "allowable", "run_case", "scope"]
