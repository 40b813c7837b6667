//! Robot descriptions: the body stsc plans for, checks and simulates.
//!
//! A description is data (TOML, schema below, `docs/robot-files.md`): a
//! kinematic tree of links and revolute joints with NAOqi joint names, their
//! limits, each link's mass, centre of mass and inertia, the soles, the
//! hip-above-seat clearance, named postures, and how the planner estimates
//! the centre of mass ([`Estimate`]). Three descriptions are built in and
//! embedded in the binary:
//!
//! * `nao-v5` (`robots/nao-v5.toml`): the whole-body NAO V5 (H25) model with
//!   the figures of the qiBullet URDF and the limit tables of the paper;
//! * `nao-v6` (`robots/nao-v6.toml`): NAO V6, the same links with the V6
//!   head's mass and the V6 motors' speeds;
//! * `paper` (`robots/paper.toml`): the paper's simplified head-arm-torso
//!   (HAT) model, a planar chain with massless legs, used with
//!   `--model paper` to plan exactly as the paper does.
//!
//! A user picks one by name (`--robot nao-v6`) or passes a file with
//! `--robot FILE.toml`; a file is validated the same way, and its errors
//! name the file, the line and the offending entry.
//!
//! This module is the data: the types of a validated description and what
//! can be asked of them without moving a joint. Reading and validating a
//! file (`description.rs`) sits a layer up, beside [`kinematics`] and
//! [`dynamics`]: the knee height a file leaves out is derived by forward
//! kinematics. [`uncertainty`] is the robustness trials' model, which a
//! description carries in its `[trials]` table.

mod description;
pub mod dynamics;
pub mod kinematics;
pub mod uncertainty;

use std::collections::BTreeMap;

use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::timeline::CurveUnit;

/// Names of the built-in descriptions, for help texts and errors.
pub const BUILTIN_NAMES: [&str; 3] = ["nao-v5", "nao-v6", "paper"];

/// The NAOqi names of the sagittal leg chain the stages move; every robot
/// file must define them.
pub mod names {
    pub const L_HIP_YAW_PITCH: &str = "LHipYawPitch";
    pub const R_HIP_YAW_PITCH: &str = "RHipYawPitch";
    pub const L_HIP_PITCH: &str = "LHipPitch";
    pub const R_HIP_PITCH: &str = "RHipPitch";
    pub const L_KNEE_PITCH: &str = "LKneePitch";
    pub const R_KNEE_PITCH: &str = "RKneePitch";
    pub const L_ANKLE_PITCH: &str = "LAnklePitch";
    pub const R_ANKLE_PITCH: &str = "RAnklePitch";
    pub const L_SHOULDER_PITCH: &str = "LShoulderPitch";
    pub const R_SHOULDER_PITCH: &str = "RShoulderPitch";
}

/// A validated robot description.
#[derive(Debug, Clone)]
pub struct Robot {
    /// Short name, e.g. `nao-v5`.
    pub name: String,
    /// One line saying what the description is.
    pub description: String,
    /// How the robot's software runs motions (`[runtime]`).
    pub runtime: RuntimeSettings,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// Fixed frames (soles, head top) attached to links.
    pub frames: Vec<Frame>,
    /// Index of the root link (NAO: `torso`).
    pub root: usize,
    pub sole: SoleOutline,
    pub seat: Seat,
    /// Collision shells: the body's outer surface as primitives fixed to
    /// links (what touches the floor, the seat and the chair).
    pub shells: Vec<Shell>,
    /// Named postures; joints a posture does not list keep their value.
    pub postures: BTreeMap<String, Posture>,
    pub estimate: Estimate,
    pub planner: PlannerSettings,
    /// The uncertainty model of robustness trials (`[trials]`, the
    /// defaults where it says nothing; docs/robustness.md).
    pub trials: uncertainty::Uncertainty,
    /// Joint indices, parents before children (forward-kinematics order).
    pub(crate) fk_order: Vec<usize>,
    /// Joint indices in the order that computes every link from the left
    /// sole's link: `true` walks a joint from child to parent (up the left
    /// leg to the root), `false` from parent to child.
    pub(crate) ground_order: Vec<(usize, bool)>,
    /// How each joint turns (indexed like `joints`).
    pub(crate) axes: Vec<JointAxis>,
    /// The sagittal chain's joint indices.
    pub(crate) chain: LegChain,
    pub(crate) left_sole: usize,
    pub(crate) right_sole: usize,
}

/// One rigid body.
#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    pub mass_kg: f64,
    /// Centre of mass in the link's own frame, metres.
    pub com_m: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link frame, kg m^2.
    pub inertia_kg_m2: Option<Inertia>,
}

