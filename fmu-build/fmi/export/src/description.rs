//! Model descriptions (FMI 2.0 and FMI 3.0) and the documentation page, generated from the
//! variable table.
//!
//! The guid (FMI 2) / instantiationToken (FMI 3) is a 128-bit FNV-1a hash of the XML text with
//! the token left blank, so it changes with any change of the interface and is stable otherwise.
//! The shared library regenerates the XML for its configuration at instantiation and compares.

use crate::model::{Model, ModelInfo};
use crate::variables::{Causality, Initial, VarType, Variable, VariableTable};
use std::collections::BTreeSet;
use std::fmt::Write;

/// The FMI version of a model description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

const TOKEN_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

/// Log categories declared in the XML and used by the boundary.
pub const LOG_CATEGORIES: [(&str, &str); 5] = [
    ("logEvents", "Mode changes and informational messages"),
    ("logStatusWarning", "Calls that returned Warning"),
    ("logStatusDiscard", "Calls that returned Discard"),
    ("logStatusError", "Calls that returned Error"),
    ("logStatusFatal", "Calls that returned Fatal"),
];

/// The display units declared beside a unit: (unit, display unit, factor), the displayed value
/// being factor × value. Forces show in kN and moduli in MPa; lengths show in mm where the
/// variable is a displacement, a depth or a gap ([`display_unit`]).
pub const DISPLAY_UNITS: [(&str, &str, f64); 3] =
    [("m", "mm", 1e3), ("N", "kN", 1e-3), ("Pa", "MPa", 1e-6)];

/// The display unit of a variable: that of [`DISPLAY_UNITS`] for its unit, except that a length
/// shows in mm only when the variable's scale (its nominal, else the larger magnitude of its
/// bounds) is below 1 m or not declared (displacements, depths, gaps), so that positions along
/// the track and dimensions of the structure stay in m.
pub fn display_unit(v: &Variable) -> Option<&'static str> {
    let VarType::Real {
        unit,
        min,
        max,
        nominal,
        ..
    } = &v.ty
    else {
        return None;
    };
    let (_, display, _) = DISPLAY_UNITS.iter().find(|(u, _, _)| u == unit)?;
    if unit == "m" {
        let bound = [*min, *max]
            .into_iter()
            .flatten()
            .filter(|b| b.is_finite())
            .map(f64::abs)
            .fold(None, |m: Option<f64>, b| Some(m.map_or(b, |m| m.max(b))));
        let scale = nominal.filter(|n| n.is_finite() && *n > 0.0).or(bound);
        if scale.is_some_and(|s| s >= 1.0) {
            return None;
        }
    }
    Some(display)
}

/// The model description of `M` for `config`, with its token filled in.
pub fn model_description<M: Model>(version: FmiVersion, config: &M::Config) -> String {
    describe(version, &M::info_for(config), &M::variables(config))
}

/// The guid / instantiationToken of `M`'s model description for `config`.
pub fn token<M: Model>(version: FmiVersion, config: &M::Config) -> String {
    token_of(version, &M::info_for(config), &M::variables(config))
}

/// The model description for an info and a variable table.
pub fn describe(version: FmiVersion, info: &ModelInfo, table: &VariableTable) -> String {
    let blank = render(version, info, table, TOKEN_PLACEHOLDER);
    blank.replacen(TOKEN_PLACEHOLDER, &hash_token(&blank), 1)
}

/// The token for an info and a variable table.
pub fn token_of(version: FmiVersion, info: &ModelInfo, table: &VariableTable) -> String {
    hash_token(&render(version, info, table, TOKEN_PLACEHOLDER))
}

fn hash_token(text: &str) -> String {
    // Two FNV-1a 64-bit hashes with different offsets give 128 bits, printed as a UUID.
    let fnv = |offset: u64| {
        text.bytes().fold(offset, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x6c62_272e_07bb_0142));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// Escapes text for an XML attribute or element.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            c => out.push(c),
        }
    }
    out
}

/// A real number as the shortest text that parses back to the same `f64`.
pub fn real(x: f64) -> String {
    format!("{x:?}")
}

