//! Adaptive mesh refinement (`discretization { mesh_tolerance … }`) on the
//! five-link walker: the spec's even 25-node grid misses 1e-4 at 1 kHz;
//! the refinement splits the intervals that miss it until none does, and
//! an independent verification of the final solution agrees; a refined
//! solve that fails leaves the last good grid as the result.

#![cfg(feature = "ipopt")]

use std::path::Path;

use humanoidc::check::check_file;
use humanoidc::ir::Backend;
use humanoidc::solve::GaitStatus;
use humanoidc::solve::run::{SolveOptions, solve_problem};

mod common;

#[test]
fn five_link_refines_until_every_interval_holds_1e_4() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_link_walker.gait");
    let out = check_file(&spec);
    let mut p = out.ir.expect("five_link_walker.gait checks");
    let tol = 1e-4;
    p.discretization.mesh_tolerance = Some(tol);
    p.solver.backend = Backend::Ipopt;
    let spec_nodes = p.gait.phases[0].nodes;
    let solved = solve_problem(&p, None, &SolveOptions::default()).expect("solves");
    let gait = &solved.gait;
    assert_eq!(gait.status, GaitStatus::Optimal);

    let rounds = &gait.mesh_rounds;
    assert!(rounds.len() >= 2, "{rounds:?}");
    assert_eq!(rounds[0].nodes, vec![spec_nodes]);
    assert!(
        rounds[0].worst > tol,
        "the even grid already holds: {rounds:?}"
    );
    let last = rounds.last().expect("rounds");
    assert!(last.worst <= tol, "{rounds:?}");
    assert_eq!(last.above, 0);
    for w in rounds.windows(2) {
        assert!(w[1].nodes[0] > w[0].nodes[0], "{rounds:?}");
    }
    // Each round's solve time is part of the whole solve's.
    assert!(rounds.iter().all(|r| r.seconds > 0.0), "{rounds:?}");
    let in_rounds: f64 = rounds.iter().map(|r| r.seconds).sum();
    assert!(
        in_rounds <= gait.solve_time,
        "{in_rounds} > {}",
        gait.solve_time
    );
    // The last round split a few intervals and starts from the previous
    // grid's point and multipliers: it takes at most half the iterations
    // of the first round, which starts from the spec's guess (6 against
    // 20 on the reference machine).
    assert!(2 * last.iterations <= rounds[0].iterations, "{rounds:?}");

    // The final grid is the refined one, and it is graded, not even.
    let ph = &solved.problem.gait.phases[0];
    assert_eq!(ph.nodes, last.nodes[0]);
    let mesh = ph.node_fractions();
    assert_eq!((mesh[0], mesh[mesh.len() - 1]), (0.0, 1.0));
    let steps: Vec<f64> = mesh.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(steps.iter().all(|&h| h > 0.0));
    let (hmin, hmax) = steps
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &h| (a.min(h), b.max(h)));
    assert!(hmax > 1.5 * hmin, "steps {hmin}..{hmax}");
    assert_eq!(gait.phases[0].nodes.len(), ph.nodes);

    // Verified again from the solution vector: defects and every path
    // constraint within the tolerance at 1 kHz.
    let v = common::verify_solved(&solved);
    assert!(v.max_qdot_defect() <= tol, "{}", v.summary());
    assert!(v.max_vdot_defect() <= tol, "{}", v.summary());
    let worst = v.worst_constraint().map_or(0.0, |c| c.worst.value);
    assert!(worst <= tol, "{}", v.summary());
    // The refinement changes the transcription, not the optimum: the
    // cost stays at the even grid's to 1e-5 relative (432.1314).
    assert!(
        (gait.objective - 432.1314).abs() < 5e-3,
        "cost {}",
        gait.objective
    );

    // Nothing lost when a refined solve fails. From this solution, a first
    // run for 1e-7 with a generous iteration limit shows how many
    // iterations each round takes on this machine; a second run with the
    // limit set to the first round's count must then stop in the first
    // later round that needed more, and keep the grid before it. (Which
    // round that is depends on the machine's floating-point path; both
    // runs are on the same machine, so the second retraces the first.)
    let mut q = p.clone();
    q.discretization.mesh_tolerance = Some(1e-7);
    q.solver.max_iterations = 100;
    let opts = SolveOptions {
        guess: Some(gait.clone()),
        ..SolveOptions::default()
    };
    let free = solve_problem(&q, None, &opts).expect("solves");
    let free_rounds = &free.gait.mesh_rounds;
    let limit = free_rounds[0].iterations;
    let k = free_rounds
        .iter()
        .position(|r| r.iterations > limit)
        .unwrap_or_else(|| {
            panic!("no refined round took more iterations than the first: {free_rounds:?}")
        });
    assert!(k >= 1);
    q.solver.max_iterations = limit;
    let kept = solve_problem(&q, None, &opts).expect("solves");
    let rounds = &kept.gait.mesh_rounds;
    assert_eq!(rounds.len(), k + 1, "{rounds:?} against {free_rounds:?}");
    assert!(rounds[..k].iter().all(|r| r.failed.is_none()), "{rounds:?}");
    assert_eq!(rounds[k].failed.as_deref(), Some("maximum iterations"));
    assert!(rounds[k].nodes[0] > spec_nodes);
    assert_eq!(kept.gait.status, GaitStatus::Optimal);
    // The result is the last grid that solved, with its solution.
    assert_eq!(kept.nlp.phases[0].nodes, rounds[k - 1].nodes[0]);
    assert_eq!(kept.gait.phases[0].nodes.len(), rounds[k - 1].nodes[0]);
    if k == 1 {
        assert_eq!(kept.problem.gait.phases[0].mesh, None);
    }
    assert!((kept.gait.objective - 432.1314).abs() < 5e-3);
}
