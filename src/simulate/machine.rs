//! The simulated NAO as a machine stepped one control period at a time.
//!
//! [`Machine::new`] builds the world (floor, chair, the robot in its start
//! pose, lifted clear of anything it starts inside); [`Machine::period`]
//! moves every motor's reference over one control period (as NAOqi's DCM
//! interpolates a timed command, never faster than a speed cap), steps the
//! physics, and records a [`SimSample`] with the fall rule applied. Whoever
//! drives the machine (the timeline played open loop, the runtime
//! controller, a script through the NAOqi shim) decides the commands; the
//! machine only executes them and keeps the record [`Machine::report`]
//! judges.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use rapier3d_f64::prelude::{IntegrationParameters, PhysicsWorld};

use super::control::Reference;
use super::model::{self, Model, MotorTuning, Role};
use super::report::{CONTACT_FRACTION, Fall, FallDirection, PlacedChair, SimSample, TorquePeak};
use super::world::{self, Contacts};
use super::{SimError, SimOptions};
use crate::chair::Chair;
use crate::pose::Pose;
use crate::robot::Robot;
use crate::robot::kinematics::Body;
use crate::stability::GRAVITY_M_S2;
use crate::timeline::Curve;

/// The soles' CoP is reported when they carry at least this fraction.
const COP_FRACTION: f64 = 0.05;
/// How long the simulation goes on after a fall, s.
const AFTER_FALL_S: f64 = 0.5;
/// The hold ends once NAO has been at rest this long, s ...
const REST_S: f64 = 0.5;
/// ... its CoM within this of where it was, m ...
const REST_COM_M: f64 = 0.0002;
/// ... and every joint within this, rad.
const REST_JOINT_RAD: f64 = 0.001;

/// The world, the robot in it, and the record of the run.
pub(crate) struct Machine<'a> {
    pub(super) robot: &'a Robot,
    pub(super) options: &'a SimOptions,
    pub(super) model: Model,
    world: PhysicsWorld,
    link_ids: Vec<usize>,
    /// Physics steps per control period.
    per_period: usize,
    /// The control period, s.
    pub(super) period_s: f64,
    /// Control periods done.
    periods_done: usize,
    /// When the commands become constant, s of timeline time (the end of
    /// the timeline, or of the controller's run): the hold's rest rule waits
    /// for it.
    pub(super) duration: f64,
    /// The reference each simulated joint's motor tracks.
    pub(super) refs: Vec<Reference>,
    pub(super) contacts: Contacts,
    /// Angle and speed of each simulated joint after the last step.
    pub(super) states: Vec<(f64, f64)>,
    /// World pose of every link after the last period.
    pub(super) poses: Vec<Isometry3<f64>>,
    pub(super) weight_n: f64,
    pub(super) samples: Vec<SimSample>,
    pub(super) torque: Option<TorquePeak>,
    pub(super) saturation: BTreeMap<usize, (f64, f64)>,
    /// Timeline time at the end of the last period, s.
    pub(super) end_s: f64,
    head0: f64,
    pub(super) fall: Option<Fall>,
    fall_at: Option<f64>,
    /// Per sample: the robot collider other than the soles and seat parts
    /// that the chair pushed hardest, if any.
    pub(super) pushers: Vec<Option<usize>>,
}

/// Where the machine starts.
pub(crate) struct Start<'a> {
    /// The pose NAO actually sits in (the plan's with the start offsets).
    pub actual_pose: &'a Pose,
    pub chair: Option<PlacedChair>,
    /// When the commands become constant, s (see [`Machine::duration`]).
    pub duration_s: f64,
}

