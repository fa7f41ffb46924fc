//! The parts of an FMI 2.0 / 3.0 `modelDescription.xml` a co-simulation master needs.
//!
//! FMI 2 describes variables as `ScalarVariable` elements with one type child (`Real`, `Integer`,
//! `Boolean`, `String`, `Enumeration`) and refers to them in `ModelStructure` by 1-based index;
//! FMI 3 uses one element per type (`Float64`, `Int32`, …) and refers to them by value reference.
//! Both are read into the same [`ModelDescription`], with dependencies translated to indices into
//! [`ModelDescription::variables`]. Units come from the variable or, failing that, from its
//! `declaredType`. Array variables (FMI 3 `Dimension`) are kept but flagged, and the master
//! refuses to connect them.
//!
//! Attribute values are checked against the schemas' types where the master relies on them:
//! the enumerations (`causality`, `variability`, `initial`, FMI 2 `variableNamingConvention`),
//! the booleans of `CoSimulation` (`true` / `false`), value references (unsigned 32-bit),
//! `start` / `min` / `max` / `nominal` of numeric variables (numbers; a nominal positive and
//! finite), enumeration item values, and variable names (unique). A bad value is refused with
//! the variable and the attribute, not read as a default.

use crate::xml_tree::{self as xml, Element};

/// FMI major version of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.x.
    V2,
    /// FMI 3.0.x.
    V3,
}

impl std::fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FmiVersion::V2 => "FMI 2.0",
            FmiVersion::V3 => "FMI 3.0",
        })
    }
}

/// Causality of a variable (the FMI vocabulary shared with the exporter).
pub use slabtrack_fmi_types::Causality;

/// Data type of a variable, as the master accesses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    /// FMI 2 `Real` / FMI 3 `Float64`.
    Real,
    /// FMI 3 `Float32`.
    Float32,
    /// FMI 2 `Integer` / FMI 3 `Int32`.
    Integer,
    /// FMI 3 `Int64`.
    Int64,
    /// FMI 2 and 3 `Boolean`.
    Boolean,
    /// FMI 2 and 3 `String`.
    String,
    /// Enumeration (FMI 2: accessed as Integer, FMI 3: as Int64).
    Enumeration,
    /// A type the master does not access (other FMI 3 integer widths, Binary, Clock).
    Other,
}

impl DataType {
    /// Whether values of this type can be written to a numeric CSV column.
    pub fn is_numeric(self) -> bool {
        !matches!(self, DataType::String | DataType::Other)
    }

    /// Whether this is a floating-point type (the only kind the coupling iterates on).
    pub fn is_float(self) -> bool {
        matches!(self, DataType::Real | DataType::Float32)
    }
}

/// One model variable.
#[derive(Debug, Clone)]
pub struct ModelVariable {
    /// Full name, e.g. `wheel[1].F`.
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// Causality.
    pub causality: Causality,
    /// Variability as written (`constant`, `fixed`, `tunable`, `discrete`, `continuous`).
    pub variability: String,
    /// Data type.
    pub ty: DataType,
    /// Unit name, if declared on the variable or its declared type.
    pub unit: Option<String>,
    /// Nominal value (1 when not given); scales the coupling residual.
    pub nominal: f64,
    /// Start value as written, if any.
    pub start: Option<String>,
    /// `min` and `max` declared on a floating-point variable's own element (`None` where a side
    /// is not declared there, and for the other types).
    pub range: (Option<f64>, Option<f64>),
    /// True for FMI 3 array variables (with `Dimension` children).
    pub is_array: bool,
    /// `declaredType`, if any (names an enumeration's items for Enumeration variables).
    pub declared_type: Option<String>,
}

/// An output with its direct dependencies (indices into `variables`); `None` means "depends
/// on everything" (the FMI default when the attribute is missing).
#[derive(Debug, Clone)]
pub struct Output {
    /// Index of the output variable in `variables`.
    pub variable: usize,
    /// Indices of the variables it depends on directly, `None` if not declared.
    pub dependencies: Option<Vec<usize>>,
}

