//! The master's conventions and the system file's parameters, applied before initialization.
//!
//! A component that declares the enumeration parameter `input.timing` (SlabTrack does) is told
//! when the inputs it gets hold: `start` (the communication point) under Jacobi, `end` (the end
//! of the step) under Gauss–Seidel and the iterative algorithm, which set inputs after stepping
//! the components before it, and under Jacobi with linear extrapolation, which sets the values
//! extrapolated to the step's end. A component that declares the enumeration parameter
//! `initialization` with an item `coupled` is set to it when every component it is connected
//! to declares it too (see [`apply`]). The system file's parameters are bound after both, so it
//! may still set either explicitly.

use slabtrack_fmi_import::{Causality, FmuInstance, Value};

use crate::exchange::Resolved;
use crate::system_structure::{Parameter, ParameterValue};
use crate::{Algorithm, CosimError, Extrapolation, Settings, SystemStructure};

/// Applies the conventions, then binds every parameter of the system file, component by
/// component.
pub(crate) fn apply(
    instances: &mut [FmuInstance],
    system: &SystemStructure,
    raws: &[Resolved],
    settings: &Settings,
) -> Result<(), CosimError> {
    // A component that declares the enumeration
    // parameter `input.timing` (SlabTrack does) is first told when the inputs it gets hold:
    // at the communication point under Jacobi, at the end of the step under Gauss–Seidel
    // and the iterative algorithm, which set inputs after stepping the components before
    // it. A component that declares the enumeration parameter `initialization` with an item
    // `coupled` (both of ours do) is set to it when every component it is connected to
    // declares it too: this master iterates the coupled initialization, and `coupled`
    // counts on the partner seating itself on what the component reports; a partner that
    // does not follow the convention (a third-party vehicle, seated on a rigid rail or on
    // rail_z as it sees fit) gets the default one-pass start, which needs no cooperation.
    // The system file may still set either explicitly.
    // Under Jacobi with linear extrapolation the inputs set before a step are the extrapolated
    // values at its end.
    let timing = match (settings.algorithm, settings.extrapolation) {
        (Algorithm::Jacobi, Extrapolation::None) => "start",
        (Algorithm::Jacobi, Extrapolation::Linear)
        | (Algorithm::GaussSeidel | Algorithm::Iterative, _) => "end",
    };
    let declares_coupled: Vec<bool> = instances
        .iter()
        .map(|inst| {
            let md = inst.model_description();
            md.find(INITIALIZATION)
                .and_then(|i| md.enumeration_value(&md.variables[i], "coupled"))
                .is_some()
        })
        .collect();
    let coupled: Vec<bool> = (0..instances.len())
        .map(|c| {
            declares_coupled[c]
                && raws
                    .iter()
                    .filter_map(|r| match (r.src == c, r.dst == c) {
                        (true, _) => Some(r.dst),
                        (_, true) => Some(r.src),
                        _ => None,
                    })
                    .all(|partner| declares_coupled[partner])
        })
        .collect();
    for ((inst, c), coupled) in instances.iter_mut().zip(&system.components).zip(coupled) {
        let initialization = coupled.then_some((INITIALIZATION, "coupled"));
        for (name, item) in std::iter::once((INPUT_TIMING, timing)).chain(initialization) {
            if let Some(i) = inst.model_description().find(name) {
                let var = &inst.model_description().variables[i];
                if let Some(v) = inst.model_description().enumeration_value(var, item) {
                    let var = var.clone();
                    inst.set_value(&var, &Value::Integer(v))?;
                }
            }
        }
        for p in &c.parameters {
            bind_parameter(inst, p)?;
        }
    }

    Ok(())
}

/// The parameter by which a component learns when its inputs hold.
const INPUT_TIMING: &str = "input.timing";
/// The parameter by which a component learns that the master iterates the initialization.
const INITIALIZATION: &str = "initialization";

/// Sets the system file's value of `p` on `inst`: a parameter or an input, in the declared unit,
/// an enumeration item by name.
fn bind_parameter(inst: &mut FmuInstance, p: &Parameter) -> Result<(), CosimError> {
    let md = inst.model_description();
    let i = md
        .find(&p.name)
        .ok_or_else(|| CosimError::UnknownVariable {
            component: inst.name().to_owned(),
            variable: p.name.clone(),
            path: inst.path().to_owned(),
        })?;
    let var = md.variables[i].clone();
    let refuse = |reason: String| CosimError::Parameter {
        component: inst.name().to_owned(),
        name: p.name.clone(),
        reason,
    };
    if !matches!(
        var.causality,
        Causality::Parameter | Causality::Input | Causality::StructuralParameter
    ) || var.variability == "constant"
    {
        return Err(refuse(format!(
            "it is a {} {} variable; only parameters and inputs can be set",
            var.variability,
            var.causality.as_str()
        )));
    }
    if let (Some(given), Some(declared)) = (&p.unit, &var.unit)
        && given != declared
    {
        return Err(refuse(format!(
            "value given in {given}, the FMU declares {declared}"
        )));
    }
    let value = match &p.value {
        ParameterValue::Plain(v) => v.clone(),
        ParameterValue::Enumeration(item) => {
            let v = md
                .enumeration_value(&var, item)
                .ok_or_else(|| refuse(format!("\"{item}\" is not an item of its enumeration")))?;
            Value::Integer(v)
        }
    };
    Ok(inst.set_value(&var, &value)?)
}
