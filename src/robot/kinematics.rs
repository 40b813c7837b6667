//! Forward kinematics and centres of mass with nalgebra.
//!
//! Frames: x forward, y left, z up; at zero joint angles every link frame
//! has the root's orientation (nao-model.md §0). Results meant for balance
//! are given in the *ground frame*: origin on the floor midway between the
//! two points below the ankles, axes of the left sole (x forward of the
//! ankle axis, z up from the sole). With the feet flat this is the frame of
//! Table 1 and of the support polygon (nao-model.md §6: "use the sole frame,
//! not the torso frame").

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

pub use super::JointAxis;
use super::Robot;
use crate::pose::{LegAngles, Pose};

/// A rigid transform held as a rotation matrix and a translation: NAO's
/// joints turn about the x, y or z axis of their parent, and composing
/// such rotations as matrices touches two columns only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Orientation (columns: the frame's x, y, z axes in the parent).
    pub r: Matrix3<f64>,
    /// Origin, metres.
    pub p: Vector3<f64>,
}

impl Frame {
    pub const IDENTITY: Frame =
        Frame { r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), p: Vector3::new(0.0, 0.0, 0.0) };

    /// A point of this frame, in the parent's.
    pub fn point(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.p + self.r * local
    }

    /// `self` followed by a translation `o` and a rotation about `axis`
    /// given by its sine and cosine, all in this frame.
    #[inline(always)]
    fn child(&self, o: &Vector3<f64>, axis: &JointAxis, sc: (f64, f64)) -> Frame {
        let p = if o.x == 0.0 && o.y == 0.0 && o.z == 0.0 { self.p } else { self.point(o) };
        Frame { r: turned(self.r, axis, sc), p }
    }

    /// The frame `f` such that `f.child(o, axis, (s, c)) == self`: a joint
    /// walked from its child to its parent.
    #[inline(always)]
    fn parent(&self, o: &Vector3<f64>, axis: &JointAxis, (s, c): (f64, f64)) -> Frame {
        let r = turned(self.r, axis, (-s, c));
        let p = if o.x == 0.0 && o.y == 0.0 && o.z == 0.0 { self.p } else { self.p - r * o };
        Frame { r, p }
    }

    /// Expresses `other` (given in the same parent as `self`) in `self`.
    pub fn relative(&self, other: &Frame) -> Frame {
        let rt = self.r.transpose();
        Frame { r: rt * other.r, p: rt * (other.p - self.p) }
    }

    /// The same transform as an [`Isometry3`].
    pub fn isometry(&self) -> Isometry3<f64> {
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.r));
        Isometry3::from_parts(Translation3::from(self.p), rotation)
    }
}

/// `r` turned about `axis` (one of its own) by the angle of sine `s` and
/// cosine `c`: NAO's joints turn about the x, y or z axis of their parent,
/// so two columns turn into each other.
#[inline(always)]
fn turned(mut r: Matrix3<f64>, axis: &JointAxis, (s, c): (f64, f64)) -> Matrix3<f64> {
    // Fields mRC are row R, column C.
    macro_rules! turn {
        ($a1:ident, $a2:ident, $a3:ident, $b1:ident, $b2:ident, $b3:ident) => {{
            let (a1, a2, a3, b1, b2, b3) = (r.$a1, r.$a2, r.$a3, r.$b1, r.$b2, r.$b3);
            r.$a1 = a1 * c + b1 * s;
            r.$a2 = a2 * c + b2 * s;
            r.$a3 = a3 * c + b3 * s;
            r.$b1 = b1 * c - a1 * s;
            r.$b2 = b2 * c - a2 * s;
            r.$b3 = b3 * c - a3 * s;
        }};
    }
    match axis {
        // About x: y' = c y + s z, z' = c z - s y.
        JointAxis::X => turn!(m12, m22, m32, m13, m23, m33),
        // About y: z' = c z + s x, x' = c x - s z.
        JointAxis::Y => turn!(m13, m23, m33, m11, m21, m31),
        // About z: x' = c x + s y, y' = c y - s x.
        JointAxis::Z => turn!(m11, m21, m31, m12, m22, m32),
        JointAxis::Other(a) => {
            // Rodrigues' formula from the sine and cosine: no trigonometry.
            let (x, y, z) = (a.x, a.y, a.z);
            let k = 1.0 - c;
            let rot = Matrix3::new(
                c + x * x * k,
                x * y * k - z * s,
                x * z * k + y * s,
                y * x * k + z * s,
                c + y * y * k,
                y * z * k - x * s,
                z * x * k - y * s,
                z * y * k + x * s,
                c + z * z * k,
            );
            r *= rot;
        }
    }
    r
}

