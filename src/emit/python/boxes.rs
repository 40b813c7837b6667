//! Choregraphe box scripts that play the plan for the nearest of several
//! chairs ([`box_script`]).

use minijinja::context;
use minijinja::value::Serde;
use serde::Serialize;

use super::checks::{Block, comment_lines, format_block, validate};
use super::{Preflight, PythonError, PythonExport, controller_json, environment, python_string, render_safety};
use crate::number::{NumberStyle, format_g};
use crate::timeline::Timeline;

/// One chair's plan in a Choregraphe box script ([`box_script`]).
#[derive(Debug, Clone)]
pub struct BoxPlan<'a> {
    /// Seat height the plan was compiled for, cm.
    pub chair_height_cm: f64,
    pub timeline: &'a Timeline,
    /// What stsc said about the plan ([`crate::emit::plan_notes`]), one line each.
    pub notes: &'a [String],
    /// Why the plan failed its check, if it did: the box never plays it
    /// (its timeline may then be empty: the plan left out).
    pub check_failed: Option<&'a str>,
    /// The plan's runtime controller (`None`: the box plays it open loop).
    pub controller: Option<&'a crate::controller::Controller>,
}

/// The script of a Choregraphe box that plays the plan for the nearest
/// chair ([`crate::emit::chair_box`] writes the box around it).
#[derive(Debug, Clone)]
pub struct BoxScript<'a> {
    /// Comment lines at the top of the script (no `#`).
    pub comments: &'a [String],
    /// The plans, in increasing chair height.
    pub plans: &'a [BoxPlan<'a>],
    /// How the plans' numbers are printed.
    pub numbers: NumberStyle,
    /// Safe speeds and the refusal's hint (the tolerance and the approach
    /// time are box parameters).
    pub preflight: &'a Preflight,
}

/// Writes a box script (Python 2.7 and 3, NAOqi 2.x's box conventions:
/// `class MyClass(GeneratedClass)`, `onLoad`, `onUnload`,
/// `onInput_onStart`, `onInput_onStop`, parameters read with
/// `getParameter`, outputs `success()` and `failure(message)`). On start it
/// reads the chair height parameter and picks the plan for the nearest
/// chair (the lower one on a tie); a height outside the plans' range goes
/// to `failure` with a message and nothing moves. Otherwise it quiets the
/// robot and runs the preflight (the `Preflight` parameter: `check`
/// refuses a robot out of its start pose, `approach` moves it there first,
/// `off` skips it) as the runtime scripts do, then plays the plan with
/// `ALMotion.angleInterpolationBezier`.
pub fn box_script(b: &BoxScript<'_>) -> Result<String, PythonError> {
    use crate::emit::chair_box::{APPROACH_PARAMETER, HEIGHT_PARAMETER, PREFLIGHT_PARAMETER, TOLERANCE_PARAMETER};
    #[derive(Serialize)]
    struct Plan<'a> {
        height: String,
        notes: Vec<String>,
        blocks: Vec<Block<'a>>,
        failed: Option<String>,
        controller: Option<String>,
    }
    if b.plans.is_empty() {
        return Err(PythonError::Template("a box needs at least one plan".into()));
    }
    let env = environment()?;
    let mut plans = Vec::with_capacity(b.plans.len());
    let mut joints: Vec<&str> = Vec::new();
    for (i, plan) in b.plans.iter().enumerate() {
        if !plan.chair_height_cm.is_finite() || (i > 0 && plan.chair_height_cm <= b.plans[i - 1].chair_height_cm) {
            return Err(PythonError::Template("the box's plans must have increasing, finite chair heights".into()));
        }
        let left_out = plan.check_failed.is_some() && plan.timeline.curves.is_empty();
        let curves = if left_out { Vec::new() } else { validate(plan.timeline, PythonExport::Bezier)? };
        joints.extend(curves.iter().map(|c| c.joint.as_str()));
        let blocks =
            curves.iter().map(|c| format_block(c, b.numbers, PythonExport::Bezier)).collect::<Result<Vec<_>, _>>()?;
        let notes = plan.notes.iter().flat_map(|n| comment_lines(n)).collect();
        // The failure text goes into a Python string literal.
        let failed = plan.check_failed.map(python_string);
        let controller = plan.controller.map(controller_json).transpose()?;
        plans.push(Plan { height: format_g(plan.chair_height_cm, 6), notes, blocks, failed, controller });
    }
    joints.sort_unstable();
    joints.dedup();
    let mut out = env.get_template("box")?.render(context! {
        comments => b.comments.iter().flat_map(|c| comment_lines(c)).collect::<Vec<_>>(),
        plans => Serde(&plans),
        safety => render_safety(&env, Some(b.preflight), &joints)?,
        controller_code => env.get_template("controller")?.render(context! { controller => "" })?,
        hint => b.preflight.hint.as_str(),
        height_parameter => HEIGHT_PARAMETER,
        preflight_parameter => PREFLIGHT_PARAMETER,
        tolerance_parameter => TOLERANCE_PARAMETER,
        approach_parameter => APPROACH_PARAMETER,
    })?;
    if !out.ends_with('\n') {
        out.push('\n');
    }
    Ok(out)
}
