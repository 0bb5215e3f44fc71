//! `discretization { formulation inverse }`: the accelerations and the
//! contact wrenches as node variables, held by inverse-dynamics rows. The
//! inverse NLP is the forward one with `[a; f]` lifted into variables, so
//! at a point lifted from the forward NLP's by the forward dynamics it has
//! the forward NLP's objective and defects, and its inverse-dynamics rows
//! vanish; its shared Jacobian matches the per-kernel duals; and solved,
//! it reaches the forward optimum.

use humanoid_nlp::Nlp;
use humanoidc::ir::{Formulation, Problem};
use humanoidc::lower::GaitNlp;

mod common;

fn problem(spec: &str, nodes: Option<&[usize]>, f: Formulation) -> Problem {
    let mut p = common::spec_problem(spec, nodes);
    p.discretization.formulation = f;
    p
}

fn lower(spec: &str, nodes: Option<&[usize]>, f: Formulation) -> GaitNlp {
    humanoidc::solve::run::lower_with_guess(&problem(spec, nodes, f), None).expect("lowers")
}

#[test]
fn inverse_shared_jacobian_matches_per_kernel_duals() {
    for (spec, nodes) in [
        ("five_link_walker.gait", None),
        ("tud17_half_stride.gait", Some(&[5, 3][..])),
    ] {
        let nlp = lower(spec, nodes, Formulation::Inverse);
        // At the guess and at a perturbed point.
        let points = [0.0, 0.05].map(|amp| common::perturbed(&nlp, 0x1a7e, amp));
        common::assert_shared_jacobian(spec, &nlp, points);
    }
}

/// The forward NLP's point carried into the inverse NLP: node `[q; v; τ]`
/// and every variable after the nodes copied, `[a; f]` and the midpoint
/// blocks from the forward dynamics.
fn lifted(fwd: &GaitNlp, inv: &mut GaitNlp, x: &[f64]) -> Vec<f64> {
    let (pf, pi) = (fwd.shape.per_node(), inv.shape.per_node());
    let mut y = vec![0.0; inv.num_variables()];
    for (ph, (a, b)) in fwd.phases.iter().zip(&inv.phases).enumerate() {
        for k in 0..a.nodes {
            let (sa, sb) = (fwd.node_start(ph, k), inv.node_start(ph, k));
            y[sb..sb + pf].copy_from_slice(&x[sa..sa + pf]);
        }
        let _ = b;
    }
    let last = fwd.phases.len() - 1;
    let (ea, eb) = (
        fwd.node_start(last, fwd.phases[last].nodes - 1) + pf,
        inv.node_start(last, inv.phases[last].nodes - 1) + pi,
    );
    y[eb..].copy_from_slice(&x[ea..]);
    inv.x0 = y;
    inv.fill_node_dynamics();
    inv.x0.clone()
}

