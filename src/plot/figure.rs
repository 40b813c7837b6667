//! The stick-figure picture: a side view (x forward to the right, z up) of
//! NAO at a few instants, side by side at one scale, drawn from forward
//! kinematics.
//!
//! Each figure is in the check's ground frame (feet at the origin, x
//! forward of the ankles). The chair does not move in the world: it sits
//! under the hips while they rest on it, and the feet do not slide once the
//! hips are off it, so each figure draws the chair where it was, relative to
//! the feet, at the nearest instant the hips were on it. The viewer sees
//! NAO's right side (the robot's y axis points away): right limbs are dark
//! and in front, left limbs light and behind.

use nalgebra::{Point3, Translation3};
use svg::node::element::Group;

use super::axes::{self, INK, MUTED_INK, text};
use super::{Panel, PlotData, WIDTH, centimetres, seconds, titles};
use crate::chair::ChairPart;
use crate::clearance::Placed;
use crate::robot::Robot;
use crate::robot::kinematics::{Body, Kinematics};
use crate::stability::{pose_at, support_polygon};

/// One instant drawn, s, and what it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Instant {
    pub time_s: f64,
    /// E.g. `start`, `prepare → com-transfer`, `during standing`, `end`.
    pub label: String,
}

/// Fewest and most figures drawn.
pub const MIN_FIGURES: usize = 5;
pub const MAX_FIGURES: usize = 7;

/// Most height of the drawing area of a figure, px (the width of a cell
/// usually sets the scale).
const FIGURE_HEIGHT: f64 = 290.0;
/// Space under the floor for the labels, px.
const LABEL_HEIGHT: f64 = 76.0;
/// Height of the drawn toe and heel caps above the sole, m.
const FOOT_CAP_M: f64 = 0.025;

/// Near (right) side colour, far (left) side colour, torso and head; and
/// the lighter tints of the flesh around them.
const NEAR: &str = "#1f3a93";
const FAR: &str = "#8ea3cc";
const TRUNK: &str = "#2c2c2c";
const NEAR_FLESH: &str = "#c3d0ea";
const FAR_FLESH: &str = "#e2e8f3";
const TRUNK_FLESH: &str = "#d6d6d6";
/// Drawn thickness of the torso (front to back) and of the arms, m.
const TORSO_DEPTH_M: f64 = 0.075;
const ARM_THICKNESS_M: f64 = 0.04;

/// The instants drawn: with a plan, every phase boundary and one or more
/// points inside each phase (5-7 figures); without one, evenly spaced
/// instants with the seat-off among them.
pub fn instants(data: &PlotData<'_>) -> Vec<Instant> {
    let (t0, t1) = data.time_domain();
    let phases: Vec<_> =
        data.phases.iter().filter(|p| p.start_s.is_finite() && p.end_s.is_finite() && p.end_s >= p.start_s).collect();
    if phases.is_empty() {
        return evenly_spaced(t0, t1, data.report.seat_off_s);
    }
    // Boundaries: the first phase's start, then each phase's end.
    let mut boundaries: Vec<Instant> = vec![Instant { time_s: phases[0].start_s, label: "start".into() }];
    for (i, p) in phases.iter().enumerate() {
        let label = match phases.get(i + 1) {
            Some(next) => format!("{} → {}", p.name, next.name),
            None => "end".into(),
        };
        if boundaries.last().is_some_and(|b| (b.time_s - p.end_s).abs() < 1e-9) {
            continue;
        }
        boundaries.push(Instant { time_s: p.end_s, label });
    }
    if boundaries.len() >= MIN_FIGURES {
        return pick_evenly(boundaries, MAX_FIGURES);
    }
    // Points inside the phases: the fewest per phase that make 5 figures,
    // if that stays within 7.
    let long: Vec<_> = phases.iter().filter(|p| p.end_s - p.start_s > 1e-6).collect();
    let mut per_phase = 1;
    while boundaries.len() + long.len() * per_phase < MIN_FIGURES && per_phase < MAX_FIGURES {
        per_phase += 1;
    }
    let mut out = boundaries.clone();
    if boundaries.len() + long.len() * per_phase <= MAX_FIGURES {
        for p in &long {
            for k in 1..=per_phase {
                let t = p.start_s + (p.end_s - p.start_s) * k as f64 / (per_phase + 1) as f64;
                out.push(Instant { time_s: t, label: format!("during {}", p.name) });
            }
        }
    } else {
        // Too many phases for inner points: fill with evenly spaced ones.
        let extra = MIN_FIGURES - boundaries.len();
        for k in 1..=extra {
            let t = t0 + (t1 - t0) * k as f64 / (extra + 1) as f64;
            out.push(Instant { time_s: t, label: String::new() });
        }
    }
    out.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    out
}

