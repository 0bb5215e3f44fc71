//! Inverse kinematics of a leg: analytic for the paper's leg, Newton for any.
//!
//! # The paper's leg (Sect. 2.1)
//!
//! Six revolute joints from the hip frame `H` to the foot: hip roll (x), hip
//! yaw (z), hip pitch (y), knee pitch (y), ankle pitch (y), ankle roll (x),
//! all axes given in `H` at zero joint values ([`LegGeometry`]). Forward
//! kinematics is
//!
//! ```text
//! X_HF = Rx(q1) T(d1) Rz(q2) T(d2) Ry(q3) T(d3) Ry(q4) T(d4) Ry(q5) T(d5) Rx(q6) X_RF
//! ```
//!
//! with `d1 .. d5` arbitrary offsets. Following the paper, the three
//! parallel pitch rotations are first taken as one, `theta = q3 + q4 + q5`:
//!
//! * The ankle-roll point `p_R` and the roll link orientation `R_R =
//!   R0 Ry(theta) Rx(q6)` follow from the target foot pose (`R0 = Rx(q1)
//!   Rz(q2)`).
//! * The pitch axis `a = R0 e_y` is normal to the foot's roll axis `u = R_R
//!   e_x`, and pitch rotations keep y-components, so `a . (p_R - Rx(q1) d1)
//!   = b` with `b` the sum of the lateral (y) components of `d2 .. d5`. In
//!   the frame turned back by the hip roll (`u' = Rx(-q1) u`, `a' = Rz(q2)
//!   e_y`) the first condition gives `q2 = atan2(s u'_y, s u_x)` with `s =
//!   sign(u_x)` (hip yaw within `+-pi/2`), and the second becomes one
//!   equation in the hip roll alone,
//!
//!   ```text
//!   A cos q1 + B sin q1 = C + s b sqrt(u_x^2 + u'_y(q1)^2),
//!   A = u_x p_Ry - u_y (p_Rx - d1x),  B = u_x p_Rz - u_z (p_Rx - d1x),
//!   C = u_x d1y.
//!   ```
//!
//!   Without lateral offset in the pitch chain (`b = 0`) this is closed form,
//!   `q1 = atan2(B, A) +- acos(C / sqrt(A^2 + B^2))`; otherwise the same
//!   formula is iterated as a fixed point (the right side varies slowly) and
//!   polished by Newton steps. The sign, the root, is chosen by the lateral
//!   side of the foot relative to the hip ([`LateralRoot`]): the default
//!   takes the hip roll nearer zero.
//! * `R0^T R_R = Ry(theta) Rx(q6)` gives `theta = atan2(-M_20, M_00)` and
//!   `q6 = atan2(-M_12, M_11)`.
//! * The rest is a planar 3-link manipulator in the x-z plane of `R0`: the
//!   wrist `R0^T w - d2 - Ry(theta) d5` (x-z part) is reached by the links
//!   `d3`, `d4`; the law of cosines gives the knee up to its sign, chosen by
//!   the knee direction ([`KneeBend`]); then `q3` from the wrist direction and
//!   `q5 = theta - q3 - q4`.
//!
//! Frames: `H` is the leg's hip frame (its pose in the base link is
//! [`LegGeometry::base_to_hip`]), `F` the foot frame. Rotations `Ry(q)` act on
//! `(x, z)` as `(c x + s z, -s x + c z)`.
//!
//! # Any leg: damped least squares
//!
//! [`newton_ik`] solves `FK(q) = X_target` (the foot pose in the base link
//! frame) for any chain of a [`Model`] by
//! `dq = J^T (J J^T + lambda^2 I)^-1 e`, with the 6-D pose error `e` (linear
//! position error and the rotation vector of `R_target R(q)^T`, base axes)
//! and the foot's frame Jacobian relative to the base, in base axes,
//! restricted to the chain's joints.
//!
//! # Velocity IK
//!
//! The paper notes that the joint rates for given hip (or foot) velocities
//! are a linear problem: `J_leg qdot = V_rel`, solved by LU when the leg has
//! six joints ([`LegGeometry::velocity_ik`]) and by least squares otherwise
//! ([`velocity_ik_least_squares`]).

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix6, Matrix6xX, RealField, Rotation3, Translation3,
    UnitQuaternion, Vector3, Vector6,
};

