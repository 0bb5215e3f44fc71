//! `leg_reach <= LENGTH`: each foot in contact stays within reach of its
//! hip, `‖p_hip − p_foot‖ ≤ l` (paper item 3; planar: in the x-z plane).
//! Every foot in contact in the constraint's phases needs a `hip` link.

use humanoid_dynamics::LinkId;
use nalgebra::Vector3;

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
};
use crate::check::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::lower::kernel::NodeShape;
use crate::lower::robot::{Real, RobotModel, c};
use humanoid_grammar::OpKind;

/// The reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegReach {
    /// `l_hip-leg` (m).
    pub max: f64,
}

/// Cone rows `[l, p_hip − p_foot]` (x, z in planar models) of one foot.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachKernel {
    /// Foot.
    pub foot: usize,
    /// Hip link.
    pub hip: LinkId,
    /// `l`.
    pub max: f64,
}

impl Kind for LegReach {
    type Kernel = ReachKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] = &[("leg_reach", "leg_reach <= LENGTH")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let v = p.relation_at(OpKind::Le, 0)?;
        let max = p.quantity(v, Dim::LENGTH, "the leg reach")?;
        if max <= 0.0 {
            p.error_at(
                v,
                Code::NotPositive,
                "the leg reach must be positive",
                "not positive",
            );
            return None;
        }
        if let Some(fs) = p.feet {
            for (foot, _) in p.stance_feet() {
                if fs[foot.0].hip.is_none() {
                    let d = Diagnostic::error(
                        Code::LegReachWithoutHip,
                        format!(
                            "`leg_reach` needs the hip link of foot `{}`",
                            fs[foot.0].name
                        ),
                        p.line_span(),
                        "hip unknown",
                    )
                    .with_label(p.ctx.feet[foot.0].1, "this foot has no `hip`")
                    .with_hint("add `hip LINK` to the foot");
                    p.c.push(d);
                    return None;
                }
            }
        }
        Some(LegReach { max })
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        at.contact_feet()
            .into_iter()
            .filter(|s| matches!(*s, Site::Foot { foot, .. } if at.robot.feet[foot].hip.is_some()))
            .collect()
    }

    fn lower(&self, l: &mut Lower<'_, '_>, site: Site) {
        let Site::Foot { foot, .. } = site else {
            return;
        };
        let Some(hip) = l.robot.feet[foot].hip else {
            return;
        };
        let k = PathKernel::LegReach(ReachKernel {
            foot,
            hip,
            max: self.max,
        });
        l.push_cone(
            "leg reach |p_hip - p_contact| <= l",
            l.label("reach", foot),
            k,
        );
    }

    fn measure(&self, m: &mut Measure<'_>, site: Site) {
        let Site::Foot { foot, .. } = site else {
            return;
        };
        let r = m.robot;
        let Some(hip) = r.feet[foot].hip else { return };
        let (pf, _) = r.foot_pose(m.data, foot);
        let d = r.link_origin(m.data, hip) - pf;
        let dist = if r.planar { d[0].hypot(d[2]) } else { d.norm() };
        m.offer(
            "leg reach ‖p_hip − p_foot‖ − l",
            "m",
            dist - self.max,
            m.foot_name(foot),
        );
    }
}

impl PathKernelRule for ReachKernel {
    fn rows(&self, r: &RobotModel) -> usize {
        if r.planar { 3 } else { 4 }
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..s.nq)
    }

    fn eval<T: Real>(&self, mut k: KernelInput<'_, T>, out: &mut [T]) {
        let (p, _) = k.foot_pose(self.foot, Some(self.hip));
        let r = k.r;
        let h: Vector3<T> = r.link_origin(k.data, self.hip);
        out[0] = c(self.max);
        if r.planar {
            out[1] = h[0] - p[0];
            out[2] = h[2] - p[2];
        } else {
            out[1] = h[0] - p[0];
            out[2] = h[1] - p[1];
            out[3] = h[2] - p[2];
        }
    }
}
