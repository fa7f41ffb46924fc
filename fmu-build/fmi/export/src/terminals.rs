//! FMI 3.0 `terminalsAndIcons/terminalsAndIcons.xml`: one wheel–rail terminal per wheel.
//!
//! Terminal `wheel[k]` (matching rule `plug`, kind [`TERMINAL_KIND`]) lists the wheel's
//! interface variables in the shared value-reference layout ([`wheels`]) — `x`, `z`, `vz`, `F`,
//! `rail_z` — each a `signal` whose `memberName` is the part of its name after `wheel[k].`
//! (the standard's suggested scheme `<terminalName>.<memberName>`). Both FMUs declare the same
//! members under the same names with opposite causalities, so an importer that connects by
//! terminals couples RailVehicle and SlabTrack wheel by wheel without naming a variable: every
//! member present on both sides (`plug`), signal values equal, data flowing from the output to
//! the input. A table whose wheels run on two rails ([`VariableTable::wheel_rails`]) names
//! each terminal's rail in its description (`wheel[k] on the left rail`), and the parameter
//! that chooses it where the table has one (`wheel[k].rail`: the rail named is its default).

use crate::description::escape;
use crate::variables::{Causality, VariableTable, wheels};
use std::fmt::Write;

/// `terminalKind` of the wheel–rail terminals (reverse domain name notation, as the standard
/// recommends).
pub const TERMINAL_KIND: &str = "org.slabtrack.WheelRail";

/// `matchingRule` of the wheel–rail terminals: every member present and matched by name.
pub const MATCHING_RULE: &str = "plug";

/// The members in the order they are listed: the wheel's kinematics, then what the track
/// returns (any other member of the layout after them, by value reference).
pub const MEMBER_ORDER: [&str; 5] = ["x", "z", "vz", "F", "rail_z"];

/// The terminals of a variable table: `(terminal name, [(member name, variable name)])`, in
/// wheel order, members in [`MEMBER_ORDER`]. Inputs and outputs in the wheel layout only.
pub fn wheel_terminals(table: &VariableTable) -> Vec<(String, Vec<(String, String)>)> {
    let mut members: Vec<(usize, u32, String, String)> = table
        .variables
        .iter()
        .filter(|v| matches!(v.causality, Causality::Input | Causality::Output))
        .filter_map(|v| {
            let (k, q) = wheels::split(v.vr)?;
            let prefix = format!("wheel[{}].", k + 1);
            let member = v.name.strip_prefix(&prefix)?.to_owned();
            Some((k, q, member, v.name.clone()))
        })
        .collect();
    let rank = |m: &str| {
        MEMBER_ORDER
            .iter()
            .position(|o| *o == m)
            .unwrap_or(MEMBER_ORDER.len())
    };
    members.sort_by_key(|m| (m.0, rank(&m.2), m.1));
    let mut out: Vec<(String, Vec<(String, String)>)> = Vec::new();
    for (k, _, member, variable) in members {
        let name = format!("wheel[{}]", k + 1);
        match out.last_mut() {
            Some((last, list)) if *last == name => list.push((member, variable)),
            _ => out.push((name, vec![(member, variable)])),
        }
    }
    out
}

/// The `terminalsAndIcons.xml` of a variable table, `None` when it has no wheel interface.
pub fn terminals_and_icons(table: &VariableTable) -> Option<String> {
    let terminals = wheel_terminals(table);
    if terminals.is_empty() {
        return None;
    }
    let mut x = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiTerminalsAndIcons fmiVersion=\"3.0\">\n  \
         <Terminals>\n",
    );
    for (i, (name, members)) in terminals.iter().enumerate() {
        let side = match table.wheel_rails.get(i) {
            Some(0) => " on the left rail",
            Some(_) => " on the right rail",
            None => "",
        };
        // Where the rail is a parameter, the terminal names it and the rail is its default.
        let parameter = format!("{name}.rail");
        let rail = if !side.is_empty() && table.variables.iter().any(|v| v.name == parameter) {
            format!("{side} (the default of {parameter})")
        } else {
            side.to_string()
        };
        // The force coupling exchanges the force one way and the rail's motion the other.
        let force = members.iter().any(|(m, _)| m == "rail_vz");
        let what = if force {
            "wheel position and wheel-rail force; height and velocity of the running surface \
             under the wheel"
        } else {
            "wheel position, displacement and velocity; wheel-rail force and rail displacement \
             under the wheel"
        };
        let _ = writeln!(
            x,
            "    <Terminal name=\"{}\" matchingRule=\"{MATCHING_RULE}\" \
             terminalKind=\"{TERMINAL_KIND}\" description=\"Wheel-rail contact of {}{rail}: {what}\">",
            escape(name),
            escape(name)
        );
        for (member, variable) in members {
            let _ = writeln!(
                x,
                "      <TerminalMemberVariable variableName=\"{}\" memberName=\"{}\" \
                 variableKind=\"signal\"/>",
                escape(variable),
                escape(member)
            );
        }
        x.push_str("    </Terminal>\n");
    }
    x.push_str("  </Terminals>\n</fmiTerminalsAndIcons>\n");
    Some(x)
}
