//! The plan and report as JSON (`--format json`).
//!
//! Field names are stable and documented in `docs/json-format.md`. Every
//! number is rounded to 10 significant digits in one place (so the report
//! is the same on every platform's maths library); angles are radians,
//! lengths metres, times seconds, as the field names say.

use serde::Serialize;
use serde_json::{Map, Value, json};

use crate::compile::{CompileRequest, Compiled};
use crate::number::round_significant;
use crate::pose::Pose;
use crate::robot::Robot;

/// Version of the JSON layout; bumped on incompatible changes.
pub const SCHEMA_VERSION: u32 = 1;

/// The JSON report of a compile, pretty-printed, ending with a newline.
pub fn write(request: &CompileRequest, compiled: &Compiled) -> String {
    let model = &request.model;
    let mut stages = Map::new();
    let mut seated = to_value(&compiled.seated_pose);
    insert(&mut seated, "pose_rad", pose_map(model, &compiled.seated_pose.pose));
    stages.insert("seated_pose".into(), seated);
    let mut prepared = to_value(&compiled.prepared_pose);
    insert(&mut prepared, "pose_rad", pose_map(model, &compiled.prepared_pose.pose));
    stages.insert("prepared_pose".into(), prepared);
    stages.insert("com_estimate".into(), to_value(&compiled.com_estimate));
    stages.insert("joint_update".into(), to_value(&compiled.joint_update));
    let mut plan = to_value(&compiled.phase_plan);
    let key_poses: Map<String, Value> =
        compiled.key_poses().iter().map(|k| (k.name.to_string(), pose_map(model, &k.pose))).collect();
    insert(&mut plan, "key_poses_rad", Value::Object(key_poses));
    stages.insert("phase_plan".into(), plan);
    stages.insert("trajectories".into(), to_value(&compiled.trajectories));

    let timeline = &compiled.timeline;
    let joints: Vec<Value> = timeline
        .curves
        .iter()
        .map(|c| {
            json!({
                "name": c.joint,
                "unit": c.unit,
                "times_s": c.keys.iter().map(|k| k.time_s).collect::<Vec<_>>(),
                "keys": c.keys.iter().map(|k| json!([
                    k.value,
                    [k.left.interpolation.code(), k.left.dt_s, k.left.dv],
                    [k.right.interpolation.code(), k.right.dt_s, k.right.dv],
                ])).collect::<Vec<_>>(),
            })
        })
        .collect();
    let planner = &request.planner;
    let report = json!({
        "schema": SCHEMA_VERSION,
        "request": {
            "chair_height_m": request.chair.height_m,
            "chair": request.chair,
            "motion": request.motion,
            "phases": request.phases,
            "model": model.name,
            "estimate": compiled.com_estimate.method,
            "pose": request.pose_source,
            "final_posture": planner.final_posture,
            "target_com_x_m": planner.target_com_x_m,
            "tuck_feet": planner.tuck_feet,
            "arms_posture": planner.arms_posture,
            "fps": request.fps,
            "key_every_frames": request.key_every_frames,
            "lead_in_s": request.lead_in_s,
            "durations_s": {
                "prepare": planner.prepare_s,
                "transfer": planner.transfer_s,
                "ankle_lag": planner.ankle_lag_s,
                "rise": planner.rise_s,
            },
            "rise_waypoints": planner.rise_waypoints,
            "limit_margin_rad": planner.limit_margin_rad,
        },
        "stages": stages,
        "keyframes": {
            "fps": timeline.fps,
            "duration_s": timeline.duration_s(),
            "joints": joints,
        },
        "placement": to_value(&compiled.placement(request)),
        "search": to_value(&compiled.search),
        "check": to_value(&compiled.check),
        "expected_verdict": compiled.expected,
        "warnings": to_value(&compiled.warnings),
    });
    to_pretty(&rounded(report))
}

/// `{joint: value}` in the robot's joint order.
pub fn pose_map(robot: &Robot, pose: &Pose) -> Value {
    let mut map = Map::new();
    for (joint, value) in robot.joints.iter().zip(pose.values()) {
        map.insert(joint.name.clone(), json!(value));
    }
    Value::Object(map)
}

fn to_value<T: Serialize>(value: &T) -> Value {
    serde_json::to_value(value).expect("stage results serialise")
}

fn insert(target: &mut Value, key: &str, value: Value) {
    if let Value::Object(map) = target {
        map.insert(key.to_string(), value);
    }
}

/// Rounds every number to 10 significant digits (and noise below 1e-12 to
/// 0), the one rounding of every JSON stsc writes.
pub fn rounded(value: Value) -> Value {
    match value {
        Value::Number(n) => match n.as_f64() {
            Some(f) if !(n.is_i64() || n.is_u64()) => json!(round_significant(f, 10)),
            _ => Value::Number(n),
        },
        Value::Array(items) => Value::Array(items.into_iter().map(rounded).collect()),
        Value::Object(map) => Value::Object(map.into_iter().map(|(k, v)| (k, rounded(v))).collect()),
        other => other,
    }
}

/// Pretty-prints JSON with two-space indents, but writes arrays of scalars
/// (and arrays of such arrays, like Bezier keys) on one line, so that a
/// key reads `[0.5, [2, -0.1, 0], [2, 0.1, 0]]` as in the Python export.
pub fn to_pretty(value: &Value) -> String {
    let mut out = String::new();
    pretty(value, 0, &mut out);
    out.push('\n');
    out
}

fn pretty(value: &Value, indent: usize, out: &mut String) {
    match value {
        Value::Object(map) if !map.is_empty() => {
            block(('{', '}'), map.iter().map(|(k, v)| (Some(k), v)), indent, out);
        }
        Value::Array(items) if !items.is_empty() && !inline(value) => {
            block(('[', ']'), items.iter().map(|v| (None, v)), indent, out);
        }
        Value::Array(items) => {
            out.push('[');
            for (i, v) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                pretty(v, indent, out);
            }
            out.push(']');
        }
        scalar => out.push_str(&serde_json::to_string(scalar).expect("scalars serialise")),
    }
}

/// An object's members or an array's items, one per line, indented one
/// level deeper than the brackets.
fn block<'v>(
    (open, close): (char, char),
    entries: impl ExactSizeIterator<Item = (Option<&'v String>, &'v Value)>,
    indent: usize,
    out: &mut String,
) {
    out.push(open);
    out.push('\n');
    let n = entries.len();
    for (i, (key, v)) in entries.enumerate() {
        out.push_str(&"  ".repeat(indent + 1));
        if let Some(key) = key {
            out.push_str(&serde_json::to_string(key).expect("strings serialise"));
            out.push_str(": ");
        }
        pretty(v, indent + 1, out);
        if i + 1 < n {
            out.push(',');
        }
        out.push('\n');
    }
    out.push_str(&"  ".repeat(indent));
    out.push(close);
}

/// Arrays of scalars, or of arrays of scalars, go on one line.
fn inline(value: &Value) -> bool {
    fn scalar(v: &Value) -> bool {
        !matches!(v, Value::Array(_) | Value::Object(_))
    }
    match value {
        Value::Array(items) => {
            items.iter().all(|v| scalar(v) || matches!(v, Value::Array(inner) if inner.iter().all(scalar)))
        }
        _ => false,
    }
}
