//! The runtime controller's loop: one [`Runtime::step`] per ALMotion cycle,
//! a sensor reading in, every driven joint's target out (module docs of
//! [`super`]). The generated Python (templates/python/controller.py.j2)
//! is this file translated line for line; keep the two in step.

use super::{AbortKind, Controller, Event, Exit, table_at};
use crate::timeline::Curve;

/// What the loop reads each cycle (ALMemory).
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// The eight foot pressure sensors, kg: left front-left, front-right,
    /// rear-left, rear-right, then the right foot's.
    pub fsr_kg: [f64; 8],
    /// The inertial unit's torso pitch (`AngleY`), rad, positive forward.
    pub torso_pitch_rad: f64,
    /// The gyro's pitch rate (`GyroscopeY`), rad/s.
    pub gyro_pitch_rad_s: f64,
    /// Measured angle of every driven joint, in the plan's order, rad.
    pub joints_rad: Vec<f64>,
}

/// What the preflight reads before anything moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// Temperature status of each of [`super::Preflight::motor_joints`].
    pub motor_status: Vec<u8>,
    /// Temperature of each, deg C (for the message).
    pub motor_temperature_c: Vec<f64>,
    /// Battery charge, 0..1.
    pub battery: f64,
}

/// What the controller saw and did in one cycle (for traces, plots and
/// the tests that hold the generated Python to this code).
#[derive(Debug, Clone, PartialEq)]
pub struct CycleLog {
    /// What it read, and every joint's target it sent.
    pub reading: Reading,
    pub command: Vec<f64>,
    pub time_s: f64,
    pub plan_s: f64,
    pub torso_pitch_rad: f64,
    pub expected_pitch_rad: f64,
    pub gyro_rad_s: f64,
    pub cop_x_m: f64,
    pub feet_kg: f64,
    pub seat_estimate_m: f64,
    pub hip_balance_rad: f64,
    pub ankle_balance_rad: f64,
    pub rate: f64,
}

/// One driven joint: its name and the plan's curve.
#[derive(Debug, Clone)]
pub struct DrivenJoint<'a> {
    pub name: &'a str,
    pub curve: &'a Curve,
}

#[derive(Debug, Clone, PartialEq)]
enum Mode {
    Play,
    Wait { gate: usize, since: f64, held: f64 },
    Abort { kind: AbortKind, to_s: f64, message: String },
    Settle { since: f64, calm: f64 },
    Done,
}

/// Per driven joint, what the controller does with it.
#[derive(Debug, Clone)]
struct Slot<'a> {
    curve: &'a Curve,
    lower: f64,
    upper: f64,
    /// Where the joint started less the plan's start, rad, fading linearly
    /// to nothing by the joint's first key after t = 0 (as ALMotion moves a
    /// joint from wherever it is to its first key).
    offset: f64,
    fade_s: f64,
    seat: Option<&'a [f64]>,
    hip: bool,
    ankle: bool,
    pace: bool,
}

/// The weight of the old value in the gyro's low-pass filter.
const GYRO_FILTER: f64 = 0.6;

/// The controller of one run.
#[derive(Debug, Clone)]
pub struct Runtime<'a> {
    ctl: &'a Controller,
    slots: Vec<Slot<'a>>,
    names: Vec<String>,
    /// Time since the start of the last step, s.
    t: f64,
    /// The plan's clock, s.
    tau: f64,
    mode: Mode,
    /// Gates passed.
    passed: usize,
    /// The seat estimate: how much lower than planned, m.
    seat_m: f64,
    hip_balance_rad: f64,
    ankle_balance_rad: f64,
    /// The hips' lean at a gate whose CoP stays behind (negative: flexed),
    /// rad, and the plan time it fades from to the plan's end (the gate's).
    lean_rad: f64,
    lean_from_s: f64,
    gyro_f: f64,
    /// Filtered tracking error (commanded less measured) per joint, rad.
    error_f: Vec<f64>,
    /// The last command, per joint, rad.
    last_command: Vec<f64>,
    back_since: Option<f64>,
    exit: Option<Exit>,
    pub events: Vec<Event>,
    /// One entry per [`Runtime::step`].
    pub log: Vec<CycleLog>,
}

