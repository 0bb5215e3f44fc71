//! The termination tests and the choice of the final status.
//!
//! The tests run at `xₖ` with the QP's multipliers, before the line search.
//! The KKT conditions are those of the scaled problem:
//! `∇f̃ + J̃ᵀλ̃ + z̃ = 0` (dual) and complementarity of every inequality side,
//! bound and cone, both divided by
//! `s_d = max(1, (‖λ̃‖₁ + ‖z̃‖₁)/(100 (m + n)))`, with the unscaled primal
//! violation, against [`Options::tolerance`] and
//! [`Options::constraint_tolerance`]. In this order:
//!
//! * `Optimal` when those hold and the dual residual without `s_d`,
//!   relative to `max(1, ‖∇f̃‖∞)`, is within [`Options::acceptable_tolerance`]:
//!   where no constraint qualification holds the multipliers diverge and
//!   `s_d` alone would pass a point that is not stationary (HS013's cusp;
//!   figures in docs/decisions.md).
//! * `Acceptable` after 15 consecutive iterates within the acceptable
//!   tolerance (IPOPT's `acceptable_iter`), so that a solve stalled on
//!   noise at that level stops.
//! * `MaxIterations` at the iteration limit.
//! * `Infeasible` when the linearisation allows no reduction of the
//!   violation, `v − v_inf ≤ 1e-6 v` with the least linearised violation
//!   `v_inf` of the feasibility QP (`penalty.rs`), while the largest scaled
//!   violation exceeds `max(100 · constraint_tolerance, 1e-6)`: a
//!   stationary point of the violation that is not feasible.
//! * `Acceptable` when, on 3 consecutive iterates, the QP predicts a merit
//!   reduction below the merit's rounding (`4 ε (1 + |φ|)`) with a step
//!   below 1e-6 relative to `x` and the KKT conditions hold to the
//!   acceptable tolerance (dual relative to the gradient): no step makes
//!   measurable progress, and the dual residual is then `H d` for a step at
//!   the QP's noise level (SNOPT's "requested accuracy could not be
//!   achieved"; HS114, whose x₂ is about 1.6e4). One or two such iterates
//!   are usual just before `Optimal`, hence the three.
//! * A failed step (`‖d‖∞ ≤ 1e-14 (1 + ‖x‖∞)`) or line search ends the
//!   solve `Infeasible` when the point is infeasible as above and the
//!   linearisation cannot reduce the violation by more than 1 %
//!   (`v − v_inf ≤ 0.01 v`), else `Acceptable` within the acceptable
//!   tolerance, else `LineSearchFailed`: the failure is then the method's,
//!   not the problem's.
//!
//! All but the infeasibility stop report the QP's multipliers.
//!
//! [`Options::tolerance`]: crate::problem::Options::tolerance
//! [`Options::constraint_tolerance`]: crate::problem::Options::constraint_tolerance
//! [`Options::acceptable_tolerance`]: crate::problem::Options::acceptable_tolerance

use super::line_search::Armijo;
use super::qp::QpResult;
use super::{Point, Sqp};
use crate::problem::SolveStatus;

/// KKT residuals at a point with the QP's multipliers.
pub struct Kkt {
    /// Scaled dual residual (divided by `s_d`).
    pub dual: f64,
    /// Scaled complementarity (divided by `s_d`).
    pub comp: f64,
    /// Dual residual without `s_d`, relative to `max(1, ‖∇f̃‖∞)`.
    dual_rel: f64,
    /// Largest unscaled violation of constraints and bounds.
    pub unscaled: f64,
}

/// How a solve stops.
pub struct Stop {
    /// The final status.
    pub status: SolveStatus,
    /// Whether the solution reports the QP's multipliers (else the last
    /// iterate's).
    pub with_qp_multipliers: bool,
}

impl Stop {
    fn with_qp(status: SolveStatus) -> Option<Self> {
        Some(Self {
            status,
            with_qp_multipliers: true,
        })
    }
}

/// The consecutive-iterate counts of the `Acceptable` tests.
#[derive(Default)]
pub struct Termination {
    acceptable_run: usize,
    stall_run: usize,
}

