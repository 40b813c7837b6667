//! The check's report: Table 1's regions, the verdict, the rules and their
//! violations, and every sample's numbers.

use serde::Serialize;

use super::StabilityReport;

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

/// The smallest and largest of `f` over `samples`, and when.
pub(super) fn extent_of(samples: &[CheckSample], f: impl Fn(&CheckSample) -> f64) -> Extent {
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
