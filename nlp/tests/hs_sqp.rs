//! The SQP solver on the Hock-Schittkowski problems of `common::hs` (from
//! their standard starting points, exact Hessians), checked against the
//! published optimal values to 1e-6 relative (absolute for |f*| < 1).

mod common;

use humanoid_nlp::{Options, sqp};

/// Problems the SQP solver does not solve to the published optimum from
/// the standard start, with the reason.
const UNSOLVED: &[(&str, &str)] = &[
    (
        "hs002",
        "converges to the other local minimiser, f = 4.9412293 (x1 < 0)",
    ),
    (
        "hs013",
        "constraint qualification fails at x* = (1, 0); line search stalls at f = 0.9948",
    ),
    (
        "hs016",
        "converges to the local minimiser f = 23.1446609 at x1 = -0.5",
    ),
    (
        "hs020",
        "converges to the local minimiser f = 40.1987298 at x1 = -0.5",
    ),
    (
        "hs055",
        "feasible set is a segment x1 = t in [0, 1]; converges to its local minimiser t = 1 \
         (f = 20/3) near the start, the published optimum is t = 0",
    ),
];

#[test]
fn hock_schittkowski_suite() {
    let problems = common::hs::all();
    let mut failed = Vec::new();
    let mut report = String::new();
    for p in &problems {
        let sol = sqp::solve(p, &Options::default()).expect("well-formed problem");
        let ok = sol.status.is_success() && p.objective_matches(sol.objective, 1e-6);
        report.push_str(&format!(
            "{:8} {:>20} it {:4} f {:+.10e} f* {:+.10e} primal {:.1e} dual {:.1e}\n",
            p.name,
            sol.status.to_string(),
            sol.iterations,
            sol.objective,
            p.f_star,
            sol.kkt.primal,
            sol.kkt.dual
        ));
        if !ok {
            failed.push(p.name);
        }
    }
    println!("{report}");
    let expected: Vec<&str> = UNSOLVED.iter().map(|u| u.0).collect();
    assert_eq!(failed, expected, "\n{report}");
    assert!(problems.len() >= 40);
}
