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
//! dynamics, all: the others have zero second derivatives. Of those, it
//! seeds the ones its rows curve in ([`Kernel::curvature`]), the
//! `Nonlinear` first and the `Affine` after them, and skips the tiles of
//! two `Affine` blocks: the rows are affine in those locals together, so
//! the tiles are zero (in the inverse formulation, the accelerations and
//! forces of the inverse-dynamics rows; the torques are not seeded).
//! An instance whose weights are all zero (inactive rows at IPOPT's
//! multipliers, exactly zero) is skipped.
//!
//! The local Hessians are summed into the declared lower-triangle pattern
//! (`structure::hessian_pattern`: every pair of an instance's or a cost's
//! locals that its rows curve in, and the diagonal), with a scatter list
//! per instance found once:
//! an entry `(i, j)`, `i ≥ j`, takes every ordered local pair `(a, b)`
//! with `vars[a] = i`, `vars[b] = j`, so a variable that appears twice
//! among an instance's locals is summed correctly. The sum runs in the
//! order of the instances whatever the number of threads (each instance's
//! block is computed on its own, in parallel, then added in order), so the
//! values are bit-for-bit the same at any thread count.
//!
//! The references the tests hold it to are
//! [`GaitNlp::hessian_values_reference`] (one scalar hyper-dual pass per
//! pair of locals, every local seeded, no tiles and no curvature, which
//! also measures what falls outside the declared pattern) and central
//! differences of the Jacobian and the gradient.

use humanoid_dynamics::Data;
use nalgebra::Const;
use num_dual::{HyperDual64, HyperDualSVec64};
use rayon::prelude::*;

use super::GaitNlp;
use super::kernel::{
    Curvature, DefectPart, Dur, Kernel, NodeShape, inverse_defect_rows, inverse_midpoint,
};
use super::robot::RobotModel;

/// Locals seeded per infinitesimal part of a hyper-dual pass (a tile of
/// the local Hessian is `HESSIAN_WIDTH × HESSIAN_WIDTH`).
pub const HESSIAN_WIDTH: usize = 6;

/// The hyper-dual scalar of the Hessian passes.
type HDual = HyperDualSVec64<HESSIAN_WIDTH, HESSIAN_WIDTH>;

/// Where one instance's local Hessian goes: its seeded locals and, per
/// pattern entry it touches, the local pairs summed there.
#[derive(Debug, Clone)]
pub(super) struct Scatter {
    /// Seeded local indices, the `Nonlinear` ones first.
    seeded: Vec<usize>,
    /// How many of `seeded` are `Nonlinear`.
    nonlinear: usize,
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

/// The seeded locals of an instance of `kernel` at `vars` (`reach`: the
/// locals its values can depend on), the `Nonlinear` ones first, then the
/// `Affine` ones ([`Kernel::curvature`]), and how many are `Nonlinear`.
pub(super) fn seeded_locals(
    r: &RobotModel,
    s: &NodeShape,
    kernel: &Kernel,
    reach: &[bool],
) -> (Vec<usize>, usize) {
    let curv = kernel.curvature(r, s, reach.len());
    let curv = &curv;
    let of = |c: Curvature| (0..reach.len()).filter(move |&j| reach[j] && curv[j] == c);
    let mut seeded: Vec<usize> = of(Curvature::Nonlinear).collect();
    let nonlinear = seeded.len();
    seeded.extend(of(Curvature::Affine));
    (seeded, nonlinear)
}

/// The locals a cost `kernel` (`nl` locals) can depend on: those it reads
/// directly when it reads no node dynamics, else all.
fn cost_reach(nlp: &GaitNlp, kernel: &Kernel, nl: usize) -> Vec<bool> {
    if kernel.dyn_nodes().is_empty() {
        kernel.direct_locals(&nlp.shape, nl)
    } else {
        vec![true; nl]
    }
}

/// The tiles `(a, b)`, `a ≤ b`, of `ns` seeded locals whose first
/// `nonlinear` are `Nonlinear`, without those of two `Affine` tiles (their
/// second derivatives are zero).
fn tiles_of(ns: usize, nonlinear: usize) -> Vec<(u32, u32)> {
    let t = ns.div_ceil(HESSIAN_WIDTH) as u32;
    let tn = nonlinear.div_ceil(HESSIAN_WIDTH) as u32;
    (0..tn).flat_map(|a| (a..t).map(move |b| (a, b))).collect()
}

impl Scatter {
    /// The scatter list over the `seeded` locals of an instance at `vars`,
    /// the first `nonlinear` of them `Nonlinear`: per ordered pair of
    /// seeded locals `(a, b)` with `vars[a] ≥ vars[b]`, not both `Affine`,
    /// the pattern entry it adds to.
    fn of(nlp: &GaitNlp, (seeded, nonlinear): (Vec<usize>, usize), vars: &[usize]) -> Self {
        let mut pairs = Vec::new();
        for (a, &la) in seeded.iter().enumerate() {
            for (b, &lb) in seeded.iter().enumerate() {
                let (i, j) = (vars[la], vars[lb]);
                if i < j || (a >= nonlinear && b >= nonlinear) {
                    continue;
                }
                let k = nlp
                    .hess
                    .binary_search(&(i, j))
                    .expect("the declared Hessian pattern holds every curved pair of locals");
                pairs.push((a as u32, b as u32, k as u32));
            }
        }
        let tiles = tiles_of(seeded.len(), nonlinear);
        Scatter {
            seeded,
            nonlinear,
            pairs,
            tiles,
        }
    }

