//! Scales, ticks, axes and the small drawing helpers every picture shares.
//!
//! Pictures are laid out in SVG user units (pixels at 100 % zoom). Every
//! number written into the SVG goes through [`px`] (or [`crate::number`]
//! directly), so one input always gives the same bytes.

use svg::node::element::{Circle, Group, Line, Polyline, Rectangle, Text};

use crate::number::format_trimmed;

/// Decimals of every coordinate written, px: 0.01 px is far below what any
/// screen shows and keeps the files small.
pub const COORD_DECIMALS: usize = 2;

/// The font of every label.
pub const FONT_FAMILY: &str = "DejaVu Sans, Verdana, Arial, Helvetica, sans-serif";

/// Text colour.
pub const INK: &str = "#222222";
/// Secondary text colour (subtitles, tick labels).
pub const MUTED_INK: &str = "#555555";
/// Grid lines.
pub const GRID: &str = "#e3e3e3";

/// A categorical palette that stays distinguishable for most colour-blind
/// readers (Okabe-Ito, with black replaced by dark grey, plus four more).
pub const PALETTE: [&str; 12] = [
    "#0072b2", "#e69f00", "#009e73", "#d55e00", "#cc79a7", "#56b4e9", "#7a5c00", "#444444", "#8e44ad", "#2e8b57",
    "#b22222", "#1f3a93",
];

/// A coordinate or length in px, as SVG text.
pub fn px(v: f64) -> String {
    if v.is_finite() { format_trimmed(v, COORD_DECIMALS) } else { "0".to_string() }
}

/// A linear map from data units to px. A domain of zero width (or one that
/// is not finite) is widened so that the map never divides by zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Data value at `r0`.
    pub d0: f64,
    /// Data value at `r1`.
    pub d1: f64,
    /// Pixel position of `d0`.
    pub r0: f64,
    /// Pixel position of `d1`.
    pub r1: f64,
}

impl Scale {
    /// A scale from the data interval `domain` onto the pixel interval
    /// `range` (either may run backwards, e.g. a y axis growing upwards).
    pub fn new(domain: (f64, f64), range: (f64, f64)) -> Scale {
        let (d0, d1) = sane_interval(domain.0, domain.1);
        Scale { d0, d1, r0: range.0, r1: range.1 }
    }

    /// The pixel position of data value `v`.
    pub fn map(&self, v: f64) -> f64 {
        self.r0 + (v - self.d0) * (self.r1 - self.r0) / (self.d1 - self.d0)
    }

    /// Data units per pixel, always positive.
    pub fn units_per_px(&self) -> f64 {
        let r = (self.r1 - self.r0).abs();
        if r > 0.0 { (self.d1 - self.d0).abs() / r } else { 1.0 }
    }
}

/// An interval with finite ends, lower first, of non-zero width.
fn sane_interval(a: f64, b: f64) -> (f64, f64) {
    let (a, b) = match (a.is_finite(), b.is_finite()) {
        (true, true) => (a.min(b), a.max(b)),
        (true, false) => (a, a + 1.0),
        (false, true) => (b - 1.0, b),
        (false, false) => (0.0, 1.0),
    };
    if b - a > 0.0 && (b - a).is_finite() {
        return (a, b);
    }
    if !(b - a).is_finite() {
        // Wider than f64 can hold: clamp to a range that still maps.
        return (a.max(-1e300), b.min(1e300));
    }
    let pad = if a == 0.0 { 1.0 } else { a.abs() * 0.1 };
    (a - pad, b + pad)
}

/// A step of 1, 2, 2.5 or 5 times a power of ten that cuts `span` into
/// about `target` pieces (at least 1; `span` <= 0 or not finite gives 1).
pub fn nice_step(span: f64, target: usize) -> f64 {
    let (m, e) = nice_parts(span, target);
    times_pow10(m, e)
}

