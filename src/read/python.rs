//! Choregraphe "Export to Python" reader (formats.md §2, §7.3).
//!
//! [`read()`] finds the `names`/`times`/`keys` statements of Choregraphe's
//! Bezier and simplified Python exports and turns each export into a
//! [`Timeline`]. The file is **never executed**: a small literal-list
//! grammar reads exactly these statements, and every other line (imports,
//! footers, functions, prints) is skipped without being interpreted.
//!
//! ```text
//! reset   := ("names" | "times" | "keys") "=" ("list" "(" ")" | "[" "]")
//! append  := "names" "." "append" "(" string ")"
//!          | "times" "." "append" "(" "[" number { "," number } [","] "]" ")"
//!          | "keys"  "." "append" "(" "[" key { "," key } [","] "]" ")"     each followed by an optional ";"
//! key     := number                                                 (simplified export)
//!          | "[" number "," handle "," handle [","] "]"              (Bezier export)
//! handle  := "[" type "," number "," number [","] "]"                type: 0, 1, 2 or 3
//! number  := ["+" | "-"] (digits ["." [digits]] | "." digits) [("e" | "E") ["+" | "-"] digits]
//! string  := ["u" | "U"] ('"' chars '"' | "'" chars "'")             no escapes, one line
//! ```
//!
//! Whitespace, line breaks and `#` comments may stand between the tokens of
//! a statement's parentheses, as Python allows.
//!
//! # Variants accepted
//!
//! Both number styles (`%g` of Choregraphe 2.x, `%.5f` of older versions),
//! with or without a space after `[`; handle type codes 0-3 (anything else
//! is an error); an optional `from naoqi import ALProxy`; an edited, missing
//! or Python-2-only footer; blocks indented inside a `def name():` that ends
//! with `return names, times, keys` (the function's name becomes the
//! [`Item`]'s name); trailing `;`; comments; LF, CRLF or bare CR line
//! endings; `names = list()` or `names = []`; a UTF-8 byte-order mark.
//!
//! A `names = list()` (or any reset of the three lists) after appends
//! starts a new export, so one file may hold several; each becomes an
//! [`Item`]. A statement that starts like one of ours (`names.`, `times =`,
//! `keys[`...) but does not follow the grammar is an error, never skipped.
//!
//! # What the reader infers
//!
//! * **fps**: 25 if every time is a whole number of 25 fps frames, else
//!   the smallest of 10, 12, 15, 20, 24, 30, 50, 60 and 100 that fits, else
//!   25 with a warning.
//! * **start_frame**: Choregraphe's exporter gives a curve's first key the
//!   left handle `dt = -(t0 + start_frame / fps) / 3` (formats.md §2.6), so
//!   `start_frame = (-3 dt - t0) fps`, rounded; the curves vote, and 0 is
//!   used when no first key has a left handle (and for simplified exports).
//! * **units**: `LHand` and `RHand` curves are [`CurveUnit::Ratio`], all
//!   others [`CurveUnit::Radian`].
//! * **handles of simplified exports**: the file has none, so they are
//!   rebuilt with Choregraphe's automatic-tangent rule
//!   ([`Curve::rebuild_auto_handles`], virtual frame 0, start frame 0) and
//!   a warning says so. ALMotion's own interpolation of a simplified export
//!   is not public (formats.md §3.5); the rebuilt curve is the one
//!   Choregraphe would show for the same keys.
//!
//! # Checks
//!
//! Errors (one line, `file:line:column: what; what was expected`): as many
//! names, times and keys appends per export; as many keys as times per
//! joint; at least one key per joint; one joint per block; key shapes, and
//! all keys of a file in one form that agrees with the header; finite
//! numbers; times from 0 on and strictly increasing; left handles with
//! `dt <= 0`, right handles with `dt >= 0`. Warnings: a first key at time 0,
//! handles that overlap within a segment (ALMath's time axis then stops
//! being monotonic), hand values outside 0..1.
//!
//! # Limits
//!
//! The scan is a single forward pass over the text with no recursion on
//! the input, so a long line or deep nesting costs linear time and
//! constant stack; lists nest at most three deep by construction. At most
//! [`MAX_ENTRIES`] appends and list items are read from one file, and joint
//! names are at most [`MAX_NAME_CHARS`] characters.

use std::cell::Cell;
use std::collections::HashMap;

use crate::error::{Error, Location};
use crate::read::{InputFormat, Item, ReadMotion};
use crate::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

/// The most appends and list items (times, keys) read from one file.
pub const MAX_ENTRIES: usize = 1_000_000;

/// The longest joint name accepted, characters.
pub const MAX_NAME_CHARS: usize = 100;

/// The most warnings reported for one file; the rest are counted.
const MAX_WARNINGS: usize = 50;

/// Frame rates tried after 25 fps, smallest first.
const OTHER_FPS: [u32; 9] = [10, 12, 15, 20, 24, 30, 50, 60, 100];

/// Reads every Choregraphe Python export in `text`; `origin` names the
/// file in messages.
pub fn read(text: &str, origin: &str) -> Result<ReadMotion, Error> {
    let mut parser = Parser::new(text, origin);
    parser.run()?;
    parser.finish()
}

/// The frame rate the keys' times fit: 25 fps if every time is a whole
/// number of 25 fps frames, else the smallest of [`OTHER_FPS`] that fits,
/// else `None` (the reader then assumes 25 with a warning).
pub fn frame_rate(curves: &[Curve]) -> Option<u32> {
    let fits = |fps: u32| {
        let fps = f64::from(fps);
        curves.iter().flat_map(|c| &c.keys).all(|k| {
            let frames = k.time_s * fps;
            (frames - frames.round()).abs() <= (1e-3_f64).max(frames.abs() * 6e-6)
        })
    };
    std::iter::once(25).chain(OTHER_FPS).find(|&f| fits(f))
}

/// Bezier keys or plain values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Form {
    Bezier,
    Simplified,
}

impl Form {
    fn describe(self) -> &'static str {
        match self {
            Form::Bezier => "Bezier keys `[value, [type, dt, dv], [type, dt, dv]]`",
            Form::Simplified => "plain numbers (a simplified export)",
        }
    }

    fn header_word(self) -> &'static str {
        match self {
            Form::Bezier => "bezier",
            Form::Simplified => "simplified",
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct RawHandle {
    interpolation: Interpolation,
    dt_s: f64,
    dv: f64,
}

#[derive(Debug, Clone, Copy)]
struct RawKey {
    value: f64,
    left: RawHandle,
    right: RawHandle,
}

#[derive(Debug)]
enum KeyList {
    Empty,
    Plain(Vec<f64>),
    Bezier(Vec<RawKey>),
}

impl KeyList {
    fn len(&self) -> usize {
        match self {
            KeyList::Empty => 0,
            KeyList::Plain(v) => v.len(),
            KeyList::Bezier(v) => v.len(),
        }
    }

    fn form(&self) -> Option<Form> {
        match self {
            KeyList::Empty => None,
            KeyList::Plain(_) => Some(Form::Simplified),
            KeyList::Bezier(_) => Some(Form::Bezier),
        }
    }
}

/// One export: the statements between two resets. Offsets are byte
/// offsets of each statement's first character.
#[derive(Debug, Default)]
struct Export {
    at: usize,
    header: Option<(Form, usize)>,
    name: Option<String>,
    names: Vec<(String, usize)>,
    times: Vec<(Vec<f64>, usize)>,
    keys: Vec<(KeyList, usize)>,
}

impl Export {
    fn has_appends(&self) -> bool {
        !(self.names.is_empty() && self.times.is_empty() && self.keys.is_empty())
    }
}

/// Counts of the number spellings seen, to name the file's generation.
#[derive(Debug, Default)]
struct Styles {
    numbers: usize,
    fixed5: usize,
    g6: usize,
    spaced: usize,
    tight: usize,
}

struct Parser<'a> {
    text: &'a str,
    b: &'a [u8],
    pos: usize,
    origin: &'a str,
    budget: usize,
    styles: Styles,
    exports: Vec<Export>,
    pending_header: Option<(Form, usize)>,
    /// The innermost `def` seen, with its indentation.
    def_scope: Option<(String, usize)>,
    warnings: Vec<String>,
    suppressed_warnings: usize,
    implicit_start: bool,
    /// (offset, line, start of that line) of the last location computed.
    cursor: Cell<(usize, usize, usize)>,
}

