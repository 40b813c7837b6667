//! Whole-body poses and pose files.
//!
//! A [`Pose`] holds one value per joint of a [`Robot`], in the robot's joint
//! order: radians, or the 0..1 opening ratio for the hands.
//!
//! A pose file (TOML or JSON) gives some joints and the unit they are in:
//!
//! ```toml
//! unit = "deg"          # or "rad"; hands are always a 0..1 ratio
//! LKneePitch = 95.0
//! LHipPitch = -80.0
//! ```
//!
//! Joints it leaves out take their derived seated values. Unknown joint
//! names and values outside a joint's limits are errors that name the joint,
//! the value and the limit, at the file's line and column.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Location};
use crate::robot::{Posture, Robot};
use crate::timeline::CurveUnit;

/// One value per joint of a robot, radians (ratio for the hands).
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    values: Vec<f64>,
}

/// The sagittal angles of one leg, radians (NAO signs: hip < 0 flexes,
/// knee > 0 flexes, ankle < 0 tilts the shank forward over the foot).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct LegAngles {
    pub hip_rad: f64,
    pub knee_rad: f64,
    pub ankle_rad: f64,
}

impl LegAngles {
    /// Torso pitch from the vertical with the foot flat, rad, positive
    /// leaning forward: `-(hip + knee + ankle)` (nao-model.md §5).
    pub fn torso_rad(&self) -> f64 {
        -(self.hip_rad + self.knee_rad + self.ankle_rad)
    }

    /// Thigh direction (knee to hip) from the vertical, rad: `-(ankle + knee)`.
    pub fn thigh_rad(&self) -> f64 {
        -(self.ankle_rad + self.knee_rad)
    }

    /// Shank direction (ankle to knee) from the vertical, rad: `-ankle`.
    pub fn shank_rad(&self) -> f64 {
        -self.ankle_rad
    }
}

impl Pose {
    /// Every joint at 0.
    pub fn zeros(robot: &Robot) -> Pose {
        Pose { values: vec![0.0; robot.joints.len()] }
    }

    /// The value of joint `index`.
    pub fn value(&self, index: usize) -> f64 {
        self.values[index]
    }

    /// Sets joint `index`.
    pub fn set(&mut self, index: usize, value: f64) {
        self.values[index] = value;
    }

    /// All values in the robot's joint order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Sets every joint the posture lists.
    pub fn apply(&mut self, posture: &Posture) {
        for &(i, v) in &posture.values {
            self.values[i] = v;
        }
    }

    /// The left leg's sagittal angles (the stages keep both legs equal).
    pub fn legs(&self, robot: &Robot) -> LegAngles {
        let c = &robot.chain;
        LegAngles { hip_rad: self.values[c.l_hip], knee_rad: self.values[c.l_knee], ankle_rad: self.values[c.l_ankle] }
    }

    /// A copy with both legs' sagittal angles set to `legs`.
    pub fn with_legs(&self, robot: &Robot, legs: LegAngles) -> Pose {
        let c = &robot.chain;
        let mut pose = self.clone();
        for (i, v) in [
            (c.l_hip, legs.hip_rad),
            (c.r_hip, legs.hip_rad),
            (c.l_knee, legs.knee_rad),
            (c.r_knee, legs.knee_rad),
            (c.l_ankle, legs.ankle_rad),
            (c.r_ankle, legs.ankle_rad),
        ] {
            pose.values[i] = v;
        }
        pose
    }

    /// Linear blend `self + s (other - self)`.
    pub fn lerp(&self, other: &Pose, s: f64) -> Pose {
        Pose { values: self.values.iter().zip(&other.values).map(|(a, b)| a + s * (b - a)).collect() }
    }
}

/// Angle unit of a pose file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngleUnit {
    Degree,
    Radian,
}

impl AngleUnit {
    fn parse(text: &str) -> Option<AngleUnit> {
        match text {
            "deg" | "degree" | "degrees" => Some(AngleUnit::Degree),
            "rad" | "radian" | "radians" => Some(AngleUnit::Radian),
            _ => None,
        }
    }

    fn to_rad(self, v: f64) -> f64 {
        match self {
            AngleUnit::Degree => v.to_radians(),
            AngleUnit::Radian => v,
        }
    }

    fn show(self, rad: f64) -> String {
        match self {
            AngleUnit::Degree => format!("{} deg", crate::number::format_g(rad.to_degrees(), 6)),
            AngleUnit::Radian => format!("{} rad", crate::number::format_g(rad, 6)),
        }
    }
}

