//! The contacts the check assumes (docs/algorithm.md, "The check"): where
//! the floor and the seat push on NAO, and how the wrench its motion needs
//! is shared between them.
//!
//! * **Standing** (the hips off the seat, or the seat unloaded): the floor
//!   carries everything, its centre of pressure at the ZMP. The feet share
//!   it by the lever rule: each foot takes the fraction given by where the
//!   ZMP projects on the segment between the two points below the ankles
//!   (half each when it lies midway), and both feet's CoPs sit at the same
//!   offset from their ankle points, so that together they press at the ZMP.
//! * **Seated**: the seat (one contact per thigh, [`seat_contact`]) and the
//!   feet share it. The split is statically indeterminate; the check takes
//!   *the seat carries what it can*: the feet carry the least normal force
//!   that, pressing below the ankles, moves the centre of the normal forces
//!   from the seat's contact nearest to it to where it must be (the lever
//!   rule between the seat and the ankles). The seat's friction carries
//!   the seat's share of the horizontal force, up to `μ N_seat`; that force
//!   acts at seat height, so the centre of the normal forces is the floor
//!   ZMP moved by `h_seat f_seat / F_z` along it.

use nalgebra::Vector3;

use super::polygon::{convex_hull, signed_distance};
use crate::robot::Robot;
use crate::robot::dynamics::{Snapshot, Wrench};
use crate::robot::kinematics::Frame;

/// The two feet in one sample: their links and sole frames (ground frame).
#[derive(Debug, Clone, Copy)]
pub(super) struct Feet {
    pub link: [usize; 2],
    pub sole: [Frame; 2],
}

impl Feet {
    pub fn new(robot: &Robot, left: Frame, right: Frame) -> Feet {
        Feet { link: [robot.frames[robot.left_sole].link, robot.frames[robot.right_sole].link], sole: [left, right] }
    }

    fn ankle_xy(&self, side: usize) -> [f64; 2] {
        [self.sole[side].p.x, self.sole[side].p.y]
    }
}

/// Where the seat touches NAO in one sample.
#[derive(Debug, Clone, Default)]
pub(super) struct SeatContact {
    /// The seat surface's height, m.
    pub height_m: f64,
    /// Each contact: the link it is on and its (x, y) on the seat plane,
    /// ground frame, m.
    pub points: Vec<(usize, [f64; 2])>,
}

/// The seat contact of a seated pose (`out` is refilled): where NAO's
/// seat parts touch the seat plane at `height_m`. NAO V5 sits on its
/// thighs' rear ends, right below the hip pitch axes (where the
/// simulation's buttock spheres, centred on those axes, touch the seat):
/// one contact per thigh at the hip axis's (x, y).
pub(super) fn seat_contact(robot: &Robot, at: &Snapshot, height_m: f64, out: &mut SeatContact) {
    out.height_m = height_m;
    out.points.clear();
    for hip in [robot.chain.l_hip, robot.chain.r_hip] {
        let thigh = robot.joints[hip].child;
        let axis = at.frames()[thigh].p;
        out.points.push((thigh, [axis.x, axis.y]));
    }
}

/// What the floor (and seat) carry in one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Load {
    /// The centre of all normal contact forces (feet and seat), projected on
    /// the floor, m: the ZMP when the floor carries everything.
    pub cop_m: [f64; 2],
    /// The seat's share of the normal force, 0..1.
    pub seat_share: f64,
    /// Each foot's share of the normal force and its CoP (x, y), m.
    pub foot_share: [f64; 2],
    pub foot_cop_m: [[f64; 2]; 2],
}

/// Splits the wrench `w` acting through `point` (x, y at `height_m`;
/// `w`'s moment about `point` is vertical) between two supports at `a`
/// and `b` (x, y) on links `links` by the lever rule, pushing their contact
/// wrenches onto `out`. Returns `a`'s share and the two CoPs.
fn lever(
    w: &Wrench,
    point: [f64; 2],
    height_m: f64,
    (a, b): ([f64; 2], [f64; 2]),
    links: [usize; 2],
    out: &mut Vec<(usize, Wrench)>,
) -> (f64, [[f64; 2]; 2]) {
    let (share, cops) = lever_geometry(point, a, b);
    // The vertical moment neither force gives is a free couple, shared alike.
    let p = Vector3::new(point[0], point[1], height_m);
    let free = w.moment_n_m - p.cross(&w.force_n);
    for (k, s) in [share, 1.0 - share].into_iter().enumerate() {
        let at = Vector3::new(cops[k][0], cops[k][1], height_m);
        out.push((links[k], Wrench::at(&at, &(s * w.force_n), &(s * free))));
    }
    (share, cops)
}

