//! ALMotion's methods: the script's arguments, checked as NAOqi checks them,
//! turned into [`super::motion`]'s tasks.
//!
//! Joint names may be a joint (`"LKneePitch"`), a chain (`"Body"`,
//! `"Head"`, `"LArm"`, `"RArm"`, `"LLeg"`, `"RLeg"`, and for breathing and
//! idle posture `"Arms"`, `"Legs"`) or a list of either. `RHipYawPitch`
//! follows `LHipYawPitch` as on NAO (one motor): commands to it alone are
//! accepted and do nothing.

use serde_json::{Value, json};

use super::motion::{CurveCommand, TaskId};
use super::services::{Fault, Reply};
use super::{FirstMotion, SimulatedNao};
use crate::robot::Robot;
use crate::timeline::{Curve, Handle, Interpolation, Key};

/// NAOqi's chains, in NAOqi's body order.
const CHAINS: [(&str, &[&str]); 5] = [
    ("Head", &["HeadYaw", "HeadPitch"]),
    ("LArm", &["LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "LHand"]),
    ("LLeg", &["LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"]),
    ("RLeg", &["RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll"]),
    ("RArm", &["RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw", "RHand"]),
];

/// Names for every joint.
const BODY: [&str; 6] = ["Body", "Joints", "Actuators", "BodyJoints", "BodyActuators", "JointActuators"];

/// The ALMotion methods the simulated NAO has.
pub(crate) const METHODS: &[&str] = &[
    "angleInterpolation",
    "angleInterpolationBezier",
    "angleInterpolationWithSpeed",
    "setAngles",
    "changeAngles",
    "getAngles",
    "stiffnessInterpolation",
    "setStiffnesses",
    "getStiffnesses",
    "killTasksUsingResources",
    "killAll",
    "killTask",
    "areResourcesAvailable",
    "getBreathEnabled",
    "setBreathEnabled",
    "getIdlePostureEnabled",
    "setIdlePostureEnabled",
    "setFallManagerEnabled",
    "getFallManagerEnabled",
    "setSmartStiffnessEnabled",
    "getSmartStiffnessEnabled",
    "wakeUp",
    "robotIsWakeUp",
    "getBodyNames",
    "getJointNames",
    "getLimits",
];

/// The robot joints `name` stands for (a joint, a chain, `Body`), in NAOqi's
/// order; `wide` also takes `Arms` and `Legs`.
pub(crate) fn expand(robot: &Robot, name: &str, wide: bool) -> Option<Vec<usize>> {
    let chains: Vec<&str> = match name {
        n if BODY.contains(&n) => CHAINS.iter().map(|c| c.0).collect(),
        "Arms" if wide => vec!["LArm", "RArm"],
        "Legs" if wide => vec!["LLeg", "RLeg"],
        n if CHAINS.iter().any(|c| c.0 == n) => vec![n],
        n => return robot.joint_index(n).map(|j| vec![j]),
    };
    let mut joints: Vec<usize> = chains
        .iter()
        .flat_map(|c| CHAINS.iter().find(|x| x.0 == *c).map_or(&[][..], |x| x.1))
        .filter_map(|n| robot.joint_index(n))
        .collect();
    if BODY.contains(&name) {
        // Joints of the description outside NAOqi's chains, at the end.
        joints.extend(
            (0..robot.joints.len()).filter(|j| !CHAINS.iter().any(|c| c.1.contains(&robot.joints[*j].name.as_str()))),
        );
    }
    Some(joints)
}

/// An argument error: `Service.method: what` (`call` is `Service.method`).
pub(crate) fn bad(call: &str, what: impl std::fmt::Display) -> Fault {
    Fault::Error(format!("{call}: {what}"))
}

/// Argument `i` (0-based) of `args`.
pub(crate) fn arg<'v>(args: &'v [Value], i: usize, method: &str, what: &str) -> Result<&'v Value, Fault> {
    args.get(i).ok_or_else(|| bad(method, format!("argument {} ({what}) is missing", i + 1)))
}

