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

mod polygon;
mod seat;
mod support;
mod trackers;

use nalgebra::{Point3, Vector3};
use serde::Serialize;

use crate::chair::{Chair, ChairStyle};
use crate::clearance::Placed;
use crate::number::format_mm;
use crate::pose::Pose;
use crate::robot::Robot;
use crate::robot::dynamics::{Dynamics, MAX_DIFFERENCE_STEP_S, Snapshot};
use crate::robot::kinematics::{Body, Frame, Kinematics, leg_links};
use crate::timeline::{CurveSampler, Timeline};
use polygon::{PolygonCache, x_extent};
pub use polygon::{signed_distance, support_polygon};
use seat::{SeatState, clearances, seat_states};
use support::{Feet, SeatContact};
use trackers::{DepthTracker, FallTracker, FootTracker, LimitTracker, RollingTracker, TorqueTracker, WorstTracker};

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

/// Table 1's regions, plus "outside the support polygon".
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Region {
    Middle,
    Back,
    Front,
    Outside,
}

impl Region {
    /// Table 1's region of a CoP at `x_m` in front of the ankles whose
    /// signed distance inside the support polygon is `margin_m` (negative:
    /// outside), with the Back/Middle and Middle/Front boundaries `regions_m`.
    pub fn of(x_m: f64, margin_m: f64, regions_m: (f64, f64)) -> Region {
        if margin_m < 0.0 {
            Region::Outside
        } else if x_m < regions_m.0 {
            Region::Back
        } else if x_m > regions_m.1 {
            Region::Front
        } else {
            Region::Middle
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Region::Middle => "Middle",
            Region::Back => "Back",
            Region::Front => "Front",
            Region::Outside => "outside the support polygon",
        }
    }
}

/// The outcome, best first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Upright, off the seat, CoP in the Middle region, nothing failed.
    Stands,
    /// The CoM is over the feet but NAO is not upright (the paper's halfway).
    Halfway,
    /// NAO ends on the seat.
    Seated,
    /// A rule failed.
    Infeasible,
}

impl Verdict {
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Stands => "stands",
            Verdict::Halfway => "halfway",
            Verdict::Seated => "seated",
            Verdict::Infeasible => "infeasible",
        }
    }
}

/// Which rule a violation breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    UnknownJoint,
    JointLimit,
    VelocityLimit,
    HipBelowSeat,
    FootOffFloor,
    /// While the seat carries weight, the CoP leaves the support of seat and
    /// feet (by less than the margin): NAO tips backwards or forwards off the
    /// seat.
    SeatedZmpOutside,
    CopOutsidePolygon,
    /// A foot's CoP held at its sole's edge: the foot would roll over it.
    FeetRolling,
    /// A motor needs more torque than its effort times the stiffness.
    TorqueLimit,
    /// A shell closer to the chair than the required clearance (or into it).
    ChairClearance,
    /// A shell other than a sole closer to the floor than the clearance.
    FloorClearance,
}

/// One broken rule: where it first broke and how badly it got.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Violation {
    pub rule: Rule,
    /// The joint, for joint rules.
    pub joint: Option<String>,
    /// When it first happened, s.
    pub first_s: f64,
    /// When it was worst, s.
    pub worst_s: f64,
    /// The worst value (rad, rad/s, m or N m, as the rule says).
    pub worst_value: f64,
    /// The limit it crossed (same unit).
    pub limit: f64,
    /// One line for humans.
    pub message: String,
}

/// One sample of the analysis, ground frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct CheckSample {
    pub time_s: f64,
    /// Whole-body CoM: x forward of the ankles, y left, z above the soles.
    pub com_m: [f64; 3],
    /// Head-arm-torso CoM (x, z).
    pub hat_com_m: [f64; 2],
    /// The CoP the rules judge, (x, y) on the floor: the centre of the
    /// contacts' normal forces (the feet's, and the seat's while it carries
    /// weight) for the report's ZMP model.
    pub cop_m: [f64; 2],
    /// The exact multibody ZMP, (x, y).
    pub zmp_m: [f64; 2],
    /// The single-point-mass ZMP estimate, (x, y) (a comparison).
    pub zmp_point_mass_m: [f64; 2],
    pub region: Region,
    /// Signed distance from the CoP to the feet's support polygon's edge,
    /// positive inside.
    pub margin_m: f64,
    /// While the seat carries weight: signed distance from the CoP to the
    /// edge of the support of seat and feet.
    pub seated_margin_m: Option<f64>,
    /// The support polygon's extent along x (back, front) at this sample,
    /// m from the ankles (for plots; NAO V5 with flat feet: -0.05, 0.11).
    pub support_x_m: [f64; 2],
    /// The hips rest on the seat (geometrically).
    pub seated: bool,
    /// The seat's share of the contacts' normal force, 0..1 (0 once the
    /// feet carry everything).
    pub seat_share: f64,
    /// Once the feet carry everything: the smallest distance from a loaded
    /// foot's CoP to its sole's edge (negative outside).
    pub foot_edge_m: Option<f64>,
    /// The largest motor torque as a fraction of its limit.
    pub torque_ratio: f64,
    /// Top of the head above the floor.
    pub head_floor_m: f64,
    /// How far the parts NAO sits on are above the seat: the seat shells'
    /// distance to it (negative: into it; without shells, the hip axis
    /// above its seated height); `None` without a chair.
    pub hip_seat_m: Option<f64>,
    /// Hip axis above the floor.
    pub hip_floor_m: f64,
    /// Smallest distance from a judged shell to the chair (see
    /// [`StabilityReport::min_chair_clearance`]), m; `None` without a chair
    /// or while every shell near it rests on it.
    pub chair_clearance_m: Option<f64>,
    /// Smallest height of a shell other than the soles above the floor, m.
    pub floor_clearance_m: f64,
    /// Where the chair's front edge is in this sample's ground frame, m
    /// (it moves against the feet while they slide under the seat).
    pub chair_front_x_m: Option<f64>,
}

/// The closest approach of a robot shell to the chair or the floor.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Closest {
    /// Distance, m (negative: into it).
    pub distance_m: f64,
    /// The shell, e.g. `LTibia (calf)`.
    pub shell: String,
    /// `seat board`, `box`, `front-left leg`, `backrest`, or `floor`.
    pub part: &'static str,
    pub time_s: f64,
}

/// Minimum and maximum of a quantity, and when they happened.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Extent {
    pub min: f64,
    pub min_s: f64,
    pub max: f64,
    pub max_s: f64,
}

