//! Physical and algebraic identities on seeded random trees, each checked at
//! f64 and at dual scalars (`Dual64`, with a seeded direction in the
//! inputs, so that the identity must also hold for the derivative parts).

use humanoid_dynamics::centroidal::{centroidal_matrix, centroidal_momentum};
use humanoid_dynamics::contact::{Contact, ContactKind, contact_jacobian, contact_point};
use humanoid_dynamics::derivatives::rnea_derivatives;
use humanoid_dynamics::impact::impact;
use humanoid_dynamics::kinematics::forward_kinematics;
use humanoid_dynamics::{Data, LinkId, Model, RootJoint};
use humanoid_dynamics::{aba::aba, crba::crba, energy::kinetic_energy, rnea::rnea};
use nalgebra::{DMatrix, DVector, RealField, Vector3};
use num_dual::Dual64;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

mod random_tree;
use random_tree::random_model;

/// Values whose every part (real and derivative) is compared.
trait Parts: RealField + Copy {
    fn parts(self) -> [f64; 2];
    fn lift(x: f64, dx: f64) -> Self;
}

impl Parts for f64 {
    fn parts(self) -> [f64; 2] {
        [self, 0.0]
    }
    fn lift(x: f64, _: f64) -> Self {
        x
    }
}

impl Parts for Dual64 {
    fn parts(self) -> [f64; 2] {
        [self.re, self.eps]
    }
    fn lift(x: f64, dx: f64) -> Self {
        Dual64::new(x, dx)
    }
}

fn max_abs<T: Parts>(x: impl IntoIterator<Item = T>) -> f64 {
    x.into_iter()
        .flat_map(|v| v.parts())
        .fold(0.0, |m, p| m.max(p.abs()))
}

/// A random configuration (unit quaternion for a floating root) and a
/// random vector of length nv, at scalar T with derivative parts `dq`, `dv`.
fn random_state<T: Parts>(
    model: &Model,
    rng: &mut ChaCha8Rng,
) -> (DVector<T>, DVector<T>, DVector<T>) {
    let mut q = model.neutral::<f64>();
    for i in 0..model.nq {
        q[i] = rng.random_range(-1.0..1.0);
    }
    model.normalize(&mut q);
    let dq: DVector<f64> = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
    // A direction on the manifold: q(eps) = q (+) eps dq, so dq/deps = qdot(q, dq).
    let mut qdir = DVector::zeros(model.nq);
    model.qdot(&q, &dq, &mut qdir);
    let qt = DVector::from_fn(model.nq, |i, _| T::lift(q[i], qdir[i]));
    let v = DVector::from_fn(model.nv, |_, _| {
        T::lift(rng.random_range(-2.0..2.0), rng.random_range(-1.0..1.0))
    });
    let a = DVector::from_fn(model.nv, |_, _| {
        T::lift(rng.random_range(-2.0..2.0), rng.random_range(-1.0..1.0))
    });
    (qt, v, a)
}

const SEEDS: [u64; 6] = [1, 2, 3, 4, 5, 6];

fn for_models(mut check: impl FnMut(&Model, &mut ChaCha8Rng)) {
    for (k, seed) in SEEDS.iter().enumerate() {
        let root = match k % 3 {
            0 => RootJoint::Floating,
            1 => RootJoint::Fixed,
            _ => RootJoint::Planar,
        };
        let (model, mut rng) = random_model(*seed, 6 + 2 * k, root, [0.0, 0.0, -9.81]);
        check(&model, &mut rng);
    }
}

/// A relative error of one identity on one model, drawing from `rng`.
type Check = fn(&Model, &mut ChaCha8Rng) -> f64;

/// Asserts that `what`, the largest error of the identity over the models
/// at `f64` (`check64`) and at dual numbers (`check_dual`, the same check),
/// is below `tol` in both; prints both.
fn assert_identity(what: &str, check64: Check, check_dual: Check, tol: f64) {
    let (mut e64, mut ed) = (0.0f64, 0.0f64);
    for_models(|m, rng| {
        e64 = e64.max(check64(m, rng));
        ed = ed.max(check_dual(m, rng));
    });
    println!("{what}: rel {e64:e} (f64), {ed:e} (dual)");
    assert!(e64 < tol && ed < tol, "{e64} {ed}");
}

