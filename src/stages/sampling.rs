//! Stage 7: keyframes on the timeline's frame grid.
//!
//! A cubic restricted to an interval is itself a cubic, and a Bezier segment
//! whose handles sit at one third of the interval has a linear time axis
//! (formats.md §3.2). So a key at every end of a planned cubic piece (and,
//! for an editable timeline, every `key_every_frames` frames within it) with
//! handles
//!
//! ```text
//! left  = (-d_left / 3,  -y'(t) d_left / 3)
//! right = ( d_right / 3,  y'(t) d_right / 3)
//! ```
//!
//! reproduces the plan exactly as ALMotion evaluates it. Holds (a joint not
//! moving) get keys only at their ends. The first key's left handle reaches
//! back to time 0, as Choregraphe's exporter writes it; the last key's right
//! handle is empty. Handles are typed BEZIER (2): stsc shapes them itself.

use super::trajectory::JointTrajectory;
use crate::robot::Robot;
use crate::timeline::{Curve, Handle, Interpolation, Key, Timeline};

/// How densely to key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SamplingOptions {
    /// Frames per second of the grid (Choregraphe's default: 25).
    pub fps: u32,
    /// A key every this many frames inside a moving piece (>= 1).
    pub key_every_frames: u32,
}

/// Stage 7: the timeline of the planned trajectories.
pub fn sample(model: &Robot, trajectories: &[JointTrajectory], options: SamplingOptions) -> Timeline {
    let fps = f64::from(options.fps);
    let step = options.key_every_frames.max(1);
    let curves = trajectories
        .iter()
        .map(|traj| {
            // (time, slope) of every key, on whole frames.
            let mut times: Vec<(f64, usize)> = Vec::new();
            for (i, seg) in traj.segments.iter().enumerate() {
                let f0 = (seg.t0_s * fps).round() as u32;
                let f1 = (seg.t1_s * fps).round() as u32;
                if times.is_empty() {
                    times.push((seg.t0_s, i));
                }
                if !seg.is_hold() {
                    let mut f = f0 + step;
                    while f + step / 2 < f1 {
                        times.push((f64::from(f) / fps, i));
                        f += step;
                    }
                }
                times.push((seg.t1_s, i));
            }
            let keys: Vec<Key> = times
                .iter()
                .enumerate()
                .map(|(k, &(t, seg))| {
                    let s = &traj.segments[seg];
                    // At the ends of a piece use its exact end values.
                    let (value, slope) = if t == s.t0_s {
                        (s.y0, s.v0)
                    } else if t == s.t1_s {
                        (s.y1, s.v1)
                    } else {
                        (s.value(t), s.velocity(t))
                    };
                    let left_d = if k == 0 { t } else { t - times[k - 1].0 };
                    let right_d = times.get(k + 1).map_or(0.0, |n| n.0 - t);
                    let left_slope = if k == 0 { 0.0 } else { slope };
                    Key {
                        time_s: t,
                        value,
                        left: Handle {
                            interpolation: Interpolation::Bezier,
                            dt_s: -left_d / 3.0,
                            dv: -left_slope * left_d / 3.0,
                        },
                        right: Handle {
                            interpolation: Interpolation::Bezier,
                            dt_s: right_d / 3.0,
                            dv: slope * right_d / 3.0,
                        },
                    }
                })
                .collect();
            let joint = &model.joints[traj.index];
            Curve { joint: joint.name.clone(), unit: joint.unit, muted: false, keys }
        })
        .collect();
    let mut timeline = Timeline { fps: options.fps, start_frame: 0, curves };
    timeline.sort_curves();
    timeline
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::trajectory::Cubic;

    #[test]
    fn keys_reproduce_the_cubics_exactly() {
        let nao = Robot::nao_v5();
        let index = nao.joint_index("LKneePitch").unwrap();
        let segments = vec![
            Cubic::rest_to_rest(0.4, 1.6, 1.57, 1.57),
            Cubic { t0_s: 1.6, t1_s: 2.4, y0: 1.57, y1: 1.2, v0: 0.0, v1: -0.6 },
            Cubic { t0_s: 2.4, t1_s: 3.2, y0: 1.2, y1: 0.7, v0: -0.6, v1: 0.0 },
        ];
        let traj = JointTrajectory { joint: "LKneePitch".into(), index, segments };
        let tl = sample(&nao, std::slice::from_ref(&traj), SamplingOptions { fps: 25, key_every_frames: 5 });
        let curve = &tl.curves[0];
        // The hold has keys only at its ends; the moving pieces every 5 frames.
        let frames: Vec<i64> = curve.keys.iter().map(|k| (k.time_s * 25.0).round() as i64).collect();
        assert_eq!(frames, [10, 40, 45, 50, 55, 60, 65, 70, 75, 80]);
        for i in 0..=3200 {
            let t = f64::from(i) / 1000.0;
            let planned = traj.value(t);
            assert!((curve.evaluate(t) - planned).abs() < 1e-9, "at {t}: {} vs {planned}", curve.evaluate(t));
        }
        assert_eq!(curve.keys[0].left.dt_s, -0.4 / 3.0);
        assert_eq!(curve.keys.last().unwrap().right.dt_s, 0.0);
    }
}
