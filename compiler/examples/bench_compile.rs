//! Solves of the shipped specs through IPOPT, one line per combination of
//! formulation, Hessian and thread count, with the iterations, the time
//! spent in the NLP's evaluations, the time IPOPT spends on its own (its
//! factorisations and linear algebra: wall minus evaluations) and the wall
//! time; then, per spec, the cost of one exact Hessian of the dynamics
//! rows per node against one node's contact-constrained dynamics and one
//! RNEA.
//!
//! ```text
//! cargo run --release -p humanoidc --example bench_compile -- [SPEC...] [--max-iter N] [--threads 1,2] [--hessian lbfgs,exact] [--formulation forward,inverse]
//! ```
//!
//! SPECs default to tud17, Talos and the five-link walker. Each is solved
//! once per combination on the spec's own grid (no coarse passes, no mesh
//! refinement: the per-iteration work is what this compares) from the
//! heuristic guess, in both formulations (`forward` and `inverse`)
//! unless `--formulation` names them. `--max-iter N` caps the iterations below the spec's
//! `max_iterations` (the output says so). It prints figures and asserts
//! nothing.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use humanoid_dynamics::Data;
use humanoid_nlp::{ConstraintBlock, Element, Nlp};
use humanoidc::ir::{Formulation, Hessian};
use humanoidc::lower::GaitNlp;
use humanoidc::solve::run::{lower_with_guess, nlp_options};

/// `nlp` with the wall time of every evaluation callback added up.
struct Timed<'a> {
    nlp: &'a GaitNlp,
    eval: Mutex<f64>,
    hessian: Mutex<f64>,
}

impl Timed<'_> {
    fn time<R>(&self, total: &Mutex<f64>, f: impl FnOnce() -> R) -> R {
        let t = Instant::now();
        let r = f();
        *total.lock().expect("timer") += t.elapsed().as_secs_f64();
        r
    }
}

impl Nlp for Timed<'_> {
    fn num_variables(&self) -> usize {
        self.nlp.num_variables()
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.nlp.variable_bounds(lower, upper)
    }
    fn initial_point(&self, x0: &mut [f64]) {
        self.nlp.initial_point(x0)
    }
    fn blocks(&self) -> Vec<ConstraintBlock> {
        self.nlp.blocks()
    }
    fn objective(&self, x: &[f64]) -> f64 {
        self.time(&self.eval, || self.nlp.objective(x))
    }
    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        self.time(&self.eval, || self.nlp.gradient(x, grad))
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        self.time(&self.eval, || self.nlp.constraints(x, g))
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.nlp.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.time(&self.eval, || self.nlp.jacobian_values(x, values))
    }
    fn has_hessian(&self) -> bool {
        self.nlp.has_hessian()
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.nlp.hessian_structure()
    }
    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) {
        self.time(&self.hessian, || {
            self.nlp.hessian_values(x, sigma, lambda, values)
        })
    }
    fn elements(&self) -> Vec<Element> {
        self.nlp.elements()
    }
    fn element_objective_gradient(&self, element: usize, x: &[f64], grad_local: &mut [f64]) {
        self.time(&self.eval, || {
            self.nlp.element_objective_gradient(element, x, grad_local)
        })
    }
}

/// Comma-separated values of `--flag`.
fn list<T>(arg: Option<String>, parse: impl Fn(&str) -> Option<T>) -> Vec<T> {
    let Some(a) = arg else {
        eprintln!("a list is missing");
        std::process::exit(2);
    };
    a.split(',')
        .map(|s| {
            parse(s).unwrap_or_else(|| {
                eprintln!("cannot read `{s}`");
                std::process::exit(2)
            })
        })
        .collect()
}

fn main() {
    let mut specs: Vec<PathBuf> = Vec::new();
    let mut max_iter: Option<usize> = None;
    let mut threads = vec![1, 2];
    let mut hessians = vec![Hessian::Lbfgs, Hessian::Exact];
    let mut formulations = vec![Formulation::Forward, Formulation::Inverse];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--max-iter" => max_iter = list(args.next(), |s| s.parse().ok()).first().copied(),
            "--threads" => threads = list(args.next(), |s| s.parse().ok()),
            "--hessian" => {
                hessians = list(args.next(), |s| match s {
                    "exact" => Some(Hessian::Exact),
                    "lbfgs" => Some(Hessian::Lbfgs),
                    _ => None,
                })
            }
            "--formulation" => {
                formulations = list(args.next(), |s| match s {
                    "forward" => Some(Formulation::Forward),
                    "inverse" => Some(Formulation::Inverse),
                    _ => None,
                })
            }
            _ => specs.push(PathBuf::from(a)),
        }
    }
    if specs.is_empty() {
        specs = [
            "specs/tud17_half_stride.gait",
            "specs/talos_half_stride.gait",
            "specs/five_link_walker.gait",
        ]
        .map(PathBuf::from)
        .to_vec();
    }
    for spec in &specs {
        for &f in &formulations {
            bench_spec(spec, f, max_iter, &threads, &hessians);
        }
    }
}