    /// The instance's [`Local`] at the values `loc` of its locals and the
    /// row weights `weights`.
    fn local<'a>(&'a self, loc: &'a [f64], weights: &'a [f64]) -> Local<'a> {
        Local {
            loc,
            seeded: &self.seeded,
            nonlinear: self.nonlinear,
            tiles: &self.tiles,
            weights,
        }
    }
}

/// What one instance's local Hessian is taken over: the values of its
/// locals, its seeded locals (the first `nonlinear` of them `Nonlinear`),
/// the tiles of those and the weights of its rows.
#[derive(Clone, Copy)]
struct Local<'a> {
    loc: &'a [f64],
    seeded: &'a [usize],
    nonlinear: usize,
    tiles: &'a [(u32, u32)],
    weights: &'a [f64],
}

/// The local Hessian (`ns × ns`, row-major, `ns = seeded.len()`) of
/// `Σ_r w_r kernel_r(x_loc)` over the `seeded` locals (the first
/// `nonlinear` of them `Nonlinear`), by one hyper-dual pass per tile of
/// `tiles` (the others are left zero); a Hermite–Simpson inverse defect
/// through its midpoint ([`defect_hessian`]).
fn local_hessian(nlp: &GaitNlp, kernel: &Kernel, l: Local<'_>, data: &mut Data<HDual>) -> Vec<f64> {
    let (r, s) = (&nlp.robot, &nlp.shape);
    if let Kernel::InverseDefect {
        contacts,
        dur,
        frac,
        hs: true,
    } = kernel
    {
        return defect_hessian(nlp, (contacts, *dur, *frac), l, data);
    }
    let mut f = |x: &[HDual], out: &mut [HDual]| kernel.eval(r, s, data, x, out);
    tiled(&mut f, l.loc, l.seeded, l.tiles, l.weights, None)
}

