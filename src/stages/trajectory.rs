//! Stage 6: cubic trajectories between the plan's knots.
//!
//! Eq. (9) of the paper, `y(t) = a0 + a1 t + a2 t^2 + a3 t^3`, with the
//! corrected coefficients (algorithm.md §4; the paper prints `a2` and `a3`
//! with `(y0 - yf)` and both positive, which would not end at `yf`):
//!
//! ```text
//! a0 = y0,  a1 = 0,  a2 = 3 (yf - y0) / tf^2,  a3 = -2 (yf - y0) / tf^3
//! ```
//!
//! so `y(0) = y0`, `y(tf) = yf` and `y'(0) = y'(tf) = 0`: the joint starts
//! and ends at rest. Between resting knots that is exactly what stsc uses.
//! Through waypoints (`rest: false` knots) the cubic keeps its form but the
//! joint keeps moving: each segment is a cubic Hermite piece whose velocity
//! at the waypoint is the monotone (Fritsch-Butland) slope of the
//! neighbouring chords, so no segment overshoots its end values and every
//! value stays inside the joint limits the knots respect.

use serde::Serialize;

use super::phase_plan::{PhasePlan, Track};

/// One cubic piece `[t0, t1]` given by its end values and velocities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Cubic {
    /// Start, s.
    pub t0_s: f64,
    /// End, s.
    pub t1_s: f64,
    /// Start value, rad.
    pub y0: f64,
    /// End value, rad.
    pub y1: f64,
    /// Start velocity, rad/s.
    pub v0: f64,
    /// End velocity, rad/s.
    pub v1: f64,
}

impl Cubic {
    /// Eq. (9): from `y0` at rest to `y1` at rest.
    pub fn rest_to_rest(t0_s: f64, t1_s: f64, y0: f64, y1: f64) -> Cubic {
        Cubic { t0_s, t1_s, y0, y1, v0: 0.0, v1: 0.0 }
    }

    /// `[a0, a1, a2, a3]` of `y(t) = a0 + a1 t + a2 t^2 + a3 t^3` in local
    /// time `t = time - t0` (Eq. 9; for rest-to-rest pieces `a1 = 0`,
    /// `a2 = 3 (yf - y0) / tf^2`, `a3 = -2 (yf - y0) / tf^3`).
    pub fn coefficients(&self) -> [f64; 4] {
        let tf = self.t1_s - self.t0_s;
        let dy = self.y1 - self.y0;
        let a2 = (3.0 * dy - (2.0 * self.v0 + self.v1) * tf) / (tf * tf);
        let a3 = (-2.0 * dy + (self.v0 + self.v1) * tf) / (tf * tf * tf);
        [self.y0, self.v0, a2, a3]
    }

    /// Value at `time_s` (clamped to the piece), rad.
    pub fn value(&self, time_s: f64) -> f64 {
        let t = (time_s - self.t0_s).clamp(0.0, self.t1_s - self.t0_s);
        let [a0, a1, a2, a3] = self.coefficients();
        ((a3 * t + a2) * t + a1) * t + a0
    }

    /// Velocity at `time_s` (clamped to the piece), rad/s.
    pub fn velocity(&self, time_s: f64) -> f64 {
        let t = (time_s - self.t0_s).clamp(0.0, self.t1_s - self.t0_s);
        let [_, a1, a2, a3] = self.coefficients();
        (3.0 * a3 * t + 2.0 * a2) * t + a1
    }

    /// `true` if the piece holds one value.
    pub fn is_hold(&self) -> bool {
        self.y0 == self.y1 && self.v0 == 0.0 && self.v1 == 0.0
    }
}

/// The planned trajectory of one joint: contiguous cubic pieces.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct JointTrajectory {
    pub joint: String,
    #[serde(skip)]
    pub index: usize,
    pub segments: Vec<Cubic>,
}

impl JointTrajectory {
    /// Value at `time_s`: the first value before the start, the last after
    /// the end.
    pub fn value(&self, time_s: f64) -> f64 {
        let i = self.segments.partition_point(|s| s.t1_s < time_s).min(self.segments.len().saturating_sub(1));
        self.segments.get(i).map_or(0.0, |s| s.value(time_s))
    }
}

