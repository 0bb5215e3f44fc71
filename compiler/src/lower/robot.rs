//! The robot as the transcription sees it: the dynamics [`Model`] built
//! from the checked IR (base kind, held joints), the actuated joints, and
//! each foot as a dynamics [`Contact`] at its reference point.
//!
//! Every function here is generic over the scalar so that the NLP's
//! Jacobians come from forward-mode dual numbers run through the same code;
//! the one exception is [`RobotModel::dynamics_jacobian`], the node
//! dynamics' Jacobian from the dynamics library's analytic derivatives,
//! which `compiler/tests/lower_nlp.rs` holds to the dual one.

use humanoid_dynamics::contact::{Contact, ContactKind, constrained_dynamics, contact_jacobian};
use humanoid_dynamics::contact_derivatives::{
    ConstrainedDerivativeData, constrained_dynamics_derivatives,
};
use humanoid_dynamics::impact::{Impact, impact};
use humanoid_dynamics::kinematics::{forward_kinematics, link_poses, link_poses_of};
use humanoid_dynamics::rnea::rnea;
use humanoid_dynamics::{Data, Model, ModelOptions, RootJoint};
use nalgebra::{DMatrix, DVector, Matrix3, RealField, Vector3};

use crate::ir;

/// The scalar every kernel is generic over (`f64`, the Jacobian passes'
/// `num_dual::DualSVec64` and the guess's `num_dual::Dual64`).
pub trait Real: RealField + Copy {}
impl<T: RealField + Copy> Real for T {}

/// Rotation angles `(roll, pitch, yaw)` of a link rotation (Z-Y-X), as
/// the swing-orientation rows and their verification measure them.
pub fn rpy<T: Real>(rot: &Matrix3<T>) -> [T; 3] {
    let pitch = (-rot[(2, 0)]).atan2((rot[(2, 1)].powi(2) + rot[(2, 2)].powi(2)).sqrt());
    [
        rot[(2, 1)].atan2(rot[(2, 2)]),
        pitch,
        rot[(1, 0)].atan2(rot[(0, 0)]),
    ]
}

/// [`rpy`] of the rotation of the unit quaternion `x i + y j + z k + w`
/// (body to world).
pub fn quaternion_rpy<T: Real>(x: T, y: T, z: T, w: T) -> [T; 3] {
    rpy(&humanoid_dynamics::spatial::quat_to_matrix(x, y, z, w))
}

/// `x` as a `T`.
pub fn c<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}

/// A foot: its contact frame and the data its constraints need.
#[derive(Debug, Clone)]
pub struct FootModel {
    /// Spec name.
    pub name: String,
    /// URDF link name.
    pub link_name: String,
    /// The dynamics contact (origin at the reference point `p_r`).
    pub contact: Contact,
    /// Flat sole `(l_x, l_y)` and the reference point in the sole frame;
    /// `None` for a point foot.
    pub sole: Option<(f64, f64, [f64; 2])>,
    /// Indices of the contact rows in `[F_x F_y F_z T_x T_y T_z]` order.
    pub rows: Vec<usize>,
    /// `μ_t`.
    pub mu_t: f64,
    /// `μ_d` (flat feet).
    pub mu_d: Option<f64>,
    /// Hip link for the leg-reach constraint.
    pub hip: Option<humanoid_dynamics::LinkId>,
}

/// Scratch space of [`RobotModel::dynamics_jacobian`]: one
/// [`ConstrainedDerivativeData`] per contact set (a gait has two or three).
#[derive(Default)]
pub struct DerivativeBuffers(Vec<(Vec<usize>, ConstrainedDerivativeData)>);

/// The robot model of a lowered problem.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// Dynamics model (held joints welded).
    pub model: Model,
    /// `nq`.
    pub nq: usize,
    /// `nv`.
    pub nv: usize,
    /// Planar base (x, z, pitch).
    pub planar: bool,
    /// Floating base (quaternion in `q[3..7]`).
    pub floating: bool,
    /// Velocity index of each actuated joint, in IR free-joint order.
    pub act_v: Vec<usize>,
    /// Position index of each actuated joint.
    pub act_q: Vec<usize>,
    /// URDF name of each actuated joint.
    pub act_names: Vec<String>,
    /// IR joint id of each actuated joint.
    pub act_ir: Vec<ir::JointId>,
    /// Feet in IR order.
    pub feet: Vec<FootModel>,
    /// Names of the `nq` coordinates.
    pub q_names: Vec<String>,
    /// Names of the `nv` coordinates.
    pub v_names: Vec<String>,
}

