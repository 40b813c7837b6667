//! ALMotion's model in the simulated NAO: what each joint is commanded,
//! and with what stiffness, at any moment of ALMotion's clock.
//!
//! Every command makes a *task* (NAOqi's motion id) that holds the joints
//! it drives: a later command on one of those joints takes that joint from
//! the older task, which keeps playing its other joints (and ends once it
//! holds none). Nothing superimposes: a correction sent beside a playing
//! `angleInterpolation*` replaces it on the corrected joints
//! (../shared/docs/nao-runtime.md). Stiffness commands are tasks of their
//! own and hold the joints' stiffness, not their angles.
//!
//! Each joint's history is a list of segments, each from the moment a
//! command took the joint:
//!
//! * **hold**: a constant angle (the start, or where a killed task left it);
//! * **curve**: a timeline curve played from the command's time, as
//!   [`crate::simulate::motion`] plays a timeline open loop: the curve's
//!   value plus the joint's distance from the curve's start when the task
//!   began, fading linearly to nothing by the curve's first key after 0
//!   (ALMotion moves a joint from wherever it is to its first key); clamped
//!   to the joint's limits. `angleInterpolationBezier`,
//!   `angleInterpolation` and `angleInterpolationWithSpeed` are curves;
//! * **approach** (`setAngles`, `changeAngles`): a target the motor
//!   reference moves towards at a share of the joint's speed limit, as
//!   [`crate::simulate::simulate_controlled`] sends the runtime
//!   controller's targets.
//!
//! The motors see each joint's command [`crate::simulate::SimOptions::latency_s`]
//! after ALMotion sends it: the machine asks for the drive at the period's
//! times less the latency.

use std::sync::Arc;

use crate::robot::Robot;
use crate::timeline::Curve;

/// NAOqi's motion id of a task.
pub(crate) type TaskId = i64;

/// Slack on times compared across the script's clock and the machine's, s
/// (as [`crate::simulate::simulate_controlled`] compares a command's time
/// with a period's).
pub(crate) const TIME_EPS_S: f64 = 1e-9;

/// What the motors of one joint are asked to do over a control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Drive {
    /// Follow this angle (the reference moves there within the period,
    /// at most at the joint's speed limit).
    Track(f64),
    /// Move towards `target` at `fraction` of the joint's speed limit.
    Approach { target: f64, fraction: f64 },
}

#[derive(Debug, Clone)]
enum Source {
    Hold(f64),
    Curve { curve: Arc<Curve>, start_s: f64, offset: f64, fade_s: f64 },
    Approach { from: f64, start_s: f64, target: f64, fraction: f64, speed: f64 },
}

#[derive(Debug, Clone)]
struct Segment {
    from_s: f64,
    source: Source,
}

/// A stiffness path: linear from `from` at `from_s` through `keys`
/// (absolute time, value), then the last value.
#[derive(Debug, Clone)]
struct StiffSegment {
    from_s: f64,
    from: f64,
    keys: Vec<(f64, f64)>,
}

impl StiffSegment {
    fn at(&self, t: f64) -> f64 {
        let mut prev = (self.from_s, self.from);
        for &(kt, kv) in &self.keys {
            if t < kt {
                let span = kt - prev.0;
                if span <= 0.0 {
                    return kv;
                }
                let f = ((t - prev.0) / span).clamp(0.0, 1.0);
                return prev.1 + f * (kv - prev.1);
            }
            prev = (kt, kv);
        }
        prev.1
    }
}

/// One command's task.
#[derive(Debug, Clone)]
pub(crate) struct Task {
    pub id: TaskId,
    /// The joints (robot indices) whose angles it still holds ...
    pub joints: Vec<usize>,
    /// ... and whose stiffness.
    pub stiffness_joints: Vec<usize>,
    /// When it ends by itself, s.
    pub end_s: f64,
    /// When it was killed or lost its last joint, s.
    pub ended_s: Option<f64>,
}

impl Task {
    /// Whether the task runs at time `t`.
    pub fn running(&self, t: f64) -> bool {
        t + TIME_EPS_S < self.end_s && self.ended_s.is_none_or(|e| t + TIME_EPS_S < e)
    }

    /// When the task stops or stopped, s.
    pub fn stop_s(&self) -> f64 {
        self.ended_s.map_or(self.end_s, |e| e.min(self.end_s))
    }
}

/// A joint's limits and speed.
#[derive(Debug, Clone)]
struct JointInfo {
    lower: f64,
    upper: f64,
    max_speed: f64,
}

/// ALMotion's state.
pub(crate) struct Motion {
    joints: Vec<JointInfo>,
    segments: Vec<Vec<Segment>>,
    stiffness: Vec<Vec<StiffSegment>>,
    tasks: Vec<Task>,
    next_id: TaskId,
    /// Segments older than this are no longer needed by the motors, s
    /// behind the newest command.
    keep_s: f64,
}

