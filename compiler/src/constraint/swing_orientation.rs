//! `swing_orientation FOOT <= ANGLE`: the swing foot's roll, pitch and yaw
//! stay in a cone of that half-angle, `‖FO‖ ≤ U_orient` (paper item 3;
//! planar: `|pitch| ≤ U`).

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
    orientation_cone,
};
use crate::ir::FootId;
use crate::lower::kernel::NodeShape;
use crate::lower::robot::{Real, RobotModel, rpy};
use humanoid_grammar::OpKind;

/// The swing foot and its bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingOrientation {
    /// The swing foot.
    pub foot: FootId,
    /// `U_orient` (rad).
    pub max: f64,
}

/// Cone rows `[U, roll, pitch, yaw]` (planar: `[U, pitch]`) of a foot.
#[derive(Debug, Clone, PartialEq)]
pub struct OrientationKernel {
    /// Foot.
    pub foot: usize,
    /// `U_orient`.
    pub max: f64,
}

impl Kind for SwingOrientation {
    type Kernel = OrientationKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("swing_orientation", "swing_orientation FOOT <= ANGLE")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let v = p.relation_at(OpKind::Le, 1)?;
        let foot = p.foot(0)?;
        p.swing_foot(foot, 0);
        let max = p.angle_bound(v)?;
        Some(SwingOrientation { foot, max })
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        Site::node_if(!at.contacts.contains(&self.foot.0))
    }

    fn lower(&self, l: &mut Lower<'_, '_>, _: Site) {
        let k = PathKernel::SwingOrientation(OrientationKernel {
            foot: self.foot.0,
            max: self.max,
        });
        l.push_cone(
            "swing-foot orientation ||FO|| <= U",
            l.label("orient", self.foot.0),
            k,
        );
    }

    fn measure(&self, m: &mut Measure<'_>, _: Site) {
        let (_, rot) = m.robot.foot_pose(m.data, self.foot.0);
        let norm = super::angle_norm(m.robot, &rpy(&rot));
        m.offer(
            "swing orientation ‖FO‖ − U",
            "rad",
            norm - self.max,
            m.foot_name(self.foot.0),
        );
    }
}

impl PathKernelRule for OrientationKernel {
    fn rows(&self, r: &RobotModel) -> usize {
        if r.planar { 2 } else { 4 }
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..s.nq)
    }

    fn eval<T: Real>(&self, mut k: KernelInput<'_, T>, out: &mut [T]) {
        let (_, rot) = k.foot_pose(self.foot, None);
        orientation_cone(k.r, self.max, &rpy(&rot), out);
    }
}
