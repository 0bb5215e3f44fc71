//! `self_collision [off | clearance LENGTH]`: the legs keep apart. Two
//! families of rows at every node of every phase, each `≥ clearance`
//! (default [`DEFAULT_CLEARANCE`]):
//!
//! - **Leg links.** Each link of a leg carries capsules, and every pair
//!   of capsules of two different legs keeps its surfaces the clearance
//!   apart: `d(s_a, s_b) − r_a − r_b ≥ c` with `d` the distance of the two
//!   segments ([`segment_distance`]). A leg is the chain of URDF links from
//!   the branch point of the feet's paths to the root (exclusive) down to
//!   the foot's link ([`leg_capsules`]):
//!   - each `<collision>` primitive of a link carries the capsule fitted
//!     to it ([`fit_capsule`]): a capsule or sphere itself; a cylinder the
//!     capsule on its axis with its radius; a box the capsule on its
//!     longest axis with the half diagonal of its cross-section as radius.
//!     Each encloses its shape, so the rows are conservative;
//!   - a link with no `<collision>` geometry, or with a mesh (or a shape
//!     this reader does not fit), carries the link-frame capsule, if it is
//!     not the leg's last link: the segment from its origin to the next
//!     link's origin (the joint, fixed in the link), with the radius of a
//!     thin-walled tube of the link's mass and inertia about that axis,
//!     `r = √(aᵀ I_c a / m)`. Segments shorter than 1 mm (a joint housing
//!     between two coincident joints) carry none.
//!
//!   The report notes which links have fitted capsules and which fall back
//!   to the link-frame capsule, naming the ones with meshes
//!   ([`capsule_note`]).
//! - **Soles.** The two feet of each mirror pair keep their outlines in
//!   plan view disjoint, separated along the lateral axis of the base's
//!   heading `y_ψ` (the `leg_distance` form): with `c` the sole centres and
//!   the half extents `h = l_x/2 |(R e_x)·y_ψ| + l_y/2 |(R e_y)·y_ψ|` of the
//!   projected rectangles, `(c_L − c_R)·y_ψ − h_L − h_R ≥ c`. A point foot
//!   is a disc of its leg's last capsule radius. Which foot of a pair is
//!   the left one comes from the robot's neutral pose.
//!
//! The checker adds it, over all phases, to every spec of a robot with a
//! lateral dimension (a floating or fixed base) and two or more feet,
//! unless a constraint names it; `self_collision off` turns it off
//! (W0009). A planar model keeps its legs in their planes: there it adds
//! nothing and writes no rows.

use humanoid_dynamics::urdf::{UrdfCollision, UrdfGeometry};
use humanoid_dynamics::{Data, LinkId};
use nalgebra::{Matrix3, Vector3};

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
};
use crate::check::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, FootId};
use crate::lower::kernel::{NodeShape, node};
use crate::lower::robot::{Real, RobotModel, c};
use crate::source::SrcSpan;
use humanoid_grammar::{BinOp, Expr, Term};

/// The clearance without `clearance LENGTH` (m).
pub const DEFAULT_CLEARANCE: f64 = 0.02;

/// Regularisation of the segment distance (m²): `ε ((s − ½)² + (t − ½)²)`
/// added to the squared distance makes its minimiser unique, so the
/// distance is continuously differentiable also for parallel segments. It
/// overstates the distance by at most `ε / (4 d)`, 6 µm at 4 cm.
const SEGMENT_EPS: f64 = 1e-6;

/// Smoothing of `|u|` in the projected sole extents, `√(u² + δ²)`: at
/// least `|u|` (the rows stay conservative) and at most `δ` more, times a
/// half sole length (below 0.1 mm for a 20 cm sole).
const ABS_DELTA: f64 = 1e-3;

/// Segments shorter than this carry no capsule (m).
const MIN_SEGMENT: f64 = 1e-3;

/// Self-collision avoidance.
#[derive(Debug, Clone, PartialEq)]
pub struct SelfCollision {
    /// `false` for `self_collision off`: no rows.
    pub on: bool,
    /// Least distance between the surfaces of two legs' capsules, and
    /// between two soles in plan view (m).
    pub clearance: f64,
    /// The foot pairs whose soles stay apart (from the mirror map).
    pub pairs: Vec<(FootId, FootId)>,
}

