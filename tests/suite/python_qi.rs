//! The `--runtime qi` scripts against the real thing: PyPI's `qi` package
//! (3.1.5, SoftBank's LibQi Python bindings). A standalone qi session on a
//! free local port (`tests/python/qi_robot/serve.py`) serves ALMotion,
//! ALMemory and ALAutonomousLife backed by the project's stand-ins, the
//! generated script connects to it with `--ip 127.0.0.1 --port PORT`,
//! finds its services and sends its lists over real libqi messaging; the
//! test then checks what the services received.
//!
//! Needs `python3` with `qi` importable (`python3 -m pip install
//! qi==3.1.5`); where `build.rs` found none the tests are ignored, and run
//! anyway (`--include-ignored`, as `.ci/run` does) they fail without it.

use crate::common;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Output, Stdio};

use common::Sandbox;
use serde_json::Value;
use stsc::emit::python::{Preflight, PythonExport, PythonOptions, Runtime, write};
use stsc::number::NumberStyle;
use stsc::robot::Robot;
use stsc::timeline::Timeline;
use stsc::{CompileRequest, compile};

/// Fails the calling test unless the real `qi` can be imported.
fn require_qi() {
    let ok = Command::new("python3")
        .args(["-c", "import qi, sys; sys.exit(0 if qi.__version__.startswith('3.') else 1)"])
        .env_remove("PYTHONPATH")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(ok, "this test needs PyPI's qi 3.x for python3 (python3 -m pip install qi==3.1.5)");
}

/// A stand-in robot behind a real qi session; killed when dropped.
struct StandInRobot {
    child: Child,
    port: u16,
    log: std::path::PathBuf,
}

impl Drop for StandInRobot {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl StandInRobot {
    fn start(sandbox: &Sandbox, name: &str, env: &[(&str, &str)]) -> StandInRobot {
        let log = sandbox.dir.path().join(format!("{name}.log.json"));
        let serve = common::root().join("tests/python/qi_robot/serve.py");
        let mut child = Command::new("python3")
            .arg(serve)
            .env_remove("PYTHONPATH")
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .env("STSC_FAKE_NAOQI_LOG", &log)
            .env("STSC_FAKE_NAOQI_LIMITS", sandbox.limits())
            .envs(env.iter().copied())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("python3 runs");
        // libqi logs to standard output too: wait for the ready line.
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        let url = loop {
            match lines.next() {
                Some(Ok(line)) if line.starts_with("ready ") => break line["ready ".len()..].to_string(),
                Some(Ok(_)) => continue,
                _ => panic!("the stand-in robot exited before it was ready"),
            }
        };
        let port = url.rsplit(':').next().unwrap().parse().unwrap();
        StandInRobot { child, port, log }
    }

