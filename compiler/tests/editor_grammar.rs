//! The editor grammar (`editors/vscode/syntaxes/gait.tmLanguage.json`)
//! against the language: it is valid JSON, its keyword rules list exactly
//! the keywords of the checker's registry (`check::keywords::all`: block
//! kinds, settings, constraint kinds, cost terms), and its unit rule every
//! unit of `grammar/gait.pest`, so neither drifts from what `check`
//! accepts.

use humanoidc::check::keywords;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn grammar() -> Value {
    let path = root().join("editors/vscode/syntaxes/gait.tmLanguage.json");
    let text = std::fs::read_to_string(&path).expect("the grammar");
    serde_json::from_str(&text).expect("the grammar is JSON")
}

/// The words of the first `(a|b|c)` group of a rule's `match`.
fn words(rule: &Value) -> BTreeSet<String> {
    let m = rule["match"].as_str().expect("a match rule");
    let start = m.find('(').expect("a group") + 1;
    let end = start + m[start..].find(')').expect("group end");
    m[start..end].split('|').map(str::to_string).collect()
}

#[test]
fn keyword_rules_hold_the_registrys_keywords() {
    let g = grammar();
    assert_eq!(g["scopeName"], "source.gait");
    let repo = &g["repository"];
    let blocks = words(&repo["blocks"]);
    let mut grammar_words = BTreeSet::new();
    for rule in ["include", "blocks", "settings", "constraints", "costs"] {
        grammar_words.extend(words(&repo[rule]));
    }
    let registry: BTreeSet<String> = keywords::all().into_iter().map(String::from).collect();
    let missing: Vec<_> = registry.difference(&grammar_words).collect();
    let stale: Vec<_> = grammar_words.difference(&registry).collect();
    assert!(
        missing.is_empty(),
        "keywords the grammar lacks: {missing:?}"
    );
    assert!(stale.is_empty(), "grammar words no block takes: {stale:?}");
    let kinds: BTreeSet<String> = keywords::BLOCKS
        .iter()
        .map(|b| b.kind.to_string())
        .collect();
    assert_eq!(blocks, kinds);
    // Every rule the top level includes exists.
    for p in g["patterns"].as_array().expect("patterns") {
        let name = p["include"]
            .as_str()
            .expect("include")
            .trim_start_matches('#');
        assert!(repo.get(name).is_some(), "#{name}");
    }
}

#[test]
fn the_unit_rule_holds_every_unit_of_the_grammar() {
    let pest = std::fs::read_to_string(root().join("grammar/gait.pest")).expect("gait.pest");
    let rule = &pest[pest.find("unit_atom   = {").expect("unit_atom")..];
    let rule = &rule[..rule.find("}\n").expect("rule end")];
    let units: Vec<&str> = rule
        .split('"')
        .skip(1)
        .step_by(2)
        .filter(|u| *u != "%")
        .collect();
    assert!(units.len() >= 18 && units.contains(&"Nm"), "{units:?}");
    let g = grammar();
    let m = g["repository"]["quantities"]["match"]
        .as_str()
        .expect("quantities");
    // The atoms: `(?:(?:ohm|rad|…)(?![A-Za-z0-9_])|%)`.
    let atoms = &m[m.find("(?:(?:").expect("the unit atoms") + 6..];
    let atoms: BTreeSet<&str> = atoms[..atoms.find(')').expect("atoms end")]
        .split('|')
        .collect();
    assert_eq!(atoms, units.into_iter().collect::<BTreeSet<_>>());
    assert!(m.contains("|%)"), "the percent sign in {m}");
}
