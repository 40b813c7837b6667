//! `stsc inspect`.

use std::path::PathBuf;

use clap::Args;

use super::ReportFormat;
use crate::error::Error;
use crate::io::{Destination, write_output};
use crate::read::read_file;
use crate::read::summary::{render_text, summarize};

pub const EXAMPLES: &str = "\
Examples:
  stsc inspect stand.py
  stsc inspect arm_dance.crg --json
  stsc inspect MyProject/                 a Choregraphe project folder";

#[derive(Debug, Args)]
pub struct InspectArgs {
    /// A motion file or project folder.
    #[arg(value_name = "FILE")]
    file: PathBuf,

    /// Robot to check the joints and limits against: `nao-v5`, `nao-v6` or
    /// a description file [default: nao-v5].
    #[arg(long, value_name = "NAME|FILE")]
    robot: Option<String>,

    /// Report format [default: text].
    #[arg(long, value_enum, value_name = "FORMAT", conflicts_with = "json")]
    format: Option<ReportFormat>,

    /// Write the summary as JSON (`--format json`).
    #[arg(long)]
    json: bool,

    /// Output file, or `-` for standard output.
    #[arg(short, long, value_name = "PATH", default_value = "-")]
    output: String,
}

/// Runs `stsc inspect`.
pub fn run(args: InspectArgs) -> Result<(), Error> {
    let robot = super::load_robot(args.robot.as_deref())?;
    let output = Destination::parse(&args.output);
    crate::io::ensure_not_an_input(&output, &[args.file.as_path()])?;
    let motion = read_file(&args.file)?;
    let summary = summarize(&motion, &robot);
    let text = if ReportFormat::pick(args.format, args.json) == ReportFormat::Json {
        crate::json::to_json(&summary)
    } else {
        render_text(&summary)
    };
    write_output(&output, text.as_bytes())
}
