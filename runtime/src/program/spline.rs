//! Piecewise cubic Hermite splines.
//!
//! On a segment `[t_i, t_{i+1}]` of length `h` with `s = (t - t_i) / h` in
//! `[0, 1]` the value is
//!
//! ```text
//! q(t) = h00(s) q_i + h10(s) h dq_i + h01(s) q_{i+1} + h11(s) h dq_{i+1}
//! h00 = 2s^3 - 3s^2 + 1,  h10 = s^3 - 2s^2 + s,
//! h01 = -2s^3 + 3s^2,     h11 = s^3 - s^2
//! ```
//!
//! so that the spline interpolates the knot values and derivatives and is
//! C^1. This is the form in which collocation solutions (states and their
//! derivatives at the grid points) are handed to the runtime.

use serde::{Deserialize, Serialize};

/// One knot: time `t` (s), value `q` (rad or m), derivative `dq` (per s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Knot {
    /// Time of the knot (s).
    pub t: f64,
    /// Value at the knot.
    pub q: f64,
    /// Time derivative at the knot.
    pub dq: f64,
}

/// A piecewise cubic Hermite spline through at least one knot, with strictly
/// increasing knot times. Outside the knot range the end value is held and
/// the derivative is zero.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HermiteSpline {
    /// Knots in strictly increasing time.
    pub knots: Vec<Knot>,
}

impl HermiteSpline {
    /// A spline through `knots` (not checked here; see [`Self::validate`]).
    pub fn new(knots: Vec<Knot>) -> Self {
        Self { knots }
    }

    /// Checks that there is at least one knot, that every number is finite
    /// and that times strictly increase. Returns a description of the first
    /// problem.
    pub fn validate(&self) -> Result<(), String> {
        if self.knots.is_empty() {
            return Err("spline has no knots".into());
        }
        for (i, k) in self.knots.iter().enumerate() {
            if !(k.t.is_finite() && k.q.is_finite() && k.dq.is_finite()) {
                return Err(format!("knot {i} has a non-finite entry"));
            }
            if i > 0 && k.t <= self.knots[i - 1].t {
                return Err(format!("knot {i} time {} does not increase", k.t));
            }
        }
        Ok(())
    }

    /// Time of the first knot (s); 0 for an empty spline.
    pub fn start(&self) -> f64 {
        self.knots.first().map_or(0.0, |k| k.t)
    }

    /// Time of the last knot (s); 0 for an empty spline.
    pub fn end(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k.t)
    }

    /// Value and derivative `(q, dq)` at time `t`. Allocation-free,
    /// O(log n) by bisection. An empty spline evaluates to `(0, 0)`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let k = &self.knots;
        let (Some(first), Some(last)) = (k.first(), k.last()) else {
            return (0.0, 0.0);
        };
        // At an end knot its derivative; beyond it the value is held.
        if t <= first.t || k.len() == 1 {
            return (first.q, if t == first.t { first.dq } else { 0.0 });
        }
        if t >= last.t {
            return (last.q, if t == last.t { last.dq } else { 0.0 });
        }
        // First knot with time > t; it exists and is >= 1 by the tests above.
        let i = k.partition_point(|kn| kn.t <= t);
        let (a, b) = (&k[i - 1], &k[i]);
        let h = b.t - a.t;
        let s = (t - a.t) / h;
        let s2 = s * s;
        let s3 = s2 * s;
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        let q = h00 * a.q + h10 * h * a.dq + h01 * b.q + h11 * h * b.dq;
        // d/dt = (1/h) d/ds
        let d00 = 6.0 * s2 - 6.0 * s;
        let d10 = 3.0 * s2 - 4.0 * s + 1.0;
        let d01 = -6.0 * s2 + 6.0 * s;
        let d11 = 3.0 * s2 - 2.0 * s;
        let dq = (d00 * a.q + d01 * b.q) / h + d10 * a.dq + d11 * b.dq;
        (q, dq)
    }
}

/// Linear interpolation in keyframes sorted by time (`key` gives a
/// keyframe's time and value), holding the end values outside.
/// Allocation-free; an empty slice gives 0.
pub fn lerp_keyframes<K, const N: usize>(
    keys: &[K],
    key: impl Fn(&K) -> (f64, [f64; N]),
    t: f64,
) -> [f64; N] {
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return [0.0; N];
    };
    let (t0, v0) = key(first);
    let (t1, v1) = key(last);
    if t <= t0 {
        return v0;
    }
    if t >= t1 {
        return v1;
    }
    let i = keys.partition_point(|k| key(k).0 <= t);
    let (ta, va) = key(&keys[i - 1]);
    let (tb, vb) = key(&keys[i]);
    let s = (t - ta) / (tb - ta);
    let mut out = [0.0; N];
    for (j, o) in out.iter_mut().enumerate() {
        *o = va[j] + s * (vb[j] - va[j]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic is reproduced exactly by Hermite interpolation of its values
    /// and derivatives.
    #[test]
    fn reproduces_a_cubic() {
        let f = |t: f64| 0.3 * t * t * t - 1.2 * t * t + 0.5 * t - 2.0;
        let df = |t: f64| 0.9 * t * t - 2.4 * t + 0.5;
        let knots = [0.0, 0.4, 1.1, 2.0]
            .iter()
            .map(|&t| Knot {
                t,
                q: f(t),
                dq: df(t),
            })
            .collect();
        let s = HermiteSpline::new(knots);
        s.validate().expect("valid");
        for i in 0..=40 {
            let t = 2.0 * f64::from(i) / 40.0;
            let (q, dq) = s.eval(t);
            assert!((q - f(t)).abs() < 1e-12, "t={t}");
            if t > 0.0 && t < 2.0 {
                assert!((dq - df(t)).abs() < 1e-10, "t={t}");
            }
        }
        assert_eq!(s.eval(-1.0), (f(0.0), 0.0));
        assert_eq!(s.eval(3.0), (f(2.0), 0.0));
    }

    #[test]
    fn validation_rejects_bad_knots() {
        let k = |t, q| Knot { t, q, dq: 0.0 };
        assert!(HermiteSpline::new(vec![]).validate().is_err());
        assert!(
            HermiteSpline::new(vec![k(0.0, 0.0), k(0.0, 1.0)])
                .validate()
                .is_err()
        );
        assert!(
            HermiteSpline::new(vec![k(0.0, f64::NAN)])
                .validate()
                .is_err()
        );
    }

    #[test]
    fn keyframes_interpolate_linearly() {
        let keys = [(0.0, [0.0, 1.0]), (2.0, [4.0, -1.0])];
        let id = |k: &(f64, [f64; 2])| *k;
        assert_eq!(lerp_keyframes(&keys, id, 0.5), [1.0, 0.5]);
        assert_eq!(lerp_keyframes(&keys, id, -1.0), [0.0, 1.0]);
        assert_eq!(lerp_keyframes(&keys, id, 5.0), [4.0, -1.0]);
        assert_eq!(lerp_keyframes(&[], id, 1.0), [0.0, 0.0]);
    }
}
