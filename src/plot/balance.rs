//! The balance picture: the CoM and the CoP (ZMP estimate) along x over
//! time, against the support polygon and Table 1's regions.
//!
//! The y axis is x in front of the ankle axes, cm (the check's ground
//! frame). The support polygon's extent at each sample is the coloured band,
//! split into Table 1's Back, Middle and Front regions; outside it the
//! background is red. Grey marks the time the hips rest on the seat (the
//! seat carries weight and the CoP is not judged), a black line the
//! seat-off, dashed lines the margin the CoP must keep once off the seat, a
//! ring the smallest margin, and red triangles on the top edge the
//! violations, when they first happen.

use svg::node::element::{ClipPath, Definitions, Group, Pattern, Polygon, Title};

use super::axes::{self, Axis, Frame, INK, MUTED_INK, text};
use super::{Panel, PlotData, WIDTH, centimetres, millimetres, seconds, titles};
use crate::stability::CheckSample;

/// Fill of the region behind the ankles (Table 1's Back).
pub const BACK_FILL: &str = "#d8e6f5";
/// Fill of Table 1's Middle region.
pub const MIDDLE_FILL: &str = "#d9efd3";
/// Fill of the region in front (Table 1's Front).
pub const FRONT_FILL: &str = "#fbe8c8";
/// Background: outside the support polygon.
pub const OUTSIDE_FILL: &str = "#f7d9d9";
/// The CoM line.
pub const COM_COLOUR: &str = "#1f3a93";
/// The CoP line.
pub const COP_COLOUR: &str = "#d55e00";

/// Plot area height, px.
const PLOT_HEIGHT: f64 = 300.0;
/// Space for the legend right of the plot area, px.
const LEGEND_WIDTH: f64 = 250.0;
/// How far, px, a simplified line may stray from the samples.
const SIMPLIFY_PX: f64 = 0.1;
/// The CoP is drawn (clipped) at most this far outside the polygon, m: the
/// ZMP estimate spikes where the motion jerks, and a spike would squash the
/// rest of the chart.
const COP_OVERSHOOT_M: f64 = 0.08;

