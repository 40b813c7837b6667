//! The timeline: stsc's one intermediate representation of a motion.
//!
//! Every front end (the compiler's sampling stage, and the readers of
//! Choregraphe, Webots and pose files) produces a [`Timeline`]; every back end
//! (the emitters) and every analysis (stability check, plots, simulation)
//! consumes one. It is exactly what ALMotion's `angleInterpolationBezier`
//! takes: per joint, keys with a time in seconds, a value in radians (a 0..1
//! opening ratio for the hands) and two Bezier handles.
//!
//! [`Curve::evaluate`] follows ALMath's `ALInterpolationBezier` (the public
//! 2011 source; formats.md §3.2): the segment from key A to key B is a cubic
//! Bezier curve in the (time, value) plane with control points
//! `P0 = (0, vA)`, `P1 = P0 + A.right`, `P2 = P3 + B.left`, `P3 = (d, vB)`;
//! a time is turned into the curve parameter by solving the time cubic
//! `x(s) = t`, and the value is `y(s)`.

use serde::Serialize;

/// ALMath's interpolation type of a handle (`AL::Math::Interpolation`,
/// formats.md §2.4). The numeric values are those written in Python exports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// 0: hold the key's value until the next key, then jump.
    Constant,
    /// 1: the handle is ignored (its control point sits on the key).
    Linear,
    /// 2: an explicit Bezier handle.
    Bezier,
    /// 3: a handle computed by Choregraphe's automatic-tangent rule.
    BezierAuto,
}

impl Interpolation {
    /// The type code used by `angleInterpolationBezier` (0-3).
    pub fn code(self) -> u8 {
        match self {
            Interpolation::Constant => 0,
            Interpolation::Linear => 1,
            Interpolation::Bezier => 2,
            Interpolation::BezierAuto => 3,
        }
    }

    /// The type for a code read from a file, if it is one of 0-3.
    pub fn from_code(code: i64) -> Option<Interpolation> {
        match code {
            0 => Some(Interpolation::Constant),
            1 => Some(Interpolation::Linear),
            2 => Some(Interpolation::Bezier),
            3 => Some(Interpolation::BezierAuto),
            _ => None,
        }
    }
}

/// One Bezier handle, relative to its key.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Handle {
    pub interpolation: Interpolation,
    /// Time offset from the key, seconds: <= 0 on the left, >= 0 on the right.
    pub dt_s: f64,
    /// Value offset from the key, in the curve's unit (radians or ratio).
    pub dv: f64,
}

impl Handle {
    /// A flat handle of length `dt_s`.
    pub fn flat(interpolation: Interpolation, dt_s: f64) -> Handle {
        Handle { interpolation, dt_s, dv: 0.0 }
    }
}

/// One key of a curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Key {
    /// Seconds from the start of the motion (ALMotion time).
    pub time_s: f64,
    /// Radians, or the 0..1 opening ratio for [`CurveUnit::Ratio`] curves.
    pub value: f64,
    /// Shapes the segment that ends at this key.
    pub left: Handle,
    /// Shapes the segment that starts at this key.
    pub right: Handle,
}

/// What a curve's values mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum CurveUnit {
    /// A joint angle in radians (degrees in `.xar`).
    Radian,
    /// The hands' opening ratio, 0 closed to 1 open.
    Ratio,
}

/// All keys of one joint.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Curve {
    /// NAOqi joint name, e.g. `LKneePitch`.
    pub joint: String,
    pub unit: CurveUnit,
    /// A muted curve is kept in the model but never played (`.xar` `mute="1"`).
    pub muted: bool,
    /// Keys in strictly increasing time.
    pub keys: Vec<Key>,
}

/// A whole-body motion: one curve per driven joint.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Timeline {
    /// Frame rate of the timeline's grid, frames per second (Choregraphe's
    /// default is 25). Keys of stsc's own timelines lie on this grid.
    pub fps: u32,
    /// The frame that plays at time 0 (`start_frame` of a `.xar` Timeline);
    /// a key at frame `f` has time `(f - start_frame) / fps`.
    pub start_frame: u32,
    pub curves: Vec<Curve>,
}

impl Timeline {
    /// The curve of `joint`, if the timeline drives it.
    pub fn curve(&self, joint: &str) -> Option<&Curve> {
        self.curves.iter().find(|c| c.joint == joint)
    }

    /// Time of the last key of any unmuted curve, seconds (0 when empty).
    pub fn duration_s(&self) -> f64 {
        self.curves.iter().filter(|c| !c.muted).filter_map(|c| c.keys.last()).map(|k| k.time_s).fold(0.0, f64::max)
    }

    /// Sorts the curves by joint name, the order Choregraphe 2.x writes.
    pub fn sort_curves(&mut self) {
        self.curves.sort_by(|a, b| a.joint.cmp(&b.joint));
    }

    /// The frame a time falls on, rounded to the nearest frame.
    pub fn frame_of(&self, time_s: f64) -> i64 {
        (time_s * f64::from(self.fps)).round() as i64 + i64::from(self.start_frame)
    }
}

/// The evaluated point of a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Radians (or ratio).
    pub value: f64,
    /// Rate of change, radians (or ratio) per second.
    pub slope_per_s: f64,
}

