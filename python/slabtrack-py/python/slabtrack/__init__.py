"""slabtrack: the vehicle – CRTS I slab track – subgrade dynamics model, from Python.

The package is a thin layer over the Rust library (the extension module `slabtrack._slabtrack`):

- `parameters()`: the parameter registry (name, kind, unit, default, range, description);
- `solve(scenario=None, set=None)`: one passage of the monolithic solver, as
  `slabtrack solve` runs it, its columns as numpy arrays and its summary as `summary.json` has it;
- `slabtrack.studies`: the scope and allowable studies as plans any scheduler drives;
- `fmu_path(name, fmi=3)`: the FMUs that `slabtrack fmu build` packaged.

Refusals are exceptions: `ParameterError` (a parameter, `.name` as written, its valid range in
the message), `ScenarioError`, `SolveError`, `StudyError`, all `slabtrack.Error`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional, Union

from . import _slabtrack
from ._slabtrack import (
    Error,
    ParameterError,
    Result,
    ScenarioError,
    SolveError,
    StudyError,
    parameters,
    solve,
)
from . import studies

__version__ = _slabtrack.VERSION

#: The FMUs `slabtrack fmu build` packages (`fmu_path` takes these names).
FMUS = (
    "SlabTrack",
    "RailVehicle",
    "SlabTrackForce",
    "RailVehicleForce",
    "SlabTrackForceTwoRail",
    "RailVehicleRoll",
)


def fmu_dirs() -> list[Path]:
    """Where `fmu_path` looks, in order: `$SLABTRACK_FMU_DIR`, then `target/fmu/` of the
    workspace this package was built in (where `slabtrack fmu build` writes)."""
    dirs = []
    if os.environ.get("SLABTRACK_FMU_DIR"):
        dirs.append(Path(os.environ["SLABTRACK_FMU_DIR"]))
    dirs.append(Path(_slabtrack.BUILD_ROOT).resolve() / "target" / "fmu")
    return dirs


def fmu_path(name: str, fmi: int = 3) -> Path:
    """The path of the packaged FMU `name` (`SlabTrack`, `RailVehicle`, …) for FMI `fmi`
    (2 or 3): `NAME-fmi3.fmu` in the first of `fmu_dirs()` that has it."""
    if fmi not in (2, 3):
        raise ValueError(f"fmi = {fmi!r}: 2 or 3")
    file = f"{name}-fmi{fmi}.fmu"
    for d in fmu_dirs():
        if (d / file).is_file():
            return d / file
    looked = ", ".join(str(d) for d in fmu_dirs())
    raise FileNotFoundError(
        f"{file}: not in {looked}; `slabtrack fmu build` packages the FMUs into target/fmu/ "
        "(or set SLABTRACK_FMU_DIR)"
    )


__all__ = [
    "Error",
    "FMUS",
    "ParameterError",
    "Result",
    "ScenarioError",
    "SolveError",
    "StudyError",
    "fmu_dirs",
    "fmu_path",
    "parameters",
    "solve",
    "studies",
]
