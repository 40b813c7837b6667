//! Robustness trials: a motion simulated many times, each time on a robot
//! and a chair drawn at random from an uncertainty model
//! (docs/robustness.md).
//!
//! * [`Uncertainty`] is the model: a range per parameter, from the robot
//!   description's `[trials]` table, overridden by a trials file
//!   ([`UncertaintySpec`]), the defaults of [`Uncertainty::default`] where
//!   neither says.
//! * [`draw`] draws one trial's [`Variation`] from a seed; [`Variation::apply`]
//!   turns it into the robot description and [`SimOptions`] that
//!   [`crate::simulate::simulate`] takes.
//! * [`run`] simulates `n` trials in parallel (rayon). Trial `i` of seed `S`
//!   is drawn from its own seed [`trial_seed`]`(S, i)`, so neither the
//!   number of threads nor their scheduling changes a number; every draw is
//!   a PCG64 stream (rand_pcg, portable), turned into a float by integer
//!   arithmetic, the same on every machine.
//! * [`TrialsReport`] counts the outcomes, gives the success rate with its
//!   95 % Wilson score interval and the worst trial's seed, which
//!   `stsc simulate --trial-seed K` replays alone.

use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;
use serde::Serialize;

use crate::chair::ChairStyle;
use crate::robot::Robot;
/// The uncertainty model is robot data (a description's `[trials]` table);
/// the trials draw from it.
pub use crate::robot::uncertainty::{Span, Uncertainty, UncertaintySpec};
use crate::simulate::{FallDirection, Program, SimOptions, SimReport, SimVerdict, simulate_program};
use crate::timeline::CurveUnit;

/// Trial `index`'s seed under the run's seed `seed` (SplitMix64 of both:
/// neighbouring trials get unrelated streams).
pub fn trial_seed(seed: u64, index: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03))
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A float in [0, 1) from the top 53 bits of a draw: integer arithmetic
/// and one exact conversion, the same on every machine.
fn unit(rng: &mut Pcg64) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// One trial's world: the values drawn from the model.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Variation {
    pub seed: u64,
    pub chair_height_offset_m: f64,
    pub seat_edge_offset_m: f64,
    pub board_thickness_m: f64,
    pub shell_scale: f64,
    /// Per link (the description's order).
    pub link_mass_scale: Vec<f64>,
    /// Per link, (x, y, z) in the link frame.
    pub com_offset_m: Vec<[f64; 3]>,
    pub sole_friction: f64,
    pub seat_friction: f64,
    pub motor_torque_scale: f64,
    pub servo_latency_s: f64,
    /// Per joint (the description's order); 0 for joints that are not
    /// angles (the hands).
    pub seated_pose_offset_rad: Vec<f64>,
    /// About y (pitch) and x (roll).
    pub floor_tilt_rad: [f64; 2],
}

/// Draws trial seed `seed`'s variation of `robot` from `model`. The order of
/// the draws is fixed: a change to it changes every trial.
pub fn draw(model: &Uncertainty, robot: &Robot, seed: u64) -> Variation {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut u = || unit(&mut rng);
    let chair_height_offset_m = model.chair_height_m.at(u());
    let seat_edge_offset_m = model.seat_edge_m.at(u());
    let board_thickness_m = model.board_thickness_m.at(u());
    let shell_scale = model.shell_scale.at(u());
    let link_mass_scale = robot.links.iter().map(|_| model.link_mass_scale.at(u())).collect();
    let com_offset_m = robot
        .links
        .iter()
        .map(|_| [model.com_offset_m.at(u()), model.com_offset_m.at(u()), model.com_offset_m.at(u())])
        .collect();
    let sole_friction = model.sole_friction.at(u());
    let seat_friction = model.seat_friction.at(u());
    let motor_torque_scale = model.motor_torque_scale.at(u());
    let servo_latency_s = model.servo_latency_s.at(u());
    let mut seated_pose_offset_rad: Vec<f64> = robot
        .joints
        .iter()
        .map(|j| {
            let v = model.seated_pose_rad.at(u());
            if j.unit == CurveUnit::Radian { v } else { 0.0 }
        })
        .collect();
    mirror_legs(robot, &mut seated_pose_offset_rad);
    let floor_tilt_rad = [model.floor_tilt_rad.at(u()), model.floor_tilt_rad.at(u())];
    Variation {
        seed,
        chair_height_offset_m,
        seat_edge_offset_m,
        board_thickness_m,
        shell_scale,
        link_mass_scale,
        com_offset_m,
        sole_friction,
        seat_friction,
        motor_torque_scale,
        servo_latency_s,
        seated_pose_offset_rad,
        floor_tilt_rad,
    }
}

