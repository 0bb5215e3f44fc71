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
//! `J M^-1 J^T`. [`constrained_dynamics_in`] does it in the preallocated
//! buffers of a [`ContactWorkspace`] without allocating;
//! [`constrained_dynamics`] is its allocating convenience form.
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

use crate::jacobian::{
    bias_kinematics, bias_kinematics_of, frame_jacobian, frame_jacobian_dot_v, point_position,
};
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
/// forward pass at zero acceleration over the bodies on the contacts'
/// chains ([`crate::jacobian::bias_kinematics_of`]), so those bodies'
/// poses, velocities and accelerations in `data` are overwritten and the
/// others are left as they were.
pub fn contact_jacobian<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    contacts: &[Contact],
) -> (DMatrix<T>, DVector<T>) {
    let links: Vec<LinkId> = contacts.iter().map(|c| c.link).collect();
    bias_kinematics_of(model, data, q, v, &links);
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
/// (nv), `tau` (nv), `J` (`n_c x nv`) and `dJ v` (`n_c`); allocates its
/// results.
pub fn solve_kkt<T: RealField + Copy>(
    m: &DMatrix<T>,
    h: &DVector<T>,
    tau: &DVector<T>,
    jc: &DMatrix<T>,
    gamma: &DVector<T>,
) -> Result<ContactDynamics<T>, ContactError> {
    let (nv, nc) = (m.nrows(), jc.nrows());
    let mut ws = ContactWorkspace::with_dims(nv, nc);
    ws.mass.copy_from(m);
    ws.jc.copy_from(jc);
    ws.gamma.copy_from(gamma);
    ws.rhs.copy_from(tau);
    ws.rhs -= h;
    ws.factor_and_solve()?;
    Ok(ContactDynamics {
        qdd: ws.qdd,
        forces: ws.forces,
    })
}

/// Preallocated buffers of [`constrained_dynamics_in`] and
/// [`crate::impact::impact_in`] for one model and one set of contacts:
/// after a call the results are in [`ContactWorkspace::qdd`] (accelerations,
/// or post-impact velocities) and [`ContactWorkspace::forces`] (contact
/// forces, or impulses), with `J_c` and `dJ_c v` in `jc`, `gamma`.
#[derive(Debug, Clone)]
pub struct ContactWorkspace<T: RealField + Copy> {
    /// Stacked contact Jacobian (`n_c x nv`).
    pub jc: DMatrix<T>,
    /// Stacked `dJ_c v` (`n_c`).
    pub gamma: DVector<T>,
    /// Accelerations (nv), or post-impact velocities for an impact.
    pub qdd: DVector<T>,
    /// Contact forces (`n_c`), or impulses for an impact.
    pub forces: DVector<T>,
    mass: DMatrix<T>,
    minv_jt: DMatrix<T>,
    schur: DMatrix<T>,
    rhs: DVector<T>,
    rc: DVector<T>,
    j6: Matrix6xX<T>,
}

impl<T: RealField + Copy> ContactWorkspace<T> {
    /// Buffers for `model` and `contacts`.
    pub fn new(model: &Model, contacts: &[Contact]) -> Self {
        Self::with_dims(model.nv, contact_dim(model, contacts))
    }

    fn with_dims(nv: usize, nc: usize) -> Self {
        Self {
            jc: DMatrix::zeros(nc, nv),
            gamma: DVector::zeros(nc),
            qdd: DVector::zeros(nv),
            forces: DVector::zeros(nc),
            mass: DMatrix::zeros(nv, nv),
            minv_jt: DMatrix::zeros(nv, nc),
            schur: DMatrix::zeros(nc, nc),
            rhs: DVector::zeros(nv),
            rc: DVector::zeros(nc),
            j6: Matrix6xX::zeros(nv),
        }
    }

    /// With `mass`, `jc`, `gamma` and `rhs` (= `tau - h`, or `M v-` for an
    /// impact with `gamma = 0`) filled: `qdd = M^-1 (rhs + J^T f)` with `f =
    /// -(J M^-1 J^T)^-1 (J M^-1 rhs + gamma)`. Allocates nothing.
    fn factor_and_solve(&mut self) -> Result<(), ContactError> {
        if !cholesky_in_place(&mut self.mass) {
            return Err(ContactError::MassMatrix);
        }
        self.qdd.copy_from(&self.rhs);
        cholesky_solve(&self.mass, &mut self.qdd);
        if self.jc.nrows() == 0 {
            return Ok(());
        }
        self.minv_jt.tr_copy_from(&self.jc);
        for c in 0..self.minv_jt.ncols() {
            let mut col = self.minv_jt.column_mut(c);
            cholesky_solve_view(&self.mass, &mut col);
        }
        self.jc.mul_to(&self.minv_jt, &mut self.schur);
        if !cholesky_in_place(&mut self.schur) {
            return Err(ContactError::Redundant);
        }
        self.rc.copy_from(&self.gamma);
        self.rc.gemv(T::one(), &self.jc, &self.qdd, T::one());
        cholesky_solve(&self.schur, &mut self.rc);
        self.forces.copy_from(&self.rc);
        self.forces.neg_mut();
        self.qdd
            .gemv(T::one(), &self.minv_jt, &self.forces, T::one());
        Ok(())
    }
}

impl ContactWorkspace<f64> {
    /// After a successful solve (factors in place): solves
    /// `M x − J^T y = r1`, `J x = r2` for the columns of `r1` (`nv x k`) and
    /// `r2` (`n_c x k`), writing `x` over `r1` and `y` over `r2`. The
    /// system of the derivatives of [`constrained_dynamics`] (see
    /// [`crate::contact_derivatives`]).
    pub(crate) fn solve_factored(&self, r1: &mut DMatrix<f64>, r2: &mut DMatrix<f64>) {
        for c in 0..r1.ncols() {
            let mut x = r1.column_mut(c);
            cholesky_solve_view(&self.mass, &mut x);
            if self.jc.nrows() == 0 {
                continue;
            }
            let mut y = r2.column_mut(c);
            y.gemv(-1.0, &self.jc, &x, 1.0);
            cholesky_solve_view(&self.schur, &mut y);
            x.gemv(1.0, &self.minv_jt, &y, 1.0);
        }
    }
}

/// Lower Cholesky factor `L` (`A = L L^T`) written over the lower triangle
/// of the symmetric `a`; `false` when `a` is not positive definite.
fn cholesky_in_place<T: RealField + Copy>(a: &mut DMatrix<T>) -> bool {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d <= T::zero() {
            return false;
        }
        let l = d.sqrt();
        a[(j, j)] = l;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / l;
        }
    }
    true
}

