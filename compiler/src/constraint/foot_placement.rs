//! `foot_placement`: the feet in contact stay where they were placed, flat
//! (paper item 4). Its rows are the placement rows the lowering writes at
//! each phase's first node and event (`GaitNlp`); the contact-constrained
//! dynamics holds the feet in between. The verification measures the drift
//! of each foot in contact from its place at the phase start.

use super::{Instant, Kind, Lower, Measure, NoKernel, Parse, Site};

/// The stance feet at their placements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlacement;

impl Kind for FootPlacement {
    type Kernel = NoKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] = &[("foot_placement", "foot_placement")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        p.no_args().then_some(FootPlacement)
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        at.contact_feet()
    }

    fn lower(&self, _: &mut Lower<'_, '_>, _: Site) {}

    fn measure(&self, m: &mut Measure<'_>, site: Site) {
        let Site::Foot { foot, .. } = site else {
            return;
        };
        let (pf, _) = m.robot.foot_pose(m.data, foot);
        let drift = (pf - m.start_feet[foot]).norm();
        let at = m.foot_name(foot);
        m.offer("stance-foot drift from the phase start", "m", drift, at);
    }
}
