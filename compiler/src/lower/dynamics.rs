//! The dynamics rows: the unit base quaternion, the collocation defects of
//! every interval and, for the kinematic form, the stance feet held in
//! place.
//!
//! The defects transcribe the contact-constrained forward dynamics
//! interval by interval, by Hermite–Simpson collocation (or the
//! trapezoidal rule when the spec asks for it), one block per interval
//! over its two knots and the phase duration when it is a variable: the
//! contact wrenches are functions of the node variables, not variables,
//! so an interval's defects read nothing else.
//!
//! The floating base's quaternion is unit at the first node only. Its rate
//! `Q(q) v` keeps the norm, so the defects carry it through the half
//! stride (to the collocation's accuracy); without this row the norm is
//! free, and kinematics of a non-unit quaternion is not a rigid motion (an
//! optimiser can use it to move stance feet).
//!
//! The kinematic form ([`GaitNlp::kinematic`](super::GaitNlp::kinematic))
//! adds, as the last groups, one row block per stance foot and interval
//! stating that the foot stays where it is: the contact-constrained
//! dynamics holds stance feet through a zero contact acceleration, and a
//! diagnosis that drops the groups reading the dynamics keeps, through
//! these rows, what the dynamics implied for the feet.

use super::kernel::Kernel;
use super::layout::Layout;
use super::{Builder, GroupKind};
use crate::ir;

impl Builder<'_> {
    /// The unit-quaternion row of a floating base at the first node.
    pub(super) fn unit_quaternion(&mut self, l: &Layout) {
        let (p, robot) = (self.p, self.r);
        if robot.floating {
            let tag = self.group(
                "unit_quaternion",
                "base quaternion |q| = 1 at the first node",
                GroupKind::Equality,
                p.spans.robot,
            );
            self.push(
                tag,
                "unit_quaternion".into(),
                Kernel::UnitQuaternion,
                l.node_vars(0, 0).collect(),
                0.0,
                0.0,
            );
        }
    }

    /// The dynamics defects of every interval, one group per phase.
    pub(super) fn defects(&mut self, l: &Layout) {
        let p = self.p;
        let hs = p.discretization.scheme == ir::Scheme::HermiteSimpson;
        for (pi, ph) in l.phases.iter().enumerate() {
            let span = p.spans.phases.get(pi).copied();
            let what = if hs {
                "Hermite-Simpson defects"
            } else {
                "trapezoidal defects"
            };
            let tag = self.group("dynamics", what, GroupKind::Equality, span);
            if l.shape.inverse() {
                self.inverse_defects(l, pi, tag, hs);
                continue;
            }
            for k in 0..ph.nodes.saturating_sub(1) {
                let mut vars: Vec<usize> =
                    l.node_vars(pi, k).chain(l.node_vars(pi, k + 1)).collect();
                let dur = l.dur_of(pi, &mut vars);
                let frac = ph.frac(k);
                let kernel = if hs {
                    Kernel::Defect {
                        contacts: ph.contacts.clone(),
                        dur,
                        frac,
                    }
                } else {
                    Kernel::Trapezoid {
                        contacts: ph.contacts.clone(),
                        dur,
                        frac,
                    }
                };
                self.push(
                    tag,
                    format!("dynamics[{}][{k}]", ph.name),
                    kernel,
                    vars,
                    0.0,
                    0.0,
                );
            }
        }
    }

    /// The inverse formulation's dynamics rows of phase `pi`: the inverse
    /// dynamics at every node ([`Kernel::InverseDynamics`], group
    /// `dynamics`, `inverse dynamics at the nodes`), then the defects of
    /// every interval ([`Kernel::InverseDefect`], under `tag`), and with
    /// Hermite–Simpson the impact after the phase on its last node's
    /// impulse variables ([`Kernel::ImpactMap`]).
    fn inverse_defects(&mut self, l: &Layout, pi: usize, tag: u32, hs: bool) {
        let ph = &l.phases[pi];
        let span = self.p.spans.phases.get(pi).copied();
        let ntag = self.group(
            "dynamics",
            "inverse dynamics at the nodes",
            GroupKind::Equality,
            span,
        );
        for k in 0..ph.nodes {
            self.push(
                ntag,
                format!("inverse_dynamics[{}][{k}]", ph.name),
                Kernel::InverseDynamics {
                    contacts: ph.contacts.clone(),
                },
                l.node_vars(pi, k).collect(),
                0.0,
                0.0,
            );
        }
        for k in 0..ph.nodes.saturating_sub(1) {
            let mut vars: Vec<usize> = l.node_vars(pi, k).chain(l.node_vars(pi, k + 1)).collect();
            let dur = l.dur_of(pi, &mut vars);
            self.push(
                tag,
                format!("dynamics[{}][{k}]", ph.name),
                Kernel::InverseDefect {
                    contacts: ph.contacts.clone(),
                    dur,
                    frac: ph.frac(k),
                    hs,
                },
                vars,
                0.0,
                0.0,
            );
        }
        // The impact after the phase, on its last node's impulse variables.
        let impact = super::impact_set(self.p, &l.phases, pi);
        if l.shape.nm > 0 && !impact.is_empty() {
            let itag = self.group(
                "event",
                "inelastic impact, impulses as variables",
                GroupKind::Equality,
                span,
            );
            self.push(
                itag,
                format!("impact[{}]", ph.name),
                Kernel::ImpactMap { impact },
                l.node_vars(pi, ph.nodes - 1).collect(),
                0.0,
                0.0,
            );
        }
    }

    /// The kinematic form's `contact` groups: every foot in contact stays
    /// put between consecutive nodes ([`Kernel::StanceHold`]).
    pub(super) fn stance_hold(&mut self, l: &Layout) {
        let (p, robot) = (self.p, self.r);
        let stride = l.stride;
        for (pi, ph) in l.phases.iter().enumerate() {
            let span = p.spans.phases.get(pi).copied();
            let tag = self.group(
                "contact",
                "feet in contact stay put, kinematic form",
                GroupKind::Equality,
                span,
            );
            for &f in &ph.contacts {
                for k in 0..ph.nodes - 1 {
                    let s0 = ph.first_var + k * stride;
                    self.push(
                        tag,
                        format!("stance[{}][{}][{k}]", robot.feet[f].name, ph.name),
                        Kernel::StanceHold { foot: f },
                        (s0..s0 + 2 * stride).collect(),
                        0.0,
                        0.0,
                    );
                }
            }
        }
    }
}