/// The right leg's seated offsets mirror the left's (pitch joints alike,
/// roll joints opposite): NAO seated by hand has both soles on the floor,
/// and two legs bent independently by a few degrees each would put one
/// sole centimetres into the floor or above it. The arms and head keep
/// their own.
fn mirror_legs(robot: &Robot, offsets: &mut [f64]) {
    for (i, joint) in robot.joints.iter().enumerate() {
        let Some(rest) = joint.name.strip_prefix('R') else { continue };
        let leg = ["HipPitch", "KneePitch", "AnklePitch", "HipRoll", "AnkleRoll", "HipYawPitch"];
        if !leg.contains(&rest) {
            continue;
        }
        let Some(left) = robot.joint_index(&format!("L{rest}")) else { continue };
        let sign = if rest.ends_with("Roll") { -1.0 } else { 1.0 };
        offsets[i] = sign * offsets[left];
    }
}

impl Variation {
    /// The variation that changes nothing: `options` (and its chair) as
    /// they are, every scale 1, every offset 0.
    pub fn nominal(robot: &Robot, options: &SimOptions) -> Variation {
        let chair = options.chair;
        Variation {
            seed: 0,
            chair_height_offset_m: 0.0,
            seat_edge_offset_m: 0.0,
            board_thickness_m: chair.map_or(0.0, |c| c.board_thickness_m),
            shell_scale: 1.0,
            link_mass_scale: vec![1.0; robot.links.len()],
            com_offset_m: vec![[0.0; 3]; robot.links.len()],
            sole_friction: options.materials.sole_friction,
            seat_friction: chair.map_or(options.materials.seat_part_friction, |c| c.friction),
            motor_torque_scale: 1.0,
            servo_latency_s: options.latency_s,
            seated_pose_offset_rad: vec![0.0; robot.joints.len()],
            floor_tilt_rad: options.floor_tilt_rad,
        }
    }

    /// The robot and the options of this trial: `robot` and `options` (the
    /// nominal ones, with the chair the plan assumes) varied.
    pub fn apply(&self, robot: &Robot, options: &SimOptions) -> (Robot, SimOptions) {
        let mut robot = robot.enlarged_shells(self.shell_scale);
        // A worn motor gives this fraction of the torque for the same
        // command: its gain and its cap both scale.
        for joint in &mut robot.joints {
            joint.effort_n_m *= self.motor_torque_scale;
        }
        for (k, link) in robot.links.iter_mut().enumerate() {
            let scale = self.link_mass_scale.get(k).copied().unwrap_or(1.0);
            link.mass_kg *= scale;
            if let Some(t) = link.inertia_kg_m2.as_mut() {
                for v in [&mut t.xx, &mut t.yy, &mut t.zz, &mut t.xy, &mut t.xz, &mut t.yz] {
                    *v *= scale;
                }
            }
            if let Some(d) = self.com_offset_m.get(k) {
                link.com_m += nalgebra::Vector3::from(*d);
            }
        }
        let mut options = options.clone();
        if let Some(chair) = options.chair.as_mut() {
            chair.height_m += self.chair_height_offset_m;
            chair.hip_behind_edge_m += self.seat_edge_offset_m;
            if chair.style == ChairStyle::Stool {
                chair.board_thickness_m = self.board_thickness_m.min(chair.height_m);
            }
            chair.friction = self.seat_friction;
        }
        options.materials.seat_part_friction = self.seat_friction;
        options.materials.sole_friction = self.sole_friction;
        options.latency_s = self.servo_latency_s;
        options.start_offsets_rad = self.seated_pose_offset_rad.clone();
        options.floor_tilt_rad = self.floor_tilt_rad;
        (robot, options)
    }
}