use crate::jacobian::frame_jacobian;
use crate::kinematics::{forward_kinematics, link_poses};
use crate::model::{BodyJoint, Data, JointId, LinkId, Model};
use crate::spatial::Transform;

/// Direction of the knee bend (paper Sect. 2.1): the sign of the knee angle
/// measured from the fully extended leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KneeBend {
    /// Relative knee angle >= 0 (about +y of `H`: the shank swings back, a
    /// human knee).
    Positive,
    /// Relative knee angle <= 0.
    Negative,
}

/// Which of the two pitch-axis roots to take (paper Sect. 2.1: the lateral
/// displacement of the foot relative to the hip).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LateralRoot {
    /// Pitch axis on the `+y` side of `H` (`a_y >= 0`): hip roll and yaw
    /// within `(-pi/2, pi/2)`, the usual leg.
    Near,
    /// The other root (a leg turned about its own long axis).
    Far,
}

/// Why an analytic or Newton IK gave no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The target is out of reach; `by` is how far (m) or the cosine excess.
    #[error("target out of reach of the leg ({what}, excess {by})")]
    Unreachable {
        /// Which sub-problem failed.
        what: &'static str,
        /// How much the geometric condition is violated.
        by: f64,
    },
    /// The leg does not have the structure the analytic solution needs.
    #[error("leg structure not supported by the analytic IK: {0}")]
    Structure(String),
    /// The Jacobian is singular (velocity IK).
    #[error("leg Jacobian is singular")]
    Singular,
    /// Newton IK stopped without reaching the tolerance.
    #[error("Newton IK did not converge: error {error} after {iterations} iterations")]
    NotConverged {
        /// Final pose error norm.
        error: f64,
        /// Iterations taken.
        iterations: usize,
    },
}

/// Geometry of the paper's 6-DoF leg (hip x-z-y, knee y, ankle y-x), all
/// vectors in metres in the hip frame `H` at zero joint values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry<T: RealField + Copy> {
    /// Pose of the hip frame `H` (origin on the hip roll axis, axes those of
    /// the leg's joint axes) in the base link frame `B`.
    pub base_to_hip: Isometry3<T>,
    /// Hip roll joint to hip yaw joint (m, `H` axes).
    pub roll_to_yaw: Vector3<T>,
    /// Hip yaw joint to hip pitch joint (m, `H` axes).
    pub yaw_to_pitch: Vector3<T>,
    /// Hip pitch joint to knee joint (m, `H` axes).
    pub thigh: Vector3<T>,
    /// Knee joint to ankle pitch joint (m, `H` axes).
    pub shank: Vector3<T>,
    /// Ankle pitch joint to ankle roll joint (m, `H` axes).
    pub ankle: Vector3<T>,
    /// Pose of the foot frame `F` in the ankle roll joint frame (axes of `H`
    /// at zero joint values, origin at the roll joint).
    pub roll_to_foot: Isometry3<T>,
    /// `+1` or `-1` per joint: the model's joint angle is `sign * q_leg`
    /// (a URDF axis may point along `-x`, `-y` or `-z`).
    pub signs: [T; 6],
}

fn rx<T: RealField + Copy>(q: T) -> Matrix3<T> {
    let (s, c) = q.sin_cos();
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(l, o, o, o, c, -s, o, s, c)
}

fn ry<T: RealField + Copy>(q: T) -> Matrix3<T> {
    let (s, c) = q.sin_cos();
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(c, o, s, o, l, o, -s, o, c)
}

fn rz<T: RealField + Copy>(q: T) -> Matrix3<T> {
    let (s, c) = q.sin_cos();
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(c, -s, o, s, c, o, o, o, l)
}

fn iso<T: RealField + Copy>(r: Matrix3<T>, p: Vector3<T>) -> Isometry3<T> {
    Isometry3::from_parts(
        Translation3::from(p),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    )
}

