//! The exact Hessian of the Lagrangian by hyper-dual numbers over each
//! kernel instance's locals.
//!
//! The Lagrangian `σ f(x) + Σᵢ λᵢ gᵢ(x)` is a sum over instances: a
//! constraint instance contributes `Σ_r λ_r c_r(x_loc)` over its rows, a
//! cost instance `σ · scale · c(x_loc)`. Each contribution's Hessian in
//! the instance's locals is computed by forward-over-forward
//! differentiation of the same generic kernel that gives the values
//! ([`Kernel::eval`]): a hyper-dual number
//! `HyperDualSVec64<W, W>` ([`HESSIAN_WIDTH`] `= W`) seeds `W` locals in
//! its first and `W` in its second infinitesimal part, and its `ε₁ε₂`
//! part is the `W × W` block of second derivatives of every row. The
//! rows' blocks are contracted with the row weights at once; tiles
//! `(a, b)`, `a ≤ b`, of the seeded locals cover the symmetric local
//! Hessian. A constraint instance seeds the locals its rows can reach (its
//! declared Jacobian columns, [`Kernel::declared_columns`]), a cost those
//! it reads directly ([`Kernel::direct_locals`]) or, when it reads node
//! dynamics, all: the others have zero second derivatives.
//! An instance whose weights are all zero (inactive rows at IPOPT's
//! multipliers, exactly zero) is skipped.
//!
//! The local Hessians are summed into the declared lower-triangle pattern
//! (`structure::hessian_pattern`: every pair of an instance's or a cost's
//! locals and the diagonal), with a scatter list per instance found once:
//! an entry `(i, j)`, `i ≥ j`, takes every ordered local pair `(a, b)`
//! with `vars[a] = i`, `vars[b] = j`, so a variable that appears twice
//! among an instance's locals is summed correctly. The sum runs in the
//! order of the instances whatever the number of threads (each instance's
//! block is computed on its own, in parallel, then added in order), so the
//! values are bit-for-bit the same at any thread count.
//!
//! The references the tests hold it to are
//! [`GaitNlp::hessian_values_reference`] (one scalar hyper-dual pass per
//! pair of locals, every local seeded, no tiles and no masks) and central
//! differences of the Jacobian and the gradient.

use humanoid_dynamics::Data;
use nalgebra::Const;
use num_dual::{HyperDual64, HyperDualSVec64};
use rayon::prelude::*;

use super::GaitNlp;
use super::kernel::Kernel;

/// Locals seeded per infinitesimal part of a hyper-dual pass (a tile of
/// the local Hessian is `HESSIAN_WIDTH × HESSIAN_WIDTH`).
pub const HESSIAN_WIDTH: usize = 6;

/// The hyper-dual scalar of the Hessian passes.
type HDual = HyperDualSVec64<HESSIAN_WIDTH, HESSIAN_WIDTH>;

/// Where one instance's local Hessian goes: its seeded locals and, per
/// pattern entry it touches, the local pairs summed there.
#[derive(Debug, Clone)]
pub(super) struct Scatter {
    /// Seeded local indices.
    seeded: Vec<usize>,
    /// `(a, b, k)`: positions `a`, `b` in `seeded` whose second derivative
    /// adds to the pattern's entry `k`.
    pairs: Vec<(u32, u32, u32)>,
    /// The tiles `(a, b)`, `a ≤ b`, of the seeded locals.
    tiles: Vec<(u32, u32)>,
}

/// The scatter lists of every constraint instance, then every cost
/// instance, found once from the declared pattern.
#[derive(Debug, Clone, Default)]
pub(super) struct HessianPlan {
    instances: Vec<Scatter>,
    costs: Vec<Scatter>,
}

/// The seeded locals of a cost `kernel` (`nl` locals): those it reads
/// directly when it reads no node dynamics, else all.
fn cost_seeded(nlp: &GaitNlp, kernel: &Kernel, nl: usize) -> Vec<usize> {
    let mask = if kernel.dyn_nodes().is_empty() {
        kernel.direct_locals(&nlp.shape, nl)
    } else {
        vec![true; nl]
    };
    (0..nl).filter(|&j| mask[j]).collect()
}

