//! Stability analysis of any timeline on the whole-body robot model
//! (section III of the paper, Table 1; algorithm.md, "The check").
//!
//! Every `step_s` (10 ms, ALMotion's DCM rate, by default) the timeline is
//! evaluated as ALMotion plays it, and forward kinematics of the whole body
//! gives, in the ground frame (feet flat, x forward of the ankle axes):
//!
//! * the whole-body CoM and the head-arm-torso CoM;
//! * the exact multibody ZMP ([`crate::robot::dynamics`]): every link's
//!   acceleration and rate of change of angular momentum, by central
//!   differences over 5 ms of the poses around the sample (relative to the
//!   hips while they rest on the seat and the feet may slide, to the feet
//!   otherwise); the single-point-mass estimate `x - z x'' / (z'' + g)` is
//!   kept beside it as a comparison ([`ZmpModel`]);
//! * where the contacts carry the body ([`support`]): the floor alone once
//!   the hips are off the seat or the seat has unloaded, the seat and the
//!   feet while it carries weight; the CoP (centre of the normal forces),
//!   its Table 1 region, Back (< -2 cm), Middle, Front (> 2 cm), or outside
//!   the support polygon (the convex hull of both soles), and the signed
//!   distance to the polygon's edge;
//! * the torque every motor must give (inverse dynamics with those
//!   contacts), against its effort times the stiffness;
//! * whether the hips rest on the seat: the hip axis at most `seat_tolerance`
//!   above the height it has when NAO sits (seat + clearance);
//! * the paper's three distances: head-floor, hip-seat, hip-floor.
//!
//! Rules: while the seat carries weight the CoP must stay inside the
//! support of seat and feet (the hull of both soles and the seat contacts)
//! by `margin_m`, or NAO tips off the seat (`seated-zmp-outside`); once the
//! feet carry everything (from the earlier of the geometric and the force
//! seat-off) inside the feet's polygon by `margin_m` (`cop-outside-polygon`),
//! and no foot's CoP may stay within [`ROLLING_EDGE_M`] of its sole's edge
//! for more than [`ROLLING_TIME_S`] (`feet-rolling`); no motor beyond its
//! torque limit (`torque-limit`). Joint and speed limits, hips driven below
//! the seat (the seat would lift the feet) and one foot leaving the floor
//! are violations too. The verdict: `stands`, `halfway` (CoM over the feet,
//! not upright), `seated`, or `infeasible` (which rule failed, when, by how
//! much).
//!
//! The files: [`check`] (`check.rs`) runs the passes and judges the rules;
//! `report.rs` holds the report's types; `body.rs` each sample's body
//! points and motors; `support.rs` the contacts and their forces; `seat.rs`
//! whether the hips rest on the seat, and the shells' clearances;
//! `polygon.rs` the support polygons; `trackers.rs` each rule's bookkeeping
//! over the samples; `limits.rs` joint and speed limits.

mod body;
mod check;
mod limits;
mod polygon;
mod report;
mod seat;
mod support;
#[cfg(test)]
mod tests;
mod trackers;

use serde::Serialize;

use crate::chair::{Chair, ChairStyle};
use crate::pose::Pose;
use crate::robot::Robot;
use crate::timeline::Timeline;
pub use check::check;
pub use limits::limit_violations;
pub use polygon::{signed_distance, support_polygon};
pub use report::{CheckSample, Closest, Extent, Region, Rule, TorqueMargin, Verdict, Violation, chair_words};

pub use crate::robot::dynamics::GRAVITY_M_S2;

/// ALMotion's command period on NAO V5, s (nao-model.md §10): the
/// point-mass ZMP estimate differentiates the CoM over it.
pub const ALMOTION_PERIOD_S: f64 = 0.02;

/// A joint value counts as beyond its limit only past this, rad (0.06 deg:
/// keys recorded at a limit and printed with 6 digits are at the limit).
pub const LIMIT_TOLERANCE_RAD: f64 = 1e-3;

