//! `--model paper` is the paper's literal plan, for the chair as given: on
//! a 10 cm chair its JSON shows the paper's figures for the hip and ankle
//! updates (Eqs. 4-8; docs/algorithm.md, "Paper-model reference numbers"),
//! not those of a seat lowered by the height's tolerance.

use assert_cmd::Command;
use serde_json::Value;

fn compile_json(args: &[&str]) -> Value {
    let out = Command::cargo_bin("stsc")
        .expect("the stsc binary is built")
        .args(["compile", "--format", "json", "-o", "-"])
        .args(args)
        .assert()
        .success();
    serde_json::from_slice(&out.get_output().stdout).expect("JSON on stdout")
}

fn deg(v: &Value) -> f64 {
    v.as_f64().expect("a number").to_degrees()
}

#[test]
fn the_paper_model_on_10_cm_shows_the_papers_figures() {
    let plan = compile_json(&["--chair", "10", "--model", "paper"]);
    let update = &plan["stages"]["joint_update"];
    let hip = deg(&update["hip_update_unclamped_rad"]);
    assert!((hip - -117.31).abs() < 0.005, "hip update {hip} deg, the paper's -117.31");
    let clamped = deg(&update["hip_update_rad"]);
    assert!((clamped - -88.0).abs() < 0.005, "clamped {clamped} deg, the paper's -88");
    assert_eq!(update["hip_clamped"], true);
    let residual_cm = update["residual_m"].as_f64().unwrap() * 100.0;
    assert!((residual_cm - 6.7534).abs() < 0.00005, "residual {residual_cm} cm, the paper's 6.7534");
    let ankle = deg(&update["ankle_update_rad"]);
    assert!((ankle - -40.97).abs() < 0.005, "ankle {ankle} deg, the paper's -40.97");
    // Planned for the chair as given: no tolerance, no lower seat.
    assert_eq!(plan["request"]["chair"]["height_tolerance_m"], 0.0);
    assert_eq!(plan["placement"]["chair_height_tolerance_m"], 0.0);
}

#[test]
fn a_tolerance_given_still_lowers_the_papers_seat() {
    // The default changes with the model; an explicit tolerance is obeyed,
    // and the plan is then for the lowest seat (other figures).
    let plan = compile_json(&["--chair", "10", "--model", "paper", "--chair-tolerance", "0.5"]);
    assert_eq!(plan["request"]["chair"]["height_tolerance_m"], 0.005);
    let residual_cm = plan["stages"]["joint_update"]["residual_m"].as_f64().unwrap() * 100.0;
    assert!((residual_cm - 6.7534).abs() > 0.1, "residual {residual_cm} cm: planned for 9.5 cm");
    // The whole-body model keeps its tolerance.
    let nao = compile_json(&["--chair", "11"]);
    assert_eq!(nao["request"]["chair"]["height_tolerance_m"], 0.005);
}

#[test]
fn a_library_request_for_the_paper_model_is_for_the_chair_as_given() {
    let paper = stsc::CompileRequest::new(stsc::robot::Robot::paper(), 0.10);
    assert_eq!(paper.chair.height_tolerance_m, 0.0);
    let nao = stsc::CompileRequest::new(stsc::robot::Robot::nao_v5(), 0.10);
    assert_eq!(nao.chair.height_tolerance_m, stsc::chair::defaults::HEIGHT_TOLERANCE_M);
}
