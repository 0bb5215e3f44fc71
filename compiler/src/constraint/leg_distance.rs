//! `leg_distance LEFT RIGHT >= LENGTH`: the legs never cross. The foot
//! LEFT stays at least LENGTH to the left of the foot RIGHT, measured
//! along the lateral axis of the base's heading, `(p_L − p_R) · y_ψ ≥ d`
//! with `y_ψ = (−sin ψ, cos ψ, 0)` and `ψ` the base's yaw, at every node of
//! the phases, whether a foot is in contact or swinging. A signed lateral
//! distance, not a Euclidean one: a swing foot that passes the stance foot
//! on the wrong side, or lands beyond it, violates it however far apart
//! the feet are in x. With LENGTH the sole width plus a margin, the soles
//! do not overlap in plan view either. A planar model keeps its legs in
//! their planes, so there the constraint holds by construction and writes
//! no rows.

use nalgebra::Vector3;

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
};
use crate::check::units::Dim;
use crate::diagnostic::Code;
use crate::ir::FootId;
use crate::lower::kernel::{NodeShape, node};
use crate::lower::robot::{Real, RobotModel};
use humanoid_grammar::OpKind;

/// The two feet and the distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegDistance {
    /// The foot that stays on the left.
    pub left: FootId,
    /// The foot that stays on the right.
    pub right: FootId,
    /// Least lateral distance (m).
    pub min: f64,
}

/// Row `(p_L − p_R) · y_ψ` (≥ min) at one node.
#[derive(Debug, Clone, PartialEq)]
pub struct LateralKernel {
    /// Left foot.
    pub left: usize,
    /// Right foot.
    pub right: usize,
}

impl Kind for LegDistance {
    type Kernel = LateralKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("leg_distance", "leg_distance LEFT RIGHT >= LENGTH")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let v = p.relation_at(OpKind::Ge, 2)?;
        let left = p.foot(0)?;
        let right = p.foot(1)?;
        if left == right {
            p.error_at(
                1,
                Code::FootTwice,
                "`leg_distance` needs two different feet",
                "the same foot again",
            );
            return None;
        }
        let min = p.non_negative(v, Dim::LENGTH, "the leg distance")?;
        Some(LegDistance { left, right, min })
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        Site::node_if(!at.robot.planar)
    }

    fn lower(&self, l: &mut Lower<'_, '_>, _: Site) {
        let k = PathKernel::LegDistance(LateralKernel {
            left: self.left.0,
            right: self.right.0,
        });
        let label = l.label("lateral", self.left.0);
        l.push_ge(
            "lateral leg distance (p_L - p_R) . y >= d",
            label,
            k,
            self.min,
        );
    }

    fn measure(&self, m: &mut Measure<'_>, _: Site) {
        let (pl, _) = m.robot.foot_pose(m.data, self.left.0);
        let (pr, _) = m.robot.foot_pose(m.data, self.right.0);
        let lateral = lateral(&m.robot.base_rpy(m.q), &pl, &pr);
        let at = m.foot_name(self.left.0);
        m.offer(
            "lateral leg distance d − (p_L − p_R) · y",
            "m",
            self.min - lateral,
            at,
        );
    }
}

/// `(p_L − p_R) · (−sin ψ, cos ψ, 0)` with `ψ` the yaw of `rpy`.
pub(crate) fn lateral<T: Real>(rpy: &[T; 3], pl: &Vector3<T>, pr: &Vector3<T>) -> T {
    let d = pl - pr;
    let (s, cy) = (rpy[2].sin(), rpy[2].cos());
    cy * d[1] - s * d[0]
}

impl PathKernelRule for LateralKernel {
    fn rows(&self, _: &RobotModel) -> usize {
        1
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..s.nq)
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { r, s, data, x, .. } = k;
        let (q, _, _) = node(s, x, 0);
        let right_link = r.feet[self.right].contact.link;
        r.foot_kinematics(data, &q, self.left, Some(right_link));
        let (pl, _) = r.foot_pose(data, self.left);
        let (pr, _) = r.foot_pose(data, self.right);
        out[0] = lateral(&r.base_rpy(&q), &pl, &pr);
    }
}

#[cfg(test)]
mod tests {
    use super::lateral;
    use nalgebra::Vector3;

    /// The lateral distance turns with the heading: facing +x, left is +y;
    /// facing +y (ψ = 90°), left is −x.
    #[test]
    fn lateral_axis_follows_the_heading() {
        let (pl, pr) = (
            Vector3::new(0.3_f64, 0.1, 0.0),
            Vector3::new(0.0_f64, -0.05, 0.2),
        );
        let ahead: [f64; 3] = [0.0; 3];
        assert!((lateral(&ahead, &pl, &pr) - 0.15).abs() < 1e-15);
        let quarter = std::f64::consts::FRAC_PI_2;
        assert!((lateral(&[0.4, -0.2, quarter], &pl, &pr) + 0.3).abs() < 1e-15);
        // Crossed feet give a negative distance.
        assert!(lateral(&ahead, &pr, &pl) < 0.0);
    }
}
