//! Driving the solver: lower, initial guess, optional coarse-grid passes
//! (DIRCOL's successive refinement: solve with about half the nodes per
//! phase of the next grid, interpolate, and so on up to the spec's grid),
//! optional adaptive mesh refinement after it ([`super::mesh`]: split the
//! intervals whose 1 kHz verification exceeds the spec's `mesh_tolerance`,
//! interpolate, solve again), then the [`SolvedGait`].

use std::time::Instant;

use humanoid_dynamics::Data;
use humanoid_nlp::{LogSink, Nlp, Options, Solution};
use nalgebra::DVector;

use super::progress::{Stage, StageHook};
use super::{
    BlockReport, CostTermValue, FootInfo, FootShape, GaitStatus, NlpDims, NodeState,
    PhaseTrajectory, RobotInfo, SolvedGait, SpecSpan, Wrench,
};
use crate::ir;
use crate::lower::{GaitNlp, GroupKind, LowerError, RobotModel};
use crate::source::{Sources, SrcSpan};

/// Options of a solve beyond the spec's own.
#[derive(Clone, Default)]
pub struct SolveOptions {
    /// Backend, overriding the spec.
    pub backend: Option<ir::Backend>,
    /// Iteration log.
    pub log: Option<LogSink>,
    /// Refinement passes, overriding the spec.
    pub refine: Option<usize>,
    /// A previous solution to start from, overriding the spec's guess.
    pub guess: Option<SolvedGait>,
    /// Wall-clock budget (s) of all the solves together; a solve still
    /// running at its end stops with [`GaitStatus::TimeLimit`].
    pub time_limit: Option<f64>,
    /// Called with each grid's problem and result as its solve succeeds
    /// (the spec's grid, then every refined one).
    pub checkpoint: Option<Checkpoint>,
    /// A flag that stops the solves when set ([`GaitStatus::Interrupted`];
    /// `compile` sets it on Ctrl-C).
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Called with each round of the adaptive mesh refinement as it is
    /// measured or its solve fails (as the iteration log's `mesh round`
    /// lines).
    pub mesh_round: Option<MeshHook>,
    /// Called as each solve starts, with which one it is (the progress
    /// display, [`super::progress`]).
    pub stage: Option<StageHook>,
}

/// See [`SolveOptions::mesh_round`]: the round's index, the round, and
/// the names of the phases its nodes count.
pub type MeshHook = std::sync::Arc<dyn Fn(usize, &super::mesh::MeshRound, &[String]) + Send + Sync>;

/// See [`SolveOptions::checkpoint`].
pub type Checkpoint = std::sync::Arc<dyn Fn(&ir::Problem, &SolvedGait) + Send + Sync>;

