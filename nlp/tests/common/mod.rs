//! Test problems shared by the SQP and IPOPT test suites and benches.
//!
//! * [`hs`]: problems of the Hock-Schittkowski collection, written from their
//!   published formulations in W. Hock and K. Schittkowski, *Test Examples
//!   for Nonlinear Programming Codes*, Lecture Notes in Economics and
//!   Mathematical Systems 187, Springer 1981 (optima and standard starting
//!   points as published there and in K. Schittkowski, *An Updated Set of 306
//!   Test Problems for Nonlinear Programming with Validated Optimal
//!   Solutions*, report, Univ. Bayreuth 2009).
//!   [`hs2`] holds the problems added later (HS025 ... HS119), same sources;
//!   `hs::all()` returns both lists in numerical order.
//! * [`extra`]: second-order-cone problems with known solutions, infeasible
//!   problems, and a problem with a redundant equality.
//!
//! Every problem is written once as scalar code over hyper-dual numbers
//! ([`S`]); values, gradients, dense Jacobians and exact Lagrangian
//! Hessians all come from that one definition (forward-mode AD), so a
//! formulation cannot disagree with its own derivatives.
#![allow(dead_code)]

pub mod extra;
pub mod hs;
pub mod hs2;

use humanoid_nlp::{ConstraintBlock, Nlp};
use num_dual::HyperDual64;

/// Scalar type the problems are written in.
pub type S = HyperDual64;

/// A constant of type [`S`].
pub fn k(v: f64) -> S {
    S::from(v)
}

/// A small dense test problem
/// `min f(x)  s.t.  g_E(x) = 0,  lower ≤ g_I(x) ≤ upper,  cones,  x_L ≤ x ≤ x_U`.
///
/// `g` returns the equality rows first (`neq` of them), then the inequality
/// rows (`ineq_lower.len()` of them), then the cone blocks (`cones` gives
/// their dimensions).
#[derive(Clone)]
pub struct TestProblem {
    /// Identifier, e.g. `"hs071"`.
    pub name: &'static str,
    /// Number of variables.
    pub n: usize,
    /// Standard starting point.
    pub x0: Vec<f64>,
    /// Variable lower bounds (`-∞` for none).
    pub xl: Vec<f64>,
    /// Variable upper bounds (`+∞` for none).
    pub xu: Vec<f64>,
    /// Number of equality rows `g_E(x) = 0`.
    pub neq: usize,
    /// Lower sides of the inequality rows.
    pub ineq_lower: Vec<f64>,
    /// Upper sides of the inequality rows.
    pub ineq_upper: Vec<f64>,
    /// Dimensions of the second-order-cone blocks.
    pub cones: Vec<usize>,
    /// Objective.
    pub f: fn(&[S]) -> S,
    /// Constraint rows (equalities, inequalities, cones).
    pub g: fn(&[S]) -> Vec<S>,
    /// Published optimal value.
    pub f_star: f64,
    /// Published optimal point, where given.
    pub x_star: Option<Vec<f64>>,
    /// Whether the exact Hessian is offered to the solver.
    pub exact_hessian: bool,
}

impl TestProblem {
    /// A problem with `n` free variables, no constraints, and start `x0`.
    pub fn new(name: &'static str, x0: Vec<f64>, f: fn(&[S]) -> S, f_star: f64) -> Self {
        let n = x0.len();
        Self {
            name,
            n,
            x0,
            xl: vec![f64::NEG_INFINITY; n],
            xu: vec![f64::INFINITY; n],
            neq: 0,
            ineq_lower: Vec::new(),
            ineq_upper: Vec::new(),
            cones: Vec::new(),
            f,
            g: |_| Vec::new(),
            f_star,
            x_star: None,
            exact_hessian: true,
        }
    }

    /// Sets the constraint function with `neq` equalities and `nge`
    /// inequalities `g_I(x) ≥ 0`.
    pub fn cons(mut self, g: fn(&[S]) -> Vec<S>, neq: usize, nge: usize) -> Self {
        self.g = g;
        self.neq = neq;
        self.ineq_lower = vec![0.0; nge];
        self.ineq_upper = vec![f64::INFINITY; nge];
        self
    }

    /// Sets the two sides of the inequality rows explicitly.
    pub fn sides(mut self, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        self.ineq_lower = lower;
        self.ineq_upper = upper;
        self
    }

    /// Appends second-order-cone blocks of the given dimensions (their rows
    /// come last in `g`).
    pub fn with_cones(mut self, cones: Vec<usize>) -> Self {
        self.cones = cones;
        self
    }

    /// Sets the variable bounds.
    pub fn bounds(mut self, xl: Vec<f64>, xu: Vec<f64>) -> Self {
        self.xl = xl;
        self.xu = xu;
        self
    }

