//! The pipeline: a validated request in, every stage's result out (the
//! stages in the paper's order, then the check on the physical robot).
//!
//! [`pipeline`] runs it once, for the values the request gives;
//! [`crate::search::compile`], the planner, runs it for every candidate its
//! search tries and records what it tried in [`Compiled::search`].

use serde::Serialize;

use crate::chair::{Chair, ChairStyle};
use crate::error::Error;
use crate::robot::{PlannerSettings, Robot, SearchSpace};
use crate::stability::{CheckOptions, StabilityReport, Verdict, check};
use crate::stages::com_estimate::{ComEstimate, estimate_com};
use crate::stages::joint_update::{JointUpdate, update_joints, updated_pose};
use crate::stages::phase_plan::{Motion, PhasePlan, PhaseSet, PlanInputs, Timing, plan_phases, standing_pose};
use crate::stages::prepared_pose::{PreparedPose, prepare};
use crate::stages::sampling::{SamplingOptions, sample};
use crate::stages::seated_pose::{SeatedPose, seated_pose};
use crate::stages::trajectory::{JointTrajectory, trajectories};
use crate::stages::{Warning, phase_plan::KeyPose};
use crate::timeline::Timeline;

/// Everything `compile` needs, already validated (see [`crate::cli`] for
/// how the command line becomes one).
#[derive(Debug, Clone)]
pub struct CompileRequest {
    /// The chair: its seat height, build and where NAO sits on it.
    pub chair: Chair,
    pub motion: Motion,
    pub phases: PhaseSet,
    /// The description the planner estimates the CoM with (`--model`).
    pub model: Robot,
    /// The physical robot the motion is checked on (`--robot`, or the
    /// built-in NAO V5).
    pub robot: Robot,
    /// How the motion is checked (the chair is filled in from `chair`); its
    /// `clearance_m` is also the clearance the planner keeps.
    pub check: CheckOptions,
    /// The model's planner settings with the command line's overrides.
    pub planner: PlannerSettings,
    /// The values the search may choose from where the command line left
    /// them open ([`crate::search`]); empty lists take `chair` and
    /// `planner` as they are.
    pub search: SearchSpace,
    /// Joint values of the seated pose given by the user (name, rad or
    /// ratio); the other joints take their derived values.
    pub pose_overrides: Vec<(String, f64)>,
    /// Where the seated pose came from, for the report (`derived`, a file).
    pub pose_source: String,
    /// Frames per second of the timeline grid.
    pub fps: u32,
    /// A key every this many frames inside moving pieces.
    pub key_every_frames: u32,
    /// Time of the first key (the start pose), s; at least one frame.
    pub lead_in_s: f64,
    /// Whether to build the runtime controller the scripts run around a
    /// stand-up plan ([`Compiled::controller`]); `false` plans open loop
    /// (a sweep that simulates nothing needs none).
    pub runtime_controller: bool,
}

/// Every stage's result.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Compiled {
    pub seated_pose: SeatedPose,
    pub prepared_pose: PreparedPose,
    pub com_estimate: ComEstimate,
    pub joint_update: JointUpdate,
    pub phase_plan: PhasePlan,
    pub trajectories: Vec<JointTrajectory>,
    /// The motion, ready for the emitters.
    #[serde(skip)]
    pub timeline: Timeline,
    /// The stability check of the motion on the physical robot.
    pub check: StabilityReport,
    /// The verdict the request asks for (stand: `stands`, sit: `seated`,
    /// `--phases transfer`: `halfway`).
    pub expected: Verdict,
    /// Where NAO sits: the chair with the hip setback the plan assumes.
    pub chair: Chair,
    /// What the search for margin tried and chose (`None`: nothing was
    /// left open).
    pub search: Option<SearchReport>,
    /// The runtime controller the script runs around the plan (`None`:
    /// the plan plays open loop).
    pub controller: Option<crate::controller::Controller>,
    pub warnings: Vec<Warning>,
}

/// How to put NAO on the chair the way the plan assumes.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Placement {
    pub motion: Motion,
    pub chair_style: ChairStyle,
    /// Seat height as measured, m.
    pub chair_height_m: f64,
    /// Its tolerance, m: the plan is for a seat this much lower.
    pub chair_height_tolerance_m: f64,
    /// Hip pitch axes behind the seat's front edge, m.
    pub hip_behind_edge_m: f64,
    /// Ankle axes in front of the hip axes, seated at the start (standing
    /// up) or at the end (sitting down), m.
    pub seated_ankle_ahead_of_hip_m: f64,
    /// Ankle axes in front of the seat's front edge while standing, m
    /// (negative: under the seat): where NAO stands up, or where to stand it
    /// before it sits down.
    pub standing_ankle_ahead_of_edge_m: f64,
    /// The posture the arms hold seated.
    pub seated_arms: String,
    /// Ankle axes in front of the seat's front edge, seated, m (negative:
    /// under the seat), when the plan placed the feet by it
    /// (`--ankle-from-edge`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seated_ankle_from_edge_m: Option<f64>,
}

