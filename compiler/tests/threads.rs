//! The node kernels are evaluated in parallel (rayon) and assembled in a
//! fixed order: the NLP's values, Jacobian, gradient and Hessian are bit
//! for bit the same at 1 and 2 threads, and so is a whole solve.

use humanoid_nlp::Nlp;
use humanoidc::lower::GaitNlp;

mod common;

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

/// Every evaluation of `nlp` at its initial point moved a little, with
/// multipliers for the Hessian, as bits.
fn evaluations(nlp: &GaitNlp) -> Vec<u64> {
    let n = nlp.num_variables();
    let mut x = vec![0.0; n];
    nlp.initial_point(&mut x);
    for (k, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * ((k * 7919) % 13) as f64;
    }
    let m = nlp.num_rows();
    let lambda: Vec<f64> = (0..m)
        .map(|i| ((i * 31) % 17) as f64 / 17.0 - 0.5)
        .collect();
    let mut out = vec![nlp.objective(&x)];
    let mut grad = vec![0.0; n];
    nlp.gradient(&x, &mut grad);
    out.extend(grad);
    let mut g = vec![0.0; m];
    nlp.constraints(&x, &mut g);
    out.extend(g);
    let mut jac = vec![0.0; nlp.jacobian_structure().len()];
    nlp.jacobian_values(&x, &mut jac);
    out.extend(jac);
    let mut hess = vec![0.0; nlp.hessian_structure().len()];
    nlp.lagrangian_hessian(&x, 0.7, &lambda, &mut hess);
    out.extend(hess);
    out.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn tud17_evaluations_are_the_same_bits_at_1_and_2_threads() {
    let mut p = common::spec_problem("tud17_half_stride.gait", None);
    for ph in &mut p.gait.phases {
        ph.nodes = 3;
    }
    let nlp = humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers");
    let one = pool(1).install(|| evaluations(&nlp));
    let two = pool(2).install(|| evaluations(&nlp));
    assert_eq!(one.len(), two.len());
    let differ = one.iter().zip(&two).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "{differ} of {} values differ", one.len());
}

/// The five-link walker solved at 1 and at 2 threads (with its coarse
/// passes and refinement, L-BFGS): the same solution, bit for bit. The
/// exact Hessian's values are compared above.
#[cfg(feature = "ipopt")]
#[test]
fn five_link_solution_is_the_same_bits_at_1_and_2_threads() {
    use humanoidc::solve::run::{SolveOptions, solve_problem};
    let p = common::spec_problem("five_link_walker.gait", None);
    let solve = |threads: usize| {
        pool(threads).install(|| {
            let s = solve_problem(&p, None, &SolveOptions::default()).expect("solves");
            assert!(s.gait.status.is_success(), "{}", s.gait.status);
            (
                s.solution.iterations,
                s.solution
                    .x
                    .iter()
                    .map(|v| v.to_bits())
                    .collect::<Vec<u64>>(),
            )
        })
    };
    let (one, two) = (solve(1), solve(2));
    println!("{} iterations on the last grid", one.0);
    assert_eq!(one, two);
}
