//! The "Stand up from chair" and "Sit down on chair" Choregraphe boxes:
//! one box holding the plans stsc compiled for every chair height of a
//! range (`stsc compile --chair 9..14 --step 0.5 -o StandUp.cbl`).
//!
//! The box is laid out like the 2.x boxes with parameters of the corpus
//! (the 2.8 project's "Stand Up" and "Goto Posture" boxes, the "Wait" box
//! of the 2.0 archives): `bitmap`, a Python `script` (see
//! [`super::python::box_script`]), the three standard inputs, the outputs
//! `success` (a bang) and `failure` (a string: why nothing moved or the
//! motion stopped), four `Parameter`s and a `Resource name="All motors"
//! type="Lock"`; no `Timeline` (the motion is played from the script).
//!
//! Parameters (ids 6 to 9): [`HEIGHT_PARAMETER`] (a double, min and max the
//! range's ends, default the plan nearest its middle), [`PREFLIGHT_PARAMETER`]
//! (`check`, `approach` or `off`), [`TOLERANCE_PARAMETER`] and
//! [`APPROACH_PARAMETER`] (doubles), with the command line's preflight
//! options as defaults.
//!
//! [`write_xar`] puts the box in a behaviour's root diagram, wired
//! `onStart` → box → `onStopped` (both outputs); [`write_box_xar`] writes
//! the `box.xar` of a box library ([`super::cbl::write_library`]).

use super::python::{self, BoxPlan, BoxScript, Preflight};
use super::xar::{self, XarError, XarOptions, Xml};
use crate::error::Error;
use crate::number::{NumberStyle, format_g};
use crate::stages::phase_plan::Motion;
use crate::timeline::Timeline;

/// The chair height parameter, centimetres.
pub const HEIGHT_PARAMETER: &str = "Chair height (cm)";
/// The preflight mode parameter: `check`, `approach` or `off`.
pub const PREFLIGHT_PARAMETER: &str = "Preflight";
/// The preflight tolerance parameter, degrees.
pub const TOLERANCE_PARAMETER: &str = "Preflight tolerance (deg)";
/// The least duration of an approach to the start pose, seconds.
pub const APPROACH_PARAMETER: &str = "Approach time (s)";
/// Range of the tolerance parameter, degrees.
pub const TOLERANCE_RANGE_DEG: (f64, f64) = (0.1, 45.0);
/// Range of the approach time parameter, seconds.
pub const APPROACH_RANGE_S: (f64, f64) = (0.0, 60.0);
/// The approach time parameter's value when the command line gave none, s.
pub const DEFAULT_APPROACH_S: f64 = 2.0;

/// What the box does before moving, by default (the `Preflight` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PreflightMode {
    /// Refuse to move a robot out of the start pose.
    Check,
    /// Move it to the start pose slowly first.
    Approach,
    /// Start from whatever pose it is in.
    Off,
}

impl PreflightMode {
    /// The parameter's value.
    pub fn name(self) -> &'static str {
        match self {
            PreflightMode::Check => "check",
            PreflightMode::Approach => "approach",
            PreflightMode::Off => "off",
        }
    }
}

/// One chair's compiled plan.
#[derive(Debug, Clone)]
pub struct ChairPlan {
    /// Seat height, m.
    pub chair_height_m: f64,
    pub timeline: Timeline,
    /// [`super::plan_notes`] of the plan.
    pub notes: Vec<String>,
    /// The check's verdict and reason when the plan failed it.
    pub check_failed: Option<String>,
    /// The plan's runtime controller (`None`: played open loop).
    pub controller: Option<crate::controller::Controller>,
}

/// A box holding the plans for a range of chairs.
#[derive(Debug, Clone)]
pub struct ChairBox {
    pub motion: Motion,
    /// The box's name in Choregraphe ([`ChairBox::default_name`]).
    pub name: String,
    /// The plans, in increasing chair height.
    pub plans: Vec<ChairPlan>,
    /// Safe approach speeds, the refusal's hint, and the defaults of the
    /// tolerance and approach parameters.
    pub preflight: Preflight,
    /// The `Preflight` parameter's default.
    pub mode: PreflightMode,
    /// How the plans' numbers are printed.
    pub numbers: NumberStyle,
    /// Provenance lines at the top of the script.
    pub comments: Vec<String>,
}

