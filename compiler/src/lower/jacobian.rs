//! The constraint Jacobian by forward-mode dual numbers, with the node
//! dynamics shared between the kernels of a node.
//!
//! Every instance that reads node dynamics (`[q̈; f_c]` of a node, through
//! [`Kernel::dyn_nodes`]) is differentiated in its locals and in those
//! values, and the result is chained with the node dynamics' own Jacobian,
//! evaluated once per node per evaluation: the dynamics is the expensive
//! part, and the kernels of a node (defects, cones, CoP rows, wrenches)
//! would otherwise each differentiate it again. A Hermite–Simpson defect
//! chains its midpoint dynamics as well. The other instances read only
//! their direct locals and seed nothing else.
//!
//! Each dual pass seeds [`DUAL_WIDTH`] directions. An instance that reads
//! node dynamics seeds one direction per column group ([`Compression`],
//! Curtis–Powell–Reid) instead of one per input: its inputs reach few of
//! its rows, so inputs that reach no common row share a direction. The
//! groups are found once, at the first Jacobian evaluation, from the
//! pattern at a pseudo-random point; the kernels have no branch on their
//! inputs' values, so the pattern does not depend on the point.
//!
//! The unshared evaluation ([`GaitNlp::jacobian_values_unshared`]), every
//! kernel through its own dynamics with every local seeded, is the
//! reference the shared one is tested against.

use humanoid_dynamics::Data;
use nalgebra::{Const, DMatrix, U1};
use num_dual::DualSVec64;
use rayon::prelude::*;

use super::kernel::{self, Kernel, NodeShape, defect_mid, defect_rows};
use super::robot::{DerivativeBuffers, RobotModel};
use super::{GaitNlp, Instance};

/// Local variables seeded per forward-mode pass.
pub const DUAL_WIDTH: usize = 8;

/// The dual scalar of the Jacobian passes.
type Dual = DualSVec64<DUAL_WIDTH>;

/// Scratch space one Jacobian evaluation reuses from instance to instance.
struct Scratch {
    /// Kinematics and dynamics at dual scalars.
    dual: Data<Dual>,
    /// Node dynamics derivatives, per contact set.
    derivatives: DerivativeBuffers,
}

/// The two dual passes of `kernel` when it is a Hermite–Simpson defect
/// (`None` for any other kernel), with `nl` locals and `ne` node-dynamics
/// values: the defect's contacts, the midpoint `[q_m; v_m; τ_m]` of
/// `[locals; node dynamics]`, and the defect rows of `[locals; node
/// dynamics; midpoint acceleration]`.
#[allow(clippy::type_complexity)] // two unnameable closure types
fn defect_passes<'a>(
    r: &'a RobotModel,
    s: &'a NodeShape,
    kernel: &'a Kernel,
    nl: usize,
    ne: usize,
) -> Option<(
    &'a [usize],
    impl Fn(&[Dual], &mut [Dual]) + 'a,
    impl Fn(&[Dual], &mut [Dual]) + 'a,
)> {
    let Kernel::Defect {
        contacts,
        dur,
        frac,
    } = kernel
    else {
        return None;
    };
    let (dur, frac) = (*dur, *frac);
    let mid = move |inp: &[Dual], out: &mut [Dual]| {
        out.copy_from_slice(&defect_mid(
            r,
            s,
            dur,
            frac,
            contacts,
            &inp[..nl],
            &inp[nl..],
        ))
    };
    let rows = move |inp: &[Dual], out: &mut [Dual]| {
        defect_rows(
            r,
            s,
            dur,
            frac,
            contacts,
            &inp[..nl],
            &inp[nl..nl + ne],
            &inp[nl + ne..],
            out,
        )
    };
    Some((contacts, mid, rows))
}

/// The seeded inputs of the (first) dual pass of an instance that reads
/// node dynamics, from its `nl` locals and the lengths of its node
/// dynamics (`[q̈; f_c]` per node), for the Jacobian and its column groups
/// alike. A kernel other than the defect: its direct locals and all node
/// dynamics. A Hermite–Simpson defect: the midpoint's q and v and the
/// defect rows read both knots' q and v, the duration (a local after the
/// knots) and the knots' accelerations; the torques enter the midpoint
/// linearly (set by the caller) and the defect rows not at all, the forces
/// neither.
fn chained_seed(kernel: &Kernel, s: &NodeShape, nl: usize, dyn_lens: &[usize]) -> Vec<bool> {
    let n = nl + dyn_lens.iter().sum::<usize>();
    if !matches!(kernel, Kernel::Defect { .. }) {
        let mut seed = kernel.direct_locals(s, nl);
        seed.resize(n, true);
        return seed;
    }
    let per = s.per_node();
    let mut seed = vec![true; n];
    for k in 0..2 {
        seed[k * per + s.nq + s.nv..(k + 1) * per].fill(false);
    }
    let mut o = nl;
    for &len in dyn_lens {
        seed[o + s.nv..o + len].fill(false);
        o += len;
    }
    seed
}

