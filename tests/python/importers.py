"""RailVehicle + SlabTrack run the way a user runs them in third-party importers.

Each runner couples the two FMUs of one FMI version with every wheel connected as in
examples/default.ssd (RailVehicle.wheel[k].x/z/vz -> SlabTrack, SlabTrack.wheel[k].F/rail_z ->
RailVehicle), default parameters unless `parameters` says otherwise, a fixed communication
step h, and returns `Run`: the communication points and SlabTrack's `wheel[k].F` there, as the
importer records them.

* `run_container`: fmpy's `container_fmu` (FMI 2 or 3), through `simulate_fmu`.
* `run_libcosim`: libcosim through libcosimpy (FMI 2 only), from its C API (`api`) or from an
  SSP file (`ssp`); outputs as libcosim's observer records them.
* `run_ecos`: ecos through ecospy (FMI 2 and 3).
* `run_jacobi`: the loop a user writes on fmpy's FMU classes: instantiate, enter and exit
  Initialization Mode with no exchange, then at every communication point read the vehicle's
  outputs, set them on the track, read the track's, set them on the vehicle, record, step both.

Every runner takes `coupling`: "kinematics" (the above) or "force", the force-coupled variants
(RailVehicleForce.wheel[k].x/F -> SlabTrackForce, SlabTrackForce.wheel[k].rail_z/rail_vz ->
RailVehicleForce, as examples/force.ssd), the instances still named RailVehicle and SlabTrack;
the forces recorded are then the vehicle's `wheel[k].F`; or "roll", the same exchange between
the roll car RailVehicleRollForce and SlabTrackForceTwoRail with their eight wheels (per wheelset
left then right, as examples/roll.ssd).
"""

import copy
import dataclasses
import pathlib
import shutil

import numpy as np

WHEELS = range(1, 5)
TO_TRACK = ("x", "z", "vz")
TO_VEHICLE = ("F", "rail_z")


@dataclasses.dataclass(frozen=True)
class Layout:
    """What a coupling exchanges and which FMUs it takes."""

    to_track: tuple
    to_vehicle: tuple
    vehicle: str
    track: str
    #: The instance whose `wheel[k].F` is recorded.
    force_from: str
    #: The wheels connected, k = 1…N.
    wheels: range = WHEELS


LAYOUTS = {
    "kinematics": Layout(TO_TRACK, TO_VEHICLE, "RailVehicle", "SlabTrack", "SlabTrack"),
    "force": Layout(("x", "F"), ("rail_z", "rail_vz"), "RailVehicleForce", "SlabTrackForce",
                    "RailVehicle"),
    "roll": Layout(("x", "F"), ("rail_z", "rail_vz"), "RailVehicleRollForce",
                   "SlabTrackForceTwoRail", "RailVehicle", range(1, 9)),
}


@dataclasses.dataclass
class Run:
    """What an importer recorded: time (s) and SlabTrack's wheel forces (N), one row per point."""

    time: np.ndarray
    force: dict  # k -> np.ndarray

    def start_transient(self, p0: float, until: float = 0.05) -> float:
        """max |F - P0| / P0 over every wheel and t < `until`."""
        early = self.time < until
        return max(float(np.max(np.abs(self.force[k][early] - p0))) / p0 for k in self.force)

    def least_start_force(self, until: float = 0.05) -> float:
        """The smallest wheel force over t < `until` (a lift-off shows as 0)."""
        early = self.time < until
        return min(float(np.min(self.force[k][early])) for k in self.force)


def fmu_path(fmu_dir: pathlib.Path, name: str, version: int) -> pathlib.Path:
    return fmu_dir / f"{name}-fmi{version}.fmu"


# --- fmpy container -------------------------------------------------------------------------


