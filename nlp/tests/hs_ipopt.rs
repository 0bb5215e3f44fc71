//! The shared test problems (`tests/common`: 113 Hock-Schittkowski problems,
//! second-order-cone problems, infeasible problems, a redundant equality)
//! through the IPOPT backend, from the standard starting points. The
//! Hock-Schittkowski suites are judged like the SQP's (`common::assert_suite`:
//! no wrong `Optimal`, at least a minimum number at the published optimum);
//! the cone and redundant-equality problems must reach the published
//! optimum to 1e-6 relative (`TestProblem::objective_matches`), and the
//! infeasible ones must be reported `Infeasible`.
//!
//! IPOPT is Debian's 3.11.9 with its default options (MUMPS, adaptive
//! barrier off, gradient-based scaling) except those `ipopt::solve` sets:
//! `expect_infeasible_problem`, `bound_relax_factor = 0` (bounds as stated;
//! the heat-conduction problems HS088-HS092 need it, docs/decisions.md),
//! `mumps_pivot_order = 0` and, for L-BFGS, `limited_memory_max_history =
//! 10`.
#![cfg(feature = "ipopt")]

mod common;

use common::TestProblem;
use humanoid_nlp::{HessianMode, Options, Solution, SolveStatus, ipopt};

/// Hock-Schittkowski problems that IPOPT with the exact Hessian does not
/// solve to the published optimum from the standard start on the reference
/// machine, and why. Another CPU's BLAS kernels may end other nonconvex
/// problems at other local minima, so the list is printed, not asserted.
const EXACT_MISSES: &[(&str, &str)] = &[
    (
        "hs002",
        "converges to the other local minimum on the bound x2 = 1.5 (x1 ≈ -1.22, f = 4.9412)",
    ),
    (
        "hs013",
        "no constraint qualification holds at the optimum (a cusp); stops at f = 0.99458",
    ),
    (
        "hs020",
        "converges to the local minimum at the bound x1 = -0.5, x2 = √3/2 (f = 40.1987)",
    ),
    (
        "hs044",
        "nonconvex QP: converges to the vertex with f = -13 (published global -15)",
    ),
    (
        "hs055",
        "converges to the other local minimum at the bound x1 = 1 (f = 20/3)",
    ),
    (
        "hs057",
        "drifts to x2 = 1.9e5 where exp(-x2 (a_i - 8)) vanishes and the fit is flat in x2; \
         stops Optimal at f = 0.0306476 (f* = 0.0284597)",
    ),
    (
        "hs108",
        "nonconvex; converges from x0 = 1 to a local KKT point with f = -0.674981 (f* = -√3/2)",
    ),
];

/// The same for IPOPT's limited-memory BFGS Hessian.
const LBFGS_MISSES: &[(&str, &str)] = &[
    (
        "hs013",
        "no constraint qualification holds at the optimum (a cusp); stops at f = 0.99458",
    ),
    (
        "hs020",
        "converges to the local minimum at the bound x1 = -0.5, x2 = √3/2 (f = 40.1987)",
    ),
    (
        "hs025",
        "stops Acceptable after 21 iterations near the start (x1 = 98.8, f = 32.835); \
         the exact-Hessian run solves it",
    ),
    (
        "hs047",
        "with 10 L-BFGS pairs ends at another KKT point, x = (0.677, 0.726, 1.215, 1.751, \
         1.477), f = -0.0267142 below the documented f* = 0 (KKT primal 1e-16, dual 2e-10): \
         the cubic term lets f fall below 0 (F_STAR_NOT_GLOBAL)",
    ),
    (
        "hs054",
        "variables of scale 1e4 ... 1e8: stops Optimal at f = -0.9047658 (f* = -0.9080748) \
         with the quasi-Newton model flat in the large variables; the exact-Hessian run \
         solves it",
    ),
    (
        "hs108",
        "nonconvex; converges from x0 = 1 to a local KKT point with f = -0.674981 (f* = -√3/2)",
    ),
];

