//! `stsc::plot`: the pictures parse as XML, hold the elements they promise,
//! put data where the axes say it is, and come out byte for byte the same.
//!
//! Coordinates are checked against the picture's own tick marks: each tick
//! carries its value (`data-value`) and sits at its pixel, so a value's
//! expected pixel is interpolated from the ticks, independently of the
//! plotting code's scales.

use std::collections::BTreeSet;
use std::sync::OnceLock;

use roxmltree::{Document, Node, ParsingOptions};
use stsc::plot::{self, PlotData, View};
use stsc::robot::Robot;
use stsc::stability::{CheckOptions, check};
use stsc::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};
use stsc::{CompileRequest, Compiled, compile};

/// The README's motion: standing up from an 11 cm chair, compiled once.
fn stand_11cm() -> &'static (Robot, Compiled) {
    static MOTION: OnceLock<(Robot, Compiled)> = OnceLock::new();
    MOTION.get_or_init(|| {
        let request = CompileRequest::new(Robot::nao_v5(), 0.11);
        let compiled = compile(&request).expect("11 cm compiles");
        (request.robot, compiled)
    })
}

fn data() -> PlotData<'static> {
    let (robot, compiled) = stand_11cm();
    PlotData::compiled(robot, compiled, "stand up from a chair 11 cm high")
}

fn parse(text: &str) -> Document<'_> {
    let options = ParsingOptions { allow_dtd: true, ..ParsingOptions::default() };
    Document::parse_with_options(text, options).unwrap_or_else(|e| panic!("not well-formed XML: {e}"))
}

fn elements<'a, 'i>(root: Node<'a, 'i>, tag: &str, class: &str) -> Vec<Node<'a, 'i>> {
    root.descendants()
        .filter(|n| n.has_tag_name(tag) && n.attribute("class").is_some_and(|c| c.split(' ').any(|c| c == class)))
        .collect()
}

fn panel<'a, 'i>(doc: &'a Document<'i>, name: &str) -> Node<'a, 'i> {
    let found: Vec<_> = doc.descendants().filter(|n| n.attribute("data-panel") == Some(name)).collect();
    assert_eq!(found.len(), 1, "one `{name}` panel");
    found[0]
}

fn num(node: Node<'_, '_>, attr: &str) -> f64 {
    let text = node.attribute(attr).unwrap_or_else(|| panic!("<{}> has no `{attr}`", node.tag_name().name()));
    text.parse().unwrap_or_else(|_| panic!("`{attr}` = `{text}` is not a number"))
}

/// The linear map value -> px that the ticks of `axis` under `root` define
/// (x ticks sit at `x1`, y ticks at `y1`), from the first and last tick.
fn axis_map(root: Node<'_, '_>, axis: &str) -> impl Fn(f64) -> f64 + use<> {
    let coord = if axis == "x" { "x1" } else { "y1" };
    let ticks: Vec<(f64, f64)> = elements(root, "line", "tick")
        .into_iter()
        .filter(|n| n.attribute("data-axis") == Some(axis))
        .map(|n| (num(n, "data-value"), num(n, coord)))
        .collect();
    assert!(ticks.len() >= 3, "{axis} axis has {} ticks", ticks.len());
    let ((v0, p0), (v1, p1)) = (ticks[0], ticks[ticks.len() - 1]);
    // Every tick agrees with the map (the axis is linear).
    for &(v, p) in &ticks {
        let want = p0 + (v - v0) * (p1 - p0) / (v1 - v0);
        assert!((p - want).abs() < 0.02, "tick {v} at {p}, the others put it at {want}");
    }
    move |v| p0 + (v - v0) * (p1 - p0) / (v1 - v0)
}

