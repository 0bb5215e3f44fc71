//! Node-local constraint and cost functions ("kernels").
//!
//! Every row of the NLP belongs to one kernel instance: a function of a
//! small, fixed list of variables (the variables of one or two grid nodes,
//! a phase duration, a foot placement). The Jacobian pattern of an instance
//! is dense over its rows × its variables, which is exactly the node-local
//! structure of the collocation NLP; values come from forward-mode dual
//! numbers (`num_dual::DualSVec64`, [`super::DUAL_WIDTH`] seeded local
//! variables or column groups per pass) run through the same generic code
//! that computes the values.

use humanoid_dynamics::Data;
use nalgebra::DVector;

use super::robot::{Real, RobotModel, c};
use crate::constraint::PathKernel;
use crate::cost::CostKernel;
use crate::ir::Expr;

/// How the local variables of an instance are laid out: `[node a][node b]
/// [extra...]` where a node is `[q (nq), v (nv), tau (nu)]` and, in the
/// inverse formulation, then `[a (na = nv), f (nf), a_m (na), f_m (nf)]`:
/// the accelerations, the contact forces of every foot (each foot at its
/// [`RobotModel::force_slot`]; fixed at zero for the feet not in contact),
/// and the midpoint acceleration and forces of the Hermite–Simpson
/// interval that starts at the node (`nm = na + nf`; fixed at zero at a
/// phase's last node, and absent with the trapezoidal scheme).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeShape {
    /// `nq`.
    pub nq: usize,
    /// `nv`.
    pub nv: usize,
    /// Actuated joints.
    pub nu: usize,
    /// Accelerations per node: `nv` in the inverse formulation, else 0.
    pub na: usize,
    /// Contact-force rows of all feet per node in the inverse
    /// formulation, else 0.
    pub nf: usize,
    /// The midpoint block `[a_m; f_m]`: `na + nf` in the inverse
    /// formulation with Hermite–Simpson, else 0.
    pub nm: usize,
}

impl NodeShape {
    /// Variables per node.
    pub fn per_node(&self) -> usize {
        self.nq + self.nv + self.nu + self.na + self.nf + self.nm
    }

    /// Whether the node carries its accelerations and forces (the inverse
    /// formulation).
    pub fn inverse(&self) -> bool {
        self.na > 0
    }

    /// The torques' offsets in a node.
    pub fn tau(&self) -> std::ops::Range<usize> {
        self.nq + self.nv..self.nq + self.nv + self.nu
    }

    /// Offset of the accelerations (inverse formulation).
    pub fn acc(&self) -> usize {
        self.nq + self.nv + self.nu
    }

    /// Offset of the force block (inverse formulation).
    pub fn force(&self) -> usize {
        self.acc() + self.na
    }

    /// Offset of the midpoint block `[a_m; f_m]` (inverse formulation with
    /// Hermite–Simpson).
    pub fn mid(&self) -> usize {
        self.force() + self.nf
    }
}

/// How the rows of a kernel instance curve in one of its locals
/// ([`Kernel::curvature`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Curvature {
    /// No second derivative with any local: not read, or read in terms
    /// with constant coefficients only.
    Flat,
    /// The rows are affine in all the `Affine` locals together (no second
    /// derivative between two of them), with coefficients that may
    /// depend on the `Nonlinear` ones.
    Affine,
    /// Any second derivative.
    Nonlinear,
}

/// A time value that is a constant or a variable (phase duration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dur {
    /// Fixed duration (s).
    Fixed(f64),
    /// The local variable at this index holds the duration.
    Var(usize),
}

impl Dur {
    pub(crate) fn get<T: Real>(&self, x: &[T]) -> T {
        match *self {
            Dur::Fixed(d) => c(d),
            Dur::Var(i) => x[i],
        }
    }
}

/// A foot target coordinate: a constant or a local variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// Constant (m).
    Const(f64),
    /// Local variable index.
    Var(usize),
}

