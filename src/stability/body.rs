//! What the check needs of each sample's body: its motors and their
//! limits, and the points of its kinematics (CoM, HAT CoM, hips, head,
//! soles) in the ground frame.

use nalgebra::{Point3, Vector3};

use crate::robot::Robot;
use crate::robot::dynamics::Snapshot;
use crate::robot::kinematics::{Frame, leg_links};

/// The motors: which joints' torques they give, and their limits.
pub(super) struct Motors {
    pub(super) list: Vec<Motor>,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Motor {
    pub(super) joint: usize,
    /// A second joint the same motor drives (its torque adds up).
    pub(super) coupled: Option<usize>,
    pub(super) limit_n_m: f64,
}

impl Motors {
    /// Every joint that carries mass has a motor, except RHipYawPitch: on
    /// NAO both HipYawPitch joints are one motor (nao-model.md §4.2), which
    /// gives the sum of the two joints' torques (they turn together).
    pub(super) fn of(robot: &Robot, stiffness: f64) -> Motors {
        let mut mass = vec![0.0; robot.links.len()];
        for (i, l) in robot.links.iter().enumerate() {
            mass[i] = l.mass_kg;
        }
        let mut beyond = vec![0.0; robot.joints.len()];
        for &j in robot.fk_order.iter().rev() {
            let joint = &robot.joints[j];
            beyond[j] = mass[joint.child];
            mass[joint.parent] += mass[joint.child];
        }
        let (l_hyp, r_hyp) = (robot.chain.l_hip_yaw_pitch, robot.chain.r_hip_yaw_pitch);
        let list = (0..robot.joints.len())
            .filter(|&j| beyond[j] > 0.0 && j != r_hyp)
            .map(|j| Motor {
                joint: j,
                coupled: (j == l_hyp).then_some(r_hyp),
                limit_n_m: robot.joints[j].effort_n_m * stiffness,
            })
            .collect();
        Motors { list }
    }

    pub(super) fn len(&self) -> usize {
        self.list.len()
    }

    /// Appends each motor's torque, given every joint's.
    pub(super) fn push(&self, joint_torques: &[f64], out: &mut Vec<f64>) {
        out.extend(self.list.iter().map(|m| joint_torques[m.joint] + m.coupled.map_or(0.0, |c| joint_torques[c])));
    }

    /// Each motor's |torque| / limit for a row [`Motors::push`] wrote.
    pub(super) fn ratios<'a>(&'a self, row: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        self.list.iter().zip(row).map(|(m, t)| if m.limit_n_m > 0.0 { t.abs() / m.limit_n_m } else { f64::INFINITY })
    }
}

/// Per link what [`Kin::of`] sums: masses and which links are legs.
pub(super) struct MassSums {
    pub(super) leg: Vec<bool>,
    pub(super) mass_kg: f64,
    pub(super) hat_mass_kg: f64,
}

impl MassSums {
    pub(super) fn of(robot: &Robot) -> MassSums {
        let leg = leg_links(robot);
        let mass_kg = robot.links.iter().map(|l| l.mass_kg).sum();
        let hat_mass_kg = robot.links.iter().zip(&leg).filter(|(_, l)| !**l).map(|(k, _)| k.mass_kg).sum();
        MassSums { leg, mass_kg, hat_mass_kg }
    }
}

/// What the check needs of one sample's kinematics, ground frame.
#[derive(Debug, Clone, Copy)]
pub(super) struct Kin {
    pub(super) com: Point3<f64>,
    pub(super) hat: Point3<f64>,
    pub(super) hip: Point3<f64>,
    pub(super) head: Point3<f64>,
    pub(super) left_sole: Frame,
    pub(super) right_sole: Frame,
}

/// Where the head top is: a fixed frame, or a link's origin.
#[derive(Debug, Clone, Copy)]
pub(super) enum HeadPoint {
    Frame(usize),
    Link(usize),
}

impl HeadPoint {
    pub(super) fn of(robot: &Robot) -> HeadPoint {
        match robot.frames.iter().position(|f| f.name == "head_top") {
            Some(i) => HeadPoint::Frame(i),
            None => HeadPoint::Link(robot.link_index("Head").unwrap_or(robot.root)),
        }
    }
}

impl Kin {
    pub(super) fn of(robot: &Robot, s: &Snapshot, head: HeadPoint, masses: &MassSums) -> Kin {
        let sole = |i: usize| {
            let f = &robot.frames[i];
            let link = s.frames()[f.link];
            Frame { r: link.r, p: link.point(&f.origin_m) }
        };
        let head = match head {
            HeadPoint::Frame(i) => {
                let f = &robot.frames[i];
                s.frames()[f.link].point(&f.origin_m)
            }
            HeadPoint::Link(i) => s.frames()[i].p,
        };
        let (mut all, mut hat) = (Vector3::zeros(), Vector3::zeros());
        for (i, link) in robot.links.iter().enumerate().filter(|(_, l)| l.mass_kg > 0.0) {
            let m = link.mass_kg * s.com_m[i];
            all += m;
            if !masses.leg[i] {
                hat += m;
            }
        }
        let com = if masses.mass_kg > 0.0 { all / masses.mass_kg } else { s.frames()[robot.root].p };
        let hat = if masses.hat_mass_kg > 0.0 { hat / masses.hat_mass_kg } else { com };
        let c = &robot.chain;
        let hip = 0.5 * (s.frames()[robot.joints[c.l_hip].child].p + s.frames()[robot.joints[c.r_hip].child].p);
        Kin {
            com: Point3::from(com),
            hat: Point3::from(hat),
            hip: Point3::from(hip),
            head: Point3::from(head),
            left_sole: sole(robot.left_sole),
            right_sole: sole(robot.right_sole),
        }
    }
}
