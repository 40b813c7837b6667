//! The JSON stsc writes, as types, and their JSON Schemas.
//!
//! Every `--format json` output is one of the types here or in
//! [`crate::emit::json`], serialised by [`to_json`]; its schema under
//! `docs/schema/` is generated from the same type ([`schemas`]) and compared
//! with the committed file by `tests/suite/json_schema.rs`, which also validates
//! real outputs against it. After changing an output type, regenerate the
//! files with
//!
//! ```sh
//! STSC_UPDATE_SCHEMAS=1 cargo test --test suite json_schema
//! ```
//!
//! and review the diff as a snapshot's.
//!
//! The conventions of every output (`docs/json-format.md`): field names
//! carry their unit (`_m`, `_s`, `_rad`, `_rad_s`); every number is rounded
//! to 10 significant digits ([`crate::json::rounded`]); enumerations
//! are kebab-case strings; a value that does not apply is left out rather
//! than written as `null` (the schemas list such fields as not required).

use schemars::generate::SchemaSettings;
use schemars::{JsonSchema, Schema};
use serde::Serialize;
use serde_json::Value;

use crate::emit::json::CompileReport;
use crate::read::summary::Summary;
use crate::simulate::SimReport;
use crate::stability::{CheckSample, StabilityReport, Verdict};
use crate::sweep::SweepRow;

/// What `stsc check --format json` writes: the stability report, the joints
/// it ignored and, with `--samples`, every sample.
#[derive(Serialize, JsonSchema)]
pub struct CheckOutput<'a> {
    #[serde(flatten)]
    pub report: &'a StabilityReport,
    /// The joints unmuted curves of the motion drive that the robot does not
    /// have, each once.
    pub ignored_joints: &'a [String],
    /// Every sample of the analysis (`--samples` only).
    pub samples: Option<&'a [CheckSample]>,
}

/// What `stsc simulate --format json` writes.
#[derive(Serialize, JsonSchema)]
pub struct SimulateOutput<'a> {
    /// `stsc-simulate/1`.
    pub schema: &'static str,
    /// What was simulated: a file in backticks, or `the compiled plan`.
    pub motion: &'a str,
    /// The robot description simulated.
    pub robot: &'a str,
    /// The joints of the motion the robot does not have (not simulated).
    pub ignored_joints: &'a [String],
    /// The kinematic check of a compiled plan (absent for a file).
    pub kinematic_check: Option<KinematicCheck>,
    /// With `--trial-seed`: the values that trial drew.
    pub trial: Option<&'a crate::trials::Variation>,
    pub simulation: &'a SimReport,
}

/// What `stsc simulate --trials N --format json` writes.
#[derive(Serialize, JsonSchema)]
pub struct TrialsOutput<'a> {
    /// `stsc-simulate-trials/1`.
    pub schema: &'static str,
    /// What was simulated: a file in backticks, or `the compiled plan`.
    pub motion: &'a str,
    /// The robot description simulated.
    pub robot: &'a str,
    /// The nominal chair the trials vary.
    pub chair: Option<&'a crate::chair::Chair>,
    /// The kinematic check of a compiled plan (absent for a file).
    pub kinematic_check: Option<KinematicCheck>,
    pub trials: &'a crate::trials::TrialsReport,
}

/// What `stsc simulate --run SCRIPT --format json` writes.
#[derive(Serialize, JsonSchema)]
pub struct RunOutput<'a> {
    /// `stsc-simulate-run/1`.
    pub schema: &'static str,
    /// The script, in backticks.
    pub script: &'a str,
    /// The robot description simulated.
    pub robot: &'a str,
    /// What NAO's start pose came from: `the script's motion`, a file in
    /// backticks, or a posture.
    pub start_from: &'a str,
    /// With `--trial-seed`: the values that trial drew.
    pub trial: Option<&'a crate::trials::Variation>,
    pub simulation: &'a SimReport,
    /// What the script did.
    pub run: &'a crate::simulate::naoqi::ScriptOutcome,
}

