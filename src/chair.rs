//! The chair NAO sits on, as data: one type that the planner, the check,
//! the sweep and the simulation all take.
//!
//! A chair is a seat surface `height_m` above the floor, `depth_m` deep and
//! `width_m` wide, centred on the robot's midline, built as a **stool** (a
//! seat board `board_thickness_m` thick on four square corner legs: the feet
//! can go under the seat) or a **box** (solid from the floor to the seat: the
//! feet must stay in front of it), optionally with a backrest. Where the
//! robot sits on it is part of the chair's description too:
//! `hip_behind_edge_m`, how far the hip pitch axes are behind the seat's
//! front edge.
//!
//! On the command line a chair comes from `--chair CM`, `--chair-style`,
//! `--hip-behind-edge CM`, or from a file (`--chair-file chair.toml`, the same
//! fields in centimetres; [`Chair::from_toml`], `docs/chair-files.md`).
//!
//! Geometry: the chair's parts are boxes in the *ground frame* of the robot
//! (x forward of the ankles, y left, z up from the floor) once the seat's
//! front edge is placed at some x ([`Chair::parts`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Location};

/// How the chair is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ChairStyle {
    /// A solid block from the floor to the seat: the feet cannot go under it.
    Box,
    /// A seat board on four corner legs: the feet can be pulled back under
    /// the seat.
    Stool,
}

impl ChairStyle {
    pub fn name(self) -> &'static str {
        match self {
            ChairStyle::Box => "box",
            ChairStyle::Stool => "stool",
        }
    }
}

/// A backrest: a board standing on the seat's back edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Backrest {
    /// Top of the backrest above the seat surface, m.
    pub height_above_seat_m: f64,
    /// Thickness of the board, m.
    pub thickness_m: f64,
}

/// A rigid chair and where NAO sits on it, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Chair {
    pub style: ChairStyle,
    /// Seat surface above the floor, as measured.
    pub height_m: f64,
    /// How far the real seat may be from `height_m`, either way: how well it
    /// was measured. Plans are made and motions checked for the lowest seat
    /// it allows, [`Chair::lowest`] (docs/algorithm.md, "The seat height's
    /// tolerance").
    pub height_tolerance_m: f64,
    /// Seat depth, front edge to back edge.
    pub depth_m: f64,
    /// Seat width (across the robot).
    pub width_m: f64,
    /// How far the hip pitch axes sit behind the seat's front edge (negative:
    /// in front of it, the thighs resting on the edge).
    pub hip_behind_edge_m: f64,
    /// Thickness of a stool's seat board (a box is solid).
    pub board_thickness_m: f64,
    /// Side of a stool's square legs.
    pub leg_side_m: f64,
    pub backrest: Option<Backrest>,
    /// Friction coefficient of the seat (and every other chair surface).
    pub friction: f64,
}

/// Defaults of a chair: a 20 x 30 cm seat measured to 0.5 cm, the hips 1 cm
/// behind the front edge, a 2 cm board on 2 cm legs, no backrest, friction 0.5 (lacquered
/// wood against NAO's plastic shells).
pub mod defaults {
    pub const DEPTH_M: f64 = 0.20;
    /// A seat height measured to half a centimetre.
    pub const HEIGHT_TOLERANCE_M: f64 = 0.005;
    pub const WIDTH_M: f64 = 0.30;
    pub const HIP_BEHIND_EDGE_M: f64 = 0.01;
    pub const BOARD_THICKNESS_M: f64 = 0.02;
    pub const LEG_SIDE_M: f64 = 0.02;
    pub const FRICTION: f64 = 0.5;
}

/// One solid part of a placed chair: an axis-aligned box in the ground
/// frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ChairPart {
    /// `seat board`, `front-left leg`, `box`, `backrest`, ...
    pub name: &'static str,
    /// Centre, m.
    pub center_m: [f64; 3],
    /// Half extents, m.
    pub half_m: [f64; 3],
}

