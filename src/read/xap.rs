//! Reader for Choregraphe pose libraries (`.xap`, formats.md §6.2).
//!
//! A library (`<ChoregraphePositionLibrary>`) holds `<position>` elements,
//! at top level or inside `<folder>`s, each with
//! `<Motors><Motor><name>J</name><value>v</value></Motor>…</Motors>`, a
//! `<name>` and optionally `<version>`.
//!
//! * **Units:** values are degrees, unless the position holds
//!   `<version>2</version>`, which means radians (the only reader of the
//!   format that could be found notes that this is inferred, not
//!   documented). `LHand`/`RHand` values are the 0..1 opening ratio in both
//!   cases.
//! * **Timelines:** a pose has no time, so each position becomes an
//!   [`Item`] named by the position's name, holding a one-key timeline: 25
//!   fps, `start_frame` 0, one key per motor at frame 1, i.e. at
//!   `1/25 = 0.04` s, with flat handles: the handles Choregraphe's exporter
//!   gives a lone key (left `-1/75` s back to the virtual frame 0, right
//!   zero, both [`Interpolation::BezierAuto`]), as in its one-key exports.
//!   Positions without a name are called `position N` (1-based, file order).

use std::f64::consts::PI;

use super::xml::{Node, XmlReader};
use super::{InputFormat, Item, ReadMotion};
use crate::error::Error;
use crate::io::{MAX_DESCRIPTION_BYTES, read_text};
use crate::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

/// Frame rate of the timelines made from poses.
pub const POSE_FPS: u32 = 25;
/// Most positions read from one file.
pub const MAX_POSITIONS: usize = 10_000;
/// Most motors read from one position.
pub const MAX_MOTORS: usize = 1_000;

#[derive(Default)]
struct Position {
    motors: Vec<(String, f64)>,
    name: String,
    version: String,
}

#[derive(Default)]
struct Motor {
    offset: usize,
    name: String,
    value: String,
    value_offset: usize,
}

/// Which text is being collected.
#[derive(Clone, Copy, PartialEq)]
enum Capture {
    None,
    MotorName,
    MotorValue,
    PositionName,
    Version,
}

/// Reads a pose library from disk (at most [`MAX_DESCRIPTION_BYTES`] bytes).
pub fn read_path(path: &std::path::Path) -> Result<ReadMotion, Error> {
    read(&read_text(path, MAX_DESCRIPTION_BYTES)?, &path.display().to_string())
}

