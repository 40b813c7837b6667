//! `stsc check`.

use std::path::PathBuf;

use clap::Args;

use super::ReportFormat;
use super::compile::{RequireArg, require};
use super::plan::{PlanArgs, chair_m};
use crate::chair::Chair;
use crate::error::Error;
use crate::io::{Destination, write_output};
use crate::number::{format_fixed, format_mm};
use crate::read::{Item, read_file};
use crate::robot::Robot;
use crate::search::compile;
use crate::stability::{CheckOptions, Extent, StabilityReport, check};

pub const EXAMPLES: &str = "\
Examples:
  stsc check stand.py --chair 11          a Choregraphe export, on an 11 cm chair
  stsc check behavior.xar                 the chair is inferred from a seated first pose
  stsc check StandUp.cbl --chair 11       the plan a box library of stsc plays on that chair
  stsc check --chair 10 --model paper     compile, then check
  stsc check sit.py --chair 11 --format json --samples > report.json
  stsc check pepper.xar --drop-unknown-joints   without the joints NAO does not have";

#[derive(Debug, Args)]
pub struct CheckCommandArgs {
    /// A motion file (any format `stsc inspect` reads) [default: compile one
    /// from --chair and the plan options].
    #[arg(value_name = "FILE")]
    file: Option<PathBuf>,

    /// Seat height, centimetres [default for a file: inferred from a seated
    /// first pose].
    #[arg(long, value_name = "CM", allow_negative_numbers = true)]
    chair: Option<f64>,

    /// The timeline to check when the file holds several (a box or pose
    /// name); a box stsc wrote with a plan per chair height by its name, its
    /// plan nearest `--chair` [default: the first, or the first box's plan
    /// nearest `--chair`].
    #[arg(long, value_name = "NAME")]
    item: Option<String>,

    #[command(flatten)]
    plan: PlanArgs,

    /// Check the motion without the curves of joints the robot does not
    /// have, as `stsc convert --drop-unknown-joints` writes it [default:
    /// such a motion is infeasible: ALMotion refuses it].
    #[arg(long)]
    drop_unknown_joints: bool,

    /// Report format [default: text].
    #[arg(long, value_enum, value_name = "FORMAT", conflicts_with = "json")]
    format: Option<ReportFormat>,

    /// Write the report as JSON (`--format json`).
    #[arg(long)]
    json: bool,

    /// With JSON, include every sample (CoM, CoP, region, distances every
    /// check step).
    #[arg(long)]
    samples: bool,

    /// Exit with status 3 unless the verdict is at least this good.
    #[arg(long, value_enum, value_name = "VERDICT")]
    require: Option<RequireArg>,

    /// Output file, or `-` for standard output.
    #[arg(short, long, value_name = "PATH", default_value = "-")]
    output: String,

    /// Print no warnings.
    #[arg(short, long)]
    quiet: bool,
}

/// Runs `stsc check`.
pub fn run(args: CheckCommandArgs) -> Result<(), Error> {
    let chair = args.chair.map(|cm| chair_m("--chair", cm)).transpose()?;
    let output = Destination::parse(&args.output);
    let format = ReportFormat::pick(args.format, args.json);
    if args.samples && format != ReportFormat::Json {
        return Err(Error::Usage("`--samples` adds the samples to the JSON report; add `--format json`".into()));
    }
    let mut warnings = Vec::new();
    let mut ignored_joints = Vec::new();
    let (title, robot, report) = match &args.file {
        None => {
            if chair.is_none() && !args.plan.has_chair_file() {
                return Err(Error::Usage("give a motion FILE to check, or `--chair` to compile one".into()));
            }
            let request = args.plan.into_request(chair)?;
            let compiled = compile(&request)?;
            let title = format!("compiled motion ({} model)", request.model.name);
            (title, request.robot, compiled.check)
        }
        Some(path) => {
            let chair_given = chair.is_some() || args.plan.has_chair_file();
            let (robot, mut options) = args.plan.check_setup(chair)?;
            let motion = read_file(path)?;
            let (item, warning) = super::item::pick_item(path, &motion.items, args.item.as_deref(), chair)?;
            on_plan_chair(&mut options, item, chair_given);
            warnings.extend(motion.warnings.iter().cloned());
            warnings.extend(warning);
            ignored_joints = super::unknown_joints(&robot, &item.timeline);
            let timeline = if args.drop_unknown_joints {
                warnings.extend(super::dropped_joints_warning(&robot, &ignored_joints));
                super::drop_joints(&item.timeline, &ignored_joints)
            } else {
                let hint = "`--drop-unknown-joints` checks the motion without them";
                warnings.extend(super::ignored_joints_warning(&robot, &ignored_joints, hint));
                item.timeline.clone()
            };
            warnings.extend(placement_warning(path, item, &options.chair));
            let report = check(&robot, &timeline, &options);
            let title = match (&item.plan, &item.name) {
                (Some(_), Some(name)) => format!("`{}`, plan `{name}`", path.display()),
                _ => format!("`{}`", path.display()),
            };
            (title, robot, report)
        }
    };
    let text = match format {
        ReportFormat::Json => {
            let samples = args.samples.then_some(report.samples.as_slice());
            crate::json::to_json(&crate::schema::CheckOutput {
                report: &report,
                ignored_joints: &ignored_joints,
                samples,
            })
        }
        ReportFormat::Text => text_report(&title, &robot, &report),
    };
    write_output(&output, text.as_bytes())?;
    if !args.quiet {
        super::print_warnings(warnings.iter().map(String::as_str));
    }
    require(args.require.map(RequireArg::verdict), &report, "")
}

