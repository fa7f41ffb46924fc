//! The terminals of an FMI 3.0 FMU (`terminalsAndIcons/terminalsAndIcons.xml`), read and checked
//! against its model description.
//!
//! The rules checked are those of the FMI 3.0 schema (`fmi3TerminalsAndIcons.xsd`,
//! `fmi3Terminal.xsd`) and of the standard's text on terminals: the root is
//! `fmiTerminalsAndIcons` with an `fmiVersion` of 3.x; every `Terminal` has a `name`, unique
//! among its siblings, and a `matchingRule`; every `TerminalMemberVariable` has a `variableName`
//! that names a variable of the model description and a `variableKind`; under the matching rules
//! `plug` and `bus` every member has a `memberName`, unique in its terminal; a member of the
//! predefined kinds `signal`, `inflow` and `outflow` is an input, an output, a parameter or a
//! calculated parameter. Nested terminals are read; the graphical representation and stream
//! members are not kept.

use crate::model_description::{Causality, ModelDescription};
use crate::xml_tree::{self as xml, Element};

/// Where an FMI 3.0 FMU keeps its terminals, relative to the FMU's root.
pub const TERMINALS_FILE: &str = "terminalsAndIcons/terminalsAndIcons.xml";

/// The matching rules the standard predefines.
pub const MATCHING_RULES: [&str; 4] = ["plug", "bus", "sequence", "none"];

/// One terminal.
#[derive(Debug, Clone, PartialEq)]
pub struct Terminal {
    /// `name`.
    pub name: String,
    /// `matchingRule` (`plug`, `bus`, `sequence`, `none`, or another standard's rule).
    pub matching_rule: String,
    /// `terminalKind`, if given.
    pub kind: Option<String>,
    /// `description`, if given.
    pub description: Option<String>,
    /// The member variables, in document order.
    pub members: Vec<Member>,
    /// Nested terminals.
    pub terminals: Vec<Terminal>,
}

/// One `TerminalMemberVariable`.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// `variableName`.
    pub variable: String,
    /// Index of the variable in the model description's variables.
    pub index: usize,
    /// `memberName`, if given (required by `plug` and `bus`).
    pub member: Option<String>,
    /// `variableKind` (`signal`, `inflow`, `outflow`, or another standard's kind).
    pub kind: String,
}

/// Parses `terminalsAndIcons.xml` and checks it against the model description `md`.
pub fn parse(text: &str, md: &ModelDescription) -> Result<Vec<Terminal>, String> {
    let root = xml::parse(text)?;
    if root.name != "fmiTerminalsAndIcons" || root.ns.is_some() {
        return Err(format!(
            "the root element is <{}>, expected <fmiTerminalsAndIcons> (in no namespace)",
            root.name
        ));
    }
    let version = root
        .attr("fmiVersion")
        .ok_or("<fmiTerminalsAndIcons> has no fmiVersion")?;
    if !is_fmi3_version(version) {
        return Err(format!(
            "<fmiTerminalsAndIcons> fmiVersion=\"{version}\": must be 3.x"
        ));
    }
    match root.child("Terminals") {
        None => Ok(Vec::new()),
        Some(list) => terminals(list, md, ""),
    }
}

/// `3[.](0|[1-9][0-9]*)([.](0|[1-9][0-9]*))?(-.+)?`, the schema's pattern.
fn is_fmi3_version(v: &str) -> bool {
    let (numbers, _suffix) = match v.split_once('-') {
        Some((n, s)) if !s.is_empty() => (n, Some(s)),
        Some(_) => return false,
        None => (v, None),
    };
    let parts: Vec<&str> = numbers.split('.').collect();
    let number = |p: &str| {
        !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()) && (p == "0" || !p.starts_with('0'))
    };
    parts[0] == "3" && (2..=3).contains(&parts.len()) && parts[1..].iter().all(|p| number(p))
}

