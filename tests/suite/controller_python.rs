//! The runtime controller of generated scripts is the Rust controller line
//! for line: a closed-loop simulation of the script stsc wrote (its lists
//! and its embedded controller, read back as `stsc simulate stand.py` reads
//! them) records every cycle's sensor reading and command; the script's own
//! Python `Controller`, fed the same readings under `python3`, must send the
//! same commands and go through the same gates, aborts and exit. Worlds
//! where the controller passes its gate and stands, sits back down after a
//! gate times out, and aborts off the seat are all replayed.

use crate::common;

use std::process::Command;

use serde_json::{Value, json};
use stsc::controller::Controller;
use stsc::emit::python::{Preflight, PythonOptions, write};
use stsc::robot::Robot;
use stsc::simulate::{ChairStyle, SimOptions, SimReport, SimVerdict, simulate_controlled};
use stsc::timeline::Timeline;
use stsc::{CompileRequest, compile};

/// The 11 cm script as `stsc compile` writes it, and its lists and
/// controller as `stsc simulate` reads them back.
fn script() -> (String, Timeline, Controller) {
    let robot = Robot::nao_v5();
    let compiled = compile(&CompileRequest::new(robot.clone(), 0.11)).unwrap();
    let mut controller = compiled.controller.clone().expect("a stand-up plan has a controller");
    controller.preflight.max_start_error_rad = Some(5f64.to_radians());
    let options = PythonOptions {
        controller: Some(controller),
        preflight: Some(Preflight::for_robot(&robot, 5f64.to_radians(), None)),
        ..PythonOptions::default()
    };
    let text = write(&compiled.timeline, &options).unwrap();
    let timeline = stsc::read::python::read(&text, "stand.py").unwrap().items.remove(0).timeline;
    let controller = stsc::read::controller::from_python(&text, "stand.py").unwrap().unwrap();
    (text, timeline, controller)
}

fn simulate(timeline: &Timeline, controller: &Controller, options: &SimOptions) -> SimReport {
    simulate_controlled(&Robot::nao_v5(), timeline, controller, options).unwrap()
}

