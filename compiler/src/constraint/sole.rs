//! `cop_in_sole`, `fri_in_sole`, `zmp_in_hull`: the centre of pressure of
//! each loaded sole lies in the sole (paper item 3 and Sect. 4.1). The FRI
//! point of a foot in contact is its CoP (eq. 3), and the ZMP lies in the
//! hull of the CoPs, so all three are the same rows: `(l/2 ∓ p_r) F_z ± T`
//! per sole edge. With a CoP or FRI constraint in the spec, a ZMP
//! constraint adds nothing and is left out. A margin `m` shrinks the sole
//! about its centre to `(1 − m)` of its length and width, keeping the
//! centre of pressure away from the edges, where the foot would tip.

use nalgebra::Vector3;

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
    scaled_wrench,
};
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::FootShape;
use crate::lower::kernel::{NodeShape, node};
use crate::lower::robot::{Real, RobotModel, c};

/// Which point the spec names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolePoint {
    /// `cop_in_sole`.
    Cop,
    /// `fri_in_sole`.
    Fri,
    /// `zmp_in_hull`.
    Zmp,
}

/// A pressure point inside the soles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sole {
    /// Which point.
    pub point: SolePoint,
    /// Share of the sole's length and width kept back (0 ≤ m < 1).
    pub margin: f64,
}

/// CoP inside the sole of one foot: rows `(l_x/2 ∓ p_r,x) F_z ± T_y`, then
/// `(l_y/2 ∓ p_r,y) F_z ∓ T_x` (sole-frame torques about `p_r`, the sole
/// centred on its frame origin, ≥ 0); planar: the two `T_y` rows only.
#[derive(Debug, Clone, PartialEq)]
pub struct CopKernel {
    /// Contacts at the node.
    pub contacts: Vec<usize>,
    /// Position of the foot in `contacts`.
    pub slot: usize,
    /// `1 − m`.
    pub keep: f64,
}

impl Kind for Sole {
    type Kernel = CopKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] = &[
        ("cop_in_sole", "cop_in_sole [margin SHARE]"),
        ("zmp_in_hull", "zmp_in_hull [margin SHARE]"),
        ("fri_in_sole", "fri_in_sole [margin SHARE]"),
    ];

    fn parse(keyword: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let margin = p.margin()?;
        let point = match keyword {
            "cop_in_sole" => SolePoint::Cop,
            "fri_in_sole" => SolePoint::Fri,
            _ => {
                // A point foot's CoP is its contact point: the ZMP of point
                // feet lies in their hull whenever the normal forces are
                // not negative, so the constraint adds no rows for them.
                if let Some(fs) = p.feet
                    && let Some((foot, ph)) = p
                        .stance_feet()
                        .into_iter()
                        .find(|(f, _)| matches!(fs[f.0].shape, FootShape::Point { .. }))
                {
                    let d = Diagnostic::warning(
                        Code::ZmpOnPointFeet,
                        format!(
                            "`zmp_in_hull` adds nothing for the point foot `{}` (in contact in phase `{}`)",
                            fs[foot.0].name, p.ctx.phases[ph.0]
                        ),
                        p.line_span(),
                        "no rows for point feet",
                    )
                    .with_hint("the ZMP of point contacts is in their hull whenever F_z >= 0; use `normal_force >= 0 N`");
                    p.c.push(d);
                }
                return Some(Sole {
                    point: SolePoint::Zmp,
                    margin,
                });
            }
        };
        if let Some(fs) = p.feet {
            for (foot, ph) in p.stance_feet() {
                if matches!(fs[foot.0].shape, FootShape::Point { .. }) {
                    let d = Diagnostic::error(
                        Code::SoleConstraintOnPointFoot,
                        format!(
                            "`{keyword}` needs a sole, but foot `{}` is a point contact",
                            fs[foot.0].name
                        ),
                        p.line_span(),
                        format!(
                            "`{}` is in contact in phase `{}`",
                            fs[foot.0].name, p.ctx.phases[ph.0]
                        ),
                    )
                    .with_hint("give the foot `sole LENGTH x WIDTH` or drop the constraint");
                    p.c.push(d);
                    return None;
                }
            }
        }
        Some(Sole { point, margin })
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        if self.point == SolePoint::Zmp && at.has_cop {
            return Vec::new();
        }
        at.loaded_feet()
            .into_iter()
            .filter(|s| matches!(*s, Site::Foot { foot, .. } if at.robot.feet[foot].sole.is_some()))
            .collect()
    }

    fn lower(&self, l: &mut Lower<'_, '_>, site: Site) {
        let Site::Foot { slot, foot } = site else {
            return;
        };
        let what = match self.point {
            SolePoint::Cop => "CoP in sole |T| <= F_z l/2",
            SolePoint::Fri => "FRI (eq. 3) in sole",
            SolePoint::Zmp => "ZMP in hull (per-sole CoP)",
        };
        let k = PathKernel::Sole(CopKernel {
            contacts: l.contacts.to_vec(),
            slot,
            keep: 1.0 - self.margin,
        });
        l.push_ge(what, l.label("sole", foot), k, 0.0);
    }

    fn measure(&self, m: &mut Measure<'_>, site: Site) {
        let (Site::Foot { slot, foot }, Some(ws)) = (site, m.wrenches) else {
            return;
        };
        let w = ws[slot];
        // Unloaded: the CoP is not defined.
        if w[2] <= 1e-6 * m.mg {
            return;
        }
        let (_, rot) = m.robot.foot_pose(m.data, foot);
        if let Some(dist) = outside(m.robot, foot, &w, &rot, 1.0 - self.margin) {
            m.offer(
                "CoP distance outside the sole",
                "m",
                dist,
                m.foot_name(foot),
            );
        }
    }
}

