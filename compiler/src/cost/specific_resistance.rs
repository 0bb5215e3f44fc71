//! `specific_resistance`: J_e2 of the paper's eq. (6), the mechanical
//! power `∫ Σ |u_i q̇_i| dt` over `m g v`, with `v` the nominal speed: the
//! step over the sum of the phases' nominal durations.

use super::{CostKernel, Instant, IntervalKernel, Term, knot};
use crate::ir;
use crate::lower::kernel::{Dur, NodeShape};
use crate::lower::robot::{Real, c};
use crate::lower::{CostLower, LowerError};

/// The integrand: `Σ |u_i q̇_i|` over the `(u_i, q̇_i)` of the actuated
/// joints, with `|x|` smoothed as `sqrt(x² + ε²)` (ε = 1e-3 W) so that
/// the term is twice differentiable.
pub fn integrand<T: Real>(joints: impl IntoIterator<Item = (T, T)>) -> T {
    let eps: T = c(1e-3);
    let mut acc = T::zero();
    for (u, v) in joints {
        let p = u * v;
        acc += (p * p + eps * eps).sqrt();
    }
    acc
}

/// The specific resistance.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SpecificResistance;

/// One interval's `∫ Σ |u_i q̇_i|` by the trapezoidal rule on the
/// [`integrand`]. Locals: node k, node k+1, the duration when it is
/// variable.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerKernel {
    /// Phase duration.
    pub dur: Dur,
    /// The interval's share of the phase duration.
    pub frac: f64,
    /// Velocity index of each actuated joint.
    pub act_v: Vec<usize>,
}

impl Term for SpecificResistance {
    type Kernel = PowerKernel;
    const NAME: &'static str = "specific_resistance";
    const INTEGRAND: (&'static str, &'static str) = ("sum |tau dq/dt| / (m g v)", "1/s");

    fn normalisation(&self, p: &ir::Problem, mass: f64) -> f64 {
        let total_nominal: f64 = p.gait.nominal_durations().iter().sum();
        let v = p.gait.step / total_nominal.max(1e-9);
        mass * 9.81 * v.max(1e-9)
    }

    fn integrand(&self, at: &Instant<'_>) -> f64 {
        integrand(at.tau.iter().copied().zip(at.v.iter().copied()))
    }

    fn lower(&self, l: &mut CostLower<'_>) -> Result<(), LowerError> {
        let act_v = l.robot().act_v.clone();
        l.per_interval(|dur, frac| {
            CostKernel::SpecificResistance(PowerKernel {
                dur,
                frac,
                act_v: act_v.clone(),
            })
        });
        Ok(())
    }
}

impl IntervalKernel for PowerKernel {
    fn interval(&self) -> (Dur, f64) {
        (self.dur, self.frac)
    }

    fn integral<T: Real>(&self, s: &NodeShape, x: &[T], h: T) -> T {
        let half: T = c(0.5);
        let at = |kn: usize| {
            let (v, u) = knot(s, x, kn);
            integrand(u.iter().zip(&self.act_v).map(|(&u, &iv)| (u, v[iv])))
        };
        (at(0) + at(1)) * h * half
    }
}
