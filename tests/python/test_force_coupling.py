"""The force coupling: SlabTrackForce takes the contact forces a vehicle computes with its own
law and returns the running surface under each wheel (docs/fmi.md, "Coupling a multibody
vehicle").

Measures (wheel forces of all four wheels, N; P0 = 76 027.5 N):

* agreement: relative L2 of each wheel's force series, ‖F − F_ref‖₂ / ‖F_ref‖₂, over the
  common communication points, h = Δt = 1e-4 s. Limit 1 % (required), against the monolithic
  solver (`slabtrack solve`, the same implicit step: measured 3.3e-10 on the default case) and
  against the kinematic coupling (`slabtrack cosim examples/default.ssd`, Gauss–Seidel with the
  forces held: measured 3.1e-4, that coupling's own lag), on the default case and on the L = 10 m, H = 7 mm
  partial-contact impact.
* start transient: max |F − P0| / P0 over t < 0.05 s in each importer, limit 0.02 (required).
  The importers couple explicitly, which is stable in force coupling only at short steps
  (docs/fmi.md): 7e-5 s where the vehicle's force is read after the rail reached it (the plain
  Jacobi loop, our master's Jacobi), 3e-5 s where it is read before (fmpy's container,
  libcosim: unstable at 5e-5 s). They run at 2e-5 s.
"""

import json
import os
import subprocess
import sys
import zipfile
from xml.etree import ElementTree

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

import importers
from conftest import DT, ROOT, STATIC_WHEEL_LOAD, read_timeseries, relative_l2

FORCE_SSD = ROOT / "examples" / "force.ssd"
DEFAULT_SSD = ROOT / "examples" / "default.ssd"
WHEELS = range(1, 5)
#: An explicit step the force coupling is stable at in the plain Jacobi loop (its limit there
#: is 7e-5 s).
EXPLICIT_STEP = 5e-5
#: A step it is stable at in every importer (fmpy's container and libcosim: 3e-5 s).
IMPORTER_STEP = 2e-5


def impact_settlement(fmu_dir):
    """(start, wavelength, depth) of the L = 10 m, H = 7 mm trough centred where the default
    one is (the FMU's start values)."""
    md = fmpy.read_model_description(fmu_dir / "SlabTrackForce-fmi2.fmu")
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None
             and v.name.startswith("settlement.")}
    centre = start["settlement.start"] + 0.5 * start["settlement.wavelength"]
    return centre - 5.0, 10.0, 7e-3


def with_parameters(ssd_text, parameters):
    """The .ssd with a parameter set on its SlabTrack component."""
    rows = "".join(
        f'<ssv:Parameter name="{n}"><ssv:Enumeration value="{v}"/></ssv:Parameter>'
        if isinstance(v, str) else
        f'<ssv:Parameter name="{n}"><ssv:Real value="{v!r}"/></ssv:Parameter>'
        for n, v in parameters.items())
    binding = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
               '<ssv:ParameterSet version="1.0" name="case"><ssv:Parameters>' + rows +
               '</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>'
               '</ssd:ParameterBinding></ssd:ParameterBindings>')
    head = 'name="SlabTrack" type="application/x-fmu-sharedlibrary"'
    i = ssd_text.index(head)
    j = ssd_text.index("</ssd:Connectors>", i) + len("</ssd:Connectors>")
    return ssd_text[:j] + binding + ssd_text[j:]


