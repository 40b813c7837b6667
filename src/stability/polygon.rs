//! Support polygons: the convex hull of the soles (and, seated, of the
//! seat contacts), the signed distance of a point to it, and a cache that
//! rebuilds a hull only when the soles move against each other.

use crate::robot::Robot;
use crate::robot::kinematics::{Body, Frame};

/// The feet's support polygon, and the support of seat and feet, rebuilt
/// only when the soles (and seat contacts) move against each other.
#[derive(Default)]
pub(super) struct PolygonCache {
    feet: Option<(Frame, Frame, Vec<[f64; 2]>)>,
    seated: Option<SeatedHull>,
}

/// The soles' frames and seat contacts a seated hull was built for, and
/// the hull.
pub(super) type SeatedHull = (Frame, Frame, Vec<[f64; 2]>, Vec<[f64; 2]>);

impl PolygonCache {
    pub(super) fn feet(&mut self, robot: &Robot, left: &Frame, right: &Frame) -> &[[f64; 2]] {
        match &self.feet {
            Some((l, r, _)) if same_frame(l, left) && same_frame(r, right) => {}
            _ => self.feet = Some((*left, *right, hull_of_soles(robot, left, right))),
        }
        &self.feet.as_ref().expect("just filled").2
    }

    /// The hull of both soles and the seat contact points.
    pub(super) fn seated(&mut self, robot: &Robot, left: &Frame, right: &Frame, points: &[[f64; 2]]) -> &[[f64; 2]] {
        match &self.seated {
            Some((l, r, p, _)) if same_frame(l, left) && same_frame(r, right) && p == points => {}
            _ => {
                let mut corners = sole_corners(robot, left, right);
                corners.extend_from_slice(points);
                self.seated = Some((*left, *right, points.to_vec(), convex_hull(corners)));
            }
        }
        &self.seated.as_ref().expect("just filled").3
    }
}

pub(super) fn same_frame(a: &Frame, b: &Frame) -> bool {
    (a.p - b.p).amax() < 1e-12 && (a.r - b.r).amax() < 1e-12
}

/// The smallest and largest x of a polygon's corners (0, 0 when it has none).
pub(super) fn x_extent(polygon: &[[f64; 2]]) -> [f64; 2] {
    if polygon.is_empty() {
        return [0.0, 0.0];
    }
    polygon.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], p| [lo.min(p[0]), hi.max(p[0])])
}

/// The convex hull of both soles on the floor, counter-clockwise (x, y).
pub fn support_polygon(robot: &Robot, body: &Body) -> Vec<[f64; 2]> {
    let sole = |i: usize| {
        let f = &robot.frames[i];
        let iso = body.links[f.link] * nalgebra::Translation3::from(f.origin_m);
        Frame { r: iso.rotation.to_rotation_matrix().into_inner(), p: iso.translation.vector }
    };
    hull_of_soles(robot, &sole(robot.left_sole), &sole(robot.right_sole))
}

/// The convex hull of the two soles placed at the given frames.
pub(super) fn hull_of_soles(robot: &Robot, left: &Frame, right: &Frame) -> Vec<[f64; 2]> {
    convex_hull(sole_corners(robot, left, right))
}

/// The four corners of each sole on the floor, (x, y).
pub(super) fn sole_corners(robot: &Robot, left: &Frame, right: &Frame) -> Vec<[f64; 2]> {
    let s = robot.sole;
    let mut corners = Vec::with_capacity(10);
    for (frame, outer_sign) in [(left, 1.0), (right, -1.0)] {
        for (x, y) in [(s.front_m, s.outer_m), (s.front_m, -s.inner_m), (-s.back_m, -s.inner_m), (-s.back_m, s.outer_m)]
        {
            let p = frame.point(&nalgebra::Vector3::new(x, outer_sign * y, 0.0));
            corners.push([p.x, p.y]);
        }
    }
    corners
}

/// Counter-clockwise convex hull (gift wrapping: the 8 sole corners make
/// this cheaper than sorting).
pub(super) fn convex_hull(points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    if points.len() < 3 {
        return points;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let dist2 = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    // Start at the lowest-x (then lowest-y) point: always on the hull.
    let start = (0..points.len())
        .min_by(|&i, &j| points[i][0].total_cmp(&points[j][0]).then(points[i][1].total_cmp(&points[j][1])))
        .expect("points");
    let mut hull = Vec::with_capacity(points.len());
    let mut current = start;
    loop {
        hull.push(points[current]);
        let mut next = if current == 0 { 1 } else { 0 };
        for i in 0..points.len() {
            if i == current {
                continue;
            }
            let turn = cross(points[current], points[next], points[i]);
            // Keep the most clockwise candidate; on a line, the farthest.
            if turn < 0.0 || (turn == 0.0 && dist2(points[current], points[i]) > dist2(points[current], points[next])) {
                next = i;
            }
        }
        current = next;
        if current == start || hull.len() > points.len() {
            break;
        }
    }
    hull
}

/// Signed distance from `p` to the edge of a counter-clockwise convex
/// polygon: positive inside, negative outside, metres.
pub fn signed_distance(polygon: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = polygon.len();
    if n < 3 {
        return f64::NEG_INFINITY;
    }
    let mut inside = true;
    let mut nearest = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = (ex * ex + ey * ey).sqrt();
        // Distance to the edge's line (positive on the inner side) ...
        let side = (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len;
        if side < 0.0 {
            inside = false;
        }
        // ... and to the segment itself.
        let u = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (len * len)).clamp(0.0, 1.0);
        let (dx, dy) = (p[0] - (a[0] + u * ex), p[1] - (a[1] + u * ey));
        let d = (dx * dx + dy * dy).sqrt();
        nearest = nearest.min(d);
    }
    if inside { nearest } else { -nearest }
}
