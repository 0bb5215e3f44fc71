//! The SQP solver on the Hock-Schittkowski problems of `common::hs` (from
//! their standard starting points, exact Hessians), checked against the
//! published optimal values to 1e-6 relative (absolute for |f*| < 1).

mod common;

use humanoid_nlp::{Options, sqp};

/// Problems the SQP solver does not solve to the published optimum from
/// the standard start, with the reason. The published values are the book's
/// (HS002: x* = (2a cos(arccos(1/b)/3), 1.5), a = (598/1200)^½, b = 400a³,
/// f* = 0.0504261879, the global minimum); the other local minima below
/// are stationary points of the same formulations (checked by hand and
/// reached by an independent SLSQP run from the same starts), so they are
/// different local minima, not transcription errors. IPOPT misses HS002,
/// HS013, HS020, HS055 and HS108 for the same reasons (`hs_ipopt.rs`).
/// HS108 is solved to the book's f* = -√3/2 (IPOPT stops at another local
/// minimum). HS054 solves since the variable scaling
/// (`sqp/scaling.rs`), HS116 since the active bounds stay in the
/// augmented-Lagrangian convexification once they have joined it (its
/// vertex solution needs them; `sqp.rs`, `MU_MAX_BOUNDS`).
const UNSOLVED: &[(&str, &str)] = &[
    (
        "hs002",
        "converges to the other local minimiser on the bound x2 = 1.5: \
         x1 = -1.2210, f = 4.9412293 (the global one has x1 = 1.2244)",
    ),
    (
        "hs013",
        "no constraint qualification holds at the cusp x* = (1, 0), the multipliers \
         grow without bound; ends at the iteration limit at f = 0.99978, primal 1e-12, \
         dual 2.0 (since 78a3ca0 Optimal also needs the unscaled dual residual small)",
    ),
    (
        "hs016",
        "the start (-2, 1) projects onto the bound x1 = -0.5, where the local \
         minimiser x = (-0.5, 1/√2), f = 23.1446609 lies",
    ),
    (
        "hs020",
        "the start projects onto the bound x1 = -0.5; converges to the local \
         minimiser x = (-0.5, √3/2), f = 40.1987298",
    ),
    (
        "hs055",
        "feasible set is the segment x1 = t in [0, 1], f(t) = t/3 + 16/3 + exp(t - t²) \
         with local minima t = 0 (19/3, published) and t = 1 (20/3); from the start \
         (x1 = 1) it converges to t = 1",
    ),
];

/// Issue #4's acceptance: this share of the problems solved.
const ACCEPTANCE: f64 = 0.95;

/// The share the `UNSOLVED` list above pins (108 of 113): issue #4's
/// acceptance holds.
const MIN_RATE: f64 = 0.95;

#[test]
fn hock_schittkowski_suite() {
    let problems = common::hs::all();
    let mut failed = Vec::new();
    let mut report = String::new();
    let (mut iterations, mut solved_iterations) = (0, 0);
    for p in &problems {
        let sol = sqp::solve(p, &Options::default()).expect("well-formed problem");
        iterations += sol.iterations;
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
        if ok {
            solved_iterations += sol.iterations;
        } else {
            failed.push(p.name);
        }
    }
    let solved = problems.len() - failed.len();
    let rate = solved as f64 / problems.len() as f64;
    println!("{report}");
    println!(
        "SQP: {solved}/{} Hock-Schittkowski problems solved to 1e-6 ({:.1} %; acceptance {:.0} % {})",
        problems.len(),
        100.0 * rate,
        100.0 * ACCEPTANCE,
        if rate >= ACCEPTANCE { "met" } else { "NOT met" }
    );
    println!("SQP: {iterations} iterations in all, {solved_iterations} on the solved problems");
    let mut expected: Vec<&str> = UNSOLVED.iter().map(|u| u.0).collect();
    expected.sort_unstable();
    assert_eq!(failed, expected, "\n{report}");
    assert!(
        rate >= MIN_RATE,
        "{solved}/{} solved, below {:.0} %",
        problems.len(),
        100.0 * MIN_RATE
    );
    assert!(
        rate >= ACCEPTANCE,
        "issue #4: {solved}/{} solved, below {:.0} %",
        problems.len(),
        100.0 * ACCEPTANCE
    );
    assert!(problems.len() >= 113);
}
