//! `stsc simulate`: the motion played on the rigid-body NAO.

use std::path::PathBuf;

use crate::schema::{KinematicCheck, SimulateOutput};
use clap::{Args, ValueEnum};

use super::ReportFormat;
use super::plan::PlanArgs;
use crate::error::Error;
use crate::io::write_file_atomic;
use crate::number::format_mm;
use crate::plot::{Phase, PlotData};
use crate::robot::Robot;
use crate::search::compile;
use crate::simulate::{Program, SimOptions, SimReport, SimVerdict, simulate_program, trace};
use crate::stability::{CheckOptions, Extent, check};
use crate::trials::{Outcome, TrialsReport, Uncertainty, Variation};

pub const EXAMPLES: &str = "\
Examples:
  stsc simulate --chair 11                        compile the default plan, then simulate it
  stsc simulate --chair 10 --chair-style box      a solid chair: the feet cannot go under it
  stsc simulate --chair 11 --rise-time 2 --format json   the report as JSON
  stsc simulate stand.py --chair 11 --trace t.csv a motion file; a CSV row per 10 ms
  stsc simulate StandUp.cbl --chair 11            the plan a box library plays on that chair
  stsc simulate --chair 9 --require stood         exit status 3 unless it stands up
  stsc simulate --chair 11 --plot sim.svg         CoM, CoP and heights against the check
  stsc simulate --chair 10 --trials 200 --seed 7  robustness trials: the success rate
  stsc simulate --chair 10 --trial-seed K --plot worst.svg   replay one trial alone
  stsc simulate --run stand.py --chair 11         run the script itself (its Python!) against the simulated NAO

With FILE the plan options (--motion, --pose, --rise-time, ...) do not apply.
Exit status: 0 the simulation ran (whatever the verdict), 2 bad input,
3 `--require stood` and it did not stand, 4 the trace or plot could not be\nwritten, 5 `--run`: the script could not start or ran past a time limit.";

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Motion file to simulate (any format stsc reads); without it the motion
    /// is compiled from the plan options first.
    #[arg(
        value_name = "FILE",
        conflicts_with_all = [
            "motion", "phases", "model", "pose", "pose_from", "final_posture", "target_com", "tuck", "arms",
            "prepare_time", "transfer_time", "ankle_lag", "rise_time", "rise_waypoints", "lead_in",
            "fps", "key_every", "margin", "regions", "check_step",
        ]
    )]
    file: Option<PathBuf>,

    /// Seat height above the floor, centimetres [default: the chair file's;
    /// with `--run` and neither, no chair].
    #[arg(long, value_name = "CM", allow_negative_numbers = true, required_unless_present_any = ["chair_file", "run"])]
    chair: Option<f64>,

    /// The timeline of FILE to simulate, by name; a box stsc wrote with a
    /// plan per chair height by its name, its plan nearest the chair
    /// [default: the first, or the first box's plan nearest the chair].
    #[arg(long, value_name = "NAME", requires = "file")]
    item: Option<String>,

    #[command(flatten)]
    plan: PlanArgs,

    /// How long the motors hold the start pose before the motion, seconds.
    #[arg(long, value_name = "S", default_value_t = 0.5)]
    settle: f64,

    /// How long the last pose is held after the motion, seconds.
    #[arg(long, value_name = "S", default_value_t = 2.0)]
    hold: f64,

    /// Physics time step, seconds (the 10 ms control period must be a whole
    /// number of steps).
    #[arg(long, value_name = "S", default_value_t = 0.01)]
    step: f64,

    /// Report format [default: text].
    #[arg(long, value_enum, value_name = "FORMAT", conflicts_with = "json")]
    format: Option<ReportFormat>,

    /// Print the report as JSON (`--format json`).
    #[arg(long)]
    json: bool,

    /// Write a CSV row per control period (CoM, CoP, heights, contacts,
    /// every joint's target and angle) to this file.
    #[arg(long, value_name = "PATH")]
    trace: Option<PathBuf>,

    /// Draw the simulation against the kinematic check (CoM, CoP, hip and
    /// head heights over time) as an SVG file at this path.
    #[arg(long, value_name = "PATH")]
    plot: Option<PathBuf>,

    /// Exit with status 3 unless the simulated verdict is this.
    #[arg(long, value_enum, value_name = "VERDICT")]
    require: Option<SimRequireArg>,

    /// Robustness trials: simulate the motion this many times, each on a
    /// robot, chair and floor drawn from the uncertainty model
    /// (docs/robustness.md), and report the success rate.
    #[arg(long, value_name = "N", conflicts_with_all = ["trace", "plot", "require", "trial_seed"])]
    trials: Option<usize>,

    /// Seed of the trials (the same seed, the same numbers on any machine).
    #[arg(long, value_name = "S", default_value_t = 1, requires = "trials")]
    seed: u64,

    /// Replay one trial alone: the seed a trials report gives for it (with
    /// `--trace` and `--plot` as for one simulation).
    #[arg(long, value_name = "K")]
    trial_seed: Option<u64>,

    /// Trials file: ranges of the uncertainty model that override the
    /// robot's `[trials]` (TOML, docs/robustness.md).
    #[arg(long, value_name = "PATH")]
    trials_file: Option<PathBuf>,

    /// Play the motion open loop (`angleInterpolationBezier`), without the
    /// runtime controller a compiled plan or a script stsc wrote runs.
    #[arg(long)]
    open_loop: bool,

    /// Print no warnings (and no progress bar).
    #[arg(short, long)]
    quiet: bool,

    #[command(flatten)]
    run: super::run::RunArgs,
}

