//! Plans chosen for margin: the planner's free parameters picked by a search
//! that maximises the worst margin over the uncertainty a real chair and
//! robot bring (docs/algorithm.md, "Plans chosen for margin").
//!
//! [`compile`] (re-exported as `stsc::compile`) is the planner's entry
//! point: it runs [`crate::compile::pipeline`], the stages and the check,
//! once per candidate; the pipeline never calls back up here.
//!
//! Free are the values the robot description's `[planner.search]` lists and
//! the command line leaves open: where NAO sits on the seat (its hip axes
//! behind the front edge) and where the CoM is brought before the hips leave
//! the seat. The search runs in two rounds: every seat setback with the
//! first seat-off target listed, then the other targets at the best setback
//! of the first round; if no candidate of those gives the verdict the
//! request asks for, a third round tries every combination left. Each
//! candidate is compiled and checked kinematically,
//! then checked again in a *worst case*: the chair's front edge
//! [`WorstCase::edge_m`] further from the hips than planned (the robot
//! seated that much further back, or the chair measured that much off), a
//! stool's board [`WorstCase::board_thickness_m`] thick, the body's shells
//! (all but the soles and the thighs NAO sits on) [`WorstCase::shell_scale`]
//! larger; and the CoP margin less [`WorstCase::com_shift_m`] for link masses
//! and centres of mass that are not the model's. A candidate's score is the
//! smaller of its worst-case chair clearance and CoP margin. The candidate
//! chosen is the best-scoring one among those whose nominal check gives the
//! verdict the request asks for (if none does, the best-scoring of all, and
//! the compile warns), and among those the ones whose motors keep the
//! planner's torque reserve (`[planner] torque_margin`: the check's inverse
//! dynamics needs at most 70 % of any motor's limit) before the others; a tie within half a millimetre goes to the larger of
//! the other worst-case margin, then to the larger seat setback (a safer
//! seat), then to the seat-off CoM nearer the middle of the feet.

use rayon::prelude::*;

use crate::chair::{Chair, ChairStyle};
/// What the search tried and chose: a compile's result carries it
/// ([`Compiled::search`]), so its types are the pipeline's.
pub use crate::compile::{Candidate, SearchReport, WorstCase};
use crate::compile::{CompileRequest, Compiled, pipeline};
use crate::error::Error;
use crate::robot::{Robot, SearchSpace};
use crate::stability::{StabilityReport, Verdict, check};

/// The uncertainty the search keeps margin for (docs/robustness.md): a
/// chair's front edge measured and a robot seated to 1.5 cm, boards up to
/// 4 cm, shells up to 20 % larger, link masses 10 % and centres of mass
/// 5 mm off.
pub const WORST_CASE: WorstCase =
    WorstCase { edge_m: 0.015, board_thickness_m: 0.04, shell_scale: 1.2, com_shift_m: 0.005 };

/// Compiles `request`: the pipeline (see the crate documentation), with
/// the search for margin over whatever the request leaves open. The
/// planner's entry point: it calls the pipeline ([`pipeline`]) once per
/// candidate, never the other way round.
pub fn compile(request: &CompileRequest) -> Result<Compiled, Error> {
    // Feet placed by their distance from the edge: search only the seat
    // setbacks that reach it (none reaching: the first one's error).
    let edges = &request.search.hip_behind_edge_m;
    let reachable =
        crate::stages::seated_pose::reachable_setbacks(&request.model, &request.planner, &request.chair, edges);
    let setbacks =
        if reachable.len() < edges.len() && !reachable.is_empty() { Some(reachable) } else { perch_setbacks(request) };
    let restricted;
    let request = match setbacks {
        Some(setbacks) => {
            restricted = CompileRequest {
                search: SearchSpace { hip_behind_edge_m: setbacks, ..request.search.clone() },
                ..request.clone()
            };
            &restricted
        }
        None => request,
    };
    if let [only] = candidates(request)[..] {
        let fixed = request.fixed(only);
        let mut compiled = pipeline(&fixed)?;
        compiled.controller = crate::compile::runtime_controller(&fixed, &compiled);
        return Ok(compiled);
    }
    let (mut compiled, report) = search(request, pipeline)?;
    compiled.search = Some(report);
    compiled.controller = crate::compile::runtime_controller(request, &compiled);
    Ok(compiled)
}

/// On a seat so high that from none of the setbacks the search may choose
/// the thighs rest on it (shanks vertical, they would cross its front
/// edge), the perch setbacks at which they do: NAO perches on the edge
/// (`[planner.search] perch_hip_behind_edge_m`); `None` where the usual
/// setbacks serve, or nothing is searched.
fn perch_setbacks(request: &CompileRequest) -> Option<Vec<f64>> {
    let search = &request.search;
    if request.planner.seated_ankle_from_edge_m.is_some()
        || search.hip_behind_edge_m.is_empty()
        || search.perch_hip_behind_edge_m.is_empty()
    {
        return None;
    }
    let lowest = request.chair.lowest();
    let rests = |setback: f64| {
        let chair = Chair { hip_behind_edge_m: setback, ..lowest };
        crate::stages::seated_pose::thighs_rest_on_seat(&request.model, &request.planner, &chair)
    };
    if search.hip_behind_edge_m.iter().any(|&b| rests(b)) {
        return None;
    }
    let perches: Vec<f64> = search.perch_hip_behind_edge_m.iter().copied().filter(|&b| rests(b)).collect();
    (!perches.is_empty()).then_some(perches)
}

