//! Leg inverse kinematics: the analytic solution of the paper's leg against
//! its own forward kinematics, at f64 and at dual scalars, and velocity IK.

use humanoid_dynamics::ik::{KneeBend, LateralRoot, LegGeometry};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use num_dual::Dual64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod robots;

/// A leg like the paper's prototype (80 cm tall robot): offsets in metres,
/// with small lateral and fore-aft offsets so that no term vanishes.
fn paper_like_leg(rng: &mut ChaCha8Rng) -> LegGeometry<f64> {
    let mut j = |s: f64| rng.random_range(-s..s);
    LegGeometry {
        base_to_hip: Isometry3::from_parts(
            Translation3::new(j(0.02), 0.06 + j(0.01), -0.08 + j(0.01)),
            UnitQuaternion::from_euler_angles(j(0.1), j(0.1), j(0.1)),
        ),
        roll_to_yaw: Vector3::new(0.03 + j(0.03), j(0.05), -0.04 + j(0.04)),
        yaw_to_pitch: Vector3::new(j(0.01), j(0.01), -0.03 + j(0.01)),
        thigh: Vector3::new(j(0.02), j(0.01), -0.18 + j(0.02)),
        shank: Vector3::new(j(0.02), j(0.01), -0.17 + j(0.02)),
        ankle: Vector3::new(j(0.01), j(0.005), -0.03 + j(0.01)),
        roll_to_foot: Isometry3::from_parts(
            Translation3::new(0.02 + j(0.01), j(0.01), -0.04 + j(0.01)),
            UnitQuaternion::from_euler_angles(j(0.2), j(0.2), j(0.2)),
        ),
        signs: [1.0, -1.0, 1.0, 1.0, -1.0, 1.0],
    }
}

/// A walking posture: hip and knee anywhere in their working range, the
/// ankle pitch chosen so that the sole stays within 0.6 rad of the hip
/// frame's horizontal (model angles, signs of `paper_like_leg` applied).
fn random_q(rng: &mut ChaCha8Rng) -> [f64; 6] {
    let q3 = rng.random_range(-1.0..0.8);
    let q4 = rng.random_range(0.05..1.8);
    let foot_pitch: f64 = rng.random_range(-0.6..0.6);
    [
        rng.random_range(-0.5..0.5),
        -rng.random_range(-0.6..0.6),
        q3,
        q4,
        -(foot_pitch - q3 - q4),
        rng.random_range(-0.5..0.5),
    ]
}

fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    let dp = (a.translation.vector - b.translation.vector).norm();
    // Matrix difference: the quaternion angle loses half the digits near 0.
    let dr = (a.rotation.to_rotation_matrix().matrix() - b.rotation.to_rotation_matrix().matrix())
        .amax();
    dp.max(dr)
}

fn knee_of(leg: &LegGeometry<f64>, q: &[f64; 6]) -> KneeBend {
    // Relative knee angle from the extended leg, in leg angles.
    let phi = |v: Vector3<f64>| v.x.atan2(v.z);
    let rel = q[3] * leg.signs[3] + phi(leg.shank) - phi(leg.thigh);
    if rel.sin() >= 0.0 {
        KneeBend::Positive
    } else {
        KneeBend::Negative
    }
}

/// IK(FK(q)) = q on the branch of q, for 200 random legs and postures; the
/// other branches still reach the pose.
#[test]
fn analytic_ik_inverts_fk_on_random_legs() {
    let mut rng = ChaCha8Rng::seed_from_u64(2003);
    let mut max_q_err: f64 = 0.0;
    let mut max_pose_err: f64 = 0.0;
    let mut branches = 0;
    for _ in 0..200 {
        let leg = paper_like_leg(&mut rng);
        let q = random_q(&mut rng);
        let target = leg.fk(&q);
        let sol = match leg.solve(&target, knee_of(&leg, &q), LateralRoot::Near) {
            Ok(s) => s,
            Err(e) => panic!(
                "{e:?} q {q:?} far {:?}",
                leg.solve(&target, knee_of(&leg, &q), LateralRoot::Far)
            ),
        };
        for i in 0..6 {
            let d = (sol[i] - q[i]).sin().abs();
            max_q_err = max_q_err.max(d);
        }
        for (_, _, qs) in leg.solve_all(&target) {
            branches += 1;
            max_pose_err = max_pose_err.max(pose_error(&leg.fk(&qs), &target));
        }
    }
    println!(
        "max joint error {max_q_err:e}, max pose error {max_pose_err:e}, {branches} branch solutions"
    );
    assert!(max_q_err < 1e-9, "joint error {max_q_err}");
    assert!(max_pose_err < 1e-9, "pose error {max_pose_err}");
    assert!(
        branches >= 400,
        "expected at least both knee branches each time"
    );
}

