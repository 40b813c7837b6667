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
//!
//! This file walks the elements (boxes, timelines) and builds the items;
//! `curves.rs` reads the curves, their keys and tangents.

mod curves;
#[cfg(test)]
mod tests;

use std::f64::consts::PI;

use super::xml::{Attr, Element, Node, XmlReader};
use super::{BoxPlan, InputFormat, Item, ReadMotion};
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
    /// A box's `<script>`.
    Script,
    Content,
    Other,
}

/// The text of a box's script (its `<content>`), where it starts.
struct Script {
    path: String,
    offset: usize,
    text: String,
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
    /// The box script being read, if inside one's `<content>`.
    script: Option<Script>,
    scripts: Vec<Script>,
    origin: &'a str,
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
            script: None,
            scripts: Vec::new(),
            origin,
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
                        self.scripts.extend(self.script.take());
                    }
                    self.close(ctx)?;
                }
                Node::Text { text, .. } => {
                    if let Some(script) = &mut self.script {
                        script.text.push_str(&text.get());
                    }
                }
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
            ("script", Ctx::Box) => Ctx::Script,
            ("content", Ctx::Script) => {
                let path = self.boxes.join("/");
                self.script = Some(Script { path, offset: e.offset, text: String::new() });
                Ctx::Content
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
            Ctx::Root | Ctx::Timeline(_) | Ctx::ActuatorList(_) | Ctx::Script | Ctx::Content | Ctx::Other => {}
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

    fn finish(mut self) -> Result<ReadMotion, Error> {
        let mut items: Vec<(usize, Item)> = Vec::new();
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
            items.push((tl.offset, Item::new(Some(name), timeline)));
        }
        for script in std::mem::take(&mut self.scripts) {
            items.extend(self.box_plans(script, &mut warnings));
        }
        // In file order: a box's plans where its script is.
        items.sort_by_key(|(offset, _)| *offset);
        let items = items.into_iter().map(|(_, item)| item).collect();
        if self.orphan_keys > 0 {
            warnings.push(format!("{} key(s) in an ActuatorList outside any Timeline were not read", self.orphan_keys));
        }
        let warnings = warnings.iter().map(|w| super::xml::printable(w)).collect();
        Ok(ReadMotion { format: InputFormat::Xar, generation: Some(self.markers.classify()), items, warnings })
    }
}

impl Parser<'_> {
    /// The plans of a box stsc wrote (its script holds one export per chair
    /// height and `PLANS.append((cm, names, times, keys, ...))` for each,
    /// [`super::python::read_box_plans`]), each an item named `<box> <cm>
    /// cm`, with the script's offset; nothing for any other script. A
    /// script that cannot be read is a warning: the box still loads.
    fn box_plans(&self, script: Script, warnings: &mut Vec<String>) -> Vec<(usize, Item)> {
        if !script.text.contains("\nPLANS.append((") {
            return Vec::new();
        }
        let origin = format!("{} (the script of box `{}`)", self.origin, script.path);
        let motion = match super::python::read_box_plans(&script.text, &origin) {
            Ok(m) => m,
            Err(e) => {
                warnings.push(format!("box `{}`: its plans could not be read: {e}", script.path));
                return Vec::new();
            }
        };
        warnings.extend(motion.warnings.into_iter().map(|w| format!("box `{}`: {w}", script.path)));
        let path = &script.path;
        motion
            .items
            .into_iter()
            .filter_map(|item| {
                let plan = item.plan.clone()?;
                let name = format!("{path} {}", item.name.as_deref().unwrap_or_default());
                Some((
                    script.offset,
                    Item { name: Some(name), plan: Some(BoxPlan { group: path.clone(), ..plan }), ..item },
                ))
            })
            .collect()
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
