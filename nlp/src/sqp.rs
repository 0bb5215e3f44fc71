//! Sequential quadratic programming with Clarabel QP subproblems.
//!
//! **Scaling.** At the start point `x₀` the objective and every constraint
//! row are scaled by gradient size (Wächter & Biegler 2006, §3.8):
//! `s_f = min(1, 100/‖∇f(x₀)‖∞)`, `sᵢ = min(1, 100/‖∇gᵢ(x₀)‖∞)` (at least
//! 1e-8), one common factor (the smallest) per cone block so that the cone
//! is preserved. The solver works on `f̃ = s_f f`, `g̃ᵢ = sᵢ gᵢ` (sides
//! scaled alike).
//! Before that, a variable whose start value (projected onto the bounds)
//! exceeds 100 in magnitude is scaled by it, `xⱼ = |x₀ⱼ| x̃ⱼ`
//! (`sqp/scaling.rs`): the whole solve (QP, convexification shifts, step
//! and termination tests) runs in `x̃`, and the solution is reported in
//! `x`. Without it a variable of scale 1e8 in an objective of scale 1
//! (HS054) has curvature below Clarabel's regularisation and a gradient
//! below the termination tolerance long before it is optimal.
//!
//! **Step.** At `xₖ` with multipliers `λₖ` the QP (`sqp/qp.rs`) gives a
//! step `d`, new multipliers and the linearised ℓ1 violation `v_lin(d)`.
//! The plain QP (no slacks) is tried first; if Clarabel finds it infeasible
//! or fails on it the elastic QP is solved instead. A plain step raises ρ
//! tenfold until `ρ ≥ ‖λ̃‖∞`, where the elastic QP has the same solution,
//! so both paths steer ρ alike; the slacks (which double the QP) are paid
//! only where the linearisation is inconsistent.
//! The Hessian model is the exact `∇²L̃(xₖ, λₖ)`, or, when the problem
//! declares elements and the exact Hessian is not used (every
//! quasi-Newton mode, and `Auto` or `Exact` without one), the
//! partitioned SR1 model of [`crate::quasi_newton`] assembled at
//! `(s_f, λ̃ₖ sᵢ)`, which takes the same convexification as the exact
//! Hessian; otherwise a damped BFGS per connected component of the
//! declared Hessian pattern (positive definite, no convexification). Clarabel needs a convex QP,
//! so the exact model is made convex in two stages: `δI` until a sparse
//! LDLᵀ of the KKT-like matrix `[H + δI, Cᵀ; C, −D]` (equality and active
//! rows `C`) has `n` positive pivots (H positive definite on their null
//! space), then the augmented-Lagrangian term `μ J̃_Aᵀ J̃_A` with the
//! smallest μ ≤ 1e6 that makes `H + δI + μ J̃_Aᵀ J̃_A` positive definite,
//! where `A` holds the equality rows and the inequality sides whose
//! multiplier is nonzero (the estimated active set) and `c_A` their
//! residuals `g̃ − side`. The QP gains `μ J̃_Aᵀ c_A` in its linear part, so
//! its solution with those rows active (`J̃_A d + c_A = 0`) is the Newton
//! step of the unmodified model; its multipliers are the QP's plus
//! `μ(J̃_A d + c_A)` on the rows of `A` (without that term Clarabel's
//! feasibility error, times μ, stalls the dual residual). The active
//! inequalities belong in `A`: without them a problem whose Lagrangian is
//! indefinite off the active constraints' tangent space (HS104) gives
//! Clarabel a nonconvex QP on every iteration, and the diagonal shifts that
//! rescue it make the steps gradient-like.
//! When no μ ≤ 1e6 makes the rows' term do and the last QP needed more
//! than the model (below), the bounds that QP kept active join the term
//! (`μ e_j e_jᵀ`, with μ up to 1e8); a model whose term held bounds lets
//! the next one take them too (still only when the rows alone do not do)
//! without waiting for another failed QP. At a vertex-like solution
//! (HS116: 11 active rows and 2 active bounds in 13 variables) the rows
//! alone leave the bilinear Lagrangian indefinite on the variables at
//! their bounds; a model that drops the bounds on the iteration after it
//! needed them gives Clarabel a nonconvex QP every other iteration, and
//! the diagonal shifts that rescue those stall the solve. If
//! Clarabel still fails, or returns a non-stationary point, the diagonal
//! is shifted further and the QP re-solved.
//!
//! **Penalty and elastic mode.** The merit is the exact ℓ1 penalty
//! `φ(x) = f̃(x) + ρ v(x)` with `v` the ℓ1 violation (cones:
//! `max(0, ‖g̃₁..‖ − g̃₀)`). When the QP step leaves linearised violation, a
//! feasibility QP (same constraints, zero gradient, slack weight 1e6) gives
//! the least violation `v_inf` the linearisation allows, and `ρ` is raised
//! tenfold (up to 1e8) until the step reaches it (if `v_inf ≈ 0`) or a tenth
//! of the possible reduction `v − v_inf` (steering, Byrd, Nocedal & Waltz
//! 2008). When `v − v_inf ≤ 1e-6 v` while the largest scaled violation
//! exceeds `max(100 · constraint_tolerance, 1e-6)`, the point is a
//! stationary point of the violation and the problem is reported
//! `Infeasible`; a failed step or line search at such a point is reported
//! `Infeasible` when `v − v_inf ≤ 0.01 v`, else `Acceptable` or
//! `LineSearchFailed` (the method's failure, not the problem's).
//!
//! **Line search.** Backtracking on `φ` with the non-monotone Armijo
//! condition `φ(x + αd) ≤ φ_ref − η α Δ`,
//! `Δ = −∇f̃ᵀd − ½dᵀHd + ρ(v − v_lin(d)) ≥ 0`, `η = 1e-4`, where `φ_ref` is
//! the largest merit (at the current ρ) of the current and the last four
//! iterates (Grippo, Lampariello & Lucidi 1986; Chamberlain et al.'s
//! watchdog in the same spirit), and one second-order correction (the QP
//! re-solved with `g̃(x + d) − J̃d` in place of `g̃(x)`) when the full step
//! is rejected. Both are against the Maratos effect: near a curved feasible
//! set a monotone ℓ1 merit with a large ρ accepts only tiny steps (HS111;
//! figures in docs/decisions.md).
//!
//! **Termination.** On the KKT conditions of the scaled problem at `xₖ` with
//! the QP's multipliers, `∇f̃ + J̃ᵀλ̃ + z̃ = 0` (dual), complementarity of
//! every inequality side, bound and cone, both divided by
//! `s_d = max(1, (‖λ̃‖₁ + ‖z̃‖₁)/(100 (m + n)))`, and on the unscaled primal
//! violation, against [`Options::tolerance`] and
//! [`Options::constraint_tolerance`]; `Acceptable` after 15 consecutive
//! iterates within [`Options::acceptable_tolerance`] (IPOPT's rule).
//! `Optimal` also needs the dual residual without `s_d`, relative to
//! `max(1, ‖∇f̃‖∞)`, within the acceptable tolerance: where no constraint
//! qualification holds the multipliers diverge and `s_d` alone would pass
//! a point that is not stationary (HS013's cusp; figures in
//! docs/decisions.md).
//! Also `Acceptable` when, on 3 consecutive iterates, the QP predicts a
//! merit reduction below the merit's rounding with a step below 1e-6
//! relative to `x` and the KKT conditions hold to the acceptable tolerance
//! (dual relative to the gradient): the step is at the QP's noise level.
//!
//! Every step is O(nnz): Jacobian and Hessian values are copied into
//! fixed-pattern CSC matrices, the LDLᵀ inertia tests reuse one symbolic
//! analysis, and Clarabel keeps its KKT set-up through `update_P/A/q/b`.

