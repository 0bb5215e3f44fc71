//! The IPOPT backend on small problems with known solutions: HS071 with an
//! exact Hessian and with L-BFGS (checking the mapped multipliers against
//! the published ones), second-order cones (passed as smooth inequalities)
//! with and without the Gauss–Newton Hessian terms, duplicated Jacobian
//! entries, infeasibility, the log writer, the time limit and a panicking
//! callback.
#![cfg(feature = "ipopt")]

use std::io::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Arc, Mutex};

use humanoid_nlp::{ConstraintBlock, HessianMode, Nlp, Options, SolveStatus, ipopt};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// HS071 (Hock & Schittkowski 1981, problem 71; also IPOPT's C example):
/// min x1 x4 (x1 + x2 + x3) + x3 s.t. x1 x2 x3 x4 ≥ 25, Σ xᵢ² = 40,
/// 1 ≤ x ≤ 5, from x0 = (1, 5, 5, 1). f* = 17.0140173.
struct Hs071 {
    hessian: bool,
}

impl Nlp for Hs071 {
    fn num_variables(&self) -> usize {
        4
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(1.0);
        upper.fill(5.0);
    }
    fn initial_point(&self, x0: &mut [f64]) {
        x0.copy_from_slice(&[1.0, 5.0, 5.0, 1.0]);
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        vec![
            ConstraintBlock::inequality("product", 1, vec![25.0], vec![f64::INFINITY]),
            ConstraintBlock::equality("sphere", 2, vec![40.0]),
        ]
    }
    fn objective(&self, x: &[f64]) -> f64 {
        x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] * x[3] + x[3] * (x[0] + x[1] + x[2]);
        g[1] = x[0] * x[3];
        g[2] = x[0] * x[3] + 1.0;
        g[3] = x[0] * (x[0] + x[1] + x[2]);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] * x[1] * x[2] * x[3];
        g[1] = x.iter().map(|v| v * v).sum();
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..8).map(|k| (k / 4, k % 4)).collect()
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        v[0] = x[1] * x[2] * x[3];
        v[1] = x[0] * x[2] * x[3];
        v[2] = x[0] * x[1] * x[3];
        v[3] = x[0] * x[1] * x[2];
        for k in 0..4 {
            v[4 + k] = 2.0 * x[k];
        }
    }
    fn has_hessian(&self) -> bool {
        self.hessian
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for r in 0..4 {
            for c in 0..=r {
                p.push((r, c));
            }
        }
        p
    }
    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], v: &mut [f64]) {
        // Order: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
        let (l1, l2) = (lambda[0], lambda[1]);
        v[0] = sigma * 2.0 * x[3] + 2.0 * l2;
        v[1] = sigma * x[3] + l1 * x[2] * x[3];
        v[2] = 2.0 * l2;
        v[3] = sigma * x[3] + l1 * x[1] * x[3];
        v[4] = l1 * x[0] * x[3];
        v[5] = 2.0 * l2;
        v[6] = sigma * (2.0 * x[0] + x[1] + x[2]) + l1 * x[1] * x[2];
        v[7] = sigma * x[0] + l1 * x[0] * x[2];
        v[8] = sigma * x[0] + l1 * x[0] * x[1];
        v[9] = 2.0 * l2;
    }
}

/// Published HS071 solution (IPOPT's documentation of the example).
const HS071_X: [f64; 4] = [1.0, 4.742_999_64, 3.821_149_98, 1.379_408_29];
/// Multipliers of `g1 ≥ 25` and `g2 = 40`, module sign convention.
const HS071_LAMBDA: [f64; 2] = [-0.552_293_66, 0.161_468_85];
/// Bound multiplier of x1 at its lower bound (z ≤ 0 there).
const HS071_Z1: f64 = -1.087_871_3;

