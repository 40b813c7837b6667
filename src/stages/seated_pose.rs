//! Stage 1: the seated pose a chair height implies.
//!
//! The paper varies the knee with the chair height, shank vertical ("90
//! degree is 10.0 cm", section V): the hip axis sits `hip_above_seat_m` above
//! the seat, the knee axis `knee_height_m` above the floor, so the thigh
//! slopes by `asin((seat + clearance - knee height) / thigh)` and
//!
//! ```text
//! knee = 90 deg - asin((h + c - k) / D_thigh)
//! ```
//!
//! Eq. (3), `hip_new = hip_ref + (knee_ref - knee)`, then keeps the torso at
//! the reference attitude while the knee changes (the paper: hip -75.5 deg at
//! knee 90 deg; NAO V5: torso upright), clamped to the hip limit. The ankle is
//! 0 (shank vertical). The head, arms and leg rolls take the description's
//! seated posture. A user's pose file overrides any of these joints.
//!
//! A robot with collision shells rests them on the seat: where the thighs
//! slope down towards the knees (chairs above about 10.4 cm for NAO) they
//! lie on the seat's front edge, and the hips sit a few millimetres higher
//! than `hip_above_seat_m` (solved so that the thigh shells touch the seat,
//! [`crate::clearance::pose_seat_gap`]).

use serde::Serialize;

use super::Warning;
use crate::chair::Chair;
use crate::error::Error;
use crate::pose::{LegAngles, Pose};
use crate::robot::kinematics::{self, Body};
use crate::robot::{PlannerSettings, Robot};

/// The seated pose and how it was derived.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SeatedPose {
    /// Seat surface above the floor, m.
    pub chair_height_m: f64,
    /// Where the hip axis is: the seat plus the robot's clearance, or higher
    /// where the thighs rest on the seat's front edge, m.
    pub hip_height_m: f64,
    /// Thigh slope, rad: positive when the hip is above the knee.
    pub thigh_slope_rad: f64,
    /// Derived knee angle, rad.
    pub knee_rad: f64,
    /// Eq. (3) before clamping, rad.
    pub hip_unclamped_rad: f64,
    /// Derived hip angle after the hip limit, rad.
    pub hip_rad: f64,
    /// `true` if the hip limit bound Eq. (3).
    pub hip_clamped: bool,
    /// Derived ankle angle, rad (0: shank vertical).
    pub ankle_rad: f64,
    /// The ankle axes' distance in front of the seat's front edge the feet
    /// were placed at (`--ankle-from-edge`), m; absent for the derived pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ankle_from_edge_m: Option<f64>,
    /// Joints the user's pose set, by name.
    pub overridden: Vec<String>,
    /// The final pose's hip axis height above the floor by forward
    /// kinematics minus `hip_height_m`, m (0 for a derived pose).
    pub seat_gap_m: f64,
    /// The whole-body seated pose (derived values plus the user's).
    #[serde(skip)]
    pub pose: Pose,
}

/// Chair heights the robot can sit on, m: the thigh must reach from the seat
/// to the knee with the knee inside its (margin-narrowed) limits.
pub fn reachable_chair_heights(model: &Robot, planner: &PlannerSettings) -> (f64, f64) {
    let (thigh, _) = kinematics::leg_lengths(model);
    let [_, knee, _] = limits(model, planner);
    let base = model.seat.knee_height_m - model.seat.hip_above_seat_m;
    // knee = pi/2 - asin(s)  =>  s = cos(knee); s within [-1, 1].
    let low = base + thigh * knee.upper.min(std::f64::consts::PI).cos();
    let high = base + thigh * knee.lower.max(0.0).cos();
    (low, high)
}

fn limits(model: &Robot, planner: &PlannerSettings) -> [crate::robot::Limits; 3] {
    model.leg_pitch_limits(planner.limit_margin_rad)
}

