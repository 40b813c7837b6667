//! What NAO's sensors read in the simulation: ALMemory's foot pressure
//! sensors, inertial unit and joint encoders, with their range, lag and
//! noise (../shared/docs/nao-runtime.md).
//!
//! * **Foot pressure sensors**: each sole's floor force at its centre of
//!   pressure is shared among its four sensors bilinearly between their
//!   positions (the robot description's `LFsrFL` ... frames), so a CoP
//!   behind the rear sensors reads as at the rear sensors; each sensor
//!   reads at most [`FSR_MAX_N`]; values in kg, as NAOqi gives them.
//! * **Inertial unit**: the torso's roll and pitch against gravity
//!   (`AngleX`, `AngleY`, positive leaning forward) and the torso's angular
//!   velocity in its own frame (`GyroscopeX/Y/Z`).
//! * **Joint encoders**: every joint's measured angle.
//!
//! Every control period the true values are recorded; a read returns the
//! record [`SensorModel`]'s lag before, plus noise that depends only on the
//! run's seed, the record and the channel (so two readers that read the
//! same key at the same time get the same value, whatever else they read).

use std::collections::VecDeque;

use nalgebra::{Point3, Vector3};
use serde::Serialize;

use super::machine::Machine;
use crate::stability::GRAVITY_M_S2;

/// Largest force one foot pressure sensor reads, N (the sensors' range).
pub const FSR_MAX_N: f64 = 25.0;

/// How the sensors lag and how noisy they are.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SensorModel {
    /// Lag of the inertial unit (angles and gyro), s.
    pub imu_lag_s: f64,
    /// Lag of the foot pressure sensors and the joint encoders, s.
    pub fsr_lag_s: f64,
    /// Noise amplitudes (uniform, +-): torso angles, rad; gyro, rad/s; each
    /// foot pressure sensor, kg; encoders, rad.
    pub imu_noise_rad: f64,
    pub gyro_noise_rad_s: f64,
    pub fsr_noise_kg: f64,
    pub encoder_noise_rad: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for SensorModel {
    /// 20 ms lag of the inertial unit and 10 ms of the others (one and two
    /// DCM cycles); noise of 0.1 deg, 0.01 rad/s, 20 g and 0.05 deg.
    fn default() -> SensorModel {
        SensorModel {
            imu_lag_s: 0.02,
            fsr_lag_s: 0.01,
            imu_noise_rad: 0.1_f64.to_radians(),
            gyro_noise_rad_s: 0.01,
            fsr_noise_kg: 0.02,
            encoder_noise_rad: 0.05_f64.to_radians(),
            seed: 0,
        }
    }
}

/// One record of every sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Timeline time of the record, s.
    pub time_s: f64,
    /// Left FL, FR, RL, RR, right FL, FR, RL, RR, kg.
    pub fsr_kg: [f64; 8],
    /// `AngleX`, `AngleY`, rad.
    pub torso_angle_rad: [f64; 2],
    /// `GyroscopeX/Y/Z`, rad/s.
    pub gyro_rad_s: [f64; 3],
    /// Measured angle of every robot joint (the description's order), rad.
    pub joints_rad: Vec<f64>,
}

/// The sensor records of a run.
pub struct Sensors {
    model: SensorModel,
    period_s: f64,
    history: VecDeque<(u64, Snapshot)>,
    recorded: u64,
    /// The joint each robot joint reads from: its index in the machine's
    /// simulated joints, or its start value.
    source: Vec<Result<usize, f64>>,
    /// Per sole (left, right): the frames of its four sensors (link, x, y).
    fsr: [[(usize, f64, f64); 4]; 2],
}

/// Records kept (the longest lag is a fraction of this).
const KEEP: usize = 32;

impl Sensors {
    /// Sensors for the machine's robot; `start_rad` is every robot joint's
    /// value for joints that are not simulated.
    pub(crate) fn new(machine: &Machine<'_>, model: SensorModel, start_rad: &[f64]) -> Sensors {
        let robot = machine.robot;
        let source = (0..robot.joints.len())
            .map(|j| machine.model.joints.iter().position(|sj| sj.joint == j).ok_or(start_rad[j]))
            .collect();
        let frame = |name: &str| {
            robot
                .frames
                .iter()
                .find(|f| f.name == name)
                .map_or((robot.root, 0.0, 0.0), |f| (f.link, f.origin_m.x, f.origin_m.y))
        };
        let names = crate::controller::plan::FSR_FRAMES;
        let fsr = [
            [frame(names[0]), frame(names[1]), frame(names[2]), frame(names[3])],
            [frame(names[4]), frame(names[5]), frame(names[6]), frame(names[7])],
        ];
        Sensors { model, period_s: machine.period_s, history: VecDeque::with_capacity(KEEP), recorded: 0, source, fsr }
    }