/// Sine and cosine of `x`, within about one ulp of the exact values for
/// joint angles (|x| <= 8 rad; beyond, the standard library's), computed
/// the same way on every platform: reduction by multiples of pi/2 in two
/// parts (Cody-Waite), then Taylor polynomials to degree 17 and 18 on
/// [-pi/4, pi/4], where their error is below 1e-19. Faster than the maths
/// library, which matters at 26 joints every 10 ms sample.
pub fn sin_cos(x: f64) -> (f64, f64) {
    // NaN and large angles take the library route.
    if x.is_nan() || x.abs() > 8.0 {
        return x.sin_cos();
    }
    // pi/2 split so that k * PIO2_HI is exact for |k| <= 8.
    const PIO2_HI: f64 = 1.5707963267341256;
    const PIO2_LO: f64 = 6.077100506506192e-11;
    // Round to the nearest integer without a call: adding 1.5 * 2^52 leaves
    // no fraction bits (|x * 2/pi| < 6 here).
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let k = (x * std::f64::consts::FRAC_2_PI + ROUND) - ROUND;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    // sin r = r (1 - r^2/3! + r^4/5! - ...), cos r = 1 - r^2/2! + r^4/4! - ...
    let sin = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0
                    + r2 * (-1.0 / 5040.0
                        + r2 * (1.0 / 362_880.0
                            + r2 * (-1.0 / 39_916_800.0
                                + r2 * (1.0 / 6_227_020_800.0
                                    + r2 * (-1.0 / 1_307_674_368_000.0 + r2 * (1.0 / 355_687_428_096_000.0)))))))));
    let cos = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0
                                    + r2 * (1.0 / 20_922_789_888_000.0 + r2 * (-1.0 / 6_402_373_705_728_000.0)))))))));
    match (k as i64).rem_euclid(4) {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

/// Forward kinematics with reusable buffers: every link's frame in the root
/// frame, then what balance needs (CoM, HAT CoM, named points) in the
/// ground frame. [`Body`] is the convenient, allocating view of the same
/// computation.
#[derive(Debug, Clone)]
pub struct Kinematics {
    frames: Vec<Frame>,
    /// Per link with mass: (link, mass, CoM offset, is a leg link).
    masses: Vec<(usize, f64, Vector3<f64>, bool)>,
    /// Per joint: the angle last computed and its sine and cosine (a joint
    /// that holds costs no trigonometry), and how many angle-addition steps
    /// led there since the last full evaluation.
    trig: Vec<(f64, f64, f64, u32)>,
    /// Update sines and cosines by angle addition for small steps
    /// ([`Kinematics::for_sequence`]).
    incremental: bool,
    mass_kg: f64,
    hat_mass_kg: f64,
    ground: Frame,
    /// `frames` are in the ground frame ([`Kinematics::update_in_ground`]).
    in_ground: bool,
}

impl Kinematics {
    /// Buffers for `robot`'s links.
    pub fn new(robot: &Robot) -> Kinematics {
        let leg = leg_links(robot);
        let mass_kg = robot.links.iter().map(|l| l.mass_kg).sum();
        let hat_mass_kg = robot.links.iter().zip(&leg).filter(|(_, l)| !**l).map(|(k, _)| k.mass_kg).sum();
        let masses = robot
            .links
            .iter()
            .enumerate()
            .filter(|(_, l)| l.mass_kg > 0.0)
            .map(|(i, l)| (i, l.mass_kg, l.com_m, leg[i]))
            .collect();
        Kinematics {
            frames: vec![Frame::IDENTITY; robot.links.len()],
            masses,
            trig: vec![(0.0, 0.0, 1.0, 0); robot.joints.len()],
            incremental: false,
            mass_kg,
            hat_mass_kg,
            ground: Frame::IDENTITY,
            in_ground: false,
        }
    }

    /// Computes `pose`.
    pub fn update(&mut self, robot: &Robot, pose: &Pose) {
        self.chain(robot, pose, &robot.fk_order);
        self.ground = self.ground_of(robot);
        self.in_ground = false;
    }

    /// Computes `pose` with every link's frame held in the ground frame
    /// itself ([`Kinematics::frames`]): from the left sole's link (whose
    /// axes are the ground frame's) up its leg to the root, then down every
    /// other joint, and finally moved so that the origin lies midway
    /// between the soles. Cheaper than [`Kinematics::update`] followed by
    /// [`Kinematics::link_in_ground`] for every link; every other method
    /// gives the same results after either (to rounding).
    pub fn update_in_ground(&mut self, robot: &Robot, pose: &Pose) {
        let left = &robot.frames[robot.left_sole];
        self.frames[left.link] = Frame { r: Matrix3::identity(), p: -left.origin_m };
        for &(j, up) in &robot.ground_order {
            let joint = &robot.joints[j];
            let sc = self.trig(j, pose.value(j));
            if up {
                self.frames[joint.parent] = self.frames[joint.child].parent(&joint.origin_m, &robot.axes[j], sc);
            } else {
                self.frames[joint.child] = self.frames[joint.parent].child(&joint.origin_m, &robot.axes[j], sc);
            }
        }
        let right = &robot.frames[robot.right_sole];
        let mid = 0.5 * self.frames[right.link].point(&right.origin_m);
        for f in &mut self.frames {
            f.p -= mid;
        }
        self.ground = Frame::IDENTITY;
        self.in_ground = true;
    }

    /// Buffers for a sequence of poses a few milliseconds apart (a motion
    /// sampled finely): a joint's sine and cosine follow small steps by
    /// angle addition, `sin(a + d) = sin a cos d + cos a sin d` with `d`'s
    /// by their series, about three times cheaper than [`sin_cos`] and
    /// within a few ulps of it (a full evaluation every
    /// [`Kinematics::RESYNC`] steps and for steps above 0.05 rad).
    pub fn for_sequence(robot: &Robot) -> Kinematics {
        Kinematics { incremental: true, ..Kinematics::new(robot) }
    }

    /// Angle-addition steps between full evaluations.
    pub const RESYNC: u32 = 16;

    /// Sine and cosine of joint `j` at `angle`, computed only when it moved.
    #[inline(always)]
    fn trig(&mut self, j: usize, angle: f64) -> (f64, f64) {
        let trig = &mut self.trig[j];
        if trig.0 != angle {
            let d = angle - trig.0;
            if self.incremental && d.abs() < 0.05 && trig.3 < Self::RESYNC {
                // Series to d^9 and d^8: the next terms are below 1e-19.
                let d2 = d * d;
                let sd =
                    d * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (1.0 / 362_880.0)))));
                let cd = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40_320.0))));
                let (s, c) = (trig.1, trig.2);
                *trig = (angle, s * cd + c * sd, c * cd - s * sd, trig.3 + 1);
            } else {
                let (s, c) = sin_cos(angle);
                *trig = (angle, s, c, 0);
            }
        }
        (trig.1, trig.2)
    }

    /// The joints `order` names (parents first), from the frames of their
    /// parents.
    fn chain(&mut self, robot: &Robot, pose: &Pose, order: &[usize]) {
        for &j in order {
            let joint = &robot.joints[j];
            let sc = self.trig(j, pose.value(j));
            self.frames[joint.child] = self.frames[joint.parent].child(&joint.origin_m, &robot.axes[j], sc);
        }
    }

    /// The ground frame of the frames last computed: origin midway between
    /// the sole points, axes of the left sole.
    fn ground_of(&self, robot: &Robot) -> Frame {
        let sole = |i: usize| {
            let f = &robot.frames[i];
            self.frames[f.link].point(&f.origin_m)
        };
        let (left, right) = (sole(robot.left_sole), sole(robot.right_sole));
        let left_link = self.frames[robot.frames[robot.left_sole].link];
        Frame { r: left_link.r, p: 0.5 * (left + right) }
    }

    /// Every link's frame as last computed: in the root frame after
    /// [`Kinematics::update`], in the ground frame after
    /// [`Kinematics::update_in_ground`].
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Exchanges the frame buffer with `frames` (a snapshot takes the
    /// frames just computed without copying them); the kinematics must be
    /// updated again before any other use.
    pub fn swap_frames(&mut self, frames: &mut Vec<Frame>) {
        std::mem::swap(&mut self.frames, frames);
        self.in_ground = false;
    }

    /// Whether [`Kinematics::frames`] are in the ground frame.
    pub fn frames_in_ground(&self) -> bool {
        self.in_ground
    }

    /// Link `i`'s frame in the ground frame.
    pub fn link_in_ground(&self, i: usize) -> Frame {
        self.ground.relative(&self.frames[i])
    }

    /// A point of link `link` (its own frame) in the ground frame.
    pub fn point_in_ground(&self, link: usize, local: &Vector3<f64>) -> Point3<f64> {
        let root = self.frames[link].point(local);
        Point3::from(self.ground.r.transpose() * (root - self.ground.p))
    }

    /// Whole-body centre of mass in the ground frame.
    pub fn com(&self, robot: &Robot) -> Point3<f64> {
        self.com_and_hat(robot).0
    }

    /// Whole-body and HAT centres of mass in the ground frame, in one pass.
    pub fn com_and_hat(&self, robot: &Robot) -> (Point3<f64>, Point3<f64>) {
        let (mut all, mut hat) = (Vector3::zeros(), Vector3::zeros());
        for &(link, mass, com, leg) in &self.masses {
            let m = mass * self.frames[link].point(&com);
            all += m;
            if !leg {
                hat += m;
            }
        }
        let to_ground =
            |sum: Vector3<f64>, mass: f64| Point3::from(self.ground.r.transpose() * (sum / mass - self.ground.p));
        let com = if self.mass_kg > 0.0 {
            to_ground(all, self.mass_kg)
        } else {
            self.point_in_ground(robot.root, &Vector3::zeros())
        };
        let hat = if self.hat_mass_kg > 0.0 { to_ground(hat, self.hat_mass_kg) } else { com };
        (com, hat)
    }

    /// A joint's origin (its child link's frame origin) in the ground frame.
    pub fn joint_origin(&self, robot: &Robot, joint: usize) -> Point3<f64> {
        self.point_in_ground(robot.joints[joint].child, &Vector3::zeros())
    }

    /// Midpoint of the two hip pitch axes, ground frame.
    pub fn hip(&self, robot: &Robot) -> Point3<f64> {
        let c = &robot.chain;
        midpoint(self.joint_origin(robot, c.l_hip), self.joint_origin(robot, c.r_hip))
    }

    /// A fixed frame's origin in the ground frame.
    pub fn frame_origin(&self, robot: &Robot, frame: usize) -> Point3<f64> {
        let f = &robot.frames[frame];
        self.point_in_ground(f.link, &f.origin_m)
    }
}

