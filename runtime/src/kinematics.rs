//! Jacobi-task kinematics from `humanoid-dynamics` (paper eq. 7).
//!
//! The task coordinates are taken in the root (torso) frame: the model's
//! root is held at the identity pose, the measured joint angles are set,
//! and forward kinematics runs in a [`Data`] allocated once. For a point on
//! a link the linear rows of `humanoid_dynamics::jacobian::frame_jacobian`
//! (world-aligned, hence root-aligned here) are used; for the centre of
//! mass the columns of `humanoid_dynamics::com::com_jacobian`. Only the
//! columns of the task's joints are copied out: `J` is restricted to them
//! (eq. 7 with `q_a` the task's joints).

use humanoid_dynamics::{Data, LinkId, Model, RootJoint};
use nalgebra::{DVector, Matrix6xX, Vector3};

use crate::program::{Program, TaskPoint};
use crate::walker::{TaskKinematics, WalkerError};

enum Point {
    Link { link: LinkId, offset: Vector3<f64> },
    Com,
}

struct TaskCols {
    point: Point,
    /// Velocity index of each task joint.
    v_of: Vec<usize>,
}

/// [`TaskKinematics`] on a `humanoid-dynamics` model, real-time safe after
/// construction.
pub struct ModelKinematics {
    model: Model,
    data: Data<f64>,
    q: DVector<f64>,
    /// Model configuration index of each program joint.
    q_of: Vec<usize>,
    /// Model velocity index of each program joint.
    v_of: Vec<usize>,
    tasks: Vec<TaskCols>,
    /// 6 x nv frame Jacobian scratch.
    jac: Matrix6xX<f64>,
    /// The stance foot's link and contact point (link frame) of each half
    /// stride, for phase tracking.
    stance: Vec<(LinkId, Vector3<f64>)>,
}

impl ModelKinematics {
    /// Binds `program`'s joints and tasks to `model`'s links and joints.
    pub fn new(model: Model, program: &Program) -> Result<Self, WalkerError> {
        let mut q_of = Vec::with_capacity(program.joints.len());
        let mut v_of = Vec::with_capacity(program.joints.len());
        for j in &program.joints {
            let id = model
                .joint_id(&j.name)
                .ok_or_else(|| WalkerError::UnknownJoint(j.name.clone()))?;
            let (Some(iq), Some(iv)) = (model.q_index(id), model.v_index(id)) else {
                return Err(WalkerError::Invalid(format!(
                    "joint {} does not move",
                    j.name
                )));
            };
            q_of.push(iq);
            v_of.push(iv);
        }
        let mut tasks = Vec::new();
        for t in &program.compensation.tasks {
            let point = match &t.point {
                TaskPoint::Link { link, offset } => {
                    let id = model
                        .link_id(link)
                        .ok_or_else(|| WalkerError::Invalid(format!("unknown link {link}")))?;
                    Point::Link {
                        link: id,
                        offset: Vector3::from(*offset),
                    }
                }
                TaskPoint::CenterOfMass => Point::Com,
            };
            let mut v_of = Vec::new();
            for name in &t.joints {
                let iv = model
                    .joint_id(name)
                    .and_then(|id| model.v_index(id))
                    .ok_or_else(|| WalkerError::UnknownJoint(name.clone()))?;
                v_of.push(iv);
            }
            tasks.push(TaskCols { point, v_of });
        }
        let mut stance = Vec::new();
        for step in 0..2 {
            let Some(name) = program.stance_foot(step) else {
                break;
            };
            let link = model
                .link_id(name)
                .ok_or_else(|| WalkerError::Invalid(format!("unknown foot link {name}")))?;
            let center = program
                .feet
                .iter()
                .find(|f| f.link == name)
                .map_or([0.0; 3], |f| f.center);
            stance.push((link, Vector3::from(center)));
        }
        let data = Data::new(&model);
        let q = model.neutral();
        let jac = Matrix6xX::zeros(model.nv);
        Ok(Self {
            model,
            data,
            q,
            q_of,
            v_of,
            tasks,
            jac,
            stance,
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Writes the 6 x n frame Jacobian of the point `offset` on `link`
    /// (row-major, root frame) into `out`, its columns those of task
    /// `task`'s joints, or of every program joint for `None`.
    fn link_columns(
        &mut self,
        link: LinkId,
        offset: &Vector3<f64>,
        task: Option<usize>,
        out: &mut [f64],
    ) {
        humanoid_dynamics::jacobian::frame_jacobian(
            &self.model,
            &self.data,
            link,
            offset,
            &mut self.jac,
        );
        let cols = match task {
            Some(k) => &self.tasks[k].v_of,
            None => &self.v_of,
        };
        let n = cols.len();
        for (c, &iv) in cols.iter().enumerate() {
            for r in 0..6 {
                out[r * n + c] = self.jac[(r, iv)];
            }
        }
    }
}

impl TaskKinematics for ModelKinematics {
    fn set_configuration(&mut self, q: &[f64]) {
        for (&iq, &v) in self.q_of.iter().zip(q) {
            self.q[iq] = v;
        }
        if self.model.root == RootJoint::Floating {
            // Root at the identity: task coordinates in the root frame.
            for k in 0..6 {
                self.q[k] = 0.0;
            }
            self.q[6] = 1.0;
        }
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut self.data, &self.q);
    }

    fn stance_point(&mut self, step: usize) -> Option<[f64; 3]> {
        let &(link, offset) = self.stance.get(step)?;
        let p = humanoid_dynamics::jacobian::point_position(&self.model, &self.data, link, &offset);
        // A planar root is held at x = z = pitch = 0 (its neutral), so the
        // world frame is the root frame there too.
        Some([p[0], p[1], p[2]])
    }

    fn foot_jacobian(&mut self, step: usize, out: &mut [f64]) -> bool {
        let Some(&(link, offset)) = self.stance.get(step) else {
            return false;
        };
        self.link_columns(link, &offset, None, out);
        true
    }

    fn point_jacobian(&mut self, task: usize, out: &mut [f64]) {
        out.fill(0.0);
        let Some(t) = self.tasks.get(task) else {
            return;
        };
        let n = t.v_of.len();
        match t.point {
            Point::Link { link, offset } => self.link_columns(link, &offset, Some(task), out),
            Point::Com => {
                humanoid_dynamics::com::com_jacobian(&self.model, &mut self.data, &self.q);
                for (c, &iv) in t.v_of.iter().enumerate() {
                    for r in 0..3 {
                        out[r * n + c] = self.data.com_jacobian[(r, iv)];
                    }
                }
            }
        }
    }
}
