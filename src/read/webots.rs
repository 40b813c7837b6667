//! Webots `.motion` reader (formats.md §6.1).
//!
//! A `.motion` file is comma-separated text: a header naming the joints,
//! then one line per pose, `time,poseName,v1,...,vN`, with the time as
//! `[[MM:]SS:]mmm` (whole milliseconds, strictly increasing) and one value
//! per joint in radians, or `*` where the joint is undefined. Both layouts
//! are read:
//!
//! * current: `#WEBOTS_MOTION,V1.0,J1,...,JN` on the first line;
//! * old (2012-era copies): `#WEBOTS_MOTION,V1.0` alone, the joint names on
//!   the second line, usually with CRLF line endings.
//!
//! LF, CRLF and bare CR line endings are accepted; spaces around tokens are
//! ignored. As in Webots' own parser, the first empty line ends the poses
//! (later lines are ignored, with a warning if they hold anything).
//!
//! Webots plays a motion by linear interpolation between poses. The
//! [`Timeline`] built here plays the same way under [`Curve::evaluate`]:
//! each joint gets a key at every pose where it is defined, with
//! [`Interpolation::Linear`] handles (dt one third of the neighbouring
//! interval, dv 0; ALMath ignores linear handles' offsets, and the segment
//! is then the straight line between the two keys). Before its first key
//! and after its last a curve holds its value, as Webots holds the first
//! and last poses.
//!
//! Known gap: `*` makes Webots leave the joint undriven during the adjacent
//! segments; the timeline instead interpolates across the undefined poses
//! (a warning says where).

use crate::error::{Error, Location};
use crate::read::{InputFormat, Item, ReadMotion};
use crate::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

/// The most values (poses times joints) read from one file.
pub const MAX_VALUES: usize = 10_000_000;

/// Frame rates tried after 25 fps; 1000 fits any whole-millisecond time.
const OTHER_FPS: [u32; 14] = [10, 12, 15, 20, 24, 30, 50, 60, 100, 125, 200, 250, 500, 1000];