/// Angle of the x-z vector `(x, z)` in the convention of `Ry`: `Ry(q)`
/// turns a vector of angle `phi` into one of angle `phi + q`.
fn xz_angle<T: RealField + Copy>(x: T, z: T) -> T {
    x.atan2(z)
}

fn wrap<T: RealField + Copy>(a: T) -> T {
    // atan2(sin a, cos a) maps into (-pi, pi] and keeps derivatives.
    let (s, c) = a.sin_cos();
    s.atan2(c)
}

impl<T: RealField + Copy> LegGeometry<T> {
    /// The joint axes of the leg in `H` (unit vectors: x, z, y, y, y, x).
    pub fn axes() -> [Vector3<T>; 6] {
        [
            Vector3::x(),
            Vector3::z(),
            Vector3::y(),
            Vector3::y(),
            Vector3::y(),
            Vector3::x(),
        ]
    }

    /// Forward kinematics in leg angles: pose `X_BF` of the foot in the base
    /// link frame, and the six joint origins and axes in `B` (for the
    /// Jacobian). `q` are leg angles (before [`LegGeometry::signs`]).
    pub fn fk_leg_frames(&self, q: &[T; 6]) -> (Isometry3<T>, [Vector3<T>; 6], [Vector3<T>; 6]) {
        let rots = [rx(q[0]), rz(q[1]), ry(q[2]), ry(q[3]), ry(q[4]), rx(q[5])];
        let offsets = [
            self.roll_to_yaw,
            self.yaw_to_pitch,
            self.thigh,
            self.shank,
            self.ankle,
        ];
        let axes = Self::axes();
        let r_bh = self.base_to_hip.rotation.to_rotation_matrix().into_inner();
        let mut r = r_bh;
        let mut p = self.base_to_hip.translation.vector;
        let mut origins = [Vector3::zeros(); 6];
        let mut world_axes = [Vector3::zeros(); 6];
        for i in 0..6 {
            origins[i] = p;
            world_axes[i] = r * axes[i];
            r *= rots[i];
            if i < 5 {
                p += r * offsets[i];
            }
        }
        let x_br = iso(r, p);
        (x_br * self.roll_to_foot, origins, world_axes)
    }

    /// Pose `X_BF` of the foot frame in the base link frame for model joint
    /// angles `q` (rad, in the order hip roll, hip yaw, hip pitch, knee,
    /// ankle pitch, ankle roll; [`LegGeometry::signs`] applied).
    pub fn fk(&self, q: &[T; 6]) -> Isometry3<T> {
        self.fk_leg_frames(&self.leg_angles(q)).0
    }

    fn leg_angles(&self, q: &[T; 6]) -> [T; 6] {
        core::array::from_fn(|i| q[i] * self.signs[i])
    }

