//! The sparse NLP interface shared by every backend.
//!
//! A problem is
//!
//! ```text
//!   minimise    f(x)                      x ∈ Rⁿ
//!   subject to  x_L ≤ x ≤ x_U             (variable bounds, ±∞ for none)
//!               g_B(x) ∈ K_B              for every constraint block B
//! ```
//!
//! where the constraint vector `g(x) ∈ Rᵐ` is the concatenation of the blocks
//! in the order [`Nlp::blocks`] returns them, and each block's set `K_B` is
//!
//! * [`BlockKind::Equality`]: `g_B(x) = rhs`;
//! * [`BlockKind::Inequality`]: `lower ≤ g_B(x) ≤ upper`, either side may be
//!   infinite (`f64::INFINITY`/`f64::NEG_INFINITY`); infinite sides carry no
//!   constraint and are dropped by the solvers (never passed to a QP);
//! * [`BlockKind::SecondOrderCone`]: `‖(g_1, …, g_{k-1})‖₂ ≤ g_0` for a block
//!   of `k ≥ 1` rows (the friction cone with `g_0 = μ f_n`).
//!
//! Structure (dimensions, blocks, sparsity patterns) is declared once;
//! values are written many times into buffers the solver preallocates.
//!
//! Sign conventions (shared by the Hessian callback and by [`Solution`]):
//! the Lagrangian is `L(x, λ, z) = σ f(x) + λᵀ g(x) + zᵀ x`, so at a KKT
//! point `∇f(x) + J(x)ᵀ λ + z = 0` with
//!
//! * `λ_i ≤ 0` where an inequality row is at its lower side, `λ_i ≥ 0` at its
//!   upper side, `λ_i` free for equality rows;
//! * `−λ_B ∈ K_B` (the cone is self-dual) for a second-order-cone block;
//! * `z_j ≤ 0` where `x_j` is at its lower bound, `z_j ≥ 0` at its upper
//!   bound, `z_j = 0` where it is free.

use std::fmt;
use std::io::Write;
use std::sync::{Arc, Mutex};

/// What a constraint block constrains its rows to.
#[derive(Clone, Debug, PartialEq)]
pub enum BlockKind {
    /// `g_B(x) = rhs`; `rhs.len()` is the number of rows of the block.
    Equality {
        /// Right-hand side, one entry per row.
        rhs: Vec<f64>,
    },
    /// `lower ≤ g_B(x) ≤ upper` row by row; `lower.len() == upper.len()` is
    /// the number of rows. Use `f64::NEG_INFINITY` / `f64::INFINITY` for an
    /// absent side (the row is one-sided). `lower == upper` is allowed and
    /// treated as an equality row.
    Inequality {
        /// Lower sides, one per row (`-∞` for none).
        lower: Vec<f64>,
        /// Upper sides, one per row (`+∞` for none).
        upper: Vec<f64>,
    },
    /// `‖(g_1, …, g_{dim-1})‖₂ ≤ g_0` over the block's `dim` rows, the first
    /// row being the cone's axis `g_0`.
    SecondOrderCone {
        /// Number of rows `k ≥ 1` of the block (cone dimension).
        dim: usize,
    },
}

impl BlockKind {
    /// Number of constraint rows of a block of this kind.
    pub fn rows(&self) -> usize {
        match self {
            BlockKind::Equality { rhs } => rhs.len(),
            BlockKind::Inequality { lower, .. } => lower.len(),
            BlockKind::SecondOrderCone { dim } => *dim,
        }
    }
}

/// One named block of constraint rows.
///
/// `name` is for humans (logs, reports); `tag` is an opaque number the caller
/// chooses (e.g. an index into its own table of source spans) and gets back
/// in [`BlockViolation`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintBlock {
    /// Human-readable name, e.g. `"dynamics[3]"`.
    pub name: String,
    /// Caller-defined tag, reported back unchanged.
    pub tag: u32,
    /// The set the block's rows are constrained to.
    pub kind: BlockKind,
}

