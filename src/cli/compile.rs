//! `stsc compile`.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use crate::compile::{CompileRequest, compile};
use crate::emit::{OutputFormat, python};
use crate::error::Error;
use crate::io::{Destination, write_output};
use crate::number::NumberStyle;
use crate::pose::read_pose_file;
use crate::robot::{Robot, RobotSource};
use crate::stability::Verdict;
use crate::stages::phase_plan::{Motion, PhaseSet};

pub const EXAMPLES: &str = "\
Examples:
  stsc compile --chair 11 -o stand.py
  stsc compile --chair 10.5 --pose my-seated.toml --final standinit -o stand.py
  stsc compile --chair 11 --model paper --phases transfer -o halfway.py
  stsc compile --chair 11 --motion sit --runtime qi -o sit.py
  stsc compile --chair 11 --format json -o plan.json

Defaults marked \"from the model\" come from the robot description's
[planner] section (robots/nao-v5.toml, robots/paper.toml).";

#[derive(Debug, Args)]
pub struct CompileArgs {
    /// Seat height above the floor, centimetres.
    #[arg(long, value_name = "CM", allow_negative_numbers = true)]
    chair: f64,

    /// Output file, or `-` for standard output; the format follows the
    /// extension (`.py`, `.json`) unless `--format` says.
    #[arg(short, long, value_name = "PATH", default_value = "-")]
    output: String,

    /// Output format [default: from the extension, `python` for stdout].
    #[arg(long, value_enum, value_name = "FORMAT")]
    format: Option<FormatArg>,

    #[command(flatten)]
    plan: PlanArgs,

    /// How the generated Python runs: `naoqi` (ALProxy, Python 2.7 on the
    /// robot), `qi` (qi.Session, Python 3 SDK), `none` (the lists alone, to
    /// paste into a Choregraphe script box).
    #[arg(long, value_enum, default_value_t = RuntimeArg::Naoqi)]
    runtime: RuntimeArg,

    /// Number format in generated Python: `g6` (`%g`, Choregraphe 2.x) or
    /// `fixed5` (`%.5f`, older Choregraphe and the paper's figures).
    #[arg(long, value_enum, default_value_t = NumberStyleArg::G6)]
    number_style: NumberStyleArg,

    /// Refuse to write the motion unless the check's verdict is at least
    /// this good (exit status 3) [default: warn only].
    #[arg(long, value_enum, value_name = "VERDICT")]
    require: Option<RequireArg>,

    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

/// How to plan a motion: the options `compile` and `simulate --chair` share.
#[derive(Debug, Args)]
pub(crate) struct PlanArgs {
    /// Stand up from the chair, or sit down on it.
    #[arg(long, value_enum, default_value_t = MotionArg::Stand)]
    pub(crate) motion: MotionArg,

    /// Plan every phase, or stop at the halfway pose after the CoM transfer
    /// (the paper's experiment).
    #[arg(long, value_enum, default_value_t = PhasesArg::All)]
    phases: PhasesArg,

    /// CoM model the planner uses: `nao-v5` (the robot's whole-body model),
    /// `paper` (the paper's HAT model and literal plan), or a description
    /// file.
    #[arg(long, value_name = "NAME|FILE", default_value = "nao-v5")]
    model: String,

    /// Robot description (TOML, the schema of robots/nao-v5.toml) to plan
    /// for instead of the built-in NAO V5.
    #[arg(long, value_name = "FILE")]
    pub(crate) robot: Option<PathBuf>,

    /// Seated pose (TOML or JSON, `unit = "deg"|"rad"` plus joint values);
    /// joints it leaves out take their derived seated values [default: all
    /// derived from the chair height].
    #[arg(long, value_name = "FILE")]
    pose: Option<PathBuf>,

    /// Posture the motion stands up to (or sits down from): a posture of the
    /// description, e.g. `standinit`, `stand` [default: from the model].
    #[arg(long = "final", value_name = "POSTURE")]
    final_posture: Option<String>,