/// A foot's CoP closer than this to its sole's edge leaves the foot about
/// to roll over that edge, m.
pub const ROLLING_EDGE_M: f64 = 0.005;

/// How long a foot's CoP may stay within [`ROLLING_EDGE_M`] of an edge, s:
/// two ALMotion command periods. A moment at the edge (a key's kink, a
/// passing jolt) tips a foot by a fraction of a degree before the CoP comes
/// back; held longer, the foot rotates about the edge.
pub const ROLLING_TIME_S: f64 = 0.04;

/// Which ZMP the CoP rules judge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ZmpModel {
    /// Summed over every link, with its own accelerations and its rate of
    /// change of angular momentum (the default).
    Multibody,
    /// The whole body as one point mass at its CoM, `x - z x'' / (z'' + g)`
    /// with 20 ms central differences, zero at the ends (stsc's first check;
    /// a comparison).
    PointMass,
}

impl ZmpModel {
    pub fn name(self) -> &'static str {
        match self {
            ZmpModel::Multibody => "multibody",
            ZmpModel::PointMass => "point-mass",
        }
    }
}
/// The clearance the planner keeps and the check requires by default, m:
/// the chair's front edge is measured to half a centimetre and a real NAO's
/// shells are not the model's to the millimetre (docs/algorithm.md, "The
/// check").
pub const DEFAULT_CLEARANCE_M: f64 = 0.015;

/// What to check and how strictly.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    /// Sampling period, s (ALMotion's DCM runs every 10 ms).
    pub step_s: f64,
    /// Seat height as measured, m; `None` to infer it from a seated first
    /// pose. A given height is judged at its lowest, less the chair's
    /// `height_tolerance_m` ([`Chair::lowest`]); an inferred one as it is.
    pub chair_height_m: Option<f64>,
    /// The chair's build, its height's tolerance and where NAO sits on it
    /// (its `height_m` is replaced by `chair_height_m` or the inferred
    /// height).
    pub chair: Chair,
    /// How close a robot shell may come to the chair (once off the seat, for
    /// the parts NAO sits on) or to the floor (anything but the soles), m.
    pub clearance_m: f64,
    /// Table 1's region boundaries, m in front of the ankles: (back, front).
    pub regions_m: (f64, f64),
    /// How far inside its support the CoP must stay, m: the feet's polygon
    /// once they carry everything, the support of seat and feet before.
    pub margin_m: f64,
    /// The hips count as resting on the seat up to this far above it, m.
    pub seat_tolerance_m: f64,
    /// NAOqi stiffness, 0..1: every motor's torque limit is its
    /// `effort_n_m` times this.
    pub stiffness: f64,
    /// Which ZMP the CoP rules judge.
    pub zmp_model: ZmpModel,
    /// Whether to compute the dynamics (default): without them the check is
    /// kinematic (limits, seat states, clearances, the point-mass ZMP
    /// estimate's CoP off the seat; no seated support, no torques, the
    /// report's exact ZMP is the estimate). The planner's search judges its
    /// worst case this way: it scores clearances only.
    pub dynamics: bool,
}

impl Default for CheckOptions {
    fn default() -> CheckOptions {
        CheckOptions {
            step_s: 0.01,
            chair_height_m: None,
            chair: Chair::new(ChairStyle::Stool, 0.0),
            clearance_m: DEFAULT_CLEARANCE_M,
            regions_m: (-0.02, 0.02),
            margin_m: 0.01,
            seat_tolerance_m: 0.002,
            stiffness: 1.0,
            zmp_model: ZmpModel::Multibody,
            dynamics: true,
        }
    }
}