/// Six instants from `t0` to `t1`; the seat-off replaces the inner instant
/// nearest to it.
fn evenly_spaced(t0: f64, t1: f64, seat_off: Option<f64>) -> Vec<Instant> {
    let n = 6;
    let mut out: Vec<Instant> = (0..n)
        .map(|i| {
            let label = match i {
                0 => "start".to_string(),
                i if i == n - 1 => "end".to_string(),
                _ => String::new(),
            };
            Instant { time_s: t0 + (t1 - t0) * i as f64 / (n - 1) as f64, label }
        })
        .collect();
    if let Some(t) = seat_off.filter(|t| t.is_finite() && *t > t0 && *t < t1) {
        let nearest = (1..n - 1)
            .min_by(|&a, &b| (out[a].time_s - t).abs().total_cmp(&(out[b].time_s - t).abs()))
            .expect("inner instants exist");
        out[nearest] = Instant { time_s: t, label: "seat-off".into() };
    }
    out
}

/// At most `max` of `items`, evenly spread, the first and the last kept.
fn pick_evenly(items: Vec<Instant>, max: usize) -> Vec<Instant> {
    let n = items.len();
    if n <= max || max < 2 {
        return items;
    }
    let picks: Vec<usize> = (0..max).map(|k| (k * (n - 1) + (max - 1) / 2) / (max - 1)).collect();
    items.into_iter().enumerate().filter(|(i, _)| picks.contains(i)).map(|(_, x)| x).collect()
}

