//! `torque_squared`: the integral of Σ u_i² over the half stride, and the
//! kernel it shares with `joule_loss` (a weighted sum of squared torques).

use super::{CostKernel, IntervalKernel, Term, knot};
use crate::lower::kernel::{Dur, NodeShape};
use crate::lower::robot::{Real, c};
use crate::lower::{CostLower, LowerError};

/// The integral of the squared torques.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TorqueSquared;

/// One interval's `∫ Σ w_i u_i²` by Simpson's rule on the torques, which
/// is exact for linear torques: `h/6 (L_k + 4 L_m + L_{k+1})` with
/// `L = Σ w_i u_i²` and the midpoint torques the knots' mean. Locals: node
/// k, node k+1, the duration when it is variable.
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
        let mut acc = T::zero();
        for i in 0..s.nu {
            let um = (u0[i] + u1[i]) * half;
            acc += c::<T>(self.w[i]) * (u0[i] * u0[i] + c::<T>(4.0) * um * um + u1[i] * u1[i]);
        }
        acc * h / c(6.0)
    }
}
