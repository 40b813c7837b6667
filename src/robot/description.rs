//! Reading a robot description: the built-in ones, a TOML file, their
//! schema and validation into a [`Robot`] (docs/robot-files.md).
//!
//! Above the data it builds: a knee height the file leaves out is derived
//! by forward kinematics ([`knee_height_with_vertical_shank`]).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

use nalgebra::{Unit, Vector3};
use serde::Deserialize;
use toml::Spanned;

use super::kinematics::knee_height_with_vertical_shank;
use super::uncertainty::{Uncertainty, UncertaintySpec};
use super::*;
use crate::error::{Error, Location};
use crate::timeline::CurveUnit;

const NAO_V5_TOML: &str = include_str!("../../robots/nao-v5.toml");
const NAO_V6_TOML: &str = include_str!("../../robots/nao-v6.toml");
const PAPER_TOML: &str = include_str!("../../robots/paper.toml");

impl Robot {
    /// The built-in NAO V5 whole-body description (parsed once per process).
    pub fn nao_v5() -> Robot {
        static NAO_V5: OnceLock<Robot> = OnceLock::new();
        NAO_V5
            .get_or_init(|| {
                Robot::from_toml(NAO_V5_TOML, "robots/nao-v5.toml").expect("the built-in nao-v5 description is valid")
            })
            .clone()
    }

    /// The built-in NAO V6 whole-body description: V5's links with the V6
    /// head and motor speeds (parsed once per process).
    pub fn nao_v6() -> Robot {
        static NAO_V6: OnceLock<Robot> = OnceLock::new();
        NAO_V6
            .get_or_init(|| {
                Robot::from_toml(NAO_V6_TOML, "robots/nao-v6.toml").expect("the built-in nao-v6 description is valid")
            })
            .clone()
    }

    /// The built-in description of the paper's HAT model (parsed once per
    /// process).
    pub fn paper() -> Robot {
        static PAPER: OnceLock<Robot> = OnceLock::new();
        PAPER
            .get_or_init(|| {
                Robot::from_toml(PAPER_TOML, "robots/paper.toml").expect("the built-in paper description is valid")
            })
            .clone()
    }

    /// Loads a built-in description or a file.
    pub fn load(source: &RobotSource) -> Result<Robot, Error> {
        match source {
            RobotSource::Builtin("paper") => Ok(Robot::paper()),
            RobotSource::Builtin("nao-v6") => Ok(Robot::nao_v6()),
            RobotSource::Builtin(_) => Ok(Robot::nao_v5()),
            RobotSource::File(path) => Robot::from_file(path),
        }
    }

