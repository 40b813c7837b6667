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
use crate::robot::Robot;
use crate::robot::kinematics::Body;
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
const LABEL_HEIGHT: f64 = 62.0;
/// Seat thickness, m.
const SEAT_THICKNESS_M: f64 = 0.014;
/// How far the seat reaches behind the hip axis, m.
const SEAT_BEHIND_HIP_M: f64 = 0.09;
/// How far behind the knee axis the seat's front edge is, in the seated
/// pose, m (the thigh rests on the seat up to about there).
const SEAT_EDGE_BEHIND_KNEE_M: f64 = 0.02;
/// Chair leg width, m.
const CHAIR_LEG_M: f64 = 0.01;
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
}

fn xz(p: Point3<f64>) -> (f64, f64) {
    (p.x, p.z)
}

/// A link's origin in the ground frame, by name.
fn link_point(robot: &Robot, body: &Body, name: &str) -> Option<(f64, f64)> {
    robot.link_index(name).map(|i| xz(Point3::from(body.links[i].translation.vector)))
}

/// The skeleton of `body`.
pub fn skeleton(robot: &Robot, body: &Body) -> Skeleton {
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
    Skeleton { legs, feet, arms, torso: [hip, neck], head: (centre, radius), com: xz(body.com_m), hip, support_x }
}

/// The chair in one figure, ground frame, m: seat top height and the seat's
/// back and front edges along x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chair {
    pub height_m: f64,
    pub back_x_m: f64,
    pub front_x_m: f64,
}

/// Where the chair is for each of `times`: under the hips at the seated
/// sample of the check nearest in time; `None` without a chair height.
pub fn chairs(data: &PlotData<'_>, times: &[f64]) -> Vec<Option<Chair>> {
    let report = data.report;
    let Some(height) = report.chair_height_m.filter(|h| h.is_finite()) else {
        return vec![None; times.len()];
    };
    let robot = data.robot;
    let hip_and_knee_x = |t: f64| {
        let body = Body::new(robot, &pose_at(robot, data.timeline, t));
        (body.hip_m(robot).x, body.knee_m(robot).x)
    };
    let seated: Vec<f64> = report.samples.iter().filter(|s| s.seated).map(|s| s.time_s).collect();
    // The seat's front edge relative to the hips: just behind the knees in
    // the first seated pose (or the first pose if NAO never sits).
    let reference = seated.first().copied().unwrap_or(0.0);
    let (hip0, knee0) = hip_and_knee_x(reference);
    let front_from_hip = (knee0 - hip0 - SEAT_EDGE_BEHIND_KNEE_M).max(0.03);
    times
        .iter()
        .map(|&t| {
            let anchor =
                seated.iter().copied().min_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs())).unwrap_or(reference);
            let (hip, _) = hip_and_knee_x(anchor);
            Some(Chair { height_m: height, back_x_m: hip - SEAT_BEHIND_HIP_M, front_x_m: hip + front_from_hip })
        })
        .collect()
}

/// The picture.
pub(crate) fn panel(data: &PlotData<'_>) -> Panel {
    let robot = data.robot;
    let instants = instants(data);
    let times: Vec<f64> = instants.iter().map(|i| i.time_s).collect();
    let skeletons: Vec<Skeleton> =
        times.iter().map(|&t| skeleton(robot, &Body::new(robot, &pose_at(robot, data.timeline, t)))).collect();
    let chairs = chairs(data, &times);

    let chair_text = match data.report.chair_height_m {
        Some(h) if data.report.chair_inferred => {
            format!("chair seat at {} cm (inferred from the first pose)", centimetres(h))
        }
        Some(h) => format!("chair seat at {} cm", centimetres(h)),
        None => "no chair".to_string(),
    };
    let subtitle = vec![
        format!(
            "NAO seen from its right at {} instants, one scale, x forward to the right, z up; {chair_text}.",
            instants.len()
        ),
        "Dark: right limbs (near), light: left limbs (far); red dot: whole-body CoM, dotted down to the floor; \
         green: the support polygon's extent."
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
            grow(c.back_x_m, c.height_m);
            grow(c.front_x_m, c.height_m);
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
    // Chair, behind the robot.
    if let Some(c) = chair.filter(|c| c.back_x_m.is_finite() && c.front_x_m.is_finite()) {
        let (bx, top_y) = to_px((c.back_x_m, c.height_m));
        let (fx, _) = to_px((c.front_x_m, c.height_m));
        let thick = SEAT_THICKNESS_M * scale;
        let leg = CHAIR_LEG_M * scale;
        let mut cg = Group::new().set("class", "chair").set("data-seat-m", crate::number::format_g(c.height_m, 6));
        for x in [bx + 0.01 * scale, fx - 0.01 * scale - leg] {
            cg = cg.add(axes::rect(x, top_y + thick, leg, floor_y - top_y - thick, "#d8c8b0"));
        }
        cg = cg.add(
            axes::rect(bx, top_y, fx - bx, thick, "#c4a882")
                .set("stroke", "#8d7456")
                .set("stroke-width", "1")
                .set("class", "seat"),
        );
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
            g = g
                .add(axes::polyline(&run, flesh, thickness_m * scale).set("class", "flesh"))
                .add(axes::polyline(&run, colour, 3.0).set("class", "segment").set("data-part", part.clone()));
        }
        g
    };
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    let side_colour = |side: &str| if side == "right" { NEAR } else { FAR };
    let side_flesh = |side: &str| if side == "right" { NEAR_FLESH } else { FAR_FLESH };
    // Far side first, then the trunk, then the near side.
    for near in [false, true] {
        let wanted = if near { "right" } else { "left" };
        for (side, pts) in s.legs.iter().filter(|(side, _)| *side == wanted) {
            g = limb(g, pts, side_colour(side), side_flesh(side), leg_m, format!("{side}-leg"));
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
                g = limb(g, pts, side_colour(side), side_flesh(side), ARM_THICKNESS_M, format!("{side}-arm"));
            }
            g = limb(g, &s.torso, TRUNK, TRUNK_FLESH, TORSO_DEPTH_M, "torso".into());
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
                g = limb(g, pts, side_colour(side), side_flesh(side), ARM_THICKNESS_M, format!("{side}-arm"));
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
