//! Lowering: the checked problem ([`crate::ir::Problem`]) to a sparse
//! direct-collocation NLP ([`GaitNlp`], an implementation of
//! [`humanoid_nlp::Nlp`]).
//!
//! The maths is in `docs/transcription.md`; in short, per phase `p` with
//! `N_p` nodes and duration `T_p` (`h = T_p / (N_p − 1)`):
//!
//! * variables at every node `k`: `q_k` (nq), `v_k` (nv), the actuated
//!   torques `τ_k` (nu); a phase duration where the spec leaves it free;
//!   the placement of every foot in contact at the start but the first
//!   (forward, and lateral in 3-D) and the lateral placement (3-D) of
//!   every foot that is put down;
//! * dynamics: contact-constrained forward dynamics `q̈ = FD_c(q, v, τ)`
//!   (paper eq. 1 with `J_c q̈ + J̇_c v = 0`, so the contact wrenches are
//!   functions of the node variables, not variables), transcribed by
//!   Hermite–Simpson collocation in compressed form:
//!   `q_m = (q_k + q_{k+1})/2 + h/8 (q̇_k − q̇_{k+1})`,
//!   `v_m = (v_k + v_{k+1})/2 + h/8 (a_k − a_{k+1})`, `τ_m = (τ_k + τ_{k+1})/2`,
//!   `q_{k+1} − q_k = h/6 (q̇_k + 4 q̇_m + q̇_{k+1})`,
//!   `v_{k+1} − v_k = h/6 (a_k + 4 a_m + a_{k+1})`;
//! * events (paper Sect. 3.1 item 4): `q` continuous, `v⁺` from the
//!   inelastic impact map at a touchdown;
//! * periodicity (item 2) through the mirror map, offset by the step;
//! * path constraints (item 3) at every node, each a block of its kind
//!   (friction cones as second-order cones, CoP/FRI as linear-in-wrench
//!   inequalities, leg reach as a cone, swing height as an inequality);
//! * costs (Sect. 4.2, eqs. 4–6 and torque squared) by the collocation's
//!   quadrature.
//!
//! Every block carries a tag: the index of its [`Group`], which records the
//! spec item (and span) it came from.

pub mod kernel;
pub mod robot;
mod warm;

use std::collections::BTreeSet;
use std::sync::OnceLock;

use humanoid_dynamics::Data;
use humanoid_nlp::{ConstraintBlock, Element, Nlp};
use nalgebra::{Const, DMatrix, U1};
use num_dual::DualSVec64;

use crate::ir::{self, ConstraintKind, CostKind, Duration, EventKind, Period};
use crate::source::SrcSpan;
use kernel::{Dur, Kernel, NodeShape, Target, defect_mid, defect_rows, node_dynamics};
use robot::DerivativeBuffers;
pub use robot::{RobotError, RobotModel};

/// Why a problem could not be lowered.
#[derive(Debug, thiserror::Error)]
pub enum LowerError {
    /// The robot model could not be built.
    #[error("robot model: {0}")]
    Robot(#[from] RobotError),
    /// A cost term needs motor data a joint does not have.
    #[error("cost `joule_loss` needs motor data (R, G, K) for joint `{0}`")]
    MissingMotor(String),
    /// The gait has no phase.
    #[error("the gait has no phase")]
    NoPhase,
}

/// Periodicity rows `(index at start, index at end, sign)` for q and v, and
/// the feet of the impact at the end (empty: none).
pub type PeriodicMap = (
    Vec<(usize, usize, f64)>,
    Vec<(usize, usize, f64)>,
    Vec<usize>,
);

/// Per element: the cost instances of its objective part, each with the
/// position in the element's `vars` of every local variable.
type ElementCosts = Vec<Vec<(usize, Vec<usize>)>>;

/// A foot placement row set: `(phase, node, foot, lateral variable, x)`
/// with `x` NaN for a free forward placement.
type Placement = (usize, usize, usize, Option<usize>, f64);

/// What kind of rows a group holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroupKind {
    /// Equalities.
    Equality,
    /// Inequalities.
    Inequality,
    /// Second-order cones.
    Cone,
    /// Variable bounds (no rows).
    Bounds,
}

impl GroupKind {
    /// Lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            GroupKind::Equality => "equality",
            GroupKind::Inequality => "inequality",
            GroupKind::Cone => "cone",
            GroupKind::Bounds => "bounds",
        }
    }
}

/// A group of blocks from one spec item (the block tag indexes these).
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Name (`dynamics`, `friction`, ...: the spec's constraint name where
    /// there is one).
    pub name: String,
    /// What the rows are (e.g. `friction cone`).
    pub what: String,
    /// Row kind.
    pub kind: GroupKind,
    /// The spec item it came from.
    pub span: Option<SrcSpan>,
    /// Other spec entries its rows depend on, with a label (the gait's
    /// `step` for the foot placement and an offset periodicity), for
    /// diagnostics.
    pub related: Vec<(SrcSpan, String)>,
}

/// A named range of variables (for reports).
#[derive(Debug, Clone, PartialEq)]
pub struct VarBlock {
    /// Name.
    pub name: String,
    /// First variable.
    pub start: usize,
    /// Count.
    pub len: usize,
}

/// Phase as laid out in the NLP.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseLayout {
    /// Spec name.
    pub name: String,
    /// Feet in contact (IR foot indices).
    pub contacts: Vec<usize>,
    /// Nodes.
    pub nodes: usize,
    /// Node times as fractions of the duration, increasing from 0 to 1
    /// ([`ir::Phase::node_fractions`]).
    pub mesh: Vec<f64>,
    /// First variable of node 0.
    pub first_var: usize,
    /// Duration: fixed value or a variable index.
    pub dur: DurLayout,
}

impl PhaseLayout {
    /// Share of the duration of interval `k` (nodes `k`, `k + 1`).
    pub fn frac(&self, k: usize) -> f64 {
        self.mesh[k + 1] - self.mesh[k]
    }

    /// Trapezoidal weight of node `k` as a share of the duration.
    pub fn node_weight(&self, k: usize) -> f64 {
        let before = if k > 0 { self.frac(k - 1) } else { 0.0 };
        let after = if k + 1 < self.nodes {
            self.frac(k)
        } else {
            0.0
        };
        0.5 * (before + after)
    }
}

/// A phase duration in the NLP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DurLayout {
    /// Fixed (s).
    Fixed(f64),
    /// Variable index.
    Var(usize),
}

#[derive(Debug, Clone)]
struct Instance {
    kernel: Kernel,
    vars: Vec<usize>,
    row: usize,
    jac: usize,
    /// Index into [`GaitNlp::dyn_nodes`] of each of the kernel's
    /// [`Kernel::dyn_nodes`].
    dyn_ids: Vec<usize>,
}

#[derive(Debug, Clone)]
struct CostInstance {
    kernel: Kernel,
    vars: Vec<usize>,
    term: usize,
    scale: f64,
}

/// A cost term as lowered.
#[derive(Debug, Clone, PartialEq)]
pub struct CostInfo {
    /// Spec name of the term.
    pub name: String,
    /// Weight.
    pub weight: f64,
    /// Normalisation factor applied to the integral (1/s, 1/(m g v)).
    pub factor: f64,
    /// Spec span.
    pub span: Option<SrcSpan>,
}

/// The lowered NLP of a gait problem.
#[derive(Debug, Clone)]
pub struct GaitNlp {
    /// The robot.
    pub robot: RobotModel,
    /// Node layout.
    pub shape: NodeShape,
    /// Phases.
    pub phases: Vec<PhaseLayout>,
    /// Variable blocks.
    pub var_blocks: Vec<VarBlock>,
    /// Block groups (tags).
    pub groups: Vec<Group>,
    /// Cost terms.
    pub cost_terms: Vec<CostInfo>,
    /// Step length (m).
    pub step: f64,
    /// Periodicity q/v row maps `(index at start, index at end, sign)`, for
    /// the periodicity error of the result.
    pub periodic_map: Option<PeriodicMap>,
    n: usize,
    x_lower: Vec<f64>,
    x_upper: Vec<f64>,
    /// Initial point.
    pub x0: Vec<f64>,
    blocks: Vec<ConstraintBlock>,
    instances: Vec<Instance>,
    costs: Vec<CostInstance>,
    m: usize,
    jac: Vec<(usize, usize)>,
    hess: Vec<(usize, usize)>,
    elements: Vec<Element>,
    /// Node dynamics evaluated once per evaluation and shared by the
    /// kernels at that node: `(first variable of the node, contacts)`.
    dyn_nodes: Vec<(usize, Vec<usize>)>,
    /// Per element: the cost instances of its objective part, each with the
    /// position in the element's `vars` of every local variable.
    element_costs: ElementCosts,
    /// Per instance that reads node dynamics: the column groups of its dual
    /// passes (a Hermite–Simpson defect's midpoint and rows, another
    /// kernel's one), found at the first Jacobian evaluation
    /// ([`GaitNlp::compressions_of`]); empty for the others.
    compressions: OnceLock<Vec<Vec<Compression>>>,
}

