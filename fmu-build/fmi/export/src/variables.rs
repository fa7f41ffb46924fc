//! The variable table: the one source of truth for an FMU's interface.
//!
//! Each FMU describes every variable once (name, value reference, type, causality, variability,
//! initial, unit, start, min/max, description, direct dependencies). The boundary checks every
//! get/set against it and the model descriptions of FMI 2 and FMI 3 are generated from it.

/// What role a variable plays (FMI `causality`): the FMI vocabulary shared with the importer.
/// The FMUs declare parameters, inputs, outputs and the independent variable.
pub use slabtrack_fmi_types::Causality;

/// When a variable may change (FMI `variability`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// Changes only at communication points (non-real outputs).
    Discrete,
    /// Changes continuously in time.
    Continuous,
}

impl Variability {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// The value type with its start value and bounds.
#[derive(Debug, Clone, PartialEq)]
pub enum VarType {
    /// FMI 2 `Real`, FMI 3 `Float64`.
    Real {
        /// Unit symbol (empty for none).
        unit: String,
        /// Start value.
        start: Option<f64>,
        /// Lower bound.
        min: Option<f64>,
        /// Upper bound.
        max: Option<f64>,
        /// Nominal magnitude (importers scale residuals and tolerances by it).
        nominal: Option<f64>,
    },
    /// FMI 2 `Integer`, FMI 3 `Int32`.
    Integer {
        /// Start value.
        start: Option<i32>,
        /// Lower bound.
        min: Option<i32>,
        /// Upper bound.
        max: Option<i32>,
    },
    /// FMI 2 `Enumeration` (accessed as Integer), FMI 3 `Enumeration` (accessed as Int64).
    Enumeration {
        /// Name of the type definition.
        type_name: String,
        /// Items as (name, description), numbered from 1.
        items: Vec<(String, String)>,
        /// Start value (1-based item number).
        start: i32,
    },
    /// FMI 2 / FMI 3 `Boolean`.
    Boolean {
        /// Start value.
        start: bool,
    },
    /// FMI 2 / FMI 3 `String`.
    String {
        /// Start value.
        start: String,
    },
}

impl VarType {
    /// A human-readable type name for messages (FMI 3 spelling).
    pub fn name(&self) -> &'static str {
        match self {
            VarType::Real { .. } => "Float64",
            VarType::Integer { .. } => "Int32",
            VarType::Enumeration { .. } => "Enumeration",
            VarType::Boolean { .. } => "Boolean",
            VarType::String { .. } => "String",
        }
    }

    /// Unit symbol of a real variable, if any.
    pub fn unit(&self) -> Option<&str> {
        match self {
            VarType::Real { unit, .. } if !unit.is_empty() => Some(unit),
            _ => None,
        }
    }
}

/// Whether the FMU computes a start value or it is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// Computed in Initialization Mode.
    Calculated,
}

impl Initial {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

/// One scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Structured name, e.g. `wheel[1].F`.
    pub name: String,
    /// Value reference, unique over all types.
    pub vr: u32,
    /// Type, start and bounds.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Initial (none for inputs and the independent variable).
    pub initial: Option<Initial>,
    /// Description for the XML and the documentation.
    pub description: String,
}

impl Variable {
    /// A fixed parameter choosing one of `items` (name, description), numbered from 1 in their
    /// order, `start` the default's number.
    pub fn enumeration_parameter(
        name: &str,
        vr: u32,
        type_name: &str,
        items: Vec<(String, String)>,
        start: i32,
        description: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            vr,
            ty: VarType::Enumeration {
                type_name: type_name.into(),
                items,
                start,
            },
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            description: description.into(),
        }
    }

    /// The same variable with a nominal magnitude (Real variables only; others unchanged).
    pub fn with_nominal(mut self, value: f64) -> Self {
        if let VarType::Real { nominal, .. } = &mut self.ty {
            *nominal = Some(value);
        }
        self
    }

    /// The same real variable with bounds (`None` leaves a side open); the boundary refuses a
    /// value outside them with Error and leaves the variable unchanged.
    pub fn with_bounds(mut self, lower: Option<f64>, upper: Option<f64>) -> Self {
        if let VarType::Real { min, max, .. } = &mut self.ty {
            *min = lower;
            *max = upper;
        }
        self
    }
}

/// The variable table of one FMU configuration, with the direct dependencies of its outputs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VariableTable {
    /// Variables in value-reference order.
    pub variables: Vec<Variable>,
    /// For each output (by value reference): the inputs it depends on directly.
    pub dependencies: Vec<(u32, Vec<u32>)>,
    /// The rail each wheel runs on (0 left, 1 right), in wheel order; empty when every wheel
    /// is on one rail (the FMI 3 terminals then name no rail).
    pub wheel_rails: Vec<usize>,
}