/// Reads a Webots `.motion` file; `origin` names it in messages.
pub fn read(text: &str, origin: &str) -> Result<ReadMotion, Error> {
    let body = text.strip_prefix('\u{feff}').unwrap_or(text);
    let base = text.len() - body.len();
    let err = |offset: usize, message: String| Error::invalid(Location::from_offset(origin, text, offset), message);

    let mut lines = Lines { text: body, pos: 0 };
    let Some((line_at, header)) = lines.next() else {
        return Err(Error::invalid(Location::file(origin), "the file is empty; expected `#WEBOTS_MOTION,V1.0,...`"));
    };
    let mut tokens = split(header, base + line_at);
    let magic = tokens.first().map(|t| t.1).unwrap_or("");
    if magic != "#WEBOTS_MOTION" {
        return Err(err(
            base + line_at,
            format!("expected `#WEBOTS_MOTION` to start a Webots motion file, found {}", describe(magic)),
        ));
    }
    match tokens.get(1) {
        Some((_, "V1.0")) => {}
        Some(&(at, version)) => {
            return Err(err(
                at,
                format!("expected version `V1.0` after `#WEBOTS_MOTION`, found {}", describe(version)),
            ));
        }
        None => {
            return Err(err(
                base + line_at + header.len(),
                "expected `,V1.0` after `#WEBOTS_MOTION`, found the end of the line".into(),
            ));
        }
    }
    let old_layout = tokens.len() == 2;
    let names: Vec<(usize, &str)> = if old_layout {
        match lines.next() {
            Some((at, line)) if !line.trim().is_empty() => split(line, base + at),
            Some((at, _)) => {
                return Err(err(
                    base + at,
                    "expected the joint names after `#WEBOTS_MOTION,V1.0`, found an empty line".into(),
                ));
            }
            None => {
                let message = "expected the joint names after `#WEBOTS_MOTION,V1.0`, found the end of the file";
                return Err(err(text.len(), message.into()));
            }
        }
    } else {
        tokens.drain(..2);
        tokens
    };
    for (i, &(at, name)) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(err(at, format!("joint name number {} is empty; expected a device name", i + 1)));
        }
        if let Some(&(first, _)) = names[..i].iter().find(|(_, n)| *n == name) {
            let (line, column) = crate::error::line_column(text, first);
            return Err(err(
                at,
                format!("joint `{name}` is named twice (first at {line}:{column}); expected one column per joint"),
            ));
        }
    }
    let joints = names.len();

    // Poses, up to the first empty line.
    let mut times_ms: Vec<u64> = Vec::new();
    let mut values: Vec<Option<f64>> = Vec::new();
    let mut warnings = Vec::new();
    let mut ended_at: Option<usize> = None;
    for (at, line) in lines.by_ref() {
        if line.trim().is_empty() {
            ended_at = Some(base + at);
            break;
        }
        let tokens = split(line, base + at);
        let (time_at, time_text) = tokens[0];
        let ms = parse_time(time_text)
            .ok_or_else(|| err(time_at, format!("expected a time `MM:SS:mmm`, found {}", describe(time_text))))?;
        if let Some(&previous) = times_ms.last()
            && ms <= previous
        {
            return Err(err(
                time_at,
                format!(
                    "time {time_text} ({ms} ms) is not after the previous pose's {previous} ms; expected strictly increasing times"
                ),
            ));
        }
        match tokens.get(1) {
            Some((_, name)) if !name.is_empty() => {}
            Some(&(at, _)) => return Err(err(at, "expected a pose name after the time, found an empty field".into())),
            None => {
                return Err(err(
                    base + at + line.len(),
                    "expected `,` and a pose name after the time, found the end of the line".into(),
                ));
            }
        }
        let found = tokens.len() - 2;
        if found > joints {
            let (extra_at, extra) = tokens[2 + joints];
            return Err(err(
                extra_at,
                format!("expected {joints} values (one per joint), found an extra value {}", describe(extra)),
            ));
        }
        if found < joints {
            return Err(err(
                base + at + line.len(),
                format!("expected {joints} values (one per joint), found {found}; write `*` for an undefined joint"),
            ));
        }
        if values.len() + joints > MAX_VALUES {
            return Err(err(time_at, format!("more than {MAX_VALUES} values; expected a smaller motion file")));
        }
        for &(value_at, token) in &tokens[2..] {
            values.push(parse_value(token).ok_or_else(|| {
                err(value_at, format!("expected a joint position in radians or `*`, found {}", describe(token)))
            })?);
        }
        times_ms.push(ms);
    }
    if times_ms.is_empty() {
        let at = ended_at.unwrap_or(text.len());
        return Err(err(at, "no poses; expected lines `MM:SS:mmm,PoseName,value,...` after the joint names".into()));
    }
    if let Some(end) = ended_at
        && lines.any(|(_, l)| !l.trim().is_empty())
    {
        let (line, _) = crate::error::line_column(text, end);
        warnings.push(format!(
            "{origin}:{line}: the empty line ends the poses, as in Webots; the lines after it were ignored"
        ));
    }

    let times_s: Vec<f64> = times_ms.iter().map(|&ms| ms as f64 / 1000.0).collect();
    let mut curves = Vec::with_capacity(joints);
    for (j, &(_, name)) in names.iter().enumerate() {
        let defined: Vec<(f64, f64)> =
            times_s.iter().enumerate().filter_map(|(p, &t)| values[p * joints + j].map(|v| (t, v))).collect();
        let undefined = times_s.len() - defined.len();
        if defined.is_empty() {
            warnings.push(format!("{origin}: joint `{name}` is `*` in every pose; it has no curve"));
            continue;
        }
        if undefined > 0 {
            warnings.push(format!(
                "{origin}: joint `{name}` is undefined (`*`) in {undefined} poses; the timeline holds or interpolates \
                 it there, where Webots leaves it undriven"
            ));
        }
        let unit = if name == "LHand" || name == "RHand" { CurveUnit::Ratio } else { CurveUnit::Radian };
        curves.push(Curve { joint: name.to_string(), unit, muted: false, keys: linear_keys(&defined) });
    }
    let fps = infer_fps(&times_ms);
    let timeline = Timeline { fps, start_frame: 0, curves };
    let generation = if old_layout { "Webots V1.0 (old layout, names on line 2)" } else { "Webots V1.0" };
    Ok(ReadMotion {
        format: InputFormat::WebotsMotion,
        generation: Some(generation.into()),
        items: vec![Item::new(None, timeline)],
        warnings,
    })
}

