//! The SSP 1.0 and 2.0 System Structure Description reader: [`SystemStructure`], from an `.ssd`
//! file or an `.ssp` archive.
//!
//! Reads one flat system:
//!
//! ```text
//! ssd:SystemStructureDescription version="1.0" | "2.0"
//!   ssd:System
//!     ssd:Elements/ssd:Component name source(.fmu, relative to the .ssd)
//!       ssd:Connectors/ssd:Connector name kind [ssc:Real unit | ssc:Float64 unit | ssc:Integer | …]
//!       ssd:ParameterBindings/ssd:ParameterBinding [source=.ssv] [prefix]
//!         ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter name
//!           ssv:Real | ssv:Float64 | ssv:Int32 | … value [unit] | ssv:Boolean | ssv:String | ssv:Enumeration
//!     ssd:Connections/ssd:Connection startElement startConnector endElement endConnector
//!       [ssc:LinearTransformation factor offset]
//!     ssd:Annotations/ssc:Annotation type="org.slabtrack.cosim"
//!       <TerminalConnection startElement=… [startTerminal=…] endElement=… [endTerminal=…]/>
//!   ssd:DefaultExperiment startTime stopTime
//!     ssd:Annotations/ssc:Annotation type="org.slabtrack.cosim"
//!       <CoSimulation stepSize=… algorithm=… [interfaceJacobian="true"] [extrapolation=…]/>
//!                                                                     (this master's extension)
//! ```
//!
//! SSP 2.0 keeps the namespaces of SSP 1.0 (`http://ssp-standard.org/SSP1/…`) and tells itself
//! apart by `version="2.0"` on the root (and on an `ssv:ParameterSet`); what 2.0 adds is typed
//! connectors and values of FMI 3.0 (`Float64`, `Int8` … `UInt64`, `Binary`, `Clock`), array
//! connectors (`ssc:Dimension`, `startIndices` / `endIndices`), the connector kind
//! `unspecified`, `implementation` on a component and `sourceBase` on a binding.
//!
//! An `.ssp` archive is unpacked within the importer's bounds
//! ([`unpack_archive`]) into a temporary folder
//! that lives as long as the [`SystemStructure`]; its `SystemStructure.ssd` is read and relative
//! sources resolve inside the archive.
//!
//! Elements are matched by namespace URI, so any prefix works. What is not implemented is
//! refused with a message naming the element or attribute rather than ignored: nested systems,
//! system-level connectors and parameter bindings, signal dictionaries, parameter mappings, array connectors, clocks,
//! binary values, transformations other than linear, Model Exchange or Scheduled Execution
//! implementations, bindings relative to the component, connectors without a kind or of a kind
//! SSP does not define (see [`CONNECTOR_KINDS`]), numbers that are not finite, versions other
//! than 1.0 and 2.0, and a system file (or a bound .ssv) that is not a regular file or is larger
//! than [`MAX_SYSTEM_BYTES`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use slabtrack_fmi_import::Value;
use slabtrack_fmi_import::archive::{ArchiveError, unpack_archive};
use slabtrack_fmi_import::xml_tree::{self as xml, Element};

use crate::CosimError;

/// `ssd:` namespace.
pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// `ssv:` namespace.
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// `ssc:` namespace.
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// `type` of the annotation that carries this master's step size and algorithm.
pub const ANNOTATION_TYPE: &str = "org.slabtrack.cosim";

/// The versions of SSP read (the `version` attribute of the root and of a parameter set).
pub const SSP_VERSIONS: [&str; 2] = ["1.0", "2.0"];

/// The connector kinds of SSP 1.0 (`input`, `output`, `inout`, `parameter`,
/// `calculatedParameter`) and those SSP 2.0 adds.
pub const CONNECTOR_KINDS: [&str; 9] = [
    "input",
    "output",
    "inout",
    "parameter",
    "calculatedParameter",
    "structuralParameter",
    "constant",
    "local",
    "unspecified",
];

/// The entry of an `.ssp` archive that holds the default system.
pub const SSP_ROOT_ENTRY: &str = "SystemStructure.ssd";

/// Largest .ssd or .ssv file read (16 MiB; the default system is 7 kB).
pub const MAX_SYSTEM_BYTES: u64 = 16 << 20;