/// A capsule on a link: the segment `a`–`b` in the link frame, swept by a
/// sphere of radius `r`.
#[derive(Debug, Clone, PartialEq)]
pub struct Capsule {
    /// The link.
    pub link: LinkId,
    /// Segment start in the link frame (m).
    pub a: [f64; 3],
    /// Segment end in the link frame (m).
    pub b: [f64; 3],
    /// Radius (m).
    pub r: f64,
}

/// The rows of [`SelfCollision`] at one node.
#[derive(Debug, Clone, PartialEq)]
pub enum CollisionKernel {
    /// `d − r_a − r_b` per capsule pair of two different legs.
    Legs {
        /// The pairs.
        pairs: Vec<(Capsule, Capsule)>,
        /// The links the pairs' capsules ride on, each once (the poses an
        /// evaluation needs).
        links: Vec<LinkId>,
    },
    /// The plan-view gap of two soles along the heading's lateral axis.
    Soles {
        /// The foot on the left.
        left: usize,
        /// The foot on the right.
        right: usize,
        /// Disc radii of the two feet when they are point feet (m).
        discs: [f64; 2],
    },
}

impl Kind for SelfCollision {
    type Kernel = CollisionKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("self_collision", "self_collision [off | clearance LENGTH]")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let on = |clearance| SelfCollision {
            on: true,
            clearance,
            pairs: Vec::new(),
        };
        match p.args() {
            [] => Some(on(DEFAULT_CLEARANCE)),
            [Term::Expr(Expr::Ident(i))] if i.name == "off" => {
                let d = Diagnostic::warning(
                    Code::SelfCollisionOff,
                    "`self_collision off`: the legs may pass through each other",
                    p.line_span(),
                    "self-collision left free",
                )
                .with_hint("keep it on, with a smaller `clearance` if the default is too much");
                p.c.push(d);
                Some(SelfCollision {
                    on: false,
                    ..on(0.0)
                })
            }
            [Term::Expr(Expr::Ident(i)), _] if i.name == "clearance" => {
                let v = p.quantity(1, Dim::LENGTH, "the clearance")?;
                if v < 0.0 {
                    p.error_at(
                        1,
                        Code::NotPositive,
                        "the self-collision clearance must not be negative",
                        "negative",
                    );
                    return None;
                }
                Some(on(v))
            }
            // `clearance -1 cm` reads as the difference `clearance − 1 cm`.
            [
                Term::Expr(Expr::Binary {
                    op: BinOp::Sub,
                    lhs,
                    span,
                    ..
                }),
            ] if matches!(&**lhs, Expr::Ident(i) if i.name == "clearance") => {
                let d = Diagnostic::error(
                    Code::NotPositive,
                    "the self-collision clearance must not be negative",
                    p.c.sp(p.f, *span),
                    "negative",
                );
                p.c.push(d);
                None
            }
            _ => {
                p.malformed_as(
                    "`self_collision`, `self_collision off` or `self_collision clearance LENGTH`",
                    "malformed constraint",
                );
                None
            }
        }
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        Site::node_if(self.on && !at.robot.planar)
    }

    fn lower(&self, l: &mut Lower<'_, '_>, _: Site) {
        let pairs = capsule_pairs(l.robot);
        if !pairs.is_empty() {
            let mut links: Vec<LinkId> = pairs.iter().flat_map(|(a, b)| [a.link, b.link]).collect();
            links.sort();
            links.dedup();
            let label = format!("{}.legs[{}][{}]", l.name, l.phase.1, l.k);
            l.push_ge(
                "leg links apart d - r_a - r_b >= clearance",
                label,
                PathKernel::SelfCollision(CollisionKernel::Legs { pairs, links }),
                self.clearance,
            );
        }
        for &(a, b) in &self.pairs {
            let (left, right) = oriented(l.robot, a.0, b.0);
            let k = CollisionKernel::Soles {
                left,
                right,
                discs: [disc(l.robot, left), disc(l.robot, right)],
            };
            let label = l.label("soles", left);
            l.push_ge(
                "soles apart in plan view (lateral gap >= clearance)",
                label,
                PathKernel::SelfCollision(k),
                self.clearance,
            );
        }
    }

    fn measure(&self, m: &mut Measure<'_>, _: Site) {
        let pairs = capsule_pairs(m.robot);
        if let Some((d, a, b)) = pairs
            .iter()
            .map(|(a, b)| (surface_distance(m.data, a, b, 0.0), a.link, b.link))
            .min_by(|x, y| x.0.total_cmp(&y.0))
        {
            let names = &m.robot.model.links;
            let at = format!("`{}` – `{}`", names[a.0].name, names[b.0].name);
            m.offer(
                "leg links apart: clearance − (d − r_a − r_b)",
                "m",
                self.clearance - d,
                || at.clone(),
            );
            m.record_min(MIN_LEG_DISTANCE, self.clearance, d, at);
            if let Some(note) = capsule_note(m.robot) {
                m.note(MIN_LEG_DISTANCE, note);
            }
        }
        for &(a, b) in &self.pairs {
            let (left, right) = oriented(m.robot, a.0, b.0);
            let rpy = m.robot.base_rpy(m.q);
            let discs = [disc(m.robot, left), disc(m.robot, right)];
            let gap = sole_gap(m.robot, m.data, &rpy, left, right, discs, 0.0);
            let at = format!(
                "`{}` – `{}`",
                m.robot.feet[left].name, m.robot.feet[right].name
            );
            m.offer(
                "soles apart: clearance − lateral gap",
                "m",
                self.clearance - gap,
                || at.clone(),
            );
            m.record_min(MIN_SOLE_GAP, self.clearance, gap, at);
        }
    }
}

