//! The 1 kHz verifier (`humanoidc::verify`): exact on an analytically known
//! trajectory, the right size on a perturbed one, and consistent with the
//! NLP's own rows on the lowered five-link walker.

use std::path::Path;

use humanoid_nlp::Nlp;
use humanoidc::check::check_file;
use humanoidc::solve::run::lower_with_guess;
use humanoidc::verify::{self, PhaseNodes, scan_defects};

/// Double integrator `q̈ = τ`: `(q̇, v̇) = (v, τ)`.
fn double_integrator(_q: &[f64], v: &[f64], tau: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    Some((v.to_vec(), tau.to_vec()))
}

/// Per-node values, one vector per node.
type Samples = Vec<Vec<f64>>;

/// `q = t³ − 2t² + t/2`, `v = q̇`, `τ = q̈ = 6t − 4` (linear): the cubic
/// Hermite interpolant reproduces it exactly, so both defects vanish.
fn cubic_nodes(n: usize, d: f64) -> (Samples, Samples, Samples) {
    let mesh = humanoidc::ir::uniform_mesh(n);
    cubic_at(&mesh, d)
}

/// [`cubic_nodes`] at the node fractions `mesh` of a phase of length `d`.
fn cubic_at(mesh: &[f64], d: f64) -> (Samples, Samples, Samples) {
    let ts: Vec<f64> = mesh.iter().map(|m| d * m).collect();
    (
        ts.iter()
            .map(|t| vec![t * t * t - 2.0 * t * t + 0.5 * t])
            .collect(),
        ts.iter()
            .map(|t| vec![3.0 * t * t - 4.0 * t + 0.5])
            .collect(),
        ts.iter().map(|t| vec![6.0 * t - 4.0]).collect(),
    )
}

fn scan(q: &[Vec<f64>], v: &[Vec<f64>], tau: &[Vec<f64>], d: f64) -> verify::DefectScan {
    scan_on(&humanoidc::ir::uniform_mesh(q.len()), q, v, tau, d)
}

fn scan_on(
    mesh: &[f64],
    q: &[Vec<f64>],
    v: &[Vec<f64>],
    tau: &[Vec<f64>],
    d: f64,
) -> verify::DefectScan {
    let ph = PhaseNodes {
        t0: 0.0,
        duration: d,
        mesh,
        q,
        v,
        tau,
    };
    scan_defects(&ph, 1000.0, &["x".to_string()], double_integrator, |_| {})
}

#[test]
fn exact_cubic_has_no_defect() {
    let (q, v, tau) = cubic_nodes(5, 0.8);
    let s = scan(&q, &v, &tau, 0.8);
    assert_eq!(s.samples, 801, "0, 1 ms, …, 800 ms");
    assert!(s.qdot.value < 1e-12, "d_q {}", s.qdot.value);
    assert!(s.vdot.value < 1e-12, "d_v {}", s.vdot.value);
}

#[test]
fn exact_cubic_on_a_graded_mesh_has_no_defect() {
    // Nodes bunched at the start (interval shares 1/16, 1/16, 1/8, 1/4,
    // 1/2): every sample must find its own interval and its own step.
    let mesh = [0.0, 0.0625, 0.125, 0.25, 0.5, 1.0];
    let (q, v, tau) = cubic_at(&mesh, 0.8);
    let s = scan_on(&mesh, &q, &v, &tau, 0.8);
    assert_eq!(s.samples, 801);
    assert!(s.qdot.value < 1e-12, "d_q {}", s.qdot.value);
    assert!(s.vdot.value < 1e-12, "d_v {}", s.vdot.value);
    // The same values read on the even mesh are wrong, by O(1).
    let even = scan(&q, &v, &tau, 0.8);
    assert!(even.vdot.value > 0.1, "d_v {}", even.vdot.value);
}

#[test]
fn perturbed_velocity_gives_the_hermite_defect() {
    // v at node 2 raised by δ: on the intervals next to it the cubics move
    // by δ (H10' − H00)(s) in dq/dt − v, at most 4/(3√3) δ, and dv/dt by
    // δ H00'(s)/h, at most 1.5 δ / h (at s = ½).
    let (q, mut v, tau) = cubic_nodes(5, 0.8);
    let delta = 1e-3;
    let h = 0.2;
    v[2][0] += delta;
    let s = scan(&q, &v, &tau, 0.8);
    let dq = 4.0 / (3.0 * 3f64.sqrt()) * delta;
    assert!(
        (s.qdot.value - dq).abs() < 1e-4 * dq,
        "d_q {} vs {dq}",
        s.qdot.value
    );
    assert!(s.qdot.t > 0.2 && s.qdot.t < 0.6, "at t = {}", s.qdot.t);
    let dv = 1.5 * delta / h;
    assert!(
        (s.vdot.value - dv).abs() < 1e-9 * dv,
        "d_v {} vs {dv}",
        s.vdot.value
    );
    assert!(
        (s.vdot.t - 0.3).abs() < 1e-9 || (s.vdot.t - 0.5).abs() < 1e-9,
        "at t = {}",
        s.vdot.t
    );
}

#[test]
fn perturbed_torque_gives_the_hermite_defect() {
    // τ at node 1 raised by δ moves a_1 by δ: dv/dt − τ changes by
    // δ (H10'(s) − (1 − s)) = 3 δ s (s − 1), at most 0.75 δ (s = ½).
    let (q, v, mut tau) = cubic_nodes(5, 0.8);
    let delta = 2e-2;
    tau[1][0] += delta;
    let s = scan(&q, &v, &tau, 0.8);
    assert!(
        (s.vdot.value - 0.75 * delta).abs() < 1e-12,
        "d_v {}",
        s.vdot.value
    );
    // v moves by h δ H10(s), at most 4/27 h δ (s = ⅓) in dq/dt − v.
    let dq = 4.0 / 27.0 * 0.2 * delta;
    assert!(
        (s.qdot.value - dq).abs() < 1e-3 * dq,
        "d_q {} vs {dq}",
        s.qdot.value
    );
}

