//! The runtime monitor of generated scripts (`stsc compile --monitor`),
//! run under `python3` against the project's stand-in NAOqi modules with
//! scripted foot pressure readings: the paper's CoP region controller
//! (Table 1) must stop a motion whose CoP reaches the edge of the loaded
//! feet, and after the motion correct the ankles by bounded steps towards
//! the Middle region. Before the motion, both feet must carry load.

use crate::common;

use common::Sandbox;
use serde_json::Value;
use stsc::emit::python::{Monitor, Preflight, PythonExport, PythonOptions, Runtime, write};
use stsc::number::NumberStyle;
use stsc::robot::Robot;
use stsc::{CompileRequest, compile};

fn script(runtime: Runtime) -> (String, Monitor) {
    let compiled = compile(&CompileRequest::new(Robot::nao_v5(), 0.11)).unwrap();
    (script_for(&compiled.timeline, runtime), monitor())
}

fn monitor() -> Monitor {
    Monitor::for_robot(&Robot::nao_v5(), (-0.02, 0.02), 3.0).expect("NAO V5 has foot pressure sensors")
}

fn stand_up() -> stsc::timeline::Timeline {
    compile(&CompileRequest::new(Robot::nao_v5(), 0.11)).unwrap().timeline
}

fn script_for(timeline: &stsc::timeline::Timeline, runtime: Runtime) -> String {
    let options = PythonOptions {
        export: PythonExport::Bezier,
        numbers: NumberStyle::G6,
        runtime,
        comments: Vec::new(),
        monitor: Some(monitor()),
        preflight: Some(Preflight::for_robot(&Robot::nao_v5(), 5f64.to_radians(), None)),
    };
    write(timeline, &options).unwrap()
}

/// Eight readings (kg) whose CoP is `x` m in front of the ankles with
/// `load` kg in all: weight split between the front and rear sensors.
fn readings(monitor: &Monitor, x: f64, load: f64) -> Vec<f64> {
    let xs: Vec<f64> = monitor.sensors.iter().map(|s| s.1).collect();
    let front = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let rear: Vec<f64> = xs.iter().cloned().filter(|v| *v < 0.0).collect();
    let rear_mean = rear.iter().sum::<f64>() / rear.len() as f64;
    // share s on the front sensors: s front + (1 - s) rear_mean = x
    let s = (x - rear_mean) / (front - rear_mean);
    xs.iter().map(|v| if *v > 0.0 { load * s / 4.0 } else { load * (1.0 - s) / 4.0 }).collect()
}

/// The CoP the monitor computes from `values` (the same formula, in Rust).
fn cop(monitor: &Monitor, values: &[f64]) -> f64 {
    let load: f64 = values.iter().sum();
    values.iter().zip(&monitor.sensors).map(|(w, s)| w * s.1).sum::<f64>() / load
}

fn run(runtime: Runtime, frames: &[Vec<f64>], hold: &str) -> (std::process::Output, Vec<Value>, Monitor) {
    run_feet(runtime, frames, hold, [2.0, 2.0])
}

/// Runs the script with both feet carrying `feet` kg before the motion.
fn run_feet(
    runtime: Runtime,
    frames: &[Vec<f64>],
    hold: &str,
    feet: [f64; 2],
) -> (std::process::Output, Vec<Value>, Monitor) {
    let timeline = stand_up();
    let sandbox = Sandbox::new();
    let path = sandbox.script("stand.py", &script_for(&timeline, runtime));
    let fsr = serde_json::to_string(frames).unwrap();
    let angles = common::start_angles(&timeline, &[]);
    let feet = serde_json::to_string(&feet).unwrap();
    let env = [("STSC_FAKE_FSR", fsr.as_str()), ("STSC_FAKE_ANGLES", &angles), ("STSC_FAKE_FOOT_WEIGHTS", &feet)];
    let (output, log) = sandbox.run_with("python3", &path, &["--hold", hold], &env);
    (output, log, monitor())
}

fn calls<'a>(log: &'a [Value], name: &str) -> Vec<&'a Value> {
    log.iter().filter(|e| e["call"] == name).collect()
}

fn assert_no_refusals(log: &[Value], output: &std::process::Output) {
    let refused: Vec<&Value> = log.iter().filter(|e| e.get("error").is_some()).collect();
    assert!(refused.is_empty(), "refused calls {refused:?}\nstderr: {}", String::from_utf8_lossy(&output.stderr));
}

#[test]
fn a_cop_at_the_heels_of_loaded_feet_stops_the_motion() {
    let monitor = script(Runtime::Naoqi).1;
    let heels = readings(&monitor, -0.0299, 4.0);
    assert!(cop(&monitor, &heels) < monitor.stop_back_m);
    for runtime in [Runtime::Naoqi, Runtime::Qi] {
        let (output, log, _) = run(runtime, std::slice::from_ref(&heels), "0.2");
        assert_no_refusals(&log, &output);
        assert_eq!(output.status.code(), Some(3), "{runtime:?}: {}", String::from_utf8_lossy(&output.stderr));
        assert!(String::from_utf8_lossy(&output.stderr).contains("the CoP reached the heels"));
        let kills = calls(&log, "killTasksUsingResources");
        assert_eq!(kills.len(), 1, "{runtime:?}");
        assert!(calls(&log, "changeAngles").is_empty(), "no balancing after a stop");
        // Stiffness first, then the posted motion, then the stop.
        let order: Vec<&str> = log.iter().filter_map(|e| e["call"].as_str()).collect();
        let pos = |c: &str| order.iter().position(|x| *x == c).unwrap();
        assert!(pos("stiffnessInterpolation") < pos("angleInterpolationBezier"));
        assert!(pos("angleInterpolationBezier") < pos("killTasksUsingResources"));
    }
}