fn check_hs071(hessian: bool, mode: HessianMode) -> usize {
    let sol = ipopt::solve(
        &Hs071 { hessian },
        &Options {
            hessian: mode,
            ..Options::default()
        },
    )
    .expect("HS071 structure is consistent");
    assert_eq!(sol.status, SolveStatus::Optimal);
    assert!(
        close(sol.objective, 17.014_017_3, 1e-8),
        "f = {}",
        sol.objective
    );
    for (a, b) in sol.x.iter().zip(HS071_X) {
        assert!(close(*a, b, 1e-6), "x = {:?}", sol.x);
    }
    for (a, b) in sol.constraint_multipliers.iter().zip(HS071_LAMBDA) {
        assert!(
            close(*a, b, 1e-5),
            "lambda = {:?}",
            sol.constraint_multipliers
        );
    }
    assert!(
        close(sol.bound_multipliers[0], HS071_Z1, 1e-5),
        "z = {:?}",
        sol.bound_multipliers
    );
    assert!(sol.bound_multipliers[1..].iter().all(|z| z.abs() < 1e-6));
    assert!(
        sol.kkt.primal < 1e-6 && sol.kkt.dual < 1e-6 && sol.kkt.complementarity < 1e-6,
        "{:?}",
        sol.kkt
    );
    assert_eq!(sol.block_violations.len(), 2);
    assert_eq!(sol.block_violations[1].tag, 2);
    assert!(sol.iterations > 0);
    sol.iterations
}

#[test]
fn hs071_exact_hessian() {
    let exact = check_hs071(true, HessianMode::Auto);
    // Exact Newton converges in IPOPT's documented 8 iterations.
    assert_eq!(exact, 8);
}

#[test]
fn hs071_quasi_newton_when_asked_or_absent() {
    check_hs071(true, HessianMode::QuasiNewton);
    check_hs071(false, HessianMode::Exact);
}

/// min −(3u₁ + 4u₂) s.t. ‖(u₁, u₂)‖ ≤ 1 (cone rows g = (1, u₁, u₂)).
/// u* = (0.6, 0.8), f* = −5, λ* = (−5, 3, 4).
struct Disc;

impl Nlp for Disc {
    fn num_variables(&self) -> usize {
        2
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn initial_point(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        vec![ConstraintBlock::cone("disc", 7, 3)]
    }
    fn objective(&self, x: &[f64]) -> f64 {
        -(3.0 * x[0] + 4.0 * x[1])
    }
    fn gradient(&self, _x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[-3.0, -4.0]);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[1.0, x[0], x[1]]);
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(1, 0), (2, 1)]
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) {
        v.fill(1.0);
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn hessian_values(&self, _x: &[f64], _s: f64, _l: &[f64], _v: &mut [f64]) {}
}

#[test]
fn cone_with_constant_axis() {
    let sol = ipopt::solve(&Disc, &Options::default()).expect("consistent");
    assert_eq!(sol.status, SolveStatus::Optimal);
    assert!(close(sol.objective, -5.0, 1e-8), "f = {}", sol.objective);
    assert!(
        close(sol.x[0], 0.6, 1e-7) && close(sol.x[1], 0.8, 1e-7),
        "{:?}",
        sol.x
    );
    for (a, b) in sol.constraint_multipliers.iter().zip([-5.0, 3.0, 4.0]) {
        assert!(
            close(*a, b, 1e-6),
            "lambda = {:?}",
            sol.constraint_multipliers
        );
    }
    assert!(sol.block_violations[0].max_violation < 1e-8);
    assert!(
        sol.kkt.dual < 1e-6 && sol.kkt.complementarity < 1e-6,
        "{:?}",
        sol.kkt
    );
}

/// Projection onto a friction cone: min ‖f − p‖² s.t. ‖(f_x, f_y)‖ ≤ μ f_z,
/// p = (2, 1, 1), μ = 1/2, with the Jacobian entries of the axis row split
/// into two duplicates (summed). Known solution: with a = ‖(2, 1)‖ = √5,
/// t = (μ a + 1)/(1 + μ²), f_z = t, ‖(f_x, f_y)‖ = μ t along (2, 1)/√5.
struct FrictionProjection {
    hessian: bool,
}

