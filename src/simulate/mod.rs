//! A physics check before the robot: the motion played on a rigid-body NAO
//! (rapier3d, reduced-coordinate multibody, position motors), sitting on a
//! rigid chair, standing on a rigid floor.
//!
//! The kinematic check ([`crate::stability`]) cannot see a robot that slides
//! off the seat, tips over its heels or lacks the torque to lift itself;
//! this can. [`simulate`] is pure: a robot description, a timeline and
//! options in, a [`SimReport`] out, the same numbers on every run.
//!
//! The run (docs/simulation.md has the details and the reasons):
//!
//! 1. **Start pose**: the timeline's values at t = 0; joints it does not
//!    drive hold the description's `standinit` posture, as
//!    [`crate::stability::check`] does.
//! 2. **Placement**: the start pose's ground frame (soles flat on the
//!    floor) is the world; the chair's front edge is put
//!    [`Chair::hip_behind_edge_m`] in front of the hips where they meet the
//!    seat; if a shape starts inside the chair or the floor the robot is
//!    lifted clear.
//! 3. **Settle** (`settle_s`): the motors hold the start pose.
//! 4. **Play**: every control period (ALMotion's DCM cycle, 10 ms) the
//!    timeline is evaluated as ALMotion plays it ([`crate::timeline::Curve::evaluate`])
//!    at the end of the period; within the period the motor reference moves
//!    there linearly, as the DCM interpolates timed commands, never faster
//!    than the joint's speed limit.
//! 5. **Hold** (`hold_s`): the last pose, until NAO has been at rest for
//!    0.5 s (its CoM within 0.2 mm and every joint within 1 mrad of where
//!    they were 0.5 s before): with constant commands nothing changes after
//!    that, and the hold ends early ([`SimReport::end_s`]).
//!
//! Verdicts ([`SimVerdict`]): `fell` as soon as the torso tilts more than
//! [`FallRule::max_tilt_rad`] from the vertical or the head top drops below
//! [`FallRule::min_head_fraction`] of its start height; otherwise
//! `still-seated` if the hips rest on the seat at the end; `supported` if a
//! body part other than the soles and the seat parts pushed on the chair
//! after seat-off, or anything but the soles rests on the floor at the end;
//! `stood` otherwise.

mod control;
mod model;
pub mod trace;
mod world;

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use rapier3d_f64::prelude::{IntegrationParameters, PhysicsWorld};
use serde::Serialize;

pub use crate::chair::{Chair, ChairStyle};

use crate::pose::Pose;
use crate::robot::Robot;
use crate::robot::kinematics::Body;
use crate::stability::{Extent, GRAVITY_M_S2};
use crate::timeline::{Curve, Handle, Interpolation, Key, Timeline};
use control::Reference;
use model::{MotorTuning, Role};
use world::Contacts;

/// How the position servos behave.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ServoGains {
    /// Position error at which a motor reaches its full effort, rad: the
    /// spring constant is `effort_n_m / saturation_error_rad`.
    pub saturation_error_rad: f64,
    /// Damping constant over spring constant, s.
    pub damping_time_s: f64,
}

impl Default for ServoGains {
    fn default() -> ServoGains {
        ServoGains { saturation_error_rad: 0.05, damping_time_s: 0.01 }
    }
}

/// Friction and restitution (rapier combines two shapes' values with `min`,
/// so a pair gets the smaller of its two coefficients).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Materials {
    /// Soles (NAO's rubber-padded feet).
    pub sole_friction: f64,
    /// Every other robot shape (NAO's plastic shells).
    pub body_friction: f64,
    pub floor_friction: f64,
    /// The shells NAO sits on (buttocks and thighs, role `seat`): with the
    /// chair's friction ([`Chair::friction`]) it makes the seat's.
    pub seat_part_friction: f64,
    /// Restitution of every robot shape (0: no bounce).
    pub restitution: f64,
}

impl Default for Materials {
    fn default() -> Materials {
        Materials {
            sole_friction: 0.8,
            body_friction: 0.5,
            floor_friction: 1.0,
            seat_part_friction: 0.5,
            restitution: 0.0,
        }
    }
}

