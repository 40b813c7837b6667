//! `stsc simulate --run SCRIPT`: a NAOqi Python script itself in the loop,
//! run under Python against the simulated NAO
//! ([`crate::simulate::naoqi`]).

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use clap::Args;

use super::ReportFormat;
use crate::error::{Error, Location};
use crate::robot::Robot;
use crate::simulate::naoqi::{RunError, ScriptEnd, ScriptOutcome, ScriptSpec, run_script};
use crate::simulate::{SimOptions, SimReport, SimVerdict, trace};
use crate::timeline::Timeline;
use crate::trials::Uncertainty;

/// The interpreter without `STSC_PYTHON`.
const PYTHON: &str = "python3";

#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Run FILE, a NAOqi Python script (`naoqi.ALProxy` or `qi.Session`),
    /// unmodified under `python3` (or `$STSC_PYTHON`) against the simulated
    /// NAO, in simulated time: this runs the script's Python code. NAO
    /// starts as FILE's motion begins when stsc can read FILE as one (a
    /// Choregraphe export, a script stsc wrote), else see `--start-from`.
    #[arg(long, requires = "file", conflicts_with_all = ["trials", "plot"])]
    pub run: bool,

    /// With `--run`: wall-clock seconds the script may run.
    #[arg(long, value_name = "S", default_value_t = 120.0, requires = "run")]
    pub timeout: f64,

    /// With `--run`: simulated seconds the script may run.
    #[arg(long, value_name = "S", default_value_t = 120.0, requires = "run")]
    pub max_time: f64,

    /// With `--run`: NAO's start pose (and where the chair is put) from this
    /// motion file's start [default: FILE's own motion; without one and
    /// without a chair, the robot's `standinit` posture].
    #[arg(long, value_name = "MOTION", requires = "run")]
    pub start_from: Option<PathBuf>,

    /// With `--run`: arguments for the script, after `--`.
    #[arg(last = true, value_name = "SCRIPT ARGS", requires = "run")]
    pub script_args: Vec<OsString>,
}

/// What `stsc simulate` passes on for `--run`.
pub(super) struct RunContext<'a> {
    pub script: &'a Path,
    pub robot: &'a Robot,
    /// The nominal options, with the chair if one was given.
    pub options: &'a SimOptions,
    pub format: ReportFormat,
    pub trace: Option<&'a Path>,
    pub require: Option<SimVerdict>,
    pub quiet: bool,
    pub trial_seed: Option<u64>,
    pub model: &'a Uncertainty,
    /// `--item`: which motion of the file NAO starts as.
    pub item: Option<&'a str>,
    /// The chair the check would judge (for the placement note).
    pub check_chair: &'a crate::chair::Chair,
}

/// Runs `stsc simulate --run`.
pub(super) fn run(ctx: RunContext<'_>, args: &RunArgs) -> Result<(), Error> {
    for (flag, v, hi) in [("--timeout", args.timeout, 86_400.0), ("--max-time", args.max_time, 3_600.0)] {
        if !v.is_finite() || v <= 0.0 || v > hi {
            return Err(Error::Usage(format!("`{flag}` must be above 0 and at most {hi} s, got `{v}`")));
        }
    }
    let script = ctx.script;
    match std::fs::metadata(script) {
        Ok(m) if m.is_file() => {}
        Ok(_) => return Err(read_error(script, "it is not a file")),
        Err(e) => return Err(read_error(script, &e.to_string())),
    }
    let mut warnings = Vec::new();
    let (start, start_what) = start_timeline(&ctx, args, &mut warnings)?;
    let (robot, mut options, variation) = match ctx.trial_seed {
        Some(seed) => {
            let variation = crate::trials::draw(ctx.model, ctx.robot, seed);
            let (robot, mut options) = variation.apply(ctx.robot, ctx.options);
            options.sensors.seed = seed;
            (robot, options, Some(variation))
        }
        None => (ctx.robot.clone(), ctx.options.clone(), None),
    };
    options.stiffness = options.stiffness.max(0.0);
    let python = std::env::var_os("STSC_PYTHON").filter(|p| !p.is_empty()).unwrap_or_else(|| PYTHON.into());
    let spec = ScriptSpec {
        python: python.clone(),
        script: script.to_path_buf(),
        args: args.script_args.clone(),
        wall_timeout_s: args.timeout,
        max_time_s: args.max_time,
        stdout_to_stderr: ctx.format == ReportFormat::Json,
        echo_stderr: true,
    };
    let run = run_script(&robot, &start, &options, &spec).map_err(|e| match e {
        RunError::Sim(e) => Error::from(e),
        RunError::Start(m) => Error::Script(m),
    })?;
    warnings.extend(run.report.warnings.iter().cloned());
    if let Some(path) = ctx.trace {
        crate::io::write_file_atomic(path, trace::csv(&run.report).as_bytes())?;
    }
    let what = format!("`{}`", script.display());
    let text = if ctx.format == ReportFormat::Json {
        crate::schema::to_json(&crate::schema::RunOutput {
            schema: "stsc-simulate-run/1",
            script: &what,
            robot: &ctx.robot.name,
            start_from: &start_what,
            trial: variation.as_ref(),
            simulation: &run.report,
            run: &run.script,
        })
    } else {
        let interpreter = run.script.python.as_ref().map_or_else(
            || format!("`{}`", python.to_string_lossy()),
            |v| format!("`{}` (Python {v})", python.to_string_lossy()),
        );
        let mut text = super::simulate::describe(&run.report, &format!("{what} run under {interpreter}"), None);
        text.push_str(&describe_script(&run.script, &run.report, &start_what));
        if let Some(v) = &variation {
            text.push_str(&super::simulate::describe_variation(v));
        }
        text
    };
    crate::io::write_output(&crate::io::Destination::Stdout, text.as_bytes())?;
    if !ctx.quiet {
        super::print_warnings(warnings.iter().map(String::as_str));
    }
    if matches!(run.script.end, ScriptEnd::TimeLimit | ScriptEnd::Timeout) {
        return Err(Error::Script(format!("the script was {}", run.script.message)));
    }
    if let Some(required) = ctx.require {
        if run.report.verdict != required {
            return Err(Error::CheckFailed(format!(
                "`--require {}`: the simulation says `{}`: {}",
                required.name(),
                run.report.verdict.name(),
                run.report.reason
            )));
        }
    }
    Ok(())
}

