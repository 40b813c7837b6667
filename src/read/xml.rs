//! Choregraphe XML through quick-xml: the adapter between quick-xml's
//! borrowed events and the readers of `.xar`, `.pml` and `.xap` files.
//!
//! quick-xml (which the writers use too) tokenizes the text, checks that
//! each end tag closes the element open at that point, resolves the
//! references in attribute values and normalises their whitespace. This
//! module hands its events to the readers as [`Node`]s and adds what every
//! reader needs:
//!
//! * **Refusals:** a `<!DOCTYPE …>` (and with it every `<!ENTITY …>`
//!   declaration, so no entity expansion can happen: quick-xml expands none
//!   itself), entity references other than the five predefined ones,
//!   character references to characters XML forbids, element nesting deeper
//!   than [`MAX_DEPTH`], an attribute given twice (compared without
//!   namespace prefix, the way the readers look attributes up), attributes
//!   not separated by whitespace, `<` in an attribute value, names that are
//!   not XML names, a second root element, text outside the root, and an end
//!   of file inside an open element.
//! * **Positions:** every element and attribute carries its byte offset in
//!   the original text, and every error, quick-xml's own included, is one
//!   line `file:line:column: what is wrong; what was expected`.
//! * **Plain data:** element and attribute names without namespace prefix,
//!   attribute values with their references resolved and whitespace
//!   normalised, text with XML's end-of-line handling (done when a reader
//!   asks for it: most skip the indentation between elements).
//!
//! Comments, processing instructions and the XML declaration are skipped;
//! so is everything inside a comment, which matters for `.xar` files that
//! keep whole commented-out curves (formats.md §4.1). The text's size is
//! bounded before it gets here (`crate::io`'s limits), and nothing here
//! allocates more than a few words per open element or attribute.
//!
//! Not checked, because no reader's result depends on them: control
//! characters XML forbids in text, `]]>` in text, `--` inside comments, and
//! where the XML declaration stands and what it declares.
//!
//! This file turns quick-xml's events into [`Node`]s; `syntax.rs` holds
//! XML's character and name rules and the fast path for plain attributes.

mod syntax;
#[cfg(test)]
mod tests;

use std::borrow::Cow;
use std::collections::HashSet;

use quick_xml::errors::{Error as XmlError, IllFormedError, SyntaxError};
use quick_xml::escape::{EscapeError, resolve_predefined_entity};
use quick_xml::events::attributes::{AttrError, Attributes};
use quick_xml::events::{BytesCData, BytesRef, BytesStart, BytesText, Event};
use quick_xml::{Reader, XmlVersion};

use crate::error::{Error, Location, one_line};
pub(crate) use syntax::printable;
use syntax::{
    BYTE_CLASS, VALUE_SPECIAL, is_name, is_xml_char, is_xml_space, local, offset_within, plain_attributes, to_usize,
};

/// Deepest element nesting accepted. Real Choregraphe files nest a few dozen
/// levels (a box in a diagram in a keyframe in a layer in a timeline in a
/// box adds six per level of boxes).
pub const MAX_DEPTH: usize = 256;

/// Attributes of one element checked for repeats by comparing each with the
/// ones before it; past this many, a hash set keeps the check linear.
const FEW_ATTRIBUTES: usize = 16;

const DOCTYPE_REFUSED: &str = "document type declaration (`<!DOCTYPE …>`) refused: it can declare entities that expand without bound; expected none (Choregraphe files have none)";

const UNKNOWN_ENTITY: &str = "expected one of &amp; &lt; &gt; &quot; &apos; or a character reference";

const LONE_AMPERSAND: &str =
    "`&` that starts no reference; expected `&amp;`, another predefined entity or a character reference";

/// One attribute of an element, borrowed from the text where it can be.
#[derive(Debug, Clone)]
pub(crate) struct Attr<'a> {
    /// The name without namespace prefix (`xmlns` and `xmlns:p` stay as
    /// they are).
    pub name: &'a str,
    /// The value with references resolved and whitespace normalised (owned
    /// only when it had either).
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