/// Where `point` divides the supports `a` and `b` (x, y): `a`'s share by
/// the lever rule (its projection on the segment, clamped), and the two
/// supports' CoPs, both moved by the same offset so that together they
/// press at `point`.
fn lever_geometry(point: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, [[f64; 2]; 2]) {
    let (ex, ey) = (a[0] - b[0], a[1] - b[1]);
    let len2 = ex * ex + ey * ey;
    let share =
        if len2 > 1e-12 { (((point[0] - b[0]) * ex + (point[1] - b[1]) * ey) / len2).clamp(0.0, 1.0) } else { 0.5 };
    let (dx, dy) = (point[0] - (b[0] + share * ex), point[1] - (b[1] + share * ey));
    (share, [[a[0] + dx, a[1] + dy], [b[0] + dx, b[1] + dy]])
}

/// The feet's shares and CoPs when the floor carries everything with its
/// CoP at `cop`.
pub(super) fn feet_cops(feet: &Feet, cop: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
    let (share, cops) = lever_geometry(cop, feet.ankle_xy(0), feet.ankle_xy(1));
    ([share, 1.0 - share], cops)
}

/// The floor carries everything: the feet's contact wrenches (onto `out`)
/// and the load, or `None` if the body needs no upward force.
pub(super) fn standing(needed: &Wrench, feet: &Feet, out: &mut Vec<(usize, Wrench)>) -> Option<Load> {
    out.clear();
    let zmp = needed.zero_moment_point(0.0)?;
    let (share, cops) = lever(needed, zmp, 0.0, (feet.ankle_xy(0), feet.ankle_xy(1)), feet.link, out);
    Some(Load { cop_m: zmp, seat_share: 0.0, foot_share: [share, 1.0 - share], foot_cop_m: cops })
}

