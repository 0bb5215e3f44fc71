//! A cone whose solution is its apex. There the smooth form
//! `‖u‖² − t² ≤ 0` that the IPOPT backend passes has a zero gradient (no
//! constraint qualification), and IPOPT's violation tolerance applies to the
//! squared norm: the cone itself is met only to about √(1e-8) = 1e-4. This
//! test pins that documented accuracy.
#![cfg(feature = "ipopt")]

mod common;

use common::TestProblem;
use humanoid_nlp::{HessianMode, Options, ipopt};
use num_dual::DualNum;

#[test]
fn cone_apex_is_reached_to_the_square_root_of_the_tolerance() {
    // min (t + 1)² + (u₁ − 1)² + u₂²  s.t. ‖(u₁, u₂)‖ ≤ t. The point
    // p = (−1, 1, 0) lies in the polar cone (‖(1, 0)‖ ≤ 1 = −t), so it
    // projects onto the apex: x* = 0, f* = 2.
    let p = TestProblem::new(
        "soc_apex",
        vec![1.0, 0.0, 0.0],
        |x| (x[0] + 1.0).powi(2) + (x[1] - 1.0).powi(2) + x[2].powi(2),
        2.0,
    )
    .cons(|x| vec![x[0], x[1], x[2]], 0, 0)
    .with_cones(vec![3])
    .x_star(vec![0.0; 3]);
    for hessian in [HessianMode::Auto, HessianMode::QuasiNewton] {
        let s = ipopt::solve(
            &p,
            &Options {
                hessian,
                ..Options::default()
            },
        )
        .expect("consistent");
        assert!(s.status.is_success(), "{hessian:?}: {}", s.status);
        assert!(
            p.objective_matches(s.objective, 2e-4),
            "f = {}",
            s.objective
        );
        assert!(s.x.iter().all(|v| v.abs() < 2e-4), "{:?}", s.x);
        let v = s.block_violations[0].max_violation;
        assert!(v < 2e-4, "cone violation {v}");
        // The squared form itself is met to IPOPT's tolerance.
        let (t, u) = (s.x[0], &s.x[1..]);
        assert!(u[0] * u[0] + u[1] * u[1] - t * t < 2e-8);
    }
}
