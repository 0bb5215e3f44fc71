//! The default backend: IPOPT in a build that has it; a compile through
//! the SQP says before it solves that the SQP is experimental.

use std::path::Path;
use std::process::Command;

use humanoidc::ir::Backend;

#[test]
fn a_spec_without_backend_gets_ipopt_when_the_build_has_it() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_link_walker.gait");
    let p = humanoidc::check::check_file(&path).ir.expect("checks");
    let expected = if cfg!(feature = "ipopt") {
        Backend::Ipopt
    } else {
        Backend::Sqp
    };
    assert_eq!(p.solver.backend, expected);
}

#[test]
fn a_compile_through_the_sqp_says_it_is_experimental() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_link_walker.gait");
    let out = Command::new(env!("CARGO_BIN_EXE_humanoidc"))
        .args(["compile", "-q", "--backend", "sqp", "--max-iterations", "1"])
        .arg(&spec)
        .output()
        .expect("humanoidc runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let first = stderr.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("note:") && first.contains("SQP backend is experimental")
            || first.contains("which is experimental"),
        "{stderr}"
    );
}
