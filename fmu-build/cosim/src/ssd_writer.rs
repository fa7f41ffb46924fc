//! The system a [`Master`] runs, written as an SSP 2.0 System Structure Description, so that
//! another tool opens the same coupling ([`Master::system_description`]).
//!
//! Written: every component with its source (relative to the folder the description is written
//! into, or as in the archive for a system read from an `.ssp`), a connector for every
//! connected variable and every bound parameter (`ssc:Float64` with its unit, …), the
//! parameters the system file bound (inline, as an `ssv:ParameterSet` of version 2.0), every
//! variable connection the master runs — those of terminal connections expanded, with their
//! linear transformations — and the run's start and stop time, communication step and algorithm
//! (this master's annotation). The values the master sets by its own conventions
//! (`initialization`, `input.timing`, see the crate docs) are not written: they suit this
//! master, and it sets them again when it reads the file; another importer keeps the FMUs'
//! defaults, which suit it.

use std::fmt::Write;
use std::path::{Component as PathPart, Path, PathBuf};

use slabtrack_fmi_import::xml_tree::escape;
use slabtrack_fmi_import::{Causality, DataType, Value};

use crate::system_structure::{
    ANNOTATION_TYPE, NS_SSC, NS_SSD, NS_SSV, ParameterValue, SystemStructure,
};
use crate::{Algorithm, Extrapolation, Master};

