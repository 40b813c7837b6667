//! The simulation picture (`stsc simulate --plot`): what the rigid-body
//! NAO did, against what the kinematic check predicted for the same
//! timeline.
//!
//! Two charts share the time axis (timeline time; the settling before the
//! motion is negative):
//! * **balance**: CoM x and CoP x relative to the feet, simulated (solid)
//!   and predicted by the check (dashed), over the sole's extent; grey while
//!   the simulated hips rest on the seat; the simulated seat-off (black) and
//!   the check's (dashed), and the fall, if any (red);
//! * **heights**: hip axes and head top above the floor, simulated and
//!   predicted, with the seat surface.

use svg::Document;
use svg::node::element::{ClipPath, Definitions, Group, Polyline};

use super::axes::{self, Axis, Frame, INK, text};
use super::balance::{COM_COLOUR, COP_COLOUR, MIDDLE_FILL, OUTSIDE_FILL};
use super::{Panel, PlotData, WIDTH, centimetres, document, header_panel, seconds, titles};
use crate::simulate::SimReport;

/// Plot area height of each chart, px.
const PLOT_HEIGHT: f64 = 260.0;
/// Space for the legend right of the plot area, px.
const LEGEND_WIDTH: f64 = 250.0;
/// How far, px, a simplified line may stray from the samples.
const SIMPLIFY_PX: f64 = 0.1;
/// The CoP is drawn at most this far beyond the soles, m (contact forces
/// spike at impacts).
const COP_OVERSHOOT_M: f64 = 0.08;
/// Hip height colour.
const HIP_COLOUR: &str = "#2a7f62";
/// Head top colour.
const HEAD_COLOUR: &str = "#7b3294";
/// The fall marker.
const FALL_COLOUR: &str = "#c62828";
/// Shading while the simulated hips rest on the seat.
const SEATED_FILL: &str = "#d6d6d6";

/// A point of a chart, px.
type Point = (f64, f64);

/// How a line is drawn: colour, width px (0 in a legend: a filled swatch
/// for an area) and dash pattern.
#[derive(Debug, Clone, Copy)]
struct Style {
    colour: &'static str,
    width: f64,
    dash: Option<&'static str>,
}

const fn simulated(colour: &'static str) -> Style {
    Style { colour, width: 2.4, dash: None }
}

const fn predicted(colour: &'static str) -> Style {
    Style { colour, width: 1.4, dash: Some("5 4") }
}

const fn area(colour: &'static str) -> Style {
    Style { colour, width: 0.0, dash: None }
}

/// The picture: a title line, the balance chart and the heights chart.
/// `data` holds the timeline and its kinematic check; `sim` the simulation
/// of that timeline.
pub fn simulation(data: &PlotData<'_>, sim: &SimReport) -> Document {
    let time = time_domain(data, sim);
    document(vec![header(data, sim), balance(data, sim, time), heights(data, sim, time)])
}

/// The SVG text of [`simulation`], ending with a newline.
pub fn simulation_svg(data: &PlotData<'_>, sim: &SimReport) -> String {
    let mut text = simulation(data, sim).to_string();
    text.push('\n');
    text
}

/// From the first simulated sample (settling included) to the later of the
/// simulation's and the check's ends.
fn time_domain(data: &PlotData<'_>, sim: &SimReport) -> (f64, f64) {
    let (first, last) = data.time_domain();
    let start = sim.samples.first().map_or(first, |s| s.time_s.min(first));
    let end = sim.samples.last().map_or(last, |s| s.time_s.max(last));
    if end - start < 0.1 { (start, start + 0.1) } else { (start, end) }
}

fn header(data: &PlotData<'_>, sim: &SimReport) -> Panel {
    header_panel(
        &format!("stsc simulate: {}", data.title),
        &format!(
            "simulated: `{}` ({}); kinematic check: `{}`",
            sim.verdict.name(),
            sim.reason,
            data.report.verdict.name()
        ),
    )
}

