//! Forward kinematics: body and link poses, spatial velocities and
//! accelerations.
//!
//! For body `i` with parent `λ(i)`, joint placement `X_λJ` and joint
//! transform `X_J(q_i)`:
//! - pose: `X_λi = X_λJ X_J(q_i)`, `X_Wi = X_Wλ X_λi`;
//! - velocity (body coordinates): `v_i = X_iλ v_λ + S_i q̇_i`;
//! - acceleration: `a_i = X_iλ a_λ + S_i q̈_i + v_i × S_i q̇_i`
//!
//! (Featherstone 2008, eqs. 4.27–4.29 / RNEA forward pass). `S_i` in body
//! coordinates is `[0; a]` for a revolute joint with unit axis `a`, `[a; 0]`
//! for a prismatic one and the identity for a free joint (see
//! [`crate::model`] for the ordering `[linear; angular]`). These are the
//! kinematic quantities behind the paper's dynamics `M(q) q̈ + C(q, q̇) =
//! τ + J^T F` (eq. 1): every algorithm of the crate starts from them.
//!
//! A link `L` welded to body `B` at `X_BL` has `X_WL = X_WB X_BL`; its origin
//! moves with `v_L = v_B + ω_B × p_BL` (world-aligned after rotation by
//! `R_WB`).

use nalgebra::{DVector, Matrix3, RealField, Vector3};

use crate::model::{BodyJoint, Data, LinkId, Model};
use crate::spatial::{Motion, Transform, axis_angle, quat_to_matrix};

/// `X_J(q)` of body `b`'s joint: rotation about / translation along the axis,
/// or the free-joint pose `(R(ξ), p)`.
#[inline]
pub(crate) fn joint_transform<T: RealField + Copy>(
    joint: &BodyJoint,
    axis: &Vector3<T>,
    q: &DVector<T>,
    iq: usize,
) -> Transform<T> {
    match joint {
        BodyJoint::Fixed => Transform::identity(),
        BodyJoint::Revolute(_) => Transform::new(axis_angle(axis, q[iq]), Vector3::zeros()),
        BodyJoint::Prismatic(_) => Transform::new(Matrix3::identity(), axis * q[iq]),
        BodyJoint::Floating => Transform::new(
            quat_to_matrix(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]),
            Vector3::new(q[iq], q[iq + 1], q[iq + 2]),
        ),
    }
}

/// `X_λi(q) = X_λJ X_J(q_i)` for body `i`, with fast paths for revolute
/// joints about a coordinate axis (only two columns of the rotation change)
/// and for prismatic joints.
#[inline]
pub(crate) fn parent_transform<T: RealField + Copy>(
    model: &Model,
    data: &Data<T>,
    i: usize,
    q: &DVector<T>,
) -> Transform<T> {
    let b = &model.bodies[i];
    let p = &data.placement[i];
    match b.joint {
        BodyJoint::Revolute(_) => {
            let kind = data.axis_kind[i];
            if kind == AxisKind::General {
                return p.compose(&joint_transform(&b.joint, &data.axis[i], q, b.q_index));
            }
            let (s, c) = q[b.q_index].sin_cos();
            let s = if data.axis_negative[i] { -s } else { s };
            let r = &p.rot;
            let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
            let (n0, n1, n2) = match kind {
                AxisKind::X => (c0.into_owned(), c1 * c + c2 * s, c2 * c - c1 * s),
                AxisKind::Y => (c0 * c - c2 * s, c1.into_owned(), c0 * s + c2 * c),
                _ => (c0 * c + c1 * s, c1 * c - c0 * s, c2.into_owned()),
            };
            Transform::new(Matrix3::from_columns(&[n0, n1, n2]), p.trans)
        }
        BodyJoint::Prismatic(_) => {
            Transform::new(p.rot, p.trans + p.rot * (data.axis[i] * q[b.q_index]))
        }
        _ => p.compose(&joint_transform(&b.joint, &data.axis[i], q, b.q_index)),
    }
}

/// Which coordinate axis a joint axis is (sign kept separately).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AxisKind {
    /// ±x.
    X,
    /// ±y.
    Y,
    /// ±z.
    Z,
    /// Any other direction.
    General,
}

/// Classifies a unit axis: `(kind, negative)`.
pub(crate) fn classify_axis(a: &Vector3<f64>) -> (AxisKind, bool) {
    for (k, kind) in [AxisKind::X, AxisKind::Y, AxisKind::Z]
        .into_iter()
        .enumerate()
    {
        let others = (0..3).filter(|&j| j != k).all(|j| a[j] == 0.0);
        if others && a[k].abs() == 1.0 {
            return (kind, a[k] < 0.0);
        }
    }
    (AxisKind::General, false)
}

/// `S_i x` for the joint of a body: `x` is read from `x[iv..iv+nv_i]`.
#[inline]
pub(crate) fn joint_motion<T: RealField + Copy>(
    joint: &BodyJoint,
    axis: &Vector3<T>,
    x: &DVector<T>,
    iv: usize,
) -> Motion<T> {
    match joint {
        BodyJoint::Fixed => Motion::zero(),
        BodyJoint::Revolute(_) => Motion {
            lin: Vector3::zeros(),
            ang: axis * x[iv],
        },
        BodyJoint::Prismatic(_) => Motion {
            lin: axis * x[iv],
            ang: Vector3::zeros(),
        },
        BodyJoint::Floating => Motion {
            lin: Vector3::new(x[iv], x[iv + 1], x[iv + 2]),
            ang: Vector3::new(x[iv + 3], x[iv + 4], x[iv + 5]),
        },
    }
}

