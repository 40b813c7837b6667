//! The bad-input catalogue (`fixtures/invalid/cases.toml`): every case runs
//! the real binary under a 1 GiB address-space cap and a timeout, and must
//! exit with its documented status, print exactly one `error:` line on
//! stderr and nothing on stdout (no panic, no backtrace, no warning before
//! the error, no usage block), write nothing, and never run code from its
//! input.
//! All messages are snapshotted together, so any change to a message is a
//! reviewable diff.

use crate::common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::Deserialize;

#[derive(Deserialize)]
struct Cases {
    case: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    args: Vec<String>,
    status: i32,
}

/// Inputs too big, binary or repetitive to keep as files: built here.
fn generate(name: &str, dir: &Path) -> PathBuf {
    let path = dir.join(name);
    let nao = std::fs::read_to_string(common::root().join("robots/nao-v5.toml")).unwrap();
    let edit = |from: &str, to: &str| {
        assert!(nao.contains(from), "the description has `{from}`");
        std::fs::write(&path, nao.replacen(from, to, 1)).unwrap();
    };
    match name {
        "robot-misspelt.toml" => edit("mass_kg = 1.04956", "mas_kg = 1.04956"),
        "robot-negative-mass.toml" => edit("mass_kg = 0.38968", "mass_kg = -0.38968"),
        "robot-unknown-parent.toml" => edit("parent = \"LThigh\"", "parent = \"LThighs\""),
        "robot-reversed-limits.toml" => edit("lower_rad = -1.53589", "lower_rad = 1.53589"),
        "robot-bad-posture.toml" => edit("LKneePitch = 0.70", "LKneePitch = 7.0"),
        "huge.py" => {
            // 2 GiB, sparse: nothing is written to disk but the size.
            let f = std::fs::File::create(&path).unwrap();
            f.set_len(2 << 30).unwrap();
        }
        "deep.xar" => {
            let mut text = String::from("<?xml version=\"1.0\"?>\n<ChoregrapheProject xar_version=\"3\">");
            text.push_str(&"<Box>".repeat(100_000));
            text.push_str(&"</Box>".repeat(100_000));
            text.push_str("</ChoregrapheProject>\n");
            std::fs::write(&path, text).unwrap();
        }
        "truncated.crg" => {
            let full = crg(&[("behavior.xar", b"<?xml version=\"1.0\"?>\n".to_vec())]);
            std::fs::write(&path, &full[..full.len() / 2]).unwrap();
        }
        "escape.crg" => std::fs::write(&path, crg(&[("../evil.xar", b"x".to_vec())])).unwrap(),
        "huge-member.crg" => std::fs::write(&path, crg_with_declared_size(8_000_000_000)).unwrap(),
        "corrupt.cbl" => std::fs::write(
            &path,
            ar(&[
                ("control.tar.gz", vec![0x1f, 0x8b, 8, 0, 1, 2, 3, 4, 5, 6]),
                ("data.tar.gz", b"garbage".to_vec()),
                ("debian-binary", b"2.0\r\n".to_vec()),
            ]),
        )
        .unwrap(),
        "occupied" => {
            std::fs::create_dir_all(&path).unwrap();
            std::fs::write(path.join("keep.txt"), "precious").unwrap();
        }
        "copy.py" => {
            std::fs::copy(common::root().join("fixtures/invalid/py-repeated-times.py"), &path).map(|_| ()).unwrap()
        }
        other => panic!("no generator for `{other}`"),
    }
    path
}

fn ar(members: &[(&str, Vec<u8>)]) -> Vec<u8> {
    let mut out = b"!<arch>\n".to_vec();
    for (name, data) in members {
        let header = format!("{:<16}{:<12}{:<6}{:<6}{:<8}{:<10}`\n", format!("{name}/"), 0, 0, 0, 100644, data.len());
        out.extend(header.as_bytes());
        out.extend(data);
        if data.len() % 2 == 1 {
            out.push(b'\n');
        }
    }
    out
}

/// A hand-made ustar header, so that any name (even `../x`) and any
/// declared size go in.
fn ustar_header(name: &str, size: u64) -> [u8; 512] {
    let mut h = [0u8; 512];
    h[..name.len()].copy_from_slice(name.as_bytes());
    h[100..107].copy_from_slice(b"0000644");
    h[124..135].copy_from_slice(format!("{size:011o}").as_bytes());
    h[136..147].copy_from_slice(b"00000000000");
    h[156] = b'0';
    h[257..263].copy_from_slice(b"ustar\0");
    h[263..265].copy_from_slice(b"00");
    h[148..156].copy_from_slice(b"        ");
    let sum: u32 = h.iter().map(|b| u32::from(*b)).sum();
    h[148..155].copy_from_slice(format!("{sum:06o}\0").as_bytes());
    h
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(bytes).unwrap();
    gz.finish().unwrap()
}

