//! Helpers shared by the integration tests. Each test crate uses a subset.
#![allow(dead_code)]

use std::path::Path;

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

/// tud17's shipped spec, checked clean, on the spec's grid without the
/// mesh refinement (the rows hold at the nodes, and the verification
/// measures between them), with `nodes` nodes in every phase when given.
pub fn tud17(nodes: Option<usize>) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/tud17_half_stride.gait");
    let out = humanoidc::check::check_file(&path);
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
    use humanoid_nlp::Nlp;
    let nlp = humanoidc::solve::run::lower_with_guess(p, None).expect("lowers");
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut x);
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
