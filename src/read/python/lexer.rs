//! The Python reader's lexer: bytes, whitespace and comments, the budget of
//! entries, strings and numbers (with the printf style that wrote them),
//! and skipping a statement that is not ours.

use super::*;

impl<'a> Parser<'a> {
    pub(super) fn peek(&self) -> Option<u8> {
        self.b.get(self.pos).copied()
    }

    pub(super) fn peek_at(&self, offset: usize) -> Option<u8> {
        self.b.get(offset).copied()
    }

    pub(super) fn eat(&mut self, byte: u8) -> bool {
        if self.peek() == Some(byte) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    pub(super) fn expect(&mut self, byte: u8, what: &str) -> Result<(), Error> {
        if self.eat(byte) { Ok(()) } else { Err(self.expected(self.pos, what)) }
    }

    /// Spaces and tabs (and form feeds) within a line.
    pub(super) fn skip_inline_ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\x0c')) {
            self.pos += 1;
        }
    }

    /// Whitespace inside brackets: line breaks, comments and backslash
    /// continuations included.
    pub(super) fn skip_ws(&mut self) {
        loop {
            match self.peek() {
                Some(b' ' | b'\t' | b'\x0c' | b'\n' | b'\r') => self.pos += 1,
                Some(b'#') => self.skip_to_eol(),
                Some(b'\\') if matches!(self.peek_at(self.pos + 1), Some(b'\n' | b'\r')) => self.pos += 1,
                _ => return,
            }
        }
    }

    pub(super) fn skip_to_eol(&mut self) {
        while let Some(b) = self.peek() {
            if b == b'\n' || b == b'\r' {
                return;
            }
            self.pos += 1;
        }
    }

    /// Consumes one LF, CRLF or bare CR, if there is one.
    pub(super) fn skip_newline(&mut self) {
        match self.peek() {
            Some(b'\n') => self.pos += 1,
            Some(b'\r') => {
                self.pos += 1;
                self.eat(b'\n');
            }
            _ => {}
        }
    }

    pub(super) fn ident_at(&self, offset: usize) -> Option<&'a str> {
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

    pub(super) fn take_budget(&mut self) -> Result<(), Error> {
        if self.budget == 0 {
            return Err(self.err(
                self.pos,
                format!("more than {MAX_ENTRIES} list items and appends; expected a smaller motion file"),
            ));
        }
        self.budget -= 1;
        Ok(())
    }

    pub(super) fn string(&mut self) -> Result<String, Error> {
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

    /// A number of the data (times, values, handle offsets), whose spelling
    /// counts towards the file's number style.
    pub(super) fn data_number(&mut self, what: &str) -> Result<f64, Error> {
        let start = self.pos;
        let value = self.number(what)?;
        let token = &self.text[start..self.pos];
        let style = classify(token);
        self.styles.numbers += 1;
        self.styles.fixed5 += usize::from(style.fixed5);
        self.styles.g6 += usize::from(style.g6);
        Ok(value)
    }

    pub(super) fn number(&mut self, what: &str) -> Result<f64, Error> {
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

    pub(super) fn malformed_number(&self, start: usize, what: &str) -> Error {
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
    pub(super) fn skip_statement(&mut self) -> Result<(), Error> {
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

    pub(super) fn skip_string(&mut self, quote: u8) -> Result<(), Error> {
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
}

/// Which printf styles could have written a number token.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Spelling {
    /// `%.5f`: five decimals, no exponent.
    pub(super) fixed5: bool,
    /// `%g` with 6 significant digits: shortest form, no trailing zeros.
    pub(super) g6: bool,
}

pub(super) fn classify(token: &str) -> Spelling {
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
