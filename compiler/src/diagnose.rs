//! Infeasibility diagnosis: which spec constraints conflict.
//!
//! When a solve ends without a feasible point, the violations at the
//! solver's final (elastic) point spread over every group that couples to
//! the conflict: an unreachable step shows up in the periodicity and the
//! dynamics defects as much as in the leg reach. Those numbers alone do not
//! say which spec items to change, so [`diagnose`] works in two stages.
//!
//! # The kinematic relaxation
//!
//! First it lowers the problem again with the position-level stance
//! condition ([`GaitNlp::kinematic`]: feet in contact stay put between
//! nodes, which the NLP states through the dynamics), then drops every
//! group that reads the contact-constrained node
//! dynamics (dynamics defects, friction, CoP/FRI/ZMP, normal force,
//! lift-off, force periodicity: [`GaitNlp::group_reads_dynamics`]) and
//! solves what is left, the positions, velocities and torques under the
//! kinematic constraints (bounds, foot placement, periodicity, leg reach,
//! swing height and orientation, event continuity), as a feasibility
//! problem (zero objective) from the same initial point. This problem is
//! small and nearly separable by node, so the solver settles it reliably.
//! Its constraints are a subset of the full problem's, so when it has no
//! feasible point neither has the full problem, and the conflict lies among
//! the kinematic constraints: the deletion filter below then runs within
//! the relaxation. Otherwise it runs on the full problem.
//!
//! # The deletion filter
//!
//! 1. candidates are the groups violated by more than the tolerance at the
//!    final point (of the relaxation, or of the failed solve);
//! 2. for each candidate `G`, the problem is solved again from the same
//!    initial point with `G` removed as well (its rows dropped; for a
//!    bounds group, every variable bound dropped) and a zero objective,
//!    same backend and options;
//! 3. `G` is in the conflict when that problem is feasible: every
//!    remaining row and bound holds to [`FEASIBLE`] at the relaxed solve's
//!    final point.
//!
//! A group whose removal makes the problem feasible is necessary for the
//! infeasibility, so every member of a minimal conflicting set shows up
//! when the solver finds the relaxed problems' feasible points. The test is
//! one-sided: a relaxed solve that ends without a feasible point (iteration
//! limit, numerical error) does not prove the relaxed problem infeasible, so
//! such a group is reported as violated, not as innocent. The result lists
//! the conflict groups first, by their violation at the final point, then
//! the other violated groups.

use humanoid_nlp::{ConstraintBlock, Nlp, Options, Solution, SolveStatus};

use crate::ir::{self, Backend};
use crate::lower::{GaitNlp, Group, GroupKind, LowerError, RobotModel};
use crate::solve::run::{group_violations, run_backend};

/// Least iteration limit of the deletion filter's solves (the spec's
/// `max_iterations` when larger): the kinematic problems are small.
const RELAXED_ITERATIONS: usize = 300;

/// Relative distance from a variable's bounds of the relaxed solves'
/// starting point (see [`Relaxed::initial_point`]).
const BOUND_PUSH: f64 = 0.05;

/// Largest violation of a relaxed problem that counts as feasible.
pub const FEASIBLE: f64 = 1e-6;

/// One candidate group and what relaxing it did.
#[derive(Clone, Debug, PartialEq)]
pub struct Suspect {
    /// Index into [`GaitNlp::groups`].
    pub group: usize,
    /// Rows of the group.
    pub rows: usize,
    /// Its largest violation at the original final point.
    pub violation: f64,
    /// Largest violation of the other constraints after re-solving without
    /// this group (`None`: the re-solve could not run).
    pub relaxed_violation: Option<f64>,
    /// Iterations of that re-solve.
    pub relaxed_iterations: usize,
    /// The relaxed problem is feasible: the group is part of the conflict.
    pub in_conflict: bool,
    /// The deletion filter kept the group without a verdict: the solve
    /// without it ended neither feasible nor Infeasible (iteration limit,
    /// numerical error), so it may or may not be needed for the conflict.
    pub undecided: bool,
}