    /// Runs `script` against this robot with the real qi.
    fn run(&self, sandbox: &Sandbox, name: &str, script: &str, args: &[&str]) -> (Output, Vec<Value>) {
        let _ = std::fs::remove_file(&self.log);
        let path = sandbox.script(name, script);
        let port = self.port.to_string();
        let output = Command::new("python3")
            .arg(&path)
            .args(["--ip", "127.0.0.1", "--port", &port])
            .args(args)
            .env_remove("PYTHONPATH")
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .output()
            .unwrap();
        let log = std::fs::read_to_string(&self.log).map_or(Vec::new(), |t| serde_json::from_str(&t).unwrap());
        (output, log)
    }
}

fn stand_up() -> Timeline {
    compile(&CompileRequest::new(Robot::nao_v5(), 0.11)).unwrap().timeline
}

fn script(timeline: &Timeline, export: PythonExport) -> String {
    let options = PythonOptions {
        export,
        numbers: NumberStyle::G6,
        runtime: Runtime::Qi,
        comments: Vec::new(),
        controller: None,
        preflight: Some(Preflight::for_robot(&Robot::nao_v5(), 5f64.to_radians(), None)),
    };
    write(timeline, &options).unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The script's lists as Python builds them, to compare with what ALMotion
/// received on the other side of the session.
fn lists(sandbox: &Sandbox, text: &str) -> Value {
    let path = sandbox.script("lists.py", text);
    let dump = sandbox.dir.path().join("lists.json");
    let extract = "import json, runpy, sys\n\
        g = runpy.run_path(sys.argv[1], run_name='lists')\n\
        json.dump([g['names'], g['times'], g['keys']], open(sys.argv[2], 'w'))\n";
    let extractor = sandbox.script("extract.py", extract);
    let status =
        Command::new("python3").arg(&extractor).arg(&path).arg(&dump).env_remove("PYTHONPATH").status().unwrap();
    assert!(status.success());
    serde_json::from_str(&std::fs::read_to_string(&dump).unwrap()).unwrap()
}

#[test]
#[cfg_attr(not(stsc_qi), ignore = "needs PyPI's qi 3.x (python3 -m pip install qi==3.1.5)")]
fn qi_scripts_play_over_a_real_session() {
    require_qi();
    let sandbox = Sandbox::new();
    let timeline = stand_up();
    let ready = common::start_angles(&timeline, &[("LKneePitch", 0.03)]);
    for export in [PythonExport::Bezier, PythonExport::Simplified] {
        // A fresh robot each time: a motion leaves the last one standing.
        let env = [("STSC_FAKE_ANGLES", ready.as_str()), ("STSC_FAKE_FOOT_WEIGHTS", "[1.0, 1.0]")];
        let robot = StandInRobot::start(&sandbox, "ready", &env);
        let text = script(&timeline, export);
        let (output, log) = robot.run(&sandbox, "stand.py", &text, &[]);
        assert!(output.status.success(), "{export:?}: {}", stderr(&output));
        assert!(log.iter().all(|e| e.get("error").is_none()), "{log:#?}");
        let between = common::assert_quiet_around(&log);
        let motion = match export {
            PythonExport::Bezier => "angleInterpolationBezier",
            PythonExport::Simplified => "angleInterpolation",
        };
        let want: Vec<&str> = vec!["getAngles", "stiffnessInterpolation", motion];
        assert_eq!(between[..want.len()], want[..], "{export:?}");
        assert_eq!(between.iter().filter(|c| **c == motion).count(), 1, "{between:?}");
        // The lists crossed the session unchanged: names, times, and keys
        // with their integer handle types.
        let sent = lists(&sandbox, &text);
        let got = log.iter().find(|e| e["call"] == motion).unwrap();
        let values = if export == PythonExport::Bezier { &got["keys"] } else { &got["angles"] };
        assert_eq!([&got["names"], &got["times"], values], [&sent[0], &sent[1], &sent[2]]);
        if export == PythonExport::Bezier {
            assert!(got["keys"][0][0][1][0].is_u64(), "handle types stay integers: {}", got["keys"][0][0][1]);
        }
    }
}

#[test]
#[cfg_attr(not(stsc_qi), ignore = "needs PyPI's qi 3.x (python3 -m pip install qi==3.1.5)")]
fn qi_scripts_refuse_a_robot_out_of_pose_over_a_real_session() {
    require_qi();
    let sandbox = Sandbox::new();
    let timeline = stand_up();
    let off = common::start_angles(&timeline, &[("RAnklePitch", -10f64.to_radians())]);
    // An older NAOqi without ALAutonomousLife, too.
    let robot = StandInRobot::start(&sandbox, "off", &[("STSC_FAKE_ANGLES", &off), ("STSC_FAKE_LIFE", "absent")]);
    let text = script(&timeline, PythonExport::Bezier);
    let (output, log) = robot.run(&sandbox, "stand.py", &text, &[]);
    assert_eq!(output.status.code(), Some(4), "{}", stderr(&output));
    let err = stderr(&output);
    let line = err.lines().find(|l| l.starts_with("preflight: ")).unwrap_or_else(|| panic!("{err}"));
    assert!(line.starts_with("preflight: RAnklePitch is at ") && line.ends_with("or use --approach S"), "{line}");
    let calls = common::calls(&log);
    assert_eq!(
        calls,
        [
            "getBreathEnabled",
            "setBreathEnabled",
            "getIdlePostureEnabled",
            "setIdlePostureEnabled",
            "getAngles",
            "setIdlePostureEnabled",
            "setBreathEnabled"
        ]
    );
    // With --approach it gets there first, then plays.
    drop(robot);
    let robot = StandInRobot::start(&sandbox, "off", &[("STSC_FAKE_ANGLES", &off), ("STSC_FAKE_LIFE", "absent")]);
    let (output, log) = robot.run(&sandbox, "stand.py", &text, &["--approach", "0.5"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let calls = common::calls(&log);
    let pos = |c: &str| calls.iter().position(|x| *x == c).unwrap();
    assert!(pos("getAngles") < pos("stiffnessInterpolation"));
    assert!(pos("stiffnessInterpolation") < pos("angleInterpolation"));
    assert!(pos("angleInterpolation") < pos("angleInterpolationBezier"));
}
