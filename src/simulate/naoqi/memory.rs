//! ALMemory's keys in the simulated NAO (../shared/docs/nao-runtime.md):
//!
//! | key | value |
//! |---|---|
//! | `Device/SubDeviceList/{L,R}Foot/FSR/{FrontLeft,FrontRight,RearLeft,RearRight}/Sensor/Value` | one foot pressure sensor, kg |
//! | `Device/SubDeviceList/{L,R}Foot/FSR/TotalWeight/Sensor/Value` | the foot's four sensors, kg |
//! | `Device/SubDeviceList/InertialSensor/{AngleX,AngleY}/Sensor/Value` | torso roll and pitch, rad |
//! | `Device/SubDeviceList/InertialSensor/{GyroscopeX,GyroscopeY,GyroscopeZ}/Sensor/Value` | torso rate, rad/s |
//! | `Device/SubDeviceList/<Joint>/Position/Sensor/Value` | measured angle, rad |
//! | `Device/SubDeviceList/<Joint>/Position/Actuator/Value` | ALMotion's command, rad |
//! | `Device/SubDeviceList/<Joint>/Hardness/Actuator/Value` | stiffness, 0..1 |
//! | `Device/SubDeviceList/<Joint>/Temperature/Sensor/Value` | motor temperature, deg C |
//! | `Device/SubDeviceList/<Joint>/Temperature/Sensor/Status` | 0 normal ... 3 critically hot |
//! | `Device/SubDeviceList/Battery/Charge/Sensor/Value` | battery charge, 0..1 |
//! | `footContact`, `leftFootContact`, `rightFootContact` | ALFsr: 1.0 when a foot carries [`CONTACT_KG`] |
//! | `leftFootTotalWeight`, `rightFootTotalWeight` | ALFsr: each foot's sensors, kg |
//!
//! Sensor values come from [`crate::simulate::sensors`] (lagged and noisy,
//! the same reading the runtime controller gets at that moment); keys the
//! script inserts (`insertData`) read back as inserted. Any other key is an
//! error, as NAOqi raises one.

use serde_json::{Value, json};

use super::SimulatedNao;
use super::almotion::{arg, short, text};
use super::services::{Fault, Reply};

/// ALFsr counts a foot in contact when its sensors read at least this, kg
/// (stsc's threshold; NAOqi does not publish its own).
pub const CONTACT_KG: f64 = 0.3;

const PREFIX: &str = "Device/SubDeviceList/";
const FSR_NAMES: [&str; 4] = ["FrontLeft", "FrontRight", "RearLeft", "RearRight"];

/// The ALMemory methods the simulated NAO has.
pub(crate) const METHODS: &[&str] = &["getData", "getListData", "insertData", "insertListData", "getDataListName"];

