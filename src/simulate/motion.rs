//! What each simulated joint is commanded, period by period, when a
//! timeline plays open loop: ALMotion's `angleInterpolationBezier` of the
//! whole timeline from t = 0, as today's scripts (and `--open-loop`) play it.
//!
//! ALMotion moves a joint from wherever it is to its curve's first key: a
//! joint that starts off the timeline's value at t = 0 (a start offset,
//! [`SimOptions::start_offsets_rad`]) carries the offset, fading linearly to
//! nothing by its first key after t = 0. Commands are clamped to the
//! joint's limits; a joint the timeline does not drive holds its start
//! value.

use super::SimOptions;
use super::model::Model;
use crate::pose::Pose;
use crate::robot::Robot;
use crate::timeline::Curve;

/// The open-loop playback of a timeline.
pub(crate) struct Playback<'a> {
    /// One command per simulated joint, in [`Model::joints`] order.
    commands: Vec<Command<'a>>,
}

impl<'a> Playback<'a> {
    /// The playback of `curves` (robot joint index, curve) for the model's
    /// joints; `pose0` is the timeline's start pose.
    pub(crate) fn new(
        robot: &Robot,
        model: &Model,
        curves: &[(usize, &'a Curve)],
        pose0: &Pose,
        options: &SimOptions,
    ) -> Playback<'a> {
        let commands = model
            .joints
            .iter()
            .map(|sj| {
                let j = sj.follows.unwrap_or(sj.joint);
                let joint = &robot.joints[j];
                let curve = curves.iter().find(|(i, _)| *i == j).map(|(_, c)| *c);
                Command {
                    curve,
                    rest: pose0.value(j),
                    lower: joint.limits.lower,
                    upper: joint.limits.upper,
                    offset: options.start_offsets_rad.get(j).copied().unwrap_or(0.0),
                    fade_s: fade_time(curve),
                }
            })
            .collect();
        Playback { commands }
    }

    /// Every simulated joint's command at timeline time `t`, rad.
    pub(crate) fn at(&self, t: f64) -> Vec<f64> {
        self.commands.iter().map(|c| c.at(t)).collect()
    }
}

/// Where a simulated joint's command comes from.
struct Command<'a> {
    curve: Option<&'a Curve>,
    rest: f64,
    lower: f64,
    upper: f64,
    /// The start offset ([`SimOptions::start_offsets_rad`]), rad, and by
    /// when it has faded, s.
    offset: f64,
    fade_s: f64,
}

impl Command<'_> {
    fn at(&self, t: f64) -> f64 {
        let v = self.curve.map_or(self.rest, |c| c.evaluate(t));
        let v = if self.offset != 0.0 {
            let left = if t <= 0.0 { 1.0 } else { (1.0 - t / self.fade_s).max(0.0) };
            v + self.offset * left
        } else {
            v
        };
        if v.is_finite() { v.clamp(self.lower, self.upper) } else { self.rest }
    }
}

/// How long a joint's start offset takes to fade: until its curve's first
/// key after t = 0 (0.5 s without one), s.
fn fade_time(curve: Option<&Curve>) -> f64 {
    curve.and_then(|c| c.keys.iter().map(|k| k.time_s).find(|t| *t > 1e-6)).unwrap_or(0.5)
}
