//! Stage 5: the phase plan, when each joint moves where.
//!
//! Standing up (Fig. 4 of the paper, plus stsc's preparation):
//!
//! 1. `prepare`: feet back and arms forward (stage 2), if anything moves;
//! 2. `com-transfer`: the hip leans to its update first, the ankle follows
//!    after `ankle_lag_s` ("the motion is started with the hip joint and then
//!    the ankle joint also starts to rotate"), the knee holds;
//! 3. `standing`: hip, knee and ankle extend together to the final posture.
//!    With `rise_waypoints > 0` the way there passes through poses whose
//!    ankle is corrected to keep the estimated CoM at the target (the paper's
//!    ankle lever, applied along the way); with 0 it is one cubic per joint,
//!    as in the paper.
//!
//! Sitting down is the same plan played backwards: `crouch` (standing
//! reversed), `sit-back` (transfer reversed: ankle first, then hip),
//! `release` (preparation reversed). `--phases transfer` stops halfway: after
//! the CoM transfer when standing up, after the crouch when sitting down.
//!
//! All times are whole frames of the timeline's grid, so that every cubic
//! segment starts and ends on a key.

use serde::Serialize;

use super::com_estimate::com_x;
use super::{Warning, bisect};
use crate::pose::{LegAngles, Pose};
use crate::robot::{PlannerSettings, Robot};
use crate::timeline::CurveUnit;

/// Which way the motion goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    Stand,
    Sit,
}

/// How much of the motion to plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum PhaseSet {
    /// Every phase.
    All,
    /// Up to the halfway pose (the paper's experiment).
    Transfer,
}

/// Frame rate and start of the plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Timing {
    /// Frames per second of the grid.
    pub fps: u32,
    /// Frame of the first key (the seated or standing start pose), >= 1.
    pub first_frame: u32,
}

/// One phase on the time axis.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct PhaseSpan {
    pub name: &'static str,
    pub start_frame: u32,
    pub end_frame: u32,
    /// Seconds.
    pub start_s: f64,
    /// Seconds.
    pub end_s: f64,
}

/// A point a joint's trajectory passes through.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Knot {
    pub frame: u32,
    /// Radians.
    pub value: f64,
    /// `true`: the joint is at rest here (an end of Eq. 9's cubic);
    /// `false`: a waypoint the joint passes through with continuous velocity.
    pub rest: bool,
}

/// The knots of one joint.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Track {
    pub joint: String,
    #[serde(skip)]
    pub index: usize,
    pub knots: Vec<Knot>,
}

/// A named whole-body pose of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyPose {
    pub name: &'static str,
    pub pose: Pose,
}

/// What stage 5 produces.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PhasePlan {
    pub motion: Motion,
    pub fps: u32,
    pub phases: Vec<PhaseSpan>,
    /// Sagittal angles of the final standing pose (after the ankle
    /// correction, if any).
    pub final_legs: LegAngles,
    /// The CoM the model estimates for the final standing pose, m.
    pub final_com_x_m: f64,
    pub tracks: Vec<Track>,
    /// Seated, prepared, transferred and final poses (in standing order).
    #[serde(skip)]
    pub key_poses: Vec<KeyPose>,
}

/// The poses stages 1-4 produced.
pub struct PlanInputs<'a> {
    pub seated: &'a Pose,
    pub prepared: &'a Pose,
    /// Leg angles the feet pass through on the way back (stage 2).
    pub leg_path: &'a [LegAngles],
    /// The prepared pose with the hip and ankle updates (stage 4).
    pub transferred: &'a Pose,
    /// The pose the motion stands up to ([`standing_pose`]).
    pub standing: &'a Pose,
}

/// The pose NAO stands up to: `base` (any pose, for the joints the final
/// posture leaves out) in the planner's final posture, its ankles turned so
/// that the CoM ends at the target if the planner corrects the final ankle
/// (Table 1's region rule applied offline).
pub fn standing_pose(model: &Robot, planner: &PlannerSettings, base: &Pose, warnings: &mut Vec<Warning>) -> Pose {
    let mut pose = base.clone();
    if let Some(p) = model.posture(&planner.final_posture) {
        pose.apply(p);
    }
    if planner.correct_final_ankle {
        pose = ankle_corrected(model, planner, &pose, planner.target_com_x_m, warnings, "the final pose");
    }
    pose
}

