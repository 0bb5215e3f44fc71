//! A compile stopped by `--time-limit` exits 3 and leaves solution.json
//! and report.md (saying what happened) and no program; a compile started
//! from that solution.json reaches the optimum of an uninterrupted one.

#![cfg(feature = "ipopt")]

use std::path::Path;
use std::process::Command;

mod common;

fn compile(out: &Path, args: &[&str]) -> (i32, String, String) {
    common::run(
        Command::new(env!("CARGO_BIN_EXE_humanoidc"))
            .args(["compile", "-q", "--backend", "ipopt", "-o"])
            .arg(out)
            .args(args)
            .arg(common::spec_path("five_link_walker.gait")),
    )
}

/// The cost on the `: optimal after …, cost C, …` line.
fn cost(stdout: &str) -> f64 {
    stdout
        .split(", cost ")
        .nth(1)
        .and_then(|s| s.split(',').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no cost in {stdout}"))
}

/// A stopped compile's partial result in `out`: `error` in its stderr,
/// `says` in report.md, a solution.json and no program.
fn assert_partial(out: &Path, stderr: &str, error: &str, says: &str) {
    assert!(stderr.contains(error), "{stderr}");
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    assert!(report.contains(says), "{report}");
    assert!(out.join("solution.json").exists());
    assert!(!out.join("program.json").exists());
}

#[test]
fn a_stopped_compile_leaves_a_solution_to_restart_from() {
    let full = common::fresh_dir("full");
    let (code, stdout, stderr) = compile(&full, &[]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let optimum = cost(&stdout);

    let stopped = common::fresh_dir("stopped");
    let (code, stdout, stderr) = compile(&stopped, &["--time-limit", "0.05"]);
    assert_eq!(code, 3, "{stdout}\n{stderr}");
    assert_partial(
        &stopped,
        &stderr,
        "error[E0905]: The time limit (0.05 s) stopped the compile",
        "**Partial result.** The time limit",
    );
    let guess = stopped.join("solution.json");

    let restarted = common::fresh_dir("restarted");
    let guess = guess.to_str().expect("utf-8 path");
    let (code, stdout, stderr) = compile(&restarted, &["--initial-guess", guess]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let again = cost(&stdout);
    assert!(
        (again - optimum).abs() <= 1e-6 * optimum,
        "restarted {again} against {optimum}"
    );
    for d in [full, stopped, restarted] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Ctrl-C (SIGINT) stops a compile at the solver's next iteration: exit
/// 130, E0906, solution.json and report.md saying so, no program.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_compile_and_leaves_its_iterate() {
    let out = common::fresh_dir("interrupted");
    let spec = common::spec_path("tud17_half_stride.gait");
    let child = Command::new(env!("CARGO_BIN_EXE_humanoidc"))
        .args(["compile", "-q", "-o"])
        .arg(&out)
        .arg(&spec)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("humanoidc runs");
    // Well inside the solve (the compile takes minutes), after the check.
    std::thread::sleep(std::time::Duration::from_secs(5));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let o = child.wait_with_output().expect("humanoidc ends");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{stderr}");
    assert_partial(
        &out,
        &stderr,
        "error[E0906]: Ctrl-C stopped the compile",
        "**Partial result.** Ctrl-C stopped the compile",
    );
    let _ = std::fs::remove_dir_all(out);
}