/// Derives the seated pose on `chair` and applies `overrides` (joint name,
/// value in rad or ratio), which the caller has validated.
pub fn seated_pose(
    model: &Robot,
    planner: &PlannerSettings,
    chair: &Chair,
    overrides: &[(String, f64)],
    warnings: &mut Vec<Warning>,
) -> Result<SeatedPose, Error> {
    let chair_height_m = chair.height_m;
    if !(chair_height_m.is_finite() && chair_height_m > 0.0) {
        return Err(Error::Usage(format!(
            "the chair height must be a positive number of centimetres, got {chair_height_m}"
        )));
    }
    let (low, high) = reachable_chair_heights(model, planner);
    if planner.seated_ankle_from_edge_m.is_none() && (chair_height_m < low || chair_height_m > high) {
        return Err(Error::Usage(format!(
            "a {:.2} cm chair is outside what `{}` can sit on: {:.2} to {:.2} cm (knee limits and thigh length)",
            chair_height_m * 100.0,
            model.name,
            low * 100.0,
            high * 100.0
        )));
    }
    let (thigh, _) = kinematics::leg_lengths(model);
    let [hip_limits, _, _] = limits(model, planner);
    let mut base = Pose::zeros(model);
    if let Some(p) = model.posture(&planner.seated_posture) {
        base.apply(p);
    }
    // The pose with the hip axis `hip_height_m` above the floor, shank
    // vertical; Eq. (3) for the hip.
    let legs_at = |hip_height_m: f64| {
        let thigh_slope_rad = ((hip_height_m - model.seat.knee_height_m) / thigh).clamp(-1.0, 1.0).asin();
        let knee_rad = std::f64::consts::FRAC_PI_2 - thigh_slope_rad;
        let hip_unclamped_rad = model.seat.reference_hip_rad + (model.seat.reference_knee_rad - knee_rad);
        (
            thigh_slope_rad,
            hip_unclamped_rad,
            LegAngles { hip_rad: hip_limits.clamp(hip_unclamped_rad), knee_rad, ankle_rad: 0.0 },
        )
    };
    let nominal = chair_height_m + model.seat.hip_above_seat_m;
    // Where the shells rest on the seat: the gap rises with the hips.
    let gap = |z: f64| crate::clearance::pose_seat_gap(model, &base.with_legs(model, legs_at(z).2), chair);
    let hip_height_m = resting_hip_height(nominal, gap).unwrap_or(nominal);
    let (hip_height_m, (thigh_slope_rad, hip_unclamped_rad, legs)) = match planner.seated_ankle_from_edge_m {
        None => (hip_height_m, legs_at(hip_height_m)),
        Some(from_edge_m) => {
            let placed = FootPlacement::new(model, planner, chair, &base);
            match placed.legs(from_edge_m) {
                Ok(found) => found,
                Err(why) => return Err(placed.out_of_reach(from_edge_m, why)),
            }
        }
    };
    let LegAngles { hip_rad, knee_rad, ankle_rad } = legs;
    let hip_clamped = hip_rad != hip_unclamped_rad;
    let mut pose = base.with_legs(model, legs);
    let mut overridden = Vec::with_capacity(overrides.len());
    for (name, value) in overrides {
        let index = model
            .joint_index(name)
            .ok_or_else(|| Error::Usage(format!("the model `{}` has no joint `{name}`", model.name)))?;
        pose.set(index, *value);
        overridden.push(name.clone());
    }
    let seat_gap_m = Body::new(model, &pose).hip_m(model).z - hip_height_m;
    // A pose file that sets the hips says where they are: no word of the
    // derived value's limit.
    let hips_given = overridden.iter().any(|n| n == "LHipPitch" || n == "RHipPitch");
    if hip_clamped && !hips_given {
        let torso = LegAngles { hip_rad, knee_rad, ankle_rad }.torso_rad();
        warnings.push(Warning::new(
            "seated-hip-clamped",
            format!(
                "seated, the hip limit ({:.1} deg) leaves the torso leaning {:.1} deg {}",
                hip_rad.to_degrees(),
                torso.abs().to_degrees(),
                if torso < 0.0 { "back" } else { "forward" }
            ),
        ));
    }
    if seat_gap_m.abs() > 0.005 {
        warnings.push(Warning::new(
            "seat-gap",
            format!(
                "the given pose puts the hips {:.1} mm {} the seat of a {:.2} cm chair",
                seat_gap_m.abs() * 1000.0,
                if seat_gap_m > 0.0 { "above" } else { "into" },
                chair_height_m * 100.0
            ),
        ));
    }
    Ok(SeatedPose {
        chair_height_m,
        hip_height_m,
        thigh_slope_rad,
        knee_rad,
        hip_unclamped_rad,
        hip_rad,
        hip_clamped,
        ankle_rad,
        ankle_from_edge_m: planner.seated_ankle_from_edge_m,
        overridden,
        seat_gap_m,
        pose,
    })
}

