//! Problems beyond the Hock-Schittkowski set, each with its solution
//! derived in its doc comment.

use super::{S, TestProblem, k};
use num_dual::DualNum;

const INF: f64 = f64::INFINITY;

/// Second-order-cone problems with known optima.
pub fn cones() -> Vec<TestProblem> {
    let s2 = 2f64.sqrt();
    vec![
        // min x1 + x2  s.t. ‖(x1, x2)‖ ≤ 1: the unit disc's point along
        // -(1, 1), f* = -√2.
        TestProblem::new("soc_disc_linear", vec![0.3, -0.2], |x| x[0] + x[1], -s2)
            .cons(|x| vec![k(1.0), x[0], x[1]], 0, 0)
            .with_cones(vec![3])
            .x_star(vec![-0.5 * s2, -0.5 * s2]),
        // Projection of p = (0, 1, 1) onto {‖(y, z)‖ ≤ x}: the projection of
        // (t, v) with ‖v‖ > |t| is ((t + ‖v‖)/2)(1, v/‖v‖) = (√2/2, 1/2, 1/2),
        // squared distance 1/2 + 1/4 + 1/4 = 1.
        TestProblem::new(
            "soc_projection",
            vec![1.0, 0.0, 0.0],
            |x| x[0].powi(2) + (x[1] - 1.0).powi(2) + (x[2] - 1.0).powi(2),
            1.0,
        )
        .cons(|x| vec![x[0], x[1], x[2]], 0, 0)
        .with_cones(vec![3])
        .x_star(vec![0.5 * s2, 0.5, 0.5]),
        // min -(x1 + x2) - x3  s.t. ‖(x1, x2)‖ ≤ 1 - x3² (a cone whose axis
        // is nonlinear in x): at the optimum x1 = x2 = r/√2 with r = 1 - x3²,
        // f = -√2 (1 - x3²) - x3, stationary at x3 = 1/(2√2): r = 7/8,
        // f* = -9√2/8.
        TestProblem::new(
            "soc_nonlinear_axis",
            vec![0.0, 0.0, 0.0],
            |x| -x[0] - x[1] - x[2],
            -9.0 * s2 / 8.0,
        )
        .cons(|x| vec![k(1.0) - x[2].powi(2), x[0], x[1]], 0, 0)
        .with_cones(vec![3])
        .x_star(vec![7.0 / 16.0 * s2, 7.0 / 16.0 * s2, 0.25 * s2]),
        // Friction-cone flavour: forces (fn, ft1, ft2) with ‖ft‖ ≤ μ fn,
        // μ = 0.5, an equality fn = 10 and a tangential target (8, 6):
        // min ‖ft - (8, 6)‖² → ft on the cone's rim along (8, 6)/10 with
        // ‖ft‖ = 5, f* = (10 - 5)² = 25. Two cones of dimension 3 and a
        // trivial 1-dimensional cone (fn ≥ 0).
        TestProblem::new(
            "soc_friction",
            vec![1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            |x| (x[1] - 8.0).powi(2) + (x[2] - 6.0).powi(2) + (x[4] + 3.0).powi(2) + x[5].powi(2),
            25.0 + 4.0,
        )
        .cons(
            |x| {
                vec![
                    x[0] - 10.0,
                    x[3] - 2.0,
                    x[0] * 0.5,
                    x[1],
                    x[2],
                    x[3] * 0.5,
                    x[4],
                    x[5],
                    x[0],
                ]
            },
            2,
            0,
        )
        .with_cones(vec![3, 3, 1])
        .x_star(vec![10.0, 4.0, 3.0, 2.0, -1.0, 0.0]),
    ]
}

/// Problems whose constraints cannot be satisfied; a solver must say
/// `Infeasible`.
pub fn infeasible() -> Vec<TestProblem> {
    vec![
        // The disc x1² + x2² ≤ 1 and the half-plane x1 + x2 ≥ 3 are
        // disjoint (the disc reaches x1 + x2 = √2 only).
        TestProblem::new(
            "infeasible_disc_halfplane",
            vec![0.5, 0.0],
            |x| x[0] * x[1],
            0.0,
        )
        .cons(
            |x| vec![k(1.0) - x[0].powi(2) - x[1].powi(2), x[0] + x[1] - 3.0],
            0,
            2,
        ),
        // Two parallel linear equalities: the linearisation itself is
        // inconsistent at every point.
        TestProblem::new(
            "infeasible_parallel",
            vec![0.0, 0.0],
            |x| x[0].powi(2) + x[1].powi(2),
            0.0,
        )
        .cons(|x| vec![x[0] + x[1] - 1.0, x[0] + x[1] - 2.0], 2, 0),
        // x1² + 1 = 0 has no real root; the violation is stationary at 0.
        TestProblem::new(
            "infeasible_no_root",
            vec![1.0, 1.0],
            |x| x[0] + x[1].powi(2),
            0.0,
        )
        .cons(|x| vec![x[0].powi(2) + 1.0], 1, 0),
        // Bounds x ≥ 0 against x1 + x2 ≤ -1.
        TestProblem::new("infeasible_bounds", vec![1.0, 1.0], |x| x[0] + x[1], 0.0)
            .cons(|x| vec![-x[0] - x[1] - 1.0], 0, 1)
            .bounds(vec![0.0; 2], vec![INF; 2]),
        // A cone ‖(x1, x2)‖ ≤ x3 - 2 with x3 ≤ 1.
        TestProblem::new("infeasible_cone", vec![0.0, 0.0, 0.0], |x| x[0] + x[1], 0.0)
            .cons(|x| vec![x[2] - 2.0, x[0], x[1]], 0, 0)
            .with_cones(vec![3])
            .bounds(vec![-INF; 3], vec![INF, INF, 1.0]),
    ]
}

/// min x1² + x2² + x3² s.t. x1 + x2 + x3 = 3, 2x1 + 2x2 + 2x3 = 6 (the
/// second row repeats the first: the Jacobian has rank 1 everywhere),
/// x1² + x2² + x3² ≤ 10: f* = 3 at x = (1, 1, 1).
pub fn redundant() -> TestProblem {
    TestProblem::new(
        "redundant_equality",
        vec![3.0, 0.0, -1.0],
        |x: &[S]| x[0].powi(2) + x[1].powi(2) + x[2].powi(2),
        3.0,
    )
    .cons(
        |x| {
            vec![
                x[0] + x[1] + x[2] - 3.0,
                x[0] * 2.0 + x[1] * 2.0 + x[2] * 2.0 - 6.0,
                k(10.0) - x[0].powi(2) - x[1].powi(2) - x[2].powi(2),
            ]
        },
        2,
        1,
    )
    .x_star(vec![1.0; 3])
}
