//! Adaptive mesh refinement: which intervals of a solved grid to split,
//! and into how many parts.
//!
//! After a solve, the 1 kHz verification ([`crate::verify`]) gives each
//! interval its worst dynamics defect or path-constraint violation `e`.
//! Every interval with `e > tol` is split into `m` equal parts, where `m`
//! is what an error falling as `h³` (the Hermite interpolant's derivative
//! on a smooth solution) needs to reach `tol`, clamped to `2..=MAX_SPLIT`:
//! `m = ⌈(e / tol)^(1/3)⌉`. Under a node budget the worst intervals are
//! served first. The split intervals keep their phase, so the half
//! stride's structure (phases, events, periodicity) does not change: only
//! the node times inside each phase do.

/// Most parts one interval is split into per round. Every round is a
/// re-solve, so the cap is high enough that the worst intervals reach the
/// tolerance in few rounds (`docs/decisions.md` gives the tud17 figures).
pub const MAX_SPLIT: usize = 8;

/// Order of the error in the step that the split count assumes.
pub const ASSUMED_ORDER: f64 = 3.0;

/// One round of the refinement, for the report.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshRound {
    /// Nodes per phase of the grid solved in this round.
    pub nodes: Vec<usize>,
    /// Major iterations of its solve.
    pub iterations: usize,
    /// Wall time of its solve (s).
    #[serde(default)]
    pub seconds: f64,
    /// The largest interval error after the solve (defects and path
    /// violations, each in its own unit).
    pub worst: f64,
    /// Phase and interval where it was found.
    pub at: (usize, usize),
    /// Intervals above the tolerance.
    pub above: usize,
    /// How the solve on this grid ended, when it did not succeed: the
    /// refinement then stops and keeps the previous grid and solution
    /// (`worst`, `at` and `above` are not measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed: Option<String>,
}

/// An interval error as the refinement ranks it: a NaN (a sample the
/// model could not evaluate) counts as the largest.
fn severity(e: f64) -> f64 {
    if e.is_nan() { f64::INFINITY } else { e }
}

impl MeshRound {
    /// The round of a solve on a grid with `nodes` per phase that took
    /// `iterations` and `seconds`, from its interval errors per phase.
    pub fn measure(
        nodes: Vec<usize>,
        (iterations, seconds): (usize, f64),
        errors: &[Vec<f64>],
        tol: f64,
    ) -> Self {
        let mut worst = 0.0;
        let mut at = (0, 0);
        let mut above = 0;
        for (p, es) in errors.iter().enumerate() {
            for (k, &e) in es.iter().enumerate() {
                let e = severity(e);
                if e > tol {
                    above += 1;
                }
                if e > worst {
                    worst = e;
                    at = (p, k);
                }
            }
        }
        MeshRound {
            nodes,
            iterations,
            seconds,
            worst,
            at,
            above,
            failed: None,
        }
    }
}

/// The refined node fractions of every phase, or `None` when nothing is
/// to be split: every interval holds `tol`, or the budget of `max_nodes`
/// (all phases) leaves no room for a single split. `meshes[p]` are the
/// node fractions of phase `p` (increasing, 0 to 1) and `errors[p]` its
/// interval errors (one fewer); a NaN error counts as the largest.
pub fn refine(
    meshes: &[Vec<f64>],
    errors: &[Vec<f64>],
    tol: f64,
    max_nodes: usize,
) -> Option<Vec<Vec<f64>>> {
    let mut nodes: usize = meshes.iter().map(Vec::len).sum();
    // (error, phase, interval), worst first.
    let mut todo: Vec<(f64, usize, usize)> = errors
        .iter()
        .enumerate()
        .flat_map(|(p, es)| {
            es.iter()
                .enumerate()
                .map(move |(k, &e)| (severity(e), p, k))
        })
        .filter(|&(e, _, _)| e > tol)
        .collect();
    todo.sort_by(|a, b| b.0.total_cmp(&a.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    let mut parts: Vec<Vec<usize>> = errors.iter().map(|es| vec![1; es.len()]).collect();
    let mut any = false;
    for (e, p, k) in todo {
        let want = (e / tol).powf(1.0 / ASSUMED_ORDER).ceil();
        let m = if want.is_finite() {
            (want as usize).clamp(2, MAX_SPLIT)
        } else {
            MAX_SPLIT
        };
        let room = max_nodes.saturating_sub(nodes);
        let m = m.min(room + 1);
        if m < 2 {
            break;
        }
        parts[p][k] = m;
        nodes += m - 1;
        any = true;
    }
    if !any {
        return None;
    }
    Some(
        meshes
            .iter()
            .zip(&parts)
            .map(|(mesh, parts)| {
                let mut out = vec![mesh[0]];
                for (k, &m) in parts.iter().enumerate() {
                    let (a, b) = (mesh[k], mesh[k + 1]);
                    for j in 1..m {
                        out.push(a + (b - a) * j as f64 / m as f64);
                    }
                    out.push(b);
                }
                out
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_only_the_intervals_above_the_tolerance() {
        let meshes = vec![vec![0.0, 0.5, 1.0], vec![0.0, 1.0]];
        // 8 tol → 2 parts, 27 tol → 3 parts, 1000 tol → 10, clamped to 8.
        let errors = vec![vec![8.0e-4, 0.5e-4], vec![2.7e-3]];
        let out = refine(&meshes, &errors, 1e-4, 100).expect("splits");
        assert_eq!(out[0], vec![0.0, 0.25, 0.5, 1.0]);
        let third = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];
        assert_eq!(out[1].len(), 4);
        for (a, b) in out[1].iter().zip(third) {
            assert!((a - b).abs() < 1e-15);
        }
        let big = refine(&meshes, &[vec![0.1, 0.0], vec![0.0]], 1e-4, 100).expect("splits");
        let eighths: Vec<f64> = (0..=8).map(|j| j as f64 / 16.0).chain([1.0]).collect();
        assert_eq!(big[0], eighths);
    }

    #[test]
    fn the_budget_goes_to_the_worst_intervals_first() {
        let meshes = vec![vec![0.0, 0.5, 1.0]];
        // Three nodes on the grid, four allowed: one split, of the worse
        // interval, into two parts.
        let out = refine(&meshes, &[vec![1e-3, 1e-2]], 1e-4, 4).expect("splits");
        assert_eq!(out[0], vec![0.0, 0.5, 0.75, 1.0]);
        assert_eq!(refine(&meshes, &[vec![1e-3, 1e-2]], 1e-4, 3), None);
    }

    #[test]
    fn nothing_to_do_when_every_interval_holds() {
        let meshes = vec![vec![0.0, 0.5, 1.0]];
        assert_eq!(refine(&meshes, &[vec![1e-5, 1e-4]], 1e-4, 100), None);
        // NaN (a singular sample) is split as hard as possible.
        let out = refine(&meshes, &[vec![f64::NAN, 0.0]], 1e-4, 100).expect("splits");
        assert_eq!(out[0].len(), 3 + MAX_SPLIT - 1);
    }
}