/// The picture.
pub(crate) fn panel(data: &PlotData<'_>) -> Panel {
    let report = data.report;
    let mut subtitle = axes::wrap(&format!("{}.", capitalised(&report.reason)), 13.0, WIDTH - 40.0);
    subtitle.push(format!(
        "CoM x and CoP x (ZMP estimate), cm in front of the ankles, against the support polygon (x in [{}, {}] cm at the \
         start) and Table 1's regions (Back < {} cm, Front > {} cm).",
        centimetres(report.samples.first().map_or(0.0, |s| s.support_x_m[0])),
        centimetres(report.samples.first().map_or(0.0, |s| s.support_x_m[1])),
        centimetres(report.regions_m.0),
        centimetres(report.regions_m.1),
    ));
    let (head, top) = titles(&format!("Balance: {}", report.verdict.name()), &subtitle);
    let frame = Frame { left: 84.0, top: top + 24.0, width: WIDTH - 84.0 - LEGEND_WIDTH, height: PLOT_HEIGHT };
    let t_axis = Axis::new(data.time_domain(), (frame.left, frame.right()), 12);
    let v_axis = Axis::new(value_domain_cm(&report.samples), (frame.bottom(), frame.top), 8);
    let samples = &report.samples;
    let map = |t: f64, x_m: f64| (t_axis.scale.map(t), v_axis.scale.map(x_m * 100.0));

    let clip_id = "balance-plot-area";
    let mut g = Group::new()
        .set("class", "panel")
        .set("data-panel", "balance")
        .set("data-verdict", report.verdict.name())
        .add(head)
        .add(
            Definitions::new()
                .add(ClipPath::new().set("id", clip_id).add(axes::rect(
                    frame.left,
                    frame.top,
                    frame.width,
                    frame.height,
                    "#000000",
                )))
                .add(hatch(HATCH_ID)),
        );
    let mut plot = Group::new().set("clip-path", format!("url(#{clip_id})"));
    plot = plot.add(axes::rect(frame.left, frame.top, frame.width, frame.height, OUTSIDE_FILL));
    let (back, front) = report.regions_m;
    for (name, lo, hi) in [("back", f64::NEG_INFINITY, back), ("middle", back, front), ("front", front, f64::INFINITY)]
    {
        if let Some(band) = region_band(samples, lo, hi, &map) {
            plot = plot.add(band.set("class", "region").set("data-region", name));
        }
    }
    g = g.add(plot);
    g = g.add(axes::x_axis(&frame, &t_axis, Some("time (s)")));
    g = g.add(axes::y_axis(&frame, &v_axis, Some("x in front of the ankles (cm)"), 56.0));

    let mut over = Group::new().set("clip-path", format!("url(#{clip_id})"));
    // The margin the CoP must keep once off the seat.
    for side in [0, 1] {
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let pts: Vec<(f64, f64)> =
            samples.iter().map(|s| map(s.time_s, s.support_x_m[side] + sign * report.margin_m)).collect();
        for run in axes::finite_runs(pts) {
            over = over.add(
                axes::polyline(&axes::simplify(&run, SIMPLIFY_PX), "#6f6f6f", 1.0)
                    .set("stroke-dasharray", "5 4")
                    .set("class", "margin"),
            );
        }
    }
    // The time on the seat.
    for (a, b) in seated_intervals(samples, report.step_s) {
        let (x0, x1) = (t_axis.scale.map(a), t_axis.scale.map(b));
        over = over.add(
            axes::rect(x0, frame.top, x1 - x0, frame.height, HATCH_FILL)
                .set("class", "seated")
                .set("data-from-s", crate::number::format_g(a, 6))
                .set("data-to-s", crate::number::format_g(b, 6)),
        );
        over = over.add(axes::rect(x0, frame.bottom() - 8.0, x1 - x0, 8.0, "#6b6b6b"));
        if x1 - x0 > axes::text_width("hips on the seat", 12.0) + 8.0 {
            let (lx, ly) = (x0 + 6.0, frame.bottom() - 14.0);
            let w = axes::text_width("hips on the seat", 12.0) * 0.92;
            over = over.add(axes::rect(lx - 3.0, ly - 12.0, w + 6.0, 16.0, "#ffffff").set("fill-opacity", "0.85"));
            over = over.add(text(lx, ly, "hips on the seat", 12.0, "start", "#333333"));
        }
    }
    // The lines, the CoP under the CoM.
    // The CoP is faint while the hips are on the seat: the seat carries
    // weight then and the check does not judge it.
    for (seated, run) in seated_runs(samples) {
        let pts = run.iter().map(|s| map(s.time_s, s.cop_m[0]));
        for line in axes::finite_runs(pts) {
            let mut l = axes::polyline(&axes::simplify(&line, SIMPLIFY_PX), COP_COLOUR, 1.6).set("class", "cop-x");
            if seated {
                l = l.set("stroke-opacity", "0.45").set("data-seated", "true");
            }
            over = over.add(l);
        }
    }
    let com: Vec<(f64, f64)> = samples.iter().map(|s| map(s.time_s, s.com_m[0])).collect();
    for run in axes::finite_runs(com) {
        over = over.add(axes::polyline(&axes::simplify(&run, SIMPLIFY_PX), COM_COLOUR, 2.4).set("class", "com-x"));
    }
    g = g.add(over);
    g = g.add(frame.outline());
    g = g.add(region_labels(&frame, samples, report.regions_m, report.margin_m, &map));

    // Phase boundaries and names above the plot area.
    let mut phases = Group::new().set("class", "phases");
    for p in &data.phases {
        let (a, b) = (t_axis.scale.map(p.start_s), t_axis.scale.map(p.end_s));
        if a.is_finite() && b.is_finite() && axes::text_width(&p.name, 11.0) + 4.0 <= b - a {
            phases = phases.add(text((a + b) / 2.0, frame.top - 8.0, &p.name, 11.0, "middle", "#7a7a7a"));
        }
        for x in [a, b] {
            if x.is_finite() && x > frame.left + 0.5 && x < frame.right() - 0.5 {
                phases = phases.add(
                    axes::line(x, frame.top - 20.0, x, frame.bottom(), "#8a8a8a", 1.0)
                        .set("stroke-dasharray", "2 3")
                        .set("class", "phase-boundary"),
                );
            }
        }
    }
    g = g.add(phases);

    // Seat-off (and seat-on, for a motion that sits down).
    for (class, label, time) in [("seat-off", "seat-off", report.seat_off_s), ("seat-on", "seat-on", report.seat_on_s)]
    {
        let Some(t) = time else { continue };
        let x = t_axis.scale.map(t);
        if !x.is_finite() {
            continue;
        }
        let mut l = axes::line(x, frame.top, x, frame.bottom(), "#111111", 2.0)
            .set("class", class)
            .set("data-time-s", crate::number::format_g(t, 6));
        if class == "seat-on" {
            l = l.set("stroke-dasharray", "6 3");
        }
        g = g.add(l);
        let text_label = format!("{label} {} s", seconds(t));
        let (tx, anchor) = if x + axes::text_width(&text_label, 12.0) + 8.0 < frame.right() {
            (x + 5.0, "start")
        } else {
            (x - 5.0, "end")
        };
        g = g.add(text(tx, frame.top + 16.0, &text_label, 12.0, anchor, "#111111").set("font-weight", "bold"));
    }

    // The smallest margin off the seat.
    if let (Some(m), Some(t)) = (report.min_margin_unseated_m, report.min_margin_unseated_s) {
        if let Some(s) = samples.iter().find(|s| s.time_s == t) {
            let (x, y) = map(s.time_s, s.cop_m[0]);
            if x.is_finite() && y.is_finite() && y >= frame.top && y <= frame.bottom() {
                g = g.add(
                    axes::circle(x, y, 5.0, "none")
                        .set("stroke", "#111111")
                        .set("stroke-width", "1.5")
                        .set("class", "min-margin"),
                );
                let label = format!("min margin {} mm", millimetres(m));
                let below = y + 20.0 < frame.bottom() - 14.0;
                let ly = if below { y + 20.0 } else { y - 10.0 };
                let (lx, anchor) = if x + axes::text_width(&label, 11.0) < frame.right() {
                    (x + 6.0, "start")
                } else {
                    (x - 6.0, "end")
                };
                g = g.add(text(lx, ly, &label, 11.0, anchor, "#111111"));
            }
        }
    }

    // Violations, where they first happen.
    for v in &report.violations {
        let x = t_axis.scale.map(v.first_s);
        if !x.is_finite() {
            continue;
        }
        let x = x.clamp(frame.left, frame.right());
        let y = frame.top;
        g = g.add(
            Polygon::new()
                .set("points", axes::points_attr(&[(x - 6.0, y - 11.0), (x + 6.0, y - 11.0), (x, y)]))
                .set("fill", "#c62828")
                .set("class", "violation")
                .add(Title::new(v.message.clone())),
        );
    }
    g = g.add(legend(frame.right() + 24.0, frame.top, report));
    Panel { group: g, height: frame.bottom() + 56.0 }
}

