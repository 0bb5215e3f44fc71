//! Core algorithms against automatic differentiation and against each
//! other, at `f64` and at `num-dual` scalars, on the shipped robots.

use humanoid_dynamics::jacobian::{
    bias_kinematics, frame_jacobian, frame_jacobian_dot_v, point_position,
};
use humanoid_dynamics::{Data, Model, ModelOptions, RootJoint, aba, com, crba, kinematics, rnea};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Vector3};
use num_dual::{Dual64, DualSVec64};
use rand::{Rng, SeedableRng};

mod robots;
use robots::robot;

fn random_state(model: &Model, seed: u64) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut q = model.neutral::<f64>();
    for k in 0..model.nq {
        q[k] = rng.random_range(-1.0..1.0);
    }
    if model.root == RootJoint::Floating {
        model.normalize(&mut q);
    }
    let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
    let w = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
    (q, v, w)
}

/// Kinematics data of `model` with the link poses at `q`.
fn posed(model: &Model, q: &DVector<f64>) -> Data<f64> {
    let mut data = Data::<f64>::new(model);
    kinematics::forward_kinematics(model, &mut data, q);
    kinematics::link_poses(model, &mut data);
    data
}

fn dual(x: &DVector<f64>) -> DVector<Dual64> {
    x.map(Dual64::from_re)
}

/// `q ⊕ t e_k` with a dual `t` (derivative 1): the configuration whose
/// derivative is the tangent direction `k`.
fn perturbed(model: &Model, q: &DVector<f64>, k: usize) -> DVector<Dual64> {
    let mut dir = DVector::from_element(model.nv, Dual64::from_re(0.0));
    dir[k] = Dual64::from_re(1.0);
    let mut out = dual(q);
    model.integrate(&dual(q), &dir, Dual64::from_re(0.0).derivative(), &mut out);
    out
}

/// Angular velocity from `Ṙ` (derivative parts) and `R`: `vee(Ṙ R^T)`.
fn omega(r: &Matrix3<Dual64>) -> Vector3<f64> {
    let re = r.map(|x| x.re);
    let d = r.map(|x| x.eps);
    let w = d * re.transpose();
    Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
}

fn check_jacobians(model: &Model, seed: u64) {
    let (q, v, _) = random_state(model, seed);
    let mut data = Data::<f64>::new(model);
    let mut dd = Data::<Dual64>::new(model);
    let offset = Vector3::new(0.03, -0.02, 0.05);
    let offset_d = offset.map(Dual64::from_re);
    kinematics::forward_kinematics(model, &mut data, &q);
    com::com_jacobian(model, &mut data, &q);
    let jc = data.com_jacobian.clone();
    let mut jac = Matrix6xX::zeros(model.nv);
    for (l, link) in model.links.iter().enumerate() {
        kinematics::forward_kinematics(model, &mut data, &q);
        frame_jacobian(
            model,
            &data,
            humanoid_dynamics::LinkId(l),
            &offset,
            &mut jac,
        );
        for k in 0..model.nv {
            let qd = perturbed(model, &q, k);
            kinematics::forward_kinematics(model, &mut dd, &qd);
            kinematics::link_poses(model, &mut dd);
            let p = point_position(model, &dd, humanoid_dynamics::LinkId(l), &offset_d);
            let w = omega(&dd.link_pose[l].rot);
            for r in 0..3 {
                assert!(
                    (jac[(r, k)] - p[r].eps).abs() < 1e-12,
                    "{} lin {r} col {k}",
                    link.name
                );
                assert!(
                    (jac[(r + 3, k)] - w[r]).abs() < 1e-12,
                    "{} ang {r} col {k}",
                    link.name
                );
            }
            if l == 0 {
                let c = com::center_of_mass(model, &mut dd, &qd);
                for r in 0..3 {
                    assert!((jc[(r, k)] - c[r].eps).abs() < 1e-12, "com {r} col {k}");
                }
            }
        }
    }
    // J̇ v = d/dt (J(q(t)) v) along q(t) = q ⊕ t v (zero acceleration).
    let mut qt = dual(&q);
    model.integrate(
        &dual(&q),
        &dual(&v),
        Dual64::from_re(0.0).derivative(),
        &mut qt,
    );
    let vd = dual(&v);
    let mut jd = Matrix6xX::zeros(model.nv);
    bias_kinematics(model, &mut data, &q, &v);
    for l in 0..model.links.len() {
        let id = humanoid_dynamics::LinkId(l);
        let want = frame_jacobian_dot_v(model, &data, id, &offset);
        kinematics::forward_kinematics(model, &mut dd, &qt);
        frame_jacobian(model, &dd, id, &offset_d, &mut jd);
        let jv = &jd * &vd;
        for r in 0..6 {
            assert!(
                (want[r] - jv[r].eps).abs() < 1e-11,
                "{}: J̇v[{r}] {} vs {}",
                model.links[l].name,
                want[r],
                jv[r].eps
            );
        }
    }
}