fn read_error(path: &Path, reason: &str) -> Error {
    Error::Read { path: path.display().to_string(), reason: reason.to_string() }
}

/// The motion NAO starts as (its start pose, the chair's placement), and
/// what it is.
fn start_timeline(
    ctx: &RunContext<'_>,
    args: &RunArgs,
    warnings: &mut Vec<String>,
) -> Result<(Timeline, String), Error> {
    let from_file = |path: &Path, warnings: &mut Vec<String>| -> Result<Timeline, Error> {
        let read = crate::read::read_file(path)?;
        if read.items.is_empty() {
            return Err(Error::invalid(Location::file(&path.display().to_string()), "the file holds no motion"));
        }
        let chair_m = ctx.options.chair.map(|c| c.height_m);
        let (item, warning) = super::item::pick_item(path, &read.items, ctx.item, chair_m)?;
        warnings.extend(read.warnings.iter().cloned());
        warnings.extend(warning);
        warnings.extend(super::check::placement_warning(path, item, ctx.check_chair));
        // Only the start matters; joints the robot lacks are left out
        // (ALMotion would refuse the script's call on them).
        let unknown = super::unknown_joints(ctx.robot, &item.timeline);
        Ok(super::drop_joints(&item.timeline, &unknown))
    };
    if let Some(path) = &args.start_from {
        return Ok((from_file(path, warnings)?, format!("`{}`", path.display())));
    }
    match from_file(ctx.script, warnings) {
        Ok(t) => Ok((t, "the script's motion".to_string())),
        Err(e) if ctx.options.chair.is_none() => {
            let posture = "standinit";
            let mut pose = crate::pose::Pose::zeros(ctx.robot);
            if let Some(p) = ctx.robot.posture(posture) {
                pose.apply(p);
            }
            warnings.push(format!(
                "stsc cannot read a motion in `{}` ({e}); NAO starts standing in `{posture}` (`--start-from` gives \
                 another start)",
                ctx.script.display()
            ));
            Ok((crate::simulate::hold_timeline(ctx.robot, &pose, 0.04), format!("the `{posture}` posture")))
        }
        Err(e) => Err(Error::Usage(format!(
            "stsc cannot read a motion in `{}` ({e}), so it does not say how NAO sits on the chair: give \
             `--start-from MOTION`, a motion file that starts in NAO's seated pose",
            ctx.script.display()
        ))),
    }
}

/// The script's lines of the text report.
fn describe_script(s: &ScriptOutcome, report: &SimReport, start: &str) -> String {
    let mut out = Vec::new();
    let mut line = format!("script: {}; {} NAOqi calls", s.message, s.calls);
    match &s.first_motion {
        Some(m) => {
            line.push_str(&format!("; its first motion, `{}`, at {:.2} s", m.call, m.time_s));
            if let Some(t) = report.first_seat_off_s {
                line.push_str(&format!(" (seat-off {:.2} s after it)", t - m.time_s));
            }
        }
        None => line.push_str("; it moved no joint"),
    }
    out.push(line);
    out.push(format!(
        "start: NAO as {start} begins, settled for {} s before the script starts",
        crate::number::format_g(report.settle_s, 6)
    ));
    for u in &s.unsupported {
        let times = if u.count == 1 { "once".to_string() } else { format!("{} times", u.count) };
        out.push(format!(
            "script: called `{}`, which stsc's simulated NAO does not have ({times}, first at {:.2} s)",
            u.call, u.first_s
        ));
    }
    for said in &s.said {
        out.push(format!("script: said \"{}\" at {:.2} s", said.text, said.time_s));
    }
    for l in &s.stderr {
        out.push(format!("script stderr: {l}"));
    }
    let mut text = out.join("\n");
    text.push('\n');
    text
}