/// Column groups for compressed forward mode (Curtis–Powell–Reid): the
/// seeded inputs of a function partitioned so that no two inputs of a
/// group reach a common output, so one dual direction per group gives all
/// their columns.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Compression {
    /// The groups, each a list of inputs.
    groups: Vec<Vec<usize>>,
    /// Per input, the outputs it reaches.
    reach: Vec<Vec<usize>>,
}

impl Compression {
    /// The groups of `f` (`rows` outputs) over its `seed`ed inputs, from the
    /// Jacobian's nonzeros at a point of `n` pseudo-random inputs in
    /// (0.2, 0.8). The pattern must not depend on the point: `f` has no
    /// branch on its inputs' values (an exact zero at a random point has
    /// probability zero otherwise).
    fn of(n: usize, seed: &[bool], rows: usize, f: impl FnMut(&[Dual], &mut [Dual])) -> Self {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let x: Vec<f64> = (0..n)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                0.2 + 0.6 * ((state >> 11) as f64 / (1u64 << 53) as f64)
            })
            .collect();
        let (_, jac) = dual_jac_masked(&x, seed, rows, f);
        let reach: Vec<Vec<usize>> = (0..n)
            .map(|j| (0..rows).filter(|&r| jac[(r, j)] != 0.0).collect())
            .collect();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut used: Vec<Vec<bool>> = Vec::new();
        for j in (0..n).filter(|&j| seed[j]) {
            let g = match (0..groups.len()).find(|&g| reach[j].iter().all(|&r| !used[g][r])) {
                Some(g) => g,
                None => {
                    groups.push(Vec::new());
                    used.push(vec![false; rows]);
                    groups.len() - 1
                }
            };
            groups[g].push(j);
            for &r in &reach[j] {
                used[g][r] = true;
            }
        }
        Compression { groups, reach }
    }
}

/// [`dual_jac_masked`], or with `comp` the same Jacobian from one dual
/// direction per column group of `comp` (which must be of `f` and `seed`).
fn dual_jac(
    x: &[f64],
    seed: &[bool],
    comp: Option<&Compression>,
    rows: usize,
    mut f: impl FnMut(&[Dual], &mut [Dual]),
) -> (Vec<f64>, DMatrix<f64>) {
    let Some(comp) = comp.filter(|c| c.reach.len() == x.len() && !c.groups.is_empty()) else {
        return dual_jac_masked(x, seed, rows, f);
    };
    debug_assert!(
        comp.groups.iter().map(Vec::len).sum::<usize>() == seed.iter().filter(|&&b| b).count()
            && comp.groups.iter().flatten().all(|&j| seed[j]),
        "column groups of another seed"
    );
    let base: Vec<Dual> = x.iter().map(|&v| Dual::from_re(v)).collect();
    let mut out = vec![Dual::from_re(0.0); rows];
    let mut jac = DMatrix::zeros(rows, x.len());
    let mut val = vec![0.0; rows];
    for chunk in comp.groups.chunks(DUAL_WIDTH) {
        let mut loc = base.clone();
        for (k, g) in chunk.iter().enumerate() {
            for &j in g {
                loc[j] = loc[j].derivative(k);
            }
        }
        f(&loc, &mut out);
        for (r, o) in out.iter().enumerate() {
            val[r] = o.re;
        }
        for (k, g) in chunk.iter().enumerate() {
            for &j in g {
                for &r in &comp.reach[j] {
                    jac[(r, j)] = out[r].eps.unwrap_generic(Const::<DUAL_WIDTH>, U1)[k];
                }
            }
        }
    }
    (val, jac)
}

