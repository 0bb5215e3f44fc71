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
//!
//! One unit per part, each a module: `layout` (the variables and their
//! bounds), `dynamics` (the unit quaternion, the defects and the kinematic
//! form's stance rows), `events`, `placement` (foot placement),
//! `periodic`, `paths` (lift-off forces and the path constraints of
//! [`crate::constraint`]), `period` (period and duration fractions),
//! `costs`, `structure` (sparsity, shared node dynamics, elements) and
//! `jacobian` (the constraint Jacobian). `GaitNlp::build` calls them in a
//! fixed order, which numbers the groups, blocks and variables.

mod costs;
pub use costs::CostLower;
mod dynamics;
mod events;
pub(crate) use events::impact_set;
mod hessian;
pub use hessian::HESSIAN_WIDTH;
mod jacobian;
pub mod kernel;
mod layout;
mod paths;
mod period;
mod periodic;
mod placement;
pub mod robot;
mod structure;
mod warm;

use std::sync::OnceLock;

use humanoid_dynamics::Data;
use humanoid_nlp::{ConstraintBlock, Element, Nlp};
use rayon::prelude::*;

use crate::ir::{self, ConstraintKind};
use crate::source::SrcSpan;
use jacobian::Compression;
pub use jacobian::DUAL_WIDTH;
use kernel::{Kernel, NodeShape, Target, node_dynamics};
use layout::Layout;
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
    /// The locals whose Jacobian columns are declared
    /// ([`Kernel::declared_columns`]), in order: all of them in the
    /// forward formulation.
    cols: Vec<usize>,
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
    /// Per phase, the feet the impact after it closes ([`impact_set`]).
    impact_sets: Vec<Vec<usize>>,
    /// Per instance that reads node dynamics: the column groups of its dual
    /// passes (a Hermite–Simpson defect's midpoint and rows, another
    /// kernel's one), found at the first Jacobian evaluation
    /// ([`GaitNlp::compressions_of`]); empty for the others.
    compressions: OnceLock<Vec<Vec<Compression>>>,
    /// Whether [`Nlp::hessian_values`] gives the exact Hessian.
    exact_hessian: bool,
    /// Where each instance's local Hessian goes (found at the first
    /// Hessian evaluation).
    hessian_plan: OnceLock<hessian::HessianPlan>,
}

