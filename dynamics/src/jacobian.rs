//! World-aligned frame Jacobians and their `J̇ v` terms.
//!
//! For a point `P` fixed on link `L` (offset `r` in the link frame) the
//! Jacobian `J_P(q)` (6 × nv, rows `[linear; angular]`, world-aligned
//! coordinates) gives `[ṗ_WP; ω_WL] = J_P v`. The column of axis `S_k` of an
//! ancestor body `k` is, with `(v_O, ω) = X_Wk S_k` (world twist at the
//! world origin), `[v_O + ω × p_WP; ω]`; columns of other bodies are zero.
//! `J̇_P v` is the classical acceleration of `P` and of the link's rotation
//! at `q̈ = 0`: `[p̈_WP; ω̇_WL] = J_P q̈ + J̇_P v`. These are the contact
//! Jacobians `J` of the paper's eq. (1) and of its contact constraints.

use nalgebra::{DVector, Matrix6xX, RealField, Vector3, Vector6};

use crate::kinematics::{joint_motion, parent_transform};
use crate::model::{BodyJoint, Data, LinkId, Model};
use crate::spatial::Motion;

/// World position of the point at `offset` (link frame) on `link`, from
/// the body poses in `data`.
pub fn point_position<T: RealField + Copy>(
    model: &Model,
    data: &Data<T>,
    link: LinkId,
    offset: &Vector3<T>,
) -> Vector3<T> {
    let l = &model.links[link.0];
    data.x_world[l.body.0].transform_point(&data.link_placement[link.0].transform_point(offset))
}

/// Frame Jacobian (see module docs) of the point at `offset` (link
/// frame) on `link`, from the body poses of the last kinematics call
/// (`forward_kinematics` or any algorithm that leaves `data.x_world`).
/// Writes every column of `jac` (6 × nv).
pub fn frame_jacobian<T: RealField + Copy>(
    model: &Model,
    data: &Data<T>,
    link: LinkId,
    offset: &Vector3<T>,
    jac: &mut Matrix6xX<T>,
) {
    jac.fill(T::zero());
    let p = point_position(model, data, link, offset);
    let mut body = Some(model.links[link.0].body);
    while let Some(k) = body {
        let b = &model.bodies[k.0];
        for c in 0..b.joint.nv() {
            let s = match b.joint {
                BodyJoint::Revolute(_) => Motion {
                    lin: Vector3::zeros(),
                    ang: data.axis[k.0],
                },
                BodyJoint::Prismatic(_) => Motion {
                    lin: data.axis[k.0],
                    ang: Vector3::zeros(),
                },
                _ => {
                    let mut e = Vector6::zeros();
                    e[c] = T::one();
                    Motion::from_vector(&e)
                }
            };
            let w = data.x_world[k.0].act_motion(&s);
            let lin = w.lin + w.ang.cross(&p);
            let col = b.v_index + c;
            for r in 0..3 {
                jac[(r, col)] = lin[r];
                jac[(r + 3, col)] = w.ang[r];
            }
        }
        body = b.parent;
    }
}

/// Body velocities (`data.v`) and accelerations at zero joint acceleration
/// and without gravity (`data.a`), the ingredients of `J̇ v`, for `q` (nq)
/// and `v` (nv).
pub fn bias_kinematics<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
) {
    bias_kinematics_masked(model, data, q, v, None);
}

/// [`bias_kinematics`] for the bodies on the paths from the root to
/// `links` only: enough for [`frame_jacobian`] and
/// [`frame_jacobian_dot_v`] of those links. The other bodies keep their
/// previous state.
pub fn bias_kinematics_of<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    links: &[LinkId],
) {
    bias_kinematics_masked(model, data, q, v, Some(&model.chain_mask(links)));
}

fn bias_kinematics_masked<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    need: Option<&[bool]>,
) {
    for (i, b) in model.bodies.iter().enumerate() {
        if need.is_some_and(|n| !n[i]) {
            continue;
        }
        let axis = data.axis[i];
        let xp = parent_transform(model, data, i, q);
        data.x_parent[i] = xp;
        let vj = joint_motion(&b.joint, &axis, v, b.v_index);
        match b.parent {
            Some(p) => {
                data.x_world[i] = data.x_world[p.0].compose(&xp);
                let vi = xp.inv_act_motion(&data.v[p.0]) + vj;
                data.a[i] = xp.inv_act_motion(&data.a[p.0]) + vi.cross_motion(&vj);
                data.v[i] = vi;
            }
            None => {
                data.x_world[i] = xp;
                data.v[i] = vj;
                data.a[i] = Motion::zero();
            }
        }
    }
}

/// `J̇_P v` (6-vector `[linear; angular]`, world-aligned) of the point at
/// `offset` on `link`, from the state left by [`bias_kinematics`].
pub fn frame_jacobian_dot_v<T: RealField + Copy>(
    model: &Model,
    data: &Data<T>,
    link: LinkId,
    offset: &Vector3<T>,
) -> Vector6<T> {
    let l = &model.links[link.0];
    let b = l.body.0;
    let r = data.link_placement[link.0].transform_point(offset);
    let (vb, ab) = (&data.v[b], &data.a[b]);
    let v_p = vb.lin + vb.ang.cross(&r);
    let a_p = ab.lin + ab.ang.cross(&r) + vb.ang.cross(&v_p);
    let rot = data.x_world[b].rot;
    let lin = rot * a_p;
    let ang = rot * ab.ang;
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}
