//! Stage 3: where the centre of mass is relative to the feet.
//!
//! Eq. (1) of the paper gives the horizontal distance `x_i` from the ankle
//! to the head-arm-torso (HAT) CoM, written as deviations from a reference
//! seated pose:
//!
//! ```text
//! x_i = ± D_CoM sin|Δhip| + D_thigh cos|Δknee| ± D_shank sin|Δankle|
//! ```
//!
//! It is the planar forward kinematics of a point mass `D_CoM` above the hip
//! of a massless two-segment leg; stsc computes the exact form
//! (algorithm.md §4):
//!
//! ```text
//! x = D_shank sin(shank) + D_thigh sin(thigh) + D_CoM sin(torso - torso_ref)
//! ```
//!
//! For the whole-body model (`nao-v5`) the same question is answered by
//! forward kinematics over every link. Which one applies is the robot
//! description's `[estimate]`; this module is the only place that looks.
//! Distances are in the ground frame: metres in front of the ankle axis
//! (negative: behind), heights above the sole.

use serde::Serialize;

use crate::pose::{LegAngles, Pose};
use crate::robot::{Estimate, Robot};

/// What stage 3 reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ComEstimate {
    /// `whole-body` or `paper-hat`.
    pub method: &'static str,
    /// Eq. (1): horizontal distance from the ankle axis to the estimated CoM,
    /// m (negative: behind the ankle).
    pub x_i_m: f64,
    /// Eq. (1) term by term as the paper prints it, signs taken as the
    /// directions of the displacements (paper-hat only), m.
    pub x_i_paper_form_m: Option<f64>,
    /// Height of the estimated CoM above the sole, m.
    pub z_m: f64,
    /// The torso's lean from the reference attitude Eq. (3) keeps, rad
    /// (positive forward).
    pub lean_rad: f64,
    /// Eq. (3): the hip angle that keeps the reference torso attitude at this
    /// knee angle, rad, `hip_ref + (knee_ref - knee)`; with the ankle away from
    /// its reference 0 (feet pulled back) the ankle's tilt is taken off too,
    /// `- ankle`, so the torso attitude stays the reference one.
    pub hip_new_rad: f64,
}

/// Torso attitude of the reference seated pose (shank vertical), rad.
pub fn reference_torso_rad(model: &Robot) -> f64 {
    LegAngles { hip_rad: model.seat.reference_hip_rad, knee_rad: model.seat.reference_knee_rad, ankle_rad: 0.0 }
        .torso_rad()
}

/// The estimated CoM `(x, z)` in the ground frame, m.
pub fn com_xz(model: &Robot, pose: &Pose) -> (f64, f64) {
    match model.estimate {
        Estimate::WholeBody => {
            let c = crate::robot::kinematics::com_in_ground(model, pose);
            (c.x, c.z)
        }
        Estimate::PaperHat { d_com_m, d_thigh_m, d_shank_m } => {
            let legs = pose.legs(model);
            let lean = legs.torso_rad() - reference_torso_rad(model);
            let (shank, thigh) = (legs.shank_rad(), legs.thigh_rad());
            (
                d_shank_m * shank.sin() + d_thigh_m * thigh.sin() + d_com_m * lean.sin(),
                d_shank_m * shank.cos() + d_thigh_m * thigh.cos() + d_com_m * lean.cos(),
            )
        }
    }
}

/// The estimated CoM's horizontal distance from the ankle axis, m.
pub fn com_x(model: &Robot, pose: &Pose) -> f64 {
    com_xz(model, pose).0
}

/// Eq. (1) as printed: `D_CoM sin(hip_ref - hip) - D_thigh cos|knee -
/// knee_ref| + D_shank sin(-ankle)`, the reference ankle being 0 (the
/// paper's "-70 deg" is no NAO joint angle; algorithm.md §3).
pub fn paper_form_x(d_com_m: f64, d_thigh_m: f64, d_shank_m: f64, model: &Robot, legs: LegAngles) -> f64 {
    d_com_m * (model.seat.reference_hip_rad - legs.hip_rad).sin()
        - d_thigh_m * (legs.knee_rad - model.seat.reference_knee_rad).abs().cos()
        + d_shank_m * (-legs.ankle_rad).sin()
}

