//! IPOPT backend (cargo feature `ipopt`): solves any [`Nlp`] with the
//! interior-point solver IPOPT (Wächter & Biegler 2006), linked from Debian's
//! `coinor-libipopt-dev` through IPOPT's C interface (`IpStdCInterface.h`,
//! declared by hand in the private `ffi` module).
//!
//! # Problem mapping
//!
//! IPOPT solves `min f(x)` s.t. `x_L ≤ x ≤ x_U`, `c_L ≤ c(x) ≤ c_U`. The
//! constraint vector `c` is built block by block from `g`:
//!
//! * equality rows: `c_r = g_r`, `c_L = c_U = rhs_r`;
//! * inequality rows: `c_r = g_r` with the same sides (an infinite side is
//!   passed as ±2·10¹⁹, which IPOPT reads as "none"); a row with both sides
//!   infinite constrains nothing and is left out;
//! * a second-order cone `‖(g_1..g_{k-1})‖ ≤ g_0` becomes two smooth rows
//!
//!   ```text
//!     c_a = g_0 ≥ 0,        c_b = Σ_{i≥1} g_i² − g_0² ≤ 0,
//!   ```
//!
//!   (only `c_a` when `k = 1`), whose Jacobian rows are `∇g_0` and
//!   `2 Σ_i g_i ∇g_i − 2 g_0 ∇g_0`. The form is exact, but at the cone's
//!   apex (`g = 0`, e.g. a contact force that vanishes) `∇c_b = 0`: no
//!   constraint qualification holds there, and IPOPT's violation tolerance
//!   bounds `‖g_{1..}‖² − g_0²`, so the cone itself is met only to about the
//!   square root of `constraint_tolerance` (test `ipopt_apex`).
//!
//! # Multipliers
//!
//! IPOPT's Lagrangian is `f + μᵀc − z_Lᵀ(x − x_L) + z_Uᵀ(x − x_U)` with
//! `z_L, z_U ≥ 0`, the same sign convention as [`crate::problem`] for rows;
//! the bound multipliers are returned as `z = z_U − z_L`. For a cone with
//! multipliers `μ_a ≤ 0` (of `c_a`) and `μ_b ≥ 0` (of `c_b`), stationarity
//! `μ_a ∇g_0 + μ_b ∇c_b = Σ_i λ_i ∇g_i` gives the block's multipliers
//!
//! ```text
//!   λ_0 = μ_a − 2 μ_b g_0,      λ_i = 2 μ_b g_i   (i ≥ 1),
//! ```
//!
//! and `−λ` lies in the (self-dual) cone whenever `g_0 = ‖g_{1..}‖`.
//!
//! # Warm start
//!
//! With [`Options::warm_start`] the given multipliers go to IPOPT through
//! the inverse of the map above (`Mapping::ipopt_multipliers`; bounds:
//! `z_L = max(−z, 0)`, `z_U = max(z, 0)`), with `warm_start_init_point`,
//! the barrier at `mu_init = 1e-9` and the point and multipliers pushed at
//! most 1e-9 off their bounds: a converged point restarts converged
//! (`tests/ipopt_warm_start.rs`: at most one iteration).
//!
//! # Hessian
//!
//! With an exact Hessian ([`Nlp::has_hessian`]) IPOPT's Lagrangian Hessian
//! is the problem's `σ∇²f + Σ λ_i ∇²g_i`, evaluated at the mapped `λ` above,
//! plus the Gauss–Newton part of each cone's `c_b`,
//! `2 μ_b (Σ_{i≥1} ∇g_i ∇g_iᵀ − ∇g_0 ∇g_0ᵀ)`, over the columns the cone's
//! rows touch. With [`HessianMode::Partitioned`] and declared elements
//! ([`Nlp::elements`]) the problem's part is instead the partitioned SR1
//! model of [`crate::quasi_newton`] on the union of the element blocks,
//! assembled at IPOPT's `σ` and mapped `λ` (the cones' Gauss–Newton part
//! stays exact; IPOPT's inertia correction convexifies): `eval_h` keeps the
//! last point and its element-function gradients, and when IPOPT asks at a
//! new `x` it first updates every function model with `s = x − x_prev` and
//! the change of that function's gradient. Otherwise IPOPT's
//! limited-memory quasi-Newton (`hessian_approximation limited-memory`) is
//! used.
//!
//! # Square problems
//!
//! When the number of free variables (`x_L < x_U`) equals the number of
//! equality rows, IPOPT 3.11 treats the problem as a square system: it
//! ignores the objective and stops at the first feasible point. That is
//! right for a nonsingular system, but wrong when equality rows are
//! redundant (HS055). Such a problem is given one phantom variable `y`
//! (free, in no constraint, objective term `½y²`, so `y* = 0`), which makes
//! it non-square without changing its solution.
//!
//! # Process-wide lock
//!
//! Debian's IPOPT 3.11 factorises with sequential MUMPS, which keeps global
//! state and is not thread safe; [`solve`] therefore holds a process-wide
//! lock for the duration of a solve (solves from several threads queue).
//!
//! # Panics and failed evaluations
//!
//! Callbacks never unwind into C: each runs under `catch_unwind`; a panic
//! makes the callback report failure, IPOPT is stopped at the next iteration,
//! the problem is freed, and the panic is then resumed on the Rust side of
//! [`solve`]. A non-finite function value is reported to IPOPT as a failed
//! evaluation, which makes it cut the step back (a rejected trial point).

mod ffi;

