//! `stsc compile`: one chair height, one motion in any format; or a range
//! of heights (`--chair 9..14 --step 0.5`), one plan per height, in the
//! Choregraphe boxes of [`crate::emit::chair_box`].

use clap::{Args, ValueEnum};
use rayon::prelude::*;

use super::output::{OutputArgs, OutputConfig};
use super::plan::{PlanArgs, chair_m};
use crate::compile::{CompileRequest, Compiled};
use crate::emit::chair_box::{ChairBox, ChairPlan};
use crate::emit::{OutputFormat, Written, cbl, chair_box, plan_notes, project, write_timeline};
use crate::error::Error;
use crate::io::{ensure_not_an_input, write_written};
use crate::number::format_g;
use crate::search::compile;
use crate::stability::{StabilityReport, Verdict};
use crate::stages::phase_plan::{Motion, PhaseSet};
use crate::sweep::{heights, parse_range_cm};
use crate::timeline::Timeline;

pub const EXAMPLES: &str = "\
Examples:
  stsc compile --chair 11 -o stand.py
  stsc compile --chair 10.5 --pose my-seated.toml --final standinit -o stand.py
  stsc compile --chair 11 --model paper --phases transfer --allow-infeasible -o halfway.py
  stsc compile --chair 11 --motion sit --runtime qi -o sit.py
  stsc compile --chair 11 --format json -o plan.json
  stsc compile --chair 11 -o stand.xar                 a Choregraphe behaviour
  stsc compile --chair 11 -o stand/                    a Choregraphe project folder
  stsc compile --chair 11 --pose-from sit.xar:last -o stand.py
  stsc compile --chair 9..14 --step 0.5 -o StandUp.cbl one box for every chair height
  stsc compile --chair 11 --approach 3 -o stand.py     move to the start pose first

Defaults marked \"from the model\" come from the robot description's
[planner] section (robots/nao-v5.toml, robots/paper.toml).";

/// `--chair`: one height or a range, centimetres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ChairArg {
    Height(f64),
    Range(f64, f64),
}

fn parse_chair(text: &str) -> Result<ChairArg, String> {
    if text.contains("..") {
        let (from, to) = parse_range_cm("--chair", text).map_err(|e| e.to_string())?;
        Ok(ChairArg::Range(from, to))
    } else {
        text.trim()
            .parse()
            .map(ChairArg::Height)
            .map_err(|_| "expected a seat height in centimetres like `11`, or a range like `9..14`".to_string())
    }
}

/// The default `--step` of a chair range, centimetres.
pub const DEFAULT_STEP_CM: f64 = 0.5;

#[derive(Debug, Args)]
pub struct CompileArgs {
    /// Seat height above the floor, centimetres [default: the chair file's];
    /// or a range `FROM..TO` (with `--step`): one plan per height, in a
    /// Choregraphe box that plays the nearest (`.cbl`, `.xar` or a project
    /// folder).
    #[arg(long, value_name = "CM", allow_negative_numbers = true, value_parser = parse_chair, required_unless_present = "chair_file")]
    chair: Option<ChairArg>,

    /// With a `--chair` range: the step between heights, centimetres
    /// [default: 0.5].
    #[arg(long, value_name = "CM")]
    step: Option<f64>,

    #[command(flatten)]
    output: OutputArgs,

    #[command(flatten)]
    plan: PlanArgs,

    /// Refuse to write the motion unless the check's verdict is at least
    /// this good (exit status 3) [default: what the motion asks for:
    /// `stands` standing up, `seated` sitting down, `halfway` with
    /// `--phases transfer`]; with a range, every height's.
    #[arg(long, value_enum, value_name = "VERDICT")]
    require: Option<RequireArg>,