def run_container(fmu_dir, version, h, stop, work, parameters=None, coupling="kinematics"):
    """fmpy 0.3.32's container FMU (default parameters only). Its container library rejects the
    connection type "Real" that `container_fmu` writes for FMI 2 variables, so the connectors
    are handed over as copies typed "Float64"."""
    if parameters:
        raise ValueError("the container runner takes the FMUs' default parameters")
    from fmpy import read_model_description, simulate_fmu
    from fmpy.container_fmu.cli import create_container_fmu
    from fmpy.container_fmu.config import Component, Configuration, Connection
    from fmpy.model_description import (
        CoSimulation,
        DefaultExperiment,
        ModelDescription,
        ModelVariable,
    )

    def float64(variable):
        v = copy.copy(variable)
        v.type = "Float64"
        return v

    lay = LAYOUTS[coupling]

    def component(name, file):
        path = fmu_path(fmu_dir, file, version)
        md = read_model_description(path)
        return Component(name=name, filename=path, modelDescription=md), {
            v.name: v for v in md.modelVariables
        }

    vehicle, vv = component("RailVehicle", lay.vehicle)
    track, tv = component("SlabTrack", lay.track)
    connections = []
    for k in lay.wheels:
        for q in lay.to_track:
            name = f"wheel[{k}].{q}"
            connections.append(Connection(vehicle, [float64(vv[name])], track, [float64(tv[name])]))
        for q in lay.to_vehicle:
            name = f"wheel[{k}].{q}"
            connections.append(Connection(track, [float64(tv[name])], vehicle, [float64(vv[name])]))
    real = "Real" if version == 2 else "Float64"
    variables = [ModelVariable(type=real, variability="continuous", causality="independent",
                               name="time")]
    mappings = {}
    for k in lay.wheels:
        name = f"wheel[{k}].F"
        exposed = ModelVariable(type=real, variability="continuous", causality="output",
                                initial="calculated", name=name)
        variables.append(exposed)
        mappings[exposed] = [(track, tv[name]) if lay.force_from == "SlabTrack"
                             else (vehicle, vv[name])]
    for i, v in enumerate(variables):
        v.valueReference = i
    md = ModelDescription(
        fmiVersion=f"{version}.0", modelName="VehicleOnTrack",
        instantiationToken="{5a1b7ac0-0000-4000-8000-000000000001}",
        defaultExperiment=DefaultExperiment(stopTime=repr(stop), stepSize=repr(h)),
        coSimulation=CoSimulation(fixedInternalStepSize=h),
        modelVariables=variables,
    )
    config = Configuration(parallelDoStep=False, modelDescription=md,
                           components=[vehicle, track], connections=connections,
                           variableMappings=mappings)
    unzip = work / f"container-{version}-{h:g}"
    if unzip.exists():
        shutil.rmtree(unzip)
    unzip.mkdir(parents=True)
    out = work / f"VehicleOnTrack-{version}-{h:g}.fmu"
    create_container_fmu(config, unzip, out)
    result = simulate_fmu(out, stop_time=stop, step_size=h, output_interval=h,
                          output=[f"wheel[{k}].F" for k in lay.wheels])
    return Run(np.asarray(result["time"]),
               {k: np.asarray(result[f"wheel[{k}].F"]) for k in lay.wheels})


# --- libcosim -------------------------------------------------------------------------------