/// Values and Jacobian (`rows × x.len()`) of `f` at `x` by forward-mode
/// duals, [`DUAL_WIDTH`] inputs per pass, seeding only the inputs with
/// `seed[j]` set; the other columns of the Jacobian are zero.
fn dual_jac_masked(
    x: &[f64],
    seed: &[bool],
    rows: usize,
    mut f: impl FnMut(&[Dual], &mut [Dual]),
) -> (Vec<f64>, DMatrix<f64>) {
    let base: Vec<Dual> = x.iter().map(|&v| Dual::from_re(v)).collect();
    let seeded: Vec<usize> = (0..x.len()).filter(|&j| seed[j]).collect();
    let mut out = vec![Dual::from_re(0.0); rows];
    let mut jac = DMatrix::zeros(rows, x.len());
    let mut val = vec![0.0; rows];
    for chunk in seeded.chunks(DUAL_WIDTH) {
        let mut loc = base.clone();
        for (k, &j) in chunk.iter().enumerate() {
            loc[j] = loc[j].derivative(k);
        }
        f(&loc, &mut out);
        for (r, o) in out.iter().enumerate() {
            val[r] = o.re;
            let eps = o.eps.unwrap_generic(Const::<DUAL_WIDTH>, U1);
            for (k, &j) in chunk.iter().enumerate() {
                jac[(r, j)] = eps[k];
            }
        }
    }
    (val, jac)
}

impl GaitNlp {
    /// The constraint Jacobian values by forward-mode duals through each
    /// kernel's own dynamics (no sharing between the kernels of a node): the
    /// reference the shared evaluation of
    /// [`Nlp::jacobian_values`](humanoid_nlp::Nlp::jacobian_values) is tested
    /// against.
    pub fn jacobian_values_unshared(&self, x: &[f64], values: &mut [f64]) {
        let mut data = Data::new(&self.robot.model);
        for inst in &self.instances {
            let nc = inst.cols.len();
            let mut pos = vec![None; inst.vars.len()];
            for (k, &j) in inst.cols.iter().enumerate() {
                pos[j] = Some(k);
            }
            self.dual_jacobian(
                &inst.kernel,
                &inst.vars,
                x,
                false,
                &mut data,
                |r, j, d| match pos[j] {
                    Some(k) => values[inst.jac + r * nc + k] = d,
                    None => debug_assert!(d == 0.0, "an undeclared Jacobian column is not zero"),
                },
            );
        }
    }

    /// The constraint Jacobian values with the node dynamics shared between
    /// the kernels of a node ([`Nlp::jacobian_values`](humanoid_nlp::Nlp::jacobian_values)).
    pub(super) fn jacobian_values_shared(&self, x: &[f64], values: &mut [f64]) {
        let per_node = self.shape.per_node();
        let new_scratch = || Scratch {
            dual: Data::new(&self.robot.model),
            derivatives: DerivativeBuffers::default(),
        };
        let cache: Vec<Option<(Vec<f64>, DMatrix<f64>)>> = self
            .dyn_nodes
            .par_iter()
            .map_init(DerivativeBuffers::default, |bufs, (s, contacts)| {
                self.node_dynamics_jacobian(bufs, &x[*s..s + per_node], contacts)
            })
            .collect();
        let comps = match self.compressions.get() {
            Some(c) => Some(c),
            None => self
                .compressions_of(&cache)
                .map(|c| self.compressions.get_or_init(|| c)),
        };
        // Each instance's block is its own slice of `values`, in order.
        let mut blocks = Vec::with_capacity(self.instances.len());
        let mut rest = values;
        for inst in &self.instances {
            let len = inst.kernel.rows(&self.robot) * inst.cols.len();
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
            blocks.push(head);
            rest = tail;
        }
        self.instances
            .par_iter()
            .zip(blocks)
            .enumerate()
            .for_each_init(new_scratch, |scratch, (i, (inst, out))| {
                let rows = inst.kernel.rows(&self.robot);
                let nc = inst.cols.len();
                if inst.dyn_ids.is_empty() {
                    let mut pos = vec![usize::MAX; inst.vars.len()];
                    for (k, &j) in inst.cols.iter().enumerate() {
                        pos[j] = k;
                    }
                    self.dual_jacobian(
                        &inst.kernel,
                        &inst.vars,
                        x,
                        true,
                        &mut scratch.dual,
                        |r, j, d| {
                            if pos[j] != usize::MAX {
                                out[r * nc + pos[j]] = d;
                            }
                        },
                    );
                    return;
                }
                let comp = comps.map_or(&[][..], |c| &c[i][..]);
                match self.chained_jacobian(inst, x, &cache, scratch, comp) {
                    Some(jac) => {
                        for r in 0..rows {
                            for (k, &j) in inst.cols.iter().enumerate() {
                                out[r * nc + k] = jac[(r, j)];
                            }
                        }
                    }
                    None => out.fill(f64::NAN),
                }
            });
    }

