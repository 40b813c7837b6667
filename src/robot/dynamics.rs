//! Rigid-body dynamics of the whole-body model: what every link needs to
//! move as a motion says, the exact multibody ZMP, and joint torques by
//! inverse dynamics.
//!
//! Everything is computed from forward kinematics ([`Snapshot`]s: every
//! link's frame and centre of mass in the ground frame) at three instants
//! `t - h`, `t`, `t + h` (`h` at most [`MAX_DIFFERENCE_STEP_S`]):
//!
//! * each link's CoM acceleration by the central second difference of its
//!   position relative to an *inertial origin* (the feet's, or the hips'
//!   while they rest on a seat: [`Dynamics::compute`]);
//! * its angular velocity and acceleration from the relative rotations
//!   `R(t-h)ᵀ R(t)` and `R(t)ᵀ R(t+h)` (body frame), and the rate of change
//!   of its spin angular momentum by Euler's equations,
//!   `dH/dt = R (I α + ω × I ω)` with the link's inertia tensor `I` about its
//!   CoM;
//! * the wrench it needs from the rest of the world (gravity included):
//!   `f = m (a + g ẑ)`, moment about the ground origin `c × f + dH/dt`.
//!
//! The whole body's needed wrench is the sum; its zero-moment point on the
//! floor is the exact multibody ZMP,
//!
//! ```text
//! x = (Σ m (z'' + g) x - Σ m x'' z - Σ dH_y/dt) / Σ m (z'' + g)
//! y = (Σ m (z'' + g) y - Σ m y'' z + Σ dH_x/dt) / Σ m (z'' + g)
//! ```
//!
//! and a joint's torque is the axis component of the moment the links beyond
//! it need, minus what the contacts on those links supply
//! ([`Dynamics::joint_torques`], a sum over subtrees equivalent to the
//! recursive Newton-Euler backward pass).

use nalgebra::{Matrix3, Vector3};

use super::Robot;
use super::kinematics::{Frame, JointAxis, Kinematics};
use crate::pose::Pose;

/// Standard gravity, m/s^2.
pub const GRAVITY_M_S2: f64 = 9.80665;

/// The largest time step the dynamics are differenced over, s.
pub const MAX_DIFFERENCE_STEP_S: f64 = 0.005;

/// Every link's frame and centre of mass in the ground frame, for one pose.
#[derive(Debug, Clone)]
pub struct Snapshot {
    frames: Vec<Frame>,
    /// Per link: its centre of mass in the ground frame, m (the frame's
    /// origin for a massless link).
    pub com_m: Vec<Vector3<f64>>,
}

impl Snapshot {
    /// Buffers for `robot`'s links.
    pub fn new(robot: &Robot) -> Snapshot {
        let n = robot.links.len();
        Snapshot { frames: vec![Frame::IDENTITY; n], com_m: vec![Vector3::zeros(); n] }
    }

    /// Computes `pose` with `kin`'s buffers (which it leaves to be updated
    /// before any other use).
    pub fn compute(&mut self, robot: &Robot, pose: &Pose, kin: &mut Kinematics) {
        kin.update_in_ground(robot, pose);
        kin.swap_frames(&mut self.frames);
        for ((com, link), frame) in self.com_m.iter_mut().zip(&robot.links).zip(&self.frames) {
            *com = if link.mass_kg > 0.0 { frame.point(&link.com_m) } else { frame.p };
        }
    }

    /// Forward kinematics of `pose`.
    pub fn of(robot: &Robot, pose: &Pose) -> Snapshot {
        let mut snapshot = Snapshot::new(robot);
        snapshot.compute(robot, pose, &mut Kinematics::new(robot));
        snapshot
    }

    /// Per link (the robot's order): its frame in the ground frame.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
}

/// A force and a moment about the ground frame's origin, N and N m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    pub force_n: Vector3<f64>,
    pub moment_n_m: Vector3<f64>,
}

