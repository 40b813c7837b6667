//! Check and physics agree (issue 13, item 6): adversarial motions built
//! from compiled plans, each judged by `stsc check` and by `stsc
//! simulate`. The check must never say `stands` where the simulation falls;
//! where the check is more cautious than the simulation, the table printed
//! by each test says so (run with `--nocapture` to read it).
//!
//! Few motions on purpose: a simulation takes a few seconds in the dev
//! profile.

use stsc::robot::Robot;
use stsc::simulate::{SimOptions, SimReport, SimVerdict, simulate};
use stsc::stability::{CheckOptions, Rule, StabilityReport, Verdict, check};
use stsc::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};
use stsc::{CompileRequest, Compiled, compile};

fn plan(cm: f64) -> Compiled {
    compile(&CompileRequest::new(Robot::nao_v5(), cm / 100.0)).expect("the default plan compiles")
}

/// `timeline` played `factor` times as long (0.3: in 30 % of the time).
fn time_scaled(timeline: &Timeline, factor: f64) -> Timeline {
    let mut t = timeline.clone();
    for key in t.curves.iter_mut().flat_map(|c| c.keys.iter_mut()) {
        key.time_s *= factor;
        key.left.dt_s *= factor;
        key.right.dt_s *= factor;
    }
    t
}

fn flat_key(time_s: f64, value: f64, dt_s: f64) -> Key {
    Key {
        time_s,
        value,
        left: Handle::flat(Interpolation::Bezier, -dt_s / 3.0),
        right: Handle::flat(Interpolation::Bezier, dt_s / 3.0),
    }
}

/// `timeline` after a seated lean: both HipPitch joints from their seated
/// value to `to_rad` and back within `duration_s` (flat Bezier keys), every
/// other key later by that much.
fn after_seated_lean(timeline: &Timeline, to_rad: f64, duration_s: f64) -> Timeline {
    let mut t = timeline.clone();
    let start = t.curves.iter().filter_map(|c| c.keys.first()).map(|k| k.time_s).fold(f64::INFINITY, f64::min);
    let half = duration_s / 2.0;
    for curve in &mut t.curves {
        for key in &mut curve.keys {
            key.time_s += duration_s;
        }
        if curve.joint.ends_with("HipPitch") {
            let seated = curve.keys[0].value;
            curve.keys[0].left = Handle::flat(Interpolation::Bezier, -half / 3.0);
            let mut keys = vec![flat_key(start, seated, half), flat_key(start + half, to_rad, half)];
            keys.append(&mut curve.keys);
            curve.keys = keys;
        }
    }
    t
}

struct Row {
    check: StabilityReport,
    sim: SimReport,
}

/// Checks and simulates `timeline` on `compiled`'s chair at `stiffness`,
/// prints the table row, and holds the one promise: the check never says
/// `stands` where the simulation falls.
fn judge(name: &str, compiled: &Compiled, timeline: &Timeline, stiffness: f64) -> Row {
    let robot = Robot::nao_v5();
    let height = compiled.chair.height_m;
    let options =
        CheckOptions { chair_height_m: Some(height), chair: compiled.chair, stiffness, ..CheckOptions::default() };
    let check = check(&robot, timeline, &options);
    let sim_options = SimOptions { chair: Some(compiled.chair), stiffness, ..SimOptions::default() };
    let sim = simulate(&robot, timeline, &sim_options).expect("the simulation runs");
    let rules: Vec<String> = check.violations.iter().map(|v| format!("{:?} at {:.2} s", v.rule, v.first_s)).collect();
    println!(
        "| {name} | {} ({}) | {} ({}) | exact ZMP x {:.1} .. {:.1} mm, point-mass {:.1} .. {:.1} mm |",
        check.verdict.name(),
        if rules.is_empty() { "no violation".to_string() } else { rules.join(", ") },
        sim.verdict.name(),
        sim.reason,
        check.zmp_x_m.min * 1000.0,
        check.zmp_x_m.max * 1000.0,
        check.zmp_point_mass_x_m.min * 1000.0,
        check.zmp_point_mass_x_m.max * 1000.0,
    );
    if check.verdict == Verdict::Stands {
        assert_ne!(
            sim.verdict,
            SimVerdict::Fell,
            "{name}: the check says `stands`, the simulation falls: {}",
            sim.reason
        );
    }
    if check.verdict == Verdict::Infeasible && sim.verdict == SimVerdict::Stood {
        println!("|   (the check is more cautious than the simulation here) | | | |");
    }
    Row { check, sim }
}

