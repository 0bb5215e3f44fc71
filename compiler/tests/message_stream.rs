//! `--message-format json` of `compile`, `nlp`, `run` and `check`: every
//! stdout line is one object that validates against the documented schema
//! (`docs/messages.schema.json`, by the `jsonschema` crate), and the
//! objects' figures agree with each other and with what the command
//! wrote.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The schema's validator (draft 2020-12; its `$ref`s are all inside the
/// file, so nothing is fetched).
fn validator() -> &'static jsonschema::Validator {
    static V: OnceLock<jsonschema::Validator> = OnceLock::new();
    V.get_or_init(|| {
        let text = std::fs::read_to_string(root().join("docs/messages.schema.json"))
            .expect("docs/messages.schema.json");
        let schema: Value = serde_json::from_str(&text).expect("the schema is JSON");
        jsonschema::draft202012::new(&schema).expect("the schema is a valid draft 2020-12 schema")
    })
}

/// What `v` breaks of the schema (empty: it validates).
fn violations(v: &Value) -> Vec<String> {
    validator()
        .iter_errors(v)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect()
}

/// Parses every stdout line and validates it; the objects in order.
fn stream(stdout: &str) -> Vec<Value> {
    assert!(!stdout.trim().is_empty(), "no output");
    stdout
        .lines()
        .enumerate()
        .map(|(i, line)| {
            let v: Value = serde_json::from_str(line)
                .unwrap_or_else(|e| panic!("line {} is not JSON ({e}): {line}", i + 1));
            let errs = violations(&v);
            assert!(errs.is_empty(), "line {}: {errs:?}\n{line}", i + 1);
            v
        })
        .collect()
}