/// All tiles `(a, b)`, `a ≤ b`, of `ns` seeded locals.
fn all_tiles(ns: usize) -> Vec<(u32, u32)> {
    let t = ns.div_ceil(HESSIAN_WIDTH) as u32;
    (0..t).flat_map(|a| (a..t).map(move |b| (a, b))).collect()
}

impl Scatter {
    /// The scatter list over the `seeded` locals of an instance at `vars`:
    /// per ordered pair of seeded locals `(a, b)` with `vars[a] ≥ vars[b]`,
    /// the pattern entry it adds to.
    fn of(nlp: &GaitNlp, seeded: Vec<usize>, vars: &[usize]) -> Self {
        let mut pairs = Vec::new();
        for (a, &la) in seeded.iter().enumerate() {
            for (b, &lb) in seeded.iter().enumerate() {
                let (i, j) = (vars[la], vars[lb]);
                if i < j {
                    continue;
                }
                let k = nlp
                    .hess
                    .binary_search(&(i, j))
                    .expect("the declared Hessian pattern holds every pair of locals");
                pairs.push((a as u32, b as u32, k as u32));
            }
        }
        let tiles = all_tiles(seeded.len());
        Scatter {
            seeded,
            pairs,
            tiles,
        }
    }
}

/// The local Hessian (`ns × ns`, row-major, `ns = seeded.len()`) of
/// `Σ_r w_r kernel_r(x_loc)` over the `seeded` locals, by one hyper-dual
/// pass per tile of `tiles` (the others are left zero).
fn local_hessian(
    nlp: &GaitNlp,
    kernel: &Kernel,
    loc: &[f64],
    seeded: &[usize],
    tiles: &[(u32, u32)],
    weights: &[f64],
    data: &mut Data<HDual>,
) -> Vec<f64> {
    let (r, s) = (&nlp.robot, &nlp.shape);
    let ns = seeded.len();
    let mut h = vec![0.0; ns * ns];
    let base: Vec<HDual> = loc.iter().map(|&v| HDual::from_re(v)).collect();
    let mut out = vec![HDual::from_re(0.0); weights.len()];
    let tile = |t: usize| t * HESSIAN_WIDTH..((t + 1) * HESSIAN_WIDTH).min(ns);
    let w = Const::<HESSIAN_WIDTH>;
    let mut inp = base.clone();
    for &(ta, tb) in tiles {
        let (ta, tb) = (ta as usize, tb as usize);
        {
            inp.copy_from_slice(&base);
            for (k, a) in tile(ta).enumerate() {
                inp[seeded[a]] = inp[seeded[a]].derivative1(k);
            }
            for (l, b) in tile(tb).enumerate() {
                inp[seeded[b]] = inp[seeded[b]].derivative2(l);
            }
            kernel.eval(r, s, data, &inp, &mut out);
            let mut block = nalgebra::SMatrix::<f64, HESSIAN_WIDTH, HESSIAN_WIDTH>::zeros();
            for (o, &wr) in out.iter().zip(weights) {
                if wr != 0.0 {
                    block += o.eps1eps2.unwrap_generic(w, w) * wr;
                }
            }
            for (k, a) in tile(ta).enumerate() {
                for (l, b) in tile(tb).enumerate() {
                    if ta == tb && b < a {
                        continue;
                    }
                    h[a * ns + b] = block[(k, l)];
                    h[b * ns + a] = block[(k, l)];
                }
            }
        }
    }
    h
}

impl GaitNlp {
    /// The scatter lists, found at the first Hessian evaluation.
    fn hessian_plan(&self) -> &HessianPlan {
        self.hessian_plan.get_or_init(|| HessianPlan {
            instances: self
                .instances
                .par_iter()
                .map(|i| Scatter::of(self, i.cols.clone(), &i.vars))
                .collect(),
            costs: self
                .costs
                .par_iter()
                .map(|c| Scatter::of(self, cost_seeded(self, &c.kernel, c.vars.len()), &c.vars))
                .collect(),
        })
    }