    /// Where to bring the CoM, centimetres in front of the ankles [default:
    /// from the model, 0 = middle of Table 1's Middle region].
    #[arg(long, value_name = "CM", allow_negative_numbers = true)]
    target_com: Option<f64>,

    /// Pull the feet back under the seat before rising [default: from the
    /// model: yes for nao-v5, no for paper].
    #[arg(long, value_name = "BOOL", num_args = 0..=1, default_missing_value = "true")]
    tuck: Option<bool>,

    /// Posture the arms take before the CoM transfer, or `hold` [default:
    /// from the model: `arms-forward` for nao-v5, hold for paper].
    #[arg(long, value_name = "POSTURE|hold")]
    arms: Option<String>,

    /// Duration of the preparation (feet back, arms forward), seconds
    /// [default: from the model].
    #[arg(long, value_name = "S")]
    prepare_time: Option<f64>,

    /// Duration of the CoM transfer, seconds [default: from the model].
    #[arg(long, value_name = "S")]
    transfer_time: Option<f64>,

    /// How long the ankle waits for the hip in the CoM transfer, seconds
    /// [default: from the model].
    #[arg(long, value_name = "S")]
    ankle_lag: Option<f64>,

    /// Duration of the standing phase, seconds [default: from the model].
    #[arg(long, value_name = "S")]
    rise_time: Option<f64>,

    /// Waypoints in the standing phase at which the ankle keeps the CoM on
    /// target; 0 is one cubic per joint as in the paper [default: from the
    /// model].
    #[arg(long, value_name = "N")]
    rise_waypoints: Option<u32>,

    /// Time of the first key, the start pose, seconds (ALMotion moves the
    /// robot there from wherever it is).
    #[arg(long, value_name = "S", default_value_t = 0.8)]
    lead_in: f64,

    /// Frames per second of the timeline grid (Choregraphe's default).
    #[arg(long, value_name = "N", default_value_t = 25)]
    fps: u32,

    /// A key every N frames while a joint moves (keys at every phase
    /// boundary regardless).
    #[arg(long, value_name = "N", default_value_t = 5)]
    key_every: u32,