/// A symmetric inertia tensor, kg m^2.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    pub xx: f64,
    pub yy: f64,
    pub zz: f64,
    pub xy: f64,
    pub xz: f64,
    pub yz: f64,
}

/// One revolute joint.
#[derive(Debug, Clone)]
pub struct Joint {
    /// NAOqi name, e.g. `LKneePitch`.
    pub name: String,
    pub parent: usize,
    pub child: usize,
    /// Joint origin in the parent link's frame, metres.
    pub origin_m: Vector3<f64>,
    pub axis: Unit<Vector3<f64>>,
    pub limits: Limits,
    /// Motor torque cap, N m.
    pub effort_n_m: f64,
    /// Speed cap, rad/s.
    pub velocity_rad_s: f64,
    /// Radians for joints, a 0..1 ratio for the hands.
    pub unit: CurveUnit,
}

/// Position limits of a joint, radians (or ratio for the hands).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
}

impl Limits {
    /// `true` if `value` lies within the limits.
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower && value <= self.upper
    }

    /// The limits narrowed by `margin` on each side.
    pub fn shrunk(&self, margin: f64) -> Limits {
        let mid = 0.5 * (self.lower + self.upper);
        Limits { lower: (self.lower + margin).min(mid), upper: (self.upper - margin).max(mid) }
    }

    /// The range both `self` and `other` allow.
    pub fn intersect(&self, other: &Limits) -> Limits {
        Limits { lower: self.lower.max(other.lower), upper: self.upper.min(other.upper) }
    }

    pub fn clamp(&self, value: f64) -> f64 {
        value.clamp(self.lower, self.upper)
    }
}

/// A frame fixed to a link.
#[derive(Debug, Clone)]
pub struct Frame {
    pub name: String,
    pub link: usize,
    /// Origin in the link's frame, metres.
    pub origin_m: Vector3<f64>,
}

/// The sole of one foot as a rectangle around the point below the ankle,
/// metres (nao-model.md §2). Left and right soles mirror each other.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoleOutline {
    /// How far the sole reaches in front of the ankle axis.
    pub front_m: f64,
    /// How far the sole reaches behind the ankle axis.
    pub back_m: f64,
    /// From the ankle to the sole's inner edge (towards the other foot).
    pub inner_m: f64,
    /// From the ankle to the sole's outer edge.
    pub outer_m: f64,
}

/// What a shell does in contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ShellRole {
    /// A sole: stands on the floor, carries the centre of pressure.
    Sole,
    /// What NAO sits on (the thighs and buttocks): rests on the seat while
    /// seated.
    Seat,
    /// Every other part: touching the chair or the floor with it is leaning
    /// on something.
    Body,
}

/// A primitive shape in a link's frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    Sphere {
        center_m: Vector3<f64>,
        radius_m: f64,
    },
    /// The points within `radius_m` of the segment `a_m`-`b_m`.
    Capsule {
        a_m: Vector3<f64>,
        b_m: Vector3<f64>,
        radius_m: f64,
    },
    /// A box aligned with the link frame's axes.
    Cuboid {
        center_m: Vector3<f64>,
        half_m: Vector3<f64>,
    },
}

/// One collision shell.
#[derive(Debug, Clone, PartialEq)]
pub struct Shell {
    /// For reports, e.g. `LTibia (calf)`.
    pub name: String,
    pub link: usize,
    pub role: ShellRole,
    pub shape: Shape,
}

/// How the robot sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seat {
    /// Height of the hip pitch axis above the seat surface when seated, m.
    pub hip_above_seat_m: f64,
    /// Height of the knee axis above the floor with the shank vertical, m;
    /// derived from the chain unless the description gives it (the paper
    /// calibrates it: "90 degree is 10.0 cm").
    pub knee_height_m: f64,
    /// The reference seated HipPitch of Eq. (3), rad: with the reference
    /// knee it fixes the torso attitude the seated pose keeps (paper:
    /// -75.5 deg; NAO V5: -90 deg, torso upright).
    pub reference_hip_rad: f64,
    /// The reference seated KneePitch of Eq. (3), rad (90 deg in both).
    pub reference_knee_rad: f64,
}

/// A named set of joint values, radians (ratio for hands).
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    /// (joint index, value) pairs in the robot's joint order.
    pub values: Vec<(usize, f64)>,
}

