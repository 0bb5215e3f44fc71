//! Helpers shared by the integration tests.

use humanoidc::solve::Solved;
use humanoidc::verify::{DEFAULT_RATE_HZ, Verification, verify};

/// The independent verification of a solve's final solution at the
/// default rate (1 kHz), without the spec's sources.
pub fn verify_solved(solved: &Solved) -> Verification {
    verify(
        &solved.problem,
        &solved.nlp,
        &solved.solution.x,
        None,
        DEFAULT_RATE_HZ,
    )
}
