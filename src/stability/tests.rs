//! Tests of the check.

use nalgebra::Vector3;

use super::polygon::{convex_hull, x_extent};
use super::*;
use crate::robot::dynamics::{Dynamics, MAX_DIFFERENCE_STEP_S, Snapshot};
use crate::robot::kinematics::Body;
use crate::timeline::{Curve, CurveUnit, Handle, Interpolation, Key};

fn hold(joint: &str, value: f64, until: f64) -> Curve {
    let key = |t: f64| Key {
        time_s: t,
        value,
        left: Handle::flat(Interpolation::Bezier, -t / 3.0),
        right: Handle::flat(Interpolation::Bezier, 0.0),
    };
    Curve { joint: joint.into(), unit: CurveUnit::Radian, muted: false, keys: vec![key(0.04), key(until)] }
}

#[test]
fn support_polygon_of_flat_feet_matches_the_model() {
    // nao-model.md section 2: x in [-50, +110] mm, y in [-100, +100] mm.
    let nao = Robot::nao_v5();
    let body = Body::new(&nao, &Pose::zeros(&nao));
    let poly = support_polygon(&nao, &body);
    let xs: Vec<f64> = poly.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = poly.iter().map(|p| p[1]).collect();
    let min = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((min(&xs) + 0.050).abs() < 1e-9 && (max(&xs) - 0.110).abs() < 1e-9, "{xs:?}");
    assert!((min(&ys) + 0.100).abs() < 1e-9 && (max(&ys) - 0.100).abs() < 1e-9, "{ys:?}");
    assert!((signed_distance(&poly, [0.0, 0.0]) - 0.050).abs() < 1e-9, "50 mm to the heel edge");
    assert!((signed_distance(&poly, [-0.06, 0.0]) + 0.010).abs() < 1e-9, "10 mm behind the heels");
}

#[test]
fn the_hull_holds_every_point_and_turns_left() {
    // Deterministic pseudo-random point sets.
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for n in [3usize, 4, 8, 20] {
        for _ in 0..50 {
            let points: Vec<[f64; 2]> = (0..n).map(|_| [next(), next()]).collect();
            let hull = convex_hull(points.clone());
            assert!(hull.len() >= 3 && hull.len() <= n);
            for w in 0..hull.len() {
                let (a, b, c) = (hull[w], hull[(w + 1) % hull.len()], hull[(w + 2) % hull.len()]);
                let turn = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                assert!(turn > 0.0, "the hull turns left at every corner");
            }
            for p in &points {
                assert!(signed_distance(&hull, *p) >= -1e-12, "{p:?} outside the hull of its own set");
            }
        }
    }
}

