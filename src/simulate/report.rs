//! What a simulation found: the verdict, the events and extremes of the
//! run, and one sample per control period ([`SimReport`]), and how they are
//! judged from the recorded samples (the module documentation of
//! [`super`] gives the rules).

use serde::Serialize;

use super::machine::Machine;
use crate::chair::Chair;
use crate::stability::Extent;

/// The outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SimVerdict {
    /// Off the seat and on its feet alone, not fallen.
    Stood,
    /// Fell (see [`SimReport::fall`]).
    Fell,
    /// The hips rest on the seat at the end.
    StillSeated,
    /// Off the seat, but held up by something other than the soles: a body
    /// part pushed on the chair after seat-off, or rests on the floor.
    Supported,
}

impl SimVerdict {
    pub fn name(self) -> &'static str {
        match self {
            SimVerdict::Stood => "stood",
            SimVerdict::Fell => "fell",
            SimVerdict::StillSeated => "still-seated",
            SimVerdict::Supported => "supported",
        }
    }
}

/// Which way a fall went, relative to the feet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum FallDirection {
    Backwards,
    Forwards,
    Sideways,
}

impl FallDirection {
    pub fn name(self) -> &'static str {
        match self {
            FallDirection::Backwards => "backwards",
            FallDirection::Forwards => "forwards",
            FallDirection::Sideways => "sideways",
        }
    }
}

/// A fall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Fall {
    /// When it was detected, s of timeline time.
    pub time_s: f64,
    pub direction: FallDirection,
    /// Which rule fired: `tilt` or `head-height`.
    pub rule: &'static str,
}

/// A body part pushing on the chair.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Push {
    /// The shape, e.g. `l_wrist`, `LTibia`.
    pub part: String,
    pub first_s: f64,
    /// The largest force, N (averaged over a control period), and when.
    pub max_force_n: f64,
    pub max_s: f64,
}

/// The worst value of a per-joint quantity.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct JointPeak {
    pub joint: String,
    pub value: f64,
    pub time_s: f64,
}

/// The largest motor torque relative to its cap.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TorquePeak {
    pub joint: String,
    /// Estimated torque, N m (the motor law with the state after the step).
    pub torque_n_m: f64,
    pub cap_n_m: f64,
    /// |torque| / cap.
    pub ratio: f64,
    pub time_s: f64,
}

/// A joint whose motor ran at its cap.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Saturation {
    pub joint: String,
    pub first_s: f64,
    /// Time spent at the cap, s.
    pub total_s: f64,
}

/// The chair as it was placed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct PlacedChair {
    #[serde(flatten)]
    pub chair: Chair,
    /// World x of the seat's front edge, m (the world is the start pose's
    /// ground frame: x forward of the ankles).
    pub front_edge_x_m: f64,
}

/// One control period's state (ground frame of the start pose = world).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SimSample {
    /// Timeline time at the end of the period, s (negative while settling).
    pub time_s: f64,
    /// Whole-body CoM, m.
    pub com_m: [f64; 3],
    /// CoM x relative to the feet (forward of the ankles' midpoint), m.
    pub com_x_feet_m: f64,
    /// Centre of pressure of the soles' floor contacts, (x, y) m, when the
    /// soles carry weight.
    pub cop_m: Option<[f64; 2]>,
    /// CoP x relative to the feet, m.
    pub cop_x_feet_m: Option<f64>,
    /// Vertical floor force on the left and right sole, N.
    pub sole_force_n: [f64; 2],
    /// Force of the chair on the seat parts (buttocks, thighs), N.
    pub seat_force_n: f64,
    /// Force of the chair on any other body part, N.
    pub chair_other_force_n: f64,
    /// Force of the floor on anything but the soles, N.
    pub floor_other_force_n: f64,
    /// Midpoint of the hip pitch axes, m.
    pub hip_m: [f64; 3],
    /// Head top above the floor, m.
    pub head_top_z_m: f64,
    /// Torso tilt from the vertical, rad.
    pub torso_tilt_rad: f64,
    /// Points below the ankles (the sole frames), m.
    pub sole_m: [[f64; 3]; 2],
    pub on_seat: bool,
    /// Commanded (timeline) value of each simulated joint, rad.
    pub target_rad: Vec<f64>,
    /// Measured angle of each simulated joint, rad.
    pub actual_rad: Vec<f64>,
}

