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

/// CPU time (user + system) of this process in seconds, from
/// `/proc/self/stat` (Linux; clock ticks at the usual 100 Hz). The machine
/// the bench runs on may be shared, so wall time alone overstates cost.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are the
    // 14th and 15th fields of the whole line.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// One measured solve.
struct Run {
    iterations: usize,
    total: f64,
    cpu: Option<f64>,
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
    let cpu0 = cpu_seconds();
    let sol = match solve(nlp, &options) {
        Ok(s) => s,
        Err(e) => {
            println!("{name:>6} {knots:>5}  problem error: {e}");
            return None;
        }
    };
    let total = start.elapsed().as_secs_f64();
    let cpu = cpu_seconds().zip(cpu0).map(|(a, b)| a - b);
    let run = Run {
        iterations: sol.iterations,
        total,
        cpu,
        objective: sol.objective,
        status: sol.status.to_string(),
    };
    println!(
        "{:>6} {:>5} {:>6} {:>6} {:>6} {:>12.3} {:>10.3} {:>10} {:>14.8} {}",
        name,
        knots,
        nlp.num_variables(),
        nlp.blocks().iter().map(|b| b.rows()).sum::<usize>(),
        run.iterations,
        1e3 * run.total / run.iterations.max(1) as f64,
        1e3 * run.total,
        run.cpu
            .map_or("-".to_string(), |c| format!("{:.0}", 1e3 * c)),
        run.objective,
        run.status
    );
    Some(run)
}

fn main() {
    println!(
        "{:>6} {:>5} {:>6} {:>6} {:>6} {:>12} {:>10} {:>10} {:>14} status",
        "solver", "N", "n", "m", "iter", "ms/iter", "total ms", "cpu ms", "objective"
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
    println!("SQP time per iteration per knot relative to N = 25 (1.0 = linear in N):");
    let per_iter = |r: &Run| {
        let it = r.iterations.max(1) as f64;
        (r.total / it, r.cpu.map(|c| c / it))
    };
    let base = rows[0].1.as_ref().map(per_iter);
    for (knots, s, i) in &rows {
        if let (Some((bw, bc)), Some((pw, pc))) = (base, s.as_ref().map(per_iter)) {
            let scale = *knots as f64 / 25.0;
            let cpu = pc
                .zip(bc)
                .map_or("-".to_string(), |(p, b)| format!("{:.2}", p / b / scale));
            println!("  N = {knots:>3}: wall {:.2}, cpu {cpu}", pw / bw / scale);
        }
        if let (Some(s), Some(i)) = (s, i) {
            let cpu = s
                .cpu
                .zip(i.cpu)
                .map_or("-".to_string(), |(a, b)| format!("{:.2}", a / b));
            println!(
                "  N = {knots:>3}: SQP/IPOPT total wall {:.2}, cpu {cpu}, per iteration (wall) {:.2}",
                s.total / i.total,
                (s.total / s.iterations.max(1) as f64) / (i.total / i.iterations.max(1) as f64)
            );
        }
    }
}