/// The kinematic check's verdict on a compiled plan, beside the simulation's.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct KinematicCheck {
    pub verdict: Verdict,
    pub reason: String,
    /// When the hips leave the seat, s (absent: they never do).
    pub seat_off_s: Option<f64>,
}

/// What `stsc sweep --format json` writes: one row per chair height.
pub type SweepOutput = Vec<SweepRow>;

/// How every output here is written ([`crate::json`]).
pub use crate::json::to_json;

/// The schema of `T`, as committed under `docs/schema/`: JSON Schema
/// 2020-12, a field that may be left out not required (and never `null`).
pub fn schema_of<T: JsonSchema>() -> Schema {
    let settings = SchemaSettings::draft2020_12().for_serialize();
    let schema = settings.into_generator().into_root_schema_for::<T>();
    let mut value = schema.to_value();
    without_null(&mut value);
    Schema::try_from(value).expect("a schema stays a schema")
}

/// Takes `null` out of `schema` and its subschemas (schemars lets an
/// `Option` be `null`; [`to_json`] leaves such members out instead) and
/// makes the properties that allowed it not required. Whether `schema`
/// allowed `null`.
fn without_null(schema: &mut Value) -> bool {
    let mut nullable = false;
    match schema {
        Value::Object(map) => {
            if let Some(Value::Array(types)) = map.get_mut("type") {
                let before = types.len();
                types.retain(|t| t != "null");
                nullable |= types.len() < before;
                if let [only] = types.as_slice() {
                    let only = only.clone();
                    map.insert("type".into(), only);
                }
            }
            if let Some(Value::Array(options)) = map.get_mut("anyOf") {
                let before = options.len();
                options.retain(|o| {
                    o.get("type").is_none_or(|t| t != "null") || o.as_object().is_some_and(|o| o.len() > 1)
                });
                nullable |= options.len() < before;
                if options.len() == 1 {
                    let Some(Value::Object(only)) = options.pop() else { unreachable!("one option") };
                    map.remove("anyOf");
                    for (k, v) in only {
                        map.entry(k).or_insert(v);
                    }
                }
            }
            let mut optional = Vec::new();
            for (key, sub) in map.iter_mut() {
                if key == "properties" {
                    if let Value::Object(properties) = sub {
                        for (name, property) in properties.iter_mut() {
                            if without_null(property) {
                                optional.push(name.clone());
                            }
                        }
                    }
                } else {
                    without_null(sub);
                }
            }
            if let Some(Value::Array(required)) = map.get_mut("required") {
                required.retain(|r| !optional.iter().any(|o| r == o));
            }
        }
        Value::Array(items) => {
            for item in items {
                without_null(item);
            }
        }
        _ => {}
    }
    nullable
}

/// Every JSON output: its file name under `docs/schema/`, the command that
/// writes it, and its schema as the committed file holds it.
pub fn schemas() -> Vec<(&'static str, &'static str, String)> {
    let entries = [
        ("compile.schema.json", "stsc compile --format json", schema_of::<CompileReport<'static>>()),
        ("check.schema.json", "stsc check --format json", schema_of::<CheckOutput<'static>>()),
        ("inspect.schema.json", "stsc inspect --format json", schema_of::<Summary>()),
        ("sweep.schema.json", "stsc sweep --format json", schema_of::<SweepOutput>()),
        ("simulate.schema.json", "stsc simulate --format json", schema_of::<SimulateOutput<'static>>()),
        ("trials.schema.json", "stsc simulate --trials N --format json", schema_of::<TrialsOutput<'static>>()),
        ("run.schema.json", "stsc simulate --run SCRIPT --format json", schema_of::<RunOutput<'static>>()),
    ];
    entries
        .into_iter()
        .map(|(file, command, mut schema)| {
            if schema.get("description").is_none() {
                schema.insert("description".into(), format!("What `{command}` writes.").into());
            }
            let mut text = serde_json::to_string_pretty(&schema).expect("schemas serialise");
            text.push('\n');
            (file, command, text)
        })
        .collect()
}
