//! The SQP solver on the Hock-Schittkowski problems of `common::hs` (from
//! their standard starting points, exact Hessians), judged by
//! `common::assert_suite`: no wrong `Optimal`, and at least `MIN_REACHED`
//! problems at the published optimal value to 1e-6 relative (absolute for
//! |f*| < 1).

mod common;

use humanoid_nlp::{Options, sqp};

/// Problems the SQP solver does not solve to the published optimum from
/// the standard start on the reference machine, with the reason (printed
/// for the misses of a run, not asserted: another machine may end another
/// nonconvex problem elsewhere). The published values are the book's
/// (HS002: x* = (2a cos(arccos(1/b)/3), 1.5), a = (598/1200)^½, b = 400a³,
/// f* = 0.0504261879, the global minimum); the other local minima below
/// are stationary points of the same formulations (checked by hand and
/// reached by an independent SLSQP run from the same starts), so they are
/// different local minima, not transcription errors. IPOPT misses HS002,
/// HS013, HS020, HS055 and HS108 for the same reasons (`hs_ipopt.rs`).
/// HS108 is solved to the book's f* = -√3/2 (IPOPT stops at another local
/// minimum). HS054 needs the variable scaling (`sqp/scaling.rs`), and
/// HS116 needs the active bounds kept in the augmented-Lagrangian
/// convexification once they have joined it (its vertex solution needs
/// them; `sqp/model.rs`, `MU_MAX_BOUNDS`).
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
         dual 2.0 (Optimal also needs the unscaled dual residual small)",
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

/// Issue #4's acceptance: this share of the problems solved (108 of 113
/// on the reference machine).
const ACCEPTANCE: f64 = 0.95;

/// At least this many problems reach the published optimum on any
/// machine: the reference machine's 108 less a margin of 2 for nonconvex
/// problems that another floating-point path (libm's FMA variants, another
/// CPU) ends at another local minimum.
const MIN_REACHED: usize = 106;

#[test]
fn hock_schittkowski_suite() {
    let problems = common::hs::all();
    assert!(problems.len() >= 113);
    let runs: Vec<_> = problems
        .iter()
        .map(|p| {
            (
                p,
                sqp::solve(p, &Options::default()).expect("well-formed problem"),
            )
        })
        .collect();
    let reached = common::assert_suite("SQP", &runs, MIN_REACHED, UNSOLVED);
    let rate = reached as f64 / problems.len() as f64;
    println!(
        "SQP: {reached}/{} solved to 1e-6 ({:.1} %; issue #4's acceptance {:.0} % {})",
        problems.len(),
        100.0 * rate,
        100.0 * ACCEPTANCE,
        if rate >= ACCEPTANCE { "met" } else { "NOT met" }
    );
}
