//! A plan played closed loop: the runtime controller
//! ([`crate::controller::runtime::Runtime`]) in the loop, as the generated
//! script runs it on the robot.
//!
//! The world settles as for an open-loop run. At t = 0 the controller's
//! preflight reads the robot's condition (motor temperatures, battery) and
//! the joint angles, and refuses (nothing moves) as the script would. Then,
//! once per ALMotion cycle ([`Controller::cycle_s`]), it reads the simulated
//! sensors ([`super::sensors`]: lagged, noisy) and sends every driven joint's
//! target as `setAngles` does: the command reaches the motors
//! [`SimOptions::latency_s`] later, and each motor's reference moves towards
//! it at most [`Controller::speed_fraction`] of the joint's speed limit.
//! After the controller ends, its last command holds for
//! [`SimOptions::hold_s`] (or until NAO is at rest).

use std::collections::VecDeque;

use serde::Serialize;

use super::machine::{Machine, Start};
use super::motion::Playback;
use super::sensors::Sensors;
use super::{SimError, SimOptions, SimReport, setup};
use crate::controller::runtime::{Condition, DrivenJoint, Reading, Runtime};
use crate::controller::{Controller, Event, Exit};
use crate::robot::Robot;
use crate::timeline::Timeline;

/// What the controller did in a closed-loop run.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ControlRun {
    /// Every gate, abort and the end, in order (times of the timeline's
    /// clock: 0 when the controller starts).
    pub events: Vec<Event>,
    /// How the script would end; `None` if the simulation ended first (a
    /// fall).
    pub exit: Option<Exit>,
    /// The seat estimate when the controller ended, m lower than planned.
    pub seat_estimate_m: f64,
    /// The plan's clock when the controller ended, s.
    pub plan_s: f64,
    /// What the controller saw and did, cycle by cycle.
    #[serde(skip)]
    #[schemars(skip)]
    pub log: Vec<crate::controller::runtime::CycleLog>,
}

/// Simulates `timeline` played by `controller` (see the module
/// documentation); the report's [`SimReport::control`] says what the
/// controller did.
pub fn simulate_controlled(
    robot: &Robot,
    timeline: &Timeline,
    controller: &Controller,
    options: &SimOptions,
) -> Result<SimReport, SimError> {
    let s = setup(robot, timeline, options)?;
    if !(controller.cycle_s.is_finite() && controller.cycle_s >= options.control_period_s && controller.cycle_s <= 0.1)
    {
        return Err(SimError::Options(format!(
            "the controller's cycle must be between the control period and 100 ms, got {} s",
            controller.cycle_s
        )));
    }
    let start = Start { actual_pose: &s.pose_start, chair: s.chair, duration_s: f64::INFINITY };
    let mut machine = Machine::new(robot, options, start, s.placement)?;
    let playback = Playback::new(robot, &machine.model, &s.curves, &s.pose0, options);
    machine.reset_references(&playback.at(0.0));
    let start_rad: Vec<f64> = (0..robot.joints.len()).map(|j| s.pose_start.value(j)).collect();
    let mut sensors = Sensors::new(&machine, options.sensors, &start_rad);
    // Each simulated joint follows a driven joint (its index in `s.curves`)
    // or holds its start.
    let source: Vec<Option<usize>> = machine
        .model
        .joints
        .iter()
        .map(|sj| {
            let j = sj.follows.unwrap_or(sj.joint);
            s.curves.iter().position(|(i, _)| *i == j)
        })
        .collect();
    let driven: Vec<DrivenJoint> =
        s.curves.iter().map(|&(i, curve)| DrivenJoint { name: &robot.joints[i].name, curve }).collect();
    let max_speeds = machine.max_speeds();
    let command_speeds: Vec<f64> = max_speeds.iter().map(|v| v * controller.speed_fraction).collect();
    let hold = playback.at(0.0);
    let mut current = hold.clone();
    let mut queue: VecDeque<(f64, Vec<f64>)> = VecDeque::new();
    let mut runtime: Option<Runtime> = None;
    let mut started = false;
    let mut next_cycle = 0.0;
    let waits: f64 = controller.gates.iter().map(|g| g.max_wait_s).sum();
    let longest = options.settle_s
        + controller.end_s
            * (1.0 + 1.0 / controller.abort.reverse_rate.max(0.05) + 1.0 / controller.pace.min_rate.max(0.05))
        + waits
        + controller.settle_max_s
        + options.hold_s
        + options.latency_s;
    let periods = (longest / machine.period_s).ceil() as usize;
    let lag = options.latency_s;
    for _ in 0..periods {
        let t0 = machine.time_s();
        if t0 < -1e-9 {
            // Settling: the start pose held, as open loop.
            let t1 = t0 + machine.period_s;
            machine.period(&playback.at(t0 - lag), &playback.at(t1 - lag), &max_speeds)?;
            sensors.record(&machine);
            continue;
        }
        if t0 + 1e-9 >= next_cycle && machine.duration.is_infinite() {
            next_cycle += controller.cycle_s;
            if let Some(snapshot) = sensors.read() {
                let reading = Reading {
                    fsr_kg: snapshot.fsr_kg,
                    torso_pitch_rad: snapshot.torso_angle_rad[1],
                    gyro_pitch_rad_s: snapshot.gyro_rad_s[1],
                    joints_rad: s.curves.iter().map(|(i, _)| snapshot.joints_rad[*i]).collect(),
                };
                let rt = runtime.get_or_insert_with(|| {
                    Runtime::new(controller, &driven, &reading.joints_rad, t0 - controller.cycle_s)
                });
                if !started {
                    started = true;
                    let ready = rt.preflight(&condition(controller, options)).is_ok()
                        && rt.preflight_angles(&reading.joints_rad).is_ok();
                    if !ready {
                        // Refused: nothing moves.
                        machine.duration = t0;
                    }
                }
                if machine.duration.is_infinite() {
                    let targets = rt.step(t0, &reading);
                    queue.push_back((t0 + lag, targets));
                    if rt.exit().is_some() {
                        machine.duration = t0 + lag;
                    }
                }
            }
        }
        while queue.front().is_some_and(|(t, _)| *t <= t0 + 1e-9) {
            let (_, targets) = queue.pop_front().expect("checked");
            for (k, src) in source.iter().enumerate() {
                current[k] = src.map_or(hold[k], |d| targets[d]);
            }
        }
        machine.period(&current, &current, &command_speeds)?;
        sensors.record(&machine);
        if machine.finished() {
            break;
        }
    }
    let control = runtime.map(|rt| ControlRun {
        exit: rt.exit().cloned(),
        seat_estimate_m: rt.seat_estimate_m(),
        plan_s: rt.plan_s(),
        events: rt.events,
        log: rt.log,
    });
    let mut report = machine.report(s.chair, s.lift, s.tilt, s.warnings);
    report.control = control;
    Ok(report)
}

/// What the preflight reads of the simulated robot.
fn condition(controller: &Controller, options: &SimOptions) -> Condition {
    let motors: Vec<(u8, f64)> = controller.preflight.motor_joints.iter().map(|j| options.condition.motor(j)).collect();
    Condition {
        motor_status: motors.iter().map(|m| m.0).collect(),
        motor_temperature_c: motors.iter().map(|m| m.1).collect(),
        battery: options.condition.battery,
    }
}