#[test]
fn every_samples_zmp_is_the_dynamics_of_the_poses_around_it() {
    // Standing, the head nodding, an arm swinging and the knees bending:
    // each sample's exact ZMP must be what the dynamics give from the
    // poses 5 ms before and after it, computed afresh (a shortcut that
    // carried one sample's angular velocity into the next once doubled
    // every link's spin term).
    let nao = Robot::nao_v5();
    let swing = |joint: &str, values: &[f64]| {
        let mut c = hold(joint, values[0], 0.2 * (values.len() - 1) as f64 + 0.04);
        c.keys = values
            .iter()
            .enumerate()
            .map(|(i, &value)| Key {
                time_s: 0.04 + 0.2 * i as f64,
                value,
                left: Handle::flat(Interpolation::Bezier, -0.2 / 3.0),
                right: Handle::flat(Interpolation::Bezier, 0.2 / 3.0),
            })
            .collect();
        c
    };
    let timeline = Timeline {
        fps: 25,
        start_frame: 0,
        curves: vec![
            swing("HeadPitch", &[0.0, 0.4, -0.4, 0.4, 0.0]),
            swing("LShoulderPitch", &[1.4, 0.2, 1.4, 0.2, 1.4]),
            swing("LKneePitch", &[0.0, 0.5, 0.2, 0.5, 0.0]),
            swing("RKneePitch", &[0.0, 0.5, 0.2, 0.5, 0.0]),
            swing("LAnklePitch", &[0.0, -0.25, -0.1, -0.25, 0.0]),
            swing("RAnklePitch", &[0.0, -0.25, -0.1, -0.25, 0.0]),
        ],
    };
    let report = check(&nao, &timeline, &CheckOptions::default());
    let h = MAX_DIFFERENCE_STEP_S;
    let snap = |t: f64| Snapshot::of(&nao, &pose_at(&nao, &timeline, t));
    let mut dynamics = Dynamics::new(&nao);
    let mut spin = 0.0f64;
    for s in &report.samples {
        let (before, at, after) = (snap(s.time_s - h), snap(s.time_s), snap(s.time_s + h));
        dynamics.compute([&before, &at, &after], [Vector3::zeros(); 3], h);
        let [x, y] = dynamics.zmp_m().expect("the floor pushes up");
        assert!(
            (s.zmp_m[0] - x).abs() < 1e-9 && (s.zmp_m[1] - y).abs() < 1e-9,
            "at {:.2} s the check's ZMP {:?} against ({x}, {y})",
            s.time_s,
            s.zmp_m
        );
        spin = spin.max(dynamics.spin_rate_n_m.y.abs() / dynamics.total.force_n.z);
    }
    assert!(spin > 1e-4, "the spin terms move the ZMP by {spin} m: the test would not see them");
}

#[test]
fn zmp_of_a_body_at_rest_is_its_com() {
    let nao = Robot::nao_v5();
    let timeline =
        Timeline { fps: 25, start_frame: 0, curves: vec![hold("LKneePitch", 0.3, 1.0), hold("RKneePitch", 0.3, 1.0)] };
    let report = check(&nao, &timeline, &CheckOptions::default());
    assert!(report.samples.len() > 90);
    for s in &report.samples {
        assert!((s.cop_m[0] - s.com_m[0]).abs() < 1e-12 && (s.cop_m[1] - s.com_m[1]).abs() < 1e-12);
    }
}

#[test]
fn samples_carry_the_polygon_extent_and_pose_at_replays_them() {
    let nao = Robot::nao_v5();
    let mut knee = hold("LKneePitch", 0.1, 1.0);
    knee.keys[1].value = 0.6;
    let timeline = Timeline { fps: 25, start_frame: 0, curves: vec![knee, hold("RKneePitch", 0.1, 1.0)] };
    let report = check(&nao, &timeline, &CheckOptions::default());
    let s = report.samples[50];
    // The extent is that of the hull of both soles, wherever FK puts them.
    let body = Body::new(&nao, &pose_at(&nao, &timeline, s.time_s));
    let poly = support_polygon(&nao, &body);
    // (The check computes its frames in the ground frame directly: the
    // same numbers to rounding.)
    let [lo, hi] = x_extent(&poly);
    assert!((s.support_x_m[0] - lo).abs() < 1e-12 && (s.support_x_m[1] - hi).abs() < 1e-12);
    assert!(s.support_x_m[0] < s.support_x_m[1]);
    assert!((body.com_m.x - s.com_m[0]).abs() < 1e-15 && (body.com_m.z - s.com_m[2]).abs() < 1e-15);
    assert_eq!(pose_at(&nao, &timeline, 0.0), pose_at(&nao, &timeline, 0.04), "holds before the first key");
    let flat = Body::new(&nao, &Pose::zeros(&nao));
    let [lo, hi] = x_extent(&support_polygon(&nao, &flat));
    assert!((lo + 0.05).abs() < 1e-9 && (hi - 0.11).abs() < 1e-9, "{lo} {hi}");
    assert_eq!(x_extent(&[]), [0.0, 0.0]);
}

