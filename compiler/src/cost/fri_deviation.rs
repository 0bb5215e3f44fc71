//! `fri_deviation`: J_s1 of the paper's eq. (4), the integral of the
//! squared distance of each foot's FRI from the foot frame,
//! `Σ (N_x² + N_y²) / F_z²` over the feet in contact, by the trapezoidal
//! rule over the nodes of the phases with contacts.

use nalgebra::DVector;

use super::{CostKernel, Instant, Term};
use crate::constraint::{KernelInput, PathKernelRule, only};
use crate::lower::kernel::{Dur, NodeShape};
use crate::lower::robot::{Real, RobotModel, c};
use crate::lower::{CostLower, LowerError};

/// The FRI deviation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FriDeviation;

/// The integrand: `Σ (N_x² + N_y²) / F_z²` over the `(N_x, N_y, F_z)` of
/// the feet in contact, the squared distance of each foot's FRI from its
/// sole reference point.
pub fn integrand<T: Real>(contacts: impl IntoIterator<Item = (T, T, T)>) -> T {
    let mut acc = T::zero();
    for (nx, ny, fz) in contacts {
        acc += (nx * nx + ny * ny) / (fz * fz);
    }
    acc
}

/// The [`integrand`] at one node times its trapezoidal weight `w T`. Reads the node's contact forces; locals: the node, the duration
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
    const INTEGRAND: (&'static str, &'static str) = ("sum |p_FRI - p_r|^2", "m^2");

    fn integrand(&self, at: &Instant<'_>) -> f64 {
        integrand(at.contacts.iter().copied())
    }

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
        let ws = r.wrenches(&self.contacts, &f);
        out[0] = integrand(ws.iter().map(|w| (w[3], w[4], w[2]))) * h * c(self.weight);
    }
}
