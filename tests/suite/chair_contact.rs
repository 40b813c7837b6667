//! A motion that presses the shins into the chair after seat-off: the
//! kinematic check fails it with the chair-clearance rule and the physics
//! simulation says the robot was `supported` by the chair. The motion is the
//! default 11 cm plan, which assumes the hips 1 cm behind the stool's front
//! edge, played with NAO seated 6 cm behind it: standing up, its calves end
//! against the board.

use assert_cmd::Command;
use serde_json::Value;

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

fn json(out: &assert_cmd::assert::Assert) -> Value {
    serde_json::from_slice(&out.get_output().stdout).expect("a JSON report")
}

#[test]
fn shins_against_the_board_fail_the_check_and_lean_on_the_chair_in_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("stand.py");
    // A chair measured exactly (no tolerance): the plan is for the seat the
    // simulation builds, and only the setback differs.
    stsc()
        .args(["compile", "--chair", "11", "--chair-tolerance", "0", "--hip-behind-edge", "1", "-q", "-o"])
        .arg(&plan)
        .assert()
        .success();
    let chair = |cm: f64| {
        let path = dir.path().join(format!("chair-{cm}.toml"));
        let text =
            format!("style = \"stool\"\nseat_height_cm = 11\nheight_tolerance_cm = 0\nhip_behind_edge_cm = {cm}\n");
        std::fs::write(&path, text).unwrap();
        path
    };
    let (planned, too_far_back) = (chair(1.0), chair(6.0));

    // Seated as planned: the check passes with the clearance kept.
    let ok = json(&stsc().arg("check").arg(&plan).arg("--chair-file").arg(&planned).arg("--json").assert().success());
    assert_eq!(ok["verdict"], "stands", "{:#}", ok["violations"]);
    assert!(ok["min_chair_clearance_unseated"]["distance_m"].as_f64().unwrap() >= 0.015);

    // Seated 5 cm further back: the calves end within the clearance of the
    // board, and the rule says so.
    let bad =
        json(&stsc().arg("check").arg(&plan).arg("--chair-file").arg(&too_far_back).arg("--json").assert().success());
    assert_eq!(bad["verdict"], "infeasible");
    let rules: Vec<&str> = bad["violations"].as_array().unwrap().iter().map(|v| v["rule"].as_str().unwrap()).collect();
    assert!(rules.contains(&"chair-clearance"), "{rules:?}");
    let closest = &bad["min_chair_clearance_unseated"];
    assert!(closest["distance_m"].as_f64().unwrap() < 0.015, "{closest:#}");
    assert!(closest["shell"].as_str().unwrap().contains("Tibia"), "{closest:#}");
    assert_eq!(closest["part"], "seat board");

    // Played open loop, the physics model rises, but with a calf pushing on
    // the chair; the script's controller does not rise from there: it sits
    // NAO back down.
    let simulate = |extra: &[&str]| {
        let out = stsc()
            .arg("simulate")
            .arg(&plan)
            .arg("--chair-file")
            .arg(&too_far_back)
            .args(["--json", "-q"])
            .args(extra)
            .assert()
            .success();
        json(&out)["simulation"].clone()
    };
    let open = simulate(&["--open-loop"]);
    assert_eq!(open["verdict"], "supported", "{:#}", open["reason"]);
    assert!(open["reason"].as_str().unwrap().contains("Tibia (calf)` pushed on the chair"), "{:#}", open["reason"]);
    let closed = simulate(&[]);
    assert_eq!(closed["verdict"], "still-seated", "{:#}", closed["reason"]);
    let exit = &closed["control"]["exit"];
    assert_eq!(exit["status"], 3, "{exit:#}");
    assert!(exit["message"].as_str().unwrap().starts_with("sat back down"), "{exit:#}");
}

#[test]
fn a_placement_given_is_kept_and_a_missing_one_is_searched() {
    let dir = tempfile::tempdir().unwrap();
    let compile = |file: &str| {
        let path = dir.path().join("chair.toml");
        std::fs::write(&path, file).unwrap();
        json(
            &stsc()
                .args(["compile", "--format", "json", "-q", "-o", "-", "--chair-file"])
                .arg(&path)
                .assert()
                .success(),
        )
    };
    // The file says where the hips sit: the search keeps it (and chooses
    // only the seat-off target).
    let given = compile("style = \"box\"\nseat_height_cm = 11\nhip_behind_edge_cm = 2.5\n");
    assert_eq!(given["placement"]["hip_behind_edge_m"], 0.025);
    let tried = given["search"]["candidates"].as_array().expect("the seat-off target is still searched");
    assert!(tried.iter().all(|c| c["hip_behind_edge_m"] == 0.025), "{tried:#?}");
    // It does not: the search chooses among the robot's setbacks.
    let searched = compile("style = \"box\"\nseat_height_cm = 11\n");
    let candidates = searched["search"]["candidates"].as_array().expect("a search");
    let chosen = &candidates[searched["search"]["chosen"].as_u64().unwrap() as usize];
    assert_eq!(searched["placement"]["hip_behind_edge_m"], chosen["hip_behind_edge_m"]);
    assert!(candidates.len() > 1);
}
