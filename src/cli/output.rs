//! Output options shared by `compile` and `convert`: where, in which
//! format, and how each format is written.

use std::path::Path;

use clap::{Args, ValueEnum};

use crate::emit::chair_box::{self, PreflightMode};
use crate::emit::xar::{Choregraphe, XarOptions};
use crate::emit::{EmitOptions, OutputFormat, python};
use crate::error::Error;
use crate::io::Destination;
use crate::number::NumberStyle;
use crate::robot::Robot;

#[derive(Debug, Clone, Args)]
pub struct OutputArgs {
    /// Output file or folder, or `-` for standard output; the format follows
    /// the extension (`.py`, `.json`, `.xar`, `.cbl`, `.motion`; a folder
    /// name ending in `/` or a `.pml` is a Choregraphe project) unless
    /// `--format` says.
    #[arg(short, long, value_name = "PATH", default_value = "-")]
    pub output: String,

    /// Output format [default: from the extension, `python` for stdout].
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub format: Option<OutputFormat>,

    /// How generated Python runs: `naoqi` (ALProxy, Python 2.7 on the
    /// robot), `qi` (qi.Session, Python 3 SDK), `none` (the lists alone, to
    /// paste into a Choregraphe script box).
    #[arg(long, value_enum, default_value_t = RuntimeArg::Naoqi)]
    pub runtime: RuntimeArg,

    /// Number format in generated Python: `g6` (`%g`, Choregraphe 2.x) or
    /// `fixed5` (`%.5f`, older Choregraphe and the paper's figures).
    #[arg(long, value_enum, default_value_t = NumberStyleArg::G6)]
    pub number_style: NumberStyleArg,

    /// Play the plan open loop, as Choregraphe does
    /// (`angleInterpolationBezier` of the whole timeline), instead of under
    /// the runtime controller generated scripts and boxes run by default
    /// (gates, balance, safe aborts: docs/algorithm.md, "The runtime
    /// controller").
    #[arg(long)]
    pub open_loop: bool,

    /// The runtime monitor of earlier versions is part of the runtime
    /// controller every script runs; accepted and ignored.
    #[arg(long, hide = true)]
    pub monitor: bool,

    /// Accepted and ignored, as `--monitor`.
    #[arg(long, value_name = "S", hide = true)]
    pub monitor_hold: Option<f64>,

    /// Name of the Timeline box in `.xar`, project and `.cbl` outputs
    /// [default: `Stand up`, `Sit down`, or the input's box].
    #[arg(long, value_name = "NAME")]
    pub box_name: Option<String>,

    /// Name of the project or box library [default: the output's file
    /// name].
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,

    /// Before moving, generated scripts and boxes compare the robot's joint
    /// angles with the motion's first key and refuse to move (exit status 4)
    /// when one is farther away than this, degrees (hands excepted).
    #[arg(long, value_name = "DEG", default_value_t = python::DEFAULT_PREFLIGHT_TOLERANCE_DEG)]
    pub preflight_tolerance: f64,

    /// Instead of refusing, first move the robot to the motion's first key
    /// with `angleInterpolation`, over at least S seconds and never faster
    /// than 10 % of each joint's maximum speed [default: refuse].
    #[arg(long, value_name = "S")]
    pub approach: Option<f64>,

    /// Leave the preflight out: scripts start from whatever pose the robot
    /// is in (boxes: the `Preflight` parameter's default becomes `off`).
    #[arg(long, conflicts_with = "approach")]
    pub no_preflight: bool,

    /// Choregraphe version of `.xar` and project outputs: `2.1` (the
    /// aldebaran-robotics.com namespace, which 2.1 to 2.8 open) or `2.8`
    /// (the ald.softbankrobotics.com namespace Choregraphe 2.8 writes).
    #[arg(long, value_enum, value_name = "VERSION", default_value_t = ChoregrapheArg::V2_1)]
    pub choregraphe: ChoregrapheArg,

    /// Sampling period of Webots `.motion` outputs, milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 40)]
    pub webots_step: u32,

