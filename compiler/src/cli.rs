//! The command line. Subcommands are variants of [`Command`]; each returns
//! the process exit code (0 ok, 1 spec errors, 2 usage or IO).

use crate::check::{CheckOutput, check_file};
use crate::diagnostic::{Code, render_all, to_json};
use crate::ir::Problem;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// humanoidc: a compiler for legged-robot gait problems.
#[derive(Debug, Parser)]
#[command(name = "humanoidc", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// How diagnostics are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum MessageFormat {
    /// Human-readable, with source snippets.
    #[default]
    Human,
    /// One JSON object per line.
    Json,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check specs against their robots and report every problem.
    Check {
        /// Spec files.
        #[arg(required = true)]
        specs: Vec<PathBuf>,
        /// Diagnostic output format.
        #[arg(long, value_enum, default_value_t)]
        message_format: MessageFormat,
    },
    /// Print specs in canonical layout (comments kept).
    Fmt {
        /// Spec files.
        #[arg(required = true)]
        specs: Vec<PathBuf>,
        /// Rewrite the files instead of printing.
        #[arg(long)]
        write: bool,
    },
    /// Explain diagnostic codes: their meaning and what to do.
    Explain {
        /// Codes to explain (`E0102`); all of them when none is given.
        codes: Vec<String>,
        /// Print one JSON object per code (id, severity, meaning, help).
        #[arg(long)]
        json: bool,
    },
    /// Print the structure of the collocation NLP a spec lowers to.
    Nlp {
        /// Spec file.
        spec: PathBuf,
        /// Output format: the text report, or the message stream
        /// (docs/messages.md).
        #[arg(long, value_enum, default_value_t)]
        message_format: MessageFormat,
    },
    /// Check, lower and solve a spec, then write the results.
    Compile {
        /// Spec file.
        spec: PathBuf,
        /// Output directory (solution, trajectory, report, plots, program).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// Solver backend, overriding the spec's.
        #[arg(long, value_enum)]
        backend: Option<BackendArg>,
        /// Iteration limit of each solve, overriding the spec's
        /// `max_iterations`.
        #[arg(long, value_name = "N")]
        max_iterations: Option<usize>,
        /// Wall-time budget (s) of the diagnosis that follows a failed
        /// solve (its relaxed re-solves).
        #[arg(long, value_name = "SECONDS", default_value_t = crate::diagnose::DIAGNOSIS_SECONDS)]
        diagnosis_seconds: f64,
        /// Start from this `solution.json` (of an earlier compile, also a
        /// stopped one), overriding the spec's `initial_guess`.
        #[arg(long, value_name = "FILE")]
        initial_guess: Option<PathBuf>,
        /// Wall-time budget (s) of the solves: a compile still solving at
        /// its end stops with exit code 3 and leaves solution.json and
        /// report.md of its last solved grid (or its final iterate).
        #[arg(long, value_name = "SECONDS")]
        time_limit: Option<f64>,
        /// The Hessian of the Lagrangian, overriding the spec's `hessian`:
        /// `exact` (hyper-dual second derivatives of every kernel) or
        /// `lbfgs` (the solver's quasi-Newton model).
        #[arg(long, value_enum)]
        hessian: Option<HessianArg>,
        /// Threads that evaluate the node kernels (default: every core,
        /// or `RAYON_NUM_THREADS`). The result is byte-identical at any
        /// count.
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// No iteration log (under json: no `iteration` objects).
        #[arg(long, short)]
        quiet: bool,
        /// Output format: text, or the message stream of diagnostics,
        /// iterations, mesh rounds and the final status
        /// (docs/messages.md).
        #[arg(long, value_enum, default_value_t)]
        message_format: MessageFormat,
    },
    /// Walk a compiled program in closed loop in the simulator.
    Run {
        /// Program file (`program.json` or `program.bin`).
        program: PathBuf,
        /// Run in the simulator (the only backend so far).
        #[arg(long, required = true)]
        sim: bool,
        /// A URDF to check against the one the program embeds (it runs
        /// without): another robot is refused with what differs.
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// Half strides to walk.
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// TOML file of model errors for the simulator.
        #[arg(long)]
        perturb: Option<PathBuf>,
        /// Output directory (run.json, knee.svg, current_pwm.svg or
        /// torque.svg).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// Teach-in file (from `humanoidc teach`) applied to the program.
        #[arg(long)]
        teach: Option<PathBuf>,
        /// Start in the program's initial motion (joint rates from the
        /// references, the root moving so that the stance foot is still)
        /// instead of standing still in its start posture first.
        #[arg(long)]
        moving_start: bool,
        /// Output format: text, or the message stream ending in
        /// `run-finished` (docs/messages.md).
        #[arg(long, value_enum, default_value_t)]
        message_format: MessageFormat,
    },
    /// Export the robot a program runs on as a MuJoCo model (MJCF), with
    /// the setpoints that replay the program in MuJoCo
    /// (`tests/mujoco/replay.py`).
    Export {
        /// Program file (`program.json` or `program.bin`).
        program: PathBuf,
        /// Write MJCF (the only format so far).
        #[arg(long, required = true)]
        mjcf: bool,
        /// A URDF to check against the one the program embeds (it exports
        /// without): another robot is refused with what differs.
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// The MJCF file; the replay goes beside it (`X.replay.json`).
        #[arg(short = 'o', long = "out")]
        out: PathBuf,
        /// Half strides the replay walks.
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// Replay from the program's initial motion, as `run --moving-start`.
        #[arg(long)]
        moving_start: bool,
    },
    /// Language server for `.gait` files over stdio: the checker's
    /// diagnostics as you type, hover, go-to-definition and completion
    /// (docs/editors.md).
    Lsp,
    /// Teach-in: walk a program in the simulator, pausing to let the
    /// operator nudge hip and joint offsets; record them as keyframes.
    Teach {
        /// Program file (`program.json` or `program.bin`).
        program: PathBuf,
        /// Run in the simulator (the only backend so far).
        #[arg(long, required = true)]
        sim: bool,
        /// A URDF to check against the one the program embeds (it runs
        /// without): another robot is refused with what differs.
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// Where the keyframes are written (TOML).
        #[arg(short = 'o', long = "out")]
        out: PathBuf,
        /// Keys file: one line of keys per pause, instead of the terminal.
        #[arg(long)]
        keys: Option<PathBuf>,
        /// Program time between pauses (s) [default: 9/8 of the stride
        /// period, so that the pauses cover eight stride times].
        #[arg(long, value_name = "SECONDS")]
        pause_every: Option<f64>,
        /// Half strides to walk.
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// TOML file of model errors for the simulator.
        #[arg(long)]
        perturb: Option<PathBuf>,
    },
}

