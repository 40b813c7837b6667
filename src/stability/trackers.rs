//! The rules' bookkeeping: each tracker follows one quantity through the
//! samples (a joint against its limits, a motor's torque, a margin, a foot's
//! CoP near its sole's edge, a clearance) and keeps when it first broke its
//! rule, when and how badly it broke it worst, and the [`Violation`] that
//! says so.

use super::support;
use super::{LIMIT_TOLERANCE_RAD, ROLLING_EDGE_M, ROLLING_TIME_S, Rule, Violation};
use crate::number::format_mm;
use crate::robot::Robot;
use crate::robot::kinematics::Frame;

/// The largest torque of one motor and when it went over its limit.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct TorqueTracker {
    /// Signed torque of largest magnitude, and when.
    pub(super) peak: (f64, f64),
    /// First time over the limit, worst time and value.
    pub(super) over: Option<(f64, f64, f64)>,
}

impl TorqueTracker {
    pub(super) fn sample(&mut self, t: f64, tau: f64, limit: f64) {
        if tau.abs() > self.peak.0.abs() {
            self.peak = (tau, t);
        }
        if tau.abs() > limit {
            match &mut self.over {
                None => self.over = Some((t, t, tau)),
                Some((_, worst_s, worst)) if tau.abs() > worst.abs() => {
                    *worst_s = t;
                    *worst = tau;
                }
                Some(_) => {}
            }
        }
    }
}

/// The first and the worst (smallest) value of a margin below its limit.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct WorstTracker {
    /// First time, worst time, worst value.
    state: Option<(f64, f64, f64)>,
}

impl WorstTracker {
    pub(super) fn sample(&mut self, t: f64, value: f64) {
        match &mut self.state {
            None => self.state = Some((t, t, value)),
            Some((_, worst_s, worst)) if value < *worst => {
                *worst_s = t;
                *worst = value;
            }
            Some(_) => {}
        }
    }

    pub(super) fn worst(&self) -> Option<(f64, f64, f64)> {
        self.state
    }
}

/// A foot's CoP held near its sole's edge for longer than
/// [`ROLLING_TIME_S`].
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct RollingTracker {
    /// Start of the current stretch within [`ROLLING_EDGE_M`].
    start_s: Option<f64>,
    /// The violation: the first long stretch's start, the worst distance,
    /// its time, foot and edge, and the longest stretch, s.
    found: Option<(f64, Nearest, f64)>,
}

/// A foot's CoP nearest its sole's edge: distance, time, foot, edge.
#[derive(Debug, Clone, Copy)]
pub(super) struct Nearest {
    distance_m: f64,
    time_s: f64,
    side: usize,
    edge: support::Edge,
}

impl RollingTracker {
    /// `edge`: the loaded foot whose CoP is nearest its sole's edge
    /// (distance, foot, edge), `None` while the feet are not judged.
    pub(super) fn sample(&mut self, t: f64, edge: Option<(f64, usize, support::Edge)>, step: f64) {
        let Some((d, side, edge)) = edge.filter(|e| e.0 < ROLLING_EDGE_M) else {
            self.start_s = None;
            return;
        };
        let start = *self.start_s.get_or_insert(t);
        let held = t - start + step;
        if held <= ROLLING_TIME_S + 1e-9 {
            return;
        }
        let here = Nearest { distance_m: d, time_s: t, side, edge };
        match &mut self.found {
            None => self.found = Some((start, here, held)),
            Some((_, worst, longest)) => {
                if d < worst.distance_m {
                    *worst = here;
                }
                *longest = longest.max(held);
            }
        }
    }