/// Reads a system or parameter file: a regular file of at most [`MAX_SYSTEM_BYTES`].
fn read_file(path: &Path) -> Result<String, CosimError> {
    let io = |source| CosimError::Io {
        path: path.to_owned(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(CosimError::Ssd {
            path: path.to_owned(),
            message: "not a regular file".into(),
        });
    }
    if meta.len() > MAX_SYSTEM_BYTES {
        return Err(CosimError::Ssd {
            path: path.to_owned(),
            message: format!(
                "{} bytes: a system file may have at most {MAX_SYSTEM_BYTES}",
                meta.len()
            ),
        });
    }
    std::fs::read_to_string(path).map_err(io)
}

/// Parses a finite number.
fn finite(v: &str) -> Option<f64> {
    v.trim().parse::<f64>().ok().filter(|x| x.is_finite())
}

/// A declared connector of a component.
#[derive(Debug, Clone)]
pub struct Connector {
    /// Variable name.
    pub name: String,
    /// `input`, `output`, `parameter`, …
    pub kind: String,
    /// Type element name (`Real`, `Integer`, …), if given.
    pub ty: Option<String>,
    /// Unit on the type element, if given.
    pub unit: Option<String>,
}

/// A parameter value bound to a component.
#[derive(Debug, Clone)]
pub struct Parameter {
    /// Variable name (with the binding's prefix applied).
    pub name: String,
    /// Value.
    pub value: ParameterValue,
    /// Unit written beside a Real value, if any.
    pub unit: Option<String>,
}

/// A parameter value as written in SSV.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    /// Numeric, integer, boolean or string value.
    Plain(Value),
    /// An enumeration item name (mapped to its value by the FMU's type definitions).
    Enumeration(String),
}

/// One `ssd:Component`.
#[derive(Debug, Clone)]
pub struct Component {
    /// Element name (used as the instance name).
    pub name: String,
    /// The FMU file, resolved against the .ssd's directory.
    pub source: PathBuf,
    /// Declared connectors.
    pub connectors: Vec<Connector>,
    /// Bound parameter values, in document order.
    pub parameters: Vec<Parameter>,
}

/// One `ssd:Connection` from an output to an input.
#[derive(Debug, Clone)]
pub struct Connection {
    /// Source component.
    pub start_element: String,
    /// Source variable.
    pub start_connector: String,
    /// Destination component.
    pub end_element: String,
    /// Destination variable.
    pub end_connector: String,
    /// `ssc:LinearTransformation` factor (1 if none): end = factor · start + offset.
    pub factor: f64,
    /// `ssc:LinearTransformation` offset (0 if none).
    pub offset: f64,
}

impl std::fmt::Display for Connection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}.{} -> {}.{}",
            self.start_element, self.start_connector, self.end_element, self.end_connector
        )
    }
}

/// A connection of two components by their FMI 3.0 terminals, this master's annotation
/// (`TerminalConnection`): expanded into variable connections when the FMUs are loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct TerminalConnection {
    /// One component.
    pub start_element: String,
    /// Its terminal; `None`: every terminal, each paired with the other's terminal of that name.
    pub start_terminal: Option<String>,
    /// The other component.
    pub end_element: String,
    /// Its terminal (`None`: the same name as `start_terminal`).
    pub end_terminal: Option<String>,
}

impl std::fmt::Display for TerminalConnection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let all = "*".to_owned();
        let a = self.start_terminal.as_ref().unwrap_or(&all);
        let b = self.end_terminal.as_ref().unwrap_or(a);
        write!(
            f,
            "terminals {}.{a} <-> {}.{b}",
            self.start_element, self.end_element
        )
    }
}

/// A parsed system structure: the components, their parameters and the connections.
#[derive(Debug, Clone)]
pub struct SystemStructure {
    /// The .ssd file (inside the unpacked archive for an .ssp).
    pub path: PathBuf,
    /// The `version` of the document, `1.0` or `2.0`.
    pub version: String,
    /// System name.
    pub name: String,
    /// Components in document order.
    pub components: Vec<Component>,
    /// Connections in document order.
    pub connections: Vec<Connection>,
    /// Connections by terminals (this master's annotation on the system), in document order.
    pub terminal_connections: Vec<TerminalConnection>,
    /// `DefaultExperiment/@startTime`.
    pub start_time: Option<f64>,
    /// `DefaultExperiment/@stopTime`.
    pub stop_time: Option<f64>,
    /// Communication step from this master's annotation.
    pub step: Option<f64>,
    /// Algorithm name from this master's annotation.
    pub algorithm: Option<String>,
    /// `interfaceJacobian` of this master's annotation (the iterative algorithm's Newton
    /// step from the FMUs' directional derivatives).
    pub interface_jacobian: Option<String>,
    /// `extrapolation` of this master's annotation (`none` or `linear`, see
    /// [`Extrapolation`](crate::Extrapolation)).
    pub extrapolation: Option<String>,
    /// The folder an .ssp archive was unpacked into, removed when the last clone is dropped.
    pub package: Option<Arc<tempfile::TempDir>>,
}

