"""The engineering indices of summary.json against an independent computation from
timeseries.csv, and the allowable-settlement map against `slabtrack solve` (docs/assessment.md).

The indices are recomputed here from the columns and the scenario's parameters alone: P0 from
the vehicle's masses, ΔP/P from the wheel forces, the carbody peak, the interface stress at the
probe from the base's displacement and velocity through the Kelvin law and the pattern's rule,
and the Sperling index (the time-domain weighted peak, and the spectrum of a record padded to a
fixed length) by numpy's FFT. The summary comes from the same rows, so agreement is to
round-off: 1e-9 relative (the CSV holds each number in its shortest round-trip form; the only
differences are in the order of summation of two FFTs, ~1e-13).
"""

import json
import math
import subprocess

import numpy as np
import pytest

from conftest import DEFAULT_SSD, ROOT, read_timeseries

G = 9.81
#: Default vehicle (docs/parameters.md): carbody, bogie, wheelset masses of the half car, kg.
P0 = G * (23900 / 4 + 1750 / 2 + 900)
#: Default subgrade and base (docs/parameters.md).
K_G, C_G, B_H = 2.85e8, 1.0e5, 1.5
PROBE_X, ZONE_CENTRE = 60.0, 60.0
REL = 1e-9

CASES = [
    # (pattern, wavelength, depth, speed km/h): the default case, a contact case, an impact case,
    # a gapped case.
    ("partial", 5.0, 0.015, 300.0),
    ("contact", 10.0, 0.007, 300.0),
    ("partial", 10.0, 0.007, 350.0),
    ("gapped", 5.0, 0.003, 300.0),
    # A wheel lifts off (ΔP/P = 1) and every assessed limit is broken.
    ("contact", 5.0, 0.15, 350.0),
]


def close(a, b, rel=REL):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def solve(slabtrack_bin, out, pattern, wavelength, depth, speed, *extra):
    cmd = [slabtrack_bin, "solve", "--pattern", pattern, "--wavelength", repr(wavelength),
           "--depth", repr(depth), "--speed", repr(speed), *extra, "--out", out]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    with open(out / "summary.json") as f:
        return json.load(f), read_timeseries(out / "timeseries.csv")


def sperling_weight(f):
    return np.where(f < 5.9, 0.325 * f**2, np.where(f < 20.0, 400.0 / f**2, 1.0))