#[test]
fn jacobians_match_automatic_differentiation() {
    check_jacobians(&robot("bolt.urdf", RootJoint::Floating), 1);
    check_jacobians(&robot("ur5_robot.urdf", RootJoint::Fixed), 2);
    check_jacobians(&robot("bolt.urdf", RootJoint::Planar), 3);
}

/// `M q̈ + nle = τ` and `ABA(τ) = q̈` at a generic scalar; `parts` lists a
/// scalar's value and derivative parts, and every part must satisfy the
/// identities.
fn check_dynamics<T: nalgebra::RealField + Copy>(
    model: &Model,
    seed: u64,
    lift: impl Fn(f64) -> T,
    parts: impl Fn(T) -> Vec<f64>,
) {
    let (q, v, a) = random_state(model, seed);
    let (q, v, a) = (q.map(&lift), v.map(&lift), a.map(&lift));
    let mut data = Data::<T>::new(model);
    let tau = rnea::rnea(model, &mut data, &q, &v, &a).clone();
    let m: DMatrix<T> = crba::crba(model, &mut data, &q).clone();
    let nle = rnea::nonlinear_effects(model, &mut data, &q, &v).clone();
    let resid = &m * &a + nle - &tau;
    let qdd = aba::aba(model, &mut data, &q, &v, &tau).clone();
    let scale = tau
        .iter()
        .flat_map(|&t| parts(t))
        .fold(1.0f64, |m, x| m.max(x.abs()));
    for k in 0..model.nv {
        for (i, x) in parts(resid[k]).into_iter().enumerate() {
            assert!(
                x.abs() < 1e-11 * scale,
                "{}: M a + h != τ at {k} part {i}: {x}",
                model.name
            );
        }
        for (i, (x, y)) in parts(qdd[k]).into_iter().zip(parts(a[k])).enumerate() {
            assert!(
                (x - y).abs() < 1e-8,
                "{}: ABA(RNEA(a)) != a at {k} part {i}",
                model.name
            );
        }
        for r in 0..model.nv {
            let d = parts(m[(r, k)] - m[(k, r)]);
            assert!(d.iter().all(|x| x.abs() < 1e-12), "M not symmetric");
        }
    }
}

#[test]
fn dynamics_are_consistent_at_every_scalar() {
    for (file, root) in [
        ("bolt.urdf", RootJoint::Floating),
        ("bolt.urdf", RootJoint::Planar),
        ("ur5_robot.urdf", RootJoint::Fixed),
        ("human.urdf", RootJoint::Floating),
    ] {
        let model = robot(file, root);
        check_dynamics(&model, 5, |x| x, |x| vec![x]);
        check_dynamics(
            &model,
            6,
            |x| Dual64::from_re(x).derivative(),
            |x| vec![x.re, x.eps],
        );
        check_dynamics(
            &model,
            7,
            |x| DualSVec64::<3>::from_re(x).derivative(1),
            |x| {
                let mut p = vec![x.re];
                p.extend(
                    x.eps
                        .unwrap_generic(nalgebra::Const::<3>, nalgebra::U1)
                        .iter(),
                );
                p
            },
        );
    }
}

#[test]
fn aba_derivative_by_dual_matches_finite_differences() {
    let model = robot("bolt.urdf", RootJoint::Floating);
    let (q, v, tau) = random_state(&model, 9);
    let mut d = Data::<Dual64>::new(&model);
    let mut f = Data::<f64>::new(&model);
    for k in 0..model.nv {
        let qd = perturbed(&model, &q, k);
        let ad = aba::aba(&model, &mut d, &qd, &dual(&v), &dual(&tau)).map(|x| x.eps);
        let h = 1e-6;
        let mut e = DVector::zeros(model.nv);
        e[k] = h;
        let (mut qp, mut qm) = (q.clone(), q.clone());
        model.integrate(&q, &e, 1.0, &mut qp);
        model.integrate(&q, &e, -1.0, &mut qm);
        let ap = aba::aba(&model, &mut f, &qp, &v, &tau).clone();
        let am = aba::aba(&model, &mut f, &qm, &v, &tau).clone();
        let fd = (ap - am) / (2.0 * h);
        let err = (&fd - &ad).amax() / (1.0 + ad.amax());
        assert!(err < 1e-6, "direction {k}: {err}");
    }
}

