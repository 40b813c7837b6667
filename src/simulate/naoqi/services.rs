//! The services of the simulated NAO and what each call answers.
//!
//! ALMotion ([`super::almotion`]) and ALMemory ([`super::memory`]) do the
//! work; here are the rest and what every service has:
//!
//! * **every service**: `isRunning(id)`, `wait(id, timeout_ms)` (0: no
//!   timeout; whether the task ended), `stop(id)`, `ping()`,
//!   `getMethodList()`;
//! * **ALAutonomousLife**: `getState`, `setState` (`solitary`,
//!   `interactive`, `safeguard`, `disabled`), `getAutonomousAbilityEnabled`,
//!   `setAutonomousAbilityEnabled` (`AutonomousBlinking`,
//!   `BackgroundMovement`, `BasicAwareness`, `ListeningMovement`,
//!   `SpeakingMovement`). They move nothing here;
//! * **ALTextToSpeech**: `say` (recorded; it takes no time), `setLanguage`,
//!   `getLanguage`, `setVolume`, `getVolume`;
//! * **ALBattery**: `getBatteryCharge` (percent).
//!
//! The simulated NAO starts as Autonomous Life leaves a woken NAO:
//! state `solitary`, every ability on, ALMotion's breathing on and its idle
//! posture off, the fall manager on. None of these moves the simulated
//! robot, but a motion started while breathing, idle posture or background
//! movement is on would be disturbed by them on NAO: the report warns.

use std::collections::BTreeMap;

use serde_json::{Value, json};

use super::SimulatedNao;
use super::almotion::{arg, boolean, number, task_id, text};
use super::motion::TaskId;
use crate::robot::Robot;

/// What a call cannot do.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Fault {
    /// Bad arguments, an unknown key: the script gets NAOqi's exception.
    Error(String),
    /// A service or method the simulated NAO does not have (`ALFoo.bar`).
    Unsupported(String),
}

/// What a call answers.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Reply {
    /// A value at once.
    Value(Value),
    /// A task that runs until `until`: a blocking call returns then, a
    /// posted one at once with the task's id.
    Task { id: TaskId, until: f64 },
    /// A non-blocking command that makes a task (`setAngles`): `value` at
    /// once, or the id when posted.
    Posted { id: TaskId, until: f64, value: Value },
    /// `wait`: block until the task stops or `until`; answer whether it
    /// stopped.
    Wait { id: TaskId, until: f64 },
}

/// The services the simulated NAO has.
pub(crate) const SERVICES: [&str; 5] = ["ALMotion", "ALMemory", "ALAutonomousLife", "ALTextToSpeech", "ALBattery"];

const COMMON: &[&str] = &["isRunning", "wait", "stop", "ping", "getMethodList"];
const LIFE: &[&str] = &["getState", "setState", "getAutonomousAbilityEnabled", "setAutonomousAbilityEnabled"];
const TTS: &[&str] = &["say", "setLanguage", "getLanguage", "setVolume", "getVolume"];
const BATTERY: &[&str] = &["getBatteryCharge"];
const ABILITIES: [&str; 5] =
    ["AutonomousBlinking", "BackgroundMovement", "BasicAwareness", "ListeningMovement", "SpeakingMovement"];
const STATES: [&str; 4] = ["solitary", "interactive", "safeguard", "disabled"];

/// A service's own methods, `None` for a service the NAO does not have.
pub(crate) fn methods(service: &str) -> Option<Vec<&'static str>> {
    let own: &[&str] = match service {
        "ALMotion" => super::almotion::METHODS,
        "ALMemory" => super::memory::METHODS,
        "ALAutonomousLife" => LIFE,
        "ALTextToSpeech" => TTS,
        "ALBattery" => BATTERY,
        _ => return None,
    };
    Some(own.iter().chain(COMMON).copied().collect())
}

/// The state of what is not physics.
pub(crate) struct State {
    breath: Vec<bool>,
    idle: Vec<bool>,
    pub fall_manager: bool,
    pub smart_stiffness: bool,
    life_state: String,
    abilities: BTreeMap<&'static str, bool>,
    language: String,
    volume: f64,
    /// What the script inserted into ALMemory.
    pub memory: BTreeMap<String, Value>,
    pub warnings: Vec<String>,
    warned: [bool; 3],
}

impl State {
    pub fn new(robot: &Robot) -> State {
        State {
            breath: vec![true; robot.joints.len()],
            idle: vec![false; robot.joints.len()],
            fall_manager: true,
            smart_stiffness: true,
            life_state: "solitary".into(),
            abilities: ABILITIES.iter().map(|a| (*a, true)).collect(),
            language: "English".into(),
            volume: 0.8,
            memory: BTreeMap::new(),
            warnings: Vec::new(),
            warned: [false; 3],
        }
    }

    /// Breathing (or idle posture) on any of `joints`.
    pub fn behaviour(&self, breath: bool, joints: &[usize]) -> bool {
        let flags = if breath { &self.breath } else { &self.idle };
        joints.iter().any(|&j| flags[j])
    }

    pub fn set_behaviour(&mut self, breath: bool, joints: &[usize], on: bool) {
        let flags = if breath { &mut self.breath } else { &mut self.idle };
        for &j in joints {
            flags[j] = on;
        }
    }