/// The whole-body centre of mass of `pose` in the ground frame: the
/// planner's question, without building a [`Body`].
pub fn com_in_ground(robot: &Robot, pose: &Pose) -> Point3<f64> {
    let mut k = Kinematics::new(robot);
    k.update(robot, pose);
    k.com(robot)
}

/// The body in one pose, with the frames stsc's analyses need, all in the
/// ground frame.
#[derive(Debug, Clone)]
pub struct Body {
    /// Every link's pose in the ground frame.
    pub links: Vec<Isometry3<f64>>,
    /// Whole-body centre of mass, ground frame, metres.
    pub com_m: Point3<f64>,
}

impl Body {
    /// Forward kinematics of `pose`, expressed in the ground frame.
    pub fn new(robot: &Robot, pose: &Pose) -> Body {
        let mut k = Kinematics::new(robot);
        k.update(robot, pose);
        let links = (0..robot.links.len()).map(|i| k.link_in_ground(i).isometry()).collect();
        Body { links, com_m: k.com(robot) }
    }

    /// Origin of a joint (its child link's frame origin) in the ground frame.
    pub fn joint_origin(&self, robot: &Robot, joint: usize) -> Point3<f64> {
        Point3::from(self.links[robot.joints[joint].child].translation.vector)
    }

    /// A fixed frame's origin in the ground frame.
    pub fn frame_origin(&self, robot: &Robot, frame: usize) -> Point3<f64> {
        let f = &robot.frames[frame];
        self.links[f.link] * Point3::from(f.origin_m)
    }

