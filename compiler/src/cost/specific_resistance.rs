//! `specific_resistance`: J_e2 of the paper's eq. (6), the mechanical
//! power `∫ Σ |u_i q̇_i| dt` over `m g v`, with `v` the nominal speed: the
//! step over the sum of the phases' nominal durations.

use super::{CostKernel, Term};
use crate::constraint::{KernelInput, PathKernelRule};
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

impl PathKernelRule for PowerKernel {
    fn rows(&self, _: &RobotModel) -> usize {
        1
    }

    fn direct_locals(&self, _: &NodeShape, locals: usize) -> Vec<bool> {
        vec![true; locals]
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { s, x, .. } = k;
        let n = s.per_node();
        let half: T = c(0.5);
        let h = self.dur.get(x) * c(self.frac);
        let eps: T = c(1e-3);
        let mut acc = T::zero();
        for o in [0, n] {
            let v = &x[o + s.nq..o + s.nq + s.nv];
            let u = &x[o + s.nq + s.nv..o + n];
            for (i, &iv) in self.act_v.iter().enumerate() {
                let p = u[i] * v[iv];
                acc += (p * p + eps * eps).sqrt();
            }
        }
        out[0] = acc * h * half;
    }
}
