//! Articulated-body algorithm: forward dynamics `q̈ = M(q)^{-1} (τ − C(q,
//! q̇) q̇ − G(q))` of the paper's eq. (1) in O(n) (Featherstone 2008,
//! table 7.1).
//!
//! Pass 1 (root to leaves): velocities `v_i`, bias accelerations
//! `c_i = v_i × S_i q̇_i`, `I^A_i = I_i`, `p^A_i = v_i ×* I_i v_i`.
//! Pass 2 (leaves to root): `U_i = I^A_i S_i`, `D_i = S_i^T U_i`,
//! `u_i = τ_i − S_i^T p^A_i`; the parent receives
//! `I^a = I^A_i − U_i D_i^{-1} U_i^T` and
//! `p^a = p^A_i + I^a c_i + U_i D_i^{-1} u_i`, both moved by `X_λi^*`.
//! Pass 3 (root to leaves, `a_0 = −g`): `a' = X_iλ a_λ + c_i`,
//! `q̈_i = D_i^{-1} (u_i − U_i^T a')`, `a_i = a' + S_i q̈_i`.
//! A free joint has `S = 1`, so `D = I^A` (6 × 6) and it passes `I^a = 0`
//! and `p^a = p^A + u = τ` to its parent.

use nalgebra::{DVector, Matrix6, RealField, Vector3, Vector6};

use crate::kinematics::{joint_motion, parent_transform};
use crate::model::{BodyJoint, Data, Model};
use crate::spatial::{Force, Motion};

/// Forward dynamics at `q` (nq), `v` (nv) with generalised forces `tau`
/// (nv) and gravity: the accelerations `q̈ = v̇` (nv) in `data.qdd`. Also
/// leaves body poses (`data.x_world`), velocities (`data.v`) and
/// accelerations including the `−g` offset (`data.a`). A free joint whose
/// articulated inertia is singular yields non-finite values.
pub fn aba<'a, T: RealField + Copy>(
    model: &Model,
    data: &'a mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    tau: &DVector<T>,
) -> &'a DVector<T> {
    let nb = model.bodies.len();
    for (i, b) in model.bodies.iter().enumerate() {
        let axis = data.axis[i];
        let xp = parent_transform(model, data, i, q);
        data.x_parent[i] = xp;
        let vj = joint_motion(&b.joint, &axis, v, b.v_index);
        let vi = match b.parent {
            Some(p) => {
                data.x_world[i] = data.x_world[p.0].compose(&xp);
                xp.inv_act_motion(&data.v[p.0]) + vj
            }
            None => {
                data.x_world[i] = xp;
                vj
            }
        };
        data.v[i] = vi;
        data.bias_acc[i] = vi.cross_motion(&vj);
        let inertia = data.inertia[i];
        data.art_inertia[i] = inertia.to_matrix6();
        data.art_bias[i] = vi.cross_force(&inertia.apply(&vi));
    }
    for i in (0..nb).rev() {
        let b = &model.bodies[i];
        let ia = data.art_inertia[i];
        let pa = data.art_bias[i];
        let (ia_pass, pa_pass) = match b.joint {
            BodyJoint::Fixed => continue,
            BodyJoint::Revolute(_) | BodyJoint::Prismatic(_) => {
                let axis = data.axis[i];
                let off = if matches!(b.joint, BodyJoint::Revolute(_)) {
                    3
                } else {
                    0
                };
                let mut u: Vector6<T> = Vector6::zeros();
                for r in 0..6 {
                    u[r] = ia[(r, off)] * axis.x
                        + ia[(r, off + 1)] * axis.y
                        + ia[(r, off + 2)] * axis.z;
                }
                let d = axis.x * u[off]
                    + axis.y * u[off + 1]
                    + axis.z * u[off + 2]
                    + nalgebra::convert::<f64, T>(model.armature[b.v_index]);
                let s_pa = if off == 3 {
                    axis.dot(&pa.ang)
                } else {
                    axis.dot(&pa.lin)
                };
                let us = tau[b.v_index] - s_pa;
                let dinv = T::one() / d;
                data.u_vec[i] = u;
                data.d_inv[i] = dinv;
                data.u_scalar[i] = us;
                if b.parent.is_none() {
                    continue;
                }
                let mut ia_a = ia;
                let c = data.bias_acc[i].to_vector();
                let mut pa_a = pa.to_vector() + u * (us * dinv);
                for col in 0..6 {
                    let uc = u[col] * dinv;
                    for r in 0..6 {
                        ia_a[(r, col)] -= u[r] * uc;
                    }
                }
                for col in 0..6 {
                    for r in 0..6 {
                        pa_a[r] += ia_a[(r, col)] * c[col];
                    }
                }
                (ia_a, Force::from_vector(&pa_a))
            }
            BodyJoint::Floating => {
                let mut u6 = Vector6::zeros();
                for k in 0..6 {
                    u6[k] = tau[b.v_index + k];
                }
                u6 -= pa.to_vector();
                data.d_inv6[i] = ia
                    .try_inverse()
                    .unwrap_or_else(|| Matrix6::from_element(T::zero() / T::zero()));
                data.u6[i] = u6;
                if b.parent.is_none() {
                    continue;
                }
                (Matrix6::zeros(), Force::from_vector(&(pa.to_vector() + u6)))
            }
        };
        let Some(p) = b.parent else { continue };
        let xp = data.x_parent[i];
        let moved = xp.act_matrix6(&ia_pass);
        data.art_inertia[p.0] += moved;
        let movedf = xp.act_force(&pa_pass);
        data.art_bias[p.0] += movedf;
    }
    let a0 = Motion {
        lin: -data.gravity,
        ang: Vector3::zeros(),
    };
    for (i, b) in model.bodies.iter().enumerate() {
        let xp = data.x_parent[i];
        let parent_a = match b.parent {
            Some(p) => data.a[p.0],
            None => a0,
        };
        let a_prime = xp.inv_act_motion(&parent_a) + data.bias_acc[i];
        data.a[i] = match b.joint {
            BodyJoint::Fixed => a_prime,
            BodyJoint::Revolute(_) | BodyJoint::Prismatic(_) => {
                let qdd =
                    data.d_inv[i] * (data.u_scalar[i] - data.u_vec[i].dot(&a_prime.to_vector()));
                data.qdd[b.v_index] = qdd;
                a_prime + joint_motion(&b.joint, &data.axis[i], &data.qdd, b.v_index)
            }
            BodyJoint::Floating => {
                let rhs = data.u6[i] - data.art_inertia[i] * a_prime.to_vector();
                let qdd = data.d_inv6[i] * rhs;
                for k in 0..6 {
                    data.qdd[b.v_index + k] = qdd[k];
                }
                a_prime + Motion::from_vector(&qdd)
            }
        };
    }
    &data.qdd
}