/// What a kernel computes. Rows in the order documented per variant.
#[derive(Debug, Clone, PartialEq)]
pub enum Kernel {
    /// Hermite–Simpson defects of one interval (compressed form), rows
    /// `[q defect (nq); v defect (nv)]`. Locals: node k, node k+1, then the
    /// duration if variable. `h = T · frac`.
    Defect {
        /// Feet in contact.
        contacts: Vec<usize>,
        /// Phase duration.
        dur: Dur,
        /// The interval's share of the phase duration (`1 / intervals` on
        /// a uniform mesh).
        frac: f64,
    },
    /// The inverse-dynamics rows of one node (inverse formulation):
    /// `[RNEA(q, v, a) − Sᵀτ − J_cᵀ f (nv); J_c a + J̇_c v (n_c)]`
    /// ([`RobotModel::inverse_residual`]). Locals: the node.
    InverseDynamics {
        /// Feet in contact.
        contacts: Vec<usize>,
    },
    /// Collocation defects of one interval in the inverse formulation,
    /// from the knots' accelerations: Hermite–Simpson rows `[q defect
    /// (nq); v defect (nv); midpoint inverse dynamics (nv + n_c)]`, the
    /// midpoint `(q_m, v_m)` the Hermite interpolant's and `τ_m` the mean,
    /// the midpoint acceleration and forces variables of node k; or the
    /// trapezoidal rows `[q (nq); v (nv)]`. Locals: node k, node k+1, then
    /// the duration if variable.
    InverseDefect {
        /// Feet in contact.
        contacts: Vec<usize>,
        /// Phase duration.
        dur: Dur,
        /// The interval's share of the phase duration.
        frac: f64,
        /// Hermite–Simpson (else trapezoidal).
        hs: bool,
    },
    /// The inelastic impact after a phase's last node in the inverse
    /// formulation with Hermite–Simpson, whose midpoint block (no interval
    /// starts there) holds the post-impact velocity `v⁺` (the `a_m` slot)
    /// and the impulses `Λ` of `impact` (the `f_m` slots): rows
    /// [`RobotModel::impact_residual`]. Locals: the node.
    ImpactMap {
        /// Feet closed by the impact (and staying closed).
        impact: Vec<usize>,
    },
    /// Trapezoidal defects: `x_{k+1} − x_k − h/2 (f_k + f_{k+1})`.
    Trapezoid {
        /// Feet in contact.
        contacts: Vec<usize>,
        /// Phase duration.
        dur: Dur,
        /// The interval's share of the phase duration.
        frac: f64,
    },
    /// Event between node a (end of a phase) and node b (start of the
    /// next): rows `[q_b − q_a (nq); v_b − v⁺(q_a, v_a) (nv)]` with `v⁺` the
    /// impact map of `impact` (identity when empty).
    Continuity {
        /// Feet closed by the impact (and staying closed); empty: no impact.
        impact: Vec<usize>,
    },
    /// Periodicity between node a (end) and node b (start): rows
    /// `q_b[i] − s_i q_a[src_i]` for each `(i, src_i, s_i)` in `q_map`, then
    /// `v_b[i] − s_i v⁺_a[src_i]` for each entry of `v_map`.
    Periodic {
        /// Position rows.
        q_map: Vec<(usize, usize, f64)>,
        /// Velocity rows.
        v_map: Vec<(usize, usize, f64)>,
        /// Impact at the end (empty: none).
        impact: Vec<usize>,
    },
    /// Contact-force periodicity: forces of `foot_b` at node b (contact set
    /// `contacts_b`) equal the mirrored forces of `foot_a` at node a.
    /// Rows: the wrench components of foot b's contact rows. Locals: node
    /// a, node b.
    PeriodicForce {
        /// Contacts at node a.
        contacts_a: Vec<usize>,
        /// Foot at node a.
        foot_a: usize,
        /// Contacts at node b.
        contacts_b: Vec<usize>,
        /// Foot at node b.
        foot_b: usize,
        /// Sign per wrench component `[F_x F_y F_z T_x T_y T_z]`.
        signs: [f64; 6],
    },
    /// Foot position (and orientation rows for flat feet) at one node:
    /// rows `p − target` for the listed axes, then, if `flat`, the rotation
    /// entries `R[2][0]`, `R[2][1]` (sole level) and, if `yaw`, `R[1][0]`.
    FootPlace {
        /// Foot.
        foot: usize,
        /// `(axis, target)` pairs.
        axes: Vec<(usize, Target)>,
        /// Sole-level rows.
        flat: bool,
        /// Planar model: only the pitch row of a flat foot.
        planar: bool,
        /// Yaw row.
        yaw: bool,
    },
    /// A stance foot stays put between two consecutive nodes: rows
    /// `p(q_b) − p(q_a)` for x, z (planar) or x, y, z. Locals: node a, node
    /// b. Only in the kinematic relaxation of the infeasibility diagnosis
    /// ([`crate::lower::GaitNlp::kinematic`]); the NLP itself holds stance
    /// feet through the contact-constrained dynamics.
    StanceHold {
        /// Foot.
        foot: usize,
    },
    /// A path constraint's kernel (see [`crate::constraint`]).
    Path(PathKernel),
    /// Zero wrench of one foot: rows its contact forces (= 0).
    ZeroForce {
        /// Contacts at the node.
        contacts: Vec<usize>,
        /// Position of the foot in `contacts`.
        slot: usize,
    },
    /// `x² + y² + z² + w² − 1` of the floating base's quaternion `q[3..7]`
    /// of one node (one equality row).
    UnitQuaternion,
    /// Linear sum `Σ coef_i x_i` (period, duration-fraction and
    /// torque-periodicity rows).
    Linear {
        /// Coefficient per local variable.
        coef: Vec<f64>,
    },
    /// A cost instance: one term's share of the integral
    /// ([`crate::cost`]).
    Cost(CostKernel),
}

/// Splits a node's locals at offset `o` into `(q, v, tau)`.
pub(crate) fn node<T: Real>(s: &NodeShape, x: &[T], o: usize) -> (DVector<T>, DVector<T>, Vec<T>) {
    let q = DVector::from_column_slice(&x[o..o + s.nq]);
    let v = DVector::from_column_slice(&x[o + s.nq..o + s.nq + s.nv]);
    let t = s.tau();
    let tau = x[o + t.start..o + t.end].to_vec();
    (q, v, tau)
}

