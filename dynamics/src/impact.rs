//! Inelastic impact map: velocities after a foot strikes the ground.
//!
//! An impact is an instantaneous change of velocity under impulsive contact
//! forces, with the configuration unchanged. For the contacts that close at
//! the impact (rows and frames of [`crate::contact`]) the perfectly
//! inelastic map is
//!
//! ```text
//! M (v+ - v-) = J^T Lambda,      J v+ = 0,
//! ```
//!
//! i.e. the KKT system `[M  -J^T; J  0] [v+; Lambda] = [M v-; 0]` (the form
//! `[M J^T; J 0][v+; -Lambda]` with the sign chosen so that `Lambda` is the
//! impulse the ground exerts on the robot, N s and N m s). Eliminating `v+`:
//!
//! ```text
//! Lambda = -(J M^-1 J^T)^-1 J v-,      v+ = v- + M^-1 J^T Lambda.
//! ```
//!
//! Momentum of the whole robot changes by exactly the impulses (the
//! identity tests check it), and the closing contacts stop.

use nalgebra::{DMatrix, DVector, RealField};

use crate::contact::{Contact, ContactError, check_len, contact_jacobian};
use crate::model::{Data, Model};

/// Result of [`impact`].
#[derive(Debug, Clone, PartialEq)]
pub struct Impact<T: RealField + Copy> {
    /// Post-impact velocity `v+` (nv).
    pub v_plus: DVector<T>,
    /// Contact impulses `Lambda` (`n_c`, rows of [`Contact::rows`], world
    /// axes, moments about each contact origin), exerted by the ground.
    pub impulses: DVector<T>,
}

/// Solves the impact map for given `M` (`nv x nv`), `J` (`n_c x nv`) and
/// pre-impact velocity `v_minus` (nv).
pub fn solve_impact<T: RealField + Copy>(
    m: &DMatrix<T>,
    jc: &DMatrix<T>,
    v_minus: &DVector<T>,
) -> Result<Impact<T>, ContactError> {
    let chol = m.clone().cholesky().ok_or(ContactError::MassMatrix)?;
    if jc.nrows() == 0 {
        return Ok(Impact {
            v_plus: v_minus.clone(),
            impulses: DVector::zeros(0),
        });
    }
    let minv_jt = chol.solve(&jc.transpose());
    let schur = (jc * &minv_jt).cholesky().ok_or(ContactError::Redundant)?;
    let impulses = -schur.solve(&(jc * v_minus));
    let v_plus = v_minus + &minv_jt * &impulses;
    Ok(Impact { v_plus, impulses })
}

/// Inelastic impact of `contacts` at configuration `q` (nq) with pre-impact
/// velocity `v_minus` (nv): post-impact velocity and impulses. `M` from
/// [`crate::crba::crba`]; `data` is overwritten.
pub fn impact<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v_minus: &DVector<T>,
    contacts: &[Contact],
) -> Result<Impact<T>, ContactError> {
    check_len("q", model.nq, q.len())?;
    check_len("v_minus", model.nv, v_minus.len())?;
    let (jc, _) = contact_jacobian(model, data, q, v_minus, contacts);
    crate::crba::crba(model, data, q);
    let m = data.mass_matrix.clone();
    solve_impact(&m, &jc, v_minus)
}
