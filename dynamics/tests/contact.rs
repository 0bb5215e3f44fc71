//! Contact-constrained dynamics, the impact map and the stability points on
//! real robots (Alexander's lower body with flat feet, Bolt with point feet,
//! in 3-D and planar), and the stability formulas against hand values.

use humanoid_dynamics::centroidal::centroidal_momentum_rate;
use humanoid_dynamics::contact::{
    Contact, ContactKind, constrained_dynamics, contact_jacobian, contact_wrenches,
};
use humanoid_dynamics::kinematics::{forward_kinematics, link_poses};
use humanoid_dynamics::rnea::rnea;
use humanoid_dynamics::stability::{
    Wrench, foot_cop, fri, fri_margin, fri_of_wrench, pressure_point_on_plane, zmp,
    zmp_from_momentum_rate,
};
use humanoid_dynamics::{Data, Model, RootJoint};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod robots;
use robots::robot;

const G: f64 = 9.81;

struct Case {
    name: &'static str,
    model: Model,
    contacts: Vec<Contact>,
    q: DVector<f64>,
}

/// Alexander on two flat feet with bent knees; Bolt on two point feet, 3-D
/// and planar.
fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let alex = robot("alexander_v1.lowerBodyOnly.urdf", RootJoint::Floating);
    let mut q = alex.neutral::<f64>();
    for side in ["LEFT", "RIGHT"] {
        for (j, val) in [("HIP_Y", -0.4), ("KNEE_Y", 0.8), ("ANKLE_Y", -0.4)] {
            let id = alex.joint_id(&format!("{side}_{j}")).expect("joint");
            q[alex.q_index(id).expect("moving")] = val;
        }
    }
    let flat = |m: &Model, n: &str| {
        Contact::new(
            m.link_id(n).expect("foot"),
            Vector3::new(0.02, 0.0, -0.06),
            ContactKind::Flat,
        )
    };
    let contacts = vec![flat(&alex, "LEFT_FOOT"), flat(&alex, "RIGHT_FOOT")];
    out.push(Case {
        name: "alexander flat feet",
        model: alex,
        contacts,
        q,
    });
    for (name, root) in [
        ("bolt point feet", RootJoint::Floating),
        ("bolt planar", RootJoint::Planar),
    ] {
        let bolt = robot("bolt.urdf", root);
        let mut q = bolt.neutral::<f64>();
        // Feet apart in x, so that the planar model can balance pitch.
        for (side, hfe, kfe) in [("FL", 0.6, -1.0), ("FR", -0.2, -0.6)] {
            for (j, val) in [("HFE", hfe), ("KFE", kfe)] {
                let id = bolt.joint_id(&format!("{side}_{j}")).expect("joint");
                q[bolt.q_index(id).expect("moving")] = val;
            }
        }
        let pt = |m: &Model, n: &str| {
            Contact::new(
                m.link_id(n).expect("foot"),
                Vector3::zeros(),
                ContactKind::Point,
            )
        };
        let contacts = vec![pt(&bolt, "FL_FOOT"), pt(&bolt, "FR_FOOT")];
        out.push(Case {
            name,
            model: bolt,
            contacts,
            q,
        });
    }
    out
}

/// World wrenches of the contacts from the stacked forces, each about its
/// contact point.
fn wrenches(
    model: &Model,
    data: &mut Data<f64>,
    q: &DVector<f64>,
    contacts: &[Contact],
    f: &DVector<f64>,
) -> Vec<Wrench<f64>> {
    forward_kinematics(model, data, q);
    link_poses(model, data);
    contact_wrenches(model, data, contacts, f).expect("dimensions")
}

