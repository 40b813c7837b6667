//! The check itself: the timeline sampled every `step_s`, the kinematics of
//! every sample (pass 1), its dynamics and contact forces (pass 2), the CoP
//! and its margins (pass 3), then the rules judged over the samples and the
//! verdict.

use nalgebra::Vector3;

use super::body::{HeadPoint, Kin, MassSums, Motors};
use super::limits::{sample_times, unknown_joints};
use super::polygon::{PolygonCache, signed_distance, x_extent};
use super::report::{CheckSample, Region, Rule, TorqueMargin, Verdict, Violation, extent_of};
use super::seat::{SeatState, clearances, seat_states};
use super::support::{self, Feet, SeatContact};
use super::trackers::{
    DepthTracker, FallTracker, FootTracker, LimitTracker, RollingTracker, TorqueTracker, WorstTracker,
};
use super::{ALMOTION_PERIOD_S, CheckOptions, GRAVITY_M_S2, StabilityReport, ZmpModel, rest_pose};
use crate::chair::Chair;
use crate::clearance::Placed;
use crate::number::format_mm;
use crate::pose::Pose;
use crate::robot::Robot;
use crate::robot::dynamics::{Dynamics, MAX_DIFFERENCE_STEP_S, Snapshot};
use crate::robot::kinematics::{Body, Kinematics};
use crate::timeline::{CurveSampler, Timeline};

/// What pass 1 keeps of a sample's dynamics.
#[derive(Debug, Clone, Copy)]
struct Dyn {
    /// The exact ZMP; `None` when the body needs no upward force.
    zmp: Option<[f64; 2]>,
    /// The seat and feet sharing (seated samples).
    seated: Option<Seated>,
}

/// A seated sample's share between seat and feet.
#[derive(Debug, Clone, Copy)]
struct Seated {
    load: Option<support::Load>,
    /// Its row of motor torques in the seated table.
    row: usize,
    /// Its seat contact points, `seat_points[points.0..points.1]`.
    points: (usize, usize),
}

