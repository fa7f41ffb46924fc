"""Shared fixtures and helpers: locate the built binaries and FMUs (building them if missing), run
the monolithic solver and the co-simulation master once per session, read their CSV output."""

import os
import pathlib
import subprocess
import sys
import sysconfig

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TARGET = ROOT / "target" / "release"
RELEASE = TARGET
FMU_DIR = ROOT / "target" / "fmu"
LIBRARIES = ["libslabtrack_fmu.so", "librailvehicle_fmu.so"]
DEFAULT_SSD = ROOT / "examples" / "default.ssd"
#: Static wheel load of the default vehicle (docs/parameters.md), N.
STATIC_WHEEL_LOAD = 76027.5
#: Time step of the monolithic reference runs and the communication step of the accuracy tests,
#: s: finer than the solver's default (5e-4 s), so that it is the co-simulation's error that
#: shows.
DT = 1e-4


def build_fmus() -> pathlib.Path:
    """Brings the workspace's release build up to date (a no-op after `cargo test --release`
    except for linking the FMU libraries, which the tests do not build) and packages
    target/fmu/*.fmu (packaging is cheap): never a stale FMU."""
    exe = RELEASE / "slabtrack"
    subprocess.run(["cargo", "build", "--release", "--workspace"], cwd=ROOT, check=True)
    assert exe.exists() and all((RELEASE / lib).exists() for lib in LIBRARIES)
    subprocess.run([exe, "fmu", "build"], cwd=ROOT, check=True, capture_output=True)
    return FMU_DIR


@pytest.fixture(scope="session")
def slabtrack_bin() -> pathlib.Path:
    """The release `slabtrack` binary, built on first use."""
    exe = TARGET / "slabtrack"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--workspace"], cwd=ROOT, check=True
        )
    return exe


@pytest.fixture(scope="session")
def fmu_dir() -> pathlib.Path:
    """target/fmu with the four FMUs, packaged once per session."""
    return build_fmus()


def shared_libpython() -> pathlib.Path:
    """This interpreter's shared libpython, which pythonfmu's FMUs need in the process.

    Without one the tests that run pythonfmu FMUs outside Python cannot run: in CI (`CI` set)
    that fails them, so that a machine set up without it cannot pass by skipping; elsewhere they
    are skipped with the reason."""
    path = pathlib.Path(sysconfig.get_config_var("LIBDIR") or "") / (
        sysconfig.get_config_var("LDLIBRARY") or ""
    )
    if sysconfig.get_config_var("Py_ENABLE_SHARED") and path.is_file():
        return path
    reason = (
        f"this Python ({sys.executable}) has no shared libpython for pythonfmu's embedded "
        "interpreter; build it with --enable-shared (pyenv: PYTHON_CONFIGURE_OPTS=--enable-shared)"
    )
    if os.environ.get("CI"):
        pytest.fail(reason)
    pytest.skip(reason)


@pytest.fixture(scope="session")
def pythonfmu_env():
    """Environment for running pythonfmu FMUs outside Python (in `slabtrack cosim`).

    pythonfmu's binary embeds CPython and expects the interpreter's symbols in the process, so
    libpython is preloaded and the embedded interpreter is pointed at this venv."""
    libpython = shared_libpython()
    e = dict(os.environ)
    e["LD_PRELOAD"] = str(libpython)
    e["PYTHONHOME"] = sys.base_prefix
    e["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p.endswith("site-packages"))
    return e


def read_timeseries(path) -> np.ndarray:
    """A timeseries.csv as a structured array, column names kept verbatim (`wheel[1].F`)."""
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


def relative_l2(values, reference) -> float:
    """‖values − reference‖₂ / ‖reference‖₂."""
    values, reference = np.asarray(values), np.asarray(reference)
    return float(np.linalg.norm(values - reference) / np.linalg.norm(reference))


@pytest.fixture(scope="session")
def monolithic(slabtrack_bin, tmp_path_factory) -> np.ndarray:
    """The default case from the monolithic solver (`slabtrack solve`) at Δt = DT, one row per
    step."""
    out = tmp_path_factory.mktemp("solve")
    subprocess.run([slabtrack_bin, "solve", "--set", f"numerics.dt={DT}", "--out", out],
                   cwd=ROOT, check=True, capture_output=True)
    return read_timeseries(out / "timeseries.csv")


@pytest.fixture(scope="session")
def default_cosim(slabtrack_bin, fmu_dir, tmp_path_factory):
    """`slabtrack cosim` of examples/default.ssd, memoized per (algorithm, step, extrapolation)
    for the session (the extrapolation given explicitly, so that the system file's does not
    apply).

    Returns a function `(algorithm, step, extrapolation="none") -> (timeseries, completed
    process)`."""
    runs = {}

    def run(algorithm: str, step: float, extrapolation: str = "none"):
        key = (algorithm, step, extrapolation)
        if key not in runs:
            out = tmp_path_factory.mktemp(f"cosim-{algorithm}-{step:g}-{extrapolation}")
            proc = subprocess.run(
                [slabtrack_bin, "cosim", DEFAULT_SSD, "--algorithm", algorithm,
                 "--step", repr(step), "--extrapolation", extrapolation, "--out", out],
                cwd=ROOT, capture_output=True, text=True, timeout=600,
            )
            assert proc.returncode == 0, proc.stderr
            runs[key] = (read_timeseries(out / "timeseries.csv"), proc)
        return runs[key]

    return run
