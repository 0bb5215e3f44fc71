//! Forward-mode AD derivatives ([`humanoid_dynamics::derivatives`]) against
//! central finite differences, on seeded random trees and on real robots.
//! Derivatives with respect to `q` are along the tangent space: `q (+) h e_k`
//! with the model's `integrate`.

use humanoid_dynamics::contact::{Contact, ContactKind, constrained_dynamics, contact_dim};
use humanoid_dynamics::derivatives::{
    Derivatives, aba_derivatives, aba_wrench_derivatives, contact_dynamics_derivatives,
    fk_point_derivatives, impact_derivatives, rnea_derivatives,
};
use humanoid_dynamics::impact::impact;
use humanoid_dynamics::jacobian::point_position;
use humanoid_dynamics::kinematics::{forward_kinematics, link_poses};
use humanoid_dynamics::{Data, LinkId, Model, RootJoint};
use humanoid_dynamics::{aba::aba, contact::contact_jacobian, rnea::rnea};
use nalgebra::{DMatrix, DVector, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod random_tree;
mod robots;
use random_tree::random_model;
use robots::robot;

fn random_state(
    model: &Model,
    rng: &mut ChaCha8Rng,
    scale: f64,
) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let mut q = model.neutral::<f64>();
    for i in 0..model.nq {
        q[i] += rng.random_range(-scale..scale);
    }
    model.normalize(&mut q);
    let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
    let u = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
    (q, v, u)
}

const H: f64 = 1e-5;

/// Central differences of `f(q, v, u)` with respect to `q` (tangent), `v`
/// and `u` (`nu` entries).
fn central(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    u: &DVector<f64>,
    mut f: impl FnMut(&DVector<f64>, &DVector<f64>, &DVector<f64>) -> DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let nv = model.nv;
    let n_out = f(q, v, u).len();
    let mut dq = DMatrix::zeros(n_out, nv);
    let mut dv = DMatrix::zeros(n_out, nv);
    let mut du = DMatrix::zeros(n_out, u.len());
    let mut qp = q.clone();
    let mut qm = q.clone();
    for k in 0..nv {
        let mut e = DVector::zeros(nv);
        e[k] = 1.0;
        model.integrate(q, &e, H, &mut qp);
        model.integrate(q, &e, -H, &mut qm);
        dq.set_column(k, &((f(&qp, v, u) - f(&qm, v, u)) / (2.0 * H)));
        let (mut vp, mut vm) = (v.clone(), v.clone());
        vp[k] += H;
        vm[k] -= H;
        dv.set_column(k, &((f(q, &vp, u) - f(q, &vm, u)) / (2.0 * H)));
    }
    for k in 0..u.len() {
        let (mut up, mut um) = (u.clone(), u.clone());
        up[k] += H;
        um[k] -= H;
        du.set_column(k, &((f(q, v, &up) - f(q, v, &um)) / (2.0 * H)));
    }
    (dq, dv, du)
}

/// Largest entry of |AD - FD| relative to max(1, |AD|_max).
fn rel(ad: &DMatrix<f64>, fd: &DMatrix<f64>) -> f64 {
    assert_eq!(ad.shape(), fd.shape());
    if ad.is_empty() {
        return 0.0;
    }
    (ad - fd).amax() / ad.amax().max(1.0)
}

fn compare(d: &Derivatives, fd: &(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)) -> f64 {
    rel(&d.d_dq, &fd.0)
        .max(rel(&d.d_dv, &fd.1))
        .max(rel(&d.d_du, &fd.2))
}

const TOL: f64 = 1e-6;