impl SimulatedNao<'_> {
    /// Answers `ALMemory.method(args)`.
    pub(crate) fn almemory(&mut self, name: &str, args: &[Value]) -> Result<Reply, Fault> {
        let call = format!("ALMemory.{name}");
        let method = call.as_str();
        let bad = |what: String| Fault::Error(format!("{method}: {what}"));
        match name {
            "getData" => {
                let key = text(arg(args, 0, method, "key")?, method, "the key")
                    .map_err(|_| bad("the key must be a string".into()))?;
                Ok(Reply::Value(self.memory_value(key).map_err(&bad)?))
            }
            "getListData" => {
                let keys = arg(args, 0, method, "keys")?
                    .as_array()
                    .ok_or_else(|| bad(format!("the keys must be a list of strings, got {}", short(&args[0]))))?;
                let mut out = Vec::with_capacity(keys.len());
                for k in keys {
                    let key = k.as_str().ok_or_else(|| bad(format!("each key must be a string, got {}", short(k))))?;
                    out.push(self.memory_value(key).map_err(&bad)?);
                }
                Ok(Reply::Value(Value::Array(out)))
            }
            "insertData" => {
                let key =
                    arg(args, 0, method, "key")?.as_str().ok_or_else(|| bad("the key must be a string".into()))?;
                let value = arg(args, 1, method, "value")?.clone();
                self.insert(key, value).map_err(&bad)?;
                Ok(Reply::Value(Value::Null))
            }
            "insertListData" => {
                let pairs = arg(args, 0, method, "list")?
                    .as_array()
                    .ok_or_else(|| bad("expected a list of [key, value]".into()))?;
                for p in pairs {
                    match p.as_array().map(Vec::as_slice) {
                        Some([Value::String(k), v]) => self.insert(k, v.clone()).map_err(&bad)?,
                        _ => return Err(bad(format!("expected [key, value], got {}", short(p)))),
                    }
                }
                Ok(Reply::Value(Value::Null))
            }
            "getDataListName" => {
                let mut names = self.device_keys();
                names.extend(self.services.memory.keys().cloned());
                Ok(Reply::Value(json!(names)))
            }
            _ => Err(Fault::Unsupported(call.clone())),
        }
    }

    fn insert(&mut self, key: &str, value: Value) -> Result<(), String> {
        if self.memory_value(key).is_ok() && !self.services.memory.contains_key(key) {
            return Err(format!("`{key}` is a sensor key; the simulated NAO does not let a script write it"));
        }
        self.services.memory.insert(key.to_string(), value);
        Ok(())
    }

    /// Every device and ALFsr key.
    fn device_keys(&self) -> Vec<String> {
        let mut keys = Vec::new();
        for foot in ["LFoot", "RFoot"] {
            for s in FSR_NAMES.iter().chain(&["TotalWeight"]) {
                keys.push(format!("{PREFIX}{foot}/FSR/{s}/Sensor/Value"));
            }
        }
        for s in ["AngleX", "AngleY", "GyroscopeX", "GyroscopeY", "GyroscopeZ"] {
            keys.push(format!("{PREFIX}InertialSensor/{s}/Sensor/Value"));
        }
        for j in &self.robot().joints {
            for s in ["Position/Sensor/Value", "Position/Actuator/Value", "Hardness/Actuator/Value"] {
                keys.push(format!("{PREFIX}{}/{s}", j.name));
            }
            if j.unit == crate::timeline::CurveUnit::Radian || j.name.ends_with("Hand") {
                keys.push(format!("{PREFIX}{}/Temperature/Sensor/Value", j.name));
                keys.push(format!("{PREFIX}{}/Temperature/Sensor/Status", j.name));
            }
        }
        keys.push(format!("{PREFIX}Battery/Charge/Sensor/Value"));
        for k in ["footContact", "leftFootContact", "rightFootContact", "leftFootTotalWeight", "rightFootTotalWeight"] {
            keys.push(k.to_string());
        }
        keys
    }

    /// The value of `key` now.
    fn memory_value(&self, key: &str) -> Result<Value, String> {
        if let Some(v) = self.services.memory.get(key) {
            return Ok(v.clone());
        }
        let unknown = || format!("stsc's simulated NAO has no ALMemory key `{key}`");
        let reading = || {
            self.reading()
                .ok_or_else(|| "no sensor reading yet (give `--settle` of at least one control period)".to_string())
        };
        let foot = |side: usize| -> Result<f64, String> { Ok(reading()?.fsr_kg[4 * side..4 * side + 4].iter().sum()) };
        match key {
            "leftFootTotalWeight" => return Ok(json!(foot(0)?)),
            "rightFootTotalWeight" => return Ok(json!(foot(1)?)),
            "leftFootContact" => return Ok(json!(contact(foot(0)?))),
            "rightFootContact" => return Ok(json!(contact(foot(1)?))),
            "footContact" => return Ok(json!(contact(foot(0)?.max(foot(1)?)))),
            _ => {}
        }
        let Some(device) = key.strip_prefix(PREFIX) else { return Err(unknown()) };
        let parts: Vec<&str> = device.split('/').collect();
        let t = self.now();
        match parts.as_slice() {
            [side @ ("LFoot" | "RFoot"), "FSR", which, "Sensor", "Value"] => {
                let s = usize::from(*side == "RFoot");
                let r = reading()?;
                if *which == "TotalWeight" {
                    return Ok(json!(r.fsr_kg[4 * s..4 * s + 4].iter().sum::<f64>()));
                }
                let k = FSR_NAMES.iter().position(|n| n == which).ok_or_else(unknown)?;
                Ok(json!(r.fsr_kg[4 * s + k]))
            }
            ["InertialSensor", which, "Sensor", "Value"] => {
                let r = reading()?;
                let v = match *which {
                    "AngleX" => r.torso_angle_rad[0],
                    "AngleY" => r.torso_angle_rad[1],
                    "GyroscopeX" => r.gyro_rad_s[0],
                    "GyroscopeY" => r.gyro_rad_s[1],
                    "GyroscopeZ" => r.gyro_rad_s[2],
                    _ => return Err(unknown()),
                };
                Ok(json!(v))
            }
            ["Battery", "Charge", "Sensor", "Value"] => Ok(json!(self.condition().battery)),
            [joint, rest @ ..] => {
                let j = self.robot().joint_index(joint).ok_or_else(unknown)?;
                match rest {
                    ["Position", "Sensor", "Value"] => Ok(json!(reading()?.joints_rad[j])),
                    ["Position", "Actuator", "Value"] => Ok(json!(self.motion.value(j, t))),
                    ["Hardness", "Actuator", "Value"] => Ok(json!(self.motion.stiffness(j, t))),
                    ["Temperature", "Sensor", "Value"] => Ok(json!(self.condition().motor(joint).1)),
                    ["Temperature", "Sensor", "Status"] => Ok(json!(self.condition().motor(joint).0)),
                    _ => Err(unknown()),
                }
            }
            _ => Err(unknown()),
        }
    }
}

fn contact(kg: f64) -> f64 {
    if kg >= CONTACT_KG { 1.0 } else { 0.0 }
}
