//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use stsc::robot::Robot;
use stsc::timeline::{CurveUnit, Timeline};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The third-party corpus (`$STSC_CORPUS`, or `../shared/corpus` beside
/// the checkout).
///
/// The tests that read it are `#[cfg_attr(not(stsc_corpus), ignore =
/// "...")]`: where `build.rs` found no corpus, `cargo test` reports them as
/// ignored. Run anyway (`cargo test -- --include-ignored`), a test without
/// the corpus fails here: nothing passes that did not run.
pub fn corpus() -> PathBuf {
    let dir = std::env::var_os("STSC_CORPUS").map(PathBuf::from).unwrap_or_else(|| root().join("../shared/corpus"));
    assert!(dir.is_dir(), "this test needs the corpus of third-party files, {} (or $STSC_CORPUS)", dir.display());
    dir
}

/// A file of `../shared/reference` (facts the tests may check against,
/// never copied into the repository); the tests that read one are ignored
/// without it (`stsc_reference`, `build.rs`) and fail if run anyway, as
/// [`corpus`] says.
pub fn reference(name: &str) -> PathBuf {
    let path = root().join("../shared/reference").join(name);
    assert!(path.is_file(), "this test needs the reference file {}", path.display());
    path
}

/// A Python 2.7 interpreter: `$STSC_PYTHON2`, `python2.7` or `python2`,
/// the first that runs. The tests that need one are ignored where
/// `build.rs` found none (`stsc_python2`) and fail here if run anyway.
pub fn python2() -> String {
    let mut candidates: Vec<String> = std::env::var("STSC_PYTHON2").ok().into_iter().collect();
    candidates.extend(["python2.7".to_string(), "python2".to_string()]);
    candidates
        .into_iter()
        .find(|p| {
            Command::new(p)
                .args(["-c", "import sys; sys.exit(0 if sys.version_info[:2] == (2, 7) else 1)"])
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .expect("this test needs a Python 2.7: set STSC_PYTHON2, or put python2.7 on the path")
}

fn limits_json(robot: &Robot) -> String {
    let map: serde_json::Map<String, Value> =
        robot.joints.iter().map(|j| (j.name.clone(), serde_json::json!([j.limits.lower, j.limits.upper]))).collect();
    Value::Object(map).to_string()
}

/// A temporary folder to run generated scripts in, with the stand-in
/// NAOqi modules of `tests/python/` on the path and NAO V5's joint limits
/// for them to check against.
pub struct Sandbox {
    pub dir: tempfile::TempDir,
    limits: PathBuf,
}

impl Sandbox {
    pub fn new() -> Sandbox {
        let dir = tempfile::tempdir().expect("temporary folder");
        let limits = dir.path().join("limits.json");
        std::fs::write(&limits, limits_json(&Robot::nao_v5())).expect("write limits");
        Sandbox { dir, limits }
    }

    /// The JSON file of NAO V5's joint limits the stand-ins check against.
    pub fn limits(&self) -> &Path {
        &self.limits
    }

    pub fn script(&self, name: &str, text: &str) -> PathBuf {
        let path = self.dir.path().join(name);
        std::fs::write(&path, text).expect("write script");
        path
    }

    /// Runs `python` on `script` with the stand-ins first on the path; the
    /// log of ALMotion calls goes to a fresh file, returned with the output.
    pub fn run(&self, python: &str, script: &Path, args: &[&str]) -> (Output, Vec<Value>) {
        self.run_with(python, script, args, &[])
    }

    /// [`Sandbox::run`] with extra environment variables (the stand-ins'
    /// scripted sensor values, for example).
    pub fn run_with(&self, python: &str, script: &Path, args: &[&str], env: &[(&str, &str)]) -> (Output, Vec<Value>) {
        let log = self.dir.path().join(format!("{}.log.json", script.file_name().unwrap().to_string_lossy()));
        let _ = std::fs::remove_file(&log);
        let stand_ins = root().join("tests/python");
        let mut path = stand_ins.into_os_string();
        if let Some(existing) = std::env::var_os("PYTHONPATH") {
            path.push(":");
            path.push(existing);
        }
        let output = Command::new(python)
            .arg(script)
            .args(args)
            .env("PYTHONPATH", path)
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .env("STSC_FAKE_NAOQI_LOG", &log)
            .env("STSC_FAKE_NAOQI_LIMITS", &self.limits)
            .envs(env.iter().copied())
            .output()
            .unwrap_or_else(|e| panic!("cannot run {python}: {e}"));
        let entries = match std::fs::read_to_string(&log) {
            Ok(text) => serde_json::from_str::<Vec<Value>>(&text).expect("the log is a JSON list"),
            Err(_) => Vec::new(),
        };
        (output, entries)
    }
}

/// `text` with `cut` bytes at relative position `at` (0..1) replaced by
/// `insert`, on character boundaries (for mangling valid files in property
/// tests).
pub fn splice(text: &str, at: f64, cut: usize, insert: &str) -> String {
    let mut i = ((text.len() as f64) * at) as usize;
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    let mut j = (i + cut).min(text.len());
    while !text.is_char_boundary(j) {
        j += 1;
    }
    format!("{}{insert}{}", &text[..i], &text[j..])
}

/// The first key of every joint `timeline` drives but the hands, as the
/// JSON object of radians the stand-ins' `$STSC_FAKE_ANGLES` takes, with
/// `offsets` (joint, rad) added: the pose a robot ready for the motion is
/// in, or one that is not.
pub fn start_angles(timeline: &Timeline, offsets: &[(&str, f64)]) -> String {
    let mut map = serde_json::Map::new();
    for curve in timeline.curves.iter().filter(|c| c.unit != CurveUnit::Ratio && !c.keys.is_empty()) {
        let offset: f64 = offsets.iter().filter(|(j, _)| *j == curve.joint).map(|(_, o)| o).sum();
        map.insert(curve.joint.clone(), serde_json::json!(curve.keys[0].value + offset));
    }
    Value::Object(map).to_string()
}

/// The calls of a stand-in log, in order.
pub fn calls(log: &[Value]) -> Vec<&str> {
    log.iter().map(|e| e["call"].as_str().expect("every entry names its call")).collect()
}

/// The calls that quiet the robot before a motion (breathing, idle posture,
/// and both autonomous abilities, all on), in the order the scripts make
/// them; and those that turn them back on afterwards.
pub const QUIET: [&str; 8] = [
    "getBreathEnabled",
    "setBreathEnabled",
    "getIdlePostureEnabled",
    "setIdlePostureEnabled",
    "getAutonomousAbilityEnabled",
    "setAutonomousAbilityEnabled",
    "getAutonomousAbilityEnabled",
    "setAutonomousAbilityEnabled",
];
pub const RESTORE: [&str; 4] =
    ["setAutonomousAbilityEnabled", "setAutonomousAbilityEnabled", "setIdlePostureEnabled", "setBreathEnabled"];

/// Checks that the log quiets the robot (every switch off, in [`QUIET`]'s
/// order) before any call that moves it or sets its stiffness, and turns
/// everything back on (in [`RESTORE`]'s order) after the last such call;
/// returns the calls between (log lines of boxes left out).
pub fn assert_quiet_around(log: &[Value]) -> Vec<&str> {
    let names = calls(log);
    let first = names.iter().position(|c| *c == "getBreathEnabled").expect("the script reads the breathing switch");
    assert_eq!(names[first..first + QUIET.len()], QUIET, "{names:?}");
    for e in &log[first..first + QUIET.len()] {
        if e["call"].as_str().unwrap().starts_with("set") {
            assert_eq!(e["enabled"], false, "{e}");
        }
    }
    let moving = |c: &str| c.starts_with("angleInterpolation") || c == "stiffnessInterpolation" || c == "changeAngles";
    assert!(!names[..first].iter().any(|c| moving(c)), "moved before quieting the robot: {names:?}");
    let last = names.iter().rposition(|c| *c == "setBreathEnabled").expect("the breathing is turned back on");
    let restore = last + 1 - RESTORE.len();
    assert!(restore >= first + QUIET.len(), "{names:?}");
    assert_eq!(names[restore..=last], RESTORE, "{names:?}");
    assert!(!names[last..].iter().any(|c| moving(c)), "moved after restoring the robot: {names:?}");
    let abilities: Vec<&str> = log[restore..restore + 2].iter().map(|e| e["ability"].as_str().unwrap()).collect();
    assert_eq!(abilities, ["BasicAwareness", "BackgroundMovement"], "last off, first on");
    for e in &log[restore..=last] {
        assert_eq!(e["enabled"], true, "{e}");
    }
    names[first + QUIET.len()..restore].iter().copied().filter(|c| !c.starts_with("logger.")).collect()
}

/// A cubic through `points` (time s, angle rad) with flat Bezier handles a
/// third of the way to each neighbour.
pub fn cubic(joint: &str, points: &[(f64, f64)]) -> stsc::timeline::Curve {
    use stsc::timeline::{Curve, Handle, Interpolation, Key};
    let keys = points
        .iter()
        .enumerate()
        .map(|(i, &(t, v))| {
            let left = if i > 0 { (t - points[i - 1].0) / 3.0 } else { 0.0 };
            let right = if i + 1 < points.len() { (points[i + 1].0 - t) / 3.0 } else { 0.0 };
            Key {
                time_s: t,
                value: v,
                left: Handle::flat(Interpolation::Bezier, -left),
                right: Handle::flat(Interpolation::Bezier, right),
            }
        })
        .collect();
    Curve { joint: joint.into(), unit: CurveUnit::Radian, muted: false, keys }
}

/// The naive sit-to-stand the paper's planner improves on: from `seated`,
/// lean the hips forward to their limit (0.8-1.8 s), then extend hip, knee
/// and ankle to StandInit (to 3.4 s) with one cubic each; no foot tuck, the
/// arms held. Returns the timeline and the end of the lean, s.
pub fn naive_lean_then_extend(robot: &Robot, seated: &stsc::pose::Pose) -> (Timeline, f64) {
    let [hip_limits, _, _] = robot.leg_pitch_limits(robot.planner.limit_margin_rad);
    let mut stand = stsc::pose::Pose::zeros(robot);
    stand.apply(robot.posture("standinit").expect("the robot has standinit"));
    let (t0, t1, t2) = (0.8, 1.8, 3.4);
    let mut curves = Vec::new();
    for (i, joint) in robot.joints.iter().enumerate() {
        if joint.unit == CurveUnit::Ratio {
            continue;
        }
        let from = seated.value(i);
        let points = match joint.name.as_str() {
            "LHipPitch" | "RHipPitch" => vec![(t0, from), (t1, hip_limits.lower), (t2, stand.value(i))],
            "LKneePitch" | "RKneePitch" | "LAnklePitch" | "RAnklePitch" => {
                vec![(t0, from), (t1, from), (t2, stand.value(i))]
            }
            _ => vec![(t0, from), (t2, from)],
        };
        curves.push(cubic(&joint.name, &points));
    }
    (Timeline { fps: 25, start_frame: 0, curves }, t1)
}