/// ABA(q, v, RNEA(q, v, qdd)) = qdd.
fn aba_inverts_rnea<T: Parts>(model: &Model, rng: &mut ChaCha8Rng) -> f64 {
    let (q, v, qdd) = random_state::<T>(model, rng);
    let mut data = Data::<T>::new(model);
    let tau = rnea(model, &mut data, &q, &v, &qdd).clone();
    let back = aba(model, &mut data, &q, &v, &tau).clone();
    max_abs((back - &qdd).iter().copied()) / max_abs(qdd.iter().copied())
}

#[test]
fn aba_of_rnea_is_identity_f64_and_dual() {
    assert_identity(
        "ABA(RNEA(qdd)) - qdd",
        aba_inverts_rnea::<f64>,
        aba_inverts_rnea::<Dual64>,
        1e-10,
    );
}

/// CRBA: symmetric, positive definite, and `M a = RNEA(q, 0, a) - RNEA(q, 0, 0)`.
fn crba_checks<T: Parts>(model: &Model, rng: &mut ChaCha8Rng) -> (f64, f64, f64) {
    let (q, _, a) = random_state::<T>(model, rng);
    let mut data = Data::<T>::new(model);
    let m = crba(model, &mut data, &q).clone();
    let asym = max_abs((&m - m.transpose()).iter().copied()) / max_abs(m.iter().copied());
    let m_re = m.map(|x| x.parts()[0]);
    let min_eig = m_re.clone().symmetric_eigen().eigenvalues.min();
    let zero = DVector::zeros(model.nv);
    let g = rnea(model, &mut data, &q, &zero, &zero).clone();
    let ma = rnea(model, &mut data, &q, &zero, &a).clone() - g;
    let lin = max_abs((&m * &a - ma).iter().copied()) / max_abs(m.iter().copied());
    (asym, min_eig, lin)
}

#[test]
fn crba_is_symmetric_positive_definite_f64_and_dual() {
    let (mut asym, mut min_eig, mut lin) = (0.0f64, f64::INFINITY, 0.0f64);
    for_models(|m, rng| {
        for r in [crba_checks::<f64>(m, rng), crba_checks::<Dual64>(m, rng)] {
            asym = asym.max(r.0);
            min_eig = min_eig.min(r.1);
            lin = lin.max(r.2);
        }
    });
    println!("CRBA asymmetry {asym:e}, min eigenvalue {min_eig:e}, |M a - ID(a)| {lin:e}");
    assert!(asym < 1e-14, "{asym}");
    assert!(min_eig > 0.0, "{min_eig}");
    assert!(lin < 1e-12, "{lin}");
}

/// M = d tau / d qdd by forward-mode AD through RNEA.
#[test]
fn mass_matrix_is_d_tau_d_qdd_by_ad() {
    let mut err = 0.0f64;
    for_models(|model, rng| {
        let (q, v, a) = random_state::<f64>(model, rng);
        let d = rnea_derivatives(model, &q, &v, &a);
        let mut data = Data::<f64>::new(model);
        let m = crba(model, &mut data, &q).clone();
        err = err.max((&d.d_du - &m).amax() / m.amax());
    });
    println!("|d tau/d qdd (AD) - CRBA| rel {err:e}");
    assert!(err < 1e-13, "{err}");
}

/// Kinetic energy = 1/2 v^T M v.
fn energy_check<T: Parts>(model: &Model, rng: &mut ChaCha8Rng) -> f64 {
    let (q, v, _) = random_state::<T>(model, rng);
    let mut data = Data::<T>::new(model);
    let ke = kinetic_energy(model, &mut data, &q, &v);
    let m = crba(model, &mut data, &q).clone();
    let quad = (v.transpose() * &m * &v)[(0, 0)] * nalgebra::convert::<f64, T>(0.5);
    max_abs([ke - quad]) / max_abs([ke])
}

#[test]
fn kinetic_energy_is_half_vmv_f64_and_dual() {
    assert_identity(
        "KE - v^T M v / 2",
        energy_check::<f64>,
        energy_check::<Dual64>,
        1e-13,
    );
}