#[test]
fn fk_point_derivatives_match_fd() {
    let mut worst = 0.0f64;
    for seed in 1..=4u64 {
        let root = [
            RootJoint::Floating,
            RootJoint::Fixed,
            RootJoint::Planar,
            RootJoint::Floating,
        ][seed as usize - 1];
        let (model, mut rng) = random_model(seed, 8, root, [0.0, 0.0, -9.81]);
        let (q, _, _) = random_state(&model, &mut rng, 1.0);
        let link = LinkId(model.links.len() - 1);
        let off = Vector3::new(0.1, -0.05, 0.2);
        let (p, jac) = fk_point_derivatives(&model, &q, link, &off);
        let mut data = Data::<f64>::new(&model);
        let empty = DVector::zeros(0);
        let zero_v = DVector::zeros(model.nv);
        let fd = central(&model, &q, &zero_v, &empty, |q, _, _| {
            forward_kinematics(&model, &mut data, q);
            link_poses(&model, &mut data);
            let x = point_position(&model, &data, link, &off);
            DVector::from_column_slice(x.as_slice())
        });
        forward_kinematics(&model, &mut data, &q);
        assert!((point_position(&model, &data, link, &off) - p).norm() < 1e-14);
        worst = worst.max(rel(&jac, &fd.0));
    }
    println!("FK point: max rel |AD - FD| = {worst:e}");
    assert!(worst < TOL, "{worst}");
}

#[test]
fn rnea_and_aba_derivatives_match_fd_on_random_trees() {
    let (mut w_rnea, mut w_aba, mut w_inv) = (0.0f64, 0.0f64, 0.0f64);
    for seed in 1..=6u64 {
        let root = [RootJoint::Floating, RootJoint::Fixed, RootJoint::Planar][(seed % 3) as usize];
        let (model, mut rng) = random_model(seed, 5 + seed as usize, root, [0.0, 0.0, -9.81]);
        let (q, v, u) = random_state(&model, &mut rng, 1.0);
        let mut data = Data::<f64>::new(&model);
        let d = rnea_derivatives(&model, &q, &v, &u);
        let fd = central(&model, &q, &v, &u, |q, v, a| {
            rnea(&model, &mut data, q, v, a).clone()
        });
        w_rnea = w_rnea.max(compare(&d, &fd));
        let d = aba_derivatives(&model, &q, &v, &u);
        let fd = central(&model, &q, &v, &u, |q, v, t| {
            aba(&model, &mut data, q, v, t).clone()
        });
        w_aba = w_aba.max(compare(&d, &fd));
        // d qdd / d tau is the inverse of d tau / d qdd.
        let m = rnea_derivatives(&model, &q, &v, &d.value).d_du;
        let eye = DMatrix::<f64>::identity(model.nv, model.nv);
        w_inv = w_inv.max((&d.d_du * m - eye).amax());
    }
    println!(
        "RNEA: max rel |AD - FD| = {w_rnea:e}; ABA: {w_aba:e}; |dFD/dtau dID/da - I| = {w_inv:e}"
    );
    assert!(w_rnea < TOL && w_aba < TOL, "{w_rnea} {w_aba}");
    assert!(w_inv < 1e-9, "{w_inv}");
}

#[test]
fn aba_derivatives_match_fd_on_human() {
    let model = robot("human.urdf", RootJoint::Floating);
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let (q, v, u) = random_state(&model, &mut rng, 0.5);
    let tau = u * 5.0;
    let mut data = Data::<f64>::new(&model);
    let d = aba_derivatives(&model, &q, &v, &tau);
    let fd = central(&model, &q, &v, &tau, |q, v, t| {
        aba(&model, &mut data, q, v, t).clone()
    });
    let e = compare(&d, &fd);
    println!(
        "human.urdf (nv {}): ABA max rel |AD - FD| = {e:e}",
        model.nv
    );
    assert!(e < TOL, "{e}");
}

fn feet(model: &Model, names: &[&str], kind: ContactKind) -> Vec<Contact> {
    names
        .iter()
        .map(|n| {
            Contact::new(
                model.link_id(n).expect("foot link"),
                Vector3::new(0.0, 0.0, -0.05),
                kind,
            )
        })
        .collect()
}