/// When the robot counts as fallen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FallRule {
    /// Largest tilt of the torso's axis from the vertical, rad.
    pub max_tilt_rad: f64,
    /// Lowest head-top height, as a fraction of its height at the start.
    pub min_head_fraction: f64,
}

impl Default for FallRule {
    fn default() -> FallRule {
        FallRule { max_tilt_rad: 1.0, min_head_fraction: 0.5 }
    }
}

/// How to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// The chair, or `None` for a robot standing on an empty floor.
    pub chair: Option<Chair>,
    /// Physics time step, s.
    pub step_s: f64,
    /// Control period, s: how often the timeline is evaluated (ALMotion's
    /// DCM cycle, 10 ms). A whole number of physics steps.
    pub control_period_s: f64,
    /// How long the motors hold the start pose before the timeline plays, s.
    pub settle_s: f64,
    /// How long the last pose is held after the timeline ends, s.
    pub hold_s: f64,
    /// NAOqi stiffness, 0..1: scales every motor's torque cap.
    pub stiffness: f64,
    pub servo: ServoGains,
    pub materials: Materials,
    pub fall: FallRule,
    /// Substeps of rapier's solver per physics step (each recomputes the
    /// multibody's mass matrix, the bulk of the cost).
    pub substeps: usize,
    /// Gauss-Seidel iterations of rapier's solver per substep: the
    /// closed chain of two planted feet needs many to converge.
    pub solver_iterations: usize,
    /// Servo latency, s: the motors are commanded the timeline's value this
    /// long after ALMotion would (a robustness trial's lag).
    pub latency_s: f64,
    /// How far each joint (index in `robot.joints`) starts from the
    /// timeline's value at t = 0, rad (empty: none): NAO seated a little
    /// differently. The motors hold that pose while settling, and the
    /// offset fades linearly to nothing by the joint's first key after
    /// t = 0, as ALMotion moves from wherever the joint is to its first key.
    pub start_offsets_rad: Vec<f64>,
    /// The floor's (and so the chair's) tilt, as gravity turned about the
    /// world's y axis (pitch: positive tilts gravity forward) and then its
    /// x axis (roll), rad.
    pub floor_tilt_rad: [f64; 2],
}

impl Default for SimOptions {
    fn default() -> SimOptions {
        SimOptions {
            chair: None,
            step_s: 0.01,
            control_period_s: 0.01,
            settle_s: 0.5,
            hold_s: 2.0,
            stiffness: 1.0,
            servo: ServoGains::default(),
            materials: Materials::default(),
            fall: FallRule::default(),
            substeps: 1,
            solver_iterations: 16,
            latency_s: 0.0,
            start_offsets_rad: Vec::new(),
            floor_tilt_rad: [0.0; 2],
        }
    }
}

impl SimOptions {
    /// The defaults with a chair of `style` and seat height `height_m`.
    pub fn with_chair(style: ChairStyle, height_m: f64) -> SimOptions {
        SimOptions { chair: Some(Chair::new(style, height_m)), ..SimOptions::default() }
    }
}

/// What can stop a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// An option out of range.
    #[error("simulation options: {0}")]
    Options(String),
    /// A link without mass carries links with mass.
    #[error("link `{link}` has no mass but carries links that do; the simulation needs mass on every moving link")]
    MasslessLink { link: String },
    /// rapier refused a joint.
    #[error("joint `{joint}` cannot be built into the multibody")]
    Joint { joint: String },
    /// The state became NaN or infinite.
    #[error("the simulation became numerically unstable at {time_s:.3} s")]
    Unstable { time_s: f64 },
}

impl From<SimError> for crate::error::Error {
    fn from(e: SimError) -> crate::error::Error {
        match e {
            SimError::Options(m) => crate::error::Error::Usage(m),
            other => crate::error::Error::Invalid { location: None, message: other.to_string() },
        }
    }
}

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
    /// Names of the simulated joints, the order of the samples' columns.
    #[serde(skip)]
    pub joint_names: Vec<String>,
    /// One sample per control period.
    #[serde(skip)]
    pub samples: Vec<SimSample>,
}

