//! The progress display of `compile` where stderr is not a terminal (here
//! a pipe): plain `progress:` lines that name each solve (the mesh round
//! of at most `MAX_MESH_ROUNDS`, with its nodes) and carry the iteration
//! and the residuals the backend reports, ending with each solve's last
//! iteration. (`--message-format json` prints none: the message stream's
//! tests check it; the diagnosis's lines: `solve_infeasible.rs`.)

#![cfg(feature = "ipopt")]

use std::path::Path;
use std::process::Command;

use humanoidc::solve::run::MAX_MESH_ROUNDS;

/// `progress: STAGE: iteration N, inf_pr A, inf_du B, mu C; T s` as
/// `(STAGE, N, [A, B, C], T)`.
fn iteration_line(line: &str) -> Option<(String, u64, [f64; 3], f64)> {
    let rest = line.strip_prefix("progress: ")?;
    let (stage, rest) = rest.split_once(": iteration ")?;
    let (it, rest) = rest.split_once(", inf_pr ")?;
    let (pr, rest) = rest.split_once(", inf_du ")?;
    let (du, rest) = rest.split_once(", mu ")?;
    let (mu, t) = rest.split_once("; ")?;
    let num = |s: &str| s.parse::<f64>().ok();
    Some((
        stage.to_string(),
        it.parse().ok()?,
        [num(pr)?, num(du)?, num(mu)?],
        num(t.strip_suffix(" s")?)?,
    ))
}

/// The five-link walker with IPOPT: a start line per mesh round, `mesh
/// round k of at most 6, N nodes` with N the round's grid, and each
/// round's last iteration line, whose iteration is the round's iteration
/// count; the final one is the solve's, at the optimum (small residuals
/// and barrier parameter), and the times never run backwards.
#[test]
fn plain_lines_carry_the_round_the_iteration_and_the_residuals() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let o = Command::new(env!("CARGO_BIN_EXE_humanoidc"))
        .args([
            "compile",
            "--backend",
            "ipopt",
            "specs/five_link_walker.gait",
        ])
        .current_dir(&root)
        .output()
        .expect("humanoidc runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let progress: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    // The rounds as the summary gives them: `mesh refinement: K solves,
    // nodes 25 -> 31 -> …`.
    let summary = stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix("mesh refinement: "))
        .unwrap_or_else(|| panic!("no mesh refinement line: {stdout}"));
    let nodes: Vec<usize> = summary
        .split_once("nodes ")
        .and_then(|(_, r)| r.split(';').next())
        .expect("the rounds' nodes")
        .split(" -> ")
        .map(|n| n.trim().parse().expect("a node count"))
        .collect();
    assert!(nodes.len() >= 2, "the spec refines its grid: {summary}");
    let stages: Vec<String> = nodes
        .iter()
        .enumerate()
        .map(|(k, n)| format!("mesh round {k} of at most {MAX_MESH_ROUNDS}, {n} nodes"))
        .collect();
    let mut last_time = 0.0;
    let mut finals = Vec::new();
    for stage in &stages {
        let start = format!("progress: {stage}; ");
        assert_eq!(
            progress.iter().filter(|l| l.starts_with(&start)).count(),
            1,
            "{stage}: {progress:#?}"
        );
        let its: Vec<(String, u64, [f64; 3], f64)> = progress
            .iter()
            .filter_map(|l| iteration_line(l))
            .filter(|(s, ..)| s == stage)
            .collect();
        let last = its
            .last()
            .unwrap_or_else(|| panic!("{stage}: no iteration"));
        for (_, _, res, t) in &its {
            assert!(res.iter().all(|r| r.is_finite() && *r >= 0.0), "{res:?}");
            assert!(*t >= last_time, "time runs backwards: {progress:#?}");
            last_time = *t;
        }
        finals.push(last.clone());
    }
    // Nothing but the rounds' stages.
    assert!(
        progress.iter().all(|l| stages
            .iter()
            .any(|s| l.starts_with(&format!("progress: {s}")))),
        "{progress:#?}"
    );
    let after = stdout.split_once(" after ").map(|(_, r)| r);
    let iterations: u64 = after
        .and_then(|r| r.split_once(' '))
        .and_then(|(n, _)| n.parse().ok())
        .expect("`optimal after N iterations`");
    let (_, it, [pr, du, mu], _) = finals.last().expect("a round").clone();
    assert_eq!(it, iterations, "{stdout}");
    // IPOPT stops on the scaled dual infeasibility; the logged `inf_du` is
    // unscaled and may exceed the tolerance by the scaling factor (1.7e-6
    // measured).
    assert!(pr <= 1e-6 && du <= 1e-4 && mu <= 1e-6, "{pr} {du} {mu}");
    // Not quiet: the iteration table is there too, the progress lines
    // besides it.
    assert!(stderr.contains("inf_pr"), "{stderr}");
}