/// h_G = A_G v (centroidal matrix against the direct momentum sum).
fn centroidal_matrix_check<T: Parts>(model: &Model, rng: &mut ChaCha8Rng) -> f64 {
    let (q, v, _) = random_state::<T>(model, rng);
    let mut data = Data::<T>::new(model);
    let h = centroidal_momentum(model, &mut data, &q, &v);
    let ag = centroidal_matrix(model, &mut data, &q);
    let hv = ag * &v;
    let direct = [
        h.linear.x,
        h.linear.y,
        h.linear.z,
        h.angular.x,
        h.angular.y,
        h.angular.z,
    ];
    let scale = max_abs(direct);
    max_abs((0..6).map(|i| hv[i] - direct[i])) / scale
}

#[test]
fn centroidal_matrix_maps_velocity_to_momentum_f64_and_dual() {
    assert_identity(
        "A_G v - h_G",
        centroidal_matrix_check::<f64>,
        centroidal_matrix_check::<Dual64>,
        1e-13,
    );
}

/// Free flight without gravity: RK4 on ABA for 5 ms (50 steps of 0.1 ms);
/// linear momentum and angular momentum about the CoM keep their values.
fn free_flight_drift<T: Parts>(model: &Model, rng: &mut ChaCha8Rng) -> f64 {
    let (q0, v0, _) = random_state::<T>(model, rng);
    let mut data = Data::<T>::new(model);
    let tau = DVector::zeros(model.nv);
    let h0 = centroidal_momentum(model, &mut data, &q0, &v0);
    let dt: T = nalgebra::convert(1e-4);
    let half: T = nalgebra::convert(0.5);
    let sixth: T = nalgebra::convert(1.0 / 6.0);
    let (mut q, mut v) = (q0.clone(), v0.clone());
    let mut tmp = q.clone();
    for _ in 0..50 {
        // RK4 on the tangent space: stage velocities k_v and accelerations k_a.
        let acc = |q: &DVector<T>, v: &DVector<T>, data: &mut Data<T>| {
            aba(model, data, q, v, &tau).clone()
        };
        let a1 = acc(&q, &v, &mut data);
        let v1 = v.clone();
        model.integrate(&q, &v1, dt * half, &mut tmp);
        let v2 = &v + &a1 * (dt * half);
        let a2 = acc(&tmp, &v2, &mut data);
        model.integrate(&q, &v2, dt * half, &mut tmp);
        let v3 = &v + &a2 * (dt * half);
        let a3 = acc(&tmp, &v3, &mut data);
        model.integrate(&q, &v3, dt, &mut tmp);
        let v4 = &v + &a3 * dt;
        let a4 = acc(&tmp, &v4, &mut data);
        let vbar = (&v1
            + &v2 * nalgebra::convert::<f64, T>(2.0)
            + &v3 * nalgebra::convert::<f64, T>(2.0)
            + &v4)
            * sixth;
        let abar = (&a1
            + &a2 * nalgebra::convert::<f64, T>(2.0)
            + &a3 * nalgebra::convert::<f64, T>(2.0)
            + &a4)
            * sixth;
        model.integrate(&q, &vbar, dt, &mut tmp);
        q.copy_from(&tmp);
        v += abar * dt;
    }
    let h1 = centroidal_momentum(model, &mut data, &q, &v);
    let dl = h1.linear - h0.linear;
    let dk = h1.angular - h0.angular;
    let scale = max_abs(h0.linear.iter().chain(h0.angular.iter()).copied());
    max_abs(dl.iter().chain(dk.iter()).copied()) / scale
}

#[test]
fn momentum_is_conserved_in_free_flight_f64_and_dual() {
    let (mut e64, mut ed) = (0.0f64, 0.0f64);
    for seed in [11u64, 12, 13] {
        let (model, mut rng) = random_model(seed, 7, RootJoint::Floating, [0.0, 0.0, 0.0]);
        e64 = e64.max(free_flight_drift::<f64>(&model, &mut rng));
        ed = ed.max(free_flight_drift::<Dual64>(&model, &mut rng));
    }
    println!("momentum drift over 5 ms of free flight: rel {e64:e} (f64), {ed:e} (dual)");
    // RK4 with 0.1 ms steps: the drift is integration error, not algebra.
    assert!(e64 < 1e-9 && ed < 1e-9, "{e64} {ed}");
}