impl ConstraintBlock {
    /// An equality block `g_B(x) = rhs`.
    pub fn equality(name: impl Into<String>, tag: u32, rhs: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            tag,
            kind: BlockKind::Equality { rhs },
        }
    }

    /// An equality block `g_B(x) = 0` with `rows` rows.
    pub fn zero(name: impl Into<String>, tag: u32, rows: usize) -> Self {
        Self::equality(name, tag, vec![0.0; rows])
    }

    /// An inequality block `lower ≤ g_B(x) ≤ upper` (same lengths).
    pub fn inequality(name: impl Into<String>, tag: u32, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            tag,
            kind: BlockKind::Inequality { lower, upper },
        }
    }

    /// A second-order-cone block over `dim` rows: `‖g_{1..dim}‖ ≤ g_0`.
    pub fn cone(name: impl Into<String>, tag: u32, dim: usize) -> Self {
        Self {
            name: name.into(),
            tag,
            kind: BlockKind::SecondOrderCone { dim },
        }
    }

    /// Number of rows of the block.
    pub fn rows(&self) -> usize {
        self.kind.rows()
    }
}

/// A smooth, sparse nonlinear program (see the module documentation for the
/// problem form and sign conventions).
///
/// Structure methods (`num_variables`, `blocks`, `jacobian_structure`,
/// `hessian_structure`) are called once per solve and must not change
/// between calls. Value methods write into caller-owned buffers of the
/// declared lengths and must not allocate on the hot path if it can be
/// avoided. An evaluation that fails (e.g. outside the function's domain)
/// writes a non-finite value; solvers treat that as a rejected trial point.
///
/// The trait is object safe: solvers take `&dyn Nlp`.
pub trait Nlp {
    /// Number of variables `n`.
    fn num_variables(&self) -> usize;

    /// Variable bounds: writes `lower[j] ≤ x_j ≤ upper[j]` for `j < n`
    /// (both slices of length `n`); `±f64::INFINITY` for an absent bound.
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]);

    /// Initial point: writes `x0` (length `n`).
    fn initial_point(&self, x0: &mut [f64]);

    /// Constraint blocks, in row order. Their row counts sum to `m`, the
    /// length of `g(x)`. An unconstrained problem returns an empty vector.
    fn blocks(&self) -> Vec<ConstraintBlock>;

    /// Objective value `f(x)`; `x` has length `n`.
    fn objective(&self, x: &[f64]) -> f64;

    /// Objective gradient `∇f(x)` into `grad` (length `n`).
    fn gradient(&self, x: &[f64], grad: &mut [f64]);

    /// Constraint values `g(x)` into `g` (length `m`, blocks concatenated).
    fn constraints(&self, x: &[f64], g: &mut [f64]);

    /// Sparsity of the constraint Jacobian `J = ∂g/∂x` (`m × n`): the
    /// `(row, col)` position of every structurally nonzero entry, in the
    /// order [`Nlp::jacobian_values`] writes them. Duplicates are summed.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;

    /// Jacobian values at `x`, one per entry of `jacobian_structure`, in
    /// the same order.
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]);

    /// Whether [`Nlp::hessian_values`] provides the exact Lagrangian
    /// Hessian. When `false` solvers use a quasi-Newton approximation.
    fn has_hessian(&self) -> bool {
        false
    }

    /// Sparsity of the Lagrangian Hessian `∇²ₓₓL` (`n × n`), LOWER triangle
    /// only (`row ≥ col`), in the order [`Nlp::hessian_values`] writes
    /// them; duplicates are summed. A problem without an exact Hessian may
    /// still declare the pattern: quasi-Newton solvers then keep its
    /// block structure instead of assuming a dense Hessian.
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }

    /// Lower-triangle values of `σ ∇²f(x) + Σᵢ λᵢ ∇²gᵢ(x)`, one per entry
    /// of `hessian_structure`. `lambda` has length `m` and follows the
    /// module's sign convention. Only called when `has_hessian()` is true.
    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) {
        let _ = (x, sigma, lambda);
        values.fill(0.0);
    }

    /// Partial separability of the Lagrangian, for partitioned
    /// quasi-Newton models (Griewank & Toint). Empty (the default) means
    /// unknown. A non-empty list declares
    ///
    /// ```text
    ///   L(x, λ) = Σ_e [ f_e(x_e) + Σ_{r ∈ rows_e} λ_r g_r(x_e) ] + (terms linear in x)
    /// ```
    ///
    /// where `x_e = x[vars_e]`, so that `∇²ₓₓL = Σ_e P_eᵀ ∇²L_e P_e` with
    /// `P_e` the `|vars_e| × n` selection of `vars_e`. Contract:
    ///
    /// * every constraint row `r < m` whose values are nonlinear in `x`
    ///   belongs to exactly one element (`rows_e`); a row no element lists
    ///   must be affine in `x`. A row may not be listed twice.
    /// * the Jacobian entries `(r, j)` of a listed row with `j ∉ vars_e`
    ///   must be constant (the row is affine in those variables);
    /// * `f(x) = Σ_{e: objective_e} f_e(x_e) + (affine in x)`; the parts
    ///   `f_e` are reported by [`Nlp::element_objective_gradient`];
    /// * `vars_e` are indices `< n`, in any order; a repeated index is
    ///   allowed (its gradient entries are summed).
    ///
    /// Elements overlap freely (two collocation intervals share their knot
    /// variables); the model's Hessian pattern is the union of the
    /// `vars_e × vars_e` blocks. Called once per solve, like the other
    /// structure methods.
    fn elements(&self) -> Vec<Element> {
        Vec::new()
    }

    /// Gradient of the objective part `f_e` of element `element` (an index
    /// into [`Nlp::elements`], only called for elements with `objective`
    /// set) at `x` (the full point, length `n`), with respect to that
    /// element's variables: `grad_local[k] = ∂f_e/∂x_{vars_e[k]}`
    /// (length `vars_e.len()`), unscaled (the solver applies its own
    /// objective scaling). The default writes zeros (an affine part).
    fn element_objective_gradient(&self, element: usize, x: &[f64], grad_local: &mut [f64]) {
        let _ = (element, x);
        grad_local.fill(0.0);
    }
}

