//! The system's assembly for [`Master::build`](crate::Master::build): from a system structure to connected components with their exchange
//! buffers, checked as a whole before anything runs.
//!
//! The steps: load every component ([`FmuInstance::load`], its connectors checked against its
//! model description), check the capabilities the algorithm needs, resolve the connections to
//! (component, variable) pairs (a connection given twice, an input driven twice, mismatched
//! types or units are errors), list the inputs left unconnected (`checks`), apply the
//! master's conventions and the system file's parameters (`conventions`), lay out the buffers
//! and the recorded columns, and order the components for the exchange (`order`).

use slabtrack_fmi_import::{Causality, DataType, FmuInstance, LoadOptions};

use crate::algorithm::connection_range;
use crate::checks::{check_connectors, check_unconnected, variable};
use crate::exchange::{Link, Node, Resolved, Sensitivity};
use crate::order::exchange_order;
use crate::settings::Settings;
use crate::system_structure::Connection;
use crate::{Algorithm, CosimError, MasterHooks, SystemStructure, conventions};

/// The components of a system, connected and laid out: what [`Master::build`] runs.
///
/// [`Master::build`]: crate::Master::build
pub(crate) struct Assembled {
    pub(crate) nodes: Vec<Node>,
    pub(crate) links: Vec<Link>,
    /// The exchange / stepping order.
    pub(crate) order: Vec<usize>,
    /// Each connection's floor of the interface tolerance: its input's nominal.
    pub(crate) floors: Vec<f64>,
    /// Each connection's range for an extrapolated value: the source output's declared range
    /// through the connection's transformation, within the destination input's.
    pub(crate) ranges: Vec<(f64, f64)>,
    /// Each connection whose source steps after its destination (or at once with it, under
    /// Jacobi): its destination steps on a value from the start of the step.
    pub(crate) lagged: Vec<bool>,
    pub(crate) columns: Vec<String>,
    pub(crate) connections: Vec<Connection>,
}

/// Loads every component of `system`, checks connections and binds parameters, lays out the
/// buffers and orders the components.
pub(crate) fn assemble(
    system: &SystemStructure,
    settings: &Settings,
    hooks: &dyn MasterHooks,
) -> Result<Assembled, CosimError> {
    let mut instances = load_components(system, settings, hooks)?;
    check_capabilities(&instances, settings)?;
    let connections = crate::terminal_coupling::all_connections(system, &instances)?;
    let raws = resolve_connections(system, &connections, &instances)?;
    check_unconnected(
        &instances,
        system,
        &raws.iter().map(|r| (r.dst, r.dst_var)).collect::<Vec<_>>(),
        hooks,
    )?;
    conventions::apply(&mut instances, system, &raws, settings)?;
    let ranges = raws
        .iter()
        .map(|r| {
            let declared = |c: usize, v: usize| instances[c].model_description().variables[v].range;
            connection_range(
                declared(r.src, r.src_var),
                declared(r.dst, r.dst_var),
                r.factor,
                r.offset,
            )
        })
        .collect();

    let n = instances.len();
    let (links, in_vars, out_vars, mut in_links) = lay_out(&raws, n);
    let (outputs, columns) = recorded_columns(&instances);
    let mut nodes = Vec::with_capacity(n);
    for (c, inst) in instances.into_iter().enumerate() {
        nodes.push(node(
            c,
            inst,
            &outputs,
            &in_vars[c],
            &out_vars[c],
            std::mem::take(&mut in_links[c]),
        ));
    }

    let order = exchange_order(&nodes, &links, settings.algorithm, hooks)?;
    let mut position = vec![0; n];
    for (p, &c) in order.iter().enumerate() {
        position[c] = p;
    }
    for l in &links {
        if position[l.src] >= position[l.dst] {
            nodes[l.dst].back_edge = true;
        }
    }
    let lagged = links
        .iter()
        .map(|l| settings.algorithm == Algorithm::Jacobi || position[l.src] >= position[l.dst])
        .collect();

    let floors = links
        .iter()
        .map(|l| {
            let md = nodes[l.dst].inst.model_description();
            let var = md
                .variables
                .iter()
                .find(|v| v.vr == nodes[l.dst].in_vrs[l.dst_slot]);
            // Relative to the value, but never finer than the variable's nominal (1 when not
            // given): a value crossing zero, like a wheel velocity, would otherwise ask for a
            // relative accuracy below round-off.
            var.map_or(1.0, |v| v.nominal.abs().max(f64::MIN_POSITIVE))
        })
        .collect();
    Ok(Assembled {
        nodes,
        links,
        order,
        floors,
        ranges,
        lagged,
        columns,
        connections,
    })
}

