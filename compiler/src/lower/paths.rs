//! Path constraints (paper Sect. 3.1 item 3): each constraint kind's rows
//! at every node of the phases it names, and the zero-force rows at
//! lift-off.
//!
//! A kind decides where it applies at a node (its sites, from the node's
//! contacts and its place in the phase: [`crate::constraint`]) and writes
//! its rows there; the same sites rule serves the lowering and the 1 kHz
//! verification, so the two check the same conditions. The lowering here
//! only walks the nodes, in the spec's order of the constraints, then of
//! their phases, then of the nodes, and hands each kind its node: its
//! variables, its time as a fraction of the phase, the phase's duration
//! and contacts. A `bounds` constraint writes no rows: it records its
//! phases, and the bounds go on the variables (`layout`).
//!
//! A foot whose contact force is zero at the end of a phase that ends
//! with its lift-off
//! ([`zero_force_sites`](crate::constraint::liftoff_force::zero_force_sites),
//! the one rule for where) has the rows `f_c = 0` at the phase's last
//! node, so that it leaves the ground without a jump in force; the force
//! constraints of that node leave the foot out (`zero_at_end`).

use super::kernel::Kernel;
use super::layout::Layout;
use super::{Builder, GroupKind};
use crate::ir;
use crate::source::SrcSpan;

impl Builder<'_> {
    /// The zero-force rows and every path constraint's rows at every node
    /// of its phases; returns the `bounds` constraints' `(phase, set,
    /// span)`.
    pub(super) fn paths(
        &mut self,
        l: &Layout,
        durations: &[f64],
    ) -> Vec<(usize, ir::BoundSet, Option<SrcSpan>)> {
        let (p, robot) = (self.p, self.r);
        let phases = &l.phases;
        // Zero-force nodes (lift-off): the last node of the phase.
        let zero_sites = crate::constraint::liftoff_force::zero_force_sites(p);
        let zero_span: Vec<((usize, usize, usize), Option<SrcSpan>)> = zero_sites
            .iter()
            .map(|&((pi, f), span)| ((pi, phases[pi].nodes - 1, f), span))
            .collect();
        for ((pi, k, f), span) in &zero_span {
            let tag = self.group(
                "liftoff_force",
                "f_c = 0 at lift-off",
                GroupKind::Equality,
                *span,
            );
            let slot = phases[*pi]
                .contacts
                .iter()
                .position(|x| x == f)
                .unwrap_or(0);
            self.push(
                tag,
                format!(
                    "liftoff_force[{}][{}]",
                    robot.feet[*f].name, phases[*pi].name
                ),
                Kernel::ZeroForce {
                    contacts: phases[*pi].contacts.clone(),
                    slot,
                },
                l.node_vars(*pi, *k).collect(),
                0.0,
                0.0,
            );
        }

        // Path constraints: each kind's sites at each node of its phases
        // (`crate::constraint`).
        let has_cop = crate::constraint::has_cop(p);
        let mut bounds_spans: Vec<(usize, ir::BoundSet, Option<SrcSpan>)> = Vec::new();
        let zero_at_end: Vec<Vec<usize>> = (0..phases.len())
            .map(|pi| crate::constraint::liftoff_force::zero_force_feet(p, pi))
            .collect();
        let impact: Vec<Vec<usize>> = (0..phases.len())
            .map(|pi| super::events::impact_set(p, phases, pi))
            .collect();
        for (ci, con) in p.constraints.iter().enumerate() {
            let span = p.spans.constraints.get(ci).copied();
            for ph in &con.phases {
                let pi = ph.0;
                let phl = &phases[pi];
                for k in 0..phl.nodes {
                    let at = crate::constraint::Instant {
                        robot,
                        contacts: &phl.contacts,
                        start: k == 0,
                        end: k + 1 == phl.nodes,
                        zero_at_end: &zero_at_end[pi],
                        has_cop,
                        impact: &impact[pi],
                    };
                    let sites = con.kind.sites(&at);
                    if sites.is_empty() {
                        continue;
                    }
                    let mut low = crate::constraint::Lower {
                        b: self,
                        robot,
                        name: &con.name,
                        span,
                        phase: (pi, &phl.name),
                        k,
                        at: phl.mesh[k],
                        dur: phl.dur,
                        durations,
                        contacts: &phl.contacts,
                        impact: &impact[pi],
                        vars: l.node_vars(pi, k).collect(),
                        bounds: &mut bounds_spans,
                    };
                    for site in sites {
                        con.kind.lower(&mut low, site);
                    }
                }
            }
        }
        bounds_spans
    }
}
