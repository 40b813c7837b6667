//! The plan and report as JSON (`--format json`).
//!
//! Field names are stable and documented in `docs/json-format.md`. Every
//! number is rounded to 10 significant digits in one place (so the report
//! is the same on every platform's maths library); angles are radians,
//! lengths metres, times seconds, as the field names say.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Serialize;
use serde_json::{Map, Value, json};

use crate::chair::Chair;
use crate::compile::{CompileRequest, Compiled, Placement};
/// stsc's one JSON style (the numbers' rounding, the layout) is [`crate::json`]'s.
pub use crate::json::{rounded, to_pretty};
use crate::pose::Pose;
use crate::robot::Robot;
use crate::search::SearchReport;
use crate::stability::{StabilityReport, Verdict};
use crate::stages::Warning;
use crate::stages::com_estimate::ComEstimate;
use crate::stages::joint_update::JointUpdate;
use crate::stages::phase_plan::{Motion, PhasePlan, PhaseSet};
use crate::stages::prepared_pose::PreparedPose;
use crate::stages::seated_pose::SeatedPose;
use crate::stages::trajectory::JointTrajectory;
use crate::timeline::{CurveUnit, Handle};

/// Version of the JSON layout; bumped on incompatible changes.
pub const SCHEMA_VERSION: u32 = 1;

/// The JSON report of a compile, pretty-printed, ending with a newline.
pub fn write(request: &CompileRequest, compiled: &Compiled) -> String {
    to_pretty(&rounded(to_value(&CompileReport::new(request, compiled))))
}

/// What `stsc compile --format json` writes (`docs/json-format.md`,
/// `docs/schema/compile.schema.json`).
#[derive(Serialize, JsonSchema)]
pub struct CompileReport<'a> {
    /// Layout version ([`SCHEMA_VERSION`]).
    pub schema: u32,
    pub request: RequestReport<'a>,
    pub stages: Stages<'a>,
    pub keyframes: Keyframes,
    pub placement: Placement,
    /// Absent when the command line left nothing open to search.
    pub search: Option<&'a SearchReport>,
    /// The runtime controller the generated scripts run around the plan
    /// (docs/algorithm.md, "The runtime controller"); absent for plans that
    /// play open loop (stopped halfway, sitting down).
    pub controller: Option<&'a crate::controller::Controller>,
    pub check: &'a StabilityReport,
    pub expected_verdict: Verdict,
    pub warnings: &'a [Warning],
}

/// What was asked, every default filled in.
#[derive(Serialize, JsonSchema)]
pub struct RequestReport<'a> {
    pub chair_height_m: f64,
    pub chair: &'a Chair,
    pub motion: Motion,
    pub phases: PhaseSet,
    /// The description the planner estimates the CoM with.
    pub model: &'a str,
    /// `whole-body` or `paper-hat`.
    pub estimate: &'a str,
    /// `derived` or the pose file.
    pub pose: &'a str,
    pub final_posture: &'a str,
    pub target_com_x_m: f64,
    pub tuck_feet: bool,
    /// Empty: the arms hold.
    pub arms_posture: &'a str,
    pub fps: u32,
    pub key_every_frames: u32,
    pub lead_in_s: f64,
    pub durations_s: Durations,
    pub rise_waypoints: u32,
    pub limit_margin_rad: f64,
}

/// The planned phase durations, s.
#[derive(Serialize, JsonSchema)]
pub struct Durations {
    pub prepare: f64,
    pub transfer: f64,
    pub ankle_lag: f64,
    pub rise: f64,
}

/// One entry per stage, in pipeline order.
#[derive(Serialize, JsonSchema)]
pub struct Stages<'a> {
    pub seated_pose: WithPose<&'a SeatedPose>,
    pub prepared_pose: WithPose<&'a PreparedPose>,
    pub com_estimate: &'a ComEstimate,
    pub joint_update: &'a JointUpdate,
    pub phase_plan: PhasePlanReport<'a>,
    pub trajectories: &'a [JointTrajectory],
}

/// A stage's values and the whole-body pose it ends in.
#[derive(Serialize, JsonSchema)]
pub struct WithPose<T> {
    #[serde(flatten)]
    pub stage: T,
    /// Every joint of the robot, in its joint order: rad (the hands' 0..1
    /// opening ratio).
    #[schemars(with = "BTreeMap<String, f64>")]
    pub pose_rad: Map<String, Value>,
}