/// The Hessian (`ns × ns`, row-major) of `Σ_r w_r f_r(x)` at `x` over the
/// `seeded` inputs, by one hyper-dual pass of `f` (`weights.len()` outputs)
/// per tile of `tiles`, the others left zero; with `jac`, also the
/// outputs' first derivatives in the seeded inputs of the tiles' first
/// blocks (`rows × ns`, row-major; zero for the others).
fn tiled(
    f: &mut dyn FnMut(&[HDual], &mut [HDual]),
    x: &[f64],
    seeded: &[usize],
    tiles: &[(u32, u32)],
    weights: &[f64],
    mut jac: Option<&mut Vec<f64>>,
) -> Vec<f64> {
    let ns = seeded.len();
    let rows = weights.len();
    let mut h = vec![0.0; ns * ns];
    if let Some(j) = jac.as_deref_mut() {
        *j = vec![0.0; rows * ns];
    }
    let base: Vec<HDual> = x.iter().map(|&v| HDual::from_re(v)).collect();
    let mut out = vec![HDual::from_re(0.0); rows];
    let tile = |t: usize| t * HESSIAN_WIDTH..((t + 1) * HESSIAN_WIDTH).min(ns);
    let w = Const::<HESSIAN_WIDTH>;
    let mut inp = base.clone();
    for &(ta, tb) in tiles {
        let (ta, tb) = (ta as usize, tb as usize);
        for (k, a) in tile(ta).enumerate() {
            inp[seeded[a]] = inp[seeded[a]].derivative1(k);
        }
        for (l, b) in tile(tb).enumerate() {
            inp[seeded[b]] = inp[seeded[b]].derivative2(l);
        }
        f(&inp, &mut out);
        // Only the seeded entries changed.
        for a in tile(ta).chain(tile(tb)) {
            inp[seeded[a]] = base[seeded[a]];
        }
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
        if let Some(j) = jac.as_deref_mut().filter(|_| ta == tb) {
            for (r, o) in out.iter().enumerate() {
                let e = o.eps1.unwrap_generic(w, nalgebra::U1);
                for (k, a) in tile(ta).enumerate() {
                    j[r * ns + a] = e[k];
                }
            }
        }
    }
    h
}

