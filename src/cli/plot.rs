//! `stsc plot`.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use super::plan::{PlanArgs, chair_m};
use crate::error::Error;
use crate::io::{Destination, write_output};
use crate::plot::{PlotData, PlotFormat, View, render};
use crate::search::compile;
use crate::stability::check;

pub const EXAMPLES: &str = "\
Examples:
  stsc plot --chair 11 -o stand.svg                   all three pictures, stacked
  stsc plot --chair 11 -o stand.html                  one page with a summary table
  stsc plot --chair 11 --view balance -o balance.svg
  stsc plot --chair 11 --motion sit --model paper -o sit.svg
  stsc plot stand.py -o stand.svg                     a motion file (the chair is inferred)
  stsc plot StandUp.cbl --item \"Sit down on chair\" --chair 11 -o sit.html
  stsc plot sweep.json -o rate.svg                    a sweep's JSON: success rate, map
  stsc plot stool.json box.json --view rate -o rate.svg   one series per file

Render a picture to PNG with scripts/render-plots.sh (headless Chromium).";

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A motion file to plot (any format stsc reads), or one or more sweep
    /// results (`stsc sweep --format json`, `.json`): the success rate
    /// against chair height and the chair height x ankle-to-edge map;
    /// without FILE, `--chair` compiles the motion to plot.
    #[arg(value_name = "FILE")]
    files: Vec<PathBuf>,

    /// Seat height above the floor, centimetres: the chair to compile for
    /// (without FILE), or the chair FILE's motion uses [default with FILE:
    /// inferred from a seated first pose].
    #[arg(long, value_name = "CM", allow_negative_numbers = true)]
    chair: Option<f64>,

    /// The timeline of FILE to plot, by name; a box stsc wrote with a plan
    /// per chair height by its name, its plan nearest `--chair` [default:
    /// the first, or the first box's plan nearest `--chair`].
    #[arg(long, value_name = "NAME")]
    item: Option<String>,

    /// Output file, or `-` for standard output; the format follows the
    /// extension (`.svg`, `.html`) unless `--format` says.
    #[arg(short, long, value_name = "PATH", default_value = "-")]
    output: String,

    /// Output format [default: from the extension, `svg` for stdout].
    #[arg(long, value_enum, value_name = "FORMAT")]
    format: Option<FormatArg>,

    /// Which picture: all stacked, or one (`rate` and `map` for sweeps).
    #[arg(long, value_enum, default_value_t = ViewArg::All)]
    view: ViewArg,

    /// Planning options (with FILE only `--robot` and the check options
    /// apply).
    #[command(flatten)]
    plan: PlanArgs,

    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    /// One SVG document.
    Svg,
    /// One self-contained HTML page (inline SVG and CSS) with a summary table.
    Html,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ViewArg {
    /// Joint curves, balance and side view, stacked.
    All,
    /// Every driven joint's angle over time.
    Curves,
    /// CoM and CoP against the support polygon and Table 1's regions.
    Balance,
    /// Side view of NAO at several instants.
    Figure,
    /// A sweep's success rate (95 % Wilson interval) against chair height.
    Rate,
    /// A sweep's chair height x ankle-to-edge map, as a heat map.
    Map,
}

fn format_from_extension(path: &Path) -> Result<PlotFormat, Error> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => Ok(PlotFormat::Svg),
        Some("html" | "htm") => Ok(PlotFormat::Html),
        _ => Err(Error::Usage(format!(
            "cannot tell the format of `{}` from its extension; use `.svg` or `.html`, or pass `--format`",
            path.display()
        ))),
    }
}

