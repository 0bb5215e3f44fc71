//! Derivatives of the algorithms by forward-mode automatic differentiation.
//!
//! Every algorithm of the crate is generic over `T: RealField + Copy`, so
//! running it at the vector dual scalar `DualSVec64<W>` (num-dual) carries
//! `W` directional derivatives alongside the value. The inputs are seeded
//! `W` at a time ("chunks"): for `n` inputs the algorithm runs `ceil(n / W)`
//! times and each run fills `W` columns of the Jacobian, exact to round-off
//! (no step size).
//!
//! # Tangent-space configuration derivatives
//!
//! A floating root's quaternion lives on a manifold, so derivatives with
//! respect to `q` are taken along the velocity space: column `k` of `d_dq`
//! is `d f(q (+) eps e_k) / d eps` at `eps = 0`, with `(+)` the model's
//! [`Model::integrate`] (`nv` columns, the convention of Pinocchio's
//! derivative algorithms). For joints without a root this is `df/dq`.
//!
//! # What is differentiated
//!
//! | function | value | inputs |
//! |---|---|---|
//! | [`fk_point_derivatives`] | world point `p_WP` (3) | `q` |
//! | [`rnea_derivatives`] | `tau = ID(q, v, a)` (nv) | `q, v, a` (`d_du = M`) |
//! | [`aba_derivatives`] | `qdd = FD(q, v, tau)` (nv) | `q, v, tau` (`d_du = M^-1`) |
//! | [`aba_wrench_derivatives`] | `qdd = FD(q, v, tau + J^T f)` | `q, v, tau, f` |
//! | [`contact_dynamics_derivatives`] | `qdd`, contact forces | `q, v, tau` |
//! | [`impact_derivatives`] | `v+`, impulses | `q, v-` |
//!
//! Frames and orderings of the values are those of the underlying
//! functions; Jacobians are dense `DMatrix<f64>` (rows: value, columns:
//! input).

use nalgebra::{DMatrix, DVector, Vector3};
use num_dual::DualSVec64;
use std::convert::Infallible;

use crate::contact::{Contact, ContactError, constrained_dynamics, contact_jacobian};
use crate::impact::impact;
use crate::jacobian::point_position;
use crate::kinematics::{forward_kinematics, link_poses};
use crate::model::{Data, LinkId, Model};

/// Number of directions carried per pass.
pub const CHUNK: usize = 8;

/// The dual scalar used here: value and [`CHUNK`] directional derivatives.
pub type Dual = DualSVec64<CHUNK>;

/// A value and its Jacobians with respect to `q` (tangent, nv columns), `v`
/// (nv) and a third input `u` (`tau`, `a` or, for impacts, unused: zero
/// columns).
#[derive(Debug, Clone, PartialEq)]
pub struct Derivatives {
    /// The value at the given point.
    pub value: DVector<f64>,
    /// `d value / d q` (tangent space, see module docs).
    pub d_dq: DMatrix<f64>,
    /// `d value / d v`.
    pub d_dv: DMatrix<f64>,
    /// `d value / d u` (`tau` or `a`).
    pub d_du: DMatrix<f64>,
}

impl Derivatives {
    /// The three Jacobians, in `q`, `v` and `u`.
    pub fn jacobians(&self) -> [&DMatrix<f64>; 3] {
        [&self.d_dq, &self.d_dv, &self.d_du]
    }
}

fn seed(re: f64, k: Option<usize>) -> Dual {
    match k {
        Some(i) => Dual::from_re(re).derivative(i),
        None => Dual::from_re(re),
    }
}

fn value_of(x: &Dual) -> f64 {
    x.re
}

fn eps_of(x: &Dual, i: usize) -> f64 {
    match &x.eps.0 {
        Some(m) => m[i],
        None => 0.0,
    }
}

/// Runs `f` on the perturbation `delta` (length `n_in`, value zero) seeded
/// [`CHUNK`] entries at a time, returns the value and the `n_out x n_in`
/// Jacobian of `f`'s output.
pub(crate) fn chunked<E>(
    n_in: usize,
    f: impl FnMut(&DVector<Dual>) -> Result<DVector<Dual>, E>,
) -> Result<(DVector<f64>, DMatrix<f64>), E> {
    let all: Vec<usize> = (0..n_in).collect();
    chunked_over(n_in, &all, f)
}