/// Feeds `report`'s recorded readings to the script's Python controller;
/// returns what it sent and did, as JSON.
fn replay(text: &str, timeline: &Timeline, report: &SimReport) -> Value {
    let control = report.control.as_ref().expect("a closed-loop run");
    let names: Vec<&str> = timeline.curves.iter().map(|c| c.joint.as_str()).collect();
    let cycles: Vec<Value> = control
        .log
        .iter()
        .map(|c| {
            json!({
                "t": c.time_s,
                "fsr": c.reading.fsr_kg,
                "pitch": c.reading.torso_pitch_rad,
                "gyro": c.reading.gyro_pitch_rad_s,
                "joints": c.reading.joints_rad,
            })
        })
        .collect();
    let sandbox = common::Sandbox::new();
    let script = sandbox.script("stand.py", text);
    let input = sandbox.script("cycles.json", &json!({ "names": names, "cycles": cycles }).to_string());
    let driver = sandbox.script(
        "replay.py",
        r#"
import json, sys
namespace = {"__name__": "stand"}
exec(compile(open(sys.argv[1]).read(), sys.argv[1], "exec"), namespace)
data = json.load(open(sys.argv[2]))
order = [namespace["names"].index(n) for n in data["names"]]
def plan(values):
    return [values[i] for i in order]
Controller = namespace["Controller"]
ctl = namespace["CONTROLLER"]
cycles = data["cycles"]
start = cycles[0]["joints"]
c = Controller(ctl, data["names"], plan(namespace["times"]), plan(namespace["keys"]), start, cycles[0]["t"] - ctl["cycle_s"])
commands = []
for cycle in cycles:
    commands.append(c.step(cycle["t"], cycle["fsr"], cycle["pitch"], cycle["gyro"], cycle["joints"]))
print(json.dumps({"commands": commands, "events": c.events, "exit": c.exit}))
"#,
    );
    let output = Command::new("python3")
        .arg(&driver)
        .arg(&script)
        .arg(&input)
        .env("PYTHONPATH", common::root().join("tests/python"))
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .expect("python3 runs");
    assert!(output.status.success(), "the replay failed: {}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).expect("the replay prints JSON")
}

/// Python and Rust sent the same commands and took the same decisions.
fn assert_same(report: &SimReport, python: &Value) {
    let control = report.control.as_ref().unwrap();
    let commands = python["commands"].as_array().unwrap();
    assert_eq!(commands.len(), control.log.len(), "one command per cycle");
    let mut worst = 0.0f64;
    for (k, (rust, py)) in control.log.iter().zip(commands).enumerate() {
        for (j, (a, b)) in rust.command.iter().zip(py.as_array().unwrap()).enumerate() {
            let d = (a - b.as_f64().unwrap()).abs();
            worst = worst.max(d);
            assert!(d < 1e-9, "cycle {k} (t {:.2} s), joint {j}: Rust {a}, Python {b}", rust.time_s);
        }
    }
    let events: Vec<(String, String)> = control
        .events
        .iter()
        .map(|e| (e.kind.clone(), format!("{:.4} {:.4} {}", e.time_s, e.plan_s, e.detail)))
        .collect();
    let py_events: Vec<(String, String)> = python["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let e = e.as_array().unwrap();
            let f = |i: usize| e[i].as_f64().unwrap();
            (e[2].as_str().unwrap().to_string(), format!("{:.4} {:.4} {}", f(0), f(1), e[3].as_str().unwrap()))
        })
        .collect();
    assert_eq!(events, py_events, "the same events, at the same times, with the same words");
    let exit = control.exit.as_ref().unwrap();
    assert_eq!(python["exit"], json!([exit.status, exit.message]), "the same exit");
    eprintln!("{} cycles, largest command difference {worst:e} rad, exit {}", commands.len(), exit.status);
}

fn chair(height_m: f64) -> SimOptions {
    SimOptions::with_chair(ChairStyle::Stool, height_m)
}

#[test]
fn the_python_controller_stands_up_as_the_rust_one() {
    let (text, timeline, controller) = script();
    let report = simulate(&timeline, &controller, &chair(0.11));
    assert_eq!(report.verdict.name(), "stood", "{}", report.reason);
    assert_same(&report, &replay(&text, &timeline, &report));
}

#[test]
fn the_python_controller_sits_back_down_as_the_rust_one() {
    // 2 cm lower than measured: the seat-off gate times out.
    let (text, timeline, controller) = script();
    let report = simulate(&timeline, &controller, &chair(0.09));
    let exit = report.control.as_ref().unwrap().exit.as_ref().unwrap();
    assert_eq!(exit.status, 3, "{}", exit.message);
    assert!(exit.message.starts_with("sat back down"), "{}", exit.message);
    assert_same(&report, &replay(&text, &timeline, &report));
}

#[test]
fn the_python_controller_aborts_off_the_seat_as_the_rust_one() {
    // Weak knees: off the seat, the torso falls back beyond the window.
    let (text, timeline, controller) = script();
    let mut robot = Robot::nao_v5();
    for j in robot.joints.iter_mut().filter(|j| j.name.ends_with("KneePitch")) {
        j.effort_n_m *= 0.4;
    }
    let report = simulate_controlled(&robot, &timeline, &controller, &chair(0.11)).unwrap();
    let control = report.control.as_ref().unwrap();
    assert!(control.events.iter().any(|e| e.kind == "abort"), "{:?}", control.events);
    // The abort lowers NAO into the crouch: it does not fall.
    assert_ne!(report.verdict, SimVerdict::Fell, "{}", report.reason);
    assert_eq!(control.exit.as_ref().map(|e| e.status), Some(3), "{:?}", control.exit);
    assert_same(&report, &replay(&text, &timeline, &report));
}
