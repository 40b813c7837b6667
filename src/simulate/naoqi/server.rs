//! Runs a script against the simulated NAO: writes stsc's Python modules
//! (`templates/shim/`) to a temporary folder, starts the interpreter on the
//! script with that folder first on `PYTHONPATH`, and answers its calls on a
//! loopback TCP socket (127.0.0.1, a port the system picks), one JSON object
//! per line each way.
//!
//! The script's first line is `{"op": "hello", "token": ..., "python": ...}`
//! with the token stsc gave it in its environment (any other connection is
//! dropped). Then, per call, `{"op": "call", "service": ..., "method": ...,
//! "args": [...], "post": false}`, `{"op": "service", "name": ...}` (does the
//! service exist), `{"op": "sleep", "s": ...}`, `{"op": "spin"}` (a clock
//! read that polls) or `{"op": "note", "text": ...}`. Each answer carries the
//! simulated time `t` and `ok` (the value), `task` (the id of a posted call)
//! or `error` (the message the script raises as `RuntimeError`). A call that
//! blocks on the robot (a blocking `angleInterpolation*`, `wait`, a sleep)
//! is answered once the simulation has reached its end.
//!
//! The script runs until it exits, or until the simulation ends it: half a
//! second after NAO falls, at the simulated-time limit, or at the
//! wall-clock timeout; then the interpreter is killed.

use std::ffi::OsString;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::Serialize;
use serde_json::{Value, json};

use super::services::{Fault, Reply, SERVICES, methods};
use super::{CallCount, FirstMotion, Said, SimulatedNao, Stop};
use crate::robot::Robot;
use crate::simulate::{SimError, SimOptions, SimReport};
use crate::timeline::Timeline;

/// The Python modules of the shim: (path in the folder, text).
const SHIM: [(&str, &str); 5] = [
    ("_stsc_shim.py", include_str!("../../../templates/shim/_stsc_shim.py")),
    ("_stsc_run.py", include_str!("../../../templates/shim/_stsc_run.py")),
    ("sitecustomize.py", include_str!("../../../templates/shim/sitecustomize.py")),
    ("naoqi.py", include_str!("../../../templates/shim/naoqi.py")),
    ("qi/__init__.py", include_str!("../../../templates/shim/qi/__init__.py")),
];

/// Lines of the script's stderr the report keeps.
const KEEP_STDERR: usize = 200;

/// What to run.
#[derive(Debug, Clone)]
pub struct ScriptSpec {
    /// The interpreter (`python3`, or `$STSC_PYTHON`).
    pub python: OsString,
    pub script: PathBuf,
    /// The script's own arguments.
    pub args: Vec<OsString>,
    /// Wall-clock time the script may take, s.
    pub wall_timeout_s: f64,
    /// Simulated time the script may take, s.
    pub max_time_s: f64,
    /// Send the script's stdout to stsc's stderr (when stsc's own stdout is
    /// a JSON report), else to stsc's stdout.
    pub stdout_to_stderr: bool,
    /// Echo the script's stderr as it comes (it is kept for the report
    /// either way).
    pub echo_stderr: bool,
}

/// How the script ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ScriptEnd {
    /// It exited by itself ([`ScriptOutcome::status`]).
    Exited,
    /// A signal ended it.
    Signalled,
    /// The simulation ended half a second after NAO fell; stsc stopped it.
    Fell,
    /// It reached the simulated-time limit; stsc stopped it.
    TimeLimit,
    /// It ran past the wall-clock timeout; stsc stopped it.
    Timeout,
    /// The physics became unstable; stsc stopped it.
    Unstable,
}

/// What the script did.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ScriptOutcome {
    pub end: ScriptEnd,
    /// Its exit status (absent when it did not exit by itself).
    pub status: Option<i32>,
    /// One line saying how it ended.
    pub message: String,
    /// When it ended, s of simulated time since it started.
    pub end_s: f64,
    /// The interpreter's version, as the script reported it.
    pub python: Option<String>,
    /// NAOqi calls (and sleeps) it made.
    pub calls: u64,
    /// Its calls by service and method, in the order first made.
    pub call_counts: Vec<CallCount>,
    /// Its first command that moved a joint.
    pub first_motion: Option<FirstMotion>,
    /// Calls the simulated NAO does not have.
    pub unsupported: Vec<CallCount>,
    /// What it said (ALTextToSpeech).
    pub said: Vec<Said>,
    /// Its stderr, line by line (the first 200 lines).
    pub stderr: Vec<String>,
}

/// A script run: the simulation's report and what the script did.
#[derive(Debug, Clone)]
pub struct ScriptRun {
    pub report: SimReport,
    pub script: ScriptOutcome,
}

