//! The Python reader's grammar: the statements of an export (resets and
//! `names`/`times`/`keys` appends, `def` blocks, the header comment) and
//! the lists they append.

use super::*;

impl<'a> Parser<'a> {
    pub(super) fn run(&mut self) -> Result<(), Error> {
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
                    self.note_comment(start);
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
                Some("PLANS") if line_start && self.text[start..].starts_with("PLANS.append((") => {
                    self.plan_height(start);
                    self.skip_statement()?;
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
    pub(super) fn starts_our_statement(&self, mut offset: usize) -> bool {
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

    pub(super) fn statement(&mut self, list: &'a str, start: usize, indent: usize) -> Result<(), Error> {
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

    pub(super) fn reset(&mut self, at: usize, indent: usize) {
        if let Some(export) = self.exports.last_mut()
            && !export.has_appends()
        {
            if export.header.is_none() {
                export.header = self.pending_header.take();
            }
            export.notes.append(&mut self.pending_notes);
        } else {
            let name = self.def_scope.as_ref().filter(|(_, d)| indent > *d).map(|(n, _)| n.clone());
            let notes = std::mem::take(&mut self.pending_notes);
            self.exports.push(Export { at, name, header: self.pending_header.take(), notes, ..Export::default() });
        }
    }

    /// The export appends go to, started implicitly if no reset came first.
    pub(super) fn current(&mut self, at: usize) -> &mut Export {
        if self.exports.is_empty() {
            self.implicit_start = true;
            let header = self.pending_header.take();
            let notes = std::mem::take(&mut self.pending_notes);
            self.exports.push(Export { at, header, notes, ..Export::default() });
        }
        let last = self.exports.len() - 1;
        &mut self.exports[last]
    }

    pub(super) fn header_comment(&mut self, start: usize) {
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

    /// A comment holding one of stsc's notes about a plan (`# check: ...`,
    /// `# balance: ...`, `# placement: ...`, as [`crate::emit::plan_notes`]
    /// writes them): kept for the export it stands before.
    pub(super) fn note_comment(&mut self, start: usize) {
        let line = self.text[start + 1..self.pos].trim();
        if !["check: ", "balance: ", "placement: "].iter().any(|p| line.starts_with(p)) {
            return;
        }
        match self.exports.last_mut() {
            Some(export) if !export.has_appends() => export.notes.push(line.to_string()),
            _ => self.pending_notes.push(line.to_string()),
        }
    }

    /// `PLANS.append((cm, names, times, keys, ...))` at `start`: the chair
    /// height of the export just read, if the statement says one (anything
    /// else is left to skip as someone else's code).
    pub(super) fn plan_height(&mut self, start: usize) {
        self.pos = start + "PLANS.append((".len();
        self.skip_inline_ws();
        let height = self.number("a chair height").ok().filter(|h| h.is_finite() && *h > 0.0);
        self.skip_inline_ws();
        let plan = height.filter(|_| self.text[self.pos..].starts_with(", names, times, keys"));
        if let (Some(cm), Some(export)) = (plan, self.exports.last_mut()) {
            if export.has_appends() && export.plan_cm.is_none() {
                export.plan_cm = Some(cm);
            }
        }
        self.pos = start;
    }

    pub(super) fn append(&mut self, list: &str, start: usize) -> Result<(), Error> {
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
    pub(super) fn joint_label(&self, list_len: impl Fn(&Export) -> usize) -> String {
        match self.exports.last() {
            Some(e) => match e.names.get(list_len(e)) {
                Some((name, _)) => format!("joint `{name}`"),
                None => format!("joint number {}", list_len(e) + 1),
            },
            None => "joint number 1".into(),
        }
    }

    /// `[` opening a data list, counting whether a space follows it.
    pub(super) fn open_list(&mut self, what: &str) -> Result<(), Error> {
        self.expect(b'[', what)?;
        match self.peek() {
            Some(b' ') => self.styles.spaced += 1,
            Some(b']') => {}
            _ => self.styles.tight += 1,
        }
        Ok(())
    }

    pub(super) fn times_list(&mut self) -> Result<Vec<f64>, Error> {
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

    pub(super) fn key_list(&mut self) -> Result<KeyList, Error> {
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

    pub(super) fn bezier_key(&mut self) -> Result<RawKey, Error> {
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

    pub(super) fn handle(&mut self, side: &str) -> Result<RawHandle, Error> {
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

    pub(super) fn type_code(&mut self) -> Result<Interpolation, Error> {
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
}