/// Standing still: with the joint torques that hold the robot statically
/// (base rows balanced by minimum-norm contact forces), the constrained
/// dynamics returns zero acceleration, those contact forces, a total
/// vertical force of m g and a ZMP under the CoM. (Bolt on two point feet
/// in 3-D cannot stand still: point forces have no moment about the line
/// through the feet, so it is checked in its planar model only.)
#[test]
fn standing_still_contact_forces_carry_the_weight() {
    for case in cases().into_iter().filter(|c| c.name != "bolt point feet") {
        let (model, contacts, q) = (&case.model, &case.contacts, &case.q);
        let nv = model.nv;
        let nb = model.root_nv();
        let mut data = Data::<f64>::new(model);
        let zero = DVector::zeros(nv);
        let g = rnea(model, &mut data, q, &zero, &zero).clone();
        let (jc, _) = contact_jacobian(model, &mut data, q, &zero, contacts);
        // Base rows: J_base^T f = g_base, minimum-norm f.
        let jb_t: DMatrix<f64> = jc.columns(0, nb).transpose();
        let f = jb_t
            .clone()
            .svd(true, true)
            .solve(&g.rows(0, nb).into_owned(), 1e-12)
            .expect("svd");
        let tau = &g - jc.transpose() * &f;
        let r = constrained_dynamics(model, &mut data, q, &zero, &tau, contacts)
            .expect("regular contacts");
        let qdd_err = r.qdd.amax();
        let f_err = (&r.forces - &f).amax() / f.amax();
        let w = wrenches(model, &mut data, q, contacts, &r.forces);
        let total = Wrench::sum(w.iter(), Vector3::zeros());
        let weight = model.total_mass * G;
        let fz_err = (total.force.z - weight).abs() / weight;
        let horiz = total.force.x.abs().max(total.force.y.abs()) / weight;
        let com = humanoid_dynamics::com::center_of_mass(model, &mut data, q);
        let p = zmp(&w, 0.0, 1e-9).expect("loaded");
        let zmp_err = if model.root == RootJoint::Planar {
            (p.x - com.x).abs()
        } else {
            (p.xy() - com.xy()).norm()
        };
        println!(
            "{}: m g = {weight:.4} N, sum F_z = {:.4} N (rel {fz_err:.1e}), |qdd| {qdd_err:.1e}, forces rel {f_err:.1e}, ZMP-CoM {zmp_err:.1e} m",
            case.name, total.force.z
        );
        let base = tau.rows(0, nb).amax();
        assert!(
            base < 1e-9 * weight,
            "{}: base needs actuation {base}",
            case.name
        );
        assert!(qdd_err < 1e-9, "{}: qdd {qdd_err}", case.name);
        assert!(f_err < 1e-9, "{}: forces {f_err}", case.name);
        assert!(
            fz_err < 1e-12 && horiz < 1e-12,
            "{}: {fz_err} {horiz}",
            case.name
        );
        assert!(zmp_err < 1e-9, "{}: ZMP {zmp_err}", case.name);
    }
}

/// Random state and torques: the contact points do not accelerate
/// (central differences of the contact velocities along the motion), and
/// Newton's law holds through RNEA: ID(q, v, qdd) = tau + J^T f.
#[test]
fn contact_accelerations_vanish_and_newton_holds() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for case in cases() {
        let (model, contacts) = (&case.model, &case.contacts);
        let nv = model.nv;
        let mut q = case.q.clone();
        for i in model.root_nq()..model.nq {
            q[i] += rng.random_range(-0.2..0.2);
        }
        let v = DVector::from_fn(nv, |_, _| rng.random_range(-1.0..1.0));
        let mut tau = DVector::from_fn(nv, |_, _| rng.random_range(-5.0..5.0));
        for i in 0..model.root_nv() {
            tau[i] = 0.0;
        }
        let mut data = Data::<f64>::new(model);
        let r = constrained_dynamics(model, &mut data, &q, &v, &tau, contacts)
            .expect("regular contacts");
        let free = humanoid_dynamics::aba::aba(model, &mut data, &q, &v, &tau).clone();
        let (jc, gamma) = contact_jacobian(model, &mut data, &q, &v, contacts);
        let free_acc = (&jc * &free + &gamma).amax();
        let h = 1e-5;
        let mut vel = |s: f64| {
            let mut qs = q.clone();
            model.integrate(&q, &v, s, &mut qs);
            let vs = &v + &r.qdd * s;
            let (j, _) = contact_jacobian(model, &mut data, &qs, &vs, contacts);
            j * vs
        };
        let acc_fd = (vel(h) - vel(-h)) / (2.0 * h);
        let acc = acc_fd.amax();
        let id = rnea(model, &mut data, &q, &v, &r.qdd).clone();
        let newton = (id - &tau - jc.transpose() * &r.forces).amax() / tau.amax();
        println!(
            "{}: contact acceleration (FD) {acc:.1e} m/s² (unconstrained {free_acc:.2} m/s²), Newton residual rel {newton:.1e}",
            case.name
        );
        assert!(acc < 1e-6 * free_acc.max(1.0), "{}: {acc}", case.name);
        assert!(newton < 1e-11, "{}: {newton}", case.name);
    }
}

