//! Choregraphe "Export to Python" writer (formats.md §2, §3.4, §7.1).
//!
//! [`write()`] turns a [`Timeline`] into the script Choregraphe 2.x writes
//! with "Export to Python": the header comment, `names`/`times`/`keys`
//! lists with one block per joint in alphabetical order, and a footer that
//! plays the lists on a robot. Two exports exist:
//!
//! * [`PythonExport::Bezier`]: keys `[value, [type, dt, dv], [type, dt, dv]]`
//!   for `ALMotion.angleInterpolationBezier(names, times, keys)`;
//! * [`PythonExport::Simplified`]: keys are plain values for
//!   `ALMotion.angleInterpolation(names, keys, times, True)` (keys before
//!   times); handles are not written, ALMotion interpolates on its own.
//!
//! Units: times in seconds from the start of the call, values in radians
//! (the 0..1 opening ratio for the hands), handle offsets in seconds and
//! in the curve's unit.
//!
//! Numbers go through [`crate::number`]: `%g` with 6 significant digits
//! ([`NumberStyle::G6`], Choregraphe 2.x) or `%.5f` ([`NumberStyle::Fixed5`],
//! older Choregraphe). Times and values are rounded to single precision
//! first, as Choregraphe computes them (formats.md §2.5); handle offsets are
//! printed from double precision. Lists are always written `[a, b]`: the
//! 1.x layout with a space after every `[` carries no information, so it
//! is read (see `crate::read::python`) but not written.
//!
//! The footer depends on [`Runtime`]: a NAOqi SDK (`ALProxy`) script, a qi
//! SDK (`qi.Session`) script, or no code at all. Both scripts parse `--ip`
//! (default `127.0.0.1`, the robot itself) and `--port` (default 9559), and
//! before moving anything they
//!
//! 1. turn off what would move the robot behind the motion's back
//!    (ALMotion's breathing and idle posture, Autonomous Life's
//!    `BackgroundMovement` and `BasicAwareness`; a robot without
//!    ALAutonomousLife is fine), turned back on when the script ends,
//!    whatever happened;
//! 2. with a [`Preflight`], compare the angles ALMotion measures with the
//!    motion's first key and refuse to move (exit status 4, one line naming
//!    the joint) when a joint is too far off, or, with an approach time,
//!    move there slowly first; with the [`Monitor`], also require both feet
//!    to carry load;
//! 3. ramp the stiffness of every joint the motion drives to 1 over 1 s,
//!    then play the motion.
//!
//! They are valid Python 2.7 and Python 3; [`box_script`] writes the same
//! safety code into a Choregraphe box.
//!
//! [`write()`] refuses timelines ALMotion would reject or play wrongly
//! (formats.md §3.4) with a [`PythonError`]; the same timeline always gives
//! the same bytes.

use minijinja::syntax::SyntaxConfig;
use minijinja::value::Serde;
use minijinja::{Environment, UndefinedBehavior, context};
use serde::Serialize;

use crate::number::{NumberStyle, f32_round, format_g};
use crate::timeline::{Curve, CurveUnit, Handle, Key, Timeline};

const HEADER: &str = include_str!("../../templates/python/header.py.j2");
const BLOCKS: &str = include_str!("../../templates/python/blocks.py.j2");
const FOOTER_RUN: &str = include_str!("../../templates/python/footer-run.py.j2");
const FOOTER_NONE: &str = include_str!("../../templates/python/footer-none.py.j2");
const MONITOR: &str = include_str!("../../templates/python/monitor.py.j2");
const SAFETY: &str = include_str!("../../templates/python/safety.py.j2");
const ARGUMENTS: &str = include_str!("../../templates/python/arguments.py.j2");
const BOX: &str = include_str!("../../templates/python/box.py.j2");

/// Slack on time comparisons, seconds: a first key may sit this far before
/// one frame, and handles may reach this far past their segment.
pub const TIME_TOLERANCE_S: f64 = 1e-9;

/// Which of Choregraphe's two Python exports to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PythonExport {
    /// `# Choregraphe bezier export in Python.`: keys with both handles.
    Bezier,
    /// `# Choregraphe simplified export in Python.`: plain key values.
    Simplified,
}

impl PythonExport {
    /// The word Choregraphe's header uses for this export.
    pub fn header_word(self) -> &'static str {
        match self {
            PythonExport::Bezier => "bezier",
            PythonExport::Simplified => "simplified",
        }
    }
}

/// What the generated script does after defining the lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Runtime {
    /// NAOqi Python SDK (Python 2.7, NAOqi 2.x): `from naoqi import ALProxy`
    /// and an `ALProxy("ALMotion", ip, port)`.
    Naoqi,
    /// qi Python SDK (Python 3, or NAOqi 2.5+ on the robot):
    /// `qi.Session()`, `session.service("ALMotion")`.
    Qi,
    /// The lists only, for pasting into a Choregraphe Python box.
    None,
}

/// The runtime monitor the scripts can carry (`stsc compile --monitor`):
/// the paper's CoP region controller (section III, Table 1) on NAO's foot
/// pressure sensors. While the motion plays, a CoP at the edge of loaded
/// feet stops the motion (ALMotion holds the pose reached) and the script
/// exits with status 3; after the motion, bounded ankle steps bring a Back
/// or Front CoP into the Middle region for `hold_s` seconds.
///
/// The FSRs only see the CoP between the rearmost and frontmost sensors
/// (-30 .. +70 mm of the ankle on NAO V5), inside the support polygon, so
/// "leaving the polygon" is detected as reaching those sensors.
#[derive(Debug, Clone, PartialEq)]
pub struct Monitor {
    /// ALMemory key and x position (m, in front of the ankle axes) of every
    /// foot pressure sensor.
    pub sensors: Vec<(String, f64)>,
    /// Table 1's Back/Middle and Middle/Front boundaries, m.
    pub regions_m: (f64, f64),
    /// Stop when the CoP is behind / in front of these, m.
    pub stop_back_m: f64,
    pub stop_front_m: f64,
    /// The feet count as carrying the robot above this summed reading, kg.
    pub loaded_kg: f64,
    /// Ankle step per m of CoP outside the Middle region, rad/m.
    pub gain_rad_per_m: f64,
    /// Largest ankle step per control period, rad.
    pub max_step_rad: f64,
    /// Largest total ankle correction, rad.
    pub max_total_rad: f64,
    /// Control period, s.
    pub period_s: f64,
    /// How long to balance after the motion, s (the script's `--hold`).
    pub hold_s: f64,
    /// ALMemory keys of the left and right feet's total weight, kg.
    pub feet_keys: [String; 2],
    /// Before the motion each foot must carry at least this, kg: half the
    /// mass of the links below its knee, which a foot resting on the floor
    /// carries whatever the rest of the robot leans on.
    pub foot_loaded_kg: f64,
}