/// The Hessian choice on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HessianArg {
    /// Exact, by hyper-dual numbers.
    Exact,
    /// The solver's limited-memory quasi-Newton model.
    Lbfgs,
}

/// NLP backend on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// SQP with Clarabel QPs.
    Sqp,
    /// IPOPT (needs the `ipopt` feature).
    Ipopt,
}

/// Parses the arguments and runs; returns the exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    run(cli.command)
}

/// Runs one command.
pub fn run(cmd: Command) -> i32 {
    match cmd {
        Command::Check {
            specs,
            message_format,
        } => {
            let mut worst = 0;
            for s in specs {
                let out = check_file(&s);
                report(&out, message_format);
                if out.ir.is_some()
                    && message_format == MessageFormat::Human
                    && let Some(p) = &out.ir
                {
                    println!("{}: ok: {}", s.display(), summary(p));
                }
                worst = worst.max(out.exit_code());
            }
            worst
        }
        Command::Nlp {
            spec,
            message_format,
        } => crate::solve::command::nlp_command(&spec, message_format == MessageFormat::Json),
        Command::Explain { codes, json } => explain(&codes, json),
        Command::Lsp => crate::lsp::serve(),
        Command::Run {
            program,
            sim: _,
            urdf,
            steps,
            perturb,
            out,
            teach,
            moving_start,
            message_format,
        } => crate::emit::run::run_command(
            &crate::emit::run::RunArgs {
                program,
                urdf,
                steps,
                perturb,
                out,
                teach,
                moving_start,
            },
            message_format == MessageFormat::Json,
        ),
        Command::Teach {
            program,
            sim: _,
            urdf,
            out,
            keys,
            pause_every,
            steps,
            perturb,
        } => crate::teach::teach_command(&crate::teach::TeachArgs {
            run: crate::emit::run::RunArgs {
                program,
                urdf,
                steps,
                perturb,
                out: None,
                teach: None,
                moving_start: false,
            },
            out,
            keys,
            pause_every,
        }),
        Command::Export {
            program,
            mjcf: _,
            urdf,
            out,
            steps,
            moving_start,
        } => crate::emit::export::export_command(&crate::emit::export::ExportArgs {
            run: crate::emit::run::RunArgs {
                program,
                urdf,
                steps,
                perturb: None,
                out: None,
                teach: None,
                moving_start,
            },
            out,
        }),
        Command::Compile {
            spec,
            out,
            backend,
            max_iterations,
            diagnosis_seconds,
            initial_guess,
            time_limit,
            hessian,
            threads,
            quiet,
            message_format,
        } => {
            if let Some(n) = threads
                && let Err(e) = rayon::ThreadPoolBuilder::new()
                    .num_threads(n.max(1))
                    .build_global()
            {
                eprintln!("error: --threads {n}: {e}");
                return 2;
            }
            let hessian = hessian.map(|h| match h {
                HessianArg::Exact => crate::ir::Hessian::Exact,
                HessianArg::Lbfgs => crate::ir::Hessian::Lbfgs,
            });
            let backend = backend.map(|b| match b {
                BackendArg::Sqp => crate::ir::Backend::Sqp,
                BackendArg::Ipopt => crate::ir::Backend::Ipopt,
            });
            crate::solve::command::compile_command(
                &spec,
                out.as_ref(),
                crate::solve::command::Overrides {
                    backend,
                    max_iterations,
                    initial_guess,
                    time_limit,
                    hessian,
                },
                diagnosis_seconds,
                quiet,
                message_format == MessageFormat::Json,
            )
        }
        Command::Fmt { specs, write } => {
            let mut worst = 0;
            for s in specs {
                let text = match std::fs::read_to_string(&s) {
                    Ok(t) => t,
                    Err(e) => {
                        eprintln!(
                            "error[{}]: cannot read spec file `{}`: {e}",
                            Code::SpecUnreadable,
                            s.display()
                        );
                        worst = 2;
                        continue;
                    }
                };
                let parsed = humanoid_grammar::parse(&text);
                if !parsed.errors.is_empty() {
                    let out = crate::check::check_source(&s, text);
                    report(&out, MessageFormat::Human);
                    worst = worst.max(1);
                    continue;
                }
                let pretty = humanoid_grammar::format(&parsed.file, &text);
                if write {
                    if let Err(e) = std::fs::write(&s, pretty) {
                        eprintln!("error: cannot write `{}`: {e}", s.display());
                        worst = 2;
                    }
                } else {
                    print!("{pretty}");
                }
            }
            worst
        }
    }
}

