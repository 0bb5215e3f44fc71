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

use crate::contact::{
    Contact, ContactError, ContactWorkspace, check_len, check_workspace, contact_jacobian_in,
    impact_solve_in, set_mass, solve_kkt,
};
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
    // The KKT system of contact dynamics with `tau - h = M v-` and no
    // velocity product: its "acceleration" is v+ and its force Lambda.
    let zero_h = DVector::zeros(m.nrows());
    let zero_gamma = DVector::zeros(jc.nrows());
    let r = solve_kkt(m, &zero_h, &(m * v_minus), jc, &zero_gamma)?;
    Ok(Impact {
        v_plus: r.qdd,
        impulses: r.forces,
    })
}

/// Inelastic impact of `contacts` at configuration `q` (nq) with pre-impact
/// velocity `v_minus` (nv): post-impact velocity and impulses. `M` from
/// [`crate::crba::crba`]; `data` is overwritten. Allocating form of
/// [`impact_in`].
pub fn impact<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v_minus: &DVector<T>,
    contacts: &[Contact],
) -> Result<Impact<T>, ContactError> {
    let mut ws = ContactWorkspace::new(model, contacts);
    impact_in(model, data, &mut ws, q, v_minus, contacts)?;
    Ok(Impact {
        v_plus: ws.qdd,
        impulses: ws.forces,
    })
}

/// [`impact`] into the buffers of `ws` ([`ContactWorkspace::new`] for this
/// model and these contacts): `ws.qdd` holds `v+`, `ws.forces` the
/// impulses. Allocates nothing.
pub fn impact_in<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    ws: &mut ContactWorkspace<T>,
    q: &DVector<T>,
    v_minus: &DVector<T>,
    contacts: &[Contact],
) -> Result<(), ContactError> {
    check_len("q", model.nq, q.len())?;
    check_len("v_minus", model.nv, v_minus.len())?;
    check_workspace(model, ws, contacts)?;
    contact_jacobian_in(model, data, ws, q, v_minus, contacts);
    crate::crba::crba(model, data, q);
    set_mass(ws, &data.mass_matrix);
    impact_solve_in(ws, v_minus)
}