impl Monitor {
    /// The monitor for `robot`'s foot pressure sensors (frames `LFsrFL` ..
    /// `RFsrRR`), with Table 1's `regions_m`; `None` if the description has
    /// no such frames or no `LKneePitch` and `RKneePitch`.
    pub fn for_robot(robot: &crate::robot::Robot, regions_m: (f64, f64), hold_s: f64) -> Option<Monitor> {
        let mut sensors = Vec::new();
        for (side, foot) in [("L", "LFoot"), ("R", "RFoot")] {
            for (short, long) in [("FL", "FrontLeft"), ("FR", "FrontRight"), ("RL", "RearLeft"), ("RR", "RearRight")] {
                let frame = robot.frames.iter().find(|f| f.name == format!("{side}Fsr{short}"))?;
                sensors.push((format!("Device/SubDeviceList/{foot}/FSR/{long}/Sensor/Value"), frame.origin_m.x));
            }
        }
        let below_knee = |knee: &str| -> Option<f64> {
            let mut links = vec![robot.joint(knee)?.child];
            let mut mass_kg = 0.0;
            while let Some(link) = links.pop() {
                mass_kg += robot.links[link].mass_kg;
                links.extend(robot.joints.iter().filter(|j| j.parent == link).map(|j| j.child));
            }
            Some(mass_kg)
        };
        let foot_loaded_kg = 0.5 * below_knee("LKneePitch")?.min(below_knee("RKneePitch")?);
        let rear = sensors.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
        let front = sensors.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
        Some(Monitor {
            sensors,
            regions_m,
            stop_back_m: rear + 0.005,
            stop_front_m: front - 0.005,
            loaded_kg: 0.6 * robot.total_mass_kg(),
            gain_rad_per_m: 0.5,
            max_step_rad: 0.005,
            max_total_rad: 0.05,
            period_s: 0.05,
            hold_s,
            feet_keys: ["LFoot", "RFoot"]
                .map(|foot| format!("Device/SubDeviceList/{foot}/FSR/TotalWeight/Sensor/Value")),
            foot_loaded_kg,
        })
    }
}

/// Share of each joint's maximum speed (`velocity_rad_s` in the robot
/// description) that a script's approach to the start pose may use: a knee
/// of NAO V5 moves at most 0.64 rad/s (37 deg/s), so a robot 90 degrees
/// away from the start pose takes 2.5 s to get there.
pub const APPROACH_SPEED_FRACTION: f64 = 0.1;

/// The preflight tolerance scripts use unless told otherwise, degrees.
pub const DEFAULT_PREFLIGHT_TOLERANCE_DEG: f64 = 5.0;

/// The check a script makes before moving (`--preflight-tolerance`,
/// `--approach`; `--no-preflight` leaves it out): the angle ALMotion
/// measures for every driven joint but the hands must be within
/// `tolerance_rad` of the motion's first key, else the script refuses to
/// move, or with `approach_s` first moves the robot there with
/// `angleInterpolation`, over at least `approach_s` and no joint faster
/// than its safe speed. The hands are skipped: their opening changes
/// neither the balance nor where the robot sits.
#[derive(Debug, Clone, PartialEq)]
pub struct Preflight {
    /// Largest distance between a measured angle and the first key, rad.
    pub tolerance_rad: f64,
    /// Instead of refusing, approach the start pose over at least this, s.
    pub approach_s: Option<f64>,
    /// Fastest each joint approaches the start pose, rad/s (joint, speed).
    pub safe_speeds_rad_s: Vec<(String, f64)>,
    /// What a refusal asks the user to do, e.g. `seat NAO as the plan
    /// assumes` (printable ASCII without quotes or backslashes).
    pub hint: String,
}

impl Preflight {
    /// The preflight for `robot`: safe speeds of [`APPROACH_SPEED_FRACTION`]
    /// of each joint's `velocity_rad_s`.
    pub fn for_robot(robot: &crate::robot::Robot, tolerance_rad: f64, approach_s: Option<f64>) -> Preflight {
        let safe_speeds_rad_s = robot
            .joints
            .iter()
            .filter(|j| j.unit != CurveUnit::Ratio)
            .map(|j| (j.name.clone(), APPROACH_SPEED_FRACTION * j.velocity_rad_s))
            .collect();
        Preflight { tolerance_rad, approach_s, safe_speeds_rad_s, hint: "put NAO in the motion's start pose".into() }
    }
}

/// How [`write()`] writes a timeline.
#[derive(Debug, Clone, PartialEq)]
pub struct PythonOptions {
    /// Bezier (with handles) or simplified (values only).
    pub export: PythonExport,
    /// How every number is printed: `%g` (Choregraphe 2.x) or `%.5f`.
    pub numbers: NumberStyle,
    /// What the script does after defining the lists.
    pub runtime: Runtime,
    /// Provenance lines, written as `# ...` comments after the header (and
    /// after the import line). Line breaks inside an entry start a new
    /// comment line; characters outside printable ASCII are written as
    /// `\u{...}` escapes, because Python 2 refuses non-ASCII source text
    /// without an encoding declaration.
    pub comments: Vec<String>,
    /// The runtime monitor, for the `naoqi` and `qi` runtimes.
    pub monitor: Option<Monitor>,
    /// The check before moving, for the `naoqi` and `qi` runtimes (`None`:
    /// the scripts start from whatever pose the robot is in).
    pub preflight: Option<Preflight>,
}