/// A curve for one joint, to play from a task's start.
pub(crate) struct CurveCommand {
    pub joint: usize,
    pub curve: Curve,
}

impl Motion {
    /// ALMotion holding every robot joint at `start` (rad) with stiffness
    /// `stiffness`; commands reach the motors `latency_s` late.
    pub fn new(robot: &Robot, start: &[f64], stiffness: f64, latency_s: f64) -> Motion {
        let joints = robot
            .joints
            .iter()
            .map(|j| JointInfo { lower: j.limits.lower, upper: j.limits.upper, max_speed: j.velocity_rad_s })
            .collect();
        let hold = |v: f64| vec![Segment { from_s: f64::NEG_INFINITY, source: Source::Hold(v) }];
        Motion {
            joints,
            segments: start.iter().map(|&v| hold(v)).collect(),
            stiffness: start
                .iter()
                .map(|_| vec![StiffSegment { from_s: f64::NEG_INFINITY, from: stiffness, keys: Vec::new() }])
                .collect(),
            tasks: Vec::new(),
            next_id: 1,
            keep_s: latency_s + 1.0,
        }
    }

    fn segment(&self, j: usize, t: f64) -> &Segment {
        let list = &self.segments[j];
        let i = list.partition_point(|s| s.from_s <= t + TIME_EPS_S);
        &list[i.saturating_sub(1)]
    }

    fn stiff_segment(&self, j: usize, t: f64) -> &StiffSegment {
        let list = &self.stiffness[j];
        let i = list.partition_point(|s| s.from_s <= t + TIME_EPS_S);
        &list[i.saturating_sub(1)]
    }

    /// Joint `j`'s commanded angle at ALMotion time `t` (its actuator
    /// value), rad.
    pub fn value(&self, j: usize, t: f64) -> f64 {
        let info = &self.joints[j];
        match &self.segment(j, t).source {
            Source::Hold(v) => *v,
            Source::Curve { curve, start_s, offset, fade_s } => {
                curve_value(curve, t - start_s, *offset, *fade_s, info.lower, info.upper)
            }
            Source::Approach { from, start_s, target, speed, .. } => {
                let reach = speed * (t - start_s).max(0.0);
                from + (target - from).clamp(-reach, reach)
            }
        }
    }

    /// What joint `j`'s motor is asked to do at ALMotion time `t`.
    pub fn drive(&self, j: usize, t: f64) -> Drive {
        match &self.segment(j, t).source {
            Source::Approach { target, fraction, .. } => Drive::Approach { target: *target, fraction: *fraction },
            _ => Drive::Track(self.value(j, t)),
        }
    }

    /// Joint `j`'s stiffness at ALMotion time `t`, 0..1.
    pub fn stiffness(&self, j: usize, t: f64) -> f64 {
        self.stiff_segment(j, t).at(t)
    }

    /// The task `id`, if there is one.
    pub fn task(&self, id: TaskId) -> Option<&Task> {
        self.tasks.iter().find(|t| t.id == id)
    }

    /// Whether any task holds one of `joints` at time `t`.
    pub fn busy(&self, joints: &[usize], t: f64) -> bool {
        self.tasks
            .iter()
            .any(|k| k.running(t) && (k.joints.iter().chain(&k.stiffness_joints)).any(|j| joints.contains(j)))
    }

    /// When the last task stops, s (`None`: no task ever ran).
    pub fn quiet_from(&self) -> Option<f64> {
        self.tasks.iter().map(Task::stop_s).reduce(f64::max)
    }

    fn new_task(&mut self, end_s: f64) -> TaskId {
        let id = self.next_id;
        self.next_id += 1;
        self.tasks.push(Task { id, joints: Vec::new(), stiffness_joints: Vec::new(), end_s, ended_s: None });
        id
    }

    /// Takes joint `j`'s angle (or, with `stiffness`, its stiffness) from
    /// the task that holds it, at time `t`.
    fn take(&mut self, j: usize, stiffness: bool, t: f64) {
        for task in self.tasks.iter_mut().filter(|k| k.ended_s.is_none()) {
            let list = if stiffness { &mut task.stiffness_joints } else { &mut task.joints };
            if let Some(p) = list.iter().position(|&x| x == j) {
                list.remove(p);
                if task.joints.is_empty() && task.stiffness_joints.is_empty() && t < task.end_s {
                    task.ended_s = Some(t);
                }
            }
        }
    }

    fn push(&mut self, j: usize, segment: Segment) {
        let horizon = segment.from_s - self.keep_s;
        let list = &mut self.segments[j];
        // Keep the last segment that starts before the horizon (it still
        // drives the motors then) and everything after it.
        let old = list.partition_point(|s| s.from_s <= horizon);
        if old > 1 {
            list.drain(..old - 1);
        }
        list.push(segment);
    }

