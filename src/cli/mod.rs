//! The command line: clap definitions, turned into validated
//! configurations before anything runs, then dispatched to the library.

mod check;
mod compile;
mod convert;
mod feasible;
pub(crate) mod inspect;
mod item;
mod manual;
mod output;
mod plan;
mod plot;
mod run;
mod simulate;
mod sweep;
mod terminal;

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

use crate::error::Error;
use crate::robot::{Robot, RobotSource};
use crate::timeline::Timeline;

const EXAMPLES: &str = "\
Examples:
  stsc compile --chair 11 -o stand.py                  stand up from an 11 cm chair (NAOqi script)
  stsc compile --chair 10.5 --pose my-seated.toml --final standinit -o stand.py
  stsc compile --chair 11 --model paper --phases transfer --allow-infeasible -o halfway.py
  stsc compile --chair 11 --motion sit -o sit.py       sit down instead
  stsc compile --chair 11 --format json -o plan.json   every stage's values
  stsc compile --chair 11 -o - | less                  to standard output
  stsc plot --chair 11 -o stand.html                   pictures of the motion and its check
  stsc simulate --chair 11                             does it stand up on a physics model?

Exit status: 0 success (warnings go to stderr), 1 internal error, 2 bad input,
3 the motion failed its check (nothing written), 4 the output could not be written,
5 a script `simulate --run` ran did not start or finish in time.";

/// stsc compiles sit-to-stand motions for the NAO humanoid: a chair height
/// and a seated pose in, Choregraphe timelines out.
#[derive(Debug, Parser)]
#[command(name = "stsc", version, about, long_about = None, after_help = EXAMPLES, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Compile a motion that stands NAO up from a chair (or sits it down).
    #[command(after_help = compile::EXAMPLES)]
    Compile(Box<compile::CompileArgs>),
    /// Summarise a motion file: format, timing, joints, key counts, limits.
    #[command(after_help = inspect::EXAMPLES)]
    Inspect(Box<inspect::InspectArgs>),
    /// Convert a motion between Choregraphe, Webots and stsc's formats.
    #[command(after_help = convert::EXAMPLES)]
    Convert(Box<convert::ConvertArgs>),
    /// Check a motion for stability and limits on the whole-body robot model.
    #[command(after_help = check::EXAMPLES)]
    Check(Box<check::CheckCommandArgs>),
    /// Compile and check a motion for a range of chair heights, one table row each.
    #[command(after_help = sweep::EXAMPLES)]
    Sweep(Box<sweep::SweepArgs>),
    /// Draw a motion: joint curves, balance against the soles, side views of NAO (SVG or HTML).
    #[command(after_help = plot::EXAMPLES)]
    Plot(Box<plot::PlotArgs>),
    /// Simulate a motion on a rigid-body NAO sitting on a rigid chair: does it
    /// really stand up?
    #[command(after_help = simulate::EXAMPLES)]
    Simulate(Box<simulate::SimulateArgs>),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    #[command(after_help = manual::COMPLETIONS_EXAMPLES)]
    Completions(manual::CompletionsArgs),
    /// Print stsc's manual page (roff), every command and option included.
    #[command(after_help = manual::MAN_EXAMPLES)]
    Man(manual::ManArgs),
}

/// Runs stsc with the process's arguments and returns its exit status.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // Help and version go to stdout with status 0.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // Usage errors are one line with status 2, like every error.
            let args: Vec<String> = std::env::args().skip(1).collect();
            eprintln!("{}", usage_error(&e, &args));
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_status())
        }
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Compile(args) => compile::run(*args),
        Command::Sweep(args) => sweep::run(*args),
        Command::Check(args) => check::run(*args),
        Command::Inspect(args) => inspect::run(*args),
        Command::Convert(args) => convert::run(*args),
        Command::Plot(args) => plot::run(*args),
        Command::Simulate(args) => simulate::run(*args),
        Command::Completions(args) => manual::completions(&args),
        Command::Man(args) => manual::man(&args),
    }
}

