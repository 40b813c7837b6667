//! A guarded pull parser over quick-xml, shared by the Choregraphe readers
//! (`.xar`, `.pml`, `.xap`).
//!
//! It adds what every reader needs on top of quick-xml's event stream:
//!
//! * **Refusals:** a `<!DOCTYPE …>` (and with it every `<!ENTITY …>`
//!   declaration, so no entity expansion can happen), entity references other
//!   than the five predefined ones and character references, element nesting
//!   deeper than [`MAX_DEPTH`], a second root element, text outside the root,
//!   and an end of file inside an open element.
//! * **Positions:** every element and attribute carries its byte offset in
//!   the original text, and every error is one line
//!   `file:line:column: what is wrong; what was expected`.
//! * **Plain data:** element and attribute names without namespace prefix,
//!   attribute values with their references resolved.
//!
//! Comments, processing instructions and the XML declaration are skipped;
//! so is everything inside a comment, which matters for `.xar` files that
//! keep whole commented-out curves (formats.md §4.1).

use std::borrow::Cow;

use quick_xml::XmlVersion;
use quick_xml::events::{BytesRef, BytesStart, Event};

use crate::error::{Error, Location, one_line};

/// Deepest element nesting accepted. Real Choregraphe files nest a few dozen
/// levels (a box in a diagram in a keyframe in a layer in a timeline in a
/// box adds six per level of boxes).
pub const MAX_DEPTH: usize = 256;

/// One attribute of an element, borrowed from the text where it can be.
#[derive(Debug, Clone)]
pub(crate) struct Attr<'a> {
    /// The name without namespace prefix (`xmlns` stays `xmlns`).
    pub name: &'a str,
    /// The value with references resolved (owned only when it had some).
    pub value: Cow<'a, str>,
    /// Byte offset of the value (just after the opening quote) in the text.
    pub offset: usize,
}

/// A start or empty element.
#[derive(Debug, Clone)]
pub(crate) struct Element<'a> {
    /// The local name (no namespace prefix).
    pub name: &'a str,
    /// Byte offset of the `<` in the text.
    pub offset: usize,
    pub attrs: Vec<Attr<'a>>,
}

impl<'a> Element<'a> {
    /// The attribute called `name`, if present.
    pub fn attr(&self, name: &str) -> Option<&Attr<'a>> {
        self.attrs.iter().find(|a| a.name == name)
    }

    /// Whether the element has an attribute called `name`.
    pub fn has(&self, name: &str) -> bool {
        self.attr(name).is_some()
    }
}