/// How a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    Stood,
    StillSeated,
    /// Leaned on the chair or rested on the floor (`supported`).
    Supported,
    FellBackwards,
    FellForwards,
    FellSideways,
    /// The simulation refused or diverged.
    Failed,
}

impl Outcome {
    pub const ALL: [Outcome; 7] = [
        Outcome::Stood,
        Outcome::StillSeated,
        Outcome::Supported,
        Outcome::FellBackwards,
        Outcome::FellForwards,
        Outcome::FellSideways,
        Outcome::Failed,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Outcome::Stood => "stood",
            Outcome::StillSeated => "still-seated",
            Outcome::Supported => "supported",
            Outcome::FellBackwards => "fell-backwards",
            Outcome::FellForwards => "fell-forwards",
            Outcome::FellSideways => "fell-sideways",
            Outcome::Failed => "failed",
        }
    }

    fn of(report: &SimReport) -> Outcome {
        match report.verdict {
            SimVerdict::Stood => Outcome::Stood,
            SimVerdict::StillSeated => Outcome::StillSeated,
            SimVerdict::Supported => Outcome::Supported,
            SimVerdict::Fell => match report.fall.map(|f| f.direction) {
                Some(FallDirection::Forwards) => Outcome::FellForwards,
                Some(FallDirection::Sideways) => Outcome::FellSideways,
                _ => Outcome::FellBackwards,
            },
        }
    }

    /// How bad an outcome is, for the worst trial: a fall, then a failed
    /// simulation, leaning on the chair, staying seated, standing.
    fn severity(self) -> u8 {
        match self {
            Outcome::FellBackwards | Outcome::FellForwards | Outcome::FellSideways => 4,
            Outcome::Failed => 3,
            Outcome::Supported => 2,
            Outcome::StillSeated => 1,
            Outcome::Stood => 0,
        }
    }
}

/// One trial.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Trial {
    pub index: u64,
    /// Its seed: `--trial-seed` replays it.
    pub seed: u64,
    pub outcome: Outcome,
    pub success: bool,
    pub reason: String,
    /// The smallest distance of the CoP from the heel or toe edge once off
    /// the seat, m (how close a trial that stood came to tipping).
    pub cop_margin_m: Option<f64>,
    /// The world this trial drew from the model.
    pub variation: Variation,
}

/// A count of one outcome.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct OutcomeCount {
    pub outcome: Outcome,
    pub count: usize,
}

/// What the trials found.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TrialsReport {
    /// The run's seed.
    pub seed: u64,
    pub trials: usize,
    /// The outcome that counts as success (`stood`, or `still-seated` for
    /// sitting down).
    pub success_outcome: Outcome,
    pub successes: usize,
    pub success_rate: f64,
    /// 95 % Wilson score interval of the success rate.
    pub interval_95: [f64; 2],
    /// Every outcome with its count, in [`Outcome::ALL`] order.
    pub outcomes: Vec<OutcomeCount>,
    /// The worst trial (the most severe outcome; among equals, the one that
    /// stood closest to tipping, else the first).
    pub worst: Option<Trial>,
    pub model: Uncertainty,
    /// Every trial, in index order.
    pub runs: Vec<Trial>,
}

/// The 95 % Wilson score interval of `successes` out of `n`
/// (Wilson 1927; z = 1.959964).
pub fn wilson_95(successes: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, successes as f64 / n as f64);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// The outcome that counts as success for a motion whose plan expects
/// `expected`: `still-seated` for sitting down, `stood` otherwise.
pub fn success_outcome(expected: crate::stability::Verdict) -> Outcome {
    if expected == crate::stability::Verdict::Seated { Outcome::StillSeated } else { Outcome::Stood }
}