/// Why the robot of a problem could not be built.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The dynamics library rejected the URDF.
    #[error("{0}")]
    Model(#[from] humanoid_dynamics::ModelError),
    /// A name of the IR is not in the model.
    #[error("`{0}` is not a moving joint or link of the dynamics model")]
    Missing(String),
}

impl RobotModel {
    /// Builds the model of `p.robot` and the feet of `p.feet`.
    pub fn from_ir(p: &ir::Problem) -> Result<Self, RobotError> {
        let root = match p.robot.base {
            ir::BaseKind::Floating => RootJoint::Floating,
            ir::BaseKind::Planar => RootJoint::Planar,
            ir::BaseKind::Fixed => RootJoint::Fixed,
        };
        let held = p
            .robot
            .joints
            .iter()
            .filter_map(|j| j.held.map(|v| (j.name.clone(), v)))
            .collect();
        let opts = ModelOptions {
            root,
            held,
            gravity: [0.0, 0.0, -9.81],
        };
        let mut model = Model::from_urdf_file(&p.robot.urdf, &opts)?;
        // Geared drives: the reflected rotor inertia on each driven joint.
        for (_, j) in p.robot.free_joints() {
            if j.armature() > 0.0 && !model.set_armature(&j.name, j.armature()) {
                return Err(RobotError::Missing(j.name.clone()));
            }
        }
        let mut act_v = Vec::new();
        let mut act_q = Vec::new();
        let mut act_names = Vec::new();
        let mut act_ir = Vec::new();
        for (id, j) in p.robot.free_joints() {
            let mj = model
                .joint_id(&j.name)
                .ok_or_else(|| RobotError::Missing(j.name.clone()))?;
            let (Some(iq), Some(iv)) = (model.q_index(mj), model.v_index(mj)) else {
                return Err(RobotError::Missing(j.name.clone()));
            };
            act_q.push(iq);
            act_v.push(iv);
            act_names.push(j.name.clone());
            act_ir.push(id);
        }
        let mut feet = Vec::new();
        for f in &p.feet {
            let link_name = p.robot.links[f.link.0].clone();
            let link = model
                .link_id(&link_name)
                .ok_or_else(|| RobotError::Missing(link_name.clone()))?;
            let hip = match f.hip {
                Some(h) => {
                    let n = &p.robot.links[h.0];
                    Some(
                        model
                            .link_id(n)
                            .ok_or_else(|| RobotError::Missing(n.clone()))?,
                    )
                }
                None => None,
            };
            let offset = Vector3::from(f.shape.contact_point());
            let (kind, sole) = match f.shape {
                ir::FootShape::Sole {
                    length,
                    width,
                    reference,
                    ..
                } => (ContactKind::Flat, Some((length, width, reference))),
                ir::FootShape::Point { .. } => (ContactKind::Point, None),
            };
            let contact = Contact::new(link, offset, kind);
            let rows = contact.rows(&model).to_vec();
            feet.push(FootModel {
                name: f.name.clone(),
                link_name,
                contact,
                sole,
                rows,
                mu_t: f.mu_t,
                mu_d: f.mu_d,
                hip,
            });
        }
        let (nq, nv) = (model.nq, model.nv);
        let mut q_names = Vec::new();
        let mut v_names = Vec::new();
        match root {
            RootJoint::Floating => {
                for n in [
                    "base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw",
                ] {
                    q_names.push(n.to_string());
                }
                for n in [
                    "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
                ] {
                    v_names.push(n.to_string());
                }
            }
            RootJoint::Planar => {
                for n in ["base_x", "base_z", "base_pitch"] {
                    q_names.push(n.to_string());
                    v_names.push(n.to_string());
                }
            }
            RootJoint::Fixed => {}
        }
        let mut by_q: Vec<(usize, String)> = Vec::new();
        let mut by_v: Vec<(usize, String)> = Vec::new();
        for name in model.moving_joint_names() {
            if let Some(j) = model.joint_id(name)
                && let (Some(iq), Some(iv)) = (model.q_index(j), model.v_index(j))
            {
                by_q.push((iq, name.to_string()));
                by_v.push((iv, name.to_string()));
            }
        }
        by_q.sort();
        by_v.sort();
        q_names.extend(by_q.into_iter().map(|x| x.1));
        v_names.extend(by_v.into_iter().map(|x| x.1));
        Ok(RobotModel {
            planar: root == RootJoint::Planar,
            floating: root == RootJoint::Floating,
            model,
            nq,
            nv,
            act_v,
            act_q,
            act_names,
            act_ir,
            feet,
            q_names,
            v_names,
        })
    }

