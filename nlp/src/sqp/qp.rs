//! The elastic QP subproblem and its Clarabel solver.
//!
//! At an iterate `x` (scaled problem, see `sqp.rs`), with Hessian model `H`
//! and penalty `ρ`, the subproblem in the step `d` and elastic slacks is
//!
//! ```text
//!   min  ½ dᵀ H d + ∇f̃ᵀ d + ρ (Σ (p_e + q_e) + Σ w_s + Σ t_c)
//!   s.t. g̃_e + J̃_e d − p_e + q_e = rhs_e        (equality rows, ZeroCone)
//!        g̃_i + J̃_i d − l_i + w_s ≥ 0            (finite lower sides)
//!        u_i − g̃_i − J̃_i d + w_s ≥ 0            (finite upper sides)
//!        x_L − x ≤ d ≤ x_U − x                  (finite bounds only)
//!        p, q, w, t ≥ 0                          (NonnegativeCone)
//!        g̃_B + J̃_B d + t_c e₀ ∈ SOC             (cone blocks)
//! ```
//!
//! which is always feasible (d = 0 with the slacks at the current
//! violations) and whose optimal slacks are the ℓ1 violation of the
//! linearised constraints (Fletcher's Sℓ1QP, SNOPT's elastic mode). Rows
//! with infinite sides are never formed.
//!
//! The same type built with `elastic = false` is the plain QP (no slack
//! columns or rows, `p = q = w = t = 0`): about half the size, and the same
//! solution as the elastic QP whenever the linearisation is consistent and
//! `ρ ≥ ‖λ̃‖∞` (exact penalty). The solver tries it first and only goes
//! elastic when Clarabel reports it infeasible or fails on it. The sparsity
//! of `P` and `A` is fixed at construction, so later iterations only call
//! Clarabel's `update_P/A/q/b` (presolve off), which keeps its symbolic KKT
//! set-up.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Row layout of the scaled constraints, as the QP sees them.
#[derive(Clone, Debug)]
pub struct Rows {
    /// Equality rows: (row of g, scaled right-hand side).
    pub eq: Vec<(usize, f64)>,
    /// One-sided rows: (row of g, scaled side, is_upper).
    pub sides: Vec<(usize, f64, bool)>,
    /// Cone blocks of dimension ≥ 2: (first row of g, dimension).
    pub cones: Vec<(usize, usize)>,
}

impl Rows {
    /// ℓ1 violation and max violation of scaled constraint values `g`.
    pub fn violation(&self, g: &[f64]) -> (f64, f64) {
        let mut l1 = 0.0;
        let mut mx: f64 = 0.0;
        for &(i, r) in &self.eq {
            let e = (g[i] - r).abs();
            l1 += e;
            mx = mx.max(e);
        }
        for &(i, s, up) in &self.sides {
            let e = if up { g[i] - s } else { s - g[i] }.max(0.0);
            l1 += e;
            mx = mx.max(e);
        }
        for &(f, k) in &self.cones {
            let e = cone_violation(&g[f..f + k]);
            l1 += e;
            mx = mx.max(e);
        }
        if l1.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        (l1, mx)
    }
}

/// `max(0, ‖v_{1..}‖ − v_0)`.
pub fn cone_violation(v: &[f64]) -> f64 {
    let norm = v[1..].iter().map(|a| a * a).sum::<f64>().sqrt();
    (norm - v[0]).max(0.0)
}

/// Where a QP matrix value comes from.
struct Source {
    /// Index into the nonzeros of the QP matrix.
    nz: usize,
    /// Index into the Jacobian (or Hessian-model) values.
    k: usize,
    /// Multiplier of that value.
    coef: f64,
}

