//! Chair-height sweeps: compile and check a motion for many chair heights
//! (in parallel) and tabulate what each stage did and what the check says.
//!
//! With a second axis, the distance of the ankles in front of the seat's
//! front edge (`--ankle-from-edge FROM..TO`), a sweep is the map humanoid
//! sit-to-stand benchmarks draw (REEM-C's protocol): a grid of chair height
//! by foot placement, one row per cell ([`render_map`] tabulates it).
//!
//! The paper's result, "halfway standing and sitting down from chairs having
//! heights between 9.5 and 11.5 cm", is one such table; `docs/sweep.md`
//! shows it for both models.

use rayon::prelude::*;
use serde::Serialize;

use crate::compile::CompileRequest;
use crate::error::Error;
use crate::number::{format_fixed, round_significant};
use crate::search::compile;
use crate::stability::{Region, Verdict};

/// One chair height's outcome. In JSON, a row's `outcome` says which it
/// is: `checked` rows carry the stage values and the check's verdict,
/// `failed` rows the error message and the exit status `stsc compile` would
/// have stopped with at that height.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SweepRow {
    /// Seat height, m.
    pub chair_height_m: f64,
    /// Where the feet were placed seated: the ankle axes this far in front
    /// of the seat's front edge, m (`--ankle-from-edge`); absent for the
    /// derived pose (shanks vertical).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ankle_from_edge_m: Option<f64>,
    /// The chair's build (the sweep's `--chair-style`).
    pub chair_style: crate::chair::ChairStyle,
    /// Which way the motion goes (the sweep's `--motion`).
    pub motion: crate::stages::phase_plan::Motion,
    #[serde(flatten)]
    pub outcome: SweepOutcome,
}

/// What the stages and the check found, or why the height failed.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(tag = "outcome", rename_all = "kebab-case")]
pub enum SweepOutcome {
    /// The motion was compiled and checked.
    Checked(Box<SweepResult>),
    /// No motion for this height.
    Failed(SweepFailure),
}

/// Why a height has no motion.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SweepFailure {
    /// The error, one line, as `stsc compile` would print it after `error: `.
    pub error: String,
    /// The exit status `stsc compile` would stop with (2: bad input).
    pub exit_status: u8,
}

impl SweepRow {
    /// The figures of the checked motion, or why there is none.
    pub fn result(&self) -> Result<&SweepResult, &SweepFailure> {
        match &self.outcome {
            SweepOutcome::Checked(r) => Ok(r),
            SweepOutcome::Failed(f) => Err(f),
        }
    }
}

/// The figures of one compiled and checked motion.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SweepResult {
    /// Stage 1: seated knee and hip, rad.
    pub seated_knee_rad: f64,
    pub seated_hip_rad: f64,
    /// Stage 4: the hip update (Eq. 4-5), rad, and whether the limit bound it.
    pub hip_update_rad: f64,
    pub hip_clamped: bool,
    /// Eq. (7), m.
    pub residual_m: f64,
    /// Eq. (8), rad.
    pub ankle_update_rad: f64,
    /// When the hips leave the seat, s.
    pub seat_off_s: Option<f64>,
    /// The worst Table 1 region while the hips are off the seat.
    pub worst_region: Option<Region>,
    /// The CoP's smallest distance to the polygon edge off the seat, m.
    pub min_margin_m: Option<f64>,
    /// The hip axes' distance behind the seat's front edge the plan assumes
    /// (chosen by the search unless given), m.
    pub hip_behind_edge_m: f64,
    /// The robot's closest approach to the chair after seat-off (shell,
    /// chair part, time).
    pub min_chair_clearance: Option<crate::stability::Closest>,
    pub verdict: Verdict,
    pub reason: String,
    /// The rule that made the verdict `infeasible` (the earliest broken).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rule: Option<crate::stability::Rule>,
    /// The physics simulation's verdict (`stsc sweep --simulate`).
    pub simulated: Option<Simulated>,
}

/// What the rigid-body simulation found for one height.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Simulated {
    pub verdict: crate::simulate::SimVerdict,
    /// When the hips leave the seat for good, s.
    pub seat_off_s: Option<f64>,
    pub reason: String,
    /// Robustness trials (`stsc sweep --simulate --trials N`).
    pub trials: Option<TrialsSummary>,
}

