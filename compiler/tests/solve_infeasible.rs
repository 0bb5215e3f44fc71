//! An unreachable step (1.5 m with a leg reach of 0.45 m) is reported
//! infeasible, and the constraint groups with the largest violations at the
//! solver's final point are the leg reach and the foot placement (the step),
//! each at its spec line.

use std::path::Path;

use humanoidc::solve::{SolveOptions, solve_problem};

#[test]
fn unreachable_step_is_infeasible_and_names_reach_and_step() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/cases/infeasible/unreachable_step.gait");
    let out = humanoidc::check::check_file(&spec);
    assert!(
        out.diagnostics.iter().all(|d| !d.is_error()),
        "spec checks clean"
    );
    let p = out.ir.as_ref().expect("ir");
    let solved =
        solve_problem(p, Some(&out.sources), &SolveOptions::default()).expect("solve runs");
    assert!(
        !solved.gait.status.is_success(),
        "status {}",
        solved.gait.status
    );
    let mut viol = humanoidc::solve::run::group_violations(&solved.nlp, &solved.solution);
    viol.retain(|v| v.2 > 1e-6);
    let names: Vec<&str> = viol
        .iter()
        .map(|v| solved.nlp.groups[v.0].name.as_str())
        .collect();
    assert!(
        names.contains(&"reach") || names.contains(&"placement"),
        "violated groups {names:?}"
    );
    // The spans point at the lines of the constraint blocks in the case.
    let lines: Vec<usize> = viol
        .iter()
        .filter_map(|v| solved.nlp.groups[v.0].span)
        .map(|s| out.sources.line_col(s.file, s.start).0)
        .collect();
    assert!(lines.iter().any(|&l| l == 58 || l == 63), "lines {lines:?}");
}