impl ChairPart {
    /// The top face's height, m.
    pub fn top_m(&self) -> f64 {
        self.center_m[2] + self.half_m[2]
    }

    /// The front face's x, m.
    pub fn front_m(&self) -> f64 {
        self.center_m[0] + self.half_m[0]
    }
}

impl Chair {
    /// A chair of `style` whose seat is `height_m` above the floor, with the
    /// [`defaults`].
    pub fn new(style: ChairStyle, height_m: f64) -> Chair {
        Chair {
            style,
            height_m,
            height_tolerance_m: defaults::HEIGHT_TOLERANCE_M,
            depth_m: defaults::DEPTH_M,
            width_m: defaults::WIDTH_M,
            hip_behind_edge_m: defaults::HIP_BEHIND_EDGE_M,
            board_thickness_m: defaults::BOARD_THICKNESS_M,
            leg_side_m: defaults::LEG_SIDE_M,
            backrest: None,
            friction: defaults::FRICTION,
        }
    }

    /// The same chair with another seat height.
    pub fn with_height(self, height_m: f64) -> Chair {
        Chair { height_m, ..self }
    }

    /// The chair with its seat as low as its tolerance allows, and exact:
    /// the chair plans are made and motions checked for. A position-
    /// controlled NAO whose seat is lower than its joint angles assume
    /// rests its hips on the seat only by rocking back onto its heels, which
    /// carries the CoM backwards (2-3 mm lower already tips the 11 cm plan
    /// over in simulation); on a higher seat it sits tilted forward with its
    /// feet pressed to the floor, and rises the same (docs/algorithm.md,
    /// "The seat height's tolerance").
    pub fn lowest(self) -> Chair {
        let height_m = self.height_m - self.height_tolerance_m;
        Chair { height_m, height_tolerance_m: 0.0, board_thickness_m: self.board_thickness_m.min(height_m), ..self }
    }

    /// Checks every dimension; the message names the field (in the file's
    /// centimetres) and says what is expected.
    pub fn validate(&self) -> Result<(), String> {
        let cm = |m: f64| crate::number::format_trimmed(m * 100.0, 3);
        let positive = |name: &str, v: f64, max: f64| {
            if v.is_finite() && v > 0.0 && v <= max {
                Ok(())
            } else {
                Err(format!("`{name}` must be more than 0 and at most {} cm, got {}", cm(max), cm(v)))
            }
        };
        positive("seat_height_cm", self.height_m, 1.0)?;
        let tolerance = self.height_tolerance_m;
        if !(tolerance.is_finite() && (0.0..=0.02).contains(&tolerance) && tolerance < 0.5 * self.height_m) {
            return Err(format!(
                "`height_tolerance_cm` must be 0 to 2 cm and less than half the seat height ({} cm), got {}",
                cm(self.height_m),
                cm(tolerance)
            ));
        }
        positive("seat_depth_cm", self.depth_m, 2.0)?;
        positive("seat_width_cm", self.width_m, 2.0)?;
        positive("leg_side_cm", self.leg_side_m, 0.5 * self.width_m.min(self.depth_m))?;
        if !(self.board_thickness_m.is_finite()
            && self.board_thickness_m > 0.0
            && self.board_thickness_m <= self.height_m)
        {
            return Err(format!(
                "`board_thickness_cm` must be more than 0 and at most the seat height ({} cm), got {}",
                cm(self.height_m),
                cm(self.board_thickness_m)
            ));
        }
        let edge = self.hip_behind_edge_m;
        if !(edge.is_finite() && edge > -0.05 && edge < self.depth_m) {
            return Err(format!(
                "`hip_behind_edge_cm` must be between -5 cm and the seat depth ({} cm), got {}",
                cm(self.depth_m),
                cm(edge)
            ));
        }
        if !(self.friction.is_finite() && (0.0..=3.0).contains(&self.friction)) {
            return Err(format!("`friction` must be between 0 and 3, got {}", self.friction));
        }
        if let Some(b) = self.backrest {
            positive("backrest.height_above_seat_cm", b.height_above_seat_m, 2.0)?;
            positive("backrest.thickness_cm", b.thickness_m, 0.5 * self.depth_m)?;
        }
        Ok(())
    }