pub(crate) struct Builder<'a> {
    p: &'a ir::Problem,
    r: &'a RobotModel,
    groups: Vec<Group>,
    blocks: Vec<ConstraintBlock>,
    instances: Vec<Instance>,
    m: usize,
    jac: usize,
}

impl Builder<'_> {
    pub(crate) fn group(
        &mut self,
        name: &str,
        what: &str,
        kind: GroupKind,
        span: Option<SrcSpan>,
    ) -> u32 {
        if let Some(i) = self
            .groups
            .iter()
            .position(|g| g.name == name && g.what == what && g.span == span)
        {
            return i as u32;
        }
        self.groups.push(Group {
            name: name.to_string(),
            what: what.to_string(),
            kind,
            span,
            related: Vec::new(),
        });
        (self.groups.len() - 1) as u32
    }

    pub(crate) fn push(
        &mut self,
        tag: u32,
        label: String,
        kernel: Kernel,
        vars: Vec<usize>,
        lower: f64,
        upper: f64,
    ) {
        let rows = kernel.rows(self.r);
        debug_assert!(
            self.groups[tag as usize].kind != GroupKind::Equality || (lower == 0.0 && upper == 0.0),
            "equality rows are kernel(x) = 0"
        );
        let block = match self.groups[tag as usize].kind {
            GroupKind::Cone => ConstraintBlock::cone(label, tag, rows),
            GroupKind::Equality => ConstraintBlock::zero(label, tag, rows),
            _ => ConstraintBlock::inequality(label, tag, vec![lower; rows], vec![upper; rows]),
        };
        self.blocks.push(block);
        let nv = vars.len();
        self.instances.push(Instance {
            kernel,
            vars,
            row: self.m,
            jac: self.jac,
            dyn_ids: Vec::new(),
        });
        self.m += rows;
        self.jac += rows * nv;
    }

    pub(crate) fn push_cone(&mut self, tag: u32, label: String, kernel: Kernel, vars: Vec<usize>) {
        self.push(tag, label, kernel, vars, 0.0, 0.0);
    }

    fn constraint_span(&self, pred: impl Fn(&ConstraintKind) -> bool) -> Option<SrcSpan> {
        self.p
            .constraints
            .iter()
            .position(|c| pred(&c.kind))
            .and_then(|i| self.p.spans.constraints.get(i).copied())
    }
}

impl GaitNlp {
    /// Lowers `p` with `robot` built from it ([`RobotModel::from_ir`]).
    pub fn new(p: &ir::Problem, robot: RobotModel) -> Result<Self, LowerError> {
        Self::build(p, robot, false)
    }

    /// The NLP of [`GaitNlp::new`] plus, as the last groups (`contact`,
    /// one per phase at the phase's span), the position-level statement that
    /// every foot in contact stays where it is between consecutive nodes
    /// ([`Kernel::StanceHold`]). The NLP holds stance feet through the
    /// contact-constrained dynamics (zero contact acceleration), so once
    /// the diagnosis drops the groups that read the dynamics, these rows
    /// keep what they implied for the feet. Same variables and initial
    /// point as [`GaitNlp::new`], the same groups before the `contact` ones.
    pub fn kinematic(p: &ir::Problem, robot: RobotModel) -> Result<Self, LowerError> {
        Self::build(p, robot, true)
    }