/// The hip axis height, m above the floor, at which the thigh shells of a
/// pose touch the seat, `gap(z)` being their distance to it with the hips
/// at `z` (`None`: no seat shells): `nominal` (`hip_above_seat_m` above the
/// seat) where they rest on it there; higher where they would sink into
/// its front edge (thighs sloping down to the knees); lower where, perched
/// on the edge (the hips over or ahead of it), they would hang above it.
/// `None` where no height within 5 cm touches without sinking in: the
/// thighs then cross the seat's edge at every height.
fn resting_hip_height(nominal: f64, gap: impl Fn(f64) -> Option<f64>) -> Option<f64> {
    match gap(nominal) {
        // The first height up from level thighs at which they clear the seat.
        Some(g) if g < -1e-9 => super::first_root(nominal, nominal + 0.05, 100, |z| gap(z).unwrap_or(0.0)),
        // The first height down at which they come to rest on it.
        Some(g) if g > 1e-9 => super::first_root(nominal, nominal - 0.05, 100, |z| gap(z).unwrap_or(0.0)),
        _ => Some(nominal),
    }
}

/// Whether the derived seated pose (shanks vertical) on `chair` rests its
/// thigh shells on the seat ([`resting_hip_height`] finds a height): on a
/// high seat with the hips well behind its front edge the down-sloping
/// thighs cross the edge at every hip height, and NAO can only perch on the
/// edge instead.
pub fn thighs_rest_on_seat(model: &Robot, planner: &PlannerSettings, chair: &Chair) -> bool {
    let (thigh, _) = kinematics::leg_lengths(model);
    let [hip_limits, _, _] = limits(model, planner);
    let mut base = Pose::zeros(model);
    if let Some(p) = model.posture(&planner.seated_posture) {
        base.apply(p);
    }
    let legs_at = |z: f64| {
        let knee_rad = std::f64::consts::FRAC_PI_2 - ((z - model.seat.knee_height_m) / thigh).clamp(-1.0, 1.0).asin();
        let hip = model.seat.reference_hip_rad + (model.seat.reference_knee_rad - knee_rad);
        LegAngles { hip_rad: hip_limits.clamp(hip), knee_rad, ankle_rad: 0.0 }
    };
    let gap = |z: f64| crate::clearance::pose_seat_gap(model, &base.with_legs(model, legs_at(z)), chair);
    resting_hip_height(chair.height_m + model.seat.hip_above_seat_m, gap).is_some()
}

/// The hip setbacks (m behind the seat's front edge) of `setbacks_m` at
/// which the feet can be placed where `planner.seated_ankle_from_edge_m`
/// says on `chair` (all of them without a foot placement): the planner's
/// search chooses only among these, so that a distance reachable from some
/// setbacks is not refused for the others.
pub fn reachable_setbacks(model: &Robot, planner: &PlannerSettings, chair: &Chair, setbacks_m: &[f64]) -> Vec<f64> {
    let Some(from_edge_m) = planner.seated_ankle_from_edge_m else {
        return setbacks_m.to_vec();
    };
    let mut base = Pose::zeros(model);
    if let Some(p) = model.posture(&planner.seated_posture) {
        base.apply(p);
    }
    setbacks_m
        .iter()
        .copied()
        .filter(|&b| {
            let chair = Chair { hip_behind_edge_m: b, ..*chair };
            FootPlacement::new(model, planner, &chair, &base).legs(from_edge_m).is_ok()
        })
        .collect()
}

/// Stage 1 with the feet placed by their distance from the seat's front
/// edge (`--ankle-from-edge`, the REEM-C protocol): the ankle axes a given
/// distance in front of the edge, the feet flat, the hips resting on the
/// seat (raised where the thigh shells would sink into its front edge), the
/// torso at the reference attitude unless the hip limit stops it, and the
/// knee and ankle from the leg's inverse kinematics.
struct FootPlacement<'a> {
    model: &'a Robot,
    chair: &'a Chair,
    base: &'a Pose,
    limits: [crate::robot::Limits; 3],
    /// The reference pose's torso pitch, rad.
    torso_rad: f64,
    /// The ankle axes' height above the floor with the foot flat, m.
    ankle_height_m: f64,
}