    /// Replace an existing, non-empty project folder.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RuntimeArg {
    Naoqi,
    Qi,
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ChoregrapheArg {
    #[value(name = "2.1")]
    V2_1,
    #[value(name = "2.8")]
    V2_8,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NumberStyleArg {
    G6,
    Fixed5,
}

/// Where and how to write, validated.
#[derive(Debug, Clone)]
pub struct OutputConfig {
    pub dest: Destination,
    pub format: OutputFormat,
    pub emit: EmitOptions,
    pub force: bool,
    /// The chair boxes' preflight (safe speeds, the tolerance and approach
    /// parameters' defaults) and their `Preflight` parameter's default.
    pub box_preflight: (python::Preflight, PreflightMode),
    /// `--open-loop`: the plan plays without its runtime controller.
    pub open_loop: bool,
    /// What the options' checks have to tell the user (printed as notes).
    pub notes: Vec<String>,
}

impl OutputArgs {
    /// Checks the options; `robot` supplies the preflight's safe speeds,
    /// `box_name` the default box name.
    pub fn into_config(self, robot: &Robot, box_name: &str) -> Result<OutputConfig, Error> {
        let dest = Destination::parse(&self.output);
        let format = match (self.format, dest.path()) {
            (Some(f), _) => f,
            (None, None) => OutputFormat::Python,
            (None, Some(path)) => OutputFormat::from_path(path).ok_or_else(|| {
                Error::Usage(format!(
                    "cannot tell the format of `{}` from its extension; use `.py`, `.json`, `.xar`, `.cbl`, `.motion` \
                     or a folder name ending in `/`, or pass `--format`",
                    path.display()
                ))
            })?,
        };
        let dest = match (&dest, format) {
            // `-o stand.pml` writes the project folder `stand/`.
            (Destination::File(p), OutputFormat::Project) if has_extension(p, "pml") => {
                Destination::File(p.with_extension(""))
            }
            _ => dest,
        };
        if format == OutputFormat::Project && dest == Destination::Stdout {
            return Err(Error::Usage("a project folder cannot go to standard output; give `-o FOLDER/`".into()));
        }
        if self.open_loop && (self.monitor || self.monitor_hold.is_some()) {
            return Err(Error::Usage(
                "`--monitor` is part of the runtime controller, which `--open-loop` leaves out; drop one of them"
                    .into(),
            ));
        }
        if !(10..=10_000).contains(&self.webots_step) {
            return Err(Error::Usage(format!(
                "`--webots-step` must be between 10 and 10000 ms, got `{}`",
                self.webots_step
            )));
        }
        let (lowest, highest) = chair_box::TOLERANCE_RANGE_DEG;
        if !self.preflight_tolerance.is_finite() || !(lowest..=highest).contains(&self.preflight_tolerance) {
            return Err(Error::Usage(format!(
                "`--preflight-tolerance` must be between {lowest} and {highest} degrees, got `{}`",
                self.preflight_tolerance
            )));
        }
        let (shortest, longest) = chair_box::APPROACH_RANGE_S;
        if let Some(s) = self.approach.filter(|s| !s.is_finite() || !(shortest..=longest).contains(s)) {
            return Err(Error::Usage(format!("`--approach` must be between {shortest} and {longest} s, got `{s}`")));
        }
        let preflight = python::Preflight::for_robot(robot, self.preflight_tolerance.to_radians(), self.approach);
        let mode = match (self.no_preflight, self.approach) {
            (true, _) => PreflightMode::Off,
            (false, Some(_)) => PreflightMode::Approach,
            (false, None) => PreflightMode::Check,
        };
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
            controller: None,
            preflight: (!self.no_preflight).then(|| preflight.clone()),
        };
        let name = match (self.name, dest.path()) {
            (Some(n), _) => n,
            (None, Some(p)) => p
                .file_stem()
                .or_else(|| p.components().next_back().map(|c| c.as_os_str()))
                .map_or("stsc".into(), |s| s.to_string_lossy().into_owned()),
            (None, None) => "stsc".into(),
        };
        let xar = XarOptions {
            box_name: self.box_name.unwrap_or_else(|| box_name.to_string()),
            choregraphe: match self.choregraphe {
                ChoregrapheArg::V2_1 => Choregraphe::V2_1,
                ChoregrapheArg::V2_8 => Choregraphe::V2_8,
            },
            ..XarOptions::default()
        };
        let emit = EmitOptions { python, xar, name, webots_step_s: f64::from(self.webots_step) / 1000.0 };
        let notes = if self.monitor || self.monitor_hold.is_some() {
            vec!["`--monitor` is now the runtime controller every generated script runs (unless `--open-loop`); the option is ignored".to_string()]
        } else {
            Vec::new()
        };
        Ok(OutputConfig {
            dest,
            format,
            emit,
            force: self.force,
            box_preflight: (preflight, mode),
            open_loop: self.open_loop,
            notes,
        })
    }
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext))
}