impl Master {
    /// The SSP 2.0 `.ssd` text of the system this master runs, built from `system` (the
    /// structure it was built from), with sources written relative to `dir` (where the file
    /// is to be written).
    pub fn system_description(&self, system: &SystemStructure, dir: &Path) -> String {
        let mut x = String::new();
        let _ = writeln!(
            x,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <ssd:SystemStructureDescription version=\"2.0\" name=\"{}\" \
             generationTool=\"slabtrack cosim {}\"\n    xmlns:ssd=\"{NS_SSD}\"\n    \
             xmlns:ssc=\"{NS_SSC}\"\n    xmlns:ssv=\"{NS_SSV}\">",
            escape(&system.name),
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(
            x,
            "  <ssd:System name=\"{}\">\n    <ssd:Elements>",
            escape(&system.name)
        );
        for (c, comp) in system.components.iter().enumerate() {
            let md = self.nodes[c].inst.model_description();
            let source = match &system.package {
                Some(p) => comp.source.strip_prefix(p.path()).map(Path::to_owned).ok(),
                None => None,
            }
            .unwrap_or_else(|| relative_to(&comp.source, dir));
            let _ = writeln!(
                x,
                "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" \
                 source=\"{}\">\n        <ssd:Connectors>",
                escape(&comp.name),
                escape(&source.to_string_lossy().replace('\\', "/"))
            );
            let mut names: Vec<&str> = Vec::new();
            for conn in &self.connections {
                for (element, connector) in [
                    (&conn.start_element, &conn.start_connector),
                    (&conn.end_element, &conn.end_connector),
                ] {
                    if *element == comp.name && !names.contains(&connector.as_str()) {
                        names.push(connector);
                    }
                }
            }
            for p in &comp.parameters {
                if !names.contains(&p.name.as_str()) {
                    names.push(&p.name);
                }
            }
            for name in names {
                let Some(v) = md.find(name).map(|i| &md.variables[i]) else {
                    continue;
                };
                let kind = match v.causality {
                    Causality::Input => "input",
                    Causality::Output => "output",
                    Causality::CalculatedParameter => "calculatedParameter",
                    Causality::StructuralParameter => "structuralParameter",
                    Causality::Local => "local",
                    _ => "parameter",
                };
                let unit = v
                    .unit
                    .as_ref()
                    .map(|u| format!(" unit=\"{}\"", escape(u)))
                    .unwrap_or_default();
                let ty = match v.ty {
                    DataType::Real => format!("<ssc:Float64{unit}/>"),
                    DataType::Float32 => format!("<ssc:Float32{unit}/>"),
                    DataType::Integer => "<ssc:Int32/>".into(),
                    DataType::Int64 => "<ssc:Int64/>".into(),
                    DataType::Boolean => "<ssc:Boolean/>".into(),
                    DataType::String => "<ssc:String/>".into(),
                    DataType::Enumeration | DataType::Other => String::new(),
                };
                let _ = writeln!(
                    x,
                    "          <ssd:Connector name=\"{}\" kind=\"{kind}\">{ty}</ssd:Connector>",
                    escape(name)
                );
            }
            x.push_str("        </ssd:Connectors>\n");
            if !comp.parameters.is_empty() {
                let _ = writeln!(
                    x,
                    "        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>\n          \
                     <ssv:ParameterSet version=\"2.0\" name=\"{}\"><ssv:Parameters>",
                    escape(&comp.name)
                );
                for p in &comp.parameters {
                    let int_type = match md.find(&p.name).map(|i| md.variables[i].ty) {
                        Some(DataType::Int64) => "Int64",
                        _ => "Int32",
                    };
                    let value = match &p.value {
                        ParameterValue::Plain(Value::Real(r)) => format!(
                            "<ssv:Float64 value=\"{r:?}\"{}/>",
                            p.unit
                                .as_ref()
                                .map(|u| format!(" unit=\"{}\"", escape(u)))
                                .unwrap_or_default()
                        ),
                        ParameterValue::Plain(Value::Integer(i)) => {
                            format!("<ssv:{int_type} value=\"{i}\"/>")
                        }
                        ParameterValue::Plain(Value::Boolean(b)) => {
                            format!("<ssv:Boolean value=\"{b}\"/>")
                        }
                        ParameterValue::Plain(Value::String(s)) => {
                            format!("<ssv:String value=\"{}\"/>", escape(s))
                        }
                        ParameterValue::Enumeration(e) => {
                            format!("<ssv:Enumeration value=\"{}\"/>", escape(e))
                        }
                    };
                    let _ = writeln!(
                        x,
                        "            <ssv:Parameter name=\"{}\">{value}</ssv:Parameter>",
                        escape(&p.name)
                    );
                }
                x.push_str(
                    "          </ssv:Parameters></ssv:ParameterSet>\n        \
                     </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>\n",
                );
            }
            x.push_str("      </ssd:Component>\n");
        }
        x.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
        for conn in &self.connections {
            let _ = write!(
                x,
                "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" \
                 endElement=\"{}\" endConnector=\"{}\"",
                escape(&conn.start_element),
                escape(&conn.start_connector),
                escape(&conn.end_element),
                escape(&conn.end_connector)
            );
            if conn.factor == 1.0 && conn.offset == 0.0 {
                x.push_str("/>\n");
            } else {
                let _ = writeln!(
                    x,
                    ">\n        <ssc:LinearTransformation factor=\"{:?}\" offset=\"{:?}\"/>\n      \
                     </ssd:Connection>",
                    conn.factor, conn.offset
                );
            }
        }
        let s = &self.settings;
        let _ = write!(
            x,
            "    </ssd:Connections>\n  </ssd:System>\n  \
             <ssd:DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\">\n    \
             <ssd:Annotations>\n      <ssc:Annotation type=\"{ANNOTATION_TYPE}\">\n        \
             <CoSimulation stepSize=\"{:?}\" algorithm=\"{}\"{}{}/>\n      </ssc:Annotation>\n    \
             </ssd:Annotations>\n  </ssd:DefaultExperiment>\n\
             </ssd:SystemStructureDescription>\n",
            s.start,
            s.stop,
            s.step,
            s.algorithm.as_str(),
            if s.interface_jacobian {
                " interfaceJacobian=\"true\""
            } else {
                ""
            },
            if s.extrapolation == Extrapolation::Linear && s.algorithm != Algorithm::Iterative {
                " extrapolation=\"linear\""
            } else {
                ""
            }
        );
        x
    }
}

/// `path` relative to the folder `dir` (both made absolute), with `..` where they part; the
/// absolute path when they share no more than the root.
fn relative_to(path: &Path, dir: &Path) -> PathBuf {
    let absolute = |p: &Path| {
        let p = std::path::absolute(p).unwrap_or_else(|_| p.to_owned());
        // Lexically normalized: `a/../b` is `b`.
        let mut out = PathBuf::new();
        for part in p.components() {
            match part {
                PathPart::ParentDir => {
                    out.pop();
                }
                PathPart::CurDir => {}
                other => out.push(other),
            }
        }
        out
    };
    let (path, dir) = (absolute(path), absolute(dir));
    let common = path
        .components()
        .zip(dir.components())
        .take_while(|(a, b)| a == b)
        .count();
    if common <= 1 {
        return path;
    }
    let mut out = PathBuf::new();
    for _ in dir.components().skip(common) {
        out.push("..");
    }
    for part in path.components().skip(common) {
        out.push(part);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths_climb_where_the_folders_part() {
        assert_eq!(
            relative_to(Path::new("/a/b/target/fmu/x.fmu"), Path::new("/a/b/out")),
            Path::new("../target/fmu/x.fmu")
        );
        assert_eq!(
            relative_to(
                Path::new("/a/examples/../target/x.fmu"),
                Path::new("/a/target")
            ),
            Path::new("x.fmu")
        );
        assert_eq!(
            relative_to(Path::new("/work/x.fmu"), Path::new("/tmp")),
            Path::new("/work/x.fmu")
        );
    }
}