fn tar_gz(files: &[(&str, Vec<u8>)]) -> Vec<u8> {
    let mut tar = Vec::new();
    for (name, data) in files {
        tar.extend(ustar_header(name, data.len() as u64));
        tar.extend(data);
        tar.extend(std::iter::repeat_n(0, (512 - data.len() % 512) % 512));
    }
    tar.extend([0u8; 1024]);
    gzip(&tar)
}

fn crg_with_data(data_tar_gz: Vec<u8>) -> Vec<u8> {
    let control = tar_gz(&[("control", b"Type: ChoregrapheProject\nVersion: 2.0\n".to_vec())]);
    ar(&[("debian-binary", b"2.0\n".to_vec()), ("control.tar.gz", control), ("data.tar.gz", data_tar_gz)])
}

fn crg(files: &[(&str, Vec<u8>)]) -> Vec<u8> {
    crg_with_data(tar_gz(files))
}

/// A `.crg` whose data tar declares a member of `size` bytes but holds few.
fn crg_with_declared_size(size: u64) -> Vec<u8> {
    let mut tar = ustar_header("behavior.xar", size).to_vec();
    tar.extend([b'x'; 4096]);
    crg_with_data(gzip(&tar))
}

#[test]
fn every_bad_input_is_one_clear_line_with_its_status() {
    let root = common::root();
    let fixtures = root.join("fixtures/invalid");
    let cases: Cases = toml::from_str(&std::fs::read_to_string(fixtures.join("cases.toml")).unwrap()).unwrap();
    assert!(cases.case.len() >= 40, "the catalogue has {} cases", cases.case.len());
    let binary = assert_cmd::cargo::cargo_bin("stsc");
    let mut report = String::new();
    let mut failures: Vec<String> = Vec::new();
    for case in &cases.case {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let args: Vec<String> = case
            .args
            .iter()
            .map(|a| {
                if let Some(name) = a.strip_prefix('@') {
                    fixtures.join(name).display().to_string()
                } else if let Some(name) = a.strip_prefix('%') {
                    let trailing = if name.ends_with('/') { "/" } else { "" };
                    let name = name.trim_end_matches('/');
                    let path = dir.path().join(name);
                    if !path.exists() {
                        generate(name, dir.path());
                    }
                    format!("{}{trailing}", path.display())
                } else {
                    a.replace("$OUT", &out.display().to_string())
                }
            })
            .collect();
        // Run under a 1 GiB address-space cap; a reader that allocated
        // without bound would die instead of answering.
        let mut script = format!("ulimit -v 1048576; exec '{}'", binary.display());
        for a in &args {
            script.push_str(&format!(" '{}'", a.replace('\'', "'\\''")));
        }
        let started = Instant::now();
        let output = assert_cmd::Command::new("sh")
            .args(["-c", &script])
            .current_dir(dir.path())
            .timeout(Duration::from_secs(60))
            .output()
            .unwrap();
        let elapsed = started.elapsed();
        let stderr = String::from_utf8_lossy(&output.stderr).to_string();
        let stdout = String::from_utf8_lossy(&output.stdout).to_string();
        let status = output.status.code();
        // The promise, literally: one line on stderr, an `error:` line,
        // nothing on stdout, the documented status, in bounded time.
        let lines: Vec<&str> = stderr.lines().collect();
        if status != Some(case.status) {
            failures.push(format!("{}: status {status:?}, expected {}; stderr:\n{stderr}", case.name, case.status));
        }
        if lines.len() != 1 || !stderr.ends_with('\n') || !lines[0].starts_with("error: ") {
            failures.push(format!(
                "{}: expected one `error:` line on stderr, got {}:\n{stderr}",
                case.name,
                lines.len()
            ));
        }
        if !stdout.is_empty() {
            failures.push(format!("{}: expected nothing on stdout, got:\n{stdout}", case.name));
        }
        if elapsed >= Duration::from_secs(30) {
            failures.push(format!("{}: took {elapsed:?}", case.name));
        }
        // Nothing was written, and nothing the input asked for happened.
        for ext in ["", ".py", ".xar", ".docx"] {
            let p = PathBuf::from(format!("{}{ext}", out.display()));
            assert!(!p.exists(), "{}: wrote {}", case.name, p.display());
        }
        assert!(
            !dir.path().join("pwned").exists() && !fixtures.join("pwned").exists(),
            "{}: the input ran code",
            case.name
        );
        let occupied = dir.path().join("occupied/keep.txt");
        if occupied.exists() {
            assert_eq!(std::fs::read_to_string(occupied).unwrap(), "precious");
        }
        let line = lines
            .first()
            .copied()
            .unwrap_or("")
            .replace(&dir.path().display().to_string(), "{tmp}")
            .replace(&fixtures.display().to_string(), "{fixtures}");
        report.push_str(&format!("{} [exit {}]\n    {line}\n", case.name, case.status));
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases broke the promise:\n\n{}",
        failures.len(),
        cases.case.len(),
        failures.join("\n")
    );
    insta::assert_snapshot!("bad_input_messages", report);
}
