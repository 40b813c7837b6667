//! `stsc convert`.

use std::path::PathBuf;

use clap::Args;

use super::output::OutputArgs;
use crate::emit::{OutputFormat, write_timeline};
use crate::error::Error;
use crate::io::{ensure_not_an_input, write_written};
use crate::read::read_file;
use crate::timeline::Timeline;

pub const EXAMPLES: &str = "\
Examples:
  stsc convert arm_dance.crg -o arm_dance.py --runtime none
  stsc convert stand.py -o stand.xar
  stsc convert stand.xar -o Stand/                   a Choregraphe project folder
  stsc convert poses.xap --item StandInit -o standinit.py
  stsc convert TurnLeft60.motion -o turn.py
  stsc convert pepper.xar --drop-unknown-joints -o nao.py   leave out joints NAO lacks";

#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The motion file or project folder to read.
    #[arg(value_name = "IN")]
    input: PathBuf,

    /// The timeline to convert when the input holds several (a box or pose
    /// name) [default: the first].
    #[arg(long, value_name = "NAME")]
    item: Option<String>,

    #[command(flatten)]
    output: OutputArgs,

    /// Robot the motion is for (`nao-v5`, `nao-v6` or a description file):
    /// its joints, limits and the preflight's safe speeds [default:
    /// nao-v5].
    #[arg(long, value_name = "NAME|FILE")]
    robot: Option<String>,

    /// Leave out the curves of joints the robot does not have (with a
    /// warning) instead of refusing the motion: ALMotion rejects a whole
    /// motion that names one.
    #[arg(long)]
    drop_unknown_joints: bool,

    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

/// Runs `stsc convert`.
pub fn run(args: ConvertArgs) -> Result<(), Error> {
    let robot = super::load_robot(args.robot.as_deref())?;
    ensure_not_an_input(&crate::io::Destination::parse(&args.output.output), &[args.input.as_path()])?;
    let motion = read_file(&args.input)?;
    let item = match &args.item {
        Some(name) => motion.items.iter().find(|i| i.name.as_deref() == Some(name.as_str())).ok_or_else(|| {
            let names: Vec<String> =
                motion.items.iter().filter_map(|i| i.name.as_ref()).map(|n| format!("`{n}`")).collect();
            Error::Usage(format!("`{}` has no timeline `{name}`; it has {}", args.input.display(), names.join(", ")))
        })?,
        None => motion
            .items
            .first()
            .ok_or_else(|| Error::Usage(format!("`{}` holds no motion timeline to convert", args.input.display())))?,
    };
    let box_name = item.name.as_deref().and_then(|n| n.rsplit('/').next()).unwrap_or("Timeline").to_string();
    let mut out = args.output.into_config(&robot, &box_name)?;
    if out.format == OutputFormat::Json {
        return Err(Error::Usage("`convert` writes motion files; JSON is `stsc compile`'s report".into()));
    }
    ensure_not_an_input(&out.dest, &[args.input.as_path()])?;
    let mut notes: Vec<String> = motion.warnings.clone();
    if motion.items.len() > 1 && args.item.is_none() {
        let names: Vec<String> =
            motion.items.iter().filter_map(|i| i.name.as_ref()).map(|n| format!("`{n}`")).collect();
        notes.push(format!(
            "the input holds {} timelines ({}); converting the first (use `--item`)",
            motion.items.len(),
            names.join(", ")
        ));
    }
    let unknown = super::unknown_joints(&robot, &item.timeline);
    if !unknown.is_empty() && !args.drop_unknown_joints {
        return Err(Error::invalid(
            crate::error::Location::file(&args.input.display().to_string()),
            format!(
                "drives {}, which `{}` does not have; ALMotion refuses a motion with an unknown joint: pass \
                 `--drop-unknown-joints` to leave them out, or `--robot` for another robot",
                super::joint_list(&unknown),
                robot.name
            ),
        ));
    }
    notes.extend(super::dropped_joints_warning(&robot, &unknown));
    let mut timeline = super::drop_joints(&item.timeline, &unknown);
    notes.extend(
        crate::stability::limit_violations(&robot, &timeline, 0.01)
            .into_iter()
            .map(|v| format!("{} (on `{}`; ALMotion clamps to the limits)", v.message, robot.name)),
    );
    if matches!(out.format, OutputFormat::Python | OutputFormat::PySimplified) {
        if let Some(note) = shift_to_first_frame(&mut timeline) {
            notes.push(note);
        }
    }
    out.emit.python.comments =
        vec![format!("Converted by stsc {} from {}.", env!("CARGO_PKG_VERSION"), args.input.display())];
    let written = write_timeline(&timeline, out.format, &out.emit)?;
    write_written(&out.dest, &written, out.force)?;
    if !args.quiet {
        super::print_warnings(notes.iter().map(String::as_str));
        let target = out.dest.path().map_or("standard output".to_string(), |p| format!("`{}`", p.display()));
        eprintln!(
            "stsc: wrote {target} ({}): {} joints, {} keys, {:.2} s",
            out.format.name(),
            timeline.curves.iter().filter(|c| !c.muted).count(),
            timeline.curves.iter().map(|c| c.keys.len()).sum::<usize>(),
            timeline.duration_s()
        );
    }
    Ok(())
}

/// ALMotion needs every first key after time 0 (formats.md §3.4); real
/// exports and Webots motions start at 0. Shift the whole motion later by
/// whole frames until every first key is at least one frame in, and say so.
fn shift_to_first_frame(timeline: &mut Timeline) -> Option<String> {
    let frame = 1.0 / f64::from(timeline.fps.max(1));
    let earliest = timeline
        .curves
        .iter()
        .filter(|c| !c.muted)
        .filter_map(|c| c.keys.first())
        .map(|k| k.time_s)
        .fold(f64::INFINITY, f64::min);
    if !earliest.is_finite() || earliest >= frame - 1e-9 {
        return None;
    }
    let frames = ((frame - earliest) / frame - 1e-9).ceil().max(1.0);
    let shift = frames * frame;
    for curve in &mut timeline.curves {
        for key in &mut curve.keys {
            key.time_s += shift;
        }
        if let Some(first) = curve.keys.first_mut() {
            // The first handle reaches back to time 0 again.
            first.left.dt_s = -first.time_s / 3.0;
            first.left.dv = 0.0;
        }
    }
    Some(format!(
        "the motion starts with a key at {:.3} s; shifted it {:.0} ms later so that every first key comes after time 0, as ALMotion needs",
        earliest,
        shift * 1000.0
    ))
}
