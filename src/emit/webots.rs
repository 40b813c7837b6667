//! Webots `.motion` writer (formats.md §6.1).
//!
//! A `.motion` file is a table of poses that Webots' motion player
//! interpolates linearly. [`write()`] samples every unmuted curve of a
//! [`Timeline`] with the ALMath evaluator ([`Curve::evaluate`]) every
//! `step_s` seconds from 0 to the timeline's duration, the end included,
//! and writes the current layout:
//!
//! ```text
//! #WEBOTS_MOTION,V1.0,HeadPitch,HeadYaw
//! 00:00:000,Pose1,0.1,-0.2
//! 00:00:040,Pose2,0.104,-0.19
//! ```
//!
//! Joints are in alphabetical order; times are `MM:SS:mmm`, whole
//! milliseconds, strictly increasing; values are radians (the 0..1 ratio
//! for the hands) printed with [`NumberStyle::G6`]. Before a curve's first
//! key its first value is written (Webots holds the first pose too; it does
//! not blend from the robot's current position), after its last key its
//! last value. The output has LF line endings and ends with a newline.

use crate::number::NumberStyle;
use crate::timeline::{Curve, Timeline};

/// The sampling step Webots' own NAO motions use, seconds (25 poses per s).
pub const DEFAULT_STEP_S: f64 = 0.040;

/// The smallest step, seconds: Webots times are whole milliseconds.
pub const MIN_STEP_S: f64 = 0.001;

/// The most poses [`write()`] writes in one file.
pub const MAX_POSES: usize = 1_000_000;

/// Why a timeline cannot be written as a Webots motion. Key indices are
/// 0-based, times in seconds.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WebotsError {
    #[error(
        "the sampling step is {0} s; expected a finite step of at least 0.001 s (Webots times are whole milliseconds)"
    )]
    BadStep(f64),
    #[error("the timeline has no unmuted curve; expected at least one curve to sample")]
    NoCurves,
    #[error("joint name {0:?} cannot be written to a .motion file; expected ASCII letters, digits and `_` only")]
    BadJointName(String),
    #[error("joint `{0}` has two unmuted curves; expected at most one curve per joint")]
    DuplicateJoint(String),
    #[error("joint `{joint}` has no keys; expected at least one key per sampled curve")]
    EmptyCurve { joint: String },
    #[error("joint `{joint}`, key {index}: the {what} is {value}; expected a finite number")]
    NotFinite { joint: String, index: usize, what: &'static str, value: f64 },
    #[error("joint `{joint}`, key {index}: time {time_s} s is negative; expected times from 0 s on")]
    NegativeTime { joint: String, index: usize, time_s: f64 },
    #[error(
        "joint `{joint}`, key {index}: time {time_s} s is not after the previous key's {previous_s} s; \
         expected strictly increasing times"
    )]
    TimesNotIncreasing { joint: String, index: usize, time_s: f64, previous_s: f64 },
    #[error("sampling {duration_s} s every {step_s} s gives more than {MAX_POSES} poses; expected a larger step")]
    TooManyPoses { duration_s: f64, step_s: f64 },
}

impl From<WebotsError> for crate::error::Error {
    fn from(err: WebotsError) -> crate::error::Error {
        crate::error::Error::Invalid { location: None, message: err.to_string() }
    }
}

/// Writes `timeline` as a Webots `.motion` file sampled every `step_s`
/// seconds ([`DEFAULT_STEP_S`] is Webots' usual 40 ms).
pub fn write(timeline: &Timeline, step_s: f64) -> Result<String, WebotsError> {
    if !step_s.is_finite() || step_s < MIN_STEP_S {
        return Err(WebotsError::BadStep(step_s));
    }
    let curves = validate(timeline)?;
    let duration_s = curves.iter().filter_map(|c| c.keys.last()).map(|k| k.time_s).fold(0.0, f64::max);
    let samples = sample_times(duration_s, step_s)?;

    let mut out = String::from("#WEBOTS_MOTION,V1.0");
    for curve in &curves {
        out.push(',');
        out.push_str(&curve.joint);
    }
    out.push('\n');
    for (index, &(ms, time_s)) in samples.iter().enumerate() {
        out.push_str(&format_ms(ms));
        out.push_str(&format!(",Pose{}", index + 1));
        for curve in &curves {
            out.push(',');
            out.push_str(&NumberStyle::G6.format(curve.evaluate(time_s)));
        }
        out.push('\n');
    }
    Ok(out)
}