use std::any::Any;
use std::ffi::CString;
use std::os::raw::{c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::ptr;
use std::sync::Mutex;
use std::time::Instant;

use crate::problem::{
    BlockKind, HessianMode, KktResiduals, LogSink, Nlp, Options, ProblemError, Solution,
    SolveStatus, Structure, worst_violation,
};
use crate::quasi_newton::PartitionedSr1;
use ffi::{Bool, Index, Number, UserDataPtr};

/// What IPOPT reads as an infinite side (its `nlp_*_bound_inf` is ±1e19).
const IPOPT_INF: f64 = 2e19;

/// Serialises solves: sequential MUMPS is not thread safe.
static SOLVE_LOCK: Mutex<()> = Mutex::new(());

/// Solves `nlp` with IPOPT.
///
/// Options used: `tolerance` (IPOPT `tol`), `acceptable_tolerance`
/// (`acceptable_tol`), `constraint_tolerance` (`constr_viol_tol`),
/// `max_iterations` (`max_iter`), `time_limit` (wall clock, checked once per
/// iteration), `hessian` (exact when the problem has one and the mode is
/// `Auto` or `Exact`; the partitioned SR1 model through `eval_h` for
/// `Partitioned` when the problem declares elements; else IPOPT's
/// limited-memory BFGS, with 10 correction pairs,
/// `limited_memory_max_history 10`), `log` (one line per iteration; IPOPT's
/// own output is always off: `print_level 0`, `sb yes`) and `warm_start`
/// (see the module documentation).
///
/// IPOPT options set regardless of `options`: `expect_infeasible_problem
/// yes`, so that IPOPT enters its restoration phase (and can report
/// infeasibility) when the multipliers blow up instead of looping;
/// `bound_relax_factor 0`, so that every bound and side holds as the
/// problem states it (IPOPT's default relaxes each by 1e-8 relative); and
/// `mumps_pivot_order 0` (AMD), so that a solve is deterministic on one
/// machine. With the exact Hessian, `mu_strategy adaptive`. IPOPT's other
/// options keep their defaults.
///
/// Returns `Err` only for an inconsistent declared structure (see
/// [`Structure::of`]); how the solve ended is `Solution::status`.
///
/// # Panics
///
/// Resumes a panic raised by one of `nlp`'s methods, after IPOPT has been
/// stopped and freed.
pub fn solve(nlp: &dyn Nlp, options: &Options) -> Result<Solution, ProblemError> {
    let start = Instant::now();
    let structure = Structure::of(nlp)?;
    let exact =
        nlp.has_hessian() && matches!(options.hessian, HessianMode::Auto | HessianMode::Exact);
    let partitioned =
        (!exact && options.hessian == HessianMode::Partitioned && !structure.elements.is_empty())
            .then(|| PartitionedSr1::new(&structure));
    // The problem's own lower-triangle Hessian pattern, if one is passed.
    let own: Option<Vec<(usize, usize)>> = if exact {
        Some(structure.hessian.clone())
    } else {
        partitioned
            .as_ref()
            .map(|b| b.pattern().iter().map(|&(r, c)| (c, r)).collect())
    };
    let map = Mapping::new(&structure, own);

    let n = structure.n;
    let n_ip = map.n_ip();
    let m_ip = map.rows.len();
    let mut x_l: Vec<f64> = structure
        .x_lower
        .iter()
        .map(|&v| v.max(-IPOPT_INF))
        .collect();
    let mut x_u: Vec<f64> = structure
        .x_upper
        .iter()
        .map(|&v| v.min(IPOPT_INF))
        .collect();
    x_l.resize(n_ip, -IPOPT_INF);
    x_u.resize(n_ip, IPOPT_INF);
    let mut c_l: Vec<f64> = map.rows.iter().map(|r| r.lower).collect();
    let mut c_u: Vec<f64> = map.rows.iter().map(|r| r.upper).collect();
    let mut x = vec![0.0; n_ip];
    nlp.initial_point(&mut x[..n]);

    let (Ok(n_i), Ok(m_i), Ok(nj_i), Ok(nh_i)) = (
        Index::try_from(n_ip),
        Index::try_from(m_ip),
        Index::try_from(map.jac_len()),
        Index::try_from(map.hess_len()),
    ) else {
        x.truncate(n);
        return Ok(failed(nlp, &structure, x, start));
    };

    let _guard = SOLVE_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // SAFETY: the four bound arrays have lengths n, n, m_ip, m_ip and are
    // copied by IPOPT; the callbacks match the header's signatures.
    let problem = unsafe {
        ffi::CreateIpoptProblem(
            n_i,
            x_l.as_mut_ptr(),
            x_u.as_mut_ptr(),
            m_i,
            c_l.as_mut_ptr(),
            c_u.as_mut_ptr(),
            nj_i,
            nh_i,
            0,
            eval_f,
            eval_g,
            eval_grad_f,
            eval_jac_g,
            eval_h,
        )
    };
    if problem.is_null() {
        x.truncate(n);
        return Ok(failed(nlp, &structure, x, start));
    }
    let problem = Problem(problem);

    let mut ok = true;
    ok &= problem.int("print_level", 0);
    ok &= problem.str("sb", "yes");
    ok &= problem.str("expect_infeasible_problem", "yes");
    ok &= problem.num("tol", options.tolerance);
    ok &= problem.num("acceptable_tol", options.acceptable_tolerance);
    ok &= problem.num("constr_viol_tol", options.constraint_tolerance);
    // Bounds exactly as given: IPOPT's default relaxes every bound by 1e-8
    // (relative), and a large multiplier on a relaxed bound then leaves a
    // complementarity product against the bound the NLP states, which our
    // KKT report measures (figures: docs/decisions.md).
    ok &= problem.num("bound_relax_factor", 0.0);
    ok &= problem.int(
        "max_iter",
        c_int::try_from(options.max_iterations).unwrap_or(c_int::MAX),
    );
    ok &= problem.str(
        "hessian_approximation",
        if map.exact { "exact" } else { "limited-memory" },
    );
    // L-BFGS keeps 10 correction pairs (IPOPT's default is 6): enough for
    // the tail of tud17's warm-started mesh rounds to reach the tolerance,
    // at half the low-rank back solves per iteration of 20 pairs
    // (figures: docs/decisions.md).
    if !map.exact {
        ok &= problem.int("limited_memory_max_history", 10);
    }
    // With the exact Hessian the barrier parameter follows IPOPT's
    // adaptive rule (its quality-function oracle) instead of the monotone
    // Fiacco–McCormick decrease: the five-link walker's inverse solve took
    // 27 iterations instead of 61 to the same optimum (figures:
    // docs/decisions.md). The quasi-Newton solves keep the default.
    if map.exact {
        ok &= problem.str("mu_strategy", "adaptive");
    }
    // MUMPS orders its pivots by AMD. Its automatic choice (the default)
    // takes a graph partitioner on large systems, whose ordering varies
    // from run to run, and with it the iterates and the program's last
    // bits; with AMD two compiles on one machine are byte-identical
    // (figures: docs/decisions.md).
    ok &= problem.int("mumps_pivot_order", 0);
    // SAFETY: `problem` is live; the callback matches the header.
    ok &= unsafe { ffi::SetIntermediateCallback(problem.0, Some(intermediate)) } != 0;
    if !ok {
        x.truncate(n);
        return Ok(failed(nlp, &structure, x, start));
    }

    let mut mult_c = vec![0.0; m_ip];
    let mut z_l = vec![0.0; n_ip];
    let mut z_u = vec![0.0; n_ip];
    if let Some(w) = options
        .warm_start
        .as_ref()
        .filter(|w| w.constraint_multipliers.len() == structure.m && w.bound_multipliers.len() == n)
    {
        let mut g = vec![0.0; structure.m];
        nlp.constraints(&x[..n], &mut g);
        map.ipopt_multipliers(&w.constraint_multipliers, &g, &mut mult_c);
        for (j, &z) in w.bound_multipliers.iter().enumerate() {
            z_l[j] = (-z).max(0.0);
            z_u[j] = z.max(0.0);
        }
        ok &= problem.str("warm_start_init_point", "yes");
        ok &= problem.num("mu_init", WARM_MU);
        for key in [
            "warm_start_bound_push",
            "warm_start_bound_frac",
            "warm_start_slack_bound_push",
            "warm_start_slack_bound_frac",
            "warm_start_mult_bound_push",
        ] {
            ok &= problem.num(key, WARM_PUSH);
        }
        if !ok {
            x.truncate(n);
            return Ok(failed(nlp, &structure, x, start));
        }
    }

    let mut bridge = Bridge::new(nlp, &structure, &map, options, start, partitioned);
    let mut obj = 0.0;
    // SAFETY: arrays have the lengths IPOPT expects (n_ip, m_ip, n_ip, n_ip);
    // `bridge` outlives the call and is only touched by the callbacks
    // during it, one at a time, on this thread.
    let code = unsafe {
        ffi::IpoptSolve(
            problem.0,
            x.as_mut_ptr(),
            ptr::null_mut(),
            &mut obj,
            mult_c.as_mut_ptr(),
            z_l.as_mut_ptr(),
            z_u.as_mut_ptr(),
            (&mut bridge as *mut Bridge<'_>).cast::<c_void>(),
        )
    };
    drop(problem);
    drop(_guard);
    if let Some(payload) = bridge.panic.take() {
        resume_unwind(payload);
    }
    let status = match code {
        ffi::status::SOLVE_SUCCEEDED => SolveStatus::Optimal,
        ffi::status::SOLVED_TO_ACCEPTABLE_LEVEL | ffi::status::FEASIBLE_POINT_FOUND => {
            SolveStatus::Acceptable
        }
        ffi::status::INFEASIBLE_PROBLEM_DETECTED => SolveStatus::Infeasible,
        ffi::status::DIVERGING_ITERATES => SolveStatus::Unbounded,
        ffi::status::MAXIMUM_ITERATIONS_EXCEEDED => SolveStatus::MaxIterations,
        ffi::status::SEARCH_DIRECTION_BECOMES_TOO_SMALL => SolveStatus::LineSearchFailed,
        ffi::status::MAXIMUM_CPUTIME_EXCEEDED => SolveStatus::TimeLimit,
        ffi::status::USER_REQUESTED_STOP if bridge.timed_out => SolveStatus::TimeLimit,
        ffi::status::USER_REQUESTED_STOP if bridge.interrupted => SolveStatus::Interrupted,
        ffi::status::USER_REQUESTED_STOP
        | ffi::status::RESTORATION_FAILED
        | ffi::status::ERROR_IN_STEP_COMPUTATION
        | ffi::status::NOT_ENOUGH_DEGREES_OF_FREEDOM
        | ffi::status::INVALID_PROBLEM_DEFINITION
        | ffi::status::INVALID_OPTION
        | ffi::status::INVALID_NUMBER_DETECTED
        | ffi::status::UNRECOVERABLE_EXCEPTION
        | ffi::status::NONIPOPT_EXCEPTION_THROWN
        | ffi::status::INSUFFICIENT_MEMORY
        | ffi::status::INTERNAL_ERROR => SolveStatus::NumericalError,
        _ => SolveStatus::NumericalError,
    };
    let iterations = bridge.iterations;
    drop(bridge);
    x.truncate(n);
    z_l.truncate(n);
    z_u.truncate(n);
    Ok(finish(
        nlp, &structure, &map, status, x, &mult_c, &z_l, &z_u, iterations, start,
    ))
}

/// Barrier parameter a warm start begins with.
const WARM_MU: f64 = 1e-9;
/// How far a warm start's point and multipliers are pushed off their
/// bounds (IPOPT's `warm_start_*_push` and `_frac`; its default, 1e-3,
/// moves a converged point away from its active bounds).
const WARM_PUSH: f64 = 1e-9;

/// Owns an `IpoptProblem` and frees it on drop.
struct Problem(ffi::IpoptProblem);

impl Problem {
    fn str(&self, key: &str, val: &str) -> bool {
        let (Ok(k), Ok(v)) = (CString::new(key), CString::new(val)) else {
            return false;
        };
        // SAFETY: live problem; IPOPT reads the NUL-terminated strings only.
        unsafe { ffi::AddIpoptStrOption(self.0, k.as_ptr().cast_mut(), v.as_ptr().cast_mut()) != 0 }
    }
    fn num(&self, key: &str, val: f64) -> bool {
        let Ok(k) = CString::new(key) else {
            return false;
        };
        // SAFETY: as in `str`.
        unsafe { ffi::AddIpoptNumOption(self.0, k.as_ptr().cast_mut(), val) != 0 }
    }
    fn int(&self, key: &str, val: c_int) -> bool {
        let Ok(k) = CString::new(key) else {
            return false;
        };
        // SAFETY: as in `str`.
        unsafe { ffi::AddIpoptIntOption(self.0, k.as_ptr().cast_mut(), val) != 0 }
    }
}

impl Drop for Problem {
    fn drop(&mut self) {
        // SAFETY: created by CreateIpoptProblem, freed exactly once.
        unsafe { ffi::FreeIpoptProblem(self.0) }
    }
}

/// Role of one row of the original `g` in IPOPT's constraint vector `c`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    /// Passed through as row `c[q]`.
    Direct(usize),
    /// An inequality row with both sides infinite: not passed.
    Dropped,
    /// Row `k` (0 = axis) of cone number `cone`.
    Cone { cone: usize, k: usize },
}

/// One row of IPOPT's `c` with its sides.
#[derive(Clone, Copy, Debug)]
struct IpRow {
    lower: f64,
    upper: f64,
}

/// A second-order-cone block, as two smooth rows.
#[derive(Clone, Debug)]
struct Cone {
    /// Original row of the axis `g_0`.
    first: usize,
    /// Rows of the block.
    dim: usize,
    /// IPOPT row of `c_a = g_0`.
    axis_row: usize,
    /// IPOPT row of `c_b = Σ g_i² − g_0²` (`None` when `dim == 1`).
    norm_row: Option<usize>,
    /// Distinct columns touched by the block's rows, ascending.
    cols: Vec<usize>,
    /// `(row in block, slot in cols, Jacobian entry)` of the block's entries.
    entries: Vec<(usize, usize, usize)>,
    /// Offset of this cone's `c_b` Jacobian values in IPOPT's value array.
    jac_offset: usize,
    /// Offset of this cone's Gauss–Newton Hessian values.
    hess_offset: usize,
}

/// Index bookkeeping between the problem's `g` and IPOPT's `c`.
#[derive(Clone, Debug)]
struct Mapping {
    rows: Vec<IpRow>,
    roles: Vec<Role>,
    cones: Vec<Cone>,
    /// `(IPOPT row, col, original entry)` of Jacobian entries copied as is.
    jac_direct: Vec<(usize, usize, usize)>,
    /// Whether a Hessian (exact or the partitioned model) is passed.
    exact: bool,
    /// Lower-triangle pattern passed to IPOPT: the problem's, then the
    /// cones' Gauss–Newton pairs.
    hess: Vec<(usize, usize)>,
    /// Number of leading entries of `hess` that are the problem's own.
    hess_own: usize,
    /// Number of the problem's variables.
    n: usize,
    /// Whether IPOPT gets the phantom variable `y` (index `n`) that keeps a
    /// square problem from being solved as a feasibility problem; when
    /// exact, the last entry of `hess` is its `(n, n)`.
    phantom: bool,
}

impl Mapping {
    /// `own`: the problem's lower-triangle Hessian pattern when a Hessian
    /// is passed to IPOPT (`None`: limited-memory BFGS).
    fn new(s: &Structure, own: Option<Vec<(usize, usize)>>) -> Self {
        let exact = own.is_some();
        let mut rows = Vec::new();
        let mut roles = vec![Role::Dropped; s.m];
        let mut cones = Vec::new();
        for (b, block) in s.blocks.iter().enumerate() {
            let off = s.block_offsets[b];
            match &block.kind {
                BlockKind::Equality { rhs } => {
                    for (i, &r) in rhs.iter().enumerate() {
                        roles[off + i] = Role::Direct(rows.len());
                        rows.push(IpRow { lower: r, upper: r });
                    }
                }
                BlockKind::Inequality { lower, upper } => {
                    for (i, (&l, &u)) in lower.iter().zip(upper).enumerate() {
                        if l == f64::NEG_INFINITY && u == f64::INFINITY {
                            continue;
                        }
                        roles[off + i] = Role::Direct(rows.len());
                        rows.push(IpRow {
                            lower: l.max(-IPOPT_INF),
                            upper: u.min(IPOPT_INF),
                        });
                    }
                }
                BlockKind::SecondOrderCone { dim } => {
                    let cone = cones.len();
                    for k in 0..*dim {
                        roles[off + k] = Role::Cone { cone, k };
                    }
                    let axis_row = rows.len();
                    rows.push(IpRow {
                        lower: 0.0,
                        upper: IPOPT_INF,
                    });
                    let norm_row = (*dim > 1).then(|| {
                        rows.push(IpRow {
                            lower: -IPOPT_INF,
                            upper: 0.0,
                        });
                        rows.len() - 1
                    });
                    cones.push(Cone {
                        first: off,
                        dim: *dim,
                        axis_row,
                        norm_row,
                        cols: Vec::new(),
                        entries: Vec::new(),
                        jac_offset: 0,
                        hess_offset: 0,
                    });
                }
            }
        }
        let mut jac_direct = Vec::new();
        for (e, &(r, c)) in s.jacobian.iter().enumerate() {
            match roles[r] {
                Role::Direct(q) => jac_direct.push((q, c, e)),
                Role::Dropped => {}
                Role::Cone { cone, k } => {
                    if k == 0 {
                        jac_direct.push((cones[cone].axis_row, c, e));
                    }
                    cones[cone].entries.push((k, c, e));
                }
            }
        }
        let mut jac_offset = jac_direct.len();
        let mut hess = own.unwrap_or_default();
        let hess_own = hess.len();
        for cone in &mut cones {
            let mut cols: Vec<usize> = cone.entries.iter().map(|&(_, c, _)| c).collect();
            cols.sort_unstable();
            cols.dedup();
            for entry in &mut cone.entries {
                // `cols` holds every entry's column, so the search succeeds.
                entry.1 = cols.binary_search(&entry.1).unwrap_or(0);
            }
            cone.cols = cols;
            if cone.norm_row.is_some() {
                cone.jac_offset = jac_offset;
                jac_offset += cone.cols.len();
                if exact {
                    cone.hess_offset = hess.len();
                    for i in 0..cone.cols.len() {
                        for j in 0..=i {
                            hess.push((cone.cols[i], cone.cols[j]));
                        }
                    }
                }
            }
        }
        let free = (0..s.n).filter(|&j| s.x_lower[j] < s.x_upper[j]).count();
        let equalities = rows.iter().filter(|r| r.lower == r.upper).count();
        let phantom = equalities > 0 && equalities == free;
        if phantom && exact {
            hess.push((s.n, s.n));
        }
        Self {
            rows,
            roles,
            cones,
            jac_direct,
            exact,
            hess,
            hess_own,
            n: s.n,
            phantom,
        }
    }

    /// Number of variables passed to IPOPT.
    fn n_ip(&self) -> usize {
        self.n + usize::from(self.phantom)
    }

    /// Number of Jacobian entries passed to IPOPT.
    fn jac_len(&self) -> usize {
        self.jac_direct.len()
            + self
                .cones
                .iter()
                .filter(|c| c.norm_row.is_some())
                .map(|c| c.cols.len())
                .sum::<usize>()
    }

    /// Number of Hessian entries passed to IPOPT (0 for quasi-Newton).
    fn hess_len(&self) -> usize {
        if self.exact { self.hess.len() } else { 0 }
    }

    /// The problem's multipliers `lambda` (length `m`) to IPOPT's `mu`
    /// (length `c`), given the constraint values `g`: the inverse of
    /// [`Mapping::multipliers`]. For a cone, `μ_b` is the least-squares fit
    /// of `λ_i = 2 μ_b g_i` (`i ≥ 1`), kept `≥ 0` (zero at the apex), and
    /// `μ_a = λ_0 + 2 μ_b g_0`, kept `≤ 0`.
    fn ipopt_multipliers(&self, lambda: &[f64], g: &[f64], mu: &mut [f64]) {
        for (i, role) in self.roles.iter().enumerate() {
            if let Role::Direct(q) = *role {
                mu[q] = lambda[i];
            }
        }
        for c in &self.cones {
            let (l, v) = (
                &lambda[c.first..c.first + c.dim],
                &g[c.first..c.first + c.dim],
            );
            let mut mu_b = 0.0;
            if let Some(q) = c.norm_row {
                let gg: f64 = v[1..].iter().map(|a| a * a).sum();
                let lg: f64 = l[1..].iter().zip(&v[1..]).map(|(a, b)| a * b).sum();
                if gg > 0.0 {
                    mu_b = (lg / (2.0 * gg)).max(0.0);
                }
                mu[q] = mu_b;
            }
            mu[c.axis_row] = (l[0] + 2.0 * mu_b * v[0]).min(0.0);
        }
    }

    /// IPOPT's multipliers `mu` (length `c`) to the problem's `lambda`
    /// (length `m`), given the problem's constraint values `g` (length `m`).
    fn multipliers(&self, mu: &[f64], g: &[f64], lambda: &mut [f64]) {
        for (i, role) in self.roles.iter().enumerate() {
            lambda[i] = match *role {
                Role::Direct(q) => mu[q],
                Role::Dropped => 0.0,
                Role::Cone { cone, k } => {
                    let c = &self.cones[cone];
                    let mu_b = c.norm_row.map_or(0.0, |q| mu[q]);
                    if k == 0 {
                        mu[c.axis_row] - 2.0 * mu_b * g[i]
                    } else {
                        2.0 * mu_b * g[i]
                    }
                }
            };
        }
    }
}

/// State the callbacks reach through IPOPT's user-data pointer.
struct Bridge<'a> {
    nlp: &'a dyn Nlp,
    map: &'a Mapping,
    /// Problem's `g` at the current x (length m).
    g: Vec<f64>,
    g_valid: bool,
    /// Problem's Jacobian values at the current x.
    jac: Vec<f64>,
    jac_valid: bool,
    /// Problem's multipliers mapped from IPOPT's (length m).
    lambda: Vec<f64>,
    /// Dense rows of a cone's Jacobian, `dim × cols` (scratch).
    dense: Vec<f64>,
    /// The partitioned model, when it supplies the Hessian.
    model: Option<Model>,
    log: Option<LogSink>,
    start: Instant,
    time_limit: Option<f64>,
    timed_out: bool,
    interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    interrupted: bool,
    iterations: usize,
    panic: Option<Box<dyn Any + Send>>,
}

