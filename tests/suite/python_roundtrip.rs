//! Property tests: random valid timelines survive write -> read (times
//! exactly on their frame grid, numbers within the print precision), and
//! the readers never panic on arbitrary or mangled input.

use proptest::prelude::*;
use stsc::emit::python::{PythonExport, PythonOptions, Runtime, write};
use stsc::number::NumberStyle;
use stsc::read::InputFormat;
use stsc::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

const JOINTS: [&str; 12] = [
    "HeadYaw",
    "HeadPitch",
    "LShoulderPitch",
    "LHand",
    "RHand",
    "LHipYawPitch",
    "LHipPitch",
    "RHipPitch",
    "LKneePitch",
    "RKneePitch",
    "LAnklePitch",
    "RAnkleRoll",
];

const FPS: [u32; 5] = [25, 10, 15, 30, 50];

/// One curve before it is put on a frame grid: frame gaps, values, and for
/// each key (left fraction, right fraction, dv left, dv right, codes).
#[derive(Debug, Clone)]
struct RawCurve {
    gaps: Vec<u32>,
    values: Vec<f64>,
    handles: Vec<(f64, f64, f64, f64, u8, u8)>,
    auto: bool,
}

fn raw_curve() -> impl Strategy<Value = RawCurve> {
    (1usize..=7).prop_flat_map(|n| {
        (
            prop::collection::vec(1u32..=40, n),
            prop::collection::vec(-2.0f64..2.0, n),
            prop::collection::vec((0.0f64..=0.45, 0.0f64..=0.45, -1.0f64..1.0, -1.0f64..1.0, 0u8..=3, 0u8..=3), n),
            any::<bool>(),
        )
            .prop_map(|(gaps, values, handles, auto)| RawCurve { gaps, values, handles, auto })
    })
}

fn build(fps: u32, joints: &[&str], raws: &[RawCurve]) -> Timeline {
    let f = f64::from(fps);
    let curves = joints
        .iter()
        .zip(raws)
        .map(|(joint, raw)| {
            let hand = joint.ends_with("Hand");
            let mut frame = 0;
            let times: Vec<f64> = raw
                .gaps
                .iter()
                .map(|g| {
                    frame += g;
                    f64::from(frame) / f
                })
                .collect();
            let n = times.len();
            let keys = (0..n)
                .map(|i| {
                    let (lf, rf, dvl, dvr, cl, cr) = raw.handles[i];
                    let before = if i == 0 { times[0] } else { times[i] - times[i - 1] };
                    let after = if i + 1 < n { times[i + 1] - times[i] } else { 0.0 };
                    let code = |c: u8| Interpolation::from_code(i64::from(c)).unwrap();
                    Key {
                        time_s: times[i],
                        value: if hand { (raw.values[i] + 2.0) / 4.0 } else { raw.values[i] },
                        left: Handle { interpolation: code(cl), dt_s: -lf * before, dv: dvl },
                        right: Handle { interpolation: code(cr), dt_s: rf * after, dv: dvr },
                    }
                })
                .collect();
            let unit = if hand { CurveUnit::Ratio } else { CurveUnit::Radian };
            let mut curve = Curve { joint: joint.to_string(), unit, muted: false, keys };
            if raw.auto {
                curve.rebuild_auto_handles(fps, 0, true);
            }
            curve
        })
        .collect();
    Timeline { fps, start_frame: 0, curves }
}

fn timeline() -> impl Strategy<Value = Timeline> {
    (prop::sample::select(FPS.to_vec()), prop::sample::subsequence(JOINTS.to_vec(), 1..=6))
        .prop_flat_map(|(fps, joints)| {
            let n = joints.len();
            (Just(fps), Just(joints), prop::collection::vec(raw_curve(), n))
        })
        .prop_map(|(fps, joints, raws)| build(fps, &joints, &raws))
}

