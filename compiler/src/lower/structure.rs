//! The sparsity of the NLP and the sharing of node dynamics, declared once
//! after the rows are written.
//!
//! Every instance's Jacobian block is dense over its own rows and local
//! variables, row by row in the order of the instances: the values are
//! written in the pattern's order, each instance at its own offset
//! ([`Instance::jac`](super::Instance)), with no search. The Hessian of
//! the Lagrangian is declared as the lower triangle of the pairs of every
//! instance's and every cost's locals that its rows curve in (all of them
//! in the forward formulation; in the inverse one not the torques, nor a
//! pair of the accelerations and forces its rows are affine in), plus the
//! whole diagonal (so that every variable has an entry, even one that no
//! row or cost reads): a solver without an exact Hessian keeps that block
//! structure instead of assuming a dense one. An instance that reads the dynamics of a node reads it
//! from one evaluation per distinct `(node, contact set)`, which the
//! kernels at that node share.
//!
//! The partition into elements ([`partition`]) states the Lagrangian's
//! partial separability for the solvers that use it.

use std::collections::BTreeSet;

use humanoid_nlp::Element;

use super::kernel::NodeShape;
use super::{CostInstance, DurLayout, ElementCosts, Instance, Kernel, PhaseLayout, RobotModel};

/// The Jacobian nonzeros `(row, variable)`, instance by instance, row by
/// row, in the order of the instance's declared columns.
pub(super) fn jacobian_pattern(
    instances: &[Instance],
    robot: &RobotModel,
    nonzeros: usize,
) -> Vec<(usize, usize)> {
    let mut jac = Vec::with_capacity(nonzeros);
    for inst in instances {
        let rows = inst.kernel.rows(robot);
        for r in 0..rows {
            for &j in &inst.cols {
                jac.push((inst.row + r, inst.vars[j]));
            }
        }
    }
    jac
}

/// The lower-triangle Hessian nonzeros `(i, j)`, `i ≥ j`, sorted: every
/// pair of locals of an instance or a cost that its rows can curve in
/// ([`Kernel::curvature`]: two curved locals, not both affine), and the
/// diagonal of all `n` variables.
pub(super) fn hessian_pattern(
    instances: &[Instance],
    costs: &[CostInstance],
    n: usize,
    robot: &RobotModel,
    shape: &NodeShape,
) -> Vec<(usize, usize)> {
    use super::kernel::Curvature::{Affine, Flat};
    let mut hs_set: BTreeSet<(usize, usize)> = BTreeSet::new();
    let all = instances
        .iter()
        .map(|i| (&i.kernel, &i.vars))
        .chain(costs.iter().map(|c| (&c.kernel, &c.vars)));
    for (kernel, vars) in all {
        let curv = kernel.curvature(robot, shape, vars.len());
        for (&a, &ca) in vars.iter().zip(&curv) {
            for (&bb, &cb) in vars.iter().zip(&curv) {
                if a >= bb && ca != Flat && cb != Flat && (ca, cb) != (Affine, Affine) {
                    hs_set.insert((a, bb));
                }
            }
        }
    }
    for j in 0..n {
        hs_set.insert((j, j));
    }
    hs_set.into_iter().collect()
}

/// The node dynamics the instances read, each `(first variable of the
/// node, contacts)` once in the order of first use, with every instance's
/// [`Instance::dyn_ids`](super::Instance) set to its indices there.
pub(super) fn share_node_dynamics(
    instances: &mut [Instance],
    stride: usize,
) -> Vec<(usize, Vec<usize>)> {
    let mut dyn_nodes: Vec<(usize, Vec<usize>)> = Vec::new();
    for inst in instances {
        for (slot, contacts) in inst.kernel.dyn_nodes() {
            let key = (inst.vars[slot * stride], contacts.to_vec());
            let id = match dyn_nodes.iter().position(|d| *d == key) {
                Some(i) => i,
                None => {
                    dyn_nodes.push(key);
                    dyn_nodes.len() - 1
                }
            };
            inst.dyn_ids.push(id);
        }
    }
    dyn_nodes
}

/// The partial separability of the Lagrangian
/// ([`Nlp::elements`](humanoid_nlp::Nlp::elements)): one
/// element per collocation interval over its two knots (and the phase
/// duration when it is a variable), owning the interval's defect rows, the
/// rows of the node-local path constraints of its first knot (of both knots
/// for the last interval of a phase) and the cost parts over its knots;
/// every other nonlinear instance (events, periodicity, foot placements
/// with a placement variable) is an element of its own. Linear rows
/// (period, duration fractions, torque periodicity) are affine and owned
/// by none.
pub(super) fn partition(
    phases: &[PhaseLayout],
    stride: usize,
    instances: &[Instance],
    costs: &[CostInstance],
    robot: &RobotModel,
) -> (Vec<Element>, ElementCosts) {
    let mut elements = Vec::new();
    // (first var of node k, phase, k) for every node, sorted by variable.
    let mut interval_of = std::collections::BTreeMap::new();
    for ph in phases {
        let mut vars_dur = Vec::new();
        if let DurLayout::Var(i) = ph.dur {
            vars_dur.push(i);
        }
        for k in 0..ph.nodes - 1 {
            let s = ph.first_var + k * stride;
            let mut vars: Vec<usize> = (s..s + 2 * stride).collect();
            vars.extend(&vars_dur);
            interval_of.insert(s, elements.len());
            if k + 2 == ph.nodes {
                interval_of.insert(s + stride, elements.len());
            }
            elements.push(Element::constraint(vars, []));
        }
    }
    let n_intervals = elements.len();
    // The interval element that contains all of `vars`, if any.
    let home = |vars: &[usize], elements: &[Element]| -> Option<usize> {
        let e = *interval_of.get(vars.first()?)?;
        vars.iter()
            .all(|v| elements[e].vars.contains(v))
            .then_some(e)
    };
    for inst in instances {
        if matches!(inst.kernel, Kernel::Linear { .. }) {
            continue;
        }
        let rows = inst.row..inst.row + inst.kernel.rows(robot);
        match home(&inst.vars, &elements[..n_intervals]) {
            Some(e) => elements[e].rows.extend(rows),
            None => elements.push(Element::constraint(inst.vars.clone(), rows)),
        }
    }
    let mut element_costs = vec![Vec::new(); elements.len()];
    for (ci, cost) in costs.iter().enumerate() {
        let e = match home(&cost.vars, &elements[..n_intervals]) {
            Some(e) => e,
            None => {
                elements.push(Element::objective(cost.vars.clone()));
                element_costs.push(Vec::new());
                elements.len() - 1
            }
        };
        elements[e].objective = true;
        let pos = cost
            .vars
            .iter()
            .map(|v| elements[e].vars.iter().position(|w| w == v).unwrap_or(0))
            .collect();
        element_costs[e].push((ci, pos));
    }
    (elements, element_costs)
}