    fn push_stiffness(&mut self, j: usize, segment: StiffSegment) {
        let horizon = segment.from_s - self.keep_s;
        let list = &mut self.stiffness[j];
        let old = list.partition_point(|s| s.from_s <= horizon);
        if old > 1 {
            list.drain(..old - 1);
        }
        list.push(segment);
    }

    /// Starts a task that plays `curves` from time `t` (each from wherever
    /// its joint is then); returns its id and when it ends.
    pub fn play(&mut self, t: f64, curves: Vec<CurveCommand>) -> (TaskId, f64) {
        let duration = curves.iter().filter_map(|c| c.curve.keys.last()).map(|k| k.time_s.max(0.0)).fold(0.0, f64::max);
        let id = self.new_task(t + duration);
        for CurveCommand { joint, curve } in curves {
            let from = self.value(joint, t);
            let offset = from - curve.evaluate(0.0);
            let fade_s = curve.keys.iter().map(|k| k.time_s).find(|s| *s > 1e-6).unwrap_or(0.5);
            self.take(joint, false, t);
            let source = Source::Curve { curve: Arc::new(curve), start_s: t, offset, fade_s };
            self.push(joint, Segment { from_s: t, source });
            self.tasks.last_mut().expect("just made").joints.push(joint);
        }
        (id, t + duration)
    }

    /// `setAngles`: every joint moves towards its target at `fraction` of
    /// its speed limit from time `t`; returns the task and when every
    /// joint gets there.
    pub fn set_angles(&mut self, t: f64, targets: &[(usize, f64)], fraction: f64) -> (TaskId, f64) {
        let mut end = t;
        let mut segments = Vec::with_capacity(targets.len());
        for &(j, target) in targets {
            let info = &self.joints[j];
            let target = target.clamp(info.lower, info.upper);
            let from = self.value(j, t);
            let speed = info.max_speed * fraction;
            if speed > 0.0 {
                end = end.max(t + (target - from).abs() / speed);
            }
            segments.push((j, Source::Approach { from, start_s: t, target, fraction, speed }));
        }
        let id = self.new_task(end);
        for (j, source) in segments {
            self.take(j, false, t);
            self.push(j, Segment { from_s: t, source });
            self.tasks.last_mut().expect("just made").joints.push(j);
        }
        (id, end)
    }

    /// Stiffness paths from time `t`: per joint, (absolute time, value)
    /// keys after `t` (one key at `t`: at once).
    pub fn stiffen(&mut self, t: f64, paths: Vec<(usize, Vec<(f64, f64)>)>) -> (TaskId, f64) {
        let end = paths.iter().flat_map(|(_, k)| k.last()).map(|k| k.0).fold(t, f64::max);
        let id = self.new_task(end);
        for (j, keys) in paths {
            let from = self.stiffness(j, t);
            self.take(j, true, t);
            self.push_stiffness(j, StiffSegment { from_s: t, from, keys });
            self.tasks.last_mut().expect("just made").stiffness_joints.push(j);
        }
        (id, end)
    }

    /// A task that holds nothing and ends at once (a posted call that is
    /// not a motion).
    pub fn instant(&mut self, t: f64) -> TaskId {
        let id = self.new_task(t);
        self.tasks.last_mut().expect("just made").ended_s = Some(t);
        id
    }

    /// Kills task `id` at time `t`: its joints hold where it left them, its
    /// stiffness where it was. Whether it was running.
    pub fn kill(&mut self, id: TaskId, t: f64) -> bool {
        let Some(k) = self.tasks.iter().position(|k| k.id == id) else { return false };
        if !self.tasks[k].running(t) {
            return false;
        }
        let joints = std::mem::take(&mut self.tasks[k].joints);
        let stiff = std::mem::take(&mut self.tasks[k].stiffness_joints);
        self.tasks[k].ended_s = Some(t);
        for j in joints {
            let v = self.value(j, t);
            self.push(j, Segment { from_s: t, source: Source::Hold(v) });
        }
        for j in stiff {
            let v = self.stiffness(j, t);
            self.push_stiffness(j, StiffSegment { from_s: t, from: v, keys: Vec::new() });
        }
        true
    }

    /// Kills every task that holds one of `joints` (all tasks for `None`)
    /// at time `t`; returns how many.
    pub fn kill_using(&mut self, joints: Option<&[usize]>, t: f64) -> usize {
        let ids: Vec<TaskId> = self
            .tasks
            .iter()
            .filter(|k| k.running(t))
            .filter(|k| joints.is_none_or(|js| k.joints.iter().chain(&k.stiffness_joints).any(|j| js.contains(j))))
            .map(|k| k.id)
            .collect();
        ids.iter().filter(|&&id| self.kill(id, t)).count()
    }
}