fn bench_spec(
    spec: &Path,
    formulation: Formulation,
    max_iter: Option<usize>,
    threads: &[usize],
    hessians: &[Hessian],
) {
    let out = humanoidc::check::check_file(spec);
    let Some(mut p) = out.ir.clone() else {
        eprintln!("{} does not check", spec.display());
        std::process::exit(1);
    };
    p.discretization.formulation = formulation;
    let p = &p;
    let name = match formulation {
        Formulation::Forward => "forward",
        Formulation::Inverse => "inverse",
    };
    let mut nlp = match lower_with_guess(p, None) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("lowering failed: {e}");
            std::process::exit(1);
        }
    };
    let nodes: usize = nlp.phases.iter().map(|ph| ph.nodes).sum();
    println!(
        "spec {} {name} nodes {nodes} variables {} rows {} jacobian_nonzeros {} hessian_nonzeros {}",
        spec.display(),
        nlp.num_vars(),
        nlp.num_rows(),
        nlp.jacobian_structure().len(),
        nlp.hessian_structure().len()
    );
    per_node_costs(&nlp, nodes);
    let mut opts = nlp_options(p, None);
    if let Some(n) = max_iter {
        println!(
            "  iterations capped at {n} by --max-iter (spec: {})",
            opts.max_iterations
        );
        opts.max_iterations = n.min(opts.max_iterations);
    }
    for &hessian in hessians {
        nlp.set_exact_hessian(hessian == Hessian::Exact);
        for &t in threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .expect("thread pool");
            let timed = Timed {
                nlp: &nlp,
                eval: Mutex::new(0.0),
                hessian: Mutex::new(0.0),
            };
            let start = Instant::now();
            let sol = pool.install(|| solve(&timed, &opts));
            let wall = start.elapsed().as_secs_f64();
            let eval = *timed.eval.lock().expect("timer");
            let hess = *timed.hessian.lock().expect("timer");
            match sol {
                Some(sol) => println!(
                    "  {name} {:<5} threads {t} status {} iterations {} objective {:.6e} eval_s {:.3} (hessian {:.3}) ipopt_own_s {:.3} wall_s {:.3}",
                    match hessian {
                        Hessian::Exact => "exact",
                        Hessian::Lbfgs => "lbfgs",
                    },
                    sol.status,
                    sol.iterations,
                    sol.objective,
                    eval + hess,
                    hess,
                    wall - eval - hess,
                    wall
                ),
                None => println!("  threads {t}: this build has no IPOPT"),
            }
        }
    }
}

#[cfg(feature = "ipopt")]
fn solve(nlp: &dyn Nlp, opts: &humanoid_nlp::Options) -> Option<humanoid_nlp::Solution> {
    match humanoid_nlp::ipopt::solve(nlp, opts) {
        Ok(s) => Some(s),
        Err(e) => {
            eprintln!("ipopt: {e}");
            None
        }
    }
}

#[cfg(not(feature = "ipopt"))]
fn solve(_: &dyn Nlp, _: &humanoid_nlp::Options) -> Option<humanoid_nlp::Solution> {
    None
}

/// The exact Hessian of the dynamics rows alone (weights on the `dynamics`
/// groups' rows, none elsewhere: the other instances are skipped) per node,
/// against one node's contact-constrained dynamics and one RNEA at `f64`,
/// at the initial point, on one thread.
fn per_node_costs(nlp: &GaitNlp, nodes: usize) {
    let n = nlp.num_variables();
    let mut x = vec![0.0; n];
    nlp.initial_point(&mut x);
    let mut lambda = vec![0.0; nlp.num_rows()];
    let mut row = 0;
    for b in nlp.block_list() {
        if nlp.groups[b.tag as usize].name == "dynamics" {
            lambda[row..row + b.rows()].fill(1.0);
        }
        row += b.rows();
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    let mean = |reps: usize, f: &mut dyn FnMut()| {
        f();
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        t.elapsed().as_secs_f64() / reps as f64
    };
    let mut h = vec![0.0; nlp.hessian_structure().len()];
    let hess_s = pool.install(|| mean(2, &mut || nlp.lagrangian_hessian(&x, 0.0, &lambda, &mut h)));
    let s = nlp.shape;
    let per = s.per_node();
    let x0 = &x[nlp.node_start(0, 0)..nlp.node_start(0, 0) + per];
    let contacts = nlp.phases[0].contacts.clone();
    let mut data = Data::<f64>::new(&nlp.robot.model);
    let dyn_s = mean(200, &mut || {
        std::hint::black_box(humanoidc::lower::kernel::node_dynamics(
            &nlp.robot, &s, &mut data, x0, &contacts,
        ));
    });
    let q = nalgebra::DVector::from_column_slice(&x0[..s.nq]);
    let v = nalgebra::DVector::from_column_slice(&x0[s.nq..s.nq + s.nv]);
    let a = nalgebra::DVector::zeros(s.nv);
    let rnea_s = mean(1000, &mut || {
        std::hint::black_box(humanoid_dynamics::rnea::rnea(
            &nlp.robot.model,
            &mut data,
            &q,
            &v,
            &a,
        ));
    });
    let per_node = hess_s / nodes as f64;
    println!(
        "  dynamics-row hessian per node {:.3} ms = {:.0} x one contact dynamics ({:.1} us) = {:.0} x one RNEA ({:.1} us); whole hessian of the dynamics rows {:.3} s",
        per_node * 1e3,
        per_node / dyn_s,
        dyn_s * 1e6,
        per_node / rnea_s,
        rnea_s * 1e6,
        hess_s
    );
}
