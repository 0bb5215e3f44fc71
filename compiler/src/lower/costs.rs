//! The costs (paper Sect. 4.2): each term of [`crate::cost`] integrated
//! over the half stride by the collocation's quadrature.
//!
//! A term's instances each lie within one interval's element of the
//! Lagrangian ([`partition`](super::structure::partition)): one per
//! interval over its two knots (and the duration when it is a variable),
//! or one per node at the node's trapezoidal weight. Every term is
//! normalised the same way before its weight applies: by the step with
//! `per step` (eq. 5's `1/s`), and by the term's own
//! [`normalisation`](crate::cost::Term::normalisation).

use super::kernel::{Dur, Kernel, NodeShape};
use super::layout::Layout;
use super::{CostInfo, CostInstance, LowerError, RobotModel};
use crate::cost::CostKernel;
use crate::ir;

/// The cost terms and their instances.
pub(super) fn costs(
    p: &ir::Problem,
    robot: &RobotModel,
    l: &Layout,
) -> Result<(Vec<CostInfo>, Vec<CostInstance>), LowerError> {
    let mut cost_terms = Vec::new();
    let mut costs = Vec::new();
    for (ti, term) in p.costs.iter().enumerate() {
        let factor = crate::cost::factor(p, term, robot.model.total_mass);
        cost_terms.push(CostInfo {
            name: term.kind.name().to_string(),
            weight: term.weight,
            factor,
            span: p.spans.costs.get(ti).copied(),
        });
        let mut lower = CostLower {
            p,
            robot,
            l,
            term: ti,
            scale: term.weight * factor,
            out: &mut costs,
        };
        term.kind.lower(&mut lower)?;
    }
    Ok((cost_terms, costs))
}

/// What a cost term's lowering reads and where it pushes its instances.
pub struct CostLower<'a> {
    p: &'a ir::Problem,
    robot: &'a RobotModel,
    l: &'a Layout,
    term: usize,
    scale: f64,
    out: &'a mut Vec<CostInstance>,
}

impl CostLower<'_> {
    /// The problem.
    pub(crate) fn problem(&self) -> &ir::Problem {
        self.p
    }

    /// The robot.
    pub(crate) fn robot(&self) -> &RobotModel {
        self.robot
    }

    /// The node layout.
    pub(crate) fn shape(&self) -> &NodeShape {
        &self.l.shape
    }

    /// Pushes one instance per interval of every phase, with the phase's
    /// duration and the interval's share of it; its locals are the
    /// interval's two knots, then the duration when it is variable.
    pub(crate) fn per_interval(&mut self, mut kernel: impl FnMut(Dur, f64) -> CostKernel) {
        for (pi, ph) in self.l.phases.iter().enumerate() {
            for k in 0..ph.nodes - 1 {
                let mut vars: Vec<usize> = self
                    .l
                    .node_vars(pi, k)
                    .chain(self.l.node_vars(pi, k + 1))
                    .collect();
                let dur = self.l.dur_of(pi, &mut vars);
                self.out.push(CostInstance {
                    kernel: Kernel::Cost(kernel(dur, ph.frac(k))),
                    vars,
                    term: self.term,
                    scale: self.scale,
                });
            }
        }
    }

    /// Pushes at most one instance per node of every phase, given the
    /// node's contacts, the phase's duration and the node's trapezoidal
    /// weight as a share of it; its locals are the node, then the duration
    /// when it is variable.
    pub(crate) fn per_node(
        &mut self,
        mut kernel: impl FnMut(&[usize], Dur, f64) -> Option<CostKernel>,
    ) {
        for (pi, ph) in self.l.phases.iter().enumerate() {
            for k in 0..ph.nodes {
                let mut vars: Vec<usize> = self.l.node_vars(pi, k).collect();
                let dur = self.l.dur_of(pi, &mut vars);
                if let Some(kernel) = kernel(&ph.contacts, dur, ph.node_weight(k)) {
                    self.out.push(CostInstance {
                        kernel: Kernel::Cost(kernel),
                        vars,
                        term: self.term,
                        scale: self.scale,
                    });
                }
            }
        }
    }
}
