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

mod boxes;
mod checks;
#[cfg(test)]
mod tests;

pub use boxes::{BoxPlan, BoxScript, box_script};
use checks::{comment_lines, format_block, validate};

use minijinja::syntax::SyntaxConfig;
use minijinja::value::Serde;
use minijinja::{Environment, UndefinedBehavior, context};
use serde::Serialize;

use crate::number::{NumberStyle, format_g};
use crate::timeline::{CurveUnit, Timeline};

const HEADER: &str = include_str!("../../../templates/python/header.py.j2");
const BLOCKS: &str = include_str!("../../../templates/python/blocks.py.j2");
const FOOTER_RUN: &str = include_str!("../../../templates/python/footer-run.py.j2");
const FOOTER_NONE: &str = include_str!("../../../templates/python/footer-none.py.j2");
const CONTROLLER: &str = include_str!("../../../templates/python/controller.py.j2");
const SAFETY: &str = include_str!("../../../templates/python/safety.py.j2");
const ARGUMENTS: &str = include_str!("../../../templates/python/arguments.py.j2");
const BOX: &str = include_str!("../../../templates/python/box.py.j2");

/// Share of each joint's maximum speed (`velocity_rad_s` in the robot
/// description) that a script's approach to the start pose may use: a knee
/// of NAO V5 moves at most 0.64 rad/s (37 deg/s), so a robot 90 degrees
/// away from the start pose takes 2.5 s to get there.
pub const APPROACH_SPEED_FRACTION: f64 = 0.1;

/// The preflight tolerance scripts use unless told otherwise, degrees.
pub const DEFAULT_PREFLIGHT_TOLERANCE_DEG: f64 = 5.0;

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
    /// The runtime controller the `naoqi` and `qi` scripts run around a
    /// Bezier export (`None`: the lists play open loop, as
    /// `angleInterpolationBezier` plays them).
    pub controller: Option<crate::controller::Controller>,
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
            controller: None,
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
    #[error(
        "the runtime controller needs the Bezier export (it evaluates the keys' handles); \
         expected `--open-loop` with the simplified export"
    )]
    ControllerNeedsBezier,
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
    let controller = match (&options.controller, options.export) {
        (Some(c), PythonExport::Bezier) => Some(c),
        (Some(_), PythonExport::Simplified) => return Err(PythonError::ControllerNeedsBezier),
        (None, _) => None,
    };
    if let Some(c) = controller {
        out.push_str(&render_controller(&env, c)?);
    }
    let approach = preflight.and_then(|p| p.approach_s).map(|s| format_g(s, 6));
    let arguments = env.get_template("arguments")?.render(context! {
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
        controller => controller.is_some(),
        arguments => arguments,
    })?);
    Ok(out)
}

/// The runtime controller's code and data (templates/python/controller.py.j2).
fn render_controller(env: &Environment<'_>, controller: &crate::controller::Controller) -> Result<String, PythonError> {
    Ok(env.get_template("controller")?.render(context! { controller => controller_json(controller)? })?)
}

/// The controller as the one-line JSON text the script embeds in a raw
/// triple-quoted string (`CONTROLLER = json.loads(r"""...""")`), which
/// [`crate::read::controller`] reads back.
pub fn controller_json(controller: &crate::controller::Controller) -> Result<String, PythonError> {
    let text = serde_json::to_string(controller).map_err(|e| PythonError::Template(e.to_string()))?;
    if text.contains("\"\"\"") || !text.is_ascii() {
        return Err(PythonError::Template("the controller's JSON cannot go into a raw Python string".into()));
    }
    Ok(text)
}

/// The code every runtime script and box runs before moving: quiet the
/// robot, and with `preflight` the check of the start pose, with the safe
/// speeds of `joints` (hands excepted).
pub(super) fn render_safety(
    env: &Environment<'_>,
    preflight: Option<&Preflight>,
    joints: &[&str],
) -> Result<String, PythonError> {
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

/// `text` as a double-quoted Python string literal of printable ASCII.
pub(super) fn python_string(text: &str) -> String {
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

pub(super) fn environment() -> Result<Environment<'static>, PythonError> {
    let mut env = Environment::new();
    env.set_syntax(SyntaxConfig::builder().trim_blocks(true).lstrip_blocks(true).keep_trailing_newline(true).build()?);
    env.set_undefined_behavior(UndefinedBehavior::Strict);
    env.add_template("header", HEADER)?;
    env.add_template("blocks", BLOCKS)?;
    env.add_template("footer-run", FOOTER_RUN)?;
    env.add_template("footer-none", FOOTER_NONE)?;
    env.add_template("controller", CONTROLLER)?;
    env.add_template("safety", SAFETY)?;
    env.add_template("arguments", ARGUMENTS)?;
    env.add_template("box", BOX)?;
    Ok(env)
}
