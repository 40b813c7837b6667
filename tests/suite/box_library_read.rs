//! stsc reads back its own box libraries: every plan of a `.cbl` that
//! `stsc compile --chair 10..12` wrote is a timeline named by box and chair
//! height, with its notes, and `check`, `plot` and `simulate` take one
//! (by `--item` and `--chair`, the plan the box would play) and warn when
//! it is judged on another placement than planned.

use std::path::PathBuf;
use std::sync::OnceLock;

use assert_cmd::Command;
use serde_json::Value;

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

/// `StandUp.cbl` of `stsc compile --chair 10..12 --step 1`, written once.
fn library() -> PathBuf {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        stsc()
            .args(["compile", "--chair", "10..12", "--step", "1", "-q", "-o"])
            .arg(dir.path().join("StandUp.cbl"))
            .assert()
            .success();
        dir
    });
    dir.path().join("StandUp.cbl")
}

fn json(out: &std::process::Output) -> Value {
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn inspect_lists_every_plan_with_its_notes() {
    let out = stsc().arg("inspect").arg(library()).args(["--format", "json"]).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = json(&out);
    let timelines = summary["timelines"].as_array().unwrap();
    let names: Vec<&str> = timelines.iter().map(|t| t["name"].as_str().unwrap()).collect();
    let mut expected = Vec::new();
    for b in ["Stand up from chair", "Sit down on chair"] {
        for cm in [10, 11, 12] {
            expected.push(format!("{b} {cm} cm"));
        }
    }
    assert_eq!(names, expected);
    for (t, name) in timelines.iter().zip(&expected) {
        let cm: f64 = name.rsplit(' ').nth(1).unwrap().parse().unwrap();
        assert!((t["plan_chair_height_m"].as_f64().unwrap() - cm / 100.0).abs() < 1e-12, "{name}");
        let notes: Vec<&str> = t["notes"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
        assert!(notes.iter().any(|n| n.starts_with("check: ")), "{name}: {notes:?}");
        let placement = notes.iter().find(|n| n.starts_with("placement: ")).expect("a placement note");
        assert!(placement.starts_with(&format!("placement: stool {cm} cm high")), "{name}: {placement}");
        assert!(t["keys"].as_u64().unwrap() > 100, "{name} has its keys");
    }
    assert!(summary["warnings"].as_array().unwrap().is_empty(), "{summary}");
    let text = stsc().arg("inspect").arg(library()).output().unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("timelines   6\n"), "{text}");
    assert!(text.contains("Sit down on chair 11 cm: 25 fps"), "{text}");
    assert!(text.contains("  plan for a chair 11 cm high\n  check: seated ("), "{text}");
}

#[test]
fn check_of_one_plan_judges_the_plan_the_box_plays_on_that_chair() {
    // The same plan compiled alone: what stsc's check found when it wrote it.
    let alone = stsc().args(["compile", "--chair", "11", "--format", "json", "-o", "-"]).output().unwrap();
    let alone = json(&alone);
    let edge_cm = alone["placement"]["hip_behind_edge_m"].as_f64().unwrap() * 100.0;
    let out = stsc()
        .arg("check")
        .arg(library())
        .args(["--chair", "11", "--hip-behind-edge", &format!("{edge_cm}"), "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let report = json(&out);
    assert_eq!(report["verdict"], alone["check"]["verdict"]);
    let (read, planned) = (&report["min_margin_unseated_m"], &alone["check"]["min_margin_unseated_m"]);
    assert!((read.as_f64().unwrap() - planned.as_f64().unwrap()).abs() < 2e-4, "{read} read back, {planned} planned");
    assert!(!stderr(&out).contains("was planned for"), "judged as planned: {}", stderr(&out));
    // The plan nearest the chair is judged on that chair.
    let out = stsc().arg("check").arg(library()).args(["--chair", "11.3"]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(text.contains("plan `Stand up from chair 11 cm`"), "{text}");
    assert!(text.contains("chair             10.80 cm (the lowest of 11.30 +/- 0.50 cm)"), "{text}");
    // The text names the plan; without `--chair` the plan's own height is
    // the chair (the first box's first plan).
    let out = stsc().arg("check").arg(library()).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(text.contains("plan `Stand up from chair 10 cm`"), "{text}");
    assert!(text.contains("chair             9.50 cm (the lowest of 10.00 +/- 0.50 cm)"), "{text}");
    // The other box by its name, its plan nearest the chair.
    let out =
        stsc().arg("check").arg(library()).args(["--item", "Sit down on chair", "--chair", "12"]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(text.contains("plan `Sit down on chair 12 cm`") && text.contains("verdict           seated"), "{text}");
    // A box's name alone needs the chair.
    let out = stsc().arg("check").arg(library()).args(["--item", "Sit down on chair"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("the box has a plan for each of 10, 11, 12 cm; give `--chair CM`"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn another_placement_than_planned_is_warned_about() {
    let out = stsc().arg("check").arg(library()).args(["--chair", "11", "--chair-style", "box"]).output().unwrap();
    let err = stderr(&out);
    assert!(
        err.contains("`Stand up from chair 11 cm` in `")
            && err.contains("was planned for a stool")
            && err.contains("`--chair-style stool` judges it as planned"),
        "{err}"
    );
    let out = stsc().arg("check").arg(library()).args(["--chair", "11", "--hip-behind-edge", "4"]).output().unwrap();
    assert!(stderr(&out).contains("judged on a stool with 4.0 cm"), "{}", stderr(&out));
}

#[test]
fn plot_and_simulate_take_one_plan() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("sit.svg");
    let out = stsc()
        .arg("plot")
        .arg(library())
        .args(["--item", "Sit down on chair", "--chair", "12", "-o"])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("item `Sit down on chair 12 cm` (check: seated)"), "{}", stderr(&out));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let out = stsc().arg("simulate").arg(library()).args(["--chair", "11", "--chair-style", "box"]).output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(text.starts_with("stsc simulate: `") && text.contains("plan `Stand up from chair 11 cm`"), "{text}");
    assert!(stderr(&out).contains("`--chair-style stool` judges it as planned"), "{}", stderr(&out));
}