/// One element of a partially separable Lagrangian (see
/// [`Nlp::elements`]): the variables it depends on, the constraint rows it
/// owns, and whether it carries a part of the objective.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Element {
    /// Global variable indices `x_e` (each `< n`) the element's objective
    /// part and rows depend on; their order is the order of the local
    /// gradient in [`Nlp::element_objective_gradient`].
    pub vars: Vec<usize>,
    /// Global constraint rows (each `< m`, indices into `g`) owned by the
    /// element; each row is owned by at most one element.
    pub rows: Vec<usize>,
    /// Whether the element carries an objective part `f_e(x_e)`.
    pub objective: bool,
}

impl Element {
    /// An element owning constraint rows `rows` over `vars`, without an
    /// objective part.
    pub fn constraint(vars: Vec<usize>, rows: impl IntoIterator<Item = usize>) -> Self {
        Self {
            vars,
            rows: rows.into_iter().collect(),
            objective: false,
        }
    }

    /// An objective-only element over `vars`.
    pub fn objective(vars: Vec<usize>) -> Self {
        Self {
            vars,
            rows: Vec::new(),
            objective: true,
        }
    }
}

/// How a solve ended. Never an `Err`, never a panic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum SolveStatus {
    /// Scaled KKT conditions met to `Options::tolerance`.
    Optimal,
    /// Scaled KKT conditions met to `Options::acceptable_tolerance` only.
    Acceptable,
    /// The constraints (with the bounds) are locally infeasible: a
    /// stationary point of the constraint violation that is not feasible.
    Infeasible,
    /// The objective decreases without bound on the feasible set.
    Unbounded,
    /// `Options::max_iterations` reached.
    MaxIterations,
    /// The line search could not make progress (step below its minimum).
    LineSearchFailed,
    /// The subproblem solver failed or function values were not finite.
    NumericalError,
    /// `Options::time_limit` reached.
    TimeLimit,
    /// `Options::interrupt` was set (the user stopped the solve).
    Interrupted,
}