impl<'a> Machine<'a> {
    /// Builds the world with the robot in `start.actual_pose`, its ground
    /// frame at `placement` in the world (lifted clear of what it starts
    /// inside, [`start_lift`], or tilted back onto a seat below it,
    /// [`start_tilt`]).
    pub(crate) fn new(
        robot: &'a Robot,
        options: &'a SimOptions,
        start: Start<'_>,
        placement: Isometry3<f64>,
    ) -> Result<Machine<'a>, SimError> {
        let mut world = PhysicsWorld::new();
        let [pitch, roll] = options.floor_tilt_rad;
        let gravity = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), roll)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
            * Vector3::new(0.0, 0.0, -GRAVITY_M_S2);
        world.gravity = model::rvec(&gravity);
        world.integration_parameters = IntegrationParameters {
            dt: options.step_s,
            num_solver_iterations: options.substeps,
            // NAO is a tenth of rapier's human scale: millimetre slop, and
            // contacts recomputed every step.
            length_unit: 0.1,
            contact_recycling: false,
            contact_clustering: false,
            num_internal_pgs_iterations: options.solver_iterations,
            ..IntegrationParameters::default()
        };
        world::build(
            &mut world,
            start.chair.as_ref().map(|p| (&p.chair, p.front_edge_x_m)),
            options.materials.floor_friction,
        );
        let tuning = MotorTuning {
            stiffness: options.stiffness,
            saturation_error_rad: options.servo.saturation_error_rad,
            damping_time_s: options.servo.damping_time_s,
            friction: options.materials.body_friction,
            sole_friction: options.materials.sole_friction,
            seat_part_friction: options.materials.seat_part_friction,
            restitution: options.materials.restitution,
        };
        let model = model::build(robot, start.actual_pose, &placement, &tuning, &mut world)?;
        world::tag_robot(&mut world, &model);
        let link_ids = model.link_ids(&world);
        let refs = model
            .joints
            .iter()
            .map(|sj| {
                let j = sj.follows.unwrap_or(sj.joint);
                Reference::new(start.actual_pose.value(j), sj.motor.map_or(f64::INFINITY, |m| m.velocity_rad_s))
            })
            .collect();
        let per_period = ((options.control_period_s / options.step_s).round() as usize).max(1);
        let mut machine = Machine {
            robot,
            options,
            contacts: Contacts::new(model.colliders.len()),
            states: Vec::with_capacity(link_ids.len()),
            poses: Vec::with_capacity(robot.links.len()),
            weight_n: model.mass_kg * GRAVITY_M_S2,
            model,
            world,
            link_ids,
            per_period,
            period_s: per_period as f64 * options.step_s,
            periods_done: 0,
            duration: start.duration_s,
            refs,
            samples: Vec::new(),
            torque: None,
            saturation: BTreeMap::new(),
            end_s: 0.0,
            head0: 0.0,
            fall: None,
            fall_at: None,
            pushers: Vec::new(),
        };
        // The head's height at the start, for the fall rule.
        machine.model.link_poses(&machine.world, &mut machine.poses);
        machine.head0 = head_top(robot, &machine.poses).z;
        Ok(machine)
    }

    /// Timeline time at the start of the next period, s (negative while
    /// settling).
    pub(crate) fn time_s(&self) -> f64 {
        self.periods_done as f64 * self.period_s - self.options.settle_s
    }

    /// Whether the run is over: half a second after a fall, or at rest in
    /// the hold after [`Machine::duration`].
    pub(crate) fn finished(&self) -> bool {
        let t1 = self.end_s;
        if self.fall_at.is_some_and(|t| t1 >= t + AFTER_FALL_S) {
            return true;
        }
        self.fall.is_none() && t1 > self.duration && self.at_rest(t1)
    }

    /// One control period from [`Machine::time_s`]: each simulated joint's
    /// reference moves from `from` towards `to` (linearly over the period's
    /// physics steps, as the DCM interpolates), never faster than `speed`
    /// (rad/s, per joint); then one sample is recorded, `to` as its targets.
    pub(crate) fn period(&mut self, from: &[f64], to: &[f64], speed: &[f64]) -> Result<(), SimError> {
        let dt = self.options.step_s;
        let period = self.period_s;
        let t0 = self.time_s();
        let t1 = t0 + period;
        self.contacts.clear();
        for s in 0..self.per_period {
            let frac = (s + 1) as f64 / self.per_period as f64;
            for (i, r) in self.refs.iter_mut().enumerate() {
                r.advance_at_most(from[i] + frac * (to[i] - from[i]), dt, speed[i]);
                self.model.set_motor(&mut self.world, self.link_ids[i], i, r.position, r.velocity);
            }
            self.world.step();
            self.contacts.accumulate(&self.world, &self.model);
            self.model.joint_states(&self.world, &self.link_ids, &mut self.states);
            self.track_torque(t0 + frac * period, dt);
        }
        self.model.link_poses(&self.world, &mut self.poses);
        self.periods_done += 1;
        if !self.poses[self.robot.root].translation.vector.iter().all(|v| v.is_finite()) {
            return Err(SimError::Unstable { time_s: t1 });
        }
        let sample = self.sample(&self.world, t1, period, &self.contacts, &self.states, &self.poses, to);
        if self.fall.is_none() {
            self.fall = self.detect_fall(&sample, &self.poses);
            if self.fall.is_some() {
                self.fall_at = Some(t1);
            }
        }
        self.samples.push(sample);
        self.pushers.push(self.hardest_pusher(&self.contacts));
        self.end_s = t1;
        Ok(())
    }

    /// Puts every simulated joint's reference at `positions` (at rest), before
    /// the first period.
    pub(crate) fn reset_references(&mut self, positions: &[f64]) {
        for (r, &p) in self.refs.iter_mut().zip(positions) {
            *r = Reference::new(p, r.max_speed());
        }
    }

    /// Sets simulated joint `k`'s motor torque cap, N m (a joint without a
    /// motor of its own has none to set).
    pub(crate) fn set_torque_cap(&mut self, k: usize, cap_n_m: f64) {
        self.model.set_motor_cap(&mut self.world, self.link_ids[k], k, cap_n_m);
    }

    /// The speed cap of each simulated joint's reference, rad/s.
    pub(crate) fn max_speeds(&self) -> Vec<f64> {
        self.refs.iter().map(|r| r.max_speed()).collect()
    }

    /// The torso's angular velocity in the world, rad/s.
    pub(crate) fn root_angular_velocity(&self) -> Vector3<f64> {
        self.model.bodies[self.robot.root].and_then(|b| self.world.bodies.get(b)).map_or(Vector3::zeros(), |rb| {
            let w = rb.angvel();
            Vector3::new(w.x, w.y, w.z)
        })
    }

    /// Whether NAO has been at rest through the last [`REST_S`] of the hold:
    /// the CoM within [`REST_COM_M`] and every joint within
    /// [`REST_JOINT_RAD`] of where they were then, the hold begun at least
    /// that long ago. Nothing changes after that (the commands are
    /// constant), so the hold may end there.
    fn at_rest(&self, t: f64) -> bool {
        if t < self.duration + self.options.latency_s + REST_S {
            return false;
        }
        let n = self.samples.len();
        let periods = (REST_S / self.options.control_period_s).round() as usize;
        if n <= periods {
            return false;
        }
        let last = &self.samples[n - 1];
        self.samples[n - 1 - periods..n - 1].iter().all(|s| {
            (0..3).all(|k| (s.com_m[k] - last.com_m[k]).abs() <= REST_COM_M)
                && s.actual_rad.iter().zip(&last.actual_rad).all(|(a, b)| (a - b).abs() <= REST_JOINT_RAD)
                && s.on_seat == last.on_seat
        })
    }

    fn hardest_pusher(&self, contacts: &Contacts) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, (_, spec)) in self.model.colliders.iter().enumerate() {
            let f = contacts.chair[i];
            if spec.role == Role::Other && f > 0.0 && best.is_none_or(|b| f > b.1) {
                best = Some((i, f));
            }
        }
        best.map(|b| b.0)
    }

    fn track_torque(&mut self, t: f64, dt: f64) {
        for (i, sj) in self.model.joints.iter().enumerate() {
            let Some(m) = sj.motor else { continue };
            let (q, v) = self.states[i];
            let r = &self.refs[i];
            let tau = (m.kp * (r.position - q) + m.kd * (r.velocity - v)).clamp(-m.cap_n_m, m.cap_n_m);
            let ratio = if m.cap_n_m > 0.0 { tau.abs() / m.cap_n_m } else { 0.0 };
            if self.torque.as_ref().is_none_or(|p| ratio > p.ratio) {
                self.torque = Some(TorquePeak {
                    joint: self.robot.joints[sj.joint].name.clone(),
                    torque_n_m: tau,
                    cap_n_m: m.cap_n_m,
                    ratio,
                    time_s: t,
                });
            }
            if ratio >= 0.999 {
                let e = self.saturation.entry(i).or_insert((t, 0.0));
                e.1 += dt;
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        world: &PhysicsWorld,
        t: f64,
        period: f64,
        contacts: &Contacts,
        states: &[(f64, f64)],
        poses: &[Isometry3<f64>],
        targets: &[f64],
    ) -> SimSample {
        let robot = self.robot;
        let mut com = Vector3::zeros();
        let mut mass = 0.0;
        for b in self.model.bodies.iter().flatten() {
            if let Some(rb) = world.bodies.get(*b) {
                let p = rb.center_of_mass();
                com += rb.mass() * Vector3::new(p.x, p.y, p.z);
                mass += rb.mass();
            }
        }
        let com = if mass > 0.0 { com / mass } else { com };
        let feet = Feet::new(robot, poses);
        let sole_force = [contacts.sole[0] / period, contacts.sole[1] / period];
        let total = sole_force[0] + sole_force[1];
        let cop = (total > COP_FRACTION * self.weight_n)
            .then(|| [contacts.sole_moment[0] / (total * period), contacts.sole_moment[1] / (total * period)]);
        let mut seat = 0.0;
        let mut chair_other = 0.0;
        let mut floor_other = 0.0;
        for (i, (_, spec)) in self.model.colliders.iter().enumerate() {
            match spec.role {
                Role::Seat => seat += contacts.chair[i] / period,
                Role::Other => chair_other += contacts.chair[i] / period,
                Role::Sole(_) => {}
            }
            floor_other += contacts.floor[i] / period;
        }
        let hip = midpoint(
            poses[robot.joints[robot.chain.l_hip].child].translation.vector,
            poses[robot.joints[robot.chain.r_hip].child].translation.vector,
        );
        let up = poses[robot.root].rotation * Vector3::z();
        SimSample {
            time_s: t,
            com_m: [com.x, com.y, com.z],
            com_x_feet_m: feet.x_of(&com),
            cop_m: cop,
            cop_x_feet_m: cop.map(|p| feet.x_of(&Vector3::new(p[0], p[1], 0.0))),
            sole_force_n: sole_force,
            seat_force_n: seat,
            chair_other_force_n: chair_other,
            floor_other_force_n: floor_other,
            hip_m: [hip.x, hip.y, hip.z],
            head_top_z_m: head_top(robot, poses).z,
            torso_tilt_rad: up.z.clamp(-1.0, 1.0).acos(),
            sole_m: [feet.left.into(), feet.right.into()],
            on_seat: seat > CONTACT_FRACTION * self.weight_n,
            target_rad: targets.to_vec(),
            actual_rad: states.iter().map(|s| s.0).collect(),
        }
    }

    fn detect_fall(&self, s: &SimSample, poses: &[Isometry3<f64>]) -> Option<Fall> {
        let rule = if s.torso_tilt_rad > self.options.fall.max_tilt_rad {
            "tilt"
        } else if s.head_top_z_m < self.options.fall.min_head_fraction * self.head0 {
            "head-height"
        } else {
            return None;
        };
        let feet = Feet::new(self.robot, poses);
        let up = poses[self.robot.root].rotation * Vector3::z();
        let lateral = Vector3::z().cross(&feet.forward);
        // The way the torso leans if it leans, else where the CoM is.
        let (fwd, side) = if s.torso_tilt_rad > 0.2 {
            (up.dot(&feet.forward), up.dot(&lateral))
        } else {
            let com = Vector3::from(s.com_m) - feet.mid.coords;
            (com.dot(&feet.forward), com.dot(&lateral))
        };
        let direction = if side.abs() > fwd.abs() {
            FallDirection::Sideways
        } else if fwd > 0.0 {
            FallDirection::Forwards
        } else {
            FallDirection::Backwards
        };
        Some(Fall { time_s: s.time_s, direction, rule })
    }
}

/// x of the chair's front edge ([`Chair::front_edge_x_m`]), the timeline
/// evaluated every 10 ms (the feet planted until the hips first rest).
pub(super) fn chair_front_x(
    robot: &Robot,
    curves: &[(usize, &Curve)],
    pose0: &Pose,
    duration: f64,
    chair: &Chair,
) -> f64 {
    let steps = (duration / 0.01).ceil().clamp(0.0, 60_000.0) as usize;
    let mut pose = pose0.clone();
    let mut kin = crate::robot::kinematics::Kinematics::new(robot);
    let seated_hip_z = chair.height_m + robot.seat.hip_above_seat_m;
    // Per sample: the hips (x, z) and the shells.
    let samples: Vec<((f64, f64), Vec<crate::clearance::Placed>)> = (0..=steps)
        .map(|k| {
            let t = (k as f64 * 0.01).min(duration);
            if k > 0 {
                for &(i, curve) in curves {
                    pose.set(i, curve.evaluate(t));
                }
            }
            kin.update(robot, if k == 0 { pose0 } else { &pose });
            let hip = kin.hip(robot);
            ((hip.x, hip.z), crate::clearance::placed_shells(robot, &kin).collect())
        })
        .collect();
    chair.front_edge_x_m(
        samples.len(),
        |k| samples[k].0.0,
        |k, front| {
            crate::chair::sitting_gap_m(
                crate::clearance::seat_gap(robot, &samples[k].1, &chair.seat(front)),
                samples[k].0.1 - seated_hip_z,
            )
        },
    )
}

/// How far NAO must be tilted back about its heels so that the parts it sits
/// on rest on a seat below them, rad (0 when they are on it or inside it, or
/// without a chair): NAO seated in a pose made for a higher seat rests on its
/// buttocks and heels, leaning back, as a user would seat it. The heels are
/// the rear edges of the soles; `body` is in the ground frame, placed by
/// `base` first (the lift and shift of [`start_lift`]: a sole a little in the
/// floor lifts NAO, and the tilt then brings the seat parts down from there).
pub(super) fn start_tilt(
    robot: &Robot,
    body: &Body,
    base: Isometry3<f64>,
    shapes: &[model::ShapeSpec],
    env: &[(world::Thing, rapier3d_f64::prelude::SharedShape, Isometry3<f64>)],
) -> f64 {
    let chair: Vec<_> = env.iter().filter(|(t, _, _)| *t == world::Thing::Chair).collect();
    if chair.is_empty() {
        return 0.0;
    }
    let heel = heel_point(robot, body, base);
    let gap = |tilt: f64| -> f64 {
        let placement = heel_tilt(heel, tilt) * base;
        let mut gap = f64::INFINITY;
        for spec in shapes.iter().filter(|s| s.role == Role::Seat) {
            let pose = placement * body.links[spec.link] * spec.local;
            for (_, shape, env_pose) in &chair {
                if let Ok(d) = rapier3d_f64::parry::query::distance(
                    &model::rpose(&pose),
                    spec.shape.as_ref(),
                    &model::rpose(env_pose),
                    shape.as_ref(),
                ) {
                    gap = gap.min(d.distance);
                }
            }
        }
        gap
    };
    if gap(0.0) <= 0.001 {
        return 0.0;
    }
    // Bisect the tilt at which the seat parts touch (at most 0.6 rad: a
    // seat lower than that leaves NAO where it is, on its heels).
    let (mut lo, mut hi) = (0.0, 0.6);
    if gap(hi) > 0.0 {
        return 0.0;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if gap(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The middle of the heel line (the soles' rear edges) once `base` has
/// placed `body`.
pub(super) fn heel_point(robot: &Robot, body: &Body, base: Isometry3<f64>) -> Point3<f64> {
    let sole = |frame: usize| body.frame_origin(robot, frame);
    let mid = 0.5 * (sole(robot.left_sole) + sole(robot.right_sole).coords);
    base * Point3::new(mid.x - robot.sole.back_m, 0.0, mid.z)
}

/// The world turned back by `tilt` rad about the heel line through `heel`
/// (across the feet).
pub(super) fn heel_tilt(heel: Point3<f64>, tilt: f64) -> Isometry3<f64> {
    let pivot = Translation3::from(heel.coords);
    let turn = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -tilt);
    pivot * Isometry3::from_parts(Translation3::identity(), turn) * pivot.inverse()
}

/// How far the robot must be lifted, and moved forward (away from the
/// chair), so that none of its shapes starts inside the floor or the chair,
/// m: a shape in the floor or in the top of the seat lifts it; one against a
/// face of the chair (a calf against the seat's front edge, with the
/// shells a little larger than planned) moves it forward instead, as a user
/// seating NAO would, rather than lifting it over the edge.
pub(super) fn start_lift(
    body: &Body,
    robot: &[model::ShapeSpec],
    env: &[(world::Thing, rapier3d_f64::prelude::SharedShape, Isometry3<f64>)],
) -> (f64, f64) {
    let mut lift: f64 = 0.0;
    let mut shift: f64 = 0.0;
    for spec in robot {
        let pose = body.links[spec.link] * spec.local;
        for (thing, shape, env_pose) in env {
            let contact = rapier3d_f64::parry::query::contact(
                &model::rpose(&pose),
                spec.shape.as_ref(),
                &model::rpose(env_pose),
                shape.as_ref(),
                0.0,
            );
            if let Ok(Some(c)) = contact {
                if c.dist < 0.0 {
                    let n = c.normal2;

                    if *thing == world::Thing::Chair && n.z.abs() < 0.5 && n.x > 0.0 {
                        // Against a face of the chair that looks forward.
                        shift = shift.max(-c.dist / n.x.max(0.2));
                    } else {
                        // Penetration along the normal, converted to a lift.
                        lift = lift.max(-c.dist / n.z.abs().max(0.2));
                    }
                }
            }
        }
    }
    (lift, shift)
}

/// The feet: the points below the ankles and the direction they face.
pub(super) struct Feet {
    left: Point3<f64>,
    right: Point3<f64>,
    mid: Point3<f64>,
    /// Horizontal unit vector the feet face.
    forward: Vector3<f64>,
}

impl Feet {
    pub(super) fn new(robot: &Robot, poses: &[Isometry3<f64>]) -> Feet {
        let frame = |i: usize| {
            let f = &robot.frames[i];
            poses[f.link] * Translation3::from(f.origin_m)
        };
        let (l, r) = (frame(robot.left_sole), frame(robot.right_sole));
        let left = Point3::from(l.translation.vector);
        let right = Point3::from(r.translation.vector);
        let mut forward = l.rotation * Vector3::x() + r.rotation * Vector3::x();
        forward.z = 0.0;
        let forward = if forward.norm() > 1e-9 { forward.normalize() } else { Vector3::x() };
        Feet { left, right, mid: nalgebra::center(&left, &right), forward }
    }

    /// x of a point relative to the feet (forward of the ankles' midpoint).
    pub(super) fn x_of(&self, p: &Vector3<f64>) -> f64 {
        let d = p - self.mid.coords;
        Vector3::new(d.x, d.y, 0.0).dot(&self.forward)
    }
}

fn midpoint(a: Vector3<f64>, b: Vector3<f64>) -> Point3<f64> {
    Point3::from(0.5 * (a + b))
}

fn head_top(robot: &Robot, poses: &[Isometry3<f64>]) -> Point3<f64> {
    match robot.frames.iter().find(|f| f.name == "head_top") {
        Some(f) => poses[f.link] * Point3::from(f.origin_m),
        None => Point3::from(poses[robot.link_index("Head").unwrap_or(robot.root)].translation.vector),
    }
}