    /// Geometric Jacobian of the foot frame relative to the base, `B` axes:
    /// rows 0..3 the linear velocity of the foot origin, rows 3..6 the angular
    /// velocity, columns the model joint rates `q` (signs applied).
    pub fn jacobian(&self, q: &[T; 6]) -> Matrix6<T> {
        let (x_bf, origins, axes) = self.fk_leg_frames(&self.leg_angles(q));
        let p = x_bf.translation.vector;
        let mut j = Matrix6::zeros();
        for i in 0..6 {
            let a = axes[i] * self.signs[i];
            let lin = a.cross(&(p - origins[i]));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&a);
        }
        j
    }

    /// Velocity IK: model joint rates (rad/s) giving the foot a velocity
    /// `v_rel` (m/s, foot origin) and angular velocity `w_rel` (rad/s)
    /// relative to the base, both in `B` axes. LU of the 6x6 leg Jacobian.
    pub fn velocity_ik(
        &self,
        q: &[T; 6],
        v_rel: &Vector3<T>,
        w_rel: &Vector3<T>,
    ) -> Result<[T; 6], IkError> {
        let j = self.jacobian(q);
        let rhs = Vector6::new(v_rel.x, v_rel.y, v_rel.z, w_rel.x, w_rel.y, w_rel.z);
        let x = j.lu().solve(&rhs).ok_or(IkError::Singular)?;
        Ok(core::array::from_fn(|i| x[i]))
    }

    /// The paper's stance-leg rates: model joint rates (rad/s) that keep the
    /// foot still in the world while the base moves with linear velocity
    /// `v_base` (m/s, of the base origin) and angular velocity `w_base`
    /// (rad/s), both in base axes. The foot then moves relative to the base
    /// with `v_rel = -(v_base + w_base x p_BF)`, `w_rel = -w_base`.
    pub fn stance_rates(
        &self,
        q: &[T; 6],
        v_base: &Vector3<T>,
        w_base: &Vector3<T>,
    ) -> Result<[T; 6], IkError> {
        let p = self.fk(q).translation.vector;
        let v_rel = -(v_base + w_base.cross(&p));
        self.velocity_ik(q, &v_rel, &(-w_base))
    }

    /// Every analytic solution (up to four: two pitch-axis roots times two
    /// knee signs) for the foot pose `x_bf` (foot frame in the base link
    /// frame), as model joint angles, each tagged with its branch.
    pub fn solve_all(&self, x_bf: &Isometry3<T>) -> Vec<(LateralRoot, KneeBend, [T; 6])> {
        let mut out = Vec::with_capacity(4);
        for lat in [LateralRoot::Near, LateralRoot::Far] {
            for knee in [KneeBend::Positive, KneeBend::Negative] {
                if let Ok(q) = self.solve(x_bf, knee, lat) {
                    out.push((lat, knee, q));
                }
            }
        }
        out
    }

    /// Analytic IK (module docs): model joint angles (rad) placing the foot
    /// frame at `x_bf` (pose in the base link frame), on the branch given by
    /// the knee direction and the lateral root.
    pub fn solve(
        &self,
        x_bf: &Isometry3<T>,
        knee: KneeBend,
        lateral: LateralRoot,
    ) -> Result<[T; 6], IkError> {
        let zero = T::zero();
        let one = T::one();
        // Roll-link pose in H.
        let x_hr = self.base_to_hip.inverse() * x_bf * self.roll_to_foot.inverse();
        let r_r = x_hr.rotation.to_rotation_matrix().into_inner();
        let p_r = x_hr.translation.vector;
        let u = r_r.column(0).into_owned();
        let b = self.yaw_to_pitch.y + self.thigh.y + self.shank.y + self.ankle.y;
        let d1 = self.roll_to_yaw;
        // sigma = sign(u_x) keeps cos(q2) > 0 (hip yaw within +-pi/2).
        let sigma = if u.x >= zero { one } else { -one };
        // Hip roll from f(q1) = 0 (module docs), first with b = 0 in closed
        // form, then Newton on the exact equation.
        let wx = p_r.x - d1.x;
        let ca = u.x * p_r.y - u.y * wx;
        let cb = u.x * p_r.z - u.z * wx;
        let cc = u.x * d1.y;
        let rho = (ca * ca + cb * cb).sqrt();
        if rho <= cc.abs() || rho <= nalgebra::convert(1e-12) {
            return Err(IkError::Unreachable {
                what: "hip roll: lateral offset exceeds the hip-ankle distance",
                by: to_f64(cc.abs() - rho),
            });
        }
        let base = cb.atan2(ca);
        let spread = (cc / rho).acos();
        let (r1, r2) = (wrap(base + spread), wrap(base - spread));
        // The branch sign s of q1 = base + s acos(...) is fixed by the b = 0
        // roots; the near root is the one closer to q1 = 0.
        let near_sign = if r1.abs() <= r2.abs() { one } else { -one };
        let s = match lateral {
            LateralRoot::Near => near_sign,
            LateralRoot::Far => -near_sign,
        };
        let n_of = |q1: T| {
            let (s1, c1) = q1.sin_cos();
            let uy = c1 * u.y + s1 * u.z;
            (u.x * u.x + uy * uy).sqrt() * sigma
        };
        // Fixed point on rho cos(q1 - base) = C + b n(q1), a contraction
        // while |b| is small against the hip-ankle distance.
        let mut q1 = wrap(base + spread * s);
        for _ in 0..8 {
            let c = (cc + b * n_of(q1)) / rho;
            if c.abs() > one {
                return Err(IkError::Unreachable {
                    what: "hip roll: lateral offset exceeds the hip-ankle distance",
                    by: to_f64(c.abs() - one),
                });
            }
            q1 = wrap(base + c.acos() * s);
        }
        let f = |q1: T| -> (T, T) {
            let (s1, c1) = q1.sin_cos();
            let uy = c1 * u.y + s1 * u.z;
            let duy = -s1 * u.y + c1 * u.z;
            let wy = c1 * p_r.y + s1 * p_r.z - d1.y;
            let dwy = -s1 * p_r.y + c1 * p_r.z;
            let n = (u.x * u.x + uy * uy).sqrt() * sigma;
            let val = -uy * wx + u.x * wy - b * n;
            let der = -duy * wx + u.x * dwy - b * uy * duy / n;
            (val, der)
        };
        let tol: T = nalgebra::convert(1e-15);
        let mut converged = false;
        for _ in 0..30 {
            let (val, der) = f(q1);
            if der.abs() <= nalgebra::convert(1e-14) {
                break;
            }
            let step = val / der;
            q1 -= step;
            if converged {
                // One more step after convergence settles dual parts.
                break;
            }
            converged = step.abs() <= tol * (one + q1.abs());
        }
        if !converged || f(q1).0.abs() > nalgebra::convert(1e-9) {
            return Err(IkError::Unreachable {
                what: "hip roll equation has no root on this branch",
                by: to_f64(f(q1).0),
            });
        }
        let (s1, c1) = q1.sin_cos();
        let uy = c1 * u.y + s1 * u.z;
        let q2 = (sigma * uy).atan2(sigma * u.x);
        let w = p_r - rx(q1) * d1;
        let r0 = rx(q1) * rz(q2);
        let m = r0.transpose() * r_r;
        let theta = (-m[(2, 0)]).atan2(m[(0, 0)]);
        let q6 = (-m[(1, 2)]).atan2(m[(1, 1)]);

        // Planar 3-link problem in the x-z plane of R0.
        let t = r0.transpose() * w - self.yaw_to_pitch - ry(theta) * self.ankle;
        let (wx, wz) = (t.x, t.z);
        let (l3, l4) = (
            Vector3::new(self.thigh.x, zero, self.thigh.z),
            Vector3::new(self.shank.x, zero, self.shank.z),
        );
        let (n3, n4) = (l3.norm(), l4.norm());
        let d2 = wx * wx + wz * wz;
        let cos_rel = (d2 - n3 * n3 - n4 * n4) / (nalgebra::convert::<f64, T>(2.0) * n3 * n4);
        if cos_rel > one || cos_rel < -one {
            return Err(IkError::Unreachable {
                what: "ankle out of reach of thigh and shank",
                by: to_f64(cos_rel.abs() - one),
            });
        }
        let rel = match knee {
            KneeBend::Positive => cos_rel.acos(),
            KneeBend::Negative => -cos_rel.acos(),
        };
        let phi3 = xz_angle(l3.x, l3.z);
        let phi4 = xz_angle(l4.x, l4.z);
        let q4 = wrap(rel + phi3 - phi4);
        let reach = l3 + ry(q4) * l4;
        let q3 = wrap(xz_angle(wx, wz) - xz_angle(reach.x, reach.z));
        let q5 = wrap(theta - q3 - q4);
        let leg = [q1, q2, q3, q4, q5, q6];
        Ok(core::array::from_fn(|i| leg[i] * self.signs[i]))
    }
}

