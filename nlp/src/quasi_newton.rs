//! Quasi-Newton models of the Lagrangian Hessian, shared by the SQP and,
//! through its Hessian callback, IPOPT.
//!
//! # Partitioned SR1 ([`PartitionedSr1`], Griewank & Toint 1982)
//!
//! A problem that declares its elements ([`Nlp::elements`]) has
//!
//! ```text
//!   L(x, λ) = Σ_e [ σ f_e(x_e) + Σ_{r ∈ rows_e} λ_r g_r(x_e) ] + (affine in x),
//! ```
//!
//! with `x_e = P_e x` the element's distinct variables. The model keeps one
//! small dense matrix per element function, `B_{f_e} ≈ ∇²f_e` and
//! `B_{g_r} ≈ ∇²g_r` (`|x_e|²` each, starting at zero), and assembles
//!
//! ```text
//!   B(σ, λ) = Σ_e P_eᵀ ( σ B_{f_e} + Σ_{r ∈ rows_e} λ_r B_{g_r} ) P_e
//! ```
//!
//! into the union of the `vars_e × vars_e` blocks, so its pattern is the
//! problem's element structure (banded for a collocation NLP) and never one
//! dense `n × n` block. After a step `s` every function model gets the
//! symmetric rank-one update with `s_e = P_e s` and
//! `y = ∇f_e(x + s) − ∇f_e(x)` (from [`Nlp::element_objective_gradient`])
//! or `y = ∇g_r(x + s) − ∇g_r(x)` restricted to `x_e` (Jacobian entries of a
//! row outside its element are constant by the contract and drop out),
//! skipped when `|(y − Bs)ᵀs| < 1e-8 ‖s‖ ‖y − Bs‖` (Nocedal & Wright §6.2).
//!
//! The functions are modelled, not the element Lagrangians: the
//! multipliers change from one iterate to the next, and a model of
//! `∇²L_e` at old multipliers is a model of the wrong matrix. The
//! functions' Hessians do not move with `λ`, and SR1 follows their
//! indefinite curvature (a constraint's Hessian has both signs), which
//! BFGS cannot. The assembled model is therefore indefinite in general;
//! the solvers convexify it exactly as they do an exact Hessian (the SQP's
//! inertia correction and augmented-Lagrangian term, IPOPT's own inertia
//! correction). A damped BFGS per element Lagrangian is not used: on the
//! cart-pole collocation bench it does not converge (figures in
//! docs/decisions.md).
//!
//! When no element carries an objective part, the objective is treated as
//! undeclared: its curvature goes to a remainder model, the damped BFGS
//! over the connected components of the declared Hessian pattern (one
//! dense block over all variables if no pattern is declared), updated with
//! `∇f(x + s) − ∇f(x)` and scaled by `σ`. That keeps the model correct for
//! problems that declare elements only for their constraints.
//!
//! # Block damped BFGS (`Bfgs`, crate-internal)
//!
//! For problems without elements: one dense damped BFGS (Powell θ-damping
//! with 0.2, Shanno–Phua initial scaling) per connected component of the
//! declared Hessian pattern, positive definite by construction.

use crate::problem::{Nlp, Structure};

/// One element of the per-function SR1 model.
#[derive(Clone, Debug)]
struct FunElem {
    /// Distinct global variables, ascending.
    vars: Vec<usize>,
    /// Local slot of each declared variable (declared order).
    decl_slot: Vec<usize>,
    /// Owned rows.
    rows: Vec<usize>,
    /// `(Jacobian entry, local slot)` per owned row (same order as `rows`).
    row_jac: Vec<Vec<(usize, usize)>>,
    objective: bool,
    /// Offset of the element's function gradients in the flat buffer:
    /// the objective part (if any) then each row, `vars.len()` each.
    offset: usize,
    /// Dense model of each function's Hessian (objective part first).
    mats: Vec<Vec<f64>>,
    /// Pattern index of each local upper-triangle pair, row major.
    nz: Vec<usize>,
}

/// Partitioned SR1 model per element function (module docs): one dense
/// SR1 matrix per objective part `f_e` and per owned row `g_r`,
/// assembled with the current objective factor and multipliers,
/// `B = Σ_e P_eᵀ (σ B_{f_e} + Σ_{r ∈ rows_e} λ_r B_{g_r}) P_e`. Indefinite in
/// general: the solver convexifies it like an exact Hessian.
#[derive(Clone, Debug)]
pub struct PartitionedSr1 {
    elems: Vec<FunElem>,
    /// Remainder model of an undeclared objective (scaled by σ).
    rest: Option<(Bfgs, Vec<usize>)>,
    /// Upper-triangle pattern `(row ≤ col)`, sorted, with the diagonal.
    pattern: Vec<(usize, usize)>,
    grad_len: usize,
    scratch: Vec<f64>,
}

