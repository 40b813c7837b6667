//! The Choregraphe readers against the real third-party files of the corpus
//! (`../shared/corpus`, or `$STSC_CORPUS`; see `tests/suite/common`). Expected
//! counts are computed here independently, with roxmltree over the same XML
//! (which skips comments), and archives are unpacked here with the `ar`,
//! `flate2` and `tar` crates directly.

use crate::common;

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::io::Read;
use std::path::{Path, PathBuf};

use stsc::read::{InputFormat, ReadMotion, archive, project, xap, xar};
use stsc::timeline::{CurveUnit, Interpolation};

fn corpus_file(rel: &str) -> PathBuf {
    common::corpus().join(rel)
}

/// Every file under `dir` with extension `ext`, sorted.
fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    out.sort();
    out
}

/// `behavior.xar` of a `.crg`, unpacked here without stsc.
fn xar_of_crg(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    let mut archive = ar::Archive::new(&bytes[..]);
    while let Some(entry) = archive.next_entry() {
        let mut entry = entry.unwrap();
        if entry.header().identifier() != b"data.tar.gz" {
            continue;
        }
        let mut gz = Vec::new();
        entry.read_to_end(&mut gz).unwrap();
        let mut tar_bytes = Vec::new();
        flate2::read::GzDecoder::new(&gz[..]).read_to_end(&mut tar_bytes).unwrap();
        let mut tar = tar::Archive::new(&tar_bytes[..]);
        for file in tar.entries().unwrap() {
            let mut file = file.unwrap();
            if file.path().unwrap().to_str() == Some("behavior.xar") {
                let mut text = String::new();
                file.read_to_string(&mut text).unwrap();
                return text;
            }
        }
    }
    panic!("{} holds no behavior.xar", path.display());
}

/// Per timeline with keys (in document order): the box path, and per joint
/// the number of keys, counted by roxmltree.
fn expected_items(text: &str) -> Vec<(String, BTreeMap<String, usize>)> {
    let doc = roxmltree::Document::parse(text).unwrap();
    let mut out = Vec::new();
    for timeline in doc.descendants().filter(|n| n.has_tag_name("Timeline") && n.attribute("enable") == Some("1")) {
        let mut curves = BTreeMap::new();
        for list in timeline.children().filter(|n| n.has_tag_name("ActuatorList")) {
            for curve in list.children().filter(|n| n.has_tag_name("ActuatorCurve")) {
                let keys = curve.children().filter(|n| n.has_tag_name("Key")).count();
                if keys > 0 {
                    *curves.entry(curve.attribute("actuator").unwrap().to_string()).or_insert(0) += keys;
                }
            }
        }
        if curves.is_empty() {
            continue;
        }
        let mut path: Vec<&str> =
            timeline.ancestors().filter(|n| n.has_tag_name("Box")).map(|n| n.attribute("name").unwrap()).collect();
        path.reverse();
        out.push((path.join("/"), curves));
    }
    out
}

fn actual_items(m: &ReadMotion) -> Vec<(String, BTreeMap<String, usize>)> {
    m.items
        .iter()
        .map(|i| {
            let mut curves = BTreeMap::new();
            for c in &i.timeline.curves {
                *curves.entry(c.joint.clone()).or_insert(0) += c.keys.len();
            }
            (i.name.clone().unwrap(), curves)
        })
        .collect()
}

