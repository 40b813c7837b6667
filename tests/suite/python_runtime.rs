//! Runs the generated Python exports under `python3` against the project's
//! stand-ins for NAOqi and qi (`tests/python/`), which check every ALMotion
//! call the way the robot needs it and log it; then checks the log against
//! the timeline that was written. Also checks that the scripts are valid
//! Python 2.7 (with parso 0.7's grammar) and Python 3.
//!
//! Needs `python3` (CI has it). The Python 2.7 grammar check needs the PyPI
//! package `parso==0.7.1`, and running the scripts under Python 2.7 a real
//! one (`$STSC_PYTHON2`, `python2.7` or `python2`); where `build.rs` found
//! them missing those tests are ignored, and run anyway
//! (`--include-ignored`, as `.ci/run` does) they fail without them.

use crate::common;

use std::path::PathBuf;
use std::process::{Command, Output};

use common::Sandbox;

use serde_json::Value;
use stsc::emit::python::{BoxPlan, BoxScript, Preflight, PythonExport, PythonOptions, Runtime, write};
use stsc::number::NumberStyle;
use stsc::robot::Robot;
use stsc::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

/// A whole-body NAO V5 timeline: every joint of the robot, keys at frames
/// 15, 40 and 70 (25 fps), inside the joint limits, with explicit Bezier
/// handles at a third of each interval (type 2) and a non-zero slope at the
/// middle key.
fn whole_body() -> Timeline {
    let robot = Robot::nao_v5();
    let frames = [15.0, 40.0, 70.0];
    let fractions = [0.35, 0.55, 0.7];
    let curves = robot
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let (lo, hi) = (joint.limits.lower, joint.limits.upper);
            let times: Vec<f64> = frames.iter().map(|f| f / 25.0).collect();
            let values: Vec<f64> = fractions.iter().map(|p| lo + (hi - lo) * (p + 0.01 * j as f64).min(0.95)).collect();
            let keys = (0..3)
                .map(|i| {
                    let before = if i == 0 { times[0] } else { times[i] - times[i - 1] };
                    let after = if i < 2 { times[i + 1] - times[i] } else { 0.0 };
                    let slope = if i == 1 { (values[2] - values[0]) / (times[2] - times[0]) * 0.5 } else { 0.0 };
                    Key {
                        time_s: times[i],
                        value: values[i],
                        left: Handle {
                            interpolation: Interpolation::Bezier,
                            dt_s: -before / 3.0,
                            dv: -slope * before / 3.0,
                        },
                        right: Handle {
                            interpolation: Interpolation::Bezier,
                            dt_s: after / 3.0,
                            dv: slope * after / 3.0,
                        },
                    }
                })
                .collect();
            Curve { joint: joint.name.clone(), unit: joint.unit, muted: false, keys }
        })
        .collect();
    Timeline { fps: 25, start_frame: 0, curves }
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// How far a printed number may be from the timeline's: 6 significant
/// digits or 5 decimals, plus single-precision rounding of times and values.
fn close(got: f64, want: f64, style: NumberStyle) -> bool {
    let printed = match style {
        NumberStyle::G6 => 5e-6 * want.abs() + 1e-300,
        NumberStyle::Fixed5 => 5e-6,
    };
    (got - want).abs() <= printed * (1.0 + 1e-9) + 6e-8 * want.abs()
}

fn numbers(value: &Value) -> Vec<f64> {
    value.as_array().expect("a list").iter().map(|v| v.as_f64().expect("a number")).collect()
}