/// The moving joints from `base` to `foot` (root side first), or an error
/// naming what is wrong with the chain.
pub fn leg_chain(model: &Model, base: LinkId, foot: LinkId) -> Result<Vec<JointId>, IkError> {
    let mut joints = Vec::new();
    let mut link = foot;
    while link != base {
        let Some(j) = model.links[link.0].parent_joint else {
            return Err(IkError::Structure(format!(
                "link `{}` is not below link `{}`",
                model.links[foot.0].name, model.links[base.0].name
            )));
        };
        if model.joints[j.0].body.is_some() {
            joints.push(j);
        }
        link = model.joints[j.0].parent;
    }
    joints.reverse();
    Ok(joints)
}

/// A leg of a [`Model`] prepared for the analytic IK.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelLeg {
    /// Base link (the hip's parent, e.g. the pelvis).
    pub base: LinkId,
    /// Foot link.
    pub foot: LinkId,
    /// The six moving joints, hip roll first.
    pub joints: [JointId; 6],
    /// Their configuration indices in `q`.
    pub q_indices: [usize; 6],
    /// The leg's geometry read from the model at zero joint values.
    pub geometry: LegGeometry<f64>,
}

impl ModelLeg {
    /// Reads the leg from `base` to `foot` of `model`: it must have exactly
    /// six moving revolute joints whose axes at zero joint values are, in
    /// order, `x`, `z`, `y`, `y`, `y`, `x` of some frame (up to sign; the
    /// frame is built from the first and third axes). The foot frame `F` is
    /// the foot link's frame.
    pub fn new(model: &Model, base: LinkId, foot: LinkId) -> Result<Self, IkError> {
        let joints = leg_chain(model, base, foot)?;
        let joints: [JointId; 6] = joints.try_into().map_err(|j: Vec<JointId>| {
            IkError::Structure(format!(
                "{} moving joints between base and foot, need 6",
                j.len()
            ))
        })?;
        let mut data = Data::<f64>::new(model);
        let q0 = model.neutral::<f64>();
        forward_kinematics(model, &mut data, &q0);
        link_poses(model, &mut data);
        let x_wb = data.link_pose[base.0];
        let x_bw = x_wb.inverse();
        let mut origins = [Vector3::zeros(); 6];
        let mut axes = [Vector3::zeros(); 6];
        let mut q_indices = [0; 6];
        for (k, j) in joints.iter().enumerate() {
            let joint = &model.joints[j.0];
            let Some(b) = joint.body else {
                return Err(IkError::Structure(format!(
                    "joint `{}` does not move",
                    joint.name
                )));
            };
            let body = &model.bodies[b.0];
            let BodyJoint::Revolute(axis) = body.joint else {
                return Err(IkError::Structure(format!(
                    "joint `{}` is not revolute",
                    joint.name
                )));
            };
            let x = x_bw.compose(&data.x_world[b.0]);
            origins[k] = x.trans;
            axes[k] = x.rot * axis;
            q_indices[k] = body.q_index;
        }
        let ex = axes[0].normalize();
        let ey = (axes[2] - ex * ex.dot(&axes[2])).normalize();
        let ez = ex.cross(&ey);
        let r_bh = Matrix3::from_columns(&[ex, ey, ez]);
        let want = [ex, ez, ey, ey, ey, ex];
        let names = [
            "hip roll (x)",
            "hip yaw (z)",
            "hip pitch (y)",
            "knee (y)",
            "ankle pitch (y)",
            "ankle roll (x)",
        ];
        let mut signs = [1.0; 6];
        for k in 0..6 {
            let c = axes[k].dot(&want[k]);
            if (c.abs() - 1.0).abs() > 1e-6 {
                return Err(IkError::Structure(format!(
                    "joint `{}` should be the {} axis of the leg (cosine {c:.6})",
                    model.joints[joints[k].0].name, names[k]
                )));
            }
            signs[k] = c.signum();
        }
        let to_h = |d: Vector3<f64>| r_bh.transpose() * d;
        let x_bf = x_bw.compose(&data.link_pose[foot.0]);
        let geometry = LegGeometry {
            base_to_hip: to_isometry(r_bh, origins[0]),
            roll_to_yaw: to_h(origins[1] - origins[0]),
            yaw_to_pitch: to_h(origins[2] - origins[1]),
            thigh: to_h(origins[3] - origins[2]),
            shank: to_h(origins[4] - origins[3]),
            ankle: to_h(origins[5] - origins[4]),
            roll_to_foot: to_isometry(r_bh.transpose() * x_bf.rot, to_h(x_bf.trans - origins[5])),
            signs,
        };
        Ok(Self {
            base,
            foot,
            joints,
            q_indices,
            geometry,
        })
    }