impl Default for PythonOptions {
    /// A Bezier export with `%g` numbers and the NAOqi footer, as
    /// Choregraphe 2.x writes it.
    fn default() -> PythonOptions {
        PythonOptions {
            export: PythonExport::Bezier,
            numbers: NumberStyle::G6,
            runtime: Runtime::Naoqi,
            comments: Vec::new(),
            monitor: None,
            preflight: None,
        }
    }
}

/// Why a timeline cannot be written as a Python export. Key indices are
/// 0-based (`keys[i]` in the generated lists); times are seconds.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PythonError {
    #[error("the timeline has a frame rate of 0; expected a positive fps")]
    ZeroFps,
    #[error("the timeline has no unmuted curve; expected at least one curve to export")]
    NoCurves,
    #[error("joint name {0:?} cannot be written to Python; expected ASCII letters, digits and `_` only")]
    BadJointName(String),
    #[error("joint `{0}` has two unmuted curves; expected at most one curve per joint")]
    DuplicateJoint(String),
    #[error("joint `{joint}` has no keys; expected at least one key per exported curve")]
    EmptyCurve { joint: String },
    #[error("joint `{joint}`, keys[{index}]: the {what} is {value}; expected a finite number")]
    NotFinite { joint: String, index: usize, what: &'static str, value: f64 },
    #[error(
        "joint `{joint}`, keys[{index}]: time {time_s} s is not after the previous key's {previous_s} s; \
         expected strictly increasing times"
    )]
    TimesNotIncreasing { joint: String, index: usize, time_s: f64, previous_s: f64 },
    #[error(
        "joint `{joint}`, keys[0]: the first key is at {time_s} s; expected at least one frame \
         ({min_s} s at {fps} fps) after the start, ALMotion needs a segment of positive length to reach it"
    )]
    FirstKeyTooEarly { joint: String, time_s: f64, min_s: f64, fps: u32 },
    #[error(
        "joint `{joint}`, keys[{index}]: printed as {text}, time {time_s} s is not after the previous key's; \
         expected times that stay distinct at this number style's precision"
    )]
    TimesCollapse { joint: String, index: usize, time_s: f64, text: String },
    #[error("joint `{joint}`, keys[{index}]: hand opening {value}; expected a ratio in 0..1")]
    HandOutOfRange { joint: String, index: usize, value: f64 },
    #[error(
        "joint `{joint}`, keys[{index}]: the {side} handle's dt is {dt_s} s; expected {min_s} to {max_s} s \
         (within its segment), so that ALMotion's time axis stays monotonic"
    )]
    HandleOutOfRange { joint: String, index: usize, side: &'static str, dt_s: f64, min_s: f64, max_s: f64 },
    #[error(
        "joint `{joint}`, keys[{index}] to keys[{next}]: the handles reach {sum_s} s into a {d_s} s segment; \
         expected |dt_left| + dt_right at most the segment's duration, so that ALMotion's time axis stays monotonic"
    )]
    HandlesOverlap { joint: String, index: usize, next: usize, sum_s: f64, d_s: f64 },
    #[error(
        "joint `{0}` has no safe approach speed for the preflight: the robot description has no such joint; \
         expected a description that has it (`--robot`), or `--no-preflight`"
    )]
    NoSafeSpeed(String),
    #[error(
        "the preflight hint {0:?} cannot be written to Python; expected printable ASCII without quotes or backslashes"
    )]
    BadHint(String),
    #[error("internal error while rendering the Python template: {0}")]
    Template(String),
}

impl From<PythonError> for crate::error::Error {
    fn from(err: PythonError) -> crate::error::Error {
        crate::error::Error::Invalid { location: None, message: err.to_string() }
    }
}

impl From<minijinja::Error> for PythonError {
    fn from(err: minijinja::Error) -> PythonError {
        PythonError::Template(crate::error::one_line(&err.to_string()))
    }
}

/// One joint's block, its numbers already formatted.
#[derive(Debug, Serialize)]
struct Block<'a> {
    name: &'a str,
    /// The items of the times list, without brackets.
    times: String,
    /// The items of the keys list, without brackets.
    keys: String,
}

/// Writes `timeline` as a Choregraphe Python export.
///
/// Unmuted curves are written in alphabetical order of joint name (the
/// order Choregraphe 2.x writes); muted curves are left out. Fails, without
/// writing anything, on a timeline that breaks a constraint of
/// formats.md §3.4 (see [`PythonError`]).
pub fn write(timeline: &Timeline, options: &PythonOptions) -> Result<String, PythonError> {
    let curves = validate(timeline, options.export)?;
    let blocks =
        curves.iter().map(|c| format_block(c, options.numbers, options.export)).collect::<Result<Vec<_>, _>>()?;
    let comments: Vec<String> = options.comments.iter().flat_map(|c| comment_lines(c)).collect();

    let env = environment()?;
    let simplified = options.export == PythonExport::Simplified;
    let mut out = env.get_template("header")?.render(context! {
        export => options.export.header_word(),
        import_naoqi => options.runtime == Runtime::Naoqi,
        comments => comments,
    })?;
    out.push_str(&env.get_template("blocks")?.render(context! { blocks => Serde(&blocks) })?);
    if options.runtime == Runtime::None {
        out.push_str(&env.get_template("footer-none")?.render(context! { simplified => simplified })?);
        return Ok(out);
    }
    let joints: Vec<&str> = curves.iter().map(|c| c.joint.as_str()).collect();
    let preflight = options.preflight.as_ref();
    out.push_str(&render_safety(&env, preflight, &joints)?);
    let monitor = options.monitor.as_ref();
    if let Some(m) = monitor {
        let f = |x: f64| format_g(x, 6);
        #[derive(Serialize)]
        struct Sensor<'a> {
            key: &'a str,
        }
        let sensors: Vec<Sensor<'_>> = m.sensors.iter().map(|(key, _)| Sensor { key }).collect();
        let plain = |k: &str| k.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'/');
        if let Some(key) = m.sensors.iter().map(|(k, _)| k).chain(&m.feet_keys).find(|k| !plain(k)) {
            return Err(PythonError::Template(format!("monitor sensor key {key:?} is not a plain ALMemory key")));
        }
        out.push_str(&env.get_template("monitor")?.render(context! {
            sensors => Serde(&sensors),
            sensors_x => m.sensors.iter().map(|(_, x)| f(*x)).collect::<Vec<_>>().join(", "),
            back => f(m.regions_m.0),
            front => f(m.regions_m.1),
            stop_back => f(m.stop_back_m),
            stop_front => f(m.stop_front_m),
            loaded => f(m.loaded_kg),
            gain => f(m.gain_rad_per_m),
            max_step => f(m.max_step_rad),
            max_total => f(m.max_total_rad),
            period => f(m.period_s),
            feet_keys => m.feet_keys.to_vec(),
            foot_loaded => f(m.foot_loaded_kg),
        })?);
    }
    let approach = preflight.and_then(|p| p.approach_s).map(|s| format_g(s, 6));
    let arguments = env.get_template("arguments")?.render(context! {
        monitor => monitor.is_some(),
        hold => monitor.map(|m| format_g(m.hold_s, 6)),
        preflight => preflight.is_some(),
        tolerance_deg => preflight.map(|p| format_g(p.tolerance_rad.to_degrees(), 6)),
        approach => approach.clone().unwrap_or_else(|| "None".into()),
        approach_default => approach.map_or_else(|| "refuse".to_string(), |s| format!("{s} s")),
        speed_percent => format_g(APPROACH_SPEED_FRACTION * 100.0, 6),
        hint => preflight.map(|p| p.hint.as_str()),
    })?;
    // The motion call without its closing parenthesis (the qi runtime adds
    // `_async=True` to it).
    let call = match options.export {
        PythonExport::Bezier => "angleInterpolationBezier(names, times, keys",
        PythonExport::Simplified => "angleInterpolation(names, keys, times, True",
    };
    out.push_str(&env.get_template("footer-run")?.render(context! {
        qi => options.runtime == Runtime::Qi,
        call => call,
        monitor => monitor.is_some(),
        arguments => arguments,
    })?);
    Ok(out)
}

