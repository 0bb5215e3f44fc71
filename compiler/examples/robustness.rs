//! How often a solve from a perturbed initial guess reaches the optimum,
//! for the forward and the inverse formulation in the same run.
//!
//! ```text
//! cargo run --release -p humanoidc --features ipopt --example robustness -- [SPEC] [--runs N] [--seed S] [--only forward|inverse]
//! ```
//!
//! SPEC defaults to `specs/tud17_half_stride.gait`, solved on the spec's
//! grid (no mesh refinement) with IPOPT. Each run starts from the spec's
//! heuristic guess with every actuated joint angle at every node moved by
//! a seeded uniform amount in ±0.1 rad (then held to its bounds) and every
//! free phase duration drawn uniformly in its range; the inverse
//! formulation's accelerations and wrenches are then filled from the
//! forward dynamics of the perturbed point. Both formulations get the same
//! perturbed `(q, v, τ)` and durations. The reference optimum is the best
//! cost of the unperturbed solves of the two formulations; a run reaches
//! it when it ends optimal or acceptable with a cost within 1e-4
//! relative. Prints one line per run and the counts. `--only` solves one
//! formulation (the same perturbations, the reference its own unperturbed
//! optimum), so that the two can run side by side.

#[cfg(feature = "ipopt")]
fn main() {
    use std::path::PathBuf;

    use humanoidc::ir::{Discretization, Formulation};
    use humanoidc::lower::{DurLayout, GaitNlp};
    use humanoidc::solve::run::{lower_with_guess, nlp_options};

    let mut spec = PathBuf::from("specs/tud17_half_stride.gait");
    let mut runs = 20usize;
    let mut seed = 0x5eed_u64;
    let mut only: Option<usize> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut num = |what: &str| -> u64 {
            args.next().and_then(|n| n.parse().ok()).unwrap_or_else(|| {
                eprintln!("{what} needs a number");
                std::process::exit(2)
            })
        };
        match a.as_str() {
            "--runs" => runs = num("--runs") as usize,
            "--seed" => seed = num("--seed"),
            "--only" => {
                only = match args.next().as_deref() {
                    Some("forward") => Some(0),
                    Some("inverse") => Some(1),
                    _ => {
                        eprintln!("--only needs forward or inverse");
                        std::process::exit(2)
                    }
                }
            }
            _ => spec = PathBuf::from(a),
        }
    }
    let out = humanoidc::check::check_file(&spec);
    let Some(mut p) = out.ir else {
        eprintln!("{} does not check", spec.display());
        std::process::exit(1);
    };
    p.discretization = Discretization {
        mesh_tolerance: None,
        refine: 0,
        ..p.discretization
    };
    let with = |f: Formulation| {
        let mut q = p.clone();
        q.discretization.formulation = f;
        q
    };
    let problems = [with(Formulation::Forward), with(Formulation::Inverse)];
    let opts = nlp_options(&p, None);
    let solve = |nlp: &GaitNlp| humanoid_nlp::ipopt::solve(nlp, &opts).expect("IPOPT runs");

    let mut best = f64::INFINITY;
    let wanted = |f: usize| only.is_none_or(|o| o == f);
    for (f, (name, q)) in ["forward", "inverse"].iter().zip(&problems).enumerate() {
        if !wanted(f) {
            continue;
        }
        let nlp = lower_with_guess(q, None).expect("lowers");
        let sol = solve(&nlp);
        println!(
            "unperturbed {name}: {} after {} iterations, cost {:.6}, {:.1} s",
            sol.status, sol.iterations, sol.objective, sol.solve_time
        );
        if sol.status.is_success() {
            best = best.min(sol.objective);
        }
    }
    println!("reference optimum {best:.6}");

    // xorshift64*: uniform in [0, 1).
    let mut state = seed.max(1);
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut reached = [0usize; 2];
    for run in 0..runs {
        // One perturbation, drawn on the forward layout and copied into
        // the inverse one node by node.
        let mut base = lower_with_guess(&problems[0], None).expect("lowers");
        let (lo, hi) = {
            let (l, h) = base.bounds();
            (l.to_vec(), h.to_vec())
        };
        let mut x = base.x0.clone();
        for (pi, ph) in base.phases.iter().enumerate() {
            for k in 0..ph.nodes {
                let s0 = base.node_start(pi, k);
                for &iq in &base.robot.act_q {
                    let j = s0 + iq;
                    x[j] = (x[j] + 0.2 * (uniform() - 0.5)).clamp(lo[j], hi[j]);
                }
            }
            if let DurLayout::Var(i) = ph.dur
                && hi[i].is_finite()
            {
                x[i] = lo[i] + (hi[i] - lo[i]) * uniform();
            }
        }
        base.x0 = x;
        let mut line = format!("run {run:2}:");
        for (f, q) in problems.iter().enumerate() {
            if !wanted(f) {
                continue;
            }
            let mut nlp = lower_with_guess(q, None).expect("lowers");
            let per = base.shape.per_node();
            for (pi, ph) in base.phases.iter().enumerate() {
                for k in 0..ph.nodes {
                    let (a, b) = (base.node_start(pi, k), nlp.node_start(pi, k));
                    nlp.x0[b..b + per].copy_from_slice(&base.x0[a..a + per]);
                }
            }
            let last = base.phases.len() - 1;
            let (ea, eb) = (
                base.node_start(last, base.phases[last].nodes - 1) + per,
                nlp.node_start(last, nlp.phases[last].nodes - 1) + nlp.shape.per_node(),
            );
            nlp.x0[eb..].copy_from_slice(&base.x0[ea..]);
            nlp.fill_node_dynamics();
            nlp.place_feet_at_nodes();
            let sol = solve(&nlp);
            let ok = sol.status.is_success() && (sol.objective - best).abs() <= 1e-4 * best.abs();
            reached[f] += usize::from(ok);
            let verdict = if ok {
                "same".to_string()
            } else {
                sol.status.to_string()
            };
            line += &format!(
                "  {} {} it {:.6} {verdict}",
                ["forward", "inverse"][f],
                sol.iterations,
                sol.objective,
            );
        }
        println!("{line}");
    }
    let counts: Vec<String> = ["forward", "inverse"]
        .iter()
        .enumerate()
        .filter(|&(f, _)| wanted(f))
        .map(|(f, name)| format!("{name} {}/{runs}", reached[f]))
        .collect();
    println!("reached the optimum: {}", counts.join(", "));
}

#[cfg(not(feature = "ipopt"))]
fn main() {
    eprintln!("the robustness example needs IPOPT: run it with --features ipopt");
    std::process::exit(2);
}