def run_libcosim(fmu_dir, version, h, stop, work, parameters=None, source="api",
                 coupling="kinematics"):
    """libcosim (libcosimpy 0.0.6; FMI 2 only). libcosim's observer records a component's
    outputs after its step and before the connections are passed on, so the force recorded at
    t_(n+1) is the track's at the wheel kinematics it extrapolated over the step, not yet at the
    vehicle's new z (one exchange behind the other importers)."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    if version != 2:
        raise ValueError("libcosim imports FMI 2 only")
    lay = LAYOUTS[coupling]
    nanos = round(h * 1e9)
    if source == "ssp":
        ssd = work / f"libcosim-{h:g}" / "SystemStructure.ssd"
        ssd.parent.mkdir(parents=True, exist_ok=True)
        write_ssd(ssd, fmu_dir, version, parameters, coupling=coupling)
        ex = CosimExecution.from_ssp_file(str(ssd), step_size=nanos)
        vehicle = ex.slave_index_from_instance_name("RailVehicle")
        track = ex.slave_index_from_instance_name("SlabTrack")
    else:
        ex = CosimExecution.from_step_size(step_size=nanos)
        vehicle = ex.add_local_slave(CosimLocalSlave(str(fmu_path(fmu_dir, lay.vehicle, 2)),
                                                     "RailVehicle"))
        track = ex.add_local_slave(CosimLocalSlave(str(fmu_path(fmu_dir, lay.track, 2)),
                                                   "SlabTrack"))
    vr = {i: {v.name.decode(): v.reference for v in ex.slave_variables(i)}
          for i in (vehicle, track)}
    if source != "ssp":
        for k in lay.wheels:
            for q in lay.to_track:
                name = f"wheel[{k}].{q}"
                ex.connect_real_variables(vehicle, vr[vehicle][name], track, vr[track][name])
            for q in lay.to_vehicle:
                name = f"wheel[{k}].{q}"
                ex.connect_real_variables(track, vr[track][name], vehicle, vr[vehicle][name])
        for (component, name), value in (parameters or {}).items():
            i = vehicle if component == "RailVehicle" else track
            if name not in vr[i]:
                # libcosim lists no enumeration variables: they cannot be set through it.
                raise ValueError(f"libcosim does not expose {component}.{name}")
            if isinstance(value, int):
                ex.integer_initial_value(i, vr[i][name], value)
            else:
                ex.real_initial_value(i, vr[i][name], value)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    source_of_force = track if lay.force_from == "SlabTrack" else vehicle
    forces = [vr[source_of_force][f"wheel[{k}].F"] for k in lay.wheels]
    steps = round(stop / h)
    time = np.arange(1, steps + 1) * h
    values = np.empty((steps, len(forces)))
    for n in range(steps):
        assert ex.step(), f"libcosim step {n} failed"
        values[n] = observer.last_real_values(source_of_force, forces)
    return Run(time, {k: values[:, i] for i, k in enumerate(lay.wheels)})


def write_ssd(path, fmu_dir, version, parameters=None, coupling="kinematics"):
    """An SSP 1.0 .ssd of the pair with absolute FMU sources (every wheel connected)."""
    lay = LAYOUTS[coupling]
    files = {"RailVehicle": lay.vehicle, "SlabTrack": lay.track}
    connections = []
    for k in lay.wheels:
        for q in lay.to_track:
            connections.append(("RailVehicle", "SlabTrack", f"wheel[{k}].{q}"))
        for q in lay.to_vehicle:
            connections.append(("SlabTrack", "RailVehicle", f"wheel[{k}].{q}"))

    def connectors(name):
        rows = []
        for k in lay.wheels:
            for q in lay.to_track + lay.to_vehicle:
                out = (q in lay.to_track) == (name == "RailVehicle")
                rows.append(f'          <ssd:Connector name="wheel[{k}].{q}" '
                            f'kind="{"output" if out else "input"}"><ssc:Real/></ssd:Connector>')
        return "\n".join(rows)

    def bindings(name):
        mine = {n: v for (c, n), v in (parameters or {}).items() if c == name}
        if not mine:
            return ""
        rows = []
        for n, v in mine.items():
            kind = "Integer" if isinstance(v, int) else "Real"
            rows.append(f'            <ssv:Parameter name="{n}"><ssv:{kind} value="{v!r}"/>'
                        '</ssv:Parameter>')
        return ('        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>\n'
                '          <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>\n'
                + "\n".join(rows) +
                '\n          </ssv:Parameters></ssv:ParameterSet>\n'
                '        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>\n')

    components = "".join(
        f'      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" '
        f'source="{fmu_path(fmu_dir, files[name], version).resolve().as_uri()}">\n'
        f'        <ssd:Connectors>\n{connectors(name)}\n        </ssd:Connectors>\n'
        f'{bindings(name)}      </ssd:Component>\n'
        for name in ("RailVehicle", "SlabTrack")
    )
    links = "".join(
        f'      <ssd:Connection startElement="{a}" startConnector="{q}" endElement="{b}" '
        f'endConnector="{q}"/>\n' for a, b, q in connections
    )
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssd:SystemStructureDescription version="1.0" name="vehicle-on-track"\n'
        '    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"\n'
        '    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"\n'
        '    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">\n'
        '  <ssd:System name="vehicle-on-track">\n    <ssd:Elements>\n'
        + components + "    </ssd:Elements>\n    <ssd:Connections>\n" + links
        + "    </ssd:Connections>\n  </ssd:System>\n</ssd:SystemStructureDescription>\n"
    )
    return path


# --- ecos -----------------------------------------------------------------------------------


def load_tbb():
    """Loads oneTBB's libtbb.so.12, which ecospy's libecosc.so links against, from the `tbb`
    package of tests/python/requirements.txt: its wheel puts the library in this environment's
    lib/, where the loader does not look, so it is loaded first by its path and libecosc.so then
    finds it by its soname. No system package is needed; without the package a system libtbb12,
    if there is one, is used."""
    import ctypes
    import importlib.metadata

    try:
        files = importlib.metadata.files("tbb") or []
    except importlib.metadata.PackageNotFoundError:
        return
    for f in files:
        if f.name == "libtbb.so.12":
            ctypes.CDLL(str(f.locate()), mode=ctypes.RTLD_GLOBAL)
            return


def run_ecos(fmu_dir, version, h, stop, work, parameters=None, coupling="kinematics"):
    """ecos (ecospy 0.7.2): its fixed-step algorithm, outputs read after each step."""
    load_tbb()
    try:
        from ecospy import EcosSimulation, EcosSimulationStructure
    except OSError as e:
        raise RuntimeError(f"ecospy's library does not load ({e}): it needs libtbb.so.12, "
                           "from the tbb package of tests/python/requirements.txt") from e

    lay = LAYOUTS[coupling]
    structure = EcosSimulationStructure()
    for name, file in (("RailVehicle", lay.vehicle), ("SlabTrack", lay.track)):
        structure.add_model(name, fmu_path(fmu_dir, file, version))
    for k in lay.wheels:
        for q in lay.to_track:
            structure.make_real_connection(f"RailVehicle::wheel[{k}].{q}",
                                           f"SlabTrack::wheel[{k}].{q}")
        for q in lay.to_vehicle:
            structure.make_real_connection(f"SlabTrack::wheel[{k}].{q}",
                                           f"RailVehicle::wheel[{k}].{q}")
    if parameters:
        structure.add_parameter_set("start", {f"{c}::{n}": v for (c, n), v in parameters.items()})
    sim = EcosSimulation(structure=structure, step_size=h)
    sim.init(parameter_set="start" if parameters else None)
    names = [f"{lay.force_from}::wheel[{k}].F" for k in lay.wheels]
    steps = round(stop / h)
    time = np.arange(0, steps + 1) * h
    values = np.empty((steps + 1, len(names)))
    values[0] = [sim.get_real(n) for n in names]
    for n in range(steps):
        sim.step(1)
        values[n + 1] = [sim.get_real(n) for n in names]
    sim.terminate()
    sim.free()
    return Run(time, {k: values[:, i] for i, k in enumerate(lay.wheels)})


# --- a plain Jacobi loop on fmpy's FMU classes ---------------------------------------------


def run_jacobi(fmu_dir, version, h, stop, work, parameters=None, vehicle_fmu=None, log=None,
               coupling="kinematics"):
    """The loop a user writes on fmpy's FMU classes (no exchange in Initialization Mode).

    `vehicle_fmu`: another vehicle FMU in place of RailVehicle (same wheel variable names).
    `log`: a list that receives (component, status, message) of every message the FMUs log."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    keep = []  # callbacks must outlive the instances

    def open_fmu(name, path):
        md = read_model_description(path)
        unzip = extract(path, unzipdir=work / f"jacobi-{name}-{version}-{h:g}")
        cls = FMU2Slave if version == 2 else FMU3Slave
        token = md.guid if version == 2 else md.instantiationToken
        fmu = cls(guid=token, unzipDirectory=unzip,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        if log is None:
            fmu.instantiate()
        elif version == 2:
            callbacks = _fmi2_callbacks(name, log)
            keep.append(callbacks)
            fmu.instantiate(callbacks=callbacks)
        else:
            def message(env, status, category, text, name=name):
                log.append((name, int(status), text.decode()))
            fmu.instantiate(logMessage=message)
        return fmu, {v.name: v.valueReference for v in md.modelVariables}

    lay = LAYOUTS[coupling]
    vehicle, vv = open_fmu("RailVehicle", vehicle_fmu or fmu_path(fmu_dir, lay.vehicle, version))
    track, tv = open_fmu("SlabTrack", fmu_path(fmu_dir, lay.track, version))
    get = "getReal" if version == 2 else "getFloat64"
    put = "setReal" if version == 2 else "setFloat64"
    for fmu in (vehicle, track):
        if version == 2:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
        else:
            fmu.enterInitializationMode(startTime=0.0)
    for (component, name), value in (parameters or {}).items():
        fmu, table = (vehicle, vv) if component == "RailVehicle" else (track, tv)
        if isinstance(value, int):
            (fmu.setInteger if version == 2 else fmu.setInt64)([table[name]], [value])
        else:
            getattr(fmu, put)([table[name]], [value])
    for fmu in (vehicle, track):
        fmu.exitInitializationMode()
    to_track = [f"wheel[{k}].{q}" for k in lay.wheels for q in lay.to_track]
    to_vehicle = [f"wheel[{k}].{q}" for k in lay.wheels for q in lay.to_vehicle]
    if lay.force_from == "SlabTrack":
        forces = [to_vehicle.index(f"wheel[{k}].F") for k in lay.wheels]
    else:
        forces = [to_track.index(f"wheel[{k}].F") for k in lay.wheels]
    steps = round(stop / h)
    time = np.arange(0, steps + 1) * h
    values = np.empty((steps + 1, len(forces)))
    for n in range(steps + 1):
        if lay.force_from == "SlabTrack":
            kin = getattr(vehicle, get)([vv[v] for v in to_track])
            getattr(track, put)([tv[v] for v in to_track], kin)
            out = getattr(track, get)([tv[v] for v in to_vehicle])
            getattr(vehicle, put)([vv[v] for v in to_vehicle], out)
            values[n] = [out[i] for i in forces]
        else:
            # The track's outputs are of its state: read them first, then the vehicle's force
            # (which depends on the rail it is given) for the track.
            out = getattr(track, get)([tv[v] for v in to_vehicle])
            getattr(vehicle, put)([vv[v] for v in to_vehicle], out)
            kin = getattr(vehicle, get)([vv[v] for v in to_track])
            getattr(track, put)([tv[v] for v in to_track], kin)
            values[n] = [kin[i] for i in forces]
        if n < steps:
            for fmu in (vehicle, track):
                fmu.doStep(currentCommunicationPoint=n * h, communicationStepSize=h)
    for fmu in (vehicle, track):
        fmu.terminate()
        fmu.freeInstance()
    return Run(time, {k: values[:, i] for i, k in enumerate(lay.wheels)})


# fmpy's logger proxy (fmpy.logging) keeps one logger per process, the last one registered,
# and every FMI 2 instance with fmpy's default callbacks logs through it: a logger registered
# here must therefore live as long as the process, or a later instance's message calls freed
# memory.
_LOGGERS = []


def _fmi2_callbacks(name, log):
    """FMI 2 callbacks whose logger appends to `log` (fmpy's proxy formats the variadic
    message before it reaches Python). Kept alive for the process (`_LOGGERS`)."""
    from ctypes import byref

    from fmpy.fmi2 import (
        calloc,
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
        free,
    )
    from fmpy.logging import addLoggerProxy

    def logger(env, instance, status, category, message):
        # fmpy's proxy is one per process: the instance name says who logged.
        log.append((instance.decode(), int(status), message.decode()))

    callbacks = fmi2CallbackFunctions()
    c_logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.logger = c_logger
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    _LOGGERS.append((c_logger, callbacks))
    return callbacks


RUNNERS = {
    "container": run_container,
    "libcosim": run_libcosim,
    "ecos": run_ecos,
    "jacobi": run_jacobi,
}