/// A box's plan checked without a chair given (`--chair` or a chair file)
/// is judged on the chair it was planned for, not one inferred from its
/// first pose.
pub(super) fn on_plan_chair(options: &mut CheckOptions, item: &Item, chair_given: bool) {
    if let (false, Some(plan)) = (chair_given, &item.plan) {
        options.chair_height_m = Some(plan.chair_height_m);
        options.chair = options.chair.with_height(plan.chair_height_m);
    }
}

/// A file stsc wrote says where its plan puts the chair (its `placement:`
/// note, which the reader keeps with the timeline, or else anywhere in the
/// file's text): when the check's chair is another style, or its front
/// edge is another distance from the hips, the check (or the simulation)
/// judges a placement the plan was not made for, and the warning says how
/// to judge it as planned.
pub(super) fn placement_warning(path: &std::path::Path, item: &Item, chair: &Chair) -> Option<String> {
    let (style, edge_m) = if item.notes.is_empty() {
        // (A folder or an unreadable file has no note; the reader has
        // already said what is wrong with it.)
        let bytes = std::fs::read(path).ok()?;
        crate::emit::planned_placement(&String::from_utf8_lossy(&bytes))?
    } else {
        crate::emit::planned_placement(&item.notes.join("\n"))?
    };
    let what = match &item.plan {
        Some(_) => format!("`{}` in `{}`", item.name.as_deref().unwrap_or_default(), path.display()),
        None => format!("`{}`", path.display()),
    };
    let mut options = Vec::new();
    if style != chair.style {
        options.push(format!("`--chair-style {}`", style.name()));
    }
    if (edge_m - chair.hip_behind_edge_m).abs() > 5e-4 {
        options.push(format!("`--hip-behind-edge {}`", crate::number::format_trimmed(edge_m * 100.0, 1)));
    }
    if options.is_empty() {
        return None;
    }
    let cm = |m: f64| format_fixed(m * 100.0, 1);
    Some(format!(
        "{what} was planned for a {} with its front edge {} cm ahead of the hip axes (its `placement:` note), and is judged on a {} with {} cm: {} judges it as planned",
        style.name(),
        cm(edge_m),
        chair.style.name(),
        cm(chair.hip_behind_edge_m),
        options.join(" ")
    ))
}

/// The motors' largest torques against their limits, tightest first.
fn torque_lines(out: &mut String, r: &StabilityReport) {
    let mut torques: Vec<&crate::stability::TorqueMargin> = r.torques.iter().collect();
    torques.sort_by(|a, b| b.ratio.total_cmp(&a.ratio));
    let Some(worst) = torques.first() else { return };
    out.push_str(&format!(
        "{:<18}largest {} % of the limit (`{}`); limits are the efforts x stiffness {}\n",
        "torque",
        format_fixed(worst.ratio * 100.0, 0),
        worst.joint,
        crate::number::format_g(r.stiffness, 3)
    ));
    for m in torques {
        let coupled = m.coupled.as_ref().map_or(String::new(), |c| format!(" (with {c})"));
        out.push_str(&format!(
            "  {:<16}{} of {} N m ({} %, margin {} N m) at {} s{coupled}\n",
            m.joint,
            format_fixed(m.peak_n_m.abs(), 2),
            format_fixed(m.limit_n_m, 2),
            format_fixed(m.ratio * 100.0, 0),
            format_fixed(m.margin_n_m, 2),
            format_fixed(m.peak_s, 2)
        ));
    }
}