/// The generation letter the format reference gives each corpus file
/// (formats.md §4.1, corpus SOURCES.md).
fn expected_generation(name: &str) -> &'static str {
    match name {
        n if n.contains("bow") => "gen A",
        n if n.contains("arm_dance") || n.contains("disco") || n.contains("libqicore") => "gen B",
        n if n.contains("Silverbotak") => "gen C",
        n if n.contains("JishnuSetia") => "gen D",
        other => panic!("no expected generation for {other}"),
    }
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn every_xar_and_crg_reads_with_independent_counts() {
    let dir = common::corpus();
    let dir = dir.join("xar");
    let mut seen = 0;
    for path in files(&dir, "xar").into_iter().chain(files(&dir, "crg")) {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let (text, motion) = if name.ends_with(".crg") {
            let m = archive::read_crg_path(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(m.format, InputFormat::Crg);
            (xar_of_crg(&path), m)
        } else {
            let text = std::fs::read_to_string(&path).unwrap();
            let m = xar::read(&text, &name).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(m.format, InputFormat::Xar);
            (text, m)
        };
        let expected = expected_items(&text);
        assert!(!expected.is_empty(), "{name} has motion");
        assert_eq!(actual_items(&motion), expected, "{name}");
        let generation = motion.generation.clone().unwrap();
        assert!(generation.starts_with(expected_generation(&name)), "{name}: {generation}");
        seen += 1;
    }
    assert_eq!(seen, 5, "the corpus has 2 xar and 3 crg files");
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn crg_and_its_extracted_xar_read_the_same() {
    let path = corpus_file("xar/matteonestola_DanceBot__CRG_Positions-bow.crg");
    let from_archive = archive::read_crg_path(&path).unwrap();
    let direct = xar::read(&xar_of_crg(&path), "bow.xar").unwrap();
    assert_eq!(from_archive.items, direct.items);
    // fps comes from the Timeline that owns each ActuatorList: 15 and 10 here.
    let fps: Vec<u32> = direct.items.iter().map(|i| i.timeline.fps).collect();
    assert_eq!(fps, [15, 10, 10]);
    // Gen A has no `unit`: the hands are ratios, the rest degrees.
    let doc_text = xar_of_crg(&path);
    let doc = roxmltree::Document::parse(&doc_text).unwrap();
    // The ActuatorList of the first item's own Timeline (a nested box's
    // timeline comes earlier in the file, inside its behaviour layer).
    let bow = doc.descendants().find(|n| n.has_tag_name("Box") && n.attribute("name") == Some("Pos: Bow")).unwrap();
    let list = bow
        .children()
        .find(|n| n.has_tag_name("Timeline"))
        .and_then(|t| t.children().find(|n| n.has_tag_name("ActuatorList")))
        .unwrap();
    let first_key = |joint: &str| -> f64 {
        let curve = list
            .children()
            .find(|n| n.has_tag_name("ActuatorCurve") && n.attribute("actuator") == Some(joint))
            .unwrap();
        curve.children().find(|n| n.has_tag_name("Key")).unwrap().attribute("value").unwrap().parse().unwrap()
    };
    let tl = &direct.items[0].timeline;
    let hand = tl.curves.iter().find(|c| c.joint == "LHand").unwrap();
    assert_eq!((hand.unit, hand.keys[0].value), (CurveUnit::Ratio, first_key("LHand")));
    let knee = tl.curves.iter().find(|c| c.joint == "LKneePitch").unwrap();
    assert!((knee.keys[0].value - first_key("LKneePitch") * PI / 180.0).abs() < 1e-12);
}

/// `names`, `times` and `keys` of a Choregraphe Python export, parsed by a
/// throwaway number scanner (the project's Python reader lives elsewhere).
fn python_export(text: &str) -> Vec<(String, Vec<f64>, Vec<f64>)> {
    let numbers = |s: &str| -> Vec<f64> {
        s.split(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | 'e' | '+')))
            .filter(|t| !t.is_empty())
            .map(|t| t.parse().unwrap())
            .collect()
    };
    let mut out: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("names.append(\"") {
            out.push((rest.trim_end_matches("\")").to_string(), Vec::new(), Vec::new()));
        } else if let Some(rest) = line.strip_prefix("times.append(") {
            out.last_mut().unwrap().1 = numbers(rest);
        } else if let Some(rest) = line.strip_prefix("keys.append(") {
            out.last_mut().unwrap().2 = numbers(rest);
        }
    }
    out
}