/// What stops a run before it starts.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The interpreter or the socket could not be set up.
    #[error("{0}")]
    Start(String),
}

/// Runs `spec.script` against NAO as `start` begins (its start pose and
/// chair placement; see [`super::SimulatedNao::new`]) under `options`.
pub fn run_script(
    robot: &Robot,
    start: &Timeline,
    options: &SimOptions,
    spec: &ScriptSpec,
) -> Result<ScriptRun, RunError> {
    if !(spec.max_time_s.is_finite() && spec.max_time_s > 0.0) {
        return Err(
            SimError::Options(format!("the simulated-time limit must be positive, got {} s", spec.max_time_s)).into()
        );
    }
    let mut nao = SimulatedNao::new(robot, start, options, spec.max_time_s)?;
    let folder = tempfile::Builder::new()
        .prefix("stsc-naoqi-")
        .tempdir()
        .map_err(|e| RunError::Start(format!("cannot make a folder for the NAOqi shim: {e}")))?;
    for (path, text) in SHIM {
        let file = folder.path().join(path);
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).map_err(|e| RunError::Start(format!("cannot write the NAOqi shim: {e}")))?;
        }
        std::fs::write(&file, text).map_err(|e| RunError::Start(format!("cannot write the NAOqi shim: {e}")))?;
    }
    let listener = TcpListener::bind("127.0.0.1:0")
        .map_err(|e| RunError::Start(format!("cannot open a loopback socket for the script: {e}")))?;
    let address = listener.local_addr().map_err(|e| RunError::Start(e.to_string()))?;
    let token = token();
    let mut child = spawn(spec, folder.path(), &address.to_string(), &token)?;
    let stderr = Arc::new(Mutex::new(Vec::new()));
    let mut pumps = Vec::new();
    if let Some(err) = child.stderr.take() {
        let (lines, echo) = (Arc::clone(&stderr), spec.echo_stderr);
        pumps.push(std::thread::spawn(move || pump(err, Some(lines), echo)));
    }
    if let Some(out) = child.stdout.take() {
        pumps.push(std::thread::spawn(move || pump(out, None, true)));
    }
    let deadline = Instant::now() + Duration::from_secs_f64(spec.wall_timeout_s.clamp(0.1, 86_400.0));
    nao.deadline = Some(deadline);
    let mut python = None;
    let served = serve(&mut nao, &listener, &mut child, &token, deadline, &mut python);
    let (end, status) = match served {
        Served::Exited => match wait_until(&mut child, deadline) {
            Some(s) => match s.code() {
                Some(code) => (ScriptEnd::Exited, Some(code)),
                None => (ScriptEnd::Signalled, None),
            },
            None => (ScriptEnd::Timeout, None),
        },
        Served::Stopped(ref stop) => (
            match stop {
                Stop::Fell(_) => ScriptEnd::Fell,
                Stop::TimeLimit(_) => ScriptEnd::TimeLimit,
                Stop::Sim(_) => ScriptEnd::Unstable,
                Stop::Timeout => ScriptEnd::Timeout,
            },
            None,
        ),
        Served::Timeout => (ScriptEnd::Timeout, None),
    };
    if status.is_none() {
        let _ = child.kill();
        let _ = child.wait();
    }
    for p in pumps {
        let _ = p.join();
    }
    let end_s = nao.now();
    let message = match (end, status, &served) {
        (ScriptEnd::Exited, Some(code), _) => format!("exited with status {code} at {end_s:.2} s"),
        (ScriptEnd::Signalled, ..) => format!("ended by a signal at {end_s:.2} s"),
        (_, _, Served::Stopped(Stop::Fell(t))) => {
            format!("stopped at {end_s:.2} s: the simulation ended half a second after NAO fell ({t:.2} s)")
        }
        (_, _, Served::Stopped(Stop::TimeLimit(t))) => {
            format!("stopped: still running after {t} s of simulated time (the limit; `--max-time` sets it)")
        }
        (_, _, Served::Stopped(Stop::Sim(m))) => format!("stopped at {end_s:.2} s: {m}"),
        _ => format!(
            "stopped: still running after {} s of wall-clock time, at {end_s:.2} s of simulated time (`--timeout` \
             sets the limit; a loop that neither sleeps nor calls NAOqi nor reads the clock never lets simulated time pass)",
            spec.wall_timeout_s
        ),
    };
    let mut stderr = std::mem::take(&mut *stderr.lock().unwrap_or_else(|e| e.into_inner()));
    stderr.truncate(KEEP_STDERR);
    let script = ScriptOutcome {
        end,
        status,
        message,
        end_s,
        python,
        calls: nao.calls,
        call_counts: nao.call_counts.clone(),
        first_motion: nao.first_motion.clone(),
        unsupported: nao.unsupported.clone(),
        said: nao.said.clone(),
        stderr,
    };
    let stopped = matches!(served, Served::Stopped(Stop::Fell(_) | Stop::Sim(_)));
    let report = nao.finish(stopped);
    Ok(ScriptRun { report, script })
}

