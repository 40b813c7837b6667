//! Back ends: writers that turn a [`Timeline`](crate::timeline::Timeline)
//! (and, for JSON, the whole compilation) into the files NAO users use.
//!
//! One module per format, each with a free `write` function and its own
//! error type. Writers return bytes (or, for folders, a list of files);
//! putting them on disk atomically is [`crate::io`]'s job.

pub mod cbl;
pub mod project;
pub mod xar;

use serde::Serialize;

pub mod json;
pub mod python;
pub mod webots;

/// A format stsc writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutputFormat {
    /// Choregraphe's "bezier export in Python", with a runtime footer.
    Python,
    /// Choregraphe's "simplified export in Python".
    PySimplified,
    /// The plan and report as JSON (compile only).
    Json,
    /// A Choregraphe `behavior.xar`.
    Xar,
    /// A Choregraphe project folder (`.pml`, `manifest.xml`, `behavior_1/`).
    Project,
    /// A Choregraphe box library archive.
    Cbl,
    /// A Webots `.motion` file.
    WebotsMotion,
}

/// One file of a multi-file output, relative to the output folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    pub path: String,
    pub bytes: Vec<u8>,
}