/// `(milliseconds, seconds)` of every pose: each step from 0, then the end
/// itself if it is not on the step grid. When the end rounds to the same
/// millisecond as the last step, the end replaces that step.
fn sample_times(duration_s: f64, step_s: f64) -> Result<Vec<(u64, f64)>, WebotsError> {
    let steps = (duration_s / step_s + 1e-9).floor();
    if steps >= MAX_POSES as f64 {
        return Err(WebotsError::TooManyPoses { duration_s, step_s });
    }
    let steps = steps as usize;
    let mut samples: Vec<(u64, f64)> = Vec::with_capacity(steps + 2);
    for k in 0..=steps {
        let t = (k as f64 * step_s).min(duration_s);
        samples.push((to_ms(t), t));
    }
    let end = (to_ms(duration_s), duration_s);
    match samples.last_mut() {
        Some(last) if last.0 == end.0 => *last = end,
        _ => samples.push(end),
    }
    Ok(samples)
}

fn to_ms(time_s: f64) -> u64 {
    (time_s * 1000.0).round().max(0.0) as u64
}

/// `MM:SS:mmm`; minutes take more digits past 99.
fn format_ms(ms: u64) -> String {
    format!("{:02}:{:02}:{:03}", ms / 60_000, (ms / 1000) % 60, ms % 1000)
}