/// Evaluates a generic `Expr` (the IR's `eval` at any scalar).
pub fn eval_expr<T: Real>(e: &Expr, t: T, dur_self: Option<(usize, T)>, durations: &[f64]) -> T {
    let r = |x: &Expr| eval_expr(x, t, dur_self, durations);
    match e {
        Expr::Const(v) => c(*v),
        Expr::Time => t,
        Expr::Duration(p) => match dur_self {
            Some((i, d)) if i == p.0 => d,
            _ => c(durations.get(p.0).copied().unwrap_or(f64::NAN)),
        },
        Expr::Add(a, b) => r(a) + r(b),
        Expr::Sub(a, b) => r(a) - r(b),
        Expr::Mul(a, b) => r(a) * r(b),
        Expr::Div(a, b) => r(a) / r(b),
        Expr::Pow(a, b) => r(a).powf(r(b)),
        Expr::Neg(a) => -r(a),
        Expr::Sin(a) => r(a).sin(),
        Expr::Cos(a) => r(a).cos(),
        Expr::Sqrt(a) => r(a).sqrt(),
        Expr::Abs(a) => r(a).abs(),
    }
}

fn fill_nan<T: Real>(out: &mut [T]) {
    for o in out.iter_mut() {
        *o = c(f64::NAN);
    }
}

/// The stacked contact forces of `contacts` (as [`RobotModel::dynamics`]
/// returns them) from the force block at offset `o` of the locals `x`
/// (inverse formulation).
pub(crate) fn block_forces<T: Real>(
    r: &RobotModel,
    x: &[T],
    o: usize,
    contacts: &[usize],
) -> Vec<T> {
    let mut out = Vec::with_capacity(r.contact_rows(contacts));
    for &f in contacts {
        let at = o + r.force_slot(f);
        out.extend_from_slice(&x[at..at + r.feet[f].rows.len()]);
    }
    out
}

/// The node dynamics of one node's locals `x` ([`NodeShape::per_node`]
/// entries) with `contacts` held: `[q̈ (nv); f_c]` with the forces stacked
/// as [`RobotModel::dynamics`] returns them. The one switch point between
/// the formulations for every kernel that reads accelerations or forces:
/// in the forward formulation the contact-constrained dynamics of `[q; v;
/// τ]` (`None` when the contact problem is singular), in the inverse one
/// the node's own acceleration and force variables.
pub fn node_dynamics<T: Real>(
    r: &RobotModel,
    s: &NodeShape,
    data: &mut Data<T>,
    x: &[T],
    contacts: &[usize],
) -> Option<Vec<T>> {
    if s.inverse() {
        let mut out = x[s.acc()..s.acc() + s.nv].to_vec();
        out.extend(block_forces(r, x, s.force(), contacts));
        return Some(out);
    }
    let (q, v, tau) = node(s, x, 0);
    let (a, f) = r.dynamics(data, &q, &v, &tau, contacts)?;
    Some(a.iter().chain(f.iter()).copied().collect())
}

/// One collocation interval unpacked from a defect's locals `x` and its
/// node dynamics `ext` (see [`Kernel::dyn_nodes`]): the step `h`, both
/// knots' `(q, v, τ)`, their accelerations and their `q̇`.
struct Interval<T: Real> {
    h: T,
    k0: (DVector<T>, DVector<T>, Vec<T>),
    k1: (DVector<T>, DVector<T>, Vec<T>),
    a0: DVector<T>,
    a1: DVector<T>,
    qd0: DVector<T>,
    qd1: DVector<T>,
}

impl<T: Real> Interval<T> {
    fn new(
        r: &RobotModel,
        s: &NodeShape,
        dur: Dur,
        frac: f64,
        contacts: &[usize],
        x: &[T],
        ext: &[T],
    ) -> Self {
        let k0 = node(s, x, 0);
        let k1 = node(s, x, s.per_node());
        let o1 = s.nv + r.contact_rows(contacts);
        let qd0 = r.qdot(&k0.0, &k0.1);
        let qd1 = r.qdot(&k1.0, &k1.1);
        Self {
            h: dur.get(x) * c(frac),
            a0: DVector::from_column_slice(&ext[..s.nv]),
            a1: DVector::from_column_slice(&ext[o1..o1 + s.nv]),
            k0,
            k1,
            qd0,
            qd1,
        }
    }

    /// `[q_m; v_m; τ_m]` (see [`defect_mid`]).
    fn mid(&self) -> Vec<T> {
        let half: T = c(0.5);
        let eighth = self.h / c(8.0);
        let ((q0, v0, u0), (q1, v1, u1)) = (&self.k0, &self.k1);
        let qm = (q0 + q1) * half + (&self.qd0 - &self.qd1) * eighth;
        let vm = (v0 + v1) * half + (&self.a0 - &self.a1) * eighth;
        qm.iter()
            .chain(vm.iter())
            .copied()
            .chain(u0.iter().zip(u1).map(|(a, b)| (*a + *b) * half))
            .collect()
    }
}

/// Hermite–Simpson midpoint of an interval as one node's locals `[q_m; v_m;
/// τ_m]`: `q_m = (q_k + q_{k+1})/2 + h/8 (q̇_k − q̇_{k+1})`, `v_m = (v_k +
/// v_{k+1})/2 + h/8 (a_k − a_{k+1})`, `τ_m = (τ_k + τ_{k+1})/2`, from the
/// defect's locals `x` and its node dynamics `ext` (see
/// [`Kernel::dyn_nodes`]).
pub fn defect_mid<T: Real>(
    r: &RobotModel,
    s: &NodeShape,
    dur: Dur,
    frac: f64,
    contacts: &[usize],
    x: &[T],
    ext: &[T],
) -> Vec<T> {
    Interval::new(r, s, dur, frac, contacts, x, ext).mid()
}