impl Placement {
    /// One line for people: how to seat (or stand) NAO.
    pub fn describe(&self) -> String {
        let cm = |m: f64| crate::number::format_fixed(m * 100.0, 1);
        let chair = format!(
            "the {} cm {}{}",
            crate::number::format_g(self.chair_height_m * 100.0, 6),
            self.chair_style.name(),
            crate::chair::tolerance_words(self.chair_height_m, self.chair_height_tolerance_m)
        );
        match self.motion {
            Motion::Stand => format!(
                "seat NAO on {chair} with its hip joints {} cm behind the seat's front edge and its ankles {} cm in front of the hips{}, arms in the `{}` posture",
                cm(self.hip_behind_edge_m),
                cm(self.seated_ankle_ahead_of_hip_m),
                self.seated_ankle_from_edge_m
                    .map_or(String::new(), |m| format!(" ({} cm in front of the edge)", cm(m))),
                self.seated_arms
            ),
            Motion::Sit => format!(
                "stand NAO facing away from {chair}, its ankles {} cm in front of the seat's front edge",
                cm(self.standing_ankle_ahead_of_edge_m)
            ),
        }
    }
}

impl Compiled {
    /// How to put NAO on the chair the way the plan assumes.
    pub fn placement(&self, request: &CompileRequest) -> Placement {
        let p = &self.prepared_pose;
        Placement {
            motion: request.motion,
            chair_style: self.chair.style,
            chair_height_m: self.chair.height_m,
            chair_height_tolerance_m: self.chair.height_tolerance_m,
            hip_behind_edge_m: self.chair.hip_behind_edge_m,
            seated_ankle_ahead_of_hip_m: p.ankle_ahead_of_hip_before_m,
            standing_ankle_ahead_of_edge_m: p.ankle_ahead_of_hip_m - self.chair.hip_behind_edge_m,
            seated_arms: request.planner.seated_posture.clone(),
            seated_ankle_from_edge_m: self.seated_pose.ankle_from_edge_m,
        }
    }

    /// The plan's named poses (seated, prepared, transferred, standing), in
    /// the order the motion passes them.
    pub fn key_poses(&self) -> &[KeyPose] {
        &self.phase_plan.key_poses
    }
}

/// How much lower than planned the seat of the plan the seat adaptation
/// compares with is, m.
const LOWER_SEAT_M: f64 = 0.01;

/// The runtime controller of a plan that stands up (docs/algorithm.md,
/// "The runtime controller"): its seat-off gate where the CoM transfer
/// ends, its seat adaptation from the same plan (the same seat setback and
/// seat-off CoM) for a seat [`LOWER_SEAT_M`] lower.
pub fn runtime_controller(request: &CompileRequest, compiled: &Compiled) -> Option<crate::controller::Controller> {
    if !request.runtime_controller || request.motion != Motion::Stand || request.phases != PhaseSet::All {
        return None;
    }
    let gate = compiled.phase_plan.phases.iter().find(|p| p.name == "standing")?.start_s;
    let seat_off =
        compiled.search.as_ref().map_or(request.planner.seat_off_target_m(), |s| s.chosen().seat_off_com_x_m);
    let mut lower = request.fixed((compiled.chair.hip_behind_edge_m, seat_off));
    lower.chair.height_m -= LOWER_SEAT_M;
    let lower = pipeline(&lower).ok();
    Some(crate::controller::plan::controller(&crate::controller::plan::PlanParts {
        robot: &request.robot,
        timeline: &compiled.timeline,
        lower: lower.as_ref().map(|c| &c.timeline),
        lower_by_m: LOWER_SEAT_M,
        seat_off_gate_s: Some(gate),
        cycle_s: request.robot.motion_cycle_s(),
        min_battery: 0.25,
        max_start_error_rad: Some(5.0_f64.to_radians()),
    }))
}