/// Why a solve could not run (how it ended is a status, not an error).
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// Lowering failed.
    #[error(transparent)]
    Lower(#[from] LowerError),
    /// The NLP structure was rejected by the solver (a lowering bug).
    #[error("the solver rejected the NLP structure: {0}")]
    Problem(#[from] humanoid_nlp::ProblemError),
    /// The IPOPT backend was asked for but not compiled in.
    #[error("this build has no IPOPT backend (build with `--features ipopt`)")]
    NoIpopt,
    /// The initial-guess file could not be read.
    #[error("initial guess {path}: {message}")]
    Guess {
        /// File.
        path: String,
        /// Reason.
        message: String,
    },
}

/// Result of [`solve_problem`]: the solved gait and the NLP it came from.
pub struct Solved {
    /// The hand-off to `emit`.
    pub gait: SolvedGait,
    /// The problem on the final grid: the spec's, with the refined node
    /// times of [`ir::Phase::mesh`] after adaptive refinement.
    pub problem: ir::Problem,
    /// The lowered NLP (final grid).
    pub nlp: GaitNlp,
    /// The raw solver result.
    pub solution: Solution,
    /// The time limit or the interrupt stopped a solve: the result is the
    /// last grid that solved, or the stopped solve's final iterate when
    /// none did.
    pub stopped: bool,
}

/// Lowers `p` and builds its initial guess (without solving).
pub fn lower_with_guess(
    p: &ir::Problem,
    guess: Option<&SolvedGait>,
) -> Result<GaitNlp, SolveError> {
    let robot = RobotModel::from_ir(p).map_err(LowerError::from)?;
    let mut nlp = GaitNlp::new(p, robot)?;
    crate::guess::heuristic(p, &mut nlp);
    if let Some(g) = guess {
        crate::guess::from_solution(&mut nlp, g);
    } else if let ir::InitialGuess::File(path) = &p.solver.initial_guess {
        let text = std::fs::read_to_string(path).map_err(|e| SolveError::Guess {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let prev: SolvedGait = serde_json::from_str(&text).map_err(|e| SolveError::Guess {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        crate::guess::from_solution(&mut nlp, &prev);
    }
    Ok(nlp)
}

/// Solves `nlp` with `backend` (an error without the `ipopt` feature for
/// IPOPT).
pub(crate) fn run_backend(
    backend: ir::Backend,
    nlp: &dyn Nlp,
    opts: &Options,
) -> Result<Solution, SolveError> {
    match backend {
        ir::Backend::Sqp => Ok(humanoid_nlp::sqp::solve(nlp, opts)?),
        ir::Backend::Ipopt => {
            #[cfg(feature = "ipopt")]
            {
                Ok(humanoid_nlp::ipopt::solve(nlp, opts)?)
            }
            #[cfg(not(feature = "ipopt"))]
            {
                let _ = (nlp, opts);
                Err(SolveError::NoIpopt)
            }
        }
    }
}

/// Solver options from the spec.
pub fn nlp_options(p: &ir::Problem, log: Option<LogSink>) -> Options {
    Options {
        tolerance: p.solver.tolerance,
        acceptable_tolerance: (p.solver.tolerance * 100.0).max(1e-6),
        constraint_tolerance: p.solver.tolerance,
        max_iterations: p.solver.max_iterations,
        log,
        ..Options::default()
    }
}

/// Lowers, guesses, refines and solves `p`.
pub fn solve_problem(
    p: &ir::Problem,
    sources: Option<&Sources>,
    opts: &SolveOptions,
) -> Result<Solved, SolveError> {
    let start = Instant::now();
    let backend = opts.backend.unwrap_or(p.solver.backend);
    let nlp_opts = Options {
        interrupt: opts.interrupt.clone(),
        ..nlp_options(p, opts.log.clone())
    };
    // The solver options with the time left of the budget.
    let left = |o: &Options| Options {
        time_limit: opts
            .time_limit
            .map(|t| (t - start.elapsed().as_secs_f64()).max(0.0)),
        ..o.clone()
    };
    let out_of_time = || {
        nlp_opts.interrupted()
            || opts
                .time_limit
                .is_some_and(|t| start.elapsed().as_secs_f64() >= t)
    };
    let stops = |s: GaitStatus| matches!(s, GaitStatus::TimeLimit | GaitStatus::Interrupted);
    let checkpoint = |p: &ir::Problem, g: &SolvedGait| {
        if let Some(c) = &opts.checkpoint {
            c(p, g);
        }
    };
    let stage = |s: Stage| {
        if let Some(hook) = &opts.stage {
            hook(s);
        }
    };
    let last_round = p.discretization.mesh_tolerance.map(|_| MAX_MESH_ROUNDS);
    let refine = opts.refine.unwrap_or(p.discretization.refine);
    let mut guess = opts.guess.clone();
    // Coarse passes: each halves the nodes of every phase of the next.
    for pass in (1..=refine).rev() {
        let mut coarse = p.clone();
        for ph in &mut coarse.gait.phases {
            let mut n = ph.nodes;
            for _ in 0..pass {
                n = n.div_ceil(2).max(3);
            }
            ph.nodes = n;
        }
        let nlp = lower_with_guess(&coarse, guess.as_ref())?;
        stage(Stage::Coarse {
            pass: refine + 1 - pass,
            of: refine,
            nodes: coarse.gait.nodes(),
        });
        let sol = run_backend(backend, &nlp, &left(&nlp_opts))?;
        guess = Some(build_gait(&coarse, sources, &nlp, &sol, backend, 0.0));
    }
    let mut nlp = lower_with_guess(p, guess.as_ref())?;
    stage(Stage::Round {
        round: 0,
        last: last_round,
        nodes: p.gait.nodes(),
    });
    let mut solution = run_backend(backend, &nlp, &left(&nlp_opts))?;
    let mut problem = p.clone();
    let mut gait = build_gait(&problem, sources, &nlp, &solution, backend, 0.0);
    let mut stopped = stops(gait.status);
    if gait.status.is_success() {
        checkpoint(&problem, &gait);
    }
    // Refine only a solved grid; a refined solve that fails ends the loop
    // with the last one that solved.
    if let Some(tol) = p.discretization.mesh_tolerance
        && solution.status.is_success()
    {
        let max_nodes = node_budget(p);
        let mut rounds = Vec::new();
        loop {
            let ver = crate::verify::verify(
                &problem,
                &nlp,
                &solution.x,
                None,
                crate::verify::DEFAULT_RATE_HZ,
            );
            let errors: Vec<Vec<f64>> = ver
                .phases
                .iter()
                .map(|ph| ph.interval_worst.clone())
                .collect();
            let round = super::mesh::MeshRound::measure(
                nlp.phases.iter().map(|ph| ph.nodes).collect(),
                (solution.iterations, solution.solve_time),
                &errors,
                tol,
            );
            log_line(
                &opts.log,
                &format!(
                    "mesh round {}: nodes {} ({} iterations, {:.1} s), worst interval {:.1e} ({} interval {}), {} above {tol:.0e}",
                    rounds.len(),
                    join_counts(&round.nodes),
                    round.iterations,
                    round.seconds,
                    round.worst,
                    nlp.phases[round.at.0].name,
                    round.at.1,
                    round.above
                ),
            );
            mesh_hook(opts, rounds.len(), &round, &nlp);
            rounds.push(round);
            if rounds.len() > MAX_MESH_ROUNDS {
                break;
            }
            let meshes: Vec<Vec<f64>> = nlp.phases.iter().map(|ph| ph.mesh.clone()).collect();
            let Some(next) = super::mesh::refine(&meshes, &errors, tol, max_nodes) else {
                break;
            };
            let mut finer = problem.clone();
            for (ph, m) in finer.gait.phases.iter_mut().zip(next) {
                ph.nodes = m.len();
                ph.mesh = Some(m);
            }
            if out_of_time() {
                stopped = true;
                break;
            }
            let finer_nlp = lower_with_guess(&finer, Some(&gait))?;
            // The refined grid starts from this grid's solution and
            // multipliers: IPOPT then takes a few iterations where only a
            // few intervals were split, instead of a fresh barrier solve.
            let warm_opts = Options {
                warm_start: Some(finer_nlp.carry_multipliers(
                    &nlp,
                    &solution.constraint_multipliers,
                    &solution.bound_multipliers,
                )),
                ..left(&nlp_opts)
            };
            stage(Stage::Round {
                round: rounds.len(),
                last: last_round,
                nodes: finer.gait.nodes(),
            });
            let finer_sol = run_backend(backend, &finer_nlp, &warm_opts)?;
            let status = finer_sol.status;
            stopped |= stops(status);
            if !status.is_success() {
                // Nothing lost: the last grid that solved stays the result.
                let nodes: Vec<usize> = finer_nlp.phases.iter().map(|ph| ph.nodes).collect();
                log_line(
                    &opts.log,
                    &format!(
                        "mesh round {}: the solve on nodes {} ended {status} after {} iterations; keeping the previous grid",
                        rounds.len(),
                        join_counts(&nodes),
                        finer_sol.iterations
                    ),
                );
                let round = super::mesh::MeshRound {
                    nodes,
                    iterations: finer_sol.iterations,
                    seconds: finer_sol.solve_time,
                    worst: f64::NAN,
                    at: (0, 0),
                    above: 0,
                    failed: Some(status.to_string()),
                };
                mesh_hook(opts, rounds.len(), &round, &finer_nlp);
                rounds.push(round);
                break;
            }
            problem = finer;
            nlp = finer_nlp;
            solution = finer_sol;
            gait = build_gait(&problem, sources, &nlp, &solution, backend, 0.0);
            gait.mesh_rounds = rounds.clone();
            checkpoint(&problem, &gait);
        }
        gait.mesh_rounds = rounds;
    }
    gait.solve_time = start.elapsed().as_secs_f64();
    Ok(Solved {
        gait,
        problem,
        nlp,
        solution,
        stopped,
    })
}

/// Most refinement rounds after the solve on the spec's grid.
pub const MAX_MESH_ROUNDS: usize = 6;

/// Without `max_nodes`, the refinement may grow the grid to this many
/// times the spec's nodes.
pub const DEFAULT_MAX_NODES_FACTOR: usize = 8;

/// The mesh refinement's node budget (all phases): the spec's `max_nodes`,
/// or [`DEFAULT_MAX_NODES_FACTOR`] times its nodes.
pub fn node_budget(p: &ir::Problem) -> usize {
    p.discretization
        .max_nodes
        .unwrap_or(DEFAULT_MAX_NODES_FACTOR * p.gait.nodes())
}

fn join_counts(n: &[usize]) -> String {
    n.iter().map(usize::to_string).collect::<Vec<_>>().join("+")
}

fn mesh_hook(opts: &SolveOptions, index: usize, round: &super::mesh::MeshRound, nlp: &GaitNlp) {
    if let Some(hook) = &opts.mesh_round {
        let names: Vec<String> = nlp.phases.iter().map(|ph| ph.name.clone()).collect();
        hook(index, round, &names);
    }
}

fn log_line(log: &Option<LogSink>, line: &str) {
    if let Some(sink) = log
        && let Ok(mut w) = sink.lock()
    {
        let _ = writeln!(w, "{line}");
    }
}

/// Converts a checker span to a [`SpecSpan`] (line/column from the text).
pub fn spec_span(sources: Option<&Sources>, s: Option<SrcSpan>) -> Option<SpecSpan> {
    let s = s?;
    let (line, col) = sources
        .and_then(|src| src.files.get(s.file.0))
        .map_or((0, 0), |f| line_col(&f.text, s.start));
    Some(SpecSpan {
        start: s.start,
        end: s.end,
        line,
        col,
    })
}

fn line_col(text: &str, offset: usize) -> (u32, u32) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() as u32 + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) as u32 + 1;
    (line, col)
}

/// Per group (of `ngroups`): `(rows, largest violation)` of its blocks
/// among `blocks`, whose violations at a solution are `violations` (same
/// order); `None` for a group without a block there.
pub fn block_tally(
    ngroups: usize,
    blocks: &[humanoid_nlp::ConstraintBlock],
    violations: &[humanoid_nlp::BlockViolation],
) -> Vec<Option<(usize, f64)>> {
    let mut out: Vec<Option<(usize, f64)>> = vec![None; ngroups];
    for (b, v) in blocks.iter().zip(violations) {
        let (rows, worst) = out[b.tag as usize].get_or_insert((0, 0.0));
        *rows += b.rows();
        if v.max_violation > *worst || v.max_violation.is_nan() {
            *worst = v.max_violation;
        }
    }
    out
}

/// Largest violation of the bounds `lo ≤ x ≤ hi`.
pub fn bound_violation(lo: &[f64], hi: &[f64], x: &[f64]) -> f64 {
    x.iter()
        .zip(lo.iter().zip(hi))
        .map(|(&v, (&l, &u))| (l - v).max(v - u).max(0.0))
        .fold(0.0, f64::max)
}

/// The per-group largest violations of `sol` (in group order, bound groups
/// with the largest bound violation of the whole problem).
pub fn group_violations(nlp: &GaitNlp, sol: &Solution) -> Vec<(usize, usize, f64)> {
    let tally = block_tally(nlp.groups.len(), nlp.block_list(), &sol.block_violations);
    let (lo, hi) = nlp.bounds();
    let bound_viol = bound_violation(lo, hi, &sol.x);
    (0..nlp.groups.len())
        .map(|g| {
            if nlp.groups[g].kind == GroupKind::Bounds {
                (g, 0, bound_viol)
            } else {
                let (rows, worst) = tally[g].unwrap_or((0, 0.0));
                (g, rows, worst)
            }
        })
        .collect()
}

/// Builds the [`SolvedGait`] of solution `sol` of `nlp`.
pub fn build_gait(
    p: &ir::Problem,
    sources: Option<&Sources>,
    nlp: &GaitNlp,
    sol: &Solution,
    backend: ir::Backend,
    solve_time: f64,
) -> SolvedGait {
    let r = &nlp.robot;
    let x = &sol.x;
    let (nq, nv, nu) = (r.nq, r.nv, r.nu());
    let mut data = Data::<f64>::new(&r.model);
    let mut phases = Vec::new();
    let mut t0 = 0.0;
    for (pi, ph) in nlp.phases.iter().enumerate() {
        let d = nlp.duration(pi, x);
        let mut nodes = Vec::new();
        for k in 0..ph.nodes {
            let s0 = nlp.node_start(pi, k);
            let q = DVector::from_column_slice(&x[s0..s0 + nq]);
            let v = DVector::from_column_slice(&x[s0 + nq..s0 + nq + nv]);
            let tau = x[s0 + nq + nv..s0 + nq + nv + nu].to_vec();
            let (a, f) = r
                .dynamics(&mut data, &q, &v, &tau, &ph.contacts)
                .unwrap_or_else(|| (DVector::from_element(nv, f64::NAN), DVector::zeros(0)));
            let ws = r.wrenches(&ph.contacts, &f);
            let mut wrenches = vec![None; r.feet.len()];
            for (slot, &fi) in ph.contacts.iter().enumerate() {
                if let Some(w) = ws.get(slot) {
                    wrenches[fi] = Some(Wrench {
                        force: [w[0], w[1], w[2]],
                        torque: [w[3], w[4], w[5]],
                    });
                }
            }
            r.kinematics(&mut data, &q);
            let feet = (0..r.feet.len())
                .map(|fi| {
                    let (pp, _) = r.foot_pose(&data, fi);
                    [pp.x, pp.y, pp.z]
                })
                .collect();
            humanoid_dynamics::com::com_jacobian(&r.model, &mut data, &q);
            let com = data.com;
            let cv = &data.com_jacobian * &v;
            nodes.push(NodeState {
                t: t0 + d * ph.mesh[k],
                q: q.as_slice().to_vec(),
                v: v.as_slice().to_vec(),
                a: a.as_slice().to_vec(),
                tau,
                wrenches,
                feet,
                com: [com.x, com.y, com.z],
                com_vel: [cv[0], cv[1], cv[2]],
            });
        }
        let collocation_error = (0..ph.nodes.saturating_sub(1))
            .map(|k| interval_error(r, &nodes[k], &nodes[k + 1], &ph.contacts))
            .collect();
        phases.push(PhaseTrajectory {
            name: ph.name.clone(),
            contacts: ph.contacts.clone(),
            nodes,
            collocation_error,
        });
        t0 += d;
    }
    let values = nlp.cost_values(x);
    let cost_terms = nlp
        .cost_terms
        .iter()
        .zip(values)
        .map(|(c, v)| CostTermValue {
            name: c.name.clone(),
            weight: c.weight,
            value: v,
            span: spec_span(sources, c.span),
        })
        .collect();
    let violations = group_violations(nlp, sol)
        .into_iter()
        .map(|(g, rows, v)| {
            let grp = &nlp.groups[g];
            BlockReport {
                name: format!("{} ({})", grp.name, grp.what),
                kind: grp.kind.name().to_string(),
                rows,
                max_violation: v,
                span: spec_span(sources, grp.span),
            }
        })
        .collect();
    let periodicity_error = nlp
        .block_list()
        .iter()
        .zip(&sol.block_violations)
        .filter(|(b, _)| b.name.starts_with("periodic["))
        .map(|(_, v)| v.max_violation)
        .fold(0.0, f64::max);
    let dims = dims_of(nlp);
    let robot = RobotInfo {
        name: p.robot.name.clone(),
        q_names: r.q_names.clone(),
        v_names: r.v_names.clone(),
        tau_names: r.act_names.clone(),
        tau_v_index: r.act_v.clone(),
        feet: r
            .feet
            .iter()
            .map(|f| FootInfo {
                name: f.name.clone(),
                link: f.link_name.clone(),
                shape: match f.sole {
                    Some((length, width, _)) => FootShape::Flat { length, width },
                    None => FootShape::Point,
                },
                mu_t: f.mu_t,
            })
            .collect(),
        mass: r.model.total_mass,
    };
    SolvedGait {
        robot,
        phases,
        step_length: p.gait.step,
        duration: t0,
        status: sol.status,
        iterations: sol.iterations,
        solve_time,
        backend: match backend {
            ir::Backend::Sqp => "sqp".into(),
            ir::Backend::Ipopt => "ipopt".into(),
        },
        kkt: sol.kkt,
        objective: sol.objective,
        cost_terms,
        violations,
        dims,
        periodicity_error,
        mesh_rounds: Vec::new(),
        impacts: impacts(p, nlp, x, &mut data),
        clearances: Vec::new(),
    }
}

/// The impulses of each inelastic impact at the solution `x`, at the
/// pre-impact state: the last node of the phase the impact ends.
fn impacts(
    p: &ir::Problem,
    nlp: &GaitNlp,
    x: &[f64],
    data: &mut Data<f64>,
) -> Vec<crate::solve::ImpactReport> {
    let r = &nlp.robot;
    let (nq, nv) = (r.nq, r.nv);
    let mut out = Vec::new();
    let mut t = 0.0;
    for (pi, ph) in nlp.phases.iter().enumerate() {
        t += nlp.duration(pi, x);
        let set = crate::lower::impact_set(p, &nlp.phases, pi);
        if set.is_empty() {
            continue;
        }
        let s0 = nlp.node_start(pi, ph.nodes - 1);
        let q = DVector::from_column_slice(&x[s0..s0 + nq]);
        let v = DVector::from_column_slice(&x[s0 + nq..s0 + nq + nv]);
        let Some(imp) = r.impact(data, &q, &v, &set).map(|i| i.impulses) else {
            continue;
        };
        let feet = set
            .iter()
            .zip(r.wrenches(&set, &imp))
            .map(|(&f, w)| crate::solve::FootImpulse {
                foot: r.feet[f].name.clone(),
                impulse: [w[0], w[1], w[2]],
                moment: [w[3], w[4], w[5]],
                friction_ratio: if w[2] > 0.0 {
                    w[0].hypot(w[1]) / w[2]
                } else {
                    f64::INFINITY
                },
            })
            .collect();
        out.push(crate::solve::ImpactReport {
            after_phase: ph.name.clone(),
            t,
            feet,
        });
    }
    out
}

/// NLP dimensions of `nlp`.
pub fn dims_of(nlp: &GaitNlp) -> NlpDims {
    let mut d = NlpDims {
        variables: nlp.num_variables(),
        jacobian_nonzeros: nlp.jacobian_structure().len(),
        hessian_nonzeros: nlp.hessian_structure().len(),
        ..NlpDims::default()
    };
    for b in nlp.block_list() {
        match &b.kind {
            humanoid_nlp::BlockKind::Equality { rhs } => d.equalities += rhs.len(),
            humanoid_nlp::BlockKind::Inequality { lower, upper } => {
                for (l, u) in lower.iter().zip(upper) {
                    if l == u {
                        d.equalities += 1;
                    } else {
                        d.inequalities += 1;
                    }
                }
            }
            humanoid_nlp::BlockKind::SecondOrderCone { dim } => d.cone_rows += dim,
        }
    }
    d
}

/// Collocation error estimate of one interval: RK4 integration (8 steps)
/// of the contact dynamics from node `a` with the linear torque (`q̇ =
/// Q(q) v`, the base quaternion renormalised after each step), compared
/// with node `b` (infinity norm over q and v).
fn interval_error(r: &RobotModel, a: &NodeState, b: &NodeState, contacts: &[usize]) -> f64 {
    let h = b.t - a.t;
    if h.is_nan() || h <= 0.0 {
        return 0.0;
    }
    let (nq, nv) = (r.nq, r.nv);
    let mut data = Data::<f64>::new(&r.model);
    let f = |s: f64, y: &DVector<f64>, data: &mut Data<f64>| -> DVector<f64> {
        let q = y.rows(0, nq).into_owned();
        let v = y.rows(nq, nv).into_owned();
        let tau: Vec<f64> = a
            .tau
            .iter()
            .zip(&b.tau)
            .map(|(x, z)| x + s * (z - x))
            .collect();
        let acc = r
            .dynamics(data, &q, &v, &tau, contacts)
            .map_or(DVector::from_element(nv, f64::NAN), |d| d.0);
        let mut out = DVector::zeros(nq + nv);
        out.rows_mut(0, nq).copy_from(&r.qdot(&q, &v));
        out.rows_mut(nq, nv).copy_from(&acc);
        out
    };
    let mut y = DVector::zeros(nq + nv);
    y.rows_mut(0, nq).copy_from_slice(&a.q);
    y.rows_mut(nq, nv).copy_from_slice(&a.v);
    let steps = 8;
    let dt = h / steps as f64;
    for i in 0..steps {
        let s = i as f64 / steps as f64;
        let ds = 1.0 / steps as f64;
        let k1 = f(s, &y, &mut data);
        let k2 = f(s + 0.5 * ds, &(&y + &k1 * (0.5 * dt)), &mut data);
        let k3 = f(s + 0.5 * ds, &(&y + &k2 * (0.5 * dt)), &mut data);
        let k4 = f(s + ds, &(&y + &k3 * dt), &mut data);
        y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
        if nq != nv {
            // Floating base: quaternion (x y z w) at q[3..7].
            let norm = y.rows(3, 4).norm();
            if norm > 0.0 {
                for i in 3..7 {
                    y[i] /= norm;
                }
            }
        }
    }
    let dq = (0..nq).map(|i| (y[i] - b.q[i]).abs());
    let dv = (0..nv).map(|i| (y[nq + i] - b.v[i]).abs());
    dq.chain(dv).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// tud17's floating base (nq = nv + 1): over a 10 µs interval a
    /// second-order Taylor step of the dynamics is within 1e-6 of the
    /// estimate's RK4 integration, and moving one velocity of the end node
    /// by 1e-3 shows up as 1e-3: the estimate integrates `q̇ = Q(q) v`, so
    /// it covers a floating base.
    #[test]
    fn the_collocation_error_covers_a_floating_base() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../specs/tud17_half_stride.gait");
        let p = crate::check::check_file(&path).ir.expect("spec checks");
        let nlp = lower_with_guess(&p, None).expect("lowers");
        let r = &nlp.robot;
        assert_ne!(r.nq, r.nv);
        let (nq, nv) = (r.nq, r.nv);
        let contacts = nlp.phases[0].contacts.clone();
        let x = &nlp.x0[nlp.node_start(0, 3)..];
        let q = DVector::from_column_slice(&x[..nq]);
        let v = DVector::from_column_slice(&x[nq..nq + nv]);
        let tau = x[nq + nv..nq + nv + r.nu()].to_vec();
        let mut data = Data::<f64>::new(&r.model);
        let acc = r
            .dynamics(&mut data, &q, &v, &tau, &contacts)
            .expect("dynamics")
            .0;
        let qd = r.qdot(&q, &v);
        let h = 1e-5;
        let node = |t: f64, q: Vec<f64>, v: Vec<f64>| NodeState {
            t,
            q,
            v,
            a: vec![0.0; nv],
            tau: tau.clone(),
            wrenches: Vec::new(),
            feet: Vec::new(),
            com: [0.0; 3],
            com_vel: [0.0; 3],
        };
        let a = node(0.0, q.as_slice().to_vec(), v.as_slice().to_vec());
        let qd_b = r.qdot(&q, &(&v + &acc * h));
        let q_b: Vec<f64> = (0..nq)
            .map(|i| q[i] + h * 0.5 * (qd[i] + qd_b[i]))
            .collect();
        let v_b: Vec<f64> = (0..nv).map(|i| v[i] + h * acc[i]).collect();
        let e0 = interval_error(r, &a, &node(h, q_b.clone(), v_b.clone()), &contacts);
        assert!(e0 < 1e-6, "Taylor step off by {e0}");
        let mut v_moved = v_b;
        v_moved[7] += 1e-3;
        let e1 = interval_error(r, &a, &node(h, q_b, v_moved), &contacts);
        assert!((e1 - 1e-3).abs() < 1e-6, "moved end node: {e1}");
    }
}