mod hessian;
mod qp;
mod scaling;

use std::cell::Cell;
use std::time::Instant;

use crate::problem::{
    BlockKind, HessianMode, KktResiduals, Nlp, Options, ProblemError, Solution, SolveStatus,
    Structure,
};
use crate::quasi_newton::{Bfgs, PartitionedSr1};
use hessian::{Exact, exact_pattern};
use qp::{ElasticQp, QpResult, Rows};
use scaling::VarScaled;

const RHO_MAX: f64 = 1e8;
/// Largest weight of the augmented-Lagrangian convexification on the
/// constraint rows alone.
const MU_MAX: f64 = 1e6;
/// Largest weight when the active bounds join the term (after QP
/// trouble): a vertex-like solution (HS116: 11 active rows and 2 active
/// bounds in 13 variables) needs weights up to 1e8, and a lower cap leaves
/// Clarabel nonconvex QPs there (figures: docs/decisions.md).
const MU_MAX_BOUNDS: f64 = 1e8;
const ARMIJO: f64 = 1e-4;
/// Number of earlier merit values the line search may compare against.
const NONMONOTONE: usize = 4;

/// Solves `nlp` by SQP. `Err` only for an inconsistent declaration (see
/// [`ProblemError`]); how the solve ended is in [`Solution::status`].
pub fn solve(nlp: &dyn Nlp, options: &Options) -> Result<Solution, ProblemError> {
    let st = Structure::of(nlp)?;
    let mut x0 = vec![0.0; st.n];
    nlp.initial_point(&mut x0);
    for (j, v) in x0.iter_mut().enumerate() {
        *v = v.max(st.x_lower[j]).min(st.x_upper[j]);
    }
    let d = scaling::variable_scale(&x0);
    if d.iter().all(|&v| v == 1.0) {
        return Ok(Sqp::new(nlp, st, options).run());
    }
    let (scaled, st) = VarScaled::new(nlp, d, &st);
    let mut sqp = Sqp::new(&scaled, st, options);
    sqp.var_scale = Some(&scaled);
    Ok(sqp.run())
}

enum Model {
    Exact(Box<Exact>),
    Bfgs(Bfgs),
}

/// Wall time per part of a solve (seconds), reported on the log's
/// summary line.
#[derive(Default)]
struct Timing {
    /// Problem callbacks: objective, constraints, gradient, Jacobian,
    /// Hessian.
    eval: Cell<f64>,
    /// Hessian model: inertia correction and convexification, or the
    /// quasi-Newton values and updates (element gradients included).
    model: Cell<f64>,
    /// QP set-up (`update_*`) and Clarabel solves.
    qp: Cell<f64>,
}

impl Timing {
    fn add(c: &Cell<f64>, since: Instant) {
        c.set(c.get() + since.elapsed().as_secs_f64());
    }
}

/// Values at one point of the scaled problem.
#[derive(Clone)]
struct Point {
    x: Vec<f64>,
    f: f64,
    /// Scaled constraint values.
    g: Vec<f64>,
    /// ℓ1 and max violation of the scaled constraints.
    v: f64,
    vmax: f64,
}

struct Sqp<'a> {
    nlp: &'a dyn Nlp,
    st: Structure,
    opt: &'a Options,
    n: usize,
    m: usize,
    sf: f64,
    row_scale: Vec<f64>,
    rows: Rows,
    start: Instant,
    log: Option<crate::problem::LogSink>,
    timing: Timing,
    /// The variable scaling `x = D x̃` when `nlp` is the scaled problem
    /// (`None`: `D = I`); [`Sqp::finish`] reports in the original
    /// variables.
    var_scale: Option<&'a VarScaled<'a>>,
}

impl<'a> Sqp<'a> {
    fn new(nlp: &'a dyn Nlp, st: Structure, opt: &'a Options) -> Self {
        let (n, m) = (st.n, st.m);
        Self {
            nlp,
            n,
            m,
            st,
            opt,
            sf: 1.0,
            row_scale: vec![1.0; m],
            rows: Rows {
                eq: Vec::new(),
                sides: Vec::new(),
                cones: Vec::new(),
            },
            start: Instant::now(),
            log: opt.log.clone(),
            timing: Timing::default(),
            var_scale: None,
        }
    }

    fn say(&self, line: std::fmt::Arguments<'_>) {
        if let Some(sink) = &self.log
            && let Ok(mut w) = sink.lock()
        {
            let _ = writeln!(w, "{line}");
        }
    }

    /// Scaled rows from the blocks and the row scaling.
    fn build_rows(&mut self) {
        let mut rows = Rows {
            eq: Vec::new(),
            sides: Vec::new(),
            cones: Vec::new(),
        };
        for (b, block) in self.st.blocks.iter().enumerate() {
            let o = self.st.block_offsets[b];
            match &block.kind {
                BlockKind::Equality { rhs } => {
                    for (r, &v) in rhs.iter().enumerate() {
                        rows.eq.push((o + r, v * self.row_scale[o + r]));
                    }
                }
                BlockKind::Inequality { lower, upper } => {
                    for r in 0..lower.len() {
                        let s = self.row_scale[o + r];
                        let (l, u) = (lower[r], upper[r]);
                        if l == u {
                            rows.eq.push((o + r, l * s));
                            continue;
                        }
                        if l.is_finite() {
                            rows.sides.push((o + r, l * s, false));
                        }
                        if u.is_finite() {
                            rows.sides.push((o + r, u * s, true));
                        }
                    }
                }
                BlockKind::SecondOrderCone { dim } => {
                    if *dim == 1 {
                        rows.sides.push((o, 0.0, false));
                    } else {
                        rows.cones.push((o, *dim));
                    }
                }
            }
        }
        self.rows = rows;
    }

    /// Evaluates objective and scaled constraints at `x`.
    fn point(&self, x: Vec<f64>) -> Point {
        let t = Instant::now();
        let f = self.nlp.objective(&x) * self.sf;
        let mut g = vec![0.0; self.m];
        self.nlp.constraints(&x, &mut g);
        Timing::add(&self.timing.eval, t);
        for (gi, s) in g.iter_mut().zip(&self.row_scale) {
            *gi *= s;
        }
        let (v, vmax) = self.rows.violation(&g);
        Point { x, f, g, v, vmax }
    }

