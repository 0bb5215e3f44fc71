//! Phase tracking on the compiled five-link walker: the committed program
//! `tests/data/five_link_compiled.program.bin` (the output of `humanoidc
//! compile specs/five_link_walker.gait`, whose `runtime` block asks for
//! `tracking phase hip_forward`) walks 20 half strides in the simulator,
//! and the closed loop's step-to-step map is stable.

use std::path::Path;

use humanoid_runtime::Program;
use humanoid_runtime::program::{Root, Sha256Digest, Tracking};
use humanoid_runtime::sim::poincare::{FixedPointOptions, multipliers};
use humanoid_runtime::sim::{RunOptions, RunReport, run::program_model, run_closed_loop};

fn dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The committed program `tests/data/{name}_compiled.program.bin`,
/// checked to be the compile of `specs/{spec}.gait` as it is: regenerate it
/// (`humanoidc compile specs/{spec}.gait -o DIR`, then copy
/// `DIR/program.bin`) when the spec changes.
fn fixture(name: &str, spec: &str) -> Program {
    let p = Program::load_embedded(&dir().join(format!("tests/data/{name}_compiled.program.bin")))
        .expect("the compiled program loads");
    let text = std::fs::read(dir().join(format!("../specs/{spec}.gait"))).expect("spec");
    assert_eq!(
        p.spec_hash,
        Sha256Digest::of(&text),
        "tests/data/{name}_compiled.program.bin is not the compile of specs/{spec}.gait"
    );
    p
}

/// Runs `p` for 20 half strides from a moving start; returns the options
/// and the report.
fn twenty_from_a_moving_start(p: &Program) -> (RunOptions, RunReport) {
    let mut opts = RunOptions::for_program(p);
    opts.steps = 20;
    opts.moving_start = true;
    let r = run_closed_loop(p, &opts).expect("run");
    (opts, r)
}

fn five_link() -> Program {
    fixture("five_link", "five_link_walker")
}

#[test]
fn the_five_link_fixture_is_compiled_from_the_current_spec() {
    let p = five_link();
    assert_eq!(p.root, Root::Planar);
    let Tracking::Phase(phase) = &p.tracking else {
        panic!("the five-link program is time-tracked");
    };
    // The hip moves forward over the stance foot through the half stride:
    // from behind it to in front of it, about a step length in all.
    let (a, b) = (phase.samples[0].theta, phase.samples.last().unwrap().theta);
    assert!(
        a < 0.0 && b > 0.0 && (b - a - 0.5).abs() < 0.15,
        "{a} .. {b}"
    );
}

#[test]
fn the_five_link_walker_walks_twenty_half_strides_under_phase_tracking() {
    let p = five_link();
    let (opts, r) = twenty_from_a_moving_start(&p);
    println!(
        "five-link, phase tracking: {} of 20 half strides, {:.3} m in {:.3} s, max tilt {:.3} rad",
        r.steps_completed, r.distance, r.duration, r.max_tilt
    );
    assert_eq!(r.shortfall(), None);
    // 20 steps of 0.5 m: the feet stick, so the hip advances a step per
    // half stride once the walk has settled.
    assert!((r.distance - 10.0).abs() < 1.0, "{}", r.distance);

    let fp = multipliers(
        &p,
        program_model(&p).expect("model"),
        opts.sim.clone(),
        opts.safety,
        &FixedPointOptions::default(),
    )
    .expect("a periodic orbit");
    println!(
        "multipliers {:?}, residual {:.2e}",
        fp.multipliers, fp.residual
    );
    // Pitch, 4 joints and their rates: 10 coordinates, no forward position.
    assert_eq!(fp.point.len(), 10);
    // The fixed point holds to 2 mrad and 10 mrad/s per coordinate: the
    // sampled-data loop's jitter allows no less.
    assert!(fp.residual < 1.0, "{}", fp.residual);
    assert!(fp.spectral_radius() < 1.0, "{:?}", fp.multipliers);
}

fn bolt() -> Program {
    fixture("bolt", "bolt_half_stride")
}

/// The foot Jacobian that foot placement and torso balance read is the
/// derivative of the contact point phase tracking reads (central
/// differences), its angular rows are the joint axes, and a foot does not
/// move with the other leg's joints.
#[test]
fn the_bolt_foot_jacobian_is_the_derivative_of_the_contact_point() {
    use humanoid_runtime::kinematics::ModelKinematics;
    use humanoid_runtime::walker::TaskKinematics;
    let p = bolt();
    let mut kin = ModelKinematics::new(program_model(&p).expect("model"), &p).expect("kin");
    let n = p.joints.len();
    let q: Vec<f64> = (0..n).map(|i| 0.2 + 0.3 * (i as f64).sin()).collect();
    for step in 0..2 {
        kin.set_configuration(&q);
        let mut jac = vec![0.0; 6 * n];
        assert!(kin.foot_jacobian(step, &mut jac));
        let foot = p.stance_foot(step as u8).expect("stance foot");
        let leg = &foot[..2];
        for c in 0..n {
            let h = 1e-6;
            let mut at = |d: f64| {
                let mut x = q.clone();
                x[c] += d;
                kin.set_configuration(&x);
                kin.stance_point(step).expect("point")
            };
            let (a, b) = (at(h), at(-h));
            for r in 0..3 {
                let d = (a[r] - b[r]) / (2.0 * h);
                assert!((jac[r * n + c] - d).abs() < 1e-7, "{step} {c} {r}");
            }
            let axis =
                (jac[3 * n + c].powi(2) + jac[4 * n + c].powi(2) + jac[5 * n + c].powi(2)).sqrt();
            let on_leg = p.joints[c].name.starts_with(leg);
            assert!(
                (axis - if on_leg { 1.0 } else { 0.0 }).abs() < 1e-12,
                "{} {axis}",
                p.joints[c].name
            );
        }
    }
}

