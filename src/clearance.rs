//! Clearance: how far the robot's shells stay from the chair and the floor.
//!
//! The robot description's shells ([`crate::robot::Shell`]: spheres,
//! capsules and boxes fixed to links) are placed in the ground frame by
//! forward kinematics and measured against the placed chair's parts
//! ([`crate::chair::ChairPart`], axis-aligned boxes) and the floor (the plane
//! z = 0). Distances are exact for these shapes:
//!
//! * sphere to box: the distance from the centre to the box, less the radius;
//! * capsule to box: the distance from the capsule's segment to the box, less
//!   the radius. The squared distance from a point moving along the segment
//!   to a box is piecewise quadratic, with breaks where the point crosses one
//!   of the box's six face planes; each piece is minimised in closed form;
//! * box to box: the smallest distance between the edges of either box and
//!   the other box (for two convex polyhedra apart, the closest points are on
//!   an edge of one of them), or a per-axis gap when both are aligned.
//!
//! A negative value means overlap (down to minus the radius for round
//! shapes; boxes that overlap read 0).

use nalgebra::{Matrix3, Vector3};

use crate::chair::{Chair, ChairPart};
use crate::robot::kinematics::Frame;
use crate::robot::kinematics::Kinematics;
use crate::robot::{Robot, Shape, ShellRole};

/// A shell's shape placed in the ground frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Placed {
    Sphere {
        center: Vector3<f64>,
        radius: f64,
    },
    Capsule {
        a: Vector3<f64>,
        b: Vector3<f64>,
        radius: f64,
    },
    /// An oriented box: centre, axes (columns) and half extents.
    Cuboid {
        center: Vector3<f64>,
        axes: Matrix3<f64>,
        half: Vector3<f64>,
    },
}

/// `shape` (link frame) placed with the link's frame `link`.
pub fn place(shape: &Shape, link: &Frame) -> Placed {
    match *shape {
        Shape::Sphere { center_m, radius_m } => Placed::Sphere { center: link.point(&center_m), radius: radius_m },
        Shape::Capsule { a_m, b_m, radius_m } => {
            Placed::Capsule { a: link.point(&a_m), b: link.point(&b_m), radius: radius_m }
        }
        Shape::Cuboid { center_m, half_m } => {
            Placed::Cuboid { center: link.point(&center_m), axes: link.r, half: half_m }
        }
    }
}

/// Every shell of `robot` placed in the ground frame of the pose `kin`
/// holds, in the description's order.
pub fn placed_shells<'a>(robot: &'a Robot, kin: &'a Kinematics) -> impl Iterator<Item = Placed> + 'a {
    robot.shells.iter().map(|shell| place(&shell.shape, &kin.link_in_ground(shell.link)))
}

/// How far the parts NAO sits on (the shells of role `seat`, given placed
/// in the order of [`Robot::shells`]) are from the seat, m: their smallest
/// distance to it (negative: into it). `None` for a robot without seat shells.
pub fn seat_gap(robot: &Robot, shells: &[Placed], seat: &ChairPart) -> Option<f64> {
    robot
        .shells
        .iter()
        .zip(shells)
        .filter(|(s, _)| s.role == ShellRole::Seat)
        .map(|(_, p)| p.distance_to(seat))
        .reduce(f64::min)
}

/// The seat gap ([`seat_gap`]) of `pose` on `chair`, its front edge
/// `chair.hip_behind_edge_m` in front of the hip axes: how far the parts NAO
/// sits on are above the seat, m. `None` for a robot without seat shells.
pub fn pose_seat_gap(robot: &Robot, pose: &crate::pose::Pose, chair: &Chair) -> Option<f64> {
    let mut kin = Kinematics::new(robot);
    kin.update(robot, pose);
    let shells: Vec<Placed> = placed_shells(robot, &kin).collect();
    let front = kin.hip(robot).x + chair.hip_behind_edge_m;
    seat_gap(robot, &shells, &chair.seat(front))
}