/// A token only the script's environment knows (connections without it are
/// dropped).
fn token() -> String {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos()));
    h.write_u32(std::process::id());
    format!("{:016x}", h.finish())
}

fn spawn(spec: &ScriptSpec, shim: &Path, address: &str, token: &str) -> Result<Child, RunError> {
    let mut path = shim.as_os_str().to_owned();
    if let Some(existing) = std::env::var_os("PYTHONPATH").filter(|p| !p.is_empty()) {
        path.push(if cfg!(windows) { ";" } else { ":" });
        path.push(existing);
    }
    Command::new(&spec.python)
        .arg("-u")
        .arg(shim.join("_stsc_run.py"))
        .arg(&spec.script)
        .args(&spec.args)
        .env("PYTHONPATH", path)
        .env("STSC_NAOQI_ADDRESS", address)
        .env("STSC_NAOQI_TOKEN", token)
        .stdin(Stdio::inherit())
        .stdout(if spec.stdout_to_stderr { Stdio::piped() } else { Stdio::inherit() })
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            RunError::Start(format!(
                "cannot run `{}`: {e}; set `STSC_PYTHON` to a Python interpreter",
                spec.python.to_string_lossy()
            ))
        })
}

/// Copies `from` to stsc's stderr line by line (when `echo`), keeping the
/// lines in `keep`.
fn pump(from: impl Read, keep: Option<Arc<Mutex<Vec<String>>>>, echo: bool) {
    let mut reader = BufReader::new(from);
    let mut line = Vec::new();
    loop {
        line.clear();
        match reader.read_until(b'\n', &mut line) {
            Ok(0) | Err(_) => return,
            Ok(_) => {
                if echo {
                    let _ = std::io::stderr().write_all(&line);
                }
                if let Some(keep) = &keep {
                    let text = String::from_utf8_lossy(&line).trim_end_matches(['\n', '\r']).to_string();
                    let mut lines = keep.lock().unwrap_or_else(|e| e.into_inner());
                    if lines.len() < KEEP_STDERR {
                        lines.push(text);
                    }
                }
            }
        }
    }
}

fn wait_until(child: &mut Child, deadline: Instant) -> Option<std::process::ExitStatus> {
    loop {
        match child.try_wait() {
            Ok(Some(s)) => return Some(s),
            Ok(None) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(5)),
            _ => return None,
        }
    }
}

enum Served {
    /// The script closed the connection (or never opened one) and exits.
    Exited,
    Stopped(Stop),
    Timeout,
}

/// Accepts the script's connection and answers it until it closes.
fn serve(
    nao: &mut SimulatedNao<'_>,
    listener: &TcpListener,
    child: &mut Child,
    token: &str,
    deadline: Instant,
    python: &mut Option<String>,
) -> Served {
    if listener.set_nonblocking(true).is_err() {
        return Served::Exited;
    }
    loop {
        let stream = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(_) => {
                    if matches!(child.try_wait(), Ok(Some(_))) {
                        return Served::Exited;
                    }
                    if Instant::now() >= deadline {
                        return Served::Timeout;
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
            }
        };
        match session(nao, stream, token, deadline, python) {
            // A stranger: wait for the script.
            None => continue,
            Some(s) => return s,
        }
    }
}

/// One connection: `None` if it was not the script's.
fn session(
    nao: &mut SimulatedNao<'_>,
    stream: TcpStream,
    token: &str,
    deadline: Instant,
    python: &mut Option<String>,
) -> Option<Served> {
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_nodelay(true);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(50)));
    let mut writer = stream.try_clone().ok()?;
    let mut reader = BufReader::new(stream);
    let mut line = Vec::new();
    let mut greeted = false;
    loop {
        match reader.read_until(b'\n', &mut line) {
            Ok(0) => return greeted.then_some(Served::Exited),
            Ok(_) if line.ends_with(b"\n") => {}
            Ok(_) => continue,
            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {
                if Instant::now() >= deadline {
                    return Some(Served::Timeout);
                }
                continue;
            }
            Err(_) => return greeted.then_some(Served::Exited),
        }
        let request: Value = match serde_json::from_slice(&line) {
            Ok(v) => v,
            Err(e) if greeted => {
                let answer =
                    json!({"t": nao.now(), "error": format!("stsc's simulated NAO could not read the call: {e}")});
                if send(&mut writer, &answer).is_err() {
                    return Some(Served::Exited);
                }
                line.clear();
                continue;
            }
            Err(_) => return None,
        };
        line.clear();
        if !greeted {
            if request["op"] != "hello" || request["token"] != token {
                return None;
            }
            greeted = true;
            *python = request["python"].as_str().map(str::to_string);
            if send(&mut writer, &json!({"t": nao.now(), "ok": null})).is_err() {
                return Some(Served::Exited);
            }
            continue;
        }
        let answer = match answer(nao, &request) {
            Ok(a) => a,
            Err(stop) => return Some(Served::Stopped(stop)),
        };
        if send(&mut writer, &answer).is_err() {
            return Some(Served::Exited);
        }
        if Instant::now() >= deadline {
            return Some(Served::Timeout);
        }
    }
}