#[test]
fn the_inverse_nlp_is_the_forward_one_lifted() {
    for (spec, nodes) in [
        ("five_link_walker.gait", None),
        ("tud17_half_stride.gait", Some(&[6, 4][..])),
    ] {
        let fwd = lower(spec, nodes, Formulation::Forward);
        let mut inv = lower(spec, nodes, Formulation::Inverse);
        assert_eq!(inv.shape.na, inv.shape.nv);
        assert!(inv.num_variables() > fwd.num_variables());
        let mut x = vec![0.0; fwd.num_variables()];
        fwd.initial_point(&mut x);
        let y = lifted(&fwd, &mut inv, &x);
        let (fo, io) = (fwd.objective(&x), inv.objective(&y));
        assert!(
            (fo - io).abs() <= 1e-12 * fo.abs().max(1.0),
            "{spec}: objective {fo} forward, {io} inverse"
        );
        let mut gf = vec![0.0; fwd.num_rows()];
        let mut gi = vec![0.0; inv.num_rows()];
        fwd.constraints(&x, &mut gf);
        inv.constraints(&y, &mut gi);
        // Every forward block has its inverse counterpart of the same label
        // with the same leading rows (the inverse defect adds its midpoint
        // rows after them); the inverse-dynamics rows of the nodes and
        // midpoints vanish.
        let fb = fwd.block_list();
        let ib = inv.block_list();
        let start = |bl: &[humanoid_nlp::ConstraintBlock], i: usize| -> usize {
            bl[..i].iter().map(|b| b.rows()).sum()
        };
        let mut matched = 0;
        let mut worst_id = 0.0f64;
        for (i, b) in ib.iter().enumerate() {
            let r0 = start(ib, i);
            let rows = &gi[r0..r0 + b.rows()];
            if b.name.starts_with("inverse_dynamics[") || b.name.starts_with("impact[") {
                worst_id = rows.iter().fold(worst_id, |w, v| w.max(v.abs()));
                continue;
            }
            let Some(j) = fb.iter().position(|c| c.name == b.name) else {
                continue;
            };
            let f0 = start(fb, j);
            let n = fb[j].rows();
            for (k, (a, c)) in rows[..n].iter().zip(&gf[f0..f0 + n]).enumerate() {
                assert!(
                    (a - c).abs() <= 1e-9 * (1.0 + c.abs()),
                    "{spec}: {} row {k}: {a} inverse, {c} forward",
                    b.name
                );
            }
            if b.name.starts_with("dynamics[") {
                worst_id = rows[n..].iter().fold(worst_id, |w, v| w.max(v.abs()));
            }
            matched += 1;
        }
        assert_eq!(matched, fb.len(), "{spec}: every forward block matched");
        // Both walkers have an inelastic touchdown: its impulses are
        // variables, held by their impact rows.
        assert!(ib.iter().any(|b| b.name.starts_with("impact[")), "{spec}");
        eprintln!("{spec}: worst inverse-dynamics row at the lifted point {worst_id:e}");
        assert!(worst_id <= 1e-8, "{spec}: {worst_id:e}");
    }
}

/// The inverse form of the five-link walker reaches the forward optimum
/// (432.13, `docs/transcription.md`) and holds 1e-4 at 1 kHz after the
/// mesh refinement the spec asks for.
#[cfg(feature = "ipopt")]
#[test]
fn five_link_inverse_reaches_the_forward_optimum() {
    use humanoidc::ir::Backend;
    use humanoidc::solve::GaitStatus;
    use humanoidc::solve::run::{SolveOptions, solve_problem};
    let mut p = problem("five_link_walker.gait", None, Formulation::Inverse);
    p.solver.backend = Backend::Ipopt;
    let solved = solve_problem(&p, None, &SolveOptions::default()).expect("solves");
    let gait = &solved.gait;
    assert_eq!(gait.status, GaitStatus::Optimal);
    let rounds: Vec<_> = gait
        .mesh_rounds
        .iter()
        .map(|r| (r.nodes.clone(), r.iterations))
        .collect();
    eprintln!(
        "five-link inverse: cost {}, rounds {rounds:?}, {:.2} s",
        gait.objective, gait.solve_time
    );
    assert!(
        (gait.objective - 432.13).abs() <= 0.005 * 432.13,
        "cost {}",
        gait.objective
    );
    let v = common::verify_solved(&solved);
    assert!(v.max_qdot_defect() <= 1e-4, "{}", v.summary());
    assert!(v.max_vdot_defect() <= 1e-4, "{}", v.summary());
    let worst = v.worst_constraint().map_or(0.0, |c| c.worst.value);
    assert!(worst <= 1e-4, "{}", v.summary());
}

#[test]
fn the_spec_chooses_the_formulation() {
    let path = common::spec_path("five_link_walker.gait");
    let text = std::fs::read_to_string(&path).expect("spec");
    let plain = humanoidc::check::check_source(&path, text.clone());
    let ir = plain.ir.expect("checks");
    assert_eq!(ir.discretization.formulation, Formulation::Forward);
    let inverse = text.replacen(
        "discretization {",
        "discretization {\n    formulation inverse",
        1,
    );
    assert_ne!(inverse, text);
    let out = humanoidc::check::check_source(&path, inverse);
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    let ir = out.ir.expect("checks");
    assert_eq!(ir.discretization.formulation, Formulation::Inverse);
    let nlp = humanoidc::lower::GaitNlp::new(
        &ir,
        humanoidc::lower::RobotModel::from_ir(&ir).expect("model"),
    )
    .expect("lowers");
    // Point feet in the plane: 2 force rows each; a node is [q v τ a f a_m f_m].
    let s = nlp.shape;
    assert_eq!((s.nq, s.nv, s.nu, s.na, s.nf, s.nm), (7, 7, 4, 7, 4, 11));
    assert_eq!(nlp.num_vars(), 25 * 40);
}
