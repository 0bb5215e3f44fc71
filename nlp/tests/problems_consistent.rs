//! The shared test problems are well formed: their declared structure passes
//! `Structure::of`, and every published optimal point is feasible and has
//! the published objective value (this checks the transcriptions).

mod common;

use humanoid_nlp::{Nlp, Structure};

#[test]
fn published_optima_are_consistent() {
    let mut problems = common::hs::all();
    problems.extend(common::extra::cones());
    problems.push(common::extra::redundant());
    let mut checked = 0;
    for p in &problems {
        let s = Structure::of(p).unwrap_or_else(|e| panic!("{}: {e}", p.name));
        assert_eq!(s.m, p.m(), "{}", p.name);
        let Some(x) = &p.x_star else { continue };
        let f = p.objective(x);
        assert!(
            p.objective_matches(f, 2e-5),
            "{}: f(x*) = {f}, published f* = {}",
            p.name,
            p.f_star
        );
        let mut g = vec![0.0; s.m];
        p.constraints(x, &mut g);
        let worst = s.primal_violation(x, &g);
        assert!(
            worst < 1e-3,
            "{}: x* violates constraints by {worst}",
            p.name
        );
        checked += 1;
    }
    assert_eq!(problems.len(), 118);
    assert_eq!(checked, 101);
}

/// The normal distribution function used by HS068/HS069 against reference
/// values (to 1e-14 relative, tails included) and its derivatives against φ and -tφ.
#[test]
fn normal_cdf_matches_reference_values() {
    use num_dual::HyperDual64;
    let reference = [
        (-8.0, 6.220960574271785e-16),
        (-3.5, 2.326_290_790_355_25e-4),
        (-1.0, 0.15865525393145707),
        (0.0, 0.5),
        (0.5, 0.6914624612740131),
        (1.0, 0.8413447460685429),
        (3.6, 1.0 - 1.591_085_901_575_336e-4),
        (5.0, 0.9999997133484281),
    ];
    for (t, v) in reference {
        let p = common::hs2::normal_cdf(HyperDual64::new(t, 1.0, 1.0, 0.0));
        assert!(
            (p.re - v).abs() <= 1e-14 * v,
            "Φ({t}) = {:e}, reference {v:e}",
            p.re
        );
        let phi = (-0.5 * t * t).exp() / (2.0 * std::f64::consts::PI).sqrt();
        assert!((p.eps1 - phi).abs() < 1e-16, "Φ'({t})");
        assert!((p.eps1eps2 + t * phi).abs() < 1e-16, "Φ''({t})");
    }
}

/// The eigenvalues of HS088 ... HS092 solve `μ tan μ = 1`, one in each
/// `[(j-1)π, (j-1)π + π/2]`; the first and last against published values.
#[test]
fn hs088_eigenvalues() {
    let mu = common::hs2::hs088_mu();
    for (j, &m) in mu.iter().enumerate() {
        assert!((m * m.tan() - 1.0).abs() < 1e-9, "μ_{j} = {m}");
        let left = j as f64 * std::f64::consts::PI;
        assert!(m > left && m < left + std::f64::consts::FRAC_PI_2);
    }
    assert!((mu[0] - 0.860_333_589_019_379_8).abs() < 1e-14);
    assert!((mu[29] - 91.117_161_394_464_74).abs() < 1e-12);
}
