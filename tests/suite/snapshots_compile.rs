//! Snapshots of `compile`'s JSON report for a handful of fixtures. A change
//! in any stage shows up here as a reviewable diff (`cargo insta review`, or
//! `INSTA_UPDATE=always cargo test` and `git diff tests/suite/snapshots/`).

use stsc::robot::Robot;
use stsc::stages::phase_plan::Motion;
use stsc::{CompileRequest, compile};

fn json(model: Robot, chair_cm: f64, motion: Motion) -> String {
    let mut request = CompileRequest::new(model, chair_cm / 100.0);
    request.motion = motion;
    let compiled = compile(&request).expect("the fixture compiles");
    stsc::emit::json::write(&request, &compiled)
}

#[test]
fn json_nao_v5_stand_11cm() {
    insta::assert_snapshot!(json(Robot::nao_v5(), 11.0, Motion::Stand));
}

#[test]
fn json_paper_stand_11cm() {
    insta::assert_snapshot!(json(Robot::paper(), 11.0, Motion::Stand));
}

#[test]
fn json_nao_v5_sit_10cm() {
    insta::assert_snapshot!(json(Robot::nao_v5(), 10.0, Motion::Sit));
}