/// The partitioned SR1 model and the point of its last update.
struct Model {
    sr1: PartitionedSr1,
    /// Point, function gradients and objective gradient at the last
    /// `eval_h` (`x` empty before the first).
    x: Vec<f64>,
    g_prev: Vec<f64>,
    grad: Vec<f64>,
    /// Scratch: function gradients and objective gradient at the current
    /// point.
    g_cur: Vec<f64>,
    grad_cur: Vec<f64>,
}

impl Model {
    fn new(sr1: PartitionedSr1, n: usize) -> Self {
        let ng = sr1.gradient_len();
        Self {
            sr1,
            x: Vec::new(),
            g_prev: vec![0.0; ng],
            grad: vec![0.0; n],
            g_cur: vec![0.0; ng],
            grad_cur: vec![0.0; n],
        }
    }

    /// Updates the model for the move from the last point to `x` (with
    /// Jacobian values `jac`), remembers `x`, and writes the model values
    /// at objective factor `sigma` and multipliers `lambda` into `out`.
    fn refresh(
        &mut self,
        nlp: &dyn Nlp,
        x: &[f64],
        jac: &[f64],
        sigma: f64,
        lambda: &[f64],
        out: &mut [f64],
    ) {
        let undeclared = !self.sr1.declares_objective();
        if self.x.as_slice() != x {
            if undeclared {
                nlp.gradient(x, &mut self.grad_cur);
            }
            self.sr1.function_gradients(nlp, x, jac, &mut self.g_cur);
            if !self.x.is_empty() {
                let s: Vec<f64> = x.iter().zip(&self.x).map(|(a, b)| a - b).collect();
                let dgrad: Vec<f64> = if undeclared {
                    self.grad_cur
                        .iter()
                        .zip(&self.grad)
                        .map(|(a, b)| a - b)
                        .collect()
                } else {
                    Vec::new()
                };
                self.sr1.update(&s, &self.g_prev, &self.g_cur, &dgrad);
            }
            self.x.clear();
            self.x.extend_from_slice(x);
            std::mem::swap(&mut self.g_prev, &mut self.g_cur);
            std::mem::swap(&mut self.grad, &mut self.grad_cur);
        }
        self.sr1.values(sigma, lambda, out);
    }
}