/// What the scanner found next.
#[derive(Debug)]
pub(crate) enum Node<'a> {
    /// `<name …>`; an [`Node::End`] follows later.
    Start(Element<'a>),
    /// `<name … />`; no end follows.
    Empty(Element<'a>),
    /// `</name>`, with the byte offset of its `<`.
    End { name: &'a str, offset: usize },
    /// Character data (text, CDATA or a resolved reference) inside the root.
    Text { text: Cow<'a, str>, offset: usize },
    /// The end of the document (every element closed).
    Eof,
}

/// The guarded pull parser. See the module documentation.
pub(crate) struct Scanner<'a> {
    text: &'a str,
    /// Offset of the reader's input in `text` (3 after a byte-order mark).
    base: usize,
    reader: quick_xml::Reader<&'a [u8]>,
    origin: &'a str,
    open: Vec<&'a str>,
    seen_root: bool,
}

impl<'a> Scanner<'a> {
    /// A scanner over `text`, which came from `origin` (a file name used in
    /// error messages).
    pub fn new(text: &'a str, origin: &'a str) -> Scanner<'a> {
        let base = if text.starts_with('\u{feff}') { '\u{feff}'.len_utf8() } else { 0 };
        let mut reader = quick_xml::Reader::from_str(&text[base..]);
        let config = reader.config_mut();
        config.check_end_names = true;
        config.check_comments = false;
        config.expand_empty_elements = false;
        config.trim_text(false);
        Scanner { text, base, reader, origin, open: Vec::new(), seen_root: false }
    }

    /// The whole text being scanned.
    pub fn text(&self) -> &'a str {
        self.text
    }

    /// An error at byte `offset` of the text (control characters in the
    /// message and origin escaped, so that it stays one line).
    pub fn error_at(&self, offset: usize, message: impl Into<String>) -> Error {
        Error::invalid(Location::from_offset(&printable(self.origin), self.text, offset), printable(&message.into()))
    }

    /// Offset of `part` (a slice borrowed from the text) in the text, or
    /// `fallback` if it is not borrowed from it.
    fn offset_of(&self, part: &str, fallback: usize) -> usize {
        let start = self.text.as_ptr() as usize;
        let at = part.as_ptr() as usize;
        match at.checked_sub(start) {
            Some(offset) if offset + part.len() <= self.text.len() => offset,
            _ => fallback,
        }
    }

    /// `part` (a slice quick-xml borrowed from the text) as a slice of the
    /// text itself, so that it lives as long as the text; `None` if it is
    /// not borrowed from it.
    fn borrow(&self, part: &str) -> Option<&'a str> {
        let start = self.text.as_ptr() as usize;
        let offset = (part.as_ptr() as usize).checked_sub(start)?;
        self.text.get(offset..offset + part.len())
    }

    fn position(&self) -> usize {
        self.base + usize::try_from(self.reader.buffer_position()).unwrap_or(usize::MAX).min(self.text.len())
    }

    /// The next node, skipping comments, processing instructions and the
    /// XML declaration.
    pub fn next(&mut self) -> Result<Node<'a>, Error> {
        loop {
            let before = self.position();
            let event = match self.reader.read_event() {
                Ok(event) => event,
                Err(err) => {
                    let at = self.base + usize::try_from(self.reader.error_position()).unwrap_or(0);
                    return Err(self.error_at(
                        at.min(self.text.len()),
                        format!("{}; expected well-formed XML", one_line(&err.to_string())),
                    ));
                }
            };
            match event {
                Event::Start(e) => {
                    let element = self.element(&e, before)?;
                    self.enter(&element)?;
                    self.open.push(element.name);
                    return Ok(Node::Start(element));
                }
                Event::Empty(e) => {
                    let element = self.element(&e, before)?;
                    self.enter(&element)?;
                    return Ok(Node::Empty(element));
                }
                Event::End(e) => {
                    let offset = self.offset_of(&e, before + 2).saturating_sub(2);
                    let name = self.name(e.name().0, offset)?;
                    self.open.pop();
                    return Ok(Node::End { name, offset });
                }
                Event::Text(t) => {
                    let offset = self.offset_of(&t, before);
                    let content: Cow<'a, str> = match self.borrow(&t) {
                        // Text without a carriage return stays borrowed.
                        Some(text) if !text.contains('\r') => Cow::Borrowed(text),
                        _ => Cow::Owned(t.xml10_content().into_owned()),
                    };
                    if self.open.is_empty() {
                        if !content.trim().is_empty() {
                            return Err(
                                self.error_at(offset, "text outside the root element; expected only whitespace")
                            );
                        }
                        continue;
                    }
                    return Ok(Node::Text { text: content, offset });
                }
                Event::CData(c) => {
                    let offset = self.offset_of(&c, before);
                    if self.open.is_empty() {
                        return Err(self.error_at(offset, "CDATA outside the root element; expected only whitespace"));
                    }
                    return Ok(Node::Text { text: Cow::Owned(c.xml10_content().into_owned()), offset });
                }
                Event::GeneralRef(r) => {
                    let offset = self.offset_of(&r, before + 1).saturating_sub(1);
                    if self.open.is_empty() {
                        return Err(
                            self.error_at(offset, "reference outside the root element; expected only whitespace")
                        );
                    }
                    let text = self.resolve_ref(&r, offset)?;
                    return Ok(Node::Text { text: Cow::Owned(text), offset });
                }
                Event::DocType(_) => {
                    return Err(self.error_at(
                        before,
                        "document type declaration (`<!DOCTYPE …>`) refused: it can declare entities that expand without bound; expected none (Choregraphe files have none)",
                    ));
                }
                Event::Comment(_) | Event::PI(_) | Event::Decl(_) => continue,
                Event::Eof => {
                    if let Some(name) = self.open.last() {
                        return Err(self.error_at(
                            self.text.len(),
                            format!("unexpected end of file inside `<{name}>`; expected `</{name}>`"),
                        ));
                    }
                    if !self.seen_root {
                        return Err(self.error_at(self.text.len(), "no root element; expected an XML document"));
                    }
                    return Ok(Node::Eof);
                }
            }
        }
    }

    /// Checks depth and root rules for an element about to open.
    fn enter(&mut self, element: &Element) -> Result<(), Error> {
        if self.open.is_empty() {
            if self.seen_root {
                return Err(self.error_at(
                    element.offset,
                    format!("second root element `<{}>`; expected one root element only", element.name),
                ));
            }
            self.seen_root = true;
        }
        if self.open.len() + 1 > MAX_DEPTH {
            return Err(self.error_at(
                element.offset,
                format!("elements nested more than {MAX_DEPTH} levels deep; refusing the file"),
            ));
        }
        Ok(())
    }

    /// A name borrowed from the text, without its namespace prefix.
    fn name(&self, raw: &str, offset: usize) -> Result<&'a str, Error> {
        let name = self.borrow(raw).ok_or_else(|| {
            self.error_at(offset, "a name quick-xml did not borrow from the text; expected an XML name")
        })?;
        Ok(local(name))
    }

    fn element(&self, e: &BytesStart<'_>, before: usize) -> Result<Element<'a>, Error> {
        let offset = self.offset_of(e, before + 1).saturating_sub(1);
        let name = self.name(e.name().0, offset)?;
        let mut attrs: Vec<Attr<'a>> = Vec::with_capacity(8);
        // Duplicates are checked below, without the allocation quick-xml's
        // own check makes.
        for attr in e.attributes().with_checks(false) {
            let attr = attr.map_err(|err| {
                self.error_at(
                    offset,
                    format!(
                        "malformed attribute in `<{name}>`: {}; expected name=\"value\"",
                        one_line(&err.to_string())
                    ),
                )
            })?;
            let value_offset = self.offset_of(&attr.value, offset);
            let raw = self.borrow(&attr.value);
            let value = match raw {
                // No reference and no whitespace to normalise: the text itself.
                Some(v) if !v.bytes().any(|b| matches!(b, b'&' | b'\t' | b'\n' | b'\r')) => Cow::Borrowed(v),
                _ => Cow::Owned(
                    attr.normalized_value(XmlVersion::Implicit1_0)
                        .map_err(|err| {
                            self.error_at(
                                value_offset,
                                format!(
                                    "attribute `{}` of `<{name}>`: {}; expected text with only the predefined entities and character references",
                                    attr.key.0,
                                    one_line(&err.to_string())
                                ),
                            )
                        })?
                        .into_owned(),
                ),
            };
            let key = self.borrow(attr.key.0).ok_or_else(|| {
                self.error_at(offset, "an attribute name quick-xml did not borrow from the text; expected an XML name")
            })?;
            let key = if key.starts_with("xmlns") { key } else { local(key) };
            if attrs.iter().any(|a| a.name == key) {
                return Err(self.error_at(
                    value_offset,
                    format!("attribute `{key}` appears twice in `<{name}>`; expected each attribute once"),
                ));
            }
            attrs.push(Attr { name: key, value, offset: value_offset });
        }
        Ok(Element { name, offset, attrs })
    }

    fn resolve_ref(&self, r: &BytesRef<'_>, offset: usize) -> Result<String, Error> {
        match r.resolve_char_ref() {
            Ok(Some(c)) => return Ok(c.to_string()),
            Ok(None) => {}
            Err(err) => {
                return Err(self.error_at(
                    offset,
                    format!("bad character reference: {}; expected a valid character", one_line(&err.to_string())),
                ));
            }
        }
        let name: &str = r;
        match quick_xml::escape::resolve_xml_entity(name) {
            Some(text) => Ok(text.to_string()),
            None => Err(self.error_at(
                offset,
                format!(
                    "unknown entity `&{name};`; expected one of &amp; &lt; &gt; &quot; &apos; or a character reference"
                ),
            )),
        }
    }
}

