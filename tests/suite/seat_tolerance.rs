//! The seat height's tolerance (docs/algorithm.md, "The seat height's
//! tolerance"): plans are made for the lowest seat a measurement allows,
//! because a seat lower than the plan assumes tips NAO backwards while a
//! higher one does not.

use stsc::chair::Chair;
use stsc::robot::Robot;
use stsc::simulate::{ChairStyle, SimOptions, SimVerdict, simulate};
use stsc::{CompileRequest, Compiled, compile};

fn plan(measured_m: f64, tolerance_m: f64) -> Compiled {
    let mut request = CompileRequest::new(Robot::nao_v5(), measured_m);
    request.chair.height_tolerance_m = tolerance_m;
    compile(&request).expect("the default plan compiles")
}

/// The plan played on a seat `seat_m` high (the chair as the plan seats NAO
/// on it otherwise).
fn played_on(compiled: &Compiled, seat_m: f64) -> SimVerdict {
    let mut options = SimOptions::with_chair(ChairStyle::Stool, seat_m);
    options.chair = Some(Chair { height_m: seat_m, ..compiled.chair });
    options.settle_s = 0.3;
    options.hold_s = 0.5;
    simulate(&Robot::nao_v5(), &compiled.timeline, &options).expect("the simulation runs").verdict
}

#[test]
fn the_plan_and_its_check_take_the_lowest_seat() {
    let exact = plan(0.11, 0.0);
    let tolerant = plan(0.11, 0.005);
    // The chair reported is the one measured; the stages and the check see
    // the seat 5 mm lower.
    assert_eq!(tolerant.chair.height_m, 0.11);
    assert!((tolerant.seated_pose.chair_height_m - 0.105).abs() < 1e-12);
    assert!((tolerant.check.chair_height_m.unwrap() - 0.105).abs() < 1e-12);
    assert_eq!(tolerant.check.chair_height_tolerance_m, 0.005);
    assert!((exact.check.chair_height_m.unwrap() - 0.11).abs() < 1e-12);
    // A plan for 11 cm measured to +/- 0.5 cm is the plan for exactly 10.5.
    let low = plan(0.105, 0.0);
    assert_eq!(tolerant.timeline, low.timeline);
}

#[test]
fn a_seat_lower_than_planned_tips_nao_back_and_a_higher_one_does_not() {
    let exact = plan(0.11, 0.0);
    assert_eq!(played_on(&exact, 0.11), SimVerdict::Stood);
    // 4 mm lower than the exact plan assumes: NAO rocks back on its heels.
    assert_eq!(played_on(&exact, 0.106), SimVerdict::Fell, "the exact plan on a seat 4 mm low");
    // The tolerant plan stands at both ends of its tolerance.
    let tolerant = plan(0.11, 0.005);
    for seat in [0.105, 0.115] {
        assert_eq!(played_on(&tolerant, seat), SimVerdict::Stood, "the tolerant plan on a {seat} m seat");
    }
}
