//! Stage 2: the seated pose made ready to rise (not in the paper).
//!
//! NAO's hip flexion stops at -88 deg, so with level thighs its torso can
//! barely lean forward (algorithm.md §5) and the paper's hip lean alone
//! leaves the CoM 5-7 cm behind the ankles. Two levers fix that before the
//! CoM transfer begins, both optional and both data (`[planner]` of the
//! robot description, or the command line):
//!
//! * **feet pulled back**: the feet slide back along the floor while the
//!   hips stay on the seat, bending the knees and tilting the shanks forward,
//!   until the CoM with the torso at its lean limit would reach the target
//!   (or a knee or ankle limit, or the chair's front edge, stops them);
//! * **arms forward**: the arms (11 % of the mass each) move to the
//!   description's `arms_posture`.
//!
//! The torso keeps the seated attitude here; leaning is the CoM transfer's
//! job (Eq. 4).

use serde::Serialize;

use super::com_estimate::com_x;
use super::seated_pose::SeatedPose;
use super::{Warning, bisect};
use crate::pose::{LegAngles, Pose};
use crate::robot::kinematics::{hip_from_ankle, leg_ik};
use crate::robot::{PlannerSettings, Robot};

/// What stage 2 reports.
#[derive(Debug, Clone, Serialize)]
pub struct PreparedPose {
    /// `true` if the feet move back.
    pub tucked: bool,
    /// Horizontal distance from the hip axis forward to the ankle axis
    /// before the tuck, m.
    pub ankle_ahead_of_hip_before_m: f64,
    /// The same after the tuck, m.
    pub ankle_ahead_of_hip_m: f64,
    /// What stopped the feet short of the CoM target: `knee-limit`,
    /// `ankle-limit`, `chair-front`, or `None`.
    pub tuck_stopped_by: Option<&'static str>,
    /// The posture the arms move to, if any.
    pub arms_posture: Option<String>,
    /// The model's CoM distance at this foot placement with the torso at
    /// its lean limit, m: what the CoM transfer can reach with the hip alone.
    pub com_x_at_lean_limit_m: f64,
    /// Sagittal leg angles of the prepared pose.
    pub legs: LegAngles,
    /// The prepared whole-body pose.
    #[serde(skip)]
    pub pose: Pose,
    /// Leg angles the feet pass through on their way back (hips fixed on
    /// the seat), ending with `legs`; empty if the feet stay.
    #[serde(skip)]
    pub leg_path: Vec<LegAngles>,
}

/// Intermediate placements on the way back; enough that the feet stay on
/// the floor to a fraction of a millimetre between them.
const PATH_STEPS: usize = 4;

