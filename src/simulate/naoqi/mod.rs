//! A simulated NAOqi: the NAO of [`crate::simulate`] answering a NAOqi
//! Python script's calls, in simulated time (`stsc simulate --run`).
//!
//! The script runs unmodified under Python with stsc's `naoqi` and `qi`
//! modules first on its path (`templates/shim/`), which send every call
//! over a loopback socket, one JSON line each ([`server`]). Here the calls
//! are answered by the same rigid-body NAO `stsc simulate` plays motions on:
//!
//! * **ALMotion** ([`motion`], [`almotion`]): tasks that hold their joints,
//!   Bezier and timed interpolations played as `stsc simulate` plays a
//!   timeline, `setAngles` as the runtime controller's commands reach the
//!   motors, stiffness as a scale of each motor's torque cap, every command
//!   [`SimOptions::latency_s`] late at the motors.
//! * **ALMemory** ([`memory`]): the simulated sensors
//!   ([`crate::simulate::sensors`]: foot pressure, inertial unit, encoders,
//!   with their lag and noise), the commands, the motors' temperatures and
//!   the battery ([`SimOptions::condition`]), ALFsr's keys, and whatever the
//!   script inserts.
//! * **ALAutonomousLife**, **ALTextToSpeech** (recorded), **ALBattery**
//!   ([`services`]); any other service or method is an error the script
//!   sees as NAOqi's `RuntimeError`, and the report lists it.
//!
//! **Time.** The script's clock (`time.sleep`, `time.time`,
//! `time.monotonic`, `time.perf_counter`) is the simulation's: it stands
//! still while the script computes and calls, and moves only when the
//! script waits (a sleep, a blocking ALMotion call, `wait`), so the outcome
//! does not depend on how fast the machine is. Time 0 is the script's
//! start, after the settle; the machine runs one control period at a time
//! once the clock has passed the period's end. A script that polls without
//! waiting (`while motion.isRunning(id): pass`) would stop the clock: after
//! [`FREE_CALLS`] calls without time passing, each further call takes
//! [`POLL_CALL_S`], as a NAOqi call takes about that on the robot.

pub(crate) mod almotion;
mod memory;
pub(crate) mod motion;
pub mod server;
mod services;

use serde::Serialize;

use super::machine::{Machine, Start};
use super::motion::Playback;
use super::sensors::Sensors;
use super::{PlacedChair, SimError, SimOptions, SimReport, setup};
use crate::robot::Robot;
use crate::timeline::Timeline;
use motion::{Drive, Motion, TIME_EPS_S};

pub use server::{RunError, ScriptEnd, ScriptOutcome, ScriptRun, ScriptSpec, run_script};

/// Calls a script may make without its clock moving ...
pub const FREE_CALLS: u32 = 100;
/// ... after which each call takes this long, s.
pub const POLL_CALL_S: f64 = 0.001;

/// Why the simulation stopped the script.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Stop {
    /// Half a second after a fall (the simulation's end).
    Fell(f64),
    /// The simulated-time limit.
    TimeLimit(f64),
    /// The physics diverged.
    Sim(String),
    /// The wall-clock timeout.
    Timeout,
}

/// A call the script made, with how often.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct CallCount {
    /// `ALMotion.setAngles`, or `ALFoo` for a service.
    pub call: String,
    /// When the script first made it, s.
    pub first_s: f64,
    pub count: usize,
}

/// Counts `call` in `list`, at time `t`.
fn count(list: &mut Vec<CallCount>, call: &str, t: f64) {
    match list.iter_mut().find(|u| u.call == call) {
        Some(u) => u.count += 1,
        None => list.push(CallCount { call: call.to_string(), first_s: t, count: 1 }),
    }
}

/// A sentence the script said (ALTextToSpeech).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Said {
    pub time_s: f64,
    pub text: String,
}

/// The script's first command that moves a joint.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FirstMotion {
    /// When ALMotion received it, s of the script's clock.
    pub time_s: f64,
    /// `ALMotion.angleInterpolationBezier` ...
    pub call: String,
}