fn five_link() -> (humanoidc::check::CheckOutput, humanoidc::lower::GaitNlp) {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_link_walker.gait");
    let out = check_file(&spec);
    let nlp = lower_with_guess(out.ir.as_ref().expect("checks"), None).expect("lowers");
    (out, nlp)
}

/// Rows of the blocks whose name starts with `prefix`, from `g`.
fn rows<'a>(nlp: &'a humanoidc::lower::GaitNlp, g: &'a [f64], prefix: &str) -> Vec<&'a [f64]> {
    let mut r = 0;
    let mut out = Vec::new();
    for b in nlp.block_list() {
        if b.name.starts_with(prefix) {
            out.push(&g[r..r + b.rows()]);
        }
        r += b.rows();
    }
    out
}

#[test]
fn midpoint_defects_are_the_nlp_rows_times_three_over_two_h() {
    // At the heuristic initial guess the collocation defects are far from
    // zero. Sampled at exactly the nodes and the Hermite–Simpson midpoints,
    // the verifier's d_q, d_v are 0 at nodes and 3/(2h) |defect row| at
    // midpoints (see the module docs).
    let (out, nlp) = five_link();
    let p = out.ir.as_ref().expect("ir");
    let x = nlp.x0.clone();
    let mut g = vec![0.0; nlp.num_rows()];
    nlp.constraints(&x, &mut g);
    let ph = &nlp.phases[0];
    let d = nlp.duration(0, &x);
    let h = d / (ph.nodes - 1) as f64;
    let (nq, nv) = (nlp.robot.nq, nlp.robot.nv);
    let dyn_rows = rows(&nlp, &g, "dynamics[");
    assert_eq!(dyn_rows.len(), ph.nodes - 1);
    let inf = |r: &[f64]| r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let want_q = dyn_rows.iter().map(|r| inf(&r[..nq])).fold(0.0, f64::max) * 1.5 / h;
    let want_v = dyn_rows
        .iter()
        .map(|r| inf(&r[nq..nq + nv]))
        .fold(0.0, f64::max)
        * 1.5
        / h;
    assert!(want_q > 1e-3 && want_v > 1e-2, "the guess has defects");
    let v = verify::verify(p, &nlp, &x, Some(&out.sources), 2.0 / h);
    let got = &v.phases[0].defects;
    assert_eq!(got.samples, 2 * (ph.nodes - 1) + 1);
    assert!(
        (got.qdot.value - want_q).abs() < 1e-9 * want_q,
        "d_q {} vs {want_q}",
        got.qdot.value
    );
    assert!(
        (got.vdot.value - want_v).abs() < 1e-9 * want_v,
        "d_v {} vs {want_v}",
        got.vdot.value
    );
}

#[test]
fn node_checks_and_periodicity_match_the_nlp_rows() {
    let (out, nlp) = five_link();
    let p = out.ir.as_ref().expect("ir");
    let mut x = nlp.x0.clone();
    // Perturb one interior node's torques so that the wrenches change.
    let s0 = nlp.node_start(0, 10) + nlp.robot.nq + nlp.robot.nv;
    x[s0] += 5.0;
    let mut g = vec![0.0; nlp.num_rows()];
    nlp.constraints(&x, &mut g);
    let v = verify::verify(p, &nlp, &x, Some(&out.sources), 1000.0);

    // The NLP's wrench rows are in units of the robot's weight m g.
    let mg = nlp.robot.model.total_mass * 9.81;
    // min F_z over the nodes = min of the `push` rows (F_z >= 0 N).
    let fz = rows(&nlp, &g, "push.fz[")
        .iter()
        .map(|r| r[0] * mg)
        .fold(f64::INFINITY, f64::min);
    let got = v.phases[0].nodes.min_fz.expect("stance foot");
    assert!((got - fz).abs() < 1e-9 * fz.abs().max(1.0), "{got} vs {fz}");

    // Friction: cone rows [μ F_z, F_x] (planar), violation |F_x| − μ F_z.
    let fr = rows(&nlp, &g, "friction.cone[")
        .iter()
        .map(|r| (r[1].abs() - r[0]).max(0.0) * mg)
        .fold(0.0, f64::max);
    let got = v.phases[0].nodes.friction.value;
    assert!((got - fr).abs() < 1e-9 * fr.max(1.0), "{got} vs {fr}");

    // The 1 kHz normal-force check includes the nodes.
    let push = v
        .constraints
        .iter()
        .find(|c| c.name == "push")
        .expect("push checked");
    assert!(push.worst.value >= (-fz).max(0.0) - 1e-9);
    assert_eq!(push.span.as_ref().map(|s| s.line), Some(65));
    assert_eq!(push.samples, 701, "0..700 ms at 1 kHz");

    // Periodicity = largest |row| of the periodic block.
    let per = rows(&nlp, &g, "periodic[state]")
        .iter()
        .flat_map(|r| r.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let got = v.periodicity.expect("periodic spec");
    assert!((got - per).abs() < 1e-12 * per.max(1.0), "{got} vs {per}");
    assert!(per > 1e-3, "the guess is not periodic");

    // Every spec constraint with path rows is reported, with its line.
    let names: Vec<&str> = v.constraints.iter().map(|c| c.name.as_str()).collect();
    for n in ["limits", "friction", "push", "clearance"] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    assert!(
        v.summary()
            .starts_with("verify at 1000 Hz: dynamics defect max")
    );
}
