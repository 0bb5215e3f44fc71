//! Hessian models for the QP subproblem.
//!
//! * [`Exact`]: the problem's Lagrangian Hessian `∇²L̃ = s_f ∇²f + Σ λ̃ᵢ sᵢ
//!   ∇²gᵢ`, convexified as `∇²L̃ + δ I` with the smallest `δ` of the
//!   sequence `0, δ₀, 8δ₀, …` (δ₀ = δ_prev/3, as in Wächter & Biegler's
//!   inertia correction; without a previous shift `1e-4, 1e-2`, then ×8, so
//!   that a first large shift overshoots the needed one by at most 8 and
//!   not 100, which took 620 → 573 iterations over the HS suite) for which a sparse LDLᵀ (QDLDL with AMD
//!   ordering, no regularisation) has `n` positive pivots, so every QP is
//!   convex. Cost O(nnz(L)) per trial; the symbolic analysis is done once.
//! * [`Bfgs`]: damped BFGS (Powell, θ-damping with 0.2) kept separately on
//!   every connected component of the declared Hessian pattern (variables
//!   that never meet in a Hessian entry get separate blocks), so the model
//!   has the problem's block structure; each block is dense in its own
//!   variables only. Without a declared pattern the model is one dense
//!   block (small problems only).

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

/// Upper-triangle pattern `(row ≤ col)` of the exact Hessian model: the
/// declared lower-triangle entries transposed, then the full diagonal.
/// Values are supplied in the same order.
pub fn exact_pattern(n: usize, declared: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut pat: Vec<(usize, usize)> = declared.iter().map(|&(r, c)| (c, r)).collect();
    pat.extend((0..n).map(|j| (j, j)));
    pat
}

/// The exact Hessian with inertia-based convexification.
///
/// The test matrix is the KKT-like matrix
///
/// ```text
///   K = [ H + δI   Cᵀ ]      C: rows of J̃ (equality rows, and inequality
///       [ C       −D  ]         rows and bounds active at the last QP)
/// ```
///
/// with `D = 1e-8` on active rows and `D = 1e8` on inactive ones (which
/// then do not constrain the test). `K` has `n` positive pivots iff
/// `H + δI` is positive definite on the null space of the active rows
/// (Sylvester's law of inertia), which is what the QP step needs.
pub struct Exact {
    n: usize,
    ndecl: usize,
    /// Upper-triangle CSC of `K`.
    mat: CscMatrix<f64>,
    /// Nonzero index in `mat` of every Hessian-pattern entry.
    h_nz: Vec<usize>,
    /// (nonzero index, Jacobian entry, row scale) of the `C` block.
    j_nz: Vec<(usize, usize, usize)>,
    /// Nonzero index of the `C` entries of bound rows.
    b_nz: Vec<usize>,
    /// Nonzero index of the `−D` diagonal, constraint rows then bounds.
    d_nz: Vec<usize>,
    ldl: Option<QDLDLFactorisation<f64>>,
    /// Last successful shift.
    pub delta: f64,
}

impl Exact {
    /// `pattern` as from [`exact_pattern`]; `jac` the Jacobian pattern;
    /// `rows` the constraint rows of `g` taking part in the test; `bounds`
    /// the variables with a finite bound.
    pub fn new(
        n: usize,
        ndecl: usize,
        pattern: &[(usize, usize)],
        jac: &[(usize, usize)],
        rows: &[usize],
        bounds: &[usize],
    ) -> Self {
        let m = rows.len() + bounds.len();
        let mut pos = vec![usize::MAX; jac.iter().map(|e| e.0 + 1).max().unwrap_or(0)];
        for (p, &i) in rows.iter().enumerate() {
            if i < pos.len() {
                pos[i] = p;
            }
        }
        let mut trip: Vec<(usize, usize)> = pattern.to_vec();
        let mut j_src = Vec::new();
        for (k, &(i, j)) in jac.iter().enumerate() {
            if pos[i] != usize::MAX {
                j_src.push((trip.len(), k, i));
                trip.push((j, n + pos[i]));
            }
        }
        let b0 = trip.len();
        for (q, &j) in bounds.iter().enumerate() {
            trip.push((j, n + rows.len() + q));
        }
        let d0 = trip.len();
        for r in 0..m {
            trip.push((n + r, n + r));
        }
        let dim = n + m;
        let mut order: Vec<usize> = (0..trip.len()).collect();
        order.sort_by_key(|&t| (trip[t].1, trip[t].0));
        let mut colptr = vec![0usize; dim + 1];
        let mut rowval = Vec::new();
        let mut nz_of = vec![0usize; trip.len()];
        let mut last = None;
        for &t in &order {
            let (r, c) = trip[t];
            if last != Some((r, c)) {
                rowval.push(r);
                colptr[c + 1] += 1;
                last = Some((r, c));
            }
            nz_of[t] = rowval.len() - 1;
        }
        for c in 0..dim {
            colptr[c + 1] += colptr[c];
        }
        let nnz = rowval.len();
        let mat = CscMatrix::new(dim, dim, colptr, rowval, vec![0.0; nnz]);
        Self {
            n,
            ndecl,
            h_nz: nz_of[..pattern.len()].to_vec(),
            j_nz: j_src.iter().map(|&(t, k, i)| (nz_of[t], k, i)).collect(),
            b_nz: nz_of[b0..d0].to_vec(),
            d_nz: nz_of[d0..].to_vec(),
            mat,
            ldl: None,
            delta: 0.0,
        }
    }