/// Sorted, deduplicated CSC pattern from triplets; returns the matrix with
/// zero values and, for every triplet, its nonzero index.
pub(super) fn csc_pattern(
    rows: usize,
    cols: usize,
    trip: &[(usize, usize)],
) -> (CscMatrix<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..trip.len()).collect();
    order.sort_by_key(|&t| (trip[t].1, trip[t].0));
    let mut colptr = vec![0usize; cols + 1];
    let mut rowval = Vec::with_capacity(trip.len());
    let mut nz_of = vec![0usize; trip.len()];
    let mut last: Option<(usize, usize)> = None;
    for &t in &order {
        let (r, c) = trip[t];
        if last != Some((r, c)) {
            rowval.push(r);
            colptr[c + 1] += 1;
            last = Some((r, c));
        }
        nz_of[t] = rowval.len() - 1;
    }
    for c in 0..cols {
        colptr[c + 1] += colptr[c];
    }
    let nnz = rowval.len();
    (
        CscMatrix::new(rows, cols, colptr, rowval, vec![0.0; nnz]),
        nz_of,
    )
}

/// Result of one QP solve.
pub struct QpResult {
    /// Step `d` (length n).
    pub d: Vec<f64>,
    /// Multipliers λ̃ of the scaled constraint rows (length m).
    pub lambda: Vec<f64>,
    /// Multipliers z̃ of the bounds (length n).
    pub z: Vec<f64>,
    /// ℓ1 violation of the linearised constraints at `d` (sum of slacks).
    pub lin_violation: f64,
    /// Max-norm violation of the linearised constraints at `d`.
    pub lin_vmax: f64,
    /// Clarabel iterations.
    pub iterations: u32,
}

/// Failure of the QP solver (status other than solved).
#[derive(Debug)]
pub struct QpFailure(pub SolverStatus);

/// The elastic QP with a fixed pattern.
pub struct ElasticQp {
    n: usize,
    m: usize,
    rows: Rows,
    /// Finite lower bounds: (variable, bound).
    lb: Vec<(usize, f64)>,
    /// Finite upper bounds: (variable, bound).
    ub: Vec<(usize, f64)>,
    p: CscMatrix<f64>,
    p_src: Vec<Source>,
    a: CscMatrix<f64>,
    a_const: Vec<f64>,
    a_src: Vec<Source>,
    q: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    /// Row offsets: zero block, sides, bounds lower, bounds upper, slack
    /// nonnegativity, cone blocks.
    off_sides: usize,
    off_lb: usize,
    off_ub: usize,
    off_slack: usize,
    off_cones: usize,
    solver: Option<DefaultSolver<f64>>,
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .max_iter(200)
        .tol_gap_abs(1e-9)
        .tol_gap_rel(1e-9)
        .tol_feas(1e-9)
        .build()
        .unwrap_or_default()
}

