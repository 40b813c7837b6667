//! The uncertainty model of robustness trials: what a real chair, robot
//! and floor may be, relative to what the plan assumes (docs/robustness.md).
//!
//! It is data of the robot description (its `[trials]` table, overridden by
//! a trials file); [`crate::trials`] draws each trial's world from it.

use std::path::Path;

use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::error::{Error, Location};

/// A closed range `[lo, hi]` a parameter is drawn from, uniformly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Span {
    pub lo: f64,
    pub hi: f64,
}

impl Span {
    pub const fn new(lo: f64, hi: f64) -> Span {
        Span { lo, hi }
    }

    /// A value from the range, `u` in [0, 1).
    pub fn at(self, u: f64) -> f64 {
        self.lo + u * (self.hi - self.lo)
    }

    pub fn contains(self, v: f64) -> bool {
        v >= self.lo && v <= self.hi
    }
}

/// The uncertainty model: what a real chair, robot and floor may be,
/// relative to what the plan assumes. Offsets are added to the nominal
/// value, scales multiply it, the others replace it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Uncertainty {
    /// Seat height offset, m.
    pub chair_height_m: Span,
    /// How much further behind the seat's front edge the hips are, m
    /// (where NAO sits, or the edge measured off).
    pub seat_edge_m: Span,
    /// A stool's seat board thickness, m (a box has none).
    pub board_thickness_m: Span,
    /// Scale of the body shells' radii and half extents (not the soles or
    /// the parts NAO sits on, whose size is the seat height's uncertainty;
    /// as [`crate::robot::Robot::enlarged_shells`]).
    pub shell_scale: Span,
    /// Scale of each link's mass (and inertia), drawn per link.
    pub link_mass_scale: Span,
    /// Offset of each link's centre of mass along each axis, m, drawn per
    /// link and axis.
    pub com_offset_m: Span,
    /// Friction coefficient of the soles on the floor.
    pub sole_friction: Span,
    /// Friction coefficient of the seat against the parts NAO sits on.
    pub seat_friction: Span,
    /// Scale of every motor's torque (worn motors): of the joint's
    /// `effort_n_m`, so of the servo's gain and of its cap alike.
    pub motor_torque_scale: Span,
    /// Servo latency, s ([`crate::simulate::SimOptions::latency_s`]).
    pub servo_latency_s: Span,
    /// Offset of each joint's seated (start) angle, rad, drawn per joint
    /// ([`crate::simulate::SimOptions::start_offsets_rad`]).
    pub seated_pose_rad: Span,
    /// Floor tilt about each horizontal axis, rad, drawn per axis
    /// ([`crate::simulate::SimOptions::floor_tilt_rad`]).
    pub floor_tilt_rad: Span,
}

impl Default for Uncertainty {
    /// The model of issue 11: chair height +-0.5 cm, seat edge +-1.5 cm,
    /// board 1.5-4 cm, shells +-20 %, link masses +-10 % with CoM offsets
    /// +-5 mm, friction 0.4-1.0, motor torque 70-100 %, latency 0-40 ms,
    /// seated pose +-2 deg per joint, floor tilt +-1 deg.
    fn default() -> Uncertainty {
        let deg = std::f64::consts::PI / 180.0;
        Uncertainty {
            chair_height_m: Span::new(-0.005, 0.005),
            seat_edge_m: Span::new(-0.015, 0.015),
            board_thickness_m: Span::new(0.015, 0.04),
            shell_scale: Span::new(0.8, 1.2),
            link_mass_scale: Span::new(0.9, 1.1),
            com_offset_m: Span::new(-0.005, 0.005),
            sole_friction: Span::new(0.4, 1.0),
            seat_friction: Span::new(0.4, 1.0),
            motor_torque_scale: Span::new(0.7, 1.0),
            servo_latency_s: Span::new(0.0, 0.04),
            seated_pose_rad: Span::new(-2.0 * deg, 2.0 * deg),
            floor_tilt_rad: Span::new(-deg, deg),
        }
    }
}

