//! The SQP solver on second-order-cone problems with known optima,
//! infeasible problems, a redundant equality, the quasi-Newton mode, the
//! iteration log and the reporting of per-block violations.

mod common;

use std::sync::{Arc, Mutex};

use humanoid_nlp::{ConstraintBlock, HessianMode, Nlp, Options, ProblemError, SolveStatus, sqp};
use num_dual::DualNum;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

#[test]
fn cone_problems_reach_their_known_optima() {
    for p in common::extra::cones() {
        let sol = sqp::solve(&p, &Options::default()).expect("well-formed");
        assert!(sol.status.is_success(), "{}: {}", p.name, sol.status);
        assert!(
            close(sol.objective, p.f_star, 1e-6),
            "{}: f = {}, f* = {}",
            p.name,
            sol.objective,
            p.f_star
        );
        let x_star = p.x_star.as_ref().expect("cone problems give x*");
        for (a, b) in sol.x.iter().zip(x_star) {
            assert!(close(*a, *b, 1e-4), "{}: x = {:?}", p.name, sol.x);
        }
        // Cone multipliers lie in the negated cone: -λ_B ∈ K.
        let st = humanoid_nlp::Structure::of(&p).expect("well-formed");
        for (b, block) in st.blocks.iter().enumerate() {
            if let humanoid_nlp::BlockKind::SecondOrderCone { dim } = block.kind {
                let l = &sol.constraint_multipliers[st.block_offsets[b]..st.block_offsets[b] + dim];
                let tail = l[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
                assert!(-l[0] >= tail - 1e-6, "{}: λ = {l:?}", p.name);
            }
        }
    }
}

#[test]
fn soc_friction_multipliers_satisfy_stationarity() {
    let p = &common::extra::cones()[3];
    let sol = sqp::solve(p, &Options::default()).expect("well-formed");
    assert_eq!(sol.status, SolveStatus::Optimal);
    assert!(sol.kkt.dual < 1e-6, "dual residual {}", sol.kkt.dual);
    // f = ‖ft − (8, 6)‖² at ft = (4, 3): ∂f/∂ft = (−8, −6) balanced by the
    // cone multiplier, whose axis part is then ‖(8, 6)‖ = 10 against the
    // axis row 0.5 fn: λ_axis = −10.
    assert!(
        close(sol.constraint_multipliers[2], -10.0, 1e-5),
        "{:?}",
        sol.constraint_multipliers
    );
}

#[test]
fn infeasible_problems_are_reported_infeasible() {
    for p in common::extra::infeasible() {
        let sol = sqp::solve(&p, &Options::default()).expect("well-formed");
        assert_eq!(sol.status, SolveStatus::Infeasible, "{}", p.name);
        assert!(
            sol.iterations < 100,
            "{}: {} iterations",
            p.name,
            sol.iterations
        );
        let worst = sol.max_block_violation();
        assert!(worst > 0.1, "{}: violation {worst}", p.name);
    }
}

#[test]
fn infeasible_parallel_planes_stop_at_least_violation() {
    // x1 + x2 = 1 and x1 + x2 = 2: the ℓ1 violation is 1 for every x1 + x2
    // in [1, 2], its minimum.
    let p = &common::extra::infeasible()[1];
    let sol = sqp::solve(p, &Options::default()).expect("well-formed");
    assert_eq!(sol.status, SolveStatus::Infeasible);
    let s = sol.x[0] + sol.x[1];
    assert!((1.0 - 1e-6..=2.0 + 1e-6).contains(&s), "x1 + x2 = {s}");
    let l1: f64 = (s - 1.0).abs() + (s - 2.0).abs();
    assert!(close(l1, 1.0, 1e-6));
}

#[test]
fn redundant_equality_is_solved() {
    let p = common::extra::redundant();
    let sol = sqp::solve(&p, &Options::default()).expect("well-formed");
    assert_eq!(sol.status, SolveStatus::Optimal);
    assert!(close(sol.objective, 3.0, 1e-8), "f = {}", sol.objective);
    for v in &sol.x {
        assert!(close(*v, 1.0, 1e-6), "x = {:?}", sol.x);
    }
    // Stationarity 2x = -(λ1 + 2λ2)(1, 1, 1): λ1 + 2λ2 = -2 whatever the
    // split between the two copies.
    let l = &sol.constraint_multipliers;
    assert!(close(l[0] + 2.0 * l[1], -2.0, 1e-6), "λ = {l:?}");
}

#[test]
fn quasi_newton_mode_solves_smooth_problems() {
    let names = [
        "hs006", "hs007", "hs014", "hs028", "hs035", "hs043", "hs071",
    ];
    let options = Options {
        hessian: HessianMode::QuasiNewton,
        ..Options::default()
    };
    for p in common::hs::all()
        .into_iter()
        .filter(|p| names.contains(&p.name))
    {
        let sol = sqp::solve(&p, &options).expect("well-formed");
        assert!(sol.status.is_success(), "{}: {}", p.name, sol.status);
        assert!(
            p.objective_matches(sol.objective, 1e-6),
            "{}: f = {}, f* = {}",
            p.name,
            sol.objective,
            p.f_star
        );
    }
}

#[test]
fn iteration_log_goes_to_the_writer() {
    let buffer = Arc::new(Mutex::new(Vec::<u8>::new()));
    let p = common::hs::named("hs071");
    let options = Options {
        log: Some(buffer.clone()),
        ..Options::default()
    };
    let sol = sqp::solve(&p, &options).expect("well-formed");
    let text = String::from_utf8(buffer.lock().expect("lock").clone()).expect("utf8");
    assert!(text.contains("iter"));
    assert!(text.contains("objective"));
    assert!(text.contains("SQP: optimal"));
    // A header, the column titles, one row per iteration and the summary.
    assert_eq!(text.lines().count(), sol.iterations + 4);
    let silent = sqp::solve(&p, &Options::default()).expect("well-formed");
    assert_eq!(silent.x, sol.x);
}

#[test]
fn iteration_limit_is_a_status() {
    let p = common::hs::named("hs071");
    let options = Options {
        max_iterations: 2,
        ..Options::default()
    };
    let sol = sqp::solve(&p, &options).expect("well-formed");
    assert_eq!(sol.status, SolveStatus::MaxIterations);
    assert_eq!(sol.iterations, 2);
}

/// `min x² s.t. x ≥ 1` declared with crossed sides: misuse is an `Err`.
struct Crossed;

impl Nlp for Crossed {
    fn num_variables(&self) -> usize {
        1
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower[0] = f64::NEG_INFINITY;
        upper[0] = f64::INFINITY;
    }
    fn initial_point(&self, x0: &mut [f64]) {
        x0[0] = 0.0;
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        vec![ConstraintBlock::inequality(
            "crossed",
            7,
            vec![2.0],
            vec![1.0],
        )]
    }
    fn objective(&self, x: &[f64]) -> f64 {
        x[0] * x[0]
    }
    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        grad[0] = 2.0 * x[0];
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0];
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn jacobian_values(&self, _x: &[f64], values: &mut [f64]) {
        values[0] = 1.0;
    }
}

