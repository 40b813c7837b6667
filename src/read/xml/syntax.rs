//! XML's character and name rules (whitespace, characters, names, a byte
//! class table for the fast paths), the fast path for a tag whose
//! attributes are all plain, and small helpers on names and offsets.

use std::borrow::Cow;

use super::{Attr, FEW_ATTRIBUTES};

/// Reads the attributes of a tag's `content` (the text between `<` and `>`
/// or `/>`, at `content_offset` in the text) after its name (`from` bytes)
/// onto `attrs`, if they are all plain: whitespace, an ASCII XML name, `=`
/// right after it, a quoted value without `<`, references, tabs or line
/// breaks, no attribute twice, at most [`FEW_ATTRIBUTES`]. Returns `false`
/// at the first thing that is not (`attrs` then holds a part): the general
/// path of [`XmlReader::element`] reads such a tag, reports its errors, and
/// gives what this would have given for a plain one.
pub(super) fn plain_attributes<'a>(
    content: &'a str,
    from: usize,
    content_offset: usize,
    attrs: &mut Vec<Attr<'a>>,
) -> bool {
    let bytes = content.as_bytes();
    let class = |i: usize| BYTE_CLASS[usize::from(bytes[i])];
    let mut i = from;
    loop {
        let space = i;
        while i < bytes.len() && is_xml_space(bytes[i]) {
            i += 1;
        }
        if i == bytes.len() {
            return true;
        }
        // An attribute not preceded by whitespace, or a name that is not
        // plain ASCII.
        if i == space || class(i) & NAME_START == 0 || class(i) & NON_ASCII != 0 {
            return false;
        }
        let key_start = i;
        i += 1;
        while i < bytes.len() && class(i) & NAME_PART != 0 && class(i) & NON_ASCII == 0 {
            i += 1;
        }
        if bytes.get(i) != Some(&b'=') {
            return false;
        }
        let key = &content[key_start..i];
        i += 1;
        let quote = match bytes.get(i) {
            Some(&q) if q == b'"' || q == b'\'' => q,
            _ => return false,
        };
        i += 1;
        let Some(length) = memchr::memchr(quote, &bytes[i..]) else { return false };
        let value = &content[i..i + length];
        if value.bytes().any(|b| BYTE_CLASS[usize::from(b)] & VALUE_SPECIAL != 0) {
            return false;
        }
        let short = if key.starts_with("xmlns") { key } else { local(key) };
        if attrs.len() >= FEW_ATTRIBUTES || attrs.iter().any(|a| a.name == short) {
            return false;
        }
        attrs.push(Attr { name: short, value: Cow::Borrowed(value), offset: content_offset + i });
        i += length + 1;
    }
}

/// Byte offset of `part` inside `whole`, which it was sliced from.
pub(super) fn offset_within(whole: &str, part: &str) -> usize {
    (part.as_ptr() as usize).saturating_sub(whole.as_ptr() as usize).min(whole.len())
}

pub(super) fn to_usize(position: u64) -> usize {
    usize::try_from(position).unwrap_or(usize::MAX)
}

/// XML's whitespace (production `S`).
pub(super) fn is_xml_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r')
}

/// Whether XML 1.0 allows `c` in a document (production `Char`).
pub(super) fn is_xml_char(c: char) -> bool {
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

/// [`BYTE_CLASS`] bits: may start a name, may continue one, part of a
/// non-ASCII character (decided by [`is_name_start`] and [`is_name_char`]),
/// and special in an attribute value (`<`, `&`, tab, newline, return).
const NAME_START: u8 = 1;
const NAME_PART: u8 = 2;
const NON_ASCII: u8 = 4;
pub(super) const VALUE_SPECIAL: u8 = 8;

/// What each byte may be; see the bits above.
pub(super) const BYTE_CLASS: [u8; 256] = {
    let mut table = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        let b = i as u8;
        table[i] = if b >= 0x80 {
            NAME_START | NAME_PART | NON_ASCII
        } else if b.is_ascii_alphabetic() || b == b'_' || b == b':' {
            NAME_START | NAME_PART
        } else if b.is_ascii_digit() || b == b'-' || b == b'.' {
            NAME_PART
        } else if matches!(b, b'<' | b'&' | b'\t' | b'\n' | b'\r') {
            VALUE_SPECIAL
        } else {
            0
        };
        i += 1;
    }
    table
};

/// Whether `name` is an XML name (production `Name`); ASCII names, all of
/// Choregraphe's, by table without decoding characters.
pub(super) fn is_name(name: &str) -> bool {
    let bytes = name.as_bytes();
    let Some(&first) = bytes.first() else { return false };
    let mut classes = BYTE_CLASS[usize::from(first)];
    if classes & NAME_START == 0 {
        return false;
    }
    for &b in &bytes[1..] {
        let class = BYTE_CLASS[usize::from(b)];
        if class & NAME_PART == 0 {
            return false;
        }
        classes |= class;
    }
    if classes & NON_ASCII == 0 {
        return true;
    }
    let mut chars = name.chars();
    chars.next().is_some_and(is_name_start) && chars.all(is_name_char)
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
pub(super) fn local(name: &str) -> &str {
    match name.bytes().position(|b| b == b':') {
        Some(i) => &name[i + 1..],
        None => name,
    }
}
