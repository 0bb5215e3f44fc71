//! The checked problem: what `check` hands to the later stages.
//!
//! Everything here is resolved (names are typed ids into the vectors of
//! [`Problem`] and [`Robot`]), in SI units (m, kg, s, rad, N, N m, V, A,
//! ohm) and consistent (every check of `compiler::check` passed). Source
//! spans live in a side table, [`Spans`], indexed like the items, so that
//! later stages can tag what they build with the spec line it came from.
//!
//! Frames: world z up, x forward, y left; a foot's sole frame is given in
//! its link frame; contact forces are in the world frame at the foot's
//! reference point `p_r` (paper Sect. 4.1).

use crate::source::SrcSpan;
use std::path::PathBuf;

/// Index into [`Robot::joints`] (all URDF joints, in URDF order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);
/// Index into [`Robot::links`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);
/// Index into [`Problem::feet`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FootId(pub usize);
/// Index into [`Gait::phases`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PhaseId(pub usize);

/// The whole checked problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The robot and its joint data.
    pub robot: Robot,
    /// Contact feet.
    pub feet: Vec<Foot>,
    /// Left/right map, if given.
    pub mirror: Option<Mirror>,
    /// Phases, events, step, period.
    pub gait: Gait,
    /// Periodicity (boundary conditions between end and start).
    pub periodic: Option<Periodic>,
    /// Path constraints and point constraints.
    pub constraints: Vec<Constraint>,
    /// Weighted cost terms (summed).
    pub costs: Vec<CostTerm>,
    /// Transcription options.
    pub discretization: Discretization,
    /// Solver options.
    pub solver: SolverOptions,
    /// Runtime configuration, if given.
    pub runtime: Option<Runtime>,
    /// Source spans of the items above.
    pub spans: Spans,
}

/// How the robot's base moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseKind {
    /// 6 DoF: x y z position and roll pitch yaw.
    Floating,
    /// 3 DoF in the x-z plane: x, z, pitch about y.
    Planar,
    /// Welded to the world.
    Fixed,
}

/// URDF joint type, as the checker saw it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Revolute (position in rad).
    Revolute,
    /// Continuous (rad, unbounded).
    Continuous,
    /// Prismatic (m).
    Prismatic,
    /// Fixed: no state.
    Fixed,
    /// Floating or planar joint inside the tree: not supported as a state.
    Other,
}

/// An interval `[lower, upper]` in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

/// Motor and gear data of one joint (paper eq. 5 and Appendix A).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motor {
    /// Armature resistance R (ohm).
    pub resistance: f64,
    /// Gear ratio G (1).
    pub gear_ratio: f64,
    /// Torque constant K (N m / A).
    pub torque_constant: f64,
    /// Supply voltage (V), if given.
    pub voltage: Option<f64>,
    /// Current limit (A), if given.
    pub current_limit: Option<f64>,
    /// Rotor inertia `J_rotor` (kg m²), if given: the dynamics carries the
    /// reflected `G² J_rotor` on the joint (the armature).
    pub rotor_inertia: Option<f64>,
}

impl Motor {
    /// The armature `G² J_rotor` (kg m²); 0 without a rotor inertia.
    pub fn armature(&self) -> f64 {
        self.rotor_inertia
            .map_or(0.0, |j| self.gear_ratio * self.gear_ratio * j)
    }
}

/// One URDF joint with the spec's data merged in.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Type.
    pub kind: JointKind,
    /// Parent link.
    pub parent: LinkId,
    /// Child link.
    pub child: LinkId,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// `Some(value)` when the spec holds the joint fixed (rad or m).
    pub held: Option<f64>,
    /// Position bounds: URDF limits, replaced by spec overrides.
    pub position: Option<Bounds>,
    /// Velocity bounds (rad/s or m/s).
    pub velocity: Option<Bounds>,
    /// Torque or force bounds (N m or N).
    pub torque: Option<Bounds>,
    /// Motor data, if given.
    pub motor: Option<Motor>,
    /// The `joint` block's `armature` (kg m², reflected at the joint), if
    /// given.
    pub armature: Option<f64>,
    /// The armature `G² J_rotor` (kg m²) of the URDF's transmission of this
    /// joint, where it gives a rotor inertia.
    pub urdf_armature: Option<f64>,
}

impl Joint {
    /// The inertia the drive adds on the joint (kg m²): the `joint`
    /// block's `armature` if given, else the motor's `G² J_rotor` if it
    /// gives a rotor inertia, else the URDF transmission's, else 0.
    pub fn armature(&self) -> f64 {
        self.armature
            .or(self
                .motor
                .filter(|m| m.rotor_inertia.is_some())
                .map(|m| m.armature()))
            .or(self.urdf_armature)
            .unwrap_or(0.0)
    }