    pub(super) fn violation(&self) -> Option<Violation> {
        let (first_s, worst, held) = self.found?;
        let foot = if worst.side == 0 { "left" } else { "right" };
        Some(Violation {
            rule: Rule::FeetRolling,
            joint: None,
            first_s,
            worst_s: worst.time_s,
            worst_value: worst.distance_m,
            limit: ROLLING_EDGE_M,
            message: format!(
                "from {first_s:.2} s a foot's CoP stays within {} mm of its sole's edge for {} s ({} mm from the {foot} foot's {} edge at {:.2} s): the feet would roll",
                format_mm(ROLLING_EDGE_M),
                crate::number::format_fixed(held, 2),
                format_mm(worst.distance_m),
                worst.edge.name(),
                worst.time_s,
            ),
        })
    }
}

/// Samples at which the body needs no upward force from the floor (it
/// would drop faster than gravity).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct FallTracker {
    first_s: Option<f64>,
}

impl FallTracker {
    pub(super) fn sample(&mut self, t: f64) {
        self.first_s.get_or_insert(t);
    }

    pub(super) fn violation(&self) -> Option<Violation> {
        let t = self.first_s?;
        Some(Violation {
            rule: Rule::FootOffFloor,
            joint: None,
            first_s: t,
            worst_s: t,
            worst_value: 0.0,
            limit: 0.0,
            message: format!(
                "at {t:.2} s the motion drops the body faster than gravity: the floor cannot push, the feet would leave it"
            ),
        })
    }
}

/// The first and the worst time a distance fell below its requirement.
#[derive(Default)]
pub(super) struct ClosenessTracker {
    first_s: Option<f64>,
    /// (distance, shell, part, time)
    worst: Option<(f64, usize, &'static str, f64)>,
}

impl ClosenessTracker {
    pub(super) fn sample(&mut self, d: f64, required: f64, shell: usize, part: &'static str, t: f64) {
        if d < required {
            self.first_s.get_or_insert(t);
            if self.worst.is_none_or(|w| d < w.0) {
                self.worst = Some((d, shell, part, t));
            }
        }
    }

    pub(super) fn violation(&self, robot: &Robot, rule: Rule, required: f64) -> Option<Violation> {
        let (first, (d, shell, part, worst_s)) = (self.first_s?, self.worst?);
        let what = if part == "floor" { "the floor".to_string() } else { format!("the chair's {part}") };
        let how = if d < 0.0 {
            format!("cuts {} mm into {what}", format_mm(-d))
        } else {
            format!("comes within {} mm of {what}", format_mm(d))
        };
        Some(Violation {
            rule,
            joint: None,
            first_s: first,
            worst_s,
            worst_value: d,
            limit: required,
            message: format!(
                "`{}` {how} at {worst_s:.2} s ({} mm required, closer from {first:.2} s)",
                robot.shells[shell].name,
                format_mm(required)
            ),
        })
    }
}

/// First and worst joint-limit and speed violations per joint.
#[derive(Default)]
pub(super) struct LimitTracker {
    pub(super) violations: Vec<Violation>,
}

impl LimitTracker {
    #[inline]
    pub(super) fn joint(&mut self, joint: &crate::robot::Joint, t: f64, value: f64, slope: f64) {
        const TOLERANCE: f64 = 1e-6;
        let lim = joint.limits;
        // The common case first: inside both limits.
        if value >= lim.lower - LIMIT_TOLERANCE_RAD
            && value <= lim.upper + LIMIT_TOLERANCE_RAD
            && slope.abs() <= joint.velocity_rad_s + TOLERANCE
        {
            return;
        }
        let excess = (lim.lower - value).max(value - lim.upper);
        if excess > LIMIT_TOLERANCE_RAD {
            let limit = if value < lim.lower { lim.lower } else { lim.upper };
            self.record(Rule::JointLimit, &joint.name, t, value, limit, excess, |v, l| {
                format!(
                    "`{}` reaches {:.2} deg, beyond its limit {:.2} deg",
                    joint.name,
                    v.to_degrees(),
                    l.to_degrees()
                )
            });
        }
        let speed_excess = slope.abs() - joint.velocity_rad_s;
        if speed_excess > TOLERANCE {
            self.record(
                Rule::VelocityLimit,
                &joint.name,
                t,
                slope.abs(),
                joint.velocity_rad_s,
                speed_excess,
                |v, l| format!("`{}` moves at {v:.2} rad/s, faster than its {l:.2} rad/s", joint.name),
            );
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        rule: Rule,
        joint: &str,
        t: f64,
        value: f64,
        limit: f64,
        excess: f64,
        message: impl Fn(f64, f64) -> String,
    ) {
        let existing = self.violations.iter_mut().find(|v| v.rule == rule && v.joint.as_deref() == Some(joint));
        match existing {
            Some(v) => {
                let worst = (v.worst_value - v.limit).abs();
                if excess > worst {
                    v.worst_value = value;
                    v.worst_s = t;
                    v.message = format!("{} (first at {:.2} s, worst at {t:.2} s)", message(value, limit), v.first_s);
                }
            }
            None => self.violations.push(Violation {
                rule,
                joint: Some(joint.to_string()),
                first_s: t,
                worst_s: t,
                worst_value: value,
                limit,
                message: format!("{} at {t:.2} s", message(value, limit)),
            }),
        }
    }
}

/// One foot above or tilted against the other.
#[derive(Default)]
pub(super) struct FootTracker {
    first_s: Option<f64>,
    worst: (f64, f64),
}

impl FootTracker {
    /// One sole higher than the other by more than this is off the floor, m
    /// (recorded motions have a few millimetres of asymmetry that the robot's
    /// compliance absorbs).
    const TOLERANCE_M: f64 = 0.005;
    /// Soles tilted against each other by more than this, rad (3 deg).
    const TILT_TOLERANCE_RAD: f64 = 0.052;