/// The ZMP of the contact wrenches equals the ZMP from the centroidal
/// momentum rate of the resulting motion (two independent routes), for a
/// random dynamic state.
#[test]
fn zmp_from_forces_equals_zmp_from_momentum_rate() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for case in cases() {
        let (model, contacts) = (&case.model, &case.contacts);
        let nv = model.nv;
        let v = DVector::from_fn(nv, |_, _| rng.random_range(-0.5..0.5));
        let mut tau = DVector::from_fn(nv, |_, _| rng.random_range(-2.0..2.0));
        for i in 0..model.root_nv() {
            tau[i] = 0.0;
        }
        let mut data = Data::<f64>::new(model);
        let zero = DVector::zeros(nv);
        // Start from the static torques so that the feet stay loaded.
        let g = rnea(model, &mut data, &case.q, &zero, &zero).clone();
        let (jc, _) = contact_jacobian(model, &mut data, &case.q, &zero, contacts);
        let nb = model.root_nv();
        let f0 = jc
            .columns(0, nb)
            .transpose()
            .svd(true, true)
            .solve(&g.rows(0, nb).into_owned(), 1e-12)
            .expect("svd");
        tau += &g - jc.transpose() * f0;
        // The base is not actuated (no external wrench but the contacts).
        for i in 0..nb {
            tau[i] = 0.0;
        }
        let r = constrained_dynamics(model, &mut data, &case.q, &v, &tau, contacts)
            .expect("regular contacts");
        let w = wrenches(model, &mut data, &case.q, contacts, &r.forces);
        let p_forces = zmp(&w, 0.0, 1e-9).expect("loaded");
        let (dl, dk, c) = centroidal_momentum_rate(model, &mut data, &case.q, &v, &r.qdd);
        let p_motion = zmp_from_momentum_rate(c.mass, &c.com, &dl, &dk, &model.gravity, 0.0, 1e-9)
            .expect("loaded");
        // A planar model's ZMP has no meaningful y (out-of-plane moments are
        // taken by the planar joint).
        let err = if model.root == RootJoint::Planar {
            (p_forces.x - p_motion.x).abs()
        } else {
            (p_forces - p_motion).norm()
        };
        println!(
            "{}: ZMP {:.4?} from forces, {:.4?} from momentum rate, |diff| {err:.1e} m",
            case.name,
            p_forces.as_slice(),
            p_motion.as_slice()
        );
        assert!(err < 1e-9, "{}: {err}", case.name);
    }
}

/// The impact of a foot on Alexander: the foot stops and the post-impact
/// velocity is not changed further by a second impact (projection).
#[test]
fn impact_is_a_projection() {
    let case = cases().remove(0);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let v = DVector::from_fn(case.model.nv, |_, _| rng.random_range(-1.0..1.0));
    let mut data = Data::<f64>::new(&case.model);
    let left = &case.contacts[..1];
    let r1 = humanoid_dynamics::impact::impact(&case.model, &mut data, &case.q, &v, left)
        .expect("regular");
    let r2 = humanoid_dynamics::impact::impact(&case.model, &mut data, &case.q, &r1.v_plus, left)
        .expect("regular");
    let (jc, _) = contact_jacobian(&case.model, &mut data, &case.q, &r1.v_plus, left);
    let stop = (&jc * &r1.v_plus).amax();
    let again = (&r2.v_plus - &r1.v_plus).amax().max(r2.impulses.amax());
    println!("impact: foot velocity after {stop:.1e}, second impact change {again:.1e}");
    assert!(stop < 1e-12 && again < 1e-12, "{stop} {again}");
}