/// Stage 3 on `pose`.
pub fn estimate_com(model: &Robot, pose: &Pose) -> ComEstimate {
    let legs = pose.legs(model);
    let (x, z) = com_xz(model, pose);
    let (method, paper_form) = match model.estimate {
        Estimate::WholeBody => ("whole-body", None),
        Estimate::PaperHat { d_com_m, d_thigh_m, d_shank_m } => {
            ("paper-hat", Some(paper_form_x(d_com_m, d_thigh_m, d_shank_m, model, legs)))
        }
    };
    ComEstimate {
        method,
        x_i_m: x,
        x_i_paper_form_m: paper_form,
        z_m: z,
        lean_rad: legs.torso_rad() - reference_torso_rad(model),
        hip_new_rad: model.seat.reference_hip_rad + (model.seat.reference_knee_rad - legs.knee_rad) - legs.ankle_rad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::kinematics::Body;

    fn paper_pose(hip_deg: f64, knee_deg: f64, ankle_deg: f64) -> (Robot, Pose) {
        let paper = Robot::paper();
        let legs = LegAngles {
            hip_rad: hip_deg.to_radians(),
            knee_rad: knee_deg.to_radians(),
            ankle_rad: ankle_deg.to_radians(),
        };
        let pose = Pose::zeros(&paper).with_legs(&paper, legs);
        (paper, pose)
    }

    #[test]
    fn paper_reference_pose_puts_the_hat_ten_cm_behind_the_ankle() {
        let (paper, pose) = paper_pose(-75.5, 90.0, 0.0);
        let e = estimate_com(&paper, &pose);
        assert!((e.x_i_m + 0.10).abs() < 1e-12, "x_i {}", e.x_i_m);
        assert!((e.x_i_paper_form_m.unwrap() + 0.10).abs() < 1e-12);
        assert!((e.z_m - (0.103 + 0.15)).abs() < 1e-12, "HAT straight above the hip");
        assert!(e.lean_rad.abs() < 1e-12);
        assert!((e.hip_new_rad.to_degrees() + 75.5).abs() < 1e-9);
    }

    #[test]
    fn paper_form_agrees_with_the_exact_form_to_first_order_in_the_hip() {
        let diff = |hip_eps_deg: f64, ankle_eps_deg: f64| {
            let (paper, pose) = paper_pose(-75.5 - hip_eps_deg, 90.0, -ankle_eps_deg);
            let e = estimate_com(&paper, &pose);
            e.x_i_m - e.x_i_paper_form_m.unwrap()
        };
        // A hip deviation: the two forms agree (here exactly: both are D_CoM sin).
        for eps in [0.5, 2.0, 8.0] {
            assert!(diff(eps, 0.0).abs() < 1e-12, "hip {eps} deg: {}", diff(eps, 0.0));
        }
        // An ankle deviation with knee and hip held tilts the torso too; the
        // paper's form keeps only the shank term and misses D_CoM per radian
        // at first order (why Eq. 8's lever is the shank alone).
        for eps in [0.1f64, 0.2] {
            let slope = diff(0.0, eps) / eps.to_radians();
            assert!((slope - 0.15).abs() < 2e-3, "ankle: d(difference)/d(angle) = {slope} m/rad");
        }
    }

    #[test]
    fn paper_model_matches_its_own_chain() {
        // The closed form and the forward kinematics of robots/paper.toml
        // (whose only mass is the HAT point) give the same CoM.
        let (paper, _) = paper_pose(0.0, 0.0, 0.0);
        for (h, k, a) in [(-75.5, 90.0, 0.0), (-88.0, 82.0, -12.0), (-30.0, 40.0, -20.0)] {
            let (_, pose) = paper_pose(h, k, a);
            let (x, z) = com_xz(&paper, &pose);
            let fk = Body::new(&paper, &pose).com_m;
            assert!((fk.x - x).abs() < 1e-6 && (fk.z - z).abs() < 1e-6, "({h}, {k}, {a}): {fk:?} vs ({x}, {z})");
        }
    }

    #[test]
    fn whole_body_estimate_is_the_fk_com() {
        let nao = Robot::nao_v5();
        let pose = Pose::zeros(&nao);
        let e = estimate_com(&nao, &pose);
        assert_eq!(e.method, "whole-body");
        assert!((e.x_i_m * 1000.0 - 21.2).abs() < 0.05 && e.x_i_paper_form_m.is_none());
    }
}