fn points(node: Node<'_, '_>) -> Vec<(f64, f64)> {
    node.attribute("points")
        .expect("points")
        .split(' ')
        .map(|pair| {
            let (x, y) = pair.split_once(',').expect("x,y");
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn distance_to_polyline(p: (f64, f64), line: &[(f64, f64)]) -> f64 {
    let seg = |a: (f64, f64), b: (f64, f64)| {
        let (ex, ey) = (b.0 - a.0, b.1 - a.1);
        let len2 = ex * ex + ey * ey;
        let u = if len2 > 0.0 { (((p.0 - a.0) * ex + (p.1 - a.1) * ey) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (p.0 - (a.0 + u * ex)).hypot(p.1 - (a.1 + u * ey))
    };
    if line.len() == 1 {
        return (p.0 - line[0].0).hypot(p.1 - line[0].1);
    }
    line.windows(2).map(|w| seg(w[0], w[1])).fold(f64::INFINITY, f64::min)
}

#[test]
fn the_stacked_svg_holds_every_panel() {
    let text = plot::svg(&data(), View::All);
    let doc = parse(&text);
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.tag_name().namespace(), Some("http://www.w3.org/2000/svg"));
    for name in ["header", "curves", "balance", "figure"] {
        panel(&doc, name);
    }
    // The panels are stacked: each lower one is translated further down.
    let offsets: Vec<f64> = ["curves", "balance", "figure"]
        .iter()
        .map(|name| {
            let t = panel(&doc, name).attribute("transform").expect("a stacked panel is translated");
            t.trim_start_matches("translate(0,").trim_end_matches(')').parse().unwrap()
        })
        .collect();
    assert!(offsets.windows(2).all(|w| w[0] < w[1]), "{offsets:?}");
    assert!(num(root, "height") > offsets[2], "the document is taller than its last panel's offset");
    assert!(!text.contains("<script"), "no scripts");
}

#[test]
fn every_driven_joint_has_one_curve_and_every_key_a_dot() {
    let (_, compiled) = stand_11cm();
    let text = plot::svg(&data(), View::Curves);
    let doc = parse(&text);
    let lines = elements(doc.root_element(), "polyline", "joint-curve");
    let drawn: Vec<&str> = lines.iter().map(|n| n.attribute("data-joint").unwrap()).collect();
    let joints: BTreeSet<&str> = compiled.timeline.curves.iter().map(|c| c.joint.as_str()).collect();
    assert_eq!(drawn.len(), joints.len(), "one polyline per joint");
    assert_eq!(drawn.iter().copied().collect::<BTreeSet<_>>(), joints);
    let keys: usize = compiled.timeline.curves.iter().map(|c| c.keys.len()).sum();
    assert_eq!(elements(doc.root_element(), "circle", "key").len(), keys, "one dot per keyframe");
    // Limbs in small multiples, each with its own legend.
    let groups: Vec<&str> =
        elements(doc.root_element(), "g", "multiple").iter().map(|n| n.attribute("data-group").unwrap()).collect();
    assert_eq!(groups, ["Left leg", "Right leg", "Left arm", "Right arm", "Head"]);
    // The plan's three phases are shaded in every multiple.
    assert_eq!(elements(doc.root_element(), "rect", "phase").len(), 3 * groups.len());
}

#[test]
fn a_keyframe_dot_sits_at_its_time_and_angle() {
    let (_, compiled) = stand_11cm();
    let text = plot::svg(&data(), View::Curves);
    let doc = parse(&text);
    let knee = compiled.timeline.curve("LKneePitch").unwrap();
    let multiple = elements(doc.root_element(), "g", "multiple")
        .into_iter()
        .find(|n| n.attribute("data-group") == Some("Left leg"))
        .unwrap();
    let (tx, vy) = (axis_map(multiple, "x"), axis_map(multiple, "y"));
    let curve = elements(multiple, "g", "curve").into_iter().find(|n| n.attribute("data-joint") == Some("LKneePitch"));
    let dots = elements(curve.unwrap(), "circle", "key");
    assert_eq!(dots.len(), knee.keys.len());
    for (dot, key) in dots.iter().zip(&knee.keys) {
        let (x, y) = (tx(key.time_s), vy(key.value.to_degrees()));
        assert!((num(*dot, "cx") - x).abs() < 0.02 && (num(*dot, "cy") - y).abs() < 0.02, "key at {} s", key.time_s);
    }
    // And the curve passes through the value ALMotion plays between keys.
    let line = elements(multiple, "polyline", "joint-curve")
        .into_iter()
        .find(|n| n.attribute("data-joint") == Some("LKneePitch"))
        .unwrap();
    let pts = points(line);
    for t in [1.13, 2.5, 3.77] {
        let p = (tx(t), vy(knee.evaluate(t).to_degrees()));
        assert!(
            distance_to_polyline(p, &pts) < 0.15,
            "LKneePitch at {t} s is {} px off",
            distance_to_polyline(p, &pts)
        );
    }
}

#[test]
fn the_seat_off_line_is_at_the_reports_time() {
    let (_, compiled) = stand_11cm();
    let seat_off = compiled.check.seat_off_s.expect("the motion leaves the seat");
    let text = plot::svg(&data(), View::Balance);
    let doc = parse(&text);
    let balance = panel(&doc, "balance");
    let tx = axis_map(balance, "x");
    let lines = elements(balance, "line", "seat-off");
    assert_eq!(lines.len(), 1);
    let x = num(lines[0], "x1");
    assert_eq!(x, num(lines[0], "x2"), "vertical");
    assert!((x - tx(seat_off)).abs() < 0.02, "seat-off at {x} px, the axis puts {seat_off} s at {}", tx(seat_off));
    assert_eq!(num(lines[0], "data-time-s"), seat_off);
    // The time on the seat is hatched up to the seat-off.
    let seated = elements(balance, "rect", "seated");
    assert_eq!(seated.len(), 1);
    assert!(num(seated[0], "data-to-s") < seat_off && num(seated[0], "data-from-s") == 0.0);
    assert_eq!(balance.attribute("data-verdict"), Some(compiled.check.verdict.name()));
    let title: String =
        balance.descendants().filter(|n| n.is_text()).filter_map(|n| n.text()).collect::<Vec<_>>().join(" ");
    assert!(title.contains("Balance: stands"), "{title}");
    assert!(title.contains(&compiled.check.reason[1..40]), "the reason is in the subtitle");
}

#[test]
fn com_and_cop_samples_map_to_their_pixels() {
    let (_, compiled) = stand_11cm();
    let samples = &compiled.check.samples;
    let text = plot::svg(&data(), View::Balance);
    let doc = parse(&text);
    let balance = panel(&doc, "balance");
    let (tx, vy) = (axis_map(balance, "x"), axis_map(balance, "y"));
    let com = elements(balance, "polyline", "com-x");
    assert_eq!(com.len(), 1, "one CoM line");
    let com = points(com[0]);
    let cop: Vec<Vec<(f64, f64)>> = elements(balance, "polyline", "cop-x").into_iter().map(points).collect();
    assert_eq!(cop.len(), 2, "the CoP on the seat, then off it");
    for k in [0, 95, 200, samples.len() / 2, samples.len() - 1] {
        let s = &samples[k];
        let p = (tx(s.time_s), vy(s.com_m[0] * 100.0));
        let d = distance_to_polyline(p, &com);
        assert!(d < 0.15, "CoM sample {k} ({} s, {} m) is {d} px off the line", s.time_s, s.com_m[0]);
        let q = (tx(s.time_s), vy(s.cop_m[0] * 100.0));
        let d = cop.iter().map(|l| distance_to_polyline(q, l)).fold(f64::INFINITY, f64::min);
        assert!(d < 0.15, "CoP sample {k} is {d} px off the line");
    }
    // The support polygon's band: its Middle region spans Table 1's -2..2 cm.
    let middle =
        elements(balance, "polygon", "region").into_iter().find(|n| n.attribute("data-region") == Some("middle"));
    let ys: Vec<f64> = points(middle.expect("a Middle band")).iter().map(|p| p.1).collect();
    let (top, bottom) = (ys.iter().cloned().fold(f64::INFINITY, f64::min), ys.iter().cloned().fold(0.0, f64::max));
    assert!((top - vy(2.0)).abs() < 0.02 && (bottom - vy(-2.0)).abs() < 0.02, "{top} {bottom}");
}

#[test]
fn figures_stand_at_the_phase_boundaries_sitting_first_and_upright_last() {
    let (robot, compiled) = stand_11cm();
    let text = plot::svg(&data(), View::Figure);
    let doc = parse(&text);
    let figure = panel(&doc, "figure");
    let figures = elements(figure, "g", "figure");
    assert!((5..=7).contains(&figures.len()), "{} figures", figures.len());
    let times: Vec<f64> = figures.iter().map(|f| num(*f, "data-time-s")).collect();
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    for p in &compiled.phase_plan.phases {
        for t in [p.start_s, p.end_s] {
            assert!(times.iter().any(|x| (x - t).abs() < 1e-9), "a figure at the boundary {t} s: {times:?}");
        }
    }
    // Scale from the 10 cm bar, the floor from its line.
    let bar = elements(figure, "line", "scale-bar-line")[0];
    let px_per_m = (num(bar, "x2") - num(bar, "x1")) / 0.1;
    let sample_at = |t: f64| {
        compiled.check.samples.iter().min_by(|a, b| (a.time_s - t).abs().total_cmp(&(b.time_s - t).abs())).unwrap()
    };
    let height_of = |f: Node<'_, '_>, y: f64| (num(elements(f, "line", "floor")[0], "y1") - y) / px_per_m;
    let hip_of = |f: Node<'_, '_>| {
        let leg =
            elements(f, "polyline", "segment").into_iter().find(|n| n.attribute("data-part") == Some("right-leg"));
        points(leg.expect("a right leg"))[0]
    };
    let (first, last) = (figures[0], figures[figures.len() - 1]);
    // Seated: the hip axis where the check has it, the clearance above the seat.
    let s = sample_at(times[0]);
    assert!(s.seated);
    assert!((height_of(first, hip_of(first).1) - s.hip_floor_m).abs() < 2e-4, "hip height");
    let seat = elements(first, "rect", "seat")[0];
    // The seat the check judged: the lowest of 11 +/- 0.5 cm.
    let judged = compiled.check.chair_height_m.unwrap();
    assert!((judged - 0.105).abs() < 1e-12, "{judged}");
    assert!((height_of(first, num(seat, "y")) - judged).abs() < 1e-4, "seat top at 10.5 cm");
    let clearance = height_of(first, hip_of(first).1) - height_of(first, num(seat, "y"));
    assert!((clearance - robot.seat.hip_above_seat_m).abs() < 0.003, "hips {clearance} m above the seat");
    // Upright at the end: hips high, head well above them.
    let s = sample_at(times[times.len() - 1]);
    assert!(!s.seated);
    assert!((height_of(last, hip_of(last).1) - s.hip_floor_m).abs() < 2e-4);
    let head = elements(last, "circle", "head")[0];
    assert!(height_of(last, num(head, "cy")) - s.hip_floor_m > 0.2, "the head is over the hips");
    // Each figure's CoM marker is the check's CoM at that instant.
    for (f, &t) in figures.iter().zip(&times) {
        let com = elements(*f, "circle", "com")[0];
        let s = sample_at(t);
        assert!((num(com, "data-x-m") - s.com_m[0]).abs() < 1e-5, "CoM x at {t} s");
        assert!((height_of(*f, num(com, "cy")) - s.com_m[2]).abs() < 2e-4, "CoM height at {t} s");
    }
}

#[test]
fn figures_draw_the_shells_and_the_chair_where_the_check_has_them() {
    let (robot, compiled) = stand_11cm();
    let text = plot::svg(&data(), View::Figure);
    let doc = parse(&text);
    let figures = elements(panel(&doc, "figure"), "g", "figure");
    let bar = elements(panel(&doc, "figure"), "line", "scale-bar-line")[0];
    let px_per_m = (num(bar, "x2") - num(bar, "x1")) / 0.1;
    let chair = compiled.check.chair.expect("a chair");
    for f in &figures {
        let t = num(*f, "data-time-s");
        // One outline per shell of the robot description.
        assert_eq!(shell_nodes(*f), robot.shells.len(), "shells at {t} s");
        // The chair's parts: the board and four legs of the stool, as wide
        // as the chair is deep and as high as it is.
        let board = elements(*f, "rect", "seat")[0];
        assert_eq!(board.attribute("data-part"), Some("seat board"));
        assert!((num(board, "width") / px_per_m - chair.depth_m).abs() < 1e-3, "seat depth at {t} s");
        assert!((num(board, "height") / px_per_m - chair.board_thickness_m).abs() < 1e-3, "board at {t} s");
        assert_eq!(elements(*f, "rect", "chair-part").len(), 4, "legs at {t} s");
        // The clearance under the figure is the check's at that sample.
        let s =
            compiled.check.samples.iter().min_by(|a, b| (a.time_s - t).abs().total_cmp(&(b.time_s - t).abs())).unwrap();
        let note = elements(*f, "text", "clearance")[0].text().unwrap().trim().to_string();
        let mm = s.chair_clearance_m.expect("a clearance") * 1000.0;
        assert_eq!(note, format!("to the chair {mm:.1} mm"), "at {t} s");
    }
}

/// The shells a figure draws: circles, polylines and polygons of class
/// `shell`.
fn shell_nodes(f: Node<'_, '_>) -> usize {
    ["circle", "polyline", "polygon"].iter().map(|tag| elements(f, tag, "shell").len()).sum()
}

#[test]
fn the_html_page_is_self_contained() {
    let text = plot::html(&data(), View::All);
    assert!(text.starts_with("<!DOCTYPE html>\n"));
    let doc = parse(&text);
    let svgs: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("svg")).collect();
    assert_eq!(svgs.len(), 3, "three inline pictures");
    for name in ["curves", "balance", "figure"] {
        panel(&doc, name);
    }
    assert!(doc.descendants().any(|n| n.has_tag_name("style")), "inline CSS");
    for bad in ["<script", "src=", "href=", "<link", "@import", "url(http"] {
        assert!(!text.contains(bad), "`{bad}` in a self-contained page");
    }
    // The summary table: verdict, seat-off, minimum margin, violations.
    let (_, compiled) = stand_11cm();
    let rows: Vec<(String, String)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("tr"))
        .map(|tr| {
            let cell = |tag: &str| {
                tr.children()
                    .find(|c| c.has_tag_name(tag))
                    .map(|c| c.descendants().filter(|d| d.is_text()).filter_map(|d| d.text()).collect::<String>())
            };
            (cell("th").unwrap_or_default(), cell("td").unwrap_or_default())
        })
        .collect();
    let row = |name: &str| rows.iter().find(|r| r.0 == name).map(|r| r.1.clone()).unwrap_or_default();
    assert_eq!(row("Verdict"), compiled.check.verdict.name());
    let seat_off = compiled.check.seat_off_s.unwrap();
    assert_eq!(row("Seat-off"), format!("{seat_off:.2} s"));
    let margin_mm = compiled.check.min_margin_unseated_m.unwrap() * 1000.0;
    assert!(
        row("Min margin off the seat").starts_with(&format!("{margin_mm:.1} mm")),
        "{}",
        row("Min margin off the seat")
    );
    assert_eq!(row("Violations"), "none");
}

#[test]
fn output_is_deterministic() {
    let a = plot::svg(&data(), View::All);
    let b = plot::svg(&data(), View::All);
    assert_eq!(a, b);
    // A fresh compile gives the same bytes too.
    let request = CompileRequest::new(Robot::nao_v5(), 0.11);
    let again = compile(&request).unwrap();
    let fresh = PlotData::compiled(&request.robot, &again, "stand up from a chair 11 cm high");
    assert_eq!(plot::svg(&fresh, View::All), a);
    assert_eq!(plot::html(&fresh, View::All), plot::html(&data(), View::All));
}

fn key(t: f64, v: f64) -> Key {
    Key {
        time_s: t,
        value: v,
        left: Handle::flat(Interpolation::Bezier, -0.2),
        right: Handle::flat(Interpolation::Bezier, 0.2),
    }
}

/// A short hand-made motion: a standing crouch and back, 1.2 s.
fn crouch() -> Timeline {
    let curve = |joint: &str, a: f64, b: f64| Curve {
        joint: joint.into(),
        unit: CurveUnit::Radian,
        muted: false,
        keys: vec![key(0.2, a), key(0.7, b), key(1.2, a)],
    };
    Timeline {
        fps: 25,
        start_frame: 0,
        curves: vec![
            curve("LHipPitch", -0.2, -0.7),
            curve("RHipPitch", -0.2, -0.7),
            curve("LKneePitch", 0.4, 1.2),
            curve("RKneePitch", 0.4, 1.2),
            curve("LAnklePitch", -0.2, -0.6),
            curve("RAnklePitch", -0.2, -0.6),
        ],
    }
}

#[test]
fn snapshot_of_the_balance_of_a_short_crouch() {
    let robot = Robot::nao_v5();
    let timeline = crouch();
    let options = CheckOptions { step_s: 0.05, ..CheckOptions::default() };
    let report = check(&robot, &timeline, &options);
    let data = PlotData::new(&robot, &timeline, &report, "a crouch");
    let text = plot::svg(&data, View::Balance);
    parse(&text);
    insta::assert_snapshot!("balance_short_crouch", text);
}

/// No attribute of `doc` holds `nan` or `inf` (as a whole token).
fn assert_all_numbers_finite(doc: &Document<'_>, name: &str) {
    for node in doc.descendants().filter(|n| n.is_element()) {
        for attr in node.attributes() {
            let bad = attr
                .value()
                .split([' ', ',', '(', ')'])
                .any(|t| matches!(t.to_ascii_lowercase().as_str(), "nan" | "inf" | "-inf" | "infinity"));
            assert!(!bad, "{name}: <{} {}=\"{}\">", node.tag_name().name(), attr.name(), attr.value());
        }
    }
}

#[test]
fn odd_timelines_still_draw() {
    let robot = Robot::nao_v5();
    let mut nan = crouch();
    nan.curves[0].keys[1].value = f64::NAN;
    let mut odd = crouch();
    odd.curves[1].keys.clear();
    odd.curves[2].keys.truncate(1);
    odd.curves[3].muted = true;
    odd.curves.push(Curve { joint: "Tail".into(), unit: CurveUnit::Radian, muted: false, keys: vec![key(0.5, 1e6)] });
    odd.curves.push(Curve { joint: "LHand".into(), unit: CurveUnit::Ratio, muted: false, keys: vec![key(0.0, 0.3)] });
    let many = Timeline {
        fps: 25,
        start_frame: 0,
        curves: (0..40)
            .map(|i| Curve {
                joint: format!("Extra{i}"),
                unit: CurveUnit::Radian,
                muted: false,
                keys: vec![key(0.1, 0.0), key(2.0, f64::from(i))],
            })
            .collect(),
    };
    let empty = Timeline { fps: 25, start_frame: 0, curves: vec![] };
    let far = Timeline {
        fps: 25,
        start_frame: 0,
        curves: vec![Curve {
            joint: "HeadYaw".into(),
            unit: CurveUnit::Radian,
            muted: false,
            keys: vec![key(-5.0, 0.0), key(1e3, 0.1)],
        }],
    };
    for (name, timeline) in [("nan", nan), ("odd", odd), ("many", many), ("empty", empty), ("far", far)] {
        let options = CheckOptions { step_s: 0.05, ..CheckOptions::default() };
        let report = check(&robot, &timeline, &options);
        let mut data = PlotData::new(&robot, &timeline, &report, name);
        for view in [View::All, View::Curves, View::Balance, View::Figure] {
            let text = plot::svg(&data, view);
            let doc = parse(&text);
            assert_all_numbers_finite(&doc, name);
            if view == View::Figure {
                assert!(!elements(doc.root_element(), "g", "figure").is_empty(), "{name}: figures");
            }
        }
        data.phases = vec![plot::Phase { name: "zero".into(), start_s: 0.5, end_s: 0.5 }];
        parse(&plot::html(&data, View::All));
    }
}

#[test]
#[cfg_attr(not(stsc_chromium), ignore = "needs chromium")]
fn rendering_with_chromium_gives_a_png() {
    let chromium = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            std::process::Command::new("sh")
                .args(["-c", &format!("command -v {c}")])
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .expect("this test needs chromium, chromium-browser or google-chrome on the path");
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("balance.svg");
    std::fs::write(&svg, plot::svg(&data(), View::Balance)).unwrap();
    let png = dir.path().join("balance.png");
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/render-plots.sh");
    let out =
        std::process::Command::new("bash").arg(&script).arg(&svg).arg(&png).env("CHROMIUM", chromium).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "a PNG");
    // The PNG's width (IHDR) is the picture's.
    let width = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    assert_eq!(width, 1200);
}

/// A tiny real map (2 heights x 2 distances, 2 trials per cell), through
/// the JSON `stsc sweep --format json` writes, back into the sweep plots.
fn tiny_map() -> &'static (Vec<stsc::sweep::SweepRow>, String) {
    static MAP: OnceLock<(Vec<stsc::sweep::SweepRow>, String)> = OnceLock::new();
    MAP.get_or_init(|| {
        use stsc::sweep::{SweepTrials, TableFormat, grid, render_map, sweep_with};
        let robot = Robot::nao_v5();
        let mut template = CompileRequest::new(robot.clone(), 0.11);
        template.planner.tuck_feet = false;
        let trials = SweepTrials { model: robot.trials, n: 2, seed: 3 };
        let sim = stsc::simulate::SimOptions { chair: Some(template.chair), ..Default::default() };
        let points = grid(&[0.10, 0.11], Some(&[0.0, 0.06]));
        let rows = sweep_with(&template, &points, Some(&sim), Some(&trials), &|| {});
        let json = render_map(&rows, TableFormat::Json);
        (rows, json)
    })
}