impl SolveStatus {
    /// `true` for `Optimal` and `Acceptable`.
    pub fn is_success(self) -> bool {
        matches!(self, SolveStatus::Optimal | SolveStatus::Acceptable)
    }
}

impl fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            SolveStatus::Optimal => "optimal",
            SolveStatus::Acceptable => "acceptable",
            SolveStatus::Infeasible => "infeasible",
            SolveStatus::Unbounded => "unbounded",
            SolveStatus::MaxIterations => "maximum iterations",
            SolveStatus::LineSearchFailed => "line search failed",
            SolveStatus::NumericalError => "numerical error",
            SolveStatus::TimeLimit => "time limit",
            SolveStatus::Interrupted => "interrupted",
        };
        f.write_str(s)
    }
}

/// Unscaled KKT residuals at the returned point (infinity norms).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KktResiduals {
    /// Largest constraint or bound violation.
    pub primal: f64,
    /// `‖∇f + Jᵀλ + z‖∞`.
    pub dual: f64,
    /// Largest complementarity product `|λ_i · (distance of row i to its
    /// active side)|` over inequality rows, cones and bounds.
    pub complementarity: f64,
}

/// Largest violation of one constraint block at the returned point.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockViolation {
    /// The block's name.
    pub name: String,
    /// The block's tag.
    pub tag: u32,
    /// Largest violation over the block's rows (≥ 0; for a cone,
    /// `max(0, ‖g_{1..}‖ − g_0)`).
    pub max_violation: f64,
    /// Row within the block (0-based) where it occurs.
    pub row: usize,
}

/// Result of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// How the solve ended.
    pub status: SolveStatus,
    /// Final point (length `n`).
    pub x: Vec<f64>,
    /// `f(x)` at the final point.
    pub objective: f64,
    /// Constraint values `g(x)` at the final point (length `m`).
    pub constraints: Vec<f64>,
    /// Multipliers `λ` of the constraint rows (length `m`, module sign
    /// convention).
    pub constraint_multipliers: Vec<f64>,
    /// Multipliers `z` of the variable bounds (length `n`, module sign
    /// convention).
    pub bound_multipliers: Vec<f64>,
    /// Major (outer) iterations taken.
    pub iterations: usize,
    /// Unscaled KKT residuals at `x`.
    pub kkt: KktResiduals,
    /// Largest violation per block, in block order.
    pub block_violations: Vec<BlockViolation>,
    /// Wall-clock time of the solve in seconds.
    pub solve_time: f64,
}

impl Solution {
    /// Largest violation over all blocks (0 without blocks).
    pub fn max_block_violation(&self) -> f64 {
        worst_violation(&self.block_violations, 0.0)
    }
}

/// The largest of `floor` and the blocks' violations.
pub(crate) fn worst_violation(violations: &[BlockViolation], floor: f64) -> f64 {
    violations
        .iter()
        .map(|b| b.max_violation)
        .fold(floor, f64::max)
}

/// Shared, thread-safe sink for the iteration log.
pub type LogSink = Arc<Mutex<dyn Write + Send>>;

/// Hessian choice for solvers that support more than one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HessianMode {
    /// Exact Hessian if the problem has one, else quasi-Newton (as
    /// `QuasiNewton`).
    #[default]
    Auto,
    /// Always the exact Hessian (falls back to quasi-Newton if absent).
    Exact,
    /// Always the (structured) quasi-Newton approximation. The SQP uses
    /// the partitioned SR1 model ([`crate::quasi_newton`]) when the
    /// problem declares [`Nlp::elements`], else a damped BFGS per connected
    /// component of the declared Hessian pattern; IPOPT uses its own
    /// limited-memory BFGS.
    QuasiNewton,
    /// The partitioned SR1 model over [`Nlp::elements`] (one small dense
    /// matrix per element function, see [`crate::quasi_newton`]) for every
    /// backend, even when an exact Hessian exists (for IPOPT, supplied
    /// through its Hessian callback); falls back to `QuasiNewton` when the
    /// problem declares no elements.
    Partitioned,
}