impl<'a> Bridge<'a> {
    fn new(
        nlp: &'a dyn Nlp,
        s: &Structure,
        map: &'a Mapping,
        options: &Options,
        start: Instant,
        partitioned: Option<PartitionedSr1>,
    ) -> Self {
        let dense_len = map
            .cones
            .iter()
            .map(|c| c.dim * c.cols.len())
            .max()
            .unwrap_or(0);
        let log = options.log.clone();
        if let Some(sink) = &log
            && let Ok(mut w) = sink.lock()
        {
            let _ = writeln!(
                w,
                "ipopt: n = {}, m = {} ({} IPOPT rows), jac nnz = {}, hessian = {}",
                s.n,
                s.m,
                map.rows.len(),
                map.jac_len(),
                match &partitioned {
                    Some(b) => format!("partitioned SR1 ({} elements)", b.elements()),
                    None if map.exact => "exact".to_string(),
                    None => "L-BFGS".to_string(),
                }
            );
            let _ = writeln!(
                w,
                "{:>5} {:>15} {:>10} {:>10} {:>7} {:>10} {:>10} {:>10} {:>3} {:>9}",
                "iter",
                "objective",
                "inf_pr",
                "inf_du",
                "lg(mu)",
                "||d||",
                "alpha_du",
                "alpha_pr",
                "ls",
                "time[s]"
            );
        }
        Self {
            nlp,
            map,
            g: vec![0.0; s.m],
            g_valid: false,
            jac: vec![0.0; s.jacobian.len()],
            jac_valid: false,
            lambda: vec![0.0; s.m],
            dense: vec![0.0; dense_len],
            model: partitioned.map(|b| Model::new(b, s.n)),
            log,
            start,
            time_limit: options.time_limit,
            timed_out: false,
            interrupt: options.interrupt.clone(),
            interrupted: false,
            iterations: 0,
            panic: None,
        }
    }

