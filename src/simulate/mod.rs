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

mod closed;
mod control;
mod machine;
mod model;
mod motion;
pub mod naoqi;
mod report;
pub mod sensors;
pub mod trace;
mod world;

use serde::Serialize;

pub use crate::chair::{Chair, ChairStyle};
pub use report::{
    Fall, FallDirection, JointPeak, PlacedChair, Push, Saturation, SimReport, SimSample, SimVerdict, TorquePeak,
};

use crate::pose::Pose;
use crate::robot::Robot;
use crate::robot::kinematics::Body;
use crate::timeline::{Curve, Handle, Interpolation, Key, Timeline};
pub use closed::{ControlRun, simulate_controlled};
use machine::{Machine, Start};
use motion::Playback;
use nalgebra::Isometry3;
pub use sensors::SensorModel;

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
    /// How the simulated sensors lag and how noisy they are (read by the
    /// runtime controller and by scripts through the NAOqi shim).
    pub sensors: SensorModel,
    /// What the robot's own state reports: motor temperatures and battery.
    pub condition: RobotCondition,
}

/// The motors' temperatures and the battery, as ALMemory reports them.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct RobotCondition {
    /// Battery charge, 0..1.
    pub battery: f64,
    /// Motors that are not cool: (joint, NAOqi temperature status 1-3,
    /// deg C); every other motor reads status 0 at 40 C.
    pub hot_motors: Vec<HotMotor>,
}

/// A motor that is not cool.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct HotMotor {
    pub joint: String,
    /// NAOqi's `Temperature/Sensor/Status`: 1 hot, 2 very hot, 3 critically
    /// hot.
    pub status: u8,
    pub temperature_c: f64,
}

impl Default for RobotCondition {
    fn default() -> RobotCondition {
        RobotCondition { battery: 1.0, hot_motors: Vec::new() }
    }
}

impl RobotCondition {
    /// The temperature status and temperature of `joint`'s motor.
    pub fn motor(&self, joint: &str) -> (u8, f64) {
        self.hot_motors.iter().find(|m| m.joint == joint).map_or((0, 40.0), |m| (m.status, m.temperature_c))
    }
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
            sensors: SensorModel::default(),
            condition: RobotCondition::default(),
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

/// What every run starts from: the timeline's curves for the robot's
/// joints, its start pose, where NAO actually sits and where the chair is.
pub(crate) struct Setup<'t> {
    /// (robot joint index, curve) of every unmuted curve of a robot joint.
    pub curves: Vec<(usize, &'t Curve)>,
    pub warnings: Vec<String>,
    /// Length of the timeline, s.
    pub duration: f64,
    /// The timeline's start pose (`RHipYawPitch` following `LHipYawPitch`).
    pub pose0: Pose,
    /// NAO as it actually sits: `pose0` with the start offsets.
    pub pose_start: Pose,
    pub chair: Option<PlacedChair>,
    /// How far the robot is lifted so that nothing starts inside the chair
    /// or the floor, m.
    pub lift: f64,
    /// How far it is tilted back onto a seat below it, rad.
    pub tilt: f64,
    /// Where its ground frame is in the world.
    pub placement: Isometry3<f64>,
}

/// Validates the options and places NAO and the chair for `timeline`.
pub(crate) fn setup<'t>(robot: &Robot, timeline: &'t Timeline, options: &SimOptions) -> Result<Setup<'t>, SimError> {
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
    let chair = options.chair.map(|chair| PlacedChair {
        chair,
        front_edge_x_m: machine::chair_front_x(robot, &curves, &pose0, duration, &chair),
    });
    let env_shapes = world::environment_shapes(chair.as_ref().map(|p| (&p.chair, p.front_edge_x_m)));
    let robot_shapes = model::shapes(robot);
    let (lift, shift) = machine::start_lift(&body0, &robot_shapes, &env_shapes);
    if lift > 0.005 {
        warnings.push(format!(
            "the start pose puts the robot {:.1} mm into the chair or the floor; it starts lifted clear",
            lift * 1000.0
        ));
    }
    if shift > 0.001 {
        warnings.push(format!(
            "the start pose puts a shell {:.1} mm into a face of the chair; NAO starts that much further forward",
            shift * 1000.0
        ));
    }
    let base = Isometry3::translation(shift, 0.0, lift);
    let tilt = machine::start_tilt(robot, &body0, base, &robot_shapes, &env_shapes);
    let placement = if tilt > 0.0 {
        warnings.push(format!(
            "the seat is below the start pose's buttocks: NAO starts resting on it and on its heels, tilted back {:.1} deg",
            tilt.to_degrees()
        ));
        machine::heel_tilt(machine::heel_point(robot, &body0, base), tilt) * base
    } else {
        base
    };
    Ok(Setup { curves, warnings, duration, pose0, pose_start, chair, lift, tilt, placement })
}

/// What the robot runs.
#[derive(Debug, Clone, Copy)]
pub enum Program<'a> {
    /// A timeline played open loop, as `angleInterpolationBezier` plays it
    /// (today's scripts with `--open-loop`, and any motion file).
    OpenLoop(&'a Timeline),
    /// A plan's timeline driven by its runtime controller, as the generated
    /// script runs it ([`simulate_controlled`]).
    ClosedLoop(&'a Timeline, &'a crate::controller::Controller),
}

impl<'a> Program<'a> {
    /// What the script generated from `compiled` runs: the plan's timeline
    /// with its runtime controller, or open loop without one.
    pub fn of(compiled: &'a crate::compile::Compiled) -> Program<'a> {
        match &compiled.controller {
            Some(c) => Program::ClosedLoop(&compiled.timeline, c),
            None => Program::OpenLoop(&compiled.timeline),
        }
    }

    /// The timeline the program plays.
    pub fn timeline(&self) -> &'a Timeline {
        match *self {
            Program::OpenLoop(t) | Program::ClosedLoop(t, _) => t,
        }
    }
}

/// Simulates `program` on `robot`.
pub fn simulate_program(robot: &Robot, program: Program<'_>, options: &SimOptions) -> Result<SimReport, SimError> {
    match program {
        Program::OpenLoop(timeline) => simulate(robot, timeline, options),
        Program::ClosedLoop(timeline, controller) => simulate_controlled(robot, timeline, controller, options),
    }
}

/// Simulates `timeline` on `robot`, played open loop as ALMotion's
/// `angleInterpolationBezier` plays it (see the module documentation).
pub fn simulate(robot: &Robot, timeline: &Timeline, options: &SimOptions) -> Result<SimReport, SimError> {
    let s = setup(robot, timeline, options)?;
    let start = Start { actual_pose: &s.pose_start, chair: s.chair, duration_s: s.duration };
    let mut machine = Machine::new(robot, options, start, s.placement)?;
    let playback = Playback::new(robot, &machine.model, &s.curves, &s.pose0, options);
    machine.reset_references(&playback.at(0.0));
    let speeds = machine.max_speeds();
    let periods = ((options.settle_s + s.duration + options.hold_s) / machine.period_s).ceil() as usize;
    let lag = options.latency_s;
    for _ in 0..periods {
        let t0 = machine.time_s();
        let t1 = t0 + machine.period_s;
        machine.period(&playback.at(t0 - lag), &playback.at(t1 - lag), &speeds)?;
        if machine.finished() {
            break;
        }
    }
    Ok(machine.report(s.chair, s.lift, s.tilt, s.warnings))
}