/// Runs `stsc plot`.
pub fn run(args: PlotArgs) -> Result<(), Error> {
    let output = Destination::parse(&args.output);
    let format = match (args.format, output.path()) {
        (Some(FormatArg::Svg), _) | (None, None) => PlotFormat::Svg,
        (Some(FormatArg::Html), _) => PlotFormat::Html,
        (None, Some(path)) => format_from_extension(path)?,
    };
    if is_sweep(&args.files) {
        return run_sweep(&args, &output, format);
    }
    let view = match args.view {
        ViewArg::All => View::All,
        ViewArg::Curves => View::Curves,
        ViewArg::Balance => View::Balance,
        ViewArg::Figure => View::Figure,
        ViewArg::Rate | ViewArg::Map => {
            return Err(Error::Usage(
                "`--view rate` and `--view map` draw a sweep: give its JSON (`stsc sweep --format json -o sweep.json`)"
                    .into(),
            ));
        }
    };
    if args.files.len() > 1 {
        return Err(Error::Usage(format!(
            "`stsc plot` draws one motion FILE (or several sweep `.json` files), got {}",
            args.files.len()
        )));
    }
    let chair = args.chair.map(|cm| chair_m("--chair", cm)).transpose()?;
    // Printed once the plot is written: a plot that fails says only its error.
    let mut warnings: Vec<String> = Vec::new();
    let (text, what, verdict) = match (args.files.first(), chair) {
        (None, None) if !args.plan.has_chair_file() => {
            return Err(Error::Usage("`stsc plot` needs a motion FILE or `--chair CM` to compile one".into()));
        }
        (None, chair) => {
            if args.item.is_some() {
                return Err(Error::Usage("`--item` picks a timeline of a FILE; there is none".into()));
            }
            let request = args.plan.into_request(chair)?;
            let compiled = compile(&request)?;
            warnings.extend(super::plan_messages(&compiled.warnings));
            let title = super::compile::describe(&request);
            let data = PlotData::compiled(&request.robot, &compiled, &title);
            (render(&data, view, format), title, compiled.check.verdict)
        }
        (Some(path), chair) => {
            let chair_given = chair.is_some() || args.plan.has_chair_file();
            let (robot, mut options) = args.plan.check_setup(chair)?;
            let motion = crate::read::read_file(path)?;
            warnings.extend(motion.warnings.iter().cloned());
            let (item, warning) = super::item::pick_item(path, &motion.items, args.item.as_deref(), chair)?;
            warnings.extend(warning);
            super::check::on_plan_chair(&mut options, item, chair_given);
            warnings.extend(super::check::placement_warning(path, item, &options.chair));
            let report = check(&robot, &item.timeline, &options);
            let title = match &item.name {
                Some(name) => format!("`{}`, item `{name}`", path.display()),
                None => format!("`{}`", path.display()),
            };
            let data = PlotData::new(&robot, &item.timeline, &report, &title);
            (render(&data, view, format), title, report.verdict)
        }
    };
    write_output(&output, text.as_bytes())?;
    if !args.quiet {
        super::print_warnings(warnings.iter().map(String::as_str));
        announce(&output, format, &format!("{what} (check: {})", verdict.name()));
    }
    Ok(())
}

/// Whether the FILEs are sweep results: a `.json` extension (no motion
/// format stsc reads is JSON).
fn is_sweep(files: &[PathBuf]) -> bool {
    files.iter().any(|f| f.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("json")))
}

/// `stsc plot sweep.json ...`: the sweep pictures.
fn run_sweep(args: &PlotArgs, output: &Destination, format: PlotFormat) -> Result<(), Error> {
    use crate::plot::sweep::{SweepView, parse_sweep, sweep_html, sweep_svg};
    if args.chair.is_some() || args.item.is_some() {
        return Err(Error::Usage("a sweep's plot takes no `--chair` or `--item`: the sweep says what it holds".into()));
    }
    let view = match args.view {
        ViewArg::All => SweepView::All,
        ViewArg::Rate => SweepView::Rate,
        ViewArg::Map => SweepView::Map,
        other => {
            return Err(Error::Usage(format!(
                "`--view {}` draws a motion; a sweep's views are `all`, `rate` and `map`",
                other.to_possible_value().map_or(String::new(), |v| v.get_name().to_string())
            )));
        }
    };
    let mut files = Vec::with_capacity(args.files.len());
    for path in &args.files {
        let name = path.display().to_string();
        if !is_sweep(std::slice::from_ref(path)) {
            return Err(Error::Usage(format!(
                "`{name}` is not a sweep's `.json`; plot a motion file alone, or sweeps together"
            )));
        }
        let text = crate::io::read_text(path, crate::io::MAX_MOTION_BYTES)?;
        files.push(parse_sweep(&name, &text)?);
    }
    let text = match format {
        PlotFormat::Svg => sweep_svg(&files, view)?,
        PlotFormat::Html => sweep_html(&files, view)?,
    };
    write_output(output, text.as_bytes())?;
    if !args.quiet {
        announce(output, format, &crate::plot::sweep::describe(&files));
    }
    Ok(())
}

/// The line saying what was written where: `stsc: wrote `x.svg`: SVG plot of ...`.
fn announce(output: &Destination, format: PlotFormat, what: &str) {
    let target = match output.path() {
        Some(p) => format!("`{}`", p.display()),
        None => "standard output".into(),
    };
    let kind = match format {
        PlotFormat::Svg => "SVG",
        PlotFormat::Html => "HTML",
    };
    eprintln!("stsc: wrote {target}: {kind} plot of {what}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_pick_the_format() {
        assert_eq!(format_from_extension(Path::new("a.SVG")).unwrap(), PlotFormat::Svg);
        assert_eq!(format_from_extension(Path::new("a.htm")).unwrap(), PlotFormat::Html);
        assert!(format_from_extension(Path::new("a.png")).is_err());
        assert!(format_from_extension(Path::new("noext")).is_err());
    }
}