/// The stages and the check, once: the search's free values (where NAO
/// sits, the seat-off CoM) taken as the request's chair and planner give
/// them, whatever its search space lists. [`crate::search::compile`] runs
/// this for every candidate it tries.
pub fn pipeline(request: &CompileRequest) -> Result<Compiled, Error> {
    let request = &request.fixed((request.chair.hip_behind_edge_m, request.planner.seat_off_target_m()));
    let model = &request.model;
    let planner = &request.planner;
    let mut warnings = Vec::new();
    // The stages plan for the lowest seat the measurement allows; the check
    // lowers the measured chair the same way.
    let chair = &request.chair.lowest();
    if let Some(e) = out_of_reach(request) {
        return Err(e);
    }
    let seated = seated_pose(model, planner, chair, &request.pose_overrides, &mut warnings).map_err(|e| match e {
        // The stage speaks of the seat it planned for: say where it came from.
        Error::Usage(m) if request.chair.height_tolerance_m > 0.0 => Error::Usage(format!(
            "{m} (the plan is for the lowest seat of the {} cm given, `--chair-tolerance` {} cm)",
            crate::number::format_g(request.chair.height_m * 100.0, 6),
            crate::number::format_g(request.chair.height_tolerance_m * 100.0, 6)
        )),
        other => other,
    })?;
    let standing = standing_pose(model, planner, &seated.pose, &mut warnings);
    let prepared = prepare(model, planner, &seated, chair, request.check.clearance_m, &standing, &mut warnings);
    let estimate = estimate_com(model, &prepared.pose);
    let update = update_joints(model, planner, &prepared.pose, &estimate, &mut warnings);
    let transferred = updated_pose(model, &prepared.pose, &update);
    let first_frame = ((request.lead_in_s * f64::from(request.fps)).round() as u32).max(1);
    let inputs = PlanInputs {
        seated: &seated.pose,
        prepared: &prepared.pose,
        leg_path: &prepared.leg_path,
        transferred: &transferred,
        standing: &standing,
    };
    let timing = Timing { fps: request.fps, first_frame };
    let plan = plan_phases(model, planner, &inputs, request.motion, request.phases, timing);
    let trajectories = trajectories(&plan);
    let timeline =
        sample(model, &trajectories, SamplingOptions { fps: request.fps, key_every_frames: request.key_every_frames });
    let check_options =
        CheckOptions { chair_height_m: Some(request.chair.height_m), chair: request.chair, ..request.check.clone() };
    let check = check(&request.robot, &timeline, &check_options);
    // The planner's torque reserve (a torque beyond the limit is the
    // check's own failure).
    if let Some(worst) = check.torques.iter().max_by(|a, b| a.ratio.total_cmp(&b.ratio)) {
        let allowed = 1.0 - planner.torque_margin;
        if worst.ratio > allowed && worst.ratio <= 1.0 {
            warnings.push(Warning::new(
                "torque-margin",
                format!(
                    "`{}` needs {} % of its torque limit at {:.2} s; plans keep within {} %",
                    worst.joint,
                    crate::number::format_fixed(worst.ratio * 100.0, 0),
                    worst.peak_s,
                    crate::number::format_fixed(allowed * 100.0, 0)
                ),
            ));
        }
    }
    let expected = expected_verdict(request.motion, request.phases);
    if check.verdict > expected {
        warnings.push(Warning::new(
            "check-failed",
            format!("the check says `{}`, not `{}`: {}", check.verdict.name(), expected.name(), check.reason),
        ));
    }
    Ok(Compiled {
        seated_pose: seated,
        prepared_pose: prepared,
        com_estimate: estimate,
        joint_update: update,
        phase_plan: plan,
        trajectories,
        timeline,
        check,
        expected,
        chair: request.chair,
        search: None,
        controller: None,
        warnings,
    })
}

/// The error for a chair the model's legs cannot sit on with the shanks
/// vertical (the thigh cannot span seat to knee within the knee limits,
/// [`crate::stages::seated_pose::reachable_chair_heights`]), naming the
/// height as given (the plan is for its lowest seat, the tolerance lower);
/// `None` for a chair they can, or feet placed by `--ankle-from-edge`
/// (whose own reach the stage checks).
pub fn out_of_reach(request: &CompileRequest) -> Option<Error> {
    if request.planner.seated_ankle_from_edge_m.is_some() {
        return None;
    }
    let (low, high) = crate::stages::seated_pose::reachable_chair_heights(&request.model, &request.planner);
    let planned = request.chair.lowest().height_m;
    let why = if planned < low {
        "too low: its knees cannot bend far enough"
    } else if planned > high {
        "too high: its thighs cannot reach down from the seat to the knees with the feet on the floor"
    } else {
        return None;
    };
    let measured = if request.chair.height_tolerance_m > 0.0 {
        format!(
            " (planned for its lowest seat, {} cm lower)",
            crate::number::format_g(request.chair.height_tolerance_m * 100.0, 6)
        )
    } else {
        String::new()
    };
    Some(Error::Usage(format!(
        "`{}` cannot sit on the {} cm {}{measured}: it is {why}",
        request.model.name,
        crate::number::format_g(request.chair.height_m * 100.0, 6),
        request.chair.style.name()
    )))
}