/// Reads a pose library. `origin` names the file in messages.
pub fn read(text: &str, origin: &str) -> Result<ReadMotion, Error> {
    let mut s = XmlReader::new(text, origin);
    let mut stack: Vec<String> = Vec::new();
    let mut position: Option<(usize, Position)> = None;
    let mut motor: Option<Motor> = None;
    let mut capture = Capture::None;
    let mut items = Vec::new();
    let mut warnings = Vec::new();
    let (mut degrees, mut radians, mut count) = (0, 0, 0);
    loop {
        let node = s.next()?;
        let (element, empty) = match node {
            Node::Start(e) => (e, false),
            Node::Empty(e) => (e, true),
            Node::Text { text, offset } => {
                let text = text.get();
                match (capture, position.as_mut(), motor.as_mut()) {
                    (Capture::MotorName, _, Some(m)) => m.name.push_str(&text),
                    (Capture::MotorValue, _, Some(m)) => {
                        if m.value.trim().is_empty() {
                            m.value_offset = offset;
                        }
                        m.value.push_str(&text);
                    }
                    (Capture::PositionName, Some((_, p)), _) => p.name.push_str(&text),
                    (Capture::Version, Some((_, p)), _) => p.version.push_str(&text),
                    _ => {}
                }
                continue;
            }
            Node::End { name, .. } => {
                stack.pop();
                capture = Capture::None;
                if name == "Motor" && stack.last().is_some_and(|p| p == "Motors") {
                    if let (Some(m), Some((_, p))) = (motor.take(), position.as_mut()) {
                        add_motor(&s, p, m, &mut warnings)?;
                    }
                } else if name == "position" && position.as_ref().is_some_and(|(depth, _)| *depth == stack.len()) {
                    if let Some((_, p)) = position.take() {
                        count += 1;
                        let radian = p.version.trim() == "2";
                        if radian {
                            radians += 1;
                        } else {
                            degrees += 1;
                        }
                        let name = if p.name.trim().is_empty() {
                            format!("position {count}")
                        } else {
                            p.name.trim().to_string()
                        };
                        if !matches!(p.version.trim(), "" | "1" | "2") {
                            warnings.push(format!(
                                "position `{name}`: unknown <version>{}</version>, read as degrees",
                                p.version.trim()
                            ));
                        }
                        if p.motors.is_empty() {
                            warnings.push(format!("position `{name}` has no motors"));
                        }
                        items.push(Item::new(Some(name), pose_timeline(&p.motors, radian)));
                    }
                }
                continue;
            }
            Node::Eof => break,
        };
        let parent = stack.last().map(String::as_str);
        if parent.is_none() && element.name != "ChoregraphePositionLibrary" {
            return Err(s.error_at(
                element.offset,
                format!(
                    "root element `<{}>`; expected `<ChoregraphePositionLibrary>` (a Choregraphe pose library)",
                    element.name
                ),
            ));
        }
        let grandparent = stack.len().checked_sub(2).map(|i| stack[i].as_str());
        let in_position = position.as_ref().is_some_and(|(depth, _)| *depth + 1 == stack.len());
        match element.name {
            "position" if position.is_none() => {
                if count >= MAX_POSITIONS {
                    return Err(
                        s.error_at(element.offset, format!("more than {MAX_POSITIONS} positions; refusing the file"))
                    );
                }
                if empty {
                    // `<position/>`: a pose without motors.
                    count += 1;
                    degrees += 1;
                    let name = format!("position {count}");
                    warnings.push(format!("position `{name}` has no motors"));
                    items.push(Item::new(Some(name), pose_timeline(&[], false)));
                    continue;
                }
                position = Some((stack.len(), Position::default()));
            }
            "Motor" if parent == Some("Motors") && grandparent == Some("position") && position.is_some() => {
                motor = Some(Motor { offset: element.offset, value_offset: element.offset, ..Motor::default() });
            }
            "name" if parent == Some("Motor") && motor.is_some() => capture = Capture::MotorName,
            "value" if parent == Some("Motor") && motor.is_some() => {
                capture = Capture::MotorValue;
                if let Some(m) = motor.as_mut() {
                    m.value_offset = element.offset;
                }
            }
            "name" if in_position => capture = Capture::PositionName,
            "version" if in_position => capture = Capture::Version,
            _ => {}
        }
        if empty {
            capture = Capture::None;
            if element.name == "Motor" {
                if let (Some(m), Some((_, p))) = (motor.take(), position.as_mut()) {
                    add_motor(&s, p, m, &mut warnings)?;
                }
            }
        } else {
            stack.push(element.name.to_string());
        }
    }
    let generation =
        format!("pose library: {degrees} position(s) in degrees, {radians} in radians (<version>2</version>)");
    let warnings = warnings.iter().map(|w| super::xml::printable(w)).collect();
    Ok(ReadMotion { format: InputFormat::Xap, generation: Some(generation), items, warnings })
}

fn add_motor(s: &XmlReader<'_>, p: &mut Position, m: Motor, warnings: &mut Vec<String>) -> Result<(), Error> {
    let pose = if p.name.trim().is_empty() { "(unnamed)".to_string() } else { p.name.trim().to_string() };
    let name = m.name.trim().to_string();
    if name.is_empty() {
        return Err(
            s.error_at(m.offset, format!("position `{pose}`: a Motor has no <name>; expected the NAOqi joint name"))
        );
    }
    let Some(value) = crate::number::parse_decimal(&m.value) else {
        return Err(s.error_at(
            m.value_offset,
            format!(
                "position `{pose}`: motor `{name}` has value \"{}\"; expected a finite decimal number",
                m.value.trim()
            ),
        ));
    };
    if p.motors.iter().any(|(n, _)| *n == name) {
        warnings.push(format!("position `{pose}`: motor `{name}` appears twice; the first value is kept"));
        return Ok(());
    }
    if p.motors.len() >= MAX_MOTORS {
        return Err(
            s.error_at(m.offset, format!("position `{pose}` has more than {MAX_MOTORS} motors; refusing the file"))
        );
    }
    p.motors.push((name, value));
    Ok(())
}

