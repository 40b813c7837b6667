//! Unit tests of the Python writer.

use super::*;
use crate::timeline::Interpolation;
use crate::timeline::{Curve, Handle, Key};

fn key(time_s: f64, value: f64) -> Key {
    Key {
        time_s,
        value,
        left: Handle::flat(Interpolation::Bezier, 0.0),
        right: Handle::flat(Interpolation::Bezier, 0.0),
    }
}

/// A curve with handles at one third of each neighbouring interval, the
/// first key's left handle reaching back to time 0.
fn curve(joint: &str, points: &[(f64, f64)]) -> Curve {
    let mut keys: Vec<Key> = points.iter().map(|&(t, v)| key(t, v)).collect();
    for i in 0..keys.len() {
        let before = if i == 0 { keys[0].time_s } else { keys[i].time_s - keys[i - 1].time_s };
        keys[i].left.dt_s = -before / 3.0;
        if i + 1 < keys.len() {
            keys[i].right.dt_s = (keys[i + 1].time_s - keys[i].time_s) / 3.0;
        }
    }
    let unit = if joint.ends_with("Hand") { CurveUnit::Ratio } else { CurveUnit::Radian };
    Curve { joint: joint.into(), unit, muted: false, keys }
}

fn timeline(curves: Vec<Curve>) -> Timeline {
    Timeline { fps: 25, start_frame: 0, curves }
}

fn options(export: PythonExport, numbers: NumberStyle, runtime: Runtime) -> PythonOptions {
    PythonOptions { export, numbers, runtime, comments: Vec::new(), controller: None, preflight: None }
}

fn none_g6() -> PythonOptions {
    options(PythonExport::Bezier, NumberStyle::G6, Runtime::None)
}

#[test]
fn header_and_blocks_follow_choregraphe_2x() {
    let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1), (1.2, -0.25)]), curve("HeadPitch", &[(0.04, -0.17185)])]);
    let text = write(&t, &options(PythonExport::Bezier, NumberStyle::G6, Runtime::Naoqi)).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# Choregraphe bezier export in Python.");
    // Choregraphe's import, guarded: `--help` answers without the SDK.
    assert_eq!(&lines[1..4], ["try:", "    from naoqi import ALProxy", "except ImportError:"]);
    let names = lines.iter().position(|l| *l == "names = list()").unwrap();
    assert_eq!(&lines[names..names + 4], ["names = list()", "times = list()", "keys = list()", ""]);
    // Alphabetical: HeadPitch before HeadYaw, a blank line between.
    assert_eq!(lines[names + 4], "names.append(\"HeadPitch\")");
    assert_eq!(lines[names + 5], "times.append([0.04])");
    assert_eq!(lines[names + 6], "keys.append([[-0.17185, [2, -0.0133333, 0], [2, 0, 0]]])");
    assert_eq!(lines[names + 7], "");
    assert_eq!(lines[names + 8], "names.append(\"HeadYaw\")");
    assert_eq!(lines[names + 9], "times.append([0.4, 1.2])");
    assert_eq!(
        lines[names + 10],
        "keys.append([[0.1, [2, -0.133333, 0], [2, 0.266667, 0]], [-0.25, [2, -0.266667, 0], [2, 0, 0]]])"
    );
    assert!(text.contains("motion.angleInterpolationBezier(names, times, keys)"));
    assert!(text.contains("motion.stiffnessInterpolation(names, 1.0, 1.0)"));
    assert!(!text.contains("except BaseException, err"), "no Python-2-only syntax");
    assert!(text.ends_with('\n') && !text.ends_with("\n\n"));
}

#[test]
fn simplified_export_writes_plain_values_and_keys_before_times() {
    let t = timeline(vec![curve("LHand", &[(0.2, 0.5), (0.6, 1.0)])]);
    let text = write(&t, &options(PythonExport::Simplified, NumberStyle::Fixed5, Runtime::Qi)).unwrap();
    assert!(text.starts_with("# Choregraphe simplified export in Python.\nnames = list()\n"));
    assert!(text.contains("times.append([0.20000, 0.60000])\nkeys.append([0.50000, 1.00000])\n"));
    assert!(text.contains("motion.angleInterpolation(names, keys, times, True)"));
    assert!(text.contains("session.service(\"ALMotion\")"));
    assert!(!text.contains("ALProxy"), "the qi footer needs no NAOqi SDK");
}

#[test]
fn runtime_none_has_no_code_after_the_lists() {
    let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1)])]);
    let text = write(&t, &none_g6()).unwrap();
    let code: Vec<&str> = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .filter(|l| !l.starts_with("names") && !l.starts_with("times") && !l.starts_with("keys"))
        .collect();
    assert!(code.is_empty(), "unexpected code: {code:?}");
    assert!(text.contains("# No runtime code"));
}

