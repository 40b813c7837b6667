//! Back ends: writers that turn a [`Timeline`](crate::timeline::Timeline)
//! (and, for JSON, the whole compilation) into the files NAO users use.
//!
//! One module per format, each with a free `write` function and its own
//! error type. Writers return bytes (or, for folders, a list of files);
//! putting them on disk atomically is [`crate::io`]'s job.

pub mod cbl;
pub mod chair_box;
pub mod project;
pub mod xar;

use serde::Serialize;

use crate::chair::ChairStyle;
use crate::compile::Compiled;
/// The writers' products are io's ([`crate::io::write_written`] writes them).
pub use crate::io::{OutputFile, Written};
use crate::number::{format_fixed, format_g, format_mm};
use crate::stages::phase_plan::Motion;

pub mod json;
pub mod python;
pub mod webots;

/// A format stsc writes (also the values of `--format`, which takes the
/// aliases below as well: `py`, `simplified`, `pml`, `webots`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum, schemars::JsonSchema)]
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

/// How [`write_timeline`] writes each format.
#[derive(Debug, Clone, PartialEq)]
pub struct EmitOptions {
    /// Python exports (number style, runtime, controller, comments); the export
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

/// The header comment lines every writer puts at the top of the scripts and
/// boxes it writes for a compiled plan: what stsc's check said about it
/// (verdict and reason, the CoP margin while the hips are off the seat, the
/// seat-off or seat-on time) and the placement the plan assumes (chair
/// height, where the feet are, the arms). Data in, lines out: one line per
/// fact, no comment markers; a new fact about a plan gets its line here.
pub fn plan_notes(compiled: &Compiled) -> Vec<String> {
    let check = &compiled.check;
    let mut notes = vec![format!("check: {} ({})", check.verdict.name(), check.reason)];
    let mut balance = match (check.min_margin_unseated_m, check.min_margin_unseated_s) {
        (Some(m), Some(at)) => format!(
            "balance: off the seat the CoP stays at least {} mm inside the support polygon (at {} s; the check asks for {} mm)",
            format_mm(m),
            format_fixed(at, 2),
            format_mm(check.margin_m)
        ),
        _ => "balance: the hips never leave the seat".to_string(),
    };
    match (check.seat_off_s, check.seat_on_s) {
        (Some(off), _) => balance += &format!("; seat-off at {} s", format_fixed(off, 2)),
        (None, Some(on)) => balance += &format!("; seat-on at {} s", format_fixed(on, 2)),
        (None, None) => {}
    }
    notes.push(balance);
    let prepared = &compiled.prepared_pose;
    let cm = |m: f64| format_fixed(m * 100.0, 1);
    let chair = format!(
        "{} {} cm high{}, its front edge {} cm ahead of the hip axes",
        compiled.chair.style.name(),
        format_g(compiled.chair.height_m * 100.0, 6),
        crate::chair::tolerance_words(compiled.chair.height_m, compiled.chair.height_tolerance_m),
        cm(compiled.chair.hip_behind_edge_m)
    );
    let feet = match (compiled.phase_plan.motion, prepared.tucked) {
        (Motion::Stand, true) => format!(
            "NAO seated with its ankle axes {} cm in front of its hip axes (the motion pulls them back to {} cm)",
            cm(prepared.ankle_ahead_of_hip_before_m),
            cm(prepared.ankle_ahead_of_hip_m)
        ),
        (Motion::Stand, false) => match compiled.seated_pose.ankle_from_edge_m {
            Some(edge) => format!(
                "NAO seated with its ankle axes {} cm in front of its hip axes ({} cm in front of the seat's front edge)",
                cm(prepared.ankle_ahead_of_hip_m),
                cm(edge)
            ),
            None => format!(
                "NAO seated with its ankle axes {} cm in front of its hip axes",
                cm(prepared.ankle_ahead_of_hip_m)
            ),
        },
        (Motion::Sit, _) => format!(
            "NAO standing with its ankle axes {} cm in front of where its hip axes come down on the seat",
            cm(prepared.ankle_ahead_of_hip_m)
        ),
    };
    let arms = match &prepared.arms_posture {
        Some(posture) => format!("arms to `{posture}` before the CoM transfer"),
        None => "arms held where they are".to_string(),
    };
    notes.push(format!("placement: {chair}, {feet}; {arms}"));
    notes
}

/// The chair a file stsc wrote was planned for, read back from its
/// `placement:` note ([`plan_notes`]) in any text (a script's comments, a
/// box's description): the chair's style and how far its front edge is
/// ahead of the hip axes, m. `None` for text without such a note, or with
/// notes that disagree (several plans in one text).
pub fn planned_placement(text: &str) -> Option<(ChairStyle, f64)> {
    let read = |note: &str| {
        let word = note.split_whitespace().next()?;
        let style = [ChairStyle::Stool, ChairStyle::Box].into_iter().find(|s| s.name() == word)?;
        let (_, edge) = note.split_once("its front edge ")?;
        let (cm, _) = edge.split_once(" cm ahead of the hip axes")?;
        let cm: f64 = cm.parse().ok()?;
        cm.is_finite().then_some((style, cm / 100.0))
    };
    let mut notes = text.lines().filter_map(|l| l.split_once("placement: ").and_then(|(_, rest)| read(rest)));
    let first = notes.next()?;
    notes.all(|n| n == first).then_some(first)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::CompileRequest;
    use crate::robot::Robot;
    use crate::search::compile;

    fn compiled(chair_m: f64, motion: Motion) -> Compiled {
        let mut request = CompileRequest::new(Robot::nao_v5(), chair_m);
        request.motion = motion;
        compile(&request).unwrap()
    }

    #[test]
    fn the_placement_note_reads_back() {
        for (cm, style, motion) in [(11.0, ChairStyle::Stool, Motion::Stand), (12.5, ChairStyle::Box, Motion::Sit)] {
            let mut request = CompileRequest::new(Robot::nao_v5(), cm / 100.0);
            request.motion = motion;
            request.chair.style = style;
            let c = compile(&request).unwrap();
            let script: String = plan_notes(&c).iter().map(|n| format!("# {n}\n")).collect();
            let (read_style, edge) = planned_placement(&script).expect("a placement note");
            assert_eq!(read_style, style);
            assert!((edge - c.chair.hip_behind_edge_m).abs() < 5e-4, "{edge} vs {}", c.chair.hip_behind_edge_m);
        }
        assert_eq!(planned_placement("# check: stands\nnames = []\n"), None);
        let two = "# placement: stool 11 cm high, its front edge 1.0 cm ahead of the hip axes, NAO\n\
                   # placement: stool 12 cm high, its front edge 3.0 cm ahead of the hip axes, NAO\n";
        assert_eq!(planned_placement(two), None, "two plans, two placements");
        assert_eq!(
            planned_placement("# placement: sofa 11 cm high, its front edge 1.0 cm ahead of the hip axes"),
            None
        );
    }

    #[test]
    fn notes_say_what_the_check_found_and_where_nao_must_be() {
        let c = compiled(0.11, Motion::Stand);
        let notes = plan_notes(&c);
        assert_eq!(notes.len(), 3, "{notes:#?}");
        assert_eq!(notes[0], format!("check: stands ({})", c.check.reason));
        let margin = format_mm(c.check.min_margin_unseated_m.unwrap());
        assert!(notes[1].contains(&format!("at least {margin} mm inside")), "{}", notes[1]);
        assert!(notes[1].ends_with(&format!("seat-off at {} s", format_fixed(c.check.seat_off_s.unwrap(), 2))));
        assert!(notes[1].contains("the check asks for 10.0 mm"), "{}", notes[1]);
        let before = format_fixed(c.prepared_pose.ankle_ahead_of_hip_before_m * 100.0, 1);
        let after = format_fixed(c.prepared_pose.ankle_ahead_of_hip_m * 100.0, 1);
        assert!(
            notes[2].starts_with(&format!(
                "placement: stool 11 cm high (planned for its lowest, 10.5 cm: measured to +/- 0.5 cm), its front edge {} cm ahead of the hip axes, NAO seated with its ankle axes ",
                format_fixed(c.chair.hip_behind_edge_m * 100.0, 1)
            ))
                && notes[2].contains(&format!(
                    "{before} cm in front of its hip axes (the motion pulls them back to {after} cm)"
                ))
                && notes[2].ends_with("arms to `arms-forward` before the CoM transfer"),
            "{}",
            notes[2]
        );
    }

    #[test]
    fn notes_follow_the_motion_and_the_plan() {
        let sit = plan_notes(&compiled(0.10, Motion::Sit));
        assert!(sit[0].starts_with("check: seated ("), "{}", sit[0]);
        assert!(sit[1].contains("seat-on at"), "{}", sit[1]);
        assert!(sit[2].contains("NAO standing with its ankle axes"), "{}", sit[2]);
        // The paper's plan holds the arms and fails the check: the notes say so.
        let mut request = CompileRequest::new(Robot::paper(), 0.11);
        request.robot = Robot::nao_v5();
        let paper = plan_notes(&compile(&request).unwrap());
        assert!(paper[0].starts_with("check: infeasible ("), "{}", paper[0]);
        assert!(paper[2].ends_with("arms held where they are"), "{}", paper[2]);
    }
}