    fn build(p: &ir::Problem, robot: RobotModel, stance_hold: bool) -> Result<Self, LowerError> {
        if p.gait.phases.is_empty() {
            return Err(LowerError::NoPhase);
        }
        let shape = NodeShape {
            nq: robot.nq,
            nv: robot.nv,
            nu: robot.nu(),
        };
        let stride = shape.per_node();
        let fixed_period = match p.gait.period {
            Period::Fixed(t) => Some(t),
            _ => None,
        };
        // Variables: nodes of every phase, then durations, then placements.
        let mut phases = Vec::new();
        let mut var_blocks = Vec::new();
        let mut n = 0;
        for ph in &p.gait.phases {
            phases.push(PhaseLayout {
                name: ph.name.clone(),
                contacts: ph.contacts.iter().map(|f| f.0).collect(),
                nodes: ph.nodes,
                mesh: ph.node_fractions(),
                first_var: n,
                dur: DurLayout::Fixed(0.0),
            });
            for (what, len) in [("q", shape.nq), ("v", shape.nv), ("tau", shape.nu)] {
                var_blocks.push(VarBlock {
                    name: format!("{}.{what}", ph.name),
                    start: n,
                    len: len * ph.nodes,
                });
            }
            n += stride * ph.nodes;
        }
        let mut dur_bounds = Vec::new();
        let dur_start = n;
        for (i, ph) in p.gait.phases.iter().enumerate() {
            let (lo, hi) = match ph.duration {
                Duration::Fixed(d) => {
                    phases[i].dur = DurLayout::Fixed(d);
                    continue;
                }
                Duration::Between(a, b) => (a, b),
                Duration::FractionOfPeriod(a, b) => match fixed_period {
                    Some(t) => (a * t, b * t),
                    None => (1e-3, f64::INFINITY),
                },
            };
            phases[i].dur = DurLayout::Var(n);
            dur_bounds.push((n, lo.max(1e-3), hi));
            n += 1;
        }
        if n > dur_start {
            var_blocks.push(VarBlock {
                name: "durations".into(),
                start: dur_start,
                len: n - dur_start,
            });
        }
        let node_vars = |ph: usize, k: usize| -> std::ops::Range<usize> {
            let s = phases[ph].first_var + k * stride;
            s..s + stride
        };
        let dur_of = |ph: usize, vars: &mut Vec<usize>| -> Dur {
            match phases[ph].dur {
                DurLayout::Fixed(d) => Dur::Fixed(d),
                DurLayout::Var(i) => {
                    vars.push(i);
                    Dur::Var(vars.len() - 1)
                }
            }
        };

        let mut b = Builder {
            p,
            r: &robot,
            groups: Vec::new(),
            blocks: Vec::new(),
            instances: Vec::new(),
            m: 0,
            jac: 0,
        };
        let planar = robot.planar;
        let hs = p.discretization.scheme == ir::Scheme::HermiteSimpson;

        // The floating base's quaternion is unit at the first node. Its
        // rate `Q(q) v` keeps the norm, so the defects carry it through the
        // half stride (to the collocation's accuracy); without this row the
        // norm is free, and kinematics of a non-unit quaternion is not a
        // rigid motion (an optimiser can use it to move stance feet).
        if robot.floating {
            let tag = b.group(
                "unit_quaternion",
                "base quaternion |q| = 1 at the first node",
                GroupKind::Equality,
                p.spans.robot,
            );
            b.push(
                tag,
                "unit_quaternion".into(),
                Kernel::UnitQuaternion,
                node_vars(0, 0).collect(),
                0.0,
                0.0,
            );
        }

        // Dynamics defects.
        for (pi, ph) in phases.iter().enumerate() {
            let span = p.spans.phases.get(pi).copied();
            let what = if hs {
                "Hermite-Simpson defects"
            } else {
                "trapezoidal defects"
            };
            let tag = b.group("dynamics", what, GroupKind::Equality, span);
            for k in 0..ph.nodes.saturating_sub(1) {
                let mut vars: Vec<usize> = node_vars(pi, k).chain(node_vars(pi, k + 1)).collect();
                let dur = dur_of(pi, &mut vars);
                let frac = ph.frac(k);
                let kernel = if hs {
                    Kernel::Defect {
                        contacts: ph.contacts.clone(),
                        dur,
                        frac,
                    }
                } else {
                    Kernel::Trapezoid {
                        contacts: ph.contacts.clone(),
                        dur,
                        frac,
                    }
                };
                b.push(
                    tag,
                    format!("dynamics[{}][{k}]", ph.name),
                    kernel,
                    vars,
                    0.0,
                    0.0,
                );
            }
        }

        // Events between phases and the contact set after the last one.
        let events_after = |pi: usize| {
            p.gait
                .events
                .iter()
                .enumerate()
                .filter(move |(_, e)| e.after.0 == pi)
        };
        let post_contacts = |pi: usize| -> (Vec<usize>, bool, Option<SrcSpan>) {
            let mut set: BTreeSet<usize> = phases[pi].contacts.iter().copied().collect();
            let mut touch = false;
            let mut span = None;
            for (ei, e) in events_after(pi) {
                match e.kind {
                    EventKind::Touchdown { foot, inelastic } => {
                        set.insert(foot.0);
                        touch |= inelastic;
                        span = span.or(p.spans.events.get(ei).copied());
                    }
                    EventKind::Liftoff { foot, .. } => {
                        set.remove(&foot.0);
                    }
                }
            }
            (set.into_iter().collect(), touch, span)
        };
        for pi in 0..phases.len().saturating_sub(1) {
            let (post, touch, span) = post_contacts(pi);
            let impact = if touch { post } else { Vec::new() };
            let what = if impact.is_empty() {
                "continuity of q and v"
            } else {
                "continuity of q, inelastic impact map for v"
            };
            let span = span.or(p.spans.phases.get(pi + 1).copied());
            let tag = b.group("event", what, GroupKind::Equality, span);
            let last = phases[pi].nodes - 1;
            let vars = node_vars(pi, last).chain(node_vars(pi + 1, 0)).collect();
            b.push(
                tag,
                format!("event[{}->{}]", phases[pi].name, phases[pi + 1].name),
                Kernel::Continuity { impact },
                vars,
                0.0,
                0.0,
            );
        }

        // Foot placement: the first stance foot at the origin (fixes the
        // translation gauge), the other initial stance feet at a free
        // placement, every foot put down at `x = step` with a free lateral
        // placement.
        let place_span = b
            .constraint_span(|k| matches!(k, ConstraintKind::FootPlacement(_)))
            .or(p.spans.gait);
        let mut place_vars = Vec::new();
        let place_tag = b.group(
            "foot_placement",
            "stance feet at fp_d, soles level",
            GroupKind::Equality,
            place_span,
        );
        let step_label = p
            .spans
            .step
            .map(|sp| (sp, format!("the step, {} m, set here", p.gait.step)));
        // A foot put down goes to x = step.
        if let Some(l) = &step_label
            && p.gait
                .events
                .iter()
                .any(|e| matches!(e.kind, EventKind::Touchdown { .. }))
        {
            b.groups[place_tag as usize].related.push(l.clone());
        }
        let lateral = |n: &mut usize, place_vars: &mut Vec<usize>| -> usize {
            place_vars.push(*n);
            *n += 1;
            *n - 1
        };
        let mut placements: Vec<Placement> = Vec::new();
        for (slot, &f) in phases[0].contacts.iter().enumerate() {
            let y = if slot == 0 || planar {
                None
            } else {
                Some(lateral(&mut n, &mut place_vars))
            };
            let x = if slot == 0 { 0.0 } else { f64::NAN };
            placements.push((0, 0, f, y, x));
        }
        for (pi, ph) in phases.iter().enumerate() {
            for (_, e) in events_after(pi) {
                if let EventKind::Touchdown { foot, .. } = e.kind {
                    let y = if planar {
                        None
                    } else {
                        Some(lateral(&mut n, &mut place_vars))
                    };
                    placements.push((pi, ph.nodes - 1, foot.0, y, p.gait.step));
                }
            }
        }
        for (pi, k, f, y, x) in placements {
            let mut vars: Vec<usize> = node_vars(pi, k).collect();
            let mut axes = Vec::new();
            if x.is_nan() {
                vars.push(lateral(&mut n, &mut place_vars));
                axes.push((0, Target::Var(vars.len() - 1)));
            } else {
                axes.push((0, Target::Const(x)));
            }
            if !planar {
                match y {
                    Some(iy) => {
                        vars.push(iy);
                        axes.push((1, Target::Var(vars.len() - 1)));
                    }
                    None => axes.push((1, Target::Const(0.0))),
                }
            }
            axes.push((2, Target::Const(0.0)));
            let flat = robot.feet[f].sole.is_some();
            b.push(
                place_tag,
                format!(
                    "foot_placement[{}][{}][{k}]",
                    robot.feet[f].name, phases[pi].name
                ),
                Kernel::FootPlace {
                    foot: f,
                    axes,
                    flat,
                    planar,
                    yaw: flat && !planar,
                },
                vars,
                0.0,
                0.0,
            );
        }
        if !place_vars.is_empty() {
            var_blocks.push(VarBlock {
                name: "foot placements".into(),
                start: place_vars[0],
                len: place_vars.len(),
            });
        }

        // Periodicity.
        let mut periodic_map = None;
        if let Some(per) = &p.periodic {
            let span = p.spans.periodic;
            let tag = b.group(
                "periodic",
                "mirrored start = end (+ step)",
                GroupKind::Equality,
                span,
            );
            if let Some(l) = &step_label
                && per.offset.iter().any(|&o| o != 0.0)
            {
                b.groups[tag as usize].related.push(l.clone());
            }
            let lp = phases.len() - 1;
            let (post, touch, _) = post_contacts(lp);
            let impact = if touch { post.clone() } else { Vec::new() };
            let mirror = per.mirror.then_some(p.mirror.as_ref()).flatten();
            let (rot, lin) = mirror.map_or(([1.0; 3], [1.0; 3]), |m| (m.rotational, m.linear));
            let flat_start = phases[0]
                .contacts
                .iter()
                .any(|&f| robot.feet[f].sole.is_some());
            let mut q_map = Vec::new();
            let mut v_map = Vec::new();
            // Torque rows `(actuated index at start, at end, sign)`.
            let mut u_map = Vec::new();
            if planar {
                if !flat_start || phases[0].contacts.is_empty() {
                    q_map.push((2, 2, rot[1]));
                }
                v_map.extend([(0, 0, lin[0]), (1, 1, lin[2]), (2, 2, rot[1])]);
            } else if robot.floating {
                if !flat_start || phases[0].contacts.is_empty() {
                    q_map.extend([(3, 3, rot[0]), (4, 4, rot[1]), (5, 5, rot[2])]);
                }
                for i in 0..3 {
                    v_map.push((i, i, lin[i]));
                    v_map.push((3 + i, 3 + i, rot[i]));
                }
                v_map.sort_by_key(|e| e.0);
            }
            for (k, id) in robot.act_ir.iter().enumerate() {
                let (img, sign) = mirror.and_then(|m| m.joint(*id)).unwrap_or((*id, 1.0));
                let Some(kb) = robot.act_ir.iter().position(|x| *x == img) else {
                    continue;
                };
                q_map.push((robot.act_q[kb], robot.act_q[k], sign));
                v_map.push((robot.act_v[kb], robot.act_v[k], sign));
                u_map.push((kb, k, sign));
            }
            u_map.sort_by_key(|e| e.0);
            q_map.sort_by_key(|e| e.0);
            v_map.sort_by_key(|e| e.0);
            if !per.apply.positions {
                q_map.clear();
            }
            if !per.apply.velocities {
                v_map.clear();
            }
            let last = phases[lp].nodes - 1;
            let vars: Vec<usize> = node_vars(lp, last).chain(node_vars(0, 0)).collect();
            periodic_map = Some((q_map.clone(), v_map.clone(), impact.clone()));
            if !q_map.is_empty() || !v_map.is_empty() {
                b.push(
                    tag,
                    "periodic[state]".into(),
                    Kernel::Periodic {
                        q_map,
                        v_map,
                        impact,
                    },
                    vars.clone(),
                    0.0,
                    0.0,
                );
            }
            if per.apply.torques {
                let utag = b.group(
                    "periodic",
                    "mirrored joint torques",
                    GroupKind::Equality,
                    span,
                );
                let tau0 = shape.nq + shape.nv;
                let end = phases[lp].first_var + last * stride + tau0;
                let start = phases[0].first_var + tau0;
                for &(kb, ka, sign) in &u_map {
                    b.push(
                        utag,
                        format!("periodic[torque {}]", robot.act_names[kb]),
                        Kernel::Linear {
                            coef: vec![-sign, 1.0],
                        },
                        vec![end + ka, start + kb],
                        0.0,
                        0.0,
                    );
                }
            }
            if per.apply.forces {
                let ftag = b.group(
                    "periodic",
                    "mirrored contact wrenches",
                    GroupKind::Equality,
                    span,
                );
                for &fb in &phases[0].contacts {
                    let fa = mirror.map_or(fb, |m| m.foot(ir::FootId(fb)).0);
                    if !phases[lp].contacts.contains(&fa) || (touch && lp == 0) {
                        continue;
                    }
                    let signs = [lin[0], lin[1], lin[2], rot[0], rot[1], rot[2]];
                    b.push(
                        ftag,
                        format!("periodic[wrench {}]", robot.feet[fb].name),
                        Kernel::PeriodicForce {
                            contacts_a: phases[lp].contacts.clone(),
                            foot_a: fa,
                            contacts_b: phases[0].contacts.clone(),
                            foot_b: fb,
                            signs,
                        },
                        vars.clone(),
                        0.0,
                        0.0,
                    );
                }
            }
        }

        // Zero-force nodes (lift-off): the last node of the phase.
        let zero_sites = crate::constraint::liftoff_force::zero_force_sites(p);
        let zero_span: Vec<((usize, usize, usize), Option<SrcSpan>)> = zero_sites
            .iter()
            .map(|&((pi, f), span)| ((pi, phases[pi].nodes - 1, f), span))
            .collect();
        for ((pi, k, f), span) in &zero_span {
            let tag = b.group(
                "liftoff_force",
                "f_c = 0 at lift-off",
                GroupKind::Equality,
                *span,
            );
            let slot = phases[*pi]
                .contacts
                .iter()
                .position(|x| x == f)
                .unwrap_or(0);
            b.push(
                tag,
                format!(
                    "liftoff_force[{}][{}]",
                    robot.feet[*f].name, phases[*pi].name
                ),
                Kernel::ZeroForce {
                    contacts: phases[*pi].contacts.clone(),
                    slot,
                },
                node_vars(*pi, *k).collect(),
                0.0,
                0.0,
            );
        }

        // Path constraints: each kind's sites at each node of its phases
        // (`crate::constraint`).
        let has_cop = crate::constraint::has_cop(p);
        let mut bounds_spans: Vec<(usize, ir::BoundSet, Option<SrcSpan>)> = Vec::new();
        let durations: Vec<f64> = phases
            .iter()
            .map(|ph| match ph.dur {
                DurLayout::Fixed(d) => d,
                DurLayout::Var(_) => f64::NAN,
            })
            .collect();
        for (ci, con) in p.constraints.iter().enumerate() {
            let span = p.spans.constraints.get(ci).copied();
            for ph in &con.phases {
                let pi = ph.0;
                let phl = &phases[pi];
                let zero_at_end: Vec<usize> = zero_sites
                    .iter()
                    .filter(|((zp, _), _)| *zp == pi)
                    .map(|((_, f), _)| *f)
                    .collect();
                for k in 0..phl.nodes {
                    let at = crate::constraint::Instant {
                        robot: &robot,
                        phase: pi,
                        contacts: &phl.contacts,
                        start: k == 0,
                        end: k + 1 == phl.nodes,
                        zero_at_end: &zero_at_end,
                        has_cop,
                    };
                    let sites = con.kind.sites(&at);
                    if sites.is_empty() {
                        continue;
                    }
                    let mut l = crate::constraint::Lower {
                        b: &mut b,
                        robot: &robot,
                        name: &con.name,
                        span,
                        phase: (pi, &phl.name),
                        k,
                        at: phl.mesh[k],
                        dur: phl.dur,
                        durations: &durations,
                        contacts: &phl.contacts,
                        vars: node_vars(pi, k).collect(),
                        bounds: &mut bounds_spans,
                    };
                    for site in sites {
                        con.kind.lower(&mut l, site);
                    }
                }
            }
        }

        // Period and duration fractions.
        let var_durs: Vec<(usize, usize)> = phases
            .iter()
            .enumerate()
            .filter_map(|(i, ph)| match ph.dur {
                DurLayout::Var(v) => Some((i, v)),
                _ => None,
            })
            .collect();
        let fixed_sum: f64 = durations.iter().filter(|d| !d.is_nan()).sum();
        if !var_durs.is_empty() {
            let vars: Vec<usize> = var_durs.iter().map(|x| x.1).collect();
            let ones = vec![1.0; vars.len()];
            match p.gait.period {
                Period::Fixed(t) => {
                    let tag = b.group(
                        "period",
                        "sum of durations = period",
                        GroupKind::Inequality,
                        p.spans.gait,
                    );
                    b.push(
                        tag,
                        "period".into(),
                        Kernel::Linear { coef: ones },
                        vars.clone(),
                        t - fixed_sum,
                        t - fixed_sum,
                    );
                }
                Period::Between(lo, hi) => {
                    let tag = b.group(
                        "period",
                        "period bounds",
                        GroupKind::Inequality,
                        p.spans.gait,
                    );
                    b.push(
                        tag,
                        "period".into(),
                        Kernel::Linear { coef: ones },
                        vars.clone(),
                        lo - fixed_sum,
                        hi - fixed_sum,
                    );
                }
                Period::Free => {}
            }
            if fixed_period.is_none() {
                for (i, ph) in p.gait.phases.iter().enumerate() {
                    if let Duration::FractionOfPeriod(a, bb) = ph.duration {
                        let tag = b.group(
                            "duration",
                            "phase fraction of the period",
                            GroupKind::Inequality,
                            p.spans.phases.get(i).copied(),
                        );
                        for (frac, lo, hi) in
                            [(a, 0.0, f64::INFINITY), (bb, f64::NEG_INFINITY, 0.0)]
                        {
                            let coef: Vec<f64> = var_durs
                                .iter()
                                .map(|&(j, _)| if j == i { 1.0 - frac } else { -frac })
                                .collect();
                            b.push(
                                tag,
                                format!("duration[{}]", ph.name),
                                Kernel::Linear { coef },
                                vars.clone(),
                                lo + frac * fixed_sum,
                                hi + frac * fixed_sum,
                            );
                        }
                    }
                }
            }
        }

        // Bounds (variables).
        let mut x_lower = vec![f64::NEG_INFINITY; n];
        let mut x_upper = vec![f64::INFINITY; n];
        for &(v, lo, hi) in &dur_bounds {
            x_lower[v] = lo;
            x_upper[v] = hi;
        }
        for (pi, set, span) in &bounds_spans {
            let what = format!(
                "{}{}{}",
                if set.position { "q " } else { "" },
                if set.velocity { "v " } else { "" },
                if set.torque { "tau" } else { "" }
            );
            let con_name = p
                .constraints
                .iter()
                .zip(&p.spans.constraints)
                .find(|(_, s)| Some(**s) == *span)
                .map_or("bounds".to_string(), |(c, _)| c.name.clone());
            b.group(&con_name, what.trim(), GroupKind::Bounds, *span);
            for k in 0..phases[*pi].nodes {
                let base = node_vars(*pi, k).start;
                for (a, id) in robot.act_ir.iter().enumerate() {
                    let j = &p.robot.joints[id.0];
                    let mut set_b = |idx: usize, bd: Option<ir::Bounds>| {
                        if let Some(bd) = bd {
                            x_lower[idx] = x_lower[idx].max(bd.lower);
                            x_upper[idx] = x_upper[idx].min(bd.upper);
                        }
                    };
                    if set.position {
                        set_b(base + robot.act_q[a], j.position);
                    }
                    if set.velocity {
                        set_b(base + shape.nq + robot.act_v[a], j.velocity);
                    }
                    if set.torque {
                        set_b(base + shape.nq + shape.nv + a, j.torque);
                    }
                }
            }
        }
        if robot.floating {
            for (pi, ph) in phases.iter().enumerate() {
                for k in 0..ph.nodes {
                    let base = node_vars(pi, k).start;
                    for i in 3..7 {
                        x_lower[base + i] = -1.0;
                        x_upper[base + i] = 1.0;
                    }
                }
            }
        }

        // Costs.
        let mut cost_terms = Vec::new();
        let mut costs = Vec::new();
        let total_nominal: f64 = p.gait.nominal_durations().iter().sum();
        for (ti, term) in p.costs.iter().enumerate() {
            let span = p.spans.costs.get(ti).copied();
            let mut factor = if term.per_step && p.gait.step > 0.0 {
                1.0 / p.gait.step
            } else {
                1.0
            };
            let name = match term.kind {
                CostKind::FriDeviation => "fri_deviation",
                CostKind::JouleLoss => "joule_loss",
                CostKind::SpecificResistance => "specific_resistance",
                CostKind::TorqueSquared => "torque_squared",
            };
            if term.kind == CostKind::SpecificResistance {
                let v = p.gait.step / total_nominal.max(1e-9);
                factor /= robot.model.total_mass * 9.81 * v.max(1e-9);
            }
            let mut w = vec![1.0; shape.nu];
            if term.kind == CostKind::JouleLoss {
                for (a, id) in robot.act_ir.iter().enumerate() {
                    let j = &p.robot.joints[id.0];
                    let m = j
                        .motor
                        .ok_or_else(|| LowerError::MissingMotor(j.name.clone()))?;
                    w[a] = m.resistance / (m.gear_ratio * m.torque_constant).powi(2);
                }
            }
            cost_terms.push(CostInfo {
                name: name.to_string(),
                weight: term.weight,
                factor,
                span,
            });
            let scale = term.weight * factor;
            for (pi, ph) in phases.iter().enumerate() {
                let intervals = ph.nodes - 1;
                let frac = |k: usize| ph.frac(k);
                match term.kind {
                    CostKind::TorqueSquared
                    | CostKind::JouleLoss
                    | CostKind::SpecificResistance => {
                        for k in 0..intervals {
                            let mut vars: Vec<usize> =
                                node_vars(pi, k).chain(node_vars(pi, k + 1)).collect();
                            let dur = dur_of(pi, &mut vars);
                            let kernel = if term.kind == CostKind::SpecificResistance {
                                Kernel::PowerCost {
                                    dur,
                                    frac: frac(k),
                                    act_v: robot.act_v.clone(),
                                }
                            } else {
                                Kernel::TorqueCost {
                                    w: w.clone(),
                                    dur,
                                    frac: frac(k),
                                }
                            };
                            costs.push(CostInstance {
                                kernel,
                                vars,
                                term: ti,
                                scale,
                            });
                        }
                    }
                    CostKind::FriDeviation => {
                        for k in 0..ph.nodes {
                            let mut vars: Vec<usize> = node_vars(pi, k).collect();
                            let dur = dur_of(pi, &mut vars);
                            let weight = ph.node_weight(k);
                            if ph.contacts.is_empty() {
                                continue;
                            }
                            costs.push(CostInstance {
                                kernel: Kernel::FriCost {
                                    contacts: ph.contacts.clone(),
                                    weight,
                                    dur,
                                },
                                vars,
                                term: ti,
                                scale,
                            });
                        }
                    }
                }
            }
        }

        if stance_hold {
            for (pi, ph) in phases.iter().enumerate() {
                let span = p.spans.phases.get(pi).copied();
                let tag = b.group(
                    "contact",
                    "feet in contact stay put, kinematic form",
                    GroupKind::Equality,
                    span,
                );
                for &f in &ph.contacts {
                    for k in 0..ph.nodes - 1 {
                        let s0 = ph.first_var + k * stride;
                        b.push(
                            tag,
                            format!("stance[{}][{}][{k}]", robot.feet[f].name, ph.name),
                            Kernel::StanceHold { foot: f },
                            (s0..s0 + 2 * stride).collect(),
                            0.0,
                            0.0,
                        );
                    }
                }
            }
        }

        // Sparsity, declared once.
        let mut jac = Vec::with_capacity(b.jac);
        for inst in &b.instances {
            let rows = inst.kernel.rows(&robot);
            for r in 0..rows {
                for &v in &inst.vars {
                    jac.push((inst.row + r, v));
                }
            }
        }
        let mut hs_set: BTreeSet<(usize, usize)> = BTreeSet::new();
        let all_vars = b
            .instances
            .iter()
            .map(|i| &i.vars)
            .chain(costs.iter().map(|c| &c.vars));
        for vars in all_vars {
            for &a in vars {
                for &bb in vars {
                    if a >= bb {
                        hs_set.insert((a, bb));
                    }
                }
            }
        }
        for j in 0..n {
            hs_set.insert((j, j));
        }
        let Builder {
            groups,
            blocks,
            mut instances,
            m,
            ..
        } = b;
        let mut dyn_nodes: Vec<(usize, Vec<usize>)> = Vec::new();
        for inst in &mut instances {
            for (slot, contacts) in inst.kernel.dyn_nodes() {
                let key = (inst.vars[slot * stride], contacts.to_vec());
                let id = match dyn_nodes.iter().position(|d| *d == key) {
                    Some(i) => i,
                    None => {
                        dyn_nodes.push(key);
                        dyn_nodes.len() - 1
                    }
                };
                inst.dyn_ids.push(id);
            }
        }
        let (elements, element_costs) = partition(&phases, stride, &instances, &costs, &robot);
        Ok(GaitNlp {
            shape,
            phases,
            var_blocks,
            groups,
            cost_terms,
            step: p.gait.step,
            periodic_map,
            n,
            x_lower,
            x_upper,
            x0: vec![0.0; n],
            blocks,
            instances,
            costs,
            m,
            jac,
            hess: hs_set.into_iter().collect(),
            elements,
            dyn_nodes,
            element_costs,
            compressions: OnceLock::new(),
            robot,
        })
    }