/// The step of [`nice_step`] as a mantissa (1, 2, 2.5 or 5) and a decimal
/// exponent, so that multiples of it can be computed with one rounding.
fn nice_parts(span: f64, target: usize) -> (f64, i32) {
    let target = target.max(1) as f64;
    if !(span.is_finite() && span > 0.0) {
        return (1.0, 0);
    }
    let raw = span / target;
    let mut e = raw.log10().floor() as i32;
    // log10 may be off by one ulp near powers of ten.
    if times_pow10(1.0, e) > raw {
        e -= 1;
    }
    if times_pow10(1.0, e + 1) <= raw {
        e += 1;
    }
    let fraction = raw / times_pow10(1.0, e);
    let m = if fraction <= 1.0 + 1e-9 {
        1.0
    } else if fraction <= 2.0 + 1e-9 {
        2.0
    } else if fraction <= 2.5 + 1e-9 {
        2.5
    } else if fraction <= 5.0 + 1e-9 {
        5.0
    } else {
        return (1.0, e + 1);
    };
    (m, e)
}

/// `x * 10^e`, dividing for negative `e` so that decimal values such as
/// `3 * 10^-1` come out as the double nearest 0.3.
fn times_pow10(x: f64, e: i32) -> f64 {
    let e = e.clamp(-300, 300);
    if e >= 0 { x * 10f64.powi(e) } else { x / 10f64.powi(-e) }
}

/// Ticks inside `[lo, hi]` (ends included within a hair): every multiple of
/// [`nice_step`] for about `target` intervals, each computed with a single
/// rounding so that they print as the decimals they are. At most a few
/// dozen, whatever the input.
pub fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let (lo, hi) = sane_interval(lo, hi);
    let (m, e) = nice_parts(hi - lo, target);
    let step = times_pow10(m, e);
    let eps = step * 1e-9;
    let first = ((lo - eps) / step).ceil();
    let last = ((hi + eps) / step).floor();
    if !(first.is_finite() && last.is_finite()) || last - first > 200.0 {
        return vec![lo, hi];
    }
    let mut out = Vec::new();
    let mut k = first;
    while k <= last {
        let v = times_pow10(k * m, e);
        // No negative zero: `-0 * step` would print as `-0` elsewhere.
        out.push(if v == 0.0 { 0.0 } else { v });
        k += 1.0;
    }
    out
}

/// `[lo, hi]` widened outwards to whole multiples of the [`nice_step`] for
/// about `target` intervals.
pub fn nice_domain(lo: f64, hi: f64, target: usize) -> (f64, f64) {
    let (lo, hi) = sane_interval(lo, hi);
    let (m, e) = nice_parts(hi - lo, target);
    let step = times_pow10(m, e);
    let (a, b) = (times_pow10((lo / step).floor() * m, e), times_pow10((hi / step).ceil() * m, e));
    if a.is_finite() && b.is_finite() && b > a { (a, b) } else { (lo, hi) }
}

/// Decimals that print every multiple of `step` exactly (0.25 -> 2,
/// 0.5 -> 1, 5 -> 0), at most 6.
pub fn decimals_for(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    (0..=6).find(|&d| ((step * 10f64.powi(d as i32)).round() - step * 10f64.powi(d as i32)).abs() < 1e-6).unwrap_or(6)
}

/// A tick label for value `v` printed with `decimals`.
pub fn tick_label(v: f64, decimals: usize) -> String {
    format_trimmed(v, decimals)
}

/// The plot area of a chart, px.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub left: f64,
    pub top: f64,
    pub width: f64,
    pub height: f64,
}

impl Frame {
    pub fn right(&self) -> f64 {
        self.left + self.width
    }

    pub fn bottom(&self) -> f64 {
        self.top + self.height
    }

    /// The plot area as an outlined rectangle.
    pub fn outline(&self) -> Rectangle {
        rect(self.left, self.top, self.width, self.height, "none").set("stroke", "#888888").set("stroke-width", "1")
    }
}

/// One axis: its scale, its tick values and how many decimals they print with.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub scale: Scale,
    pub ticks: Vec<f64>,
    pub decimals: usize,
}

impl Axis {
    /// An axis over exactly `domain` with about `target` ticks.
    pub fn new(domain: (f64, f64), range: (f64, f64), target: usize) -> Axis {
        let scale = Scale::new(domain, range);
        let ticks = ticks(scale.d0, scale.d1, target);
        let decimals = decimals_for(nice_step(scale.d1 - scale.d0, target));
        Axis { scale, ticks, decimals }
    }
}

