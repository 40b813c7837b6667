//! Tests of the `.xar` reader.

use super::*;

/// A file with one root box holding `timeline_attrs` and `curves`.
fn doc(root: &str, timeline_attrs: &str, curves: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n{root}\n    <Box name=\"root\" id=\"-1\" localization=\"8\" tooltip=\"\" x=\"0\" y=\"0\">\n        <Timeline {timeline_attrs}>\n            <ActuatorList model=\"Nao\">\n{curves}            </ActuatorList>\n        </Timeline>\n    </Box>\n{}\n",
        if root.starts_with("<ChoregrapheBox") { "</ChoregrapheBox>" } else { "</ChoregrapheProject>" }
    )
}

const PROJECT: &str =
    "<ChoregrapheProject xmlns=\"http://www.aldebaran-robotics.com/schema/choregraphe/project.xsd\" xar_version=\"3\">";
const TL: &str = "enable=\"1\" fps=\"25\" start_frame=\"1\" end_frame=\"-1\" size=\"100\"";

fn curve(actuator: &str, unit: &str, keys: &str) -> String {
    format!(
        "                <ActuatorCurve name=\"value\" actuator=\"{actuator}\" recordable=\"1\" mute=\"0\" {unit}>\n{keys}                </ActuatorCurve>\n"
    )
}

fn read_ok(text: &str) -> ReadMotion {
    read(text, "t.xar").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn read_err(text: &str) -> String {
    read(text, "t.xar").map(|m| format!("{m:?}")).unwrap_err().to_string()
}

#[test]
fn times_values_and_auto_handles() {
    let keys =
        "<Key frame=\"26\" value=\"90\" />\n<Key frame=\"51\" value=\"45\" />\n<Key frame=\"76\" value=\"0\" />\n";
    let m = read_ok(&doc(PROJECT, TL, &curve("LKneePitch", "unit=\"0\"", keys)));
    let c = &m.items[0].timeline.curves[0];
    assert_eq!(m.items[0].name.as_deref(), Some("root"));
    let times: Vec<f64> = c.keys.iter().map(|k| k.time_s).collect();
    assert_eq!(times, [1.0, 2.0, 3.0]);
    assert!((c.keys[1].value - PI / 4.0).abs() < 1e-15);
    // Exporter rule: first key reaches back to the virtual frame 0
    // (26 frames, a third of it), the middle key has slope -45°/50 frames;
    // computed in single precision as Choregraphe does.
    let single = crate::number::f32_round;
    assert_eq!(c.keys[0].left.dt_s, single(-single(single(1.0 / 3.0) * 26.0) / 25.0));
    assert!((c.keys[0].left.dt_s - -26.0 / 75.0).abs() < 5e-8);
    assert!((c.keys[1].right.dv - -(PI / 4.0) / 3.0).abs() < 1e-7);
    assert_eq!(c.keys[2].right.dt_s, 0.0);
    assert!(c.keys.iter().all(|k| k.left.interpolation == Interpolation::BezierAuto));
}

#[test]
fn unit_rules_follow_the_runtime() {
    let key = "<Key frame=\"2\" value=\"0.5\" />\n";
    let curves = [
        curve("HeadYaw", "unit=\"-1\"", key),
        curve("LHand", "unit=\"-1\"", key),
        curve("HeadPitch", "unit=\"None\"", key),
        curve("RHand", "", key),
        curve("LKneePitch", "unit=\"0\"", key),
        curve("RHand", "unit=\"1\"", key),
    ]
    .concat();
    let m = read_ok(&doc(PROJECT, TL, &curves));
    let values: Vec<(CurveUnit, f64)> = m.items[0].timeline.curves.iter().map(|c| (c.unit, c.keys[0].value)).collect();
    let deg = 0.5 * PI / 180.0;
    use CurveUnit::*;
    assert_eq!(values, [(Radian, deg), (Ratio, 0.5), (Radian, deg), (Ratio, 0.5), (Radian, deg), (Ratio, 0.5)]);
    // A hand in degrees and a joint as a ratio are read as Choregraphe plays them, with a warning.
    let odd = [curve("LHand", "unit=\"0\"", key), curve("HeadYaw", "unit=\"1\"", key)].concat();
    let m = read_ok(&doc(PROJECT, TL, &odd));
    let values: Vec<f64> = m.items[0].timeline.curves.iter().map(|c| c.keys[0].value).collect();
    assert_eq!(values, [deg, 0.5]);
    assert_eq!(m.warnings.iter().filter(|w| w.contains("unit=")).count(), 2, "{:?}", m.warnings);
    let err = read_err(&doc(PROJECT, TL, &curve("HeadYaw", "unit=\"2\"", key)));
    assert!(err.contains("curve `HeadYaw` has unit=\"2\"; expected -1, 0 (degrees), 1 (ratio) or None"), "{err}");
}

#[test]
fn explicit_tangents_are_frames_and_curve_units() {
    let keys = "<Key frame=\"11\" value=\"0\" />\n<Key frame=\"21\" value=\"10\" smooth=\"1\">\n<Tangent side=\"right\" interpType=\"constant\" abscissaParam=\"2\" ordinateParam=\"-1\" />\n<Tangent side=\"left\" interpType=\"bezier\" abscissaParam=\"-4.5\" ordinateParam=\"-3\" />\n</Key>\n<Key frame=\"31\" value=\"0\">\n<Tangent side=\"left\" interpType=\"linear\" abscissaParam=\"0\" ordinateParam=\"0\" />\n<Tangent side=\"right\" interpType=\"linear\" abscissaParam=\"0\" ordinateParam=\"0\" />\n</Key>\n";
    let m = read_ok(&doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", keys)));
    let k = &m.items[0].timeline.curves[0].keys;
    assert_eq!(k[1].left, Handle { interpolation: Interpolation::Bezier, dt_s: -4.5 / 25.0, dv: -3.0 * DEGREE });
    assert_eq!(k[1].right, Handle { interpolation: Interpolation::Constant, dt_s: 2.0 / 25.0, dv: -DEGREE });
    assert_eq!(k[2].left.interpolation, Interpolation::Linear);
    // Auto keys next to explicit ones keep the exporter rule.
    assert_eq!(k[0].right.interpolation, Interpolation::BezierAuto);
    assert!((k[0].right.dt_s - 10.0 / 75.0).abs() < 2e-8);
}

#[test]
fn tangent_counts_other_than_zero_or_two_are_refused() {
    let t = |side: &str| {
        format!("<Tangent side=\"{side}\" interpType=\"bezier\" abscissaParam=\"1\" ordinateParam=\"0\" />\n")
    };
    let key = |inner: String| format!("<Key frame=\"26\" value=\"1\">\n{inner}</Key>\n");
    let one = doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &key(t("left"))));
    let err = read_err(&one);
    assert!(
        err.starts_with("t.xar:7:1: curve `HeadYaw`: key at frame 26 has 1 Tangent(s); expected none or exactly 2"),
        "{err}"
    );
    let three = doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &key(t("left") + &t("right") + &t("left"))));
    let err = read_err(&three);
    assert!(err.starts_with("t.xar:10:1: curve `HeadYaw`: key at frame 26: more than 2 Tangents"), "{err}");
    let same = doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &key(t("left") + &t("left"))));
    assert!(read_err(&same).contains("both Tangents are side=\"left\""));
    let bad =
        doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &key(t("left") + &t("right").replace("bezier", "smooth"))));
    assert!(read_err(&bad).contains("Tangent interpType=\"smooth\"; expected \"bezier\", \"linear\" or \"constant\""));
}

