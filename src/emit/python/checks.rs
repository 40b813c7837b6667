//! What a timeline must be for ALMotion to play it from a Python export
//! (formats.md §3.4), and its lists formatted for the script.

use serde::Serialize;

use super::{PythonError, PythonExport, TIME_TOLERANCE_S};
use crate::number::{NumberStyle, f32_round};
use crate::timeline::{Curve, CurveUnit, Handle, Key, Timeline};

/// One joint's block, its numbers already formatted.
#[derive(Debug, Serialize)]
pub(super) struct Block<'a> {
    pub name: &'a str,
    /// The items of the times list, without brackets.
    pub times: String,
    /// The items of the keys list, without brackets.
    pub keys: String,
}

/// The unmuted curves in writing order, once every check has passed.
pub(super) fn validate(timeline: &Timeline, export: PythonExport) -> Result<Vec<&Curve>, PythonError> {
    if timeline.fps == 0 {
        return Err(PythonError::ZeroFps);
    }
    let mut curves: Vec<&Curve> = timeline.curves.iter().filter(|c| !c.muted).collect();
    if curves.is_empty() {
        return Err(PythonError::NoCurves);
    }
    curves.sort_by(|a, b| a.joint.cmp(&b.joint));
    for curve in &curves {
        check_joint_name(&curve.joint)?;
    }
    if let Some(pair) = curves.windows(2).find(|p| p[0].joint == p[1].joint) {
        return Err(PythonError::DuplicateJoint(pair[0].joint.clone()));
    }
    let one_frame_s = 1.0 / f64::from(timeline.fps);
    for curve in &curves {
        check_keys(curve, export, one_frame_s, timeline.fps)?;
        if export == PythonExport::Bezier {
            check_handles(curve)?;
        }
    }
    Ok(curves)
}

/// A joint name goes between double quotes in the script: allow only what
/// NAOqi joint names use, so that no name can change the program.
pub(super) fn check_joint_name(name: &str) -> Result<(), PythonError> {
    let ok = !name.is_empty() && name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_');
    if ok { Ok(()) } else { Err(PythonError::BadJointName(name.to_string())) }
}

fn check_keys(curve: &Curve, export: PythonExport, one_frame_s: f64, fps: u32) -> Result<(), PythonError> {
    let joint = || curve.joint.clone();
    if curve.keys.is_empty() {
        return Err(PythonError::EmptyCurve { joint: joint() });
    }
    for (index, key) in curve.keys.iter().enumerate() {
        let mut numbers = vec![("time", key.time_s), ("value", key.value)];
        if export == PythonExport::Bezier {
            numbers.extend([
                ("left handle's dt", key.left.dt_s),
                ("left handle's dv", key.left.dv),
                ("right handle's dt", key.right.dt_s),
                ("right handle's dv", key.right.dv),
            ]);
        }
        if let Some((what, value)) = numbers.into_iter().find(|(_, v)| !v.is_finite()) {
            return Err(PythonError::NotFinite { joint: joint(), index, what, value });
        }
        if curve.unit == CurveUnit::Ratio && !(0.0..=1.0).contains(&key.value) {
            return Err(PythonError::HandOutOfRange { joint: joint(), index, value: key.value });
        }
        if index == 0 {
            if key.time_s < one_frame_s - TIME_TOLERANCE_S {
                return Err(PythonError::FirstKeyTooEarly {
                    joint: joint(),
                    time_s: key.time_s,
                    min_s: one_frame_s,
                    fps,
                });
            }
        } else {
            let previous_s = curve.keys[index - 1].time_s;
            if key.time_s <= previous_s {
                return Err(PythonError::TimesNotIncreasing { joint: joint(), index, time_s: key.time_s, previous_s });
            }
        }
    }
    Ok(())
}

