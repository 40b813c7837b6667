//! A guarded XML pull parser, shared by the Choregraphe readers (`.xar`,
//! `.pml`, `.xap`). (The writers use quick-xml; reading is done here, by
//! hand, because Choregraphe files are large runs of small elements and a
//! scanner that only borrows from the text reads them several times faster:
//! docs/performance.md.)
//!
//! It checks what XML 1.0 requires of a well-formed document (names, quoted
//! attribute values without `<`, each attribute once, matching end tags,
//! references) and adds what every reader needs:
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
//!
//! Not checked, because no reader's result depends on them: control
//! characters XML forbids in text, `]]>` in text, `--` inside comments, and
//! where the XML declaration stands.

use std::borrow::Cow;

use crate::error::{Error, Location};

/// Deepest element nesting accepted. Real Choregraphe files nest a few dozen
/// levels (a box in a diagram in a keyframe in a layer in a timeline in a
/// box adds six per level of boxes).
pub const MAX_DEPTH: usize = 256;

/// One attribute of an element, borrowed from the text where it can be.
#[derive(Debug, Clone)]
pub(crate) struct Attr<'a> {
    /// The name without namespace prefix (`xmlns` stays `xmlns`).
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
    Text { text: Text<'a>, offset: usize },
    /// The end of the document (every element closed).
    Eof,
}

/// A piece of character data; [`Text::get`] gives it with XML's
/// end-of-line handling done, which costs nothing until asked for (most
/// readers skip the indentation between elements).
#[derive(Debug)]
pub(crate) enum Text<'a> {
    /// Text or the body of a CDATA section, as written.
    Raw(&'a str),
    /// What a reference stands for.
    Resolved(Cow<'static, str>),
}

impl<'a> Text<'a> {
    /// The text, `\r\n` and lone `\r` turned into `\n`.
    pub fn get(&self) -> Cow<'a, str> {
        match self {
            Text::Raw(raw) => normalise_newlines(raw),
            Text::Resolved(text) => text.clone(),
        }
    }
}

/// The guarded pull parser. See the module documentation.
pub(crate) struct Scanner<'a> {
    text: &'a str,
    bytes: &'a [u8],
    /// Byte offset of the next unread character.
    pos: usize,
    origin: &'a str,
    /// Names of the open elements, as written (prefix included).
    open: Vec<&'a str>,
    seen_root: bool,
}

impl<'a> Scanner<'a> {
    /// A scanner over `text`, which came from `origin` (a file name used in
    /// error messages).
    pub fn new(text: &'a str, origin: &'a str) -> Scanner<'a> {
        let pos = if text.starts_with('\u{feff}') { '\u{feff}'.len_utf8() } else { 0 };
        Scanner { text, bytes: text.as_bytes(), pos, origin, open: Vec::new(), seen_root: false }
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

