//! `stsc compile`.

use std::path::Path;

use clap::{Args, ValueEnum};

use super::plan::{PlanArgs, chair_m};
use crate::compile::{CompileRequest, compile};
use crate::emit::{OutputFormat, python};
use crate::error::Error;
use crate::io::{Destination, write_output};
use crate::number::NumberStyle;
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    /// Choregraphe bezier export in Python, with a runtime footer.
    Python,
    /// The plan, every stage's values and the keyframes as JSON.
    Json,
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum RequireArg {
    /// Upright, off the seat, CoP in the Middle region.
    Stands,
    /// At least the CoM over the feet.
    Halfway,
    /// Anything that breaks no rule.
    Seated,
}

impl RequireArg {
    pub(crate) fn verdict(self) -> Verdict {
        match self {
            RequireArg::Stands => Verdict::Stands,
            RequireArg::Halfway => Verdict::Halfway,
            RequireArg::Seated => Verdict::Seated,
        }
    }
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
        let chair = chair_m("--chair", self.chair)?;
        let output = Destination::parse(&self.output);
        let format = match (self.format, output.path()) {
            (Some(FormatArg::Python), _) => OutputFormat::Python,
            (Some(FormatArg::Json), _) => OutputFormat::Json,
            (None, None) => OutputFormat::Python,
            (None, Some(path)) => format_from_extension(path)?,
        };
        let request = self.plan.into_request(chair)?;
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
        Ok(CompileConfig {
            request,
            require: self.require.map(RequireArg::verdict),
            output,
            format,
            python,
            quiet: self.quiet,
        })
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

pub(crate) fn describe(request: &CompileRequest) -> String {
    let what = match (request.motion, request.phases) {
        (Motion::Stand, PhaseSet::All) => "stand up from",
        (Motion::Stand, PhaseSet::Transfer) => "halfway up from",
        (Motion::Sit, PhaseSet::All) => "sit down on",
        (Motion::Sit, PhaseSet::Transfer) => "halfway down to",
    };
    format!("{what} a chair {} cm high", crate::number::format_g(request.chair_height_m * 100.0, 6))
}