    /// Number of variables.
    pub fn num_vars(&self) -> usize {
        self.n
    }

    /// Number of constraint rows.
    pub fn num_rows(&self) -> usize {
        self.m
    }

    /// Variable lower and upper bounds.
    pub fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.x_lower, &self.x_upper)
    }

    /// Whether a row of group `g` reads the contact-constrained node
    /// dynamics `FD_c` (dynamics defects, contact forces and the conditions
    /// on them: friction, torsion, CoP/FRI/ZMP, normal force, lift-off,
    /// force periodicity). The other groups constrain positions, velocities
    /// and torques directly; dropping the first kind leaves the kinematic
    /// relaxation that [`crate::diagnose`] solves first.
    pub fn group_reads_dynamics(&self, g: usize) -> bool {
        self.blocks
            .iter()
            .zip(&self.instances)
            .any(|(b, inst)| b.tag as usize == g && !inst.dyn_ids.is_empty())
    }

    /// The constraint blocks (same as [`Nlp::blocks`]).
    pub fn block_list(&self) -> &[ConstraintBlock] {
        &self.blocks
    }

    /// Sets every foot-placement variable of `x0` to where its foot is at
    /// its node in `x0` (within the variable's bounds), so that an initial
    /// point built from node values meets the placement rows.
    pub fn place_feet_at_nodes(&mut self) {
        let mut data = Data::<f64>::new(&self.robot.model);
        let nq = self.shape.nq;
        for inst in &self.instances {
            let Kernel::FootPlace { foot, axes, .. } = &inst.kernel else {
                continue;
            };
            let q = nalgebra::DVector::from_column_slice(&self.x0[inst.vars[0]..inst.vars[0] + nq]);
            self.robot.foot_kinematics(&mut data, &q, *foot, None);
            let (p, _) = self.robot.foot_pose(&data, *foot);
            for &(axis, t) in axes {
                if let Target::Var(i) = t {
                    let j = inst.vars[i];
                    self.x0[j] = p[axis].max(self.x_lower[j]).min(self.x_upper[j]);
                }
            }
        }
    }

    /// Variable index of node `k` of phase `pi` (start of its `q`).
    pub fn node_start(&self, pi: usize, k: usize) -> usize {
        self.phases[pi].first_var + k * self.shape.per_node()
    }

    /// Duration of phase `pi` at `x`.
    pub fn duration(&self, pi: usize, x: &[f64]) -> f64 {
        match self.phases[pi].dur {
            DurLayout::Fixed(d) => d,
            DurLayout::Var(i) => x[i],
        }
    }

    /// Values of each cost term (unweighted, normalised) at `x`.
    pub fn cost_values(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.cost_terms.len()];
        let mut buf = [0.0];
        let mut data = Data::<f64>::new(&self.robot.model);
        for ci in &self.costs {
            let loc: Vec<f64> = ci.vars.iter().map(|&v| x[v]).collect();
            ci.kernel
                .eval(&self.robot, &self.shape, &mut data, &loc, &mut buf);
            out[ci.term] += buf[0] * self.cost_terms[ci.term].factor;
        }
        out
    }

    /// The constraint Jacobian values by forward-mode duals through each
    /// kernel's own dynamics (no sharing between the kernels of a node): the
    /// reference the shared evaluation of [`Nlp::jacobian_values`] is tested
    /// against.
    pub fn jacobian_values_unshared(&self, x: &[f64], values: &mut [f64]) {
        let mut data = Data::new(&self.robot.model);
        for inst in &self.instances {
            let nl = inst.vars.len();
            self.dual_jacobian(&inst.kernel, &inst.vars, x, false, &mut data, |r, j, d| {
                values[inst.jac + r * nl + j] = d
            });
        }
    }

    /// The constraint values with every kernel running its own dynamics
    /// ([`Kernel::eval`]), the reference of [`Nlp::constraints`].
    pub fn constraints_unshared(&self, x: &[f64], g: &mut [f64]) {
        let mut data = Data::<f64>::new(&self.robot.model);
        for inst in &self.instances {
            let rows = inst.kernel.rows(&self.robot);
            let loc: Vec<f64> = inst.vars.iter().map(|&v| x[v]).collect();
            inst.kernel.eval(
                &self.robot,
                &self.shape,
                &mut data,
                &loc,
                &mut g[inst.row..inst.row + rows],
            );
        }
    }

    /// The node dynamics `[q̈; f_c]` of one node's locals `x_node` and its
    /// Jacobian `(nv + n_c) × per_node`; `None` when singular.
    fn node_dynamics_jacobian(
        &self,
        bufs: &mut DerivativeBuffers,
        x_node: &[f64],
        contacts: &[usize],
    ) -> Option<(Vec<f64>, DMatrix<f64>)> {
        let (q, v, tau) = kernel::node(&self.shape, x_node, 0);
        self.robot.dynamics_jacobian(bufs, &q, &v, &tau, contacts)
    }

    /// The column groups ([`Compression`]) of the dual passes of every
    /// instance that reads node dynamics, with the node dynamics' lengths
    /// from `cache` (`None` when a node's dynamics is missing there). A
    /// defect's inputs reach few of its rows (a joint's knots only that
    /// joint's rows, the base's only the base's), so its seeded inputs
    /// share few directions. The other kernels read a few of their node
    /// dynamics' values (a friction cone one foot's force, not the
    /// accelerations), so the values they do not read take no direction of
    /// their own.
    fn compressions_of(
        &self,
        cache: &[Option<(Vec<f64>, DMatrix<f64>)>],
    ) -> Option<Vec<Vec<Compression>>> {
        let (r, s) = (&self.robot, &self.shape);
        let mut data = Data::<Dual>::new(&r.model);
        self.instances
            .iter()
            .map(|inst| {
                if inst.dyn_ids.is_empty() {
                    return Some(Vec::new());
                }
                let nl = inst.vars.len();
                let lens = inst
                    .dyn_ids
                    .iter()
                    .map(|&d| cache[d].as_ref().map(|(v, _)| v.len()))
                    .collect::<Option<Vec<usize>>>()?;
                let ne: usize = lens.iter().sum();
                let mut seed = chained_seed(&inst.kernel, s, nl, &lens);
                let Kernel::Defect {
                    contacts,
                    dur,
                    frac,
                } = &inst.kernel
                else {
                    let rows = inst.kernel.rows(r);
                    return Some(vec![Compression::of(nl + ne, &seed, rows, |inp, out| {
                        inst.kernel
                            .eval_ext(r, s, &mut data, &inp[..nl], &inp[nl..], out)
                    })]);
                };
                let (mid_pass, rows_pass) = defect_passes(r, s, *dur, *frac, contacts, nl, ne);
                let mid = Compression::of(nl + ne, &seed, s.per_node(), mid_pass);
                seed.resize(nl + ne + s.nv, true);
                let rows = Compression::of(nl + ne + s.nv, &seed, inst.kernel.rows(r), rows_pass);
                Some(vec![mid, rows])
            })
            .collect()
    }

    /// Jacobian (rows × locals) of an instance that reads node dynamics:
    /// the kernel differentiated in its locals and in the shared node
    /// dynamics `ext`, chained with the cached `d ext / d locals`; the
    /// Hermite–Simpson defect also chains its midpoint dynamics.
    fn chained_jacobian(
        &self,
        inst: &Instance,
        x: &[f64],
        cache: &[Option<(Vec<f64>, DMatrix<f64>)>],
        scratch: &mut Scratch,
        comp: &[Compression],
    ) -> Option<DMatrix<f64>> {
        let (r, s) = (&self.robot, &self.shape);
        let nl = inst.vars.len();
        let rows = inst.kernel.rows(r);
        let mut input: Vec<f64> = inst.vars.iter().map(|&v| x[v]).collect();
        let mut spans = Vec::new();
        for &d in &inst.dyn_ids {
            let (val, jac) = cache[d].as_ref()?;
            spans.push((input.len(), jac));
            input.extend_from_slice(val);
        }
        let ne = input.len() - nl;
        let slots: Vec<usize> = inst.kernel.dyn_nodes().iter().map(|d| d.0).collect();
        // d(outputs)/d(locals) from d(outputs)/d(locals, ext).
        let chain = |full: &DMatrix<f64>| -> DMatrix<f64> {
            let mut j = full.columns(0, nl).into_owned();
            for ((o, jd), &slot) in spans.iter().zip(&slots) {
                let c0 = slot * s.per_node();
                let part = full.columns(*o, jd.nrows()) * *jd;
                let mut cols = j.columns_mut(c0, s.per_node());
                cols += part;
            }
            j
        };
        let lens: Vec<usize> = spans.iter().map(|(_, jd)| jd.nrows()).collect();
        let mut seed = chained_seed(&inst.kernel, s, nl, &lens);
        let Kernel::Defect {
            contacts,
            dur,
            frac,
        } = &inst.kernel
        else {
            let data = &mut scratch.dual;
            let (_, full) = dual_jac(&input, &seed, comp.first(), rows, |inp, out| {
                inst.kernel
                    .eval_ext(r, s, data, &inp[..nl], &inp[nl..], out)
            });
            return Some(chain(&full));
        };
        // The torques enter the midpoint linearly (set below).
        let per = s.per_node();
        let (mid_pass, rows_pass) = defect_passes(r, s, *dur, *frac, contacts, nl, ne);
        let (mid, mut jmid_full) = dual_jac(&input, &seed, comp.first(), per, mid_pass);
        // τ_m = (τ_k + τ_{k+1}) / 2.
        for i in s.nq + s.nv..per {
            jmid_full[(i, i)] = 0.5;
            jmid_full[(i, per + i)] = 0.5;
        }
        let jmid = chain(&jmid_full);
        let (am, jfd) = self.node_dynamics_jacobian(&mut scratch.derivatives, &mid, contacts)?;
        let jam = jfd.rows(0, s.nv) * jmid;
        input.extend_from_slice(&am[..s.nv]);
        seed.resize(input.len(), true);
        let (_, full) = dual_jac(&input, &seed, comp.get(1), rows, rows_pass);
        let mut j = chain(&full.columns(0, nl + ne).into_owned());
        j += full.columns(nl + ne, s.nv) * jam;
        Some(j)
    }

    /// Evaluates one instance's Jacobian by forward-mode duals, seeding
    /// [`DUAL_WIDTH`] local variables per pass: calls `put(row_in_instance,
    /// local_var, value)`. `masked`: a kernel without node dynamics seeds
    /// only its [`Kernel::direct_locals`] and puts zeros for the others (the
    /// unmasked passes are the reference [`GaitNlp::jacobian_values_unshared`]
    /// checks that against).
    fn dual_jacobian(
        &self,
        kernel: &Kernel,
        vars: &[usize],
        x: &[f64],
        masked: bool,
        data: &mut Data<Dual>,
        mut put: impl FnMut(usize, usize, f64),
    ) {
        let rows = kernel.rows(&self.robot);
        let loc: Vec<f64> = vars.iter().map(|&v| x[v]).collect();
        // Without node dynamics a kernel reads only its direct locals: the
        // other columns are zero and need no pass.
        let seed = if masked && kernel.dyn_nodes().is_empty() {
            kernel.direct_locals(&self.shape, vars.len())
        } else {
            vec![true; vars.len()]
        };
        let (_, jac) = dual_jac_masked(&loc, &seed, rows, |inp, out| {
            kernel.eval(&self.robot, &self.shape, data, inp, out)
        });
        for r in 0..rows {
            for j in 0..vars.len() {
                put(r, j, jac[(r, j)]);
            }
        }
    }
}

