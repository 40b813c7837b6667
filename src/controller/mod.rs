//! The runtime controller: what a generated script runs on the robot around
//! the plan's keyframes, as data the plan carries (docs/algorithm.md, "The
//! runtime controller").
//!
//! Open loop, a script hands the whole timeline to ALMotion
//! (`angleInterpolationBezier`) and hopes the world is the plan's. Closed
//! loop, the script drives every joint itself, once per ALMotion cycle, with
//! `setAngles`: the plan's value at the plan's own clock (the feedforward)
//! plus bounded corrections from the foot pressure sensors, the inertial
//! unit and the joint encoders. One command stream: a correction sent beside
//! a running `angleInterpolation*` task would not add to it
//! (../shared/docs/nao-runtime.md).
//!
//! * **Gates** ([`Gate`]): the plan's clock stops at a gate until its
//!   condition has held for a while (the torso where the plan expects it,
//!   the gyro calm, the CoP off the heels), at most [`Gate::max_wait_s`];
//!   then the phase after it plays, or the controller aborts.
//! * **Seat adaptation** ([`SeatAdaptation`]): before seat-off, a torso
//!   leaning further back than the plan expects means a seat lower than
//!   planned (or NAO seated differently); the controller estimates how much
//!   lower and moves the legs the way a plan for a lower seat would
//!   ([`SeatAdaptation::rad_per_m`], the difference of two plans).
//! * **Balance** ([`Balance`]): off the seat, the hips and ankles lean NAO
//!   forward while its torso is behind the plan or its CoP at the heels.
//! * **Pace** ([`Pace`]): the knees sag behind their command under NAO's
//!   weight, most with worn motors; the plan's clock slows, down to nearly
//!   a stop, while they lag, so that the hips and ankles wait for them.
//! * **Aborts** ([`Abort`]): before seat-off NAO sits back down along the
//!   plan, reversed; after it, it returns to the seat-off pose (a crouch
//!   with its CoM over the feet, above the seat). It never freezes with its
//!   weight on its heels.
//! * **Refusals** ([`Preflight`]): a hot leg motor or a low battery and
//!   nothing moves.
//!
//! [`runtime::Runtime`] is the controller itself, pure: a sensor reading in,
//! joint targets out. `stsc simulate` runs it against simulated sensors; the
//! generated Python runs the same logic (templates/python/controller.py.j2),
//! and `stsc simulate --run` checks that the two take the same decisions.

pub mod plan;
pub mod runtime;

use serde::{Deserialize, Serialize};

/// The controller of one plan (all times on the plan's clock, seconds;
/// angles radians; distances metres in front of the ankles).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Controller {
    /// How often the loop runs, s: ALMotion's cycle (20 ms on NAO V5,
    /// about 24 ms on NAO6).
    pub cycle_s: f64,
    /// `fractionMaxSpeed` of every `setAngles` call: the command moves at
    /// most this share of each joint's speed limit.
    pub speed_fraction: f64,
    /// Which of [`Controller::gates`] is the last before the hips leave the
    /// seat (the seat adaptation works before it, balance after it);
    /// `None` for a plan that never leaves the seat.
    pub seat_off_gate: Option<usize>,
    /// The foot pressure sensors' x in front of the ankles, m, in
    /// [`runtime::Reading::fsr_kg`]'s order.
    pub fsr_x_m: [f64; 8],
    /// When the plan ends, s.
    pub end_s: f64,
    /// The gates, in plan-time order.
    pub gates: Vec<Gate>,
    /// Position limits of the driven joints: commands are clamped to them.
    pub limits: Vec<JointLimits>,
    /// The torso pitch the plan expects (positive leaning forward, the
    /// sign of the inertial unit's `AngleY`), every [`Expected::every_s`]
    /// from 0, rad: the plan's poses with the soles flat on the floor.
    pub expected: Expected,
    pub seat: SeatAdaptation,
    pub balance: Balance,
    pub pace: Pace,
    pub abort: Abort,
    pub preflight: Preflight,
    /// After the plan's end: balance until the gyro (low-passed) stays
    /// under [`Controller::settle_gyro_rad_s`] for this long, s ...
    pub settle_calm_s: f64,
    pub settle_gyro_rad_s: f64,
    /// ... at most this long, s.
    pub settle_max_s: f64,
}

/// A joint's position limits, rad.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct JointLimits {
    pub joint: String,
    pub lower_rad: f64,
    pub upper_rad: f64,
}

/// A table on the plan's clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Expected {
    /// Spacing of the table, s.
    pub every_s: f64,
    /// Torso pitch, rad.
    pub torso_pitch_rad: Vec<f64>,
}

impl Expected {
    /// The table's value at plan time `t_s`, linearly interpolated (the
    /// ends held).
    pub fn at(&self, t_s: f64) -> f64 {
        table_at(&self.torso_pitch_rad, self.every_s, t_s)
    }
}

/// Linear interpolation in `values` spaced `every_s` from 0, ends held.
pub fn table_at(values: &[f64], every_s: f64, t_s: f64) -> f64 {
    let Some(&last) = values.last() else { return 0.0 };
    let x = t_s / every_s;
    if x.is_nan() || x <= 0.0 {
        return values[0];
    }
    let i = x.floor() as usize;
    if i + 1 >= values.len() {
        return last;
    }
    let f = x - i as f64;
    values[i] + f * (values[i + 1] - values[i])
}

