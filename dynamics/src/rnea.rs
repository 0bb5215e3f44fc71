//! Recursive Newton–Euler inverse dynamics, nonlinear effects and gravity
//! torques.
//!
//! Solves the paper's equation of motion (eq. 1, without contact forces)
//! `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` for `τ` in O(n) (Featherstone 2008,
//! table 5.1): forward pass `a_i = X_iλ a_λ + S_i q̈_i + v_i × S_i q̇_i`
//! with `a_0 = −g` (gravity as a fictitious base acceleration), body forces
//! `f_i = I_i a_i + v_i ×* I_i v_i`, backward pass `τ_i = S_i^T f_i`,
//! `f_λ += X_λi^* f_i`.

use nalgebra::{DVector, RealField};

use crate::kinematics::{joint_motion, parent_transform};
use crate::model::{BodyJoint, Data, Model};
use crate::spatial::{Force, Motion};

/// `S_i^T f` written into `tau[iv..iv+nv_i]`.
#[inline]
pub(crate) fn joint_force_project<T: RealField + Copy>(
    joint: &BodyJoint,
    axis: &nalgebra::Vector3<T>,
    f: &Force<T>,
    tau: &mut DVector<T>,
    iv: usize,
) {
    match joint {
        BodyJoint::Fixed => {}
        BodyJoint::Revolute(_) => tau[iv] = axis.dot(&f.ang),
        BodyJoint::Prismatic(_) => tau[iv] = axis.dot(&f.lin),
        BodyJoint::Floating => {
            for k in 0..3 {
                tau[iv + k] = f.lin[k];
                tau[iv + 3 + k] = f.ang[k];
            }
        }
    }
}

/// Inverse dynamics: the generalised forces `τ` (nv) that give
/// accelerations `a = v̇` (nv) at `q` (nq), `v` (nv), with gravity. Result in
/// `data.tau`; also leaves body poses in `data.x_world`, velocities in
/// `data.v`, accelerations (including the `−g` offset) in `data.a` and joint
/// forces (body coordinates) in `data.f`.
pub fn rnea<'a, T: RealField + Copy>(
    model: &Model,
    data: &'a mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    a: &DVector<T>,
) -> &'a DVector<T> {
    rnea_impl(model, data, q, Some(v), Some(a), true)
}

/// Nonlinear effects `C(q, v) v + G(q)` (nv) = `rnea(q, v, 0)`, in `data.tau`.
pub fn nonlinear_effects<'a, T: RealField + Copy>(
    model: &Model,
    data: &'a mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
) -> &'a DVector<T> {
    rnea_impl(model, data, q, Some(v), None, true)
}

/// Gravity torques `G(q)` (nv) = `rnea(q, 0, 0)`, in `data.tau`.
pub fn gravity_torques<'a, T: RealField + Copy>(
    model: &Model,
    data: &'a mut Data<T>,
    q: &DVector<T>,
) -> &'a DVector<T> {
    rnea_impl(model, data, q, None, None, true)
}

/// Coriolis and centrifugal terms `C(q, v) v` (nv), without gravity, in
/// `data.tau`.
pub fn coriolis_torques<'a, T: RealField + Copy>(
    model: &Model,
    data: &'a mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
) -> &'a DVector<T> {
    rnea_impl(model, data, q, Some(v), None, false)
}

fn rnea_impl<'a, T: RealField + Copy>(
    model: &Model,
    data: &'a mut Data<T>,
    q: &DVector<T>,
    v: Option<&DVector<T>>,
    a: Option<&DVector<T>>,
    gravity: bool,
) -> &'a DVector<T> {
    let a0 = Motion {
        lin: if gravity {
            -data.gravity
        } else {
            nalgebra::Vector3::zeros()
        },
        ang: nalgebra::Vector3::zeros(),
    };
    for (i, b) in model.bodies.iter().enumerate() {
        let axis = data.axis[i];
        let xp = parent_transform(model, data, i, q);
        data.x_parent[i] = xp;
        let vj = match v {
            Some(v) => joint_motion(&b.joint, &axis, v, b.v_index),
            None => Motion::zero(),
        };
        let aj = match a {
            Some(a) => joint_motion(&b.joint, &axis, a, b.v_index),
            None => Motion::zero(),
        };
        let (vi, ai) = match b.parent {
            Some(p) => {
                data.x_world[i] = data.x_world[p.0].compose(&xp);
                let vi = xp.inv_act_motion(&data.v[p.0]) + vj;
                (
                    vi,
                    xp.inv_act_motion(&data.a[p.0]) + aj + vi.cross_motion(&vj),
                )
            }
            None => {
                data.x_world[i] = xp;
                (vj, xp.inv_act_motion(&a0) + aj)
            }
        };
        let inertia = &data.inertia[i];
        data.f[i] = inertia.apply(&ai) + vi.cross_force(&inertia.apply(&vi));
        data.v[i] = vi;
        data.a[i] = ai;
    }
    for (i, b) in model.bodies.iter().enumerate().rev() {
        let fi = data.f[i];
        joint_force_project(&b.joint, &data.axis[i], &fi, &mut data.tau, b.v_index);
        if let Some(p) = b.parent {
            let fp = data.x_parent[i].act_force(&fi);
            data.f[p.0] += fp;
        }
    }
    // The rotors' inertia (Model::armature) acts on the joint accelerations.
    if let Some(a) = a {
        for (i, &arm) in model.armature.iter().enumerate() {
            if arm != 0.0 {
                let t = data.tau[i];
                data.tau[i] = t + nalgebra::convert::<f64, T>(arm) * a[i];
            }
        }
    }
    &data.tau
}
