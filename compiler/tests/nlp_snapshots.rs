//! `humanoidc nlp` structure reports for every shipped spec and every
//! ok-case, as insta snapshots. The report prints integers only and iterates
//! in lowering order, so it is byte-identical across runs; the test also
//! lowers each spec twice and compares the two reports.

use std::path::{Path, PathBuf};

fn specs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    for dir in ["specs", "tests/cases/ok"] {
        let Ok(rd) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        let mut files: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "gait"))
            .collect();
        files.sort();
        out.extend(files);
    }
    out
}

fn report(spec: &Path) -> Option<String> {
    let out = humanoidc::check::check_file(spec);
    let p = out.ir.as_ref()?;
    let nlp = humanoidc::solve::run::lower_with_guess(p, None).ok()?;
    Some(humanoidc::nlp_report::report(&nlp, &out.sources))
}

#[test]
fn nlp_reports_are_stable_snapshots() {
    let all = specs();
    assert!(all.iter().any(|p| p.ends_with("five_link_walker.gait")));
    let mut lowered = 0;
    for spec in &all {
        let Some(a) = report(spec) else { continue };
        let b = report(spec).expect("second lowering");
        assert_eq!(a, b, "report of {} differs between runs", spec.display());
        let name = spec
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("spec")
            .to_string();
        insta::assert_snapshot!(format!("nlp_{name}"), a);
        lowered += 1;
    }
    assert!(lowered >= 2, "only {lowered} specs lowered");
}

#[test]
fn five_link_walker_dimensions() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_link_walker.gait");
    let out = humanoidc::check::check_file(&root);
    let p = out.ir.expect("five-link walker checks");
    let nlp = humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers");
    // 25 nodes x (nq 7 + nv 7 + nu 4); 24 intervals x 14 defect rows.
    assert_eq!(humanoid_nlp::Nlp::num_variables(&nlp), 25 * 18);
    let dims = humanoidc::solve::run::dims_of(&nlp);
    assert_eq!(dims.equalities, 24 * 14 + 2 + 2 + 12);
    // A planar friction cone per node.
    assert_eq!(dims.cone_rows, 25 * 2);
    // Normal force at the nodes, swing height inside the phase, the
    // landing foot's two impulse rows at the touchdown (the default
    // `impact_impulse`) and the swing foot's point above the ground at
    // the interior nodes (the default `ground_clearance`).
    assert_eq!(dims.inequalities, 25 + 23 + 2 + 23);
}