/// Robustness trials at one height ([`crate::trials::TrialsReport`]
/// without the runs).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TrialsSummary {
    pub trials: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub interval_95: [f64; 2],
    pub outcomes: Vec<crate::trials::OutcomeCount>,
    /// The worst trial's seed (`stsc simulate --trial-seed`).
    pub worst_seed: Option<u64>,
}

impl From<&crate::trials::TrialsReport> for TrialsSummary {
    fn from(r: &crate::trials::TrialsReport) -> TrialsSummary {
        TrialsSummary {
            trials: r.trials,
            successes: r.successes,
            success_rate: r.success_rate,
            interval_95: r.interval_95,
            outcomes: r.outcomes.clone(),
            worst_seed: r.worst.as_ref().map(|w| w.seed),
        }
    }
}

/// How many robustness trials a sweep runs at each height.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTrials {
    pub model: crate::trials::Uncertainty,
    pub n: usize,
    pub seed: u64,
}

/// Parses a chair range `FROM..TO` in centimetres, as `--chair` takes it
/// (`flag` names the option in the error).
pub fn parse_range_cm(flag: &str, text: &str) -> Result<(f64, f64), Error> {
    let bad = || Error::Usage(format!("`{flag}` takes a range of centimetres like `8..14`, got `{text}`"));
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    Ok((a, b))
}

/// Ankle-to-edge distances from `from_cm` to `to_cm` inclusive every
/// `step_cm` (`--ankle-from-edge FROM..TO --ankle-step CM`), in metres; the
/// end is kept when the step does not divide the range.
pub fn distances(from_cm: f64, to_cm: f64, step_cm: f64) -> Result<Vec<f64>, Error> {
    if !(from_cm.is_finite() && to_cm.is_finite() && step_cm.is_finite()) || to_cm < from_cm || step_cm <= 0.0 {
        return Err(Error::Usage(format!(
            "the ankle-from-edge range must be increasing with a positive `--ankle-step`, got {from_cm}..{to_cm} step {step_cm}"
        )));
    }
    let n = ((to_cm - from_cm) / step_cm + 1e-9).floor() as usize;
    if n > 1000 {
        return Err(Error::Usage(format!("{} ankle distances are too many; use a larger `--ankle-step`", n + 1)));
    }
    let mut out: Vec<f64> = (0..=n).map(|i| round_significant(from_cm + i as f64 * step_cm, 12) / 100.0).collect();
    if (out.last().copied().unwrap_or(0.0) * 100.0 - to_cm).abs() > 1e-9 {
        out.push(to_cm / 100.0);
    }
    Ok(out)
}

/// One cell of a sweep: a chair height, m, and (on a map) where the feet
/// are placed, the ankle axes this far in front of the seat's front edge, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    pub chair_height_m: f64,
    /// `None`: the template's placement.
    pub ankle_from_edge_m: Option<f64>,
}

/// The cells of a sweep, chair height by chair height (and, with
/// `distances_m`, every distance at each height, in order).
pub fn grid(heights_m: &[f64], distances_m: Option<&[f64]>) -> Vec<SweepPoint> {
    match distances_m {
        None => heights_m.iter().map(|&h| SweepPoint { chair_height_m: h, ankle_from_edge_m: None }).collect(),
        Some(ds) => heights_m
            .iter()
            .flat_map(|&h| ds.iter().map(move |&d| SweepPoint { chair_height_m: h, ankle_from_edge_m: Some(d) }))
            .collect(),
    }
}

/// Chair heights from `from_cm` to `to_cm` inclusive every `step_cm`, in
/// metres; the end is kept when the step does not divide the range.
pub fn heights(from_cm: f64, to_cm: f64, step_cm: f64) -> Result<Vec<f64>, Error> {
    if !(from_cm.is_finite() && to_cm.is_finite() && step_cm.is_finite())
        || from_cm <= 0.0
        || to_cm < from_cm
        || step_cm <= 0.0
    {
        return Err(Error::Usage(format!(
            "the chair range must be positive and increasing with a positive step, got {from_cm}..{to_cm} step {step_cm}"
        )));
    }
    let n = ((to_cm - from_cm) / step_cm + 1e-9).floor() as usize;
    if n > 100_000 {
        return Err(Error::Usage(format!("{} chair heights are too many; use a larger `--step`", n + 1)));
    }
    // Integer multiples of the step, rounded to 1e-9 cm, so that 8..14 step
    // 0.25 gives exactly 8, 8.25, ... 14.
    let mut out: Vec<f64> = (0..=n).map(|i| round_significant(from_cm + i as f64 * step_cm, 12) / 100.0).collect();
    if (out.last().copied().unwrap_or(0.0) * 100.0 - to_cm).abs() > 1e-9 {
        out.push(to_cm / 100.0);
    }
    Ok(out)
}