fn render(version: FmiVersion, info: &ModelInfo, table: &VariableTable, token: &str) -> String {
    let mut x = String::new();
    let v2 = version == FmiVersion::Fmi2;
    let tool = concat!("slabtrack-fmi-export ", env!("CARGO_PKG_VERSION"));
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"{}\" modelName=\"{}\" {}=\"{}\" description=\"{}\" \
         version=\"{}\" generationTool=\"{}\" variableNamingConvention=\"structured\"{}>",
        if v2 { "2.0" } else { "3.0" },
        escape(info.model_name),
        if v2 { "guid" } else { "instantiationToken" },
        token,
        escape(info.description),
        escape(info.version),
        tool,
        if v2 {
            " numberOfEventIndicators=\"0\""
        } else {
            ""
        }
    );
    if v2 {
        let _ = writeln!(
            x,
            "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
             canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
             maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
             canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
             canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
             providesDirectionalDerivative=\"true\"/>",
            escape(info.model_identifier)
        );
    } else {
        let _ = writeln!(
            x,
            "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
             canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
             canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" \
             providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\" \
             canHandleVariableCommunicationStepSize=\"true\" maxOutputDerivativeOrder=\"0\" \
             providesIntermediateUpdate=\"false\" canReturnEarlyAfterIntermediateUpdate=\"false\" \
             hasEventMode=\"false\" providesEvaluateDiscreteStates=\"false\"/>",
            escape(info.model_identifier)
        );
    }
    write_units(&mut x, table);
    write_types(&mut x, table, v2);
    x.push_str("  <LogCategories>\n");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            "    <Category name=\"{name}\" description=\"{}\"/>",
            escape(description)
        );
    }
    x.push_str("  </LogCategories>\n");
    if let Some((start, stop, step)) = info.default_experiment {
        let _ = writeln!(
            x,
            "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
            real(start),
            real(stop),
            real(step)
        );
    }
    x.push_str("  <ModelVariables>\n");
    for v in &table.variables {
        if v2 {
            write_variable2(&mut x, v);
        } else {
            write_variable3(&mut x, v);
        }
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<&Variable> = table
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    let initial: Vec<&Variable> = outputs
        .iter()
        .copied()
        .filter(|v| v.initial == Some(Initial::Calculated))
        .collect();
    if v2 {
        let index = |vr: u32| table.index(vr).expect("variable in table");
        x.push_str("    <Outputs>\n");
        for o in &outputs {
            let deps: Vec<String> = table
                .dependencies_of(o.vr)
                .iter()
                .map(|d| index(*d).to_string())
                .collect();
            let _ = writeln!(
                x,
                "      <Unknown index=\"{}\" dependencies=\"{}\"/>",
                index(o.vr),
                deps.join(" ")
            );
        }
        x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
        for o in &initial {
            let _ = writeln!(x, "      <Unknown index=\"{}\"/>", index(o.vr));
        }
        x.push_str("    </InitialUnknowns>\n");
    } else {
        for o in &outputs {
            let deps: Vec<String> = table
                .dependencies_of(o.vr)
                .iter()
                .map(u32::to_string)
                .collect();
            let _ = writeln!(
                x,
                "    <Output valueReference=\"{}\" dependencies=\"{}\"/>",
                o.vr,
                deps.join(" ")
            );
        }
        for o in &initial {
            let _ = writeln!(x, "    <InitialUnknown valueReference=\"{}\"/>", o.vr);
        }
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

fn write_units(x: &mut String, table: &VariableTable) {
    let units: BTreeSet<&str> = table.variables.iter().filter_map(|v| v.ty.unit()).collect();
    if units.is_empty() {
        return;
    }
    x.push_str("  <UnitDefinitions>\n");
    for u in units {
        match base_unit(u) {
            Some(e) => {
                let mut attrs = String::new();
                for (name, exp) in ["kg", "m", "s", "A", "K", "mol", "cd", "rad"].iter().zip(e) {
                    if exp != 0 {
                        let _ = write!(attrs, " {name}=\"{exp}\"");
                    }
                }
                let _ = writeln!(
                    x,
                    "    <Unit name=\"{}\">\n      <BaseUnit{attrs}/>{}\n    </Unit>",
                    escape(u),
                    display_units_of(u)
                );
            }
            None => {
                let _ = writeln!(x, "    <Unit name=\"{}\"/>", escape(u));
            }
        }
    }
    x.push_str("  </UnitDefinitions>\n");
}

/// The `DisplayUnit` elements of a unit (each on its own line), empty when it has none.
fn display_units_of(unit: &str) -> String {
    DISPLAY_UNITS
        .iter()
        .filter(|(u, _, _)| *u == unit)
        .map(|(_, d, f)| {
            format!(
                "\n      <DisplayUnit name=\"{}\" factor=\"{}\"/>",
                escape(d),
                real(*f)
            )
        })
        .collect()
}

fn write_types(x: &mut String, table: &VariableTable, v2: bool) {
    let mut seen = BTreeSet::new();
    let mut body = String::new();
    for v in &table.variables {
        if let VarType::Enumeration {
            type_name, items, ..
        } = &v.ty
        {
            if !seen.insert(type_name.clone()) {
                continue;
            }
            let indent = if v2 { "        " } else { "      " };
            if v2 {
                let _ = writeln!(
                    body,
                    "    <SimpleType name=\"{}\">\n      <Enumeration>",
                    escape(type_name)
                );
            } else {
                let _ = writeln!(body, "    <EnumerationType name=\"{}\">", escape(type_name));
            }
            for (i, (name, description)) in items.iter().enumerate() {
                let _ = writeln!(
                    body,
                    "{indent}<Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                    escape(name),
                    i + 1,
                    escape(description)
                );
            }
            body.push_str(if v2 {
                "      </Enumeration>\n    </SimpleType>\n"
            } else {
                "    </EnumerationType>\n"
            });
        }
    }
    if !body.is_empty() {
        x.push_str("  <TypeDefinitions>\n");
        x.push_str(&body);
        x.push_str("  </TypeDefinitions>\n");
    }
}

fn common_attributes(v: &Variable) -> String {
    let mut a = format!(
        "name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape(&v.name),
        v.vr,
        escape(&v.description),
        v.causality.as_str(),
        v.variability.as_str()
    );
    if let Some(i) = v.initial {
        let _ = write!(a, " initial=\"{}\"", i.as_str());
    }
    a
}

fn type_attributes(v: &Variable) -> String {
    let mut a = String::new();
    let with_start =
        v.initial != Some(Initial::Calculated) && v.causality != Causality::Independent;
    match &v.ty {
        VarType::Real {
            unit,
            start,
            min,
            max,
            nominal,
        } => {
            if !unit.is_empty() {
                let _ = write!(a, " unit=\"{}\"", escape(unit));
            }
            if let Some(d) = display_unit(v) {
                let _ = write!(a, " displayUnit=\"{d}\"");
            }
            if let (true, Some(s)) = (with_start, start) {
                let _ = write!(a, " start=\"{}\"", real(*s));
            }
            if let Some(m) = min.filter(|m| m.is_finite()) {
                let _ = write!(a, " min=\"{}\"", real(m));
            }
            if let Some(m) = max.filter(|m| m.is_finite()) {
                let _ = write!(a, " max=\"{}\"", real(m));
            }
            if let Some(n) = nominal.filter(|n| n.is_finite() && *n > 0.0) {
                let _ = write!(a, " nominal=\"{}\"", real(n));
            }
        }
        VarType::Integer { start, min, max } => {
            if let (true, Some(s)) = (with_start, start) {
                let _ = write!(a, " start=\"{s}\"");
            }
            if let Some(m) = min {
                let _ = write!(a, " min=\"{m}\"");
            }
            if let Some(m) = max {
                let _ = write!(a, " max=\"{m}\"");
            }
        }
        VarType::Enumeration {
            type_name, start, ..
        } => {
            let _ = write!(a, " declaredType=\"{}\"", escape(type_name));
            if with_start {
                let _ = write!(a, " start=\"{start}\"");
            }
        }
        VarType::Boolean { start } => {
            if with_start {
                let _ = write!(a, " start=\"{start}\"");
            }
        }
        VarType::String { .. } => {}
    }
    a
}

fn write_variable2(x: &mut String, v: &Variable) {
    let element = match v.ty {
        VarType::Real { .. } => "Real",
        VarType::Integer { .. } => "Integer",
        VarType::Enumeration { .. } => "Enumeration",
        VarType::Boolean { .. } => "Boolean",
        VarType::String { .. } => "String",
    };
    let mut t = type_attributes(v);
    if let (VarType::String { start }, false) = (&v.ty, v.initial == Some(Initial::Calculated)) {
        let _ = write!(t, " start=\"{}\"", escape(start));
    }
    let _ = writeln!(
        x,
        "    <ScalarVariable {}>\n      <{element}{t}/>\n    </ScalarVariable>",
        common_attributes(v)
    );
}

fn write_variable3(x: &mut String, v: &Variable) {
    let element = match v.ty {
        VarType::Real { .. } => "Float64",
        VarType::Integer { .. } => "Int32",
        VarType::Enumeration { .. } => "Enumeration",
        VarType::Boolean { .. } => "Boolean",
        VarType::String { .. } => "String",
    };
    let attrs = format!("{}{}", common_attributes(v), type_attributes(v));
    match &v.ty {
        VarType::String { start } if v.initial != Some(Initial::Calculated) => {
            let _ = writeln!(
                x,
                "    <{element} {attrs}>\n      <Start value=\"{}\"/>\n    </{element}>",
                escape(start)
            );
        }
        _ => {
            let _ = writeln!(x, "    <{element} {attrs}/>");
        }
    }
}

/// SI base-unit exponents (kg, m, s, A, K, mol, cd, rad) of a unit symbol such as `N/m`,
/// `N·s/m`, `kg·m²`, `m/s2` or `Pa`; `None` if a factor is not known.
pub fn base_unit(symbol: &str) -> Option<[i32; 8]> {
    let mut total = [0i32; 8];
    if matches!(symbol, "1" | "-" | "") {
        return Some(total);
    }
    for (part_index, part) in symbol.split('/').enumerate() {
        if part_index > 1 {
            return None;
        }
        let sign = if part_index == 0 { 1 } else { -1 };
        for factor in part.split(['·', '*', '.', ' ']).filter(|f| !f.is_empty()) {
            let (name, exp) = split_exponent(factor)?;
            let e = match name {
                "1" => [0; 8],
                "kg" => [1, 0, 0, 0, 0, 0, 0, 0],
                "m" => [0, 1, 0, 0, 0, 0, 0, 0],
                "s" => [0, 0, 1, 0, 0, 0, 0, 0],
                "rad" => [0, 0, 0, 0, 0, 0, 0, 1],
                "Hz" => [0, 0, -1, 0, 0, 0, 0, 0],
                "N" => [1, 1, -2, 0, 0, 0, 0, 0],
                "Pa" => [1, -1, -2, 0, 0, 0, 0, 0],
                "J" => [1, 2, -2, 0, 0, 0, 0, 0],
                "W" => [1, 2, -3, 0, 0, 0, 0, 0],
                _ => return None,
            };
            for (t, b) in total.iter_mut().zip(e) {
                *t += sign * exp * b;
            }
        }
    }
    Some(total)
}

fn split_exponent(factor: &str) -> Option<(&str, i32)> {
    let superscript = |c: char| match c {
        '⁰' => Some('0'),
        '¹' => Some('1'),
        '²' => Some('2'),
        '³' => Some('3'),
        '⁴' => Some('4'),
        '⁻' => Some('-'),
        _ => None,
    };
    let split = factor
        .char_indices()
        .find(|&(_, c)| c == '^' || c == '-' || c.is_ascii_digit() || superscript(c).is_some())
        .map(|(i, _)| i)
        .unwrap_or(factor.len());
    let (name, rest) = factor.split_at(split);
    if name.is_empty() {
        return Some(("1", 1)).filter(|_| factor == "1");
    }
    if rest.is_empty() {
        return Some((name, 1));
    }
    let digits: String = rest
        .trim_start_matches('^')
        .chars()
        .map(|c| superscript(c).unwrap_or(c))
        .collect();
    digits.parse().ok().map(|e| (name, e))
}

/// `documentation/index.html`: the variable table and the model's conventions.
pub fn documentation<M: Model>(config: &M::Config) -> String {
    let info = M::info_for(config);
    let table = M::variables(config);
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{0}</title>\n\
         <style>body{{font-family:sans-serif;max-width:70em;margin:auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left;vertical-align:top}}</style>\n\
         </head>\n<body>\n<h1>{0}</h1>\n<p>{1}</p>\n",
        escape(info.model_name),
        escape(info.description)
    );
    h.push_str(&M::documentation(config));
    h.push_str(
        "<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>causality</th>\
         <th>variability</th><th>type</th><th>unit</th><th>start</th><th>min</th><th>max</th>\
         <th>depends directly on</th><th>description</th></tr>\n",
    );
    for v in &table.variables {
        let (unit, start, min, max) = cells(v);
        let deps: Vec<String> = table
            .dependencies_of(v.vr)
            .iter()
            .filter_map(|d| table.get(*d))
            .map(|d| escape(&d.name))
            .collect();
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name),
            v.vr,
            v.causality.as_str(),
            v.variability.as_str(),
            v.ty.name(),
            escape(&unit),
            escape(&start),
            min,
            max,
            deps.join(", "),
            escape(&v.description)
        );
    }
    h.push_str("</table>\n</body>\n</html>\n");
    h
}

