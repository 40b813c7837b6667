//! The compiler's stages, in the paper's order (`docs/algorithm.md`).
//!
//! Each stage is a pure function from plain data to plain data:
//!
//! 1. [`seated_pose`]: the seated pose a chair height implies (section V
//!    and Eq. 3), or the user's.
//! 2. [`prepared_pose`]: feet pulled back under the seat and arms forward
//!    (levers beyond the paper that NAO's physics needs; optional).
//! 3. [`com_estimate`]: the horizontal distance from the ankle to the CoM
//!    (Eq. 1) and the torso attitude Eq. (3) keeps.
//! 4. [`joint_update`]: the hip lean that brings the CoM over the feet
//!    (Eq. 4), clamped to the hip limit (Eq. 5), the residual (Eq. 7) and the
//!    ankle rotation that covers it (Eq. 8).
//! 5. [`phase_plan`]: when each joint moves where: preparation, CoM
//!    transfer (hip first, ankle after), standing; reversed to sit down.
//! 6. [`trajectory`]: cubic polynomials between the plan's knots (Eq. 9 with
//!    the corrected coefficients).
//! 7. [`sampling`]: keyframes on the timeline's frame grid whose Bezier
//!    handles reproduce the cubics exactly.
//!
//! The CoM model the planner uses is data (the robot description's
//! `[estimate]`); stages 2-4 ask [`com_estimate::com_x`] and friends and
//! never branch on the model themselves.

pub mod com_estimate;
pub mod joint_update;
pub mod phase_plan;
pub mod prepared_pose;
pub mod sampling;
pub mod seated_pose;
pub mod trajectory;

use serde::Serialize;

/// Something a stage wants the user to know; the compile still succeeds.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Warning {
    /// Stable identifier, e.g. `hip-clamped`.
    pub code: &'static str,
    /// One line for humans.
    pub message: String,
}

impl Warning {
    pub fn new(code: &'static str, message: impl Into<String>) -> Warning {
        Warning { code, message: message.into() }
    }

    /// Whether the message only says how the plan dealt with a limit (a
    /// joint limit that bound an equation, the feet stopped short): a note
    /// for the curious, not a warning to act on. Whether the plan works is
    /// the check's to say, and a plan that fails it is refused.
    pub fn is_note(&self) -> bool {
        matches!(
            self.code,
            "seated-hip-clamped"
                | "hip-clamped"
                | "ankle-clamped"
                | "tuck-limited"
                | "target-unreachable"
                | "final-ankle-limited"
        )
    }
}

/// Finds `x` in `[lo, hi]` with `f(x) = 0` when `f(lo)` and `f(hi)` differ in
/// sign, to within `tol` in `x`; `None` otherwise. Regula falsi with the
/// Illinois modification: it keeps the root bracketed like bisection and
/// converges superlinearly on the smooth functions the stages solve.
pub(crate) fn bisect(mut lo: f64, mut hi: f64, tol: f64, f: impl Fn(f64) -> f64) -> Option<f64> {
    let (mut flo, mut fhi) = (f(lo), f(hi));
    if flo == 0.0 {
        return Some(lo);
    }
    if fhi == 0.0 {
        return Some(hi);
    }
    if !(flo.is_finite() && fhi.is_finite()) || flo.signum() == fhi.signum() {
        return None;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if (hi - lo).abs() < tol {
            break;
        }
        let mut x = (lo * fhi - hi * flo) / (fhi - flo);
        // Stay strictly inside; fall back to the midpoint on degenerate steps.
        if !(x.is_finite() && x > lo.min(hi) && x < lo.max(hi)) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x);
        if fx == 0.0 || !fx.is_finite() {
            return fx.is_finite().then_some(x).or(Some(0.5 * (lo + hi)));
        }
        if fx.signum() == fhi.signum() {
            hi = x;
            fhi = fx;
            if side == -1 {
                flo *= 0.5;
            }
            side = -1;
        } else {
            lo = x;
            flo = fx;
            if side == 1 {
                fhi *= 0.5;
            }
            side = 1;
        }
        // Regula falsi can stall at one end: when the interval barely
        // shrinks, the halved values above move it; near the tolerance
        // take a bisection step too.
        if (hi - lo).abs() < 4.0 * tol {
            let mid = 0.5 * (lo + hi);
            let fm = f(mid);
            if fm == 0.0 {
                return Some(mid);
            }
            if fm.signum() == fhi.signum() {
                hi = mid;
                fhi = fm;
            } else {
                lo = mid;
                flo = fm;
            }
        }
    }
    Some(0.5 * (lo + hi))
}

/// The first root of `f` met when scanning from `from` towards `to` in
/// `steps` steps, refined by bisection; `None` if `f` keeps its sign.
pub(crate) fn first_root(from: f64, to: f64, steps: usize, f: impl Fn(f64) -> f64) -> Option<f64> {
    let mut a = from;
    let mut fa = f(a);
    if fa == 0.0 {
        return Some(a);
    }
    for i in 1..=steps {
        let b = from + (to - from) * (i as f64) / (steps as f64);
        let fb = f(b);
        if fb == 0.0 {
            return Some(b);
        }
        if fa.is_finite() && fb.is_finite() && fa.signum() != fb.signum() {
            return bisect(a, b, 1e-13, &f);
        }
        a = b;
        fa = fb;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_finders_find_roots_and_report_none() {
        let r = bisect(0.0, 2.0, 1e-14, |x| x * x - 2.0).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-12);
        assert!(bisect(0.0, 1.0, 1e-14, |x| x + 1.0).is_none());
        let r = first_root(0.0, -10.0, 100, |x| (x + 3.3) * (x + 7.0)).unwrap();
        assert!((r + 3.3).abs() < 1e-12, "the first root from 0 going down is -3.3, got {r}");
        assert!(first_root(0.0, 1.0, 10, |x| x + 0.5).is_none());
    }
}
