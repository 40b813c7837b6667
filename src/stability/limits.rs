//! Joint and speed limits, and joints the robot does not have, of any
//! timeline sampled as ALMotion plays it.

use super::report::{Rule, Violation};
use super::trackers::LimitTracker;
use crate::robot::Robot;
use crate::timeline::Timeline;

/// Joints the timeline drives that the robot does not have.
pub(super) fn unknown_joints(robot: &Robot, timeline: &Timeline) -> Vec<Violation> {
    timeline
        .curves
        .iter()
        .filter(|c| !c.muted && robot.joint_index(&c.joint).is_none())
        .map(|c| Violation {
            rule: Rule::UnknownJoint,
            joint: Some(c.joint.clone()),
            first_s: 0.0,
            worst_s: 0.0,
            worst_value: 0.0,
            limit: 0.0,
            message: format!(
                "`{}` is not a joint of `{}`: ALMotion refuses a motion that drives it",
                c.joint, robot.name
            ),
        })
        .collect()
}

/// Sample times from 0 to `duration` (inclusive) every `step` seconds.
pub(super) fn sample_times(duration: f64, step: f64) -> Vec<f64> {
    let n = (duration / step).ceil().max(0.0) as usize;
    (0..=n).map(|i| (i as f64 * step).min(duration)).collect()
}

/// Joints the robot does not have, and joint and speed limits exceeded,
/// sampling every unmuted curve every `step_s` seconds as ALMotion plays it
/// (so overshoot between keys counts too). One violation per rule and
/// joint: where it first happened and where it was worst.
pub fn limit_violations(robot: &Robot, timeline: &Timeline, step_s: f64) -> Vec<Violation> {
    let mut violations = unknown_joints(robot, timeline);
    let mut tracker = LimitTracker::default();
    for curve in timeline.curves.iter().filter(|c| !c.muted && !c.keys.is_empty()) {
        let Some(joint) = robot.joint(&curve.joint) else { continue };
        let end = curve.keys[curve.keys.len() - 1].time_s;
        let mut sampler = crate::timeline::CurveSampler::new(curve);
        for t in sample_times(end, step_s) {
            let s = sampler.sample(t);
            tracker.joint(joint, t, s.value, s.slope_per_s);
        }
        for key in &curve.keys {
            tracker.joint(joint, key.time_s, key.value, 0.0);
        }
    }
    violations.extend(tracker.violations);
    violations
}