/// The unit, start, min and max of a variable as the documentation shows them (an
/// enumeration's start as its item, its items as its max; no start for a calculated one).
fn cells(v: &Variable) -> (String, String, String, String) {
    match &v.ty {
        VarType::Real {
            unit,
            start,
            min,
            max,
            ..
        } => (
            unit.clone(),
            start
                .filter(|_| v.initial != Some(Initial::Calculated))
                .map(real)
                .unwrap_or_default(),
            min.filter(|m| m.is_finite()).map(real).unwrap_or_default(),
            max.filter(|m| m.is_finite()).map(real).unwrap_or_default(),
        ),
        VarType::Integer { start, min, max } => (
            String::new(),
            start
                .filter(|_| v.initial != Some(Initial::Calculated))
                .map(|s| s.to_string())
                .unwrap_or_default(),
            min.map(|m| m.to_string()).unwrap_or_default(),
            max.map(|m| m.to_string()).unwrap_or_default(),
        ),
        VarType::Enumeration { items, start, .. } => (
            String::new(),
            items
                .get((*start - 1) as usize)
                .map(|i| i.0.clone())
                .unwrap_or_default(),
            String::new(),
            items
                .iter()
                .map(|i| i.0.as_str())
                .collect::<Vec<_>>()
                .join(" / "),
        ),
        VarType::Boolean { start } => (
            String::new(),
            start.to_string(),
            String::new(),
            String::new(),
        ),
        VarType::String { start } => (String::new(), start.clone(), String::new(), String::new()),
    }
}