    /// Midpoint of the two hip pitch axes, ground frame.
    pub fn hip_m(&self, robot: &Robot) -> Point3<f64> {
        let c = &robot.chain;
        midpoint(self.joint_origin(robot, c.l_hip), self.joint_origin(robot, c.r_hip))
    }

    /// Midpoint of the two knee axes, ground frame.
    pub fn knee_m(&self, robot: &Robot) -> Point3<f64> {
        let c = &robot.chain;
        midpoint(self.joint_origin(robot, c.l_knee), self.joint_origin(robot, c.r_knee))
    }

    /// Midpoint of the two ankle pitch axes, ground frame.
    pub fn ankle_m(&self, robot: &Robot) -> Point3<f64> {
        let c = &robot.chain;
        midpoint(self.joint_origin(robot, c.l_ankle), self.joint_origin(robot, c.r_ankle))
    }

    /// The highest point of the head the description knows: the `head_top`
    /// frame if defined, else the head link's origin.
    pub fn head_top_m(&self, robot: &Robot) -> Point3<f64> {
        if let Some(i) = robot.frames.iter().position(|f| f.name == "head_top") {
            return self.frame_origin(robot, i);
        }
        let head = robot.link_index("Head").unwrap_or(robot.root);
        Point3::from(self.links[head].translation.vector)
    }
}