    /// Factor of the wrench rows of the NLP (friction, torsion, CoP, normal
    /// force, lift-off and periodic wrenches): `1/(m g)`, so that those rows
    /// are in units of the robot's weight.
    pub fn wrench_scale(&self) -> f64 {
        1.0 / (self.model.total_mass * 9.81).max(1e-9)
    }

    /// Number of actuated joints.
    pub fn nu(&self) -> usize {
        self.act_v.len()
    }

    /// Contact rows of a set of feet.
    pub fn contact_rows(&self, feet: &[usize]) -> usize {
        feet.iter().map(|&f| self.feet[f].rows.len()).sum()
    }

    /// The dynamics contacts of the feet `contacts`.
    fn contact_set(&self, contacts: &[usize]) -> Vec<Contact> {
        contacts.iter().map(|&f| self.feet[f].contact).collect()
    }

    /// Generalised forces (nv) of the actuated torques `tau` (nu).
    fn full_tau<T: Real>(&self, tau: &[T]) -> DVector<T> {
        let mut tau_full = DVector::zeros(self.nv);
        for (k, &iv) in self.act_v.iter().enumerate() {
            tau_full[iv] = tau[k];
        }
        tau_full
    }

    /// Contact-constrained dynamics at `q` (nq), `v` (nv) with actuated
    /// torques `tau` (nu) and the feet `contacts` held: `(q̈ (nv), forces)`
    /// with the forces stacked per foot in [`FootModel::rows`] order (world
    /// axes, moments about each reference point). `None` when the contact
    /// problem is singular.
    pub fn dynamics<T: Real>(
        &self,
        data: &mut Data<T>,
        q: &DVector<T>,
        v: &DVector<T>,
        tau: &[T],
        contacts: &[usize],
    ) -> Option<(DVector<T>, DVector<T>)> {
        let q = self.unit_base(q);
        let (tau_full, cs) = (self.full_tau(tau), self.contact_set(contacts));
        let r = constrained_dynamics(&self.model, data, &q, v, &tau_full, &cs).ok()?;
        Some((r.qdd, r.forces))
    }

    /// Contact-force rows of all feet: the length of the inverse
    /// formulation's force block per node.
    pub fn all_contact_rows(&self) -> usize {
        self.contact_rows(&(0..self.feet.len()).collect::<Vec<_>>())
    }

    /// Offset of foot `f`'s rows in a force block of all feet
    /// ([`RobotModel::all_contact_rows`]): the feet in order, each with
    /// its [`FootModel::rows`].
    pub fn force_slot(&self, f: usize) -> usize {
        self.feet[..f].iter().map(|ft| ft.rows.len()).sum()
    }

    /// The inverse-dynamics rows at `q` (nq), `v` (nv), `a` (nv) with
    /// actuated torques `tau` (nu) and the stacked contact forces `forces`
    /// of `contacts` (as [`RobotModel::dynamics`] returns them), written
    /// to `out` (`nv + n_c`): `(RNEA(q̂, v, a) − Sᵀτ − J_c(q̂)ᵀ f) / (m g)`
    /// ([`RobotModel::wrench_scale`]; N and N m in units of the weight),
    /// then the contact accelerations `J_c a + J̇_c v` (m/s², rad/s²),
    /// with `q̂` the unit-quaternion `q` ([`RobotModel::unit_base`]). Zero
    /// exactly where [`RobotModel::dynamics`] gives `(a, forces)`.
    #[allow(clippy::too_many_arguments)]
    pub fn inverse_residual<T: Real>(
        &self,
        data: &mut Data<T>,
        q: &DVector<T>,
        v: &DVector<T>,
        a: &DVector<T>,
        tau: &[T],
        forces: &DVector<T>,
        contacts: &[usize],
        out: &mut [T],
    ) {
        let q = self.unit_base(q);
        let cs = self.contact_set(contacts);
        let (jc, gamma) = contact_jacobian(&self.model, data, &q, v, &cs);
        let tau_full = self.full_tau(tau);
        let jtf = jc.transpose() * forces;
        let id = rnea(&self.model, data, &q, v, a);
        // In units of the robot's weight, like the wrench rows: O(1)
        // instead of O(m g), which took five-link's first solve from 191
        // L-BFGS iterations to 71 (docs/decisions.md).
        let scale: T = c(self.wrench_scale());
        for i in 0..self.nv {
            out[i] = (id[i] - tau_full[i] - jtf[i]) * scale;
        }
        let acc = &jc * a + gamma;
        for (o, r) in out[self.nv..].iter_mut().zip(acc.iter()) {
            *o = *r;
        }
    }