/// Stage 2. `min_ankle_ahead_of_hip_m` keeps the feet in front of the
/// chair's front edge (a box chair leaves no room under the seat).
pub fn prepare(
    model: &Robot,
    planner: &PlannerSettings,
    seated: &SeatedPose,
    min_ankle_ahead_of_hip_m: f64,
    warnings: &mut Vec<Warning>,
) -> PreparedPose {
    let [hip_limits, knee_limits, ankle_limits] = model.leg_pitch_limits(planner.limit_margin_rad);
    let legs0 = seated.pose.legs(model);
    let (dx0, dz0) = hip_from_ankle(model, legs0);
    let torso0 = legs0.torso_rad();
    let mut pose = seated.pose.clone();
    let arms = model.posture(&planner.arms_posture).filter(|_| !planner.arms_posture.is_empty());
    if let Some(p) = arms {
        pose.apply(p);
    }
    let target = planner.target_com_x_m;
    // Legs with the ankle `ahead` in front of the hip, hips fixed on the seat,
    // torso at `torso` (clamped by the hip limit).
    let legs_at = |ahead: f64, torso: f64| {
        leg_ik(model, -ahead, dz0, torso).map(|l| LegAngles { hip_rad: hip_limits.clamp(l.hip_rad), ..l })
    };
    let lean_limit = |ahead: f64| {
        legs_at(ahead, torso0)
            .map(|l| com_x(model, &pose.with_legs(model, LegAngles { hip_rad: hip_limits.lower, ..l })))
    };
    let ahead0 = -dx0;
    let mut result = PreparedPose {
        tucked: false,
        ankle_ahead_of_hip_before_m: ahead0,
        ankle_ahead_of_hip_m: ahead0,
        tuck_stopped_by: None,
        arms_posture: arms.map(|_| planner.arms_posture.clone()),
        com_x_at_lean_limit_m: com_x(model, &pose.with_legs(model, LegAngles { hip_rad: hip_limits.lower, ..legs0 })),
        legs: legs0,
        pose: pose.clone(),
        leg_path: Vec::new(),
    };
    if !planner.tuck_feet || result.com_x_at_lean_limit_m >= target {
        return result;
    }
    // Walk the feet back in millimetre steps until a limit stops them or the
    // CoM target is in reach, then refine by bisection.
    let allowed = |ahead: f64| -> Result<LegAngles, &'static str> {
        if ahead < min_ankle_ahead_of_hip_m {
            return Err("chair-front");
        }
        let legs = legs_at(ahead, torso0).ok_or("knee-limit")?;
        if !knee_limits.contains(legs.knee_rad) {
            return Err("knee-limit");
        }
        if !ankle_limits.contains(legs.ankle_rad) {
            return Err("ankle-limit");
        }
        Ok(legs)
    };
    let step = 0.001;
    let mut ahead = ahead0;
    let mut stopped_by = None;
    let mut reached = None;
    loop {
        let next = ahead - step;
        match allowed(next) {
            Err(why) => {
                // Refine the limit itself: the last allowed placement.
                let (mut ok, mut bad) = (ahead, next);
                for _ in 0..60 {
                    let mid = 0.5 * (ok + bad);
                    if allowed(mid).is_ok() { ok = mid } else { bad = mid }
                }
                ahead = ok;
                stopped_by = Some(why);
                break;
            }
            Ok(_) => {
                if lean_limit(next).is_some_and(|x| x >= target) {
                    reached = bisect(next, ahead, 1e-13, |a| lean_limit(a).map_or(-1.0, |x| x - target));
                    break;
                }
                ahead = next;
            }
        }
        if ahead0 - ahead > 0.25 {
            break;
        }
    }
    let ahead = reached.unwrap_or(ahead);
    let Ok(legs) = allowed(ahead) else {
        return result;
    };
    result.tucked = ahead < ahead0 - 1e-6;
    result.ankle_ahead_of_hip_m = ahead;
    result.tuck_stopped_by = if reached.is_some() { None } else { stopped_by };
    result.com_x_at_lean_limit_m = lean_limit(ahead).unwrap_or(result.com_x_at_lean_limit_m);
    result.legs = legs;
    result.pose = pose.with_legs(model, legs);
    result.leg_path = (1..=PATH_STEPS)
        .filter_map(|i| {
            let s = i as f64 / PATH_STEPS as f64;
            allowed(ahead0 + s * (ahead - ahead0)).ok()
        })
        .collect();
    if let Some(why) = result.tuck_stopped_by {
        warnings.push(Warning::new(
            "tuck-limited",
            format!(
                "the feet come back to {:.1} mm in front of the hips before the {}; the CoM will still be {:.1} mm short with the hip alone",
                ahead * 1000.0,
                why.replace('-', " "),
                (target - result.com_x_at_lean_limit_m) * 1000.0
            ),
        ));
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::kinematics::Body;
    use crate::stages::seated_pose::seated_pose;

    fn run(model: &Robot, planner: &PlannerSettings, h: f64, min_ahead: f64) -> (SeatedPose, PreparedPose) {
        let seated = seated_pose(model, planner, h, &[], &mut Vec::new()).unwrap();
        let prepared = prepare(model, planner, &seated, min_ahead, &mut Vec::new());
        (seated, prepared)
    }

    #[test]
    fn feet_come_back_until_the_lean_limit_reaches_the_target() {
        let nao = Robot::nao_v5();
        let (seated, p) = run(&nao, &nao.planner, 0.11, 0.0);
        assert!(p.tucked && p.tuck_stopped_by.is_none(), "{p:?}");
        assert!((p.com_x_at_lean_limit_m - nao.planner.target_com_x_m).abs() < 1e-5, "{}", p.com_x_at_lean_limit_m);
        assert!(p.ankle_ahead_of_hip_m < p.ankle_ahead_of_hip_before_m - 0.02);
        // The hips stay where they were on the seat, the feet on the floor.
        let hip0 = Body::new(&nao, &seated.pose);
        for legs in &p.leg_path {
            let body = Body::new(&nao, &seated.pose.with_legs(&nao, *legs));
            let dz = (body.hip_m(&nao).z - body.ankle_m(&nao).z) - (hip0.hip_m(&nao).z - hip0.ankle_m(&nao).z);
            assert!(dz.abs() < 1e-9, "hip height relative to the ankle changed by {dz}");
            assert!((legs.torso_rad() - seated.pose.legs(&nao).torso_rad()).abs() < 1e-9 || legs.hip_rad <= -1.52);
        }
        assert_eq!(p.leg_path.last(), Some(&p.legs));
        // The arms are forward.
        let sp = nao.joint_index("LShoulderPitch").unwrap();
        assert_eq!(p.pose.value(sp), 0.0);
    }

    #[test]
    fn low_chairs_run_into_the_knee_limit() {
        let nao = Robot::nao_v5();
        let (_, p) = run(&nao, &nao.planner, 0.085, 0.0);
        assert_eq!(p.tuck_stopped_by, Some("knee-limit"), "{p:?}");
        let [_, knee, _] = nao.leg_pitch_limits(nao.planner.limit_margin_rad);
        assert!((p.legs.knee_rad - knee.upper).abs() < 1e-4, "{}", p.legs.knee_rad.to_degrees());
    }

    #[test]
    fn the_chair_front_and_the_switch_are_respected() {
        let nao = Robot::nao_v5();
        let (_, p) = run(&nao, &nao.planner, 0.11, 0.08);
        assert_eq!(p.tuck_stopped_by, Some("chair-front"));
        assert!(p.ankle_ahead_of_hip_m >= 0.08 && p.ankle_ahead_of_hip_m < 0.0801);
        let mut planner = nao.planner.clone();
        planner.tuck_feet = false;
        planner.arms_posture.clear();
        let (seated, p) = run(&nao, &planner, 0.11, 0.0);
        assert!(!p.tucked && p.leg_path.is_empty() && p.pose == seated.pose);
    }
}