impl SystemStructure {
    /// Reads and checks the .ssd at `path` (and any .ssv files it binds), or the
    /// `SystemStructure.ssd` of the `.ssp` archive at `path`.
    pub fn load(path: &Path) -> Result<SystemStructure, CosimError> {
        Self::load_with(path, |_| {})
    }

    /// As [`SystemStructure::load`]; `unpacking_into` is told the folder before an .ssp archive
    /// is unpacked (a host that may end the process removes it then).
    pub fn load_with(
        path: &Path,
        unpacking_into: impl FnOnce(&Path),
    ) -> Result<SystemStructure, CosimError> {
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ssp"))
        {
            return Self::load_package(path, unpacking_into);
        }
        let text = read_file(path)?;
        Self::parse(&text, path)
    }

    fn load_package(
        path: &Path,
        unpacking_into: impl FnOnce(&Path),
    ) -> Result<SystemStructure, CosimError> {
        let dir = tempfile::Builder::new()
            .prefix("slabtrack-ssp-")
            .tempdir()
            .map_err(|source| CosimError::Io {
                path: std::env::temp_dir(),
                source,
            })?;
        unpacking_into(dir.path());
        unpack_archive(path, dir.path(), "an SSP").map_err(|e| match e {
            ArchiveError::Open(source) => CosimError::Io {
                path: path.to_owned(),
                source,
            },
            ArchiveError::Refused(message) => CosimError::Ssd {
                path: path.to_owned(),
                message,
            },
        })?;
        let ssd = dir.path().join(SSP_ROOT_ENTRY);
        if !ssd.is_file() {
            return Err(CosimError::Ssd {
                path: path.to_owned(),
                message: format!(
                    "the archive has no {SSP_ROOT_ENTRY} at its root, which an SSP must have"
                ),
            });
        }
        let text = read_file(&ssd)?;
        let mut system = Self::parse(&text, &ssd)?;
        system.package = Some(Arc::new(dir));
        Ok(system)
    }