/// The candidates a request leaves open: every combination of its search
/// space's values, the request's own value where a list is empty.
pub fn candidates(request: &CompileRequest) -> Vec<(f64, f64)> {
    let (edges, targets) = axes(request);
    edges.iter().flat_map(|&e| targets.iter().map(move |&t| (e, t))).collect()
}

/// The values each free parameter may take: the search space's list, or
/// the request's own value where the list is empty.
fn axes(request: &CompileRequest) -> (Vec<f64>, Vec<f64>) {
    let space = &request.search;
    let edges = if space.hip_behind_edge_m.is_empty() {
        vec![request.chair.hip_behind_edge_m]
    } else {
        space.hip_behind_edge_m.clone()
    };
    let targets = if space.seat_off_com_x_m.is_empty() {
        vec![request.planner.seat_off_target_m()]
    } else {
        space.seat_off_com_x_m.clone()
    };
    (edges, targets)
}

/// Compiles and scores `values` in parallel, in their order.
fn run(
    request: &CompileRequest,
    worst_robot: &Robot,
    pipeline: &(impl Fn(&CompileRequest) -> Result<Compiled, Error> + Sync),
    values: Vec<(f64, f64)>,
) -> Result<Vec<(Compiled, Candidate)>, Error> {
    values
        .par_iter()
        .map(|&values| {
            let concrete = request.fixed(values);
            let compiled = pipeline(&concrete)?;
            let candidate = score(&concrete, &compiled, worst_robot, values);
            Ok((compiled, candidate))
        })
        .collect()
}

/// The index of the best of `tried` (the first of equals).
fn choose(tried: &[(Compiled, Candidate)]) -> usize {
    let mut chosen = 0;
    for (i, (compiled, candidate)) in tried.iter().enumerate().skip(1) {
        if beats(candidate, &tried[chosen].1, compiled.expected) {
            chosen = i;
        }
    }
    chosen
}

/// Compiles every candidate with `pipeline` and returns the chosen one's
/// compilation with the report of the search.
pub fn search(
    request: &CompileRequest,
    pipeline: impl Fn(&CompileRequest) -> Result<Compiled, Error> + Sync,
) -> Result<(Compiled, SearchReport), Error> {
    let worst_robot = request.robot.enlarged_shells(WORST_CASE.shell_scale);
    let (edges, targets) = axes(request);
    // Two rounds, each compiled and scored in parallel and then chosen from
    // in the order listed (the choice does not depend on scheduling): every
    // seat setback with the first seat-off target, then the other targets at
    // the best setback.
    let mut tried = run(request, &worst_robot, &pipeline, edges.iter().map(|&e| (e, targets[0])).collect())?;
    let best_edge = tried[choose(&tried)].1.hip_behind_edge_m;
    tried.extend(run(request, &worst_robot, &pipeline, targets[1..].iter().map(|&t| (best_edge, t)).collect())?);
    // A third round when no candidate gives the verdict asked for: every
    // combination not yet tried (a greedy second round can miss the one
    // setback where a later target works).
    if !tried.iter().any(|(compiled, c)| c.verdict <= compiled.expected) {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        let rest: Vec<(f64, f64)> = candidates(request)
            .into_iter()
            .filter(|&(e, t)| !tried.iter().any(|(_, c)| same(c.hip_behind_edge_m, e) && same(c.seat_off_com_x_m, t)))
            .collect();
        tried.extend(run(request, &worst_robot, &pipeline, rest)?);
    }
    let chosen = choose(&tried);
    let scored: Vec<Candidate> = tried.iter().map(|(_, c)| c.clone()).collect();
    let compiled = tried.into_iter().nth(chosen).expect("at least one candidate").0;
    Ok((compiled, SearchReport { worst_case: WORST_CASE, candidates: scored, chosen }))
}