/// The partial separability of the Lagrangian ([`Nlp::elements`]): one
/// element per collocation interval over its two knots (and the phase
/// duration when it is a variable), owning the interval's defect rows, the
/// rows of the node-local path constraints of its first knot (of both knots
/// for the last interval of a phase) and the cost parts over its knots;
/// every other nonlinear instance (events, periodicity, foot placements
/// with a placement variable) is an element of its own. Linear rows
/// (period, duration fractions, torque periodicity) are affine and owned
/// by none.
fn partition(
    phases: &[PhaseLayout],
    stride: usize,
    instances: &[Instance],
    costs: &[CostInstance],
    robot: &RobotModel,
) -> (Vec<Element>, ElementCosts) {
    let mut elements = Vec::new();
    // (first var of node k, phase, k) for every node, sorted by variable.
    let mut interval_of = std::collections::BTreeMap::new();
    for ph in phases {
        let mut vars_dur = Vec::new();
        if let DurLayout::Var(i) = ph.dur {
            vars_dur.push(i);
        }
        for k in 0..ph.nodes - 1 {
            let s = ph.first_var + k * stride;
            let mut vars: Vec<usize> = (s..s + 2 * stride).collect();
            vars.extend(&vars_dur);
            interval_of.insert(s, elements.len());
            if k + 2 == ph.nodes {
                interval_of.insert(s + stride, elements.len());
            }
            elements.push(Element::constraint(vars, []));
        }
    }
    let n_intervals = elements.len();
    // The interval element that contains all of `vars`, if any.
    let home = |vars: &[usize], elements: &[Element]| -> Option<usize> {
        let e = *interval_of.get(vars.first()?)?;
        vars.iter()
            .all(|v| elements[e].vars.contains(v))
            .then_some(e)
    };
    for inst in instances {
        if matches!(inst.kernel, Kernel::Linear { .. }) {
            continue;
        }
        let rows = inst.row..inst.row + inst.kernel.rows(robot);
        match home(&inst.vars, &elements[..n_intervals]) {
            Some(e) => elements[e].rows.extend(rows),
            None => elements.push(Element::constraint(inst.vars.clone(), rows)),
        }
    }
    let mut element_costs = vec![Vec::new(); elements.len()];
    for (ci, cost) in costs.iter().enumerate() {
        let e = match home(&cost.vars, &elements[..n_intervals]) {
            Some(e) => e,
            None => {
                elements.push(Element::objective(cost.vars.clone()));
                element_costs.push(Vec::new());
                elements.len() - 1
            }
        };
        elements[e].objective = true;
        let pos = cost
            .vars
            .iter()
            .map(|v| elements[e].vars.iter().position(|w| w == v).unwrap_or(0))
            .collect();
        element_costs[e].push((ci, pos));
    }
    (elements, element_costs)
}

