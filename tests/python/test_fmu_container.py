"""RailVehicle and SlabTrack in fmpy's container FMU against `slabtrack cosim --algorithm jacobi`.

fmpy 0.3.32 (`fmpy.container_fmu`) writes each connection's type from the component variable,
"Real" for FMI 2 components, which its own container library rejects; the connectors are
therefore handed over as copies typed `Float64` (FMI.md). Every wheel is connected as in
examples/default.ssd, including SlabTrack.wheel[k].rail_z -> RailVehicle.wheel[k].rail_z.
"""

import copy
import pathlib

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.container_fmu.cli import create_container_fmu
from fmpy.container_fmu.config import Component, Configuration, Connection
from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable

from conftest import STATIC_WHEEL_LOAD, relative_l2

STEP = 1e-4
WHEELS = range(1, 5)


def float64(variable: ModelVariable) -> ModelVariable:
    v = copy.copy(variable)
    v.type = "Float64"
    return v


def build_container(fmu_dir: pathlib.Path, work: pathlib.Path, stop: float) -> pathlib.Path:
    def component(name):
        path = fmu_dir / f"{name}-fmi2.fmu"
        md = read_model_description(path)
        return Component(name=name, filename=path, modelDescription=md), {
            v.name: v for v in md.modelVariables
        }

    vehicle, vv = component("RailVehicle")
    track, tv = component("SlabTrack")
    connections = []
    for k in WHEELS:
        for q in ("x", "z", "vz"):
            name = f"wheel[{k}].{q}"
            connections.append(Connection(vehicle, [float64(vv[name])], track, [float64(tv[name])]))
        for q in ("F", "rail_z"):
            name = f"wheel[{k}].{q}"
            connections.append(Connection(track, [float64(tv[name])], vehicle, [float64(vv[name])]))
    variables = [ModelVariable(type="Real", variability="continuous", causality="independent",
                               name="time")]
    mappings = {}
    for k in WHEELS:
        for q, comp, table in (("F", track, tv), ("z", vehicle, vv)):
            name = f"wheel[{k}].{q}"
            exposed = ModelVariable(type="Real", variability="continuous", causality="output",
                                    initial="calculated", name=name)
            variables.append(exposed)
            mappings[exposed] = [(comp, table[name])]
    md = ModelDescription(
        fmiVersion="2.0", modelName="VehicleOnTrack",
        instantiationToken="{5a1b7ac0-0000-4000-8000-000000000001}",
        defaultExperiment=DefaultExperiment(stopTime=repr(stop), stepSize=repr(STEP)),
        coSimulation=CoSimulation(fixedInternalStepSize=STEP),
        modelVariables=variables,
    )
    config = Configuration(parallelDoStep=False, modelDescription=md,
                           components=[vehicle, track], connections=connections,
                           variableMappings=mappings)
    unzip = work / "container"
    unzip.mkdir()
    out = work / "VehicleOnTrack.fmu"
    create_container_fmu(config, unzip, out)
    return out


def test_container_matches_the_master_under_jacobi(fmu_dir, default_cosim, tmp_path):
    """Same FMUs, same step (1e-4 s), same exchange: the container steps every component from
    the values it holds, then passes the connections, and its outputs are read after that, which
    is what `slabtrack cosim --algorithm jacobi` does (outputs sampled after the exchange,
    `input.timing = start`).

    What differs is the start. The master solves the coupled static equilibrium in
    Initialization Mode (F(0) = 76 027.5 N). The container makes one pass through the
    connections: the vehicle seats its wheels on the rail_z it holds (start 0, the undeflected
    rail), the track computes its equilibrium for those wheels — above its rail, so F(0) = 0 —
    and only then hands back its rail_z. Measured: the container's wheel[1].z(0) is 0.854 mm
    above the master's and F(0) = 0; the vehicle drops onto the track at the first step. The
    master has no switch to skip its initialization, so the runs are compared after that
    transient: the wheel's own (~100 Hz) response has decayed by t = 0.2 s (max |ΔF| 8.2 kN in
    [0.05, 0.1] s, 1.5 kN in [0.1, 0.2] s), what remains is the lightly damped carbody and bogie
    bounce the 0.85 mm drop excited, ≤ 98 N (0.13 % of the static load) on [0.2, 0.8445] s and
    not decaying noticeably within the passage. Tolerances: that envelope with a factor 2
    (200 N max, 0.26 % of P) and a relative L2 over t ≥ 0.2 s of 2e-3 (measured 1.0e-3). A
    different exchange (a one-step lag of F) would show as ~2 kN at every fastener passage."""
    master, _ = default_cosim("jacobi", STEP)
    stop = float(master["time"][-1])
    container = build_container(fmu_dir, tmp_path, stop)
    result = simulate_fmu(container, stop_time=stop, step_size=STEP, output_interval=STEP,
                          output=["wheel[1].F", "wheel[1].z"])
    assert len(result) == len(master)
    np.testing.assert_allclose(result["time"], master["time"], rtol=0, atol=1e-12)
    force, reference = result["wheel[1].F"], master["wheel[1].F"]
    # The one-pass start.
    assert reference[0] == pytest.approx(STATIC_WHEEL_LOAD, rel=1e-9)
    assert force[0] == 0.0
    drop = master["wheel[1].z"][0] - result["wheel[1].z"][0]
    print(f"container starts {drop * 1e3:.3f} mm above the master's wheel, F(0) = {force[0]} N")
    assert 0.5e-3 < drop < 1.0e-3
    late = result["time"] >= 0.2
    worst = np.max(np.abs(force[late] - reference[late]))
    error = relative_l2(force[late], reference[late])
    print(f"after 0.2 s: max |dF| = {worst:.1f} N, relative L2 = {error:.2e}")
    assert worst < 200.0
    assert error < 2e-3
