//! Properties: random and mutated specs never panic the parser or the
//! checker, and the checker's verdict never depends on anything but the
//! text (checking twice gives the same diagnostics).

use humanoidc::check::check_source;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn spec_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/tud17_half_stride.gait")
}

fn spec() -> String {
    std::fs::read_to_string(spec_path()).expect("spec")
}

/// Applies byte-level edits at char boundaries.
fn mutate(base: &str, edits: &[(usize, u8, String)]) -> String {
    let mut s = base.to_string();
    for (pos, kind, ins) in edits {
        if s.is_empty() {
            s.push_str(ins);
            continue;
        }
        let mut p = pos % s.len();
        while !s.is_char_boundary(p) {
            p -= 1;
        }
        let mut q = (p + 1 + (*pos % 7)).min(s.len());
        while !s.is_char_boundary(q) {
            q += 1;
        }
        match kind % 3 {
            0 => s.replace_range(p..q, ""),
            1 => s.insert_str(p, ins),
            _ => s.replace_range(p..q, ins),
        }
    }
    s
}

fn token() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "{",
        "}",
        "\n",
        ";",
        "..",
        "<->",
        "->",
        ">=",
        "=",
        "+=",
        "*",
        "/",
        "-",
        "+",
        "^",
        "(",
        ")",
        "[",
        "]",
        ",",
        "%",
        "\"",
        "#",
        "//",
        "1",
        "0.5",
        "1e9",
        "cm",
        "deg",
        "rad/s",
        "Nm/A",
        "l_*",
        "pi",
        "t",
        "T",
        "sin",
        "robot",
        "gait",
        "phase",
        "foot",
        "mirror",
        "joint",
        "hold",
        "nodes",
        "contact",
        "left",
        "right",
        "l_knee",
        "event",
        "touchdown",
        "liftoff",
        "duration",
        "of",
        "period",
        "x",
        "é",
    ])
    .prop_map(str::to_string)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn mutated_specs_never_panic(edits in prop::collection::vec((any::<usize>(), any::<u8>(), prop::collection::vec(token(), 1..3).prop_map(|v| v.join(" "))), 1..6)) {
        let text = mutate(&spec(), &edits);
        let a = check_source(&spec_path(), text.clone());
        let b = check_source(&spec_path(), text);
        prop_assert_eq!(&a.diagnostics, &b.diagnostics);
        prop_assert!(a.exit_code() <= 1);
    }

    #[test]
    fn token_soup_never_panics(tokens in prop::collection::vec(token(), 0..60)) {
        let text = tokens.join(" ");
        let out = check_source(&spec_path(), text);
        prop_assert!(out.exit_code() <= 1);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        let out = check_source(&spec_path(), text);
        prop_assert!(out.exit_code() <= 1);
    }
}
