//! The Choregraphe writers (`.xar`, project folder, `.cbl`):
//!
//! * **structure** against the real 2.x files of the corpus, parsed with
//!   roxmltree (an independent XML parser, so every output is also checked
//!   for well-formedness). The expected element names, attribute lists and
//!   wiring are computed from the real files here, not written down. The
//!   references are the 2.8 project `JishnuSetia_Nao-Dance-GAD-V1`, the
//!   libqicore 1.14 sample, the DanceBot `arm_dance.crg` (2.0) and, for the
//!   `Tangent` element that none of those has, Silverbotak `Listening_4`
//!   (the NAO6 animation package). Deliberate differences are asserted as
//!   such: the writer emits generation C, so its curves keep `recordable`
//!   (which the 2.8 file drops), its `</content>` closes at column 1 and it
//!   indents by 4 (the 2.8 file: indented, 2), its `.pml` is format 4
//!   without `Translations`, and its tooltips are its own text.
//! * **round trips** through the readers: times exact, values and handles
//!   within the 6 significant digits the xar holds;
//! * **snapshots** of the bytes (insta, `tests/suite/snapshots/`).

use crate::common;

use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;

use proptest::prelude::*;
use stsc::emit::{cbl, chair_box, project, xar as xar_out};
use stsc::read::{InputFormat, archive, project as project_in, xar as xar_in};
use stsc::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

const FPS: u32 = 25;

/// A key on frame `frame` (start frame 1) with explicit handles given in
/// frames and curve units.
fn key(frame: u32, value: f64, left: (Interpolation, f64, f64), right: (Interpolation, f64, f64)) -> Key {
    let fps = f64::from(FPS);
    Key {
        time_s: f64::from(frame - 1) / fps,
        value,
        left: Handle { interpolation: left.0, dt_s: left.1 / fps, dv: left.2 },
        right: Handle { interpolation: right.0, dt_s: right.1 / fps, dv: right.2 },
    }
}

/// A small hand-made sit-to-stand-like timeline: explicit Bezier handles
/// (one third of each gap), a linear and a constant handle, a hand, a muted
/// curve, curves out of name order.
fn sample() -> Timeline {
    use Interpolation::*;
    let deg = std::f64::consts::PI / 180.0;
    let curve = |joint: &str, unit, muted, keys| Curve { joint: joint.into(), unit, muted, keys };
    Timeline {
        fps: FPS,
        start_frame: 1,
        curves: vec![
            curve(
                "RKneePitch",
                CurveUnit::Radian,
                false,
                vec![
                    key(26, 90.0 * deg, (Bezier, -25.0 / 3.0, 0.0), (Bezier, 25.0 / 3.0, -5.0 * deg)),
                    key(51, 45.0 * deg, (Bezier, -25.0 / 3.0, 10.0 * deg), (Bezier, 25.0 / 3.0, -10.0 * deg)),
                    key(76, -5.0 * deg, (Bezier, -25.0 / 3.0, 0.0), (Bezier, 0.0, 0.0)),
                ],
            ),
            curve(
                "LHipPitch",
                CurveUnit::Radian,
                false,
                vec![
                    key(13, -75.5 * deg, (Bezier, -4.0, 0.0), (Linear, 0.0, 0.0)),
                    key(40, -20.25 * deg, (Linear, 0.0, 0.0), (Constant, 3.0, 0.0)),
                    key(76, -7.0 * deg, (Bezier, -12.0, 0.0), (Bezier, 0.0, 0.0)),
                ],
            ),
            curve("LHand", CurveUnit::Ratio, false, vec![key(2, 0.25, (Bezier, -1.0 / 3.0, 0.0), (Bezier, 0.0, 0.0))]),
            curve(
                "HeadYaw",
                CurveUnit::Radian,
                true,
                vec![key(26, 0.1, (BezierAuto, -25.0 / 3.0, 0.0), (BezierAuto, 0.0, 0.0))],
            ),
        ],
    }
}

fn options() -> xar_out::XarOptions {
    xar_out::XarOptions {
        box_name: "Stand up".into(),
        tooltip: "Sit-to-stand\nfor a 10 cm chair".into(),
        ..Default::default()
    }
}

// ---------------------------------------------------------------- structure

/// Ordered attribute names of an element.
fn attrs(n: roxmltree::Node) -> Vec<String> {
    n.attributes().map(|a| a.name().to_string()).collect()
}

/// Element name → every ordered attribute list seen for it.
fn attribute_lists(docs: &[&roxmltree::Document]) -> BTreeMap<String, BTreeSet<Vec<String>>> {
    let mut out: BTreeMap<String, BTreeSet<Vec<String>>> = BTreeMap::new();
    for doc in docs {
        for n in doc.descendants().filter(|n| n.is_element()) {
            out.entry(n.tag_name().name().to_string()).or_default().insert(attrs(n));
        }
    }
    out
}

/// Child element names, consecutive repeats folded (`Input Input` → `Input`).
fn child_pattern(n: roxmltree::Node) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for c in n.children().filter(|c| c.is_element()) {
        let name = c.tag_name().name().to_string();
        if out.last() != Some(&name) {
            out.push(name);
        }
    }
    out
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> roxmltree::Node<'a, 'i> {
    n.children().find(|c| c.has_tag_name(name)).unwrap_or_else(|| panic!("no <{name}> under <{}>", n.tag_name().name()))
}

/// The box called `name` and its `Timeline` child.
fn timeline_box<'a, 'i>(doc: &'a roxmltree::Document<'i>, name: &str) -> roxmltree::Node<'a, 'i> {
    doc.descendants().find(|n| n.has_tag_name("Box") && n.attribute("name") == Some(name)).unwrap()
}