/// The measure name of the least surface distance of two legs' capsules.
pub const MIN_LEG_DISTANCE: &str = "leg-to-leg distance";

/// The measure name of the least plan-view gap of two soles.
pub const MIN_SOLE_GAP: &str = "sole gap";

impl PathKernelRule for CollisionKernel {
    fn rows(&self, _: &RobotModel) -> usize {
        match self {
            CollisionKernel::Legs { pairs, .. } => pairs.len(),
            CollisionKernel::Soles { .. } => 1,
        }
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, 0..s.nq)
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { r, s, data, x, .. } = k;
        let (q, _, _) = node(s, x, 0);
        match self {
            CollisionKernel::Legs { pairs, links } => {
                humanoid_dynamics::kinematics::link_poses_of(&r.model, data, &q, links);
                for (o, (a, b)) in out.iter_mut().zip(pairs) {
                    *o = surface_distance(data, a, b, SEGMENT_EPS);
                }
            }
            &CollisionKernel::Soles { left, right, discs } => {
                let links = [r.feet[left].contact.link, r.feet[right].contact.link];
                humanoid_dynamics::kinematics::link_poses_of(&r.model, data, &q, &links);
                out[0] = sole_gap(r, data, &r.base_rpy(&q), left, right, discs, ABS_DELTA);
            }
        }
    }
}

/// The legs: per foot, its links from below the branch point of the feet's
/// paths to the root down to the foot's link (see the module docs).
pub fn legs(r: &RobotModel) -> Vec<Vec<LinkId>> {
    let m = &r.model;
    let path = |l: LinkId| {
        let mut out = vec![l];
        let mut cur = l;
        while let Some(j) = m.links[cur.0].parent_joint {
            cur = m.joints[j.0].parent;
            out.push(cur);
        }
        out.reverse();
        out
    };
    let paths: Vec<Vec<LinkId>> = r.feet.iter().map(|f| path(f.contact.link)).collect();
    paths
        .iter()
        .enumerate()
        .map(|(i, p)| {
            p.iter()
                .copied()
                .filter(|l| {
                    paths
                        .iter()
                        .enumerate()
                        .all(|(j, o)| j == i || !o.contains(l))
                })
                .collect()
        })
        .collect()
}

