//! The `nlp` and `compile` subcommands (wired into [`crate::cli`]).

use crate::diagnostic::Code;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use humanoid_nlp::LogSink;

use super::GaitStatus;
use super::progress::Progress;
use super::run::{SolveOptions, Solved, nlp_options, solve_problem};
use crate::check::{CheckOutput, check_file};
use crate::diagnostic::{Diagnostic, Severity};
use crate::ir;
use crate::lower::{GaitNlp, GroupKind};
use crate::messages::{IterationSink, Printer, emit};
use crate::source::Sources;
use serde_json::{Value, json};

/// Checks a spec, printing its diagnostics; `Err(exit code)` when it has
/// errors.
fn checked(spec: &Path, pr: &Printer) -> Result<CheckOutput, i32> {
    let out = check_file(spec);
    pr.diagnostics(&out.sources, &out.diagnostics);
    if out.ir.is_none() {
        return Err(out.exit_code().max(1));
    }
    Ok(out)
}

/// `humanoidc nlp SPEC`: prints the NLP structure report, or under
/// `json` the diagnostics and an `nlp-finished` object with the structure.
pub fn nlp_command(spec: &Path, json: bool) -> i32 {
    let pr = Printer::new(json);
    let mut structure = Value::Null;
    let code = (|| {
        let out = checked(spec, &pr)?;
        let Some(p) = &out.ir else { return Err(1) };
        match super::run::lower_with_guess(p, None) {
            Ok(nlp) => {
                if json {
                    structure = nlp_structure(&nlp);
                } else {
                    println!("nlp of {}", spec.display());
                    print!("{}", crate::nlp_report::report(&nlp, &out.sources));
                }
                Ok(())
            }
            Err(e) => {
                eprintln!("error: cannot lower {}: {e}", spec.display());
                Err(1)
            }
        }
    })()
    .err()
    .unwrap_or(0);
    if json {
        emit(
            "nlp-finished",
            json!({
                "spec": spec.display().to_string(),
                "success": code == 0,
                "exit_code": code,
                "nlp": structure,
            }),
        );
    }
    code
}

/// The structure of `nlp` for `nlp-finished`: dimensions, phases,
/// variable blocks and constraint groups with their rows.
fn nlp_structure(nlp: &GaitNlp) -> Value {
    let r = &nlp.robot;
    let mut rows = vec![0usize; nlp.groups.len()];
    for b in nlp.block_list() {
        if let Some(n) = rows.get_mut(b.tag as usize) {
            *n += b.rows();
        }
    }
    json!({
        "dims": super::run::dims_of(nlp),
        "phases": nlp.phases.iter().map(|ph| json!({
            "name": ph.name,
            "nodes": ph.nodes,
            "contacts": ph.contacts.iter().map(|&f| r.feet[f].name.clone()).collect::<Vec<_>>(),
            "free_duration": matches!(ph.dur, crate::lower::DurLayout::Var(_)),
        })).collect::<Vec<_>>(),
        "variable_blocks": nlp.var_blocks.iter().map(|vb| json!({
            "name": vb.name,
            "len": vb.len,
        })).collect::<Vec<_>>(),
        "groups": nlp.groups.iter().zip(&rows).map(|(g, &n)| json!({
            "name": g.name,
            "what": g.what,
            "kind": g.kind.name(),
            "rows": n,
        })).collect::<Vec<_>>(),
    })
}

/// What `compile`'s options override of the spec.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// The solver backend.
    pub backend: Option<ir::Backend>,
    /// The iteration limit of each solve.
    pub max_iterations: Option<usize>,
    /// A `solution.json` to start from.
    pub initial_guess: Option<PathBuf>,
    /// The wall-time budget of the solves (s).
    pub time_limit: Option<f64>,
    /// The Hessian of the Lagrangian.
    pub hessian: Option<ir::Hessian>,
}