pub(crate) fn number(v: &Value, method: &str, what: &str) -> Result<f64, Fault> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(bad(method, format!("{what} must be a finite number, got {}", short(v)))),
    }
}

pub(crate) fn boolean(v: &Value, method: &str, what: &str) -> Result<bool, Fault> {
    match v {
        Value::Bool(b) => Ok(*b),
        Value::Number(n) => Ok(n.as_f64().is_some_and(|x| x != 0.0)),
        _ => Err(bad(method, format!("{what} must be True or False, got {}", short(v)))),
    }
}

pub(crate) fn text<'v>(v: &'v Value, method: &str, what: &str) -> Result<&'v str, Fault> {
    v.as_str().ok_or_else(|| bad(method, format!("{what} must be a string, got {}", short(v))))
}

/// A value as the message shows it (at most 60 characters).
pub(crate) fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 { format!("{}...", s.chars().take(57).collect::<String>()) } else { s }
}

/// The joints a names argument stands for, each once.
fn joints(robot: &Robot, v: &Value, method: &str, wide: bool) -> Result<Vec<usize>, Fault> {
    let names: Vec<&str> = match v {
        Value::String(s) => vec![s.as_str()],
        Value::Array(items) => items.iter().map(|x| text(x, method, "each joint name")).collect::<Result<_, _>>()?,
        _ => {
            return Err(bad(
                method,
                format!("the joint names must be a string or a list of strings, got {}", short(v)),
            ));
        }
    };
    let mut out = Vec::new();
    for name in names {
        let Some(js) = expand(robot, name, wide) else {
            return Err(bad(
                method,
                format!(
                    "`{name}` is not a joint or chain of {} (chains: Body, Head, LArm, RArm, LLeg, RLeg)",
                    robot.name
                ),
            ));
        };
        for j in js {
            if out.contains(&j) {
                return Err(bad(method, format!("`{}` is named twice", robot.joints[j].name)));
            }
            out.push(j);
        }
    }
    if out.is_empty() {
        return Err(bad(method, "no joint named"));
    }
    Ok(out)
}

/// One value per joint: a number for all, or a list of one per joint.
fn per_joint(v: &Value, n: usize, method: &str, what: &str) -> Result<Vec<f64>, Fault> {
    match v {
        Value::Array(items) if items.len() == n => items.iter().map(|x| number(x, method, what)).collect(),
        Value::Array(items) if n == 1 && items.len() == 1 => Ok(vec![number(&items[0], method, what)?]),
        Value::Array(items) => Err(bad(method, format!("{} {what}s for {n} joints", items.len()))),
        x => Ok(vec![number(x, method, what)?; n]),
    }
}