/// A force counts as contact above this fraction of the robot's weight.
const CONTACT_FRACTION: f64 = 0.01;
/// The soles' CoP is reported when they carry at least this fraction.
const COP_FRACTION: f64 = 0.05;
/// A CoP this close to the heel or toe edge means the feet roll, m.
const TIPPING_M: f64 = 0.002;
/// How long the simulation goes on after a fall, s.
const AFTER_FALL_S: f64 = 0.5;
/// The hold ends once NAO has been at rest this long, s ...
const REST_S: f64 = 0.5;
/// ... its CoM within this of where it was, m ...
const REST_COM_M: f64 = 0.0002;
/// ... and every joint within this, rad.
const REST_JOINT_RAD: f64 = 0.001;

/// The pose a timeline starts in: its values at t = 0, with `standinit`
/// (or 0) for the joints it does not drive.
pub fn start_pose(robot: &Robot, timeline: &Timeline) -> Pose {
    let mut pose = rest_pose(robot);
    for c in timeline.curves.iter().filter(|c| !c.muted) {
        if let Some(i) = robot.joint_index(&c.joint) {
            pose.set(i, c.evaluate(0.0));
        }
    }
    pose
}

fn rest_pose(robot: &Robot) -> Pose {
    let mut rest = Pose::zeros(robot);
    if let Some(p) = robot.posture("standinit") {
        rest.apply(p);
    }
    rest
}

/// A timeline that holds `pose` on every joint from 0 to `duration_s`.
pub fn hold_timeline(robot: &Robot, pose: &Pose, duration_s: f64) -> Timeline {
    let duration = duration_s.max(0.04);
    let curves = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let key = |t: f64| Key {
                time_s: t,
                value: pose.value(i),
                left: Handle::flat(Interpolation::Bezier, if t > 0.0 { -duration / 3.0 } else { 0.0 }),
                right: Handle::flat(Interpolation::Bezier, if t > 0.0 { 0.0 } else { duration / 3.0 }),
            };
            Curve { joint: j.name.clone(), unit: j.unit, muted: false, keys: vec![key(0.0), key(duration)] }
        })
        .collect();
    Timeline { fps: 25, start_frame: 0, curves }
}

fn validate(options: &SimOptions) -> Result<(), SimError> {
    let bad = |m: String| Err(SimError::Options(m));
    let o = options;
    if !(o.step_s.is_finite() && (0.0001..=0.01).contains(&o.step_s)) {
        return bad(format!("the physics step must be 0.1 to 10 ms, got {} s", o.step_s));
    }
    if !(o.control_period_s.is_finite() && o.control_period_s >= o.step_s && o.control_period_s <= 0.1) {
        return bad(format!(
            "the control period must be between the physics step and 100 ms, got {} s",
            o.control_period_s
        ));
    }
    for (what, v) in [("settle", o.settle_s), ("hold", o.hold_s)] {
        if !(v.is_finite() && (0.0..=60.0).contains(&v)) {
            return bad(format!("the {what} time must be 0 to 60 s, got {v} s"));
        }
    }
    if !(o.stiffness.is_finite() && (0.0..=1.0).contains(&o.stiffness)) {
        return bad(format!("the stiffness must be 0 to 1, got {}", o.stiffness));
    }
    let g = o.servo;
    let gains_ok = g.saturation_error_rad.is_finite()
        && g.saturation_error_rad > 0.0
        && g.damping_time_s.is_finite()
        && g.damping_time_s >= 0.0;
    if !gains_ok {
        return bad("the servo gains must be positive".into());
    }
    let m = o.materials;
    if ![m.sole_friction, m.body_friction, m.floor_friction, m.seat_part_friction, m.restitution]
        .iter()
        .all(|v| v.is_finite() && *v >= 0.0)
    {
        return bad("friction and restitution must be >= 0".into());
    }
    let ratio = o.control_period_s / o.step_s;
    if (ratio - ratio.round()).abs() > 1e-6 {
        return bad(format!(
            "the control period ({} s) must be a whole number of physics steps ({} s)",
            o.control_period_s, o.step_s
        ));
    }
    if !(1..=64).contains(&o.substeps) || !(1..=256).contains(&o.solver_iterations) {
        return bad(format!(
            "the solver needs 1 to 64 substeps and 1 to 256 iterations, got {} and {}",
            o.substeps, o.solver_iterations
        ));
    }
    if !(o.latency_s.is_finite() && (0.0..=1.0).contains(&o.latency_s)) {
        return bad(format!("the servo latency must be 0 to 1 s, got {} s", o.latency_s));
    }
    if !o.start_offsets_rad.iter().all(|v| v.is_finite() && v.abs() <= 0.5) {
        return bad("the start offsets must be finite and at most 0.5 rad".into());
    }
    if !o.floor_tilt_rad.iter().all(|v| v.is_finite() && v.abs() <= 0.3) {
        return bad("the floor tilt must be finite and at most 0.3 rad".into());
    }
    if !(o.fall.max_tilt_rad.is_finite() && o.fall.min_head_fraction.is_finite()) {
        return bad("the fall thresholds must be finite".into());
    }
    if let Some(c) = &o.chair {
        c.validate().map_err(|m| SimError::Options(format!("the chair: {m}")))?;
    }
    Ok(())
}