/// The capsules of each leg ([`legs`]): per link, those fitted to its
/// `<collision>` primitives, and the link-frame capsule (from the link
/// frames at the neutral pose, to the next link's origin) where it has no
/// collision geometry or a shape that is not fitted (see the module docs).
pub fn leg_capsules(r: &RobotModel) -> Vec<Vec<Capsule>> {
    let m = &r.model;
    let mut data = Data::<f64>::new(m);
    r.kinematics(&mut data, &m.neutral());
    legs(r)
        .iter()
        .map(|leg| {
            let mut out = Vec::new();
            for (i, &l) in leg.iter().enumerate() {
                let link = &m.links[l.0];
                let fitted: Vec<Capsule> = link
                    .collisions
                    .iter()
                    .filter_map(|c| fit_capsule(l, c))
                    .collect();
                let all_fitted = !fitted.is_empty() && fitted.len() == link.collisions.len();
                out.extend(fitted);
                if all_fitted {
                    continue;
                }
                let Some(&next) = leg.get(i + 1) else {
                    continue;
                };
                let (x, y) = (&data.link_pose[l.0], &data.link_pose[next.0]);
                let b = x.rot.transpose() * (y.trans - x.trans);
                let len = b.norm();
                if len >= MIN_SEGMENT {
                    out.push(Capsule {
                        link: l,
                        a: [0.0; 3],
                        b: b.into(),
                        r: tube_radius(&link.inertia, &(b / len)),
                    });
                }
            }
            out
        })
        .collect()
}

/// The capsule that encloses a `<collision>` primitive of link `link`, in
/// the link frame; `None` for a mesh or a shape that is not read.
///
/// - sphere: the point at its centre, its radius;
/// - capsule: itself (segment `±length/2` along its z);
/// - cylinder: the segment `±length/2` along its z, its radius (the caps
///   reach `radius` beyond its ends);
/// - box: the segment over the full longest side, through the centre,
///   with the half diagonal of the other two sides as radius (every
///   corner lies on the capsule's surface).
pub fn fit_capsule(link: LinkId, c: &UrdfCollision) -> Option<Capsule> {
    let (half, axis, r) = match c.geometry {
        UrdfGeometry::Sphere { radius } => (0.0, Vector3::z(), radius),
        UrdfGeometry::Capsule { radius, length } | UrdfGeometry::Cylinder { radius, length } => {
            (0.5 * length, Vector3::z(), radius)
        }
        UrdfGeometry::Box { size } => {
            let long = (0..3)
                .max_by(|&i, &j| size[i].total_cmp(&size[j]))
                .unwrap_or(2);
            let mut axis = Vector3::zeros();
            axis[long] = 1.0;
            let rest: f64 = (0..3)
                .filter(|&i| i != long)
                .map(|i| 0.25 * size[i] * size[i])
                .sum();
            (0.5 * size[long], axis, rest.sqrt())
        }
        UrdfGeometry::Mesh { .. } | UrdfGeometry::Other(_) => return None,
    };
    let rot = humanoid_dynamics::spatial::rpy_to_matrix(c.origin_rpy);
    let centre = Vector3::from(c.origin_xyz);
    let d = rot * axis * half;
    Some(Capsule {
        link,
        a: (centre - d).into(),
        b: (centre + d).into(),
        r,
    })
}

/// Where the legs' capsules come from, for the report: the links with
/// capsules fitted to their `<collision>` primitives, and those that carry
/// the link-frame capsule although the URDF gives them collision meshes;
/// `None` when every leg link is of a third kind (no collision geometry).
pub fn capsule_note(r: &RobotModel) -> Option<String> {
    let m = &r.model;
    let (mut fitted, mut meshes) = (Vec::new(), Vec::new());
    for l in legs(r).iter().flatten() {
        let link = &m.links[l.0];
        if link.collisions.iter().any(|c| fit_capsule(*l, c).is_some()) {
            fitted.push(format!("`{}`", link.name));
        }
        if link.collisions.iter().any(|c| fit_capsule(*l, c).is_none()) {
            meshes.push(format!("`{}`", link.name));
        }
    }
    let mut parts = Vec::new();
    if !fitted.is_empty() {
        parts.push(format!(
            "capsules fitted to the URDF's collision primitives on {}",
            fitted.join(", ")
        ));
    }
    if !meshes.is_empty() {
        parts.push(format!(
            "collision meshes (not fitted) on {}: these links carry the capsule from their inertia",
            meshes.join(", ")
        ));
    }
    (!parts.is_empty()).then(|| parts.join("; "))
}

