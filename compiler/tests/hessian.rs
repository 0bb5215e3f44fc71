//! The exact Hessian of the Lagrangian (`GaitNlp::lagrangian_hessian`,
//! hyper-dual tiles over each instance's seeded locals) against two
//! independent references, on tud17 and Talos at their initial guess and
//! at a perturbed point, with seeded pseudo-random multipliers:
//!
//! * every second derivative by its own scalar hyper-dual pass, every
//!   local seeded and no curvature assumed
//!   (`GaitNlp::hessian_values_reference`), which also shows that the
//!   declared pattern holds every nonzero: nothing falls outside it;
//! * central differences (Richardson-extrapolated) of the gradient of the
//!   Lagrangian `σ ∇f + Jᵀ λ` from the analytic shared Jacobian, which
//!   also shows that the declared pattern holds every nonzero.
//!
//! The worst entry error must be at most `1e-8 · max(1, max |H|)`.

use humanoid_nlp::Nlp;
use humanoidc::lower::GaitNlp;

mod common;

fn lower(spec: &str, nodes: &[usize]) -> GaitNlp {
    lower_as(spec, nodes, humanoidc::ir::Formulation::Forward)
}

fn lower_as(spec: &str, nodes: &[usize], f: humanoidc::ir::Formulation) -> GaitNlp {
    let mut p = common::spec_problem(spec, Some(nodes));
    p.discretization.formulation = f;
    humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers")
}

/// `σ ∇f(x) + J(x)ᵀ λ` from the analytic gradient and shared Jacobian.
fn lagrangian_gradient(nlp: &GaitNlp, x: &[f64], sigma: f64, lambda: &[f64]) -> Vec<f64> {
    let n = nlp.num_variables();
    let mut grad = vec![0.0; n];
    nlp.gradient(x, &mut grad);
    for g in &mut grad {
        *g *= sigma;
    }
    let js = nlp.jacobian_structure();
    let mut jac = vec![0.0; js.len()];
    nlp.jacobian_values(x, &mut jac);
    for (&(r, c), &v) in js.iter().zip(&jac) {
        grad[c] += lambda[r] * v;
    }
    grad
}