/// Solver options common to every backend.
#[derive(Clone)]
pub struct Options {
    /// Tolerance on the scaled KKT conditions for `Optimal` (default 1e-8).
    pub tolerance: f64,
    /// Tolerance for `Acceptable` when the solver stalls (default 1e-6).
    pub acceptable_tolerance: f64,
    /// Absolute tolerance on the unscaled constraint violation (default
    /// 1e-8).
    pub constraint_tolerance: f64,
    /// Maximum number of major iterations (default 500).
    pub max_iterations: usize,
    /// Wall-clock limit in seconds (default: none).
    pub time_limit: Option<f64>,
    /// Hessian choice (default `Auto`).
    pub hessian: HessianMode,
    /// Iteration log destination; `None` (the default) is silent.
    pub log: Option<LogSink>,
    /// A flag that stops the solve at its next iteration when set, with
    /// [`SolveStatus::Interrupted`] (e.g. from a Ctrl-C handler; default:
    /// none).
    pub interrupt: Option<Arc<std::sync::atomic::AtomicBool>>,
    /// Multipliers to start from along with [`Nlp::initial_point`], for a
    /// solve that continues an earlier one (default: none). Only the IPOPT
    /// backend uses them; see [`WarmStart`].
    pub warm_start: Option<WarmStart>,
}

/// Multiplier estimates for the initial point, in the sign convention of
/// [`Solution::constraint_multipliers`] and [`Solution::bound_multipliers`]
/// (lengths `m` and `n`), e.g. a solution's multipliers carried over to a
/// refined grid. A backend ignores a warm start whose lengths do not match
/// the problem.
#[derive(Clone, Debug, PartialEq)]
pub struct WarmStart {
    /// One per constraint row.
    pub constraint_multipliers: Vec<f64>,
    /// One per variable: `z = z_U − z_L`.
    pub bound_multipliers: Vec<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            tolerance: 1e-8,
            acceptable_tolerance: 1e-6,
            constraint_tolerance: 1e-8,
            max_iterations: 500,
            time_limit: None,
            hessian: HessianMode::Auto,
            log: None,
            interrupt: None,
            warm_start: None,
        }
    }
}

impl Options {
    /// Whether [`Options::interrupt`] is set.
    pub fn interrupted(&self) -> bool {
        self.interrupt
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
    }
}

impl Options {
    /// Options that log to standard output.
    pub fn verbose() -> Self {
        Self {
            log: Some(Arc::new(Mutex::new(std::io::stdout()))),
            ..Self::default()
        }
    }
}

impl fmt::Debug for Options {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Options")
            .field("tolerance", &self.tolerance)
            .field("acceptable_tolerance", &self.acceptable_tolerance)
            .field("constraint_tolerance", &self.constraint_tolerance)
            .field("max_iterations", &self.max_iterations)
            .field("time_limit", &self.time_limit)
            .field("hessian", &self.hessian)
            .field("log", &self.log.as_ref().map(|_| "<writer>"))
            .field("interrupt", &self.interrupt.as_ref().map(|_| "<flag>"))
            .field(
                "warm_start",
                &self.warm_start.as_ref().map(|_| "<multipliers>"),
            )
            .finish()
    }
}