    /// The node dynamics `[q̈; f_c]` of one node's locals `x_node` and its
    /// Jacobian `(nv + n_c) × per_node`; `None` when singular. In the
    /// inverse formulation the node's own acceleration and force
    /// variables, whose Jacobian selects them.
    fn node_dynamics_jacobian(
        &self,
        bufs: &mut DerivativeBuffers,
        x_node: &[f64],
        contacts: &[usize],
    ) -> Option<(Vec<f64>, DMatrix<f64>)> {
        let s = &self.shape;
        if s.inverse() {
            let r = &self.robot;
            let mut cols: Vec<usize> = (s.acc()..s.acc() + s.nv).collect();
            for &f in contacts {
                let at = s.force() + r.force_slot(f);
                cols.extend(at..at + r.feet[f].rows.len());
            }
            let mut jac = DMatrix::zeros(cols.len(), s.per_node());
            for (i, &j) in cols.iter().enumerate() {
                jac[(i, j)] = 1.0;
            }
            return Some((cols.iter().map(|&j| x_node[j]).collect(), jac));
        }
        let (q, v, tau) = kernel::node(s, x_node, 0);
        self.robot.dynamics_jacobian(bufs, &q, &v, &tau, contacts)
    }

    /// The column groups ([`Compression`]) of the dual passes of every
    /// instance that reads node dynamics, with the node dynamics' lengths
    /// from `cache` (`None` when a node's dynamics is missing there). A
    /// defect's inputs reach few of its rows (a joint's knots only that
    /// joint's rows, the base's only the base's), so its seeded inputs
    /// share few directions. The other kernels read a few of their node
    /// dynamics' values (a friction cone one foot's force, not the
    /// accelerations), so the values they do not read take no direction of
    /// their own.
    fn compressions_of(
        &self,
        cache: &[Option<(Vec<f64>, DMatrix<f64>)>],
    ) -> Option<Vec<Vec<Compression>>> {
        let (r, s) = (&self.robot, &self.shape);
        let mut data = Data::<Dual>::new(&r.model);
        self.instances
            .iter()
            .map(|inst| {
                if inst.dyn_ids.is_empty() {
                    return Some(Vec::new());
                }
                let nl = inst.vars.len();
                let lens = inst
                    .dyn_ids
                    .iter()
                    .map(|&d| cache[d].as_ref().map(|(v, _)| v.len()))
                    .collect::<Option<Vec<usize>>>()?;
                let ne: usize = lens.iter().sum();
                let mut seed = chained_seed(&inst.kernel, s, nl, &lens);
                let Some((_, mid_pass, rows_pass)) = defect_passes(r, s, &inst.kernel, nl, ne)
                else {
                    let rows = inst.kernel.rows(r);
                    return Some(vec![Compression::of(nl + ne, &seed, rows, |inp, out| {
                        inst.kernel
                            .eval_ext(r, s, &mut data, &inp[..nl], &inp[nl..], out)
                    })]);
                };
                let mid = Compression::of(nl + ne, &seed, s.per_node(), mid_pass);
                seed.resize(nl + ne + s.nv, true);
                let rows = Compression::of(nl + ne + s.nv, &seed, inst.kernel.rows(r), rows_pass);
                Some(vec![mid, rows])
            })
            .collect()
    }