/// (inputowner, indexofinput, outputowner, indexofoutput) of a diagram's links.
fn links(diagram: roxmltree::Node) -> BTreeSet<[String; 4]> {
    diagram
        .children()
        .filter(|n| n.has_tag_name("Link"))
        .map(|l| {
            ["inputowner", "indexofinput", "outputowner", "indexofoutput"].map(|a| l.attribute(a).unwrap().to_string())
        })
        .collect()
}

/// The IOs of a box without their free-text tooltips.
fn ios(b: roxmltree::Node) -> Vec<Vec<(String, String)>> {
    b.children()
        .filter(|n| n.has_tag_name("Input") || n.has_tag_name("Output"))
        .map(|n| {
            let mut v: Vec<(String, String)> = n
                .attributes()
                .filter(|a| a.name() != "tooltip")
                .map(|a| (a.name().to_string(), a.value().to_string()))
                .collect();
            v.insert(0, ("element".into(), n.tag_name().name().into()));
            v
        })
        .collect()
}

fn root_box<'a, 'i>(doc: &'a roxmltree::Document<'i>) -> roxmltree::Node<'a, 'i> {
    doc.root_element().children().find(|n| n.has_tag_name("Box")).unwrap()
}

/// The name of the Input or Output `id` of box `b`.
fn io_name(b: roxmltree::Node, kind: &str, id: &str) -> String {
    b.children()
        .find(|n| n.has_tag_name(kind) && n.attribute("id") == Some(id))
        .and_then(|n| n.attribute("name"))
        .unwrap()
        .to_string()
}

struct References {
    jishnu: String,
    qicore: String,
    arm_dance: String,
    listening: String,
}

