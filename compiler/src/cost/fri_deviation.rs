//! `fri_deviation`: J_s1 of the paper's eq. (4), the integral of the
//! squared distance of each foot's FRI from the foot frame,
//! `Σ (N_x² + N_y²) / F_z²` over the feet in contact, by the trapezoidal
//! rule over the nodes of the phases with contacts.

use nalgebra::DVector;

use super::{CostKernel, Term};
use crate::constraint::{KernelInput, PathKernelRule, only};
use crate::lower::kernel::{Dur, NodeShape};
use crate::lower::robot::{Real, RobotModel, c};
use crate::lower::{CostLower, LowerError};

/// The FRI deviation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FriDeviation;

/// `Σ (N_x² + N_y²) / F_z²` at one node times its trapezoidal weight
/// `w T`. Reads the node's contact forces; locals: the node, the duration
/// when it is variable.
#[derive(Debug, Clone, PartialEq)]
pub struct FriKernel {
    /// Contacts at the node.
    pub contacts: Vec<usize>,
    /// Trapezoid weight as a share of the phase duration: half the shares
    /// of the intervals on either side of the node.
    pub weight: f64,
    /// Phase duration.
    pub dur: Dur,
}

impl Term for FriDeviation {
    type Kernel = FriKernel;
    const NAME: &'static str = "fri_deviation";

    fn lower(&self, l: &mut CostLower<'_>) -> Result<(), LowerError> {
        l.per_node(|contacts, dur, weight| {
            (!contacts.is_empty()).then(|| {
                CostKernel::FriDeviation(FriKernel {
                    contacts: contacts.to_vec(),
                    weight,
                    dur,
                })
            })
        });
        Ok(())
    }
}

impl PathKernelRule for FriKernel {
    fn rows(&self, _: &RobotModel) -> usize {
        1
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, s.per_node()..locals)
    }

    fn dyn_contacts(&self) -> Option<&[usize]> {
        Some(&self.contacts)
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { r, x, forces, .. } = k;
        let h = self.dur.get(x);
        let f = DVector::from_column_slice(forces);
        let mut acc = T::zero();
        for w in r.wrenches(&self.contacts, &f) {
            let fz = w[2];
            acc += (w[3] * w[3] + w[4] * w[4]) / (fz * fz);
        }
        out[0] = acc * h * c(self.weight);
    }
}
