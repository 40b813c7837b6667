//! NAO as a rapier multibody, built from a [`Robot`] description.
//!
//! * One dynamic rigid body per link that carries mass, with the link's
//!   mass, centre of mass and inertia tensor (about the CoM, link frame) as
//!   its only mass properties: the collision shapes have zero density.
//!   Massless leaf links (NAO's grippers, which only carry the hand-opening
//!   ratio) are left out together with their joints.
//! * The root link (NAO: `torso`) is the multibody's free-floating root; every
//!   other link hangs from its parent by a revolute multibody joint (reduced
//!   coordinates) at the description's origin and axis, with the
//!   description's limits.
//! * Each joint has a position motor (rapier's force-based implicit
//!   spring-damper) whose torque is capped at `effort_n_m` times the NAOqi
//!   stiffness; see [`super::control`] for the reference it tracks.
//! * `RHipYawPitch` is coupled to `LHipYawPitch` by a holonomic constraint
//!   (`q_R = q_L`) and has no motor of its own: on NAO both joints are driven
//!   by one motor, so one torque cap serves both.
//! * The description's collision shells (see [`shapes`]), touching only the
//!   floor and the chair, never each other.
//!
//! Conversions between stsc's nalgebra types and rapier's glam types happen
//! here and in [`super::world`] only.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::DQuat;
use rapier3d_f64::math::{Pose as RPose, Vector as RVec};
use rapier3d_f64::prelude::{
    ColliderBuilder, ColliderHandle, Group, InteractionGroups, InteractionTestMode, JointAxis, MassProperties,
    MotorModel, MultibodyDofCoupling, MultibodyIndex, PhysicsWorld, RevoluteJointBuilder, RigidBodyBuilder,
    RigidBodyHandle, SharedShape,
};

use super::SimError;
use crate::pose::Pose;
use crate::robot::kinematics::Body;
use crate::robot::{Robot, Shape, ShellRole};

/// Collision group of the robot's shapes; they collide with [`ENVIRONMENT`]
/// only.
pub(crate) const ROBOT: Group = Group::GROUP_1;
/// Collision group of the floor and the chair.
pub(crate) const ENVIRONMENT: Group = Group::GROUP_2;

/// What a robot shape is, for the contact bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    /// The sole of the left (0) or right (1) foot.
    Sole(usize),
    /// What NAO sits on: the buttock spheres and the thighs.
    Seat,
    /// Everything else (shanks, torso, arms, head).
    Other,
}

/// One primitive collision shape fixed to a link.
#[derive(Clone)]
pub(crate) struct ShapeSpec {
    pub link: usize,
    pub role: Role,
    pub shape: SharedShape,
    /// The shape's pose in the link frame.
    pub local: Isometry3<f64>,
    /// Short name for reports, e.g. `LThigh (buttock)`.
    pub name: String,
}

/// The robot's collision shapes: the description's shells
/// ([`Robot::shells`], docs/robot-files.md), each on its link. A sole
/// shell is the left sole if it hangs from the left sole frame's link, the
/// right one otherwise.
pub(crate) fn shapes(robot: &Robot) -> Vec<ShapeSpec> {
    let left_foot = robot.frames[robot.left_sole].link;
    robot
        .shells
        .iter()
        .map(|shell| {
            let role = match shell.role {
                ShellRole::Sole => Role::Sole(if shell.link == left_foot { 0 } else { 1 }),
                ShellRole::Seat => Role::Seat,
                ShellRole::Body => Role::Other,
            };
            let (shape, local) = match shell.shape {
                Shape::Sphere { center_m, radius_m } => {
                    (SharedShape::ball(radius_m), Isometry3::translation(center_m.x, center_m.y, center_m.z))
                }
                Shape::Capsule { a_m, b_m, radius_m } => {
                    (SharedShape::capsule(rvec(&a_m), rvec(&b_m), radius_m), Isometry3::identity())
                }
                Shape::Cuboid { center_m, half_m } => (
                    SharedShape::cuboid(half_m.x, half_m.y, half_m.z),
                    Isometry3::translation(center_m.x, center_m.y, center_m.z),
                ),
            };
            ShapeSpec { link: shell.link, role, shape, local, name: shell.name.clone() }
        })
        .collect()
}

