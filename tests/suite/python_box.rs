//! The chair boxes `stsc compile --chair FROM..TO` writes, end to end: the
//! README's command through the real binary, the library's boxes and their
//! parameters, every plan inside equal to what `compile` produces for its
//! height, and the box script run the way NAOqi 2.x runs boxes
//! (`tests/python/choregraphe_box.py`) against the stand-in ALMotion with
//! parameter values in and out of the range, the preflight's three modes
//! and an `onStop` while the motion plays.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;
use common::Sandbox;
use serde_json::{Value, json};
use stsc::emit::python::{PythonExport, PythonOptions, Runtime, write};
use stsc::robot::Robot;
use stsc::stages::phase_plan::Motion;
use stsc::timeline::Timeline;
use stsc::{CompileRequest, compile};

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

/// A box read back from a written file.
struct WrittenBox {
    name: String,
    script: String,
    /// name -> (content_type, value as the box runtime hands it over).
    parameters: Vec<(String, String, Value)>,
    /// name -> IO type.
    outputs: Vec<(String, u64)>,
    tooltip: String,
    /// name -> (min, max, default) of the double parameters.
    ranges: Vec<(String, f64, f64, f64)>,
}

fn read_box(xml: &str, name: &str) -> WrittenBox {
    let doc = roxmltree::Document::parse(xml).expect("well-formed box XML");
    let node = doc
        .descendants()
        .find(|n| n.has_tag_name("Box") && n.children().any(|c| c.has_tag_name("Parameter")))
        .expect("a box with parameters");
    let script = node
        .descendants()
        .find(|n| n.has_tag_name("content"))
        .and_then(|c| c.children().find(|t| t.is_text() && !t.text().unwrap().trim().is_empty()))
        .map(|t| t.text().unwrap().to_string())
        .expect("a script");
    let mut parameters = Vec::new();
    let mut ranges = Vec::new();
    for p in node.children().filter(|n| n.has_tag_name("Parameter")) {
        let (pname, kind, value) =
            (p.attribute("name").unwrap(), p.attribute("content_type").unwrap(), p.attribute("value").unwrap());
        let v = match kind {
            "2" => json!(value.parse::<f64>().unwrap()),
            "3" => json!(value),
            other => panic!("parameter type {other}"),
        };
        if kind == "2" {
            let f = |a: &str| p.attribute(a).unwrap().parse::<f64>().unwrap();
            ranges.push((pname.to_string(), f("min"), f("max"), f("default_value")));
        }
        parameters.push((pname.to_string(), kind.to_string(), v));
    }
    let outputs = node
        .children()
        .filter(|n| n.has_tag_name("Output"))
        .map(|o| (o.attribute("name").unwrap().to_string(), o.attribute("type").unwrap().parse().unwrap()))
        .collect();
    WrittenBox {
        name: name.to_string(),
        script,
        parameters,
        outputs,
        tooltip: node.attribute("tooltip").unwrap().to_string(),
        ranges,
    }
}

/// Writes a library with the binary and reads its boxes, in library order.
fn library(dir: &Path, args: &[&str]) -> (Vec<WrittenBox>, String) {
    let out = dir.join("StandUp.cbl");
    let assert = stsc().current_dir(dir).args(["compile"]).args(args).args(["-o", "StandUp.cbl"]).assert().success();
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).into_owned();
    let bytes = std::fs::read(&out).unwrap();
    let unpacked = stsc::read::archive::unpack(&bytes, "StandUp.cbl", &Default::default()).unwrap();
    let file = |p: &str| {
        let f = unpacked.data.iter().find(|f| f.path == p).unwrap_or_else(|| panic!("no {p}"));
        String::from_utf8(f.bytes.clone()).unwrap()
    };
    let xalinfo = file("xalinfo");
    let doc = roxmltree::Document::parse(&xalinfo).unwrap();
    let folders: Vec<String> =
        doc.descendants().filter(|n| n.has_tag_name("Node")).map(|n| n.attribute("name").unwrap().into()).collect();
    let boxes = folders.iter().map(|f| read_box(&file(&format!("{f}/box.xar")), f)).collect();
    (boxes, stderr)
}