/// A chart's frame, axes and clip path; returns the group, the frame, the
/// axes and the clip path's URL.
fn chart(
    id: &str,
    title: &str,
    subtitle: &str,
    time: (f64, f64),
    values: (f64, f64),
    value_label: &str,
) -> (Group, Frame, Axis, Axis, String) {
    let lines = axes::wrap(subtitle, 13.0, WIDTH - 40.0);
    let (head, top) = titles(title, &lines);
    let frame = Frame { left: 84.0, top: top + 12.0, width: WIDTH - 84.0 - LEGEND_WIDTH, height: PLOT_HEIGHT };
    let t_axis = Axis::new(time, (frame.left, frame.right()), 12);
    let v_axis = Axis::new(axes::nice_domain(values.0, values.1, 8), (frame.bottom(), frame.top), 8);
    let clip_id = format!("{id}-plot-area");
    let g = Group::new()
        .set("class", "panel")
        .set("data-panel", id.to_string())
        .add(head)
        .add(Definitions::new().add(ClipPath::new().set("id", clip_id.clone()).add(axes::rect(
            frame.left,
            frame.top,
            frame.width,
            frame.height,
            "#000000",
        ))))
        .add(axes::x_axis(&frame, &t_axis, Some("time (s)")))
        .add(axes::y_axis(&frame, &v_axis, Some(value_label), 56.0));
    (g, frame, t_axis, v_axis, format!("url(#{clip_id})"))
}

/// Grey over the chart while the simulated hips rest on the seat.
fn seated_shading(frame: &Frame, t_axis: &Axis, sim: &SimReport) -> Group {
    let mut g = Group::new();
    for (a, b) in super::true_intervals(sim.samples.iter().map(|s| (s.time_s, s.on_seat))) {
        let (x0, x1) = (t_axis.scale.map(a), t_axis.scale.map(b));
        g = g.add(
            axes::rect(x0, frame.top, x1 - x0, frame.height, SEATED_FILL)
                .set("fill-opacity", "0.6")
                .set("class", "seated"),
        );
    }
    g
}

/// `points` (px) as simplified polylines of `class`, broken where a point
/// is not finite.
fn lines(points: Vec<(f64, f64)>, style: Style, class: &str) -> Vec<Polyline> {
    axes::finite_runs(points)
        .into_iter()
        .map(|run| {
            let simplified = axes::simplify(&run, SIMPLIFY_PX);
            let mut l = axes::polyline(&simplified, style.colour, style.width).set("class", class.to_string());
            if let Some(d) = style.dash {
                l = l.set("stroke-dasharray", d.to_string());
            }
            l
        })
        .collect()
}

/// A vertical line at time `t` with a label near the top, if `t` is on the
/// chart.
fn time_mark(
    frame: &Frame,
    t_axis: &Axis,
    t: f64,
    label: &str,
    colour: &str,
    dash: Option<&str>,
    class: &str,
) -> Group {
    let x = t_axis.scale.map(t);
    let mut g = Group::new();
    if !x.is_finite() || x < frame.left || x > frame.right() {
        return g;
    }
    let mut l = axes::line(x, frame.top, x, frame.bottom(), colour, 2.0)
        .set("class", class.to_string())
        .set("data-time-s", crate::number::format_g(t, 6));
    if let Some(d) = dash {
        l = l.set("stroke-dasharray", d.to_string());
    }
    g = g.add(l);
    let (tx, anchor) =
        if x + axes::text_width(label, 12.0) + 8.0 < frame.right() { (x + 5.0, "start") } else { (x - 5.0, "end") };
    g.add(text(tx, frame.top + 16.0, label, 12.0, anchor, colour).set("font-weight", "bold"))
}

/// The legend, a row per line style or area.
fn legend(x: f64, y: f64, rows: &[(Style, &str)]) -> Group {
    let mut g = Group::new().set("class", "legend");
    let mut row = y + 10.0;
    for (style, label) in rows {
        let width = if style.width > 0.0 { style.width } else { 10.0 };
        let mut l = axes::line(x, row, x + 22.0, row, style.colour, width);
        if let Some(d) = style.dash {
            l = l.set("stroke-dasharray", d.to_string());
        }
        g = g.add(l).add(text(x + 30.0, row + 4.0, label, 12.0, "start", INK));
        row += 21.0;
    }
    g
}