    /// The inelastic-impact rows at `q` (nq) between the pre-impact
    /// velocity `v` (nv) and the post-impact `v_plus` (nv) with the
    /// impulses `impulses` of the feet `contacts` (stacked as
    /// [`RobotModel::impact`] returns them), written to `out` (`nv +
    /// n_c`): `(M(q) (v⁺ − v) − J_c(q)ᵀ Λ) / m` (a velocity change, m/s),
    /// then `J_c(q) v⁺`. Zero exactly where [`RobotModel::impact`] gives
    /// `(v⁺, Λ)`; `M Δv` is `RNEA(q, 0, Δv) − RNEA(q, 0, 0)`.
    #[allow(clippy::too_many_arguments)]
    pub fn impact_residual<T: Real>(
        &self,
        data: &mut Data<T>,
        q: &DVector<T>,
        v: &DVector<T>,
        v_plus: &DVector<T>,
        impulses: &DVector<T>,
        contacts: &[usize],
        out: &mut [T],
    ) {
        let cs = self.contact_set(contacts);
        let zero = DVector::zeros(self.nv);
        let (jc, _) = contact_jacobian(&self.model, data, q, &zero, &cs);
        let jtl = jc.transpose() * impulses;
        let g = rnea(&self.model, data, q, &zero, &zero).clone();
        let dv = v_plus - v;
        let mdv = rnea(&self.model, data, q, &zero, &dv);
        let scale: T = c(1.0 / self.model.total_mass.max(1e-9));
        for i in 0..self.nv {
            out[i] = (mdv[i] - g[i] - jtl[i]) * scale;
        }
        let stop = &jc * v_plus;
        for (o, r) in out[self.nv..].iter_mut().zip(stop.iter()) {
            *o = *r;
        }
    }

    /// `q` with a floating base's quaternion scaled to unit length
    /// ([`Model::normalize`]; a zero quaternion is left as it is): the
    /// dynamics sees a rotation wherever the transcription puts `q` (a
    /// Hermite–Simpson midpoint is a chord of the unit sphere).
    pub fn unit_base<T: Real>(&self, q: &DVector<T>) -> DVector<T> {
        let mut q = q.clone();
        if self.floating && q.rows(3, 4).norm() > T::zero() {
            self.model.normalize(&mut q);
        }
        q
    }