/// One row of a variable table in a Markdown document (docs/fmi.md): a variable, or a group of
/// them written once (`wheel[k].F`, the registry's parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct DocRow {
    /// Name, e.g. `wheel[k].F`.
    pub name: String,
    /// Value reference, or the rule that gives it.
    pub vr: String,
    /// Causality.
    pub causality: String,
    /// Type (FMI 3 spelling).
    pub ty: String,
    /// Unit.
    pub unit: String,
    /// Start value.
    pub start: String,
    /// Range: min to max, or an enumeration's items.
    pub range: String,
    /// The inputs it depends on directly.
    pub depends: String,
    /// Description.
    pub description: String,
}

impl DocRow {
    /// The row of variable `v` of `table`.
    pub fn of(v: &Variable, table: &VariableTable) -> DocRow {
        let (unit, start, min, max) = cells(v);
        let range = match (&v.ty, min.is_empty(), max.is_empty()) {
            (VarType::Enumeration { .. }, ..) => max,
            (_, true, true) => String::new(),
            (_, false, true) => format!("≥ {min}"),
            (_, true, false) => format!("≤ {max}"),
            (_, false, false) => format!("{min} to {max}"),
        };
        DocRow {
            name: v.name.clone(),
            vr: v.vr.to_string(),
            causality: v.causality.as_str().to_string(),
            ty: v.ty.name().to_string(),
            unit,
            start,
            range,
            depends: table
                .dependencies_of(v.vr)
                .iter()
                .filter_map(|d| table.get(*d))
                .map(|d| d.name.clone())
                .collect::<Vec<_>>()
                .join(", "),
            description: v.description.clone(),
        }
    }