#[test]
fn upright_standing_is_judged_by_its_final_region() {
    // Straight legs, the rest in StandInit; the ankles tilt the body.
    let nao = Robot::nao_v5();
    let standing = |ankle: f64| Timeline {
        fps: 25,
        start_frame: 0,
        curves: ["LKneePitch", "RKneePitch", "LHipPitch", "RHipPitch", "LAnklePitch", "RAnklePitch"]
            .iter()
            .map(|j| hold(j, if j.contains("Ankle") { ankle } else { 0.0 }, 1.0))
            .collect(),
    };
    let upright = check(&nao, &standing(0.0), &CheckOptions::default());
    assert_eq!(upright.chair_height_m, None, "a standing start has no chair");
    let x = upright.final_cop_x_m;
    assert!(x.abs() < 0.02, "straight legs put the CoM in the Middle region, got {x}");
    assert_eq!(upright.verdict, Verdict::Stands, "{}", upright.reason);
    let leaning = check(&nao, &standing(-0.15), &CheckOptions::default());
    assert!(leaning.final_cop_x_m > 0.02, "leaning forward 8.6 deg: {}", leaning.final_cop_x_m);
    assert_eq!(leaning.final_region, Region::Front);
    assert_eq!(leaning.verdict, Verdict::Halfway, "{}", leaning.reason);
    assert!(leaning.reason.contains("Front"));
    // Leaning so far that the CoP leaves the polygon is a fall.
    let falling = check(&nao, &standing(-0.55), &CheckOptions::default());
    assert_eq!(falling.verdict, Verdict::Infeasible, "{}", falling.reason);
    assert!(falling.reason.contains("tip forwards"), "{}", falling.reason);
}

#[test]
fn one_bent_knee_lifts_a_foot() {
    let nao = Robot::nao_v5();
    let legs = |knee_l: f64, knee_r: f64| Timeline {
        fps: 25,
        start_frame: 0,
        curves: vec![hold("LKneePitch", knee_l, 1.0), hold("RKneePitch", knee_r, 1.0)],
    };
    let level = check(&nao, &legs(0.3, 0.3), &CheckOptions::default());
    assert!(level.violations.iter().all(|v| v.rule != Rule::FootOffFloor), "{:?}", level.violations);
    let lifted = check(&nao, &legs(0.0, 0.6), &CheckOptions::default());
    let v = lifted.violations.iter().find(|v| v.rule == Rule::FootOffFloor).expect("a foot is off the floor");
    assert!(v.worst_value > 0.005, "{v:?}");
    assert_eq!(lifted.verdict, Verdict::Infeasible);
}

#[test]
fn limits_and_speeds_are_violations() {
    let nao = Robot::nao_v5();
    let mut fast = hold("LKneePitch", 0.2, 1.0);
    fast.keys[1].value = 2.5; // beyond 121 deg, and 2.3 rad in 0.96 s is fine speed-wise
    let mut whip = hold("HeadYaw", 0.0, 0.2);
    whip.keys[1].value = 1.9; // 1.9 rad in 0.16 s: faster than 8.27 rad/s
    let timeline = Timeline { fps: 25, start_frame: 0, curves: vec![fast, whip, hold("Tail", 0.0, 1.0)] };
    let report = check(&nao, &timeline, &CheckOptions::default());
    let rules: Vec<Rule> = report.violations.iter().map(|v| v.rule).collect();
    assert!(
        rules.contains(&Rule::JointLimit)
            && rules.contains(&Rule::VelocityLimit)
            && rules.contains(&Rule::UnknownJoint),
        "{rules:?}"
    );
    assert_eq!(report.verdict, Verdict::Infeasible);
    let knee = report.violations.iter().find(|v| v.rule == Rule::JointLimit).unwrap();
    assert_eq!(knee.joint.as_deref(), Some("LKneePitch"));
    assert!((knee.worst_value - 2.5).abs() < 1e-9 && (knee.limit - 2.11255).abs() < 1e-6);
}
