//! `stsc inspect` over every file of the third-party corpus
//! (`../shared/corpus`): each reads without error, and its summary is
//! snapshotted, so any change in how stsc reads real Choregraphe and Webots
//! files shows up as a diff.

use crate::common;

use std::path::{Path, PathBuf};

use assert_cmd::Command;

/// Every motion file and project folder of the corpus, relative to it.
fn inputs(corpus: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for kind in ["python-bezier", "python-simplified", "xar", "webots", "other"] {
        let mut files: Vec<PathBuf> =
            std::fs::read_dir(corpus.join(kind)).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_file()).collect();
        files.sort();
        out.extend(files.into_iter().map(|p| p.strip_prefix(corpus).unwrap().to_path_buf()));
    }
    let mut projects: Vec<PathBuf> =
        std::fs::read_dir(corpus.join("projects")).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir()).collect();
    projects.sort();
    out.extend(projects.into_iter().map(|p| p.strip_prefix(corpus).unwrap().to_path_buf()));
    out
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn every_corpus_file_inspects_and_matches_its_snapshot() {
    let corpus = common::corpus();
    let files = inputs(&corpus);
    assert!(files.len() >= 20, "the corpus has {} inputs", files.len());
    for rel in &files {
        let out = Command::cargo_bin("stsc").unwrap().current_dir(&corpus).arg("inspect").arg(rel).assert().success();
        let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
        assert!(text.starts_with("format "), "{}: {text}", rel.display());
        let name = rel.to_string_lossy().replace(['/', '.'], "_");
        insta::with_settings!({ description => rel.display().to_string(), omit_expression => true }, {
            insta::assert_snapshot!(format!("inspect_{name}"), text);
        });
        // The JSON summary parses and agrees on the number of timelines.
        let json = Command::cargo_bin("stsc")
            .unwrap()
            .current_dir(&corpus)
            .args(["inspect", "--json"])
            .arg(rel)
            .assert()
            .success();
        let value: serde_json::Value = serde_json::from_slice(&json.get_output().stdout).unwrap();
        let timelines =
            text.lines().find(|l| l.starts_with("timelines")).unwrap().split_whitespace().last().unwrap().to_string();
        assert_eq!(value["timelines"].as_array().unwrap().len().to_string(), timelines, "{}", rel.display());
    }
}
