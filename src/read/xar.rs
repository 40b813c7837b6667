//! Reader for Choregraphe behaviour files (`behavior.xar`, `box.xar`),
//! every generation A-D (formats.md §4, §7.4).
//!
//! * **Root:** `ChoregrapheProject` or `ChoregrapheBox`, with the
//!   aldebaran-robotics.com or ald.softbankrobotics.com namespace or none;
//!   `xar_version="3"` is required.
//! * **What is read:** every `Timeline enable="1"`, at any depth, that owns an
//!   `ActuatorList` with keys gives one [`Item`], named by the path of box
//!   names down to the box that holds the timeline (`root/Timeline`). fps and
//!   `start_frame` come from that Timeline. XML comments are skipped with
//!   everything in them (some files keep whole commented-out curves);
//!   element order and unknown attributes do not matter.
//! * **Units** (formats.md §3.6): a key at frame `f` has time
//!   `(f - start_frame) / fps` seconds. Values are multiplied by the curve's
//!   scale: π/180 for `unit="0"`, 1 for `unit="1"`, and for `unit="-1"`,
//!   `"None"` or no unit, 1 for `LHand`/`RHand` and π/180 for every other
//!   actuator. Hands become [`CurveUnit::Ratio`] curves, everything else
//!   [`CurveUnit::Radian`].
//! * **Tangents:** a key has no `Tangent` (BEZIER_AUTO) or exactly two, one
//!   `side="left"` and one `side="right"`; `interpType` `bezier`, `linear`,
//!   `constant` become [`Interpolation::Bezier`], `Linear`, `Constant`, with
//!   `dt = abscissaParam / fps` seconds and `dv = ordinateParam × scale`.
//!   Keys without tangents get the handles Choregraphe's *exporter* computes
//!   (formats.md §2.6: the anti-overshoot clamp and the virtual neighbour at
//!   frame 0, [`Curve::rebuild_auto_handles`] with `virtual_frame_zero`), so a
//!   xar converts to the numbers Choregraphe's "Export to Python" writes.
//! * **Kept as data, reported as warnings:** muted curves (kept with
//!   `muted: true`), keys before `start_frame` (kept with negative times;
//!   Choregraphe never plays them, formats.md §4.3), keys on `start_frame`
//!   (time 0, which ALMotion may refuse, §3.4), a `unit` that does not fit
//!   the actuator, tangents pointing the wrong way, keys in disabled
//!   timelines (not read). Curves without keys are dropped.
//! * **Refused:** DOCTYPE/ENTITY declarations, nesting deeper than
//!   [`MAX_DEPTH`], more than [`MAX_CURVES`]
//!   curves or [`MAX_KEYS`] keys, malformed numbers, frames that do not
//!   increase strictly, tangent counts other than 0 or 2.

use std::f64::consts::PI;

use super::xml::{Attr, Element, Node, XmlReader};
use super::{InputFormat, Item, ReadMotion};
use crate::error::Error;
use crate::io::{MAX_MOTION_BYTES, read_text};
use crate::number::parse_decimal;
use crate::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

/// Deepest element nesting accepted (all of stsc's XML readers share it).
pub const MAX_DEPTH: usize = super::xml::MAX_DEPTH;
/// Most `ActuatorCurve` elements read from one file.
pub const MAX_CURVES: usize = 20_000;
/// Most `Key` elements read from one file.
pub const MAX_KEYS: usize = 1_000_000;

/// The namespace of generations A-C (and of the NAO6 animation package).
pub const NAMESPACE_ALDEBARAN: &str = "http://www.aldebaran-robotics.com/schema/choregraphe/project.xsd";
/// The namespace Choregraphe 2.8 writes.
pub const NAMESPACE_SOFTBANK: &str = "http://www.ald.softbankrobotics.com/schema/choregraphe/project.xsd";

const DEGREE: f64 = PI / 180.0;

/// Reads a behaviour file. `origin` names the file in messages.
pub fn read(text: &str, origin: &str) -> Result<ReadMotion, Error> {
    Parser::new(text, origin).run()
}

/// Reads a behaviour file from disk (at most [`MAX_MOTION_BYTES`] bytes).
pub fn read_path(path: &std::path::Path) -> Result<ReadMotion, Error> {
    read(&read_text(path, MAX_MOTION_BYTES)?, &path.display().to_string())
}

/// Whether an actuator takes the hands' 0..1 opening ratio.
pub fn is_hand(actuator: &str) -> bool {
    actuator == "LHand" || actuator == "RHand"
}

/// What an element means to the reader, given where it sits.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ctx {
    Root,
    Box,
    /// Index into `Parser::timelines`.
    Timeline(usize),
    /// The owning Timeline (a direct parent), if any.
    ActuatorList(Option<usize>),
    Curve,
    Key,
    Content,
    Other,
}

struct TimelineState {
    path: String,
    offset: usize,
    enabled: bool,
    fps: Option<u32>,
    start_frame: Option<u32>,
    curves: Vec<Curve>,
    /// Keys in curves this reader could not play (disabled timeline).
    ignored_keys: usize,
    /// (joint, number of keys) before start_frame.
    before_start: Vec<(String, usize)>,
    /// Joints with a key on start_frame.
    on_start: Vec<String>,
    warnings: Vec<String>,
}

struct CurveState {
    actuator: String,
    scale: f64,
    unit: CurveUnit,
    muted: bool,
    /// The timeline that owns the curve's ActuatorList, if any.
    timeline: Option<usize>,
    keys: Vec<RawKey>,
}

struct RawKey {
    offset: usize,
    frame: i64,
    value: f64,
    /// The first `tangent_count` entries are the key's `<Tangent>`s (more
    /// than two is an error, found when the third opens).
    tangents: [RawTangent; 2],
    tangent_count: usize,
}

impl RawKey {
    fn tangents(&self) -> &[RawTangent] {
        &self.tangents[..self.tangent_count]
    }
}

#[derive(Clone, Copy)]
struct RawTangent {
    left: bool,
    interpolation: Interpolation,
    abscissa: f64,
    ordinate: f64,
}

