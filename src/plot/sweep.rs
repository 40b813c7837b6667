//! Pictures of a sweep (`stsc sweep --format json`): the robustness trials'
//! success rate with its 95 % Wilson interval against the chair height, one
//! series per sweep file, chair style, motion and foot placement; and the
//! map of a sweep over chair height and ankle-to-edge distance (REEM-C's
//! protocol) as a heat map, the success rate printed in every cell.
//!
//! The pictures are drawn from the JSON a sweep writes, read back by
//! [`parse_sweep`] (only the fields the pictures need; anything that is not
//! a sweep's array of rows is a one-line error naming the row and field).
//! Points and cells carry their data in `data-*` attributes and both axes
//! carry tick marks with their values, so a test can check every mark
//! against the data (`tests/suite/plot.rs`).

use serde_json::Value;
use svg::node::element::Group;

use super::axes::{self, Axis, Frame, INK, MUTED_INK, PALETTE, px, text};
use super::{Panel, WIDTH, document, escape, header_panel, titles};
use crate::error::{Error, Location};
use crate::number::format_fixed;

/// One sweep's rows, as far as the pictures need them.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFile {
    /// The file as the user named it (legends and errors).
    pub name: String,
    pub cells: Vec<SweepCell>,
}

/// One row of a sweep: a chair height (and foot placement) and its outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCell {
    /// Seat height, m.
    pub chair_height_m: f64,
    /// The ankle axes in front of the seat's front edge, m (a map's second
    /// coordinate); `None` for the derived seated pose.
    pub ankle_from_edge_m: Option<f64>,
    /// `stool` or `box`; `None` in sweeps written before rows named it.
    pub chair_style: Option<String>,
    /// `stand` or `sit`; `None` as for `chair_style`.
    pub motion: Option<String>,
    pub outcome: CellOutcome,
}

/// What a sweep found at one cell.
#[derive(Debug, Clone, PartialEq)]
pub enum CellOutcome {
    /// No motion was compiled (out of reach).
    Refused,
    Checked {
        /// The kinematic check's verdict (`stands`, `infeasible`, ...).
        verdict: String,
        /// The simulation's verdict (`stood`, `fell`, ...), if simulated.
        simulated: Option<String>,
        /// The robustness trials, if run.
        trials: Option<Rate>,
    },
}

/// The robustness trials at one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rate {
    pub trials: u64,
    pub successes: u64,
    /// Successes over trials, 0 to 1.
    pub success_rate: f64,
    /// The 95 % Wilson interval of the rate, 0 to 1.
    pub interval_95: [f64; 2],
}

impl SweepCell {
    /// The trials, if the cell has them.
    pub fn rate(&self) -> Option<&Rate> {
        match &self.outcome {
            CellOutcome::Checked { trials: Some(t), .. } => Some(t),
            _ => None,
        }
    }
}