/// What [`simulate`] found.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SimReport {
    pub verdict: SimVerdict,
    /// Why, in one line.
    pub reason: String,
    pub fall: Option<Fall>,
    pub chair: Option<PlacedChair>,
    /// Simulated mass, kg.
    pub mass_kg: f64,
    /// Rigid bodies (links with mass).
    pub bodies: usize,
    /// Revolute joints; `motors` of them have a motor.
    pub joints: usize,
    pub motors: usize,
    pub step_s: f64,
    pub control_period_s: f64,
    pub settle_s: f64,
    /// Length of the timeline, s.
    pub motion_s: f64,
    pub hold_s: f64,
    /// Timeline time when the simulation ended, s (a fall ends it early).
    pub end_s: f64,
    pub stiffness: f64,
    /// How far the robot had to be lifted so that nothing starts inside the
    /// chair or the floor, m.
    pub start_lift_m: f64,
    /// How far it was tilted back about its heels to rest on a seat below
    /// its start pose, rad.
    pub start_tilt_rad: f64,
    /// Whether the hips rest on the seat after settling.
    pub seated_at_start: bool,
    /// When the hips first leave the seat, s of timeline time.
    pub first_seat_off_s: Option<f64>,
    /// When they leave it for good (`None` if they end on it), s.
    pub seat_off_s: Option<f64>,
    /// When they first come back down on it after the first seat-off, s.
    pub reseated_s: Option<f64>,
    /// Hip axes and head top above the floor at the end, m.
    pub final_hip_height_m: f64,
    pub final_head_height_m: f64,
    pub final_torso_tilt_rad: f64,
    /// The first body part other than the soles and seat parts that pushed on
    /// the chair after the first seat-off.
    pub chair_push: Option<Push>,
    /// CoM and CoP x relative to the feet from t = 0 until the end or the
    /// fall, m.
    pub com_x_m: Extent,
    pub cop_x_m: Option<Extent>,
    /// The same once the hips are off the seat.
    pub com_x_unseated_m: Option<Extent>,
    pub cop_x_unseated_m: Option<Extent>,
    /// The first time, off the seat, that the CoP came within 2 mm of the
    /// heels' or the toes' edge (the feet start to roll about it), s.
    pub feet_tipped_s: Option<f64>,
    /// Largest |timeline value - measured angle| from t = 0 on, rad.
    pub max_tracking_error: Option<JointPeak>,
    /// Largest motor torque relative to its cap.
    pub max_torque: Option<TorquePeak>,
    /// Joints whose motor ran at its cap, in joint order.
    pub saturated: Vec<Saturation>,
    /// Horizontal travel of each sole (left, right) after the first
    /// seat-off, m.
    pub slip_after_seat_off_m: Option<[f64; 2]>,
    /// Largest horizontal travel of each sole over the run, m.
    pub sole_travel_m: [f64; 2],
    pub warnings: Vec<String>,
    /// What the runtime controller did (closed-loop runs only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<super::ControlRun>,
    /// Names of the simulated joints, the order of the samples' columns.
    #[serde(skip)]
    pub joint_names: Vec<String>,
    /// One sample per control period.
    #[serde(skip)]
    pub samples: Vec<SimSample>,
}

/// A force counts as contact above this fraction of the robot's weight.
pub(super) const CONTACT_FRACTION: f64 = 0.01;
/// A CoP this close to the heel or toe edge means the feet roll, m.
const TIPPING_M: f64 = 0.002;