/// Stage 5.
pub fn plan_phases(
    model: &Robot,
    planner: &PlannerSettings,
    inputs: &PlanInputs<'_>,
    motion: Motion,
    phases: PhaseSet,
    timing: Timing,
) -> PhasePlan {
    let fps = timing.fps;
    let frames = |s: f64| ((s * f64::from(fps)).round() as u32).max(1);
    let driven: Vec<usize> = (0..model.joints.len()).filter(|&i| model.joints[i].unit == CurveUnit::Radian).collect();
    let mut tracks: Vec<Track> = driven
        .iter()
        .map(|&i| Track {
            joint: model.joints[i].name.clone(),
            index: i,
            knots: vec![Knot { frame: timing.first_frame, value: inputs.seated.value(i), rest: true }],
        })
        .collect();
    let chain = model.chain;
    let legs_of = |joint: usize| -> Option<fn(&LegAngles) -> f64> {
        if joint == chain.l_hip || joint == chain.r_hip {
            Some(|l| l.hip_rad)
        } else if joint == chain.l_knee || joint == chain.r_knee {
            Some(|l| l.knee_rad)
        } else if joint == chain.l_ankle || joint == chain.r_ankle {
            Some(|l| l.ankle_rad)
        } else {
            None
        }
    };
    let mut spans = Vec::new();
    let mut frame = timing.first_frame;

    // 1. Preparation.
    let moves = |a: &Pose, b: &Pose| driven.iter().any(|&i| (a.value(i) - b.value(i)).abs() > 1e-12);
    if moves(inputs.seated, inputs.prepared) {
        let end = frame + frames(planner.prepare_s);
        for track in &mut tracks {
            let to = inputs.prepared.value(track.index);
            match legs_of(track.index) {
                Some(get) if !inputs.leg_path.is_empty() => {
                    let n = inputs.leg_path.len() as u32;
                    for (k, legs) in inputs.leg_path.iter().enumerate() {
                        let k = k as u32 + 1;
                        let f = frame + (end - frame) * k / n;
                        track.knots.push(Knot { frame: f, value: get(legs), rest: k == n });
                    }
                }
                _ => track.knots.push(Knot { frame: end, value: to, rest: true }),
            }
        }
        spans.push(span("prepare", frame, end, fps));
        frame = end;
    }

    // 2. CoM transfer: hip first, ankle after the lag, knee holds.
    let end = frame + frames(planner.transfer_s);
    let lag = ((planner.ankle_lag_s * f64::from(fps)).round() as u32).min(end - frame - 1);
    for track in &mut tracks {
        let i = track.index;
        let to = inputs.transferred.value(i);
        let (start, stop) =
            if i == chain.l_ankle || i == chain.r_ankle { (frame + lag, end) } else { (frame, end - lag) };
        rest_at(track, start);
        track.knots.push(Knot { frame: stop, value: to, rest: true });
        rest_at(track, end);
    }
    spans.push(span("com-transfer", frame, end, fps));
    frame = end;

    // 3. Standing.
    let final_pose = inputs.standing.clone();
    let end = frame + frames(planner.rise_s);
    let waypoints = planner.rise_waypoints;
    let mut rise_poses = Vec::new();
    for k in 1..=waypoints {
        let s = f64::from(k) / f64::from(waypoints + 1);
        let pose = inputs.transferred.lerp(&final_pose, s);
        // The CoM moves from its seat-off place to the final target.
        let target = planner.seat_off_target_m() + s * (planner.target_com_x_m - planner.seat_off_target_m());
        let pose = ankle_corrected(model, planner, &pose, target, &mut Vec::new(), "");
        rise_poses.push((frame + ((end - frame) as f64 * s).round() as u32, pose));
    }
    for track in &mut tracks {
        rest_at(track, frame);
        for (f, pose) in &rise_poses {
            track.knots.push(Knot { frame: *f, value: pose.value(track.index), rest: false });
        }
        track.knots.push(Knot { frame: end, value: final_pose.value(track.index), rest: true });
    }
    spans.push(span("standing", frame, end, fps));

    let key_poses = vec![
        KeyPose { name: "seated", pose: inputs.seated.clone() },
        KeyPose { name: "prepared", pose: inputs.prepared.clone() },
        KeyPose { name: "transferred", pose: inputs.transferred.clone() },
        KeyPose { name: "standing", pose: final_pose.clone() },
    ];
    let mut plan = PhasePlan {
        motion,
        fps,
        phases: spans,
        final_legs: final_pose.legs(model),
        final_com_x_m: com_x(model, &final_pose),
        tracks,
        key_poses,
    };
    if motion == Motion::Sit {
        reverse(&mut plan);
    }
    if phases == PhaseSet::Transfer {
        let keep = match motion {
            Motion::Stand => plan.phases.iter().position(|p| p.name == "com-transfer"),
            Motion::Sit => Some(0),
        };
        if let Some(k) = keep {
            plan.phases.truncate(k + 1);
            let end = plan.phases[k].end_frame;
            truncate(&mut plan, end);
        }
    }
    for track in &mut plan.tracks {
        dedup(track);
    }
    plan
}