    #[command(flatten)]
    check: super::CheckArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum RequireArg {
    /// Upright, off the seat, CoP in the Middle region.
    Stands,
    /// At least the CoM over the feet.
    Halfway,
    /// Anything that breaks no rule.
    Seated,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    /// Choregraphe bezier export in Python, with a runtime footer.
    Python,
    /// The plan, every stage's values and the keyframes as JSON.
    Json,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum MotionArg {
    Stand,
    Sit,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum PhasesArg {
    All,
    Transfer,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum RuntimeArg {
    Naoqi,
    Qi,
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum NumberStyleArg {
    G6,
    Fixed5,
}

/// A compile, validated and ready to run.
pub struct CompileConfig {
    pub request: CompileRequest,
    pub require: Option<Verdict>,
    pub output: Destination,
    pub format: OutputFormat,
    pub python: python::PythonOptions,
    pub quiet: bool,
}

impl CompileArgs {
    /// Checks every value and loads every file the compile needs.
    pub fn into_config(self) -> Result<CompileConfig, Error> {
        let output = Destination::parse(&self.output);
        let format = match (self.format, output.path()) {
            (Some(FormatArg::Python), _) => OutputFormat::Python,
            (Some(FormatArg::Json), _) => OutputFormat::Json,
            (None, None) => OutputFormat::Python,
            (None, Some(path)) => format_from_extension(path)?,
        };

        let request = self.plan.into_request(self.chair)?;

        let python = python::PythonOptions {
            export: python::PythonExport::Bezier,
            numbers: match self.number_style {
                NumberStyleArg::G6 => NumberStyle::G6,
                NumberStyleArg::Fixed5 => NumberStyle::Fixed5,
            },
            runtime: match self.runtime {
                RuntimeArg::Naoqi => python::Runtime::Naoqi,
                RuntimeArg::Qi => python::Runtime::Qi,
                RuntimeArg::None => python::Runtime::None,
            },
            comments: Vec::new(),
        };
        let require = self.require.map(|r| match r {
            RequireArg::Stands => Verdict::Stands,
            RequireArg::Halfway => Verdict::Halfway,
            RequireArg::Seated => Verdict::Seated,
        });
        Ok(CompileConfig { request, require, output, format, python, quiet: self.quiet })
    }
}

impl PlanArgs {
    /// Checks every planning value, loads the files it names, and builds the
    /// compile request for a chair `chair_cm` high.
    pub(crate) fn into_request(self, chair_cm: f64) -> Result<CompileRequest, Error> {
        if !chair_cm.is_finite() || chair_cm <= 0.0 {
            return Err(Error::Usage(format!("`--chair` must be a positive height in centimetres, got `{chair_cm}`")));
        }
        if !(1..=1000).contains(&self.fps) {
            return Err(Error::Usage(format!("`--fps` must be between 1 and 1000, got `{}`", self.fps)));
        }
        if self.key_every == 0 {
            return Err(Error::Usage("`--key-every` must be at least 1 frame".into()));
        }
        let frame = 1.0 / f64::from(self.fps);
        if !self.lead_in.is_finite() || self.lead_in < frame - 1e-9 || self.lead_in > 60.0 {
            return Err(Error::Usage(format!(
                "`--lead-in` must be between one frame ({frame:.3} s) and 60 s, got `{}`",
                self.lead_in
            )));
        }
        let robot = match &self.robot {
            Some(path) => Robot::from_file(path)?,
            None => Robot::nao_v5(),
        };
        let model = match self.model.as_str() {
            "nao-v5" | "whole-body" => robot.clone(),
            other => Robot::load(&RobotSource::parse(other))?,
        };
        let mut planner = model.planner.clone();
        if let Some(name) = self.final_posture {
            if model.posture(&name).is_none() {
                return Err(unknown_posture(&model, "--final", &name));
            }
            planner.final_posture = name;
        }
        if let Some(arms) = self.arms {
            if arms == "hold" {
                planner.arms_posture.clear();
            } else if model.posture(&arms).is_none() {
                return Err(unknown_posture(&model, "--arms", &arms));
            } else {
                planner.arms_posture = arms;
            }
        }
        if let Some(tuck) = self.tuck {
            planner.tuck_feet = tuck;
        }
        if let Some(cm) = self.target_com {
            if !cm.is_finite() || cm.abs() > 20.0 {
                return Err(Error::Usage(format!("`--target-com` must be within 20 cm of the ankles, got `{cm}`")));
            }
            planner.target_com_x_m = cm / 100.0;
        }
        for (flag, value, slot) in [
            ("--prepare-time", self.prepare_time, &mut planner.prepare_s),
            ("--transfer-time", self.transfer_time, &mut planner.transfer_s),
            ("--rise-time", self.rise_time, &mut planner.rise_s),
        ] {
            if let Some(s) = value {
                if !s.is_finite() || s < frame || s > 60.0 {
                    return Err(Error::Usage(format!("`{flag}` must be between one frame and 60 s, got `{s}`")));
                }
                *slot = s;
            }
        }
        if let Some(lag) = self.ankle_lag {
            if !lag.is_finite() || lag < 0.0 {
                return Err(Error::Usage(format!("`--ankle-lag` must be 0 s or more, got `{lag}`")));
            }
            planner.ankle_lag_s = lag;
        }
        if planner.ankle_lag_s + frame > planner.transfer_s + 1e-9 {
            return Err(Error::Usage(format!(
                "the ankle lag ({} s) must be at least one frame shorter than the CoM transfer ({} s)",
                planner.ankle_lag_s, planner.transfer_s
            )));
        }
        if let Some(n) = self.rise_waypoints {
            if n > 50 {
                return Err(Error::Usage(format!("`--rise-waypoints` must be 50 or fewer, got `{n}`")));
            }
            planner.rise_waypoints = n;
        }
        let (pose_overrides, pose_source) = match &self.pose {
            Some(path) => {
                let file = read_pose_file(path, &model)?;
                let values = file.values.iter().map(|(i, v)| (model.joints[*i].name.clone(), *v)).collect();
                (values, path.display().to_string())
            }
            None => (Vec::new(), "derived".to_string()),
        };
        let mut request = CompileRequest::new(model, chair_cm / 100.0);
        request.robot = robot;
        request.motion = match self.motion {
            MotionArg::Stand => Motion::Stand,
            MotionArg::Sit => Motion::Sit,
        };
        request.phases = match self.phases {
            PhasesArg::All => PhaseSet::All,
            PhasesArg::Transfer => PhaseSet::Transfer,
        };
        request.planner = planner;
        request.pose_overrides = pose_overrides;
        request.pose_source = pose_source;
        request.fps = self.fps;
        request.key_every_frames = self.key_every;
        request.lead_in_s = self.lead_in;
        request.check = self.check.into_options()?;
        Ok(request)
    }
}

fn format_from_extension(path: &Path) -> Result<OutputFormat, Error> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("py") => Ok(OutputFormat::Python),
        Some("json") => Ok(OutputFormat::Json),
        _ => Err(Error::Usage(format!(
            "cannot tell the format of `{}` from its extension; use `.py` or `.json`, or pass `--format`",
            path.display()
        ))),
    }
}

fn unknown_posture(model: &Robot, flag: &str, name: &str) -> Error {
    let known: Vec<_> = model.postures.keys().map(|k| format!("`{k}`")).collect();
    Error::Usage(format!("`{flag}`: the model `{}` has no posture `{name}`; it has {}", model.name, known.join(", ")))
}

/// Runs `stsc compile`.
pub fn run(args: CompileArgs) -> Result<(), Error> {
    let mut config = args.into_config()?;
    let compiled = compile(&config.request)?;
    let request = &config.request;
    config.python.comments = vec![
        format!("Generated by stsc {}: {}", env!("CARGO_PKG_VERSION"), describe(request)),
        format!("Model `{}`, {} fps, {:.2} s.", request.model.name, request.fps, compiled.timeline.duration_s()),
    ];
    if !config.quiet {
        super::print_warnings(compiled.warnings.iter().map(|w| w.message.as_str()));
        if compiled.check.verdict <= compiled.expected {
            eprintln!("check: {} ({})", compiled.check.verdict.name(), compiled.check.reason);
        }
    }
    if let Some(required) = config.require {
        if compiled.check.verdict > required {
            return Err(Error::CheckFailed(format!(
                "`--require {}`: the check says `{}`: {}; nothing written",
                required.name(),
                compiled.check.verdict.name(),
                compiled.check.reason
            )));
        }
    }
    let bytes = match config.format {
        OutputFormat::Json => crate::emit::json::write(request, &compiled).into_bytes(),
        _ => python::write(&compiled.timeline, &config.python)?.into_bytes(),
    };
    write_output(&config.output, &bytes)?;
    if !config.quiet {
        let keys: usize = compiled.timeline.curves.iter().map(|c| c.keys.len()).sum();
        let target = match config.output.path() {
            Some(p) => format!("`{}`", p.display()),
            None => "standard output".into(),
        };
        eprintln!(
            "stsc: wrote {target}: {}, {} joints, {} keys, {:.2} s",
            describe(request),
            compiled.timeline.curves.len(),
            keys,
            compiled.timeline.duration_s()
        );
    }
    Ok(())
}

fn describe(request: &CompileRequest) -> String {
    let what = match (request.motion, request.phases) {
        (Motion::Stand, PhaseSet::All) => "stand up from",
        (Motion::Stand, PhaseSet::Transfer) => "halfway up from",
        (Motion::Sit, PhaseSet::All) => "sit down on",
        (Motion::Sit, PhaseSet::Transfer) => "halfway down to",
    };
    format!("{what} a chair {} cm high", crate::number::format_g(request.chair_height_m * 100.0, 6))
}
