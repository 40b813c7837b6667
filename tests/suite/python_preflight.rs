//! The preflight of generated scripts, for each runtime and export, run
//! under `python3` against the stand-in ALMotion with scripted joint
//! angles: a robot in the motion's start pose moves, one with a joint out
//! of tolerance (or a standing robot) is refused with one line naming the
//! joint and exit status 4 without anything moving, `--approach` moves it
//! to the start pose slowly first, and `--no-preflight` skips the check.
//! Every run turns breathing, the idle posture and Autonomous Life's
//! abilities off before anything moves and back on afterwards.

use crate::common;

use assert_cmd::Command;
use common::Sandbox;
use serde_json::Value;
use stsc::emit::python::{APPROACH_SPEED_FRACTION, Preflight, PythonExport, PythonOptions, Runtime, write};
use stsc::number::NumberStyle;
use stsc::robot::Robot;
use stsc::timeline::{CurveUnit, Timeline};
use stsc::{CompileRequest, compile};

fn stand_up() -> Timeline {
    compile(&CompileRequest::new(Robot::nao_v5(), 0.11)).unwrap().timeline
}

fn options(export: PythonExport, runtime: Runtime) -> PythonOptions {
    PythonOptions {
        export,
        numbers: NumberStyle::G6,
        runtime,
        comments: Vec::new(),
        controller: None,
        preflight: Some(Preflight::for_robot(&Robot::nao_v5(), 5f64.to_radians(), None)),
    }
}

const VARIANTS: [(PythonExport, Runtime); 4] = [
    (PythonExport::Bezier, Runtime::Naoqi),
    (PythonExport::Bezier, Runtime::Qi),
    (PythonExport::Simplified, Runtime::Naoqi),
    (PythonExport::Simplified, Runtime::Qi),
];

fn stderr(output: &std::process::Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Runs `text` on a robot whose measured angles are `angles` (JSON).
fn run(text: &str, angles: &str, args: &[&str], env: &[(&str, &str)]) -> (std::process::Output, Vec<Value>) {
    let sandbox = Sandbox::new();
    let script = sandbox.script("stand.py", text);
    let mut env: Vec<(&str, &str)> = env.to_vec();
    env.push(("STSC_FAKE_ANGLES", angles));
    sandbox.run_with("python3", &script, args, &env)
}

fn motion_call(export: PythonExport) -> &'static str {
    match export {
        PythonExport::Bezier => "angleInterpolationBezier",
        PythonExport::Simplified => "angleInterpolation",
    }
}

fn first_key(timeline: &Timeline, joint: &str) -> f64 {
    timeline.curve(joint).unwrap().keys[0].value
}

#[test]
fn a_pose_within_tolerance_moves() {
    let timeline = stand_up();
    // 4 degrees off on a knee, 3 on a hip, in opposite directions.
    let angles =
        common::start_angles(&timeline, &[("LKneePitch", 4f64.to_radians()), ("RHipPitch", -3f64.to_radians())]);
    for (export, runtime) in VARIANTS {
        let (output, log) = run(&write(&timeline, &options(export, runtime)).unwrap(), &angles, &[], &[]);
        assert!(output.status.success(), "{export:?} {runtime:?}: {}", stderr(&output));
        assert_eq!(common::assert_quiet_around(&log), ["getAngles", "stiffnessInterpolation", motion_call(export)]);
        assert!(stderr(&output).is_empty(), "nothing to say: {}", stderr(&output));
    }
}

#[test]
fn a_joint_out_of_tolerance_is_refused_without_moving() {
    let timeline = stand_up();
    let start = first_key(&timeline, "LKneePitch");
    let angles =
        common::start_angles(&timeline, &[("LKneePitch", 10f64.to_radians()), ("RKneePitch", 6f64.to_radians())]);
    let want = format!(
        "preflight: LKneePitch is at {:.1} deg, the motion starts at {:.1} deg (tolerance 5.0 deg); \
         put NAO in the motion's start pose or use --approach S\n",
        start.to_degrees() + 10.0,
        start.to_degrees()
    );
    for (export, runtime) in VARIANTS {
        let (output, log) = run(&write(&timeline, &options(export, runtime)).unwrap(), &angles, &[], &[]);
        assert_eq!(output.status.code(), Some(4), "{export:?} {runtime:?}: {}", stderr(&output));
        assert_eq!(stderr(&output), want, "the worst joint, in one line");
        assert_eq!(common::assert_quiet_around(&log), ["getAngles"], "nothing stiffened, nothing moved");
        assert!(log.iter().all(|e| e.get("error").is_none()), "{log:#?}");
        // A wider tolerance lets it start.
        let (output, log) =
            run(&write(&timeline, &options(export, runtime)).unwrap(), &angles, &["--preflight-tolerance", "12"], &[]);
        assert!(output.status.success(), "{}", stderr(&output));
        assert!(common::calls(&log).contains(&motion_call(export)));
    }
}

