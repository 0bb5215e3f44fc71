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
//! problem (zero objective). This problem is small and nearly separable
//! by node. Its constraints are a subset of the full problem's, so when it
//! has no feasible point neither has the full problem, and the conflict
//! lies among the kinematic constraints: the deletion filter below then
//! runs within the relaxation. Otherwise the whole problem is solved as a
//! feasibility problem; a feasible point there means the failed solve is
//! the optimiser's failure (iteration limit, say), not the spec's, and
//! nothing is blamed. Only when that finds no feasible point either does
//! the single-removal test run on the full problem.
//!
//! # Starts and verdicts
//!
//! Every relaxed solve is a local solve, so it tries several starts until
//! one gives a feasible point: the initial point and the failed solve's
//! final point, each pushed 5 % into the variable bounds (a knee stretched
//! to its 0 rad limit is a stationary point of a leg-reach violation, where
//! an SQP cannot move), then the initial point as it is. A problem counts
//! as infeasible when no start gives a point within [`FEASIBLE`] and one
//! ended with the solver's verdict Infeasible; a solve that stops short
//! (iteration limit, numerical error) proves nothing either way.
//!
//! # The deletion filter (kinematic relaxation)
//!
//! The candidates (every kept group) are dropped one at a time, the least
//! violated first: a group is dropped for good when the rest is still
//! infeasible, and kept otherwise. A kept group whose removal gave a
//! feasible point is in the conflict (E0901); one kept without a verdict is
//! undecided (W0901). With no undecided group the kept groups are an
//! irreducible infeasible set.
//!
//! # The single-removal test (full problem)
//!
//! 1. candidates are the groups violated by more than the tolerance at the
//!    failed solve's final point;
//! 2. for each candidate `G`, the problem is solved again with `G` removed
//!    (its rows dropped; for a bounds group, every variable bound dropped)
//!    and a zero objective, same backend and options;
//! 3. `G` is in the conflict when that problem is feasible.
//!
//! A group whose removal makes the problem feasible is necessary for the
//! infeasibility. The test is one-sided: a relaxed solve that ends without
//! a feasible point does not prove the relaxed problem infeasible, so such
//! a group is reported as violated, not as innocent. The result lists the
//! conflict groups first, by their violation at the final point, then the
//! other violated groups.

use std::cell::Cell;
use std::time::{Duration, Instant};

use humanoid_nlp::{ConstraintBlock, Nlp, Options, Solution, SolveStatus};

use crate::ir::{self, Backend};
use crate::lower::{GaitNlp, Group, GroupKind, LowerError, RobotModel};
use crate::solve::progress::{Stage, StageHook};
use crate::solve::run::{block_tally, bound_violation, group_violations, run_backend};

/// Iteration limit of each relaxed solve (the kinematic problems settle in
/// tens of iterations).
const RELAXED_ITERATIONS: usize = 300;

/// Wall-time limit of each relaxed solve (s): a feasibility solve of the
/// whole problem is as large as the failed solve.
const RELAXED_SECONDS: f64 = 60.0;

/// Default wall-time budget of a whole diagnosis (s; `compile
/// --diagnosis-seconds`). Its relaxed solves (up to
/// three starts for each of the kinematic relaxation, the whole problem
/// and every candidate group) stop being started once it is spent, and
/// each gets at most what is left ([`Diagnosis::incomplete`]). Without it, the SQP's failure on tud17's
/// half stride was followed by an hour of silent relaxed solves.
pub const DIAGNOSIS_SECONDS: f64 = 240.0;

/// Relative distance from a variable's bounds of the relaxed solves'
/// starting points (see [`pushed`]).
const BOUND_PUSH: f64 = 0.05;

/// Largest violation of a relaxed problem that counts as feasible.
pub const FEASIBLE: f64 = 1e-6;

