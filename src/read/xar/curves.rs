//! The `.xar` reader's curves: an `ActuatorCurve`'s attributes, its keys
//! and their tangents, checked and turned into a [`Curve`].

use super::*;

impl<'a> Parser<'a> {
    pub(super) fn parse_uint(&self, a: &Attr, element: &str, name: &str) -> Result<u32, Error> {
        a.value.trim().parse::<u32>().map_err(|_| {
            self.s.error_at(a.offset, format!("{element} has {name}=\"{}\"; expected a non-negative integer", a.value))
        })
    }

    pub(super) fn curve_start(&mut self, e: &Element, owner: Option<usize>) -> Result<(), Error> {
        self.total_curves += 1;
        if self.total_curves > MAX_CURVES {
            return Err(self.s.error_at(e.offset, format!("more than {MAX_CURVES} ActuatorCurves; refusing the file")));
        }
        self.markers.curves += 1;
        if e.has("recordable") {
            self.markers.curves_with_recordable += 1;
        }
        let actuator = match e.attr("actuator") {
            Some(a) if !a.value.trim().is_empty() => a.value.trim().to_string(),
            _ => {
                return Err(self.s.error_at(
                    e.offset,
                    "ActuatorCurve has no `actuator`; expected the NAOqi joint name, e.g. actuator=\"LKneePitch\"",
                ));
            }
        };
        let hand = is_hand(&actuator);
        let unit_attr = e.attr("unit");
        let unit_code = match unit_attr {
            None => {
                self.markers.curve_without_unit = true;
                None
            }
            Some(a) => match a.value.trim() {
                "None" | "-1" => {
                    self.markers.unit_undefined = true;
                    None
                }
                "0" => Some(0),
                "1" => Some(1),
                other => {
                    return Err(self.s.error_at(
                        a.offset,
                        format!("curve `{actuator}` has unit=\"{other}\"; expected -1, 0 (degrees), 1 (ratio) or None"),
                    ));
                }
            },
        };
        let scale = match unit_code {
            Some(0) => DEGREE,
            Some(_) => 1.0,
            None if hand => 1.0,
            None => DEGREE,
        };
        if let Some(i) = owner {
            match unit_code {
                Some(0) if hand => self.timelines[i].warnings.push(format!(
                    "curve `{actuator}` has unit=\"0\" (degrees): Choregraphe scales its values by π/180 although the hand takes a 0..1 ratio"
                )),
                Some(1) if !hand => self.timelines[i].warnings.push(format!(
                    "curve `{actuator}` has unit=\"1\" (ratio): its values are passed to ALMotion unscaled, as radians"
                )),
                _ => {}
            }
        }
        let muted = e.attr("mute").is_some_and(|a| a.value.trim() == "1");
        self.curve = Some(CurveState {
            actuator,
            scale,
            unit: if hand { CurveUnit::Ratio } else { CurveUnit::Radian },
            muted,
            timeline: owner,
            keys: Vec::new(),
        });
        Ok(())
    }

    pub(super) fn key_start(&mut self, e: &Element) -> Result<(), Error> {
        self.total_keys += 1;
        if self.total_keys > MAX_KEYS {
            return Err(self.s.error_at(e.offset, format!("more than {MAX_KEYS} keys; refusing the file")));
        }
        let Some(curve) = self.curve.as_ref() else { return Ok(()) };
        let number = curve.keys.len() + 1;
        let joint = &curve.actuator;
        let frame = match e.attr("frame") {
            Some(a) => a.value.trim().parse::<i64>().ok().filter(|f| *f >= 0).ok_or_else(|| {
                self.s.error_at(
                    a.offset,
                    format!(
                        "curve `{joint}`: key {number} has frame=\"{}\"; expected a non-negative integer frame number",
                        a.value
                    ),
                )
            })?,
            None => {
                return Err(self.s.error_at(
                    e.offset,
                    format!("curve `{joint}`: key {number} has no `frame`; expected frame=\"<integer>\""),
                ));
            }
        };
        let value = match e.attr("value") {
            Some(a) => parse_decimal(&a.value).ok_or_else(|| {
                self.s.error_at(
                    a.offset,
                    format!("curve `{joint}`: key {number} at frame {frame} has value=\"{}\"; expected a finite decimal number", a.value),
                )
            })?,
            None => {
                return Err(self.s.error_at(
                    e.offset,
                    format!("curve `{joint}`: key {number} at frame {frame} has no `value`; expected value=\"<number>\""),
                ));
            }
        };
        let none = RawTangent { left: true, interpolation: Interpolation::Bezier, abscissa: 0.0, ordinate: 0.0 };
        self.key = Some(RawKey { offset: e.offset, frame, value, tangents: [none; 2], tangent_count: 0 });
        Ok(())
    }

