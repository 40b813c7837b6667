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
//! # stsc's own files
//!
//! The notes stsc writes above an export (`# check: ...`, `# balance:
//! ...`, `# placement: ...`, [`crate::emit::plan_notes`]) are kept with
//! it ([`Item::notes`]). A box script stsc wrote holds one export per chair
//! height, each followed by `PLANS.append((cm, names, times, keys, ...))`;
//! [`read_box_plans`] reads it, each export an item named `<cm> cm` with
//! its [`BoxPlan`].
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
//!
//! # Files
//!
//! This file holds the parser's state and its messages; `lexer.rs` the
//! bytes, strings and numbers; `grammar.rs` the statements and lists;
//! `timelines.rs` the checks and the timelines built from each export.

mod grammar;
mod lexer;
#[cfg(test)]
mod tests;
mod timelines;

use std::cell::Cell;
use std::collections::HashMap;

use crate::error::{Error, Location};
use crate::read::{BoxPlan, InputFormat, Item, ReadMotion};
use crate::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

pub use crate::timeline::frame_rate;

/// The most appends and list items (times, keys) read from one file.
pub const MAX_ENTRIES: usize = 1_000_000;

/// The longest joint name accepted, characters.
pub const MAX_NAME_CHARS: usize = 100;

/// The most warnings reported for one file; the rest are counted.
const MAX_WARNINGS: usize = 50;

/// Reads every Choregraphe Python export in `text`; `origin` names the
/// file in messages.
pub fn read(text: &str, origin: &str) -> Result<ReadMotion, Error> {
    let mut parser = Parser::new(text, origin);
    parser.run()?;
    parser.finish()
}

/// Reads the plans of a box's script that stsc wrote (`src/emit/python.rs`,
/// `templates/python/box.py.j2`): one export per chair height, each
/// followed by `PLANS.append((cm, names, times, keys, ...))`. Each plan
/// gives an [`Item`] named `<cm> cm` with its [`BoxPlan`] (its group left
/// empty for the caller) and the notes written above it.
pub fn read_box_plans(text: &str, origin: &str) -> Result<ReadMotion, Error> {
    let mut parser = Parser::new(text, origin);
    parser.expect_header = false;
    parser.run()?;
    parser.finish()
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
    /// stsc's notes about the export (`# check: ...`), before its reset.
    notes: Vec<String>,
    /// The chair height of a box's plan, cm (`PLANS.append((cm, names,
    /// ...))` after the appends).
    plan_cm: Option<f64>,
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
    /// stsc's notes seen since the last export's appends, for the next one.
    pending_notes: Vec<String>,
    /// Whether a missing Choregraphe header line is worth a warning (not in
    /// a box's script, which has none).
    expect_header: bool,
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
            pending_notes: Vec::new(),
            expect_header: true,
            def_scope: None,
            warnings: Vec::new(),
            suppressed_warnings: 0,
            implicit_start: false,
            cursor: Cell::new((0, 1, 0)),
        }
    }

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
}
