//! Inputs shared by `benches/pipeline.rs` and `examples/profile.rs` (the
//! same timeline and `.xar` are benchmarked with criterion and counted with
//! callgrind).

use stsc::robot::Robot;
use stsc::timeline::{Curve, Handle, Interpolation, Key, Timeline};

/// A 10 s whole-body timeline: every NAO joint has a curve with a key every
/// 0.2 s and Choregraphe-style handles. With `symmetric_legs` the legs move
/// as stsc's motions and most NAO motions do: both legs' pitch joints
/// together, rolls and HipYawPitch holding (so the feet keep their
/// placement against each other); without it every joint moves on its own,
/// feet included.
pub fn ten_second_timeline(robot: &Robot, symmetric_legs: bool) -> Timeline {
    let curves = robot
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let name = joint.name.as_str();
            // Symmetric legs: the right leg takes the left's range.
            let twin = robot.joint(&name.replacen('R', "L", 1)).filter(|_| symmetric_legs && name.starts_with('R'));
            let limits = twin.unwrap_or(joint).limits;
            let (lo, hi) = (limits.lower, limits.upper);
            let mid = 0.5 * (lo + hi);
            let leg = ["Hip", "Knee", "Ankle"].iter().any(|p| name.contains(p));
            let holds = symmetric_legs && leg && !name.contains("Pitch") || symmetric_legs && name.contains("YawPitch");
            // The same phase for both legs' pitch joints.
            let phase = if symmetric_legs && leg { name[1..].len() as f64 } else { j as f64 };
            let amp = if holds { 0.0 } else { 0.1 * (hi - lo) };
            let keys = (1..=50)
                .map(|k| {
                    let t = f64::from(k) * 0.2;
                    Key {
                        time_s: t,
                        // Holding leg joints stand at 0, feet flat and parallel.
                        value: if holds { 0.0 } else { mid + amp * (t * 1.3 + phase).sin() },
                        left: Handle { interpolation: Interpolation::Bezier, dt_s: -0.2 / 3.0, dv: 0.0 },
                        right: Handle { interpolation: Interpolation::Bezier, dt_s: 0.2 / 3.0, dv: 0.0 },
                    }
                })
                .collect();
            Curve { joint: joint.name.clone(), unit: joint.unit, muted: false, keys }
        })
        .collect();
    Timeline { fps: 25, start_frame: 0, curves }
}

/// A `.xar` of about `bytes` bytes: a standard Timeline box with many keys,
/// written by stsc's own writer. It is also left in
/// `target/bench-data/bench.xar` for `scripts/xar-parse-compare.sh`.
pub fn big_xar(bytes: usize) -> String {
    let robot = Robot::nao_v5();
    let with_keys = |frames: usize| {
        let mut tl = ten_second_timeline(&robot, false);
        for curve in &mut tl.curves {
            let limits = robot.joint(&curve.joint).unwrap().limits;
            let (lo, hi) = (limits.lower, limits.upper);
            curve.keys = (1..=frames)
                .map(|f| {
                    let t = f as f64 / 25.0;
                    Key {
                        time_s: t,
                        value: 0.5 * (lo + hi) + 0.1 * (hi - lo) * (t * 0.7).sin(),
                        left: Handle { interpolation: Interpolation::Bezier, dt_s: -1.0 / 75.0, dv: 0.0 },
                        right: Handle { interpolation: Interpolation::Bezier, dt_s: 1.0 / 75.0, dv: 0.0 },
                    }
                })
                .collect();
        }
        stsc::emit::xar::write(&tl, &stsc::emit::xar::XarOptions::default()).unwrap()
    };
    // Keys on every frame for long enough to reach the size: measure the
    // bytes per frame once, then scale.
    let probe = with_keys(100);
    let per_frame = (probe.len() - with_keys(0).len()) as f64 / 100.0;
    let xar = with_keys(((bytes as f64 - with_keys(0).len() as f64) / per_frame).round() as usize);
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-data");
    if std::fs::create_dir_all(&dir).is_ok() {
        let _ = std::fs::write(dir.join("bench.xar"), &xar);
    }
    xar
}