    /// Raw Jacobian values at `x`.
    fn jacobian(&self, x: &[f64], jv: &mut [f64]) {
        let t = Instant::now();
        self.nlp.jacobian_values(x, jv);
        Timing::add(&self.timing.eval, t);
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        let t = Instant::now();
        self.nlp.gradient(x, grad);
        Timing::add(&self.timing.eval, t);
        for v in grad.iter_mut() {
            *v *= self.sf;
        }
    }

    /// `∇f̃ + J̃ᵀλ̃` (without the bound part) for raw Jacobian values `jv`.
    fn lagrangian_gradient(&self, grad: &[f64], jv: &[f64], lambda: &[f64]) -> Vec<f64> {
        let mut r = grad.to_vec();
        for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
            r[j] += jv[k] * self.row_scale[i] * lambda[i];
        }
        r
    }

    /// `‖H d + q + J̃ᵀλ̃ + z̃‖∞` relative to its largest term: the
    /// stationarity residual of a QP solution.
    fn qp_residual(
        &self,
        hv: &[f64],
        pat: &[(usize, usize)],
        grad: &[f64],
        jv: &[f64],
        r: &QpResult,
    ) -> f64 {
        let res = self.lagrangian_gradient(grad, jv, &r.lambda);
        let mut scale = res.iter().chain(&r.z).fold(0.0f64, |a, v| a.max(v.abs()));
        let mut hd = vec![0.0; self.n];
        for (t, &(i, j)) in pat.iter().enumerate() {
            hd[i] += hv[t] * r.d[j];
            if i != j {
                hd[j] += hv[t] * r.d[i];
            }
        }
        scale = hd.iter().fold(scale, |a, v| a.max(v.abs()));
        let worst = res
            .iter()
            .zip(&r.z)
            .zip(&hd)
            .fold(0.0f64, |a, ((v, z), h)| a.max((v + z + h).abs()));
        worst / (1.0 + scale)
    }

    /// `‖J̃_A d‖²` over the rows `i` with `aug[i] = Some(_)` (the rows of
    /// the augmented-Lagrangian term).
    fn aug_jd_squared(&self, jv: &[f64], d: &[f64], aug: &[Option<f64>]) -> f64 {
        let mut jd = vec![0.0; self.m];
        for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
            jd[i] += jv[k] * self.row_scale[i] * d[j];
        }
        jd.iter()
            .zip(aug)
            .filter(|(_, a)| a.is_some())
            .map(|(v, _)| v * v)
            .sum()
    }

    /// Rows of the augmented-Lagrangian term at `p` with multipliers
    /// `lambda`: `Some(c_i)` with the residual `c_i = g̃_i − side` for every
    /// equality row and every inequality side whose multiplier is nonzero
    /// (the estimated active set), `None` elsewhere (length m).
    fn aug_rows(&self, p: &Point, lambda: &[f64]) -> Vec<Option<f64>> {
        let mut aug = vec![None; self.m];
        for &(i, r) in &self.rows.eq {
            aug[i] = Some(p.g[i] - r);
        }
        for &(i, side, up) in &self.rows.sides {
            let lam = lambda[i];
            if (up && lam > 1e-8) || (!up && lam < -1e-8) {
                aug[i] = Some(p.g[i] - side);
            }
        }
        aug
    }

    /// Bounds of the augmented-Lagrangian term at `p`: `Some(x_j − bound)`
    /// for every finite bound the last QP kept active (`zb[j] < 0`: the
    /// lower one, `> 0`: the upper one), `None` elsewhere (length n). Like
    /// an active row, an active bound removes its variable from the null
    /// space where `H` must be convex, so `μ e_j e_jᵀ` convexifies what the
    /// rows' `J̃ᵀJ̃` cannot (a zero diagonal coupled to other variables, as
    /// on HS116's variables at their bounds).
    fn aug_bounds(&self, p: &Point, zb: &[f64]) -> Vec<Option<f64>> {
        (0..self.n)
            .map(|j| {
                let (l, u) = (self.st.x_lower[j], self.st.x_upper[j]);
                if zb[j] < -1e-8 && l.is_finite() {
                    Some(p.x[j] - l)
                } else if zb[j] > 1e-8 && u.is_finite() {
                    Some(p.x[j] - u)
                } else {
                    None
                }
            })
            .collect()
    }

    /// Multipliers of the unmodified model from those of the QP with the
    /// augmented-Lagrangian term: its stationarity
    /// `(H + μJ̃_AᵀJ̃_A)d + ∇f̃ + μJ̃_Aᵀc_A + J̃ᵀλ̃ + z̃ = 0` is
    /// `Hd + ∇f̃ + J̃ᵀ(λ̃ + μ(J̃_A d + c_A)) + z̃ = 0`, so row `i` of `A`
    /// carries `λ̃ᵢ + μ(J̃ᵢd + cᵢ)` (an inequality side's sign kept). The QP
    /// meets `J̃_A d + c_A = 0` only to Clarabel's feasibility tolerance, and
    /// μ (up to 1e6, 1e8 with the bounds) amplifies that error into the
    /// dual residual of the termination test (HS106 at its optimum; figures
    /// in docs/decisions.md).
    fn aug_multipliers(
        &self,
        p: &Point,
        jv: &[f64],
        aug: &[Option<f64>],
        mu: f64,
        r: &mut QpResult,
    ) {
        let mut jd = vec![0.0; self.m];
        for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
            jd[i] += jv[k] * self.row_scale[i] * r.d[j];
        }
        for &(i, _) in &self.rows.eq {
            if let Some(c) = aug[i] {
                r.lambda[i] += mu * (jd[i] + c);
            }
        }
        for &(i, side, up) in &self.rows.sides {
            let (Some(c), lam) = (aug[i], r.lambda[i]) else {
                continue;
            };
            // Only the side the residual was taken against (`aug_rows`),
            // and only where the QP keeps it active.
            let active = (up && lam > 0.0) || (!up && lam < 0.0);
            if !active || c != p.g[i] - side {
                continue;
            }
            let v = lam + mu * (jd[i] + c);
            r.lambda[i] = if up { v.max(0.0) } else { v.min(0.0) };
        }
    }

    /// Constraint rows in the inertia test (equality and one-sided rows, no
    /// cone rows) and whether each is an equality.
    fn inertia_rows(&self) -> (Vec<usize>, Vec<bool>) {
        let mut rows: Vec<(usize, bool)> = self.rows.eq.iter().map(|e| (e.0, true)).collect();
        rows.extend(self.rows.sides.iter().map(|s| (s.0, false)));
        rows.sort_unstable();
        rows.dedup_by_key(|r| r.0);
        rows.into_iter().unzip()
    }

    /// ℓ1 and max violation of the linearised constraints `g̃ + J̃ d`.
    fn linearised_violation(&self, g: &[f64], jv: &[f64], d: &[f64]) -> (f64, f64) {
        let mut gl = g.to_vec();
        for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
            gl[i] += jv[k] * self.row_scale[i] * d[j];
        }
        self.rows.violation(&gl)
    }

    /// Scaled KKT residuals (dual, complementarity) at `p` with the QP's
    /// multipliers.
    ///
    /// Also returns the dual residual without the multiplier scaling,
    /// relative to `max(1, ‖∇f̃‖∞)`, for the guard on `Optimal`.
    fn kkt(&self, p: &Point, grad: &[f64], jv: &[f64], qp: &QpResult) -> (f64, f64, f64) {
        let mut r = self.lagrangian_gradient(grad, jv, &qp.lambda);
        for (rj, zj) in r.iter_mut().zip(&qp.z) {
            *rj += zj;
        }
        let l1: f64 = qp.lambda.iter().map(|v| v.abs()).sum::<f64>()
            + qp.z.iter().map(|v| v.abs()).sum::<f64>();
        let sd = (l1 / (100.0 * (self.m + self.n).max(1) as f64)).max(1.0);
        let raw = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let gmax = grad.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        let dual = raw / sd;
        let mut comp: f64 = 0.0;
        for &(i, side, up) in &self.rows.sides {
            let lam = qp.lambda[i];
            // Only the multiplier part belonging to this side.
            let part = if up { lam.max(0.0) } else { (-lam).max(0.0) };
            let slack = if up { side - p.g[i] } else { p.g[i] - side };
            comp = comp.max(part * slack.abs());
        }
        for j in 0..self.n {
            let zj = qp.z[j];
            if zj < 0.0 && self.st.x_lower[j].is_finite() {
                comp = comp.max(-zj * (p.x[j] - self.st.x_lower[j]).abs());
            }
            if zj > 0.0 && self.st.x_upper[j].is_finite() {
                comp = comp.max(zj * (self.st.x_upper[j] - p.x[j]).abs());
            }
        }
        for &(f, k) in &self.rows.cones {
            let dot: f64 = (0..k).map(|r| -qp.lambda[f + r] * p.g[f + r]).sum();
            comp = comp.max(dot.abs());
        }
        (dual, comp / sd, raw / gmax)
    }

    fn clamp(&self, x: &mut [f64]) {
        for (j, v) in x.iter_mut().enumerate() {
            *v = v.max(self.st.x_lower[j]).min(self.st.x_upper[j]);
        }
    }

    fn run(mut self) -> Solution {
        let (n, m) = (self.n, self.m);
        let mut x0 = vec![0.0; n];
        self.nlp.initial_point(&mut x0);
        self.clamp(&mut x0);
        let nj = self.st.jacobian.len();
        let mut grad = vec![0.0; n];
        let mut jv = vec![0.0; nj];

        // Gradient-based scaling at the start point.
        self.nlp.gradient(&x0, &mut grad);
        self.nlp.jacobian_values(&x0, &mut jv);
        let gmax = grad.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        self.sf = if gmax.is_finite() && gmax > 100.0 {
            100.0 / gmax
        } else {
            1.0
        };
        let mut rmax = vec![0.0f64; m];
        for (k, &(i, _)) in self.st.jacobian.iter().enumerate() {
            rmax[i] = rmax[i].max(jv[k].abs());
        }
        for (s, &r) in self.row_scale.iter_mut().zip(&rmax) {
            *s = if r.is_finite() && r > 100.0 {
                (100.0 / r).max(1e-8)
            } else {
                1.0
            };
        }
        for (b, block) in self.st.blocks.iter().enumerate() {
            if let BlockKind::SecondOrderCone { .. } = block.kind {
                let (o, e) = (self.st.block_offsets[b], self.st.block_offsets[b + 1]);
                let s = self.row_scale[o..e].iter().fold(1.0f64, |a, &v| a.min(v));
                self.row_scale[o..e].fill(s);
            }
        }
        self.build_rows();

        // Hessian model.
        let use_exact = self.nlp.has_hessian()
            && matches!(self.opt.hessian, HessianMode::Auto | HessianMode::Exact);
        // Every quasi-Newton mode keeps the element structure when the
        // problem declares one.
        let use_partitioned = !use_exact && !self.st.elements.is_empty();
        // The partitioned model is indefinite like an exact Hessian and
        // goes through the same convexification.
        let mut sr1 = use_partitioned.then(|| PartitionedSr1::new(&self.st));
        let own: Vec<(usize, usize)> = match &sr1 {
            Some(b) => b.pattern().iter().map(|&(r, c)| (c, r)).collect(),
            None => self.st.hessian.clone(),
        };
        // Augmented-Lagrangian convexification: Clarabel needs a convex QP,
        // and `H + μ J̃_Aᵀ J̃_A` is positive definite for μ large enough
        // whenever `H` is positive definite on the null space of the
        // equality and active rows (Finsler), while the QP solution with
        // those rows active is unchanged (the added term
        // `μ/2 ‖J̃_A d + c_A‖²` vanishes there). The pairs below are the
        // entries of `J̃ᵢᵀ J̃ᵢ` for every equality and inequality row; the
        // inactive rows' values are zero on each iteration.
        let mut jtj: Vec<(usize, usize, usize, f64)> = Vec::new();
        let (mut model, hpat, mut pd_test) = if use_exact || use_partitioned {
            let mut by_row: Vec<Vec<usize>> = vec![Vec::new(); m];
            for (k, &(i, _)) in self.st.jacobian.iter().enumerate() {
                by_row[i].push(k);
            }
            let mut aug_candidates: Vec<usize> = self.rows.eq.iter().map(|e| e.0).collect();
            aug_candidates.extend(self.rows.sides.iter().map(|s| s.0));
            aug_candidates.sort_unstable();
            aug_candidates.dedup();
            for &i in &aug_candidates {
                let ks = &by_row[i];
                for a in 0..ks.len() {
                    for b in a..ks.len() {
                        let (ca, cb) = (self.st.jacobian[ks[a]].1, self.st.jacobian[ks[b]].1);
                        let w = if a != b && ca == cb { 2.0 } else { 1.0 };
                        jtj.push((i, ks[a], ks[b], w));
                    }
                }
            }
            let mut declared = own.clone();
            declared.extend(jtj.iter().map(|&(_, ka, kb, _)| {
                let (ca, cb) = (self.st.jacobian[ka].1, self.st.jacobian[kb].1);
                (ca.max(cb), ca.min(cb))
            }));
            let pat = exact_pattern(n, &declared);
            let krows = self.inertia_rows();
            let kb: Vec<usize> = (0..n)
                .filter(|&j| self.st.x_lower[j].is_finite() || self.st.x_upper[j].is_finite())
                .collect();
            let e = Exact::new(n, declared.len(), &pat, &self.st.jacobian, &krows.0, &kb);
            let pd = Exact::new(n, declared.len(), &pat, &self.st.jacobian, &[], &[]);
            (Model::Exact(Box::new(e)), pat, Some(Box::new(pd)))
        } else {
            let b = Bfgs::new(n, &self.st.hessian);
            let pat = b.pattern();
            (Model::Bfgs(b), pat, None)
        };
        let nuser = own.len();
        let mut hdecl = vec![0.0; nuser + jtj.len()];
        let mut mu: f64 = 0.0;
        let mut aug: Vec<Option<f64>> = vec![None; m];
        // The bounds' share of the term: `Some(x_j − bound)` for a bound
        // active at the last QP (`zb`), `μ/2 (d_j + x_j − bound)²` on the
        // model's diagonal (which is the last n entries of `hpat`).
        let mut aug_b: Vec<Option<f64>> = vec![None; n];
        // Whether the bounds may join the augmented-Lagrangian term: the
        // last iteration's QP needed more than the model, or its term held
        // bounds already (once a vertex-like active set has needed its
        // bounds, the next model needs them too; otherwise the models
        // alternate between a convex one with the bounds and one without
        // them that Clarabel fails on, HS116).
        let mut bounds_may_join = false;
        let ndecl = nuser + jtj.len();
        let mut hval = vec![0.0; hpat.len()];
        let build_qp = |elastic: bool| {
            ElasticQp::new(
                n,
                m,
                self.rows.clone(),
                &self.st.x_lower,
                &self.st.x_upper,
                &self.st.jacobian,
                &self.row_scale,
                &hpat,
                elastic,
            )
        };
        let mut qp = build_qp(true);
        let mut feas_qp = build_qp(true);
        // Slacks on demand: the plain QP (half the size) first.
        let mut plain_qp = build_qp(false);
        let (pnz, anz) = plain_qp.nnz();
        self.say(format_args!(
            "humanoid-nlp SQP: n = {n}, m = {m}, nnz(J) = {nj}, nnz(H) = {}, QP nnz(P) = {pnz}, nnz(A) = {anz}, Hessian {}",
            self.st.hessian.len(),
            if use_exact {
                "exact".to_string()
            } else if use_partitioned {
                format!("partitioned SR1 ({} elements)", self.st.elements.len())
            } else {
                "damped BFGS".to_string()
            }
        ));
        self.say(format_args!(
            "{:>5} {:>15} {:>10} {:>10} {:>9} {:>15} {:>5} {:>9} {:>8} {:>8} {:>8}",
            "iter",
            "objective",
            "primal",
            "dual",
            "step",
            "merit",
            "qpit",
            "time",
            "delta",
            "mu",
            "rho"
        ));

        let mut p = self.point(x0);
        self.gradient(&p.x, &mut grad);
        self.jacobian(&p.x, &mut jv);
        let mut lambda = vec![0.0; m];
        let mut zb = vec![0.0; n];
        let mut rho: f64 = 10.0;
        let mut status = SolveStatus::MaxIterations;
        let mut iterations = 0;
        let mut last_kkt = (f64::INFINITY, f64::INFINITY);
        let mut alpha = 0.0;
        let mut qp_iters = 0u32;
        let mut acceptable_run = 0;
        let mut stall_run = 0;
        // (f̃, v) of the last accepted iterates, for the non-monotone
        // reference of the line search.
        let mut history: std::collections::VecDeque<(f64, f64)> =
            std::collections::VecDeque::with_capacity(NONMONOTONE);

        if !p.f.is_finite() || !p.v.is_finite() || grad.iter().any(|v| !v.is_finite()) {
            status = SolveStatus::NumericalError;
            return self.finish(status, &p, &lambda, &zb, 0, last_kkt);
        }

        for k in 0..=self.opt.max_iterations {
            iterations = k;
            if let Some(limit) = self.opt.time_limit
                && self.start.elapsed().as_secs_f64() > limit
            {
                status = SolveStatus::TimeLimit;
                break;
            }
            // Hessian model values.
            let mut delta = 0.0;
            let t_model = Instant::now();
            let eval_before = self.timing.eval.get();
            match &mut model {
                Model::Exact(e) => {
                    let lam_raw: Vec<f64> = lambda
                        .iter()
                        .zip(&self.row_scale)
                        .map(|(l, s)| l * s)
                        .collect();
                    match &sr1 {
                        Some(b) => b.values(self.sf, &lam_raw, &mut hdecl[..nuser]),
                        None => {
                            let t = Instant::now();
                            self.nlp
                                .hessian_values(&p.x, self.sf, &lam_raw, &mut hdecl[..nuser]);
                            Timing::add(&self.timing.eval, t);
                        }
                    }
                    hdecl[nuser..].fill(0.0);
                    let (krows, is_eq) = self.inertia_rows();
                    let mut active: Vec<bool> = krows
                        .iter()
                        .zip(&is_eq)
                        .map(|(&i, &eq)| eq || lambda[i].abs() > 1e-8)
                        .collect();
                    active.extend(
                        (0..n)
                            .filter(|&j| {
                                self.st.x_lower[j].is_finite() || self.st.x_upper[j].is_finite()
                            })
                            .map(|j| zb[j].abs() > 1e-8),
                    );
                    match e.convexify(&hdecl, &jv, &self.row_scale, &active, &mut hval) {
                        Some(dl) => delta = dl,
                        None => {
                            status = SolveStatus::NumericalError;
                            break;
                        }
                    }
                    // Smallest μ making the model positive definite in
                    // the full space, trying from μ_prev/10 (at least
                    // 1e-3) upwards by ×10, or from 0 (then 1e-2, ×10)
                    // when μ_prev is 0.
                    if let Some(pd) = pd_test.as_mut() {
                        aug = self.aug_rows(&p, &lambda);
                        let bounds_active = self.aug_bounds(&p, &zb);
                        aug_b = vec![None; n];
                        let diag0 = hval[ndecl..].to_vec();
                        let first = if mu == 0.0 {
                            0.0
                        } else {
                            (mu / 10.0).max(1e-3)
                        };
                        mu = f64::NAN;
                        // The rows alone first; the active bounds too only
                        // when no μ makes the rows' term do.
                        for with_bounds in [false, true] {
                            if with_bounds {
                                if !bounds_may_join || bounds_active.iter().all(Option::is_none) {
                                    break;
                                }
                                aug_b.clone_from(&bounds_active);
                            }
                            let mut trial = first;
                            // μ beyond 1e6 would swamp the QP's conditioning
                            // on the rows alone; with the bounds (only after
                            // QP trouble) up to MU_MAX_BOUNDS.
                            let cap = if with_bounds { MU_MAX_BOUNDS } else { MU_MAX };
                            while trial <= cap {
                                for (t, &(i, ka, kb, w)) in jtj.iter().enumerate() {
                                    let s2 = self.row_scale[i] * self.row_scale[i];
                                    let on = if aug[i].is_some() { 1.0 } else { 0.0 };
                                    hval[nuser + t] = on * trial * w * s2 * jv[ka] * jv[kb];
                                }
                                for j in 0..n {
                                    let on = if aug_b[j].is_some() { 1.0 } else { 0.0 };
                                    hval[ndecl + j] = diag0[j] + on * trial;
                                }
                                if pd.positive_definite(&hval) {
                                    mu = trial;
                                    break;
                                }
                                trial = if trial == 0.0 { 1e-2 } else { trial * 10.0 };
                            }
                            if !mu.is_nan() {
                                break;
                            }
                        }
                        if mu.is_nan() {
                            // No μ helps (the model is convex only on the
                            // null space of rows the multiplier estimate
                            // misses): give Clarabel the inertia-corrected
                            // model; the QP loop below shifts it further if
                            // Clarabel fails on it.
                            hval[nuser..nuser + jtj.len()].fill(0.0);
                            hval[ndecl..].copy_from_slice(&diag0);
                            aug_b.fill(None);
                            mu = 0.0;
                        }
                    }
                }
                Model::Bfgs(b) => b.values(&mut hval),
            }
            Timing::add(&self.timing.model, t_model);
            self.timing
                .model
                .set(self.timing.model.get() - (self.timing.eval.get() - eval_before));

            // QP with penalty steering (Byrd, Nocedal & Waltz 2008): if the
            // step leaves linearised violation, compare with the smallest
            // violation the linearisation allows (a feasibility QP) and raise
            // ρ until the step achieves a tenth of that reduction.
            let zeros = vec![0.0; n];
            // q = ∇f̃ + μ J̃_Aᵀ c_A (the linear part of μ/2 ‖J̃_A d + c_A‖²).
            let mut grad_qp = grad.clone();
            if mu > 0.0 {
                for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
                    if let Some(c) = aug[i] {
                        grad_qp[j] += mu * jv[k] * self.row_scale[i] * c;
                    }
                }
                for (j, c) in aug_b.iter().enumerate() {
                    if let Some(c) = c {
                        grad_qp[j] += mu * c;
                    }
                }
            }
            let lin_tol = 1e-7 + 1e-3 * p.vmax;
            // Which QP gave the step (the second-order correction re-solves
            // the same one).
            let mut from_plain = false;
            let mut attempt = |hval: &[f64], rho: f64, kind: QpKind| -> Option<QpResult> {
                // The feasibility QP has its own Clarabel instance: its data
                // scale differs, and Clarabel keeps its first equilibration.
                let feas = kind == QpKind::Feasibility;
                let q = match kind {
                    QpKind::Feasibility => &mut feas_qp,
                    QpKind::Elastic => &mut qp,
                    QpKind::Plain => &mut plain_qp,
                };
                let gr = if feas { &zeros } else { &grad_qp };
                let t = Instant::now();
                q.set(gr, &p.g, &jv, hval, &p.x, if feas { 1e6 } else { rho });
                let solved = q.solve();
                Timing::add(&self.timing.qp, t);
                match solved {
                    Ok(mut r) => {
                        let (lv, lvmax) = self.linearised_violation(&p.g, &jv, &r.d);
                        r.lin_violation = lv;
                        r.lin_vmax = lvmax;
                        Some(r)
                    }
                    Err(e) => {
                        if kind != QpKind::Plain {
                            self.say(format_args!("      QP failed ({:?})", e.0));
                        }
                        None
                    }
                }
            };
            let mut res = None;
            let mut extra_shift = 0.0;
            let mut v_inf = None;
            let mut fallback = None;
            bounds_may_join = aug_b.iter().any(Option::is_some);
            for pass in 0..8 {
                // Clarabel failed on (or did not converge to a stationary
                // point of) the model as given.
                bounds_may_join |= pass > 0;
                if extra_shift > 0.0 {
                    for (t, &(r, c)) in hpat.iter().enumerate() {
                        if r == c {
                            hval[t] += extra_shift;
                        }
                    }
                    delta += extra_shift;
                }
                extra_shift = if extra_shift == 0.0 {
                    1e-4
                } else {
                    extra_shift * 100.0
                };
                // The plain QP's solution is the elastic one once ρ exceeds
                // its multipliers (exact penalty), which is where the
                // steering below would take ρ: raise ρ the same way.
                let plain = attempt(&hval, rho, QpKind::Plain);
                from_plain = plain.is_some();
                let Some(mut r) = plain.or_else(|| attempt(&hval, rho, QpKind::Elastic)) else {
                    continue;
                };
                if from_plain {
                    let lmax = r.lambda.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                    while rho < lmax && rho < RHO_MAX {
                        rho = (rho * 10.0).min(RHO_MAX);
                    }
                }
                // Negative curvature along the step, or a QP solution that
                // is not stationary (Clarabel on a model that is convex only
                // on the active null space): shift the model and re-solve.
                if quad(&hval, &hpat, &r.d) < 0.0 {
                    continue;
                }
                if self.qp_residual(&hval, &hpat, &grad_qp, &jv, &r) > 1e-6 {
                    fallback = Some(r);
                    continue;
                }
                if r.lin_vmax > lin_tol {
                    // Without a feasibility QP solution the least violation
                    // is unknown: steer on this QP alone, claim nothing.
                    let fr = attempt(&hval, 1.0, QpKind::Feasibility);
                    v_inf = fr.as_ref().map(|f| f.lin_violation);
                    let (vi, vimax) = fr.map_or((0.0, 0.0), |f| (f.lin_violation, f.lin_vmax));
                    for _ in 0..8 {
                        let enough = if vimax <= lin_tol {
                            r.lin_vmax <= lin_tol
                        } else {
                            p.v - r.lin_violation >= 0.1 * (p.v - vi)
                        };
                        if enough || rho >= RHO_MAX {
                            break;
                        }
                        rho = (rho * 10.0).min(RHO_MAX);
                        match attempt(&hval, rho, QpKind::Elastic) {
                            Some(r2) => {
                                r = r2;
                                from_plain = false;
                            }
                            None => break,
                        }
                    }
                }
                qp_iters = r.iterations;
                res = Some(r);
                break;
            }
            let Some(mut r) = res.or(fallback) else {
                // Every shift failed: the multiplier estimate (in the
                // Hessian of the Lagrangian) is the likely culprit after a
                // wild step; drop it (the model is then the objective's
                // Hessian) before giving up.
                if lambda.iter().chain(&zb).any(|&v| v != 0.0) {
                    self.say(format_args!(
                        "      every QP failed: multipliers reset to zero"
                    ));
                    lambda.fill(0.0);
                    zb.fill(0.0);
                    mu = 0.0;
                    continue;
                }
                status = SolveStatus::NumericalError;
                break;
            };
            if mu > 0.0 {
                self.aug_multipliers(&p, &jv, &aug, mu, &mut r);
                // A bound row's multiplier likewise carries μ(d_j + c_j),
                // its sign kept.
                for (j, c) in aug_b.iter().enumerate() {
                    if let Some(c) = c {
                        let v = r.z[j] + mu * (r.d[j] + c);
                        r.z[j] = if zb[j] < 0.0 { v.min(0.0) } else { v.max(0.0) };
                    }
                }
            }

            // Convergence at the current point with the QP multipliers.
            let (dual, comp, dual_rel) = self.kkt(&p, &grad, &jv, &r);
            last_kkt = (dual, comp);
            let unscaled = self.unscaled_violation(&p);
            let primal_ok = unscaled <= self.opt.constraint_tolerance
                && p.vmax <= self.opt.tolerance.max(self.opt.constraint_tolerance);
            self.say(format_args!(
                "{:>5} {:>15.8e} {:>10.3e} {:>10.3e} {:>9.2e} {:>15.8e} {:>5} {:>9.3} {:>8.1e} {:>8.1e} {:>8.1e}",
                k,
                p.f / self.sf,
                unscaled,
                dual,
                alpha,
                p.f + rho * p.v,
                qp_iters,
                self.start.elapsed().as_secs_f64(),
                delta,
                mu,
                rho
            ));
            // The multiplier scaling s_d may relax the dual test down to
            // the acceptable level relative to the gradient, no further:
            // without a constraint qualification (HS013's cusp) the
            // multipliers diverge and s_d alone would pass a point that
            // is not stationary.
            if primal_ok
                && dual <= self.opt.tolerance
                && comp <= self.opt.tolerance
                && dual_rel <= self.opt.acceptable_tolerance
            {
                lambda = r.lambda;
                zb = r.z;
                status = SolveStatus::Optimal;
                break;
            }
            // Acceptable: 15 consecutive iterates within the acceptable
            // tolerance (as IPOPT's acceptable_iter), so a solve that has
            // stalled on noise at that level stops.
            if self.acceptable(unscaled, dual, comp) {
                acceptable_run += 1;
            } else {
                acceptable_run = 0;
            }
            if acceptable_run >= 15 {
                lambda = r.lambda;
                zb = r.z;
                status = SolveStatus::Acceptable;
                break;
            }
            if k == self.opt.max_iterations {
                lambda = r.lambda;
                zb = r.z;
                break;
            }
            // Infeasibility: the linearisation allows no reduction of the
            // violation (a stationary point of v that is not feasible).
            let infeasible_point = p.vmax > (100.0 * self.opt.constraint_tolerance).max(1e-6);
            let stationary_violation =
                infeasible_point && v_inf.is_some_and(|vi| p.v - vi <= 1e-6 * p.v);
            if stationary_violation {
                status = SolveStatus::Infeasible;
                break;
            }
            // When the step or the line search fails at an infeasible point,
            // the point is only called infeasible if the linearisation
            // cannot reduce the violation by more than 1 % either; otherwise
            // the failure is the method's, not the problem's.
            let little_reduction =
                infeasible_point && v_inf.is_some_and(|vi| p.v - vi <= 1e-2 * p.v);

            // Line search on the ℓ1 merit.
            let d = &r.d;
            let dhd = quad(&hval, &hpat, d)
                - mu * self.aug_jd_squared(&jv, d, &aug)
                - mu * aug_b
                    .iter()
                    .zip(d)
                    .filter(|(c, _)| c.is_some())
                    .map(|(_, v)| v * v)
                    .sum::<f64>();
            let gd: f64 = grad.iter().zip(d).map(|(a, b)| a * b).sum();
            let pred = (-gd - 0.5 * dhd + rho * (p.v - r.lin_violation)).max(0.0);
            let phi0 = p.f + rho * p.v;
            let phi_ref = history
                .iter()
                .map(|&(f, v)| f + rho * v)
                .fold(phi0, f64::max);
            let dnorm = d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let xnorm = p.x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            // The model predicts a merit reduction below the merit's own
            // rounding with a step below 1e-6 relative to x, on 3
            // consecutive iterates: no step makes measurable progress.
            // Stop as Acceptable if the KKT conditions hold to the
            // acceptable tolerance relative to the gradient (SNOPT's
            // "requested accuracy could not be achieved"). The dual
            // residual is then `H d` for a step at the QP's noise level
            // (HS114, whose x₂ is about 1.6e4; figures in
            // docs/decisions.md). One or two such iterates are usual just
            // before `Optimal`.
            let step_rel = d
                .iter()
                .zip(&p.x)
                .fold(0.0f64, |a, (di, xi)| a.max(di.abs() / (1.0 + xi.abs())));
            let stalled = pred <= 4.0 * f64::EPSILON * (1.0 + phi0.abs())
                && step_rel <= 1e-6
                && unscaled <= self.opt.acceptable_tolerance
                && comp <= self.opt.acceptable_tolerance
                && dual_rel <= self.opt.acceptable_tolerance;
            stall_run = if stalled { stall_run + 1 } else { 0 };
            if stall_run >= 3 {
                lambda = r.lambda;
                zb = r.z;
                status = SolveStatus::Acceptable;
                break;
            }
            if dnorm <= 1e-14 * (1.0 + xnorm) {
                lambda = r.lambda;
                zb = r.z;
                status = if little_reduction {
                    SolveStatus::Infeasible
                } else if self.acceptable(unscaled, dual, comp) {
                    SolveStatus::Acceptable
                } else {
                    SolveStatus::LineSearchFailed
                };
                break;
            }
            let mut accepted: Option<Point> = None;
            let mut a = 1.0;
            let trial = |a: f64, dir: &[f64]| {
                let mut x: Vec<f64> = p.x.iter().zip(dir).map(|(xi, di)| xi + a * di).collect();
                self.clamp(&mut x);
                self.point(x)
            };
            let ok = |t: &Point, a: f64| {
                let phi = t.f + rho * t.v;
                phi.is_finite() && phi <= phi_ref - ARMIJO * a * pred + 1e-14 * phi0.abs()
            };
            let full = trial(1.0, d);
            if ok(&full, 1.0) {
                accepted = Some(full);
            } else if full.v.is_finite() && r.lin_violation <= 1e-6 * (1.0 + p.v) {
                // Second-order correction: g̃(x + d) − J̃ d as the constant.
                let mut jd = vec![0.0; m];
                for (kk, &(i, j)) in self.st.jacobian.iter().enumerate() {
                    jd[i] += jv[kk] * self.row_scale[i] * d[j];
                }
                let gs: Vec<f64> = full.g.iter().zip(&jd).map(|(a, b)| a - b).collect();
                let q = if from_plain { &mut plain_qp } else { &mut qp };
                let t = Instant::now();
                q.set_b(&gs, &p.x);
                let solved = q.solve();
                Timing::add(&self.timing.qp, t);
                if let Ok(rs) = solved {
                    let t = trial(1.0, &rs.d);
                    if ok(&t, 1.0) {
                        accepted = Some(t);
                    }
                }
            }
            if accepted.is_none() {
                a = 0.5;
                while a > 1e-12 {
                    let t = trial(a, d);
                    if ok(&t, a) {
                        accepted = Some(t);
                        break;
                    }
                    a *= 0.5;
                }
            }
            let Some(newp) = accepted else {
                lambda = r.lambda;
                zb = r.z;
                status = if little_reduction {
                    SolveStatus::Infeasible
                } else if self.acceptable(unscaled, dual, comp) {
                    SolveStatus::Acceptable
                } else {
                    SolveStatus::LineSearchFailed
                };
                break;
            };
            alpha = a;
            let mut grad_new = vec![0.0; n];
            let mut jv_new = vec![0.0; nj];
            self.gradient(&newp.x, &mut grad_new);
            self.jacobian(&newp.x, &mut jv_new);
            if grad_new.iter().chain(&jv_new).any(|v| !v.is_finite()) {
                status = SolveStatus::NumericalError;
                break;
            }
            let t_update = Instant::now();
            if let Some(b) = sr1.as_mut() {
                let s: Vec<f64> = newp.x.iter().zip(&p.x).map(|(a, b)| a - b).collect();
                let mut g0 = vec![0.0; b.gradient_len()];
                let mut g1 = vec![0.0; b.gradient_len()];
                b.function_gradients(self.nlp, &p.x, &jv, &mut g0);
                b.function_gradients(self.nlp, &newp.x, &jv_new, &mut g1);
                // The remainder model takes the unscaled objective.
                let dgrad: Vec<f64> = if b.declares_objective() {
                    Vec::new()
                } else {
                    grad_new
                        .iter()
                        .zip(&grad)
                        .map(|(a, b)| (a - b) / self.sf)
                        .collect()
                };
                b.update(&s, &g0, &g1, &dgrad);
            }
            match &mut model {
                Model::Exact(_) => {}
                Model::Bfgs(b) => {
                    let s: Vec<f64> = newp.x.iter().zip(&p.x).map(|(a, b)| a - b).collect();
                    let l1 = self.lagrangian_gradient(&grad_new, &jv_new, &r.lambda);
                    let l0 = self.lagrangian_gradient(&grad, &jv, &r.lambda);
                    let y: Vec<f64> = l1.iter().zip(&l0).map(|(a, b)| a - b).collect();
                    b.update(&s, &y);
                }
            }
            Timing::add(&self.timing.model, t_update);
            if newp.f < -1e30 {
                p = newp;
                status = SolveStatus::Unbounded;
                break;
            }
            // Let the penalty come back down once feasible, so that a
            // transient inconsistency does not freeze ρ at its maximum.
            let lmax = r.lambda.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if newp.vmax <= self.opt.constraint_tolerance && rho > 1e3 * (1.0 + lmax) {
                rho = 10.0 * (1.0 + lmax);
            }
            if history.len() == NONMONOTONE {
                history.pop_front();
            }
            history.push_back((p.f, p.v));
            lambda = r.lambda;
            zb = r.z;
            p = newp;
            grad = grad_new;
            jv = jv_new;
        }
        self.finish(status, &p, &lambda, &zb, iterations, last_kkt)
    }

    fn acceptable(&self, primal: f64, dual: f64, comp: f64) -> bool {
        let t = self.opt.acceptable_tolerance;
        primal <= t && dual <= t && comp <= t
    }

    /// Largest unscaled violation of constraints and bounds at `p`.
    fn unscaled_violation(&self, p: &Point) -> f64 {
        let g: Vec<f64> =
            p.g.iter()
                .zip(&self.row_scale)
                .map(|(g, s)| g / s)
                .collect();
        self.st
            .block_violations(&g)
            .iter()
            .map(|b| b.max_violation)
            .fold(self.st.bound_violation(&p.x), f64::max)
    }

    fn finish(
        &self,
        status: SolveStatus,
        p: &Point,
        lambda: &[f64],
        z: &[f64],
        iterations: usize,
        kkt: (f64, f64),
    ) -> Solution {
        let g: Vec<f64> =
            p.g.iter()
                .zip(&self.row_scale)
                .map(|(g, s)| g / s)
                .collect();
        let lam: Vec<f64> = lambda
            .iter()
            .zip(&self.row_scale)
            .map(|(l, s)| l * s / self.sf)
            .collect();
        let zz: Vec<f64> = z.iter().map(|v| v / self.sf).collect();
        // Unscaled dual residual at the final point.
        let mut grad = vec![0.0; self.n];
        let mut jv = vec![0.0; self.st.jacobian.len()];
        self.nlp.gradient(&p.x, &mut grad);
        self.nlp.jacobian_values(&p.x, &mut jv);
        for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
            grad[j] += jv[k] * lam[i];
        }
        // In the original variables: x = D x̃, z = z̃/D, ∇ₓL = ∇ₓ̃L / D.
        let (x, zz, dual) = match self.var_scale {
            None => {
                let dual = grad
                    .iter()
                    .zip(&zz)
                    .fold(0.0f64, |a, (r, z)| a.max((r + z).abs()));
                (p.x.clone(), zz, dual)
            }
            Some(s) => {
                let d = s.scale();
                let dual = grad
                    .iter()
                    .zip(&zz)
                    .zip(d)
                    .fold(0.0f64, |a, ((r, z), d)| a.max(((r + z) / d).abs()));
                let zz = zz.iter().zip(d).map(|(z, d)| z / d).collect();
                (s.unscale(&p.x), zz, dual)
            }
        };
        let block_violations = self.st.block_violations(&g);
        let primal = block_violations
            .iter()
            .map(|b| b.max_violation)
            .fold(self.st.bound_violation(&p.x), f64::max);
        let solution = Solution {
            status,
            objective: p.f / self.sf,
            x,
            constraints: g,
            constraint_multipliers: lam,
            bound_multipliers: zz,
            iterations,
            kkt: KktResiduals {
                primal,
                dual,
                complementarity: kkt.1 * self.sf.recip(),
            },
            block_violations,
            solve_time: self.start.elapsed().as_secs_f64(),
        };
        let (e, h, q) = (
            self.timing.eval.get(),
            self.timing.model.get(),
            self.timing.qp.get(),
        );
        self.say(format_args!(
            "SQP: {} after {} iterations, objective {:.10e}, primal {:.2e}, dual {:.2e}, {:.3} s \
             (evaluations {e:.4} s, Hessian model {h:.4} s, QP {q:.4} s)",
            status, iterations, solution.objective, primal, dual, solution.solve_time
        ));
        solution
    }
}

/// Which of the three QP instances to solve.
#[derive(Clone, Copy, PartialEq, Eq)]
enum QpKind {
    /// Without slacks (may be infeasible).
    Plain,
    /// With elastic slacks at the penalty ρ.
    Elastic,
    /// Elastic, zero gradient, slack weight 1e6: the least linearised
    /// violation.
    Feasibility,
}

/// `dᵀ H d` for upper-triangle model values `hv` on pattern `pat`.
fn quad(hv: &[f64], pat: &[(usize, usize)], d: &[f64]) -> f64 {
    pat.iter()
        .zip(hv)
        .map(|(&(r, c), &h)| {
            if r == c {
                h * d[r] * d[c]
            } else {
                2.0 * h * d[r] * d[c]
            }
        })
        .sum()
}
