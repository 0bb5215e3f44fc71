//! Cart-pole swing-up by Hermite-Simpson collocation at N = 25, 50, 100 and
//! 200 knots: iterations, time per iteration and total time per backend
//! (SQP; IPOPT too with `--features ipopt`, and the ratio SQP/IPOPT).
//!
//! `cargo run --release -p humanoid-nlp --example bench_collocation`

mod cartpole;

use std::time::Instant;

use cartpole::CartPole;
use humanoid_nlp::{Nlp, Options, ProblemError, Solution, sqp};

/// A solver entry point with the backends' common signature.
type SolveFn = fn(&dyn Nlp, &Options) -> Result<Solution, ProblemError>;

/// One measured solve.
struct Run {
    iterations: usize,
    total: f64,
    objective: f64,
    status: String,
}

/// Solves `nlp` with `solve` and prints one row.
fn run_backend(name: &str, knots: usize, nlp: &dyn Nlp, solve: SolveFn) -> Option<Run> {
    let options = Options {
        max_iterations: 1000,
        ..Options::default()
    };
    let start = Instant::now();
    let sol = match solve(nlp, &options) {
        Ok(s) => s,
        Err(e) => {
            println!("{name:>6} {knots:>5}  problem error: {e}");
            return None;
        }
    };
    let total = start.elapsed().as_secs_f64();
    let run = Run {
        iterations: sol.iterations,
        total,
        objective: sol.objective,
        status: sol.status.to_string(),
    };
    println!(
        "{:>6} {:>5} {:>6} {:>6} {:>6} {:>12.3} {:>10.3} {:>14.8} {}",
        name,
        knots,
        nlp.num_variables(),
        nlp.blocks().iter().map(|b| b.rows()).sum::<usize>(),
        run.iterations,
        1e3 * run.total / run.iterations.max(1) as f64,
        1e3 * run.total,
        run.objective,
        run.status
    );
    Some(run)
}

fn main() {
    println!(
        "{:>6} {:>5} {:>6} {:>6} {:>6} {:>12} {:>10} {:>14} status",
        "solver", "N", "n", "m", "iter", "ms/iter", "total ms", "objective"
    );
    let mut rows = Vec::new();
    for knots in [25, 50, 100, 200] {
        let nlp = CartPole { knots };
        let s = run_backend("SQP", knots, &nlp, sqp::solve);
        #[cfg(feature = "ipopt")]
        let i = run_backend("IPOPT", knots, &nlp, humanoid_nlp::ipopt::solve);
        #[cfg(not(feature = "ipopt"))]
        let i: Option<Run> = None;
        rows.push((knots, s, i));
    }
    println!();
    println!("time per iteration relative to N = 25, per knot (1.0 = linear in N):");
    let base = rows[0]
        .1
        .as_ref()
        .map(|r| r.total / r.iterations.max(1) as f64);
    for (knots, s, i) in &rows {
        let per_iter = s.as_ref().map(|r| r.total / r.iterations.max(1) as f64);
        if let (Some(b), Some(p)) = (base, per_iter) {
            println!(
                "  N = {knots:>3}: SQP {:.2}",
                p / b / (*knots as f64 / 25.0)
            );
        }
        if let (Some(s), Some(i)) = (s, i) {
            println!(
                "  N = {knots:>3}: SQP/IPOPT total time {:.2}, per iteration {:.2}",
                s.total / i.total,
                (s.total / s.iterations.max(1) as f64) / (i.total / i.iterations.max(1) as f64)
            );
        }
    }
}