fn balance(data: &PlotData<'_>, sim: &SimReport, time: (f64, f64)) -> Panel {
    let check = &data.report.samples;
    let support = check.first().map(|s| s.support_x_m);
    let (back, front) = support.map_or((-COP_OVERSHOOT_M, COP_OVERSHOOT_M), |s| (s[0], s[1]));
    let cop_clip = |x: f64| x.clamp(back - COP_OVERSHOOT_M, front + COP_OVERSHOOT_M);
    let values_m = sim
        .samples
        .iter()
        .flat_map(|s| [Some(s.com_x_feet_m), s.cop_x_feet_m.map(cop_clip)])
        .chain(check.iter().flat_map(|s| [Some(s.com_m[0]), Some(cop_clip(s.cop_m[0]))]))
        .flatten()
        .chain([back, front])
        .filter(|v| v.is_finite());
    let (lo, hi) = values_m.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let subtitle = format!(
        "CoM x and CoP x, cm in front of the ankles: the simulation's (solid, CoP from the soles' floor contacts) and \
         the kinematic check's prediction (dashed, ZMP estimate), over the sole (x in [{}, {}] cm).",
        centimetres(back),
        centimetres(front)
    );
    let (mut g, frame, t_axis, v_axis, clip) = chart(
        "sim-balance",
        "Balance in the simulation",
        &subtitle,
        time,
        (lo * 100.0, hi * 100.0),
        "x in front of the ankles (cm)",
    );
    let map = |t: f64, x_m: f64| (t_axis.scale.map(t), v_axis.scale.map(x_m * 100.0));

    let mut plot = Group::new().set("clip-path", clip);
    plot = plot.add(axes::rect(frame.left, frame.top, frame.width, frame.height, OUTSIDE_FILL));
    let (y_front, y_back) = (v_axis.scale.map(front * 100.0), v_axis.scale.map(back * 100.0));
    plot = plot.add(axes::rect(frame.left, y_front, frame.width, y_back - y_front, MIDDLE_FILL).set("class", "sole"));
    plot = plot.add(seated_shading(&frame, &t_axis, sim));
    let predicted_com = check.iter().map(|s| map(s.time_s, s.com_m[0])).collect();
    let predicted_cop = check.iter().map(|s| map(s.time_s, cop_clip(s.cop_m[0]))).collect();
    let sim_com = sim.samples.iter().map(|s| map(s.time_s, s.com_x_feet_m)).collect();
    // Gaps where the soles carry no weight.
    let sim_cop = sim.samples.iter().map(|s| map(s.time_s, s.cop_x_feet_m.map_or(f64::NAN, cop_clip))).collect();
    let sim_cop_style = Style { width: 1.6, ..simulated(COP_COLOUR) };
    for l in lines(predicted_cop, predicted(COP_COLOUR), "predicted-cop-x")
        .into_iter()
        .chain(lines(predicted_com, predicted(COM_COLOUR), "predicted-com-x"))
        .chain(lines(sim_cop, sim_cop_style, "sim-cop-x"))
        .chain(lines(sim_com, simulated(COM_COLOUR), "sim-com-x"))
    {
        plot = plot.add(l);
    }
    g = g.add(plot).add(frame.outline());
    g = g.add(marks(&frame, &t_axis, data, sim));
    let rows = [
        (simulated(COM_COLOUR), "CoM x, simulated"),
        (sim_cop_style, "CoP x, simulated"),
        (predicted(COM_COLOUR), "CoM x, kinematic check"),
        (predicted(COP_COLOUR), "CoP x (ZMP), kinematic check"),
        (area(MIDDLE_FILL), "under the sole"),
        (area(SEATED_FILL), "hips on the seat (simulated)"),
    ];
    g = g.add(legend(frame.right() + 20.0, frame.top, &rows));
    Panel { group: g, height: frame.bottom() + 52.0 }
}