/// The co-simulation interface and the variables of an FMU.
#[derive(Debug, Clone)]
pub struct ModelDescription {
    /// FMI version.
    pub fmi_version: FmiVersion,
    /// FMI 2 `guid` / FMI 3 `instantiationToken`.
    pub token: String,
    /// `CoSimulation/@modelIdentifier`.
    pub model_identifier: String,
    /// `canGetAndSetFMUstate` (FMI 2) / `canGetAndSetFMUState` (FMI 3).
    pub can_get_and_set_state: bool,
    /// `providesDirectionalDerivative` (FMI 2) / `providesDirectionalDerivatives` (FMI 3).
    pub provides_directional_derivatives: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_step: bool,
    /// All variables, in document order (FMI 2 index = position + 1).
    pub variables: Vec<ModelVariable>,
    /// `ModelStructure` outputs.
    pub outputs: Vec<Output>,
    /// Enumeration types: (type name, [(item name, value)]).
    pub enumerations: Vec<(String, Vec<(String, i64)>)>,
    /// `LogCategories/Category/@name`.
    pub log_categories: Vec<String>,
}

impl ModelDescription {
    /// Parses modelDescription.xml text. `Err` carries a message without the file name (the
    /// caller adds it). `Ok(None)`-like refusal for model-exchange-only FMUs is the caller's:
    /// this returns [`MdError::NotCoSimulation`].
    pub fn parse(text: &str) -> Result<Self, MdError> {
        let root = xml::parse(text).map_err(MdError::Xml)?;
        if root.name != "fmiModelDescription" {
            return Err(MdError::Invalid(format!(
                "root element is <{}>, expected <fmiModelDescription>",
                root.name
            )));
        }
        let version = root.attr("fmiVersion").unwrap_or("");
        let fmi_version = if version.starts_with("2.") {
            FmiVersion::V2
        } else if version.starts_with("3.") {
            FmiVersion::V3
        } else {
            return Err(MdError::UnsupportedVersion(version.to_owned()));
        };
        let cs = root.child("CoSimulation").ok_or(MdError::NotCoSimulation)?;
        for (key, value) in &cs.attrs {
            let boolean = key.starts_with("can")
                || key.starts_with("provides")
                || key.starts_with("needs")
                || key.starts_with("has")
                || key.starts_with("might");
            if boolean && value != "true" && value != "false" {
                return Err(MdError::Invalid(format!(
                    "CoSimulation {key}=\"{value}\" is not a boolean (true or false)"
                )));
            }
        }
        if let Some(c) = root.attr("variableNamingConvention")
            && c != "flat"
            && c != "structured"
        {
            return Err(MdError::Invalid(format!(
                "variableNamingConvention=\"{c}\" is not flat or structured"
            )));
        }
        let flag = |name: &str| cs.attr(name) == Some("true");
        let model_identifier = cs
            .attr("modelIdentifier")
            .ok_or_else(|| MdError::Invalid("CoSimulation has no modelIdentifier".into()))?
            .to_owned();
        let token_attr = match fmi_version {
            FmiVersion::V2 => "guid",
            FmiVersion::V3 => "instantiationToken",
        };
        let token = root
            .attr(token_attr)
            .ok_or_else(|| MdError::Invalid(format!("fmiModelDescription has no {token_attr}")))?
            .to_owned();
        let (state_flag, dd_flag) = match fmi_version {
            FmiVersion::V2 => ("canGetAndSetFMUstate", "providesDirectionalDerivative"),
            FmiVersion::V3 => ("canGetAndSetFMUState", "providesDirectionalDerivatives"),
        };
        let type_units = declared_type_units(&root);
        let variables = match fmi_version {
            FmiVersion::V2 => variables_fmi2(&root, &type_units)?,
            FmiVersion::V3 => variables_fmi3(&root, &type_units)?,
        };
        for (i, v) in variables.iter().enumerate() {
            if variables[..i].iter().any(|w| w.name == v.name) {
                return Err(MdError::Invalid(format!(
                    "two variables are named {}",
                    v.name
                )));
            }
        }
        let outputs = outputs(&root, fmi_version, &variables)?;
        Ok(ModelDescription {
            fmi_version,
            token,
            model_identifier,
            can_get_and_set_state: flag(state_flag),
            provides_directional_derivatives: flag(dd_flag),
            can_handle_variable_step: flag("canHandleVariableCommunicationStepSize"),
            variables,
            outputs,
            enumerations: enumerations(&root)?,
            log_categories: root
                .child("LogCategories")
                .map(|l| {
                    l.children_named("Category")
                        .filter_map(|c| c.attr("name").map(str::to_owned))
                        .collect()
                })
                .unwrap_or_default(),
        })
    }

