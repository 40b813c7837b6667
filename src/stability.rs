//! Stability analysis of any timeline on the whole-body robot model
//! (section III of the paper, Table 1; algorithm.md §4 "Stability").
//!
//! Every `step_s` (10 ms, ALMotion's DCM rate, by default) the timeline is
//! evaluated as ALMotion plays it, and forward kinematics of the whole body
//! gives, in the ground frame (feet flat, x forward of the ankle axes):
//!
//! * the whole-body CoM and the head-arm-torso CoM;
//! * a CoP estimate: the ZMP of the CoM motion,
//!   `x_zmp = x - z x'' / (z'' + g)` (and the same in y), the derivatives
//!   by central differences;
//! * its Table 1 region, Back (< -2 cm), Middle, Front (> 2 cm), or outside
//!   the support polygon (the convex hull of both soles), and the signed
//!   distance to the polygon's edge;
//! * whether the hips rest on the seat: the hip axis at most `seat_tolerance`
//!   above the height it has when NAO sits (seat + clearance);
//! * the paper's three distances: head-floor, hip-seat, hip-floor.
//!
//! While the hips are on the seat the seat carries weight and the feet's
//! CoP is not judged. Whenever they are off it, the CoP must stay inside the
//! support polygon with `margin_m` to spare; a CoP outside means the robot
//! tips (backwards onto the seat, or forwards). Joint and speed limits, hips
//! driven below the seat (the seat would lift the feet) and one foot leaving
//! the floor are violations too. The verdict: `stands`, `halfway` (CoM over
//! the feet, not upright), `seated`, or `infeasible` (which rule failed,
//! when, by how much).

use serde::Serialize;

use crate::chair::{Chair, ChairStyle};
use crate::clearance::Placed;
use crate::pose::Pose;
use crate::robot::Robot;
use nalgebra::Point3;

use crate::number::format_mm;
use crate::robot::kinematics::{Body, Frame, Kinematics};
use crate::timeline::Timeline;

/// Standard gravity, m/s^2.
pub const GRAVITY_M_S2: f64 = 9.80665;

/// ALMotion's command period on NAO V5, s (nao-model.md §10): the CoM's
/// accelerations are differentiated over it.
pub const ALMOTION_PERIOD_S: f64 = 0.02;

/// A joint value counts as beyond its limit only past this, rad (0.06 deg:
/// keys recorded at a limit and printed with 6 digits are at the limit).
pub const LIMIT_TOLERANCE_RAD: f64 = 1e-3;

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
    /// Seat height, m; `None` to infer it from a seated first pose.
    pub chair_height_m: Option<f64>,
    /// The chair's build and where NAO sits on it (its `height_m` is
    /// replaced by `chair_height_m` or the inferred height).
    pub chair: Chair,
    /// How close a robot shell may come to the chair (once off the seat, for
    /// the parts NAO sits on) or to the floor (anything but the soles), m.
    pub clearance_m: f64,
    /// Table 1's region boundaries, m in front of the ankles: (back, front).
    pub regions_m: (f64, f64),
    /// How far inside the support polygon the CoP must stay when the hips
    /// are off the seat, m.
    pub margin_m: f64,
    /// The hips count as resting on the seat up to this far above it, m.
    pub seat_tolerance_m: f64,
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
        }
    }
}

/// Table 1's regions, plus "outside the support polygon".
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Region {
    Middle,
    Back,
    Front,
    Outside,
}

impl Region {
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    UnknownJoint,
    JointLimit,
    VelocityLimit,
    HipBelowSeat,
    FootOffFloor,
    CopOutsidePolygon,
    /// A shell closer to the chair than the required clearance (or into it).
    ChairClearance,
    /// A shell other than a sole closer to the floor than the clearance.
    FloorClearance,
}

/// One broken rule: where it first broke and how badly it got.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    pub rule: Rule,
    /// The joint, for joint rules.
    pub joint: Option<String>,
    /// When it first happened, s.
    pub first_s: f64,
    /// When it was worst, s.
    pub worst_s: f64,
    /// The worst value (rad, rad/s or m, as the rule says).
    pub worst_value: f64,
    /// The limit it crossed (same unit).
    pub limit: f64,
    /// One line for humans.
    pub message: String,
}