/// What a compile through the SQP says before it solves: the SQP is
/// experimental, and whether this build has IPOPT to use instead.
pub fn sqp_note() -> &'static str {
    if cfg!(feature = "ipopt") {
        "note: the SQP backend is experimental: it does not yet converge on most collocation NLPs (`--backend ipopt` solves every shipped spec)"
    } else {
        "note: this build has no IPOPT (built without the default `ipopt` feature), so it solves with the SQP backend, which is experimental: it does not yet converge on most collocation NLPs. Install IPOPT (`bash scripts/install-ipopt.sh`) and build with the default features."
    }
}

/// The exit code of a compile stopped by its time limit.
pub const EXIT_STOPPED: i32 = 3;

/// The exit code of a compile stopped by Ctrl-C (128 + SIGINT, the shell's
/// convention).
pub const EXIT_INTERRUPTED: i32 = 130;

/// `humanoidc compile SPEC [-o DIR] [--backend B] [--max-iterations N]
/// [--initial-guess FILE] [--time-limit S] [--diagnosis-seconds S]`:
/// check, lower, solve, emit (or diagnose a failed solve within
/// `diagnosis_seconds`). Exit codes: 0 written, 1 the spec or the solve
/// failed, 2 an error running it, [`EXIT_STOPPED`] the time limit,
/// [`EXIT_INTERRUPTED`] Ctrl-C.
///
/// Under `json` the output is the message stream ([`crate::messages`]):
/// diagnostics, iteration and mesh-round objects, then `compile-finished`.
pub fn compile_command(
    spec: &Path,
    out_dir: Option<&PathBuf>,
    overrides: Overrides,
    diagnosis_seconds: f64,
    quiet: bool,
    json: bool,
) -> i32 {
    let mut pr = Printer::new(json);
    let mut result = Value::Null;
    let code = compile(
        spec,
        out_dir,
        overrides,
        (diagnosis_seconds, quiet),
        &mut pr,
        &mut result,
    );
    if json {
        emit(
            "compile-finished",
            json!({
                "spec": spec.display().to_string(),
                "success": code == 0,
                "exit_code": code,
                "out_dir": out_dir.map(|d| d.display().to_string()),
                "files": pr.files_json(),
                "result": result,
            }),
        );
    }
    code
}

/// The result part of `compile-finished`: how the solve ended, its cost
/// terms, grid and verification.
fn result_json(
    gait: &super::SolvedGait,
    nlp: &GaitNlp,
    stopped: bool,
    verification: &crate::verify::Verification,
) -> Value {
    json!({
        "status": gait.status.to_string(),
        "optimal": gait.status.is_success(),
        "stopped": stopped,
        "backend": gait.backend,
        "iterations": gait.iterations,
        "solve_time": gait.solve_time,
        "objective": gait.objective,
        "kkt": {
            "primal": gait.kkt.primal,
            "dual": gait.kkt.dual,
            "complementarity": gait.kkt.complementarity,
        },
        "cost_terms": gait.cost_terms.iter().map(|c| json!({
            "name": c.name,
            "weight": c.weight,
            "value": c.value,
        })).collect::<Vec<_>>(),
        "phases": nlp.phases.iter().map(|ph| json!({
            "name": ph.name,
            "nodes": ph.nodes,
        })).collect::<Vec<_>>(),
        "dims": gait.dims,
        "periodicity_error": gait.periodicity_error,
        "mesh_rounds": gait.mesh_rounds.len(),
        "verification": verification.summary(),
    })
}

