//! The Hessian model of the QP and its convexification.
//!
//! The model is the exact `∇²L̃(xₖ, λₖ)`, or, when the problem declares
//! elements and the exact Hessian is not used (every quasi-Newton mode, and
//! `Auto` or `Exact` without one), the partitioned SR1 model of
//! [`crate::quasi_newton`] assembled at `(s_f, λ̃ₖ sᵢ)`, which takes the
//! same convexification as the exact Hessian; otherwise a damped BFGS per
//! connected component of the declared Hessian pattern (positive definite,
//! no convexification).
//!
//! Clarabel needs a convex QP, so the exact model is made convex in two
//! stages: `δI` until a sparse LDLᵀ of the KKT-like matrix
//! `[H + δI, Cᵀ; C, −D]` (equality and active rows `C`) has `n` positive
//! pivots (H positive definite on their null space, [`Exact::convexify`]),
//! then the augmented-Lagrangian term `μ J̃_Aᵀ J̃_A` with the smallest
//! μ ≤ 1e6 that makes `H + δI + μ J̃_Aᵀ J̃_A` positive definite, where `A`
//! holds the equality rows and the inequality sides whose multiplier is
//! nonzero (the estimated active set) and `c_A` their residuals
//! `g̃ − side`. `H + μ J̃_Aᵀ J̃_A` is positive definite for μ large enough
//! whenever `H` is positive definite on the null space of those rows
//! (Finsler), and the QP solution with the rows active is unchanged (the
//! added term `μ/2 ‖J̃_A d + c_A‖²` vanishes there). The search tries μ
//! from `μ_prev/10` (at least 1e-3) upwards by ×10, or from 0 (then 1e-2,
//! ×10) when `μ_prev` is 0.
//!
//! The QP gains `μ J̃_Aᵀ c_A` in its linear part, so its solution with
//! those rows active (`J̃_A d + c_A = 0`) is the Newton step of the
//! unmodified model; its multipliers are the QP's plus `μ(J̃_A d + c_A)` on
//! the rows of `A` (without that term Clarabel's feasibility error, times
//! μ, stalls the dual residual). The active inequalities belong in `A`:
//! without them a problem whose Lagrangian is indefinite off the active
//! constraints' tangent space (HS104) gives Clarabel a nonconvex QP on
//! every iteration, and the diagonal shifts that rescue it make the steps
//! gradient-like.
//!
//! When no μ ≤ 1e6 makes the rows' term do and the last QP needed more
//! than the model, the bounds that QP kept active join the term
//! (`μ e_j e_jᵀ`, with μ up to 1e8); a model whose term held bounds lets
//! the next one take them too (still only when the rows alone do not do)
//! without waiting for another failed QP. At a vertex-like solution
//! (HS116: 11 active rows and 2 active bounds in 13 variables) the rows
//! alone leave the bilinear Lagrangian indefinite on the variables at
//! their bounds; a model that drops the bounds on the iteration after it
//! needed them gives Clarabel a nonconvex QP every other iteration, and
//! the diagonal shifts that rescue those stall the solve. When no μ helps
//! at all, the QP gets the inertia-corrected model and the QP step
//! (`step.rs`) shifts its diagonal further if Clarabel fails on it.
//!
//! After an accepted step the partitioned SR1 model takes the element
//! gradients' differences and the BFGS model the Lagrangian gradient's
//! difference (at the QP's multipliers).

use std::time::Instant;

use super::hessian::{Exact, exact_pattern};
use super::qp::QpResult;
use super::{Iterate, Point, Sqp, Timing};
use crate::problem::HessianMode;
use crate::quasi_newton::{Bfgs, PartitionedSr1};

/// Largest weight of the augmented-Lagrangian convexification on the
/// constraint rows alone: beyond it the term swamps the QP's conditioning.
const MU_MAX: f64 = 1e6;
/// Largest weight when the active bounds join the term (after QP
/// trouble): a vertex-like solution (HS116: 11 active rows and 2 active
/// bounds in 13 variables) needs weights up to 1e8, and a lower cap leaves
/// Clarabel nonconvex QPs there (figures: docs/decisions.md).
const MU_MAX_BOUNDS: f64 = 1e8;

enum Kind {
    Exact(Box<Exact>),
    Bfgs(Bfgs),
}