    /// Write a motion whose check fails anyway, marked as such in its header
    /// (a box library: keep the failing heights' plans; the box still
    /// refuses to play them) [default: refuse, exit status 3].
    #[arg(long)]
    allow_infeasible: bool,

    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum RequireArg {
    /// Upright, off the seat, CoP in the Middle region.
    Stands,
    /// At least the CoM over the feet.
    Halfway,
    /// Anything that breaks no rule.
    Seated,
}

impl RequireArg {
    pub(crate) fn verdict(self) -> Verdict {
        match self {
            RequireArg::Stands => Verdict::Stands,
            RequireArg::Halfway => Verdict::Halfway,
            RequireArg::Seated => Verdict::Seated,
        }
    }
}

/// Refuses a check whose verdict is worse than `required` (exit status 3);
/// `consequence` ends the message.
pub(crate) fn require(required: Option<Verdict>, report: &StabilityReport, consequence: &str) -> Result<(), Error> {
    match required {
        Some(required) if report.verdict > required => Err(Error::CheckFailed(format!(
            "`--require {}`: the check says `{}`: {}{consequence}",
            required.name(),
            report.verdict.name(),
            report.reason
        ))),
        _ => Ok(()),
    }
}

/// A compile, validated and ready to run.
pub struct CompileConfig {
    /// The request for the first (or only) height.
    pub request: CompileRequest,
    /// With a `--chair` range: every height, m, and the text the user gave.
    pub range: Option<(Vec<f64>, String)>,
    pub require: Option<Verdict>,
    /// `--allow-infeasible`: write a plan that fails its check anyway.
    pub allow_infeasible: bool,
    pub output: OutputConfig,
    pub quiet: bool,
}

impl CompileArgs {
    /// Checks every value and loads every file the compile needs.
    pub fn into_config(self) -> Result<CompileConfig, Error> {
        let range = match (self.chair, self.step) {
            (None | Some(ChairArg::Height(_)), None) => None,
            (None | Some(ChairArg::Height(_)), Some(_)) => {
                return Err(Error::Usage("`--step` needs a range of chair heights, like `--chair 9..14`".into()));
            }
            (Some(ChairArg::Range(from, to)), step) => {
                let step = step.unwrap_or(DEFAULT_STEP_CM);
                let heights = heights(from, to, step)?;
                if heights.len() > MAX_PLANS {
                    return Err(Error::Usage(format!(
                        "`--chair {}..{} --step {}` asks for {} plans; a box holds at most {MAX_PLANS}: use a larger `--step`",
                        format_g(from, 6),
                        format_g(to, 6),
                        format_g(step, 6),
                        heights.len()
                    )));
                }
                Some((heights, format!("{}..{}", format_g(from, 6), format_g(to, 6))))
            }
        };
        let first = match (&range, self.chair) {
            (Some((heights, _)), _) => Some(heights[0]),
            (None, Some(ChairArg::Height(cm))) => Some(chair_m("--chair", cm)?),
            (None, _) => None,
        };
        let inputs = self.plan.input_files();
        let request = self.plan.into_request(first)?;
        let box_name = match (&range, request.motion) {
            (Some(_), motion) => ChairBox::default_name(motion),
            (None, Motion::Stand) => "Stand up",
            (None, Motion::Sit) => "Sit down",
        };
        let output = self.output.into_config(&request.robot, box_name)?;
        if let Some((_, text)) = &range {
            if !matches!(output.format, OutputFormat::Cbl | OutputFormat::Xar | OutputFormat::Project) {
                return Err(Error::Usage(format!(
                    "`--chair {text}` compiles one plan per height, and only a Choregraphe box holds them all: write a \
                     `.cbl`, a `.xar` or a project folder (`-o Stand/`), not `{}`; or compile one height",
                    output.format.name()
                )));
            }
        }
        let inputs: Vec<&std::path::Path> = inputs.iter().map(|p| p.as_path()).collect();
        ensure_not_an_input(&output.dest, &inputs)?;
        Ok(CompileConfig {
            request,
            range,
            require: self.require.map(RequireArg::verdict),
            allow_infeasible: self.allow_infeasible,
            output,
            quiet: self.quiet,
        })
    }
}

/// Most plans one box holds (a 0.25 cm step over 10 cm is 41).
pub const MAX_PLANS: usize = 200;

/// Runs `stsc compile`.
pub fn run(args: CompileArgs) -> Result<(), Error> {
    let mut config = args.into_config()?;
    if config.range.is_some() {
        return run_range(config);
    }
    if let Some(Error::Usage(why)) = crate::compile::out_of_reach(&config.request) {
        return Err(Error::Usage(format!("{why}; {}", super::feasible::planned_heights_words(&config.request))));
    }
    let compiled = compile(&config.request)?;
    let request = &config.request;
    config.output.emit.python.comments = vec![
        format!("Generated by stsc {}: {}", env!("CARGO_PKG_VERSION"), describe(request)),
        format!("Model `{}`, {} fps, {:.2} s.", request.model.name, request.fps, compiled.timeline.duration_s()),
    ];
    let failed = compiled.check.verdict > compiled.expected;
    require(config.require, &compiled.check, "; nothing written")?;
    // A plan its own check predicts will fail is one command away from the
    // robot: refused unless asked for (the JSON report, which no robot
    // plays, says why it failed).
    if failed && !config.allow_infeasible && config.output.format != OutputFormat::Json {
        return Err(refusal(request, &compiled));
    }
    if failed {
        config.output.emit.python.comments.insert(1, infeasible_mark(&compiled));
    }
    let notes = plan_notes(&compiled);
    config.output.emit.python.comments.extend(notes.iter().cloned());
    // A behaviour or project carries the same notes in its box's tooltip
    // (what Choregraphe shows on the box), one line each.
    let mark = failed.then(|| infeasible_mark(&compiled));
    let tooltip = &mut config.output.emit.xar.tooltip;
    *tooltip = std::iter::once(tooltip.as_str())
        .chain(mark.as_deref())
        .chain(notes.iter().map(String::as_str))
        .collect::<Vec<_>>()
        .join("\n");
    if let Some(preflight) = &mut config.output.emit.python.preflight {
        preflight.hint = start_hint(request.motion).into();
    }
    config.output.emit.python.controller = script_controller(&compiled, &config.output);
    let out = &config.output;
    let written = match out.format {
        OutputFormat::Json => Written::File(crate::emit::json::write(request, &compiled).into_bytes()),
        format => write_timeline(&compiled.timeline, format, &out.emit)?,
    };
    write_written(&out.dest, &written, out.force)?;
    // What the planner and the check said accompanies the written motion; a
    // compile that fails says only its error.
    if !config.quiet {
        for note in &config.output.notes {
            eprintln!("note: {note}");
        }
        if out.format == OutputFormat::PySimplified && !out.open_loop && compiled.controller.is_some() {
            eprintln!(
                "note: the simplified export plays open loop: the runtime controller evaluates the Bezier export's handles"
            );
        }
        let messages: Vec<String> = super::plan_messages(&compiled.warnings).collect();
        super::print_warnings(messages.iter().map(String::as_str));
        if compiled.check.verdict <= compiled.expected {
            eprintln!("check: {} ({})", compiled.check.verdict.name(), compiled.check.reason);
        }
        eprintln!("placement: {}", compiled.placement(request).describe());
        let keys: usize = compiled.timeline.curves.iter().map(|c| c.keys.len()).sum();
        eprintln!(
            "stsc: wrote {}: {}, {} joints, {} keys, {:.2} s",
            target(&config),
            describe(request),
            compiled.timeline.curves.len(),
            keys,
            compiled.timeline.duration_s()
        );
    }
    Ok(())
}

/// The runtime controller a script or box of `compiled` runs (`None` with
/// `--open-loop`), its start-pose preflight the script's.
fn script_controller(compiled: &Compiled, out: &super::output::OutputConfig) -> Option<crate::controller::Controller> {
    // The simplified export has no handles for the controller to evaluate.
    if out.open_loop || out.format == OutputFormat::PySimplified {
        return None;
    }
    let mut controller = compiled.controller.clone()?;
    controller.preflight.max_start_error_rad = out.emit.python.preflight.as_ref().map(|p| p.tolerance_rad);
    Some(controller)
}

fn target(config: &CompileConfig) -> String {
    match config.output.dest.path() {
        Some(p) => format!("`{}`", p.display()),
        None => "standard output".into(),
    }
}

/// What a refusal of the preflight asks the user to do.
fn start_hint(motion: Motion) -> &'static str {
    match motion {
        Motion::Stand => "seat NAO as the plan assumes",
        Motion::Sit => "stand NAO in front of the chair as the plan assumes",
    }
}