#[test]
fn contact_dynamics_derivatives_match_fd() {
    let cases: Vec<(Model, Vec<Contact>)> = {
        let alex = robot("alexander_v1.lowerBodyOnly.urdf", RootJoint::Floating);
        let flat = feet(&alex, &["LEFT_FOOT", "RIGHT_FOOT"], ContactKind::Flat);
        let bolt = robot("bolt.urdf", RootJoint::Floating);
        let pts = feet(&bolt, &["FL_FOOT", "FR_FOOT"], ContactKind::Point);
        let bolt_planar = robot("bolt.urdf", RootJoint::Planar);
        let pts2 = feet(&bolt_planar, &["FL_FOOT", "FR_FOOT"], ContactKind::Point);
        vec![(alex, flat), (bolt, pts), (bolt_planar, pts2)]
    };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut w_acc, mut w_frc, mut w_wr) = (0.0f64, 0.0f64, 0.0f64);
    for (model, contacts) in &cases {
        let (q, v, u) = random_state(model, &mut rng, 0.3);
        let tau = u * 3.0;
        let nv = model.nv;
        let mut data = Data::<f64>::new(model);
        let (acc, frc) =
            contact_dynamics_derivatives(model, &q, &v, &tau, contacts).expect("regular contacts");
        let mut both = |q: &DVector<f64>, v: &DVector<f64>, t: &DVector<f64>| {
            let r = constrained_dynamics(model, &mut data, q, v, t, contacts)
                .expect("regular contacts");
            let mut out = DVector::zeros(nv + r.forces.len());
            out.rows_mut(0, nv).copy_from(&r.qdd);
            out.rows_mut(nv, r.forces.len()).copy_from(&r.forces);
            out
        };
        let fd = central(model, &q, &v, &tau, &mut both);
        let nc = contact_dim(model, contacts);
        let part = |m: &DMatrix<f64>, r0: usize, n: usize| m.rows(r0, n).into_owned();
        w_acc = w_acc.max(compare(
            &acc,
            &(part(&fd.0, 0, nv), part(&fd.1, 0, nv), part(&fd.2, 0, nv)),
        ));
        w_frc = w_frc.max(compare(
            &frc,
            &(
                part(&fd.0, nv, nc),
                part(&fd.1, nv, nc),
                part(&fd.2, nv, nc),
            ),
        ));

        // Forward dynamics under given contact forces, and d/d forces.
        let forces = DVector::from_fn(nc, |i, _| 1.0 + 0.1 * i as f64);
        let (d, d_df) =
            aba_wrench_derivatives(model, &q, &v, &tau, contacts, &forces).expect("dims");
        let mut fdw = |q: &DVector<f64>, v: &DVector<f64>, t: &DVector<f64>, f: &DVector<f64>| {
            let (jc, _) = contact_jacobian(model, &mut data, q, v, contacts);
            let total = t + jc.transpose() * f;
            aba(model, &mut data, q, v, &total).clone()
        };
        let fd3 = central(model, &q, &v, &tau, |q, v, t| fdw(q, v, t, &forces));
        w_wr = w_wr.max(compare(&d, &fd3));
        let mut dfd = DMatrix::zeros(nv, nc);
        for k in 0..nc {
            let (mut fp, mut fm) = (forces.clone(), forces.clone());
            fp[k] += H;
            fm[k] -= H;
            dfd.set_column(
                k,
                &((fdw(&q, &v, &tau, &fp) - fdw(&q, &v, &tau, &fm)) / (2.0 * H)),
            );
        }
        w_wr = w_wr.max(rel(&d_df, &dfd));
    }
    println!(
        "contact dynamics: qdd max rel |AD - FD| = {w_acc:e}, forces {w_frc:e}; ABA with wrenches {w_wr:e}"
    );
    assert!(
        w_acc < TOL && w_frc < TOL && w_wr < TOL,
        "{w_acc} {w_frc} {w_wr}"
    );
}

