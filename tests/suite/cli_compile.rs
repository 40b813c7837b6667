//! `stsc compile` through the real binary: the README's commands, bad
//! input, exit statuses, atomic output.

use crate::common;

use assert_cmd::Command;
use predicates::prelude::*;

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

#[test]
fn readme_command_writes_a_python_export() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stand.py");
    stsc()
        .args(["compile", "--chair", "11", "-o"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("check: stands"));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("# Choregraphe bezier export in Python.\n"), "{}", &text[..80.min(text.len())]);
}

#[test]
fn stdout_json_sit_and_paper_variants_work() {
    let json = stsc().args(["compile", "--chair", "11", "--format", "json", "-o", "-"]).assert().success();
    let value: serde_json::Value = serde_json::from_slice(&json.get_output().stdout).expect("valid JSON on stdout");
    assert_eq!(value["request"]["chair_height_m"], 0.11);
    assert_eq!(value["check"]["verdict"], "stands");
    stsc().args(["compile", "--chair", "11", "--motion", "sit", "-o", "-"]).assert().success();
    let halfway = stsc()
        .args(["compile", "--chair", "11", "--model", "paper", "--phases", "transfer", "--format", "json"])
        .assert()
        .success();
    let value: serde_json::Value = serde_json::from_slice(&halfway.get_output().stdout).unwrap();
    assert_eq!(value["request"]["model"], "paper");
    assert_eq!(value["stages"]["phase_plan"]["phases"].as_array().unwrap().len(), 1);
}

#[test]
fn pose_files_in_toml_and_json_agree() {
    let root = common::root();
    let run = |file: &str| {
        let out = stsc()
            .args(["compile", "--chair", "10.5", "--final", "standinit", "--format", "json", "--pose"])
            .arg(root.join("fixtures/poses").join(file))
            .assert()
            .success();
        let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
        v["stages"]["seated_pose"]["pose_rad"].clone()
    };
    let (toml, json) = (run("seated-10.5cm.toml"), run("seated-10.5cm.json"));
    for joint in ["LKneePitch", "LHipPitch", "HeadPitch"] {
        let (a, b) = (toml[joint].as_f64().unwrap(), json[joint].as_f64().unwrap());
        assert!((a - b).abs() < 1e-6, "{joint}: {a} vs {b}");
    }
    assert!((toml["LKneePitch"].as_f64().unwrap() - 93f64.to_radians()).abs() < 1e-9);
}

#[test]
fn same_input_same_bytes() {
    let run = || stsc().args(["compile", "--chair", "10.25", "-o", "-"]).assert().success().get_output().stdout.clone();
    assert_eq!(run(), run());
}