    pub(super) fn tangent(&mut self, e: &Element) -> Result<(), Error> {
        let (Some(curve), Some(key)) = (self.curve.as_ref(), self.key.as_ref()) else { return Ok(()) };
        let joint = &curve.actuator;
        let frame = key.frame;
        let here = |what: String| format!("curve `{joint}`: key at frame {frame}: {what}");
        if key.tangent_count >= 2 {
            return Err(self.s.error_at(
                e.offset,
                here("more than 2 Tangents; expected none or exactly 2 (one left, one right)".into()),
            ));
        }
        let left = match e.attr("side") {
            Some(a) => match a.value.trim() {
                "left" => true,
                "right" => false,
                other => {
                    return Err(self.s.error_at(
                        a.offset,
                        here(format!("Tangent side=\"{other}\"; expected \"left\" or \"right\"")),
                    ));
                }
            },
            None => {
                return Err(self.s.error_at(
                    e.offset,
                    here("Tangent has no `side`; expected side=\"left\" or side=\"right\"".into()),
                ));
            }
        };
        let interpolation = match e.attr("interpType") {
            Some(a) => match a.value.trim() {
                "bezier" => Interpolation::Bezier,
                "linear" => Interpolation::Linear,
                "constant" => Interpolation::Constant,
                other => {
                    return Err(self.s.error_at(
                        a.offset,
                        here(format!(
                            "Tangent interpType=\"{other}\"; expected \"bezier\", \"linear\" or \"constant\""
                        )),
                    ));
                }
            },
            None => {
                return Err(self.s.error_at(
                    e.offset,
                    here("Tangent has no `interpType`; expected \"bezier\", \"linear\" or \"constant\"".into()),
                ));
            }
        };
        let number = |name: &str| -> Result<f64, Error> {
            match e.attr(name) {
                Some(a) => parse_decimal(&a.value).ok_or_else(|| {
                    self.s.error_at(
                        a.offset,
                        here(format!("Tangent {name}=\"{}\"; expected a finite decimal number", a.value)),
                    )
                }),
                None => Err(self
                    .s
                    .error_at(e.offset, here(format!("Tangent has no `{name}`; expected {name}=\"<number>\"")))),
            }
        };
        let abscissa = number("abscissaParam")?;
        let ordinate = number("ordinateParam")?;
        let tangent = RawTangent { left, interpolation, abscissa, ordinate };
        if let Some(key) = self.key.as_mut() {
            key.tangents[key.tangent_count] = tangent;
            key.tangent_count += 1;
        }
        Ok(())
    }

    pub(super) fn key_end(&mut self) -> Result<(), Error> {
        let (Some(curve), Some(key)) = (self.curve.as_mut(), self.key.take()) else { return Ok(()) };
        let joint = &curve.actuator;
        match key.tangents() {
            [] => {}
            [a, b] if a.left != b.left => {}
            [a, _] => {
                let side = if a.left { "left" } else { "right" };
                return Err(self.s.error_at(
                    key.offset,
                    format!("curve `{joint}`: key at frame {}: both Tangents are side=\"{side}\"; expected one left and one right", key.frame),
                ));
            }
            other => {
                return Err(self.s.error_at(
                    key.offset,
                    format!(
                        "curve `{joint}`: key at frame {} has {} Tangent(s); expected none or exactly 2 (one left, one right)",
                        key.frame,
                        other.len()
                    ),
                ));
            }
        }
        curve.keys.push(key);
        Ok(())
    }