    /// True for a joint that is a state of the problem (moves, not held).
    pub fn is_free(&self) -> bool {
        matches!(
            self.kind,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
        ) && self.held.is_none()
    }
}

/// The robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Name in the spec.
    pub name: String,
    /// URDF file, resolved relative to the spec file that names it.
    pub urdf: PathBuf,
    /// Base kind.
    pub base: BaseKind,
    /// Link names in URDF order.
    pub links: Vec<String>,
    /// All URDF joints in URDF order.
    pub joints: Vec<Joint>,
}

impl Robot {
    /// Joints that are states (actuated and not held), in URDF order.
    pub fn free_joints(&self) -> impl Iterator<Item = (JointId, &Joint)> {
        self.joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.is_free())
            .map(|(i, j)| (JointId(i), j))
    }

    /// The joint of URDF name `name`, with its index.
    pub fn joint_named(&self, name: &str) -> Option<(JointId, &Joint)> {
        self.joints
            .iter()
            .enumerate()
            .find(|(_, j)| j.name == name)
            .map(|(i, j)| (JointId(i), j))
    }
}

/// Contact geometry of a foot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FootShape {
    /// Flat rectangular sole: 6-D contact.
    Sole {
        /// Length along the sole's x axis (m), l_x.
        length: f64,
        /// Width along the sole's y axis (m), l_y.
        width: f64,
        /// Sole frame origin in the link frame (m).
        offset: [f64; 3],
        /// Reference point p_r in the sole frame, x and y (m).
        reference: [f64; 2],
    },
    /// Point contact: 3-D force, no moment.
    Point {
        /// Contact point in the link frame (m).
        offset: [f64; 3],
    },
}

impl FootShape {
    /// The contact point in the link frame: a sole's reference point
    /// (its frame origin plus `p_r`, the point the wrenches are taken
    /// about; the lowering's sole rows centre the sole on its frame
    /// origin), or the point foot's offset.
    pub fn contact_point(&self) -> [f64; 3] {
        match *self {
            FootShape::Sole {
                offset, reference, ..
            } => [
                offset[0] + reference[0],
                offset[1] + reference[1],
                offset[2],
            ],
            FootShape::Point { offset } => offset,
        }
    }
}

/// A named foot.
#[derive(Debug, Clone, PartialEq)]
pub struct Foot {
    /// Name in the spec (`left`).
    pub name: String,
    /// The link the sole is attached to.
    pub link: LinkId,
    /// Geometry.
    pub shape: FootShape,
    /// Translational friction coefficient mu_t.
    pub mu_t: f64,
    /// Torsional friction coefficient mu_d (soles only).
    pub mu_d: Option<f64>,
    /// Hip link for the leg-reach constraint, if given.
    pub hip: Option<LinkId>,
}

/// Sign of a mirrored state: `q_mirror = sign * q`.
pub type Sign = f64;

/// The left/right mirror map (an involution).
#[derive(Debug, Clone, PartialEq)]
pub struct Mirror {
    /// Joint map: `(a, b, sign)` means `q_b <- sign * q_a`; contains both
    /// directions of each pair and `(a, a, s)` for self-mapped joints.
    pub joints: Vec<(JointId, JointId, Sign)>,
    /// Foot pairs, both directions.
    pub feet: Vec<(FootId, FootId)>,
    /// Signs of rotational quantities about world x, y, z (paper: -1, 1, -1).
    pub rotational: [Sign; 3],
    /// Signs of linear quantities along world x, y, z (paper: 1, -1, 1).
    pub linear: [Sign; 3],
}

impl Mirror {
    /// The image of a joint.
    pub fn joint(&self, j: JointId) -> Option<(JointId, Sign)> {
        self.joints.iter().find(|m| m.0 == j).map(|m| (m.1, m.2))
    }
    /// The image of a foot (a foot not in a pair maps to itself).
    pub fn foot(&self, f: FootId) -> FootId {
        self.feet.iter().find(|m| m.0 == f).map_or(f, |m| m.1)
    }
}

/// How long a phase lasts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Duration {
    /// Fixed (s).
    Fixed(f64),
    /// Free within bounds (s).
    Between(f64, f64),
    /// A fraction of the period, within bounds (1 = 100 %).
    FractionOfPeriod(f64, f64),
}