/// Generation markers (formats.md §4.1), collected while reading.
#[derive(Default)]
struct Markers {
    root: String,
    namespace: Option<String>,
    timeline_scale: bool,
    watches: bool,
    curve_without_unit: bool,
    old_box_attributes: bool,
    boxes: usize,
    boxes_without_localization: usize,
    unit_undefined: bool,
    curves: usize,
    curves_with_recordable: usize,
    content_at_column_one: usize,
    content_indented: usize,
}

struct Parser<'a> {
    s: XmlReader<'a>,
    stack: Vec<Ctx>,
    boxes: Vec<String>,
    timelines: Vec<TimelineState>,
    curve: Option<CurveState>,
    key: Option<RawKey>,
    total_curves: usize,
    total_keys: usize,
    markers: Markers,
    warnings: Vec<String>,
    orphan_keys: usize,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, origin: &'a str) -> Parser<'a> {
        Parser {
            s: XmlReader::new(text, origin),
            stack: Vec::new(),
            boxes: Vec::new(),
            timelines: Vec::new(),
            curve: None,
            key: None,
            total_curves: 0,
            total_keys: 0,
            markers: Markers::default(),
            warnings: Vec::new(),
            orphan_keys: 0,
        }
    }

    fn run(mut self) -> Result<ReadMotion, Error> {
        loop {
            match self.s.next()? {
                Node::Start(e) => {
                    let ctx = self.open(&e)?;
                    self.stack.push(ctx);
                    self.s.recycle(e);
                }
                Node::Empty(e) => {
                    let ctx = self.open(&e)?;
                    self.close(ctx)?;
                    self.s.recycle(e);
                }
                Node::End { name, offset } => {
                    let ctx = self.stack.pop().unwrap_or(Ctx::Other);
                    if ctx == Ctx::Content && name == "content" {
                        self.note_content_indent(offset);
                    }
                    self.close(ctx)?;
                }
                Node::Text { .. } => {}
                Node::Eof => break,
            }
        }
        self.finish()
    }

    fn parent(&self) -> Option<Ctx> {
        self.stack.last().copied()
    }

    /// Interprets an opening element and returns its context.
    fn open(&mut self, e: &Element) -> Result<Ctx, Error> {
        let parent = self.parent();
        let Some(parent) = parent else {
            self.root(e)?;
            return Ok(Ctx::Root);
        };
        Ok(match (e.name, parent) {
            // The elements of which there are thousands first.
            ("Tangent", Ctx::Key) => {
                self.tangent(e)?;
                Ctx::Other
            }
            ("Key", Ctx::Curve) => {
                self.key_start(e)?;
                Ctx::Key
            }
            ("Box", _) => {
                self.markers.boxes += 1;
                if !e.has("localization") {
                    self.markers.boxes_without_localization += 1;
                }
                if e.has("bitmap_expanded") || e.has("robot") {
                    self.markers.old_box_attributes = true;
                }
                let name = e.attr("name").map_or("(unnamed box)", |a| a.value.as_ref());
                self.boxes.push(name.to_string());
                Ctx::Box
            }
            ("Timeline", _) => self.timeline(e)?,
            ("watches", Ctx::Timeline(_)) => {
                self.markers.watches = true;
                Ctx::Other
            }
            ("ActuatorList", Ctx::Timeline(i)) => Ctx::ActuatorList(Some(i)),
            ("ActuatorList", _) => Ctx::ActuatorList(None),
            ("ActuatorCurve", Ctx::ActuatorList(owner)) => {
                self.curve_start(e, owner)?;
                Ctx::Curve
            }
            ("content", _) => Ctx::Content,
            _ => Ctx::Other,
        })
    }

    /// Handles the end of an element of context `ctx`.
    fn close(&mut self, ctx: Ctx) -> Result<(), Error> {
        match ctx {
            Ctx::Box => {
                self.boxes.pop();
            }
            Ctx::Key => self.key_end()?,
            Ctx::Curve => self.curve_end()?,
            Ctx::Root | Ctx::Timeline(_) | Ctx::ActuatorList(_) | Ctx::Content | Ctx::Other => {}
        }
        Ok(())
    }

    fn root(&mut self, e: &Element) -> Result<(), Error> {
        if e.name != "ChoregrapheProject" && e.name != "ChoregrapheBox" {
            return Err(self.s.error_at(
                e.offset,
                format!("root element `<{}>`; expected `<ChoregrapheProject>` or `<ChoregrapheBox>` (a Choregraphe behaviour file)", e.name),
            ));
        }
        self.markers.root = e.name.to_string();
        match e.attr("xar_version") {
            Some(a) if a.value.trim() == "3" => {}
            Some(a) => {
                return Err(self
                    .s
                    .error_at(a.offset, format!("xar_version=\"{}\"; expected xar_version=\"3\"", a.value)));
            }
            None => {
                return Err(self
                    .s
                    .error_at(e.offset, format!("`<{}>` has no `xar_version`; expected xar_version=\"3\"", e.name)));
            }
        }
        if let Some(ns) = e.attr("xmlns") {
            if ns.value != NAMESPACE_ALDEBARAN && ns.value != NAMESPACE_SOFTBANK {
                self.warnings.push(format!("unknown namespace `{}`; read as a Choregraphe project", ns.value));
            }
            self.markers.namespace = Some(ns.value.to_string());
        }
        Ok(())
    }

    fn timeline(&mut self, e: &Element) -> Result<Ctx, Error> {
        if e.has("scale") {
            self.markers.timeline_scale = true;
        }
        let enabled = e.attr("enable").is_some_and(|a| a.value.trim() == "1");
        let fps = match e.attr("fps") {
            Some(a) => {
                let fps = self.parse_uint(a, "Timeline", "fps")?;
                if fps == 0 {
                    return Err(self.s.error_at(a.offset, "Timeline has fps=\"0\"; expected a positive frame rate"));
                }
                Some(fps)
            }
            None => None,
        };
        let start_frame = match e.attr("start_frame") {
            Some(a) => Some(self.parse_uint(a, "Timeline", "start_frame")?),
            None => None,
        };
        let path = if self.boxes.is_empty() { "(timeline outside any box)".to_string() } else { self.boxes.join("/") };
        self.timelines.push(TimelineState {
            path,
            offset: e.offset,
            enabled,
            fps,
            start_frame,
            curves: Vec::new(),
            ignored_keys: 0,
            before_start: Vec::new(),
            on_start: Vec::new(),
            warnings: Vec::new(),
        });
        Ok(Ctx::Timeline(self.timelines.len() - 1))
    }

    fn parse_uint(&self, a: &Attr, element: &str, name: &str) -> Result<u32, Error> {
        a.value.trim().parse::<u32>().map_err(|_| {
            self.s.error_at(a.offset, format!("{element} has {name}=\"{}\"; expected a non-negative integer", a.value))
        })
    }

    fn curve_start(&mut self, e: &Element, owner: Option<usize>) -> Result<(), Error> {
        self.total_curves += 1;
        if self.total_curves > MAX_CURVES {
            return Err(self.s.error_at(e.offset, format!("more than {MAX_CURVES} ActuatorCurves; refusing the file")));
        }
        self.markers.curves += 1;
        if e.has("recordable") {
            self.markers.curves_with_recordable += 1;
        }
        let actuator = match e.attr("actuator") {
            Some(a) if !a.value.trim().is_empty() => a.value.trim().to_string(),
            _ => {
                return Err(self.s.error_at(
                    e.offset,
                    "ActuatorCurve has no `actuator`; expected the NAOqi joint name, e.g. actuator=\"LKneePitch\"",
                ));
            }
        };
        let hand = is_hand(&actuator);
        let unit_attr = e.attr("unit");
        let unit_code = match unit_attr {
            None => {
                self.markers.curve_without_unit = true;
                None
            }
            Some(a) => match a.value.trim() {
                "None" | "-1" => {
                    self.markers.unit_undefined = true;
                    None
                }
                "0" => Some(0),
                "1" => Some(1),
                other => {
                    return Err(self.s.error_at(
                        a.offset,
                        format!("curve `{actuator}` has unit=\"{other}\"; expected -1, 0 (degrees), 1 (ratio) or None"),
                    ));
                }
            },
        };
        let scale = match unit_code {
            Some(0) => DEGREE,
            Some(_) => 1.0,
            None if hand => 1.0,
            None => DEGREE,
        };
        if let Some(i) = owner {
            match unit_code {
                Some(0) if hand => self.timelines[i].warnings.push(format!(
                    "curve `{actuator}` has unit=\"0\" (degrees): Choregraphe scales its values by π/180 although the hand takes a 0..1 ratio"
                )),
                Some(1) if !hand => self.timelines[i].warnings.push(format!(
                    "curve `{actuator}` has unit=\"1\" (ratio): its values are passed to ALMotion unscaled, as radians"
                )),
                _ => {}
            }
        }
        let muted = e.attr("mute").is_some_and(|a| a.value.trim() == "1");
        self.curve = Some(CurveState {
            actuator,
            scale,
            unit: if hand { CurveUnit::Ratio } else { CurveUnit::Radian },
            muted,
            timeline: owner,
            keys: Vec::new(),
        });
        Ok(())
    }

    fn key_start(&mut self, e: &Element) -> Result<(), Error> {
        self.total_keys += 1;
        if self.total_keys > MAX_KEYS {
            return Err(self.s.error_at(e.offset, format!("more than {MAX_KEYS} keys; refusing the file")));
        }
        let Some(curve) = self.curve.as_ref() else { return Ok(()) };
        let number = curve.keys.len() + 1;
        let joint = &curve.actuator;
        let frame = match e.attr("frame") {
            Some(a) => a.value.trim().parse::<i64>().ok().filter(|f| *f >= 0).ok_or_else(|| {
                self.s.error_at(
                    a.offset,
                    format!(
                        "curve `{joint}`: key {number} has frame=\"{}\"; expected a non-negative integer frame number",
                        a.value
                    ),
                )
            })?,
            None => {
                return Err(self.s.error_at(
                    e.offset,
                    format!("curve `{joint}`: key {number} has no `frame`; expected frame=\"<integer>\""),
                ));
            }
        };
        let value = match e.attr("value") {
            Some(a) => parse_decimal(&a.value).ok_or_else(|| {
                self.s.error_at(
                    a.offset,
                    format!("curve `{joint}`: key {number} at frame {frame} has value=\"{}\"; expected a finite decimal number", a.value),
                )
            })?,
            None => {
                return Err(self.s.error_at(
                    e.offset,
                    format!("curve `{joint}`: key {number} at frame {frame} has no `value`; expected value=\"<number>\""),
                ));
            }
        };
        let none = RawTangent { left: true, interpolation: Interpolation::Bezier, abscissa: 0.0, ordinate: 0.0 };
        self.key = Some(RawKey { offset: e.offset, frame, value, tangents: [none; 2], tangent_count: 0 });
        Ok(())
    }

    fn tangent(&mut self, e: &Element) -> Result<(), Error> {
        let (Some(curve), Some(key)) = (self.curve.as_ref(), self.key.as_ref()) else { return Ok(()) };
        let joint = &curve.actuator;
        let frame = key.frame;
        let here = |what: String| format!("curve `{joint}`: key at frame {frame}: {what}");
        if key.tangent_count >= 2 {
            return Err(self.s.error_at(
                e.offset,
                here("more than 2 Tangents; expected none or exactly 2 (one left, one right)".into()),
            ));
        }
        let left = match e.attr("side") {
            Some(a) => match a.value.trim() {
                "left" => true,
                "right" => false,
                other => {
                    return Err(self.s.error_at(
                        a.offset,
                        here(format!("Tangent side=\"{other}\"; expected \"left\" or \"right\"")),
                    ));
                }
            },
            None => {
                return Err(self.s.error_at(
                    e.offset,
                    here("Tangent has no `side`; expected side=\"left\" or side=\"right\"".into()),
                ));
            }
        };
        let interpolation = match e.attr("interpType") {
            Some(a) => match a.value.trim() {
                "bezier" => Interpolation::Bezier,
                "linear" => Interpolation::Linear,
                "constant" => Interpolation::Constant,
                other => {
                    return Err(self.s.error_at(
                        a.offset,
                        here(format!(
                            "Tangent interpType=\"{other}\"; expected \"bezier\", \"linear\" or \"constant\""
                        )),
                    ));
                }
            },
            None => {
                return Err(self.s.error_at(
                    e.offset,
                    here("Tangent has no `interpType`; expected \"bezier\", \"linear\" or \"constant\"".into()),
                ));
            }
        };
        let number = |name: &str| -> Result<f64, Error> {
            match e.attr(name) {
                Some(a) => parse_decimal(&a.value).ok_or_else(|| {
                    self.s.error_at(
                        a.offset,
                        here(format!("Tangent {name}=\"{}\"; expected a finite decimal number", a.value)),
                    )
                }),
                None => Err(self
                    .s
                    .error_at(e.offset, here(format!("Tangent has no `{name}`; expected {name}=\"<number>\"")))),
            }
        };
        let abscissa = number("abscissaParam")?;
        let ordinate = number("ordinateParam")?;
        let tangent = RawTangent { left, interpolation, abscissa, ordinate };
        if let Some(key) = self.key.as_mut() {
            key.tangents[key.tangent_count] = tangent;
            key.tangent_count += 1;
        }
        Ok(())
    }

    fn key_end(&mut self) -> Result<(), Error> {
        let (Some(curve), Some(key)) = (self.curve.as_mut(), self.key.take()) else { return Ok(()) };
        let joint = &curve.actuator;
        match key.tangents() {
            [] => {}
            [a, b] if a.left != b.left => {}
            [a, _] => {
                let side = if a.left { "left" } else { "right" };
                return Err(self.s.error_at(
                    key.offset,
                    format!("curve `{joint}`: key at frame {}: both Tangents are side=\"{side}\"; expected one left and one right", key.frame),
                ));
            }
            other => {
                return Err(self.s.error_at(
                    key.offset,
                    format!(
                        "curve `{joint}`: key at frame {} has {} Tangent(s); expected none or exactly 2 (one left, one right)",
                        key.frame,
                        other.len()
                    ),
                ));
            }
        }
        curve.keys.push(key);
        Ok(())
    }

    fn curve_end(&mut self) -> Result<(), Error> {
        let Some(curve) = self.curve.take() else { return Ok(()) };
        if curve.keys.is_empty() {
            return Ok(());
        }
        let Some(ti) = curve.timeline else {
            self.orphan_keys += curve.keys.len();
            return Ok(());
        };
        if !self.timelines[ti].enabled {
            self.timelines[ti].ignored_keys += curve.keys.len();
            return Ok(());
        }
        for (i, pair) in curve.keys.windows(2).enumerate() {
            if pair[1].frame <= pair[0].frame {
                let number = i + 2;
                return Err(self.s.error_at(
                    pair[1].offset,
                    format!(
                        "curve `{}`: key {number} at frame {} is not after frame {}; expected strictly increasing frames",
                        curve.actuator, pair[1].frame, pair[0].frame
                    ),
                ));
            }
        }
        let tl = &self.timelines[ti];
        let Some(fps) = tl.fps else {
            return Err(self.s.error_at(
                tl.offset,
                format!("the Timeline holding curve `{}` has no `fps`; expected e.g. fps=\"25\"", curve.actuator),
            ));
        };
        let start_frame = tl.start_frame.unwrap_or(0);
        let fps_f = f64::from(fps);
        let placeholder = Handle::flat(Interpolation::BezierAuto, 0.0);
        let keys: Vec<Key> = curve
            .keys
            .iter()
            .map(|k| Key {
                time_s: (k.frame - i64::from(start_frame)) as f64 / fps_f,
                value: k.value * curve.scale,
                left: placeholder,
                right: placeholder,
            })
            .collect();
        let mut out = Curve { joint: curve.actuator.clone(), unit: curve.unit, muted: curve.muted, keys };
        // Handles Choregraphe computes, for keys written without tangents.
        let auto = curve.keys.iter().any(|k| k.tangent_count == 0).then(|| {
            let mut auto = out.clone();
            auto.rebuild_auto_handles_as_choregraphe(fps, start_frame, curve.scale);
            auto.keys
        });
        let mut wrong_way = 0;
        for (i, (key, raw)) in out.keys.iter_mut().zip(&curve.keys).enumerate() {
            if let (0, Some(auto)) = (raw.tangent_count, &auto) {
                key.left = auto[i].left;
                key.right = auto[i].right;
                continue;
            }
            for t in raw.tangents() {
                let handle =
                    Handle { interpolation: t.interpolation, dt_s: t.abscissa / fps_f, dv: t.ordinate * curve.scale };
                if (t.left && t.abscissa > 0.0) || (!t.left && t.abscissa < 0.0) {
                    wrong_way += 1;
                }
                if t.left {
                    key.left = handle;
                } else {
                    key.right = handle;
                }
            }
        }
        let tl = &mut self.timelines[ti];
        if wrong_way > 0 {
            tl.warnings.push(format!(
                "curve `{}`: {wrong_way} tangent(s) point away from their segment (left abscissa > 0 or right < 0); ALMath may play them oddly",
                out.joint
            ));
        }
        let before = curve.keys.iter().filter(|k| k.frame < i64::from(start_frame)).count();
        if before > 0 {
            tl.before_start.push((out.joint.clone(), before));
        }
        if curve.keys.iter().any(|k| k.frame == i64::from(start_frame)) {
            tl.on_start.push(out.joint.clone());
        }
        if tl.curves.iter().any(|c| c.joint == out.joint) {
            tl.warnings
                .push(format!("curve `{}` appears more than once in this timeline; every copy is kept", out.joint));
        }
        tl.curves.push(out);
        Ok(())
    }

    /// Records whether a `</content>` closing tag starts its line.
    fn note_content_indent(&mut self, offset: usize) {
        let before = &self.s.text()[..offset.min(self.s.text().len())];
        let line_start = before.rfind(['\n', '\r']).map_or(0, |i| i + 1);
        if line_start == offset {
            self.markers.content_at_column_one += 1;
        } else if before[line_start..].chars().all(|c| c == ' ' || c == '\t') {
            self.markers.content_indented += 1;
        }
    }

    fn finish(mut self) -> Result<ReadMotion, Error> {
        let mut items = Vec::new();
        let mut used_names: Vec<String> = Vec::new();
        let mut warnings = std::mem::take(&mut self.warnings);
        for tl in std::mem::take(&mut self.timelines) {
            let mut name = tl.path.clone();
            if used_names.contains(&name) {
                let mut n = 2;
                while used_names.contains(&format!("{} ({n})", tl.path)) {
                    n += 1;
                }
                name = format!("{} ({n})", tl.path);
            }
            if tl.ignored_keys > 0 {
                warnings.push(format!(
                    "`{}`: {} key(s) in a disabled timeline (enable=\"0\") are not played and were not read",
                    tl.path, tl.ignored_keys
                ));
            }
            if tl.curves.is_empty() {
                continue;
            }
            used_names.push(name.clone());
            let start_frame = tl.start_frame.unwrap_or(0);
            if tl.start_frame.is_none() {
                warnings.push(format!("`{name}`: the Timeline has no `start_frame`; read as start_frame 0"));
            }
            for w in &tl.warnings {
                warnings.push(format!("`{name}`: {w}"));
            }
            if !tl.before_start.is_empty() {
                let list: Vec<String> = tl.before_start.iter().map(|(j, n)| format!("{j} ({n})")).collect();
                warnings.push(format!(
                    "`{name}`: keys before start_frame {start_frame} are never played by Choregraphe (kept with negative times): {}",
                    list.join(", ")
                ));
            }
            if !tl.on_start.is_empty() {
                warnings.push(format!(
                    "`{name}`: {} curve(s) have a key on start_frame {start_frame}, i.e. at t = 0, which ALMotion may refuse: {}",
                    tl.on_start.len(),
                    tl.on_start.join(", ")
                ));
            }
            let muted: Vec<&str> = tl.curves.iter().filter(|c| c.muted).map(|c| c.joint.as_str()).collect();
            if !muted.is_empty() {
                warnings
                    .push(format!("`{name}`: muted curves (kept, marked muted, never played): {}", muted.join(", ")));
            }
            let timeline = Timeline { fps: tl.fps.unwrap_or(25), start_frame, curves: tl.curves };
            items.push(Item { name: Some(name), timeline });
        }
        if self.orphan_keys > 0 {
            warnings.push(format!("{} key(s) in an ActuatorList outside any Timeline were not read", self.orphan_keys));
        }
        let warnings = warnings.iter().map(|w| super::xml::printable(w)).collect();
        Ok(ReadMotion { format: InputFormat::Xar, generation: Some(self.markers.classify()), items, warnings })
    }
}