/// The smallest distance from the shells NAO does not sit on (soles and
/// body parts) of `pose` to `chair` with its front edge at `front_x_m` in
/// the pose's ground frame: `(distance m, shell, part)`; `None` without such
/// shells.
pub fn pose_chair_clearance(
    robot: &Robot,
    pose: &crate::pose::Pose,
    chair: &Chair,
    front_x_m: f64,
) -> Option<(f64, usize, &'static str)> {
    let mut kin = Kinematics::new(robot);
    kin.update(robot, pose);
    let parts = chair.parts(front_x_m);
    let mut best: Option<(f64, usize, &'static str)> = None;
    for (j, (shell, p)) in robot.shells.iter().zip(placed_shells(robot, &kin)).enumerate() {
        if shell.role == ShellRole::Seat {
            continue;
        }
        for part in &parts {
            let d = p.distance_to(part);
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, j, part.name));
            }
        }
    }
    best
}

/// The seat height at which the seat shells of `shells` rest on `chair`'s
/// seat with its front edge at `front_x_m` (touching it, not into it), m;
/// `None` for a robot without seat shells or a pose that rests on no seat
/// lower than 2 m.
pub fn resting_seat_height_m(robot: &Robot, shells: &[Placed], chair: &Chair, front_x_m: f64) -> Option<f64> {
    // A block solid to the floor has the seat's top face and nothing below
    // it the shells could pass under.
    let block = Chair { style: crate::chair::ChairStyle::Box, ..*chair };
    let gap = |h: f64| seat_gap(robot, shells, &block.with_height(h).seat(front_x_m));
    let (mut lo, mut hi) = (0.001, 2.0);
    if gap(lo)? <= 0.0 || gap(hi)? > 0.0 {
        return None;
    }
    // The gap falls as the seat rises.
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if gap(mid)? > 0.0 { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

impl Placed {
    /// A sphere that holds the shape: centre and radius.
    pub fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        match *self {
            Placed::Sphere { center, radius } => (center, radius),
            Placed::Capsule { a, b, radius } => (0.5 * (a + b), 0.5 * (b - a).norm() + radius),
            Placed::Cuboid { center, half, .. } => (center, half.norm()),
        }
    }

    /// Height of the lowest point above the floor, m.
    pub fn above_floor(&self) -> f64 {
        match *self {
            Placed::Sphere { center, radius } => center.z - radius,
            Placed::Capsule { a, b, radius } => a.z.min(b.z) - radius,
            Placed::Cuboid { center, axes, half } => {
                center.z - (axes.m31.abs() * half.x + axes.m32.abs() * half.y + axes.m33.abs() * half.z)
            }
        }
    }

    /// Distance to an axis-aligned box, m (negative or 0 when they overlap).
    pub fn distance_to(&self, part: &ChairPart) -> f64 {
        let c = Vector3::from(part.center_m);
        let h = Vector3::from(part.half_m);
        match *self {
            Placed::Sphere { center, radius } => point_to_box(&center, &c, &h) - radius,
            Placed::Capsule { a, b, radius } => segment_to_box(&a, &b, &c, &h) - radius,
            Placed::Cuboid { center, axes, half } => box_to_box(&center, &axes, &half, &c, &h),
        }
    }
}

/// Distance from a point to an axis-aligned box (centre `c`, half extents
/// `h`), 0 inside.
pub fn point_to_box(p: &Vector3<f64>, c: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let d = (p - c).abs() - h;
    d.map(|v| v.max(0.0)).norm()
}

/// Distance from the segment `a`-`b` to an axis-aligned box, 0 if they meet.
pub fn segment_to_box(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let dir = b - a;
    // Breaks: where the moving point crosses a face plane.
    let mut breaks = [0.0f64; 8];
    let mut n = 0;
    breaks[n] = 0.0;
    n += 1;
    for i in 0..3 {
        if dir[i] != 0.0 {
            for plane in [c[i] - h[i], c[i] + h[i]] {
                let t = (plane - a[i]) / dir[i];
                if t > 0.0 && t < 1.0 {
                    breaks[n] = t;
                    n += 1;
                }
            }
        }
    }
    breaks[n] = 1.0;
    n += 1;
    let breaks = &mut breaks[..n];
    breaks.sort_by(f64::total_cmp);
    let mut best = f64::INFINITY;
    for w in breaks.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let mid = 0.5 * (t0 + t1);
        // On this piece each axis is below, inside or above the box: the
        // excess is alpha + beta t (or 0), and the squared distance a
        // quadratic whose minimum is in closed form.
        let (mut sab, mut sbb) = (0.0, 0.0);
        let mut terms = [(0.0f64, 0.0f64); 3];
        for i in 0..3 {
            let p = a[i] + dir[i] * mid;
            let (lo, hi) = (c[i] - h[i], c[i] + h[i]);
            terms[i] = if p < lo {
                (lo - a[i], -dir[i])
            } else if p > hi {
                (a[i] - hi, dir[i])
            } else {
                (0.0, 0.0)
            };
            sab += terms[i].0 * terms[i].1;
            sbb += terms[i].1 * terms[i].1;
        }
        let t = if sbb > 0.0 { (-sab / sbb).clamp(t0, t1) } else { mid };
        let f: f64 = terms.iter().map(|(al, be)| (al + be * t).max(0.0).powi(2)).sum();
        best = best.min(f);
        if best == 0.0 {
            break;
        }
    }
    best.sqrt()
}