impl PartitionedSr1 {
    /// The model of `st.elements` (`st` from [`Structure::of`]).
    pub fn new(st: &Structure) -> Self {
        let n = st.n;
        let mut by_row: Vec<Vec<usize>> = vec![Vec::new(); st.m];
        for (k, &(i, _)) in st.jacobian.iter().enumerate() {
            by_row[i].push(k);
        }
        let mut slot_of = vec![usize::MAX; n];
        let mut elems = Vec::with_capacity(st.elements.len());
        let mut offset = 0;
        let mut max_decl = 0;
        for el in &st.elements {
            let mut vars = el.vars.clone();
            vars.sort_unstable();
            vars.dedup();
            for (s, &j) in vars.iter().enumerate() {
                slot_of[j] = s;
            }
            let decl_slot = el.vars.iter().map(|&j| slot_of[j]).collect();
            let row_jac = el
                .rows
                .iter()
                .map(|&r| {
                    by_row[r]
                        .iter()
                        .filter(|&&k| slot_of[st.jacobian[k].1] != usize::MAX)
                        .map(|&k| (k, slot_of[st.jacobian[k].1]))
                        .collect()
                })
                .collect();
            for &j in &vars {
                slot_of[j] = usize::MAX;
            }
            let k = vars.len();
            let nfun = el.rows.len() + usize::from(el.objective);
            if el.objective {
                max_decl = max_decl.max(el.vars.len());
            }
            elems.push(FunElem {
                vars,
                decl_slot,
                rows: el.rows.clone(),
                row_jac,
                objective: el.objective,
                offset,
                mats: vec![vec![0.0; k * k]; nfun],
                nz: Vec::new(),
            });
            offset += nfun * k;
        }
        let declared_objective = elems.iter().any(|e| e.objective);
        let rest = (!declared_objective).then(|| Bfgs::new(n, &st.hessian));
        let mut pattern: Vec<(usize, usize)> = (0..n).map(|j| (j, j)).collect();
        for e in &elems {
            for (i, &a) in e.vars.iter().enumerate() {
                for &b in &e.vars[i..] {
                    pattern.push((a, b));
                }
            }
        }
        let rest_pat = rest.as_ref().map(Bfgs::pattern).unwrap_or_default();
        pattern.extend_from_slice(&rest_pat);
        pattern.sort_unstable();
        pattern.dedup();
        let find = |p: (usize, usize)| pattern.binary_search(&p).unwrap_or(0);
        for e in &mut elems {
            let mut nz = Vec::with_capacity(e.vars.len() * (e.vars.len() + 1) / 2);
            for (i, &a) in e.vars.iter().enumerate() {
                for &b in &e.vars[i..] {
                    nz.push(find((a, b)));
                }
            }
            e.nz = nz;
        }
        let rest = rest.map(|b| {
            let nz = rest_pat.iter().map(|&p| find(p)).collect();
            (b, nz)
        });
        Self {
            elems,
            rest,
            pattern,
            grad_len: offset,
            scratch: vec![0.0; max_decl],
        }
    }

    /// Upper-triangle pattern `(row ≤ col)`, sorted, with the diagonal.
    pub fn pattern(&self) -> &[(usize, usize)] {
        &self.pattern
    }

    /// Number of elements.
    pub fn elements(&self) -> usize {
        self.elems.len()
    }

    /// Whether some element carries an objective part.
    pub fn declares_objective(&self) -> bool {
        self.rest.is_none()
    }

    /// Length of the flat buffer of function gradients.
    pub fn gradient_len(&self) -> usize {
        self.grad_len
    }

    /// Element `e`'s distinct variables and the dense models of its
    /// functions (objective part first, then its rows in declared order).
    pub fn element(&self, e: usize) -> (&[usize], &[Vec<f64>]) {
        (&self.elems[e].vars, &self.elems[e].mats)
    }