    /// What NAO sits on, with the seat's front edge at `front_x_m`: the seat
    /// board of a stool, the block of a box (the first of [`Chair::parts`]).
    pub fn seat(&self, front_x_m: f64) -> ChairPart {
        let (h, d, w) = (self.height_m, self.depth_m, self.width_m);
        let cx = front_x_m - 0.5 * d;
        match self.style {
            ChairStyle::Box => {
                ChairPart { name: "box", center_m: [cx, 0.0, 0.5 * h], half_m: [0.5 * d, 0.5 * w, 0.5 * h] }
            }
            ChairStyle::Stool => {
                let t = self.board_thickness_m.min(h);
                ChairPart { name: "seat board", center_m: [cx, 0.0, h - 0.5 * t], half_m: [0.5 * d, 0.5 * w, 0.5 * t] }
            }
        }
    }

    /// The chair's solid parts with the seat's front edge at `front_x_m` and
    /// the seat centred on y = 0, ground frame; the first is the seat.
    pub fn parts(&self, front_x_m: f64) -> Vec<ChairPart> {
        let (h, d, w) = (self.height_m, self.depth_m, self.width_m);
        // Seat, four legs, backrest.
        let mut parts = Vec::with_capacity(6);
        parts.push(self.seat(front_x_m));
        if self.style == ChairStyle::Stool {
            let leg_h = h - self.board_thickness_m.min(h);
            if leg_h > 0.0 {
                let s = 0.5 * self.leg_side_m;
                let legs = [
                    ("front-left leg", front_x_m - s, 0.5 * w - s),
                    ("front-right leg", front_x_m - s, s - 0.5 * w),
                    ("back-left leg", front_x_m - d + s, 0.5 * w - s),
                    ("back-right leg", front_x_m - d + s, s - 0.5 * w),
                ];
                for (name, x, y) in legs {
                    parts.push(ChairPart { name, center_m: [x, y, 0.5 * leg_h], half_m: [s, s, 0.5 * leg_h] });
                }
            }
        }
        if let Some(b) = self.backrest {
            let t = b.thickness_m;
            parts.push(ChairPart {
                name: "backrest",
                center_m: [front_x_m - d + 0.5 * t, 0.0, h + 0.5 * b.height_above_seat_m],
                half_m: [0.5 * t, 0.5 * w, 0.5 * b.height_above_seat_m],
            });
        }
        parts
    }

    /// Reads a chair file (`docs/chair-files.md`); also says whether it
    /// gives where the hips sit (`hip_behind_edge_cm`; if not, the default,
    /// and the planner may choose).
    pub fn from_file(path: &Path) -> Result<(Chair, bool), Error> {
        let text = crate::io::read_text(path, crate::io::MAX_DESCRIPTION_BYTES)?;
        Chair::from_toml(&text, &path.display().to_string())
    }

    /// Parses a chair file's text ([`Chair::from_file`]); `origin` names it
    /// in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<(Chair, bool), Error> {
        let file: ChairFile = toml::from_str(text).map_err(|e| Error::toml(origin, text, &e))?;
        let chair = file.chair();
        chair
            .validate()
            .map_err(|message| Error::Invalid { location: Some(field_location(text, origin, &message)), message })?;
        Ok((chair, file.hip_behind_edge_cm.is_some()))
    }
}