/// Compiles and checks `template` at every height, in parallel; `tick` is
/// called once per finished height (for a progress bar). Rows come back in
/// the order of `heights_m`.
pub fn sweep(template: &CompileRequest, heights_m: &[f64], tick: &(dyn Fn() + Sync)) -> Vec<SweepRow> {
    sweep_with(template, &grid(heights_m, None), None, None, tick)
}

/// [`sweep`] over any cells ([`grid`]), and with `simulation` also simulates every compiled motion on
/// the chair the plan seats NAO on at each height, and with `trials` also
/// runs that many robustness trials there ([`crate::trials::run`]; `tick`
/// is then called once per height and trial, else once per height).
pub fn sweep_with(
    template: &CompileRequest,
    points: &[SweepPoint],
    simulation: Option<&crate::simulate::SimOptions>,
    trials: Option<&SweepTrials>,
    tick: &(dyn Fn() + Sync),
) -> Vec<SweepRow> {
    points
        .par_iter()
        .map(|point| {
            let h = point.chair_height_m;
            let mut request = template.clone();
            request.chair = request.chair.with_height(h);
            if let Some(d) = point.ankle_from_edge_m {
                request.planner.seated_ankle_from_edge_m = Some(d);
            }
            let result = compile(&request).map(|c| SweepResult {
                simulated: simulation.map(|o| {
                    let o = crate::simulate::SimOptions { chair: Some(c.chair), ..o.clone() };
                    let trials = trials.map(|t| {
                        let success = crate::trials::success_outcome(c.expected);
                        let report = crate::trials::run(
                            &request.robot,
                            crate::simulate::Program::of(&c),
                            &o,
                            &t.model,
                            t.seed,
                            t.n,
                            success,
                            tick,
                        );
                        TrialsSummary::from(&report)
                    });
                    match crate::simulate::simulate_program(&request.robot, crate::simulate::Program::of(&c), &o) {
                        Ok(r) => Simulated { verdict: r.verdict, seat_off_s: r.seat_off_s, reason: r.reason, trials },
                        Err(e) => Simulated {
                            verdict: crate::simulate::SimVerdict::Fell,
                            seat_off_s: None,
                            reason: format!("the simulation failed: {e}"),
                            trials,
                        },
                    }
                }),
                seated_knee_rad: c.seated_pose.knee_rad,
                seated_hip_rad: c.seated_pose.hip_rad,
                hip_update_rad: c.joint_update.hip_update_rad,
                hip_clamped: c.joint_update.hip_clamped,
                residual_m: c.joint_update.residual_m,
                ankle_update_rad: c.joint_update.ankle_update_rad,
                seat_off_s: c.check.seat_off_s,
                worst_region: c.check.worst_region_unseated,
                min_margin_m: c.check.min_margin_unseated_m,
                hip_behind_edge_m: c.chair.hip_behind_edge_m,
                min_chair_clearance: c.check.min_chair_clearance_unseated.clone(),
                verdict: c.check.verdict,
                rule: c.check.violations.first().map(|v| v.rule),
                reason: c.check.reason,
            });
            if trials.is_none() || simulation.is_none() {
                tick();
            }
            let outcome = match result {
                Ok(r) => SweepOutcome::Checked(Box::new(r)),
                Err(e) => SweepOutcome::Failed(SweepFailure { error: e.to_string(), exit_status: e.exit_status() }),
            };
            SweepRow {
                chair_height_m: h,
                ankle_from_edge_m: request.planner.seated_ankle_from_edge_m,
                chair_style: request.chair.style,
                motion: request.motion,
                outcome,
            }
        })
        .collect()
}

/// Table layouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableFormat {
    Markdown,
    Csv,
    Json,
}

const HEADERS: [&str; 16] = [
    "chair (cm)",
    "seated knee (deg)",
    "seated hip (deg)",
    "hip update (deg)",
    "hip clamped",
    "residual (mm)",
    "ankle update (deg)",
    "seat-off (s)",
    "worst CoP region",
    "min margin (mm)",
    "hips behind edge (cm)",
    "chair clearance (mm)",
    "closest shell",
    "verdict",
    "simulated",
    "trials: success (95 % interval)",
];