#[test]
fn inconsistent_declaration_is_an_error() {
    let e = sqp::solve(&Crossed, &Options::default()).expect_err("crossed sides");
    assert!(matches!(e, ProblemError::CrossedBounds { .. }), "{e}");
}

#[test]
fn violations_are_reported_per_block_with_tags() {
    let p = common::extra::infeasible().remove(0);
    let sol = sqp::solve(&p, &Options::default()).expect("well-formed");
    assert_eq!(sol.block_violations.len(), 1);
    assert_eq!(sol.block_violations[0].tag, 1);
    assert_eq!(sol.block_violations[0].name, "inequalities");
    // The least ℓ1 violation of the disc and the half-plane x1 + x2 ≥ 3 is
    // 3 − √2, on the half-plane row (row 1), at x = (1, 1)/√2.
    let v = &sol.block_violations[0];
    assert_eq!(v.row, 1);
    assert!(close(v.max_violation, 3.0 - 2f64.sqrt(), 1e-4), "{v:?}");
}

#[test]
fn cusp_without_constraint_qualification_is_not_reported_optimal() {
    // HS013: min (x1 − 2)² + x2² s.t. (1 − x1)³ ≥ x2, x ≥ 0; at x* = (1, 0)
    // no constraint qualification holds and the multipliers diverge. The
    // multiplier-scaled dual test alone would pass a non-stationary point
    // near the cusp as "optimal" (figures: docs/decisions.md).
    let p = common::hs::named("hs013");
    let sol = sqp::solve(&p, &Options::default()).expect("well-formed");
    assert_ne!(sol.status, SolveStatus::Optimal, "{sol:?}");
    // Whatever it reports, it stays (nearly) feasible near the cusp.
    assert!(sol.kkt.primal < 1e-6, "{sol:?}");
    assert!(
        (sol.x[0] - 1.0).abs() < 1e-2 && sol.x[1].abs() < 1e-6,
        "{:?}",
        sol.x
    );
}