/// The one-line refusal of a plan that fails its check: the rule, the
/// time and the value (the check's reason), and the heights that plan with
/// the same options.
fn refusal(request: &CompileRequest, compiled: &Compiled) -> Error {
    Error::CheckFailed(format!(
        "the plan for {} fails its check ({}): {}; {}; nothing written (`--allow-infeasible` writes it anyway)",
        chair_words(request),
        failed_rule(compiled),
        compiled.check.reason,
        super::feasible::planned_heights_words(request)
    ))
}

/// `the 16 cm stool`.
fn chair_words(request: &CompileRequest) -> String {
    format!("the {} cm {}", format_g(request.chair.height_m * 100.0, 6), request.chair.style.name())
}

/// The rule that failed (`` `hip-below-seat` ``), or the verdict against
/// the one asked for (`` `seated`, not `stands` ``).
fn failed_rule(compiled: &Compiled) -> String {
    let rule = compiled.check.violations.first().and_then(|v| serde_json::to_value(v.rule).ok());
    match rule.as_ref().and_then(|r| r.as_str()) {
        Some(name) => format!("`{name}`"),
        None => format!("`{}`, not `{}`", compiled.check.verdict.name(), compiled.expected.name()),
    }
}

/// The first line under a plan's provenance when it failed its check and
/// was written with `--allow-infeasible`.
fn infeasible_mark(compiled: &Compiled) -> String {
    format!(
        "WRITTEN WITH --allow-infeasible: this plan FAILED stsc's check ({}, not `{}`: {}); NAO may fall.",
        format_args!("`{}`", compiled.check.verdict.name()),
        compiled.expected.name(),
        compiled.check.reason
    )
}