/// `text` with control characters (newlines included) and line separators
/// written as escapes (`\n`, `\u{7}`), so that a message quoting input stays
/// one line.
pub(crate) fn printable(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() || c == '\u{2028}' || c == '\u{2029}' {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// `prefix:name` → `name`.
fn local(name: &str) -> &str {
    match name.bytes().position(|b| b == b':') {
        Some(i) => &name[i + 1..],
        None => name,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(text: &str) -> Result<Vec<Node<'_>>, Error> {
        let mut s = Scanner::new(text, "t.xml");
        let mut out = Vec::new();
        loop {
            let node = s.next()?;
            let end = matches!(node, Node::Eof);
            out.push(node);
            if end {
                return Ok(out);
            }
        }
    }

    #[test]
    fn positions_point_at_elements_and_values() {
        let text = "<?xml version=\"1.0\"?>\n<a>\n  <b x=\"1\" p:y='2'/>\n</a>\n";
        let nodes = all(text).unwrap();
        let Node::Empty(b) = &nodes[2] else { panic!("{nodes:?}") };
        assert_eq!(b.name, "b");
        assert_eq!(crate::error::line_column(text, b.offset), (3, 3));
        assert_eq!(&text[b.attr("x").unwrap().offset..][..1], "1");
        assert_eq!(b.attr("y").unwrap().value, "2", "prefixes are dropped");
    }

    #[test]
    fn doctype_and_entities_are_refused() {
        let err = all("<!DOCTYPE a [<!ENTITY e \"x\">]>\n<a>&e;</a>").unwrap_err().to_string();
        assert!(err.starts_with("t.xml:1:1: document type declaration"), "{err}");
        let err = all("<a>&e;</a>").unwrap_err().to_string();
        assert!(err.starts_with("t.xml:1:4: unknown entity `&e;`"), "{err}");
        let err = all("<a v=\"&e;\"/>").unwrap_err().to_string();
        assert!(err.starts_with("t.xml:1:7: attribute `v`"), "{err}");
    }

    #[test]
    fn references_resolve() {
        let nodes = all("<a t=\"x&#x0A;y&apos;\">&lt;&#65;</a>").unwrap();
        let Node::Start(a) = &nodes[0] else { panic!() };
        assert_eq!(a.attr("t").unwrap().value, "x\ny'");
        let text: String = nodes
            .iter()
            .filter_map(|n| match n {
                Node::Text { text, .. } => Some(text.as_ref()),
                _ => None,
            })
            .collect();
        assert_eq!(text, "<A");
    }

    #[test]
    fn structure_errors_have_positions() {
        let err = all("<a>\n<b>\n").unwrap_err().to_string();
        assert!(err.contains("unexpected end of file inside `<b>`; expected `</b>`"), "{err}");
        let err = all("<a/><b/>").unwrap_err().to_string();
        assert!(err.starts_with("t.xml:1:5: second root element"), "{err}");
        let err = all("<a/>junk").unwrap_err().to_string();
        assert!(err.starts_with("t.xml:1:5: text outside the root"), "{err}");
        let err = all("<a>\n</b>").unwrap_err().to_string();
        assert!(err.starts_with("t.xml:2:"), "{err}");
        let err = all("<a x='1' x='2'/>").unwrap_err().to_string();
        assert!(err.starts_with("t.xml:1:13: attribute `x` appears twice in `<a>`"), "{err}");
        let err = all("<a p:x='1' q:x='2'/>").unwrap_err().to_string();
        assert!(err.contains("attribute `x` appears twice"), "prefixes are dropped before the check: {err}");
        let err = all("<a x/>").unwrap_err().to_string();
        assert!(err.contains("malformed attribute in `<a>`"), "{err}");
        let err = all("").unwrap_err().to_string();
        assert!(err.contains("no root element"), "{err}");
    }

    #[test]
    fn deep_nesting_is_refused() {
        let text = "<a>".repeat(MAX_DEPTH + 1);
        let err = all(&text).unwrap_err().to_string();
        assert!(err.contains("nested more than 256 levels"), "{err}");
        let ok = format!("{}{}", "<a>".repeat(MAX_DEPTH), "</a>".repeat(MAX_DEPTH));
        assert!(all(&ok).is_ok());
    }

    #[test]
    fn comments_are_skipped_with_their_content() {
        let nodes = all("<a><!--<b x='1'/>--><c/></a>").unwrap();
        let names: Vec<_> = nodes
            .iter()
            .filter_map(|n| match n {
                Node::Start(e) | Node::Empty(e) => Some(e.name),
                _ => None,
            })
            .collect();
        assert_eq!(names, ["a", "c"]);
    }

    #[test]
    fn messages_quoting_input_stay_one_line() {
        assert_eq!(printable("a\nb\u{7}c\u{2028}é"), "a\\nb\\u{7}c\\u{2028}é");
        let s = Scanner::new("<a/>", "f\n.xml");
        assert_eq!(s.error_at(0, "value \"1\n2\"").to_string(), "f\\n.xml:1:1: value \"1\\n2\"");
    }

    #[test]
    fn byte_order_mark_keeps_offsets() {
        let text = "\u{feff}<a>\n <b/></a>";
        let nodes = all(text).unwrap();
        let Node::Empty(b) = &nodes[2] else { panic!("{nodes:?}") };
        assert_eq!(&text[b.offset..b.offset + 2], "<b");
    }
}
