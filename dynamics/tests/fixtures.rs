//! Runs the four reference fixtures (Pinocchio 4.1 values, see
//! `tests/data/fixtures/dynamics/README.md`) through the crate.

mod fixture_check;

use std::path::Path;

fn run(name: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fixtures/dynamics")
        .join(name);
    let lines = match fixture_check::check(&path) {
        Ok(l) => l,
        Err(e) => panic!("{name}: {e}"),
    };
    assert!(lines.len() >= 4, "{name}: too few quantities checked");
    for l in &lines {
        println!(
            "{name} {:<28} abs {:.3e} rel {:.3e} ({} values)",
            l.name, l.abs, l.rel, l.count
        );
    }
    let failed: Vec<_> = lines
        .iter()
        .filter(|l| !l.pass())
        .map(|l| l.name.as_str())
        .collect();
    assert!(failed.is_empty(), "{name}: out of tolerance: {failed:?}");
}

#[test]
fn bolt() {
    run("bolt.json");
}

#[test]
fn ur5_robot() {
    run("ur5_robot.json");
}

#[test]
fn human() {
    run("human.json");
}

#[test]
fn alexander_lower_body() {
    run("alexander_v1.lowerBodyOnly.json");
}
