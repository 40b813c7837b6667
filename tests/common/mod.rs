//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use stsc::robot::Robot;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The third-party corpus (`../shared/corpus`, or `$STSC_CORPUS`), if present.
///
/// Absent on a user's machine: the calling test prints that it was skipped
/// and returns. With `STSC_REQUIRE_CORPUS=1` (as `.ci/run` sets) a missing
/// corpus fails the test instead.
pub fn corpus(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("STSC_CORPUS").map(PathBuf::from).unwrap_or_else(|| root().join("../shared/corpus"));
    present_or_skipped(test, "the corpus", dir.is_dir(), dir)
}

/// `path` if it is there; otherwise `None` after saying the test was
/// skipped, or a failure under `STSC_REQUIRE_CORPUS=1`.
fn present_or_skipped(test: &str, what: &str, present: bool, path: PathBuf) -> Option<PathBuf> {
    if present {
        return Some(path);
    }
    if std::env::var_os("STSC_REQUIRE_CORPUS").is_some_and(|v| v == "1") {
        panic!("{test}: {what} is required (STSC_REQUIRE_CORPUS=1) but {} does not exist", path.display());
    }
    eprintln!("{test}: skipped, {what} {} is not on this machine", path.display());
    None
}

/// A file of `../shared/reference` (facts the tests may check against,
/// never copied into the repository), if present; absent, the calling test
/// prints that it was skipped, or fails under `STSC_REQUIRE_CORPUS=1` as
/// [`corpus`] does.
pub fn reference(test: &str, name: &str) -> Option<PathBuf> {
    let path = root().join("../shared/reference").join(name);
    present_or_skipped(test, "the reference file", path.is_file(), path)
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
