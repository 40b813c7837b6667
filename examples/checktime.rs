//! Scratch timing harness (not committed).
use stsc::robot::Robot;
use stsc::stability::{CheckOptions, check};
use stsc::timeline::{Curve, Handle, Interpolation, Key, Timeline};

fn ten_second_timeline(robot: &Robot, symmetric_legs: bool) -> Timeline {
    let curves = robot.joints.iter().enumerate().map(|(j, joint)| {
        let name = joint.name.as_str();
        let twin = robot.joint(&name.replacen('R', "L", 1)).filter(|_| symmetric_legs && name.starts_with('R'));
        let limits = twin.unwrap_or(joint).limits;
        let (lo, hi) = (limits.lower, limits.upper);
        let mid = 0.5 * (lo + hi);
        let leg = ["Hip", "Knee", "Ankle"].iter().any(|p| name.contains(p));
        let holds = symmetric_legs && leg && !name.contains("Pitch") || symmetric_legs && name.contains("YawPitch");
        let phase = if symmetric_legs && leg { name[1..].len() as f64 } else { j as f64 };
        let amp = if holds { 0.0 } else { 0.1 * (hi - lo) };
        let keys = (1..=50).map(|k| {
            let t = f64::from(k) * 0.2;
            Key { time_s: t, value: if holds { 0.0 } else { mid + amp * (t * 1.3 + phase).sin() },
                left: Handle { interpolation: Interpolation::Bezier, dt_s: -0.2 / 3.0, dv: 0.0 },
                right: Handle { interpolation: Interpolation::Bezier, dt_s: 0.2 / 3.0, dv: 0.0 } }
        }).collect();
        Curve { joint: joint.name.clone(), unit: joint.unit, muted: false, keys }
    }).collect();
    Timeline { fps: 25, start_frame: 0, curves }
}

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(500);
    let nao = Robot::nao_v5();
    let options = CheckOptions { chair_height_m: Some(0.11), ..CheckOptions::default() };
    let tl = ten_second_timeline(&nao, true);
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for _ in 0..n {
        let t0 = std::time::Instant::now();
        let r = check(&nao, std::hint::black_box(&tl), &options);
        best = best.min(t0.elapsed().as_secs_f64());
        sink += r.samples.len() as f64;
    }
    println!("best {:.3} ms over {n} ({sink})", best * 1000.0);
}