/// A curve's value `t` s after its task began, with the start offset
/// fading by `fade_s` (as [`crate::simulate::motion`]'s playback), clamped.
fn curve_value(curve: &Curve, t: f64, offset: f64, fade_s: f64, lower: f64, upper: f64) -> f64 {
    let v = curve.evaluate(t);
    let v = if offset != 0.0 {
        let left = if t <= 0.0 { 1.0 } else { (1.0 - t / fade_s).max(0.0) };
        v + offset * left
    } else {
        v
    };
    if v.is_finite() { v.clamp(lower, upper) } else { 0.0_f64.clamp(lower, upper) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeline::{Handle, Interpolation, Key};

    fn line(joint: &str, keys: &[(f64, f64)]) -> Curve {
        Curve {
            joint: joint.into(),
            unit: crate::timeline::CurveUnit::Radian,
            muted: false,
            keys: keys
                .iter()
                .map(|&(t, v)| Key {
                    time_s: t,
                    value: v,
                    left: Handle::flat(Interpolation::Linear, 0.0),
                    right: Handle::flat(Interpolation::Linear, 0.0),
                })
                .collect(),
        }
    }

    fn motion() -> (Robot, Motion) {
        let robot = Robot::nao_v5();
        let start = vec![0.0; robot.joints.len()];
        let m = Motion::new(&robot, &start, 1.0, 0.0);
        (robot, m)
    }

    #[test]
    fn a_curve_starts_from_where_the_joint_is_and_fades_by_its_first_key() {
        let (robot, mut m) = motion();
        let j = robot.joint_index("HeadYaw").unwrap();
        let (_, end) = m.play(1.0, vec![CurveCommand { joint: j, curve: line("HeadYaw", &[(1.0, 0.5)]) }]);
        assert_eq!(end, 2.0);
        assert_eq!(m.value(j, 1.0), 0.0);
        assert!((m.value(j, 1.5) - 0.25).abs() < 1e-12);
        assert!((m.value(j, 3.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_new_command_takes_only_its_joints_from_a_running_task() {
        let (robot, mut m) = motion();
        let (a, b) = (robot.joint_index("HeadYaw").unwrap(), robot.joint_index("HeadPitch").unwrap());
        let curves = vec![
            CurveCommand { joint: a, curve: line("HeadYaw", &[(2.0, 0.5)]) },
            CurveCommand { joint: b, curve: line("HeadPitch", &[(2.0, 0.3)]) },
        ];
        let (first, _) = m.play(0.0, curves);
        let (second, _) = m.set_angles(1.0, &[(a, -0.2)], 0.1);
        assert!(m.task(first).unwrap().running(1.5), "the first task still plays HeadPitch");
        assert_eq!(m.task(second).unwrap().joints, vec![a]);
        assert_eq!(m.task(first).unwrap().joints, vec![b]);
        assert!(matches!(m.drive(a, 1.5), Drive::Approach { target, .. } if target == -0.2));
        // Both its joints taken: the first task ends.
        m.set_angles(1.2, &[(b, 0.0)], 0.1);
        assert!(!m.task(first).unwrap().running(1.3));
    }

    #[test]
    fn killing_a_task_holds_its_joints_where_they_are() {
        let (robot, mut m) = motion();
        let j = robot.joint_index("HeadYaw").unwrap();
        let (id, _) = m.play(0.0, vec![CurveCommand { joint: j, curve: line("HeadYaw", &[(2.0, 1.0)]) }]);
        assert!(m.kill(id, 1.0));
        assert!((m.value(j, 5.0) - 0.5).abs() < 1e-12);
        assert!(!m.kill(id, 1.5), "a dead task cannot be killed twice");
    }

    #[test]
    fn stiffness_ramps_linearly_and_setangles_ramps_at_its_speed() {
        let (robot, mut m) = motion();
        let j = robot.joint_index("LKneePitch").unwrap();
        m.stiffen(0.0, vec![(j, vec![(0.0, 0.0)])]);
        let (_, end) = m.stiffen(1.0, vec![(j, vec![(2.0, 1.0)])]);
        assert_eq!(end, 2.0);
        assert!((m.stiffness(j, 1.5) - 0.5).abs() < 1e-12);
        assert_eq!(m.stiffness(j, 2.5), 1.0);
        let speed = robot.joints[j].velocity_rad_s * 0.5;
        let (_, end) = m.set_angles(0.0, &[(j, 1.0)], 0.5);
        assert!((end - 1.0 / speed).abs() < 1e-12);
        assert!(speed * 0.1 < 1.0);
        assert!((m.value(j, 0.1) - 0.1 * speed).abs() < 1e-12);
        assert_eq!(m.value(j, end + 0.1), 1.0);
    }
}
