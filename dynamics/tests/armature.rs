//! Armature (reflected rotor inertia `G² J_rotor`, `Model::armature`): the
//! algorithms agree with each other and with the plain model plus the
//! diagonal term, on a floating-base humanoid leg pair.

use humanoid_dynamics::aba::aba;
use humanoid_dynamics::crba::crba;
use humanoid_dynamics::energy::kinetic_energy;
use humanoid_dynamics::rnea::{nonlinear_effects, rnea};
use humanoid_dynamics::{Data, Model, RootJoint};
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod robots;

fn alexander() -> Model {
    robots::robot("alexander_v1.lowerBodyOnly.urdf", RootJoint::Floating)
}

/// The model with armature `0.02 + 0.01 i` on its `i`-th revolute joint,
/// and the velocity indices that got one.
fn geared(plain: &Model) -> (Model, Vec<usize>) {
    let mut m = plain.clone();
    let names: Vec<String> = plain.joints.iter().map(|j| j.name.clone()).collect();
    let mut k = 0;
    for n in &names {
        if m.set_armature(n, 0.02 + 0.01 * k as f64) {
            k += 1;
        }
    }
    let idx: Vec<usize> = (0..m.nv).filter(|&i| m.armature[i] > 0.0).collect();
    assert_eq!(idx.len(), k);
    (m, idx)
}

fn state(m: &Model, seed: u64) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut q = m.neutral::<f64>();
    for i in 0..m.nq {
        q[i] += rng.random_range(-0.4..0.4);
    }
    m.normalize(&mut q);
    let v = DVector::from_fn(m.nv, |_, _| rng.random_range(-1.0..1.0));
    let a = DVector::from_fn(m.nv, |_, _| rng.random_range(-2.0..2.0));
    (q, v, a)
}

#[test]
fn set_armature_takes_free_joints_only() {
    let mut m = alexander();
    assert!(m.armature.iter().all(|&a| a == 0.0), "URDF gives none");
    assert_eq!(m.armature.len(), m.nv);
    assert!(!m.set_armature("no_such_joint", 0.1));
    let first = m
        .joints
        .iter()
        .find(|j| j.body.is_some())
        .map(|j| j.name.clone())
        .expect("a free joint");
    assert!(!m.set_armature(&first, -1.0));
    assert!(!m.set_armature(&first, f64::NAN));
    assert!(m.set_armature(&first, 0.1));
    assert_eq!(m.armature.iter().filter(|&&a| a == 0.1).count(), 1);
    // The floating base's six velocities never get one.
    assert!(m.armature[..6].iter().all(|&a| a == 0.0));
}

#[test]
fn armature_adds_to_the_mass_matrix_diagonal_and_to_rnea() {
    let plain = alexander();
    let (arm, idx) = geared(&plain);
    assert!(idx.len() >= 10);
    let (mut dp, mut da) = (Data::<f64>::new(&plain), Data::<f64>::new(&arm));
    for seed in 0..4 {
        let (q, v, a) = state(&plain, seed);
        let mp = crba(&plain, &mut dp, &q).clone();
        let ma = crba(&arm, &mut da, &q).clone();
        let mut diff = &ma - &mp;
        for &i in &idx {
            assert!((diff[(i, i)] - arm.armature[i]).abs() < 1e-12);
            diff[(i, i)] = 0.0;
        }
        assert!(diff.amax() < 1e-12, "only the diagonal changes");

        // RNEA: τ = M a + h, and the armature part is diag(armature) a.
        let tau = rnea(&arm, &mut da, &q, &v, &a).clone();
        let h = nonlinear_effects(&arm, &mut da, &q, &v).clone();
        let err = (&ma * &a + &h - &tau).amax();
        assert!(err < 1e-10 * (1.0 + tau.amax()), "rnea vs M a + h: {err}");
        let tau_p = rnea(&plain, &mut dp, &q, &v, &a).clone();
        for i in 0..plain.nv {
            let want = tau_p[i] + arm.armature[i] * a[i];
            assert!((tau[i] - want).abs() < 1e-10, "joint {i}");
        }

        // ABA inverts RNEA with the armature in its articulated inertias.
        let qdd = aba(&arm, &mut da, &q, &v, &tau).clone();
        let err = (&qdd - &a).amax();
        assert!(err < 1e-9, "aba(rnea(a)) - a: {err}");

        // Kinetic energy is ½ vᵀ M v, rotors included.
        let e = kinetic_energy(&arm, &mut da, &q, &v);
        let want = 0.5 * v.dot(&(&ma * &v));
        assert!((e - want).abs() < 1e-10 * (1.0 + want), "{e} vs {want}");
    }
}