/// The code every runtime script and box runs before moving: quiet the
/// robot, and with `preflight` the check of the start pose, with the safe
/// speeds of `joints` (hands excepted).
fn render_safety(env: &Environment<'_>, preflight: Option<&Preflight>, joints: &[&str]) -> Result<String, PythonError> {
    #[derive(Serialize)]
    struct Speed<'a> {
        name: &'a str,
        speed: String,
    }
    let mut speeds = Vec::new();
    if let Some(p) = preflight {
        if !p.hint.bytes().all(|b| (b' '..=b'~').contains(&b) && b != b'"' && b != b'\\') {
            return Err(PythonError::BadHint(p.hint.clone()));
        }
        for joint in joints.iter().filter(|j| !matches!(**j, "LHand" | "RHand")) {
            let (_, speed) = p
                .safe_speeds_rad_s
                .iter()
                .find(|(name, _)| name == joint)
                .ok_or_else(|| PythonError::NoSafeSpeed(joint.to_string()))?;
            if !(speed.is_finite() && *speed > 0.0) {
                return Err(PythonError::NoSafeSpeed(joint.to_string()));
            }
            speeds.push(Speed { name: joint, speed: format_g(*speed, 6) });
        }
    }
    Ok(env.get_template("safety")?.render(context! {
        preflight => preflight.is_some(),
        speeds => Serde(&speeds),
        speed_percent => format_g(APPROACH_SPEED_FRACTION * 100.0, 6),
    })?)
}

/// One chair's plan in a Choregraphe box script ([`box_script`]).
#[derive(Debug, Clone)]
pub struct BoxPlan<'a> {
    /// Seat height the plan was compiled for, cm.
    pub chair_height_cm: f64,
    pub timeline: &'a Timeline,
    /// What stsc said about the plan ([`super::plan_notes`]), one line each.
    pub notes: &'a [String],
    /// Why the plan failed its check, if it did: the box never plays it
    /// (its timeline may then be empty: the plan left out).
    pub check_failed: Option<&'a str>,
}

/// The script of a Choregraphe box that plays the plan for the nearest
/// chair ([`super::chair_box`] writes the box around it).
#[derive(Debug, Clone)]
pub struct BoxScript<'a> {
    /// Comment lines at the top of the script (no `#`).
    pub comments: &'a [String],
    /// The plans, in increasing chair height.
    pub plans: &'a [BoxPlan<'a>],
    /// How the plans' numbers are printed.
    pub numbers: NumberStyle,
    /// Safe speeds and the refusal's hint (the tolerance and the approach
    /// time are box parameters).
    pub preflight: &'a Preflight,
}