/// The seat and the feet share the load (module documentation): the
/// contact wrenches (onto `out`) and the load, or `None` if the body needs
/// no upward force. `friction` is the seat's coefficient.
pub(super) fn seated(
    needed: &Wrench,
    feet: &Feet,
    seat: &SeatContact,
    friction: f64,
    out: &mut Vec<(usize, Wrench)>,
) -> Option<Load> {
    out.clear();
    let zmp = needed.zero_moment_point(0.0)?;
    let f = needed.force_n;
    let h = seat.height_m;
    // The horizontal force the seat's friction can take per unit of its
    // normal force.
    let horizontal = f.x.hypot(f.y);
    let cap = if horizontal > friction * f.z { friction * f.z / horizontal } else { 1.0 };
    let (fx, fy) = (f.x * cap, f.y * cap);
    let (l, r) = (feet.ankle_xy(0), feet.ankle_xy(1));
    let ankles = [0.5 * (l[0] + r[0]), 0.5 * (l[1] + r[1])];
    let seat_point = nearest_seat_point(seat, zmp);
    // Lever rule with the seat's friction moment: c = zmp + h s (fx, fy) / f_z
    // and c = s S + (1 - s) A along S-A.
    let (ux, uy) = (ankles[0] - seat_point[0], ankles[1] - seat_point[1]);
    let len2 = ux * ux + uy * uy;
    let denominator = len2 + h * (fx * ux + fy * uy) / f.z;
    let share = if len2 > 1e-12 && denominator > 1e-12 {
        (((ankles[0] - zmp[0]) * ux + (ankles[1] - zmp[1]) * uy) / denominator).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let cop = [zmp[0] + h * share * fx / f.z, zmp[1] + h * share * fy / f.z];
    let base = [share * seat_point[0] + (1.0 - share) * ankles[0], share * seat_point[1] + (1.0 - share) * ankles[1]];
    let (dx, dy) = (cop[0] - base[0], cop[1] - base[1]);
    let seat_cop = [seat_point[0] + dx, seat_point[1] + dy];
    let feet_cop = [ankles[0] + dx, ankles[1] + dy];
    let seat_force = Vector3::new(share * fx, share * fy, share * f.z);
    let feet_force = f - seat_force;
    let seat_at = Vector3::new(seat_cop[0], seat_cop[1], h);
    let feet_at = Vector3::new(feet_cop[0], feet_cop[1], 0.0);
    let free = needed.moment_n_m - seat_at.cross(&seat_force) - feet_at.cross(&feet_force);
    let seat_wrench = Wrench::at(&seat_at, &seat_force, &(share * free));
    let feet_wrench = Wrench::at(&feet_at, &feet_force, &((1.0 - share) * free));
    let (left, cops) = lever(&feet_wrench, feet_cop, 0.0, (l, r), feet.link, out);
    match seat.points.as_slice() {
        [] => {}
        [(link, _)] => out.push((*link, seat_wrench)),
        [(la, a), .., (lb, b)] => {
            lever(&seat_wrench, seat_cop, h, (*a, *b), [*la, *lb], out);
        }
    }
    let feet_share = 1.0 - share;
    Some(Load {
        cop_m: cop,
        seat_share: share,
        foot_share: [left * feet_share, (1.0 - left) * feet_share],
        foot_cop_m: cops,
    })
}

/// The point of the seat contact's hull nearest to `p` (`p` itself
/// inside it).
fn nearest_seat_point(seat: &SeatContact, p: [f64; 2]) -> [f64; 2] {
    let points: Vec<[f64; 2]> = seat.points.iter().map(|(_, q)| *q).collect();
    match points.as_slice() {
        [] => p,
        [q] => *q,
        [a, b] => nearest_on_segment(*a, *b, p),
        _ => {
            let hull = convex_hull(points.clone());
            if signed_distance(&hull, p) >= 0.0 {
                return p;
            }
            (0..hull.len())
                .map(|i| nearest_on_segment(hull[i], hull[(i + 1) % hull.len()], p))
                .min_by(|q, r| dist2(*q, p).total_cmp(&dist2(*r, p)))
                .unwrap_or(p)
        }
    }
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

fn nearest_on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> [f64; 2] {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ex * ex + ey * ey;
    let u = if len2 > 0.0 { (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / len2).clamp(0.0, 1.0) } else { 0.0 };
    [a[0] + u * ex, a[1] + u * ey]
}

/// The edges of a sole, for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Edge {
    Toe,
    Heel,
    Inner,
    Outer,
}

impl Edge {
    pub fn name(self) -> &'static str {
        match self {
            Edge::Toe => "toe",
            Edge::Heel => "heel",
            Edge::Inner => "inner",
            Edge::Outer => "outer",
        }
    }
}