    /// Parses .ssd text; `path` locates relative sources and names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<SystemStructure, CosimError> {
        let err = |message: String| CosimError::Ssd {
            path: path.to_owned(),
            message,
        };
        let base = path.parent().unwrap_or(Path::new("."));
        let root = xml::parse(text).map_err(err)?;
        if root.name != "SystemStructureDescription" || root.ns.as_deref() != Some(NS_SSD) {
            return Err(err(format!(
                "root element is <{}> in namespace {:?}, expected ssd:SystemStructureDescription \
                 ({NS_SSD})",
                root.name,
                root.ns.as_deref().unwrap_or("none")
            )));
        }
        let version = version_of(&root, "ssd:SystemStructureDescription").map_err(err)?;
        let system = root
            .child_ns(NS_SSD, "System")
            .ok_or_else(|| err("no <ssd:System>".into()))?;
        let name = system.attr("name").unwrap_or("system").to_owned();
        if system
            .child_ns(NS_SSD, "Connectors")
            .is_some_and(|c| !c.children.is_empty())
        {
            return Err(err(
                "system-level connectors are not supported: connect components directly".into(),
            ));
        }
        if system.child_ns(NS_SSD, "ParameterBindings").is_some() {
            return Err(err(
                "<ssd:ParameterBindings> on the system are not supported (there are no system \
                 connectors): bind parameters to components"
                    .into(),
            ));
        }
        if system.child_ns(NS_SSD, "SignalDictionaries").is_some() {
            return Err(err(
                "<ssd:SignalDictionaries> is not supported: connect components directly".into(),
            ));
        }
        let mut components = Vec::new();
        if let Some(elements) = system.child_ns(NS_SSD, "Elements") {
            for e in &elements.children {
                match e.name.as_str() {
                    "Component" => components.push(component(e, base, path)?),
                    "System" => return Err(err("nested systems are not supported".into())),
                    other => {
                        return Err(err(format!("element <{other}> is not supported")));
                    }
                }
            }
        }
        if components.is_empty() {
            return Err(err("the system has no components".into()));
        }
        for (i, c) in components.iter().enumerate() {
            if components[..i].iter().any(|d| d.name == c.name) {
                return Err(err(format!("two components are named \"{}\"", c.name)));
            }
        }
        let mut connections = Vec::new();
        if let Some(list) = system.child_ns(NS_SSD, "Connections") {
            for c in list.children_ns(NS_SSD, "Connection") {
                connections.push(connection(c).map_err(err)?);
            }
        }
        let terminal_connections = our_annotation(system)
            .map(|a| {
                a.children_named("TerminalConnection")
                    .map(terminal_connection)
                    .collect::<Result<Vec<_>, _>>()
            })
            .transpose()
            .map_err(err)?
            .unwrap_or_default();
        let de = root.child_ns(NS_SSD, "DefaultExperiment");
        let num = |e: Option<&Element>, a: &str| -> Result<Option<f64>, CosimError> {
            match e.and_then(|e| e.attr(a)) {
                None => Ok(None),
                Some(v) => finite(v).map(Some).ok_or_else(|| {
                    err(format!(
                        "DefaultExperiment {a}=\"{v}\" is not a finite number"
                    ))
                }),
            }
        };
        let start_time = num(de, "startTime")?;
        let stop_time = num(de, "stopTime")?;
        let ours = de
            .and_then(our_annotation)
            .and_then(|a| a.child("CoSimulation"));
        let step = match ours.and_then(|o| o.attr("stepSize")) {
            None => None,
            Some(v) => Some(finite(v).ok_or_else(|| {
                err(format!(
                    "annotation stepSize=\"{v}\" is not a finite number"
                ))
            })?),
        };
        Ok(SystemStructure {
            path: path.to_owned(),
            version,
            name,
            components,
            connections,
            terminal_connections,
            start_time,
            stop_time,
            step,
            algorithm: ours.and_then(|o| o.attr("algorithm")).map(str::to_owned),
            interface_jacobian: ours
                .and_then(|o| o.attr("interfaceJacobian"))
                .map(str::to_owned),
            extrapolation: ours
                .and_then(|o| o.attr("extrapolation"))
                .map(str::to_owned),
            package: None,
        })
    }
}

/// This master's annotation among an element's `ssd:Annotations`, if any.
fn our_annotation(e: &Element) -> Option<&Element> {
    e.child_ns(NS_SSD, "Annotations")
        .into_iter()
        .flat_map(|a| a.children_ns(NS_SSC, "Annotation"))
        .find(|a| a.attr("type") == Some(ANNOTATION_TYPE))
}

/// The `version` attribute of a root element, one of [`SSP_VERSIONS`].
fn version_of(e: &Element, what: &str) -> Result<String, String> {
    match e.attr("version").map(str::trim) {
        Some(v) if SSP_VERSIONS.contains(&v) => Ok(v.to_owned()),
        Some(v) => Err(format!(
            "<{what}> version=\"{v}\": only SSP {} are read",
            SSP_VERSIONS.join(" and ")
        )),
        None => Err(format!(
            "<{what}> has no version (SSP requires it: {})",
            SSP_VERSIONS.join(" or ")
        )),
    }
}

fn terminal_connection(e: &Element) -> Result<TerminalConnection, String> {
    let get = |a: &str| {
        e.attr(a)
            .map(str::to_owned)
            .ok_or_else(|| format!("a <TerminalConnection> has no {a}"))
    };
    let tc = TerminalConnection {
        start_element: get("startElement")?,
        start_terminal: e.attr("startTerminal").map(str::to_owned),
        end_element: get("endElement")?,
        end_terminal: e.attr("endTerminal").map(str::to_owned),
    };
    if tc.start_terminal.is_none() && tc.end_terminal.is_some() {
        return Err(format!(
            "<TerminalConnection> {tc}: endTerminal without startTerminal"
        ));
    }
    Ok(tc)
}