/// Seat-off (simulated and predicted) and fall marks over a chart.
fn marks(frame: &Frame, t_axis: &Axis, data: &PlotData<'_>, sim: &SimReport) -> Group {
    let mut g = Group::new().set("class", "marks");
    if let Some(t) = data.report.seat_off_s {
        g = g.add(time_mark(frame, t_axis, t, "", "#6b6b6b", Some("6 3"), "predicted-seat-off"));
    }
    if let Some(t) = sim.seat_off_s {
        g = g.add(time_mark(frame, t_axis, t, &format!("seat-off {} s", seconds(t)), "#111111", None, "seat-off"));
    }
    if let Some(fall) = &sim.fall {
        let label = format!("fell {} at {} s", fall.direction.name(), seconds(fall.time_s));
        g = g.add(time_mark(frame, t_axis, fall.time_s, &label, FALL_COLOUR, None, "fall"));
    }
    g
}

fn heights(data: &PlotData<'_>, sim: &SimReport, time: (f64, f64)) -> Panel {
    let check = &data.report.samples;
    let seat_m = sim.chair.map(|c| c.chair.height_m).or(data.report.chair_height_m);
    let values_m = sim
        .samples
        .iter()
        .flat_map(|s| [s.hip_m[2], s.head_top_z_m])
        .chain(check.iter().flat_map(|s| [s.hip_floor_m, s.head_floor_m]))
        .chain(seat_m)
        .chain([0.0])
        .filter(|v| v.is_finite());
    let (lo, hi) = values_m.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let subtitle = "Hip axes and head top above the floor, cm: simulated (solid) and as the kinematic check predicts \
                    them with the feet flat on the floor (dashed).";
    let (mut g, frame, t_axis, v_axis, clip) = chart(
        "sim-heights",
        "Heights in the simulation",
        subtitle,
        time,
        (lo * 100.0, hi * 100.0),
        "height above the floor (cm)",
    );
    let map = |t: f64, z_m: f64| (t_axis.scale.map(t), v_axis.scale.map(z_m * 100.0));
    let mut plot = Group::new().set("clip-path", clip);
    plot = plot.add(seated_shading(&frame, &t_axis, sim));
    if let Some(seat) = seat_m {
        let y = v_axis.scale.map(seat * 100.0);
        plot = plot.add(axes::line(frame.left, y, frame.right(), y, "#8d6e63", 2.0).set("class", "seat"));
        plot = plot.add(text(
            frame.left + 6.0,
            y - 5.0,
            &format!("seat {} cm", centimetres(seat)),
            12.0,
            "start",
            "#8d6e63",
        ));
    }
    let series: [(Vec<Point>, Style, &str); 4] = [
        (check.iter().map(|s| map(s.time_s, s.hip_floor_m)).collect(), predicted(HIP_COLOUR), "predicted-hip"),
        (check.iter().map(|s| map(s.time_s, s.head_floor_m)).collect(), predicted(HEAD_COLOUR), "predicted-head"),
        (sim.samples.iter().map(|s| map(s.time_s, s.hip_m[2])).collect(), simulated(HIP_COLOUR), "sim-hip"),
        (sim.samples.iter().map(|s| map(s.time_s, s.head_top_z_m)).collect(), simulated(HEAD_COLOUR), "sim-head"),
    ];
    for (points, style, class) in series {
        for l in lines(points, style, class) {
            plot = plot.add(l);
        }
    }
    g = g.add(plot).add(frame.outline());
    g = g.add(marks(&frame, &t_axis, data, sim));
    let rows = [
        (simulated(HIP_COLOUR), "hip axes, simulated"),
        (simulated(HEAD_COLOUR), "head top, simulated"),
        (predicted(HIP_COLOUR), "hip axes, kinematic check"),
        (predicted(HEAD_COLOUR), "head top, kinematic check"),
        (Style { colour: "#111111", width: 2.0, dash: None }, "seat-off, simulated"),
        (Style { colour: "#6b6b6b", width: 2.0, dash: Some("6 3") }, "seat-off, kinematic check"),
    ];
    g = g.add(legend(frame.right() + 20.0, frame.top, &rows));
    Panel { group: g, height: frame.bottom() + 52.0 }
}
