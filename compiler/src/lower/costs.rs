//! The costs (paper Sect. 4.2, eqs. 4–6, and torque squared): each term
//! integrated over the half stride by the collocation's quadrature.
//!
//! A torque or power term is one instance per interval over its two knots
//! (and the duration when it is a variable), the FRI deviation one
//! instance per node of a phase with contacts, at the node's trapezoidal
//! weight: each instance lies within one interval's element of the
//! Lagrangian ([`partition`](super::structure::partition)). A term is
//! normalised before its weight applies: by the step with `per_step`
//! (eq. 5's `1/s`), and the specific resistance by `m g v` at the nominal
//! speed (the step over the sum of the nominal durations). The Joule loss
//! weighs each joint's torque squared by its motor's `R / (G K)²`, and
//! needs the motor data of every actuated joint.

use super::kernel::Kernel;
use super::layout::Layout;
use super::{CostInfo, CostInstance, LowerError, RobotModel};
use crate::ir::{self, CostKind};

/// The cost terms and their instances.
pub(super) fn costs(
    p: &ir::Problem,
    robot: &RobotModel,
    l: &Layout,
) -> Result<(Vec<CostInfo>, Vec<CostInstance>), LowerError> {
    let shape = &l.shape;
    let mut cost_terms = Vec::new();
    let mut costs = Vec::new();
    let total_nominal: f64 = p.gait.nominal_durations().iter().sum();
    for (ti, term) in p.costs.iter().enumerate() {
        let span = p.spans.costs.get(ti).copied();
        let mut factor = if term.per_step && p.gait.step > 0.0 {
            1.0 / p.gait.step
        } else {
            1.0
        };
        let name = match term.kind {
            CostKind::FriDeviation => "fri_deviation",
            CostKind::JouleLoss => "joule_loss",
            CostKind::SpecificResistance => "specific_resistance",
            CostKind::TorqueSquared => "torque_squared",
        };
        if term.kind == CostKind::SpecificResistance {
            let v = p.gait.step / total_nominal.max(1e-9);
            factor /= robot.model.total_mass * 9.81 * v.max(1e-9);
        }
        let mut w = vec![1.0; shape.nu];
        if term.kind == CostKind::JouleLoss {
            for (a, id) in robot.act_ir.iter().enumerate() {
                let j = &p.robot.joints[id.0];
                let m = j
                    .motor
                    .ok_or_else(|| LowerError::MissingMotor(j.name.clone()))?;
                w[a] = m.resistance / (m.gear_ratio * m.torque_constant).powi(2);
            }
        }
        cost_terms.push(CostInfo {
            name: name.to_string(),
            weight: term.weight,
            factor,
            span,
        });
        let scale = term.weight * factor;
        for (pi, ph) in l.phases.iter().enumerate() {
            let intervals = ph.nodes - 1;
            let frac = |k: usize| ph.frac(k);
            match term.kind {
                CostKind::TorqueSquared | CostKind::JouleLoss | CostKind::SpecificResistance => {
                    for k in 0..intervals {
                        let mut vars: Vec<usize> =
                            l.node_vars(pi, k).chain(l.node_vars(pi, k + 1)).collect();
                        let dur = l.dur_of(pi, &mut vars);
                        let kernel = if term.kind == CostKind::SpecificResistance {
                            Kernel::PowerCost {
                                dur,
                                frac: frac(k),
                                act_v: robot.act_v.clone(),
                            }
                        } else {
                            Kernel::TorqueCost {
                                w: w.clone(),
                                dur,
                                frac: frac(k),
                            }
                        };
                        costs.push(CostInstance {
                            kernel,
                            vars,
                            term: ti,
                            scale,
                        });
                    }
                }
                CostKind::FriDeviation => {
                    for k in 0..ph.nodes {
                        let mut vars: Vec<usize> = l.node_vars(pi, k).collect();
                        let dur = l.dur_of(pi, &mut vars);
                        let weight = ph.node_weight(k);
                        if ph.contacts.is_empty() {
                            continue;
                        }
                        costs.push(CostInstance {
                            kernel: Kernel::FriCost {
                                contacts: ph.contacts.clone(),
                                weight,
                                dur,
                            },
                            vars,
                            term: ti,
                            scale,
                        });
                    }
                }
            }
        }
    }
    Ok((cost_terms, costs))
}