/// Radius of the thin-walled tube with the link's mass and its inertia
/// about the axis `a` (unit, link frame) through its centre of mass:
/// `√(aᵀ I_c a / m)`; 0 for a massless link.
fn tube_radius(i: &humanoid_dynamics::spatial::Inertia<f64>, a: &Vector3<f64>) -> f64 {
    if i.mass <= 1e-9 {
        return 0.0;
    }
    let c = i.h / i.mass;
    let sc = Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0);
    let i_c = i.i_o + sc * sc * i.mass;
    (a.dot(&(i_c * a)).max(0.0) / i.mass).sqrt()
}

/// Every pair of capsules of two different legs.
pub fn capsule_pairs(r: &RobotModel) -> Vec<(Capsule, Capsule)> {
    let caps = leg_capsules(r);
    let mut out = Vec::new();
    for (i, a) in caps.iter().enumerate() {
        for b in &caps[i + 1..] {
            for x in a {
                for y in b {
                    out.push((x.clone(), y.clone()));
                }
            }
        }
    }
    out
}

/// A point foot's disc radius: its leg's last capsule's; 0 for a sole or a
/// leg without capsules.
fn disc(r: &RobotModel, f: usize) -> f64 {
    if r.feet[f].sole.is_some() {
        return 0.0;
    }
    leg_capsules(r)
        .get(f)
        .and_then(|l| l.last())
        .map_or(0.0, |c| c.r)
}

/// `(left, right)` of feet `a` and `b`: the one further along the base's
/// `+y` at the neutral pose is the left one.
pub fn oriented(r: &RobotModel, a: usize, b: usize) -> (usize, usize) {
    let mut data = Data::<f64>::new(&r.model);
    r.kinematics(&mut data, &r.model.neutral());
    if r.foot_pose(&data, a).0.y >= r.foot_pose(&data, b).0.y {
        (a, b)
    } else {
        (b, a)
    }
}

/// Surface distance `d − r_a − r_b` of two capsules after the link poses
/// are in `data`, with the segment regularisation `eps` (0: exact).
fn surface_distance<T: Real>(data: &Data<T>, a: &Capsule, b: &Capsule, eps: f64) -> T {
    let world = |k: &Capsule| {
        let x = &data.link_pose[k.link.0];
        let p = |v: &[f64; 3]| x.rot * Vector3::from(*v).map(c::<T>) + x.trans;
        (p(&k.a), p(&k.b))
    };
    let (p0, p1) = world(a);
    let (q0, q1) = world(b);
    segment_distance(&p0, &p1, &q0, &q1, eps) - c(a.r) - c(b.r)
}

/// Distance of the segments `p0`–`p1` and `q0`–`q1`: the square root of the
/// least `‖P(s) − Q(t)‖² + ε ((s − ½)² + (t − ½)²)` over `s, t ∈ [0, 1]`.
/// With `ε > 0` the minimiser is unique (a strictly convex quadratic over
/// the square), so the value is continuously differentiable everywhere the
/// distance is positive, parallel segments included. The minimiser is the
/// closest-point rule for segments (Ericson, *Real-Time Collision
/// Detection*, 5.1.9) on the regularised quadratic: the joint minimiser's
/// `s` clamped, `t` optimal for it, and when `t` leaves `[0, 1]`, `t`
/// clamped and `s` optimal for it (also when `q` is a point).
pub fn segment_distance<T: Real>(
    p0: &Vector3<T>,
    p1: &Vector3<T>,
    q0: &Vector3<T>,
    q1: &Vector3<T>,
    eps: f64,
) -> T {
    let (d1, d2, w) = (p1 - p0, q1 - q0, p0 - q0);
    let e: T = c(eps);
    let half: T = c(0.5);
    let (a, b, cc) = (d1.dot(&d1) + e, d1.dot(&d2), d2.dot(&d2) + e);
    let (f1, f2) = (d1.dot(&w), d2.dot(&w));
    // ∂/∂s: a s − b t + f1 − ε/2 = 0; ∂/∂t: c t − b s − f2 − ε/2 = 0.
    let (rs, rt) = (e * half - f1, e * half + f2);
    let unit = |x: T| x.max(T::zero()).min(T::one());
    let det = a * cc - b * b;
    let tiny: T = c(1e-18);
    let mut s = if det > tiny {
        unit((rs * cc + b * rt) / det)
    } else {
        T::zero()
    };
    let t_of = |s: T| {
        if cc > tiny {
            (rt + b * s) / cc
        } else {
            T::zero()
        }
    };
    let s_of = |t: T| {
        if a > tiny {
            unit((rs + b * t) / a)
        } else {
            T::zero()
        }
    };
    let mut t = t_of(s);
    // A point `q` (a sphere's capsule, without regularisation) has no
    // `t` to choose: `s` is then the point's projection.
    if cc <= tiny || t < T::zero() {
        t = T::zero();
        s = s_of(t);
    } else if t > T::one() {
        t = T::one();
        s = s_of(t);
    }
    let gap = w + d1 * s - d2 * t;
    let reg = e * ((s - half) * (s - half) + (t - half) * (t - half));
    (gap.dot(&gap) + reg).sqrt()
}