/// NAO standing in `standinit` instead of sitting: the preflight names
/// the joint farthest from the seated start.
#[test]
fn a_standing_robot_is_refused() {
    let robot = Robot::nao_v5();
    let timeline = stand_up();
    let standing = robot.posture("standinit").expect("NAO V5 has standinit");
    let standing_angle = |joint: &str| {
        let i = robot.joint_index(joint).unwrap();
        standing.values.iter().find(|(j, _)| *j == i).map(|(_, v)| *v)
    };
    let mut angles = serde_json::Map::new();
    let mut worst = ("", 0.0);
    for curve in timeline.curves.iter().filter(|c| c.unit != CurveUnit::Ratio) {
        let angle = standing_angle(&curve.joint).unwrap_or(curve.keys[0].value);
        angles.insert(curve.joint.clone(), serde_json::json!(angle));
        let off = (angle - curve.keys[0].value).abs();
        if off > worst.1 {
            worst = (curve.joint.as_str(), off);
        }
    }
    assert!(worst.1 > 1.0, "standing is far from seated: {worst:?}");
    let angles = Value::Object(angles).to_string();
    for (export, runtime) in VARIANTS {
        let (output, log) = run(&write(&timeline, &options(export, runtime)).unwrap(), &angles, &[], &[]);
        assert_eq!(output.status.code(), Some(4), "{}", stderr(&output));
        let err = stderr(&output);
        assert!(err.starts_with(&format!("preflight: {} is at ", worst.0)), "{err}");
        assert_eq!(err.lines().count(), 1);
        assert_eq!(common::assert_quiet_around(&log), ["getAngles"]);
    }
}