fn span(name: &'static str, start: u32, end: u32, fps: u32) -> PhaseSpan {
    PhaseSpan {
        name,
        start_frame: start,
        end_frame: end,
        start_s: f64::from(start) / f64::from(fps),
        end_s: f64::from(end) / f64::from(fps),
    }
}

/// Makes sure the track has a resting knot at `frame` (holding its value
/// up to there).
fn rest_at(track: &mut Track, frame: u32) {
    let last = *track.knots.last().expect("tracks start with a knot");
    if last.frame < frame {
        track.knots.push(Knot { frame, value: last.value, rest: true });
    }
}

/// Merges knots on the same frame (a zero-length move), and drops knots
/// inside a hold (equal values on both sides), which change nothing.
fn dedup(track: &mut Track) {
    track.knots.dedup_by(|b, a| {
        if a.frame == b.frame {
            a.value = b.value;
            a.rest |= b.rest;
            true
        } else {
            false
        }
    });
    let k = &track.knots;
    let keep: Vec<bool> = (0..k.len())
        .map(|i| i == 0 || i + 1 == k.len() || !(k[i - 1].value == k[i].value && k[i].value == k[i + 1].value))
        .collect();
    let mut i = 0;
    track.knots.retain(|_| {
        i += 1;
        keep[i - 1]
    });
}

/// Plays the plan backwards: frame f becomes first + last - f.
fn reverse(plan: &mut PhasePlan) {
    let first = plan.phases.first().map_or(0, |p| p.start_frame);
    let last = plan.phases.last().map_or(0, |p| p.end_frame);
    let mirror = |f: u32| first + last - f;
    for track in &mut plan.tracks {
        track.knots.reverse();
        for k in &mut track.knots {
            k.frame = mirror(k.frame);
        }
    }
    plan.phases.reverse();
    for p in &mut plan.phases {
        let (s, e) = (mirror(p.end_frame), mirror(p.start_frame));
        p.name = match p.name {
            "standing" => "crouch",
            "com-transfer" => "sit-back",
            "prepare" => "release",
            other => other,
        };
        *p = span(p.name, s, e, plan.fps);
    }
    plan.key_poses.reverse();
}

/// Drops everything after `frame` (a phase boundary, where every joint rests).
fn truncate(plan: &mut PhasePlan, frame: u32) {
    for track in &mut plan.tracks {
        rest_at(track, frame);
        track.knots.retain(|k| k.frame <= frame);
        if let Some(k) = track.knots.last_mut() {
            k.rest = true;
        }
    }
}