impl Termination {
    /// The tests at the point `p` with the QP's residuals `kkt` on
    /// iteration `k`: `Optimal`, `Acceptable` (15 iterates), the iteration
    /// limit and a stationary point of the violation.
    pub fn at_point(
        &mut self,
        sqp: &Sqp<'_>,
        kkt: &Kkt,
        p: &Point,
        v_inf: Option<f64>,
        k: usize,
    ) -> Option<Stop> {
        let opt = sqp.opt;
        let primal_ok = kkt.unscaled <= opt.constraint_tolerance
            && p.vmax <= opt.tolerance.max(opt.constraint_tolerance);
        if primal_ok
            && kkt.dual <= opt.tolerance
            && kkt.comp <= opt.tolerance
            && kkt.dual_rel <= opt.acceptable_tolerance
        {
            return Stop::with_qp(SolveStatus::Optimal);
        }
        if sqp.acceptable(kkt.unscaled, kkt.dual, kkt.comp) {
            self.acceptable_run += 1;
        } else {
            self.acceptable_run = 0;
        }
        if self.acceptable_run >= 15 {
            return Stop::with_qp(SolveStatus::Acceptable);
        }
        if k == opt.max_iterations {
            return Stop::with_qp(SolveStatus::MaxIterations);
        }
        let stationary_violation =
            infeasible_point(sqp, p) && v_inf.is_some_and(|vi| p.v - vi <= 1e-6 * p.v);
        if stationary_violation {
            return Some(Stop {
                status: SolveStatus::Infeasible,
                with_qp_multipliers: false,
            });
        }
        None
    }

    /// The tests on the step `d` from `p` with the line search's `test`:
    /// a stalled solve (3 iterates) and a vanishing step.
    pub fn at_step(
        &mut self,
        sqp: &Sqp<'_>,
        kkt: &Kkt,
        test: &Armijo,
        d: &[f64],
        p: &Point,
        v_inf: Option<f64>,
    ) -> Option<Stop> {
        let opt = sqp.opt;
        let dnorm = d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let xnorm = p.x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let step_rel = d
            .iter()
            .zip(&p.x)
            .fold(0.0f64, |a, (di, xi)| a.max(di.abs() / (1.0 + xi.abs())));
        let stalled = test.pred <= 4.0 * f64::EPSILON * (1.0 + test.phi0.abs())
            && step_rel <= 1e-6
            && kkt.unscaled <= opt.acceptable_tolerance
            && kkt.comp <= opt.acceptable_tolerance
            && kkt.dual_rel <= opt.acceptable_tolerance;
        self.stall_run = if stalled { self.stall_run + 1 } else { 0 };
        if self.stall_run >= 3 {
            return Stop::with_qp(SolveStatus::Acceptable);
        }
        if dnorm <= 1e-14 * (1.0 + xnorm) {
            return Stop::with_qp(failure_status(sqp, kkt, p, v_inf));
        }
        None
    }
}

/// The status of a failed step or line search at `p`.
pub fn failure_status(sqp: &Sqp<'_>, kkt: &Kkt, p: &Point, v_inf: Option<f64>) -> SolveStatus {
    let little_reduction =
        infeasible_point(sqp, p) && v_inf.is_some_and(|vi| p.v - vi <= 1e-2 * p.v);
    if little_reduction {
        SolveStatus::Infeasible
    } else if sqp.acceptable(kkt.unscaled, kkt.dual, kkt.comp) {
        SolveStatus::Acceptable
    } else {
        SolveStatus::LineSearchFailed
    }
}

/// Whether `p`'s largest scaled violation is beyond what the tolerances
/// could call feasible.
fn infeasible_point(sqp: &Sqp<'_>, p: &Point) -> bool {
    p.vmax > (100.0 * sqp.opt.constraint_tolerance).max(1e-6)
}

impl Sqp<'_> {
    /// Scaled KKT residuals at `p` with the QP's multipliers (`grad` and
    /// `jv` the gradient and raw Jacobian values there).
    pub fn kkt(&self, p: &Point, grad: &[f64], jv: &[f64], qp: &QpResult) -> Kkt {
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
        Kkt {
            dual,
            comp: comp / sd,
            dual_rel: raw / gmax,
            unscaled: self.unscaled_violation(p),
        }
    }

    /// Whether the residuals are within the acceptable tolerance.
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
        self.st.primal_violation(&p.x, &g)
    }
}