fn component(e: &Element, base: &Path, ssd: &Path) -> Result<Component, CosimError> {
    let err = |message: String| CosimError::Ssd {
        path: ssd.to_owned(),
        message,
    };
    let name = e
        .attr("name")
        .ok_or_else(|| err("a <ssd:Component> has no name".into()))?
        .to_owned();
    let source = e
        .attr("source")
        .ok_or_else(|| err(format!("component {name} has no source")))?;
    if let Some(ty) = e.attr("type")
        && ty != "application/x-fmu-sharedlibrary"
    {
        return Err(err(format!(
            "component {name} has type {ty}: only application/x-fmu-sharedlibrary is supported"
        )));
    }
    if let Some(i) = e.attr("implementation")
        && !matches!(i, "any" | "CoSimulation")
    {
        return Err(err(format!(
            "component {name} has implementation=\"{i}\": only CoSimulation (or any) is supported"
        )));
    }
    let source = resolve_source(base, source);
    let mut connectors = Vec::new();
    if let Some(list) = e.child_ns(NS_SSD, "Connectors") {
        for c in list.children_ns(NS_SSD, "Connector") {
            let connector = c
                .attr("name")
                .ok_or_else(|| err(format!("a connector of {name} has no name")))?;
            let type_el = c
                .children
                .iter()
                .find(|t| t.ns.as_deref() == Some(NS_SSC) && t.name != "Dimension");
            if let Some(t) = type_el
                && matches!(t.name.as_str(), "Binary" | "Clock")
            {
                return Err(err(format!(
                    "connector {name}.{connector}: <ssc:{}> connectors are not supported",
                    t.name
                )));
            }
            for unsupported in ["Dimension", "Clock"] {
                if c.child(unsupported).is_some() {
                    return Err(err(format!(
                        "connector {name}.{connector}: <{unsupported}> is not supported (scalar \
                         connectors only)"
                    )));
                }
            }
            let kind = c.attr("kind").ok_or_else(|| {
                err(format!(
                    "connector {name}.{connector} has no kind (one of {})",
                    CONNECTOR_KINDS.join(", ")
                ))
            })?;
            if !CONNECTOR_KINDS.contains(&kind) {
                return Err(err(format!(
                    "connector {name}.{connector} has kind \"{kind}\", not one of {}",
                    CONNECTOR_KINDS.join(", ")
                )));
            }
            connectors.push(Connector {
                name: connector.to_owned(),
                kind: kind.to_owned(),
                ty: type_el.map(|t| t.name.clone()),
                unit: type_el.and_then(|t| t.attr("unit")).map(str::to_owned),
            });
        }
    }
    let mut parameters = Vec::new();
    if let Some(bindings) = e.child_ns(NS_SSD, "ParameterBindings") {
        for b in bindings.children_ns(NS_SSD, "ParameterBinding") {
            if b.child_ns(NS_SSD, "ParameterMapping").is_some() {
                return Err(err(format!(
                    "component {name}: parameter mappings are not supported"
                )));
            }
            if let Some(ty) = b.attr("type")
                && ty != "application/x-ssp-parameter-set"
            {
                return Err(err(format!(
                    "component {name}: a ParameterBinding of type {ty}: only \
                     application/x-ssp-parameter-set is supported"
                )));
            }
            if b.attr("sourceBase").is_some_and(|s| s != "SSD") {
                return Err(err(format!(
                    "component {name}: a ParameterBinding with sourceBase=\"{}\": only sources \
                     relative to the SSD are supported",
                    b.attr("sourceBase").unwrap_or_default()
                )));
            }
            let prefix = b.attr("prefix").unwrap_or("");
            let set = match b.attr("source") {
                Some(file) => {
                    let file = resolve_source(base, file);
                    let text = read_file(&file)?;
                    let root = xml::parse(&text).map_err(|m| CosimError::Ssd {
                        path: file.clone(),
                        message: m,
                    })?;
                    parameter_set(&root, prefix).map_err(|m| CosimError::Ssd {
                        path: file,
                        message: m,
                    })?
                }
                None => {
                    let set = b
                        .child_ns(NS_SSD, "ParameterValues")
                        .and_then(|v| v.child_ns(NS_SSV, "ParameterSet"))
                        .ok_or_else(|| {
                            err(format!(
                                "component {name}: a ParameterBinding has neither a source nor \
                                 inline ssd:ParameterValues/ssv:ParameterSet"
                            ))
                        })?;
                    parameter_set(set, prefix).map_err(|m| err(format!("component {name}: {m}")))?
                }
            };
            parameters.extend(set);
        }
    }
    Ok(Component {
        name,
        source,
        connectors,
        parameters,
    })
}

