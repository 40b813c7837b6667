//! Finds what the optional tests need, so that `cargo test` reports a test
//! whose data or tool is missing as *ignored* (with the reason) instead of
//! passing it: each probe sets a `cfg` that the tests in `tests/suite/`
//! read with `#[cfg_attr(not(CFG), ignore = "...")]`.
//!
//! | cfg | present when | required by |
//! |---|---|---|
//! | `stsc_corpus` | the third-party corpus, `$STSC_CORPUS` or `../shared/corpus` | `STSC_REQUIRE_CORPUS=1` |
//! | `stsc_reference` | `../shared/reference/nao-v5.urdf` | `STSC_REQUIRE_CORPUS=1` |
//! | `stsc_parso07` | `python3` imports parso 0.7 (the last with Python 2.7's grammar) | `STSC_REQUIRE_PY2_CHECK=1` |
//! | `stsc_qi` | `python3` imports PyPI's `qi` 3.x | `STSC_REQUIRE_QI=1` |
//! | `stsc_python2` | a Python 2.7: `$STSC_PYTHON2`, `python2.7` or `python2` | `STSC_REQUIRE_PYTHON2=1` |
//! | `stsc_chromium` | `chromium`, `chromium-browser` or `google-chrome` on the path | `STSC_REQUIRE_CHROMIUM=1` |
//! | `stsc_script` | util-linux's `script` on the path | `STSC_REQUIRE_SCRIPT=1` |
//!
//! `cargo test -- --include-ignored` runs them all; one whose data or tool
//! is still missing then fails. A `STSC_REQUIRE_*` variable set to 1 (as
//! `.ci/run` sets them all) makes a missing one fail the build at once,
//! naming it.
//!
//! The probes run again when this file or the variables above change, or
//! when the corpus changes; a corpus or tool added later is seen after
//! `touch build.rs` (until then `--include-ignored` runs the tests anyway).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Each probe's cfg and the variable that requires it.
const PROBES: [(&str, &str); 7] = [
    ("stsc_corpus", "STSC_REQUIRE_CORPUS"),
    ("stsc_reference", "STSC_REQUIRE_CORPUS"),
    ("stsc_parso07", "STSC_REQUIRE_PY2_CHECK"),
    ("stsc_qi", "STSC_REQUIRE_QI"),
    ("stsc_python2", "STSC_REQUIRE_PYTHON2"),
    ("stsc_chromium", "STSC_REQUIRE_CHROMIUM"),
    ("stsc_script", "STSC_REQUIRE_SCRIPT"),
];

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=STSC_CORPUS");
    println!("cargo::rerun-if-env-changed=STSC_PYTHON2");
    for (cfg, var) in PROBES {
        println!("cargo::rustc-check-cfg=cfg({cfg})");
        println!("cargo::rerun-if-env-changed={var}");
    }
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let corpus = std::env::var_os("STSC_CORPUS").map(PathBuf::from).unwrap_or_else(|| root.join("../shared/corpus"));
    let reference = root.join("../shared/reference/nao-v5.urdf");
    // A missing path given to rerun-if-changed would rerun this script, and
    // rebuild the crate, on every build: watch only what exists.
    for path in [&corpus, &reference] {
        if path.exists() {
            println!("cargo::rerun-if-changed={}", path.display());
        }
    }
    let found = [
        ("stsc_corpus", corpus.is_dir(), format!("the corpus {}", corpus.display())),
        ("stsc_reference", reference.is_file(), format!("the reference file {}", reference.display())),
        (
            "stsc_parso07",
            python3("import parso, sys; sys.exit(0 if parso.__version__.startswith('0.7') else 1)"),
            "parso 0.7 for python3 (python3 -m pip install parso==0.7.1)".into(),
        ),
        (
            "stsc_qi",
            python3("import qi, sys; sys.exit(0 if qi.__version__.startswith('3.') else 1)"),
            "PyPI's qi 3.x for python3 (python3 -m pip install qi==3.1.5)".into(),
        ),
        ("stsc_python2", python2(), "a Python 2.7 (STSC_PYTHON2, python2.7 or python2)".into()),
        (
            "stsc_chromium",
            ["chromium", "chromium-browser", "google-chrome"].iter().any(|c| on_path(c)),
            "chromium".into(),
        ),
        ("stsc_script", on_path("script"), "util-linux's `script`".into()),
    ];
    let mut missing = Vec::new();
    for ((cfg, ok, what), (_, var)) in found.iter().zip(PROBES) {
        if *ok {
            println!("cargo::rustc-cfg={cfg}");
        } else if std::env::var_os(var).is_some_and(|v| v == "1") {
            missing.push(format!("{what} ({var}=1)"));
        }
    }
    if !missing.is_empty() {
        panic!("required for the tests but missing: {}", missing.join("; "));
    }
}

/// Whether `python3 -c code` exits 0 (with the caller's `PYTHONPATH` left
/// out, so that the tests' stand-in modules do not answer).
fn python3(code: &str) -> bool {
    succeeds(Command::new("python3").args(["-c", code]).env_remove("PYTHONPATH"))
}

/// Whether a Python 2.7 runs here.
fn python2() -> bool {
    let mut candidates: Vec<String> = std::env::var("STSC_PYTHON2").ok().into_iter().collect();
    candidates.extend(["python2.7".to_string(), "python2".to_string()]);
    candidates.iter().any(|p| {
        succeeds(Command::new(p).args(["-c", "import sys; sys.exit(0 if sys.version_info[:2] == (2, 7) else 1)"]))
    })
}

fn succeeds(command: &mut Command) -> bool {
    command.stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::null()).status().is_ok_and(|s| s.success())
}

/// Whether an executable `name` is on `PATH`.
fn on_path(name: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| is_executable(&dir.join(name))))
}

fn is_executable(path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        path.metadata().is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        path.is_file()
    }
}
