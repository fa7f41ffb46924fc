//! A small element tree over `quick-xml`, with namespaces resolved.
//!
//! modelDescription.xml and .ssd files are small (kilobytes), so both parsers read the whole
//! document into this tree and then walk it; that keeps the FMI and SSP readers declarative and
//! lets every error name the element it is about. Elements are matched by namespace URI and local
//! name, never by prefix (SSP files may bind `ssd:` to any prefix). Attribute names are local names.
//!
//! The reader is stricter than quick-xml on what makes a document well-formed, so that a file
//! other SSP and FMI tools would reject is not accepted here: one root element and nothing but
//! white space, comments and processing instructions outside it; no `--` inside a comment; no
//! document type declaration (neither format has one, and it could declare entities). Elements
//! may nest at most [`MAX_DEPTH`] deep (the tree is freed recursively).

use quick_xml::NsReader;
use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;

/// One XML element: its namespace, local name, attributes and child elements (text is dropped).
#[derive(Debug, Clone, Default)]
pub struct Element {
    /// Namespace URI, `None` when the element is in no namespace.
    pub ns: Option<String>,
    /// Local name (without prefix).
    pub name: String,
    /// Attributes as (local name, unescaped value), in document order.
    pub attrs: Vec<(String, String)>,
    /// Child elements, in document order.
    pub children: Vec<Element>,
}

impl Element {
    /// The value of attribute `name`, if present.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// Child elements with local name `name` (any namespace).
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The first child element with local name `name` (any namespace).
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    /// Child elements with local name `name` in namespace `ns`.
    pub fn children_ns<'a>(
        &'a self,
        ns: &'a str,
        name: &'a str,
    ) -> impl Iterator<Item = &'a Element> + 'a {
        self.children
            .iter()
            .filter(move |c| c.name == name && c.ns.as_deref() == Some(ns))
    }

    /// The first child element with local name `name` in namespace `ns`.
    pub fn child_ns(&self, ns: &str, name: &str) -> Option<&Element> {
        self.children
            .iter()
            .find(|c| c.name == name && c.ns.as_deref() == Some(ns))
    }
}

/// Escapes text for an XML attribute value or element content (`&`, `<`, `>`, `'`, `"`).
pub fn escape(text: &str) -> String {
    quick_xml::escape::escape(text).into_owned()
}

/// Deepest nesting of elements accepted (FMI and SSP documents nest about eight deep).
pub const MAX_DEPTH: usize = 256;

/// Parses a whole document and returns its root element; the error is a human-readable message
/// with the byte position.
pub fn parse(text: &str) -> Result<Element, String> {
    let mut reader = NsReader::from_str(text);
    reader.config_mut().trim_text(true);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let pos = reader.buffer_position();
        let (ns, event) = reader
            .read_resolved_event()
            .map_err(|e| format!("malformed XML at byte {pos}: {e}"))?;
        let ns = ns_of(&ns);
        let second_root = || format!("content after the root element at byte {pos}");
        match &event {
            Event::Start(_) | Event::Empty(_) if stack.is_empty() && root.is_some() => {
                return Err(second_root());
            }
            Event::Text(t) if stack.is_empty() && !AsRef::<str>::as_ref(t).trim().is_empty() => {
                return Err(if root.is_some() {
                    second_root()
                } else {
                    format!("text before the root element at byte {pos}")
                });
            }
            Event::CData(_) if stack.is_empty() => return Err(second_root()),
            Event::GeneralRef(_) if stack.is_empty() => return Err(second_root()),
            Event::Comment(c) => {
                let c: &str = c.as_ref();
                if c.contains("--") || c.ends_with('-') {
                    return Err(format!(
                        "malformed XML at byte {pos}: a comment may not contain \"--\""
                    ));
                }
            }
            Event::DocType(_) => {
                return Err(format!(
                    "document type declaration at byte {pos}: not allowed in FMI and SSP files"
                ));
            }
            _ => {}
        }
        match event {
            Event::Start(start) => {
                if stack.len() >= MAX_DEPTH {
                    return Err(format!(
                        "elements nested deeper than {MAX_DEPTH} at byte {pos}"
                    ));
                }
                let element = element_from(ns, &start, pos)?;
                stack.push(element);
            }
            Event::Empty(start) => {
                let element = element_from(ns, &start, pos)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => root = Some(element),
                }
            }
            Event::End(_) => {
                let Some(element) = stack.pop() else {
                    return Err(format!("unbalanced end tag at byte {pos}"));
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => root = Some(element),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err("unexpected end of document (unclosed elements)".to_owned());
    }
    root.ok_or_else(|| "the document has no root element".to_owned())
}

fn ns_of(ns: &ResolveResult<'_>) -> Option<String> {
    match ns {
        ResolveResult::Bound(n) => Some(n.into_inner().to_owned()),
        _ => None,
    }
}

fn element_from(ns: Option<String>, start: &BytesStart<'_>, pos: u64) -> Result<Element, String> {
    let name = start.local_name().into_inner().to_owned();
    let mut attrs = Vec::new();
    for attr in start.attributes() {
        let attr = attr.map_err(|e| format!("bad attribute in <{name}> at byte {pos}: {e}"))?;
        if attr.key.as_namespace_binding().is_some() {
            continue;
        }
        let key = attr.key.local_name().into_inner().to_owned();
        let value = attr
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|e| format!("bad value of {name}@{key} at byte {pos}: {e}"))?
            .into_owned();
        attrs.push((key, value));
    }
    Ok(Element {
        ns,
        name,
        attrs,
        children: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn namespaces_resolve_independently_of_prefix() {
        let doc = r#"<?xml version="1.0"?>
<a:Root xmlns:a="urn:x" xmlns:b="urn:y" k="1 &amp; 2">
  <b:Child name="c1"/><a:Child name="c2"><Leaf/></a:Child>
</a:Root>"#;
        let root = parse(doc).unwrap();
        assert_eq!(root.name, "Root");
        assert_eq!(root.ns.as_deref(), Some("urn:x"));
        assert_eq!(root.attr("k"), Some("1 & 2"));
        assert_eq!(root.children_ns("urn:x", "Child").count(), 1);
        assert_eq!(
            root.child_ns("urn:y", "Child").unwrap().attr("name"),
            Some("c1")
        );
        assert_eq!(root.children_named("Child").count(), 2);
    }

    #[test]
    fn malformed_input_is_an_error_not_a_panic() {
        assert!(parse("<a><b></a>").is_err());
        assert!(parse("").is_err());
        assert!(parse("<a>").is_err());
    }

    /// Documents quick-xml reads but the XML specification (and so other SSP / FMI tools)
    /// rejects: these were accepted without a word.
    #[test]
    fn not_well_formed_documents_are_refused() {
        let after = parse("<a/>trailing").unwrap_err();
        assert!(after.contains("content after the root element"), "{after}");
        assert!(parse("<a/><b/>").is_err(), "two roots");
        assert!(parse("text<a/>").is_err(), "text before the root");
        let comment = parse("<!-- a -- b --><a/>").unwrap_err();
        assert!(comment.contains("--"), "{comment}");
        assert!(parse("<a><!-- x---></a>").is_err(), "a comment ending in -");
        assert!(parse("<!DOCTYPE a [<!ENTITY e \"x\">]><a/>").is_err());
        let deep = "<a>".repeat(MAX_DEPTH + 1) + &"</a>".repeat(MAX_DEPTH + 1);
        assert!(parse(&deep).unwrap_err().contains("nested deeper"));
        assert!(parse("<?xml version=\"1.0\"?>\n<!-- fine -->\n<a/>\n<!-- fine -->\n").is_ok());
    }
}