/// Solves `L L^T x = b` in place (`l` from [`cholesky_in_place`]).
fn cholesky_solve<T: RealField + Copy>(l: &DMatrix<T>, b: &mut DVector<T>) {
    let mut view = b.column_mut(0);
    cholesky_solve_view(l, &mut view);
}

fn cholesky_solve_view<T: RealField + Copy, S>(
    l: &DMatrix<T>,
    b: &mut nalgebra::Matrix<T, nalgebra::Dyn, nalgebra::U1, S>,
) where
    S: nalgebra::StorageMut<T, nalgebra::Dyn, nalgebra::U1>,
{
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// Contact-constrained forward dynamics at `q` (nq), `v` (nv), `tau` (nv,
/// generalised forces paired with `v`): the accelerations and the contact
/// forces for which every contact's acceleration vanishes. Uses
/// [`crate::crba::crba`] for `M` and [`crate::rnea::nonlinear_effects`] for
/// `h`; `data` is overwritten. Allocating form of
/// [`constrained_dynamics_in`].
pub fn constrained_dynamics<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    tau: &DVector<T>,
    contacts: &[Contact],
) -> Result<ContactDynamics<T>, ContactError> {
    let mut ws = ContactWorkspace::new(model, contacts);
    constrained_dynamics_in(model, data, &mut ws, q, v, tau, contacts)?;
    Ok(ContactDynamics {
        qdd: ws.qdd,
        forces: ws.forces,
    })
}

/// [`constrained_dynamics`] into the buffers of `ws` (made by
/// [`ContactWorkspace::new`] for this model and these contacts): results in
/// `ws.qdd` and `ws.forces`. Allocates nothing.
pub fn constrained_dynamics_in<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    ws: &mut ContactWorkspace<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    tau: &DVector<T>,
    contacts: &[Contact],
) -> Result<(), ContactError> {
    check_len("tau", model.nv, tau.len())?;
    check_len("v", model.nv, v.len())?;
    check_len("q", model.nq, q.len())?;
    check_workspace(model, ws, contacts)?;
    contact_jacobian_in(model, data, ws, q, v, contacts);
    crate::crba::crba(model, data, q);
    ws.mass.copy_from(&data.mass_matrix);
    crate::rnea::nonlinear_effects(model, data, q, v);
    ws.rhs.copy_from(tau);
    ws.rhs -= &data.tau;
    ws.factor_and_solve()
}

/// `J_c` and `dJ_c v` into `ws.jc`, `ws.gamma` (see [`contact_jacobian`]).
pub(crate) fn contact_jacobian_in<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    ws: &mut ContactWorkspace<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    contacts: &[Contact],
) {
    bias_kinematics(model, data, q, v);
    let mut row = 0;
    for c in contacts {
        let offset = c.placement.trans.map(nalgebra::convert);
        frame_jacobian(model, data, c.link, &offset, &mut ws.j6);
        let jdv = frame_jacobian_dot_v(model, data, c.link, &offset);
        for &r in c.rows(model) {
            ws.jc.row_mut(row).copy_from(&ws.j6.row(r));
            ws.gamma[row] = jdv[r];
            row += 1;
        }
    }
}

/// With `ws.jc` filled and `ws.rhs = M v-` (mass in `ws.mass`): the impact
/// solve (zero `gamma`).
pub(crate) fn impact_solve_in<T: RealField + Copy>(
    ws: &mut ContactWorkspace<T>,
    v_minus: &DVector<T>,
) -> Result<(), ContactError> {
    ws.gamma.fill(T::zero());
    ws.rhs.gemv(T::one(), &ws.mass, v_minus, T::zero());
    ws.factor_and_solve()
}

/// Copies `m` into the workspace's mass buffer.
pub(crate) fn set_mass<T: RealField + Copy>(ws: &mut ContactWorkspace<T>, m: &DMatrix<T>) {
    ws.mass.copy_from(m);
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

/// That `ws` was made by [`ContactWorkspace::new`] for this model and these
/// contacts.
pub(crate) fn check_workspace<T: RealField + Copy>(
    model: &Model,
    ws: &ContactWorkspace<T>,
    contacts: &[Contact],
) -> Result<(), ContactError> {
    check_len(
        "workspace rows",
        contact_dim(model, contacts),
        ws.jc.nrows(),
    )?;
    check_len("workspace columns", model.nv, ws.jc.ncols())?;
    Ok(())
}