/// `--chair FROM..TO`: every height's plan, for each box the output holds
/// (a `.cbl` both boxes, stand and sit; a `.xar` or project the box of
/// `--motion`).
fn run_range(config: CompileConfig) -> Result<(), Error> {
    let (heights, text) = config.range.clone().expect("a range");
    let out = &config.output;
    let motions = match out.format {
        OutputFormat::Cbl => vec![Motion::Stand, Motion::Sit],
        _ => vec![config.request.motion],
    };
    let jobs: Vec<(Motion, f64)> = motions.iter().flat_map(|&m| heights.iter().map(move |&h| (m, h))).collect();
    let compiled: Vec<Result<Compiled, Error>> = jobs
        .par_iter()
        .map(|&(motion, h)| {
            let mut request = config.request.clone();
            request.motion = motion;
            request.chair.height_m = h;
            compile(&request).map_err(|e| at_height(e, h))
        })
        .collect();
    let compiled = compiled.into_iter().collect::<Result<Vec<_>, _>>()?;

    let (preflight, mode) = &out.box_preflight;
    let mut boxes = Vec::new();
    for (i, &motion) in motions.iter().enumerate() {
        let plans: Vec<&Compiled> = compiled[i * heights.len()..(i + 1) * heights.len()].iter().collect();
        let mut request = config.request.clone();
        request.motion = motion;
        let name = if motion == config.request.motion {
            out.emit.xar.box_name.clone()
        } else {
            ChairBox::default_name(motion).to_string()
        };
        let mut preflight = preflight.clone();
        preflight.hint = start_hint(motion).into();
        let chair_box = ChairBox {
            motion,
            name,
            plans: plans
                .iter()
                .zip(&heights)
                .map(|(c, &h)| {
                    let failed = c.check.verdict > c.expected;
                    ChairPlan {
                        chair_height_m: h,
                        // A failing plan stays out of the box unless asked
                        // for; either way the box refuses its height.
                        timeline: if failed && !config.allow_infeasible {
                            Timeline { curves: Vec::new(), ..c.timeline.clone() }
                        } else {
                            c.timeline.clone()
                        },
                        notes: plan_notes(c),
                        check_failed: failed.then(|| format!("{}: {}", c.check.verdict.name(), c.check.reason)),
                        controller: if failed && !config.allow_infeasible { None } else { script_controller(c, out) },
                    }
                })
                .collect(),
            preflight,
            mode: *mode,
            numbers: out.emit.python.numbers,
            comments: vec![format!(
                "Generated by stsc {}: {} chairs {text} cm every {} cm; model `{}`, {} fps.",
                env!("CARGO_PKG_VERSION"),
                describe_range(&request),
                format_g(step_of(&heights), 6),
                request.model.name,
                request.fps
            )],
        };
        if compiled.iter().all(|c| c.check.verdict > c.expected) {
            return Err(Error::CheckFailed(format!(
                "`{}`: the plan for every chair of {text} cm fails its check (at {} cm: {}: {}); {}; nothing written",
                chair_box.name,
                format_g(heights[0] * 100.0, 6),
                failed_rule(plans[0]),
                plans[0].check.reason,
                super::feasible::planned_heights_words(&request)
            )));
        }
        if !config.quiet {
            report_range(&chair_box, &plans, config.allow_infeasible);
        }
        boxes.push(chair_box);
    }
    if let Some(required) = config.require {
        // Each plan as good as `--require` asks, or as good as its motion
        // can be (sitting down ends `seated`).
        let refused: Vec<String> = jobs
            .iter()
            .zip(&compiled)
            .filter(|(_, c)| c.check.verdict > required.max(c.expected))
            .map(|(&(motion, h), c)| {
                let name = boxes.iter().find(|b| b.motion == motion).map_or("", |b| b.name.as_str());
                format!("{name} {} cm (`{}`)", format_g(h * 100.0, 6), c.check.verdict.name())
            })
            .collect();
        if !refused.is_empty() {
            return Err(Error::CheckFailed(format!(
                "`--require {}`: {} of {} plans fail the check: {}; nothing written",
                required.name(),
                refused.len(),
                jobs.len(),
                refused.join(", ")
            )));
        }
    }
    let written = match out.format {
        OutputFormat::Cbl => {
            let mut members = Vec::new();
            for b in &boxes {
                members.push((project::sanitize_name(&b.name)?, chair_box::write_box_xar(b, &out.emit.xar)?));
            }
            Written::File(cbl::write_library(&out.emit.name, &members)?)
        }
        OutputFormat::Xar => Written::File(chair_box::write_xar(&boxes[0], &out.emit.xar)?.into_bytes()),
        OutputFormat::Project => {
            Written::Folder(project::write_behavior(&out.emit.name, chair_box::write_xar(&boxes[0], &out.emit.xar)?)?)
        }
        other => unreachable!("into_config refuses `{}` with a range", other.name()),
    };
    write_written(&out.dest, &written, out.force)?;
    if !config.quiet {
        let names: Vec<String> = boxes.iter().map(|b| format!("`{}`", b.name)).collect();
        eprintln!(
            "stsc: wrote {}: {} with {} plans each, chairs {text} cm every {} cm",
            target(&config),
            names.join(" and "),
            heights.len(),
            format_g(step_of(&heights), 6)
        );
    }
    Ok(())
}
pub(crate) fn describe(request: &CompileRequest) -> String {
    let what = match (request.motion, request.phases) {
        (Motion::Stand, PhaseSet::All) => "stand up from",
        (Motion::Stand, PhaseSet::Transfer) => "halfway up from",
        (Motion::Sit, PhaseSet::All) => "sit down on",
        (Motion::Sit, PhaseSet::Transfer) => "halfway down to",
    };
    format!("{what} a chair {} cm high", crate::number::format_g(request.chair.height_m * 100.0, 6))
}