    /// [`RobotModel::dynamics`] at `f64` with its Jacobian, from the
    /// analytic derivatives of the dynamics library
    /// ([`humanoid_dynamics::contact_derivatives`]): the value `[q̈; f]`
    /// (`nv + n_c`) and its Jacobian in the node's raw variables
    /// `[q (nq); v (nv); τ (nu)]`. `None` where the contact problem is
    /// singular.
    ///
    /// The library differentiates along the tangent `q ⊕ δ`; a raw step
    /// `dq` is the tangent step `δ = Q⁺ dq`, with `Q` the model's rate map
    /// `q̇ = Q(q̂) v` ([`Model::qdot`], at the normalised `q̂`) and `Q⁺` its
    /// left inverse, divided by `|quat|` on a floating base's quaternion
    /// (the normalisation of [`RobotModel::unit_base`]; `Q⁺` annihilates
    /// the radial direction `q̂`).
    ///
    /// `bufs` is scratch space (one buffer per contact set, made on first
    /// use), which a caller evaluating many nodes keeps from one node to
    /// the next.
    pub fn dynamics_jacobian(
        &self,
        bufs: &mut DerivativeBuffers,
        q: &DVector<f64>,
        v: &DVector<f64>,
        tau: &[f64],
        contacts: &[usize],
    ) -> Option<(Vec<f64>, DMatrix<f64>)> {
        let (nq, nv, nu) = (self.nq, self.nv, self.act_v.len());
        let qu = self.unit_base(q);
        let (tau_full, cs) = (self.full_tau(tau), self.contact_set(contacts));
        let at = match bufs.0.iter().position(|(c, _)| c == contacts) {
            Some(i) => i,
            None => {
                let b = ConstrainedDerivativeData::new(&self.model, &cs);
                bufs.0.push((contacts.to_vec(), b));
                bufs.0.len() - 1
            }
        };
        let buf = &mut bufs.0[at].1;
        let d = constrained_dynamics_derivatives(&self.model, buf, &qu, v, &tau_full, &cs).ok()?;
        let nc = d.forces.len();
        let rows = nv + nc;
        let mut dq = DMatrix::zeros(rows, nv);
        dq.rows_mut(0, nv).copy_from(&d.dqdd_dq);
        dq.rows_mut(nv, nc).copy_from(&d.df_dq);
        // Q(q̂) column by column, then Q⁺ = (QᵀQ)⁻¹ Qᵀ.
        let mut rate = DMatrix::zeros(nq, nv);
        let (mut col, mut unit) = (DVector::zeros(nq), DVector::zeros(nv));
        for j in 0..nv {
            unit.fill(0.0);
            unit[j] = 1.0;
            self.model.qdot(&qu, &unit, &mut col);
            rate.set_column(j, &col);
        }
        let mut tangent = (rate.transpose() * &rate)
            .cholesky()?
            .solve(&rate.transpose());
        if self.floating {
            let n = q.rows(3, 4).norm();
            tangent.columns_mut(3, 4).scale_mut(1.0 / n);
        }
        let mut jac = DMatrix::zeros(rows, nq + nv + nu);
        jac.columns_mut(0, nq).copy_from(&(dq * tangent));
        jac.view_mut((0, nq), (nv, nv)).copy_from(&d.dqdd_dv);
        jac.view_mut((nv, nq), (nc, nv)).copy_from(&d.df_dv);
        for (k, &iv) in self.act_v.iter().enumerate() {
            jac.view_mut((0, nq + nv + k), (nv, 1))
                .copy_from(&d.dqdd_dtau.column(iv));
            jac.view_mut((nv, nq + nv + k), (nc, 1))
                .copy_from(&d.df_dtau.column(iv));
        }
        let value = d.qdd.iter().chain(d.forces.iter()).copied().collect();
        Some((value, jac))
    }

    /// The inelastic impact of the feet `contacts` closing (and staying
    /// closed) at `q`, pre-impact velocity `v`: the post-impact velocity
    /// and the ground's impulses (N s, stacked as [`RobotModel::wrenches`]
    /// reads them).
    pub fn impact<T: Real>(
        &self,
        data: &mut Data<T>,
        q: &DVector<T>,
        v: &DVector<T>,
        contacts: &[usize],
    ) -> Option<Impact<T>> {
        let cs = self.contact_set(contacts);
        impact(&self.model, data, q, v, &cs).ok()
    }

    /// Runs forward kinematics (body and link poses) at `q`.
    pub fn kinematics<T: Real>(&self, data: &mut Data<T>, q: &DVector<T>) {
        forward_kinematics(&self.model, data, q);
        link_poses(&self.model, data);
    }

    /// [`RobotModel::kinematics`] for foot `f` alone: enough for
    /// [`RobotModel::foot_pose`] of that foot (and [`RobotModel::link_origin`]
    /// of `also`, a link such as its hip), a third of the work for a
    /// humanoid. Other links keep stale poses.
    pub fn foot_kinematics<T: Real>(
        &self,
        data: &mut Data<T>,
        q: &DVector<T>,
        f: usize,
        also: Option<humanoid_dynamics::LinkId>,
    ) {
        let foot = self.feet[f].contact.link;
        match also {
            Some(l) => link_poses_of(&self.model, data, q, &[foot, l]),
            None => link_poses_of(&self.model, data, q, &[foot]),
        }
    }

    /// World position of foot `f`'s reference point and the rotation of its
    /// link, after [`RobotModel::kinematics`] (or
    /// [`RobotModel::foot_kinematics`] of `f`).
    pub fn foot_pose<T: Real>(&self, data: &Data<T>, f: usize) -> (Vector3<T>, Matrix3<T>) {
        let foot = &self.feet[f];
        let x = &data.link_pose[foot.contact.link.0];
        let off: Vector3<T> = foot.contact.placement.trans.map(c);
        (x.rot * off + x.trans, x.rot)
    }

