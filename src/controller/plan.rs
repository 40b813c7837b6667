//! The planner's part of the runtime controller: the gates, the expected
//! torso pitch and the seat sensitivity of one plan, and the gains
//! (docs/algorithm.md, "The runtime controller", says why each value).

use super::{
    Abort, AbortKind, Balance, Controller, Expected, Gate, JointLimits, JointTable, Pace, Preflight, SeatAdaptation,
};
use crate::robot::Robot;
use crate::robot::kinematics::Body;
use crate::stability::pose_at;
use crate::timeline::Timeline;

/// Spacing of the controller's tables, s.
const TABLE_S: f64 = 0.05;
/// The sagittal leg joints a seat lower than planned moves.
const SEAT_JOINTS: [&str; 6] = ["LHipPitch", "RHipPitch", "LKneePitch", "RKneePitch", "LAnklePitch", "RAnklePitch"];
/// The joints the pace watches.
const KNEES: [&str; 2] = ["LKneePitch", "RKneePitch"];
/// The leg motors the preflight reads.
const LEG_MOTORS: [&str; 12] = [
    "LHipYawPitch",
    "LHipRoll",
    "LHipPitch",
    "LKneePitch",
    "LAnklePitch",
    "LAnkleRoll",
    "RHipYawPitch",
    "RHipRoll",
    "RHipPitch",
    "RKneePitch",
    "RAnklePitch",
    "RAnkleRoll",
];
/// The foot pressure sensors' frames, in [`super::runtime::Reading::fsr_kg`]'s
/// order.
pub const FSR_FRAMES: [&str; 8] = ["LFsrFL", "LFsrFR", "LFsrRL", "LFsrRR", "RFsrFL", "RFsrFR", "RFsrRL", "RFsrRR"];

/// What the controller of a plan is built from.
pub struct PlanParts<'a> {
    pub robot: &'a Robot,
    /// The plan.
    pub timeline: &'a Timeline,
    /// The plan for a seat [`PlanParts::lower_by_m`] lower, with the same
    /// choices (`None`: no seat adaptation).
    pub lower: Option<&'a Timeline>,
    pub lower_by_m: f64,
    /// Plan time of the seat-off gate: the end of the CoM transfer, where
    /// the plan rests before the rise (`None`: the plan does not rise).
    pub seat_off_gate_s: Option<f64>,
    /// ALMotion's cycle, s.
    pub cycle_s: f64,
    /// Refuse below this battery charge (0..1).
    pub min_battery: f64,
    /// The preflight's tolerance on the start pose, rad (`None`: off).
    pub max_start_error_rad: Option<f64>,
}

/// The torso's pitch in a pose (positive leaning forward), rad: the root
/// link's x axis against the horizontal, in the ground frame of the soles.
pub fn torso_pitch(robot: &Robot, body: &Body) -> f64 {
    let forward = body.links[robot.root].rotation * nalgebra::Vector3::x();
    (-forward.z).atan2(forward.x.hypot(forward.y))
}