/// Joint values read from a pose file, radians (ratio for the hands), in the
/// order the file gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFile {
    pub values: Vec<(usize, f64)>,
}

/// Reads a TOML (`.toml`) or JSON (`.json`) pose file.
pub fn read_pose_file(path: &Path, robot: &Robot) -> Result<PoseFile, Error> {
    let text = crate::io::read_text(path, crate::io::MAX_DESCRIPTION_BYTES)?;
    let name = path.display().to_string();
    let is_json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if is_json { parse_json(&text, &name, robot) } else { parse_toml(&text, &name, robot) }
}

/// One entry of a pose file before validation: key, value, where they are.
struct Entry {
    key: String,
    value: Result<f64, String>,
    at: Location,
}

/// Parses a TOML pose file.
pub fn parse_toml(text: &str, file: &str, robot: &Robot) -> Result<PoseFile, Error> {
    let table: BTreeMap<toml::Spanned<String>, toml::Spanned<toml::Value>> =
        toml::from_str(text).map_err(|e| Error::toml(file, text, &e))?;
    let mut entries: Vec<Entry> = table
        .iter()
        .map(|(k, v)| Entry {
            key: k.get_ref().clone(),
            value: match v.get_ref() {
                toml::Value::Float(f) => Ok(*f),
                toml::Value::Integer(i) => Ok(*i as f64),
                toml::Value::String(s) => Err(format!("the string \"{s}\"")),
                other => Err(format!("a {}", other.type_str())),
            },
            at: Location::from_offset(file, text, k.span().start),
        })
        .collect();
    // Keep the file's order for error messages.
    entries.sort_by_key(|e| (e.at.line, e.at.column));
    let unit = match table.iter().find(|(k, _)| k.get_ref() == "unit") {
        Some((k, v)) => match v.get_ref().as_str().and_then(AngleUnit::parse) {
            Some(u) => Some(u),
            None => {
                return Err(Error::invalid(
                    Location::from_offset(file, text, k.span().start),
                    "`unit` must be \"deg\" or \"rad\"",
                ));
            }
        },
        None => None,
    };
    validate(entries, unit, file, robot)
}

/// Parses a JSON pose file (`{"unit": "deg", "LKneePitch": 95}`).
pub fn parse_json(text: &str, file: &str, robot: &Robot) -> Result<PoseFile, Error> {
    let map: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(text).map_err(|e| Error::json(file, &e))?;
    let locate = |key: &str| {
        let needle = format!("\"{key}\"");
        match text.find(&needle) {
            Some(offset) => Location::from_offset(file, text, offset),
            None => Location::file(file),
        }
    };
    let unit = match map.get("unit") {
        Some(v) => match v.as_str().and_then(AngleUnit::parse) {
            Some(u) => Some(u),
            None => return Err(Error::invalid(locate("unit"), "`unit` must be \"deg\" or \"rad\"")),
        },
        None => None,
    };
    let mut entries: Vec<Entry> = map
        .iter()
        .map(|(k, v)| Entry {
            key: k.clone(),
            value: match v {
                serde_json::Value::Number(n) => n.as_f64().ok_or_else(|| format!("the number {n}")),
                serde_json::Value::String(s) => Err(format!("the string \"{s}\"")),
                serde_json::Value::Bool(_) => Err("a boolean".into()),
                serde_json::Value::Null => Err("null".into()),
                serde_json::Value::Array(_) => Err("an array".into()),
                serde_json::Value::Object(_) => Err("an object".into()),
            },
            at: locate(k),
        })
        .collect();
    entries.sort_by_key(|e| (e.at.line, e.at.column));
    validate(entries, unit, file, robot)
}

