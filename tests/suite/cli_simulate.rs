//! `stsc simulate` through the real binary: reports, JSON, the trace, exit
//! statuses.

use assert_cmd::Command;
use predicates::prelude::*;

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

#[test]
fn compiles_then_simulates_with_a_text_report() {
    let out = stsc().args(["simulate", "--chair", "11", "--quiet"]).assert().success();
    let report = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(report.contains("verdict: stood"), "{report}");
    assert!(report.contains("kinematic check: stands"), "{report}");
    assert!(report.contains("stool 11 cm high"), "{report}");
    // The README quotes four lines of this report (the controller's among
    // them): they must be current.
    let readme = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let section = readme.split("### On a physics model").nth(1).expect("README has the simulate section");
    let quoted = section.split("```").nth(1).expect("a quoted report");
    let lines: Vec<&str> = quoted.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 4, "{quoted}");
    assert!(lines.iter().any(|l| l.starts_with("controller: ")), "{quoted}");
    for line in lines {
        assert!(report.lines().any(|l| l == line), "README line not in the report: {line}\n{report}");
    }
}

#[test]
fn json_report_and_trace() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("trace.csv");
    let plot = dir.path().join("sim.svg");
    let out = stsc()
        .args(["simulate", "--chair", "10.5", "--json", "--quiet", "--trace"])
        .arg(&trace)
        .arg("--plot")
        .arg(&plot)
        .assert()
        .success();
    let value: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).expect("JSON on stdout");
    assert_eq!(value["schema"], "stsc-simulate/1");
    assert_eq!(value["simulation"]["verdict"], "stood");
    assert_eq!(value["simulation"]["chair"]["height_m"], 0.105);
    assert_eq!(value["kinematic_check"]["verdict"], "stands");
    let motion = value["simulation"]["motion_s"].as_f64().unwrap();
    let settle = value["simulation"]["settle_s"].as_f64().unwrap();
    let hold = value["simulation"]["hold_s"].as_f64().unwrap();
    // The hold ends early once NAO is at rest, never before 0.5 s of it.
    let end = value["simulation"]["end_s"].as_f64().unwrap();
    assert!(end >= motion + 0.5 - 1e-9 && end <= motion + hold + 1e-9, "ended at {end} s");
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time_s");
    assert!(header.contains(&"LKneePitch_target_rad") && header.contains(&"LKneePitch_actual_rad"));
    let rows: Vec<&str> = lines.collect();
    let expected = ((settle + end) / 0.01).round() as usize;
    assert_eq!(rows.len(), expected, "one row per 10 ms control period");
    assert!(rows.iter().all(|r| r.split(',').count() == header.len()));

    // The picture: both charts, simulated and predicted lines, and the
    // simulated seat-off where the report puts it.
    let svg = std::fs::read_to_string(&plot).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
    let classes: Vec<&str> = doc.descendants().filter_map(|n| n.attribute("class")).collect();
    for class in
        ["sim-com-x", "sim-cop-x", "predicted-com-x", "predicted-cop-x", "sim-hip", "sim-head", "predicted-hip", "seat"]
    {
        assert!(classes.contains(&class), "no `{class}` in the plot");
    }
    let panels: Vec<&str> = doc.descendants().filter_map(|n| n.attribute("data-panel")).collect();
    assert_eq!(panels, ["header", "sim-balance", "sim-heights"]);
    let seat_off = value["simulation"]["seat_off_s"].as_f64().unwrap();
    let marked: Vec<f64> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("seat-off"))
        .map(|n| n.attribute("data-time-s").unwrap().parse().unwrap())
        .collect();
    assert_eq!(marked.len(), 2, "one seat-off line per chart");
    assert!(marked.iter().all(|t| (t - seat_off).abs() < 1e-5), "{marked:?} vs {seat_off}");
    assert!(!classes.contains(&"fall"), "it stood: no fall mark");
}

#[test]
fn a_box_chair_keeps_the_feet_in_front_and_require_stood_fails_low_chairs() {
    // A box leaves no room for the feet: a plan made for exactly 9 cm (no
    // tolerance) never gets the CoM over them. Its runtime controller sees
    // the torso behind the plan at the seat-off gate and sits NAO back
    // down; played open loop, the robot falls back.
    stsc()
        .args(["simulate", "--chair", "9", "--chair-style", "box", "--chair-tolerance", "0"])
        .args(["--require", "stood", "--quiet"])
        .assert()
        .code(3)
        .stdout(predicate::str::contains("verdict: still-seated"))
        .stdout(predicate::str::contains("the script exits 3: sat back down: the `seat-off` gate waited 1.5 s"));
    let dir = tempfile::tempdir().unwrap();
    let plot = dir.path().join("fall.svg");
    stsc()
        .args(["simulate", "--chair", "9", "--chair-style", "box", "--chair-tolerance", "0", "--open-loop"])
        .args(["--require", "stood", "--quiet", "--plot"])
        .arg(&plot)
        .assert()
        .code(3)
        .stdout(predicate::str::contains("verdict: fell (backwards at"))
        .stderr(predicate::str::contains("--require stood"));
    // The picture is written all the same, with the fall marked.
    let svg = std::fs::read_to_string(&plot).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
    assert_eq!(doc.descendants().filter(|n| n.attribute("class") == Some("fall")).count(), 2);
    stsc()
        .args(["simulate", "--chair", "12", "--chair-style", "box", "--require", "stood", "--quiet"])
        .assert()
        .success();
}

