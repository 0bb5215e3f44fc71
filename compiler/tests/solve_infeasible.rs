//! An unreachable step (1.5 m, hips at most 0.65 m from the foot in
//! contact) is reported infeasible: `humanoidc compile` exits 1, says that
//! the kinematic relaxation has no feasible point, and names as the
//! conflict exactly the leg reach (line 63), the foot placement that puts
//! the step down (line 68, with the `step` entry labelled) and the stance
//! foot staying put (the phase, line 49), each at its span (see
//! `humanoidc::diagnose`).

use humanoidc::diagnostic::Code;
use std::path::Path;
use std::process::Command;

mod common;

/// Runs `humanoidc compile -q ARGS SPEC` (SPEC relative to the repository
/// root), checks that it exits 1, and gives its stdout and stderr.
fn compile_fails(spec: &str, args: &[&str]) -> (String, String) {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(spec);
    let (code, stdout, stderr) = common::run(
        Command::new(env!("CARGO_BIN_EXE_humanoidc"))
            .args(["compile", "-q"])
            .args(args)
            .arg(&spec),
    );
    assert_eq!(code, 1, "stdout:\n{stdout}\nstderr:\n{stderr}");
    (stdout, stderr)
}

#[test]
fn unreachable_step_is_infeasible_and_names_reach_and_step() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/cases/infeasible/unreachable_step.gait");
    let text = std::fs::read_to_string(&spec).expect("case readable");
    let line_of = |needle: &str| {
        text.lines()
            .position(|l| l.starts_with(needle))
            .map(|i| i + 1)
            .expect("line present")
    };
    let (reach, place) = (
        line_of("constraint reach {"),
        line_of("constraint placement {"),
    );
    let (stdout, stderr) = compile_fails("tests/cases/infeasible/unreachable_step.gait", &[]);
    assert!(!stdout.contains(": optimal after"), "{stdout}");
    assert!(
        stdout.contains("infeasible: the kinematic relaxation"),
        "{stdout}"
    );
    let e0903 = stderr
        .lines()
        .find(|l| l.starts_with("error[E0903]: the problem is infeasible"))
        .unwrap_or_else(|| panic!("no E0903:\n{stderr}"));
    // The conflict, in whatever order the diagnosis lists it.
    let mut names: Vec<&str> = e0903
        .split("the constraints ")
        .nth(1)
        .and_then(|s| s.strip_suffix(" cannot hold together; without any one of them they can"))
        .unwrap_or_else(|| panic!("{e0903}"))
        .split(", ")
        .collect();
    names.sort_unstable();
    assert_eq!(
        names,
        ["`contact`", "`foot_placement`", "`reach`"],
        "{e0903}"
    );
    assert!(
        stderr.contains("the step, 1.5 m, set here"),
        "step entry not labelled:\n{stderr}"
    );
    assert_eq!(stderr.matches("error[E0901]").count(), 3, "{stderr}");
    let phase = line_of("    phase single_support {");
    assert!(
        stderr.contains(&format!("unreachable_step.gait:{phase}:5")),
        "{stderr}"
    );
    for (name, line) in [("reach", reach), ("foot_placement", place)] {
        assert!(
            stderr.contains(&format!("constraint `{name}`")),
            "{name} not named:\n{stderr}"
        );
        assert!(
            stderr.contains(&format!("unreachable_step.gait:{line}:1")),
            "line {line} of `{name}` not shown:\n{stderr}"
        );
    }
    // The diagnosis's progress, as plain lines (stderr is a pipe): the
    // kinematic relaxation first, then the deletion filter's relaxed
    // solves 1 to n, each naming the group it leaves out, with the
    // iterations of the solver's log.
    let relaxed: Vec<&str> = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("progress: diagnosis: relaxed solve "))
        .collect();
    assert!(
        relaxed.first().is_some_and(|l| l.starts_with(
            "1 of 1, without the dynamics, forces and contact conditions (the kinematic relaxation), start 1 of 3"
        )),
        "{stderr}"
    );
    let filter: Vec<(usize, usize)> = relaxed
        .iter()
        .filter(|l| l.contains(", without `"))
        .filter_map(|l| {
            let (k, rest) = l.split_once(" of ")?;
            Some((k.parse().ok()?, rest.split(',').next()?.parse().ok()?))
        })
        .collect();
    let n = filter.first().map_or(0, |f| f.1);
    assert!(n >= 3, "{stderr}");
    let mut ks: Vec<usize> = filter.iter().map(|f| f.0).collect();
    ks.dedup();
    assert_eq!(ks, (1..=n).collect::<Vec<_>>(), "{stderr}");
    assert!(filter.iter().all(|f| f.1 == n));
    assert!(relaxed.iter().any(|l| l.contains(", without `reach` (")));
    assert!(
        relaxed.iter().any(|l| l.contains(": iteration ")),
        "{stderr}"
    );
}