    /// The lowest point of the robot after [`RobotModel::kinematics`]: the
    /// lowest of every link's origin, every sole's four corners and every
    /// point foot's contact point, as `(height, what)`. The model keeps no
    /// collision geometry, so a link's origin stands for the link.
    pub fn lowest_point(&self, data: &Data<f64>) -> (f64, String) {
        let mut low = (f64::INFINITY, String::new());
        for (i, x) in data.link_pose.iter().enumerate() {
            if x.trans.z < low.0 {
                low = (x.trans.z, format!("link `{}`", self.model.links[i].name));
            }
        }
        for (f, foot) in self.feet.iter().enumerate() {
            let (p, rot) = self.foot_pose(data, f);
            let (lx, ly) = foot.sole.map_or((0.0, 0.0), |(lx, ly, _)| (lx, ly));
            for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
                let z = (p + rot * Vector3::new(0.5 * sx * lx, 0.5 * sy * ly, 0.0)).z;
                if z < low.0 {
                    let what = if foot.sole.is_some() {
                        format!("a sole corner of `{}`", foot.name)
                    } else {
                        format!("the contact point of `{}`", foot.name)
                    };
                    low = (z, what);
                }
            }
        }
        low
    }

    /// `(roll, pitch, yaw)` of the base (the model's root body) at `q`, as
    /// [`rpy`] measures them: from the unit quaternion `[x y z w]` in
    /// `q[3..7]` for a floating base; `[0, θ, 0]` with `θ = q[2]` for a
    /// planar one; zeros for a fixed base.
    pub fn base_rpy<T: Real>(&self, q: &DVector<T>) -> [T; 3] {
        let zero = T::zero();
        if self.planar {
            return [zero, q[2], zero];
        }
        if !self.floating {
            return [zero; 3];
        }
        quaternion_rpy(q[3], q[4], q[5], q[6])
    }

    /// The angles of `(roll, pitch, yaw)` an orientation cone bounds: all
    /// three, or the pitch alone in a planar model.
    pub fn cone_angles<'a, T: Real>(&self, a: &'a [T; 3]) -> &'a [T] {
        if self.planar { &a[1..2] } else { &a[..] }
    }

    /// World position of a link's origin after [`RobotModel::kinematics`].
    pub fn link_origin<T: Real>(&self, data: &Data<T>, l: humanoid_dynamics::LinkId) -> Vector3<T> {
        data.link_pose[l.0].trans
    }

    /// `q̇` from `(q, v)` (quaternion rates for a floating base).
    pub fn qdot<T: Real>(&self, q: &DVector<T>, v: &DVector<T>) -> DVector<T> {
        if self.nq == self.nv {
            return v.clone();
        }
        let mut out = DVector::zeros(self.nq);
        self.model.qdot(q, v, &mut out);
        out
    }

    /// Centre of mass at `q`.
    pub fn com<T: Real>(&self, data: &mut Data<T>, q: &DVector<T>) -> Vector3<T> {
        humanoid_dynamics::com::center_of_mass(&self.model, data, q)
    }

    /// Expands stacked contact forces of `contacts` into per-foot wrenches
    /// `[F_x F_y F_z T_x T_y T_z]` (zero in the unconstrained directions).
    pub fn wrenches<T: Real>(&self, contacts: &[usize], forces: &DVector<T>) -> Vec<[T; 6]> {
        let mut out = Vec::with_capacity(contacts.len());
        let mut r = 0;
        for &f in contacts {
            let mut w = [T::zero(); 6];
            for &i in &self.feet[f].rows {
                w[i] = forces[r];
                r += 1;
            }
            out.push(w);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn quaternion_angles_match_nalgebras_euler_angles() {
        for (r, p, y) in [
            (0.0, 0.0, 0.0),
            (0.1, -0.2, 0.3),
            (-0.4, 0.5, -1.2),
            (1.0, 0.2, 2.5),
        ] {
            let u = UnitQuaternion::from_euler_angles(r, p, y);
            let a: [f64; 3] = quaternion_rpy(u.i, u.j, u.k, u.w);
            let e = u.euler_angles();
            for (got, want) in a.iter().zip([e.0, e.1, e.2]) {
                assert!((got - want).abs() < 1e-12, "{a:?} {e:?}");
            }
            for (got, want) in a.iter().zip([r, p, y]) {
                assert!((got - want).abs() < 1e-12, "{a:?} vs {r} {p} {y}");
            }
        }
    }
}