/// The drawn parts of NAO in one pose, ground frame, (x, z) in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// Per side, far (left) first: (side name, joint chain points).
    pub legs: Vec<(&'static str, Vec<(f64, f64)>)>,
    /// Outline of each foot (heel, toe, toe top, ankle, heel top), far first.
    pub feet: Vec<(&'static str, [(f64, f64); 5])>,
    /// Shoulder, elbow, wrist, hand of each arm, far first.
    pub arms: Vec<(&'static str, Vec<(f64, f64)>)>,
    /// Hip midpoint and neck.
    pub torso: [(f64, f64); 2],
    /// Head centre and radius.
    pub head: ((f64, f64), f64),
    /// Whole-body CoM.
    pub com: (f64, f64),
    /// Hip axis midpoint.
    pub hip: (f64, f64),
    /// The support polygon's extent along x.
    pub support_x: (f64, f64),
    /// The robot description's shells, placed, with whether each is on the
    /// near (right) side.
    pub shells: Vec<(bool, Placed)>,
}

fn xz(p: Point3<f64>) -> (f64, f64) {
    (p.x, p.z)
}

/// A link's origin in the ground frame, by name.
fn link_point(robot: &Robot, body: &Body, name: &str) -> Option<(f64, f64)> {
    robot.link_index(name).map(|i| xz(Point3::from(body.links[i].translation.vector)))
}

/// The skeleton of `body`, with the shells placed by `kin` (the same pose).
pub fn skeleton(robot: &Robot, body: &Body, kin: &Kinematics) -> Skeleton {
    let c = &robot.chain;
    let mut legs = Vec::new();
    let mut feet = Vec::new();
    for (side, hip, knee, ankle, sole) in [
        ("left", c.l_hip, c.l_knee, c.l_ankle, robot.left_sole),
        ("right", c.r_hip, c.r_knee, c.r_ankle, robot.right_sole),
    ] {
        let chain = [hip, knee, ankle].map(|j| xz(body.joint_origin(robot, j)));
        legs.push((side, chain.to_vec()));
        let f = &robot.frames[sole];
        let iso = body.links[f.link] * Translation3::from(f.origin_m);
        // A shoe-like outline in the sole frame: flat sole, the toe and heel
        // caps lower than the ankle.
        let (back, front) = (robot.sole.back_m, robot.sole.front_m);
        let at = |x: f64, z: f64| xz(iso * Point3::new(x, 0.0, z));
        let toe_top = at(front - (front + back) * 0.15, FOOT_CAP_M);
        feet.push((side, [at(-back, 0.0), at(front, 0.0), toe_top, chain[2], at(-back, FOOT_CAP_M)]));
    }
    let mut arms = Vec::new();
    for (side, names) in [
        ("left", ["LShoulder", "LElbow", "l_wrist", "l_gripper"]),
        ("right", ["RShoulder", "RElbow", "r_wrist", "r_gripper"]),
    ] {
        let pts: Vec<(f64, f64)> = names.iter().filter_map(|n| link_point(robot, body, n)).collect();
        if pts.len() >= 2 {
            arms.push((side, pts));
        }
    }
    let hip = xz(body.hip_m(robot));
    let top = xz(body.head_top_m(robot));
    let neck = link_point(robot, body, "Neck")
        .or_else(|| link_point(robot, body, "Head"))
        .unwrap_or_else(|| xz(Point3::from(body.links[robot.root].translation.vector)));
    let head_base = link_point(robot, body, "Head").unwrap_or(neck);
    let centre = ((head_base.0 + top.0) / 2.0, (head_base.1 + top.1) / 2.0);
    let radius = ((top.0 - head_base.0).hypot(top.1 - head_base.1) / 2.0).max(0.01);
    let poly = support_polygon(robot, body);
    let support_x = poly.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[0]), b.max(p[0])));
    let shells = robot
        .shells
        .iter()
        .zip(crate::clearance::placed_shells(robot, kin))
        .map(|(shell, placed)| {
            let link = &robot.links[shell.link].name;
            (link.starts_with('R') || link.starts_with("r_"), placed)
        })
        .collect();
    Skeleton {
        legs,
        feet,
        arms,
        torso: [hip, neck],
        head: (centre, radius),
        com: xz(body.com_m),
        hip,
        support_x,
        shells,
    }
}

/// A placed shell as seen from the side: its outline in (x, z), m, and for
/// a capsule the segment and radius (drawn as a round-capped stroke).
enum Outline {
    Circle((f64, f64), f64),
    Stroke([(f64, f64); 2], f64),
    Polygon(Vec<(f64, f64)>),
}

fn outline(placed: &Placed) -> Outline {
    match *placed {
        Placed::Sphere { center, radius } => Outline::Circle((center.x, center.z), radius),
        Placed::Capsule { a, b, radius } => Outline::Stroke([(a.x, a.z), (b.x, b.z)], radius),
        Placed::Cuboid { center, axes, half } => {
            let mut corners = Vec::with_capacity(8);
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        let p = center + axes * nalgebra::Vector3::new(sx * half.x, sy * half.y, sz * half.z);
                        corners.push((p.x, p.z));
                    }
                }
            }
            Outline::Polygon(convex_hull(corners))
        }
    }
}

