//! What a reader found, summarised: per timeline its joints, keys, value
//! ranges and the limits it breaks on a robot (`stsc inspect`, as text or
//! JSON).

use serde::Serialize;

use super::ReadMotion;
use crate::number::format_fixed;
use crate::robot::Robot;
use crate::stability::{Violation, limit_violations};
use crate::timeline::{Curve, CurveUnit, Timeline};

/// What `inspect` reports about one file.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Summary {
    pub format: crate::read::InputFormat,
    pub format_name: &'static str,
    pub generation: Option<String>,
    pub robot: String,
    pub timelines: Vec<TimelineSummary>,
    pub warnings: Vec<String>,
}

/// One timeline of the file.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct TimelineSummary {
    pub name: Option<String>,
    pub fps: u32,
    pub start_frame: u32,
    pub duration_s: f64,
    pub keys: usize,
    pub joints: Vec<JointSummary>,
    /// Unknown joints and joint or speed limits exceeded on the robot.
    pub violations: Vec<Violation>,
    /// For a plan of a box stsc wrote: the chair height it is for, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan_chair_height_m: Option<f64>,
    /// The notes stsc wrote with the timeline (`check:`, `balance:`,
    /// `placement:`), if any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// One curve: how many keys, when, and the range of its key values
/// (radians, or the hands' ratio).
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct JointSummary {
    pub name: String,
    pub unit: CurveUnit,
    pub muted: bool,
    pub keys: usize,
    pub first_s: Option<f64>,
    pub last_s: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// Summarises what a reader found.
pub fn summarize(motion: &ReadMotion, robot: &Robot) -> Summary {
    let timelines = motion
        .items
        .iter()
        .map(|item| TimelineSummary {
            plan_chair_height_m: item.plan.as_ref().map(|p| p.chair_height_m),
            notes: item.notes.clone(),
            ..summarize_timeline(item.name.clone(), &item.timeline, robot)
        })
        .collect();
    Summary {
        format: motion.format,
        format_name: motion.format.describe(),
        generation: motion.generation.clone(),
        robot: robot.name.clone(),
        timelines,
        warnings: motion.warnings.clone(),
    }
}

fn summarize_timeline(name: Option<String>, timeline: &Timeline, robot: &Robot) -> TimelineSummary {
    let joints = timeline
        .curves
        .iter()
        .map(|c| {
            let values = c.keys.iter().map(|k| k.value);
            JointSummary {
                name: c.joint.clone(),
                unit: c.unit,
                muted: c.muted,
                keys: c.keys.len(),
                first_s: c.keys.first().map(|k| k.time_s),
                last_s: c.keys.last().map(|k| k.time_s),
                min: values.clone().reduce(f64::min),
                max: values.reduce(f64::max),
            }
        })
        .collect();
    TimelineSummary {
        name,
        fps: timeline.fps,
        start_frame: timeline.start_frame,
        duration_s: timeline.duration_s(),
        keys: timeline.curves.iter().map(|c| c.keys.len()).sum(),
        joints,
        violations: violations(robot, timeline),
        plan_chair_height_m: None,
        notes: Vec::new(),
    }
}

/// [`limit_violations`] of `timeline` every 10 ms, sampling only the curves
/// that could break a limit.
///
/// A curve whose closed-form extremes ([`crate::timeline::Curve::extrema`])
/// stay within its joint's range and speed limit cannot break either at any
/// sample, so leaving it out changes nothing in the result: the check
/// reports each (rule, joint) where a sample first broke it and where worst,
/// and such a curve has no such sample. The extremes are compared with the
/// limits themselves, without the check's tolerances, which absorbs the
/// rounding between closed form and samples. Muted, empty and unknown
/// curves go to the check as they are (it reports unknown joints and skips
/// the others), in their order.
fn violations(robot: &Robot, timeline: &Timeline) -> Vec<Violation> {
    let suspects = Timeline {
        fps: timeline.fps,
        start_frame: timeline.start_frame,
        curves: timeline.curves.iter().filter(|c| may_break_limits(robot, c)).cloned().collect(),
    };
    limit_violations(robot, &suspects, 0.01)
}

/// Whether `curve` has to be sampled to know whether it breaks a limit (see
/// [`violations`]).
fn may_break_limits(robot: &Robot, curve: &Curve) -> bool {
    let (Some(joint), Some(e)) = (robot.joint(&curve.joint), curve.extrema()) else { return true };
    let within = e.min >= joint.limits.lower && e.max <= joint.limits.upper && e.speed_per_s <= joint.velocity_rad_s;
    curve.muted || !within
}

/// The summary as text.
pub fn render_text(summary: &Summary) -> String {
    let mut out = String::new();
    let generation = summary.generation.as_ref().map_or(String::new(), |g| format!(", {g}"));
    out.push_str(&format!("format      {}{generation}\n", summary.format_name));
    out.push_str(&format!("timelines   {}\n", summary.timelines.len()));
    for t in &summary.timelines {
        let name = t.name.as_deref().unwrap_or("(unnamed)");
        out.push_str(&format!(
            "\n{name}: {} fps, start frame {}, {} s, {} joints, {} keys\n",
            t.fps,
            t.start_frame,
            format_fixed(t.duration_s, 2),
            t.joints.len(),
            t.keys
        ));
        if let Some(h) = t.plan_chair_height_m {
            out.push_str(&format!("  plan for a chair {} cm high\n", crate::number::format_g(h * 100.0, 6)));
        }
        for note in &t.notes {
            out.push_str(&format!("  {note}\n"));
        }
        out.push_str(&format!(
            "  {:<16} {:>5} {:>8} {:>8} {:>9} {:>9}\n",
            "joint", "keys", "first s", "last s", "min", "max"
        ));
        for j in &t.joints {
            let time = |x: Option<f64>| x.map_or("-".to_string(), |v| format_fixed(v, 2));
            let (scale, unit) = match j.unit {
                CurveUnit::Radian => (180.0 / std::f64::consts::PI, "deg"),
                CurveUnit::Ratio => (1.0, "ratio"),
            };
            let value = |x: Option<f64>| x.map_or("-".to_string(), |v| format_fixed(v * scale, 2));
            let muted = if j.muted { " (muted)" } else { "" };
            out.push_str(&format!(
                "  {:<16} {:>5} {:>8} {:>8} {:>9} {:>9} {unit}{muted}\n",
                j.name,
                j.keys,
                time(j.first_s),
                time(j.last_s),
                value(j.min),
                value(j.max)
            ));
        }
        if t.violations.is_empty() {
            out.push_str(&format!("  limits: every joint within the limits of `{}`\n", summary.robot));
        } else {
            out.push_str(&format!("  limits: {} problem(s) on `{}`\n", t.violations.len(), summary.robot));
            for v in &t.violations {
                out.push_str(&format!("  - {}\n", v.message));
            }
        }
    }
    if !summary.warnings.is_empty() {
        out.push('\n');
        for w in &summary.warnings {
            out.push_str(&format!("warning: {w}\n"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeline::{Handle, Interpolation, Key};

    /// Curves of every NAO joint swinging around the middle of its range,
    /// `reach` times half the range at `rate` radians of phase per second; some
    /// muted, one joint the robot lacks, one joint twice.
    fn swings(robot: &Robot, reach: f64, rate: f64) -> Timeline {
        let mut curves: Vec<Curve> = robot
            .joints
            .iter()
            .enumerate()
            .map(|(j, joint)| {
                let (lo, hi) = (joint.limits.lower, joint.limits.upper);
                let keys = (0..40)
                    .map(|k| {
                        let t = 0.3 * f64::from(k) + 0.2;
                        let phase = rate * t + j as f64;
                        let dv = 0.1 * reach * (hi - lo) * phase.cos();
                        Key {
                            time_s: t,
                            value: 0.5 * (lo + hi) + 0.5 * reach * (hi - lo) * phase.sin(),
                            left: Handle { interpolation: Interpolation::Bezier, dt_s: -0.1, dv: -dv },
                            right: Handle { interpolation: Interpolation::Bezier, dt_s: 0.07, dv },
                        }
                    })
                    .collect();
                Curve { joint: joint.name.clone(), unit: joint.unit, muted: j % 7 == 3, keys }
            })
            .collect();
        let mut stranger = curves[0].clone();
        stranger.joint = "LToe".into();
        curves.insert(4, stranger);
        curves.push(curves[9].clone());
        Timeline { fps: 25, start_frame: 0, curves }
    }

    #[test]
    fn sampling_only_the_suspect_curves_changes_no_violation() {
        let robot = Robot::nao_v5();
        let (mut dropped, mut sampled, mut found) = (0, 0, 0);
        for (reach, rate) in [(0.5, 1.0), (0.99, 2.0), (1.02, 1.0), (0.8, 30.0), (1.3, 8.0)] {
            let timeline = swings(&robot, reach, rate);
            let full = limit_violations(&robot, &timeline, 0.01);
            assert_eq!(violations(&robot, &timeline), full, "reach {reach}, rate {rate}");
            let known = timeline.curves.iter().filter(|c| !c.muted && robot.joint(&c.joint).is_some());
            let (suspect, safe): (Vec<&Curve>, Vec<&Curve>) = known.partition(|c| may_break_limits(&robot, c));
            (dropped, sampled, found) = (dropped + safe.len(), sampled + suspect.len(), found + full.len());
        }
        assert!(dropped > 20 && sampled > 20 && found > 20, "{dropped} dropped, {sampled} sampled, {found} found");
    }
}