fn validate(timeline: &Timeline) -> Result<Vec<&Curve>, WebotsError> {
    let mut curves: Vec<&Curve> = timeline.curves.iter().filter(|c| !c.muted).collect();
    if curves.is_empty() {
        return Err(WebotsError::NoCurves);
    }
    curves.sort_by(|a, b| a.joint.cmp(&b.joint));
    for curve in &curves {
        let name_ok = !curve.joint.is_empty() && curve.joint.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_');
        if !name_ok {
            return Err(WebotsError::BadJointName(curve.joint.clone()));
        }
    }
    if let Some(pair) = curves.windows(2).find(|p| p[0].joint == p[1].joint) {
        return Err(WebotsError::DuplicateJoint(pair[0].joint.clone()));
    }
    for curve in &curves {
        let joint = || curve.joint.clone();
        if curve.keys.is_empty() {
            return Err(WebotsError::EmptyCurve { joint: joint() });
        }
        for (index, key) in curve.keys.iter().enumerate() {
            // The evaluator uses every number of a key.
            let numbers = [
                ("time", key.time_s),
                ("value", key.value),
                ("left handle's dt", key.left.dt_s),
                ("left handle's dv", key.left.dv),
                ("right handle's dt", key.right.dt_s),
                ("right handle's dv", key.right.dv),
            ];
            if let Some(&(what, value)) = numbers.iter().find(|(_, v)| !v.is_finite()) {
                return Err(WebotsError::NotFinite { joint: joint(), index, what, value });
            }
            if key.time_s < 0.0 {
                return Err(WebotsError::NegativeTime { joint: joint(), index, time_s: key.time_s });
            }
            if index > 0 && key.time_s <= curve.keys[index - 1].time_s {
                let previous_s = curve.keys[index - 1].time_s;
                return Err(WebotsError::TimesNotIncreasing { joint: joint(), index, time_s: key.time_s, previous_s });
            }
        }
    }
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeline::{CurveUnit, Handle, Interpolation, Key};

    fn linear_key(time_s: f64, value: f64) -> Key {
        Key {
            time_s,
            value,
            left: Handle::flat(Interpolation::Linear, 0.0),
            right: Handle::flat(Interpolation::Linear, 0.0),
        }
    }

    fn timeline(curves: Vec<(&str, Vec<(f64, f64)>)>) -> Timeline {
        let curves = curves
            .into_iter()
            .map(|(joint, keys)| Curve {
                joint: joint.into(),
                unit: CurveUnit::Radian,
                muted: false,
                keys: keys.into_iter().map(|(t, v)| linear_key(t, v)).collect(),
            })
            .collect();
        Timeline { fps: 25, start_frame: 0, curves }
    }

    #[test]
    fn samples_every_step_and_the_end() {
        let t = timeline(vec![("HeadYaw", vec![(0.1, 1.0), (0.1 + 0.1, 0.0)]), ("HeadPitch", vec![(0.05, 0.5)])]);
        let text = write(&t, 0.04).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "#WEBOTS_MOTION,V1.0,HeadPitch,HeadYaw");
        let times: Vec<&str> = lines[1..].iter().map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(times, ["00:00:000", "00:00:040", "00:00:080", "00:00:120", "00:00:160", "00:00:200"]);
        // HeadYaw holds 1 until 0.1 s, then falls linearly to 0 at 0.2 s.
        let yaw: Vec<f64> = lines[1..].iter().map(|l| l.split(',').nth(3).unwrap().parse().unwrap()).collect();
        let want = [1.0, 1.0, 1.0, 0.8, 0.4, 0.0];
        for (got, want) in yaw.iter().zip(want) {
            assert!((got - want).abs() < 1e-6, "{yaw:?}");
        }
        assert!(lines[1].starts_with("00:00:000,Pose1,0.5,"));
        assert!(text.ends_with("Pose6,0.5,0\n"));
    }

    #[test]
    fn an_end_off_the_grid_gets_its_own_pose() {
        let t = timeline(vec![("HeadYaw", vec![(0.05, 1.0), (0.13, 0.0)])]);
        let text = write(&t, 0.04).unwrap();
        let times: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(times, ["00:00:000", "00:00:040", "00:00:080", "00:00:120", "00:00:130"]);
        // Within half a millisecond of the end, the end replaces the last step.
        let t = timeline(vec![("HeadYaw", vec![(0.05, 1.0), (0.1202, 0.0)])]);
        let text = write(&t, 0.04).unwrap();
        assert!(text.trim_end().ends_with("00:00:120,Pose4,0"), "{text}");
    }

    #[test]
    fn minutes_and_seconds_are_split() {
        assert_eq!(format_ms(0), "00:00:000");
        assert_eq!(format_ms(61_234), "01:01:234");
        assert_eq!(format_ms(6_000_001), "100:00:001");
    }

    #[test]
    fn refuses_bad_steps_and_timelines() {
        let ok = timeline(vec![("HeadYaw", vec![(0.0, 1.0)])]);
        assert!(write(&ok, 0.001).is_ok());
        for step in [0.0, -0.04, 0.0009, f64::NAN, f64::INFINITY] {
            assert!(matches!(write(&ok, step), Err(WebotsError::BadStep(_))), "{step}");
        }
        assert_eq!(write(&timeline(vec![]), 0.04), Err(WebotsError::NoCurves));
        let bad = timeline(vec![("Head,Yaw", vec![(0.0, 1.0)])]);
        assert!(matches!(write(&bad, 0.04), Err(WebotsError::BadJointName(_))));
        let bad = timeline(vec![("HeadYaw", vec![(0.5, 1.0), (0.5, 2.0)])]);
        assert!(matches!(write(&bad, 0.04), Err(WebotsError::TimesNotIncreasing { index: 1, .. })));
        let bad = timeline(vec![("HeadYaw", vec![(-0.5, 1.0)])]);
        assert!(matches!(write(&bad, 0.04), Err(WebotsError::NegativeTime { .. })));
        let bad = timeline(vec![("HeadYaw", vec![(0.5, f64::NAN)])]);
        assert!(matches!(write(&bad, 0.04), Err(WebotsError::NotFinite { what: "value", .. })));
        let bad = timeline(vec![("HeadYaw", vec![]), ("HeadPitch", vec![(0.1, 0.0)])]);
        assert!(matches!(write(&bad, 0.04), Err(WebotsError::EmptyCurve { .. })));
        let long = timeline(vec![("HeadYaw", vec![(0.0, 0.0), (2000.0, 1.0)])]);
        assert!(matches!(write(&long, 0.001), Err(WebotsError::TooManyPoses { .. })));
    }
}
