//! One self-contained HTML page: a summary table of the check and the
//! pictures as inline SVG. Inline CSS, no scripts, no external resources;
//! well-formed XML as well as HTML.

use super::{PlotData, View, balance, centimetres, escape, joint_curves, millimetres, seconds, stick_figure};
use crate::stability::StabilityReport;

const CSS: &str = "\
body { font-family: 'DejaVu Sans', Verdana, Arial, Helvetica, sans-serif; color: #222222; background: #f6f6f6; \
margin: 0; padding: 24px; }
main { max-width: 1220px; margin: 0 auto; }
h1 { font-size: 22px; margin: 0 0 4px 0; }
p.sub { color: #555555; margin: 0 0 16px 0; font-size: 14px; }
table.summary { border-collapse: collapse; background: #ffffff; margin: 0 0 20px 0; font-size: 14px; }
table.summary th, table.summary td { border: 1px solid #d0d0d0; padding: 6px 10px; text-align: left; \
vertical-align: top; }
table.summary th { background: #eef1f5; font-weight: bold; white-space: nowrap; }
td.verdict-stands { color: #1b6e2a; font-weight: bold; }
td.verdict-halfway, td.verdict-seated { color: #8a5a00; font-weight: bold; }
td.verdict-infeasible { color: #b00020; font-weight: bold; }
ul.violations { margin: 0; padding-left: 18px; }
figure { margin: 0 0 20px 0; background: #ffffff; border: 1px solid #d0d0d0; }
figure svg { display: block; width: 100%; height: auto; }
";

/// The page for `view` (all three pictures for [`View::All`]).
pub fn html(data: &PlotData<'_>, view: View) -> String {
    let mut out = String::new();
    // Well-formed XML too (XHTML syntax), so that XML tools can read it.
    out.push_str("<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n");
    out.push_str("<meta charset=\"utf-8\"/>\n");
    out.push_str(&format!("<title>stsc: {}</title>\n", escape(&data.title)));
    out.push_str("<style>\n");
    out.push_str(CSS);
    out.push_str("</style>\n</head>\n<body>\n<main>\n");
    out.push_str(&format!("<h1>stsc: {}</h1>\n", escape(&data.title)));
    out.push_str(&format!(
        "<p class=\"sub\">Checked on robot <code>{}</code>, {} curves, {} s.</p>\n",
        escape(&data.robot.name),
        data.timeline.curves.len(),
        seconds(data.timeline.duration_s())
    ));
    out.push_str(&summary_table(data.report));
    let pictures = match view {
        View::All => vec![("curves", joint_curves(data)), ("balance", balance(data)), ("figure", stick_figure(data))],
        View::Curves => vec![("curves", joint_curves(data))],
        View::Balance => vec![("balance", balance(data))],
        View::Figure => vec![("figure", stick_figure(data))],
    };
    for (name, doc) in pictures {
        out.push_str(&format!("<figure id=\"{name}\">\n"));
        out.push_str(&doc.to_string());
        out.push_str("\n</figure>\n");
    }
    out.push_str("</main>\n</body>\n</html>\n");
    out
}

/// The check in a table: verdict, reason, seat-off, margins, violations.
fn summary_table(report: &StabilityReport) -> String {
    let mut rows: Vec<(&str, String, Option<String>)> = Vec::new();
    let verdict = report.verdict.name();
    rows.push(("Verdict", escape(verdict), Some(format!("verdict-{verdict}"))));
    rows.push(("Why", escape(&report.reason), None));
    let chair = crate::stability::chair_words(report, &|cm| centimetres(cm / 100.0)).unwrap_or_else(|| "none".into());
    rows.push(("Chair", chair, None));
    rows.push(("Duration", format!("{} s", seconds(report.duration_s)), None));
    rows.push(("Seat-off", report.seat_off_s.map_or("none".to_string(), |t| format!("{} s", seconds(t))), None));
    if let Some(t) = report.seat_on_s {
        rows.push(("Seat-on", format!("{} s", seconds(t)), None));
    }
    let margin = match (report.min_margin_unseated_m, report.min_margin_unseated_s) {
        (Some(m), Some(t)) => {
            format!("{} mm at {} s (required: {} mm)", millimetres(m), seconds(t), millimetres(report.margin_m))
        }
        _ => "the hips never leave the seat".to_string(),
    };
    rows.push(("Min margin off the seat", margin, None));
    rows.push((
        "Worst region off the seat",
        report.worst_region_unseated.map_or("none".to_string(), |r| escape(r.name())),
        None,
    ));
    rows.push((
        "Final CoP",
        format!("{} mm from the ankles, {}", millimetres(report.final_cop_x_m), escape(report.final_region.name())),
        None,
    ));
    let violations = if report.violations.is_empty() {
        "none".to_string()
    } else {
        let items: String = report.violations.iter().map(|v| format!("<li>{}</li>", escape(&v.message))).collect();
        format!("{}<ul class=\"violations\">{items}</ul>", report.violations.len())
    };
    rows.push(("Violations", violations, None));
    let mut out = String::from("<table class=\"summary\">\n");
    for (name, value, class) in rows {
        let class = class.map_or(String::new(), |c| format!(" class=\"{c}\""));
        out.push_str(&format!("<tr><th>{name}</th><td{class}>{value}</td></tr>\n"));
    }
    out.push_str("</table>\n");
    out
}
