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
pub mod project;
pub mod python;
pub mod webots;
pub mod xap;
pub mod xar;
pub(crate) mod xml;

use std::path::Path;

use serde::Serialize;

use crate::error::Error;
use crate::timeline::Timeline;

/// A format stsc reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Item {
    pub name: Option<String>,
    pub timeline: Timeline,
}

/// What a reader found.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
pub fn read_file(path: &Path) -> Result<ReadMotion, Error> {
    Err(Error::Read { path: path.display().to_string(), reason: "reading motion files is not implemented yet".into() })
}