    fn new_x(&mut self, new_x: Bool) {
        if new_x != 0 {
            self.g_valid = false;
            self.jac_valid = false;
        }
    }

    fn ensure_g(&mut self, x: &[f64]) {
        if !self.g_valid {
            self.nlp.constraints(x, &mut self.g);
            self.g_valid = true;
        }
    }

    fn ensure_jac(&mut self, x: &[f64]) {
        if !self.jac_valid {
            self.nlp.jacobian_values(x, &mut self.jac);
            self.jac_valid = true;
        }
    }

    /// Fills `dense` with the Jacobian rows of `cone` over its columns.
    fn fill_dense(&mut self, cone: usize) {
        let c = &self.map.cones[cone];
        let p = c.cols.len();
        self.dense[..c.dim * p].fill(0.0);
        for &(k, slot, e) in &c.entries {
            self.dense[k * p + slot] += self.jac[e];
        }
    }
}

/// Runs a callback body on the bridge with panics caught; `false` (and the
/// payload kept for `solve` to resume) on panic.
fn guarded(user: UserDataPtr, body: impl FnOnce(&mut Bridge<'_>) -> bool) -> Bool {
    if user.is_null() {
        return 0;
    }
    // SAFETY: `user` is the `&mut Bridge` passed to IpoptSolve, alive for the
    // whole solve; IPOPT calls back sequentially, so this borrow is unique.
    let bridge = unsafe { &mut *user.cast::<Bridge<'_>>() };
    if bridge.panic.is_some() {
        return 0;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *bridge))) {
        Ok(ok) => Bool::from(ok),
        Err(payload) => {
            bridge.panic = Some(payload);
            0
        }
    }
}