/// One simulated joint.
#[derive(Debug, Clone)]
pub(crate) struct SimJoint {
    /// Index in `robot.joints`.
    pub joint: usize,
    /// The child link's rigid body.
    pub body: RigidBodyHandle,
    /// The motor, or `None` for a joint coupled to another one.
    pub motor: Option<MotorSpec>,
    /// The joint (index in `robot.joints`) whose motor also drives this one.
    pub follows: Option<usize>,
}

/// Gains and caps of one position motor.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MotorSpec {
    /// Spring constant, N m/rad.
    pub kp: f64,
    /// Damping constant, N m s/rad.
    pub kd: f64,
    /// Torque cap, N m.
    pub cap_n_m: f64,
    /// Speed cap of the reference, rad/s.
    pub velocity_rad_s: f64,
}

/// The robot in the world.
pub(crate) struct Model {
    /// Rigid body of each robot link, `None` for links left out.
    pub bodies: Vec<Option<RigidBodyHandle>>,
    pub multibody: MultibodyIndex,
    /// Simulated joints, parents first.
    pub joints: Vec<SimJoint>,
    /// Every collider of the robot with its shape description.
    pub colliders: Vec<(ColliderHandle, ShapeSpec)>,
    /// Total simulated mass, kg.
    pub mass_kg: f64,
}

/// How the motors are tuned.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MotorTuning {
    pub stiffness: f64,
    pub saturation_error_rad: f64,
    pub damping_time_s: f64,
    pub friction: f64,
    pub sole_friction: f64,
    pub seat_part_friction: f64,
    pub restitution: f64,
}

/// Converts an nalgebra vector to rapier's.
pub(crate) fn rvec(v: &Vector3<f64>) -> RVec {
    RVec::new(v.x, v.y, v.z)
}

/// Converts an nalgebra isometry to rapier's pose.
pub(crate) fn rpose(iso: &Isometry3<f64>) -> RPose {
    let q = iso.rotation.quaternion();
    RPose::from_parts(rvec(&iso.translation.vector), DQuat::from_xyzw(q.i, q.j, q.k, q.w))
}

