//! A warm start ([`Options::warm_start`]) from a solution's own point and
//! multipliers: IPOPT finds the point optimal at once. The cones check that
//! the backend inverts its multiplier map (`μ_a`, `μ_b` of the smooth
//! rows from the block's `λ`); the Hock-Schittkowski problems cover
//! equality and inequality rows and active bounds.
#![cfg(feature = "ipopt")]

mod common;

use common::TestProblem;
use humanoid_nlp::{Options, SolveStatus, ipopt, problem::WarmStart};

fn warm_restart(p: &TestProblem) {
    let cold = ipopt::solve(p, &Options::default()).expect("consistent");
    assert_eq!(cold.status, SolveStatus::Optimal, "{}", p.name);
    let mut again = p.clone();
    again.x0 = cold.x.clone();
    let warm_opts = Options {
        warm_start: Some(WarmStart {
            constraint_multipliers: cold.constraint_multipliers.clone(),
            bound_multipliers: cold.bound_multipliers.clone(),
        }),
        ..Options::default()
    };
    let warm = ipopt::solve(&again, &warm_opts).expect("consistent");
    // The same point restarted without its multipliers takes IPOPT's
    // usual path through the barrier problems.
    let plain = ipopt::solve(&again, &Options::default()).expect("consistent");
    println!(
        "{}: cold {} iterations, restart without multipliers {}, warm {}",
        p.name, cold.iterations, plain.iterations, warm.iterations
    );
    assert_eq!(warm.status, SolveStatus::Optimal, "{}", p.name);
    assert!(warm.iterations <= 1, "{}: {}", p.name, warm.iterations);
    assert!(plain.iterations > warm.iterations + 2, "{}", p.name);
    let scale = 1.0 + cold.objective.abs();
    assert!(
        (warm.objective - cold.objective).abs() < 1e-8 * scale,
        "{}: {} vs {}",
        p.name,
        warm.objective,
        cold.objective
    );
}

#[test]
fn a_solution_restarted_with_its_multipliers_is_optimal_at_once() {
    let cones = common::extra::cones();
    let hs = common::hs::all();
    let pick = |name: &str| {
        hs.iter()
            .chain(&cones)
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("{name} is in the lists"))
    };
    // Cones off their apex; HS071 (bounds active, an equality and an
    // inequality row); HS035 (bounds and a linear inequality).
    for name in ["soc_projection", "soc_nonlinear_axis", "hs071", "hs035"] {
        warm_restart(pick(name));
    }
}
