//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The third-party corpus (`../shared/corpus`, or `$STSC_CORPUS`), if present.
///
/// Absent on a user's machine: the calling test prints that it was skipped
/// and returns. With `STSC_REQUIRE_CORPUS=1` (as `.ci/run` sets) a missing
/// corpus fails the test instead.
pub fn corpus(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("STSC_CORPUS").map(PathBuf::from).unwrap_or_else(|| root().join("../shared/corpus"));
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var_os("STSC_REQUIRE_CORPUS").is_some_and(|v| v == "1") {
        panic!("{test}: the corpus is required (STSC_REQUIRE_CORPUS=1) but {} does not exist", dir.display());
    }
    eprintln!("{test}: skipped, the corpus {} is not on this machine", dir.display());
    None
}