fn broke(report: &StabilityReport, rule: Rule) -> bool {
    report.violations.iter().any(|v| v.rule == rule)
}

#[test]
fn a_seated_lean_backwards_fails_the_check_and_falls() {
    // The motion: before the default 11 cm plan, HipPitch from its
    // seated value to -0.9 rad and back within 1.2 s.
    let c11 = plan(11.0);
    let row =
        judge("11 cm, seated lean back to -0.9 rad in 1.2 s", &c11, &after_seated_lean(&c11.timeline, -0.9, 1.2), 1.0);
    assert_eq!(row.check.verdict, Verdict::Infeasible);
    assert!(broke(&row.check, Rule::SeatedZmpOutside), "{:?}", row.check.violations);
    let first = row.check.violations.iter().find(|v| v.rule == Rule::SeatedZmpOutside).unwrap();
    assert!(first.message.contains("backwards off the seat"), "{}", first.message);
    assert_eq!(row.sim.verdict, SimVerdict::Fell, "{}", row.sim.reason);
}

#[test]
fn a_fast_seated_com_transfer_fails_the_check() {
    // A 14 cm plan whose CoM transfer takes 0.08 s: the whole-body ZMP
    // swings far outside the seat and the feet while seated.
    let mut request = CompileRequest::new(Robot::nao_v5(), 0.14);
    request.planner.transfer_s = 0.08;
    request.planner.ankle_lag_s = 0.04;
    let fast = compile(&request).expect("compiles");
    let row = judge("14 cm, CoM transfer in 0.08 s", &fast, &fast.timeline.clone(), 1.0);
    assert_eq!(row.check.verdict, Verdict::Infeasible);
    assert!(broke(&row.check, Rule::SeatedZmpOutside), "{:?}", row.check.violations);
    // The exact ZMP leaves any support NAO has (the toes are 11 cm ahead
    // of the ankles).
    assert!(row.check.zmp_x_m.max > 0.2, "{:?}", row.check.zmp_x_m);
}

#[test]
fn weakened_motors_fail_the_torque_rule() {
    // `--stiffness 0.4`: the default 11 cm plan falls backwards in the
    // simulation; the check names the motor.
    let c11 = plan(11.0);
    let row = judge("11 cm at stiffness 0.4", &c11, &c11.timeline, 0.4);
    assert_eq!(row.check.verdict, Verdict::Infeasible);
    assert!(broke(&row.check, Rule::TorqueLimit), "{:?}", row.check.violations);
    assert_eq!(row.sim.verdict, SimVerdict::Fell, "{}", row.sim.reason);
    // At full stiffness the same plan stands in both.
    let row = judge("11 cm (the default plan)", &c11, &c11.timeline, 1.0);
    assert_eq!(row.check.verdict, Verdict::Stands, "{}", row.check.reason);
    assert_eq!(row.sim.verdict, SimVerdict::Stood, "{}", row.sim.reason);
}

#[test]
fn time_scaled_plans_never_stand_in_the_check_where_they_fall() {
    let c11 = plan(11.0);
    for factor in [0.5, 0.3, 0.1] {
        judge(
            &format!("11 cm at {:.0} % of its duration", factor * 100.0),
            &c11,
            &time_scaled(&c11.timeline, factor),
            1.0,
        );
    }
}

/// The exact ZMP's x against the simulated floor CoP's (both from the
/// ankles' midpoint) over the samples where the feet alone carry NAO in
/// both: (mean |difference|, largest |difference|, the point-mass
/// estimate's mean |difference|), mm, and how many samples.
///
/// Only where the feet are flat: a floor CoP within 2 mm of the heel or
/// toe edge means the feet roll on it, the body turns about the edge with
/// a rotation the joint angles do not hold, and the ZMP of a flat-footed
/// body is not the floor's CoP; those samples are counted apart (the fourth
/// number).
fn floor_agreement(check: &StabilityReport, sim: &SimReport) -> (f64, f64, f64, usize, usize) {
    let sole = Robot::nao_v5().sole;
    let (mut sum, mut largest, mut sum_pm, mut n, mut rolling) = (0.0, 0.0_f64, 0.0, 0usize, 0usize);
    for s in sim.samples.iter().filter(|s| s.time_s >= 0.0 && s.seat_force_n == 0.0 && !s.on_seat) {
        let Some(cop) = s.cop_x_feet_m else { continue };
        if cop < -sole.back_m + 0.002 || cop > sole.front_m - 0.002 {
            rolling += 1;
            continue;
        }
        let Some(c) = check.samples.iter().find(|c| (c.time_s - s.time_s).abs() < 1e-6) else { continue };
        if c.seated {
            continue;
        }
        let d = (c.zmp_m[0] - cop).abs() * 1000.0;
        sum += d;
        largest = largest.max(d);
        sum_pm += (c.zmp_point_mass_m[0] - cop).abs() * 1000.0;
        n += 1;
    }
    (sum / n as f64, largest, sum_pm / n as f64, n, rolling)
}

