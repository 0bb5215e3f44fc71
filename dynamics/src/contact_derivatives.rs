//! Derivatives of the contact-constrained dynamics
//! ([`crate::contact::constrained_dynamics`]) from the analytic RNEA
//! derivatives ([`crate::rnea_derivatives`]).
//!
//! The accelerations `a` and contact forces `f` solve
//! `ID(q, v, a) − J(q)^T f = τ` and `J(q) a + γ(q, v) = 0` (`γ = J̇ v`).
//! Differentiating both in `x ∈ {q, v, τ}` at the solution gives one linear
//! system with the matrix of the dynamics itself,
//!
//! ```text
//! [ M  −J^T ] [ ∂a/∂x ]   [ ∂τ/∂x − ∂ID/∂x + ∂(J^T f)/∂x |_f ]
//! [ J    0  ] [ ∂f/∂x ] = [ −∂(J a + γ)/∂x |_a             ]
//! ```
//!
//! `∂ID/∂q` and `∂ID/∂v` (at `v̇ = a`) are analytic; the contact terms
//! `∂(J^T f)/∂q` at fixed `f` and `∂(J a + γ)/∂(q, v)` at fixed `a` are
//! kinematic only and run forward-mode duals over the `2 nv` tangent
//! directions (no mass matrix, no factorisation at dual scalar). The
//! system reuses the factors of the forward solve. `q` derivatives are in
//! the tangent space (`q ⊕ δ`, [`crate::model::Model::integrate`]), as in
//! [`crate::derivatives`], whose all-dual
//! [`crate::derivatives::contact_dynamics_derivatives`] is the reference.

use nalgebra::{DMatrix, DVector};
use num_dual::DualSVec64;

use crate::contact::{
    Contact, ContactError, ContactWorkspace, constrained_dynamics_in, contact_jacobian,
};
use crate::derivatives::{CHUNK, chunked_over, lift, perturb_q};
use crate::model::{Data, Model};
use crate::rnea_derivatives::{DerivativeData, rnea_derivatives};

/// `a`, `f` and their Jacobians in `q` (tangent), `v` and `τ` (all `nv`
/// generalised forces), from [`constrained_dynamics_derivatives`].
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedDerivatives {
    /// Accelerations (nv).
    pub qdd: DVector<f64>,
    /// Contact forces (`n_c`, as [`crate::contact::ContactDynamics::forces`]).
    pub forces: DVector<f64>,
    /// `∂a/∂q` (nv × nv).
    pub dqdd_dq: DMatrix<f64>,
    /// `∂a/∂v` (nv × nv).
    pub dqdd_dv: DMatrix<f64>,
    /// `∂a/∂τ` (nv × nv).
    pub dqdd_dtau: DMatrix<f64>,
    /// `∂f/∂q` (`n_c` × nv).
    pub df_dq: DMatrix<f64>,
    /// `∂f/∂v` (`n_c` × nv).
    pub df_dv: DMatrix<f64>,
    /// `∂f/∂τ` (`n_c` × nv).
    pub df_dtau: DMatrix<f64>,
}

impl ConstrainedDerivatives {
    /// The six Jacobians: of `a`, then of `f`, each in `q`, `v` and `τ`.
    pub fn jacobians(&self) -> [&DMatrix<f64>; 6] {
        [
            &self.dqdd_dq,
            &self.dqdd_dv,
            &self.dqdd_dtau,
            &self.df_dq,
            &self.df_dv,
            &self.df_dtau,
        ]
    }
}

/// Buffers of [`constrained_dynamics_derivatives`] for one model and one
/// set of contacts.
#[derive(Debug, Clone)]
pub struct ConstrainedDerivativeData {
    data: Data<f64>,
    dual: Data<DualSVec64<CHUNK>>,
    ws: ContactWorkspace<f64>,
    dd: DerivativeData<f64>,
}

impl ConstrainedDerivativeData {
    /// Buffers for `model` and `contacts`.
    pub fn new(model: &Model, contacts: &[Contact]) -> Self {
        Self {
            data: Data::new(model),
            dual: Data::new(model),
            ws: ContactWorkspace::new(model, contacts),
            dd: DerivativeData::new(model),
        }
    }
}

/// Contact-constrained dynamics at `q` (nq), `v`, `tau` (nv) with
/// `contacts` held, and its Jacobians (module docs). `buf` must come from
/// [`ConstrainedDerivativeData::new`] for the same model and contacts.
pub fn constrained_dynamics_derivatives(
    model: &Model,
    buf: &mut ConstrainedDerivativeData,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    contacts: &[Contact],
) -> Result<ConstrainedDerivatives, ContactError> {
    let nv = model.nv;
    let ConstrainedDerivativeData { data, dual, ws, dd } = buf;
    constrained_dynamics_in(model, data, ws, q, v, tau, contacts)?;
    let (a, f) = (ws.qdd.clone(), ws.forces.clone());
    let nc = f.len();
    rnea_derivatives(model, data, dd, q, v, &a);

    // Contact terms over the 2 nv directions (δq, δv):
    // rows [J^T f (nv); J a + γ (n_c)]. They read the joints on the paths
    // from the root to the contact links only (the base and a leg per
    // foot): the other directions are not seeded.
    let links: Vec<_> = contacts.iter().map(|c| c.link).collect();
    let need = model.chain_mask(&links);
    let mut dirs: Vec<usize> = Vec::with_capacity(2 * nv);
    for half in 0..2 {
        for (b, body) in model.bodies.iter().enumerate() {
            if need[b] {
                dirs.extend((0..body.joint.nv()).map(|k| half * nv + body.v_index + k));
            }
        }
    }
    let (qd, vd, ad, fd) = (lift(q), lift(v), lift(&a), lift(&f));
    let (_, g) = chunked_over(
        2 * nv,
        &dirs,
        |delta| -> Result<_, std::convert::Infallible> {
            let qp = perturb_q(model, &qd, delta);
            let vp = &vd + delta.rows(nv, nv);
            let (jc, gamma) = contact_jacobian(model, dual, &qp, &vp, contacts);
            let mut out = DVector::zeros(nv + nc);
            out.rows_mut(0, nv).copy_from(&(jc.transpose() * &fd));
            out.rows_mut(nv, nc).copy_from(&(jc * &ad + gamma));
            Ok(out)
        },
    )
    .unwrap_or_else(|e| match e {});

    // Right-hand sides, columns [q | v | τ].
    let mut r1 = DMatrix::zeros(nv, 3 * nv);
    let mut r2 = DMatrix::zeros(nc, 3 * nv);
    r1.columns_mut(0, nv)
        .copy_from(&(g.view((0, 0), (nv, nv)) - &dd.dtau_dq));
    r1.columns_mut(nv, nv).copy_from(&(-&dd.dtau_dv));
    r1.columns_mut(2 * nv, nv).fill_with_identity();
    r2.columns_mut(0, 2 * nv)
        .copy_from(&(-g.view((nv, 0), (nc, 2 * nv))));
    ws.solve_factored(&mut r1, &mut r2);
    Ok(ConstrainedDerivatives {
        qdd: a,
        forces: f,
        dqdd_dq: r1.columns(0, nv).into_owned(),
        dqdd_dv: r1.columns(nv, nv).into_owned(),
        dqdd_dtau: r1.columns(2 * nv, nv).into_owned(),
        df_dq: r2.columns(0, nv).into_owned(),
        df_dv: r2.columns(nv, nv).into_owned(),
        df_dtau: r2.columns(2 * nv, nv).into_owned(),
    })
}
