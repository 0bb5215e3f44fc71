//! Projected Gauss-Seidel for the contact impulses of one time step.
//!
//! Unknowns per contact point `k`: `lambda_k = (l_x, l_y, l_n)` (N s,
//! world axes). With `u = u_0 + W lambda` the post-step contact velocities
//! (`u_0 = J v*`, `W = J M^-1 J^T`), each sweep updates, point by point,
//!
//! ```text
//! l_n <- max(0, l_n - (u_n - b_n) / W_nn)                (u_n >= b_n, l_n >= 0)
//! l_t <- clamp(l_t - u_t / W_tt, -mu l_n, mu l_n)        (t = x, y)
//! ```
//!
//! the friction pyramid with the current normal impulse. The result is kept
//! to warm-start the next step. [`Pgs::project`] solves the position
//! projection `W_nn mu >= depth`, `mu >= 0` the same way.

use nalgebra::{DMatrix, DVector};

/// PGS state (warm start).
#[derive(Clone, Debug)]
pub struct Pgs {
    lambda: DVector<f64>,
}

impl Pgs {
    /// For `nc` contact points (`nv` is unused but keeps the signature
    /// explicit about the problem size).
    pub fn new(nc: usize, _nv: usize) -> Self {
        Self {
            lambda: DVector::zeros(3 * nc),
        }
    }

    /// Forgets the warm start.
    pub fn reset(&mut self) {
        self.lambda.fill(0.0);
    }

    fn row_dot(w: &DMatrix<f64>, r: usize, x: &DVector<f64>) -> f64 {
        let mut s = 0.0;
        for c in 0..x.len() {
            s += w[(r, c)] * x[c];
        }
        s
    }

    /// Impulses (3 nc, per point `x, y, n`) for Delassus matrix `w`
    /// (3 nc x 3 nc), free velocities `u0` (3 nc), normal velocity bounds
    /// `bias` (nc), `active` points (nc), friction `mu`, `iterations` sweeps.
    pub fn solve(
        &mut self,
        w: &DMatrix<f64>,
        u0: &DVector<f64>,
        bias: &[f64],
        active: &[bool],
        mu: f64,
        iterations: usize,
    ) -> DVector<f64> {
        for (k, a) in active.iter().enumerate() {
            if !a {
                for r in 0..3 {
                    self.lambda[3 * k + r] = 0.0;
                }
            }
        }
        for _ in 0..iterations {
            for (k, a) in active.iter().enumerate() {
                if !a {
                    continue;
                }
                let n = 3 * k + 2;
                if w[(n, n)] <= 0.0 {
                    continue;
                }
                let un = u0[n] + Self::row_dot(w, n, &self.lambda);
                self.lambda[n] = (self.lambda[n] - (un - bias[k]) / w[(n, n)]).max(0.0);
                let cap = mu * self.lambda[n];
                for t in [3 * k, 3 * k + 1] {
                    if w[(t, t)] <= 0.0 {
                        continue;
                    }
                    let ut = u0[t] + Self::row_dot(w, t, &self.lambda);
                    self.lambda[t] = (self.lambda[t] - ut / w[(t, t)]).clamp(-cap, cap);
                }
            }
        }
        self.lambda.clone()
    }

    /// Normal-only impulses `mu >= 0` (3 nc, zero tangential entries) with
    /// `(W mu)_n >= depth` for the `active` points.
    pub fn project(
        &self,
        w: &DMatrix<f64>,
        depth: &[f64],
        active: &[bool],
        iterations: usize,
    ) -> DVector<f64> {
        let mut m = DVector::zeros(self.lambda.len());
        for _ in 0..iterations {
            for (k, a) in active.iter().enumerate() {
                let n = 3 * k + 2;
                if !a || w[(n, n)] <= 0.0 {
                    continue;
                }
                let r = Self::row_dot(w, n, &m);
                m[n] = (m[n] + (depth[k] - r) / w[(n, n)]).max(0.0);
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit point mass on the ground (W = I): a downward velocity is
    /// cancelled, a tangential one within the cone is stopped, one outside
    /// is reduced by mu times the normal impulse.
    #[test]
    fn point_mass_impulses() {
        let w = DMatrix::identity(3, 3);
        let mut p = Pgs::new(1, 3);
        // The impulse on a pre-impact velocity `u0`, μ = 0.5, 20 sweeps.
        let mut impulse =
            |u0: [f64; 3]| p.solve(&w, &DVector::from_row_slice(&u0), &[0.0], &[true], 0.5, 20);
        let l = impulse([0.1, 0.0, -1.0]);
        assert!((l[2] - 1.0).abs() < 1e-12);
        assert!((l[0] + 0.1).abs() < 1e-12);
        let l = impulse([2.0, 0.0, -1.0]);
        assert!((l[0] + 0.5).abs() < 1e-12);
        // Separating: no impulse.
        let l = impulse([2.0, 0.0, 1.0]);
        assert_eq!(l, DVector::zeros(3));
        let m = p.project(&w, &[0.003], &[true], 10);
        assert!((m[2] - 0.003).abs() < 1e-15);
    }
}
