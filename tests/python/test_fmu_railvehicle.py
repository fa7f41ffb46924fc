"""The RailVehicle FMUs (FMI 2.0 and 3.0) under fmpy: validation, simulation, rollback, errors."""

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_validate_fmu_reports_no_problem(fmu_dir, version):
    assert validate_fmu(str(fmu_dir / f"RailVehicle-{version}.fmu")) == []


def test_simulate_fmu_starts_at_rest_and_fmi2_fmi3_agree(fmu_dir):
    results = [simulate_fmu(fmu_dir / f"RailVehicle-{v}.fmu", stop_time=0.01, output_interval=1e-3,
                            output=["wheel[1].x", "wheel[1].z", "carbody.z", "bogie[2].a"])
               for v in ["fmi2", "fmi3"]]
    a, b = results
    for name in ["wheel[1].x", "wheel[1].z", "carbody.z", "bogie[2].a"]:
        assert np.all(np.isfinite(a[name]))
        assert np.array_equal(a[name], b[name])
    # Held at the static wheel load the vehicle stays in its static equilibrium.
    assert np.ptp(a["carbody.z"]) < 1e-9
    assert np.allclose(np.diff(a["wheel[1].x"]), 83.333 * 1e-3, rtol=1e-3)


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_rollback_and_errors(fmu_dir, tmp_path, version):
    path = fmu_dir / f"RailVehicle-{version}.fmu"
    md = read_model_description(path)
    v3 = version == "fmi3"
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(path, tmp_path / "u")
    fmu = (FMU3Slave if v3 else FMU2Slave)(guid=md.instantiationToken if v3 else md.guid, unzipDirectory=unzip,
                                           modelIdentifier="RailVehicle", instanceName="car")
    fmu.instantiate()
    set_real = fmu.setFloat64 if v3 else fmu.setReal
    get_real = fmu.getFloat64 if v3 else fmu.getReal
    with pytest.raises(FMICallException):
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    if v3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    forces = [vr[f"wheel[{k}].F"] for k in range(1, 5)]
    zs = [vr[f"wheel[{k}].z"] for k in range(1, 5)] + [vr["carbody.a"]]

    def run(start, n):
        out = []
        for i in range(start, start + n):
            set_real(forces, [76e3 + 1e3 * np.sin(i + k) for k in range(4)])
            fmu.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
            out += list(get_real(zs))
        return out

    run(0, 3)
    state = fmu.getFMUState()
    first = run(3, 10)
    fmu.setFMUState(state)
    assert run(3, 10) == first
    for bad in [[float("nan")], [float("inf")]]:
        with pytest.raises(FMICallException):
            set_real(forces[:1], bad)
    with pytest.raises(FMICallException):
        set_real([vr["wheel[1].z"]], [0.0])
    with pytest.raises(FMICallException):
        fmu.doStep(currentCommunicationPoint=1.0, communicationStepSize=1e-3)
    assert len(run(13, 2)) == 10
    fmu.freeFMUState(state)
    fmu.terminate()
    fmu.freeInstance()
