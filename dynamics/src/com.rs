//! Centre of mass and its Jacobian.
//!
//! `c = (1/m) Σ_i (R_Wi h_i + m_i p_Wi)` (world). The Jacobian column of
//! joint axis `S_k` of body `k` is `(1/m) (m_sub v_O + ω × Σ_sub m_l c_l)`
//! where `(v_O, ω)` is the axis' world twist at the world origin and the
//! sums run over the subtree of `k`, so one backward pass of subtree masses
//! and first moments gives every column: `ċ = J_c(q) v`. (The paper's ZMP
//! and stability constraints, eq. 3, start from `c` and its derivatives.)

use nalgebra::{DVector, RealField, Vector3, Vector6};

use crate::kinematics::forward_kinematics;
use crate::model::{BodyJoint, Data, Model};
use crate::spatial::Motion;

/// Centre of mass of all links at `q` (nq), world coordinates, in
/// `data.com`; returns it.
pub fn center_of_mass<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
) -> Vector3<T> {
    forward_kinematics(model, data, q);
    com_from_poses(model, data)
}

/// Centre of mass of the links that move relative to the world (for a
/// fixed root, the links welded to the world are left out, as when the
/// root link *is* the world; otherwise equal to [`center_of_mass`]), world
/// coordinates. Returns it and leaves `data.com` at the all-links value.
pub fn moving_center_of_mass<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
) -> Vector3<T> {
    let all = center_of_mass(model, data, q);
    let fixed: Vec<usize> = (0..model.bodies.len())
        .filter(|&i| model.bodies[i].joint == BodyJoint::Fixed)
        .collect();
    if fixed.is_empty() {
        return all;
    }
    let (mut m, mut h) = (T::zero(), Vector3::zeros());
    for (i, b) in model.bodies.iter().enumerate() {
        if b.parent.is_none() {
            m += data.sub_mass[i];
            h += data.sub_moment[i];
        }
    }
    for i in fixed {
        let x = &data.x_world[i];
        let inertia = &data.inertia[i];
        m -= inertia.mass;
        h -= x.rot * inertia.h + x.trans * inertia.mass;
    }
    h / m
}

/// Centre of mass from the body poses already in `data`; fills the subtree
/// masses and moments, writes and returns `data.com`.
pub(crate) fn com_from_poses<T: RealField + Copy>(model: &Model, data: &mut Data<T>) -> Vector3<T> {
    for i in 0..model.bodies.len() {
        let x = &data.x_world[i];
        let inertia = &data.inertia[i];
        data.sub_mass[i] = inertia.mass;
        data.sub_moment[i] = x.rot * inertia.h + x.trans * inertia.mass;
    }
    for (i, b) in model.bodies.iter().enumerate().rev() {
        if let Some(p) = b.parent {
            let (m, h) = (data.sub_mass[i], data.sub_moment[i]);
            data.sub_mass[p.0] += m;
            data.sub_moment[p.0] += h;
        }
    }
    let total: T = (0..model.bodies.len())
        .filter(|&i| model.bodies[i].parent.is_none())
        .fold(T::zero(), |s, i| s + data.sub_mass[i]);
    let moment = (0..model.bodies.len())
        .filter(|&i| model.bodies[i].parent.is_none())
        .fold(Vector3::zeros(), |s, i| s + data.sub_moment[i]);
    data.com = moment / total;
    data.com
}

/// Centre of mass (`data.com`) and its Jacobian `J_c` (3 × nv, world,
/// `data.com_jacobian`) at `q` (nq).
pub fn com_jacobian<T: RealField + Copy>(model: &Model, data: &mut Data<T>, q: &DVector<T>) {
    forward_kinematics(model, data, q);
    com_from_poses(model, data);
    let total = model
        .bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| b.parent.is_none())
        .fold(T::zero(), |s, (i, _)| s + data.sub_mass[i]);
    for (i, b) in model.bodies.iter().enumerate() {
        for k in 0..b.joint.nv() {
            let s = match b.joint {
                BodyJoint::Revolute(_) => Motion {
                    lin: Vector3::zeros(),
                    ang: data.axis[i],
                },
                BodyJoint::Prismatic(_) => Motion {
                    lin: data.axis[i],
                    ang: Vector3::zeros(),
                },
                _ => {
                    let mut e = Vector6::zeros();
                    e[k] = T::one();
                    Motion::from_vector(&e)
                }
            };
            let w = data.x_world[i].act_motion(&s);
            let col = (w.lin * data.sub_mass[i] + w.ang.cross(&data.sub_moment[i])) / total;
            data.com_jacobian.set_column(b.v_index + k, &col);
        }
    }
}