/// Local variables seeded per forward-mode pass.
pub const DUAL_WIDTH: usize = 8;

/// The dual scalar of the Jacobian passes.
type Dual = DualSVec64<DUAL_WIDTH>;

/// Scratch space one Jacobian evaluation reuses from instance to instance.
struct Scratch {
    /// Kinematics and dynamics at dual scalars.
    dual: Data<Dual>,
    /// Node dynamics derivatives, per contact set.
    derivatives: DerivativeBuffers,
}

/// The two dual passes of a Hermite–Simpson defect with `nl` locals and
/// `ne` node-dynamics values: the midpoint `[q_m; v_m; τ_m]` of `[locals;
/// node dynamics]`, and the defect rows of `[locals; node dynamics;
/// midpoint acceleration]`.
#[allow(clippy::type_complexity)] // two unnameable closure types
fn defect_passes<'a>(
    r: &'a RobotModel,
    s: &'a NodeShape,
    dur: Dur,
    frac: f64,
    contacts: &'a [usize],
    nl: usize,
    ne: usize,
) -> (
    impl Fn(&[Dual], &mut [Dual]) + 'a,
    impl Fn(&[Dual], &mut [Dual]) + 'a,
) {
    let mid = move |inp: &[Dual], out: &mut [Dual]| {
        out.copy_from_slice(&defect_mid(
            r,
            s,
            dur,
            frac,
            contacts,
            &inp[..nl],
            &inp[nl..],
        ))
    };
    let rows = move |inp: &[Dual], out: &mut [Dual]| {
        defect_rows(
            r,
            s,
            dur,
            frac,
            contacts,
            &inp[..nl],
            &inp[nl..nl + ne],
            &inp[nl + ne..],
            out,
        )
    };
    (mid, rows)
}