/// One line for a command-line error clap found: its message with the
/// details clap puts on further lines (the missing arguments, the possible
/// values, a tip), and where to read more. `args` are the process's
/// arguments, to name the command whose help to read.
fn usage_error(e: &clap::Error, args: &[String]) -> String {
    let command = Cli::command();
    let names: Vec<&str> = command.get_subcommands().map(|c| c.get_name()).filter(|n| *n != "help").collect();
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
        return format!("error: no command given; expected one of {} (see `stsc --help`)", list.join(", "));
    }
    let help = match args.iter().find(|a| names.contains(&a.as_str())) {
        Some(name) => format!("stsc {name} --help"),
        None => "stsc --help".to_string(),
    };
    let mut line = String::new();
    for part in e.render().to_string().lines().map(str::trim) {
        if part.is_empty() || part.starts_with("Usage:") || part.starts_with("For more information") {
            continue;
        }
        if !line.is_empty() {
            line.push_str(if line.ends_with(':') || part.starts_with('[') {
                " "
            } else if part.starts_with("tip:") {
                "; "
            } else {
                ", "
            });
        }
        line.push_str(part);
    }
    if !line.starts_with("error:") {
        line.insert_str(0, "error: ");
    }
    format!("{line} (see `{help}`)")
}

/// The robot a `--robot` value names: a built-in description
/// ([`crate::robot::BUILTIN_NAMES`]) or a description file; the built-in
/// NAO V5 without one.
pub(crate) fn load_robot(arg: Option<&str>) -> Result<Robot, Error> {
    match arg {
        Some(text) => load_description("--robot", text),
        None => Ok(Robot::nao_v5()),
    }
}

/// The description `text` names for `flag` (`--robot`, `--model`): a
/// built-in name or a file; a name that is neither says so.
pub(crate) fn load_description(flag: &str, text: &str) -> Result<Robot, Error> {
    let source = RobotSource::parse(text);
    if let RobotSource::File(path) = &source {
        if !path.exists() {
            let names: Vec<String> = crate::robot::BUILTIN_NAMES.iter().map(|n| format!("`{n}`")).collect();
            return Err(Error::Usage(format!(
                "`{flag}`: `{text}` is neither a built-in description ({}) nor a file",
                names.join(", ")
            )));
        }
    }
    Robot::load(&source)
}

/// The joints that unmuted curves of `timeline` drive and `robot` does not
/// have, each once, in the timeline's order. ALMotion refuses a whole
/// `angleInterpolation` call that names one of them; muted curves are
/// never sent, so they do not count.
pub(crate) fn unknown_joints(robot: &Robot, timeline: &Timeline) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for curve in timeline.curves.iter().filter(|c| !c.muted && robot.joint_index(&c.joint).is_none()) {
        if !names.contains(&curve.joint) {
            names.push(curve.joint.clone());
        }
    }
    names
}

/// `timeline` without the unmuted curves of the joints `names`.
pub(crate) fn drop_joints(timeline: &Timeline, names: &[String]) -> Timeline {
    let mut kept = timeline.clone();
    kept.curves.retain(|c| c.muted || !names.contains(&c.joint));
    kept
}

/// Joint names as a list for messages: `` `A`, `B` ``.
pub(crate) fn joint_list(names: &[String]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// The one warning `check` and `simulate` print about the joints they
/// leave out of their analysis; `hint` says how to leave them out of the
/// motion itself.
pub(crate) fn ignored_joints_warning(robot: &Robot, names: &[String], hint: &str) -> Option<String> {
    (!names.is_empty()).then(|| {
        format!(
            "ignored {}: not joints of `{}` (ALMotion refuses a motion that drives them; {hint})",
            joint_list(names),
            robot.name
        )
    })
}

/// The warning `convert` and `check` print for the joints
/// `--drop-unknown-joints` removed.
pub(crate) fn dropped_joints_warning(robot: &Robot, names: &[String]) -> Option<String> {
    (!names.is_empty()).then(|| format!("dropped {}: not joints of `{}`", joint_list(names), robot.name))
}

/// How a command writes its report (`inspect`, `check`, `simulate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ReportFormat {
    /// Aligned text for people.
    #[value(alias = "txt")]
    Text,
    /// JSON (`docs/json-format.md`).
    Json,
}

impl ReportFormat {
    /// The format `--format` and the `--json` shorthand ask for.
    pub(crate) fn pick(format: Option<ReportFormat>, json: bool) -> ReportFormat {
        match (format, json) {
            (Some(f), _) => f,
            (None, true) => ReportFormat::Json,
            (None, false) => ReportFormat::Text,
        }
    }
}