/// The Hessian model with its convexification state.
pub struct Model {
    kind: Kind,
    /// The partitioned SR1 model, whose values take the exact model's place.
    sr1: Option<PartitionedSr1>,
    /// Whether the problem's exact Hessian is used.
    exact: bool,
    /// Upper-triangle pattern of the QP's Hessian values `hval`.
    pub hpat: Vec<(usize, usize)>,
    /// Positive-definiteness test of the full model (μ search).
    pd_test: Option<Box<Exact>>,
    /// Entries of `J̃ᵢᵀ J̃ᵢ` for every equality and inequality row:
    /// (row, Jacobian entry a, Jacobian entry b, weight); the inactive
    /// rows' values are zero on each iteration.
    jtj: Vec<(usize, usize, usize, f64)>,
    /// Number of the model's own declared entries (before `jtj`).
    nuser: usize,
    /// Number of declared entries, own and `jtj` (the diagonal follows).
    ndecl: usize,
    /// Values of the declared entries.
    hdecl: Vec<f64>,
    /// The QP's Hessian values on `hpat`.
    pub hval: Vec<f64>,
    /// Weight of the augmented-Lagrangian term.
    pub mu: f64,
    /// Rows of the term: `Some(c_i)` on the rows of `A` (length m).
    pub aug: Vec<Option<f64>>,
    /// The bounds' share of the term: `Some(x_j − bound)` for a bound
    /// active at the last QP, `μ/2 (d_j + x_j − bound)²` on the model's
    /// diagonal (the last n entries of `hpat`).
    pub aug_b: Vec<Option<f64>>,
    /// Whether the bounds may join the augmented-Lagrangian term: the last
    /// iteration's QP needed more than the model, or its term held bounds
    /// already (once a vertex-like active set has needed its bounds, the
    /// next model needs them too; otherwise the models alternate between a
    /// convex one with the bounds and one without them that Clarabel fails
    /// on, HS116).
    pub bounds_may_join: bool,
}

impl Model {
    /// The model `sqp`'s options and problem call for, with its patterns.
    pub fn new(sqp: &Sqp<'_>) -> Self {
        let (n, m) = (sqp.n, sqp.m);
        let exact = sqp.nlp.has_hessian()
            && matches!(sqp.opt.hessian, HessianMode::Auto | HessianMode::Exact);
        // Every quasi-Newton mode keeps the element structure when the
        // problem declares one.
        let use_partitioned = !exact && !sqp.st.elements.is_empty();
        // The partitioned model is indefinite like an exact Hessian and
        // goes through the same convexification.
        let sr1 = use_partitioned.then(|| PartitionedSr1::new(&sqp.st));
        let own: Vec<(usize, usize)> = match &sr1 {
            Some(b) => b.pattern().iter().map(|&(r, c)| (c, r)).collect(),
            None => sqp.st.hessian.clone(),
        };
        let mut jtj: Vec<(usize, usize, usize, f64)> = Vec::new();
        let (kind, hpat, pd_test) = if exact || use_partitioned {
            jtj = aug_pairs(sqp);
            let mut declared = own.clone();
            declared.extend(jtj.iter().map(|&(_, ka, kb, _)| {
                let (ca, cb) = (sqp.st.jacobian[ka].1, sqp.st.jacobian[kb].1);
                (ca.max(cb), ca.min(cb))
            }));
            let pat = exact_pattern(n, &declared);
            let krows = sqp.inertia_rows();
            let kb: Vec<usize> = (0..n)
                .filter(|&j| sqp.st.x_lower[j].is_finite() || sqp.st.x_upper[j].is_finite())
                .collect();
            let e = Exact::new(n, declared.len(), &pat, &sqp.st.jacobian, &krows.0, &kb);
            let pd = Exact::new(n, declared.len(), &pat, &sqp.st.jacobian, &[], &[]);
            (Kind::Exact(Box::new(e)), pat, Some(Box::new(pd)))
        } else {
            let b = Bfgs::new(n, &sqp.st.hessian);
            let pat = b.pattern();
            (Kind::Bfgs(b), pat, None)
        };
        let nuser = own.len();
        let ndecl = nuser + jtj.len();
        Self {
            kind,
            sr1,
            exact,
            hval: vec![0.0; hpat.len()],
            hpat,
            pd_test,
            hdecl: vec![0.0; ndecl],
            jtj,
            nuser,
            ndecl,
            mu: 0.0,
            aug: vec![None; m],
            aug_b: vec![None; n],
            bounds_may_join: false,
        }
    }

    /// The model's name for the log.
    pub fn describe(&self, elements: usize) -> String {
        if self.exact {
            "exact".to_string()
        } else if self.sr1.is_some() {
            format!("partitioned SR1 ({elements} elements)")
        } else {
            "damped BFGS".to_string()
        }
    }