/// Reads the JSON text of `stsc sweep --format json` (`name`: the file, for
/// errors).
pub fn parse_sweep(name: &str, text: &str) -> Result<SweepFile, Error> {
    let value: Value = serde_json::from_str(text).map_err(|e| Error::json(name, &e))?;
    let not_a_sweep = |what: String| {
        Error::invalid(Location::file(name), format!("{what}; expected the JSON `stsc sweep --format json` writes"))
    };
    let rows = value
        .as_array()
        .ok_or_else(|| not_a_sweep(format!("not a sweep: the top level is {}, not an array of rows", kind(&value))))?;
    if rows.is_empty() {
        return Err(not_a_sweep("the sweep has no rows".into()));
    }
    let mut cells = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        let bad = |what: &str| not_a_sweep(format!("row {} is not a sweep row: {what}", i + 1));
        let obj = row.as_object().ok_or_else(|| bad(&format!("it is {}, not an object", kind(row))))?;
        let number = |key: &str| obj.get(key).and_then(Value::as_f64).filter(|v| v.is_finite());
        let string = |key: &str| obj.get(key).and_then(Value::as_str).map(str::to_string);
        let chair_height_m =
            number("chair_height_m").filter(|h| *h > 0.0).ok_or_else(|| bad("no positive number `chair_height_m`"))?;
        let ankle_from_edge_m = match obj.get("ankle_from_edge_m") {
            None => None,
            Some(_) => Some(number("ankle_from_edge_m").ok_or_else(|| bad("`ankle_from_edge_m` is not a number"))?),
        };
        let outcome = match string("outcome").as_deref() {
            Some("failed") => CellOutcome::Refused,
            Some("checked") => {
                let verdict = string("verdict").ok_or_else(|| bad("a checked row without a string `verdict`"))?;
                let (simulated, trials) = match obj.get("simulated") {
                    None => (None, None),
                    Some(sim) => {
                        let verdict = sim
                            .get("verdict")
                            .and_then(Value::as_str)
                            .ok_or_else(|| bad("`simulated` without a string `verdict`"))?;
                        let trials = match sim.get("trials") {
                            None => None,
                            Some(t) => Some(rate(t).ok_or_else(|| {
                                bad("`simulated.trials` needs whole `trials` > 0 and `successes`, `success_rate` 0 to 1 and `interval_95` [low, high]")
                            })?),
                        };
                        (Some(verdict.to_string()), trials)
                    }
                };
                CellOutcome::Checked { verdict, simulated, trials }
            }
            _ => return Err(bad("no `outcome` `checked` or `failed`")),
        };
        cells.push(SweepCell {
            chair_height_m,
            ankle_from_edge_m,
            chair_style: string("chair_style"),
            motion: string("motion"),
            outcome,
        });
    }
    Ok(SweepFile { name: name.to_string(), cells })
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn rate(t: &Value) -> Option<Rate> {
    let trials = t.get("trials")?.as_u64().filter(|n| *n > 0)?;
    let successes = t.get("successes")?.as_u64().filter(|s| *s <= trials)?;
    let unit = |v: &Value| v.as_f64().filter(|r| (0.0..=1.0).contains(r));
    let success_rate = unit(t.get("success_rate")?)?;
    let interval = t.get("interval_95")?.as_array().filter(|a| a.len() == 2)?;
    let (lo, hi) = (unit(&interval[0])?, unit(&interval[1])?);
    (lo <= success_rate && success_rate <= hi).then_some(Rate {
        trials,
        successes,
        success_rate,
        interval_95: [lo, hi],
    })
}

/// Which sweep picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepView {
    /// The success rate and (for files with a second axis) the maps, stacked.
    All,
    /// The success rate against chair height.
    Rate,
    /// The chair height x ankle-to-edge map of each file.
    Map,
}

/// One line of the success-rate chart: its label and its points (chair
/// height in m, trials), in height order.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, Rate)>,
}

/// The success-rate series of `files`: one per file, chair style, motion
/// and ankle-to-edge distance, in the order they first appear; labels name
/// what tells the series apart. Cells without trials are left out.
pub fn series(files: &[SweepFile]) -> Vec<Series> {
    type Key = (usize, Option<String>, Option<String>, Option<u64>);
    let mut keys: Vec<Key> = Vec::new();
    let mut points: Vec<Vec<(f64, Rate)>> = Vec::new();
    for (f, file) in files.iter().enumerate() {
        for cell in &file.cells {
            let Some(rate) = cell.rate() else { continue };
            let key = (f, cell.chair_style.clone(), cell.motion.clone(), cell.ankle_from_edge_m.map(f64::to_bits));
            let i = keys.iter().position(|k| *k == key).unwrap_or_else(|| {
                keys.push(key);
                points.push(Vec::new());
                keys.len() - 1
            });
            points[i].push((cell.chair_height_m, *rate));
        }
    }
    let varies = |part: fn(&Key) -> String| keys.iter().map(part).collect::<std::collections::BTreeSet<_>>().len() > 1;
    let file_varies = varies(|k| k.0.to_string());
    let style_varies = varies(|k| format!("{:?}", k.1));
    let motion_varies = varies(|k| format!("{:?}", k.2));
    let ankle_varies = varies(|k| format!("{:?}", k.3));
    keys.iter()
        .zip(points)
        .map(|(key, mut points)| {
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut parts = Vec::new();
            if file_varies || keys.len() == 1 {
                parts.push(format!("`{}`", files[key.0].name));
            }
            if style_varies {
                parts.push(key.1.clone().unwrap_or_else(|| "chair ?".into()));
            }
            if motion_varies {
                parts.push(key.2.clone().unwrap_or_else(|| "motion ?".into()));
            }
            if ankle_varies {
                parts.push(match key.3 {
                    Some(bits) => format!("ankles {} cm from the edge", format_fixed(f64::from_bits(bits) * 100.0, 1)),
                    None => "ankles derived".into(),
                });
            }
            Series { label: parts.join(", "), points }
        })
        .collect()
}