/// Loads every component in the system's order, its declared connectors checked.
fn load_components(
    system: &SystemStructure,
    settings: &Settings,
    hooks: &dyn MasterHooks,
) -> Result<Vec<FmuInstance>, CosimError> {
    let options = LoadOptions {
        logging_on: settings.logging_on,
        need_state: settings.algorithm == Algorithm::Iterative,
    };
    let mut instances = Vec::with_capacity(system.components.len());
    for c in &system.components {
        // After a stop request nothing more is unpacked.
        if let Some(reason) = hooks.stop_requested() {
            return Err(CosimError::Interrupted(reason));
        }
        let inst = FmuInstance::load(&c.name, &c.source, &options, hooks.component(&c.name))?;
        check_connectors(&inst, c)?;
        instances.push(inst);
    }
    Ok(instances)
}

/// What the algorithm needs of every FMU: state rollback for the iterative one, a positive
/// step for those that cannot vary it.
fn check_capabilities(instances: &[FmuInstance], settings: &Settings) -> Result<(), CosimError> {
    if settings.algorithm == Algorithm::Iterative {
        for inst in instances {
            if !inst.model_description().can_get_and_set_state {
                return Err(CosimError::Capability {
                    component: inst.name().to_owned(),
                    what: "canGetAndSetFMUstate (the iterative algorithm rolls steps back)".into(),
                });
            }
        }
    }
    for inst in instances {
        let md = inst.model_description();
        if !md.can_handle_variable_step && settings.step <= 0.0 {
            return Err(CosimError::Settings(format!(
                "communication step {} s must be positive",
                settings.step
            )));
        }
    }
    Ok(())
}

/// The system's connections as (component, variable) pairs, each checked: both ends exist
/// with the right causality, the same type (Real only) and unit, no arrays, given once, and no
/// input driven twice.
fn resolve_connections(
    system: &SystemStructure,
    connections: &[Connection],
    instances: &[FmuInstance],
) -> Result<Vec<Resolved>, CosimError> {
    let find_comp = |name: &str, conn: &str| {
        instances
            .iter()
            .position(|i| i.name() == name)
            .ok_or_else(|| CosimError::UnknownComponent {
                connection: conn.to_owned(),
                component: name.to_owned(),
            })
    };
    let mut raws: Vec<Resolved> = Vec::new();
    for (i, conn) in connections.iter().enumerate() {
        let label = conn.to_string();
        if connections[..i].iter().any(|c| {
            (
                &c.start_element,
                &c.start_connector,
                &c.end_element,
                &c.end_connector,
            ) == (
                &conn.start_element,
                &conn.start_connector,
                &conn.end_element,
                &conn.end_connector,
            )
        }) {
            return Err(CosimError::Ssd {
                path: system.path.clone(),
                message: format!("connection {label} is given twice"),
            });
        }
        let src = find_comp(&conn.start_element, &label)?;
        let dst = find_comp(&conn.end_element, &label)?;
        let src_var = variable(&instances[src], &conn.start_connector, Causality::Output)?;
        let dst_var = variable(&instances[dst], &conn.end_connector, Causality::Input)?;
        let sv = &instances[src].model_description().variables[src_var];
        let dv = &instances[dst].model_description().variables[dst_var];
        if sv.ty != dv.ty {
            return Err(CosimError::TypeMismatch {
                connection: label,
                start: format!("{:?}", sv.ty),
                end: format!("{:?}", dv.ty),
            });
        }
        if sv.ty != DataType::Real {
            return Err(CosimError::Unsupported(format!(
                "connection {label}: only Real (Float64) variables can be coupled, these are \
                 {:?}",
                sv.ty
            )));
        }
        if let (Some(a), Some(b)) = (&sv.unit, &dv.unit)
            && a != b
        {
            return Err(CosimError::UnitMismatch {
                connection: label,
                start: a.clone(),
                end: b.clone(),
            });
        }
        if sv.is_array || dv.is_array {
            return Err(CosimError::Unsupported(format!(
                "connection {label}: array variables cannot be connected"
            )));
        }
        if let Some(prev) = raws.iter().find(|r| r.dst == dst && r.dst_var == dst_var) {
            return Err(CosimError::Ssd {
                path: system.path.clone(),
                message: format!(
                    "input {}.{} is driven twice (also by {}.{})",
                    conn.end_element,
                    conn.end_connector,
                    instances[prev.src].name(),
                    instances[prev.src].model_description().variables[prev.src_var].name
                ),
            });
        }
        raws.push(Resolved {
            src,
            src_var,
            dst,
            dst_var,
            factor: conn.factor,
            offset: conn.offset,
        });
    }

    Ok(raws)
}