/// The convex hull of `points`, counter-clockwise (Andrew's monotone chain).
fn convex_hull(mut points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.retain(|p| p.0.is_finite() && p.1.is_finite());
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(points.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> =
            if pass == 0 { Box::new(points.iter()) } else { Box::new(points.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The chair in one figure, ground frame: its parts where the check placed
/// it, and the robot's clearance to it then.
#[derive(Debug, Clone, PartialEq)]
pub struct Chair {
    /// Seat height, m.
    pub height_m: f64,
    /// Board, legs, box, backrest: axis-aligned boxes, m.
    pub parts: Vec<ChairPart>,
    /// The closest a shell NAO does not sit on comes to it at that sample, m.
    pub clearance_m: Option<f64>,
}

/// Where the chair is for each of `times`: as the check placed it at the
/// check's sample nearest in time; `None` without a chair.
pub fn chairs(data: &PlotData<'_>, times: &[f64]) -> Vec<Option<Chair>> {
    let report = data.report;
    let (Some(chair), Some(height)) = (report.chair, report.chair_height_m.filter(|h| h.is_finite())) else {
        return vec![None; times.len()];
    };
    let chair = chair.with_height(height);
    times
        .iter()
        .map(|&t| {
            let sample = report.samples.iter().min_by(|a, b| (a.time_s - t).abs().total_cmp(&(b.time_s - t).abs()))?;
            let front = sample.chair_front_x_m.filter(|x| x.is_finite())?;
            Some(Chair { height_m: height, parts: chair.parts(front), clearance_m: sample.chair_clearance_m })
        })
        .collect()
}

/// The picture.
pub(crate) fn panel(data: &PlotData<'_>) -> Panel {
    let robot = data.robot;
    let instants = instants(data);
    let times: Vec<f64> = instants.iter().map(|i| i.time_s).collect();
    let mut kin = Kinematics::new(robot);
    let skeletons: Vec<Skeleton> = times
        .iter()
        .map(|&t| {
            let pose = pose_at(robot, data.timeline, t);
            kin.update(robot, &pose);
            skeleton(robot, &Body::new(robot, &pose), &kin)
        })
        .collect();
    let chairs = chairs(data, &times);

    let chair_text = crate::stability::chair_words(data.report, &|cm| centimetres(cm / 100.0))
        .map_or_else(|| "no chair".to_string(), |w| format!("chair seat at {w}"));
    let subtitle = vec![
        format!(
            "NAO seen from its right at {} instants, one scale, x forward to the right, z up; {chair_text}.",
            instants.len()
        ),
        "Dark: right limbs (near), light: left limbs (far); red dot: whole-body CoM, dotted down to the floor; \
         green: the support polygon's extent."
            .to_string(),
        "Shaded: the robot's shells; under each figure, the closest any shell NAO does not sit on comes to the \
         chair (the check's 10 ms sample nearest that instant)."
            .to_string(),
    ];
    let (head, top) = titles("Side view", &subtitle);

    // One scale for every figure, from everything drawn.
    let (mut x0, mut x1, mut z1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let mut grow = |x: f64, z: f64| {
        if x.is_finite() && z.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            z1 = z1.max(z);
        }
    };
    for (s, chair) in skeletons.iter().zip(&chairs) {
        for (_, pts) in s.legs.iter().chain(&s.arms) {
            pts.iter().for_each(|p| grow(p.0, p.1));
        }
        for (_, f) in &s.feet {
            f.iter().for_each(|p| grow(p.0, p.1));
        }
        let ((cx, cz), r) = s.head;
        grow(cx - r, cz + r);
        grow(cx + r, cz + r);
        s.torso.iter().for_each(|p| grow(p.0, p.1));
        grow(s.com.0, s.com.1);
        if let Some(c) = chair {
            for part in &c.parts {
                grow(part.center_m[0] - part.half_m[0], part.center_m[2] + part.half_m[2]);
                grow(part.center_m[0] + part.half_m[0], part.center_m[2] + part.half_m[2]);
            }
        }
    }
    if !(x0.is_finite() && x1.is_finite() && x1 > x0) {
        (x0, x1) = (-0.2, 0.2);
    }
    let (x0, x1) = (x0 - 0.02, x1 + 0.02);
    let z1 = z1.clamp(0.1, 10.0) + 0.02;
    let n = instants.len().max(1);
    let cell_w = (WIDTH - 40.0) / n as f64;
    let scale = ((cell_w - 12.0) / (x1 - x0)).min(FIGURE_HEIGHT / z1).clamp(1.0, 5000.0);
    let floor_y = top + 16.0 + z1 * scale;
    // The legs are as thick as the hip axis is high above the seat when
    // NAO sits, twice over: seated, the thighs then rest on the seat.
    let leg_m = (2.0 * robot.seat.hip_above_seat_m).clamp(0.01, 0.15);

    let mut g = Group::new().set("class", "panel").set("data-panel", "figure").add(head);
    g = g.add(scale_bar(WIDTH - 30.0, top - 6.0, scale));
    for (i, ((instant, s), chair)) in instants.iter().zip(&skeletons).zip(&chairs).enumerate() {
        let cell_x = 20.0 + cell_w * i as f64;
        // Centre the drawing in its cell.
        let offset = cell_x + (cell_w - (x1 - x0) * scale) / 2.0;
        let to_px = |(x, z): (f64, f64)| (offset + (x - x0) * scale, floor_y - z * scale);
        g = g.add(draw_figure(instant, s, chair.as_ref(), &to_px, scale, leg_m, (cell_x, cell_w), floor_y));
    }
    Panel { group: g, height: floor_y + LABEL_HEIGHT + 10.0 }
}

/// A bar `0.1 m` long ending at `right`, labelled `10 cm`.
fn scale_bar(right: f64, y: f64, scale: f64) -> Group {
    let len = 0.1 * scale;
    Group::new()
        .set("class", "scale-bar")
        .add(axes::line(right - len, y, right, y, INK, 2.0).set("data-m", "0.1").set("class", "scale-bar-line"))
        .add(axes::line(right - len, y - 4.0, right - len, y + 4.0, INK, 1.5))
        .add(axes::line(right, y - 4.0, right, y + 4.0, INK, 1.5))
        .add(text(right - len / 2.0, y - 8.0, "10 cm", 12.0, "middle", INK))
}

#[allow(clippy::too_many_arguments)]
fn draw_figure(
    instant: &Instant,
    s: &Skeleton,
    chair: Option<&Chair>,
    to_px: &dyn Fn((f64, f64)) -> (f64, f64),
    scale: f64,
    leg_m: f64,
    (cell_x, cell_w): (f64, f64),
    floor_y: f64,
) -> Group {
    let mut g = Group::new()
        .set("class", "figure")
        .set("data-time-s", crate::number::format_g(instant.time_s, 6))
        .set("data-label", instant.label.clone());
    // Floor.
    g = g.add(axes::rect(cell_x + 4.0, floor_y, cell_w - 8.0, 6.0, "#ececec"));
    g = g.add(axes::line(cell_x + 4.0, floor_y, cell_x + cell_w - 4.0, floor_y, "#7a7a7a", 1.5).set("class", "floor"));
    // Chair, behind the robot: its parts as the check placed them.
    if let Some(c) = chair {
        let mut cg = Group::new().set("class", "chair").set("data-seat-m", crate::number::format_g(c.height_m, 6));
        for part in &c.parts {
            let (x0, z1) = to_px((part.center_m[0] - part.half_m[0], part.center_m[2] + part.half_m[2]));
            let (x1, z0) = to_px((part.center_m[0] + part.half_m[0], part.center_m[2] - part.half_m[2]));
            if !(x0.is_finite() && x1.is_finite() && z0.is_finite() && z1.is_finite()) {
                continue;
            }
            let seat = part.name == "seat board" || part.name == "box";
            cg = cg.add(
                axes::rect(x0, z1, x1 - x0, z0 - z1, if seat { "#c4a882" } else { "#d8c8b0" })
                    .set("stroke", "#8d7456")
                    .set("stroke-width", "1")
                    .set("class", if seat { "seat" } else { "chair-part" })
                    .set("data-part", part.name),
            );
        }
        g = g.add(cg);
    }
    // Support polygon on the floor.
    let (sx0, _) = to_px((s.support_x.0, 0.0));
    let (sx1, _) = to_px((s.support_x.1, 0.0));
    if sx0.is_finite() && sx1.is_finite() {
        g = g.add(axes::line(sx0, floor_y + 2.0, sx1, floor_y + 2.0, "#2e8b57", 4.0).set("class", "support"));
    }
    // A limb: its flesh (a capsule `thickness_m` thick) under its bone.
    // A non-finite point (a pose with NaN angles) breaks the limb.
    let limb = |mut g: Group, pts: &[(f64, f64)], colour: &str, flesh: &str, thickness_m: f64, part: String| {
        for run in axes::finite_runs(pts.iter().map(|&p| to_px(p))) {
            if thickness_m > 0.0 {
                g = g.add(axes::polyline(&run, flesh, thickness_m * scale).set("class", "flesh"));
            }
            g = g.add(axes::polyline(&run, colour, 3.0).set("class", "segment").set("data-part", part.clone()));
        }
        g
    };
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    // The robot's shells, where it has them, are its flesh.
    let has_shells = !s.shells.is_empty();
    let shells = |mut g: Group, near: bool, fill: &str| {
        for (_, placed) in s.shells.iter().filter(|(n, _)| *n == near) {
            g = match outline(placed) {
                Outline::Circle(c, r) => {
                    let (x, y) = to_px(c);
                    if !(finite((x, y)) && r.is_finite()) {
                        continue;
                    }
                    g.add(axes::circle(x, y, r * scale, fill).set("fill-opacity", "0.8").set("class", "shell"))
                }
                Outline::Stroke(ends, r) => {
                    let run: Vec<(f64, f64)> = ends.iter().map(|&p| to_px(p)).collect();
                    if !(run.iter().all(|&p| finite(p)) && r.is_finite()) {
                        continue;
                    }
                    g.add(
                        axes::polyline(&run, fill, 2.0 * r * scale).set("stroke-opacity", "0.8").set("class", "shell"),
                    )
                }
                Outline::Polygon(points) => {
                    let px_pts: Vec<(f64, f64)> = points.iter().map(|&p| to_px(p)).collect();
                    if px_pts.len() < 3 || !px_pts.iter().all(|&p| finite(p)) {
                        continue;
                    }
                    g.add(
                        svg::node::element::Polygon::new()
                            .set("points", axes::points_attr(&px_pts))
                            .set("fill", fill)
                            .set("fill-opacity", "0.8")
                            .set("class", "shell"),
                    )
                }
            };
        }
        g
    };
    let side_colour = |side: &str| if side == "right" { NEAR } else { FAR };
    let side_flesh = |side: &str| if side == "right" { NEAR_FLESH } else { FAR_FLESH };
    let arm_m = if has_shells { 0.0 } else { ARM_THICKNESS_M };
    // Far side first, then the trunk, then the near side.
    for near in [false, true] {
        let wanted = if near { "right" } else { "left" };
        if has_shells {
            g = shells(g, near, if near { NEAR_FLESH } else { FAR_FLESH });
        }
        for (side, pts) in s.legs.iter().filter(|(side, _)| *side == wanted) {
            let thickness_m = if has_shells { 0.0 } else { leg_m };
            g = limb(g, pts, side_colour(side), side_flesh(side), thickness_m, format!("{side}-leg"));
        }
        for (side, foot) in s.feet.iter().filter(|(side, f)| *side == wanted && f.iter().all(|&p| finite(p))) {
            let px_pts: Vec<(f64, f64)> = foot.iter().map(|&p| to_px(p)).collect();
            g = g.add(
                svg::node::element::Polygon::new()
                    .set("points", axes::points_attr(&px_pts))
                    .set("fill", side_colour(side))
                    .set("stroke", side_colour(side))
                    .set("stroke-width", "2")
                    .set("stroke-linejoin", "round")
                    .set("class", "foot")
                    .set("data-part", format!("{side}-foot")),
            );
        }
        if !near {
            for (side, pts) in s.arms.iter().filter(|(side, _)| *side == "left") {
                g = limb(g, pts, side_colour(side), side_flesh(side), arm_m, format!("{side}-arm"));
            }
            let depth_m = if has_shells { 0.0 } else { TORSO_DEPTH_M };
            g = limb(g, &s.torso, TRUNK, TRUNK_FLESH, depth_m, "torso".into());
            let ((cx, cz), r) = s.head;
            let (hx, hy) = to_px((cx, cz));
            g = if !(finite((hx, hy)) && r.is_finite()) {
                g
            } else {
                g.add(
                    axes::circle(hx, hy, r * scale, "#f4f4f4")
                        .set("stroke", TRUNK)
                        .set("stroke-width", "2")
                        .set("class", "head"),
                )
            };
        } else {
            for (side, pts) in s.arms.iter().filter(|(side, _)| *side == "right") {
                g = limb(g, pts, side_colour(side), side_flesh(side), arm_m, format!("{side}-arm"));
            }
        }
    }
    // Joints of the near leg as small dots.
    for (_, pts) in s.legs.iter().filter(|(side, _)| *side == "right") {
        for &p in pts.iter().filter(|&&p| finite(p)) {
            let (x, y) = to_px(p);
            g = g.add(axes::circle(x, y, 2.5, "#ffffff").set("stroke", NEAR).set("stroke-width", "1.5"));
        }
    }
    // CoM and its projection on the floor.
    let (cx, cy) = to_px(s.com);
    if finite((cx, cy)) {
        g = g.add(
            axes::line(cx, cy, cx, floor_y, "#c62828", 1.0).set("stroke-dasharray", "2 3").set("class", "com-drop"),
        );
        g = g.add(
            axes::circle(cx, cy, 5.0, "#c62828")
                .set("stroke", "#ffffff")
                .set("stroke-width", "1.5")
                .set("class", "com")
                .set("data-x-m", crate::number::format_g(s.com.0, 6))
                .set("data-z-m", crate::number::format_g(s.com.1, 6)),
        );
    }
    // Labels.
    let mid = cell_x + cell_w / 2.0;
    g = g.add(
        text(mid, floor_y + 24.0, &format!("t = {} s", seconds(instant.time_s)), 12.5, "middle", INK)
            .set("font-weight", "bold"),
    );
    if !instant.label.is_empty() {
        let size = if axes::text_width(&instant.label, 11.5) > cell_w - 6.0 { 10.0 } else { 11.5 };
        g = g.add(text(mid, floor_y + 40.0, &instant.label, size, "middle", INK));
    }
    let com_x = if s.com.0.is_finite() { format!("CoM x {} cm", centimetres(s.com.0)) } else { "CoM unknown".into() };
    g = g.add(text(mid, floor_y + 55.0, &com_x, 11.0, "middle", MUTED_INK));
    if let Some(d) = chair.and_then(|c| c.clearance_m) {
        let note = format!("to the chair {} mm", crate::number::format_fixed(d * 1000.0, 1));
        g = g.add(text(mid, floor_y + 69.0, &note, 11.0, "middle", MUTED_INK).set("class", "clearance"));
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(times: &[f64]) -> Vec<Instant> {
        times.iter().map(|&t| Instant { time_s: t, label: String::new() }).collect()
    }

    #[test]
    fn picking_keeps_the_ends() {
        let picked = pick_evenly(at(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]), 7);
        assert_eq!(picked.len(), 7);
        assert_eq!(picked.first().map(|i| i.time_s), Some(0.0));
        assert_eq!(picked.last().map(|i| i.time_s), Some(9.0));
        assert_eq!(pick_evenly(at(&[0.0, 1.0]), 7).len(), 2);
    }

    #[test]
    fn evenly_spaced_instants_include_the_seat_off() {
        let got = evenly_spaced(0.0, 5.0, Some(2.1));
        assert_eq!(got.len(), 6);
        assert_eq!(got[0].label, "start");
        assert_eq!(got[5].label, "end");
        assert!(got.iter().any(|i| i.time_s == 2.1 && i.label == "seat-off"), "{got:?}");
        assert!(got.windows(2).all(|w| w[0].time_s < w[1].time_s));
        assert_eq!(evenly_spaced(0.0, 5.0, Some(9.0)).iter().filter(|i| i.label == "seat-off").count(), 0);
    }
}
