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
//!
//! This file holds the types and what a curve can say about itself;
//! `bezier.rs` evaluates its segments ([`CurveSampler`] for many times).

mod bezier;
#[cfg(test)]
mod tests;

use serde::Serialize;

pub use bezier::{CurveSampler, segment_sample, segment_value};
use bezier::{SegmentBezier, quadratic_roots};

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

/// Frame rates [`frame_rate`] tries after 25 fps, smallest first.
const OTHER_FPS: [u32; 9] = [10, 12, 15, 20, 24, 30, 50, 60, 100];

/// The frame rate the keys' times fit: 25 fps if every time is a whole
/// number of 25 fps frames, else the smallest of [`OTHER_FPS`] that fits,
/// else `None` (the Python reader then assumes 25 with a warning; the simulated
/// NAOqi plays such keys at 25 fps).
pub fn frame_rate(curves: &[Curve]) -> Option<u32> {
    let fits = |fps: u32| {
        let fps = f64::from(fps);
        curves.iter().flat_map(|c| &c.keys).all(|k| {
            let frames = k.time_s * fps;
            (frames - frames.round()).abs() <= (1e-3_f64).max(frames.abs() * 6e-6)
        })
    };
    std::iter::once(25).chain(OTHER_FPS).find(|&f| fits(f))
}
