//! Composite-rigid-body algorithm: the joint-space mass matrix `M(q)` of
//! the paper's eq. (1).
//!
//! Composite inertias `I^c_i = I_i + Σ_children X_iC^* I^c_C X_Ci` (backward
//! pass); then for every body `i` and each of its joint axes `S_i`,
//! `F = I^c_i S_i`, `M_ii = S_i^T F`, and walking up the tree
//! `F ← X_λj^* F`, `M_λi = S_λ^T F` (Featherstone 2008, table 6.2).
//! `M` is symmetric positive definite when every moving joint carries mass.

use nalgebra::{DMatrix, DVector, RealField};

use crate::kinematics::parent_transform;
use crate::model::{BodyJoint, Data, Model};
use crate::spatial::{Force, Inertia};

/// `S^T f` for axis `k` of body `j`'s joint.
#[inline]
fn project<T: RealField + Copy>(
    joint: &BodyJoint,
    axis: &nalgebra::Vector3<T>,
    f: &Force<T>,
    k: usize,
) -> T {
    match joint {
        BodyJoint::Fixed => T::zero(),
        BodyJoint::Revolute(_) => axis.dot(&f.ang),
        BodyJoint::Prismatic(_) => axis.dot(&f.lin),
        BodyJoint::Floating => {
            if k < 3 {
                f.lin[k]
            } else {
                f.ang[k - 3]
            }
        }
    }
}

/// `I S_k` (a force) for axis `k` of a joint.
#[inline]
fn inertia_times_axis<T: RealField + Copy>(
    joint: &BodyJoint,
    axis: &nalgebra::Vector3<T>,
    i: &Inertia<T>,
    k: usize,
) -> Force<T> {
    let z = nalgebra::Vector3::zeros();
    let s = match joint {
        BodyJoint::Fixed => return Force::zero(),
        BodyJoint::Revolute(_) => crate::spatial::Motion { lin: z, ang: *axis },
        BodyJoint::Prismatic(_) => crate::spatial::Motion { lin: *axis, ang: z },
        BodyJoint::Floating => {
            let mut e = nalgebra::Vector6::zeros();
            e[k] = T::one();
            crate::spatial::Motion::from_vector(&e)
        }
    };
    i.apply(&s)
}

/// Joint-space mass matrix `M(q)` (nv × nv) at `q` (nq), both triangles
/// filled, with the joints' [`Model::armature`] on the diagonal, in
/// `data.mass_matrix`; also leaves body poses in `data.x_parent` and
/// `data.x_world`.
pub fn crba<'a, T: RealField + Copy>(
    model: &Model,
    data: &'a mut Data<T>,
    q: &DVector<T>,
) -> &'a DMatrix<T> {
    for (i, b) in model.bodies.iter().enumerate() {
        let xp = parent_transform(model, data, i, q);
        data.x_parent[i] = xp;
        data.x_world[i] = match b.parent {
            Some(p) => data.x_world[p.0].compose(&xp),
            None => xp,
        };
        data.composite[i] = data.inertia[i];
    }
    for (i, b) in model.bodies.iter().enumerate().rev() {
        if let Some(p) = b.parent {
            let moved = data.x_parent[i].act_inertia(&data.composite[i]);
            data.composite[p.0] += moved;
        }
    }
    for (i, b) in model.bodies.iter().enumerate() {
        for k in 0..b.joint.nv() {
            let col = b.v_index + k;
            let mut f = inertia_times_axis(&b.joint, &data.axis[i], &data.composite[i], k);
            for kk in 0..b.joint.nv() {
                data.mass_matrix[(b.v_index + kk, col)] = project(&b.joint, &data.axis[i], &f, kk);
            }
            let mut j = i;
            while let Some(p) = model.bodies[j].parent {
                f = data.x_parent[j].act_force(&f);
                j = p.0;
                let bj = &model.bodies[j];
                for kk in 0..bj.joint.nv() {
                    let val = project(&bj.joint, &data.axis[j], &f, kk);
                    data.mass_matrix[(bj.v_index + kk, col)] = val;
                    data.mass_matrix[(col, bj.v_index + kk)] = val;
                }
            }
        }
    }
    for (i, &arm) in model.armature.iter().enumerate() {
        if arm != 0.0 {
            let m = data.mass_matrix[(i, i)];
            data.mass_matrix[(i, i)] = m + nalgebra::convert::<f64, T>(arm);
        }
    }
    &data.mass_matrix
}