/// The verdict a motion must earn: standing up `stands`, sitting down
/// `seated`, and either stopped halfway `halfway`.
pub fn expected_verdict(motion: Motion, phases: PhaseSet) -> Verdict {
    match (motion, phases) {
        (_, PhaseSet::Transfer) => Verdict::Halfway,
        (Motion::Stand, PhaseSet::All) => Verdict::Stands,
        (Motion::Sit, PhaseSet::All) => Verdict::Seated,
    }
}

impl CompileRequest {
    /// The request with one candidate's values filled in, (hip axes behind
    /// the seat's front edge m, seat-off CoM m in front of the ankles), and
    /// nothing left open.
    pub fn fixed(&self, (edge_m, seat_off_m): (f64, f64)) -> CompileRequest {
        let mut r = self.clone();
        r.chair.hip_behind_edge_m = edge_m;
        r.planner.seat_off_com_x_m = Some(seat_off_m);
        r.search = Default::default();
        r
    }

    /// A request with the model's own settings for a stool `chair_height_m`
    /// high (the [`crate::chair::defaults`], the seat height's tolerance the
    /// model's `chair_tolerance_m` if it gives one), checked on the built-in
    /// NAO V5:
    /// 25 fps, a key every 5 frames, the first key after 0.8 s.
    pub fn new(model: Robot, chair_height_m: f64) -> CompileRequest {
        let mut chair = Chair::new(ChairStyle::Stool, chair_height_m);
        if let Some(t) = model.planner.chair_tolerance_m {
            chair.height_tolerance_m = t;
        }
        CompileRequest {
            chair,
            motion: Motion::Stand,
            phases: PhaseSet::All,
            planner: model.planner.clone(),
            search: model.planner.search.clone(),
            model,
            robot: Robot::nao_v5(),
            check: CheckOptions::default(),
            pose_overrides: Vec::new(),
            pose_source: "derived".into(),
            fps: 25,
            key_every_frames: 5,
            lead_in_s: 0.8,
            runtime_controller: true,
        }
    }
}

// ---------------------------------------------------------------------------
// What the search tried and chose ([`crate::search`] fills it in; a
// compile's result carries it, so the types are the pipeline's).

/// The worst case the search judges every candidate in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct WorstCase {
    /// The seat's front edge this much further from the hips, m.
    pub edge_m: f64,
    /// A stool's board this thick, m.
    pub board_thickness_m: f64,
    /// The body's shells (not the soles or thighs) this much larger.
    pub shell_scale: f64,
    /// The whole-body CoM this far off the model's, m.
    pub com_shift_m: f64,
}

/// One candidate and how it did.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Candidate {
    /// Where NAO sits: hip axes behind the seat's front edge, m.
    pub hip_behind_edge_m: f64,
    /// Where the CoM is brought before seat-off, m in front of the ankles.
    pub seat_off_com_x_m: f64,
    /// The nominal check's verdict and reason.
    pub verdict: Verdict,
    pub reason: String,
    /// The closest a shell NAO does not sit on comes to the chair, nominal
    /// and in the worst case, m (`None` without a chair).
    pub clearance_m: Option<f64>,
    pub clearance_worst_m: Option<f64>,
    /// The CoP's smallest margin inside the support polygon off the seat,
    /// nominal and less the CoM uncertainty, m.
    pub cop_margin_m: Option<f64>,
    pub cop_margin_worst_m: Option<f64>,
    /// The smaller of the two worst-case margins, m.
    pub score_m: f64,
    /// The larger of the two, m: what decides between equal scores.
    pub other_m: f64,
    /// The largest share of a motor's torque limit the nominal check's
    /// inverse dynamics needs (`None`: no dynamics).
    pub torque_ratio: Option<f64>,
    /// Whether that leaves the planner's torque reserve
    /// (`[planner] torque_margin`) unused.
    pub torque_reserve_kept: bool,
}

/// What the search tried and chose.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SearchReport {
    pub worst_case: WorstCase,
    /// Every candidate, in the order tried.
    pub candidates: Vec<Candidate>,
    /// Index of the chosen one.
    pub chosen: usize,
}

impl SearchReport {
    pub fn chosen(&self) -> &Candidate {
        &self.candidates[self.chosen]
    }
}