/// Borrows an IPOPT array as a slice; empty for a null pointer or length 0.
///
/// # Safety
/// `p` must be null or point to `len` valid numbers for the call's duration.
unsafe fn slice<'s, T>(p: *const T, len: usize) -> &'s [T] {
    if p.is_null() || len == 0 {
        &[]
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts(p, len) }
    }
}

/// Mutable counterpart of [`slice`].
///
/// # Safety
/// As for [`slice`], and the memory must not be aliased during the call.
unsafe fn slice_mut<'s, T>(p: *mut T, len: usize) -> &'s mut [T] {
    if p.is_null() || len == 0 {
        &mut []
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts_mut(p, len) }
    }
}

/// Writes a sparsity pattern into IPOPT's `iRow` and `jCol`, entry `t` of
/// both from the `t`-th `(row, col)` pair.
///
/// # Safety
///
/// `i_row` and `j_col` are null or point to `nele` writable entries each.
unsafe fn write_structure(
    i_row: *mut Index,
    j_col: *mut Index,
    nele: usize,
    entries: impl Iterator<Item = (usize, usize)>,
) {
    // SAFETY: guaranteed by the caller.
    let (rows, cols) = unsafe { (slice_mut(i_row, nele), slice_mut(j_col, nele)) };
    for (t, (r, c)) in entries.enumerate() {
        // Sizes were checked to fit `Index` before the solve.
        rows[t] = Index::try_from(r).unwrap_or(0);
        cols[t] = Index::try_from(c).unwrap_or(0);
    }
}

fn len(i: Index) -> usize {
    usize::try_from(i).unwrap_or(0)
}

extern "C" fn eval_f(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    obj: *mut Number,
    user: UserDataPtr,
) -> Bool {
    guarded(user, |b| {
        b.new_x(new_x);
        // SAFETY: IPOPT passes x of length n.
        let x = unsafe { slice(x, len(n)) };
        let Some(xp) = x.get(..b.map.n) else {
            return false;
        };
        let mut f = b.nlp.objective(xp);
        if b.map.phantom {
            f += 0.5 * x[b.map.n] * x[b.map.n];
        }
        if obj.is_null() || !f.is_finite() {
            return false;
        }
        // SAFETY: non-null output scalar.
        unsafe { *obj = f };
        true
    })
}

extern "C" fn eval_grad_f(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    grad: *mut Number,
    user: UserDataPtr,
) -> Bool {
    guarded(user, |b| {
        b.new_x(new_x);
        // SAFETY: IPOPT passes x and grad_f of length n.
        let (x, grad) = unsafe { (slice(x, len(n)), slice_mut(grad, len(n))) };
        let nn = b.map.n;
        let (Some(xp), Some(gp)) = (x.get(..nn), grad.get_mut(..nn)) else {
            return false;
        };
        b.nlp.gradient(xp, gp);
        if b.map.phantom {
            grad[nn] = x[nn];
        }
        grad.iter().all(|v| v.is_finite())
    })
}

extern "C" fn eval_g(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    m: Index,
    c: *mut Number,
    user: UserDataPtr,
) -> Bool {
    guarded(user, |b| {
        b.new_x(new_x);
        // SAFETY: IPOPT passes x of length n and c of length m.
        let (x, c) = unsafe { (slice(x, len(n)), slice_mut(c, len(m))) };
        let Some(x) = x.get(..b.map.n) else {
            return false;
        };
        b.ensure_g(x);
        for (i, role) in b.map.roles.iter().enumerate() {
            if let Role::Direct(q) = *role {
                c[q] = b.g[i];
            }
        }
        for cone in &b.map.cones {
            let g = &b.g[cone.first..cone.first + cone.dim];
            c[cone.axis_row] = g[0];
            if let Some(q) = cone.norm_row {
                c[q] = g[1..].iter().map(|v| v * v).sum::<f64>() - g[0] * g[0];
            }
        }
        c.iter().all(|v| v.is_finite())
    })
}

#[allow(clippy::too_many_arguments)]
extern "C" fn eval_jac_g(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    _m: Index,
    nele: Index,
    i_row: *mut Index,
    j_col: *mut Index,
    values: *mut Number,
    user: UserDataPtr,
) -> Bool {
    guarded(user, |b| {
        let map = b.map;
        let nele = len(nele);
        if values.is_null() {
            let direct = map.jac_direct.iter().map(|&(q, c, _)| (q, c));
            let norms = map.cones.iter().flat_map(|cone| {
                cone.norm_row
                    .into_iter()
                    .flat_map(|q| cone.cols.iter().map(move |&c| (q, c)))
            });
            // SAFETY: structure call: iRow and jCol have nele entries.
            unsafe { write_structure(i_row, j_col, nele, direct.chain(norms)) };
            return true;
        }
        b.new_x(new_x);
        // SAFETY: value call: x has n entries, values has nele.
        let (x, vals) = unsafe { (slice(x, len(n)), slice_mut(values, nele)) };
        let Some(x) = x.get(..map.n) else {
            return false;
        };
        b.ensure_jac(x);
        b.ensure_g(x);
        for (t, &(_, _, e)) in map.jac_direct.iter().enumerate() {
            vals[t] = b.jac[e];
        }
        for cone in &map.cones {
            if cone.norm_row.is_some() {
                let out = &mut vals[cone.jac_offset..cone.jac_offset + cone.cols.len()];
                out.fill(0.0);
                for &(k, slot, e) in &cone.entries {
                    let gk = b.g[cone.first + k];
                    let s = if k == 0 { -2.0 } else { 2.0 };
                    out[slot] += s * gk * b.jac[e];
                }
            }
        }
        vals.iter().all(|v| v.is_finite())
    })
}

#[allow(clippy::too_many_arguments)]
extern "C" fn eval_h(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    obj_factor: Number,
    m: Index,
    mu: *mut Number,
    _new_lambda: Bool,
    nele: Index,
    i_row: *mut Index,
    j_col: *mut Index,
    values: *mut Number,
    user: UserDataPtr,
) -> Bool {
    guarded(user, |b| {
        let map = b.map;
        let nele = len(nele);
        if values.is_null() {
            // SAFETY: structure call: iRow and jCol have nele entries.
            unsafe { write_structure(i_row, j_col, nele, map.hess.iter().copied().take(nele)) };
            return true;
        }
        b.new_x(new_x);
        // SAFETY: value call: x (n), lambda (m) and values (nele) are valid.
        let (x, mu, vals) =
            unsafe { (slice(x, len(n)), slice(mu, len(m)), slice_mut(values, nele)) };
        let (Some(x), Some(own)) = (x.get(..map.n), vals.get_mut(..map.hess_own)) else {
            return false;
        };
        b.ensure_g(x);
        map.multipliers(mu, &b.g, &mut b.lambda);
        if b.model.is_some() {
            b.ensure_jac(x);
        }
        if let Some(model) = b.model.as_mut() {
            model.refresh(b.nlp, x, &b.jac, obj_factor, &b.lambda, own);
        } else {
            b.nlp.hessian_values(x, obj_factor, &b.lambda, own);
        }
        if map.cones.iter().any(|c| c.norm_row.is_some()) {
            b.ensure_jac(x);
        }
        for (ci, cone) in map.cones.iter().enumerate() {
            let Some(q) = cone.norm_row else { continue };
            b.fill_dense(ci);
            let p = cone.cols.len();
            let w = 2.0 * mu[q];
            let mut t = cone.hess_offset;
            for i in 0..p {
                for j in 0..=i {
                    let mut v = -b.dense[i] * b.dense[j];
                    for k in 1..cone.dim {
                        v += b.dense[k * p + i] * b.dense[k * p + j];
                    }
                    vals[t] = w * v;
                    t += 1;
                }
            }
        }
        if map.phantom {
            // ∂²(½y²)/∂y² = 1, scaled by the objective factor.
            vals[nele - 1] = obj_factor;
        }
        vals.iter().all(|v| v.is_finite())
    })
}