/// Simulates `timeline` on `robot` (see the module documentation).
pub fn simulate(robot: &Robot, timeline: &Timeline, options: &SimOptions) -> Result<SimReport, SimError> {
    validate(options)?;
    let mut warnings = Vec::new();
    let c = robot.chain;
    let curves: Vec<(usize, &Curve)> = timeline
        .curves
        .iter()
        .filter(|c| !c.muted)
        .filter_map(|c| robot.joint_index(&c.joint).map(|i| (i, c)))
        .collect();
    for curve in timeline.curves.iter().filter(|c| !c.muted && robot.joint_index(&c.joint).is_none()) {
        warnings.push(format!("`{}` is not a joint of `{}`; its curve is ignored", curve.joint, robot.name));
    }
    let duration = timeline.duration_s().max(0.0);
    if !duration.is_finite() || duration > 600.0 {
        return Err(SimError::Options(format!("the timeline lasts {duration} s; at most 600 s are simulated")));
    }
    let mut pose0 = start_pose(robot, timeline);
    let (lhyp, rhyp) = (c.l_hip_yaw_pitch, c.r_hip_yaw_pitch);
    let hyp_differs = (0..=200).any(|k| {
        let t = duration * f64::from(k) / 200.0;
        let value = |j: usize| curves.iter().find(|(i, _)| *i == j).map(|(_, c)| c.evaluate(t));
        match (value(lhyp), value(rhyp)) {
            (Some(l), Some(r)) => (l - r).abs() > 1e-6,
            (l, r) => (l.unwrap_or(pose0.value(lhyp)) - r.unwrap_or(pose0.value(rhyp))).abs() > 1e-6,
        }
    });
    if hyp_differs {
        warnings.push(format!(
            "`{}` differs from `{}`; on NAO they are one motor, and the simulation follows `{}`",
            robot.joints[rhyp].name, robot.joints[lhyp].name, robot.joints[lhyp].name
        ));
    }
    pose0.set(rhyp, pose0.value(lhyp));

    // NAO as it actually sits: the start pose with the start offsets (the
    // chair is placed for the pose the timeline starts in).
    let mut pose_start = pose0.clone();
    for (j, offset) in options.start_offsets_rad.iter().enumerate().take(robot.joints.len()) {
        pose_start.set(j, pose0.value(j) + offset);
    }
    pose_start.set(rhyp, pose_start.value(lhyp));

    // Placement: the start pose's ground frame is the world.
    let body0 = Body::new(robot, &pose_start);
    let chair = options
        .chair
        .map(|chair| PlacedChair { chair, front_edge_x_m: chair_front_x(robot, &curves, &pose0, duration, &chair) });
    let env_shapes = world::environment_shapes(chair.as_ref().map(|p| (&p.chair, p.front_edge_x_m)));
    let robot_shapes = model::shapes(robot);
    let lift = start_lift(&body0, &robot_shapes, &env_shapes);
    if lift > 0.005 {
        warnings.push(format!(
            "the start pose puts the robot {:.1} mm into the chair or the floor; it starts lifted clear",
            lift * 1000.0
        ));
    }
    let placement = Isometry3::from_parts(Translation3::new(0.0, 0.0, lift), nalgebra::UnitQuaternion::identity());

    let mut world = PhysicsWorld::new();
    let [pitch, roll] = options.floor_tilt_rad;
    let gravity = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), roll)
        * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
        * Vector3::new(0.0, 0.0, -GRAVITY_M_S2);
    world.gravity = model::rvec(&gravity);
    world.integration_parameters = IntegrationParameters {
        dt: options.step_s,
        num_solver_iterations: options.substeps,
        // NAO is a tenth of rapier's human scale: millimetre slop, and
        // contacts recomputed every step.
        length_unit: 0.1,
        contact_recycling: false,
        contact_clustering: false,
        num_internal_pgs_iterations: options.solver_iterations,
        ..IntegrationParameters::default()
    };
    world::build(&mut world, chair.as_ref().map(|p| (&p.chair, p.front_edge_x_m)), options.materials.floor_friction);
    let tuning = MotorTuning {
        stiffness: options.stiffness,
        saturation_error_rad: options.servo.saturation_error_rad,
        damping_time_s: options.servo.damping_time_s,
        friction: options.materials.body_friction,
        sole_friction: options.materials.sole_friction,
        seat_part_friction: options.materials.seat_part_friction,
        restitution: options.materials.restitution,
    };
    let model = model::build(robot, &pose_start, &placement, &tuning, &mut world)?;
    world::tag_robot(&mut world, &model);
    let link_ids = model.link_ids(&world);
    let mut runner = Runner::new(robot, &model, &curves, &pose0, options, duration);
    runner.run(&mut world, &link_ids)?;
    Ok(runner.report(chair, lift, warnings))
}