/// One phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// Name in the spec.
    pub name: String,
    /// Feet in contact, sorted.
    pub contacts: Vec<FootId>,
    /// Grid nodes (>= 2).
    pub nodes: usize,
    /// Node times as fractions of the phase duration, `nodes` of them,
    /// increasing from 0 to 1; `None` spaces the nodes evenly. The spec
    /// always gives an even grid; the adaptive mesh refinement
    /// ([`crate::solve::run::solve_problem`]) sets this.
    pub mesh: Option<Vec<f64>>,
    /// Duration.
    pub duration: Duration,
}

impl Phase {
    /// Node times as fractions of the phase duration (see [`Phase::mesh`]).
    pub fn node_fractions(&self) -> Vec<f64> {
        match &self.mesh {
            Some(m) if m.len() == self.nodes => m.clone(),
            _ => uniform_mesh(self.nodes),
        }
    }
}

/// `n` evenly spaced fractions from 0 to 1 (`[0]` for a single node).
pub fn uniform_mesh(n: usize) -> Vec<f64> {
    let intervals = n.saturating_sub(1).max(1) as f64;
    (0..n).map(|k| k as f64 / intervals).collect()
}

/// What happens at a phase boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// The foot touches down with an inelastic impact (velocity jump by the
    /// collision dynamics, paper Sect. 3.1 item 4).
    Touchdown {
        /// Which foot.
        foot: FootId,
        /// True for an inelastic impact (the only model offered).
        inelastic: bool,
    },
    /// The foot lifts off.
    Liftoff {
        /// Which foot.
        foot: FootId,
        /// Impose f_c = 0 on that foot at the end of the phase before.
        zero_force: bool,
    },
}

/// An event after a phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// The phase it ends (the last phase's events end the half-stride).
    pub after: PhaseId,
    /// What.
    pub kind: EventKind,
}

/// Period: fixed, bounded or free (sum of the phase durations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Period {
    /// Not given.
    Free,
    /// Fixed (s).
    Fixed(f64),
    /// Bounds (s).
    Between(f64, f64),
}

/// The gait: step, period, phases in order and events.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// Step length s (m): distance travelled over the half-stride.
    pub step: f64,
    /// Period of the half-stride.
    pub period: Period,
    /// Phases in order.
    pub phases: Vec<Phase>,
    /// Events, in order.
    pub events: Vec<Event>,
}

impl Gait {
    /// Total number of grid nodes.
    pub fn nodes(&self) -> usize {
        self.phases.iter().map(|p| p.nodes).sum()
    }

    /// Each phase's nominal duration (s): a fixed one, the middle of a
    /// range, or the middle of a share of the period (the middle of the
    /// period's range; 1 s when the period is free).
    pub fn nominal_durations(&self) -> Vec<f64> {
        let period = match self.period {
            Period::Fixed(t) => t,
            Period::Between(lo, hi) => 0.5 * (lo + hi),
            Period::Free => 1.0,
        };
        self.phases
            .iter()
            .map(|ph| match ph.duration {
                Duration::Fixed(d) => d,
                Duration::Between(a, b) => 0.5 * (a + b),
                Duration::FractionOfPeriod(a, b) => 0.5 * (a + b) * period,
            })
            .collect()
    }
}

/// Which quantities the periodicity map constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PeriodicApply {
    /// Joint and base positions.
    pub positions: bool,
    /// Joint and base velocities.
    pub velocities: bool,
    /// Contact forces (paper Sect. 3.1 item 2).
    pub forces: bool,
    /// Joint torques (the motors' torques do not jump where the next half
    /// stride begins).
    pub torques: bool,
}

/// Periodicity: state at the end = map(state at the start) + offset.
#[derive(Debug, Clone, PartialEq)]
pub struct Periodic {
    /// Apply the mirror map (leg swap); otherwise identity.
    pub mirror: bool,
    /// Offset added to the base position (m), world x y z.
    pub offset: [f64; 3],
    /// What is constrained.
    pub apply: PeriodicApply,
}

/// A time profile `f(t)`, in SI, evaluated per phase.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A constant.
    Const(f64),
    /// Time since the start of the phase (s).
    Time,
    /// Duration of a phase (s).
    Duration(PhaseId),
    /// `a + b`.
    Add(Box<Expr>, Box<Expr>),
    /// `a - b`.
    Sub(Box<Expr>, Box<Expr>),
    /// `a * b`.
    Mul(Box<Expr>, Box<Expr>),
    /// `a / b`.
    Div(Box<Expr>, Box<Expr>),
    /// `a ^ b`.
    Pow(Box<Expr>, Box<Expr>),
    /// `-a`.
    Neg(Box<Expr>),
    /// `sin a`.
    Sin(Box<Expr>),
    /// `cos a`.
    Cos(Box<Expr>),
    /// `sqrt a`.
    Sqrt(Box<Expr>),
    /// `abs a`.
    Abs(Box<Expr>),
}