/// `stand up from` or `sit down on` (what a range's box does).
fn describe_range(request: &CompileRequest) -> &'static str {
    match (request.motion, request.phases) {
        (Motion::Stand, PhaseSet::All) => "stand up from",
        (Motion::Stand, PhaseSet::Transfer) => "halfway up from",
        (Motion::Sit, PhaseSet::All) => "sit down on",
        (Motion::Sit, PhaseSet::Transfer) => "halfway down to",
    }
}

/// The step between the first two heights, cm (0 for one height).
fn step_of(heights_m: &[f64]) -> f64 {
    match heights_m {
        [a, b, ..] => crate::number::round_significant((b - a) * 100.0, 9),
        _ => 0.0,
    }
}

/// An error compiling the chair `h` m high, saying which.
fn at_height(err: Error, h: f64) -> Error {
    let prefix = format!("the {} cm chair: ", format_g(h * 100.0, 6));
    match err {
        Error::Usage(m) => Error::Usage(prefix + &m),
        Error::Invalid { location, message } => Error::Invalid { location, message: prefix + &message },
        Error::CheckFailed(m) => Error::CheckFailed(prefix + &m),
        other => other,
    }
}

/// What the planner and the check said about a range's plans: each kind
/// of planner warning once, with the heights it came up at; one line per
/// plan that failed its check; one summary line per box.
fn report_range(chair_box: &ChairBox, plans: &[&Compiled], kept: bool) {
    let mut codes: Vec<(&crate::stages::Warning, Vec<String>)> = Vec::new();
    for (p, c) in chair_box.plans.iter().zip(plans) {
        let height = format_g(p.chair_height_m * 100.0, 6);
        for w in c.warnings.iter().filter(|w| w.code != "check-failed") {
            match codes.iter_mut().find(|(seen, _)| seen.code == w.code) {
                Some((_, heights)) => heights.push(height.clone()),
                None => codes.push((w, vec![height.clone()])),
            }
        }
    }
    for (w, heights) in &codes {
        let also = match &heights[1..] {
            [] => String::new(),
            more => format!(" (also at {} cm)", more.join(", ")),
        };
        let kind = if w.is_note() { "note" } else { "warning" };
        eprintln!("{kind}: {} {} cm: {}{also}", chair_box.name, heights[0], w.message);
    }
    let failed = plans.iter().filter(|c| c.check.verdict > c.expected).count();
    let consequence = if kept {
        "its plan is kept (`--allow-infeasible`), the box refuses to play it"
    } else {
        "the box refuses that height (`--allow-infeasible` keeps its plan)"
    };
    for (p, c) in chair_box.plans.iter().zip(plans) {
        if c.check.verdict > c.expected {
            eprintln!(
                "warning: {} {} cm: the check says `{}` ({}): {}; {consequence}",
                chair_box.name,
                format_g(p.chair_height_m * 100.0, 6),
                c.check.verdict.name(),
                failed_rule(c),
                c.check.reason
            );
        }
    }
    let expected = plans.first().map_or("", |c| c.expected.name());
    eprintln!(
        "check: {}: {} of {} plans `{expected}`{}",
        chair_box.name,
        plans.len() - failed,
        plans.len(),
        chair_box.failed_heights().map(|f| format!("; failed: {f}")).unwrap_or_default()
    );
}
