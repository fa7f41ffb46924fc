"""The force coupling on two rails: SlabTrackForceTwoRail (8 wheels, wheel k on the rail
`wheel[k].rail` names, by default the left rail for odd k and the right rail for even k) and
the roll car RailVehicleRollForce on it in the bundled master (examples/roll.ssd,
examples/one_sided.ssd; docs/fmi.md, "The roll car"). Each wheel's rail is the parameter
`wheel[k].rail` (0 left, 1 right), tested here with another wheel order.

The two-rail track splits exactly into a symmetric chain, the one-rail track itself, and an
antisymmetric one (docs/model.md, "Two rails"): equal forces on the two rails at the same x load
the symmetric chain only, so each rail then is the one-rail track under those forces. That is
the independent reference of these tests: the one-rail SlabTrackForce and examples/force.ssd.
"""

import subprocess
import zipfile
from xml.etree import ElementTree

import fmpy
import numpy as np
import pytest
from fmpy import extract
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

import importers
from conftest import ROOT, STATIC_WHEEL_LOAD, read_timeseries

TWO_RAIL = "SlabTrackForceTwoRail"
WHEELS = 8


@pytest.mark.parametrize("fmi", [2, 3])
def test_two_rail_fmus_validate_and_name_each_wheels_rail(fmu_dir, fmi):
    path = fmu_dir / f"{TWO_RAIL}-fmi{fmi}.fmu"
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(path)
    variables = {v.name: v for v in md.modelVariables}
    assert variables["track.rails"].start in ("2", 2)
    for k in range(1, WHEELS + 1):
        side = "left rail (track rail 0)" if k % 2 == 1 else "right rail (track rail 1)"
        assert side in variables[f"wheel[{k}].F"].description
        # The rail is an Integer parameter, left (0) for odd k and right (1) for even k by
        # default.
        rail = variables[f"wheel[{k}].rail"]
        assert (rail.causality, rail.variability) == ("parameter", "fixed")
        assert rail.type == ("Integer" if fmi == 2 else "Int32")
        assert (int(rail.start), int(rail.min), int(rail.max)) == (1 - k % 2, 0, 1)
        assert variables[f"wheel[{k}].compliance[{WHEELS}]"].unit == "m/N"
    assert f"wheel[{WHEELS + 1}].F" not in variables
    if fmi == 3:
        with zipfile.ZipFile(path) as archive:
            root = ElementTree.fromstring(archive.read("terminalsAndIcons/terminalsAndIcons.xml"))
        terminals = {t.get("name"): t.get("description") for t in root.iter("Terminal")}
        assert len(terminals) == WHEELS
        for k in range(1, WHEELS + 1):
            side = "left" if k % 2 == 1 else "right"
            assert (f"wheel[{k}] on the {side} rail (the default of wheel[{k}].rail)"
                    in terminals[f"wheel[{k}]"])


def open_track(path, tmp_path, name):
    md = fmpy.read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log = []
    callbacks = importers._fmi2_callbacks(name, log)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, unzipdir=tmp_path / name),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    return fmu, vr, log


