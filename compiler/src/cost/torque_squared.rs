//! `torque_squared`: the integral of Σ u_i² over the half stride, and the
//! kernel it shares with `joule_loss` (a weighted sum of squared torques).

use super::{CostKernel, Instant, IntervalKernel, Term, knot};
use crate::lower::kernel::{Dur, NodeShape};
use crate::lower::robot::{Real, c};
use crate::lower::{CostLower, LowerError};

/// The integral of the squared torques.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TorqueSquared;

/// The integrand of `torque_squared` (every weight 1) and `joule_loss`:
/// `Σ w_i u_i²` of the torques `u`.
pub fn integrand<T: Real>(w: &[f64], u: impl IntoIterator<Item = T>) -> T {
    let mut acc = T::zero();
    for (&w, u) in w.iter().zip(u) {
        acc += c::<T>(w) * u * u;
    }
    acc
}

/// One interval's `∫ Σ w_i u_i²` by Simpson's rule on the torques, which
/// is exact for linear torques: `h/6 (L_k + 4 L_m + L_{k+1})` with
/// `L` the [`integrand`] and the midpoint torques the knots' mean. Locals:
/// node k, node k+1, the duration when it is variable.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueKernel {
    /// Weight per actuated joint.
    pub w: Vec<f64>,
    /// Phase duration.
    pub dur: Dur,
    /// The interval's share of the phase duration.
    pub frac: f64,
}

impl Term for TorqueSquared {
    type Kernel = TorqueKernel;
    const NAME: &'static str = "torque_squared";
    const INTEGRAND: (&'static str, &'static str) = ("sum tau^2", "N^2 m^2");

    fn integrand(&self, at: &Instant<'_>) -> f64 {
        integrand(&vec![1.0; at.tau.len()], at.tau.iter().copied())
    }

    fn lower(&self, l: &mut CostLower<'_>) -> Result<(), LowerError> {
        let w = vec![1.0; l.shape().nu];
        l.per_interval(|dur, frac| {
            CostKernel::TorqueSquared(TorqueKernel {
                w: w.clone(),
                dur,
                frac,
            })
        });
        Ok(())
    }
}

impl IntervalKernel for TorqueKernel {
    fn interval(&self) -> (Dur, f64) {
        (self.dur, self.frac)
    }

    fn integral<T: Real>(&self, s: &NodeShape, x: &[T], h: T) -> T {
        let half: T = c(0.5);
        let ((_, u0), (_, u1)) = (knot(s, x, 0), knot(s, x, 1));
        let um = u0.iter().zip(u1).map(|(&a, &b)| (a + b) * half);
        let w = &self.w;
        let ends = integrand(w, u0.iter().copied()) + integrand(w, u1.iter().copied());
        (ends + c::<T>(4.0) * integrand(w, um)) * h / c(6.0)
    }
}