    /// A row standing for a group of variables like `v` (causality and type), named `name`,
    /// numbered by `vr`, described by `description`.
    pub fn group(name: &str, vr: &str, v: &Variable, description: &str) -> DocRow {
        DocRow {
            name: name.to_string(),
            vr: vr.to_string(),
            causality: v.causality.as_str().to_string(),
            ty: String::new(),
            unit: String::new(),
            start: String::new(),
            range: String::new(),
            depends: String::new(),
            description: description.to_string(),
        }
    }
}

/// A Markdown table of `rows` (names and value references as code, `|` escaped).
pub fn markdown_table(rows: &[DocRow]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let code = |s: &str| {
        if s.is_empty() || s.contains('[') && s.contains("](") {
            cell(s)
        } else {
            format!("`{}`", cell(s))
        }
    };
    let mut out = String::from(
        "| variable | value reference | causality | type | unit | start | range | depends directly on | description |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let depends: Vec<String> = r
            .depends
            .split(", ")
            .filter(|d| !d.is_empty())
            .map(code)
            .collect();
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            code(&r.name),
            cell(&r.vr),
            r.causality,
            r.ty,
            cell(&r.unit),
            cell(&r.start),
            cell(&r.range),
            depends.join(", "),
            cell(&r.description)
        );
    }
    out
}

