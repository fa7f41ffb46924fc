"""The SlabTrack FMUs (FMI 2.0 and 3.0) under fmpy: validation, simulation, rollback, errors."""

import ctypes
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from conftest import RELEASE

class Slave:
    """The few calls the tests need, the same for FMI 2 and FMI 3."""

    def __init__(self, path, unzip_dir, name="instance"):
        self.md = read_model_description(path)
        self.v3 = self.md.fmiVersion.startswith("3")
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        cls = FMU3Slave if self.v3 else FMU2Slave
        token = self.md.instantiationToken if self.v3 else self.md.guid
        self.fmu = cls(
            guid=token,
            unzipDirectory=unzip_dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()
        self.t = 0.0

    def init(self, z=0.001):
        if self.v3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        self.set({f"wheel[{k}].z": z for k in range(1, 5)})
        self.fmu.exitInitializationMode()

    def set(self, values):
        vrs = [self.vr[n] for n in values]
        (self.fmu.setFloat64 if self.v3 else self.fmu.setReal)(vrs, list(values.values()))

    def get(self, names):
        vrs = [self.vr[n] for n in names]
        return list((self.fmu.getFloat64 if self.v3 else self.fmu.getReal)(vrs))

    def step(self, h):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def run(self, n, h=1e-3, start=0):
        forces = []
        for i in range(start, start + n):
            self.set({f"wheel[{k}].z": 0.001 + 1e-5 * np.sin(i + k) for k in range(1, 5)})
            self.step(h)
            forces += self.get([f"wheel[{k}].F" for k in range(1, 5)] + ["wheel[1].rail_z"])
        return forces

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.fixture(params=["fmi2", "fmi3"])
def slabtrack(request, fmu_dir, tmp_path):
    path = fmu_dir / f"SlabTrack-{request.param}.fmu"
    return path, extract(path, tmp_path / "unzip")


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_validate_fmu_reports_no_problem(fmu_dir, version):
    assert validate_fmu(str(fmu_dir / f"SlabTrack-{version}.fmu")) == []


def test_fmu_layout_and_wheel_count(fmu_dir, tmp_path):
    import zipfile

    names = set(zipfile.ZipFile(fmu_dir / "SlabTrack-fmi2.fmu").namelist())
    assert {"modelDescription.xml", "binaries/linux64/SlabTrack.so", "resources/config.toml",
            "resources/scenario.toml", "documentation/index.html"} <= names
    names = set(zipfile.ZipFile(fmu_dir / "SlabTrack-fmi3.fmu").namelist())
    assert "binaries/x86_64-linux/SlabTrack.so" in names
    # Another wheel count: packaged, instantiable, and the guid follows the interface.
    out = tmp_path / "eight"
    subprocess.run([RELEASE / "slabtrack", "fmu", "build", "--wheels", "8", "--out", out], check=True,
                   capture_output=True)
    md = read_model_description(out / "SlabTrack-fmi2.fmu")
    assert "wheel[8].F" in {v.name for v in md.modelVariables}
    assert md.guid != read_model_description(fmu_dir / "SlabTrack-fmi2.fmu").guid
    assert validate_fmu(str(out / "SlabTrack-fmi3.fmu")) == []
    result = simulate_fmu(out / "SlabTrack-fmi2.fmu", stop_time=0.002, output_interval=1e-3,
                          output=["wheel[8].F"])
    assert np.all(np.isfinite(result["wheel[8].F"]))


def test_simulate_fmu_fmi2_and_fmi3_agree(fmu_dir):
    results = []
    for version in ["fmi2", "fmi3"]:
        results.append(simulate_fmu(
            fmu_dir / f"SlabTrack-{version}.fmu", stop_time=0.01, output_interval=1e-3,
            start_values={"wheel[1].z": 0.001, "settlement.pattern": 3},
            output=["wheel[1].F", "wheel[1].rail_z", "probe.rail.z", "solver.iterations"]))
    a, b = results
    assert a["wheel[1].F"][0] > 0
    for name in ["wheel[1].F", "wheel[1].rail_z", "probe.rail.z"]:
        assert np.all(np.isfinite(a[name]))
        assert np.array_equal(a[name], b[name])


def test_rollback_is_bit_identical(slabtrack, tmp_path):
    path, unzip = slabtrack
    s = Slave(path, unzip)
    s.init()
    s.run(5)
    state = s.fmu.getFMUState()
    t = s.t
    first = s.run(10, start=5)
    s.fmu.setFMUState(state)
    s.t = t
    assert s.run(10, start=5) == first
    blob = s.fmu.serializeFMUState(state) if s.v3 else s.fmu.serializeFMUstate(state)
    # Into a fresh instance of its own, still in Instantiated.
    fresh = Slave(path, extract(path, tmp_path / "fresh"), "fresh")
    restored = fresh.fmu.deserializeFMUState(blob) if fresh.v3 else fresh.fmu.deSerializeFMUstate(blob)
    fresh.fmu.setFMUState(restored)
    fresh.t = t
    assert fresh.run(10, start=5) == first
    s.fmu.freeFMUState(state)
    fresh.fmu.freeFMUState(restored)
    s.free()
    fresh.free()


def test_errors_return_error_statuses_and_the_process_survives(slabtrack):
    path, unzip = slabtrack
    s = Slave(path, unzip)
    lib = s.fmu.dll
    prefix = "fmi3" if s.v3 else "fmi2"
    # Null instance, straight through ctypes.
    do_step = getattr(lib, f"{prefix}DoStep")
    flags = [None] * 4 if s.v3 else []
    assert do_step(None, ctypes.c_double(0.0), ctypes.c_double(1e-3), 0, *flags) == 3
    getattr(lib, f"{prefix}FreeInstance")(None)
    # Illegal call sequence.
    with pytest.raises(FMICallException) as e:
        s.step(1e-3)
    assert e.value.status == 3
    s.init()
    # NaN input, unknown value reference, setting an output, fixed parameter after init.
    for bad in [{"wheel[1].z": float("nan")}, {"wheel[1].F": 1.0}, {"settlement.depth": 0.01}]:
        with pytest.raises(FMICallException) as e:
            s.set(bad)
        assert e.value.status == 3
    with pytest.raises(FMICallException):
        (s.fmu.setFloat64 if s.v3 else s.fmu.setReal)([4_000_000], [0.0])
    # Zero and negative steps, a step that does not start at the current time.
    for t, h in [(0.0, 0.0), (0.0, -1e-3), (0.5, 1e-3)]:
        with pytest.raises(FMICallException):
            s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    # Nothing was lost.
    s.run(3)
    s.free()


def test_wrong_token_and_invalid_parameters(slabtrack):
    path, unzip = slabtrack
    md = read_model_description(path)
    cls = FMU3Slave if md.fmiVersion.startswith("3") else FMU2Slave
    fmu = cls(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzip,
              modelIdentifier="SlabTrack", instanceName="wrong")
    with pytest.raises(Exception, match="instantiate"):
        fmu.instantiate()
    s = Slave(path, unzip)
    with pytest.raises(FMICallException):
        s.set({"settlement.depth": -0.003})
    s.set({"settlement.start": 119.0})
    with pytest.raises(FMICallException):
        s.init()
    s.fmu.freeInstance()


def rss_kib() -> int:
    for line in pathlib.Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def test_ten_thousand_instantiate_free_cycles_do_not_grow_memory(fmu_dir, tmp_path):
    path = fmu_dir / "SlabTrack-fmi2.fmu"
    s = Slave(path, extract(path, tmp_path / "unzip"))
    free = s.fmu.fmi2FreeInstance
    free(s.fmu.component)
    for _ in range(500):
        s.fmu.instantiate()
        free(s.fmu.component)
    before = rss_kib()
    for _ in range(10_000):
        s.fmu.instantiate()
        free(s.fmu.component)
    growth = rss_kib() - before
    s.fmu.freeLibrary()
    print(f"RSS growth over 10 000 cycles: {growth} KiB")
    assert growth < 4096


def test_two_instances_in_one_process_match_one(slabtrack, tmp_path):
    path, unzip = slabtrack
    alone = Slave(path, unzip, "alone")
    alone.init()
    reference = alone.run(20)
    alone.free()
    a = Slave(path, unzip, "a")
    b = Slave(path, extract(path, tmp_path / "other"), "b")
    a.init()
    b.init()
    ra, rb = [], []
    for chunk in range(4):
        ra += a.run(5, start=5 * chunk)
        rb += b.run(5, start=5 * chunk)
    assert ra == reference
    assert rb == reference
    a.free()
    b.free()


def test_timoshenko_rail_parameter(fmu_dir):
    """rail.theory = timoshenko (2) reaches the track: in the static start under the static
    wheel loads the rail deflects more than the Euler rail (its shear adds compliance: under a
    unit load on the flat default track 1.228e-8 against 1.151e-8 m/N, tests/receptance.rs),
    by less than a fifth (the wheel load is part of what bends the rail, beside its weight);
    with the modal track it is refused with an error status."""
    path = fmu_dir / "SlabTrack-fmi2.fmu"
    z = {}
    for theory in (1, 2):
        r = simulate_fmu(path, stop_time=0.002, output_interval=1e-3,
                         start_values={"wheel[1].z": 0.001, "rail.theory": theory},
                         output=["wheel[1].rail_z"])
        assert np.all(np.isfinite(r["wheel[1].rail_z"]))
        z[theory] = r["wheel[1].rail_z"][0]
    assert 1.0 < z[2] / z[1] < 1.2, z
    with pytest.raises(Exception, match="ExitInitializationMode failed"):
        simulate_fmu(path, stop_time=0.002, output_interval=1e-3,
                     start_values={"rail.theory": 2, "numerics.discretization": 2})
