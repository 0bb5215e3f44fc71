//! The immutable multibody [`Model`] built from a URDF, and the preallocated
//! per-scalar workspace [`Data`].
//!
//! # Bodies, links and joints
//! A *link* is a URDF link: every link keeps its own frame. A *body* is a
//! rigid set of links that move together: the links welded by `fixed`
//! joints (and by joints held at a fixed value) are merged into the body of
//! their moving ancestor, their inertias summed in that body's frame.
//! Bodies are stored in topological order (a parent before its children),
//! each with the joint that connects it to its parent body.
//!
//! # Configuration `q` (length `nq`) and velocity `v` (length `nv`)
//! The root coordinates come first, then one coordinate per moving URDF
//! joint in depth-first tree order (children in document order). Revolute
//! and continuous joints: angle (rad), `q̇ = v`; prismatic: displacement
//! along the axis (m). `mimic` tags are ignored (independent coordinates).
//!
//! Root kinds ([`RootJoint`]):
//! - `Floating`: `q[0..3] = p_WB` (world position of the root link frame),
//!   `q[3..7] = [x, y, z, w]`, the unit quaternion of `R_WB`; `nv` part
//!   `v[0..3] = R_WB^T ṗ_WB` (linear velocity of the root origin in root
//!   frame coordinates), `v[3..6] = ω_B` (angular velocity in root frame
//!   coordinates). Then `q̇` is `ṗ = R ν`, `ξ̇ = ½ ξ ⊗ (ω_B, 0)`
//!   ([`Model::qdot`]), and [`Model::integrate`] is `X_WB(t+dt) =
//!   X_WB(t) exp(dt [ν; ω])` on SE(3).
//! - `Planar`: `q[0..3] = [x, z, θ]`, the root origin at `(x, 0, z)` and
//!   `R_WB = R_y(θ)` (pitch about world y); `v = q̇` (world-frame rates).
//!   Internally three massless virtual bodies (prismatic x, prismatic z,
//!   revolute y) carry the root link.
//! - `Fixed`: the root link frame is the world frame; no root coordinates.
//!
//! Generalised forces `τ` pair with `v`: for a floating root `τ[0..3]` is
//! the force and `τ[3..6]` the torque about the root origin, both in root
//! frame coordinates.
//!
//! # Physical checks
//! Errors (naming the link or joint): duplicate names, unknown parent or
//! child, a link with several parent joints, several roots or none (a
//! cycle), negative or non-finite mass, a rotational inertia that is not
//! positive semi-definite. Warnings (named link, in [`Model::warnings`]):
//! singular inertia of a massive link, zero mass with nonzero inertia,
//! principal moments that break the triangle inequality, a moving body that
//! carries no mass at all. In a planar model out-of-plane inertia does not
//! enter the dynamics, so degenerate planar inertias (`ixx = izz = 0`) are
//! accepted without a warning.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, Matrix6, RealField, Vector3, Vector6};

use crate::spatial::{Force, Inertia, Motion, Transform, matrix_to_quat, quat_to_matrix, skew};
use crate::urdf::{UrdfError, UrdfJointKind, UrdfLimit, UrdfRobot};

/// Index of a URDF link in [`Model::links`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);

/// Index of a URDF joint in [`Model::joints`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// Index of a moving body in [`Model::bodies`] (topological order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub usize);

/// How the URDF's root link is attached to the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootJoint {
    /// Free 6-DoF joint (nq 7, nv 6).
    Floating,
    /// Sagittal plane: x, z and pitch about y (nq = nv = 3).
    Planar,
    /// Root link welded to the world.
    Fixed,
}

/// Options of [`Model::from_urdf`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOptions {
    /// Root attachment.
    pub root: RootJoint,
    /// Joints held fixed, by URDF name, at the given value (rad or m); they
    /// weld their child like a `fixed` joint.
    pub held: Vec<(String, f64)>,
    /// Gravity in world coordinates (m/s²).
    pub gravity: [f64; 3],
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            root: RootJoint::Floating,
            held: Vec::new(),
            gravity: [0.0, 0.0, -9.81],
        }
    }
}

/// The joint connecting a body to its parent body (or to the world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BodyJoint {
    /// Root welded to the world (no coordinates).
    Fixed,
    /// Rotation about a unit axis given in the body frame.
    Revolute(Vector3<f64>),
    /// Translation along a unit axis given in the body frame.
    Prismatic(Vector3<f64>),
    /// Free joint, coordinates as the floating root (see module docs).
    Floating,
}

impl BodyJoint {
    /// Number of configuration coordinates.
    pub fn nq(&self) -> usize {
        match self {
            BodyJoint::Fixed => 0,
            BodyJoint::Revolute(_) | BodyJoint::Prismatic(_) => 1,
            BodyJoint::Floating => 7,
        }
    }
    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        match self {
            BodyJoint::Fixed => 0,
            BodyJoint::Revolute(_) | BodyJoint::Prismatic(_) => 1,
            BodyJoint::Floating => 6,
        }
    }
}

/// A moving body.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name: the URDF joint that moves it, or `root`, `root_x`, `root_z`,
    /// `root_pitch` for root joints.
    pub name: String,
    /// Parent body, `None` for the first body (attached to the world).
    pub parent: Option<BodyId>,
    /// Joint to the parent.
    pub joint: BodyJoint,
    /// `X_PJ`: pose of the joint frame (= body frame at zero joint value)
    /// in the parent body frame (world frame for the first body).
    pub placement: Transform<f64>,
    /// Spatial inertia of all links welded to this body, in body frame.
    pub inertia: Inertia<f64>,
    /// First configuration index.
    pub q_index: usize,
    /// First velocity index.
    pub v_index: usize,
    /// Children bodies.
    pub children: Vec<BodyId>,
    /// URDF links welded to this body (the first is the one the joint moves,
    /// for virtual root bodies this is empty).
    pub links: Vec<LinkId>,
    /// URDF joint moving this body (None for root joints).
    pub urdf_joint: Option<JointId>,
}