/// The id of the hatch that marks the time on the seat, and its fill.
const HATCH_ID: &str = "balance-seated-hatch";
const HATCH_FILL: &str = "url(#balance-seated-hatch)";

/// Grey diagonal stripes, 8 px apart.
fn hatch(id: &str) -> Pattern {
    Pattern::new()
        .set("id", id)
        .set("width", "8")
        .set("height", "8")
        .set("patternUnits", "userSpaceOnUse")
        .set("patternTransform", "rotate(45)")
        .add(axes::line(0.0, 0.0, 0.0, 8.0, "#5a5a5a", 1.6).set("stroke-opacity", "0.45"))
}

/// The value axis, cm: the support polygon, the CoM and the CoP (at most
/// 8 cm beyond the polygon) with a centimetre to spare,
/// widened to nice ticks.
pub fn value_domain_cm(samples: &[CheckSample]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let (mut poly_lo, mut poly_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in samples {
        for v in [s.support_x_m[0], s.support_x_m[1], s.com_m[0]] {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if s.support_x_m.iter().all(|v| v.is_finite()) {
            poly_lo = poly_lo.min(s.support_x_m[0]);
            poly_hi = poly_hi.max(s.support_x_m[1]);
        }
    }
    for s in samples.iter().filter(|s| s.cop_m[0].is_finite()) {
        let x = s.cop_m[0];
        let x = if poly_lo.is_finite() { x.max(poly_lo - COP_OVERSHOOT_M) } else { x };
        let x = if poly_hi.is_finite() { x.min(poly_hi + COP_OVERSHOOT_M) } else { x };
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (-10.0, 15.0);
    }
    let (lo, hi) = ((lo * 100.0 - 1.0).max(-1e4), (hi * 100.0 + 1.0).min(1e4));
    axes::nice_domain(lo, hi, 8)
}

/// The part of the support polygon's band between `lo` and `hi` (m) over
/// time, as a polygon in px; `None` if it is empty throughout.
fn region_band(samples: &[CheckSample], lo: f64, hi: f64, map: &dyn Fn(f64, f64) -> (f64, f64)) -> Option<Polygon> {
    let mut upper = Vec::with_capacity(samples.len());
    let mut lower = Vec::with_capacity(samples.len());
    let mut any = false;
    for s in samples.iter().filter(|s| s.support_x_m.iter().all(|v| v.is_finite()) && s.time_s.is_finite()) {
        let a = s.support_x_m[0].max(lo);
        let b = s.support_x_m[1].min(hi);
        any |= b > a;
        let b = b.max(a);
        upper.push(map(s.time_s, b));
        lower.push(map(s.time_s, a));
    }
    if !any {
        return None;
    }
    let mut outline = axes::simplify(&upper, SIMPLIFY_PX);
    lower.reverse();
    outline.extend(axes::simplify(&lower, SIMPLIFY_PX));
    let fill = if lo == f64::NEG_INFINITY {
        BACK_FILL
    } else if hi == f64::INFINITY {
        FRONT_FILL
    } else {
        MIDDLE_FILL
    };
    Some(Polygon::new().set("points", axes::points_attr(&outline)).set("fill", fill))
}

/// Names of the regions at the left end of the plot area.
fn region_labels(
    frame: &Frame,
    samples: &[CheckSample],
    regions_m: (f64, f64),
    margin_m: f64,
    map: &dyn Fn(f64, f64) -> (f64, f64),
) -> Group {
    let mut g = Group::new().set("class", "region-labels");
    let Some(first) = samples.first() else { return g };
    let [poly_lo, poly_hi] = first.support_x_m;
    let (back, front) = regions_m;
    for (name, lo, hi) in [
        (format!("Front (> {} cm)", centimetres(front)), front, poly_hi),
        ("Middle".to_string(), back, front),
        (format!("Back (< {} cm)", centimetres(back)), poly_lo, back),
    ] {
        // Inside the band and between the margin lines, where there is room.
        let (lo, hi) = (lo.max(poly_lo + margin_m), hi.min(poly_hi - margin_m));
        let (_, y_hi) = map(first.time_s, hi);
        let (_, y_lo) = map(first.time_s, lo);
        if y_lo - y_hi >= 16.0 && y_hi >= frame.top && y_lo <= frame.bottom() {
            g = g.add(text(frame.left + 8.0, (y_hi + y_lo) / 2.0 + 4.0, &name, 12.0, "start", "#3a3a3a"));
        }
    }
    g
}

/// Time intervals (s) with the hips on the seat: runs of seated samples,
/// each widened by half a sample period on either side (clamped to the
/// samples' span).
pub fn seated_intervals(samples: &[CheckSample], step_s: f64) -> Vec<(f64, f64)> {
    let half = if step_s.is_finite() && step_s > 0.0 { step_s / 2.0 } else { 0.0 };
    let (first, last) = match (samples.first(), samples.last()) {
        (Some(a), Some(b)) => (a.time_s, b.time_s),
        _ => return Vec::new(),
    };
    let out = super::true_intervals(samples.iter().map(|s| (s.time_s, s.seated)));
    out.into_iter().map(|(a, b)| ((a - half).max(first), (b + half).min(last))).collect()
}

/// What a legend entry shows.
enum Swatch {
    Line { colour: &'static str, width: f64, dash: Option<&'static str> },
    FaintLine { colour: &'static str, width: f64 },
    Box { fill: &'static str, opacity: Option<&'static str> },
    Ring,
    Triangle,
}

/// The samples cut into runs of equal `seated`, each run sharing its
/// first sample with the end of the previous one so that lines join.
fn seated_runs(samples: &[CheckSample]) -> Vec<(bool, &[CheckSample])> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=samples.len() {
        if i == samples.len() || samples[i].seated != samples[start].seated {
            // The next run starts at the last sample of this one.
            let end = if i == samples.len() { i } else { i + 1 };
            out.push((samples[start].seated, &samples[start..end]));
            start = i;
        }
    }
    out
}

/// The legend right of the plot area.
fn legend(x: f64, y: f64, report: &crate::stability::StabilityReport) -> Group {
    let (back, front) = report.regions_m;
    let violations = match report.violations.len() {
        0 => "violation (none)".to_string(),
        n => format!("violation ({n}; hover for details)"),
    };
    let mut entries = vec![
        (Swatch::Line { colour: COM_COLOUR, width: 2.4, dash: None }, "CoM x (whole body)".to_string()),
        (Swatch::Line { colour: COP_COLOUR, width: 1.6, dash: None }, "CoP x (ZMP estimate)".to_string()),
        (Swatch::FaintLine { colour: COP_COLOUR, width: 1.6 }, "CoP x, hips on the seat".to_string()),
        (Swatch::Box { fill: FRONT_FILL, opacity: None }, format!("Front region (> {} cm)", centimetres(front))),
        (Swatch::Box { fill: MIDDLE_FILL, opacity: None }, "Middle region".to_string()),
        (Swatch::Box { fill: BACK_FILL, opacity: None }, format!("Back region (< {} cm)", centimetres(back))),
        (Swatch::Box { fill: OUTSIDE_FILL, opacity: None }, "outside the support polygon".to_string()),
        (
            Swatch::Line { colour: "#6f6f6f", width: 1.0, dash: Some("5 4") },
            format!("required margin ({} cm)", centimetres(report.margin_m)),
        ),
        (Swatch::Box { fill: HATCH_FILL, opacity: None }, "hips on the seat".to_string()),
    ];
    if report.seat_off_s.is_some() || report.seat_on_s.is_none() {
        entries.push((Swatch::Line { colour: "#111111", width: 2.0, dash: None }, "seat-off".to_string()));
    }
    if report.seat_on_s.is_some() {
        entries.push((Swatch::Line { colour: "#111111", width: 2.0, dash: Some("6 3") }, "seat-on".to_string()));
    }
    entries.push((Swatch::Ring, "smallest margin off the seat".to_string()));
    entries.push((Swatch::Triangle, violations));
    let mut g = Group::new().set("class", "legend");
    let mut row = y + 10.0;
    for (swatch, label) in entries {
        g = match swatch {
            Swatch::Line { colour, width, dash } => {
                let mut l = axes::line(x, row, x + 22.0, row, colour, width);
                if let Some(d) = dash {
                    l = l.set("stroke-dasharray", d);
                }
                g.add(l)
            }
            Swatch::FaintLine { colour, width } => {
                g.add(axes::line(x, row, x + 22.0, row, colour, width).set("stroke-opacity", "0.45"))
            }
            Swatch::Box { fill, opacity } => {
                let mut b =
                    axes::rect(x, row - 6.0, 22.0, 12.0, fill).set("stroke", "#9a9a9a").set("stroke-width", "0.5");
                if let Some(o) = opacity {
                    b = b.set("fill-opacity", o);
                }
                g.add(b)
            }
            Swatch::Ring => {
                g.add(axes::circle(x + 11.0, row, 5.0, "none").set("stroke", "#111111").set("stroke-width", "1.5"))
            }
            Swatch::Triangle => g.add(
                Polygon::new()
                    .set(
                        "points",
                        axes::points_attr(&[(x + 5.0, row - 6.0), (x + 17.0, row - 6.0), (x + 11.0, row + 5.0)]),
                    )
                    .set("fill", "#c62828"),
            ),
        };
        g = g.add(text(x + 30.0, row + 4.0, &label, 12.0, "start", INK));
        row += 21.0;
    }
    let step = format!("check step {} ms", crate::number::format_g(report.step_s * 1000.0, 6));
    g.add(text(x, row + 8.0, &step, 11.0, "start", MUTED_INK))
}

/// `text` with its first letter upper-case.
fn capitalised(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::Region;

    fn sample(t: f64, seated: bool) -> CheckSample {
        CheckSample {
            time_s: t,
            com_m: [-0.03, 0.0, 0.2],
            hat_com_m: [0.0, 0.3],
            cop_m: [-0.5, 0.0],
            region: Region::Middle,
            margin_m: 0.05,
            support_x_m: [-0.05, 0.11],
            seated,
            head_floor_m: 0.5,
            hip_seat_m: None,
            hip_floor_m: 0.2,
            chair_clearance_m: None,
            floor_clearance_m: 0.03,
            chair_front_x_m: None,
        }
    }

    #[test]
    fn seated_runs_become_intervals() {
        let s: Vec<CheckSample> = [true, true, false, false, true, true, true]
            .iter()
            .enumerate()
            .map(|(i, &b)| sample(i as f64 * 0.01, b))
            .collect();
        let iv = seated_intervals(&s, 0.01);
        assert_eq!(iv.len(), 2);
        assert!((iv[0].0 - 0.0).abs() < 1e-12 && (iv[0].1 - 0.015).abs() < 1e-12, "{iv:?}");
        assert!((iv[1].0 - 0.035).abs() < 1e-12 && (iv[1].1 - 0.06).abs() < 1e-12, "{iv:?}");
        assert!(seated_intervals(&[], 0.01).is_empty());
    }

    #[test]
    fn the_value_axis_holds_polygon_and_com_and_clips_cop_spikes() {
        let s: Vec<CheckSample> = (0..10).map(|i| sample(f64::from(i) * 0.01, false)).collect();
        let (lo, hi) = value_domain_cm(&s);
        // Polygon -5..11 cm, CoM -3 cm, CoP at -50 cm clipped to -5 - 8 = -13 cm, plus 1 cm.
        assert!(lo <= -14.0 && lo > -20.0, "{lo}");
        assert!((12.0..=15.0).contains(&hi), "{hi}");
        assert_eq!(value_domain_cm(&[]), (-10.0, 15.0));
    }

    #[test]
    fn seated_runs_join_at_their_ends() {
        let s: Vec<CheckSample> =
            [true, true, false, false, false].iter().enumerate().map(|(i, &b)| sample(i as f64, b)).collect();
        let runs = seated_runs(&s);
        assert_eq!(runs.len(), 2);
        assert!(runs[0].0 && !runs[1].0);
        assert_eq!(runs[0].1.len(), 3, "the seated run reaches the first unseated sample");
        assert_eq!(runs[1].1.len(), 3);
        assert_eq!(runs[1].1[0].time_s, 2.0);
        assert!(seated_runs(&[]).is_empty());
    }

    #[test]
    fn capitalising_leaves_the_rest() {
        assert_eq!(capitalised("upright with the CoP"), "Upright with the CoP");
        assert_eq!(capitalised(""), "");
    }
}