#[test]
fn unloaded_feet_are_not_judged() {
    // Seated, the feet carry little: a CoP at the heels means nothing.
    let monitor = script(Runtime::Naoqi).1;
    let light = readings(&monitor, -0.0299, 1.0);
    assert!(1.0 < monitor.loaded_kg);
    let (output, log, _) = run(Runtime::Naoqi, &[light], "0.2");
    assert_no_refusals(&log, &output);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(calls(&log, "killTasksUsingResources").is_empty() && calls(&log, "changeAngles").is_empty());
}

/// The bounded corrections the controller must make for a constant CoP
/// `x` over `ticks` control periods, computed here independently.
fn expected_steps(m: &Monitor, x: f64, ticks: usize) -> Vec<f64> {
    let mut total = 0.0;
    let mut steps = Vec::new();
    for _ in 0..ticks {
        let edge = if x < m.regions_m.0 {
            m.regions_m.0
        } else if x > m.regions_m.1 {
            m.regions_m.1
        } else {
            continue;
        };
        let step = (m.gain_rad_per_m * (x - edge)).clamp(-m.max_step_rad, m.max_step_rad);
        let step = step.clamp(-m.max_total_rad - total, m.max_total_rad - total);
        if step != 0.0 {
            steps.push(step);
            total += step;
        }
    }
    steps
}

fn changes(log: &[Value]) -> Vec<f64> {
    calls(log, "changeAngles")
        .iter()
        .map(|e| {
            assert_eq!(e["names"], serde_json::json!(["LAnklePitch", "RAnklePitch"]));
            let c = e["changes"].as_array().unwrap();
            assert_eq!(c[0], c[1], "both ankles turn together");
            c[0].as_f64().unwrap()
        })
        .collect()
}

#[test]
fn after_the_motion_a_back_or_front_cop_is_corrected_by_bounded_ankle_steps() {
    let monitor = script(Runtime::Naoqi).1;
    let ticks = (0.5 / monitor.period_s).round() as usize;
    for (runtime, x) in [(Runtime::Naoqi, -0.024), (Runtime::Qi, 0.03), (Runtime::Naoqi, 0.0)] {
        let values = readings(&monitor, x, 5.0);
        let x = cop(&monitor, &values);
        let (output, log, _) = run(runtime, &[values], "0.5");
        assert_no_refusals(&log, &output);
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let got = changes(&log);
        let want = expected_steps(&monitor, x, ticks);
        assert_eq!(got.len(), want.len(), "{runtime:?} at {x}: {got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() < 1e-9, "{runtime:?} at {x}: step {g} vs {w}");
        }
        // Back tilts the shanks forward (AnklePitch down), Front back.
        if x < -0.02 {
            assert!(got.iter().all(|s| *s < 0.0) && !got.is_empty());
        } else if x > 0.02 {
            assert!(got.iter().all(|s| *s > 0.0) && !got.is_empty());
        } else {
            assert!(got.is_empty(), "Middle: no correction");
        }
    }
}

#[test]
fn the_total_correction_is_bounded() {
    let monitor = script(Runtime::Naoqi).1;
    let values = readings(&monitor, -0.025, 5.0);
    let (output, log, _) = run(Runtime::Naoqi, &[values], "1.5");
    assert_no_refusals(&log, &output);
    let total: f64 = changes(&log).iter().sum();
    assert!((total + monitor.max_total_rad).abs() < 1e-9, "total {total}, bound {}", monitor.max_total_rad);
    assert!(changes(&log).iter().all(|s| s.abs() <= monitor.max_step_rad + 1e-12));
}

#[test]
fn unloaded_feet_keep_nao_seated() {
    let m = monitor();
    // NAO V5: half of the shank, ankle and foot, 0.3 kg.
    assert!((m.foot_loaded_kg - 0.5 * (0.30142 + 0.13416 + 0.17184)).abs() < 1e-9, "{}", m.foot_loaded_kg);
    let light = m.foot_loaded_kg - 0.01;
    for (runtime, feet) in [(Runtime::Naoqi, [light, 1.0]), (Runtime::Qi, [1.0, light]), (Runtime::Naoqi, [0.0, 0.0])] {
        let (output, log, _) = run_feet(runtime, &[readings(&m, 0.0, 4.0)], "0.2", feet);
        assert_no_refusals(&log, &output);
        assert_eq!(output.status.code(), Some(4), "{runtime:?} {feet:?}: {}", String::from_utf8_lossy(&output.stderr));
        let err = String::from_utf8_lossy(&output.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("preflight: the left foot carries ") && err.contains("put both feet flat on the floor"),
            "{err}"
        );
        // Nothing moved, nothing stiffened; the robot is turned back on.
        assert_eq!(common::assert_quiet_around(&log), ["getListData"], "{runtime:?}");
        assert_eq!(calls(&log, "getListData")[0]["keys"][0], "Device/SubDeviceList/LFoot/FSR/TotalWeight/Sensor/Value");
    }
    // Loaded feet: the monitored motion runs.
    let (output, log, _) = run_feet(Runtime::Naoqi, &[readings(&m, 0.0, 4.0)], "0.2", [m.foot_loaded_kg + 0.01; 2]);
    assert_no_refusals(&log, &output);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert_eq!(
        common::assert_quiet_around(&log)[..4],
        ["getListData", "getAngles", "stiffnessInterpolation", "angleInterpolationBezier"]
    );
}
