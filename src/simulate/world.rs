//! The floor, the chair, and what touches them.
//!
//! The floor is a fixed box whose top face is the plane z = 0. The chair is
//! fixed too: the boxes of [`Chair::parts`], its seat surface at the chair
//! height, its front edge in front of the robot's hips. Robot shapes collide with these and with
//! nothing else; after every physics step the contact impulses are sorted by
//! what they act on: the soles on the floor (which give the centre of
//! pressure), the seat parts on the chair, and any other body part on the
//! chair or the floor.

use super::model::{ENVIRONMENT, Model, ROBOT, Role, na_point, rpose};
use crate::chair::Chair;
use nalgebra::{Isometry3, Point3};
use rapier3d_f64::prelude::{
    ColliderBuilder, InteractionGroups, InteractionTestMode, PhysicsWorld, RigidBodyBuilder, SharedShape,
};

/// What an environment collider is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Thing {
    Floor,
    Chair,
}

/// Half thickness of the floor box, m.
const FLOOR_HALF_M: f64 = 0.05;
/// Half size of the floor box in x and y, m.
const FLOOR_EXTENT_M: f64 = 3.0;

/// The floor and chair shapes with their world poses.
pub(crate) fn environment_shapes(chair: Option<(&Chair, f64)>) -> Vec<(Thing, SharedShape, Isometry3<f64>)> {
    let mut out = vec![(
        Thing::Floor,
        SharedShape::cuboid(FLOOR_EXTENT_M, FLOOR_EXTENT_M, FLOOR_HALF_M),
        Isometry3::translation(0.0, 0.0, -FLOOR_HALF_M),
    )];
    if let Some((chair, front_x)) = chair {
        for part in chair.parts(front_x) {
            let (half, center) = (part.half_m, part.center_m);
            out.push((
                Thing::Chair,
                SharedShape::cuboid(half[0], half[1], half[2]),
                Isometry3::translation(center[0], center[1], center[2]),
            ));
        }
    }
    out
}

/// Collider user data: robot shapes carry `1 + index` into the model's
/// collider list, environment shapes this bit plus their [`Thing`].
const ENVIRONMENT_TAG: u128 = 1 << 64;

/// Adds the floor and the chair to `world`.
pub(crate) fn build(world: &mut PhysicsWorld, chair: Option<(&Chair, f64)>, floor_friction: f64) {
    let ground = world.bodies.insert(RigidBodyBuilder::fixed().build());
    let chair_friction = chair.map_or(0.0, |(c, _)| c.friction);
    for (thing, shape, pose) in environment_shapes(chair) {
        let (friction, tag) = match thing {
            Thing::Floor => (floor_friction, 0),
            Thing::Chair => (chair_friction, 1),
        };
        let collider = ColliderBuilder::new(shape)
            .position(rpose(&pose))
            .friction(friction)
            .friction_combine_rule(rapier3d_f64::prelude::CoefficientCombineRule::Min)
            .restitution(0.0)
            .restitution_combine_rule(rapier3d_f64::prelude::CoefficientCombineRule::Min)
            .collision_groups(InteractionGroups::new(ENVIRONMENT, ROBOT, InteractionTestMode::And))
            .user_data(ENVIRONMENT_TAG | tag)
            .build();
        world.colliders.insert_with_parent(collider, ground, &mut world.bodies);
    }
}

/// Tags every robot collider with its index in `model.colliders`.
pub(crate) fn tag_robot(world: &mut PhysicsWorld, model: &Model) {
    for (i, (handle, _)) in model.colliders.iter().enumerate() {
        if let Some(c) = world.colliders.get_mut(*handle) {
            c.user_data = 1 + i as u128;
        }
    }
}

enum Tag {
    Robot(usize),
    Env(Thing),
    None,
}

fn tag(data: u128) -> Tag {
    if data & ENVIRONMENT_TAG != 0 {
        Tag::Env(if data & 1 == 0 { Thing::Floor } else { Thing::Chair })
    } else if data > 0 {
        Tag::Robot((data - 1) as usize)
    } else {
        Tag::None
    }
}

/// Contact impulses summed over some physics steps, N s.
#[derive(Debug, Clone, Default)]
pub(crate) struct Contacts {
    /// Vertical impulse of the floor on each sole.
    pub sole: [f64; 2],
    /// Sole impulses times the world (x, y) of their points, for the CoP.
    pub sole_moment: [f64; 2],
    /// The same for each sole alone (left, right), for its pressure sensors.
    pub sole_moment_side: [[f64; 2]; 2],
    /// Impulse of the chair on each robot collider (normal component).
    pub chair: Vec<f64>,
    /// Impulse of the floor on each robot collider other than the soles.
    pub floor: Vec<f64>,
}

impl Contacts {
    pub fn new(colliders: usize) -> Contacts {
        Contacts { chair: vec![0.0; colliders], floor: vec![0.0; colliders], ..Contacts::default() }
    }

    pub fn clear(&mut self) {
        self.sole = [0.0; 2];
        self.sole_moment = [0.0; 2];
        self.sole_moment_side = [[0.0; 2]; 2];
        self.chair.iter_mut().for_each(|v| *v = 0.0);
        self.floor.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Adds the impulses of the last physics step.
    pub fn accumulate(&mut self, world: &PhysicsWorld, model: &Model) {
        for pair in world.narrow_phase.contact_pairs() {
            let (Some(c1), Some(c2)) = (world.colliders.get(pair.collider1), world.colliders.get(pair.collider2))
            else {
                continue;
            };
            let (robot, thing, robot_first) = match (tag(c1.user_data), tag(c2.user_data)) {
                (Tag::Robot(i), Tag::Env(t)) => (i, t, true),
                (Tag::Env(t), Tag::Robot(i)) => (i, t, false),
                _ => continue,
            };
            let Some((_, spec)) = model.colliders.get(robot) else { continue };
            for manifold in pair.solver_manifolds() {
                let nz = manifold.data.normal.z.abs();
                for point in &manifold.points {
                    let impulse = point.data.impulse;
                    if impulse.is_nan() || impulse <= 0.0 {
                        continue;
                    }
                    let p = if robot_first {
                        na_point(c1.position().transform_point(point.local_p1))
                    } else {
                        na_point(c2.position().transform_point(point.local_p2))
                    };
                    self.add(thing, spec.role, robot, impulse, nz, p);
                }
            }
        }
    }

    fn add(&mut self, thing: Thing, role: Role, collider: usize, impulse: f64, nz: f64, p: Point3<f64>) {
        match (thing, role) {
            (Thing::Floor, Role::Sole(side)) => {
                let vertical = impulse * nz;
                self.sole[side] += vertical;
                self.sole_moment[0] += vertical * p.x;
                self.sole_moment[1] += vertical * p.y;
                self.sole_moment_side[side][0] += vertical * p.x;
                self.sole_moment_side[side][1] += vertical * p.y;
            }
            (Thing::Floor, _) => self.floor[collider] += impulse,
            (Thing::Chair, _) => self.chair[collider] += impulse,
        }
    }
}