/// The motion the simulation played: every simulated joint's measured
/// angle at every control period, as a smooth curve (cubic Hermite: Bezier
/// handles a third of the way to the neighbours, along the central slope).
fn played(sim: &SimReport) -> Timeline {
    let samples: Vec<_> = sim.samples.iter().filter(|s| s.time_s >= 0.0).collect();
    let curves = sim
        .joint_names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let keys = (0..samples.len())
                .map(|k| {
                    let (a, b) = (samples[k.saturating_sub(1)], samples[(k + 1).min(samples.len() - 1)]);
                    let slope = if b.time_s > a.time_s {
                        (b.actual_rad[j] - a.actual_rad[j]) / (b.time_s - a.time_s)
                    } else {
                        0.0
                    };
                    let dt = if k + 1 < samples.len() {
                        (samples[k + 1].time_s - samples[k].time_s) / 3.0
                    } else {
                        0.01 / 3.0
                    };
                    let handle = |dt: f64| Handle { interpolation: Interpolation::Bezier, dt_s: dt, dv: slope * dt };
                    Key {
                        time_s: samples[k].time_s,
                        value: samples[k].actual_rad[j],
                        left: handle(-dt),
                        right: handle(dt),
                    }
                })
                .collect();
            Curve { joint: name.clone(), unit: CurveUnit::Radian, muted: false, keys }
        })
        .collect();
    Timeline { fps: 100, start_frame: 0, curves }
}

#[test]
fn the_exact_zmp_follows_the_simulated_floor_cop() {
    // The check's exact ZMP of the motion the simulation really played
    // (its measured joint angles: the servos lag the commands) against the
    // simulation's floor CoP, where the feet alone carry NAO; and the same
    // for the point-mass estimate.
    // On the seat the plan was made for (its lowest within the tolerance):
    // a seat of another height changes how the feet land, not how well the
    // ZMP is modelled.
    let c11 = plan(11.0);
    let seat = c11.chair.lowest();
    let robot = Robot::nao_v5();
    for (name, timeline, bound_mm) in
        [("slow (the default plan)", c11.timeline.clone(), 2.0), ("fast (50 %)", time_scaled(&c11.timeline, 0.5), 2.0)]
    {
        let sim = simulate(&robot, &timeline, &SimOptions { chair: Some(seat), ..SimOptions::default() }).unwrap();
        assert_eq!(sim.verdict, SimVerdict::Stood, "{name}: {}", sim.reason);
        let options = CheckOptions { chair_height_m: Some(seat.height_m), chair: seat, ..CheckOptions::default() };
        let commanded = check(&robot, &timeline, &options);
        let measured = check(&robot, &played(&sim), &options);
        let (mean_c, largest_c, _, _, _) = floor_agreement(&commanded, &sim);
        let (mean, largest, mean_pm, n, rolling) = floor_agreement(&measured, &sim);
        println!(
            "{name}: over {n} standing samples with the feet flat the exact ZMP of the played motion is {mean:.1} mm from the simulated CoP on average ({largest:.1} mm at most), the point-mass estimate {mean_pm:.1} mm; of the commanded motion {mean_c:.1} mm ({largest_c:.1} mm at most); {rolling} samples with the feet rolling left out"
        );
        assert!(n > 50, "{name}: {n} samples");
        assert!(rolling * 10 < n, "{name}: the feet roll in {rolling} of {} samples", n + rolling);
        assert!(mean < bound_mm, "{name}: {mean} mm");
        assert!(mean < mean_pm, "{name}: the exact ZMP ({mean} mm) is nearer than the estimate ({mean_pm} mm)");
    }
}