/// Worst errors of the exact Hessian against the all-dual reference and
/// against finite differences, max |H|, and the largest all-dual second
/// derivative outside the declared pattern, at `x`.
fn errors(nlp: &GaitNlp, x: &[f64], sigma: f64, lambda: &[f64]) -> (f64, f64, f64, f64) {
    let hs = nlp.hessian_structure();
    let mut h = vec![0.0; hs.len()];
    nlp.lagrangian_hessian(x, sigma, lambda, &mut h);
    assert!(h.iter().all(|v| v.is_finite()));
    let scale = h.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let mut reference = vec![0.0; hs.len()];
    let outside = nlp.hessian_values_reference(x, sigma, lambda, &mut reference);
    let dual_err = h
        .iter()
        .zip(&reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    // Finite differences, column by column, over the whole lower triangle:
    // entries outside the pattern must vanish.
    let n = nlp.num_variables();
    let mut dense = vec![0.0; n * n];
    for (&(i, j), &v) in hs.iter().zip(&h) {
        dense[i * n + j] += v;
    }
    // Central differences at small steps, Richardson-extrapolated: the
    // self-collision distance is regularised (1e-6 m²) and clamps its
    // segment parameters, so it curves sharply near the guess's symmetric
    // posture, and a step much above 1e-6 measures that curvature rather
    // than the second derivative.
    let step = 1e-6;
    let diff = |j: usize, d: f64| -> Vec<f64> {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[j] += d;
        xm[j] -= d;
        let gp = lagrangian_gradient(nlp, &xp, sigma, lambda);
        let gm = lagrangian_gradient(nlp, &xm, sigma, lambda);
        gp.iter()
            .zip(&gm)
            .map(|(a, b)| (a - b) / (2.0 * d))
            .collect()
    };
    // Where the gradient is large against the curvature, the rounding of
    // the 1e-6 step (about eps |g| / h) exceeds the bound: such a column
    // is differenced again at ten times the step, and an entry is checked
    // against the nearer of the two independent estimates.
    let bound = 1e-8 * scale;
    let richardson = |j: usize, h: f64| -> Vec<f64> {
        let (d1, d2) = (diff(j, h), diff(j, h / 2.0));
        d1.iter()
            .zip(&d2)
            .map(|(a, b)| (4.0 * b - a) / 3.0)
            .collect()
    };
    let mut fd_err = 0.0f64;
    let mut worst = (0, 0, 0.0, 0.0);
    for j in 0..n {
        let fine = richardson(j, step);
        let exact = |i: usize| dense[i * n + j];
        let coarse = (j..n)
            .any(|i| (fine[i] - exact(i)).abs() > bound)
            .then(|| richardson(j, 10.0 * step));
        for i in j..n {
            let mut fd = fine[i];
            if let Some(c) = &coarse
                && (c[i] - exact(i)).abs() < (fd - exact(i)).abs()
            {
                fd = c[i];
            }
            let e = (fd - exact(i)).abs();
            if e > fd_err {
                worst = (i, j, exact(i), fd);
            }
            fd_err = fd_err.max(e);
        }
    }
    let name = |v: usize| {
        nlp.var_blocks
            .iter()
            .find(|b| b.start <= v && v < b.start + b.len)
            .map(|b| format!("{}[{}]", b.name, v - b.start))
            .unwrap_or_default()
    };
    println!(
        "  worst finite-difference entry ({}, {}): exact {:.9e}, differences {:.9e}",
        name(worst.0),
        name(worst.1),
        worst.2,
        worst.3
    );
    (dual_err, fd_err, scale, outside)
}

fn check(spec: &str, nodes: &[usize]) {
    check_nlp(spec, nodes, &lower(spec, nodes));
}

fn check_nlp(spec: &str, nodes: &[usize], nlp: &GaitNlp) {
    let mut r = common::Lcg(0x4e55_1a4e);
    let lambda: Vec<f64> = (0..nlp.num_rows()).map(|_| 2.0 * r.next()).collect();
    let sigma = 0.7;
    for (what, amp) in [("initial guess", 0.0), ("perturbed", 0.02)] {
        let x = common::perturbed(nlp, 0x0dd_0003, amp);
        let (dual, fd, scale, outside) = errors(nlp, &x, sigma, &lambda);
        println!(
            "{spec} {nodes:?} at the {what}: {} nonzeros, max |H| {scale:.3e}, vs all-dual {dual:.2e}, vs finite differences {fd:.2e} (bound {:.2e}), outside the pattern {outside:.1e}",
            nlp.hessian_structure().len(),
            1e-8 * scale
        );
        assert_eq!(
            outside, 0.0,
            "an all-dual second derivative outside the pattern"
        );
        assert!(dual <= 1e-8 * scale, "all-dual {dual:e}, max |H| {scale:e}");
        assert!(
            fd <= 1e-8 * scale,
            "finite differences {fd:e}, max |H| {scale:e}"
        );
    }
}

#[test]
fn tud17_hessian_matches_all_dual_and_finite_differences() {
    check("tud17_half_stride.gait", &[2, 2]);
}

/// The inverse formulation's rows (RNEA, the contact terms, the defects on
/// `(q, v)`): the Hessian that is its default.
#[test]
fn tud17_inverse_hessian_matches_all_dual_and_finite_differences() {
    check_inverse("tud17_half_stride.gait");
}

/// [`check_nlp`] of `spec` in the inverse formulation on 2 + 2 nodes.
fn check_inverse(spec: &str) {
    let inverse = humanoidc::ir::Formulation::Inverse;
    let nlp = lower_as(spec, &[2, 2], inverse);
    check_nlp(&format!("{spec} (inverse)"), &[2, 2], &nlp);
}

#[test]
fn talos_hessian_matches_all_dual_and_finite_differences() {
    check("talos_half_stride.gait", &[2, 2]);
}

/// Talos in the inverse formulation: its curvature masks and the pattern
/// they declare.
#[test]
fn talos_inverse_hessian_matches_all_dual_and_finite_differences() {
    check_inverse("talos_half_stride.gait");
}

/// The exact Hessian is what the NLP passes a solver in the inverse
/// formulation or when the spec says `hessian exact`, and nothing in the
/// forward formulation otherwise.
#[test]
fn the_spec_chooses_the_hessian() {
    use humanoidc::ir::{Formulation, Hessian};
    let path = common::spec_path("five_link_walker.gait");
    let mut p = humanoidc::check::check_file(&path).ir.expect("checks");
    assert_eq!(p.solver.hessian, None, "the spec names none");
    let lowered = |p: &humanoidc::ir::Problem| {
        humanoidc::solve::run::lower_with_guess(p, None)
            .expect("lowers")
            .has_hessian()
    };
    p.discretization.formulation = Formulation::Inverse;
    assert!(lowered(&p), "inverse: exact by default");
    p.solver.hessian = Some(Hessian::Lbfgs);
    assert!(!lowered(&p));
    p.discretization.formulation = Formulation::Forward;
    p.solver.hessian = None;
    assert!(!lowered(&p), "forward: the quasi-Newton model by default");
    p.solver.hessian = Some(Hessian::Exact);
    assert!(lowered(&p));
    let mut nlp = lower("five_link_walker.gait", &[5]);
    assert!(!nlp.has_hessian());
    nlp.set_exact_hessian(true);
    assert!(nlp.has_hessian());
    let x = common::perturbed(&nlp, 1, 0.0);
    let lambda = vec![0.5; nlp.num_rows()];
    let hs = nlp.hessian_structure();
    let (mut a, mut b) = (vec![0.0; hs.len()], vec![0.0; hs.len()]);
    nlp.hessian_values(&x, 1.0, &lambda, &mut a);
    nlp.lagrangian_hessian(&x, 1.0, &lambda, &mut b);
    assert_eq!(a, b);
    assert!(a.iter().any(|&v| v != 0.0));
}
