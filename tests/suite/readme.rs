//! The README runs as written: every command of its `sh` blocks is run, in
//! order, in a fresh copy of the checkout (the files `git ls-files` lists)
//! with the built `stsc` first on the path, and must succeed; the sample
//! outputs it marks (`<!-- README test: ... -->` before a fenced block) are
//! compared with what the commands print and write.
//!
//! Two lines are not run: `cargo test` (this suite itself) and `cargo run
//! --release -- ARGS`, which is run as `stsc ARGS` (the same program, built
//! here in the test profile).
//!
//! `STSC_UPDATE_README=1 cargo test --test suite readme` rewrites the
//! marked samples from what the commands print; review the diff.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

/// One command of an `sh` block: the line as written and what runs.
struct Step {
    line: usize,
    written: String,
    run: Option<String>,
}

/// The commands of the README's `sh` blocks, comments cut off.
fn steps(readme: &str) -> Vec<Step> {
    let mut out = Vec::new();
    let mut in_sh = false;
    for (i, line) in readme.lines().enumerate() {
        let trimmed = line.trim();
        if trimmed.starts_with("```") {
            in_sh = !in_sh && trimmed == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        // A comment is `#` after two spaces (or a line of its own).
        let command = match line.find("  #") {
            Some(i) => &line[..i],
            None if trimmed.starts_with('#') => "",
            None => line,
        }
        .trim();
        if command.is_empty() {
            continue;
        }
        let run = if command == "cargo test" {
            None
        } else if let Some(args) = command.strip_prefix("cargo run --release -- ") {
            Some(format!("stsc {args}"))
        } else {
            Some(command.to_string())
        };
        out.push(Step { line: i + 1, written: command.to_string(), run });
    }
    out
}

/// A marked sample: what it shows, where its fenced block starts and ends
/// (line indices of the fences), and its lines.
struct Sample {
    what: String,
    open: usize,
    close: usize,
    lines: Vec<String>,
}

const MARK: &str = "<!-- README test: ";

fn samples(readme: &str) -> Vec<Sample> {
    let lines: Vec<&str> = readme.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(rest) = line.trim().strip_prefix(MARK) else { continue };
        let what = rest.trim_end_matches("-->").trim().to_string();
        let open = (i + 1..lines.len()).find(|&j| lines[j].trim_start().starts_with("```")).expect("a block follows");
        let close = (open + 1..lines.len()).find(|&j| lines[j].trim() == "```").expect("the block ends");
        out.push(Sample { what, open, close, lines: lines[open + 1..close].iter().map(|l| l.to_string()).collect() });
    }
    out
}

/// The files of the checkout, copied into `dest`.
fn copy_checkout(dest: &Path) {
    let root = common::root();
    let listed = Command::new("git").arg("-C").arg(&root).args(["ls-files", "-z"]).output().expect("git runs");
    assert!(listed.status.success(), "git ls-files: {}", String::from_utf8_lossy(&listed.stderr));
    let names: Vec<PathBuf> = listed
        .stdout
        .split(|&b| b == 0)
        .filter(|n| !n.is_empty())
        .map(|n| PathBuf::from(String::from_utf8_lossy(n).into_owned()))
        .collect();
    assert!(names.iter().any(|n| n == Path::new("README.md")), "the checkout lists README.md");
    for name in names {
        let from = root.join(&name);
        if !from.is_file() {
            continue; // deleted in the work tree
        }
        let to = dest.join(&name);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(&from, &to).unwrap();
    }
}