fn tick_at(root: Node<'_, '_>, axis: &str, value: &str) -> f64 {
    let coord = if axis == "x" { "x1" } else { "y1" };
    let found: Vec<f64> = elements(root, "line", "tick")
        .into_iter()
        .filter(|n| n.attribute("data-axis") == Some(axis) && n.attribute("data-value") == Some(value))
        .map(|n| num(n, coord))
        .collect();
    assert_eq!(found.len(), 1, "one {axis} tick `{value}`");
    found[0]
}

#[test]
fn the_sweep_map_puts_every_cell_where_its_coordinates_are() {
    use stsc::plot::sweep::{SweepView, parse_sweep, sweep_svg};
    let (rows, json) = tiny_map();
    let file = parse_sweep("map.json", json).unwrap();
    let text = sweep_svg(std::slice::from_ref(&file), SweepView::Map).unwrap();
    assert_eq!(text, sweep_svg(std::slice::from_ref(&file), SweepView::Map).unwrap(), "deterministic");
    let doc = parse(&text);
    let map = panel(&doc, "sweep-map");
    let cells = elements(map, "rect", "map-cell");
    assert_eq!(cells.len(), rows.len());
    let mut refused = 0;
    for row in rows {
        let chair = format!("{:.2}", row.chair_height_m * 100.0);
        let ankle = format!("{:.2}", row.ankle_from_edge_m.unwrap() * 100.0);
        let cell = cells
            .iter()
            .find(|c| c.attribute("data-chair-cm") == Some(&chair) && c.attribute("data-ankle-cm") == Some(&ankle))
            .unwrap_or_else(|| panic!("no cell for {chair} x {ankle}"));
        let (cx, cy) = (num(*cell, "x") + num(*cell, "width") / 2.0, num(*cell, "y") + num(*cell, "height") / 2.0);
        assert!((cx - tick_at(map, "x", &format!("{:.1}", row.ankle_from_edge_m.unwrap() * 100.0))).abs() < 0.02);
        assert!((cy - tick_at(map, "y", &chair)).abs() < 0.02);
        match row.result() {
            Err(_) => {
                refused += 1;
                assert_eq!(cell.attribute("data-value"), Some("refused"));
            }
            Ok(r) => {
                let t = r.simulated.as_ref().unwrap().trials.as_ref().unwrap();
                assert!((num(*cell, "data-value") - t.success_rate).abs() < 1e-4, "{chair} x {ankle}");
                assert_eq!(cell.attribute("data-trials"), Some("2"));
                assert_eq!(cell.attribute("data-successes"), Some(t.successes.to_string().as_str()));
            }
        }
    }
    assert!(refused >= 1 && refused < rows.len(), "the tiny map has both kinds of cell: {refused} refused");
    // Each cell's number is printed inside it.
    let labels: Vec<&str> = elements(map, "text", "map-label").iter().filter_map(|t| t.text()).map(str::trim).collect();
    assert_eq!(labels.len(), rows.len());
    assert!(labels.iter().all(|l| *l == "refused" || l.ends_with(" %")), "{labels:?}");
    // The highest chair is the top row.
    assert!(tick_at(map, "y", "11.00") < tick_at(map, "y", "10.00"));
}

