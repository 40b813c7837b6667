//! Stage 4: the hip and ankle angles that bring the CoM over the feet.
//!
//! The target is explicit (algorithm.md §4 "Target"): a CoM position `x*`
//! in front of the ankle axis, and `X_update = x* - x_i`.
//!
//! * Eq. (4): lean the torso so that the CoM moves by `X_update`:
//!   `lean* = asin(sin(lean) + X_update / D_CoM)` (the paper writes the case
//!   `lean = 0` as `90 - acos(X / D_CoM)`), converted back to a HipPitch.
//! * Eq. (5): clamp it to the hip limit. (Eq. 6 is garbled in the paper; it
//!   only means "keep the clamped angle".)
//! * Eq. (7): the residual is what the hip could not cover.
//! * Eq. (8): if the residual is positive, rotate the ankle (the whole chain
//!   pivots forward about the ankle, knee and hip held) by
//!   `asin(x_residual / D_shank)`, clamped to the ankle limit. (The paper's
//!   extra `- |θ_a - θ_sa|` term is zero when the seated ankle is the
//!   reference ankle, as here.)
//!
//! The paper's HAT model uses these closed forms. The whole-body model asks
//! the same two questions numerically on the whole-body CoM: which hip angle
//! puts it at `x*`, and which ankle pivot covers the rest.

use serde::Serialize;

use super::com_estimate::{ComEstimate, com_x, reference_torso_rad};
use super::{Warning, first_root};
use crate::pose::{LegAngles, Pose};
use crate::robot::{Estimate, Limits, PlannerSettings, Robot};

/// A joint limit that decided a value.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct BoundLimit {
    /// `HipPitch` or `AnklePitch` (both legs).
    pub joint: &'static str,
    /// `lower` or `upper`.
    pub side: &'static str,
    /// The value the equation asked for, rad.
    pub wanted_rad: f64,
    /// The limit it was clamped to, rad (margin included).
    pub limit_rad: f64,
}

/// What stage 4 reports.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct JointUpdate {
    /// `x*`, m in front of the ankle axis.
    pub target_x_m: f64,
    /// `X_update = x* - x_i`, m.
    pub x_update_m: f64,
    /// Eq. (4) before clamping, rad; `None` if no hip angle at all reaches
    /// the target (then the hip leans as far as the model allows).
    pub hip_update_unclamped_rad: Option<f64>,
    /// Eq. (5): the hip angle used, rad.
    pub hip_update_rad: f64,
    pub hip_clamped: bool,
    /// CoM distance after the hip update, m (`x_new`).
    pub x_new_m: f64,
    /// Eq. (7): what the hip could not cover, m.
    pub residual_m: f64,
    /// Eq. (8) before clamping, rad; `None` if no ankle rotation reaches the
    /// target, or none was needed.
    pub ankle_update_unclamped_rad: Option<f64>,
    /// The ankle angle used, rad.
    pub ankle_update_rad: f64,
    pub ankle_clamped: bool,
    /// The model's CoM distance after both updates, m.
    pub x_final_m: f64,
    /// `true` if the CoM reaches the target within 0.1 mm.
    pub reached: bool,
    /// Limits that bound the result.
    pub bound: Vec<BoundLimit>,
}

