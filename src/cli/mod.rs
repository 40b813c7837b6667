//! The command line: clap definitions, turned into validated
//! configurations before anything runs, then dispatched to the library.

mod compile;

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
    }
}

/// Prints warnings to stderr, one per line.
pub(crate) fn print_warnings<'a>(warnings: impl IntoIterator<Item = &'a str>) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}