/// A URDF link with its place on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// Body the link is welded to.
    pub body: BodyId,
    /// `X_BL`: pose of the link frame in the body frame.
    pub placement: Transform<f64>,
    /// The link's own spatial inertia in the link frame.
    pub inertia: Inertia<f64>,
    /// URDF joint whose child this link is (None for the root link).
    pub parent_joint: Option<JointId>,
    /// The URDF's `<collision>` shapes, in the link frame.
    pub collisions: Vec<crate::urdf::UrdfCollision>,
}

/// A URDF joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// URDF type.
    pub kind: UrdfJointKind,
    /// Parent link.
    pub parent: LinkId,
    /// Child link.
    pub child: LinkId,
    /// Body it moves (None when fixed or held).
    pub body: Option<BodyId>,
    /// Value it is held at, when listed in [`ModelOptions::held`].
    pub held: Option<f64>,
    /// URDF limits.
    pub limit: Option<UrdfLimit>,
    /// Joint mimicked per the URDF (not enforced: independent coordinate).
    pub mimic: Option<String>,
}

/// Why a URDF could not become a [`Model`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// Reading the URDF failed.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// Two links share a name.
    #[error("link `{0}` is defined twice")]
    DuplicateLink(String),
    /// Two joints share a name.
    #[error("joint `{0}` is defined twice")]
    DuplicateJoint(String),
    /// A joint names a link that does not exist.
    #[error("joint `{joint}` names unknown {role} link `{link}`")]
    UnknownLink {
        /// Joint name.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of several joints.
    #[error("link `{link}` is the child of several joints: {joints:?}")]
    SeveralParents {
        /// Link name.
        link: String,
        /// Joint names.
        joints: Vec<String>,
    },
    /// Several links have no parent joint.
    #[error("the robot has several root links: {0:?}")]
    SeveralRoots(Vec<String>),
    /// Links not reachable from the root (a kinematic loop).
    #[error("kinematic cycle through links {0:?}")]
    Cycle(Vec<String>),
    /// No link at all.
    #[error("the robot has no links")]
    Empty,
    /// A link's mass is negative or not finite.
    #[error("link `{link}` has invalid mass {mass}")]
    BadMass {
        /// Link name.
        link: String,
        /// The mass.
        mass: f64,
    },
    /// A link's inertia matrix is not positive semi-definite (or not finite).
    #[error(
        "link `{link}`: inertia is not positive semi-definite (smallest principal moment {min_moment})"
    )]
    InertiaNotPsd {
        /// Link name.
        link: String,
        /// Smallest eigenvalue.
        min_moment: f64,
    },
    /// A moving joint has a zero (or non-finite) axis.
    #[error("joint `{0}` has a zero or invalid axis")]
    BadAxis(String),
    /// A held joint is unknown.
    #[error("held joint `{0}` does not exist")]
    UnknownHeldJoint(String),
    /// A held joint is not a 1-DoF joint.
    #[error("held joint `{0}` is not revolute, continuous or prismatic")]
    HeldNotMovable(String),
    /// A joint type the dynamics does not model inside the tree.
    #[error("joint `{joint}`: type {kind} is not supported inside the tree")]
    Unsupported {
        /// Joint name.
        joint: String,
        /// Type.
        kind: String,
    },
}

/// The immutable multibody model. Build with [`Model::from_urdf`].
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Robot name.
    pub name: String,
    /// Root attachment.
    pub root: RootJoint,
    /// Gravity in world coordinates (m/s²).
    pub gravity: Vector3<f64>,
    /// Moving bodies in topological order.
    pub bodies: Vec<Body>,
    /// URDF links in document order.
    pub links: Vec<Link>,
    /// URDF joints in document order.
    pub joints: Vec<Joint>,
    /// Problems tolerated while building (URDF reader warnings included).
    pub warnings: Vec<String>,
    /// Configuration dimension.
    pub nq: usize,
    /// Velocity dimension.
    pub nv: usize,
    /// The URDF root link.
    pub root_link: LinkId,
    /// Total mass (kg).
    pub total_mass: f64,
    /// Armature per velocity index (kg m², or kg for a prismatic joint):
    /// the reflected rotor inertia `G² J_rotor` of a geared drive, which
    /// adds to the diagonal of `M(q)` and `armature_i q̈_i` to the joint
    /// torque. Zero from the URDF (which has no such field); set it with
    /// [`Model::set_armature`].
    pub armature: Vec<f64>,
    link_by_name: HashMap<String, LinkId>,
    joint_by_name: HashMap<String, JointId>,
    /// For each velocity index, the body owning it.
    pub(crate) v_body: Vec<usize>,
}

struct Tree<'a> {
    robot: &'a UrdfRobot,
    children: Vec<Vec<usize>>,
    held: HashMap<usize, f64>,
}

fn urdf_pose(xyz: [f64; 3], rpy: [f64; 3]) -> Transform<f64> {
    Transform::new(crate::spatial::rpy_to_matrix(rpy), Vector3::from(xyz))
}