    pub(super) fn curve_end(&mut self) -> Result<(), Error> {
        let Some(curve) = self.curve.take() else { return Ok(()) };
        if curve.keys.is_empty() {
            return Ok(());
        }
        let Some(ti) = curve.timeline else {
            self.orphan_keys += curve.keys.len();
            return Ok(());
        };
        if !self.timelines[ti].enabled {
            self.timelines[ti].ignored_keys += curve.keys.len();
            return Ok(());
        }
        for (i, pair) in curve.keys.windows(2).enumerate() {
            if pair[1].frame <= pair[0].frame {
                let number = i + 2;
                return Err(self.s.error_at(
                    pair[1].offset,
                    format!(
                        "curve `{}`: key {number} at frame {} is not after frame {}; expected strictly increasing frames",
                        curve.actuator, pair[1].frame, pair[0].frame
                    ),
                ));
            }
        }
        let tl = &self.timelines[ti];
        let Some(fps) = tl.fps else {
            return Err(self.s.error_at(
                tl.offset,
                format!("the Timeline holding curve `{}` has no `fps`; expected e.g. fps=\"25\"", curve.actuator),
            ));
        };
        let start_frame = tl.start_frame.unwrap_or(0);
        let fps_f = f64::from(fps);
        let placeholder = Handle::flat(Interpolation::BezierAuto, 0.0);
        let keys: Vec<Key> = curve
            .keys
            .iter()
            .map(|k| Key {
                time_s: (k.frame - i64::from(start_frame)) as f64 / fps_f,
                value: k.value * curve.scale,
                left: placeholder,
                right: placeholder,
            })
            .collect();
        let mut out = Curve { joint: curve.actuator.clone(), unit: curve.unit, muted: curve.muted, keys };
        // Handles Choregraphe computes, for keys written without tangents.
        let auto = curve.keys.iter().any(|k| k.tangent_count == 0).then(|| {
            let mut auto = out.clone();
            auto.rebuild_auto_handles_as_choregraphe(fps, start_frame, curve.scale);
            auto.keys
        });
        let mut wrong_way = 0;
        for (i, (key, raw)) in out.keys.iter_mut().zip(&curve.keys).enumerate() {
            if let (0, Some(auto)) = (raw.tangent_count, &auto) {
                key.left = auto[i].left;
                key.right = auto[i].right;
                continue;
            }
            for t in raw.tangents() {
                let handle =
                    Handle { interpolation: t.interpolation, dt_s: t.abscissa / fps_f, dv: t.ordinate * curve.scale };
                if (t.left && t.abscissa > 0.0) || (!t.left && t.abscissa < 0.0) {
                    wrong_way += 1;
                }
                if t.left {
                    key.left = handle;
                } else {
                    key.right = handle;
                }
            }
        }
        let tl = &mut self.timelines[ti];
        if wrong_way > 0 {
            tl.warnings.push(format!(
                "curve `{}`: {wrong_way} tangent(s) point away from their segment (left abscissa > 0 or right < 0); ALMath may play them oddly",
                out.joint
            ));
        }
        let before = curve.keys.iter().filter(|k| k.frame < i64::from(start_frame)).count();
        if before > 0 {
            tl.before_start.push((out.joint.clone(), before));
        }
        if curve.keys.iter().any(|k| k.frame == i64::from(start_frame)) {
            tl.on_start.push(out.joint.clone());
        }
        if tl.curves.iter().any(|c| c.joint == out.joint) {
            tl.warnings
                .push(format!("curve `{}` appears more than once in this timeline; every copy is kept", out.joint));
        }
        tl.curves.push(out);
        Ok(())
    }

    /// Records whether a `</content>` closing tag starts its line.
    pub(super) fn note_content_indent(&mut self, offset: usize) {
        let before = &self.s.text()[..offset.min(self.s.text().len())];
        let line_start = before.rfind(['\n', '\r']).map_or(0, |i| i + 1);
        if line_start == offset {
            self.markers.content_at_column_one += 1;
        } else if before[line_start..].chars().all(|c| c == ' ' || c == '\t') {
            self.markers.content_indented += 1;
        }
    }
}