/// Stage 6: one trajectory per track of the plan.
pub fn trajectories(plan: &PhasePlan) -> Vec<JointTrajectory> {
    plan.tracks.iter().map(|t| track_trajectory(t, plan.fps)).collect()
}

fn track_trajectory(track: &Track, fps: u32) -> JointTrajectory {
    let fps = f64::from(fps);
    let k = &track.knots;
    let time = |i: usize| f64::from(k[i].frame) / fps;
    let velocity = |i: usize| {
        if k[i].rest || i == 0 || i + 1 == k.len() {
            return 0.0;
        }
        let (h0, h1) = (time(i) - time(i - 1), time(i + 1) - time(i));
        let (d0, d1) = ((k[i].value - k[i - 1].value) / h0, (k[i + 1].value - k[i].value) / h1);
        if d0 == 0.0 || d1 == 0.0 || d0.signum() != d1.signum() {
            return 0.0;
        }
        // Fritsch-Butland weighted harmonic mean: never overshoots.
        let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
        (w0 + w1) / (w0 / d0 + w1 / d1)
    };
    let segments = (1..k.len())
        .map(|i| Cubic {
            t0_s: time(i - 1),
            t1_s: time(i),
            y0: k[i - 1].value,
            y1: k[i].value,
            v0: velocity(i - 1),
            v1: velocity(i),
        })
        .collect();
    JointTrajectory { joint: track.joint.clone(), index: track.index, segments }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::phase_plan::Knot;

    #[test]
    fn eq9_boundary_conditions() {
        let c = Cubic::rest_to_rest(1.0, 2.6, -1.3177, -1.5359);
        let [a0, a1, a2, a3] = c.coefficients();
        let (tf, dy) = (1.6, -1.5359 - -1.3177);
        assert_eq!(a0, -1.3177);
        assert_eq!(a1, 0.0);
        assert!((a2 - 3.0 * dy / (tf * tf)).abs() < 1e-15, "corrected a2");
        assert!((a3 + 2.0 * dy / (tf * tf * tf)).abs() < 1e-15, "corrected a3 has the minus sign");
        assert!((c.value(1.0) - -1.3177).abs() < 1e-15);
        assert!((c.value(2.6) - -1.5359).abs() < 1e-14);
        assert!(c.velocity(1.0).abs() < 1e-15 && c.velocity(2.6).abs() < 1e-14);
        // The paper's printed coefficients would not end at yf.
        let paper_end = a0 + (3.0 / (tf * tf)) * -dy * tf * tf + (2.0 / (tf * tf * tf)) * -dy * tf * tf * tf;
        assert!((paper_end - -1.5359).abs() > 0.1);
    }

    #[test]
    fn waypoints_are_passed_smoothly_without_overshoot() {
        let knots = vec![
            Knot { frame: 0, value: 0.0, rest: true },
            Knot { frame: 10, value: 0.5, rest: false },
            Knot { frame: 20, value: 0.6, rest: false },
            Knot { frame: 30, value: 0.2, rest: false },
            Knot { frame: 40, value: 0.2, rest: true },
        ];
        let track = Track { joint: "LKneePitch".into(), index: 0, knots };
        let t = track_trajectory(&track, 25);
        assert_eq!(t.segments.len(), 4);
        for w in t.segments.windows(2) {
            assert!((w[0].value(w[0].t1_s) - w[1].value(w[1].t0_s)).abs() < 1e-15);
            assert!((w[0].velocity(w[0].t1_s) - w[1].velocity(w[1].t0_s)).abs() < 1e-12, "C1 at waypoints");
        }
        assert!(t.segments[0].v1 > 0.0, "moving through the first waypoint");
        assert_eq!(t.segments[1].v1, 0.0, "a local maximum rests");
        for s in &t.segments {
            let (lo, hi) = (s.y0.min(s.y1), s.y0.max(s.y1));
            for i in 0..=100 {
                let v = s.value(s.t0_s + (s.t1_s - s.t0_s) * f64::from(i) / 100.0);
                assert!(v >= lo - 1e-12 && v <= hi + 1e-12, "overshoot {v} outside [{lo}, {hi}]");
            }
        }
    }
}