/// Writes a box script (Python 2.7 and 3, NAOqi 2.x's box conventions:
/// `class MyClass(GeneratedClass)`, `onLoad`, `onUnload`,
/// `onInput_onStart`, `onInput_onStop`, parameters read with
/// `getParameter`, outputs `success()` and `failure(message)`). On start it
/// reads the chair height parameter and picks the plan for the nearest
/// chair (the lower one on a tie); a height outside the plans' range goes
/// to `failure` with a message and nothing moves. Otherwise it quiets the
/// robot and runs the preflight (the `Preflight` parameter: `check`
/// refuses a robot out of its start pose, `approach` moves it there first,
/// `off` skips it) as the runtime scripts do, then plays the plan with
/// `ALMotion.angleInterpolationBezier`.
pub fn box_script(b: &BoxScript<'_>) -> Result<String, PythonError> {
    use super::chair_box::{APPROACH_PARAMETER, HEIGHT_PARAMETER, PREFLIGHT_PARAMETER, TOLERANCE_PARAMETER};
    #[derive(Serialize)]
    struct Plan<'a> {
        height: String,
        notes: Vec<String>,
        blocks: Vec<Block<'a>>,
        failed: Option<String>,
    }
    if b.plans.is_empty() {
        return Err(PythonError::Template("a box needs at least one plan".into()));
    }
    let env = environment()?;
    let mut plans = Vec::with_capacity(b.plans.len());
    let mut joints: Vec<&str> = Vec::new();
    for (i, plan) in b.plans.iter().enumerate() {
        if !plan.chair_height_cm.is_finite() || (i > 0 && plan.chair_height_cm <= b.plans[i - 1].chair_height_cm) {
            return Err(PythonError::Template("the box's plans must have increasing, finite chair heights".into()));
        }
        let left_out = plan.check_failed.is_some() && plan.timeline.curves.is_empty();
        let curves = if left_out { Vec::new() } else { validate(plan.timeline, PythonExport::Bezier)? };
        joints.extend(curves.iter().map(|c| c.joint.as_str()));
        let blocks =
            curves.iter().map(|c| format_block(c, b.numbers, PythonExport::Bezier)).collect::<Result<Vec<_>, _>>()?;
        let notes = plan.notes.iter().flat_map(|n| comment_lines(n)).collect();
        // The failure text goes into a Python string literal.
        let failed = plan.check_failed.map(python_string);
        plans.push(Plan { height: format_g(plan.chair_height_cm, 6), notes, blocks, failed });
    }
    joints.sort_unstable();
    joints.dedup();
    let mut out = env.get_template("box")?.render(context! {
        comments => b.comments.iter().flat_map(|c| comment_lines(c)).collect::<Vec<_>>(),
        plans => Serde(&plans),
        safety => render_safety(&env, Some(b.preflight), &joints)?,
        hint => b.preflight.hint.as_str(),
        height_parameter => HEIGHT_PARAMETER,
        preflight_parameter => PREFLIGHT_PARAMETER,
        tolerance_parameter => TOLERANCE_PARAMETER,
        approach_parameter => APPROACH_PARAMETER,
    })?;
    if !out.ends_with('\n') {
        out.push('\n');
    }
    Ok(out)
}

/// `text` as a double-quoted Python string literal of printable ASCII.
fn python_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c == ' ' || c.is_ascii_graphic() => out.push(c),
            _ => out.push('?'),
        }
    }
    out.push('"');
    out
}

fn environment() -> Result<Environment<'static>, PythonError> {
    let mut env = Environment::new();
    env.set_syntax(SyntaxConfig::builder().trim_blocks(true).lstrip_blocks(true).keep_trailing_newline(true).build()?);
    env.set_undefined_behavior(UndefinedBehavior::Strict);
    env.add_template("header", HEADER)?;
    env.add_template("blocks", BLOCKS)?;
    env.add_template("footer-run", FOOTER_RUN)?;
    env.add_template("footer-none", FOOTER_NONE)?;
    env.add_template("monitor", MONITOR)?;
    env.add_template("safety", SAFETY)?;
    env.add_template("arguments", ARGUMENTS)?;
    env.add_template("box", BOX)?;
    Ok(env)
}

/// The unmuted curves in writing order, once every check has passed.
fn validate(timeline: &Timeline, export: PythonExport) -> Result<Vec<&Curve>, PythonError> {
    if timeline.fps == 0 {
        return Err(PythonError::ZeroFps);
    }
    let mut curves: Vec<&Curve> = timeline.curves.iter().filter(|c| !c.muted).collect();
    if curves.is_empty() {
        return Err(PythonError::NoCurves);
    }
    curves.sort_by(|a, b| a.joint.cmp(&b.joint));
    for curve in &curves {
        check_joint_name(&curve.joint)?;
    }
    if let Some(pair) = curves.windows(2).find(|p| p[0].joint == p[1].joint) {
        return Err(PythonError::DuplicateJoint(pair[0].joint.clone()));
    }
    let one_frame_s = 1.0 / f64::from(timeline.fps);
    for curve in &curves {
        check_keys(curve, export, one_frame_s, timeline.fps)?;
        if export == PythonExport::Bezier {
            check_handles(curve)?;
        }
    }
    Ok(curves)
}

/// A joint name goes between double quotes in the script: allow only what
/// NAOqi joint names use, so that no name can change the program.
fn check_joint_name(name: &str) -> Result<(), PythonError> {
    let ok = !name.is_empty() && name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_');
    if ok { Ok(()) } else { Err(PythonError::BadJointName(name.to_string())) }
}

fn check_keys(curve: &Curve, export: PythonExport, one_frame_s: f64, fps: u32) -> Result<(), PythonError> {
    let joint = || curve.joint.clone();
    if curve.keys.is_empty() {
        return Err(PythonError::EmptyCurve { joint: joint() });
    }
    for (index, key) in curve.keys.iter().enumerate() {
        let mut numbers = vec![("time", key.time_s), ("value", key.value)];
        if export == PythonExport::Bezier {
            numbers.extend([
                ("left handle's dt", key.left.dt_s),
                ("left handle's dv", key.left.dv),
                ("right handle's dt", key.right.dt_s),
                ("right handle's dv", key.right.dv),
            ]);
        }
        if let Some((what, value)) = numbers.into_iter().find(|(_, v)| !v.is_finite()) {
            return Err(PythonError::NotFinite { joint: joint(), index, what, value });
        }
        if curve.unit == CurveUnit::Ratio && !(0.0..=1.0).contains(&key.value) {
            return Err(PythonError::HandOutOfRange { joint: joint(), index, value: key.value });
        }
        if index == 0 {
            if key.time_s < one_frame_s - TIME_TOLERANCE_S {
                return Err(PythonError::FirstKeyTooEarly {
                    joint: joint(),
                    time_s: key.time_s,
                    min_s: one_frame_s,
                    fps,
                });
            }
        } else {
            let previous_s = curve.keys[index - 1].time_s;
            if key.time_s <= previous_s {
                return Err(PythonError::TimesNotIncreasing { joint: joint(), index, time_s: key.time_s, previous_s });
            }
        }
    }
    Ok(())
}