/// Keys that [`Curve::evaluate`] joins with straight lines.
fn linear_keys(points: &[(f64, f64)]) -> Vec<Key> {
    (0..points.len())
        .map(|i| {
            let (t, v) = points[i];
            let before = if i > 0 { t - points[i - 1].0 } else { 0.0 };
            let after = points.get(i + 1).map_or(0.0, |p| p.0 - t);
            Key {
                time_s: t,
                value: v,
                left: Handle::flat(Interpolation::Linear, -before / 3.0),
                right: Handle::flat(Interpolation::Linear, after / 3.0),
            }
        })
        .collect()
}

/// 25 if every time is on its 40 ms grid, else the smallest usual rate
/// whose grid holds every time (1000 always does).
fn infer_fps(times_ms: &[u64]) -> u32 {
    let fits = |fps: u32| times_ms.iter().all(|&ms| (u128::from(ms) * u128::from(fps)) % 1000 == 0);
    if fits(25) {
        return 25;
    }
    OTHER_FPS.into_iter().find(|&f| fits(f)).unwrap_or(1000)
}

/// `[[MM:]SS:]mmm` in milliseconds.
fn parse_time(token: &str) -> Option<u64> {
    let parts: Vec<&str> = token.split(':').collect();
    if parts.is_empty() || parts.len() > 3 {
        return None;
    }
    let mut ms: u64 = 0;
    for (part, scale) in parts.iter().rev().zip([1_u64, 1000, 60_000]) {
        if part.is_empty() || part.len() > 9 || !part.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        ms = ms.checked_add(part.parse::<u64>().ok()?.checked_mul(scale)?)?;
    }
    Some(ms)
}

/// A finite decimal number, or `*` (`None` inside `Some`).
fn parse_value(token: &str) -> Option<Option<f64>> {
    if token == "*" {
        return Some(None);
    }
    let plain = token.bytes().all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'));
    let value: f64 = token.parse().ok().filter(|v: &f64| v.is_finite() && plain)?;
    Some(Some(value))
}

fn describe(token: &str) -> String {
    if token.is_empty() {
        return "an empty field".into();
    }
    let short: String = token.chars().take(20).collect();
    if short.len() < token.len() { format!("`{short}...`") } else { format!("`{short}`") }
}

/// Comma-separated tokens of a line, trimmed, with their byte offsets in
/// the whole text.
fn split(line: &str, line_at: usize) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = 0;
    for part in line.split(',') {
        let trimmed_start = part.len() - part.trim_start_matches([' ', '\t']).len();
        out.push((line_at + start + trimmed_start, part.trim_matches([' ', '\t'])));
        start += part.len() + 1;
    }
    out
}