    /// The next node, skipping comments, processing instructions and the
    /// XML declaration.
    pub fn next(&mut self) -> Result<Node<'a>, Error> {
        loop {
            let start = self.pos;
            if start >= self.bytes.len() {
                return self.end_of_file();
            }
            match self.bytes[start] {
                b'<' => {
                    if let Some(node) = self.markup(start)? {
                        return Ok(node);
                    }
                }
                b'&' => {
                    if self.open.is_empty() {
                        return Err(
                            self.error_at(start, "reference outside the root element; expected only whitespace")
                        );
                    }
                    let (text, after) = self.reference(start).map_err(|what| self.error_at(start, what))?;
                    self.pos = after;
                    return Ok(Node::Text { text: Text::Resolved(text), offset: start });
                }
                _ => {
                    let end = memchr::memchr2(b'<', b'&', &self.bytes[start..]).map_or(self.bytes.len(), |i| start + i);
                    self.pos = end;
                    let raw = &self.text[start..end];
                    if self.open.is_empty() {
                        if let Some(bad) = raw.find(|c: char| !c.is_whitespace()) {
                            return Err(
                                self.error_at(start + bad, "text outside the root element; expected only whitespace")
                            );
                        }
                        continue;
                    }
                    return Ok(Node::Text { text: Text::Raw(raw), offset: start });
                }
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

    /// Whether the text at `at` starts with `prefix`.
    fn looking_at(&self, at: usize, prefix: &str) -> bool {
        self.bytes.get(at..at + prefix.len()) == Some(prefix.as_bytes())
    }

    /// The offset just past the first `terminator` at or after `from`, or an
    /// error naming the unterminated `what` that began at `start`.
    fn skip_past(&self, from: usize, terminator: &str, start: usize, what: &str) -> Result<usize, Error> {
        memchr::memmem::find(&self.bytes[from..], terminator.as_bytes())
            .map(|i| from + i + terminator.len())
            .ok_or_else(|| {
                self.error_at(start, format!("unterminated {what}; expected `{terminator}` before the end of the file"))
            })
    }

    /// Markup starting with the `<` at `start`: `None` for what is skipped.
    fn markup(&mut self, start: usize) -> Result<Option<Node<'a>>, Error> {
        match self.bytes.get(start + 1) {
            Some(b'/') => self.end_tag(start).map(Some),
            Some(b'?') => {
                self.pos = self.skip_past(start + 2, "?>", start, "processing instruction or XML declaration")?;
                Ok(None)
            }
            Some(b'!') => {
                if self.looking_at(start, "<!--") {
                    self.pos = self.skip_past(start + 4, "-->", start, "comment")?;
                    Ok(None)
                } else if self.looking_at(start, "<![CDATA[") {
                    let body = start + "<![CDATA[".len();
                    let after = self.skip_past(body, "]]>", start, "CDATA section")?;
                    self.pos = after;
                    if self.open.is_empty() {
                        return Err(self.error_at(start, "CDATA outside the root element; expected only whitespace"));
                    }
                    Ok(Some(Node::Text { text: Text::Raw(&self.text[body..after - 3]), offset: start }))
                } else if self.looking_at(start, "<!DOCTYPE") {
                    Err(self.error_at(
                        start,
                        "document type declaration (`<!DOCTYPE …>`) refused: it can declare entities that expand without bound; expected none (Choregraphe files have none)",
                    ))
                } else {
                    Err(self
                        .error_at(start, "unknown `<!` markup; expected a comment `<!-- … -->` or `<![CDATA[ … ]]>`"))
                }
            }
            _ => self.start_tag(start).map(Some),
        }
    }

    /// The name starting at `at` (an error if there is none) and the offset
    /// after it.
    fn name_at(&self, at: usize, what: &str) -> Result<(&'a str, usize), Error> {
        let end = name_end(self.text, at);
        if end == at {
            let found = match self.text[at..].chars().next() {
                Some(c) => format!("`{c}`"),
                None => "the end of the file".to_string(),
            };
            return Err(self.error_at(at, format!("{found} where {what} should start; expected an XML name")));
        }
        Ok((&self.text[at..end], end))
    }

    fn skip_whitespace(&self, mut at: usize) -> usize {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.bytes.get(at) {
            at += 1;
        }
        at
    }

    fn end_tag(&mut self, start: usize) -> Result<Node<'a>, Error> {
        let (raw, after) = self.name_at(start + 2, "the name of an end tag")?;
        let close = self.skip_whitespace(after);
        if self.bytes.get(close) != Some(&b'>') {
            return Err(self.error_at(close, format!("malformed end tag `</{raw}`; expected `>`")));
        }
        match self.open.last() {
            Some(open) if *open == raw => {}
            Some(open) => {
                return Err(self.error_at(
                    start,
                    format!("end tag `</{raw}>` does not match the open `<{open}>`; expected `</{open}>`"),
                ));
            }
            None => {
                return Err(self.error_at(start, format!("end tag `</{raw}>` without a start tag; expected none")));
            }
        }
        self.open.pop();
        self.pos = close + 1;
        Ok(Node::End { name: local(raw), offset: start })
    }