impl ChairBox {
    /// `Stand up from chair` or `Sit down on chair`.
    pub fn default_name(motion: Motion) -> &'static str {
        match motion {
            Motion::Stand => "Stand up from chair",
            Motion::Sit => "Sit down on chair",
        }
    }

    /// The chair height parameter's default, cm: the plan nearest the middle
    /// of the range (the lower one on a tie).
    pub fn default_height_cm(&self) -> f64 {
        let (low, high) = self.range_cm();
        let middle = 0.5 * (low + high);
        self.heights_cm().fold(f64::NAN, |best, h| {
            if best.is_nan() || (h - middle).abs() < (best - middle).abs() { h } else { best }
        })
    }

    fn heights_cm(&self) -> impl Iterator<Item = f64> + '_ {
        self.plans.iter().map(|p| p.chair_height_m * 100.0)
    }

    fn range_cm(&self) -> (f64, f64) {
        let first = self.plans.first().map_or(f64::NAN, |p| p.chair_height_m * 100.0);
        let last = self.plans.last().map_or(f64::NAN, |p| p.chair_height_m * 100.0);
        (first, last)
    }

    /// The heights, cm, as the tooltip and script list them: `11 heights
    /// from 9 to 14 cm`.
    fn range_text(&self) -> String {
        let (low, high) = self.range_cm();
        match self.plans.len() {
            1 => format!("one height, {} cm", format_g(low, 6)),
            n => format!("{n} heights from {} to {} cm", format_g(low, 6), format_g(high, 6)),
        }
    }

    /// `9 cm (infeasible), 9.5 cm (infeasible)` for the plans that failed
    /// their check, or `None`.
    pub fn failed_heights(&self) -> Option<String> {
        let failed: Vec<String> = self
            .plans
            .iter()
            .filter_map(|p| {
                let verdict = p.check_failed.as_deref()?;
                let verdict = verdict.split(':').next().unwrap_or(verdict);
                Some(format!("{} cm ({verdict})", format_g(p.chair_height_m * 100.0, 6)))
            })
            .collect();
        (!failed.is_empty()).then(|| failed.join(", "))
    }

    fn tooltip(&self) -> String {
        let (what, start) = match self.motion {
            Motion::Stand => ("Stands NAO up from a chair", "sits in the plan's start pose"),
            Motion::Sit => ("Sits NAO down on a chair", "stands in the plan's start pose"),
        };
        let mut text = format!(
            "{what}: plays the plan stsc compiled for the height nearest the `{HEIGHT_PARAMETER}` parameter \
             (plans for {}).\n\nBefore moving it turns off breathing, the idle posture and Autonomous Life's \
             background movement and basic awareness (and turns them back on afterwards), and checks that NAO \
             {start} (`{PREFLIGHT_PARAMETER}`).\n\nsuccess: the motion ran.\nfailure: a message saying why NAO \
             did not move or stopped.",
            self.range_text()
        );
        if let Some(failed) = self.failed_heights() {
            text += &format!("\n\nHeights whose plan failed stsc's check, which the box refuses: {failed}.");
        }
        text
    }

    /// The box's Python script.
    pub fn script(&self) -> Result<String, Error> {
        let mut comments = vec![format!("{}: a Choregraphe box written by stsc (Python 2.7 and 3).", self.name)];
        comments.push(format!("Plans for {}; the box plays the nearest.", self.range_text()));
        if let Some(failed) = self.failed_heights() {
            comments.push(format!("Heights whose plan failed stsc's check, which the box refuses: {failed}."));
        }
        comments.extend(self.comments.iter().cloned());
        let plans: Vec<BoxPlan<'_>> = self
            .plans
            .iter()
            .map(|p| BoxPlan {
                chair_height_cm: p.chair_height_m * 100.0,
                timeline: &p.timeline,
                notes: &p.notes,
                check_failed: p.check_failed.as_deref(),
                controller: p.controller.as_ref(),
            })
            .collect();
        let script =
            BoxScript { comments: &comments, plans: &plans, numbers: self.numbers, preflight: &self.preflight };
        Ok(python::box_script(&script)?)
    }

    /// The box element, id `id`, named `name`, at (x, y).
    fn write(&self, x: &mut Xml, name: &str, id: &str, at: (i32, i32)) -> Result<(), Error> {
        xar::check_text("box name", &self.name, false)?;
        if self.plans.is_empty() {
            return Err(XarError::BadText { what: "box", text: self.name.clone(), reason: "it holds no plan" }.into());
        }
        let script = self.script()?;
        // The CDATA closes right after the code, as in the corpus's boxes.
        let script = script.trim_end();
        let (bx, by) = (at.0.to_string(), at.1.to_string());
        x.start(
            "Box",
            &[("name", name), ("id", id), ("localization", "8"), ("tooltip", &self.tooltip()), ("x", &bx), ("y", &by)],
        )?;
        let bitmap = match self.motion {
            Motion::Stand => "media/images/box/movement/stand.png",
            Motion::Sit => "media/images/box/movement/sit_ground.png",
        };
        x.text_element("bitmap", bitmap)?;
        x.script(script)?;
        x.standard_inputs()?;
        x.output("success", "1", "Sent when the motion has run to its end.", "4")?;
        x.output(
            "failure",
            "3",
            "Sent with a message when NAO did not move (a chair outside the plans, a pose out of tolerance) or \
             the motion stopped or failed.",
            "5",
        )?;
        let (low, high) = self.range_cm();
        let g = |v: f64| format_g(v, 6);
        let height = g(self.default_height_cm());
        x.empty(
            "Parameter",
            &[
                ("name", HEIGHT_PARAMETER),
                ("inherits_from_parent", "0"),
                ("content_type", "2"),
                ("value", &height),
                ("default_value", &height),
                ("min", &g(low)),
                ("max", &g(high)),
                (
                    "tooltip",
                    &format!(
                        "Seat height above the floor, centimetres. The box plays the plan for the nearest height it \
                         holds ({}); outside that range it goes to failure without moving.",
                        self.range_text()
                    ),
                ),
                ("id", "6"),
            ],
        )?;
        let mode = self.mode.name();
        x.start(
            "Parameter",
            &[
                ("name", PREFLIGHT_PARAMETER),
                ("inherits_from_parent", "0"),
                ("content_type", "3"),
                ("value", mode),
                ("default_value", mode),
                ("custom_choice", "0"),
                (
                    "tooltip",
                    &format!(
                        "check: go to failure without moving when a joint is farther than `{TOLERANCE_PARAMETER}` \
                         from the plan's first key (hands excepted).\napproach: move there slowly first.\noff: \
                         start from whatever pose NAO is in."
                    ),
                ),
                ("id", "7"),
            ],
        )?;
        for choice in [PreflightMode::Check, PreflightMode::Approach, PreflightMode::Off] {
            x.empty("Choice", &[("value", choice.name())])?;
        }
        x.end("Parameter")?;
        let tolerance = g(self.preflight.tolerance_rad.to_degrees());
        x.empty(
            "Parameter",
            &[
                ("name", TOLERANCE_PARAMETER),
                ("inherits_from_parent", "0"),
                ("content_type", "2"),
                ("value", &tolerance),
                ("default_value", &tolerance),
                ("min", &g(TOLERANCE_RANGE_DEG.0)),
                ("max", &g(TOLERANCE_RANGE_DEG.1)),
                ("tooltip", "Largest difference between a joint's measured angle and the plan's first key, degrees."),
                ("id", "8"),
            ],
        )?;
        let approach = g(self.preflight.approach_s.unwrap_or(DEFAULT_APPROACH_S));
        x.empty(
            "Parameter",
            &[
                ("name", APPROACH_PARAMETER),
                ("inherits_from_parent", "0"),
                ("content_type", "2"),
                ("value", &approach),
                ("default_value", &approach),
                ("min", &g(APPROACH_RANGE_S.0)),
                ("max", &g(APPROACH_RANGE_S.1)),
                (
                    "tooltip",
                    &format!(
                        "With `{PREFLIGHT_PARAMETER}` = approach: the least time of the move to the start pose, \
                         seconds; no joint moves faster than {} % of its maximum speed.",
                        g(python::APPROACH_SPEED_FRACTION * 100.0)
                    ),
                ),
                ("id", "9"),
            ],
        )?;
        x.empty("Resource", &[("name", "All motors"), ("type", "Lock"), ("timeout", "0")])?;
        x.end("Box")?;
        Ok(())
    }
}

