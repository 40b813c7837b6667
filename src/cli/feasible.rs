//! The chair heights that plan: what a refused compile, or a chair NAO
//! cannot sit on, names instead of the height given.
//!
//! A refusal is rare and the user then needs the heights that work with the
//! options they gave (robot, model, chair style, pose, ...), not a geometric
//! range: so the request is compiled again every [`PROBE_STEP_CM`] over the
//! heights the legs can reach, and the ones whose check gives the verdict
//! the request asks for are listed.

use rayon::prelude::*;

use crate::compile::CompileRequest;
use crate::number::format_g;
use crate::search::compile;
use crate::stages::seated_pose::reachable_chair_heights;

/// The spacing of the heights probed, cm (the default `--chair-tolerance`,
/// so every plan's lowest seat is the one below it).
pub const PROBE_STEP_CM: f64 = 0.5;

/// Every [`PROBE_STEP_CM`] of the seat heights (m) the legs of `request`'s
/// model reach (the measured height, whose lowest seat is planned), the
/// ones whose plan earns the verdict the request asks for.
pub fn planned_heights(request: &CompileRequest) -> Vec<f64> {
    let (low_m, high_m) = reachable_chair_heights(&request.model, &request.planner);
    let tolerance_m = request.chair.height_tolerance_m;
    let step_m = PROBE_STEP_CM / 100.0;
    let first = ((low_m + tolerance_m) / step_m).ceil() as i64;
    let last = ((high_m + tolerance_m) / step_m).floor() as i64;
    let candidates: Vec<f64> = (first..=last).map(|i| i as f64 * step_m).collect();
    candidates
        .par_iter()
        .filter(|&&h| {
            let mut probe = request.clone();
            probe.chair.height_m = h;
            compile(&probe).is_ok_and(|c| c.check.verdict <= c.expected)
        })
        .copied()
        .collect()
}

/// The heights (m, increasing, [`PROBE_STEP_CM`] apart where they run on)
/// as runs: `8.5 to 15 cm`, `8.5 to 12 and 13 to 15 cm`, `11 cm`.
pub fn describe_heights(heights_m: &[f64]) -> String {
    let step = PROBE_STEP_CM / 100.0;
    let mut runs: Vec<(f64, f64)> = Vec::new();
    for &h in heights_m {
        match runs.last_mut() {
            Some((_, end)) if (h - *end - step).abs() < 1e-6 => *end = h,
            _ => runs.push((h, h)),
        }
    }
    let cm = |m: f64| format_g(crate::number::round_significant(m * 100.0, 9), 6);
    let parts: Vec<String> =
        runs.iter().map(|&(a, b)| if a == b { cm(a) } else { format!("{} to {}", cm(a), cm(b)) }).collect();
    match parts.as_slice() {
        [] => String::new(),
        [one] => format!("{one} cm"),
        [init @ .., last] => format!("{} and {last} cm", init.join(", ")),
    }
}

/// `stsc plans `nao-v5` on stools of 8.5 to 15 cm with these options` (or
/// `on no stool height`), for the end of a refusal.
pub fn planned_heights_words(request: &CompileRequest) -> String {
    let heights = planned_heights(request);
    let style = request.chair.style;
    let robot = &request.robot.name;
    if heights.is_empty() {
        format!("stsc plans `{robot}` on no {} height with these options", style.name())
    } else {
        let plural = match style {
            crate::chair::ChairStyle::Stool => "stools",
            crate::chair::ChairStyle::Box => "boxes",
        };
        format!("stsc plans `{robot}` on {plural} of {} with these options", describe_heights(&heights))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_of_heights_read_as_ranges() {
        assert_eq!(describe_heights(&[]), "");
        assert_eq!(describe_heights(&[0.11]), "11 cm");
        assert_eq!(describe_heights(&[0.085, 0.09, 0.095]), "8.5 to 9.5 cm");
        assert_eq!(describe_heights(&[0.085, 0.09, 0.1, 0.11, 0.115]), "8.5 to 9, 10 and 11 to 11.5 cm");
    }
}