/// Checks `timeline` on `robot`. Joints the timeline does not drive hold
/// the description's `standinit` posture (0 if it has none).
pub fn check(robot: &Robot, timeline: &Timeline, options: &CheckOptions) -> StabilityReport {
    let rest = rest_pose(robot);
    let samplers = || -> Vec<(usize, CurveSampler<'_>)> {
        timeline
            .curves
            .iter()
            .filter(|c| !c.muted)
            .filter_map(|c| robot.joint_index(&c.joint).map(|i| (i, CurveSampler::new(c))))
            .collect()
    };
    let step = if options.step_s > 0.0 && options.step_s.is_finite() { options.step_s } else { 0.01 };
    let mut violations = unknown_joints(robot, timeline);
    let times = sample_times(timeline.duration_s(), step);
    let duration = timeline.duration_s();
    let n = times.len();
    // Differences over h <= 5 ms around each sample; at the default 10 ms
    // step the poses at t + h are the next sample's at t - h.
    let h = step / (2.0 * (step / (2.0 * MAX_DIFFERENCE_STEP_S)).ceil().max(1.0));
    // Without the dynamics: no motors to judge.
    let motors = if options.dynamics { Motors::of(robot, options.stiffness) } else { Motors { list: Vec::new() } };
    let head = HeadPoint::of(robot);
    let masses = MassSums::of(robot);

    // Pass 1: the kinematics of every sample, and every shell placed in
    // the ground frame.
    let mut tracker = LimitTracker::default();
    let mut pose = rest.clone();
    let mut curves = samplers();
    let mut sequence = Kinematics::for_sequence(robot);
    let mut snapshots: Vec<Snapshot> = Vec::with_capacity(if options.dynamics { n } else { 1 });
    let mut bodies: Vec<Kin> = Vec::with_capacity(n);
    let mut placed: Vec<Placed> = Vec::with_capacity(n * robot.shells.len());
    for &t in &times {
        for (i, sampler) in &mut curves {
            let s = sampler.sample(t);
            pose.set(*i, s.value);
            tracker.joint(&robot.joints[*i], t, s.value, s.slope_per_s);
        }
        // (Kept for the dynamics; without them one buffer does.)
        if options.dynamics || snapshots.is_empty() {
            snapshots.push(Snapshot::new(robot));
        }
        let snap = snapshots.last_mut().expect("just pushed");
        snap.compute(robot, &pose, &mut sequence);
        bodies.push(Kin::of(robot, snap, head, &masses));
        placed
            .extend(robot.shells.iter().map(|shell| crate::clearance::place(&shell.shape, &snap.frames()[shell.link])));
    }
    // Keys themselves, where the sampling may fall between.
    for curve in timeline.curves.iter().filter(|c| !c.muted) {
        if let Some(joint) = robot.joint(&curve.joint) {
            for key in &curve.keys {
                tracker.joint(joint, key.time_s, key.value, 0.0);
            }
        }
    }
    violations.extend(tracker.violations);

    let straight_hip = Body::new(robot, &Pose::zeros(robot)).hip_m(robot).z;
    let clearance = robot.seat.hip_above_seat_m;
    let shells = robot.shells.len();
    let shells_at = |k: usize| &placed[k * shells..(k + 1) * shells];
    let first_hip = bodies.first().map_or(straight_hip, |b| b.hip.z);
    // A given height is judged at the lowest its tolerance allows
    // ([`Chair::lowest`]); an inferred one is where the pose sits, exactly.
    let tolerance = options.chair_height_m.map_or(0.0, |_| options.chair.height_tolerance_m);
    let (chair, inferred) = match options.chair_height_m {
        Some(h) => (Some(h - tolerance), false),
        // A first pose with the hips well below standing height is seated,
        // on a seat where its shells rest (or its hips' clearance below).
        None if first_hip < 0.75 * straight_hip => {
            let front = bodies[0].hip.x + options.chair.hip_behind_edge_m;
            let resting = crate::clearance::resting_seat_height_m(robot, shells_at(0), &options.chair, front);
            (Some(resting.unwrap_or(first_hip - clearance)), true)
        }
        None => (None, false),
    };
    // The hips' height on the seat with level thighs.
    let seat_hip = chair.map(|h| h + clearance);
    // The chair at the height judged, exactly (`lowest` of an exact chair
    // only keeps its board no thicker than the seat is high).
    let placed_chair = chair.map(|h| Chair { height_tolerance_m: 0.0, ..options.chair.with_height(h) }.lowest());
    // The chair stands still in the world, not in the ground frame of the
    // feet: where it is in each sample's frame, and whether the hips rest
    // on it, follow from [`seat_states`].
    let front_edge_x = seat_hip.zip(placed_chair).map(|(s, c)| {
        c.front_edge_x_m(
            bodies.len(),
            |k| bodies[k].hip.x,
            |k, front| {
                crate::chair::sitting_gap_m(
                    crate::clearance::seat_gap(robot, shells_at(k), &c.seat(front)),
                    bodies[k].hip.z - s,
                )
            },
        )
    });
    let seat = seat_states(robot, &bodies, &placed, placed_chair.zip(front_edge_x), seat_hip, options.seat_tolerance_m);
    let seated: Vec<bool> = seat.iter().map(|s| s.seated).collect();

    // Pass 2: the dynamics of every sample, from the poses `h` before and
    // after it. While the hips rest on the seat and slide along it they
    // hold still in the world and the feet slide: accelerations are taken
    // against the hips; otherwise against the feet.
    let mut curves = samplers();
    let mut before = Snapshot::new(robot);
    let mut after = Snapshot::new(robot);
    let mut after_s: Option<f64> = None;
    let mut dynamics = Dynamics::new(robot);
    let mut contacts = Vec::with_capacity(8);
    let mut seat_contact = SeatContact::default();
    let mut seat_points: Vec<[f64; 2]> = Vec::new();
    let mut joint_torques = vec![0.0; robot.joints.len()];
    let mut standing_torques = Vec::with_capacity(n * motors.len());
    let mut seated_torques = Vec::new();
    let mut dyns: Vec<Dyn> = Vec::with_capacity(n);
    let hip_of = |s: &Snapshot| {
        let c = &robot.chain;
        0.5 * (s.frames()[robot.joints[c.l_hip].child].p + s.frames()[robot.joints[c.r_hip].child].p)
    };
    for (k, &t) in times.iter().enumerate().filter(|_| options.dynamics) {
        let continues = after_s.is_some_and(|a| (a - (t - h)).abs() < 1e-9);
        if continues {
            std::mem::swap(&mut before, &mut after);
        } else {
            evaluate(robot, &mut curves, t - h, &mut pose, &mut sequence, &mut before);
        }
        evaluate(robot, &mut curves, t + h, &mut pose, &mut sequence, &mut after);
        after_s = Some(t + h);
        let at = &snapshots[k];
        let body = &bodies[k];
        let origins =
            if seat[k].hips_still { [hip_of(&before), body.hip.coords, hip_of(&after)] } else { [Vector3::zeros(); 3] };
        dynamics.compute([&before, at, &after], origins, h);
        let feet = Feet::new(robot, body.left_sole, body.right_sole);
        support::standing(&dynamics.total, &feet, &mut contacts);
        dynamics.joint_torques(robot, at, &contacts, &mut joint_torques);
        motors.push(&joint_torques, &mut standing_torques);
        let mut seated_load = None;
        if let (Some(height), true) = (chair, seated[k]) {
            support::seat_contact(robot, at, height, &mut seat_contact);
            let load = support::seated(&dynamics.total, &feet, &seat_contact, options.chair.friction, &mut contacts);
            dynamics.joint_torques(robot, at, &contacts, &mut joint_torques);
            let row = seated_torques.len() / motors.len().max(1);
            motors.push(&joint_torques, &mut seated_torques);
            let start = seat_points.len();
            seat_points.extend(seat_contact.points.iter().map(|p| p.1));
            seated_load = Some(Seated { load, row, points: (start, seat_points.len()) });
        }
        dyns.push(Dyn { zmp: dynamics.zmp_m(), seated: seated_load });
    }
    drop(snapshots);

    let m = motors.len();
    let point_mass = point_mass_zmp(&bodies, step);
    if !options.dynamics {
        dyns.extend(point_mass.iter().map(|&z| Dyn { zmp: Some(z), seated: None }));
    }
    let judged_zmp = |k: usize| match options.zmp_model {
        ZmpModel::Multibody => dyns[k].zmp,
        ZmpModel::PointMass => Some(point_mass[k]),
    };

    // Seat-off by force: before a lift-off, the stretch over which the feet
    // alone could hold the body (the floor pushing up, the ZMP inside their
    // polygon by the margin the check holds standing to) is judged as
    // standing.
    let mut polygons = PolygonCache::default();
    let zmp_margin: Vec<f64> = bodies
        .iter()
        .enumerate()
        .map(|(k, b)| {
            judged_zmp(k)
                .map_or(f64::NEG_INFINITY, |z| signed_distance(polygons.feet(robot, &b.left_sole, &b.right_sole), z))
        })
        .collect();
    let mut unloaded = vec![false; n];
    for j in 1..n {
        if seated[j - 1] && !seated[j] {
            let mut i = j;
            while i > 0 && seated[i - 1] && zmp_margin[i - 1] >= options.margin_m {
                unloaded[i - 1] = true;
                i -= 1;
            }
        }
    }
    let first_lift = (1..n).find(|&j| seated[j - 1] && !seated[j]);
    let seat_off_force_s = first_lift.and_then(|j| {
        let start = (0..j).rev().take_while(|&i| unloaded[i]).last()?;
        Some(times[start])
    });
    let standing_judged = |k: usize| !seated[k] || unloaded[k];

    // Pass 3: what the contacts carry, the CoP and its margins.
    let mut samples = Vec::with_capacity(n);
    let mut feet = FootTracker::default();
    let mut seat_depth = DepthTracker::default();
    let mut falls = FallTracker::default();
    let mut rolling = RollingTracker::default();
    for (k, (&t, body)) in times.iter().zip(&bodies).enumerate() {
        let com = body.com;
        let d = &dyns[k];
        let standing = standing_judged(k);
        let support_feet = Feet::new(robot, body.left_sole, body.right_sole);
        let zmp = judged_zmp(k);
        let (cop, seat_share, seated_margin) = match (standing, d.seated) {
            (false, Some(s)) => {
                let cop = match options.zmp_model {
                    ZmpModel::Multibody => s.load.map(|l| l.cop_m),
                    ZmpModel::PointMass => zmp,
                };
                let points = &seat_points[s.points.0..s.points.1];
                let hull = polygons.seated(robot, &body.left_sole, &body.right_sole, points);
                let cop = cop.unwrap_or([com.x, com.y]);
                (cop, s.load.map_or(1.0, |l| l.seat_share), Some(signed_distance(hull, cop)))
            }
            _ => (zmp.unwrap_or([com.x, com.y]), 0.0, None),
        };
        if standing && zmp.is_none() {
            falls.sample(t);
        }
        let polygon = polygons.feet(robot, &body.left_sole, &body.right_sole);
        let support_x = x_extent(polygon);
        // Standing, the CoP is the judged ZMP, whose margin is known.
        let margin = if standing && zmp.is_some() { zmp_margin[k] } else { signed_distance(polygon, cop) };
        let region = Region::of(cop[0], margin, options.regions_m);
        let foot_edge = standing.then(|| {
            let (shares, cops) = support::feet_cops(&support_feet, cop);
            (0..2)
                .filter(|&side| shares[side] > 0.05)
                .map(|side| {
                    let (d, edge) = support::sole_edge_distance(robot, &support_feet, side, cops[side]);
                    (d, side, edge)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
        });
        rolling.sample(t, foot_edge.flatten(), step);
        let row = match (standing, d.seated) {
            (false, Some(s)) => &seated_torques[s.row * m..(s.row + 1) * m],
            _ => &standing_torques[k * m..(k + 1) * m],
        };
        let torque_ratio = motors.ratios(row).fold(0.0, f64::max);
        let hip = body.hip;
        let SeatState { front_x, gap, .. } = seat[k];
        if let Some(g) = gap {
            seat_depth.sample(t, -g);
        }
        feet.sample(robot, &body.left_sole, &body.right_sole, t);
        samples.push(CheckSample {
            time_s: t,
            com_m: [com.x, com.y, com.z],
            hat_com_m: [body.hat.x, body.hat.z],
            cop_m: cop,
            zmp_m: d.zmp.unwrap_or([com.x, com.y]),
            zmp_point_mass_m: point_mass[k],
            region,
            margin_m: margin,
            seated_margin_m: seated_margin,
            support_x_m: support_x,
            seated: seated[k],
            seat_share,
            foot_edge_m: foot_edge.flatten().map(|e| e.0),
            torque_ratio,
            head_floor_m: body.head.z,
            hip_seat_m: gap,
            hip_floor_m: hip.z,
            chair_clearance_m: None,
            floor_clearance_m: f64::INFINITY,
            chair_front_x_m: front_x,
        });
    }
    let near = clearances(robot, &placed, &mut samples, placed_chair.as_ref(), options.clearance_m);
    violations.extend(near.violations);
    violations.extend(seat_depth.violation(options.seat_tolerance_m));
    violations.extend(feet.violation());
    violations.extend(falls.violation());

    // The CoP against the support of seat and feet while the seat carries
    // weight, against the feet's polygon once they carry everything.
    let judged: Vec<bool> = (0..n).map(standing_judged).collect();
    let mut min_margin: Option<(f64, f64)> = None;
    let mut min_seated: Option<(f64, f64)> = None;
    let mut worst_region = None;
    let mut outside = WorstTracker::default();
    let mut seated_outside = WorstTracker::default();
    for (k, (s, &standing)) in samples.iter().zip(&judged).enumerate() {
        // Reported: the hips off the seat. Judged: from the earlier seat-off
        // (over the stretch before the lift-off the margin holds by the
        // force seat-off's definition).
        if !s.seated {
            if min_margin.is_none_or(|(m, _)| s.margin_m < m) {
                min_margin = Some((s.margin_m, s.time_s));
            }
            worst_region = worst_region.max(Some(s.region));
        }
        if standing {
            // (A sample the floor cannot hold is `foot-off-floor`'s.)
            if s.margin_m < options.margin_m && judged_zmp(k).is_some() {
                outside.sample(s.time_s, s.margin_m);
            }
        } else if let Some(margin) = s.seated_margin_m {
            if min_seated.is_none_or(|(m, _)| margin < m) {
                min_seated = Some((margin, s.time_s));
            }
            if margin < options.margin_m {
                seated_outside.sample(s.time_s, margin);
            }
        }
    }
    let at = |t: f64| samples.iter().find(|s| s.time_s == t).expect("the violation's sample exists");
    if let Some((first_s, worst_s, worst)) = outside.worst() {
        let way = if at(first_s).cop_m[0] < 0.0 { "backwards" } else { "forwards" };
        let worst_x = format_mm(at(worst_s).cop_m[0]);
        // A motion that starts with the hips above the seat it claims to
        // sit on: say so, it explains the rest.
        let start = match (&samples[0].hip_seat_m, options.chair_height_m) {
            (Some(gap), Some(_)) if first_s == 0.0 && *gap > options.seat_tolerance_m => {
                format!(" (the first pose holds the hips {:.1} mm above the seat)", gap * 1000.0)
            }
            _ => String::new(),
        };
        let from = if at(first_s).seated { "with the seat unloaded" } else { "with the hips off the seat" };
        violations.push(Violation {
            rule: Rule::CopOutsidePolygon,
            joint: None,
            first_s,
            worst_s,
            worst_value: worst,
            limit: options.margin_m,
            message: format!(
                "{from} from {first_s:.2} s{start} the CoP gets {} (at {worst_s:.2} s, {worst_x} mm from the ankles): NAO would tip {way}",
                describe_margin(worst, options.margin_m, "the support polygon"),
            ),
        });
    }
    if let Some((first_s, worst_s, worst)) = seated_outside.worst() {
        let s = at(worst_s);
        let points = dyns[samples.iter().position(|x| x.time_s == worst_s).unwrap_or(0)]
            .seated
            .map(|d| &seat_points[d.points.0..d.points.1])
            .unwrap_or(&[]);
        let seat_x = points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let way = if s.cop_m[0] < seat_x.min(0.0) + options.margin_m {
            "backwards off the seat"
        } else if s.cop_m[0] > s.support_x_m[1] - options.margin_m {
            "forwards off the seat"
        } else {
            "sideways off the seat"
        };
        violations.push(Violation {
            rule: Rule::SeatedZmpOutside,
            joint: None,
            first_s,
            worst_s,
            worst_value: worst,
            limit: options.margin_m,
            message: format!(
                "while seated, from {first_s:.2} s the CoP gets {} (at {worst_s:.2} s, {} mm from the ankles): NAO would tip {way}",
                describe_margin(worst, options.margin_m, "the support of seat and feet"),
                format_mm(s.cop_m[0]),
            ),
        });
    }
    violations.extend(rolling.violation());

    // Motor torques with the contacts each sample was judged with.
    let mut torque_trackers: Vec<TorqueTracker> = vec![TorqueTracker::default(); m];
    for (k, (&t, &standing)) in times.iter().zip(&judged).enumerate() {
        let row = match (standing, dyns[k].seated) {
            (false, Some(s)) => &seated_torques[s.row * m..(s.row + 1) * m],
            _ => &standing_torques[k * m..(k + 1) * m],
        };
        for ((tracker, motor), &tau) in torque_trackers.iter_mut().zip(&motors.list).zip(row) {
            tracker.sample(t, tau, motor.limit_n_m);
        }
    }
    let mut torques = Vec::with_capacity(m);
    for (tracker, motor) in torque_trackers.iter().zip(&motors.list) {
        let name = &robot.joints[motor.joint].name;
        let (peak, peak_s) = tracker.peak;
        torques.push(TorqueMargin {
            joint: name.clone(),
            coupled: motor.coupled.map(|j| robot.joints[j].name.clone()),
            peak_n_m: peak,
            peak_s,
            limit_n_m: motor.limit_n_m,
            margin_n_m: motor.limit_n_m - peak.abs(),
            ratio: if motor.limit_n_m > 0.0 { peak.abs() / motor.limit_n_m } else { f64::INFINITY },
        });
        if let Some((first_s, worst_s, worst)) = tracker.over {
            let effort = robot.joints[motor.joint].effort_n_m;
            let stiffness = if options.stiffness < 1.0 {
                format!(
                    " (effort {} N m at stiffness {})",
                    crate::number::format_fixed(effort, 2),
                    crate::number::format_g(options.stiffness, 3)
                )
            } else {
                String::new()
            };
            violations.push(Violation {
                rule: Rule::TorqueLimit,
                joint: Some(name.clone()),
                first_s,
                worst_s,
                worst_value: worst,
                limit: motor.limit_n_m,
                message: format!(
                    "`{name}` needs {} N m at {worst_s:.2} s (from {first_s:.2} s), beyond its {} N m{stiffness}",
                    crate::number::format_fixed(worst.abs(), 2),
                    crate::number::format_fixed(motor.limit_n_m, 2),
                ),
            });
        }
    }
    violations.sort_by(|a, b| a.first_s.total_cmp(&b.first_s).then(a.rule.cmp(&b.rule)));

    let seat_off_s = samples.windows(2).find(|w| w[0].seated && !w[1].seated).map(|w| w[1].time_s);
    let seat_on_s = samples.windows(2).find(|w| !w[0].seated && w[1].seated).map(|w| w[1].time_s);
    let last = *samples.last().expect("at least one sample");
    // Where the CoP ends: the final pose held still, its CoP right below the
    // CoM (the last sample's ZMP still has the last key's deceleration).
    let final_cop = [last.com_m[0], last.com_m[1]];
    let final_margin = {
        let b = bodies.last().expect("at least one sample");
        signed_distance(polygons.feet(robot, &b.left_sole, &b.right_sole), final_cop)
    };
    let final_region = Region::of(final_cop[0], final_margin, options.regions_m);
    let upright = last.hip_floor_m >= 0.8 * straight_hip;
    let (verdict, reason) = if let Some(v) = violations.first() {
        (Verdict::Infeasible, v.message.clone())
    } else if last.seated {
        if final_margin >= options.margin_m {
            (Verdict::Halfway, "the CoM ends over the feet with the hips still on the seat".to_string())
        } else {
            (Verdict::Seated, "the motion ends with the hips on the seat".to_string())
        }
    } else if upright && final_region == Region::Middle {
        let off = seat_off_s.map_or(String::new(), |t| format!(", seat-off at {t:.2} s"));
        (Verdict::Stands, format!("upright with the CoP in the Middle region ({} mm){off}", format_mm(final_cop[0])))
    } else if upright {
        (
            Verdict::Halfway,
            format!("upright, but the CoP ends in the {} region ({} mm)", final_region.name(), format_mm(final_cop[0])),
        )
    } else {
        (
            Verdict::Halfway,
            format!(
                "off the seat with the CoM over the feet, hips {:.0} mm high: not upright",
                last.hip_floor_m * 1000.0
            ),
        )
    };
    let extent = |f: &dyn Fn(&CheckSample) -> f64| extent_of(&samples, f);
    let (zmp_difference_m, zmp_difference_s) = samples
        .iter()
        .map(|s| ((s.zmp_m[0] - s.zmp_point_mass_m[0]).abs(), s.time_s))
        .fold((0.0, 0.0), |best, d| if d.0 > best.0 { d } else { best });
    StabilityReport {
        verdict,
        reason,
        chair_height_m: chair,
        chair_inferred: inferred,
        chair_height_tolerance_m: tolerance,
        step_s: step,
        duration_s: duration,
        margin_m: options.margin_m,
        regions_m: options.regions_m,
        zmp_model: options.zmp_model,
        stiffness: options.stiffness,
        seat_off_s,
        seat_off_force_s,
        seat_on_s,
        min_margin_unseated_m: min_margin.map(|m| m.0),
        min_margin_unseated_s: min_margin.map(|m| m.1),
        worst_region_unseated: worst_region,
        min_margin_seated_m: min_seated.map(|m| m.0),
        min_margin_seated_s: min_seated.map(|m| m.1),
        final_region,
        final_cop_x_m: final_cop[0],
        com_x_m: extent(&|s| s.com_m[0]),
        cop_x_m: extent(&|s| s.cop_m[0]),
        zmp_x_m: extent(&|s| s.zmp_m[0]),
        zmp_point_mass_x_m: extent(&|s| s.zmp_point_mass_m[0]),
        zmp_difference_m,
        zmp_difference_s,
        head_floor_m: extent(&|s| s.head_floor_m),
        hip_floor_m: extent(&|s| s.hip_floor_m),
        hip_seat_m: chair.map(|_| extent(&|s| s.hip_seat_m.unwrap_or(0.0))),
        torques,
        chair: placed_chair,
        chair_front_edge_x_m: front_edge_x,
        clearance_m: options.clearance_m,
        min_chair_clearance: near.chair,
        min_chair_clearance_unseated: near.chair_unseated,
        min_floor_clearance: near.floor,
        violations,
        samples,
    }
}

/// Sets the curves' joints of `pose` to their values at `t`, then computes
/// its snapshot.
fn evaluate(
    robot: &Robot,
    curves: &mut [(usize, CurveSampler<'_>)],
    t: f64,
    pose: &mut Pose,
    kin: &mut Kinematics,
    snap: &mut Snapshot,
) {
    for (i, sampler) in curves.iter_mut() {
        pose.set(*i, sampler.sample(t).value);
    }
    snap.compute(robot, pose, kin);
}

/// The single-point-mass ZMP estimate of every sample: `x - z x'' / (z'' +
/// g)` (and the same in y), the CoM's second derivatives by central
/// differences over ALMotion's 20 ms command period, zero at the ends (the
/// robot holding before the first key and after the last).
fn point_mass_zmp(bodies: &[Kin], step: f64) -> Vec<[f64; 2]> {
    let span = ((ALMOTION_PERIOD_S / step).round() as usize).max(1);
    let h2 = (span as f64 * step).powi(2);
    (0..bodies.len())
        .map(|k| {
            let com = bodies[k].com;
            let (ax, ay, az) = if k >= span && k + span < bodies.len() {
                let (p, q) = (bodies[k - span].com, bodies[k + span].com);
                ((p.x - 2.0 * com.x + q.x) / h2, (p.y - 2.0 * com.y + q.y) / h2, (p.z - 2.0 * com.z + q.z) / h2)
            } else {
                (0.0, 0.0, 0.0)
            };
            let denom = (az + GRAVITY_M_S2).max(0.1 * GRAVITY_M_S2);
            [com.x - com.z * ax / denom, com.y - com.z * ay / denom]
        })
        .collect()
}

fn describe_margin(margin: f64, required: f64, support: &str) -> String {
    if margin < 0.0 {
        format!("{:.1} mm outside {support}", -margin * 1000.0)
    } else {
        format!("only {:.1} mm inside {support} ({:.0} mm required)", margin * 1000.0, required * 1000.0)
    }
}