#[test]
fn numbers_and_frames_are_checked_with_positions() {
    let keys = "<Key frame=\"26\" value=\"1\" />\n<Key frame=\"40\" value=\"2\" />\n<Key frame=\"40\" value=\"3\" />\n";
    let err = read_err(&doc(PROJECT, TL, &curve("LKneePitch", "unit=\"0\"", keys)));
    assert_eq!(
        err,
        "t.xar:9:1: curve `LKneePitch`: key 3 at frame 40 is not after frame 40; expected strictly increasing frames"
    );
    let err = read_err(&doc(PROJECT, TL, &curve("LKneePitch", "unit=\"0\"", "<Key frame=\"26\" value=\"1,5\" />\n")));
    assert_eq!(
        err,
        "t.xar:7:24: curve `LKneePitch`: key 1 at frame 26 has value=\"1,5\"; expected a finite decimal number"
    );
    for bad in ["nan", "inf", "", "1e999"] {
        let text =
            doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &format!("<Key frame=\"26\" value=\"{bad}\" />\n")));
        assert!(read_err(&text).contains("expected a finite decimal number"), "{bad}");
    }
    for bad in ["-3", "2.5", "x"] {
        let text = doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &format!("<Key frame=\"{bad}\" value=\"1\" />\n")));
        assert!(read_err(&text).contains("expected a non-negative integer frame number"), "{bad}");
    }
    let err = read_err(&doc(PROJECT, "enable=\"1\" fps=\"0\" start_frame=\"1\"", ""));
    assert!(err.starts_with("t.xar:4:35: Timeline has fps=\"0\""), "{err}");
    let err = read_err(&doc(
        PROJECT,
        "enable=\"1\" start_frame=\"1\"",
        &curve("HeadYaw", "unit=\"0\"", "<Key frame=\"2\" value=\"1\" />\n"),
    ));
    assert!(err.starts_with("t.xar:4:9: the Timeline holding curve `HeadYaw` has no `fps`"), "{err}");
}