/// x of the chair's front edge ([`Chair::front_edge_x_m`]), the timeline
/// evaluated every 10 ms (the feet planted until the hips first rest).
fn chair_front_x(robot: &Robot, curves: &[(usize, &Curve)], pose0: &Pose, duration: f64, chair: &Chair) -> f64 {
    let steps = (duration / 0.01).ceil().clamp(0.0, 60_000.0) as usize;
    let mut pose = pose0.clone();
    let mut kin = crate::robot::kinematics::Kinematics::new(robot);
    let seated_hip_z = chair.height_m + robot.seat.hip_above_seat_m;
    // Per sample: the hips (x, z) and the shells.
    let samples: Vec<((f64, f64), Vec<crate::clearance::Placed>)> = (0..=steps)
        .map(|k| {
            let t = (k as f64 * 0.01).min(duration);
            if k > 0 {
                for &(i, curve) in curves {
                    pose.set(i, curve.evaluate(t));
                }
            }
            kin.update(robot, if k == 0 { pose0 } else { &pose });
            let hip = kin.hip(robot);
            ((hip.x, hip.z), crate::clearance::placed_shells(robot, &kin).collect())
        })
        .collect();
    chair.front_edge_x_m(
        samples.len(),
        |k| samples[k].0.0,
        |k, front| {
            crate::chair::sitting_gap_m(
                crate::clearance::seat_gap(robot, &samples[k].1, &chair.seat(front)),
                samples[k].0.1 - seated_hip_z,
            )
        },
    )
}

/// How far the robot must be lifted so that none of its shapes starts inside
/// the floor or the chair, m.
fn start_lift(
    body: &Body,
    robot: &[model::ShapeSpec],
    env: &[(world::Thing, rapier3d_f64::prelude::SharedShape, Isometry3<f64>)],
) -> f64 {
    let mut lift: f64 = 0.0;
    for spec in robot {
        let pose = body.links[spec.link] * spec.local;
        for (_, shape, env_pose) in env {
            let contact = rapier3d_f64::parry::query::contact(
                &model::rpose(&pose),
                spec.shape.as_ref(),
                &model::rpose(env_pose),
                shape.as_ref(),
                0.0,
            );
            if let Ok(Some(c)) = contact {
                if c.dist < 0.0 {
                    // Penetration along the normal, converted to a lift.
                    let nz = c.normal2.z.abs().max(0.2);
                    lift = lift.max(-c.dist / nz);
                }
            }
        }
    }
    lift
}