#[test]
fn muted_curves_are_skipped_and_comments_written_after_the_import() {
    let mut muted = curve("HeadPitch", &[(0.4, 0.3)]);
    muted.muted = true;
    let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1)]), muted]);
    let mut o = options(PythonExport::Bezier, NumberStyle::G6, Runtime::Naoqi);
    o.comments = vec!["made by stsc".into(), "chair: 0.3 m\nsecond line".into(), "caf\u{e9}".into(), String::new()];
    let text = write(&t, &o).unwrap();
    assert!(!text.contains("HeadPitch"));
    assert!(
        text.starts_with("# Choregraphe bezier export in Python.\ntry:\n    from naoqi import ALProxy\n"),
        "{text}"
    );
    assert!(
        text.contains(
            "\n        raise RuntimeError(\"the NAOqi Python SDK is not installed here (`from naoqi import ALProxy` failed)\")\n\
             # made by stsc\n# chair: 0.3 m\n# second line\n# caf\\u{e9}\n#\nnames = list()\n"
        ),
        "{text}"
    );
    assert!(text.is_ascii());
}

#[test]
fn output_is_deterministic_and_never_prints_negative_zero() {
    let mut c = curve("HeadYaw", &[(0.4, -0.0), (0.8, 1e-9)]);
    c.keys[0].right.dv = -0.0;
    let t = timeline(vec![c]);
    for numbers in [NumberStyle::G6, NumberStyle::Fixed5] {
        let o = options(PythonExport::Bezier, numbers, Runtime::None);
        let a = write(&t, &o).unwrap();
        assert_eq!(a, write(&t, &o).unwrap());
        assert!(!a.contains("-0,") && !a.contains("-0]") && !a.contains("-0.00000"), "{a}");
    }
}

#[test]
fn rejects_what_almotion_cannot_play() {
    let ok = curve("HeadYaw", &[(0.4, 0.1), (0.8, 0.2)]);
    let cases: Vec<(Timeline, &str)> = vec![
        (timeline(vec![]), "no unmuted curve"),
        (Timeline { fps: 0, ..timeline(vec![ok.clone()]) }, "frame rate of 0"),
        (timeline(vec![Curve { keys: vec![], ..ok.clone() }]), "has no keys"),
        (timeline(vec![ok.clone(), ok.clone()]), "two unmuted curves"),
        (timeline(vec![Curve { joint: "Head\")\nimport os".into(), ..ok.clone() }]), "cannot be written"),
        (timeline(vec![curve("HeadYaw", &[(0.02, 0.1)])]), "at least one frame"),
        (timeline(vec![curve("HeadYaw", &[(0.4, 0.1), (0.4, 0.2)])]), "strictly increasing"),
        (timeline(vec![curve("HeadYaw", &[(0.8, 0.1), (0.4, 0.2)])]), "strictly increasing"),
        (timeline(vec![curve("HeadYaw", &[(0.4, f64::NAN)])]), "the value is NaN"),
        (timeline(vec![curve("RHand", &[(0.4, 1.2)])]), "ratio in 0..1"),
        (timeline(vec![curve("LHand", &[(0.4, -0.1)])]), "ratio in 0..1"),
    ];
    for (t, want) in cases {
        let err = write(&t, &none_g6()).unwrap_err().to_string();
        assert!(err.contains(want), "expected {want:?} in {err:?}");
    }
}

#[test]
fn the_first_key_may_sit_on_frame_one_within_tolerance() {
    let t = timeline(vec![curve("HeadYaw", &[(0.04 - 5e-10, 0.1)])]);
    assert!(write(&t, &none_g6()).is_ok());
    let t = timeline(vec![curve("HeadYaw", &[(0.04 - 5e-9, 0.1)])]);
    assert!(matches!(write(&t, &none_g6()), Err(PythonError::FirstKeyTooEarly { .. })));
}

#[test]
fn handles_must_keep_the_time_axis_monotonic() {
    let base = curve("HeadYaw", &[(0.4, 0.1), (1.0, 0.2), (1.6, 0.0)]);
    let with = |f: &dyn Fn(&mut Curve)| {
        let mut c = base.clone();
        f(&mut c);
        write(&timeline(vec![c]), &none_g6())
    };
    assert!(with(&|_| {}).is_ok());
    // Each side may use the whole segment when the other is empty.
    assert!(
        with(&|c| {
            c.keys[0].right.dt_s = 0.6;
            c.keys[1].left.dt_s = 0.0;
        })
        .is_ok()
    );
    let err = with(&|c| c.keys[0].right.dt_s = 0.45).unwrap_err();
    assert!(matches!(err, PythonError::HandlesOverlap { index: 0, next: 1, .. }), "{err}");
    let err = with(&|c| c.keys[1].left.dt_s = 0.01).unwrap_err();
    assert!(matches!(err, PythonError::HandleOutOfRange { index: 1, side: "left", .. }), "{err}");
    let err = with(&|c| c.keys[1].right.dt_s = -0.01).unwrap_err();
    assert!(matches!(err, PythonError::HandleOutOfRange { index: 1, side: "right", .. }), "{err}");
    let err = with(&|c| c.keys[1].left.dt_s = -0.7).unwrap_err();
    assert!(matches!(err, PythonError::HandleOutOfRange { index: 1, side: "left", .. }), "{err}");
    let err = with(&|c| c.keys[0].left.dt_s = -0.5).unwrap_err();
    assert!(err.to_string().contains("-0.4 to 0 s"), "the first segment starts at time 0: {err}");
    let err = with(&|c| c.keys[2].right.dt_s = -0.1).unwrap_err();
    assert!(matches!(err, PythonError::HandleOutOfRange { index: 2, side: "right", .. }), "{err}");
    let err = with(&|c| c.keys[2].right.dv = f64::INFINITY).unwrap_err();
    assert!(err.to_string().contains("right handle's dv is inf"), "{err}");
    // The simplified export writes no handles, so it does not check them.
    let mut c = base.clone();
    c.keys[0].right.dt_s = 5.0;
    let simplified = options(PythonExport::Simplified, NumberStyle::G6, Runtime::None);
    assert!(write(&timeline(vec![c]), &simplified).is_ok());
}