/// Runs `command` with bash in `dir`, `stsc` first on the path; returns
/// (status, stdout, stderr).
fn run(dir: &Path, home: &Path, command: &str) -> (Option<i32>, String, String) {
    let bin = assert_cmd::cargo::cargo_bin("stsc");
    let mut path = bin.parent().unwrap().as_os_str().to_owned();
    path.push(":");
    path.push(std::env::var_os("PATH").unwrap_or_default());
    let out = Command::new("bash")
        .args(["-o", "pipefail", "-c", command])
        .current_dir(dir)
        .env("PATH", path)
        .env("HOME", home)
        .env_remove("NO_COLOR")
        .env("TERM", "dumb")
        .env("PAGER", "cat")
        .env("MANPAGER", "cat")
        .stdin(std::process::Stdio::null())
        .output()
        .expect("bash runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Whether `sample` (lines, `...` standing for anything) is an excerpt of
/// `text`: each line in order, a line ending in `...` a prefix of one.
fn is_excerpt(sample: &[String], text: &str) -> Result<(), String> {
    let mut lines = text.lines();
    for s in sample.iter().filter(|s| s.trim() != "...") {
        let found = match s.strip_suffix("...") {
            Some(prefix) => lines.any(|l| l.starts_with(prefix)),
            None => lines.any(|l| l == s),
        };
        if !found {
            return Err(format!("not found in order: {s:?}"));
        }
    }
    Ok(())
}

#[test]
fn every_readme_command_runs_and_its_samples_match() {
    let root = common::root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let checkout = tempfile::tempdir().unwrap();
    let home = tempfile::tempdir().unwrap();
    copy_checkout(checkout.path());
    let dir = checkout.path();

    let steps = steps(&readme);
    assert!(steps.len() >= 20, "the README's commands: {}", steps.len());
    let mut outputs: Vec<(String, String, String)> = Vec::new();
    // The files the samples show, as the first command that wrote them left
    // them (later commands may write them again).
    let samples = samples(&readme);
    let mut files: Vec<(String, String)> = Vec::new();
    for step in &steps {
        let Some(command) = &step.run else { continue };
        let (status, stdout, stderr) = run(dir, home.path(), command);
        assert_eq!(
            status,
            Some(0),
            "README.md:{}: `{}` failed:\n{stderr}{}",
            step.line,
            step.written,
            &stdout[..stdout.len().min(2000)]
        );
        outputs.push((command.clone(), stdout, stderr));
        for sample in &samples {
            let Some(file) = sample.what.strip_prefix("excerpt of ").map(|f| f.trim_matches('`')) else { continue };
            if !files.iter().any(|(f, _)| f == file) {
                if let Ok(text) = std::fs::read_to_string(dir.join(file)) {
                    files.push((file.to_string(), text));
                }
            }
        }
    }
    assert!(steps.iter().any(|s| s.run.is_none()), "`cargo test` is the only command not run");

    let update = std::env::var_os("STSC_UPDATE_README").is_some_and(|v| v == "1");
    let mut lines: Vec<String> = readme.lines().map(str::to_string).collect();
    let mut failures = Vec::new();
    assert!(samples.len() >= 3, "marked samples: {}", samples.len());
    // Rewritten from the last, so that earlier line numbers hold.
    for sample in samples.iter().rev() {
        if let Some(command) = sample.what.strip_prefix("stderr of ") {
            let command = command.trim_matches('`');
            let (_, _, stderr) = outputs
                .iter()
                .find(|(c, _, _)| c == command)
                .unwrap_or_else(|| panic!("`{command}` is not a command of the README"));
            let got: Vec<String> = stderr.lines().map(str::to_string).collect();
            if got != sample.lines {
                failures.push(format!(
                    "the sample of {}:\n{}\nis now:\n{}",
                    sample.what,
                    sample.lines.join("\n"),
                    stderr
                ));
                lines.splice(sample.open + 1..sample.close, got);
            }
        } else if let Some(command) = sample.what.strip_prefix("stdout of ") {
            let command = command.trim_matches('`');
            let (_, stdout, _) = outputs
                .iter()
                .find(|(c, _, _)| c == command)
                .unwrap_or_else(|| panic!("`{command}` is not a command of the README"));
            if let Err(e) = is_excerpt(&sample.lines, stdout) {
                failures.push(format!("the sample of {} is no excerpt of its output ({e}):\n{stdout}", sample.what));
            }
        } else if let Some(file) = sample.what.strip_prefix("excerpt of ") {
            let file = file.trim_matches('`');
            let (_, text) =
                files.iter().find(|(f, _)| f == file).unwrap_or_else(|| panic!("no README command writes `{file}`"));
            if let Err(e) = is_excerpt(&sample.lines, text) {
                failures.push(format!("the excerpt of {file} ({e})"));
            }
        } else {
            panic!("unknown README test mark `{}`", sample.what);
        }
    }
    if update && !failures.is_empty() {
        let mut text = lines.join("\n");
        text.push('\n');
        std::fs::write(root.join("README.md"), text).unwrap();
    }
    assert!(failures.is_empty(), "{}\n(STSC_UPDATE_README=1 rewrites the stderr samples)", failures.join("\n\n"));
}

/// The README's sweep rows (`| 8.00 | ...`) are rows of `docs/sweep.md`,
/// whose tables `tests/suite/sweep.rs` keeps in step with the code.
#[test]
fn the_readme_sweep_rows_are_computed_ones() {
    let root = common::root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let doc = std::fs::read_to_string(root.join("docs/sweep.md")).unwrap();
    let rows: Vec<&str> = readme
        .lines()
        .filter(|l| {
            l.strip_prefix("| ")
                .and_then(|r| r.split(' ').next())
                .is_some_and(|c| c.contains('.') && c.parse::<f64>().is_ok())
        })
        .collect();
    assert!(rows.len() >= 5, "{rows:?}");
    for row in rows {
        assert!(doc.lines().any(|l| l == row), "README row not in docs/sweep.md: {row}");
    }
}

#[test]
fn the_readme_parser_finds_commands_and_samples() {
    let text = "x\n```sh\nstsc a --b 1   # c\n# only a comment\ncargo test\ncargo run --release -- d\n```\n\
                <!-- README test: stderr of `stsc a --b 1` -->\n```\nline\n```\n";
    let s = steps(text);
    let run: Vec<Option<&str>> = s.iter().map(|s| s.run.as_deref()).collect();
    assert_eq!(run, [Some("stsc a --b 1"), None, Some("stsc d")]);
    assert_eq!(s[0].line, 3);
    let m = samples(text);
    assert_eq!(m.len(), 1);
    assert_eq!(m[0].what, "stderr of `stsc a --b 1`");
    assert_eq!(m[0].lines, ["line"]);
    assert!(is_excerpt(&["b".into(), "...".into(), "d...".into()], "a\nb\nc\ndef\n").is_ok());
    assert!(is_excerpt(&["c".into(), "b".into()], "a\nb\nc\n").is_err(), "order matters");
}