    pub(super) fn sample(&mut self, robot: &Robot, left: &Frame, right: &Frame, t: f64) {
        let lift = (right.p.z - left.p.z).abs();
        // Tilt only: the angle between the soles' normals (toe-out yaw is fine).
        let (nl, nr) = (left.r.column(2).into_owned(), right.r.column(2).into_owned());
        let tilt = nl.angle(&nr);
        // A tilt lifts the sole's far edge: count it as the height it gives.
        let tilt_lift = if tilt > Self::TILT_TOLERANCE_RAD { tilt.sin() * robot.sole.front_m } else { 0.0 };
        let off = lift.max(tilt_lift);
        if off > Self::TOLERANCE_M {
            self.first_s.get_or_insert(t);
            if off > self.worst.0 {
                self.worst = (off, t);
            }
        }
    }

    pub(super) fn violation(&self) -> Option<Violation> {
        let first = self.first_s?;
        Some(Violation {
            rule: Rule::FootOffFloor,
            joint: None,
            first_s: first,
            worst_s: self.worst.1,
            worst_value: self.worst.0,
            limit: Self::TOLERANCE_M,
            message: format!(
                "one foot leaves the floor at {first:.2} s (up to {:.1} mm at {:.2} s)",
                self.worst.0 * 1000.0,
                self.worst.1
            ),
        })
    }
}

/// The hips driven below the seat.
#[derive(Default)]
pub(super) struct DepthTracker {
    first_s: Option<f64>,
    worst: (f64, f64),
}

impl DepthTracker {
    pub(super) fn sample(&mut self, t: f64, depth: f64) {
        if depth > 0.0 && depth > self.worst.0 {
            self.worst = (depth, t);
        }
        if depth > 0.0 {
            self.first_s.get_or_insert(t);
        }
    }

    pub(super) fn violation(&self, tolerance: f64) -> Option<Violation> {
        if self.worst.0 <= tolerance {
            return None;
        }
        Some(Violation {
            rule: Rule::HipBelowSeat,
            joint: None,
            first_s: self.first_s.unwrap_or(self.worst.1),
            worst_s: self.worst.1,
            worst_value: self.worst.0,
            limit: tolerance,
            message: format!(
                "the pose drives the hips {:.1} mm into the seat at {:.2} s: the seat would lift the feet off the floor",
                self.worst.0 * 1000.0,
                self.worst.1
            ),
        })
    }
}