/// One candidate group and what relaxing it did.
#[derive(Clone, Debug, PartialEq)]
pub struct Suspect {
    /// Index into [`Diagnosis::groups`].
    pub group: usize,
    /// Rows of the group.
    pub rows: usize,
    /// Its largest violation at the final point (of the kinematic
    /// relaxation, or of the failed solve).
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

/// `nlp` without the blocks of some groups (and, with a bounds group among
/// them, without variable bounds), as a feasibility problem from `start`.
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
    /// Starting point of the solve.
    start: Vec<f64>,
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
            start: inner.x0.clone(),
        }
    }

    /// Per group of `inner`: `(group, rows, largest violation)` of the
    /// kept rows at `sol` (a solution of this relaxed problem), as
    /// [`group_violations`] gives them for the full problem; dropped groups
    /// are left out.
    fn group_violations(&self, sol: &Solution) -> Vec<(usize, usize, f64)> {
        let tally = block_tally(self.inner.groups.len(), &self.blocks, &sol.block_violations);
        let bound_viol = (!self.drop_bounds).then(|| self.bound_violation(sol));
        tally
            .into_iter()
            .enumerate()
            .filter_map(|(g, t)| {
                if self.inner.groups[g].kind == GroupKind::Bounds {
                    bound_viol.map(|v| (g, 0, v))
                } else {
                    t.map(|(rows, worst)| (g, rows, worst))
                }
            })
            .collect()
    }

    fn bound_violation(&self, sol: &Solution) -> f64 {
        let (lo, hi) = self.inner.bounds();
        bound_violation(lo, hi, &sol.x)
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
    fn initial_point(&self, x0: &mut [f64]) {
        x0.copy_from_slice(&self.start);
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
    /// `Some(largest violation at its least violated final point)` when
    /// the kinematic relaxation (every group that reads the node dynamics
    /// dropped, see [`GaitNlp::group_reads_dynamics`]) has no feasible
    /// point either: the conflict is among the kinematic constraints, and
    /// the suspects were tested within that relaxation. Since it is a
    /// relaxation, the full problem is infeasible too.
    pub kinematic: Option<f64>,
    /// The whole problem, solved as a feasibility problem (zero objective)
    /// from the failed solve's final point or the initial point, has a
    /// feasible point: `(largest violation, iterations)`. The failed solve
    /// did not find the optimum, but the spec is not infeasible, and there
    /// are no suspects.
    pub feasible: Option<(f64, usize)>,
    /// The budget [`DIAGNOSIS_SECONDS`] ran out before every relaxed solve
    /// ran: the verdicts are those of the solves run by then, and a group
    /// whose solve did not run has none (no relaxed violation).
    pub incomplete: bool,
}

/// `x` pushed into the interior of `nlp`'s variable bounds by
/// [`BOUND_PUSH`] of each range. A start at a bound is often a singular
/// point of the kinematic rows (a knee stretched to its 0 rad limit is
/// where the hip-foot distance is at its maximum and its gradient
/// vanishes), where the linearisation cannot reduce a violation and an SQP
/// stops at once.
fn pushed(nlp: &GaitNlp, x: &[f64]) -> Vec<f64> {
    let (lo, hi) = nlp.bounds();
    x.iter()
        .zip(lo.iter().zip(hi))
        .map(|(&x, (&l, &u))| {
            if l.is_finite() && u.is_finite() && u > l {
                let push = BOUND_PUSH * (u - l);
                x.clamp(l + push, u - push)
            } else {
                x
            }
        })
        .collect()
}

/// How the relaxed solves run: backend, options and the starting points
/// tried in turn.
struct Settle<'o> {
    backend: Backend,
    opts: &'o Options,
    starts: Vec<Vec<f64>>,
    /// End of the diagnosis's budget ([`DIAGNOSIS_SECONDS`]); set when a
    /// solve was skipped for it.
    deadline: (Instant, &'o Cell<bool>),
    /// Told which relaxed solve starts.
    stage: Option<StageHook>,
}

/// Which relaxed problem of a step of the diagnosis [`Settle::run`]
/// solves: the `k`-th (from 1) of `n`, without what the text says.
struct Which(usize, usize, String);

impl Which {
    /// The relaxed problem of candidate `i` (from 0) of `n` in `nlp`,
    /// without `group`.
    fn group(i: usize, n: usize, nlp: &GaitNlp, group: usize) -> Self {
        let g = &nlp.groups[group];
        Which(i + 1, n, format!("`{}` ({})", g.name, g.what))
    }
}

/// Outcome of [`Settle::run`].
struct Settled {
    violation: f64,
    iterations: usize,
    /// No start gave a feasible point, and at least one ended with the
    /// solver's verdict Infeasible (others may have stopped short).
    infeasible: bool,
    solution: Solution,
}

impl Settle<'_> {
    /// Solves `nlp` without the groups `dropped` (a feasibility problem)
    /// from each start in turn until one gives a feasible point. A local
    /// solver's Infeasible is a statement about the start it ran from;
    /// trying the others guards the verdict. Gives the least violated
    /// final point, the iterations of all the solves run, and `None` if no
    /// solve ran.
    fn run(&self, nlp: &GaitNlp, dropped: &[usize], which: Which) -> Option<Settled> {
        let mut relaxed = Relaxed::new(nlp, dropped);
        let mut out: Option<Settled> = None;
        let mut iterations = 0;
        let Which(k, n, without) = which;
        for (i, start) in self.starts.iter().enumerate() {
            let (deadline, spent) = self.deadline;
            let left = deadline
                .saturating_duration_since(Instant::now())
                .as_secs_f64();
            if left <= 0.0 {
                spent.set(true);
                break;
            }
            relaxed.start.clone_from(start);
            if let Some(hook) = &self.stage {
                hook(Stage::Relaxed {
                    k,
                    n,
                    without: without.clone(),
                    start: i + 1,
                    starts: self.starts.len(),
                });
            }
            let opts = Options {
                time_limit: Some(self.opts.time_limit.unwrap_or(f64::INFINITY).min(left)),
                ..self.opts.clone()
            };
            let Ok(s) = run_backend(self.backend, &relaxed, &opts) else {
                continue;
            };
            iterations += s.iterations;
            let violation = relaxed.violation(&s);
            let infeasible = s.status == SolveStatus::Infeasible && violation > FEASIBLE;
            let infeasible = infeasible || out.as_ref().is_some_and(|o| o.infeasible);
            let done = violation <= FEASIBLE;
            // Keep the least violated final point (the one a report shows).
            match &mut out {
                Some(o) if o.violation <= violation => {
                    o.iterations = iterations;
                    o.infeasible = infeasible;
                }
                _ => {
                    out = Some(Settled {
                        violation,
                        iterations,
                        infeasible,
                        solution: s,
                    });
                }
            }
            if done {
                break;
            }
        }
        out
    }
}