/// The parameters' names (the TOML keys), what bounds a range must keep,
/// and how to get at each range.
type Field = (&'static str, f64, f64, fn(&mut Uncertainty) -> &mut Span);

const FIELDS: [Field; 12] = [
    ("chair_height_m", -0.05, 0.05, |u| &mut u.chair_height_m),
    ("seat_edge_m", -0.05, 0.05, |u| &mut u.seat_edge_m),
    ("board_thickness_m", 0.001, 0.2, |u| &mut u.board_thickness_m),
    ("shell_scale", 0.1, 3.0, |u| &mut u.shell_scale),
    ("link_mass_scale", 0.1, 3.0, |u| &mut u.link_mass_scale),
    ("com_offset_m", -0.05, 0.05, |u| &mut u.com_offset_m),
    ("sole_friction", 0.0, 3.0, |u| &mut u.sole_friction),
    ("seat_friction", 0.0, 3.0, |u| &mut u.seat_friction),
    ("motor_torque_scale", 0.0, 1.0, |u| &mut u.motor_torque_scale),
    ("servo_latency_s", 0.0, 0.5, |u| &mut u.servo_latency_s),
    ("seated_pose_rad", -0.3, 0.3, |u| &mut u.seated_pose_rad),
    ("floor_tilt_rad", -0.2, 0.2, |u| &mut u.floor_tilt_rad),
];

/// A `[trials]` table (robot description) or trials file as written: any
/// of the parameters, each `[lo, hi]`; what it leaves out stays.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintySpec {
    chair_height_m: Option<Spanned<[f64; 2]>>,
    seat_edge_m: Option<Spanned<[f64; 2]>>,
    board_thickness_m: Option<Spanned<[f64; 2]>>,
    shell_scale: Option<Spanned<[f64; 2]>>,
    link_mass_scale: Option<Spanned<[f64; 2]>>,
    com_offset_m: Option<Spanned<[f64; 2]>>,
    sole_friction: Option<Spanned<[f64; 2]>>,
    seat_friction: Option<Spanned<[f64; 2]>>,
    motor_torque_scale: Option<Spanned<[f64; 2]>>,
    servo_latency_s: Option<Spanned<[f64; 2]>>,
    seated_pose_rad: Option<Spanned<[f64; 2]>>,
    floor_tilt_rad: Option<Spanned<[f64; 2]>>,
}

impl UncertaintySpec {
    fn entries(&self) -> [&Option<Spanned<[f64; 2]>>; 12] {
        [
            &self.chair_height_m,
            &self.seat_edge_m,
            &self.board_thickness_m,
            &self.shell_scale,
            &self.link_mass_scale,
            &self.com_offset_m,
            &self.sole_friction,
            &self.seat_friction,
            &self.motor_torque_scale,
            &self.servo_latency_s,
            &self.seated_pose_rad,
            &self.floor_tilt_rad,
        ]
    }

    /// `base` with the ranges this spec gives, each checked: finite,
    /// `lo <= hi`, within the parameter's bounds. `origin` and `text` are
    /// the file's name and contents, for the error's location.
    pub fn apply(&self, base: &Uncertainty, origin: &str, text: &str) -> Result<Uncertainty, Error> {
        let mut out = *base;
        for ((name, min, max, get), entry) in FIELDS.iter().zip(self.entries()) {
            let Some(spanned) = entry else { continue };
            let [lo, hi] = *spanned.get_ref();
            if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo >= *min && hi <= *max) {
                return Err(Error::Invalid {
                    location: Some(Location::from_offset(origin, text, spanned.span().start)),
                    message: format!(
                        "`{name}` must be `[lo, hi]` with {} <= lo <= hi <= {}, got [{lo}, {hi}]",
                        crate::number::format_trimmed(*min, 6),
                        crate::number::format_trimmed(*max, 6)
                    ),
                });
            }
            *get(&mut out) = Span::new(lo, hi);
        }
        Ok(out)
    }
}

impl Uncertainty {
    /// The ranges by name, in the model's order.
    pub fn ranges(&self) -> Vec<(&'static str, Span)> {
        let mut copy = *self;
        FIELDS.iter().map(|(name, _, _, get)| (*name, *get(&mut copy))).collect()
    }

    /// `self` overridden by a trials file (TOML, the keys of a `[trials]`
    /// table at its top level).
    pub fn with_file(&self, path: &Path) -> Result<Uncertainty, Error> {
        let text = crate::io::read_text(path, crate::io::MAX_DESCRIPTION_BYTES)?;
        self.with_toml(&text, &path.display().to_string())
    }

    /// `self` overridden by the TOML `text` of a trials file named `origin`.
    pub fn with_toml(&self, text: &str, origin: &str) -> Result<Uncertainty, Error> {
        let spec: UncertaintySpec = toml::from_str(text).map_err(|e| Error::toml(origin, text, &e))?;
        spec.apply(self, origin, text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trials_file_overrides_what_it_gives_and_refuses_bad_ranges() {
        let base = Uncertainty::default();
        let u = base.with_toml("servo_latency_s = [0.01, 0.02]\n", "t.toml").unwrap();
        assert_eq!(u.servo_latency_s, Span::new(0.01, 0.02));
        assert_eq!(u.sole_friction, base.sole_friction);
        let e = base.with_toml("sole_friction = [0.9, 0.4]\n", "t.toml").unwrap_err().to_string();
        assert!(e.starts_with("t.toml:1:17: `sole_friction` must be"), "{e}");
        let e = base.with_toml("sole_fiction = [0.4, 0.9]\n", "t.toml").unwrap_err().to_string();
        assert!(e.contains("t.toml:1:1") && e.contains("sole_fiction"), "{e}");
    }
}
