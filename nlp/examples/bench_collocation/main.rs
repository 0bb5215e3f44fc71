//! Cart-pole swing-up by Hermite-Simpson collocation at N = 25, 50, 100 and
//! 200 knots: iterations, time per iteration and total time per backend and
//! Hessian (SQP exact and partitioned SR1; with `--features ipopt` also
//! IPOPT exact, limited-memory BFGS and partitioned SR1), where the SQP's
//! time goes (problem evaluations, Hessian model, QP), and the SQP/IPOPT
//! ratios of the same run.
//!
//! `cargo run --release -p humanoid-nlp --features ipopt --example bench_collocation`
//! (optionally followed by the knot counts to run, e.g. `-- 25 100`).

mod cartpole;

use std::sync::{Arc, Mutex};
use std::time::Instant;

use cartpole::CartPole;
use humanoid_nlp::{HessianMode, Nlp, Options, ProblemError, Solution, sqp};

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

/// One backend with one Hessian choice.
struct Config {
    solver: &'static str,
    hessian_name: &'static str,
    hessian: HessianMode,
    solve: SolveFn,
}

/// One measured solve.
struct Run {
    iterations: usize,
    total: f64,
    cpu: Option<f64>,
}

impl Run {
    fn per_iter(&self) -> f64 {
        self.total / self.iterations.max(1) as f64
    }

    fn cpu_per_iter(&self) -> Option<f64> {
        self.cpu.map(|c| c / self.iterations.max(1) as f64)
    }
}

/// `(evaluations, model, QP)` seconds from the SQP's summary line.
fn sqp_split(log: &str) -> Option<(f64, f64, f64)> {
    let line = log.lines().find(|l| l.starts_with("SQP: "))?;
    let num = |key: &str| -> Option<f64> {
        let rest = line.split_once(key)?.1.trim_start();
        rest.split_whitespace().next()?.parse().ok()
    };
    Some((num("evaluations")?, num("Hessian model")?, num(", QP")?))
}

/// Solves `nlp` with `cfg` and prints one row.
fn run(cfg: &Config, knots: usize, nlp: &dyn Nlp) -> Option<Run> {
    let log = Arc::new(Mutex::new(Vec::<u8>::new()));
    let options = Options {
        max_iterations: 1000,
        hessian: cfg.hessian,
        log: Some(log.clone()),
        ..Options::default()
    };
    let start = Instant::now();
    let cpu0 = cpu_seconds();
    let sol = match (cfg.solve)(nlp, &options) {
        Ok(s) => s,
        Err(e) => {
            println!(
                "{:>6} {:>6} {knots:>5}  problem error: {e}",
                cfg.solver, cfg.hessian_name
            );
            return None;
        }
    };
    let total = start.elapsed().as_secs_f64();
    let cpu = cpu_seconds().zip(cpu0).map(|(a, b)| a - b);
    let text = log
        .lock()
        .map(|b| String::from_utf8_lossy(&b).into_owned())
        .unwrap_or_default();
    let split = sqp_split(&text).map_or(String::new(), |(e, h, q)| {
        format!(
            "  eval {:.1} / model {:.1} / QP {:.1} ms/iter",
            1e3 * e / sol.iterations.max(1) as f64,
            1e3 * h / sol.iterations.max(1) as f64,
            1e3 * q / sol.iterations.max(1) as f64
        )
    });
    let r = Run {
        iterations: sol.iterations,
        total,
        cpu,
    };
    println!(
        "{:>6} {:>6} {:>5} {:>6} {:>6} {:>6} {:>9.3} {:>10.1} {:>8} {:>14.8} {:<12}{}",
        cfg.solver,
        cfg.hessian_name,
        knots,
        nlp.num_variables(),
        nlp.blocks().iter().map(|b| b.rows()).sum::<usize>(),
        r.iterations,
        1e3 * r.per_iter(),
        1e3 * r.total,
        r.cpu.map_or("-".to_string(), |c| format!("{:.0}", 1e3 * c)),
        sol.objective,
        sol.status.to_string(),
        split
    );
    Some(r)
}