#[test]
fn planar_root_restricts_the_floating_model() {
    let fl = robot("bolt.urdf", RootJoint::Floating);
    let pl = robot("bolt.urdf", RootJoint::Planar);
    let (qp, _, _) = random_state(&pl, 11);
    let (x, z, th) = (qp[0], qp[1], qp[2]);
    let mut qf = fl.neutral::<f64>();
    let r = Matrix3::new(
        th.cos(),
        0.0,
        th.sin(),
        0.0,
        1.0,
        0.0,
        -th.sin(),
        0.0,
        th.cos(),
    );
    fl.set_floating_root(&mut qf, &Vector3::new(x, 0.0, z), &r);
    for k in 3..pl.nq {
        qf[k + 4] = qp[k];
    }
    let (mut dp, mut df) = (posed(&pl, &qp), posed(&fl, &qf));
    for l in 0..pl.links.len() {
        assert!((dp.link_pose[l].trans - df.link_pose[l].trans).norm() < 1e-14);
        assert!((dp.link_pose[l].rot - df.link_pose[l].rot).norm() < 1e-14);
    }
    // M_planar = B^T M_floating B, with B mapping planar rates to floating
    // velocities: ν = R^T (ẋ, 0, ż), ω = (0, θ̇, 0).
    let mut b = DMatrix::zeros(fl.nv, pl.nv);
    let rt = r.transpose();
    for c in 0..3 {
        b[(c, 0)] = rt[(c, 0)];
        b[(c, 1)] = rt[(c, 2)];
    }
    b[(4, 2)] = 1.0;
    for k in 3..pl.nv {
        b[(k + 3, k)] = 1.0;
    }
    let mp = crba::crba(&pl, &mut dp, &qp).clone();
    let mf = crba::crba(&fl, &mut df, &qf).clone();
    let restricted = b.transpose() * mf * &b;
    assert!((mp - restricted).amax() < 1e-12);
}

#[test]
fn held_joint_equals_free_joint_at_that_value() {
    let free = robots::load("human.urdf", &ModelOptions::default());
    let names = free.moving_joint_names();
    let held_names: Vec<String> = names.iter().take(3).map(|s| s.to_string()).collect();
    let held = ModelOptions {
        held: held_names.iter().map(|n| (n.clone(), 0.4)).collect(),
        ..ModelOptions::default()
    };
    let hm = robots::load("human.urdf", &held);
    assert_eq!(hm.nv, free.nv - 3);
    let (qh, _, _) = random_state(&hm, 13);
    let mut qf = free.neutral::<f64>();
    for k in 0..7 {
        qf[k] = qh[k];
    }
    for (j, joint) in free.joints.iter().enumerate() {
        let id = humanoid_dynamics::JointId(j);
        let Some(iq) = free.q_index(id) else { continue };
        qf[iq] = match hm.q_index(id) {
            Some(ih) => qh[ih],
            None => {
                assert!(held_names.contains(&joint.name));
                0.4
            }
        };
    }
    let (mut dh, mut df) = (posed(&hm, &qh), posed(&free, &qf));
    for l in 0..free.links.len() {
        assert!((dh.link_pose[l].trans - df.link_pose[l].trans).norm() < 1e-14);
    }
    let ch = com::center_of_mass(&hm, &mut dh, &qh);
    let cf = com::center_of_mass(&free, &mut df, &qf);
    assert!((ch - cf).norm() < 1e-14);
}

