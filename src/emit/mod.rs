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

/// A format stsc writes (also the values of `--format`, which takes the
/// aliases below as well: `py`, `simplified`, `pml`, `webots`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum OutputFormat {
    /// Choregraphe bezier export in Python, with a runtime footer.
    #[value(alias = "py")]
    Python,
    /// Choregraphe simplified export in Python (values only).
    #[value(aliases = ["simplified", "python-simplified"])]
    PySimplified,
    /// The plan, every stage's values, the keyframes and the check (compile only).
    Json,
    /// A Choregraphe behavior.xar with one Timeline box.
    Xar,
    /// A Choregraphe project folder: `<name>.pml`, `manifest.xml`, `behavior_1/`.
    #[value(alias = "pml")]
    Project,
    /// A Choregraphe box library archive.
    Cbl,
    /// A Webots `.motion` file.
    #[value(name = "motion", aliases = ["webots", "webots-motion"])]
    WebotsMotion,
}

impl OutputFormat {
    /// The format a file name's extension asks for (`.py`, `.json`, `.xar`,
    /// `.cbl`, `.motion`; a name ending in `/` or `.pml` is a project
    /// folder).
    pub fn from_path(path: &std::path::Path) -> Option<OutputFormat> {
        let text = path.to_string_lossy();
        if text.ends_with('/') || text.ends_with(std::path::MAIN_SEPARATOR) {
            return Some(OutputFormat::Project);
        }
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("py") => Some(OutputFormat::Python),
            Some("json") => Some(OutputFormat::Json),
            Some("xar") => Some(OutputFormat::Xar),
            Some("pml") => Some(OutputFormat::Project),
            Some("cbl") => Some(OutputFormat::Cbl),
            Some("motion") => Some(OutputFormat::WebotsMotion),
            _ => None,
        }
    }

    /// The name `--format` uses.
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::Python => "python",
            OutputFormat::PySimplified => "py-simplified",
            OutputFormat::Json => "json",
            OutputFormat::Xar => "xar",
            OutputFormat::Project => "project",
            OutputFormat::Cbl => "cbl",
            OutputFormat::WebotsMotion => "motion",
        }
    }
}

/// What a writer produced: one file's bytes, or a folder's files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Written {
    File(Vec<u8>),
    Folder(Vec<OutputFile>),
}

/// How [`write_timeline`] writes each format.
#[derive(Debug, Clone, PartialEq)]
pub struct EmitOptions {
    /// Python exports (number style, runtime, monitor, comments); the export
    /// kind follows the format.
    pub python: python::PythonOptions,
    /// The Timeline box of `.xar`, project and `.cbl` outputs.
    pub xar: xar::XarOptions,
    /// Project or box library name.
    pub name: String,
    /// Sampling period of Webots motions, s.
    pub webots_step_s: f64,
}

/// Writes `timeline` in `format` (every format but JSON, which reports a
/// whole compile).
pub fn write_timeline(
    timeline: &crate::timeline::Timeline,
    format: OutputFormat,
    options: &EmitOptions,
) -> Result<Written, crate::error::Error> {
    Ok(match format {
        OutputFormat::Python | OutputFormat::PySimplified => {
            let mut o = options.python.clone();
            o.export = if format == OutputFormat::Python {
                python::PythonExport::Bezier
            } else {
                python::PythonExport::Simplified
            };
            Written::File(python::write(timeline, &o)?.into_bytes())
        }
        OutputFormat::Xar => Written::File(xar::write(timeline, &options.xar)?.into_bytes()),
        OutputFormat::Project => Written::Folder(project::write(timeline, &options.name, &options.xar)?),
        OutputFormat::Cbl => Written::File(cbl::write(timeline, &options.name, &options.xar)?),
        OutputFormat::WebotsMotion => Written::File(webots::write(timeline, options.webots_step_s)?.into_bytes()),
        OutputFormat::Json => {
            return Err(crate::error::Error::Usage(
                "JSON reports a compile; `stsc compile --format json` writes it".into(),
            ));
        }
    })
}

/// One file of a multi-file output, relative to the output folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    pub path: String,
    pub bytes: Vec<u8>,
}