/// The lists ALMotion received equal the timeline, joint by joint, within
/// the print precision.
fn assert_lists_match(
    timeline: &Timeline,
    names: &Value,
    times: &Value,
    keys: &Value,
    export: PythonExport,
    style: NumberStyle,
) {
    let mut curves: Vec<&Curve> = timeline.curves.iter().collect();
    curves.sort_by(|a, b| a.joint.cmp(&b.joint));
    let names: Vec<&str> = names.as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    let want: Vec<&str> = curves.iter().map(|c| c.joint.as_str()).collect();
    assert_eq!(names, want);
    for (j, curve) in curves.iter().enumerate() {
        let t = numbers(&times[j]);
        assert_eq!(t.len(), curve.keys.len(), "{}", curve.joint);
        for (k, key) in curve.keys.iter().enumerate() {
            assert!(close(t[k], key.time_s, style), "{} times[{k}]: {} vs {}", curve.joint, t[k], key.time_s);
            let got = &keys[j][k];
            match export {
                PythonExport::Simplified => {
                    let v = got.as_f64().expect("a plain value");
                    assert!(close(v, key.value, style), "{} keys[{k}]: {v} vs {}", curve.joint, key.value);
                }
                PythonExport::Bezier => {
                    let v = got[0].as_f64().unwrap();
                    assert!(close(v, key.value, style), "{} keys[{k}]: {v} vs {}", curve.joint, key.value);
                    for (side, handle) in [(1, key.left), (2, key.right)] {
                        let h = &got[side];
                        assert_eq!(h[0].as_u64(), Some(u64::from(handle.interpolation.code())));
                        let (dt, dv) = (h[1].as_f64().unwrap(), h[2].as_f64().unwrap());
                        assert!(
                            close(dt, handle.dt_s, style),
                            "{} keys[{k}][{side}] dt {dt} vs {}",
                            curve.joint,
                            handle.dt_s
                        );
                        assert!(
                            close(dv, handle.dv, style),
                            "{} keys[{k}][{side}] dv {dv} vs {}",
                            curve.joint,
                            handle.dv
                        );
                    }
                }
            }
        }
    }
}

fn options(export: PythonExport, numbers: NumberStyle, runtime: Runtime) -> PythonOptions {
    PythonOptions {
        export,
        numbers,
        runtime,
        comments: vec!["test motion for stsc's runtime checks".into()],
        controller: None,
        preflight: Some(Preflight::for_robot(&Robot::nao_v5(), 5f64.to_radians(), None)),
    }
}

/// Runs `script` on a robot in the timeline's start pose.
fn run_ready(
    sandbox: &Sandbox,
    python: &str,
    script: &std::path::Path,
    timeline: &Timeline,
    args: &[&str],
) -> (Output, Vec<Value>) {
    let angles = common::start_angles(timeline, &[]);
    sandbox.run_with(python, script, args, &[("STSC_FAKE_ANGLES", &angles)])
}

