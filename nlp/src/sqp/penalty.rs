//! The merit function and its penalty parameter ρ.
//!
//! The merit is the exact ℓ1 penalty `φ(x) = f̃(x) + ρ v(x)` with `v` the
//! ℓ1 violation of the scaled constraints (cones: `max(0, ‖g̃₁..‖ − g̃₀)`);
//! ρ starts at 10 and moves by these rules:
//!
//! * A plain QP step raises ρ tenfold until `ρ ≥ ‖λ̃‖∞`: there the elastic
//!   QP has the same solution (exact penalty), which is where the steering
//!   below would take ρ, so plain and elastic steps steer ρ alike.
//! * When the QP step leaves linearised violation (above
//!   `1e-7 + 1e-3 v_max`), a feasibility QP (same constraints, zero
//!   gradient, slack weight 1e6) gives the least violation `v_inf` the
//!   linearisation allows, and ρ is raised tenfold (up to 1e8), the
//!   elastic QP re-solved each time, until the step reaches it (if
//!   `v_inf ≈ 0`) or a tenth of the possible reduction `v − v_inf`
//!   (steering, Byrd, Nocedal & Waltz 2008). Without a feasibility QP
//!   solution the least violation is unknown: the steering asks for a
//!   linearised-feasible step, and the termination tests claim no
//!   infeasibility.
//! * Once an accepted point is feasible and `ρ > 1e3 (1 + ‖λ̃‖∞)`, ρ comes
//!   back down to `10 (1 + ‖λ̃‖∞)`, so that a transient inconsistency does
//!   not freeze ρ at its maximum.

use super::qp::QpResult;

/// Largest penalty parameter.
const RHO_MAX: f64 = 1e8;

/// The penalty parameter of the ℓ1 merit.
pub struct Penalty {
    /// The current ρ.
    pub rho: f64,
}

impl Penalty {
    /// The starting penalty.
    pub fn new() -> Self {
        Self { rho: 10.0 }
    }

    /// The merit `f̃ + ρ v` at the current ρ.
    pub fn merit(&self, f: f64, v: f64) -> f64 {
        f + self.rho * v
    }

    /// Tenfold (at most to the maximum).
    fn raise(&mut self) {
        self.rho = (self.rho * 10.0).min(RHO_MAX);
    }

    /// Raises ρ tenfold until it covers the plain QP's multipliers
    /// `lambda` (`ρ ≥ ‖λ̃‖∞`) or reaches its maximum.
    pub fn cover(&mut self, lambda: &[f64]) {
        let lmax = lambda.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        while self.rho < lmax && self.rho < RHO_MAX {
            self.raise();
        }
    }

    /// Steering on the step `r` at a point of violation `v`: raises ρ and
    /// re-solves the elastic QP (`resolve(ρ)`) until the step achieves the
    /// reduction the feasibility QP's solution `feasibility` shows possible
    /// (see the module doc), ρ reaches its maximum, a re-solve fails or
    /// eight raises are done. Returns whether `r` was replaced.
    pub fn steer(
        &mut self,
        r: &mut QpResult,
        v: f64,
        lin_tol: f64,
        feasibility: Option<QpResult>,
        mut resolve: impl FnMut(f64) -> Option<QpResult>,
    ) -> bool {
        let (vi, vimax) = feasibility.map_or((0.0, 0.0), |f| (f.lin_violation, f.lin_vmax));
        let mut replaced = false;
        for _ in 0..8 {
            let enough = if vimax <= lin_tol {
                r.lin_vmax <= lin_tol
            } else {
                v - r.lin_violation >= 0.1 * (v - vi)
            };
            if enough || self.rho >= RHO_MAX {
                break;
            }
            self.raise();
            match resolve(self.rho) {
                Some(r2) => {
                    *r = r2;
                    replaced = true;
                }
                None => break,
            }
        }
        replaced
    }

    /// Brings ρ back down after an accepted point of largest violation
    /// `vmax` (feasible within `tolerance`), with the step's multipliers
    /// `lambda`.
    pub fn relax(&mut self, vmax: f64, lambda: &[f64], tolerance: f64) {
        let lmax = lambda.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if vmax <= tolerance && self.rho > 1e3 * (1.0 + lmax) {
            self.rho = 10.0 * (1.0 + lmax);
        }
    }
}