/// Distance between an oriented box and an axis-aligned one, 0 if they
/// meet.
fn box_to_box(
    center: &Vector3<f64>,
    axes: &Matrix3<f64>,
    half: &Vector3<f64>,
    c: &Vector3<f64>,
    h: &Vector3<f64>,
) -> f64 {
    let aligned = (axes - Matrix3::identity()).amax() < 1e-9;
    if aligned {
        let gap = ((center - c).abs() - half - h).map(|v| v.max(0.0));
        return gap.norm();
    }
    let mut best = f64::INFINITY;
    // Edges of the oriented box against the aligned one ...
    for (p, q) in box_edges(center, axes, half) {
        // An edge whose bounding box is already farther than the best
        // cannot be nearer (the smallest of the edges' distances does not
        // depend on the order they are measured in).
        if segment_box_bound(&p, &q, c, h) >= best {
            continue;
        }
        best = best.min(segment_to_box(&p, &q, c, h));
        if best == 0.0 {
            return 0.0;
        }
    }
    // ... and the aligned box's edges, in the oriented box's frame.
    let rt = axes.transpose();
    let origin = Vector3::zeros();
    for (p, q) in box_edges(c, &Matrix3::identity(), h) {
        let (p, q) = (rt * (p - center), rt * (q - center));
        if segment_box_bound(&p, &q, &origin, half) >= best {
            continue;
        }
        best = best.min(segment_to_box(&p, &q, &origin, half));
        if best == 0.0 {
            return 0.0;
        }
    }
    best
}

/// Rounding slack of the lower bounds below, m: far above the few ulps by
/// which a bound and the exact distance it bounds can round apart (both
/// are sums of a few products of numbers below a metre), far below any
/// distance the check reports.
const BOUND_SLACK_M: f64 = 1e-9;

/// A lower bound of [`segment_to_box`] (less [`BOUND_SLACK_M`]): the gap
/// between the segment's axis-aligned bounding box and the box.
pub fn segment_box_bound(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let gap = |i: usize| {
        let (lo, hi) = (a[i].min(b[i]), a[i].max(b[i]));
        (c[i] - h[i] - hi).max(lo - (c[i] + h[i])).max(0.0)
    };
    let (x, y, z) = (gap(0), gap(1), gap(2));
    (x * x + y * y + z * z).sqrt() - BOUND_SLACK_M
}

impl Placed {
    /// A lower bound of [`Placed::distance_to`] for every part (less
    /// [`BOUND_SLACK_M`]), cheaper than the distance: the gap between the
    /// shape's axis-aligned bounding box and the part, less the radius of a
    /// round shape.
    pub fn distance_bound(&self, part: &ChairPart) -> f64 {
        let (c, h) = (Vector3::from(part.center_m), Vector3::from(part.half_m));
        match *self {
            Placed::Sphere { center, radius } => segment_box_bound(&center, &center, &c, &h) - radius,
            Placed::Capsule { a, b, radius } => segment_box_bound(&a, &b, &c, &h) - radius,
            Placed::Cuboid { center, axes, half } => {
                // The oriented box's extent along each world axis.
                let reach = axes.abs() * half;
                segment_box_bound(&(center - reach), &(center + reach), &c, &h)
            }
        }
    }
}