fn resolve_source(base: &Path, source: &str) -> PathBuf {
    let s = source.strip_prefix("file:").unwrap_or(source);
    let p = Path::new(s);
    if p.is_absolute() {
        p.to_owned()
    } else {
        base.join(p)
    }
}

fn parameter_set(set: &Element, prefix: &str) -> Result<Vec<Parameter>, String> {
    if set.name != "ParameterSet" || set.ns.as_deref() != Some(NS_SSV) {
        return Err(format!(
            "expected ssv:ParameterSet ({NS_SSV}), found <{}>",
            set.name
        ));
    }
    version_of(set, "ssv:ParameterSet")?;
    let mut out = Vec::new();
    let Some(params) = set.child_ns(NS_SSV, "Parameters") else {
        return Ok(out);
    };
    for p in params.children_ns(NS_SSV, "Parameter") {
        let name = p.attr("name").ok_or("a <ssv:Parameter> has no name")?;
        let v = p
            .children
            .iter()
            .find(|c| c.ns.as_deref() == Some(NS_SSV))
            .ok_or_else(|| format!("parameter {name} has no value element"))?;
        if v.child("Value").is_some() {
            return Err(format!(
                "parameter {name}: array values (<ssv:Value>) are not supported"
            ));
        }
        let raw = v
            .attr("value")
            .ok_or_else(|| format!("parameter {name}: <ssv:{}> has no value", v.name))?;
        let bad = || format!("parameter {name}: \"{raw}\" is not a valid {}", v.name);
        let value = match v.name.as_str() {
            "Real" | "Float64" | "Float32" => {
                ParameterValue::Plain(Value::Real(finite(raw).ok_or_else(bad)?))
            }
            "Integer" | "Int32" | "Int64" | "Int16" | "Int8" | "UInt8" | "UInt16" | "UInt32"
            | "UInt64" => {
                ParameterValue::Plain(Value::Integer(raw.trim().parse().map_err(|_| bad())?))
            }
            "Boolean" => ParameterValue::Plain(Value::Boolean(match raw.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(bad()),
            })),
            "String" => ParameterValue::Plain(Value::String(raw.to_owned())),
            "Enumeration" => ParameterValue::Enumeration(raw.trim().to_owned()),
            other => {
                return Err(format!(
                    "parameter {name}: type <ssv:{other}> not supported"
                ));
            }
        };
        out.push(Parameter {
            name: format!("{prefix}{name}"),
            value,
            unit: v.attr("unit").map(str::to_owned),
        });
    }
    Ok(out)
}