    /// The index of the variable named `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// The value of enumeration item `item` for variable `var` (an item name, or an integer).
    pub fn enumeration_value(&self, var: &ModelVariable, item: &str) -> Option<i64> {
        if let Ok(v) = item.trim().parse() {
            return Some(v);
        }
        let ty = var.declared_type.as_deref()?;
        let (_, items) = self.enumerations.iter().find(|(n, _)| n == ty)?;
        items.iter().find(|(n, _)| n == item).map(|(_, v)| *v)
    }

    /// Whether output `output` (variable index) depends directly on variable `input`.
    /// Undeclared dependencies count as dependent (the conservative FMI default).
    pub fn depends_on(&self, output: usize, input: usize) -> bool {
        self.declared_dependency(output, input).unwrap_or(true)
    }

    /// What ModelStructure declares about output `output` depending directly on `input`:
    /// `None` when it declares nothing (no `dependencies` attribute).
    pub fn declared_dependency(&self, output: usize, input: usize) -> Option<bool> {
        match self.outputs.iter().find(|o| o.variable == output) {
            Some(Output {
                dependencies: Some(deps),
                ..
            }) => Some(deps.contains(&input)),
            _ => None,
        }
    }
}

/// Why a modelDescription.xml could not be used.
#[derive(Debug, thiserror::Error)]
pub enum MdError {
    /// Not well-formed XML.
    #[error("{0}")]
    Xml(String),
    /// Well-formed but not a valid model description.
    #[error("{0}")]
    Invalid(String),
    /// `fmiVersion` is neither 2.x nor 3.x.
    #[error("fmiVersion \"{0}\" is not supported (FMI 2.0 or 3.0 expected)")]
    UnsupportedVersion(String),
    /// No `CoSimulation` element.
    #[error("the FMU does not implement co-simulation (no <CoSimulation> element)")]
    NotCoSimulation,
}

/// Units of `TypeDefinitions` entries by type name (FMI 2 `SimpleType/Real@unit`, FMI 3
/// `Float64Type@unit`).
fn declared_type_units(root: &Element) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let Some(defs) = root.child("TypeDefinitions") else {
        return out;
    };
    for t in &defs.children {
        let Some(name) = t.attr("name") else { continue };
        let unit = t
            .attr("unit")
            .or_else(|| t.children.first().and_then(|c| c.attr("unit")));
        if let Some(unit) = unit {
            out.push((name.to_owned(), unit.to_owned()));
        }
    }
    out
}

/// Enumeration types: (type name, [(item name, value)]).
type Enumerations = Vec<(String, Vec<(String, i64)>)>;

fn enumerations(root: &Element) -> Result<Enumerations, MdError> {
    let mut out = Vec::new();
    let Some(defs) = root.child("TypeDefinitions") else {
        return Ok(out);
    };
    for t in &defs.children {
        let Some(name) = t.attr("name") else { continue };
        // FMI 2: SimpleType/Enumeration/Item; FMI 3: EnumerationType/Item.
        let holder = if t.name == "EnumerationType" {
            Some(t)
        } else {
            t.child("Enumeration")
        };
        let Some(holder) = holder else { continue };
        let mut items = Vec::new();
        for item in holder.children_named("Item") {
            let bad = || {
                MdError::Invalid(format!(
                    "enumeration {name}: an Item needs a name and an integer value"
                ))
            };
            let item_name = item.attr("name").ok_or_else(bad)?;
            let value = item
                .attr("value")
                .and_then(|v| v.trim().parse().ok())
                .ok_or_else(bad)?;
            items.push((item_name.to_owned(), value));
        }
        out.push((name.to_owned(), items));
    }
    Ok(out)
}