impl Expr {
    /// Value at time `t` (s) given each phase's duration (s, by [`PhaseId`]).
    pub fn eval(&self, t: f64, durations: &[f64]) -> f64 {
        let e = |x: &Expr| x.eval(t, durations);
        match self {
            Expr::Const(c) => *c,
            Expr::Time => t,
            Expr::Duration(p) => durations.get(p.0).copied().unwrap_or(f64::NAN),
            Expr::Add(a, b) => e(a) + e(b),
            Expr::Sub(a, b) => e(a) - e(b),
            Expr::Mul(a, b) => e(a) * e(b),
            Expr::Div(a, b) => e(a) / e(b),
            Expr::Pow(a, b) => e(a).powf(e(b)),
            Expr::Neg(a) => -e(a),
            Expr::Sin(a) => e(a).sin(),
            Expr::Cos(a) => e(a).cos(),
            Expr::Sqrt(a) => e(a).sqrt(),
            Expr::Abs(a) => e(a).abs(),
        }
    }
}

/// Joint quantities a `bounds` constraint applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BoundSet {
    /// L_q <= q <= U_q.
    pub position: bool,
    /// Velocity bounds.
    pub velocity: bool,
    /// L_u <= u <= U_u.
    pub torque: bool,
}

pub use crate::constraint::ConstraintKind;

/// A constraint with the phases it applies to.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Name in the spec.
    pub name: String,
    /// Phases, in gait order.
    pub phases: Vec<PhaseId>,
    /// What.
    pub kind: ConstraintKind,
}

pub use crate::cost::CostKind;

/// One weighted term of the cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostTerm {
    /// Which term.
    pub kind: CostKind,
    /// Weight (>= 0).
    pub weight: f64,
    /// Divide by the step length s (eq. 5's 1/s).
    pub per_step: bool,
}

/// Collocation scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// Hermite-Simpson (default).
    HermiteSimpson,
    /// Trapezoidal.
    Trapezoidal,
}

/// How the dynamics enters the NLP (`docs/transcription.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Formulation {
    /// Contact-constrained forward dynamics: a node is `[q; v; τ]`, the
    /// accelerations and contact wrenches are functions of it (default).
    #[default]
    Forward,
    /// Inverse dynamics: the accelerations and the contact wrenches are
    /// node variables, held by `RNEA(q, v, a) − Sᵀτ − J_cᵀ f = 0` and
    /// `J_c a + J̇_c v = 0`.
    Inverse,
}

/// Transcription options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discretization {
    /// Scheme.
    pub scheme: Scheme,
    /// Forward or inverse dynamics.
    pub formulation: Formulation,
    /// Successive-refinement passes: the problem is solved first on grids
    /// with the node counts halved this many times, each solution the next
    /// grid's guess, up to the spec's grid.
    pub refine: usize,
    /// Adaptive mesh refinement: after the solve on the spec's grid,
    /// intervals whose 1 kHz verification (dynamics defects and path
    /// violations, each in its own SI unit) exceeds this are split and the
    /// problem is solved again, until every interval holds it, the node
    /// budget is spent or the rounds run out. `None`: the spec's grid is
    /// final.
    pub mesh_tolerance: Option<f64>,
    /// Most nodes (all phases) the adaptive refinement may use.
    pub max_nodes: Option<usize>,
}

/// NLP backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// SQP with Clarabel QP subproblems (experimental: it does not yet
    /// converge on the collocation NLPs).
    Sqp,
    /// IPOPT (the `ipopt` feature, on by default).
    Ipopt,
}

impl Backend {
    /// The backend of a spec that names none: IPOPT in a build that has
    /// it (it solves every shipped spec), else the SQP.
    pub const DEFAULT: Backend = if cfg!(feature = "ipopt") {
        Backend::Ipopt
    } else {
        Backend::Sqp
    };
}

/// The Hessian of the Lagrangian a solve uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hessian {
    /// The exact Hessian, by hyper-dual numbers over every kernel.
    Exact,
    /// The solver's quasi-Newton model (IPOPT's limited-memory BFGS, the
    /// SQP's partitioned SR1).
    Lbfgs,
}