/// Tests each candidate `(group, rows, violation)` by re-solving with it
/// dropped besides `base` (see the module docs).
fn filter(
    nlp: &GaitNlp,
    base: &[usize],
    mut cands: Vec<(usize, usize, f64)>,
    settle: &Settle,
) -> Vec<Suspect> {
    cands.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
    let n = cands.len();
    let mut out: Vec<Suspect> = cands
        .into_iter()
        .enumerate()
        .map(|(i, (group, rows, violation))| {
            let mut dropped = base.to_vec();
            dropped.push(group);
            let r = settle.run(nlp, &dropped, Which::group(i, n, nlp, group));
            Suspect {
                group,
                rows,
                violation,
                relaxed_violation: r.as_ref().map(|r| r.violation),
                relaxed_iterations: r.as_ref().map_or(0, |r| r.iterations),
                in_conflict: r.as_ref().is_some_and(|r| r.violation <= FEASIBLE),
                undecided: false,
            }
        })
        .collect();
    rank(&mut out);
    out
}

/// The deletion filter on an infeasible relaxation (`nlp` without the
/// groups `base`): every candidate group in turn, the least violated
/// first, is dropped for good when the problem stays infeasible without it
/// (and the groups dropped before), and kept otherwise. Only the solver's
/// verdict Infeasible (from one start, none feasible) drops a group; a
/// solve that ends without a feasible point but without that verdict keeps
/// it as [`Suspect::undecided`], so the kept groups stay infeasible
/// together.
/// Those found necessary (the others are feasible without them) are
/// [`Suspect::in_conflict`]; with no undecided group the kept set is
/// irreducible.
fn deletion_filter(
    nlp: &GaitNlp,
    base: &[usize],
    mut cands: Vec<(usize, usize, f64)>,
    settle: &Settle,
) -> Vec<Suspect> {
    cands.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)));
    let mut dropped = base.to_vec();
    let mut out = Vec::new();
    let n = cands.len();
    for (i, (group, rows, violation)) in cands.into_iter().enumerate() {
        dropped.push(group);
        let r = settle.run(nlp, &dropped, Which::group(i, n, nlp, group));
        let still_infeasible = r.as_ref().is_some_and(|r| r.infeasible);
        let in_conflict = r.as_ref().is_some_and(|r| r.violation <= FEASIBLE);
        if !still_infeasible {
            dropped.pop();
        }
        out.push(Suspect {
            group,
            rows,
            violation,
            relaxed_violation: r.as_ref().map(|r| r.violation),
            relaxed_iterations: r.as_ref().map_or(0, |r| r.iterations),
            in_conflict,
            undecided: !in_conflict && !still_infeasible,
        });
    }
    out.retain(|s| s.in_conflict || s.undecided || s.violation > FEASIBLE);
    rank(&mut out);
    out
}