/// Timed keys per joint (`angleInterpolation`, `stiffnessInterpolation`):
/// the values a number (every joint, one key), a list (one joint's keys,
/// or one key per joint) or a list of lists (per joint); the times the
/// same, or one list shared by every joint.
fn timed(values: &Value, times: &Value, n: usize, method: &str) -> Result<Vec<Vec<(f64, f64)>>, Fault> {
    let list = |v: &Value, what: &str| -> Result<Vec<f64>, Fault> {
        match v {
            Value::Array(items) => items.iter().map(|x| number(x, method, what)).collect(),
            x => Ok(vec![number(x, method, what)?]),
        }
    };
    let nested = |v: &Value| matches!(v, Value::Array(items) if !items.is_empty() && items.iter().all(Value::is_array));
    let values: Vec<Vec<f64>> = match values {
        Value::Array(items) if nested(values) => {
            if items.len() != n {
                return Err(bad(method, format!("{} lists of values for {n} joints", items.len())));
            }
            items.iter().map(|l| list(l, "value")).collect::<Result<_, _>>()?
        }
        Value::Array(_) if n == 1 => vec![list(values, "value")?],
        Value::Array(items) if items.len() == n => items.iter().map(|x| list(x, "value")).collect::<Result<_, _>>()?,
        Value::Array(items) => return Err(bad(method, format!("{} values for {n} joints", items.len()))),
        x => vec![list(x, "value")?; n],
    };
    let times: Vec<Vec<f64>> = match times {
        Value::Array(items) if nested(times) => {
            if items.len() != n {
                return Err(bad(method, format!("{} lists of times for {n} joints", items.len())));
            }
            items.iter().map(|l| list(l, "time")).collect::<Result<_, _>>()?
        }
        Value::Array(items) if n > 1 && items.len() == n && values.iter().all(|v| v.len() == 1) => {
            items.iter().map(|x| list(x, "time")).collect::<Result<_, _>>()?
        }
        // One list of times for every joint.
        x => vec![list(x, "time")?; n],
    };
    for (j, (v, t)) in values.iter().zip(&times).enumerate() {
        if t.len() != v.len() || v.is_empty() {
            return Err(bad(
                method,
                format!("joint {} has {} values and {} times; expected one time per value", j + 1, v.len(), t.len()),
            ));
        }
        if !(t.windows(2).all(|w| w[1] > w[0]) && t[0] > 0.0) {
            return Err(bad(
                method,
                format!("the times of joint {} must be positive and increasing, got {t:?}", j + 1),
            ));
        }
    }
    Ok(values.into_iter().zip(times).map(|(v, t)| t.into_iter().zip(v).collect()).collect())
}

/// A Bezier key `[value, [type, dt, dv], [type, dt, dv]]`.
fn bezier_key(v: &Value, time_s: f64, method: &str) -> Result<Key, Fault> {
    let shape = "a key must be [value, [type, dt, dv], [type, dt, dv]]";
    let items =
        v.as_array().filter(|a| a.len() == 3).ok_or_else(|| bad(method, format!("{shape}, got {}", short(v))))?;
    let handle = |h: &Value, left: bool| -> Result<Handle, Fault> {
        let h =
            h.as_array().filter(|a| a.len() == 3).ok_or_else(|| bad(method, format!("{shape}, got {}", short(v))))?;
        let code = h[0]
            .as_i64()
            .ok_or_else(|| bad(method, format!("a handle's type must be 0 to 3, got {}", short(&h[0]))))?;
        let interpolation = Interpolation::from_code(code)
            .ok_or_else(|| bad(method, format!("a handle's type must be 0 to 3, got {code}")))?;
        let dt_s = number(&h[1], method, "a handle's time")?;
        if (left && dt_s > 0.0) || (!left && dt_s < 0.0) {
            return Err(bad(
                method,
                format!(
                    "a {} handle's time must be {} 0, got {dt_s}",
                    if left { "left" } else { "right" },
                    if left { "<=" } else { ">=" }
                ),
            ));
        }
        Ok(Handle { interpolation, dt_s, dv: number(&h[2], method, "a handle's value")? })
    };
    Ok(Key {
        time_s,
        value: number(&items[0], method, "a key's value")?,
        left: handle(&items[1], true)?,
        right: handle(&items[2], false)?,
    })
}

fn curve_of(robot: &Robot, j: usize, keys: Vec<Key>) -> Curve {
    let joint = &robot.joints[j];
    Curve { joint: joint.name.clone(), unit: joint.unit, muted: false, keys }
}

