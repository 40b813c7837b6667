//! The joint-curves picture: every driven joint's angle over time.
//!
//! Small multiples, two per row: left leg, right leg, left arm, right arm,
//! head, then the hands (opening ratio 0-1 instead of degrees) and any joint
//! the grouping does not know. Inside a group each joint keeps its colour
//! across sides (LKneePitch and RKneePitch share one), the legend is on the
//! right, keyframes are dots, and the plan's phases are shaded bands with
//! their names.

use svg::node::element::Group;

use super::axes::{self, Axis, Frame, INK, MUTED_INK, PALETTE, text};
use super::{Panel, PlotData, WIDTH, phase_bands, titles};
use crate::timeline::{Curve, CurveUnit};

/// Which small multiple a curve goes to, in drawing order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum JointGroup {
    LeftLeg,
    RightLeg,
    LeftArm,
    RightArm,
    Head,
    Hands,
    Other,
}

impl JointGroup {
    /// The small multiple's title.
    pub fn title(self) -> &'static str {
        match self {
            JointGroup::LeftLeg => "Left leg",
            JointGroup::RightLeg => "Right leg",
            JointGroup::LeftArm => "Left arm",
            JointGroup::RightArm => "Right arm",
            JointGroup::Head => "Head",
            JointGroup::Hands => "Hands (opening ratio)",
            JointGroup::Other => "Other joints",
        }
    }
}

/// The NAOqi joints in chain order, without their side letter: the order
/// (and so the colour) of a joint inside its group.
const CHAIN_ORDER: [&str; 14] = [
    "HipYawPitch",
    "HipRoll",
    "HipPitch",
    "KneePitch",
    "AnklePitch",
    "AnkleRoll",
    "ShoulderPitch",
    "ShoulderRoll",
    "ElbowYaw",
    "ElbowRoll",
    "WristYaw",
    "Hand",
    "HeadYaw",
    "HeadPitch",
];

/// The joint name without a leading `L`/`R` side letter, and the side.
fn side_and_base(joint: &str) -> (Option<char>, &str) {
    let mut chars = joint.chars();
    match (chars.next(), chars.next()) {
        (Some(c @ ('L' | 'R')), Some(next)) if next.is_ascii_uppercase() => (Some(c), &joint[1..]),
        _ => (None, joint),
    }
}

/// The small multiple a curve belongs to.
pub fn group_of(curve: &Curve) -> JointGroup {
    if curve.unit == CurveUnit::Ratio {
        return JointGroup::Hands;
    }
    let (side, base) = side_and_base(&curve.joint);
    let leg = ["Hip", "Knee", "Ankle"].iter().any(|p| base.starts_with(p));
    let arm = ["Shoulder", "Elbow", "Wrist", "Hand"].iter().any(|p| base.starts_with(p));
    match (side, leg, arm) {
        (None, _, _) if curve.joint.starts_with("Head") => JointGroup::Head,
        (Some('L'), true, _) => JointGroup::LeftLeg,
        (Some('R'), true, _) => JointGroup::RightLeg,
        (Some('L'), _, true) => JointGroup::LeftArm,
        (Some('R'), _, true) => JointGroup::RightArm,
        _ => JointGroup::Other,
    }
}

/// The curves drawn (unmuted), grouped, each group in chain order.
pub fn grouped(curves: &[Curve]) -> Vec<(JointGroup, Vec<&Curve>)> {
    let mut groups: Vec<(JointGroup, Vec<&Curve>)> = Vec::new();
    for c in curves.iter().filter(|c| !c.muted) {
        let g = group_of(c);
        match groups.iter_mut().find(|(k, _)| *k == g) {
            Some((_, list)) => list.push(c),
            None => groups.push((g, vec![c])),
        }
    }
    groups.sort_by_key(|(g, _)| *g);
    for (_, list) in &mut groups {
        list.sort_by(|a, b| {
            let rank = |c: &Curve| {
                let (side, base) = side_and_base(&c.joint);
                (CHAIN_ORDER.iter().position(|n| *n == base).unwrap_or(CHAIN_ORDER.len()), side, c.joint.clone())
            };
            rank(a).cmp(&rank(b))
        });
    }
    groups
}

/// A curve's value in the picture's unit: degrees, or the ratio itself.
fn display_value(curve: &Curve, v: f64) -> f64 {
    match curve.unit {
        CurveUnit::Radian => v.to_degrees(),
        CurveUnit::Ratio => v,
    }
}

/// Height of one small multiple, px: its title, plot area, ticks and the
/// time label.
const CELL_HEIGHT: f64 = 212.0;
/// Height of a small multiple's plot area, px.
const PLOT_HEIGHT: f64 = 140.0;
/// Width of the legend to the right of each plot area, px.
const LEGEND_WIDTH: f64 = 132.0;
/// Pixels between successive samples of a drawn curve.
const SAMPLE_PX: f64 = 1.5;
/// How far, px, a simplified curve may stray from its samples.
const SIMPLIFY_PX: f64 = 0.1;