/// The table's cells, formatted.
fn cells(row: &SweepRow) -> Vec<String> {
    let chair = format_fixed(row.chair_height_m * 100.0, 2);
    match row.result() {
        Err(e) => {
            let mut v = vec![chair];
            v.extend(std::iter::repeat_n("-".to_string(), HEADERS.len() - 4));
            v.push(format!("refused: {}", e.error));
            v.push("-".into());
            v.push("-".into());
            v
        }
        Ok(r) => vec![
            chair,
            format_fixed(r.seated_knee_rad.to_degrees(), 1),
            format_fixed(r.seated_hip_rad.to_degrees(), 1),
            format_fixed(r.hip_update_rad.to_degrees(), 1),
            if r.hip_clamped { "yes" } else { "no" }.to_string(),
            format_fixed(r.residual_m * 1000.0, 1),
            format_fixed(r.ankle_update_rad.to_degrees(), 1),
            r.seat_off_s.map_or("-".into(), |t| format_fixed(t, 2)),
            r.worst_region.map_or("-".into(), |g| g.name().to_string()),
            r.min_margin_m.map_or("-".into(), |m| format_fixed(m * 1000.0, 1)),
            format_fixed(r.hip_behind_edge_m * 100.0, 1),
            r.min_chair_clearance.as_ref().map_or("-".into(), |c| format_fixed(c.distance_m * 1000.0, 1)),
            r.min_chair_clearance.as_ref().map_or("-".into(), |c| format!("{} / {}", c.shell, c.part)),
            match r.rule {
                Some(rule) => format!("{} ({})", r.verdict.name(), rule_name(rule)),
                None => r.verdict.name().to_string(),
            },
            r.simulated.as_ref().map_or("-".into(), |s| s.verdict.name().to_string()),
            r.simulated.as_ref().and_then(|s| s.trials.as_ref()).map_or("-".into(), |t| {
                format!(
                    "{} % ({} .. {} %) of {}",
                    format_fixed(t.success_rate * 100.0, 1),
                    format_fixed(t.interval_95[0] * 100.0, 1),
                    format_fixed(t.interval_95[1] * 100.0, 1),
                    t.trials
                )
            }),
        ],
    }
}