/// The extremes of what a curve plays: see [`Curve::extrema`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extrema {
    /// The smallest value the curve takes, radians (or ratio).
    pub min: f64,
    /// The largest value the curve takes, radians (or ratio).
    pub max: f64,
    /// The largest speed `|dvalue/dt|`, radians (or ratio) per second;
    /// infinite when the time axis of a segment stalls or turns back (a
    /// LINEAR handle facing a Bezier one, crossed handles), where the speed
    /// has no closed form here.
    pub speed_per_s: f64,
}

impl Curve {
    /// The curve's value at `time_s`, as ALMotion plays it. Before the first
    /// key the first value holds (ALMotion would interpolate from wherever
    /// the joint was), after the last key the last value holds. An empty
    /// curve evaluates to 0.
    pub fn evaluate(&self, time_s: f64) -> f64 {
        match self.inside(time_s) {
            Ok(i) => segment_value(&self.keys[i], &self.keys[i + 1], time_s - self.keys[i].time_s),
            Err(held) => held,
        }
    }

    /// Value and slope at `time_s` (see [`Curve::evaluate`]).
    pub fn sample(&self, time_s: f64) -> Sample {
        match self.inside(time_s) {
            Ok(i) => segment_sample(&self.keys[i], &self.keys[i + 1], time_s - self.keys[i].time_s),
            Err(held) => Sample { value: held, slope_per_s: 0.0 },
        }
    }

