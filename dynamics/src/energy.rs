//! Kinetic and potential energy.
//!
//! `T = ½ Σ_i v_i^T I_i v_i = ½ v^T M(q) v` (body twists `v_i` in body
//! coordinates) and `V = −m g · c` with total mass `m` and centre of mass
//! `c` (world), so that `∂V/∂q` is the gravity term `G(q)` of the paper's
//! eq. (1) and `T + V` is conserved without actuation.

use nalgebra::{DVector, RealField, Vector3};

use crate::kinematics::{forward_kinematics, forward_kinematics_velocity};
use crate::model::{Data, Model};

/// Kinetic energy (J) at `q` (nq), `v` (nv); leaves poses and velocities
/// in `data`.
pub fn kinetic_energy<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
) -> T {
    forward_kinematics_velocity(model, data, q, v);
    let half: T = nalgebra::convert(0.5);
    let mut e = T::zero();
    for i in 0..model.bodies.len() {
        e += data.v[i].dot(&data.inertia[i].apply(&data.v[i]));
    }
    // The rotors (Model::armature) spin with their joints.
    for (i, &arm) in model.armature.iter().enumerate() {
        if arm != 0.0 {
            e += nalgebra::convert::<f64, T>(arm) * v[i] * v[i];
        }
    }
    e * half
}

/// Potential energy `−m g · c` (J) at `q` (nq); leaves poses in `data`.
pub fn potential_energy<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
) -> T {
    forward_kinematics(model, data, q);
    let mut moment = Vector3::zeros();
    for i in 0..model.bodies.len() {
        let x = &data.x_world[i];
        let inertia = &data.inertia[i];
        moment += x.rot * inertia.h + x.trans * inertia.mass;
    }
    -data.gravity.dot(&moment)
}