    /// The leg's six joint values (rad) read from `q` (nq).
    pub fn angles<T: RealField + Copy>(&self, q: &DVector<T>) -> [T; 6] {
        core::array::from_fn(|k| q[self.q_indices[k]])
    }

    /// Analytic IK for the foot pose `x_bf` (foot link frame in the base
    /// link frame): writes the six joint values into `q` (nq) and leaves the
    /// other coordinates alone.
    pub fn solve_into<T: RealField + Copy>(
        &self,
        q: &mut DVector<T>,
        x_bf: &Isometry3<T>,
        knee: KneeBend,
        lateral: LateralRoot,
    ) -> Result<(), IkError> {
        let g = self.geometry_at::<T>();
        let sol = g.solve(x_bf, knee, lateral)?;
        for k in 0..6 {
            q[self.q_indices[k]] = sol[k];
        }
        Ok(())
    }

    /// The geometry at scalar `T`.
    pub fn geometry_at<T: RealField + Copy>(&self) -> LegGeometry<T> {
        let g = &self.geometry;
        let c = |v: Vector3<f64>| v.map(nalgebra::convert::<f64, T>);
        LegGeometry {
            base_to_hip: g.base_to_hip.cast(),
            roll_to_yaw: c(g.roll_to_yaw),
            yaw_to_pitch: c(g.yaw_to_pitch),
            thigh: c(g.thigh),
            shank: c(g.shank),
            ankle: c(g.ankle),
            roll_to_foot: g.roll_to_foot.cast(),
            signs: g.signs.map(nalgebra::convert::<f64, T>),
        }
    }
}