/// Report order: the conflict first, then the undecided groups, each by
/// violation at the final point.
fn rank(out: &mut [Suspect]) {
    out.sort_by(|a, b| {
        b.in_conflict
            .cmp(&a.in_conflict)
            .then(b.undecided.cmp(&a.undecided))
            .then(b.violation.total_cmp(&a.violation))
            .then(a.group.cmp(&b.group))
    });
}

/// How the relaxed solves of [`diagnose`] run.
pub struct DiagnoseOptions<'a> {
    /// The failed solve's backend.
    pub backend: Backend,
    /// The failed solve's options; their log, if any, gets the relaxed
    /// solves' iteration lines.
    pub opts: &'a Options,
    /// The wall time (s) the relaxed solves may take in all
    /// ([`DIAGNOSIS_SECONDS`] by default).
    pub seconds: f64,
    /// Called as each relaxed solve starts ([`Stage::Relaxed`]).
    pub stage: Option<StageHook>,
}

/// Ranks the groups violated at `sol` (a failed solve of `nlp`) by
/// re-solving without each (see the module docs). `tol` is the violation
/// above which a group is a candidate.
pub fn diagnose(
    p: &ir::Problem,
    nlp: &GaitNlp,
    sol: &Solution,
    tol: f64,
    run: &DiagnoseOptions<'_>,
) -> Diagnosis {
    let DiagnoseOptions {
        backend,
        opts,
        seconds,
        ..
    } = *run;
    let mut budget = opts.clone();
    budget.max_iterations = RELAXED_ITERATIONS;
    budget.time_limit = Some(RELAXED_SECONDS);
    // Starts: the initial point and the failed solve's final point, each
    // pushed into the bounds, then the initial point as it is.
    let spent = Cell::new(false);
    let settle = Settle {
        backend,
        opts: &budget,
        starts: vec![pushed(nlp, &nlp.x0), pushed(nlp, &sol.x), nlp.x0.clone()],
        deadline: (
            Instant::now()
                + Duration::from_secs_f64(if seconds > 0.0 { seconds.min(1e9) } else { 0.0 }),
            &spent,
        ),
        stage: run.stage.clone(),
    };
    if let Ok(kin) = RobotModel::from_ir(p)
        .map_err(LowerError::from)
        .and_then(|r| GaitNlp::kinematic(p, r))
        && kin.num_variables() == nlp.num_variables()
    {
        let dynamic: Vec<usize> = (0..kin.groups.len())
            .filter(|&g| kin.group_reads_dynamics(g))
            .collect();
        let without = "the dynamics, forces and contact conditions (the kinematic relaxation)";
        if let Some(r) = settle.run(&kin, &dynamic, Which(1, 1, without.into()))
            && r.infeasible
        {
            let cands = Relaxed::new(&kin, &dynamic).group_violations(&r.solution);
            return Diagnosis {
                suspects: deletion_filter(&kin, &dynamic, cands, &settle),
                groups: kin.groups,
                kinematic: Some(r.violation),
                feasible: None,
                incomplete: spent.get(),
            };
        }
    }
    // The full problem as a feasibility problem, from the failed solve's
    // final point first: a feasible point means the failed solve was the
    // optimiser's failure, not the spec's.
    let whole = Settle {
        starts: vec![pushed(nlp, &sol.x), pushed(nlp, &nlp.x0)],
        ..settle
    };
    let without = "the objective (the whole problem for feasibility)";
    if let Some(r) = whole.run(nlp, &[], Which(1, 1, without.into()))
        && r.violation <= FEASIBLE
    {
        return Diagnosis {
            suspects: Vec::new(),
            groups: nlp.groups.clone(),
            kinematic: None,
            feasible: Some((r.violation, r.iterations)),
            incomplete: spent.get(),
        };
    }
    let cands = group_violations(nlp, sol)
        .into_iter()
        .filter(|&(_, _, v)| v > tol || v.is_nan())
        .collect();
    Diagnosis {
        suspects: filter(nlp, &[], cands, &whole),
        groups: nlp.groups.clone(),
        kinematic: None,
        feasible: None,
        incomplete: spent.get(),
    }
}
