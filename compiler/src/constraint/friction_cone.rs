//! `friction_cone [margin SHARE]`: each loaded foot's contact force lies
//! in its friction cone, `‖F_t‖ ≤ μ_t F_z`, and for a sole with `mu_d` in
//! 3-D also `|T_z| ≤ μ_d F_z` (paper item 3). A margin `m` narrows both
//! coefficients to `(1 − m) μ`, keeping friction in reserve for the
//! walker's feedback on hardware.

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
    scaled_wrench,
};
use crate::lower::kernel::NodeShape;
use crate::lower::robot::{Real, RobotModel, c};

/// The friction cones of the loaded feet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionCone {
    /// Share of the coefficients kept back (0 ≤ m < 1).
    pub margin: f64,
}

/// Its kernels.
#[derive(Debug, Clone, PartialEq)]
pub enum ConeKernel {
    /// Rows `[μ F_z, F_x, (F_y)]` (a second-order cone; planar: no `F_y`).
    Cone {
        /// Contacts at the node.
        contacts: Vec<usize>,
        /// Position of the foot in `contacts`.
        slot: usize,
        /// `1 − m`.
        keep: f64,
    },
    /// Rows `[μ_d F_z − T_z, μ_d F_z + T_z]` (≥ 0).
    Torsion {
        /// Contacts at the node.
        contacts: Vec<usize>,
        /// Position of the foot in `contacts`.
        slot: usize,
        /// `1 − m`.
        keep: f64,
    },
}

impl Kind for FrictionCone {
    type Kernel = ConeKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("friction_cone", "friction_cone [margin SHARE]")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let margin = p.margin()?;
        Some(FrictionCone { margin })
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        at.loaded_feet()
    }

    fn lower(&self, l: &mut Lower<'_, '_>, site: Site) {
        let Site::Foot { slot, foot } = site else {
            return;
        };
        let contacts = l.contacts.to_vec();
        let keep = 1.0 - self.margin;
        let cone = ConeKernel::Cone {
            contacts: contacts.clone(),
            slot,
            keep,
        };
        l.push_cone(
            "friction cone",
            l.label("cone", foot),
            PathKernel::FrictionCone(cone),
        );
        let f = &l.robot.feet[foot];
        if f.sole.is_some() && !l.robot.planar && f.mu_d.is_some() {
            let k = PathKernel::FrictionCone(ConeKernel::Torsion {
                contacts,
                slot,
                keep,
            });
            l.push_ge(
                "torsional friction |T_z| <= mu_d F_z",
                l.label("torsion", foot),
                k,
                0.0,
            );
        }
    }

    fn measure(&self, m: &mut Measure<'_>, site: Site) {
        let (Site::Foot { slot, foot }, Some(ws)) = (site, m.wrenches) else {
            return;
        };
        let w = ws[slot];
        let r = m.robot;
        let keep = 1.0 - self.margin;
        m.offer(
            "friction cone ‖F_t‖ − μ_t F_z",
            "N",
            outside_cone(r, foot, &w, keep),
            m.foot_name(foot),
        );
        if let Some(mu_d) = r.feet[foot].mu_d
            && r.feet[foot].sole.is_some()
            && !r.planar
        {
            let at = m.foot_name(foot);
            m.offer(
                "torsion |T_z| − μ_d F_z",
                "N m",
                w[5].abs() - keep * mu_d * w[2],
                at,
            );
        }
    }
}

/// How far (N) the wrench `w` of foot `f` lies outside its friction cone.
pub fn violation(r: &RobotModel, f: usize, w: &[f64; 6]) -> f64 {
    outside_cone(r, f, w, 1.0)
}

/// How far (N) the wrench `w` of foot `f` lies outside the cone of
/// coefficient `keep μ_t`.
fn outside_cone(r: &RobotModel, f: usize, w: &[f64; 6], keep: f64) -> f64 {
    let ft = if r.planar {
        w[0].abs()
    } else {
        w[0].hypot(w[1])
    };
    (ft - keep * r.feet[f].mu_t * w[2]).max(0.0)
}

impl PathKernelRule for ConeKernel {
    fn rows(&self, r: &RobotModel) -> usize {
        match self {
            ConeKernel::Cone { .. } if r.planar => 2,
            ConeKernel::Cone { .. } => 3,
            ConeKernel::Torsion { .. } => 2,
        }
    }

    fn direct_locals(&self, _: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..0)
    }

    fn dyn_contacts(&self) -> Option<&[usize]> {
        match self {
            ConeKernel::Cone { contacts, .. } | ConeKernel::Torsion { contacts, .. } => {
                Some(contacts)
            }
        }
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { r, forces, .. } = k;
        match self {
            ConeKernel::Cone {
                contacts,
                slot,
                keep,
            } => {
                let w = scaled_wrench(r, contacts, *slot, forces);
                let mu = keep * r.feet[contacts[*slot]].mu_t;
                out[0] = c::<T>(mu) * w[2];
                out[1] = w[0];
                if !r.planar {
                    out[2] = w[1];
                }
            }
            ConeKernel::Torsion {
                contacts,
                slot,
                keep,
            } => {
                let w = scaled_wrench(r, contacts, *slot, forces);
                let mu = keep * r.feet[contacts[*slot]].mu_d.unwrap_or(0.0);
                out[0] = c::<T>(mu) * w[2] - w[5];
                out[1] = c::<T>(mu) * w[2] + w[5];
            }
        }
    }
}