/// The Bolt program carries the plan's torques over the full stride (the
/// second half the mirror image of the first) within the spec's 2.7 N m,
/// and the planned root motion: its forward position is the phase
/// variable, sampled at the same nodes.
#[test]
fn the_bolt_program_carries_the_planned_torques_and_root_motion() {
    let p = bolt();
    let b = &p.balance;
    let ff = b.feedforward.as_ref().expect("feed-forward");
    let half = 0.5 * p.stride_period;
    assert!(ff.torque.iter().flatten().all(|t| t.abs() <= 2.7 + 1e-6));
    let peak = ff
        .torque
        .iter()
        .flatten()
        .fold(0.0f64, |m, t| m.max(t.abs()));
    assert!(peak > 0.5, "{peak}");
    for (i, j) in p.joints.iter().enumerate() {
        let m = p
            .joint_index(p.mirror.mirror_joint(&j.name))
            .expect("mirror");
        let s = p.mirror.sign(&j.name);
        for t in [0.03, 0.1, 0.2, 0.27] {
            let (a, b) = (ff.eval(i, t + half), s * ff.eval(m, t));
            assert!((a - b).abs() < 1e-12, "{} at {t}: {a} vs {b}", j.name);
        }
    }
    let Tracking::Phase(phase) = &p.tracking else {
        panic!("the Bolt program is time-tracked");
    };
    assert_eq!(b.plan.len(), phase.samples.len());
    for (r, s) in b.plan.iter().zip(&phase.samples) {
        assert_eq!(r.t, s.t);
        assert!(
            (r.position[0] - s.theta).abs() < 1e-12,
            "{} vs {}",
            r.position[0],
            s.theta
        );
    }
    // The plan rolls the base up to the spec's 15° bound (`upright`).
    let roll = b
        .plan
        .iter()
        .map(|r| r.roll_pitch[0])
        .fold(0.0f64, f64::max);
    assert!(roll > 0.1 && roll <= 15f64.to_radians() + 1e-6, "{roll}");
}

/// Bolt (3-D, point feet) walks 20 half strides from a moving start on the
/// spec's balance: the plan's torques as feed-forward under soft PD loops,
/// lateral foot placement, torso balance and the touchdown correction.
/// Each half stride advances about the planned 8 cm (a touchdown count
/// alone would also count a stamping robot). The same program without its
/// feed-forward only stamps: the soft loops cannot swing the leg alone.
/// The walk is sensitive to the balance gains and to the friction (a
/// neighbouring setting walks 10 to 13 half strides, docs/decisions.md),
/// so this holds the committed program in this deterministic simulator,
/// not a margin.
#[test]
fn bolt_walks_twenty_half_strides_on_its_balance() {
    let p = bolt();
    let (opts, r) = twenty_from_a_moving_start(&p);
    let rms: Vec<String> = r
        .joints
        .iter()
        .map(|j| format!("{} {:.4}", j.name, j.rms_error))
        .collect();
    println!(
        "Bolt: {} of 20 half strides, {:.3} m in {:.3} s, lateral {:.3} m, max tilt {:.3} rad, RMS roll {:.3} rad; tracking RMS (rad): {}",
        r.steps_completed,
        r.distance,
        r.duration,
        r.lateral,
        r.max_tilt,
        r.rms_roll,
        rms.join(", ")
    );
    assert_eq!(r.shortfall(), None);
    // 20 steps of 8 cm: 1.6 m, within 10 %.
    assert!((r.distance - 1.6).abs() < 0.16, "{}", r.distance);
    assert!(r.lateral.abs() < 0.25, "{}", r.lateral);
    assert!(r.joints.iter().all(|j| j.rms_error < 0.05), "{rms:?}");

    let mut pd_alone = p.clone();
    pd_alone.balance.feedforward = None;
    let s = run_closed_loop(&pd_alone, &opts).expect("run");
    println!(
        "without feed-forward: {} touchdowns, {:.3} m",
        s.steps_completed, s.distance
    );
    assert!(s.distance < 0.7, "{}", s.distance);

    match multipliers(
        &p,
        program_model(&p).expect("model"),
        opts.sim.clone(),
        opts.safety,
        &FixedPointOptions::default(),
    ) {
        Ok(fp) => println!(
            "Poincaré map: largest |multiplier| {:.4}, residual {:.2e}, {:?}",
            fp.spectral_radius(),
            fp.residual,
            fp.multipliers
        ),
        Err(e) => println!("Poincaré map: {e}"),
    }
}
