//! Pictures of a motion, as SVG: the joint curves, the balance over time and
//! a side view of NAO at a few instants (`docs/plots.md`).
//!
//! Every picture is a pure function of a [`PlotData`]: the timeline, the
//! stability report of that timeline on a robot, and (when the motion was
//! compiled) the plan's phases. The bytes are deterministic: numbers go
//! through [`crate::number`], elements are written in a fixed order (the
//! `svg` crate sorts attributes), and nothing depends on the clock.
//!
//! Layout units are SVG user units, px at 100 % zoom; every picture is
//! [`WIDTH`] px wide.

pub mod axes;
pub mod balance;
pub mod curves;
pub mod figure;
mod html;
pub mod simulation;
pub mod sweep;

use svg::Document;
use svg::node::element::{Group, Rectangle};

use crate::compile::Compiled;
use crate::robot::Robot;
use crate::stability::StabilityReport;
use crate::stages::phase_plan::PhaseSpan;
use crate::timeline::Timeline;
use axes::{FONT_FAMILY, INK, MUTED_INK, px, text};

pub use html::html;
pub use simulation::{simulation, simulation_svg};

/// Width of every picture, px.
pub const WIDTH: f64 = 1200.0;

/// One phase of a plan on the time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// The plan's name for it, e.g. `com-transfer`.
    pub name: String,
    /// Seconds from the start of the motion.
    pub start_s: f64,
    /// Seconds from the start of the motion.
    pub end_s: f64,
}

impl From<&PhaseSpan> for Phase {
    fn from(span: &PhaseSpan) -> Phase {
        Phase { name: span.name.to_string(), start_s: span.start_s, end_s: span.end_s }
    }
}

/// Everything a picture shows.
#[derive(Debug, Clone)]
pub struct PlotData<'a> {
    /// The robot the motion was checked on (its kinematics draw the figures).
    pub robot: &'a Robot,
    pub timeline: &'a Timeline,
    /// The stability check of `timeline` on `robot`.
    pub report: &'a StabilityReport,
    /// The plan's phases in time order; empty when unknown (a motion read
    /// from a file).
    pub phases: Vec<Phase>,
    /// What the motion is, one line (e.g. `stand up from a chair 11 cm high`).
    pub title: String,
}

impl<'a> PlotData<'a> {
    /// A motion without a plan.
    pub fn new(robot: &'a Robot, timeline: &'a Timeline, report: &'a StabilityReport, title: &str) -> PlotData<'a> {
        PlotData { robot, timeline, report, phases: Vec::new(), title: title.to_string() }
    }

    /// A compiled motion, with its phases, checked on `robot` (the
    /// request's robot).
    pub fn compiled(robot: &'a Robot, compiled: &'a Compiled, title: &str) -> PlotData<'a> {
        PlotData {
            robot,
            timeline: &compiled.timeline,
            report: &compiled.check,
            phases: compiled.phase_plan.phases.iter().map(Phase::from).collect(),
            title: title.to_string(),
        }
    }

    /// The time axis every chart shares, s: from 0 (or an earlier key) to
    /// the end of the motion, its check and its plan; at least 0.1 s long.
    pub fn time_domain(&self) -> (f64, f64) {
        let finite = |v: f64| if v.is_finite() { Some(v) } else { None };
        let keys = self.timeline.curves.iter().filter(|c| !c.muted).flat_map(|c| c.keys.iter());
        let first_key = keys.clone().filter_map(|k| finite(k.time_s)).fold(0.0, f64::min);
        let last_key = keys.filter_map(|k| finite(k.time_s)).fold(0.0, f64::max);
        let plan_end = self.phases.iter().filter_map(|p| finite(p.end_s)).fold(0.0, f64::max);
        let end = last_key.max(plan_end).max(finite(self.report.duration_s).unwrap_or(0.0));
        let start = first_key.max(-1e6);
        let end = end.min(1e6);
        if end - start < 0.1 { (start, start + 0.1) } else { (start, end) }
    }
}

/// Which picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// All three, stacked.
    All,
    /// The joint curves.
    Curves,
    /// CoM and CoP against the support polygon.
    Balance,
    /// The side view of NAO at several instants.
    Figure,
}

/// How a picture is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    /// One SVG document.
    Svg,
    /// One self-contained HTML page with a summary table.
    Html,
}

