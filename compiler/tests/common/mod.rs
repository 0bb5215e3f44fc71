//! Helpers shared by the integration tests. Each test crate uses a subset.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use humanoid_nlp::Nlp;
use humanoidc::ir::Problem;
use humanoidc::lower::GaitNlp;
use humanoidc::solve::Solved;
use humanoidc::verify::{DEFAULT_RATE_HZ, Verification, verify};

/// The independent verification of a solve's final solution at the
/// default rate (1 kHz), without the spec's sources.
pub fn verify_solved(solved: &Solved) -> Verification {
    verify(
        &solved.problem,
        &solved.nlp,
        &solved.solution.x,
        None,
        DEFAULT_RATE_HZ,
    )
}

/// Runs `cmd` (a `humanoidc` command) to its end: its exit code (−1 when a
/// signal ended it), stdout and stderr.
pub fn run(cmd: &mut std::process::Command) -> (i32, String, String) {
    let o = cmd.output().expect("humanoidc runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// An empty temporary directory path `humanoidc-NAME-PID` (removed if a
/// run before left it).
pub fn fresh_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("humanoidc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The shipped spec `specs/NAME`.
pub fn spec_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name)
}

/// The shipped spec `specs/NAME`, checked, with `nodes[i]` nodes in phase
/// `i` when given.
pub fn spec_problem(name: &str, nodes: Option<&[usize]>) -> Problem {
    let mut p = humanoidc::check::check_file(&spec_path(name))
        .ir
        .expect("spec checks");
    if let Some(nodes) = nodes {
        for (ph, &n) in p.gait.phases.iter_mut().zip(nodes) {
            ph.nodes = n;
        }
    }
    p
}

/// A seeded pseudo-random sequence in (−0.5, 0.5).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next value.
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
    }
}

/// The initial point of `nlp`.
pub fn guess(nlp: &GaitNlp) -> Vec<f64> {
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut x);
    x
}

/// The initial point of `nlp`, moved by `amp` times a seeded
/// pseudo-random amount ([`Lcg`]) per variable.
pub fn perturbed(nlp: &GaitNlp, seed: u64, amp: f64) -> Vec<f64> {
    let mut x = guess(nlp);
    let mut r = Lcg(seed);
    for v in &mut x {
        *v += amp * r.next();
    }
    x
}

/// Asserts that the shared and the per-kernel dual Jacobian of `nlp` at
/// `points` differ by at most 1e-12 in `|a − b| / (1 + max_row |b|)`
/// (round-off relative to the row's scale: the chain rule sums the same
/// terms in another order), and that the constraint values there are bit
/// for bit those of the kernels one by one; prints the largest difference
/// under `label`.
pub fn assert_shared_jacobian(
    label: &str,
    nlp: &GaitNlp,
    points: impl IntoIterator<Item = Vec<f64>>,
) {
    let js = nlp.jacobian_structure();
    let nnz = js.len();
    let mut worst = 0.0f64;
    for x in points {
        let mut shared = vec![0.0; nnz];
        let mut reference = vec![0.0; nnz];
        nlp.jacobian_values(&x, &mut shared);
        nlp.jacobian_values_unshared(&x, &mut reference);
        assert!(reference.iter().all(|v| v.is_finite()));
        let mut row_scale = vec![0.0f64; nlp.num_rows()];
        for (k, &(r, _)) in js.iter().enumerate() {
            row_scale[r] = row_scale[r].max(reference[k].abs());
        }
        for (k, (a, b)) in shared.iter().zip(&reference).enumerate() {
            worst = worst.max((a - b).abs() / (1.0 + row_scale[js[k].0]));
        }
        let m = nlp.num_rows();
        let (mut g, mut g_ref) = (vec![0.0; m], vec![0.0; m]);
        nlp.constraints(&x, &mut g);
        nlp.constraints_unshared(&x, &mut g_ref);
        assert_eq!(g, g_ref);
    }
    eprintln!("{label}: max relative difference {worst:e}");
    assert!(worst <= 1e-12, "{label}: max relative difference {worst:e}");
}

/// tud17's shipped spec, checked clean, on the spec's grid without the
/// mesh refinement (the rows hold at the nodes, and the verification
/// measures between them), with `nodes` nodes in every phase when given.
pub fn tud17(nodes: Option<usize>) -> Problem {
    let out = humanoidc::check::check_file(&spec_path("tud17_half_stride.gait"));
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    let mut p = out.ir.expect("checks");
    p.discretization.mesh_tolerance = None;
    if let Some(n) = nodes {
        for ph in &mut p.gait.phases {
            ph.nodes = n;
        }
    }
    p
}

/// `p` lowered with its own guess, the guess `x` and the rows `g` there.
pub fn rows_at_guess(p: &Problem) -> (GaitNlp, Vec<f64>, Vec<f64>) {
    let nlp = humanoidc::solve::run::lower_with_guess(p, None).expect("lowers");
    let x = guess(&nlp);
    let mut g = vec![0.0; nlp.num_rows()];
    nlp.constraints(&x, &mut g);
    (nlp, x, g)
}

/// A block of rows at one node, named `PREFIX…[PHASE][K]`.
pub struct NodeBlock {
    /// The block's name.
    pub name: String,
    /// Its first row.
    pub row: usize,
    /// Its number of rows.
    pub rows: usize,
    /// Phase index.
    pub phase: usize,
    /// Node in the phase.
    pub k: usize,
}

/// The blocks of `nlp` whose names start with `prefix` and end with
/// `[PHASE][K]`, in row order.
pub fn node_blocks(nlp: &GaitNlp, prefix: &str) -> Vec<NodeBlock> {
    let mut out = Vec::new();
    let mut row = 0;
    for b in nlp.block_list() {
        if b.name.starts_with(prefix) {
            let (head, k) = b
                .name
                .trim_end_matches(']')
                .rsplit_once("][")
                .expect("a node");
            let phase = head.rsplit_once('[').expect("a phase").1;
            out.push(NodeBlock {
                name: b.name.clone(),
                row,
                rows: b.rows(),
                phase: nlp
                    .phases
                    .iter()
                    .position(|ph| ph.name == phase)
                    .expect("phase"),
                k: k.parse().expect("node"),
            });
        }
        row += b.rows();
    }
    out
}
