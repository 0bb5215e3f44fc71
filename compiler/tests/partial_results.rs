//! A compile stopped by `--time-limit` exits 3 and leaves solution.json
//! and report.md (saying what happened) and no program; a compile started
//! from that solution.json reaches the optimum of an uninterrupted one.

#![cfg(feature = "ipopt")]

use std::path::{Path, PathBuf};
use std::process::Command;

fn compile(out: &Path, args: &[&str]) -> (i32, String, String) {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_link_walker.gait");
    let o = Command::new(env!("CARGO_BIN_EXE_humanoidc"))
        .args(["compile", "-q", "--backend", "ipopt", "-o"])
        .arg(out)
        .args(args)
        .arg(&spec)
        .output()
        .expect("humanoidc runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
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

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("humanoidc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn a_stopped_compile_leaves_a_solution_to_restart_from() {
    let full = dir("full");
    let (code, stdout, stderr) = compile(&full, &[]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let optimum = cost(&stdout);

    let stopped = dir("stopped");
    let (code, stdout, stderr) = compile(&stopped, &["--time-limit", "0.05"]);
    assert_eq!(code, 3, "{stdout}\n{stderr}");
    assert!(
        stderr.contains("error[E0905]: The time limit (0.05 s) stopped the compile"),
        "{stderr}"
    );
    let report = std::fs::read_to_string(stopped.join("report.md")).expect("report.md");
    assert!(
        report.contains("**Partial result.** The time limit"),
        "{report}"
    );
    assert!(!stopped.join("program.json").exists());
    let guess = stopped.join("solution.json");
    assert!(guess.exists());

    let restarted = dir("restarted");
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
    let out = dir("interrupted");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/tud17_half_stride.gait");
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
    assert!(
        stderr.contains("error[E0906]: Ctrl-C stopped the compile"),
        "{stderr}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    assert!(
        report.contains("**Partial result.** Ctrl-C stopped the compile"),
        "{report}"
    );
    assert!(out.join("solution.json").exists());
    assert!(!out.join("program.json").exists());
    let _ = std::fs::remove_dir_all(out);
}