/// A point where the plan's clock waits for the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Gate {
    /// `seat-off`, `stood`.
    pub name: String,
    /// Plan time of the gate, s.
    pub at_s: f64,
    /// The torso pitch (measured less expected) must lie in `[lo, hi]`,
    /// rad (negative: leaning further back than the plan).
    pub pitch_error_rad: [f64; 2],
    /// The gyro's pitch rate (low-passed) must stay within this, rad/s.
    pub max_gyro_rad_s: f64,
    /// The CoP the foot sensors measure must be at least this far in
    /// front of the ankles, m, once the feet carry [`Gate::min_feet_kg`];
    /// `None`: not judged.
    pub min_cop_x_m: Option<f64>,
    /// What the feet must carry for the CoP rule, kg (the sensors' unit).
    pub min_feet_kg: f64,
    /// The condition must hold this long, s.
    pub hold_s: f64,
    /// Longest wait, s; then [`Gate::on_timeout`].
    pub max_wait_s: f64,
    pub on_timeout: AbortKind,
    /// While the feet carry their load but the CoP stays behind
    /// [`Gate::min_cop_x_m`] (the CoM at the heels), the hips flex at this
    /// rate, rad/s, leaning the torso further over the feet, up to
    /// [`Gate::max_lean_rad`]; the lean fades out over the rest of the plan
    /// (0, controllers written before it: no lean).
    #[serde(default)]
    pub lean_rad_s: f64,
    /// The most the wait leans the hips, rad.
    #[serde(default)]
    pub max_lean_rad: f64,
}

/// What an abort does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum AbortKind {
    /// Back along the plan to its start: seated again (before seat-off).
    SitBack,
    /// Back along the plan to the seat-off gate: a crouch with the CoM over
    /// the feet and the hips just above the seat (after seat-off).
    Crouch,
}

impl AbortKind {
    pub fn name(self) -> &'static str {
        match self {
            AbortKind::SitBack => "sit-back",
            AbortKind::Crouch => "crouch",
        }
    }
}

/// The seat adaptation before seat-off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SeatAdaptation {
    /// The estimate (how much lower the seat is than planned, m) grows by
    /// this much per second per radian the torso leans back beyond
    /// [`SeatAdaptation::deadband_rad`], m/(s rad).
    pub gain_m_per_rad_s: f64,
    pub deadband_rad: f64,
    /// Largest estimate, m.
    pub max_m: f64,
    /// The estimate grows only while the feet carry at least this, kg: on
    /// a lower seat NAO rests back on its heels, while NAO seated deeper
    /// than planned leans back with its feet unloaded, and must not be
    /// taken for a lower seat (0, controllers written before it: always).
    #[serde(default)]
    pub min_feet_kg: f64,
    /// Per corrected joint: how much a plan for a seat one metre lower
    /// moves it, every [`SeatAdaptation::every_s`] of plan time, rad/m
    /// (the difference of the plan and one for a lower seat, divided by
    /// the height difference; it fades to 0 with the rise, as the two
    /// plans meet in the standing pose).
    pub every_s: f64,
    pub rad_per_m: Vec<JointTable>,
}

/// A joint's table on the plan's clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct JointTable {
    pub joint: String,
    pub values: Vec<f64>,
}

/// Balance off the seat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Balance {
    /// Hip pitch correction per radian of torso pitch error (leaning back:
    /// the hips flex), rad/rad ...
    pub hip_per_pitch: f64,
    /// ... and ankle pitch correction per metre the foot sensors' CoP is
    /// behind [`Balance::cop_rear_m`] (the heels: the shanks tilt forward),
    /// rad/m.
    pub ankle_per_cop_m: f64,
    /// The CoP the ankle correction keeps the sensors' CoP in front of, m.
    pub cop_rear_m: f64,
    /// Each correction moves at most this much per cycle, rad ...
    pub max_step_rad: f64,
    /// ... and at most this far from the plan, rad.
    pub max_rad: f64,
}

/// The plan's clock slows while the knees lag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Pace {
    /// The joints watched.
    pub joints: Vec<String>,
    /// The lag (intended less measured angle, low-passed with
    /// [`Pace::filter`] on the old value) below which the clock runs at
    /// full speed, rad ...
    pub lag_rad: f64,
    /// ... and it slows linearly to [`Pace::min_rate`] over this much more,
    /// rad.
    pub slow_over_rad: f64,
    pub min_rate: f64,
    pub filter: f64,
}

/// When to give up, and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Abort {
    /// After seat-off: the torso leaning back more than this beyond the
    /// plan, rad, ...
    pub pitch_back_rad: f64,
    /// ... for this long, s, aborts.
    pub hold_s: f64,
    /// How fast an abort plays the plan backwards, as a share of its speed.
    pub reverse_rate: f64,
}

/// What the script checks before anything moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Preflight {
    /// The joints whose motors must not be hot.
    pub motor_joints: Vec<String>,
    /// Refuse when a motor's temperature status is at least this (NAOqi:
    /// 0 normal, 1 hot, 2 very hot, 3 critically hot).
    pub refuse_status: u8,
    /// Refuse below this battery charge (0..1).
    pub min_battery: f64,
    /// Refuse when a driven joint (the hands aside) is further than this
    /// from the plan's start, rad (`None`: no such check; the script's
    /// `--preflight-tolerance`).
    pub max_start_error_rad: Option<f64>,
}

/// The chain of events the controller went through.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Event {
    /// Time since the controller started, s.
    pub time_s: f64,
    /// Plan time then, s.
    pub plan_s: f64,
    /// `gate-reached`, `gate-passed`, `abort`, `refused`, `plan-ended`,
    /// `settled`.
    pub kind: String,
    /// The gate or rule, and the values that decided it.
    pub detail: String,
}

/// How the controller ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Exit {
    /// The script's exit status: 0 the plan ran to its end, 3 an abort, 4
    /// refused before anything moved.
    pub status: u8,
    /// The script's one line.
    pub message: String,
}
