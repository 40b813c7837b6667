//! `stsc simulate --run`: NAOqi Python scripts themselves in the loop,
//! under Python with stsc's `naoqi` and `qi` shim, against the simulated
//! NAO in simulated time.
//!
//! Needs `python3` (or `$STSC_PYTHON`); without one the tests print that
//! they were skipped. The corpus test also runs under Python 2.7 when one
//! is found (`build.rs` looks for `$STSC_PYTHON2`, `python2.7` or `python2`).

use crate::common;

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

fn json(out: &assert_cmd::assert::Assert) -> Value {
    serde_json::from_slice(&out.get_output().stdout).expect("JSON on stdout")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `stsc compile` of a stand-up plan to a NAOqi script (with `extra`
/// options).
fn compile(dir: &Path, chair: &str, style: &str, extra: &[&str]) -> PathBuf {
    let path = dir.join(format!("stand-{style}-{chair}{}.py", extra.join("")));
    stsc()
        .args(["compile", "--chair", chair, "--chair-style", style, "--quiet"])
        .args(extra)
        .arg("-o")
        .arg(&path)
        .assert()
        .success();
    path
}

#[test]
fn the_open_loop_script_through_run_gives_the_outcome_of_simulating_it() {
    let Some(_) = python("the_open_loop_script_through_run_gives_the_outcome_of_simulating_it") else { return };
    let dir = tempfile::tempdir().unwrap();
    let script = compile(dir.path(), "11", "stool", &["--open-loop"]);
    let played =
        json(&stsc().arg("simulate").arg(&script).args(["--chair", "11", "--json", "--quiet"]).assert().success());
    assert!(played["simulation"]["control"].is_null(), "an --open-loop script plays open loop");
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
        for chair in ["9.5", "11", "13"] {
            // The 9.5 cm box plan fails its check by 2.4 mm of CoP margin and
            // is refused without `--allow-infeasible`; its controller still
            // stands it up.
            let infeasible: &[&str] = if (style, chair) == ("box", "9.5") { &["--allow-infeasible"] } else { &[] };
            let script = compile(dir.path(), chair, style, infeasible);
            let out = stsc()
                .args(["simulate", "--run"])
                .arg(&script)
                .args(["--chair", chair, "--chair-style", style, "--require", "stood", "--json", "--quiet"])
                .assert();
            let run = json(&out);
            assert_eq!(run["simulation"]["verdict"], "stood", "{style} {chair} cm: {:#}", run["simulation"]["reason"]);
            assert_eq!(run["run"]["status"], 0, "{style} {chair} cm: {:#}", run["run"]);
            assert_eq!(
                run["run"]["first_motion"]["call"], "ALMotion.setAngles",
                "the closed-loop script drives the joints"
            );
            let stderr = run["run"]["stderr"].as_array().unwrap();
            assert!(
                stderr.iter().any(|l| l.as_str().unwrap().contains("gate-passed `seat-off`")),
                "{style} {chair} cm: the controller passed its seat-off gate: {stderr:?}"
            );
            out.success();
        }
    }
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs ../shared/corpus")]
fn an_unmodified_corpus_export_plays_through_the_shim() {
    let test = "an_unmodified_corpus_export_plays_through_the_shim";
    let Some(python3) = python(test) else { return };
    let corpus = common::corpus();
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
    interpreters.extend(cfg!(stsc_python2).then(common::python2));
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

/// The controller's gates and aborts as the script reports them on stderr
/// (`controller: 3.08 s (plan 3.00 s): gate-passed ...`): (kind, time since
/// the controller started, what).
fn script_events(stderr: &[String]) -> Vec<(String, f64, String)> {
    stderr
        .iter()
        .filter_map(|l| {
            let rest = l.strip_prefix("controller: ")?;
            let (t, rest) = rest.split_once(" s (plan ")?;
            let (_, rest) = rest.split_once(" s): ")?;
            let (kind, detail) = rest.split_once(' ')?;
            Some((kind.to_string(), t.parse().ok()?, detail.to_string()))
        })
        .collect()
}

/// The Rust controller's gates and aborts, as [`script_events`].
fn rust_events(report: &stsc::simulate::SimReport) -> Vec<(String, f64, String)> {
    let control = report.control.as_ref().expect("a closed-loop run");
    control
        .events
        .iter()
        .filter(|e| e.kind == "gate-passed" || e.kind == "abort")
        .map(|e| (e.kind.clone(), e.time_s, e.detail.clone()))
        .collect()
}

/// The script's runtime controller and the Rust one on the same world: the
/// script stiffens NAO for a second before its controller starts, so the
/// Rust run settles that much longer (and reads the same sensor records
/// when it starts).
struct BothWays {
    robot: Robot,
    timeline: stsc::timeline::Timeline,
    controller: stsc::controller::Controller,
    script: PathBuf,
    python: String,
}

impl BothWays {
    fn new(dir: &Path, python: String) -> BothWays {
        let script = compile(dir, "11", "stool", &[]);
        let text = std::fs::read_to_string(&script).unwrap();
        let controller = stsc::read::controller::from_python(&text, "stand.py").expect("a controller").unwrap();
        let timeline = stsc::read::read_file(&script).unwrap().items.remove(0).timeline;
        BothWays { robot: Robot::nao_v5(), timeline, controller, script, python }
    }

    /// (the script's run, the Rust run) on `robot` under `options`.
    fn run(
        &self,
        robot: &Robot,
        options: &SimOptions,
    ) -> (stsc::simulate::naoqi::ScriptRun, stsc::simulate::SimReport) {
        let spec = ScriptSpec {
            python: self.python.clone().into(),
            script: self.script.clone(),
            args: Vec::new(),
            wall_timeout_s: 120.0,
            max_time_s: 60.0,
            stdout_to_stderr: true,
            echo_stderr: false,
        };
        let run = run_script(robot, &self.timeline, options, &spec).unwrap();
        let first = run.script.first_motion.as_ref().expect("the script moved").time_s;
        let aligned = SimOptions { settle_s: options.settle_s + first, ..options.clone() };
        let rust = stsc::simulate::simulate_controlled(robot, &self.timeline, &self.controller, &aligned).unwrap();
        (run, rust)
    }
}

/// Both ways take the same decisions: the same gates and aborts within a
/// cycle (20 ms), the same exit status and the same verdict.
fn same_decisions(what: &str, run: &stsc::simulate::naoqi::ScriptRun, rust: &stsc::simulate::SimReport) {
    let (script, python) = (rust_events(rust), script_events(&run.script.stderr));
    assert!(!script.is_empty(), "{what}: a rise passes or fails its seat-off gate");
    assert_eq!(script.len(), python.len(), "{what}: the Rust controller {script:?}, the script {python:?}");
    for (a, b) in script.iter().zip(&python) {
        assert_eq!(a.0, b.0, "{what}: {script:?} against {python:?}");
        let gate = |d: &str| d.split('`').nth(1).unwrap_or(d).to_string();
        assert_eq!(gate(&a.2), gate(&b.2), "{what}: {script:?} against {python:?}");
        assert!((a.1 - b.1).abs() <= 0.02 + 1e-9, "{what}: {script:?} against {python:?}");
    }
    let status = rust.control.as_ref().unwrap().exit.as_ref().map(|x| i32::from(x.status));
    assert_eq!(run.script.status, status, "{what}: {:?}", run.script.stderr);
    assert_eq!(run.report.verdict, rust.verdict, "{what}: {} against {}", run.report.reason, rust.reason);
}

#[test]
fn the_closed_loop_script_through_run_takes_the_rust_controller_s_decisions() {
    let Some(python) = python("the_closed_loop_script_through_run_takes_the_rust_controller_s_decisions") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let both = BothWays::new(dir.path(), python);
    let options = SimOptions::with_chair(stsc::simulate::ChairStyle::Stool, 0.11);
    let (run, rust) = both.run(&both.robot, &options);
    same_decisions("11 cm", &run, &rust);
    assert_eq!(run.report.verdict, stsc::simulate::SimVerdict::Stood, "{}", run.report.reason);
    let first = run.script.first_motion.as_ref().unwrap().time_s;
    let (a, b) = (run.report.first_seat_off_s.unwrap() - first, rust.first_seat_off_s.unwrap());
    assert!((a - b).abs() <= 0.02 + 1e-9, "seat-off {a} s into the script's controller, {b} s into the Rust one's");
}

#[test]
fn twenty_closed_loop_trials_take_the_same_decisions_both_ways() {
    let Some(python) = python("twenty_closed_loop_trials_take_the_same_decisions_both_ways") else { return };
    let dir = tempfile::tempdir().unwrap();
    let both = BothWays::new(dir.path(), python);
    // The issue's wide model: a little wider than the robot's own.
    let model = both
        .robot
        .trials
        .with_toml(
            "chair_height_m = [-0.012, 0.005]\nseated_pose_rad = [-0.0698, 0.0698]\nmotor_torque_scale = [0.5, 1.0]\n\
             servo_latency_s = [0.02, 0.06]\nsole_friction = [0.3, 1.0]\ncom_offset_m = [-0.008, 0.008]\n",
            "wide.toml",
        )
        .unwrap();
    let nominal = SimOptions::with_chair(stsc::simulate::ChairStyle::Stool, 0.11);
    let verdicts: Vec<String> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2u64)
            .map(|w| {
                let (both, model, nominal) = (&both, &model, &nominal);
                scope.spawn(move || {
                    (0..20u64)
                        .filter(|i| i % 2 == w)
                        .map(|i| {
                            let seed = stsc::trials::trial_seed(1, i);
                            let variation = stsc::trials::draw(model, &both.robot, seed);
                            let (robot, mut options) = variation.apply(&both.robot, nominal);
                            options.sensors.seed = seed;
                            let (run, rust) = both.run(&robot, &options);
                            same_decisions(&format!("trial {i} (seed {seed})"), &run, &rust);
                            run.report.verdict.name().to_string()
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().unwrap()).collect()
    });
    assert_eq!(verdicts.len(), 20);
}

#[test]
fn the_script_s_refusal_and_abort_happen_in_the_loop() {
    let Some(python) = python("the_script_s_refusal_and_abort_happen_in_the_loop") else { return };
    let dir = tempfile::tempdir().unwrap();
    let both = BothWays::new(dir.path(), python.clone());
    // A knee motor reporting "very hot": the script reads it from ALMemory
    // and refuses before anything moves.
    let mut options = SimOptions::with_chair(stsc::simulate::ChairStyle::Stool, 0.11);
    options.condition.hot_motors.push(stsc::simulate::HotMotor {
        joint: "RKneePitch".into(),
        status: 2,
        temperature_c: 85.0,
    });
    let spec = ScriptSpec {
        python: python.into(),
        script: both.script.clone(),
        args: Vec::new(),
        wall_timeout_s: 120.0,
        max_time_s: 60.0,
        stdout_to_stderr: true,
        echo_stderr: false,
    };
    let run = run_script(&both.robot, &both.timeline, &options, &spec).unwrap();
    assert_eq!(run.script.status, Some(4), "{:?}", run.script.stderr);
    assert!(
        run.script.stderr.iter().any(|l| l.contains("RKneePitch motor is very hot (85 C, status 2)")),
        "{:?}",
        run.script.stderr
    );
    assert!(run.script.first_motion.is_none(), "nothing moved: {:?}", run.script.first_motion);
    assert_eq!(run.report.verdict, stsc::simulate::SimVerdict::StillSeated);
    let (first, last) = (&run.report.samples[0], run.report.samples.last().unwrap());
    for (k, name) in run.report.joint_names.iter().enumerate() {
        assert!((first.actual_rad[k] - last.actual_rad[k]).abs() < 0.01, "{name} moved");
    }

    // The 11 cm script on a seat 2 cm lower: the seat-off gate fails and
    // NAO sits back down (exit 3), never falling.
    let out = stsc()
        .args(["simulate", "--run"])
        .arg(&both.script)
        .args(["--chair", "9", "--json", "--quiet"])
        .assert()
        .success();
    let run = json(&out);
    assert_eq!(run["simulation"]["verdict"], "still-seated", "{:#}", run["simulation"]["reason"]);
    assert_eq!(run["run"]["status"], 3);
    let stderr: Vec<String> =
        run["run"]["stderr"].as_array().unwrap().iter().map(|l| l.as_str().unwrap().to_string()).collect();
    let events = script_events(&stderr);
    assert!(events.iter().any(|e| e.0 == "abort" && e.2.starts_with("sit-back")), "{stderr:?}");
}

#[test]
fn the_readme_quotes_a_current_run() {
    let Some(_) = python("the_readme_quotes_a_current_run") else { return };
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("stand.py");
    stsc().args(["compile", "--chair", "11", "--quiet", "-o"]).arg(&script).assert().success();
    let out = stsc().args(["simulate", "--run"]).arg(&script).args(["--chair", "11", "--quiet"]).assert().success();
    let report = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
    let section = readme.split("### The script itself in the loop").nth(1).expect("README has the --run section");
    let quoted = section.split("```").nth(1).expect("a quoted report");
    let lines: Vec<&str> = quoted.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 3, "{quoted}");
    for line in lines {
        assert!(report.lines().any(|l| l == line), "README line not in the report: {line}\n{report}");
    }
}