def cosim(slabtrack_bin, ssd, out, *args):
    proc = subprocess.run([slabtrack_bin, "cosim", ssd, "--out", out, *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return read_timeseries(out / "timeseries.csv"), json.loads((out / "summary.json").read_text())


def solve(slabtrack_bin, out, *args):
    subprocess.run([slabtrack_bin, "solve", "--set", f"numerics.dt={DT}", "--out", out, *args],
                   cwd=ROOT, check=True, capture_output=True)
    return read_timeseries(out / "timeseries.csv")


def agreement(series, reference):
    n = min(len(series), len(reference))
    np.testing.assert_allclose(series["time"][:n], reference["time"][:n], atol=1e-9)
    return [relative_l2(series[f"wheel[{k}].F"][:n], reference[f"wheel[{k}].F"][:n])
            for k in WHEELS]


@pytest.mark.parametrize("case", ["default", "impact"])
def test_force_coupling_agrees_with_the_kinematic_coupling_and_the_solver(
        slabtrack_bin, fmu_dir, tmp_path, case):
    force_ssd, default_ssd, flags = FORCE_SSD, DEFAULT_SSD, []
    if case == "impact":
        start, wavelength, depth = impact_settlement(fmu_dir)
        parameters = {"settlement.pattern": "partial", "settlement.start": start,
                      "settlement.wavelength": wavelength, "settlement.depth": depth}
        force_ssd = tmp_path / "examples" / "force.ssd"
        default_ssd = tmp_path / "examples" / "default.ssd"
        force_ssd.parent.mkdir()
        force_ssd.write_text(with_parameters(FORCE_SSD.read_text(), parameters))
        default_ssd.write_text(with_parameters(DEFAULT_SSD.read_text(), parameters))
        # The FMU sources are relative to the examples folder.
        (tmp_path / "target").symlink_to(ROOT / "target")
        flags = ["--pattern", "partial", "--wavelength", "10", "--depth", "0.007",
                 "--set", f"settlement.start={start!r}"]
    force, summary = cosim(slabtrack_bin, force_ssd, tmp_path / "force")
    # The kinematic coupling at the force coupling's step with the forces held (the system's own
    # is 5e-4 s with them extrapolated).
    kinematic, _ = cosim(slabtrack_bin, default_ssd, tmp_path / "kinematic", "--step", "1e-4",
                         "--extrapolation", "none")
    reference = solve(slabtrack_bin, tmp_path / "solve", *flags)
    vs_solver = agreement(force, reference)
    vs_kinematic = agreement(force, kinematic)
    print(f"{case}: against the solver {max(vs_solver):.2e}, against the kinematic coupling "
          f"{max(vs_kinematic):.2e}; coupling iterations at most "
          f"{summary['coupling_iterations_max']}")
    assert summary["unconverged_steps"] == 0
    assert max(vs_solver) < 0.01
    assert max(vs_kinematic) < 0.01


@pytest.mark.parametrize("model", ["SlabTrackForce", "RailVehicleForce"])
@pytest.mark.parametrize("fmi", [2, 3])
def test_force_fmus_validate(fmu_dir, model, fmi):
    path = fmu_dir / f"{model}-fmi{fmi}.fmu"
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(path)
    variables = {v.name: v for v in md.modelVariables}
    for k in WHEELS:
        rail_z = variables[f"wheel[{k}].rail_z"]
        force = variables[f"wheel[{k}].F"]
        if model == "SlabTrackForce":
            assert (force.causality, rail_z.causality) == ("input", "output")
            assert variables[f"wheel[{k}].rail_vz"].unit == "m/s"
            assert variables[f"wheel[{k}].compliance[1]"].unit == "m/N"
            assert f"wheel[{k}].z" not in variables
        else:
            assert (force.causality, rail_z.causality) == ("output", "input")
    if fmi == 2:
        assert md.coSimulation.providesDirectionalDerivative
    else:
        # fmpy 0.3.32 reads only FMI 2's spelling of the flag; FMI 3's is plural.
        with zipfile.ZipFile(path) as archive:
            root = ElementTree.fromstring(archive.read("modelDescription.xml"))
        assert root.find("CoSimulation").get("providesDirectionalDerivatives") == "true"


def test_compliance_output_and_directional_derivative(fmu_dir, tmp_path):
    """SlabTrackForce alone, stepped twice from its static start with wheel 2's force raised by
    1 kN in the second run: the difference of rail_z over 1 kN against the compliance column
    the first run reports, as an output and through fmi2GetDirectionalDerivative (the step is
    linear in the forces for the default bilateral zone; limit 1e-6 of the largest entry)."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    path = fmu_dir / "SlabTrackForce-fmi2.fmu"
    md = fmpy.read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(path, unzipdir=tmp_path / "track")

    def run(extra):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="t")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        forces = [STATIC_WHEEL_LOAD + (extra if k == 2 else 0.0) for k in WHEELS]
        fmu.setReal([vr[f"wheel[{k}].F"] for k in WHEELS], forces)
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=DT)
        rail = fmu.getReal([vr[f"wheel[{k}].rail_z"] for k in WHEELS])
        column = fmu.getReal([vr[f"wheel[{k}].compliance[2]"] for k in WHEELS])
        derivative = fmu.getDirectionalDerivative(
            vUnknown_ref=[vr[f"wheel[{k}].rail_z"] for k in WHEELS],
            vKnown_ref=[vr["wheel[2].F"]], dvKnown=[1.0])
        fmu.terminate()
        fmu.freeInstance()
        return np.array(rail), np.array(column), np.array(derivative)

    rail0, column, derivative = run(0.0)
    rail1, _, _ = run(1e3)
    difference = (rail1 - rail0) / 1e3
    scale = np.max(np.abs(column))
    print(f"compliance column {column}, difference {difference}")
    assert np.max(np.abs(difference - column)) < 1e-6 * scale
    np.testing.assert_array_equal(derivative, column)


def test_tensile_force_warns_once_per_wheel_and_nan_is_refused(fmu_dir, tmp_path):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    path = fmu_dir / "SlabTrackForce-fmi2.fmu"
    md = fmpy.read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(path, unzipdir=tmp_path / "track")
    log = []
    callbacks = importers._fmi2_callbacks("SlabTrack", log)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="SlabTrack")
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["wheel[3].F"]], [-1e4])
    for n in range(3):
        fmu.doStep(currentCommunicationPoint=n * DT, communicationStepSize=DT)
    warnings = [m for _, status, m in log if status == 1]
    assert len(warnings) == 1 and "wheel[3].F = -10000 N is tensile" in warnings[0], log
    with pytest.raises(Exception):
        fmu.setReal([vr["wheel[2].F"]], [float("nan")])
    assert any("wheel[2].F" in m for _, status, m in log if status >= 3), log
    fmu.terminate()
    fmu.freeInstance()


IMPORTERS = [("container", 2), ("container", 3), ("libcosim", 2), ("libcosim-ssp", 2),
             ("ecos", 2), ("ecos", 3), ("jacobi", 2), ("jacobi", 3)]


@pytest.mark.parametrize("name, version", IMPORTERS)
def test_force_pair_starts_in_static_equilibrium(name, version, fmu_dir, tmp_path):
    """RailVehicleForce on SlabTrackForce in each importer, one pass, no iteration: the track
    starts in the static equilibrium under the forces it is given in Initialization Mode (the
    vehicle reports its static load until its first step, where it seats its wheels on rail_z)."""
    if name.startswith("libcosim") and version != 2:
        pytest.skip("libcosim (libcosimpy 0.0.6) imports FMI 2 only")
    stop = 0.1
    try:
        if name == "libcosim-ssp":
            run = importers.run_libcosim(fmu_dir, version, IMPORTER_STEP, stop, tmp_path,
                                         source="ssp", coupling="force")
        else:
            run = importers.RUNNERS[name](fmu_dir, version, IMPORTER_STEP, stop, tmp_path,
                                          coupling="force")
    except RuntimeError as e:
        if name == "ecos" and "does not load" in str(e) and not os.environ.get("CI"):
            pytest.skip(str(e))
        raise
    transient = run.start_transient(STATIC_WHEEL_LOAD)
    print(f"force coupling, {name} FMI {version} h={IMPORTER_STEP:g}: start transient "
          f"{transient:.4f}, least force {run.least_start_force():.0f} N")
    assert transient < 0.02
    assert run.least_start_force() > 0.0


HERTZ_RUN = """
import json, pathlib, sys
sys.path.insert(0, {tests!r})
import importers
run = importers.run_jacobi(pathlib.Path({fmus!r}), 2, {h!r}, {stop!r}, pathlib.Path({work!r}),
                           vehicle_fmu=pathlib.Path({vehicle!r}), coupling="force")
print(json.dumps({{"time": run.time.tolist(), "force": run.force[1].tolist()}}))
"""


def test_a_third_party_vehicle_with_its_own_hertz_contact(slabtrack_bin, fmu_dir, pythonfmu_env,
                                                          tmp_path):
    """A vehicle FMU we did not write (pythonfmu, `cosim_fmus/HertzVehicle.py`: four preloaded
    unsprung masses, each on its own Hertz contact, its rail inputs held at the step's start)
    on SlabTrackForce, in a plain Jacobi loop on fmpy's classes and in `slabtrack cosim
    --algorithm jacobi`, both at 5e-5 s (below the explicit force coupling's 7e-5 s limit).
    Both start in static equilibrium (limit 0.02 of P0), the two importers agree (relative L2
    of wheel 1's force, limit 1e-9: the same exchange, round-off apart), and the mean contact
    force is the preload P0 (the masses do not move on average; limit 0.5 %, measured over
    0.1 s of fastener-passage ripple)."""
    vehicle_dir = tmp_path / "vehicle"
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f",
                    ROOT / "tests" / "python" / "cosim_fmus" / "HertzVehicle.py",
                    "--handle-state", "-d", vehicle_dir], check=True, capture_output=True)
    vehicle = vehicle_dir / "HertzVehicle.fmu"
    stop = 0.1
    script = HERTZ_RUN.format(tests=str(ROOT / "tests" / "python"), fmus=str(fmu_dir),
                              work=str(tmp_path), vehicle=str(vehicle), h=EXPLICIT_STEP,
                              stop=stop)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, env=dict(os.environ))
    assert proc.returncode == 0, proc.stderr
    loop = json.loads(proc.stdout.strip().splitlines()[-1])
    loop_time, loop_force = np.array(loop["time"]), np.array(loop["force"])
    ssd = tmp_path / "hertz.ssd"
    text = FORCE_SSD.read_text().replace("../target/fmu/RailVehicleForce-fmi2.fmu",
                                         vehicle.as_posix())
    text = text.replace("../target/fmu/SlabTrackForce-fmi2.fmu",
                        (fmu_dir / "SlabTrackForce-fmi2.fmu").as_posix())
    ssd.write_text(text)
    out = tmp_path / "master"
    proc = subprocess.run([slabtrack_bin, "cosim", ssd, "--stop", repr(stop), "--out", out,
                           "--algorithm", "jacobi", "--step", repr(EXPLICIT_STEP)],
                          env=pythonfmu_env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    master = read_timeseries(out / "timeseries.csv")
    p0 = STATIC_WHEEL_LOAD
    early = loop_time < 0.05
    loop_transient = float(np.max(np.abs(loop_force[early] - p0))) / p0
    master_transient = max(
        float(np.max(np.abs(master[f"wheel[{k}].F"][master["time"] < 0.05] - p0))) / p0
        for k in WHEELS)
    expected = np.interp(loop_time, master["time"], master["wheel[1].F"])
    difference = relative_l2(loop_force, expected)
    print(f"Hertz vehicle: start transient {loop_transient:.4f} (loop), "
          f"{master_transient:.4f} (master); loop against master {difference:.2e}")
    mean = float(np.mean(loop_force)) / p0 - 1.0
    print(f"mean force {mean:+.2e} of P0")
    assert loop_force[0] == p0
    assert loop_transient < 0.02
    assert master_transient < 0.02
    assert difference < 1e-9
    assert abs(mean) < 5e-3


def test_the_interface_jacobian_gives_a_longer_stable_step(slabtrack_bin, fmu_dir, tmp_path):
    """examples/force.ssd under the master: explicit (`jacobi`) it diverges at its 1e-4 s
    (largest |F − P0| / P0 beyond 1; its limit is 7e-5 s), iterated with the interface Jacobian
    from the compliance it holds at 2e-3 s (the passage's own swing, about 0.06, bounded by
    0.2, every step converged), and at 1e-4 s the Jacobian takes fewer coupling iterations than
    the secant updates alone (measured 5.0 against 8.0 on average)."""
    p0 = STATIC_WHEEL_LOAD

    def swing(series):
        return max(float(np.max(np.abs(series[f"wheel[{k}].F"] - p0))) / p0 for k in WHEELS)

    explicit, _ = cosim(slabtrack_bin, FORCE_SSD, tmp_path / "jacobi", "--algorithm", "jacobi",
                        "--stop", "0.3")
    long_step, summary = cosim(slabtrack_bin, FORCE_SSD, tmp_path / "long", "--step", "2e-3")
    print(f"jacobi at 1e-4 s: {swing(explicit):.2f}; iterative at 2e-3 s: "
          f"{swing(long_step):.3f}")
    assert swing(explicit) > 1.0
    assert swing(long_step) < 0.2
    assert summary["unconverged_steps"] == 0
    mean = {}
    for on in ("true", "false"):
        series, summary = cosim(slabtrack_bin, FORCE_SSD, tmp_path / f"j-{on}", "--stop", "0.1",
                                "--interface-jacobian", on)
        assert summary["unconverged_steps"] == 0
        mean[on] = float(np.mean(series["cosim.iterations"][1:]))
    print(f"coupling iterations per step: {mean['true']:.2f} with the Jacobian, "
          f"{mean['false']:.2f} without")
    assert mean["true"] < mean["false"]


def test_a_restored_state_repeats_the_step_bit_for_bit(fmu_dir, tmp_path):
    """SlabTrackForce: a step, its state saved, two more steps; restored, the same two steps
    give the same outputs bit for bit (compliance included)."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    path = fmu_dir / "SlabTrackForce-fmi2.fmu"
    md = fmpy.read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [vr[f"wheel[{k}].{q}"] for k in WHEELS for q in ("rail_z", "rail_vz")]
    outputs += [vr[f"wheel[{k}].compliance[{j}]"] for k in WHEELS for j in WHEELS]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, unzipdir=tmp_path / "t"),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="t")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=DT)
    state = fmu.getFMUstate()

    def two_steps():
        for n in (1, 2):
            fmu.setReal([vr["wheel[1].F"]], [STATIC_WHEEL_LOAD + 1e3 * n])
            fmu.doStep(currentCommunicationPoint=n * DT, communicationStepSize=DT)
        return fmu.getReal(outputs)

    first = two_steps()
    fmu.setFMUstate(state)
    again = two_steps()
    assert first == again
    fmu.freeFMUstate(state)
    fmu.terminate()
    fmu.freeInstance()


def test_the_modal_track_is_refused_in_force_coupling(fmu_dir, tmp_path):
    """numerics.discretization = modal has no step under given forces: refused in
    Initialization Mode with the reason and the setting that works."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    path = fmu_dir / "SlabTrackForce-fmi2.fmu"
    md = fmpy.read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log = []
    callbacks = importers._fmi2_callbacks("SlabTrack", log)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, unzipdir=tmp_path / "t"),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="SlabTrack")
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["numerics.discretization"]], [2])
    with pytest.raises(Exception):
        fmu.exitInitializationMode()
    assert any("force coupling needs numerics.discretization = fe" in m
               for _, status, m in log if status >= 3), log
    fmu.freeInstance()