#[test]
fn the_success_rate_points_and_intervals_sit_on_the_axes() {
    use stsc::plot::sweep::{SweepView, parse_sweep, sweep_svg};
    let (rows, json) = tiny_map();
    let file = parse_sweep("map.json", json).unwrap();
    let doc_text = sweep_svg(std::slice::from_ref(&file), SweepView::All).unwrap();
    let doc = parse(&doc_text);
    assert_eq!(
        doc.descendants().filter_map(|n| n.attribute("data-panel")).collect::<Vec<_>>(),
        ["header", "sweep-rate", "sweep-map"]
    );
    let rate = panel(&doc, "sweep-rate");
    let (x, y) = (axis_map(rate, "x"), axis_map(rate, "y"));
    let series = elements(rate, "g", "rate-series");
    // One series per ankle distance that has trials (the refused column has none).
    let with_trials: BTreeSet<u64> =
        rows.iter().filter(|r| r.result().is_ok()).map(|r| r.ankle_from_edge_m.unwrap().to_bits()).collect();
    assert_eq!(series.len(), with_trials.len());
    let points = elements(rate, "circle", "rate-point");
    let intervals = elements(rate, "line", "rate-interval");
    let checked: Vec<_> = rows.iter().filter_map(|r| r.result().ok().map(|res| (r, res))).collect();
    assert_eq!(points.len(), checked.len());
    for (p, i) in points.iter().zip(&intervals) {
        let h: f64 = num(*p, "data-chair-cm");
        let (row, res) = checked
            .iter()
            .find(|(r, res)| {
                (r.chair_height_m * 100.0 - h).abs() < 1e-9
                    && (res.simulated.as_ref().unwrap().trials.as_ref().unwrap().success_rate * 100.0
                        - num(*p, "data-rate"))
                    .abs()
                        < 1e-6
            })
            .expect("a point per checked cell");
        let t = res.simulated.as_ref().unwrap().trials.as_ref().unwrap();
        // Series sit side by side (`data-dodge-px`) around the height.
        let dodge = num(*p, "data-dodge-px");
        assert!(dodge.abs() <= 3.0 * series.len() as f64, "{dodge}");
        assert!((num(*p, "cx") - dodge - x(row.chair_height_m * 100.0)).abs() < 0.02);
        assert!((num(*p, "cy") - y(t.success_rate * 100.0)).abs() < 0.02);
        assert!((num(*i, "x1") - num(*p, "cx")).abs() < 0.02);
        assert!((num(*i, "y1") - y(t.interval_95[0] * 100.0)).abs() < 0.02);
        assert!((num(*i, "y2") - y(t.interval_95[1] * 100.0)).abs() < 0.02);
    }
}