/// How far a lean or pivot search may go, rad.
const SEARCH_RANGE_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// Stage 4 from the pose `start` (the prepared seated pose) and its
/// estimate.
pub fn update_joints(
    model: &Robot,
    planner: &PlannerSettings,
    start: &Pose,
    estimate: &ComEstimate,
    warnings: &mut Vec<Warning>,
) -> JointUpdate {
    let [hip_limits, _, ankle_limits] = model.leg_pitch_limits(planner.limit_margin_rad);
    let target = planner.seat_off_target_m();
    let x_i = estimate.x_i_m;
    let x_update = target - x_i;
    let legs = start.legs(model);
    let mut bound = Vec::new();

    // Eq. (4) and (5).
    let hip_unclamped = match model.estimate {
        Estimate::PaperHat { d_com_m, .. } => {
            let lean = legs.torso_rad() - reference_torso_rad(model);
            let arg = lean.sin() + x_update / d_com_m;
            (arg.abs() <= 1.0).then(|| legs.hip_rad - (arg.asin() - lean))
        }
        Estimate::WholeBody => {
            let f = |hip: f64| com_x(model, &start.with_legs(model, LegAngles { hip_rad: hip, ..legs })) - target;
            // Leaning forward (hip more negative) moves the CoM forward.
            let towards = if x_update >= 0.0 { -SEARCH_RANGE_RAD } else { SEARCH_RANGE_RAD };
            first_root(legs.hip_rad, legs.hip_rad + towards, 36, f)
        }
    };
    let wanted_hip = hip_unclamped.unwrap_or(if x_update >= 0.0 { f64::NEG_INFINITY } else { f64::INFINITY });
    let hip = clamp_recording(hip_limits, wanted_hip, "HipPitch", &mut bound);
    let hip_clamped = hip_unclamped.is_none_or(|h| (h - hip).abs() > CLAMP_TOLERANCE_RAD);
    let after_hip = start.with_legs(model, LegAngles { hip_rad: hip, ..legs });
    let x_new = com_x(model, &after_hip);
    // Eq. (7).
    let residual = target - x_new;

    // Eq. (8): only a positive residual moves the ankle.
    let mut ankle = legs.ankle_rad;
    let mut ankle_unclamped = None;
    if residual > 1e-9 {
        ankle_unclamped = match model.estimate {
            Estimate::PaperHat { d_shank_m, .. } => {
                let arg = residual / d_shank_m;
                (arg <= 1.0).then(|| legs.ankle_rad - arg.asin())
            }
            Estimate::WholeBody => {
                let f = |a: f64| {
                    com_x(model, &after_hip.with_legs(model, LegAngles { hip_rad: hip, ankle_rad: a, ..legs })) - target
                };
                first_root(legs.ankle_rad, legs.ankle_rad - SEARCH_RANGE_RAD, 36, f)
            }
        };
        let wanted = ankle_unclamped.unwrap_or(f64::NEG_INFINITY);
        ankle = clamp_recording(ankle_limits, wanted, "AnklePitch", &mut bound);
    }
    let ankle_clamped = ankle_unclamped.map_or(residual > 1e-9, |a| (a - ankle).abs() > CLAMP_TOLERANCE_RAD);
    let final_pose = after_hip.with_legs(model, LegAngles { hip_rad: hip, knee_rad: legs.knee_rad, ankle_rad: ankle });
    let x_final = match model.estimate {
        // The paper's model of the ankle step: the CoM moves by D_shank sin(Δankle).
        Estimate::PaperHat { d_shank_m, .. } => x_new + d_shank_m * (legs.ankle_rad - ankle).sin(),
        Estimate::WholeBody => com_x(model, &final_pose),
    };
    let reached = (x_final - target).abs() < 1e-4;

    if hip_clamped {
        let wanted = match hip_unclamped {
            Some(h) => format!("{:.2} deg", h.to_degrees()),
            None => "more than any hip angle gives".to_string(),
        };
        warnings.push(Warning::new(
            "hip-clamped",
            format!(
                "Eq. (4) wants the hip at {wanted}; the hip limit holds it at {:.2} deg, {:.1} mm short",
                hip.to_degrees(),
                residual * 1000.0
            ),
        ));
    }
    if ankle_clamped {
        warnings.push(Warning::new(
            "ankle-clamped",
            format!("the ankle limit ({:.2} deg) stops Eq. (8) short of the CoM target", ankle.to_degrees()),
        ));
    }
    if !reached {
        warnings.push(Warning::new(
            "target-unreachable",
            format!(
                "the CoM ends {:.1} mm from the target {:.1} mm in front of the ankles, within the joint limits",
                (x_final - target).abs() * 1000.0,
                target * 1000.0
            ),
        ));
    }
    JointUpdate {
        target_x_m: target,
        x_update_m: x_update,
        hip_update_unclamped_rad: hip_unclamped,
        hip_update_rad: hip,
        hip_clamped,
        x_new_m: x_new,
        residual_m: residual,
        ankle_update_unclamped_rad: ankle_unclamped,
        ankle_update_rad: ankle,
        ankle_clamped,
        x_final_m: x_final,
        reached,
        bound,
    }
}

/// The pose after the update: `start` with the updated hip and ankle.
pub fn updated_pose(model: &Robot, start: &Pose, update: &JointUpdate) -> Pose {
    let legs = start.legs(model);
    start.with_legs(
        model,
        LegAngles { hip_rad: update.hip_update_rad, knee_rad: legs.knee_rad, ankle_rad: update.ankle_update_rad },
    )
}

/// A solution within this of a limit counts as reaching it, not as being
/// clamped by it (the preparation aims the lean limit exactly at the target).
const CLAMP_TOLERANCE_RAD: f64 = 1e-9;