/// Simulates one trial: `program` on `robot` varied by trial seed `seed`
/// (the seed also seeds the sensors' noise).
pub fn simulate_trial(
    robot: &Robot,
    program: Program<'_>,
    options: &SimOptions,
    model: &Uncertainty,
    seed: u64,
) -> (Variation, Result<SimReport, crate::simulate::SimError>) {
    let variation = draw(model, robot, seed);
    let (varied, mut options) = variation.apply(robot, options);
    options.sensors.seed = seed;
    let report = simulate_program(&varied, program, &options);
    (variation, report)
}

/// Runs `n` trials of seed `seed` in parallel; `tick` is called after each.
#[allow(clippy::too_many_arguments)]
pub fn run(
    robot: &Robot,
    program: Program<'_>,
    options: &SimOptions,
    model: &Uncertainty,
    seed: u64,
    n: usize,
    success: Outcome,
    tick: &(dyn Fn() + Sync),
) -> TrialsReport {
    let runs: Vec<Trial> = (0..n as u64)
        .into_par_iter()
        .map(|index| {
            let trial = trial_seed(seed, index);
            let (variation, result) = simulate_trial(robot, program, options, model, trial);
            let (outcome, reason, cop_margin_m) = match result {
                Ok(r) => {
                    let margin =
                        r.cop_x_unseated_m.map(|e| (e.min + robot.sole.back_m).min(robot.sole.front_m - e.max));
                    (Outcome::of(&r), r.reason, margin)
                }
                Err(e) => (Outcome::Failed, e.to_string(), None),
            };
            tick();
            Trial { index, seed: trial, outcome, success: outcome == success, reason, cop_margin_m, variation }
        })
        .collect();
    summarise(seed, success, model, runs)
}