/// The simulation loop and what it records.
struct Runner<'a> {
    robot: &'a Robot,
    model: &'a model::Model,
    options: &'a SimOptions,
    duration: f64,
    /// The timeline value of every simulated joint at time `t`.
    command: Vec<Command<'a>>,
    refs: Vec<Reference>,
    weight_n: f64,
    samples: Vec<SimSample>,
    torque: Option<TorquePeak>,
    saturation: BTreeMap<usize, (f64, f64)>,
    end_s: f64,
    head0: f64,
    fall: Option<Fall>,
    /// Per sample: the robot collider other than the soles and seat parts
    /// that the chair pushed hardest, if any.
    pushers: Vec<Option<usize>>,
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

impl<'a> Runner<'a> {
    fn new(
        robot: &'a Robot,
        model: &'a model::Model,
        curves: &[(usize, &'a Curve)],
        pose0: &Pose,
        options: &'a SimOptions,
        duration: f64,
    ) -> Runner<'a> {
        let command: Vec<Command> = model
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
        let refs = model
            .joints
            .iter()
            .zip(&command)
            .map(|(sj, cmd)| Reference::new(cmd.at(0.0), sj.motor.map_or(f64::INFINITY, |m| m.velocity_rad_s)))
            .collect();
        Runner {
            robot,
            model,
            options,
            duration,
            command,
            refs,
            weight_n: model.mass_kg * GRAVITY_M_S2,
            samples: Vec::new(),
            torque: None,
            saturation: BTreeMap::new(),
            end_s: 0.0,
            head0: 0.0,
            fall: None,
            pushers: Vec::new(),
        }
    }

    fn run(&mut self, world: &mut PhysicsWorld, link_ids: &[usize]) -> Result<(), SimError> {
        let o = self.options;
        let per_period = ((o.control_period_s / o.step_s).round() as usize).max(1);
        let dt = o.step_s;
        let period = per_period as f64 * dt;
        let total = o.settle_s + self.duration + o.hold_s;
        let periods = (total / period).ceil() as usize;
        let mut contacts = Contacts::new(self.model.colliders.len());
        let mut states = Vec::with_capacity(link_ids.len());
        let mut poses = Vec::with_capacity(self.robot.links.len());
        // The head's height at the start, for the fall rule.
        self.model.link_poses(world, &mut poses);
        self.head0 = head_top(self.robot, &poses).z;
        let mut fall_at: Option<f64> = None;
        for k in 0..periods {
            let t0 = k as f64 * period - o.settle_s;
            let t1 = t0 + period;
            let lag = o.latency_s;
            let (from, to): (Vec<f64>, Vec<f64>) =
                self.command.iter().map(|c| (c.at(t0 - lag), c.at(t1 - lag))).unzip();
            contacts.clear();
            for s in 0..per_period {
                let frac = (s + 1) as f64 / per_period as f64;
                for (i, r) in self.refs.iter_mut().enumerate() {
                    r.advance(from[i] + frac * (to[i] - from[i]), dt);
                    self.model.set_motor(world, link_ids[i], i, r.position, r.velocity);
                }
                world.step();
                contacts.accumulate(world, self.model);
                self.model.joint_states(world, link_ids, &mut states);
                self.track_torque(&states, t0 + frac * period, dt);
            }
            self.model.link_poses(world, &mut poses);
            if !poses[self.robot.root].translation.vector.iter().all(|v| v.is_finite()) {
                return Err(SimError::Unstable { time_s: t1 });
            }
            let sample = self.sample(world, t1, period, &contacts, &states, &poses, &to);
            if self.fall.is_none() {
                self.fall = self.detect_fall(&sample, &poses);
                if self.fall.is_some() {
                    fall_at = Some(t1);
                }
            }
            self.samples.push(sample);
            self.pushers.push(self.hardest_pusher(&contacts));
            self.end_s = t1;
            if fall_at.is_some_and(|t| t1 >= t + AFTER_FALL_S) {
                break;
            }
            if self.fall.is_none() && t1 > self.duration && self.at_rest(t1) {
                break;
            }
        }
        Ok(())
    }

    /// Whether NAO has been at rest through the last [`REST_S`] of the hold:
    /// the CoM within [`REST_COM_M`] and every joint within
    /// [`REST_JOINT_RAD`] of where they were then, the hold begun at least
    /// that long ago. Nothing changes after that (the commands are
    /// constant), so the hold may end there.
    fn at_rest(&self, t: f64) -> bool {
        if t < self.duration + self.options.latency_s + REST_S {
            return false;
        }
        let n = self.samples.len();
        let periods = (REST_S / self.options.control_period_s).round() as usize;
        if n <= periods {
            return false;
        }
        let last = &self.samples[n - 1];
        self.samples[n - 1 - periods..n - 1].iter().all(|s| {
            (0..3).all(|k| (s.com_m[k] - last.com_m[k]).abs() <= REST_COM_M)
                && s.actual_rad.iter().zip(&last.actual_rad).all(|(a, b)| (a - b).abs() <= REST_JOINT_RAD)
                && s.on_seat == last.on_seat
        })
    }

    fn hardest_pusher(&self, contacts: &Contacts) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, (_, spec)) in self.model.colliders.iter().enumerate() {
            let f = contacts.chair[i];
            if spec.role == Role::Other && f > 0.0 && best.is_none_or(|b| f > b.1) {
                best = Some((i, f));
            }
        }
        best.map(|b| b.0)
    }

    fn track_torque(&mut self, states: &[(f64, f64)], t: f64, dt: f64) {
        for (i, sj) in self.model.joints.iter().enumerate() {
            let Some(m) = sj.motor else { continue };
            let (q, v) = states[i];
            let r = &self.refs[i];
            let tau = (m.kp * (r.position - q) + m.kd * (r.velocity - v)).clamp(-m.cap_n_m, m.cap_n_m);
            let ratio = if m.cap_n_m > 0.0 { tau.abs() / m.cap_n_m } else { 0.0 };
            if self.torque.as_ref().is_none_or(|p| ratio > p.ratio) {
                self.torque = Some(TorquePeak {
                    joint: self.robot.joints[sj.joint].name.clone(),
                    torque_n_m: tau,
                    cap_n_m: m.cap_n_m,
                    ratio,
                    time_s: t,
                });
            }
            if ratio >= 0.999 {
                let e = self.saturation.entry(i).or_insert((t, 0.0));
                e.1 += dt;
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        world: &PhysicsWorld,
        t: f64,
        period: f64,
        contacts: &Contacts,
        states: &[(f64, f64)],
        poses: &[Isometry3<f64>],
        targets: &[f64],
    ) -> SimSample {
        let robot = self.robot;
        let mut com = Vector3::zeros();
        let mut mass = 0.0;
        for b in self.model.bodies.iter().flatten() {
            if let Some(rb) = world.bodies.get(*b) {
                let p = rb.center_of_mass();
                com += rb.mass() * Vector3::new(p.x, p.y, p.z);
                mass += rb.mass();
            }
        }
        let com = if mass > 0.0 { com / mass } else { com };
        let feet = Feet::new(robot, poses);
        let sole_force = [contacts.sole[0] / period, contacts.sole[1] / period];
        let total = sole_force[0] + sole_force[1];
        let cop = (total > COP_FRACTION * self.weight_n)
            .then(|| [contacts.sole_moment[0] / (total * period), contacts.sole_moment[1] / (total * period)]);
        let mut seat = 0.0;
        let mut chair_other = 0.0;
        let mut floor_other = 0.0;
        for (i, (_, spec)) in self.model.colliders.iter().enumerate() {
            match spec.role {
                Role::Seat => seat += contacts.chair[i] / period,
                Role::Other => chair_other += contacts.chair[i] / period,
                Role::Sole(_) => {}
            }
            floor_other += contacts.floor[i] / period;
        }
        let hip = midpoint(
            poses[robot.joints[robot.chain.l_hip].child].translation.vector,
            poses[robot.joints[robot.chain.r_hip].child].translation.vector,
        );
        let up = poses[robot.root].rotation * Vector3::z();
        SimSample {
            time_s: t,
            com_m: [com.x, com.y, com.z],
            com_x_feet_m: feet.x_of(&com),
            cop_m: cop,
            cop_x_feet_m: cop.map(|p| feet.x_of(&Vector3::new(p[0], p[1], 0.0))),
            sole_force_n: sole_force,
            seat_force_n: seat,
            chair_other_force_n: chair_other,
            floor_other_force_n: floor_other,
            hip_m: [hip.x, hip.y, hip.z],
            head_top_z_m: head_top(robot, poses).z,
            torso_tilt_rad: up.z.clamp(-1.0, 1.0).acos(),
            sole_m: [feet.left.into(), feet.right.into()],
            on_seat: seat > CONTACT_FRACTION * self.weight_n,
            target_rad: targets.to_vec(),
            actual_rad: states.iter().map(|s| s.0).collect(),
        }
    }

    fn detect_fall(&self, s: &SimSample, poses: &[Isometry3<f64>]) -> Option<Fall> {
        let rule = if s.torso_tilt_rad > self.options.fall.max_tilt_rad {
            "tilt"
        } else if s.head_top_z_m < self.options.fall.min_head_fraction * self.head0 {
            "head-height"
        } else {
            return None;
        };
        let feet = Feet::new(self.robot, poses);
        let up = poses[self.robot.root].rotation * Vector3::z();
        let lateral = Vector3::z().cross(&feet.forward);
        // The way the torso leans if it leans, else where the CoM is.
        let (fwd, side) = if s.torso_tilt_rad > 0.2 {
            (up.dot(&feet.forward), up.dot(&lateral))
        } else {
            let com = Vector3::from(s.com_m) - feet.mid.coords;
            (com.dot(&feet.forward), com.dot(&lateral))
        };
        let direction = if side.abs() > fwd.abs() {
            FallDirection::Sideways
        } else if fwd > 0.0 {
            FallDirection::Forwards
        } else {
            FallDirection::Backwards
        };
        Some(Fall { time_s: s.time_s, direction, rule })
    }

    fn report(self, chair: Option<PlacedChair>, lift: f64, warnings: Vec<String>) -> SimReport {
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
            joint_names,
            samples,
        }
    }
}

