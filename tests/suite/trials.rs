//! Robustness trials (`stsc::trials`): every parameter of the uncertainty
//! model reaches the simulation, trials are deterministic for a seed
//! whatever the threads, and a naive motion fails most of them.
//!
//! Each simulation takes a few seconds in the dev profile; the trials here
//! are short (0.2 s settling, 0.3 s hold) and few.

use crate::common;

use stsc::robot::Robot;
use stsc::simulate::{ChairStyle, SimOptions, SimReport, simulate};
use stsc::trials::{Outcome, Uncertainty, Variation, draw, run, trial_seed};
use stsc::{CompileRequest, Compiled, compile};

fn plan(h: f64) -> Compiled {
    compile(&CompileRequest::new(Robot::nao_v5(), h)).expect("the default plan compiles")
}

fn short(style: ChairStyle, compiled: &Compiled) -> SimOptions {
    let mut o = SimOptions::with_chair(style, compiled.chair.height_m);
    o.chair = Some(compiled.chair);
    o.settle_s = 0.2;
    o.hold_s = 0.3;
    o
}

/// The largest difference between two runs' CoM paths and joint angles
/// (m and rad, sample by sample), or infinity if they differ in length.
fn difference(a: &SimReport, b: &SimReport) -> f64 {
    if a.samples.len() != b.samples.len() {
        return f64::INFINITY;
    }
    let mut d: f64 = 0.0;
    for (x, y) in a.samples.iter().zip(&b.samples) {
        for k in 0..3 {
            d = d.max((x.com_m[k] - y.com_m[k]).abs());
        }
        for (p, q) in x.actual_rad.iter().zip(&y.actual_rad) {
            d = d.max((p - q).abs());
        }
    }
    d
}

#[test]
fn the_nominal_variation_changes_nothing_and_each_parameter_changes_the_run() {
    let robot = Robot::nao_v5();
    let compiled = plan(0.11);
    let options = short(ChairStyle::Stool, &compiled);
    let model = robot.trials;
    let plain = simulate(&robot, &compiled.timeline, &options).unwrap();
    let nominal = Variation::nominal(&robot, &options);
    let (r, o) = nominal.apply(&robot, &options);
    let same = simulate(&r, &compiled.timeline, &o).unwrap();
    assert_eq!(difference(&plain, &same), 0.0, "the nominal variation is the plain simulation");

    // Each parameter alone at a value its range allows and the nominal
    // robot does not have (the end of the range farther from nominal).
    let far = |span: stsc::trials::Span, nominal: f64| {
        if (span.hi - nominal).abs() > (span.lo - nominal).abs() { span.hi } else { span.lo }
    };
    type Vary = Box<dyn Fn(&mut Variation)>;
    let n_links = robot.links.len();
    let torso = robot.link_index("torso").unwrap();
    let knee = robot.joint_index("LKneePitch").unwrap();
    let m = model;
    let cases: Vec<(&str, Vary)> = vec![
        ("chair_height_m", Box::new(move |v| v.chair_height_offset_m = far(m.chair_height_m, 0.0))),
        ("seat_edge_m", Box::new(move |v| v.seat_edge_offset_m = far(m.seat_edge_m, 0.0))),
        ("board_thickness_m", Box::new(move |v| v.board_thickness_m = far(m.board_thickness_m, 0.02))),
        // Body shells touch nothing in this run; `shell_scale` has its own
        // test below, on a chair they come near.
        ("shell_scale", Box::new(|_| {})),
        ("link_mass_scale", Box::new(move |v| v.link_mass_scale[torso] = far(m.link_mass_scale, 1.0))),
        ("com_offset_m", Box::new(move |v| v.com_offset_m = vec![[far(m.com_offset_m, 0.0), 0.0, 0.0]; n_links])),
        ("sole_friction", Box::new(move |v| v.sole_friction = m.sole_friction.lo)),
        ("seat_friction", Box::new(move |v| v.seat_friction = m.seat_friction.lo)),
        ("motor_torque_scale", Box::new(move |v| v.motor_torque_scale = far(m.motor_torque_scale, 1.0))),
        ("servo_latency_s", Box::new(move |v| v.servo_latency_s = far(m.servo_latency_s, 0.0))),
        ("seated_pose_rad", Box::new(move |v| v.seated_pose_offset_rad[knee] = far(m.seated_pose_rad, 0.0))),
        ("floor_tilt_rad", Box::new(move |v| v.floor_tilt_rad = [far(m.floor_tilt_rad, 0.0), 0.0])),
    ];
    let names: Vec<&str> = model.ranges().iter().map(|(n, _)| *n).collect();
    assert_eq!(cases.iter().map(|c| c.0).collect::<Vec<_>>(), names, "one case per parameter of the model");
    let mut unchanged = Vec::new();
    for (name, vary) in &cases {
        let mut v = nominal.clone();
        vary(&mut v);
        let (r, o) = v.apply(&robot, &options);
        let report = simulate(&r, &compiled.timeline, &o).unwrap();
        let d = difference(&plain, &report);
        println!("{name}: {} ({}), largest difference {d:.3e}", report.verdict.name(), report.reason);
        if d < 1e-6 && *name != "shell_scale" {
            unchanged.push(*name);
        }
    }
    assert!(unchanged.is_empty(), "these parameters did not change the simulation: {unchanged:?}");
}