/// The monotonic time axis condition of formats.md §3.4. The first key's
/// left handle shapes the segment from the call (time 0) to the first key.
fn check_handles(curve: &Curve) -> Result<(), PythonError> {
    let keys = &curve.keys;
    let out_of_range = |index: usize, side: &'static str, dt_s: f64, min_s: f64, max_s: f64| {
        PythonError::HandleOutOfRange { joint: curve.joint.clone(), index, side, dt_s, min_s, max_s }
    };
    // Each handle within its own segment first, then the pairs that share
    // a segment.
    for (index, key) in keys.iter().enumerate() {
        let before_s = if index == 0 { key.time_s } else { key.time_s - keys[index - 1].time_s };
        if key.left.dt_s > TIME_TOLERANCE_S || key.left.dt_s < -before_s - TIME_TOLERANCE_S {
            return Err(out_of_range(index, "left", key.left.dt_s, -before_s, 0.0));
        }
        // The last key's right handle shapes nothing; it only must not point
        // backwards.
        let after_s = keys.get(index + 1).map_or(f64::INFINITY, |next| next.time_s - key.time_s);
        if key.right.dt_s < -TIME_TOLERANCE_S || key.right.dt_s > after_s + TIME_TOLERANCE_S {
            return Err(out_of_range(index, "right", key.right.dt_s, 0.0, after_s));
        }
    }
    for (index, pair) in keys.windows(2).enumerate() {
        let d_s = pair[1].time_s - pair[0].time_s;
        let sum_s = pair[0].right.dt_s - pair[1].left.dt_s;
        if sum_s > d_s + TIME_TOLERANCE_S {
            return Err(PythonError::HandlesOverlap { joint: curve.joint.clone(), index, next: index + 1, sum_s, d_s });
        }
    }
    Ok(())
}

fn format_block(curve: &Curve, style: NumberStyle, export: PythonExport) -> Result<Block<'_>, PythonError> {
    let mut times = Vec::with_capacity(curve.keys.len());
    let mut previous: Option<f64> = None;
    for (index, key) in curve.keys.iter().enumerate() {
        let text = style.format(f32_round(key.time_s));
        // ALMotion gets the printed number: it too must increase, and the
        // first one must stay positive.
        let printed: f64 = text.parse().map_err(|_| PythonError::Template(format!("unparsable number {text}")))?;
        if printed <= previous.unwrap_or(0.0) {
            return Err(PythonError::TimesCollapse { joint: curve.joint.clone(), index, time_s: key.time_s, text });
        }
        previous = Some(printed);
        times.push(text);
    }
    let keys: Vec<String> = match export {
        PythonExport::Bezier => curve.keys.iter().map(|k| bezier_key(k, style)).collect(),
        PythonExport::Simplified => curve.keys.iter().map(|k| style.format(f32_round(k.value))).collect(),
    };
    Ok(Block { name: &curve.joint, times: times.join(", "), keys: keys.join(", ") })
}

fn bezier_key(key: &Key, style: NumberStyle) -> String {
    let handle = |h: &Handle| format!("[{}, {}, {}]", h.interpolation.code(), style.format(h.dt_s), style.format(h.dv));
    format!("[{}, {}, {}]", style.format(f32_round(key.value)), handle(&key.left), handle(&key.right))
}