    /// Lower-triangle values of `σ ∇²f + Σ λᵢ ∇²gᵢ` in the pattern of
    /// [`Nlp::hessian_structure`](humanoid_nlp::Nlp::hessian_structure) (what
    /// [`Nlp::hessian_values`](humanoid_nlp::Nlp::hessian_values) returns when [`GaitNlp::exact_hessian`] is
    /// set; callable either way).
    pub fn lagrangian_hessian(&self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) {
        let plan = self.hessian_plan();
        let model = &self.robot.model;
        let cons: Vec<Option<Vec<f64>>> = self
            .instances
            .par_iter()
            .zip(&plan.instances)
            .map_init(
                || Data::<HDual>::new(model),
                |data, (inst, sc)| {
                    let rows = inst.kernel.rows(&self.robot);
                    let w = &lambda[inst.row..inst.row + rows];
                    if sc.seeded.is_empty() || w.iter().all(|&l| l == 0.0) {
                        return None;
                    }
                    let loc: Vec<f64> = inst.vars.iter().map(|&v| x[v]).collect();
                    Some(local_hessian(
                        self,
                        &inst.kernel,
                        &loc,
                        &sc.seeded,
                        &sc.tiles,
                        w,
                        data,
                    ))
                },
            )
            .collect();
        let costs: Vec<Option<Vec<f64>>> = self
            .costs
            .par_iter()
            .zip(&plan.costs)
            .map_init(
                || Data::<HDual>::new(model),
                |data, (ci, sc)| {
                    let w = [sigma * ci.scale];
                    if sc.seeded.is_empty() || w[0] == 0.0 {
                        return None;
                    }
                    let loc: Vec<f64> = ci.vars.iter().map(|&v| x[v]).collect();
                    Some(local_hessian(
                        self, &ci.kernel, &loc, &sc.seeded, &sc.tiles, &w, data,
                    ))
                },
            )
            .collect();
        values.fill(0.0);
        let all = plan.instances.iter().zip(&cons);
        for (sc, h) in all.chain(plan.costs.iter().zip(&costs)) {
            let Some(h) = h else { continue };
            let ns = sc.seeded.len();
            for &(a, b, k) in &sc.pairs {
                values[k as usize] += h[a as usize * ns + b as usize];
            }
        }
    }

    /// The reference of [`GaitNlp::lagrangian_hessian`]: every second
    /// derivative of every instance and cost by its own scalar hyper-dual
    /// pass (`∂²/∂x_a∂x_b` with `ε₁` on local `a` and `ε₂` on local `b`),
    /// every local seeded, summed into the same pattern by search. Slow: for
    /// tests.
    pub fn hessian_values_reference(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) {
        let (r, s) = (&self.robot, &self.shape);
        let mut data = Data::<HyperDual64>::new(&r.model);
        values.fill(0.0);
        let hess = &self.hess;
        let mut add = |kernel: &Kernel, vars: &[usize], w: &[f64]| {
            let nl = vars.len();
            let base: Vec<HyperDual64> = vars.iter().map(|&v| HyperDual64::from_re(x[v])).collect();
            let mut out = vec![HyperDual64::from_re(0.0); w.len()];
            for a in 0..nl {
                for b in 0..nl {
                    if vars[a] < vars[b] {
                        continue;
                    }
                    let mut inp = base.clone();
                    inp[a] = inp[a].derivative1();
                    inp[b] = inp[b].derivative2();
                    kernel.eval(r, s, &mut data, &inp, &mut out);
                    let d: f64 = out.iter().zip(w).map(|(o, &wr)| wr * o.eps1eps2).sum();
                    let k = hess
                        .binary_search(&(vars[a], vars[b]))
                        .expect("pattern entry");
                    values[k] += d;
                }
            }
        };
        for inst in &self.instances {
            let rows = inst.kernel.rows(r);
            add(&inst.kernel, &inst.vars, &lambda[inst.row..inst.row + rows]);
        }
        for ci in &self.costs {
            add(&ci.kernel, &ci.vars, &[sigma * ci.scale]);
        }
    }

    /// Whether [`Nlp::hessian_values`](humanoid_nlp::Nlp::hessian_values) gives the exact Hessian (the spec's
    /// or the command line's `hessian exact`); otherwise a solver builds a
    /// quasi-Newton model.
    pub fn exact_hessian(&self) -> bool {
        self.exact_hessian
    }

    /// Sets [`GaitNlp::exact_hessian`].
    pub fn set_exact_hessian(&mut self, exact: bool) {
        self.exact_hessian = exact;
    }
}