/// [`chunked`] seeding only the inputs `seeded` (in order): the other
/// columns of the Jacobian are zero, so `f` must not depend on those
/// inputs.
pub(crate) fn chunked_over<E>(
    n_in: usize,
    seeded: &[usize],
    mut f: impl FnMut(&DVector<Dual>) -> Result<DVector<Dual>, E>,
) -> Result<(DVector<f64>, DMatrix<f64>), E> {
    let mut value = DVector::zeros(0);
    let mut jac = DMatrix::zeros(0, n_in);
    let chunks: Vec<&[usize]> = if seeded.is_empty() {
        vec![&[]]
    } else {
        seeded.chunks(CHUNK).collect()
    };
    for (n, chunk) in chunks.into_iter().enumerate() {
        let mut delta = DVector::from_fn(n_in, |_, _| seed(0.0, None));
        for (k, &i) in chunk.iter().enumerate() {
            delta[i] = seed(0.0, Some(k));
        }
        let out = f(&delta)?;
        if n == 0 {
            value = out.map(|x| value_of(&x));
            jac = DMatrix::zeros(out.len(), n_in);
        }
        for (k, &c) in chunk.iter().enumerate() {
            for r in 0..out.len() {
                jac[(r, c)] = eps_of(&out[r], k);
            }
        }
    }
    Ok((value, jac))
}

pub(crate) fn lift(x: &DVector<f64>) -> DVector<Dual> {
    x.map(Dual::from_re)
}

/// `q (+) delta[0..nv]` at dual scalar.
pub(crate) fn perturb_q(model: &Model, q: &DVector<Dual>, delta: &DVector<Dual>) -> DVector<Dual> {
    let dq = delta.rows(0, model.nv).into_owned();
    let mut out = q.clone();
    model.integrate(q, &dq, Dual::from_re(1.0), &mut out);
    out
}

fn split(jac: &DMatrix<f64>, widths: &[usize]) -> Vec<DMatrix<f64>> {
    let mut out = Vec::with_capacity(widths.len());
    let mut c = 0;
    for &w in widths {
        out.push(jac.columns(c, w).into_owned());
        c += w;
    }
    out
}

fn derivatives3(value: DVector<f64>, jac: &DMatrix<f64>, nv: usize, nu: usize) -> Derivatives {
    let mut parts = split(jac, &[nv, nv, nu]).into_iter();
    let mut next = || {
        parts
            .next()
            .unwrap_or_else(|| DMatrix::zeros(value.len(), 0))
    };
    let (d_dq, d_dv, d_du) = (next(), next(), next());
    Derivatives {
        value,
        d_dq,
        d_dv,
        d_du,
    }
}

/// World position `p_WP` (m, 3) of the point at `offset` (m, link frame) of
/// `link` at `q` (nq), and its Jacobian `3 x nv` with respect to `q`
/// (tangent).
pub fn fk_point_derivatives(
    model: &Model,
    q: &DVector<f64>,
    link: LinkId,
    offset: &Vector3<f64>,
) -> (Vector3<f64>, DMatrix<f64>) {
    let mut data = Data::<Dual>::new(model);
    let qd = lift(q);
    let off = offset.map(Dual::from_re);
    let res: Result<_, Infallible> = chunked(model.nv, |delta| {
        let qp = perturb_q(model, &qd, delta);
        forward_kinematics(model, &mut data, &qp);
        link_poses(model, &mut data);
        let p = point_position(model, &data, link, &off);
        Ok(DVector::from_column_slice(p.as_slice()))
    });
    let (value, jac) = infallible(res);
    (Vector3::new(value[0], value[1], value[2]), jac)
}

fn infallible<X>(r: Result<X, Infallible>) -> X {
    match r {
        Ok(x) => x,
        Err(e) => match e {},
    }
}

/// [`chunked`] over the `3 nv` directions of `(q ⊕ δ_q, v + δ_v, u + δ_u)`
/// (`u` of length nv): `f` runs on its own dual data at the perturbed
/// point.
fn chunked_qvu<E>(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    u: &DVector<f64>,
    mut f: impl FnMut(
        &mut Data<Dual>,
        &DVector<Dual>,
        &DVector<Dual>,
        &DVector<Dual>,
    ) -> Result<DVector<Dual>, E>,
) -> Result<(DVector<f64>, DMatrix<f64>), E> {
    let nv = model.nv;
    let mut data = Data::<Dual>::new(model);
    let (qd, vd, ud) = (lift(q), lift(v), lift(u));
    chunked(3 * nv, |delta| {
        let qp = perturb_q(model, &qd, delta);
        let vp = &vd + delta.rows(nv, nv);
        let up = &ud + delta.rows(2 * nv, nv);
        f(&mut data, &qp, &vp, &up)
    })
}

/// `f(q, v, u)` (nv, from an algorithm that cannot fail) and its Jacobians
/// with respect to `q` (tangent), `v` and `u` (nv).
fn qvu_derivatives(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    u: &DVector<f64>,
    mut f: impl FnMut(&mut Data<Dual>, &DVector<Dual>, &DVector<Dual>, &DVector<Dual>) -> DVector<Dual>,
) -> Derivatives {
    let res: Result<_, Infallible> =
        chunked_qvu(model, q, v, u, |data, q, v, u| Ok(f(data, q, v, u)));
    let (value, jac) = infallible(res);
    derivatives3(value, &jac, model.nv, model.nv)
}