fn humanoidc(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_humanoidc"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("humanoidc runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("humanoidc-msg-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn reason(v: &Value) -> &str {
    v["reason"].as_str().unwrap_or("")
}

/// The schema rejects what it excludes: a missing field, a wrong type,
/// another schema version, an unknown reason, a negative count, a
/// diagnostic code of another form.
#[test]
fn the_schema_rejects_objects_off_it() {
    let good: Value = serde_json::json!({
        "reason": "iteration", "schema_version": 1, "solve": 0, "backend": "ipopt",
        "iteration": 3, "objective": 1.5, "primal": 1e-3, "dual": null, "time": 0.25,
    });
    assert_eq!(violations(&good), Vec::<String>::new());
    let mut missing = good.clone();
    missing.as_object_mut().unwrap().remove("primal");
    let mut typed = good.clone();
    typed["objective"] = "1.5".into();
    let mut version = good.clone();
    version["schema_version"] = 2.into();
    let mut unknown = good.clone();
    unknown["reason"] = "progress".into();
    let mut negative = good.clone();
    negative["iteration"] = (-1).into();
    let id = humanoidc::diagnostic::Code::UnknownJoint.id();
    let code: Value = serde_json::json!({
        "reason": "diagnostic", "schema_version": 1, "severity": "error",
        "code": id, "message": "m", "primary": null, "secondary": [],
        "hint": null, "suggestions": [],
    });
    assert_eq!(violations(&code), Vec::<String>::new());
    let mut lower = code.clone();
    lower["code"] = id.to_lowercase().into();
    let mut long = code.clone();
    long["code"] = format!("{id}3").into();
    for bad in [missing, typed, version, unknown, negative, lower, long] {
        assert!(!violations(&bad).is_empty(), "accepted {bad}");
    }
}

/// A spec with a syntax error: its diagnostic is the object `check
/// --message-format json` prints, then `compile-finished` with exit code
/// 1 and no result.
#[test]
fn a_failed_check_streams_its_diagnostic_and_the_final_status() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("bad.gait");
    std::fs::write(&spec, "robot \"x\"\n").unwrap();
    let spec = spec.to_str().unwrap();
    let (code, stdout, stderr) = humanoidc(&["compile", "--message-format", "json", spec]);
    assert_eq!(code, 1, "{stderr}");
    let objs = stream(&stdout);
    assert_eq!(objs.len(), 2, "{stdout}");
    assert_eq!(reason(&objs[0]), "diagnostic");
    assert_eq!(objs[0]["code"], humanoidc::diagnostic::Code::Syntax.id());
    assert_eq!(objs[0]["primary"]["line"], 1);
    let last = &objs[1];
    assert_eq!(reason(last), "compile-finished");
    assert_eq!(last["exit_code"], 1);
    assert_eq!(last["success"], false);
    assert!(last["result"].is_null());

    let (code, check_out, _) = humanoidc(&["check", "--message-format", "json", spec]);
    assert_eq!(code, 1);
    assert_eq!(check_out.lines().next(), stdout.lines().next());
    stream(&check_out);
    let (code, nlp_out, _) = humanoidc(&["nlp", "--message-format", "json", spec]);
    assert_eq!(code, 1);
    let objs = stream(&nlp_out);
    assert_eq!(nlp_out.lines().next(), stdout.lines().next());
    assert_eq!(reason(objs.last().unwrap()), "nlp-finished");
    assert!(objs.last().unwrap()["nlp"].is_null());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `nlp --message-format json` of the five-link walker: one object whose
/// variable blocks add up to the variables and whose groups' rows add up
/// to the equality, inequality and cone rows.
#[test]
fn the_nlp_structure_streams_as_one_object() {
    let (code, stdout, stderr) = humanoidc(&[
        "nlp",
        "--message-format",
        "json",
        "specs/five_link_walker.gait",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let objs = stream(&stdout);
    assert_eq!(objs.len(), 1, "{stdout}");
    let n = &objs[0]["nlp"];
    let d = &n["dims"];
    let sum = |a: &Value, f: &str| -> u64 {
        a.as_array()
            .unwrap()
            .iter()
            .map(|x| x[f].as_u64().unwrap())
            .sum()
    };
    assert_eq!(
        sum(&n["variable_blocks"], "len"),
        d["variables"].as_u64().unwrap()
    );
    let rows = ["equalities", "inequalities", "cone_rows"]
        .iter()
        .map(|f| d[f].as_u64().unwrap())
        .sum::<u64>();
    assert_eq!(sum(&n["groups"], "rows"), rows);
    assert_eq!(n["phases"][0]["name"], "single_support");
}

/// `run --message-format json` of the committed tud17 program for two
/// half strides: one `run-finished` with both strides walked, no fall,
/// the files it lists on disk, and the text on stderr.
#[test]
fn a_run_streams_its_final_status() {
    let out = tmp("run");
    let (code, stdout, stderr) = humanoidc(&[
        "run",
        "runtime/tests/data/tud17_compiled.program.bin",
        "--sim",
        "--steps",
        "2",
        "--message-format",
        "json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("steps completed: 2 of 2"), "{stderr}");
    let objs = stream(&stdout);
    assert_eq!(objs.len(), 1, "{stdout}");
    let f = &objs[0];
    assert_eq!(reason(f), "run-finished");
    assert_eq!(f["success"], true);
    let r = &f["run"];
    assert_eq!(r["steps_requested"], 2);
    assert_eq!(r["steps_completed"], 2);
    assert!(r["fall"].is_null());
    assert!(r["distance"].as_f64().unwrap() > 0.0, "{r}");
    assert!(!r["joints"].as_array().unwrap().is_empty());
    let files = f["files"].as_array().unwrap();
    assert!(
        files
            .iter()
            .any(|p| p.as_str().unwrap().ends_with("run.json"))
    );
    for p in files {
        assert!(Path::new(p.as_str().unwrap()).is_file(), "{p}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Compiles `spec` with `args` as a message stream into a fresh
/// directory, and checks what the stream of an optimal compile has: every
/// line valid; IPOPT iteration objects numbered 0, 1, … in each solve,
/// `coarse` solves of `refine` passes before one per mesh round; the
/// rounds numbered 0, 1, …, the last within the tolerance and on the
/// result's grid; one `compile-finished`, last, optimal, whose objective
/// is the weighted sum of its cost terms and the last logged objective,
/// whose iterations are the last solve's, and whose files (the program
/// among them) exist. Gives the directory, the objects and stderr.
#[cfg(feature = "ipopt")]
fn optimal_compile(
    name: &str,
    spec: &str,
    args: &[&str],
    coarse: u64,
) -> (PathBuf, Vec<Value>, String) {
    let out = tmp(name);
    let mut all = vec!["compile", spec, "--message-format", "json", "-o"];
    all.push(out.to_str().unwrap());
    all.extend(args);
    let (code, stdout, stderr) = humanoidc(&all);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("  wrote "),
        "human text on stderr: {stderr}"
    );
    let objs = stream(&stdout);
    let last = objs.last().unwrap();
    assert_eq!(reason(last), "compile-finished");
    assert_eq!(
        objs.iter()
            .filter(|o| reason(o) == "compile-finished")
            .count(),
        1
    );
    let res = &last["result"];
    assert_eq!(res["status"], "optimal");
    assert_eq!(res["optimal"], true);
    assert_eq!(res["stopped"], false);
    assert_eq!(last["exit_code"], 0);

    let iterations: Vec<&Value> = objs.iter().filter(|o| reason(o) == "iteration").collect();
    let rounds: Vec<&Value> = objs.iter().filter(|o| reason(o) == "mesh-round").collect();
    let solves = iterations.last().unwrap()["solve"].as_u64().unwrap() + 1;
    for s in 0..solves {
        let its: Vec<u64> = iterations
            .iter()
            .filter(|o| o["solve"] == s)
            .map(|o| o["iteration"].as_u64().unwrap())
            .collect();
        assert_eq!(its, (0..its.len() as u64).collect::<Vec<_>>(), "solve {s}");
    }
    assert!(iterations.iter().all(|o| o["backend"] == "ipopt"));
    // The coarse passes, then one solve per mesh round: the spec's grid
    // and each refined one.
    assert!(!rounds.is_empty());
    assert_eq!(rounds.len() as u64 + coarse, solves);
    assert_eq!(rounds.len() as u64, res["mesh_rounds"].as_u64().unwrap());
    for (i, r) in rounds.iter().enumerate() {
        assert_eq!(r["round"], i);
    }
    let final_round = rounds.last().unwrap();
    assert_eq!(final_round["above"], 0);
    assert!(final_round["failed"].is_null());
    assert!(final_round["worst"].as_f64().unwrap() <= final_round["tolerance"].as_f64().unwrap());
    let nodes: u64 = res["phases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["nodes"].as_u64().unwrap())
        .sum();
    assert_eq!(
        final_round["total_nodes"], nodes,
        "the result is on the last round's grid"
    );
    let last_it = iterations.last().unwrap();
    assert_eq!(last_it["iteration"], res["iterations"]);
    assert_eq!(res["iterations"], final_round["iterations"]);

    let objective = res["objective"].as_f64().unwrap();
    let weighted: f64 = res["cost_terms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["weight"].as_f64().unwrap() * c["value"].as_f64().unwrap())
        .sum();
    assert!(
        (weighted - objective).abs() <= 1e-9 * objective.abs(),
        "{weighted} vs {objective}"
    );
    let logged = last_it["objective"].as_f64().unwrap();
    assert!(
        (logged - objective).abs() <= 1e-7 * objective.abs(),
        "{logged} vs {objective}"
    );
    let files: Vec<&str> = last["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    for name in [
        "solution.json",
        "report.md",
        "contact.svg",
        "report.html",
        "program.bin",
    ] {
        assert!(
            files.iter().any(|f| f.ends_with(name)),
            "{name} in {files:?}"
        );
    }
    for f in &files {
        assert!(Path::new(f).is_file(), "{f}");
    }
    // Under json no progress lines (and no bar: stderr is a pipe).
    assert!(
        !stderr.lines().any(|l| l.starts_with("progress: ")),
        "{stderr}"
    );
    plotted_integrands_integrate_to_the_cost_terms(&out, spec);
    (out, objs, stderr)
}

/// The cost panels of `contact.svg` for the compile into `out` of `spec`:
/// each term's plotted integrand ([`plot::cost_integrand`] at the frames
/// the plot samples, the control rate) integrated by the trapezoidal rule
/// over the first half stride is the term's value in `solution.json`.
///
/// Within 1e-3 relative. The value is the kernels' quadrature on the
/// grid: Simpson on the linear torques for `torque_squared` and
/// `joule_loss`, exact for them. The plot samples the same
/// piecewise-linear torques at the control rate (1 kHz), so the only
/// differences are the trapezoid's: `Δt²/12` times the integrand's
/// curvature inside the intervals, and where two samples straddle a phase
/// boundary, at which the torques jump (tud17's touchdown), at most half
/// the jump times `Δt`. Measured: 1.1e-4 for the five-link walker (one
/// phase) and 5.4e-4 for tud17 (two).
///
/// [`plot::cost_integrand`]: humanoidc::emit::plot::cost_integrand
#[cfg(feature = "ipopt")]
fn plotted_integrands_integrate_to_the_cost_terms(out: &Path, spec: &str) {
    use humanoidc::emit::{plot, program::control_rate, unroll};
    let text = std::fs::read_to_string(out.join("solution.json")).expect("solution.json");
    let g: humanoidc::solve::SolvedGait = serde_json::from_str(&text).expect("a solved gait");
    let ir = humanoidc::check::check_file(&root().join(spec))
        .ir
        .expect("the spec checks");
    let mirror = unroll::Mirror::of(&g, &ir);
    let frames = unroll::frames(&g, &mirror, control_rate(&ir), plot::HALVES);
    assert_eq!(ir.costs.len(), g.cost_terms.len());
    for (term, c) in ir.costs.iter().zip(&g.cost_terms) {
        assert_eq!(term.kind.name(), c.name);
        let (_, integrand) = plot::cost_integrand(term, &g, &ir);
        let pts: Vec<(f64, f64)> = frames
            .iter()
            .filter(|f| f.half == 0)
            .map(|f| (f.t, integrand(f)))
            .collect();
        assert!(pts.len() > 100, "{} samples", pts.len());
        let integral: f64 = pts
            .windows(2)
            .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
            .sum();
        eprintln!(
            "{spec} {}: plotted {integral:e}, solution {:e}, relative {:.1e}",
            c.name,
            c.value,
            (integral - c.value).abs() / c.value.abs()
        );
        assert!(
            (integral - c.value).abs() <= 1e-3 * c.value.abs(),
            "{spec} {}: plotted {integral:e}, solution {:e}",
            c.name,
            c.value
        );
    }
}

/// A five-link compile with IPOPT (see [`optimal_compile`]): one phase,
/// no coarse pass, `torque_squared`.
#[cfg(feature = "ipopt")]
#[test]
fn a_compile_streams_iterations_mesh_rounds_and_the_final_status() {
    let (out, objs, _) = optimal_compile(
        "compile",
        "specs/five_link_walker.gait",
        &["--backend", "ipopt"],
        0,
    );
    let res = &objs.last().unwrap()["result"];
    assert_eq!(res["cost_terms"][0]["name"], "torque_squared");
    let _ = std::fs::remove_dir_all(&out);
}

/// The whole `humanoidc compile specs/tud17_half_stride.gait` as a message
/// stream (see [`optimal_compile`]): its `refine 2` coarse passes before
/// the mesh rounds, no diagnostic, two phases, the `joule_loss per step`
/// that is the objective, and the tolerance of 1e-4 met. The one tud17
/// compile of the suite (a minute or two).
#[cfg(feature = "ipopt")]
#[test]
fn a_tud17_compile_streams_a_valid_and_complete_message_stream() {
    let (out, objs, _) = optimal_compile("tud17", "specs/tud17_half_stride.gait", &[], 2);
    assert!(!objs.iter().any(|o| reason(o) == "diagnostic"));
    let last = objs.last().unwrap();
    let res = &last["result"];
    assert_eq!(res["phases"].as_array().unwrap().len(), 2);
    let terms = res["cost_terms"].as_array().unwrap();
    assert_eq!(terms.len(), 1, "{terms:?}");
    assert_eq!(terms[0]["name"], "joule_loss");
    assert_eq!(terms[0]["weight"], 1.0);
    assert!(terms[0]["value"].as_f64().unwrap() > 0.0);
    let rounds: Vec<&Value> = objs.iter().filter(|o| reason(o) == "mesh-round").collect();
    assert!(rounds.iter().all(|r| r["tolerance"] == 1e-4));
    assert!(
        last["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f.as_str().unwrap().ends_with("animation.html"))
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// A five-link SQP solve stopped after 3 iterations: the SQP's iteration
/// objects 0..=3, the failure's diagnostics (E0902 first, the diagnosis
/// having no time), then `compile-finished` with exit code 1, the status
/// and the final iterate's objective as the last iteration logged it.
#[test]
fn a_failed_sqp_compile_streams_its_iterations_and_diagnostics() {
    let (code, stdout, stderr) = humanoidc(&[
        "compile",
        "--backend",
        "sqp",
        "--max-iterations",
        "3",
        "--diagnosis-seconds",
        "0",
        "--message-format",
        "json",
        "specs/five_link_walker.gait",
    ]);
    assert_eq!(code, 1, "{stderr}");
    let objs = stream(&stdout);
    let its: Vec<&Value> = objs.iter().filter(|o| reason(o) == "iteration").collect();
    let numbers: Vec<u64> = its
        .iter()
        .map(|o| o["iteration"].as_u64().unwrap())
        .collect();
    assert_eq!(numbers, [0, 1, 2, 3]);
    assert!(its.iter().all(|o| o["backend"] == "sqp" && o["solve"] == 0));
    let diags: Vec<&Value> = objs.iter().filter(|o| reason(o) == "diagnostic").collect();
    assert_eq!(
        diags[0]["code"],
        humanoidc::diagnostic::Code::SolveStopped.id()
    );
    let last = objs.last().unwrap();
    assert_eq!(reason(last), "compile-finished");
    assert_eq!(last["exit_code"], 1);
    let res = &last["result"];
    assert_eq!(res["status"], "maximum iterations");
    assert_eq!(res["optimal"], false);
    assert_eq!(res["iterations"], 3);
    let objective = res["objective"].as_f64().unwrap();
    let logged = its[3]["objective"].as_f64().unwrap();
    assert!(
        (logged - objective).abs() <= 1e-7 * objective.abs(),
        "{logged} vs {objective}"
    );
}