#[test]
fn bad_chair_heights_are_one_line_errors_with_status_2() {
    for (value, needle) in [
        ("nan", "`--chair` must be a positive height"),
        ("-3", "`--chair` must be a positive height"),
        ("0", "`--chair` must be a positive height"),
        ("inf", "`--chair` must be a positive height"),
        ("4", "`nao-v5` cannot sit on the 4 cm stool (planned for its lowest seat, 0.5 cm lower): it is too low"),
        ("3", "`nao-v5` cannot sit on the 3 cm stool"),
        ("40", "`nao-v5` cannot sit on the 40 cm stool (planned for its lowest seat, 0.5 cm lower): it is too high"),
    ] {
        let out = stsc().args(["compile", "--chair", value, "-o", "-"]).assert().code(2);
        let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
        assert!(stderr.contains(needle), "--chair {value}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
        assert!(out.get_output().stdout.is_empty());
    }
    stsc().args(["compile", "--chair", "abc"]).assert().code(2).stderr(predicate::str::contains("invalid value 'abc'"));
    // The heights that do plan, not the legs' geometric reach.
    let out = stsc().args(["compile", "--chair", "3", "-o", "-"]).assert().code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(stderr.contains("; stsc plans `nao-v5` on stools of "), "{stderr}");
    assert!(!stderr.contains("5.33") && !stderr.contains("2.50"), "{stderr}");
}

#[test]
fn bad_pose_files_name_file_line_and_joint() {
    let dir = tempfile::tempdir().unwrap();
    let pose = dir.path().join("pose.toml");
    std::fs::write(&pose, "unit = \"deg\"\nLKneePitch = 95\nRKneePich = 95\n").unwrap();
    stsc()
        .args(["compile", "--chair", "11", "--pose"])
        .arg(&pose)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("pose.toml:3:1: unknown joint `RKneePich`; did you mean `RKneePitch`?"));
    std::fs::write(&pose, "unit = \"deg\"\nLKneePitch = 150\n").unwrap();
    stsc()
        .args(["compile", "--chair", "11", "--pose"])
        .arg(&pose)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("pose.toml:2:1: `LKneePitch` = 150 deg is outside its limits"));
    std::fs::write(&pose, "unit = \"deg\"\nLKneePitch = [95\n").unwrap();
    stsc()
        .args(["compile", "--chair", "11", "--pose"])
        .arg(&pose)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("pose.toml:2:"));
    stsc()
        .args(["compile", "--chair", "11", "--pose"])
        .arg(dir.path().join("missing.toml"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot read").and(predicate::str::contains("no such file")));
}

#[test]
fn failures_leave_existing_outputs_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("halfway.py");
    std::fs::write(&out, "precious").unwrap();
    // The paper's literal plan fails NAO V5's check: --require refuses it.
    stsc()
        .args(["compile", "--chair", "11", "--model", "paper", "--require", "stands", "-o"])
        .arg(&out)
        .assert()
        .code(3)
        .stderr(predicate::str::contains("nothing written"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    // A bad option after a valid output path: nothing written either.
    stsc().args(["compile", "--chair", "-1", "-o"]).arg(&out).assert().code(2);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    // No temporary files are left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn unwritable_outputs_exit_4() {
    let dir = tempfile::tempdir().unwrap();
    stsc()
        .args(["compile", "--chair", "11", "-o"])
        .arg(dir.path().join("no/such/folder/stand.py"))
        .assert()
        .code(4)
        .stderr(predicate::str::contains("cannot write"));
}

#[test]
fn a_plan_that_fails_its_check_is_refused_unless_allowed() {
    // The paper's plan fails the check on NAO V5 at every height: refused,
    // one line with the rule, the time and the heights that plan (none).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper.py");
    let refused = stsc().args(["compile", "--chair", "11", "--model", "paper", "-o"]).arg(&out).assert().code(3);
    let stderr = String::from_utf8_lossy(&refused.get_output().stderr).to_string();
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: the plan for the 11 cm stool fails its check (`cop-outside-polygon`): "),
        "{stderr}"
    );
    assert!(
        stderr.contains(" s") && stderr.contains("stsc plans `nao-v5` on no stool height with these options"),
        "{stderr}"
    );
    assert!(stderr.trim_end().ends_with("nothing written (`--allow-infeasible` writes it anyway)"), "{stderr}");
    assert!(!out.exists());
    // Allowed: written, marked in its header, the failure a warning and the
    // limits the plan met notes.
    stsc()
        .args(["compile", "--chair", "11", "--model", "paper", "--allow-infeasible", "-o"])
        .arg(&out)
        .assert()
        .success()
        .stderr(
            predicate::str::contains("note: Eq. (4) wants the hip")
                .and(predicate::str::contains("warning: the check says `infeasible`")),
        );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains(
            "\n# WRITTEN WITH --allow-infeasible: this plan FAILED stsc's check (`infeasible`, not `stands`: "
        ),
        "{text}"
    );
    // The JSON report, which no robot plays, is written either way.
    stsc().args(["compile", "--chair", "11", "--model", "paper", "--format", "json", "-o", "-"]).assert().success();
}

#[test]
fn a_default_compile_warns_of_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let done = stsc().current_dir(dir.path()).args(["compile", "--chair", "11", "-o", "stand.py"]).assert().success();
    let stderr = String::from_utf8_lossy(&done.get_output().stderr).to_string();
    assert!(!stderr.contains("warning"), "{stderr}");
    assert!(stderr.contains("note: seated, the hip limit"), "what the plan dealt with is a note: {stderr}");
}

#[test]
fn the_16_cm_stool_plans_or_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let done = stsc().current_dir(dir.path()).args(["compile", "--chair", "16", "-o", "x.py"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr).to_string();
    match done.status.code() {
        Some(0) => assert!(stderr.contains("check: stands") && dir.path().join("x.py").exists(), "{stderr}"),
        _ => assert!(!dir.path().join("x.py").exists() && stderr.starts_with("error: "), "{stderr}"),
    }
}