impl Markers {
    /// The generation A-D with the evidence that decided it (formats.md
    /// §4.1). The markers are not strictly tied to versions, so this is a
    /// best guess.
    fn classify(&self) -> String {
        let namespace = match self.namespace.as_deref() {
            Some(NAMESPACE_SOFTBANK) => "ald.softbankrobotics.com namespace",
            Some(NAMESPACE_ALDEBARAN) => "aldebaran-robotics.com namespace",
            Some(_) => "unknown namespace",
            None => "no namespace",
        };
        let mut a = Vec::new();
        if self.timeline_scale {
            a.push("Timeline `scale`");
        }
        if self.watches {
            a.push("`<watches>`");
        }
        if self.curve_without_unit {
            a.push("ActuatorCurve without `unit`");
        }
        if self.old_box_attributes {
            a.push("Box `robot`/`bitmap_expanded`");
        }
        if !a.is_empty() {
            return format!("gen A (≤ 1.12: {})", a.join(", "));
        }
        let no_recordable = self.curves > 0 && self.curves_with_recordable == 0;
        if self.namespace.as_deref() == Some(NAMESPACE_SOFTBANK) || self.content_indented > self.content_at_column_one {
            let mut d = vec![namespace];
            if self.content_indented > self.content_at_column_one {
                d.push("indented `</content>`");
            }
            if no_recordable {
                d.push("no `recordable`");
            }
            return format!("gen D (2.8: {})", d.join(", "));
        }
        let mut b = Vec::new();
        if self.boxes > 0 && self.boxes_without_localization > 0 {
            b.push("boxes without `localization`");
        }
        if self.unit_undefined {
            b.push("unit=\"-1\"");
        }
        if !b.is_empty() {
            return format!("gen B (1.14/2.0: {namespace}, {})", b.join(", "));
        }
        let mut c = vec![namespace];
        if self.root == "ChoregrapheBox" {
            c.push("`ChoregrapheBox` root");
        }
        if self.boxes > 0 {
            c.push("`localization` on boxes");
        }
        if self.curves > 0 {
            c.push("unit 0/1");
        }
        if self.content_at_column_one > 0 {
            c.push("`</content>` at column 1");
        }
        if no_recordable {
            c.push("no `recordable`");
        }
        format!("gen C (2.1-2.5: {})", c.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file with one root box holding `timeline_attrs` and `curves`.
    fn doc(root: &str, timeline_attrs: &str, curves: &str) -> String {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n{root}\n    <Box name=\"root\" id=\"-1\" localization=\"8\" tooltip=\"\" x=\"0\" y=\"0\">\n        <Timeline {timeline_attrs}>\n            <ActuatorList model=\"Nao\">\n{curves}            </ActuatorList>\n        </Timeline>\n    </Box>\n{}\n",
            if root.starts_with("<ChoregrapheBox") { "</ChoregrapheBox>" } else { "</ChoregrapheProject>" }
        )
    }

    const PROJECT: &str = "<ChoregrapheProject xmlns=\"http://www.aldebaran-robotics.com/schema/choregraphe/project.xsd\" xar_version=\"3\">";
    const TL: &str = "enable=\"1\" fps=\"25\" start_frame=\"1\" end_frame=\"-1\" size=\"100\"";

    fn curve(actuator: &str, unit: &str, keys: &str) -> String {
        format!(
            "                <ActuatorCurve name=\"value\" actuator=\"{actuator}\" recordable=\"1\" mute=\"0\" {unit}>\n{keys}                </ActuatorCurve>\n"
        )
    }

    fn read_ok(text: &str) -> ReadMotion {
        read(text, "t.xar").unwrap_or_else(|e| panic!("{e}\n{text}"))
    }

    fn read_err(text: &str) -> String {
        read(text, "t.xar").map(|m| format!("{m:?}")).unwrap_err().to_string()
    }

    #[test]
    fn times_values_and_auto_handles() {
        let keys =
            "<Key frame=\"26\" value=\"90\" />\n<Key frame=\"51\" value=\"45\" />\n<Key frame=\"76\" value=\"0\" />\n";
        let m = read_ok(&doc(PROJECT, TL, &curve("LKneePitch", "unit=\"0\"", keys)));
        let c = &m.items[0].timeline.curves[0];
        assert_eq!(m.items[0].name.as_deref(), Some("root"));
        let times: Vec<f64> = c.keys.iter().map(|k| k.time_s).collect();
        assert_eq!(times, [1.0, 2.0, 3.0]);
        assert!((c.keys[1].value - PI / 4.0).abs() < 1e-15);
        // Exporter rule: first key reaches back to the virtual frame 0
        // (26 frames, a third of it), the middle key has slope -45°/50 frames;
        // computed in single precision as Choregraphe does.
        let single = crate::number::f32_round;
        assert_eq!(c.keys[0].left.dt_s, single(-single(single(1.0 / 3.0) * 26.0) / 25.0));
        assert!((c.keys[0].left.dt_s - -26.0 / 75.0).abs() < 5e-8);
        assert!((c.keys[1].right.dv - -(PI / 4.0) / 3.0).abs() < 1e-7);
        assert_eq!(c.keys[2].right.dt_s, 0.0);
        assert!(c.keys.iter().all(|k| k.left.interpolation == Interpolation::BezierAuto));
    }

    #[test]
    fn unit_rules_follow_the_runtime() {
        let key = "<Key frame=\"2\" value=\"0.5\" />\n";
        let curves = [
            curve("HeadYaw", "unit=\"-1\"", key),
            curve("LHand", "unit=\"-1\"", key),
            curve("HeadPitch", "unit=\"None\"", key),
            curve("RHand", "", key),
            curve("LKneePitch", "unit=\"0\"", key),
            curve("RHand", "unit=\"1\"", key),
        ]
        .concat();
        let m = read_ok(&doc(PROJECT, TL, &curves));
        let values: Vec<(CurveUnit, f64)> =
            m.items[0].timeline.curves.iter().map(|c| (c.unit, c.keys[0].value)).collect();
        let deg = 0.5 * PI / 180.0;
        use CurveUnit::*;
        assert_eq!(values, [(Radian, deg), (Ratio, 0.5), (Radian, deg), (Ratio, 0.5), (Radian, deg), (Ratio, 0.5)]);
        // A hand in degrees and a joint as a ratio are read as Choregraphe plays them, with a warning.
        let odd = [curve("LHand", "unit=\"0\"", key), curve("HeadYaw", "unit=\"1\"", key)].concat();
        let m = read_ok(&doc(PROJECT, TL, &odd));
        let values: Vec<f64> = m.items[0].timeline.curves.iter().map(|c| c.keys[0].value).collect();
        assert_eq!(values, [deg, 0.5]);
        assert_eq!(m.warnings.iter().filter(|w| w.contains("unit=")).count(), 2, "{:?}", m.warnings);
        let err = read_err(&doc(PROJECT, TL, &curve("HeadYaw", "unit=\"2\"", key)));
        assert!(err.contains("curve `HeadYaw` has unit=\"2\"; expected -1, 0 (degrees), 1 (ratio) or None"), "{err}");
    }

    #[test]
    fn explicit_tangents_are_frames_and_curve_units() {
        let keys = "<Key frame=\"11\" value=\"0\" />\n<Key frame=\"21\" value=\"10\" smooth=\"1\">\n<Tangent side=\"right\" interpType=\"constant\" abscissaParam=\"2\" ordinateParam=\"-1\" />\n<Tangent side=\"left\" interpType=\"bezier\" abscissaParam=\"-4.5\" ordinateParam=\"-3\" />\n</Key>\n<Key frame=\"31\" value=\"0\">\n<Tangent side=\"left\" interpType=\"linear\" abscissaParam=\"0\" ordinateParam=\"0\" />\n<Tangent side=\"right\" interpType=\"linear\" abscissaParam=\"0\" ordinateParam=\"0\" />\n</Key>\n";
        let m = read_ok(&doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", keys)));
        let k = &m.items[0].timeline.curves[0].keys;
        assert_eq!(k[1].left, Handle { interpolation: Interpolation::Bezier, dt_s: -4.5 / 25.0, dv: -3.0 * DEGREE });
        assert_eq!(k[1].right, Handle { interpolation: Interpolation::Constant, dt_s: 2.0 / 25.0, dv: -DEGREE });
        assert_eq!(k[2].left.interpolation, Interpolation::Linear);
        // Auto keys next to explicit ones keep the exporter rule.
        assert_eq!(k[0].right.interpolation, Interpolation::BezierAuto);
        assert!((k[0].right.dt_s - 10.0 / 75.0).abs() < 2e-8);
    }

    #[test]
    fn tangent_counts_other_than_zero_or_two_are_refused() {
        let t = |side: &str| {
            format!("<Tangent side=\"{side}\" interpType=\"bezier\" abscissaParam=\"1\" ordinateParam=\"0\" />\n")
        };
        let key = |inner: String| format!("<Key frame=\"26\" value=\"1\">\n{inner}</Key>\n");
        let one = doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &key(t("left"))));
        let err = read_err(&one);
        assert!(
            err.starts_with("t.xar:7:1: curve `HeadYaw`: key at frame 26 has 1 Tangent(s); expected none or exactly 2"),
            "{err}"
        );
        let three = doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &key(t("left") + &t("right") + &t("left"))));
        let err = read_err(&three);
        assert!(err.starts_with("t.xar:10:1: curve `HeadYaw`: key at frame 26: more than 2 Tangents"), "{err}");
        let same = doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &key(t("left") + &t("left"))));
        assert!(read_err(&same).contains("both Tangents are side=\"left\""));
        let bad = doc(
            PROJECT,
            TL,
            &curve("HeadYaw", "unit=\"0\"", &key(t("left") + &t("right").replace("bezier", "smooth"))),
        );
        assert!(
            read_err(&bad).contains("Tangent interpType=\"smooth\"; expected \"bezier\", \"linear\" or \"constant\"")
        );
    }

    #[test]
    fn numbers_and_frames_are_checked_with_positions() {
        let keys =
            "<Key frame=\"26\" value=\"1\" />\n<Key frame=\"40\" value=\"2\" />\n<Key frame=\"40\" value=\"3\" />\n";
        let err = read_err(&doc(PROJECT, TL, &curve("LKneePitch", "unit=\"0\"", keys)));
        assert_eq!(
            err,
            "t.xar:9:1: curve `LKneePitch`: key 3 at frame 40 is not after frame 40; expected strictly increasing frames"
        );
        let err =
            read_err(&doc(PROJECT, TL, &curve("LKneePitch", "unit=\"0\"", "<Key frame=\"26\" value=\"1,5\" />\n")));
        assert_eq!(
            err,
            "t.xar:7:24: curve `LKneePitch`: key 1 at frame 26 has value=\"1,5\"; expected a finite decimal number"
        );
        for bad in ["nan", "inf", "", "1e999"] {
            let text =
                doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &format!("<Key frame=\"26\" value=\"{bad}\" />\n")));
            assert!(read_err(&text).contains("expected a finite decimal number"), "{bad}");
        }
        for bad in ["-3", "2.5", "x"] {
            let text =
                doc(PROJECT, TL, &curve("HeadYaw", "unit=\"0\"", &format!("<Key frame=\"{bad}\" value=\"1\" />\n")));
            assert!(read_err(&text).contains("expected a non-negative integer frame number"), "{bad}");
        }
        let err = read_err(&doc(PROJECT, "enable=\"1\" fps=\"0\" start_frame=\"1\"", ""));
        assert!(err.starts_with("t.xar:4:35: Timeline has fps=\"0\""), "{err}");
        let err = read_err(&doc(
            PROJECT,
            "enable=\"1\" start_frame=\"1\"",
            &curve("HeadYaw", "unit=\"0\"", "<Key frame=\"2\" value=\"1\" />\n"),
        ));
        assert!(err.starts_with("t.xar:4:9: the Timeline holding curve `HeadYaw` has no `fps`"), "{err}");
    }

    #[test]
    fn roots_namespaces_and_versions() {
        let body = curve("HeadYaw", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n");
        for root in [
            PROJECT.to_string(),
            format!("<ChoregrapheProject xmlns=\"{NAMESPACE_SOFTBANK}\" xar_version=\"3\">"),
            "<ChoregrapheProject xar_version=\"3\">".to_string(),
            "<ChoregrapheBox xar_version=\"3\">".to_string(),
        ] {
            let m = read_ok(&doc(&root, TL, &body));
            assert_eq!(m.items.len(), 1, "{root}");
            assert!(m.warnings.iter().all(|w| !w.contains("namespace")), "{root}: {:?}", m.warnings);
        }
        let m = read_ok(&doc("<ChoregrapheProject xmlns=\"urn:x\" xar_version=\"3\">", TL, &body));
        assert!(m.warnings.iter().any(|w| w.contains("unknown namespace `urn:x`")));
        let err = read_err(&doc("<ChoregrapheProject xar_version=\"2\">", TL, &body));
        assert_eq!(err, "t.xar:2:34: xar_version=\"2\"; expected xar_version=\"3\"");
        let err = read_err(&doc("<ChoregrapheProject>", TL, &body));
        assert!(err.starts_with("t.xar:2:1: `<ChoregrapheProject>` has no `xar_version`"), "{err}");
        let err = read_err("<Animation fps=\"25\"/>");
        assert!(err.contains("expected `<ChoregrapheProject>` or `<ChoregrapheBox>`"), "{err}");
    }

    #[test]
    fn commented_curves_are_not_read() {
        let live = curve("HeadYaw", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n");
        let dead = format!(
            "<!--{}-->\n",
            curve("HeadPitch", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n<Key frame=\"2\" value=\"x\" />\n")
        );
        let m = read_ok(&doc(PROJECT, TL, &(dead + &live)));
        let joints: Vec<&str> = m.items[0].timeline.curves.iter().map(|c| c.joint.as_str()).collect();
        assert_eq!(joints, ["HeadYaw"]);
    }

    #[test]
    fn muted_empty_and_early_curves() {
        let curves = [
            curve("HeadYaw", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n").replace("mute=\"0\"", "mute=\"1\""),
            curve("HeadPitch", "unit=\"0\"", ""),
            curve(
                "LKneePitch",
                "unit=\"0\"",
                "<Key frame=\"0\" value=\"1\" />\n<Key frame=\"1\" value=\"2\" />\n<Key frame=\"5\" value=\"3\" />\n",
            ),
        ]
        .concat();
        let m = read_ok(&doc(PROJECT, TL, &curves));
        let tl = &m.items[0].timeline;
        assert_eq!(tl.curves.len(), 2, "the empty curve is dropped");
        assert!(tl.curve("HeadYaw").unwrap().muted);
        let knee = tl.curve("LKneePitch").unwrap();
        assert_eq!(knee.keys[0].time_s, -0.04, "a key before start_frame keeps its (negative) time");
        assert_eq!(knee.keys[1].time_s, 0.0);
        let w = m.warnings.join("\n");
        assert!(
            w.contains(
                "keys before start_frame 1 are never played by Choregraphe (kept with negative times): LKneePitch (1)"
            ),
            "{w}"
        );
        assert!(w.contains("1 curve(s) have a key on start_frame 1, i.e. at t = 0"), "{w}");
        assert!(w.contains("muted curves (kept, marked muted, never played): HeadYaw"), "{w}");
    }

    #[test]
    fn nested_and_disabled_timelines() {
        let inner = format!(
            "<Box name=\"Inner\" id=\"2\"><Timeline {TL}><ActuatorList>{}</ActuatorList></Timeline></Box>",
            curve("HeadYaw", "unit=\"0\"", "<Key frame=\"3\" value=\"1\" />\n")
        );
        let text = format!(
            "{PROJECT}<Box name=\"root\" id=\"-1\"><Timeline enable=\"0\"><BehaviorLayer name=\"l\"><BehaviorKeyframe name=\"k\" index=\"1\"><Diagram>\
             <Box name=\"Outer\" id=\"1\"><Timeline enable=\"1\" fps=\"10\" start_frame=\"0\"><BehaviorLayer name=\"l\"><BehaviorKeyframe name=\"k\" index=\"1\"><Diagram>{inner}</Diagram></BehaviorKeyframe></BehaviorLayer>\
             <ActuatorList>{}</ActuatorList></Timeline></Box>\
             <Box name=\"Off\" id=\"3\"><Timeline enable=\"0\" fps=\"25\"><ActuatorList>{}</ActuatorList></Timeline></Box>\
             </Diagram></BehaviorKeyframe></BehaviorLayer></Timeline></Box></ChoregrapheProject>",
            curve("HeadPitch", "unit=\"0\"", "<Key frame=\"5\" value=\"1\" />\n"),
            curve("HeadPitch", "unit=\"0\"", "<Key frame=\"5\" value=\"1\" />\n"),
        );
        let m = read_ok(&text);
        let names: Vec<_> = m.items.iter().map(|i| i.name.clone().unwrap()).collect();
        assert_eq!(names, ["root/Outer", "root/Outer/Inner"], "file order of the timelines");
        assert_eq!(m.items[0].timeline.fps, 10, "fps of the owning timeline");
        assert_eq!(m.items[0].timeline.curves[0].keys[0].time_s, 0.5);
        assert_eq!(m.items[1].timeline.curves[0].keys[0].time_s, 0.08);
        assert!(
            m.warnings.iter().any(|w| w.contains("`root/Off`: 1 key(s) in a disabled timeline")),
            "{:?}",
            m.warnings
        );
    }

    #[test]
    fn security_refusals() {
        let bomb = "<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [<!ENTITY lol \"lol\"><!ENTITY lol2 \"&lol;&lol;&lol;\">]>\n<ChoregrapheBox xar_version=\"3\"><Box name=\"&lol2;\"/></ChoregrapheBox>";
        let err = read_err(bomb);
        assert!(err.starts_with("t.xar:2:1: document type declaration (`<!DOCTYPE …>`) refused"), "{err}");
        let deep = format!("<ChoregrapheBox xar_version=\"3\">{}", "<Box>".repeat(300));
        assert!(read_err(&deep).contains("nested more than 256 levels"));
        let many: String = (0..MAX_CURVES + 1).map(|_| "<ActuatorCurve actuator=\"HeadYaw\"/>").collect();
        let err = read_err(&doc(PROJECT, TL, &many));
        assert!(err.contains("more than 20000 ActuatorCurves"), "{err}");
        let err = read_err(&doc(PROJECT, TL, "<ActuatorCurve name=\"value\" mute=\"0\"/>"));
        assert!(err.contains("ActuatorCurve has no `actuator`"), "{err}");
    }

    #[test]
    fn generations_follow_the_markers() {
        let gen_of = |text: &str| read_ok(text).generation.unwrap();
        let body = curve("HeadYaw", "unit=\"0\"", "<Key frame=\"26\" value=\"1\" />\n");
        let script = "<script language=\"4\">\n            <content>\n                <![CDATA[]]>\n</content>\n        </script>";
        let c = doc(PROJECT, TL, &body).replace("<Timeline ", &format!("{script}\n<Timeline "));
        assert!(gen_of(&c).starts_with("gen C (2.1-2.5: aldebaran-robotics.com namespace"), "{}", gen_of(&c));
        let d = doc(
            &format!("<ChoregrapheProject xmlns=\"{NAMESPACE_SOFTBANK}\" xar_version=\"3\">"),
            TL,
            &body.replace(" recordable=\"1\"", ""),
        );
        assert_eq!(gen_of(&d), "gen D (2.8: ald.softbankrobotics.com namespace, no `recordable`)");
        let indented = c.replace("\n</content>", "\n      </content>");
        assert!(gen_of(&indented).starts_with("gen D (2.8: aldebaran-robotics.com namespace, indented `</content>`"));
        let b = doc(PROJECT, TL, &body.replace("unit=\"0\"", "unit=\"-1\""));
        assert_eq!(gen_of(&b), "gen B (1.14/2.0: aldebaran-robotics.com namespace, unit=\"-1\")");
        let b2 = doc(PROJECT, TL, &body).replace(" localization=\"8\"", "");
        assert!(gen_of(&b2).contains("boxes without `localization`"));
        let a = doc(PROJECT, &format!("{TL} scale=\"10\""), &body.replace(" unit=\"0\"", " alwaysVisible=\"0\""));
        assert_eq!(gen_of(&a), "gen A (≤ 1.12: Timeline `scale`, ActuatorCurve without `unit`)");
    }
}
