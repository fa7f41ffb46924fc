"""The two Rust examples give the command line's results number for number: the passage run
through the model's library API (`examples/passage.rs`) and the co-simulation master embedded in
a program of its own (`fmu-build/cosim/examples/embed_master.rs`), against the stored reference
series of `slabtrack solve` and `slabtrack cosim` (tests/reference/, see
test_reference_series.py). `cargo test --release --workspace` builds both examples; they are
built here if missing."""

import re
import subprocess

import numpy as np

from conftest import DEFAULT_SSD, RELEASE, ROOT, read_timeseries
from test_reference_series import REFERENCE, assert_same

EXAMPLES = RELEASE / "examples"


def example(name: str, package: str):
    exe = EXAMPLES / name
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", package, "--example", name],
                       cwd=ROOT, check=True)
    return exe


def peak(text: str) -> float:
    m = re.search(r"peak wheel force (\S+) N", text)
    assert m, text
    return float(m.group(1))


def test_the_passage_example_sees_the_rows_of_slabtrack_solve():
    proc = subprocess.run([example("passage", "slabtrack")], cwd=ROOT, check=True,
                          capture_output=True, text=True)
    ref = read_timeseries(REFERENCE / "solve-default.csv")
    forces = [n for n in ref.dtype.names if re.fullmatch(r"wheel\[\d+\]\.F", n)]
    assert forces
    assert proc.stdout.startswith(f"{len(ref)} rows;"), proc.stdout
    # Bit for bit: the example prints the shortest round-trip form of the largest force.
    assert peak(proc.stdout) == max(float(np.max(ref[n])) for n in forces), proc.stdout


def test_the_embedded_master_records_the_rows_of_slabtrack_cosim(fmu_dir, tmp_path):
    out = tmp_path / "embedded.csv"
    proc = subprocess.run(
        [example("embed_master", "slabtrack-cosim"), DEFAULT_SSD, "0.05", out],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    new = read_timeseries(out)
    assert_same(new, read_timeseries(REFERENCE / "cosim-default-50ms.csv"), "embedded master")
    forces = [n for n in new.dtype.names if re.fullmatch(r"wheel\[\d+\]\.F", n)]
    assert peak(proc.stdout) == max(float(np.max(new[n])) for n in forces), proc.stdout


def test_the_worked_example_prints_the_allowable_depths(slabtrack_bin, tmp_path):
    """`examples/how_deep.py` answers "how deep may a 10 m trough be at 350 km/h" with the depths
    `slabtrack allowable` wrote for its scenario, under both patterns."""
    import json
    import sys

    proc = subprocess.run([sys.executable, ROOT / "examples" / "how_deep.py", "--out", tmp_path],
                          cwd=ROOT, check=True, capture_output=True, text=True)
    doc = json.loads((tmp_path / "allowable.json").read_text())
    by = {e["pattern"]: e for e in doc["entries"]}
    assert by["partial"]["wavelength_m"] == 10.0
    assert abs(by["partial"]["speed_kmh"] - 350.0) < 1e-9
    for pattern in ("partial", "contact"):
        e = by[pattern]
        assert e["status"] == "found"
        assert f"at most {e['depth_mm']:.2f} mm deep" in proc.stdout, proc.stdout
    print(proc.stdout)


def test_the_roll_car_scenario_runs_on_two_rails(slabtrack_bin, tmp_path):
    """`examples/roll_solve.toml` (the roll car on two rails over a one-sided trough with a
    cross-level irregularity) runs through `slabtrack solve`: eight wheels, each wheelset's slab
    and base roll and the carbody's roll in timeseries.csv, the wheel forces' extremes per rail in
    summary.json equal to the columns' (odd wheels on the left rail, even on the right), the two
    rails' wheel forces differing and the base rolling; the structure's peaks and their static
    values in summary.json (over both rails and both edges) finite, each the largest of its
    column, and envelope.csv written."""
    import json

    subprocess.run([slabtrack_bin, "solve", ROOT / "examples" / "roll_solve.toml",
                    "--out", tmp_path], cwd=ROOT, check=True, capture_output=True)
    ts = read_timeseries(tmp_path / "timeseries.csv")
    summary = json.loads((tmp_path / "summary.json").read_text())
    left = np.array([ts[f"wheel[{k}].F"] for k in (1, 3, 5, 7)])
    right = np.array([ts[f"wheel[{k}].F"] for k in (2, 4, 6, 8)])
    assert summary["wheel_force_max_N_left"] == float(left.max())
    assert summary["wheel_force_max_N_right"] == float(right.max())
    assert summary["wheel_force_min_N_left"] == float(left.min())
    assert summary["wheel_force_min_N_right"] == float(right.min())
    p0 = summary["static_wheel_load_N"]
    assert np.max(np.abs(left - right)) > 0.01 * p0
    for j in range(1, 5):
        assert f"wheelset[{j}].slab_roll" in ts.dtype.names
        assert np.max(np.abs(ts[f"wheelset[{j}].base_roll"])) > 1e-6
    assert np.max(np.abs(ts["carbody.roll"])) > 0.0
    for key, column in [("rail_stress_max_Pa", "track.rail_stress_max"),
                        ("fastener_tension_max_N", "track.fastener_tension_max"),
                        ("slab_stress_max_Pa", "track.slab_stress_max"),
                        ("base_stress_max_Pa", "track.base_stress_max"),
                        ("mortar_pressure_max_Pa", "track.mortar_pressure_max"),
                        ("void_gap_max_m", "zone.void_gap")]:
        assert np.isfinite(summary["static_" + key]), key
        assert summary[key] == float(ts[column].max()), key
    assert (tmp_path / "envelope.csv").exists()