/// A picture's content before it is placed: a group drawn from (0, 0) and
/// [`WIDTH`] px wide, and its height, px.
pub(crate) struct Panel {
    pub group: Group,
    pub height: f64,
}

/// The joint-curves picture as a standalone SVG document.
pub fn joint_curves(data: &PlotData<'_>) -> Document {
    document(vec![curves::panel(data)])
}

/// The balance picture as a standalone SVG document.
pub fn balance(data: &PlotData<'_>) -> Document {
    document(vec![balance::panel(data)])
}

/// The stick-figure picture as a standalone SVG document.
pub fn stick_figure(data: &PlotData<'_>) -> Document {
    document(vec![figure::panel(data)])
}

/// All three pictures in one SVG document, under a title line.
pub fn stacked(data: &PlotData<'_>) -> Document {
    document(vec![header(data), curves::panel(data), balance::panel(data), figure::panel(data)])
}

/// The view as an SVG document.
pub fn view_document(data: &PlotData<'_>, view: View) -> Document {
    match view {
        View::All => stacked(data),
        View::Curves => joint_curves(data),
        View::Balance => balance(data),
        View::Figure => stick_figure(data),
    }
}

/// The SVG text of a view, ending with a newline.
pub fn svg(data: &PlotData<'_>, view: View) -> String {
    let mut text = view_document(data, view).to_string();
    text.push('\n');
    text
}

/// The view in `format`, as the text of a file.
pub fn render(data: &PlotData<'_>, view: View, format: PlotFormat) -> String {
    match format {
        PlotFormat::Svg => svg(data, view),
        PlotFormat::Html => html(data, view),
    }
}

/// The panels stacked top to bottom on a white page.
fn document(panels: Vec<Panel>) -> Document {
    let height: f64 = panels.iter().map(|p| p.height).sum();
    let mut doc = Document::new()
        .set("width", px(WIDTH))
        .set("height", px(height))
        .set("viewBox", format!("0 0 {} {}", px(WIDTH), px(height)))
        .set("font-family", FONT_FAMILY)
        .add(Rectangle::new().set("width", "100%").set("height", "100%").set("fill", "#ffffff"));
    let mut y = 0.0;
    for panel in panels {
        let group =
            if y == 0.0 { panel.group } else { panel.group.set("transform", format!("translate(0,{})", px(y))) };
        doc = doc.add(group);
        y += panel.height;
    }
    doc
}

/// The title line of the stacked picture.
fn header(data: &PlotData<'_>) -> Panel {
    header_panel(
        &format!("stsc: {}", data.title),
        &format!("robot `{}`, {}", data.robot.name, summary_line(data.report)),
    )
}

/// A picture's header: a bold title and a muted line under it.
pub(crate) fn header_panel(title: &str, subtitle: &str) -> Panel {
    let g = Group::new()
        .set("class", "panel")
        .set("data-panel", "header")
        .add(text(20.0, 32.0, title, 20.0, "start", INK).set("font-weight", "bold"))
        .add(text(20.0, 54.0, subtitle, 13.0, "start", MUTED_INK));
    Panel { group: g, height: 66.0 }
}

/// Verdict, seat-off and duration in a few words.
pub(crate) fn summary_line(report: &StabilityReport) -> String {
    let seat_off = match report.seat_off_s {
        Some(t) => format!("seat-off at {} s", seconds(t)),
        None => "no seat-off".to_string(),
    };
    format!("verdict `{}`, {seat_off}, {} s long", report.verdict.name(), seconds(report.duration_s))
}

/// Seconds with two decimals, for labels.
pub(crate) fn seconds(t: f64) -> String {
    crate::number::format_fixed(t, 2)
}

/// Centimetres with one decimal, from metres, for labels.
pub(crate) fn centimetres(m: f64) -> String {
    crate::number::format_fixed(m * 100.0, 1)
}

/// Millimetres with one decimal, from metres, for labels.
pub(crate) fn millimetres(m: f64) -> String {
    crate::number::format_fixed(m * 1000.0, 1)
}