/// The controller of a plan.
pub fn controller(parts: &PlanParts<'_>) -> Controller {
    let robot = parts.robot;
    let end_s = parts.timeline.duration_s();
    let samples = (end_s / TABLE_S).ceil() as usize + 1;
    let times: Vec<f64> = (0..samples).map(|k| (k as f64 * TABLE_S).min(end_s)).collect();
    let torso_pitch_rad =
        times.iter().map(|&t| torso_pitch(robot, &Body::new(robot, &pose_at(robot, parts.timeline, t)))).collect();
    let rad_per_m = match parts.lower {
        Some(lower) if parts.lower_by_m > 0.0 => SEAT_JOINTS
            .iter()
            .filter_map(|&name| {
                let (a, b) = (parts.timeline.curve(name)?, lower.curve(name)?);
                let values = times.iter().map(|&t| (b.evaluate(t) - a.evaluate(t)) / parts.lower_by_m).collect();
                Some(JointTable { joint: name.to_string(), values })
            })
            .collect(),
        _ => Vec::new(),
    };
    let mut fsr_x_m = [0.0; 8];
    for (x, name) in fsr_x_m.iter_mut().zip(FSR_FRAMES) {
        *x = robot.frames.iter().find(|f| f.name == name).map_or(0.0, |f| f.origin_m.x);
    }
    let rear = fsr_x_m[2].max(fsr_x_m[3]);
    let deg = std::f64::consts::PI / 180.0;
    let mut gates = Vec::new();
    if let Some(at_s) = parts.seat_off_gate_s {
        gates.push(Gate {
            name: "seat-off".into(),
            at_s,
            pitch_error_rad: [-8.0 * deg, 15.0 * deg],
            max_gyro_rad_s: 0.3,
            min_cop_x_m: Some(rear + 0.002),
            min_feet_kg: 0.5,
            hold_s: 0.1,
            max_wait_s: 1.5,
            on_timeout: AbortKind::SitBack,
            lean_rad_s: 0.1,
            max_lean_rad: 6.0 * deg,
        });
    }
    let driven = |names: &[&str]| -> Vec<String> {
        names.iter().filter(|n| parts.timeline.curve(n).is_some()).map(|n| n.to_string()).collect()
    };
    Controller {
        cycle_s: parts.cycle_s,
        speed_fraction: speed_fraction(robot, parts.timeline),
        seat_off_gate: parts.seat_off_gate_s.map(|_| 0),
        fsr_x_m,
        end_s,
        gates,
        limits: parts
            .timeline
            .curves
            .iter()
            .filter(|c| !c.muted)
            .filter_map(|c| {
                let j = &robot.joints[robot.joint_index(&c.joint)?];
                Some(JointLimits { joint: c.joint.clone(), lower_rad: j.limits.lower, upper_rad: j.limits.upper })
            })
            .collect(),
        expected: Expected { every_s: TABLE_S, torso_pitch_rad },
        seat: SeatAdaptation {
            gain_m_per_rad_s: 0.2,
            deadband_rad: 2.0 * deg,
            max_m: parts.lower_by_m,
            min_feet_kg: 0.2,
            every_s: TABLE_S,
            rad_per_m,
        },
        balance: Balance {
            hip_per_pitch: 0.5,
            ankle_per_cop_m: 1.0,
            cop_rear_m: rear + 0.01,
            max_step_rad: 1.0 * deg,
            max_rad: 7.0 * deg,
        },
        pace: Pace {
            joints: driven(&KNEES),
            lag_rad: 2.0 * deg,
            slow_over_rad: 3.0 * deg,
            min_rate: 0.05,
            filter: 0.6,
        },
        abort: Abort { pitch_back_rad: 25.0 * deg, hold_s: 0.1, reverse_rate: 0.5 },
        preflight: Preflight {
            motor_joints: LEG_MOTORS.iter().filter(|n| robot.joint_index(n).is_some()).map(|n| n.to_string()).collect(),
            refuse_status: 1,
            min_battery: parts.min_battery,
            max_start_error_rad: parts.max_start_error_rad,
        },
        settle_calm_s: 0.3,
        settle_gyro_rad_s: 0.3,
        settle_max_s: 2.0,
    }
}

/// `fractionMaxSpeed` for the plan: twice the largest share of a joint's
/// speed limit the plan asks for (so that the commands keep up with the
/// plan and its corrections), between 0.1 and 1.
fn speed_fraction(robot: &Robot, timeline: &Timeline) -> f64 {
    let mut share: f64 = 0.0;
    for c in timeline.curves.iter().filter(|c| !c.muted) {
        let (Some(j), Some(e)) = (robot.joint_index(&c.joint), c.extrema()) else { continue };
        let limit = robot.joints[j].velocity_rad_s;
        if limit > 0.0 && e.speed_per_s.is_finite() {
            share = share.max(e.speed_per_s / limit);
        }
    }
    (2.0 * share).clamp(0.1, 1.0)
}