/// [`local_hessian`] of a Hermite–Simpson inverse defect `(contacts, dur,
/// frac)`: its `(q, v)` rows by tiles over the seeded locals, and its
/// midpoint dynamics `ID(m)` through its midpoint `m = [q_m; v_m; a_m;
/// f_m]` by the second-order chain rule `Jᵀ ∇²ID J + Σ_k g_k ∇²m_k`, with
/// `J = ∂m/∂x`, `g = ∂(wᵀ ID)/∂m`, so that the dynamics is differentiated
/// in the `nq + nv` midpoint states and the `nv + n_c` affine `(a_m,
/// f_m)` rather than in both knots: the midpoint state is a cheap
/// polynomial of the knots, and `τ_m` enters the rows with a constant
/// coefficient.
fn defect_hessian(
    nlp: &GaitNlp,
    (contacts, dur, frac): (&[usize], Dur, f64),
    l: Local<'_>,
    data: &mut Data<HDual>,
) -> Vec<f64> {
    let Local {
        loc,
        seeded,
        nonlinear,
        tiles,
        weights,
    } = l;
    let (r, s) = (&nlp.robot, &nlp.shape);
    let ns = seeded.len();
    let nqv = s.nq + s.nv;
    let params = (dur, frac, true);
    // The (q, v) rows.
    let mut states = |x: &[HDual], out: &mut [HDual]| {
        inverse_defect_rows(r, s, DefectPart::States, params, contacts, x, out)
    };
    let mut h = tiled(&mut states, loc, seeded, tiles, &weights[..nqv], None);
    // The midpoint dynamics in m = [q_m; v_m; a_m; f_m] (τ_m held).
    let mut m0 = inverse_midpoint(r, s, (dur, frac), loc);
    let n = s.per_node();
    let um: Vec<HDual> = s
        .tau()
        .map(|j| HDual::from_re((loc[j] + loc[n + j]) * 0.5))
        .collect();
    let mut m_locals: Vec<usize> = (s.mid()..s.mid() + s.nv).collect();
    for &f in contacts {
        let at = s.mid() + s.na + r.force_slot(f);
        m_locals.extend(at..at + r.feet[f].rows.len());
    }
    m0.extend(m_locals.iter().map(|&j| loc[j]));
    let nm = m0.len();
    let m_seeded: Vec<usize> = (0..nm).collect();
    let mut dynamics = |m: &[HDual], out: &mut [HDual]| {
        let vec = |a: usize, b: usize| nalgebra::DVector::from_column_slice(&m[a..b]);
        let (qm, vm) = (vec(0, s.nq), vec(s.nq, nqv));
        let (am, fm) = (vec(nqv, nqv + s.nv), vec(nqv + s.nv, nm));
        r.inverse_residual(data, &qm, &vm, &am, &um, &fm, contacts, out)
    };
    let mut jm = Vec::new();
    let w_id = &weights[nqv..];
    let hm = tiled(
        &mut dynamics,
        &m0,
        &m_seeded,
        &tiles_of(nm, nqv),
        w_id,
        Some(&mut jm),
    );
    // g over the midpoint states; Σ_k g_k ∇²m_k and J over the knots.
    let g: Vec<f64> = (0..nqv)
        .map(|k| (0..w_id.len()).map(|r| w_id[r] * jm[r * nm + k]).sum())
        .collect();
    let mut midpoint = |x: &[HDual], out: &mut [HDual]| {
        out.copy_from_slice(&inverse_midpoint(r, s, (dur, frac), x));
    };
    let mut jq = Vec::new();
    let hq = tiled(
        &mut midpoint,
        loc,
        &seeded[..nonlinear],
        &tiles_of(nonlinear, nonlinear),
        &g,
        Some(&mut jq),
    );
    // J (nm × ns): the midpoint states' rows from jq, a_m and f_m select
    // their locals.
    let mut jfull = nalgebra::DMatrix::<f64>::zeros(nm, ns);
    for k in 0..nqv {
        for a in 0..nonlinear {
            jfull[(k, a)] = jq[k * nonlinear + a];
        }
    }
    for (i, &j) in m_locals.iter().enumerate() {
        if let Some(a) = seeded.iter().position(|&l| l == j) {
            jfull[(nqv + i, a)] = 1.0;
        }
    }
    let hm = nalgebra::DMatrix::from_row_slice(nm, nm, &hm);
    let chained = jfull.transpose() * (hm * &jfull);
    for a in 0..ns {
        for b in 0..ns {
            h[a * ns + b] += chained[(a, b)];
        }
    }
    for a in 0..nonlinear {
        for b in 0..nonlinear {
            h[a * ns + b] += hq[a * nonlinear + b];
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
                .map(|i| {
                    let mut reach = vec![false; i.vars.len()];
                    for &j in &i.cols {
                        reach[j] = true;
                    }
                    let seeded = seeded_locals(&self.robot, &self.shape, &i.kernel, &reach);
                    Scatter::of(self, seeded, &i.vars)
                })
                .collect(),
            costs: self
                .costs
                .par_iter()
                .map(|c| {
                    let reach = cost_reach(self, &c.kernel, c.vars.len());
                    let seeded = seeded_locals(&self.robot, &self.shape, &c.kernel, &reach);
                    Scatter::of(self, seeded, &c.vars)
                })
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
                    Some(local_hessian(self, &inst.kernel, sc.local(&loc, w), data))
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
                    Some(local_hessian(self, &ci.kernel, sc.local(&loc, &w), data))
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
    /// every local seeded and no curvature assumed, summed into the same
    /// pattern by search. Returns the largest magnitude of a second
    /// derivative outside the declared pattern (zero when the pattern
    /// holds every nonzero). Slow: for tests.
    pub fn hessian_values_reference(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> f64 {
        let (r, s) = (&self.robot, &self.shape);
        let mut data = Data::<HyperDual64>::new(&r.model);
        values.fill(0.0);
        let hess = &self.hess;
        let mut outside = 0.0f64;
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
                    match hess.binary_search(&(vars[a], vars[b])) {
                        Ok(k) => values[k] += d,
                        Err(_) => outside = outside.max(d.abs()),
                    }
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
        outside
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