impl<'a> Runtime<'a> {
    /// The controller for `joints` (the plan's curves) starting at time
    /// `t0_s` from the measured angles `start_rad`; its first
    /// [`Runtime::step`] is one cycle later.
    pub fn new(ctl: &'a Controller, joints: &[DrivenJoint<'a>], start_rad: &[f64], t0_s: f64) -> Runtime<'a> {
        let slots: Vec<Slot> = joints
            .iter()
            .zip(start_rad)
            .map(|(j, &start)| {
                let limits = ctl.limits.iter().find(|l| l.joint == j.name);
                Slot {
                    curve: j.curve,
                    lower: limits.map_or(f64::NEG_INFINITY, |l| l.lower_rad),
                    upper: limits.map_or(f64::INFINITY, |l| l.upper_rad),
                    offset: start - j.curve.evaluate(0.0),
                    fade_s: j.curve.keys.iter().map(|k| k.time_s).find(|t| *t > 1e-6).unwrap_or(0.5),
                    seat: ctl.seat.rad_per_m.iter().find(|t| t.joint == j.name).map(|t| t.values.as_slice()),
                    hip: j.name == "LHipPitch" || j.name == "RHipPitch",
                    ankle: j.name == "LAnklePitch" || j.name == "RAnklePitch",
                    pace: ctl.pace.joints.iter().any(|n| n == j.name),
                }
            })
            .collect();
        let n = slots.len();
        Runtime {
            ctl,
            slots,
            names: joints.iter().map(|j| j.name.to_string()).collect(),
            t: t0_s,
            tau: 0.0,
            mode: Mode::Play,
            passed: 0,
            seat_m: 0.0,
            hip_balance_rad: 0.0,
            ankle_balance_rad: 0.0,
            lean_rad: 0.0,
            lean_from_s: 0.0,
            gyro_f: 0.0,
            error_f: vec![0.0; n],
            last_command: start_rad.to_vec(),
            back_since: None,
            exit: None,
            events: Vec::new(),
            log: Vec::new(),
        }
    }

    /// The preflight: `Err` with the script's refusal when a motor is hot
    /// or the battery low.
    pub fn preflight(&mut self, condition: &Condition) -> Result<(), Exit> {
        let p = &self.ctl.preflight;
        for (k, name) in p.motor_joints.iter().enumerate() {
            let status = condition.motor_status.get(k).copied().unwrap_or(0);
            if status >= p.refuse_status {
                let temperature = condition.motor_temperature_c.get(k).copied().unwrap_or(f64::NAN);
                return Err(self.refuse(format!(
                    "preflight: the {name} motor is {} ({:.0} C, status {status}); let it cool down before the rise",
                    status_word(status),
                    temperature
                )));
            }
        }
        if condition.battery < p.min_battery {
            return Err(self.refuse(format!(
                "preflight: the battery is at {:.0} %; the rise needs at least {:.0} %: charge NAO first",
                condition.battery * 100.0,
                p.min_battery * 100.0
            )));
        }
        Ok(())
    }

    /// The preflight of the start pose: `Err` with the script's refusal
    /// when a driven joint but the hands is further from the plan's start
    /// than [`super::Preflight::max_start_error_rad`] (`measured_rad` in the
    /// plan's order).
    pub fn preflight_angles(&mut self, measured_rad: &[f64]) -> Result<(), Exit> {
        let Some(tolerance) = self.ctl.preflight.max_start_error_rad else { return Ok(()) };
        let mut worst: Option<(&str, f64, f64)> = None;
        for ((s, name), &angle) in self.slots.iter().zip(&self.names).zip(measured_rad) {
            if name == "LHand" || name == "RHand" {
                continue;
            }
            let start = s.curve.keys.first().map_or(0.0, |k| k.value);
            let off = (angle - start).abs();
            if off > tolerance && worst.is_none_or(|w| off > (w.1 - w.2).abs()) {
                worst = Some((name, angle, start));
            }
        }
        match worst {
            None => Ok(()),
            Some((name, angle, start)) => {
                let message = format!(
                    "preflight: {name} is at {:.1} deg, the motion starts at {:.1} deg (tolerance {:.1} deg)",
                    angle.to_degrees(),
                    start.to_degrees(),
                    tolerance.to_degrees()
                );
                Err(self.refuse(message))
            }
        }
    }

    fn refuse(&mut self, message: String) -> Exit {
        self.events.push(Event { time_s: 0.0, plan_s: 0.0, kind: "refused".into(), detail: message.clone() });
        let exit = Exit { status: 4, message };
        self.exit = Some(exit.clone());
        self.mode = Mode::Done;
        exit
    }

    /// The plan's clock, s.
    pub fn plan_s(&self) -> f64 {
        self.tau
    }

    /// How the run ended, once it has.
    pub fn exit(&self) -> Option<&Exit> {
        self.exit.as_ref()
    }

    /// The seat estimate, m lower than planned.
    pub fn seat_estimate_m(&self) -> f64 {
        self.seat_m
    }

    /// One cycle at `t` s since the start: every driven joint's target.
    pub fn step(&mut self, t: f64, r: &Reading) -> Vec<f64> {
        let ctl = self.ctl;
        let dt = t - self.t;
        self.t = t;
        self.gyro_f = GYRO_FILTER * self.gyro_f + (1.0 - GYRO_FILTER) * r.gyro_pitch_rad_s;
        let (cop, load) = self.cop(r);
        let pitch_error = r.torso_pitch_rad - ctl.expected.at(self.tau);
        let filter = ctl.pace.filter;
        for (k, e) in self.error_f.iter_mut().enumerate() {
            let now = self.last_command[k] - r.joints_rad.get(k).copied().unwrap_or(self.last_command[k]);
            *e = filter * *e + (1.0 - filter) * now;
        }
        let seated = !self.off_seat();
        match self.mode.clone() {
            Mode::Play => {
                if seated {
                    self.adapt_seat(pitch_error, load, dt);
                } else if let Some(message) = self.leaning_back(pitch_error, t) {
                    self.start_abort(AbortKind::Crouch, message);
                }
                if matches!(self.mode, Mode::Play) {
                    let next = self.tau + dt * self.rate();
                    match ctl.gates.get(self.passed).filter(|g| g.at_s <= next) {
                        Some(g) => {
                            self.tau = g.at_s.max(self.tau);
                            let detail = format!(
                                "`{}`: torso {:+.1} deg from the plan, gyro {:.2} rad/s, CoP {:.0} mm, feet {:.2} kg",
                                g.name,
                                pitch_error.to_degrees(),
                                self.gyro_f,
                                cop * 1000.0,
                                load
                            );
                            self.event("gate-reached", detail);
                            self.mode = Mode::Wait { gate: self.passed, since: t, held: 0.0 };
                        }
                        None if next >= ctl.end_s => {
                            self.tau = ctl.end_s;
                            self.event("plan-ended", String::new());
                            self.mode = Mode::Settle { since: t, calm: 0.0 };
                        }
                        None => self.tau = next,
                    }
                }
            }
            Mode::Wait { gate, since, held } => {
                let g = &ctl.gates[gate];
                if seated {
                    self.adapt_seat(pitch_error, load, dt);
                }
                let failed = gate_failure(g, pitch_error, self.gyro_f, cop, load);
                if on_the_heels(g, cop, load) {
                    self.lean_rad = (self.lean_rad - g.lean_rad_s * dt).max(-g.max_lean_rad);
                    self.lean_from_s = g.at_s;
                }
                let held = if failed.is_none() { held + dt } else { 0.0 };
                if held >= g.hold_s - 1e-9 {
                    self.passed += 1;
                    self.event("gate-passed", format!("`{}` after {:.2} s", g.name, t - since));
                    self.mode = Mode::Play;
                } else if t - since > g.max_wait_s + 1e-9 {
                    let why = failed.unwrap_or_else(|| "its condition did not hold long enough".into());
                    let message = format!("the `{}` gate waited {:.1} s: {why}", g.name, g.max_wait_s);
                    self.start_abort(g.on_timeout, message);
                } else {
                    self.mode = Mode::Wait { gate, since, held };
                }
            }
            Mode::Abort { kind, to_s, message } => {
                self.tau = (self.tau - dt * ctl.abort.reverse_rate).max(to_s);
                if self.tau <= to_s {
                    let what = match kind {
                        AbortKind::SitBack => "sat back down",
                        AbortKind::Crouch => "lowered into the seat-off crouch",
                    };
                    self.finish(3, format!("{what}: {message}"));
                }
            }
            Mode::Settle { since, calm } => {
                let calm = if self.gyro_f.abs() <= ctl.settle_gyro_rad_s { calm + dt } else { 0.0 };
                if calm >= ctl.settle_calm_s - 1e-9 || t - since >= ctl.settle_max_s - 1e-9 {
                    self.event("settled", format!("after {:.2} s", t - since));
                    self.finish(0, String::new());
                } else {
                    self.mode = Mode::Settle { since, calm };
                }
            }
            Mode::Done => {}
        }
        if !seated || matches!(self.mode, Mode::Settle { .. }) {
            self.balance(pitch_error, cop, load);
        }
        let command = self.command();
        self.last_command.clone_from(&command);
        self.log.push(CycleLog {
            reading: r.clone(),
            command: command.clone(),
            time_s: t,
            plan_s: self.tau,
            torso_pitch_rad: r.torso_pitch_rad,
            expected_pitch_rad: ctl.expected.at(self.tau),
            gyro_rad_s: self.gyro_f,
            cop_x_m: cop,
            feet_kg: load,
            seat_estimate_m: self.seat_m,
            hip_balance_rad: self.hip_balance_rad,
            ankle_balance_rad: self.ankle_balance_rad,
            rate: self.rate(),
        });
        command
    }

    /// Whether the seat-off gate has been passed.
    fn off_seat(&self) -> bool {
        self.ctl.seat_off_gate.is_some_and(|k| self.passed > k)
    }

    fn event(&mut self, kind: &'static str, detail: String) {
        self.events.push(Event { time_s: self.t, plan_s: self.tau, kind: kind.into(), detail });
    }

    fn finish(&mut self, status: u8, message: String) {
        self.exit = Some(Exit { status, message });
        self.mode = Mode::Done;
    }

    fn start_abort(&mut self, kind: AbortKind, message: String) {
        let to_s = match kind {
            AbortKind::SitBack => 0.0,
            AbortKind::Crouch => self.ctl.seat_off_gate.map_or(0.0, |k| self.ctl.gates[k].at_s),
        };
        self.event("abort", format!("{}: {message}", kind.name()));
        self.mode = Mode::Abort { kind, to_s: to_s.min(self.tau), message };
    }

    /// The foot sensors' CoP x in front of the ankles, m, and their load, kg.
    fn cop(&self, r: &Reading) -> (f64, f64) {
        let mut load = 0.0;
        let mut moment = 0.0;
        for (w, x) in r.fsr_kg.iter().zip(&self.ctl.fsr_x_m) {
            let w = w.max(0.0);
            load += w;
            moment += w * x;
        }
        if load > 0.0 { (moment / load, load) } else { (0.0, 0.0) }
    }

    fn adapt_seat(&mut self, pitch_error: f64, load: f64, dt: f64) {
        let s = &self.ctl.seat;
        if load < s.min_feet_kg {
            return;
        }
        let back = -pitch_error;
        let drive = if back > s.deadband_rad {
            back - s.deadband_rad
        } else if back < -s.deadband_rad {
            back + s.deadband_rad
        } else {
            0.0
        };
        self.seat_m = (self.seat_m + s.gain_m_per_rad_s * drive * dt).clamp(0.0, s.max_m);
    }

    /// After seat-off: `Some(why)` once the torso has leaned back beyond the
    /// abort window long enough.
    fn leaning_back(&mut self, pitch_error: f64, t: f64) -> Option<String> {
        let a = &self.ctl.abort;
        if pitch_error < -a.pitch_back_rad {
            let since = *self.back_since.get_or_insert(t);
            if t - since >= a.hold_s - 1e-9 {
                return Some(format!(
                    "the torso leaned {:.1} deg further back than the plan (the limit is {:.1} deg)",
                    -pitch_error.to_degrees(),
                    a.pitch_back_rad.to_degrees()
                ));
            }
        } else {
            self.back_since = None;
        }
        None
    }

    /// The clock's rate: 1, less while a watched joint lags.
    fn rate(&self) -> f64 {
        let p = &self.ctl.pace;
        let lag =
            self.slots.iter().zip(&self.error_f).filter(|(s, _)| s.pace).map(|(_, e)| e.abs()).fold(0.0, f64::max);
        if lag <= p.lag_rad {
            1.0
        } else {
            (1.0 - (lag - p.lag_rad) / p.slow_over_rad * (1.0 - p.min_rate)).max(p.min_rate)
        }
    }

    fn balance(&mut self, pitch_error: f64, cop: f64, load: f64) {
        let b = &self.ctl.balance;
        let hip = (b.hip_per_pitch * pitch_error).clamp(-b.max_rad, b.max_rad);
        let ankle = if load > 0.0 && cop < b.cop_rear_m {
            (-b.ankle_per_cop_m * (b.cop_rear_m - cop)).clamp(-b.max_rad, b.max_rad)
        } else {
            0.0
        };
        self.hip_balance_rad += (hip - self.hip_balance_rad).clamp(-b.max_step_rad, b.max_step_rad);
        self.ankle_balance_rad += (ankle - self.ankle_balance_rad).clamp(-b.max_step_rad, b.max_step_rad);
    }

    /// How much of the gate's lean is left at plan time `tau`: all of it up
    /// to the gate, none at the plan's end.
    fn lean_left(&self, tau: f64) -> f64 {
        let (from, to) = (self.lean_from_s, self.ctl.end_s);
        if tau <= from || to <= from { 1.0 } else { ((to - tau) / (to - from)).clamp(0.0, 1.0) }
    }

    /// Every joint's command.
    fn command(&self) -> Vec<f64> {
        let tau = self.tau;
        let seat = self.ctl.seat.every_s;
        self.slots
            .iter()
            .map(|s| {
                let mut q = s.curve.evaluate(tau);
                let left = if tau <= 0.0 { 1.0 } else { (1.0 - tau / s.fade_s).max(0.0) };
                q += s.offset * left;
                if let Some(table) = s.seat {
                    q += self.seat_m * table_at(table, seat, tau);
                }
                if s.hip {
                    q += self.hip_balance_rad + self.lean_rad * self.lean_left(tau);
                }
                if s.ankle {
                    q += self.ankle_balance_rad;
                }
                q.clamp(s.lower, s.upper)
            })
            .collect()
    }
}

