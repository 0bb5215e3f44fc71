//! `step_width LOWER .. UPPER`: the lateral distance of the two feet of
//! each mirror pair, `(p_L − p_R) · y_ψ` along the lateral axis of the
//! base's heading (as `leg_distance` measures it, with `L` the foot on the
//! left at the neutral pose), stays within the range at every node of the
//! phases, swinging or in contact. A planar model has no lateral
//! dimension: there it writes no rows.

use super::leg_distance::LateralKernel;
use super::{Instant, Kind, Lower, Measure, Parse, PathKernel, Site};
use crate::check::units::Dim;
use crate::diagnostic::Code;
use crate::ir::FootId;
use humanoid_grammar::Term;

/// The step-width range.
#[derive(Debug, Clone, PartialEq)]
pub struct StepWidth {
    /// Least lateral distance (m).
    pub lower: f64,
    /// Largest lateral distance (m).
    pub upper: f64,
    /// The foot pairs (from the mirror map, as for `self_collision`).
    pub pairs: Vec<(FootId, FootId)>,
}

impl Kind for StepWidth {
    type Kernel = LateralKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("step_width", "step_width LENGTH .. LENGTH")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let [t @ Term::Range(..)] = p.args() else {
            p.malformed("malformed constraint");
            return None;
        };
        let t = t.clone();
        let (lower, upper) = p.c.range(p.f, &t, Dim::LENGTH, "the step width")?;
        if lower < 0.0 {
            p.error_at(
                0,
                Code::NotPositive,
                "the least step width must not be negative (the legs would cross)",
                "negative",
            );
            return None;
        }
        Some(StepWidth {
            lower,
            upper,
            pairs: Vec::new(),
        })
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        Site::node_if(!at.robot.planar)
    }

    fn lower(&self, l: &mut Lower<'_, '_>, _: Site) {
        for &(a, b) in &self.pairs {
            let (left, right) = super::self_collision::oriented(l.robot, a.0, b.0);
            let label = l.label("width", left);
            l.push_range(
                "step width lower <= (p_L - p_R) . y <= upper",
                label,
                PathKernel::StepWidth(LateralKernel { left, right }),
                (self.lower, self.upper),
            );
        }
    }

    fn measure(&self, m: &mut Measure<'_>, _: Site) {
        for &(a, b) in &self.pairs {
            let (left, right) = super::self_collision::oriented(m.robot, a.0, b.0);
            let (pl, _) = m.robot.foot_pose(m.data, left);
            let (pr, _) = m.robot.foot_pose(m.data, right);
            let w = super::leg_distance::lateral(&m.robot.base_rpy(m.q), &pl, &pr);
            let at = m.foot_name(left);
            m.offer(
                "step width outside its range",
                "m",
                (self.lower - w).max(w - self.upper),
                at,
            );
        }
    }
}
