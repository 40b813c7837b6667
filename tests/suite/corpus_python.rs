//! The Python and Webots readers (and writers) against real third-party
//! files in the corpus (`../shared/corpus`, or `$STSC_CORPUS`). The files
//! are read from there, never copied; the expected counts are computed
//! here from the text with simple line splitting, independently of the
//! readers.

use crate::common;

use std::path::{Path, PathBuf};

use stsc::emit::python::{PythonExport, PythonOptions, Runtime};
use stsc::number::NumberStyle;
use stsc::read::{InputFormat, ReadMotion};
use stsc::timeline::Timeline;

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    out.sort();
    assert!(!out.is_empty(), "no .{ext} files in {}", dir.display());
    out
}

fn name(path: &Path) -> String {
    path.file_name().unwrap().to_string_lossy().into_owned()
}

fn read_python(path: &Path) -> (String, ReadMotion) {
    let text = std::fs::read_to_string(path).unwrap();
    let motion = stsc::read::python::read(&text, &name(path)).unwrap_or_else(|e| panic!("{e}"));
    (text, motion)
}

/// Physical lines, whatever the line endings.
fn lines(text: &str) -> Vec<&str> {
    text.split(['\n', '\r']).filter(|l| !l.is_empty()).collect()
}

/// The statements `list.append(...)` of a file, trimmed, in file order.
fn appends<'a>(text: &'a str, list: &str) -> Vec<&'a str> {
    let prefix = format!("{list}.append(");
    lines(text).into_iter().map(str::trim).filter(|l| l.starts_with(&prefix)).collect()
}

/// Number tokens of a statement, split on everything that cannot be part
/// of a number.
fn tokens(statement: &str) -> Vec<&str> {
    let inner = &statement[statement.find('(').unwrap() + 1..];
    inner
        .split(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e')))
        .filter(|t| !t.is_empty())
        .collect()
}

/// The style a file's numbers are in, judged from its times lists alone:
/// `%.5f` when every time has five decimals.
fn expected_generation(text: &str) -> &'static str {
    let times: Vec<&str> = appends(text, "times").into_iter().flat_map(tokens).collect();
    let fixed5 = times.iter().all(|t| t.split_once('.').is_some_and(|(_, f)| f.len() == 5));
    let spaced = appends(text, "times").iter().all(|l| l.starts_with("times.append([ "));
    match (fixed5, spaced) {
        (true, true) => "Choregraphe 1.x (%.5f, spaced)",
        (true, false) => "Choregraphe (%.5f)",
        (false, false) => "Choregraphe 2.x (%g)",
        (false, true) => "unknown (%g, spaced)",
    }
}