fn to_isometry(r: Matrix3<f64>, p: Vector3<f64>) -> Isometry3<f64> {
    iso(r, p)
}

/// Pose of `foot` in `base` (`X_BF`) after forward kinematics and link poses.
pub fn relative_pose<T: RealField + Copy>(
    data: &Data<T>,
    base: LinkId,
    foot: LinkId,
) -> Transform<T> {
    data.link_pose[base.0]
        .inverse()
        .compose(&data.link_pose[foot.0])
}

/// Options of [`newton_ik`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Stop when position error (m) and rotation error (rad) are below this.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Damping `lambda` of the least-squares step.
    pub damping: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 100,
            damping: 1e-6,
        }
    }
}

/// Newton (damped least squares) IK for any chain: moves the joints
/// between `base` and `foot` (the others stay as in `q`) so that the pose
/// of `foot` in `base` becomes `target` (`X_BF`). Each step solves
/// `(J J^T + lambda^2 I) y = e`, `dq = J^T y`, with the pose error `e`
/// (position error and rotation vector of `R_target R^T`, base axes) and the
/// chain's columns of the foot's Jacobian in base axes. Returns the new `q`
/// (nq) and the number of iterations.
pub fn newton_ik(
    model: &Model,
    data: &mut Data<f64>,
    q: &DVector<f64>,
    base: LinkId,
    foot: LinkId,
    target: &Transform<f64>,
    opts: &NewtonOptions,
) -> Result<(DVector<f64>, usize), IkError> {
    let chain = leg_chain(model, base, foot)?;
    let cols: Vec<usize> = chain.iter().filter_map(|j| model.v_index(*j)).collect();
    let mut q = q.clone();
    let mut jac = Matrix6xX::zeros(model.nv);
    let mut err_norm = f64::INFINITY;
    for it in 0..opts.max_iterations {
        forward_kinematics(model, data, &q);
        link_poses(model, data);
        let x = relative_pose(data, base, foot);
        let e_p = target.trans - x.trans;
        let e_r = rotation_log(&(target.rot * x.rot.transpose()));
        err_norm = e_p.norm().max(e_r.norm());
        if err_norm <= opts.tolerance {
            return Ok((q, it));
        }
        let j = chain_jacobian(model, data, base, foot, &cols, &mut jac);
        let e = DVector::from_iterator(6, e_p.iter().chain(e_r.iter()).copied());
        let jjt = &j * j.transpose() + DMatrix::identity(6, 6) * (opts.damping * opts.damping);
        let y = jjt.lu().solve(&e).ok_or(IkError::Singular)?;
        let dq = j.transpose() * y;
        let mut step = DVector::zeros(model.nv);
        for (c, &col) in cols.iter().enumerate() {
            step[col] = dq[c];
        }
        let mut next = q.clone();
        model.integrate(&q, &step, 1.0, &mut next);
        q = next;
    }
    Err(IkError::NotConverged {
        error: err_norm,
        iterations: opts.max_iterations,
    })
}

