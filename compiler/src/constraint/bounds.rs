//! `bounds [position] [velocity] [torque]`: the joints' magnitude bounds
//! (paper item 1) as variable bounds at every node of the phases, the
//! merged bounds of each [`crate::ir::Joint`].

use super::{Instant, Kind, Lower, Measure, NoKernel, Parse, Site};
use crate::ir::{self, BoundSet};

/// Which bounds apply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds(pub BoundSet);

impl Kind for Bounds {
    type Kernel = NoKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("bounds", "bounds [position] [velocity] [torque]")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let mut set = BoundSet::default();
        if p.args().is_empty() {
            set = BoundSet {
                position: true,
                velocity: true,
                torque: true,
            };
        }
        for i in 0..p.args().len() {
            let t = &p.entry.terms[1 + i];
            match p
                .c
                .keyword(p.f, t, &["position", "velocity", "torque"], "bound")
            {
                Some(0) => set.position = true,
                Some(1) => set.velocity = true,
                Some(_) => set.torque = true,
                None => return None,
            }
        }
        Some(Bounds(set))
    }

    fn sites(&self, _: &Instant<'_>) -> Vec<Site> {
        vec![Site::Node]
    }

    /// Variable bounds cover the whole phase: recorded once, at its first
    /// node.
    fn lower(&self, l: &mut Lower<'_, '_>, _: Site) {
        if l.k == 0 {
            l.bounds.push((l.phase.0, self.0, l.span));
        }
    }

    fn measure(&self, m: &mut Measure<'_>, _: Site) {
        let r = m.robot;
        for (a, id) in r.act_ir.iter().enumerate() {
            let j = &m.problem.robot.joints[id.0];
            let viol =
                |b: Option<ir::Bounds>, x: f64| b.map_or(0.0, |b| (b.lower - x).max(x - b.upper));
            let (q, v, u) = (m.q[r.act_q[a]], m.v[r.act_v[a]], m.tau[a]);
            if self.0.position {
                m.offer("position bounds", "rad", viol(j.position, q), || {
                    r.act_names[a].clone()
                });
            }
            if self.0.velocity {
                m.offer("velocity bounds", "rad/s", viol(j.velocity, v), || {
                    r.act_names[a].clone()
                });
            }
            if self.0.torque {
                m.offer("torque bounds", "N m", viol(j.torque, u), || {
                    r.act_names[a].clone()
                });
            }
        }
    }
}
