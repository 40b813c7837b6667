//! The physics check: the rigid-body NAO on a rigid chair.
//!
//! Each simulation takes a fraction of a second in release and a few seconds
//! in the dev profile (whose dependencies, rapier among them, are built at
//! opt-level 2); `cargo test --release --test suite simulate::` is the quick way.

use crate::common;

use stsc::pose::Pose;
use stsc::robot::Robot;
use stsc::robot::kinematics::Body;
use stsc::simulate::{
    Chair, ChairStyle, FallDirection, SimOptions, SimReport, SimSample, SimVerdict, hold_timeline, simulate, start_pose,
};
use stsc::stability::Verdict;
use stsc::{CompileRequest, compile};

fn standinit(robot: &Robot) -> Pose {
    let mut pose = Pose::zeros(robot);
    pose.apply(robot.posture("standinit").expect("nao-v5 has standinit"));
    pose
}

fn no_chair(settle_s: f64, hold_s: f64) -> SimOptions {
    SimOptions { chair: None, settle_s, hold_s, ..SimOptions::default() }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The largest distance any of the hips and soles moves from where it is in
/// `first`.
fn largest_travel(samples: &[SimSample], first: &SimSample) -> f64 {
    samples
        .iter()
        .map(|s| {
            distance(s.hip_m, first.hip_m)
                .max(distance(s.sole_m[0], first.sole_m[0]))
                .max(distance(s.sole_m[1], first.sole_m[1]))
        })
        .fold(0.0, f64::max)
}

fn weight_n(report: &SimReport) -> f64 {
    report.mass_kg * stsc::stability::GRAVITY_M_S2
}

#[test]
fn the_simulated_mass_is_the_descriptions() {
    let robot = Robot::nao_v5();
    let report = simulate(&robot, &hold_timeline(&robot, &standinit(&robot), 0.1), &no_chair(0.0, 0.0)).unwrap();
    assert!(
        (report.mass_kg - robot.total_mass_kg()).abs() < 1e-9,
        "{} kg simulated, {} kg described",
        report.mass_kg,
        robot.total_mass_kg()
    );
    let massive = robot.links.iter().filter(|l| l.mass_kg > 0.0).count();
    assert_eq!(report.bodies, massive, "one body per link with mass");
    // Every joint between two massive links is simulated, and all but the
    // coupled RHipYawPitch have a motor.
    let joints = robot.joints.iter().filter(|j| robot.links[j.child].mass_kg > 0.0).count();
    assert_eq!(report.joints, joints);
    assert_eq!(report.motors, joints - 1);
}

#[test]
fn the_multibody_starts_in_the_first_pose() {
    // A seated pose (hips on the seat, so nothing moves much in 10 ms):
    // the simulated hips and head are where stsc's forward kinematics puts
    // them, so the joint axes, origins and signs agree.
    let robot = Robot::nao_v5();
    let compiled = compile(&CompileRequest::new(Robot::nao_v5(), 0.105)).unwrap();
    let timeline = hold_timeline(&robot, &compiled.seated_pose.pose, 0.5);
    // On the seat the pose was derived for (the lowest the tolerance allows).
    let seat = compiled.seated_pose.chair_height_m;
    let options = SimOptions { settle_s: 0.0, hold_s: 0.0, ..SimOptions::with_chair(ChairStyle::Stool, seat) };
    let report = simulate(&robot, &timeline, &options).unwrap();
    let body = Body::new(&robot, &start_pose(&robot, &timeline));
    let first = &report.samples[0];
    let hip = body.hip_m(&robot);
    let head = body.head_top_m(&robot);
    assert!(distance(first.hip_m, [hip.x, hip.y, hip.z]) < 0.002, "hip {:?} vs {hip}", first.hip_m);
    assert!((first.head_top_z_m - head.z).abs() < 0.002, "head {} vs {}", first.head_top_z_m, head.z);
    for (k, (t, a)) in first.target_rad.iter().zip(&first.actual_rad).enumerate() {
        assert!((t - a).abs() < 0.02, "{}: target {t}, angle {a}", report.joint_names[k]);
    }
}

#[test]
fn the_seated_pose_stays_put_for_two_seconds() {
    let robot = Robot::nao_v5();
    for h in [0.10, 0.11] {
        let compiled = compile(&CompileRequest::new(Robot::nao_v5(), h)).unwrap();
        let timeline = hold_timeline(&robot, &compiled.seated_pose.pose, 2.0);
        let seat = compiled.seated_pose.chair_height_m;
        let options = SimOptions { settle_s: 0.0, hold_s: 0.0, ..SimOptions::with_chair(ChairStyle::Stool, seat) };
        let report = simulate(&robot, &timeline, &options).unwrap();
        assert_eq!(report.verdict, SimVerdict::StillSeated, "{h}: {}", report.reason);
        assert!(
            report.start_lift_m.abs() < 1e-12,
            "the derived pose sits on the seat to rounding: {}",
            report.start_lift_m
        );
        let first = &report.samples[0];
        let travel = largest_travel(&report.samples, first);
        assert!(travel < 0.005, "{h}: the hips or feet moved {:.2} mm", travel * 1000.0);
        assert!(report.samples.iter().all(|s| s.on_seat), "{h}: the hips stay on the seat");
    }
}

/// A seat lower than the pose's: NAO starts resting on it and on its heels,
/// tilted back, even when a toe of the seated pose is a little in the floor
/// (the lift clear of the floor first, then the tilt: a robot left hovering
/// over the seat dropped onto it and, in most trials, fell off backwards).
#[test]
fn a_lower_seat_tilts_nao_back_onto_it_after_any_lift() {
    let robot = Robot::nao_v5();
    let compiled = compile(&CompileRequest::new(Robot::nao_v5(), 0.11)).unwrap();
    let timeline = hold_timeline(&robot, &compiled.seated_pose.pose, 1.0);
    let seat = compiled.seated_pose.chair_height_m - 0.008;
    let mut options = SimOptions { settle_s: 0.0, hold_s: 0.0, ..SimOptions::with_chair(ChairStyle::Stool, seat) };
    let ankle = robot.joint_index("LAnklePitch").unwrap();
    options.start_offsets_rad = vec![0.0; robot.joints.len()];
    // Toes down: the left toe starts in the floor.
    options.start_offsets_rad[ankle] = 0.03;
    let report = simulate(&robot, &timeline, &options).unwrap();
    assert!(report.start_lift_m > 0.0005, "a toe in the floor lifts NAO: {} m", report.start_lift_m);
    assert!(report.start_tilt_rad > 0.0, "and the lower seat still tilts it back: {} rad", report.start_tilt_rad);
    assert!(report.start_tilt_rad < 0.3, "{} rad", report.start_tilt_rad);
    assert!(report.samples[0].on_seat, "the hips start on the seat");
    assert_eq!(report.verdict, SimVerdict::StillSeated, "{}", report.reason);
}

#[test]
fn standinit_stays_standing_for_five_seconds() {
    let robot = Robot::nao_v5();
    let report = simulate(&robot, &hold_timeline(&robot, &standinit(&robot), 5.0), &no_chair(0.5, 0.0)).unwrap();
    assert_eq!(report.verdict, SimVerdict::Stood, "{}", report.reason);
    assert!(report.fall.is_none());
    let first = &report.samples[0];
    let last = report.samples.last().unwrap();
    assert!(last.time_s >= 4.99, "the whole 5 s were simulated, ended at {}", last.time_s);
    assert!((last.hip_m[2] - first.hip_m[2]).abs() < 0.005, "hips {} -> {}", first.hip_m[2], last.hip_m[2]);
    assert!(largest_travel(&report.samples, first) < 0.005);
    // At rest the floor carries the whole weight, under the feet.
    let carried = last.sole_force_n[0] + last.sole_force_n[1];
    assert!((carried - weight_n(&report)).abs() < 0.02 * weight_n(&report), "{carried} N of {}", weight_n(&report));
    let cop = last.cop_x_feet_m.expect("the soles carry the weight");
    assert!((cop - last.com_x_feet_m).abs() < 0.005, "CoP {cop} under the CoM {}", last.com_x_feet_m);
}

/// Straight legs, StandInit arms, the ankles tilting the body so that the
/// CoM is `com_x` in front of the ankles.
fn leaning(robot: &Robot, com_x: f64) -> Pose {
    let base = standinit(robot);
    let with_ankle = |a: f64| {
        let mut p = base.clone();
        for (name, v) in [
            ("LHipPitch", 0.0),
            ("RHipPitch", 0.0),
            ("LKneePitch", 0.0),
            ("RKneePitch", 0.0),
            ("LAnklePitch", a),
            ("RAnklePitch", a),
        ] {
            p.set(robot.joint_index(name).unwrap(), v);
        }
        p
    };
    let x = |a: f64| Body::new(robot, &with_ankle(a)).com_m.x - com_x;
    // AnklePitch > 0 tilts the body back: bisection on [-0.6, 0.6].
    let (mut lo, mut hi) = (-0.6, 0.6);
    assert!(x(lo) > 0.0 && x(hi) < 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if x(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    with_ankle(0.5 * (lo + hi))
}

#[test]
fn a_com_behind_the_heels_falls_backwards() {
    let robot = Robot::nao_v5();
    let behind = -(robot.sole.back_m + 0.03);
    let report = simulate(&robot, &hold_timeline(&robot, &leaning(&robot, behind), 3.0), &no_chair(0.0, 0.0)).unwrap();
    assert_eq!(report.verdict, SimVerdict::Fell, "{}", report.reason);
    let fall = report.fall.unwrap();
    assert_eq!(fall.direction, FallDirection::Backwards, "{fall:?}");
    assert!(fall.time_s < 2.0, "a body that far out of balance falls quickly: {fall:?}");
    // The same straight body with its CoM over the feet does not fall.
    let over = simulate(&robot, &hold_timeline(&robot, &leaning(&robot, 0.02), 3.0), &no_chair(0.0, 0.0)).unwrap();
    assert_eq!(over.verdict, SimVerdict::Stood, "{}", over.reason);
}

/// A curve through `points` (time, value), one cubic with zero end slopes
/// per segment (Eq. 9; handles a third of the interval long and flat).

#[test]
fn a_naive_lean_then_extend_motion_falls_back_onto_the_seat() {
    // From the seated pose on a 10 cm seat: lean forward to the hip limit,
    // then extend hip, knee and ankle to StandInit. No foot tuck, no arms.
    let robot = Robot::nao_v5();
    let h = 0.10;
    let compiled = compile(&CompileRequest::new(Robot::nao_v5(), h)).unwrap();
    let seated = &compiled.seated_pose.pose;
    let (timeline, t1) = common::naive_lean_then_extend(&robot, seated);
    let report = simulate(&robot, &timeline, &SimOptions::with_chair(ChairStyle::Stool, h)).unwrap();
    println!("naive motion on a {h} m seat: {} ({}), CoM x {:?}", report.verdict.name(), report.reason, report.com_x_m);
    assert_ne!(report.verdict, SimVerdict::Stood, "{}", report.reason);
    match report.verdict {
        SimVerdict::StillSeated => {}
        SimVerdict::Fell => assert_eq!(report.fall.unwrap().direction, FallDirection::Backwards),
        other => panic!("expected it back on the seat, got {other:?}: {}", report.reason),
    }
    // Back onto the seat: it ends there, or lands there when it falls.
    let on_seat_late = report.samples.iter().filter(|s| s.time_s > t1).any(|s| s.on_seat);
    assert!(on_seat_late, "the hips are on the seat after the lean");
    assert!(report.com_x_m.max < 0.0, "the CoM never reaches the ankles: {:?}", report.com_x_m);
}

#[test]
fn the_default_plans_stand_up_wherever_the_kinematic_check_says_so() {
    let robot = Robot::nao_v5();
    let required = [9.5, 10.0, 10.5, 11.0, 11.5];
    let mut disagreements = Vec::new();
    let mut stood_where_required = Vec::new();
    for tenth_cm in (80..=140).step_by(5) {
        let h_cm = f64::from(tenth_cm) / 10.0;
        let compiled = compile(&CompileRequest::new(Robot::nao_v5(), h_cm / 100.0)).unwrap();
        let report =
            simulate(&robot, &compiled.timeline, &SimOptions::with_chair(ChairStyle::Stool, h_cm / 100.0)).unwrap();
        let kinematic = compiled.check.verdict;
        let stood = report.verdict == SimVerdict::Stood;
        println!(
            "{h_cm:5.1} cm: kinematic {:10} simulated {:12} seat-off {:?} ({})",
            kinematic.name(),
            report.verdict.name(),
            report.seat_off_s,
            report.reason
        );
        if (kinematic == Verdict::Stands) != stood {
            disagreements.push((h_cm, kinematic.name(), report.verdict.name()));
        }
        if kinematic == Verdict::Stands {
            assert!(
                stood,
                "{h_cm} cm: the check says `stands`, the simulation `{}`: {}",
                report.verdict.name(),
                report.reason
            );
            assert!(report.chair_push.is_none(), "{h_cm} cm: unaided");
        }
        if required.contains(&h_cm) {
            assert_eq!(kinematic, Verdict::Stands, "{h_cm} cm");
            stood_where_required.push(h_cm);
        }
    }
    assert_eq!(stood_where_required, required);
    println!("heights where the kinematic check and the simulation disagree (docs/simulation.md): {disagreements:?}");
}

#[test]
fn a_box_chair_keeps_the_planned_feet_out_of_it() {
    let robot = Robot::nao_v5();
    let chair = Chair::new(ChairStyle::Box, 0.12);
    let mut request = CompileRequest::new(Robot::nao_v5(), 0.12);
    request.chair = chair;
    let compiled = compile(&request).unwrap();
    // The heels stay the clearance in front of the box's face.
    let clearance = request.check.clearance_m;
    let min = chair.hip_behind_edge_m + robot.sole.back_m + clearance;
    assert!(
        compiled.prepared_pose.ankle_ahead_of_hip_m >= min - 1e-6,
        "{}",
        compiled.prepared_pose.ankle_ahead_of_hip_m
    );
    let report =
        simulate(&robot, &compiled.timeline, &SimOptions { chair: Some(chair), ..SimOptions::default() }).unwrap();
    assert_eq!(report.verdict, SimVerdict::Stood, "{}", report.reason);
    // The heels never reach the box's front face.
    let edge = report.chair.unwrap().front_edge_x_m;
    for s in &report.samples {
        for sole in &s.sole_m {
            assert!(sole[0] - robot.sole.back_m > edge + 0.005, "a heel at {} behind the front {edge}", sole[0]);
        }
    }
}

#[test]
fn two_runs_give_identical_reports() {
    let robot = Robot::nao_v5();
    let compiled = compile(&CompileRequest::new(Robot::nao_v5(), 0.105)).unwrap();
    let options = SimOptions::with_chair(ChairStyle::Stool, 0.105);
    let a = simulate(&robot, &compiled.timeline, &options).unwrap();
    let b = simulate(&robot, &compiled.timeline, &options).unwrap();
    assert_eq!(a, b);
    assert!(!a.samples.is_empty());
}

#[test]
fn bad_options_are_errors_not_panics() {
    let robot = Robot::nao_v5();
    let timeline = hold_timeline(&robot, &standinit(&robot), 0.5);
    for options in [
        SimOptions { step_s: 0.0, ..SimOptions::default() },
        SimOptions { step_s: f64::NAN, ..SimOptions::default() },
        SimOptions { step_s: 0.003, ..SimOptions::default() },
        SimOptions { stiffness: 1.5, ..SimOptions::default() },
        SimOptions { hold_s: -1.0, ..SimOptions::default() },
        SimOptions { solver_iterations: 0, ..SimOptions::default() },
        SimOptions::with_chair(ChairStyle::Box, -0.1),
    ] {
        assert!(simulate(&robot, &timeline, &options).is_err(), "{options:?}");
    }
    // Zero stiffness is allowed: the robot collapses.
    let limp = simulate(&robot, &timeline, &SimOptions { stiffness: 0.0, ..no_chair(0.0, 1.0) }).unwrap();
    assert_eq!(limp.motors, 0);
    assert_ne!(limp.verdict, SimVerdict::Stood, "{}", limp.reason);
}