    /// Sets the published optimal point.
    pub fn x_star(mut self, x: Vec<f64>) -> Self {
        self.x_star = Some(x);
        self
    }

    /// Number of constraint rows.
    pub fn m(&self) -> usize {
        self.neq + self.ineq_lower.len() + self.cones.iter().sum::<usize>()
    }

    /// `x` lifted to [`S`], with unit `eps1` in coordinate `i` and unit
    /// `eps2` in coordinate `j` where given.
    fn lift(x: &[f64], i: Option<usize>, j: Option<usize>) -> Vec<S> {
        x.iter()
            .enumerate()
            .map(|(p, &v)| {
                let e1 = if Some(p) == i { 1.0 } else { 0.0 };
                let e2 = if Some(p) == j { 1.0 } else { 0.0 };
                S::new(v, e1, e2, 0.0)
            })
            .collect()
    }

    /// Whether the objective value `f` passes the solution check:
    /// `|f − f*| ≤ rel·max(1, |f*|)`.
    pub fn objective_matches(&self, f: f64, rel: f64) -> bool {
        (f - self.f_star).abs() <= rel * self.f_star.abs().max(1.0)
    }
}

impl Nlp for TestProblem {
    fn num_variables(&self) -> usize {
        self.n
    }

    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.xl);
        upper.copy_from_slice(&self.xu);
    }

    fn initial_point(&self, x0: &mut [f64]) {
        x0.copy_from_slice(&self.x0);
    }

    fn blocks(&self) -> Vec<ConstraintBlock> {
        let mut b = Vec::new();
        if self.neq > 0 {
            b.push(ConstraintBlock::zero("equalities", 0, self.neq));
        }
        if !self.ineq_lower.is_empty() {
            b.push(ConstraintBlock::inequality(
                "inequalities",
                1,
                self.ineq_lower.clone(),
                self.ineq_upper.clone(),
            ));
        }
        for (c, &dim) in self.cones.iter().enumerate() {
            b.push(ConstraintBlock::cone(format!("cone{c}"), 2 + c as u32, dim));
        }
        b
    }

    fn objective(&self, x: &[f64]) -> f64 {
        (self.f)(&Self::lift(x, None, None)).re
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        for (i, gi) in grad.iter_mut().enumerate() {
            *gi = (self.f)(&Self::lift(x, Some(i), None)).eps1;
        }
    }

    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        let v = (self.g)(&Self::lift(x, None, None));
        for (o, s) in g.iter_mut().zip(&v) {
            *o = s.re;
        }
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.m())
            .flat_map(|r| (0..self.n).map(move |c| (r, c)))
            .collect()
    }

    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        let m = self.m();
        for c in 0..self.n {
            let v = (self.g)(&Self::lift(x, Some(c), None));
            for r in 0..m {
                values[r * self.n + c] = v[r].eps1;
            }
        }
    }

    fn has_hessian(&self) -> bool {
        self.exact_hessian
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.n)
            .flat_map(|r| (0..=r).map(move |c| (r, c)))
            .collect()
    }

    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) {
        let mut p = 0;
        for r in 0..self.n {
            for c in 0..=r {
                let xs = Self::lift(x, Some(r), Some(c));
                let mut l = (self.f)(&xs) * sigma;
                for (gi, &li) in (self.g)(&xs).iter().zip(lambda) {
                    l += *gi * li;
                }
                values[p] = l.eps1eps2;
                p += 1;
            }
        }
    }
}

/// How a solve of a test problem ended, judged by what holds on any
/// machine: the floating-point path (BLAS kernels chosen by CPU, MUMPS
/// pivots, quasi-Newton updates) decides which local minimum a nonconvex
/// problem ends at, so the suites count outcomes instead of pinning them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// A successful status and `f` within 1e-6 relative of the published
    /// optimum.
    Reached,
    /// `Optimal` at a KKT point with `f ≥ f* − tol`: another local
    /// minimum (or a stationary point of the same formulation).
    OtherKktPoint,
    /// A status that claims no optimum (`Acceptable`, iteration or time
    /// limit, numerical trouble): allowed, counted as a miss.
    Stopped,
    /// `Optimal` claimed but the KKT residuals are not small, or `f` is
    /// below the published optimum: a wrong answer, never allowed.
    Wrong,
}

/// Largest primal residual (constraint and bound violation) an `Optimal`
/// status may come with.
pub const KKT_PRIMAL_TOL: f64 = 1e-6;

/// Largest unscaled stationarity residual `‖∇f + Jᵀλ + z‖∞` an `Optimal`
/// status may come with, relative to `max(1, |f*|)`: IPOPT and the SQP
/// test a scaled residual at 1e-8 .. 1e-6, so the unscaled one may be up
/// to a factor of the multipliers' size larger.
pub const KKT_DUAL_TOL: f64 = 1e-4;