/// Choregraphe's exports against the xar they came from, with the
/// tolerance of formats.md §2.7 (relative 5e-5 plus absolute 1e-7).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 5e-5 * b.abs() + 1e-7
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn arm_dance_converts_to_the_numbers_choregraphe_exported() {
    let (crg, py) = (
        corpus_file("xar/matteonestola_DanceBot__CRG_Positions-arm_dance.crg"),
        corpus_file("python-bezier/matteonestola_DanceBot__positions-i_arm_dance.py"),
    );
    let motion = archive::read_crg_path(&crg).unwrap();
    let tl = &motion.items[0].timeline;
    let export = python_export(&std::fs::read_to_string(py).unwrap());
    assert_eq!(export.len(), tl.curves.len());
    let mut compared = 0;
    for (joint, times, keys) in &export {
        let curve = tl.curve(joint).unwrap_or_else(|| panic!("{joint}"));
        assert_eq!(times.len(), curve.keys.len(), "{joint}");
        // keys: [value, [3, dt, dv], [3, dt, dv]] per key = 7 numbers.
        assert_eq!(keys.len(), 7 * curve.keys.len(), "{joint}");
        for (i, (k, t)) in curve.keys.iter().zip(times).enumerate() {
            let e = &keys[7 * i..7 * i + 7];
            let pairs = [
                (k.time_s, *t),
                (k.value, e[0]),
                (k.left.dt_s, e[2]),
                (k.left.dv, e[3]),
                (k.right.dt_s, e[5]),
                (k.right.dv, e[6]),
            ];
            for (ours, theirs) in pairs {
                assert!(close(ours, theirs), "{joint} key {i}: {ours} vs exported {theirs}");
                compared += 1;
            }
            assert_eq!((e[1], e[4]), (3.0, 3.0), "the export types its handles 3");
            assert_eq!(k.left.interpolation, Interpolation::BezierAuto);
        }
    }
    assert_eq!(compared, 954 * 6, "formats.md §2.7: 954 keys");
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn disco_converts_to_its_simplified_export() {
    let (crg, py) = (
        corpus_file("xar/matteonestola_DanceBot__CRG_Positions-disco.crg"),
        corpus_file("python-simplified/matteonestola_DanceBot__positions-i_disco.py"),
    );
    let motion = archive::read_crg_path(&crg).unwrap();
    let tl = &motion.items[0].timeline;
    let export = python_export(&std::fs::read_to_string(py).unwrap());
    let mut keys = 0;
    for (joint, times, values) in &export {
        let curve = tl.curve(joint).unwrap();
        let ours: Vec<(f64, f64)> = curve.keys.iter().map(|k| (k.time_s, k.value)).collect();
        assert_eq!(ours.len(), times.len(), "{joint}");
        for ((t, v), (et, ev)) in ours.iter().zip(times.iter().zip(values)) {
            assert!(close(*t, *et) && close(*v, *ev), "{joint}: ({t}, {v}) vs ({et}, {ev})");
        }
        keys += ours.len();
    }
    assert_eq!(keys, 270);
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn listening_4_explicit_tangents_come_through_exactly() {
    let path = corpus_file("xar/rsait_Silverbotak__animations-Sit-BodyTalk-Listening-Listening_4-behavior.xar");
    let text = std::fs::read_to_string(&path).unwrap();
    let motion = xar::read(&text, "Listening_4").unwrap();
    let tl = &motion.items[0].timeline;
    let doc = roxmltree::Document::parse(&text).unwrap();
    let timeline = doc.descendants().find(|n| n.has_tag_name("Timeline")).unwrap();
    let fps: f64 = timeline.attribute("fps").unwrap().parse().unwrap();
    let start: f64 = timeline.attribute("start_frame").unwrap().parse().unwrap();
    let mut checked = 0;
    for key in doc.descendants().filter(|n| n.has_tag_name("Key")) {
        let tangents: Vec<_> = key.children().filter(|n| n.has_tag_name("Tangent")).collect();
        if tangents.is_empty() {
            continue;
        }
        let curve = key.parent().unwrap();
        let joint = curve.attribute("actuator").unwrap();
        let scale = if curve.attribute("unit") == Some("1") { 1.0 } else { PI / 180.0 };
        let frame: f64 = key.attribute("frame").unwrap().parse().unwrap();
        let ours = tl.curve(joint).unwrap().keys.iter().find(|k| k.time_s == (frame - start) / fps).unwrap();
        for t in tangents {
            let abscissa: f64 = t.attribute("abscissaParam").unwrap().parse().unwrap();
            let ordinate: f64 = t.attribute("ordinateParam").unwrap().parse().unwrap();
            let handle = if t.attribute("side") == Some("left") { ours.left } else { ours.right };
            assert_eq!(t.attribute("interpType"), Some("bezier"));
            assert_eq!(handle.interpolation, Interpolation::Bezier, "{joint}");
            assert_eq!(handle.dt_s, abscissa / fps, "{joint} dt = abscissa / fps");
            assert_eq!(handle.dv, ordinate * scale, "{joint} dv = ordinate in radians");
            checked += 1;
        }
    }
    assert_eq!(checked, 4, "two smooth keys with two tangents each");
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn center_strong_commented_curves_are_not_read() {
    let path = corpus_file("xar/rsait_Silverbotak__animations-Stand-Exclamation-NAO-Center_Strong_EXC_03-behavior.xar");
    let text = std::fs::read_to_string(&path).unwrap();
    let motion = xar::read(&text, "Center_Strong_EXC_03").unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let commented: Vec<String> = doc
        .descendants()
        .filter(|n| n.is_comment())
        .flat_map(|n| {
            n.text()
                .unwrap_or("")
                .split("actuator=\"")
                .skip(1)
                .map(|s| s.split('"').next().unwrap().to_string())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(commented, ["HeadPitch", "HeadYaw"], "the file comments out two curves");
    let live = expected_items(&text);
    let joints: Vec<&String> = motion.items[0].timeline.curves.iter().map(|c| &c.joint).collect();
    for joint in &commented {
        assert!(!joints.contains(&joint), "{joint} is only in a comment");
    }
    assert_eq!(actual_items(&motion), live);
    assert!(
        motion.items[0]
            .timeline
            .curves
            .iter()
            .all(|c| c.keys.iter().all(|k| k.left.interpolation == Interpolation::BezierAuto)),
        "the only `linear` tangents are in the comments"
    );
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn projects_read_from_folder_and_pml() {
    let dir = common::corpus();
    let jishnu = dir.join("projects/JishnuSetia_Nao-Dance-GAD-V1");
    let from_folder = project::read_path(&jishnu).unwrap();
    let from_pml = project::read_path(&jishnu.join("Nao-Dance-GAD-V1.pml")).unwrap();
    assert_eq!(from_folder, from_pml);
    assert_eq!(from_folder.format, InputFormat::Project);
    let text = std::fs::read_to_string(jishnu.join("behavior_1/behavior.xar")).unwrap();
    assert_eq!(actual_items(&from_folder), expected_items(&text));
    let generation = from_folder.generation.unwrap();
    assert!(generation.starts_with("gen D") && generation.ends_with(".pml format_version 5"), "{generation}");

    let qicore = dir.join("projects/aldebaran_libqicore__xarconverter-tests-behavior1");
    let m = project::read_path(&qicore).unwrap();
    let text = std::fs::read_to_string(qicore.join("behavior.xar")).unwrap();
    assert_eq!(actual_items(&m), expected_items(&text));
    let generation = m.generation.unwrap();
    assert!(generation.starts_with("gen B") && generation.contains("1.14-era behaviour folder"), "{generation}");
    // unit="-1": hands raw, joints in degrees.
    let doc = roxmltree::Document::parse(&text).unwrap();
    let first_key = |joint: &str| -> f64 {
        let curve = doc
            .descendants()
            .find(|n| n.has_tag_name("ActuatorCurve") && n.attribute("actuator") == Some(joint))
            .unwrap();
        assert_eq!(curve.attribute("unit"), Some("-1"));
        curve.children().find(|n| n.has_tag_name("Key")).unwrap().attribute("value").unwrap().parse().unwrap()
    };
    let tl = &m.items[0].timeline;
    assert_eq!(tl.curve("LHand").unwrap().keys[0].value, first_key("LHand"));
    assert!((tl.curve("HeadYaw").unwrap().keys[0].value - first_key("HeadYaw") * PI / 180.0).abs() < 1e-12);
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn pose_library_reads_degrees_and_radians() {
    let path = corpus_file("other/ros-naoqi_nao_robot__nao_pose-config-basic.xap");
    let text = std::fs::read_to_string(&path).unwrap();
    let m = xap::read(&text, "basic.xap").unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let positions: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("position")).collect();
    assert_eq!(m.items.len(), positions.len());
    for (item, pos) in m.items.iter().zip(&positions) {
        let name = pos.children().find(|n| n.has_tag_name("name")).and_then(|n| n.text()).unwrap();
        assert_eq!(item.name.as_deref(), Some(name));
        let radians = pos.children().any(|n| n.has_tag_name("version") && n.text() == Some("2"));
        let motors: Vec<_> = pos.descendants().filter(|n| n.has_tag_name("Motor")).collect();
        assert_eq!(item.timeline.curves.len(), motors.len(), "{name}");
        for motor in motors {
            let joint = motor.children().find(|n| n.has_tag_name("name")).and_then(|n| n.text()).unwrap();
            let value: f64 =
                motor.children().find(|n| n.has_tag_name("value")).and_then(|n| n.text()).unwrap().parse().unwrap();
            let scale = if radians || joint.ends_with("Hand") { 1.0 } else { PI / 180.0 };
            let key = item.timeline.curve(joint).unwrap().keys[0];
            assert_eq!(key.value, value * scale, "{name}/{joint}");
            assert_eq!(key.time_s, 0.04);
        }
    }
    let radian_positions =
        positions.iter().filter(|p| p.children().any(|n| n.has_tag_name("version") && n.text() == Some("2"))).count();
    assert!(radian_positions > 0 && radian_positions < positions.len(), "the sample mixes degrees and radians");
    assert_eq!(
        m.generation.unwrap(),
        format!(
            "pose library: {} position(s) in degrees, {radian_positions} in radians (<version>2</version>)",
            positions.len() - radian_positions
        )
    );
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn box_library_reads_without_motion_items() {
    let path = corpus_file("other/Tailor993_Pepper_waltz__boxlibraries-chachacha.cbl");
    let m = archive::read_cbl_path(&path).unwrap();
    assert_eq!(m.format, InputFormat::Cbl);
    assert!(m.items.is_empty(), "Move Along boxes hold no joint curves");
    // The boxes, listed independently from the archive.
    let bytes = std::fs::read(&path).unwrap();
    let mut boxes = Vec::new();
    let mut ar = ar::Archive::new(&bytes[..]);
    while let Some(entry) = ar.next_entry() {
        let mut entry = entry.unwrap();
        if entry.header().identifier() == b"data.tar.gz" {
            let mut gz = Vec::new();
            entry.read_to_end(&mut gz).unwrap();
            let mut tar_bytes = Vec::new();
            flate2::read::GzDecoder::new(&gz[..]).read_to_end(&mut tar_bytes).unwrap();
            for f in tar::Archive::new(&tar_bytes[..]).entries().unwrap() {
                let path = f.unwrap().path().unwrap().to_string_lossy().into_owned();
                if let Some(folder) = path.strip_suffix("/box.xar") {
                    boxes.push(folder.to_string());
                }
            }
        }
    }
    assert_eq!(boxes.len(), 2);
    for b in &boxes {
        assert!(
            m.warnings.contains(&format!("box `{b}` has no motion keys; it gives no timeline")),
            "{b}: {:?}",
            m.warnings
        );
    }
    assert!(m.generation.unwrap().starts_with("box library (.metadata Version 3.0, 2 box(es)): gen C"));
}