impl Model {
    /// Sets the armature of the URDF joint `joint` (see
    /// [`Model::armature`]); `false` if it is not a moving (neither fixed
    /// nor held) revolute, continuous or prismatic joint, or `value` is
    /// negative or not finite.
    pub fn set_armature(&mut self, joint: &str, value: f64) -> bool {
        if !(value >= 0.0 && value.is_finite()) {
            return false;
        }
        let Some(body) = self.joint_id(joint).and_then(|j| self.joints[j.0].body) else {
            return false;
        };
        let b = &self.bodies[body.0];
        if !matches!(b.joint, BodyJoint::Revolute(_) | BodyJoint::Prismatic(_)) {
            return false;
        }
        self.armature[b.v_index] = value;
        true
    }

    /// Reads a URDF file and builds the model.
    pub fn from_urdf_file(
        path: &std::path::Path,
        opts: &ModelOptions,
    ) -> Result<Model, ModelError> {
        let robot = crate::urdf::read_urdf(path)?;
        Model::from_urdf(&robot, opts)
    }

    /// Builds the model from a URDF description (see module docs for the
    /// checks and conventions).
    pub fn from_urdf(robot: &UrdfRobot, opts: &ModelOptions) -> Result<Model, ModelError> {
        let mut link_by_name = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_by_name.insert(l.name.clone(), LinkId(i)).is_some() {
                return Err(ModelError::DuplicateLink(l.name.clone()));
            }
        }
        if robot.links.is_empty() {
            return Err(ModelError::Empty);
        }
        let mut joint_by_name = HashMap::new();
        for (i, j) in robot.joints.iter().enumerate() {
            if joint_by_name.insert(j.name.clone(), JointId(i)).is_some() {
                return Err(ModelError::DuplicateJoint(j.name.clone()));
            }
        }
        let nl = robot.links.len();
        let mut parent_joints: Vec<Vec<usize>> = vec![Vec::new(); nl];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); nl];
        let mut joint_links = Vec::with_capacity(robot.joints.len());
        for (ji, j) in robot.joints.iter().enumerate() {
            let find = |name: &str, role: &'static str| {
                link_by_name
                    .get(name)
                    .copied()
                    .ok_or_else(|| ModelError::UnknownLink {
                        joint: j.name.clone(),
                        role,
                        link: name.to_string(),
                    })
            };
            let p = find(&j.parent, "parent")?;
            let c = find(&j.child, "child")?;
            parent_joints[c.0].push(ji);
            children[p.0].push(ji);
            joint_links.push((p, c));
        }
        for (li, pj) in parent_joints.iter().enumerate() {
            if pj.len() > 1 {
                return Err(ModelError::SeveralParents {
                    link: robot.links[li].name.clone(),
                    joints: pj.iter().map(|&j| robot.joints[j].name.clone()).collect(),
                });
            }
        }
        let roots: Vec<usize> = (0..nl).filter(|&l| parent_joints[l].is_empty()).collect();
        if roots.len() > 1 {
            return Err(ModelError::SeveralRoots(
                roots.iter().map(|&l| robot.links[l].name.clone()).collect(),
            ));
        }
        let Some(&root) = roots.first() else {
            return Err(ModelError::Cycle(
                robot.links.iter().map(|l| l.name.clone()).collect(),
            ));
        };

        let mut held = HashMap::new();
        for (name, value) in &opts.held {
            let Some(&JointId(j)) = joint_by_name.get(name) else {
                return Err(ModelError::UnknownHeldJoint(name.clone()));
            };
            match robot.joints[j].kind {
                UrdfJointKind::Revolute | UrdfJointKind::Continuous | UrdfJointKind::Prismatic => {
                    held.insert(j, *value);
                }
                _ => return Err(ModelError::HeldNotMovable(name.clone())),
            }
        }

        let mut warnings = robot.warnings.clone();
        let planar = opts.root == RootJoint::Planar;
        let mut link_inertias = Vec::with_capacity(nl);
        for l in &robot.links {
            link_inertias.push(check_inertial(l, planar, &mut warnings)?);
        }

        let mut model = Model {
            name: robot.name.clone(),
            root: opts.root,
            gravity: Vector3::from(opts.gravity),
            bodies: Vec::new(),
            links: Vec::with_capacity(nl),
            joints: Vec::with_capacity(robot.joints.len()),
            warnings: Vec::new(),
            nq: 0,
            nv: 0,
            root_link: LinkId(root),
            total_mass: 0.0,
            armature: Vec::new(),
            link_by_name,
            joint_by_name,
            v_body: Vec::new(),
        };
        for (ji, j) in robot.joints.iter().enumerate() {
            model.joints.push(Joint {
                name: j.name.clone(),
                kind: j.kind,
                parent: joint_links[ji].0,
                child: joint_links[ji].1,
                body: None,
                held: held.get(&ji).copied(),
                limit: j.limit.clone(),
                mimic: j.mimic.clone(),
            });
        }
        // Placeholder link records, filled during the traversal.
        for (li, l) in robot.links.iter().enumerate() {
            model.links.push(Link {
                name: l.name.clone(),
                body: BodyId(usize::MAX),
                placement: Transform::identity(),
                inertia: link_inertias[li],
                parent_joint: parent_joints[li].first().map(|&j| JointId(j)),
                collisions: l.collisions.clone(),
            });
        }

        // Root bodies.
        let root_body = match opts.root {
            RootJoint::Floating => model.push_body(
                "root".into(),
                None,
                BodyJoint::Floating,
                Transform::identity(),
                None,
            ),
            RootJoint::Fixed => model.push_body(
                "root".into(),
                None,
                BodyJoint::Fixed,
                Transform::identity(),
                None,
            ),
            RootJoint::Planar => {
                let x = model.push_body(
                    "root_x".into(),
                    None,
                    BodyJoint::Prismatic(Vector3::x()),
                    Transform::identity(),
                    None,
                );
                let z = model.push_body(
                    "root_z".into(),
                    Some(x),
                    BodyJoint::Prismatic(Vector3::z()),
                    Transform::identity(),
                    None,
                );
                model.push_body(
                    "root_pitch".into(),
                    Some(z),
                    BodyJoint::Revolute(Vector3::y()),
                    Transform::identity(),
                    None,
                )
            }
        };
        let tree = Tree {
            robot,
            children,
            held,
        };
        let mut visited = vec![false; nl];
        model.attach(&tree, root, root_body, Transform::identity(), &mut visited)?;
        if visited.iter().any(|v| !v) {
            return Err(ModelError::Cycle(
                (0..nl)
                    .filter(|&l| !visited[l])
                    .map(|l| robot.links[l].name.clone())
                    .collect(),
            ));
        }
        model.finish(&mut warnings);
        model.warnings = warnings;
        model.armature = vec![0.0; model.nv];
        Ok(model)
    }

    fn push_body(
        &mut self,
        name: String,
        parent: Option<BodyId>,
        joint: BodyJoint,
        placement: Transform<f64>,
        urdf_joint: Option<JointId>,
    ) -> BodyId {
        let id = BodyId(self.bodies.len());
        self.bodies.push(Body {
            name,
            parent,
            joint,
            placement,
            inertia: Inertia::zero(),
            q_index: self.nq,
            v_index: self.nv,
            children: Vec::new(),
            links: Vec::new(),
            urdf_joint,
        });
        for _ in 0..joint.nv() {
            self.v_body.push(id.0);
        }
        self.nq += joint.nq();
        self.nv += joint.nv();
        if let Some(p) = parent {
            self.bodies[p.0].children.push(id);
        }
        id
    }

    /// Puts `link` on `body` at pose `x_bl` and recurses into its children.
    fn attach(
        &mut self,
        tree: &Tree<'_>,
        link: usize,
        body: BodyId,
        x_bl: Transform<f64>,
        visited: &mut [bool],
    ) -> Result<(), ModelError> {
        visited[link] = true;
        self.links[link].body = body;
        self.links[link].placement = x_bl;
        let inertia = x_bl.act_inertia(&self.links[link].inertia);
        self.bodies[body.0].inertia += inertia;
        self.bodies[body.0].links.push(LinkId(link));
        for &ji in &tree.children[link] {
            let j = &tree.robot.joints[ji];
            let child = self.joints[ji].child.0;
            let x_pj = x_bl.compose(&urdf_pose(j.origin_xyz, j.origin_rpy));
            let axis = Vector3::from(j.axis);
            let moving = matches!(
                j.kind,
                UrdfJointKind::Revolute | UrdfJointKind::Continuous | UrdfJointKind::Prismatic
            );
            let norm = axis.norm();
            if moving && !(norm.is_finite() && norm > 1e-12) {
                return Err(ModelError::BadAxis(j.name.clone()));
            }
            let unit = axis / norm;
            let revolute = j.kind != UrdfJointKind::Prismatic;
            match (j.kind, tree.held.get(&ji)) {
                (UrdfJointKind::Fixed, _) => self.attach(tree, child, body, x_pj, visited)?,
                (_, Some(&value)) if moving => {
                    let x_j = if revolute {
                        Transform::new(crate::spatial::axis_angle(&unit, value), Vector3::zeros())
                    } else {
                        Transform::new(Matrix3::identity(), unit * value)
                    };
                    self.attach(tree, child, body, x_pj.compose(&x_j), visited)?;
                }
                _ if moving => {
                    let bj = if revolute {
                        BodyJoint::Revolute(unit)
                    } else {
                        BodyJoint::Prismatic(unit)
                    };
                    let b = self.push_body(j.name.clone(), Some(body), bj, x_pj, Some(JointId(ji)));
                    self.joints[ji].body = Some(b);
                    self.attach(tree, child, b, Transform::identity(), visited)?;
                }
                (UrdfJointKind::Floating, _) => {
                    let b = self.push_body(
                        j.name.clone(),
                        Some(body),
                        BodyJoint::Floating,
                        x_pj,
                        Some(JointId(ji)),
                    );
                    self.joints[ji].body = Some(b);
                    self.attach(tree, child, b, Transform::identity(), visited)?;
                }
                _ => {
                    return Err(ModelError::Unsupported {
                        joint: j.name.clone(),
                        kind: format!("{:?}", j.kind).to_lowercase(),
                    });
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self, warnings: &mut Vec<String>) {
        self.total_mass = self.links.iter().map(|l| l.inertia.mass).sum();
        // Subtree masses: a moving body whose subtree carries no mass makes
        // the mass matrix singular.
        let mut sub = vec![0.0; self.bodies.len()];
        for b in (0..self.bodies.len()).rev() {
            sub[b] += self.bodies[b].inertia.mass;
            if let Some(p) = self.bodies[b].parent {
                sub[p.0] += sub[b];
            }
        }
        for (b, body) in self.bodies.iter().enumerate() {
            if body.joint.nv() > 0 && sub[b] <= 0.0 {
                warnings.push(format!(
                    "joint `{}` moves no mass: the mass matrix is singular",
                    body.name
                ));
            }
        }
    }

    /// Link id by URDF name.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.link_by_name.get(name).copied()
    }

    /// Joint id by URDF name.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joint_by_name.get(name).copied()
    }

    /// Configuration index of a moving joint (None when fixed or held).
    pub fn q_index(&self, j: JointId) -> Option<usize> {
        self.joints[j.0].body.map(|b| self.bodies[b.0].q_index)
    }

    /// Velocity index of a moving joint (None when fixed or held).
    pub fn v_index(&self, j: JointId) -> Option<usize> {
        self.joints[j.0].body.map(|b| self.bodies[b.0].v_index)
    }

    /// Names of the moving URDF joints in coordinate order (root excluded).
    pub fn moving_joint_names(&self) -> Vec<&str> {
        self.bodies
            .iter()
            .filter_map(|b| b.urdf_joint.map(|j| self.joints[j.0].name.as_str()))
            .collect()
    }

    /// Number of root coordinates in `q` (7 floating, 3 planar, 0 fixed).
    pub fn root_nq(&self) -> usize {
        match self.root {
            RootJoint::Floating => 7,
            RootJoint::Planar => 3,
            RootJoint::Fixed => 0,
        }
    }

    /// Number of root coordinates in `v` (6 floating, 3 planar, 0 fixed).
    pub fn root_nv(&self) -> usize {
        match self.root {
            RootJoint::Floating => 6,
            RootJoint::Planar => 3,
            RootJoint::Fixed => 0,
        }
    }

    /// Which bodies lie on the paths from the root to `links` (indexed like
    /// [`Model::bodies`]): the bodies a pass restricted to those links
    /// visits, in the stored parent-first order.
    pub(crate) fn chain_mask(&self, links: &[LinkId]) -> Vec<bool> {
        let mut need = vec![false; self.bodies.len()];
        for l in links {
            let mut b = Some(self.links[l.0].body);
            while let Some(id) = b {
                if need[id.0] {
                    break;
                }
                need[id.0] = true;
                b = self.bodies[id.0].parent;
            }
        }
        need
    }

    /// The neutral configuration: zero joints, root at the origin with
    /// identity orientation.
    pub fn neutral<T: RealField + Copy>(&self) -> DVector<T> {
        let mut q = DVector::zeros(self.nq);
        for b in &self.bodies {
            if b.joint == BodyJoint::Floating {
                q[b.q_index + 6] = T::one();
            }
        }
        q
    }

    /// Normalises every quaternion of `q` in place.
    pub fn normalize<T: RealField + Copy>(&self, q: &mut DVector<T>) {
        for b in &self.bodies {
            if b.joint == BodyJoint::Floating {
                let i = b.q_index + 3;
                let n =
                    (q[i] * q[i] + q[i + 1] * q[i + 1] + q[i + 2] * q[i + 2] + q[i + 3] * q[i + 3])
                        .sqrt();
                for k in 0..4 {
                    q[i + k] /= n;
                }
            }
        }
    }

    /// `q̇(q, v)` (length nq), the time derivative of the configuration
    /// under velocity `v` (length nv); see module docs. Writes into `qdot`.
    pub fn qdot<T: RealField + Copy>(&self, q: &DVector<T>, v: &DVector<T>, qdot: &mut DVector<T>) {
        let half: T = nalgebra::convert(0.5);
        for b in &self.bodies {
            let (iq, iv) = (b.q_index, b.v_index);
            match b.joint {
                BodyJoint::Fixed => {}
                BodyJoint::Revolute(_) | BodyJoint::Prismatic(_) => qdot[iq] = v[iv],
                BodyJoint::Floating => {
                    let (x, y, z, w) = (q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
                    let r = quat_to_matrix(x, y, z, w);
                    let nu = Vector3::new(v[iv], v[iv + 1], v[iv + 2]);
                    let om = Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]);
                    let pd = r * nu;
                    let u = Vector3::new(x, y, z);
                    let ud = (om * w + u.cross(&om)) * half;
                    let wd = -u.dot(&om) * half;
                    for k in 0..3 {
                        qdot[iq + k] = pd[k];
                        qdot[iq + 3 + k] = ud[k];
                    }
                    qdot[iq + 6] = wd;
                }
            }
        }
    }

    /// `q ⊕ v dt`: integrates the constant velocity `v` (length nv) for
    /// `dt` seconds from `q` (length nq) and writes the result to `out`
    /// (exact on SE(3) for free joints; the quaternion is renormalised).
    pub fn integrate<T: RealField + Copy>(
        &self,
        q: &DVector<T>,
        v: &DVector<T>,
        dt: T,
        out: &mut DVector<T>,
    ) {
        for b in &self.bodies {
            let (iq, iv) = (b.q_index, b.v_index);
            match b.joint {
                BodyJoint::Fixed => {}
                BodyJoint::Revolute(_) | BodyJoint::Prismatic(_) => out[iq] = q[iq] + v[iv] * dt,
                BodyJoint::Floating => {
                    let quat = [q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]];
                    let r = quat_to_matrix(quat[0], quat[1], quat[2], quat[3]);
                    let nu = Vector3::new(v[iv], v[iv + 1], v[iv + 2]) * dt;
                    let phi = Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]) * dt;
                    let (dq, dp) = se3_exp(&nu, &phi);
                    let p = Vector3::new(q[iq], q[iq + 1], q[iq + 2]) + r * dp;
                    let n = quat_mul(quat, dq);
                    let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2] + n[3] * n[3]).sqrt();
                    for k in 0..3 {
                        out[iq + k] = p[k];
                    }
                    for k in 0..4 {
                        out[iq + 3 + k] = n[k] / norm;
                    }
                }
            }
        }
    }

    /// Root configuration `q[0..7]` from a world pose (floating root only):
    /// `p_WB` and `R_WB`.
    pub fn set_floating_root(
        &self,
        q: &mut DVector<f64>,
        p_wb: &Vector3<f64>,
        r_wb: &Matrix3<f64>,
    ) {
        let quat = matrix_to_quat(r_wb);
        for k in 0..3 {
            q[k] = p_wb[k];
        }
        for k in 0..4 {
            q[3 + k] = quat[k];
        }
    }
}