/// One provenance entry as `#` comment lines: printable ASCII kept, other
/// characters escaped, line breaks starting new lines.
fn comment_lines(entry: &str) -> Vec<String> {
    let normalised = entry.replace("\r\n", "\n").replace('\r', "\n");
    normalised
        .split('\n')
        .map(|line| {
            let mut text = String::with_capacity(line.len());
            for c in line.chars() {
                if c == ' ' || c.is_ascii_graphic() {
                    text.push(c);
                } else {
                    text.push_str(&format!("\\u{{{:x}}}", u32::from(c)));
                }
            }
            let text = text.trim_end();
            if text.is_empty() { "#".to_string() } else { format!("# {text}") }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeline::Interpolation;

    fn key(time_s: f64, value: f64) -> Key {
        Key {
            time_s,
            value,
            left: Handle::flat(Interpolation::Bezier, 0.0),
            right: Handle::flat(Interpolation::Bezier, 0.0),
        }
    }

    /// A curve with handles at one third of each neighbouring interval, the
    /// first key's left handle reaching back to time 0.
    fn curve(joint: &str, points: &[(f64, f64)]) -> Curve {
        let mut keys: Vec<Key> = points.iter().map(|&(t, v)| key(t, v)).collect();
        for i in 0..keys.len() {
            let before = if i == 0 { keys[0].time_s } else { keys[i].time_s - keys[i - 1].time_s };
            keys[i].left.dt_s = -before / 3.0;
            if i + 1 < keys.len() {
                keys[i].right.dt_s = (keys[i + 1].time_s - keys[i].time_s) / 3.0;
            }
        }
        let unit = if joint.ends_with("Hand") { CurveUnit::Ratio } else { CurveUnit::Radian };
        Curve { joint: joint.into(), unit, muted: false, keys }
    }

    fn timeline(curves: Vec<Curve>) -> Timeline {
        Timeline { fps: 25, start_frame: 0, curves }
    }

    fn options(export: PythonExport, numbers: NumberStyle, runtime: Runtime) -> PythonOptions {
        PythonOptions { export, numbers, runtime, comments: Vec::new(), monitor: None, preflight: None }
    }

    fn none_g6() -> PythonOptions {
        options(PythonExport::Bezier, NumberStyle::G6, Runtime::None)
    }

    #[test]
    fn header_and_blocks_follow_choregraphe_2x() {
        let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1), (1.2, -0.25)]), curve("HeadPitch", &[(0.04, -0.17185)])]);
        let text = write(&t, &options(PythonExport::Bezier, NumberStyle::G6, Runtime::Naoqi)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "# Choregraphe bezier export in Python.");
        // Choregraphe's import, guarded: `--help` answers without the SDK.
        assert_eq!(&lines[1..4], ["try:", "    from naoqi import ALProxy", "except ImportError:"]);
        let names = lines.iter().position(|l| *l == "names = list()").unwrap();
        assert_eq!(&lines[names..names + 4], ["names = list()", "times = list()", "keys = list()", ""]);
        // Alphabetical: HeadPitch before HeadYaw, a blank line between.
        assert_eq!(lines[names + 4], "names.append(\"HeadPitch\")");
        assert_eq!(lines[names + 5], "times.append([0.04])");
        assert_eq!(lines[names + 6], "keys.append([[-0.17185, [2, -0.0133333, 0], [2, 0, 0]]])");
        assert_eq!(lines[names + 7], "");
        assert_eq!(lines[names + 8], "names.append(\"HeadYaw\")");
        assert_eq!(lines[names + 9], "times.append([0.4, 1.2])");
        assert_eq!(
            lines[names + 10],
            "keys.append([[0.1, [2, -0.133333, 0], [2, 0.266667, 0]], [-0.25, [2, -0.266667, 0], [2, 0, 0]]])"
        );
        assert!(text.contains("motion.angleInterpolationBezier(names, times, keys)"));
        assert!(text.contains("motion.stiffnessInterpolation(names, 1.0, 1.0)"));
        assert!(!text.contains("except BaseException, err"), "no Python-2-only syntax");
        assert!(text.ends_with('\n') && !text.ends_with("\n\n"));
    }

    #[test]
    fn simplified_export_writes_plain_values_and_keys_before_times() {
        let t = timeline(vec![curve("LHand", &[(0.2, 0.5), (0.6, 1.0)])]);
        let text = write(&t, &options(PythonExport::Simplified, NumberStyle::Fixed5, Runtime::Qi)).unwrap();
        assert!(text.starts_with("# Choregraphe simplified export in Python.\nnames = list()\n"));
        assert!(text.contains("times.append([0.20000, 0.60000])\nkeys.append([0.50000, 1.00000])\n"));
        assert!(text.contains("motion.angleInterpolation(names, keys, times, True)"));
        assert!(text.contains("session.service(\"ALMotion\")"));
        assert!(!text.contains("ALProxy"), "the qi footer needs no NAOqi SDK");
    }

    #[test]
    fn runtime_none_has_no_code_after_the_lists() {
        let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1)])]);
        let text = write(&t, &none_g6()).unwrap();
        let code: Vec<&str> = text
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
            .filter(|l| !l.starts_with("names") && !l.starts_with("times") && !l.starts_with("keys"))
            .collect();
        assert!(code.is_empty(), "unexpected code: {code:?}");
        assert!(text.contains("# No runtime code"));
    }

    #[test]
    fn muted_curves_are_skipped_and_comments_written_after_the_import() {
        let mut muted = curve("HeadPitch", &[(0.4, 0.3)]);
        muted.muted = true;
        let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1)]), muted]);
        let mut o = options(PythonExport::Bezier, NumberStyle::G6, Runtime::Naoqi);
        o.comments = vec!["made by stsc".into(), "chair: 0.3 m\nsecond line".into(), "caf\u{e9}".into(), String::new()];
        let text = write(&t, &o).unwrap();
        assert!(!text.contains("HeadPitch"));
        assert!(
            text.starts_with("# Choregraphe bezier export in Python.\ntry:\n    from naoqi import ALProxy\n"),
            "{text}"
        );
        assert!(text.contains(
            "\n        raise RuntimeError(\"the NAOqi Python SDK is not installed here (`from naoqi import ALProxy` failed)\")\n\
             # made by stsc\n# chair: 0.3 m\n# second line\n# caf\\u{e9}\n#\nnames = list()\n"
        ), "{text}");
        assert!(text.is_ascii());
    }

    #[test]
    fn output_is_deterministic_and_never_prints_negative_zero() {
        let mut c = curve("HeadYaw", &[(0.4, -0.0), (0.8, 1e-9)]);
        c.keys[0].right.dv = -0.0;
        let t = timeline(vec![c]);
        for numbers in [NumberStyle::G6, NumberStyle::Fixed5] {
            let o = options(PythonExport::Bezier, numbers, Runtime::None);
            let a = write(&t, &o).unwrap();
            assert_eq!(a, write(&t, &o).unwrap());
            assert!(!a.contains("-0,") && !a.contains("-0]") && !a.contains("-0.00000"), "{a}");
        }
    }

    #[test]
    fn rejects_what_almotion_cannot_play() {
        let ok = curve("HeadYaw", &[(0.4, 0.1), (0.8, 0.2)]);
        let cases: Vec<(Timeline, &str)> = vec![
            (timeline(vec![]), "no unmuted curve"),
            (Timeline { fps: 0, ..timeline(vec![ok.clone()]) }, "frame rate of 0"),
            (timeline(vec![Curve { keys: vec![], ..ok.clone() }]), "has no keys"),
            (timeline(vec![ok.clone(), ok.clone()]), "two unmuted curves"),
            (timeline(vec![Curve { joint: "Head\")\nimport os".into(), ..ok.clone() }]), "cannot be written"),
            (timeline(vec![curve("HeadYaw", &[(0.02, 0.1)])]), "at least one frame"),
            (timeline(vec![curve("HeadYaw", &[(0.4, 0.1), (0.4, 0.2)])]), "strictly increasing"),
            (timeline(vec![curve("HeadYaw", &[(0.8, 0.1), (0.4, 0.2)])]), "strictly increasing"),
            (timeline(vec![curve("HeadYaw", &[(0.4, f64::NAN)])]), "the value is NaN"),
            (timeline(vec![curve("RHand", &[(0.4, 1.2)])]), "ratio in 0..1"),
            (timeline(vec![curve("LHand", &[(0.4, -0.1)])]), "ratio in 0..1"),
        ];
        for (t, want) in cases {
            let err = write(&t, &none_g6()).unwrap_err().to_string();
            assert!(err.contains(want), "expected {want:?} in {err:?}");
        }
    }

    #[test]
    fn the_first_key_may_sit_on_frame_one_within_tolerance() {
        let t = timeline(vec![curve("HeadYaw", &[(0.04 - 5e-10, 0.1)])]);
        assert!(write(&t, &none_g6()).is_ok());
        let t = timeline(vec![curve("HeadYaw", &[(0.04 - 5e-9, 0.1)])]);
        assert!(matches!(write(&t, &none_g6()), Err(PythonError::FirstKeyTooEarly { .. })));
    }

    #[test]
    fn handles_must_keep_the_time_axis_monotonic() {
        let base = curve("HeadYaw", &[(0.4, 0.1), (1.0, 0.2), (1.6, 0.0)]);
        let with = |f: &dyn Fn(&mut Curve)| {
            let mut c = base.clone();
            f(&mut c);
            write(&timeline(vec![c]), &none_g6())
        };
        assert!(with(&|_| {}).is_ok());
        // Each side may use the whole segment when the other is empty.
        assert!(
            with(&|c| {
                c.keys[0].right.dt_s = 0.6;
                c.keys[1].left.dt_s = 0.0;
            })
            .is_ok()
        );
        let err = with(&|c| c.keys[0].right.dt_s = 0.45).unwrap_err();
        assert!(matches!(err, PythonError::HandlesOverlap { index: 0, next: 1, .. }), "{err}");
        let err = with(&|c| c.keys[1].left.dt_s = 0.01).unwrap_err();
        assert!(matches!(err, PythonError::HandleOutOfRange { index: 1, side: "left", .. }), "{err}");
        let err = with(&|c| c.keys[1].right.dt_s = -0.01).unwrap_err();
        assert!(matches!(err, PythonError::HandleOutOfRange { index: 1, side: "right", .. }), "{err}");
        let err = with(&|c| c.keys[1].left.dt_s = -0.7).unwrap_err();
        assert!(matches!(err, PythonError::HandleOutOfRange { index: 1, side: "left", .. }), "{err}");
        let err = with(&|c| c.keys[0].left.dt_s = -0.5).unwrap_err();
        assert!(err.to_string().contains("-0.4 to 0 s"), "the first segment starts at time 0: {err}");
        let err = with(&|c| c.keys[2].right.dt_s = -0.1).unwrap_err();
        assert!(matches!(err, PythonError::HandleOutOfRange { index: 2, side: "right", .. }), "{err}");
        let err = with(&|c| c.keys[2].right.dv = f64::INFINITY).unwrap_err();
        assert!(err.to_string().contains("right handle's dv is inf"), "{err}");
        // The simplified export writes no handles, so it does not check them.
        let mut c = base.clone();
        c.keys[0].right.dt_s = 5.0;
        let simplified = options(PythonExport::Simplified, NumberStyle::G6, Runtime::None);
        assert!(write(&timeline(vec![c]), &simplified).is_ok());
    }

    #[test]
    fn times_that_collapse_when_printed_are_refused() {
        // 1/1000 s apart: distinct in the IR, equal in 6 significant digits.
        let t = Timeline { fps: 1000, ..timeline(vec![curve("HeadYaw", &[(1000.001, 0.1), (1000.002, 0.2)])]) };
        let err = write(&t, &none_g6()).unwrap_err();
        assert!(matches!(err, PythonError::TimesCollapse { index: 1, .. }), "{err}");
        let fixed = options(PythonExport::Bezier, NumberStyle::Fixed5, Runtime::None);
        assert!(write(&t, &fixed).is_ok(), "five decimals keep them apart");
    }

    #[test]
    fn handle_type_codes_come_from_the_timeline() {
        let mut c = curve("HeadYaw", &[(0.4, 0.1), (0.8, 0.2)]);
        c.keys[0].left.interpolation = Interpolation::Constant;
        c.keys[0].right.interpolation = Interpolation::Linear;
        c.keys[1].left.interpolation = Interpolation::BezierAuto;
        let text = write(&timeline(vec![c]), &none_g6()).unwrap();
        assert!(text.contains("[[0.1, [0, -0.133333, 0], [1, 0.133333, 0]], [0.2, [3, -0.133333, 0], [2, 0, 0]]]"));
    }

    #[test]
    fn the_preflight_needs_a_safe_speed_for_every_driven_joint_and_a_plain_hint() {
        let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1)]), curve("RHand", &[(0.4, 0.5)])]);
        let mut o = options(PythonExport::Bezier, NumberStyle::G6, Runtime::Naoqi);
        let nao = crate::robot::Robot::nao_v5();
        o.preflight = Some(Preflight::for_robot(&nao, 0.1, None));
        let text = write(&t, &o).unwrap();
        // The hands have no speed: they are not compared or approached.
        assert!(text.contains("SAFE_SPEED_RAD_S = {\n    \"HeadYaw\": 0.826797,\n}"), "{text}");
        let unknown = timeline(vec![curve("Tail", &[(0.4, 0.1)])]);
        let err = write(&unknown, &o).unwrap_err();
        assert!(matches!(&err, PythonError::NoSafeSpeed(j) if j == "Tail"), "{err}");
        assert!(err.to_string().contains("`--no-preflight`"));
        o.preflight.as_mut().unwrap().hint = "say \"hi\"".into();
        assert!(matches!(write(&t, &o), Err(PythonError::BadHint(_))));
        // Without a preflight, no angle is read and no unknown joint matters.
        o.preflight = None;
        let text = write(&unknown, &o).unwrap();
        assert!(!text.contains("getAngles") && !text.contains("SAFE_SPEED_RAD_S") && text.contains("quiet_robot"));
    }

    #[test]
    fn box_scripts_need_increasing_heights() {
        let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1)])]);
        let preflight = Preflight::for_robot(&crate::robot::Robot::nao_v5(), 0.1, None);
        let plan = |h: f64| BoxPlan { chair_height_cm: h, timeline: &t, notes: &[], check_failed: None };
        let script = |plans: &[BoxPlan<'_>]| {
            box_script(&BoxScript { comments: &[], plans, numbers: NumberStyle::G6, preflight: &preflight })
        };
        assert!(script(&[plan(10.0), plan(10.5)]).is_ok());
        for bad in [vec![plan(10.5), plan(10.0)], vec![plan(10.0), plan(10.0)], vec![plan(f64::NAN)], vec![]] {
            assert!(matches!(script(&bad), Err(PythonError::Template(_))));
        }
        let failed = BoxPlan { check_failed: Some("a \"b\" \\ c\u{e9}"), ..plan(10.0) };
        let text = script(&[failed]).unwrap();
        assert!(text.contains("PLANS.append((10, names, times, keys, \"a \\\"b\\\" \\\\ c?\"))"), "{text}");
    }

    #[test]
    fn errors_convert_to_status_2() {
        let err: crate::error::Error = PythonError::NoCurves.into();
        assert_eq!(err.exit_status(), 2);
        assert!(err.to_string().starts_with("the timeline has no unmuted curve"));
    }
}
