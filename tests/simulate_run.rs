//! `stsc simulate --run`: NAOqi Python scripts themselves in the loop,
//! under Python with stsc's `naoqi` and `qi` shim, against the simulated
//! NAO in simulated time.
//!
//! Needs `python3` (or `$STSC_PYTHON`); without one the tests print that
//! they were skipped. The corpus test also runs under Python 2.7 when one
//! is found (`$STSC_PYTHON2`, `python2.7` or `python2`).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command as Process;

use assert_cmd::Command;
use serde_json::Value;
use stsc::robot::Robot;
use stsc::simulate::naoqi::{ScriptEnd, ScriptSpec, run_script};
use stsc::simulate::{SimOptions, hold_timeline};

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

/// The interpreter `stsc simulate --run` uses, if it runs.
fn python(test: &str) -> Option<String> {
    let python = std::env::var("STSC_PYTHON").ok().filter(|p| !p.is_empty()).unwrap_or_else(|| "python3".into());
    let works = Process::new(&python).arg("--version").output().is_ok_and(|o| o.status.success());
    if !works {
        eprintln!("{test}: skipped, `{python}` does not run here (set STSC_PYTHON)");
    }
    works.then_some(python)
}

fn python2() -> Option<String> {
    let mut candidates: Vec<String> = std::env::var("STSC_PYTHON2").ok().into_iter().collect();
    candidates.extend(["python2.7".to_string(), "python2".to_string()]);
    candidates.into_iter().find(|p| {
        Process::new(p)
            .args(["-c", "import sys; sys.exit(0 if sys.version_info[:2] == (2, 7) else 1)"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

fn json(out: &assert_cmd::assert::Assert) -> Value {
    serde_json::from_slice(&out.get_output().stdout).expect("JSON on stdout")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `stsc compile` of a stand-up plan to a NAOqi script.
fn compile(dir: &Path, chair: &str, style: &str) -> PathBuf {
    let path = dir.join(format!("stand-{style}-{chair}.py"));
    stsc().args(["compile", "--chair", chair, "--chair-style", style, "--quiet", "-o"]).arg(&path).assert().success();
    path
}

#[test]
fn the_open_loop_script_through_run_gives_the_outcome_of_simulating_it() {
    let Some(_) = python("the_open_loop_script_through_run_gives_the_outcome_of_simulating_it") else { return };
    let dir = tempfile::tempdir().unwrap();
    let script = compile(dir.path(), "11", "stool");
    let played =
        json(&stsc().arg("simulate").arg(&script).args(["--chair", "11", "--json", "--quiet"]).assert().success());
    let run = json(
        &stsc()
            .args(["simulate", "--run"])
            .arg(&script)
            .args(["--chair", "11", "--json", "--quiet"])
            .assert()
            .success(),
    );
    assert_eq!(run["schema"], "stsc-simulate-run/1");
    assert_eq!(run["start_from"], "the script's motion");
    let (sim, script_run) = (&run["simulation"], &run["run"]);
    assert_eq!(sim["verdict"], played["simulation"]["verdict"], "{sim:#}");
    assert_eq!(sim["verdict"], "stood");
    assert_eq!(script_run["end"], "exited");
    assert_eq!(script_run["status"], 0, "{script_run:#}");
    assert_eq!(script_run["first_motion"]["call"], "ALMotion.angleInterpolationBezier");
    // The script stiffens for a second first: its motion starts later, and
    // then NAO leaves the seat as the file played alone does.
    let start = script_run["first_motion"]["time_s"].as_f64().unwrap();
    assert!(start >= 1.0, "the motion starts after the 1 s stiffening ramp, at {start} s");
    let seat_off = sim["first_seat_off_s"].as_f64().unwrap() - start;
    let alone = played["simulation"]["first_seat_off_s"].as_f64().unwrap();
    assert!((seat_off - alone).abs() <= 0.02, "seat-off {seat_off} s after the motion starts, {alone} s played alone");
    let (hips, alone_hips) =
        (sim["final_hip_height_m"].as_f64().unwrap(), played["simulation"]["final_hip_height_m"].as_f64().unwrap());
    assert!((hips - alone_hips).abs() < 0.002, "hips end {hips} m high, {alone_hips} m played alone");
    // The script quieted the robot before moving: no warning about it.
    let warnings = sim["warnings"].as_array().unwrap();
    assert!(!warnings.iter().any(|w| w.as_str().unwrap().contains("behind the motion's back")), "{warnings:?}");
    let calls: Vec<&str> =
        script_run["call_counts"].as_array().unwrap().iter().map(|c| c["call"].as_str().unwrap()).collect();
    for call in
        ["ALMotion.setBreathEnabled", "ALAutonomousLife.setAutonomousAbilityEnabled", "ALMotion.stiffnessInterpolation"]
    {
        assert!(calls.contains(&call), "the script calls {call}: {calls:?}");
    }
}

#[test]
fn generated_scripts_stand_up_through_run_on_stools_and_boxes() {
    let Some(_) = python("generated_scripts_stand_up_through_run_on_stools_and_boxes") else { return };
    let dir = tempfile::tempdir().unwrap();
    for style in ["stool", "box"] {
        for chair in ["9.5", "13"] {
            let script = compile(dir.path(), chair, style);
            let out = stsc()
                .args(["simulate", "--run"])
                .arg(&script)
                .args(["--chair", chair, "--chair-style", style, "--require", "stood", "--json", "--quiet"])
                .assert();
            let run = json(&out);
            assert_eq!(run["simulation"]["verdict"], "stood", "{style} {chair} cm: {:#}", run["simulation"]["reason"]);
            assert_eq!(run["run"]["status"], 0, "{style} {chair} cm: {:#}", run["run"]);
            out.success();
        }
    }
}

#[test]
fn an_unmodified_corpus_export_plays_through_the_shim() {
    let test = "an_unmodified_corpus_export_plays_through_the_shim";
    let Some(python3) = python(test) else { return };
    let Some(corpus) = common::corpus(test) else { return };
    let file = corpus.join("python-bezier/Rctue_nao-lib__gestures-Neutral.py");
    let robot = Robot::nao_v5();
    let read = stsc::read::read_file(&file).unwrap();
    let keys = &read.items[0].timeline;
    // NAO starts standing in `standinit`; the export moves it to its keys.
    let mut pose = stsc::pose::Pose::zeros(&robot);
    pose.apply(robot.posture("standinit").unwrap());
    let start = hold_timeline(&robot, &pose, 0.04);
    let options = SimOptions::default();
    let mut interpreters = vec![python3];
    interpreters.extend(python2());
    for python in interpreters {
        let spec = ScriptSpec {
            python: python.clone().into(),
            script: file.clone(),
            args: Vec::new(),
            wall_timeout_s: 60.0,
            max_time_s: 30.0,
            stdout_to_stderr: true,
            echo_stderr: false,
        };
        let run = run_script(&robot, &start, &options, &spec).unwrap();
        let (report, script) = (&run.report, &run.script);
        assert_eq!((script.end, script.status), (ScriptEnd::Exited, Some(0)), "{python}: {script:#?}");
        assert_eq!(script.first_motion.as_ref().unwrap().call, "ALMotion.angleInterpolationBezier");
        // Its Python 2 footer: read as Python 3 under Python 3 (and said),
        // as it is under Python 2.
        let noted = report.warnings.iter().any(|w| w.contains("is Python 2 (Choregraphe's footer)"));
        assert_eq!(
            noted,
            script.python.as_deref().is_some_and(|v| v.starts_with('3')),
            "{python}: {:?}",
            report.warnings
        );
        assert_eq!(report.verdict, stsc::simulate::SimVerdict::Stood, "{}", report.reason);
        let last = report.samples.last().unwrap();
        let mut moved = 0;
        for curve in &keys.curves {
            let Some(k) = report.joint_names.iter().position(|n| *n == curve.joint) else { continue };
            let key = curve.keys.last().unwrap().value;
            let j = robot.joint_index(&curve.joint).unwrap();
            assert!(
                (last.target_rad[k] - key).abs() < 1e-9 || curve.joint == "RHipYawPitch",
                "{}: commanded {} at the end, the key is {key}",
                curve.joint,
                last.target_rad[k]
            );
            if (pose.value(j) - key).abs() > 0.05 {
                moved += 1;
                assert!(
                    (last.actual_rad[k] - key).abs() < 0.05,
                    "{} ends at {}, its key {key}",
                    curve.joint,
                    last.actual_rad[k]
                );
            }
        }
        assert!(moved >= 4, "the export moves several joints away from standinit ({moved})");
    }
}

#[test]
fn a_script_calling_what_the_simulated_nao_lacks_fails_clearly() {
    let Some(_) = python("a_script_calling_what_the_simulated_nao_lacks_fails_clearly") else { return };
    let dir = tempfile::tempdir().unwrap();
    let method = write(
        dir.path(),
        "walk.py",
        "from naoqi import ALProxy\nmotion = ALProxy('ALMotion', '127.0.0.1', 9559)\nmotion.moveTo(0.2, 0.0, 0.0)\n",
    );
    let out = stsc().args(["simulate", "--run"]).arg(&method).args(["--json", "--quiet"]).assert().success();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("RuntimeError: stsc's simulated NAO has no `ALMotion.moveTo`"), "{stderr}");
    assert!(!stderr.contains("_stsc_shim.py"), "the traceback shows the script's frames only: {stderr}");
    let run = json(&out);
    assert_eq!(run["run"]["status"], 1);
    assert_eq!(run["run"]["unsupported"][0]["call"], "ALMotion.moveTo");
    assert_eq!(run["start_from"], "the `standinit` posture");

    let service = write(
        dir.path(),
        "posture.py",
        "import qi\ns = qi.Session()\ns.connect('tcp://nao.local:9559')\ntry:\n    s.service('ALRobotPosture')\n\
         except RuntimeError as e:\n    print('refused: %s' % e)\n",
    );
    let out = stsc().args(["simulate", "--run"]).arg(&service).args(["--quiet"]).assert().success();
    let stdout = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    assert!(stdout.contains("refused: stsc's simulated NAO has no `ALRobotPosture` (it has ALMotion"), "{stdout}");
    assert!(stdout.contains("script: exited with status 0"), "{stdout}");
    assert!(stdout.contains("script: called `ALRobotPosture`, which stsc's simulated NAO does not have"), "{stdout}");
}

#[test]
fn the_script_clock_is_the_simulation_s() {
    let Some(_) = python("the_script_clock_is_the_simulation_s") else { return };
    let dir = tempfile::tempdir().unwrap();
    let script = write(
        dir.path(),
        "sleep.py",
        "import time\nt0, m0 = time.time(), time.monotonic()\ntime.sleep(10)\n\
         print('%.6f %.6f' % (time.time() - t0, time.monotonic() - m0))\n",
    );
    // Ten seconds asleep in a run allowed eight of wall-clock time: only a
    // simulated sleep ends in time.
    let out = stsc()
        .args(["simulate", "--run"])
        .arg(&script)
        .args(["--timeout", "8", "--json", "--quiet"])
        .assert()
        .success();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("10.000000 10.000000"), "the script's clocks advanced by 10 s: {stderr}");
    let run = json(&out);
    assert_eq!(run["run"]["end"], "exited");
    assert!((run["run"]["end_s"].as_f64().unwrap() - 10.0).abs() < 1e-6, "{:#}", run["run"]);

    // A script that never ends stops at the simulated-time limit: exit 5.
    let forever = write(dir.path(), "forever.py", "import time\nwhile True:\n    time.sleep(1)\n");
    let out = stsc().args(["simulate", "--run"]).arg(&forever).args(["--max-time", "3", "--quiet"]).assert().code(5);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("error: the script was stopped: still running after 3 s of simulated time"), "{stderr}");
}

#[test]
fn motion_calls_behave_as_naoqi_s() {
    let Some(_) = python("motion_calls_behave_as_naoqi_s") else { return };
    let dir = tempfile::tempdir().unwrap();
    let script = write(
        dir.path(),
        "calls.py",
        r#"import time
import qi
from naoqi import ALProxy

motion = ALProxy("ALMotion", "nao.local", 9559)
t0 = time.time()
# A posted call returns at once with a task id that runs, then ends.
task = motion.post.angleInterpolation("HeadYaw", 0.5, 2.0, True)
assert time.time() == t0, "post returns at once"
assert motion.isRunning(task)
assert motion.wait(task, 500) is False, "still running after 0.5 s"
assert abs(time.time() - t0 - 0.5) < 1e-9
assert motion.wait(task, 0) is True
assert abs(time.time() - t0 - 2.0) < 1e-6, time.time() - t0
assert abs(motion.getAngles("HeadYaw", False)[0] - 0.5) < 1e-9
assert abs(motion.getAngles("HeadYaw", True)[0] - 0.5) < 0.02, motion.getAngles("HeadYaw", True)
# A kill holds the joint where it was.
task = motion.post.angleInterpolation("HeadYaw", -0.5, 1.0, True)
time.sleep(0.5)
motion.killTasksUsingResources(["HeadYaw"])
held = motion.getAngles("HeadYaw", False)[0]
assert not motion.isRunning(task)
assert abs(held - 0.0) < 1e-6, held
time.sleep(0.5)
assert motion.getAngles("HeadYaw", False)[0] == held
# A new command on a joint takes it from the running task; the task keeps
# its other joint.
task = motion.post.angleInterpolation(["HeadYaw", "HeadPitch"], [0.3, 0.2], [2.0, 2.0], True)
motion.setAngles("HeadYaw", -0.3, 0.2)
assert motion.isRunning(task)
motion.wait(task, 0)
yaw, pitch = motion.getAngles(["HeadYaw", "HeadPitch"], False)
assert abs(yaw + 0.3) < 1e-9 and abs(pitch - 0.2) < 1e-9, (yaw, pitch)
# Chains; stiffness.
assert len(motion.getAngles("Body", False)) == 26
assert motion.getBodyNames("LLeg")[3] == "LKneePitch"
motion.setStiffnesses("LArm", 0.4)
assert motion.getStiffnesses("LArm") == [0.4] * 6
motion.stiffnessInterpolation("LArm", 1.0, 1.0)
assert motion.getStiffnesses("LShoulderPitch") == [1.0]
# qi: futures.
session = qi.Session()
session.connect("tcp://nao.local:9559")
m = session.service("ALMotion")
t1 = time.time()
future = m.angleInterpolationWithSpeed("HeadPitch", 0.0, 0.5, _async=True)
assert not future.isFinished()
assert future.value() is None
assert future.isFinished() and time.time() > t1
memory = session.service("ALMemory")
memory.insertData("myKey", 3)
assert memory.getData("myKey") == 3
status = memory.getData("Device/SubDeviceList/LKneePitch/Temperature/Sensor/Status")
assert status == 2, status
try:
    memory.getData("Device/SubDeviceList/LFoot/FSR/Middle/Sensor/Value")
    raise AssertionError("an unknown key is an error")
except RuntimeError as err:
    assert "no ALMemory key" in str(err), err
try:
    motion.setAngles("LKnee", 0.1, 0.1)
    raise AssertionError("an unknown joint is an error")
except RuntimeError as err:
    assert "`LKnee` is not a joint or chain" in str(err), err
print("ok")
"#,
    );
    let robot = Robot::nao_v5();
    let start = hold_timeline(&robot, &robot_pose(&robot), 0.04);
    let mut options = SimOptions::default();
    options.condition.hot_motors.push(stsc::simulate::HotMotor {
        joint: "LKneePitch".into(),
        status: 2,
        temperature_c: 85.0,
    });
    let spec = ScriptSpec {
        python: python("motion_calls_behave_as_naoqi_s").unwrap().into(),
        script: script.clone(),
        args: Vec::new(),
        wall_timeout_s: 60.0,
        max_time_s: 60.0,
        stdout_to_stderr: true,
        echo_stderr: false,
    };
    let run = run_script(&robot, &start, &options, &spec).unwrap();
    assert_eq!(run.script.status, Some(0), "{:#?}", run.script.stderr);
    assert!(run.script.unsupported.is_empty(), "{:?}", run.script.unsupported);
}

fn robot_pose(robot: &Robot) -> stsc::pose::Pose {
    let mut pose = stsc::pose::Pose::zeros(robot);
    pose.apply(robot.posture("standinit").unwrap());
    pose
}

#[test]
fn a_limp_robot_falls_and_the_simulation_stops_the_script() {
    let Some(_) = python("a_limp_robot_falls_and_the_simulation_stops_the_script") else { return };
    let dir = tempfile::tempdir().unwrap();
    let script = write(
        dir.path(),
        "limp.py",
        "import time\nfrom naoqi import ALProxy\nALProxy('ALMotion').setStiffnesses('Body', 0.0)\n\
         while True:\n    time.sleep(0.1)\n",
    );
    let run = json(&stsc().args(["simulate", "--run"]).arg(&script).args(["--json", "--quiet"]).assert().success());
    assert_eq!(run["simulation"]["verdict"], "fell", "{:#}", run["simulation"]["reason"]);
    assert_eq!(run["run"]["end"], "fell");
    let fall = run["simulation"]["fall"]["time_s"].as_f64().unwrap();
    assert!((run["run"]["end_s"].as_f64().unwrap() - fall - 0.5).abs() < 0.011, "{:#}", run["run"]);
}