/// The box script's PLANS, as Python builds them: [height, names, times,
/// keys, failed].
fn plans(sandbox: &Sandbox, script: &str) -> Vec<Value> {
    let path = sandbox.script("plans_box.py", script);
    let dump = sandbox.dir.path().join("plans.json");
    let extract = "import json, sys\n\
        class GeneratedClass(object):\n    pass\n\
        g = {'GeneratedClass': GeneratedClass, '__name__': 'box'}\n\
        exec(compile(open(sys.argv[1]).read(), sys.argv[1], 'exec'), g)\n\
        json.dump(g['PLANS'], open(sys.argv[2], 'w'))\n";
    let extractor = sandbox.script("extract_plans.py", extract);
    let status = std::process::Command::new("python3").arg(&extractor).arg(&path).arg(&dump).status().unwrap();
    assert!(status.success());
    serde_json::from_str(&std::fs::read_to_string(&dump).unwrap()).unwrap()
}

/// The lists a Python export (no runtime) of each timeline defines, as one
/// Python process builds them.
fn lists(sandbox: &Sandbox, timelines: &[Timeline]) -> Vec<Value> {
    let options = PythonOptions { runtime: Runtime::None, export: PythonExport::Bezier, ..PythonOptions::default() };
    let paths: Vec<PathBuf> = timelines
        .iter()
        .enumerate()
        .map(|(i, t)| sandbox.script(&format!("lists_{i}.py"), &write(t, &options).unwrap()))
        .collect();
    let dump = sandbox.dir.path().join("lists.json");
    let extract = "import json, runpy, sys\n\
        out = []\n\
        for path in sys.argv[2:]:\n\
        \x20   g = runpy.run_path(path)\n\
        \x20   out.append([g['names'], g['times'], g['keys']])\n\
        json.dump(out, open(sys.argv[1], 'w'))\n";
    let extractor = sandbox.script("extract_lists.py", extract);
    let status = std::process::Command::new("python3").arg(&extractor).arg(&dump).args(&paths).status().unwrap();
    assert!(status.success());
    serde_json::from_str(&std::fs::read_to_string(&dump).unwrap()).unwrap()
}

fn compiled(chair_cm: f64, motion: Motion) -> Timeline {
    compiled_plan(chair_cm, motion).timeline
}

fn compiled_plan(chair_cm: f64, motion: Motion) -> stsc::Compiled {
    let mut request = CompileRequest::new(Robot::nao_v5(), chair_cm / 100.0);
    request.motion = motion;
    compile(&request).unwrap()
}

const HEIGHTS: [f64; 11] = [9.0, 9.5, 10.0, 10.5, 11.0, 11.5, 12.0, 12.5, 13.0, 13.5, 14.0];

