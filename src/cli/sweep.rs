//! `stsc sweep`.

use clap::{Args, ValueEnum};

use super::plan::PlanArgs;
use crate::error::Error;
use crate::io::{Destination, write_output};
use crate::sweep::{
    SweepTrials, TableFormat, distances, grid, heights, parse_range_cm, render, render_map, sweep_with,
};

pub const EXAMPLES: &str = "\
Examples:
  stsc sweep --chair 8..14 --step 0.25
  stsc sweep --chair 9.5..11.5 --step 0.5 --model paper --format csv
  stsc sweep --chair 8..14 --format json -o sweep.json
  stsc sweep --chair 8..14 --step 0.5 --simulate --chair-style box
  stsc sweep --chair 9..12 --step 0.5 --simulate --trials 100 --seed 7
  stsc sweep --chair 8..14 --step 1 --ankle-from-edge 0..10 --ankle-step 2
  stsc sweep --chair 8..14 --step 1 --ankle-from-edge 0..10 --simulate --trials 20 --format json -o map.json";

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Chair heights to try, centimetres: `FROM..TO` (inclusive).
    #[arg(long, value_name = "FROM..TO")]
    chair: String,

    /// Step between heights, centimetres.
    #[arg(long, value_name = "CM", default_value_t = 0.25)]
    step: f64,

    /// With `--ankle-from-edge FROM..TO`: the step between ankle-to-edge
    /// distances, centimetres (the map's second axis).
    #[arg(long, value_name = "CM", default_value_t = 1.0)]
    ankle_step: f64,

    /// Table layout (with an `--ankle-from-edge` range, `md` and `csv` are
    /// the map: a row per chair height, a column per distance).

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

    /// With `--simulate`: play every plan open loop
    /// (`angleInterpolationBezier`), without the runtime controller the
    /// generated scripts run.
    #[arg(long, requires = "simulate")]
    open_loop: bool,

    /// With `--simulate`: also run this many robustness trials at every
    /// height (`stsc simulate --trials`) and add the success rate as a
    /// column.
    #[arg(long, value_name = "N", requires = "simulate")]
    trials: Option<usize>,

    /// Seed of the trials (the same seed, the same numbers).
    #[arg(long, value_name = "S", default_value_t = 1, requires = "trials")]
    seed: u64,

    /// Trials file: ranges of the uncertainty model that override the
    /// robot's `[trials]` (docs/robustness.md).
    #[arg(long, value_name = "PATH", requires = "trials")]
    trials_file: Option<std::path::PathBuf>,

    /// No progress bar, and no line saying which file was written.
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
pub fn run(mut args: SweepArgs) -> Result<(), Error> {
    let (from, to) = parse_range_cm("--chair", &args.chair)?;
    let heights = heights(from, to, args.step)?;
    let distances = match args.plan.take_ankle_from_edge_range()? {
        Some((a, b)) => Some(distances(a, b, args.ankle_step)?),
        None if args.ankle_step != 1.0 => {
            return Err(Error::Usage("`--ankle-step` needs `--ankle-from-edge FROM..TO`".into()));
        }
        None => None,
    };
    let points = grid(&heights, distances.as_deref());
    // Any reachable height validates the options; each row compiles its own.
    let mut template = args.plan.into_request(Some(heights[0]))?;
    // Simulated plans run their runtime controller, as the scripts do.
    template.runtime_controller = args.simulate && !args.open_loop;
    let chair = template.chair;
    let output = Destination::parse(&args.output);
    let trials = match args.trials {
        Some(n) => {
            super::simulate::check_trials(n)?;
            let mut model = template.robot.trials;
            if let Some(path) = &args.trials_file {
                model = model.with_file(path)?;
            }
            Some(SweepTrials { model, n, seed: args.seed })
        }
        None => None,
    };
    let bar = match &trials {
        Some(t) => super::terminal::progress_bar((points.len() * t.n) as u64, "sweep", "trials", args.quiet),
        None => super::terminal::progress_bar(points.len() as u64, "sweep", "chairs", args.quiet),
    };
    let simulation = args.simulate.then(|| crate::simulate::SimOptions { chair: Some(chair), ..Default::default() });
    let rows = sweep_with(&template, &points, simulation.as_ref(), trials.as_ref(), &|| bar.inc(1));
    bar.finish_and_clear();
    let format = match args.format {
        TableArg::Md => TableFormat::Markdown,
        TableArg::Csv => TableFormat::Csv,
        TableArg::Json => TableFormat::Json,
    };
    let text = if distances.is_some() { render_map(&rows, format) } else { render(&rows, format) };
    write_output(&output, text.as_bytes())?;
    if let (Some(path), false) = (output.path(), args.quiet) {
        let kind = match format {
            TableFormat::Markdown => "Markdown table",
            TableFormat::Csv => "CSV table",
            TableFormat::Json => "JSON rows",
        };
        let what = if distances.is_some() { "cells of chair height by ankle distance" } else { "chair heights" };
        eprintln!("stsc: wrote `{}`: {kind} of {} {what}", path.display(), rows.len());
    }
    Ok(())
}
