//! `liftoff_force FOOT…`: the contact force of a foot is zero at the end
//! of a phase that ends with its lift-off (paper item 2), so that it
//! leaves the ground without a jump in force. A lift-off event with
//! `force zero` asks for the same. [`zero_force_sites`] is the one rule for
//! where these conditions hold; the lowering writes their rows there, and
//! every force constraint ([`super::Instant::loaded_feet`]) and the
//! verification leave those feet out at that node.

use super::{Instant, Kind, Lower, Measure, NoKernel, Parse, Site};
use crate::diagnostic::Code;
use crate::ir::{self, EventKind, FootId};
use crate::source::SrcSpan;

/// The feet that lift off.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftoffForce {
    /// Feet.
    pub feet: Vec<FootId>,
}

impl Kind for LiftoffForce {
    type Kernel = NoKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("liftoff_force", "liftoff_force FOOT…")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let mut list = Vec::new();
        for i in 0..p.args().len() {
            let foot = p.foot(i)?;
            if let Some(g) = p.gait {
                for &ph in p.phases {
                    let lifts = g.events.iter().any(|ev| {
                        ev.after == ph
                            && matches!(ev.kind, EventKind::Liftoff { foot: x, .. } if x == foot)
                    });
                    if !lifts {
                        let d = p
                            .arg_error(
                                i,
                                Code::LiftoffForceWithoutLiftoff,
                                format!(
                                    "`liftoff_force` on foot `{}`, which does not lift off after phase `{}`",
                                    p.ctx.feet[foot.0].0, p.ctx.phases[ph.0]
                                ),
                                "no lift-off event for this foot",
                            )
                            .with_hint(
                                "the zero-force condition belongs to the phase that ends with the foot's lift-off",
                            );
                        p.c.push(d);
                        return None;
                    }
                }
            }
            list.push(foot);
        }
        if list.is_empty() {
            p.c.arity(p.f, p.entry, 1, "liftoff_force FOOT");
            return None;
        }
        Some(LiftoffForce { feet: list })
    }

    /// Its rows are the zero-force rows of [`zero_force_sites`], not path
    /// rows.
    fn sites(&self, _: &Instant<'_>) -> Vec<Site> {
        Vec::new()
    }

    fn lower(&self, _: &mut Lower<'_, '_>, _: Site) {}

    fn measure(&self, _: &mut Measure<'_>, _: Site) {}
}

/// Where the contact force is zero: `(phase, foot)` at the phase's last
/// node, with the spec span that asks for it. First the lift-off events
/// with `force zero` whose foot is in contact with another one (a foot
/// that is the only contact carries the robot until it leaves), then the
/// `liftoff_force` constraints whose foot is in contact; each pair once.
pub fn zero_force_sites(p: &ir::Problem) -> Vec<((usize, usize), Option<SrcSpan>)> {
    let mut out: Vec<((usize, usize), Option<SrcSpan>)> = Vec::new();
    let contacts = |pi: usize| &p.gait.phases[pi].contacts;
    for (ei, e) in p.gait.events.iter().enumerate() {
        if let EventKind::Liftoff {
            foot,
            zero_force: true,
        } = e.kind
        {
            let pi = e.after.0;
            if contacts(pi).contains(&foot) && contacts(pi).len() > 1 {
                let key = (pi, foot.0);
                if !out.iter().any(|(k, _)| *k == key) {
                    out.push((key, p.spans.events.get(ei).copied()));
                }
            }
        }
    }
    for (ci, con) in p.constraints.iter().enumerate() {
        if let super::ConstraintKind::LiftoffForce(LiftoffForce { feet }) = &con.kind {
            for ph in &con.phases {
                for f in feet {
                    let key = (ph.0, f.0);
                    if contacts(ph.0).contains(f) && !out.iter().any(|(k, _)| *k == key) {
                        out.push((key, p.spans.constraints.get(ci).copied()));
                    }
                }
            }
        }
    }
    out
}

/// The feet whose contact force is zero at the end of phase `pi` (see
/// [`zero_force_sites`]).
pub fn zero_force_feet(p: &ir::Problem, pi: usize) -> Vec<usize> {
    zero_force_sites(p)
        .into_iter()
        .filter(|((ph, _), _)| *ph == pi)
        .map(|((_, f), _)| f)
        .collect()
}
