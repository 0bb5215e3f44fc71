//! `leg_distance LEFT RIGHT >= LENGTH` on tud17, whose spec keeps the
//! soles 12 cm apart (the 9 cm soles plus a 3 cm gap; without it the
//! optimum puts them 5.2 cm apart, overlapping): the rows are the lateral
//! distance of the feet along the base's heading, and a solve keeps the
//! feet apart by that much at every 1 kHz sample.

use std::path::Path;

use humanoid_dynamics::Data;
use humanoidc::ir::Problem;
use nalgebra::DVector;

mod common;

/// tud17 (see `common::tud17`), whose spec keeps the feet apart.
fn problem(nodes: Option<usize>) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/tud17_half_stride.gait");
    let text = std::fs::read_to_string(&path).expect("spec");
    assert!(
        text.contains("leg_distance left right >= 12 cm"),
        "the spec's constraint"
    );
    common::tud17(nodes)
}

#[test]
fn the_rows_are_the_lateral_distance_along_the_heading() {
    let p = problem(Some(4));
    let (nlp, x, g) = common::rows_at_guess(&p);
    let r = &nlp.robot;
    let mut data = Data::<f64>::new(&r.model);
    let (left, right) = (0, 1);
    let blocks = common::node_blocks(&nlp, "apart.lateral[left][");
    for b in &blocks {
        let s = nlp.node_start(b.phase, b.k);
        let q = DVector::from_column_slice(&x[s..s + r.nq]);
        r.kinematics(&mut data, &q);
        let (pl, _) = r.foot_pose(&data, left);
        let (pr, _) = r.foot_pose(&data, right);
        let yaw = r.base_rpy(&q)[2];
        let want = (pl[1] - pr[1]) * yaw.cos() - (pl[0] - pr[0]) * yaw.sin();
        assert!(
            (g[b.row] - want).abs() < 1e-12,
            "{}: {} against {want}",
            b.name,
            g[b.row]
        );
    }
    // One row per node of both phases.
    assert_eq!(blocks.len(), 8);
}

#[cfg(feature = "ipopt")]
#[test]
fn a_solved_gait_keeps_the_feet_apart() {
    use humanoidc::ir::Backend;
    use humanoidc::solve::GaitStatus;
    use humanoidc::solve::run::{SolveOptions, solve_problem};
    let mut p = problem(None);
    p.solver.backend = Backend::Ipopt;
    let solved = solve_problem(&p, None, &SolveOptions::default()).expect("solves");
    assert_eq!(solved.gait.status, GaitStatus::Optimal);
    let v = common::verify_solved(&solved);
    let apart = v
        .constraints
        .iter()
        .find(|c| c.name == "apart")
        .expect("the leg-distance check");
    println!(
        "leg distance: {} samples, worst {:.3e} m at t = {:.3} s ({})",
        apart.samples, apart.worst.value, apart.worst.t, apart.worst.at
    );
    assert!(apart.samples > 900, "{} samples", apart.samples);
    // At the nodes the rows hold to the solver's tolerance; between them
    // the interpolated feet may come closer by a fraction of a millimetre.
    assert!(
        apart.worst.value < 1e-3,
        "feet 12 cm minus {} m apart",
        apart.worst.value
    );
    // The touchdown's impulses are admissible (the default
    // `impact_impulse`): both feet of the double support pushed, inside
    // the cone of mu_t 0.6, with the impulse CoP in the sole.
    let impacts = &solved.gait.impacts;
    assert_eq!(impacts.len(), 1, "{impacts:?}");
    let feet: Vec<&str> = impacts[0].feet.iter().map(|f| f.foot.as_str()).collect();
    assert_eq!(feet, ["left", "right"]);
    for f in &impacts[0].feet {
        println!(
            "impulse on {}: {:.4} N s normal, friction ratio {:.3}",
            f.foot, f.impulse[2], f.friction_ratio
        );
        // To the solver's tolerance on rows scaled by the mass (12 kg).
        let tangential = f.impulse[0].hypot(f.impulse[1]);
        assert!(f.impulse[2] >= -1e-4, "{f:?}");
        assert!(tangential <= 0.6 * f.impulse[2] + 1e-4, "{f:?}");
    }
    for c in v.constraints.iter().filter(|c| c.name == "impact_impulse") {
        assert!(c.worst.value <= 1e-6, "{}: {:?}", c.what, c.worst);
    }
}