    /// Records the sensors' true values after the machine's last period.
    pub(crate) fn record(&mut self, m: &Machine<'_>) {
        let robot = m.robot;
        let period = m.period_s;
        let mut fsr_kg = [0.0; 8];
        for side in 0..2 {
            let force = m.contacts.sole[side] / period;
            if force <= 0.0 {
                continue;
            }
            let moment = m.contacts.sole_moment_side[side];
            let cop = Point3::new(moment[0] / (force * period), moment[1] / (force * period), 0.0);
            let sensors = self.fsr[side];
            let ankle = m.poses[sensors[0].0];
            let local = ankle.inverse_transform_point(&cop);
            let (front, rear) = (0.5 * (sensors[0].1 + sensors[1].1), 0.5 * (sensors[2].1 + sensors[3].1));
            let u = ((local.x - rear) / (front - rear)).clamp(0.0, 1.0);
            let across = |a: (usize, f64, f64), b: (usize, f64, f64)| ((local.y - b.2) / (a.2 - b.2)).clamp(0.0, 1.0);
            let (vf, vr) = (across(sensors[0], sensors[1]), across(sensors[2], sensors[3]));
            let shares = [u * vf, u * (1.0 - vf), (1.0 - u) * vr, (1.0 - u) * (1.0 - vr)];
            for (k, share) in shares.iter().enumerate() {
                fsr_kg[4 * side + k] = (force * share).min(FSR_MAX_N) / GRAVITY_M_S2;
            }
        }
        // The torso against gravity (the floor may be tilted: gravity is).
        let [pitch, roll] = m.options.floor_tilt_rad;
        let tilt = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), roll)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), pitch);
        let torso = m.poses[robot.root].rotation;
        let level = tilt.inverse() * torso.to_rotation_matrix();
        let (ax, ay, _) = level.euler_angles();
        let omega_world = m.root_angular_velocity();
        let omega = torso.inverse_transform_vector(&omega_world);
        let joints_rad = self.source.iter().map(|s| s.map_or_else(|v| v, |k| m.states[k].0)).collect();
        let snapshot = Snapshot {
            time_s: m.end_s,
            fsr_kg,
            torso_angle_rad: [ax, ay],
            gyro_rad_s: [omega.x, omega.y, omega.z],
            joints_rad,
        };
        if self.history.len() == KEEP {
            self.history.pop_front();
        }
        self.history.push_back((self.recorded, snapshot));
        self.recorded += 1;
    }

    /// What the sensors read now: each group's record its lag ago, with
    /// noise; `None` before the first record.
    pub fn read(&self) -> Option<Snapshot> {
        let back = |lag: f64| ((lag / self.period_s).round() as usize).min(self.history.len().saturating_sub(1));
        let (imu_index, imu) = &self.history[self.history.len().checked_sub(1 + back(self.model.imu_lag_s))?];
        let (fsr_index, fsr) = &self.history[self.history.len() - 1 - back(self.model.fsr_lag_s)];
        let m = &self.model;
        let noise = |record: u64, channel: u64, amplitude: f64| amplitude * signed_unit(m.seed, record, channel);
        let mut out = fsr.clone();
        for (k, v) in out.fsr_kg.iter_mut().enumerate() {
            *v = (*v + noise(*fsr_index, k as u64, m.fsr_noise_kg)).max(0.0);
        }
        for (k, v) in out.joints_rad.iter_mut().enumerate() {
            *v += noise(*fsr_index, 100 + k as u64, m.encoder_noise_rad);
        }
        out.torso_angle_rad = [
            imu.torso_angle_rad[0] + noise(*imu_index, 8, m.imu_noise_rad),
            imu.torso_angle_rad[1] + noise(*imu_index, 9, m.imu_noise_rad),
        ];
        out.gyro_rad_s = [
            imu.gyro_rad_s[0] + noise(*imu_index, 10, m.gyro_noise_rad_s),
            imu.gyro_rad_s[1] + noise(*imu_index, 11, m.gyro_noise_rad_s),
            imu.gyro_rad_s[2] + noise(*imu_index, 12, m.gyro_noise_rad_s),
        ];
        out.time_s = fsr.time_s;
        Some(out)
    }
}

/// A number in [-1, 1) that depends only on its three arguments
/// (SplitMix64 of them).
fn signed_unit(seed: u64, record: u64, channel: u64) -> f64 {
    let mut z = seed ^ record.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ channel.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
}