fn is_ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b >= 0x80
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, origin: &'a str) -> Parser<'a> {
        Parser {
            text,
            b: text.as_bytes(),
            pos: 0,
            origin,
            budget: MAX_ENTRIES,
            styles: Styles::default(),
            exports: Vec::new(),
            pending_header: None,
            def_scope: None,
            warnings: Vec::new(),
            suppressed_warnings: 0,
            implicit_start: false,
            cursor: Cell::new((0, 1, 0)),
        }
    }

    // ----- messages -----

    /// Line and column of `offset`, as [`crate::error::line_column`] counts
    /// them. The scan goes on from the last offset asked for when it is not
    /// behind it (messages mostly come in file order), so that many
    /// messages about a huge file still cost about one pass.
    fn location(&self, offset: usize) -> Location {
        let offset = offset.min(self.b.len());
        let (mut at, mut line, mut line_start) = self.cursor.get();
        if offset < at {
            (at, line, line_start) = (0, 1, 0);
        }
        while at < offset {
            match self.b[at] {
                b'\n' => {
                    line += 1;
                    line_start = at + 1;
                }
                b'\r' if self.b.get(at + 1) != Some(&b'\n') => {
                    line += 1;
                    line_start = at + 1;
                }
                _ => {}
            }
            at += 1;
        }
        self.cursor.set((at, line, line_start));
        let column = self.text.get(line_start..offset).map_or(offset - line_start, |s| s.chars().count()) + 1;
        Location::at(self.origin, line, column)
    }

    fn err(&self, offset: usize, message: impl Into<String>) -> Error {
        Error::invalid(self.location(offset), message)
    }

    fn expected(&self, offset: usize, what: &str) -> Error {
        self.err(offset, format!("expected {what}, found {}", self.found(offset)))
    }

    /// The token at `offset`, for "found ..." messages (at most 20 characters).
    fn found(&self, offset: usize) -> String {
        let Some(rest) = self.text.get(offset..) else {
            return "a character stsc cannot show".into();
        };
        match rest.chars().next() {
            None => "the end of the file".into(),
            Some('\n' | '\r') => "the end of the line".into(),
            Some(c) if c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '+' | '-') => {
                let word: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '+' | '-'))
                    .take(21)
                    .collect();
                if word.chars().count() > 20 {
                    format!("`{}...`", word.chars().take(20).collect::<String>())
                } else {
                    format!("`{word}`")
                }
            }
            Some(c) => format!("`{}`", c.escape_debug()),
        }
    }

    fn warn(&mut self, offset: Option<usize>, message: String) {
        if self.warnings.len() >= MAX_WARNINGS {
            self.suppressed_warnings += 1;
            return;
        }
        let text = match offset {
            Some(offset) => format!("{}: {message}", self.location(offset)),
            None => format!("{}: {message}", self.origin),
        };
        self.warnings.push(text);
    }

    // ----- low-level scanning -----

    fn peek(&self) -> Option<u8> {
        self.b.get(self.pos).copied()
    }

    fn peek_at(&self, offset: usize) -> Option<u8> {
        self.b.get(offset).copied()
    }

    fn eat(&mut self, byte: u8) -> bool {
        if self.peek() == Some(byte) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, byte: u8, what: &str) -> Result<(), Error> {
        if self.eat(byte) { Ok(()) } else { Err(self.expected(self.pos, what)) }
    }

    /// Spaces and tabs (and form feeds) within a line.
    fn skip_inline_ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\x0c')) {
            self.pos += 1;
        }
    }

    /// Whitespace inside brackets: line breaks, comments and backslash
    /// continuations included.
    fn skip_ws(&mut self) {
        loop {
            match self.peek() {
                Some(b' ' | b'\t' | b'\x0c' | b'\n' | b'\r') => self.pos += 1,
                Some(b'#') => self.skip_to_eol(),
                Some(b'\\') if matches!(self.peek_at(self.pos + 1), Some(b'\n' | b'\r')) => self.pos += 1,
                _ => return,
            }
        }
    }

    fn skip_to_eol(&mut self) {
        while let Some(b) = self.peek() {
            if b == b'\n' || b == b'\r' {
                return;
            }
            self.pos += 1;
        }
    }

    /// Consumes one LF, CRLF or bare CR, if there is one.
    fn skip_newline(&mut self) {
        match self.peek() {
            Some(b'\n') => self.pos += 1,
            Some(b'\r') => {
                self.pos += 1;
                self.eat(b'\n');
            }
            _ => {}
        }
    }

    fn ident_at(&self, offset: usize) -> Option<&'a str> {
        let start = offset;
        let mut end = start;
        if !matches!(self.b.get(start), Some(&c) if c.is_ascii_alphabetic() || c == b'_' || c >= 0x80) {
            return None;
        }
        while matches!(self.b.get(end), Some(&c) if is_ident_byte(c)) {
            end += 1;
        }
        self.text.get(start..end)
    }

    fn take_budget(&mut self) -> Result<(), Error> {
        if self.budget == 0 {
            return Err(self.err(
                self.pos,
                format!("more than {MAX_ENTRIES} list items and appends; expected a smaller motion file"),
            ));
        }
        self.budget -= 1;
        Ok(())
    }

    // ----- statements -----

    fn run(&mut self) -> Result<(), Error> {
        if self.text.starts_with('\u{feff}') {
            self.pos = '\u{feff}'.len_utf8();
        }
        let mut line_start = true;
        while self.pos < self.b.len() {
            let indent_start = self.pos;
            self.skip_inline_ws();
            let indent = self.pos - indent_start;
            match self.peek() {
                None => break,
                Some(b'\n' | b'\r') => {
                    self.skip_newline();
                    line_start = true;
                    continue;
                }
                Some(b'#') => {
                    let start = self.pos;
                    self.skip_to_eol();
                    self.header_comment(start);
                    self.skip_newline();
                    line_start = true;
                    continue;
                }
                _ => {}
            }
            if line_start && self.def_scope.as_ref().is_some_and(|(_, d)| indent <= *d) {
                self.def_scope = None;
            }
            let start = self.pos;
            match self.ident_at(start) {
                Some(word @ ("names" | "times" | "keys")) if self.starts_our_statement(start + word.len()) => {
                    self.pos = start + word.len();
                    self.statement(word, start, indent)?;
                    self.skip_inline_ws();
                    let semicolon = self.eat(b';');
                    self.skip_inline_ws();
                    match self.peek() {
                        None => {}
                        Some(b'\n' | b'\r') => self.skip_newline(),
                        Some(b'#') => {
                            self.skip_to_eol();
                            self.skip_newline();
                        }
                        Some(_) if semicolon => {
                            // Another statement on the same line.
                            line_start = false;
                            continue;
                        }
                        Some(_) => return Err(self.expected(self.pos, "`;` or the end of the line")),
                    }
                }
                Some("def") if line_start => {
                    self.pos = start + 3;
                    self.skip_inline_ws();
                    if let Some(name) = self.ident_at(self.pos) {
                        self.def_scope = Some((name.to_string(), indent));
                    }
                    self.skip_statement()?;
                }
                _ => self.skip_statement()?,
            }
            line_start = true;
        }
        Ok(())
    }

    /// After `names`, `times` or `keys` at the start of a statement: does
    /// the statement touch the list (`.`, `=`, `[`, `+=`...)? Anything
    /// else (`names, times, keys = f()`) is not ours.
    fn starts_our_statement(&self, mut offset: usize) -> bool {
        while matches!(self.peek_at(offset), Some(b' ' | b'\t')) {
            offset += 1;
        }
        match self.peek_at(offset) {
            Some(b'.' | b'[') => true,
            Some(b'=') => self.peek_at(offset + 1) != Some(b'='),
            Some(b'+' | b'-' | b'*' | b'/' | b'|' | b'&') => self.peek_at(offset + 1) == Some(b'='),
            _ => false,
        }
    }

    fn statement(&mut self, list: &'a str, start: usize, indent: usize) -> Result<(), Error> {
        self.skip_inline_ws();
        match self.peek() {
            Some(b'.') => {
                self.pos += 1;
                self.skip_inline_ws();
                let method_at = self.pos;
                if self.ident_at(method_at) != Some("append") {
                    return Err(self.expected(method_at, &format!("`append` after `{list}.`")));
                }
                self.pos += "append".len();
                self.skip_inline_ws();
                self.expect(b'(', &format!("`(` after `{list}.append`"))?;
                self.skip_ws();
                self.append(list, start)?;
                self.skip_ws();
                if self.eat(b',') {
                    self.skip_ws();
                }
                self.expect(b')', &format!("`)` to close `{list}.append(`"))
            }
            Some(b'=') => {
                self.pos += 1;
                self.skip_inline_ws();
                let at = self.pos;
                if self.ident_at(at) == Some("list") {
                    self.pos += "list".len();
                    self.skip_inline_ws();
                    self.expect(b'(', "`(` after `list`")?;
                    self.skip_inline_ws();
                    self.expect(b')', "`)`: stsc reads only empty lists, `list()`")?;
                } else if self.eat(b'[') {
                    self.skip_inline_ws();
                    self.expect(b']', "`]`: stsc reads only empty lists, `[]`")?;
                } else {
                    return Err(self.expected(at, &format!("`list()` or `[]` after `{list} =`")));
                }
                self.reset(start, indent);
                Ok(())
            }
            _ => Err(self.expected(self.pos, &format!("`.append(...)` or `= list()` after `{list}`"))),
        }
    }

    fn reset(&mut self, at: usize, indent: usize) {
        if let Some(export) = self.exports.last_mut()
            && !export.has_appends()
        {
            if export.header.is_none() {
                export.header = self.pending_header.take();
            }
        } else {
            let name = self.def_scope.as_ref().filter(|(_, d)| indent > *d).map(|(n, _)| n.clone());
            self.exports.push(Export { at, name, header: self.pending_header.take(), ..Export::default() });
        }
    }

    /// The export appends go to, started implicitly if no reset came first.
    fn current(&mut self, at: usize) -> &mut Export {
        if self.exports.is_empty() {
            self.implicit_start = true;
            let header = self.pending_header.take();
            self.exports.push(Export { at, header, ..Export::default() });
        }
        let last = self.exports.len() - 1;
        &mut self.exports[last]
    }

    fn header_comment(&mut self, start: usize) {
        let line = &self.text[start + 1..self.pos];
        let words = line.trim().trim_end_matches('.').to_ascii_lowercase();
        let form = match words.as_str() {
            "choregraphe bezier export in python" => Form::Bezier,
            "choregraphe simplified export in python" => Form::Simplified,
            _ => return,
        };
        match self.exports.last_mut() {
            Some(export) if !export.has_appends() && export.header.is_none() => export.header = Some((form, start)),
            _ => self.pending_header = Some((form, start)),
        }
    }

    fn append(&mut self, list: &str, start: usize) -> Result<(), Error> {
        self.take_budget()?;
        match list {
            "names" => {
                let name = self.string()?;
                self.current(start).names.push((name, start));
            }
            "times" => {
                let times = self.times_list()?;
                self.current(start).times.push((times, start));
            }
            _ => {
                let keys = self.key_list()?;
                self.current(start).keys.push((keys, start));
            }
        }
        Ok(())
    }

    /// The joint the list being parsed belongs to, for messages.
    fn joint_label(&self, list_len: impl Fn(&Export) -> usize) -> String {
        match self.exports.last() {
            Some(e) => match e.names.get(list_len(e)) {
                Some((name, _)) => format!("joint `{name}`"),
                None => format!("joint number {}", list_len(e) + 1),
            },
            None => "joint number 1".into(),
        }
    }

    // ----- values -----

    fn string(&mut self) -> Result<String, Error> {
        let start = self.pos;
        if matches!(self.peek(), Some(b'u' | b'U')) && matches!(self.peek_at(self.pos + 1), Some(b'"' | b'\'')) {
            self.pos += 1;
        }
        let quote = match self.peek() {
            Some(q @ (b'"' | b'\'')) => q,
            _ => return Err(self.expected(start, "a joint name in quotes, such as \"HeadYaw\"")),
        };
        self.pos += 1;
        let content = self.pos;
        loop {
            match self.peek() {
                Some(b) if b == quote => break,
                None | Some(b'\n' | b'\r') => {
                    return Err(self.err(start, "this joint name's quotes are never closed; expected a closing quote"));
                }
                Some(b'\\') => {
                    return Err(self.err(self.pos, "escapes in joint names are not supported; expected a plain name"));
                }
                Some(_) => self.pos += 1,
            }
        }
        let name = &self.text[content..self.pos];
        self.pos += 1;
        if name.is_empty()
            || name.chars().count() > MAX_NAME_CHARS
            || !name.bytes().all(|b| is_ident_byte(b) && b < 0x80)
        {
            return Err(self.err(
                content,
                format!(
                    "joint name {name:?} is not a NAOqi joint name; expected 1 to {MAX_NAME_CHARS} ASCII letters, digits or `_`"
                ),
            ));
        }
        Ok(name.to_string())
    }

    /// `[` opening a data list, counting whether a space follows it.
    fn open_list(&mut self, what: &str) -> Result<(), Error> {
        self.expect(b'[', what)?;
        match self.peek() {
            Some(b' ') => self.styles.spaced += 1,
            Some(b']') => {}
            _ => self.styles.tight += 1,
        }
        Ok(())
    }

    fn times_list(&mut self) -> Result<Vec<f64>, Error> {
        self.open_list("`[` to start the times list")?;
        self.skip_ws();
        let mut times: Vec<f64> = Vec::new();
        if self.eat(b']') {
            return Ok(times);
        }
        loop {
            self.take_budget()?;
            let at = self.pos;
            let t = self.data_number("a time in seconds")?;
            let index = times.len();
            if t < 0.0 {
                let joint = self.joint_label(|e| e.times.len());
                return Err(self.err(at, format!("{joint}, times[{index}] is {t} s; expected times from 0 s on")));
            }
            if let Some(&previous) = times.last()
                && t <= previous
            {
                let joint = self.joint_label(|e| e.times.len());
                return Err(self.err(
                    at,
                    format!(
                        "{joint}, times[{index}] = {t} s is not after times[{}] = {previous} s; expected strictly increasing times",
                        index - 1
                    ),
                ));
            }
            times.push(t);
            self.skip_ws();
            if self.eat(b',') {
                self.skip_ws();
                if self.eat(b']') {
                    return Ok(times);
                }
                continue;
            }
            if self.eat(b']') {
                return Ok(times);
            }
            return Err(self.expected(self.pos, "`,` or `]` in a times list"));
        }
    }

    fn key_list(&mut self) -> Result<KeyList, Error> {
        self.open_list("`[` to start the key list")?;
        self.skip_ws();
        if self.eat(b']') {
            return Ok(KeyList::Empty);
        }
        let form = if self.peek() == Some(b'[') { Form::Bezier } else { Form::Simplified };
        let mut plain: Vec<f64> = Vec::new();
        let mut bezier: Vec<RawKey> = Vec::new();
        loop {
            self.take_budget()?;
            match form {
                Form::Bezier => {
                    if self.peek() != Some(b'[') {
                        return Err(self.expected(
                            self.pos,
                            "a key `[value, [type, dt, dv], [type, dt, dv]]` like the list's first key",
                        ));
                    }
                    bezier.push(self.bezier_key()?);
                }
                Form::Simplified => {
                    if self.peek() == Some(b'[') {
                        return Err(self.expected(self.pos, "a number like the list's first key"));
                    }
                    plain.push(self.data_number("a key value")?);
                }
            }
            self.skip_ws();
            if self.eat(b',') {
                self.skip_ws();
                if self.eat(b']') {
                    break;
                }
                continue;
            }
            if self.eat(b']') {
                break;
            }
            return Err(self.expected(self.pos, "`,` or `]` in a key list"));
        }
        Ok(match form {
            Form::Bezier => KeyList::Bezier(bezier),
            Form::Simplified => KeyList::Plain(plain),
        })
    }

    fn bezier_key(&mut self) -> Result<RawKey, Error> {
        self.open_list("`[` to start a key")?;
        self.skip_ws();
        let value = self.data_number("the key's value")?;
        self.skip_ws();
        self.expect(b',', "`,` after the key's value")?;
        self.skip_ws();
        let left = self.handle("left")?;
        self.skip_ws();
        self.expect(b',', "`,` after the left handle")?;
        self.skip_ws();
        let right = self.handle("right")?;
        self.skip_ws();
        if self.eat(b',') {
            self.skip_ws();
        }
        self.expect(b']', "`]` to close the key `[value, [type, dt, dv], [type, dt, dv]]`")?;
        Ok(RawKey { value, left, right })
    }

    fn handle(&mut self, side: &str) -> Result<RawHandle, Error> {
        self.open_list(&format!("`[` to start the {side} handle `[type, dt, dv]`"))?;
        self.skip_ws();
        let interpolation = self.type_code()?;
        self.skip_ws();
        self.expect(b',', "`,` after the handle's type")?;
        self.skip_ws();
        let dt_at = self.pos;
        let dt_s = self.data_number("the handle's dt in seconds")?;
        self.skip_ws();
        self.expect(b',', "`,` after the handle's dt")?;
        self.skip_ws();
        let dv = self.data_number("the handle's dv")?;
        self.skip_ws();
        if self.eat(b',') {
            self.skip_ws();
        }
        self.expect(b']', &format!("`]` to close the {side} handle `[type, dt, dv]`"))?;
        if side == "left" && dt_s > 0.0 {
            return Err(self
                .err(dt_at, format!("the left handle's dt is {dt_s} s; expected 0 or less (it points back in time)")));
        }
        if side == "right" && dt_s < 0.0 {
            return Err(self.err(
                dt_at,
                format!("the right handle's dt is {dt_s} s; expected 0 or more (it points forward in time)"),
            ));
        }
        Ok(RawHandle { interpolation, dt_s, dv })
    }

    fn type_code(&mut self) -> Result<Interpolation, Error> {
        let start = self.pos;
        let mut end = start;
        while matches!(self.peek_at(end), Some(b'0'..=b'9')) {
            end += 1;
        }
        let followed_ok = !matches!(self.peek_at(end), Some(c) if is_ident_byte(c) || c == b'.');
        let code = if end > start && end - start <= 3 && followed_ok {
            self.text[start..end].parse::<i64>().ok().and_then(Interpolation::from_code)
        } else {
            None
        };
        match code {
            Some(code) => {
                self.pos = end;
                Ok(code)
            }
            None => Err(self.expected(start, "an interpolation type 0, 1, 2 or 3")),
        }
    }

    /// A number of the data (times, values, handle offsets), whose spelling
    /// counts towards the file's number style.
    fn data_number(&mut self, what: &str) -> Result<f64, Error> {
        let start = self.pos;
        let value = self.number(what)?;
        let token = &self.text[start..self.pos];
        let style = classify(token);
        self.styles.numbers += 1;
        self.styles.fixed5 += usize::from(style.fixed5);
        self.styles.g6 += usize::from(style.g6);
        Ok(value)
    }

    fn number(&mut self, what: &str) -> Result<f64, Error> {
        let start = self.pos;
        let digits = |mut i: usize| {
            while matches!(self.peek_at(i), Some(b'0'..=b'9')) {
                i += 1;
            }
            i
        };
        let mut i = start;
        if matches!(self.peek_at(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let int_end = digits(i);
        let mut mantissa_digits = int_end - i;
        i = int_end;
        if self.peek_at(i) == Some(b'.') {
            let frac_end = digits(i + 1);
            mantissa_digits += frac_end - (i + 1);
            i = frac_end;
        }
        if mantissa_digits == 0 {
            return Err(self.expected(start, what));
        }
        if matches!(self.peek_at(i), Some(b'e' | b'E')) {
            let mut j = i + 1;
            if matches!(self.peek_at(j), Some(b'+' | b'-')) {
                j += 1;
            }
            let exp_end = digits(j);
            if exp_end == j {
                return Err(self.malformed_number(start, what));
            }
            i = exp_end;
        }
        if matches!(self.peek_at(i), Some(c) if is_ident_byte(c) || c == b'.') {
            return Err(self.malformed_number(start, what));
        }
        let token = &self.text[start..i];
        let value: f64 = token.parse().map_err(|_| self.malformed_number(start, what))?;
        if !value.is_finite() {
            return Err(
                self.err(start, format!("the number {} is too large; expected a finite number", self.found(start)))
            );
        }
        self.pos = i;
        Ok(value)
    }

    fn malformed_number(&self, start: usize, what: &str) -> Error {
        self.err(
            start,
            format!(
                "malformed number {}; expected {what}, a decimal number such as 0.25 or -1.5e-05",
                self.found(start)
            ),
        )
    }

    /// Skips a statement that is not ours, to the end of its logical line:
    /// brackets, strings (triple-quoted ones across lines) and backslash
    /// continuations are followed so that their contents are never taken
    /// for statements.
    fn skip_statement(&mut self) -> Result<(), Error> {
        let mut depth: usize = 0;
        let mut opened_at = self.pos;
        loop {
            let Some(b) = self.peek() else {
                if depth > 0 {
                    return Err(
                        self.err(opened_at, "this bracket is never closed; expected a complete Python statement")
                    );
                }
                return Ok(());
            };
            match b {
                b'\n' | b'\r' => {
                    self.skip_newline();
                    if depth == 0 {
                        return Ok(());
                    }
                }
                b'#' => self.skip_to_eol(),
                b'\\' => {
                    self.pos += 1;
                    self.skip_newline();
                }
                b'"' | b'\'' => self.skip_string(b)?,
                b'(' | b'[' | b'{' => {
                    if depth == 0 {
                        opened_at = self.pos;
                    }
                    depth += 1;
                    self.pos += 1;
                }
                b')' | b']' | b'}' => {
                    depth = depth.saturating_sub(1);
                    self.pos += 1;
                }
                _ => self.pos += 1,
            }
        }
    }

    fn skip_string(&mut self, quote: u8) -> Result<(), Error> {
        let start = self.pos;
        if self.peek_at(start + 1) == Some(quote) && self.peek_at(start + 2) == Some(quote) {
            self.pos += 3;
            loop {
                match self.peek() {
                    None => {
                        return Err(
                            self.err(start, "this triple-quoted string is never closed; expected its closing quotes")
                        );
                    }
                    Some(b'\\') => self.pos = (self.pos + 2).min(self.b.len()),
                    Some(b)
                        if b == quote
                            && self.peek_at(self.pos + 1) == Some(quote)
                            && self.peek_at(self.pos + 2) == Some(quote) =>
                    {
                        self.pos += 3;
                        return Ok(());
                    }
                    Some(_) => self.pos += 1,
                }
            }
        }
        self.pos += 1;
        loop {
            match self.peek() {
                // An unterminated one-line string ends with its line.
                None | Some(b'\n' | b'\r') => return Ok(()),
                Some(b'\\') => {
                    self.pos += 1;
                    if matches!(self.peek(), Some(b'\n' | b'\r')) {
                        self.skip_newline();
                    } else if self.peek().is_some() {
                        self.pos += 1;
                    }
                }
                Some(b) if b == quote => {
                    self.pos += 1;
                    return Ok(());
                }
                Some(_) => self.pos += 1,
            }
        }
    }

    // ----- checks and timelines -----

    fn finish(mut self) -> Result<ReadMotion, Error> {
        let exports: Vec<Export> = std::mem::take(&mut self.exports).into_iter().filter(Export::has_appends).collect();
        if exports.is_empty() {
            let hint = if self.text.to_ascii_lowercase().contains("export in c++") {
                " (this looks like Choregraphe's C++ export; stsc reads the Python one)"
            } else {
                ""
            };
            return Err(Error::invalid(
                Location::file(self.origin),
                format!(
                    "no Choregraphe export found{hint}; expected `names.append(\"Joint\")`, `times.append([...])` \
                     and `keys.append([...])` statements"
                ),
            ));
        }
        if self.implicit_start {
            self.warn(
                Some(exports[0].at),
                "no `names = list()` before the first append; read the appends anyway".into(),
            );
        }
        let mut file_form: Option<Form> = None;
        let mut items = Vec::with_capacity(exports.len());
        let mut any_header = false;
        for export in exports {
            any_header |= export.header.is_some();
            let (item, form) = self.export_to_item(export, file_form)?;
            file_form = Some(form);
            items.push(item);
        }
        let form = file_form.unwrap_or(Form::Bezier);
        if !any_header {
            self.warn(
                None,
                format!(
                    "no Choregraphe header line; read as a {} export from the shape of the keys",
                    form.header_word()
                ),
            );
        }
        if form == Form::Simplified {
            self.warn(
                None,
                "a simplified export has no handles: they were rebuilt with Choregraphe's automatic tangents; \
                 ALMotion's own interpolation of these keys may differ"
                    .into(),
            );
        }
        if self.suppressed_warnings > 0 {
            let n = self.suppressed_warnings;
            self.warnings.push(format!("{}: {n} more warnings not shown", self.origin));
        }
        Ok(ReadMotion {
            format: match form {
                Form::Bezier => InputFormat::PythonBezier,
                Form::Simplified => InputFormat::PythonSimplified,
            },
            generation: Some(self.generation()),
            items,
            warnings: self.warnings,
        })
    }

    fn export_to_item(&mut self, export: Export, file_form: Option<Form>) -> Result<(Item, Form), Error> {
        let (n, t, k) = (export.names.len(), export.times.len(), export.keys.len());
        if n != t || n != k {
            let m = n.min(t).min(k);
            let extra =
                [export.names.get(m).map(|s| s.1), export.times.get(m).map(|s| s.1), export.keys.get(m).map(|s| s.1)];
            let at = extra.into_iter().flatten().min().unwrap_or(export.at);
            return Err(self.err(
                at,
                format!(
                    "joint number {} is incomplete: this export has {n} `names.append`, {t} `times.append` and \
                     {k} `keys.append`; expected one of each per joint",
                    m + 1
                ),
            ));
        }
        let mut form = file_form;
        let mut seen: HashMap<&str, usize> = HashMap::new();
        let mut curves = Vec::with_capacity(n);
        for ((name, name_at), ((times, times_at), (keys, keys_at))) in
            export.names.iter().zip(export.times.iter().zip(export.keys.iter()))
        {
            if let Some(&first) = seen.get(name.as_str()) {
                let line = self.location(first).line.unwrap_or(1);
                return Err(self.err(
                    *name_at,
                    format!("joint `{name}` appears a second time in this export (first at line {line}); expected one block per joint"),
                ));
            }
            seen.insert(name, *name_at);
            if times.is_empty() {
                return Err(
                    self.err(*times_at, format!("joint `{name}` has no keys; expected at least one time and key"))
                );
            }
            if keys.len() != times.len() {
                return Err(self.err(
                    *keys_at,
                    format!(
                        "joint `{name}` has {} times but {} keys; expected one key per time",
                        times.len(),
                        keys.len()
                    ),
                ));
            }
            let Some(this_form) = keys.form() else {
                return Err(self.err(*keys_at, format!("joint `{name}` has no keys; expected at least one key")));
            };
            if let Some((header, header_at)) = export.header
                && header != this_form
            {
                let line = self.location(header_at).line.unwrap_or(1);
                return Err(self.err(
                    *keys_at,
                    format!(
                        "the header at line {line} says `{} export` but the keys of `{name}` are {}; expected {}",
                        header.header_word(),
                        this_form.describe(),
                        header.describe()
                    ),
                ));
            }
            match form {
                Some(f) if f != this_form => {
                    return Err(self.err(
                        *keys_at,
                        format!(
                            "the keys of `{name}` are {} but earlier keys in this file are {}; expected all keys of a file in one form",
                            this_form.describe(),
                            f.describe()
                        ),
                    ));
                }
                _ => form = Some(this_form),
            }
            let unit = if name == "LHand" || name == "RHand" { CurveUnit::Ratio } else { CurveUnit::Radian };
            let keys: Vec<Key> = match keys {
                KeyList::Bezier(raw) => times
                    .iter()
                    .zip(raw)
                    .map(|(&time_s, k)| Key {
                        time_s,
                        value: k.value,
                        left: Handle { interpolation: k.left.interpolation, dt_s: k.left.dt_s, dv: k.left.dv },
                        right: Handle { interpolation: k.right.interpolation, dt_s: k.right.dt_s, dv: k.right.dv },
                    })
                    .collect(),
                KeyList::Plain(values) => times
                    .iter()
                    .zip(values)
                    .map(|(&time_s, &value)| Key {
                        time_s,
                        value,
                        left: Handle::flat(Interpolation::BezierAuto, 0.0),
                        right: Handle::flat(Interpolation::BezierAuto, 0.0),
                    })
                    .collect(),
                KeyList::Empty => Vec::new(),
            };
            self.curve_warnings(name, unit, &keys, this_form, *times_at, *keys_at);
            curves.push(Curve { joint: name.clone(), unit, muted: false, keys });
        }
        let form = form.unwrap_or(Form::Bezier);
        let fps = self.infer_fps(&curves, export.at);
        let start_frame = match form {
            Form::Bezier => self.infer_start_frame(&curves, fps, export.at),
            Form::Simplified => 0,
        };
        if form == Form::Simplified {
            for curve in &mut curves {
                curve.rebuild_auto_handles(fps, 0, true);
            }
        }
        let timeline = Timeline { fps, start_frame, curves };
        Ok((Item { name: export.name, timeline }, form))
    }

    fn curve_warnings(
        &mut self,
        name: &str,
        unit: CurveUnit,
        keys: &[Key],
        form: Form,
        times_at: usize,
        keys_at: usize,
    ) {
        if keys.first().is_some_and(|k| k.time_s == 0.0) {
            self.warn(
                Some(times_at),
                format!("joint `{name}` has a key at 0 s; ALMotion may refuse a first segment of zero length (formats.md §3.4)"),
            );
        }
        if unit == CurveUnit::Ratio
            && let Some((i, k)) = keys.iter().enumerate().find(|(_, k)| !(0.0..=1.0).contains(&k.value))
        {
            self.warn(Some(keys_at), format!("joint `{name}`, keys[{i}]: hand opening {} is outside 0..1", k.value));
        }
        if form == Form::Bezier {
            for (i, pair) in keys.windows(2).enumerate() {
                let d = pair[1].time_s - pair[0].time_s;
                let reach = pair[0].right.dt_s - pair[1].left.dt_s;
                // Printed handles carry up to 6 significant digits.
                if reach > d + 1e-5 * d.max(1.0) {
                    self.warn(
                        Some(keys_at),
                        format!(
                            "joint `{name}`, keys[{i}] to keys[{}]: the handles reach {reach} s into a {d} s segment; \
                             ALMath's time axis is then not monotonic and playback may differ",
                            i + 1
                        ),
                    );
                    break;
                }
            }
        }
    }

    fn infer_fps(&mut self, curves: &[Curve], at: usize) -> u32 {
        if let Some(fps) = frame_rate(curves) {
            return fps;
        }
        self.warn(Some(at), "the key times are not on the frame grid of any usual frame rate; assumed 25 fps".into());
        25
    }

    fn infer_start_frame(&mut self, curves: &[Curve], fps: u32, at: usize) -> u32 {
        let fps = f64::from(fps);
        let mut votes: HashMap<i64, usize> = HashMap::new();
        let mut odd = 0;
        for first in curves.iter().filter_map(|c| c.keys.first()) {
            if first.left.dt_s >= 0.0 {
                continue;
            }
            let estimate = (-3.0 * first.left.dt_s - first.time_s) * fps;
            let rounded = estimate.round();
            if (estimate - rounded).abs() <= 0.05 && rounded >= 0.0 && rounded <= f64::from(u32::MAX) {
                *votes.entry(rounded as i64).or_default() += 1;
            } else {
                odd += 1;
            }
        }
        let mut ranked: Vec<(i64, usize)> = votes.into_iter().collect();
        ranked.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let Some(&(best, _)) = ranked.first() else {
            return 0;
        };
        if ranked.len() > 1 || odd > 0 {
            let others = ranked.len() - 1 + odd;
            self.warn(
                Some(at),
                format!(
                    "the first keys' left handles do not agree on the timeline's start frame \
                     ({others} curves differ from the others); assumed start frame {best}"
                ),
            );
        }
        best as u32
    }

    fn generation(&self) -> String {
        let s = &self.styles;
        let spaced = s.spaced > s.tight;
        let style = if s.numbers > 0 && s.fixed5 == s.numbers {
            "%.5f"
        } else if s.g6 == s.numbers {
            "%g"
        } else {
            "mixed number styles"
        };
        match (style, spaced) {
            ("%g", false) => "Choregraphe 2.x (%g)".into(),
            ("%.5f", true) => "Choregraphe 1.x (%.5f, spaced)".into(),
            ("%.5f", false) => "Choregraphe (%.5f)".into(),
            (style, true) => format!("unknown ({style}, spaced)"),
            (style, false) => format!("unknown ({style})"),
        }
    }
}

/// Which printf styles could have written a number token.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Spelling {
    /// `%.5f`: five decimals, no exponent.
    fixed5: bool,
    /// `%g` with 6 significant digits: shortest form, no trailing zeros.
    g6: bool,
}