/// The feet: the points below the ankles and the direction they face.
struct Feet {
    left: Point3<f64>,
    right: Point3<f64>,
    mid: Point3<f64>,
    /// Horizontal unit vector the feet face.
    forward: Vector3<f64>,
}

impl Feet {
    fn new(robot: &Robot, poses: &[Isometry3<f64>]) -> Feet {
        let frame = |i: usize| {
            let f = &robot.frames[i];
            poses[f.link] * Translation3::from(f.origin_m)
        };
        let (l, r) = (frame(robot.left_sole), frame(robot.right_sole));
        let left = Point3::from(l.translation.vector);
        let right = Point3::from(r.translation.vector);
        let mut forward = l.rotation * Vector3::x() + r.rotation * Vector3::x();
        forward.z = 0.0;
        let forward = if forward.norm() > 1e-9 { forward.normalize() } else { Vector3::x() };
        Feet { left, right, mid: nalgebra::center(&left, &right), forward }
    }

    /// x of a point relative to the feet (forward of the ankles' midpoint).
    fn x_of(&self, p: &Vector3<f64>) -> f64 {
        let d = p - self.mid.coords;
        Vector3::new(d.x, d.y, 0.0).dot(&self.forward)
    }
}

fn midpoint(a: Vector3<f64>, b: Vector3<f64>) -> Point3<f64> {
    Point3::from(0.5 * (a + b))
}

fn head_top(robot: &Robot, poses: &[Isometry3<f64>]) -> Point3<f64> {
    match robot.frames.iter().find(|f| f.name == "head_top") {
        Some(f) => poses[f.link] * Point3::from(f.origin_m),
        None => Point3::from(poses[robot.link_index("Head").unwrap_or(robot.root)].translation.vector),
    }
}
