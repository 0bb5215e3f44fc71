//! Contact-constrained forward dynamics (paper eq. 1).
//!
//! With `n_c` contact rows the equations of motion and the contact
//! condition are
//!
//! ```text
//! M(q) qdd + h(q, v) = tau + J_c(q)^T f_c,      J_c qdd + dJ_c v = 0,
//! ```
//!
//! `M` the joint-space inertia (CRBA), `h = C v + G` the nonlinear effects
//! (RNEA at `qdd = 0`), `J_c` the stacked world-aligned contact Jacobians and
//! `dJ_c v` their velocity-product (classical) accelerations. Eliminating
//! `qdd` (the KKT system `[M  -J^T; J  0] [qdd; f] = [tau - h; -dJ v]`) gives
//! the paper's contact force (Sect. 4.1)
//!
//! ```text
//! f_c = -(J M^-1 J^T)^-1 (J qdd_0 + dJ v),     qdd_0 = M^-1 (tau - h),
//! qdd = qdd_0 + M^-1 J^T f_c,
//! ```
//!
//! solved with a Cholesky factor of `M` and of the Schur complement
//! `J M^-1 J^T`.
//!
//! # Contacts and their rows
//!
//! A [`Contact`] is a frame `C` fixed to a link at `X_LC`. Its rows are taken
//! in world-aligned axes at `C`'s origin, ordered `[linear; angular]` like
//! every spatial quantity of the crate:
//!
//! | kind | 3-D model | planar model (x, z, pitch) |
//! |---|---|---|
//! | [`ContactKind::Flat`] (flat foot) | 6: `v_x v_y v_z w_x w_y w_z` | 3: `v_x v_z w_y` |
//! | [`ContactKind::Point`] | 3: `v_x v_y v_z` | 2: `v_x v_z` |
//!
//! The contact force of a flat contact is then the wrench `[F; N]` the
//! ground exerts on the link, with `N` about `C`'s origin (world axes): the
//! paper's `f_c = [N; F]` at the reference point `p_r` in the other order,
//! ready for [`crate::stability::fri`].
//!
//! `J_c` and `dJ_c v` are the world-aligned frame Jacobians of
//! [`crate::jacobian`] at each contact origin, restricted to the rows above.

use nalgebra::{DMatrix, DVector, Matrix6xX, RealField, Vector3};

use crate::jacobian::{bias_kinematics, frame_jacobian, frame_jacobian_dot_v, point_position};
use crate::model::{Data, LinkId, Model, RootJoint};
use crate::spatial::Transform;
use crate::stability::Wrench;

/// What a contact constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKind {
    /// Flat foot on the ground: position and orientation held (6 rows; 3 in
    /// a planar model).
    Flat,
    /// Point on the ground: position held (3 rows; 2 in a planar model).
    Point,
}

/// A contact frame `C` fixed to a link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The link in contact.
    pub link: LinkId,
    /// `X_LC`: pose of the contact frame in the link frame (its origin is the
    /// reference point of the wrench; the rows are world-aligned, so the
    /// rotation only serves callers, e.g. as the sole's normal).
    pub placement: Transform<f64>,
    /// Constrained directions.
    pub kind: ContactKind,
}

impl Contact {
    /// A contact at the point `offset` (m, link frame) of `link`, axes of the
    /// link.
    pub fn new(link: LinkId, offset: Vector3<f64>, kind: ContactKind) -> Self {
        Self {
            link,
            placement: Transform::new(nalgebra::Matrix3::identity(), offset),
            kind,
        }
    }

    /// Indices (into `[v_x v_y v_z w_x w_y w_z]`) of this contact's rows.
    pub fn rows(&self, model: &Model) -> &'static [usize] {
        match (self.kind, model.root == RootJoint::Planar) {
            (ContactKind::Flat, false) => &[0, 1, 2, 3, 4, 5],
            (ContactKind::Point, false) => &[0, 1, 2],
            (ContactKind::Flat, true) => &[0, 2, 4],
            (ContactKind::Point, true) => &[0, 2],
        }
    }
}

/// Total number of rows of a set of contacts.
pub fn contact_dim(model: &Model, contacts: &[Contact]) -> usize {
    contacts.iter().map(|c| c.rows(model).len()).sum()
}

/// Why a contact problem has no unique solution.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ContactError {
    /// The mass matrix is not positive definite (massless chain).
    #[error("mass matrix is not positive definite")]
    MassMatrix,
    /// `J M^-1 J^T` is singular: redundant or incompatible contacts.
    #[error("contact constraints are redundant (J M^-1 J^T singular)")]
    Redundant,
    /// An argument has the wrong length.
    #[error("{what}: expected length {expected}, found {found}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        found: usize,
    },
}

/// World-frame point `p_W` (m) of the origin of `contact`'s frame after
/// [`crate::kinematics::forward_kinematics`] (reads `data.x_world`).
pub fn contact_point<T: RealField + Copy>(
    model: &Model,
    data: &Data<T>,
    contact: &Contact,
) -> Vector3<T> {
    let offset = contact.placement.trans.map(nalgebra::convert);
    point_position(model, data, contact.link, &offset)
}