/// The monotonic time axis condition of formats.md §3.4. The first key's
/// left handle shapes the segment from the call (time 0) to the first key.
fn check_handles(curve: &Curve) -> Result<(), PythonError> {
    let keys = &curve.keys;
    let out_of_range = |index: usize, side: &'static str, dt_s: f64, min_s: f64, max_s: f64| {
        PythonError::HandleOutOfRange { joint: curve.joint.clone(), index, side, dt_s, min_s, max_s }
    };
    // Each handle within its own segment first, then the pairs that share
    // a segment.
    for (index, key) in keys.iter().enumerate() {
        let before_s = if index == 0 { key.time_s } else { key.time_s - keys[index - 1].time_s };
        if key.left.dt_s > TIME_TOLERANCE_S || key.left.dt_s < -before_s - TIME_TOLERANCE_S {
            return Err(out_of_range(index, "left", key.left.dt_s, -before_s, 0.0));
        }
        // The last key's right handle shapes nothing; it only must not point
        // backwards.
        let after_s = keys.get(index + 1).map_or(f64::INFINITY, |next| next.time_s - key.time_s);
        if key.right.dt_s < -TIME_TOLERANCE_S || key.right.dt_s > after_s + TIME_TOLERANCE_S {
            return Err(out_of_range(index, "right", key.right.dt_s, 0.0, after_s));
        }
    }
    for (index, pair) in keys.windows(2).enumerate() {
        let d_s = pair[1].time_s - pair[0].time_s;
        let sum_s = pair[0].right.dt_s - pair[1].left.dt_s;
        if sum_s > d_s + TIME_TOLERANCE_S {
            return Err(PythonError::HandlesOverlap { joint: curve.joint.clone(), index, next: index + 1, sum_s, d_s });
        }
    }
    Ok(())
}

pub(super) fn format_block(curve: &Curve, style: NumberStyle, export: PythonExport) -> Result<Block<'_>, PythonError> {
    let mut times = Vec::with_capacity(curve.keys.len());
    let mut previous: Option<f64> = None;
    for (index, key) in curve.keys.iter().enumerate() {
        let text = style.format(f32_round(key.time_s));
        // ALMotion gets the printed number: it too must increase, and the
        // first one must stay positive.
        let printed: f64 = text.parse().map_err(|_| PythonError::Template(format!("unparsable number {text}")))?;
        if printed <= previous.unwrap_or(0.0) {
            return Err(PythonError::TimesCollapse { joint: curve.joint.clone(), index, time_s: key.time_s, text });
        }
        previous = Some(printed);
        times.push(text);
    }
    let keys: Vec<String> = match export {
        PythonExport::Bezier => curve.keys.iter().map(|k| bezier_key(k, style)).collect(),
        PythonExport::Simplified => curve.keys.iter().map(|k| style.format(f32_round(k.value))).collect(),
    };
    Ok(Block { name: &curve.joint, times: times.join(", "), keys: keys.join(", ") })
}

fn bezier_key(key: &Key, style: NumberStyle) -> String {
    let handle = |h: &Handle| format!("[{}, {}, {}]", h.interpolation.code(), style.format(h.dt_s), style.format(h.dv));
    format!("[{}, {}, {}]", style.format(f32_round(key.value)), handle(&key.left), handle(&key.right))
}

/// One provenance entry as `#` comment lines: printable ASCII kept, other
/// characters escaped, line breaks starting new lines.
pub(super) fn comment_lines(entry: &str) -> Vec<String> {
    let normalised = entry.replace("\r\n", "\n").replace('\r', "\n");
    normalised
        .split('\n')
        .map(|line| {
            let mut text = String::with_capacity(line.len());
            for c in line.chars() {
                if c == ' ' || c.is_ascii_graphic() {
                    text.push(c);
                } else {
                    text.push_str(&format!("\\u{{{:x}}}", u32::from(c)));
                }
            }
            let text = text.trim_end();
            if text.is_empty() { "#".to_string() } else { format!("# {text}") }
        })
        .collect()
}