/// Analytic RNEA and ABA derivatives against forward-mode AD (one Dual64
/// direction per column; q perturbed as `q ⊕ t e_k`).
fn check_analytic_derivatives(model: &Model, seed: u64) {
    use humanoid_dynamics::rnea_derivatives::{DerivativeData, aba_derivatives, rnea_derivatives};
    let (q, v, a) = random_state(model, seed);
    let tau = DVector::from_fn(model.nv, |i, _| 0.3 * (i as f64 + 1.0).sin());
    let mut data = Data::<f64>::new(model);
    let mut dd = DerivativeData::new(model);
    rnea_derivatives(model, &mut data, &mut dd, &q, &v, &a);
    let (dq, dv) = (dd.dtau_dq.clone(), dd.dtau_dv.clone());
    assert!(
        dq.amax() > 1e-2 && dv.amax() > 1e-2,
        "derivatives should not vanish"
    );
    assert!(aba_derivatives(model, &mut data, &mut dd, &q, &v, &tau));
    let mut dual_data = Data::<Dual64>::new(model);
    let scale = |m: &DMatrix<f64>| 1.0 + m.amax();
    for k in 0..model.nv {
        let qk = perturbed(model, &q, k);
        let mut vk = dual(&v);
        let col = rnea::rnea(model, &mut dual_data, &qk, &dual(&v), &dual(&a)).map(|x| x.eps);
        let err = (&col - dq.column(k)).amax() / scale(&dq);
        assert!(err < 1e-12, "{}: dtau/dq column {k}: {err}", model.name);
        let col = aba::aba(model, &mut dual_data, &qk, &dual(&v), &dual(&tau)).map(|x| x.eps);
        let err = (&col - dd.dqdd_dq.column(k)).amax() / scale(&dd.dqdd_dq);
        assert!(err < 1e-10, "{}: dqdd/dq column {k}: {err}", model.name);
        vk[k] = Dual64::from_re(v[k]).derivative();
        let col = rnea::rnea(model, &mut dual_data, &dual(&q), &vk, &dual(&a)).map(|x| x.eps);
        let err = (&col - dv.column(k)).amax() / scale(&dv);
        assert!(err < 1e-12, "{}: dtau/dv column {k}: {err}", model.name);
        let col = aba::aba(model, &mut dual_data, &dual(&q), &vk, &dual(&tau)).map(|x| x.eps);
        let err = (&col - dd.dqdd_dv.column(k)).amax() / scale(&dd.dqdd_dv);
        assert!(err < 1e-10, "{}: dqdd/dv column {k}: {err}", model.name);
        let mut tk = dual(&tau);
        tk[k] = Dual64::from_re(tau[k]).derivative();
        let col = aba::aba(model, &mut dual_data, &dual(&q), &dual(&v), &tk).map(|x| x.eps);
        let err = (&col - dd.minv.column(k)).amax() / scale(&dd.minv);
        assert!(err < 1e-10, "{}: dqdd/dtau column {k}: {err}", model.name);
    }
}

#[test]
fn analytic_derivatives_match_automatic_differentiation() {
    check_analytic_derivatives(&robot("bolt.urdf", RootJoint::Floating), 21);
    check_analytic_derivatives(&robot("bolt.urdf", RootJoint::Planar), 22);
    check_analytic_derivatives(&robot("ur5_robot.urdf", RootJoint::Fixed), 23);
    check_analytic_derivatives(&robot("human.urdf", RootJoint::Floating), 24);
}

/// The chain-restricted passes (`link_poses_of`, `bias_kinematics_of`)
/// give, on the links asked for, exactly what the full passes give, and
/// touch fewer bodies: a leg's end link needs the base and that leg.
#[test]
fn restricted_kinematics_equal_the_full_passes_on_their_links() {
    for (file, root) in [
        ("bolt.urdf", RootJoint::Floating),
        ("ur5_robot.urdf", RootJoint::Fixed),
    ] {
        let model = robot(file, root);
        let (q, v, _) = random_state(&model, 7);
        let full = posed(&model, &q);
        let mut full_b = Data::<f64>::new(&model);
        bias_kinematics(&model, &mut full_b, &q, &v);
        let offset = Vector3::new(0.01, 0.02, -0.03);
        for l in 0..model.links.len() {
            let id = humanoid_dynamics::LinkId(l);
            let mut part = Data::<f64>::new(&model);
            kinematics::link_poses_of(&model, &mut part, &q, &[id]);
            assert_eq!(part.link_pose[l], full.link_pose[l], "{file} link {l}");
            let mut part_b = Data::<f64>::new(&model);
            humanoid_dynamics::jacobian::bias_kinematics_of(&model, &mut part_b, &q, &v, &[id]);
            let (mut ja, mut jb) = (Matrix6xX::zeros(model.nv), Matrix6xX::zeros(model.nv));
            frame_jacobian(&model, &full_b, id, &offset, &mut ja);
            frame_jacobian(&model, &part_b, id, &offset, &mut jb);
            assert_eq!(ja, jb, "{file} link {l} jacobian");
            assert_eq!(
                frame_jacobian_dot_v(&model, &full_b, id, &offset),
                frame_jacobian_dot_v(&model, &part_b, id, &offset),
                "{file} link {l} dJ v"
            );
        }
    }
    // bolt: a foot's chain leaves the other leg's bodies untouched.
    let model = robot("bolt.urdf", RootJoint::Floating);
    let (q, _, _) = random_state(&model, 8);
    let foot = model
        .links
        .iter()
        .position(|l| l.name.contains("FOOT") || l.name.contains("foot"))
        .expect("bolt has feet");
    let mut part = Data::<f64>::new(&model);
    let before = part.x_world.clone();
    kinematics::link_poses_of(&model, &mut part, &q, &[humanoid_dynamics::LinkId(foot)]);
    let moved = (0..model.bodies.len())
        .filter(|&i| part.x_world[i] != before[i])
        .count();
    assert!(
        moved < model.bodies.len(),
        "{moved} of {} bodies",
        model.bodies.len()
    );
}