impl ElasticQp {
    /// Builds the pattern. `jac` is the Jacobian pattern (m × n), `row_scale`
    /// the row scaling, `hess_upper` the pattern of the Hessian model as
    /// upper-triangle `(row ≤ col)` entries of the n × n step block, in the
    /// order its values are supplied; `elastic` whether the slacks are
    /// formed (without them the QP may be infeasible).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        n: usize,
        m: usize,
        rows: Rows,
        x_lower: &[f64],
        x_upper: &[f64],
        jac: &[(usize, usize)],
        row_scale: &[f64],
        hess_upper: &[(usize, usize)],
        elastic: bool,
    ) -> Self {
        let ne = rows.eq.len();
        let ns = rows.sides.len();
        let nc = rows.cones.len();
        let nslack = if elastic { 2 * ne + ns + nc } else { 0 };
        let nqp = n + nslack;
        let lb: Vec<(usize, f64)> = (0..n)
            .filter(|&j| x_lower[j].is_finite())
            .map(|j| (j, x_lower[j]))
            .collect();
        let ub: Vec<(usize, f64)> = (0..n)
            .filter(|&j| x_upper[j].is_finite())
            .map(|j| (j, x_upper[j]))
            .collect();
        let off_sides = ne;
        let off_lb = off_sides + ns;
        let off_ub = off_lb + lb.len();
        let off_slack = off_ub + ub.len();
        let off_cones = off_slack + nslack;
        let ncone_rows: usize = rows.cones.iter().map(|c| c.1).sum();
        let mqp = off_cones + ncone_rows;

        // Jacobian entries by row of g, so that every QP row built from a
        // constraint row can copy them.
        let mut by_row: Vec<Vec<usize>> = vec![Vec::new(); m];
        for (k, &(r, _)) in jac.iter().enumerate() {
            by_row[r].push(k);
        }
        // Triplets with their value sources.
        let mut trip: Vec<(usize, usize)> = Vec::new();
        let mut tsrc: Vec<Option<(usize, f64)>> = Vec::new();
        let mut tconst: Vec<f64> = Vec::new();
        let mut push = |r: usize, c: usize, src: Option<(usize, f64)>, v: f64| {
            trip.push((r, c));
            tsrc.push(src);
            tconst.push(v);
        };
        for (e, &(i, _)) in rows.eq.iter().enumerate() {
            for &k in &by_row[i] {
                push(e, jac[k].1, Some((k, row_scale[i])), 0.0);
            }
            if elastic {
                push(e, n + 2 * e, None, -1.0);
                push(e, n + 2 * e + 1, None, 1.0);
            }
        }
        for (s, &(i, _, up)) in rows.sides.iter().enumerate() {
            let sign = if up { 1.0 } else { -1.0 };
            for &k in &by_row[i] {
                push(off_sides + s, jac[k].1, Some((k, sign * row_scale[i])), 0.0);
            }
            if elastic {
                push(off_sides + s, n + 2 * ne + s, None, -1.0);
            }
        }
        for (b, &(j, _)) in lb.iter().enumerate() {
            push(off_lb + b, j, None, -1.0);
        }
        for (b, &(j, _)) in ub.iter().enumerate() {
            push(off_ub + b, j, None, 1.0);
        }
        for v in 0..nslack {
            push(off_slack + v, n + v, None, -1.0);
        }
        let mut r0 = off_cones;
        for (c, &(first, dim)) in rows.cones.iter().enumerate() {
            for r in 0..dim {
                for &k in &by_row[first + r] {
                    push(r0 + r, jac[k].1, Some((k, -row_scale[first + r])), 0.0);
                }
            }
            if elastic {
                push(r0, n + 2 * ne + ns + c, None, -1.0);
            }
            r0 += dim;
        }
        let (a, nz_of) = csc_pattern(mqp, nqp, &trip);
        let mut a_const = vec![0.0; a.nnz()];
        let mut a_src = Vec::new();
        for t in 0..trip.len() {
            match tsrc[t] {
                Some((k, coef)) => a_src.push(Source {
                    nz: nz_of[t],
                    k,
                    coef,
                }),
                None => a_const[nz_of[t]] += tconst[t],
            }
        }
        let (p, p_nz) = csc_pattern(nqp, nqp, hess_upper);
        let p_src = p_nz
            .iter()
            .enumerate()
            .map(|(k, &nz)| Source { nz, k, coef: 1.0 })
            .collect();
        let mut cones = Vec::new();
        if ne > 0 {
            cones.push(SupportedConeT::ZeroConeT(ne));
        }
        if off_cones > ne {
            cones.push(SupportedConeT::NonnegativeConeT(off_cones - ne));
        }
        for &(_, dim) in &rows.cones {
            cones.push(SupportedConeT::SecondOrderConeT(dim));
        }
        Self {
            n,
            m,
            rows,
            lb,
            ub,
            p,
            p_src,
            a,
            a_const,
            a_src,
            q: vec![0.0; nqp],
            b: vec![0.0; mqp],
            cones,
            off_sides,
            off_lb,
            off_ub,
            off_slack,
            off_cones,
            solver: None,
        }
    }

    /// Numbers of nonzeros of the QP's `P` (Hessian block) and `A`
    /// (constraint matrix), for logs.
    pub fn nnz(&self) -> (usize, usize) {
        (self.p.nnz(), self.a.nnz())
    }

    /// Writes the data of the QP at the scaled iterate: objective gradient
    /// `grad` (n), scaled constraint values `g` (m), raw Jacobian values
    /// `jac` (declared pattern), Hessian-model values `hess` (pattern given
    /// at construction), the point `x` (n) and the penalty `rho`.
    #[allow(clippy::too_many_arguments)]
    pub fn set(&mut self, grad: &[f64], g: &[f64], jac: &[f64], hess: &[f64], x: &[f64], rho: f64) {
        self.p.nzval.fill(0.0);
        for s in &self.p_src {
            self.p.nzval[s.nz] += s.coef * hess[s.k];
        }
        self.a.nzval.copy_from_slice(&self.a_const);
        for s in &self.a_src {
            self.a.nzval[s.nz] += s.coef * jac[s.k];
        }
        self.q[..self.n].copy_from_slice(grad);
        self.q[self.n..].fill(rho);
        self.set_b(g, x);
    }

    /// Rewrites only the right-hand side from constraint values `g` (used
    /// by the second-order correction, which shifts `g`).
    pub fn set_b(&mut self, g: &[f64], x: &[f64]) {
        let b = &mut self.b;
        for (e, &(i, r)) in self.rows.eq.iter().enumerate() {
            b[e] = r - g[i];
        }
        for (s, &(i, side, up)) in self.rows.sides.iter().enumerate() {
            b[self.off_sides + s] = if up { side - g[i] } else { g[i] - side };
        }
        for (k, &(j, l)) in self.lb.iter().enumerate() {
            b[self.off_lb + k] = x[j] - l;
        }
        for (k, &(j, u)) in self.ub.iter().enumerate() {
            b[self.off_ub + k] = u - x[j];
        }
        b[self.off_slack..self.off_cones].fill(0.0);
        let mut r0 = self.off_cones;
        for &(first, dim) in &self.rows.cones {
            b[r0..r0 + dim].copy_from_slice(&g[first..first + dim]);
            r0 += dim;
        }
    }

    /// Solves the QP with the data last set.
    pub fn solve(&mut self) -> Result<QpResult, QpFailure> {
        let fresh = match self.solver.as_mut() {
            Some(s) => {
                let ok = s.update_P(&self.p.nzval).is_ok()
                    && s.update_A(&self.a.nzval).is_ok()
                    && s.update_q(&self.q).is_ok()
                    && s.update_b(&self.b).is_ok();
                !ok
            }
            None => true,
        };
        if fresh {
            self.solver =
                DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &self.cones, settings())
                    .ok();
        }
        let Some(solver) = self.solver.as_mut() else {
            return Err(QpFailure(SolverStatus::NumericalError));
        };
        solver.solve();
        let sol = &solver.solution;
        if !matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) || sol.x.iter().any(|v| !v.is_finite())
        {
            return Err(QpFailure(sol.status));
        }
        let n = self.n;
        let d = sol.x[..n].to_vec();
        let lin_violation = sol.x[n..].iter().map(|v| v.max(0.0)).sum();
        let zq = &sol.z;
        let mut lambda = vec![0.0; self.m];
        for (e, &(i, _)) in self.rows.eq.iter().enumerate() {
            lambda[i] += zq[e];
        }
        for (s, &(i, _, up)) in self.rows.sides.iter().enumerate() {
            let v = zq[self.off_sides + s];
            lambda[i] += if up { v } else { -v };
        }
        let mut r0 = self.off_cones;
        for &(first, dim) in &self.rows.cones {
            for r in 0..dim {
                lambda[first + r] = -zq[r0 + r];
            }
            r0 += dim;
        }
        let mut z = vec![0.0; n];
        for (k, &(j, _)) in self.lb.iter().enumerate() {
            z[j] -= zq[self.off_lb + k];
        }
        for (k, &(j, _)) in self.ub.iter().enumerate() {
            z[j] += zq[self.off_ub + k];
        }
        Ok(QpResult {
            d,
            lambda,
            z,
            lin_violation,
            lin_vmax: 0.0,
            iterations: sol.iterations,
        })
    }
}
