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
    if chair_height_m < low || chair_height_m > high {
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
    let hip_height_m = match gap(nominal) {
        // The first height up from level thighs at which they clear the seat.
        Some(g) if g < -1e-9 => {
            super::first_root(nominal, nominal + 0.05, 100, |z| gap(z).unwrap_or(0.0)).unwrap_or(nominal)
        }
        _ => nominal,
    };
    let (thigh_slope_rad, hip_unclamped_rad, legs) = legs_at(hip_height_m);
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
    if hip_clamped {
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
        overridden,
        seat_gap_m,
        pose,
    })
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
