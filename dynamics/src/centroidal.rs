//! Centroidal momentum, its matrix and its rate.
//!
//! The spatial momentum of body `i` is `I_i v_i` (spatial inertia times
//! spatial velocity, body coordinates); moved to world axes about the world
//! origin with `X_WB^*` and summed it gives the robot's momentum
//! `[l; k_O]`. About the centre of mass `c = sum m_i c_i / m`:
//!
//! ```text
//! l = sum m_i v_ci,        k_G = k_O - c x l.
//! ```
//!
//! The centroidal momentum matrix `A_G` (`6 x nv`, Orin and Goswami) maps
//! `v` to `h_G = [l; k_G] = A_G v`. Column `j` (joint of body `k`) is the
//! momentum of the subtree rooted at `k` moving with that joint's unit motion:
//! `I^C_k s_k` with `I^C_k` the world-frame composite inertia of the subtree
//! and `s_k` the joint's motion subspace in world coordinates, then shifted
//! to the CoM.
//!
//! The rate `dh_G/dt = A_G qdd + dA_G v` is the sum of the bodies' momentum
//! rates `X_WB^* (I_i a_i + v_i x* I_i v_i)`, shifted with `dk_G/dt = dk_O/dt
//! - c x dl/dt` (the term `dc/dt x l` vanishes since `l = m dc/dt`). It is
//! the net external wrench about the CoM apart from gravity: with ground
//! contacts only, `dl/dt = sum f + m g` and `dk_G/dt = sum n_G`, which
//! [`crate::stability::zmp_from_momentum_rate`] turns into the ZMP. At
//! `qdd = 0` the rate is the bias `dA_G v`.
//!
//! All vectors are in world axes (kg m/s and kg m²/s).

use nalgebra::{DMatrix, DVector, RealField, Vector3, Vector6};

use crate::kinematics::{forward_kinematics, forward_kinematics_acceleration};
use crate::model::{BodyJoint, Data, Model};
use crate::spatial::{Force, Inertia, Motion};

/// Centroidal quantities, world axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Centroidal<T: RealField + Copy> {
    /// Total mass (kg).
    pub mass: T,
    /// Centre of mass (m).
    pub com: Vector3<T>,
    /// Linear momentum `l` (kg m/s).
    pub linear: Vector3<T>,
    /// Angular momentum about the CoM `k_G` (kg m²/s).
    pub angular: Vector3<T>,
}

fn world_inertia<T: RealField + Copy>(data: &Data<T>, i: usize) -> Inertia<T> {
    data.x_world[i].act_inertia(&data.inertia[i])
}

fn mass_and_com<T: RealField + Copy>(data: &Data<T>, n: usize) -> (T, Vector3<T>) {
    let mut m = T::zero();
    let mut h = Vector3::zeros();
    for i in 0..n {
        let iw = world_inertia(data, i);
        m += iw.mass;
        h += iw.h;
    }
    let c = if m > T::zero() {
        h / m
    } else {
        Vector3::zeros()
    };
    (m, c)
}

/// Centroidal momentum at `q` (nq), `v` (nv) after running the velocity
/// forward pass (overwrites `data`'s poses and velocities).
pub fn centroidal_momentum<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
) -> Centroidal<T> {
    crate::kinematics::forward_kinematics_velocity(model, data, q, v);
    let n = model.bodies.len();
    let mut total = Force::zero();
    for i in 0..n {
        let f = data.inertia[i].apply(&data.v[i]);
        total += data.x_world[i].act_force(&f);
    }
    let (mass, com) = mass_and_com(data, n);
    Centroidal {
        mass,
        com,
        linear: total.lin,
        angular: total.ang - com.cross(&total.lin),
    }
}

/// Rate of the centroidal momentum for `q` (nq), `v` (nv), `qdd` (nv):
/// returns `(dl/dt, dk_G/dt)` (N, N m, world axes) and the [`Centroidal`]
/// state. Overwrites `data`'s kinematics.
pub fn centroidal_momentum_rate<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    qdd: &DVector<T>,
) -> (Vector3<T>, Vector3<T>, Centroidal<T>) {
    forward_kinematics_acceleration(model, data, q, v, qdd);
    let n = model.bodies.len();
    let mut momentum = Force::zero();
    let mut rate = Force::zero();
    for i in 0..n {
        let iv = data.inertia[i].apply(&data.v[i]);
        let ia = data.inertia[i].apply(&data.a[i]);
        let fi = ia + data.v[i].cross_force(&iv);
        rate += data.x_world[i].act_force(&fi);
        momentum += data.x_world[i].act_force(&iv);
    }
    let (mass, com) = mass_and_com(data, n);
    let state = Centroidal {
        mass,
        com,
        linear: momentum.lin,
        angular: momentum.ang - com.cross(&momentum.lin),
    };
    (rate.lin, rate.ang - com.cross(&rate.lin), state)
}

/// Centroidal momentum matrix `A_G` (`6 x nv`, rows `[l; k_G]`, world axes)
/// at `q` (nq): `h_G = A_G v`. Overwrites `data`'s poses.
pub fn centroidal_matrix<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
) -> DMatrix<T> {
    forward_kinematics(model, data, q);
    let n = model.bodies.len();
    // World-frame composite inertias, leaves to root.
    let mut comp: Vec<Inertia<T>> = (0..n).map(|i| world_inertia(data, i)).collect();
    for i in (0..n).rev() {
        if let Some(p) = model.bodies[i].parent {
            let c = comp[i];
            comp[p.0] += c;
        }
    }
    let (_, com) = mass_and_com(data, n);
    let mut a = DMatrix::zeros(6, model.nv);
    for (i, body) in model.bodies.iter().enumerate() {
        let x = data.x_world[i];
        let mut column = |col: usize, s: Motion<T>| {
            let f = comp[i].apply(&x.act_motion(&s));
            let k = f.ang - com.cross(&f.lin);
            let c = Vector6::new(f.lin.x, f.lin.y, f.lin.z, k.x, k.y, k.z);
            a.column_mut(col).copy_from(&c);
        };
        let axis = data.axis[i];
        match body.joint {
            BodyJoint::Fixed => {}
            BodyJoint::Revolute(_) => column(
                body.v_index,
                Motion {
                    lin: Vector3::zeros(),
                    ang: axis,
                },
            ),
            BodyJoint::Prismatic(_) => column(
                body.v_index,
                Motion {
                    lin: axis,
                    ang: Vector3::zeros(),
                },
            ),
            BodyJoint::Floating => {
                for d in 0..6 {
                    let mut e = Vector6::zeros();
                    e[d] = T::one();
                    column(body.v_index + d, Motion::from_vector(&e));
                }
            }
        }
    }
    a
}