#[test]
fn the_readme_command_writes_both_boxes_with_every_plan_that_passes() {
    let dir = tempfile::tempdir().unwrap();
    let (boxes, stderr) = library(dir.path(), &["--chair", "9..14", "--step", "0.5"]);
    let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
    assert!(readme.contains("\nstsc compile --chair 9..14 --step 0.5 -o StandUp.cbl\n"), "the README's command");
    let names: Vec<&str> = boxes.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["Stand up from chair", "Sit down on chair"]);
    assert!(stderr.contains("check: Stand up from chair: 11 of 11 plans `stands`"), "{stderr}");
    // Sitting down (planned for the lowest seat of each height's +/- 0.5 cm)
    // on a 9 cm stool keeps 4.2 mm of the 10 mm CoP margin at best (the
    // exact ZMP of the hips' deceleration onto the seat; the search's third
    // round finds plans that keep it at 9.5 and 12.5 cm): the box keeps the
    // plan and names it.
    assert!(
        stderr.contains("check: Sit down on chair: 10 of 11 plans `seated`; failed: 9 cm (infeasible)"),
        "{stderr}"
    );
    let sandbox = Sandbox::new();
    for (b, motion) in boxes.iter().zip([Motion::Stand, Motion::Sit]) {
        // The chair height parameter: a double over the range, defaulting
        // to the plan nearest its middle.
        let (name, min, max, default) = &b.ranges[0];
        assert_eq!((name.as_str(), *min, *max, *default), ("Chair height (cm)", 9.0, 14.0, 11.5));
        let kinds: Vec<(&str, &str)> = b.parameters.iter().map(|(n, k, _)| (n.as_str(), k.as_str())).collect();
        assert_eq!(
            kinds,
            [
                ("Chair height (cm)", "2"),
                ("Preflight", "3"),
                ("Preflight tolerance (deg)", "2"),
                ("Approach time (s)", "2")
            ]
        );
        assert_eq!(b.outputs, [("success".to_string(), 1), ("failure".to_string(), 3)]);
        let compiled: Vec<stsc::Compiled> = HEIGHTS.iter().map(|&h| compiled_plan(h, motion)).collect();
        let failed = |c: &stsc::Compiled| c.check.verdict > c.expected;
        assert!(b.tooltip.contains("11 heights from 9 to 14 cm"), "{}", b.tooltip);
        assert_eq!(b.tooltip.contains("failed"), compiled.iter().any(failed), "{}", b.tooltip);
        // Every height, in order: exactly what compile writes for it, or,
        // where the check failed, no plan and the check's verdict named.
        let plans = plans(&sandbox, &b.script);
        assert_eq!(plans.len(), HEIGHTS.len());
        let timelines: Vec<Timeline> = compiled.iter().map(|c| c.timeline.clone()).collect();
        for (((plan, h), want), c) in plans.iter().zip(HEIGHTS).zip(lists(&sandbox, &timelines)).zip(&compiled) {
            assert_eq!(plan[0].as_f64(), Some(h));
            if failed(c) {
                let named = plan[4].as_str().unwrap_or_default();
                assert!(named.starts_with(&format!("{}: ", c.check.verdict.name())), "{h} cm: {named}");
                assert_eq!(plan.as_array().unwrap()[1..4], [json!([]), json!([]), json!([])], "{} {h} cm", b.name);
            } else {
                assert_eq!(plan[4], Value::Null, "{h} cm passed its check");
                assert_eq!(plan.as_array().unwrap()[1..4], want.as_array().unwrap()[..], "{} {h} cm", b.name);
            }
        }
        // The plans' notes are the header lines stsc writes into scripts.
        assert!(b.script.contains("# check: stands (") == (motion == Motion::Stand));
        assert!(
            b.script.contains(
                "# placement: stool 9 cm high (planned for its lowest, 8.5 cm: measured to +/- 0.5 cm), its front edge "
            ),
            "{}",
            &b.script[..600]
        );
    }
}

/// Runs a box's script in the harness under `python3` with `overrides` of
/// its parameters; with `stop`, `onStop` comes while the motion plays.
fn run_box(b: &WrittenBox, overrides: &[(&str, Value)], env: &[(&str, &str)], stop: bool) -> (Output, Vec<Value>) {
    run_box_with("python3", b, overrides, env, stop)
}