const MU: f64 = 0.5;
const P: [f64; 3] = [2.0, 1.0, 1.0];

impl Nlp for FrictionProjection {
    fn num_variables(&self) -> usize {
        3
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn initial_point(&self, x0: &mut [f64]) {
        x0.copy_from_slice(&[0.0, 0.0, 1.0]);
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        vec![ConstraintBlock::cone("friction", 3, 3)]
    }
    fn objective(&self, x: &[f64]) -> f64 {
        x.iter().zip(P).map(|(a, b)| (a - b) * (a - b)).sum()
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        for k in 0..3 {
            g[k] = 2.0 * (x[k] - P[k]);
        }
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[MU * x[2], x[0], x[1]]);
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 2), (1, 0), (0, 2), (2, 1)]
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) {
        v.copy_from_slice(&[0.5 * MU, 1.0, 0.5 * MU, 1.0]);
    }
    fn has_hessian(&self) -> bool {
        self.hessian
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1), (2, 2)]
    }
    fn hessian_values(&self, _x: &[f64], sigma: f64, _l: &[f64], v: &mut [f64]) {
        v.fill(2.0 * sigma);
    }
}

#[test]
fn friction_cone_projection_exact_and_quasi_newton() {
    let a = (P[0] * P[0] + P[1] * P[1]).sqrt();
    let t = (MU * a + P[2]) / (1.0 + MU * MU);
    let r = MU * t;
    let x_star = [r * P[0] / a, r * P[1] / a, t];
    let f_star = (a - r).powi(2) + (P[2] - t).powi(2);
    for hessian in [true, false] {
        let sol =
            ipopt::solve(&FrictionProjection { hessian }, &Options::default()).expect("consistent");
        assert_eq!(sol.status, SolveStatus::Optimal, "hessian {hessian}");
        assert!(
            close(sol.objective, f_star, 1e-7),
            "f = {} vs {f_star}",
            sol.objective
        );
        for (a, b) in sol.x.iter().zip(x_star) {
            assert!(close(*a, b, 1e-6), "x = {:?} vs {x_star:?}", sol.x);
        }
        // KKT of the projection: λ = −(∇f) mapped through J, −λ in the cone,
        // and on the boundary λᵀg = 0.
        let l = &sol.constraint_multipliers;
        assert!(-l[0] >= (l[1] * l[1] + l[2] * l[2]).sqrt() - 1e-6, "{l:?}");
        assert!(
            sol.kkt.dual < 1e-6 && sol.kkt.complementarity < 1e-6,
            "{:?}",
            sol.kkt
        );
    }
}

/// x² + y² ≤ 1 and x + y ≥ 3 cannot both hold.
struct Infeasible;

impl Nlp for Infeasible {
    fn num_variables(&self) -> usize {
        2
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn initial_point(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        vec![
            ConstraintBlock::inequality("disc", 0, vec![f64::NEG_INFINITY], vec![1.0]),
            ConstraintBlock::inequality("line", 1, vec![3.0], vec![f64::INFINITY]),
        ]
    }
    fn objective(&self, x: &[f64]) -> f64 {
        x[0] + 2.0 * x[1]
    }
    fn gradient(&self, _x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[1.0, 2.0]);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] * x[0] + x[1] * x[1];
        g[1] = x[0] + x[1];
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1), (1, 0), (1, 1)]
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        v.copy_from_slice(&[2.0 * x[0], 2.0 * x[1], 1.0, 1.0]);
    }
}

#[test]
fn infeasible_is_reported() {
    let sol = ipopt::solve(&Infeasible, &Options::default()).expect("consistent");
    assert_eq!(sol.status, SolveStatus::Infeasible);
    // The least violation is at x = y = 1/√2: x+y = √2, short of 3.
    assert!(sol.kkt.primal > 1.0, "{:?}", sol.kkt);
}

#[derive(Default, Clone)]
struct Buffer(Arc<Mutex<Vec<u8>>>);