/// Checks a `--trials` count.
pub(crate) fn check_trials(n: usize) -> Result<(), Error> {
    if (1..=100_000).contains(&n) {
        Ok(())
    } else {
        Err(Error::Usage(format!("`--trials` must be 1 to 100000, got `{n}`")))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SimRequireArg {
    /// On its feet alone, not fallen.
    Stood,
}

/// Where the motion came from.
enum Source {
    /// The file, the timeline `--item` names, the check's options.
    File(PathBuf, Option<String>, Box<CheckOptions>),
    Compiled(Box<crate::compile::CompileRequest>),
}

/// A simulation, validated and ready to run.
struct SimulateConfig {
    source: Source,
    robot: Robot,
    options: SimOptions,
    format: ReportFormat,
    trace: Option<PathBuf>,
    plot: Option<PathBuf>,
    require: Option<SimVerdict>,
    quiet: bool,
    /// `--trials N` with its seed.
    trials: Option<(usize, u64)>,
    trial_seed: Option<u64>,
    model: Uncertainty,
    open_loop: bool,
    run: super::run::RunArgs,
}

impl SimulateArgs {
    fn into_config(self) -> Result<SimulateConfig, Error> {
        if let Some(cm) = self.chair.filter(|cm| !cm.is_finite() || *cm <= 0.0 || *cm > 100.0) {
            return Err(Error::Usage(format!(
                "`--chair` must be a positive height in centimetres (at most 100), got `{cm}`"
            )));
        }
        let chair_m = self.chair.map(|cm| cm / 100.0);
        // `--run` without a chair: NAO on an empty floor.
        let no_chair = self.run.run && chair_m.is_none() && !self.plan.has_chair_file();
        let chair = if no_chair { None } else { Some(self.plan.chair(chair_m)?) };
        for (flag, v, lo, hi) in [
            ("--settle", self.settle, 0.0, 60.0),
            ("--hold", self.hold, 0.0, 60.0),
            ("--step", self.step, 0.0005, 0.01),
        ] {
            if !v.is_finite() || v < lo || v > hi {
                return Err(Error::Usage(format!("`{flag}` must be between {lo} and {hi}, got `{v}`")));
            }
        }
        let options = SimOptions {
            chair,
            step_s: self.step,
            settle_s: self.settle,
            hold_s: self.hold,
            stiffness: self.plan.stiffness()?,
            ..SimOptions::default()
        };
        let (source, robot) = match self.file {
            Some(path) => {
                let (robot, check) = self.plan.check_setup(chair_m)?;
                (Source::File(path, self.item, Box::new(check)), robot)
            }
            None => {
                let request = self.plan.into_request(chair_m)?;
                let robot = request.robot.clone();
                (Source::Compiled(Box::new(request)), robot)
            }
        };
        if let Some(n) = self.trials {
            check_trials(n)?;
        }
        let mut model = robot.trials;
        if let Some(path) = &self.trials_file {
            model = model.with_file(path)?;
        }
        Ok(SimulateConfig {
            source,
            robot,
            options,
            format: ReportFormat::pick(self.format, self.json),
            trace: self.trace,
            plot: self.plot,
            require: self.require.map(|SimRequireArg::Stood| SimVerdict::Stood),
            quiet: self.quiet,
            trials: self.trials.map(|n| (n, self.seed)),
            trial_seed: self.trial_seed,
            model,
            open_loop: self.open_loop,
            run: self.run,
        })
    }
}

/// Runs `stsc simulate`.
pub fn run(args: SimulateArgs) -> Result<(), Error> {
    let config = args.into_config()?;
    if let (true, Source::File(path, item, check)) = (config.run.run, &config.source) {
        let context = super::run::RunContext {
            script: path,
            robot: &config.robot,
            options: &config.options,
            format: config.format,
            trace: config.trace.as_deref(),
            require: config.require,
            quiet: config.quiet,
            trial_seed: config.trial_seed,
            model: &config.model,
            item: item.as_deref(),
            check_chair: &check.chair,
        };
        return super::run::run(context, &config.run);
    }
    let mut warnings: Vec<String> = Vec::new();
    let mut ignored_joints: Vec<String> = Vec::new();
    // The timeline, its kinematic check (for a file, only when plotted) and
    // the plan's phases, what it is, and a title for the picture.
    let (timeline, check_report, phases, kinematic, what, title, chair, success, controller) = match &config.source {
        Source::File(path, wanted, check_options) => {
            let read = crate::read::read_file(path)?;
            warnings.extend(read.warnings.iter().cloned());
            let chair_m = config.options.chair.map(|c| c.height_m);
            let (item, warning) = super::item::pick_item(path, &read.items, wanted.as_deref(), chair_m)?;
            warnings.extend(warning);
            warnings.extend(super::check::placement_warning(path, item, &check_options.chair));
            // ALMotion would refuse the motion; the physics plays the rest.
            ignored_joints = super::unknown_joints(&config.robot, &item.timeline);
            let hint = "`stsc convert --drop-unknown-joints` writes it without them";
            warnings.extend(super::ignored_joints_warning(&config.robot, &ignored_joints, hint));
            let timeline = super::drop_joints(&item.timeline, &ignored_joints);
            let needs_check = config.plot.is_some() || config.trials.is_some();
            let report = needs_check.then(|| check(&config.robot, &timeline, check_options));
            // A motion that brings the hips down on the seat is a sit-down:
            // it succeeds by ending seated.
            let sits = report.as_ref().is_some_and(|r| r.seat_on_s.is_some());
            let success = if sits { Outcome::StillSeated } else { Outcome::Stood };
            let what = match (&item.plan, &item.name) {
                (Some(_), Some(name)) => format!("`{}`, plan `{name}`", path.display()),
                _ => format!("`{}`", path.display()),
            };
            // A script stsc wrote carries its runtime controller (a box
            // library's plans are played open loop here).
            let controller = if config.open_loop || item.plan.is_some() { None } else { file_controller(path)? };
            (timeline, report, Vec::new(), None, what.clone(), what, config.options.chair, success, controller)
        }
        Source::Compiled(request) => {
            let compiled = compile(request)?;
            warnings.extend(super::plan_messages(&compiled.warnings));
            let check = &compiled.check;
            let kinematic =
                KinematicCheck { verdict: check.verdict, reason: check.reason.clone(), seat_off_s: check.seat_off_s };
            let phases = compiled.phase_plan.phases.iter().map(Phase::from).collect();
            let title = super::compile::describe(request);
            let success = crate::trials::success_outcome(compiled.expected);
            // The chair as the plan seats NAO on it (the search may choose
            // where).
            let chair = Some(compiled.chair);
            let what = "the compiled plan".to_string();
            let controller = if config.open_loop {
                None
            } else {
                compiled.controller.clone().map(|mut c| {
                    c.preflight.max_start_error_rad =
                        Some(crate::emit::python::DEFAULT_PREFLIGHT_TOLERANCE_DEG.to_radians());
                    c
                })
            };
            (compiled.timeline, Some(compiled.check), phases, Some(kinematic), what, title, chair, success, controller)
        }
    };
    let options = SimOptions { chair, ..config.options.clone() };
    let program = match &controller {
        Some(c) => Program::ClosedLoop(&timeline, c),
        None => Program::OpenLoop(&timeline),
    };
    if let Some((n, seed)) = config.trials {
        return run_trials(&config, program, &options, &what, kinematic.as_ref(), (n, seed), success, &warnings);
    }
    // One trial alone, or the nominal robot.
    let (robot, options, variation) = match config.trial_seed {
        Some(seed) => {
            let variation = crate::trials::draw(&config.model, &config.robot, seed);
            let (robot, mut options) = variation.apply(&config.robot, &options);
            options.sensors.seed = seed;
            (robot, options, Some(variation))
        }
        None => (config.robot.clone(), options, None),
    };
    let report = simulate_program(&robot, program, &options)?;
    warnings.extend(report.warnings.iter().cloned());
    let mut written = Vec::new();
    if let Some(path) = &config.trace {
        write_file_atomic(path, trace::csv(&report).as_bytes())?;
        written.push(format!("stsc: wrote `{}`: the simulation's trace (CSV)", path.display()));
    }
    if let (Some(path), Some(check_report)) = (&config.plot, &check_report) {
        let mut data = PlotData::new(&config.robot, &timeline, check_report, &title);
        data.phases = phases;
        write_file_atomic(path, crate::plot::simulation_svg(&data, &report).as_bytes())?;
        written
            .push(format!("stsc: wrote `{}`: SVG plot of the simulation against the kinematic check", path.display()));
    }
    let text = if config.format == ReportFormat::Json {
        crate::json::to_json(&SimulateOutput {
            schema: "stsc-simulate/1",
            motion: &what,
            robot: &config.robot.name,
            ignored_joints: &ignored_joints,
            kinematic_check: kinematic.clone(),
            trial: variation.as_ref(),
            simulation: &report,
        })
    } else {
        let mut text = describe(&report, &what, kinematic.as_ref());
        if let Some(v) = &variation {
            text.push_str(&describe_variation(v));
        }
        text
    };
    crate::io::write_output(&crate::io::Destination::Stdout, text.as_bytes())?;
    if !config.quiet {
        super::print_warnings(warnings.iter().map(String::as_str));
        for line in &written {
            eprintln!("{line}");
        }
    }
    if let Some(required) = config.require {
        if report.verdict != required {
            return Err(Error::CheckFailed(format!(
                "`--require {}`: the simulation says `{}`: {}",
                required.name(),
                report.verdict.name(),
                report.reason
            )));
        }
    }
    Ok(())
}

/// The runtime controller a motion file carries (a script stsc wrote), if
/// any.
fn file_controller(path: &std::path::Path) -> Result<Option<crate::controller::Controller>, Error> {
    let is_python = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("py"));
    if !is_python {
        return Ok(None);
    }
    let text = crate::io::read_text(path, crate::io::MAX_MOTION_BYTES)?;
    crate::read::controller::from_python(&text, &path.display().to_string()).transpose()
}

/// What the runtime controller did, in one line: its gates, its abort or
/// refusal, how the script ends.
fn control_words(c: &crate::simulate::ControlRun) -> String {
    let mut parts: Vec<String> = Vec::new();
    for e in &c.events {
        match e.kind.as_str() {
            "gate-passed" => parts.push(format!("gate {} at {:.2} s", e.detail, e.time_s)),
            "abort" => parts.push(format!("aborted at {:.2} s ({})", e.time_s, e.detail)),
            _ => {}
        }
    }
    if c.seat_estimate_m > 0.0005 {
        parts.push(format!("seat estimated {} mm lower than planned", format_mm(c.seat_estimate_m)));
    }
    match &c.exit {
        Some(x) if x.message.is_empty() => parts.push(format!("the script exits {}", x.status)),
        Some(x) => parts.push(format!("the script exits {}: {}", x.status, x.message)),
        None => parts.push("the simulation ended before the script".into()),
    }
    parts.join("; ")
}

fn extent_mm(e: &Extent) -> String {
    format!("{} .. {} mm (at {:.2} s and {:.2} s)", format_mm(e.min), format_mm(e.max), e.min_s, e.max_s)
}

/// The text report.
pub(super) fn describe(r: &SimReport, what: &str, kinematic: Option<&KinematicCheck>) -> String {
    let mut out = Vec::new();
    let chair = r.chair.map_or(String::from("no chair"), |c| {
        format!(
            "a {} {} cm high, hips {} cm behind its front edge",
            c.chair.style.name(),
            crate::number::format_g(c.chair.height_m * 100.0, 6),
            crate::number::format_g(c.chair.hip_behind_edge_m * 100.0, 6)
        )
    });
    out.push(format!("stsc simulate: {what} on {chair}"));
    out.push(format!("verdict: {} ({})", r.verdict.name(), r.reason));
    if let Some(c) = &r.control {
        out.push(format!("controller: {}", control_words(c)));
    }
    if let Some(k) = kinematic {
        out.push(format!("kinematic check: {} ({})", k.verdict.name(), k.reason));
    }
    let seat = match (r.first_seat_off_s, r.seat_off_s, r.reseated_s) {
        (None, _, _) if r.seated_at_start => "the hips never leave the seat".to_string(),
        (None, _, _) => "not seated at the start".to_string(),
        (Some(first), last, back) => {
            let mut s = format!("the hips leave the seat at {first:.2} s");
            if let Some(t) = back {
                s.push_str(&format!(", are back on it at {t:.2} s"));
            }
            match last {
                Some(t) if t != first => s.push_str(&format!(", leave it for good at {t:.2} s")),
                Some(_) => {}
                None => s.push_str(", and end on it"),
            }
            s
        }
    };
    out.push(format!("seat: {seat}"));
    out.push(format!(
        "end ({:.2} s): hips {} mm, head top {} mm above the floor, torso tilted {:.1} deg",
        r.end_s,
        format_mm(r.final_hip_height_m),
        format_mm(r.final_head_height_m),
        r.final_torso_tilt_rad.to_degrees()
    ));
    out.push(format!("CoM x from the ankles: {}", extent_mm(&r.com_x_m)));
    if let Some(e) = &r.cop_x_m {
        out.push(format!("CoP x from the ankles: {}", extent_mm(e)));
    }
    if let (Some(c), Some(p)) = (&r.com_x_unseated_m, &r.cop_x_unseated_m) {
        out.push(format!("off the seat: CoM x {}, CoP x {}", extent_mm(c), extent_mm(p)));
    }
    if let Some(t) = r.feet_tipped_s {
        out.push(format!("feet: the CoP reaches the heel or toe edge at {t:.2} s (the feet roll)"));
    }
    out.push(match &r.chair_push {
        Some(p) => format!(
            "chair: `{}` pushes on it after seat-off, from {:.2} s, up to {:.1} N",
            p.part, p.first_s, p.max_force_n
        ),
        None => "chair: nothing but the seat parts touches it after seat-off".to_string(),
    });
    if let Some(t) = &r.max_tracking_error {
        out.push(format!("largest tracking error: {:.2} deg ({} at {:.2} s)", t.value.to_degrees(), t.joint, t.time_s));
    }
    if let Some(t) = &r.max_torque {
        let mut line = format!(
            "largest motor torque: {:.2} of {:.2} N m ({:.0} %, {} at {:.2} s)",
            t.torque_n_m.abs(),
            t.cap_n_m,
            t.ratio * 100.0,
            t.joint,
            t.time_s
        );
        if !r.saturated.is_empty() {
            let at_cap: Vec<String> = r.saturated.iter().map(|s| format!("{} {:.2} s", s.joint, s.total_s)).collect();
            line.push_str(&format!("; at the cap: {}", at_cap.join(", ")));
        }
        out.push(line);
    }
    if let Some(s) = r.slip_after_seat_off_m {
        out.push(format!("sole slip after seat-off: left {} mm, right {} mm", format_mm(s[0]), format_mm(s[1])));
    }
    out.push(format!(
        "model: {} bodies, {:.3} kg, {} joints ({} motors), step {} ms, control {} ms, stiffness {}",
        r.bodies,
        r.mass_kg,
        r.joints,
        r.motors,
        crate::number::format_g(r.step_s * 1000.0, 6),
        crate::number::format_g(r.control_period_s * 1000.0, 6),
        crate::number::format_g(r.stiffness, 6)
    ));
    let mut text = out.join("\n");
    text.push('\n');
    text
}

/// `stsc simulate --trials N`.
#[allow(clippy::too_many_arguments)]
fn run_trials(
    config: &SimulateConfig,
    program: Program<'_>,
    options: &SimOptions,
    what: &str,
    kinematic: Option<&KinematicCheck>,
    (n, seed): (usize, u64),
    success: Outcome,
    warnings: &[String],
) -> Result<(), Error> {
    let bar = super::terminal::progress_bar(n as u64, "trials", "runs", config.quiet);
    let report = crate::trials::run(&config.robot, program, options, &config.model, seed, n, success, &|| bar.inc(1));
    bar.finish_and_clear();
    let text = if config.format == ReportFormat::Json {
        crate::json::to_json(&crate::schema::TrialsOutput {
            schema: "stsc-simulate-trials/1",
            motion: what,
            robot: &config.robot.name,
            chair: options.chair.as_ref(),
            kinematic_check: kinematic.cloned(),
            trials: &report,
        })
    } else {
        describe_trials(&report, what, options)
    };
    crate::io::write_output(&crate::io::Destination::Stdout, text.as_bytes())?;
    if !config.quiet {
        super::print_warnings(warnings.iter().map(String::as_str));
    }
    Ok(())
}

fn percent(v: f64) -> String {
    crate::number::format_fixed(v * 100.0, 1)
}

/// The text report of trials.
fn describe_trials(r: &TrialsReport, what: &str, options: &SimOptions) -> String {
    let g = |v: f64| crate::number::format_g(v, 6);
    let chair = options.chair.map_or(String::from("no chair"), |c| {
        format!(
            "a {} {} cm high, hips {} cm behind its front edge",
            c.style.name(),
            g(c.height_m * 100.0),
            g(c.hip_behind_edge_m * 100.0)
        )
    });
    let mut out = vec![format!("stsc simulate: {what} on {chair}, {} trials (seed {})", r.trials, r.seed)];
    out.push(format!(
        "success ({}): {} of {}, {} % (95 % interval {} .. {} %)",
        r.success_outcome.name(),
        r.successes,
        r.trials,
        percent(r.success_rate),
        percent(r.interval_95[0]),
        percent(r.interval_95[1])
    ));
    let counts: Vec<String> = r.outcomes.iter().map(|c| format!("{} {}", c.outcome.name(), c.count)).collect();
    out.push(format!("outcomes: {}", counts.join(", ")));
    if let Some(w) = &r.worst {
        out.push(format!(
            "worst: trial {}, {} ({}); `--trial-seed {}` replays it",
            w.index,
            w.outcome.name(),
            w.reason,
            w.seed
        ));
    }
    let ranges: Vec<String> = r.model.ranges().iter().map(|&(name, s)| human_range(name, s.lo, s.hi)).collect();
    out.push(format!("model: {}", ranges.join(", ")));
    let mut text = out.join("\n");
    text.push('\n');
    text
}

/// One range of the uncertainty model for people: its field's name in
/// words, lengths in mm (below 1 cm) or cm, times in ms, angles in deg,
/// scales as factors (`chair height +/- 5 mm`, `board thickness 1.5 .. 4
/// cm`, `shell scale x0.8 .. x1.2`); the JSON keeps the SI field.
fn human_range(name: &str, lo: f64, hi: f64) -> String {
    let g = |v: f64| crate::number::format_g(crate::number::round_significant(v, 9), 4);
    let (words, unit, factor, times) = if let Some(w) = name.strip_suffix("_m") {
        if lo.abs().max(hi.abs()) < 0.01 { (w, " mm", 1000.0, "") } else { (w, " cm", 100.0, "") }
    } else if let Some(w) = name.strip_suffix("_s") {
        (w, " ms", 1000.0, "")
    } else if let Some(w) = name.strip_suffix("_rad") {
        (w, " deg", 180.0 / std::f64::consts::PI, "")
    } else if name.ends_with("_scale") {
        (name, "", 1.0, "x")
    } else {
        (name, "", 1.0, "")
    };
    let words = words.replace('_', " ").replace("com ", "CoM ");
    let (lo, hi) = (lo * factor, hi * factor);
    if times.is_empty() && lo < 0.0 && (lo + hi).abs() <= 1e-9 * hi.abs() {
        format!("{words} +/- {}{unit}", g(hi))
    } else {
        format!("{words} {times}{} .. {times}{}{unit}", g(lo), g(hi))
    }
}

/// What a replayed trial varied.
pub(super) fn describe_variation(v: &Variation) -> String {
    let g = |x: f64| crate::number::format_g(x, 4);
    let signed = |x: f64| if x >= 0.0 { format!("+{}", g(x)) } else { g(x) };
    let max_abs = |xs: &mut dyn Iterator<Item = f64>| xs.fold(0.0f64, |m, x| m.max(x.abs()));
    format!(
        "trial {}: chair height {} mm, hips {} mm further behind the edge, board {} mm, shells x{}, \
         masses x{} .. x{}, CoM offsets up to {} mm, sole friction {}, seat friction {}, torque x{}, \
         latency {} ms, seated pose up to {} deg off, floor tilt {} / {} deg\n",
        v.seed,
        signed(v.chair_height_offset_m * 1000.0),
        signed(v.seat_edge_offset_m * 1000.0),
        g(v.board_thickness_m * 1000.0),
        g(v.shell_scale),
        g(v.link_mass_scale.iter().copied().fold(f64::INFINITY, f64::min)),
        g(v.link_mass_scale.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
        g(max_abs(&mut v.com_offset_m.iter().flatten().copied()) * 1000.0),
        g(v.sole_friction),
        g(v.seat_friction),
        g(v.motor_torque_scale),
        g(v.servo_latency_s * 1000.0),
        g(max_abs(&mut v.seated_pose_offset_rad.iter().copied()).to_degrees()),
        g(v.floor_tilt_rad[0].to_degrees()),
        g(v.floor_tilt_rad[1].to_degrees()),
    )
}

#[cfg(test)]
mod tests {
    use super::human_range;

    #[test]
    fn uncertainty_ranges_read_in_human_units() {
        assert_eq!(human_range("chair_height_m", -0.005, 0.005), "chair height +/- 5 mm");
        assert_eq!(human_range("board_thickness_m", 0.015, 0.04), "board thickness 1.5 .. 4 cm");
        assert_eq!(human_range("servo_latency_s", 0.0, 0.04), "servo latency 0 .. 40 ms");
        assert_eq!(human_range("floor_tilt_rad", -0.01745329252, 0.01745329252), "floor tilt +/- 1 deg");
        assert_eq!(human_range("shell_scale", 0.8, 1.2), "shell scale x0.8 .. x1.2");
        assert_eq!(human_range("com_offset_m", -0.005, 0.005), "CoM offset +/- 5 mm");
        assert_eq!(human_range("sole_friction", 0.4, 1.0), "sole friction 0.4 .. 1");
    }
}