/// The robot behind the services, in simulated time.
pub(crate) struct SimulatedNao<'a> {
    machine: Machine<'a>,
    sensors: Sensors,
    pub(crate) motion: Motion,
    robot: &'a Robot,
    /// The script's clock, s (0: the script starts).
    now_s: f64,
    /// Simulated-time limit, s.
    limit_s: f64,
    /// Wall-clock deadline.
    pub(crate) deadline: Option<std::time::Instant>,
    /// Per simulated joint: the robot joint whose command drives it.
    drives_from: Vec<usize>,
    max_speeds: Vec<f64>,
    efforts: Vec<f64>,
    /// Stiffness last applied to each simulated joint's motor.
    applied: Vec<f64>,
    chair: Option<PlacedChair>,
    lift: f64,
    tilt: f64,
    warnings: Vec<String>,
    /// Calls since the clock last moved.
    idle_calls: u32,
    /// Every NAOqi call (and sleep) answered.
    pub calls: u64,
    /// The calls, by service and method, in the order first made.
    pub(crate) call_counts: Vec<CallCount>,
    pub(crate) services: services::State,
    pub(crate) unsupported: Vec<CallCount>,
    pub(crate) said: Vec<Said>,
    pub(crate) first_motion: Option<FirstMotion>,
}

impl<'a> SimulatedNao<'a> {
    /// NAO seated (or standing) as `start` begins, settled; the script's
    /// clock at 0. `start` gives only the pose and the chair's placement
    /// (as for `stsc simulate FILE`); the script decides every motion.
    pub(crate) fn new(
        robot: &'a Robot,
        start: &Timeline,
        options: &'a SimOptions,
        limit_s: f64,
    ) -> Result<SimulatedNao<'a>, SimError> {
        let s = setup(robot, start, options)?;
        let begin = Start { actual_pose: &s.pose_start, chair: s.chair, duration_s: f64::INFINITY };
        let mut machine = Machine::new(robot, options, begin, s.placement)?;
        let playback = Playback::new(robot, &machine.model, &s.curves, &s.pose0, options);
        let hold = playback.at(0.0);
        machine.reset_references(&hold);
        let start_rad: Vec<f64> = (0..robot.joints.len()).map(|j| s.pose_start.value(j)).collect();
        let mut commands = start_rad.clone();
        for (k, sj) in machine.model.joints.iter().enumerate() {
            commands[sj.joint] = hold[k];
        }
        let sensors = Sensors::new(&machine, options.sensors, &start_rad);
        let drives_from = machine.model.joints.iter().map(|sj| sj.follows.unwrap_or(sj.joint)).collect();
        let efforts = machine.model.joints.iter().map(|sj| robot.joints[sj.joint].effort_n_m).collect();
        let max_speeds = machine.max_speeds();
        let applied = vec![options.stiffness; machine.model.joints.len()];
        let mut nao = SimulatedNao {
            motion: Motion::new(robot, &commands, options.stiffness, options.latency_s),
            sensors,
            robot,
            now_s: 0.0,
            limit_s,
            deadline: None,
            drives_from,
            max_speeds,
            efforts,
            applied,
            chair: s.chair,
            lift: s.lift,
            tilt: s.tilt,
            warnings: s.warnings,
            idle_calls: 0,
            calls: 0,
            call_counts: Vec::new(),
            services: services::State::new(robot),
            unsupported: Vec::new(),
            said: Vec::new(),
            first_motion: None,
            machine,
        };
        // Settle: the start pose held.
        while nao.machine.time_s() < -TIME_EPS_S {
            nao.step().map_err(|e| match e {
                Stop::Sim(_) => SimError::Unstable { time_s: nao.machine.time_s() },
                _ => SimError::Options("the robot fell while settling".into()),
            })?;
        }
        Ok(nao)
    }

    /// The script's clock, s.
    pub(crate) fn now(&self) -> f64 {
        self.now_s
    }

    /// One control period of the machine, its commands from ALMotion's
    /// state [`SimOptions::latency_s`] before.
    fn step(&mut self) -> Result<(), Stop> {
        let t0 = self.machine.time_s();
        let t1 = t0 + self.machine.period_s;
        let lag = self.machine.options.latency_s;
        let n = self.drives_from.len();
        let (mut from, mut to, mut speed) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in 0..n {
            let j = self.drives_from[k];
            let stiffness = self.motion.stiffness(j, t0 - lag);
            if stiffness != self.applied[k] {
                self.machine.set_torque_cap(k, self.efforts[k] * stiffness);
                self.applied[k] = stiffness;
            }
            match self.motion.drive(j, t0 - lag) {
                Drive::Approach { target, fraction } => {
                    (from[k], to[k], speed[k]) = (target, target, self.max_speeds[k] * fraction);
                }
                Drive::Track(v) => (from[k], to[k], speed[k]) = (v, self.motion.value(j, t1 - lag), self.max_speeds[k]),
            }
        }
        self.machine.period(&from, &to, &speed).map_err(|e| Stop::Sim(e.to_string()))?;
        self.sensors.record(&self.machine);
        Ok(())
    }

    /// Moves the script's clock to `t`, running every control period that
    /// ends by then.
    pub(crate) fn advance_to(&mut self, t: f64) -> Result<(), Stop> {
        let target = t.min(self.limit_s);
        while self.machine.time_s() + self.machine.period_s <= target + TIME_EPS_S {
            if self.deadline.is_some_and(|d| std::time::Instant::now() >= d) {
                return Err(Stop::Timeout);
            }
            self.step()?;
            if self.machine.finished() {
                self.now_s = self.now_s.max(self.machine.end_s);
                let fall = self.machine.fall.map_or(self.machine.end_s, |f| f.time_s);
                return Err(Stop::Fell(fall));
            }
        }
        if target > self.now_s {
            self.now_s = target;
            self.idle_calls = 0;
        }
        if t >= self.limit_s {
            return Err(Stop::TimeLimit(self.limit_s));
        }
        Ok(())
    }

    /// Counts a call; past [`FREE_CALLS`] without the clock moving, the call
    /// takes [`POLL_CALL_S`].
    pub(crate) fn count_call(&mut self) -> Result<(), Stop> {
        self.calls += 1;
        self.idle_calls += 1;
        if self.idle_calls > FREE_CALLS {
            let t = self.now_s + POLL_CALL_S;
            self.advance_to(t)?;
            // Still polling: keep charging.
            self.idle_calls = FREE_CALLS;
        }
        Ok(())
    }

    /// After the script: ALMotion finishes its tasks and the last commands
    /// hold for [`SimOptions::hold_s`], or until NAO is at rest; then the
    /// report. `stopped`: the simulation already ended (a fall).
    pub(crate) fn finish(mut self, stopped: bool) -> SimReport {
        if !stopped {
            let quiet = self.motion.quiet_from().map_or(self.now_s, |t| t.max(self.now_s));
            self.machine.duration = quiet;
            let end = quiet + self.machine.options.hold_s;
            while self.machine.time_s() < end - TIME_EPS_S && !self.machine.finished() {
                if self.step().is_err() {
                    break;
                }
            }
        } else {
            self.machine.duration = self.now_s;
        }
        let mut warnings = std::mem::take(&mut self.warnings);
        warnings.extend(self.services.warnings.iter().cloned());
        self.machine.report(self.chair, self.lift, self.tilt, warnings)
    }

    /// The robot's joints.
    pub(crate) fn robot(&self) -> &'a Robot {
        self.robot
    }

    /// The latest sensor reading, as ALMemory gives it.
    pub(crate) fn reading(&self) -> Option<super::sensors::Snapshot> {
        self.sensors.read()
    }

    /// The robot's condition (temperatures, battery).
    pub(crate) fn condition(&self) -> &super::RobotCondition {
        &self.machine.options.condition
    }

    /// Notes a call the simulated NAO does not have.
    pub(crate) fn note_unsupported(&mut self, call: &str) {
        count(&mut self.unsupported, call, self.now_s);
    }

    /// Notes a call the script made.
    pub(crate) fn note_call(&mut self, call: &str) {
        count(&mut self.call_counts, call, self.now_s);
    }
}