    fn start_tag(&mut self, start: usize) -> Result<Node<'a>, Error> {
        let (raw, mut at) = self.name_at(start + 1, "an element name")?;
        let name = local(raw);
        // Room for the attributes of nearly every Choregraphe element at once.
        let mut attrs: Vec<Attr<'a>> = Vec::with_capacity(8);
        loop {
            let spaced = self.skip_whitespace(at);
            match self.bytes.get(spaced) {
                Some(b'>') => {
                    self.pos = spaced + 1;
                    let element = Element { name, offset: start, attrs };
                    self.enter(&element)?;
                    self.open.push(raw);
                    return Ok(Node::Start(element));
                }
                Some(b'/') if self.bytes.get(spaced + 1) == Some(&b'>') => {
                    self.pos = spaced + 2;
                    let element = Element { name, offset: start, attrs };
                    self.enter(&element)?;
                    return Ok(Node::Empty(element));
                }
                None => {
                    return Err(self.error_at(
                        start,
                        format!("unexpected end of file inside the tag `<{name}`; expected `>` or `/>`"),
                    ));
                }
                Some(_) if spaced == at => {
                    return Err(self.error_at(
                        at,
                        format!("malformed attribute in `<{name}>`: no space before it; expected name=\"value\" pairs separated by spaces"),
                    ));
                }
                Some(_) => {
                    let attr = self.attribute(spaced, name)?;
                    at = attr.1;
                    let attr = attr.0;
                    if attrs.iter().any(|a| a.name == attr.name) {
                        return Err(self.error_at(
                            attr.offset,
                            format!(
                                "attribute `{}` appears twice in `<{name}>`; expected each attribute once",
                                attr.name
                            ),
                        ));
                    }
                    attrs.push(attr);
                }
            }
        }
    }

    /// The attribute starting at `at` inside `<element`, and the offset after
    /// its closing quote.
    fn attribute(&self, at: usize, element: &str) -> Result<(Attr<'a>, usize), Error> {
        let malformed = |offset: usize, what: String| {
            self.error_at(offset, format!("malformed attribute in `<{element}>`: {what}; expected name=\"value\""))
        };
        let end = name_end(self.text, at);
        if end == at {
            let c = self.text[at..].chars().next().unwrap_or(' ');
            return Err(malformed(at, format!("`{c}` where an attribute name should start")));
        }
        let raw = &self.text[at..end];
        let name = if raw.starts_with("xmlns") { raw } else { local(raw) };
        let eq = self.skip_whitespace(end);
        if self.bytes.get(eq) != Some(&b'=') {
            return Err(malformed(eq, format!("`{raw}` has no `=` and value")));
        }
        let open = self.skip_whitespace(eq + 1);
        let quote = match self.bytes.get(open) {
            Some(&q @ (b'"' | b'\'')) => q,
            _ => return Err(malformed(open, format!("the value of `{raw}` is not quoted"))),
        };
        let value_start = open + 1;
        let mut special = false;
        let mut i = value_start;
        loop {
            match self.bytes.get(i) {
                Some(&b) if b == quote => break,
                Some(b'<') => {
                    return Err(malformed(i, format!("`<` in the value of `{raw}` (write `&lt;`)")));
                }
                Some(b'&' | b'\t' | b'\n' | b'\r') => special = true,
                Some(_) => {}
                None => {
                    return Err(self.error_at(
                        value_start,
                        format!("unexpected end of file in the value of attribute `{raw}` of `<{element}>`; expected a closing quote"),
                    ));
                }
            }
            i += 1;
        }
        let raw_value = &self.text[value_start..i];
        let value = if special {
            Cow::Owned(self.normalise_attribute(raw_value, value_start, raw, element)?)
        } else {
            Cow::Borrowed(raw_value)
        };
        Ok((Attr { name, value, offset: value_start }, i + 1))
    }

    /// An attribute value with references resolved and each tab, newline
    /// and carriage return (a `\r\n` pair counting once) turned into a space.
    fn normalise_attribute(&self, raw: &str, offset: usize, name: &str, element: &str) -> Result<String, Error> {
        let mut out = String::with_capacity(raw.len());
        let mut rest = raw;
        while let Some(i) = rest.find(['&', '\t', '\n', '\r']) {
            out.push_str(&rest[..i]);
            let at = offset + (raw.len() - rest.len()) + i;
            match rest.as_bytes()[i] {
                b'&' => {
                    let (text, after) = self
                        .reference(at)
                        .map_err(|what| self.error_at(at, format!("attribute `{name}` of `<{element}>`: {what}")))?;
                    out.push_str(&text);
                    rest = &raw[after - offset..];
                }
                b'\r' if rest.as_bytes().get(i + 1) == Some(&b'\n') => {
                    out.push(' ');
                    rest = &rest[i + 2..];
                }
                _ => {
                    out.push(' ');
                    rest = &rest[i + 1..];
                }
            }
        }
        out.push_str(rest);
        Ok(out)
    }

    /// The reference starting with the `&` at `start`: its text and the
    /// offset after its `;`, or what is wrong with it.
    fn reference(&self, start: usize) -> Result<(Cow<'static, str>, usize), String> {
        // The longest valid reference is `&#x10FFFF;` or `&#1114111;`.
        let window = &self.bytes[start + 1..self.bytes.len().min(start + 12)];
        let Some(semi) = memchr::memchr(b';', window) else {
            return Err(
                "`&` that starts no reference; expected `&amp;`, another predefined entity or a character reference"
                    .to_string(),
            );
        };
        let body = &self.text[start + 1..start + 1 + semi];
        let after = start + semi + 2;
        let resolved = match body {
            "amp" => Cow::Borrowed("&"),
            "lt" => Cow::Borrowed("<"),
            "gt" => Cow::Borrowed(">"),
            "quot" => Cow::Borrowed("\""),
            "apos" => Cow::Borrowed("'"),
            _ if body.starts_with('#') => {
                let code = match body.strip_prefix("#x") {
                    Some(hex) => u32::from_str_radix(hex, 16).ok().filter(|_| !hex.starts_with('+')),
                    None => body[1..].parse::<u32>().ok().filter(|_| !body[1..].starts_with('+')),
                };
                match code.and_then(char::from_u32).filter(|&c| is_xml_char(c)) {
                    Some(c) => Cow::Owned(c.to_string()),
                    None => {
                        return Err(format!(
                            "bad character reference `&{body};`; expected the code of a character XML allows"
                        ));
                    }
                }
            }
            _ => {
                return Err(format!(
                    "unknown entity `&{body};`; expected one of &amp; &lt; &gt; &quot; &apos; or a character reference"
                ));
            }
        };
        Ok((resolved, after))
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
}

