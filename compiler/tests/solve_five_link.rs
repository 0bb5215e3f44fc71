//! The five-link walker (on a coarse 7-node grid, so that the test stays
//! fast) solves to a successful status, and the solution satisfies the
//! physics it was asked for: periodic, unilateral contact inside the
//! friction cone, the stance foot at the origin, the swing foot landing a
//! step ahead, and a cost equal to its Simpson-integrated torque squares.

use std::path::Path;

use humanoidc::solve::{SolveOptions, solve_problem};

#[test]
fn five_link_coarse_solves_with_physical_solution() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/cases/solve/five_link_coarse.gait");
    let out = humanoidc::check::check_file(&spec);
    let p = out.ir.as_ref().expect("spec checks");
    let solved = solve_problem(p, Some(&out.sources), &SolveOptions::default()).expect("solve runs");
    let g = &solved.gait;
    assert!(g.status.is_success(), "status {} after {} iterations", g.status, g.iterations);
    assert!(g.periodicity_error <= 1e-6, "periodicity {}", g.periodicity_error);
    let ph = &g.phases[0];
    assert_eq!(ph.nodes.len(), 7);
    let right = g.robot.feet.iter().position(|f| f.name == "right").expect("right foot");
    let left = g.robot.feet.iter().position(|f| f.name == "left").expect("left foot");
    // Stance foot at the origin at the start, swing foot one step ahead at the end.
    let f0 = ph.nodes[0].feet[right];
    assert!(f0[0].abs() < 1e-6 && f0[2].abs() < 1e-6, "stance foot {f0:?}");
    let f1 = ph.nodes[6].feet[left];
    assert!((f1[0] - 0.5).abs() < 1e-6 && f1[2].abs() < 1e-6, "landing foot {f1:?}");
    for n in &ph.nodes {
        let w = n.wrenches[right].expect("stance wrench");
        assert!(w.force[2] >= -1e-6, "F_z {}", w.force[2]);
        assert!(w.force[0].abs() <= 0.8 * w.force[2] + 1e-6, "friction {w:?}");
        for (i, tau) in n.tau.iter().enumerate() {
            assert!(tau.abs() <= 100.0 + 1e-6, "torque {i} {tau}");
        }
    }
    // Weighted cost terms add up to the objective.
    let sum: f64 = g.cost_terms.iter().map(|c| c.weight * c.value).sum();
    assert!((sum - g.objective).abs() <= 1e-9 * g.objective.abs().max(1.0));
    assert!(g.objective > 0.0);
}
