//! The built-in NAO V6 description: its figures, its selection on the
//! command line (`--robot nao-v6`, `--model nao-v6`), and the V5/V6 margin
//! table of `docs/robot-files.md`, recomputed with `stsc sweep`.

use assert_cmd::Command;
use serde_json::Value;
use stsc::robot::{Robot, RobotSource};
use stsc::stability::{CheckOptions, Verdict, check};

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

fn speed(robot: &Robot, joint: &str) -> f64 {
    robot.joint(joint).unwrap_or_else(|| panic!("`{joint}` exists")).velocity_rad_s
}

#[test]
fn nao_v6_is_nao_v5_with_the_v6_head_and_motors() {
    let v5 = Robot::nao_v5();
    let v6 = Robot::load(&RobotSource::parse("nao-v6")).expect("the built-in loads");
    assert_eq!(v6.name, "nao-v6");
    // V5's 5.30540 kg with the head 0.65937 - 0.60533 = 0.05404 kg heavier.
    assert!((v6.total_mass_kg() - 5.3594).abs() < 1e-4, "total mass {} kg", v6.total_mass_kg());
    assert!((v6.total_mass_kg() - v5.total_mass_kg() - 0.05404).abs() < 1e-9);
    let head = v6.links.iter().find(|l| l.name == "Head").unwrap();
    assert_eq!(head.mass_kg, 0.65937);
    assert!((head.com_m - nalgebra::Vector3::new(0.00109, 0.00146, 0.05719)).norm() < 1e-12);

    // V6 no-load speeds: motor RPM over the reduction ratio (rUNSWift).
    let rpm = |rpm: f64, ratio: f64| rpm * std::f64::consts::TAU / 60.0 / ratio;
    for side in ["L", "R"] {
        for joint in ["HipPitch", "KneePitch", "AnklePitch"] {
            let v = speed(&v6, &format!("{side}{joint}"));
            assert!((v - 6.96).abs() < 0.005 && (v - rpm(8700.0, 130.85)).abs() < 1e-5, "{side}{joint}: {v}");
        }
        for joint in ["HipYawPitch", "HipRoll", "AnkleRoll"] {
            let v = speed(&v6, &format!("{side}{joint}"));
            assert!((v - 4.53).abs() < 0.005 && (v - rpm(8700.0, 201.3)).abs() < 1e-5, "{side}{joint}: {v}");
        }
    }
    // Everything else is V5's: the same tree, lengths, limits and efforts.
    assert_eq!(v5.joints.len(), v6.joints.len());
    for (a, b) in v5.joints.iter().zip(&v6.joints) {
        assert_eq!((&a.name, a.parent, a.child), (&b.name, b.parent, b.child));
        assert_eq!(a.origin_m, b.origin_m, "{}", a.name);
        assert_eq!(a.limits, b.limits, "{}", a.name);
        assert_eq!(a.effort_n_m, b.effort_n_m, "{}", a.name);
    }
    for (a, b) in v5.links.iter().zip(&v6.links) {
        if a.name != "Head" {
            assert_eq!((a.mass_kg, a.com_m), (b.mass_kg, b.com_m), "{}", a.name);
        }
    }
}

#[test]
fn a_default_plan_for_nao_v6_checks_on_nao_v6() {
    let v6 = Robot::nao_v6();
    let mut request = stsc::CompileRequest::new(v6.clone(), 0.11);
    request.robot = v6.clone();
    let compiled = stsc::compile(&request).expect("11 cm is reachable");
    assert_eq!(compiled.check.verdict, Verdict::Stands, "{}", compiled.check.reason);
    // Checking the motion again on its own gives the same verdict.
    let again = check(&v6, &compiled.timeline, &CheckOptions { chair_height_m: Some(0.11), ..request.check });
    assert_eq!(again.verdict, Verdict::Stands, "{}", again.reason);
}