/// One motor's largest torque over the motion against its limit.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TorqueMargin {
    pub joint: String,
    /// Another joint the same motor drives (NAO's two HipYawPitch joints
    /// are one motor: its torque is the sum of both).
    pub coupled: Option<String>,
    /// The torque of largest magnitude, N m (signed about the joint axis),
    /// and when.
    pub peak_n_m: f64,
    pub peak_s: f64,
    /// `effort_n_m` times the stiffness, N m.
    pub limit_n_m: f64,
    /// `limit - |peak|`, N m (negative beyond the limit).
    pub margin_n_m: f64,
    /// `|peak| / limit`.
    pub ratio: f64,
}

/// The seat a report judged, in words, its centimetres formatted by `cm`:
/// `10.50 cm (the lowest of 11.00 +/- 0.50 cm)`, `11.00 cm (inferred from
/// the first pose)`, `None` without a chair.
pub fn chair_words(report: &StabilityReport, cm: &dyn Fn(f64) -> String) -> Option<String> {
    let h = report.chair_height_m?;
    let tolerance = report.chair_height_tolerance_m;
    Some(if report.chair_inferred {
        format!("{} cm (inferred from the first pose)", cm(h * 100.0))
    } else if tolerance > 0.0 {
        format!("{} cm (the lowest of {} +/- {} cm)", cm(h * 100.0), cm((h + tolerance) * 100.0), cm(tolerance * 100.0))
    } else {
        format!("{} cm", cm(h * 100.0))
    })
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

/// What pass 1 keeps of a sample's dynamics.
#[derive(Debug, Clone, Copy)]
struct Dyn {
    /// The exact ZMP; `None` when the body needs no upward force.
    zmp: Option<[f64; 2]>,
    /// The seat and feet sharing (seated samples).
    seated: Option<Seated>,
}

/// A seated sample's share between seat and feet.
#[derive(Debug, Clone, Copy)]
struct Seated {
    load: Option<support::Load>,
    /// Its row of motor torques in the seated table.
    row: usize,
    /// Its seat contact points, `seat_points[points.0..points.1]`.
    points: (usize, usize),
}

/// Checks `timeline` on `robot`. Joints the timeline does not drive hold
/// the description's `standinit` posture (0 if it has none).
pub fn check(robot: &Robot, timeline: &Timeline, options: &CheckOptions) -> StabilityReport {
    let rest = rest_pose(robot);
    let samplers = || -> Vec<(usize, CurveSampler<'_>)> {
        timeline
            .curves
            .iter()
            .filter(|c| !c.muted)
            .filter_map(|c| robot.joint_index(&c.joint).map(|i| (i, CurveSampler::new(c))))
            .collect()
    };
    let step = if options.step_s > 0.0 && options.step_s.is_finite() { options.step_s } else { 0.01 };
    let mut violations = unknown_joints(robot, timeline);
    let times = sample_times(timeline.duration_s(), step);
    let duration = timeline.duration_s();
    let n = times.len();
    // Differences over h <= 5 ms around each sample; at the default 10 ms
    // step the poses at t + h are the next sample's at t - h.
    let h = step / (2.0 * (step / (2.0 * MAX_DIFFERENCE_STEP_S)).ceil().max(1.0));
    // Without the dynamics: no motors to judge.
    let motors = if options.dynamics { Motors::of(robot, options.stiffness) } else { Motors { list: Vec::new() } };
    let head = HeadPoint::of(robot);
    let masses = MassSums::of(robot);

    // Pass 1: the kinematics of every sample, and every shell placed in
    // the ground frame.
    let mut tracker = LimitTracker::default();
    let mut pose = rest.clone();
    let mut curves = samplers();
    let mut sequence = Kinematics::for_sequence(robot);
    let mut snapshots: Vec<Snapshot> = Vec::with_capacity(if options.dynamics { n } else { 1 });
    let mut bodies: Vec<Kin> = Vec::with_capacity(n);
    let mut placed: Vec<Placed> = Vec::with_capacity(n * robot.shells.len());
    for &t in &times {
        for (i, sampler) in &mut curves {
            let s = sampler.sample(t);
            pose.set(*i, s.value);
            tracker.joint(&robot.joints[*i], t, s.value, s.slope_per_s);
        }
        // (Kept for the dynamics; without them one buffer does.)
        if options.dynamics || snapshots.is_empty() {
            snapshots.push(Snapshot::new(robot));
        }
        let snap = snapshots.last_mut().expect("just pushed");
        snap.compute(robot, &pose, &mut sequence);
        bodies.push(Kin::of(robot, snap, head, &masses));
        placed
            .extend(robot.shells.iter().map(|shell| crate::clearance::place(&shell.shape, &snap.frames()[shell.link])));
    }
    // Keys themselves, where the sampling may fall between.
    for curve in timeline.curves.iter().filter(|c| !c.muted) {
        if let Some(joint) = robot.joint(&curve.joint) {
            for key in &curve.keys {
                tracker.joint(joint, key.time_s, key.value, 0.0);
            }
        }
    }
    violations.extend(tracker.violations);

    let straight_hip = Body::new(robot, &Pose::zeros(robot)).hip_m(robot).z;
    let clearance = robot.seat.hip_above_seat_m;
    let shells = robot.shells.len();
    let shells_at = |k: usize| &placed[k * shells..(k + 1) * shells];
    let first_hip = bodies.first().map_or(straight_hip, |b| b.hip.z);
    // A given height is judged at the lowest its tolerance allows
    // ([`Chair::lowest`]); an inferred one is where the pose sits, exactly.
    let tolerance = options.chair_height_m.map_or(0.0, |_| options.chair.height_tolerance_m);
    let (chair, inferred) = match options.chair_height_m {
        Some(h) => (Some(h - tolerance), false),
        // A first pose with the hips well below standing height is seated,
        // on a seat where its shells rest (or its hips' clearance below).
        None if first_hip < 0.75 * straight_hip => {
            let front = bodies[0].hip.x + options.chair.hip_behind_edge_m;
            let resting = crate::clearance::resting_seat_height_m(robot, shells_at(0), &options.chair, front);
            (Some(resting.unwrap_or(first_hip - clearance)), true)
        }
        None => (None, false),
    };
    // The hips' height on the seat with level thighs.
    let seat_hip = chair.map(|h| h + clearance);
    // The chair at the height judged, exactly (`lowest` of an exact chair
    // only keeps its board no thicker than the seat is high).
    let placed_chair = chair.map(|h| Chair { height_tolerance_m: 0.0, ..options.chair.with_height(h) }.lowest());
    // The chair stands still in the world, not in the ground frame of the
    // feet: where it is in each sample's frame, and whether the hips rest
    // on it, follow from [`seat_states`].
    let front_edge_x = seat_hip.zip(placed_chair).map(|(s, c)| {
        c.front_edge_x_m(
            bodies.len(),
            |k| bodies[k].hip.x,
            |k, front| {
                crate::chair::sitting_gap_m(
                    crate::clearance::seat_gap(robot, shells_at(k), &c.seat(front)),
                    bodies[k].hip.z - s,
                )
            },
        )
    });
    let seat = seat_states(robot, &bodies, &placed, placed_chair.zip(front_edge_x), seat_hip, options.seat_tolerance_m);
    let seated: Vec<bool> = seat.iter().map(|s| s.seated).collect();

    // Pass 2: the dynamics of every sample, from the poses `h` before and
    // after it. While the hips rest on the seat and slide along it they
    // hold still in the world and the feet slide: accelerations are taken
    // against the hips; otherwise against the feet.
    let mut curves = samplers();
    let mut before = Snapshot::new(robot);
    let mut after = Snapshot::new(robot);
    let mut after_s: Option<f64> = None;
    let mut dynamics = Dynamics::new(robot);
    let mut contacts = Vec::with_capacity(8);
    let mut seat_contact = SeatContact::default();
    let mut seat_points: Vec<[f64; 2]> = Vec::new();
    let mut joint_torques = vec![0.0; robot.joints.len()];
    let mut standing_torques = Vec::with_capacity(n * motors.len());
    let mut seated_torques = Vec::new();
    let mut dyns: Vec<Dyn> = Vec::with_capacity(n);
    let hip_of = |s: &Snapshot| {
        let c = &robot.chain;
        0.5 * (s.frames()[robot.joints[c.l_hip].child].p + s.frames()[robot.joints[c.r_hip].child].p)
    };
    for (k, &t) in times.iter().enumerate().filter(|_| options.dynamics) {
        let continues = after_s.is_some_and(|a| (a - (t - h)).abs() < 1e-9);
        if continues {
            std::mem::swap(&mut before, &mut after);
        } else {
            evaluate(robot, &mut curves, t - h, &mut pose, &mut sequence, &mut before);
        }
        evaluate(robot, &mut curves, t + h, &mut pose, &mut sequence, &mut after);
        after_s = Some(t + h);
        let at = &snapshots[k];
        let body = &bodies[k];
        let origins =
            if seat[k].hips_still { [hip_of(&before), body.hip.coords, hip_of(&after)] } else { [Vector3::zeros(); 3] };
        dynamics.compute([&before, at, &after], origins, h);
        let feet = Feet::new(robot, body.left_sole, body.right_sole);
        support::standing(&dynamics.total, &feet, &mut contacts);
        dynamics.joint_torques(robot, at, &contacts, &mut joint_torques);
        motors.push(&joint_torques, &mut standing_torques);
        let mut seated_load = None;
        if let (Some(height), true) = (chair, seated[k]) {
            support::seat_contact(robot, at, height, &mut seat_contact);
            let load = support::seated(&dynamics.total, &feet, &seat_contact, options.chair.friction, &mut contacts);
            dynamics.joint_torques(robot, at, &contacts, &mut joint_torques);
            let row = seated_torques.len() / motors.len().max(1);
            motors.push(&joint_torques, &mut seated_torques);
            let start = seat_points.len();
            seat_points.extend(seat_contact.points.iter().map(|p| p.1));
            seated_load = Some(Seated { load, row, points: (start, seat_points.len()) });
        }
        dyns.push(Dyn { zmp: dynamics.zmp_m(), seated: seated_load });
    }
    drop(snapshots);

    let m = motors.len();
    let point_mass = point_mass_zmp(&bodies, step);
    if !options.dynamics {
        dyns.extend(point_mass.iter().map(|&z| Dyn { zmp: Some(z), seated: None }));
    }
    let judged_zmp = |k: usize| match options.zmp_model {
        ZmpModel::Multibody => dyns[k].zmp,
        ZmpModel::PointMass => Some(point_mass[k]),
    };

    // Seat-off by force: before a lift-off, the stretch over which the feet
    // alone could hold the body (the floor pushing up, the ZMP inside their
    // polygon by the margin the check holds standing to) is judged as
    // standing.
    let mut polygons = PolygonCache::default();
    let zmp_margin: Vec<f64> = bodies
        .iter()
        .enumerate()
        .map(|(k, b)| {
            judged_zmp(k)
                .map_or(f64::NEG_INFINITY, |z| signed_distance(polygons.feet(robot, &b.left_sole, &b.right_sole), z))
        })
        .collect();
    let mut unloaded = vec![false; n];
    for j in 1..n {
        if seated[j - 1] && !seated[j] {
            let mut i = j;
            while i > 0 && seated[i - 1] && zmp_margin[i - 1] >= options.margin_m {
                unloaded[i - 1] = true;
                i -= 1;
            }
        }
    }
    let first_lift = (1..n).find(|&j| seated[j - 1] && !seated[j]);
    let seat_off_force_s = first_lift.and_then(|j| {
        let start = (0..j).rev().take_while(|&i| unloaded[i]).last()?;
        Some(times[start])
    });
    let standing_judged = |k: usize| !seated[k] || unloaded[k];

    // Pass 3: what the contacts carry, the CoP and its margins.
    let mut samples = Vec::with_capacity(n);
    let mut feet = FootTracker::default();
    let mut seat_depth = DepthTracker::default();
    let mut falls = FallTracker::default();
    let mut rolling = RollingTracker::default();
    for (k, (&t, body)) in times.iter().zip(&bodies).enumerate() {
        let com = body.com;
        let d = &dyns[k];
        let standing = standing_judged(k);
        let support_feet = Feet::new(robot, body.left_sole, body.right_sole);
        let zmp = judged_zmp(k);
        let (cop, seat_share, seated_margin) = match (standing, d.seated) {
            (false, Some(s)) => {
                let cop = match options.zmp_model {
                    ZmpModel::Multibody => s.load.map(|l| l.cop_m),
                    ZmpModel::PointMass => zmp,
                };
                let points = &seat_points[s.points.0..s.points.1];
                let hull = polygons.seated(robot, &body.left_sole, &body.right_sole, points);
                let cop = cop.unwrap_or([com.x, com.y]);
                (cop, s.load.map_or(1.0, |l| l.seat_share), Some(signed_distance(hull, cop)))
            }
            _ => (zmp.unwrap_or([com.x, com.y]), 0.0, None),
        };
        if standing && zmp.is_none() {
            falls.sample(t);
        }
        let polygon = polygons.feet(robot, &body.left_sole, &body.right_sole);
        let support_x = x_extent(polygon);
        // Standing, the CoP is the judged ZMP, whose margin is known.
        let margin = if standing && zmp.is_some() { zmp_margin[k] } else { signed_distance(polygon, cop) };
        let region = Region::of(cop[0], margin, options.regions_m);
        let foot_edge = standing.then(|| {
            let (shares, cops) = support::feet_cops(&support_feet, cop);
            (0..2)
                .filter(|&side| shares[side] > 0.05)
                .map(|side| {
                    let (d, edge) = support::sole_edge_distance(robot, &support_feet, side, cops[side]);
                    (d, side, edge)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
        });
        rolling.sample(t, foot_edge.flatten(), step);
        let row = match (standing, d.seated) {
            (false, Some(s)) => &seated_torques[s.row * m..(s.row + 1) * m],
            _ => &standing_torques[k * m..(k + 1) * m],
        };
        let torque_ratio = motors.ratios(row).fold(0.0, f64::max);
        let hip = body.hip;
        let SeatState { front_x, gap, .. } = seat[k];
        if let Some(g) = gap {
            seat_depth.sample(t, -g);
        }
        feet.sample(robot, &body.left_sole, &body.right_sole, t);
        samples.push(CheckSample {
            time_s: t,
            com_m: [com.x, com.y, com.z],
            hat_com_m: [body.hat.x, body.hat.z],
            cop_m: cop,
            zmp_m: d.zmp.unwrap_or([com.x, com.y]),
            zmp_point_mass_m: point_mass[k],
            region,
            margin_m: margin,
            seated_margin_m: seated_margin,
            support_x_m: support_x,
            seated: seated[k],
            seat_share,
            foot_edge_m: foot_edge.flatten().map(|e| e.0),
            torque_ratio,
            head_floor_m: body.head.z,
            hip_seat_m: gap,
            hip_floor_m: hip.z,
            chair_clearance_m: None,
            floor_clearance_m: f64::INFINITY,
            chair_front_x_m: front_x,
        });
    }
    let near = clearances(robot, &placed, &mut samples, placed_chair.as_ref(), options.clearance_m);
    violations.extend(near.violations);
    violations.extend(seat_depth.violation(options.seat_tolerance_m));
    violations.extend(feet.violation());
    violations.extend(falls.violation());

    // The CoP against the support of seat and feet while the seat carries
    // weight, against the feet's polygon once they carry everything.
    let judged: Vec<bool> = (0..n).map(standing_judged).collect();
    let mut min_margin: Option<(f64, f64)> = None;
    let mut min_seated: Option<(f64, f64)> = None;
    let mut worst_region = None;
    let mut outside = WorstTracker::default();
    let mut seated_outside = WorstTracker::default();
    for (k, (s, &standing)) in samples.iter().zip(&judged).enumerate() {
        // Reported: the hips off the seat. Judged: from the earlier seat-off
        // (over the stretch before the lift-off the margin holds by the
        // force seat-off's definition).
        if !s.seated {
            if min_margin.is_none_or(|(m, _)| s.margin_m < m) {
                min_margin = Some((s.margin_m, s.time_s));
            }
            worst_region = worst_region.max(Some(s.region));
        }
        if standing {
            // (A sample the floor cannot hold is `foot-off-floor`'s.)
            if s.margin_m < options.margin_m && judged_zmp(k).is_some() {
                outside.sample(s.time_s, s.margin_m);
            }
        } else if let Some(margin) = s.seated_margin_m {
            if min_seated.is_none_or(|(m, _)| margin < m) {
                min_seated = Some((margin, s.time_s));
            }
            if margin < options.margin_m {
                seated_outside.sample(s.time_s, margin);
            }
        }
    }
    let at = |t: f64| samples.iter().find(|s| s.time_s == t).expect("the violation's sample exists");
    if let Some((first_s, worst_s, worst)) = outside.worst() {
        let way = if at(first_s).cop_m[0] < 0.0 { "backwards" } else { "forwards" };
        let worst_x = format_mm(at(worst_s).cop_m[0]);
        // A motion that starts with the hips above the seat it claims to
        // sit on: say so, it explains the rest.
        let start = match (&samples[0].hip_seat_m, options.chair_height_m) {
            (Some(gap), Some(_)) if first_s == 0.0 && *gap > options.seat_tolerance_m => {
                format!(" (the first pose holds the hips {:.1} mm above the seat)", gap * 1000.0)
            }
            _ => String::new(),
        };
        let from = if at(first_s).seated { "with the seat unloaded" } else { "with the hips off the seat" };
        violations.push(Violation {
            rule: Rule::CopOutsidePolygon,
            joint: None,
            first_s,
            worst_s,
            worst_value: worst,
            limit: options.margin_m,
            message: format!(
                "{from} from {first_s:.2} s{start} the CoP gets {} (at {worst_s:.2} s, {worst_x} mm from the ankles): NAO would tip {way}",
                describe_margin(worst, options.margin_m, "the support polygon"),
            ),
        });
    }
    if let Some((first_s, worst_s, worst)) = seated_outside.worst() {
        let s = at(worst_s);
        let points = dyns[samples.iter().position(|x| x.time_s == worst_s).unwrap_or(0)]
            .seated
            .map(|d| &seat_points[d.points.0..d.points.1])
            .unwrap_or(&[]);
        let seat_x = points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let way = if s.cop_m[0] < seat_x.min(0.0) + options.margin_m {
            "backwards off the seat"
        } else if s.cop_m[0] > s.support_x_m[1] - options.margin_m {
            "forwards off the seat"
        } else {
            "sideways off the seat"
        };
        violations.push(Violation {
            rule: Rule::SeatedZmpOutside,
            joint: None,
            first_s,
            worst_s,
            worst_value: worst,
            limit: options.margin_m,
            message: format!(
                "while seated, from {first_s:.2} s the CoP gets {} (at {worst_s:.2} s, {} mm from the ankles): NAO would tip {way}",
                describe_margin(worst, options.margin_m, "the support of seat and feet"),
                format_mm(s.cop_m[0]),
            ),
        });
    }
    violations.extend(rolling.violation());

    // Motor torques with the contacts each sample was judged with.
    let mut torque_trackers: Vec<TorqueTracker> = vec![TorqueTracker::default(); m];
    for (k, (&t, &standing)) in times.iter().zip(&judged).enumerate() {
        let row = match (standing, dyns[k].seated) {
            (false, Some(s)) => &seated_torques[s.row * m..(s.row + 1) * m],
            _ => &standing_torques[k * m..(k + 1) * m],
        };
        for ((tracker, motor), &tau) in torque_trackers.iter_mut().zip(&motors.list).zip(row) {
            tracker.sample(t, tau, motor.limit_n_m);
        }
    }
    let mut torques = Vec::with_capacity(m);
    for (tracker, motor) in torque_trackers.iter().zip(&motors.list) {
        let name = &robot.joints[motor.joint].name;
        let (peak, peak_s) = tracker.peak;
        torques.push(TorqueMargin {
            joint: name.clone(),
            coupled: motor.coupled.map(|j| robot.joints[j].name.clone()),
            peak_n_m: peak,
            peak_s,
            limit_n_m: motor.limit_n_m,
            margin_n_m: motor.limit_n_m - peak.abs(),
            ratio: if motor.limit_n_m > 0.0 { peak.abs() / motor.limit_n_m } else { f64::INFINITY },
        });
        if let Some((first_s, worst_s, worst)) = tracker.over {
            let effort = robot.joints[motor.joint].effort_n_m;
            let stiffness = if options.stiffness < 1.0 {
                format!(
                    " (effort {} N m at stiffness {})",
                    crate::number::format_fixed(effort, 2),
                    crate::number::format_g(options.stiffness, 3)
                )
            } else {
                String::new()
            };
            violations.push(Violation {
                rule: Rule::TorqueLimit,
                joint: Some(name.clone()),
                first_s,
                worst_s,
                worst_value: worst,
                limit: motor.limit_n_m,
                message: format!(
                    "`{name}` needs {} N m at {worst_s:.2} s (from {first_s:.2} s), beyond its {} N m{stiffness}",
                    crate::number::format_fixed(worst.abs(), 2),
                    crate::number::format_fixed(motor.limit_n_m, 2),
                ),
            });
        }
    }
    violations.sort_by(|a, b| a.first_s.total_cmp(&b.first_s).then(a.rule.cmp(&b.rule)));

    let seat_off_s = samples.windows(2).find(|w| w[0].seated && !w[1].seated).map(|w| w[1].time_s);
    let seat_on_s = samples.windows(2).find(|w| !w[0].seated && w[1].seated).map(|w| w[1].time_s);
    let last = *samples.last().expect("at least one sample");
    // Where the CoP ends: the final pose held still, its CoP right below the
    // CoM (the last sample's ZMP still has the last key's deceleration).
    let final_cop = [last.com_m[0], last.com_m[1]];
    let final_margin = {
        let b = bodies.last().expect("at least one sample");
        signed_distance(polygons.feet(robot, &b.left_sole, &b.right_sole), final_cop)
    };
    let final_region = Region::of(final_cop[0], final_margin, options.regions_m);
    let upright = last.hip_floor_m >= 0.8 * straight_hip;
    let (verdict, reason) = if let Some(v) = violations.first() {
        (Verdict::Infeasible, v.message.clone())
    } else if last.seated {
        if final_margin >= options.margin_m {
            (Verdict::Halfway, "the CoM ends over the feet with the hips still on the seat".to_string())
        } else {
            (Verdict::Seated, "the motion ends with the hips on the seat".to_string())
        }
    } else if upright && final_region == Region::Middle {
        let off = seat_off_s.map_or(String::new(), |t| format!(", seat-off at {t:.2} s"));
        (Verdict::Stands, format!("upright with the CoP in the Middle region ({} mm){off}", format_mm(final_cop[0])))
    } else if upright {
        (
            Verdict::Halfway,
            format!("upright, but the CoP ends in the {} region ({} mm)", final_region.name(), format_mm(final_cop[0])),
        )
    } else {
        (
            Verdict::Halfway,
            format!(
                "off the seat with the CoM over the feet, hips {:.0} mm high: not upright",
                last.hip_floor_m * 1000.0
            ),
        )
    };
    let extent = |f: &dyn Fn(&CheckSample) -> f64| extent_of(&samples, f);
    let (zmp_difference_m, zmp_difference_s) = samples
        .iter()
        .map(|s| ((s.zmp_m[0] - s.zmp_point_mass_m[0]).abs(), s.time_s))
        .fold((0.0, 0.0), |best, d| if d.0 > best.0 { d } else { best });
    StabilityReport {
        verdict,
        reason,
        chair_height_m: chair,
        chair_inferred: inferred,
        chair_height_tolerance_m: tolerance,
        step_s: step,
        duration_s: duration,
        margin_m: options.margin_m,
        regions_m: options.regions_m,
        zmp_model: options.zmp_model,
        stiffness: options.stiffness,
        seat_off_s,
        seat_off_force_s,
        seat_on_s,
        min_margin_unseated_m: min_margin.map(|m| m.0),
        min_margin_unseated_s: min_margin.map(|m| m.1),
        worst_region_unseated: worst_region,
        min_margin_seated_m: min_seated.map(|m| m.0),
        min_margin_seated_s: min_seated.map(|m| m.1),
        final_region,
        final_cop_x_m: final_cop[0],
        com_x_m: extent(&|s| s.com_m[0]),
        cop_x_m: extent(&|s| s.cop_m[0]),
        zmp_x_m: extent(&|s| s.zmp_m[0]),
        zmp_point_mass_x_m: extent(&|s| s.zmp_point_mass_m[0]),
        zmp_difference_m,
        zmp_difference_s,
        head_floor_m: extent(&|s| s.head_floor_m),
        hip_floor_m: extent(&|s| s.hip_floor_m),
        hip_seat_m: chair.map(|_| extent(&|s| s.hip_seat_m.unwrap_or(0.0))),
        torques,
        chair: placed_chair,
        chair_front_edge_x_m: front_edge_x,
        clearance_m: options.clearance_m,
        min_chair_clearance: near.chair,
        min_chair_clearance_unseated: near.chair_unseated,
        min_floor_clearance: near.floor,
        violations,
        samples,
    }
}

/// Sets the curves' joints of `pose` to their values at `t`, then computes
/// its snapshot.
fn evaluate(
    robot: &Robot,
    curves: &mut [(usize, CurveSampler<'_>)],
    t: f64,
    pose: &mut Pose,
    kin: &mut Kinematics,
    snap: &mut Snapshot,
) {
    for (i, sampler) in curves.iter_mut() {
        pose.set(*i, sampler.sample(t).value);
    }
    snap.compute(robot, pose, kin);
}

/// The single-point-mass ZMP estimate of every sample: `x - z x'' / (z'' +
/// g)` (and the same in y), the CoM's second derivatives by central
/// differences over ALMotion's 20 ms command period, zero at the ends (the
/// robot holding before the first key and after the last).
fn point_mass_zmp(bodies: &[Kin], step: f64) -> Vec<[f64; 2]> {
    let span = ((ALMOTION_PERIOD_S / step).round() as usize).max(1);
    let h2 = (span as f64 * step).powi(2);
    (0..bodies.len())
        .map(|k| {
            let com = bodies[k].com;
            let (ax, ay, az) = if k >= span && k + span < bodies.len() {
                let (p, q) = (bodies[k - span].com, bodies[k + span].com);
                ((p.x - 2.0 * com.x + q.x) / h2, (p.y - 2.0 * com.y + q.y) / h2, (p.z - 2.0 * com.z + q.z) / h2)
            } else {
                (0.0, 0.0, 0.0)
            };
            let denom = (az + GRAVITY_M_S2).max(0.1 * GRAVITY_M_S2);
            [com.x - com.z * ax / denom, com.y - com.z * ay / denom]
        })
        .collect()
}

/// The motors: which joints' torques they give, and their limits.
struct Motors {
    list: Vec<Motor>,
}

#[derive(Debug, Clone, Copy)]
struct Motor {
    joint: usize,
    /// A second joint the same motor drives (its torque adds up).
    coupled: Option<usize>,
    limit_n_m: f64,
}

impl Motors {
    /// Every joint that carries mass has a motor, except RHipYawPitch: on
    /// NAO both HipYawPitch joints are one motor (nao-model.md §4.2), which
    /// gives the sum of the two joints' torques (they turn together).
    fn of(robot: &Robot, stiffness: f64) -> Motors {
        let mut mass = vec![0.0; robot.links.len()];
        for (i, l) in robot.links.iter().enumerate() {
            mass[i] = l.mass_kg;
        }
        let mut beyond = vec![0.0; robot.joints.len()];
        for &j in robot.fk_order.iter().rev() {
            let joint = &robot.joints[j];
            beyond[j] = mass[joint.child];
            mass[joint.parent] += mass[joint.child];
        }
        let (l_hyp, r_hyp) = (robot.chain.l_hip_yaw_pitch, robot.chain.r_hip_yaw_pitch);
        let list = (0..robot.joints.len())
            .filter(|&j| beyond[j] > 0.0 && j != r_hyp)
            .map(|j| Motor {
                joint: j,
                coupled: (j == l_hyp).then_some(r_hyp),
                limit_n_m: robot.joints[j].effort_n_m * stiffness,
            })
            .collect();
        Motors { list }
    }

    fn len(&self) -> usize {
        self.list.len()
    }

    /// Appends each motor's torque, given every joint's.
    fn push(&self, joint_torques: &[f64], out: &mut Vec<f64>) {
        out.extend(self.list.iter().map(|m| joint_torques[m.joint] + m.coupled.map_or(0.0, |c| joint_torques[c])));
    }

    /// Each motor's |torque| / limit for a row [`Motors::push`] wrote.
    fn ratios<'a>(&'a self, row: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        self.list.iter().zip(row).map(|(m, t)| if m.limit_n_m > 0.0 { t.abs() / m.limit_n_m } else { f64::INFINITY })
    }
}

/// Per link what [`Kin::of`] sums: masses and which links are legs.
struct MassSums {
    leg: Vec<bool>,
    mass_kg: f64,
    hat_mass_kg: f64,
}

impl MassSums {
    fn of(robot: &Robot) -> MassSums {
        let leg = leg_links(robot);
        let mass_kg = robot.links.iter().map(|l| l.mass_kg).sum();
        let hat_mass_kg = robot.links.iter().zip(&leg).filter(|(_, l)| !**l).map(|(k, _)| k.mass_kg).sum();
        MassSums { leg, mass_kg, hat_mass_kg }
    }
}

/// What the check needs of one sample's kinematics, ground frame.
#[derive(Debug, Clone, Copy)]
struct Kin {
    com: Point3<f64>,
    hat: Point3<f64>,
    hip: Point3<f64>,
    head: Point3<f64>,
    left_sole: Frame,
    right_sole: Frame,
}

/// Where the head top is: a fixed frame, or a link's origin.
#[derive(Debug, Clone, Copy)]
enum HeadPoint {
    Frame(usize),
    Link(usize),
}

impl HeadPoint {
    fn of(robot: &Robot) -> HeadPoint {
        match robot.frames.iter().position(|f| f.name == "head_top") {
            Some(i) => HeadPoint::Frame(i),
            None => HeadPoint::Link(robot.link_index("Head").unwrap_or(robot.root)),
        }
    }
}

impl Kin {
    fn of(robot: &Robot, s: &Snapshot, head: HeadPoint, masses: &MassSums) -> Kin {
        let sole = |i: usize| {
            let f = &robot.frames[i];
            let link = s.frames()[f.link];
            Frame { r: link.r, p: link.point(&f.origin_m) }
        };
        let head = match head {
            HeadPoint::Frame(i) => {
                let f = &robot.frames[i];
                s.frames()[f.link].point(&f.origin_m)
            }
            HeadPoint::Link(i) => s.frames()[i].p,
        };
        let (mut all, mut hat) = (Vector3::zeros(), Vector3::zeros());
        for (i, link) in robot.links.iter().enumerate().filter(|(_, l)| l.mass_kg > 0.0) {
            let m = link.mass_kg * s.com_m[i];
            all += m;
            if !masses.leg[i] {
                hat += m;
            }
        }
        let com = if masses.mass_kg > 0.0 { all / masses.mass_kg } else { s.frames()[robot.root].p };
        let hat = if masses.hat_mass_kg > 0.0 { hat / masses.hat_mass_kg } else { com };
        let c = &robot.chain;
        let hip = 0.5 * (s.frames()[robot.joints[c.l_hip].child].p + s.frames()[robot.joints[c.r_hip].child].p);
        Kin {
            com: Point3::from(com),
            hat: Point3::from(hat),
            hip: Point3::from(hip),
            head: Point3::from(head),
            left_sole: sole(robot.left_sole),
            right_sole: sole(robot.right_sole),
        }
    }
}

/// Joints the timeline drives that the robot does not have.
fn unknown_joints(robot: &Robot, timeline: &Timeline) -> Vec<Violation> {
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
fn sample_times(duration: f64, step: f64) -> Vec<f64> {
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

fn describe_margin(margin: f64, required: f64, support: &str) -> String {
    if margin < 0.0 {
        format!("{:.1} mm outside {support}", -margin * 1000.0)
    } else {
        format!("only {:.1} mm inside {support} ({:.0} mm required)", margin * 1000.0, required * 1000.0)
    }
}

fn extent_of(samples: &[CheckSample], f: impl Fn(&CheckSample) -> f64) -> Extent {
    let mut e = Extent { min: f64::INFINITY, min_s: 0.0, max: f64::NEG_INFINITY, max_s: 0.0 };
    for s in samples {
        let v = f(s);
        if v < e.min {
            e.min = v;
            e.min_s = s.time_s;
        }
        if v > e.max {
            e.max = v;
            e.max_s = s.time_s;
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::polygon::convex_hull;
    use super::*;
    use crate::timeline::{Curve, CurveUnit, Handle, Interpolation, Key};

    fn hold(joint: &str, value: f64, until: f64) -> Curve {
        let key = |t: f64| Key {
            time_s: t,
            value,
            left: Handle::flat(Interpolation::Bezier, -t / 3.0),
            right: Handle::flat(Interpolation::Bezier, 0.0),
        };
        Curve { joint: joint.into(), unit: CurveUnit::Radian, muted: false, keys: vec![key(0.04), key(until)] }
    }

    #[test]
    fn support_polygon_of_flat_feet_matches_the_model() {
        // nao-model.md section 2: x in [-50, +110] mm, y in [-100, +100] mm.
        let nao = Robot::nao_v5();
        let body = Body::new(&nao, &Pose::zeros(&nao));
        let poly = support_polygon(&nao, &body);
        let xs: Vec<f64> = poly.iter().map(|p| p[0]).collect();
        let ys: Vec<f64> = poly.iter().map(|p| p[1]).collect();
        let min = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!((min(&xs) + 0.050).abs() < 1e-9 && (max(&xs) - 0.110).abs() < 1e-9, "{xs:?}");
        assert!((min(&ys) + 0.100).abs() < 1e-9 && (max(&ys) - 0.100).abs() < 1e-9, "{ys:?}");
        assert!((signed_distance(&poly, [0.0, 0.0]) - 0.050).abs() < 1e-9, "50 mm to the heel edge");
        assert!((signed_distance(&poly, [-0.06, 0.0]) + 0.010).abs() < 1e-9, "10 mm behind the heels");
    }

    #[test]
    fn the_hull_holds_every_point_and_turns_left() {
        // Deterministic pseudo-random point sets.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [3usize, 4, 8, 20] {
            for _ in 0..50 {
                let points: Vec<[f64; 2]> = (0..n).map(|_| [next(), next()]).collect();
                let hull = convex_hull(points.clone());
                assert!(hull.len() >= 3 && hull.len() <= n);
                for w in 0..hull.len() {
                    let (a, b, c) = (hull[w], hull[(w + 1) % hull.len()], hull[(w + 2) % hull.len()]);
                    let turn = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                    assert!(turn > 0.0, "the hull turns left at every corner");
                }
                for p in &points {
                    assert!(signed_distance(&hull, *p) >= -1e-12, "{p:?} outside the hull of its own set");
                }
            }
        }
    }

    #[test]
    fn every_samples_zmp_is_the_dynamics_of_the_poses_around_it() {
        // Standing, the head nodding, an arm swinging and the knees bending:
        // each sample's exact ZMP must be what the dynamics give from the
        // poses 5 ms before and after it, computed afresh (a shortcut that
        // carried one sample's angular velocity into the next once doubled
        // every link's spin term).
        let nao = Robot::nao_v5();
        let swing = |joint: &str, values: &[f64]| {
            let mut c = hold(joint, values[0], 0.2 * (values.len() - 1) as f64 + 0.04);
            c.keys = values
                .iter()
                .enumerate()
                .map(|(i, &value)| Key {
                    time_s: 0.04 + 0.2 * i as f64,
                    value,
                    left: Handle::flat(Interpolation::Bezier, -0.2 / 3.0),
                    right: Handle::flat(Interpolation::Bezier, 0.2 / 3.0),
                })
                .collect();
            c
        };
        let timeline = Timeline {
            fps: 25,
            start_frame: 0,
            curves: vec![
                swing("HeadPitch", &[0.0, 0.4, -0.4, 0.4, 0.0]),
                swing("LShoulderPitch", &[1.4, 0.2, 1.4, 0.2, 1.4]),
                swing("LKneePitch", &[0.0, 0.5, 0.2, 0.5, 0.0]),
                swing("RKneePitch", &[0.0, 0.5, 0.2, 0.5, 0.0]),
                swing("LAnklePitch", &[0.0, -0.25, -0.1, -0.25, 0.0]),
                swing("RAnklePitch", &[0.0, -0.25, -0.1, -0.25, 0.0]),
            ],
        };
        let report = check(&nao, &timeline, &CheckOptions::default());
        let h = MAX_DIFFERENCE_STEP_S;
        let snap = |t: f64| Snapshot::of(&nao, &pose_at(&nao, &timeline, t));
        let mut dynamics = Dynamics::new(&nao);
        let mut spin = 0.0f64;
        for s in &report.samples {
            let (before, at, after) = (snap(s.time_s - h), snap(s.time_s), snap(s.time_s + h));
            dynamics.compute([&before, &at, &after], [Vector3::zeros(); 3], h);
            let [x, y] = dynamics.zmp_m().expect("the floor pushes up");
            assert!(
                (s.zmp_m[0] - x).abs() < 1e-9 && (s.zmp_m[1] - y).abs() < 1e-9,
                "at {:.2} s the check's ZMP {:?} against ({x}, {y})",
                s.time_s,
                s.zmp_m
            );
            spin = spin.max(dynamics.spin_rate_n_m.y.abs() / dynamics.total.force_n.z);
        }
        assert!(spin > 1e-4, "the spin terms move the ZMP by {spin} m: the test would not see them");
    }

    #[test]
    fn zmp_of_a_body_at_rest_is_its_com() {
        let nao = Robot::nao_v5();
        let timeline = Timeline {
            fps: 25,
            start_frame: 0,
            curves: vec![hold("LKneePitch", 0.3, 1.0), hold("RKneePitch", 0.3, 1.0)],
        };
        let report = check(&nao, &timeline, &CheckOptions::default());
        assert!(report.samples.len() > 90);
        for s in &report.samples {
            assert!((s.cop_m[0] - s.com_m[0]).abs() < 1e-12 && (s.cop_m[1] - s.com_m[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn samples_carry_the_polygon_extent_and_pose_at_replays_them() {
        let nao = Robot::nao_v5();
        let mut knee = hold("LKneePitch", 0.1, 1.0);
        knee.keys[1].value = 0.6;
        let timeline = Timeline { fps: 25, start_frame: 0, curves: vec![knee, hold("RKneePitch", 0.1, 1.0)] };
        let report = check(&nao, &timeline, &CheckOptions::default());
        let s = report.samples[50];
        // The extent is that of the hull of both soles, wherever FK puts them.
        let body = Body::new(&nao, &pose_at(&nao, &timeline, s.time_s));
        let poly = support_polygon(&nao, &body);
        // (The check computes its frames in the ground frame directly: the
        // same numbers to rounding.)
        let [lo, hi] = x_extent(&poly);
        assert!((s.support_x_m[0] - lo).abs() < 1e-12 && (s.support_x_m[1] - hi).abs() < 1e-12);
        assert!(s.support_x_m[0] < s.support_x_m[1]);
        assert!((body.com_m.x - s.com_m[0]).abs() < 1e-15 && (body.com_m.z - s.com_m[2]).abs() < 1e-15);
        assert_eq!(pose_at(&nao, &timeline, 0.0), pose_at(&nao, &timeline, 0.04), "holds before the first key");
        let flat = Body::new(&nao, &Pose::zeros(&nao));
        let [lo, hi] = x_extent(&support_polygon(&nao, &flat));
        assert!((lo + 0.05).abs() < 1e-9 && (hi - 0.11).abs() < 1e-9, "{lo} {hi}");
        assert_eq!(x_extent(&[]), [0.0, 0.0]);
    }

    #[test]
    fn upright_standing_is_judged_by_its_final_region() {
        // Straight legs, the rest in StandInit; the ankles tilt the body.
        let nao = Robot::nao_v5();
        let standing = |ankle: f64| Timeline {
            fps: 25,
            start_frame: 0,
            curves: ["LKneePitch", "RKneePitch", "LHipPitch", "RHipPitch", "LAnklePitch", "RAnklePitch"]
                .iter()
                .map(|j| hold(j, if j.contains("Ankle") { ankle } else { 0.0 }, 1.0))
                .collect(),
        };
        let upright = check(&nao, &standing(0.0), &CheckOptions::default());
        assert_eq!(upright.chair_height_m, None, "a standing start has no chair");
        let x = upright.final_cop_x_m;
        assert!(x.abs() < 0.02, "straight legs put the CoM in the Middle region, got {x}");
        assert_eq!(upright.verdict, Verdict::Stands, "{}", upright.reason);
        let leaning = check(&nao, &standing(-0.15), &CheckOptions::default());
        assert!(leaning.final_cop_x_m > 0.02, "leaning forward 8.6 deg: {}", leaning.final_cop_x_m);
        assert_eq!(leaning.final_region, Region::Front);
        assert_eq!(leaning.verdict, Verdict::Halfway, "{}", leaning.reason);
        assert!(leaning.reason.contains("Front"));
        // Leaning so far that the CoP leaves the polygon is a fall.
        let falling = check(&nao, &standing(-0.55), &CheckOptions::default());
        assert_eq!(falling.verdict, Verdict::Infeasible, "{}", falling.reason);
        assert!(falling.reason.contains("tip forwards"), "{}", falling.reason);
    }

    #[test]
    fn one_bent_knee_lifts_a_foot() {
        let nao = Robot::nao_v5();
        let legs = |knee_l: f64, knee_r: f64| Timeline {
            fps: 25,
            start_frame: 0,
            curves: vec![hold("LKneePitch", knee_l, 1.0), hold("RKneePitch", knee_r, 1.0)],
        };
        let level = check(&nao, &legs(0.3, 0.3), &CheckOptions::default());
        assert!(level.violations.iter().all(|v| v.rule != Rule::FootOffFloor), "{:?}", level.violations);
        let lifted = check(&nao, &legs(0.0, 0.6), &CheckOptions::default());
        let v = lifted.violations.iter().find(|v| v.rule == Rule::FootOffFloor).expect("a foot is off the floor");
        assert!(v.worst_value > 0.005, "{v:?}");
        assert_eq!(lifted.verdict, Verdict::Infeasible);
    }

    #[test]
    fn limits_and_speeds_are_violations() {
        let nao = Robot::nao_v5();
        let mut fast = hold("LKneePitch", 0.2, 1.0);
        fast.keys[1].value = 2.5; // beyond 121 deg, and 2.3 rad in 0.96 s is fine speed-wise
        let mut whip = hold("HeadYaw", 0.0, 0.2);
        whip.keys[1].value = 1.9; // 1.9 rad in 0.16 s: faster than 8.27 rad/s
        let timeline = Timeline { fps: 25, start_frame: 0, curves: vec![fast, whip, hold("Tail", 0.0, 1.0)] };
        let report = check(&nao, &timeline, &CheckOptions::default());
        let rules: Vec<Rule> = report.violations.iter().map(|v| v.rule).collect();
        assert!(
            rules.contains(&Rule::JointLimit)
                && rules.contains(&Rule::VelocityLimit)
                && rules.contains(&Rule::UnknownJoint),
            "{rules:?}"
        );
        assert_eq!(report.verdict, Verdict::Infeasible);
        let knee = report.violations.iter().find(|v| v.rule == Rule::JointLimit).unwrap();
        assert_eq!(knee.joint.as_deref(), Some("LKneePitch"));
        assert!((knee.worst_value - 2.5).abs() < 1e-9 && (knee.limit - 2.11255).abs() < 1e-6);
    }
}