/// Why a gate's condition fails now, or `None` when it holds.
fn gate_failure(g: &super::Gate, pitch_error: f64, gyro: f64, cop: f64, load: f64) -> Option<String> {
    let [lo, hi] = g.pitch_error_rad;
    if pitch_error < lo || pitch_error > hi {
        let side = if pitch_error < lo { "back" } else { "forward" };
        return Some(format!(
            "the torso leans {:.1} deg {side} of the plan (allowed {:.1} .. {:.1} deg)",
            pitch_error.abs().to_degrees(),
            lo.to_degrees(),
            hi.to_degrees()
        ));
    }
    if gyro.abs() > g.max_gyro_rad_s {
        return Some(format!("the gyro reads {:.2} rad/s (calm is under {:.2})", gyro.abs(), g.max_gyro_rad_s));
    }
    if let Some(min) = g.min_cop_x_m {
        if load < g.min_feet_kg {
            return Some(format!("the feet carry {load:.2} kg (at least {:.2} kg)", g.min_feet_kg));
        }
        if on_the_heels(g, cop, load) {
            return Some(format!(
                "the CoP is {:.0} mm from the ankles, behind the {:.0} mm the rise needs (the heels)",
                cop * 1000.0,
                min * 1000.0
            ));
        }
    }
    None
}