/// Checks the enumerated attributes of a variable element and returns its variability.
fn check_enumerated(
    v: &Element,
    name: &str,
    version: FmiVersion,
    default_variability: &str,
) -> Result<String, MdError> {
    let bad = |attr: &str, value: &str, allowed: &str| {
        MdError::Invalid(format!(
            "variable {name}: {attr}=\"{value}\" is not one of {allowed}"
        ))
    };
    let variability = v.attr("variability").unwrap_or(default_variability);
    if !matches!(
        variability,
        "constant" | "fixed" | "tunable" | "discrete" | "continuous"
    ) {
        return Err(bad(
            "variability",
            variability,
            "constant, fixed, tunable, discrete, continuous",
        ));
    }
    if let Some(initial) = v.attr("initial")
        && !matches!(initial, "exact" | "approx" | "calculated")
    {
        return Err(bad("initial", initial, "exact, approx, calculated"));
    }
    if version == FmiVersion::V2 && v.attr("causality") == Some("structuralParameter") {
        return Err(bad(
            "causality",
            "structuralParameter",
            "the FMI 2.0 causalities (structuralParameter is FMI 3.0)",
        ));
    }
    Ok(variability.to_owned())
}

/// Checks that the numeric attributes `start`, `min`, `max` and `nominal` of a variable of type
/// `ty` are numbers (a nominal positive and finite) and returns the nominal (1 when absent).
fn check_numbers(type_el: &Element, name: &str, ty: DataType) -> Result<f64, MdError> {
    let bad = |attr: &str, value: &str, what: &str| {
        MdError::Invalid(format!("variable {name}: {attr}=\"{value}\" is not {what}"))
    };
    for attr in ["start", "min", "max"] {
        let Some(value) = type_el.attr(attr) else {
            continue;
        };
        let ok = match ty {
            DataType::Real | DataType::Float32 => {
                // FMI 3 array starts are space-separated lists.
                value.split_whitespace().all(|x| x.parse::<f64>().is_ok())
            }
            DataType::Integer | DataType::Int64 | DataType::Enumeration => {
                value.split_whitespace().all(|x| x.parse::<i64>().is_ok())
            }
            DataType::Boolean => value
                .split_whitespace()
                .all(|x| matches!(x, "true" | "false" | "1" | "0")),
            DataType::String | DataType::Other => true,
        };
        if !ok {
            return Err(bad(attr, value, "a valid value of its type"));
        }
    }
    match type_el.attr("nominal") {
        None => Ok(1.0),
        Some(value) => match value.trim().parse::<f64>() {
            Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
            _ => Err(bad("nominal", value, "a positive finite number")),
        },
    }
}

fn unit_of(
    own: Option<&str>,
    declared: Option<&str>,
    type_units: &[(String, String)],
) -> Option<String> {
    own.map(str::to_owned).or_else(|| {
        declared.and_then(|d| {
            type_units
                .iter()
                .find(|(n, _)| n == d)
                .map(|(_, u)| u.clone())
        })
    })
}

fn parse_vr(v: &Element, name: &str) -> Result<u32, MdError> {
    v.attr("valueReference")
        .and_then(|s| s.trim().parse().ok())
        .ok_or_else(|| MdError::Invalid(format!("variable {name} has no valid valueReference")))
}

fn parse_causality(v: &Element, name: &str) -> Result<Causality, MdError> {
    let c = v.attr("causality").unwrap_or("local");
    Causality::parse(c)
        .ok_or_else(|| MdError::Invalid(format!("variable {name} has unknown causality \"{c}\"")))
}

fn variables_fmi2(
    root: &Element,
    type_units: &[(String, String)],
) -> Result<Vec<ModelVariable>, MdError> {
    let mv = root
        .child("ModelVariables")
        .ok_or_else(|| MdError::Invalid("no <ModelVariables>".into()))?;
    let mut vars = Vec::new();
    for v in mv.children_named("ScalarVariable") {
        let name = v
            .attr("name")
            .ok_or_else(|| MdError::Invalid("a ScalarVariable has no name".into()))?
            .to_owned();
        let vr = parse_vr(v, &name)?;
        let causality = parse_causality(v, &name)?;
        let type_el = v
            .children
            .iter()
            .find(|c| {
                matches!(
                    c.name.as_str(),
                    "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
                )
            })
            .ok_or_else(|| MdError::Invalid(format!("variable {name} has no type element")))?;
        let ty = match type_el.name.as_str() {
            "Real" => DataType::Real,
            "Integer" => DataType::Integer,
            "Boolean" => DataType::Boolean,
            "String" => DataType::String,
            _ => DataType::Enumeration,
        };
        let unit = if ty == DataType::Real {
            unit_of(
                type_el.attr("unit"),
                type_el.attr("declaredType"),
                type_units,
            )
        } else {
            None
        };
        let variability = check_enumerated(v, &name, FmiVersion::V2, "continuous")?;
        let nominal = check_numbers(type_el, &name, ty)?;
        vars.push(ModelVariable {
            name,
            vr,
            causality,
            variability,
            ty,
            unit,
            nominal,
            start: type_el.attr("start").map(str::to_owned),
            range: if ty.is_float() {
                declared_range(type_el)
            } else {
                (None, None)
            },
            is_array: false,
            declared_type: type_el.attr("declaredType").map(str::to_owned),
        });
    }
    Ok(vars)
}

