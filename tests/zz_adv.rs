use stsc::robot::Robot;
use stsc::simulate::{ChairStyle, SimOptions, simulate};
use stsc::stability::{CheckOptions, check};
use stsc::timeline::{Handle, Interpolation, Key, Timeline};
use stsc::{CompileRequest, compile};

fn scaled(tl: &Timeline, f: f64) -> Timeline {
    let mut tl = tl.clone();
    for c in &mut tl.curves {
        for k in &mut c.keys {
            k.time_s *= f;
            k.left.dt_s *= f;
            k.right.dt_s *= f;
        }
    }
    tl
}

fn flat(t: f64, v: f64, left: f64, right: f64) -> Key {
    Key { time_s: t, value: v, left: Handle::flat(Interpolation::Bezier, -left / 3.0), right: Handle::flat(Interpolation::Bezier, right / 3.0) }
}

/// Inserts a seated hip excursion to `to` and back over `dur` before the plan.
fn seated_lean(tl: &Timeline, to: f64, dur: f64) -> Timeline {
    let mut tl = tl.clone();
    let start = tl.curves.iter().filter_map(|c| c.keys.first()).map(|k| k.time_s).fold(f64::INFINITY, f64::min);
    for c in &mut tl.curves {
        for k in &mut c.keys { k.time_s += dur; }
        if c.joint.ends_with("HipPitch") {
            let v0 = c.keys[0].value;
            let half = dur / 2.0;
            let mut keys = vec![flat(start, v0, 0.0, half), flat(start + half, to, half, half)];
            c.keys[0].left = Handle::flat(Interpolation::Bezier, -half / 3.0);
            keys.extend(c.keys.drain(..));
            c.keys = keys;
        }
    }
    tl
}

fn run(name: &str, robot: &Robot, tl: &Timeline, h: f64, stiffness: f64) {
    let opts = CheckOptions { chair_height_m: Some(h), stiffness, ..CheckOptions::default() };
    let t0 = std::time::Instant::now();
    let r = check(robot, tl, &opts);
    let ct = t0.elapsed();
    let sim = simulate(robot, tl, &SimOptions { stiffness, ..SimOptions::with_chair(ChairStyle::Stool, h) }).unwrap();
    let rules: Vec<String> = r.violations.iter().map(|v| format!("{:?}@{:.2}", v.rule, v.first_s)).collect();
    println!("{name:40} check {:10} {:50} | sim {} ({}) | zmp {:.0}..{:.0} pm {:.0}..{:.0} | {:?}", r.verdict.name(), rules.join(","), sim.verdict.name(), sim.reason,
        r.zmp_x_m.min*1000.0, r.zmp_x_m.max*1000.0, r.zmp_point_mass_x_m.min*1000.0, r.zmp_point_mass_x_m.max*1000.0, ct);
    for v in &r.violations { println!("      {}", v.message); }
}

#[test]
fn adversarial() {
    let robot = Robot::nao_v5();
    let c11 = compile(&CompileRequest::new(Robot::nao_v5(), 0.11)).unwrap();
    run("11 default", &robot, &c11.timeline, 0.11, 1.0);
    let hip0 = c11.timeline.curve("LHipPitch").unwrap().keys[0].value;
    println!("seated hip {hip0}");
    run("11 lean back -0.9 1.2s", &robot, &seated_lean(&c11.timeline, -0.9, 1.2), 0.11, 1.0);
    run("11 lean back -1.1 1.2s", &robot, &seated_lean(&c11.timeline, -1.1, 1.2), 0.11, 1.0);
    run("11 lean back -1.3 1.2s", &robot, &seated_lean(&c11.timeline, -1.3, 1.2), 0.11, 1.0);
    let c14 = compile(&CompileRequest::new(Robot::nao_v5(), 0.14)).unwrap();
    let hip14 = c14.timeline.curve("LHipPitch").unwrap().keys[0].value;
    println!("seated hip 14: {hip14}");
    run("14 lean fwd -1.5 0.3s", &robot, &seated_lean(&c14.timeline, -1.5, 0.3), 0.14, 1.0);
    run("14 lean fwd -1.5 0.16s", &robot, &seated_lean(&c14.timeline, -1.5, 0.16), 0.14, 1.0);
    let mut req = CompileRequest::new(Robot::nao_v5(), 0.14);
    req.planner.transfer_s = 0.08;
    req.planner.ankle_lag_s = 0.04;
    match compile(&req) { Ok(c) => run("14 transfer 0.08", &robot, &c.timeline, 0.14, 1.0), Err(e) => println!("14 transfer: {e}") }
    for f in [0.1, 0.2, 0.3, 0.4, 0.5] {
        run(&format!("11 scaled {f}"), &robot, &scaled(&c11.timeline, f), 0.11, 1.0);
    }
    for s in [0.4, 0.6, 0.8] {
        run(&format!("11 stiffness {s}"), &robot, &c11.timeline, 0.11, s);
    }
}