/// What the reader found next.
#[derive(Debug)]
pub(crate) enum Node<'a> {
    /// `<name …>`; an [`Node::End`] follows later.
    Start(Element<'a>),
    /// `<name … />`; no end follows.
    Empty(Element<'a>),
    /// `</name>`, with the byte offset of its `<`.
    End { name: &'a str, offset: usize },
    /// Character data (text, CDATA or a resolved reference) inside the root.
    Text { text: Text<'a>, offset: usize },
    /// The end of the document (every element closed).
    Eof,
}

/// A piece of character data; [`Text::get`] gives it with XML's
/// end-of-line handling done.
#[derive(Debug)]
pub(crate) enum Text<'a> {
    /// Text between markup, as written.
    Chars(BytesText<'a>),
    /// The body of a CDATA section, as written.
    CData(BytesCData<'a>),
    /// What a reference stands for.
    Reference(Cow<'static, str>),
}

impl<'a> Text<'a> {
    /// The text, `\r\n` and lone `\r` turned into `\n`.
    pub fn get(&self) -> Cow<'a, str> {
        match self {
            Text::Chars(text) => text.xml10_content(),
            Text::CData(data) => data.xml10_content(),
            Text::Reference(text) => text.clone(),
        }
    }
}

/// quick-xml's reader over a whole text, with the checks of the module
/// documentation.
pub(crate) struct XmlReader<'a> {
    reader: Reader<&'a [u8]>,
    text: &'a str,
    /// Bytes of `text` before what quick-xml reads (a byte order mark):
    /// quick-xml's positions plus this are offsets in `text`.
    skipped: usize,
    origin: &'a str,
    /// Names of the open elements, as written (prefix included).
    open: Vec<&'a str>,
    seen_root: bool,
    /// An attribute buffer handed back by [`XmlReader::recycle`], reused by
    /// the next element instead of a new allocation.
    spare: Vec<Attr<'a>>,
}

impl<'a> XmlReader<'a> {
    /// A reader of `text`, which came from `origin` (a file name used in
    /// error messages).
    pub fn new(text: &'a str, origin: &'a str) -> XmlReader<'a> {
        let skipped = if text.starts_with('\u{feff}') { '\u{feff}'.len_utf8() } else { 0 };
        // quick-xml's defaults: end tags checked against the open element,
        // empty elements reported as such, text untrimmed, a lone `&` an error.
        let reader = Reader::from_str(&text[skipped..]);
        XmlReader { reader, text, skipped, origin, open: Vec::new(), seen_root: false, spare: Vec::new() }
    }

    /// Hands an element's attribute buffer back for the next element (a
    /// reader that reads many elements saves an allocation per element).
    pub fn recycle(&mut self, element: Element<'a>) {
        self.spare = element.attrs;
    }

    /// The whole text being read.
    pub fn text(&self) -> &'a str {
        self.text
    }

    /// An error at byte `offset` of the text (control characters in the
    /// message and origin escaped, so that it stays one line).
    pub fn error_at(&self, offset: usize, message: impl Into<String>) -> Error {
        Error::invalid(Location::from_offset(&printable(self.origin), self.text, offset), printable(&message.into()))
    }

    /// The next node, skipping comments, processing instructions and the
    /// XML declaration.
    pub fn next(&mut self) -> Result<Node<'a>, Error> {
        loop {
            let start = self.skipped + to_usize(self.reader.buffer_position());
            let event = self.reader.read_event().map_err(|e| self.parse_error(&e))?;
            match event {
                Event::Start(tag) => {
                    let (element, raw_name) = self.element(&tag, start)?;
                    self.enter(&element)?;
                    self.open.push(raw_name);
                    return Ok(Node::Start(element));
                }
                Event::Empty(tag) => {
                    let (element, _) = self.element(&tag, start)?;
                    self.enter(&element)?;
                    return Ok(Node::Empty(element));
                }
                Event::End(_) => {
                    // quick-xml has checked that this closes the innermost
                    // open element.
                    let raw_name = self.open.pop().unwrap_or_default();
                    return Ok(Node::End { name: local(raw_name), offset: start });
                }
                Event::Text(text) => {
                    if self.open.is_empty() {
                        if let Some(i) = text.bytes().position(|b| !is_xml_space(b)) {
                            return Err(
                                self.error_at(start + i, "text outside the root element; expected only whitespace")
                            );
                        }
                        continue;
                    }
                    return Ok(Node::Text { text: Text::Chars(text), offset: start });
                }
                Event::CData(data) => {
                    if self.open.is_empty() {
                        return Err(self.error_at(start, "CDATA outside the root element; expected only whitespace"));
                    }
                    return Ok(Node::Text { text: Text::CData(data), offset: start });
                }
                Event::GeneralRef(reference) => {
                    if self.open.is_empty() {
                        return Err(
                            self.error_at(start, "reference outside the root element; expected only whitespace")
                        );
                    }
                    let text = self.reference(&reference, start)?;
                    return Ok(Node::Text { text: Text::Reference(text), offset: start });
                }
                Event::DocType(_) => return Err(self.error_at(start, DOCTYPE_REFUSED)),
                Event::Comment(_) | Event::Decl(_) | Event::PI(_) => {}
                Event::Eof => return self.end_of_file(),
            }
        }
    }

    fn end_of_file(&self) -> Result<Node<'a>, Error> {
        if let Some(name) = self.open.last() {
            let name = local(name);
            return Err(self
                .error_at(self.text.len(), format!("unexpected end of file inside `<{name}>`; expected `</{name}>`")));
        }
        if !self.seen_root {
            return Err(self.error_at(self.text.len(), "no root element; expected an XML document"));
        }
        Ok(Node::Eof)
    }

    /// The element of a start or empty tag whose `<` is at `start`, and its
    /// name as written.
    fn element(&mut self, tag: &BytesStart<'_>, start: usize) -> Result<(Element<'a>, &'a str), Error> {
        // The tag between `<` and `>` (or `/>`), borrowed from the text for
        // as long as the text lives rather than as long as the event.
        let Some((content, content_offset)) = self.borrowed(tag) else {
            return Err(self.error_at(start, "quick-xml returned a tag that is not part of the text; expected none"));
        };
        let raw_name = &content[..tag.name().as_ref().len()];
        if !is_name(raw_name) {
            let found = if raw_name.is_empty() { "nothing".to_string() } else { format!("`{raw_name}`") };
            return Err(self.error_at(
                start,
                format!("{found} after `<` where an element name should be; expected an XML name (a letter, `_` or `:` first)"),
            ));
        }
        let name = local(raw_name);
        let mut attrs = std::mem::take(&mut self.spare);
        attrs.clear();
        // Room for the attributes of nearly every Choregraphe element at once.
        attrs.reserve(8);
        // Nearly every tag is plain: read it without quick-xml's attribute
        // iterator; anything else (and every error) takes the general path.
        if plain_attributes(content, raw_name.len(), content_offset, &mut attrs) {
            return Ok((Element { name, offset: start, attrs }, raw_name));
        }
        attrs.clear();
        let mut many: Option<HashSet<&'a str>> = None;
        let mut pairs = Attributes::new(content, raw_name.len());
        // Repeats are checked below, on names without prefix.
        pairs.with_checks(false);
        for pair in pairs {
            let pair = pair.map_err(|e| self.attribute_error(&e, content_offset, name))?;
            let key: &'a str = pair.key.0;
            let key_offset = content_offset + offset_within(content, key);
            let malformed = |offset: usize, what: String| {
                self.error_at(offset, format!("malformed attribute in `<{name}>`: {what}; expected name=\"value\""))
            };
            if !self.text.as_bytes().get(key_offset.wrapping_sub(1)).copied().is_some_and(is_xml_space) {
                return Err(self.error_at(
                    key_offset,
                    format!("malformed attribute in `<{name}>`: no space before it; expected name=\"value\" pairs separated by spaces"),
                ));
            }
            if !is_name(key) {
                return Err(malformed(key_offset, format!("`{key}` is not an attribute name")));
            }
            let Cow::Borrowed(raw_value) = pair.value else {
                return Err(malformed(key_offset, "quick-xml returned a value that is not part of the text".into()));
            };
            let value_offset = content_offset + offset_within(content, raw_value);
            // Most values are plain: no `<`, reference or whitespace to normalise.
            let value = if !raw_value.bytes().any(|b| BYTE_CLASS[usize::from(b)] & VALUE_SPECIAL != 0) {
                Cow::Borrowed(raw_value)
            } else {
                if let Some(i) = memchr::memchr(b'<', raw_value.as_bytes()) {
                    return Err(malformed(value_offset + i, format!("`<` in the value of `{key}` (write `&lt;`)")));
                }
                let value = pair
                    .normalized_value(XmlVersion::Implicit1_0)
                    .map_err(|e| self.value_error(&e, value_offset, key, name))?;
                if let Some(c) = value.chars().find(|&c| !is_xml_char(c)) {
                    return Err(self.error_at(
                        value_offset,
                        format!(
                            "attribute `{key}` of `<{name}>` holds U+{:04X}, a character XML does not allow; expected text without it",
                            u32::from(c)
                        ),
                    ));
                }
                value
            };
            let short = if key.starts_with("xmlns") { key } else { local(key) };
            let repeated = if attrs.len() < FEW_ATTRIBUTES {
                attrs.iter().any(|a| a.name == short)
            } else {
                !many.get_or_insert_with(|| attrs.iter().map(|a| a.name).collect()).insert(short)
            };
            if repeated {
                return Err(self.error_at(
                    key_offset,
                    format!("attribute `{short}` appears twice in `<{name}>`; expected each attribute once"),
                ));
            }
            attrs.push(Attr { name: short, value, offset: value_offset });
        }
        Ok((Element { name, offset: start, attrs }, raw_name))
    }

    /// `part` of an event as a slice of the text, and its offset there.
    fn borrowed(&self, part: &str) -> Option<(&'a str, usize)> {
        let offset = (part.as_ptr() as usize).checked_sub(self.text.as_ptr() as usize)?;
        let slice = self.text.get(offset..offset.checked_add(part.len())?)?;
        (slice.as_ptr() == part.as_ptr()).then_some((slice, offset))
    }

    /// What a reference in text stands for.
    fn reference(&self, reference: &BytesRef<'_>, start: usize) -> Result<Cow<'static, str>, Error> {
        let body: &str = reference;
        if reference.is_char_ref() {
            return match reference.resolve_char_ref() {
                Ok(Some(c)) if is_xml_char(c) => Ok(Cow::Owned(c.to_string())),
                _ => Err(self.error_at(
                    start,
                    format!("bad character reference `&{body};`; expected the code of a character XML allows"),
                )),
            };
        }
        match resolve_predefined_entity(body) {
            Some(text) => Ok(Cow::Borrowed(text)),
            None => Err(self.error_at(start, format!("unknown entity `&{body};`; {UNKNOWN_ENTITY}"))),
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
        if self.open.len() >= MAX_DEPTH {
            return Err(self.error_at(
                element.offset,
                format!("elements nested more than {MAX_DEPTH} levels deep; refusing the file"),
            ));
        }
        Ok(())
    }

    /// A quick-xml error as one line at the place quick-xml names.
    fn parse_error(&self, err: &XmlError) -> Error {
        let at = self.skipped + to_usize(self.reader.error_position());
        let unterminated = |what: &str, terminator: &str| {
            format!("unterminated {what}; expected `{terminator}` before the end of the file")
        };
        let message = match err {
            XmlError::Syntax(syntax) => match syntax {
                SyntaxError::InvalidBangMarkup => {
                    "unknown `<!` markup; expected a comment `<!-- … -->` or `<![CDATA[ … ]]>`".to_string()
                }
                SyntaxError::UnclosedPI => unterminated("processing instruction", "?>"),
                SyntaxError::UnclosedXmlDecl => unterminated("XML declaration", "?>"),
                SyntaxError::UnclosedComment => unterminated("comment", "-->"),
                SyntaxError::UnclosedCData => unterminated("CDATA section", "]]>"),
                SyntaxError::UnclosedDoctype => DOCTYPE_REFUSED.to_string(),
                SyntaxError::UnclosedTag => {
                    format!("unexpected end of file inside the tag `<{}`; expected `>` or `/>`", self.tag_name_at(at))
                }
                SyntaxError::UnclosedSingleQuotedAttributeValue => return self.unclosed_value(at, b'\''),
                SyntaxError::UnclosedDoubleQuotedAttributeValue => return self.unclosed_value(at, b'"'),
            },
            XmlError::IllFormed(ill) => match ill {
                IllFormedError::MismatchedEndTag { expected, found } => {
                    format!("end tag `</{found}>` does not match the open `<{expected}>`; expected `</{expected}>`")
                }
                IllFormedError::UnmatchedEndTag(name) => {
                    format!("end tag `</{name}>` without a start tag; expected none")
                }
                IllFormedError::MissingEndTag(name) => {
                    format!("unexpected end of file inside `<{name}>`; expected `</{name}>`")
                }
                IllFormedError::UnclosedReference => LONE_AMPERSAND.to_string(),
                IllFormedError::MissingDoctypeName => DOCTYPE_REFUSED.to_string(),
                other => format!("malformed XML ({}); expected well-formed XML", one_line(&other.to_string())),
            },
            other => format!("malformed XML ({}); expected well-formed XML", one_line(&other.to_string())),
        };
        self.error_at(at, message)
    }

    /// A malformed attribute found by quick-xml in the tag whose content
    /// (after `<`) starts at `content_offset`.
    fn attribute_error(&self, err: &AttrError, content_offset: usize, element: &str) -> Error {
        let (at, what) = match err {
            AttrError::ExpectedEq(at) => (*at, "a name without `=` and value".to_string()),
            AttrError::ExpectedValue(at) => (*at, "`=` without a value".to_string()),
            AttrError::UnquotedValue(at) => (*at, "a value that is not quoted".to_string()),
            AttrError::ExpectedQuote(at, quote) => (*at, format!("a value without its closing {}", char::from(*quote))),
            AttrError::Duplicated(at, _) => (*at, "an attribute given twice".to_string()),
        };
        self.error_at(
            content_offset + at,
            format!("malformed attribute in `<{element}>`: {what}; expected name=\"value\" pairs separated by spaces"),
        )
    }

    /// A reference in the value (at `value_offset`) of attribute `name` that
    /// quick-xml could not resolve.
    fn value_error(&self, err: &XmlError, value_offset: usize, name: &str, element: &str) -> Error {
        let (at, what) = match err {
            XmlError::Escape(EscapeError::UnrecognizedEntity(range, entity)) => {
                (range.start.saturating_sub(1), format!("unknown entity `&{entity};`; {UNKNOWN_ENTITY}"))
            }
            XmlError::Escape(EscapeError::UnterminatedEntity(range)) => (range.start, LONE_AMPERSAND.to_string()),
            XmlError::Escape(EscapeError::InvalidCharRef(why)) => {
                (0, format!("bad character reference ({why}); expected the code of a character XML allows"))
            }
            other => (
                0,
                format!("{}; expected predefined entities and character references only", one_line(&other.to_string())),
            ),
        };
        self.error_at(value_offset + at, format!("attribute `{name}` of `<{element}>`: {what}"))
    }

    /// The end of the file inside a value quoted with `quote` in the tag
    /// whose `<` is at `at`: the value runs to the end of the file, so its
    /// opening quote is the last `quote` in the text, and the attribute's
    /// name stands before the `=` before it.
    fn unclosed_value(&self, at: usize, quote: u8) -> Error {
        let tag = self.text.get(at..).unwrap_or_default();
        let element = local(&self.tag_name_at(at)).to_string();
        let Some(open) = memchr::memrchr(quote, tag.as_bytes()) else {
            return self.error_at(
                at,
                format!("unexpected end of file in an attribute value of `<{element}>`; expected a closing quote"),
            );
        };
        let name = tag[..open].trim_end_matches(|c: char| c.is_ascii_whitespace());
        let name = name.strip_suffix('=').unwrap_or(name).trim_end_matches(|c: char| c.is_ascii_whitespace());
        let start = name.rfind(|c: char| c.is_ascii_whitespace()).map_or(0, |i| i + 1);
        let name = local(&name[start..]);
        self.error_at(
            at + open + 1,
            format!(
                "unexpected end of file in the value of attribute `{name}` of `<{element}>`; expected a closing quote"
            ),
        )
    }

    /// The start of the name of the tag whose `<` is at `at`, for messages.
    fn tag_name_at(&self, at: usize) -> String {
        let rest = self.text.get(at + 1..).unwrap_or_default();
        rest.chars().take_while(|&c| !c.is_whitespace() && c != '/' && c != '>').take(64).collect()
    }
}
