//! The chair in each sample: where its seat is in the feet's ground frame
//! and whether the hips rest on it ([`seat_states`]), and how close every
//! shell comes to the chair and the floor ([`clearances`]).

use super::body::Kin;
use super::trackers::ClosenessTracker;
use super::{CheckSample, Closest, Rule, Violation};
use crate::chair::Chair;
use crate::clearance::Placed;
use crate::robot::Robot;

/// What [`clearances`] found.
pub(super) struct Clearances {
    pub(super) chair: Option<Closest>,
    pub(super) chair_unseated: Option<Closest>,
    pub(super) floor: Option<Closest>,
    pub(super) violations: Vec<Violation>,
}

/// The shells' distances to the chair and the floor at every sample
/// (`placed` holds every shell of every sample in order): fills in each
/// sample's clearances and returns the closest approaches and the
/// violations of `required_m`.
///
/// Judged against the chair: the soles and the body parts at every sample;
/// the parts NAO sits on (role `seat`) only while the hips are off the seat,
/// once they have risen `required_m` clear of it (a thigh leaving the seat
/// starts at 0 mm), and only when they come back closer than that. Judged
/// against the floor: every shell but the soles.
pub(super) fn clearances(
    robot: &Robot,
    placed: &[Placed],
    samples: &mut [CheckSample],
    chair: Option<&Chair>,
    required_m: f64,
) -> Clearances {
    use crate::robot::ShellRole;
    let n = robot.shells.len();
    let mut lifted = vec![false; n];
    let mut out = Clearances { chair: None, chair_unseated: None, floor: None, violations: Vec::new() };
    let mut chair_rule = ClosenessTracker::default();
    let mut floor_rule = ClosenessTracker::default();
    if n == 0 {
        return out;
    }
    // Whether the hips rest on the seat at or after each sample: the parts
    // NAO sits on coming down onto the seat to sit there (a seat-on) are the
    // motion's aim, not a contact.
    let mut sits_later = vec![false; samples.len()];
    let mut later = false;
    for (k, s) in samples.iter().enumerate().rev() {
        later |= s.seated;
        sits_later[k] = later;
    }
    // The chair's parts, rebuilt only when its front edge moves.
    let mut parts_at: Option<(f64, Vec<crate::chair::ChairPart>)> = None;
    for ((s, shells), sits_later) in samples.iter_mut().zip(placed.chunks_exact(n)).zip(sits_later) {
        if s.seated {
            lifted.fill(false);
        }
        let parts = match chair.zip(s.chair_front_x_m) {
            Some((c, x)) => {
                if parts_at.as_ref().is_none_or(|(front, _)| front.to_bits() != x.to_bits()) {
                    parts_at = Some((x, c.parts(x)));
                }
                parts_at.as_ref().map(|(_, parts)| parts.as_slice())
            }
            None => None,
        };
        let mut nearest_chair: Option<(f64, usize, &'static str)> = None;
        let mut nearest_floor: Option<(f64, usize)> = None;
        for (j, (shell, p)) in robot.shells.iter().zip(shells).enumerate() {
            if shell.role != ShellRole::Sole {
                let d = p.above_floor();
                if nearest_floor.is_none_or(|(b, _)| d < b) {
                    nearest_floor = Some((d, j));
                }
            }
            let Some(parts) = parts else { continue };
            if shell.role == ShellRole::Seat && sits_later {
                continue;
            }
            // A thigh still leaving the seat is judged once it is clear.
            let leaving = shell.role == ShellRole::Seat && !lifted[j];
            let (center, radius) = p.bounding_sphere();
            let mut own: Option<(f64, &'static str)> = None;
            for part in parts {
                // The bounding sphere's distance is a lower bound: skip the
                // exact distance when it cannot be the nearest.
                let bound =
                    crate::clearance::point_to_box(&center, &part.center_m.into(), &part.half_m.into()) - radius;
                let beaten = own.is_some_and(|(b, _)| bound >= b)
                    || (!leaving && nearest_chair.is_some_and(|(b, _, _)| bound >= b));
                if beaten {
                    continue;
                }
                // The same with the tighter bound of the shape's bounding box.
                let bound = p.distance_bound(part);
                if own.is_some_and(|(b, _)| bound >= b)
                    || (!leaving && nearest_chair.is_some_and(|(b, _, _)| bound >= b))
                {
                    continue;
                }
                let d = p.distance_to(part);
                if own.is_none_or(|(b, _)| d < b) {
                    own = Some((d, part.name));
                }
            }
            let Some((d, part)) = own else { continue };
            if shell.role == ShellRole::Seat {
                // A thigh that has left the seat counts once it comes back
                // closer than the clearance; on its way up it does not.
                if leaving {
                    lifted[j] = d >= required_m;
                    continue;
                }
                if d >= required_m {
                    continue;
                }
            }
            if nearest_chair.is_none_or(|(b, _, _)| d < b) {
                nearest_chair = Some((d, j, part));
            }
        }
        let closest = |d: f64, j: usize, part: &'static str| Closest {
            distance_m: d,
            shell: robot.shells[j].name.clone(),
            part,
            time_s: s.time_s,
        };
        if let Some((d, j)) = nearest_floor {
            s.floor_clearance_m = d;
            if out.floor.as_ref().is_none_or(|c| d < c.distance_m) {
                out.floor = Some(closest(d, j, "floor"));
            }
            floor_rule.sample(d, required_m, j, "floor", s.time_s);
        }
        if let Some((d, j, part)) = nearest_chair {
            s.chair_clearance_m = Some(d);
            if out.chair.as_ref().is_none_or(|c| d < c.distance_m) {
                out.chair = Some(closest(d, j, part));
            }
            if !s.seated && out.chair_unseated.as_ref().is_none_or(|c| d < c.distance_m) {
                out.chair_unseated = Some(closest(d, j, part));
            }
            chair_rule.sample(d, required_m, j, part, s.time_s);
        }
    }
    out.violations.extend(chair_rule.violation(robot, Rule::ChairClearance, required_m));
    out.violations.extend(floor_rule.violation(robot, Rule::FloorClearance, required_m));
    out
}

/// How much the parts NAO sits on may rise from one sample to the next
/// while the hips still slide on the seat, m.
pub(super) const SLIDE_GAP_M: f64 = 2e-5;

/// Where the chair is in one sample's ground frame and how NAO rests on it.
#[derive(Debug, Clone, Copy)]
pub(super) struct SeatState {
    /// The seat's front edge, m (`None` without a chair).
    pub(super) front_x: Option<f64>,
    /// How far the parts NAO sits on are above the seat, m.
    pub(super) gap: Option<f64>,
    /// Whether the hips rest on the seat (gap within the tolerance).
    pub(super) seated: bool,
    /// Whether the hips hold still in the world (they slide along the seat
    /// and the feet slide under it); otherwise the feet do.
    pub(super) hips_still: bool,
}

/// The seat state of every sample.
///
/// The ground frame is the feet's, and either the feet or the hips may
/// slide while NAO sits, so the chair's place in that frame follows the
/// motion. While the hips rest on the seat, a motion that moves them
/// against the feet along the seat (horizontally, within a slope of 1 in 4)
/// slides the feet (feet pulled back under the seat: the seat carries the
/// hips); one that raises or lowers them against the feet does so with the
/// feet planted (the ankles turning the body forward lifts the hips off the
/// seat). Whichever would drive the parts NAO sits on into the seat gives
/// way to the other. The chair itself is placed where the hips first rest
/// (`front_edge`, world = the first sample's frame). Without seat shells
/// the hips' height above `seat_hip_z` is the gap.
pub(super) fn seat_states(
    robot: &Robot,
    bodies: &[Kin],
    placed: &[Placed],
    chair: Option<(Chair, f64)>,
    seat_hip_z: Option<f64>,
    tolerance: f64,
) -> Vec<SeatState> {
    let n = robot.shells.len();
    let mut out = Vec::with_capacity(bodies.len());
    let Some(((chair, front_world), seat_hip_z)) = chair.zip(seat_hip_z) else {
        out.resize(bodies.len(), SeatState { front_x: None, gap: None, seated: false, hips_still: false });
        return out;
    };
    // The gap of sample k with the ground frame `offset` ahead in the world.
    let gap_at = |k: usize, offset: f64| {
        let seat = chair.seat(front_world - offset);
        crate::clearance::seat_gap(robot, &placed[k * n..(k + 1) * n], &seat).unwrap_or(bodies[k].hip.z - seat_hip_z)
    };
    let mut offset = 0.0;
    let mut seated = false;
    let mut previous_gap = f64::INFINITY;
    for (k, b) in bodies.iter().enumerate() {
        let feet_still = offset;
        let hips_still = match k {
            0 => offset,
            _ => bodies[k - 1].hip.x + offset - b.hip.x,
        };
        // Held by the seat, the hips slide along it: their height against
        // the feet stays (within a slope of 1 in 4) and so does the gap.
        let held = seated && k > 0 && {
            let (dx, dz) = (b.hip.x - bodies[k - 1].hip.x, b.hip.z - bodies[k - 1].hip.z);
            dz.abs() <= 0.25 * dx.abs() && gap_at(k, hips_still) <= previous_gap + SLIDE_GAP_M
        };
        let (first, second) = if held { (hips_still, feet_still) } else { (feet_still, hips_still) };
        let mut gap = gap_at(k, first);
        offset = first;
        let mut hips_hold = held;
        if gap < -tolerance && first != second {
            let other = gap_at(k, second);
            if other > gap {
                gap = other;
                offset = second;
                hips_hold = !held;
            }
        }
        seated = gap <= tolerance;
        previous_gap = gap;
        let hips_still = seated && hips_hold;
        out.push(SeatState { front_x: Some(front_world - offset), gap: Some(gap), seated, hips_still });
    }
    out
}