    /// Reads and validates a robot file.
    pub fn from_file(path: &Path) -> Result<Robot, Error> {
        let text = crate::io::read_text(path, crate::io::MAX_DESCRIPTION_BYTES)?;
        Robot::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates a description; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Robot, Error> {
        let file: RobotFile = toml::from_str(text).map_err(|e| Error::toml(origin, text, &e))?;
        build(file, origin, text)
    }
}

// ---------------------------------------------------------------------------
// The file schema.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: String,
    description: String,
    root: String,
    links: Vec<LinkSpec>,
    joints: Vec<JointSpec>,
    frames: Vec<FrameSpec>,
    sole: SoleOutline,
    seat: SeatSpec,
    #[serde(default)]
    shells: Vec<ShellSpec>,
    #[serde(default)]
    postures: BTreeMap<String, BTreeMap<String, Spanned<f64>>>,
    estimate: Estimate,
    planner: PlannerSettings,
    #[serde(default)]
    trials: Option<UncertaintySpec>,
    #[serde(default)]
    runtime: super::RuntimeSettings,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LinkSpec {
    name: Spanned<String>,
    mass_kg: f64,
    com_m: [f64; 3],
    inertia_kg_m2: Option<Inertia>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointSpec {
    name: Spanned<String>,
    parent: String,
    child: String,
    origin_m: [f64; 3],
    axis: [f64; 3],
    lower_rad: f64,
    upper_rad: f64,
    effort_n_m: f64,
    velocity_rad_s: f64,
    #[serde(default)]
    unit: UnitSpec,
}

#[derive(Debug, Default, Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum UnitSpec {
    #[default]
    Radian,
    Ratio,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameSpec {
    name: Spanned<String>,
    link: String,
    origin_m: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShellSpec {
    name: Spanned<String>,
    link: String,
    role: ShellRole,
    sphere: Option<SphereSpec>,
    capsule: Option<CapsuleSpec>,
    #[serde(rename = "box")]
    cuboid: Option<BoxSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereSpec {
    center_m: [f64; 3],
    radius_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CapsuleSpec {
    a_m: [f64; 3],
    b_m: [f64; 3],
    radius_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxSpec {
    center_m: [f64; 3],
    half_m: [f64; 3],
}

impl ShellSpec {
    /// The one shape the entry gives, checked.
    fn shape(&self) -> Result<Shape, String> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let length = |v: f64| v.is_finite() && v > 0.0 && v < 1.0;
        match (&self.sphere, &self.capsule, &self.cuboid) {
            (Some(s), None, None) if finite(&s.center_m) && length(s.radius_m) => {
                Ok(Shape::Sphere { center_m: Vector3::from(s.center_m), radius_m: s.radius_m })
            }
            (None, Some(c), None) if finite(&c.a_m) && finite(&c.b_m) && length(c.radius_m) => {
                Ok(Shape::Capsule { a_m: Vector3::from(c.a_m), b_m: Vector3::from(c.b_m), radius_m: c.radius_m })
            }
            (None, None, Some(b)) if finite(&b.center_m) && b.half_m.iter().all(|h| length(*h)) => {
                Ok(Shape::Cuboid { center_m: Vector3::from(b.center_m), half_m: Vector3::from(b.half_m) })
            }
            (None, None, None) => Err("give one of `sphere`, `capsule` or `box`".into()),
            (s, c, b) if [s.is_some(), c.is_some(), b.is_some()].iter().filter(|x| **x).count() > 1 => {
                Err("give only one of `sphere`, `capsule` or `box`".into())
            }
            _ => Err("coordinates must be finite and sizes between 0 and 1 m".into()),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SeatSpec {
    hip_above_seat_m: f64,
    knee_height_m: Option<f64>,
    reference_hip_rad: f64,
    reference_knee_rad: f64,
}

fn build(file: RobotFile, origin: &str, text: &str) -> Result<Robot, Error> {
    let at = |span: std::ops::Range<usize>| Location::from_offset(origin, text, span.start);
    let bad = |loc: Location, msg: String| Error::Invalid { location: Some(loc), message: msg };
    let whole = || Location::file(origin);

    let mut links = Vec::with_capacity(file.links.len());
    for l in &file.links {
        let name = l.name.get_ref().clone();
        if links.iter().any(|x: &Link| x.name == name) {
            return Err(bad(at(l.name.span()), format!("link `{name}` is defined twice")));
        }
        if !(l.mass_kg.is_finite() && l.mass_kg >= 0.0) {
            return Err(bad(
                at(l.name.span()),
                format!("link `{name}`: `mass_kg` must be a finite number >= 0, got {}", l.mass_kg),
            ));
        }
        if l.com_m.iter().any(|v| !v.is_finite()) {
            return Err(bad(at(l.name.span()), format!("link `{name}`: `com_m` must be finite")));
        }
        links.push(Link { name, mass_kg: l.mass_kg, com_m: Vector3::from(l.com_m), inertia_kg_m2: l.inertia_kg_m2 });
    }
    let link_of = |name: &str| links.iter().position(|l: &Link| l.name == name);
    let root = link_of(&file.root)
        .ok_or_else(|| bad(whole(), format!("`root` names link `{}`, which is not defined", file.root)))?;

    let mut joints: Vec<Joint> = Vec::with_capacity(file.joints.len());
    for j in &file.joints {
        let name = j.name.get_ref().clone();
        let loc = || at(j.name.span());
        if joints.iter().any(|x| x.name == name) {
            return Err(bad(loc(), format!("joint `{name}` is defined twice")));
        }
        let parent = link_of(&j.parent)
            .ok_or_else(|| bad(loc(), format!("joint `{name}`: parent link `{}` is not defined", j.parent)))?;
        let child = link_of(&j.child)
            .ok_or_else(|| bad(loc(), format!("joint `{name}`: child link `{}` is not defined", j.child)))?;
        if child == root {
            return Err(bad(loc(), format!("joint `{name}`: the root link `{}` cannot be a child", file.root)));
        }
        if let Some(other) = joints.iter().find(|x| x.child == child) {
            return Err(bad(
                loc(),
                format!("joint `{name}`: link `{}` is already the child of joint `{}`", j.child, other.name),
            ));
        }
        let axis = Vector3::from(j.axis);
        if !(axis.iter().all(|v| v.is_finite()) && axis.norm() > 1e-9) {
            return Err(bad(loc(), format!("joint `{name}`: `axis` must be a non-zero finite vector")));
        }
        let finite = [j.lower_rad, j.upper_rad, j.effort_n_m, j.velocity_rad_s].iter().all(|v| v.is_finite())
            && j.origin_m.iter().all(|v| v.is_finite());
        if !finite {
            return Err(bad(loc(), format!("joint `{name}`: limits, effort, velocity and origin must be finite")));
        }
        if j.lower_rad > j.upper_rad {
            return Err(bad(
                loc(),
                format!("joint `{name}`: `lower_rad` {} is above `upper_rad` {}", j.lower_rad, j.upper_rad),
            ));
        }
        if j.effort_n_m <= 0.0 || j.velocity_rad_s <= 0.0 {
            return Err(bad(loc(), format!("joint `{name}`: `effort_n_m` and `velocity_rad_s` must be positive")));
        }
        joints.push(Joint {
            name,
            parent,
            child,
            origin_m: Vector3::from(j.origin_m),
            axis: Unit::new_normalize(axis),
            limits: Limits { lower: j.lower_rad, upper: j.upper_rad },
            effort_n_m: j.effort_n_m,
            velocity_rad_s: j.velocity_rad_s,
            unit: match j.unit {
                UnitSpec::Radian => CurveUnit::Radian,
                UnitSpec::Ratio => CurveUnit::Ratio,
            },
        });
    }

    // Every link but the root hangs from exactly one joint, and the joints
    // form a tree: order them parents first.
    let mut fk_order = Vec::with_capacity(joints.len());
    let mut placed = vec![false; links.len()];
    placed[root] = true;
    while fk_order.len() < joints.len() {
        let before = fk_order.len();
        for (i, j) in joints.iter().enumerate() {
            if !placed[j.child] && placed[j.parent] {
                placed[j.child] = true;
                fk_order.push(i);
            }
        }
        if fk_order.len() == before {
            let stuck = joints.iter().find(|j| !placed[j.child]).expect("some joint is unplaced");
            return Err(bad(
                whole(),
                format!("joint `{}` is not connected to the root link `{}`", stuck.name, file.root),
            ));
        }
    }
    if let Some(l) = links.iter().enumerate().find(|(i, _)| !placed[*i]) {
        return Err(bad(whole(), format!("link `{}` hangs from no joint", l.1.name)));
    }

    let mut frames = Vec::with_capacity(file.frames.len());
    for f in &file.frames {
        let name = f.name.get_ref().clone();
        let link = link_of(&f.link)
            .ok_or_else(|| bad(at(f.name.span()), format!("frame `{name}`: link `{}` is not defined", f.link)))?;
        frames.push(Frame { name, link, origin_m: Vector3::from(f.origin_m) });
    }
    let frame_of = |name: &str| {
        frames
            .iter()
            .position(|f: &Frame| f.name == name)
            .ok_or_else(|| bad(whole(), format!("the description must define frame `{name}`")))
    };
    let left_sole = frame_of("l_sole")?;
    let right_sole = frame_of("r_sole")?;

    let joint_of = |name: &str| {
        joints
            .iter()
            .position(|j: &Joint| j.name == name)
            .ok_or_else(|| bad(whole(), format!("the description must define joint `{name}`")))
    };
    let chain = LegChain {
        l_hip_yaw_pitch: joint_of(names::L_HIP_YAW_PITCH)?,
        r_hip_yaw_pitch: joint_of(names::R_HIP_YAW_PITCH)?,
        l_hip: joint_of(names::L_HIP_PITCH)?,
        r_hip: joint_of(names::R_HIP_PITCH)?,
        l_knee: joint_of(names::L_KNEE_PITCH)?,
        r_knee: joint_of(names::R_KNEE_PITCH)?,
        l_ankle: joint_of(names::L_ANKLE_PITCH)?,
        r_ankle: joint_of(names::R_ANKLE_PITCH)?,
    };

    let s = file.sole;
    if ![s.front_m, s.back_m, s.inner_m, s.outer_m].iter().all(|v| v.is_finite() && *v > 0.0) {
        return Err(bad(whole(), "`sole`: every extent must be a positive length in metres".into()));
    }
    if !(file.seat.hip_above_seat_m.is_finite() && file.seat.hip_above_seat_m >= 0.0) {
        return Err(bad(whole(), "`seat.hip_above_seat_m` must be a length >= 0".into()));
    }

    let mut postures = BTreeMap::new();
    for (pname, values) in &file.postures {
        let mut list = Vec::with_capacity(values.len());
        for (jname, value) in values {
            let v = *value.get_ref();
            let loc = || at(value.span());
            let index = joints
                .iter()
                .position(|j| &j.name == jname)
                .ok_or_else(|| bad(loc(), format!("posture `{pname}`: unknown joint `{jname}`")))?;
            let limits = joints[index].limits;
            if !(v.is_finite() && limits.contains(v)) {
                return Err(bad(
                    loc(),
                    format!(
                        "posture `{pname}`: `{jname}` = {v} is outside its limits {} .. {}",
                        limits.lower, limits.upper
                    ),
                ));
            }
            list.push((index, v));
        }
        list.sort_by_key(|(i, _)| *i);
        postures.insert(pname.clone(), Posture { values: list });
    }
    let p = &file.planner;
    for name in
        [&p.seated_posture, &p.final_posture].into_iter().chain((!p.arms_posture.is_empty()).then_some(&p.arms_posture))
    {
        if !postures.contains_key(name) {
            return Err(bad(
                whole(),
                format!("`planner` names posture `{name}`, which is not defined under `postures`"),
            ));
        }
    }
    let durations = [p.prepare_s, p.transfer_s, p.rise_s];
    let lag_ok = p.ankle_lag_s.is_finite() && p.ankle_lag_s >= 0.0 && p.ankle_lag_s < p.transfer_s;
    if !(durations.iter().all(|d| d.is_finite() && *d > 0.0) && lag_ok) {
        return Err(bad(
            whole(),
            "`planner`: phase durations must be positive and `ankle_lag_s` shorter than `transfer_s`".into(),
        ));
    }
    if !(p.torque_margin.is_finite() && (0.0..1.0).contains(&p.torque_margin)) {
        return Err(bad(
            whole(),
            format!("`planner.torque_margin` must be a fraction from 0 to below 1, got {}", p.torque_margin),
        ));
    }
    if let Some(t) = p.chair_tolerance_m.filter(|t| !(t.is_finite() && (0.0..=0.02).contains(t))) {
        return Err(bad(whole(), format!("`planner.chair_tolerance_m` must be 0 to 0.02 m, got {t}")));
    }
    let seat_off_ok = p.seat_off_com_x_m.is_none_or(|x| x.is_finite() && x.abs() <= 0.2);
    let search_ok = p.search.hip_behind_edge_m.iter().all(|v| v.is_finite() && (-0.05..0.2).contains(v))
        && p.search.seat_off_com_x_m.iter().all(|v| v.is_finite() && v.abs() <= 0.2);
    if !(seat_off_ok && search_ok) {
        return Err(bad(
            whole(),
            "`planner`: `seat_off_com_x_m` and `search` values must be finite, within 20 cm of the ankles (seat setbacks -5 to 20 cm)".into(),
        ));
    }
    if !(p.limit_margin_rad.is_finite() && p.limit_margin_rad >= 0.0 && p.target_com_x_m.is_finite()) {
        return Err(bad(whole(), "`planner`: `limit_margin_rad` must be >= 0 and `target_com_x_m` finite".into()));
    }
    if !(file.seat.reference_hip_rad.is_finite() && file.seat.reference_knee_rad.is_finite()) {
        return Err(bad(whole(), "`seat`: the reference angles must be finite".into()));
    }
    if let Estimate::PaperHat { d_com_m, d_thigh_m, d_shank_m } = file.estimate {
        if ![d_com_m, d_thigh_m, d_shank_m].iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err(bad(whole(), "`estimate`: the paper-hat lengths must be positive".into()));
        }
    } else if links.iter().all(|l| l.mass_kg == 0.0) {
        return Err(bad(whole(), "`estimate` is `whole-body` but no link has mass".into()));
    }

    let mut shells = Vec::with_capacity(file.shells.len());
    for spec in &file.shells {
        let name = spec.name.get_ref().clone();
        let loc = || at(spec.name.span());
        let link = link_of(&spec.link)
            .ok_or_else(|| bad(loc(), format!("shell `{name}`: link `{}` is not defined", spec.link)))?;
        let shape = spec.shape().map_err(|m| bad(loc(), format!("shell `{name}`: {m}")))?;
        shells.push(Shell { name, link, role: spec.role, shape });
    }

    let joints_for_axes: Vec<Unit<Vector3<f64>>> = joints.iter().map(|j| j.axis).collect();
    let ground_order = ground_order(&joints, &fk_order, frames[left_sole].link);
    let mut robot = Robot {
        name: file.name,
        description: file.description,
        links,
        joints,
        frames,
        root,
        sole: file.sole,
        shells,
        seat: Seat {
            hip_above_seat_m: file.seat.hip_above_seat_m,
            knee_height_m: 0.0,
            reference_hip_rad: file.seat.reference_hip_rad,
            reference_knee_rad: file.seat.reference_knee_rad,
        },
        postures,
        estimate: file.estimate,
        planner: file.planner,
        runtime: file.runtime,
        trials: match &file.trials {
            Some(spec) => spec.apply(&Uncertainty::default(), origin, text)?,
            None => Uncertainty::default(),
        },
        axes: joints_axes(&joints_for_axes),
        ground_order,
        fk_order,
        chain,
        left_sole,
        right_sole,
    };
    robot.seat.knee_height_m = match file.seat.knee_height_m {
        Some(h) if h.is_finite() && h > 0.0 => h,
        Some(h) => return Err(bad(whole(), format!("`seat.knee_height_m` must be a positive length, got {h}"))),
        None => knee_height_with_vertical_shank(&robot),
    };
    Ok(robot)
}

/// The order in which forward kinematics reaches every link from `link`:
/// up the joints from it to the root (child to parent), then every other
/// joint parent first.
fn ground_order(joints: &[Joint], fk_order: &[usize], link: usize) -> Vec<(usize, bool)> {
    let mut order = Vec::with_capacity(joints.len());
    let mut at = link;
    while let Some(j) = joints.iter().position(|j| j.child == at) {
        order.push((j, true));
        at = joints[j].parent;
    }
    let up: Vec<usize> = order.iter().map(|(j, _)| *j).collect();
    order.extend(fk_order.iter().filter(|j| !up.contains(j)).map(|&j| (j, false)));
    order
}

fn joints_axes(axes: &[Unit<Vector3<f64>>]) -> Vec<JointAxis> {
    axes.iter().map(JointAxis::of).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load() {
        let nao = Robot::nao_v5();
        assert_eq!(nao.joints.len(), 26);
        assert!((nao.total_mass_kg() - 5.30540).abs() < 1e-4, "total mass {}", nao.total_mass_kg());
        let paper = Robot::paper();
        assert!(matches!(paper.estimate, Estimate::PaperHat { .. }));
        assert_eq!(paper.joints.len(), 26);
    }

    #[test]
    fn rknee_takes_the_papers_limits() {
        let nao = Robot::nao_v5();
        let r = nao.joint("RKneePitch").unwrap().limits;
        assert!((r.lower.to_degrees() + 5.90).abs() < 0.005 && (r.upper.to_degrees() - 121.47).abs() < 0.005, "{r:?}");
        let l = nao.joint("LKneePitch").unwrap().limits;
        assert!((l.upper.to_degrees() - 121.04).abs() < 0.005);
        // The planner uses the narrower (left) range for both knees.
        let [_, knee, _] = nao.leg_pitch_limits(nao.planner.limit_margin_rad);
        assert!(knee.upper < l.upper && knee.upper < r.upper);
    }

    #[test]
    fn knee_height_is_derived_from_the_chain() {
        let nao = Robot::nao_v5();
        assert!((nao.seat.knee_height_m - 0.14801).abs() < 1e-6, "{}", nao.seat.knee_height_m);
        assert_eq!(Robot::paper().seat.knee_height_m, 0.10);
    }

    #[test]
    fn errors_name_the_entry_and_line() {
        let text = NAO_V5_TOML.replacen("parent = \"LThigh\"", "parent = \"LThighs\"", 1);
        let err = Robot::from_toml(&text, "mine.toml").unwrap_err().to_string();
        assert!(err.contains("mine.toml:") && err.contains("`LKneePitch`") && err.contains("`LThighs`"), "{err}");
        let line = text.lines().position(|l| l.contains("name = \"LKneePitch\"")).unwrap() + 1;
        assert!(err.contains(&format!("mine.toml:{line}:")), "{err} should point at line {line}");
    }

    #[test]
    fn a_planners_chair_tolerance_is_checked() {
        assert_eq!(Robot::paper().planner.chair_tolerance_m, Some(0.0));
        assert_eq!(Robot::nao_v5().planner.chair_tolerance_m, None);
        let text = NAO_V5_TOML.replacen("torque_margin = 0.3", "torque_margin = 0.3\nchair_tolerance_m = 0.05", 1);
        let err = Robot::from_toml(&text, "mine.toml").unwrap_err().to_string();
        assert!(err.contains("`planner.chair_tolerance_m` must be 0 to 0.02 m, got 0.05"), "{err}");
    }

    #[test]
    fn unknown_fields_are_refused() {
        let text = NAO_V5_TOML.replacen("mass_kg = 1.04956", "mass_kg = 1.04956\nmas_kg = 1.0", 1);
        let err = Robot::from_toml(&text, "mine.toml").unwrap_err().to_string();
        assert!(err.contains("mas_kg"), "{err}");
    }
}