/// The buffer slots of each connection: one input slot per connection at its destination, one
/// output slot per connected output at its source (shared by the connections it feeds).
#[allow(
    clippy::type_complexity,
    reason = "four parallel tables, consumed at once by build"
)]
fn lay_out(
    raws: &[Resolved],
    n: usize,
) -> (Vec<Link>, Vec<Vec<usize>>, Vec<Vec<usize>>, Vec<Vec<usize>>) {
    let mut in_vars: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut out_vars: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut links = Vec::with_capacity(raws.len());
    let mut in_links: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (l, r) in raws.iter().enumerate() {
        let src_slot = match out_vars[r.src].iter().position(|&v| v == r.src_var) {
            Some(s) => s,
            None => {
                out_vars[r.src].push(r.src_var);
                out_vars[r.src].len() - 1
            }
        };
        in_vars[r.dst].push(r.dst_var);
        in_links[r.dst].push(l);
        links.push(Link {
            src: r.src,
            src_slot,
            dst: r.dst,
            dst_slot: in_vars[r.dst].len() - 1,
            factor: r.factor,
            offset: r.offset,
        });
    }

    (links, in_vars, out_vars, in_links)
}

/// The recorded outputs (every numeric scalar output, as (component, variable index)) and the
/// column names: `time`, the outputs — prefixed `<component>.` only where names clash — and
/// `cosim.iterations`.
fn recorded_columns(instances: &[FmuInstance]) -> (Vec<(usize, usize)>, Vec<String>) {
    let mut outputs: Vec<(usize, usize)> = Vec::new();
    for (c, inst) in instances.iter().enumerate() {
        for (i, v) in inst.model_description().variables.iter().enumerate() {
            if v.causality == Causality::Output && v.ty.is_numeric() && !v.is_array {
                outputs.push((c, i));
            }
        }
    }
    let mut columns = vec!["time".to_owned()];
    let name_of = |c: usize, i: usize| &instances[c].model_description().variables[i].name;
    for &(c, i) in &outputs {
        let name = name_of(c, i);
        let clash = outputs
            .iter()
            .any(|&(c2, i2)| c2 != c && name_of(c2, i2) == name);
        columns.push(if clash {
            format!("{}.{}", instances[c].name(), name)
        } else {
            name.clone()
        });
    }
    columns.push("cosim.iterations".to_owned());

    (outputs, columns)
}

/// Component `c` with its buffers: inputs `in_vars` (fed by `in_links`), connected outputs
/// `out_vars`, and its share of the recorded `outputs`.
fn node(
    c: usize,
    inst: FmuInstance,
    outputs: &[(usize, usize)],
    in_vars: &[usize],
    out_vars: &[usize],
    in_links: Vec<usize>,
) -> Node {
    let md = inst.model_description();
    let vr = |i: &usize| md.variables[*i].vr;
    let mut rec_vrs = Vec::new();
    let mut rec_cols = Vec::new();
    let mut rec_other = Vec::new();
    for (k, &(oc, oi)) in outputs.iter().enumerate() {
        if oc != c {
            continue;
        }
        if md.variables[oi].ty == DataType::Real {
            rec_vrs.push(md.variables[oi].vr);
            rec_cols.push(k + 1);
        } else {
            rec_other.push((oi, k + 1));
        }
    }
    let feedthrough = out_vars
        .iter()
        .any(|&o| in_vars.iter().any(|&i| md.depends_on(o, i)));
    let sens = (inst.has_directional_derivatives() && !in_vars.is_empty() && !out_vars.is_empty())
        .then(|| Sensitivity {
            seed: vec![0.0; in_vars.len()],
            column: vec![0.0; out_vars.len()],
            jac: vec![0.0; in_vars.len() * out_vars.len()],
        });
    let in_vrs = in_vars.iter().map(vr).collect();
    let in_vals = in_vars
        .iter()
        .map(|i| {
            md.variables[*i]
                .start
                .as_deref()
                .and_then(|s| s.trim().parse().ok())
                .unwrap_or(0.0)
        })
        .collect();
    let out_vrs = out_vars.iter().map(vr).collect();
    Node {
        in_vrs,
        in_vals,
        in_links,
        out_vrs,
        out_vals: vec![0.0; out_vars.len()],
        rec_vals: vec![0.0; rec_vrs.len()],
        rec_vrs,
        rec_cols,
        rec_other,
        feedthrough,
        back_edge: false,
        sens,
        inst,
    }
}