/// How far `cop` (x, y, ground frame) is inside the sole of foot `side`
/// (0 left, 1 right) and the nearest edge: negative outside.
pub(super) fn sole_edge_distance(robot: &Robot, feet: &Feet, side: usize, cop: [f64; 2]) -> (f64, Edge) {
    let frame = &feet.sole[side];
    let d = Vector3::new(cop[0] - frame.p.x, cop[1] - frame.p.y, -frame.p.z);
    let local = frame.r.transpose() * d;
    let s = robot.sole;
    // The outer edge is to the left of the left foot and to the right of the
    // right one.
    let lateral = if side == 0 { local.y } else { -local.y };
    [
        (s.front_m - local.x, Edge::Toe),
        (s.back_m + local.x, Edge::Heel),
        (s.outer_m - lateral, Edge::Outer),
        (s.inner_m + lateral, Edge::Inner),
    ]
    .into_iter()
    .min_by(|a, b| a.0.total_cmp(&b.0))
    .expect("four edges")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::Pose;
    use crate::robot::dynamics::GRAVITY_M_S2;

    fn setup(pose: &Pose) -> (Robot, Snapshot, Feet) {
        let robot = Robot::nao_v5();
        let snap = Snapshot::of(&robot, pose);
        let sole = |i: usize| {
            let f = &robot.frames[i];
            let l = snap.frames()[f.link];
            Frame { r: l.r, p: l.point(&f.origin_m) }
        };
        let feet = Feet::new(&robot, sole(robot.left_sole), sole(robot.right_sole));
        (robot, snap, feet)
    }

    fn balances(contacts: &[(usize, Wrench)], needed: &Wrench) {
        let sum = contacts.iter().fold(Wrench::ZERO, |s, (_, w)| s + *w);
        let d = sum - *needed;
        assert!(d.force_n.norm() < 1e-9 && d.moment_n_m.norm() < 1e-9, "the contacts leave {d:?}");
    }

    #[test]
    fn standing_feet_share_by_the_lever_rule() {
        let (robot, snap, feet) = setup(&Pose::zeros(&Robot::nao_v5()));
        let weight = 50.0;
        let at =
            |x: f64, y: f64| Wrench::at(&Vector3::new(x, y, 0.0), &Vector3::new(1.0, 0.0, weight), &Vector3::zeros());
        let mut out = Vec::new();
        let midway = standing(&at(0.02, 0.0), &feet, &mut out).unwrap();
        assert!((midway.foot_share[0] - 0.5).abs() < 1e-9 && (midway.cop_m[0] - 0.02).abs() < 1e-12);
        balances(&out, &at(0.02, 0.0));
        // Over the left ankle: the left foot carries it all.
        let left_y = feet.sole[0].p.y;
        let over_left = standing(&at(0.0, left_y), &feet, &mut out).unwrap();
        assert!((over_left.foot_share[0] - 1.0).abs() < 1e-9, "{over_left:?}");
        assert!(out[1].1.force_n.norm() < 1e-12);
        // A CoP 3 mm from the heel edge.
        let (d, edge) = sole_edge_distance(&robot, &feet, 0, [-robot.sole.back_m + 0.003, left_y]);
        assert!((d - 0.003).abs() < 1e-9 && edge == Edge::Heel, "{d} {edge:?}");
        let _ = snap;
    }

    #[test]
    fn seated_the_seat_carries_what_it_can() {
        let (_, snap, feet) = setup(&Pose::zeros(&Robot::nao_v5()));
        let robot = Robot::nao_v5();
        let mut seat = SeatContact::default();
        // A seat contact 8 cm behind the ankles at 12 cm height.
        seat_contact(&robot, &snap, 0.12, &mut seat);
        for p in &mut seat.points {
            p.1[0] = -0.08;
        }
        let weight = 50.0;
        let needed = |x: f64, fx: f64| {
            Wrench::at(&Vector3::new(x, 0.0, 0.0), &Vector3::new(fx, 0.0, weight), &Vector3::new(0.0, 0.0, 0.0))
        };
        let mut out = Vec::new();
        // Right above the seat contact: the feet carry nothing.
        let on_seat = seated(&needed(-0.08, 0.0), &feet, &seat, 0.5, &mut out).unwrap();
        assert!((on_seat.seat_share - 1.0).abs() < 1e-12, "{on_seat:?}");
        balances(&out, &needed(-0.08, 0.0));
        // A quarter of the way to the ankles: the feet take a quarter.
        let quarter = seated(&needed(-0.06, 0.0), &feet, &seat, 0.5, &mut out).unwrap();
        assert!((quarter.seat_share - 0.75).abs() < 1e-9, "{quarter:?}");
        balances(&out, &needed(-0.06, 0.0));
        // A forward push the seat's friction takes in part moves the centre
        // of the normal forces forward by h f_seat / F_z.
        let pushed = seated(&needed(-0.06, 5.0), &feet, &seat, 0.5, &mut out).unwrap();
        balances(&out, &needed(-0.06, 5.0));
        let seat_fx =
            out.iter().filter(|(l, _)| seat.points.iter().any(|p| p.0 == *l)).map(|(_, w)| w.force_n.x).sum::<f64>();
        assert!((pushed.cop_m[0] - (-0.06 + 0.12 * seat_fx / weight)).abs() < 1e-12, "{pushed:?}");
        assert!((seat_fx - pushed.seat_share * 5.0).abs() < 1e-9);
        // A shove beyond friction: the seat's share is capped at μ N.
        let shove = seated(&needed(-0.07, 40.0), &feet, &seat, 0.5, &mut out).unwrap();
        let seat_fx =
            out.iter().filter(|(l, _)| seat.points.iter().any(|p| p.0 == *l)).map(|(_, w)| w.force_n.x).sum::<f64>();
        assert!((seat_fx - 0.5 * shove.seat_share * weight).abs() < 1e-9, "{seat_fx} {shove:?}");
        balances(&out, &needed(-0.07, 40.0));
        let _ = GRAVITY_M_S2;
    }
}