/// `pose` with both ankles turned so that the model's CoM sits at the
/// target, within the ankle limits (the Table 1 region rule applied
/// offline: a CoM in front of the target tilts the shanks back, one behind
/// tilts them forward).
fn ankle_corrected(
    model: &Robot,
    planner: &PlannerSettings,
    pose: &Pose,
    target: f64,
    warnings: &mut Vec<Warning>,
    what: &str,
) -> Pose {
    let [_, _, ankle_limits] = model.leg_pitch_limits(planner.limit_margin_rad);
    let legs = pose.legs(model);
    let f = |a: f64| com_x(model, &pose.with_legs(model, LegAngles { ankle_rad: a, ..legs })) - target;
    let solved = bisect(ankle_limits.lower, ankle_limits.upper, 1e-12, f);
    let ankle = match solved {
        Some(a) => a,
        None => {
            // Out of reach: the nearer limit.
            let lo = f(ankle_limits.lower).abs();
            let hi = f(ankle_limits.upper).abs();
            let a = if lo < hi { ankle_limits.lower } else { ankle_limits.upper };
            if !what.is_empty() {
                warnings.push(Warning::new(
                    "final-ankle-limited",
                    format!("the ankle limit keeps the CoM of {what} {:.1} mm from the target", f(a).abs() * 1000.0),
                ));
            }
            a
        }
    };
    pose.with_legs(model, LegAngles { ankle_rad: ankle, ..legs })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poses(model: &Robot) -> (Pose, Pose, Pose) {
        let seated = Pose::zeros(model).with_legs(model, LegAngles { hip_rad: -1.5, knee_rad: 1.5, ankle_rad: 0.0 });
        let prepared = seated.clone();
        let transferred = seated.with_legs(model, LegAngles { hip_rad: -1.53, knee_rad: 1.5, ankle_rad: -0.3 });
        (seated, prepared, transferred)
    }

    fn plan(model: &Robot, motion: Motion, phases: PhaseSet) -> PhasePlan {
        let (seated, prepared, transferred) = poses(model);
        let standing = standing_pose(model, &model.planner, &seated, &mut Vec::new());
        let inputs = PlanInputs {
            seated: &seated,
            prepared: &prepared,
            leg_path: &[],
            transferred: &transferred,
            standing: &standing,
        };
        plan_phases(model, &model.planner, &inputs, motion, phases, Timing { fps: 25, first_frame: 10 })
    }

    #[test]
    fn hip_leads_the_ankle_and_the_knee_holds_in_the_transfer() {
        let paper = Robot::paper();
        let p = plan(&paper, Motion::Stand, PhaseSet::Transfer);
        assert_eq!(p.phases.iter().map(|s| s.name).collect::<Vec<_>>(), ["com-transfer"], "nothing to prepare");
        let track = |n: &str| p.tracks.iter().find(|t| t.joint == n).unwrap();
        let lag = (paper.planner.ankle_lag_s * 25.0).round() as u32;
        let t = &p.phases[0];
        let hip = track("LHipPitch");
        let ankle = track("RAnklePitch");
        let knee = track("LKneePitch");
        assert_eq!(
            hip.knots.iter().map(|k| k.frame).collect::<Vec<_>>(),
            [t.start_frame, t.end_frame - lag, t.end_frame]
        );
        assert_eq!(
            ankle.knots.iter().map(|k| k.frame).collect::<Vec<_>>(),
            [t.start_frame, t.start_frame + lag, t.end_frame]
        );
        assert!(knee.knots.iter().all(|k| k.value == 1.5));
        assert!(hip.knots.iter().chain(&ankle.knots).all(|k| k.rest));
        assert_eq!(hip.knots.last().unwrap().value, -1.53);
    }

    #[test]
    fn every_driven_joint_has_a_track_and_hands_do_not() {
        let nao = Robot::nao_v5();
        let p = plan(&nao, Motion::Stand, PhaseSet::All);
        assert_eq!(p.tracks.len(), 24);
        assert!(p.tracks.iter().all(|t| !t.joint.ends_with("Hand")));
        for t in &p.tracks {
            assert_eq!(t.knots[0].frame, 10);
            assert!(t.knots.windows(2).all(|w| w[0].frame < w[1].frame), "{}: strictly increasing frames", t.joint);
            assert_eq!(t.knots.last().unwrap().frame, p.phases.last().unwrap().end_frame);
        }
        // The final pose's CoM is at the target (ankle corrected).
        assert!((p.final_com_x_m - nao.planner.target_com_x_m).abs() < 1e-6);
    }

    #[test]
    fn holds_keep_only_their_ends() {
        let nao = Robot::nao_v5();
        let p = plan(&nao, Motion::Stand, PhaseSet::All);
        let head = p.tracks.iter().find(|t| t.joint == "HeadYaw").unwrap();
        assert_eq!(head.knots.len(), 2, "{:?}", head.knots);
        let hip = p.tracks.iter().find(|t| t.joint == "LHipPitch").unwrap();
        assert!(hip.knots.len() > 4, "moving joints keep their waypoints");
    }

    #[test]
    fn sitting_down_reverses_standing_up() {
        let nao = Robot::nao_v5();
        let stand = plan(&nao, Motion::Stand, PhaseSet::All);
        let sit = plan(&nao, Motion::Sit, PhaseSet::All);
        assert_eq!(sit.phases.iter().map(|s| s.name).collect::<Vec<_>>(), ["crouch", "sit-back"]);
        let (first, last) = (stand.phases[0].start_frame, stand.phases.last().unwrap().end_frame);
        for (a, b) in stand.tracks.iter().zip(&sit.tracks) {
            assert_eq!(a.knots.len(), b.knots.len());
            for (ka, kb) in a.knots.iter().zip(b.knots.iter().rev()) {
                assert_eq!(ka.frame, first + last - kb.frame);
                assert_eq!(ka.value, kb.value);
            }
        }
        let halfway = plan(&nao, Motion::Sit, PhaseSet::Transfer);
        assert_eq!(halfway.phases.iter().map(|s| s.name).collect::<Vec<_>>(), ["crouch"]);
    }
}