#[test]
fn the_shell_scale_changes_the_run_where_a_body_shell_touches_something() {
    // No shell but the seat parts and soles touches the chair in the plans'
    // nominal runs, so the scale is tried where the body does touch: NAO
    // tipped over onto the floor (StandInit with the ankles pitched 0.6
    // rad, held; the fall rule off so that the run goes on after it).
    let robot = Robot::nao_v5();
    let mut pose = stsc::pose::Pose::zeros(&robot);
    pose.apply(robot.posture("standinit").unwrap());
    for name in ["LAnklePitch", "RAnklePitch"] {
        pose.set(robot.joint_index(name).unwrap(), 0.6);
    }
    let timeline = stsc::simulate::hold_timeline(&robot, &pose, 1.5);
    let mut options = SimOptions { chair: None, settle_s: 0.0, hold_s: 0.5, ..SimOptions::default() };
    options.fall.max_tilt_rad = 3.2;
    options.fall.min_head_fraction = 0.0;
    let base = Variation::nominal(&robot, &options);
    let (r, o) = base.apply(&robot, &options);
    let nominal = simulate(&r, &timeline, &o).unwrap();
    assert!(nominal.samples.iter().any(|s| s.floor_other_force_n > 1.0), "the body lands on the floor");
    let mut larger = base.clone();
    larger.shell_scale = robot.trials.shell_scale.hi;
    let (r, o) = larger.apply(&robot, &options);
    let scaled = simulate(&r, &timeline, &o).unwrap();
    assert!(difference(&nominal, &scaled) > 1e-6, "the shell scale changed nothing");
}

#[test]
fn the_drawn_values_reach_the_robot_and_the_options() {
    let robot = Robot::nao_v5();
    let compiled = plan(0.11);
    let options = short(ChairStyle::Stool, &compiled);
    let chair = options.chair.unwrap();
    let v = draw(&robot.trials, &robot, trial_seed(9, 0));
    let (r, o) = v.apply(&robot, &options);
    let c = o.chair.unwrap();
    assert_eq!(c.height_m, chair.height_m + v.chair_height_offset_m);
    assert_eq!(c.hip_behind_edge_m, chair.hip_behind_edge_m + v.seat_edge_offset_m);
    assert_eq!(c.board_thickness_m, v.board_thickness_m);
    assert_eq!(c.friction, v.seat_friction);
    assert_eq!(o.materials.seat_part_friction, v.seat_friction);
    assert_eq!(o.materials.sole_friction, v.sole_friction);
    assert_eq!(o.stiffness, options.stiffness);
    for (a, b) in r.joints.iter().zip(&robot.joints) {
        assert!((a.effort_n_m - b.effort_n_m * v.motor_torque_scale).abs() < 1e-12, "{}", b.name);
    }
    assert_eq!(o.latency_s, v.servo_latency_s);
    assert_eq!(o.start_offsets_rad, v.seated_pose_offset_rad);
    assert_eq!(o.floor_tilt_rad, v.floor_tilt_rad);
    for (k, (a, b)) in r.links.iter().zip(&robot.links).enumerate() {
        assert!((a.mass_kg - b.mass_kg * v.link_mass_scale[k]).abs() < 1e-12);
        assert!((a.com_m - b.com_m - nalgebra::Vector3::from(v.com_offset_m[k])).norm() < 1e-12);
    }
    // Body shells scale, the soles and the seat parts do not.
    for (a, b) in r.shells.iter().zip(&robot.shells) {
        let radius = |s: &stsc::robot::Shape| match s {
            stsc::robot::Shape::Sphere { radius_m, .. } | stsc::robot::Shape::Capsule { radius_m, .. } => *radius_m,
            stsc::robot::Shape::Cuboid { half_m, .. } => half_m.x,
        };
        let expected = if b.role == stsc::robot::ShellRole::Body { v.shell_scale } else { 1.0 };
        assert!((radius(&a.shape) - radius(&b.shape) * expected).abs() < 1e-12, "{}", b.name);
    }
    // A box has no board.
    let mut boxed = options.clone();
    boxed.chair = Some(stsc::simulate::Chair { style: ChairStyle::Box, ..chair });
    let (_, o) = v.apply(&robot, &boxed);
    assert_eq!(o.chair.unwrap().board_thickness_m, chair.board_thickness_m);
}