/// `exp` of the body twist `[ν; φ]` (already times dt): the quaternion
/// `[x, y, z, w]` of `exp([φ]×)` and the translation `V(φ) ν`.
fn se3_exp<T: RealField + Copy>(nu: &Vector3<T>, phi: &Vector3<T>) -> ([T; 4], Vector3<T>) {
    let one = T::one();
    let half: T = nalgebra::convert(0.5);
    let th2 = phi.norm_squared();
    let k = skew(phi);
    let (s_half_over_th, c_half, a, b);
    if th2 < nalgebra::convert(1e-12) {
        // Taylor series; exact to round-off at this size.
        s_half_over_th = half - th2 / nalgebra::convert(48.0);
        c_half = one - th2 / nalgebra::convert(8.0);
        a = half - th2 / nalgebra::convert(24.0);
        b = one / nalgebra::convert(6.0) - th2 / nalgebra::convert(120.0);
    } else {
        let th = th2.sqrt();
        let (s, c) = th.sin_cos();
        let (sh, ch) = (th * half).sin_cos();
        s_half_over_th = sh / th;
        c_half = ch;
        a = (one - c) / th2;
        b = (th - s) / (th2 * th);
    }
    let v = Matrix3::identity() + k * a + k * k * b;
    let u = phi * s_half_over_th;
    ([u.x, u.y, u.z, c_half], v * nu)
}