/// Whether XML 1.0 allows `c` in a document (production `Char`).
fn is_xml_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{d7ff}' | '\u{e000}'..='\u{fffd}' | '\u{10000}'..)
}

/// Whether `c` may start an XML name (production `NameStartChar`).
fn is_name_start(c: char) -> bool {
    matches!(c,
        ':' | 'A'..='Z' | '_' | 'a'..='z'
        | '\u{c0}'..='\u{d6}' | '\u{d8}'..='\u{f6}' | '\u{f8}'..='\u{2ff}' | '\u{370}'..='\u{37d}'
        | '\u{37f}'..='\u{1fff}' | '\u{200c}'..='\u{200d}' | '\u{2070}'..='\u{218f}'
        | '\u{2c00}'..='\u{2fef}' | '\u{3001}'..='\u{d7ff}' | '\u{f900}'..='\u{fdcf}'
        | '\u{fdf0}'..='\u{fffd}' | '\u{10000}'..='\u{effff}')
}

/// Whether `c` may continue an XML name (production `NameChar`).
fn is_name_char(c: char) -> bool {
    is_name_start(c) || matches!(c, '-' | '.' | '0'..='9' | '\u{b7}' | '\u{300}'..='\u{36f}' | '\u{203f}'..='\u{2040}')
}

/// ASCII bytes that may start a name (1), only continue one (2), or end
/// one (0); bytes from 0x80 on are parts of non-ASCII characters (3).
const NAME_BYTES: [u8; 256] = {
    let mut table = [0u8; 256];
    let mut b = 0;
    while b < 256 {
        let c = b as u8;
        table[b] = if c >= 0x80 {
            3
        } else if c.is_ascii_alphabetic() || c == b'_' || c == b':' {
            1
        } else if c.is_ascii_digit() || c == b'-' || c == b'.' {
            2
        } else {
            0
        };
        b += 1;
    }
    table
};

/// The end of the XML name starting at `at` in `text` (`at` itself if none
/// starts there).
fn name_end(text: &str, at: usize) -> usize {
    let bytes = text.as_bytes();
    // ASCII names (all of Choregraphe's) without decoding characters.
    match bytes.get(at).map(|&b| NAME_BYTES[usize::from(b)]) {
        Some(1) => {}
        Some(3) => return name_end_unicode(text, at, at),
        _ => return at,
    }
    let mut i = at + 1;
    while let Some(&b) = bytes.get(i) {
        match NAME_BYTES[usize::from(b)] {
            1 | 2 => i += 1,
            3 => return name_end_unicode(text, at, i),
            _ => return i,
        }
    }
    i
}

/// [`name_end`] from `i` on, character by character.
fn name_end_unicode(text: &str, at: usize, mut i: usize) -> usize {
    for c in text[i..].chars() {
        let ok = if i == at { is_name_start(c) } else { is_name_char(c) };
        if !ok {
            break;
        }
        i += c.len_utf8();
    }
    i
}

