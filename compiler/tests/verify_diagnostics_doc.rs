//! The diagnostic codes are the `Code` enum and nothing else: no code is a
//! string literal elsewhere, `docs/diagnostics.md` has exactly the enum's
//! codes with their meanings and help, and its case examples are the case
//! snapshots.

use humanoidc::diagnostic::Code;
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

/// The codes are the `Code` enum: no source or test file of the compiler
/// writes one as a string literal (only `diagnostic/code.rs`, which
/// defines them, and this file's scanner test).
#[test]
fn no_code_is_a_string_literal_outside_the_enum() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    rust_files(&root.join("tests"), &mut files);
    let mut found = Vec::new();
    for f in &files {
        if f.ends_with("diagnostic/code.rs") || f.ends_with("verify_diagnostics_doc.rs") {
            continue;
        }
        let codes = codes_in(&std::fs::read_to_string(f).expect("readable"));
        if !codes.is_empty() {
            found.push(format!("{}: {codes:?}", f.display()));
        }
    }
    assert!(
        found.is_empty(),
        "code literals outside the enum: {found:#?}"
    );
    // The enum defines the codes as literals, so the scanner sees them.
    let defined =
        codes_in(&std::fs::read_to_string(root.join("src/diagnostic/code.rs")).expect("readable"));
    assert_eq!(defined.len(), Code::ALL.len());
}

/// docs/diagnostics.md has one section per code of the enum, in the
/// enum's order, each opening with the code's meaning; it lists no other
/// code.
#[test]
fn the_doc_is_the_enum() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("../docs/diagnostics.md")).expect("doc readable");
    let sections: Vec<&str> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .map(str::trim)
        .collect();
    let codes: Vec<&str> = Code::ALL.iter().map(|c| c.id()).collect();
    assert_eq!(
        sections, codes,
        "regenerate with tests/cases/tools/make_diagnostics_doc.py"
    );
    for c in Code::ALL {
        let heading = format!("## {}\n\n{}\n", c.id(), c.meaning());
        assert!(
            doc.contains(&heading),
            "{c}: the doc's meaning is not the enum's"
        );
        assert!(
            doc.contains(&format!("Help: {}", c.help())),
            "{c}: the doc's help is not the enum's"
        );
    }
    // The solve-time codes are among them.
    for c in [
        Code::Syntax,
        Code::ConflictGroup,
        Code::SolveStopped,
        Code::Infeasible,
    ] {
        assert!(codes.contains(&c.id()));
    }
}

#[test]
fn code_scanner_finds_literals_only() {
    let s = r#"Diagnostic::error("E0102", x) // E0999 in a comment; "E12" "W0003""#;
    let got: Vec<String> = codes_in(s).into_iter().collect();
    assert_eq!(got, ["E0102", "W0003"]);
}

#[test]
fn the_case_examples_are_the_case_snapshots() {
    // Each `Example (`tests/cases/{errors,warnings}/CASE`):` block is part of CASE's
    // rendered snapshot, so a changed message cannot leave the doc behind
    // (regenerate with `python3 tests/cases/tools/make_diagnostics_doc.py`).
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("../docs/diagnostics.md")).expect("doc readable");
    let mut checked = 0;
    let mut rest = doc.as_str();
    while let Some(i) = rest.find("Example (`tests/cases/") {
        rest = &rest[i + "Example (`tests/cases/".len()..];
        let (kind, case) = rest[..rest.find('`').expect("closing backtick")]
            .split_once('/')
            .expect("`KIND/CASE`");
        let kind = kind.strip_suffix('s').expect("errors or warnings");
        let open = rest.find("```text\n").expect("example block") + "```text\n".len();
        let close = open + rest[open..].find("```").expect("block end");
        let block = &rest[open..close];
        let snap = root.join(format!(
            "tests/snapshots/check_cases__{kind}_cases@{case}.snap"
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
