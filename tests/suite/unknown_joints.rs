//! Joints the robot does not have (`fixtures/invalid/py-unknown-joints.py`:
//! a nod written for Pepper, with Pepper's `HipPitch` and `KneePitch`).
//! ALMotion refuses a whole motion that names one, so `convert` refuses
//! it unless `--drop-unknown-joints`, `check` calls it infeasible unless
//! asked to drop them, `simulate` plays the rest and says so, and
//! `inspect` keeps reporting them.

use crate::common;

use assert_cmd::Command;
use serde_json::Value;

const UNKNOWN: [&str; 2] = ["HipPitch", "KneePitch"];

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

fn fixture() -> String {
    common::root().join("fixtures/invalid/py-unknown-joints.py").display().to_string()
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = stsc().args(args).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

/// The lines of `stderr` that mention the unknown joints.
fn joint_lines(stderr: &str) -> Vec<&str> {
    stderr.lines().filter(|l| UNKNOWN.iter().any(|j| l.contains(&format!("`{j}`")))).collect()
}

#[test]
fn convert_refuses_unknown_joints_unless_asked_to_drop_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nod.py");
    let out = out.to_str().unwrap();
    let (status, _, stderr) = run(&["convert", &fixture(), "-o", out]);
    assert_eq!(status, Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("drives `HipPitch`, `KneePitch`") && stderr.contains("--drop-unknown-joints"), "{stderr}");
    assert!(!std::path::Path::new(out).exists());

    let (status, _, stderr) = run(&["convert", &fixture(), "--drop-unknown-joints", "-o", out]);
    assert_eq!(status, Some(0), "{stderr}");
    assert_eq!(joint_lines(&stderr), ["warning: dropped `HipPitch`, `KneePitch`: not joints of `nao-v5`"], "{stderr}");
    let written = std::fs::read_to_string(out).unwrap();
    assert!(written.contains("names.append(\"HeadPitch\")"), "{written}");
    assert!(UNKNOWN.iter().all(|j| !written.contains(j)), "{written}");

    // What was written is clean; the original still reports its joints.
    let summary = |file: &str| -> Value {
        let (status, stdout, stderr) = run(&["inspect", file, "--format", "json"]);
        assert_eq!(status, Some(0), "{stderr}");
        serde_json::from_str(&stdout).unwrap()
    };
    let rules = |v: &Value| -> Vec<String> {
        v["timelines"][0]["violations"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|v| v["rule"] == "unknown-joint")
            .map(|v| v["joint"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(rules(&summary(&fixture())), UNKNOWN);
    assert!(rules(&summary(out)).is_empty());
}

#[test]
fn check_calls_such_a_motion_infeasible_and_names_the_joints_once() {
    let (status, stdout, stderr) = run(&["check", &fixture(), "--format", "json"]);
    assert_eq!(status, Some(0), "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["verdict"], "infeasible");
    assert!(report["reason"].as_str().unwrap().contains("ALMotion refuses"), "{}", report["reason"]);
    assert_eq!(report["ignored_joints"], serde_json::json!(UNKNOWN));
    let lines = joint_lines(&stderr);
    assert_eq!(lines.len(), 1, "one warning names them all: {stderr}");
    assert!(lines[0].starts_with("warning: ignored `HipPitch`, `KneePitch`: not joints of `nao-v5`"), "{stderr}");

    // Dropped, the rest is judged on its balance alone.
    let (status, stdout, stderr) = run(&["check", &fixture(), "--format", "json", "--drop-unknown-joints"]);
    assert_eq!(status, Some(0), "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_ne!(report["verdict"], "infeasible", "{}", report["reason"]);
    assert_eq!(report["ignored_joints"], serde_json::json!(UNKNOWN));
    assert!(report["violations"].as_array().unwrap().iter().all(|v| v["rule"] != "unknown-joint"));
    assert_eq!(joint_lines(&stderr), ["warning: dropped `HipPitch`, `KneePitch`: not joints of `nao-v5`"]);

    // A compiled motion drives none.
    let (_, stdout, _) = run(&["check", "--chair", "11", "--format", "json"]);
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["ignored_joints"], serde_json::json!([]));
}

#[test]
fn simulate_plays_the_rest_and_says_which_joints_it_ignored() {
    let (status, stdout, stderr) = run(&["simulate", &fixture(), "--chair", "11", "--format", "json"]);
    assert_eq!(status, Some(0), "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["ignored_joints"], serde_json::json!(UNKNOWN));
    let lines = joint_lines(&stderr);
    assert_eq!(lines.len(), 1, "one warning names them all: {stderr}");
    assert!(lines[0].starts_with("warning: ignored `HipPitch`, `KneePitch`: not joints of `nao-v5`"), "{stderr}");
    assert!(lines[0].contains("stsc convert --drop-unknown-joints"), "{stderr}");
}