/// Text with XML's end-of-line handling: `\r\n` and a lone `\r` become
/// `\n` (borrowed when there is no `\r`).
fn normalise_newlines(text: &str) -> Cow<'_, str> {
    // Mostly short runs of indentation between tags: a plain loop wins.
    let has_cr = if text.len() < 64 {
        text.bytes().any(|b| b == b'\r')
    } else {
        memchr::memchr(b'\r', text.as_bytes()).is_some()
    };
    if !has_cr {
        return Cow::Borrowed(text);
    }
    Cow::Owned(text.replace("\r\n", "\n").replace('\r', "\n"))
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
                Node::Text { text, .. } => Some(text.get().into_owned()),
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
    fn malformed_markup_is_named() {
        let cases = [
            ("<a><!-- open", "t.xml:1:4: unterminated comment; expected `-->`"),
            ("<a><![CDATA[x</a>", "t.xml:1:4: unterminated CDATA section; expected `]]>`"),
            ("<a><?pi", "t.xml:1:4: unterminated processing instruction"),
            ("<a><!ELEMENT a></a>", "t.xml:1:4: unknown `<!` markup"),
            ("<a v=\"x<y\"/>", "t.xml:1:8: malformed attribute in `<a>`: `<` in the value of `v`"),
            ("<a v=\"1\"w=\"2\"/>", "t.xml:1:9: malformed attribute in `<a>`: no space before it"),
            ("<a v/>", "t.xml:1:5: malformed attribute in `<a>`: `v` has no `=` and value"),
            ("<a v=1/>", "t.xml:1:6: malformed attribute in `<a>`: the value of `v` is not quoted"),
            ("<a v=\"1", "t.xml:1:7: unexpected end of file in the value of attribute `v` of `<a>`"),
            ("<a", "t.xml:1:1: unexpected end of file inside the tag `<a`"),
            ("<a>&#0;</a>", "t.xml:1:4: bad character reference `&#0;`"),
            ("<a>&#xD800;</a>", "t.xml:1:4: bad character reference `&#xD800;`"),
            ("<a>&#x+41;</a>", "t.xml:1:4: bad character reference"),
            ("<a>& b</a>", "t.xml:1:4: `&` that starts no reference"),
            ("<a v='&#1;'/>", "t.xml:1:7: attribute `v` of `<a>`: bad character reference `&#1;`"),
            ("</a>", "t.xml:1:1: end tag `</a>` without a start tag"),
            ("<a></a >x", "t.xml:1:9: text outside the root element"),
            ("<a></a x>", "t.xml:1:8: malformed end tag `</a`; expected `>`"),
            ("<1a/>", "t.xml:1:2: `1` where an element name should start"),
            ("<p:a></q:a>", "t.xml:1:6: end tag `</q:a>` does not match the open `<p:a>`"),
        ];
        for (text, expected) in cases {
            let err = all(text).unwrap_err().to_string();
            assert!(err.starts_with(expected), "{text:?}: {err}");
        }
    }

    #[test]
    fn newlines_and_whitespace_are_normalised() {
        let nodes = all("<a v=\"1\r\n2\t3\n4\">x\r\ny\rz<![CDATA[p\r\nq]]></a>").unwrap();
        let Node::Start(a) = &nodes[0] else { panic!() };
        assert_eq!(a.attr("v").unwrap().value, "1 2 3 4");
        let text: Vec<String> = nodes
            .iter()
            .filter_map(|n| match n {
                Node::Text { text, .. } => Some(text.get().into_owned()),
                _ => None,
            })
            .collect();
        assert_eq!(text, ["x\ny\nz", "p\nq"]);
    }

    #[test]
    fn names_follow_the_xml_rules() {
        let nodes = all("<données ü.x-1='v' _a:b='w'><é/></données>").unwrap();
        let Node::Start(a) = &nodes[0] else { panic!() };
        assert_eq!(a.name, "données");
        assert_eq!(a.attr("ü.x-1").unwrap().value, "v");
        assert_eq!(a.attr("b").unwrap().value, "w");
        let Node::Empty(e) = &nodes[1] else { panic!("{nodes:?}") };
        assert_eq!(e.name, "é");
        assert!(all("<a\u{d7}/>").is_err(), "× is not a name character");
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