fn classify(token: &str) -> Spelling {
    let unsigned = token.strip_prefix('-').unwrap_or(token);
    let plus = unsigned.starts_with('+');
    let (mantissa, exponent) = match unsigned.find(['e', 'E']) {
        Some(i) => (&unsigned[..i], Some(&unsigned[i + 1..])),
        None => (unsigned, None),
    };
    let (int, frac) = match mantissa.split_once('.') {
        Some((i, f)) => (i, Some(f)),
        None => (mantissa, None),
    };
    let fixed5 = !plus && exponent.is_none() && !int.is_empty() && frac.is_some_and(|f| f.len() == 5);
    let g6 = !plus && is_g6(int, frac, exponent);
    Spelling { fixed5, g6 }
}

fn is_g6(int: &str, frac: Option<&str>, exponent: Option<&str>) -> bool {
    if let Some(f) = frac
        && (f.is_empty() || f.ends_with('0'))
    {
        return false;
    }
    let frac = frac.unwrap_or("");
    match exponent {
        Some(e) => {
            // d[.ddddd]e±XX with the exponent outside -4..5.
            let digits_ok = int.len() == 1 && int != "0" && frac.len() <= 5;
            let sign_ok = e.starts_with('+') || e.starts_with('-');
            let e_digits = &e[usize::from(sign_ok)..];
            let value: i64 = e_digits.parse().unwrap_or(0);
            let value = if e.starts_with('-') { -value } else { value };
            digits_ok && sign_ok && e_digits.len() >= 2 && !(-4..6).contains(&value)
        }
        None => {
            if int.is_empty() || (int.len() > 1 && int.starts_with('0')) {
                return false;
            }
            if int == "0" {
                if frac.is_empty() {
                    return true;
                }
                let zeros = frac.len() - frac.trim_start_matches('0').len();
                zeros <= 3 && frac.len() - zeros <= 6
            } else {
                int.len() + frac.len() <= 6
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BEZIER_2X: &str = "# Choregraphe bezier export in Python.\n\
        names = list()\ntimes = list()\nkeys = list()\n\n\
        names.append(\"HeadPitch\")\ntimes.append([1.52, 2.36])\n\
        keys.append([[-0.17185, [3, -0.52, 0], [3, 0.28, 0]], [-0.150374, [3, -0.28, 0], [3, 0, 0]]])\n\n\
        names.append(\"LHand\")\ntimes.append([0.92, 1.52])\n\
        keys.append([[0.25, [3, -0.32, 0], [3, 0.2, 0]], [0.3, [3, -0.2, 0], [3, 0, 0]]])\n";

    fn read_ok(text: &str) -> ReadMotion {
        match read(text, "x.py") {
            Ok(m) => m,
            Err(e) => panic!("unexpected error: {e}\n--- input ---\n{text}"),
        }
    }

    fn read_err(text: &str) -> String {
        match read(text, "x.py") {
            Ok(m) => panic!("expected an error, got {m:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn reads_a_2x_bezier_export() {
        let m = read_ok(BEZIER_2X);
        assert_eq!(m.format, InputFormat::PythonBezier);
        assert_eq!(m.generation.as_deref(), Some("Choregraphe 2.x (%g)"));
        assert_eq!(m.items.len(), 1);
        let t = &m.items[0].timeline;
        assert_eq!((t.fps, t.start_frame), (25, 1), "dt -0.52 for t 1.52 means start frame 1");
        assert_eq!(t.curves.len(), 2);
        let head = &t.curves[0];
        assert_eq!(head.joint, "HeadPitch");
        assert_eq!(head.unit, CurveUnit::Radian);
        assert_eq!(head.keys[1].time_s, 2.36);
        assert_eq!(head.keys[1].value, -0.150374);
        assert_eq!(head.keys[0].left, Handle { interpolation: Interpolation::BezierAuto, dt_s: -0.52, dv: 0.0 });
        assert_eq!(head.keys[0].right.dt_s, 0.28);
        assert_eq!(t.curves[1].unit, CurveUnit::Ratio);
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    }

    #[test]
    fn reads_the_1x_spaced_style_with_its_footer() {
        let text = "# Choregraphe bezier export in Python.\r\nfrom naoqi import ALProxy\r\nnames = list()\r\n\
            times = list()\r\nkeys = list()\r\n\r\nnames.append(\"HeadYaw\")\r\ntimes.append([ 2.00000])\r\n\
            keys.append([ [ -0.00464, [ 2, -0.66667, 0.00000], [ 2, 0.00000, 0.00000]]])\r\n\r\n\
            try:\r\n  # motion = ALProxy(\"ALMotion\", IP, 9559)\r\n  motion = ALProxy(\"ALMotion\")\r\n\
              motion.angleInterpolationBezier(names, times, keys);\r\nexcept BaseException, err:\r\n  print err\r\n";
        let m = read_ok(text);
        assert_eq!(m.generation.as_deref(), Some("Choregraphe 1.x (%.5f, spaced)"));
        let k = m.items[0].timeline.curves[0].keys[0];
        assert_eq!(k.left.interpolation, Interpolation::Bezier);
        assert_eq!(k.left.dt_s, -0.66667);
        assert_eq!(k.value, -0.00464);
        assert_eq!(m.items[0].timeline.start_frame, 0);
    }

    #[test]
    fn reads_exports_inside_a_function_with_bare_cr_and_semicolons() {
        let text = "\r\rdef standUp():\r    # Choregraphe bezier export in Python.\r    names = list(); times = list(); keys = list()\r\
            \r    names.append(\"HeadYaw\");\r    times.append([1.00000, 2.00000]);\r\
                keys.append([[-0.00000, [3, -0.33333, -0.00000], [3, 0.33333, 0.00000]], [0.5, [3, -0.33333, 0], [3, 0, 0]]]);\r\
            \r    return names, times, keys\r";
        let m = read_ok(text);
        assert_eq!(m.items[0].name.as_deref(), Some("standUp"));
        let keys = &m.items[0].timeline.curves[0].keys;
        assert_eq!(keys.len(), 2);
        assert_eq!(keys[0].value, 0.0);
        assert_eq!(m.generation.as_deref(), Some("unknown (mixed number styles)"), "0.5 is not %.5f");
    }

    #[test]
    fn reads_a_simplified_export_and_rebuilds_its_handles() {
        let text = "# Choregraphe simplified export in Python.\nnames = []\ntimes = []\nkeys = []\n\n\
            names.append('HeadYaw')\ntimes.append([1, 2, 3])\nkeys.append([0.0, 1.0, 0.5])\n";
        let m = read_ok(text);
        assert_eq!(m.format, InputFormat::PythonSimplified);
        let c = &m.items[0].timeline.curves[0];
        let mut want = c.clone();
        want.rebuild_auto_handles(25, 0, true);
        assert_eq!(c, &want);
        assert!((c.keys[0].left.dt_s + 1.0 / 3.0).abs() < 1e-12, "virtual frame 0");
        assert!(m.warnings.iter().any(|w| w.contains("rebuilt with Choregraphe's automatic tangents")));
    }

    #[test]
    fn several_exports_in_one_file_are_separate_items() {
        let one = "names = list()\ntimes = list()\nkeys = list()\nnames.append(\"HeadYaw\")\ntimes.append([1])\n\
            keys.append([[0.1, [3, -0.333333, 0], [3, 0, 0]]])\n";
        let text = format!("{one}\nprint('between')\n{}", one.replace("HeadYaw", "HeadPitch"));
        let m = read_ok(&text);
        assert_eq!(m.items.len(), 2);
        assert_eq!(m.items[0].timeline.curves[0].joint, "HeadYaw");
        assert_eq!(m.items[1].timeline.curves[0].joint, "HeadPitch");
    }

    #[test]
    fn other_statements_are_ignored_and_never_interpreted() {
        let text = "import os\nos.system('rm -rf /')  # names.append(\"X\")\n\
            s = \"\"\"\nnames.append(\"Fake\")\n\"\"\"\n\
            call(\n    names.append(\"AlsoFake\"))\n\
            names, times, keys = other()\nprint(names)\n\
            names = list()\ntimes = list()\nkeys = list()\n\
            names.append(\"HeadYaw\")\ntimes.append([\n  1.0,  # first\n  2.0,\n])\nkeys.append([0.1, 0.2,])\n\
            motion.angleInterpolation(names,\n    keys, times, True)\n";
        let m = read_ok(text);
        let curves = &m.items[0].timeline.curves;
        assert_eq!(curves.len(), 1);
        assert_eq!(curves[0].joint, "HeadYaw");
        assert_eq!(curves[0].keys.len(), 2);
        assert!(m.warnings.iter().any(|w| w.contains("no Choregraphe header")), "{:?}", m.warnings);
    }

    /// `x.py:LINE:COL` where COL is where `needle` last occurs in that line.
    fn at(text: &str, line: usize, needle: &str) -> String {
        let l = text.lines().nth(line - 1).expect("line exists");
        let col = l.rfind(needle).expect("needle in line") + 1;
        format!("x.py:{line}:{col}")
    }

    #[test]
    fn errors_name_line_column_and_what_was_expected() {
        let base = "names = list()\ntimes = list()\nkeys = list()\nnames.append(\"HeadYaw\")\ntimes.append([1, 2])\n";
        // (input, line, where in the line, message)
        let cases: Vec<(String, usize, &str, &str)> = vec![
            (format!("{base}keys.append([0.1, 0.2)\n"), 6, ")", "expected `,` or `]` in a key list, found `)`"),
            (
                format!("{base}keys.append([[0.1, [3, -0.3, 0], [3, 0.3, 0]], [0.2, [4, -0.3, 0], [3, 0, 0]]])\n"),
                6,
                "4, -0.3",
                "expected an interpolation type 0, 1, 2 or 3, found `4`",
            ),
            (
                format!("{base}keys.append([[0.1, [3, -0.3, 0], [3, 0.3, 0]], [0.2, [3.0, -0.3, 0], [3, 0, 0]]])\n"),
                6,
                "3.0",
                "expected an interpolation type 0, 1, 2 or 3, found `3.0`",
            ),
            (
                format!("{base}keys.append([[0.1, [3, -0.3, 0], [3, 0.3, 0]], 0.2])\n"),
                6,
                "0.2",
                "expected a key `[value, [type, dt, dv], [type, dt, dv]]` like the list's first key, found `0.2`",
            ),
            (
                format!("{base}keys.append([[0.1, [3, -0.3, 0]], [0.2, [3, -0.3, 0], [3, 0, 0]]])\n"),
                6,
                "], [0.2",
                "expected `,` after the left handle, found `]`",
            ),
            (
                format!("{base}keys.append([0.1, [0.2, [3, 0, 0], [3, 0, 0]]])\n"),
                6,
                "[0.2",
                "expected a number like the list's first key, found `[`",
            ),
            (format!("{base}keys.append([0.1, 0.2]) x\n"), 6, "x", "expected `;` or the end of the line, found `x`"),
            (
                format!("{base}keys.extend([0.1, 0.2])\n"),
                6,
                "extend",
                "expected `append` after `keys.`, found `extend`",
            ),
            (format!("{base}keys = [0.1]\n"), 6, "0.1", "expected `]`: stsc reads only empty lists, `[]`, found `0.1`"),
            (format!("{base}keys = dict()\n"), 6, "dict", "expected `list()` or `[]` after `keys =`, found `dict`"),
            (format!("{base}keys[0] = 1\n"), 6, "[0]", "expected `.append(...)` or `= list()` after `keys`, found `[`"),
            (format!("{base}keys += [1]\n"), 6, "+=", "expected `.append(...)` or `= list()` after `keys`, found `+`"),
            (
                format!("{base}keys.append([0.1, 1.2.3])\n"),
                6,
                "1.2.3",
                "malformed number `1.2.3`; expected a key value",
            ),
            (format!("{base}keys.append([0.1, 1e999])\n"), 6, "1e999", "the number `1e999` is too large"),
            (format!("{base}keys.append([0.1, 0x10])\n"), 6, "0x10", "malformed number `0x10`"),
            (format!("{base}keys.append([0.1, 1e])\n"), 6, "1e", "malformed number `1e`"),
            ("names.append(\"Head Yaw\")\n".into(), 1, "Head Yaw", "joint name \"Head Yaw\" is not a NAOqi joint name"),
            ("names.append(\"HeadYaw)\n".into(), 1, "\"", "this joint name's quotes are never closed"),
            ("names.append(\"Head\\x\")\n".into(), 1, "\\", "escapes in joint names are not supported"),
            (
                "names.append(HeadYaw)\n".into(),
                1,
                "HeadYaw",
                "expected a joint name in quotes, such as \"HeadYaw\", found `HeadYaw`",
            ),
            (
                "times.append([1, 0.5])\n".into(),
                1,
                "0.5",
                "joint number 1, times[1] = 0.5 s is not after times[0] = 1 s; expected strictly increasing times",
            ),
            (
                "names.append(\"A\")\ntimes.append([-1])\n".into(),
                2,
                "-1",
                "joint `A`, times[0] is -1 s; expected times from 0 s on",
            ),
            (
                "names.append(\"A\")\ntimes.append([1])\nkeys.append([[0.1, [3, 0.1, 0], [3, 0, 0]]])\n".into(),
                3,
                "0.1",
                "the left handle's dt is 0.1 s; expected 0 or less",
            ),
            (
                "names.append(\"A\")\ntimes.append([1])\nkeys.append([[0.1, [3, -0.1, 0], [3, -0.2, 0]]])\n".into(),
                3,
                "-0.2",
                "the right handle's dt is -0.2 s; expected 0 or more",
            ),
            ("x = (\nnames.append(\"A\")\n".into(), 1, "(", "this bracket is never closed"),
            ("s = '''\nnames.append(\"A\")\n".into(), 1, "'''", "this triple-quoted string is never closed"),
        ];
        for (text, line, needle, message) in cases {
            let want = format!("{}: {message}", at(&text, line, needle));
            let err = read_err(&text);
            assert!(err.starts_with(&want), "expected {want:?}\n     got {err:?}");
            assert!(!err.contains('\n'), "one line: {err:?}");
        }
        // Errors at the end of the file and about the whole file.
        let err = read_err(&format!("{base}keys.append([0.1, 0.2]\n"));
        assert!(err.starts_with("x.py:7:1: expected `)` to close `keys.append(`, found the end of the file"), "{err}");
        let err = read_err("print('hello')\n");
        assert!(err.starts_with("x.py: no Choregraphe export found; expected `names.append"), "{err}");
        let err = read_err("// Choregraphe bezier export in c++.\n");
        assert!(err.contains("(this looks like Choregraphe's C++ export"), "{err}");
    }

    #[test]
    fn checks_after_parsing_name_the_joint() {
        let head = "names = list()\ntimes = list()\nkeys = list()\n";
        let cases: Vec<(String, &str)> = vec![
            (
                format!("{head}names.append(\"A\")\ntimes.append([1])\n"),
                "x.py:4:1: joint number 1 is incomplete: this export has 1 `names.append`, 1 `times.append` and 0 `keys.append`",
            ),
            (
                format!("{head}names.append(\"A\")\ntimes.append([1, 2])\nkeys.append([0.1])\n"),
                "x.py:6:1: joint `A` has 2 times but 1 keys; expected one key per time",
            ),
            (
                format!("{head}names.append(\"A\")\ntimes.append([])\nkeys.append([])\n"),
                "x.py:5:1: joint `A` has no keys",
            ),
            (
                format!(
                    "{head}names.append(\"A\")\ntimes.append([1])\nkeys.append([0.1])\nnames.append(\"A\")\ntimes.append([1])\nkeys.append([0.1])\n"
                ),
                "x.py:7:1: joint `A` appears a second time in this export (first at line 4)",
            ),
            (
                format!(
                    "{head}names.append(\"A\")\ntimes.append([1])\nkeys.append([0.1])\nnames.append(\"B\")\ntimes.append([1])\nkeys.append([[0.1, [3, -0.3, 0], [3, 0, 0]]])\n"
                ),
                "x.py:9:1: the keys of `B` are Bezier keys `[value, [type, dt, dv], [type, dt, dv]]` but earlier keys in this file are plain numbers",
            ),
            (
                format!(
                    "# Choregraphe bezier export in Python.\n{head}names.append(\"A\")\ntimes.append([1])\nkeys.append([0.1])\n"
                ),
                "x.py:7:1: the header at line 1 says `bezier export` but the keys of `A` are plain numbers (a simplified export); expected Bezier keys",
            ),
        ];
        for (text, want) in cases {
            let err = read_err(&text);
            assert!(err.starts_with(want), "expected {want:?}\n     got {err:?}");
        }
    }

    #[test]
    fn warns_about_what_almotion_may_play_badly() {
        let text = "names = list()\ntimes = list()\nkeys = list()\n\
            names.append(\"RHand\")\ntimes.append([0, 1])\n\
            keys.append([[1.5, [3, 0, 0], [3, 0.9, 0]], [0.2, [3, -0.5, 0], [3, 0, 0]]])\n";
        let m = read_ok(text);
        let all = m.warnings.join("\n");
        assert!(all.contains("x.py:5:1: joint `RHand` has a key at 0 s"), "{all}");
        assert!(all.contains("x.py:6:1: joint `RHand`, keys[0]: hand opening 1.5 is outside 0..1"), "{all}");
        assert!(all.contains("keys[0] to keys[1]: the handles reach 1.4 s into a 1 s segment"), "{all}");
    }

    #[test]
    fn infers_other_frame_rates() {
        let simple = |times: &str| {
            let values = vec!["0"; times.split(',').count()].join(", ");
            format!("names.append(\"A\")\ntimes.append([{times}])\nkeys.append([{values}])\n")
        };
        assert_eq!(read_ok(&simple("0.04, 1.52")).items[0].timeline.fps, 25);
        assert_eq!(read_ok(&simple("0.1, 0.3")).items[0].timeline.fps, 10);
        assert_eq!(read_ok(&simple("0.0666667, 0.2")).items[0].timeline.fps, 15);
        assert_eq!(read_ok(&simple("0.06667, 0.13333")).items[0].timeline.fps, 15);
        assert_eq!(read_ok(&simple("0.0333333, 1")).items[0].timeline.fps, 30);
        let odd = read_ok(&simple("0.0123, 1"));
        assert_eq!(odd.items[0].timeline.fps, 25);
        assert!(odd.warnings.iter().any(|w| w.contains("assumed 25 fps")));
    }

    #[test]
    fn start_frame_votes_and_warns_on_disagreement() {
        let block = |name: &str, t: &str, dt: &str| {
            format!("names.append(\"{name}\")\ntimes.append([{t}])\nkeys.append([[0, [3, {dt}, 0], [3, 0, 0]]])\n")
        };
        let text =
            format!("{}{}{}", block("A", "1", "-0.333333"), block("B", "1", "-0.346667"), block("C", "1", "-0.346667"));
        let m = read_ok(&text);
        assert_eq!(m.items[0].timeline.start_frame, 1);
        assert!(m.warnings.iter().any(|w| w.contains("assumed start frame 1")), "{:?}", m.warnings);
        let none = block("A", "1", "0");
        assert_eq!(read_ok(&none).items[0].timeline.start_frame, 0);
    }

    #[test]
    fn number_spellings_are_classified() {
        let cases = [
            ("0", false, true),
            ("-0.0133333", false, true),
            ("4.19617e-05", false, true),
            ("1e+06", false, true),
            ("0.00000", true, false),
            ("-0.66667", true, true),
            ("2.00000", true, false),
            ("0.0001", false, true),
            ("0.00001", true, false),
            ("0.5", false, true),
            ("0.50", false, false),
            ("1234567", false, false),
            ("123456", false, true),
            ("1.", false, false),
            ("+1", false, false),
            ("1e5", false, false),
            ("1.5e+02", false, false),
        ];
        for (token, fixed5, g6) in cases {
            assert_eq!(classify(token), Spelling { fixed5, g6 }, "{token}");
        }
    }

    #[test]
    fn hostile_input_is_refused_quickly_and_without_recursion() {
        // Deep nesting stops at the fourth `[`.
        let deep = format!("keys.append({})", "[".repeat(1_000_000));
        assert!(read_err(&deep).starts_with("x.py:1:15: expected the key's value, found `[`"));
        // A very long line of numbers hits the entry cap, not the stack.
        let mut long = String::from("times.append([");
        for i in 0..(MAX_ENTRIES + 10) {
            long.push_str(&format!("{}, ", i + 1));
        }
        long.push_str("])\n");
        assert!(read_err(&long).contains(&format!("more than {MAX_ENTRIES} list items")));
        // A huge ignored line is skipped in one pass.
        let junk = format!(
            "x = ({})\nnames.append(\"A\")\ntimes.append([1])\nkeys.append([0])\n",
            "1+".repeat(5_000_000) + "1"
        );
        assert_eq!(read_ok(&junk).items[0].timeline.curves.len(), 1);
        // Non-ASCII text in odd places never panics.
        for text in ["names.append(\"Hé\")", "keys.append([é])", "é = 1\nnames.append(\"A\")", "names.append(\"A\") é"]
        {
            let _ = read(text, "x.py");
        }
    }

    #[test]
    fn locations_agree_with_line_column_in_any_order() {
        let text = "a\nbc\r\nd\re\n\né x\r\r\n";
        let parser = Parser::new(text, "x.py");
        let offsets: Vec<usize> = (0..=text.len()).filter(|&i| text.is_char_boundary(i)).collect();
        for &offset in offsets.iter().chain(offsets.iter().rev()).chain([3, 9, 1, 12].iter()) {
            let (line, column) = crate::error::line_column(text, offset);
            assert_eq!(parser.location(offset), Location::at("x.py", line, column), "offset {offset}");
        }
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let text = format!("\u{feff}{BEZIER_2X}");
        assert_eq!(read_ok(&text).items[0].timeline.curves.len(), 2);
    }
}
