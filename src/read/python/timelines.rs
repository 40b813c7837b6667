//! The Python reader's timeline building: each export's lists checked and
//! turned into an [`Item`], the frame rate and start frame inferred, the
//! file's generation named.

use super::*;

impl<'a> Parser<'a> {
    pub(super) fn finish(mut self) -> Result<ReadMotion, Error> {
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
        if !any_header && self.expect_header {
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

    pub(super) fn export_to_item(&mut self, export: Export, file_form: Option<Form>) -> Result<(Item, Form), Error> {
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
        let (name, plan) = match export.plan_cm {
            Some(cm) => (
                Some(format!("{} cm", crate::number::format_g(cm, 6))),
                Some(BoxPlan { group: String::new(), chair_height_m: cm / 100.0 }),
            ),
            None => (export.name, None),
        };
        Ok((Item { name, timeline, plan, notes: export.notes }, form))
    }

    pub(super) fn curve_warnings(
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

    pub(super) fn infer_fps(&mut self, curves: &[Curve], at: usize) -> u32 {
        if let Some(fps) = frame_rate(curves) {
            return fps;
        }
        self.warn(Some(at), "the key times are not on the frame grid of any usual frame rate; assumed 25 fps".into());
        25
    }

    pub(super) fn infer_start_frame(&mut self, curves: &[Curve], fps: u32, at: usize) -> u32 {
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

    pub(super) fn generation(&self) -> String {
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