/// Stacked contact Jacobian `J_c` (`n_c x nv`, rows per [`Contact::rows`])
/// and velocity product `dJ_c v` (`n_c`) at `q` (nq), `v` (nv). Runs the
/// forward pass at zero acceleration, so `data`'s poses, velocities and
/// accelerations are overwritten.
pub fn contact_jacobian<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    contacts: &[Contact],
) -> (DMatrix<T>, DVector<T>) {
    bias_kinematics(model, data, q, v);
    let nc = contact_dim(model, contacts);
    let mut jc = DMatrix::zeros(nc, model.nv);
    let mut gamma = DVector::zeros(nc);
    let mut j6 = Matrix6xX::zeros(model.nv);
    let mut row = 0;
    for c in contacts {
        let offset = c.placement.trans.map(nalgebra::convert);
        frame_jacobian(model, data, c.link, &offset, &mut j6);
        let jdv = frame_jacobian_dot_v(model, data, c.link, &offset);
        for &r in c.rows(model) {
            jc.row_mut(row).copy_from(&j6.row(r));
            gamma[row] = jdv[r];
            row += 1;
        }
    }
    (jc, gamma)
}

/// The contact forces `forces` (`n_c`, stacked as in
/// [`ContactDynamics::forces`] or [`crate::impact::Impact::impulses`]) as
/// one [`Wrench`] per contact, world axes, each about its contact origin
/// (world frame, from the poses in `data`: run
/// [`crate::kinematics::forward_kinematics`] first). Rows a contact does not
/// constrain are zero. Feed a foot's wrench to
/// [`crate::stability::fri`] (paper eq. 3) or
/// [`crate::stability::pressure_point_on_plane`].
pub fn contact_wrenches<T: RealField + Copy>(
    model: &Model,
    data: &Data<T>,
    contacts: &[Contact],
    forces: &DVector<T>,
) -> Result<Vec<Wrench<T>>, ContactError> {
    check_len("forces", contact_dim(model, contacts), forces.len())?;
    let mut row = 0;
    Ok(contacts
        .iter()
        .map(|c| {
            let (mut lin, mut ang) = (Vector3::zeros(), Vector3::zeros());
            for &k in c.rows(model) {
                if k < 3 {
                    lin[k] = forces[row];
                } else {
                    ang[k - 3] = forces[row];
                }
                row += 1;
            }
            Wrench::new(lin, ang, contact_point(model, data, c))
        })
        .collect())
}

/// Result of [`constrained_dynamics`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactDynamics<T: RealField + Copy> {
    /// Accelerations `qdd` (nv).
    pub qdd: DVector<T>,
    /// Contact forces `f_c` (`n_c`, stacked per contact in the order and rows
    /// of [`Contact::rows`]; world axes; moments about each contact origin):
    /// what the ground exerts on the robot.
    pub forces: DVector<T>,
}

/// Solves the KKT system of the module docs for given `M` (`nv x nv`), `h`
/// (nv), `tau` (nv), `J` (`n_c x nv`) and `dJ v` (`n_c`).
pub fn solve_kkt<T: RealField + Copy>(
    m: &DMatrix<T>,
    h: &DVector<T>,
    tau: &DVector<T>,
    jc: &DMatrix<T>,
    gamma: &DVector<T>,
) -> Result<ContactDynamics<T>, ContactError> {
    let chol = m.clone().cholesky().ok_or(ContactError::MassMatrix)?;
    let qdd0 = chol.solve(&(tau - h));
    if jc.nrows() == 0 {
        return Ok(ContactDynamics {
            qdd: qdd0,
            forces: DVector::zeros(0),
        });
    }
    // M^-1 J^T, then the Schur complement J M^-1 J^T.
    let minv_jt = chol.solve(&jc.transpose());
    let schur = jc * &minv_jt;
    let schur_chol = schur.cholesky().ok_or(ContactError::Redundant)?;
    let forces = -schur_chol.solve(&(jc * &qdd0 + gamma));
    let qdd = qdd0 + &minv_jt * &forces;
    Ok(ContactDynamics { qdd, forces })
}

/// Contact-constrained forward dynamics at `q` (nq), `v` (nv), `tau` (nv,
/// generalised forces paired with `v`): the accelerations and the contact
/// forces for which every contact's acceleration vanishes. Uses
/// [`crate::crba::crba`] for `M` and [`crate::rnea::nonlinear_effects`] for
/// `h`; `data` is overwritten.
pub fn constrained_dynamics<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    tau: &DVector<T>,
    contacts: &[Contact],
) -> Result<ContactDynamics<T>, ContactError> {
    check_len("tau", model.nv, tau.len())?;
    check_len("v", model.nv, v.len())?;
    check_len("q", model.nq, q.len())?;
    let (jc, gamma) = contact_jacobian(model, data, q, v, contacts);
    crate::crba::crba(model, data, q);
    let m = data.mass_matrix.clone();
    crate::rnea::nonlinear_effects(model, data, q, v);
    let h = data.tau.clone();
    solve_kkt(&m, &h, tau, &jc, &gamma)
}

pub(crate) fn check_len(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), ContactError> {
    if expected == found {
        Ok(())
    } else {
        Err(ContactError::Dimension {
            what,
            expected,
            found,
        })
    }
}