/// The picture.
pub(crate) fn panel(data: &PlotData<'_>) -> Panel {
    let muted = data.timeline.curves.iter().filter(|c| c.muted).count();
    let mut subtitle = vec![
        "Each driven joint's angle (degrees; the hands' opening 0-1) over time, as ALMotion interpolates the keys; \
         dots are keyframes."
            .to_string(),
    ];
    subtitle.push(if data.phases.is_empty() {
        "Phases unknown (a motion read from a file has no plan).".to_string()
    } else {
        "Shaded bands: the plan's phases.".to_string()
    });
    if muted > 0 {
        subtitle.push(format!("{muted} muted curve(s) are not drawn."));
    }
    let (head, top) = titles("Joint angles", &subtitle);
    let mut g = Group::new().set("class", "panel").set("data-panel", "curves").add(head);
    let groups = grouped(&data.timeline.curves);
    if groups.is_empty() {
        g = g.add(text(20.0, top + 24.0, "The motion drives no joint.", 14.0, "start", INK));
        return Panel { group: g, height: top + 48.0 };
    }
    let time = data.time_domain();
    let column_width = (WIDTH - 20.0) / 2.0;
    for (i, (group, curves)) in groups.iter().enumerate() {
        let (col, row) = (i % 2, i / 2);
        let x = 10.0 + column_width * col as f64;
        let y = top + CELL_HEIGHT * row as f64;
        g = g.add(cell(data, *group, curves, time, x, y, column_width));
    }
    let rows = groups.len().div_ceil(2);
    Panel { group: g, height: top + CELL_HEIGHT * rows as f64 + 8.0 }
}

/// One small multiple at (`x`, `y`), `width` px wide.
fn cell(
    data: &PlotData<'_>,
    group: JointGroup,
    curves: &[&Curve],
    time: (f64, f64),
    x: f64,
    y: f64,
    width: f64,
) -> Group {
    let frame = Frame { left: x + 64.0, top: y + 26.0, width: width - 64.0 - LEGEND_WIDTH - 8.0, height: PLOT_HEIGHT };
    let t_axis = Axis::new(time, (frame.left, frame.right()), 8);
    // Sample every curve once; the samples set the value axis too.
    let step_s = t_axis.scale.units_per_px() * SAMPLE_PX;
    let samples: Vec<Vec<(f64, f64)>> = curves.iter().map(|c| sample_curve(c, time, step_s)).collect();
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (curve, s) in curves.iter().zip(&samples) {
        let keys = curve.keys.iter().map(|k| display_value(curve, k.value));
        for v in s.iter().map(|p| p.1).chain(keys).filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let ratio = group == JointGroup::Hands;
    if ratio {
        lo = lo.min(0.0);
        hi = hi.max(1.0);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (-1.0, 1.0);
    }
    if hi - lo < if ratio { 0.1 } else { 10.0 } {
        // A flat group: give it a span that shows it is flat.
        let mid = 0.5 * (lo + hi);
        let half = if ratio { 0.05 } else { 5.0 };
        (lo, hi) = (mid - half, mid + half);
    }
    let domain = axes::nice_domain(lo, hi, 5);
    let v_axis = Axis::new(domain, (frame.bottom(), frame.top), 5);
    let mut g = Group::new().set("class", "multiple").set("data-group", group.title());
    g = g.add(text(frame.left, y + 16.0, group.title(), 13.0, "start", INK).set("font-weight", "bold"));
    g = g.add(phase_bands(&frame, &t_axis.scale, &data.phases, true));
    g = g.add(axes::x_axis(&frame, &t_axis, Some("time (s)")));
    let label = if ratio { "opening (0-1)" } else { "angle (deg)" };
    g = g.add(axes::y_axis(&frame, &v_axis, Some(label), 50.0));
    if !ratio && domain.0 < 0.0 && domain.1 > 0.0 {
        let zero = v_axis.scale.map(0.0);
        g = g.add(axes::line(frame.left, zero, frame.right(), zero, "#bdbdbd", 1.0));
    }
    g = g.add(frame.outline());
    let to_px = |(t, v): (f64, f64)| (t_axis.scale.map(t), v_axis.scale.map(v));
    for (i, (curve, s)) in curves.iter().zip(&samples).enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let mut cg = Group::new().set("class", "curve").set("data-joint", curve.joint.clone());
        for run in axes::finite_runs(s.iter().map(|&p| to_px(p))) {
            cg = cg.add(
                axes::polyline(&axes::simplify(&run, SIMPLIFY_PX), colour, 1.6)
                    .set("class", "joint-curve")
                    .set("data-joint", curve.joint.clone()),
            );
        }
        for k in &curve.keys {
            let (px_t, px_v) = to_px((k.time_s, display_value(curve, k.value)));
            if px_t.is_finite() && px_v.is_finite() {
                cg = cg.add(axes::circle(px_t, px_v, 2.4, colour).set("class", "key"));
            }
        }
        g = g.add(cg);
    }
    g.add(legend(curves, frame.right() + 12.0, frame.top + 4.0, frame.height))
}