    /// The smallest and largest value and the largest speed of the curve as
    /// [`Curve::sample`] and [`CurveSampler`] play it, found per segment in
    /// closed form instead of by sampling: the value of a segment's Bezier
    /// `y(s)` is extreme where `y'(s)` vanishes, its slope `y'(s)/x'(s)`
    /// where `y''x' - y'x''` does, a quadratic in `s` each. The values held
    /// before the first key and after the last count (speed 0 there).
    /// `None` for a curve without keys. Dense sampling converges to these
    /// from inside, up to rounding (a few ulps).
    pub fn extrema(&self) -> Option<Extrema> {
        let first = self.keys.first()?;
        let mut e = Extrema { min: first.value, max: first.value, speed_per_s: 0.0 };
        for k in &self.keys {
            e.min = e.min.min(k.value);
            e.max = e.max.max(k.value);
        }
        for w in self.keys.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let d = b.time_s - a.time_s;
            if d <= 0.0 {
                continue;
            }
            let Some(bezier) = SegmentBezier::new(a, b) else { continue }; // constant: holds a's value
            if a.right.interpolation == Interpolation::Linear && b.left.interpolation == Interpolation::Linear {
                e.speed_per_s = e.speed_per_s.max(((b.value - a.value) / d).abs());
                continue;
            }
            // y'(s) = A s² + B s + C and x'(s) = D s² + E s + F.
            let [y0, y1, y2, y3] = bezier.y;
            let (p, q, r) = (y1 - y0, y2 - y1, y3 - y2);
            let (ya, yb, yc) = (3.0 * (p - 2.0 * q + r), 6.0 * (q - p), 3.0 * p);
            let (xd, xe, xf) = (3.0 * bezier.cx, 2.0 * bezier.bx, bezier.ax);
            for s in quadratic_roots(ya, yb, yc).into_iter().flatten().filter(|s| *s > 0.0 && *s < 1.0) {
                let v = bezier.value(s);
                e.min = e.min.min(v);
                e.max = e.max.max(v);
            }
            let dx = |s: f64| (xd * s + xe) * s + xf;
            let vertex = if xd != 0.0 { -xe / (2.0 * xd) } else { 0.0 };
            let slowest = [0.0, 1.0, vertex.clamp(0.0, 1.0)].into_iter().map(dx).fold(f64::INFINITY, f64::min);
            if slowest <= f64::EPSILON * d.max(1.0) {
                e.speed_per_s = f64::INFINITY;
                continue;
            }
            let speed = |s: f64| (((ya * s + yb) * s + yc) / dx(s)).abs();
            let turns = quadratic_roots(ya * xe - yb * xd, 2.0 * (ya * xf - yc * xd), yb * xf - yc * xe);
            let fastest = [Some(0.0), Some(1.0)]
                .into_iter()
                .chain(turns)
                .flatten()
                .filter(|s| (0.0..=1.0).contains(s))
                .map(speed)
                .fold(0.0, f64::max);
            e.speed_per_s = e.speed_per_s.max(fastest);
        }
        Some(e)
    }

    /// The segment strictly inside which `time_s` falls, or the value held
    /// there: the first key's before (and at) it, the last key's after, 0
    /// for an empty curve.
    fn inside(&self, time_s: f64) -> Result<usize, f64> {
        let (Some(first), Some(last)) = (self.keys.first(), self.keys.last()) else { return Err(0.0) };
        if time_s <= first.time_s {
            return Err(first.value);
        }
        if time_s >= last.time_s {
            return Err(last.value);
        }
        // The segment `i` with `keys[i].time_s <= time_s < keys[i + 1].time_s`.
        // Keys are usually evenly spaced (a frame grid), so a guess from the
        // mean spacing lands on it or next to it; a few steps, then a binary
        // search for unevenly spaced keys.
        let keys = &self.keys;
        let last_segment = keys.len() - 2;
        let fraction = (time_s - first.time_s) / (last.time_s - first.time_s);
        let mut i = ((fraction * (last_segment + 1) as f64) as usize).min(last_segment);
        for _ in 0..3 {
            if keys[i].time_s > time_s {
                i -= 1; // keys[0] is before `time_s`, so i > 0 here
            } else if keys[i + 1].time_s <= time_s {
                i += 1; // the last key is after `time_s`, so i + 1 <= last_segment
            } else {
                return Ok(i);
            }
        }
        // The first key strictly after `time_s`; the segment ends there.
        let after = keys.partition_point(|k| k.time_s <= time_s);
        Ok(after.clamp(1, keys.len() - 1) - 1)
    }

    /// Replaces every handle by Choregraphe's automatic tangent
    /// (formats.md §2.6), computed in frames at `fps`, and types it
    /// [`Interpolation::BezierAuto`]. With `virtual_frame_zero`, the first
    /// key's left handle reaches back to frame 0 as Choregraphe's exporter
    /// does (`start_frame` is the frame at time 0); otherwise it has zero
    /// length, as the runtime builds it. Computed in double precision.
    pub fn rebuild_auto_handles(&mut self, fps: u32, start_frame: u32, virtual_frame_zero: bool) {
        self.auto_handles(fps, start_frame, virtual_frame_zero, None);
    }

    /// [`Curve::rebuild_auto_handles`] as Choregraphe's exporter computes it:
    /// with the exporter's virtual frame-0 neighbour and in single precision,
    /// on the values in the file's unit (`unit_scale` turns them into the
    /// curve's: π/180 for degrees, 1 for ratios). Converting a `.xar` this
    /// way reproduces the handles Choregraphe exports, to the printed digit.
    pub fn rebuild_auto_handles_as_choregraphe(&mut self, fps: u32, start_frame: u32, unit_scale: f64) {
        self.auto_handles(fps, start_frame, true, Some(unit_scale));
    }

    fn auto_handles(&mut self, fps: u32, start_frame: u32, virtual_frame_zero: bool, single: Option<f64>) {
        // Every intermediate result rounded to f32 in single mode: the same
        // result as f32 arithmetic, since f64 holds any f32 sum, product or
        // quotient before rounding.
        let r = |x: f64| if single.is_some() { crate::number::f32_round(x) } else { x };
        let scale = single.map_or(1.0, r);
        let fps = r(f64::from(fps));
        // Work in frames and file units, as Choregraphe does.
        let frames: Vec<f64> = self.keys.iter().map(|k| r((k.time_s * fps).round() + f64::from(start_frame))).collect();
        let frames: Vec<f64> = if single.is_some() {
            frames
        } else {
            self.keys.iter().map(|k| k.time_s * fps + f64::from(start_frame)).collect()
        };
        let values: Vec<f64> = self.keys.iter().map(|k| r(k.value / single.unwrap_or(1.0))).collect();
        let n = self.keys.len();
        let alpha = r(1.0 / 3.0);
        for i in 0..n {
            let (f, v) = (frames[i], values[i]);
            let mut beta = 0.0;
            if i > 0 && i + 1 < n {
                let (fm, vm, fp, vp) = (frames[i - 1], values[i - 1], frames[i + 1], values[i + 1]);
                let between = (v < vp || v < vm) && (v > vp || v > vm);
                if between {
                    beta = r(r(vp - vm) / r(fp - fm));
                    let reach = r(r(alpha * r(fp - f)) * beta);
                    if reach.abs() > r(vp - v).abs() {
                        beta = r(beta * r(r(vp - v) / reach));
                    }
                    let reach = r(r(alpha * r(f - fm)) * beta);
                    if reach.abs() > r(v - vm).abs() {
                        beta = r(beta * r(r(v - vm) / reach));
                    }
                }
            }
            let f_left = if i > 0 {
                frames[i - 1]
            } else if virtual_frame_zero {
                0.0
            } else {
                f
            };
            let f_right = if i + 1 < n { frames[i + 1] } else { f };
            let (dl, dr) = (r(f - f_left), r(f_right - f));
            let key = &mut self.keys[i];
            key.left = Handle {
                interpolation: Interpolation::BezierAuto,
                dt_s: r(-r(alpha * dl) / fps),
                dv: r(-r(r(alpha * beta) * dl) * scale),
            };
            key.right = Handle {
                interpolation: Interpolation::BezierAuto,
                dt_s: r(r(alpha * dr) / fps),
                dv: r(r(r(alpha * beta) * dr) * scale),
            };
        }
    }
}

/// Evaluates a curve many times, fast: each segment's polynomial in time
/// is precomputed where ALMath's time axis is linear (one-third handles, as
/// Choregraphe and stsc write them, or straight lines), and a cursor makes
/// increasing times cost no search. Other segments fall back to solving the
/// time cubic. Gives the same values as [`Curve::sample`].
#[derive(Debug, Clone)]
pub struct CurveSampler<'c> {
    curve: &'c Curve,
    segments: Vec<Piece>,
    cursor: usize,
}