/// At least this many problems reach the published optimum on any machine,
/// exact Hessian: the reference machine's 106 (the same under the Haswell,
/// Cooperlake, SkylakeX, Zen and Sandybridge OpenBLAS kernels) less a margin
/// of 2 for nonconvex problems another floating-point path ends elsewhere.
const EXACT_MIN_REACHED: usize = 104;
/// The same for limited-memory BFGS: 106 or 107 on the reference machine
/// (hs055 reaches f* under Cooperlake and Sandybridge, not under Haswell
/// or Zen) less a margin of 2.
const LBFGS_MIN_REACHED: usize = 104;

fn run(p: &TestProblem, hessian: HessianMode) -> Solution {
    ipopt::solve(
        p,
        &Options {
            hessian,
            ..Options::default()
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", p.name))
}

fn solved(p: &TestProblem, s: &Solution) -> bool {
    s.status.is_success() && p.objective_matches(s.objective, 1e-6)
}

/// Runs the Hock-Schittkowski list in one Hessian mode and checks what
/// holds on any machine (`common::assert_suite`): no wrong `Optimal`
/// answer, at least `min_reached` problems at the published optimum. The
/// misses are printed with their reasons where `known` has one.
fn hock_schittkowski(hessian: HessianMode, known: &[(&str, &str)], min_reached: usize) {
    let problems = common::hs::all();
    assert!(problems.len() >= 113);
    let runs: Vec<_> = problems.iter().map(|p| (p, run(p, hessian))).collect();
    common::assert_suite(&format!("IPOPT {hessian:?}"), &runs, min_reached, known);
}

#[test]
fn hock_schittkowski_exact_hessian() {
    hock_schittkowski(HessianMode::Auto, EXACT_MISSES, EXACT_MIN_REACHED);
}

#[test]
fn hock_schittkowski_limited_memory() {
    hock_schittkowski(HessianMode::QuasiNewton, LBFGS_MISSES, LBFGS_MIN_REACHED);
}

#[test]
fn second_order_cones_as_smooth_inequalities() {
    for p in common::extra::cones() {
        for hessian in [HessianMode::Auto, HessianMode::QuasiNewton] {
            let s = run(&p, hessian);
            assert!(
                solved(&p, &s),
                "{} {hessian:?}: {} f = {} (f* = {})",
                p.name,
                s.status,
                s.objective,
                p.f_star
            );
            let worst = s.max_block_violation();
            assert!(worst < 1e-7, "{}: violation {worst}", p.name);
            assert!(s.kkt.dual < 1e-6, "{}: {:?}", p.name, s.kkt);
            if let Some(x) = &p.x_star {
                for (a, b) in s.x.iter().zip(x) {
                    assert!(
                        (a - b).abs() < 1e-5 * (1.0 + b.abs()),
                        "{}: {:?}",
                        p.name,
                        s.x
                    );
                }
            }
        }
    }
}

#[test]
fn infeasible_problems_are_reported() {
    for p in common::extra::infeasible() {
        for hessian in [HessianMode::Auto, HessianMode::QuasiNewton] {
            let s = run(&p, hessian);
            assert_eq!(s.status, SolveStatus::Infeasible, "{} {hessian:?}", p.name);
            assert!(s.kkt.primal > 0.1, "{}: {:?}", p.name, s.kkt);
        }
    }
}

/// With the exact Hessian IPOPT handles the rank-deficient Jacobian. (With
/// L-BFGS, IPOPT 3.11 declares success at x with f ≈ 10, its equality
/// multipliers near ±1e19 swamping its scaled dual test; the returned
/// `kkt.dual` shows it. Not asserted here.)
#[test]
fn redundant_equality() {
    let p = common::extra::redundant();
    let s = run(&p, HessianMode::Auto);
    assert!(solved(&p, &s), "{} f = {}", s.status, s.objective);
    for v in &s.x {
        assert!((v - 1.0).abs() < 1e-6, "{:?}", s.x);
    }
    assert!(s.kkt.dual < 1e-6 && s.kkt.primal < 1e-8, "{:?}", s.kkt);
}