/// Lines with their byte offsets; LF, CRLF and bare CR all end a line.
struct Lines<'a> {
    text: &'a str,
    pos: usize,
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a str);

    fn next(&mut self) -> Option<(usize, &'a str)> {
        if self.pos >= self.text.len() {
            return None;
        }
        let start = self.pos;
        let rest = &self.text[start..];
        match rest.find(['\n', '\r']) {
            Some(i) => {
                let ending = if rest[i..].starts_with("\r\n") { 2 } else { 1 };
                self.pos = start + i + ending;
                Some((start, &rest[..i]))
            }
            None => {
                self.pos = self.text.len();
                Some((start, rest))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_ok(text: &str) -> ReadMotion {
        read(text, "m.motion").unwrap_or_else(|e| panic!("{e}"))
    }

    fn read_err(text: &str) -> String {
        read(text, "m.motion").map(|m| format!("{m:?}")).expect_err("expected an error").to_string()
    }

    #[test]
    fn reads_both_layouts_to_the_same_timeline() {
        let current = "#WEBOTS_MOTION,V1.0,HeadYaw,HeadPitch\n00:00:000,Pose1,0,0.5\n00:00:040,Pose2,0.1,0.4\n00:01:000,Pose3,-0.2,0.3\n";
        let old = "#WEBOTS_MOTION,V1.0\r\nHeadYaw,HeadPitch\r\n00:00:000,Pose1,0,0.5\r\n00:00:040,Pose2,0.1,0.4\r\n00:01:000,Pose3,-0.2,0.3\r\n";
        let a = read_ok(current);
        let b = read_ok(old);
        assert_eq!(a.items, b.items);
        assert_eq!(a.generation.as_deref(), Some("Webots V1.0"));
        assert_eq!(b.generation.as_deref(), Some("Webots V1.0 (old layout, names on line 2)"));
        let t = &a.items[0].timeline;
        assert_eq!(t.fps, 25);
        assert_eq!(t.curves[0].joint, "HeadYaw");
        let times: Vec<f64> = t.curves[0].keys.iter().map(|k| k.time_s).collect();
        assert_eq!(times, [0.0, 0.04, 1.0]);
        let k = t.curves[0].keys[1];
        assert_eq!(k.left.interpolation, Interpolation::Linear);
        assert!((k.left.dt_s + 0.04 / 3.0).abs() < 1e-15 && (k.right.dt_s - 0.96 / 3.0).abs() < 1e-15);
        assert!(a.warnings.is_empty());
    }

    #[test]
    fn evaluation_is_webots_linear_interpolation() {
        let text = "#WEBOTS_MOTION,V1.0,A\n00:00:000,P1,0.2\n00:00:100,P2,1.2\n00:00:400,P3,-0.3\n00:01:400,P4,-0.3\n";
        let curve = &read_ok(text).items[0].timeline.curves[0];
        let poses = [(0.0, 0.2), (0.1, 1.2), (0.4, -0.3), (1.4, -0.3)];
        for w in poses.windows(2) {
            let ((t0, v0), (t1, v1)) = (w[0], w[1]);
            for i in 0..=100 {
                let t = t0 + (t1 - t0) * f64::from(i) / 100.0;
                let want = v0 + (v1 - v0) * (t - t0) / (t1 - t0);
                let got = curve.evaluate(t);
                assert!((got - want).abs() < 1e-9, "at {t}: {got} vs {want}");
            }
        }
        assert_eq!(curve.evaluate(-1.0), 0.2);
        assert_eq!(curve.evaluate(9.0), -0.3);
    }

    #[test]
    fn undefined_values_leave_gaps_and_warn() {
        let text = "#WEBOTS_MOTION,V1.0,A,B\n00:00:000,P1,0,*\n00:00:500,P2,*,1\n00:01:000,P3,1, *\n";
        let m = read_ok(text);
        let t = &m.items[0].timeline;
        assert_eq!(t.curves[0].keys.len(), 2);
        assert_eq!(t.curves[1].keys.len(), 1);
        assert!((t.curves[0].evaluate(0.5) - 0.5).abs() < 1e-12);
        assert_eq!(m.warnings.len(), 2, "{:?}", m.warnings);
        assert!(m.warnings[0].contains("joint `A` is undefined (`*`) in 1 poses"));
        let all_undefined = read_ok("#WEBOTS_MOTION,V1.0,A,B\n00:00:000,P1,0,*\n");
        assert_eq!(all_undefined.items[0].timeline.curves.len(), 1);
        assert!(all_undefined.warnings[0].contains("`B` is `*` in every pose"));
    }

    #[test]
    fn the_first_empty_line_ends_the_poses() {
        let m = read_ok("#WEBOTS_MOTION,V1.0,A\n00:00:000,P1,0\n\n00:00:040,P2,1\n");
        assert_eq!(m.items[0].timeline.curves[0].keys.len(), 1);
        assert_eq!(
            m.warnings,
            ["m.motion:3: the empty line ends the poses, as in Webots; the lines after it were ignored"]
        );
        assert!(read_ok("#WEBOTS_MOTION,V1.0,A\n00:00:000,P1,0\n\n\n").warnings.is_empty());
    }

    #[test]
    fn times_take_every_documented_form() {
        assert_eq!(parse_time("040"), Some(40));
        assert_eq!(parse_time("01:040"), Some(1040));
        assert_eq!(parse_time("02:01:040"), Some(121_040));
        for bad in ["", "1:2:3:4", "0a:00:000", "00::000", "-1", "00:00:0.5"] {
            assert_eq!(parse_time(bad), None, "{bad}");
        }
        assert_eq!(infer_fps(&[0, 100, 300]), 10);
        assert_eq!(infer_fps(&[0, 40, 1000]), 25);
        assert_eq!(infer_fps(&[0, 33]), 1000);
    }

    #[test]
    fn errors_have_line_and_column() {
        let cases = [
            ("#WEBOTS\n", "m.motion:1:1: expected `#WEBOTS_MOTION` to start a Webots motion file, found `#WEBOTS`"),
            ("#WEBOTS_MOTION,V2.0,A\n", "m.motion:1:16: expected version `V1.0` after `#WEBOTS_MOTION`, found `V2.0`"),
            ("#WEBOTS_MOTION\n", "m.motion:1:15: expected `,V1.0` after `#WEBOTS_MOTION`"),
            ("#WEBOTS_MOTION,V1.0\n\n", "m.motion:2:1: expected the joint names"),
            ("#WEBOTS_MOTION,V1.0,A,,B\n", "m.motion:1:23: joint name number 2 is empty"),
            ("#WEBOTS_MOTION,V1.0,A,A\n", "m.motion:1:23: joint `A` is named twice (first at 1:21)"),
            ("#WEBOTS_MOTION,V1.0,A\n", "m.motion:2:1: no poses"),
            ("#WEBOTS_MOTION,V1.0,A\n0:00:x40,P,1\n", "m.motion:2:1: expected a time `MM:SS:mmm`, found `0:00:x40`"),
            (
                "#WEBOTS_MOTION,V1.0,A\n00:00:040,P,1\n00:00:040,Q,1\n",
                "m.motion:3:1: time 00:00:040 (40 ms) is not after",
            ),
            ("#WEBOTS_MOTION,V1.0,A\n00:00:040\n", "m.motion:2:10: expected `,` and a pose name after the time"),
            ("#WEBOTS_MOTION,V1.0,A\n00:00:040,,1\n", "m.motion:2:11: expected a pose name"),
            ("#WEBOTS_MOTION,V1.0,A,B\n00:00:040,P,1\n", "m.motion:2:14: expected 2 values (one per joint), found 1"),
            (
                "#WEBOTS_MOTION,V1.0,A\n00:00:040,P,1, 2\n",
                "m.motion:2:16: expected 1 values (one per joint), found an extra value `2`",
            ),
            (
                "#WEBOTS_MOTION,V1.0,A\n00:00:040,P,abc\n",
                "m.motion:2:13: expected a joint position in radians or `*`, found `abc`",
            ),
            (
                "#WEBOTS_MOTION,V1.0,A\n00:00:040,P,inf\n",
                "m.motion:2:13: expected a joint position in radians or `*`, found `inf`",
            ),
            (
                "#WEBOTS_MOTION,V1.0,A\n00:00:040,P,\n",
                "m.motion:2:13: expected a joint position in radians or `*`, found an empty field",
            ),
            ("", "m.motion: the file is empty"),
        ];
        for (text, want) in cases {
            let err = read_err(text);
            assert!(err.starts_with(want), "expected {want:?}\n     got {err:?}");
        }
    }

    #[test]
    fn odd_bytes_never_panic() {
        for text in [
            "#WEBOTS_MOTION,V1.0,é\n00:00:000,P,1\n",
            "#WEBOTS_MOTION,V1.0,A\né,P,1\n",
            "\u{feff}#WEBOTS_MOTION,V1.0,A\r00:00:000,P,1\r",
        ] {
            let _ = read(text, "m.motion");
        }
        assert!(read("\u{feff}#WEBOTS_MOTION,V1.0,A\r00:00:000,P,1\r", "m.motion").is_ok());
    }
}