impl Wrench {
    pub const ZERO: Wrench = Wrench { force_n: Vector3::new(0.0, 0.0, 0.0), moment_n_m: Vector3::new(0.0, 0.0, 0.0) };

    /// `force_n` acting at `point_m`, plus a free moment.
    pub fn at(point_m: &Vector3<f64>, force_n: &Vector3<f64>, free_moment_n_m: &Vector3<f64>) -> Wrench {
        Wrench { force_n: *force_n, moment_n_m: point_m.cross(force_n) + free_moment_n_m }
    }

    /// The point of the horizontal plane at `height_m` about which the
    /// moment has no horizontal component: where the force's line of action
    /// crosses the plane (on the floor, `height_m = 0`, the ZMP of a needed
    /// wrench, or the CoP of a contact wrench). `None` unless the force
    /// pushes up.
    pub fn zero_moment_point(&self, height_m: f64) -> Option<[f64; 2]> {
        let (f, n) = (&self.force_n, &self.moment_n_m);
        // (NaN too.)
        if f.z.is_nan() || f.z <= 1e-9 {
            return None;
        }
        // (p - origin) × f has horizontal part n's: p_y f_z - h f_y = n_x,
        // h f_x - p_x f_z = n_y.
        Some([(height_m * f.x - n.y) / f.z, (n.x + height_m * f.y) / f.z])
    }
}

impl std::ops::Add for Wrench {
    type Output = Wrench;
    fn add(self, o: Wrench) -> Wrench {
        Wrench { force_n: self.force_n + o.force_n, moment_n_m: self.moment_n_m + o.moment_n_m }
    }
}

impl std::ops::AddAssign for Wrench {
    fn add_assign(&mut self, o: Wrench) {
        self.force_n += o.force_n;
        self.moment_n_m += o.moment_n_m;
    }
}

impl std::ops::Sub for Wrench {
    type Output = Wrench;
    fn sub(self, o: Wrench) -> Wrench {
        Wrench { force_n: self.force_n - o.force_n, moment_n_m: self.moment_n_m - o.moment_n_m }
    }
}

/// A link with mass: what the dynamics need of it.
#[derive(Debug, Clone, Copy)]
struct MassiveLink {
    link: usize,
    mass_kg: f64,
    /// Inertia tensor about the CoM in the link frame, kg m^2 (zero when the
    /// description gives none: a point mass).
    inertia: Matrix3<f64>,
}

/// The inverse dynamics of one instant, with reusable buffers.
#[derive(Debug, Clone)]
pub struct Dynamics {
    links: Vec<MassiveLink>,
    /// Per robot link: the wrench it needs from the rest of the world to
    /// move as it does (gravity included; zero for a massless link).
    pub needed: Vec<Wrench>,
    /// The whole body's needed wrench.
    pub total: Wrench,
    /// Sum of the links' spin terms `dH/dt`, N m (for reports: the part of
    /// the ZMP a point-mass model leaves out besides the limbs' own
    /// accelerations).
    pub spin_rate_n_m: Vector3<f64>,
    /// Per robot link: the wrench of its subtree, a buffer of
    /// [`Dynamics::joint_torques`].
    subtree: Vec<Wrench>,
}