pub(crate) struct Builder<'a> {
    p: &'a ir::Problem,
    r: &'a RobotModel,
    shape: NodeShape,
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
        let cols: Vec<usize> = kernel
            .declared_columns(self.r, &self.shape, vars.len())
            .iter()
            .enumerate()
            .filter_map(|(j, &b)| b.then_some(j))
            .collect();
        let nc = cols.len();
        self.instances.push(Instance {
            kernel,
            vars,
            row: self.m,
            jac: self.jac,
            cols,
            dyn_ids: Vec::new(),
        });
        self.m += rows;
        self.jac += rows * nc;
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
        // Variables: nodes of every phase, then durations, then placements.
        let mut layout = Layout::of(p, &robot);
        let mut b = Builder {
            p,
            r: &robot,
            shape: layout.shape,
            groups: Vec::new(),
            blocks: Vec::new(),
            instances: Vec::new(),
            m: 0,
            jac: 0,
        };
        // Rows, in this order: the groups and blocks are numbered by it.
        b.unit_quaternion(&layout);
        b.defects(&layout);
        b.events(&layout);
        b.foot_placements(&mut layout);
        let periodic_map = b.periodicity(&layout);
        let durations = layout.fixed_durations();
        let bounds_spans = b.paths(&layout, &durations);
        b.period(&layout, &durations);
        let (x_lower, x_upper) = b.variable_bounds(&layout, &bounds_spans);
        let (cost_terms, costs) = costs::costs(p, &robot, &layout)?;
        if stance_hold {
            b.stance_hold(&layout);
        }

        // Sparsity, declared once.
        let jac = structure::jacobian_pattern(&b.instances, &robot, b.jac);
        let hess =
            structure::hessian_pattern(&b.instances, &costs, layout.n, &robot, &layout.shape);
        let Builder {
            groups,
            blocks,
            mut instances,
            m,
            ..
        } = b;
        let Layout {
            shape,
            stride,
            phases,
            var_blocks,
            n,
            ..
        } = layout;
        let dyn_nodes = structure::share_node_dynamics(&mut instances, stride);
        let impact_sets = (0..phases.len())
            .map(|pi| impact_set(p, &phases, pi))
            .collect();
        let (elements, element_costs) =
            structure::partition(&phases, stride, &instances, &costs, &robot);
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
            hess,
            elements,
            dyn_nodes,
            element_costs,
            impact_sets,
            compressions: OnceLock::new(),
            exact_hessian: p
                .solver
                .hessian
                .unwrap_or(ir::Hessian::default_for(p.discretization.formulation))
                == ir::Hessian::Exact,
            hessian_plan: OnceLock::new(),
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
        self.blocks.iter().zip(&self.instances).any(|(b, inst)| {
            b.tag as usize == g
                && (!inst.dyn_ids.is_empty()
                    || matches!(
                        inst.kernel,
                        Kernel::InverseDynamics { .. } | Kernel::InverseDefect { .. }
                    ))
        })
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

    /// Fills the inverse formulation's acceleration and force variables of
    /// `x0` from its `(q, v, τ)`: each node's the contact-constrained
    /// forward dynamics there, and each Hermite–Simpson midpoint block the
    /// forward dynamics at the interval's midpoint (from the knots and
    /// their accelerations), and the impulse variables of a phase's last
    /// node before an impact the impact map there, so that an initial point built from node
    /// states meets the inverse-dynamics rows wherever the defects hold.
    /// Nothing to do in the forward formulation.
    pub fn fill_node_dynamics(&mut self) {
        let s = self.shape;
        if !s.inverse() {
            return;
        }
        let r = &self.robot;
        let mut data = Data::<f64>::new(&r.model);
        let per = s.per_node();
        let put = |x: &mut [f64], o: usize, contacts: &[usize], a: &[f64], f: &[f64]| {
            x[o..o + s.nv].copy_from_slice(a);
            let mut k = 0;
            for &ft in contacts {
                let at = o + s.na + r.force_slot(ft);
                let n = r.feet[ft].rows.len();
                x[at..at + n].copy_from_slice(&f[k..k + n]);
                k += n;
            }
        };
        let mut x = std::mem::take(&mut self.x0);
        for (pi, ph) in self.phases.iter().enumerate() {
            for k in 0..ph.nodes {
                let s0 = ph.first_var + k * per;
                let (q, v, tau) = kernel::node(&s, &x, s0);
                if let Some((a, f)) = r.dynamics(&mut data, &q, &v, &tau, &ph.contacts) {
                    put(
                        &mut x,
                        s0 + s.acc(),
                        &ph.contacts,
                        a.as_slice(),
                        f.as_slice(),
                    );
                }
            }
            if s.nm == 0 {
                continue;
            }
            let set = &self.impact_sets[pi];
            if !set.is_empty() {
                let s0 = ph.first_var + (ph.nodes - 1) * per;
                let (q, v, _) = kernel::node(&s, &x, s0);
                if let Some(imp) = r.impact(&mut data, &q, &v, set) {
                    let (vp, l) = (imp.v_plus, imp.impulses);
                    put(&mut x, s0 + s.mid(), set, vp.as_slice(), l.as_slice());
                }
            }
            let d = self.duration(pi, &x);
            for k in 0..ph.nodes.saturating_sub(1) {
                let s0 = ph.first_var + k * per;
                let (q0, v0, u0) = kernel::node(&s, &x, s0);
                let (q1, v1, u1) = kernel::node(&s, &x, s0 + per);
                let a0 =
                    nalgebra::DVector::from_column_slice(&x[s0 + s.acc()..s0 + s.acc() + s.nv]);
                let a1 = nalgebra::DVector::from_column_slice(
                    &x[s0 + per + s.acc()..s0 + per + s.acc() + s.nv],
                );
                let h = d * ph.frac(k);
                let qm = (&q0 + &q1) * 0.5 + (r.qdot(&q0, &v0) - r.qdot(&q1, &v1)) * (h / 8.0);
                let vm = (&v0 + &v1) * 0.5 + (a0 - a1) * (h / 8.0);
                let um: Vec<f64> = u0.iter().zip(&u1).map(|(a, b)| 0.5 * (a + b)).collect();
                if let Some((a, f)) = r.dynamics(&mut data, &qm, &vm, &um, &ph.contacts) {
                    put(
                        &mut x,
                        s0 + s.mid(),
                        &ph.contacts,
                        a.as_slice(),
                        f.as_slice(),
                    );
                }
            }
        }
        self.x0 = x;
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
}