fn clamp_recording(limits: Limits, wanted: f64, joint: &'static str, bound: &mut Vec<BoundLimit>) -> f64 {
    let value = limits.clamp(wanted);
    if (value - wanted).abs() > CLAMP_TOLERANCE_RAD {
        let side = if wanted < limits.lower { "lower" } else { "upper" };
        bound.push(BoundLimit { joint, side, wanted_rad: wanted, limit_rad: value });
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::com_estimate::estimate_com;

    #[test]
    fn paper_reference_numbers() {
        // algorithm.md section 4: paper model at the reference pose, x* = 0:
        // lean needed 41.81 deg, hip update -117.31 deg clamped to -88.00,
        // achieved 3.2466 cm, residual 6.7534 cm, ankle -40.97 deg.
        let paper = Robot::paper();
        let legs = LegAngles { hip_rad: (-75.5f64).to_radians(), knee_rad: 90f64.to_radians(), ankle_rad: 0.0 };
        let pose = Pose::zeros(&paper).with_legs(&paper, legs);
        let e = estimate_com(&paper, &pose);
        let u = update_joints(&paper, &paper.planner, &pose, &e, &mut Vec::new());
        assert!((u.x_update_m - 0.10).abs() < 1e-12);
        let lean = legs.hip_rad - u.hip_update_unclamped_rad.unwrap();
        assert!((lean.to_degrees() - 41.81).abs() < 0.005, "lean {}", lean.to_degrees());
        assert!((u.hip_update_unclamped_rad.unwrap().to_degrees() + 117.31).abs() < 0.005);
        assert!((u.hip_update_rad.to_degrees() + 88.00).abs() < 0.005 && u.hip_clamped);
        assert!(((u.x_new_m - e.x_i_m) * 100.0 - 3.2466).abs() < 5e-5, "achieved {}", (u.x_new_m - e.x_i_m) * 100.0);
        assert!((u.residual_m * 100.0 - 6.7534).abs() < 5e-5, "residual {}", u.residual_m * 100.0);
        assert!((u.ankle_update_rad.to_degrees() + 40.97).abs() < 0.005, "ankle {}", u.ankle_update_rad.to_degrees());
        assert!(u.reached && !u.ankle_clamped);
        assert_eq!(u.bound.len(), 1);
        assert_eq!(u.bound[0].joint, "HipPitch");
    }

    #[test]
    fn whole_body_hip_solve_hits_the_target_when_the_limit_allows() {
        let nao = Robot::nao_v5();
        let mut planner = nao.planner.clone();
        // A target a little in front of where the CoM is with a steep thigh
        // (high chair): the hip alone can reach it.
        let legs = LegAngles { hip_rad: -1.0, knee_rad: 1.2, ankle_rad: -0.2 };
        let pose = Pose::zeros(&nao).with_legs(&nao, legs);
        let e = estimate_com(&nao, &pose);
        planner.target_com_x_m = e.x_i_m + 0.01;
        let u = update_joints(&nao, &planner, &pose, &e, &mut Vec::new());
        assert!(!u.hip_clamped && u.reached, "{u:?}");
        assert!(u.hip_update_rad < legs.hip_rad, "leaning forward flexes the hip");
        assert!(u.residual_m.abs() < 1e-9 && u.ankle_update_unclamped_rad.is_none());
        let after = updated_pose(&nao, &pose, &u);
        assert!((com_x(&nao, &after) - planner.target_com_x_m).abs() < 1e-9);
    }

    #[test]
    fn whole_body_ankle_covers_the_residual() {
        let nao = Robot::nao_v5();
        let planner = nao.planner.clone();
        // Thighs level, torso upright: the hip is at its limit at once.
        let legs = LegAngles { hip_rad: -1.5, knee_rad: 1.5, ankle_rad: 0.0 };
        let pose = Pose::zeros(&nao).with_legs(&nao, legs);
        let e = estimate_com(&nao, &pose);
        let mut w = Vec::new();
        let u = update_joints(&nao, &planner, &pose, &e, &mut w);
        assert!(u.hip_clamped && u.residual_m > 0.0, "{u:?}");
        assert!(u.ankle_update_rad < legs.ankle_rad && u.reached);
        assert!((com_x(&nao, &updated_pose(&nao, &pose, &u)) - planner.target_com_x_m).abs() < 1e-6);
        assert!(w.iter().any(|w| w.code == "hip-clamped"));
    }
}