#[derive(Debug, Clone, Copy)]
struct Piece {
    t0: f64,
    t1: f64,
    /// `y = c0 + c1 τ + c2 τ² + c3 τ³` with `τ = t - t0`, or `None` for the
    /// general solve.
    poly: Option<[f64; 4]>,
}

impl<'c> CurveSampler<'c> {
    pub fn new(curve: &'c Curve) -> CurveSampler<'c> {
        let segments = curve
            .keys
            .windows(2)
            .map(|w| Piece { t0: w[0].time_s, t1: w[1].time_s, poly: polynomial(&w[0], &w[1]) })
            .collect();
        CurveSampler { curve, segments, cursor: 0 }
    }

    /// Value and slope at `time_s`, as [`Curve::sample`].
    #[inline]
    pub fn sample(&mut self, time_s: f64) -> Sample {
        // The common case: the cursor's segment holds `time_s`.
        if let Some(piece) = self.segments.get(self.cursor) {
            if time_s > piece.t0 && time_s < piece.t1 {
                if let Some(poly) = piece.poly {
                    return eval_poly(poly, time_s - piece.t0);
                }
            }
        }
        self.sample_slow(time_s)
    }

    fn sample_slow(&mut self, time_s: f64) -> Sample {
        let keys = &self.curve.keys;
        let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
            return Sample { value: 0.0, slope_per_s: 0.0 };
        };
        if time_s <= first.time_s {
            return Sample { value: first.value, slope_per_s: 0.0 };
        }
        if time_s >= last.time_s {
            return Sample { value: last.value, slope_per_s: 0.0 };
        }
        // The segment holding `time_s`: the cursor's, a later one, or a search.
        let n = self.segments.len();
        let mut i = self.cursor.min(n - 1);
        // At a key, the segment that starts there (as `Curve::sample`).
        if self.segments[i].t0 > time_s {
            i = self.segments.partition_point(|p| p.t1 <= time_s).min(n - 1);
        }
        while i + 1 < n && self.segments[i].t1 <= time_s {
            i += 1;
        }
        self.cursor = i;
        let piece = self.segments[i];
        match piece.poly {
            Some(poly) => eval_poly(poly, time_s - piece.t0),
            None => segment_sample(&keys[i], &keys[i + 1], time_s - piece.t0),
        }
    }
}

#[inline]
fn eval_poly([c0, c1, c2, c3]: [f64; 4], tau: f64) -> Sample {
    Sample { value: ((c3 * tau + c2) * tau + c1) * tau + c0, slope_per_s: (3.0 * c3 * tau + 2.0 * c2) * tau + c1 }
}

/// The segment from `a` to `b` as a polynomial in local time, when ALMath's
/// time axis is linear along it (or the segment is constant or a straight
/// line); `None` where the time cubic must be solved.
fn polynomial(a: &Key, b: &Key) -> Option<[f64; 4]> {
    let d = b.time_s - a.time_s;
    if d <= 0.0 {
        return None;
    }
    let Some(bezier) = SegmentBezier::new(a, b) else {
        return Some([a.value, 0.0, 0.0, 0.0]);
    };
    if a.right.interpolation == Interpolation::Linear && b.left.interpolation == Interpolation::Linear {
        // Both control points on the keys: a straight line in (t, y).
        return Some([a.value, (b.value - a.value) / d, 0.0, 0.0]);
    }
    if !bezier.linear_time() {
        return None;
    }
    // Bernstein to power basis with s = tau / d.
    let [p0, p1, p2, p3] = bezier.y;
    let (k1, k2, k3) = (3.0 * (p1 - p0), 3.0 * (p2 - 2.0 * p1 + p0), p3 - 3.0 * p2 + 3.0 * p1 - p0);
    Some([p0, k1 / d, k2 / (d * d), k3 / (d * d * d)])
}

/// One segment's Bezier in (time, value): time control points `0, x1, x2,
/// d` as the polynomial `cx s^3 + bx s^2 + ax s`, values `y`.
struct SegmentBezier {
    d: f64,
    ax: f64,
    bx: f64,
    cx: f64,
    y: [f64; 4],
}

impl SegmentBezier {
    /// The Bezier from key `a` to key `b`, or `None` for a constant segment.
    fn new(a: &Key, b: &Key) -> Option<SegmentBezier> {
        let d = b.time_s - a.time_s;
        if a.right.interpolation == Interpolation::Constant {
            return None;
        }
        let (x1, y1) = match a.right.interpolation {
            Interpolation::Linear => (0.0, a.value),
            _ => (a.right.dt_s, a.value + a.right.dv),
        };
        let (x2, y2) = match b.left.interpolation {
            Interpolation::Linear => (d, b.value),
            _ => (d + b.left.dt_s, b.value + b.left.dv),
        };
        // x(s) with x(0) = 0 and x(1) = d.
        let (ax, bx, cx) = (3.0 * x1, 3.0 * (x2 - 2.0 * x1), d - 3.0 * x2 + 3.0 * x1);
        Some(SegmentBezier { d, ax, bx, cx, y: [a.value, y1, y2, b.value] })
    }

    /// `true` when the time axis is linear, `x(s) = d s`: Choregraphe-style
    /// handles, one third of the interval on each side.
    fn linear_time(&self) -> bool {
        let tol = 1e-12 * self.d.abs().max(f64::MIN_POSITIVE);
        self.cx.abs() <= tol && self.bx.abs() <= tol
    }