/// Whether the feet carry the gate's load with its CoP behind the gate's
/// minimum (the CoM at the heels).
fn on_the_heels(g: &super::Gate, cop: f64, load: f64) -> bool {
    g.min_cop_x_m.is_some_and(|min| load >= g.min_feet_kg && cop < min)
}

/// NAOqi's word for a motor temperature status.
pub fn status_word(status: u8) -> &'static str {
    match status {
        0 => "normal",
        1 => "hot",
        2 => "very hot",
        _ => "critically hot",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::CompileRequest;
    use crate::robot::Robot;

    /// The seat-off gate with the feet loaded on their rear sensors only
    /// (the CoM at the heels): the hips lean forward while it waits, at
    /// most [`super::super::Gate::max_lean_rad`]; with the CoP in front of
    /// them nothing leans.
    #[test]
    fn a_gate_with_the_cop_at_the_heels_leans_the_hips_forward_while_it_waits() {
        // A 10 cm box. Its plan holds the hips 0.01 rad from their limit at
        // seat-off (most plans do), so the lean is mostly that.
        let mut request = CompileRequest::new(Robot::nao_v5(), 0.10);
        request.chair = crate::chair::Chair::new(crate::chair::ChairStyle::Box, 0.10);
        let compiled = crate::search::compile(&request).unwrap();
        let ctl = compiled.controller.as_ref().expect("a stand-up plan has a controller");
        let gate = &ctl.gates[0];
        assert!(gate.lean_rad_s > 0.0 && gate.max_lean_rad > 0.0);
        let joints: Vec<DrivenJoint> = compiled
            .timeline
            .curves
            .iter()
            .filter(|c| !c.muted)
            .map(|c| DrivenJoint { name: &c.joint, curve: c })
            .collect();
        let hip = joints.iter().position(|j| j.name == "LHipPitch").unwrap();
        let start: Vec<f64> = joints.iter().map(|j| j.curve.evaluate(0.0)).collect();
        // Readings that pass everything but, with `rear_only`, the CoP.
        let run = |rear_only: bool| -> (f64, Option<Exit>) {
            let mut rt = Runtime::new(ctl, &joints, &start, 0.0);
            let mut command = start.clone();
            let mut lean = 0.0_f64;
            let mut t = 0.0;
            while t < 20.0 && rt.exit().is_none() {
                t += ctl.cycle_s;
                let fsr = if rear_only { [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0] } else { [0.5; 8] };
                let reading = Reading {
                    fsr_kg: fsr,
                    torso_pitch_rad: ctl.expected.at(rt.tau),
                    gyro_pitch_rad_s: 0.0,
                    joints_rad: command.clone(),
                };
                command = rt.step(t, &reading);
                if matches!(rt.mode, Mode::Wait { .. }) {
                    lean = lean.min(command[hip] - joints[hip].curve.evaluate(rt.tau));
                }
            }
            (lean, rt.exit().cloned())
        };
        // The gate's lean, or as far as the hip's limit lets it.
        let plan = joints[hip].curve.evaluate(gate.at_s);
        let lower = ctl.limits.iter().find(|l| l.joint == "LHipPitch").unwrap().lower_rad;
        let most = (plan - gate.max_lean_rad).max(lower) - plan;
        assert!(most < -0.005, "the plan leaves the hip room to lean: {most} rad");
        let (lean, exit) = run(true);
        assert!((lean - most).abs() < 1e-9, "the hips lean forward {lean} rad, expected {most} rad");
        let exit = exit.expect("the gate times out");
        assert_eq!(exit.status, 3, "{}", exit.message);
        assert!(exit.message.contains("the CoP is"), "{}", exit.message);
        let (lean, _) = run(false);
        assert!(lean.abs() < 1e-9, "a CoP in front of the heels leans nothing: {lean} rad");
    }
}