/// One sample of the analysis, ground frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CheckSample {
    pub time_s: f64,
    /// Whole-body CoM: x forward of the ankles, y left, z above the soles.
    pub com_m: [f64; 3],
    /// Head-arm-torso CoM (x, z).
    pub hat_com_m: [f64; 2],
    /// CoP estimate (ZMP of the CoM motion), (x, y) on the floor.
    pub cop_m: [f64; 2],
    pub region: Region,
    /// Signed distance from the CoP to the support polygon's edge, positive
    /// inside.
    pub margin_m: f64,
    /// The support polygon's extent along x (back, front) at this sample,
    /// m from the ankles (for plots; NAO V5 with flat feet: -0.05, 0.11).
    pub support_x_m: [f64; 2],
    pub seated: bool,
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
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Extent {
    pub min: f64,
    pub min_s: f64,
    pub max: f64,
    pub max_s: f64,
}

/// The report of [`check`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityReport {
    pub verdict: Verdict,
    /// Why, in one line.
    pub reason: String,
    /// The seat height used, m, and whether it was inferred.
    pub chair_height_m: Option<f64>,
    pub chair_inferred: bool,
    pub step_s: f64,
    pub duration_s: f64,
    pub margin_m: f64,
    pub regions_m: (f64, f64),
    /// When the hips leave the seat, s.
    pub seat_off_s: Option<f64>,
    /// When the hips come down on the seat, s.
    pub seat_on_s: Option<f64>,
    /// The smallest polygon margin while the hips are off the seat.
    pub min_margin_unseated_m: Option<f64>,
    pub min_margin_unseated_s: Option<f64>,
    /// The worst Table 1 region while the hips are off the seat.
    pub worst_region_unseated: Option<Region>,
    pub final_region: Region,
    pub final_cop_x_m: f64,
    pub com_x_m: Extent,
    pub cop_x_m: Extent,
    pub head_floor_m: Extent,
    pub hip_floor_m: Extent,
    pub hip_seat_m: Option<Extent>,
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