/// A curve's (time s, display value) samples across `time`, every `step_s`
/// plus at every key (so peaks at keys are exact). An empty curve has none.
pub fn sample_curve(curve: &Curve, time: (f64, f64), step_s: f64) -> Vec<(f64, f64)> {
    if curve.keys.is_empty() {
        return Vec::new();
    }
    let span = time.1 - time.0;
    let n = if step_s > 0.0 && span > 0.0 { ((span / step_s).ceil() as usize).clamp(1, 20_000) } else { 1 };
    let mut times: Vec<f64> = (0..=n).map(|i| time.0 + span * i as f64 / n as f64).collect();
    times.extend(curve.keys.iter().map(|k| k.time_s).filter(|t| t.is_finite() && *t >= time.0 && *t <= time.1));
    times.sort_by(f64::total_cmp);
    times.dedup();
    times.into_iter().map(|t| (t, display_value(curve, curve.evaluate(t)))).collect()
}

/// The legend: a coloured swatch and the joint name per curve, as many as
/// fit in `height` px (then "+N more").
fn legend(curves: &[&Curve], x: f64, y: f64, height: f64) -> Group {
    const ROW: f64 = 16.0;
    let fit = ((height / ROW).floor() as usize).max(1);
    let shown = if curves.len() > fit { fit - 1 } else { curves.len() };
    let mut g = Group::new().set("class", "legend");
    for (i, curve) in curves.iter().take(shown).enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let row_y = y + ROW * i as f64 + 8.0;
        g = g.add(axes::line(x, row_y, x + 18.0, row_y, colour, 2.5));
        g = g.add(axes::circle(x + 9.0, row_y, 2.4, colour));
        let name = if curve.keys.is_empty() { format!("{} (no keys)", curve.joint) } else { curve.joint.clone() };
        g = g.add(text(x + 24.0, row_y + 4.0, &name, 11.5, "start", INK));
    }
    if shown < curves.len() {
        let row_y = y + ROW * shown as f64 + 8.0;
        g = g.add(text(x + 24.0, row_y + 4.0, &format!("+{} more", curves.len() - shown), 11.5, "start", MUTED_INK));
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeline::{Handle, Interpolation, Key};

    fn curve(joint: &str, unit: CurveUnit) -> Curve {
        let key = |t: f64, v: f64| Key {
            time_s: t,
            value: v,
            left: Handle::flat(Interpolation::Linear, 0.0),
            right: Handle::flat(Interpolation::Linear, 0.0),
        };
        Curve { joint: joint.into(), unit, muted: false, keys: vec![key(1.0, 0.0), key(2.0, 1.0)] }
    }

    #[test]
    fn joints_go_to_their_limb() {
        let g = |name: &str| group_of(&curve(name, CurveUnit::Radian));
        assert_eq!(g("LKneePitch"), JointGroup::LeftLeg);
        assert_eq!(g("RHipYawPitch"), JointGroup::RightLeg);
        assert_eq!(g("LElbowRoll"), JointGroup::LeftArm);
        assert_eq!(g("RWristYaw"), JointGroup::RightArm);
        assert_eq!(g("HeadPitch"), JointGroup::Head);
        assert_eq!(g("Tail"), JointGroup::Other);
        assert_eq!(g("L"), JointGroup::Other);
        assert_eq!(g("Lx"), JointGroup::Other, "a lower-case letter after L is no side");
        assert_eq!(group_of(&curve("LHand", CurveUnit::Ratio)), JointGroup::Hands);
    }

    #[test]
    fn groups_follow_the_chain_and_skip_muted_curves() {
        let mut muted = curve("LHipRoll", CurveUnit::Radian);
        muted.muted = true;
        let curves = vec![
            curve("LAnklePitch", CurveUnit::Radian),
            curve("HeadYaw", CurveUnit::Radian),
            curve("LHipPitch", CurveUnit::Radian),
            muted,
            curve("LKneePitch", CurveUnit::Radian),
        ];
        let groups = grouped(&curves);
        let names: Vec<(JointGroup, Vec<&str>)> =
            groups.iter().map(|(g, c)| (*g, c.iter().map(|c| c.joint.as_str()).collect())).collect();
        assert_eq!(
            names,
            vec![
                (JointGroup::LeftLeg, vec!["LHipPitch", "LKneePitch", "LAnklePitch"]),
                (JointGroup::Head, vec!["HeadYaw"])
            ]
        );
    }

    #[test]
    fn samples_hit_every_key_and_hold_outside() {
        let c = curve("HeadYaw", CurveUnit::Radian);
        let s = sample_curve(&c, (0.0, 3.0), 0.7);
        assert_eq!(s.first(), Some(&(0.0, 0.0)));
        assert!(s.contains(&(1.0, 0.0)) && s.contains(&(2.0, 1f64.to_degrees())), "{s:?}");
        assert!(s.windows(2).all(|w| w[0].0 < w[1].0), "strictly increasing times");
        assert_eq!(s.last().map(|p| p.1), Some(1f64.to_degrees()));
        let mut empty = c.clone();
        empty.keys.clear();
        assert!(sample_curve(&empty, (0.0, 3.0), 0.1).is_empty());
        assert!(!sample_curve(&c, (0.0, 3.0), 0.0).is_empty(), "a zero step still samples the ends");
    }
}