/// Hamilton product of quaternions `[x, y, z, w]`.
fn quat_mul<T: RealField + Copy>(a: [T; 4], b: [T; 4]) -> [T; 4] {
    let ua = Vector3::new(a[0], a[1], a[2]);
    let ub = Vector3::new(b[0], b[1], b[2]);
    let u = ub * a[3] + ua * b[3] + ua.cross(&ub);
    [u.x, u.y, u.z, a[3] * b[3] - ua.dot(&ub)]
}

/// Checks one link's inertial and returns its spatial inertia in the link frame.
fn check_inertial(
    l: &crate::urdf::UrdfLink,
    planar: bool,
    warnings: &mut Vec<String>,
) -> Result<Inertia<f64>, ModelError> {
    let Some(i) = &l.inertial else {
        return Ok(Inertia::zero());
    };
    if !(i.mass.is_finite() && i.mass >= 0.0) {
        return Err(ModelError::BadMass {
            link: l.name.clone(),
            mass: i.mass,
        });
    }
    let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
    let ic = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    if ic.iter().any(|x| !x.is_finite())
        || !i
            .origin_xyz
            .iter()
            .chain(&i.origin_rpy)
            .all(|x| x.is_finite())
    {
        return Err(ModelError::InertiaNotPsd {
            link: l.name.clone(),
            min_moment: f64::NAN,
        });
    }
    let eig = ic.symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.max());
    let scale = hi.abs().max(ic.abs().max());
    let tol = 1e-9 * scale;
    if lo < -tol.max(1e-15) {
        return Err(ModelError::InertiaNotPsd {
            link: l.name.clone(),
            min_moment: lo,
        });
    }
    if i.mass == 0.0 && scale > 0.0 {
        warnings.push(format!(
            "link `{}` has zero mass but nonzero inertia",
            l.name
        ));
    } else if !planar && i.mass > 0.0 {
        if lo <= tol {
            warnings.push(format!(
                "link `{}` has a singular inertia (principal moments {:.3e}, {:.3e}, {:.3e})",
                l.name, eig[0], eig[1], eig[2]
            ));
        }
        let s = eig.sum();
        if (0..3).any(|k| 2.0 * eig[k] > s + tol) {
            warnings.push(format!(
                "link `{}`: principal moments {:.3e}, {:.3e}, {:.3e} break the triangle inequality",
                l.name, eig[0], eig[1], eig[2]
            ));
        }
    }
    let r = crate::spatial::rpy_to_matrix(i.origin_rpy);
    Ok(Inertia::from_com(
        i.mass,
        Vector3::from(i.origin_xyz),
        r * ic * r.transpose(),
    ))
}

