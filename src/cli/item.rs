//! Which timeline of a file `check`, `plot` and `simulate` work on: the
//! one `--item` names, or a plan of a box stsc wrote picked by `--chair`,
//! the way the box itself picks it on the robot.

use std::path::Path;

use crate::error::{Error, Location};
use crate::number::format_g;
use crate::read::Item;

/// The timeline of `items` (read from `path`) a command works on, with a
/// warning when the box would play no plan on that chair:
///
/// * `--item NAME` (`wanted`) names a timeline, or a box stsc wrote with
///   one plan per chair height (`Stand up from chair` for the plans
///   `Stand up from chair 10 cm`, `... 11 cm`): then its plan nearest the
///   chair `chair_m` (the lower on a tie, as the box does), which must be
///   given;
/// * without `--item`, the first timeline; when that is a box's plan and
///   the chair is given, that box's plan nearest the chair.
pub(super) fn pick_item<'m>(
    path: &Path,
    items: &'m [Item],
    wanted: Option<&str>,
    chair_m: Option<f64>,
) -> Result<(&'m Item, Option<String>), Error> {
    let shown = path.display().to_string();
    let Some(first) = items.first() else {
        return Err(Error::Invalid {
            location: Some(Location::file(&shown)),
            message: "the file holds no motion timeline".into(),
        });
    };
    let group = match wanted {
        Some(name) => {
            if let Some(item) = items.iter().find(|i| i.name.as_deref() == Some(name)) {
                return Ok((item, None));
            }
            if !items.iter().any(|i| i.plan.as_ref().is_some_and(|p| p.group == name)) {
                return Err(unknown(&shown, items, name));
            }
            name
        }
        None => match &first.plan {
            Some(plan) => plan.group.as_str(),
            None => return Ok((first, None)),
        },
    };
    let plans: Vec<&Item> = items.iter().filter(|i| i.plan.as_ref().is_some_and(|p| p.group == group)).collect();
    let heights: Vec<f64> = plans.iter().filter_map(|i| i.plan.as_ref()).map(|p| p.chair_height_m).collect();
    let cm = |m: f64| format_g(m * 100.0, 6);
    let Some(chair) = chair_m else {
        if wanted.is_none() {
            return Ok((first, None));
        }
        let listed: Vec<String> = heights.iter().map(|&h| cm(h)).collect();
        return Err(Error::Usage(format!(
            "`--item {group}`: the box has a plan for each of {} cm; give `--chair CM` (its plan nearest is taken) or name one, `--item \"{group} {}\"`",
            listed.join(", "),
            listed[0]
        )));
    };
    let mut best = 0;
    for (k, &h) in heights.iter().enumerate() {
        if (h - chair).abs() < (heights[best] - chair).abs() - 1e-9 {
            best = k;
        }
    }
    let (lo, hi) = heights.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| (lo.min(h), hi.max(h)));
    let warning = (chair < lo - 1e-8 || chair > hi + 1e-8).then(|| {
        format!(
            "`{shown}`: box `{group}` has plans for {} to {} cm and plays none on a {} cm chair; taking its nearest, `{}`",
            cm(lo),
            cm(hi),
            cm(chair),
            plans[best].name.as_deref().unwrap_or_default()
        )
    });
    Ok((plans[best], warning))
}

fn unknown(shown: &str, items: &[Item], wanted: &str) -> Error {
    let mut names: Vec<String> = Vec::new();
    for item in items {
        let name = match &item.plan {
            Some(plan) => format!("`{}` (plans by `--chair`)", plan.group),
            None => item.name.as_ref().map_or_else(String::new, |n| format!("`{n}`")),
        };
        if !name.is_empty() && !names.contains(&name) {
            names.push(name);
        }
    }
    let known = if names.is_empty() {
        "its timelines have no names".to_string()
    } else {
        format!("it has {}", names.join(", "))
    };
    Error::Usage(format!("`--item`: `{shown}` has no timeline named `{wanted}`; {known}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read::BoxPlan;
    use crate::timeline::Timeline;

    fn item(name: &str, plan: Option<(&str, f64)>) -> Item {
        let mut item = Item::new(Some(name.to_string()), Timeline { fps: 25, start_frame: 0, curves: vec![] });
        item.plan = plan.map(|(group, cm)| BoxPlan { group: group.to_string(), chair_height_m: cm / 100.0 });
        item
    }

    fn library() -> Vec<Item> {
        let mut items = Vec::new();
        for box_name in ["Stand", "Sit"] {
            for cm in [10.0, 11.0, 12.0] {
                items.push(item(&format!("{box_name} {cm} cm"), Some((box_name, cm))));
            }
        }
        items
    }

    fn name(picked: Result<(&Item, Option<String>), Error>) -> &str {
        picked.unwrap().0.name.as_deref().unwrap()
    }

    #[test]
    fn plans_are_picked_by_box_and_nearest_chair() {
        let items = library();
        let path = Path::new("l.cbl");
        assert_eq!(name(pick_item(path, &items, None, None)), "Stand 10 cm");
        assert_eq!(name(pick_item(path, &items, None, Some(0.112))), "Stand 11 cm");
        // A tie goes to the lower plan, as the box's `nearest_plan`.
        assert_eq!(name(pick_item(path, &items, None, Some(0.115))), "Stand 11 cm");
        assert_eq!(name(pick_item(path, &items, Some("Sit"), Some(0.118))), "Sit 12 cm");
        assert_eq!(name(pick_item(path, &items, Some("Sit 10 cm"), Some(0.118))), "Sit 10 cm");
        let (picked, warning) = pick_item(path, &items, Some("Sit"), Some(0.15)).unwrap();
        assert_eq!(picked.name.as_deref(), Some("Sit 12 cm"));
        assert!(warning.unwrap().contains("plays none on a 15 cm chair"));
        let err = pick_item(path, &items, Some("Sit"), None).unwrap_err().to_string();
        assert!(err.contains("10, 11, 12 cm") && err.contains("`--chair CM`"), "{err}");
        let err = pick_item(path, &items, Some("Walk"), None).unwrap_err().to_string();
        assert!(err.contains("`Stand` (plans by `--chair`), `Sit` (plans by `--chair`)"), "{err}");
    }

    #[test]
    fn other_timelines_are_picked_by_name_or_first() {
        let items = vec![item("Sit", None), item("Stand", None)];
        let path = Path::new("p.xar");
        assert_eq!(name(pick_item(path, &items, None, Some(0.11))), "Sit");
        assert_eq!(name(pick_item(path, &items, Some("Stand"), None)), "Stand");
        let err = pick_item(path, &items, Some("Walk"), None).unwrap_err().to_string();
        assert!(err.contains("no timeline named `Walk`; it has `Sit`, `Stand`"), "{err}");
        assert!(pick_item(path, &[], None, None).is_err());
    }
}