/// The x axis of `frame`: grid lines, tick marks under the frame with their
/// labels, and `label` centred below them. Tick marks carry
/// `data-axis="x"` and their value in `data-value`.
pub fn x_axis(frame: &Frame, axis: &Axis, label: Option<&str>) -> Group {
    let mut g = Group::new().set("class", "x-axis");
    for &t in &axis.ticks {
        let x = axis.scale.map(t);
        g = g.add(line(x, frame.top, x, frame.bottom(), GRID, 1.0));
    }
    for &t in &axis.ticks {
        let x = axis.scale.map(t);
        let value = tick_label(t, axis.decimals);
        g = g.add(
            line(x, frame.bottom(), x, frame.bottom() + 5.0, "#888888", 1.0)
                .set("class", "tick")
                .set("data-axis", "x")
                .set("data-value", value.clone()),
        );
        g = g.add(text(x, frame.bottom() + 18.0, &value, 12.0, "middle", MUTED_INK));
    }
    if let Some(label) = label {
        g = g.add(text(frame.left + frame.width / 2.0, frame.bottom() + 36.0, label, 13.0, "middle", INK));
    }
    g
}

/// The y axis of `frame`, as [`x_axis`] but on the left, the label turned
/// a quarter left (`data-axis="y"`).
pub fn y_axis(frame: &Frame, axis: &Axis, label: Option<&str>, label_offset: f64) -> Group {
    let mut g = Group::new().set("class", "y-axis");
    for &v in &axis.ticks {
        let y = axis.scale.map(v);
        g = g.add(line(frame.left, y, frame.right(), y, GRID, 1.0));
    }
    for &v in &axis.ticks {
        let y = axis.scale.map(v);
        let value = tick_label(v, axis.decimals);
        g = g.add(
            line(frame.left - 5.0, y, frame.left, y, "#888888", 1.0)
                .set("class", "tick")
                .set("data-axis", "y")
                .set("data-value", value.clone()),
        );
        g = g.add(text(frame.left - 8.0, y + 4.0, &value, 12.0, "end", MUTED_INK));
    }
    if let Some(label) = label {
        let (x, y) = (frame.left - label_offset, frame.top + frame.height / 2.0);
        g = g.add(
            text(0.0, 0.0, label, 13.0, "middle", INK)
                .set("transform", format!("translate({},{}) rotate(-90)", px(x), px(y))),
        );
    }
    g
}

/// A straight line.
pub fn line(x1: f64, y1: f64, x2: f64, y2: f64, stroke: &str, width: f64) -> Line {
    Line::new()
        .set("x1", px(x1))
        .set("y1", px(y1))
        .set("x2", px(x2))
        .set("y2", px(y2))
        .set("stroke", stroke)
        .set("stroke-width", px(width))
}

/// A rectangle; a negative width or height is drawn from the other corner.
pub fn rect(x: f64, y: f64, width: f64, height: f64, fill: &str) -> Rectangle {
    let (x, width) = if width < 0.0 { (x + width, -width) } else { (x, width) };
    let (y, height) = if height < 0.0 { (y + height, -height) } else { (y, height) };
    Rectangle::new().set("x", px(x)).set("y", px(y)).set("width", px(width)).set("height", px(height)).set("fill", fill)
}

/// A circle.
pub fn circle(cx: f64, cy: f64, r: f64, fill: &str) -> Circle {
    Circle::new().set("cx", px(cx)).set("cy", px(cy)).set("r", px(r)).set("fill", fill)
}

/// A text label at (`x`, `y`) (the baseline), `size` px, anchored `start`,
/// `middle` or `end`.
pub fn text(x: f64, y: f64, content: &str, size: f64, anchor: &str, fill: &str) -> Text {
    let mut t = Text::new(content).set("x", px(x)).set("y", px(y)).set("font-size", px(size)).set("fill", fill);
    if anchor != "start" {
        t = t.set("text-anchor", anchor);
    }
    t
}

/// About how wide `content` is at `size` px in the label font (an estimate
/// from average glyph widths, for layout decisions only).
pub fn text_width(content: &str, size: f64) -> f64 {
    content.chars().count() as f64 * size * 0.6
}