/// The body-frame angular velocity times `h` that turns `a` into `b` over
/// one step: `vee` of the skew part of `aᵀ b` (sin of the angle about the
/// axis; 1.5e-4 short of the angle at 0.03 rad, NAO's fastest joint over
/// 5 ms).
#[inline]
fn turn(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Vector3<f64> {
    let dot = |i: usize, j: usize| a.column(i).dot(&b.column(j));
    0.5 * Vector3::new(dot(2, 1) - dot(1, 2), dot(0, 2) - dot(2, 0), dot(1, 0) - dot(0, 1))
}

impl Dynamics {
    /// Buffers for `robot`.
    pub fn new(robot: &Robot) -> Dynamics {
        let links = robot
            .links
            .iter()
            .enumerate()
            .filter(|(_, l)| l.mass_kg > 0.0)
            .map(|(link, l)| MassiveLink {
                link,
                mass_kg: l.mass_kg,
                inertia: l
                    .inertia_kg_m2
                    .map_or(Matrix3::zeros(), |i| Matrix3::new(i.xx, i.xy, i.xz, i.xy, i.yy, i.yz, i.xz, i.yz, i.zz)),
            })
            .collect();
        let n = robot.links.len();
        Dynamics {
            links,
            needed: vec![Wrench::ZERO; n],
            total: Wrench::ZERO,
            spin_rate_n_m: Vector3::zeros(),
            subtree: vec![Wrench::ZERO; n],
        }
    }

    /// The needed wrenches at the middle of three snapshots `h` seconds
    /// apart. `origins` are where a point fixed in the world (the inertial
    /// origin: the ground frame's, or the hips' while they rest on a seat and
    /// the feet slide) is in each snapshot's ground frame; accelerations are
    /// taken relative to it, positions and moments are the middle
    /// snapshot's.
    pub fn compute(&mut self, snapshots: [&Snapshot; 3], origins: [Vector3<f64>; 3], h: f64) {
        let [before, at, after] = snapshots;
        let (inv_h, inv_h2) = (1.0 / h, 1.0 / (h * h));
        let shift = origins[0] - 2.0 * origins[1] + origins[2];
        let gravity = Vector3::new(0.0, 0.0, GRAVITY_M_S2);
        let mut total = Wrench::ZERO;
        let mut spin = Vector3::zeros();
        for l in &self.links {
            let i = l.link;
            let c = at.com_m[i];
            let accel = (before.com_m[i] - 2.0 * c + after.com_m[i] - shift) * inv_h2;
            let force = l.mass_kg * (accel + gravity);
            // Body-frame angular velocity at t -/+ h/2, then Euler's equations.
            let (r1, r2) = (&at.frames()[i].r, &after.frames()[i].r);
            let w_before = turn(&before.frames()[i].r, r1) * inv_h;
            let w_after = turn(r1, r2) * inv_h;
            let omega = 0.5 * (w_before + w_after);
            let alpha = (w_after - w_before) * inv_h;
            let dh = r1 * (l.inertia * alpha + omega.cross(&(l.inertia * omega)));
            let w = Wrench { force_n: force, moment_n_m: c.cross(&force) + dh };
            self.needed[i] = w;
            total += w;
            spin += dh;
        }
        self.total = total;
        self.spin_rate_n_m = spin;
    }

    /// The exact multibody ZMP on the floor, (x, y) m in the ground frame;
    /// `None` if the body needs no upward force (it would be in free fall).
    pub fn zmp_m(&self) -> Option<[f64; 2]> {
        self.total.zero_moment_point(0.0)
    }

    /// The torque every joint's motor must give (N m, `torques[j]` for joint
    /// `j`, positive about the joint's axis), given the contact wrenches on
    /// the links (`(link, wrench)`, moments about the ground origin) and the
    /// snapshot the needed wrenches were computed at. Returns what is left
    /// at the root: the wrench the contacts fail to balance (zero when they
    /// supply exactly the whole body's needed wrench).
    pub fn joint_torques(
        &mut self,
        robot: &Robot,
        at: &Snapshot,
        contacts: &[(usize, Wrench)],
        torques: &mut [f64],
    ) -> Wrench {
        self.subtree.copy_from_slice(&self.needed);
        for (link, w) in contacts {
            self.subtree[*link] = self.subtree[*link] - *w;
        }
        for &j in robot.fk_order.iter().rev() {
            let joint = &robot.joints[j];
            let sub = self.subtree[joint.child];
            let frame = &at.frames()[joint.child];
            let axis = match robot.axes[j] {
                JointAxis::X => frame.r.column(0).into_owned(),
                JointAxis::Y => frame.r.column(1).into_owned(),
                JointAxis::Z => frame.r.column(2).into_owned(),
                JointAxis::Other(a) => frame.r * a.into_inner(),
            };
            let moment = sub.moment_n_m - frame.p.cross(&sub.force_n);
            torques[j] = axis.dot(&moment);
            self.subtree[joint.parent] += sub;
        }
        self.subtree[robot.root]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::kinematics::Body;

    /// NAO V5 with every link's mass removed but `keep`'s.
    fn only(keep: &str) -> Robot {
        let mut robot = Robot::nao_v5();
        for link in &mut robot.links {
            if link.name != keep {
                link.mass_kg = 0.0;
                link.inertia_kg_m2 = None;
            }
        }
        robot
    }

    fn pose_with(robot: &Robot, joint: &str, value: f64) -> Pose {
        let mut pose = Pose::zeros(robot);
        pose.set(robot.joint_index(joint).unwrap(), value);
        pose
    }

    fn dynamics_at(robot: &Robot, angle: impl Fn(f64) -> f64, joint: &str, t: f64, h: f64) -> Dynamics {
        let snaps = [t - h, t, t + h].map(|s| Snapshot::of(robot, &pose_with(robot, joint, angle(s))));
        let mut d = Dynamics::new(robot);
        d.compute([&snaps[0], &snaps[1], &snaps[2]], [Vector3::zeros(); 3], h);
        d
    }

    #[test]
    fn a_swinging_head_has_the_hand_derived_zmp() {
        // The head alone has mass; it swings about the HeadPitch axis (y,
        // through the neck) as θ(t) = A sin(Ω t), the legs straight and the
        // torso still above the feet. Its CoM c (head frame) is at
        // x = cx cos θ + cz sin θ, z = z_neck - cx sin θ + cz cos θ, and its
        // spin angular momentum about the CoM is I_w θ' ŷ with I_w = R I Rᵀ:
        // H_y = I_yy θ', H_x = (I_xy cos θ + I_yz sin θ) θ'.
        let robot = only("Head");
        let head = robot.link_index("Head").unwrap();
        let (m, c) = (robot.links[head].mass_kg, robot.links[head].com_m);
        let inertia = robot.links[head].inertia_kg_m2.unwrap();
        let neck = Body::new(&robot, &Pose::zeros(&robot)).links[head].translation.vector;
        let (amp, rate) = (0.4, 9.0);
        let theta = |t: f64| amp * (rate * t).sin();
        let (g, h) = (GRAVITY_M_S2, 0.005);
        for t in [0.05, 0.13, 0.2, 0.31] {
            let (th, dth, ddth) = (theta(t), amp * rate * (rate * t).cos(), -rate * rate * theta(t));
            let (s, co) = th.sin_cos();
            let x = neck.x + c.x * co + c.z * s;
            let z = neck.z - c.x * s + c.z * co;
            // Derivatives of x and z along θ(t).
            let (dx_dth, dz_dth) = (-c.x * s + c.z * co, -c.x * co - c.z * s);
            let ddx = dx_dth * ddth - (x - neck.x) * dth * dth;
            let ddz = dz_dth * ddth - (z - neck.z) * dth * dth;
            let dhy = inertia.yy * ddth;
            let dhx = (inertia.xy * co + inertia.yz * s) * ddth + (-inertia.xy * s + inertia.yz * co) * dth * dth;
            let y = neck.y + c.y;
            let want_x = (m * (ddz + g) * x - m * ddx * z - dhy) / (m * (ddz + g));
            let want_y = (m * (ddz + g) * y - 0.0 + dhx) / (m * (ddz + g));
            let d = dynamics_at(&robot, theta, "HeadPitch", t, h);
            let [zx, zy] = d.zmp_m().unwrap();
            // The differences' truncation error is below 20 µm here; the
            // spin term alone is worth 1.6-4.1 mm.
            assert!((zx - want_x).abs() < 2e-5, "x at {t}: {zx} vs {want_x}");
            assert!((zy - want_y).abs() < 2e-6, "y at {t}: {zy} vs {want_y}");
            assert!((d.spin_rate_n_m.y - dhy).abs() < 1e-3 * dhy.abs().max(1e-4), "dH_y at {t}");
            // Without the spin term the ZMP would be off by dH_y / f_z: the
            // term is really there.
            let point = (m * (ddz + g) * x - m * ddx * z) / (m * (ddz + g));
            assert!((point - want_x).abs() > 1e-4, "the spin term matters at {t}");
        }
    }

    #[test]
    fn at_rest_the_zmp_is_the_com_and_the_torques_hold_the_weight() {
        let robot = Robot::nao_v5();
        let mut pose = Pose::zeros(&robot);
        pose.apply(robot.posture("standinit").unwrap());
        let snap = Snapshot::of(&robot, &pose);
        let mut d = Dynamics::new(&robot);
        d.compute([&snap, &snap, &snap], [Vector3::zeros(); 3], 0.005);
        let com = Body::new(&robot, &pose).com_m;
        let [x, y] = d.zmp_m().unwrap();
        assert!((x - com.x).abs() < 1e-12 && (y - com.y).abs() < 1e-12);
        let weight = robot.total_mass_kg() * GRAVITY_M_S2;
        assert!((d.total.force_n.z - weight).abs() < 1e-9);
        // The floor holds it at the CoM, half under each foot: nothing is
        // left over at the root.
        let foot = |side: usize| robot.frames[side].link;
        let left = Wrench::at(&Vector3::new(x, y, 0.0), &Vector3::new(0.0, 0.0, 0.5 * weight), &Vector3::zeros());
        let contacts = [(foot(robot.left_sole), left), (foot(robot.right_sole), left)];
        let mut torques = vec![0.0; robot.joints.len()];
        let residual = d.joint_torques(&robot, &snap, &contacts, &mut torques);
        assert!(residual.force_n.norm() < 1e-9 && residual.moment_n_m.norm() < 1e-9, "{residual:?}");
        // An arm held out: the shoulder carries the arm's weight times its
        // lever, which a direct sum over the arm's links gives.
        let shoulder = robot.joint_index("LShoulderPitch").unwrap();
        let origin = snap.frames()[robot.joints[shoulder].child].p;
        let mut want = 0.0;
        for i in (0..robot.links.len()).filter(|&i| is_beyond(&robot, shoulder, i)) {
            let lever = snap.com_m[i] - origin;
            want += (lever.cross(&Vector3::new(0.0, 0.0, robot.links[i].mass_kg * GRAVITY_M_S2))).y;
        }
        assert!(want.abs() > 0.05, "the arm has weight: {want}");
        assert!((torques[shoulder] - want).abs() < 1e-9, "{} vs {want}", torques[shoulder]);
    }

    fn is_beyond(robot: &Robot, joint: usize, link: usize) -> bool {
        let mut l = link;
        loop {
            if l == robot.joints[joint].child {
                return true;
            }
            match robot.joints.iter().find(|j| j.child == l) {
                Some(j) => l = j.parent,
                None => return false,
            }
        }
    }

    #[test]
    fn an_inertial_origin_removes_the_frames_own_motion() {
        // The same still body seen from a ground frame that slides: with the
        // slide as the origin's motion, nothing accelerates.
        let robot = Robot::nao_v5();
        let snap = Snapshot::of(&robot, &Pose::zeros(&robot));
        let shifted = |dx: f64| {
            let mut s = snap.clone();
            for c in &mut s.com_m {
                c.x += dx;
            }
            s
        };
        let (a, b, c) = (shifted(0.0), shifted(0.001), shifted(0.004));
        let mut d = Dynamics::new(&robot);
        d.compute([&a, &b, &c], [0.0, 0.001, 0.004].map(|x| Vector3::new(x, 0.0, 0.0)), 0.005);
        let weight = robot.total_mass_kg() * GRAVITY_M_S2;
        assert!((d.total.force_n - Vector3::new(0.0, 0.0, weight)).norm() < 1e-9);
        d.compute([&a, &b, &c], [Vector3::zeros(); 3], 0.005);
        assert!(d.total.force_n.x > 1.0, "without it the slide is an acceleration");
    }
}