/// Plan-view gap of the soles (or discs) of `left` and `right` along the
/// lateral axis of the heading of `rpy`, after their links' poses are in
/// `data`; `delta` smooths the absolute values of the projected extents
/// (0: exact).
fn sole_gap<T: Real>(
    r: &RobotModel,
    data: &Data<T>,
    rpy: &[T; 3],
    left: usize,
    right: usize,
    discs: [f64; 2],
    delta: f64,
) -> T {
    let (sn, cs) = (rpy[2].sin(), rpy[2].cos());
    let y = Vector3::new(-sn, cs, T::zero());
    let dd: T = c(delta * delta);
    let abs = |u: T| (u * u + dd).sqrt();
    let side = |f: usize, disc: f64| {
        let (p, rot) = r.foot_pose(data, f);
        match r.feet[f].sole {
            Some((lx, ly, reference)) => {
                let back = Vector3::new(-reference[0], -reference[1], 0.0).map(c::<T>);
                let centre = p + rot * back;
                let ex = rot.column(0).dot(&y);
                let ey = rot.column(1).dot(&y);
                let h = abs(ex) * c(0.5 * lx) + abs(ey) * c(0.5 * ly);
                (centre.dot(&y), h)
            }
            None => (p.dot(&y), c(disc)),
        }
    };
    let (yl, hl) = side(left, discs[0]);
    let (yr, hr) = side(right, discs[1]);
    yl - yr - hl - hr
}

/// Adds `self_collision` over all phases to a spec of a robot with a
/// lateral dimension and two or more feet (unless a constraint of the spec
/// is of this kind, [`super::add_default`]; its span is the first
/// phase's), and gives every `self_collision` and `step_width` its foot
/// pairs: the mirror map's, or without one the two feet of a biped.
/// Reports a `step_width` without a pair.
pub(crate) fn by_default(
    c: &mut crate::check::Checker,
    g: &ir::Gait,
    robot: Option<&ir::Robot>,
    feet: usize,
    mirror: Option<&ir::Mirror>,
    constraints: &mut Vec<ir::Constraint>,
    spans: &mut ir::Spans,
) {
    let pairs = foot_pairs(feet, mirror);
    let planar = robot.is_none_or(|r| r.base == ir::BaseKind::Planar);
    if !planar
        && feet >= 2
        && let Some(&span) = spans.phases.first()
    {
        let kind = super::ConstraintKind::SelfCollision(SelfCollision {
            on: true,
            clearance: DEFAULT_CLEARANCE,
            pairs: Vec::new(),
        });
        super::add_default(g, constraints, spans, "self_collision", kind, span);
    }
    for (i, con) in constraints.iter_mut().enumerate() {
        match &mut con.kind {
            super::ConstraintKind::SelfCollision(s) => s.pairs = pairs.clone(),
            super::ConstraintKind::StepWidth(s) => {
                if pairs.is_empty() {
                    let span: Option<SrcSpan> = spans.constraints.get(i).copied();
                    if let Some(span) = span {
                        c.push(Diagnostic::error(
                            Code::StepWidthWithoutFeetPair,
                            "`step_width` needs a pair of feet: a `pair` of feet in the `mirror` block, or a robot with two feet",
                            span,
                            "no pair of feet",
                        ));
                    }
                }
                s.pairs = pairs.clone();
            }
            _ => {}
        }
    }
}