/// Body poses for configuration `q` (length nq). Writes `data.x_parent`
/// (`X_λi`) and `data.x_world` (`X_Wi`) for every body.
pub fn forward_kinematics<T: RealField + Copy>(model: &Model, data: &mut Data<T>, q: &DVector<T>) {
    forward_kinematics_masked(model, data, q, None);
}

/// [`forward_kinematics`] over the bodies with `need[i]` set (all without
/// a mask).
fn forward_kinematics_masked<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    need: Option<&[bool]>,
) {
    for (i, b) in model.bodies.iter().enumerate() {
        if need.is_some_and(|n| !n[i]) {
            continue;
        }
        let xp = parent_transform(model, data, i, q);
        data.x_parent[i] = xp;
        data.x_world[i] = match b.parent {
            Some(p) => data.x_world[p.0].compose(&xp),
            None => xp,
        };
    }
}

/// World poses of the URDF links `links` only (`data.link_pose[l] = X_WL`
/// for each `l` listed) for configuration `q`: [`forward_kinematics`] and
/// [`link_poses`] restricted to the bodies on the paths from the root to
/// those links. Every other entry of `data.x_parent`, `data.x_world` and
/// `data.link_pose` keeps its previous value. A foot of a humanoid needs
/// the base and one leg, a third of the bodies.
pub fn link_poses_of<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    links: &[LinkId],
) {
    forward_kinematics_masked(model, data, q, Some(&model.chain_mask(links)));
    for l in links {
        let link = &model.links[l.0];
        data.link_pose[l.0] = data.x_world[link.body.0].compose(&data.link_placement[l.0]);
    }
}

/// World poses of every URDF link (`data.link_pose[l] = X_WL`) from the body
/// poses of the last [`forward_kinematics`] call.
pub fn link_poses<T: RealField + Copy>(model: &Model, data: &mut Data<T>) {
    for (l, link) in model.links.iter().enumerate() {
        data.link_pose[l] = data.x_world[link.body.0].compose(&data.link_placement[l]);
    }
}

/// Body poses and spatial velocities (body coordinates, `data.v`) for `q`
/// (nq) and `v` (nv).
pub fn forward_kinematics_velocity<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
) {
    for (i, b) in model.bodies.iter().enumerate() {
        let xp = parent_transform(model, data, i, q);
        data.x_parent[i] = xp;
        let vj = joint_motion(&b.joint, &data.axis[i], v, b.v_index);
        match b.parent {
            Some(p) => {
                data.x_world[i] = data.x_world[p.0].compose(&xp);
                data.v[i] = xp.inv_act_motion(&data.v[p.0]) + vj;
            }
            None => {
                data.x_world[i] = xp;
                data.v[i] = vj;
            }
        }
    }
}

/// Body poses, velocities and spatial accelerations (body coordinates,
/// `data.a`, without gravity) for `q` (nq), `v` (nv) and `a = v̇` (nv).
pub fn forward_kinematics_acceleration<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    a: &DVector<T>,
) {
    for (i, b) in model.bodies.iter().enumerate() {
        let xp = parent_transform(model, data, i, q);
        data.x_parent[i] = xp;
        let vj = joint_motion(&b.joint, &data.axis[i], v, b.v_index);
        let aj = joint_motion(&b.joint, &data.axis[i], a, b.v_index);
        match b.parent {
            Some(p) => {
                data.x_world[i] = data.x_world[p.0].compose(&xp);
                let vi = xp.inv_act_motion(&data.v[p.0]) + vj;
                data.a[i] = xp.inv_act_motion(&data.a[p.0]) + aj + vi.cross_motion(&vj);
                data.v[i] = vi;
            }
            None => {
                data.x_world[i] = xp;
                data.v[i] = vj;
                data.a[i] = aj;
            }
        }
    }
}

/// World-frame velocity of a link after [`forward_kinematics_velocity`]:
/// returns `(v_WL, ω_WL)`, the world-frame linear velocity of the link
/// frame origin and the world-frame angular velocity.
pub fn link_velocity<T: RealField + Copy>(
    model: &Model,
    data: &Data<T>,
    link: LinkId,
) -> (Vector3<T>, Vector3<T>) {
    let b = model.links[link.0].body.0;
    let x = &data.x_world[b];
    let vb = &data.v[b];
    let p = data.link_placement[link.0].trans;
    (x.rot * (vb.lin + vb.ang.cross(&p)), x.rot * vb.ang)
}

/// Classical world-frame acceleration of a link after
/// [`forward_kinematics_acceleration`]: returns `(a_WL, α_WL)`, the second
/// time derivative of the link origin's world position and the world-frame
/// angular acceleration.
pub fn link_acceleration<T: RealField + Copy>(
    model: &Model,
    data: &Data<T>,
    link: LinkId,
) -> (Vector3<T>, Vector3<T>) {
    let b = model.links[link.0].body.0;
    let x = &data.x_world[b];
    let (vb, ab) = (&data.v[b], &data.a[b]);
    let p = data.link_placement[link.0].trans;
    // Spatial acceleration at the point, plus ω × v for the classical one.
    let v_p = vb.lin + vb.ang.cross(&p);
    let a_p = ab.lin + ab.ang.cross(&p) + vb.ang.cross(&v_p);
    (x.rot * a_p, x.rot * ab.ang)
}
