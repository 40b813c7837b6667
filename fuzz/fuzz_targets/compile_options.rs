//! The compile's option space: any chair height, motion, phases, timing,
//! target, levers and seated pose the command line can express gives an
//! error or a motion whose keys are within the joint limits.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use stsc::robot::Robot;
use stsc::stages::phase_plan::{Motion, PhaseSet};

#[derive(Debug, Arbitrary)]
struct Options {
    paper: bool,
    chair_cm: f64,
    sit: bool,
    transfer: bool,
    target_cm: f64,
    tuck: bool,
    arms: bool,
    prepare_s: f64,
    transfer_s: f64,
    lag_s: f64,
    rise_s: f64,
    waypoints: u8,
    fps: u16,
    key_every: u8,
    lead_in_s: f64,
    pose: Vec<(u8, f64)>,
}

fuzz_target!(|o: Options| {
    let model = if o.paper { Robot::paper() } else { Robot::nao_v5() };
    let mut r = stsc::CompileRequest::new(model, o.chair_cm / 100.0);
    r.motion = if o.sit { Motion::Sit } else { Motion::Stand };
    r.phases = if o.transfer { PhaseSet::Transfer } else { PhaseSet::All };
    // Only values the command line would let through (it validates them).
    let ok = |x: f64, lo: f64, hi: f64| x.is_finite() && x >= lo && x <= hi;
    if !(ok(o.target_cm, -20.0, 20.0) && ok(o.prepare_s, 0.04, 60.0) && ok(o.transfer_s, 0.08, 60.0) && ok(o.rise_s, 0.04, 60.0)) {
        return;
    }
    if !(ok(o.lag_s, 0.0, o.transfer_s - 0.05) && ok(o.lead_in_s, 0.04, 60.0) && (1..=1000).contains(&o.fps) && o.key_every > 0) {
        return;
    }
    r.planner.target_com_x_m = o.target_cm / 100.0;
    r.planner.tuck_feet = o.tuck;
    if !o.arms {
        r.planner.arms_posture.clear();
    }
    r.planner.prepare_s = o.prepare_s;
    r.planner.transfer_s = o.transfer_s;
    r.planner.ankle_lag_s = o.lag_s;
    r.planner.rise_s = o.rise_s;
    r.planner.rise_waypoints = u32::from(o.waypoints % 51);
    r.fps = u32::from(o.fps);
    r.key_every_frames = u32::from(o.key_every);
    r.lead_in_s = o.lead_in_s.max(1.0 / f64::from(o.fps));
    for (j, v) in o.pose.iter().take(8) {
        let joint = &r.model.joints[usize::from(*j) % r.model.joints.len()];
        if joint.limits.contains(*v) {
            r.pose_overrides.push((joint.name.clone(), *v));
        }
    }
    if let Ok(c) = stsc::compile(&r) {
        for curve in &c.timeline.curves {
            let joint = r.robot.joint(&curve.joint).expect("only the robot's joints are emitted");
            for k in &curve.keys {
                assert!(joint.limits.contains(k.value), "{} = {} beyond its limits", curve.joint, k.value);
            }
        }
    }
});