fn main() {
    let mut configs = vec![
        Config {
            solver: "SQP",
            hessian_name: "exact",
            hessian: HessianMode::Exact,
            solve: sqp::solve,
        },
        Config {
            solver: "SQP",
            hessian_name: "part",
            hessian: HessianMode::Partitioned,
            solve: sqp::solve,
        },
    ];
    #[cfg(feature = "ipopt")]
    configs.extend([
        Config {
            solver: "IPOPT",
            hessian_name: "exact",
            hessian: HessianMode::Exact,
            solve: humanoid_nlp::ipopt::solve,
        },
        Config {
            solver: "IPOPT",
            hessian_name: "lbfgs",
            hessian: HessianMode::QuasiNewton,
            solve: humanoid_nlp::ipopt::solve,
        },
        Config {
            solver: "IPOPT",
            hessian_name: "part",
            hessian: HessianMode::Partitioned,
            solve: humanoid_nlp::ipopt::solve,
        },
    ]);
    let mut knots_list: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .filter(|&k| k >= 2)
        .collect();
    if knots_list.is_empty() {
        knots_list = vec![25, 50, 100, 200];
    }
    println!(
        "{:>6} {:>6} {:>5} {:>6} {:>6} {:>6} {:>9} {:>10} {:>8} {:>14} status",
        "solver", "hess", "N", "n", "m", "iter", "ms/iter", "total ms", "cpu ms", "objective"
    );
    // runs[k][c]: knot count k, configuration c.
    let mut runs: Vec<Vec<Option<Run>>> = Vec::new();
    for &knots in &knots_list {
        let nlp = CartPole { knots };
        runs.push(configs.iter().map(|c| run(c, knots, &nlp)).collect());
        println!();
    }
    let find = |solver: &str, hess: &str| {
        configs
            .iter()
            .position(|c| c.solver == solver && c.hessian_name == hess)
    };
    println!(
        "SQP time per iteration per knot relative to N = {} (1.0 = linear in N):",
        knots_list[0]
    );
    for hess in ["exact", "part"] {
        let Some(c) = find("SQP", hess) else { continue };
        let Some(base) = runs[0][c].as_ref() else {
            continue;
        };
        let line: Vec<String> = knots_list
            .iter()
            .zip(&runs)
            .filter_map(|(&k, r)| {
                let scale = k as f64 / knots_list[0] as f64;
                let r = r[c].as_ref()?;
                let cpu = r
                    .cpu_per_iter()
                    .zip(base.cpu_per_iter())
                    .filter(|c| c.1 > 0.0)
                    .map_or("-".to_string(), |(a, b)| format!("{:.2}", a / b / scale));
                Some(format!(
                    "N = {k}: wall {:.2}, cpu {cpu}",
                    r.per_iter() / base.per_iter() / scale
                ))
            })
            .collect();
        println!("  SQP {hess:>5}: {}", line.join(", "));
    }
    println!("SQP/IPOPT total wall time (cpu time):");
    for (a, b) in [
        ("exact", "exact"),
        ("part", "lbfgs"),
        ("part", "part"),
        ("part", "exact"),
    ] {
        let (Some(s), Some(i)) = (find("SQP", a), find("IPOPT", b)) else {
            continue;
        };
        let line: Vec<String> = knots_list
            .iter()
            .zip(&runs)
            .filter_map(|(&k, r)| {
                let (rs, ri) = (r[s].as_ref()?, r[i].as_ref()?);
                let cpu = rs
                    .cpu
                    .zip(ri.cpu)
                    .filter(|c| c.1 > 0.0)
                    .map_or("-".to_string(), |(x, y)| format!("{:.2}", x / y));
                Some(format!("N = {k}: {:.2} ({cpu})", rs.total / ri.total))
            })
            .collect();
        println!("  SQP {a:>5} / IPOPT {b:>5}: {}", line.join(", "));
    }
}