/// Breaks `content` into lines of at most `max_px` wide at `size` px, at
/// spaces (a word wider than the line gets a line of its own).
pub fn wrap(content: &str, size: f64, max_px: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut current = String::new();
    for word in content.split_whitespace() {
        let candidate = if current.is_empty() { word.to_string() } else { format!("{current} {word}") };
        if text_width(&candidate, size) > max_px && !current.is_empty() {
            lines.push(std::mem::replace(&mut current, word.to_string()));
        } else {
            current = candidate;
        }
    }
    if !current.is_empty() {
        lines.push(current);
    }
    lines
}

/// `points="x,y x,y ..."` text of a polyline.
pub fn points_attr(points: &[(f64, f64)]) -> String {
    let mut out = String::with_capacity(points.len() * 14);
    for (i, &(x, y)) in points.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        out.push_str(&px(x));
        out.push(',');
        out.push_str(&px(y));
    }
    out
}

/// An unfilled polyline through `points`.
pub fn polyline(points: &[(f64, f64)], stroke: &str, width: f64) -> Polyline {
    Polyline::new()
        .set("points", points_attr(points))
        .set("fill", "none")
        .set("stroke", stroke)
        .set("stroke-width", px(width))
        .set("stroke-linejoin", "round")
        .set("stroke-linecap", "round")
}