/// `min` and `max` of a floating-point variable's element, already checked to be numbers by
/// `check_numbers` (an array's list of numbers declares none).
fn declared_range(el: &Element) -> (Option<f64>, Option<f64>) {
    let bound = |attr| {
        el.attr(attr)
            .and_then(|v: &str| v.trim().parse::<f64>().ok())
    };
    (bound("min"), bound("max"))
}

fn variables_fmi3(
    root: &Element,
    type_units: &[(String, String)],
) -> Result<Vec<ModelVariable>, MdError> {
    let mv = root
        .child("ModelVariables")
        .ok_or_else(|| MdError::Invalid("no <ModelVariables>".into()))?;
    let mut vars = Vec::new();
    for v in &mv.children {
        let ty = match v.name.as_str() {
            "Float64" => DataType::Real,
            "Float32" => DataType::Float32,
            "Int32" => DataType::Integer,
            "Int64" => DataType::Int64,
            "Boolean" => DataType::Boolean,
            "String" => DataType::String,
            "Enumeration" => DataType::Enumeration,
            "Int8" | "UInt8" | "Int16" | "UInt16" | "UInt32" | "UInt64" | "Binary" | "Clock" => {
                DataType::Other
            }
            _ => continue,
        };
        let name = v
            .attr("name")
            .ok_or_else(|| MdError::Invalid(format!("a <{}> variable has no name", v.name)))?
            .to_owned();
        let vr = parse_vr(v, &name)?;
        let causality = parse_causality(v, &name)?;
        let unit = if ty.is_float() {
            unit_of(v.attr("unit"), v.attr("declaredType"), type_units)
        } else {
            None
        };
        let start = v.attr("start").map(str::to_owned).or_else(|| {
            v.child("Start")
                .and_then(|s| s.attr("value").map(str::to_owned))
        });
        let variability = check_enumerated(
            v,
            &name,
            FmiVersion::V3,
            if ty.is_float() {
                "continuous"
            } else {
                "discrete"
            },
        )?;
        let nominal = check_numbers(v, &name, ty)?;
        vars.push(ModelVariable {
            name,
            vr,
            causality,
            variability,
            ty,
            unit,
            nominal,
            start,
            range: if ty.is_float() {
                declared_range(v)
            } else {
                (None, None)
            },
            is_array: v.child("Dimension").is_some(),
            declared_type: v.attr("declaredType").map(str::to_owned),
        });
    }
    Ok(vars)
}