/// The 12 edges of a box.
fn box_edges(center: &Vector3<f64>, axes: &Matrix3<f64>, half: &Vector3<f64>) -> [(Vector3<f64>, Vector3<f64>); 12] {
    let corner = |sx: f64, sy: f64, sz: f64| {
        center + axes.column(0) * (sx * half.x) + axes.column(1) * (sy * half.y) + axes.column(2) * (sz * half.z)
    };
    let mut edges = [(Vector3::zeros(), Vector3::zeros()); 12];
    let mut k = 0;
    for s1 in [-1.0, 1.0] {
        for s2 in [-1.0, 1.0] {
            edges[k] = (corner(-1.0, s1, s2), corner(1.0, s1, s2));
            edges[k + 1] = (corner(s1, -1.0, s2), corner(s1, 1.0, s2));
            edges[k + 2] = (corner(s1, s2, -1.0), corner(s1, s2, 1.0));
            k += 3;
        }
    }
    edges
}

#[cfg(test)]
mod tests {
    use super::*;

    fn board() -> ChairPart {
        // A 2 cm seat board, 20 cm deep, front edge at x = 0, top at 11 cm.
        ChairPart { name: "seat board", center_m: [-0.10, 0.0, 0.10], half_m: [0.10, 0.15, 0.01] }
    }

    #[test]
    fn a_capsule_near_the_boards_front_edge() {
        // A vertical calf capsule 3 cm in front of the edge, reaching from
        // below to above the board: the closest point is the front face.
        let calf = Placed::Capsule {
            a: Vector3::new(0.03 + 0.035, 0.05, 0.16),
            b: Vector3::new(0.03 + 0.035, 0.05, 0.06),
            radius: 0.035,
        };
        assert!((calf.distance_to(&board()) - 0.03).abs() < 1e-12);
        // Tilted forward 20 deg about its lower end at 1 cm in front of the
        // edge: at the board's bottom face (z = 0.09, 3 cm above the lower
        // end) the axis is 3 cm * tan 20 deg further forward; the closest
        // point of the axis to the box is the front-bottom edge (x = 0,
        // z = 0.09), at the perpendicular distance from that edge to the axis.
        let tilt = 20f64.to_radians();
        let a = Vector3::new(0.01, 0.05, 0.06);
        let b = a + 0.12 * Vector3::new(tilt.sin(), 0.0, tilt.cos());
        let capsule = Placed::Capsule { a, b, radius: 0.035 };
        let edge = Vector3::new(0.0, 0.05, 0.09);
        let axis = (b - a).normalize();
        let perpendicular = ((edge - a) - axis * (edge - a).dot(&axis)).norm();
        assert!((capsule.distance_to(&board()) - (perpendicular - 0.035)).abs() < 1e-12);
        // Hand check of that perpendicular: the edge is 1 cm behind and 3 cm
        // above the lower end, so d = 0.01 cos 20 + 0.03 sin 20.
        assert!((perpendicular - (0.01 * tilt.cos() + 0.03 * tilt.sin())).abs() < 1e-12);
        assert!(capsule.distance_to(&board()) < 0.0, "the calf cuts into the board");
    }