def sperling(a, dt, record=0.0):
    """With `record` = T > 0, the spectrum of the record zero-padded to T s (its mean removed
    first): W = (Σ W_i^10)^(1/10), W_i = 0.896 (A_i³ F(f_i)/f_i)^(1/10), A_i in cm/s², over the
    lines in [0.5, 40] Hz below the Nyquist frequency. With 0, the weighted peak: the record
    followed by 60 s of zeros (to a power of two), weighted by (F(f)/f)^(1/3) up to 40 Hz,
    transformed back, W = 0.896 (max |a_w| in cm/s², over the record)^0.3."""
    if record > 0.0:
        n = max(len(a), int(round(record / dt)))
        x = np.fft.fft(a - a.mean(), n)
        f = np.arange(n) / (n * dt)
        keep = (np.arange(n) >= 1) & (np.arange(n) < (n + 1) // 2) & (f >= 0.5) & (f <= 40.0)
        amp = 2.0 * np.abs(x[keep]) / n * 100.0
        f = f[keep]
        w = 0.896 * (amp**3 * sperling_weight(f) / f) ** 0.1
        return float(np.sum(w**10) ** 0.1)
    n = len(a)
    size = 1 << int(n + math.ceil(60.0 / dt) - 1).bit_length()
    x = np.fft.rfft(a, size)
    f = np.arange(len(x)) / (size * dt)
    weight = np.zeros_like(f)
    band = (f > 0) & (f <= 40.0)
    weight[band] = np.cbrt(sperling_weight(f[band]) / f[band])
    peak = np.abs(np.fft.irfft(x * weight, size)[:n]).max()
    return float(0.896 * (100.0 * peak) ** 0.3)


def probe_stress(pattern, base_z, base_v, wavelength, depth):
    """The Kelvin layer under the probe (at the zone's centre, so inside the zone): carried
    bilaterally under `contact`, not at all under `gapped`, only while the base reaches the
    settled surface with a compressive force under `partial`."""
    x0 = ZONE_CENTRE - wavelength / 2
    s = depth / 2 * (1 - math.cos(2 * math.pi * (PROBE_X - x0) / wavelength))
    f = K_G * (base_z - s) + C_G * base_v
    if pattern == "contact":
        carried = f
    elif pattern == "gapped":
        carried = np.zeros_like(f)
    else:
        carried = np.where((base_z - s > 0) & (f > 0), f, 0.0)
    return carried / B_H


@pytest.mark.parametrize("pattern,wavelength,depth,speed", CASES)
def test_indices_recomputed_from_the_time_series(slabtrack_bin, tmp_path, pattern, wavelength,
                                                 depth, speed):
    summary, ts = solve(slabtrack_bin, tmp_path, pattern, wavelength, depth, speed)
    assert close(summary["static_wheel_load_N"], P0)
    wheels = [n for n in ts.dtype.names if n.startswith("wheel[") and n.endswith("].F")]
    assert len(wheels) == 4
    reduction = [(P0 - ts[w].min()) / P0 for w in wheels]
    for got, want in zip(summary["wheel_load_reduction"], reduction, strict=True):
        assert close(got, want), (got, want)
    assert close(summary["wheel_load_reduction_max"], max(reduction))
    assert close(summary["carbody_acc_max_ms2"], float(np.abs(ts["carbody.a"]).max()))

    sigma = probe_stress(pattern, ts["probe.base.z"], ts["probe.base.v"], wavelength, depth)
    scale = max(float(np.abs(sigma).max()), 1.0)
    assert np.all(np.abs(ts["probe.subgrade.stress"] - sigma) <= REL * scale)
    assert close(summary["subgrade_stress_probe_max_Pa"], float(sigma.max()))
    zone = ts["zone.subgrade_stress_max"]
    assert close(summary["subgrade_stress_max_Pa"], float(zone.max()))
    # The zone's peak stress is at least its mean, the support force over the zone's area.
    mean = ts["zone.support_force"] / (wavelength * B_H)
    assert np.all(zone >= mean - 1e-9 * np.abs(mean).max())

    t = ts["time"]
    dt = (t[-1] - t[0]) / (len(t) - 1)
    assert close(summary["sperling_vertical"], sperling(ts["carbody.a"], dt), 1e-9)
    if pattern == "contact" and wavelength == 10.0:
        padded, _ = solve(slabtrack_bin, tmp_path / "padded", pattern, wavelength, depth, speed,
                          "--set", "assessment.sperling_record=5")
        assert close(padded["sperling_vertical"], sperling(ts["carbody.a"], dt, 5.0), 1e-9)

    for part in ["rail", "slab", "base"]:
        assert close(summary[f"{part}_displacement_max_m"], float(ts[f"zone.{part}_z_max"].max()))
    assessment = summary["assessment"]
    limits = summary["limits"]
    beyond = [k for k, lim in limits.items() if lim is not None and summary[k] > lim]
    assert sorted(assessment["exceeded"]) == sorted(beyond)
    assert assessment["pass"] == (not beyond)
    if depth == 0.15:
        assert summary["wheel_load_reduction_max"] == 1.0
        assert sorted(beyond) == sorted(k for k, v in limits.items() if v is not None)
    print(f"{pattern} L = {wavelength} m, H = {depth * 1e3} mm, {speed} km/h: "
          f"dP/P {summary['wheel_load_reduction_max']:.4f}, a {summary['carbody_acc_max_ms2']:.4f}, "
          f"W {summary['sperling_vertical']:.4f}, sigma {summary['subgrade_stress_max_Pa']:.0f} Pa")


def test_static_interface_stress_is_the_track_weight_over_the_base_width(slabtrack_bin, tmp_path):
    """Closed form: in the static start, with the zone flat (H = 0, contact) and the train 35 m
    away, the subgrade carries the track's own weight, q = g (m_rail + m_slab·l_s/pitch +
    m_base) per metre, so the zone's support force over its length is q (to 1e-3: the base's
    bending spreads the slabs' weight across their joints; measured 4e-5), and the stress under
    the probe and the zone's peak are q/b_h within 1 % (the joints make the weight vary along a
    slab pitch; measured −0.45 % and +0.40 %)."""
    _, ts = solve(slabtrack_bin, tmp_path, "contact", 5.0, 0.0, 300.0)
    q = G * (60.64 + 2500 * 1.2 * 0.19 * 4.962 / 5.032 + 2500 * B_H * 0.3)
    row = ts[0]
    assert abs(row["zone.support_force"] / 5.0 / q - 1) < 1e-3
    for col in ("probe.subgrade.stress", "zone.subgrade_stress_max"):
        assert abs(row[col] / (q / B_H) - 1) < 0.01, (col, row[col], q / B_H)
    assert row["zone.subgrade_stress_max"] >= row["probe.subgrade.stress"]


def test_cosimulation_summary_has_the_indices(slabtrack_bin, fmu_dir, tmp_path):
    """A co-simulation's summary has ΔP/P (P0 from each wheel's force in the first row, the
    static start) and the carbody peak, recomputed from its rows, and the interface stress
    from SlabTrack's outputs `zone.subgrade_stress_max` and `probe.subgrade.stress` (to 1e-9);
    the zone's peak agrees with the monolithic run over the same 0.05 s within 0.5 % (the
    co-simulation's coupling error on the forces at the default system's step, 4.1e-4 in relative
    L2)."""
    proc = subprocess.run([slabtrack_bin, "cosim", DEFAULT_SSD, "--stop", "0.05",
                           "--out", tmp_path], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    ts = read_timeseries(tmp_path / "timeseries.csv")
    wheels = [n for n in ts.dtype.names if n.endswith("].F") and "wheel[" in n]
    reduction = [(ts[w][0] - ts[w].min()) / ts[w][0] for w in wheels]
    assert len(summary["wheel_load_reduction"]) == len(wheels)
    for got, want in zip(summary["wheel_load_reduction"], reduction, strict=True):
        assert close(got, want)
    acc = [n for n in ts.dtype.names if n.endswith("carbody.a")]
    assert close(summary["carbody_acc_max_ms2"], max(float(np.abs(ts[n]).max()) for n in acc))
    assert close(summary["subgrade_stress_max_Pa"], float(ts["zone.subgrade_stress_max"].max()))
    assert close(summary["subgrade_stress_probe_max_Pa"],
                 float(ts["probe.subgrade.stress"].max()))
    _, mono = solve(slabtrack_bin, tmp_path / "solve", "partial", 5.0, 0.015, 300.0,
                    "--set", "numerics.dt=1e-4")
    first = mono["time"] <= ts["time"][-1] + 1e-12
    want = float(mono["zone.subgrade_stress_max"][first].max())
    got = summary["subgrade_stress_max_Pa"]
    print(f"interface stress peak over 0.05 s: cosim {got:.1f} Pa, monolithic {want:.1f} Pa")
    assert abs(got / want - 1) < 5e-3


@pytest.fixture(scope="module")
def small_map(slabtrack_bin, tmp_path_factory):
    """The allowable map of one wavelength and speed (the worked example's, L = 10 m at
    350 km/h), both patterns."""
    out = tmp_path_factory.mktemp("allowable")
    proc = subprocess.run([slabtrack_bin, "allowable", "--wavelength", "10", "--speed", "350",
                           "--out", out], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "allowable.json").read_text()), out


def test_allowable_depths_are_consistent_with_solve(slabtrack_bin, small_map, tmp_path):
    """Every depth the map reports meets every limit in a `solve` at that depth, and a `solve` at
    1.05 × that depth breaks the governing index. The map's bracket is ≤ 1 % wide, so 1.05 × lies
    beyond the failing end of the bracket by at least 4 %."""
    doc, _ = small_map
    entries = doc["entries"]
    assert {e["pattern"] for e in entries} == {"partial", "contact"}
    for e in entries:
        assert e["status"] == "found", e
        lo, hi = e["bracket_mm"]
        assert hi / lo - 1 <= 0.01
        depth = e["depth_mm"] / 1e3
        at, _ = solve(slabtrack_bin, tmp_path / f"{e['pattern']}-at", e["pattern"], 10.0,
                      depth, 350.0)
        assert at["assessment"]["pass"], (e, at["assessment"])
        beyond, _ = solve(slabtrack_bin, tmp_path / f"{e['pattern']}-beyond", e["pattern"],
                          10.0, 1.05 * depth, 350.0)
        assert e["governing"] in beyond["assessment"]["exceeded"], (e, beyond["assessment"])
        print(f"{e['pattern']}: {e['depth_mm']:.3f} mm, governed by {e['governing']}")


def test_sperling_allowable_depth_converges_with_the_run_out(slabtrack_bin, tmp_path):
    """The allowable depth that the Sperling index governs (L = 20 m, contact, 300 km/h, the
    vehicle's criteria) moves by less than 2 % with the run-out from 10 to 200 m on the
    weighted peak (the index of docs/assessment.md), where the spectrum of the record as it
    stands moves it by more than 20 % (W falls as T^(-0.2) with the record's length T, and
    the depth goes as W^(1/0.3)). Each map locates its depth to 0.2 % (`--resolution 0.002`)
    on a grid of 12 depths from 5 to 100 mm."""
    def depth(run_out, *extra):
        out = tmp_path / f"r{run_out}{len(extra)}"
        proc = subprocess.run([slabtrack_bin, "allowable", "--wavelength", "20", "--speed", "300",
                               "--pattern", "contact", "--criteria", "vehicle",
                               "--depth", "5e-3..100e-3", "--points", "12",
                               "--resolution", "0.002", "--set", f"run.run_out={run_out}",
                               *extra, "--out", out], cwd=ROOT, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        (e,) = json.loads((out / "allowable.json").read_text())["entries"]
        assert e["status"] == "found", e
        return e["depth_mm"], e["governing"]

    peak = {r: depth(r) for r in (10, 30, 100, 200)}
    print("weighted peak:", peak)
    assert all(g == "sperling_vertical" for _, g in peak.values()), peak
    ref = peak[200][0]
    for r, (d, _) in peak.items():
        assert abs(d / ref - 1) < 0.02, (r, d, ref)
    # The record as it stands (any sperling_record shorter than the run).
    spectrum = {r: depth(r, "--set", "assessment.sperling_record=0.01") for r in (10, 200)}
    print("record as it stands:", spectrum)
    assert spectrum[200][0] / spectrum[10][0] - 1 > 0.2, spectrum


def test_the_shortened_lead_in_moves_no_entry_of_the_small_map(slabtrack_bin, small_map, tmp_path):
    """By default (`--lead-in 10`) each case starts 10 m before the trough instead of at the
    scenario's vehicle.x0 (22 m: 33 m before it here). Against `--lead-in scenario` every entry
    of the small map is the same to the last digit, every case run in both has the same verdict,
    and every assessed index of a passing case moves by less than 5e-3 of its limit: the moving
    start's transient, which the longer approach lets ring down, measured here at 9.0e-4 of the
    fastener tension's limit and 4.3e-4 of ΔP/P's (2e-4 or less for the others); on the
    whole map and the vehicle map it reaches 2.6e-3 (docs/assessment.md), so the bound is about
    twice the largest. The default takes 65 % of the steps (68 096 against 104 993)."""
    doc, out = small_map
    short_dir = tmp_path / "scenario"
    proc = subprocess.run([slabtrack_bin, "allowable", "--wavelength", "10", "--speed", "350",
                           "--lead-in", "scenario", "--out", short_dir],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    scenario_doc = json.loads((short_dir / "allowable.json").read_text())
    assert doc["lead_in_m"] == 10 and scenario_doc["lead_in_m"] is None
    keys = ("pattern", "status", "depth_mm", "bracket_mm", "governing", "grid_monotone",
            "passes_again_from_mm")
    for e, f in zip(doc["entries"], scenario_doc["entries"], strict=True):
        assert {k: e[k] for k in keys} == {k: f[k] for k in keys}, (e, f)

    def cases(folder):
        lines = (folder / "cases.csv").read_text().splitlines()
        head = lines[0].split(",")
        rows = (dict(zip(head, line.split(","))) for line in lines[1:])
        return {(r["pattern"], r["depth_m"]): r for r in rows}

    short, full = cases(out), cases(short_dir)
    assert short.keys() == full.keys()
    limits = {k: v for k, v in doc["limits"].items() if v}
    steps = {"short": 0, "full": 0}
    for key, a in short.items():
        b = full[key]
        assert a["pass"] == b["pass"], (key, a, b)
        steps["short"] += int(a["steps"])
        steps["full"] += int(b["steps"])
        if a["pass"] == "true":
            for k, limit in limits.items():
                assert abs(float(a[k]) - float(b[k])) < 5e-3 * limit, (key, k, a[k], b[k])
    print(steps)
    assert steps["short"] < 0.75 * steps["full"], steps


def test_allowable_files(small_map):
    """The map's CSV has one line per entry, its chart is a PNG, and no case failed."""
    doc, out = small_map
    lines = (out / "allowable.csv").read_text().splitlines()
    assert lines[0].startswith("wavelength_m,speed_kmh,pattern,status,depth_mm")
    assert len(lines) == 1 + len(doc["entries"])
    assert (out / "allowable.png").read_bytes()[1:4] == b"PNG"
    assert doc["failed_cases"] == 0


@pytest.mark.parametrize("args,message", [
    (["--pattern", "glued"], "--pattern glued"),
    (["--set", "settlement.depth=0.01"], "settlement.depth is set by the sweep"),
    (["--set", "assessment.sperling=20"], "assessment.sperling = 20: must be in [0.5, 10]"),
    (["--resolution", "0"], "--resolution 0"),
    (["--speed", "0"], "--speed 0 km/h"),
    (["--lead-in=-1"], "--lead-in -1: expected a distance in metres, at least 0"),
    (["--lead-in", "far"], "--lead-in far: expected a distance in metres, at least 0"),
])
def test_allowable_refuses_bad_input_before_any_work(slabtrack_bin, tmp_path, args, message):
    proc = subprocess.run([slabtrack_bin, "allowable", *args, "--out", tmp_path / "o"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode != 0
    assert message in proc.stderr, proc.stderr
    assert not (tmp_path / "o").exists()


def test_allowable_over_seeds_is_the_percentile_of_the_seeds_solves(slabtrack_bin, tmp_path):
    """`allowable --seeds 3 --percentile 95` on the Chinese spectrum (seeds 1, 2, 3), L = 10 m at
    350 km/h under the partial pattern: at the depth it reports, the 95th percentile (numpy's)
    of each limited index over `solve` runs with --seed 1, 2, 3 meets its limit; at 1.05 × that
    depth the governing index's percentile breaks its limit (the bracket is ≤ 1 % wide)."""
    rough = ["--set", "irregularity.spectrum=cn-hsr"]
    out = tmp_path / "map"
    proc = subprocess.run([slabtrack_bin, "allowable", "--wavelength", "10", "--speed", "350",
                           "--pattern", "partial", "--seeds", "3", "--points", "40", *rough,
                           "--out", out], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    (e,) = json.loads((out / "allowable.json").read_text())["entries"]
    assert e["status"] == "found" and e["seeds"] == [1, 2, 3] and e["percentile"] == 95.0, e
    depth = e["depth_mm"] / 1e3

    def percentiles(d, name):
        runs = [solve(slabtrack_bin, tmp_path / f"{name}-{seed}", "partial", 10.0, d, 350.0,
                      *rough, "--seed", str(seed))[0] for seed in (1, 2, 3)]
        limits = runs[0]["limits"]
        return {k: float(np.percentile([r[k] for r in runs], 95)) for k, lim in limits.items()
                if lim is not None}, limits

    at, limits = percentiles(depth, "at")
    assert all(at[k] <= limits[k] for k in at), (e, at)
    beyond, _ = percentiles(1.05 * depth, "beyond")
    governing = e["governing"]
    assert beyond[governing] > limits[governing], (e, beyond)
    print(f"{e['depth_mm']:.3f} mm over 3 seeds (95th percentile), governed by {governing}: "
          f"{at[governing]:.4f} at it, {beyond[governing]:.4f} at 1.05x")


def test_allowable_seeds_need_a_sampled_irregularity(slabtrack_bin, tmp_path):
    proc = subprocess.run([slabtrack_bin, "allowable", "--seeds", "4", "--out", tmp_path / "o"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode != 0
    assert "--seeds 4: irregularity.spectrum = none has no seed" in proc.stderr, proc.stderr
    assert not (tmp_path / "o").exists()