/// A target beyond the stretched leg is reported, not answered.
#[test]
fn analytic_ik_reports_unreachable() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let leg = paper_like_leg(&mut rng);
    let far = Isometry3::translation(0.0, 0.06, -1.0);
    let r = leg.solve(&far, KneeBend::Positive, LateralRoot::Near);
    assert!(matches!(
        r,
        Err(humanoid_dynamics::ik::IkError::Unreachable { .. })
    ));
}

/// The derivatives of the analytic IK through dual numbers are the inverse
/// of the leg Jacobian: d q / d(target) J = I, checked by seeding each joint
/// of FK in turn, and against central differences of IK at f64.
#[test]
fn analytic_ik_derivatives_match_fd() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let leg = paper_like_leg(&mut rng);
    let leg_d: LegGeometry<Dual64> = LegGeometry {
        base_to_hip: leg.base_to_hip.cast(),
        roll_to_yaw: leg.roll_to_yaw.map(Dual64::from),
        yaw_to_pitch: leg.yaw_to_pitch.map(Dual64::from),
        thigh: leg.thigh.map(Dual64::from),
        shank: leg.shank.map(Dual64::from),
        ankle: leg.ankle.map(Dual64::from),
        roll_to_foot: leg.roll_to_foot.cast(),
        signs: leg.signs.map(Dual64::from),
    };
    let q = random_q(&mut rng);
    let knee = knee_of(&leg, &q);
    let mut max_err: f64 = 0.0;
    for k in 0..6 {
        // IK(FK(q + eps e_k)) has derivative e_k.
        let qd: [Dual64; 6] =
            core::array::from_fn(|i| Dual64::new(q[i], if i == k { 1.0 } else { 0.0 }));
        let target = leg_d.fk(&qd);
        let sol = leg_d
            .solve(&target, knee, LateralRoot::Near)
            .expect("reachable");
        for (i, s) in sol.iter().enumerate() {
            let expect = if i == k { 1.0 } else { 0.0 };
            max_err = max_err.max((s.eps - expect).abs());
            assert!((s.re - q[i]).sin().abs() < 1e-9);
        }
    }
    println!("max |dIK/dq o dFK/dq - I| = {max_err:e}");
    assert!(max_err < 1e-8, "{max_err}");

    // Central differences of IK with respect to the target's x position.
    let h = 1e-6;
    let target = leg.fk(&q);
    let shift = |dx: f64| Isometry3::translation(dx, 0.0, 0.0) * target;
    let plus = leg
        .solve(&shift(h), knee, LateralRoot::Near)
        .expect("reachable");
    let minus = leg
        .solve(&shift(-h), knee, LateralRoot::Near)
        .expect("reachable");
    let t_d = Isometry3::from_parts(
        Translation3::from(
            target.translation.vector.map(Dual64::from)
                + Vector3::new(Dual64::new(0.0, 1.0), Dual64::from(0.0), Dual64::from(0.0)),
        ),
        target.rotation.cast(),
    );
    let sol_d = leg_d
        .solve(&t_d, knee, LateralRoot::Near)
        .expect("reachable");
    let mut max_fd: f64 = 0.0;
    for i in 0..6 {
        let fd = (plus[i] - minus[i]) / (2.0 * h);
        max_fd = max_fd.max((fd - sol_d[i].eps).abs());
    }
    println!("max |dIK/dx (AD) - FD| = {max_fd:e}");
    assert!(max_fd < 1e-6, "{max_fd}");
}

/// `q + s q̇`: the joint values a time `s` along the rates `qd`.
fn along(q: &[f64; 6], qd: &[f64; 6], s: f64) -> [f64; 6] {
    core::array::from_fn(|i| q[i] + s * qd[i])
}