fn run_box_with(
    python: &str,
    b: &WrittenBox,
    overrides: &[(&str, Value)],
    env: &[(&str, &str)],
    stop: bool,
) -> (Output, Vec<Value>) {
    let sandbox = Sandbox::new();
    let script = sandbox.script("box_script.py", &b.script);
    let mut parameters = serde_json::Map::new();
    for (name, _, value) in &b.parameters {
        parameters.insert(name.clone(), value.clone());
    }
    for (name, value) in overrides {
        assert!(parameters.contains_key(*name), "{name}");
        parameters.insert(name.to_string(), value.clone());
    }
    let outputs: serde_json::Map<String, Value> = b.outputs.iter().map(|(n, t)| (n.clone(), json!(t))).collect();
    let spec = sandbox.script("box.json", &json!({"parameters": parameters, "outputs": outputs}).to_string());
    let harness = common::root().join("tests/python/choregraphe_box.py");
    let mut args: Vec<String> = vec![script.display().to_string(), spec.display().to_string()];
    if stop {
        args.push("stop".into());
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    sandbox.run_with(python, &harness, &args, env)
}

fn outputs(log: &[Value]) -> Vec<(String, Value)> {
    log.iter()
        .filter(|e| e["call"] == "output")
        .map(|e| (e["name"].as_str().unwrap().to_string(), e["value"].clone()))
        .collect()
}

fn stand_box(dir: &Path) -> WrittenBox {
    library(dir, &["--chair", "9..14", "--step", "0.5"]).0.remove(0)
}

fn start(h: f64, offsets: &[(&str, f64)]) -> String {
    common::start_angles(&compiled(h, Motion::Stand), offsets)
}

#[test]
fn the_box_plays_the_nearest_plan_and_refuses_chairs_outside_its_range() {
    let dir = tempfile::tempdir().unwrap();
    let b = stand_box(dir.path());
    let sandbox = Sandbox::new();
    let all = plans(&sandbox, &b.script);
    // 10.3 cm: the 10.5 cm plan is nearest; 10.2 cm: the 10 cm plan.
    for (height, nearest) in [(10.3, 10.5), (10.2, 10.0), (9.0, 9.0), (14.0, 14.0)] {
        let angles = start(nearest, &[]);
        let (output, log) =
            run_box(&b, &[("Chair height (cm)", json!(height))], &[("STSC_FAKE_ANGLES", &angles)], false);
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        assert_eq!(outputs(&log), [("success".to_string(), Value::Null)], "{height} cm");
        // The runtime controller: the motors' temperatures and the battery,
        // the start pose, the stiffness, then a reading and a command every
        // cycle until the plan's end.
        assert_eq!(
            common::assert_quiet_around(&log),
            ["getListData", "getAngles", "stiffnessInterpolation", "getListData", "setAngles"]
        );
        let plan = all.iter().find(|p| p[0].as_f64() == Some(nearest)).unwrap();
        let commands = log.iter().find(|e| e["call"] == "setAngles").unwrap();
        let duration = plan[2]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|t| t.as_array().unwrap())
            .fold(0.0f64, |m, t| m.max(t.as_f64().unwrap()));
        assert!(
            commands["count"].as_f64().unwrap() * 0.02 >= duration,
            "{height} cm: {} commands of 20 ms for a {duration} s plan",
            commands["count"]
        );
        let played = log.iter().find(|e| {
            e["call"] == "logger.info" && e["message"].as_str().unwrap().starts_with("played the plan for a ")
        });
        let said = played.map(|e| e["message"].as_str().unwrap().to_string()).unwrap_or_default();
        assert!(said.starts_with(&format!("played the plan for a {nearest} cm chair")), "{height} cm: {said}");
        assert!(log.iter().all(|e| e.get("error").is_none()));
    }
    // Outside the range: the failure output with a message, nothing moves,
    // nothing is even asked of ALMotion.
    for height in [20.0, 8.9, 14.2, -1.0] {
        let (output, log) = run_box(&b, &[("Chair height (cm)", json!(height))], &[], false);
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let out = outputs(&log);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].0, "failure");
        let message = out[0].1.as_str().unwrap();
        assert_eq!(
            message,
            format!("the chair is {height:.1} cm high; this box has plans for 9 to 14 cm only: nothing moved")
        );
        if height == 20.0 {
            let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
            assert!(readme.replace('\n', " ").contains(message), "the README quotes the message");
        }
        assert!(!log.iter().any(|e| e["call"] == "service" && e["name"] == "ALMotion"), "{log:#?}");
    }
}