/// Checks the log of one run: the connection, the robot quieted, the
/// preflight reading the angles of every driven joint but the hands, the
/// stiffness ramp over every driven joint (legs included) before the
/// motion, the motion itself, and the robot restored.
fn check_log(entries: &[Value], timeline: &Timeline, o: &PythonOptions, ip: &str, port: u64) {
    let calls = common::calls(entries);
    let motion_call = match o.export {
        PythonExport::Bezier => "angleInterpolationBezier",
        PythonExport::Simplified => "angleInterpolation",
    };
    let connect = match o.runtime {
        Runtime::Naoqi => vec!["ALProxy", "ALProxy"],
        Runtime::Qi => vec!["connect", "service", "service"],
        Runtime::None => unreachable!(),
    };
    assert_eq!(calls[..connect.len()], connect, "{entries:#?}");
    let between = common::assert_quiet_around(entries);
    assert_eq!(between, ["getAngles", "stiffnessInterpolation", motion_call], "{entries:#?}");
    assert!(entries.iter().all(|e| e.get("error").is_none()), "{entries:#?}");
    match o.runtime {
        Runtime::Naoqi => {
            for (entry, module) in entries.iter().zip(["ALMotion", "ALAutonomousLife"]) {
                assert_eq!(entry["module"], module);
                assert_eq!(entry["ip"], ip);
                assert_eq!(entry["port"].as_u64(), Some(port));
            }
        }
        _ => {
            assert_eq!(entries[0]["url"], format!("tcp://{ip}:{port}"));
            assert_eq!(entries[1]["name"], "ALMotion");
            assert_eq!(entries[2]["name"], "ALAutonomousLife");
        }
    }
    let at = |call: &str| entries.iter().find(|e| e["call"] == call).unwrap();
    let read: Vec<&str> = at("getAngles")["names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    let mut want: Vec<&str> =
        timeline.curves.iter().filter(|c| c.unit != CurveUnit::Ratio).map(|c| c.joint.as_str()).collect();
    want.sort_unstable();
    assert_eq!(read, want, "the preflight reads every driven joint but the hands");
    assert_eq!(at("getAngles")["sensors"], true, "measured angles, not commands");
    let stiffness = at("stiffnessInterpolation");
    let stiff: Vec<&str> = stiffness["names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    for curve in &timeline.curves {
        assert!(stiff.contains(&curve.joint.as_str()), "{} is not stiffened", curve.joint);
    }
    for leg in ["LHipPitch", "RHipPitch", "LKneePitch", "RKneePitch", "LAnklePitch", "RAnklePitch"] {
        assert!(stiff.contains(&leg), "leg joint {leg} not stiffened");
    }
    assert_eq!(stiffness["stiffness"].as_f64(), Some(1.0));
    assert!(stiffness["times"].as_f64().is_some_and(|t| t >= 0.5), "a gentle ramp, not a jump");
    let motion = at(motion_call);
    match o.export {
        PythonExport::Bezier => {
            assert_lists_match(timeline, &motion["names"], &motion["times"], &motion["keys"], o.export, o.numbers)
        }
        PythonExport::Simplified => {
            assert_eq!(motion["absolute"], true);
            assert_lists_match(timeline, &motion["names"], &motion["times"], &motion["angles"], o.export, o.numbers)
        }
    }
}

#[test]
fn every_runtime_and_export_plays_on_the_stand_ins() {
    let sandbox = Sandbox::new();
    let timeline = whole_body();
    assert_eq!(timeline.curves.len(), 26);
    for export in [PythonExport::Bezier, PythonExport::Simplified] {
        for numbers in [NumberStyle::G6, NumberStyle::Fixed5] {
            for runtime in [Runtime::Naoqi, Runtime::Qi] {
                let o = options(export, numbers, runtime);
                let text = write(&timeline, &o).expect("a valid timeline");
                let script = sandbox.script(&format!("{export:?}-{numbers:?}-{runtime:?}.py"), &text);
                let (output, entries) = run_ready(&sandbox, "python3", &script, &timeline, &[]);
                assert!(output.status.success(), "{}: {}", script.display(), stderr(&output));
                check_log(&entries, &timeline, &o, "127.0.0.1", 9559);
                // --ip and --port reach the connection.
                let (output, entries) =
                    run_ready(&sandbox, "python3", &script, &timeline, &["--ip", "192.0.2.7", "--port", "9600"]);
                assert!(output.status.success(), "{}: {}", script.display(), stderr(&output));
                check_log(&entries, &timeline, &o, "192.0.2.7", 9600);
            }
        }
    }
}

#[test]
fn runtime_none_only_defines_the_lists() {
    let sandbox = Sandbox::new();
    let timeline = whole_body();
    for export in [PythonExport::Bezier, PythonExport::Simplified] {
        for numbers in [NumberStyle::G6, NumberStyle::Fixed5] {
            let o = options(export, numbers, Runtime::None);
            let script = sandbox.script(&format!("none-{export:?}-{numbers:?}.py"), &write(&timeline, &o).unwrap());
            let (output, entries) = sandbox.run("python3", &script, &[]);
            assert!(output.status.success(), "{}", stderr(&output));
            assert!(entries.is_empty(), "no ALMotion call: {entries:?}");
            // The lists as Python builds them.
            let dump = sandbox.dir.path().join("lists.json");
            let extract = "import json, runpy, sys\n\
                g = runpy.run_path(sys.argv[1])\n\
                json.dump({'names': g['names'], 'times': g['times'], 'keys': g['keys']}, open(sys.argv[2], 'w'))\n";
            let extractor = sandbox.script("extract.py", extract);
            let status = Command::new("python3").arg(&extractor).arg(&script).arg(&dump).status().unwrap();
            assert!(status.success());
            let lists: Value = serde_json::from_str(&std::fs::read_to_string(&dump).unwrap()).unwrap();
            assert_lists_match(&timeline, &lists["names"], &lists["times"], &lists["keys"], export, numbers);
        }
    }
}

/// The stand-ins can fail: each broken call is refused, and the script
/// exits with an error.
#[test]
fn the_stand_ins_refuse_what_almotion_would() {
    let sandbox = Sandbox::new();
    let timeline = whole_body();
    let lists = write(&timeline, &options(PythonExport::Bezier, NumberStyle::G6, Runtime::None)).unwrap();
    let play = "from naoqi import ALProxy\nmotion = ALProxy(\"ALMotion\", \"127.0.0.1\", 9559)\n";
    let stiffen = "motion.stiffnessInterpolation(names, 1.0, 1.0)\n";
    let bezier = "motion.angleInterpolationBezier(names, times, keys)\n";
    let cases = [
        ("", "has stiffness 0"),
        ("names[0] = 'Tail'\n", "unknown joint name"),
        ("times[3] = [1.6, 0.6, 2.8]\n", "is not after"),
        ("times[3][0] = 0.0\n", "times must be > 0"),
        ("keys.pop()\n", "they must be equal"),
        ("keys[2] = keys[2][:2]\n", "3 times but keys"),
        ("keys[1][0][1][0] = 4\n", "expected 0, 1, 2 or 3"),
        ("keys[1][0][0] = 10.0\n", "outside the joint limits"),
        ("keys[1][1][2][1] = 1.1\n", "overlap"),
        ("keys[1][1][1][1] = 0.5\n", "left handle dt"),
        ("keys[1][0] = [0.1, [2, 0, 0]]\n", "expected [value, handle, handle]"),
    ];
    for (i, (edit, want)) in cases.iter().enumerate() {
        let prelude = if edit.is_empty() { "" } else { stiffen };
        let text = format!("{lists}\n{play}{prelude}{edit}{bezier}");
        let script = sandbox.script(&format!("broken-{i}.py"), &text);
        let (output, entries) = sandbox.run("python3", &script, &[]);
        assert!(!output.status.success(), "case {i} ({edit:?}) was accepted");
        let err = stderr(&output);
        assert!(err.contains(want), "case {i}: expected {want:?} in {err}");
        let last = entries.last().expect("the refused call is logged");
        assert!(last["error"].as_str().is_some_and(|e| e.contains(want)), "{last}");
    }
    // A generated script whose motion breaks a limit fails cleanly through
    // its footer, with a one-line message and status 1.
    let mut outside = timeline.clone();
    outside.curves[0].keys[1].value = 9.0;
    let text = write(&outside, &options(PythonExport::Bezier, NumberStyle::G6, Runtime::Naoqi)).unwrap();
    let script = sandbox.script("outside.py", &text);
    let (output, entries) = run_ready(&sandbox, "python3", &script, &outside, &[]);
    assert_eq!(output.status.code(), Some(1));
    // The robot is turned back to how it was, also when the motion fails.
    assert_eq!(
        common::assert_quiet_around(&entries),
        ["getAngles", "stiffnessInterpolation", "angleInterpolationBezier"]
    );
    assert!(stderr(&output).starts_with("the motion failed: ALMotion (stand-in): "), "{}", stderr(&output));
}

/// The runtime controller of the 11 cm stand-up plan.
fn stand_up_controller() -> Option<stsc::controller::Controller> {
    stsc::compile(&stsc::CompileRequest::new(Robot::nao_v5(), 0.11)).unwrap().controller
}

fn all_variants() -> Vec<(String, String)> {
    let timeline = whole_body();
    let mut out = Vec::new();
    for export in [PythonExport::Bezier, PythonExport::Simplified] {
        for numbers in [NumberStyle::G6, NumberStyle::Fixed5] {
            for runtime in [Runtime::Naoqi, Runtime::Qi, Runtime::None] {
                let o = options(export, numbers, runtime);
                out.push((format!("{export:?}-{numbers:?}-{runtime:?}.py"), write(&timeline, &o).unwrap()));
            }
        }
        // The runtime controller adds code to both runtimes (Bezier exports).
        for runtime in [Runtime::Naoqi, Runtime::Qi] {
            if export == PythonExport::Bezier {
                let mut o = options(export, NumberStyle::G6, runtime);
                o.controller = stand_up_controller();
                out.push((format!("{export:?}-controller-{runtime:?}.py"), write(&timeline, &o).unwrap()));
            }
            // Without the preflight, and with an approach.
            let mut o = options(export, NumberStyle::G6, runtime);
            o.preflight = None;
            out.push((format!("{export:?}-no-preflight-{runtime:?}.py"), write(&timeline, &o).unwrap()));
            let mut o = options(export, NumberStyle::G6, runtime);
            o.preflight.as_mut().unwrap().approach_s = Some(2.5);
            out.push((format!("{export:?}-approach-{runtime:?}.py"), write(&timeline, &o).unwrap()));
        }
    }
    // A Choregraphe box's script (NAOqi 2.x runs boxes under Python 2.7).
    let notes = ["check: stands".to_string()];
    let plans: Vec<BoxPlan<'_>> = [10.0, 10.5]
        .iter()
        .map(|&h| BoxPlan {
            chair_height_cm: h,
            timeline: &timeline,
            notes: &notes,
            check_failed: Some("a \"quoted\" reason"),
            controller: None,
        })
        .collect();
    let preflight = Preflight::for_robot(&Robot::nao_v5(), 5f64.to_radians(), None);
    let script = BoxScript { comments: &[], plans: &plans, numbers: NumberStyle::G6, preflight: &preflight };
    out.push(("box.py".to_string(), stsc::emit::python::box_script(&script).unwrap()));
    out
}

#[test]
fn generated_scripts_are_valid_python_3() {
    let sandbox = Sandbox::new();
    let scripts: Vec<PathBuf> = all_variants().iter().map(|(name, text)| sandbox.script(name, text)).collect();
    let compile =
        sandbox.script("compile3.py", "import sys\nfor p in sys.argv[1:]:\n    compile(open(p).read(), p, 'exec')\n");
    let output = Command::new("python3").arg(&compile).args(&scripts).output().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    // The check can fail: Choregraphe's own footer is not Python 3.
    let choregraphe =
        sandbox.script("choregraphe_footer.py", "try:\n  pass\nexcept BaseException, err:\n  print err\n");
    let output = Command::new("python3").arg(&compile).arg(&choregraphe).output().unwrap();
    assert!(!output.status.success(), "Python 3 must refuse Choregraphe's Python 2 footer");
}

#[test]
#[cfg_attr(not(stsc_parso07), ignore = "needs parso 0.7 for python3 (python3 -m pip install parso==0.7.1)")]
fn generated_scripts_are_valid_python_2_7() {
    let sandbox = Sandbox::new();
    let scripts: Vec<PathBuf> = all_variants().iter().map(|(name, text)| sandbox.script(name, text)).collect();
    // parso 0.7's grammar (0.8 dropped Python 2.7's).
    let checker = sandbox.script(
        "check27.py",
        "import sys\n\
         try:\n    import parso\nexcept ImportError:\n    sys.exit(3)\n\
         if not parso.__version__.startswith('0.7'):\n    sys.exit(3)\n\
         grammar = parso.load_grammar(version='2.7')\n\
         bad = 0\n\
         for path in sys.argv[1:]:\n\
         \x20   for e in grammar.iter_errors(grammar.parse(open(path).read())):\n\
         \x20       bad += 1\n\
         \x20       print('%s:%d:%d: %s' % (path, e.start_pos[0], e.start_pos[1] + 1, e.message))\n\
         sys.exit(1 if bad else 0)\n",
    );
    let output = Command::new("python3").arg(&checker).args(&scripts).output().unwrap();
    assert_ne!(
        output.status.code(),
        Some(3),
        "this test needs parso 0.7 for python3 (python3 -m pip install parso==0.7.1)"
    );
    assert!(output.status.success(), "{}{}", String::from_utf8_lossy(&output.stdout), stderr(&output));
    // The check can fail: Python-3-only syntax is refused.
    let py3_only = sandbox.script("py3_only.py", "def f(*, a):\n    return a\nprint(1, end='')\n");
    let output = Command::new("python3").arg(&checker).arg(&py3_only).output().unwrap();
    assert_eq!(output.status.code(), Some(1), "parso's 2.7 grammar must refuse keyword-only arguments");
}

#[test]
#[cfg_attr(not(stsc_python2), ignore = "needs a Python 2.7 (STSC_PYTHON2, python2.7 or python2)")]
fn naoqi_scripts_run_under_python_2_7() {
    let python = common::python2();
    let sandbox = Sandbox::new();
    let timeline = whole_body();
    for export in [PythonExport::Bezier, PythonExport::Simplified] {
        for runtime in [Runtime::Naoqi, Runtime::Qi] {
            let o = options(export, NumberStyle::G6, runtime);
            let script = sandbox.script(&format!("py2-{export:?}-{runtime:?}.py"), &write(&timeline, &o).unwrap());
            let (output, entries) = run_ready(&sandbox, &python, &script, &timeline, &[]);
            assert!(output.status.success(), "{}", stderr(&output));
            check_log(&entries, &timeline, &o, "127.0.0.1", 9559);
        }
    }
}