fn terminals(list: &Element, md: &ModelDescription, path: &str) -> Result<Vec<Terminal>, String> {
    let mut out: Vec<Terminal> = Vec::new();
    for t in list.children_named("Terminal") {
        let name = t
            .attr("name")
            .ok_or_else(|| format!("a <Terminal>{} has no name", inside(path)))?;
        let full = if path.is_empty() {
            name.to_owned()
        } else {
            format!("{path}.{name}")
        };
        if out.iter().any(|o| o.name == name) {
            return Err(format!(
                "two terminals{} are named \"{name}\"",
                inside(path)
            ));
        }
        let rule = t
            .attr("matchingRule")
            .ok_or_else(|| format!("terminal {full} has no matchingRule"))?;
        let named = matches!(rule, "plug" | "bus");
        let mut members: Vec<Member> = Vec::new();
        for m in t.children_named("TerminalMemberVariable") {
            let variable = m.attr("variableName").ok_or_else(|| {
                format!("a TerminalMemberVariable of terminal {full} has no variableName")
            })?;
            let index = md.find(variable).ok_or_else(|| {
                format!(
                    "terminal {full}: member variable {variable} is not a variable of the \
                     model description"
                )
            })?;
            let kind = m.attr("variableKind").ok_or_else(|| {
                format!("terminal {full}: member variable {variable} has no variableKind")
            })?;
            let member = m.attr("memberName").map(str::to_owned);
            match &member {
                None if named => {
                    return Err(format!(
                        "terminal {full} (matchingRule {rule}): member variable {variable} has \
                         no memberName"
                    ));
                }
                Some(n) if named && members.iter().any(|o| o.member.as_ref() == Some(n)) => {
                    return Err(format!(
                        "terminal {full}: memberName \"{n}\" is given twice"
                    ));
                }
                _ => {}
            }
            let causality = md.variables[index].causality;
            if matches!(kind, "signal" | "inflow" | "outflow")
                && !matches!(
                    causality,
                    Causality::Input
                        | Causality::Output
                        | Causality::Parameter
                        | Causality::CalculatedParameter
                )
            {
                return Err(format!(
                    "terminal {full}: member variable {variable} of kind {kind} is {}, but \
                     must be an input, output, parameter or calculatedParameter",
                    causality.as_str()
                ));
            }
            members.push(Member {
                variable: variable.to_owned(),
                index,
                member,
                kind: kind.to_owned(),
            });
        }
        out.push(Terminal {
            name: name.to_owned(),
            matching_rule: rule.to_owned(),
            kind: t.attr("terminalKind").map(str::to_owned),
            description: t.attr("description").map(str::to_owned),
            members,
            terminals: terminals(t, md, &full)?,
        });
    }
    Ok(out)
}

fn inside(path: &str) -> String {
    if path.is_empty() {
        String::new()
    } else {
        format!(" in terminal {path}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MD: &str = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
      <CoSimulation modelIdentifier="m"/>
      <ModelVariables>
        <Float64 name="p.u" valueReference="1" causality="input" variability="continuous" start="0"/>
        <Float64 name="p.y" valueReference="2" causality="output" variability="continuous"/>
        <Float64 name="l" valueReference="3" causality="local" variability="continuous"/>
      </ModelVariables>
      <ModelStructure><Output valueReference="2"/></ModelStructure>
    </fmiModelDescription>"#;

    const TERMINALS: &str = r#"<fmiTerminalsAndIcons fmiVersion="3.0"><Terminals>
      <Terminal name="p" matchingRule="plug" terminalKind="org.example.Port">
        <TerminalMemberVariable variableName="p.u" memberName="u" variableKind="signal"/>
        <TerminalMemberVariable variableName="p.y" memberName="y" variableKind="signal"/>
      </Terminal></Terminals></fmiTerminalsAndIcons>"#;

    fn md() -> ModelDescription {
        ModelDescription::parse(MD).unwrap()
    }

    #[test]
    fn reads_terminals_and_their_members() {
        let t = parse(TERMINALS, &md()).unwrap();
        assert_eq!(t.len(), 1);
        assert_eq!(t[0].matching_rule, "plug");
        assert_eq!(t[0].kind.as_deref(), Some("org.example.Port"));
        assert_eq!(t[0].members[1].member.as_deref(), Some("y"));
        assert_eq!(t[0].members[1].index, 1);
    }

    #[test]
    fn breaking_a_rule_is_refused_by_name() {
        let cases = [
            (
                TERMINALS.replace("fmiVersion=\"3.0\"", "fmiVersion=\"2.0\""),
                "fmiVersion",
            ),
            (
                TERMINALS.replace("fmiVersion=\"3.0\"", "fmiVersion=\"3.01\""),
                "fmiVersion",
            ),
            (TERMINALS.replace(" memberName=\"y\"", ""), "no memberName"),
            (
                TERMINALS.replace("memberName=\"y\"", "memberName=\"u\""),
                "given twice",
            ),
            (
                TERMINALS.replace("variableName=\"p.y\"", "variableName=\"q\""),
                "q is not",
            ),
            (
                TERMINALS.replace("variableName=\"p.y\"", "variableName=\"l\""),
                "local",
            ),
            (
                TERMINALS.replace(" matchingRule=\"plug\"", ""),
                "no matchingRule",
            ),
            (
                TERMINALS.replace(" variableKind=\"signal\"/>\n      </T", "/>\n      </T"),
                "no variableKind",
            ),
        ];
        for (text, named) in cases {
            let e = parse(&text, &md()).unwrap_err();
            assert!(e.contains(named), "{named}: {e}");
        }
    }

    #[test]
    fn sequence_needs_no_member_names() {
        let text = TERMINALS
            .replace("plug", "sequence")
            .replace(" memberName=\"u\"", "")
            .replace(" memberName=\"y\"", "");
        assert_eq!(parse(&text, &md()).unwrap()[0].members.len(), 2);
    }

    #[test]
    fn the_version_pattern_is_the_schemas() {
        for ok in ["3.0", "3.0.2", "3.1", "3.0-beta.1"] {
            assert!(is_fmi3_version(ok), "{ok}");
        }
        for bad in ["3", "3.", "3.00", "2.0", "3.0.1.2", "3.0-", "30.0"] {
            assert!(!is_fmi3_version(bad), "{bad}");
        }
    }
}