#[test]
fn trials_are_deterministic_for_a_seed_whatever_the_threads() {
    let robot = Robot::nao_v5();
    let compiled = plan(0.11);
    let options = short(ChairStyle::Stool, &compiled);
    let model = Uncertainty::default();
    let once = |threads: usize| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
            run(&robot, stsc::simulate::Program::of(&compiled), &options, &model, 5, 3, Outcome::Stood, &|| {})
        })
    };
    let a = once(1);
    let b = once(2);
    assert_eq!(a, b, "one thread and two give the same trials");
    assert_eq!(a.runs.len(), 3);
    assert_eq!(a.runs.iter().map(|t| t.seed).collect::<Vec<_>>(), (0..3).map(|i| trial_seed(5, i)).collect::<Vec<_>>());
    // The worst trial replays alone.
    let worst = a.worst.clone().unwrap();
    let (_, replay) =
        stsc::trials::simulate_trial(&robot, stsc::simulate::Program::of(&compiled), &options, &model, worst.seed);
    assert_eq!(replay.unwrap().reason, worst.reason);
}

/// A curve through `points` (time, value), one cubic with zero end slopes
/// per segment.

#[test]
fn a_naive_lean_then_extend_motion_at_10_cm_rarely_stands() {
    // From the seated pose on a 10 cm stool: lean forward to the hip limit,
    // then extend hip, knee and ankle to StandInit; no foot tuck, no arms.
    let robot = Robot::nao_v5();
    let compiled = plan(0.10);
    let seated = &compiled.seated_pose.pose;
    let (timeline, _) = common::naive_lean_then_extend(&robot, seated);
    let options = short(ChairStyle::Stool, &compiled);
    let report = run(
        &robot,
        stsc::simulate::Program::OpenLoop(&timeline),
        &options,
        &robot.trials,
        11,
        6,
        Outcome::Stood,
        &|| {},
    );
    println!("naive motion, 10 cm: {} of {} stood, outcomes {:?}", report.successes, report.trials, report.outcomes);
    assert!(report.success_rate <= 1.0 / 6.0, "the naive motion stood in {} of {}", report.successes, report.trials);
    assert!(report.interval_95[1] < 0.7, "{:?}", report.interval_95);
}

/// `fixtures/examples/wide.toml`, the trials file docs/robustness.md
/// compares open and closed loop under: it loads, widens what it names and
/// keeps the robot's other ranges.
#[test]
fn the_wide_trials_file_widens_what_it_names() {
    let robot = Robot::nao_v5();
    let wide = robot.trials.with_file(&common::root().join("fixtures/examples/wide.toml")).unwrap();
    assert_eq!((wide.chair_height_m.lo, wide.chair_height_m.hi), (-0.012, 0.005));
    assert_eq!((wide.motor_torque_scale.lo, wide.motor_torque_scale.hi), (0.5, 1.0));
    assert!(wide.chair_height_m.lo < robot.trials.chair_height_m.lo);
    assert_eq!(wide.seat_edge_m, robot.trials.seat_edge_m);
}
