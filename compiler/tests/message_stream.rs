//! `--message-format json` of `compile`, `nlp`, `run` and `check`: every
//! stdout line is one object that validates against the documented schema
//! (`docs/messages.schema.json`, read here by a small validator of the
//! JSON Schema keywords the file uses), and the objects' figures agree
//! with each other and with what the command wrote.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn schema() -> Value {
    let text = std::fs::read_to_string(root().join("docs/messages.schema.json"))
        .expect("docs/messages.schema.json");
    serde_json::from_str(&text).expect("the schema is JSON")
}

/// The JSON type names `v` has (an integer is also a number).
fn has_type(v: &Value, t: &str) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        "string" => v.is_string(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        "number" => v.is_number(),
        "integer" => v.is_i64() || v.is_u64(),
        other => panic!("the validator has no type `{other}`"),
    }
}

/// Validates `v` against `s` (within `root`, for `$ref`), returning what
/// fails. Supports `$ref` (`#/$defs/NAME`), `oneOf`, `type`, `const`,
/// `enum`, `required`, `properties`, `items`, `minimum` and `pattern` (of
/// the one form the schema uses, `^[EW][0-9]{4}$`); any other keyword is
/// an error, so that the schema cannot say more than this checks.
fn validate(root: &Value, s: &Value, v: &Value, at: &str) -> Vec<String> {
    let mut errs = Vec::new();
    let Some(obj) = s.as_object() else {
        return vec![format!("{at}: schema is not an object")];
    };
    for (k, want) in obj {
        match k.as_str() {
            "$schema" | "$id" | "title" | "description" | "$defs" => {}
            "$ref" => {
                let name = want
                    .as_str()
                    .and_then(|r| r.strip_prefix("#/$defs/"))
                    .unwrap_or_else(|| panic!("unsupported $ref {want}"));
                let def = &root["$defs"][name];
                assert!(!def.is_null(), "no $defs/{name}");
                errs.extend(validate(root, def, v, at));
            }
            "oneOf" => {
                let ok = want
                    .as_array()
                    .expect("oneOf is an array")
                    .iter()
                    .filter(|alt| validate(root, alt, v, at).is_empty())
                    .count();
                if ok != 1 {
                    errs.push(format!("{at}: {ok} of oneOf match {v}"));
                }
            }
            "type" => {
                let types: Vec<&str> = match want {
                    Value::String(t) => vec![t.as_str()],
                    Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
                    _ => panic!("bad type {want}"),
                };
                if !types.iter().any(|t| has_type(v, t)) {
                    errs.push(format!("{at}: {v} is not {types:?}"));
                }
            }
            "const" => {
                if v != want {
                    errs.push(format!("{at}: {v} is not {want}"));
                }
            }
            "enum" => {
                if !want.as_array().expect("enum array").contains(v) {
                    errs.push(format!("{at}: {v} is not one of {want}"));
                }
            }
            "required" => {
                for f in want.as_array().expect("required array") {
                    let f = f.as_str().expect("field name");
                    if v.get(f).is_none() {
                        errs.push(format!("{at}: no field `{f}`"));
                    }
                }
            }
            "properties" => {
                if let Some(o) = v.as_object() {
                    for (f, fs) in want.as_object().expect("properties object") {
                        if let Some(fv) = o.get(f) {
                            errs.extend(validate(root, fs, fv, &format!("{at}.{f}")));
                        }
                    }
                }
            }
            "items" => {
                if let Some(a) = v.as_array() {
                    for (i, item) in a.iter().enumerate() {
                        errs.extend(validate(root, want, item, &format!("{at}[{i}]")));
                    }
                }
            }
            "minimum" => {
                if let (Some(x), Some(m)) = (v.as_f64(), want.as_f64())
                    && x < m
                {
                    errs.push(format!("{at}: {x} < {m}"));
                }
            }
            "pattern" => {
                assert_eq!(want, "^[EW][0-9]{4}$", "unsupported pattern");
                if let Some(t) = v.as_str() {
                    let b = t.as_bytes();
                    let ok = b.len() == 5
                        && (b[0] == b'E' || b[0] == b'W')
                        && b[1..].iter().all(u8::is_ascii_digit);
                    if !ok {
                        errs.push(format!("{at}: `{t}` is not a code"));
                    }
                }
            }
            other => panic!("the validator has no keyword `{other}`"),
        }
    }
    errs
}

/// Parses every stdout line and validates it; the objects in order.
fn stream(stdout: &str) -> Vec<Value> {
    let s = schema();
    assert!(!stdout.trim().is_empty(), "no output");
    stdout
        .lines()
        .enumerate()
        .map(|(i, line)| {
            let v: Value = serde_json::from_str(line)
                .unwrap_or_else(|e| panic!("line {} is not JSON ({e}): {line}", i + 1));
            let errs = validate(&s, &s, &v, "$");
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

/// The validator rejects what the schema excludes: a missing field, a
/// wrong type, another schema version, an unknown reason.
#[test]
fn the_validator_rejects_objects_off_the_schema() {
    let s = schema();
    let good: Value = serde_json::json!({
        "reason": "iteration", "schema_version": 1, "solve": 0, "backend": "ipopt",
        "iteration": 3, "objective": 1.5, "primal": 1e-3, "dual": null, "time": 0.25,
    });
    assert!(validate(&s, &s, &good, "$").is_empty());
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
    for bad in [missing, typed, version, unknown, negative] {
        assert!(!validate(&s, &s, &bad, "$").is_empty(), "accepted {bad}");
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

/// A five-link compile with IPOPT: iteration objects numbered 0, 1, … in
/// each solve, one mesh-round object per round, and `compile-finished`
/// whose objective is the weighted sum of its cost terms and the last
/// logged objective, whose iterations are the last solve's, and whose
/// files exist.
#[cfg(feature = "ipopt")]
#[test]
fn a_compile_streams_iterations_mesh_rounds_and_the_final_status() {
    let out = tmp("compile");
    let (code, stdout, stderr) = humanoidc(&[
        "compile",
        "--backend",
        "ipopt",
        "--message-format",
        "json",
        "-o",
        out.to_str().unwrap(),
        "specs/five_link_walker.gait",
    ]);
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
    // One mesh round per solve on the spec's grid and each refined one.
    assert_eq!(rounds.len() as u64, solves);
    assert_eq!(rounds.len() as u64, res["mesh_rounds"].as_u64().unwrap());
    for (i, r) in rounds.iter().enumerate() {
        assert_eq!(r["round"], i);
    }
    let final_round = rounds.last().unwrap();
    assert_eq!(final_round["above"], 0);
    assert!(final_round["worst"].as_f64().unwrap() <= final_round["tolerance"].as_f64().unwrap());
    assert_eq!(
        final_round["total_nodes"], res["phases"][0]["nodes"],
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
    for name in ["solution.json", "report.md", "program.bin"] {
        assert!(
            files.iter().any(|f| f.ends_with(name)),
            "{name} in {files:?}"
        );
    }
    for f in &files {
        assert!(Path::new(f).is_file(), "{f}");
    }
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