#[test]
fn a_json_that_is_not_a_sweep_is_one_line_naming_what_is_wrong() {
    use stsc::plot::sweep::parse_sweep;
    for (text, want) in [
        ("{\"a\": 1}", "bad.json: not a sweep: the top level is an object, not an array of rows"),
        ("[]", "the sweep has no rows"),
        ("[3]", "row 1 is not a sweep row: it is a number, not an object"),
        ("[{\"outcome\": \"checked\"}]", "row 1 is not a sweep row: no positive number `chair_height_m`"),
        ("[{\"chair_height_m\": 0.1, \"outcome\": \"walked\"}]", "no `outcome` `checked` or `failed`"),
        (
            "[{\"chair_height_m\": 0.1, \"outcome\": \"checked\", \"verdict\": \"stands\", \"simulated\": {\"verdict\": \"stood\", \"trials\": {\"trials\": 2, \"successes\": 3, \"success_rate\": 1.5, \"interval_95\": [0, 1]}}}]",
            "`simulated.trials` needs",
        ),
        ("[1,", "bad.json:1:3: EOF while parsing"),
    ] {
        let err = parse_sweep("bad.json", text).unwrap_err();
        let msg = err.to_string();
        assert_eq!(err.exit_status(), 2);
        assert!(msg.contains(want), "{text}: {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
    // A sweep without trials has no rate to plot, and a 1-D sweep no map.
    let one_d = "[{\"chair_height_m\": 0.1, \"outcome\": \"checked\", \"verdict\": \"stands\"}]";
    let file = parse_sweep("one.json", one_d).unwrap();
    let rate = stsc::plot::sweep::sweep_svg(std::slice::from_ref(&file), stsc::plot::sweep::SweepView::Rate);
    assert!(rate.unwrap_err().to_string().contains("holds no trials' success rates"));
    let map = stsc::plot::sweep::sweep_svg(std::slice::from_ref(&file), stsc::plot::sweep::SweepView::Map);
    assert!(map.unwrap_err().to_string().contains("is not a map"));
}
