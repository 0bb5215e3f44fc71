//! Every diagnostic code the compiler can emit (a string literal `"E0123"` or
//! `"W0123"` anywhere in `compiler/src`) has its section in
//! `docs/diagnostics.md`, and the doc lists no code the source does not
//! know.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("source dir readable")
        .map(|e| e.expect("dir entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// Codes written as string literals: `"` + `E`/`W` + four digits + `"`.
fn codes_in(text: &str) -> BTreeSet<String> {
    let b = text.as_bytes();
    let mut out = BTreeSet::new();
    for i in 0..b.len().saturating_sub(6) {
        if b[i] == b'"'
            && (b[i + 1] == b'E' || b[i + 1] == b'W')
            && b[i + 2..i + 6].iter().all(u8::is_ascii_digit)
            && b[i + 6] == b'"'
        {
            out.insert(text[i + 1..i + 6].to_string());
        }
    }
    out
}

#[test]
fn every_emitted_code_is_documented() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    let mut emitted = BTreeSet::new();
    for f in &files {
        emitted.extend(codes_in(&std::fs::read_to_string(f).expect("readable")));
    }
    let doc = std::fs::read_to_string(root.join("../docs/diagnostics.md")).expect("doc readable");
    let documented: BTreeSet<String> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .map(|c| c.trim().to_string())
        .collect();
    // The solve-time codes this check was written for are among them.
    for c in ["E0001", "E0901", "E0902", "E0903", "W0901"] {
        assert!(emitted.contains(c), "{c} not found in the source");
    }
    let missing: Vec<&String> = emitted.difference(&documented).collect();
    assert!(
        missing.is_empty(),
        "codes without a section in docs/diagnostics.md: {missing:?}"
    );
    let stale: Vec<&String> = documented.difference(&emitted).collect();
    assert!(
        stale.is_empty(),
        "documented codes the source never emits: {stale:?}"
    );
}

#[test]
fn code_scanner_finds_literals_only() {
    let s = r#"Diagnostic::error("E0102", x) // E0999 in a comment; "E12" "W0003""#;
    let got: Vec<String> = codes_in(s).into_iter().collect();
    assert_eq!(got, ["E0102", "W0003"]);
}

#[test]
fn the_case_examples_are_the_case_snapshots() {
    // Each `Example (`tests/cases/errors/CASE`):` block is part of CASE's
    // rendered snapshot, so a changed message cannot leave the doc behind
    // (regenerate with `python3 tests/cases/tools/make_diagnostics_doc.py`).
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("../docs/diagnostics.md")).expect("doc readable");
    let mut checked = 0;
    let mut rest = doc.as_str();
    while let Some(i) = rest.find("Example (`tests/cases/errors/") {
        rest = &rest[i + "Example (`tests/cases/errors/".len()..];
        let case = &rest[..rest.find('`').expect("closing backtick")];
        let open = rest.find("```text\n").expect("example block") + "```text\n".len();
        let close = open + rest[open..].find("```").expect("block end");
        let block = &rest[open..close];
        let snap = root.join(format!(
            "tests/snapshots/check_cases__error_cases@{case}.snap"
        ));
        let snap =
            std::fs::read_to_string(&snap).unwrap_or_else(|e| panic!("{}: {e}", snap.display()));
        assert!(
            snap.contains(block),
            "docs/diagnostics.md's example of {case} is not in its snapshot:\n{block}"
        );
        checked += 1;
        rest = &rest[close..];
    }
    assert!(checked >= 50, "only {checked} case examples found");
}