/// Preallocated workspace of the algorithms at scalar `T`. Create one per
/// model and scalar with [`Data::new`]; every algorithm writes its results
/// here (fields documented with frames) and allocates nothing.
#[derive(Debug, Clone)]
pub struct Data<T: RealField + Copy> {
    /// Per body: `X_PJ` at scalar T (model constant).
    pub(crate) placement: Vec<Transform<T>>,
    /// Per body: spatial inertia in body frame at scalar T (model constant).
    pub(crate) inertia: Vec<Inertia<T>>,
    /// Per body: joint axis in body frame at scalar T (zero when none).
    pub(crate) axis: Vec<Vector3<T>>,
    /// Per body: which coordinate axis the joint axis is, and its sign.
    pub(crate) axis_kind: Vec<crate::kinematics::AxisKind>,
    pub(crate) axis_negative: Vec<bool>,
    /// Per link: `X_BL` at scalar T (model constant).
    pub(crate) link_placement: Vec<Transform<T>>,
    /// Gravity in world coordinates.
    pub(crate) gravity: Vector3<T>,
    /// Per body: `X_PB(q)`, pose of the body in its parent body (world for
    /// the first body).
    pub x_parent: Vec<Transform<T>>,
    /// Per body: `X_WB(q)`, pose of the body frame in the world.
    pub x_world: Vec<Transform<T>>,
    /// Per link: `X_WL(q)`, pose of the link frame in the world (after
    /// [`crate::kinematics::link_poses`]).
    pub link_pose: Vec<Transform<T>>,
    /// Per body: spatial velocity in body coordinates.
    pub v: Vec<Motion<T>>,
    /// Per body: spatial acceleration in body coordinates (in RNEA it
    /// includes the gravity offset `-g`).
    pub a: Vec<Motion<T>>,
    /// Per body: the RNEA force transmitted by its joint, body coordinates.
    pub f: Vec<Force<T>>,
    /// Generalised forces (nv) from RNEA / nonlinear effects.
    pub tau: DVector<T>,
    /// Accelerations (nv) from ABA.
    pub qdd: DVector<T>,
    /// Joint-space mass matrix (nv × nv) from CRBA, both triangles filled.
    pub mass_matrix: DMatrix<T>,
    /// Centre of mass in world coordinates.
    pub com: Vector3<T>,
    /// Centre-of-mass Jacobian (3 × nv), world coordinates.
    pub com_jacobian: Matrix3xX<T>,
    /// Per body: composite rigid-body inertia (CRBA) in body coordinates.
    pub(crate) composite: Vec<Inertia<T>>,
    /// Per body: articulated inertia (ABA) in body coordinates.
    pub(crate) art_inertia: Vec<Matrix6<T>>,
    /// Per body: articulated bias force (ABA).
    pub(crate) art_bias: Vec<Force<T>>,
    /// Per body: velocity-product acceleration `v × S q̇` (ABA).
    pub(crate) bias_acc: Vec<Motion<T>>,
    /// Per body, 1-DoF joints: `U = I^A S`.
    pub(crate) u_vec: Vec<Vector6<T>>,
    /// Per body, 1-DoF joints: `1 / (S^T U)`.
    pub(crate) d_inv: Vec<T>,
    /// Per body, 1-DoF joints: `u = τ − S^T p^A`.
    pub(crate) u_scalar: Vec<T>,
    /// Per body, free joints: `(I^A)^{-1}`.
    pub(crate) d_inv6: Vec<Matrix6<T>>,
    /// Per body, free joints: `u = τ − p^A` as 6-vector.
    pub(crate) u6: Vec<Vector6<T>>,
    /// Per body: subtree mass and subtree first moment (world) for CoM.
    pub(crate) sub_mass: Vec<T>,
    pub(crate) sub_moment: Vec<Vector3<T>>,
}