#[test]
fn roots_namespaces_and_versions() {
    let body = curve("HeadYaw", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n");
    for root in [
        PROJECT.to_string(),
        format!("<ChoregrapheProject xmlns=\"{NAMESPACE_SOFTBANK}\" xar_version=\"3\">"),
        "<ChoregrapheProject xar_version=\"3\">".to_string(),
        "<ChoregrapheBox xar_version=\"3\">".to_string(),
    ] {
        let m = read_ok(&doc(&root, TL, &body));
        assert_eq!(m.items.len(), 1, "{root}");
        assert!(m.warnings.iter().all(|w| !w.contains("namespace")), "{root}: {:?}", m.warnings);
    }
    let m = read_ok(&doc("<ChoregrapheProject xmlns=\"urn:x\" xar_version=\"3\">", TL, &body));
    assert!(m.warnings.iter().any(|w| w.contains("unknown namespace `urn:x`")));
    let err = read_err(&doc("<ChoregrapheProject xar_version=\"2\">", TL, &body));
    assert_eq!(err, "t.xar:2:34: xar_version=\"2\"; expected xar_version=\"3\"");
    let err = read_err(&doc("<ChoregrapheProject>", TL, &body));
    assert!(err.starts_with("t.xar:2:1: `<ChoregrapheProject>` has no `xar_version`"), "{err}");
    let err = read_err("<Animation fps=\"25\"/>");
    assert!(err.contains("expected `<ChoregrapheProject>` or `<ChoregrapheBox>`"), "{err}");
}

#[test]
fn commented_curves_are_not_read() {
    let live = curve("HeadYaw", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n");
    let dead = format!(
        "<!--{}-->\n",
        curve("HeadPitch", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n<Key frame=\"2\" value=\"x\" />\n")
    );
    let m = read_ok(&doc(PROJECT, TL, &(dead + &live)));
    let joints: Vec<&str> = m.items[0].timeline.curves.iter().map(|c| c.joint.as_str()).collect();
    assert_eq!(joints, ["HeadYaw"]);
}

#[test]
fn muted_empty_and_early_curves() {
    let curves = [
        curve("HeadYaw", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n").replace("mute=\"0\"", "mute=\"1\""),
        curve("HeadPitch", "unit=\"0\"", ""),
        curve(
            "LKneePitch",
            "unit=\"0\"",
            "<Key frame=\"0\" value=\"1\" />\n<Key frame=\"1\" value=\"2\" />\n<Key frame=\"5\" value=\"3\" />\n",
        ),
    ]
    .concat();
    let m = read_ok(&doc(PROJECT, TL, &curves));
    let tl = &m.items[0].timeline;
    assert_eq!(tl.curves.len(), 2, "the empty curve is dropped");
    assert!(tl.curve("HeadYaw").unwrap().muted);
    let knee = tl.curve("LKneePitch").unwrap();
    assert_eq!(knee.keys[0].time_s, -0.04, "a key before start_frame keeps its (negative) time");
    assert_eq!(knee.keys[1].time_s, 0.0);
    let w = m.warnings.join("\n");
    assert!(
        w.contains(
            "keys before start_frame 1 are never played by Choregraphe (kept with negative times): LKneePitch (1)"
        ),
        "{w}"
    );
    assert!(w.contains("1 curve(s) have a key on start_frame 1, i.e. at t = 0"), "{w}");
    assert!(w.contains("muted curves (kept, marked muted, never played): HeadYaw"), "{w}");
}

#[test]
fn nested_and_disabled_timelines() {
    let inner = format!(
        "<Box name=\"Inner\" id=\"2\"><Timeline {TL}><ActuatorList>{}</ActuatorList></Timeline></Box>",
        curve("HeadYaw", "unit=\"0\"", "<Key frame=\"3\" value=\"1\" />\n")
    );
    let text = format!(
        "{PROJECT}<Box name=\"root\" id=\"-1\"><Timeline enable=\"0\"><BehaviorLayer name=\"l\"><BehaviorKeyframe name=\"k\" index=\"1\"><Diagram>\
         <Box name=\"Outer\" id=\"1\"><Timeline enable=\"1\" fps=\"10\" start_frame=\"0\"><BehaviorLayer name=\"l\"><BehaviorKeyframe name=\"k\" index=\"1\"><Diagram>{inner}</Diagram></BehaviorKeyframe></BehaviorLayer>\
         <ActuatorList>{}</ActuatorList></Timeline></Box>\
         <Box name=\"Off\" id=\"3\"><Timeline enable=\"0\" fps=\"25\"><ActuatorList>{}</ActuatorList></Timeline></Box>\
         </Diagram></BehaviorKeyframe></BehaviorLayer></Timeline></Box></ChoregrapheProject>",
        curve("HeadPitch", "unit=\"0\"", "<Key frame=\"5\" value=\"1\" />\n"),
        curve("HeadPitch", "unit=\"0\"", "<Key frame=\"5\" value=\"1\" />\n"),
    );
    let m = read_ok(&text);
    let names: Vec<_> = m.items.iter().map(|i| i.name.clone().unwrap()).collect();
    assert_eq!(names, ["root/Outer", "root/Outer/Inner"], "file order of the timelines");
    assert_eq!(m.items[0].timeline.fps, 10, "fps of the owning timeline");
    assert_eq!(m.items[0].timeline.curves[0].keys[0].time_s, 0.5);
    assert_eq!(m.items[1].timeline.curves[0].keys[0].time_s, 0.08);
    assert!(m.warnings.iter().any(|w| w.contains("`root/Off`: 1 key(s) in a disabled timeline")), "{:?}", m.warnings);
}

#[test]
fn security_refusals() {
    let bomb = "<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [<!ENTITY lol \"lol\"><!ENTITY lol2 \"&lol;&lol;&lol;\">]>\n<ChoregrapheBox xar_version=\"3\"><Box name=\"&lol2;\"/></ChoregrapheBox>";
    let err = read_err(bomb);
    assert!(err.starts_with("t.xar:2:1: document type declaration (`<!DOCTYPE …>`) refused"), "{err}");
    let deep = format!("<ChoregrapheBox xar_version=\"3\">{}", "<Box>".repeat(300));
    assert!(read_err(&deep).contains("nested more than 256 levels"));
    let many: String = (0..MAX_CURVES + 1).map(|_| "<ActuatorCurve actuator=\"HeadYaw\"/>").collect();
    let err = read_err(&doc(PROJECT, TL, &many));
    assert!(err.contains("more than 20000 ActuatorCurves"), "{err}");
    let err = read_err(&doc(PROJECT, TL, "<ActuatorCurve name=\"value\" mute=\"0\"/>"));
    assert!(err.contains("ActuatorCurve has no `actuator`"), "{err}");
}

#[test]
fn generations_follow_the_markers() {
    let gen_of = |text: &str| read_ok(text).generation.unwrap();
    let body = curve("HeadYaw", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n");
    let script =
        "<script language=\"4\">\n            <content>\n                <![CDATA[]]>\n</content>\n        </script>";
    let c = doc(PROJECT, TL, &body).replace("<Timeline ", &format!("{script}\n<Timeline "));
    assert!(gen_of(&c).starts_with("gen C (2.1-2.5: aldebaran-robotics.com namespace"), "{}", gen_of(&c));
    let d = doc(
        &format!("<ChoregrapheProject xmlns=\"{NAMESPACE_SOFTBANK}\" xar_version=\"3\">"),
        TL,
        &body.replace(" recordable=\"1\"", ""),
    );
    assert_eq!(gen_of(&d), "gen D (2.8: ald.softbankrobotics.com namespace, no `recordable`)");
    let indented = c.replace("\n</content>", "\n      </content>");
    assert!(gen_of(&indented).starts_with("gen D (2.8: aldebaran-robotics.com namespace, indented `</content>`"));
    let b = doc(PROJECT, TL, &body.replace("unit=\"0\"", "unit=\"-1\""));
    assert_eq!(gen_of(&b), "gen B (1.14/2.0: aldebaran-robotics.com namespace, unit=\"-1\")");
    let b2 = doc(PROJECT, TL, &body).replace(" localization=\"8\"", "");
    assert!(gen_of(&b2).contains("boxes without `localization`"));
    let a = doc(PROJECT, &format!("{TL} scale=\"10\""), &body.replace(" unit=\"0\"", " alwaysVisible=\"0\""));
    assert_eq!(gen_of(&a), "gen A (≤ 1.12: Timeline `scale`, ActuatorCurve without `unit`)");
}
