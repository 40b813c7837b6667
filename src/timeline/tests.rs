//! Tests of the timeline and its evaluation.

use super::bezier::cubic_roots;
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
        let probes = (0..=1000).map(|i| first + (last - first) * f64::from(i) / 1000.0).chain(times.iter().copied());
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
        assert!((a.slope_per_s - b.slope_per_s).abs() < 1e-9, "slope at {t}: {} vs {}", a.slope_per_s, b.slope_per_s);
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
    for (a, b, c, d) in [(1.0, -6.0, 11.0, -6.0), (2.0, 0.0, 0.0, -16.0), (0.0, 1.0, -3.0, 2.0), (1.0, 0.0, -3.0, 2.0)]
    {
        for r in cubic_roots(a, b, c, d).into_iter().flatten() {
            let f: f64 = ((a * r + b) * r + c) * r + d;
            assert!(f.abs() < 1e-9, "residual {f} at root {r} of ({a}, {b}, {c}, {d})");
        }
    }
}