/// Misuse of the interface: declared structure that is inconsistent. This is
/// a programming error of the problem's author, not an outcome of a solve.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ProblemError {
    /// An inequality block's `lower` and `upper` differ in length.
    #[error("block `{block}`: {lower} lower sides but {upper} upper sides")]
    SideLengths {
        /// Block name.
        block: String,
        /// Length of `lower`.
        lower: usize,
        /// Length of `upper`.
        upper: usize,
    },
    /// A second-order-cone block with zero rows.
    #[error("block `{block}`: a second-order cone needs at least one row")]
    EmptyCone {
        /// Block name.
        block: String,
    },
    /// A lower side above the upper side (row or variable bound).
    #[error("{what}: lower side {lower} above upper side {upper}")]
    CrossedBounds {
        /// Which row or variable.
        what: String,
        /// Lower side.
        lower: f64,
        /// Upper side.
        upper: f64,
    },
    /// A Jacobian entry outside `m × n`.
    #[error("Jacobian entry ({row}, {col}) outside {rows} x {cols}")]
    JacobianEntry {
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// `m`.
        rows: usize,
        /// `n`.
        cols: usize,
    },
    /// A Hessian entry outside `n × n` or above the diagonal.
    #[error("Hessian entry ({row}, {col}) not in the lower triangle of {n} x {n}")]
    HessianEntry {
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// `n`.
        n: usize,
    },
    /// An element refers to a variable or row outside the problem, or two
    /// elements own the same row.
    #[error("element {element}: {what}")]
    ElementEntry {
        /// Index of the element in [`Nlp::elements`].
        element: usize,
        /// What is wrong.
        what: String,
    },
    /// A bound or side that is NaN.
    #[error("{what} is NaN")]
    NaN {
        /// Which row or variable.
        what: String,
    },
}

/// Declared structure of a problem, checked for consistency.
#[derive(Clone, Debug, PartialEq)]
pub struct Structure {
    /// Number of variables `n`.
    pub n: usize,
    /// Number of constraint rows `m`.
    pub m: usize,
    /// The blocks, in row order.
    pub blocks: Vec<ConstraintBlock>,
    /// First row of each block (length `blocks.len() + 1`, last entry `m`).
    pub block_offsets: Vec<usize>,
    /// Variable lower bounds (length `n`).
    pub x_lower: Vec<f64>,
    /// Variable upper bounds (length `n`).
    pub x_upper: Vec<f64>,
    /// Jacobian pattern `(row, col)`.
    pub jacobian: Vec<(usize, usize)>,
    /// Hessian pattern `(row, col)`, lower triangle.
    pub hessian: Vec<(usize, usize)>,
    /// Declared elements of the Lagrangian (empty: unknown).
    pub elements: Vec<Element>,
}

impl Structure {
    /// Reads and checks the declared structure of `nlp`.
    pub fn of(nlp: &dyn Nlp) -> Result<Self, ProblemError> {
        let n = nlp.num_variables();
        let mut x_lower = vec![f64::NEG_INFINITY; n];
        let mut x_upper = vec![f64::INFINITY; n];
        nlp.variable_bounds(&mut x_lower, &mut x_upper);
        for j in 0..n {
            if x_lower[j].is_nan() || x_upper[j].is_nan() {
                return Err(ProblemError::NaN {
                    what: format!("bound of variable {j}"),
                });
            }
            if x_lower[j] > x_upper[j] {
                return Err(ProblemError::CrossedBounds {
                    what: format!("variable {j}"),
                    lower: x_lower[j],
                    upper: x_upper[j],
                });
            }
        }
        let blocks = nlp.blocks();
        let mut block_offsets = Vec::with_capacity(blocks.len() + 1);
        let mut m = 0;
        for b in &blocks {
            match &b.kind {
                BlockKind::Inequality { lower, upper } => {
                    if lower.len() != upper.len() {
                        return Err(ProblemError::SideLengths {
                            block: b.name.clone(),
                            lower: lower.len(),
                            upper: upper.len(),
                        });
                    }
                    for (i, (&l, &u)) in lower.iter().zip(upper).enumerate() {
                        if l.is_nan() || u.is_nan() {
                            return Err(ProblemError::NaN {
                                what: format!("side of row {i} of block `{}`", b.name),
                            });
                        }
                        if l > u {
                            return Err(ProblemError::CrossedBounds {
                                what: format!("row {i} of block `{}`", b.name),
                                lower: l,
                                upper: u,
                            });
                        }
                    }
                }
                BlockKind::Equality { rhs } => {
                    if let Some(i) = rhs.iter().position(|v| !v.is_finite()) {
                        return Err(ProblemError::NaN {
                            what: format!("right-hand side of row {i} of block `{}`", b.name),
                        });
                    }
                }
                BlockKind::SecondOrderCone { dim } => {
                    if *dim == 0 {
                        return Err(ProblemError::EmptyCone {
                            block: b.name.clone(),
                        });
                    }
                }
            }
            block_offsets.push(m);
            m += b.rows();
        }
        block_offsets.push(m);
        let jacobian = nlp.jacobian_structure();
        if let Some(&(row, col)) = jacobian.iter().find(|&&(r, c)| r >= m || c >= n) {
            return Err(ProblemError::JacobianEntry {
                row,
                col,
                rows: m,
                cols: n,
            });
        }
        let hessian = nlp.hessian_structure();
        if let Some(&(row, col)) = hessian.iter().find(|&&(r, c)| r >= n || c > r) {
            return Err(ProblemError::HessianEntry { row, col, n });
        }
        let elements = nlp.elements();
        let mut owner = vec![usize::MAX; if elements.is_empty() { 0 } else { m }];
        for (e, el) in elements.iter().enumerate() {
            if let Some(&j) = el.vars.iter().find(|&&j| j >= n) {
                return Err(ProblemError::ElementEntry {
                    element: e,
                    what: format!("variable {j} outside 0..{n}"),
                });
            }
            for &r in &el.rows {
                if r >= m {
                    return Err(ProblemError::ElementEntry {
                        element: e,
                        what: format!("row {r} outside 0..{m}"),
                    });
                }
                if owner[r] != usize::MAX {
                    return Err(ProblemError::ElementEntry {
                        element: e,
                        what: format!("row {r} already owned by element {}", owner[r]),
                    });
                }
                owner[r] = e;
            }
        }
        Ok(Self {
            n,
            m,
            blocks,
            block_offsets,
            x_lower,
            x_upper,
            jacobian,
            hessian,
            elements,
        })
    }