fn midpoint(a: Point3<f64>, b: Point3<f64>) -> Point3<f64> {
    Point3::from(0.5 * (a.coords + b.coords))
}

/// `true` for every link that belongs to a leg (hangs below a HipYawPitch).
pub fn leg_links(robot: &Robot) -> Vec<bool> {
    let mut leg = vec![false; robot.links.len()];
    let starts = [robot.chain.l_hip_yaw_pitch, robot.chain.r_hip_yaw_pitch];
    for &j in &robot.fk_order {
        let joint = &robot.joints[j];
        if starts.contains(&j) || leg[joint.parent] {
            leg[joint.child] = true;
        }
    }
    leg
}

/// Lengths of the sagittal leg segments, metres: hip pitch axis to knee axis,
/// and knee axis to ankle axis (the knee and ankle joint origins).
pub fn leg_lengths(robot: &Robot) -> (f64, f64) {
    let c = &robot.chain;
    (robot.joints[c.l_knee].origin_m.norm(), robot.joints[c.l_ankle].origin_m.norm())
}

/// Knee and ankle angles that put the hip pitch axis at `(dx, dz)` from the
/// ankle pitch axis (x forward, z up, metres) with the foot flat and the
/// knee bent forward; `None` if the leg cannot reach. The returned hip angle
/// keeps the torso at `torso_rad` from the vertical (positive forward), not
/// clamped to any limit.
pub fn leg_ik(robot: &Robot, dx: f64, dz: f64, torso_rad: f64) -> Option<LegAngles> {
    let (thigh, shank) = leg_lengths(robot);
    let reach = dx.hypot(dz);
    if !(reach.is_finite() && reach <= thigh + shank && reach >= (thigh - shank).abs() && reach > 0.0) {
        return None;
    }
    // Direction of the ankle-to-hip line from the vertical, and the angle
    // between that line and the shank (law of cosines).
    let phi = dx.atan2(dz);
    let beta = ((shank * shank + reach * reach - thigh * thigh) / (2.0 * shank * reach)).clamp(-1.0, 1.0).acos();
    let sigma = phi + beta;
    let (kx, kz) = (shank * sigma.sin(), shank * sigma.cos());
    let theta = (dx - kx).atan2(dz - kz);
    let knee = sigma - theta;
    let ankle = -sigma;
    Some(LegAngles { hip_rad: -(ankle + knee) - torso_rad, knee_rad: knee, ankle_rad: ankle })
}

