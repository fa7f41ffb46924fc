"""SSP 2.0: the package of examples/ssp2/ (SystemStructure.ssd with FMI 3.0 typed connectors,
the parameters bound through .ssv files, the FMUs under resources/ as links to the builds in
target/fmu/) run by `slabtrack cosim` as it stands after `slabtrack fmu build`, and packed into
an archive as its header says, gives the series of the SSP 1.0 system examples/settled.ssd (the
same parameters bound inline) with the FMI 3 builds, bit for bit; the parameters do act: the
series differs from the default system's; and an FMU that is not built yet is refused with the
command that builds it."""

import shutil
import subprocess
import zipfile

import pytest

from conftest import DEFAULT_SSD, ROOT, read_timeseries
from test_reference_series import assert_same

EXAMPLE = ROOT / "examples" / "ssp2"
SETTLED = ROOT / "examples" / "settled.ssd"
#: Long enough for the leading wheel to run into the settlement zone (57.5 m, from x0 = 22 m
#: at 83.3 m/s: after 0.43 s), where the gapped pattern and the depth act.
RUN = ["--stop", "0.5", "--step", "5e-4"]


def pack(path):
    """The archive of examples/ssp2 as it stands, packed as its header says (`zip -r`, which
    stores the files the links under resources/ point to)."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(EXAMPLE / "SystemStructure.ssd", "SystemStructure.ssd")
        for f in sorted((EXAMPLE / "resources").iterdir()):
            z.write(f, f"resources/{f.name}")
    return path


def cosim(slabtrack_bin, system, out, *extra):
    proc = subprocess.run([slabtrack_bin, "cosim", system, *RUN, *extra, "--out", out],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return read_timeseries(out / "timeseries.csv")


@pytest.fixture(scope="module")
def settled(slabtrack_bin, fmu_dir, tmp_path_factory):
    return cosim(slabtrack_bin, SETTLED, tmp_path_factory.mktemp("ssp1"), "--fmi", "3")


def test_the_ssp2_archive_gives_the_series_of_the_ssp1_system(slabtrack_bin, fmu_dir, settled,
                                                               tmp_path):
    archive = pack(tmp_path / "settled.ssp")
    with zipfile.ZipFile(archive) as z:
        assert {f"resources/{m}-fmi3.fmu" for m in ("RailVehicle", "SlabTrack")} <= set(z.namelist())
    two = cosim(slabtrack_bin, archive, tmp_path / "out")
    assert two.dtype.names == settled.dtype.names
    assert_same(two, settled, "SSP 2.0 archive")


def test_the_ssp2_example_runs_as_it_stands(slabtrack_bin, fmu_dir, settled, tmp_path):
    """`slabtrack cosim examples/ssp2/SystemStructure.ssd` after `slabtrack fmu build`, as
    docs/master.md documents it: the FMUs under resources/ are the builds in target/fmu/."""
    for model in ["RailVehicle", "SlabTrack"]:
        link = EXAMPLE / "resources" / f"{model}-fmi3.fmu"
        assert link.is_symlink() and link.resolve() == (fmu_dir / f"{model}-fmi3.fmu").resolve()
    two = cosim(slabtrack_bin, EXAMPLE / "SystemStructure.ssd", tmp_path / "out")
    assert_same(two, settled, "SSP 2.0 .ssd")


def test_an_fmu_not_built_yet_is_refused_with_the_command_that_builds_it(slabtrack_bin,
                                                                         tmp_path):
    """A fresh clone before `slabtrack fmu build`: the links under resources/ point nowhere. The
    message said only "cannot open"; it names the link and the command."""
    shutil.copytree(EXAMPLE, tmp_path / "ssp2", symlinks=True)  # the links dangle there
    proc = subprocess.run([slabtrack_bin, "cosim", tmp_path / "ssp2" / "SystemStructure.ssd",
                           *RUN, "--out", tmp_path / "out"], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 1
    assert "component RailVehicle: FMU " in proc.stderr, proc.stderr
    assert "resources/RailVehicle-fmi3.fmu: cannot open" in proc.stderr, proc.stderr
    assert "a link to ../../../target/fmu/RailVehicle-fmi3.fmu" in proc.stderr, proc.stderr
    assert "target/release/slabtrack fmu build" in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists(), "refused before any work"


def test_the_bound_parameters_act(slabtrack_bin, fmu_dir, settled, tmp_path):
    default = cosim(slabtrack_bin, DEFAULT_SSD, tmp_path, "--fmi", "3")
    assert len(default) == len(settled)
    assert (default["wheel[1].F"] != settled["wheel[1].F"]).any()


def test_an_archive_without_its_fmus_says_so(slabtrack_bin, tmp_path):
    """An .ssp packed without the FMUs: the message says the archive does not hold them
    (building them would not help)."""
    archive = tmp_path / "bare.ssp"
    with zipfile.ZipFile(archive, "w") as z:
        z.write(EXAMPLE / "SystemStructure.ssd", "SystemStructure.ssd")
        for ssv in sorted((EXAMPLE / "resources").glob("*.ssv")):
            z.write(ssv, f"resources/{ssv.name}")
    proc = subprocess.run([slabtrack_bin, "cosim", archive, *RUN, "--out", tmp_path / "out"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 1
    assert "resources/RailVehicle-fmi3.fmu: cannot open" in proc.stderr, proc.stderr
    assert "the .ssp archive does not hold it" in proc.stderr, proc.stderr


def test_a_bad_value_in_an_ssv_file_is_refused_by_name(slabtrack_bin, fmu_dir, tmp_path):
    shutil.copytree(EXAMPLE, tmp_path / "ssp2")  # the FMUs copied, the links followed
    ssv = tmp_path / "ssp2" / "resources" / "track.ssv"
    ssv.write_text(ssv.read_text().replace('value="0.02"', 'value="0.5"'))
    proc = subprocess.run([slabtrack_bin, "cosim", tmp_path / "ssp2" / "SystemStructure.ssd",
                           *RUN, "--out", tmp_path / "out"], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 1
    assert "settlement.depth" in proc.stderr, proc.stderr
