//! The events between phases (paper Sect. 3.1 item 4): `q` is continuous
//! from the last node of a phase to the first node of the next, and so is
//! `v` unless a foot touches down inelastically, where `v⁺` is the impact
//! map of `v⁻` onto the contact set after the events.
//!
//! The events that end a phase act at once: the contact set after them is
//! the phase's contacts with every touchdown added and every lift-off
//! removed, and the impact, if any, is onto that whole set: the feet that
//! stay down with the ones that land.
//! The same rule gives the contact set after the last phase, which the
//! periodicity maps back to the start.

use std::collections::BTreeSet;

use super::kernel::Kernel;
use super::layout::Layout;
use super::{Builder, GroupKind, PhaseLayout};
use crate::ir::{self, EventKind};
use crate::source::SrcSpan;

/// The events that end phase `pi`, with their indices.
pub(super) fn events_after(
    p: &ir::Problem,
    pi: usize,
) -> impl Iterator<Item = (usize, &ir::Event)> {
    p.gait
        .events
        .iter()
        .enumerate()
        .filter(move |(_, e)| e.after.0 == pi)
}

/// The contact set after the events that end phase `pi`, whether one of
/// them is an inelastic touchdown, and the span of the first touchdown.
pub(super) fn post_contacts(
    p: &ir::Problem,
    phases: &[PhaseLayout],
    pi: usize,
) -> (Vec<usize>, bool, Option<SrcSpan>) {
    let mut set: BTreeSet<usize> = phases[pi].contacts.iter().copied().collect();
    let mut touch = false;
    let mut span = None;
    for (ei, e) in events_after(p, pi) {
        match e.kind {
            EventKind::Touchdown { foot, inelastic } => {
                set.insert(foot.0);
                touch |= inelastic;
                span = span.or(p.spans.events.get(ei).copied());
            }
            EventKind::Liftoff { foot, .. } => {
                set.remove(&foot.0);
            }
        }
    }
    (set.into_iter().collect(), touch, span)
}

/// The feet the impact after phase `pi` closes (and keeps closed): the
/// post-impact contact set when one of the events is an inelastic
/// touchdown, else empty. The lowering's impact maps and the
/// `impact_impulse` sites (nodes and samples) all take it from here.
pub(crate) fn impact_set(p: &ir::Problem, phases: &[PhaseLayout], pi: usize) -> Vec<usize> {
    let (post, touch, _) = post_contacts(p, phases, pi);
    if touch { post } else { Vec::new() }
}

impl Builder<'_> {
    /// One continuity (or impact) block between each pair of consecutive
    /// phases.
    pub(super) fn events(&mut self, l: &Layout) {
        let p = self.p;
        let phases = &l.phases;
        for pi in 0..phases.len().saturating_sub(1) {
            let (post, touch, span) = post_contacts(p, phases, pi);
            let impact = if touch { post } else { Vec::new() };
            let what = if impact.is_empty() {
                "continuity of q and v"
            } else {
                "continuity of q, inelastic impact map for v"
            };
            let span = span.or(p.spans.phases.get(pi + 1).copied());
            let tag = self.group("event", what, GroupKind::Equality, span);
            let last = phases[pi].nodes - 1;
            let vars = l
                .node_vars(pi, last)
                .chain(l.node_vars(pi + 1, 0))
                .collect();
            self.push(
                tag,
                format!("event[{}->{}]", phases[pi].name, phases[pi + 1].name),
                Kernel::Continuity { impact },
                vars,
                0.0,
                0.0,
            );
        }
    }
}