impl Hessian {
    /// The Hessian of a spec that names none: exact in the inverse
    /// formulation (its second derivatives are those of RNEA and the
    /// contact terms), the quasi-Newton model in the forward one (second
    /// derivatives through the contact-constrained forward dynamics cost
    /// far more than the iterations they save).
    pub fn default_for(formulation: Formulation) -> Hessian {
        match formulation {
            Formulation::Inverse => Hessian::Exact,
            Formulation::Forward => Hessian::Lbfgs,
        }
    }
}

/// Initial guess.
#[derive(Debug, Clone, PartialEq)]
pub enum InitialGuess {
    /// Leg inverse-kinematics heuristic (paper Sect. 4.3).
    Ik,
    /// A solution file, resolved relative to the spec.
    File(PathBuf),
}

/// Solver options.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    /// Backend.
    pub backend: Backend,
    /// Optimality/feasibility tolerance.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Initial guess.
    pub initial_guess: InitialGuess,
    /// The Hessian of the Lagrangian (`hessian exact | lbfgs`); `None`:
    /// [`Hessian::default_for`] the formulation.
    pub hessian: Option<Hessian>,
}

/// PD gains of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains {
    /// The joint.
    pub joint: JointId,
    /// Proportional gain (N m / rad or N / m).
    pub kp: f64,
    /// Derivative gain (N m s / rad or N s / m).
    pub kd: f64,
}

/// The point a Jacobi-compensation task moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaskPoint {
    /// A point on a link, in the link frame (m).
    Link(LinkId, [f64; 3]),
    /// The centre of mass.
    Com,
}

/// A Jacobi compensation task (paper Sect. 5): p_c_dot = K Delta p_c.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// Name in the spec.
    pub name: String,
    /// Which point.
    pub point: TaskPoint,
    /// World axes compensated: 0 = x, 1 = y, 2 = z.
    pub directions: Vec<usize>,
    /// Gain matrix K (1/s), row-major, directions x directions, positive
    /// definite.
    pub gain: Vec<f64>,
}

/// A heuristic compensation trajectory: keyframes of Delta p_c (m) over time.
#[derive(Debug, Clone, PartialEq)]
pub struct Compensation {
    /// Index into [`Runtime::tasks`].
    pub task: usize,
    /// `(t, Delta p_c)` with strictly increasing t (s), one entry per task
    /// direction.
    pub keyframes: Vec<(f64, Vec<f64>)>,
}

/// Runtime configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Runtime {
    /// Control rate (Hz).
    pub rate: f64,
    /// PD gains per joint.
    pub pd: Vec<PdGains>,
    /// Jacobi compensation tasks.
    pub tasks: Vec<Task>,
    /// Heuristic compensation trajectories.
    pub compensation: Vec<Compensation>,
    /// Teach-in file, resolved relative to the spec.
    pub teach_in: Option<PathBuf>,
    /// What indexes the references at run time.
    pub tracking: Tracking,
    /// Feedback on top of the PD loops.
    pub balance: Balance,
}

/// The `runtime` block's balance lines (`docs/runtime.md`, "Balance").
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Balance {
    /// `feedforward torque`: the plan's joint torques added to the PD.
    pub feedforward: bool,
    /// `foot_placement [FORWARD, LATERAL]`: gains (s).
    pub foot_placement: Option<[f64; 2]>,
    /// `torso { kp; kd }`: gains (rad/rad, s).
    pub torso: Option<[f64; 2]>,
}

/// The `runtime` block's `tracking`: time (the default) or a phase
/// variable of the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tracking {
    /// Stride time.
    #[default]
    Time,
    /// `tracking phase hip_forward`: the root's forward position relative
    /// to the stance foot.
    HipForward,
}

/// Spans of the items of a [`Problem`], indexed like them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spans {
    /// The robot block.
    pub robot: Option<SrcSpan>,
    /// The `urdf` entry.
    pub urdf: Option<SrcSpan>,
    /// Per joint: the spec entries that gave it held value, bounds or motor.
    pub joints: Vec<Vec<SrcSpan>>,
    /// Per foot block.
    pub feet: Vec<SrcSpan>,
    /// The mirror block.
    pub mirror: Option<SrcSpan>,
    /// The gait block.
    pub gait: Option<SrcSpan>,
    /// The gait's `step` entry.
    pub step: Option<SrcSpan>,
    /// Per phase block.
    pub phases: Vec<SrcSpan>,
    /// Per event entry.
    pub events: Vec<SrcSpan>,
    /// The periodic block.
    pub periodic: Option<SrcSpan>,
    /// Per constraint block.
    pub constraints: Vec<SrcSpan>,
    /// Per cost term entry.
    pub costs: Vec<SrcSpan>,
}