fn summarise(seed: u64, success: Outcome, model: &Uncertainty, runs: Vec<Trial>) -> TrialsReport {
    let successes = runs.iter().filter(|t| t.success).count();
    let n = runs.len();
    let outcomes = Outcome::ALL
        .iter()
        .map(|&o| OutcomeCount { outcome: o, count: runs.iter().filter(|t| t.outcome == o).count() })
        .collect();
    // Worst: failures before successes, then severity, then the smallest
    // CoP margin, then the first.
    let key = |t: &Trial| (!t.success, t.outcome.severity(), -t.cop_margin_m.unwrap_or(f64::INFINITY));
    let mut worst: Option<&Trial> = None;
    for t in &runs {
        let better = worst.is_none_or(|w| {
            let (a, b) = (key(t), key(w));
            (a.0, a.1) > (b.0, b.1) || ((a.0, a.1) == (b.0, b.1) && a.2 > b.2)
        });
        if better {
            worst = Some(t);
        }
    }
    TrialsReport {
        seed,
        trials: n,
        success_outcome: success,
        successes,
        success_rate: if n > 0 { successes as f64 / n as f64 } else { 0.0 },
        interval_95: wilson_95(successes, n),
        outcomes,
        worst: worst.cloned(),
        model: *model,
        runs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_the_formula_at_known_points() {
        // 0 of 10: [0, z^2/(n+z^2)] = [0, 0.2775].
        let [lo, hi] = wilson_95(0, 10);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.27753).abs() < 1e-4, "{hi}");
        // 50 of 100: 0.5 -+ 0.0962.
        let [lo, hi] = wilson_95(50, 100);
        assert!((lo - 0.40383).abs() < 1e-4 && (hi - 0.59617).abs() < 1e-4, "{lo} {hi}");
        // 190 of 200: Wilson 0.9104 .. 0.9727.
        let [lo, hi] = wilson_95(190, 200);
        assert!((lo - 0.91040).abs() < 1e-4 && (hi - 0.97265).abs() < 1e-4, "{lo} {hi}");
    }

    #[test]
    fn trial_seeds_are_distinct_and_fixed_by_seed_and_index() {
        let seeds: std::collections::BTreeSet<u64> = (0..1000).map(|i| trial_seed(7, i)).collect();
        assert_eq!(seeds.len(), 1000);
        assert_eq!(trial_seed(7, 3), trial_seed(7, 3));
        assert_ne!(trial_seed(7, 3), trial_seed(8, 3));
    }

    #[test]
    fn a_draw_is_fixed_by_its_seed() {
        let robot = Robot::nao_v5();
        let model = Uncertainty::default();
        assert_eq!(draw(&model, &robot, 42), draw(&model, &robot, 42));
        assert_ne!(draw(&model, &robot, 42), draw(&model, &robot, 43));
    }

    #[test]
    fn every_draw_stays_in_its_range() {
        let robot = Robot::nao_v5();
        let model = Uncertainty::default();
        for i in 0..500 {
            let v = draw(&model, &robot, trial_seed(1, i));
            assert!(model.chair_height_m.contains(v.chair_height_offset_m));
            assert!(model.seat_edge_m.contains(v.seat_edge_offset_m));
            assert!(model.board_thickness_m.contains(v.board_thickness_m));
            assert!(model.shell_scale.contains(v.shell_scale));
            assert!(v.link_mass_scale.iter().all(|s| model.link_mass_scale.contains(*s)));
            assert!(v.com_offset_m.iter().flatten().all(|d| model.com_offset_m.contains(*d)));
            assert!(model.sole_friction.contains(v.sole_friction));
            assert!(model.seat_friction.contains(v.seat_friction));
            assert!(model.motor_torque_scale.contains(v.motor_torque_scale));
            assert!(model.servo_latency_s.contains(v.servo_latency_s));
            assert!(v.seated_pose_offset_rad.iter().all(|d| model.seated_pose_rad.contains(*d)));
            assert!(v.floor_tilt_rad.iter().all(|d| model.floor_tilt_rad.contains(*d)));
        }
    }

    #[test]
    fn draws_cover_their_ranges() {
        // Uniform draws: over 500 trials each scalar comes within 5 % of
        // both ends of its range.
        let robot = Robot::nao_v5();
        let model = Uncertainty::default();
        let draws: Vec<Variation> = (0..500).map(|i| draw(&model, &robot, trial_seed(2, i))).collect();
        let check = |name: &str, span: Span, values: Vec<f64>| {
            let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
            let tol = 0.05 * (span.hi - span.lo);
            assert!(lo < span.lo + tol && hi > span.hi - tol, "{name}: {lo} .. {hi} in {span:?}");
        };
        check("chair_height_m", model.chair_height_m, draws.iter().map(|v| v.chair_height_offset_m).collect());
        check("servo_latency_s", model.servo_latency_s, draws.iter().map(|v| v.servo_latency_s).collect());
        check("motor_torque_scale", model.motor_torque_scale, draws.iter().map(|v| v.motor_torque_scale).collect());
        check("floor_tilt_rad", model.floor_tilt_rad, draws.iter().map(|v| v.floor_tilt_rad[1]).collect());
    }

    #[test]
    fn the_worst_trial_is_a_fall_before_a_lean_before_a_near_tip() {
        let robot = Robot::nao_v5();
        let model = Uncertainty::default();
        let t = |index, outcome, margin: Option<f64>| Trial {
            index,
            seed: index * 10,
            outcome,
            success: outcome == Outcome::Stood,
            reason: String::new(),
            cop_margin_m: margin,
            variation: draw(&model, &robot, index),
        };
        let runs = vec![
            t(0, Outcome::Stood, Some(0.01)),
            t(1, Outcome::Stood, Some(0.002)),
            t(2, Outcome::Supported, None),
            t(3, Outcome::FellBackwards, None),
            t(4, Outcome::FellForwards, None),
        ];
        let r = summarise(5, Outcome::Stood, &model, runs.clone());
        assert_eq!(r.worst.as_ref().map(|w| w.index), Some(3));
        assert_eq!(r.successes, 2);
        let r = summarise(5, Outcome::Stood, &model, runs[..2].to_vec());
        assert_eq!(r.worst.as_ref().map(|w| w.index), Some(1));
    }
}