/// Splits a sequence of points into runs of finite points (a non-finite
/// point breaks the line).
pub fn finite_runs(points: impl IntoIterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for p in points {
        if p.0.is_finite() && p.1.is_finite() {
            runs.last_mut().expect("never empty").push(p);
        } else if !runs.last().expect("never empty").is_empty() {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// Drops the points of a polyline that lie within `tolerance` px of the
/// simplified line (Ramer-Douglas-Peucker, without recursion): the result
/// never strays further than `tolerance` from any input point.
pub fn simplify(points: &[(f64, f64)], tolerance: f64) -> Vec<(f64, f64)> {
    let n = points.len();
    if n < 3 {
        return points.to_vec();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (mut worst, mut at) = (-1.0, a);
        for i in a + 1..b {
            let d = segment_distance(points[i], points[a], points[b]);
            if d > worst {
                worst = d;
                at = i;
            }
        }
        if worst > tolerance {
            keep[at] = true;
            stack.push((a, at));
            stack.push((at, b));
        }
    }
    points.iter().zip(keep).filter(|(_, k)| *k).map(|(p, _)| *p).collect()
}

/// Distance from `p` to the segment `a`-`b`, px.
pub fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (ex, ey) = (b.0 - a.0, b.1 - a.1);
    let len2 = ex * ex + ey * ey;
    let u = if len2 > 0.0 { (((p.0 - a.0) * ex + (p.1 - a.1) * ey) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p.0 - (a.0 + u * ex)).hypot(p.1 - (a.1 + u * ey))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_map_data_to_pixels() {
        let s = Scale::new((0.0, 4.0), (100.0, 500.0));
        assert_eq!(s.map(0.0), 100.0);
        assert_eq!(s.map(1.0), 200.0);
        assert_eq!(s.units_per_px(), 0.01);
        // A y axis grows upwards: larger values map to smaller px.
        let y = Scale::new((-5.0, 15.0), (300.0, 100.0));
        assert_eq!(y.map(-5.0), 300.0);
        assert_eq!(y.map(5.0), 200.0);
        assert!(y.map(15.0) < y.map(10.0));
    }

    #[test]
    fn degenerate_domains_are_widened() {
        let s = Scale::new((3.0, 3.0), (0.0, 100.0));
        assert!(s.d0 < 3.0 && s.d1 > 3.0, "{s:?}");
        assert!(s.map(3.0).is_finite());
        let z = Scale::new((0.0, 0.0), (0.0, 100.0));
        assert_eq!((z.d0, z.d1), (-1.0, 1.0));
        let nan = Scale::new((f64::NAN, f64::INFINITY), (0.0, 10.0));
        assert_eq!((nan.d0, nan.d1), (0.0, 1.0));
        let reversed = Scale::new((2.0, 1.0), (0.0, 10.0));
        assert_eq!((reversed.d0, reversed.d1), (1.0, 2.0));
        let huge = Scale::new((-f64::MAX, f64::MAX), (0.0, 10.0));
        assert!(huge.map(0.0).is_finite(), "{huge:?}");
    }

    #[test]
    fn nice_steps_are_one_two_two_and_a_half_or_five() {
        assert_eq!(nice_step(4.6, 10), 0.5);
        assert_eq!(nice_step(100.0, 5), 20.0);
        assert_eq!(nice_step(1.0, 4), 0.25);
        assert_eq!(nice_step(7.0, 7), 1.0);
        assert_eq!(nice_step(0.03, 5), 0.01);
        assert_eq!(nice_step(0.0, 5), 1.0);
        assert_eq!(nice_step(f64::NAN, 5), 1.0);
        assert_eq!(nice_step(1.0, 0), 1.0, "a target of 0 counts as 1");
    }

    #[test]
    fn ticks_are_exact_multiples_inside_the_interval() {
        assert_eq!(ticks(0.0, 4.6, 10), vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5]);
        assert_eq!(ticks(-7.0, 13.0, 4), vec![-5.0, 0.0, 5.0, 10.0]);
        let t = ticks(-0.3, 0.3, 6);
        assert_eq!(t, vec![-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3], "the ends are included");
        assert!(t.iter().all(|v| v.to_bits() != (-0.0f64).to_bits()));
        assert!(ticks(0.0, 1e300, 5).len() <= 12);
        assert!(!ticks(f64::NAN, f64::NAN, 5).is_empty());
    }

    #[test]
    fn nice_domains_contain_the_data() {
        assert_eq!(nice_domain(-6.4, 12.2, 5), (-10.0, 15.0));
        assert_eq!(nice_domain(0.0, 90.0, 4), (0.0, 100.0));
        let (a, b) = nice_domain(5.0, 5.0, 4);
        assert!(a <= 5.0 && b >= 5.0 && b > a);
    }

    #[test]
    fn decimals_print_every_tick() {
        assert_eq!(decimals_for(0.25), 2);
        assert_eq!(decimals_for(0.5), 1);
        assert_eq!(decimals_for(5.0), 0);
        assert_eq!(decimals_for(0.001), 3);
        assert_eq!(tick_label(-2.5, decimals_for(2.5)), "-2.5");
        assert_eq!(tick_label(1.0, 1), "1");
    }

    #[test]
    fn simplify_keeps_corners_and_drops_straight_runs() {
        let straight: Vec<(f64, f64)> = (0..50).map(|i| (f64::from(i), 2.0 * f64::from(i))).collect();
        assert_eq!(simplify(&straight, 0.1), vec![(0.0, 0.0), (49.0, 98.0)]);
        let corner = vec![(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (2.0, 2.0)];
        assert_eq!(simplify(&corner, 0.1), vec![(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)]);
        // A curve: no input point is further than the tolerance from the output.
        let curve: Vec<(f64, f64)> = (0..200).map(|i| (f64::from(i), (f64::from(i) / 20.0).sin() * 50.0)).collect();
        let simple = simplify(&curve, 0.25);
        assert!(simple.len() < curve.len() / 2, "{} points left", simple.len());
        for &p in &curve {
            let d = simple.windows(2).map(|w| segment_distance(p, w[0], w[1])).fold(f64::INFINITY, f64::min);
            assert!(d <= 0.25 + 1e-12, "{p:?} is {d} px away");
        }
    }

    #[test]
    fn runs_break_at_non_finite_points() {
        let runs = finite_runs([(0.0, 0.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 3.0), (f64::INFINITY, 0.0)]);
        assert_eq!(runs, vec![vec![(0.0, 0.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    #[test]
    fn wrapping_breaks_at_spaces() {
        let lines = wrap("the CoP gets 3.1 mm outside the support polygon", 10.0, 120.0);
        assert!(lines.len() > 1);
        assert!(lines.iter().all(|l| text_width(l, 10.0) <= 120.0));
        assert_eq!(lines.join(" "), "the CoP gets 3.1 mm outside the support polygon");
        assert_eq!(wrap("", 10.0, 100.0), Vec::<String>::new());
    }

    #[test]
    fn coordinates_print_short_and_stable() {
        assert_eq!(px(12.0), "12");
        assert_eq!(px(12.345), "12.35");
        assert_eq!(px(-0.001), "0");
        assert_eq!(px(f64::NAN), "0");
        assert_eq!(points_attr(&[(1.0, 2.5), (3.25, -4.0)]), "1,2.5 3.25,-4");
    }
}