#[allow(clippy::too_many_arguments)]
extern "C" fn intermediate(
    alg_mod: Index,
    iter: Index,
    obj: Number,
    inf_pr: Number,
    inf_du: Number,
    mu: Number,
    d_norm: Number,
    _regularization: Number,
    alpha_du: Number,
    alpha_pr: Number,
    ls_trials: Index,
    user: UserDataPtr,
) -> Bool {
    guarded(user, |b| {
        b.iterations = len(iter);
        let elapsed = b.start.elapsed().as_secs_f64();
        if let Some(sink) = &b.log
            && let Ok(mut w) = sink.lock()
        {
            let _ = writeln!(
                w,
                "{:>4}{} {:>15.8e} {:>10.3e} {:>10.3e} {:>7.2} {:>10.3e} {:>10.3e} {:>10.3e} {:>3} {:>9.4}",
                iter,
                if alg_mod == 1 { "r" } else { " " },
                obj,
                inf_pr,
                inf_du,
                mu.log10(),
                d_norm,
                alpha_du,
                alpha_pr,
                ls_trials,
                elapsed
            );
        }
        if b.time_limit.is_some_and(|t| elapsed > t) {
            b.timed_out = true;
            return false;
        }
        if b.interrupt
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
        {
            b.interrupted = true;
            return false;
        }
        true
    })
}

/// The solution at IPOPT's final point, with multipliers mapped back and the
/// KKT residuals recomputed from the problem's own functions.
#[allow(clippy::too_many_arguments)]
fn finish(
    nlp: &dyn Nlp,
    s: &Structure,
    map: &Mapping,
    status: SolveStatus,
    x: Vec<f64>,
    mu: &[f64],
    z_l: &[f64],
    z_u: &[f64],
    iterations: usize,
    start: Instant,
) -> Solution {
    let objective = nlp.objective(&x);
    let mut g = vec![0.0; s.m];
    nlp.constraints(&x, &mut g);
    let mut lambda = vec![0.0; s.m];
    map.multipliers(mu, &g, &mut lambda);
    let mut z: Vec<f64> = z_u.iter().zip(z_l).map(|(u, l)| u - l).collect();

    // r = ∇f + Jᵀλ (then + z).
    let mut r = vec![0.0; s.n];
    nlp.gradient(&x, &mut r);
    let mut jac = vec![0.0; s.jacobian.len()];
    nlp.jacobian_values(&x, &mut jac);
    for (&(row, col), &v) in s.jacobian.iter().zip(&jac) {
        r[col] += v * lambda[row];
    }
    // IPOPT treats fixed variables as parameters and returns no multiplier
    // for them: recover it from stationarity.
    for j in 0..s.n {
        if s.x_lower[j] == s.x_upper[j] {
            z[j] = -r[j];
        }
    }
    let dual = r
        .iter()
        .zip(&z)
        .map(|(a, b)| (a + b).abs())
        .fold(0.0, f64::max);
    let block_violations = s.block_violations(&g);
    let primal = worst_violation(&block_violations, s.bound_violation(&x));
    let mut complementarity: f64 = 0.0;
    for (k, b) in s.blocks.iter().enumerate() {
        let rows = s.block_offsets[k]..s.block_offsets[k + 1];
        match &b.kind {
            BlockKind::Equality { .. } => {}
            BlockKind::Inequality { lower, upper } => {
                for (i, row) in rows.enumerate() {
                    complementarity =
                        complementarity.max(side_product(lambda[row], g[row], lower[i], upper[i]));
                }
            }
            BlockKind::SecondOrderCone { .. } => {
                let dot: f64 = rows.map(|row| lambda[row] * g[row]).sum();
                complementarity = complementarity.max(dot.abs());
            }
        }
    }
    for j in 0..s.n {
        complementarity = complementarity.max(side_product(z[j], x[j], s.x_lower[j], s.x_upper[j]));
    }
    Solution {
        status,
        x,
        objective,
        constraints: g,
        constraint_multipliers: lambda,
        bound_multipliers: z,
        iterations,
        kkt: KktResiduals {
            primal,
            dual,
            complementarity,
        },
        block_violations,
        solve_time: start.elapsed().as_secs_f64(),
    }
}

/// Complementarity of a multiplier `y` of `l ≤ v ≤ u` (negative at the lower
/// side, positive at the upper): `|y|` times the distance to the side its
/// sign points at (`|y|` itself when that side is absent).
fn side_product(y: f64, v: f64, l: f64, u: f64) -> f64 {
    if l == u {
        0.0
    } else if y < 0.0 {
        if l.is_finite() {
            -y * (v - l).abs()
        } else {
            -y
        }
    } else if u.is_finite() {
        y * (u - v).abs()
    } else {
        y
    }
}

