//! A trailing foot that leaves at the impact (docs/language.md, `gait`):
//! with a `liftoff` event after the same phase as the touchdown, the
//! impact closes only the landing foot, so the impact map and the
//! `impact_impulse` rows see that foot alone and the ground never has to
//! pull the trailing one.

use std::path::Path;

use humanoidc::ir::Problem;

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `tests/cases/ok/mini.gait` (a 3-D biped with soles), checked clean,
/// with `edit` applied to its text.
fn mini(edit: impl Fn(String) -> String) -> Problem {
    let path = repo().join("tests/cases/ok/mini.gait");
    let text = edit(std::fs::read_to_string(&path).expect("spec"));
    let out = humanoidc::check::check_source(&path, text);
    assert!(
        out.diagnostics.iter().all(|d| !d.is_error()),
        "{:?}",
        out.diagnostics
    );
    out.ir.expect("checks")
}

/// The feet named by the impulse rows of the lowered problem.
fn impulse_feet(p: &Problem) -> Vec<String> {
    let nlp = humanoidc::solve::run::lower_with_guess(p, None).expect("lowers");
    let mut feet: Vec<String> = nlp
        .block_list()
        .iter()
        .filter_map(|b| {
            let (_, rest) = b.name.split_once(".impulse[")?;
            Some(rest.split(']').next()?.to_string())
        })
        .collect();
    feet.dedup();
    feet
}

/// The mini biped's half stride as one single support ending in the
/// touchdown of the left foot and the lift-off of the right one at the
/// same instant: the impulse rows are the landing foot's only, where the
/// spec with a double support has both feet's.
#[test]
fn the_impact_closes_only_the_landing_foot() {
    let with_dls = mini(|t| t);
    assert_eq!(impulse_feet(&with_dls), ["left", "right"]);

    let instant = mini(|t| {
        let t = t
            .replace(
                "        duration 80% .. 85% of period\n    }\n    event touchdown left impact inelastic\n    phase dls {\n        contact left right\n        nodes 5\n        duration 15% .. 20% of period\n    }\n    event liftoff right force zero\n",
                "        duration 100% of period\n    }\n    event touchdown left impact inelastic\n    event liftoff right\n",
            )
            .replace(
                "constraint lift {\n    phases dls\n    liftoff_force right\n}\n\n",
                "",
            );
        assert!(
            t.contains("    event liftoff right\n") && !t.contains("phase dls"),
            "the edit applies"
        );
        t
    });
    assert_eq!(instant.gait.phases.len(), 1);
    assert_eq!(impulse_feet(&instant), ["left"]);
}

/// The five-link walker's half stride (`specs/five_link_walker.gait`, on
/// the coarse grid of `tests/cases/solve/five_link_coarse.gait`) ends in
/// exactly that pair of events: the solved impact has the landing foot
/// alone, pushed (Λ_n > 0) inside its cone of μ_t 0.8.
#[cfg(feature = "ipopt")]
#[test]
fn a_solved_walker_lands_on_one_foot_with_a_push() {
    use humanoidc::ir::Backend;
    use humanoidc::solve::GaitStatus;
    use humanoidc::solve::run::{SolveOptions, solve_problem};
    let path = repo().join("tests/cases/solve/five_link_coarse.gait");
    let text = std::fs::read_to_string(&path).expect("spec");
    assert!(text.contains("event touchdown left impact inelastic\n    event liftoff right"));
    let out = humanoidc::check::check_source(&path, text);
    let mut p = out.ir.expect("checks");
    p.solver.backend = Backend::Ipopt;
    p.discretization.mesh_tolerance = None;
    let solved = solve_problem(&p, None, &SolveOptions::default()).expect("solves");
    assert_eq!(solved.gait.status, GaitStatus::Optimal);
    let impacts = &solved.gait.impacts;
    assert_eq!(impacts.len(), 1, "{impacts:?}");
    let feet: Vec<&str> = impacts[0].feet.iter().map(|f| f.foot.as_str()).collect();
    assert_eq!(feet, ["left"]);
    let f = &impacts[0].feet[0];
    println!(
        "impulse on {}: {:.4} N s normal, friction ratio {:.3}",
        f.foot, f.impulse[2], f.friction_ratio
    );
    // A walker of 40 kg landing at a few tenths of a metre per second.
    assert!(f.impulse[2] > 1.0, "{f:?}");
    assert!(f.friction_ratio <= 0.8 / 2f64.sqrt() + 1e-4, "{f:?}");
}