/// How far (m) the CoP of wrench `w` lies outside the sole of foot `f`
/// with orientation `rot`, shrunk about its centre to `keep` of its size;
/// `None` for a point foot.
pub fn outside(
    r: &RobotModel,
    f: usize,
    w: &[f64; 6],
    rot: &nalgebra::Matrix3<f64>,
    keep: f64,
) -> Option<f64> {
    let (lx, ly, pr) = r.feet[f].sole?;
    let (lx, ly) = (keep * lx, keep * ly);
    let t = rot.transpose() * Vector3::new(w[3], w[4], w[5]);
    let fz = w[2];
    // CoP − p_r in the sole frame; the sole spans [−l/2, l/2] − p_r.
    let cx = -t[1] / fz;
    let cy = t[0] / fz;
    let dx = (cx - (0.5 * lx - pr[0])).max(-(0.5 * lx + pr[0]) - cx);
    let mut d = dx;
    if !r.planar {
        d = d.max((cy - (0.5 * ly - pr[1])).max(-(0.5 * ly + pr[1]) - cy));
    }
    Some(d.max(0.0))
}

impl PathKernelRule for CopKernel {
    fn rows(&self, r: &RobotModel) -> usize {
        if r.planar { 2 } else { 4 }
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..s.nq)
    }

    fn dyn_contacts(&self) -> Option<&[usize]> {
        Some(&self.contacts)
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput {
            r,
            s,
            data,
            x,
            forces,
        } = k;
        let w = scaled_wrench(r, &self.contacts, self.slot, forces);
        let (q, _, _) = node(s, x, 0);
        cop_rows(r, data, &q, self.contacts[self.slot], &w, self.keep, out);
    }
}

/// Rows `(l_x/2 ∓ p_r,x) F_z ± T_y`, then `(l_y/2 ∓ p_r,y) F_z ∓ T_x` (≥ 0;
/// planar: the first two) of the wrench `w` of foot `f` at `q`: its centre
/// of pressure in the sole shrunk about its centre to `keep` of its length
/// and width. The torque is about `p_r` in world axes, turned into the
/// sole frame here.
pub(crate) fn cop_rows<T: Real>(
    r: &RobotModel,
    data: &mut humanoid_dynamics::Data<T>,
    q: &nalgebra::DVector<T>,
    f: usize,
    w: &[T; 6],
    keep: f64,
    out: &mut [T],
) {
    r.foot_kinematics(data, q, f, None);
    let (_, rot) = r.foot_pose(data, f);
    let t_sole = rot.transpose() * Vector3::new(w[3], w[4], w[5]);
    let (lx, ly, pr) = r.feet[f].sole.unwrap_or((0.0, 0.0, [0.0, 0.0]));
    let (lx, ly) = (keep * lx, keep * ly);
    // Sole spans [-l/2, l/2] about the sole origin; the torque is about
    // p_r, so CoP − p_r = (−T_y, T_x)/F_z ∈ sole − p_r.
    let fz = w[2];
    out[0] = c::<T>(0.5 * lx - pr[0]) * fz + t_sole[1];
    out[1] = c::<T>(0.5 * lx + pr[0]) * fz - t_sole[1];
    if !r.planar {
        out[2] = c::<T>(0.5 * ly - pr[1]) * fz - t_sole[0];
        out[3] = c::<T>(0.5 * ly + pr[1]) * fz + t_sole[0];
    }
}
