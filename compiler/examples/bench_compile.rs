//! Wall time of compiling a spec, split into check / lower / solve, with
//! the SQP and (with `--features ipopt`) the same NLP through IPOPT in the
//! same run.
//!
//! ```text
//! cargo run --release -p humanoidc --features ipopt --example bench_compile -- [SPEC] [--max-iter N] [--full]
//! ```
//!
//! SPEC defaults to `specs/tud17_half_stride.gait`. Prints one line per
//! stage and backend, the time of one evaluation of the objective and
//! gradient, the constraints and the Jacobian at the initial point, then
//! the SQP/IPOPT ratio. `--full` (with the `ipopt` feature) then times the
//! whole compile as `humanoidc compile` runs it with IPOPT: the spec's
//! coarse passes, its grid and the mesh-refinement rounds, one line per
//! round. `--max-iter N` caps the iterations of both solvers below the
//! spec's `max_iterations` (the output says so): a capped SQP that has not
//! converged gives a lower bound on its time, and the ratio is then not a
//! like-for-like comparison.

use std::path::PathBuf;
use std::time::Instant;

use humanoidc::ir::Backend;
use humanoidc::solve::run::{build_gait, lower_with_guess, nlp_options};

fn main() {
    let mut spec = PathBuf::from("specs/tud17_half_stride.gait");
    let mut max_iter: Option<usize> = None;
    let mut full = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--full" {
            full = true;
        } else if a == "--max-iter" {
            match args.next().and_then(|n| n.parse().ok()) {
                Some(n) => max_iter = Some(n),
                None => {
                    eprintln!("--max-iter needs a count");
                    std::process::exit(2);
                }
            }
        } else {
            spec = PathBuf::from(a);
        }
    }
    let t = Instant::now();
    let out = humanoidc::check::check_file(&spec);
    let check_s = t.elapsed().as_secs_f64();
    let Some(p) = out.ir.as_ref() else {
        eprintln!("{} does not check", spec.display());
        std::process::exit(1);
    };
    println!("spec {}", spec.display());
    println!("check_s {check_s:.6}");
    let t = Instant::now();
    let nlp = match lower_with_guess(p, None) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("lowering failed: {e}");
            std::process::exit(1);
        }
    };
    let lower_s = t.elapsed().as_secs_f64();
    println!(
        "lower_s {lower_s:.6} (variables {}, rows {})",
        nlp.num_vars(),
        nlp.num_rows()
    );
    // One evaluation of each callback at the initial point (mean of 5), the
    // per-iteration floor of either solver.
    {
        use humanoid_nlp::problem::Nlp;
        let n = nlp.num_variables();
        let mut x = vec![0.0; n];
        nlp.initial_point(&mut x);
        let mut g = vec![0.0; nlp.num_rows()];
        let mut jac = vec![0.0; nlp.jacobian_structure().len()];
        let mut grad = vec![0.0; n];
        let mean = |f: &mut dyn FnMut()| {
            f();
            let t = Instant::now();
            for _ in 0..5 {
                f();
            }
            t.elapsed().as_secs_f64() / 5.0 * 1e3
        };
        let obj_ms = mean(&mut || {
            std::hint::black_box(nlp.objective(&x));
            nlp.gradient(&x, &mut grad);
        });
        let con_ms = mean(&mut || nlp.constraints(&x, &mut g));
        let jac_ms = mean(&mut || nlp.jacobian_values(&x, &mut jac));
        println!(
            "eval_ms objective+gradient {obj_ms:.3} constraints {con_ms:.3} jacobian {jac_ms:.3} (jacobian nonzeros {})",
            jac.len()
        );
    }
    let mut opts = nlp_options(p, None);
    if let Some(n) = max_iter {
        println!(
            "iterations capped at {n} by --max-iter (spec: {})",
            opts.max_iterations
        );
        opts.max_iterations = n.min(opts.max_iterations);
    }
    let t = Instant::now();
    let sqp = humanoid_nlp::sqp::solve(&nlp, &opts);
    let sqp_s = t.elapsed().as_secs_f64();
    match &sqp {
        Ok(sol) => {
            let g = build_gait(p, Some(&out.sources), &nlp, sol, Backend::Sqp, sqp_s);
            println!(
                "sqp_solve_s {sqp_s:.6} status {} iterations {} objective {:.6e} kkt_primal {:.1e} kkt_dual {:.1e} periodicity {:.1e}",
                g.status, g.iterations, g.objective, g.kkt.primal, g.kkt.dual, g.periodicity_error
            );
        }
        Err(e) => println!("sqp_solve_s {sqp_s:.6} error {e}"),
    }
    println!("total_sqp_s {:.6}", check_s + lower_s + sqp_s);
    #[cfg(feature = "ipopt")]
    {
        let t = Instant::now();
        let ip = humanoid_nlp::ipopt::solve(&nlp, &opts);
        let ip_s = t.elapsed().as_secs_f64();
        match &ip {
            Ok(sol) => println!(
                "ipopt_solve_s {ip_s:.6} status {} iterations {} objective {:.6e} kkt_primal {:.1e} kkt_dual {:.1e}",
                sol.status, sol.iterations, sol.objective, sol.kkt.primal, sol.kkt.dual
            ),
            Err(e) => println!("ipopt_solve_s {ip_s:.6} error {e}"),
        }
        println!("total_ipopt_s {:.6}", check_s + lower_s + ip_s);
        println!("sqp_over_ipopt {:.3}", sqp_s / ip_s.max(1e-12));
        if full {
            let opts = humanoidc::solve::run::SolveOptions {
                backend: Some(Backend::Ipopt),
                ..Default::default()
            };
            let t = Instant::now();
            match humanoidc::solve::run::solve_problem(p, Some(&out.sources), &opts) {
                Ok(solved) => {
                    let g = &solved.gait;
                    for (k, r) in g.mesh_rounds.iter().enumerate() {
                        println!(
                            "full_round {k} nodes {:?} iterations {} worst {:.1e}",
                            r.nodes, r.iterations, r.worst
                        );
                    }
                    println!(
                        "full_compile_ipopt_s {:.3} status {} objective {:.6e} kkt_dual {:.1e}",
                        t.elapsed().as_secs_f64(),
                        g.status,
                        g.objective,
                        g.kkt.dual
                    );
                }
                Err(e) => println!("full_compile_ipopt_s error {e}"),
            }
        }
    }
    #[cfg(not(feature = "ipopt"))]
    if full {
        eprintln!("--full needs the ipopt feature");
    }
}