    /// Whether `mat` (values set) has exactly `n` positive pivots.
    fn inertia_ok(&mut self) -> bool {
        let ok = match self.ldl.as_mut() {
            Some(f) => {
                f.update_values(&(0..self.mat.nnz()).collect::<Vec<_>>(), &self.mat.nzval);
                f.refactor().is_ok()
            }
            None => {
                let settings = QDLDLSettingsBuilder::default()
                    .regularize_enable(false)
                    .build()
                    .ok();
                match QDLDLFactorisation::new(&self.mat, settings) {
                    Ok(f) => {
                        self.ldl = Some(f);
                        true
                    }
                    Err(_) => false,
                }
            }
        };
        ok && self
            .ldl
            .as_ref()
            .is_some_and(|f| f.positive_inertia() == self.n && f.D.iter().all(|d| d.is_finite()))
    }

    /// Whether the model with pattern values `vals` is positive definite
    /// (for an instance built without test rows).
    pub fn positive_definite(&mut self, vals: &[f64]) -> bool {
        self.mat.nzval.fill(0.0);
        for (t, &nz) in self.h_nz.iter().enumerate() {
            self.mat.nzval[nz] += vals[t];
        }
        self.inertia_ok()
    }

    /// Given the declared-entry values `hv` (length `ndecl`), the raw
    /// Jacobian values `jv` with the row scaling `row_scale`, and which
    /// test rows (constraint rows then bounds) are active, writes the
    /// model values (declared entries, then the diagonal shift) into `out`
    /// and returns δ; `None` if no shift up to 1e20 passes the test.
    pub fn convexify(
        &mut self,
        hv: &[f64],
        jv: &[f64],
        row_scale: &[f64],
        active: &[bool],
        out: &mut [f64],
    ) -> Option<f64> {
        out[..self.ndecl].copy_from_slice(hv);
        let mut delta = 0.0;
        let first = if self.delta == 0.0 {
            1e-4
        } else {
            (self.delta / 3.0).max(1e-20)
        };
        loop {
            out[self.ndecl..].fill(delta);
            self.mat.nzval.fill(0.0);
            for (t, &nz) in self.h_nz.iter().enumerate() {
                self.mat.nzval[nz] += out[t];
            }
            for &(nz, k, i) in &self.j_nz {
                self.mat.nzval[nz] += jv[k] * row_scale[i];
            }
            for &nz in &self.b_nz {
                self.mat.nzval[nz] = 1.0;
            }
            for (r, &nz) in self.d_nz.iter().enumerate() {
                self.mat.nzval[nz] = if active[r] { -1e-8 } else { -1e8 };
            }
            if self.inertia_ok() {
                self.delta = delta;
                return Some(delta);
            }
            delta = if delta == 0.0 {
                first
            } else if self.delta == 0.0 && delta < 1e-2 {
                delta * 100.0
            } else {
                delta * 8.0
            };
            if delta > 1e20 {
                return None;
            }
        }
    }
}

/// Block-structured damped BFGS.
pub struct Bfgs {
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
            let k = b.len();
            let sb: Vec<f64> = b.iter().map(|&j| s[j]).collect();
            let mut yb: Vec<f64> = b.iter().map(|&j| y[j]).collect();
            let ss: f64 = sb.iter().map(|v| v * v).sum();
            if ss < 1e-24 {
                continue;
            }
            let sy: f64 = sb.iter().zip(&yb).map(|(a, c)| a * c).sum();
            if !*sc && sy > 0.0 {
                // Shanno-Phua initial scaling yᵀy / sᵀy on the first update.
                let yy: f64 = yb.iter().map(|v| v * v).sum();
                let gamma = (yy / sy).clamp(1e-6, 1e6);
                for i in 0..k {
                    for j in 0..k {
                        m[i * k + j] = if i == j { gamma } else { 0.0 };
                    }
                }
                *sc = true;
            }
            let bs: Vec<f64> = (0..k)
                .map(|i| (0..k).map(|j| m[i * k + j] * sb[j]).sum())
                .collect();
            let sbs: f64 = sb.iter().zip(&bs).map(|(a, c)| a * c).sum();
            if sbs <= 1e-300 {
                continue;
            }
            let mut sy = sy;
            if sy < 0.2 * sbs {
                let theta = 0.8 * sbs / (sbs - sy);
                for i in 0..k {
                    yb[i] = theta * yb[i] + (1.0 - theta) * bs[i];
                }
                sy = sb.iter().zip(&yb).map(|(a, c)| a * c).sum();
            }
            if sy <= 1e-300 || !sy.is_finite() {
                continue;
            }
            for i in 0..k {
                for j in 0..k {
                    m[i * k + j] += yb[i] * yb[j] / sy - bs[i] * bs[j] / sbs;
                }
            }
        }
    }
}
