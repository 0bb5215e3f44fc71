//! The line search on the ℓ1 merit.
//!
//! Backtracking on `φ = f̃ + ρ v` (`penalty.rs`) with the non-monotone
//! Armijo condition `φ(x + αd) ≤ φ_ref − η α Δ`, where
//! `Δ = max(0, −∇f̃ᵀd − ½dᵀHd + ρ(v − v_lin(d)))` is the merit reduction
//! the QP model predicts (`H` without the augmented-Lagrangian term),
//! `η = 1e-4`, and `φ_ref` is the largest merit (at the current ρ) of the
//! current and the last four iterates (Grippo, Lampariello & Lucidi 1986;
//! Chamberlain et al.'s watchdog in the same spirit); the test allows the
//! merit's rounding, `1e-14 |φ(x)|`. The full step is tried first, then
//! one second-order correction (the QP re-solved with `g̃(x + d) − J̃d` in
//! place of `g̃(x)`, only when the full step is finite and the QP step is
//! linearised-feasible), then `α = ½, ¼, …` down to 1e-12. Both the
//! non-monotone reference and the correction are against the Maratos
//! effect: near a curved feasible set a monotone ℓ1 merit with a large ρ
//! accepts only tiny steps (HS111; figures in docs/decisions.md).
//! Trial points are projected onto the bounds.

use std::collections::VecDeque;
use std::time::Instant;

use super::model::Model;
use super::penalty::Penalty;
use super::qp::{ElasticQp, QpResult};
use super::{Iterate, Point, Sqp, Timing};

/// The Armijo constant η.
const ARMIJO: f64 = 1e-4;
/// Number of earlier merit values the line search may compare against.
const NONMONOTONE: usize = 4;

/// `(f̃, v)` of the last accepted iterates, for the non-monotone reference.
pub struct History(VecDeque<(f64, f64)>);

impl History {
    /// No iterates yet.
    pub fn new() -> Self {
        Self(VecDeque::with_capacity(NONMONOTONE))
    }

    /// Records the iterate `(f̃, v)` that a step leaves, forgetting the
    /// oldest beyond [`NONMONOTONE`].
    pub fn push(&mut self, f: f64, v: f64) {
        if self.0.len() == NONMONOTONE {
            self.0.pop_front();
        }
        self.0.push_back((f, v));
    }
}

/// The sufficient-decrease test of one line search.
pub struct Armijo {
    /// The penalty of the merit.
    rho: f64,
    /// The model's predicted merit reduction `Δ` for the full step.
    pub pred: f64,
    /// The merit at the current point.
    pub phi0: f64,
    /// The non-monotone reference merit `φ_ref`.
    phi_ref: f64,
}

impl Armijo {
    /// Whether the trial point `t` at step length `a` decreases the merit
    /// enough.
    fn accepts(&self, t: &Point, a: f64) -> bool {
        let phi = t.f + self.rho * t.v;
        phi.is_finite() && phi <= self.phi_ref - ARMIJO * a * self.pred + 1e-14 * self.phi0.abs()
    }
}

impl Sqp<'_> {
    /// The test for the step `r` from `it`: the predicted reduction from
    /// `model` and the reference merit from `history`, at the penalty's ρ.
    pub fn armijo(
        &self,
        model: &Model,
        it: &Iterate,
        r: &QpResult,
        penalty: &Penalty,
        history: &History,
    ) -> Armijo {
        let d = &r.d;
        let rho = penalty.rho;
        let dhd = model.curvature(self, &it.jv, d);
        let gd: f64 = it.grad.iter().zip(d).map(|(a, b)| a * b).sum();
        let pred = (-gd - 0.5 * dhd + rho * (it.p.v - r.lin_violation)).max(0.0);
        let phi0 = penalty.merit(it.p.f, it.p.v);
        let phi_ref = history
            .0
            .iter()
            .map(|&(f, v)| penalty.merit(f, v))
            .fold(phi0, f64::max);
        Armijo {
            rho,
            pred,
            phi0,
            phi_ref,
        }
    }

    /// The accepted point and step length along the step `r` from `it`,
    /// `None` when no trial passes `test`. `soc` is the QP that gave `r`,
    /// re-solved for the second-order correction.
    pub fn line_search(
        &self,
        it: &Iterate,
        r: &QpResult,
        test: &Armijo,
        soc: &mut ElasticQp,
    ) -> Option<(Point, f64)> {
        let p = &it.p;
        let d = &r.d;
        let trial = |a: f64, dir: &[f64]| {
            let mut x: Vec<f64> = p.x.iter().zip(dir).map(|(xi, di)| xi + a * di).collect();
            self.clamp(&mut x);
            self.point(x)
        };
        let full = trial(1.0, d);
        if test.accepts(&full, 1.0) {
            return Some((full, 1.0));
        }
        if full.v.is_finite() && r.lin_violation <= 1e-6 * (1.0 + p.v) {
            // Second-order correction: g̃(x + d) − J̃ d as the constant.
            let mut jd = vec![0.0; self.m];
            for (kk, &(i, j)) in self.st.jacobian.iter().enumerate() {
                jd[i] += it.jv[kk] * self.row_scale[i] * d[j];
            }
            let gs: Vec<f64> = full.g.iter().zip(&jd).map(|(a, b)| a - b).collect();
            let t = Instant::now();
            soc.set_b(&gs, &p.x);
            let solved = soc.solve();
            Timing::add(&self.timing.qp, t);
            if let Ok(rs) = solved {
                let t = trial(1.0, &rs.d);
                if test.accepts(&t, 1.0) {
                    return Some((t, 1.0));
                }
            }
        }
        let mut a = 0.5;
        while a > 1e-12 {
            let t = trial(a, d);
            if test.accepts(&t, a) {
                return Some((t, a));
            }
            a *= 0.5;
        }
        None
    }
}