/// Impact: the contact points stop, and the change of momentum about the
/// world origin equals the impulses' (`sum Lambda_lin`, `sum p_c x
/// Lambda_lin + Lambda_ang`).
fn impact_check<T: Parts>(model: &Model, rng: &mut ChaCha8Rng, contact: Contact) -> (f64, f64) {
    let (q, v, _) = random_state::<T>(model, rng);
    // One contact: a floating root makes its rows independent.
    let contacts = [contact];
    let mut data = Data::<T>::new(model);
    let r = impact(model, &mut data, &q, &v, &contacts).expect("independent contacts");
    let (jc, _) = contact_jacobian(model, &mut data, &q, &r.v_plus, &contacts);
    let stop = max_abs((&jc * &r.v_plus).iter().copied()) / max_abs(v.iter().copied());

    let h_minus = centroidal_momentum(model, &mut data, &q, &v);
    let h_plus = centroidal_momentum(model, &mut data, &q, &r.v_plus);
    // Momentum about the world origin: k_O = k_G + c x l.
    let k_o = |h: &humanoid_dynamics::centroidal::Centroidal<T>| h.angular + h.com.cross(&h.linear);
    let dl = h_plus.linear - h_minus.linear;
    let dk = k_o(&h_plus) - k_o(&h_minus);
    forward_kinematics(model, &mut data, &q);
    humanoid_dynamics::kinematics::link_poses(model, &mut data);
    let mut lin = Vector3::zeros();
    let mut ang = Vector3::zeros();
    let mut row = 0;
    for c in &contacts {
        let p = contact_point(model, &data, c);
        let rows = c.rows(model);
        let mut f = Vector3::zeros();
        let mut n = Vector3::zeros();
        for &k in rows {
            if k < 3 {
                f[k] = r.impulses[row];
            } else {
                n[k - 3] = r.impulses[row];
            }
            row += 1;
        }
        lin += f;
        ang += p.cross(&f) + n;
    }
    let scale = max_abs(dl.iter().chain(dk.iter()).copied());
    let bal = max_abs((dl - lin).iter().chain((dk - ang).iter()).copied()) / scale;
    (stop, bal)
}

#[test]
fn impact_stops_contacts_and_balances_momentum_f64_and_dual() {
    let (mut stop, mut bal) = (0.0f64, 0.0f64);
    for seed in [21u64, 22, 23, 24] {
        let (model, mut rng) = random_model(seed, 9, RootJoint::Floating, [0.0, 0.0, -9.81]);
        let n = model.links.len();
        let flat = Contact::new(
            LinkId(n - 1),
            Vector3::new(0.05, -0.02, 0.03),
            ContactKind::Flat,
        );
        let point = Contact::new(
            LinkId(n - 2),
            Vector3::new(0.0, 0.04, -0.05),
            ContactKind::Point,
        );
        for r in [
            impact_check::<f64>(&model, &mut rng, flat),
            impact_check::<Dual64>(&model, &mut rng, flat),
            impact_check::<f64>(&model, &mut rng, point),
            impact_check::<Dual64>(&model, &mut rng, point),
        ] {
            stop = stop.max(r.0);
            bal = bal.max(r.1);
        }
    }
    println!("after impact: contact velocity rel {stop:e}, momentum - impulse rel {bal:e}");
    assert!(stop < 1e-12 && bal < 1e-12, "{stop} {bal}");
}

/// The centroidal matrix's linear rows are the total mass times the CoM
/// Jacobian (a cross-check against com.rs).
#[test]
fn centroidal_linear_rows_are_mass_times_com_jacobian() {
    let mut err = 0.0f64;
    for_models(|model, rng| {
        let (q, _, _) = random_state::<f64>(model, rng);
        let mut data = Data::<f64>::new(model);
        let ag = centroidal_matrix(model, &mut data, &q);
        humanoid_dynamics::com::com_jacobian(model, &mut data, &q);
        let jc: DMatrix<f64> =
            DMatrix::from_fn(3, model.nv, |r, c| data.com_jacobian[(r, c)]) * model.total_mass;
        err = err.max((ag.rows(0, 3) - jc).amax());
    });
    println!("A_G linear rows - m J_com: {err:e}");
    assert!(err < 1e-12, "{err}");
}