impl<T: RealField + Copy> Data<T> {
    /// Allocates the workspace for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies.len();
        let axis = model
            .bodies
            .iter()
            .map(|b| match b.joint {
                BodyJoint::Revolute(a) | BodyJoint::Prismatic(a) => a.map(nalgebra::convert),
                _ => Vector3::zeros(),
            })
            .collect();
        let kinds: Vec<_> = model
            .bodies
            .iter()
            .map(|b| match b.joint {
                BodyJoint::Revolute(a) | BodyJoint::Prismatic(a) => {
                    crate::kinematics::classify_axis(&a)
                }
                _ => (crate::kinematics::AxisKind::General, false),
            })
            .collect();
        Data {
            axis_kind: kinds.iter().map(|k| k.0).collect(),
            axis_negative: kinds.iter().map(|k| k.1).collect(),
            placement: model
                .bodies
                .iter()
                .map(|b| Transform::cast_from(&b.placement))
                .collect(),
            inertia: model
                .bodies
                .iter()
                .map(|b| Inertia::cast_from(&b.inertia))
                .collect(),
            axis,
            link_placement: model
                .links
                .iter()
                .map(|l| Transform::cast_from(&l.placement))
                .collect(),
            gravity: model.gravity.map(nalgebra::convert),
            x_parent: vec![Transform::identity(); nb],
            x_world: vec![Transform::identity(); nb],
            link_pose: vec![Transform::identity(); model.links.len()],
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            tau: DVector::zeros(model.nv),
            qdd: DVector::zeros(model.nv),
            mass_matrix: DMatrix::zeros(model.nv, model.nv),
            com: Vector3::zeros(),
            com_jacobian: Matrix3xX::zeros(model.nv),
            composite: vec![Inertia::zero(); nb],
            art_inertia: vec![Matrix6::zeros(); nb],
            art_bias: vec![Force::zero(); nb],
            bias_acc: vec![Motion::zero(); nb],
            u_vec: vec![Vector6::zeros(); nb],
            d_inv: vec![T::zero(); nb],
            u_scalar: vec![T::zero(); nb],
            d_inv6: vec![Matrix6::zeros(); nb],
            u6: vec![Vector6::zeros(); nb],
            sub_mass: vec![T::zero(); nb],
            sub_moment: vec![Vector3::zeros(); nb],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::urdf::parse_urdf;

    fn chain(extra: &str) -> String {
        format!(
            r#"<robot name="c">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.1"/></inertial></link>
  <link name="c"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="w" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0.1 0 0.4"/></joint>
  {extra}
</robot>"#
        )
    }

    fn build(xml: &str, opts: &ModelOptions) -> Result<Model, ModelError> {
        Model::from_urdf(&parse_urdf(xml).expect("test URDF parses"), opts)
    }

    #[test]
    fn welds_and_indices() {
        let m = build(&chain(""), &ModelOptions::default()).expect("chain builds");
        assert_eq!((m.nq, m.nv), (8, 7));
        assert_eq!(m.bodies.len(), 2);
        let j1 = m.joint_id("j1").expect("j1");
        assert_eq!((m.q_index(j1), m.v_index(j1)), (Some(7), Some(6)));
        let c = m.link_id("c").expect("c");
        assert_eq!(m.links[c.0].body, BodyId(1));
        assert_eq!(m.bodies[1].inertia.mass, 2.5);
        // Merged first moment: 2 kg at z 0.2 plus 0.5 kg at (0.1, 0, 0.4).
        assert!((m.bodies[1].inertia.h - Vector3::new(0.05, 0.0, 0.6)).norm() < 1e-15);
        assert!((m.total_mass - 3.5).abs() < 1e-15);
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);

        let planar = ModelOptions {
            root: RootJoint::Planar,
            ..ModelOptions::default()
        };
        let m = build(&chain(""), &planar).expect("planar builds");
        assert_eq!((m.nq, m.nv), (4, 4));
        let held = ModelOptions {
            root: RootJoint::Fixed,
            held: vec![("j1".into(), 0.3)],
            ..ModelOptions::default()
        };
        let m = build(&chain(""), &held).expect("held builds");
        assert_eq!((m.nq, m.nv), (0, 0));
        assert_eq!(m.q_index(m.joint_id("j1").expect("j1")), None);
    }