fn connection(c: &Element) -> Result<Connection, String> {
    let get = |a: &str| -> Result<String, String> {
        c.attr(a).map(str::to_owned).ok_or_else(|| {
            format!("a <ssd:Connection> has no {a} (system connectors are not supported)")
        })
    };
    let mut conn = Connection {
        start_element: get("startElement")?,
        start_connector: get("startConnector")?,
        end_element: get("endElement")?,
        end_connector: get("endConnector")?,
        factor: 1.0,
        offset: 0.0,
    };
    for a in ["startIndices", "endIndices"] {
        if c.attr(a).is_some() {
            return Err(format!(
                "connection {conn}: {a} is not supported (scalar connectors only)"
            ));
        }
    }
    for t in &c.children {
        match t.name.as_str() {
            "LinearTransformation" => {
                let label = conn.to_string();
                let num = |a: &str, d: f64| -> Result<f64, String> {
                    t.attr(a).map_or(Ok(d), |v| {
                        finite(v).ok_or_else(|| {
                            format!("connection {label}: {a}=\"{v}\" is not a finite number")
                        })
                    })
                };
                conn.factor = num("factor", 1.0)?;
                conn.offset = num("offset", 0.0)?;
            }
            "ConnectionGeometry" | "Annotations" => {}
            other => {
                return Err(format!("connection {conn}: <{other}> is not supported"));
            }
        }
    }
    Ok(conn)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A system with parameters of every type, a transformation and the master's annotation
    /// (the fuzz campaign's seed too).
    const SSD: &str = include_str!("../tests/data/features.ssd");

    #[test]
    fn reads_components_parameters_connections_and_experiment() {
        let s = SystemStructure::parse(SSD, Path::new("/x/y/sys.ssd")).unwrap();
        assert_eq!(s.components.len(), 2);
        let m = &s.components[0];
        assert_eq!(m.source, Path::new("/x/y/fmus/mass.fmu"));
        assert_eq!(s.components[1].source, Path::new("/abs/spring.fmu"));
        assert_eq!(m.connectors[0].unit.as_deref(), Some("N"));
        assert_eq!(m.parameters.len(), 5);
        assert_eq!(
            m.parameters[0].value,
            ParameterValue::Plain(Value::Real(2.5))
        );
        assert_eq!(m.parameters[0].unit.as_deref(), Some("kg"));
        assert_eq!(
            m.parameters[1].value,
            ParameterValue::Plain(Value::Integer(3))
        );
        assert_eq!(
            m.parameters[2].value,
            ParameterValue::Plain(Value::Boolean(true))
        );
        assert_eq!(
            m.parameters[3].value,
            ParameterValue::Plain(Value::String("a b".into()))
        );
        assert_eq!(
            m.parameters[4].value,
            ParameterValue::Enumeration("partial".into())
        );
        assert_eq!(s.connections.len(), 2);
        assert_eq!(s.connections[1].factor, -1.0);
        assert_eq!(s.connections[1].offset, 0.5);
        assert_eq!(s.stop_time, Some(2.5));
        assert_eq!(s.step, Some(1e-3));
        assert_eq!(s.algorithm.as_deref(), Some("jacobi"));
    }

    #[test]
    fn wrong_namespace_is_refused_with_the_file_name() {
        let text = SSD.replace(NS_SSD, "urn:other");
        let e = SystemStructure::parse(&text, Path::new("bad.ssd")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("bad.ssd") && msg.contains("SystemStructureDescription"),
            "{msg}"
        );
    }

    #[test]
    fn bad_parameter_value_names_the_parameter() {
        let text = SSD.replace("value=\"3\"", "value=\"three\"");
        let msg = SystemStructure::parse(&text, Path::new("s.ssd"))
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("parameter n") && msg.contains("three"),
            "{msg}"
        );
    }

    /// The SSP 2.0 form of [`SSD`]: the same namespaces, `version="2.0"`, FMI 3.0 types.
    fn ssp2() -> String {
        SSD.replacen(
            "version=\"1.0\" name=\"demo\"",
            "version=\"2.0\" name=\"demo\"",
            1,
        )
        .replace("<ssc:Real", "<ssc:Float64")
        .replace("<ssv:Real", "<ssv:Float64")
        .replace("<ssv:Integer", "<ssv:Int32")
        .replace(
            "ParameterSet version=\"1.0\"",
            "ParameterSet version=\"2.0\"",
        )
    }

    #[test]
    fn reads_ssp2_with_the_values_of_ssp1() {
        let one = SystemStructure::parse(SSD, Path::new("/x/y/sys.ssd")).unwrap();
        let two = SystemStructure::parse(&ssp2(), Path::new("/x/y/sys.ssd")).unwrap();
        assert_eq!((one.version.as_str(), two.version.as_str()), ("1.0", "2.0"));
        let (a, b) = (&one.components[0], &two.components[0]);
        assert_eq!(b.connectors[0].ty.as_deref(), Some("Float64"));
        assert_eq!(b.connectors[0].unit.as_deref(), Some("N"));
        for (p, q) in a.parameters.iter().zip(&b.parameters) {
            assert_eq!((&p.name, &p.value, &p.unit), (&q.name, &q.value, &q.unit));
        }
        assert_eq!(a.parameters.len(), b.parameters.len());
    }

    #[test]
    fn binds_an_ssv_file_relative_to_the_ssd() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("resources")).unwrap();
        std::fs::write(
            dir.path().join("resources/p.ssv"),
            r#"<ssv:ParameterSet version="2.0" name="p"
                xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
                <ssv:Parameters><ssv:Parameter name="depth"><ssv:Float64 value="0.02" unit="m"/>
                </ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"#,
        )
        .unwrap();
        let text = ssp2().replace(
            "<ssd:Component name=\"Spring\" source=\"/abs/spring.fmu\"/>",
            "<ssd:Component name=\"Spring\" source=\"/abs/spring.fmu\"><ssd:ParameterBindings>\
             <ssd:ParameterBinding source=\"resources/p.ssv\" prefix=\"track.\"/>\
             </ssd:ParameterBindings></ssd:Component>",
        );
        let s = SystemStructure::parse(&text, &dir.path().join("sys.ssd")).unwrap();
        let p = &s.components[1].parameters[0];
        assert_eq!(p.name, "track.depth");
        assert_eq!(p.value, ParameterValue::Plain(Value::Real(0.02)));
    }

    #[test]
    fn what_ssp2_adds_and_is_not_supported_is_refused_by_name() {
        let cases = [
            (
                ssp2().replacen(
                    "version=\"2.0\" name=\"demo\"",
                    "version=\"3.0\" name=\"demo\"",
                    1,
                ),
                "version=\"3.0\"",
            ),
            (
                ssp2().replace(
                    "<ssc:Float64 unit=\"N\"/>",
                    "<ssc:Float64 unit=\"N\"/><ssc:Dimension size=\"3\"/>",
                ),
                "<Dimension>",
            ),
            (
                ssp2().replace("<ssc:Float64 unit=\"N\"/>", "<ssc:Binary/>"),
                "<ssc:Binary>",
            ),
            (
                ssp2().replace(
                    "source=\"fmus/mass.fmu\"",
                    "source=\"fmus/mass.fmu\" implementation=\"ModelExchange\"",
                ),
                "implementation=\"ModelExchange\"",
            ),
            (
                ssp2().replace(
                    "endConnector=\"x\"/>",
                    "endConnector=\"x\" endIndices=\"1\"/>",
                ),
                "endIndices",
            ),
            (
                ssp2().replace(
                    "<ssd:ParameterBinding>",
                    "<ssd:ParameterBinding sourceBase=\"component\">",
                ),
                "sourceBase=\"component\"",
            ),
            (
                ssp2().replace(
                    "<ssv:String value=\"a b\"/>",
                    "<ssv:String><ssv:Value value=\"a\"/></ssv:String>",
                ),
                "<ssv:Value>",
            ),
            (
                ssp2().replace(
                    "ParameterSet version=\"2.0\"",
                    "ParameterSet version=\"2.1\"",
                ),
                "version=\"2.1\"",
            ),
            (
                ssp2().replace(
                    "<ssc:LinearTransformation factor=\"-1\" offset=\"0.5\"/>",
                    "<ssc:BooleanMappingTransformation/>",
                ),
                "<BooleanMappingTransformation>",
            ),
        ];
        for (text, named) in cases {
            let msg = SystemStructure::parse(&text, Path::new("s.ssd"))
                .unwrap_err()
                .to_string();
            assert!(msg.contains(named), "{named}: {msg}");
        }
    }

    #[test]
    fn reads_terminal_connections_from_the_system_annotation() {
        let text = ssp2().replace(
            "  </ssd:System>",
            "    <ssd:Annotations><ssc:Annotation type=\"org.slabtrack.cosim\">\
             <TerminalConnection startElement=\"Mass\" endElement=\"Spring\"/>\
             <TerminalConnection startElement=\"Mass\" startTerminal=\"a\" endElement=\"Spring\" \
             endTerminal=\"b\"/></ssc:Annotation></ssd:Annotations>\n  </ssd:System>",
        );
        let s = SystemStructure::parse(&text, Path::new("s.ssd")).unwrap();
        assert_eq!(s.terminal_connections.len(), 2);
        assert_eq!(s.terminal_connections[0].start_terminal, None);
        assert_eq!(s.terminal_connections[1].end_terminal.as_deref(), Some("b"));
    }

    #[test]
    fn an_ssp_archive_entry_outside_its_folder_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("slip.ssp");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        zip.start_file("../evil.ssd", zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.finish().unwrap();
        let msg = SystemStructure::load(&path).unwrap_err().to_string();
        assert!(msg.contains("slip.ssp") && msg.contains("outside"), "{msg}");
        assert!(!dir.path().parent().unwrap().join("evil.ssd").exists());
    }

    #[test]
    fn an_ssp_archive_without_its_root_ssd_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.ssp");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        zip.start_file("Other.ssd", zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.finish().unwrap();
        let msg = SystemStructure::load(&path).unwrap_err().to_string();
        assert!(msg.contains(SSP_ROOT_ENTRY), "{msg}");
    }
}
