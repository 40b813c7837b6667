//! `stsc plot` through the real binary: formats, views, bad input and exit
//! statuses, nothing half-written.

use assert_cmd::Command;
use predicates::prelude::*;

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

fn parse_xml(text: &str) -> roxmltree::Document<'_> {
    let options = roxmltree::ParsingOptions { allow_dtd: true, ..roxmltree::ParsingOptions::default() };
    roxmltree::Document::parse_with_options(text, options).expect("well-formed XML")
}

fn panels(text: &str) -> Vec<String> {
    parse_xml(text).descendants().filter_map(|n| n.attribute("data-panel")).map(str::to_string).collect()
}

#[test]
fn chair_to_svg_file_by_extension() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stand.svg");
    stsc()
        .args(["plot", "--chair", "11", "-o"])
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("SVG plot of stand up from a chair 11 cm high (check: stands)"));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("<svg "), "{}", &text[..40.min(text.len())]);
    assert_eq!(panels(&text), ["header", "curves", "balance", "figure"]);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary files left");
}

#[test]
fn format_html_overrides_the_extension_and_views_pick_one_picture() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("page.out");
    stsc().args(["plot", "--chair", "11", "--format", "html", "-q", "-o"]).arg(&out).assert().success().stderr("");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("<!DOCTYPE html>"));
    assert_eq!(panels(&text), ["curves", "balance", "figure"]);
    let html = dir.path().join("balance.html");
    stsc().args(["plot", "--chair", "11", "--view", "balance", "-q", "-o"]).arg(&html).assert().success();
    assert_eq!(panels(&std::fs::read_to_string(&html).unwrap()), ["balance"]);
    // Standard output: SVG unless told otherwise.
    let got = stsc().args(["plot", "--chair", "11", "--view", "figure", "-q", "-o", "-"]).assert().success();
    let text = String::from_utf8(got.get_output().stdout.clone()).unwrap();
    assert_eq!(panels(&text), ["figure"]);
}

#[test]
fn planning_options_reach_the_plot() {
    let got = stsc()
        .args(["plot", "--chair", "11", "--model", "paper", "--phases", "transfer", "--view", "figure", "-q"])
        .assert()
        .success();
    let text = String::from_utf8(got.get_output().stdout.clone()).unwrap();
    let doc = parse_xml(&text);
    let labels: Vec<&str> = doc.descendants().filter_map(|n| n.attribute("data-label")).collect();
    assert!(labels.iter().any(|l| l.contains("com-transfer")), "{labels:?}");
    assert!(!labels.iter().any(|l| l.contains("standing")), "the transfer-only plan has no standing phase: {labels:?}");
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let cases: &[&[&str]] = &[
        &["plot", "-o", "x.svg"],
        &["plot", "--chair", "-3", "-o", "x.svg"],
        &["plot", "--chair", "11", "-o", "x.png"],
        &["plot", "--chair", "11", "--item", "Stand", "-o", "x.svg"],
        &["plot", "--chair", "11", "--view", "sideways"],
        &["plot", "--chair", "11", "--margin", "50"],
        &["plot", "missing-motion.py", "-o", "x.svg"],
    ];
    let dir = tempfile::tempdir().unwrap();
    for args in cases {
        let out = stsc().current_dir(dir.path()).args(*args).assert().code(2);
        let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        if !args.contains(&"sideways") {
            // clap's own usage errors span lines; stsc's are one line.
            assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
            assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
        }
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written");
}

#[test]
fn a_failed_plot_leaves_the_old_file_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.svg");
    std::fs::write(&out, "old").unwrap();
    stsc().args(["plot", "--chair", "0", "-o"]).arg(&out).assert().code(2);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    let missing = dir.path().join("no-such-folder").join("x.svg");
    stsc().args(["plot", "--chair", "11", "-q", "-o"]).arg(&missing).assert().code(4);
    assert!(!missing.exists());
}

#[test]
fn sweep_json_files_plot_and_other_json_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep.json");
    stsc()
        .args(["sweep", "--chair", "10..11", "--step", "1", "--ankle-from-edge", "4..6", "--ankle-step", "2"])
        .args(["--format", "json", "-o"])
        .arg(&sweep)
        .assert()
        .success();
    // Without trials: the map of the check's verdicts, no rate.
    let out = dir.path().join("map.svg");
    stsc()
        .arg("plot")
        .arg(&sweep)
        .arg("-o")
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("SVG plot of sweep"));
    assert_eq!(panels(&std::fs::read_to_string(&out).unwrap()), ["header", "sweep-map"]);
    let html = dir.path().join("map.html");
    stsc().arg("plot").arg(&sweep).args(["--view", "map", "-q", "-o"]).arg(&html).assert().success();
    assert!(std::fs::read_to_string(&html).unwrap().starts_with("<!DOCTYPE html>"));
    stsc()
        .arg("plot")
        .arg(&sweep)
        .args(["--view", "rate", "-o", "-"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("holds no trials' success rates"));
    // A JSON that is not a sweep: one line, exit 2, nothing written.
    let report = dir.path().join("plan.json");
    stsc().args(["compile", "--chair", "11", "-q", "-o"]).arg(&report).assert().success();
    let bad = dir.path().join("bad.svg");
    let got = stsc().arg("plot").arg(&report).arg("-o").arg(&bad).assert().code(2);
    let stderr = String::from_utf8(got.get_output().stderr.clone()).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("not a sweep: the top level is an object"), "{stderr}");
    assert!(!bad.exists());
    // Motion views are for motions.
    stsc()
        .arg("plot")
        .arg(&sweep)
        .args(["--view", "balance", "-o", "-"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("a sweep's views are `all`, `rate` and `map`"));
    stsc()
        .args(["plot", "--chair", "11", "--view", "rate", "-o", "-"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("draw a sweep"));
}
