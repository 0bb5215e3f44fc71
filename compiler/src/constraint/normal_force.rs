//! `normal_force >= FORCE`: each loaded foot pushes on the ground with at
//! least this normal force (paper item 3; unilateral contact at 0 N).

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
    scaled_wrench,
};
use crate::check::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::lower::kernel::NodeShape;
use crate::lower::robot::{Real, RobotModel};
use humanoid_grammar::OpKind;

/// The minimum normal force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalForce {
    /// Minimum normal force (N).
    pub min: f64,
}

/// Row `F_z` (≥ min, in units of the robot's weight) of one foot.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalForceKernel {
    /// Contacts at the node.
    pub contacts: Vec<usize>,
    /// Position of the foot in `contacts`.
    pub slot: usize,
}

impl Kind for NormalForce {
    type Kernel = NormalForceKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("normal_force", "normal_force >= FORCE")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let v = p.relation_at(OpKind::Ge, 0)?;
        let min = p.quantity(v, Dim::FORCE, "the minimum normal force")?;
        if min < 0.0 {
            let d = Diagnostic::error(
                Code::NotPositive,
                "the minimum normal force must not be negative",
                p.span(&p.entry.terms[1 + v]),
                "a foot cannot pull the ground",
            )
            .with_hint("unilateral contact: F_z >= 0");
            p.c.push(d);
            return None;
        }
        Some(NormalForce { min })
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        at.loaded_feet()
    }

    fn lower(&self, l: &mut Lower<'_, '_>, site: Site) {
        let Site::Foot { slot, foot } = site else {
            return;
        };
        let k = PathKernel::NormalForce(NormalForceKernel {
            contacts: l.contacts.to_vec(),
            slot,
        });
        let min = self.min * l.robot.wrench_scale();
        l.push_ge("normal force F_z >= min", l.label("fz", foot), k, min);
    }

    fn measure(&self, m: &mut Measure<'_>, site: Site) {
        let (Site::Foot { slot, foot }, Some(ws)) = (site, m.wrenches) else {
            return;
        };
        let v = self.min - ws[slot][2];
        m.offer("normal force min − F_z", "N", v, m.foot_name(foot));
    }
}

impl PathKernelRule for NormalForceKernel {
    fn rows(&self, _: &RobotModel) -> usize {
        1
    }

    fn direct_locals(&self, _: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..0)
    }

    fn dyn_contacts(&self) -> Option<&[usize]> {
        Some(&self.contacts)
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { r, forces, .. } = k;
        out[0] = scaled_wrench(r, &self.contacts, self.slot, forces)[2];
    }
}