#[test]
fn badly_scaled_variables_are_solved_and_reported_in_original_units() {
    // HS054: variables of scale 1e4 ... 1e8 (x6* = 1e8) in an objective of
    // scale 1. Unscaled, ∂²f/∂x6² ≈ 4e-18 is below Clarabel's
    // regularisation and the solve stops short of x6* (figures:
    // docs/decisions.md).
    let p = common::hs::named("hs054");
    let sol = sqp::solve(&p, &Options::default()).expect("well-formed");
    assert_eq!(sol.status, SolveStatus::Optimal, "{sol:?}");
    let x_star = p.x_star.as_ref().expect("hs054 gives x*");
    for (a, b) in sol.x.iter().zip(x_star) {
        assert!(close(*a, *b, 1e-6), "x = {:?} vs {x_star:?}", sol.x);
    }
    // Stationarity in the original variables with the reported
    // multipliers: ∇f + Jᵀλ + z = 0, from the problem's own derivatives.
    let n = p.num_variables();
    let mut r = vec![0.0; n];
    p.gradient(&sol.x, &mut r);
    let jac = p.jacobian_structure();
    let mut jv = vec![0.0; jac.len()];
    p.jacobian_values(&sol.x, &mut jv);
    for (&(i, j), v) in jac.iter().zip(&jv) {
        r[j] += v * sol.constraint_multipliers[i];
    }
    let gmax = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let res = r
        .iter()
        .zip(&sol.bound_multipliers)
        .fold(0.0f64, |a, (g, z)| a.max((g + z).abs()));
    assert!(
        res <= 1e-9 && sol.kkt.dual <= 1e-9,
        "residual {res}, |∇f + Jᵀλ| {gmax}"
    );
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    p.variable_bounds(&mut lo, &mut hi);
    for j in 0..n {
        assert!(
            lo[j] <= sol.x[j] && sol.x[j] <= hi[j],
            "x{j} = {}",
            sol.x[j]
        );
    }

    // A scaled variable (start 200) on its upper bound 500: its bound
    // multiplier is reported for x, not x̃ = x/200: z = −∂f/∂x1 =
    // −2 (500 − 1000) = 1000.
    let q = common::TestProblem::new(
        "bound_on_scaled_variable",
        vec![200.0, 0.0],
        |x| (x[0] - 1000.0).powi(2) + (x[1] - 1.0).powi(2),
        250_000.0,
    )
    .bounds(vec![f64::NEG_INFINITY; 2], vec![500.0, f64::INFINITY]);
    let sol = sqp::solve(&q, &Options::default()).expect("well-formed");
    assert_eq!(sol.status, SolveStatus::Optimal, "{sol:?}");
    assert!(
        close(sol.x[0], 500.0, 1e-9) && close(sol.x[1], 1.0, 1e-9),
        "{:?}",
        sol.x
    );
    assert!(close(sol.objective, 250_000.0, 1e-9), "{}", sol.objective);
    assert!(
        close(sol.bound_multipliers[0], 1000.0, 1e-6),
        "{:?}",
        sol.bound_multipliers
    );
    assert!(sol.kkt.dual <= 1e-6, "{sol:?}");
}

#[test]
fn vertex_solution_with_active_bounds_is_reached_with_moderate_multipliers() {
    // HS116: the solution is a vertex, 11 active rows and 2 active bounds
    // (x4 = 0.1 upper, x10 = 0.1 lower) in 13 variables, of a bilinear
    // Lagrangian. Only the bounds' share of the augmented-Lagrangian term
    // makes the model convex there; a model that lets the bounds leave the
    // term on the iteration after they joined it gives Clarabel nonconvex
    // QPs every other iteration, and the diagonal shifts that rescue them
    // inflate the multipliers (figures: docs/decisions.md).
    let p = common::hs::named("hs116");
    let sol = sqp::solve(&p, &Options::default()).expect("well-formed");
    assert_eq!(sol.status, SolveStatus::Optimal, "{sol:?}");
    assert!(
        close(sol.objective, p.f_star, 1e-6),
        "f = {}",
        sol.objective
    );
    let x_star = p.x_star.as_ref().expect("hs116 gives x*");
    for (a, b) in sol.x.iter().zip(x_star) {
        assert!(close(*a, *b, 1e-5), "x = {:?} vs {x_star:?}", sol.x);
    }
    assert!(close(sol.x[3], 0.1, 1e-9) && close(sol.x[9], 0.1, 1e-9));
    // IPOPT's multipliers at this solution are at most 2.1e3.
    let lmax = sol
        .constraint_multipliers
        .iter()
        .chain(&sol.bound_multipliers)
        .fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(lmax < 1e4, "multipliers up to {lmax}");
    assert!(sol.kkt.dual <= 1e-6 && sol.kkt.primal <= 1e-8, "{sol:?}");
}