impl Write for Buffer {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .map_err(|_| std::io::Error::other("poisoned"))?
            .extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn log_has_one_line_per_iteration() {
    let buf = Buffer::default();
    let options = Options {
        log: Some(Arc::new(Mutex::new(buf.clone()))),
        ..Options::default()
    };
    let sol = ipopt::solve(&Hs071 { hessian: true }, &options).expect("consistent");
    let text = String::from_utf8(buf.0.lock().expect("not poisoned").clone()).expect("utf-8");
    let lines: Vec<&str> = text.lines().collect();
    // Header, column titles, then iterations 0..=k.
    assert_eq!(lines.len(), 2 + sol.iterations + 1, "{text}");
    assert!(lines[0].starts_with("ipopt: n = 4, m = 2"), "{text}");
    assert!(lines[2].trim_start().starts_with('0'), "{text}");
}

#[test]
fn time_limit_stops_at_first_iteration() {
    let options = Options {
        time_limit: Some(0.0),
        ..Options::default()
    };
    let sol = ipopt::solve(&Hs071 { hessian: true }, &options).expect("consistent");
    assert_eq!(sol.status, SolveStatus::TimeLimit);
    assert_eq!(sol.iterations, 0);
}

#[test]
fn max_iterations() {
    let options = Options {
        max_iterations: 2,
        ..Options::default()
    };
    let sol = ipopt::solve(&Hs071 { hessian: true }, &options).expect("consistent");
    assert_eq!(sol.status, SolveStatus::MaxIterations);
    assert_eq!(sol.iterations, 2);
}

/// HS071 whose objective panics once x₂ drops below 4.5 (after a few
/// iterations).
struct Panics;

impl Nlp for Panics {
    fn num_variables(&self) -> usize {
        Hs071 { hessian: false }.num_variables()
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        Hs071 { hessian: false }.variable_bounds(l, u)
    }
    fn initial_point(&self, x0: &mut [f64]) {
        Hs071 { hessian: false }.initial_point(x0)
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        Hs071 { hessian: false }.blocks()
    }
    fn objective(&self, x: &[f64]) -> f64 {
        assert!(x[1] > 4.5, "objective evaluated away from the start");
        Hs071 { hessian: false }.objective(x)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        Hs071 { hessian: false }.gradient(x, g)
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        Hs071 { hessian: false }.constraints(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        Hs071 { hessian: false }.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        Hs071 { hessian: false }.jacobian_values(x, v)
    }
}

#[test]
fn panic_in_callback_is_resumed_after_ipopt_returns() {
    let caught = catch_unwind(AssertUnwindSafe(|| {
        ipopt::solve(&Panics, &Options::default())
    }));
    let payload = caught.expect_err("the objective's panic reaches the caller");
    let msg = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .unwrap_or("");
    assert!(msg.contains("away from the start"), "{msg}");
    // The solver is usable again afterwards.
    check_hs071(true, HessianMode::Auto);
}

/// min (x₀ − 1)² + (x₁ − 2)² + x₂² with x₁ fixed at 0 by its bounds, a row
/// with no sides (x₀ + x₁ free, left out for IPOPT), an inequality row with
/// equal sides x₀ − x₂ = 0.5, and x₂ ≤ 10. Solution x = (0.75, 0, 0.25),
/// f = 4.125; multipliers: z₁ = −∂f/∂x₁ = 4, λ(free row) = 0,
/// λ(x₀ − x₂) = −2(x₀ − 1) = 0.5.
struct FixedAndFree;

impl Nlp for FixedAndFree {
    fn num_variables(&self) -> usize {
        3
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&[f64::NEG_INFINITY, 0.0, f64::NEG_INFINITY]);
        upper.copy_from_slice(&[f64::INFINITY, 0.0, 10.0]);
    }
    fn initial_point(&self, x0: &mut [f64]) {
        x0.copy_from_slice(&[3.0, 0.0, -1.0]);
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        vec![ConstraintBlock::inequality(
            "rows",
            9,
            vec![f64::NEG_INFINITY, 0.5],
            vec![f64::INFINITY, 0.5],
        )]
    }
    fn objective(&self, x: &[f64]) -> f64 {
        (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2) + x[2] * x[2]
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[2.0 * (x[0] - 1.0), 2.0 * (x[1] - 2.0), 2.0 * x[2]]);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[x[0] + x[1], x[0] - x[2]]);
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1), (1, 0), (1, 2)]
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) {
        v.copy_from_slice(&[1.0, 1.0, 1.0, -1.0]);
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1), (2, 2)]
    }
    fn hessian_values(&self, _x: &[f64], sigma: f64, _l: &[f64], v: &mut [f64]) {
        v.fill(2.0 * sigma);
    }
}