    /// The curve parameter at local time `tau`.
    fn parameter(&self, tau: f64) -> f64 {
        if self.linear_time() {
            return (tau / self.ax).clamp(0.0, 1.0);
        }
        solve_time_cubic(self.cx, self.bx, self.ax, tau, self.d)
    }

    fn value(&self, s: f64) -> f64 {
        let [y0, y1, y2, y3] = self.y;
        let u = 1.0 - s;
        u * u * u * y0 + 3.0 * u * u * s * y1 + 3.0 * u * s * s * y2 + s * s * s * y3
    }

    fn slope_per_s(&self, s: f64) -> f64 {
        let [y0, y1, y2, y3] = self.y;
        let u = 1.0 - s;
        let dy_ds = 3.0 * (u * u * (y1 - y0) + 2.0 * u * s * (y2 - y1) + s * s * (y3 - y2));
        let dx_ds = 3.0 * self.cx * s * s + 2.0 * self.bx * s + self.ax;
        let tiny = f64::EPSILON * self.d.max(1.0);
        if dx_ds.abs() > tiny {
            dy_ds / dx_ds
        } else {
            // Both first derivatives vanish (a control point on its key, as
            // LINEAR handles put it): the slope is the ratio of the second ones.
            let dx2 = 6.0 * self.cx * s + 2.0 * self.bx;
            let dy2 = 6.0 * (u * (y2 - 2.0 * y1 + y0) + s * (y3 - 2.0 * y2 + y1));
            if dx2.abs() > tiny { dy2 / dx2 } else { 0.0 }
        }
    }
}

/// Evaluates the segment from key `a` to key `b` at local time `tau` seconds
/// (0 <= tau <= d) with ALMath's rule.
pub fn segment_sample(a: &Key, b: &Key, tau: f64) -> Sample {
    match SegmentBezier::new(a, b) {
        None => Sample { value: a.value, slope_per_s: 0.0 },
        Some(bezier) => {
            let s = bezier.parameter(tau);
            Sample { value: bezier.value(s), slope_per_s: bezier.slope_per_s(s) }
        }
    }
}

/// [`segment_sample`]'s value alone.
pub fn segment_value(a: &Key, b: &Key, tau: f64) -> f64 {
    match SegmentBezier::new(a, b) {
        None => a.value,
        Some(bezier) => bezier.value(bezier.parameter(tau)),
    }
}

/// The curve parameter `s` in [0, 1] with `c3 s^3 + c2 s^2 + c1 s = tau`.
///
/// The cubic is solved in closed form, as ALMath's `Troisiemedegre` does
/// (linear time axes never get here: [`SegmentBezier::parameter`]), and the
/// smallest real root in [0, 1] is kept (ALMath keeps the first root not
/// below the previous sample's; for the monotonic time axes stsc accepts the
/// root is unique). One Newton step then polishes it.
fn solve_time_cubic(c3: f64, c2: f64, c1: f64, tau: f64, d: f64) -> f64 {
    let roots = cubic_roots(c3, c2, c1, -tau);
    let tol = 1e-9;
    let mut best: Option<f64> = None;
    for r in roots.into_iter().flatten() {
        if r >= -tol && r <= 1.0 + tol {
            let r = r.clamp(0.0, 1.0);
            best = Some(best.map_or(r, |b: f64| b.min(r)));
        }
    }
    let mut s = match best {
        Some(s) => s,
        // ALMath falls back to a quadratic when the cubic gives nothing; a
        // linear guess refined by Newton serves the same purpose here.
        None => (tau / d).clamp(0.0, 1.0),
    };
    for _ in 0..2 {
        let f = ((c3 * s + c2) * s + c1) * s - tau;
        let df = (3.0 * c3 * s + 2.0 * c2) * s + c1;
        if df.abs() > f64::EPSILON {
            s = (s - f / df).clamp(0.0, 1.0);
        }
    }
    s
}

/// Real roots of `a x^3 + b x^2 + c x + d = 0` (degenerate leading
/// coefficients handled), in no particular order.
fn cubic_roots(a: f64, b: f64, c: f64, d: f64) -> [Option<f64>; 3] {
    let big = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
    if a.abs() <= 1e-14 * big {
        return quadratic_roots(b, c, d);
    }
    // Depressed cubic t^3 + p t + q with x = t - b / (3a).
    let (b, c, d) = (b / a, c / a, d / a);
    let shift = b / 3.0;
    let p = c - b * b / 3.0;
    let q = 2.0 * b * b * b / 27.0 - b * c / 3.0 + d;
    let disc = q * q / 4.0 + p * p * p / 27.0;
    if disc > 0.0 {
        let sq = disc.sqrt();
        let t = (-q / 2.0 + sq).cbrt() + (-q / 2.0 - sq).cbrt();
        [Some(t - shift), None, None]
    } else if p.abs() < 1e-300 {
        [Some(-shift), None, None]
    } else {
        // Three real roots (trigonometric form).
        let m = 2.0 * (-p / 3.0).sqrt();
        let arg = (3.0 * q / (p * m)).clamp(-1.0, 1.0);
        let theta = arg.acos() / 3.0;
        let k = 2.0 * std::f64::consts::PI / 3.0;
        [Some(m * theta.cos() - shift), Some(m * (theta - k).cos() - shift), Some(m * (theta - 2.0 * k).cos() - shift)]
    }
}