impl Chair {
    /// Where this chair's front edge goes in the world, for a motion of
    /// `samples` samples: `hip_x_m(k)` is the hip axes' x at sample `k` in
    /// the world, `gap_m(k, front_x_m)` how far the parts NAO sits on are
    /// above the seat at sample `k` with the front edge at `front_x_m`. The
    /// chair stands where the hips first rest on it, `hip_behind_edge_m`
    /// behind its front edge: at the start if the first pose sits within a
    /// centimetre of the seat, else at the end if the last one does (a
    /// sit-down motion ends where its plan put the seat), else at the first
    /// sample within 2 mm of it, else under the first pose.
    pub fn front_edge_x_m(
        &self,
        samples: usize,
        hip_x_m: impl Fn(usize) -> f64,
        gap_m: impl Fn(usize, f64) -> f64,
    ) -> f64 {
        let under = |k: usize| hip_x_m(k) + self.hip_behind_edge_m;
        if samples == 0 || gap_m(0, under(0)) <= 0.01 {
            return under(0);
        }
        let last = samples - 1;
        if gap_m(last, under(last)) <= 0.01 {
            return under(last);
        }
        (1..samples).find(|&k| gap_m(k, under(k)) <= 0.002).map_or(under(0), under)
    }
}

/// What a seat height's tolerance means for a plan, for people: ` (planned
/// for its lowest, 10.5 cm: measured to +/- 0.5 cm)`, nothing for an exact
/// height.
pub fn tolerance_words(height_m: f64, tolerance_m: f64) -> String {
    if tolerance_m <= 0.0 {
        return String::new();
    }
    let cm = |m: f64| crate::number::format_g(m * 100.0, 6);
    format!(" (planned for its lowest, {} cm: measured to +/- {} cm)", cm(height_m - tolerance_m), cm(tolerance_m))
}

/// How high above its seated height (level thighs on the seat) a hip axis
/// may be and still count as sitting, m: a standing robot's hips are 5 cm
/// or more above it, a seated one's within 2 cm even with sloping thighs.
pub const HIP_RAISED_M: f64 = 0.03;

/// The gap [`Chair::front_edge_x_m`] takes for one sample: the shells' gap
/// to the seat (`shell_gap_m`; `None` without seat shells), unless the hip
/// axis is [`HIP_RAISED_M`] above its seated height (`hip_above_seated_m`),
/// when the robot is standing whatever its legs cross (a seat placed under
/// a standing robot's hips cuts through its thighs).
pub fn sitting_gap_m(shell_gap_m: Option<f64>, hip_above_seated_m: f64) -> f64 {
    match shell_gap_m {
        Some(g) if hip_above_seated_m <= HIP_RAISED_M => g,
        Some(g) => g.max(hip_above_seated_m),
        None => hip_above_seated_m,
    }
}

/// Where the field a validation message names (its first backticked name,
/// `backrest.thickness_cm` as `thickness_cm` under `[backrest]`) is set in
/// the chair file; the whole file if it is not found there.
fn field_location(text: &str, origin: &str, message: &str) -> Location {
    let name = message.split('`').nth(1).unwrap_or_default();
    let (table, key) = name.rsplit_once('.').unwrap_or(("", name));
    let mut current = "";
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(header) = trimmed.strip_prefix('[') {
            current = header.split(']').next().unwrap_or_default().trim();
            continue;
        }
        let Some(rest) = trimmed.strip_prefix(key) else { continue };
        if current == table && !key.is_empty() && rest.trim_start().starts_with('=') {
            let column = line.chars().count() - trimmed.chars().count() + 1;
            return Location::at(origin, i + 1, column);
        }
    }
    Location::file(origin)
}

/// The chair file: the command line's fields, centimetres.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChairFile {
    style: ChairStyle,
    seat_height_cm: f64,
    #[serde(default = "default_cm::height_tolerance")]
    height_tolerance_cm: f64,
    #[serde(default = "default_cm::depth")]
    seat_depth_cm: f64,
    #[serde(default = "default_cm::width")]
    seat_width_cm: f64,
    hip_behind_edge_cm: Option<f64>,
    #[serde(default = "default_cm::board")]
    board_thickness_cm: f64,
    #[serde(default = "default_cm::leg")]
    leg_side_cm: f64,
    #[serde(default = "default_friction")]
    friction: f64,
    backrest: Option<BackrestFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BackrestFile {
    height_above_seat_cm: f64,
    #[serde(default = "default_cm::board")]
    thickness_cm: f64,
}