impl Machine<'_> {
    /// The report of the run so far.
    pub(super) fn report(self, chair: Option<PlacedChair>, lift: f64, tilt: f64, warnings: Vec<String>) -> SimReport {
        let robot = self.robot;
        let samples = self.samples;
        let joint_names: Vec<String> = self.model.joints.iter().map(|sj| robot.joints[sj.joint].name.clone()).collect();
        let motion: Vec<&SimSample> = samples.iter().filter(|s| s.time_s >= 0.0).collect();
        let last = samples.last();
        let seated_at_start = samples.iter().rfind(|s| s.time_s <= 0.0).or(samples.first()).is_some_and(|s| s.on_seat);
        // Seat events and positions relative to the feet mean nothing once
        // the robot is falling: they are judged up to the fall.
        let fall_s = self.fall.map_or(f64::INFINITY, |f| f.time_s);
        let motion: Vec<&SimSample> = motion.into_iter().filter(|s| s.time_s <= fall_s).collect();
        let mut first_seat_off_s = None;
        let mut seat_off_s = None;
        let mut reseated_s = None;
        let mut was_on = seated_at_start;
        for s in &motion {
            if was_on && !s.on_seat {
                first_seat_off_s.get_or_insert(s.time_s);
                seat_off_s = Some(s.time_s);
            } else if !was_on && s.on_seat && first_seat_off_s.is_some() {
                reseated_s.get_or_insert(s.time_s);
            }
            was_on = s.on_seat;
        }
        // A robot that ends on the seat has no lasting seat-off.
        if was_on {
            seat_off_s = None;
        }
        // Pushes on the chair by other parts after seat-off.
        let threshold = CONTACT_FRACTION * self.weight_n;
        let mut chair_push: Option<Push> = None;
        if let Some(off) = first_seat_off_s {
            for (k, s) in
                samples.iter().enumerate().filter(|(_, s)| s.time_s >= off && s.chair_other_force_n > threshold)
            {
                match &mut chair_push {
                    None => {
                        let part =
                            self.pushers.get(k).copied().flatten().map(|i| self.model.colliders[i].1.name.clone());
                        chair_push = Some(Push {
                            part: part.unwrap_or_default(),
                            first_s: s.time_s,
                            max_force_n: s.chair_other_force_n,
                            max_s: s.time_s,
                        })
                    }
                    Some(p) if s.chair_other_force_n > p.max_force_n => {
                        p.max_force_n = s.chair_other_force_n;
                        p.max_s = s.time_s;
                    }
                    Some(_) => {}
                }
            }
        }
        let extent = |xs: Vec<(f64, f64)>| -> Option<Extent> {
            if xs.is_empty() {
                return None;
            }
            let mut e = Extent { min: f64::INFINITY, min_s: 0.0, max: f64::NEG_INFINITY, max_s: 0.0 };
            for (t, v) in xs {
                if v < e.min {
                    e.min = v;
                    e.min_s = t;
                }
                if v > e.max {
                    e.max = v;
                    e.max_s = t;
                }
            }
            Some(e)
        };
        let unseated = |s: &&&SimSample| seat_off_s.is_some_and(|off| s.time_s >= off) && !s.on_seat;
        let com_x_m = extent(motion.iter().map(|s| (s.time_s, s.com_x_feet_m)).collect()).unwrap_or(Extent {
            min: 0.0,
            min_s: 0.0,
            max: 0.0,
            max_s: 0.0,
        });
        let cop_x_m = extent(motion.iter().filter_map(|s| s.cop_x_feet_m.map(|x| (s.time_s, x))).collect());
        let com_x_unseated_m = extent(motion.iter().filter(unseated).map(|s| (s.time_s, s.com_x_feet_m)).collect());
        let cop_x_unseated_m =
            extent(motion.iter().filter(unseated).filter_map(|s| s.cop_x_feet_m.map(|x| (s.time_s, x))).collect());
        let (back, front) = (robot.sole.back_m, robot.sole.front_m);
        let feet_tipped_s = motion
            .iter()
            .filter(unseated)
            .find(|s| s.cop_x_feet_m.is_some_and(|x| x < -back + TIPPING_M || x > front - TIPPING_M))
            .map(|s| s.time_s);
        let mut tracking: Option<JointPeak> = None;
        for s in &motion {
            for (k, (target, actual)) in s.target_rad.iter().zip(&s.actual_rad).enumerate() {
                let e = (target - actual).abs();
                if tracking.as_ref().is_none_or(|p| e > p.value) {
                    tracking = Some(JointPeak { joint: joint_names[k].clone(), value: e, time_s: s.time_s });
                }
            }
        }
        let travel = |from: Option<&SimSample>, after: f64| -> [f64; 2] {
            let mut out = [0.0f64; 2];
            let Some(first) = from else { return out };
            for s in samples.iter().filter(|s| s.time_s >= after) {
                for (side, most) in out.iter_mut().enumerate() {
                    let (now, then) = (s.sole_m[side], first.sole_m[side]);
                    *most = most.max((now[0] - then[0]).hypot(now[1] - then[1]));
                }
            }
            out
        };
        let sole_travel_m = travel(samples.first(), f64::NEG_INFINITY);
        let slip_after_seat_off_m = first_seat_off_s.map(|off| travel(samples.iter().find(|s| s.time_s >= off), off));
        let saturated = self
            .saturation
            .iter()
            .map(|(&i, &(first_s, total_s))| Saturation { joint: joint_names[i].clone(), first_s, total_s })
            .collect();

        let on_seat_end = last.is_some_and(|s| s.on_seat);
        let floor_other_end = last.is_some_and(|s| s.floor_other_force_n > threshold);
        let (verdict, reason) = if let Some(f) = self.fall {
            let why = match f.rule {
                "tilt" => format!(
                    "the torso tilted more than {} deg",
                    crate::number::format_fixed(self.options.fall.max_tilt_rad.to_degrees(), 0)
                ),
                _ => format!(
                    "the head dropped below {} % of its start height",
                    crate::number::format_fixed(self.options.fall.min_head_fraction * 100.0, 0)
                ),
            };
            (
                SimVerdict::Fell,
                format!("{} at {} s: {why}", f.direction.name(), crate::number::format_fixed(f.time_s, 2)),
            )
        } else if on_seat_end {
            match (seat_off_s, reseated_s) {
                (_, None) if seated_at_start => (SimVerdict::StillSeated, "the hips never left the seat".to_string()),
                (_, Some(t)) => (SimVerdict::StillSeated, format!("the hips came back down on the seat at {t:.2} s")),
                _ => (SimVerdict::StillSeated, "the hips end on the seat".to_string()),
            }
        } else if let Some(p) = &chair_push {
            (
                SimVerdict::Supported,
                format!(
                    "`{}` pushed on the chair after seat-off (from {:.2} s, up to {:.1} N)",
                    p.part, p.first_s, p.max_force_n
                ),
            )
        } else if floor_other_end {
            (SimVerdict::Supported, "something other than the soles rests on the floor at the end".to_string())
        } else {
            let off = seat_off_s.map_or(String::new(), |t| format!(", seat-off at {t:.2} s"));
            let hip = last.map_or(0.0, |s| s.hip_m[2]);
            (SimVerdict::Stood, format!("on its feet alone, hips {:.0} mm high{off}", hip * 1000.0))
        };
        SimReport {
            verdict,
            reason,
            fall: self.fall,
            chair,
            mass_kg: self.model.mass_kg,
            bodies: self.model.bodies.iter().flatten().count(),
            joints: self.model.joints.len(),
            motors: self.model.joints.iter().filter(|j| j.motor.is_some()).count(),
            step_s: self.options.step_s,
            control_period_s: self.options.control_period_s,
            settle_s: self.options.settle_s,
            motion_s: self.duration,
            hold_s: self.options.hold_s,
            end_s: self.end_s,
            stiffness: self.options.stiffness,
            start_lift_m: lift,
            start_tilt_rad: tilt,
            seated_at_start,
            first_seat_off_s,
            seat_off_s,
            reseated_s,
            final_hip_height_m: last.map_or(0.0, |s| s.hip_m[2]),
            final_head_height_m: last.map_or(0.0, |s| s.head_top_z_m),
            final_torso_tilt_rad: last.map_or(0.0, |s| s.torso_tilt_rad),
            chair_push,
            com_x_m,
            cop_x_m,
            com_x_unseated_m,
            cop_x_unseated_m,
            feet_tipped_s,
            max_tracking_error: tracking,
            max_torque: self.torque,
            saturated,
            slip_after_seat_off_m,
            sole_travel_m,
            warnings,
            control: None,
            joint_names,
            samples,
        }
    }
}