fn check_python_file(path: &Path, format: InputFormat) {
    let (text, motion) = read_python(path);
    let file = name(path);
    assert_eq!(motion.format, format, "{file}");
    assert_eq!(motion.generation.as_deref(), Some(expected_generation(&text)), "{file}");
    assert_eq!(motion.items.len(), 1, "{file}");
    let timeline = &motion.items[0].timeline;

    // Joints and key counts, from the text.
    let names: Vec<String> =
        appends(&text, "names").iter().map(|l| l.split(['"', '\'']).nth(1).unwrap().to_string()).collect();
    let counts: Vec<usize> = appends(&text, "times").iter().map(|l| tokens(l).len()).collect();
    assert!(!names.is_empty(), "{file}");
    assert_eq!(text.matches("names.append(").count(), names.len(), "{file}");
    let joints: Vec<&str> = timeline.curves.iter().map(|c| c.joint.as_str()).collect();
    assert_eq!(joints, names, "{file}");
    let key_counts: Vec<usize> = timeline.curves.iter().map(|c| c.keys.len()).collect();
    assert_eq!(key_counts, counts, "{file}");

    // Times and values equal the text's numbers exactly.
    for (curve, (times, keys)) in timeline.curves.iter().zip(appends(&text, "times").iter().zip(appends(&text, "keys")))
    {
        let times: Vec<f64> = tokens(times).iter().map(|t| t.parse().unwrap()).collect();
        let got: Vec<f64> = curve.keys.iter().map(|k| k.time_s).collect();
        assert_eq!(got, times, "{file} {}", curve.joint);
        let numbers: Vec<f64> = tokens(keys).iter().map(|t| t.parse().unwrap()).collect();
        let values: Vec<f64> = match format {
            // value, type, dt, dv, type, dt, dv
            InputFormat::PythonBezier => numbers.chunks(7).map(|c| c[0]).collect(),
            _ => numbers,
        };
        let got: Vec<f64> = curve.keys.iter().map(|k| k.value).collect();
        assert_eq!(got, values, "{file} {}", curve.joint);
        let hand = curve.joint == "LHand" || curve.joint == "RHand";
        assert_eq!(curve.unit == stsc::timeline::CurveUnit::Ratio, hand, "{file} {}", curve.joint);
    }

    // Every time lies on the inferred frame grid.
    let fps = f64::from(timeline.fps);
    for key in timeline.curves.iter().flat_map(|c| &c.keys) {
        let frames = key.time_s * fps;
        assert!((frames - frames.round()).abs() < 1e-3, "{file}: {} s is not on a {fps} fps grid", key.time_s);
    }
    if format == InputFormat::PythonBezier {
        assert!(motion.warnings.is_empty(), "{file}: {:?}", motion.warnings);
    } else {
        assert!(motion.warnings.iter().any(|w| w.contains("rebuilt")), "{file}: {:?}", motion.warnings);
    }
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn every_bezier_export_parses() {
    let corpus = common::corpus();
    for path in files(&corpus.join("python-bezier"), "py") {
        check_python_file(&path, InputFormat::PythonBezier);
    }
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn every_simplified_export_parses() {
    let corpus = common::corpus();
    for path in files(&corpus.join("python-simplified"), "py") {
        check_python_file(&path, InputFormat::PythonSimplified);
    }
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn known_files_have_their_known_generation_and_start_frame() {
    let corpus = common::corpus();
    // (file, generation, fps, start frame, item name), from SOURCES.md and
    // formats.md §2.6 and §8.
    let cases = [
        (
            "python-bezier/jperdek_socialRobotEnv__naoRobotAPI-robot-kruzenie-ruky_v_sede_dole.py",
            "Choregraphe 2.x (%g)",
            Some(25),
            1,
            None,
        ),
        ("python-bezier/matteonestola_DanceBot__positions-i_arm_dance.py", "Choregraphe 2.x (%g)", Some(25), 0, None),
        ("python-bezier/matteonestola_DanceBot__positions-i_front_arms.py", "Choregraphe 2.x (%g)", Some(25), 0, None),
        ("python-bezier/Rctue_nao-lib__gestures-Neutral.py", "Choregraphe 1.x (%.5f, spaced)", Some(25), 0, None),
        (
            "python-bezier/DAInamite_programming-humanoid-robot-in-python__joint_control-keyframes-leftBackToStand.py",
            "Choregraphe (%.5f)",
            None,
            0,
            Some("leftBackToStand"),
        ),
        ("python-simplified/matteonestola_DanceBot__positions-i_disco.py", "Choregraphe 2.x (%g)", Some(25), 0, None),
        (
            "python-simplified/Rctue_nao-lib__gestures-HittingPosition.py",
            "Choregraphe 1.x (%.5f, spaced)",
            Some(25),
            0,
            None,
        ),
    ];
    for (file, generation, fps, start_frame, item) in cases {
        let (_, motion) = read_python(&corpus.join(file));
        assert_eq!(motion.generation.as_deref(), Some(generation), "{file}");
        let t = &motion.items[0].timeline;
        if let Some(fps) = fps {
            assert_eq!(t.fps, fps, "{file}");
        }
        assert_eq!(t.start_frame, start_frame, "{file}");
        assert_eq!(motion.items[0].name.as_deref(), item, "{file}");
    }
}

fn block_lines(text: &str) -> Vec<&str> {
    lines(text)
        .into_iter()
        .map(str::trim)
        .filter(|l| l.starts_with("names.append(") || l.starts_with("times.append(") || l.starts_with("keys.append("))
        .collect()
}

fn rewrite(timeline: &Timeline, export: PythonExport, numbers: NumberStyle) -> String {
    let options = PythonOptions {
        export,
        numbers,
        runtime: Runtime::None,
        comments: Vec::new(),
        controller: None,
        preflight: None,
    };
    stsc::emit::python::write(timeline, &options).unwrap_or_else(|e| panic!("{e}"))
}

/// formats.md §2.8: these 2.x files round-trip through `%g` without a
/// single change, so writing what was read gives back their blocks, byte
/// for byte (times, values and handles).
#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn choregraphe_2x_files_round_trip_token_for_token() {
    let corpus = common::corpus();
    let cases = [
        ("python-bezier/matteonestola_DanceBot__positions-i_arm_dance.py", PythonExport::Bezier),
        ("python-bezier/matteonestola_DanceBot__positions-i_front_arms.py", PythonExport::Bezier),
        ("python-bezier/jperdek_socialRobotEnv__naoRobotAPI-robot-kruzenie-ruky_v_sede_dole.py", PythonExport::Bezier),
        ("python-simplified/matteonestola_DanceBot__positions-i_disco.py", PythonExport::Simplified),
        ("python-simplified/zhexenova_NAO_Planning__animations-thinking3_pose.py", PythonExport::Simplified),
    ];
    for (file, export) in cases {
        let (text, motion) = read_python(&corpus.join(file));
        let written = rewrite(&motion.items[0].timeline, export, NumberStyle::G6);
        assert!(written.starts_with(text.lines().next().unwrap()), "{file}: same header line");
        let (want, got) = (block_lines(&text), block_lines(&written));
        assert!(want.len() >= 3 && want.len() % 3 == 0, "{file}: blocks of three statements");
        assert_eq!(got.len(), want.len(), "{file}");
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(g, w, "{file}");
        }
        // And the numbers of both files are the same.
        let again = stsc::read::python::read(&written, "rewritten.py").unwrap();
        assert_eq!(again.items[0].timeline, motion.items[0].timeline, "{file}");
    }
}

/// The `%.5f` files come back with the same numbers, in Choregraphe 2.x's
/// layout: no space after `[`, alphabetical blocks, and `-0.00000` written
/// as `0.00000`.
#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn fixed5_files_round_trip_their_numbers() {
    let corpus = common::corpus();
    let cases = [
        ("python-bezier/Rctue_nao-lib__gestures-Neutral.py", PythonExport::Bezier),
        (
            "python-bezier/DAInamite_programming-humanoid-robot-in-python__joint_control-keyframes-leftBackToStand.py",
            PythonExport::Bezier,
        ),
        ("python-simplified/Rctue_nao-lib__gestures-HittingPosition.py", PythonExport::Simplified),
    ];
    for (file, export) in cases {
        let (text, motion) = read_python(&corpus.join(file));
        let written = rewrite(&motion.items[0].timeline, export, NumberStyle::Fixed5);
        let normalise = |l: &str| l.replace("[ ", "[").replace("-0.00000", "0.00000");
        // Blocks by joint name: the writer sorts them.
        let blocks = |t: &str| {
            let lines = block_lines(t);
            let mut blocks: Vec<Vec<String>> =
                lines.chunks(3).map(|c| c.iter().map(|l| normalise(l)).collect()).collect();
            blocks.sort();
            blocks
        };
        assert!(!blocks(&text).is_empty(), "{file}");
        assert_eq!(blocks(&written), blocks(&text), "{file}");
    }
}

