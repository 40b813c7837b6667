//! Evaluating a curve's Bezier segments as ALMath does: the time cubic
//! solved for the curve parameter, the value cubic evaluated, and
//! [`CurveSampler`], which precomputes each segment's polynomial in time
//! where the time axis is linear.

use super::{Curve, Interpolation, Key, Sample};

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
pub(super) fn eval_poly([c0, c1, c2, c3]: [f64; 4], tau: f64) -> Sample {
    Sample { value: ((c3 * tau + c2) * tau + c1) * tau + c0, slope_per_s: (3.0 * c3 * tau + 2.0 * c2) * tau + c1 }
}

/// The segment from `a` to `b` as a polynomial in local time, when ALMath's
/// time axis is linear along it (or the segment is constant or a straight
/// line); `None` where the time cubic must be solved.
pub(super) fn polynomial(a: &Key, b: &Key) -> Option<[f64; 4]> {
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
pub(super) struct SegmentBezier {
    pub(super) d: f64,
    pub(super) ax: f64,
    pub(super) bx: f64,
    pub(super) cx: f64,
    pub(super) y: [f64; 4],
}

impl SegmentBezier {
    /// The Bezier from key `a` to key `b`, or `None` for a constant segment.
    pub(super) fn new(a: &Key, b: &Key) -> Option<SegmentBezier> {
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
    pub(super) fn linear_time(&self) -> bool {
        let tol = 1e-12 * self.d.abs().max(f64::MIN_POSITIVE);
        self.cx.abs() <= tol && self.bx.abs() <= tol
    }

    /// The curve parameter at local time `tau`.
    pub(super) fn parameter(&self, tau: f64) -> f64 {
        if self.linear_time() {
            return (tau / self.ax).clamp(0.0, 1.0);
        }
        solve_time_cubic(self.cx, self.bx, self.ax, tau, self.d)
    }

    pub(super) fn value(&self, s: f64) -> f64 {
        let [y0, y1, y2, y3] = self.y;
        let u = 1.0 - s;
        u * u * u * y0 + 3.0 * u * u * s * y1 + 3.0 * u * s * s * y2 + s * s * s * y3
    }

    pub(super) fn slope_per_s(&self, s: f64) -> f64 {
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
pub(super) fn solve_time_cubic(c3: f64, c2: f64, c1: f64, tau: f64, d: f64) -> f64 {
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
pub(super) fn cubic_roots(a: f64, b: f64, c: f64, d: f64) -> [Option<f64>; 3] {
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

pub(super) fn quadratic_roots(a: f64, b: f64, c: f64) -> [Option<f64>; 3] {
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