    /// Largest violation per block of the constraint values `g` (length
    /// `m`), in block order.
    pub fn block_violations(&self, g: &[f64]) -> Vec<BlockViolation> {
        self.blocks
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let rows = &g[self.block_offsets[k]..self.block_offsets[k + 1]];
                let (row, max_violation) = block_violation(&b.kind, rows);
                BlockViolation {
                    name: b.name.clone(),
                    tag: b.tag,
                    max_violation,
                    row,
                }
            })
            .collect()
    }

    /// Largest violation of the bounds by `x` and of the blocks by the
    /// constraint values `g` at `x`.
    pub fn primal_violation(&self, x: &[f64], g: &[f64]) -> f64 {
        worst_violation(&self.block_violations(g), self.bound_violation(x))
    }

    /// Largest violation of the variable bounds by `x` (length `n`).
    pub fn bound_violation(&self, x: &[f64]) -> f64 {
        x.iter()
            .zip(self.x_lower.iter().zip(&self.x_upper))
            .map(|(&v, (&l, &u))| (l - v).max(v - u).max(0.0))
            .fold(0.0, f64::max)
    }
}

/// `(row, violation)` of the worst row of one block with values `g`.
pub fn block_violation(kind: &BlockKind, g: &[f64]) -> (usize, f64) {
    let mut worst = (0, 0.0);
    match kind {
        BlockKind::Equality { rhs } => {
            for (i, (&v, &r)) in g.iter().zip(rhs).enumerate() {
                let e = (v - r).abs();
                if e > worst.1 || e.is_nan() {
                    worst = (i, e);
                }
            }
        }
        BlockKind::Inequality { lower, upper } => {
            for (i, ((&v, &l), &u)) in g.iter().zip(lower).zip(upper).enumerate() {
                let e = (l - v).max(v - u).max(0.0);
                if e > worst.1 || v.is_nan() {
                    worst = (i, if v.is_nan() { f64::NAN } else { e });
                }
            }
        }
        BlockKind::SecondOrderCone { .. } => {
            let norm = g[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
            worst = (0, (norm - g[0]).max(0.0));
            if norm.is_nan() || g[0].is_nan() {
                worst.1 = f64::NAN;
            }
        }
    }
    worst
}