#[test]
fn impact_derivatives_match_fd() {
    let alex = robot("alexander_v1.lowerBodyOnly.urdf", RootJoint::Floating);
    let contacts = feet(&alex, &["LEFT_FOOT"], ContactKind::Flat);
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (q, v, _) = random_state(&alex, &mut rng, 0.3);
    let nv = alex.nv;
    let (vel, imp) = impact_derivatives(&alex, &q, &v, &contacts).expect("regular contact");
    let mut data = Data::<f64>::new(&alex);
    let empty = DVector::zeros(0);
    let fd = central(&alex, &q, &v, &empty, |q, v, _| {
        let r = impact(&alex, &mut data, q, v, &contacts).expect("regular contact");
        let mut out = DVector::zeros(nv + r.impulses.len());
        out.rows_mut(0, nv).copy_from(&r.v_plus);
        out.rows_mut(nv, r.impulses.len()).copy_from(&r.impulses);
        out
    });
    let nc = 6;
    let e_v = rel(&vel.d_dq, &fd.0.rows(0, nv).into_owned())
        .max(rel(&vel.d_dv, &fd.1.rows(0, nv).into_owned()));
    let e_i = rel(&imp.d_dq, &fd.0.rows(nv, nc).into_owned())
        .max(rel(&imp.d_dv, &fd.1.rows(nv, nc).into_owned()));
    println!("impact: v+ max rel |AD - FD| = {e_v:e}, impulses {e_i:e}");
    assert!(e_v < TOL && e_i < TOL, "{e_v} {e_i}");
}

/// The RNEA-based derivatives of the constrained dynamics
/// (`contact_derivatives`) against the all-dual ones, to round-off: flat
/// feet (6 rows each, one and two feet), point feet, a planar root, and no
/// contact at all.
#[test]
fn analytic_contact_dynamics_derivatives_match_dual() {
    use humanoid_dynamics::contact_derivatives::{
        ConstrainedDerivativeData, constrained_dynamics_derivatives,
    };
    let alex = robot("alexander_v1.lowerBodyOnly.urdf", RootJoint::Floating);
    let bolt = robot("bolt.urdf", RootJoint::Floating);
    let bolt_planar = robot("bolt.urdf", RootJoint::Planar);
    // Geared drives: every joint with a reflected rotor inertia.
    let mut alex_geared = alex.clone();
    let names: Vec<String> = alex.joints.iter().map(|j| j.name.clone()).collect();
    let geared = names
        .iter()
        .filter(|n| alex_geared.set_armature(n, 0.05))
        .count();
    assert!(geared >= 10, "{geared} geared joints");
    let cases: Vec<(&Model, Vec<Contact>)> = vec![
        (
            &alex_geared,
            feet(
                &alex_geared,
                &["LEFT_FOOT", "RIGHT_FOOT"],
                ContactKind::Flat,
            ),
        ),
        (&alex_geared, Vec::new()),
        (
            &alex,
            feet(&alex, &["LEFT_FOOT", "RIGHT_FOOT"], ContactKind::Flat),
        ),
        (&alex, feet(&alex, &["RIGHT_FOOT"], ContactKind::Flat)),
        (&alex, Vec::new()),
        (
            &bolt,
            feet(&bolt, &["FL_FOOT", "FR_FOOT"], ContactKind::Point),
        ),
        (
            &bolt_planar,
            feet(&bolt_planar, &["FL_FOOT", "FR_FOOT"], ContactKind::Point),
        ),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut worst = 0.0f64;
    for (model, contacts) in &cases {
        let (q, v, u) = random_state(model, &mut rng, 0.3);
        let tau = u * 3.0;
        let (acc, frc) =
            contact_dynamics_derivatives(model, &q, &v, &tau, contacts).expect("regular contacts");
        let mut buf = ConstrainedDerivativeData::new(model, contacts);
        let d = constrained_dynamics_derivatives(model, &mut buf, &q, &v, &tau, contacts)
            .expect("regular contacts");
        let pairs = [(&d.qdd, &acc.value), (&d.forces, &frc.value)];
        for (a, b) in pairs {
            worst = worst.max((a - b).amax() / (1.0 + b.amax()));
        }
        let ad = acc.jacobians().into_iter().chain(frc.jacobians());
        for (a, b) in d.jacobians().into_iter().zip(ad) {
            assert_eq!(a.shape(), b.shape());
            if !b.is_empty() {
                worst = worst.max((a - b).amax() / (1.0 + b.amax()));
            }
        }
        assert!(acc.d_dq.amax() > 1e-2, "derivatives should not vanish");
        if !contacts.is_empty() {
            assert!(frc.d_dq.amax() > 1e-2, "derivatives should not vanish");
        }
    }
    println!("constrained dynamics: analytic vs dual max rel difference {worst:e}");
    assert!(worst < 1e-10, "{worst}");
}