fn validate(entries: Vec<Entry>, unit: Option<AngleUnit>, file: &str, robot: &Robot) -> Result<PoseFile, Error> {
    let Some(unit) = unit else {
        return Err(Error::invalid(
            Location::file(file),
            "missing `unit`; expected `unit = \"deg\"` or `unit = \"rad\"`",
        ));
    };
    let mut values = Vec::new();
    for entry in entries.into_iter().filter(|e| e.key != "unit") {
        let Some(index) = robot.joint_index(&entry.key) else {
            let hint = match nearest_joint(robot, &entry.key) {
                Some(name) => format!("; did you mean `{name}`?"),
                None => format!("; expected one of the {} joints of `{}`", robot.joints.len(), robot.name),
            };
            return Err(Error::invalid(entry.at, format!("unknown joint `{}`{hint}", entry.key)));
        };
        let joint = &robot.joints[index];
        let raw = entry.value.map_err(|what| {
            Error::invalid(entry.at.clone(), format!("`{}` must be a number, got {what}", entry.key))
        })?;
        if !raw.is_finite() {
            return Err(Error::invalid(entry.at, format!("`{}` must be a finite number, got {raw}", entry.key)));
        }
        let (value, shown, lo, hi) = match joint.unit {
            CurveUnit::Ratio => (
                raw,
                format!("{raw}"),
                format!("{}", joint.limits.lower),
                format!("{} (an opening ratio)", joint.limits.upper),
            ),
            CurveUnit::Radian => {
                let v = unit.to_rad(raw);
                (v, unit.show(v), unit.show(joint.limits.lower), unit.show(joint.limits.upper))
            }
        };
        if !joint.limits.contains(value) {
            return Err(Error::invalid(
                entry.at,
                format!("`{}` = {shown} is outside its limits {lo} .. {hi}", entry.key),
            ));
        }
        values.push((index, value));
    }
    Ok(PoseFile { values })
}

/// The joint name closest to `name` (case-insensitive edit distance <= 3).
fn nearest_joint<'r>(robot: &'r Robot, name: &str) -> Option<&'r str> {
    let lower = name.to_lowercase();
    robot
        .joints
        .iter()
        .map(|j| (edit_distance(&lower, &j.name.to_lowercase()), j.name.as_str()))
        .filter(|(d, _)| *d <= 3)
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| n)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_and_json_give_the_same_pose() {
        let robot = Robot::nao_v5();
        let t = parse_toml("unit = \"deg\"\nLKneePitch = 95\nLHipPitch = -80.5\n", "p.toml", &robot).unwrap();
        let j = parse_json("{\"unit\": \"deg\", \"LKneePitch\": 95, \"LHipPitch\": -80.5}", "p.json", &robot).unwrap();
        assert_eq!(t.values.len(), 2);
        let get = |p: &PoseFile, n: &str| p.values.iter().find(|(i, _)| robot.joints[*i].name == n).unwrap().1;
        assert_eq!(get(&t, "LKneePitch"), 95f64.to_radians());
        assert_eq!(get(&t, "LHipPitch"), get(&j, "LHipPitch"));
    }

    #[test]
    fn unknown_joint_names_the_line_and_a_suggestion() {
        let robot = Robot::nao_v5();
        let err = parse_toml("unit = \"deg\"\n\nLKneePich = 95\n", "p.toml", &robot).unwrap_err().to_string();
        assert_eq!(err, "p.toml:3:1: unknown joint `LKneePich`; did you mean `LKneePitch`?");
    }

    #[test]
    fn out_of_limit_values_name_the_limit() {
        let robot = Robot::nao_v5();
        let err =
            parse_json("{\n  \"unit\": \"deg\",\n  \"LKneePitch\": 130\n}", "p.json", &robot).unwrap_err().to_string();
        assert_eq!(err, "p.json:3:3: `LKneePitch` = 130 deg is outside its limits -5.29 deg .. 121.04 deg");
    }

    #[test]
    fn unit_is_required_and_checked() {
        let robot = Robot::nao_v5();
        let err = parse_toml("LKneePitch = 1.5\n", "p.toml", &robot).unwrap_err().to_string();
        assert!(err.starts_with("p.toml: missing `unit`"), "{err}");
        let err = parse_toml("unit = \"grad\"\n", "p.toml", &robot).unwrap_err().to_string();
        assert_eq!(err, "p.toml:1:1: `unit` must be \"deg\" or \"rad\"");
    }

    #[test]
    fn syntax_errors_carry_line_and_column() {
        let robot = Robot::nao_v5();
        let err = parse_toml("unit = \"deg\"\nLKneePitch = = 3\n", "p.toml", &robot).unwrap_err().to_string();
        assert!(err.starts_with("p.toml:2:"), "{err}");
        let err = parse_json("{\"unit\": \"deg\",\n \"LKneePitch\": }", "p.json", &robot).unwrap_err().to_string();
        assert!(err.starts_with("p.json:2:"), "{err}");
        let err = parse_toml("unit = \"deg\"\nLKneePitch = \"ninety\"\n", "p.toml", &robot).unwrap_err().to_string();
        assert_eq!(err, "p.toml:2:1: `LKneePitch` must be a number, got the string \"ninety\"");
    }
}
