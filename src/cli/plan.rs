//! The options that define a plan, shared by `compile`, `sweep`, `check`
//! and `simulate`.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use crate::chair::{Chair, ChairStyle};
use crate::compile::CompileRequest;
use crate::error::Error;
use crate::pose::read_pose_file;
use crate::robot::{Robot, RobotSource};
use crate::stages::phase_plan::{Motion, PhaseSet};

#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// A chair file (TOML: style, seat height, board, where the hips sit,
    /// friction; docs/chair-files.md); `--chair`, `--chair-style` and
    /// `--hip-behind-edge` override its fields.
    #[arg(long, value_name = "FILE")]
    chair_file: Option<PathBuf>,

    /// The chair: `stool` (a seat on legs, room under it for the feet) or
    /// `box` (solid to the floor: the planned feet stay in front of it)
    /// [default: stool].
    #[arg(long, value_enum)]
    chair_style: Option<ChairStyleArg>,

    /// How far the hip axes sit behind the seat's front edge, centimetres
    /// (where NAO sits on the chair) [default: 1].
    #[arg(long, value_name = "CM", allow_negative_numbers = true)]
    hip_behind_edge: Option<f64>,

    /// How well the seat height is known, centimetres either way: plans are
    /// made and motions checked for the lowest seat it allows (NAO rises
    /// from a higher seat the same way, but rocks back on its heels on a
    /// lower one) [default: 0.5, or the chair file's; 0 with `--model
    /// paper`, the paper's plan for the chair as given].
    #[arg(long, value_name = "CM")]
    chair_tolerance: Option<f64>,

    /// Place the feet by their distance from the seat: the ankle axes this
    /// many centimetres in front of the seat's front edge while seated
    /// (negative: under the seat), the knees and ankles by leg IK with the
    /// hips on the seat and the feet flat (the REEM-C protocol; the feet
    /// then stay where they are unless `--tuck` says) [default: shanks
    /// vertical]. `stsc sweep` also takes `FROM..TO`, a second axis.
    #[arg(long, value_name = "CM", allow_hyphen_values = true)]
    ankle_from_edge: Option<String>,

    /// Stand up from the chair, or sit down on it.
    #[arg(long, value_enum, default_value_t = MotionArg::Stand)]
    motion: MotionArg,

    /// Plan every phase, or stop at the halfway pose after the CoM transfer
    /// (the paper's experiment).
    #[arg(long, value_enum, default_value_t = PhasesArg::All)]
    phases: PhasesArg,

    /// CoM model the planner uses: a built-in description (`nao-v5`,
    /// `nao-v6`, `paper`: the paper's HAT model and literal plan) or a
    /// description file [default: the robot's own whole-body model].
    #[arg(long, value_name = "NAME|FILE")]
    model: Option<String>,

    /// Robot to plan for and check on: `nao-v5`, `nao-v6`, or a description
    /// file (TOML, the schema of robots/nao-v5.toml) [default: the model
    /// when it is a whole-body one, else nao-v5].
    #[arg(long, value_name = "NAME|FILE")]
    robot: Option<String>,

    /// Seated pose (TOML or JSON, `unit = "deg"|"rad"` plus joint values);
    /// joints it leaves out take their derived seated values [default: all
    /// derived from the chair height].
    #[arg(long, value_name = "FILE")]
    pose: Option<PathBuf>,

    /// Take the seated pose from a frame of an existing timeline (any format
    /// `stsc inspect` reads): `FILE`, `FILE:first` (the default) or
    /// `FILE:last`; `--pose` overrides single joints on top.
    #[arg(long, value_name = "FILE[:first|:last]")]
    pose_from: Option<String>,

    /// Posture the motion stands up to (or sits down from): a posture of the
    /// description, e.g. `standinit`, `stand` [default: from the model].
    #[arg(long = "final", value_name = "POSTURE")]
    final_posture: Option<String>,

    /// Where to bring the CoM, centimetres in front of the ankles [default:
    /// from the model, 0 = middle of Table 1's Middle region].
    #[arg(long, value_name = "CM", allow_negative_numbers = true)]
    target_com: Option<f64>,

    /// Pull the feet back under the seat before rising [default: from the
    /// model: yes for nao-v5, no for paper].
    #[arg(long, value_name = "BOOL", num_args = 0..=1, default_missing_value = "true")]
    tuck: Option<bool>,

    /// Posture the arms take before the CoM transfer, or `hold` [default:
    /// from the model: `arms-forward` for nao-v5, hold for paper].
    #[arg(long, value_name = "POSTURE|hold")]
    arms: Option<String>,

    /// Duration of the preparation (feet back, arms forward), seconds
    /// [default: from the model].
    #[arg(long, value_name = "S")]
    prepare_time: Option<f64>,

    /// Duration of the CoM transfer, seconds [default: from the model].
    #[arg(long, value_name = "S")]
    transfer_time: Option<f64>,

    /// How long the ankle waits for the hip in the CoM transfer, seconds
    /// [default: from the model].
    #[arg(long, value_name = "S")]
    ankle_lag: Option<f64>,

    /// Duration of the standing phase, seconds [default: from the model].
    #[arg(long, value_name = "S")]
    rise_time: Option<f64>,

    /// Waypoints in the standing phase at which the ankle keeps the CoM on
    /// target; 0 is one cubic per joint as in the paper [default: from the
    /// model].
    #[arg(long, value_name = "N")]
    rise_waypoints: Option<u32>,

    /// Time of the first key, the start pose, seconds (ALMotion moves the
    /// robot there from wherever it is).
    #[arg(long, value_name = "S", default_value_t = 0.8)]
    lead_in: f64,

    /// Frames per second of the timeline grid (Choregraphe's default).
    #[arg(long, value_name = "N", default_value_t = 25)]
    fps: u32,

    /// A key every N frames while a joint moves (keys at every phase
    /// boundary regardless).
    #[arg(long, value_name = "N", default_value_t = 5)]
    key_every: u32,

    #[command(flatten)]
    check: super::CheckArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ChairStyleArg {
    Stool,
    Box,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MotionArg {
    Stand,
    Sit,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PhasesArg {
    All,
    Transfer,
}

/// Checks a chair height given in centimetres on the command line.
pub fn chair_m(flag: &str, cm: f64) -> Result<f64, Error> {
    if !cm.is_finite() || cm <= 0.0 {
        return Err(Error::Usage(format!("`{flag}` must be a positive height in centimetres, got `{cm}`")));
    }
    Ok(cm / 100.0)
}

impl PlanArgs {
    /// Checks every value, loads every file, and returns the request for a
    /// chair `chair_m` high (metres; `None`: the chair file's height).
    pub fn into_request(self, chair_m: Option<f64>) -> Result<CompileRequest, Error> {
        let (chair, placement_given) = self.chair_and_placement(chair_m)?;
        if !(1..=1000).contains(&self.fps) {
            return Err(Error::Usage(format!("`--fps` must be between 1 and 1000, got `{}`", self.fps)));
        }
        if self.key_every == 0 {
            return Err(Error::Usage("`--key-every` must be at least 1 frame".into()));
        }
        let frame = 1.0 / f64::from(self.fps);
        if !self.lead_in.is_finite() || self.lead_in < frame - 1e-9 || self.lead_in > 60.0 {
            return Err(Error::Usage(format!(
                "`--lead-in` must be between one frame ({frame:.3} s) and 60 s, got `{}`",
                self.lead_in
            )));
        }
        let (robot, model) = self.robot_and_model()?;
        let mut chair = chair;
        // The model's own tolerance where neither the command line nor a
        // chair file gives one (`--model paper`: none, the chair as given).
        if let (None, None, Some(t)) = (self.chair_tolerance, &self.chair_file, model.planner.chair_tolerance_m) {
            chair.height_tolerance_m = t;
        }
        let ankle_from_edge_cm = self.ankle_from_edge_cm()?;
        let mut planner = model.planner.clone();
        if let Some(name) = self.final_posture {
            if model.posture(&name).is_none() {
                return Err(unknown_posture(&model, "--final", &name));
            }
            planner.final_posture = name;
        }
        if let Some(arms) = self.arms {
            if arms == "hold" {
                planner.arms_posture.clear();
            } else if model.posture(&arms).is_none() {
                return Err(unknown_posture(&model, "--arms", &arms));
            } else {
                planner.arms_posture = arms;
            }
        }
        if let Some(cm) = ankle_from_edge_cm {
            planner.seated_ankle_from_edge_m = Some(cm / 100.0);
            // The protocol: the feet stay where they were placed.
            planner.tuck_feet = false;
        }
        if let Some(tuck) = self.tuck {
            planner.tuck_feet = tuck;
        }
        if let Some(cm) = self.target_com {
            if !cm.is_finite() || cm.abs() > 20.0 {
                return Err(Error::Usage(format!("`--target-com` must be within 20 cm of the ankles, got `{cm}`")));
            }
            planner.target_com_x_m = cm / 100.0;
            planner.seat_off_com_x_m = Some(cm / 100.0);
            planner.search.seat_off_com_x_m.clear();
        }
        for (flag, value, slot) in [
            ("--prepare-time", self.prepare_time, &mut planner.prepare_s),
            ("--transfer-time", self.transfer_time, &mut planner.transfer_s),
            ("--rise-time", self.rise_time, &mut planner.rise_s),
        ] {
            if let Some(s) = value {
                if !s.is_finite() || s < frame || s > 60.0 {
                    return Err(Error::Usage(format!("`{flag}` must be between one frame and 60 s, got `{s}`")));
                }
                *slot = s;
            }
        }
        if let Some(lag) = self.ankle_lag {
            if !lag.is_finite() || lag < 0.0 {
                return Err(Error::Usage(format!("`--ankle-lag` must be 0 s or more, got `{lag}`")));
            }
            planner.ankle_lag_s = lag;
        }
        if planner.ankle_lag_s + frame > planner.transfer_s + 1e-9 {
            return Err(Error::Usage(format!(
                "the ankle lag ({} s) must be at least one frame shorter than the CoM transfer ({} s)",
                planner.ankle_lag_s, planner.transfer_s
            )));
        }
        if let Some(n) = self.rise_waypoints {
            if n > 50 {
                return Err(Error::Usage(format!("`--rise-waypoints` must be 50 or fewer, got `{n}`")));
            }
            planner.rise_waypoints = n;
        }
        let mut pose_overrides: Vec<(String, f64)> = Vec::new();
        let mut sources = Vec::new();
        if let Some(spec) = &self.pose_from {
            let (path, frame) = split_pose_from(spec);
            pose_overrides.extend(pose_from_timeline(Path::new(path), frame, &model)?);
            sources.push(format!("{path}:{}", if frame == Frame::First { "first" } else { "last" }));
        }
        if let Some(path) = &self.pose {
            let file = read_pose_file(path, &model)?;
            pose_overrides.extend(file.values.iter().map(|(i, v)| (model.joints[*i].name.clone(), *v)));
            sources.push(path.display().to_string());
        }
        let pose_source = if sources.is_empty() { "derived".to_string() } else { sources.join(" + ") };
        if placement_given {
            planner.search.hip_behind_edge_m.clear();
        }
        let mut request = CompileRequest::new(model, chair.height_m);
        request.chair = chair;
        request.search = planner.search.clone();
        request.robot = robot;
        request.motion = match self.motion {
            MotionArg::Stand => Motion::Stand,
            MotionArg::Sit => Motion::Sit,
        };
        request.phases = match self.phases {
            PhasesArg::All => PhaseSet::All,
            PhasesArg::Transfer => PhaseSet::Transfer,
        };
        request.planner = planner;
        request.pose_overrides = pose_overrides;
        request.pose_source = pose_source;
        request.fps = self.fps;
        request.key_every_frames = self.key_every;
        request.lead_in_s = self.lead_in;
        request.check = self.check.into_options()?;
        Ok(request)
    }
}

/// The distances `--ankle-from-edge` may ask for, cm: beyond these no leg
/// of NAO's size reaches (the error then says what does).
const ANKLE_FROM_EDGE_CM: (f64, f64) = (-30.0, 30.0);

/// Parses one `--ankle-from-edge` distance, cm.
fn ankle_from_edge_value(text: &str) -> Result<f64, Error> {
    let (lo, hi) = ANKLE_FROM_EDGE_CM;
    match text.trim().parse::<f64>() {
        Ok(cm) if cm.is_finite() && (lo..=hi).contains(&cm) => Ok(cm),
        _ => Err(Error::Usage(format!(
            "`--ankle-from-edge` takes centimetres from {lo} to {hi} (negative: under the seat), got `{text}`"
        ))),
    }
}

impl PlanArgs {
    /// `--ankle-from-edge` as one distance, cm; a range is an error here
    /// (only `stsc sweep` takes one, through
    /// [`PlanArgs::take_ankle_from_edge_range`]).
    fn ankle_from_edge_cm(&self) -> Result<Option<f64>, Error> {
        match self.ankle_from_edge.as_deref() {
            None => Ok(None),
            Some(text) if text.contains("..") => Err(Error::Usage(format!(
                "`--ankle-from-edge` takes one distance in centimetres here, got the range `{text}`; ranges are for `stsc sweep`"
            ))),
            Some(text) => ankle_from_edge_value(text).map(Some),
        }
    }

    /// `stsc sweep`'s second axis: `--ankle-from-edge FROM..TO` (cm),
    /// checked and taken out of the plan options (each cell then sets its
    /// own distance); `None` when the option is absent or one distance.
    pub fn take_ankle_from_edge_range(&mut self) -> Result<Option<(f64, f64)>, Error> {
        let Some(text) = self.ankle_from_edge.as_deref().filter(|t| t.contains("..")) else {
            return Ok(None);
        };
        let (a, b) = text.split_once("..").unwrap_or((text, ""));
        let bad = || {
            Error::Usage(format!(
                "`--ankle-from-edge` takes a range of centimetres like `-4..10` (increasing), got `{text}`"
            ))
        };
        let (a, b) = (ankle_from_edge_value(a).map_err(|_| bad())?, ankle_from_edge_value(b).map_err(|_| bad())?);
        if b < a {
            return Err(bad());
        }
        // Any one distance stands for the axis while the options are checked.
        self.ankle_from_edge = Some(a.to_string());
        Ok(Some((a, b)))
    }

    /// Whether `--chair-file` gives the chair.
    pub fn has_chair_file(&self) -> bool {
        self.chair_file.is_some()
    }

    /// The robot to plan for and check on, and the model to plan with:
    /// `--model` alone picks both when it is a whole-body description
    /// (`--model nao-v6` plans for NAO V6 and checks on it); a `paper-hat`
    /// model plans for the robot, NAO V5 unless `--robot` says.
    fn robot_and_model(&self) -> Result<(Robot, Robot), Error> {
        let model = match self.model.as_deref() {
            None | Some("whole-body") => None,
            Some(name) => Some(super::load_description("--model", name)?),
        };
        let robot = match (&self.robot, &model) {
            (None, Some(m)) if m.estimate == crate::robot::Estimate::WholeBody => m.clone(),
            (robot, _) => super::load_robot(robot.as_deref())?,
        };
        let model = model.unwrap_or_else(|| robot.clone());
        Ok((robot, model))
    }

    /// The files the plan reads (an output must not overwrite them).
    pub fn input_files(&self) -> Vec<PathBuf> {
        let files_of = |arg: &Option<String>| match arg.as_deref().map(RobotSource::parse) {
            Some(RobotSource::File(path)) => Some(path),
            _ => None,
        };
        let mut files: Vec<PathBuf> = self
            .pose
            .iter()
            .cloned()
            .chain(files_of(&self.robot))
            .chain(files_of(&self.model))
            .chain(self.chair_file.iter().cloned())
            .collect();
        files.extend(self.pose_from.as_deref().map(|s| PathBuf::from(split_pose_from(s).0)));
        files
    }

    /// `--stiffness` (the check's torque limits, the simulation's motor
    /// caps), checked.
    pub fn stiffness(&self) -> Result<f64, Error> {
        self.check.stiffness()
    }

    /// The chair `--chair-file`, `--chair-style` and `--hip-behind-edge`
    /// describe, `chair_m` high (metres; `None`: the file's height).
    pub fn chair(&self, chair_m: Option<f64>) -> Result<Chair, Error> {
        Ok(self.chair_and_placement(chair_m)?.0)
    }

    /// [`PlanArgs::chair`], and whether the command line or the chair file
    /// says where the hips sit (otherwise the planner's search chooses).
    fn chair_and_placement(&self, chair_m: Option<f64>) -> Result<(Chair, bool), Error> {
        match self.chair_or_template(chair_m)? {
            (Some(h), chair, placement_given) => Ok((chair.with_height(h), placement_given)),
            (None, _, _) => Err(Error::Usage("give the seat height with `--chair CM` or `--chair-file`".into())),
        }
    }

    /// The chair's seat height, if `--chair` or the chair file gives one,
    /// the chair (with a placeholder height when neither does), and whether
    /// the hips' place on it is given.
    fn chair_or_template(&self, chair_m: Option<f64>) -> Result<(Option<f64>, Chair, bool), Error> {
        let (height, mut chair, mut placement_given) = match (&self.chair_file, chair_m) {
            (Some(path), h) => {
                let (chair, placed) = Chair::from_file(path)?;
                (Some(h.unwrap_or(chair.height_m)), chair, placed)
            }
            (None, h) => (h, Chair::new(ChairStyle::Stool, h.unwrap_or(0.10)), false),
        };
        if let Some(style) = self.chair_style {
            chair.style = match style {
                ChairStyleArg::Stool => ChairStyle::Stool,
                ChairStyleArg::Box => ChairStyle::Box,
            };
        }
        if let Some(cm) = self.hip_behind_edge {
            if !cm.is_finite() || !(-5.0..20.0).contains(&cm) {
                return Err(Error::Usage(format!(
                    "`--hip-behind-edge` must be -5 to 20 cm (the seat is 20 cm deep), got `{cm}`"
                )));
            }
            chair.hip_behind_edge_m = cm / 100.0;
            placement_given = true;
        }
        if let Some(cm) = self.chair_tolerance {
            if !cm.is_finite() || !(0.0..=2.0).contains(&cm) {
                return Err(Error::Usage(format!("`--chair-tolerance` must be 0 to 2 cm, got `{cm}`")));
            }
            chair.height_tolerance_m = cm / 100.0;
        }
        if let Some(h) = height {
            if chair.height_tolerance_m >= 0.5 * h {
                return Err(Error::Usage(format!(
                    "the seat height's tolerance ({} cm) must be less than half the seat height ({} cm)",
                    crate::number::format_trimmed(chair.height_tolerance_m * 100.0, 3),
                    crate::number::format_trimmed(h * 100.0, 3)
                )));
            }
        }
        chair.validate().map_err(|m| Error::Usage(format!("the chair: {m}")))?;
        Ok((height, chair, placement_given))
    }

    /// The robot to check on (`--robot`, or a whole-body `--model`, or the
    /// built-in NAO V5) and the check options with the chair (`chair_m`
    /// high, or the chair file's height, or inferred from the motion), for
    /// commands that check a motion they did not plan (the other planning
    /// options do not apply there).
    pub fn check_setup(self, chair_m: Option<f64>) -> Result<(Robot, crate::stability::CheckOptions), Error> {
        let (robot, _) = self.robot_and_model()?;
        let (height, chair, _) = self.chair_or_template(chair_m)?;
        let options = crate::stability::CheckOptions { chair_height_m: height, chair, ..self.check.into_options()? };
        Ok((robot, options))
    }
}

/// Which key of a timeline `--pose-from` takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Frame {
    First,
    Last,
}

/// `FILE`, `FILE:first` or `FILE:last`.
fn split_pose_from(spec: &str) -> (&str, Frame) {
    match spec.rsplit_once(':') {
        Some((path, "first")) => (path, Frame::First),
        Some((path, "last")) => (path, Frame::Last),
        _ => (spec, Frame::First),
    }
}

/// The values of every joint a timeline drives, at its first or last key
/// (the earliest first key, or the latest last key, over all curves),
/// checked against the model's limits.
fn pose_from_timeline(path: &Path, frame: Frame, model: &Robot) -> Result<Vec<(String, f64)>, Error> {
    let motion = crate::read::read_file(path)?;
    let item = motion
        .items
        .first()
        .ok_or_else(|| Error::Usage(format!("`--pose-from`: `{}` holds no motion timeline", path.display())))?;
    let curves: Vec<_> = item.timeline.curves.iter().filter(|c| !c.muted && !c.keys.is_empty()).collect();
    let time = match frame {
        Frame::First => curves.iter().map(|c| c.keys[0].time_s).fold(f64::INFINITY, f64::min),
        Frame::Last => item.timeline.duration_s(),
    };
    let mut values = Vec::new();
    for curve in curves {
        let Some(joint) = model.joint(&curve.joint) else {
            return Err(Error::Usage(format!(
                "`--pose-from`: `{}` drives `{}`, which the model `{}` does not have",
                path.display(),
                curve.joint,
                model.name
            )));
        };
        let value = curve.evaluate(time);
        if !joint.limits.contains(value) {
            return Err(Error::Usage(format!(
                "`--pose-from`: at {time:.2} s `{}` = {:.2} deg in `{}` is outside its limits {:.2} .. {:.2} deg",
                curve.joint,
                value.to_degrees(),
                path.display(),
                joint.limits.lower.to_degrees(),
                joint.limits.upper.to_degrees()
            )));
        }
        values.push((curve.joint.clone(), value));
    }
    Ok(values)
}

fn unknown_posture(model: &Robot, flag: &str, name: &str) -> Error {
    let known: Vec<_> = model.postures.keys().map(|k| format!("`{k}`")).collect();
    Error::Usage(format!("`{flag}`: the model `{}` has no posture `{name}`; it has {}", model.name, known.join(", ")))
}