def test_two_rail_track_starts_in_static_equilibrium(fmu_dir, tmp_path):
    """Both wheels of each wheelset at the one-rail FMU's wheel x, all at the static load
    P0 (and 0.8 / 1.2 P0 left / right for the second run), `vehicle.speed = 0`.

    * The static compliance has the two-rail track's structure: summed over the two rails of
      a load it is the one-rail track's static compliance (the symmetric chain is that track),
      to 1e-9 of the largest entry (round-off of two sparse factorizations).
    * It is the static equilibrium: a step of 1e-3 s (ten internal steps) under the same forces
      held leaves the running surface where it started, |rail_z| < 1e-9 of the static
      deflection under a wheel (rail_z is measured from the start).
    """
    one, one_vr, _ = open_track(fmu_dir / "SlabTrackForce-fmi2.fmu", tmp_path, "one")
    one.setReal([one_vr["vehicle.speed"]], [0.0])
    x = one.getReal([one_vr[f"wheel[{a}].x"] for a in range(1, 5)])
    one.exitInitializationMode()
    c1 = np.array(one.getReal([one_vr[f"wheel[{i}].compliance[{j}]"]
                               for i in range(1, 5) for j in range(1, 5)])).reshape(4, 4)
    one.terminate()
    one.freeInstance()

    for share in (1.0, 0.8):
        forces = [STATIC_WHEEL_LOAD * (share if k % 2 == 0 else 2.0 - share)
                  for k in range(WHEELS)]
        two, vr, log = open_track(fmu_dir / f"{TWO_RAIL}-fmi2.fmu", tmp_path, f"two{share}")
        two.setReal([vr["vehicle.speed"]], [0.0])
        two.setReal([vr[f"wheel[{k + 1}].x"] for k in range(WHEELS)],
                    [x[k // 2] for k in range(WHEELS)])
        two.setReal([vr[f"wheel[{k + 1}].F"] for k in range(WHEELS)], forces)
        two.exitInitializationMode()
        c2 = np.array(two.getReal([vr[f"wheel[{i}].compliance[{j}]"]
                                   for i in range(1, WHEELS + 1)
                                   for j in range(1, WHEELS + 1)])).reshape(WHEELS, WHEELS)
        summed = c2[0::2, 0::2] + c2[0::2, 1::2]
        assert np.abs(summed - c1).max() < 1e-9 * np.abs(c1).max(), (summed, c1)
        assert np.abs(c2[1::2, 1::2] + c2[1::2, 0::2] - c1).max() < 1e-9 * np.abs(c1).max()
        # Cross-rail terms are there and smaller than the same-rail ones.
        assert 0.0 < c2[0, 1] < c2[0, 0]
        deflection = STATIC_WHEEL_LOAD * c1[0, 0]
        two.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        moved = np.abs(two.getReal([vr[f"wheel[{k}].rail_z"] for k in range(1, WHEELS + 1)]))
        print(f"left share {share}: largest |rail_z| after 1e-3 s {moved.max():.3e} m "
              f"(static deflection scale {deflection:.3e} m)")
        assert moved.max() < 1e-9 * deflection, moved
        assert not [m for _, status, m in log if status >= 3], log
        two.terminate()
        two.freeInstance()


def test_the_kinematic_track_refuses_two_rails(fmu_dir, tmp_path):
    """SlabTrack (the wheels as contact springs) with track.rails = 2 is refused in
    Initialization Mode, the message naming the parameter and the FMU that runs two rails."""
    track, vr, log = open_track(fmu_dir / "SlabTrack-fmi2.fmu", tmp_path, "kinematic")
    track.setInteger([vr["track.rails"]], [2])
    with pytest.raises(Exception):
        track.exitInitializationMode()
    assert any("track.rails" in m and "SlabTrackForceTwoRail" in m
               for _, status, m in log if status >= 3), log
    track.freeInstance()


def cosim(slabtrack_bin, ssd, out):
    subprocess.run([slabtrack_bin, "cosim", ROOT / "examples" / ssd, "--out", out],
                   check=True, capture_output=True)
    return read_timeseries(out / "timeseries.csv")


def test_the_roll_car_on_two_rails_in_the_bundled_master(slabtrack_bin, fmu_dir, tmp_path):
    """examples/roll.ssd (level trough), examples/one_sided.ssd (settlement.cross_ratio = 1)
    and examples/force.ssd (the vertical car on the one-rail track), all h = 1e-4 s, iterated.

    * Symmetric trough: the left and the right wheel of each wheelset carry the same force,
      |F_L − F_R| < 1e-6 N (measured 1.0e-9 N: the antisymmetric chain is unloaded, round-off).
    * They are the one-rail co-simulation's wheel forces once the start has died out: both
      tracks start in their steady moving state, but the one-rail start takes its derivatives
      with the wheels held at their displacement and the two-rail one with the loads held
      (docs/fmi.md), so they differ by up to 427 N in the first 0.01 s and 354 N until 0.2 s
      (2467 N and 300 N from a static two-rail start). From t = 0.2 s on the limit is
      1e-4 P0 = 7.6 N (measured 0.93 N; 0.29 N from 0.5 s), against the forces' own swing of
      some 12 kN over the trough.
    * One-sided trough: the left and right forces differ, max |F_L − F_R| > 1 % of P0
      (measured 1449 N, 1.9 %).
    * The master asks SlabTrackForceTwoRail for its envelopes along the track: roll.ssd writes
      envelope.csv and envelope.png; the static columns (the two-rail track at rest under
      gravity alone) are those of `slabtrack solve` with the roll car on two rails exactly, the
      slab's and the base's moment bands within 0.5 % of each column's largest magnitude
      (measured 0.17 % and 0.09 %: the co-simulation steps at h = 1e-4 s, the solver at
      Δt = 5e-4 s, and the bands are the largest over the steps taken).
    """
    roll = cosim(slabtrack_bin, "roll.ssd", tmp_path / "roll")
    one_sided = cosim(slabtrack_bin, "one_sided.ssd", tmp_path / "one_sided")
    force = cosim(slabtrack_bin, "force.ssd", tmp_path / "force")
    assert len(roll) == len(force) == len(one_sided)
    assert np.array_equal(roll["time"], force["time"])
    late = roll["time"] >= 0.2
    symmetric, against, swing, asymmetry = 0.0, 0.0, 0.0, 0.0
    for a in range(4):
        left, right = roll[f"wheel[{2 * a + 1}].F"], roll[f"wheel[{2 * a + 2}].F"]
        reference = force[f"wheel[{a + 1}].F"]
        symmetric = max(symmetric, np.abs(left - right).max())
        against = max(against, np.abs(left - reference)[late].max())
        swing = max(swing, np.ptp(reference[late]))
        asymmetry = max(asymmetry, np.abs(one_sided[f"wheel[{2 * a + 1}].F"]
                                          - one_sided[f"wheel[{2 * a + 2}].F"]).max())
    print(f"max |F_L - F_R| {symmetric:.3e} N; max |F_L - F_one-rail| (t >= 0.2 s) "
          f"{against:.3f} N, swing {swing:.0f} N; one-sided max |F_L - F_R| {asymmetry:.0f} N")
    assert symmetric < 1e-6
    assert against < 1e-4 * STATIC_WHEEL_LOAD
    assert swing > 5e3
    assert asymmetry > 0.01 * STATIC_WHEEL_LOAD

    assert (tmp_path / "roll" / "envelope.png").exists()
    subprocess.run([slabtrack_bin, "solve", "--set", "track.rails=2", "--set",
                    "vehicle.model=roll", "--out", tmp_path / "solve"],
                   check=True, capture_output=True)
    cosim_envelope = read_timeseries(tmp_path / "roll" / "envelope.csv")
    solve_envelope = read_timeseries(tmp_path / "solve" / "envelope.csv")
    assert cosim_envelope.dtype.names == solve_envelope.dtype.names
    for name in cosim_envelope.dtype.names:
        a, b = cosim_envelope[name], solve_envelope[name]
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        known = ~np.isnan(b)
        if "_static_" in name:
            assert np.array_equal(a[known], b[known]), name
        elif name.startswith(("slab_moment", "base_moment")):
            scale = np.abs(b[known]).max()
            assert np.abs(a[known] - b[known]).max() <= 5e-3 * scale, name


def test_a_restored_two_rail_state_repeats_the_steps_bit_for_bit(fmu_dir, tmp_path):
    """SlabTrackForceTwoRail over the one-sided trough (settlement.cross_ratio = 1): a step,
    its state saved, two more steps of five internal steps each with unequal forces; restored,
    the same two steps give the same outputs bit for bit (compliance included): both parts of
    the track and the zone's points across the width are in the state."""
    track, vr, log = open_track(fmu_dir / f"{TWO_RAIL}-fmi2.fmu", tmp_path, "restore")
    track.setReal([vr["settlement.cross_ratio"]], [1.0])
    track.exitInitializationMode()
    wheels = range(1, WHEELS + 1)
    outputs = [vr[f"wheel[{k}].{q}"] for k in wheels for q in ("rail_z", "rail_vz")]
    outputs += [vr[f"wheel[{k}].compliance[{j}]"] for k in wheels for j in wheels]
    h = 5e-4
    track.doStep(currentCommunicationPoint=0.0, communicationStepSize=h)
    state = track.getFMUstate()

    def two_steps():
        for n in (1, 2):
            track.setReal([vr["wheel[1].F"], vr["wheel[2].F"]],
                          [STATIC_WHEEL_LOAD + 5e3 * n, STATIC_WHEEL_LOAD - 5e3 * n])
            track.doStep(currentCommunicationPoint=n * h, communicationStepSize=h)
        return track.getReal(outputs)

    first = two_steps()
    track.setFMUstate(state)
    again = two_steps()
    assert first == again
    # The unequal forces reached the two rails differently.
    assert first[0] != first[2]
    assert not [m for _, status, m in log if status >= 3], log
    track.freeFMUstate(state)
    track.terminate()
    track.freeInstance()


# A 3-D vehicle that numbers its left wheels first: its wheel i is wheel ORDER[i] of the
# default order (per wheelset left then right).
ORDER = [0, 2, 4, 6, 1, 3, 5, 7]


def wheel_order_run(fmu_dir, tmp_path, fmi, name, order, set_rails=True):
    """SlabTrackForceTwoRail over the one-sided trough (settlement.cross_ratio = 1) under eight
    wheels of a made-up vehicle, each an unsprung mass m = 1.2 t on a linear contact spring
    K_H = 1.2e9 N/m with a static load P_k pressing it down (left 0.9 P0, right 1.1 P0, ±2 % per wheelset), moving at
    vehicle.speed; the loop is the plain Jacobi one (forces from the last rail_z, both sides
    stepped). Wheel i of this instance is wheel order[i] of the default order, and its
    `wheel[i].rail` is set to that wheel's rail (left at its default with `set_rails` false).
    Returns the forces (steps × wheels) and the
    compliance at the end, both in the default order."""
    path = fmu_dir / f"{TWO_RAIL}-fmi{fmi}.fmu"
    md = fmpy.read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log = []
    unzip = extract(path, unzipdir=tmp_path / name)
    if fmi == 2:
        from fmpy.fmi2 import FMU2Slave as Slave
        fmu = Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        fmu.instantiate(callbacks=importers._fmi2_callbacks(name, log))
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        get, put, put_int = fmu.getReal, fmu.setReal, fmu.setInteger
    else:
        from fmpy.fmi3 import FMU3Slave as Slave
        fmu = Slave(guid=md.instantiationToken, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)

        def message(env, status, category, text):
            log.append((name, int(status), text.decode()))
        fmu.instantiate(logMessage=message)
        fmu.enterInitializationMode(startTime=0.0)
        get, put, put_int = fmu.getFloat64, fmu.setFloat64, fmu.setInt32
    default_x = [md_start(md, f"wheel[{k + 1}].x") for k in range(WHEELS)]
    loads = [STATIC_WHEEL_LOAD * ((0.9 if k % 2 == 0 else 1.1) + 0.02 * (k // 2 - 1.5))
             for k in range(WHEELS)]
    wheels = range(1, WHEELS + 1)
    put([vr["settlement.cross_ratio"]], [1.0])
    if set_rails:
        put_int([vr[f"wheel[{i + 1}].rail"] for i in range(WHEELS)],
                [order[i] % 2 for i in range(WHEELS)])
    put([vr[f"wheel[{i + 1}].x"] for i in range(WHEELS)], [default_x[o] for o in order])
    put([vr[f"wheel[{i + 1}].F"] for i in range(WHEELS)], [loads[o] for o in order])
    fmu.exitInitializationMode()
    speed = get([vr["vehicle.speed"]])[0]
    kh = 1.2e9  # N/m, the default linear contact stiffness (contact.stiffness of SlabTrack)
    mass, h, steps = 1.2e3, 1e-4, 60
    p = np.array([loads[o] for o in order])
    x = np.array([default_x[o] for o in order])
    z, vz = np.zeros(WHEELS), np.zeros(WHEELS)
    forces = np.empty((steps, WHEELS))
    for n in range(steps):
        rail = np.array(get([vr[f"wheel[{k}].rail_z"] for k in wheels]))
        f = p + kh * (z - rail)
        forces[n] = f
        put([vr[f"wheel[{k}].x"] for k in wheels] + [vr[f"wheel[{k}].F"] for k in wheels],
            list(x) + list(f))
        fmu.doStep(currentCommunicationPoint=n * h, communicationStepSize=h)
        vz += h * (p - f) / mass
        z += h * vz
        x += h * speed
    c = np.array(get([vr[f"wheel[{i}].compliance[{j}]"] for i in wheels for j in wheels]))
    assert not [m for _, status, m in log if status >= 2], log
    fmu.terminate()
    fmu.freeInstance()
    # Back to the default order: default wheel order[i] is this run's wheel i.
    back = np.argsort(order)
    return forces[:, back], c.reshape(WHEELS, WHEELS)[np.ix_(back, back)]


def md_start(md, name):
    return float(next(v.start for v in md.modelVariables if v.name == name))


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_wheel_order_other_than_left_right_gives_the_same_forces_permuted(
        fmu_dir, tmp_path, fmi):
    """The same made-up 3-D vehicle numbered two ways: per wheelset left then right (the
    default `wheel[k].rail`) and all left wheels first (wheel[1..4].rail = 0, the left rail,
    wheel[5..8].rail = 1, the right). Over 60 steps of 1e-4 s on the one-sided trough the forces,
    put back in the default order, agree to 1e-9 P0, and so does the compliance to 1e-9 of its
    largest entry: the two runs assemble the same loads on the same nodes in another order, so
    they differ by round-off only (measured: printed). Unequal loads on a one-sided trough make
    the left and the right wheels' forces differ by far more than that (> 1 % of P0), so a wheel
    on the wrong rail would show."""
    default, c_default = wheel_order_run(fmu_dir, tmp_path, fmi, f"default{fmi}",
                                         list(range(WHEELS)))
    left_first, c_left_first = wheel_order_run(fmu_dir, tmp_path, fmi, f"left{fmi}", ORDER)
    diff = np.abs(left_first - default).max()
    c_diff = np.abs(c_left_first - c_default).max() / np.abs(c_default).max()
    swing = np.abs(default - default[0]).max()
    print(f"FMI {fmi}: max |F_left-first - F_default| {diff:.3e} N, compliance {c_diff:.3e} "
          f"(relative); forces' swing from their start {swing:.0f} N")
    assert diff < 1e-9 * STATIC_WHEEL_LOAD
    assert c_diff < 1e-9
    # Not trivially equal: the forces move, and the two rails' wheels carry different ones.
    assert swing > 1.0
    assert np.abs(default[:, 0] - default[:, 1]).min() > 0.01 * STATIC_WHEEL_LOAD
    # The wrong order (all wheels on their default rails, the x and loads permuted) differs.
    wrong, _ = wheel_order_run_default_rails(fmu_dir, tmp_path, fmi)
    assert np.abs(wrong - default).max() > 0.01 * STATIC_WHEEL_LOAD


def wheel_order_run_default_rails(fmu_dir, tmp_path, fmi):
    """The left-first numbering with `wheel[k].rail` left at its default (wheel by wheel order)."""
    return wheel_order_run(fmu_dir, tmp_path, fmi, f"wrong{fmi}", ORDER, set_rails=False)


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_rail_out_of_range_is_an_error_naming_the_variable_and_its_range(
        fmu_dir, tmp_path, fmi):
    """wheel[3].rail = 2 (or -1) is refused with Error and a logged message that names the
    variable and its range; the instance goes on (a valid value is then taken)."""
    path = fmu_dir / f"{TWO_RAIL}-fmi{fmi}.fmu"
    md = fmpy.read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log = []
    unzip = extract(path, unzipdir=tmp_path / f"range{fmi}")
    if fmi == 2:
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="range")
        fmu.instantiate(callbacks=importers._fmi2_callbacks("range", log))
        put_int, get_int = fmu.setInteger, fmu.getInteger
    else:
        from fmpy.fmi3 import FMU3Slave
        fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzip,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="range")

        def message(env, status, category, text):
            log.append(("range", int(status), text.decode()))
        fmu.instantiate(logMessage=message)
        put_int, get_int = fmu.setInt32, fmu.getInt32
    for bad in (2, -1):
        with pytest.raises(Exception):
            put_int([vr["wheel[3].rail"]], [bad])
        assert any(f"wheel[3].rail = {bad}: must be in [0, 1]" in m
                   for _, status, m in log if status >= 3), log
    if fmi == 2:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)
    assert list(get_int([vr["wheel[3].rail"]])) == [0]
    put_int([vr["wheel[3].rail"]], [1])
    assert list(get_int([vr["wheel[3].rail"]])) == [1]
    fmu.exitInitializationMode()
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("cross_ratio", [0.0, 1.0])
def test_every_output_the_two_rail_track_declares_is_a_number(fmu_dir, tmp_path, cross_ratio):
    """Every output SlabTrackForceTwoRail declares is finite, in Initialization Mode and after
    steps, over the level and the one-sided trough with the wheels standing over it; the
    structure's assessment (during the passage and at rest, over both rails) is declared as on
    SlabTrackForce, and so are the slab's and the base's roll at the probe, which on the
    one-sided trough are not zero. That the zone's, the probe's and the structure's outputs are
    the one-rail track's under symmetric loading is checked in src/track_sim.rs
    (two_rail_outputs_under_symmetric_loading_are_the_one_rail_outputs)."""
    path = fmu_dir / f"{TWO_RAIL}-fmi2.fmu"
    md = fmpy.read_model_description(path)
    declared = [v.name for v in md.modelVariables
                if v.causality == "output" and v.type == "Real"]
    # The structure's outputs (value references 19 to 50: track.rail_stress_max, ...,
    # zone.void_gap, and the same at rest) of the one-rail track.
    structure = [v.name for v in fmpy.read_model_description(
        fmu_dir / "SlabTrackForce-fmi2.fmu").modelVariables if 19 <= v.valueReference <= 50]
    assert len(structure) == 32 and set(structure) <= set(declared), structure
    assert {"probe.slab.roll", "probe.base.roll"} <= set(declared)
    track, vr, log = open_track(path, tmp_path, f"outputs{cross_ratio}")
    track.setReal([vr["settlement.cross_ratio"]], [cross_ratio])
    # A bogie over the trough (57.5 to 62.5 m).
    track.setReal([vr[f"wheel[{k}].x"] for k in range(1, WHEELS + 1)],
                  [61.25, 61.25, 58.75, 58.75, 43.75, 43.75, 41.25, 41.25])
    refs = [vr[n] for n in declared]
    values = [track.getReal(refs)]
    track.exitInitializationMode()
    for n in range(3):
        track.doStep(currentCommunicationPoint=n * 1e-4, communicationStepSize=1e-4)
        values.append(track.getReal(refs))
    values = np.array(values)
    bad = [declared[i] for i in np.flatnonzero(~np.isfinite(values).all(axis=0))]
    assert not bad, bad
    roll = values[-1, [declared.index("probe.slab.roll"), declared.index("probe.base.roll")]]
    gap = values[-1, declared.index("zone.max_gap")]
    print(f"cross_ratio {cross_ratio}: zone.max_gap {gap:.3e} m, probe roll {roll}")
    assert gap > 0.0
    if cross_ratio:
        assert (np.abs(roll) > 0.0).all()
    assert not [m for _, status, m in log if status >= 3], log
    track.terminate()
    track.freeInstance()