    /// Writes the unscaled gradient of every element function restricted
    /// to its element's variables (layout of [`Self::gradient_len`]), with
    /// `jv` the Jacobian values at `x`.
    pub fn function_gradients(&mut self, nlp: &dyn Nlp, x: &[f64], jv: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (e, el) in self.elems.iter().enumerate() {
            let k = el.vars.len();
            let mut o = el.offset;
            if el.objective {
                let g = &mut self.scratch[..el.decl_slot.len()];
                nlp.element_objective_gradient(e, x, g);
                for (&s, &v) in el.decl_slot.iter().zip(g.iter()) {
                    out[o + s] += v;
                }
                o += k;
            }
            for entries in &el.row_jac {
                for &(t, s) in entries {
                    out[o + s] += jv[t];
                }
                o += k;
            }
        }
    }

    /// SR1 update of every function model with the step `s` and the
    /// function gradients at `x` and `x + s`; `dgrad_f` is the change of
    /// the unscaled objective gradient (used only when the objective is not
    /// declared).
    pub fn update(&mut self, s: &[f64], grad_old: &[f64], grad_new: &[f64], dgrad_f: &[f64]) {
        let mut sb = Vec::new();
        let mut yb = Vec::new();
        for el in &mut self.elems {
            let k = el.vars.len();
            sb.clear();
            sb.extend(el.vars.iter().map(|&j| s[j]));
            for (f, mat) in el.mats.iter_mut().enumerate() {
                let r = el.offset + f * k..el.offset + (f + 1) * k;
                yb.clear();
                yb.extend(
                    grad_new[r.clone()]
                        .iter()
                        .zip(&grad_old[r])
                        .map(|(a, b)| a - b),
                );
                sr1_update(mat, &sb, &yb);
            }
        }
        if let Some((b, _)) = &mut self.rest {
            b.update(s, dgrad_f);
        }
    }

    /// Values of `σ B_f + Σ_r w_r B_r` in the order of [`Self::pattern`];
    /// `w` has length `m` (row multipliers times any row scaling).
    pub fn values(&self, sigma: f64, w: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for el in &self.elems {
            let k = el.vars.len();
            let weights = el
                .objective
                .then_some(sigma)
                .into_iter()
                .chain(el.rows.iter().map(|&r| w[r]));
            for (mat, c) in el.mats.iter().zip(weights) {
                if c == 0.0 {
                    continue;
                }
                let mut t = 0;
                for i in 0..k {
                    for j in i..k {
                        out[el.nz[t]] += c * mat[i * k + j];
                        t += 1;
                    }
                }
            }
        }
        if let Some((b, nz)) = &self.rest {
            let mut v = vec![0.0; nz.len()];
            b.values(&mut v);
            for (&t, &val) in nz.iter().zip(&v) {
                out[t] += sigma * val;
            }
        }
    }
}

/// Damped BFGS update of the dense symmetric `mat` (row major, `k × k`
/// with `k = s.len()`) with step `s` and gradient change `y` (overwritten
/// by the damped `y`): Powell's θ-damping keeps `sᵀy ≥ 0.2 sᵀBs`, so `B`
/// stays positive definite. Skipped when `sᵀs < 1e-24`; on the first update
/// with `sᵀy > 0` (`scaled` false) `B` is first reset to
/// `(yᵀy / sᵀy) I` (clamped to 1e-6..1e6). Returns whether `B` changed.
fn damped_update(mat: &mut [f64], s: &[f64], y: &mut [f64], scaled: &mut bool) -> bool {
    let k = s.len();
    let ss: f64 = s.iter().map(|v| v * v).sum();
    if ss < 1e-24 {
        return false;
    }
    let sy: f64 = s.iter().zip(y.iter()).map(|(a, c)| a * c).sum();
    if !*scaled && sy > 0.0 {
        let yy: f64 = y.iter().map(|v| v * v).sum();
        let gamma = (yy / sy).clamp(1e-6, 1e6);
        for i in 0..k {
            for j in 0..k {
                mat[i * k + j] = if i == j { gamma } else { 0.0 };
            }
        }
        *scaled = true;
    }
    let bs: Vec<f64> = (0..k)
        .map(|i| (0..k).map(|j| mat[i * k + j] * s[j]).sum())
        .collect();
    let sbs: f64 = s.iter().zip(&bs).map(|(a, c)| a * c).sum();
    if sbs <= 1e-300 {
        return false;
    }
    let mut sy = sy;
    if sy < 0.2 * sbs {
        let theta = 0.8 * sbs / (sbs - sy);
        for i in 0..k {
            y[i] = theta * y[i] + (1.0 - theta) * bs[i];
        }
        sy = s.iter().zip(y.iter()).map(|(a, c)| a * c).sum();
    }
    if sy <= 1e-300 || !sy.is_finite() {
        return false;
    }
    for i in 0..k {
        for j in 0..k {
            mat[i * k + j] += y[i] * y[j] / sy - bs[i] * bs[j] / sbs;
        }
    }
    true
}