/// The picture(s) of `files` as one SVG document, ending with a newline.
pub fn sweep_svg(files: &[SweepFile], view: SweepView) -> Result<String, Error> {
    let mut text = document(panels(files, view)?).to_string();
    text.push('\n');
    Ok(text)
}

/// The same as one self-contained HTML page (inline SVG and CSS).
pub fn sweep_html(files: &[SweepFile], view: SweepView) -> Result<String, Error> {
    let svg = document(panels(files, view)?).to_string();
    let title = format!("stsc: {}", describe(files));
    Ok(format!(
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>{t}</title>\n<style>\nbody {{ font-family: 'DejaVu Sans', Verdana, Arial, Helvetica, sans-serif; color: #222222; background: #f6f6f6; margin: 0; padding: 24px; }}\nmain {{ max-width: 1220px; margin: 0 auto; }}\nfigure {{ margin: 0; background: #ffffff; border: 1px solid #d0d0d0; }}\nfigure svg {{ display: block; width: 100%; height: auto; }}\n</style>\n</head>\n<body>\n<main>\n<figure>\n{svg}\n</figure>\n</main>\n</body>\n</html>\n",
        t = escape(&title)
    ))
}

/// What the files are, a few words (the page title).
pub fn describe(files: &[SweepFile]) -> String {
    let names: Vec<String> = files.iter().map(|f| format!("`{}`", f.name)).collect();
    format!("sweep {}", names.join(", "))
}

fn panels(files: &[SweepFile], view: SweepView) -> Result<Vec<Panel>, Error> {
    if files.is_empty() {
        return Err(Error::Usage("a sweep plot needs at least one sweep JSON file".into()));
    }
    let names = || files.iter().map(|f| format!("`{}`", f.name)).collect::<Vec<_>>().join(", ");
    let is_map = |f: &SweepFile| f.cells.iter().any(|c| c.ankle_from_edge_m.is_some());
    let series = series(files);
    let all: Vec<&SweepCell> = files.iter().flat_map(|f| f.cells.iter()).collect();
    let with_trials = all.iter().filter(|c| c.rate().is_some()).count();
    let refused = all.iter().filter(|c| c.outcome == CellOutcome::Refused).count();
    let mut out = vec![header_panel(
        &format!("stsc: {}", describe(files)),
        &format!("{} cells, {with_trials} with robustness trials, {refused} out of reach", all.len()),
    )];
    let want_rate = matches!(view, SweepView::Rate) || (view == SweepView::All && !series.is_empty());
    if want_rate {
        if series.is_empty() {
            return Err(Error::Usage(format!(
                "{} holds no trials' success rates; sweep with `--simulate --trials N --format json`",
                names()
            )));
        }
        out.push(rate_panel(&series));
    }
    let maps: Vec<&SweepFile> = files.iter().filter(|f| is_map(f)).collect();
    if view == SweepView::Map && maps.is_empty() {
        return Err(Error::Usage(format!(
            "{} is not a map: sweep with `--ankle-from-edge FROM..TO` for the second axis",
            names()
        )));
    }
    if view != SweepView::Rate {
        out.extend(maps.into_iter().map(map_panel));
    }
    if out.len() == 1 {
        return Err(Error::Usage(format!(
            "{} has nothing to plot: no trials' success rates and no second axis (sweep with `--simulate --trials N` or `--ankle-from-edge FROM..TO`)",
            names()
        )));
    }
    Ok(out)
}

/// Percent with `decimals`, from a fraction.
fn percent(v: f64, decimals: usize) -> String {
    format_fixed(v * 100.0, decimals)
}

/// The success rate against chair height.
fn rate_panel(series: &[Series]) -> Panel {
    let trials: std::collections::BTreeSet<u64> =
        series.iter().flat_map(|s| s.points.iter().map(|p| p.1.trials)).collect();
    let per = match (trials.first(), trials.last()) {
        (Some(a), Some(b)) if a == b => format!("{a} trials per height"),
        (Some(a), Some(b)) => format!("{a} to {b} trials per height"),
        _ => String::new(),
    };
    let (title_group, top) = titles(
        "Success rate against chair height",
        &[format!("robustness trials (stsc sweep --simulate --trials), {per}; bars: 95 % Wilson interval")],
    );
    let legend_width = 300.0;
    let frame = Frame { left: 80.0, top: top + 10.0, width: WIDTH - 80.0 - legend_width - 20.0, height: 360.0 };
    let heights_cm: Vec<f64> = series.iter().flat_map(|s| s.points.iter().map(|p| p.0 * 100.0)).collect();
    let lo = heights_cm.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = heights_cm.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if hi - lo < 1e-9 { (lo - 0.5, hi + 0.5) } else { (lo - 0.04 * (hi - lo), hi + 0.04 * (hi - lo)) };
    let x = Axis::new((lo, hi), (frame.left, frame.right()), 10);
    let y = Axis::new((0.0, 100.0), (frame.bottom(), frame.top), 5);
    let mut g = Group::new()
        .set("class", "panel")
        .set("data-panel", "sweep-rate")
        .add(title_group)
        .add(axes::y_axis(&frame, &y, Some("success rate (%)"), 50.0))
        .add(axes::x_axis(&frame, &x, Some("chair height (cm)")))
        .add(frame.outline());
    for (i, s) in series.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        // Series side by side at a height, 6 px apart, so that equal rates
        // do not hide each other.
        let dodge = 6.0 * (i as f64 - (series.len() as f64 - 1.0) / 2.0);
        let at = |(h, r): &(f64, Rate)| (x.scale.map(h * 100.0) + dodge, y.scale.map(r.success_rate * 100.0));
        let mut sg = Group::new().set("class", "rate-series").set("data-series", s.label.clone());
        let line: Vec<(f64, f64)> = s.points.iter().map(at).collect();
        if line.len() > 1 {
            sg = sg.add(axes::polyline(&line, colour, 2.0).set("class", "rate-line"));
        }
        for p in &s.points {
            let (px_x, px_y) = at(p);
            let (lo, hi) = (y.scale.map(p.1.interval_95[0] * 100.0), y.scale.map(p.1.interval_95[1] * 100.0));
            sg = sg
                .add(
                    axes::line(px_x, lo, px_x, hi, colour, 1.5)
                        .set("class", "rate-interval")
                        .set("data-low", percent(p.1.interval_95[0], 2))
                        .set("data-high", percent(p.1.interval_95[1], 2)),
                )
                .add(axes::line(px_x - 4.0, lo, px_x + 4.0, lo, colour, 1.5))
                .add(axes::line(px_x - 4.0, hi, px_x + 4.0, hi, colour, 1.5))
                .add(
                    axes::circle(px_x, px_y, 4.0, colour)
                        .set("class", "rate-point")
                        .set("data-chair-cm", format_fixed(p.0 * 100.0, 2))
                        .set("data-rate", percent(p.1.success_rate, 2))
                        .set("data-trials", p.1.trials.to_string())
                        .set("data-dodge-px", px(dodge)),
                );
        }
        g = g.add(sg);
        // The legend.
        let ly = frame.top + 14.0 + 22.0 * i as f64;
        let lx = frame.right() + 20.0;
        g = g
            .add(axes::line(lx, ly - 4.0, lx + 24.0, ly - 4.0, colour, 2.0))
            .add(axes::circle(lx + 12.0, ly - 4.0, 4.0, colour))
            .add(text(lx + 32.0, ly, &s.label, 12.0, "start", INK).set("class", "legend"));
    }
    Panel { group: g, height: frame.bottom() + 56.0 }
}

/// The colour of a success rate: red (0) through pale yellow (0.5) to green
/// (1), as `#rrggbb`.
pub fn rate_colour(rate: f64) -> String {
    const STOPS: [(f64, [f64; 3]); 3] =
        [(0.0, [215.0, 48.0, 39.0]), (0.5, [254.0, 224.0, 139.0]), (1.0, [26.0, 152.0, 80.0])];
    let r = if rate.is_finite() { rate.clamp(0.0, 1.0) } else { 0.0 };
    let (a, b) = if r <= 0.5 { (STOPS[0], STOPS[1]) } else { (STOPS[1], STOPS[2]) };
    let t = (r - a.0) / (b.0 - a.0);
    let c: Vec<u8> = (0..3).map(|k| (a.1[k] + t * (b.1[k] - a.1[k])).round() as u8).collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// What a map's cell shows: its value 0 to 1 (the success rate; without
/// trials 1 or 0 for the simulation's, else the check's, verdict) and its
/// text; `None` for a refused cell.
fn cell_value(cell: &SweepCell) -> Option<(f64, String, &'static str)> {
    match &cell.outcome {
        CellOutcome::Refused => None,
        CellOutcome::Checked { trials: Some(t), .. } => {
            Some((t.success_rate, format!("{} %", percent(t.success_rate, 0)), "trials"))
        }
        CellOutcome::Checked { simulated: Some(s), .. } => {
            Some((f64::from(u8::from(s == "stood" || s == "seated")), s.clone(), "simulation"))
        }
        CellOutcome::Checked { verdict, .. } => {
            Some((f64::from(u8::from(verdict == "stands" || verdict == "seated")), verdict.clone(), "check"))
        }
    }
}

/// The chair height x ankle-to-edge map of one file.
fn map_panel(file: &SweepFile) -> Panel {
    let cells: Vec<&SweepCell> = file.cells.iter().filter(|c| c.ankle_from_edge_m.is_some()).collect();
    let mut heights: Vec<f64> = cells.iter().map(|c| c.chair_height_m).collect();
    heights.sort_by(f64::total_cmp);
    heights.dedup();
    let mut distances: Vec<f64> = cells.iter().filter_map(|c| c.ankle_from_edge_m).collect();
    distances.sort_by(f64::total_cmp);
    distances.dedup();
    let sources: std::collections::BTreeSet<&str> = cells.iter().filter_map(|c| cell_value(c)).map(|v| v.2).collect();
    let what = match sources.iter().copied().collect::<Vec<_>>().as_slice() {
        ["trials"] => "the robustness trials' success rate".to_string(),
        ["check"] => "the kinematic check's verdict (green: stands)".to_string(),
        ["simulation"] => "the simulation's verdict (green: stood)".to_string(),
        _ => "success rate or verdict".to_string(),
    };
    // A map of sit-down plans is a stand-to-sit map.
    let motions: std::collections::BTreeSet<Option<&str>> = cells.iter().map(|c| c.motion.as_deref()).collect();
    let kind = match motions.iter().copied().collect::<Vec<_>>().as_slice() {
        [Some("sit")] => "Stand-to-sit",
        [Some("stand")] | [None] => "Sit-to-stand",
        _ => "Sit-to-stand and stand-to-sit",
    };
    let (title_group, top) = titles(
        &format!("{kind} map of `{}`", file.name),
        &[
            format!("{what} per chair height and ankle placement (REEM-C's protocol: the feet stay where they are placed)"),
            "rows: seat height; columns: ankle axes in front of the seat's front edge (negative: under the seat); grey: out of reach".into(),
        ],
    );
    let (n_cols, n_rows) = (distances.len().max(1) as f64, heights.len().max(1) as f64);
    let left = 110.0;
    let avail = WIDTH - left - 150.0;
    let cell_w = (avail / n_cols).min(110.0);
    let cell_h = (420.0 / n_rows).clamp(16.0, 40.0);
    let frame = Frame { left, top: top + 14.0, width: cell_w * n_cols, height: cell_h * n_rows };
    let col_x = |i: usize| frame.left + cell_w * (i as f64 + 0.5);
    // The highest chair at the top.
    let row_y = |j: usize| frame.bottom() - cell_h * (j as f64 + 0.5);
    let mut g = Group::new()
        .set("class", "panel")
        .set("data-panel", "sweep-map")
        .set("data-file", file.name.clone())
        .add(title_group);
    let size = (cell_h * 0.42).clamp(9.0, 13.0).min(cell_w / 5.0);
    for cell in &cells {
        let (Some(i), Some(j)) = (
            distances.iter().position(|d| Some(*d) == cell.ankle_from_edge_m),
            heights.iter().position(|h| *h == cell.chair_height_m),
        ) else {
            continue;
        };
        let (cx, cy) = (col_x(i), row_y(j));
        let value = cell_value(cell);
        let (fill, label, data) = match &value {
            Some((v, label, _)) => (rate_colour(*v), label.clone(), format_fixed(*v, 4)),
            None => ("#d9d9d9".to_string(), "refused".to_string(), "refused".to_string()),
        };
        let dark = value.as_ref().is_some_and(|(v, _, _)| *v < 0.2 || *v > 0.8);
        let mut r = axes::rect(cx - cell_w / 2.0, cy - cell_h / 2.0, cell_w, cell_h, &fill)
            .set("class", "map-cell")
            .set("stroke", "#ffffff")
            .set("stroke-width", "1")
            .set("data-chair-cm", format_fixed(cell.chair_height_m * 100.0, 2))
            .set("data-ankle-cm", format_fixed(cell.ankle_from_edge_m.unwrap_or(0.0) * 100.0, 2))
            .set("data-value", data);
        if let Some(t) = cell.rate() {
            r = r.set("data-trials", t.trials.to_string()).set("data-successes", t.successes.to_string());
        }
        g = g.add(r).add(
            text(cx, cy + size * 0.35, &label, size, "middle", if dark { "#ffffff" } else { INK })
                .set("class", "map-label"),
        );
    }
    // Axes: a tick at every column and row centre, with its value.
    let mut ax = Group::new().set("class", "x-axis");
    for (i, d) in distances.iter().enumerate() {
        let value = format_fixed(d * 100.0, 1);
        ax = ax
            .add(
                axes::line(col_x(i), frame.bottom(), col_x(i), frame.bottom() + 5.0, "#888888", 1.0)
                    .set("class", "tick")
                    .set("data-axis", "x")
                    .set("data-value", value.clone()),
            )
            .add(text(col_x(i), frame.bottom() + 18.0, &value, 12.0, "middle", MUTED_INK));
    }
    ax = ax.add(text(
        frame.left + frame.width / 2.0,
        frame.bottom() + 36.0,
        "ankle axes in front of the seat's front edge (cm)",
        13.0,
        "middle",
        INK,
    ));
    let mut ay = Group::new().set("class", "y-axis");
    for (j, h) in heights.iter().enumerate() {
        let value = format_fixed(h * 100.0, 2);
        ay = ay
            .add(
                axes::line(frame.left - 5.0, row_y(j), frame.left, row_y(j), "#888888", 1.0)
                    .set("class", "tick")
                    .set("data-axis", "y")
                    .set("data-value", value.clone()),
            )
            .add(text(frame.left - 8.0, row_y(j) + 4.0, &value, 12.0, "end", MUTED_INK));
    }
    let (lx, ly) = (frame.left - 70.0, frame.top + frame.height / 2.0);
    ay = ay.add(
        text(0.0, 0.0, "chair height (cm)", 13.0, "middle", INK)
            .set("transform", format!("translate({},{}) rotate(-90)", px(lx), px(ly))),
    );
    g = g.add(ax).add(ay).add(frame.outline());
    // The colour key.
    let kx = frame.right() + 30.0;
    let kh = frame.height.min(200.0);
    for k in 0..20 {
        let v = 1.0 - k as f64 / 20.0;
        g = g.add(axes::rect(kx, frame.top + kh * k as f64 / 20.0, 16.0, kh / 20.0 + 0.5, &rate_colour(v)));
    }
    for (v, label) in [(1.0, "100 %"), (0.5, "50 %"), (0.0, "0 %")] {
        g = g.add(text(kx + 22.0, frame.top + kh * (1.0 - v) + 4.0, label, 11.0, "start", MUTED_INK));
    }
    Panel { group: g, height: frame.bottom() + 56.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_run_from_red_through_yellow_to_green() {
        assert_eq!(rate_colour(0.0), "#d73027");
        assert_eq!(rate_colour(0.5), "#fee08b");
        assert_eq!(rate_colour(1.0), "#1a9850");
        assert_eq!(rate_colour(f64::NAN), "#d73027");
        assert_eq!(rate_colour(2.0), "#1a9850");
    }

    #[test]
    fn labels_name_what_tells_the_series_apart() {
        let cell = |h: f64, d: Option<f64>, style: &str| SweepCell {
            chair_height_m: h,
            ankle_from_edge_m: d,
            chair_style: Some(style.into()),
            motion: Some("stand".into()),
            outcome: CellOutcome::Checked {
                verdict: "stands".into(),
                simulated: Some("stood".into()),
                trials: Some(Rate { trials: 4, successes: 2, success_rate: 0.5, interval_95: [0.15, 0.85] }),
            },
        };
        let one =
            SweepFile { name: "a.json".into(), cells: vec![cell(0.11, None, "stool"), cell(0.10, None, "stool")] };
        let s = series(std::slice::from_ref(&one));
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].label, "`a.json`");
        assert_eq!(s[0].points.iter().map(|p| p.0).collect::<Vec<_>>(), [0.10, 0.11], "sorted by height");
        let map = SweepFile {
            name: "m.json".into(),
            cells: vec![cell(0.10, Some(0.02), "box"), cell(0.10, Some(0.04), "box"), cell(0.11, Some(0.02), "box")],
        };
        let s = series(&[one, map]);
        let labels: Vec<&str> = s.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "`a.json`, stool, ankles derived",
                "`m.json`, box, ankles 2.0 cm from the edge",
                "`m.json`, box, ankles 4.0 cm from the edge"
            ]
        );
        assert_eq!(s[1].points.len(), 2);
    }

    #[test]
    fn a_map_of_sit_down_plans_says_so() {
        let cell = |motion: &str, d: f64| SweepCell {
            chair_height_m: 0.11,
            ankle_from_edge_m: Some(d),
            chair_style: Some("stool".into()),
            motion: Some(motion.into()),
            outcome: CellOutcome::Checked { verdict: "seated".into(), simulated: None, trials: None },
        };
        let title = |cells: Vec<SweepCell>| {
            let panel = map_panel(&SweepFile { name: "m.json".into(), cells });
            let svg = panel.group.to_string();
            ["Sit-to-stand and stand-to-sit map", "Stand-to-sit map", "Sit-to-stand map"]
                .into_iter()
                .find(|t| svg.contains(t))
                .map(str::to_string)
        };
        assert_eq!(title(vec![cell("sit", 0.04), cell("sit", 0.06)]).as_deref(), Some("Stand-to-sit map"));
        assert_eq!(title(vec![cell("stand", 0.04)]).as_deref(), Some("Sit-to-stand map"));
        let both = title(vec![cell("stand", 0.04), cell("sit", 0.06)]);
        assert_eq!(both.as_deref(), Some("Sit-to-stand and stand-to-sit map"), "both motions named: {both:?}");
    }
}
