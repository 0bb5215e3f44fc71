//! The printer round-trips: parse(print(parse(x))) == parse(x) modulo
//! spans, on the shipped specs, on every case, on mutations of them and on
//! token soups; printing is idempotent; parsing never panics.

use humanoid_grammar::{File, format, parse, print};
use proptest::prelude::*;
use std::path::Path;

fn corpus() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    for dir in ["specs", "tests/cases/ok", "tests/cases/errors"] {
        let Ok(rd) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        let mut paths: Vec<_> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for p in paths {
            if p.extension().is_some_and(|x| x == "gait") {
                out.push(std::fs::read_to_string(&p).expect("read"));
            }
        }
    }
    out
}

fn stripped(mut f: File) -> File {
    f.clear_spans();
    f
}

/// `src`, which parses without errors and prints back as written.
fn canonical(src: &str) -> File {
    let p = parse(src);
    assert!(p.errors.is_empty(), "{:?}", p.errors);
    assert_eq!(print(&p.file), src);
    p.file
}

/// The first item of [`canonical`] `src`, a block.
fn canonical_block(src: &str) -> humanoid_grammar::Block {
    match canonical(src).items.into_iter().next() {
        Some(humanoid_grammar::Item::Block(b)) => b,
        other => panic!("a block, not {other:?}"),
    }
}

fn assert_roundtrip(src: &str) {
    let first = parse(src);
    if !first.errors.is_empty() {
        return;
    }
    let printed = print(&first.file);
    let second = parse(&printed);
    assert!(
        second.errors.is_empty(),
        "printed text does not parse:\n{printed}\n{:?}",
        second.errors
    );
    assert_eq!(
        stripped(first.file.clone()),
        stripped(second.file.clone()),
        "printed:\n{printed}"
    );
    assert_eq!(print(&second.file), printed, "printing is not idempotent");
    // The comment-keeping formatter gives the same tree and is idempotent.
    let formatted = format(&first.file, src);
    let third = parse(&formatted);
    assert!(
        third.errors.is_empty(),
        "formatted text does not parse:\n{formatted}"
    );
    assert_eq!(stripped(first.file.clone()), stripped(third.file.clone()));
    assert_eq!(
        format(&third.file, &formatted),
        formatted,
        "fmt is not idempotent"
    );
}

#[test]
fn corpus_roundtrips() {
    let c = corpus();
    assert!(c.len() >= 40);
    let mut clean = 0;
    for src in &c {
        if parse(src).errors.is_empty() {
            clean += 1;
        }
        assert_roundtrip(src);
    }
    assert!(clean >= 40, "only {clean} corpus files parse");
}

#[test]
fn printer_output_is_canonical() {
    let src = "gait {step 10 cm;period 0.5 s..1 s\n phase a { contact left right; duration 80%..85% of period }\n}\n";
    let p = parse(src);
    assert!(p.errors.is_empty(), "{:?}", p.errors);
    assert_eq!(
        print(&p.file),
        "gait {\n    step 10 cm\n    period 0.5 s .. 1 s\n    phase a {\n        contact left right\n        duration 80% .. 85% of period\n    }\n}\n"
    );
}

#[test]
fn precedence_and_negation_survive_printing() {
    let src = "c {\n    h x >= -2 cm * sin(pi * t / (T - 1 s)) ^ 2 - -1 cm\n    v [-1, 1, -1]\n    velocity -6 rad/s .. 6 rad/s\n}\n";
    canonical(src);
}

#[test]
fn several_syntax_errors_in_one_run() {
    let src = "robot r {\n    urdf \"a.urdf\" )\n}\n\ngait {\n    step @\n}\n\nfoot f { link x }\n";
    let p = parse(src);
    assert_eq!(p.errors.len(), 2, "{:?}", p.errors);
    assert_eq!(p.errors[0].span.start, src.find(')').expect("paren"));
    assert_eq!(p.errors[1].found, "`@`");
    assert!(p.errors[1].message().starts_with("expected "));
    // The good item is kept.
    assert_eq!(p.file.items.len(), 1);
}