/// A panel's title (bold) and subtitle lines, from the top of the panel;
/// returns the group and the y below them, px.
pub(crate) fn titles(title: &str, subtitle: &[String]) -> (Group, f64) {
    let mut g = Group::new().add(text(20.0, 28.0, title, 17.0, "start", INK).set("font-weight", "bold"));
    let mut y = 28.0;
    for line in subtitle {
        y += 18.0;
        g = g.add(text(20.0, y, line, 13.0, "start", MUTED_INK));
    }
    (g, y + 12.0)
}

/// Shaded bands and names for the plan's phases over a chart's plot area.
pub(crate) fn phase_bands(frame: &axes::Frame, time: &axes::Scale, phases: &[Phase], names: bool) -> Group {
    const FILLS: [&str; 2] = ["#f1f5fb", "#fbf7ef"];
    let mut g = Group::new().set("class", "phases");
    for (i, p) in phases.iter().enumerate() {
        let (a, b) = (time.map(p.start_s).max(frame.left), time.map(p.end_s).min(frame.right()));
        if !(a.is_finite() && b.is_finite()) || b <= a {
            continue;
        }
        g = g.add(
            axes::rect(a, frame.top, b - a, frame.height, FILLS[i % 2])
                .set("class", "phase")
                .set("data-phase", p.name.clone()),
        );
        if names {
            if let Some(size) = [11.0, 10.0, 9.0].into_iter().find(|&s| axes::text_width(&p.name, s) + 4.0 <= b - a) {
                g = g.add(text((a + b) / 2.0, frame.top + 13.0, &p.name, size, "middle", "#7a7a7a"));
            }
        }
    }
    // Boundaries on top of the fills, once each.
    let mut last: Option<f64> = None;
    for p in phases {
        for t in [p.start_s, p.end_s] {
            let x = time.map(t);
            if x.is_finite() && x >= frame.left - 0.01 && x <= frame.right() + 0.01 && last != Some(t) {
                g = g.add(
                    axes::line(x, frame.top, x, frame.bottom(), "#b9c2cf", 1.0)
                        .set("stroke-dasharray", "4 3")
                        .set("class", "phase-boundary"),
                );
            }
            last = Some(t);
        }
    }
    g
}

/// The time intervals (s) over which `flags` holds: from the first to the
/// last time of each run of `(time, true)` pairs.
pub(crate) fn true_intervals(flags: impl IntoIterator<Item = (f64, bool)>) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    let mut prev: Option<f64> = None;
    for (t, on) in flags {
        match (on, start) {
            (true, None) => start = Some(t),
            (false, Some(a)) => {
                out.push((a, prev.unwrap_or(a)));
                start = None;
            }
            _ => {}
        }
        prev = Some(t);
    }
    if let (Some(a), Some(b)) = (start, prev) {
        out.push((a, b));
    }
    out
}

/// The HTML/XML-escaped form of `text` (`&`, `<`, `>`, `"`, `'`).
pub(crate) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::{CheckOptions, check};
    use crate::timeline::{Curve, CurveUnit, Handle, Interpolation, Key};

    fn key(t: f64, v: f64) -> Key {
        Key {
            time_s: t,
            value: v,
            left: Handle::flat(Interpolation::Linear, 0.0),
            right: Handle::flat(Interpolation::Linear, 0.0),
        }
    }

    #[test]
    fn the_time_axis_covers_keys_plan_and_check() {
        let robot = Robot::nao_v5();
        let curve = |keys| Curve { joint: "HeadYaw".into(), unit: CurveUnit::Radian, muted: false, keys };
        let timeline = Timeline { fps: 25, start_frame: 0, curves: vec![curve(vec![key(0.5, 0.0), key(2.0, 0.3)])] };
        let report = check(&robot, &timeline, &CheckOptions::default());
        let mut data = PlotData::new(&robot, &timeline, &report, "t");
        assert_eq!(data.time_domain(), (0.0, 2.0));
        data.phases = vec![Phase { name: "a".into(), start_s: 0.5, end_s: 3.0 }];
        assert_eq!(data.time_domain(), (0.0, 3.0));
        let empty = Timeline { fps: 25, start_frame: 0, curves: vec![] };
        let report = check(&robot, &empty, &CheckOptions::default());
        let data = PlotData::new(&robot, &empty, &report, "t");
        assert_eq!(data.time_domain(), (0.0, 0.1), "an empty motion still gets an axis");
    }

    #[test]
    fn escaping_covers_markup_characters() {
        assert_eq!(escape(r#"<a href="x">&'"#), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    }
}