/// A `behavior.xar` whose root diagram holds `chair_box`, wired parent
/// `onStart` → box `onStart`, and both `success` and `failure` → parent
/// `onStopped`.
pub fn write_xar(chair_box: &ChairBox, options: &XarOptions) -> Result<String, Error> {
    xar::behavior(options, |x| {
        chair_box.write(x, &chair_box.name, "1", (options.x, options.y))?;
        x.link("1", "2", "0", "2")?;
        x.link("0", "4", "1", "4")?;
        Ok(x.link("0", "4", "1", "5")?)
    })
}

/// The `box.xar` of a box library: a `<ChoregrapheBox xar_version="3">`
/// root holding the box as `Box name="root"` (the library shows the box
/// under its folder's name, [`ChairBox::name`]).
pub fn write_box_xar(chair_box: &ChairBox, options: &XarOptions) -> Result<String, Error> {
    let mut x = Xml::new(4);
    x.declaration()?;
    x.start("ChoregrapheBox", &[("xar_version", "3")])?;
    chair_box.write(&mut x, "root", "1", (options.x, options.y))?;
    x.end("ChoregrapheBox")?;
    Ok(x.finish()?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Robot;

    fn chair_box(heights_cm: &[f64], failed: &[f64]) -> ChairBox {
        let timeline = Timeline { fps: 25, start_frame: 1, curves: Vec::new() };
        ChairBox {
            motion: Motion::Stand,
            name: ChairBox::default_name(Motion::Stand).into(),
            plans: heights_cm
                .iter()
                .map(|&h| ChairPlan {
                    chair_height_m: h / 100.0,
                    timeline: timeline.clone(),
                    notes: Vec::new(),
                    check_failed: failed.contains(&h).then(|| "infeasible: the knee limit".to_string()),
                    controller: None,
                })
                .collect(),
            preflight: Preflight::for_robot(&Robot::nao_v5(), 0.1, None),
            mode: PreflightMode::Check,
            numbers: NumberStyle::G6,
            comments: Vec::new(),
        }
    }

    #[test]
    fn the_default_height_is_the_plan_nearest_the_middle_the_lower_on_a_tie() {
        assert_eq!(chair_box(&[9.0, 9.5, 10.0, 10.5, 11.0], &[]).default_height_cm(), 10.0);
        assert_eq!(chair_box(&[9.0, 9.5, 10.0, 10.5], &[]).default_height_cm(), 9.5);
        assert_eq!(chair_box(&[9.0, 10.0, 12.0], &[]).default_height_cm(), 10.0);
        assert_eq!(chair_box(&[11.0], &[]).default_height_cm(), 11.0);
    }

    #[test]
    fn failed_plans_are_listed_with_their_verdict() {
        assert_eq!(chair_box(&[8.0, 8.5, 9.0], &[]).failed_heights(), None);
        let b = chair_box(&[8.0, 8.5, 9.0], &[8.0, 8.5]);
        assert_eq!(b.failed_heights().as_deref(), Some("8 cm (infeasible), 8.5 cm (infeasible)"));
        assert!(b.tooltip().ends_with(
            "Heights whose plan failed stsc's check, which the box refuses: 8 cm (infeasible), 8.5 cm (infeasible)."
        ));
        assert_eq!(b.range_text(), "3 heights from 8 to 9 cm");
        assert_eq!(chair_box(&[11.0], &[]).range_text(), "one height, 11 cm");
    }

    #[test]
    fn a_box_without_plans_is_refused() {
        let err = write_box_xar(&chair_box(&[], &[]), &XarOptions::default()).unwrap_err().to_string();
        assert!(err.contains("it holds no plan"), "{err}");
    }
}