fn token() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "a", "b1", "l_*", "*_x", "{", "}", "\n", ";", "1", "2.5", "3e-2", "cm", "deg", "rad/s",
        "Nm*s/rad", "%", "-", "+", "*", "/", "^", "(", ")", "[", "]", ",", "..", "<->", "->", ">=",
        "<=", "=", "+=", "<", ">", "\"p\"", "sin", "// c", "# c",
    ])
    .prop_map(str::to_string)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn token_soup_roundtrips(head in "[a-z]{1,4}", tokens in prop::collection::vec(token(), 0..40)) {
        // Wrap in a block so that many soups parse.
        let src = format!("{head} {{\n{}\n}}\n", tokens.join(" "));
        assert_roundtrip(&src);
    }

    #[test]
    fn mutated_corpus_never_panics_and_roundtrips(pick in any::<usize>(), pos in any::<usize>(), cut in 0usize..6, ins in prop::collection::vec(token(), 0..3)) {
        let c = corpus();
        let src = &c[pick % c.len()];
        let mut s = src.clone();
        let mut p = pos % s.len().max(1);
        while p > 0 && !s.is_char_boundary(p) { p -= 1; }
        let mut q = (p + cut).min(s.len());
        while q < s.len() && !s.is_char_boundary(q) { q += 1; }
        s.replace_range(p..q, &ins.join(" "));
        assert_roundtrip(&s);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        let p = parse(&text);
        for e in &p.errors {
            prop_assert!(e.span.end <= text.len());
        }
    }
}

/// A line's key followed by a pattern with a leading `*` is a key and a
/// pattern (`pair *_HAA <-> *_HAA`), while `x * y` and `x*2` stay products.
#[test]
fn leading_star_patterns_after_a_key() {
    use humanoid_grammar::{BinOp, Expr, Stmt, Term};
    let src = "mirror {\n    pair *_HAA <-> *_HAA\n    k x * y\n}\n";
    let b = canonical_block(src);
    let Stmt::Entry(pair) = &b.body[0] else {
        panic!("an entry")
    };
    assert_eq!(pair.key().map(|k| k.name.as_str()), Some("pair"));
    assert!(matches!(&pair.terms[1], Term::Expr(Expr::Pattern(i)) if i.name == "*_HAA"));
    assert!(matches!(&pair.terms[3], Term::Expr(Expr::Pattern(i)) if i.name == "*_HAA"));
    let Stmt::Entry(k) = &b.body[1] else {
        panic!("an entry")
    };
    assert_eq!(k.key().map(|k| k.name.as_str()), Some("k"));
    assert_eq!(k.terms.len(), 2, "{:?}", k.terms);
    assert!(
        matches!(&k.terms[1], Term::Expr(Expr::Binary { op: BinOp::Mul, .. })),
        "{:?}",
        k.terms
    );
}

/// A pattern may hold several `*` when it starts or ends with one
/// (`pd *_hip_* { … }`, `pair l_*_* <-> r_*_*`); `x * 2` stays a product.
#[test]
fn patterns_with_several_stars() {
    use humanoid_grammar::{BinOp, BlockName, Expr, Stmt, Term};
    let src = "runtime {\n    pd *_hip_* {\n        kp 1\n    }\n    pair l_*_* <-> r_*_*\n    k x * 2\n}\n";
    let b = canonical_block(src);
    let Stmt::Block(pd) = &b.body[0] else {
        panic!("a nested block")
    };
    assert!(matches!(&pd.name, Some(BlockName::Pattern(i)) if i.name == "*_hip_*"));
    let Stmt::Entry(pair) = &b.body[1] else {
        panic!("an entry")
    };
    assert!(matches!(&pair.terms[1], Term::Expr(Expr::Pattern(i)) if i.name == "l_*_*"));
    assert!(matches!(&pair.terms[3], Term::Expr(Expr::Pattern(i)) if i.name == "r_*_*"));
    let Stmt::Entry(k) = &b.body[2] else {
        panic!("an entry")
    };
    assert!(
        matches!(&k.terms[1], Term::Expr(Expr::Binary { op: BinOp::Mul, .. })),
        "{:?}",
        k.terms
    );
}