impl VariableTable {
    /// Adds a variable (kept in value-reference order by [`VariableTable::finish`]).
    pub fn push(&mut self, v: Variable) {
        self.variables.push(v);
    }

    /// Declares that output `output` depends directly on the inputs `inputs`.
    pub fn depends(&mut self, output: u32, inputs: Vec<u32>) {
        self.dependencies.push((output, inputs));
    }

    /// Sorts by value reference and checks uniqueness; panics on a malformed table (a bug).
    pub fn finish(mut self) -> VariableTable {
        self.variables.sort_by_key(|v| v.vr);
        for w in self.variables.windows(2) {
            assert!(
                w[0].vr != w[1].vr,
                "duplicate value reference {} ({} and {})",
                w[0].vr,
                w[0].name,
                w[1].name
            );
        }
        for (out, ins) in &self.dependencies {
            let o = self
                .get(*out)
                .unwrap_or_else(|| panic!("dependency of unknown output vr {out}"));
            assert_eq!(
                o.causality,
                Causality::Output,
                "{} is not an output",
                o.name
            );
            for i in ins {
                let v = self
                    .get(*i)
                    .unwrap_or_else(|| panic!("dependency on unknown vr {i}"));
                assert_eq!(v.causality, Causality::Input, "{} is not an input", v.name);
            }
        }
        self
    }

    /// The variable with value reference `vr`.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.variables
            .binary_search_by_key(&vr, |v| v.vr)
            .ok()
            .map(|i| &self.variables[i])
    }

    /// The variable named `name`.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The 1-based position of `vr` in the variable list (the FMI 2 index).
    pub fn index(&self, vr: u32) -> Option<usize> {
        self.variables
            .binary_search_by_key(&vr, |v| v.vr)
            .ok()
            .map(|i| i + 1)
    }

    /// The direct input dependencies of an output (empty if it has none).
    pub fn dependencies_of(&self, output: u32) -> &[u32] {
        self.dependencies
            .iter()
            .find(|(o, _)| *o == output)
            .map(|(_, d)| d.as_slice())
            .unwrap_or(&[])
    }
}

/// The value-reference layout of per-wheel variables shared by the FMUs: quantity `j` of wheel
/// `k` (0-based) is `VR0 + STRIDE k + j`, so the track's and the vehicle's wheel variables line
/// up and a table of any number of wheels needs no lookup.
pub mod wheels {
    /// Value reference of quantity 0 of the first wheel.
    pub const VR0: u32 = 10_000;
    /// Value references per wheel.
    pub const STRIDE: u32 = 10;

    /// The value reference of quantity `q` of wheel `k` (0-based).
    pub fn vr(k: usize, q: u32) -> u32 {
        VR0 + STRIDE * k as u32 + q
    }

    /// Wheel (0-based) and quantity index of a per-wheel value reference.
    pub fn split(vr: u32) -> Option<(usize, u32)> {
        let rel = vr.checked_sub(VR0)?;
        Some(((rel / STRIDE) as usize, rel % STRIDE))
    }

    /// Value reference of the compliance entry (i, j) (0-based wheels) of a force-coupled
    /// track: outside the wheel layout ([`split`] gives no wheel whose name it carries), room
    /// for [`MAX_WHEELS`] wheels.
    pub fn compliance_vr(i: usize, j: usize) -> u32 {
        COMPLIANCE0 + (MAX_WHEELS * i + j) as u32
    }

    /// The compliance entry (i, j) of a value reference, if it is one.
    pub fn split_compliance(vr: u32) -> Option<(usize, usize)> {
        let rel = vr.checked_sub(COMPLIANCE0)? as usize;
        (rel < MAX_WHEELS * MAX_WHEELS).then_some((rel / MAX_WHEELS, rel % MAX_WHEELS))
    }

    /// First value reference of the compliance entries.
    pub const COMPLIANCE0: u32 = 100_000;

    /// Most wheels an FMU's interface has.
    pub const MAX_WHEELS: usize = 400;

    /// How the wheel–rail contact is split between vehicle and track (`coupling = …` in an
    /// FMU's `resources/config.toml`, fixed when it is packaged: it decides the causality of
    /// the interface variables).
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
    #[serde(rename_all = "lowercase")]
    pub enum Coupling {
        /// The track owns the contact: wheel kinematics to the track, the contact force back.
        #[default]
        Kinematics,
        /// The vehicle owns the contact: the contact force to the track, the running surface's
        /// height and velocity under each wheel back.
        Force,
    }

    impl Coupling {
        /// The word in the configuration file.
        pub fn as_str(self) -> &'static str {
            match self {
                Coupling::Kinematics => "kinematics",
                Coupling::Force => "force",
            }
        }

        /// Parses the configuration file's word.
        pub fn parse(s: &str) -> Option<Coupling> {
            match s {
                "kinematics" => Some(Coupling::Kinematics),
                "force" => Some(Coupling::Force),
                _ => None,
            }
        }
    }
}