/// Checks `timeline` on `robot`. Joints the timeline does not drive hold
/// the description's `standinit` posture (0 if it has none).
pub fn check(robot: &Robot, timeline: &Timeline, options: &CheckOptions) -> StabilityReport {
    let rest = rest_pose(robot);
    let mut curves: Vec<(usize, crate::timeline::CurveSampler<'_>)> = timeline
        .curves
        .iter()
        .filter(|c| !c.muted)
        .filter_map(|c| robot.joint_index(&c.joint).map(|i| (i, crate::timeline::CurveSampler::new(c))))
        .collect();
    let step = if options.step_s > 0.0 && options.step_s.is_finite() { options.step_s } else { 0.01 };
    let mut violations = unknown_joints(robot, timeline);
    let times = sample_times(timeline.duration_s(), step);
    let duration = timeline.duration_s();

    // Kinematics of every sample: what balance needs, in the ground frame.
    let mut kin = Kinematics::new(robot);
    let mut tracker = LimitTracker::default();
    let mut pose = rest.clone();
    let mut bodies: Vec<Kin> = Vec::with_capacity(times.len());
    // Every shell of every sample, placed in the ground frame.
    let mut placed: Vec<Placed> = Vec::with_capacity(times.len() * robot.shells.len());
    let head = HeadPoint::of(robot);
    for &t in &times {
        for (i, sampler) in &mut curves {
            let s = sampler.sample(t);
            pose.set(*i, s.value);
            tracker.joint(&robot.joints[*i], t, s.value, s.slope_per_s);
        }
        kin.update(robot, &pose);
        bodies.push(Kin::of(robot, &kin, head));
        placed.extend(crate::clearance::placed_shells(robot, &kin));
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
    let (chair, inferred) = match options.chair_height_m {
        Some(h) => (Some(h), false),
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
    let placed_chair = chair.map(|h| options.chair.with_height(h));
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
    let span = ((ALMOTION_PERIOD_S / step).round() as usize).max(1);
    let mut samples = Vec::with_capacity(times.len());
    let mut feet = FootTracker::default();
    let mut seat_depth = DepthTracker::default();
    // The polygon only changes when the feet move against each other.
    let mut polygon_cache: Option<(Frame, Frame, Vec<[f64; 2]>)> = None;
    for (k, (&t, body)) in times.iter().zip(&bodies).enumerate() {
        let com = body.com;
        // Second derivatives by central differences over ALMotion's 20 ms
        // command period (a key's kink reaches the motors spread over at
        // least one period), zero at the ends: the robot holds before the
        // first key and after the last.
        let (ax, ay, az) = if k >= span && k + span < bodies.len() {
            let (p, q) = (bodies[k - span].com, bodies[k + span].com);
            let h2 = (span as f64 * step).powi(2);
            ((p.x - 2.0 * com.x + q.x) / h2, (p.y - 2.0 * com.y + q.y) / h2, (p.z - 2.0 * com.z + q.z) / h2)
        } else {
            (0.0, 0.0, 0.0)
        };
        let denom = (az + GRAVITY_M_S2).max(0.1 * GRAVITY_M_S2);
        let cop = [com.x - com.z * ax / denom, com.y - com.z * ay / denom];
        let polygon = match &polygon_cache {
            Some((l, r, hull)) if same_frame(l, &body.left_sole) && same_frame(r, &body.right_sole) => hull,
            _ => {
                let hull = hull_of_soles(robot, &body.left_sole, &body.right_sole);
                &polygon_cache.insert((body.left_sole, body.right_sole, hull)).2
            }
        };
        let margin = signed_distance(polygon, cop);
        let region = if margin < 0.0 {
            Region::Outside
        } else if cop[0] < options.regions_m.0 {
            Region::Back
        } else if cop[0] > options.regions_m.1 {
            Region::Front
        } else {
            Region::Middle
        };
        let hip = body.hip;
        let SeatState { front_x, gap, seated } = seat[k];
        if let Some(g) = gap {
            seat_depth.sample(t, -g);
        }
        feet.sample(robot, &body.left_sole, &body.right_sole, t);
        samples.push(CheckSample {
            time_s: t,
            com_m: [com.x, com.y, com.z],
            hat_com_m: [body.hat.x, body.hat.z],
            cop_m: cop,
            region,
            margin_m: margin,
            support_x_m: x_extent(polygon),
            seated,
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

    // The CoP while the hips are off the seat.
    let mut min_margin: Option<(f64, f64)> = None;
    let mut worst_region = None;
    let mut outside: Option<Violation> = None;
    for s in samples.iter().filter(|s| !s.seated) {
        if min_margin.is_none_or(|(m, _)| s.margin_m < m) {
            min_margin = Some((s.margin_m, s.time_s));
        }
        worst_region = worst_region.max(Some(s.region));
        if s.margin_m < options.margin_m {
            let v = outside.get_or_insert_with(|| Violation {
                rule: Rule::CopOutsidePolygon,
                joint: None,
                first_s: s.time_s,
                worst_s: s.time_s,
                worst_value: s.margin_m,
                limit: options.margin_m,
                message: String::new(),
            });
            if s.margin_m < v.worst_value {
                v.worst_value = s.margin_m;
                v.worst_s = s.time_s;
            }
        }
    }
    if let Some(mut v) = outside {
        let first = samples.iter().find(|s| s.time_s == v.first_s).expect("the violation's sample exists");
        let way = if first.cop_m[0] < 0.0 { "backwards" } else { "forwards" };
        let worst_x = format_mm(samples.iter().find(|s| s.time_s == v.worst_s).map_or(0.0, |s| s.cop_m[0]));
        // A motion that starts with the hips above the seat it claims to
        // sit on: say so, it explains the rest.
        let start = match (&samples[0].hip_seat_m, options.chair_height_m) {
            (Some(gap), Some(_)) if v.first_s == 0.0 && *gap > options.seat_tolerance_m => {
                format!(" (the first pose holds the hips {:.1} mm above the seat)", gap * 1000.0)
            }
            _ => String::new(),
        };
        v.message = format!(
            "with the hips off the seat from {:.2} s{start} the CoP gets {} (at {:.2} s, {worst_x} mm from the ankles): NAO would tip {way}",
            v.first_s,
            describe_margin(v.worst_value, options.margin_m),
            v.worst_s,
        );
        violations.push(v);
    }
    violations.sort_by(|a, b| a.first_s.total_cmp(&b.first_s).then(a.rule.cmp(&b.rule)));

    let seat_off_s = samples.windows(2).find(|w| w[0].seated && !w[1].seated).map(|w| w[1].time_s);
    let seat_on_s = samples.windows(2).find(|w| !w[0].seated && w[1].seated).map(|w| w[1].time_s);
    let last = *samples.last().expect("at least one sample");
    let upright = last.hip_floor_m >= 0.8 * straight_hip;
    let (verdict, reason) = if let Some(v) = violations.first() {
        (Verdict::Infeasible, v.message.clone())
    } else if last.seated {
        if last.margin_m >= options.margin_m {
            (Verdict::Halfway, "the CoM ends over the feet with the hips still on the seat".to_string())
        } else {
            (Verdict::Seated, "the motion ends with the hips on the seat".to_string())
        }
    } else if upright && last.region == Region::Middle {
        let off = seat_off_s.map_or(String::new(), |t| format!(", seat-off at {t:.2} s"));
        (Verdict::Stands, format!("upright with the CoP in the Middle region ({} mm){off}", format_mm(last.cop_m[0])))
    } else if upright {
        (
            Verdict::Halfway,
            format!("upright, but the CoP ends in the {} region ({} mm)", last.region.name(), format_mm(last.cop_m[0])),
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
    StabilityReport {
        verdict,
        reason,
        chair_height_m: chair,
        chair_inferred: inferred,
        step_s: step,
        duration_s: duration,
        margin_m: options.margin_m,
        regions_m: options.regions_m,
        seat_off_s,
        seat_on_s,
        min_margin_unseated_m: min_margin.map(|m| m.0),
        min_margin_unseated_s: min_margin.map(|m| m.1),
        worst_region_unseated: worst_region,
        final_region: last.region,
        final_cop_x_m: last.cop_m[0],
        com_x_m: extent(&|s| s.com_m[0]),
        cop_x_m: extent(&|s| s.cop_m[0]),
        head_floor_m: extent(&|s| s.head_floor_m),
        hip_floor_m: extent(&|s| s.hip_floor_m),
        hip_seat_m: chair.map(|_| extent(&|s| s.hip_seat_m.unwrap_or(0.0))),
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

/// What [`clearances`] found.
struct Clearances {
    chair: Option<Closest>,
    chair_unseated: Option<Closest>,
    floor: Option<Closest>,
    violations: Vec<Violation>,
}

/// The shells' distances to the chair and the floor at every sample
/// (`placed` holds every shell of every sample in order): fills in each
/// sample's clearances and returns the closest approaches and the
/// violations of `required_m`.
///
/// Judged against the chair: the soles and the body parts at every sample;
/// the parts NAO sits on (role `seat`) only while the hips are off the seat,
/// once they have risen `required_m` clear of it (a thigh leaving the seat
/// starts at 0 mm), and only when they come back closer than that. Judged
/// against the floor: every shell but the soles.
fn clearances(
    robot: &Robot,
    placed: &[Placed],
    samples: &mut [CheckSample],
    chair: Option<&Chair>,
    required_m: f64,
) -> Clearances {
    use crate::robot::ShellRole;
    let n = robot.shells.len();
    let mut lifted = vec![false; n];
    let mut out = Clearances { chair: None, chair_unseated: None, floor: None, violations: Vec::new() };
    let mut chair_rule = ClosenessTracker::default();
    let mut floor_rule = ClosenessTracker::default();
    if n == 0 {
        return out;
    }
    // Whether the hips rest on the seat at or after each sample: the parts
    // NAO sits on coming down onto the seat to sit there (a seat-on) are the
    // motion's aim, not a contact.
    let mut sits_later = vec![false; samples.len()];
    let mut later = false;
    for (k, s) in samples.iter().enumerate().rev() {
        later |= s.seated;
        sits_later[k] = later;
    }
    for ((s, shells), sits_later) in samples.iter_mut().zip(placed.chunks_exact(n)).zip(sits_later) {
        if s.seated {
            lifted.fill(false);
        }
        let parts = chair.zip(s.chair_front_x_m).map(|(c, x)| c.parts(x));
        let parts = parts.as_deref();
        let mut nearest_chair: Option<(f64, usize, &'static str)> = None;
        let mut nearest_floor: Option<(f64, usize)> = None;
        for (j, (shell, p)) in robot.shells.iter().zip(shells).enumerate() {
            if shell.role != ShellRole::Sole {
                let d = p.above_floor();
                if nearest_floor.is_none_or(|(b, _)| d < b) {
                    nearest_floor = Some((d, j));
                }
            }
            let Some(parts) = parts else { continue };
            if shell.role == ShellRole::Seat && sits_later {
                continue;
            }
            // A thigh still leaving the seat is judged once it is clear.
            let leaving = shell.role == ShellRole::Seat && !lifted[j];
            let (center, radius) = p.bounding_sphere();
            let mut own: Option<(f64, &'static str)> = None;
            for part in parts {
                // The bounding sphere's distance is a lower bound: skip the
                // exact distance when it cannot be the nearest.
                let bound =
                    crate::clearance::point_to_box(&center, &part.center_m.into(), &part.half_m.into()) - radius;
                let beaten = own.is_some_and(|(b, _)| bound >= b)
                    || (!leaving && nearest_chair.is_some_and(|(b, _, _)| bound >= b));
                if beaten {
                    continue;
                }
                let d = p.distance_to(part);
                if own.is_none_or(|(b, _)| d < b) {
                    own = Some((d, part.name));
                }
            }
            let Some((d, part)) = own else { continue };
            if shell.role == ShellRole::Seat {
                // A thigh that has left the seat counts once it comes back
                // closer than the clearance; on its way up it does not.
                if leaving {
                    lifted[j] = d >= required_m;
                    continue;
                }
                if d >= required_m {
                    continue;
                }
            }
            if nearest_chair.is_none_or(|(b, _, _)| d < b) {
                nearest_chair = Some((d, j, part));
            }
        }
        let closest = |d: f64, j: usize, part: &'static str| Closest {
            distance_m: d,
            shell: robot.shells[j].name.clone(),
            part,
            time_s: s.time_s,
        };
        if let Some((d, j)) = nearest_floor {
            s.floor_clearance_m = d;
            if out.floor.as_ref().is_none_or(|c| d < c.distance_m) {
                out.floor = Some(closest(d, j, "floor"));
            }
            floor_rule.sample(d, required_m, j, "floor", s.time_s);
        }
        if let Some((d, j, part)) = nearest_chair {
            s.chair_clearance_m = Some(d);
            if out.chair.as_ref().is_none_or(|c| d < c.distance_m) {
                out.chair = Some(closest(d, j, part));
            }
            if !s.seated && out.chair_unseated.as_ref().is_none_or(|c| d < c.distance_m) {
                out.chair_unseated = Some(closest(d, j, part));
            }
            chair_rule.sample(d, required_m, j, part, s.time_s);
        }
    }
    out.violations.extend(chair_rule.violation(robot, Rule::ChairClearance, required_m));
    out.violations.extend(floor_rule.violation(robot, Rule::FloorClearance, required_m));
    out
}

/// How much the parts NAO sits on may rise from one sample to the next
/// while the hips still slide on the seat, m.
const SLIDE_GAP_M: f64 = 2e-5;

/// Where the chair is in one sample's ground frame and how NAO rests on it.
#[derive(Debug, Clone, Copy)]
struct SeatState {
    /// The seat's front edge, m (`None` without a chair).
    front_x: Option<f64>,
    /// How far the parts NAO sits on are above the seat, m.
    gap: Option<f64>,
    /// Whether the hips rest on the seat (gap within the tolerance).
    seated: bool,
}

/// The seat state of every sample.
///
/// The ground frame is the feet's, and either the feet or the hips may
/// slide while NAO sits, so the chair's place in that frame follows the
/// motion. While the hips rest on the seat, a motion that moves them
/// against the feet along the seat (horizontally, within a slope of 1 in 4)
/// slides the feet (feet pulled back under the seat: the seat carries the
/// hips); one that raises or lowers them against the feet does so with the
/// feet planted (the ankles turning the body forward lifts the hips off the
/// seat). Whichever would drive the parts NAO sits on into the seat gives
/// way to the other. The chair itself is placed where the hips first rest
/// (`front_edge`, world = the first sample's frame). Without seat shells
/// the hips' height above `seat_hip_z` is the gap.
fn seat_states(
    robot: &Robot,
    bodies: &[Kin],
    placed: &[Placed],
    chair: Option<(Chair, f64)>,
    seat_hip_z: Option<f64>,
    tolerance: f64,
) -> Vec<SeatState> {
    let n = robot.shells.len();
    let mut out = Vec::with_capacity(bodies.len());
    let Some(((chair, front_world), seat_hip_z)) = chair.zip(seat_hip_z) else {
        out.resize(bodies.len(), SeatState { front_x: None, gap: None, seated: false });
        return out;
    };
    // The gap of sample k with the ground frame `offset` ahead in the world.
    let gap_at = |k: usize, offset: f64| {
        let seat = chair.seat(front_world - offset);
        crate::clearance::seat_gap(robot, &placed[k * n..(k + 1) * n], &seat).unwrap_or(bodies[k].hip.z - seat_hip_z)
    };
    let mut offset = 0.0;
    let mut seated = false;
    let mut previous_gap = f64::INFINITY;
    for (k, b) in bodies.iter().enumerate() {
        let feet_still = offset;
        let hips_still = match k {
            0 => offset,
            _ => bodies[k - 1].hip.x + offset - b.hip.x,
        };
        // Held by the seat, the hips slide along it: their height against
        // the feet stays (within a slope of 1 in 4) and so does the gap.
        let held = seated && k > 0 && {
            let (dx, dz) = (b.hip.x - bodies[k - 1].hip.x, b.hip.z - bodies[k - 1].hip.z);
            dz.abs() <= 0.25 * dx.abs() && gap_at(k, hips_still) <= previous_gap + SLIDE_GAP_M
        };
        let (first, second) = if held { (hips_still, feet_still) } else { (feet_still, hips_still) };
        let mut gap = gap_at(k, first);
        offset = first;
        if gap < -tolerance && first != second {
            let other = gap_at(k, second);
            if other > gap {
                gap = other;
                offset = second;
            }
        }
        seated = gap <= tolerance;
        previous_gap = gap;
        out.push(SeatState { front_x: Some(front_world - offset), gap: Some(gap), seated });
    }
    out
}

/// The first and the worst time a distance fell below its requirement.
#[derive(Default)]
struct ClosenessTracker {
    first_s: Option<f64>,
    /// (distance, shell, part, time)
    worst: Option<(f64, usize, &'static str, f64)>,
}

impl ClosenessTracker {
    fn sample(&mut self, d: f64, required: f64, shell: usize, part: &'static str, t: f64) {
        if d < required {
            self.first_s.get_or_insert(t);
            if self.worst.is_none_or(|w| d < w.0) {
                self.worst = Some((d, shell, part, t));
            }
        }
    }

    fn violation(&self, robot: &Robot, rule: Rule, required: f64) -> Option<Violation> {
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
    fn of(robot: &Robot, k: &Kinematics, head: HeadPoint) -> Kin {
        let sole = |i: usize| {
            let f = &robot.frames[i];
            let link = k.link_in_ground(f.link);
            Frame { r: link.r, p: link.point(&f.origin_m) }
        };
        let head = match head {
            HeadPoint::Frame(i) => k.frame_origin(robot, i),
            HeadPoint::Link(i) => k.point_in_ground(i, &nalgebra::Vector3::zeros()),
        };
        let (com, hat) = k.com_and_hat(robot);
        Kin { com, hat, hip: k.hip(robot), head, left_sole: sole(robot.left_sole), right_sole: sole(robot.right_sole) }
    }
}

fn same_frame(a: &Frame, b: &Frame) -> bool {
    (a.p - b.p).amax() < 1e-12 && (a.r - b.r).amax() < 1e-12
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

fn describe_margin(margin: f64, required: f64) -> String {
    if margin < 0.0 {
        format!("{:.1} mm outside the support polygon", -margin * 1000.0)
    } else {
        format!("only {:.1} mm inside the support polygon ({:.0} mm required)", margin * 1000.0, required * 1000.0)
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

/// The smallest and largest x of a polygon's corners (0, 0 when it has none).
fn x_extent(polygon: &[[f64; 2]]) -> [f64; 2] {
    if polygon.is_empty() {
        return [0.0, 0.0];
    }
    polygon.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], p| [lo.min(p[0]), hi.max(p[0])])
}

/// The convex hull of both soles on the floor, counter-clockwise (x, y).
pub fn support_polygon(robot: &Robot, body: &Body) -> Vec<[f64; 2]> {
    let sole = |i: usize| {
        let f = &robot.frames[i];
        let iso = body.links[f.link] * nalgebra::Translation3::from(f.origin_m);
        Frame { r: iso.rotation.to_rotation_matrix().into_inner(), p: iso.translation.vector }
    };
    hull_of_soles(robot, &sole(robot.left_sole), &sole(robot.right_sole))
}

/// The convex hull of the two soles placed at the given frames.
fn hull_of_soles(robot: &Robot, left: &Frame, right: &Frame) -> Vec<[f64; 2]> {
    let s = robot.sole;
    let mut corners = Vec::with_capacity(8);
    for (frame, outer_sign) in [(left, 1.0), (right, -1.0)] {
        for (x, y) in [(s.front_m, s.outer_m), (s.front_m, -s.inner_m), (-s.back_m, -s.inner_m), (-s.back_m, s.outer_m)]
        {
            let p = frame.point(&nalgebra::Vector3::new(x, outer_sign * y, 0.0));
            corners.push([p.x, p.y]);
        }
    }
    convex_hull(corners)
}

/// Counter-clockwise convex hull (gift wrapping: the 8 sole corners make
/// this cheaper than sorting).
fn convex_hull(points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    if points.len() < 3 {
        return points;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let dist2 = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    // Start at the lowest-x (then lowest-y) point: always on the hull.
    let start = (0..points.len())
        .min_by(|&i, &j| points[i][0].total_cmp(&points[j][0]).then(points[i][1].total_cmp(&points[j][1])))
        .expect("points");
    let mut hull = Vec::with_capacity(points.len());
    let mut current = start;
    loop {
        hull.push(points[current]);
        let mut next = if current == 0 { 1 } else { 0 };
        for i in 0..points.len() {
            if i == current {
                continue;
            }
            let turn = cross(points[current], points[next], points[i]);
            // Keep the most clockwise candidate; on a line, the farthest.
            if turn < 0.0 || (turn == 0.0 && dist2(points[current], points[i]) > dist2(points[current], points[next])) {
                next = i;
            }
        }
        current = next;
        if current == start || hull.len() > points.len() {
            break;
        }
    }
    hull
}

/// Signed distance from `p` to the edge of a counter-clockwise convex
/// polygon: positive inside, negative outside, metres.
pub fn signed_distance(polygon: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = polygon.len();
    if n < 3 {
        return f64::NEG_INFINITY;
    }
    let mut inside = true;
    let mut nearest = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = (ex * ex + ey * ey).sqrt();
        // Distance to the edge's line (positive on the inner side) ...
        let side = (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len;
        if side < 0.0 {
            inside = false;
        }
        // ... and to the segment itself.
        let u = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (len * len)).clamp(0.0, 1.0);
        let (dx, dy) = (p[0] - (a[0] + u * ex), p[1] - (a[1] + u * ey));
        let d = (dx * dx + dy * dy).sqrt();
        nearest = nearest.min(d);
    }
    if inside { nearest } else { -nearest }
}

/// First and worst joint-limit and speed violations per joint.
#[derive(Default)]
struct LimitTracker {
    violations: Vec<Violation>,
}

impl LimitTracker {
    #[inline]
    fn joint(&mut self, joint: &crate::robot::Joint, t: f64, value: f64, slope: f64) {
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
struct FootTracker {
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

    fn sample(&mut self, robot: &Robot, left: &Frame, right: &Frame, t: f64) {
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

    fn violation(&self) -> Option<Violation> {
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
struct DepthTracker {
    first_s: Option<f64>,
    worst: (f64, f64),
}

impl DepthTracker {
    fn sample(&mut self, t: f64, depth: f64) {
        if depth > 0.0 && depth > self.worst.0 {
            self.worst = (depth, t);
        }
        if depth > 0.0 {
            self.first_s.get_or_insert(t);
        }
    }

    fn violation(&self, tolerance: f64) -> Option<Violation> {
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

#[cfg(test)]
mod tests {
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
        assert_eq!(s.support_x_m, x_extent(&poly));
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