fn range_mm(e: &Extent) -> String {
    format!("{} .. {} mm", format_mm(e.min), format_mm(e.max))
}

/// The human-readable report.
pub fn text_report(title: &str, robot: &Robot, r: &StabilityReport) -> String {
    let mut out = String::new();
    let line = |out: &mut String, k: &str, v: String| out.push_str(&format!("{k:<18}{v}\n"));
    line(
        &mut out,
        "motion",
        format!(
            "{title}, {} s, checked on `{}` every {} ms",
            format_fixed(r.duration_s, 2),
            robot.name,
            format_fixed(r.step_s * 1000.0, 0)
        ),
    );
    line(
        &mut out,
        "chair",
        crate::stability::chair_words(r, &|cm| format_fixed(cm, 2))
            .unwrap_or_else(|| "none (the motion starts standing)".into()),
    );
    line(&mut out, "verdict", format!("{} ({})", r.verdict.name(), r.reason));
    let t = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{} s", format_fixed(t, 2)));
    line(
        &mut out,
        "seat-off",
        match (r.seat_off_s, r.seat_off_force_s) {
            (Some(lift), Some(force)) if force < lift => format!(
                "{}, when the hips lift; the feet alone can hold the body from {} s, so the standing rules judge it from then",
                t(Some(lift)),
                format_fixed(force, 2)
            ),
            (Some(lift), _) => format!("{}, when the hips lift", t(Some(lift))),
            (None, _) => "-".into(),
        },
    );
    line(&mut out, "seat-on", t(r.seat_on_s));
    line(
        &mut out,
        "ZMP",
        format!(
            "{} (the CoP rules judge it); the exact ZMP x {}, the point-mass estimate {} ({} mm apart at most, at {} s)",
            match r.zmp_model {
                crate::stability::ZmpModel::Multibody => "multibody, every link with its angular momentum",
                crate::stability::ZmpModel::PointMass => "point-mass estimate",
            },
            range_mm(&r.zmp_x_m),
            range_mm(&r.zmp_point_mass_x_m),
            format_mm(r.zmp_difference_m),
            format_fixed(r.zmp_difference_s, 2)
        ),
    );
    line(
        &mut out,
        "CoP seated",
        match (r.min_margin_seated_m, r.min_margin_seated_s) {
            (Some(m), Some(at)) => format!(
                "min margin {} mm at {} s inside the support of seat and feet (required {} mm)",
                format_mm(m),
                format_fixed(at, 2),
                format_mm(r.margin_m)
            ),
            _ => "the seat never carries weight".into(),
        },
    );
    line(
        &mut out,
        "CoP off the seat",
        match (r.min_margin_unseated_m, r.min_margin_unseated_s, r.worst_region_unseated) {
            (Some(m), Some(at), Some(region)) => format!(
                "min margin {} mm at {} s (required {} mm), worst region {}",
                format_mm(m),
                format_fixed(at, 2),
                format_mm(r.margin_m),
                region.name()
            ),
            _ => "the hips never leave the seat".into(),
        },
    );
    line(&mut out, "final CoP", format!("{} mm, {} region", format_mm(r.final_cop_x_m), r.final_region.name()));
    line(&mut out, "CoM x", range_mm(&r.com_x_m));
    line(&mut out, "CoP x", range_mm(&r.cop_x_m));
    line(&mut out, "head-floor", range_mm(&r.head_floor_m));
    line(&mut out, "hip-floor", range_mm(&r.hip_floor_m));
    if let Some(e) = &r.hip_seat_m {
        line(&mut out, "hip-seat", range_mm(e));
    }
    torque_lines(&mut out, r);
    if r.violations.is_empty() {
        line(&mut out, "violations", "none".into());
    } else {
        line(&mut out, "violations", format!("{}", r.violations.len()));
        for v in &r.violations {
            out.push_str(&format!("  - {}\n", v.message));
        }
    }
    out
}