/// Stage 5 and the key poses the motion passes.
#[derive(Serialize, JsonSchema)]
pub struct PhasePlanReport<'a> {
    #[serde(flatten)]
    pub plan: &'a PhasePlan,
    /// Whole-body poses by name (`seated`, `prepared`, `transferred`,
    /// `standing`), in the order the motion passes them.
    #[schemars(with = "BTreeMap<String, BTreeMap<String, f64>>")]
    pub key_poses_rad: Map<String, Value>,
}

/// The emitted timeline.
#[derive(Serialize, JsonSchema)]
pub struct Keyframes {
    pub fps: u32,
    pub duration_s: f64,
    /// Per joint, in Choregraphe's alphabetical order.
    pub joints: Vec<KeyframeJoint>,
}

/// One joint's keys as `ALMotion.angleInterpolationBezier` takes them.
#[derive(Serialize, JsonSchema)]
pub struct KeyframeJoint {
    pub name: String,
    pub unit: CurveUnit,
    pub times_s: Vec<f64>,
    /// `[value, [type, dt_s, dv], [type, dt_s, dv]]`: the value, then the
    /// left and the right handle (type 0 CONSTANT, 1 LINEAR, 2 BEZIER).
    pub keys: Vec<(f64, HandleReport, HandleReport)>,
}

/// A handle as `[type, dt_s, dv]`.
pub type HandleReport = (u8, f64, f64);

impl<'a> CompileReport<'a> {
    /// The report of `compiled`, which `request` asked for.
    pub fn new(request: &'a CompileRequest, compiled: &'a Compiled) -> CompileReport<'a> {
        let model = &request.model;
        let planner = &request.planner;
        let timeline = &compiled.timeline;
        let handle = |h: &Handle| (h.interpolation.code(), h.dt_s, h.dv);
        let joints = timeline
            .curves
            .iter()
            .map(|c| KeyframeJoint {
                name: c.joint.clone(),
                unit: c.unit,
                times_s: c.keys.iter().map(|k| k.time_s).collect(),
                keys: c.keys.iter().map(|k| (k.value, handle(&k.left), handle(&k.right))).collect(),
            })
            .collect();
        let key_poses_rad =
            compiled.key_poses().iter().map(|k| (k.name.to_string(), pose_map(model, &k.pose))).collect();
        CompileReport {
            schema: SCHEMA_VERSION,
            request: RequestReport {
                chair_height_m: request.chair.height_m,
                chair: &request.chair,
                motion: request.motion,
                phases: request.phases,
                model: &model.name,
                estimate: compiled.com_estimate.method,
                pose: &request.pose_source,
                final_posture: &planner.final_posture,
                target_com_x_m: planner.target_com_x_m,
                tuck_feet: planner.tuck_feet,
                arms_posture: &planner.arms_posture,
                fps: request.fps,
                key_every_frames: request.key_every_frames,
                lead_in_s: request.lead_in_s,
                durations_s: Durations {
                    prepare: planner.prepare_s,
                    transfer: planner.transfer_s,
                    ankle_lag: planner.ankle_lag_s,
                    rise: planner.rise_s,
                },
                rise_waypoints: planner.rise_waypoints,
                limit_margin_rad: planner.limit_margin_rad,
            },
            stages: Stages {
                seated_pose: WithPose {
                    stage: &compiled.seated_pose,
                    pose_rad: pose_object(model, &compiled.seated_pose.pose),
                },
                prepared_pose: WithPose {
                    stage: &compiled.prepared_pose,
                    pose_rad: pose_object(model, &compiled.prepared_pose.pose),
                },
                com_estimate: &compiled.com_estimate,
                joint_update: &compiled.joint_update,
                phase_plan: PhasePlanReport { plan: &compiled.phase_plan, key_poses_rad },
                trajectories: &compiled.trajectories,
            },
            keyframes: Keyframes { fps: timeline.fps, duration_s: timeline.duration_s(), joints },
            placement: compiled.placement(request),
            search: compiled.search.as_ref(),
            controller: compiled.controller.as_ref(),
            check: &compiled.check,
            expected_verdict: compiled.expected,
            warnings: &compiled.warnings,
        }
    }
}

fn pose_object(robot: &Robot, pose: &Pose) -> Map<String, Value> {
    match pose_map(robot, pose) {
        Value::Object(map) => map,
        _ => Map::new(),
    }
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
