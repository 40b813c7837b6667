//! `stsc sweep`.

use clap::{Args, ValueEnum};

use super::plan::PlanArgs;
use crate::error::Error;
use crate::io::{Destination, write_output};
use crate::sweep::{TableFormat, heights, parse_range_cm, render, sweep_with};

pub const EXAMPLES: &str = "\
Examples:
  stsc sweep --chair 8..14 --step 0.25
  stsc sweep --chair 9.5..11.5 --step 0.5 --model paper --format csv
  stsc sweep --chair 8..14 --format json -o sweep.json
  stsc sweep --chair 8..14 --step 0.5 --simulate --chair-style box";

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Chair heights to try, centimetres: `FROM..TO` (inclusive).
    #[arg(long, value_name = "FROM..TO")]
    chair: String,

    /// Step between heights, centimetres.
    #[arg(long, value_name = "CM", default_value_t = 0.25)]
    step: f64,

    /// Table layout.
    #[arg(long, value_enum, default_value_t = TableArg::Md)]
    format: TableArg,

    /// Output file, or `-` for standard output.
    #[arg(short, long, value_name = "PATH", default_value = "-")]
    output: String,

    #[command(flatten)]
    plan: PlanArgs,

    /// Also simulate every motion on the rigid-body NAO and add its verdict
    /// as a column (`stsc simulate`; about 0.3 s per height and core).
    #[arg(long)]
    simulate: bool,

    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TableArg {
    /// A Markdown table.
    #[value(alias = "markdown")]
    Md,
    /// Comma-separated values, one header row.
    Csv,
    /// A JSON array of rows.
    Json,
}

/// Runs `stsc sweep`.
pub fn run(args: SweepArgs) -> Result<(), Error> {
    let (from, to) = parse_range_cm("--chair", &args.chair)?;
    let heights = heights(from, to, args.step)?;
    // Any reachable height validates the options; each row compiles its own.
    let template = args.plan.into_request(Some(heights[0]))?;
    let chair = template.chair;
    let output = Destination::parse(&args.output);
    let bar = super::terminal::progress_bar(heights.len() as u64, "sweep", "chairs", args.quiet);
    let simulation = args.simulate.then(|| crate::simulate::SimOptions { chair: Some(chair), ..Default::default() });
    let rows = sweep_with(&template, &heights, simulation.as_ref(), &|| bar.inc(1));
    bar.finish_and_clear();
    let format = match args.format {
        TableArg::Md => TableFormat::Markdown,
        TableArg::Csv => TableFormat::Csv,
        TableArg::Json => TableFormat::Json,
    };
    write_output(&output, render(&rows, format).as_bytes())
}