#[test]
fn bad_input_exits_with_status_2() {
    for args in [
        vec!["simulate"],
        vec!["simulate", "--chair", "-3"],
        vec!["simulate", "--chair", "11", "--stiffness", "2"],
        vec!["simulate", "--chair", "11", "--step", "0.003"],
        vec!["simulate", "--chair", "4"],
        vec!["simulate", "missing.py", "--chair", "11", "--rise-time", "2"],
        vec!["simulate", "missing.py", "--chair", "11"],
    ] {
        stsc().args(&args).assert().code(2).stderr(predicate::str::is_empty().not());
    }
}

#[test]
fn trials_report_a_success_rate_and_a_worst_seed_that_replays() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["simulate", "--chair", "11", "--settle", "0.2", "--hold", "0.5", "--quiet"];
    let run = |extra: &[&str]| {
        let out = stsc().args(args).args(extra).assert().success();
        String::from_utf8(out.get_output().stdout.clone()).unwrap()
    };
    let json = run(&["--trials", "2", "--seed", "4", "--json"]);
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(value["schema"], "stsc-simulate-trials/1");
    let trials = &value["trials"];
    assert_eq!(trials["trials"], 2);
    assert_eq!(trials["runs"].as_array().unwrap().len(), 2);
    let counted: u64 = trials["outcomes"].as_array().unwrap().iter().map(|c| c["count"].as_u64().unwrap()).sum();
    assert_eq!(counted, 2, "every trial has one outcome");
    // The text report says the same, and the worst seed replays it alone.
    let text = run(&["--trials", "2", "--seed", "4"]);
    let successes = trials["successes"].as_u64().unwrap();
    assert!(text.contains(&format!("success (stood): {successes} of 2")), "{text}");
    let worst = &trials["worst"];
    let seed = worst["seed"].as_u64().unwrap().to_string();
    assert!(text.contains(&format!("`--trial-seed {seed}` replays it")), "{text}");
    let plot = dir.path().join("worst.svg");
    let replay = run(&["--trial-seed", &seed, "--plot", plot.to_str().unwrap()]);
    let reason = worst["reason"].as_str().unwrap();
    assert!(replay.lines().any(|l| l.starts_with("verdict: ") && l.contains(reason)), "{reason}\n{replay}");
    assert!(replay.contains(&format!("trial {seed}: chair height")), "{replay}");
    assert!(std::fs::metadata(&plot).unwrap().len() > 0);
}

#[test]
fn bad_trials_input_exits_with_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("trials.toml");
    std::fs::write(&file, "servo_latency_s = [0.04, 0.0]\n").unwrap();
    let out = stsc()
        .args(["simulate", "--chair", "11", "--trials", "2", "--trials-file", file.to_str().unwrap()])
        .assert()
        .code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("trials.toml:1:19: `servo_latency_s` must be `[lo, hi]`"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for args in [
        vec!["simulate", "--chair", "11", "--trials", "0"],
        vec!["simulate", "--chair", "11", "--seed", "3"],
        vec!["simulate", "--chair", "11", "--trials", "2", "--trace", "t.csv"],
        vec!["simulate", "--chair", "11", "--trials", "2", "--trials-file", "missing.toml"],
    ] {
        stsc().args(&args).assert().code(2).stderr(predicate::str::is_empty().not());
    }
}

#[test]
fn trials_of_a_sit_down_file_count_ending_seated_as_success() {
    // A motion file says nothing of what it is for: one that brings the
    // hips down on the seat is a sit-down, and succeeds by ending seated.
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("sit.py");
    stsc().args(["compile", "--chair", "11", "--motion", "sit", "-q", "-o"]).arg(&plan).assert().success();
    let out = stsc()
        .arg("simulate")
        .arg(&plan)
        .args(["--chair", "11", "--settle", "0.2", "--hold", "0.5", "--trials", "2", "--seed", "4", "--json", "-q"])
        .assert()
        .success();
    let value: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let trials = &value["trials"];
    assert_eq!(trials["success_outcome"], "still-seated", "{trials:#}");
    let seated = trials["runs"].as_array().unwrap().iter().filter(|r| r["outcome"] == "still-seated").count();
    assert_eq!(trials["successes"].as_u64().unwrap() as usize, seated);
}