/// Central differences (step 1e-6) of a pose path `pose(s)` at `s = 0`:
/// the velocity of its origin and its angular velocity (rotation vector of
/// `R(h) R(−h)ᵀ` over `2h`).
fn central_twist(mut pose: impl FnMut(f64) -> Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let h = 1e-6;
    let (p, m) = (pose(h), pose(-h));
    let v = (p.translation.vector - m.translation.vector) / (2.0 * h);
    let w = (p.rotation * m.rotation.inverse()).scaled_axis() / (2.0 * h);
    (v, w)
}

/// Velocity IK: the joint rates it returns reproduce the requested foot
/// twist through central differences of FK.
#[test]
fn analytic_leg_velocity_ik_matches_fk_rates() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let leg = paper_like_leg(&mut rng);
    let q = random_q(&mut rng);
    let v = Vector3::new(0.1, -0.05, 0.2);
    let w = Vector3::new(-0.3, 0.2, 0.1);
    let qd = leg.velocity_ik(&q, &v, &w).expect("regular posture");
    let (v_fd, w_fd) = central_twist(|s| leg.fk(&along(&q, &qd, s)));
    let err = (v_fd - v).norm().max((w_fd - w).norm());
    println!("velocity IK twist error {err:e}");
    assert!(err < 1e-7, "{err}");
}

fn robot(name: &str) -> humanoid_dynamics::Model {
    robots::load(name, &humanoid_dynamics::ModelOptions::default())
}

/// human.urdf and the ends of its left leg: the pelvis and the left foot.
fn human_left_leg() -> (
    humanoid_dynamics::Model,
    humanoid_dynamics::LinkId,
    humanoid_dynamics::LinkId,
) {
    let human = robot("human.urdf");
    let base = human.link_id("middle_pelvis").expect("pelvis");
    let foot = human.link_id("left_foot").expect("foot");
    (human, base, foot)
}