fn read_webots(path: &Path) -> (String, ReadMotion) {
    let text = std::fs::read_to_string(path).unwrap();
    let motion = stsc::read::webots::read(&text, &name(path)).unwrap_or_else(|e| panic!("{e}"));
    (text, motion)
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn every_webots_motion_parses_and_plays_linearly() {
    let corpus = common::corpus();
    for path in files(&corpus.join("webots"), "motion") {
        let (text, motion) = read_webots(&path);
        let file = name(&path);
        assert_eq!(motion.format, InputFormat::WebotsMotion);
        let all = lines(&text);
        let old = all[0] == "#WEBOTS_MOTION,V1.0";
        let want = if old { "Webots V1.0 (old layout, names on line 2)" } else { "Webots V1.0" };
        assert_eq!(motion.generation.as_deref(), Some(want), "{file}");
        let (names, poses): (Vec<&str>, &[&str]) = if old {
            (all[1].split(',').collect(), &all[2..])
        } else {
            (all[0].split(',').skip(2).collect(), &all[1..])
        };
        let t = &motion.items[0].timeline;
        let joints: Vec<&str> = t.curves.iter().map(|c| c.joint.as_str()).collect();
        assert_eq!(joints, names, "{file}");
        assert!(!text.contains('*'), "these files define every value");
        // (time, values) of every pose, read here by splitting.
        let table: Vec<(f64, Vec<f64>)> = poses
            .iter()
            .map(|l| {
                let fields: Vec<&str> = l.split(',').collect();
                let ms: Vec<f64> = fields[0].split(':').map(|p| p.parse().unwrap()).collect();
                let t = (ms[0] * 60.0 + ms[1]) + ms[2] / 1000.0;
                (t, fields[2..].iter().map(|v| v.parse().unwrap()).collect())
            })
            .collect();
        for (j, curve) in t.curves.iter().enumerate() {
            assert_eq!(curve.keys.len(), table.len(), "{file} {}", curve.joint);
            for (p, (time, values)) in table.iter().enumerate() {
                assert!((curve.keys[p].time_s - time).abs() < 1e-12);
                assert!((curve.evaluate(*time) - values[j]).abs() < 1e-12, "{file} {} pose {p}", curve.joint);
                if let Some((next_time, next_values)) = table.get(p + 1) {
                    let mid = 0.5 * (time + next_time);
                    let want = 0.5 * (values[j] + next_values[j]);
                    assert!(
                        (curve.evaluate(mid) - want).abs() < 1e-9,
                        "{file} {} between poses {p} and {}",
                        curve.joint,
                        p + 1
                    );
                }
            }
        }
        // Sampled back at 40 ms, the poses come back.
        let written = stsc::emit::webots::write(t, stsc::emit::webots::DEFAULT_STEP_S).unwrap();
        let again = stsc::read::webots::read(&written, "again.motion").unwrap();
        let back = &again.items[0].timeline;
        for curve in &t.curves {
            let other = back.curve(&curve.joint).expect("same joints");
            assert_eq!(other.keys.len(), curve.keys.len(), "{file} {}", curve.joint);
            for (a, b) in curve.keys.iter().zip(&other.keys) {
                assert_eq!(a.time_s, b.time_s);
                assert_eq!(a.value, b.value, "{file} {}: 3-decimal values print exactly in %g", curve.joint);
            }
        }
    }
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn both_webots_layouts_of_turn_left_60_read_the_same() {
    let corpus = common::corpus();
    let (_, old) = read_webots(&corpus.join("webots/GiorgosMethe_TucAgent3D__motions-TurnLeft60.motion"));
    let (_, new) =
        read_webots(&corpus.join("webots/cyberbotics_webots__projects-robots-softbank-nao-motions-TurnLeft60.motion"));
    assert_eq!(old.items, new.items);
    assert_eq!(new.items[0].timeline.fps, 25);
}