/// Paper eq. (3) by hand, and the general plane construction agreeing with
/// it; CoP of two point loads is their force-weighted mean.
#[test]
fn stability_points_match_hand_values() {
    // N about p_r = (0.1, -0.05, 0): F_z = 200 N, N_x = 4 N m, N_y = -6 N m.
    let p_r: Vector3<f64> = Vector3::new(0.1, -0.05, 0.0);
    let n: Vector3<f64> = Vector3::new(4.0, -6.0, 0.5);
    let f: Vector3<f64> = Vector3::new(3.0, -2.0, 200.0);
    let p = fri(&n, &f, &p_r, 1e-9).expect("loaded");
    assert_eq!(p, Vector3::new(0.1 + 6.0 / 200.0, -0.05 + 4.0 / 200.0, 0.0));
    let w = Wrench::new(f, n, p_r);
    let q = pressure_point_on_plane(&w, Vector3::zeros(), Vector3::z(), 1e-9).expect("loaded");
    assert!((q - p).norm() < 1e-15);
    // At the FRI the in-plane moment vanishes.
    let m = w.at(p).moment;
    assert!(m.x.abs() < 1e-13 && m.y.abs() < 1e-13);

    // Two vertical loads of 100 N at (0, 0) and 300 N at (0.2, 0.1).
    let loads = [
        Wrench::new(
            Vector3::new(0.0, 0.0, 100.0),
            Vector3::zeros(),
            Vector3::new(0.0, 0.0, 0.0),
        ),
        Wrench::new(
            Vector3::new(0.0, 0.0, 300.0),
            Vector3::zeros(),
            Vector3::new(0.2, 0.1, 0.0),
        ),
    ];
    let z = zmp(&loads, 0.0, 1e-9).expect("loaded");
    assert!((z - Vector3::new(0.15, 0.075, 0.0)).norm() < 1e-15);
    assert!(
        zmp(
            &[Wrench::new(
                Vector3::x(),
                Vector3::zeros(),
                Vector3::zeros()
            )],
            0.0,
            1e-9
        )
        .is_none()
    );

    // A sole tilted by 0.3 rad about y: the CoP lies on the sole plane and
    // the moment about it has no in-plane part.
    let normal = Vector3::new(0.3f64.sin(), 0.0, 0.3f64.cos());
    let sole = Vector3::new(0.05, 0.02, 0.01);
    let cop = foot_cop(&w, sole, normal, 1e-9).expect("loaded");
    assert!((cop - sole).dot(&normal).abs() < 1e-15);
    let mc = w.at(cop).moment;
    assert!((mc - normal * mc.dot(&normal)).norm() < 1e-12);

    // FRI margin of a 0.2 x 0.1 m sole: inside, on the edge, outside.
    let c: Vector2<f64> = Vector2::new(0.0, 0.0);
    assert!(
        (fri_margin(&Vector3::<f64>::new(0.05, 0.0, 0.0), &c, 0.0, 0.1, 0.05) + 0.05).abs() < 1e-15
    );
    assert!(fri_margin(&Vector3::<f64>::new(0.1, 0.0, 0.0), &c, 0.0, 0.1, 0.05).abs() < 1e-15);
    assert!(
        (fri_margin(&Vector3::<f64>::new(0.13, 0.09, 0.0), &c, 0.0, 0.1, 0.05) - 0.05).abs()
            < 1e-15
    );
}

/// Per-foot FRI (paper eq. 3) in double support: each foot's point from
/// its own wrench, and the ZMP is their vertical-force-weighted mean (all on
/// the ground plane z = 0); in static standing the feet's FRIs lie where
/// their moments vanish.
#[test]
fn per_foot_fri_combines_to_the_zmp() {
    let case = cases().remove(0);
    let (model, contacts) = (&case.model, &case.contacts);
    let nv = model.nv;
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let v = DVector::from_fn(nv, |_, _| rng.random_range(-0.3..0.3));
    let mut data = Data::<f64>::new(model);
    let zero = DVector::zeros(nv);
    let g = rnea(model, &mut data, &case.q, &zero, &zero).clone();
    let (jc, _) = contact_jacobian(model, &mut data, &case.q, &zero, contacts);
    let f0 = jc
        .columns(0, 6)
        .transpose()
        .svd(true, true)
        .solve(&g.rows(0, 6).into_owned(), 1e-12)
        .expect("svd");
    let mut tau = &g - jc.transpose() * f0;
    for i in 0..6 {
        tau[i] = 0.0;
    }
    let r = constrained_dynamics(model, &mut data, &case.q, &v, &tau, contacts).expect("regular");
    let w = wrenches(model, &mut data, &case.q, contacts, &r.forces);
    let mut num = Vector3::zeros();
    let mut den = 0.0;
    for wi in &w {
        // Eq. (3) wants the moment about p_r on the ground plane.
        let p_r = Vector3::new(wi.point.x, wi.point.y, 0.0);
        let at = wi.at(p_r);
        let p_f = fri(&at.moment, &at.force, &p_r, 1e-9).expect("loaded foot");
        assert_eq!(fri_of_wrench(wi, 0.0, 1e-9), Some(p_f));
        let m = wi.at(p_f).moment;
        assert!(m.x.abs() < 1e-10 && m.y.abs() < 1e-10, "{m:?}");
        num += p_f * at.force.z;
        den += at.force.z;
    }
    let z = zmp(&w, 0.0, 1e-9).expect("loaded");
    let err = (num / den - z).norm();
    println!("per-foot FRIs combine to the ZMP within {err:.1e} m");
    assert!(err < 1e-12, "{err}");
}