/// `humanoidc explain`: exit 0, or 2 when a code is unknown (the others
/// are still explained).
fn explain(ids: &[String], json: bool) -> i32 {
    let mut status = 0;
    let codes: Vec<Code> = if ids.is_empty() {
        Code::ALL.to_vec()
    } else {
        ids.iter()
            .filter_map(|id| {
                let c = Code::from_id(&id.to_ascii_uppercase());
                if c.is_none() {
                    eprintln!(
                        "error: `{id}` is not a diagnostic code (`humanoidc explain` lists them)"
                    );
                    status = 2;
                }
                c
            })
            .collect()
    };
    for c in codes {
        if json {
            let j = serde_json::json!({
                "code": c.id(),
                "severity": if c.is_warning() { "warning" } else { "error" },
                "meaning": c.meaning(),
                "help": c.help(),
            });
            println!("{j}");
        } else {
            println!("{c}: {}\n  help: {}\n", c.meaning(), c.help());
        }
    }
    status
}

fn report(out: &CheckOutput, format: MessageFormat) {
    match format {
        MessageFormat::Human => {
            if !out.diagnostics.is_empty() {
                eprintln!("{}", render_all(&out.sources, &out.diagnostics));
            }
        }
        MessageFormat::Json => {
            for d in &out.diagnostics {
                println!("{}", to_json(&out.sources, d));
            }
        }
    }
}

/// One-line summary of a checked problem.
pub fn summary(p: &Problem) -> String {
    let dof = p.robot.free_joints().count();
    let base = match p.robot.base {
        crate::ir::BaseKind::Floating => 6,
        crate::ir::BaseKind::Planar => 3,
        crate::ir::BaseKind::Fixed => 0,
    };
    let phases: Vec<String> = p
        .gait
        .phases
        .iter()
        .map(|ph| format!("{} ({} nodes)", ph.name, ph.nodes))
        .collect();
    format!(
        "robot {} ({} joints free + {} base DoF, {} held), phases {}, {} nodes, {} constraints, {} cost terms",
        p.robot.name,
        dof,
        base,
        p.robot.joints.iter().filter(|j| j.held.is_some()).count(),
        phases.join(" -> "),
        p.gait.nodes(),
        p.constraints.len(),
        p.costs.len()
    )
}
