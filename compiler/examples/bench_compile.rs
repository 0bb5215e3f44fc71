//! Wall time of compiling a spec, split into check / lower / solve, with
//! the SQP and (with `--features ipopt`) the same NLP through IPOPT in the
//! same run.
//!
//! ```text
//! cargo run --release -p humanoidc --features ipopt --example bench_compile -- [SPEC]
//! ```
//!
//! SPEC defaults to `specs/tud17_half_stride.gait`. Prints one line per
//! stage and backend, then the SQP/IPOPT ratio.

use std::path::PathBuf;
use std::time::Instant;

use humanoidc::ir::Backend;
use humanoidc::solve::run::{build_gait, lower_with_guess, nlp_options};

fn main() {
    let spec = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("specs/tud17_half_stride.gait"));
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
    let opts = nlp_options(p, None);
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
                "ipopt_solve_s {ip_s:.6} status {} iterations {} objective {:.6e}",
                sol.status, sol.iterations, sol.objective
            ),
            Err(e) => println!("ipopt_solve_s {ip_s:.6} error {e}"),
        }
        println!("sqp_over_ipopt {:.3}", sqp_s / ip_s.max(1e-12));
    }
}