/// Jacobian (`6 x cols.len()`, rows: linear velocity of the foot origin and
/// angular velocity, both relative to the base and in base axes) of the
/// chain's velocity columns `cols`, after kinematics with link poses.
fn chain_jacobian(
    model: &Model,
    data: &Data<f64>,
    base: LinkId,
    foot: LinkId,
    cols: &[usize],
    jac: &mut Matrix6xX<f64>,
) -> DMatrix<f64> {
    // Chain joints are not ancestors of the base, so the foot's world
    // Jacobian columns are already relative to the base.
    frame_jacobian(model, data, foot, &Vector3::zeros(), jac);
    let r_bw = data.link_pose[base.0].rot.transpose();
    let mut j = DMatrix::zeros(6, cols.len());
    for (c, &col) in cols.iter().enumerate() {
        let lin = r_bw * jac.fixed_view::<3, 1>(0, col);
        let ang = r_bw * jac.fixed_view::<3, 1>(3, col);
        for r in 0..3 {
            j[(r, c)] = lin[r];
            j[(r + 3, c)] = ang[r];
        }
    }
    j
}

/// Velocity IK for the chain from `base` to `foot` of a [`Model`] at `q`
/// (nq): the least-squares (minimum-norm if redundant) rates of the chain's
/// joints that give the foot the velocity `v_rel` (m/s, foot origin) and
/// angular velocity `w_rel` (rad/s) relative to the base, base axes. Returns
/// a full `nv` vector, zero outside the chain.
pub fn chain_velocity_ik(
    model: &Model,
    data: &mut Data<f64>,
    q: &DVector<f64>,
    base: LinkId,
    foot: LinkId,
    v_rel: &Vector3<f64>,
    w_rel: &Vector3<f64>,
) -> Result<DVector<f64>, IkError> {
    let chain = leg_chain(model, base, foot)?;
    let cols: Vec<usize> = chain.iter().filter_map(|j| model.v_index(*j)).collect();
    forward_kinematics(model, data, q);
    link_poses(model, data);
    let mut jac = Matrix6xX::zeros(model.nv);
    let j = chain_jacobian(model, data, base, foot, &cols, &mut jac);
    let target = DVector::from_iterator(6, v_rel.iter().chain(w_rel.iter()).copied());
    let x = velocity_ik_least_squares(&j, &target, 1e-12)?;
    let mut out = DVector::zeros(model.nv);
    for (c, &col) in cols.iter().enumerate() {
        out[col] = x[c];
    }
    Ok(out)
}

/// Rotation vector of `r`, accurate near the identity (where the trace
/// formula loses half the digits): from the skew part `v` and the angle
/// `atan2(|v|, (tr r - 1) / 2)` up to a quarter turn, nalgebra's
/// `scaled_axis` beyond.
fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let c = (r.trace() - 1.0) * 0.5;
    let s = v.norm();
    if c < 0.0 {
        Rotation3::from_matrix_unchecked(*r).scaled_axis()
    } else if s > 1e-300 {
        v * (s.atan2(c) / s)
    } else {
        v
    }
}

/// Velocity IK for any chain: the least-squares (minimum-norm when
/// underdetermined) `qdot` with `J qdot = v` by SVD, `J` (`m x n`, any
/// frames, rows as `v`) and `v` (`m`). Singular values below `tol` times
/// the largest are dropped.
pub fn velocity_ik_least_squares(
    j: &DMatrix<f64>,
    v: &DVector<f64>,
    tol: f64,
) -> Result<DVector<f64>, IkError> {
    let svd = j.clone().svd(true, true);
    let smax = svd.singular_values.max();
    svd.solve(v, tol * smax).map_err(|_| IkError::Singular)
}

fn to_f64<T: RealField + Copy>(x: T) -> f64 {
    // Error figures only; a dual scalar reports its real part.
    nalgebra::try_convert::<T, f64>(x).unwrap_or(f64::NAN)
}