/// A rule's name as the JSON spells it (`hip-below-seat`).
fn rule_name(rule: crate::stability::Rule) -> String {
    serde_json::to_value(rule).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// Renders the rows as a table.
pub fn render(rows: &[SweepRow], format: TableFormat) -> String {
    // The simulation column only when something was simulated.
    let simulated = rows.iter().any(|r| r.result().is_ok_and(|r| r.simulated.is_some()));
    let trials =
        rows.iter().any(|r| r.result().is_ok_and(|r| r.simulated.as_ref().is_some_and(|s| s.trials.is_some())));
    let width = HEADERS.len() - usize::from(!trials) - usize::from(!simulated);
    let cells = |row: &SweepRow| cells(row).into_iter().take(width).collect::<Vec<_>>();
    match format {
        TableFormat::Markdown => {
            let mut out = format!("| {} |\n|{}\n", HEADERS[..width].join(" | "), "---|".repeat(width));
            for row in rows {
                out.push_str(&format!("| {} |\n", cells(row).join(" | ")));
            }
            out
        }
        TableFormat::Csv => {
            let mut out = HEADERS[..width].iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(",");
            out.push('\n');
            for row in rows {
                out.push_str(&cells(row).iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(","));
                out.push('\n');
            }
            out
        }
        TableFormat::Json => crate::json::to_json(&rows),
    }
}

/// What a map's cell says: the trials' success rate with its 95 % Wilson
/// interval, else the check's verdict (and the simulation's, if simulated),
/// or `refused` where no motion was compiled (out of reach).
fn map_cell(row: &SweepRow) -> String {
    match row.result() {
        Err(_) => "refused".into(),
        Ok(r) => match r.simulated.as_ref() {
            Some(Simulated { trials: Some(t), .. }) => format!(
                "{} % ({} .. {}) of {}",
                format_fixed(t.success_rate * 100.0, 1),
                format_fixed(t.interval_95[0] * 100.0, 1),
                format_fixed(t.interval_95[1] * 100.0, 1),
                t.trials
            ),
            Some(s) => format!("{} / {}", r.verdict.name(), s.verdict.name()),
            None => r.verdict.name().to_string(),
        },
    }
}

/// Renders a map's rows (a sweep over [`grid`] with distances) as a table:
/// a row per chair height, a column per ankle-to-edge distance, each cell
/// [`map_cell`] (`-` where the rows hold no such cell). JSON is the rows,
/// as [`render`] writes them.
pub fn render_map(rows: &[SweepRow], format: TableFormat) -> String {
    let mut heights: Vec<f64> = Vec::new();
    let mut distances: Vec<f64> = Vec::new();
    for row in rows {
        if !heights.contains(&row.chair_height_m) {
            heights.push(row.chair_height_m);
        }
        if let Some(d) = row.ankle_from_edge_m.filter(|d| !distances.contains(d)) {
            distances.push(d);
        }
    }
    distances.sort_by(f64::total_cmp);
    let corner = "chair (cm) \\ ankle from edge (cm)".to_string();
    let header: Vec<String> =
        std::iter::once(corner).chain(distances.iter().map(|d| format_fixed(d * 100.0, 1))).collect();
    let lines: Vec<Vec<String>> = heights
        .iter()
        .map(|&h| {
            std::iter::once(format_fixed(h * 100.0, 2))
                .chain(distances.iter().map(|&d| {
                    rows.iter()
                        .find(|r| r.chair_height_m == h && r.ankle_from_edge_m == Some(d))
                        .map_or("-".to_string(), map_cell)
                }))
                .collect()
        })
        .collect();
    match format {
        TableFormat::Markdown => {
            let mut out = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
            for line in &lines {
                out.push_str(&format!("| {} |\n", line.join(" | ")));
            }
            out
        }
        TableFormat::Csv => {
            let mut out = String::new();
            for line in std::iter::once(&header).chain(&lines) {
                out.push_str(&line.iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(","));
                out.push('\n');
            }
            out
        }
        TableFormat::Json => crate::json::to_json(&rows),
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_with_spaces_and_refuse_other_text() {
        assert_eq!(parse_range_cm("--chair", "8..14").unwrap(), (8.0, 14.0));
        assert_eq!(parse_range_cm("--chair", " 9.5 .. 11.5 ").unwrap(), (9.5, 11.5));
        for bad in ["8", "8..", "..14", "a..b", "8-14"] {
            let err = parse_range_cm("--chair", bad).unwrap_err().to_string();
            assert!(err.contains("`--chair` takes a range of centimetres like `8..14`"), "{bad}: {err}");
        }
    }

    #[test]
    fn heights_are_exact_grid_points() {
        let h = heights(8.0, 14.0, 0.25).unwrap();
        assert_eq!(h.len(), 25);
        assert_eq!(h[0], 0.08);
        assert_eq!(h[4], 0.09);
        assert_eq!(*h.last().unwrap(), 0.14);
        assert_eq!(heights(9.0, 10.0, 0.3).unwrap().last(), Some(&0.10), "the end is kept");
        assert!(heights(10.0, 9.0, 0.5).is_err());
        assert!(heights(9.0, 10.0, 0.0).is_err());
        assert!(heights(0.0, 10.0, 1.0).is_err());
        assert!(heights(1.0, 1e9, 1e-3).is_err(), "too many");
    }

    #[test]
    fn rows_keep_their_order_and_refusals() {
        let template = CompileRequest::new(crate::robot::Robot::nao_v5(), 0.11);
        let heights = [0.04, 0.11, 0.095];
        let count = std::sync::atomic::AtomicUsize::new(0);
        let rows = sweep(&template, &heights, &|| {
            count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        });
        assert_eq!(count.into_inner(), 3);
        assert_eq!(rows.iter().map(|r| r.chair_height_m).collect::<Vec<_>>(), heights);
        assert!(rows[0].result().unwrap_err().error.contains("cannot sit on the 4 cm stool"), "{:?}", rows[0]);
        let md = render(&rows, TableFormat::Markdown);
        assert_eq!(md.lines().count(), 2 + 3);
        assert!(md.lines().nth(2).unwrap().starts_with("| 4.00 | - |"));
        let csv = render(&rows, TableFormat::Csv);
        assert!(csv.lines().nth(2).unwrap().starts_with("11.00,"), "{csv}");
    }
}