fn references() -> References {
    let dir = common::corpus();
    let read = |p: &str| std::fs::read_to_string(dir.join(p)).unwrap();
    let crg = dir.join("xar/matteonestola_DanceBot__CRG_Positions-arm_dance.crg");
    let unpacked = archive::unpack(&std::fs::read(crg).unwrap(), "arm_dance.crg", &Default::default()).unwrap();
    let arm_dance =
        String::from_utf8(unpacked.data.iter().find(|f| f.path == "behavior.xar").unwrap().bytes.clone()).unwrap();
    References {
        jishnu: read("projects/JishnuSetia_Nao-Dance-GAD-V1/behavior_1/behavior.xar"),
        qicore: read("projects/aldebaran_libqicore__xarconverter-tests-behavior1/behavior.xar"),
        arm_dance,
        listening: read("xar/rsait_Silverbotak__animations-Sit-BodyTalk-Listening-Listening_4-behavior.xar"),
    }
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn written_xar_has_the_structure_of_real_2x_files() {
    let r = references();
    let (jishnu, qicore, arm, listening) = (
        roxmltree::Document::parse(&r.jishnu).unwrap(),
        roxmltree::Document::parse(&r.qicore).unwrap(),
        roxmltree::Document::parse(&r.arm_dance).unwrap(),
        roxmltree::Document::parse(&r.listening).unwrap(),
    );
    let text = xar_out::write(&sample(), &options()).unwrap();
    let ours = roxmltree::Document::parse(&text).expect("the written xar is well-formed XML");

    // Every element name and every ordered attribute list we write occurs
    // in a real file.
    let seen = attribute_lists(&[&jishnu, &qicore, &arm, &listening]);
    let written = attribute_lists(&[&ours]);
    for (element, lists) in &written {
        let real = seen.get(element).unwrap_or_else(|| panic!("<{element}> occurs in no real file"));
        for list in lists {
            assert!(real.contains(list), "<{element} {list:?}>: real files have {real:?}");
        }
    }
    for element in ["Box", "Input", "Output", "Timeline", "ActuatorList", "ActuatorCurve", "Key", "Tangent", "Link"] {
        assert!(written.contains_key(element), "the writer writes <{element}>");
    }

    // Deliberate difference: gen C keeps `recordable`, which the 2.8 file drops.
    let curve_attrs = |doc: &roxmltree::Document| -> BTreeSet<Vec<String>> {
        doc.descendants().filter(|n| n.has_tag_name("ActuatorCurve")).map(attrs).collect()
    };
    assert!(curve_attrs(&jishnu).iter().all(|a| !a.contains(&"recordable".to_string())));
    assert_eq!(curve_attrs(&ours), curve_attrs(&qicore), "ActuatorCurve as in gen B/C");

    // The Timeline box is laid out as Choregraphe's stock "Timeline" box of the 2.8 project.
    let (theirs, mine) = (timeline_box(&jishnu, "Timeline"), timeline_box(&ours, "Stand up"));
    assert_eq!(child_pattern(mine), child_pattern(theirs));
    assert_eq!(ios(mine), ios(theirs), "the four standard IOs");
    assert_eq!(child(mine, "bitmap").text(), child(theirs, "bitmap").text());
    let (their_tl, my_tl) = (child(theirs, "Timeline"), child(mine, "Timeline"));
    assert_eq!(attrs(my_tl), attrs(their_tl));
    for a in ["enable", "fps", "start_frame", "end_frame"] {
        assert_eq!(my_tl.attribute(a), their_tl.attribute(a), "Timeline {a}");
    }
    assert_eq!(child_pattern(my_tl), child_pattern(their_tl));
    let layer = |tl| child(child(child(tl, "BehaviorLayer"), "BehaviorKeyframe"), "Diagram");
    assert_eq!(layer(my_tl).children().filter(|n| n.is_element()).count(), 0, "empty keyframe diagram");
    let (a, b) = (child(my_tl, "BehaviorLayer"), child(their_tl, "BehaviorLayer"));
    assert_eq!(a.attribute("name"), b.attribute("name"));
    assert_eq!(child(a, "BehaviorKeyframe").attribute("name"), child(b, "BehaviorKeyframe").attribute("name"));
    assert_eq!(child(a, "BehaviorKeyframe").attribute("index"), child(b, "BehaviorKeyframe").attribute("index"));
    assert_eq!(child(my_tl, "ActuatorList").attribute("model"), child(their_tl, "ActuatorList").attribute("model"));
    let script = |b| child(child(b, "script"), "content");
    assert_eq!(child(mine, "script").attribute("language"), child(theirs, "script").attribute("language"));
    assert_eq!(script(mine).text().map(str::trim), Some(""), "empty script");

    // The root box: same layout and IOs; wiring onStart -> box -> onStopped
    // exactly as the libqicore sample wires its one timeline box.
    let (my_root, their_root) = (root_box(&ours), root_box(&qicore));
    assert_eq!(child_pattern(my_root), child_pattern(their_root));
    assert_eq!(ios(my_root), ios(their_root));
    assert_eq!((my_root.attribute("id"), my_root.attribute("name")), (Some("-1"), Some("root")));
    let diagram = |root| child(child(child(child(root, "Timeline"), "BehaviorLayer"), "BehaviorKeyframe"), "Diagram");
    assert_eq!(links(diagram(my_root)), links(diagram(their_root)));
    // ... and the links mean what they should: input 2 is onStart, output 4 onStopped, on both sides.
    for [input_owner, input, output_owner, output] in links(diagram(my_root)) {
        let owner = |id: &str| if id == "0" { my_root } else { mine };
        assert_eq!(mine.attribute("id"), Some("1"));
        let into = io_name(owner(&input_owner), if input_owner == "0" { "Output" } else { "Input" }, &input);
        let from = io_name(owner(&output_owner), if output_owner == "0" { "Input" } else { "Output" }, &output);
        assert!(
            matches!((from.as_str(), into.as_str()), ("onStart", "onStart") | ("onStopped", "onStopped")),
            "{from} -> {into}"
        );
    }

    // Gen C layout: 4-space indent and `</content>` at column 1, as the
    // libqicore and Silverbotak files (the 2.8 file indents it).
    assert!(text.lines().all(|l| (l.len() - l.trim_start().len()) % 4 == 0));
    let closing_at_column_one = |t: &str| t.lines().filter(|l| *l == "</content>").count();
    assert_eq!(closing_at_column_one(&text), 2);
    assert!(closing_at_column_one(&r.qicore) > 0 && closing_at_column_one(&r.jishnu) == 0);
    assert_eq!(text.lines().next(), r.qicore.lines().next(), "XML declaration as Choregraphe writes it");
    assert_eq!(ours.root_element().tag_name().namespace(), arm.root_element().tag_name().namespace());
    let generation = xar_in::read(&text, "ours.xar").unwrap().generation.unwrap();
    assert!(generation.starts_with("gen C"), "{generation}");
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn written_project_has_the_structure_of_the_2_8_project() {
    let dir = common::corpus();
    let real = dir.join("projects/JishnuSetia_Nao-Dance-GAD-V1");
    let files = project::write(&sample(), "Stand up", &options()).unwrap();
    let paths: Vec<&str> = files.iter().map(|f| f.path.as_str()).collect();
    assert_eq!(paths, ["Stand up.pml", "manifest.xml", "behavior_1/behavior.xar"]);
    let text = |i: usize| String::from_utf8(files[i].bytes.clone()).unwrap();
    assert_eq!(text(2), xar_out::write(&sample(), &options()).unwrap());

    let their_pml = std::fs::read_to_string(real.join("Nao-Dance-GAD-V1.pml")).unwrap();
    let (mine, theirs) = (text(0), their_pml.clone());
    let (mine_doc, theirs_doc) =
        (roxmltree::Document::parse(&mine).unwrap(), roxmltree::Document::parse(&theirs).unwrap());
    let (m, t) = (mine_doc.root_element(), theirs_doc.root_element());
    assert_eq!(m.tag_name().name(), t.tag_name().name());
    assert_eq!(attrs(m), attrs(t));
    // Deliberate: format 4, without the 2.8 Translations.
    assert_eq!((m.attribute("format_version"), t.attribute("format_version")), (Some("4"), Some("5")));
    let mut expected = child_pattern(t);
    expected.retain(|n| n != "Translations");
    assert_eq!(child_pattern(m), expected);
    let lists = attribute_lists(&[&theirs_doc]);
    for (element, list) in attribute_lists(&[&mine_doc]) {
        assert_eq!(Some(&list), lists.get(&element), "<{element}>");
    }
    let desc = |d: roxmltree::Node| {
        let b = child(child(d, "BehaviorDescriptions"), "BehaviorDescription");
        (b.attribute("src").map(str::to_string), b.attribute("xar").map(str::to_string))
    };
    assert_eq!(desc(m), desc(t));
    assert_eq!(mine.lines().next(), theirs.lines().next());

    let their_manifest = std::fs::read_to_string(real.join("manifest.xml")).unwrap();
    let mine = text(1);
    let (md, td) = (roxmltree::Document::parse(&mine).unwrap(), roxmltree::Document::parse(&their_manifest).unwrap());
    assert_eq!(attrs(md.root_element()), attrs(td.root_element()));
    let names = |d: &roxmltree::Document| {
        d.descendants().filter(|n| n.is_element()).map(|n| n.tag_name().name().to_string()).collect::<BTreeSet<_>>()
    };
    assert!(names(&md).is_subset(&names(&td)), "{:?} vs {:?}", names(&md), names(&td));
    let content = |d: &roxmltree::Document| {
        d.descendants().find(|n| n.has_tag_name("behaviorContent")).unwrap().attribute("path").map(str::to_string)
    };
    assert_eq!(content(&md), content(&td));
    assert_eq!(mine.lines().next(), their_manifest.lines().next(), "single-quoted declaration");
    assert!(mine.lines().skip(1).all(|l| !l.starts_with("  <package")), "one-space indent");
    assert_eq!(mine.lines().nth(2).map(|l| l.len() - l.trim_start().len()), Some(1));
    assert_eq!(md.root_element().attribute("uuid"), Some(project::uuid("Stand up").as_str()));
    let name = md.descendants().find(|n| n.has_tag_name("name")).unwrap();
    assert_eq!(name.text(), Some("Stand up"));
}

/// ar members of a `.cbl` as (name, mode, mtime, uid, gid, bytes).
/// An ar member: name, mode, mtime, uid, gid, data.
type Member = (String, u32, u64, u32, u32, Vec<u8>);
/// A tar entry: path, header bytes, data.
type Entry = (String, Vec<u8>, Vec<u8>);

fn ar_members(bytes: &[u8]) -> Vec<Member> {
    let mut out = Vec::new();
    let mut a = ar::Archive::new(bytes);
    while let Some(entry) = a.next_entry() {
        let mut entry = entry.unwrap();
        let h = entry.header().clone();
        let mut data = Vec::new();
        entry.read_to_end(&mut data).unwrap();
        out.push((String::from_utf8_lossy(h.identifier()).into_owned(), h.mode(), h.mtime(), h.uid(), h.gid(), data));
    }
    out
}

/// Tar entries of a gzip member as (path, header bytes, data).
fn tar_entries(gz: &[u8]) -> Vec<Entry> {
    let mut tar_bytes = Vec::new();
    flate2::read::GzDecoder::new(gz).read_to_end(&mut tar_bytes).unwrap();
    let mut out = Vec::new();
    for e in tar::Archive::new(&tar_bytes[..]).entries().unwrap() {
        let mut e = e.unwrap();
        let header = e.header().as_bytes().to_vec();
        let path = e.path().unwrap().to_string_lossy().into_owned();
        let mut data = Vec::new();
        e.read_to_end(&mut data).unwrap();
        out.push((path, header, data));
    }
    out
}

/// The fields of a tar header that do not depend on the entry's name and
/// size (mode, uid, gid, mtime, type, magic/version, user/group names,
/// device numbers, prefix), and the layout of the size field.
fn tar_fixed_fields(h: &[u8]) -> Vec<Vec<u8>> {
    let mut size_layout = h[124..136].to_vec();
    for b in &mut size_layout {
        if b.is_ascii_digit() {
            *b = b'#';
        }
    }
    let mut checksum_layout = h[148..156].to_vec();
    for b in &mut checksum_layout {
        if b.is_ascii_digit() {
            *b = b'#';
        }
    }
    vec![
        h[100..124].to_vec(),
        size_layout,
        h[136..148].to_vec(),
        checksum_layout,
        h[156..157].to_vec(),
        h[257..500].to_vec(),
    ]
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn written_cbl_has_the_byte_layout_of_the_real_library() {
    let dir = common::corpus();
    let real = std::fs::read(dir.join("other/Tailor993_Pepper_waltz__boxlibraries-chachacha.cbl")).unwrap();
    let ours = cbl::write(&sample(), "stsc motions", &options()).unwrap();
    let (theirs, mine) = (ar_members(&real), ar_members(&ours));
    let layout = |m: &[Member]| m.iter().map(|x| (x.0.clone(), x.1, x.2, x.3, x.4)).collect::<Vec<_>>();
    assert_eq!(layout(&mine), layout(&theirs), "member order, mode, mtime, uid, gid");
    assert_eq!(real[..8], ours[..8]);
    // The ar header text layout (GNU `name/`, field padding), with sizes masked.
    let header = |b: &[u8]| {
        let mut h = b[8..68].to_vec();
        for x in &mut h[48..58] {
            if x.is_ascii_digit() {
                *x = b'#';
            }
        }
        h
    };
    assert_eq!(header(&ours), header(&real));
    assert_eq!(mine[2].5, theirs[2].5, "debian-binary");
    for i in 0..2 {
        let (g_mine, g_theirs) = (&mine[i].5, &theirs[i].5);
        assert_eq!(g_mine[..4], g_theirs[..4], "gzip magic, method, flags");
        assert_eq!(g_mine[8..10], g_theirs[8..10], "gzip extra flags and OS");
        assert_eq!(&g_mine[4..8], &[0, 0, 0, 0], "gzip mtime 0 (the sample has a real one)");
    }
    let (control_mine, control_theirs) = (tar_entries(&mine[0].5), tar_entries(&theirs[0].5));
    let listing = |e: &[Entry]| e.iter().map(|x| (x.0.clone(), x.2.clone())).collect::<Vec<_>>();
    assert_eq!(listing(&control_mine), listing(&control_theirs), "one empty `content`");
    let (data_mine, data_theirs) = (tar_entries(&mine[1].5), tar_entries(&theirs[1].5));
    for (m, t) in control_mine.iter().chain(&data_mine).zip(control_theirs.iter().chain(data_theirs.iter().cycle())) {
        assert_eq!(tar_fixed_fields(&m.1), tar_fixed_fields(&t.1), "tar header of `{}`", m.0);
    }
    let kinds = |e: &[Entry]| {
        e.iter()
            .filter(|x| !x.0.ends_with(".pmt"))
            .map(|x| if x.0.ends_with("/box.xar") { "<box>/box.xar".to_string() } else { x.0.clone() })
            .collect::<Vec<_>>()
    };
    let mut real_kinds = kinds(&data_theirs);
    real_kinds.dedup();
    assert_eq!(kinds(&data_mine), real_kinds, ".metadata, the boxes, xalinfo");
    let metadata = |e: &[Entry]| {
        String::from_utf8(e[0].2.clone())
            .unwrap()
            .lines()
            .map(|l| l.split(':').next().unwrap().to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(metadata(&data_mine), metadata(&data_theirs));
    assert!(String::from_utf8_lossy(&data_mine[0].2).contains("title: stsc motions\n"));
    // box.xar: a ChoregrapheBox root holding one Box named root, as the samples.
    let boxes = |e: &[Entry]| {
        e.iter()
            .filter(|x| x.0.ends_with("/box.xar"))
            .map(|x| String::from_utf8(x.2.clone()).unwrap())
            .collect::<Vec<_>>()
    };
    let (my_box, their_box) = (&boxes(&data_mine)[0], &boxes(&data_theirs)[0]);
    let (md, td) = (roxmltree::Document::parse(my_box).unwrap(), roxmltree::Document::parse(their_box).unwrap());
    for d in [&md, &td] {
        assert_eq!(d.root_element().tag_name().name(), "ChoregrapheBox");
        assert_eq!(attrs(d.root_element()), ["xar_version"]);
        let boxes: Vec<_> = d.root_element().children().filter(|n| n.is_element()).collect();
        assert_eq!(boxes.len(), 1);
        assert_eq!(boxes[0].attribute("name"), Some("root"));
    }
    assert_eq!(
        attrs(md.root_element().first_element_child().unwrap()),
        attrs(td.root_element().first_element_child().unwrap())
    );
    assert_eq!(my_box, &xar_out::write_box(&sample(), &options()).unwrap());
    // xalinfo lists the box folder.
    let xalinfo = String::from_utf8(data_mine.last().unwrap().2.clone()).unwrap();
    let x = roxmltree::Document::parse(&xalinfo).unwrap();
    let nodes: Vec<_> =
        x.descendants().filter(|n| n.has_tag_name("Node")).map(|n| n.attribute("name").unwrap().to_string()).collect();
    assert_eq!(nodes, ["Stand up"]);
    let their_x = String::from_utf8(data_theirs.last().unwrap().2.clone()).unwrap();
    assert_eq!(
        x.root_element().tag_name().name(),
        roxmltree::Document::parse(&their_x).unwrap().root_element().tag_name().name()
    );
}

/// A stand and a sit box with the plans for 10 and 11 cm chairs.
fn chair_boxes() -> Vec<chair_box::ChairBox> {
    use stsc::emit::python::Preflight;
    use stsc::stages::phase_plan::Motion;
    let robot = stsc::robot::Robot::nao_v5();
    [Motion::Stand, Motion::Sit]
        .into_iter()
        .map(|motion| {
            let plans = [0.10, 0.11]
                .into_iter()
                .map(|h| {
                    let mut request = stsc::CompileRequest::new(robot.clone(), h);
                    request.motion = motion;
                    let c = stsc::compile(&request).unwrap();
                    chair_box::ChairPlan {
                        chair_height_m: h,
                        notes: stsc::emit::plan_notes(&c),
                        check_failed: None,
                        controller: c.controller.clone(),
                        timeline: c.timeline,
                    }
                })
                .collect();
            chair_box::ChairBox {
                motion,
                name: chair_box::ChairBox::default_name(motion).into(),
                plans,
                preflight: Preflight::for_robot(&robot, 5f64.to_radians(), None),
                mode: chair_box::PreflightMode::Check,
                numbers: stsc::number::NumberStyle::G6,
                comments: vec!["test boxes".into()],
            }
        })
        .collect()
}

/// The corpus's boxes with parameters: the 2.8 project's "Stand Up" and
/// "Goto Posture", the 2.0 archive's "Wait" and LED boxes, the box
/// library's "Move Along".
#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn written_chair_box_has_the_structure_of_real_boxes_with_parameters() {
    let r = references();
    let dir = common::corpus();
    let library = std::fs::read(dir.join("other/Tailor993_Pepper_waltz__boxlibraries-chachacha.cbl")).unwrap();
    let unpacked = archive::unpack(&library, "chachacha.cbl", &Default::default()).unwrap();
    let their_boxes: Vec<String> = unpacked
        .data
        .iter()
        .filter(|f| f.path.ends_with("/box.xar"))
        .map(|f| String::from_utf8(f.bytes.clone()).unwrap())
        .collect();
    let mut real_texts = vec![r.jishnu.clone(), r.arm_dance.clone(), r.qicore.clone(), r.listening.clone()];
    real_texts.extend(their_boxes.iter().cloned());
    let real: Vec<roxmltree::Document> = real_texts.iter().map(|t| roxmltree::Document::parse(t).unwrap()).collect();
    let real_refs: Vec<&roxmltree::Document> = real.iter().collect();
    let with_parameters: Vec<roxmltree::Node> = real
        .iter()
        .flat_map(|d| d.descendants())
        .filter(|n| n.has_tag_name("Box") && n.children().any(|c| c.has_tag_name("Parameter")))
        .collect();
    assert!(with_parameters.len() >= 5, "the corpus has boxes with parameters");

    let boxes = chair_boxes();
    let options = options();
    let box_xar = chair_box::write_box_xar(&boxes[0], &options).unwrap();
    let behaviour = chair_box::write_xar(&boxes[0], &options).unwrap();
    let (ours, ours_behaviour) =
        (roxmltree::Document::parse(&box_xar).unwrap(), roxmltree::Document::parse(&behaviour).unwrap());

    // Every element and ordered attribute list we write occurs in a real file.
    let seen = attribute_lists(&real_refs);
    for (element, lists) in attribute_lists(&[&ours, &ours_behaviour]) {
        let known = seen.get(&element).unwrap_or_else(|| panic!("<{element}> occurs in no real file"));
        for list in lists {
            assert!(known.contains(&list), "<{element} {list:?}>: real files have {known:?}");
        }
    }
    // Laid out as the 2.8 project's "Goto Posture" script box: bitmap,
    // script, inputs, outputs, parameters, resources; no Timeline.
    let mine = ours.root_element().first_element_child().unwrap();
    let goto = with_parameters.iter().find(|n| n.attribute("name") == Some("Goto Posture")).unwrap();
    assert_eq!(child_pattern(mine), child_pattern(*goto));
    // The standard inputs, and outputs named, numbered and of the nature of
    // Goto Posture's success and failure; failure carries a string (IO type
    // 3, as real string outputs).
    let (my_ios, their_ios) = (ios(mine), ios(*goto));
    assert_eq!(my_ios[..3], their_ios[..3], "onLoad, onStart, onStop");
    let without_type = |io: &[(String, String)]| io.iter().filter(|(k, _)| k != "type").cloned().collect::<Vec<_>>();
    for (m, t) in my_ios[3..].iter().zip(&their_ios[3..5]) {
        assert_eq!(without_type(m), without_type(t));
    }
    assert_eq!(my_ios[4].iter().find(|(k, _)| k == "type").unwrap().1, "3");
    assert!(
        real.iter().flat_map(|d| d.descendants()).any(|n| n.has_tag_name("Output") && n.attribute("type") == Some("3"))
    );
    // Parameter ids follow the IO ids, as in every real box.
    let ids = |b: roxmltree::Node, tag: &str| -> Vec<u32> {
        b.children().filter(|n| n.has_tag_name(tag)).map(|n| n.attribute("id").unwrap().parse().unwrap()).collect()
    };
    for b in with_parameters.iter().copied().chain([mine]) {
        let io_max = ids(b, "Input").into_iter().chain(ids(b, "Output")).max().unwrap();
        let params = ids(b, "Parameter");
        assert_eq!(
            params,
            (io_max + 1..io_max + 1 + params.len() as u32).collect::<Vec<_>>(),
            "{:?}",
            b.attribute("name")
        );
    }
    // Doubles carry min <= value <= max and default, as the real ones.
    for p in with_parameters.iter().chain([&mine]).flat_map(|b| b.children()).filter(|n| n.has_tag_name("Parameter")) {
        if p.attribute("content_type") == Some("2") {
            let f = |a: &str| p.attribute(a).unwrap().parse::<f64>().unwrap();
            assert!(f("min") <= f("value") && f("value") <= f("max"), "{:?}", p.attribute("name"));
            assert!(f("min") <= f("default_value") && f("default_value") <= f("max"));
        }
    }
    let height = mine.children().find(|n| n.attribute("name") == Some("Chair height (cm)")).unwrap();
    assert_eq!(
        ["content_type", "min", "max", "default_value"].map(|a| height.attribute(a).unwrap()),
        ["2", "10", "11", "10"],
        "a double over the plans' range, default nearest its middle (the lower on a tie)"
    );
    // The motors it moves are locked, as Stand Up and Goto Posture lock them.
    let resources = |b: roxmltree::Node| -> BTreeSet<Vec<String>> {
        b.children()
            .filter(|n| n.has_tag_name("Resource"))
            .map(|n| n.attributes().map(|a| a.value().to_string()).collect())
            .collect()
    };
    assert!(resources(mine).is_subset(&resources(*goto)) && !resources(mine).is_empty());

    // The script follows the real boxes' conventions: a MyClass of
    // GeneratedClass, autoBind off, the methods Goto Posture defines, every
    // parameter read with getParameter and every output fired by name.
    let script = |b: roxmltree::Node| -> String {
        b.children()
            .find(|n| n.has_tag_name("script"))
            .and_then(|s| s.descendants().find(|n| n.is_text() && n.text().unwrap().contains("class ")))
            .map(|n| n.text().unwrap().to_string())
            .unwrap_or_default()
    };
    let methods = |text: &str| -> BTreeSet<String> {
        text.lines()
            .filter_map(|l| l.strip_prefix("    def "))
            .map(|l| l.split('(').next().unwrap().to_string())
            .collect()
    };
    let (my_script, their_script) = (script(mine), script(*goto));
    assert!(methods(&their_script).is_subset(&methods(&my_script)), "{:?}", methods(&their_script));
    for convention in ["class MyClass(GeneratedClass):", "GeneratedClass.__init__(self, False)"] {
        assert!(their_script.contains(convention) && my_script.contains(convention), "{convention}");
    }
    for p in mine.children().filter(|n| n.has_tag_name("Parameter")) {
        assert!(my_script.contains(&format!("self.getParameter(\"{}\")", p.attribute("name").unwrap())));
    }
    for o in mine.children().filter(|n| n.has_tag_name("Output")) {
        assert!(my_script.contains(&format!("self.{}(", o.attribute("name").unwrap())));
    }
    let end = box_xar.find("]]>").unwrap();
    assert!(!box_xar[..end].ends_with(char::is_whitespace), "the CDATA closes right after the code, as in real boxes");

    // A library of both boxes, laid out like the real two-box library.
    let members: Vec<(String, String)> = boxes
        .iter()
        .map(|b| (project::sanitize_name(&b.name).unwrap(), chair_box::write_box_xar(b, &options).unwrap()))
        .collect();
    let ours = cbl::write_library("stsc", &members).unwrap();
    let (mine, theirs) = (ar_members(&ours), ar_members(&library));
    let layout = |m: &[Member]| m.iter().map(|x| (x.0.clone(), x.1, x.2, x.3, x.4)).collect::<Vec<_>>();
    assert_eq!(layout(&mine), layout(&theirs));
    let kinds = |e: &[Entry]| {
        e.iter()
            .filter(|x| !x.0.ends_with(".pmt"))
            .map(|x| if x.0.ends_with("/box.xar") { "<box>/box.xar".to_string() } else { x.0.clone() })
            .collect::<Vec<_>>()
    };
    assert_eq!(kinds(&tar_entries(&mine[1].5)), kinds(&tar_entries(&theirs[1].5)), ".metadata, two boxes, xalinfo");
    // stsc's own reader reads the plans back out of the boxes' scripts:
    // one timeline per box and height, the plan's keys and notes.
    let read = archive::read_cbl(&ours, "ours.cbl").unwrap();
    let expected: Vec<(String, &chair_box::ChairPlan)> =
        boxes.iter().flat_map(|b| b.plans.iter().map(move |p| (b.name.clone(), p))).collect();
    assert_eq!(read.items.len(), expected.len(), "{:?}", read.warnings);
    for (item, (name, plan)) in read.items.iter().zip(&expected) {
        let cm = stsc::number::format_g(plan.chair_height_m * 100.0, 6);
        assert_eq!(item.name.as_deref(), Some(format!("{name} {cm} cm").as_str()));
        let box_plan = item.plan.as_ref().unwrap();
        assert_eq!((box_plan.group.as_str(), box_plan.chair_height_m), (name.as_str(), plan.chair_height_m));
        assert_eq!(item.notes, plan.notes);
        assert_eq!(item.timeline.curves.len(), plan.timeline.curves.len());
        for (a, b) in item.timeline.curves.iter().zip(&plan.timeline.curves) {
            assert_eq!(a.joint, b.joint);
            assert!(a.keys.iter().zip(&b.keys).all(|(x, y)| within_print(x.value, y.value)), "{}", a.joint);
        }
    }
    assert!(!read.warnings.iter().any(|w| w.contains("no motion keys")), "{:?}", read.warnings);
}

// -------------------------------------------------------------- round trips

/// Half a unit in the 6th significant digit, relative, plus rounding noise.
fn within_print(a: f64, b: f64) -> bool {
    (a - b).abs() <= 5e-6 * a.abs() + 1e-12
}

/// What a timeline looks like after a trip through a xar: sorted curves,
/// empty curves gone, auto handles typed Bezier (they are written as
/// explicit `bezier` tangents).
fn as_written(t: &Timeline) -> Timeline {
    let mut t = t.clone();
    t.curves.retain(|c| !c.keys.is_empty());
    t.sort_curves();
    for c in &mut t.curves {
        for k in &mut c.keys {
            for h in [&mut k.left, &mut k.right] {
                if h.interpolation == Interpolation::BezierAuto {
                    h.interpolation = Interpolation::Bezier;
                }
            }
        }
    }
    t
}

fn assert_round_trip(original: &Timeline, read: &Timeline) -> Result<(), TestCaseError> {
    let want = as_written(original);
    prop_assert_eq!((read.fps, read.start_frame), (want.fps, want.start_frame));
    prop_assert_eq!(read.curves.len(), want.curves.len());
    for (r, w) in read.curves.iter().zip(&want.curves) {
        prop_assert_eq!((&r.joint, r.unit, r.muted), (&w.joint, w.unit, w.muted));
        prop_assert_eq!(r.keys.len(), w.keys.len());
        for (rk, wk) in r.keys.iter().zip(&w.keys) {
            prop_assert_eq!(rk.time_s, wk.time_s, "{} times are exact", &w.joint);
            prop_assert!(within_print(wk.value, rk.value), "{} value {} read back as {}", &w.joint, wk.value, rk.value);
            for (rh, wh) in [(rk.left, wk.left), (rk.right, wk.right)] {
                prop_assert_eq!(rh.interpolation, wh.interpolation);
                prop_assert!(
                    within_print(wh.dt_s, rh.dt_s) && within_print(wh.dv, rh.dv),
                    "{}: {:?} read back as {:?}",
                    &w.joint,
                    wh,
                    rh
                );
            }
        }
    }
    Ok(())
}

#[test]
fn hand_made_timeline_round_trips_through_xar_project_and_cbl() {
    let t = sample();
    let text = xar_out::write(&t, &options()).unwrap();
    let read = xar_in::read(&text, "ours.xar").unwrap();
    assert_eq!(read.items.len(), 1);
    assert_eq!(read.items[0].name.as_deref(), Some("root/Stand up"));
    assert_round_trip(&t, &read.items[0].timeline).unwrap();
    // The muted curve is kept and reported.
    assert!(read.items[0].timeline.curve("HeadYaw").unwrap().muted);
    assert!(read.warnings.iter().any(|w| w.contains("muted curves")), "{:?}", read.warnings);

    let dir = tempfile::tempdir().unwrap();
    for f in project::write(&t, "Stand up", &options()).unwrap() {
        let path = dir.path().join(&f.path);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, f.bytes).unwrap();
    }
    let from_project = project_in::read_path(dir.path()).unwrap();
    assert_eq!(from_project.format, InputFormat::Project);
    assert_eq!(from_project.items, read.items);
    let from_pml = project_in::read_path(&dir.path().join("Stand up.pml")).unwrap();
    assert_eq!(from_pml.items, read.items);

    let library = cbl::write(&t, "stsc motions", &options()).unwrap();
    let from_cbl = archive::read_cbl(&library, "ours.cbl").unwrap();
    assert_eq!(from_cbl.items.len(), 1);
    assert_eq!(from_cbl.items[0].name.as_deref(), Some("Stand up"));
    assert_round_trip(&t, &from_cbl.items[0].timeline).unwrap();
    assert_eq!(from_cbl.items[0].timeline, read.items[0].timeline);
}

#[test]
fn writers_are_deterministic() {
    let t = sample();
    assert_eq!(xar_out::write(&t, &options()).unwrap(), xar_out::write(&t, &options()).unwrap());
    assert_eq!(cbl::write(&t, "L", &options()).unwrap(), cbl::write(&t, "L", &options()).unwrap());
    assert_eq!(project::write(&t, "P", &options()).unwrap(), project::write(&t, "P", &options()).unwrap());
}

const JOINTS: [&str; 10] = [
    "HeadYaw",
    "LAnklePitch",
    "LHand",
    "LHipPitch",
    "LKneePitch",
    "RAnklePitch",
    "RHand",
    "RHipPitch",
    "RKneePitch",
    "RShoulderRoll",
];

fn interpolation() -> impl Strategy<Value = Interpolation> {
    prop::sample::select(vec![
        Interpolation::Constant,
        Interpolation::Linear,
        Interpolation::Bezier,
        Interpolation::BezierAuto,
    ])
}

/// A curve with keys on the frame grid (start frame 1) and handles that
/// stay inside their segments.
fn curve_strategy(joint: &'static str, fps: u32) -> BoxedStrategy<Curve> {
    let hand = joint.ends_with("Hand");
    let value = if hand { 0.0..1.0 } else { -2.5..2.5 };
    let key = (1u32..40, value, 0.0..1.0f64, 0.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, interpolation(), interpolation());
    (prop::collection::vec(key, 1..8), any::<bool>())
        .prop_map(move |(raw, muted)| {
            let fps = f64::from(fps);
            let mut frame = 1;
            let mut frames = Vec::new();
            for r in &raw {
                frame += r.0 - 1;
                frames.push(frame);
                frame += 1;
            }
            let keys = raw
                .iter()
                .enumerate()
                .map(|(i, &(_, v, fl, fr, dvl, dvr, il, ir))| {
                    let before = if i == 0 { frames[0] } else { frames[i] - frames[i - 1] };
                    let after = if i + 1 < frames.len() { frames[i + 1] - frames[i] } else { 0 };
                    Key {
                        time_s: f64::from(frames[i] - 1) / fps,
                        value: v,
                        left: Handle { interpolation: il, dt_s: -fl * f64::from(before) / fps, dv: dvl },
                        right: Handle { interpolation: ir, dt_s: fr * f64::from(after) / fps, dv: dvr },
                    }
                })
                .collect();
            Curve {
                joint: joint.to_string(),
                unit: if hand { CurveUnit::Ratio } else { CurveUnit::Radian },
                muted,
                keys,
            }
        })
        .boxed()
}

fn timeline_strategy() -> impl Strategy<Value = Timeline> {
    (prop::sample::select(vec![10u32, 15, 25, 30, 50]), prop::sample::subsequence(JOINTS.to_vec(), 1..6))
        .prop_flat_map(|(fps, joints)| {
            let curves: Vec<BoxedStrategy<Curve>> = joints.into_iter().map(|j| curve_strategy(j, fps)).collect();
            (Just(fps), curves)
        })
        .prop_map(|(fps, curves)| Timeline { fps, start_frame: 1, curves })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn random_timelines_round_trip_through_xar(t in timeline_strategy()) {
        let text = xar_out::write(&t, &xar_out::XarOptions::default()).unwrap();
        roxmltree::Document::parse(&text).unwrap();
        let read = xar_in::read(&text, "p.xar").unwrap();
        prop_assert_eq!(read.items.len(), 1);
        assert_round_trip(&t, &read.items[0].timeline)?;
    }

    #[test]
    fn random_timelines_round_trip_through_cbl(t in timeline_strategy()) {
        let bytes = cbl::write(&t, "lib", &xar_out::XarOptions::default()).unwrap();
        let read = archive::read_cbl(&bytes, "p.cbl").unwrap();
        prop_assert_eq!(read.items.len(), 1);
        assert_round_trip(&t, &read.items[0].timeline)?;
    }
}

// ---------------------------------------------------------------- snapshots

#[test]
fn snapshot_xar() {
    insta::assert_snapshot!("behavior_xar", xar_out::write(&sample(), &options()).unwrap());
}

#[test]
fn snapshot_project_files() {
    let files = project::write(&sample(), "Stand up", &options()).unwrap();
    for f in &files[..2] {
        let name = format!("project_{}", f.path.replace(['.', ' ', '/'], "_"));
        insta::assert_snapshot!(name, String::from_utf8(f.bytes.clone()).unwrap());
    }
    assert_eq!(files[2].bytes, xar_out::write(&sample(), &options()).unwrap().into_bytes());
}

#[test]
fn snapshot_cbl_members() {
    let bytes = cbl::write(&sample(), "stsc motions", &options()).unwrap();
    let mut listing = String::new();
    for (name, mode, mtime, uid, gid, data) in ar_members(&bytes) {
        listing += &format!("{name}  mode {mode:o} mtime {mtime} uid {uid} gid {gid}\n");
        if name.ends_with(".tar.gz") {
            for (path, header, content) in tar_entries(&data) {
                let field = |r: std::ops::Range<usize>| String::from_utf8_lossy(&header[r]).escape_debug().to_string();
                listing += &format!(
                    "    {path}  {} bytes  mode {:?} uid {:?} mtime {:?}\n",
                    content.len(),
                    field(100..108),
                    field(108..116),
                    field(136..148)
                );
            }
        } else {
            listing += &format!("    {:?}\n", String::from_utf8_lossy(&data));
        }
    }
    insta::assert_snapshot!("cbl_members", listing);
    let unpacked = archive::unpack(&bytes, "ours.cbl", &Default::default()).unwrap();
    let box_xar = unpacked.data.iter().find(|f| f.path == "Stand up/box.xar").unwrap();
    insta::assert_snapshot!("cbl_box_xar", String::from_utf8(box_xar.bytes.clone()).unwrap());
}