#[test]
fn robot_and_model_take_built_in_names() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("stand.py");
    stsc().args(["compile", "--chair", "11", "--robot", "nao-v6", "-q", "-o"]).arg(&script).assert().success();
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("Model `nao-v6`"), "the script names its model:\n{}", &text[..300]);

    let report = |args: &[&str]| -> Value {
        let out = stsc().arg("check").args(args).args(["--format", "json"]).assert().success();
        serde_json::from_slice(&out.get_output().stdout).unwrap()
    };
    let on_v6 = report(&[script.to_str().unwrap(), "--chair", "11", "--robot", "nao-v6"]);
    assert_eq!(on_v6["verdict"], "stands");
    let text = stsc().arg("check").arg(&script).args(["--chair", "11", "--robot", "nao-v6"]).assert().success();
    assert!(String::from_utf8_lossy(&text.get_output().stdout).contains("checked on `nao-v6`"));

    // `--model nao-v6` alone plans for NAO V6 and checks on it; with
    // `--robot nao-v5` the V6 plan is checked on V5.
    let planned = |args: &[&str]| -> Value {
        let out = stsc().args(["compile", "--chair", "11", "--format", "json", "-q"]).args(args).assert().success();
        serde_json::from_slice(&out.get_output().stdout).unwrap()
    };
    let v6 = planned(&["--model", "nao-v6"]);
    let v6_robot = planned(&["--robot", "nao-v6"]);
    let v6_on_v5 = planned(&["--model", "nao-v6", "--robot", "nao-v5"]);
    let v5 = planned(&[]);
    assert_eq!(v6["request"]["model"], "nao-v6");
    assert_eq!(v6["keyframes"], v6_robot["keyframes"], "`--model nao-v6` and `--robot nao-v6` plan alike");
    assert_eq!(v6["check"], v6_robot["check"], "and check on the same robot");
    assert_eq!(v6_on_v5["keyframes"], v6["keyframes"]);
    assert_ne!(v6_on_v5["check"]["min_margin_unseated_m"], v6["check"]["min_margin_unseated_m"]);
    assert_ne!(v5["keyframes"], v6["keyframes"], "the heavier head changes the plan");
}

/// `stsc sweep --chair 8..14 --step 0.5 --format json` with `extra`
/// arguments: per height, (chair cm, min margin mm, seat-off s, verdict).
fn sweep(extra: &[&str]) -> Vec<(f64, Option<f64>, Option<f64>, String)> {
    let out =
        stsc().args(["sweep", "--chair", "8..14", "--step", "0.5", "--format", "json"]).args(extra).assert().success();
    let rows: Vec<Value> = serde_json::from_slice(&out.get_output().stdout).unwrap();
    rows.iter()
        .map(|row| {
            assert_eq!(row["outcome"], "checked", "{row}");
            let r = row;
            (
                row["chair_height_m"].as_f64().unwrap() * 100.0,
                r["min_margin_m"].as_f64().map(|m| m * 1000.0),
                r["seat_off_s"].as_f64(),
                r["verdict"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

#[test]
fn docs_show_the_v5_v6_margins_stsc_computes() {
    let v5 = sweep(&[]);
    let v6 = sweep(&["--robot", "nao-v6"]);
    let v5_plan_on_v6 = sweep(&["--model", "nao-v5", "--robot", "nao-v6"]);
    let mm = |m: Option<f64>| m.map_or("-".to_string(), |m| format!("{m:.1}"));
    let s = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{t:.2}"));
    let mut table = String::from(
        "| chair (cm) | V5 margin (mm) | V5 seat-off (s) | V5 verdict | V6 margin (mm) | V6 seat-off (s) | V6 verdict \
         | V5 plan on V6: margin (mm) | verdict |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for ((a, b), c) in v5.iter().zip(&v6).zip(&v5_plan_on_v6) {
        assert_eq!((a.0, a.0), (b.0, c.0));
        table.push_str(&format!(
            "| {:.2} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            a.0,
            mm(a.1),
            s(a.2),
            a.3,
            mm(b.1),
            s(b.2),
            b.3,
            mm(c.1),
            c.3
        ));
    }
    // The paper's range stands on both robots; the heavier head shows.
    for (row5, row6) in v5.iter().zip(&v6) {
        if (9.5..=11.5).contains(&row5.0) {
            assert_eq!((row5.3.as_str(), row6.3.as_str()), ("stands", "stands"), "{} cm", row5.0);
        }
    }
    assert!(v5.iter().zip(&v6).any(|(a, b)| a.1 != b.1), "V6's margins differ somewhere:\n{table}");
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/robot-files.md")).unwrap();
    assert!(doc.contains(&table), "docs/robot-files.md does not show the current V5/V6 table:\n{table}");
}