/// `nlp` without the blocks of one group (and, for a bounds group, without
/// variable bounds).
struct Relaxed<'a> {
    inner: &'a GaitNlp,
    drop_bounds: bool,
    blocks: Vec<ConstraintBlock>,
    /// Inner row of every kept row.
    keep_rows: Vec<usize>,
    /// Kept Jacobian entries: `(index into the inner values, new row, col)`.
    jac: Vec<(usize, usize, usize)>,
    m_inner: usize,
    /// Jacobian entries of the inner problem.
    nnz_inner: usize,
}

impl<'a> Relaxed<'a> {
    /// `inner` without the blocks of the groups in `dropped`.
    fn new(inner: &'a GaitNlp, dropped: &[usize]) -> Self {
        let mut blocks = Vec::new();
        let mut keep_rows = Vec::new();
        let mut new_row = vec![usize::MAX; inner.num_rows()];
        let mut r = 0;
        for b in inner.block_list() {
            let n = b.rows();
            if !dropped.contains(&(b.tag as usize)) {
                blocks.push(b.clone());
                for (i, slot) in new_row.iter_mut().enumerate().skip(r).take(n) {
                    *slot = keep_rows.len();
                    keep_rows.push(i);
                }
            }
            r += n;
        }
        let inner_jac = inner.jacobian_structure();
        let nnz_inner = inner_jac.len();
        let jac = inner_jac
            .into_iter()
            .enumerate()
            .filter(|(_, (row, _))| new_row[*row] != usize::MAX)
            .map(|(k, (row, col))| (k, new_row[row], col))
            .collect();
        Relaxed {
            inner,
            drop_bounds: dropped
                .iter()
                .any(|&g| inner.groups[g].kind == GroupKind::Bounds),
            blocks,
            keep_rows,
            jac,
            m_inner: inner.num_rows(),
            nnz_inner,
        }
    }

    /// Per group of `inner`: `(group, rows, largest violation)` of the
    /// kept rows at `sol` (a solution of this relaxed problem), as
    /// [`group_violations`] gives them for the full problem; dropped groups
    /// are left out.
    fn group_violations(&self, sol: &Solution) -> Vec<(usize, usize, f64)> {
        let ng = self.inner.groups.len();
        let mut rows = vec![0usize; ng];
        let mut worst = vec![0.0f64; ng];
        let mut kept = vec![false; ng];
        for (b, v) in self.blocks.iter().zip(&sol.block_violations) {
            let g = b.tag as usize;
            kept[g] = true;
            rows[g] += b.rows();
            if v.max_violation > worst[g] || v.max_violation.is_nan() {
                worst[g] = v.max_violation;
            }
        }
        let bound_viol = if self.drop_bounds {
            None
        } else {
            Some(self.bound_violation(sol))
        };
        (0..ng)
            .filter_map(|g| {
                if self.inner.groups[g].kind == GroupKind::Bounds {
                    bound_viol.map(|v| (g, 0, v))
                } else {
                    kept[g].then_some((g, rows[g], worst[g]))
                }
            })
            .collect()
    }

    fn bound_violation(&self, sol: &Solution) -> f64 {
        let (lo, hi) = self.inner.bounds();
        sol.x
            .iter()
            .zip(lo.iter().zip(hi))
            .map(|(&v, (&l, &u))| (l - v).max(v - u).max(0.0))
            .fold(0.0, f64::max)
    }

    /// Largest violation of the kept rows and bounds at `sol`.
    fn violation(&self, sol: &Solution) -> f64 {
        let rows = sol
            .block_violations
            .iter()
            .map(|v| v.max_violation)
            .fold(
                0.0,
                |m: f64, v| if v.is_nan() { f64::NAN } else { m.max(v) },
            );
        if self.drop_bounds {
            return rows;
        }
        rows.max(self.bound_violation(sol))
    }
}