/// Plain keys per joint with Choregraphe's automatic tangents, at the frame
/// rate their times fit, as stsc reads a simplified export
/// (`angleInterpolation`'s own spline is not public).
fn auto_curves(robot: &Robot, keys: Vec<(usize, Vec<(f64, f64)>)>) -> Vec<CurveCommand> {
    let mut curves: Vec<CurveCommand> = keys
        .into_iter()
        .map(|(j, k)| {
            let keys = k
                .iter()
                .map(|&(time_s, value)| Key {
                    time_s,
                    value,
                    left: Handle::flat(Interpolation::BezierAuto, 0.0),
                    right: Handle::flat(Interpolation::BezierAuto, 0.0),
                })
                .collect();
            CurveCommand { joint: j, curve: curve_of(robot, j, keys) }
        })
        .collect();
    let plain: Vec<Curve> = curves.iter().map(|c| c.curve.clone()).collect();
    let fps = crate::timeline::frame_rate(&plain).unwrap_or(25);
    for c in &mut curves {
        c.curve.rebuild_auto_handles(fps, 0, true);
    }
    curves
}

impl SimulatedNao<'_> {
    /// Notes a command that moves joints (`call`: `ALMotion.method`).
    fn note_motion(&mut self, call: &str) {
        if self.first_motion.is_none() {
            self.first_motion = Some(FirstMotion { time_s: self.now(), call: call.to_string() });
        }
        self.services.check_quiet(call, self.now());
    }

    fn play(&mut self, method: &str, curves: Vec<CurveCommand>) -> Reply {
        self.note_motion(method);
        let t = self.now();
        let (id, end) = self.motion.play(t, curves);
        Reply::Task { id, until: end }
    }

    /// Answers `ALMotion.method(args)`.
    pub(crate) fn almotion(&mut self, name: &str, args: &[Value]) -> Result<Reply, Fault> {
        let robot = self.robot();
        let t = self.now();
        let call = format!("ALMotion.{name}");
        let method = call.as_str();
        let names = |i: usize| -> Result<Vec<usize>, Fault> {
            joints(robot, arg(args, i, method, "joint names")?, method, false)
        };
        match name {
            "angleInterpolationBezier" => {
                let js = names(0)?;
                let (times, keys) = (arg(args, 1, method, "times")?, arg(args, 2, method, "keys")?);
                let single = args[0].is_string() && js.len() == 1;
                let per = |v: &Value, what: &str| -> Result<Vec<Value>, Fault> {
                    if single {
                        return Ok(vec![v.clone()]);
                    }
                    match v.as_array() {
                        Some(a) if a.len() == js.len() => Ok(a.clone()),
                        _ => Err(bad(method, format!("one list of {what} per joint ({}), got {}", js.len(), short(v)))),
                    }
                };
                let (times, keys) = (per(times, "times")?, per(keys, "keys")?);
                let mut curves = Vec::with_capacity(js.len());
                for ((&j, tl), kl) in js.iter().zip(&times).zip(&keys) {
                    let name = &robot.joints[j].name;
                    let tl: Vec<f64> = tl
                        .as_array()
                        .ok_or_else(|| bad(method, format!("the times of `{name}` must be a list")))?
                        .iter()
                        .map(|x| number(x, method, "a time"))
                        .collect::<Result<_, _>>()?;
                    let kl =
                        kl.as_array().ok_or_else(|| bad(method, format!("the keys of `{name}` must be a list")))?;
                    if tl.is_empty() || tl.len() != kl.len() {
                        return Err(bad(
                            method,
                            format!(
                                "`{name}` has {} times and {} keys; expected one key per time, at least one",
                                tl.len(),
                                kl.len()
                            ),
                        ));
                    }
                    if !(tl.windows(2).all(|w| w[1] > w[0]) && tl[0] >= 0.0) {
                        return Err(bad(method, format!("the times of `{name}` must be increasing from 0 on")));
                    }
                    let keys =
                        tl.iter().zip(kl).map(|(&ts, k)| bezier_key(k, ts, method)).collect::<Result<Vec<_>, _>>()?;
                    curves.push(CurveCommand { joint: j, curve: curve_of(robot, j, keys) });
                }
                Ok(self.play(method, curves))
            }
            "angleInterpolation" => {
                let js = names(0)?;
                let keys = timed(arg(args, 1, method, "angles")?, arg(args, 2, method, "times")?, js.len(), method)?;
                let absolute = boolean(arg(args, 3, method, "isAbsolute")?, method, "isAbsolute")?;
                let keys = js
                    .iter()
                    .zip(keys)
                    .map(|(&j, mut k)| {
                        if !absolute {
                            let base = self.motion.value(j, t);
                            k.iter_mut().for_each(|p| p.1 += base);
                        }
                        (j, k)
                    })
                    .collect();
                Ok(self.play(method, auto_curves(robot, keys)))
            }
            "angleInterpolationWithSpeed" => {
                let js = names(0)?;
                let targets = per_joint(arg(args, 1, method, "target angles")?, js.len(), method, "target angle")?;
                let fraction = speed_fraction(args, 2, method)?;
                // All joints arrive together, none faster than its share.
                let duration = js
                    .iter()
                    .zip(&targets)
                    .map(|(&j, &g)| (g - self.motion.value(j, t)).abs() / (robot.joints[j].velocity_rad_s * fraction))
                    .fold(0.0, f64::max)
                    .max(1e-3);
                let keys = js.iter().zip(targets).map(|(&j, g)| (j, vec![(duration, g)])).collect();
                Ok(self.play(method, auto_curves(robot, keys)))
            }
            "setAngles" | "changeAngles" => {
                let js = names(0)?;
                let values = per_joint(arg(args, 1, method, "angles")?, js.len(), method, "angle")?;
                let fraction = speed_fraction(args, 2, method)?;
                let targets: Vec<(usize, f64)> = js
                    .iter()
                    .zip(values)
                    .map(|(&j, v)| (j, if name == "changeAngles" { self.motion.value(j, t) + v } else { v }))
                    .collect();
                self.note_motion(method);
                let (id, until) = self.motion.set_angles(t, &targets, fraction);
                // Non-blocking: a posted call still gets its id.
                Ok(Reply::Posted { id, until, value: Value::Null })
            }
            "getAngles" => {
                let js = names(0)?;
                let sensors = boolean(arg(args, 1, method, "useSensors")?, method, "useSensors")?;
                let values: Vec<f64> = if sensors {
                    let reading = self.reading().ok_or_else(|| {
                        bad(method, "no sensor reading yet (give `--settle` of at least one control period)")
                    })?;
                    js.iter().map(|&j| reading.joints_rad[j]).collect()
                } else {
                    js.iter().map(|&j| self.motion.value(j, t)).collect()
                };
                Ok(Reply::Value(json!(values)))
            }
            "stiffnessInterpolation" => {
                let js = names(0)?;
                let keys =
                    timed(arg(args, 1, method, "stiffnesses")?, arg(args, 2, method, "times")?, js.len(), method)?;
                if keys.iter().flatten().any(|k| !(0.0..=1.0).contains(&k.1)) {
                    return Err(bad(method, "stiffnesses must be 0 to 1"));
                }
                let paths = js
                    .into_iter()
                    .zip(keys)
                    .map(|(j, k)| (j, k.into_iter().map(|(ts, v)| (t + ts, v)).collect()))
                    .collect();
                let (id, until) = self.motion.stiffen(t, paths);
                Ok(Reply::Task { id, until })
            }
            "setStiffnesses" => {
                let js = names(0)?;
                let values = per_joint(arg(args, 1, method, "stiffnesses")?, js.len(), method, "stiffness")?;
                if values.iter().any(|v| !(0.0..=1.0).contains(v)) {
                    return Err(bad(method, "stiffnesses must be 0 to 1"));
                }
                let paths = js.into_iter().zip(values).map(|(j, v)| (j, vec![(t, v)])).collect();
                let (id, until) = self.motion.stiffen(t, paths);
                Ok(Reply::Posted { id, until, value: Value::Null })
            }
            "getStiffnesses" => {
                let js = names(0)?;
                Ok(Reply::Value(json!(js.iter().map(|&j| self.motion.stiffness(j, t)).collect::<Vec<f64>>())))
            }
            "wakeUp" => {
                let paths = (0..robot.joints.len()).map(|j| (j, vec![(t + 1.0, 1.0)])).collect();
                let (id, until) = self.motion.stiffen(t, paths);
                Ok(Reply::Task { id, until })
            }
            "robotIsWakeUp" => {
                Ok(Reply::Value(json!((0..robot.joints.len()).any(|j| self.motion.stiffness(j, t) > 0.0))))
            }
            "killTasksUsingResources" => {
                let js = names(0)?;
                self.motion.kill_using(Some(&js), t);
                Ok(Reply::Value(Value::Null))
            }
            "killAll" => {
                self.motion.kill_using(None, t);
                Ok(Reply::Value(Value::Null))
            }
            "killTask" => {
                let id = task_id(args, method)?;
                Ok(Reply::Value(json!(self.motion.kill(id, t))))
            }
            "areResourcesAvailable" => {
                let js = names(0)?;
                Ok(Reply::Value(json!(!self.motion.busy(&js, t))))
            }
            "getBreathEnabled" | "getIdlePostureEnabled" | "setBreathEnabled" | "setIdlePostureEnabled" => {
                let js = joints(robot, arg(args, 0, method, "chain")?, method, true)?;
                let breath = name.contains("Breath");
                if name.starts_with("get") {
                    return Ok(Reply::Value(json!(self.services.behaviour(breath, &js))));
                }
                let on = boolean(arg(args, 1, method, "enabled")?, method, "enabled")?;
                self.services.set_behaviour(breath, &js, on);
                Ok(Reply::Value(Value::Null))
            }
            "setFallManagerEnabled" | "setSmartStiffnessEnabled" => {
                let on = boolean(arg(args, 0, method, "enabled")?, method, "enabled")?;
                if name == "setFallManagerEnabled" {
                    self.services.fall_manager = on;
                } else {
                    self.services.smart_stiffness = on;
                }
                Ok(Reply::Value(Value::Null))
            }
            "getFallManagerEnabled" => Ok(Reply::Value(json!(self.services.fall_manager))),
            "getSmartStiffnessEnabled" => Ok(Reply::Value(json!(self.services.smart_stiffness))),
            "getBodyNames" | "getJointNames" => {
                let js = joints(robot, arg(args, 0, method, "name")?, method, false)?;
                Ok(Reply::Value(json!(js.iter().map(|&j| robot.joints[j].name.clone()).collect::<Vec<_>>())))
            }
            "getLimits" => {
                let js = joints(robot, arg(args, 0, method, "name")?, method, false)?;
                let limits: Vec<[f64; 4]> = js
                    .iter()
                    .map(|&j| {
                        let joint = &robot.joints[j];
                        [joint.limits.lower, joint.limits.upper, joint.velocity_rad_s, joint.effort_n_m]
                    })
                    .collect();
                Ok(Reply::Value(json!(limits)))
            }
            _ => Err(Fault::Unsupported(call.clone())),
        }
    }
}