/// Half a unit in the last printed place, plus single-precision rounding.
fn within(got: f64, want: f64, style: NumberStyle) -> bool {
    let printed = match style {
        NumberStyle::G6 => 5e-6 * want.abs(),
        NumberStyle::Fixed5 => 5e-6,
    };
    (got - want).abs() <= printed * (1.0 + 1e-9) + 6e-8 * want.abs() + 1e-300
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn write_then_read_gives_the_timeline_back(
        t in timeline(),
        bezier in any::<bool>(),
        fixed in any::<bool>(),
        runtime in prop::sample::select(vec![Runtime::Naoqi, Runtime::Qi, Runtime::None]),
    ) {
        let export = if bezier { PythonExport::Bezier } else { PythonExport::Simplified };
        let numbers = if fixed { NumberStyle::Fixed5 } else { NumberStyle::G6 };
        let options = PythonOptions { export, numbers, runtime, comments: vec!["round trip".into()], controller: None, preflight: None };
        let text = write(&t, &options).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(&text, &write(&t, &options).unwrap(), "deterministic");
        let back = stsc::read::python::read(&text, "rt.py").map_err(|e| TestCaseError::fail(e.to_string()))?;
        let want_format = if bezier { InputFormat::PythonBezier } else { InputFormat::PythonSimplified };
        prop_assert_eq!(back.format, want_format);
        prop_assert_eq!(back.items.len(), 1);
        let read = &back.items[0].timeline;
        let mut curves: Vec<&Curve> = t.curves.iter().collect();
        curves.sort_by(|a, b| a.joint.cmp(&b.joint));
        prop_assert_eq!(read.curves.len(), curves.len());
        let fps = f64::from(t.fps);
        for (a, b) in curves.iter().zip(&read.curves) {
            prop_assert_eq!(&a.joint, &b.joint);
            prop_assert_eq!(a.unit, b.unit);
            prop_assert_eq!(a.keys.len(), b.keys.len());
            for (ka, kb) in a.keys.iter().zip(&b.keys) {
                // Exactly the same frame, and the time within print precision.
                prop_assert_eq!((kb.time_s * fps).round(), (ka.time_s * fps).round(), "{} at {}", a.joint, ka.time_s);
                prop_assert!(within(kb.time_s, ka.time_s, numbers), "{}: time {} vs {}", a.joint, kb.time_s, ka.time_s);
                prop_assert!(within(kb.value, ka.value, numbers), "{}: value {} vs {}", a.joint, kb.value, ka.value);
                if bezier {
                    for (ha, hb) in [(ka.left, kb.left), (ka.right, kb.right)] {
                        prop_assert_eq!(ha.interpolation, hb.interpolation);
                        prop_assert!(within(hb.dt_s, ha.dt_s, numbers), "{}: dt {} vs {}", a.joint, hb.dt_s, ha.dt_s);
                        prop_assert!(within(hb.dv, ha.dv, numbers), "{}: dv {} vs {}", a.joint, hb.dv, ha.dv);
                    }
                }
            }
        }
        if !bezier {
            for curve in &read.curves {
                let mut rebuilt = curve.clone();
                rebuilt.rebuild_auto_handles(read.fps, 0, true);
                prop_assert_eq!(&rebuilt, curve, "simplified exports get automatic handles");
            }
        }
    }

    #[test]
    fn webots_round_trip_keeps_the_sampled_values(t in timeline()) {
        let text = stsc::emit::webots::write(&t, 0.04).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let back = stsc::read::webots::read(&text, "rt.motion").map_err(|e| TestCaseError::fail(e.to_string()))?;
        let read = &back.items[0].timeline;
        for curve in &t.curves {
            let b = read.curve(&curve.joint).expect("every joint");
            for (i, key) in b.keys.iter().enumerate() {
                // The last pose is written at the end's millisecond with the
                // value at the end itself.
                let at = if i + 1 == b.keys.len() { t.duration_s() } else { key.time_s };
                let want = curve.evaluate(at);
                prop_assert!((key.value - want).abs() <= 5e-6 * want.abs() + 1e-300, "{} at {}", curve.joint, key.time_s);
            }
            let last = b.keys.last().unwrap();
            prop_assert!((last.time_s - t.duration_s()).abs() < 5e-4, "the end is sampled");
        }
    }

    #[test]
    fn python_reader_never_panics_on_arbitrary_text(text in ".{0,400}") {
        let _ = stsc::read::python::read(&text, "fuzz.py");
    }

    #[test]
    fn python_reader_never_panics_on_mangled_exports(
        t in timeline(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), prop::sample::select(
            vec!["", "[", "]", ",", "(", ")", "\"", "'''", "#", "\n", "\r", "-", "e", "9", ";", "names = list()\n", "é"])), 1..6),
    ) {
        let options = PythonOptions { export: PythonExport::Bezier, numbers: NumberStyle::G6, runtime: Runtime::None, comments: vec![], controller: None, preflight: None };
        let mut text = write(&t, &options).unwrap();
        for (at, insert) in edits {
            let mut i = at.index(text.len() + 1);
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            // Replace one character (or insert at the end).
            let end = text[i..].chars().next().map_or(i, |c| i + c.len_utf8());
            text.replace_range(i..end, insert);
        }
        let _ = stsc::read::python::read(&text, "fuzz.py");
    }

    #[test]
    fn webots_reader_never_panics(text in "(#WEBOTS_MOTION,V1\\.0)?[A-Za-z0-9:,.*\\-\r\n é]{0,300}") {
        let _ = stsc::read::webots::read(&text, "fuzz.motion");
    }
}