mod default_cm {
    use super::defaults;
    pub fn height_tolerance() -> f64 {
        defaults::HEIGHT_TOLERANCE_M * 100.0
    }
    pub fn depth() -> f64 {
        defaults::DEPTH_M * 100.0
    }
    pub fn width() -> f64 {
        defaults::WIDTH_M * 100.0
    }
    pub fn hip_behind_edge() -> f64 {
        defaults::HIP_BEHIND_EDGE_M * 100.0
    }
    pub fn board() -> f64 {
        defaults::BOARD_THICKNESS_M * 100.0
    }
    pub fn leg() -> f64 {
        defaults::LEG_SIDE_M * 100.0
    }
}

fn default_friction() -> f64 {
    defaults::FRICTION
}

impl ChairFile {
    fn chair(&self) -> Chair {
        let m = |cm: f64| cm / 100.0;
        Chair {
            style: self.style,
            height_m: m(self.seat_height_cm),
            height_tolerance_m: m(self.height_tolerance_cm),
            depth_m: m(self.seat_depth_cm),
            width_m: m(self.seat_width_cm),
            hip_behind_edge_m: m(self.hip_behind_edge_cm.unwrap_or(default_cm::hip_behind_edge())),
            board_thickness_m: m(self.board_thickness_cm),
            leg_side_m: m(self.leg_side_cm),
            backrest: self
                .backrest
                .as_ref()
                .map(|b| Backrest { height_above_seat_m: m(b.height_above_seat_cm), thickness_m: m(b.thickness_cm) }),
            friction: self.friction,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stool_is_a_seat_board_on_four_corner_legs() {
        let chair = Chair::new(ChairStyle::Stool, 0.11);
        let parts = chair.parts(0.05);
        assert_eq!(parts.len(), 5);
        let seat = parts[0];
        assert_eq!(seat.name, "seat board");
        // The seat's top face is the chair height, its front edge at x = 0.05.
        assert!((seat.top_m() - 0.11).abs() < 1e-12);
        assert!((seat.front_m() - 0.05).abs() < 1e-12);
        assert!((2.0 * seat.half_m[0] - chair.depth_m).abs() < 1e-12);
        for leg in &parts[1..] {
            let (c, h) = (leg.center_m, leg.half_m);
            // Legs stand on the floor, reach the board, and sit in its corners.
            assert!((c[2] - h[2]).abs() < 1e-12);
            assert!((leg.top_m() - (0.11 - chair.board_thickness_m)).abs() < 1e-12);
            assert!((c[1].abs() + h[1] - 0.5 * chair.width_m).abs() < 1e-12);
            let front = (leg.front_m() - 0.05).abs() < 1e-12;
            let back = (c[0] - h[0] - (0.05 - chair.depth_m)).abs() < 1e-12;
            assert!(front || back, "leg at {c:?}");
            assert_eq!(leg.name.contains("front"), front, "{}", leg.name);
        }
        // Room for the feet under the seat: the legs are wider apart than the
        // soles' outer edges (10 cm from the midline).
        assert!(parts[1..].iter().all(|p| p.center_m[1].abs() - p.half_m[1] > 0.10));
    }

    #[test]
    fn a_box_is_solid_to_the_floor_and_a_backrest_stands_on_the_back_edge() {
        let mut chair = Chair::new(ChairStyle::Box, 0.09);
        chair.backrest = Some(Backrest { height_above_seat_m: 0.25, thickness_m: 0.02 });
        let parts = chair.parts(0.0);
        assert_eq!(parts.len(), 2);
        let b = parts[0];
        assert!((b.center_m[2] - b.half_m[2]).abs() < 1e-12 && (b.top_m() - 0.09).abs() < 1e-12);
        let back = parts[1];
        assert_eq!(back.name, "backrest");
        assert!((back.center_m[2] - back.half_m[2] - 0.09).abs() < 1e-12 && (back.top_m() - 0.34).abs() < 1e-12);
        assert!((back.center_m[0] - back.half_m[0] + chair.depth_m).abs() < 1e-12, "flush with the back edge");
        // `seat` is the first part, without building the others.
        for style in [ChairStyle::Box, ChairStyle::Stool] {
            let chair = Chair { style, ..chair };
            assert_eq!(chair.seat(0.037), chair.parts(0.037)[0]);
        }
    }

    #[test]
    fn chair_files_read_the_flags_fields_in_centimetres() {
        let (chair, placed) = Chair::from_toml(
            "style = \"stool\"\nseat_height_cm = 10.5\nhip_behind_edge_cm = 1.5\nboard_thickness_cm = 4\nfriction = 0.4\n\
             [backrest]\nheight_above_seat_cm = 30\n",
            "chair.toml",
        )
        .unwrap();
        assert!(placed);
        let (default, placed) = Chair::from_toml("style = \"box\"\nseat_height_cm = 10\n", "chair.toml").unwrap();
        assert!(!placed && default.hip_behind_edge_m == defaults::HIP_BEHIND_EDGE_M);
        assert_eq!(chair.style, ChairStyle::Stool);
        assert!((chair.height_m - 0.105).abs() < 1e-12 && (chair.hip_behind_edge_m - 0.015).abs() < 1e-12);
        assert!((chair.board_thickness_m - 0.04).abs() < 1e-12 && chair.friction == 0.4);
        assert_eq!(chair.depth_m, defaults::DEPTH_M);
        assert!((chair.backrest.unwrap().height_above_seat_m - 0.30).abs() < 1e-12);
    }

    #[test]
    fn bad_chair_files_name_the_field() {
        let err = |text: &str| Chair::from_toml(text, "chair.toml").unwrap_err().to_string();
        let e = err("style = \"stool\"\nseat_height_cm = 10\nboard_thickness_cm = 12\n");
        assert!(e.contains("chair.toml") && e.contains("`board_thickness_cm`") && e.contains("12"), "{e}");
        let e = err("style = \"stool\"\nseat_height_cm = -3\n");
        assert!(e.contains("`seat_height_cm`") && e.contains("-3"), "{e}");
        let e = err("style = \"stool\"\nseat_height = 10\n");
        assert!(e.contains("seat_height") && e.contains("chair.toml:2"), "{e}");
        let e = err("style = \"bench\"\nseat_height_cm = 10\n");
        assert!(e.contains("bench"), "{e}");
        assert!(!e.contains('\n'), "one line: {e}");
        let e = err("style = \"stool\"\nseat_height_cm = 10\nheight_tolerance_cm = 6\n");
        assert!(e.contains("chair.toml:3:1") && e.contains("`height_tolerance_cm`"), "{e}");
    }

    #[test]
    fn plans_take_the_lowest_seat_the_tolerance_allows() {
        let (chair, _) =
            Chair::from_toml("style = \"stool\"\nseat_height_cm = 11\nheight_tolerance_cm = 0.3\n", "c.toml").unwrap();
        assert!((chair.height_tolerance_m - 0.003).abs() < 1e-12);
        let low = chair.lowest();
        assert!((low.height_m - 0.107).abs() < 1e-12 && low.height_tolerance_m == 0.0);
        assert_eq!(low.lowest(), low, "the lowest seat is exact");
        let (default, _) = Chair::from_toml("style = \"box\"\nseat_height_cm = 10\n", "c.toml").unwrap();
        assert_eq!(default.height_tolerance_m, defaults::HEIGHT_TOLERANCE_M);
        // A board never ends up thicker than the lowered seat is high.
        let thin = Chair { board_thickness_m: 0.02, ..Chair::new(ChairStyle::Stool, 0.022) };
        assert!((thin.lowest().board_thickness_m - 0.017).abs() < 1e-12);
    }
}