/// The seeded inputs of the (first) dual pass of an instance that reads
/// node dynamics, from its `nl` locals and the lengths of its node
/// dynamics (`[q̈; f_c]` per node), for the Jacobian and its column groups
/// alike. A kernel other than the defect: its direct locals and all node
/// dynamics. A Hermite–Simpson defect: the midpoint's q and v and the
/// defect rows read both knots' q and v, the duration (a local after the
/// knots) and the knots' accelerations; the torques enter the midpoint
/// linearly (set by the caller) and the defect rows not at all, the forces
/// neither.
fn chained_seed(kernel: &Kernel, s: &NodeShape, nl: usize, dyn_lens: &[usize]) -> Vec<bool> {
    let n = nl + dyn_lens.iter().sum::<usize>();
    if !matches!(kernel, Kernel::Defect { .. }) {
        let mut seed = kernel.direct_locals(s, nl);
        seed.resize(n, true);
        return seed;
    }
    let per = s.per_node();
    let mut seed = vec![true; n];
    for k in 0..2 {
        seed[k * per + s.nq + s.nv..(k + 1) * per].fill(false);
    }
    let mut o = nl;
    for &len in dyn_lens {
        seed[o + s.nv..o + len].fill(false);
        o += len;
    }
    seed
}

/// Column groups for compressed forward mode (Curtis–Powell–Reid): the
/// seeded inputs of a function partitioned so that no two inputs of a
/// group reach a common output, so one dual direction per group gives all
/// their columns.
#[derive(Debug, Clone, PartialEq)]
struct Compression {
    /// The groups, each a list of inputs.
    groups: Vec<Vec<usize>>,
    /// Per input, the outputs it reaches.
    reach: Vec<Vec<usize>>,
}

impl Compression {
    /// The groups of `f` (`rows` outputs) over its `seed`ed inputs, from the
    /// Jacobian's nonzeros at a point of `n` pseudo-random inputs in
    /// (0.2, 0.8). The pattern must not depend on the point: `f` has no
    /// branch on its inputs' values (an exact zero at a random point has
    /// probability zero otherwise).
    fn of(n: usize, seed: &[bool], rows: usize, f: impl FnMut(&[Dual], &mut [Dual])) -> Self {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let x: Vec<f64> = (0..n)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                0.2 + 0.6 * ((state >> 11) as f64 / (1u64 << 53) as f64)
            })
            .collect();
        let (_, jac) = dual_jac_masked(&x, seed, rows, f);
        let reach: Vec<Vec<usize>> = (0..n)
            .map(|j| (0..rows).filter(|&r| jac[(r, j)] != 0.0).collect())
            .collect();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut used: Vec<Vec<bool>> = Vec::new();
        for j in (0..n).filter(|&j| seed[j]) {
            let g = match (0..groups.len()).find(|&g| reach[j].iter().all(|&r| !used[g][r])) {
                Some(g) => g,
                None => {
                    groups.push(Vec::new());
                    used.push(vec![false; rows]);
                    groups.len() - 1
                }
            };
            groups[g].push(j);
            for &r in &reach[j] {
                used[g][r] = true;
            }
        }
        Compression { groups, reach }
    }
}