    #[test]
    fn tree_errors_name_the_culprit() {
        let opts = ModelOptions::default();
        let e = build(
            &chain(r#"<joint name="x" type="fixed"><parent link="zz"/><child link="c"/></joint>"#),
            &opts,
        );
        assert_eq!(
            e,
            Err(ModelError::UnknownLink {
                joint: "x".into(),
                role: "parent",
                link: "zz".into()
            })
        );
        let e = build(
            &chain(r#"<joint name="x" type="fixed"><parent link="a"/><child link="c"/></joint>"#),
            &opts,
        );
        assert_eq!(
            e,
            Err(ModelError::SeveralParents {
                link: "c".into(),
                joints: vec!["w".into(), "x".into()]
            })
        );
        let e = build(&chain(r#"<link name="d"/><link name="e"/>"#), &opts);
        assert_eq!(
            e,
            Err(ModelError::SeveralRoots(vec![
                "a".into(),
                "d".into(),
                "e".into()
            ]))
        );
        let e = build(
            &chain(
                r#"<link name="d"/><link name="e"/>
                <joint name="x" type="fixed"><parent link="d"/><child link="e"/></joint>
                <joint name="y" type="fixed"><parent link="e"/><child link="d"/></joint>"#,
            ),
            &opts,
        );
        assert_eq!(e, Err(ModelError::Cycle(vec!["d".into(), "e".into()])));
        let e = build(
            &chain("").replace(r#"mass value="2""#, r#"mass value="-2""#),
            &opts,
        );
        assert_eq!(
            e,
            Err(ModelError::BadMass {
                link: "b".into(),
                mass: -2.0
            })
        );
        let bad = chain("").replace(r#"ixx="0.2" ixy="0""#, r#"ixx="0.2" ixy="0.5""#);
        assert!(
            matches!(build(&bad, &opts), Err(ModelError::InertiaNotPsd { link, .. }) if link == "b")
        );
        let held = ModelOptions {
            held: vec![("nope".into(), 0.0)],
            ..ModelOptions::default()
        };
        assert_eq!(
            build(&chain(""), &held),
            Err(ModelError::UnknownHeldJoint("nope".into()))
        );
    }

    #[test]
    fn warnings_name_the_link() {
        let xml = chain(
            r#"<link name="d"><inertial><mass value="0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
            <link name="e"><inertial><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0"/></inertial></link>
            <link name="f"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.5"/></inertial></link>
            <joint name="x" type="fixed"><parent link="c"/><child link="d"/></joint>
            <joint name="y" type="fixed"><parent link="c"/><child link="e"/></joint>
            <joint name="z" type="fixed"><parent link="c"/><child link="f"/></joint>"#,
        );
        let m = build(&xml, &ModelOptions::default()).expect("loads with warnings");
        let w = m.warnings.join("\n");
        assert!(
            w.contains("link `d` has zero mass but nonzero inertia"),
            "{w}"
        );
        assert!(w.contains("link `e` has a singular inertia"), "{w}");
        assert!(w.contains("link `e`: principal moments"), "{w}");
        assert!(w.contains("link `f`: principal moments"), "{w}");
        assert_eq!(m.warnings.len(), 4, "{w}");
        let planar = ModelOptions {
            root: RootJoint::Planar,
            ..ModelOptions::default()
        };
        let m = build(&xml, &planar).expect("planar loads");
        assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    }

    #[test]
    fn integrate_matches_qdot_for_small_steps() {
        let m = build(&chain(""), &ModelOptions::default()).expect("chain builds");
        let mut q = m.neutral::<f64>();
        q[0] = 0.3;
        let r = crate::spatial::rpy_to_matrix([0.4, -0.2, 0.9]);
        m.set_floating_root(&mut q, &Vector3::new(0.3, 0.1, 0.2), &r);
        q[7] = 0.5;
        let v = DVector::from_vec(vec![0.3, -0.2, 0.5, 1.0, -0.7, 0.4, 2.0]);
        let mut qd = DVector::zeros(m.nq);
        m.qdot(&q, &v, &mut qd);
        let h = 1e-6;
        let (mut qp, mut qm) = (q.clone(), q.clone());
        m.integrate(&q, &v, h, &mut qp);
        m.integrate(&q, &v, -h, &mut qm);
        let fd = (qp - qm) / (2.0 * h);
        let err = (fd - &qd).norm();
        assert!(err < 1e-8, "{err}");
        // Integrating a pure rotation for a quarter turn about body z.
        let q0 = m.neutral::<f64>();
        let mut v = DVector::zeros(m.nv);
        v[5] = std::f64::consts::FRAC_PI_2;
        v[0] = 1.0;
        let mut q1 = DVector::zeros(m.nq);
        m.integrate(&q0, &v, 1.0, &mut q1);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        // Screw motion: the body moves on a circle of radius 2/π.
        let rad = 2.0 / std::f64::consts::PI;
        let want = [rad, rad, 0.0, 0.0, 0.0, s, s];
        for k in 0..7 {
            assert!(
                (q1[k] - want[k]).abs() < 1e-14,
                "{k}: {} vs {}",
                q1[k],
                want[k]
            );
        }
    }
}
