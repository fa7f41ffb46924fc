//! `slabtrack cosim` refuses unusable inputs with a message naming the file, component or
//! variable, exits with status 1 and never panics.

use std::io::Write;
use std::path::Path;
use std::process::Command;

fn cosim(args: &[&str], dir: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_slabtrack"))
        .arg("cosim")
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run slabtrack");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    (out.status.code().unwrap_or(-1), stderr)
}

const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="t"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="s">
    <ssd:Elements>
      <ssd:Component name="A" source="a.fmu"/>
    </ssd:Elements>
    <ssd:Connections>CONNECTIONS</ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>"#;

fn write_ssd(dir: &Path, connections: &str) {
    std::fs::write(dir.join("s.ssd"), SSD.replace("CONNECTIONS", connections)).unwrap();
}

fn write_fmu(path: &Path, model_description: &str, with_binary: bool) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(model_description.as_bytes()).unwrap();
    if with_binary {
        zip.start_file("binaries/linux64/A.so", opts).unwrap();
        zip.write_all(b"not an ELF file").unwrap();
    }
    zip.finish().unwrap();
}

const CS_MD: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="A" guid="{g}">
  <CoSimulation modelIdentifier="A"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

#[test]
fn missing_system_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let (code, err) = cosim(&["nothere.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("nothere.ssd"), "{err}");
}

#[test]
fn default_system_names_the_missing_fmu_and_fmi3_switches_files() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = tempfile::tempdir().unwrap();
    let out_arg = out.path().to_string_lossy().into_owned();
    if repo.join("target/fmu/RailVehicle-fmi2.fmu").exists() {
        return; // the real FMUs are built: nothing to refuse
    }
    let (code, err) = cosim(&["--out", &out_arg], &repo);
    assert_eq!(code, 1);
    assert!(err.contains("target/fmu/RailVehicle-fmi2.fmu"), "{err}");
    let (code, err) = cosim(&["--fmi", "3", "--out", &out_arg], &repo);
    assert_eq!(code, 1);
    assert!(err.contains("target/fmu/RailVehicle-fmi3.fmu"), "{err}");
}

#[test]
fn a_file_that_is_not_a_zip_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_ssd(dir.path(), "");
    std::fs::write(dir.path().join("a.fmu"), b"hello").unwrap();
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(
        err.contains("a.fmu") && err.contains("not a readable zip archive"),
        "{err}"
    );
}

#[test]
fn model_exchange_fmu_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_ssd(dir.path(), "");
    let md = CS_MD.replace("<CoSimulation", "<ModelExchange");
    write_fmu(&dir.path().join("a.fmu"), &md, true);
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(
        err.contains("a.fmu") && err.contains("not a co-simulation FMU"),
        "{err}"
    );
}

#[test]
fn missing_binary_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_ssd(dir.path(), "");
    write_fmu(&dir.path().join("a.fmu"), CS_MD, false);
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("binaries/linux64/A.so is missing"), "{err}");
}

#[test]
fn unloadable_binary_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_ssd(dir.path(), "");
    write_fmu(&dir.path().join("a.fmu"), CS_MD, true);
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("cannot load its shared library"), "{err}");
}

#[test]
fn malformed_system_is_refused_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.ssd"), "<ssd:System").unwrap();
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("s.ssd"), "{err}");
}

#[test]
fn bad_settings_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_ssd(dir.path(), "");
    let (code, err) = cosim(&["s.ssd", "--step=0"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("--step 0"), "{err}");
    let (code, err) = cosim(
        &[
            "s.ssd",
            "--algorithm",
            "iterative",
            "--extrapolation",
            "linear",
        ],
        dir.path(),
    );
    assert_eq!(code, 1);
    assert!(
        err.contains("--extrapolation linear: for --algorithm jacobi or gauss-seidel"),
        "{err}"
    );
    std::fs::write(
        dir.path().join("e.ssd"),
        SSD.replace("CONNECTIONS", "")
            .replace(
                r#"xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">"#,
                r#"xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon">"#,
            )
            .replace(
                r#"stopTime="1"/>"#,
                r#"stopTime="1"><ssd:Annotations><ssc:Annotation type="org.slabtrack.cosim">
      <CoSimulation stepSize="1e-3" algorithm="gauss-seidel" extrapolation="cubic"/>
    </ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>"#,
            ),
    )
    .unwrap();
    let (code, err) = cosim(&["e.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(
        err.contains(r#"annotation extrapolation="cubic": expected none or linear"#),
        "{err}"
    );
}

fn write_archive(path: &Path, build: impl FnOnce(&mut zip::ZipWriter<std::fs::File>)) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(CS_MD.as_bytes()).unwrap();
    build(&mut zip);
    zip.finish().unwrap();
}

/// An FMU archive that expanded to 1.5 GiB was unpacked without a limit: the sizes are
/// checked before anything is written (1 GiB at most), nothing is left in the temporary folder.
#[test]
fn an_archive_that_unpacks_to_too_much_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_ssd(dir.path(), "");
    write_archive(&dir.path().join("a.fmu"), |zip| {
        let opts = zip::write::SimpleFileOptions::default()
            .compression_level(Some(1))
            .large_file(true);
        zip.start_file("resources/zeros", opts).unwrap();
        let chunk = vec![0u8; 1 << 20];
        for _ in 0..1536 {
            zip.write_all(&chunk).unwrap();
        }
    });
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(
        err.contains("a.fmu")
            && err.contains("the archive unpacks to 1610612")
            && err.contains("at most 1073741824"),
        "{err}"
    );
}

/// Entries outside the FMU's folder, symbolic links and archives of too many entries were
/// unpacked as they came.
#[test]
fn archive_entries_must_be_files_inside_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    write_ssd(dir.path(), "");
    let opts = zip::write::SimpleFileOptions::default();
    write_archive(&dir.path().join("a.fmu"), |zip| {
        zip.start_file("../escape.txt", opts).unwrap();
        zip.write_all(b"x").unwrap();
    });
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(
        err.contains("\"../escape.txt\" would be unpacked outside"),
        "{err}"
    );
    assert!(!dir.path().join("escape.txt").exists());

    write_archive(&dir.path().join("a.fmu"), |zip| {
        zip.add_symlink("binaries/linux64/A.so", "/etc/passwd", opts)
            .unwrap();
    });
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("is a symbolic link"), "{err}");

    write_archive(&dir.path().join("a.fmu"), |zip| {
        for i in 0..10_001 {
            zip.start_file(format!("resources/{i}"), opts).unwrap();
        }
    });
    let (code, err) = cosim(&["s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(
        err.contains("10002 entries, an FMU may have at most 10000"),
        "{err}"
    );
}