    #[test]
    fn a_heel_near_a_box_face() {
        // A box chair's face at x = 0; a flat foot box whose heel is 12 mm in
        // front of it; then the same foot yawed 10 deg about its own centre.
        let chair = ChairPart { name: "box", center_m: [-0.10, 0.0, 0.05], half_m: [0.10, 0.15, 0.05] };
        let half = Vector3::new(0.08, 0.0444, 0.015);
        let center = Vector3::new(0.012 + 0.08, 0.05, 0.015);
        let flat = Placed::Cuboid { center, axes: Matrix3::identity(), half };
        assert!((flat.distance_to(&chair) - 0.012).abs() < 1e-12);
        let yaw = 10f64.to_radians();
        let axes = *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).matrix();
        let turned = Placed::Cuboid { center, axes, half };
        // The rearmost corner is the heel's corner: centre x - (hx cos + hy sin).
        let rear = center.x - (half.x * yaw.cos() + half.y * yaw.sin());
        assert!((turned.distance_to(&chair) - rear).abs() < 1e-12, "{} vs {rear}", turned.distance_to(&chair));
        assert!((flat.above_floor() - 0.0).abs() < 1e-12);
    }

    #[test]
    fn a_sphere_over_a_seat() {
        // A buttock sphere of 44 mm centred 50 mm above the seat surface,
        // 5 cm behind the front edge: 6 mm above; over the edge corner,
        // diagonally: distance to the corner line.
        let seat = board();
        let over = Placed::Sphere { center: Vector3::new(-0.05, 0.0, 0.11 + 0.05), radius: 0.044 };
        assert!((over.distance_to(&seat) - 0.006).abs() < 1e-12);
        let corner = Placed::Sphere { center: Vector3::new(0.03, 0.0, 0.11 + 0.04), radius: 0.044 };
        assert!((corner.distance_to(&seat) - (0.05 - 0.044)).abs() < 1e-12);
        assert!((corner.above_floor() - (0.15 - 0.044)).abs() < 1e-12);
    }

    /// A pseudo-random number in [-2, 2).
    fn random(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 4.0
    }

    #[test]
    fn bounds_never_exceed_distances_and_pruning_changes_no_distance() {
        // Random spheres, capsules and turned boxes against random parts:
        // the cheap bound is never above the exact distance, and the pruned
        // box-to-box distance is bit for bit the smallest of all 24 edge
        // distances.
        let mut seed = 11u64;
        let mut next = || random(&mut seed);
        let mut pruned_some = false;
        for _ in 0..400 {
            let part = ChairPart {
                name: "part",
                center_m: [next(), next(), next()],
                half_m: [0.5 + 0.25 * next(), 0.5 + 0.25 * next(), 0.5 + 0.25 * next()],
            };
            let axes = *nalgebra::Rotation3::from_euler_angles(next(), next(), next()).matrix();
            let center = Vector3::new(next(), next(), next());
            let half = Vector3::new(0.3 + 0.1 * next(), 0.3 + 0.1 * next(), 0.3 + 0.1 * next());
            let shapes = [
                Placed::Sphere { center, radius: 0.2 + 0.1 * next() },
                Placed::Capsule { a: center, b: Vector3::new(next(), next(), next()), radius: 0.1 + 0.05 * next() },
                Placed::Cuboid { center, axes, half },
            ];
            for shape in shapes {
                let d = shape.distance_to(&part);
                assert!(shape.distance_bound(&part) <= d, "{shape:?} {part:?}");
            }
            let (c, h) = (Vector3::from(part.center_m), Vector3::from(part.half_m));
            let rt = axes.transpose();
            let full =
                box_edges(&center, &axes, &half)
                    .iter()
                    .map(|(p, q)| segment_to_box(p, q, &c, &h))
                    .chain(box_edges(&c, &Matrix3::identity(), &h).iter().map(|(p, q)| {
                        segment_to_box(&(rt * (p - center)), &(rt * (q - center)), &Vector3::zeros(), &half)
                    }))
                    .fold(f64::INFINITY, f64::min);
            let pruned = box_to_box(&center, &axes, &half, &c, &h);
            assert_eq!(pruned.to_bits(), full.to_bits(), "{pruned} vs {full}");
            pruned_some |=
                box_edges(&center, &axes, &half).iter().any(|(p, q)| segment_box_bound(p, q, &c, &h) >= full);
        }
        assert!(pruned_some, "the bound prunes some edges");
    }

    #[test]
    fn segment_distance_matches_dense_sampling() {
        // Pseudo-random segments against a unit box: the closed form is never
        // above the densest sampled point distance, and within its spacing.
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 4.0
        };
        let (c, h) = (Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.5, 0.3, 0.2));
        for _ in 0..300 {
            let a = Vector3::new(next(), next(), next());
            let b = Vector3::new(next(), next(), next());
            let exact = segment_to_box(&a, &b, &c, &h);
            let sampled = (0..=2000)
                .map(|k| point_to_box(&(a + (b - a) * (f64::from(k) / 2000.0)), &c, &h))
                .fold(f64::INFINITY, f64::min);
            assert!(exact <= sampled + 1e-12, "{exact} > {sampled}");
            assert!(sampled - exact <= (b - a).norm() / 2000.0 + 1e-12, "{exact} vs {sampled}");
        }
    }
}
