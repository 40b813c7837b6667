//! `stsc check` through the real binary: a written export checks as its
//! compile did, `--json`, the chair inferred from the first pose, and
//! `--require` with its exit status.

use assert_cmd::Command;
use serde_json::Value;

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

fn json(args: &[&str]) -> Value {
    let out = stsc().args(args).assert().success();
    serde_json::from_slice(&out.get_output().stdout).expect("valid JSON on stdout")
}

#[test]
fn a_written_export_checks_as_its_compile_did() {
    let planned = json(&["compile", "--chair", "11", "--format", "json", "-q"]);
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("stand.py");
    stsc().args(["compile", "--chair", "11", "-q", "-o"]).arg(&script).assert().success();

    let mut cmd = stsc();
    cmd.arg("check").arg(&script).arg("--json");
    let out = cmd.assert().success();
    let checked: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(checked["verdict"], planned["check"]["verdict"]);
    // The export rounds to 6 significant digits: the seat-off may move by
    // one 10 ms check step, no more.
    let (a, b) = (checked["seat_off_s"].as_f64().unwrap(), planned["check"]["seat_off_s"].as_f64().unwrap());
    assert!((a - b).abs() <= 0.01 + 1e-9, "seat-off {a} s after reading back, {b} s planned");
    // Without --chair the seat is inferred from the seated first pose: the
    // seat the plan was made for, the lowest of 11 +/- 0.5 cm.
    assert_eq!(checked["chair_inferred"], true);
    assert_eq!(checked["chair_height_tolerance_m"], 0.0);
    let chair = checked["chair_height_m"].as_f64().unwrap();
    assert!((chair - 0.105).abs() < 0.001, "inferred chair {chair} m");

    // The text report says the same.
    let mut cmd = stsc();
    cmd.arg("check").arg(&script).args(["--chair", "11"]);
    let out = cmd.assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let verdict = text.lines().find(|l| l.starts_with("verdict")).expect("a verdict line");
    assert!(verdict.contains(planned["check"]["verdict"].as_str().unwrap()), "{verdict}");
    let chair = text.lines().find(|l| l.starts_with("chair")).expect("a chair line");
    assert!(chair.ends_with("10.50 cm (the lowest of 11.00 +/- 0.50 cm)"), "{chair}");
}

#[test]
fn require_refuses_a_worse_verdict_with_status_3_after_the_report() {
    let out = stsc().args(["check", "--chair", "11", "--model", "paper", "--require", "stands"]).assert().code(3);
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(stdout.lines().any(|l| l.starts_with("verdict") && l.contains("infeasible")), "{stdout}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("error: `--require stands`: the check says `infeasible`"), "{stderr}");
    // The default plan meets the same requirement.
    stsc().args(["check", "--chair", "11", "--require", "stands"]).assert().success();
    // `halfway` is weaker than `stands` but still more than the paper's plan gives.
    stsc().args(["check", "--chair", "11", "--model", "paper", "--require", "halfway"]).assert().code(3);
}

#[test]
fn a_file_planned_for_another_placement_says_how_to_check_it_as_planned() {
    // Sitting down on a 12.5 cm stool, the plan seats NAO with the front
    // edge 3 cm ahead of its hip axes, not the 1 cm a check assumes.
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("sit.py");
    stsc().args(["compile", "--motion", "sit", "--chair", "12.5", "-q", "-o"]).arg(&script).assert().success();
    let text = std::fs::read_to_string(&script).unwrap();
    let (_, edge) = stsc::emit::planned_placement(&text).expect("the script says where it was planned");
    assert!((edge - 0.03).abs() < 5e-4, "{edge}");

    let out = stsc().arg("check").arg(&script).args(["--chair", "12.5"]).assert().success();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        stderr.contains("front edge 3.0 cm ahead of the hip axes")
            && stderr.contains("judged on a stool with 1.0 cm: `--hip-behind-edge 3` judges it as planned"),
        "{stderr}"
    );
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(stdout.contains("verdict           infeasible"), "{stdout}");

    // As planned: no warning, and the verdict the compile gave.
    let out = stsc().arg("check").arg(&script).args(["--chair", "12.5", "--hip-behind-edge", "3"]).assert().success();
    assert!(out.get_output().stderr.is_empty(), "{}", String::from_utf8_lossy(&out.get_output().stderr));
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(stdout.contains("verdict           seated"), "{stdout}");
    // On a box it names the style too.
    let out = stsc().arg("check").arg(&script).args(["--chair", "12.5", "--chair-style", "box"]).assert().success();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("`--chair-style stool` `--hip-behind-edge 3` judges it as planned"), "{stderr}");
    // A behaviour carries the notes in its box's tooltip: the same warning.
    let xar = dir.path().join("sit.xar");
    stsc().args(["compile", "--motion", "sit", "--chair", "12.5", "-q", "-o"]).arg(&xar).assert().success();
    let text = std::fs::read_to_string(&xar).unwrap();
    assert!(text.contains("tooltip=\"Motion generated by stsc (sit-to-stand compiler).&#x0A;check: seated"), "{text}");
    let out = stsc().arg("check").arg(&xar).args(["--chair", "12.5"]).assert().success();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("`--hip-behind-edge 3` judges it as planned"), "{stderr}");
    // The plot of the file says so too, and its simulation.
    let svg = dir.path().join("sit.svg");
    let out = stsc().arg("plot").arg(&script).args(["--chair", "12.5", "-o"]).arg(&svg).assert().success();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("`--hip-behind-edge 3` judges it as planned"), "{stderr}");
    let out = stsc().arg("simulate").arg(&script).args(["--chair", "12.5", "--hold", "0.5"]).assert();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("`--hip-behind-edge 3` judges it as planned"), "{stderr}");
}