/// Why a foot placement is out of reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Unreachable {
    /// The leg is too short (or too folded) for the hip-to-ankle distance.
    Leg,
    Knee,
    Ankle,
    /// A shell other than the ones NAO sits on would be inside the chair.
    Chair,
    /// No hip height the legs reach rests the thighs on the seat without
    /// sinking into it.
    Seat,
    /// The thighs would slope down so steeply from the seat's front edge
    /// that the hips perch high above it: NAO would not be sitting (the
    /// check counts hips [`crate::chair::HIP_RAISED_M`] above the seat as
    /// standing).
    Perched,
}

impl Unreachable {
    fn describe(self) -> &'static str {
        match self {
            Unreachable::Leg => "the leg cannot reach",
            Unreachable::Knee => "the knee limit",
            Unreachable::Ankle => "the ankle limit",
            Unreachable::Chair => "a leg shell would be inside the chair",
            Unreachable::Seat => "the thighs cannot rest on the seat with the feet there",
            Unreachable::Perched => "the thighs would slope so steeply that the hips perch on the front edge",
        }
    }
}

/// The distances the error's reachable range is looked for in, m, and the
/// scan's step.
const FROM_EDGE_SCAN_M: (f64, f64, f64) = (-0.20, 0.30, 0.002);

impl<'a> FootPlacement<'a> {
    fn new(model: &'a Robot, planner: &PlannerSettings, chair: &'a Chair, base: &'a Pose) -> FootPlacement<'a> {
        let reference = LegAngles {
            hip_rad: model.seat.reference_hip_rad,
            knee_rad: model.seat.reference_knee_rad,
            ankle_rad: 0.0,
        };
        FootPlacement {
            model,
            chair,
            base,
            limits: limits(model, planner),
            torso_rad: reference.torso_rad(),
            ankle_height_m: Body::new(model, &Pose::zeros(model)).ankle_m(model).z,
        }
    }

    /// Legs with the hip axes `hip_height_m` above the floor and the ankle
    /// axes `ahead_m` in front of them; `None` out of the leg's reach.
    fn legs_at(&self, ahead_m: f64, hip_height_m: f64) -> Option<(f64, LegAngles)> {
        let [hip_limits, _, _] = self.limits;
        let l = kinematics::leg_ik(self.model, -ahead_m, hip_height_m - self.ankle_height_m, self.torso_rad)?;
        Some((l.hip_rad, LegAngles { hip_rad: hip_limits.clamp(l.hip_rad), ..l }))
    }

    /// The hip height, the thigh slope, Eq. (3)'s unclamped hip (here: the
    /// IK's hip for the reference torso) and the legs for the ankle axes
    /// `from_edge_m` in front of the seat's front edge.
    fn legs(&self, from_edge_m: f64) -> Result<(f64, (f64, f64, LegAngles)), Unreachable> {
        let (model, chair) = (self.model, self.chair);
        let ahead = chair.hip_behind_edge_m + from_edge_m;
        let nominal = chair.height_m + model.seat.hip_above_seat_m;
        let gap = |z: f64| {
            self.legs_at(ahead, z)
                .and_then(|(_, l)| crate::clearance::pose_seat_gap(model, &self.base.with_legs(model, l), chair))
        };
        let hip_height_m = match gap(nominal) {
            // Heights the leg cannot reach count as into the seat: the root
            // is where the thighs clear it with the feet still placed.
            Some(g) if g < -1e-9 => {
                super::first_root(nominal, nominal + 0.05, 100, |z| gap(z).unwrap_or(-1.0)).unwrap_or(nominal)
            }
            _ => nominal,
        };
        let (unclamped, legs) = self.legs_at(ahead, hip_height_m).ok_or(Unreachable::Leg)?;
        if gap(hip_height_m).is_some_and(|g| g < -1e-6) {
            // No height the legs reach clears the seat.
            return Err(Unreachable::Seat);
        }
        // 2 mm inside what the check still counts as sitting.
        if hip_height_m - nominal > crate::chair::HIP_RAISED_M - 0.002 {
            return Err(Unreachable::Perched);
        }
        let [_, knee_limits, ankle_limits] = self.limits;
        if !knee_limits.contains(legs.knee_rad) {
            return Err(Unreachable::Knee);
        }
        if !ankle_limits.contains(legs.ankle_rad) {
            return Err(Unreachable::Ankle);
        }
        let pose = self.base.with_legs(model, legs);
        let body = Body::new(model, &pose);
        let front = body.hip_m(model).x + chair.hip_behind_edge_m;
        if crate::clearance::pose_chair_clearance(model, &pose, chair, front).is_some_and(|(d, _, _)| d < 0.0) {
            return Err(Unreachable::Chair);
        }
        let (hip, knee) = (body.hip_m(model), body.knee_m(model));
        let (thigh, _) = kinematics::leg_lengths(model);
        let slope = ((hip.z - knee.z) / thigh).clamp(-1.0, 1.0).asin();
        Ok((hip_height_m, (slope, unclamped, legs)))
    }

    /// The error for an out-of-reach `from_edge_m`, with the reachable
    /// distances around it (the widest run of a scan, refined).
    fn out_of_reach(&self, from_edge_m: f64, why: Unreachable) -> Error {
        let (from, to, step) = FROM_EDGE_SCAN_M;
        let ok = |d: f64| self.legs(d).is_ok();
        let n = ((to - from) / step).round() as usize;
        let mut best: Option<(usize, usize)> = None;
        let mut start = None;
        for i in 0..=n + 1 {
            match (i <= n && ok(from + i as f64 * step), start) {
                (true, None) => start = Some(i),
                (false, Some(s)) => {
                    if best.is_none_or(|(a, b)| i - s > b - a) {
                        best = Some((s, i));
                    }
                    start = None;
                }
                _ => {}
            }
        }
        let chair = format!(
            "the {} cm {} with the hips {} cm behind its front edge",
            crate::number::format_g(self.chair.height_m * 100.0, 6),
            self.chair.style.name(),
            crate::number::format_fixed(self.chair.hip_behind_edge_m * 100.0, 1)
        );
        let reach = match best {
            None => format!("no distance from {} to {} cm is", from * 100.0, to * 100.0),
            Some((s, e)) => {
                // Refine both ends between the last good and first bad points.
                let refine = |mut good: f64, mut bad: f64| {
                    for _ in 0..30 {
                        let mid = 0.5 * (good + bad);
                        if ok(mid) { good = mid } else { bad = mid }
                    }
                    good
                };
                let lo = if s == 0 { from } else { refine(from + s as f64 * step, from + (s - 1) as f64 * step) };
                let hi = if e > n { to } else { refine(from + (e - 1) as f64 * step, from + e as f64 * step) };
                format!(
                    "from {} to {} cm is",
                    crate::number::format_fixed(lo * 100.0, 1),
                    crate::number::format_fixed(hi * 100.0, 1)
                )
            }
        };
        Error::Usage(format!(
            "ankle axes {} cm in front of the seat's front edge are out of reach on {chair} ({}); {reach} reachable (knee and ankle limits, the chair)",
            crate::number::format_fixed(from_edge_m * 100.0, 1),
            why.describe()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stool(h: f64) -> Chair {
        Chair::new(crate::chair::ChairStyle::Stool, h)
    }

    fn derive(model: &Robot, h: f64) -> SeatedPose {
        seated_pose(model, &model.planner, &stool(h), &[], &mut Vec::new()).unwrap()
    }

    #[test]
    fn paper_knee_follows_the_chair_height() {
        // algorithm.md section 4: h = 9.25 -> 94.3 deg, 11.35 -> 82.2 deg, 10 -> 90 deg.
        let paper = Robot::paper();
        for (h, knee_deg) in [(0.0925, 94.30), (0.1135, 82.24), (0.10, 90.0)] {
            let s = derive(&paper, h);
            assert!((s.knee_rad.to_degrees() - knee_deg).abs() < 0.01, "{h}: {}", s.knee_rad.to_degrees());
            // Eq. (3): the torso keeps the reference attitude (-14.5 deg).
            let legs = LegAngles { hip_rad: s.hip_rad, knee_rad: s.knee_rad, ankle_rad: s.ankle_rad };
            assert!((legs.torso_rad().to_degrees() + 14.5).abs() < 1e-9);
            assert_eq!(s.ankle_rad, 0.0);
        }
        let s = derive(&paper, 0.10);
        assert!((s.hip_rad.to_degrees() + 75.5).abs() < 1e-9, "reference pose at 10 cm");
    }

    #[test]
    fn nao_pose_sits_the_hips_on_the_seat() {
        let nao = Robot::nao_v5();
        for h in [0.095, 0.11, 0.13] {
            let s = derive(&nao, h);
            assert!(s.seat_gap_m.abs() < 1e-9, "{h}: gap {}", s.seat_gap_m);
            let body = Body::new(&nao, &s.pose);
            let knee = body.knee_m(&nao);
            let ankle = body.ankle_m(&nao);
            assert!((knee.x - ankle.x).abs() < 1e-9, "shank vertical");
        }
        // At 10.4 cm the thighs are level (hip axis 44 mm above the seat,
        // knee 148 mm above the floor), so Eq. (3) wants the hip beyond its
        // -88 deg limit: it is clamped.
        let s = derive(&nao, 0.104);
        assert!((s.knee_rad.to_degrees() - 90.0).abs() < 0.2, "{}", s.knee_rad.to_degrees());
        assert!(s.hip_clamped && s.hip_rad > s.hip_unclamped_rad);
        // Lower, the thighs rise to the knees and the hips sit at their
        // clearance; higher, they slope down onto the seat's front edge and
        // the hips rest a little higher, the thigh shells just touching.
        let low = derive(&nao, 0.09);
        assert!((low.hip_height_m - 0.09 - nao.seat.hip_above_seat_m).abs() < 1e-12);
        for behind in [0.01, 0.03] {
            let chair = Chair { hip_behind_edge_m: behind, ..stool(0.12) };
            let high = seated_pose(&nao, &nao.planner, &chair, &[], &mut Vec::new()).unwrap();
            assert!(high.hip_height_m > 0.12 + nao.seat.hip_above_seat_m + 0.001, "{behind}: {}", high.hip_height_m);
            let gap = crate::clearance::pose_seat_gap(&nao, &high.pose, &chair).unwrap();
            assert!(gap.abs() < 1e-9 && high.seat_gap_m.abs() < 1e-9, "{gap}");
        }
    }

    #[test]
    fn unreachable_and_invalid_chairs_are_errors() {
        let nao = Robot::nao_v5();
        let (low, high) = reachable_chair_heights(&nao, &nao.planner);
        assert!(low > 0.05 && low < 0.07 && high > 0.19, "{low} {high}");
        for h in [0.0, -0.1, f64::NAN, f64::INFINITY, low - 0.001, high + 0.001] {
            let err = seated_pose(&nao, &nao.planner, &stool(h), &[], &mut Vec::new());
            assert!(err.is_err(), "chair {h} should be refused");
        }
        assert!(seated_pose(&nao, &nao.planner, &stool(low + 1e-6), &[], &mut Vec::new()).is_ok());
    }

    #[test]
    fn feet_placed_by_their_distance_from_the_edge() {
        let nao = Robot::nao_v5();
        let mut planner = nao.planner.clone();
        let chair = Chair { hip_behind_edge_m: 0.01, ..stool(0.11) };
        for d in [0.03, 0.06, 0.10] {
            planner.seated_ankle_from_edge_m = Some(d);
            let s = seated_pose(&nao, &planner, &chair, &[], &mut Vec::new()).unwrap();
            assert_eq!(s.ankle_from_edge_m, Some(d));
            let body = Body::new(&nao, &s.pose);
            let (hip, ankle) = (body.hip_m(&nao), body.ankle_m(&nao));
            // The ankle axes `d` in front of the edge, the edge 1 cm in front
            // of the hips.
            assert!((ankle.x - hip.x - (0.01 + d)).abs() < 1e-9, "{d}: {}", ankle.x - hip.x);
            // The hips rest on the seat (the thighs touch it or sit at the
            // clearance), the feet flat on the floor.
            let gap = crate::clearance::pose_seat_gap(&nao, &s.pose, &chair).unwrap();
            assert!(gap > -1e-6, "{d}: the thighs are {gap} m into the seat");
            assert!(s.hip_height_m >= 0.11 + nao.seat.hip_above_seat_m - 1e-12);
            assert!(s.seat_gap_m.abs() < 1e-9, "{d}: {}", s.seat_gap_m);
            let legs = s.pose.legs(&nao);
            assert!((legs.knee_rad - s.knee_rad).abs() < 1e-12 && (legs.ankle_rad - s.ankle_rad).abs() < 1e-12);
            let zero = Body::new(&nao, &Pose::zeros(&nao)).ankle_m(&nao).z;
            assert!((ankle.z - zero).abs() < 1e-9, "the ankle stays at its flat-foot height");
        }
        // Farther out the knee opens, the shank tilts forward less.
        planner.seated_ankle_from_edge_m = Some(0.03);
        let near = seated_pose(&nao, &planner, &chair, &[], &mut Vec::new()).unwrap();
        planner.seated_ankle_from_edge_m = Some(0.10);
        let far = seated_pose(&nao, &planner, &chair, &[], &mut Vec::new()).unwrap();
        assert!(far.knee_rad < near.knee_rad, "{} {}", far.knee_rad, near.knee_rad);
    }

    #[test]
    fn out_of_reach_placements_say_the_reachable_range() {
        let nao = Robot::nao_v5();
        let mut planner = nao.planner.clone();
        let chair = Chair { hip_behind_edge_m: 0.01, ..stool(0.11) };
        let at = |planner: &mut PlannerSettings, d: f64| {
            planner.seated_ankle_from_edge_m = Some(d);
            seated_pose(&nao, planner, &chair, &[], &mut Vec::new())
        };
        for (d, why) in [(0.28, "the leg cannot reach"), (-0.05, "limit"), (0.0, "inside the chair")] {
            let err = at(&mut planner, d).unwrap_err().to_string();
            assert!(err.contains("out of reach on the 11 cm stool with the hips 1.0 cm behind"), "{err}");
            assert!(err.contains(why), "{d}: {err}");
            // The range the message gives: its ends are reachable, a
            // millimetre beyond them is not.
            let range = err.split("); from ").nth(1).and_then(|r| r.split(" cm is reachable").next()).unwrap();
            let (lo, hi) = range.split_once(" to ").unwrap();
            let (lo, hi): (f64, f64) = (lo.parse::<f64>().unwrap() / 100.0, hi.parse::<f64>().unwrap() / 100.0);
            assert!(lo < hi && lo > -0.05 && hi < 0.28, "{err}");
            assert!(at(&mut planner, lo + 0.0006).is_ok() && at(&mut planner, hi - 0.0006).is_ok(), "{err}");
            assert!(at(&mut planner, lo - 0.001).is_err() && at(&mut planner, hi + 0.001).is_err(), "{err}");
        }
    }

    #[test]
    fn the_search_keeps_the_setbacks_that_reach_the_placement() {
        let nao = Robot::nao_v5();
        let mut planner = nao.planner.clone();
        let chair = stool(0.13);
        let setbacks = [0.01, 0.02, 0.03];
        assert_eq!(reachable_setbacks(&nao, &planner, &chair, &setbacks), setbacks, "no placement: all");
        planner.seated_ankle_from_edge_m = Some(0.08);
        let kept = reachable_setbacks(&nao, &planner, &chair, &setbacks);
        assert!(!kept.is_empty() && kept.len() < 3, "{kept:?}");
        for b in setbacks {
            let c = Chair { hip_behind_edge_m: b, ..chair };
            let ok = seated_pose(&nao, &planner, &c, &[], &mut Vec::new()).is_ok();
            assert_eq!(ok, kept.contains(&b), "{b}");
        }
        // compile searches only those.
        let mut request = crate::compile::CompileRequest::new(nao.clone(), 0.13);
        request.planner = planner;
        let compiled = crate::search::compile(&request).unwrap();
        assert!(kept.contains(&compiled.chair.hip_behind_edge_m));
    }

    #[test]
    fn overrides_win_and_report_the_seat_gap() {
        let nao = Robot::nao_v5();
        let mut w = Vec::new();
        let s = seated_pose(
            &nao,
            &nao.planner,
            &stool(0.11),
            &[("LKneePitch".into(), 1.2), ("RKneePitch".into(), 1.2)],
            &mut w,
        )
        .unwrap();
        assert_eq!(s.pose.value(nao.joint_index("LKneePitch").unwrap()), 1.2);
        assert_eq!(s.overridden, ["LKneePitch", "RKneePitch"]);
        assert!(s.seat_gap_m.abs() > 0.005 && w.iter().any(|w| w.code == "seat-gap"), "{w:?}");
    }
}
