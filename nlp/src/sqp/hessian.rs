//! Hessian models for the QP subproblem.
//!
//! * [`Exact`]: the problem's Lagrangian Hessian `∇²L̃ = s_f ∇²f + Σ λ̃ᵢ sᵢ
//!   ∇²gᵢ` (or the partitioned SR1 model of it), convexified as
//!   `∇²L̃ + δ I` with the smallest `δ` of the sequence `0, δ₀, 8δ₀, …`
//!   (δ₀ = max(δ_prev/3, 1e-20), as in Wächter & Biegler's inertia
//!   correction; without a previous shift `0, 1e-4, 1e-2`, then ×8, so that
//!   a first large shift overshoots the needed one by at most 8, not 100:
//!   a large overshoot makes the steps gradient-like, docs/decisions.md;
//!   `None` beyond 1e20) for which a sparse LDLᵀ (QDLDL with AMD ordering,
//!   no regularisation) has `n` positive pivots, so every QP is convex.
//!   Cost O(nnz(L)) per trial; the symbolic analysis is done once.
//! * The quasi-Newton models live in [`crate::quasi_newton`]: the
//!   partitioned SR1 over the problem's elements (convexified here like
//!   the exact Hessian), or, without elements, a damped BFGS per connected
//!   component of the declared Hessian pattern (one dense block without a
//!   pattern: small problems only).

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

use super::qp::csc_pattern;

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
        let (mat, nz_of) = csc_pattern(dim, dim, &trip);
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