/// How the planner estimates the centre of mass it moves over the feet.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "method", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Estimate {
    /// Whole-body centre of mass by forward kinematics over every link; the
    /// hip and ankle updates are solved numerically (algorithm.md §3).
    WholeBody,
    /// The paper's head-arm-torso model: a point mass `d_com_m` from the hip,
    /// straight above it in the reference pose, massless legs, and the
    /// closed-form Eq. (1), (4), (7), (8).
    PaperHat {
        /// Hip to HAT centre of mass, m (paper: 15 cm).
        d_com_m: f64,
        /// Thigh length, m (paper: 10 cm).
        d_thigh_m: f64,
        /// Shank length, m (paper: 10.3 cm).
        d_shank_m: f64,
    },
}

/// What the planner does unless the command line says otherwise.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSettings {
    /// Where the CoM should end, standing, metres in front of the ankle axis
    /// (algorithm.md §4 "Target"; 0 is the middle of Table 1's Middle region).
    pub target_com_x_m: f64,
    /// Where the feet's tuck and the CoM transfer bring the CoM before the
    /// hips leave the seat, m in front of the ankle axis (the rise then
    /// moves it to `target_com_x_m`); `target_com_x_m` if not given.
    #[serde(default)]
    pub seat_off_com_x_m: Option<f64>,
    /// Planned angles stay this far inside every joint limit, rad.
    pub limit_margin_rad: f64,
    /// Pull the feet back under the seat before rising (not in the paper).
    pub tuck_feet: bool,
    /// Posture whose arm joints are raised before the CoM transfer (not in
    /// the paper); empty for none.
    pub arms_posture: String,
    /// Posture the non-leg joints hold while seated.
    pub seated_posture: String,
    /// Posture the standing phase ends in.
    pub final_posture: String,
    /// Correct the final ankle so that the CoM ends at the target (the
    /// Table 1 region rule applied offline).
    pub correct_final_ankle: bool,
    /// Duration of the preparation (feet back, arms forward), s.
    pub prepare_s: f64,
    /// Duration of the CoM transfer (hip lean, then ankle), s.
    pub transfer_s: f64,
    /// Delay of the ankle behind the hip within the transfer, s.
    pub ankle_lag_s: f64,
    /// Duration of the standing phase, s.
    pub rise_s: f64,
    /// Waypoints inside the standing phase at which the ankle is corrected
    /// to keep the CoM at the target (0 for a single cubic, as the paper).
    pub rise_waypoints: u32,
    /// The values the planner's search may choose from, where the command
    /// line leaves them free (docs/algorithm.md, "Plans chosen for margin");
    /// none: no search.
    #[serde(default)]
    pub search: SearchSpace,
    /// The share of every motor's `effort_n_m` planned motions leave unused
    /// (0.3: the check's inverse dynamics may need at most 70 % of it). The
    /// check's model leaves out what a real motor also fights (gear
    /// friction, servo lag: the simulation needs up to a quarter more torque
    /// than the inverse dynamics on the default plan's arms) and a warm NAO
    /// lowers its motors' stiffness (docs/algorithm.md, "The check").
    /// Optional in a file; 0.3 when left out.
    #[serde(default = "default_torque_margin")]
    pub torque_margin: f64,
    /// Where the feet are placed seated, m: the ankle axes this far in front
    /// of the seat's front edge (negative: under the seat), the knees and
    /// ankles by leg IK with the hips on the seat and the feet flat
    /// (`--ankle-from-edge`; the REEM-C protocol's foot placement). `None`:
    /// the shanks vertical (stage 1's derived pose). Not read from a
    /// description: it is where NAO sits, not a property of the robot.
    #[serde(skip)]
    pub seated_ankle_from_edge_m: Option<f64>,
    /// The seat height's tolerance this model plans with, m, where neither
    /// the command line (`--chair-tolerance`) nor a chair file gives one;
    /// left out: the chair's default (0.5 cm, plans for the lowest seat it
    /// allows). The `paper` model sets 0: the paper's literal plan is for
    /// the chair as given.
    #[serde(default)]
    pub chair_tolerance_m: Option<f64>,
}

impl PlannerSettings {
    /// Where the CoM goes before seat-off, m in front of the ankles.
    pub fn seat_off_target_m(&self) -> f64 {
        self.seat_off_com_x_m.unwrap_or(self.target_com_x_m)
    }
}

/// The free parameters of a plan and the values the search tries.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchSpace {
    /// Where NAO sits: its hip axes this far behind the seat's front edge, m.
    #[serde(default)]
    pub hip_behind_edge_m: Vec<f64>,
    /// Where the CoM is brought before seat-off, m in front of the ankles.
    #[serde(default)]
    pub seat_off_com_x_m: Vec<f64>,
    /// Where NAO perches on a seat too high for its thighs to rest on it
    /// from any of `hip_behind_edge_m` (they would cross its front edge):
    /// the hip axes this far behind the edge (negative: in front of it), m.
    #[serde(default)]
    pub perch_hip_behind_edge_m: Vec<f64>,
}