    /// The model's values at `it` into `hval`, convexified; returns the
    /// inertia shift δ, `None` when no shift corrects the inertia.
    pub fn values(&mut self, sqp: &Sqp<'_>, it: &Iterate) -> Option<f64> {
        let mut delta = 0.0;
        let t_model = Instant::now();
        let eval_before = sqp.timing.eval.get();
        match &mut self.kind {
            Kind::Exact(e) => {
                let lam_raw: Vec<f64> = it
                    .lambda
                    .iter()
                    .zip(&sqp.row_scale)
                    .map(|(l, s)| l * s)
                    .collect();
                let nuser = self.nuser;
                match &self.sr1 {
                    Some(b) => b.values(sqp.sf, &lam_raw, &mut self.hdecl[..nuser]),
                    None => {
                        let t = Instant::now();
                        sqp.nlp
                            .hessian_values(&it.p.x, sqp.sf, &lam_raw, &mut self.hdecl[..nuser]);
                        Timing::add(&sqp.timing.eval, t);
                    }
                }
                self.hdecl[nuser..].fill(0.0);
                let (krows, is_eq) = sqp.inertia_rows();
                let mut active: Vec<bool> = krows
                    .iter()
                    .zip(&is_eq)
                    .map(|(&i, &eq)| eq || it.lambda[i].abs() > 1e-8)
                    .collect();
                active.extend(
                    (0..sqp.n)
                        .filter(|&j| sqp.st.x_lower[j].is_finite() || sqp.st.x_upper[j].is_finite())
                        .map(|j| it.zb[j].abs() > 1e-8),
                );
                delta =
                    e.convexify(&self.hdecl, &it.jv, &sqp.row_scale, &active, &mut self.hval)?;
                self.search_mu(sqp, it);
            }
            Kind::Bfgs(b) => b.values(&mut self.hval),
        }
        Timing::add(&sqp.timing.model, t_model);
        sqp.timing
            .model
            .set(sqp.timing.model.get() - (sqp.timing.eval.get() - eval_before));
        Some(delta)
    }

    /// Smallest μ making the model positive definite in the full space
    /// (the rows alone first, the active bounds too only when no μ makes
    /// the rows' term do); μ = 0 and the inertia-corrected model when no μ
    /// helps.
    fn search_mu(&mut self, sqp: &Sqp<'_>, it: &Iterate) {
        let Some(pd) = self.pd_test.as_mut() else {
            return;
        };
        let (n, nuser, ndecl) = (sqp.n, self.nuser, self.ndecl);
        let (p, jv) = (&it.p, &it.jv);
        self.aug = sqp.aug_rows(p, &it.lambda);
        let bounds_active = sqp.aug_bounds(p, &it.zb);
        self.aug_b = vec![None; n];
        let diag0 = self.hval[ndecl..].to_vec();
        let first = if self.mu == 0.0 {
            0.0
        } else {
            (self.mu / 10.0).max(1e-3)
        };
        self.mu = f64::NAN;
        for with_bounds in [false, true] {
            if with_bounds {
                if !self.bounds_may_join || bounds_active.iter().all(Option::is_none) {
                    break;
                }
                self.aug_b.clone_from(&bounds_active);
            }
            let mut trial = first;
            let cap = if with_bounds { MU_MAX_BOUNDS } else { MU_MAX };
            while trial <= cap {
                for (t, &(i, ka, kb, w)) in self.jtj.iter().enumerate() {
                    let s2 = sqp.row_scale[i] * sqp.row_scale[i];
                    let on = if self.aug[i].is_some() { 1.0 } else { 0.0 };
                    self.hval[nuser + t] = on * trial * w * s2 * jv[ka] * jv[kb];
                }
                for (j, &d0) in diag0.iter().enumerate() {
                    let on = if self.aug_b[j].is_some() { 1.0 } else { 0.0 };
                    self.hval[ndecl + j] = d0 + on * trial;
                }
                if pd.positive_definite(&self.hval) {
                    self.mu = trial;
                    break;
                }
                trial = if trial == 0.0 { 1e-2 } else { trial * 10.0 };
            }
            if !self.mu.is_nan() {
                break;
            }
        }
        if self.mu.is_nan() {
            // No μ helps (the model is convex only on the null space of
            // rows the multiplier estimate misses): give Clarabel the
            // inertia-corrected model; the QP step shifts it further if
            // Clarabel fails on it.
            self.hval[nuser..nuser + self.jtj.len()].fill(0.0);
            self.hval[ndecl..].copy_from_slice(&diag0);
            self.aug_b.fill(None);
            self.mu = 0.0;
        }
    }

    /// The QP's linear part `q = ∇f̃ + μ J̃_Aᵀ c_A` (the linear part of
    /// `μ/2 ‖J̃_A d + c_A‖²`, bounds included).
    pub fn qp_gradient(&self, sqp: &Sqp<'_>, it: &Iterate) -> Vec<f64> {
        let mu = self.mu;
        let mut grad_qp = it.grad.clone();
        if mu > 0.0 {
            for (k, &(i, j)) in sqp.st.jacobian.iter().enumerate() {
                if let Some(c) = self.aug[i] {
                    grad_qp[j] += mu * it.jv[k] * sqp.row_scale[i] * c;
                }
            }
            for (j, c) in self.aug_b.iter().enumerate() {
                if let Some(c) = c {
                    grad_qp[j] += mu * c;
                }
            }
        }
        grad_qp
    }