    /// Warns (once each) when a motion starts with breathing, idle posture
    /// or background movement on.
    pub fn check_quiet(&mut self, method: &str, t: f64) {
        let life_on = self.life_state != "disabled";
        let active = [
            (self.breath.iter().any(|b| *b), "ALMotion's breathing (`setBreathEnabled`)"),
            (self.idle.iter().any(|b| *b), "ALMotion's idle posture (`setIdlePostureEnabled`)"),
            (
                life_on && self.abilities.get("BackgroundMovement").copied().unwrap_or(false),
                "Autonomous Life's BackgroundMovement",
            ),
        ];
        for (k, (on, what)) in active.iter().enumerate() {
            if *on && !self.warned[k] {
                self.warned[k] = true;
                self.warnings.push(format!(
                    "the script's `{method}` at {t:.2} s started with {what} on; on NAO it moves the joints \
                     behind the motion's back (the simulation does not)"
                ));
            }
        }
    }
}

impl SimulatedNao<'_> {
    /// Answers `service.method(args)`.
    pub(crate) fn dispatch(&mut self, service: &str, name: &str, args: &[Value]) -> Result<Reply, Fault> {
        let Some(known) = methods(service) else {
            return Err(Fault::Unsupported(service.to_string()));
        };
        let t = self.now();
        let call = format!("{service}.{name}");
        let method = call.as_str();
        let bad = |what: String| Fault::Error(format!("{method}: {what}"));
        match name {
            "isRunning" => {
                let id = task_id(args, method)?;
                return Ok(Reply::Value(json!(self.motion.task(id).is_some_and(|k| k.running(t)))));
            }
            "wait" => {
                let id = task_id(args, method)?;
                let timeout_ms = match args.get(1) {
                    Some(v) => number(v, method, "the timeout")?,
                    None => 0.0,
                };
                if timeout_ms < 0.0 {
                    return Err(bad("the timeout must be 0 (none) or more milliseconds".into()));
                }
                let until = if timeout_ms > 0.0 { t + timeout_ms / 1000.0 } else { f64::INFINITY };
                if self.motion.task(id).is_none() {
                    return Err(bad(format!("there is no task {id}")));
                }
                return Ok(Reply::Wait { id, until });
            }
            "stop" => {
                let id = task_id(args, method)?;
                self.motion.kill(id, t);
                return Ok(Reply::Value(Value::Null));
            }
            "ping" => return Ok(Reply::Value(json!(true))),
            "getMethodList" => return Ok(Reply::Value(json!(known))),
            _ => {}
        }
        match service {
            "ALMotion" => self.almotion(name, args),
            "ALMemory" => self.almemory(name, args),
            "ALAutonomousLife" => self.life(name, args),
            "ALTextToSpeech" => match name {
                "say" => {
                    let sentence = text(arg(args, 0, method, "text")?, method, "the text")?.to_string();
                    self.said.push(super::Said { time_s: t, text: sentence });
                    Ok(Reply::Value(Value::Null))
                }
                "setLanguage" => {
                    self.services.language = text(arg(args, 0, method, "language")?, method, "the language")?.into();
                    Ok(Reply::Value(Value::Null))
                }
                "getLanguage" => Ok(Reply::Value(json!(self.services.language))),
                "setVolume" => {
                    let v = number(arg(args, 0, method, "volume")?, method, "the volume")?;
                    if !(0.0..=1.0).contains(&v) {
                        return Err(bad(format!("the volume must be 0 to 1, got {v}")));
                    }
                    self.services.volume = v;
                    Ok(Reply::Value(Value::Null))
                }
                "getVolume" => Ok(Reply::Value(json!(self.services.volume))),
                _ => Err(Fault::Unsupported(call.clone())),
            },
            "ALBattery" if name == "getBatteryCharge" => {
                Ok(Reply::Value(json!((self.condition().battery * 100.0).round() as i64)))
            }
            _ => Err(Fault::Unsupported(call.clone())),
        }
    }

    fn life(&mut self, name: &str, args: &[Value]) -> Result<Reply, Fault> {
        let call = format!("ALAutonomousLife.{name}");
        let method = call.as_str();
        let bad = |what: String| Fault::Error(format!("{method}: {what}"));
        let ability = |v: &Value| -> Result<&'static str, Fault> {
            let name = text(v, method, "the ability")?;
            ABILITIES.iter().find(|a| **a == name).copied().ok_or_else(|| {
                bad(format!("`{name}` is not an autonomous ability; expected one of {}", ABILITIES.join(", ")))
            })
        };
        match name {
            "getState" => Ok(Reply::Value(json!(self.services.life_state))),
            "setState" => {
                let state = text(arg(args, 0, method, "state")?, method, "the state")?;
                if !STATES.contains(&state) {
                    return Err(bad(format!("`{state}` is not a state; expected one of {}", STATES.join(", "))));
                }
                self.services.life_state = state.to_string();
                Ok(Reply::Value(Value::Null))
            }
            "getAutonomousAbilityEnabled" => {
                let a = ability(arg(args, 0, method, "ability")?)?;
                Ok(Reply::Value(json!(self.services.abilities[a])))
            }
            "setAutonomousAbilityEnabled" => {
                let a = ability(arg(args, 0, method, "ability")?)?;
                let on = boolean(arg(args, 1, method, "enabled")?, method, "enabled")?;
                self.services.abilities.insert(a, on);
                Ok(Reply::Value(Value::Null))
            }
            _ => Err(Fault::Unsupported(call.clone())),
        }
    }
}