/// `g` cut into each instance's rows, in the order of the instances (their
/// rows are consecutive), so that the instances can write them in parallel.
fn split_rows<'a>(
    instances: &[Instance],
    r: &RobotModel,
    mut g: &'a mut [f64],
) -> Vec<&'a mut [f64]> {
    let mut out = Vec::with_capacity(instances.len());
    for inst in instances {
        let (head, tail) = std::mem::take(&mut g).split_at_mut(inst.kernel.rows(r));
        out.push(head);
        g = tail;
    }
    out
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
        let terms: Vec<f64> = self
            .costs
            .par_iter()
            .map_init(
                || Data::<f64>::new(&self.robot.model),
                |data, ci| {
                    let mut buf = [0.0];
                    let loc: Vec<f64> = ci.vars.iter().map(|&v| x[v]).collect();
                    ci.kernel
                        .eval(&self.robot, &self.shape, data, &loc, &mut buf);
                    ci.scale * buf[0]
                },
            )
            .collect();
        // Summed in the order of the instances, whatever the threads.
        let mut f = 0.0;
        for t in terms {
            f += t;
        }
        f
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        let locals: Vec<Vec<f64>> = self
            .costs
            .par_iter()
            .map_init(
                || Data::new(&self.robot.model),
                |data, ci| {
                    let mut local = vec![0.0; ci.vars.len()];
                    self.dual_jacobian(&ci.kernel, &ci.vars, x, true, data, |_, j, d| local[j] = d);
                    local
                },
            )
            .collect();
        grad.fill(0.0);
        for (ci, local) in self.costs.iter().zip(&locals) {
            for (&v, &d) in ci.vars.iter().zip(local) {
                grad[v] += ci.scale * d;
            }
        }
    }

    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        let per_node = self.shape.per_node();
        let cache: Vec<Option<Vec<f64>>> = self
            .dyn_nodes
            .par_iter()
            .map_init(
                || Data::<f64>::new(&self.robot.model),
                |data, (s, contacts)| {
                    node_dynamics(
                        &self.robot,
                        &self.shape,
                        data,
                        &x[*s..s + per_node],
                        contacts,
                    )
                },
            )
            .collect();
        let outs = split_rows(&self.instances, &self.robot, g);
        self.instances.par_iter().zip(outs).for_each_init(
            || (Data::<f64>::new(&self.robot.model), Vec::new()),
            |(data, ext), (inst, out)| {
                ext.clear();
                for &d in &inst.dyn_ids {
                    match &cache[d] {
                        Some(v) => ext.extend_from_slice(v),
                        None => return out.fill(f64::NAN),
                    }
                }
                let loc: Vec<f64> = inst.vars.iter().map(|&v| x[v]).collect();
                inst.kernel
                    .eval_ext(&self.robot, &self.shape, data, &loc, ext, out);
            },
        );
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac.clone()
    }

    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.jacobian_values_shared(x, values);
    }

    fn has_hessian(&self) -> bool {
        self.exact_hessian
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess.clone()
    }

    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) {
        self.lagrangian_hessian(x, sigma, lambda, values);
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
