//! `base_orientation <= ANGLE`: the floating base (the torso) keeps its
//! roll, pitch and yaw in a cone of that half-angle, the base part of the
//! paper's item 1 (planar base: `|pitch| ≤ U`). A fixed base has none.

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
    orientation_cone,
};
use crate::diagnostic::{Code, Diagnostic};
use crate::ir;
use crate::lower::kernel::{NodeShape, node};
use crate::lower::robot::{Real, RobotModel};
use humanoid_grammar::OpKind;

/// The bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseOrientation {
    /// Bound (rad).
    pub max: f64,
}

/// Cone rows `[U, roll, pitch, yaw]` of the floating base's rotation
/// (planar base: `[U, pitch]`).
#[derive(Debug, Clone, PartialEq)]
pub struct BaseKernel {
    /// Bound (rad).
    pub max: f64,
}

impl Kind for BaseOrientation {
    type Kernel = BaseKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("base_orientation", "base_orientation <= ANGLE")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let v = p.relation_at(OpKind::Le, 0)?;
        let max = p.angle_bound(v)?;
        if p.robot.is_some_and(|r| r.base == ir::BaseKind::Fixed) {
            let d = Diagnostic::error(
                Code::BaseOrientationFixedBase,
                "`base_orientation` needs a moving base",
                p.line_span(),
                "the base is fixed",
            )
            .with_hint("write `base floating` or `base planar` in the robot block");
            p.c.push(d);
            return None;
        }
        Some(BaseOrientation { max })
    }

    fn sites(&self, _: &Instant<'_>) -> Vec<Site> {
        vec![Site::Node]
    }

    fn lower(&self, l: &mut Lower<'_, '_>, _: Site) {
        let label = format!("{}.base[{}][{}]", l.name, l.phase.1, l.k);
        let k = PathKernel::BaseOrientation(BaseKernel { max: self.max });
        l.push_cone("base orientation ||(roll, pitch, yaw)|| <= U", label, k);
    }

    fn measure(&self, m: &mut Measure<'_>, _: Site) {
        let norm = super::angle_norm(m.robot, &m.robot.base_rpy(m.q));
        m.offer(
            "base orientation ‖(roll, pitch, yaw)‖ − U",
            "rad",
            norm - self.max,
            || "base".to_string(),
        );
    }
}

impl PathKernelRule for BaseKernel {
    fn rows(&self, r: &RobotModel) -> usize {
        if r.planar { 2 } else { 4 }
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..s.nq)
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { r, s, x, .. } = k;
        let (q, _, _) = node(s, x, 0);
        orientation_cone(r, self.max, &r.base_rpy(&q), out);
    }
}
