//! `stsc simulate`: the motion played on the rigid-body NAO.

use std::path::PathBuf;

use crate::schema::{KinematicCheck, SimulateOutput};
use clap::{Args, ValueEnum};

use super::ReportFormat;
use super::plan::PlanArgs;
use crate::compile::compile;
use crate::error::Error;
use crate::io::write_file_atomic;
use crate::number::format_mm;
use crate::plot::{Phase, PlotData};
use crate::robot::Robot;
use crate::simulate::{SimOptions, SimReport, SimVerdict, simulate, trace};
use crate::stability::{CheckOptions, Extent, check};

pub const EXAMPLES: &str = "\
Examples:
  stsc simulate --chair 11                        compile the default plan, then simulate it
  stsc simulate --chair 10 --chair-style box      a solid chair: the feet cannot go under it
  stsc simulate --chair 11 --rise-time 2 --format json   the report as JSON
  stsc simulate stand.py --chair 11 --trace t.csv a motion file; a CSV row per 10 ms
  stsc simulate --chair 9 --require stood         exit status 3 unless it stands up
  stsc simulate --chair 11 --plot sim.svg         CoM, CoP and heights against the check

With FILE the plan options (--motion, --pose, --rise-time, ...) do not apply.
Exit status: 0 the simulation ran (whatever the verdict), 2 bad input,
3 `--require stood` and it did not stand, 4 the trace or plot could not be\nwritten.";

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

    /// Seat height above the floor, centimetres [default: the chair file's].
    #[arg(long, value_name = "CM", allow_negative_numbers = true, required_unless_present = "chair_file")]
    chair: Option<f64>,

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
    #[arg(long, value_name = "S", default_value_t = 0.005)]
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

    /// Print no warnings.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SimRequireArg {
    /// On its feet alone, not fallen.
    Stood,
}

/// Where the motion came from.
enum Source {
    File(PathBuf, Box<CheckOptions>),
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
}

impl SimulateArgs {
    fn into_config(self) -> Result<SimulateConfig, Error> {
        if let Some(cm) = self.chair.filter(|cm| !cm.is_finite() || *cm <= 0.0 || *cm > 100.0) {
            return Err(Error::Usage(format!(
                "`--chair` must be a positive height in centimetres (at most 100), got `{cm}`"
            )));
        }
        let chair_m = self.chair.map(|cm| cm / 100.0);
        let chair = self.plan.chair(chair_m)?;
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
            chair: Some(chair),
            step_s: self.step,
            settle_s: self.settle,
            hold_s: self.hold,
            stiffness: self.plan.stiffness()?,
            ..SimOptions::default()
        };
        let (source, robot) = match self.file {
            Some(path) => {
                let (robot, check) = self.plan.check_setup(chair_m)?;
                (Source::File(path, Box::new(check)), robot)
            }
            None => {
                let request = self.plan.into_request(chair_m)?;
                let robot = request.robot.clone();
                (Source::Compiled(Box::new(request)), robot)
            }
        };
        Ok(SimulateConfig {
            source,
            robot,
            options,
            format: ReportFormat::pick(self.format, self.json),
            trace: self.trace,
            plot: self.plot,
            require: self.require.map(|SimRequireArg::Stood| SimVerdict::Stood),
            quiet: self.quiet,
        })
    }
}

/// Runs `stsc simulate`.
pub fn run(args: SimulateArgs) -> Result<(), Error> {
    let config = args.into_config()?;
    let mut warnings: Vec<String> = Vec::new();
    let mut ignored_joints: Vec<String> = Vec::new();
    // The timeline, its kinematic check (for a file, only when plotted) and
    // the plan's phases, what it is, and a title for the picture.
    let (timeline, check_report, phases, kinematic, what, title) = match &config.source {
        Source::File(path, check_options) => {
            let read = crate::read::read_file(path)?;
            warnings.extend(read.warnings.iter().cloned());
            let Some(item) = read.items.into_iter().next() else {
                return Err(Error::Invalid {
                    location: Some(crate::error::Location::file(&path.display().to_string())),
                    message: "the file holds no motion".into(),
                });
            };
            // ALMotion would refuse the motion; the physics plays the rest.
            ignored_joints = super::unknown_joints(&config.robot, &item.timeline);
            let hint = "`stsc convert --drop-unknown-joints` writes it without them";
            warnings.extend(super::ignored_joints_warning(&config.robot, &ignored_joints, hint));
            let timeline = super::drop_joints(&item.timeline, &ignored_joints);
            let report = config.plot.is_some().then(|| check(&config.robot, &timeline, check_options));
            let what = format!("`{}`", path.display());
            (timeline, report, Vec::new(), None, what.clone(), what)
        }
        Source::Compiled(request) => {
            let compiled = compile(request)?;
            warnings.extend(compiled.warnings.iter().map(|w| w.message.clone()));
            let check = &compiled.check;
            let kinematic =
                KinematicCheck { verdict: check.verdict, reason: check.reason.clone(), seat_off_s: check.seat_off_s };
            let phases = compiled.phase_plan.phases.iter().map(Phase::from).collect();
            let title = super::compile::describe(request);
            (compiled.timeline, Some(compiled.check), phases, Some(kinematic), "the compiled plan".to_string(), title)
        }
    };
    let report = simulate(&config.robot, &timeline, &config.options)?;
    warnings.extend(report.warnings.iter().cloned());
    if let Some(path) = &config.trace {
        write_file_atomic(path, trace::csv(&report).as_bytes())?;
    }
    if let (Some(path), Some(check_report)) = (&config.plot, &check_report) {
        let mut data = PlotData::new(&config.robot, &timeline, check_report, &title);
        data.phases = phases;
        write_file_atomic(path, crate::plot::simulation_svg(&data, &report).as_bytes())?;
    }
    let text = if config.format == ReportFormat::Json {
        crate::schema::to_json(&SimulateOutput {
            schema: "stsc-simulate/1",
            motion: &what,
            robot: &config.robot.name,
            ignored_joints: &ignored_joints,
            kinematic_check: kinematic.clone(),
            simulation: &report,
        })
    } else {
        describe(&report, &what, kinematic.as_ref())
    };
    crate::io::write_output(&crate::io::Destination::Stdout, text.as_bytes())?;
    if !config.quiet {
        super::print_warnings(warnings.iter().map(String::as_str));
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

fn extent_mm(e: &Extent) -> String {
    format!("{} .. {} mm (at {:.2} s and {:.2} s)", format_mm(e.min), format_mm(e.max), e.min_s, e.max_s)
}

/// The text report.
fn describe(r: &SimReport, what: &str, kinematic: Option<&KinematicCheck>) -> String {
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