/// How strictly motions are checked (`compile`, `check`, `sweep`).
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct CheckArgs {
    /// How far inside the support polygon the CoP must stay once the hips
    /// are off the seat, centimetres.
    #[arg(long, value_name = "CM", default_value_t = 1.0)]
    margin: f64,

    /// Table 1's Back/Middle and Middle/Front boundaries, centimetres in
    /// front of the ankles.
    #[arg(long, value_name = "BACK,FRONT", default_value = "-2,2", allow_hyphen_values = true)]
    regions: String,

    /// Sampling period of the check, seconds (ALMotion's DCM runs every
    /// 10 ms).
    #[arg(long, value_name = "S", default_value_t = 0.01)]
    check_step: f64,

    /// NAOqi stiffness of every motor, 0 to 1: the check's torque limits
    /// (and the simulation's motor caps) are the efforts times this.
    #[arg(long, value_name = "0..1", default_value_t = 1.0)]
    stiffness: f64,

    /// Which ZMP the CoP rules judge: the exact `multibody` one, or the
    /// `point-mass` estimate of stsc's first check (a comparison).
    #[arg(long, value_enum, value_name = "MODEL", default_value = "multibody")]
    zmp: ZmpArg,
    /// How close the robot's shells may come to the chair (and, but for the
    /// soles, to the floor), millimetres: the planner keeps it, the check
    /// requires it.
    #[arg(long, value_name = "MM", default_value_t = crate::stability::DEFAULT_CLEARANCE_M * 1000.0)]
    clearance: f64,
}

/// `--zmp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ZmpArg {
    Multibody,
    PointMass,
}

impl CheckArgs {
    pub(crate) fn into_options(self) -> Result<crate::stability::CheckOptions, Error> {
        if !self.margin.is_finite() || !(0.0..=10.0).contains(&self.margin) {
            return Err(Error::Usage(format!("`--margin` must be between 0 and 10 cm, got `{}`", self.margin)));
        }
        let bounds: Vec<f64> =
            self.regions.split(',').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| {
                Error::Usage(format!(
                    "`--regions` must be two numbers in centimetres, like `-2,2`, got `{}`",
                    self.regions
                ))
            })?;
        let [back, front] = bounds[..] else {
            return Err(Error::Usage(format!(
                "`--regions` must be two numbers in centimetres, like `-2,2`, got `{}`",
                self.regions
            )));
        };
        if !(back.is_finite() && front.is_finite() && back < front) {
            return Err(Error::Usage(format!(
                "`--regions`: the back boundary must be below the front one, got `{}`",
                self.regions
            )));
        }
        if !self.check_step.is_finite() || !(0.001..=0.1).contains(&self.check_step) {
            return Err(Error::Usage(format!(
                "`--check-step` must be between 0.001 and 0.1 s, got `{}`",
                self.check_step
            )));
        }
        let stiffness = self.stiffness()?;
        if !self.clearance.is_finite() || !(0.0..=100.0).contains(&self.clearance) {
            return Err(Error::Usage(format!("`--clearance` must be between 0 and 100 mm, got `{}`", self.clearance)));
        }
        Ok(crate::stability::CheckOptions {
            step_s: self.check_step,
            clearance_m: self.clearance / 1000.0,
            chair_height_m: None,
            regions_m: (back / 100.0, front / 100.0),
            margin_m: self.margin / 100.0,
            stiffness,
            zmp_model: match self.zmp {
                ZmpArg::Multibody => crate::stability::ZmpModel::Multibody,
                ZmpArg::PointMass => crate::stability::ZmpModel::PointMass,
            },
            ..crate::stability::CheckOptions::default()
        })
    }

    /// `--stiffness`, checked.
    pub(crate) fn stiffness(&self) -> Result<f64, Error> {
        if !self.stiffness.is_finite() || !(0.0..=1.0).contains(&self.stiffness) {
            return Err(Error::Usage(format!("`--stiffness` must be between 0 and 1, got `{}`", self.stiffness)));
        }
        Ok(self.stiffness)
    }
}

/// Prints warnings to stderr, one per line, each after `warning: `; a line
/// that already starts with `note: ` ([`plan_messages`]) is printed as it
/// is.
pub(crate) fn print_warnings<'a>(warnings: impl IntoIterator<Item = &'a str>) {
    for w in warnings {
        if w.starts_with(NOTE) {
            eprintln!("{w}");
        } else {
            eprintln!("warning: {w}");
        }
    }
}

const NOTE: &str = "note: ";

/// The planner's messages as [`print_warnings`] prints them: a warning for
/// what the user should act on, a `note: ` for what the plan already dealt
/// with ([`crate::stages::Warning::is_note`]).
pub(crate) fn plan_messages(warnings: &[crate::stages::Warning]) -> impl Iterator<Item = String> + '_ {
    warnings.iter().map(|w| if w.is_note() { format!("{NOTE}{}", w.message) } else { w.message.clone() })
}
