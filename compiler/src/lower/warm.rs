//! Carrying a solution's multipliers over to another grid of the same
//! problem, for a warm-started solve after mesh refinement.
//!
//! Two lowerings of one spec on different grids have the same phases,
//! groups and kernels; only the node count and node times of each phase
//! differ. Every constraint instance and every node variable therefore has
//! a *site*: what it is (group, kernel kind, and its rank among the
//! instances of that kind at the same nodes: e.g. the left or the right
//! foot's friction cone) and where it is (phase and time as a fraction of
//! the phase: a node's time, or the middle of an interval for a defect).
//! A site on the new grid takes the multipliers of the old grid's site of
//! the same kind nearest in time (an event or the periodicity, one site of
//! its kind, takes its own); instances without nodes (period and
//! duration-fraction rows) and variables outside the nodes (durations,
//! foot placements) take the ones of the same rank. No value is scaled: a
//! defect's multiplier estimates the costate whatever the interval length,
//! and the others are left for the solver to correct.

use std::collections::HashMap;
use std::mem::Discriminant;

use humanoid_nlp::problem::WarmStart;

use super::{GaitNlp, Kernel};

/// What a constraint instance is: group, kernel kind, phase of its first
/// node (if any) and its rank among the instances with the same group,
/// kind and nodes.
type Kind = (u32, Discriminant<Kernel>, Option<usize>, usize);

/// Group, kernel kind and the `(phase, node)` pairs of an instance: what
/// its rank counts within.
type Place = (u32, Discriminant<Kernel>, Vec<(usize, usize)>);

impl GaitNlp {
    /// Phase and node of variable `j`, if it belongs to a node.
    fn node_of(&self, j: usize) -> Option<(usize, usize)> {
        let stride = self.shape.per_node();
        self.phases.iter().enumerate().find_map(|(p, ph)| {
            let end = ph.first_var + ph.nodes * stride;
            (ph.first_var..end)
                .contains(&j)
                .then(|| (p, (j - ph.first_var) / stride))
        })
    }

    /// Every instance's kind and time (as a fraction of its phase; 0 for
    /// instances without nodes), with its first row and row count.
    fn instance_sites(&self) -> Vec<(Kind, f64, usize, usize)> {
        let mut seen: HashMap<Place, usize> = HashMap::new();
        self.instances
            .iter()
            .enumerate()
            .map(|(i, inst)| {
                let mut nodes: Vec<(usize, usize)> =
                    inst.vars.iter().filter_map(|&j| self.node_of(j)).collect();
                nodes.dedup();
                let tag = self.blocks[i].tag;
                let kind = std::mem::discriminant(&inst.kernel);
                let phase = nodes.first().map(|&(p, _)| p);
                let at: Vec<f64> = nodes
                    .iter()
                    .filter(|&&(p, _)| Some(p) == phase)
                    .map(|&(p, k)| self.phases[p].mesh[k])
                    .collect();
                let time = if at.is_empty() {
                    0.0
                } else {
                    at.iter().sum::<f64>() / at.len() as f64
                };
                let rank = seen.entry((tag, kind, nodes)).or_insert(0);
                let site = (
                    (tag, kind, phase, *rank),
                    time,
                    inst.row,
                    self.blocks[i].rows(),
                );
                *rank += 1;
                site
            })
            .collect()
    }

    /// The multipliers of a solution of `old` (`lambda` per row, `z` per
    /// variable, as in [`humanoid_nlp::Solution`]) carried over to this
    /// lowering (see the module documentation). Rows and variables
    /// without a counterpart in `old` start at zero. `old` must lower the
    /// same problem (same phases, groups and kernels) on another grid.
    ///
    /// # Panics
    ///
    /// If the lengths of `lambda_old` and `z_old` are not `old`'s rows and
    /// variables.
    pub fn carry_multipliers(&self, old: &GaitNlp, lambda_old: &[f64], z_old: &[f64]) -> WarmStart {
        assert!(
            lambda_old.len() == old.m && z_old.len() == old.n,
            "multipliers of another problem"
        );
        let mut lambda = vec![0.0; self.m];
        let mut by_kind: HashMap<Kind, Vec<(f64, usize, usize)>> = HashMap::new();
        for (kind, time, row, rows) in old.instance_sites() {
            by_kind.entry(kind).or_default().push((time, row, rows));
        }
        for (kind, time, row, rows) in self.instance_sites() {
            let Some(cands) = by_kind.get(&kind) else {
                continue;
            };
            if let Some(&(_, orow, orows)) = nearest(cands, time, |c| c.0).map(|i| &cands[i])
                && orows == rows
            {
                lambda[row..row + rows].copy_from_slice(&lambda_old[orow..orow + rows]);
            }
        }

        let stride = self.shape.per_node();
        let mut z = vec![0.0; self.n];
        let old_free: Vec<usize> = (0..old.n).filter(|&j| old.node_of(j).is_none()).collect();
        let mut free_rank = 0;
        for (j, zj) in z.iter_mut().enumerate() {
            match self.node_of(j) {
                Some((p, k)) => {
                    let t = self.phases[p].mesh[k];
                    let oph = &old.phases[p];
                    let ok = nearest(&oph.mesh, t, |&m| m).unwrap_or(0);
                    let c = j - self.phases[p].first_var - k * stride;
                    *zj = z_old[oph.first_var + ok * stride + c];
                }
                None => {
                    if let Some(&oj) = old_free.get(free_rank) {
                        *zj = z_old[oj];
                    }
                    free_rank += 1;
                }
            }
        }
        WarmStart {
            constraint_multipliers: lambda,
            bound_multipliers: z,
        }
    }
}

/// Index of the first of `items` whose time (`time_of`) is nearest to `t`.
fn nearest<T>(items: &[T], t: f64, time_of: impl Fn(&T) -> f64) -> Option<usize> {
    (0..items.len()).min_by(|&a, &b| {
        (time_of(&items[a]) - t)
            .abs()
            .total_cmp(&(time_of(&items[b]) - t).abs())
    })
}