/// Problems whose published `f*` is not the global minimum on the feasible
/// set, so that `f < f*` at a verified KKT point is no error.
pub const F_STAR_NOT_GLOBAL: &[(&str, &str)] = &[(
    "hs047",
    "the cubic term (x2 − x3)³ lets f fall below the published f* = 0: \
     x = (0.677, 0.726, 1.215, 1.751, 1.477) satisfies the three equalities \
     with f = −0.0267",
)];

/// Problems at whose optimum no constraint qualification holds: there are
/// no multipliers there, so a solver's `Optimal` near it is no KKT
/// certificate (IPOPT stops at f = 0.99979 with the cusp's constraint
/// violated by 1e-12, or with an unscaled dual residual of 0.9). Unless it
/// reaches `f*`, such a run counts as [`Outcome::Stopped`].
pub const NO_CONSTRAINT_QUALIFICATION: &[(&str, &str)] = &[(
    "hs013",
    "the optimum (1, 0) is the cusp of (1 − x1)³ ≥ x2 ≥ 0",
)];

impl TestProblem {
    /// Judges a solution of this problem (see [`Outcome`]).
    pub fn judge(&self, s: &humanoid_nlp::Solution) -> Outcome {
        use humanoid_nlp::SolveStatus;
        let scale = self.f_star.abs().max(1.0);
        if s.status.is_success() && self.objective_matches(s.objective, 1e-6) {
            return Outcome::Reached;
        }
        if s.status != SolveStatus::Optimal
            || NO_CONSTRAINT_QUALIFICATION
                .iter()
                .any(|&(n, _)| n == self.name)
        {
            return Outcome::Stopped;
        }
        let kkt_ok = s.kkt.primal <= KKT_PRIMAL_TOL && s.kkt.dual <= KKT_DUAL_TOL * scale;
        let below = s.objective < self.f_star - 1e-6 * scale
            && !F_STAR_NOT_GLOBAL.iter().any(|&(n, _)| n == self.name);
        if kkt_ok && !below {
            Outcome::OtherKktPoint
        } else {
            Outcome::Wrong
        }
    }
}

/// Tallies a suite run: prints one line per problem and the counts, and
/// checks that no `Optimal` answer is wrong and that at least `min_reached`
/// problems reach the published optimum; gives how many do. The misses are printed, with
/// their reasons where `known` (the reference machine's misses) has one,
/// not asserted: they are one machine's.
pub fn assert_suite(
    label: &str,
    runs: &[(&TestProblem, humanoid_nlp::Solution)],
    min_reached: usize,
    known: &[(&str, &str)],
) -> usize {
    // Each run judged once.
    let judged: Vec<(&TestProblem, &humanoid_nlp::Solution, Outcome)> =
        runs.iter().map(|(p, s)| (*p, s, p.judge(s))).collect();
    let count = |o: Outcome| judged.iter().filter(|j| j.2 == o).count();
    let (reached, other, stopped, wrong) = (
        count(Outcome::Reached),
        count(Outcome::OtherKktPoint),
        count(Outcome::Stopped),
        count(Outcome::Wrong),
    );
    let iterations: usize = runs.iter().map(|(_, s)| s.iterations).sum();
    for &(p, s, o) in &judged {
        println!(
            "{label} {:8} {:>12} {:>4} it  f = {:>18.10e}  f* = {:>18.10e}  primal {:.1e} dual {:.1e}  {o:?}",
            p.name,
            s.status.to_string(),
            s.iterations,
            s.objective,
            p.f_star,
            s.kkt.primal,
            s.kkt.dual,
        );
    }
    let mut misses = Vec::new();
    for &(p, s, o) in &judged {
        if o != Outcome::Reached {
            let why = known
                .iter()
                .find(|k| k.0 == p.name)
                .map_or("not a miss on the reference machine", |k| k.1);
            println!(
                "miss {}: {} f = {:.10e}: {why}",
                p.name, s.status, s.objective
            );
            misses.push(p.name);
        }
    }
    println!(
        "{label}: {reached}/{} reach f* to 1e-6 (at least {min_reached} required), {other} end at \
         another KKT point, {stopped} stop without an optimum, {wrong} wrong; {iterations} \
         iterations; misses on this machine: {misses:?}",
        runs.len()
    );
    let wrong: Vec<String> = judged
        .iter()
        .filter(|j| j.2 == Outcome::Wrong)
        .map(|(p, s, _)| format!("{} f = {} kkt {:?}", p.name, s.objective, s.kkt))
        .collect();
    assert!(
        wrong.is_empty(),
        "{label}: Optimal but not a KKT point at or above f*: {wrong:?}"
    );
    assert!(
        reached >= min_reached,
        "{label}: {reached}/{} reach f*, fewer than {min_reached}",
        runs.len()
    );
    reached
}