impl Nlp for Relaxed<'_> {
    fn num_variables(&self) -> usize {
        self.inner.num_variables()
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        if self.drop_bounds {
            lower.fill(f64::NEG_INFINITY);
            upper.fill(f64::INFINITY);
        } else {
            self.inner.variable_bounds(lower, upper);
        }
    }
    /// The NLP's initial point pushed into the interior of its variable
    /// bounds by [`BOUND_PUSH`] of each range. A guess at a bound is often
    /// a singular point of the kinematic rows (a knee stretched to its
    /// 0 rad limit is where the hip-foot distance is at its maximum and its
    /// gradient vanishes), where the linearisation cannot reduce a
    /// violation and an SQP would stop at once.
    fn initial_point(&self, x0: &mut [f64]) {
        self.inner.initial_point(x0);
        let (lo, hi) = self.inner.bounds();
        for ((x, &l), &u) in x0.iter_mut().zip(lo).zip(hi) {
            if l.is_finite() && u.is_finite() && u > l {
                let push = BOUND_PUSH * (u - l);
                *x = x.clamp(l + push, u - push);
            }
        }
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        self.blocks.clone()
    }
    fn objective(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn gradient(&self, _x: &[f64], grad: &mut [f64]) {
        grad.fill(0.0);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        let mut all = vec![0.0; self.m_inner];
        self.inner.constraints(x, &mut all);
        for (o, &i) in g.iter_mut().zip(&self.keep_rows) {
            *o = all[i];
        }
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac.iter().map(|&(_, r, c)| (r, c)).collect()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        let mut all = vec![0.0; self.nnz_inner];
        self.inner.jacobian_values(x, &mut all);
        for (o, &(k, _, _)) in values.iter_mut().zip(&self.jac) {
            *o = all[k];
        }
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.hessian_structure()
    }
}

/// What [`diagnose`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    /// The groups [`Suspect::group`] indexes: the NLP's, and with
    /// [`Diagnosis::kinematic`] also the `contact` groups of
    /// [`GaitNlp::kinematic`] after them.
    pub groups: Vec<Group>,
    /// The candidate groups, conflict first (see the module docs).
    pub suspects: Vec<Suspect>,
    /// The kinematic relaxation (every group that reads the node dynamics
    /// dropped, see [`GaitNlp::group_reads_dynamics`]) has no feasible
    /// point either: the conflict is among the kinematic constraints, and
    /// the suspects were tested within that relaxation. Since it is a
    /// relaxation, the full problem is infeasible too.
    pub kinematic: bool,
    /// Largest violation at the relaxation's final point.
    pub kinematic_violation: Option<f64>,
}

/// Runs the relaxed solve of `relaxed` and returns (violation, iterations).
fn relaxed_solve(
    relaxed: &Relaxed,
    backend: Backend,
    opts: &Options,
) -> Option<(f64, usize, Solution)> {
    let s = run_backend(backend, relaxed, opts).ok()?;
    Some((relaxed.violation(&s), s.iterations, s))
}

/// Tests each candidate `(group, rows, violation)` by re-solving with it
/// dropped besides `base` (see the module docs).
fn filter(
    nlp: &GaitNlp,
    base: &[usize],
    mut cands: Vec<(usize, usize, f64)>,
    backend: Backend,
    opts: &Options,
) -> Vec<Suspect> {
    cands.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
    let mut out: Vec<Suspect> = cands
        .into_iter()
        .map(|(group, rows, violation)| {
            let mut dropped = base.to_vec();
            dropped.push(group);
            let relaxed = Relaxed::new(nlp, &dropped);
            let (relaxed_violation, relaxed_iterations) =
                match relaxed_solve(&relaxed, backend, opts) {
                    Some((v, it, _)) => (Some(v), it),
                    None => (None, 0),
                };
            Suspect {
                group,
                rows,
                violation,
                relaxed_violation,
                relaxed_iterations,
                in_conflict: relaxed_violation.is_some_and(|v| v <= FEASIBLE),
                undecided: false,
            }
        })
        .collect();
    out.sort_by(|a, b| {
        b.in_conflict
            .cmp(&a.in_conflict)
            .then(b.violation.total_cmp(&a.violation))
            .then(a.group.cmp(&b.group))
    });
    out
}