/// Position of the hip pitch axis relative to the ankle pitch axis, (x, z)
/// in metres, for sagittal leg angles with the foot flat.
pub fn hip_from_ankle(robot: &Robot, legs: LegAngles) -> (f64, f64) {
    let (thigh, shank) = leg_lengths(robot);
    let (s, t) = (legs.shank_rad(), legs.thigh_rad());
    (shank * s.sin() + thigh * t.sin(), shank * s.cos() + thigh * t.cos())
}

/// Height of the knee axis above the sole with all joints at zero (shank
/// vertical, foot flat), metres: for NAO V5, tibia plus foot height.
pub fn knee_height_with_vertical_shank(robot: &Robot) -> f64 {
    let body = Body::new(robot, &Pose::zeros(robot));
    body.knee_m(robot).z
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nao_pose(values: &[(&str, f64)]) -> (Robot, Pose) {
        let robot = Robot::nao_v5();
        let mut pose = Pose::zeros(&robot);
        for (name, v) in values {
            pose.set(robot.joint_index(name).unwrap(), *v);
        }
        (robot, pose)
    }

    #[test]
    fn standing_com_at_zero_angles_matches_the_urdf() {
        // nao-model.md §6: all joints 0 (arms horizontal forward).
        let (robot, pose) = nao_pose(&[]);
        let body = Body::new(&robot, &pose);
        assert!((body.com_m.x * 1000.0 - 21.2).abs() < 0.05, "x {}", body.com_m.x * 1000.0);
        assert!((body.com_m.z * 1000.0 - 297.5).abs() < 0.05, "z {}", body.com_m.z * 1000.0);
        assert!(body.com_m.y.abs() < 1e-3, "midway between the feet");
    }

    #[test]
    fn standing_com_with_arms_down_matches_the_urdf() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let (robot, pose) = nao_pose(&[("LShoulderPitch", half_pi), ("RShoulderPitch", half_pi)]);
        let body = Body::new(&robot, &pose);
        assert!((body.com_m.x * 1000.0 - 0.9).abs() < 0.05, "x {}", body.com_m.x * 1000.0);
        assert!((body.com_m.z * 1000.0 - 276.3).abs() < 0.05, "z {}", body.com_m.z * 1000.0);
    }

    #[test]
    fn standinit_legs_lean_the_torso_over_flat_feet() {
        // nao-model.md §6: StandInit legs, arms straight down: +14.2 mm, 266.5 mm.
        let half_pi = std::f64::consts::FRAC_PI_2;
        let mut values = vec![("LShoulderPitch", half_pi), ("RShoulderPitch", half_pi)];
        values.extend([
            ("LHipPitch", -0.45),
            ("RHipPitch", -0.45),
            ("LKneePitch", 0.70),
            ("RKneePitch", 0.70),
            ("LAnklePitch", -0.35),
            ("RAnklePitch", -0.35),
        ]);
        let (robot, pose) = nao_pose(&values);
        let body = Body::new(&robot, &pose);
        assert!((body.com_m.x * 1000.0 - 14.2).abs() < 0.1, "x {}", body.com_m.x * 1000.0);
        assert!((body.com_m.z * 1000.0 - 266.5).abs() < 0.1, "z {}", body.com_m.z * 1000.0);
    }

    #[test]
    fn heights_of_the_axes_match_the_model() {
        let (robot, pose) = nao_pose(&[]);
        let body = Body::new(&robot, &pose);
        assert!((body.knee_m(&robot).z - 0.14801).abs() < 1e-6);
        assert!((body.hip_m(&robot).z - 0.24801).abs() < 1e-6);
        assert!(body.ankle_m(&robot).x.abs() < 1e-12 && (body.ankle_m(&robot).z - 0.04511).abs() < 1e-9);
    }

    #[test]
    fn leg_ik_inverts_the_planar_chain() {
        let robot = Robot::nao_v5();
        // Thigh level, shank vertical: hip 10 cm behind the ankle at knee height.
        let legs = leg_ik(&robot, -0.100, 0.1029, 0.0).unwrap();
        assert!(legs.ankle_rad.abs() < 1e-12, "{legs:?}");
        assert!((legs.knee_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((legs.hip_rad + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        for (dx, dz, torso) in [(-0.05, 0.09, 0.1), (-0.07, 0.06, -0.2), (0.02, 0.19, 0.3)] {
            let legs = leg_ik(&robot, dx, dz, torso).unwrap();
            let (x, z) = hip_from_ankle(&robot, legs);
            assert!((x - dx).abs() < 1e-12 && (z - dz).abs() < 1e-12, "({dx}, {dz}) came back as ({x}, {z})");
            assert!((legs.torso_rad() - torso).abs() < 1e-12);
            assert!(legs.knee_rad > 0.0, "the knee bends forward");
            // The full forward kinematics agrees with the planar chain.
            let body = Body::new(&robot, &Pose::zeros(&robot).with_legs(&robot, legs));
            let (hip, ankle) = (body.hip_m(&robot), body.ankle_m(&robot));
            assert!((hip.x - ankle.x - dx).abs() < 1e-9 && (hip.z - ankle.z - dz).abs() < 1e-9);
        }
        assert!(leg_ik(&robot, 0.0, 0.25, 0.0).is_none(), "out of reach");
    }

    #[test]
    fn sin_cos_is_accurate_to_an_ulp_or_two() {
        let mut worst: f64 = 0.0;
        let n = 400_000;
        for i in 0..=n {
            let x = -8.0 + 16.0 * f64::from(i) / f64::from(n);
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 4.5e-16, "largest difference from the maths library: {worst:e}");
        for x in [0.0, -0.0, 1e-300, std::f64::consts::FRAC_PI_2, -std::f64::consts::PI, 7.999, 8.0, 8.5, -100.0] {
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() < 1e-15 && (c - x.cos()).abs() < 1e-15, "at {x}");
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn frames_in_the_ground_frame_agree_with_the_root_frame_route() {
        let robot = Robot::nao_v5();
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut a, mut b) = (Kinematics::new(&robot), Kinematics::new(&robot));
        for _ in 0..20 {
            let mut pose = Pose::zeros(&robot);
            for (j, joint) in robot.joints.iter().enumerate() {
                pose.set(j, joint.limits.lower + next() * (joint.limits.upper - joint.limits.lower));
            }
            a.update(&robot, &pose);
            b.update_in_ground(&robot, &pose);
            assert!(!a.frames_in_ground() && b.frames_in_ground());
            for i in 0..robot.links.len() {
                let (x, y) = (a.link_in_ground(i), b.frames()[i]);
                assert!((x.r - y.r).amax() < 1e-12 && (x.p - y.p).amax() < 1e-12, "link {i}");
            }
            assert!((a.com(&robot) - b.com(&robot)).norm() < 1e-12);
            assert!((a.hip(&robot) - b.hip(&robot)).norm() < 1e-12);
        }
    }

    #[test]
    fn hat_excludes_the_legs() {
        let robot = Robot::nao_v5();
        let legs = leg_links(&robot);
        let leg_mass: f64 = robot.links.iter().zip(&legs).filter(|(_, l)| **l).map(|(k, _)| k.mass_kg).sum();
        assert!((leg_mass - 2.0 * 1.2074).abs() < 1e-3, "two legs weigh {leg_mass}");
    }
}
