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
use super::{Warning, bisect, first_root};
use crate::chair::Chair;
use crate::clearance::{pose_chair_clearance, pose_seat_gap};
use crate::pose::{LegAngles, Pose};
use crate::robot::kinematics::{hip_from_ankle, leg_ik};
use crate::robot::{PlannerSettings, Robot};

/// How much more than the clearance the tuck keeps, m: the check of a
/// written file, whose angles are rounded to six significant digits, must
/// not find the feet a hair too close (0.1 mm is a few hundred times the
/// rounding's effect).
pub const CLEARANCE_SLACK_M: f64 = 0.0001;

/// What stage 2 reports.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PreparedPose {
    /// `true` if the feet move back.
    pub tucked: bool,
    /// Horizontal distance from the hip axis forward to the ankle axis
    /// before the tuck, m.
    pub ankle_ahead_of_hip_before_m: f64,
    /// The same after the tuck, m.
    pub ankle_ahead_of_hip_m: f64,
    /// What stopped the feet short of the CoM target: `knee-limit`,
    /// `ankle-limit`, `chair-clearance`, or `None`.
    pub tuck_stopped_by: Option<&'static str>,
    /// The same in words, naming the shell and the chair part for
    /// `chair-clearance`.
    pub tuck_stopped_at: Option<String>,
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

