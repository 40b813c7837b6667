//! The command line: clap definitions, turned into validated
//! configurations before anything runs, then dispatched to the library.

mod check;
mod compile;
mod convert;
mod inspect;
mod output;
mod plan;
mod plot;
mod simulate;
mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::Error;

const EXAMPLES: &str = "\
Examples:
  stsc compile --chair 11 -o stand.py                  stand up from an 11 cm chair (NAOqi script)
  stsc compile --chair 10.5 --pose my-seated.toml --final standinit -o stand.py
  stsc compile --chair 11 --model paper --phases transfer -o halfway.py
  stsc compile --chair 11 --motion sit -o sit.py       sit down instead
  stsc compile --chair 11 --format json -o plan.json   every stage's values
  stsc compile --chair 11 -o - | less                  to standard output
  stsc plot --chair 11 -o stand.html                   pictures of the motion and its check
  stsc simulate --chair 11                             does it stand up on a physics model?

Exit status: 0 success (warnings go to stderr), 1 internal error, 2 bad input,
3 a required check failed, 4 the output could not be written.";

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
}

/// Runs stsc with the process's arguments and returns its exit status.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with status 0; usage errors to
            // stderr with status 2, as clap prints them.
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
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
        Ok(crate::stability::CheckOptions {
            step_s: self.check_step,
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

/// Prints warnings to stderr, one per line.
pub(crate) fn print_warnings<'a>(warnings: impl IntoIterator<Item = &'a str>) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}
