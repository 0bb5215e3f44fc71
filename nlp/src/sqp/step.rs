//! The QP step: which QP gives it, and what happens when Clarabel fails.
//!
//! At `xₖ` with multipliers `λₖ` the QP (`qp.rs`) gives a step `d`, new
//! multipliers and the linearised ℓ1 violation `v_lin(d)`. The plain QP (no
//! slacks) is tried first; if Clarabel finds it infeasible or fails on it
//! the elastic QP is solved instead. A plain step raises ρ as the penalty
//! rule says (`penalty.rs`), so both paths steer ρ alike; the slacks (which
//! double the QP) are paid only where the linearisation is inconsistent.
//! The feasibility QP, which gives the penalty steering its least
//! violation, has its own Clarabel instance: its data scale differs, and
//! Clarabel keeps its first equilibration.
//!
//! A QP solution is taken when it has nonnegative curvature `dᵀHd` and a
//! stationarity residual (relative to its largest term) of at most 1e-6.
//! Otherwise (Clarabel failed, or returned a non-stationary point of a
//! model that is convex only on the active null space) the model's diagonal
//! is shifted by 1e-4, then by ×100 more on each pass, up to eight passes,
//! and the QP re-solved; every shift also lets the active bounds join the
//! augmented-Lagrangian term of the next model (`model.rs`). A
//! non-stationary solution is kept as the fallback when no pass gives a
//! stationary one. When every pass fails, the multiplier estimate (in the
//! Hessian of the Lagrangian) is the likely culprit after a wild step: the
//! SQP drops it (the model is then the objective's Hessian) and tries
//! again before giving up.

use std::time::Instant;

use super::model::Model;
use super::penalty::Penalty;
use super::qp::{ElasticQp, QpResult};
use super::{Iterate, Sqp, Timing, quad};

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

/// The three QP instances, each keeping its Clarabel set-up.
pub struct Qps {
    /// The elastic QP at the penalty ρ.
    pub elastic: ElasticQp,
    /// The feasibility QP.
    feasibility: ElasticQp,
    /// The plain QP (no slacks).
    pub plain: ElasticQp,
}

/// A QP step.
pub struct Step {
    /// The QP's solution.
    pub r: QpResult,
    /// Whether the plain QP gave it (the second-order correction re-solves
    /// the same QP).
    pub from_plain: bool,
    /// The least linearised violation, where a feasibility QP was solved.
    pub v_inf: Option<f64>,
    /// Clarabel's iterations, `None` for a fallback (non-stationary) step.
    pub qp_iterations: Option<u32>,
}

impl Qps {
    /// The QP instances for `sqp`'s rows and the model pattern `hpat`.
    pub fn new(sqp: &Sqp<'_>, hpat: &[(usize, usize)]) -> Self {
        let build_qp = |elastic: bool| {
            ElasticQp::new(
                sqp.n,
                sqp.m,
                sqp.rows.clone(),
                &sqp.st.x_lower,
                &sqp.st.x_upper,
                &sqp.st.jacobian,
                &sqp.row_scale,
                hpat,
                elastic,
            )
        };
        let elastic = build_qp(true);
        let feasibility = build_qp(true);
        // Slacks on demand: the plain QP (half the size) first.
        let plain = build_qp(false);
        Self {
            elastic,
            feasibility,
            plain,
        }
    }
}

impl Sqp<'_> {
    /// Solves one QP at `it` with the model values `hval` and its linear
    /// part `q`, and measures the step's linearised violation.
    fn attempt(
        &self,
        qps: &mut Qps,
        it: &Iterate,
        q: &[f64],
        hval: &[f64],
        rho: f64,
        kind: QpKind,
    ) -> Option<QpResult> {
        let feas = kind == QpKind::Feasibility;
        let qp = match kind {
            QpKind::Feasibility => &mut qps.feasibility,
            QpKind::Elastic => &mut qps.elastic,
            QpKind::Plain => &mut qps.plain,
        };
        let zeros;
        let gr = if feas {
            zeros = vec![0.0; self.n];
            &zeros
        } else {
            q
        };
        let t = Instant::now();
        qp.set(
            gr,
            &it.p.g,
            &it.jv,
            hval,
            &it.p.x,
            if feas { 1e6 } else { rho },
        );
        let solved = qp.solve();
        Timing::add(&self.timing.qp, t);
        match solved {
            Ok(mut r) => {
                let (lv, lvmax) = self.linearised_violation(&it.p.g, &it.jv, &r.d);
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
    }

    /// The QP step at `it` with the penalty steered on it; `delta` gains
    /// the diagonal shifts. `None` when every pass fails.
    pub fn qp_step(
        &self,
        model: &mut Model,
        qps: &mut Qps,
        it: &Iterate,
        penalty: &mut Penalty,
        delta: &mut f64,
    ) -> Option<Step> {
        let q = model.qp_gradient(self, it);
        let lin_tol = 1e-7 + 1e-3 * it.p.vmax;
        let mut from_plain = false;
        let mut extra_shift = 0.0;
        let mut fallback = None;
        model.bounds_may_join = model.aug_b.iter().any(Option::is_some);
        for pass in 0..8 {
            // Clarabel failed on (or did not converge to a stationary
            // point of) the model as given.
            model.bounds_may_join |= pass > 0;
            if extra_shift > 0.0 {
                for (t, &(r, c)) in model.hpat.iter().enumerate() {
                    if r == c {
                        model.hval[t] += extra_shift;
                    }
                }
                *delta += extra_shift;
            }
            extra_shift = if extra_shift == 0.0 {
                1e-4
            } else {
                extra_shift * 100.0
            };
            let plain = self.attempt(qps, it, &q, &model.hval, penalty.rho, QpKind::Plain);
            from_plain = plain.is_some();
            let Some(mut r) = plain
                .or_else(|| self.attempt(qps, it, &q, &model.hval, penalty.rho, QpKind::Elastic))
            else {
                continue;
            };
            if from_plain {
                penalty.cover(&r.lambda);
            }
            if quad(&model.hval, &model.hpat, &r.d) < 0.0 {
                continue;
            }
            if self.qp_residual(&model.hval, &model.hpat, &q, &it.jv, &r) > 1e-6 {
                fallback = Some(r);
                continue;
            }
            let mut v_inf = None;
            if r.lin_vmax > lin_tol {
                let fr = self.attempt(qps, it, &q, &model.hval, 1.0, QpKind::Feasibility);
                v_inf = fr.as_ref().map(|f| f.lin_violation);
                let hval = &model.hval;
                let resolve = |rho| self.attempt(qps, it, &q, hval, rho, QpKind::Elastic);
                if penalty.steer(&mut r, it.p.v, lin_tol, fr, resolve) {
                    from_plain = false;
                }
            }
            let qp_iterations = Some(r.iterations);
            return Some(Step {
                r,
                from_plain,
                v_inf,
                qp_iterations,
            });
        }
        fallback.map(|r| Step {
            r,
            from_plain,
            v_inf: None,
            qp_iterations: None,
        })
    }
}