#[test]
fn the_box_runs_the_preflight_in_its_three_modes() {
    let dir = tempfile::tempdir().unwrap();
    let b = stand_box(dir.path());
    let off = start(11.5, &[("RKneePitch", 10f64.to_radians())]);
    let env = [("STSC_FAKE_ANGLES", off.as_str())];
    // check (the default): failure, with the joint, nothing moved.
    let (output, log) = run_box(&b, &[], &env, false);
    assert!(output.status.success());
    let out = outputs(&log);
    assert_eq!(out[0].0, "failure");
    let message = out[0].1.as_str().unwrap();
    assert!(
        message.starts_with("preflight: RKneePitch is at ")
            && message.ends_with(
                "(tolerance 5.0 deg); seat NAO as the plan assumes or set the Preflight parameter to approach"
            ),
        "{message}"
    );
    assert_eq!(common::assert_quiet_around(&log), ["getListData", "getAngles"]);
    // approach: to the start pose, then the plan.
    let (_, log) = run_box(&b, &[("Preflight", json!("approach")), ("Approach time (s)", json!(1.5))], &env, false);
    assert_eq!(outputs(&log), [("success".to_string(), Value::Null)]);
    let between = common::assert_quiet_around(&log);
    assert_eq!(
        between[..6],
        ["getListData", "getAngles", "stiffnessInterpolation", "angleInterpolation", "getListData", "setAngles"]
    );
    let approach = log.iter().find(|e| e["call"] == "angleInterpolation").unwrap();
    assert!(approach["times"][0][0].as_f64().unwrap() >= 1.5);
    assert!(
        log.iter()
            .any(|e| e["call"] == "logger.info"
                && e["message"].as_str().unwrap().contains("moving to the start pose first")),
        "the box says so in the robot's log"
    );
    // off: no check.
    let (_, log) = run_box(&b, &[("Preflight", json!("off"))], &env, false);
    assert_eq!(outputs(&log), [("success".to_string(), Value::Null)]);
    assert_eq!(
        common::assert_quiet_around(&log),
        ["getListData", "stiffnessInterpolation", "getListData", "setAngles"]
    );
    // A wider tolerance accepts the pose; an unknown mode is refused.
    let (_, log) = run_box(&b, &[("Preflight tolerance (deg)", json!(12.0))], &env, false);
    assert_eq!(outputs(&log), [("success".to_string(), Value::Null)]);
    let (_, log) = run_box(&b, &[("Preflight", json!("maybe"))], &env, false);
    let out = outputs(&log);
    assert!(out[0].0 == "failure" && out[0].1.as_str().unwrap().contains("expected check, approach or off"));
    assert!(!common::calls(&log).contains(&"stiffnessInterpolation"));
}

#[test]
fn on_stop_stops_the_motion_and_reports_it() {
    let dir = tempfile::tempdir().unwrap();
    let b = stand_box(dir.path());
    let angles = start(11.5, &[]);
    let (output, log) = run_box(&b, &[], &[("STSC_FAKE_ANGLES", &angles)], true);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let between = common::assert_quiet_around(&log);
    assert_eq!(
        between,
        ["getListData", "getAngles", "stiffnessInterpolation", "getListData", "setAngles", "killTasksUsingResources"]
    );
    let commands = log.iter().find(|e| e["call"] == "setAngles").unwrap();
    assert_eq!(commands["count"], 10, "the controller stops at the next cycle");
    let kill = log.iter().find(|e| e["call"] == "killTasksUsingResources").unwrap();
    assert_eq!(
        kill["names"].as_array().unwrap().len(),
        commands["joints"].as_u64().unwrap() as usize,
        "the box stops the joints it drives"
    );
    assert_eq!(outputs(&log), [("failure".to_string(), json!("stopped before the end of the motion"))]);
}