    /// Jacobian (rows × locals) of an instance that reads node dynamics:
    /// the kernel differentiated in its locals and in the shared node
    /// dynamics `ext`, chained with the cached `d ext / d locals`; the
    /// Hermite–Simpson defect also chains its midpoint dynamics.
    fn chained_jacobian(
        &self,
        inst: &Instance,
        x: &[f64],
        cache: &[Option<(Vec<f64>, DMatrix<f64>)>],
        scratch: &mut Scratch,
        comp: &[Compression],
    ) -> Option<DMatrix<f64>> {
        let (r, s) = (&self.robot, &self.shape);
        let nl = inst.vars.len();
        let rows = inst.kernel.rows(r);
        let mut input: Vec<f64> = inst.vars.iter().map(|&v| x[v]).collect();
        let mut spans = Vec::new();
        for &d in &inst.dyn_ids {
            let (val, jac) = cache[d].as_ref()?;
            spans.push((input.len(), jac));
            input.extend_from_slice(val);
        }
        let ne = input.len() - nl;
        let slots: Vec<usize> = inst.kernel.dyn_nodes().iter().map(|d| d.0).collect();
        // d(outputs)/d(locals) from d(outputs)/d(locals, ext).
        let chain = |full: &DMatrix<f64>| -> DMatrix<f64> {
            let mut j = full.columns(0, nl).into_owned();
            for ((o, jd), &slot) in spans.iter().zip(&slots) {
                let c0 = slot * s.per_node();
                let part = full.columns(*o, jd.nrows()) * *jd;
                let mut cols = j.columns_mut(c0, s.per_node());
                cols += part;
            }
            j
        };
        let lens: Vec<usize> = spans.iter().map(|(_, jd)| jd.nrows()).collect();
        let mut seed = chained_seed(&inst.kernel, s, nl, &lens);
        let Some((contacts, mid_pass, rows_pass)) = defect_passes(r, s, &inst.kernel, nl, ne)
        else {
            let data = &mut scratch.dual;
            let (_, full) = dual_jac(&input, &seed, comp.first(), rows, |inp, out| {
                inst.kernel
                    .eval_ext(r, s, data, &inp[..nl], &inp[nl..], out)
            });
            return Some(chain(&full));
        };
        // The torques enter the midpoint linearly (set below).
        let per = s.per_node();
        let (mid, mut jmid_full) = dual_jac(&input, &seed, comp.first(), per, mid_pass);
        // τ_m = (τ_k + τ_{k+1}) / 2.
        for i in s.nq + s.nv..per {
            jmid_full[(i, i)] = 0.5;
            jmid_full[(i, per + i)] = 0.5;
        }
        let jmid = chain(&jmid_full);
        let (am, jfd) = self.node_dynamics_jacobian(&mut scratch.derivatives, &mid, contacts)?;
        let jam = jfd.rows(0, s.nv) * jmid;
        input.extend_from_slice(&am[..s.nv]);
        seed.resize(input.len(), true);
        let (_, full) = dual_jac(&input, &seed, comp.get(1), rows, rows_pass);
        let mut j = chain(&full.columns(0, nl + ne).into_owned());
        j += full.columns(nl + ne, s.nv) * jam;
        Some(j)
    }

    /// Evaluates one instance's Jacobian by forward-mode duals, seeding
    /// [`DUAL_WIDTH`] local variables per pass: calls `put(row_in_instance,
    /// local_var, value)`. `masked`: a kernel without node dynamics seeds
    /// only its [`Kernel::direct_locals`] and puts zeros for the others (the
    /// unmasked passes are the reference [`GaitNlp::jacobian_values_unshared`]
    /// checks that against).
    pub(super) fn dual_jacobian(
        &self,
        kernel: &Kernel,
        vars: &[usize],
        x: &[f64],
        masked: bool,
        data: &mut Data<Dual>,
        mut put: impl FnMut(usize, usize, f64),
    ) {
        let rows = kernel.rows(&self.robot);
        let loc: Vec<f64> = vars.iter().map(|&v| x[v]).collect();
        // Without node dynamics a kernel reads only its direct locals: the
        // other columns are zero and need no pass.
        let seed = if masked && kernel.dyn_nodes().is_empty() {
            kernel.direct_locals(&self.shape, vars.len())
        } else {
            vec![true; vars.len()]
        };
        let (_, jac) = dual_jac_masked(&loc, &seed, rows, |inp, out| {
            kernel.eval(&self.robot, &self.shape, data, inp, out)
        });
        for r in 0..rows {
            for j in 0..vars.len() {
                put(r, j, jac[(r, j)]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `[x0 x1; x2²; x3 + x0; x4]`, with x4 not seeded.
    fn f(x: &[Dual], out: &mut [Dual]) {
        out[0] = x[0] * x[1];
        out[1] = x[2] * x[2];
        out[2] = x[3] + x[0];
        out[3] = x[4];
    }

    #[test]
    fn inputs_that_reach_no_common_output_share_a_direction() {
        let seed = [true, true, true, true, false];
        let c = Compression::of(5, &seed, 4, f);
        // x0 reaches rows 0 and 2, so x1 (row 0) and x3 (row 2) cannot join
        // it; x2 (row 1) can, and x3 can join x1.
        assert_eq!(c.groups, vec![vec![0, 2], vec![1, 3]]);
        assert_eq!(c.reach[0], vec![0, 2]);
        assert!(c.reach[4].is_empty(), "an unseeded input reaches nothing");
        let x = [1.5, -2.0, 0.25, 3.0, 7.0];
        let (v0, j0) = dual_jac_masked(&x, &seed, 4, f);
        let (v1, j1) = dual_jac(&x, &seed, Some(&c), 4, f);
        assert_eq!(v0, v1);
        assert_eq!(j0, j1);
        assert_eq!(j1[(0, 1)], 1.5);
        assert_eq!(j1[(1, 2)], 0.5);
        assert_eq!(j1[(3, 4)], 0.0);
    }
}
