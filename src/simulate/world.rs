//! The floor, the chair, and what touches them.
//!
//! The floor is a fixed box whose top face is the plane z = 0. The chair is
//! fixed too, its seat surface at the chair height, its front edge in front of
//! the robot's hips (see [`Chair`]). Robot shapes collide with these and with
//! nothing else; after every physics step the contact impulses are sorted by
//! what they act on: the soles on the floor (which give the centre of
//! pressure), the seat parts on the chair, and any other body part on the
//! chair or the floor.

use nalgebra::{Isometry3, Point3};
use rapier3d_f64::prelude::{
    ColliderBuilder, InteractionGroups, InteractionTestMode, PhysicsWorld, RigidBodyBuilder, SharedShape,
};
use serde::Serialize;

use super::model::{ENVIRONMENT, Model, ROBOT, Role, na_point, rpose};
use crate::robot::Robot;

/// How the chair is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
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

/// A rigid chair, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Chair {
    pub style: ChairStyle,
    /// Seat surface above the floor.
    pub height_m: f64,
    /// Seat depth, front edge to back edge.
    pub depth_m: f64,
    /// Seat width (across the robot).
    pub width_m: f64,
    /// How far the hip pitch axes sit behind the seat's front edge.
    pub hip_behind_edge_m: f64,
    /// Thickness of a stool's seat board.
    pub seat_thickness_m: f64,
    /// Side of a stool's square legs.
    pub leg_side_m: f64,
}

/// Space the box chair's front face keeps in front of the heels, m.
pub const HEEL_CLEARANCE_M: f64 = 0.005;

impl Chair {
    /// A chair of `style` whose seat is `height_m` above the floor, with
    /// stsc's default geometry: a 20 x 30 cm seat, the hips 3 cm behind the
    /// front edge, a 2 cm seat board on 2 cm legs for a stool.
    pub fn new(style: ChairStyle, height_m: f64) -> Chair {
        Chair {
            style,
            height_m,
            depth_m: 0.20,
            width_m: 0.30,
            hip_behind_edge_m: 0.03,
            seat_thickness_m: 0.02,
            leg_side_m: 0.02,
        }
    }

    /// The smallest horizontal distance from the hips forward to the ankles
    /// that keeps the feet out of the chair, m
    /// ([`crate::CompileRequest::min_ankle_ahead_of_hip_m`]): for a box, the
    /// front edge, plus the sole behind the ankle, plus
    /// [`HEEL_CLEARANCE_M`]; 0 for a stool, whose seat leaves room for the
    /// feet.
    pub fn min_ankle_ahead_of_hip_m(&self, robot: &Robot) -> f64 {
        match self.style {
            ChairStyle::Box => self.hip_behind_edge_m + robot.sole.back_m + HEEL_CLEARANCE_M,
            ChairStyle::Stool => 0.0,
        }
    }

    /// The chair's solid parts, each a box given by its half extents and its
    /// centre in the world, with the front edge at `front_x` and the seat
    /// centred on y = 0.
    pub(crate) fn boxes(&self, front_x: f64) -> Vec<([f64; 3], [f64; 3])> {
        let (h, d, w) = (self.height_m, self.depth_m, self.width_m);
        let cx = front_x - 0.5 * d;
        match self.style {
            ChairStyle::Box => vec![([0.5 * d, 0.5 * w, 0.5 * h], [cx, 0.0, 0.5 * h])],
            ChairStyle::Stool => {
                let t = self.seat_thickness_m.min(h);
                let mut parts = vec![([0.5 * d, 0.5 * w, 0.5 * t], [cx, 0.0, h - 0.5 * t])];
                let leg_h = h - t;
                if leg_h > 0.0 {
                    let s = 0.5 * self.leg_side_m;
                    for (x, y) in [(front_x - s, 0.5 * w - s), (front_x - s, s - 0.5 * w)] {
                        for dx in [0.0, -(d - 2.0 * s)] {
                            parts.push(([s, s, 0.5 * leg_h], [x + dx, y, 0.5 * leg_h]));
                        }
                    }
                }
                parts
            }
        }
    }
}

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
        for (half, center) in chair.boxes(front_x) {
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
pub(crate) fn build(world: &mut PhysicsWorld, chair: Option<(&Chair, f64)>, floor_friction: f64, chair_friction: f64) {
    let ground = world.bodies.insert(RigidBodyBuilder::fixed().build());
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
            }
            (Thing::Floor, _) => self.floor[collider] += impulse,
            (Thing::Chair, _) => self.chair[collider] += impulse,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stool_is_a_seat_board_on_four_corner_legs() {
        let chair = Chair::new(ChairStyle::Stool, 0.11);
        let parts = chair.boxes(0.05);
        assert_eq!(parts.len(), 5);
        let (seat_half, seat_center) = parts[0];
        // The seat's top face is the chair height, its front edge at x = 0.05.
        assert!((seat_center[2] + seat_half[2] - 0.11).abs() < 1e-12);
        assert!((seat_center[0] + seat_half[0] - 0.05).abs() < 1e-12);
        assert!((2.0 * seat_half[0] - chair.depth_m).abs() < 1e-12);
        for (half, center) in &parts[1..] {
            // Legs stand on the floor, reach the board, and sit in its corners.
            assert!((center[2] - half[2]).abs() < 1e-12);
            assert!((center[2] + half[2] - (0.11 - chair.seat_thickness_m)).abs() < 1e-12);
            assert!((center[1].abs() + half[1] - 0.5 * chair.width_m).abs() < 1e-12);
            let front = (center[0] + half[0] - 0.05).abs() < 1e-12;
            let back = (center[0] - half[0] - (0.05 - chair.depth_m)).abs() < 1e-12;
            assert!(front || back, "leg at {center:?}");
        }
        // Room for the feet under the seat: the legs are wider apart than the
        // soles' outer edges (10 cm from the midline).
        assert!(parts[1..].iter().all(|(half, c)| c[1].abs() - half[1] > 0.10));
    }

    #[test]
    fn a_box_is_solid_to_the_floor() {
        let parts = Chair::new(ChairStyle::Box, 0.09).boxes(0.0);
        assert_eq!(parts.len(), 1);
        let (half, center) = parts[0];
        assert!((center[2] - half[2]).abs() < 1e-12 && (center[2] + half[2] - 0.09).abs() < 1e-12);
    }
}