/// [`dual_jac_masked`], or with `comp` the same Jacobian from one dual
/// direction per column group of `comp` (which must be of `f` and `seed`).
fn dual_jac(
    x: &[f64],
    seed: &[bool],
    comp: Option<&Compression>,
    rows: usize,
    mut f: impl FnMut(&[Dual], &mut [Dual]),
) -> (Vec<f64>, DMatrix<f64>) {
    let Some(comp) = comp.filter(|c| c.reach.len() == x.len() && !c.groups.is_empty()) else {
        return dual_jac_masked(x, seed, rows, f);
    };
    debug_assert!(
        comp.groups.iter().map(Vec::len).sum::<usize>() == seed.iter().filter(|&&b| b).count()
            && comp.groups.iter().flatten().all(|&j| seed[j]),
        "column groups of another seed"
    );
    let base: Vec<Dual> = x.iter().map(|&v| Dual::from_re(v)).collect();
    let mut out = vec![Dual::from_re(0.0); rows];
    let mut jac = DMatrix::zeros(rows, x.len());
    let mut val = vec![0.0; rows];
    for chunk in comp.groups.chunks(DUAL_WIDTH) {
        let mut loc = base.clone();
        for (k, g) in chunk.iter().enumerate() {
            for &j in g {
                loc[j] = loc[j].derivative(k);
            }
        }
        f(&loc, &mut out);
        for (r, o) in out.iter().enumerate() {
            val[r] = o.re;
        }
        for (k, g) in chunk.iter().enumerate() {
            for &j in g {
                for &r in &comp.reach[j] {
                    jac[(r, j)] = out[r].eps.unwrap_generic(Const::<DUAL_WIDTH>, U1)[k];
                }
            }
        }
    }
    (val, jac)
}

/// Values and Jacobian (`rows × x.len()`) of `f` at `x` by forward-mode
/// duals, [`DUAL_WIDTH`] inputs per pass, seeding only the inputs with
/// `seed[j]` set; the other columns of the Jacobian are zero.
fn dual_jac_masked(
    x: &[f64],
    seed: &[bool],
    rows: usize,
    mut f: impl FnMut(&[Dual], &mut [Dual]),
) -> (Vec<f64>, DMatrix<f64>) {
    let base: Vec<Dual> = x.iter().map(|&v| Dual::from_re(v)).collect();
    let seeded: Vec<usize> = (0..x.len()).filter(|&j| seed[j]).collect();
    let mut out = vec![Dual::from_re(0.0); rows];
    let mut jac = DMatrix::zeros(rows, x.len());
    let mut val = vec![0.0; rows];
    for chunk in seeded.chunks(DUAL_WIDTH) {
        let mut loc = base.clone();
        for (k, &j) in chunk.iter().enumerate() {
            loc[j] = loc[j].derivative(k);
        }
        f(&loc, &mut out);
        for (r, o) in out.iter().enumerate() {
            val[r] = o.re;
            let eps = o.eps.unwrap_generic(Const::<DUAL_WIDTH>, U1);
            for (k, &j) in chunk.iter().enumerate() {
                jac[(r, j)] = eps[k];
            }
        }
    }
    (val, jac)
}

impl Nlp for GaitNlp {
    fn num_variables(&self) -> usize {
        self.n
    }

    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.x_lower);
        upper.copy_from_slice(&self.x_upper);
    }

    fn initial_point(&self, x0: &mut [f64]) {
        x0.copy_from_slice(&self.x0);
    }

    fn blocks(&self) -> Vec<ConstraintBlock> {
        self.blocks.clone()
    }

    fn objective(&self, x: &[f64]) -> f64 {
        let mut buf = [0.0];
        let mut f = 0.0;
        let mut data = Data::<f64>::new(&self.robot.model);
        for ci in &self.costs {
            let loc: Vec<f64> = ci.vars.iter().map(|&v| x[v]).collect();
            ci.kernel
                .eval(&self.robot, &self.shape, &mut data, &loc, &mut buf);
            f += ci.scale * buf[0];
        }
        f
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        let mut data = Data::new(&self.robot.model);
        grad.fill(0.0);
        for ci in &self.costs {
            self.dual_jacobian(&ci.kernel, &ci.vars, x, true, &mut data, |_, j, d| {
                grad[ci.vars[j]] += ci.scale * d
            });
        }
    }

    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        let mut data = Data::<f64>::new(&self.robot.model);
        let per_node = self.shape.per_node();
        let cache: Vec<Option<Vec<f64>>> = self
            .dyn_nodes
            .iter()
            .map(|(s, contacts)| {
                node_dynamics(
                    &self.robot,
                    &self.shape,
                    &mut data,
                    &x[*s..s + per_node],
                    contacts,
                )
            })
            .collect();
        let mut ext = Vec::new();
        for inst in &self.instances {
            let rows = inst.kernel.rows(&self.robot);
            let out = &mut g[inst.row..inst.row + rows];
            ext.clear();
            let mut ok = true;
            for &d in &inst.dyn_ids {
                match &cache[d] {
                    Some(v) => ext.extend_from_slice(v),
                    None => ok = false,
                }
            }
            if !ok {
                out.fill(f64::NAN);
                continue;
            }
            let loc: Vec<f64> = inst.vars.iter().map(|&v| x[v]).collect();
            inst.kernel
                .eval_ext(&self.robot, &self.shape, &mut data, &loc, &ext, out);
        }
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac.clone()
    }

    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        let per_node = self.shape.per_node();
        let mut scratch = Scratch {
            dual: Data::new(&self.robot.model),
            derivatives: DerivativeBuffers::default(),
        };
        let cache: Vec<Option<(Vec<f64>, DMatrix<f64>)>> = self
            .dyn_nodes
            .iter()
            .map(|(s, contacts)| {
                self.node_dynamics_jacobian(
                    &mut scratch.derivatives,
                    &x[*s..s + per_node],
                    contacts,
                )
            })
            .collect();
        let comps = match self.compressions.get() {
            Some(c) => Some(c),
            None => self
                .compressions_of(&cache)
                .map(|c| self.compressions.get_or_init(|| c)),
        };
        for (i, inst) in self.instances.iter().enumerate() {
            let rows = inst.kernel.rows(&self.robot);
            let nl = inst.vars.len();
            let out = &mut values[inst.jac..inst.jac + rows * nl];
            if inst.dyn_ids.is_empty() {
                self.dual_jacobian(
                    &inst.kernel,
                    &inst.vars,
                    x,
                    true,
                    &mut scratch.dual,
                    |r, j, d| out[r * nl + j] = d,
                );
                continue;
            }
            let comp = comps.map_or(&[][..], |c| &c[i][..]);
            match self.chained_jacobian(inst, x, &cache, &mut scratch, comp) {
                Some(jac) => {
                    for r in 0..rows {
                        for j in 0..nl {
                            out[r * nl + j] = jac[(r, j)];
                        }
                    }
                }
                None => out.fill(f64::NAN),
            }
        }
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess.clone()
    }

    fn elements(&self) -> Vec<Element> {
        self.elements.clone()
    }

    fn element_objective_gradient(&self, element: usize, x: &[f64], grad_local: &mut [f64]) {
        let mut data = Data::new(&self.robot.model);
        grad_local.fill(0.0);
        for (ci, pos) in &self.element_costs[element] {
            let cost = &self.costs[*ci];
            self.dual_jacobian(&cost.kernel, &cost.vars, x, true, &mut data, |_, j, d| {
                grad_local[pos[j]] += cost.scale * d
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `[x0 x1; x2²; x3 + x0; x4]`, with x4 not seeded.
    fn f(x: &[Dual], out: &mut [Dual]) {
        out[0] = x[0] * x[1];
        out[1] = x[2] * x[2];
        out[2] = x[3] + x[0];
        out[3] = x[4];
    }

    #[test]
    fn inputs_that_reach_no_common_output_share_a_direction() {
        let seed = [true, true, true, true, false];
        let c = Compression::of(5, &seed, 4, f);
        // x0 reaches rows 0 and 2, so x1 (row 0) and x3 (row 2) cannot join
        // it; x2 (row 1) can, and x3 can join x1.
        assert_eq!(c.groups, vec![vec![0, 2], vec![1, 3]]);
        assert_eq!(c.reach[0], vec![0, 2]);
        assert!(c.reach[4].is_empty(), "an unseeded input reaches nothing");
        let x = [1.5, -2.0, 0.25, 3.0, 7.0];
        let (v0, j0) = dual_jac_masked(&x, &seed, 4, f);
        let (v1, j1) = dual_jac(&x, &seed, Some(&c), 4, f);
        assert_eq!(v0, v1);
        assert_eq!(j0, j1);
        assert_eq!(j1[(0, 1)], 1.5);
        assert_eq!(j1[(1, 2)], 0.5);
        assert_eq!(j1[(3, 4)], 0.0);
    }
}
