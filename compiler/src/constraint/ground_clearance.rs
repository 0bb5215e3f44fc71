//! `ground_clearance`: every foot not in contact stays at or above the
//! ground inside each phase: the four corners of its sole (planar: the
//! two ends), or a point foot's point, at `z ≥ 0`. A swing height constraint
//! holds the foot's reference point only, and a tilted sole reaches below
//! it by up to half its length times the tilt. The checker adds it, over
//! all phases, to every spec that does not name it; the rest of the robot
//! is checked on the solution (E0904).

use nalgebra::Vector3;

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
};
use crate::ir;
use crate::lower::kernel::NodeShape;
use crate::lower::robot::{Real, RobotModel, c};

/// The swing feet above the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GroundClearance;

/// Rows: the height of each sole corner (or the point) of one foot (≥ 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ClearanceKernel {
    /// The foot.
    pub foot: usize,
}

impl Kind for GroundClearance {
    type Kernel = ClearanceKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("ground_clearance", "ground_clearance")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        p.no_args().then_some(GroundClearance)
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        // At a phase's first and last instants a swing foot is where it
        // left or meets the ground, held there flat by the placement and
        // continuity rows; corner rows there would repeat those rows (no
        // constraint qualification), so they hold inside the phase.
        if at.start || at.end {
            return Vec::new();
        }
        (0..at.robot.feet.len())
            .filter(|f| !at.contacts.contains(f))
            .map(|foot| Site::Foot { slot: 0, foot })
            .collect()
    }

    fn lower(&self, l: &mut Lower<'_, '_>, site: Site) {
        let Site::Foot { foot, .. } = site else {
            return;
        };
        let k = PathKernel::GroundClearance(ClearanceKernel { foot });
        l.push_ge(
            "swing foot at or above the ground",
            l.label("ground", foot),
            k,
            0.0,
        );
    }

    fn measure(&self, m: &mut Measure<'_>, site: Site) {
        let Site::Foot { foot, .. } = site else {
            return;
        };
        let (p, rot) = m.robot.foot_pose(m.data, foot);
        let (ks, n) = corners(m.robot, foot);
        let lowest = ks[..n]
            .iter()
            .map(|k| (p + rot * k).z)
            .fold(f64::INFINITY, f64::min);
        m.offer(
            "swing foot below the ground",
            "m",
            -lowest,
            m.foot_name(foot),
        );
    }
}

/// The sole's corners in the foot frame (planar: its two ends), or the
/// point of a point foot: the first `n` of the array.
fn corners(r: &RobotModel, f: usize) -> ([Vector3<f64>; 4], usize) {
    let Some((lx, ly, _)) = r.feet[f].sole else {
        return ([Vector3::zeros(); 4], 1);
    };
    let (hx, hy) = (0.5 * lx, 0.5 * ly);
    let c = |x, y| Vector3::new(x, y, 0.0);
    if r.planar {
        ([c(-hx, 0.0), c(hx, 0.0), c(0.0, 0.0), c(0.0, 0.0)], 2)
    } else {
        ([c(-hx, -hy), c(-hx, hy), c(hx, -hy), c(hx, hy)], 4)
    }
}

impl PathKernelRule for ClearanceKernel {
    fn rows(&self, r: &RobotModel) -> usize {
        corners(r, self.foot).1
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..s.nq)
    }

    fn eval<T: Real>(&self, mut k: KernelInput<'_, T>, out: &mut [T]) {
        let (p, rot) = k.foot_pose(self.foot, None);
        let (ks, n) = corners(k.r, self.foot);
        for (o, k) in out.iter_mut().zip(&ks[..n]) {
            *o = (p + rot * k.map(c::<T>)).z;
        }
    }
}

/// Adds `ground_clearance` over all phases (unless a constraint of the
/// spec is of this kind, [`super::add_default`]); its span is the first
/// phase's.
pub(crate) fn by_default(
    g: &ir::Gait,
    constraints: &mut Vec<ir::Constraint>,
    spans: &mut ir::Spans,
) {
    let Some(&span) = spans.phases.first() else {
        return;
    };
    let kind = super::ConstraintKind::GroundClearance(GroundClearance);
    super::add_default(g, constraints, spans, "ground_clearance", kind, span);
}