#[test]
fn plans_that_fail_their_check_are_refused_by_the_box() {
    let dir = tempfile::tempdir().unwrap();
    // On a box chair measured to +/- 0.5 cm NAO V5 stands from 10 cm: 9 and
    // 9.5 cm fail.
    let (boxes, stderr) = library(dir.path(), &["--chair", "9..10", "--step", "0.5", "--chair-style", "box"]);
    let b = &boxes[0];
    assert!(
        stderr.contains("warning: Stand up from chair 9 cm: the check says `infeasible` (`cop-outside-polygon`)")
            && stderr.contains("the box refuses that height (`--allow-infeasible` keeps its plan)"),
        "{stderr}"
    );
    assert!(
        stderr.contains(
            "check: Stand up from chair: 1 of 3 plans `stands`; failed: 9 cm (infeasible), 9.5 cm (infeasible)"
        ),
        "{stderr}"
    );
    let named =
        "Heights whose plan failed stsc's check, which the box refuses: 9 cm (infeasible), 9.5 cm (infeasible).";
    assert!(b.tooltip.contains(named), "{}", b.tooltip);
    assert!(b.script.contains(&format!("# {named}")));
    let sandbox = Sandbox::new();
    let all = plans(&sandbox, &b.script);
    assert!(all[0][4].as_str().unwrap().starts_with("infeasible: "), "{}", all[0][4]);
    assert_eq!(all[0][1], json!([]), "a failing plan is left out of the box");
    assert_eq!(all[2][4], Value::Null);
    assert!(!all[2][1].as_array().unwrap().is_empty(), "the plan that stands is in the box");
    // The box refuses a chair whose nearest plan failed: nothing moves.
    let refused = |b: &WrittenBox| {
        let angles = start(9.0, &[]);
        let (output, log) = run_box(b, &[("Chair height (cm)", json!(9.1))], &[("STSC_FAKE_ANGLES", &angles)], false);
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        assert!(
            !common::calls(&log).iter().any(|c| c.starts_with("angleInterpolation") || *c == "stiffnessInterpolation"),
            "nothing moves: {log:?}"
        );
        let out = outputs(&log);
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].0, "failure");
        let message = out[0].1.as_str().unwrap().to_string();
        assert!(message.starts_with("the plan for a 9 cm chair failed stsc's check (infeasible: "), "{message}");
        assert!(message.ends_with("): nothing moved"), "{message}");
    };
    refused(b);
    // `--allow-infeasible` keeps the failing plans' keys; the box still
    // refuses them.
    let (kept, stderr) =
        library(dir.path(), &["--chair", "9..10", "--step", "0.5", "--chair-style", "box", "--allow-infeasible"]);
    assert!(stderr.contains("its plan is kept (`--allow-infeasible`), the box refuses to play it"), "{stderr}");
    let all = plans(&sandbox, &kept[0].script);
    assert!(!all[0][1].as_array().unwrap().is_empty(), "kept: {}", all[0][1]);
    refused(&kept[0]);
    // A range where no height plans writes nothing.
    let out = stsc()
        .current_dir(dir.path())
        .args(["compile", "--chair", "8..9", "--chair-style", "box", "--motion", "stand", "-o", "None.xar"])
        .assert()
        .code(3);
    let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(
        err.contains("the plan for every chair of 8..9 cm fails its check") && err.contains("nothing written"),
        "{err}"
    );
    assert!(!dir.path().join("None.xar").exists());
    // --require: nothing written, every failing plan named.
    let out = stsc()
        .current_dir(dir.path())
        .args([
            "compile",
            "--chair",
            "9..10",
            "--step",
            "0.5",
            "--chair-style",
            "box",
            "--require",
            "stands",
            "-o",
            "Low.cbl",
        ])
        .assert()
        .code(3);
    let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(
        err.contains(
            "error: `--require stands`: 5 of 6 plans fail the check: Stand up from chair 9 cm (`infeasible`), \
                      Stand up from chair 9.5 cm (`infeasible`), Sit down on chair 9 cm"
        ),
        "{err}"
    );
    assert!(err.trim_end().ends_with("nothing written") && !dir.path().join("Low.cbl").exists());
}