#[test]
fn approach_moves_to_the_start_pose_slowly_first() {
    let robot = Robot::nao_v5();
    let timeline = stand_up();
    let offsets = [("LKneePitch", -0.6), ("RKneePitch", -0.6), ("LHipPitch", 0.3), ("HeadYaw", 0.2)];
    let angles = common::start_angles(&timeline, &offsets);
    for (export, runtime) in VARIANTS {
        for min_s in [0.5f64, 9.0] {
            let text = write(&timeline, &options(export, runtime)).unwrap();
            let (output, log) = run(&text, &angles, &["--approach", &min_s.to_string()], &[]);
            assert!(output.status.success(), "{}", stderr(&output));
            let between = common::assert_quiet_around(&log);
            let motion = motion_call(export);
            let want = if motion == "angleInterpolation" {
                vec!["getAngles", "stiffnessInterpolation", "angleInterpolation", "angleInterpolation"]
            } else {
                vec!["getAngles", "stiffnessInterpolation", "angleInterpolation", motion]
            };
            assert_eq!(between, want, "stiffness, then the approach, then the motion");
            let approach = log.iter().find(|e| e["call"] == "angleInterpolation").unwrap();
            assert_eq!(approach["absolute"], true);
            // Every driven joint but the hands goes to its first key.
            let names: Vec<&str> = approach["names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
            let want_names: Vec<&str> =
                timeline.curves.iter().filter(|c| c.unit != CurveUnit::Ratio).map(|c| c.joint.as_str()).collect();
            let mut sorted = want_names.clone();
            sorted.sort_unstable();
            assert_eq!(names, sorted);
            // Over the slowest joint's time at its safe speed, or min_s.
            let slowest = offsets
                .iter()
                .map(|(j, off)| off.abs() / (APPROACH_SPEED_FRACTION * robot.joint(j).unwrap().velocity_rad_s))
                .fold(0.0, f64::max);
            let duration = min_s.max(slowest);
            // Within the 6 significant digits the script prints keys and
            // speeds with.
            let printed = |got: f64, want: f64| (got - want).abs() <= 1e-5 * want.abs() + 1e-7;
            for (i, name) in names.iter().enumerate() {
                let target = approach["angles"][i][0].as_f64().unwrap();
                assert!(printed(target, first_key(&timeline, name)), "{name}: {target}");
                let t = approach["times"][i][0].as_f64().unwrap();
                assert!(printed(t, duration), "{name}: {t} s, want {duration} s");
            }
            let err = stderr(&output);
            assert!(
                err.contains("preflight: LKneePitch is at ")
                    && err.ends_with(&format!("moving to the start pose first, over {duration:.1} s\n")),
                "{err}"
            );
        }
    }
}

#[test]
fn no_preflight_starts_from_any_pose() {
    let timeline = stand_up();
    let far = common::start_angles(&timeline, &[("LKneePitch", 1.0)]);
    for (export, runtime) in VARIANTS {
        // The script's own switch...
        let text = write(&timeline, &options(export, runtime)).unwrap();
        let (output, log) = run(&text, &far, &["--no-preflight"], &[]);
        assert!(output.status.success(), "{}", stderr(&output));
        assert_eq!(common::assert_quiet_around(&log), ["stiffnessInterpolation", motion_call(export)]);
        // ... and a script written without a preflight.
        let mut o = options(export, runtime);
        o.preflight = None;
        let text = write(&timeline, &o).unwrap();
        assert!(!text.contains("getAngles") && !text.contains("--approach"));
        let (output, log) = run(&text, &far, &[], &[]);
        assert!(output.status.success(), "{}", stderr(&output));
        assert_eq!(common::assert_quiet_around(&log), ["stiffnessInterpolation", motion_call(export)]);
        let (output, _) = run(&text, &far, &["--approach", "2"], &[]);
        assert_eq!(output.status.code(), Some(2), "no such option");
    }
}

#[test]
fn bad_script_arguments_exit_2() {
    let timeline = stand_up();
    let text = write(&timeline, &options(PythonExport::Bezier, Runtime::Naoqi)).unwrap();
    let angles = common::start_angles(&timeline, &[]);
    for args in [["--preflight-tolerance", "0"], ["--preflight-tolerance", "nan"], ["--approach", "-1"]] {
        let (output, log) = run(&text, &angles, &args, &[]);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        assert!(stderr(&output).contains(args[0]), "{}", stderr(&output));
        assert!(log.is_empty(), "nothing contacted");
    }
}

/// Older robots: no ALAutonomousLife at all, or one without autonomous
/// abilities (NAOqi before 2.5); and a robot whose switches are already off.
#[test]
fn robots_without_autonomous_life_still_play() {
    let timeline = stand_up();
    let angles = common::start_angles(&timeline, &[]);
    for (export, runtime) in VARIANTS {
        let text = write(&timeline, &options(export, runtime)).unwrap();
        for (life, want_life) in [("absent", 0), ("old", 2)] {
            let (output, log) = run(&text, &angles, &[], &[("STSC_FAKE_LIFE", life)]);
            assert!(output.status.success(), "{life}: {}", stderr(&output));
            let calls: Vec<&str> =
                common::calls(&log).into_iter().filter(|c| !matches!(*c, "ALProxy" | "connect" | "service")).collect();
            let mut want =
                vec!["getBreathEnabled", "setBreathEnabled", "getIdlePostureEnabled", "setIdlePostureEnabled"];
            want.extend(std::iter::repeat_n("getAutonomousAbilityEnabled", want_life));
            want.extend(["getAngles", "stiffnessInterpolation", motion_call(export)]);
            want.extend(["setIdlePostureEnabled", "setBreathEnabled"]);
            assert_eq!(calls, want, "{life}");
        }
        // Nothing on: nothing to turn off, nothing to turn back on.
        let env =
            [("STSC_FAKE_BREATH", "0"), ("STSC_FAKE_IDLE", "0"), ("STSC_FAKE_LIFE", "{\"BasicAwareness\": false}")];
        let (output, log) = run(&text, &angles, &[], &env);
        assert!(output.status.success(), "{}", stderr(&output));
        assert!(!common::calls(&log).iter().any(|c| c.starts_with("set")), "{:?}", common::calls(&log));
    }
}

/// `stsc compile`'s options become the script's defaults.
#[test]
fn compile_options_set_the_scripts_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let stsc = || Command::cargo_bin("stsc").unwrap();
    let timeline = stand_up();
    let standing = common::start_angles(&timeline, &[("LKneePitch", -1.0)]);
    let write_script = |name: &str, args: &[&str]| {
        let path = dir.path().join(name);
        stsc().args(["compile", "--chair", "11", "-q", "-o"]).arg(&path).args(args).assert().success();
        std::fs::read_to_string(path).unwrap()
    };
    // The default: refuse, with the plan's hint.
    let (output, _) = run(&write_script("check.py", &[]), &standing, &[], &[]);
    assert_eq!(output.status.code(), Some(4));
    assert!(stderr(&output).ends_with("; seat NAO as the plan assumes or use --approach S\n"), "{}", stderr(&output));
    // --approach 2: moves there first.
    let (output, log) = run(&write_script("approach.py", &["--approach", "2"]), &standing, &[], &[]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(common::calls(&log).contains(&"angleInterpolation"));
    // A wider tolerance, still narrower than the 57 degrees off.
    let (output, _) = run(&write_script("wide.py", &["--preflight-tolerance", "40"]), &standing, &[], &[]);
    assert_eq!(output.status.code(), Some(4));
    assert!(stderr(&output).contains("(tolerance 40.0 deg)"), "{}", stderr(&output));
    // --no-preflight: no check at all.
    let text = write_script("none.py", &["--no-preflight"]);
    let (output, log) = run(&text, &standing, &[], &[]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(!common::calls(&log).contains(&"getAngles"));
    // The sit-down script's hint.
    let (output, _) = run(&write_script("sit.py", &["--motion", "sit"]), &standing, &[], &[]);
    assert!(stderr(&output).contains("stand NAO in front of the chair as the plan assumes"), "{}", stderr(&output));
    for (args, needle) in [
        (vec!["--preflight-tolerance", "60"], "`--preflight-tolerance` must be between 0.1 and 45 degrees"),
        (vec!["--preflight-tolerance", "0"], "`--preflight-tolerance` must be between"),
        (vec!["--approach=-1"], "`--approach` must be between 0 and 60 s"),
        (vec!["--approach", "2", "--no-preflight"], "cannot be used with"),
    ] {
        let out = stsc().args(["compile", "--chair", "11", "-o", "-"]).args(&args).assert().code(2);
        let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// The README quotes `stsc compile --chair 11 -o stand.py`'s script and a
/// refusal of its preflight: both must be current.
#[test]
fn the_readme_quotes_the_current_script_and_refusal() {
    let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("stand.py");
    Command::cargo_bin("stsc").unwrap().args(["compile", "--chair", "11", "-q", "-o"]).arg(&path).assert().success();
    let script = std::fs::read_to_string(&path).unwrap();
    let excerpt = readme
        .split("`stand.py` is a Choregraphe \"bezier export\"")
        .nth(1)
        .and_then(|rest| rest.split("```python\n").nth(1))
        .and_then(|rest| rest.split("\n```").next())
        .expect("the README quotes stand.py");
    let quoted: Vec<&str> = excerpt.lines().filter(|l| !l.is_empty() && !l.contains("...")).collect();
    assert!(quoted.len() > 30, "{quoted:?}");
    for line in quoted {
        assert!(script.lines().any(|l| l == line), "README line not in the script: {line}");
    }
    // The refusal the README shows: the knee at 35.2 degrees.
    let shown =
        readme.lines().find(|l| l.starts_with("preflight: LKneePitch is at ")).expect("the README shows a refusal");
    let timeline = stand_up();
    let knee = first_key(&timeline, "LKneePitch");
    let angles = common::start_angles(&timeline, &[("LKneePitch", 35.2f64.to_radians() - knee)]);
    let (output, _) = run(&script, &angles, &[], &[]);
    assert_eq!(output.status.code(), Some(4));
    assert_eq!(stderr(&output).trim_end(), shown);
}