#[test]
fn times_that_collapse_when_printed_are_refused() {
    // 1/1000 s apart: distinct in the IR, equal in 6 significant digits.
    let t = Timeline { fps: 1000, ..timeline(vec![curve("HeadYaw", &[(1000.001, 0.1), (1000.002, 0.2)])]) };
    let err = write(&t, &none_g6()).unwrap_err();
    assert!(matches!(err, PythonError::TimesCollapse { index: 1, .. }), "{err}");
    let fixed = options(PythonExport::Bezier, NumberStyle::Fixed5, Runtime::None);
    assert!(write(&t, &fixed).is_ok(), "five decimals keep them apart");
}

#[test]
fn handle_type_codes_come_from_the_timeline() {
    let mut c = curve("HeadYaw", &[(0.4, 0.1), (0.8, 0.2)]);
    c.keys[0].left.interpolation = Interpolation::Constant;
    c.keys[0].right.interpolation = Interpolation::Linear;
    c.keys[1].left.interpolation = Interpolation::BezierAuto;
    let text = write(&timeline(vec![c]), &none_g6()).unwrap();
    assert!(text.contains("[[0.1, [0, -0.133333, 0], [1, 0.133333, 0]], [0.2, [3, -0.133333, 0], [2, 0, 0]]]"));
}

#[test]
fn the_preflight_needs_a_safe_speed_for_every_driven_joint_and_a_plain_hint() {
    let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1)]), curve("RHand", &[(0.4, 0.5)])]);
    let mut o = options(PythonExport::Bezier, NumberStyle::G6, Runtime::Naoqi);
    let nao = crate::robot::Robot::nao_v5();
    o.preflight = Some(Preflight::for_robot(&nao, 0.1, None));
    let text = write(&t, &o).unwrap();
    // The hands have no speed: they are not compared or approached.
    assert!(text.contains("SAFE_SPEED_RAD_S = {\n    \"HeadYaw\": 0.826797,\n}"), "{text}");
    let unknown = timeline(vec![curve("Tail", &[(0.4, 0.1)])]);
    let err = write(&unknown, &o).unwrap_err();
    assert!(matches!(&err, PythonError::NoSafeSpeed(j) if j == "Tail"), "{err}");
    assert!(err.to_string().contains("`--no-preflight`"));
    o.preflight.as_mut().unwrap().hint = "say \"hi\"".into();
    assert!(matches!(write(&t, &o), Err(PythonError::BadHint(_))));
    // Without a preflight, no angle is read and no unknown joint matters.
    o.preflight = None;
    let text = write(&unknown, &o).unwrap();
    assert!(!text.contains("getAngles") && !text.contains("SAFE_SPEED_RAD_S") && text.contains("quiet_robot"));
}

#[test]
fn box_scripts_need_increasing_heights() {
    let t = timeline(vec![curve("HeadYaw", &[(0.4, 0.1)])]);
    let preflight = Preflight::for_robot(&crate::robot::Robot::nao_v5(), 0.1, None);
    let plan = |h: f64| BoxPlan { chair_height_cm: h, timeline: &t, notes: &[], check_failed: None, controller: None };
    let script = |plans: &[BoxPlan<'_>]| {
        box_script(&BoxScript { comments: &[], plans, numbers: NumberStyle::G6, preflight: &preflight })
    };
    assert!(script(&[plan(10.0), plan(10.5)]).is_ok());
    for bad in [vec![plan(10.5), plan(10.0)], vec![plan(10.0), plan(10.0)], vec![plan(f64::NAN)], vec![]] {
        assert!(matches!(script(&bad), Err(PythonError::Template(_))));
    }
    let failed = BoxPlan { check_failed: Some("a \"b\" \\ c\u{e9}"), ..plan(10.0) };
    let text = script(&[failed]).unwrap();
    assert!(text.contains("PLANS.append((10, names, times, keys, \"a \\\"b\\\" \\\\ c?\", controller))"), "{text}");
}

#[test]
fn errors_convert_to_status_2() {
    let err: crate::error::Error = PythonError::NoCurves.into();
    assert_eq!(err.exit_status(), 2);
    assert!(err.to_string().starts_with("the timeline has no unmuted curve"));
}