fn to_iso(x: &humanoid_dynamics::spatial::Transform<f64>) -> Isometry3<f64> {
    let r = nalgebra::Rotation3::from_matrix_unchecked(x.rot);
    Isometry3::from_parts(
        Translation3::from(x.trans),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// Alexander's legs have the paper's structure (hip x-z-y, knee y, ankle
/// y-x) with offsets between all hip axes: the geometry read from the
/// model reproduces the model's FK, and the analytic IK recovers the joint
/// values on both legs.
#[test]
fn analytic_ik_on_alexander_legs_matches_model_fk() {
    use humanoid_dynamics::ik::{ModelLeg, relative_pose};
    use humanoid_dynamics::kinematics::{forward_kinematics, link_poses};
    let model = robot("alexander_v1.lowerBodyOnly.urdf");
    let mut data = humanoid_dynamics::Data::<f64>::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (mut fk_err, mut ik_err): (f64, f64) = (0.0, 0.0);
    for side in ["LEFT", "RIGHT"] {
        let base = model.link_id("PELVIS_LINK").expect("pelvis");
        let foot = model.link_id(&format!("{side}_FOOT")).expect("foot");
        let leg = ModelLeg::new(&model, base, foot).expect("paper leg structure");
        for _ in 0..50 {
            let mut q = model.neutral::<f64>();
            let angles = [
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.4..0.4),
                rng.random_range(-1.0..0.5),
                rng.random_range(0.1..1.6),
                rng.random_range(-0.6..0.6),
                rng.random_range(-0.3..0.3),
            ];
            for k in 0..6 {
                q[leg.q_indices[k]] = angles[k];
            }
            forward_kinematics(&model, &mut data, &q);
            link_poses(&model, &mut data);
            let x_bf = to_iso(&relative_pose(&data, base, foot));
            fk_err = fk_err.max(pose_error(&leg.geometry.fk(&angles), &x_bf));
            let knee = knee_of(&leg.geometry, &angles);
            let mut q2 = model.neutral::<f64>();
            leg.solve_into(&mut q2, &x_bf, knee, LateralRoot::Near)
                .expect("reachable");
            for k in 0..6 {
                ik_err = ik_err.max((q2[leg.q_indices[k]] - angles[k]).sin().abs());
            }
        }
    }
    println!("Alexander legs: geometry FK vs model FK {fk_err:e}, IK joint error {ik_err:e}");
    assert!(fk_err < 1e-12, "{fk_err}");
    assert!(ik_err < 1e-9, "{ik_err}");
}

/// A leg without the paper's structure is refused with the joint named.
#[test]
fn model_leg_rejects_other_structures() {
    use humanoid_dynamics::ik::{IkError, ModelLeg};
    let (model, base, foot) = human_left_leg();
    match ModelLeg::new(&model, base, foot) {
        // The frame is built from the first and third axes, so the knee
        // (about z) is the first joint found out of place.
        Err(IkError::Structure(msg)) => assert!(msg.contains("left_knee_Z"), "{msg}"),
        other => panic!("expected a structure error, got {other:?}"),
    }
}

/// Newton IK on human.urdf's leg (hip z-x-y, knee z, ankle z-x: not the
/// paper's) reaches a pose produced by FK from a distant start, and on
/// Alexander agrees with the analytic IK.
#[test]
fn newton_ik_reaches_fk_targets() {
    use humanoid_dynamics::ik::{ModelLeg, NewtonOptions, newton_ik, relative_pose};
    use humanoid_dynamics::kinematics::{forward_kinematics, link_poses};
    let (human, base, foot) = human_left_leg();
    let mut data = humanoid_dynamics::Data::<f64>::new(&human);
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let chain = humanoid_dynamics::ik::leg_chain(&human, base, foot).expect("chain");
    let mut worst_it = 0;
    for _ in 0..10 {
        let mut q_goal = human.neutral::<f64>();
        for j in &chain {
            q_goal[human.q_index(*j).expect("moving")] = rng.random_range(-0.5..0.5);
        }
        forward_kinematics(&human, &mut data, &q_goal);
        link_poses(&human, &mut data);
        let target = relative_pose(&data, base, foot);
        let mut q0 = q_goal.clone();
        for j in &chain {
            q0[human.q_index(*j).expect("moving")] += rng.random_range(-0.3..0.3);
        }
        let (q, it) = newton_ik(
            &human,
            &mut data,
            &q0,
            base,
            foot,
            &target,
            &NewtonOptions::default(),
        )
        .expect("converges");
        worst_it = worst_it.max(it);
        forward_kinematics(&human, &mut data, &q);
        link_poses(&human, &mut data);
        let err = pose_error(&to_iso(&relative_pose(&data, base, foot)), &to_iso(&target));
        assert!(err < 1e-11, "{err}");
    }
    println!("Newton IK on human.urdf left leg: at most {worst_it} iterations to 1e-12");

    let alex = robot("alexander_v1.lowerBodyOnly.urdf");
    let mut data = humanoid_dynamics::Data::<f64>::new(&alex);
    let base = alex.link_id("PELVIS_LINK").expect("pelvis");
    let foot = alex.link_id("LEFT_FOOT").expect("foot");
    let leg = ModelLeg::new(&alex, base, foot).expect("paper leg");
    let angles = [0.1, -0.2, -0.5, 0.9, -0.3, 0.05];
    let mut q_goal = alex.neutral::<f64>();
    for k in 0..6 {
        q_goal[leg.q_indices[k]] = angles[k];
    }
    forward_kinematics(&alex, &mut data, &q_goal);
    link_poses(&alex, &mut data);
    let target = relative_pose(&data, base, foot);
    let mut q0 = q_goal.clone();
    for k in 0..6 {
        q0[leg.q_indices[k]] += 0.2;
    }
    let (q, _) = newton_ik(
        &alex,
        &mut data,
        &q0,
        base,
        foot,
        &target,
        &NewtonOptions::default(),
    )
    .expect("converges");
    let mut qa = alex.neutral::<f64>();
    leg.solve_into(
        &mut qa,
        &to_iso(&target),
        KneeBend::Positive,
        LateralRoot::Near,
    )
    .expect("reachable");
    let diff = (0..6)
        .map(|k| (q[leg.q_indices[k]] - qa[leg.q_indices[k]]).abs())
        .fold(0.0, f64::max);
    println!("Alexander: Newton vs analytic IK {diff:e}");
    assert!(diff < 1e-9, "{diff}");
}

/// Stance-leg rates (paper Sect. 2.1): with the base moving at a given twist
/// and the joints at the returned rates, the foot does not move in the
/// world; least-squares velocity IK solves a redundant chain with minimum
/// norm.
#[test]
fn stance_rates_keep_the_foot_still() {
    use humanoid_dynamics::ik::velocity_ik_least_squares;
    let mut rng = ChaCha8Rng::seed_from_u64(51);
    let leg = paper_like_leg(&mut rng);
    let q = random_q(&mut rng);
    let v_b = Vector3::new(0.3, 0.05, -0.1);
    let w_b = Vector3::new(0.1, -0.2, 0.3);
    let qd = leg.stance_rates(&q, &v_b, &w_b).expect("regular");
    // World pose of the foot: X_WB(t) X_BF(q(t)) with X_WB(t) = exp(t [v_b; w_b]) (body twist).
    let (v, w) = central_twist(|s| {
        let base = Isometry3::from_parts(
            Translation3::from(v_b * s),
            UnitQuaternion::from_scaled_axis(w_b * s),
        );
        base * leg.fk(&along(&q, &qd, s))
    });
    let (v, w) = (v.norm(), w.norm());
    println!("stance rates: foot world velocity {v:e} m/s, angular {w:e} rad/s");
    assert!(v < 1e-7 && w < 1e-7, "{v} {w}");

    let j = nalgebra::DMatrix::from_fn(6, 7, |_, _| rng.random_range(-1.0..1.0));
    let target = nalgebra::DVector::from_fn(6, |_, _| rng.random_range(-1.0..1.0));
    let x = velocity_ik_least_squares(&j, &target, 1e-12).expect("full rank");
    let residual = (&j * &x - &target).amax();
    // Minimum norm: x lies in the row space of J.
    let proj = j.transpose()
        * (&j * j.transpose())
            .lu()
            .solve(&(&j * &x))
            .expect("regular");
    let off_row_space = (&x - proj).amax();
    assert!(
        residual < 1e-12 && off_row_space < 1e-12,
        "{residual} {off_row_space}"
    );
}

/// Velocity IK on a model chain (human.urdf's left leg): the returned rates
/// move the foot relative to the pelvis with the requested twist (central
/// differences of the relative pose), and only the chain's joints move.
#[test]
fn chain_velocity_ik_matches_relative_fk_rates() {
    use humanoid_dynamics::ik::{chain_velocity_ik, leg_chain, relative_pose};
    use humanoid_dynamics::kinematics::{forward_kinematics, link_poses};
    let (human, base, foot) = human_left_leg();
    let mut data = humanoid_dynamics::Data::<f64>::new(&human);
    let mut rng = ChaCha8Rng::seed_from_u64(71);
    let mut q = human.neutral::<f64>();
    for i in 7..human.nq {
        q[i] = rng.random_range(-0.4..0.4);
    }
    let chain = leg_chain(&human, base, foot).expect("chain");
    for j in &chain {
        q[human.q_index(*j).expect("moving")] += 0.3;
    }
    let v_rel = Vector3::new(0.05, -0.1, 0.2);
    let w_rel = Vector3::new(0.3, 0.1, -0.2);
    let qd = chain_velocity_ik(&human, &mut data, &q, base, foot, &v_rel, &w_rel).expect("regular");
    let chain_cols: Vec<usize> = chain.iter().filter_map(|j| human.v_index(*j)).collect();
    for k in 0..human.nv {
        if !chain_cols.contains(&k) {
            assert_eq!(qd[k], 0.0);
        }
    }
    let (v, w) = central_twist(|s| {
        let mut qs = q.clone();
        human.integrate(&q, &qd, s, &mut qs);
        forward_kinematics(&human, &mut data, &qs);
        link_poses(&human, &mut data);
        to_iso(&relative_pose(&data, base, foot))
    });
    let err = (v - v_rel).norm().max((w - w_rel).norm());
    println!("chain velocity IK (human.urdf left leg): twist error {err:e}");
    assert!(err < 1e-7, "{err}");
}