    /// The unmodified model's multipliers from the QP's (see
    /// `Sqp::aug_multipliers`); a bound row's multiplier likewise carries
    /// `μ(d_j + c_j)`, its sign kept.
    pub fn correct_multipliers(&self, sqp: &Sqp<'_>, it: &Iterate, r: &mut QpResult) {
        let mu = self.mu;
        if mu > 0.0 {
            sqp.aug_multipliers(&it.p, &it.jv, &self.aug, mu, r);
            for (j, c) in self.aug_b.iter().enumerate() {
                if let Some(c) = c {
                    let v = r.z[j] + mu * (r.d[j] + c);
                    r.z[j] = if it.zb[j] < 0.0 {
                        v.min(0.0)
                    } else {
                        v.max(0.0)
                    };
                }
            }
        }
    }

    /// `dᵀ(H − μJ̃_AᵀJ̃_A − μ Σ_{bounds} e_j e_jᵀ)d`: the curvature of the
    /// model without the augmented-Lagrangian term, along `d`.
    pub fn curvature(&self, sqp: &Sqp<'_>, jv: &[f64], d: &[f64]) -> f64 {
        let mu = self.mu;
        super::quad(&self.hval, &self.hpat, d)
            - mu * sqp.aug_jd_squared(jv, d, &self.aug)
            - mu * self
                .aug_b
                .iter()
                .zip(d)
                .filter(|(c, _)| c.is_some())
                .map(|(_, v)| v * v)
                .sum::<f64>()
    }

    /// Quasi-Newton update for the step from `it` to `newp` (gradient
    /// `grad_new`, Jacobian values `jv_new`) with the QP's multipliers
    /// `lambda`.
    pub fn update(
        &mut self,
        sqp: &Sqp<'_>,
        it: &Iterate,
        newp: &Point,
        grad_new: &[f64],
        jv_new: &[f64],
        lambda: &[f64],
    ) {
        let t_update = Instant::now();
        if let Some(b) = self.sr1.as_mut() {
            let s: Vec<f64> = newp.x.iter().zip(&it.p.x).map(|(a, b)| a - b).collect();
            let mut g0 = vec![0.0; b.gradient_len()];
            let mut g1 = vec![0.0; b.gradient_len()];
            b.function_gradients(sqp.nlp, &it.p.x, &it.jv, &mut g0);
            b.function_gradients(sqp.nlp, &newp.x, jv_new, &mut g1);
            // The remainder model takes the unscaled objective.
            let dgrad: Vec<f64> = if b.declares_objective() {
                Vec::new()
            } else {
                grad_new
                    .iter()
                    .zip(&it.grad)
                    .map(|(a, b)| (a - b) / sqp.sf)
                    .collect()
            };
            b.update(&s, &g0, &g1, &dgrad);
        }
        match &mut self.kind {
            Kind::Exact(_) => {}
            Kind::Bfgs(b) => {
                let s: Vec<f64> = newp.x.iter().zip(&it.p.x).map(|(a, b)| a - b).collect();
                let l1 = sqp.lagrangian_gradient(grad_new, jv_new, lambda);
                let l0 = sqp.lagrangian_gradient(&it.grad, &it.jv, lambda);
                let y: Vec<f64> = l1.iter().zip(&l0).map(|(a, b)| a - b).collect();
                b.update(&s, &y);
            }
        }
        Timing::add(&sqp.timing.model, t_update);
    }
}

/// The entries of `J̃ᵢᵀ J̃ᵢ` for every equality and inequality row `i`:
/// (row, Jacobian entry a, Jacobian entry b, weight 2 for an off-diagonal
/// pair in the same column, else 1).
fn aug_pairs(sqp: &Sqp<'_>) -> Vec<(usize, usize, usize, f64)> {
    let mut jtj = Vec::new();
    let mut by_row: Vec<Vec<usize>> = vec![Vec::new(); sqp.m];
    for (k, &(i, _)) in sqp.st.jacobian.iter().enumerate() {
        by_row[i].push(k);
    }
    let mut aug_candidates: Vec<usize> = sqp.rows.eq.iter().map(|e| e.0).collect();
    aug_candidates.extend(sqp.rows.sides.iter().map(|s| s.0));
    aug_candidates.sort_unstable();
    aug_candidates.dedup();
    for &i in &aug_candidates {
        let ks = &by_row[i];
        for a in 0..ks.len() {
            for b in a..ks.len() {
                let (ca, cb) = (sqp.st.jacobian[ks[a]].1, sqp.st.jacobian[ks[b]].1);
                let w = if a != b && ca == cb { 2.0 } else { 1.0 };
                jtj.push((i, ks[a], ks[b], w));
            }
        }
    }
    jtj
}

impl Sqp<'_> {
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
}