fn score(request: &CompileRequest, compiled: &Compiled, worst_robot: &Robot, values: (f64, f64)) -> Candidate {
    let nominal = &compiled.check;
    let mut options = request.check.clone();
    options.chair_height_m = Some(request.chair.height_m);
    options.chair = request.chair;
    options.chair.hip_behind_edge_m += WORST_CASE.edge_m;
    // The worst case is scored by its clearances: kinematics only.
    options.dynamics = false;
    if options.chair.style == ChairStyle::Stool {
        options.chair.board_thickness_m = WORST_CASE.board_thickness_m.min(request.chair.height_m);
    }
    let worst = check(worst_robot, &compiled.timeline, &options);
    let clearance_m = body_clearance(nominal);
    let clearance_worst_m = body_clearance(&worst);
    let cop_margin_m = nominal.min_margin_unseated_m;
    let cop_margin_worst_m = cop_margin_m.map(|m| m - WORST_CASE.com_shift_m);
    let margins = [clearance_worst_m, cop_margin_worst_m].into_iter().flatten();
    let score_m = margins.clone().fold(f64::INFINITY, f64::min);
    let torque_ratio = nominal.torques.iter().map(|t| t.ratio).reduce(f64::max);
    let torque_reserve_kept = torque_ratio.is_none_or(|r| r <= 1.0 - request.planner.torque_margin);
    let other_m = margins.fold(f64::NEG_INFINITY, f64::max);
    Candidate {
        hip_behind_edge_m: values.0,
        seat_off_com_x_m: values.1,
        verdict: nominal.verdict,
        reason: nominal.reason.clone(),
        clearance_m,
        clearance_worst_m,
        cop_margin_m,
        cop_margin_worst_m,
        score_m,
        other_m,
        torque_ratio,
        torque_reserve_kept,
    }
}

/// The closest approach to the chair of the shells it is judged on.
fn body_clearance(report: &StabilityReport) -> Option<f64> {
    report.min_chair_clearance.as_ref().map(|c| c.distance_m)
}

/// Whether `a` beats the best so far, `b` (see the module documentation).
fn beats(a: &Candidate, b: &Candidate, expected: Verdict) -> bool {
    let (a_ok, b_ok) = (a.verdict <= expected, b.verdict <= expected);
    if a_ok != b_ok {
        return a_ok;
    }
    if a.torque_reserve_kept != b.torque_reserve_kept {
        return a.torque_reserve_kept;
    }
    const TIE_M: f64 = 0.0005;
    if (a.score_m - b.score_m).abs() > TIE_M {
        return a.score_m > b.score_m;
    }
    if (a.other_m - b.other_m).abs() > TIE_M {
        return a.other_m > b.other_m;
    }
    if (a.hip_behind_edge_m - b.hip_behind_edge_m).abs() > 1e-9 {
        return a.hip_behind_edge_m > b.hip_behind_edge_m;
    }
    a.seat_off_com_x_m.abs() < b.seat_off_com_x_m.abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::phase_plan::Motion;

    fn candidate(score_m: f64, torque_reserve_kept: bool) -> Candidate {
        Candidate {
            hip_behind_edge_m: 0.01,
            seat_off_com_x_m: 0.0,
            verdict: Verdict::Stands,
            reason: String::new(),
            clearance_m: Some(score_m),
            clearance_worst_m: Some(score_m),
            cop_margin_m: Some(0.03),
            cop_margin_worst_m: Some(0.025),
            score_m,
            other_m: 0.025,
            torque_ratio: Some(if torque_reserve_kept { 0.5 } else { 0.8 }),
            torque_reserve_kept,
        }
    }

    #[test]
    fn a_plan_that_keeps_the_torque_reserve_beats_a_better_scored_one_that_does_not() {
        let (kept, spent) = (candidate(0.010, true), candidate(0.020, false));
        assert!(beats(&kept, &spent, Verdict::Stands));
        assert!(!beats(&spent, &kept, Verdict::Stands));
        // Among plans that keep it, the score decides.
        assert!(beats(&candidate(0.020, true), &kept, Verdict::Stands));
        // The verdict comes first.
        let failing = Candidate { verdict: Verdict::Infeasible, ..candidate(0.030, true) };
        assert!(beats(&spent, &failing, Verdict::Stands));
    }

    #[test]
    fn the_whole_grid_is_tried_only_when_the_first_rounds_fail() {
        let request = |motion: Motion, cm: f64| {
            let mut r = CompileRequest::new(Robot::nao_v5(), cm / 100.0);
            r.motion = motion;
            r
        };
        let grid = candidates(&request(Motion::Stand, 11.0)).len();
        let (edges, targets) = axes(&request(Motion::Stand, 11.0));
        let two_rounds = edges.len() + targets.len() - 1;
        assert!(grid > two_rounds, "{grid} combinations, {two_rounds} in two rounds");
        // Standing on 11 cm the first two rounds find a plan that stands.
        let stand = crate::compile(&request(Motion::Stand, 11.0)).unwrap();
        assert_eq!(stand.search.as_ref().unwrap().candidates.len(), two_rounds);
        assert_eq!(stand.check.verdict, Verdict::Stands);
        // Sitting down on 12.5 cm they do not (the best setback of the first
        // round has no seat-off target that works), and the third round
        // finds one that does at another setback.
        let sit = crate::compile(&request(Motion::Sit, 12.5)).unwrap();
        let report = sit.search.as_ref().unwrap();
        assert_eq!(report.candidates.len(), grid);
        assert!(report.candidates[..two_rounds].iter().all(|c| c.verdict == Verdict::Infeasible));
        assert_eq!(sit.check.verdict, Verdict::Seated, "{}", sit.check.reason);
        assert!(report.chosen >= two_rounds, "chosen from the third round: {}", report.chosen);
    }
}