#[test]
fn fixed_variable_and_free_row() {
    let sol = ipopt::solve(&FixedAndFree, &Options::default()).expect("consistent");
    assert_eq!(sol.status, SolveStatus::Optimal);
    assert!(close(sol.objective, 4.125, 1e-8), "f = {}", sol.objective);
    for (a, b) in sol.x.iter().zip([0.75, 0.0, 0.25]) {
        assert!(close(*a, b, 1e-7), "x = {:?}", sol.x);
    }
    assert_eq!(sol.constraint_multipliers[0], 0.0);
    assert!(
        close(sol.constraint_multipliers[1], 0.5, 1e-7),
        "{:?}",
        sol.constraint_multipliers
    );
    assert!(
        close(sol.bound_multipliers[1], 4.0, 1e-7),
        "{:?}",
        sol.bound_multipliers
    );
    assert!(sol.bound_multipliers[0].abs() < 1e-8 && sol.bound_multipliers[2].abs() < 1e-8);
    assert!(sol.kkt.dual < 1e-8, "{:?}", sol.kkt);
}

/// A square problem (2 variables, 2 equality rows) whose rows are
/// redundant: min (x₀ − x₁)² s.t. x₀ + x₁ = 1, 2x₀ + 2x₁ = 2, from the
/// feasible start (1, 0). IPOPT alone would stop at the start (f = 1), as
/// for a square system; the phantom variable makes it optimise:
/// x* = (½, ½), f* = 0.
struct SquareRedundant;

impl Nlp for SquareRedundant {
    fn num_variables(&self) -> usize {
        2
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(f64::NEG_INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn initial_point(&self, x0: &mut [f64]) {
        x0.copy_from_slice(&[1.0, 0.0]);
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        vec![ConstraintBlock::equality("sum", 0, vec![1.0, 2.0])]
    }
    fn objective(&self, x: &[f64]) -> f64 {
        (x[0] - x[1]).powi(2)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        let d = 2.0 * (x[0] - x[1]);
        g.copy_from_slice(&[d, -d]);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[x[0] + x[1], 2.0 * x[0] + 2.0 * x[1]]);
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1), (1, 0), (1, 1)]
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) {
        v.copy_from_slice(&[1.0, 1.0, 2.0, 2.0]);
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 0), (1, 1)]
    }
    fn hessian_values(&self, _x: &[f64], sigma: f64, _l: &[f64], v: &mut [f64]) {
        v.copy_from_slice(&[2.0 * sigma, -2.0 * sigma, 2.0 * sigma]);
    }
}

#[test]
fn square_problem_with_redundant_rows_is_optimised() {
    for hessian in [HessianMode::Auto, HessianMode::QuasiNewton] {
        let sol = ipopt::solve(
            &SquareRedundant,
            &Options {
                hessian,
                ..Options::default()
            },
        )
        .expect("consistent");
        assert!(sol.status.is_success(), "{hessian:?}: {}", sol.status);
        assert_eq!(sol.x.len(), 2);
        assert!(sol.objective.abs() < 1e-10, "f = {}", sol.objective);
        for v in &sol.x {
            assert!((v - 0.5).abs() < 1e-6, "{:?}", sol.x);
        }
        assert!(sol.kkt.dual < 1e-6, "{:?}", sol.kkt);
    }
}
