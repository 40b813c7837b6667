//! Property tests of the compiler over chair heights, poses and options:
//! no panic, every emitted angle within its limits, strictly increasing
//! times from one frame on, cubic boundary conditions, and keys that
//! reproduce the planned cubics as ALMotion evaluates them.

use crate::common;

use common::splice;
use proptest::prelude::*;
use stsc::robot::Robot;
use stsc::stages::phase_plan::{Motion, PhaseSet};
use stsc::stages::seated_pose::reachable_chair_heights;
use stsc::{CompileRequest, Error, compile};

fn request(paper: bool, chair_cm: f64, sit: bool, transfer: bool) -> CompileRequest {
    let model = if paper { Robot::paper() } else { Robot::nao_v5() };
    let mut r = CompileRequest::new(model, chair_cm / 100.0);
    r.motion = if sit { Motion::Sit } else { Motion::Stand };
    r.phases = if transfer { PhaseSet::Transfer } else { PhaseSet::All };
    r
}

/// Joints a user might set in a pose file, with a fraction of their range.
fn overrides(robot: &Robot, picks: &[(usize, f64)]) -> Vec<(String, f64)> {
    picks
        .iter()
        .map(|&(i, f)| {
            let j = &robot.joints[i % robot.joints.len()];
            (j.name.clone(), j.limits.lower + f * (j.limits.upper - j.limits.lower))
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn compiled_motions_respect_limits_grid_and_plan(
        paper in any::<bool>(),
        chair_cm in 3.0f64..25.0,
        sit in any::<bool>(),
        transfer in any::<bool>(),
        picks in proptest::collection::vec((0usize..26, 0.0f64..=1.0), 0..4),
        key_every in 1u32..8,
        fps in prop_oneof![Just(25u32), Just(15), Just(50)],
    ) {
        let mut req = request(paper, chair_cm, sit, transfer);
        req.pose_overrides = overrides(&req.model, &picks);
        req.key_every_frames = key_every;
        req.fps = fps;
        let robot = Robot::nao_v5();
        // Plans are for the lowest seat the height's tolerance allows.
        let (low, high) = reachable_chair_heights(&req.model, &req.planner);
        let (low, high) = (low + req.chair.height_tolerance_m, high + req.chair.height_tolerance_m);
        let compiled = match compile(&req) {
            Ok(c) => c,
            Err(Error::Usage(msg)) => {
                // Only unreachable chairs are refused.
                prop_assert!(chair_cm / 100.0 < low || chair_cm / 100.0 > high, "refused a reachable chair: {msg}");
                return Ok(());
            }
            Err(e) => return Err(TestCaseError::fail(format!("unexpected error: {e}"))),
        };
        prop_assert!(chair_cm / 100.0 >= low && chair_cm / 100.0 <= high);
        let frame = 1.0 / f64::from(fps);
        for curve in &compiled.timeline.curves {
            let joint = robot.joint(&curve.joint).expect("only NAO joints are emitted");
            prop_assert!(!curve.keys.is_empty());
            prop_assert!(curve.keys[0].time_s >= frame - 1e-12, "{}: first key at {}", curve.joint, curve.keys[0].time_s);
            for w in curve.keys.windows(2) {
                prop_assert!(w[1].time_s > w[0].time_s, "{}: times not increasing", curve.joint);
            }
            for k in &curve.keys {
                // On the frame grid.
                let f = k.time_s * f64::from(fps);
                prop_assert!((f - f.round()).abs() < 1e-9, "{} key at {} s is off the grid", curve.joint, k.time_s);
                prop_assert!(joint.limits.contains(k.value), "{} = {} outside {:?}", curve.joint, k.value, joint.limits);
            }
            // Dense evaluation stays within limits too (no overshoot between
            // keys); 1e-12 rad allows for the rounding of the Bezier
            // arithmetic when a key sits exactly on a limit (the paper model
            // has no margin).
            let end = curve.keys.last().unwrap().time_s;
            for i in 0..=200 {
                let v = curve.evaluate(end * f64::from(i) / 200.0);
                let inside = v >= joint.limits.lower - 1e-12 && v <= joint.limits.upper + 1e-12;
                prop_assert!(inside, "{} evaluates to {} outside {:?}", curve.joint, v, joint.limits);
            }
        }
        // Cubic boundary conditions and continuity of every trajectory, and
        // the emitted keys reproduce it within 1e-9 rad.
        for traj in &compiled.trajectories {
            let curve = compiled.timeline.curve(&traj.joint).expect("every trajectory is emitted");
            for (i, seg) in traj.segments.iter().enumerate() {
                prop_assert!((seg.value(seg.t0_s) - seg.y0).abs() < 1e-12);
                prop_assert!((seg.value(seg.t1_s) - seg.y1).abs() < 1e-9);
                prop_assert!((seg.velocity(seg.t0_s) - seg.v0).abs() < 1e-9);
                prop_assert!((seg.velocity(seg.t1_s) - seg.v1).abs() < 1e-7);
                if let Some(next) = traj.segments.get(i + 1) {
                    prop_assert_eq!(seg.t1_s, next.t0_s);
                    prop_assert_eq!(seg.y1, next.y0);
                    prop_assert_eq!(seg.v1, next.v0);
                }
                for j in 0..=40 {
                    let t = seg.t0_s + (seg.t1_s - seg.t0_s) * f64::from(j) / 40.0;
                    let (planned, played) = (seg.value(t), curve.evaluate(t));
                    prop_assert!((planned - played).abs() < 1e-9, "{} at {t}: plan {planned}, keys {played}", traj.joint);
                }
            }
        }
    }
}

#[test]
fn emitted_keys_reproduce_the_plan_densely() {
    // The 1e-9 rad requirement, evaluated every millisecond.
    for (paper, sit) in [(false, false), (true, false), (false, true)] {
        let compiled = compile(&request(paper, 11.0, sit, false)).unwrap();
        let mut worst: f64 = 0.0;
        for traj in &compiled.trajectories {
            let curve = compiled.timeline.curve(&traj.joint).unwrap();
            let end = traj.segments.last().unwrap().t1_s;
            for i in 0..=(end * 1000.0) as usize {
                let t = i as f64 / 1000.0;
                worst = worst.max((traj.value(t) - curve.evaluate(t)).abs());
            }
        }
        assert!(worst < 1e-9, "paper {paper}, sit {sit}: worst difference {worst:e} rad");
    }
}

/// Decimal text as `.xar` files and hand edits hold it.
fn decimal_text() -> impl Strategy<Value = String> {
    prop_oneof![
        // Choregraphe's own `%g` output of any finite value.
        any::<f64>().prop_filter("finite", |x| x.is_finite()).prop_map(stsc::number::format_xar),
        // Shortest round-trip text of any finite value.
        any::<f64>().prop_filter("finite", |x| x.is_finite()).prop_map(|x| x.to_string()),
        // Digit strings around the 15-digit fast path, with sign and point.
        ("[+-]?", "[0-9]{0,18}", proptest::option::of("[0-9]{0,18}"))
            .prop_map(|(sign, int, frac)| format!("{sign}{int}{}", frac.map_or(String::new(), |f| format!(".{f}")))),
        // Anything short, to exercise refusals.
        "[ 0-9eE.+\\-a-z]{0,12}",
    ]
}

proptest! {
    /// The fast decimal parser agrees bit for bit with the standard library
    /// on every finite number and refuses everything else.
    #[test]
    fn decimals_parse_like_the_standard_library(text in decimal_text()) {
        let ours = stsc::number::parse_decimal(&text);
        let trimmed = text.trim();
        let alphabetic = trimmed.bytes().any(|b| b.is_ascii_alphabetic() && b != b'e' && b != b'E');
        let std = if alphabetic { None } else { trimmed.parse::<f64>().ok().filter(|x| x.is_finite()) };
        prop_assert_eq!(ours.map(f64::to_bits), std.map(f64::to_bits), "{:?}", text);
    }
}

/// What an error must look like: one line, naming the file first.
fn one_line<T>(result: Result<T, Error>, origin: &str) -> Result<(), TestCaseError> {
    if let Err(e) = result {
        let text = e.to_string();
        prop_assert!(!text.contains('\n'), "{}", text);
        prop_assert!(text.starts_with(origin), "{}", text);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The pose and robot parsers (the fuzz targets `read_pose` and
    /// `read_robot` in CI's short form) answer arbitrary and mangled text
    /// with a motion or a one-line error, never a panic.
    #[test]
    fn pose_and_robot_parsers_never_panic(
        text in ".{0,300}",
        at in 0.0..1.0f64,
        cut in 0usize..30,
        noise in "[\\[\\]{}=\",.:0-9a-zA-Z\n #-]{0,20}",
    ) {
        let robot = Robot::nao_v5();
        let pose_toml = "unit = \"deg\"\nLKneePitch = 90\nRKneePitch = 90.0\nLHipPitch = -80\n";
        let pose_json = "{\"unit\": \"rad\", \"LKneePitch\": 1.5, \"RHipPitch\": -1.2}";
        for candidate in [text.clone(), splice(pose_toml, at, cut, &noise)] {
            one_line(stsc::pose::parse_toml(&candidate, "p.toml", &robot), "p.toml")?;
        }
        for candidate in [text.clone(), splice(pose_json, at, cut, &noise)] {
            one_line(stsc::pose::parse_json(&candidate, "p.json", &robot), "p.json")?;
        }
        let robot_file = include_str!("../../robots/nao-v5.toml");
        for candidate in [text.clone(), splice(robot_file, at, cut, &noise)] {
            if let Ok(r) = Robot::from_toml(&candidate, "r.toml") {
                // A description that parses must also compile or refuse.
                let _ = compile(&CompileRequest::new(r, 0.11));
            } else {
                one_line(Robot::from_toml(&candidate, "r.toml"), "r.toml")?;
            }
        }
    }

    /// Arbitrary bytes as an archive (`.crg`, `.cbl`): an error, never a
    /// panic.
    #[test]
    fn archive_reader_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        one_line(stsc::read::archive::read_archive(&bytes, "a.crg"), "a.crg")?;
    }
}