fn send(writer: &mut TcpStream, value: &Value) -> std::io::Result<()> {
    let mut text = value.to_string();
    text.push('\n');
    writer.write_all(text.as_bytes())
}

/// The answer to one request (`Err`: the simulation stops the script).
fn answer(nao: &mut SimulatedNao<'_>, request: &Value) -> Result<Value, Stop> {
    let op = request["op"].as_str().unwrap_or("");
    match op {
        "sleep" => {
            let s = request["s"].as_f64().filter(|s| s.is_finite() && *s >= 0.0).unwrap_or(0.0);
            nao.calls += 1;
            nao.note_call("time.sleep");
            // Asleep at least `s`, as the script's clock computes it.
            let now = nao.now();
            let mut t = now + s;
            while t - now < s {
                t = f64::from_bits(t.to_bits() + 1);
            }
            nao.advance_to(t)?;
            return Ok(json!({"t": nao.now(), "ok": null}));
        }
        "spin" => {
            let t = nao.now() + super::POLL_CALL_S;
            nao.advance_to(t)?;
            return Ok(json!({"t": nao.now(), "ok": null}));
        }
        "note" => {
            let text = request["text"].as_str().unwrap_or("").to_string();
            nao.services.warnings.push(text);
            return Ok(json!({"t": nao.now(), "ok": null}));
        }
        "service" => {
            let name = request["name"].as_str().unwrap_or("");
            nao.count_call()?;
            return Ok(match methods(name) {
                Some(m) => json!({"t": nao.now(), "ok": m}),
                None => {
                    nao.note_unsupported(name);
                    json!({"t": nao.now(), "error": unsupported(name)})
                }
            });
        }
        "call" => {}
        other => return Ok(json!({"t": nao.now(), "error": format!("stsc's simulated NAO has no request `{other}`")})),
    }
    nao.count_call()?;
    let service = request["service"].as_str().unwrap_or("");
    let method = request["method"].as_str().unwrap_or("");
    nao.note_call(&format!("{service}.{method}"));
    let post = request["post"].as_bool().unwrap_or(false);
    let empty = Vec::new();
    let args = request["args"].as_array().unwrap_or(&empty);
    let reply = match nao.dispatch(service, method, args) {
        Ok(r) => r,
        Err(Fault::Error(m)) => return Ok(json!({"t": nao.now(), "error": m})),
        Err(Fault::Unsupported(call)) => {
            nao.note_unsupported(&call);
            return Ok(json!({"t": nao.now(), "error": unsupported(&call)}));
        }
    };
    match reply {
        Reply::Value(v) if post => {
            let id = nao.motion.instant(nao.now());
            Ok(json!({"t": nao.now(), "task": id, "ok": v}))
        }
        Reply::Value(v) => Ok(json!({"t": nao.now(), "ok": v})),
        Reply::Task { id, .. } if post => Ok(json!({"t": nao.now(), "task": id, "ok": null})),
        Reply::Task { until, .. } => {
            nao.advance_to(until)?;
            Ok(json!({"t": nao.now(), "ok": null}))
        }
        Reply::Posted { id, value, .. } if post => Ok(json!({"t": nao.now(), "task": id, "ok": value})),
        Reply::Posted { value, .. } => Ok(json!({"t": nao.now(), "ok": value})),
        Reply::Wait { id, until } => {
            let stop = nao.motion.task(id).map_or(nao.now(), |k| k.stop_s()).min(until);
            if stop > nao.now() {
                nao.advance_to(stop)?;
            }
            let done = nao.motion.task(id).is_none_or(|k| !k.running(nao.now()));
            Ok(json!({"t": nao.now(), "ok": done}))
        }
    }
}

/// The message for a service or method the simulated NAO does not have.
fn unsupported(call: &str) -> String {
    if call.contains('.') {
        format!("stsc's simulated NAO has no `{call}`")
    } else {
        format!("stsc's simulated NAO has no `{call}` (it has {})", SERVICES.join(", "))
    }
}