fn outputs(
    root: &Element,
    version: FmiVersion,
    vars: &[ModelVariable],
) -> Result<Vec<Output>, MdError> {
    let Some(ms) = root.child("ModelStructure") else {
        return Ok(Vec::new());
    };
    let resolve = |token: &str| -> Result<usize, MdError> {
        let n: u64 = token
            .parse()
            .map_err(|_| MdError::Invalid(format!("ModelStructure: bad reference \"{token}\"")))?;
        let idx = match version {
            FmiVersion::V2 => usize::try_from(n)
                .ok()
                .and_then(|i| i.checked_sub(1))
                .filter(|&i| i < vars.len()),
            FmiVersion::V3 => vars.iter().position(|v| u64::from(v.vr) == n),
        };
        idx.ok_or_else(|| MdError::Invalid(format!("ModelStructure refers to unknown {token}")))
    };
    let entries: Vec<&Element> = match version {
        FmiVersion::V2 => ms
            .child("Outputs")
            .map(|o| o.children_named("Unknown").collect())
            .unwrap_or_default(),
        FmiVersion::V3 => ms.children_named("Output").collect(),
    };
    let key = match version {
        FmiVersion::V2 => "index",
        FmiVersion::V3 => "valueReference",
    };
    let mut out = Vec::new();
    for e in entries {
        let variable = resolve(e.attr(key).unwrap_or(""))?;
        let dependencies = match e.attr("dependencies") {
            None => None,
            Some(list) => Some(
                list.split_whitespace()
                    .map(resolve)
                    .collect::<Result<Vec<_>, _>>()?,
            ),
        };
        out.push(Output {
            variable,
            dependencies,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FMI2: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Track" guid="{abc}">
  <CoSimulation modelIdentifier="Track" canGetAndSetFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions><Unit name="m"/><Unit name="N"/></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Force"><Real unit="N"/></SimpleType>
    <SimpleType name="P"><Enumeration><Item name="contact" value="1"/><Item name="partial" value="3"/></Enumeration></SimpleType></TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="1e-4"/>
  <ModelVariables>
    <ScalarVariable name="wheel[1].z" valueReference="1" causality="input"><Real unit="m" start="0" max="1"/></ScalarVariable>
    <ScalarVariable name="wheel[1].F" valueReference="2" causality="output"><Real declaredType="Force" min="0"/></ScalarVariable>
    <ScalarVariable name="solver.iterations" valueReference="3" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="settlement.pattern" valueReference="4" causality="parameter" variability="fixed"><Enumeration declaredType="P" start="3"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2" dependencies="1"/><Unknown index="3" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn fmi2_variables_units_and_dependencies() {
        let md = ModelDescription::parse(FMI2).unwrap();
        assert_eq!(md.fmi_version, FmiVersion::V2);
        assert_eq!(md.model_identifier, "Track");
        assert!(md.can_get_and_set_state && md.provides_directional_derivatives);
        assert_eq!(md.variables.len(), 4);
        let f = md.find("wheel[1].F").unwrap();
        let z = md.find("wheel[1].z").unwrap();
        let it = md.find("solver.iterations").unwrap();
        assert_eq!(md.variables[f].unit.as_deref(), Some("N"));
        assert_eq!(md.variables[z].unit.as_deref(), Some("m"));
        assert!(md.depends_on(f, z));
        assert!(!md.depends_on(it, z));
        assert_eq!(md.variables[f].range, (Some(0.0), None));
        assert_eq!(md.variables[z].range, (None, Some(1.0)));
        assert_eq!(md.variables[it].range, (None, None));
        assert_eq!(md.variables[3].ty, DataType::Enumeration);
        assert_eq!(md.enumeration_value(&md.variables[3], "partial"), Some(3));
        assert_eq!(md.enumeration_value(&md.variables[3], "2"), Some(2));
        assert_eq!(md.enumeration_value(&md.variables[3], "nope"), None);
    }

    #[test]
    fn fmi3_by_value_reference() {
        let text = r#"<fmiModelDescription fmiVersion="3.0" modelName="V" instantiationToken="{t}">
  <CoSimulation modelIdentifier="V" canGetAndSetFMUState="true" providesDirectionalDerivatives="false"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent"/>
    <Float64 name="wheel[1].F" valueReference="10" causality="input" unit="N" start="0" min="-1e11" max="1e11"/>
    <Float64 name="wheel[1].z" valueReference="11" causality="output" unit="m"/>
    <Float64 name="F" valueReference="12" causality="input"><Dimension start="4"/></Float64>
  </ModelVariables>
  <ModelStructure><Output valueReference="11" dependencies=""/></ModelStructure>
</fmiModelDescription>"#;
        let md = ModelDescription::parse(text).unwrap();
        assert_eq!(md.fmi_version, FmiVersion::V3);
        assert!(md.can_get_and_set_state);
        assert!(!md.provides_directional_derivatives);
        let z = md.find("wheel[1].z").unwrap();
        assert!(!md.depends_on(z, md.find("wheel[1].F").unwrap()));
        assert!(md.variables[3].is_array);
        let f = md.find("wheel[1].F").unwrap();
        assert_eq!(md.variables[f].range, (Some(-1e11), Some(1e11)));
        assert_eq!(md.variables[z].range, (None, None));
    }

    #[test]
    fn model_exchange_only_is_refused() {
        let text = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <ModelExchange modelIdentifier="M"/><ModelVariables/></fmiModelDescription>"#;
        assert!(matches!(
            ModelDescription::parse(text),
            Err(MdError::NotCoSimulation)
        ));
    }
}