/// A `NumericalError` solution at the starting point, for when IPOPT could
/// not be set up (sizes beyond `int`, rejected problem or option).
fn failed(nlp: &dyn Nlp, s: &Structure, x: Vec<f64>, start: Instant) -> Solution {
    let map = Mapping::new(s, None);
    let mut sol = finish(
        nlp,
        s,
        &map,
        SolveStatus::NumericalError,
        x,
        &vec![0.0; map.rows.len()],
        &vec![0.0; s.n],
        &vec![0.0; s.n],
        0,
        start,
    );
    sol.solve_time = start.elapsed().as_secs_f64();
    sol
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ConstraintBlock;

    /// Two cones with nonlinear rows: ‖(x₀ x₂, x₁)‖ ≤ 1 − x₂² and
    /// ‖x₀ + x₁‖ ≤ x₂ (dimension 2), an equality x₀² + x₁ x₂ = 1 and
    /// f = x₀⁴ + x₀ x₁ + sin x₂, with its exact Hessian.
    struct Curvy;

    impl Nlp for Curvy {
        fn num_variables(&self) -> usize {
            3
        }
        fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
            lower.fill(f64::NEG_INFINITY);
            upper.fill(f64::INFINITY);
        }
        fn initial_point(&self, x0: &mut [f64]) {
            x0.fill(0.1);
        }
        fn blocks(&self) -> Vec<ConstraintBlock> {
            vec![
                ConstraintBlock::cone("a", 0, 3),
                ConstraintBlock::zero("e", 1, 1),
                ConstraintBlock::cone("b", 2, 2),
            ]
        }
        fn objective(&self, x: &[f64]) -> f64 {
            x[0].powi(4) + x[0] * x[1] + x[2].sin()
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) {
            g[0] = 4.0 * x[0].powi(3) + x[1];
            g[1] = x[0];
            g[2] = x[2].cos();
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) {
            g[0] = 1.0 - x[2] * x[2];
            g[1] = x[0] * x[2];
            g[2] = x[1];
            g[3] = x[0] * x[0] + x[1] * x[2] - 1.0;
            g[4] = x[2];
            g[5] = x[0] + x[1];
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            vec![
                (0, 2),
                (1, 0),
                (1, 2),
                (2, 1),
                (3, 0),
                (3, 1),
                (3, 2),
                (4, 2),
                (5, 0),
                (5, 1),
            ]
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
            v.copy_from_slice(&[
                -2.0 * x[2],
                x[2],
                x[0],
                1.0,
                2.0 * x[0],
                x[2],
                x[1],
                1.0,
                1.0,
                1.0,
            ]);
        }
        fn has_hessian(&self) -> bool {
            true
        }
        fn hessian_structure(&self) -> Vec<(usize, usize)> {
            vec![(0, 0), (1, 0), (2, 0), (2, 1), (2, 2)]
        }
        fn hessian_values(&self, x: &[f64], sigma: f64, l: &[f64], v: &mut [f64]) {
            v[0] = sigma * 12.0 * x[0] * x[0] + 2.0 * l[3];
            v[1] = sigma;
            v[2] = l[1];
            v[3] = l[3];
            v[4] = -sigma * x[2].sin() - 2.0 * l[0];
        }
    }

    /// `σ∇f + J_cᵀ μ` of IPOPT's reformulated problem, through the callbacks.
    fn lagrangian_gradient(b: &mut Bridge<'_>, x: &[f64], sigma: f64, mu: &[f64]) -> Vec<f64> {
        let user = (b as *mut Bridge<'_>).cast::<c_void>();
        let mut x = x.to_vec();
        let n = x.len() as Index;
        let mut grad = vec![0.0; x.len()];
        assert_eq!(
            eval_grad_f(n, x.as_mut_ptr(), 1, grad.as_mut_ptr(), user),
            1
        );
        let nj = b.map.jac_len();
        let (mut r, mut c, mut v) = (vec![0; nj], vec![0; nj], vec![0.0; nj]);
        let m = mu.len() as Index;
        let nj = nj as Index;
        let null = ptr::null_mut();
        assert_eq!(
            eval_jac_g(
                n,
                null,
                0,
                m,
                nj,
                r.as_mut_ptr(),
                c.as_mut_ptr(),
                null,
                user
            ),
            1
        );
        assert_eq!(
            eval_jac_g(
                n,
                x.as_mut_ptr(),
                0,
                m,
                nj,
                null.cast(),
                null.cast(),
                v.as_mut_ptr(),
                user
            ),
            1
        );
        let mut out: Vec<f64> = grad.iter().map(|g| sigma * g).collect();
        for ((&r, &c), &v) in r.iter().zip(&c).zip(&v) {
            out[c as usize] += v * mu[r as usize];
        }
        out
    }

    #[test]
    fn hessian_with_cone_terms_matches_finite_differences() {
        let nlp = Curvy;
        let s = Structure::of(&nlp).expect("consistent");
        let map = Mapping::new(&s, Some(s.hessian.clone()));
        // Rows: cone a (axis, norm), equality, cone b (axis, norm).
        assert_eq!(map.rows.len(), 5);
        let opts = Options::default();
        let mut b = Bridge::new(&nlp, &s, &map, &opts, Instant::now(), None);
        let x = [0.3, -0.7, 0.4];
        let mu = [-0.2, 0.9, 1.3, -0.4, 0.6];
        let sigma = 0.8;

        let nh = map.hess_len();
        let (mut r, mut c, mut v) = (vec![0; nh], vec![0; nh], vec![0.0; nh]);
        let user = (&mut b as *mut Bridge<'_>).cast::<c_void>();
        let null = ptr::null_mut();
        let (n, m, nh_i) = (3, 5, nh as Index);
        assert_eq!(
            eval_h(
                n,
                null,
                0,
                sigma,
                m,
                null,
                0,
                nh_i,
                r.as_mut_ptr(),
                c.as_mut_ptr(),
                null,
                user
            ),
            1
        );
        let mut xv = x.to_vec();
        let mut muv = mu.to_vec();
        assert_eq!(
            eval_h(
                n,
                xv.as_mut_ptr(),
                1,
                sigma,
                m,
                muv.as_mut_ptr(),
                1,
                nh_i,
                null.cast(),
                null.cast(),
                v.as_mut_ptr(),
                user
            ),
            1
        );
        let mut h = [[0.0; 3]; 3];
        for ((&r, &c), &v) in r.iter().zip(&c).zip(&v) {
            assert!(r >= c, "lower triangle");
            h[r as usize][c as usize] += v;
            if r != c {
                h[c as usize][r as usize] += v;
            }
        }
        let eps = 1e-6;
        for j in 0..3 {
            let (mut xp, mut xm) = (x, x);
            xp[j] += eps;
            xm[j] -= eps;
            let gp = lagrangian_gradient(&mut b, &xp, sigma, &mu);
            let gm = lagrangian_gradient(&mut b, &xm, sigma, &mu);
            for i in 0..3 {
                let fd = (gp[i] - gm[i]) / (2.0 * eps);
                assert!(
                    (fd - h[i][j]).abs() < 1e-6,
                    "H[{i}][{j}] = {} vs {fd}",
                    h[i][j]
                );
            }
        }
    }

    #[test]
    fn cone_multipliers_map_back() {
        let nlp = Curvy;
        let s = Structure::of(&nlp).expect("consistent");
        let map = Mapping::new(&s, None);
        let g = [2.0, 0.5, -1.0, 0.0, 3.0, 1.5];
        let mu = [-0.25, 0.5, 7.0, -1.0, 2.0];
        let mut lambda = [0.0; 6];
        map.multipliers(&mu, &g, &mut lambda);
        // Cone a: λ₀ = μ_a − 2μ_b g₀, λ_i = 2μ_b g_i; equality: μ; cone b.
        let want = [-0.25 - 2.0, 0.5, -1.0, 7.0, -1.0 - 12.0, 6.0];
        for (a, b) in lambda.iter().zip(want) {
            assert!((a - b).abs() < 1e-14, "{lambda:?}");
        }
    }
}