#[test]
fn unknown_extensions_and_options_are_usage_errors() {
    stsc().args(["compile", "--chair", "11", "-o", "stand.txt"]).assert().code(2).stderr(
        predicate::str::contains("cannot tell the format of `stand.txt`").and(predicate::str::contains("`.xar`")),
    );
    stsc()
        .args(["compile", "--chair", "11", "--final", "dance"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no posture `dance`"));
    stsc().args(["compile", "--chair", "11", "--fps", "0"]).assert().code(2);
    stsc()
        .args(["compile", "--chair", "11", "--lead-in", "0"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("one frame"));
    stsc().args(["compile"]).assert().code(2).stderr(predicate::str::contains("--chair"));
}

#[test]
fn help_shows_examples_and_version_prints() {
    stsc()
        .arg("--help")
        .assert()
        .success()
        .stdout(predicate::str::contains("Examples:").and(predicate::str::contains("stsc compile --chair 11")));
    stsc()
        .args(["compile", "--help"])
        .assert()
        .success()
        .stdout(predicate::str::contains("--chair <CM>").and(predicate::str::contains("Examples:")));
    stsc().arg("--version").assert().success().stdout(predicate::str::starts_with("stsc "));
}

/// `--ankle-from-edge`: the feet where the REEM-C protocol puts them, kept
/// there (no tuck unless asked), reported in the placement line and JSON;
/// out of reach, one line with the reachable range.
#[test]
fn ankle_from_edge_places_the_feet_and_keeps_them() {
    let out = Command::cargo_bin("stsc")
        .unwrap()
        .args(["compile", "--chair", "11", "--hip-behind-edge", "1", "--ankle-from-edge", "6", "--format", "json"])
        .args(["-o", "-"])
        .assert()
        .success();
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("its ankles 7.0 cm in front of the hips (6.0 cm in front of the edge)"), "{stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(json["placement"]["seated_ankle_from_edge_m"], 0.06);
    assert!((json["placement"]["seated_ankle_ahead_of_hip_m"].as_f64().unwrap() - 0.07).abs() < 1e-9);
    assert_eq!(json["stages"]["prepared_pose"]["tucked"], false, "the feet stay where they were placed");
    assert_eq!(json["stages"]["seated_pose"]["ankle_from_edge_m"], 0.06);
    // Without the option the JSON has no such fields.
    let plain = Command::cargo_bin("stsc")
        .unwrap()
        .args(["compile", "--chair", "11", "--format", "json", "-o", "-"])
        .assert()
        .success();
    let plain: serde_json::Value = serde_json::from_slice(&plain.get_output().stdout).unwrap();
    assert!(plain["placement"].get("seated_ankle_from_edge_m").is_none());
    // `--tuck` still pulls them back when asked.
    let tucked = Command::cargo_bin("stsc")
        .unwrap()
        .args(["compile", "--chair", "11", "--ankle-from-edge", "10", "--tuck", "--format", "json", "-o", "-"])
        .assert()
        .success();
    let tucked: serde_json::Value = serde_json::from_slice(&tucked.get_output().stdout).unwrap();
    assert_eq!(tucked["stages"]["prepared_pose"]["tucked"], true);
    // Out of reach: exit 2, one line, the reachable range.
    let out = Command::cargo_bin("stsc")
        .unwrap()
        .args(["compile", "--chair", "11", "--hip-behind-edge", "1", "--ankle-from-edge", "25", "-o", "-"])
        .assert()
        .code(2);
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: ankle axes 25.0 cm in front of the seat's front edge are out of reach"),
        "{stderr}"
    );
    assert!(stderr.contains("cm is reachable"), "{stderr}");
}

#[test]
fn a_script_answers_help_without_the_sdk() {
    let dir = tempfile::tempdir().unwrap();
    for runtime in ["naoqi", "qi"] {
        let script = dir.path().join(format!("stand-{runtime}.py"));
        stsc().args(["compile", "--chair", "11", "-q", "--runtime", runtime, "-o"]).arg(&script).assert().success();
        // No stand-in modules on the path and no site-packages (CI installs
        // PyPI's qi there): neither naoqi nor qi imports.
        let help = std::process::Command::new("python3")
            .arg("-S")
            .arg(&script)
            .arg("--help")
            .env_remove("PYTHONPATH")
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(help.status.success(), "{runtime}: {}", String::from_utf8_lossy(&help.stderr));
        assert!(String::from_utf8_lossy(&help.stdout).contains("usage:"), "{runtime}");
        // Playing says what is missing, one line, status 1.
        let play = std::process::Command::new("python3")
            .arg("-S")
            .arg(&script)
            .env_remove("PYTHONPATH")
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&play.stderr);
        assert_eq!(play.status.code(), Some(1), "{runtime}: {stderr}");
        assert!(stderr.contains("SDK is not installed here"), "{runtime}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{runtime}: {stderr}");
    }
}