/// `[a; b]` at dual scalar.
fn stack(a: &DVector<Dual>, b: &DVector<Dual>) -> DVector<Dual> {
    let mut out = DVector::from_element(a.len() + b.len(), Dual::from_re(0.0));
    out.rows_mut(0, a.len()).copy_from(a);
    out.rows_mut(a.len(), b.len()).copy_from(b);
    out
}

/// The first `nv` rows of a stacked value and its Jacobian (`q`, `v` and
/// `nu` columns of `u`), and the rest.
fn split_rows(
    value: &DVector<f64>,
    jac: &DMatrix<f64>,
    nv: usize,
    nu: usize,
) -> (Derivatives, Derivatives) {
    let nc = value.len() - nv;
    let head = derivatives3(
        value.rows(0, nv).into_owned(),
        &jac.rows(0, nv).into_owned(),
        nv,
        nu,
    );
    let tail = derivatives3(
        value.rows(nv, nc).into_owned(),
        &jac.rows(nv, nc).into_owned(),
        nv,
        nu,
    );
    (head, tail)
}

/// Inverse dynamics `tau = RNEA(q, v, a)` (nv) and its Jacobians with
/// respect to `q` (tangent), `v` and `a` (`d_du`, the mass matrix).
pub fn rnea_derivatives(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> Derivatives {
    qvu_derivatives(model, q, v, a, |data, q, v, a| {
        crate::rnea::rnea(model, data, q, v, a).clone()
    })
}

/// Forward dynamics `qdd = ABA(q, v, tau)` (nv) and its Jacobians with
/// respect to `q` (tangent), `v` and `tau` (`d_du = M^-1`).
pub fn aba_derivatives(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
) -> Derivatives {
    qvu_derivatives(model, q, v, tau, |data, q, v, tau| {
        crate::aba::aba(model, data, q, v, tau).clone()
    })
}

/// Forward dynamics under given contact forces, `qdd = ABA(q, v, tau +
/// J_c^T f)` with `J_c` the stacked contact Jacobian of
/// [`crate::contact::contact_jacobian`] and `f` (`n_c`) in its rows. Returns
/// the Jacobians with respect to `q`, `v`, `tau` and (second) `f`.
pub fn aba_wrench_derivatives(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    contacts: &[Contact],
    forces: &DVector<f64>,
) -> Result<(Derivatives, DMatrix<f64>), ContactError> {
    let nv = model.nv;
    let nc = crate::contact::contact_dim(model, contacts);
    crate::contact::check_len("forces", nc, forces.len())?;
    let mut data = Data::<Dual>::new(model);
    let (qd, vd, td, fd) = (lift(q), lift(v), lift(tau), lift(forces));
    let (value, jac) = chunked(3 * nv + nc, |delta| -> Result<_, ContactError> {
        let qp = perturb_q(model, &qd, delta);
        let vp = &vd + delta.rows(nv, nv);
        let tp = &td + delta.rows(2 * nv, nv);
        let fp = &fd + delta.rows(3 * nv, nc);
        let (jc, _) = contact_jacobian(model, &mut data, &qp, &vp, contacts);
        let total = tp + jc.transpose() * fp;
        Ok(crate::aba::aba(model, &mut data, &qp, &vp, &total).clone())
    })?;
    let d_df = jac.columns(3 * nv, nc).into_owned();
    let head = jac.columns(0, 3 * nv).into_owned();
    Ok((derivatives3(value, &head, nv, nv), d_df))
}

/// Contact-constrained dynamics ([`constrained_dynamics`]) and its
/// Jacobians: `(qdd, contact forces)`, each with respect to `q` (tangent),
/// `v` and `tau`.
pub fn contact_dynamics_derivatives(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    contacts: &[Contact],
) -> Result<(Derivatives, Derivatives), ContactError> {
    let (value, jac) = chunked_qvu(model, q, v, tau, |data, q, v, tau| {
        let r = constrained_dynamics(model, data, q, v, tau, contacts)?;
        Ok(stack(&r.qdd, &r.forces))
    })?;
    Ok(split_rows(&value, &jac, model.nv, model.nv))
}

/// Impact map ([`impact`]) and its Jacobians: `(v+, impulses)`, each with
/// respect to `q` (tangent) and `v-` (`d_dv`); `d_du` has no columns.
pub fn impact_derivatives(
    model: &Model,
    q: &DVector<f64>,
    v_minus: &DVector<f64>,
    contacts: &[Contact],
) -> Result<(Derivatives, Derivatives), ContactError> {
    let nv = model.nv;
    let mut data = Data::<Dual>::new(model);
    let (qd, vd) = (lift(q), lift(v_minus));
    let (value, jac) = chunked(2 * nv, |delta| {
        let qp = perturb_q(model, &qd, delta);
        let vp = &vd + delta.rows(nv, nv);
        let r = impact(model, &mut data, &qp, &vp, contacts)?;
        Ok(stack(&r.v_plus, &r.impulses))
    })?;
    Ok(split_rows(&value, &jac, nv, 0))
}
