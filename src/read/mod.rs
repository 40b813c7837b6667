//! Front ends: readers that turn motion files into [`Timeline`]s.
//!
//! One module per format. No reader ever executes its input (a Python
//! export is parsed with a literal-list grammar), every reader bounds what it
//! allocates, and every error names the file, the line and the column.
//!
//! [`read_file`] sniffs the format from the extension and the content and
//! dispatches; each format module also has a free `read` function over text
//! or bytes for tests and for callers that know the format.

pub mod archive;
pub mod controller;
pub mod project;
pub mod python;
pub mod summary;
pub mod webots;
pub mod xap;
pub mod xar;
pub(crate) mod xml;

use std::path::Path;

use serde::Serialize;

use crate::error::Error;
use crate::timeline::Timeline;

/// A format stsc reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum InputFormat {
    /// Choregraphe "bezier export in Python" (`names/times/keys`).
    PythonBezier,
    /// Choregraphe "simplified export in Python".
    PythonSimplified,
    /// A Choregraphe behaviour file, `behavior.xar` or `box.xar`.
    Xar,
    /// A Choregraphe project folder or its `.pml`.
    Project,
    /// A Choregraphe `.crg` project archive.
    Crg,
    /// A Choregraphe `.cbl` box library.
    Cbl,
    /// A Webots `.motion` file.
    WebotsMotion,
    /// A Choregraphe pose library, `.xap`.
    Xap,
}

/// One timeline found in a file, with the name the file gives it (a box
/// name, a pose name) if any.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Item {
    pub name: Option<String>,
    pub timeline: Timeline,
    /// When the timeline is one of the plans of a box stsc wrote (one plan
    /// per chair height, the box plays the nearest): which box and height.
    pub plan: Option<BoxPlan>,
    /// The notes stsc wrote with the timeline (its `check:`, `balance:` and
    /// `placement:` lines, without comment markers), in file order; empty
    /// for a file stsc did not write.
    pub notes: Vec<String>,
}

/// A plan of a box stsc wrote (`PLANS.append((cm, names, times, keys,
/// ...))` in its script).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct BoxPlan {
    /// The box, named as the file's timelines are (empty when the script
    /// was read on its own); the item is named `<box> <height> cm`.
    pub group: String,
    /// The chair height the plan is for, m.
    pub chair_height_m: f64,
}

impl Item {
    /// A timeline with a name and nothing else known about it.
    pub fn new(name: Option<String>, timeline: Timeline) -> Item {
        Item { name, timeline, plan: None, notes: Vec::new() }
    }
}

/// What a reader found.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ReadMotion {
    pub format: InputFormat,
    /// The format's generation or style, e.g. `2.x %g`, `gen C` (formats.md).
    pub generation: Option<String>,
    /// Every timeline in the file, in file order (most files hold one).
    pub items: Vec<Item>,
    /// Things worth telling the user that do not stop the read.
    pub warnings: Vec<String>,
}

/// Reads any supported motion file (or project folder).
///
/// A folder is a Choregraphe project (with a `.pml`) or a 1.14-era behaviour
/// folder. A file's format follows its extension (`.py`, `.xar`, `.pml`,
/// `.crg`, `.cbl`, `.motion`, `.xap`); any other extension is sniffed from
/// the first bytes: an `ar` archive, Choregraphe XML (behaviour or pose
/// library), a Webots header, or a Python export.
pub fn read_file(path: &Path) -> Result<ReadMotion, Error> {
    if path.is_dir() {
        return project::read_path(path);
    }
    let origin = path.display().to_string();
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("pml") => return project::read_path(path),
        Some("xar") => return xar::read_path(path),
        Some("xap") => return xap::read_path(path),
        Some("crg") => return archive::read_crg_path(path),
        Some("cbl") => return archive::read_cbl_path(path),
        _ => {}
    }
    let bytes = crate::io::read_bytes(path, crate::io::MAX_MOTION_BYTES)?;
    if bytes.starts_with(b"!<arch>\n") {
        return archive::read_archive(&bytes, &origin);
    }
    let text = String::from_utf8(bytes).map_err(|e| Error::Read {
        path: origin.clone(),
        reason: format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
    })?;
    match ext.as_deref() {
        Some("py") => return python::read(&text, &origin),
        Some("motion") => return webots::read(&text, &origin),
        _ => {}
    }
    let head: String = text.trim_start_matches('\u{feff}').trim_start().chars().take(4096).collect();
    if head.starts_with("#WEBOTS_MOTION") {
        webots::read(&text, &origin)
    } else if head.starts_with('<') && head.contains("ChoregraphePositionLibrary") {
        xap::read(&text, &origin)
    } else if head.starts_with('<') {
        xar::read(&text, &origin)
    } else if head.contains("names") && (head.contains(".append(") || head.contains("Choregraphe")) {
        python::read(&text, &origin)
    } else {
        Err(Error::Read {
            path: origin,
            reason: "not a motion file stsc knows: expected a Choregraphe export (.py), behaviour (.xar), project \
                     (.pml or folder), archive (.crg, .cbl), pose library (.xap) or Webots motion (.motion)"
                .into(),
        })
    }
}

impl InputFormat {
    /// A short human name for the format.
    pub fn describe(self) -> &'static str {
        match self {
            InputFormat::PythonBezier => "Choregraphe bezier export in Python",
            InputFormat::PythonSimplified => "Choregraphe simplified export in Python",
            InputFormat::Xar => "Choregraphe behaviour (.xar)",
            InputFormat::Project => "Choregraphe project",
            InputFormat::Crg => "Choregraphe project archive (.crg)",
            InputFormat::Cbl => "Choregraphe box library (.cbl)",
            InputFormat::WebotsMotion => "Webots motion",
            InputFormat::Xap => "Choregraphe pose library (.xap)",
        }
    }
}