/// Hermite–Simpson defect rows `[q_{k+1} − q_k − h/6 (q̇_k + 4 q̇_m +
/// q̇_{k+1}); v_{k+1} − v_k − h/6 (a_k + 4 a_m + a_{k+1})]` from the
/// locals `x`, the node dynamics `ext` and the midpoint acceleration `am`
/// (nv).
#[allow(clippy::too_many_arguments)]
pub fn defect_rows<T: Real>(
    r: &RobotModel,
    s: &NodeShape,
    dur: Dur,
    frac: f64,
    contacts: &[usize],
    x: &[T],
    ext: &[T],
    am: &[T],
    out: &mut [T],
) {
    let iv = Interval::new(r, s, dur, frac, contacts, x, ext);
    let mid = iv.mid();
    let (qm, vm, _) = node(s, &mid, 0);
    let qdm = r.qdot(&qm, &vm);
    let sixth = iv.h / c(6.0);
    let four: T = c(4.0);
    let ((q0, v0, _), (q1, v1, _)) = (&iv.k0, &iv.k1);
    for i in 0..s.nq {
        out[i] = q1[i] - q0[i] - sixth * (iv.qd0[i] + four * qdm[i] + iv.qd1[i]);
    }
    for i in 0..s.nv {
        out[s.nq + i] = v1[i] - v0[i] - sixth * (iv.a0[i] + four * am[i] + iv.a1[i]);
    }
}

/// The post-impact velocity variables of the node at offset 0 of `x`
/// ([`Kernel::ImpactMap`]) where the formulation has them (inverse with
/// Hermite–Simpson); `None` where `v⁺` is the impact map of `(q, v)`.
fn impact_variables<T: Real>(s: &NodeShape, x: &[T]) -> Option<DVector<T>> {
    (s.inverse() && s.nm > 0).then(|| DVector::from_column_slice(&x[s.mid()..s.mid() + s.nv]))
}

/// The impulses of `impact` from the variables of the node at offset 0 of
/// `x` ([`Kernel::ImpactMap`]), where the formulation has them.
pub(crate) fn impulse_variables<T: Real>(
    r: &RobotModel,
    s: &NodeShape,
    x: &[T],
    impact: &[usize],
) -> Option<DVector<T>> {
    (s.inverse() && s.nm > 0).then(|| DVector::from_vec(block_forces(r, x, s.mid() + s.na, impact)))
}

/// The Hermite–Simpson midpoint `(q_m, v_m)` of an inverse defect's
/// locals `x` (node k, node k+1, the duration if variable): `q_m = (q_k +
/// q_{k+1})/2 + h/8 (q̇_k − q̇_{k+1})`, `v_m = (v_k + v_{k+1})/2 + h/8
/// (a_k − a_{k+1})`, stacked.
pub(crate) fn inverse_midpoint<T: Real>(
    r: &RobotModel,
    s: &NodeShape,
    (dur, frac): (Dur, f64),
    x: &[T],
) -> Vec<T> {
    let mut out = vec![T::zero(); s.nq + s.nv];
    let part = DefectPart::Midpoint;
    inverse_defect_rows(r, s, part, (dur, frac, true), &[], x, &mut out);
    out
}

/// What [`inverse_defect_rows`] writes.
pub(crate) enum DefectPart<'a, T: Real> {
    /// Every row, the midpoint dynamics in this scratch space.
    All(&'a mut Data<T>),
    /// The `(q, v)` defect rows (`nq + nv`).
    States,
    /// `[q_m; v_m]` of a Hermite–Simpson defect ([`inverse_midpoint`]).
    Midpoint,
}

/// The rows of [`Kernel::InverseDefect`] at locals `x` into `out`, or the
/// `part` of them.
pub(crate) fn inverse_defect_rows<T: Real>(
    r: &RobotModel,
    s: &NodeShape,
    part: DefectPart<'_, T>,
    (dur, frac, hs): (Dur, f64, bool),
    contacts: &[usize],
    x: &[T],
    out: &mut [T],
) {
    let n = s.per_node();
    let half: T = c(0.5);
    let (q0, v0, u0) = node(s, x, 0);
    let (q1, v1, u1) = node(s, x, n);
    let a0 = DVector::from_column_slice(&x[s.acc()..s.acc() + s.nv]);
    let a1 = DVector::from_column_slice(&x[n + s.acc()..n + s.acc() + s.nv]);
    let h = dur.get(x) * c(frac);
    let qd0 = r.qdot(&q0, &v0);
    let qd1 = r.qdot(&q1, &v1);
    if !hs {
        for i in 0..s.nq {
            out[i] = q1[i] - q0[i] - h * half * (qd0[i] + qd1[i]);
        }
        for i in 0..s.nv {
            out[s.nq + i] = v1[i] - v0[i] - h * half * (a0[i] + a1[i]);
        }
        return;
    }
    let eighth = h / c(8.0);
    let qm = (&q0 + &q1) * half + (&qd0 - &qd1) * eighth;
    let vm = (&v0 + &v1) * half + (&a0 - &a1) * eighth;
    if let DefectPart::Midpoint = part {
        for (o, v) in out.iter_mut().zip(qm.iter().chain(vm.iter())) {
            *o = *v;
        }
        return;
    }
    let am = DVector::from_column_slice(&x[s.mid()..s.mid() + s.nv]);
    let qdm = r.qdot(&qm, &vm);
    let sixth = h / c(6.0);
    let four: T = c(4.0);
    for i in 0..s.nq {
        out[i] = q1[i] - q0[i] - sixth * (qd0[i] + four * qdm[i] + qd1[i]);
    }
    for i in 0..s.nv {
        out[s.nq + i] = v1[i] - v0[i] - sixth * (a0[i] + four * am[i] + a1[i]);
    }
    let DefectPart::All(data) = part else { return };
    let um: Vec<T> = u0.iter().zip(&u1).map(|(a, b)| (*a + *b) * half).collect();
    let fm = DVector::from_vec(block_forces(r, x, s.mid() + s.na, contacts));
    r.inverse_residual(
        data,
        &qm,
        &vm,
        &am,
        &um,
        &fm,
        contacts,
        &mut out[s.nq + s.nv..],
    );
}