/// Converts rapier's pose to an nalgebra isometry.
pub(crate) fn na_iso(pose: &RPose) -> Isometry3<f64> {
    let (t, r) = (pose.translation, pose.rotation);
    Isometry3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::new_normalize(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

/// Converts rapier's vector to an nalgebra point.
pub(crate) fn na_point(v: RVec) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

/// Links that are simulated: those with mass and those that carry links with
/// mass. A massless link that carries mass is an error.
fn simulated_links(robot: &Robot) -> Result<Vec<bool>, SimError> {
    let n = robot.links.len();
    let mut carries = vec![false; n];
    for (i, l) in robot.links.iter().enumerate() {
        carries[i] = l.mass_kg > 0.0;
    }
    // Children after parents in fk_order: walk it backwards to propagate.
    for &j in robot.fk_order.iter().rev() {
        let joint = &robot.joints[j];
        if carries[joint.child] {
            carries[joint.parent] = true;
        }
    }
    for (i, l) in robot.links.iter().enumerate() {
        if carries[i] && l.mass_kg <= 0.0 {
            return Err(SimError::MasslessLink { link: l.name.clone() });
        }
    }
    Ok(carries)
}

/// Builds the robot into `world` in `pose`, with its ground frame placed at
/// `placement` in the world (both nalgebra, metres).
pub(crate) fn build(
    robot: &Robot,
    pose: &Pose,
    placement: &Isometry3<f64>,
    tuning: &MotorTuning,
    world: &mut PhysicsWorld,
) -> Result<Model, SimError> {
    let simulated = simulated_links(robot)?;
    let body = Body::new(robot, pose);
    let mut bodies = vec![None; robot.links.len()];
    let mut mass_kg = 0.0;
    for (i, link) in robot.links.iter().enumerate() {
        if !simulated[i] {
            continue;
        }
        let com = rvec(&link.com_m);
        let props = match link.inertia_kg_m2 {
            Some(t) => {
                let m = rapier3d_f64::math::Matrix::from_cols_array(&[
                    t.xx, t.xy, t.xz, t.xy, t.yy, t.yz, t.xz, t.yz, t.zz,
                ]);
                MassProperties::with_inertia_matrix(com, link.mass_kg, m)
            }
            // No tensor given: a 2 cm sphere of the link's mass.
            None => {
                let i = 0.4 * link.mass_kg * 0.02 * 0.02;
                MassProperties::new(com, link.mass_kg, RVec::new(i, i, i))
            }
        };
        let rb = RigidBodyBuilder::dynamic()
            .pose(rpose(&(placement * body.links[i])))
            .additional_mass_properties(props)
            .can_sleep(false)
            .build();
        mass_kg += link.mass_kg;
        bodies[i] = Some(world.bodies.insert(rb));
    }
    let root =
        bodies[robot.root].ok_or_else(|| SimError::MasslessLink { link: robot.links[robot.root].name.clone() })?;

    let mut colliders = Vec::new();
    for spec in shapes(robot) {
        let Some(handle) = bodies[spec.link] else { continue };
        let friction = match spec.role {
            Role::Sole(_) => tuning.sole_friction,
            Role::Seat => tuning.seat_part_friction,
            Role::Other => tuning.friction,
        };
        let collider = ColliderBuilder::new(spec.shape.clone())
            .position(rpose(&spec.local))
            .density(0.0)
            .friction(friction)
            .friction_combine_rule(rapier3d_f64::prelude::CoefficientCombineRule::Min)
            .restitution(tuning.restitution)
            .restitution_combine_rule(rapier3d_f64::prelude::CoefficientCombineRule::Min)
            .collision_groups(InteractionGroups::new(ROBOT, ENVIRONMENT, InteractionTestMode::And))
            .build();
        let ch = world.colliders.insert_with_parent(collider, handle, &mut world.bodies);
        colliders.push((ch, spec));
    }

    let c = &robot.chain;
    let mut joints = Vec::new();
    for &j in &robot.fk_order {
        let joint = &robot.joints[j];
        let (Some(parent), Some(child)) = (bodies[joint.parent], bodies[joint.child]) else { continue };
        let follows = (j == c.r_hip_yaw_pitch && bodies[robot.joints[c.l_hip_yaw_pitch].child].is_some())
            .then_some(c.l_hip_yaw_pitch);
        let mut builder = RevoluteJointBuilder::new(rvec(&joint.axis.into_inner()))
            .local_anchor1(rvec(&joint.origin_m))
            .local_anchor2(RVec::ZERO)
            .limits([joint.limits.lower, joint.limits.upper])
            .contacts_enabled(false);
        let motor = if follows.is_none() && tuning.stiffness > 0.0 {
            let kp = joint.effort_n_m / tuning.saturation_error_rad;
            let spec = MotorSpec {
                kp,
                kd: kp * tuning.damping_time_s,
                cap_n_m: joint.effort_n_m * tuning.stiffness,
                velocity_rad_s: joint.velocity_rad_s,
            };
            builder = builder
                .motor_model(MotorModel::ForceBased)
                .motor_position(pose.value(j), spec.kp, spec.kd)
                .motor_max_force(spec.cap_n_m);
            Some(spec)
        } else {
            None
        };
        world
            .multibody_joints
            .insert(parent, child, builder, true)
            .ok_or_else(|| SimError::Joint { joint: joint.name.clone() })?;
        joints.push(SimJoint { joint: j, body: child, motor, follows });
    }
    let multibody = world
        .multibody_joints
        .rigid_body_link(root)
        .map(|l| l.multibody)
        .ok_or_else(|| SimError::Joint { joint: robot.links[robot.root].name.clone() })?;

    // Joint coordinates of the start pose, couplings, no self-contacts.
    let link_ids: Vec<usize> = joints
        .iter()
        .map(|sj| world.multibody_joints.rigid_body_link(sj.body).map(|l| l.id).unwrap_or(usize::MAX))
        .collect();
    let mb = world
        .multibody_joints
        .get_multibody_mut(multibody)
        .ok_or_else(|| SimError::Joint { joint: robot.links[robot.root].name.clone() })?;
    mb.set_self_contacts_enabled(false);
    mb.forward_kinematics(&world.bodies, true);
    let mut disp = vec![0.0; mb.ndofs()];
    for (sj, &id) in joints.iter().zip(&link_ids) {
        let link = mb.link(id).ok_or_else(|| SimError::Joint { joint: robot.joints[sj.joint].name.clone() })?;
        let start = sj.follows.map_or(pose.value(sj.joint), |leader| pose.value(leader));
        if let Some(slot) = disp.get_mut(link.assembly_id()) {
            *slot = start;
        }
    }
    mb.apply_displacements(&disp);
    for (sj, &id) in joints.iter().zip(&link_ids) {
        let Some(leader) = sj.follows else { continue };
        let Some(leader_id) = joints.iter().position(|x| x.joint == leader).map(|k| link_ids[k]) else { continue };
        mb.add_dof_coupling(MultibodyDofCoupling {
            link1: leader_id,
            dof1: 0,
            axis1: 3,
            link2: id,
            dof2: 0,
            axis2: 3,
            coeff: 1.0,
            offset: 0.0,
        });
    }
    mb.generalized_velocity_mut().fill(0.0);
    // rapier gives every angular DoF a default viscous damping of
    // 0.1 N m s/rad; on the free-floating root that would be a drag on the
    // whole body's rotation, so it goes. The joints keep theirs (gear
    // friction).
    let root_dofs = mb.root().joint().ndofs().min(mb.damping().len());
    mb.damping_mut().rows_mut(0, root_dofs).fill(0.0);
    mb.forward_kinematics(&world.bodies, true);
    mb.update_rigid_bodies(&mut world.bodies, true);
    Ok(Model { bodies, multibody, joints, colliders, mass_kg })
}

impl Model {
    /// Multibody link ids of the simulated joints, in `self.joints` order.
    pub(crate) fn link_ids(&self, world: &PhysicsWorld) -> Vec<usize> {
        self.joints
            .iter()
            .map(|sj| world.multibody_joints.rigid_body_link(sj.body).map(|l| l.id).unwrap_or(usize::MAX))
            .collect()
    }

    /// Current angle and speed of every simulated joint, rad and rad/s.
    pub(crate) fn joint_states(&self, world: &PhysicsWorld, link_ids: &[usize], out: &mut Vec<(f64, f64)>) {
        out.clear();
        let Some(mb) = world.multibody_joints.get_multibody(self.multibody) else {
            out.resize(self.joints.len(), (f64::NAN, f64::NAN));
            return;
        };
        for &id in link_ids {
            match mb.link(id) {
                Some(link) => {
                    let q = link.joint().coords()[3];
                    let v = mb.joint_velocity(link).get(0).copied().unwrap_or(0.0);
                    out.push((q, v));
                }
                None => out.push((f64::NAN, f64::NAN)),
            }
        }
    }

    /// Sets the motor reference of simulated joint `k`.
    pub(crate) fn set_motor(&self, world: &mut PhysicsWorld, link_id: usize, k: usize, target: f64, velocity: f64) {
        let Some(spec) = self.joints[k].motor else { return };
        if let Some(mb) = world.multibody_joints.get_multibody_mut(self.multibody) {
            if let Some(link) = mb.link_mut(link_id) {
                link.joint.data.set_motor(JointAxis::AngX, target, velocity, spec.kp, spec.kd);
            }
        }
    }

    /// Sets the torque cap of simulated joint `k`'s motor, N m (NAOqi's
    /// stiffness scales it).
    pub(crate) fn set_motor_cap(&mut self, world: &mut PhysicsWorld, link_id: usize, k: usize, cap_n_m: f64) {
        let Some(spec) = self.joints[k].motor.as_mut() else { return };
        spec.cap_n_m = cap_n_m;
        if let Some(mb) = world.multibody_joints.get_multibody_mut(self.multibody) {
            if let Some(link) = mb.link_mut(link_id) {
                link.joint.data.set_motor_max_force(JointAxis::AngX, cap_n_m);
            }
        }
    }

    /// The world pose of every robot link (identity for links left out).
    pub(crate) fn link_poses(&self, world: &PhysicsWorld, out: &mut Vec<Isometry3<f64>>) {
        out.clear();
        for b in &self.bodies {
            out.push(b.and_then(|h| world.bodies.get(h)).map_or(Isometry3::identity(), |rb| na_iso(rb.position())));
        }
    }
}