/// [`PlannerSettings::torque_margin`] when a description leaves it out.
pub const DEFAULT_TORQUE_MARGIN: f64 = 0.3;

fn default_torque_margin() -> f64 {
    DEFAULT_TORQUE_MARGIN
}

/// Which built-in or file-based description to load.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RobotSource {
    Builtin(&'static str),
    File(std::path::PathBuf),
}

impl RobotSource {
    /// `nao-v5`, `nao-v6`, `paper`, or a path to a TOML file.
    pub fn parse(text: &str) -> RobotSource {
        match BUILTIN_NAMES.iter().find(|n| **n == text) {
            Some(name) => RobotSource::Builtin(name),
            None => RobotSource::File(text.into()),
        }
    }
}

impl Robot {
    /// ALMotion's cycle on this robot, s (`[runtime] motion_cycle_s`).
    pub fn motion_cycle_s(&self) -> f64 {
        self.runtime.motion_cycle_s
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The joint called `name`.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.links.iter().map(|l| l.mass_kg).sum()
    }

    /// A posture by name.
    pub fn posture(&self, name: &str) -> Option<&Posture> {
        self.postures.get(name)
    }

    /// The sagittal limits the planner may use for (hip, knee, ankle) pitch:
    /// the intersection of the left and right joints' limits, narrowed by
    /// `margin_rad`, so one value suits both legs.
    pub fn leg_pitch_limits(&self, margin_rad: f64) -> [Limits; 3] {
        let c = &self.chain;
        let both = |l: usize, r: usize| self.joints[l].limits.intersect(&self.joints[r].limits).shrunk(margin_rad);
        [both(c.l_hip, c.r_hip), both(c.l_knee, c.r_knee), both(c.l_ankle, c.r_ankle)]
    }

    /// This robot with every shell but the soles and the parts it sits on
    /// `scale` times larger (radii and half extents; centres and axes stay):
    /// the planner's worst case and the trials' shell uncertainty.
    pub fn enlarged_shells(&self, scale: f64) -> Robot {
        let mut r = self.clone();
        for shell in r.shells.iter_mut().filter(|s| s.role == ShellRole::Body) {
            shell.shape = match shell.shape {
                Shape::Sphere { center_m, radius_m } => Shape::Sphere { center_m, radius_m: radius_m * scale },
                Shape::Capsule { a_m, b_m, radius_m } => Shape::Capsule { a_m, b_m, radius_m: radius_m * scale },
                Shape::Cuboid { center_m, half_m } => Shape::Cuboid { center_m, half_m: half_m * scale },
            };
        }
        r
    }
}

/// Indices of the joints the stages move symmetrically.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LegChain {
    pub l_hip_yaw_pitch: usize,
    pub r_hip_yaw_pitch: usize,
    pub l_hip: usize,
    pub r_hip: usize,
    pub l_knee: usize,
    pub r_knee: usize,
    pub l_ankle: usize,
    pub r_ankle: usize,
}

/// How the robot's software runs motions (`[runtime]` of a description).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuntimeSettings {
    /// ALMotion's cycle, s: 20 ms on NAO V5 (NAOqi 2.1), about 24 ms on
    /// NAO6 (NAOqi 2.8); the runtime controller runs once per cycle.
    #[serde(default = "default_motion_cycle_s")]
    pub motion_cycle_s: f64,
}

fn default_motion_cycle_s() -> f64 {
    0.02
}

impl Default for RuntimeSettings {
    fn default() -> RuntimeSettings {
        RuntimeSettings { motion_cycle_s: default_motion_cycle_s() }
    }
}

/// How a joint turns, precomputed from its axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointAxis {
    X,
    Y,
    Z,
    Other(Unit<Vector3<f64>>),
}

impl JointAxis {
    /// The kind of a unit axis: one of the frame's own axes, or any other.
    pub fn of(axis: &Unit<Vector3<f64>>) -> JointAxis {
        let near = |v: Vector3<f64>| (axis.into_inner() - v).norm() < 1e-12;
        if near(Vector3::x()) {
            JointAxis::X
        } else if near(Vector3::y()) {
            JointAxis::Y
        } else if near(Vector3::z()) {
            JointAxis::Z
        } else {
            JointAxis::Other(*axis)
        }
    }
}