impl Kernel {
    /// Number of rows.
    pub fn rows(&self, r: &RobotModel) -> usize {
        let planar = r.planar;
        match self {
            Kernel::Defect { .. } | Kernel::Trapezoid { .. } | Kernel::Continuity { .. } => {
                r.nq + r.nv
            }
            Kernel::InverseDynamics { contacts } => r.nv + r.contact_rows(contacts),
            Kernel::ImpactMap { impact } => r.nv + r.contact_rows(impact),
            Kernel::InverseDefect { contacts, hs, .. } => {
                r.nq + r.nv
                    + if *hs {
                        r.nv + r.contact_rows(contacts)
                    } else {
                        0
                    }
            }
            Kernel::Periodic { q_map, v_map, .. } => q_map.len() + v_map.len(),
            Kernel::PeriodicForce { foot_b, .. } => r.feet[*foot_b].rows.len(),
            Kernel::FootPlace {
                axes,
                flat,
                planar,
                yaw,
                ..
            } => {
                axes.len()
                    + match (*flat, *planar) {
                        (false, _) => 0,
                        (true, true) => 1,
                        (true, false) => 2,
                    }
                    + usize::from(*yaw)
            }
            Kernel::StanceHold { .. } => {
                if planar {
                    2
                } else {
                    3
                }
            }
            Kernel::Linear { .. } | Kernel::UnitQuaternion => 1,
            Kernel::Path(k) => k.rows(r),
            Kernel::ZeroForce { contacts, slot, .. } => r.feet[contacts[*slot]].rows.len(),
            Kernel::Cost(k) => k.rows(r),
        }
    }