/// A task id argument.
pub(crate) fn task_id(args: &[Value], method: &str) -> Result<TaskId, Fault> {
    let v = arg(args, 0, method, "task id")?;
    v.as_i64().ok_or_else(|| bad(method, format!("the task id must be an integer, got {}", short(v))))
}

/// `fractionMaxSpeed`, 0 < f <= 1.
fn speed_fraction(args: &[Value], i: usize, method: &str) -> Result<f64, Fault> {
    let f = number(arg(args, i, method, "fractionMaxSpeed")?, method, "fractionMaxSpeed")?;
    if f > 0.0 && f <= 1.0 {
        Ok(f)
    } else {
        Err(bad(method, format!("fractionMaxSpeed must be above 0 and at most 1, got {f}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(r: Result<impl std::fmt::Debug, Fault>) -> String {
        match r {
            Err(Fault::Error(m)) => m,
            other => panic!("expected an error, got {other:?}"),
        }
    }

    #[test]
    fn names_are_joints_chains_or_lists_in_naoqi_order() {
        let robot = Robot::nao_v5();
        let leg = expand(&robot, "LLeg", false).unwrap();
        let names: Vec<&str> = leg.iter().map(|&j| robot.joints[j].name.as_str()).collect();
        assert_eq!(names, ["LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"]);
        assert_eq!(expand(&robot, "Body", false).unwrap().len(), robot.joints.len());
        assert!(expand(&robot, "Legs", false).is_none(), "`Legs` only for breathing and idle posture");
        assert_eq!(expand(&robot, "Legs", true).unwrap().len(), 12);
        let both = joints(&robot, &json!(["HeadYaw", "RArm"]), "M.x", false).unwrap();
        assert_eq!(both.len(), 7);
        assert!(err(joints(&robot, &json!(["Head", "HeadYaw"]), "M.x", false)).contains("`HeadYaw` is named twice"));
        assert!(err(joints(&robot, &json!("Tail"), "M.x", false)).starts_with("M.x: `Tail` is not a joint or chain"));
    }

    #[test]
    fn timed_keys_take_naoqi_s_shapes() {
        // One joint: a number, or lists of its keys.
        assert_eq!(timed(&json!(0.5), &json!(1.0), 1, "m").unwrap(), vec![vec![(1.0, 0.5)]]);
        assert_eq!(timed(&json!([0.1, 0.2]), &json!([1.0, 2.0]), 1, "m").unwrap(), vec![vec![(1.0, 0.1), (2.0, 0.2)]]);
        // Two joints: one key each, or lists per joint with their own or
        // shared times.
        assert_eq!(
            timed(&json!([0.1, 0.2]), &json!([1.0, 2.0]), 2, "m").unwrap(),
            vec![vec![(1.0, 0.1)], vec![(2.0, 0.2)]]
        );
        let shared = timed(&json!([[0.1, 0.2], [0.3, 0.4]]), &json!([1.0, 2.0]), 2, "m").unwrap();
        assert_eq!(shared, vec![vec![(1.0, 0.1), (2.0, 0.2)], vec![(1.0, 0.3), (2.0, 0.4)]]);
        assert!(err(timed(&json!([0.1, 0.2, 0.3]), &json!(1.0), 2, "m")).contains("3 values for 2 joints"));
        assert!(err(timed(&json!([[0.1, 0.2]]), &json!([[1.0]]), 1, "m")).contains("2 values and 1 times"));
        assert!(err(timed(&json!([0.1, 0.2]), &json!([2.0, 1.0]), 1, "m")).contains("positive and increasing"));
        assert!(err(timed(&json!("x"), &json!(1.0), 1, "m")).contains("must be a finite number"));
    }

    #[test]
    fn bezier_keys_are_checked_as_the_reader_checks_them() {
        let key = bezier_key(&json!([0.5, [3, -0.2, 0.0], [3, 0.3, 0.1]]), 1.0, "m").unwrap();
        assert_eq!((key.time_s, key.value, key.right.dt_s, key.right.dv), (1.0, 0.5, 0.3, 0.1));
        assert!(err(bezier_key(&json!([0.5, [3, 0.2, 0.0], [3, 0.3, 0.1]]), 1.0, "m")).contains("left handle's time"));
        assert!(
            err(bezier_key(&json!([0.5, [7, -0.2, 0.0], [3, 0.3, 0.1]]), 1.0, "m")).contains("type must be 0 to 3")
        );
        assert!(err(bezier_key(&json!([0.5, [3, -0.2]]), 1.0, "m")).contains("a key must be"));
        assert_eq!(per_joint(&json!(0.2), 3, "m", "angle").unwrap(), vec![0.2; 3]);
        assert!(err(per_joint(&json!([0.1, 0.2]), 3, "m", "angle")).contains("2 angles for 3 joints"));
    }
}