#[test]
fn ranges_go_into_boxes_only() {
    let dir = tempfile::tempdir().unwrap();
    for (out, format) in [("stand.py", "python"), ("plan.json", "json"), ("stand.motion", "motion")] {
        let assert = stsc().current_dir(dir.path()).args(["compile", "--chair", "9..14", "-o", out]).assert().code(2);
        let err = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(
            err.contains("`--chair 9..14` compiles one plan per height, and only a Choregraphe box holds them all")
                && err.contains(&format!("not `{format}`")),
            "{err}"
        );
        assert_eq!(err.lines().count(), 1);
        assert!(!dir.path().join(out).exists());
    }
    for (args, needle) in [
        (vec!["--chair", "11", "--step", "0.5"], "`--step` needs a range of chair heights"),
        (vec!["--chair", "9..14", "--step", "0"], "the chair range must be positive and increasing"),
        (vec!["--chair", "14..9"], "the chair range must be positive and increasing"),
        (vec!["--chair", "9..x"], "`--chair` takes a range of centimetres like `8..14`"),
        (vec!["--chair", "4..14"], "the 4 cm chair: "),
        (vec!["--chair", "9..14", "--step", "0.01"], "a box holds at most 200"),
    ] {
        let assert =
            stsc().current_dir(dir.path()).args(["compile"]).args(&args).args(["-o", "x.cbl"]).assert().code(2);
        let err = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(!dir.path().join("x.cbl").exists());
}

/// `.xar` and project folders hold the box of `--motion`, wired into the
/// root diagram; Choregraphe 2.8's namespace on request.
#[test]
fn behaviours_and_projects_hold_the_box_of_the_motion() {
    let dir = tempfile::tempdir().unwrap();
    stsc()
        .current_dir(dir.path())
        .args(["compile", "--chair", "10..12", "--motion", "sit", "--choregraphe", "2.8", "-q", "-o", "sit.xar"])
        .assert()
        .success();
    let text = std::fs::read_to_string(dir.path().join("sit.xar")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(doc.root_element().tag_name().namespace(), Some(stsc::read::xar::NAMESPACE_SOFTBANK));
    let root = doc.root_element().first_element_child().unwrap();
    let diagram = root.descendants().find(|n| n.has_tag_name("Diagram")).unwrap();
    let boxes: Vec<_> = diagram.children().filter(|n| n.has_tag_name("Box")).collect();
    assert_eq!(boxes.len(), 1);
    assert_eq!(boxes[0].attribute("name"), Some("Sit down on chair"));
    let links: Vec<[&str; 4]> = diagram
        .children()
        .filter(|n| n.has_tag_name("Link"))
        .map(|l| ["inputowner", "indexofinput", "outputowner", "indexofoutput"].map(|a| l.attribute(a).unwrap()))
        .collect();
    assert_eq!(
        links,
        [["1", "2", "0", "2"], ["0", "4", "1", "4"], ["0", "4", "1", "5"]],
        "onStart in, both outputs out"
    );
    let b = read_box(&text, "Sit down on chair");
    assert_eq!(plans(&Sandbox::new(), &b.script).len(), 5);
    // A project folder's behaviour is the same file.
    stsc()
        .current_dir(dir.path())
        .args(["compile", "--chair", "10..12", "--motion", "sit", "--choregraphe", "2.8", "-q", "-o", "Sit/"])
        .assert()
        .success();
    let behavior: PathBuf = dir.path().join("Sit/behavior_1/behavior.xar");
    assert_eq!(std::fs::read_to_string(behavior).unwrap(), text);
    assert!(dir.path().join("Sit/Sit.pml").exists());
}

/// NAOqi 2.x runs boxes under Python 2.7: the box script does too.
#[test]
#[cfg_attr(not(stsc_python2), ignore = "needs a Python 2.7 (STSC_PYTHON2, python2.7 or python2)")]
fn the_box_runs_under_python_2_7() {
    let python = common::python2();
    let dir = tempfile::tempdir().unwrap();
    let b = stand_box(dir.path());
    let angles = start(10.5, &[]);
    let (output, log) =
        run_box_with(&python, &b, &[("Chair height (cm)", json!(10.3))], &[("STSC_FAKE_ANGLES", &angles)], false);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert_eq!(outputs(&log), [("success".to_string(), Value::Null)]);
    // The controller's reads (the preflight's, then the gates') and its
    // `setAngles` every cycle, as under Python 3.
    assert_eq!(
        common::assert_quiet_around(&log),
        ["getListData", "getAngles", "stiffnessInterpolation", "getListData", "setAngles"]
    );
    let (_, log) = run_box_with(&python, &b, &[("Chair height (cm)", json!(20.0))], &[], false);
    assert_eq!(outputs(&log)[0].0, "failure");
}