    /// The locals the kernel reads directly (besides the node dynamics of
    /// [`Kernel::dyn_nodes`]), as a mask over the `locals` variables of the
    /// instance: the others enter only through the node dynamics, so their
    /// Jacobian columns come from the chain rule alone. For a kernel without
    /// node dynamics the others are not read at all (their Jacobian columns
    /// are zero), which saves the dual passes that would seed them: a
    /// kinematic row reads the node's `q`, not its `v`, torques or forces.
    pub fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        let mut m = vec![true; locals];
        let only = |m: &mut Vec<bool>, keep: std::ops::Range<usize>| {
            for (j, b) in m.iter_mut().enumerate() {
                *b = keep.contains(&j);
            }
        };
        match self {
            Kernel::ZeroForce { .. } | Kernel::PeriodicForce { .. } => only(&mut m, 0..0),
            Kernel::Path(k) => m = k.direct_locals(s, locals),
            // The node's q, then the target variables after it.
            Kernel::FootPlace { .. } => {
                only(&mut m, 0..s.nq);
                m[s.per_node().min(locals)..].fill(true);
            }
            // The q of both knots.
            Kernel::StanceHold { .. } => {
                only(&mut m, 0..s.nq);
                let n = s.per_node();
                m[n..(n + s.nq).min(locals)].fill(true);
            }
            Kernel::UnitQuaternion => only(&mut m, 3..7),
            Kernel::Cost(k) => m = k.direct_locals(s, locals),
            // The node without its midpoint block.
            Kernel::InverseDynamics { .. } => only(&mut m, 0..s.mid()),
            // q, v and the midpoint block.
            Kernel::ImpactMap { .. } => {
                for (j, b) in m.iter_mut().enumerate() {
                    *b = j < s.nq + s.nv || j >= s.mid();
                }
            }
            // Both knots' q, v, τ and a, node k's midpoint block and the
            // duration; not the knots' forces.
            Kernel::InverseDefect { .. } => {
                let n = s.per_node();
                for (j, b) in m.iter_mut().enumerate() {
                    *b = j < s.force()
                        || (s.mid()..n).contains(&j)
                        || (n..n + s.force()).contains(&j)
                        || j >= 2 * n;
                }
            }
            _ => {}
        }
        m
    }

    /// The locals whose Jacobian columns the NLP declares, as a mask over
    /// the `locals` variables of the instance: every one in the forward
    /// formulation (a node's dynamics depends on all of its variables); in
    /// the inverse one only those the kernel can reach, its direct locals
    /// and, through its node dynamics, the nodes' accelerations and the
    /// forces of their contacts, so that the fixed forces of the feet not
    /// in contact and the variables a row does not read take no entries.
    pub fn declared_columns(&self, r: &RobotModel, s: &NodeShape, locals: usize) -> Vec<bool> {
        if !s.inverse() {
            return vec![true; locals];
        }
        let n = s.per_node();
        let feet = |m: &mut [bool], o: usize, contacts: &[usize]| {
            for &f in contacts {
                let at = o + r.force_slot(f);
                m[at..at + r.feet[f].rows.len()].fill(true);
            }
        };
        let mut m = vec![false; locals];
        match self {
            Kernel::InverseDynamics { contacts } => {
                m[..s.force()].fill(true);
                feet(&mut m, s.force(), contacts);
            }
            Kernel::ImpactMap { impact } => {
                m[..s.nq + s.nv].fill(true);
                m[s.mid()..s.mid() + s.nv].fill(true);
                feet(&mut m, s.mid() + s.na, impact);
            }
            Kernel::InverseDefect { contacts, hs, .. } => {
                m[..s.force()].fill(true);
                m[n..n + s.force()].fill(true);
                if *hs {
                    m[s.mid()..s.mid() + s.nv].fill(true);
                    feet(&mut m, s.mid() + s.na, contacts);
                }
                m[2 * n..].fill(true);
            }
            _ => {
                m = self.direct_locals(s, locals);
                for (slot, contacts) in self.dyn_nodes() {
                    let o = slot * n;
                    m[o + s.acc()..o + s.acc() + s.nv].fill(true);
                    feet(&mut m, o + s.force(), contacts);
                }
            }
        }
        m
    }

    /// How the rows curve in each of the `locals` variables of the
    /// instance ([`Curvature`]): what the Hessian of the Lagrangian can
    /// hold between two of them. The exact Hessian seeds the `Nonlinear`
    /// and `Affine` locals and skips the pairs of two `Affine` ones, and
    /// the declared Hessian pattern holds the same pairs.
    ///
    /// In the forward formulation every local is `Nonlinear` (a node's
    /// dynamics depends on all of its variables). In the inverse one the
    /// rows are affine in the accelerations, the torques and the contact
    /// forces: the inverse-dynamics rows `RNEA(q, v, a) − Sᵀτ − J_c(q)ᵀ f`
    /// and `J_c(q) a + J̇_c(q, v) v` curve in `(q, v)`, with `a` and `f`
    /// affine and `τ` flat (a constant coefficient); a defect's rows curve
    /// in both knots' `q`, `v` and `a` (the midpoint state is
    /// `h/8 (a_k − a_{k+1})` off the chord) and the duration, with the
    /// midpoint's `a_m` and `f_m` affine; the impact rows `M(q)(v⁺ − v) −
    /// J_c(q)ᵀ Λ` and `J_c(q) v⁺` curve in `q` alone; the rows that read
    /// only forces, velocities or placements linearly (continuity and
    /// periodicity with the impact variables, zero and periodic forces,
    /// the linear rows) are flat. The other kernels curve in every local
    /// they read ([`Kernel::declared_columns`]), costs included.
    pub fn curvature(&self, r: &RobotModel, s: &NodeShape, locals: usize) -> Vec<Curvature> {
        use Curvature::{Affine, Flat, Nonlinear};
        if !s.inverse() {
            return vec![Nonlinear; locals];
        }
        let n = s.per_node();
        let mut m = vec![Flat; locals];
        let feet = |m: &mut [Curvature], o: usize, contacts: &[usize], c: Curvature| {
            for &f in contacts {
                let at = o + r.force_slot(f);
                m[at..at + r.feet[f].rows.len()].fill(c);
            }
        };
        match self {
            Kernel::InverseDynamics { contacts } => {
                m[..s.nq + s.nv].fill(Nonlinear);
                m[s.acc()..s.acc() + s.nv].fill(Affine);
                feet(&mut m, s.force(), contacts, Affine);
            }
            Kernel::InverseDefect { contacts, hs, .. } => {
                for o in [0, n] {
                    m[o..o + s.nq + s.nv].fill(Nonlinear);
                    m[o + s.acc()..o + s.acc() + s.nv].fill(Nonlinear);
                }
                if *hs {
                    m[s.mid()..s.mid() + s.nv].fill(Affine);
                    feet(&mut m, s.mid() + s.na, contacts, Affine);
                }
                m[2 * n..].fill(Nonlinear);
            }
            Kernel::ImpactMap { impact } => {
                m[..s.nq].fill(Nonlinear);
                m[s.nq..s.nq + s.nv].fill(Affine);
                m[s.mid()..s.mid() + s.nv].fill(Affine);
                feet(&mut m, s.mid() + s.na, impact, Affine);
            }
            // v⁺ is the impact variables or v: every row is linear.
            Kernel::Continuity { impact } | Kernel::Periodic { impact, .. }
                if impact.is_empty() || s.nm > 0 => {}
            Kernel::Continuity { .. } | Kernel::Periodic { .. } => {
                m[..s.nq + s.nv].fill(Nonlinear);
            }
            Kernel::PeriodicForce { .. } | Kernel::ZeroForce { .. } | Kernel::Linear { .. } => {}
            _ => {
                for (c, d) in m.iter_mut().zip(self.declared_columns(r, s, locals)) {
                    if d {
                        *c = Nonlinear;
                    }
                }
            }
        }
        m
    }

    /// The node dynamics the kernel reads: `(node slot, contacts)` with
    /// slot 0 the node at local offset 0 and slot 1 the one at offset
    /// `per_node`. Each is the contact-constrained dynamics
    /// [`node_dynamics`] of that node, `[q̈ (nv); f_c]`, concatenated in
    /// this order into the `ext` input of [`Kernel::eval_ext`].
    pub fn dyn_nodes(&self) -> Vec<(usize, &[usize])> {
        match self {
            Kernel::Defect { contacts, .. } | Kernel::Trapezoid { contacts, .. } => {
                vec![(0, contacts.as_slice()), (1, contacts.as_slice())]
            }
            Kernel::PeriodicForce {
                contacts_a,
                contacts_b,
                ..
            } => vec![(0, contacts_a.as_slice()), (1, contacts_b.as_slice())],
            Kernel::ZeroForce { contacts, .. } => vec![(0, contacts.as_slice())],
            Kernel::Path(k) => k.dyn_contacts().map(|c| vec![(0, c)]).unwrap_or_default(),
            Kernel::Cost(k) => k.dyn_contacts().map(|c| vec![(0, c)]).unwrap_or_default(),
            _ => Vec::new(),
        }
    }

    /// Evaluates the kernel at locals `x`, writing `rows()` values to `out`.
    /// Non-finite values mark a point outside the domain (singular contact
    /// problem). Runs the node dynamics of [`Kernel::dyn_nodes`] and then
    /// [`Kernel::eval_ext`].
    pub fn eval<T: Real>(
        &self,
        r: &RobotModel,
        s: &NodeShape,
        data: &mut Data<T>,
        x: &[T],
        out: &mut [T],
    ) {
        let mut ext = Vec::new();
        for (slot, contacts) in self.dyn_nodes() {
            let o = slot * s.per_node();
            match node_dynamics(r, s, data, &x[o..o + s.per_node()], contacts) {
                Some(d) => ext.extend(d),
                None => return fill_nan(out),
            }
        }
        self.eval_ext(r, s, data, x, &ext, out);
    }

    /// Evaluates the kernel at locals `x` given the node dynamics `ext` (the
    /// concatenated [`node_dynamics`] of [`Kernel::dyn_nodes`]), writing
    /// `rows()` values to `out`. The Hermite–Simpson defect still runs the
    /// dynamics at the interval's midpoint. `data` is scratch space.
    pub fn eval_ext<T: Real>(
        &self,
        r: &RobotModel,
        s: &NodeShape,
        data: &mut Data<T>,
        x: &[T],
        ext: &[T],
        out: &mut [T],
    ) {
        let n = s.per_node();
        let half: T = c(0.5);
        let nodes = self.dyn_nodes();
        // Accelerations and stacked forces of dynamics node `d`.
        let dyn_at = |d: usize| -> (DVector<T>, DVector<T>) {
            let mut o = 0;
            for (_, contacts) in &nodes[..d] {
                o += s.nv + r.contact_rows(contacts);
            }
            let nc = r.contact_rows(nodes[d].1);
            (
                DVector::from_column_slice(&ext[o..o + s.nv]),
                DVector::from_column_slice(&ext[o + s.nv..o + s.nv + nc]),
            )
        };
        // Wrench rows in units of the robot's weight (they are O(1), like
        // the other rows, instead of O(m g)).
        let wrench_at = |d: usize, contacts: &[usize], slot: usize| -> [T; 6] {
            let (_, f) = dyn_at(d);
            let scale: T = c(r.wrench_scale());
            r.wrenches(contacts, &f)[slot].map(|w| w * scale)
        };
        match self {
            Kernel::Defect {
                contacts,
                dur,
                frac,
            } => {
                let mid = defect_mid(r, s, *dur, *frac, contacts, x, ext);
                let (qm, vm, um) = node(s, &mid, 0);
                let Some((am, _)) = r.dynamics(data, &qm, &vm, &um, contacts) else {
                    return fill_nan(out);
                };
                defect_rows(r, s, *dur, *frac, contacts, x, ext, am.as_slice(), out);
            }
            Kernel::Trapezoid {
                contacts,
                dur,
                frac,
            } => {
                let _ = contacts;
                let h = dur.get(x) * c(*frac);
                let (q0, v0, _) = node(s, x, 0);
                let (q1, v1, _) = node(s, x, n);
                let (a0, _) = dyn_at(0);
                let (a1, _) = dyn_at(1);
                let qd0 = r.qdot(&q0, &v0);
                let qd1 = r.qdot(&q1, &v1);
                for i in 0..s.nq {
                    out[i] = q1[i] - q0[i] - h * half * (qd0[i] + qd1[i]);
                }
                for i in 0..s.nv {
                    out[s.nq + i] = v1[i] - v0[i] - h * half * (a0[i] + a1[i]);
                }
            }
            Kernel::Continuity { impact } => {
                let (qa, va, _) = node(s, x, 0);
                let (qb, vb, _) = node(s, x, n);
                let vp = if impact.is_empty() {
                    va
                } else if let Some(vp) = impact_variables(s, x) {
                    vp
                } else {
                    match r.impact(data, &qa, &va, impact).map(|i| i.v_plus) {
                        Some(v) => v,
                        None => return fill_nan(out),
                    }
                };
                for i in 0..s.nq {
                    out[i] = qb[i] - qa[i];
                }
                for i in 0..s.nv {
                    out[s.nq + i] = vb[i] - vp[i];
                }
            }
            Kernel::Periodic {
                q_map,
                v_map,
                impact,
            } => {
                let (qa, va, _) = node(s, x, 0);
                let (qb, vb, _) = node(s, x, n);
                let vp = if impact.is_empty() {
                    va
                } else if let Some(vp) = impact_variables(s, x) {
                    vp
                } else {
                    match r.impact(data, &qa, &va, impact).map(|i| i.v_plus) {
                        Some(v) => v,
                        None => return fill_nan(out),
                    }
                };
                let mut k = 0;
                for &(i, src, sign) in q_map {
                    out[k] = qb[i] - c::<T>(sign) * qa[src];
                    k += 1;
                }
                for &(i, src, sign) in v_map {
                    out[k] = vb[i] - c::<T>(sign) * vp[src];
                    k += 1;
                }
            }
            Kernel::PeriodicForce {
                contacts_a,
                foot_a,
                contacts_b,
                foot_b,
                signs,
            } => {
                let sa = contacts_a.iter().position(|f| f == foot_a).unwrap_or(0);
                let sb = contacts_b.iter().position(|f| f == foot_b).unwrap_or(0);
                let wa = wrench_at(0, contacts_a, sa);
                let wb = wrench_at(1, contacts_b, sb);
                for (k, &i) in r.feet[*foot_b].rows.iter().enumerate() {
                    out[k] = wb[i] - c::<T>(signs[i]) * wa[i];
                }
            }
            Kernel::FootPlace {
                foot,
                axes,
                flat,
                planar,
                yaw,
            } => {
                let (q, _, _) = node(s, x, 0);
                r.foot_kinematics(data, &q, *foot, None);
                let (p, rot) = r.foot_pose(data, *foot);
                let mut k = 0;
                for &(axis, t) in axes {
                    let target = match t {
                        Target::Const(v) => c(v),
                        Target::Var(i) => x[i],
                    };
                    out[k] = p[axis] - target;
                    k += 1;
                }
                if *flat {
                    out[k] = rot[(2, 0)];
                    k += 1;
                    if !*planar {
                        out[k] = rot[(2, 1)];
                        k += 1;
                    }
                }
                if *yaw {
                    out[k] = rot[(1, 0)];
                }
            }
            Kernel::StanceHold { foot } => {
                let (qa, _, _) = node(s, x, 0);
                r.foot_kinematics(data, &qa, *foot, None);
                let (pa, _) = r.foot_pose(data, *foot);
                let (qb, _, _) = node(s, x, n);
                r.foot_kinematics(data, &qb, *foot, None);
                let (pb, _) = r.foot_pose(data, *foot);
                let axes: &[usize] = if r.planar { &[0, 2] } else { &[0, 1, 2] };
                for (o, &a) in out.iter_mut().zip(axes) {
                    *o = pb[a] - pa[a];
                }
            }
            Kernel::Path(k) => k.eval(path_input(r, s, data, x, ext, &nodes), out),
            Kernel::Cost(k) => k.eval(path_input(r, s, data, x, ext, &nodes), out),
            Kernel::ZeroForce { contacts, slot } => {
                let w = wrench_at(0, contacts, *slot);
                for (k, &i) in r.feet[contacts[*slot]].rows.iter().enumerate() {
                    out[k] = w[i];
                }
            }
            Kernel::UnitQuaternion => {
                out[0] = x[3..7].iter().fold(-T::one(), |acc, &u| acc + u * u);
            }
            Kernel::InverseDynamics { contacts } => {
                let (q, v, tau) = node(s, x, 0);
                let a = DVector::from_column_slice(&x[s.acc()..s.acc() + s.nv]);
                let f = DVector::from_vec(block_forces(r, x, s.force(), contacts));
                r.inverse_residual(data, &q, &v, &a, &tau, &f, contacts, out);
            }
            Kernel::InverseDefect {
                contacts,
                dur,
                frac,
                hs,
            } => inverse_defect_rows(
                r,
                s,
                DefectPart::All(data),
                (*dur, *frac, *hs),
                contacts,
                x,
                out,
            ),
            Kernel::ImpactMap { impact } => {
                let (q, v, _) = node(s, x, 0);
                let vp = DVector::from_column_slice(&x[s.mid()..s.mid() + s.nv]);
                let imp = DVector::from_vec(block_forces(r, x, s.mid() + s.na, impact));
                r.impact_residual(data, &q, &v, &vp, &imp, impact, out);
            }
            Kernel::Linear { coef } => {
                out[0] = coef
                    .iter()
                    .zip(x)
                    .fold(T::zero(), |acc, (a, b)| acc + c::<T>(*a) * *b);
            }
        }
    }
}

/// The input of a path or cost kernel: its locals and the contact forces
/// of its one node dynamics, if it reads them.
fn path_input<'a, T: Real>(
    r: &'a RobotModel,
    s: &'a NodeShape,
    data: &'a mut Data<T>,
    x: &'a [T],
    ext: &'a [T],
    nodes: &[(usize, &[usize])],
) -> crate::constraint::KernelInput<'a, T> {
    let forces = match nodes.first() {
        Some(&(_, contacts)) => &ext[s.nv..s.nv + r.contact_rows(contacts)],
        None => &ext[..0],
    };
    crate::constraint::KernelInput {
        r,
        s,
        data,
        x,
        forces,
    }
}