fn compile(
    spec: &Path,
    out_dir: Option<&PathBuf>,
    overrides: Overrides,
    (diagnosis_seconds, quiet): (f64, bool),
    pr: &mut Printer,
    result: &mut Value,
) -> i32 {
    let json = pr.json;
    let Overrides {
        backend,
        max_iterations,
        initial_guess,
        time_limit,
        hessian,
    } = overrides;
    let out = match checked(spec, pr) {
        Ok(o) => o,
        Err(c) => return c,
    };
    let Some(mut problem) = out.ir.clone() else {
        return 1;
    };
    if let Some(n) = max_iterations {
        problem.solver.max_iterations = n;
    }
    if let Some(path) = initial_guess {
        problem.solver.initial_guess = ir::InitialGuess::File(path);
    }
    if hessian.is_some() {
        problem.solver.hessian = hessian;
    }
    let p = &problem;
    if backend.unwrap_or(p.solver.backend) == ir::Backend::Sqp {
        eprintln!("{}", sqp_note());
    }
    let budget = super::run::node_budget(p);
    // The progress display reads the solvers' log lines, and prints them
    // unless quiet; under json they become `iteration` objects instead.
    let progress = (!json).then(|| Progress::new(!quiet));
    let log: Option<LogSink> = match &progress {
        Some(pg) => Some(pg.log(!quiet)),
        None if quiet => None,
        None => Some(Arc::new(Mutex::new(IterationSink::new()))),
    };
    // Each grid that solves leaves solution.json and report.md, so that a
    // compile stopped later (time limit, Ctrl-C) or failing has its last
    // solved grid on disk.
    let checkpoint = out_dir.map(|dir| {
        let (dir, spec) = (dir.clone(), spec.to_path_buf());
        let f: super::run::Checkpoint = Arc::new(move |p: &ir::Problem, g: &super::SolvedGait| {
            let why = format!(
                "The compile is still running: this is the solve on {} nodes ({}).",
                p.gait.nodes(),
                g.status
            );
            if let Err(e) = crate::emit::write_partial(&dir, g, p, &spec, None, &why) {
                eprintln!("warning: writing the partial result: {e}");
            }
        });
        f
    });
    // Ctrl-C stops the solves at their next iteration, and the compile
    // writes what it has; a second Ctrl-C ends the process at once.
    let interrupt = Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        let _ = ctrlc::set_handler(move || {
            if flag.swap(true, std::sync::atomic::Ordering::Relaxed) {
                std::process::exit(EXIT_INTERRUPTED);
            }
        });
    }
    let opts = SolveOptions {
        backend,
        log,
        time_limit,
        checkpoint,
        interrupt: Some(interrupt.clone()),
        mesh_round: json.then(|| {
            let tol = p.discretization.mesh_tolerance.unwrap_or(f64::NAN);
            let f: super::run::MeshHook = Arc::new(move |i, round, phases| {
                emit(
                    "mesh-round",
                    crate::messages::mesh_round(i, round, phases, tol),
                );
            });
            f
        }),
        stage: progress.as_ref().map(Progress::hook),
        ..SolveOptions::default()
    };
    let solved = solve_problem(p, Some(&out.sources), &opts);
    if let Some(pg) = &progress {
        pg.finish();
    }
    let Solved {
        gait,
        problem: refined,
        nlp,
        solution,
        stopped,
    } = match solved {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {}: {e}", spec.display());
            return 2;
        }
    };
    // From here on the problem on the final grid (the spec's, unless the
    // adaptive mesh refinement moved nodes).
    let p = &refined;
    pr.say(&format!(
        "{}: {} after {} iterations in {:.3} s ({}), cost {:.6e}, KKT primal {:.1e} dual {:.1e} compl {:.1e}",
        spec.display(),
        gait.status,
        gait.iterations,
        gait.solve_time,
        gait.backend,
        gait.objective,
        gait.kkt.primal,
        gait.kkt.dual,
        gait.kkt.complementarity
    ));
    pr.say(&format!(
        "  grid: {} (nodes {}), {} variables, {} equality / {} inequality / {} cone rows; periodicity error {:.1e}",
        nlp.phases
            .iter()
            .map(|ph| ph.name.as_str())
            .collect::<Vec<_>>()
            .join(" -> "),
        nlp.phases
            .iter()
            .map(|ph| ph.nodes.to_string())
            .collect::<Vec<_>>()
            .join("+"),
        gait.dims.variables,
        gait.dims.equalities,
        gait.dims.inequalities,
        gait.dims.cone_rows,
        gait.periodicity_error
    ));
    let solved_rounds = || gait.mesh_rounds.iter().filter(|r| r.failed.is_none());
    if let (Some(first), Some(last)) = (solved_rounds().next(), solved_rounds().next_back()) {
        let tol = p.discretization.mesh_tolerance.unwrap_or(f64::NAN);
        let grids: Vec<String> = gait
            .mesh_rounds
            .iter()
            .map(|r| r.nodes.iter().sum::<usize>().to_string())
            .collect();
        pr.say(&format!(
            "  mesh refinement: {} solves, nodes {}; worst interval {:.1e} -> {:.1e} ({} tolerance {tol:.0e})",
            gait.mesh_rounds.len(),
            grids.join(" -> "),
            first.worst,
            last.worst,
            if last.above == 0 {
                "within the".to_string()
            } else {
                format!("{} intervals above the", last.above)
            }
        ));
        if last.above > 0 && gait.mesh_rounds.last().is_some_and(|r| r.failed.is_none()) {
            if gait.mesh_rounds.len() > super::run::MAX_MESH_ROUNDS {
                pr.say(&format!(
                    "  mesh refinement stopped after its {} rounds with the tolerance missed",
                    super::run::MAX_MESH_ROUNDS
                ));
            } else {
                pr.say(&format!(
                    "  mesh refinement stopped: the node budget of {budget} nodes is spent (`max_nodes` in `discretization`)"
                ));
            }
        }
        if let Some(r) = gait.mesh_rounds.last()
            && let Some(status) = &r.failed
        {
            pr.say(&format!(
                "  mesh refinement stopped: the solve on {} nodes ended {status}; the result is the previous grid's",
                r.nodes.iter().sum::<usize>()
            ));
        }
    }
    for c in &gait.cost_terms {
        pr.say(&format!(
            "  cost {} = {:.6e} (weight {})",
            c.name, c.value, c.weight
        ));
    }
    // Also after a failed solve: how far the final point is from a motion.
    let verification = crate::verify::verify(
        p,
        &nlp,
        &solution.x,
        Some(&out.sources),
        crate::verify::DEFAULT_RATE_HZ,
    );
    pr.say(&format!("  {}", verification.summary()));
    *result = result_json(&gait, &nlp, stopped, &verification);
    let partial = |pr: &mut Printer, why: &str| {
        if let Some(dir) = out_dir {
            match crate::emit::write_partial(dir, &gait, p, spec, Some(&verification), why) {
                Ok(em) => {
                    for f in em.files {
                        pr.wrote(&f);
                    }
                }
                Err(e) => eprintln!("error: writing {}: {e}", dir.display()),
            }
        }
    };
    if stopped {
        let interrupted = interrupt.load(std::sync::atomic::Ordering::Relaxed);
        let by = if interrupted {
            "Ctrl-C".to_string()
        } else {
            format!("The time limit ({} s)", time_limit.unwrap_or(f64::NAN))
        };
        let why = format!(
            "{by} stopped the compile: this is {}.",
            if gait.status.is_success() {
                format!(
                    "the last grid that solved ({} nodes, {}), before the mesh refinement finished",
                    nlp.phases.iter().map(|ph| ph.nodes).sum::<usize>(),
                    gait.status
                )
            } else {
                format!("the stopped solve's final iterate ({})", gait.status)
            }
        );
        let (code, exit) = if interrupted {
            (Code::Interrupted, EXIT_INTERRUPTED)
        } else {
            (Code::TimeLimit, EXIT_STOPPED)
        };
        let hint = if interrupted {
            "start the next compile from the solution.json it wrote (`--initial-guess …/solution.json`)"
        } else {
            "start the next compile from the solution.json it wrote (`--initial-guess …/solution.json`), or raise `--time-limit`"
        };
        let d = Diagnostic::bare(code, why.clone()).with_hint(hint);
        pr.diagnostics(&out.sources, &[d]);
        partial(pr, &why);
        return exit;
    }
    if !gait.status.is_success() {
        partial(
            pr,
            &format!(
                "The solve ended {}: this is its final iterate.",
                gait.status
            ),
        );
        let backend = backend.unwrap_or(p.solver.backend);
        return diagnose_failure(
            p,
            &out.sources,
            (&nlp, &solution),
            gait.status,
            (backend, diagnosis_seconds, progress.as_ref()),
            pr,
        );
    }
    let low = &verification.lowest;
    if low.z < -crate::verify::GROUND_TOLERANCE {
        let d = Diagnostic::bare(
            Code::BelowGround,
            format!(
                "the solved motion goes below the ground: {} is {:.4} m below it at t = {:.3} s",
                low.what, -low.z, low.t
            ),
        )
        .with_hint("bound the base height or the joints so that the robot stands on its feet; no program was written");
        pr.diagnostics(&out.sources, &[d]);
        partial(
            pr,
            &format!(
                "The motion goes below the ground ({} at {:.3} s).",
                low.what, low.t
            ),
        );
        return 1;
    }
    if let Some(dir) = out_dir {
        let source = out
            .sources
            .files
            .first()
            .map_or(String::new(), |f| f.text.clone());
        let input = crate::emit::SpecInput {
            path: spec,
            source: &source,
        };
        match crate::emit::write_all(dir, &gait, p, input, Some(&verification)) {
            Ok(em) => {
                for f in em.files {
                    pr.wrote(&f);
                }
            }
            Err(e) => {
                eprintln!("error: writing {}: {e}", dir.display());
                return 2;
            }
        }
    }
    0
}