/// SR1 update of the dense symmetric `mat` with step `s` and gradient
/// change `y`: `B += r rᵀ / (rᵀs)`, `r = y − B s`, skipped when
/// `|rᵀs| < 1e-8 ‖s‖ ‖r‖` (Nocedal & Wright, §6.2). Returns whether `B`
/// changed.
fn sr1_update(mat: &mut [f64], s: &[f64], y: &[f64]) -> bool {
    let k = s.len();
    let ss: f64 = s.iter().map(|v| v * v).sum();
    if ss < 1e-24 {
        return false;
    }
    let r: Vec<f64> = (0..k)
        .map(|i| y[i] - (0..k).map(|j| mat[i * k + j] * s[j]).sum::<f64>())
        .collect();
    let rs: f64 = r.iter().zip(s).map(|(a, c)| a * c).sum();
    let rr: f64 = r.iter().map(|v| v * v).sum();
    if rr == 0.0 || !rs.is_finite() || rs.abs() < 1e-8 * ss.sqrt() * rr.sqrt() {
        return false;
    }
    for i in 0..k {
        for j in 0..k {
            mat[i * k + j] += r[i] * r[j] / rs;
        }
    }
    true
}

/// Block-structured damped BFGS: one dense block per connected component
/// of a declared Hessian pattern (variables that never meet in a Hessian
/// entry get separate blocks); one dense block of all variables when the
/// pattern is empty (small problems only).
#[derive(Clone, Debug)]
pub(crate) struct Bfgs {
    /// Variables of each block.
    blocks: Vec<Vec<usize>>,
    /// Dense row-major matrix of each block.
    mats: Vec<Vec<f64>>,
    /// Whether the block has been scaled after the first update.
    scaled: Vec<bool>,
}

impl Bfgs {
    /// Blocks from the connected components of `declared` (lower-triangle
    /// pattern, n × n); one block of all variables if it is empty.
    pub fn new(n: usize, declared: &[(usize, usize)]) -> Self {
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], mut a: usize) -> usize {
            while p[a] != a {
                p[a] = p[p[a]];
                a = p[a];
            }
            a
        }
        if declared.is_empty() {
            parent.fill(0);
        }
        for &(r, c) in declared {
            let (a, b) = (find(&mut parent, r), find(&mut parent, c));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
        let mut id = vec![usize::MAX; n];
        let mut blocks: Vec<Vec<usize>> = Vec::new();
        for j in 0..n {
            let root = find(&mut parent, j);
            if id[root] == usize::MAX {
                id[root] = blocks.len();
                blocks.push(Vec::new());
            }
            blocks[id[root]].push(j);
        }
        let mats = blocks
            .iter()
            .map(|b| {
                let k = b.len();
                let mut m = vec![0.0; k * k];
                for i in 0..k {
                    m[i * k + i] = 1.0;
                }
                m
            })
            .collect();
        let scaled = vec![false; blocks.len()];
        Self {
            blocks,
            mats,
            scaled,
        }
    }

    /// Upper-triangle pattern of the model (block by block, row ≤ col in
    /// the original numbering), in the order [`Bfgs::values`] writes.
    pub fn pattern(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for b in &self.blocks {
            for (i, &vi) in b.iter().enumerate() {
                for &vj in &b[i..] {
                    p.push((vi.min(vj), vi.max(vj)));
                }
            }
        }
        p
    }

    /// Values in the order of [`Bfgs::pattern`].
    pub fn values(&self, out: &mut [f64]) {
        let mut t = 0;
        for (b, m) in self.blocks.iter().zip(&self.mats) {
            let k = b.len();
            for i in 0..k {
                for j in i..k {
                    out[t] = m[i * k + j];
                    t += 1;
                }
            }
        }
    }

    /// Damped update with step `s` and gradient-of-Lagrangian change `y`
    /// (both length n), block by block.
    pub fn update(&mut self, s: &[f64], y: &[f64]) {
        for ((b, m), sc) in self.blocks.iter().zip(&mut self.mats).zip(&mut self.scaled) {
            let sb: Vec<f64> = b.iter().map(|&j| s[j]).collect();
            let mut yb: Vec<f64> = b.iter().map(|&j| y[j]).collect();
            damped_update(m, &sb, &mut yb, sc);
        }
    }
}
