//! `specific_resistance`: J_e2 of the paper's eq. (6), the mechanical
//! power `∫ Σ |u_i q̇_i| dt` over `m g v`, with `v` the nominal speed: the
//! step over the sum of the phases' nominal durations.

use super::{CostKernel, IntervalKernel, Term, knot};
use crate::ir;
use crate::lower::kernel::{Dur, NodeShape};
use crate::lower::robot::{Real, RobotModel, c};
use crate::lower::{CostLower, LowerError};

/// The specific resistance.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SpecificResistance;

/// One interval's `∫ Σ |u_i q̇_i|` by the trapezoidal rule, with `|x|`
/// smoothed as `sqrt(x² + ε²)` (ε = 1e-3 W) so that the term is twice
/// differentiable. Locals: node k, node k+1, the duration when it is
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

    fn normalisation(&self, p: &ir::Problem, robot: &RobotModel) -> f64 {
        let total_nominal: f64 = p.gait.nominal_durations().iter().sum();
        let v = p.gait.step / total_nominal.max(1e-9);
        robot.model.total_mass * 9.81 * v.max(1e-9)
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
        let eps: T = c(1e-3);
        let mut acc = T::zero();
        for kn in 0..2 {
            let (v, u) = knot(s, x, kn);
            for (i, &iv) in self.act_v.iter().enumerate() {
                let p = u[i] * v[iv];
                acc += (p * p + eps * eps).sqrt();
            }
        }
        acc * h * half
    }
}