/// Prints the diagnosis of a failed solve (see [`crate::diagnose`]): the
/// groups whose removal makes the problem feasible, each at its spec span,
/// then the other violated groups. Returns the exit code (1).
fn diagnose_failure(
    p: &ir::Problem,
    sources: &Sources,
    (nlp, solution): (&GaitNlp, &humanoid_nlp::Solution),
    status: GaitStatus,
    (backend, budget, progress): (ir::Backend, f64, Option<&Progress>),
    pr: &Printer,
) -> i32 {
    let tol = p.solver.tolerance.max(1e-6);
    // The relaxed solves' iterations reach the progress display only.
    let opts = nlp_options(p, progress.map(|pg| pg.log(false)));
    eprintln!(
        "diagnosing: relaxed solves of the problem without each violated constraint group (at most {budget} s, `--diagnosis-seconds`)"
    );
    let run = crate::diagnose::DiagnoseOptions {
        backend,
        opts: &opts,
        seconds: budget,
        stage: progress.map(Progress::hook),
    };
    let diagnosis = crate::diagnose::diagnose(p, nlp, solution, tol, &run);
    if let Some(pg) = progress {
        pg.finish();
    }
    if diagnosis.incomplete {
        pr.say(&format!(
            "  the diagnosis stopped at its {budget} s budget: groups without a relaxed result were not tested"
        ));
    }
    let suspects = &diagnosis.suspects;
    let conflict: Vec<&str> = suspects
        .iter()
        .filter(|s| s.in_conflict)
        .map(|s| diagnosis.groups[s.group].name.as_str())
        .collect();
    let names = conflict
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut diags = Vec::new();
    if let Some((v, it)) = diagnosis.feasible {
        diags.push(
            Diagnostic::bare(
                Code::SolveStopped,
                format!(
                    "the solver stopped without an optimal point: {status}; the problem is feasible (solved for feasibility alone, every constraint holds to {v:.1e} after {it} iterations)"
                ),
            )
            .with_hint("raise `max_iterations`, try the other backend or start from a previous solution"),
        );
        pr.diagnostics(sources, &diags);
        return 1;
    }
    if let Some(v) = diagnosis.kinematic {
        pr.say(&format!(
            "  infeasible: the kinematic relaxation (no dynamics, forces or contact conditions) has no feasible point, largest violation {v:.3e}"
        ));
        diags.push(Diagnostic::bare(
            Code::Infeasible,
            if conflict.is_empty() {
                format!(
                    "the problem is infeasible ({status}): even without the dynamics and the contact-force conditions the kinematic constraints cannot hold together"
                )
            } else {
                format!(
                    "the problem is infeasible ({status}): even without the dynamics and the contact-force conditions, the constraints {names} cannot hold together; without any one of them they can"
                )
            },
        ));
    } else if !conflict.is_empty() {
        diags.push(Diagnostic::bare(
            Code::Infeasible,
            format!(
                "the problem looks infeasible ({status}; solved for feasibility alone it has no feasible point either): the constraints {names} cannot hold together; without any one of them a feasible point is found"
            ),
        ));
    }
    let (at, problem) = if diagnosis.kinematic.is_some() {
        (
            "the kinematic relaxation's final point",
            "the kinematic relaxation",
        )
    } else {
        ("the solver's final point", "the problem")
    };
    for s in suspects.iter().take(8) {
        let grp = &diagnosis.groups[s.group];
        let violated = if s.violation > tol || s.violation.is_nan() {
            format!(
                "constraint `{}` ({}) is violated by {:.3e} at {at}",
                grp.name, grp.what, s.violation
            )
        } else {
            format!(
                "constraint `{}` ({}) holds at {at} (to {:.1e})",
                grp.name, grp.what, s.violation
            )
        };
        let relaxed = match s.relaxed_violation {
            Some(v) => format!(
                "largest violation {v:.1e} after {} iterations",
                s.relaxed_iterations
            ),
            None => "the re-solve could not run".to_string(),
        };
        // Without any conflict found, every violated group is an error as
        // before; with one, the others are its consequences (warnings).
        let (code, severity, msg, hint) = if s.in_conflict {
            (
                Code::ConflictGroup,
                Severity::Error,
                format!("{violated}; without it {problem} is feasible ({relaxed})"),
                "relax this constraint or another one of the conflict",
            )
        } else if s.undecided {
            (
                Code::PossibleConflictGroup,
                Severity::Warning,
                format!(
                    "{violated}; it may belong to the conflict: without it the solver ended neither feasible nor infeasible ({relaxed})"
                ),
                "if the conflict above does not explain the failure, look at this constraint too",
            )
        } else if s.relaxed_violation.is_none() && diagnosis.incomplete {
            (
                Code::PossibleConflictGroup,
                Severity::Warning,
                format!(
                    "{violated}; not tested: the diagnosis ran out of its {budget} s budget first"
                ),
                "the failure may be the solver's, not the spec's: try the other backend or start from a previous solution",
            )
        } else if conflict.is_empty() {
            (
                Code::ConflictGroup,
                Severity::Error,
                format!(
                    "{violated}; without it the solver found no feasible point either ({relaxed})"
                ),
                "the problem is infeasible as specified: relax this constraint or the ones it conflicts with",
            )
        } else {
            (
                Code::PossibleConflictGroup,
                Severity::Warning,
                format!(
                    "{violated}; without it the solver found no feasible point either ({relaxed})"
                ),
                "violated with the conflict above; relaxing it alone did not help the solver",
            )
        };
        let label = if grp.kind == GroupKind::Bounds {
            "variable bounds".to_string()
        } else {
            format!("{} {} rows", s.rows, grp.kind.name())
        };
        let mut d = match grp.span {
            Some(span) => Diagnostic::error(code, msg, span, label),
            None => Diagnostic::bare(code, msg),
        };
        for (sp, text) in &grp.related {
            d = d.with_label(*sp, text.clone());
        }
        diags.push(Diagnostic {
            severity,
            ..d.with_hint(hint)
        });
    }
    if diagnosis.incomplete && conflict.is_empty() {
        // Nothing shown infeasible before the budget ran out: the verdict
        // is the solver's stop, not the spec's infeasibility.
        diags.insert(
            0,
            Diagnostic::bare(
                Code::SolveStopped,
                format!(
                    "the solver stopped without an optimal point: {status}; the diagnosis ran out of its {budget} s budget before it could tell whether the problem is feasible"
                ),
            )
            .with_hint("try the other backend, raise `max_iterations` or start from a previous solution"),
        );
    }
    if diags.is_empty() {
        diags.push(Diagnostic::bare(
            Code::SolveStopped,
            format!("the solver stopped without an optimal point: {status}"),
        ));
    }
    pr.diagnostics(sources, &diags);
    1
}