/// The one-key timeline of a pose (see the module documentation).
fn pose_timeline(motors: &[(String, f64)], radian: bool) -> Timeline {
    let curves = motors
        .iter()
        .map(|(joint, value)| {
            let hand = super::xar::is_hand(joint);
            let scale = if hand || radian { 1.0 } else { PI / 180.0 };
            let flat = Handle::flat(Interpolation::BezierAuto, 0.0);
            let key = Key { time_s: 1.0 / f64::from(POSE_FPS), value: value * scale, left: flat, right: flat };
            let mut curve = Curve {
                joint: joint.clone(),
                unit: if hand { CurveUnit::Ratio } else { CurveUnit::Radian },
                muted: false,
                keys: vec![key],
            };
            curve.rebuild_auto_handles(POSE_FPS, 0, true);
            curve
        })
        .collect();
    Timeline { fps: POSE_FPS, start_frame: 0, curves }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIB: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<ChoregraphePositionLibrary xmlns="http://www.aldebaran-robotics.com/schema/choregraphe/position.xsd">
    <folder>
        <folded>yes</folded>
        <title>F</title>
        <position>
            <Motors>
                <Motor><name>HeadYaw</name><value>90</value></Motor>
                <Motor><name>LHand</name><value>0.25</value></Motor>
            </Motors>
            <name>Look</name>
            <description>d</description>
        </position>
    </folder>
    <position>
        <Motors>
            <Motor><name>HeadYaw</name><value>-0.5</value></Motor>
        </Motors>
        <version>2</version>
        <name></name>
    </position>
</ChoregraphePositionLibrary>
"#;

    #[test]
    fn positions_become_one_key_timelines() {
        let m = read(LIB, "l.xap").unwrap();
        assert_eq!(m.format, InputFormat::Xap);
        let names: Vec<_> = m.items.iter().map(|i| i.name.clone().unwrap()).collect();
        assert_eq!(names, ["Look", "position 2"]);
        let look = &m.items[0].timeline;
        assert_eq!((look.fps, look.start_frame), (25, 0));
        let yaw = look.curve("HeadYaw").unwrap().keys[0];
        assert!((yaw.value - PI / 2.0).abs() < 1e-15, "degrees by default");
        assert!((yaw.time_s - 0.04).abs() < 1e-15);
        assert!((yaw.left.dt_s + 0.04 / 3.0).abs() < 1e-15 && yaw.left.dv == 0.0);
        assert_eq!((yaw.right.dt_s, yaw.right.dv), (0.0, 0.0));
        assert_eq!(yaw.left.interpolation, Interpolation::BezierAuto);
        let hand = look.curve("LHand").unwrap();
        assert_eq!((hand.unit, hand.keys[0].value), (CurveUnit::Ratio, 0.25));
        let second = m.items[1].timeline.curve("HeadYaw").unwrap().keys[0];
        assert_eq!(second.value, -0.5, "version 2 is radians");
        assert_eq!(
            m.generation.as_deref(),
            Some("pose library: 1 position(s) in degrees, 1 in radians (<version>2</version>)")
        );
    }

    #[test]
    fn bad_values_and_roots_are_errors_with_positions() {
        let bad = LIB.replace("<value>90</value>", "<value>ninety</value>");
        let err = read(&bad, "l.xap").unwrap_err().to_string();
        assert!(err.starts_with("l.xap:8:"), "{err}");
        assert!(err.contains("motor `HeadYaw` has value \"ninety\"; expected a finite decimal number"), "{err}");
        let err = read("<ChoregrapheProject xar_version=\"3\"/>", "l.xap").unwrap_err().to_string();
        assert!(err.contains("expected `<ChoregraphePositionLibrary>`"), "{err}");
        let err = read(&LIB.replace("<name>LHand</name>", "<name> </name>"), "l.xap").unwrap_err().to_string();
        assert!(err.contains("a Motor has no <name>"), "{err}");
    }

    #[test]
    fn duplicate_motors_keep_the_first() {
        let dup = LIB.replace(
            "<Motor><name>LHand</name><value>0.25</value></Motor>",
            "<Motor><name>HeadYaw</name><value>10</value></Motor>",
        );
        let m = read(&dup, "l.xap").unwrap();
        assert_eq!(m.items[0].timeline.curves.len(), 1);
        assert!((m.items[0].timeline.curves[0].keys[0].value - PI / 2.0).abs() < 1e-15);
        assert!(m.warnings.iter().any(|w| w.contains("appears twice")), "{:?}", m.warnings);
    }
}