/// The report of [`check`].
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct StabilityReport {
    pub verdict: Verdict,
    /// Why, in one line.
    pub reason: String,
    /// The seat height judged, m, and whether it was inferred.
    pub chair_height_m: Option<f64>,
    pub chair_inferred: bool,
    /// The given height's tolerance, m: the seat judged is this much below
    /// the height given (0 for an inferred height).
    pub chair_height_tolerance_m: f64,
    pub step_s: f64,
    pub duration_s: f64,
    pub margin_m: f64,
    pub regions_m: (f64, f64),
    /// The ZMP the CoP rules judged.
    pub zmp_model: ZmpModel,
    /// The stiffness the torque limits were scaled by.
    pub stiffness: f64,
    /// When the hips leave the seat (the geometric lift-off), s.
    pub seat_off_s: Option<f64>,
    /// When the seat stops carrying weight before that: the start of the
    /// stretch up to the lift-off over which the feet alone could hold the
    /// body (the ZMP over the feet with the needed normal force), s; `None`
    /// if they cannot when the hips lift. The feet's rules apply from the
    /// earlier of the two.
    pub seat_off_force_s: Option<f64>,
    /// When the hips come down on the seat, s.
    pub seat_on_s: Option<f64>,
    /// The smallest polygon margin while the hips are off the seat.
    pub min_margin_unseated_m: Option<f64>,
    pub min_margin_unseated_s: Option<f64>,
    /// The worst Table 1 region while the hips are off the seat.
    pub worst_region_unseated: Option<Region>,
    /// The smallest margin against the support of seat and feet while the
    /// seat carries weight.
    pub min_margin_seated_m: Option<f64>,
    pub min_margin_seated_s: Option<f64>,
    /// Where the CoP ends: below the CoM of the final pose, held still.
    pub final_region: Region,
    pub final_cop_x_m: f64,
    pub com_x_m: Extent,
    pub cop_x_m: Extent,
    /// The exact multibody ZMP's x, and the point-mass estimate's.
    pub zmp_x_m: Extent,
    pub zmp_point_mass_x_m: Extent,
    /// The largest difference between the two ZMPs' x, m, and when.
    pub zmp_difference_m: f64,
    pub zmp_difference_s: f64,
    pub head_floor_m: Extent,
    pub hip_floor_m: Extent,
    pub hip_seat_m: Option<Extent>,
    /// Every motor's smallest torque margin, in joint order.
    pub torques: Vec<TorqueMargin>,
    /// The chair the motion was checked on (with the seat height used), and
    /// the x of its front edge in the ground frame of the first pose, m (see
    /// [`CheckSample::chair_front_x_m`] for the others).
    pub chair: Option<Chair>,
    pub chair_front_edge_x_m: Option<f64>,
    /// The required clearance, m.
    pub clearance_m: f64,
    /// The closest any shell came to the chair over the whole motion: the
    /// parts NAO does not sit on always, the thighs only if they come back
    /// within the clearance after lifting off the seat by it.
    pub min_chair_clearance: Option<Closest>,
    /// The same, after seat-off only.
    pub min_chair_clearance_unseated: Option<Closest>,
    /// The closest a shell other than the soles came to the floor.
    pub min_floor_clearance: Option<Closest>,
    pub violations: Vec<Violation>,
    /// Every sample (left out of JSON unless asked for).
    #[serde(skip)]
    pub samples: Vec<CheckSample>,
}

/// The pose joints hold when a timeline does not drive them: the
/// description's `standinit` posture, 0 (rad) for joints it does not list.
pub fn rest_pose(robot: &Robot) -> Pose {
    let mut rest = Pose::zeros(robot);
    if let Some(p) = robot.posture("standinit") {
        rest.apply(p);
    }
    rest
}

/// The whole-body pose `timeline` plays at `time_s` (seconds), as [`check`]
/// evaluates it: every unmuted curve of one of the robot's joints, the
/// other joints at [`rest_pose`]. Curves of unknown joints are ignored.
pub fn pose_at(robot: &Robot, timeline: &Timeline, time_s: f64) -> Pose {
    let mut pose = rest_pose(robot);
    for c in timeline.curves.iter().filter(|c| !c.muted) {
        if let Some(i) = robot.joint_index(&c.joint) {
            pose.set(i, c.evaluate(time_s));
        }
    }
    pose
}