/// The foot pairs of the mirror map (each once), or `(0, 1)` for two feet
/// without one.
fn foot_pairs(feet: usize, mirror: Option<&ir::Mirror>) -> Vec<(FootId, FootId)> {
    let mut pairs: Vec<(FootId, FootId)> = mirror
        .map(|m| m.feet.iter().filter(|(a, b)| a.0 < b.0).copied().collect())
        .unwrap_or_default();
    if pairs.is_empty() && mirror.is_none_or(|m| m.feet.is_empty()) && feet == 2 {
        pairs.push((FootId(0), FootId(1)));
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::segment_distance;
    use nalgebra::Vector3;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// Brute force over a fine grid of (s, t).
    fn brute(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let s = i as f64 / n as f64;
            let p = p0 + (p1 - p0) * s;
            // The best t for this s, exactly: the point-segment projection.
            let d = q1 - q0;
            let t = ((p - q0).dot(&d) / d.dot(&d)).clamp(0.0, 1.0);
            best = best.min((p - (q0 + d * t)).norm());
        }
        best
    }

    /// The exact form (ε = 0) matches a brute-force search on crossing,
    /// skew, parallel, end-to-end and collinear segments, and the
    /// regularised form overstates it by at most ε/(4d).
    #[test]
    fn segment_distance_matches_brute_force() {
        let cases = [
            (
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(0.5, -1.0, 0.3),
                v(0.5, 1.0, 0.3),
            ),
            (
                v(0.0, 0.0, 0.0),
                v(0.0, 0.0, -0.15),
                v(0.0, 0.1, 0.0),
                v(0.0, 0.1, -0.15),
            ),
            (
                v(0.0, 0.0, 0.0),
                v(0.0, 0.0, -0.15),
                v(0.02, 0.1, -0.2),
                v(0.05, 0.12, -0.35),
            ),
            (
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(2.0, 0.5, 0.0),
                v(3.0, 0.5, 0.0),
            ),
            (
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(1.5, 0.0, 0.0),
                v(3.0, 0.0, 0.0),
            ),
            (
                v(0.1, 0.2, 0.3),
                v(0.4, -0.1, 0.0),
                v(-0.2, 0.3, 0.1),
                v(0.3, 0.3, -0.4),
            ),
        ];
        for (p0, p1, q0, q1) in &cases {
            let exact = segment_distance(p0, p1, q0, q1, 0.0);
            let b = brute(p0, p1, q0, q1);
            assert!((exact - b).abs() < 1e-9, "{exact} against {b}");
            let eps = super::SEGMENT_EPS;
            let smooth = segment_distance(p0, p1, q0, q1, eps);
            assert!(smooth >= exact - 1e-12 && smooth <= exact + eps / (4.0 * exact) + 1e-12);
        }
        // A point as either segment (a sphere's capsule): its distance to
        // the other, 0.5 off the middle of the unit segment on x.
        let (p0, p1, q) = (v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.5, 0.3, 0.4));
        assert!((segment_distance(&p0, &p1, &q, &q, 0.0) - 0.5).abs() < 1e-12);
        assert!((segment_distance(&q, &q, &p0, &p1, 0.0) - 0.5).abs() < 1e-12);
        // Parallel thighs 10 cm apart: 10 cm.
        let d = segment_distance(&cases[1].0, &cases[1].1, &cases[1].2, &cases[1].3, 0.0);
        assert!((d - 0.1).abs() < 1e-12);
    }

    /// Distance of `p` to the capsule's segment.
    fn to_segment(c: &super::Capsule, p: &Vector3<f64>) -> f64 {
        let (a, b) = (Vector3::from(c.a), Vector3::from(c.b));
        segment_distance(&a, &b, p, p, 0.0)
    }

    /// The fitted capsules enclose their shapes, tightly: a box's eight
    /// corners and a cylinder's rims lie inside (some on the surface), a
    /// sphere is its own capsule, a capsule is kept; a mesh is not fitted.
    #[test]
    fn fitted_capsules_enclose_their_shapes() {
        use humanoid_dynamics::LinkId;
        use humanoid_dynamics::spatial::rpy_to_matrix;
        use humanoid_dynamics::urdf::{UrdfCollision, UrdfGeometry};
        let (xyz, rpy) = ([0.01, -0.02, -0.1], [0.3, -0.4, 1.1]);
        let shape = |geometry| UrdfCollision {
            origin_xyz: xyz,
            origin_rpy: rpy,
            geometry,
        };
        let place = |p: Vector3<f64>| rpy_to_matrix(rpy) * p + Vector3::from(xyz);
        let fit = |g| super::fit_capsule(LinkId(3), &shape(g)).expect("fitted");

        let c = fit(UrdfGeometry::Box {
            size: [0.06, 0.2, 0.04],
        });
        assert_eq!(c.link, LinkId(3));
        // Along the 20 cm side, radius the half diagonal of 6 x 4 cm.
        assert!((Vector3::from(c.b) - Vector3::from(c.a)).norm() - 0.2 < 1e-12);
        assert!((c.r - (0.03_f64.hypot(0.02))).abs() < 1e-15);
        let mut far: f64 = 0.0;
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let p = place(Vector3::new(0.03 * sx, 0.1 * sy, 0.02 * sz));
                    far = far.max(to_segment(&c, &p));
                }
            }
        }
        assert!((far - c.r).abs() < 1e-12, "{far} against {}", c.r);

        let c = fit(UrdfGeometry::Cylinder {
            radius: 0.03,
            length: 0.2,
        });
        let mut far: f64 = 0.0;
        for k in 0..16 {
            let th = k as f64 * std::f64::consts::PI / 8.0;
            for z in [-0.1, 0.1] {
                let p = place(Vector3::new(0.03 * th.cos(), 0.03 * th.sin(), z));
                far = far.max(to_segment(&c, &p));
            }
        }
        assert!((far - 0.03).abs() < 1e-12 && c.r == 0.03, "{far}");

        let c = fit(UrdfGeometry::Capsule {
            radius: 0.02,
            length: 0.1,
        });
        let ends = (
            place(Vector3::new(0.0, 0.0, -0.05)),
            place(Vector3::new(0.0, 0.0, 0.05)),
        );
        assert!((Vector3::from(c.a) - ends.0).norm() < 1e-15);
        assert!((Vector3::from(c.b) - ends.1).norm() < 1e-15);
        assert_eq!(c.r, 0.02);

        let c = fit(UrdfGeometry::Sphere { radius: 0.04 });
        assert_eq!((c.a, c.b, c.r), (xyz, xyz, 0.04));

        let mesh = shape(UrdfGeometry::Mesh {
            filename: "m.stl".into(),
        });
        assert!(super::fit_capsule(LinkId(3), &mesh).is_none());
    }

    /// Parallel shanks 10 cm apart, the second turned by θ about its
    /// midpoint toward the first: the exact distance has a kink at θ = 0
    /// (it falls by 7.5 cm per radian either way), the regularised one a
    /// derivative, 0 by symmetry, which the dual numbers give.
    #[test]
    fn regularised_distance_is_differentiable_at_parallel_segments() {
        use num_dual::{Dual64, DualNum};
        let f = |th: Dual64, eps: f64| {
            let k = |x: f64| Dual64::from(x);
            let p0 = Vector3::new(k(0.0), k(0.0), k(0.0));
            let p1 = Vector3::new(k(0.0), k(0.0), k(-0.15));
            let (s, co) = (th.sin() * 0.075, th.cos() * 0.075);
            let q0 = Vector3::new(k(0.0), s + 0.1, co - 0.075);
            let q1 = Vector3::new(k(0.0), -s + 0.1, -co - 0.075);
            segment_distance(&p0, &p1, &q0, &q1, eps)
        };
        let exact = |th: f64| f(Dual64::from(th), 0.0).re;
        let h = 1e-3;
        let right = (exact(h) - exact(0.0)) / h;
        let left = (exact(0.0) - exact(-h)) / h;
        assert!(
            (right + 0.075).abs() < 1e-3 && (left - 0.075).abs() < 1e-3,
            "{left} {right}"
        );
        let eps = super::SEGMENT_EPS;
        let d = f(Dual64::from(0.0).derivative(), eps).eps;
        let hh = 1e-8;
        let fd = (f(Dual64::from(hh), eps).re - f(Dual64::from(-hh), eps).re) / (2.0 * hh);
        assert!(d.abs() < 1e-9 && fd.abs() < 1e-6, "{d} {fd}");
    }
}