/// The non-allocating forms with one reused workspace give the same
/// results as the allocating ones, and the impact map from a given M and J
/// agrees with the model-driven one.
#[test]
fn workspace_forms_agree_with_allocating_forms() {
    use humanoid_dynamics::contact::{ContactWorkspace, constrained_dynamics_in, solve_kkt};
    use humanoid_dynamics::impact::{impact, impact_in, solve_impact};
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    for case in cases() {
        let (model, contacts) = (&case.model, &case.contacts);
        let nv = model.nv;
        let mut data = Data::<f64>::new(model);
        let mut ws = ContactWorkspace::new(model, contacts);
        let mut worst = 0.0f64;
        for _ in 0..3 {
            let v = DVector::from_fn(nv, |_, _| rng.random_range(-1.0..1.0));
            let tau = DVector::from_fn(nv, |_, _| rng.random_range(-3.0..3.0));
            let a = constrained_dynamics(model, &mut data, &case.q, &v, &tau, contacts)
                .expect("regular");
            constrained_dynamics_in(model, &mut data, &mut ws, &case.q, &v, &tau, contacts)
                .expect("regular");
            worst = worst
                .max((&a.qdd - &ws.qdd).amax())
                .max((&a.forces - &ws.forces).amax());
            let m = humanoid_dynamics::crba::crba(model, &mut data, &case.q).clone();
            let h =
                humanoid_dynamics::rnea::nonlinear_effects(model, &mut data, &case.q, &v).clone();
            let (jc, gamma) = contact_jacobian(model, &mut data, &case.q, &v, contacts);
            let k = solve_kkt(&m, &h, &tau, &jc, &gamma).expect("regular");
            worst = worst
                .max((&a.qdd - &k.qdd).amax())
                .max((&a.forces - &k.forces).amax());

            let i = impact(model, &mut data, &case.q, &v, contacts).expect("regular");
            impact_in(model, &mut data, &mut ws, &case.q, &v, contacts).expect("regular");
            let s = solve_impact(&m, &jc, &v).expect("regular");
            worst = worst
                .max((&i.v_plus - &ws.qdd).amax())
                .max((&i.impulses - &ws.forces).amax())
                .max((&i.v_plus - &s.v_plus).amax())
                .max((&i.impulses - &s.impulses).amax());
        }
        println!("{}: workspace vs allocating forms {worst:.1e}", case.name);
        assert!(worst < 1e-10, "{}: {worst}", case.name);
    }
}

/// A fixed-base arm (UR5) with its tool point held: full 3-D point rows,
/// the tool does not accelerate, and Newton's law holds through RNEA.
#[test]
fn fixed_base_point_contact_holds_the_tool() {
    let model = robot("ur5_robot.urdf", RootJoint::Fixed);
    let tool = model.link_id("tool0").expect("tool0");
    let contacts = [Contact::new(
        tool,
        Vector3::new(0.0, 0.0, 0.05),
        ContactKind::Point,
    )];
    let mut rng = ChaCha8Rng::seed_from_u64(61);
    let nv = model.nv;
    let q = DVector::from_fn(model.nq, |_, _| rng.random_range(-1.5..1.5));
    let v = DVector::from_fn(nv, |_, _| rng.random_range(-1.0..1.0));
    let tau = DVector::from_fn(nv, |_, _| rng.random_range(-10.0..10.0));
    let mut data = Data::<f64>::new(&model);
    let r = constrained_dynamics(&model, &mut data, &q, &v, &tau, &contacts).expect("regular");
    let (jc, gamma) = contact_jacobian(&model, &mut data, &q, &v, &contacts);
    let acc = (&jc * &r.qdd + gamma).amax();
    let id = rnea(&model, &mut data, &q, &v, &r.qdd).clone();
    let newton = (id - &tau - jc.transpose() * &r.forces).amax() / tau.amax();
    println!(
        "ur5 tool held: contact acceleration {acc:.1e}, Newton residual rel {newton:.1e}, force {:?}",
        r.forces.as_slice()
    );
    assert_eq!(r.forces.len(), 3);
    assert!(acc < 1e-10 && newton < 1e-12, "{acc} {newton}");
}
