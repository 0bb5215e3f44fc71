//! `motor_envelope margin 20%` on tud17 (its motors: R 4 Ω, G 150,
//! K 0.0385 N m/A, 42 V, 3 A): the rows are the current and the terminal
//! voltage of each joint's motor against 80 % of their limits, computed
//! here from the node's torques and rates, and the verification measures
//! the same quantities at 1 kHz.

use humanoid_nlp::Nlp;

const R: f64 = 4.0;
const KG: f64 = 150.0 * 0.0385;
const U: f64 = 42.0;
const I_MAX: f64 = 3.0;
const KEEP: f64 = 0.8;

mod common;

#[test]
fn the_rows_are_current_and_voltage_against_the_kept_limits() {
    let p = common::tud17(Some(4));
    let nlp = humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers");
    let mut x = common::guess(&nlp);
    // Torques and rates large enough to leave the envelope somewhere.
    let r = &nlp.robot;
    let (nq, nv, nu) = (r.nq, r.nv, r.nu());
    for (pi, ph) in nlp.phases.iter().enumerate() {
        for k in 0..ph.nodes {
            let s = nlp.node_start(pi, k);
            for a in 0..nu {
                let sign = if (a + k) % 2 == 0 { 1.0 } else { -1.0 };
                x[s + nq + nv + a] = sign * (3.0 + a as f64);
                x[s + nq + r.act_v[a]] = -sign * 0.5 * (1.0 + k as f64);
            }
        }
    }
    let mut g = vec![0.0; nlp.num_rows()];
    nlp.constraints(&x, &mut g);
    let blocks = common::node_blocks(&nlp, "motors.envelope[");
    let mut outside = 0;
    for b in &blocks {
        let s = nlp.node_start(b.phase, b.k);
        assert_eq!(b.rows, 4 * nu, "{}", b.name);
        for a in 0..nu {
            let i = x[s + nq + nv + a] / KG;
            let v = R * i + KG * x[s + nq + r.act_v[a]];
            let want = [
                KEEP - i / I_MAX,
                KEEP + i / I_MAX,
                KEEP - v / U,
                KEEP + v / U,
            ];
            for (j, w) in want.iter().enumerate() {
                let got = g[b.row + 4 * a + j];
                assert!(
                    (got - w).abs() < 1e-12,
                    "{} row {}: {got} against {w}",
                    b.name,
                    4 * a + j
                );
                outside += usize::from(*w < 0.0);
            }
        }
    }
    // One block per node of both phases, and the torques above leave the
    // envelope at some of them.
    assert_eq!(blocks.len(), 8);
    assert!(outside > 0);
}

#[test]
fn the_verification_measures_the_envelope() {
    let p = common::tud17(Some(4));
    let nlp = humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers");
    let mut x = common::guess(&nlp);
    let r = &nlp.robot;
    let (nq, nv) = (r.nq, r.nv);
    // The knee's torque at 3 A everywhere (17.3 N m): 0.6 A above 80 %.
    let knee = r
        .act_ir
        .iter()
        .position(|&id| p.robot.joints[id.0].name == "l_knee")
        .expect("knee");
    for (pi, ph) in nlp.phases.iter().enumerate() {
        for k in 0..ph.nodes {
            let s = nlp.node_start(pi, k);
            x[s + nq + nv + knee] = I_MAX * KG;
        }
    }
    let v = humanoidc::verify::verify(&p, &nlp, &x, None, 1000.0);
    let current = v
        .constraints
        .iter()
        .find(|c| c.name == "motors" && c.unit == "A")
        .expect("the current check");
    assert!(
        (current.worst.value - (1.0 - KEEP) * I_MAX).abs() < 1e-9,
        "{:?}",
        current.worst
    );
    assert_eq!(current.worst.at, "l_knee");
}