fn quadratic_roots(a: f64, b: f64, c: f64) -> [Option<f64>; 3] {
    let big = a.abs().max(b.abs()).max(c.abs());
    if a.abs() <= 1e-14 * big {
        if b.abs() <= f64::MIN_POSITIVE {
            return [None, None, None];
        }
        return [Some(-c / b), None, None];
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return [None, None, None];
    }
    let sq = disc.sqrt();
    // Numerically stable form.
    let q = -0.5 * (b + b.signum() * sq);
    let r1 = q / a;
    let r2 = if q != 0.0 { c / q } else { r1 };
    [Some(r1), Some(r2), None]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(t: f64, v: f64, left: (f64, f64), right: (f64, f64)) -> Key {
        Key {
            time_s: t,
            value: v,
            left: Handle { interpolation: Interpolation::Bezier, dt_s: left.0, dv: left.1 },
            right: Handle { interpolation: Interpolation::Bezier, dt_s: right.0, dv: right.1 },
        }
    }

    fn curve(keys: Vec<Key>) -> Curve {
        Curve { joint: "HeadYaw".into(), unit: CurveUnit::Radian, muted: false, keys }
    }

    #[test]
    fn third_handles_reproduce_a_hermite_cubic() {
        // y(t) = 1 + 2t - t^3 on [0, 2]: y' = 2 - 3t^2.
        let y = |t: f64| 1.0 + 2.0 * t - t * t * t;
        let dy = |t: f64| 2.0 - 3.0 * t * t;
        let d = 2.0;
        let a = key(0.0, y(0.0), (0.0, 0.0), (d / 3.0, dy(0.0) * d / 3.0));
        let b = key(d, y(d), (-d / 3.0, -dy(d) * d / 3.0), (0.0, 0.0));
        let c = curve(vec![a, b]);
        for i in 0..=200 {
            let t = d * f64::from(i) / 200.0;
            let s = c.sample(t);
            assert!((s.value - y(t)).abs() < 1e-12, "value at {t}");
            if i > 0 && i < 200 {
                assert!((s.slope_per_s - dy(t)).abs() < 1e-9, "slope at {t}");
            }
        }
    }

    #[test]
    fn unequal_handles_solve_the_time_cubic() {
        // Handles that make x(s) non-linear but monotonic.
        let a = key(1.0, 0.0, (0.0, 0.0), (0.1, 0.0));
        let b = key(2.0, 1.0, (-0.6, 0.0), (0.0, 0.0));
        let c = curve(vec![a, b]);
        // Check x(s(t)) == t by recomputing with the parameter found.
        let (x1, x2, d) = (0.1, 1.0 - 0.6, 1.0);
        let mut last = -1.0;
        for i in 0..=1000 {
            let tau = f64::from(i) / 1000.0;
            let v = c.evaluate(1.0 + tau);
            assert!(v >= last - 1e-12, "monotonic values");
            last = v;
            // Value along a flat-handled segment: y(s) = 3(1-s)s^2 + s^3, x(s) = 3(1-s)^2 s x1 + 3(1-s)s^2 x2 + s^3 d.
            let s = bisect(|s| 3.0 * (1.0 - s).powi(2) * s * x1 + 3.0 * (1.0 - s) * s * s * x2 + s.powi(3) * d - tau);
            let want = 3.0 * (1.0 - s) * s * s + s.powi(3);
            assert!((v - want).abs() < 1e-9, "at tau {tau}: {v} vs {want}");
        }
    }

    fn bisect(f: impl Fn(f64) -> f64) -> f64 {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 { hi = mid } else { lo = mid }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn constant_and_linear_types() {
        let mut a = key(0.0, 1.0, (0.0, 0.0), (0.3, 5.0));
        let b = key(1.0, 2.0, (-0.3, 5.0), (0.0, 0.0));
        a.right.interpolation = Interpolation::Constant;
        assert_eq!(curve(vec![a, b]).evaluate(0.99), 1.0);
        a.right.interpolation = Interpolation::Linear;
        let mut b2 = b;
        b2.left.interpolation = Interpolation::Linear;
        let v = curve(vec![a, b2]).evaluate(0.25);
        assert!((v - 1.25).abs() < 1e-12, "both linear is a straight line, got {v}");
    }

    #[test]
    fn holds_outside_the_keys() {
        let c = curve(vec![key(1.0, 0.5, (-0.3, 0.0), (0.3, 0.0)), key(2.0, 0.7, (-0.3, 0.0), (0.0, 0.0))]);
        assert_eq!(c.evaluate(0.0), 0.5);
        assert_eq!(c.evaluate(5.0), 0.7);
        assert_eq!(c.inside(1.5), Ok(0));
        assert_eq!(c.inside(1.0), Err(0.5));
        assert_eq!(c.inside(2.0), Err(0.7));
    }

    #[test]
    fn auto_handles_follow_choregraphes_worked_example() {
        // HeadPitch key 1 of i_arm_dance (formats.md §2.6): keys at 1, 2, 2.4 s
        // (frames 25, 50, 60 at 25 fps, start frame 0), clamped on the left.
        let to_key = |t: f64, v: f64| key(t, v, (0.0, 0.0), (0.0, 0.0));
        let mut c = curve(vec![to_key(1.0, -0.18719), to_key(2.0, -0.185656), to_key(2.4, 0.0291041)]);
        c.rebuild_auto_handles(25, 0, true);
        let k = c.keys[1];
        assert!((k.left.dt_s + 0.333333).abs() < 1e-6);
        // The left-side clamp makes the handle reach exactly the previous
        // key's value; the export agrees within the 6-digit rounding of the
        // values it printed.
        assert!((k.left.dv - (-0.18719 - -0.185656)).abs() < 1e-15, "left dv {}", k.left.dv);
        assert!((k.left.dv + 0.00153415).abs() < 1e-6, "left dv {}", k.left.dv);
        assert!((k.right.dt_s - 0.133333).abs() < 1e-6);
        assert!((k.right.dv - 0.000613659).abs() < 1e-6 * 0.4, "right dv {}", k.right.dv);
        // The first key reaches back to the virtual frame 0 with a flat handle.
        assert!((c.keys[0].left.dt_s + 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(c.keys[0].left.dv, 0.0);
        assert_eq!(c.keys[2].right.dt_s, 0.0);
    }

    #[test]
    fn the_segment_search_finds_the_segment_however_keys_are_spaced() {
        // Clustered keys, one long gap, keys on a grid: the guess from the
        // mean spacing is far off for some and exact for others.
        let spacings: [&[f64]; 3] =
            [&[0.04, 0.08, 0.12, 0.16, 5.0, 5.04], &[0.0, 0.04, 0.08, 0.12], &[1.0, 1.001, 1.002, 9.0]];
        for times in spacings {
            let c = curve(times.iter().map(|&t| key(t, t, (0.0, 0.0), (0.0, 0.0))).collect());
            let (first, last) = (times[0], times[times.len() - 1]);
            let probes =
                (0..=1000).map(|i| first + (last - first) * f64::from(i) / 1000.0).chain(times.iter().copied());
            for t in probes.filter(|&t| t > first && t < last) {
                let want = c.keys.partition_point(|k| k.time_s <= t) - 1;
                assert_eq!(c.inside(t), Ok(want), "time {t} in {times:?}");
            }
        }
    }

    #[test]
    fn the_sampler_agrees_with_the_evaluator_in_any_order() {
        let mut c = curve(vec![
            key(0.2, 0.1, (-0.2 / 3.0, 0.0), (0.1, 0.05)),
            key(0.5, 0.4, (-0.1, -0.02), (0.1, 0.0)),
            key(0.8, 0.2, (-0.3, 0.0), (0.05, 0.0)),
            key(1.2, 0.6, (-0.1, 0.0), (0.0, 0.0)),
        ]);
        c.keys[2].right.interpolation = Interpolation::Linear;
        c.keys[3].left.interpolation = Interpolation::Linear;
        let mut sampler = CurveSampler::new(&c);
        let times: Vec<f64> = (0..=140).map(|i| f64::from(i) / 100.0).chain([1.0, 0.3, 0.9, 0.21, 0.79]).collect();
        for t in times {
            let (a, b) = (c.sample(t), sampler.sample(t));
            assert!((a.value - b.value).abs() < 1e-12, "value at {t}: {} vs {}", a.value, b.value);
            assert!(
                (a.slope_per_s - b.slope_per_s).abs() < 1e-9,
                "slope at {t}: {} vs {}",
                a.slope_per_s,
                b.slope_per_s
            );
        }
    }

    #[test]
    fn extrema_of_a_hermite_cubic_are_exact() {
        // y(t) = 1 + 2t - t^3 on [0, 2]: largest at t = sqrt(2/3), smallest
        // at the end (-3), fastest at the end (|y'(2)| = 10).
        let y = |t: f64| 1.0 + 2.0 * t - t * t * t;
        let dy = |t: f64| 2.0 - 3.0 * t * t;
        let d = 2.0;
        let c = curve(vec![
            key(0.0, y(0.0), (0.0, 0.0), (d / 3.0, dy(0.0) * d / 3.0)),
            key(d, y(d), (-d / 3.0, -dy(d) * d / 3.0), (0.0, 0.0)),
        ]);
        let e = c.extrema().unwrap();
        let peak = (2.0f64 / 3.0).sqrt();
        assert!((e.max - y(peak)).abs() < 1e-12, "{e:?}");
        assert!((e.min - -3.0).abs() < 1e-12, "{e:?}");
        assert!((e.speed_per_s - 10.0).abs() < 1e-9, "{e:?}");
        assert_eq!(curve(Vec::new()).extrema(), None);
        let lone = curve(vec![key(1.0, 0.5, (-0.3, 0.0), (0.0, 0.0))]);
        assert_eq!(lone.extrema(), Some(Extrema { min: 0.5, max: 0.5, speed_per_s: 0.0 }));
    }

    /// A deterministic pseudo-random curve with segments of every kind.
    fn random_curve(seed: u64) -> Curve {
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut next = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut keys = Vec::new();
        let mut t = next();
        for _ in 0..8 {
            keys.push(key(t, 2.0 * next() - 1.0, (0.0, 0.0), (0.0, 0.0)));
            t += 0.05 + next();
        }
        for i in 0..keys.len() {
            let before = if i > 0 { keys[i].time_s - keys[i - 1].time_s } else { 0.3 };
            let after = if i + 1 < keys.len() { keys[i + 1].time_s - keys[i].time_s } else { 0.3 };
            // Handles of 10-50 % of their interval keep the time axis
            // monotonic; a third of them exactly one third (a linear time axis).
            let third = next() < 0.33;
            let share = |next: &mut dyn FnMut() -> f64| 0.1 + 0.4 * next();
            let (l, r) =
                if third { (before / 3.0, after / 3.0) } else { (before * share(&mut next), after * share(&mut next)) };
            keys[i].left = Handle { interpolation: Interpolation::Bezier, dt_s: -l, dv: 2.0 * next() - 1.0 };
            keys[i].right = Handle { interpolation: Interpolation::Bezier, dt_s: r, dv: 2.0 * next() - 1.0 };
            match (next() * 10.0) as u32 {
                0 => keys[i].right.interpolation = Interpolation::Constant,
                1 => {
                    keys[i].right.interpolation = Interpolation::Linear;
                    if i + 1 < keys.len() {
                        keys[i + 1].left.interpolation = Interpolation::Linear;
                    }
                }
                _ => {}
            }
        }
        curve(keys)
    }

    #[test]
    fn extrema_bound_dense_sampling_and_are_reached() {
        let mut finite_speeds = 0;
        for seed in 0..100 {
            let c = random_curve(seed);
            let e = c.extrema().unwrap();
            let (first, last) = (c.keys[0].time_s, c.keys[c.keys.len() - 1].time_s);
            let mut sampler = CurveSampler::new(&c);
            let (n, span) = (20_000, last - first + 0.2);
            let times: Vec<f64> = (0..=n).map(|i| first - 0.1 + span * f64::from(i) / f64::from(n)).collect();
            let samples: Vec<Sample> = times.iter().map(|&t| sampler.sample(t)).collect();
            // Keys are played at their times (after a CONSTANT segment, only there).
            let at_keys = c.keys.iter().map(|k| c.sample(k.time_s).value);
            let (key_lo, key_hi) = at_keys.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
            // The largest of `f` over the samples, refined by ternary search
            // around the best one (extremes can be sharp: short handles), time
            // by time through `Curve::sample`.
            let largest = |f: &dyn Fn(Sample) -> f64| {
                let best = (0..samples.len()).max_by(|&i, &j| f(samples[i]).total_cmp(&f(samples[j]))).unwrap();
                let (mut a, mut b) = (times[best.saturating_sub(1)], times[(best + 1).min(n as usize)]);
                for _ in 0..100 {
                    let (m1, m2) = (a + (b - a) / 3.0, b - (b - a) / 3.0);
                    if f(c.sample(m1)) < f(c.sample(m2)) { a = m1 } else { b = m2 }
                }
                f(samples[best]).max(f(c.sample(0.5 * (a + b))))
            };
            let lo = (-largest(&|s| -s.value)).min(key_lo);
            let hi = largest(&|s| s.value).max(key_hi);
            let mut fastest = largest(&|s| s.slope_per_s.abs());
            // The speed often peaks at a segment's end, approached from inside.
            for w in c.keys.windows(2) {
                let d = w[1].time_s - w[0].time_s;
                for t in [w[0].time_s + 1e-12 * d, w[1].time_s - 1e-12 * d] {
                    fastest = fastest.max(c.sample(t).slope_per_s.abs());
                }
            }
            let range = e.max - e.min;
            assert!(lo >= e.min - 1e-12 && hi <= e.max + 1e-12, "seed {seed}: sampled {lo}..{hi}, {e:?}");
            assert!(lo - e.min < 1e-9 * range && e.max - hi < 1e-9 * range, "seed {seed}: sampled {lo}..{hi}, {e:?}");
            if e.speed_per_s.is_finite() {
                finite_speeds += 1;
                assert!(fastest <= e.speed_per_s * (1.0 + 1e-12), "seed {seed}: sampled {fastest}, {e:?}");
                assert!(fastest >= e.speed_per_s * (1.0 - 1e-6), "seed {seed}: sampled {fastest}, {e:?}");
            }
        }
        assert!(finite_speeds > 25, "only {finite_speeds} curves had a closed-form speed");
    }

    #[test]
    fn cubic_roots_are_roots() {
        for (a, b, c, d) in
            [(1.0, -6.0, 11.0, -6.0), (2.0, 0.0, 0.0, -16.0), (0.0, 1.0, -3.0, 2.0), (1.0, 0.0, -3.0, 2.0)]
        {
            for r in cubic_roots(a, b, c, d).into_iter().flatten() {
                let f: f64 = ((a * r + b) * r + c) * r + d;
                assert!(f.abs() < 1e-9, "residual {f} at root {r} of ({a}, {b}, {c}, {d})");
            }
        }
    }
}