/// Stage 2, for NAO seated on `chair`, the robot's shells kept `clearance_m`
/// clear of it both while seated and, with the feet where the tuck leaves
/// them, in the `standing` pose the motion ends in.
pub fn prepare(
    model: &Robot,
    planner: &PlannerSettings,
    seated: &SeatedPose,
    chair: &Chair,
    clearance_m: f64,
    standing: &Pose,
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
    let target = planner.seat_off_target_m();
    // The lowest the hips can sit relative to the ankles (level thighs).
    let dz_low = dz0 - (seated.hip_height_m - seated.chair_height_m - model.seat.hip_above_seat_m);
    // Legs with the ankle `ahead` in front of the hip and the torso at
    // `torso` (clamped by the hip limit), the hips resting on the seat: as
    // the feet come back the thighs tilt, and where they would sink into the
    // seat's front edge the hips rise with them.
    let legs_at = |ahead: f64, torso: f64| {
        let legs =
            |dz: f64| leg_ik(model, -ahead, dz, torso).map(|l| LegAngles { hip_rad: hip_limits.clamp(l.hip_rad), ..l });
        let gap = |dz: f64| legs(dz).and_then(|l| pose_seat_gap(model, &pose.with_legs(model, l), chair));
        match gap(dz_low) {
            Some(g) if g < -1e-9 => {
                // The first height up from level thighs at which they clear
                // the seat: within a centimetre as a rule, else scan.
                let f = |dz: f64| gap(dz).unwrap_or(1.0);
                let dz = bisect(dz_low, dz_low + 0.01, 1e-9, f)
                    .or_else(|| first_root(dz_low, dz_low + 0.05, 50, f))
                    .unwrap_or(dz_low);
                legs(dz)
            }
            _ => legs(dz_low),
        }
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
        tuck_stopped_at: None,
        arms_posture: arms.map(|_| planner.arms_posture.clone()),
        com_x_at_lean_limit_m: com_x(model, &pose.with_legs(model, LegAngles { hip_rad: hip_limits.lower, ..legs0 })),
        legs: legs0,
        pose: pose.clone(),
        leg_path: Vec::new(),
    };
    if !planner.tuck_feet || result.com_x_at_lean_limit_m >= target {
        return result;
    }
    // What keeps the feet from coming back to `ahead`: a knee or ankle limit,
    // or a shell closer to the chair than the clearance, seated there or
    // standing up with the feet there.
    let blocked = |ahead: f64| -> Result<LegAngles, Stop> {
        let legs = legs_at(ahead, torso0).ok_or(Stop::Limit("knee-limit"))?;
        if !knee_limits.contains(legs.knee_rad) {
            return Err(Stop::Limit("knee-limit"));
        }
        if !ankle_limits.contains(legs.ankle_rad) {
            return Err(Stop::Limit("ankle-limit"));
        }
        let front = -ahead + chair.hip_behind_edge_m;
        for (when, p) in [("seated", pose.with_legs(model, legs)), ("standing", standing.clone())] {
            if let Some((d, shell, part)) = pose_chair_clearance(model, &p, chair, front) {
                if d < clearance_m + CLEARANCE_SLACK_M {
                    return Err(Stop::Chair { when, shell, part, clearance_m });
                }
            }
        }
        Ok(legs)
    };
    let allowed = |ahead: f64| blocked(ahead).is_ok();
    // Walk the feet back in millimetre steps until something stops them or
    // the CoM target is in reach, then refine by bisection.
    let step = 0.001;
    let mut ahead = ahead0;
    let mut stop = None;
    let mut reached = None;
    loop {
        let next = ahead - step;
        match blocked(next) {
            Err(why) => {
                // Refine the limit itself: the last allowed placement.
                let (mut ok, mut bad) = (ahead, next);
                for _ in 0..40 {
                    let mid = 0.5 * (ok + bad);
                    if allowed(mid) { ok = mid } else { bad = mid }
                }
                ahead = ok;
                stop = Some(blocked(bad).err().unwrap_or(why));
                break;
            }
            Ok(_) => {
                if lean_limit(next).is_some_and(|x| x >= target) {
                    reached = bisect(next, ahead, 1e-12, |a| lean_limit(a).map_or(-1.0, |x| x - target));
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
    let Ok(legs) = blocked(ahead) else {
        return result;
    };
    result.tucked = ahead < ahead0 - 1e-6;
    result.ankle_ahead_of_hip_m = ahead;
    if reached.is_none() {
        result.tuck_stopped_by = stop.as_ref().map(Stop::code);
        result.tuck_stopped_at = stop.as_ref().map(|s| s.describe(model));
    }
    result.com_x_at_lean_limit_m = lean_limit(ahead).unwrap_or(result.com_x_at_lean_limit_m);
    result.legs = legs;
    result.pose = pose.with_legs(model, legs);
    result.leg_path = (1..=PATH_STEPS)
        .filter_map(|i| {
            let s = i as f64 / PATH_STEPS as f64;
            blocked(ahead0 + s * (ahead - ahead0)).ok()
        })
        .collect();
    if let Some(why) = &result.tuck_stopped_at {
        warnings.push(Warning::new(
            "tuck-limited",
            format!(
                "the feet come back to {:.1} mm in front of the hips before {why}; the CoM will still be {:.1} mm short with the hip alone",
                ahead * 1000.0,
                (target - result.com_x_at_lean_limit_m) * 1000.0
            ),
        ));
    }
    result
}

/// What stopped the feet.
#[derive(Debug, Clone)]
enum Stop {
    Limit(&'static str),
    /// A shell would come within `clearance_m` of a chair part.
    Chair {
        when: &'static str,
        shell: usize,
        part: &'static str,
        clearance_m: f64,
    },
}

impl Stop {
    fn code(&self) -> &'static str {
        match self {
            Stop::Limit(code) => code,
            Stop::Chair { .. } => "chair-clearance",
        }
    }

    fn describe(&self, model: &Robot) -> String {
        match self {
            Stop::Limit(code) => format!("the {}", code.replace('-', " ")),
            Stop::Chair { when, shell, part, clearance_m } => format!(
                "`{}` would come within {} mm of the chair's {part} ({when})",
                model.shells[*shell].name,
                crate::number::format_mm(*clearance_m)
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chair::ChairStyle;
    use crate::stages::phase_plan::standing_pose;
    use crate::stages::seated_pose::seated_pose;

    fn run(model: &Robot, planner: &PlannerSettings, chair: &Chair) -> (SeatedPose, PreparedPose) {
        let seated = seated_pose(model, planner, chair, &[], &mut Vec::new()).unwrap();
        let standing = standing_pose(model, planner, &seated.pose, &mut Vec::new());
        let prepared = prepare(model, planner, &seated, chair, 0.015, &standing, &mut Vec::new());
        (seated, prepared)
    }

    fn stool(h: f64, behind_m: f64) -> Chair {
        Chair { hip_behind_edge_m: behind_m, ..Chair::new(ChairStyle::Stool, h) }
    }

    #[test]
    fn feet_come_back_until_the_lean_limit_reaches_the_target() {
        let nao = Robot::nao_v5();
        let chair = stool(0.11, 0.0);
        let (seated, p) = run(&nao, &nao.planner, &chair);
        assert!(p.tucked && p.tuck_stopped_by.is_none(), "{p:?}");
        assert!((p.com_x_at_lean_limit_m - nao.planner.target_com_x_m).abs() < 1e-5, "{}", p.com_x_at_lean_limit_m);
        assert!(p.ankle_ahead_of_hip_m < p.ankle_ahead_of_hip_before_m - 0.02);
        // The hips rest on the seat all the way, the feet on the floor.
        for legs in &p.leg_path {
            let gap = pose_seat_gap(&nao, &seated.pose.with_legs(&nao, *legs), &chair).unwrap();
            assert!(gap.abs() < 1e-6, "the thighs are {gap} m above the seat");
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
        let (_, p) = run(&nao, &nao.planner, &stool(0.085, 0.0));
        assert_eq!(p.tuck_stopped_by, Some("knee-limit"), "{p:?}");
        let [_, knee, _] = nao.leg_pitch_limits(nao.planner.limit_margin_rad);
        assert!((p.legs.knee_rad - knee.upper).abs() < 1e-4, "{}", p.legs.knee_rad.to_degrees());
    }

    #[test]
    fn the_feet_stop_where_a_shell_would_come_closer_to_the_chair_than_the_clearance() {
        let nao = Robot::nao_v5();
        // A box: the heels stop 15 mm (and the slack) in front of its face,
        // 3 cm ahead of the hips: the ankle 3 + 5 (heel) + 1.5 cm ahead of
        // them.
        let chair = Chair { hip_behind_edge_m: 0.03, ..Chair::new(ChairStyle::Box, 0.11) };
        let (_, p) = run(&nao, &nao.planner, &chair);
        assert_eq!(p.tuck_stopped_by, Some("chair-clearance"), "{p:?}");
        assert!(p.tuck_stopped_at.as_deref().is_some_and(|w| w.contains("(sole)") && w.contains("box")), "{p:?}");
        let expected = 0.095 + CLEARANCE_SLACK_M;
        assert!((p.ankle_ahead_of_hip_m - expected).abs() < 1e-6, "{}", p.ankle_ahead_of_hip_m);
        // A stool with the hips 3 cm behind the edge: the calf, standing up
        // with the feet there, would come within 15 mm of the board.
        let (_, p) = run(&nao, &nao.planner, &stool(0.10, 0.03));
        assert_eq!(p.tuck_stopped_by, Some("chair-clearance"), "{p:?}");
        assert!(p.tuck_stopped_at.as_deref().is_some_and(|w| w.contains("calf") && w.contains("seat board")), "{p:?}");
        // There, seated or standing, the closest shell is 15 mm (and the
        // slack) away.
        let standing = standing_pose(&nao, &nao.planner, &p.pose, &mut Vec::new());
        let chair = stool(0.10, 0.03);
        let front = -p.ankle_ahead_of_hip_m + chair.hip_behind_edge_m;
        let closest = [&p.pose, &standing]
            .iter()
            .map(|pose| pose_chair_clearance(&nao, pose, &chair, front).unwrap().0)
            .fold(f64::INFINITY, f64::min);
        assert!((closest - 0.015 - CLEARANCE_SLACK_M).abs() < 1e-6, "{closest}");
    }

    #[test]
    fn the_switch_is_respected() {
        let nao = Robot::nao_v5();
        let mut planner = nao.planner.clone();
        planner.tuck_feet = false;
        planner.arms_posture.clear();
        let (seated, p) = run(&nao, &planner, &stool(0.11, 0.01));
        assert!(!p.tucked && p.leg_path.is_empty() && p.pose == seated.pose);
    }
}