/// The comment lines that open and close the generated variable table of `model` in a
/// Markdown document (docs/fmi.md; `slabtrack fmu docs` rewrites what lies between).
pub fn doc_block_markers(model: &str) -> (String, String) {
    (
        format!(
            "<!-- The variables of {model}: generated from its variable table by `slabtrack fmu docs`. -->\n"
        ),
        format!("<!-- End of the variables of {model}. -->\n"),
    )
}

/// The generated variable table of `model` in `doc`, if it has one.
pub fn doc_block<'a>(doc: &'a str, model: &str) -> Option<&'a str> {
    let (open, close) = doc_block_markers(model);
    let start = doc.find(&open)? + open.len();
    let end = start + doc[start..].find(&close)?;
    Some(&doc[start..end])
}

/// `doc` with the generated variable table of `model` replaced by `table`; `None` if `doc`
/// has no place for it.
pub fn replace_doc_block(doc: &str, model: &str, table: &str) -> Option<String> {
    let (open, _) = doc_block_markers(model);
    let old = doc_block(doc, model)?;
    let start = doc.find(&open)? + open.len();
    Some(format!(
        "{}{table}{}",
        &doc[..start],
        &doc[start + old.len()..]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_parse_to_si_exponents() {
        assert_eq!(base_unit("N/m"), Some([1, 0, -2, 0, 0, 0, 0, 0]));
        assert_eq!(base_unit("N·s/m"), Some([1, 0, -1, 0, 0, 0, 0, 0]));
        assert_eq!(base_unit("kg·m²"), Some([1, 2, 0, 0, 0, 0, 0, 0]));
        assert_eq!(base_unit("N.m2"), Some([1, 3, -2, 0, 0, 0, 0, 0]));
        assert_eq!(base_unit("m/s2"), Some([0, 1, -2, 0, 0, 0, 0, 0]));
        assert_eq!(base_unit("m/s^2"), Some([0, 1, -2, 0, 0, 0, 0, 0]));
        assert_eq!(base_unit("kg/m3"), Some([1, -3, 0, 0, 0, 0, 0, 0]));
        assert_eq!(base_unit("1"), Some([0; 8]));
        assert_eq!(base_unit("km/h"), None);
    }

    #[test]
    fn reals_round_trip() {
        for x in [
            0.1,
            1e-9,
            1.2e9,
            6.625e6,
            -0.003,
            1e300,
            f64::MIN_POSITIVE,
            5e-324,
        ] {
            assert_eq!(real(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn tokens_look_like_uuids_and_depend_on_the_text() {
        let a = hash_token("a");
        assert_eq!(a.len(), 38);
        assert_ne!(a, hash_token("b"));
    }
}