/// The deletion filter on an infeasible relaxation (`nlp` without the
/// groups `base`): every candidate group in turn, the least violated
/// first, is dropped for good when the problem stays infeasible without it
/// (and the groups dropped before), and kept otherwise. Only the solver's
/// verdict Infeasible drops a group; a solve that ends without a feasible
/// point but without that verdict keeps it as [`Suspect::undecided`], so
/// the kept groups stay infeasible together. Those found necessary (the
/// others are feasible without them) are [`Suspect::in_conflict`]; with no
/// undecided group the kept set is irreducible.
fn deletion_filter(
    nlp: &GaitNlp,
    base: &[usize],
    mut cands: Vec<(usize, usize, f64)>,
    backend: Backend,
    opts: &Options,
) -> Vec<Suspect> {
    cands.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)));
    let mut dropped = base.to_vec();
    let mut out = Vec::new();
    let mut opts = opts.clone();
    opts.max_iterations = opts.max_iterations.max(RELAXED_ITERATIONS);
    for (group, rows, violation) in cands {
        dropped.push(group);
        let relaxed = Relaxed::new(nlp, &dropped);
        let solved = run_backend(backend, &relaxed, &opts).ok();
        let relaxed_violation = solved.as_ref().map(|s| relaxed.violation(s));
        let relaxed_iterations = solved.as_ref().map_or(0, |s| s.iterations);
        // Dropped for good only on the solver's verdict Infeasible: a solve
        // that stops short (iteration limit, numerical error) keeps the
        // group, so that the kept set stays infeasible.
        let still_infeasible = solved
            .as_ref()
            .is_some_and(|s| s.status == SolveStatus::Infeasible)
            && relaxed_violation.is_some_and(|v| v > FEASIBLE);
        let in_conflict = relaxed_violation.is_some_and(|v| v <= FEASIBLE);
        if !still_infeasible {
            dropped.pop();
        }
        out.push(Suspect {
            group,
            rows,
            violation,
            relaxed_violation,
            relaxed_iterations,
            in_conflict,
            undecided: !in_conflict && !still_infeasible,
        });
    }
    out.retain(|s| s.in_conflict || s.undecided || s.violation > FEASIBLE);
    out.sort_by(|a, b| {
        b.in_conflict
            .cmp(&a.in_conflict)
            .then(b.undecided.cmp(&a.undecided))
            .then(b.violation.total_cmp(&a.violation))
            .then(a.group.cmp(&b.group))
    });
    out
}

/// Ranks the groups violated at `sol` (a failed solve of `nlp`) by
/// re-solving without each (see the module docs). `tol` is the violation
/// above which a group is a candidate; `opts` and `backend` are those of
/// the failed solve (pass `opts` without a log).
pub fn diagnose(
    p: &ir::Problem,
    nlp: &GaitNlp,
    sol: &Solution,
    tol: f64,
    backend: Backend,
    opts: &Options,
) -> Diagnosis {
    let mut kin_violation = None;
    if let Ok(mut full) = RobotModel::from_ir(p)
        .map_err(LowerError::from)
        .and_then(|r| GaitNlp::kinematic(p, r))
        && full.num_variables() == nlp.num_variables()
    {
        full.x0.clone_from(&nlp.x0);
        let dynamic: Vec<usize> = (0..full.groups.len())
            .filter(|&g| full.group_reads_dynamics(g))
            .collect();
        let kin = Relaxed::new(&full, &dynamic);
        if let Some((v, _, ksol)) = relaxed_solve(&kin, backend, opts) {
            kin_violation = Some(v);
            if v > FEASIBLE {
                let cands = kin.group_violations(&ksol);
                return Diagnosis {
                    suspects: deletion_filter(&full, &dynamic, cands, backend, opts),
                    groups: full.groups,
                    kinematic: true,
                    kinematic_violation: Some(v),
                };
            }
        }
    }
    let cands = group_violations(nlp, sol)
        .into_iter()
        .filter(|&(_, _, v)| v > tol || v.is_nan())
        .collect();
    Diagnosis {
        suspects: filter(nlp, &[], cands, backend, opts),
        groups: nlp.groups.clone(),
        kinematic: false,
        kinematic_violation: kin_violation,
    }
}