/// A feasible spec whose solve is cut off by the iteration limit is not
/// called infeasible: the diagnosis finds a feasible point of the whole
/// problem (solved for feasibility alone) and reports E0902 with that
/// point's violation, blaming no constraint.
#[cfg(feature = "ipopt")]
#[test]
fn a_feasible_spec_cut_off_by_the_iteration_limit_is_not_called_infeasible() {
    let (stdout, stderr) = compile_fails(
        "specs/five_link_walker.gait",
        &["--backend", "ipopt", "--max-iterations", "3"],
    );
    assert!(
        stdout.contains("maximum iterations after 3 iterations"),
        "{stdout}"
    );
    assert!(
        stderr.contains(
            "error[E0902]: the solver stopped without an optimal point: maximum iterations; the problem is feasible"
        ),
        "{stderr}"
    );
    assert!(!stderr.contains(Code::Infeasible.id()), "{stderr}");
    assert!(!stderr.contains(Code::ConflictGroup.id()), "{stderr}");
}

/// With no time for the diagnosis (`--diagnosis-seconds 0`) nothing is
/// called infeasible: the unreachable step's failure is reported as the
/// solver's stop (E0902, saying the budget ran out), and its violated
/// groups as untested warnings, not as a conflict.
#[test]
fn a_diagnosis_out_of_time_blames_nothing() {
    let (stdout, stderr) = compile_fails(
        "tests/cases/infeasible/unreachable_step.gait",
        &["--diagnosis-seconds", "0"],
    );
    assert!(
        stdout.contains("the diagnosis stopped at its 0 s budget"),
        "{stdout}"
    );
    let first = stderr
        .lines()
        .find(|l| l.starts_with("error[") || l.starts_with("warning["))
        .unwrap_or_default();
    assert!(
        first.starts_with("error[E0902]: the solver stopped without an optimal point")
            && first.ends_with("before it could tell whether the problem is feasible"),
        "{stderr}"
    );
    assert!(
        !stderr.contains(Code::ConflictGroup.id()) && !stderr.contains(Code::Infeasible.id()),
        "{stderr}"
    );
    let untested = stderr
        .lines()
        .filter(|l| {
            l.starts_with("warning[W0901]")
                && l.ends_with("not tested: the diagnosis ran out of its 0 s budget first")
        })
        .count();
    assert!(untested >= 3, "{stderr}");
    assert!(stderr.contains("constraint `reach`"), "{stderr}");
}

/// A spec whose bounds suit another URDF (hips turned by pi, thighs up)
/// solves to an optimum with the robot hanging below the ground from its
/// feet: `compile` exits 1 with E0904, names the torso, and writes no
/// program.
#[cfg(feature = "ipopt")]
#[test]
fn a_motion_below_the_ground_is_an_error_and_writes_nothing() {
    let dir = common::fresh_dir("below");
    let out = dir.to_str().expect("utf-8 path");
    let (stdout, stderr) = compile_fails(
        "tests/cases/solve/below_ground.gait",
        &["--backend", "ipopt", "-o", out],
    );
    assert!(stdout.contains(": optimal after"), "{stdout}");
    let e = stderr
        .lines()
        .find(|l| l.starts_with("error[E0904]: the solved motion goes below the ground"))
        .unwrap_or_else(|| panic!("no E0904:\n{stderr}"));
    assert!(e.contains("link `torso`"), "{e}");
    // Hanging from its feet: the torso (hip height 0.8 m) far below.
    let depth: f64 = e
        .split(" is ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .expect("a depth");
    assert!(depth > 0.5, "{e}");
    assert!(!dir.join("program.json").exists() && !dir.join("program.bin").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
