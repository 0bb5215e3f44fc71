//! The simulator: a [`Hardware`] backed by the model of the robot standing
//! on flat ground, with the program's root: floating (6-D), planar (x, z
//! and pitch in the sagittal x-z plane) or fixed.
//!
//! # Dynamics and contact (velocity-level time stepping)
//!
//! With `M(q)` from CRBA (plus the reflected rotor inertia `G^2 J_rotor` on
//! each actuated joint), `h(q, v) = C v + G` from RNEA and the joint torques
//! `tau` of the drives ([`motor`]), one physics step of length `dt` is
//!
//! ```text
//! v*    = v + dt M^-1 (tau - h)
//! v+    = v* + M^-1 J^T lambda          (contact impulses lambda)
//! q+    = q (+) dt v+                   (exact on SE(3) for the root)
//! ```
//!
//! `J` stacks the world-aligned linear Jacobians (paper eq. 1's `J_c`) of
//! the contact points: the four sole corners of each foot (one point for a
//! point foot, or any points given). For a planar root the lateral (y) rows
//! are zero: the model moves in the x-z plane, and the contact has a normal
//! and one tangential direction there. Per point the impulse `lambda = (l_x, l_y, l_n)` obeys the
//! friction pyramid `|l_x|, |l_y| <= mu l_n`, `l_n >= 0`, and
//! complementarity with the post-step normal velocity: `v_n+ >= -gap / dt`
//! (points still above the ground may approach it but not pass it in this
//! step: speculative contact), with `l_n = 0` where the bound is not
//! active; tangential impulses stop sliding where the cone allows. The
//! problem is solved by projected Gauss-Seidel on the Delassus matrix
//! `W = J M^-1 J^T`, warm-started from the previous step.
//!
//! Penetration that remains (from linearisation) is removed by a
//! position-level projection after the step (post-stabilisation, no
//! Baumgarte term): normal-only impulses `mu >= 0` with `W_nn mu >= depth -
//! slop` move the configuration by `M^-1 J_n^T mu` without touching the
//! velocity, so no energy is injected. The scheme is first-order,
//! dissipative in contact (zero restitution) and stable at a 1 kHz step; a
//! sticking foot has zero tangential post-step velocity, hence no creep.
//! Tested: a standing robot drifts < 1 mm in 10 s, a dropped box comes to
//! rest (`tests/sim.rs`).
//!
//! # Drives and sensors
//!
//! Every actuated joint has a drive ([`motor::Drive`]) whose PD loop runs on
//! a board tick at `pd_rate_hz` (250 Hz, the paper's microcontroller
//! boards; [`SimOptions::for_program`] takes the program's control rate); the DC-motor model gives current and PWM ratio. The encoder
//! reads the motor side: with model errors ([`perturb`]) the link lags it by
//! the backlash and elasticity deflection. Sample stamps advance on each
//! board tick. The IMU reports the root orientation and angular velocity
//! (a planar root: the pitch about y; a fixed root: at rest), and as
//! specific force the static value `R_WB^T (0, 0, 9.81)`.
//!
//! # Root coordinates
//!
//! [`Simulator::root_position`] and [`Simulator::root_rotation`] read the
//! root's pose from `q` for every root kind (`humanoid_dynamics::model`):
//! floating `q[0..7]`; planar `(q[0], 0, q[1])` and `R_y(q[2])`; fixed the
//! world frame. Placing the robot (level stance foot, on the ground, a
//! moving start) moves the root coordinates there are: a fixed base stays
//! where its URDF puts it.

pub mod contact;
pub mod motor;
pub mod perturb;
pub mod poincare;
pub mod run;

pub use perturb::Perturbation;
pub use run::{
    PauseAction, PauseHandler, PauseState, RunOptions, RunReport, run_closed_loop,
    run_closed_loop_paused,
};

use humanoid_dynamics::{Data, LinkId, Model, RootJoint};
use nalgebra::{DMatrix, DVector, Matrix6xX, Rotation3, UnitQuaternion, Vector3};

use crate::hardware::{Hardware, Imu, JointSample};
use crate::program::{Actuator, MotorData, PdGains, Program, Tracking};
use contact::Pgs;
use motor::Drive;

/// A rectangular sole: contact corners at `(+-half_length, +-half_width)`
/// around `center` (m, link frame), in the link's x-y plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Sole {
    /// URDF link of the sole.
    pub link: String,
    /// Centre of the sole's bottom in the link frame (m).
    pub center: [f64; 3],
    /// Half length along the link's x (m).
    pub half_length: f64,
    /// Half width along the link's y (m).
    pub half_width: f64,
}

/// Simulator settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Physics step (s).
    pub dt: f64,
    /// Rate of the joint PD loops (Hz); `1 / (pd_rate_hz dt)` must be whole.
    pub pd_rate_hz: f64,
    /// Coulomb friction coefficient of every contact point
    /// ([`Self::for_program`]: the least of the program's feet's `mu`).
    pub friction: f64,
    /// Contact soles.
    pub soles: Vec<Sole>,
    /// Rotor inertia (kg m^2) of the motors of the joints the program does
    /// not list (`default_drive`), reflected as `G^2 J`; a program joint
    /// has its own `armature` ([`joint_armature`]).
    pub rotor_inertia: f64,
    /// Projected Gauss-Seidel sweeps per step.
    pub pgs_iterations: usize,
    /// Penetration left uncorrected (m).
    pub slop: f64,
    /// Contact points are considered within this gap (m).
    pub margin: f64,
    /// Gains and actuator for joints the program does not list.
    pub default_drive: (PdGains, Actuator),
    /// Model errors.
    pub perturbation: Perturbation,
}

impl SimOptions {
    /// 1 kHz physics, 250 Hz PD, mu 0.8, soles 16 x 9 cm at the centre of
    /// the `l_sole` and `r_sole` frames (tud17), 1.1e-6 kg m^2 rotors;
    /// joints the program does not list get tud17's motor (3 A).
    pub fn tud17() -> Self {
        let sole = |link: &str| Sole {
            link: link.into(),
            center: [0.0; 3],
            half_length: 0.08,
            half_width: 0.045,
        };
        Self {
            dt: 1e-3,
            pd_rate_hz: 250.0,
            friction: 0.8,
            soles: vec![sole("l_sole"), sole("r_sole")],
            rotor_inertia: 1.1e-6,
            pgs_iterations: 40,
            slop: 2e-5,
            margin: 5e-3,
            default_drive: (
                PdGains { kp: 30.0, kd: 0.5 },
                Actuator::DcMotor {
                    motor: MotorData::TUD17,
                    current_limit: 3.0,
                },
            ),
            perturbation: Perturbation::default(),
        }
    }
}

/// Half length and half width (m) of the soles [`SimOptions::for_program`]
/// gives a contact link the program's `feet` do not describe: tud17's
/// 16 x 9 cm sole (`specs/tud17_half_stride.gait`).
pub const DEFAULT_SOLE_HALF_SIZE: (f64, f64) = (0.08, 0.045);

impl SimOptions {
    /// [`Self::tud17`]'s physics and drives with the soles of `program`:
    /// one per link its phases name as a contact
    /// (`humanoid_runtime::teach::foot_links`), with the centre and size
    /// of its entry in `program.feet` (a point foot gets four coincident
    /// corners), else centred at the link origin with
    /// [`DEFAULT_SOLE_HALF_SIZE`]. A program without contact phases gets
    /// tud17's soles. The friction coefficient is the least `mu` of the
    /// program's feet (the spec's `mu_t`; tud17's 0.8 without feet). The
    /// boards run the PD loops at the program's control rate when it is a
    /// whole fraction of the physics rate (a 1 kHz program on 1 kHz
    /// boards), else at tud17's 250 Hz.
    pub fn for_program(program: &Program) -> Self {
        let mut opts = Self::tud17();
        if let Some(mu) = program.feet.iter().map(|f| f.mu).reduce(f64::min) {
            opts.friction = mu;
        }
        let ratio = 1.0 / (program.control_rate_hz * opts.dt);
        if ratio >= 1.0 && (ratio - ratio.round()).abs() < 1e-9 {
            opts.pd_rate_hz = program.control_rate_hz;
        }
        let feet = crate::teach::foot_links(program);
        if !feet.is_empty() {
            opts.soles = feet
                .into_iter()
                .map(|link| match program.feet.iter().find(|f| f.link == link) {
                    Some(f) => Sole {
                        center: f.center,
                        half_length: 0.5 * f.size[0],
                        half_width: 0.5 * f.size[1],
                        link,
                    },
                    None => Sole {
                        link,
                        center: [0.0; 3],
                        half_length: DEFAULT_SOLE_HALF_SIZE.0,
                        half_width: DEFAULT_SOLE_HALF_SIZE.1,
                    },
                })
                .collect();
        }
        opts
    }
}

/// The reflected drive inertia (kg m^2) the simulator and the MuJoCo export
/// give joint `name`: a program joint's `armature` (the spec's, as the
/// compiler planned with it); for a joint the program does not list,
/// `G^2 opts.rotor_inertia` of the default drive's motor, 0 for a torque
/// source.
pub fn joint_armature(program: &Program, opts: &SimOptions, name: &str) -> f64 {
    match program.joints.iter().find(|p| p.name == name) {
        Some(p) => p.armature,
        None => match opts.default_drive.1 {
            Actuator::DcMotor { motor, .. } => {
                motor.gear_ratio * motor.gear_ratio * opts.rotor_inertia
            }
            Actuator::TorqueSource { .. } => 0.0,
        },
    }
}

/// Why a simulator could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The URDF or model is unusable.
    #[error("robot model: {0}")]
    Model(String),
    /// The options are inconsistent.
    #[error("simulator options: {0}")]
    Options(String),
}

struct Actuated {
    name: String,
    iq: usize,
    iv: usize,
    drive: Drive,
    setpoint: f64,
    backlash: f64,
    stiffness: f64,
    /// Joint torque low-passed with [`perturb::LAG_TIME_CONSTANT`] (for
    /// the encoder lag).
    tau: f64,
    /// Encoder reading of the last board tick.
    q_enc: f64,
    dq_enc: f64,
}

/// The simulator. See the module documentation.
pub struct Simulator {
    model: Model,
    data: Data<f64>,
    q: DVector<f64>,
    v: DVector<f64>,
    q_next: DVector<f64>,
    tau: DVector<f64>,
    joints: Vec<Actuated>,
    contacts: Vec<(LinkId, Vector3<f64>)>,
    jac6: Matrix6xX<f64>,
    pgs: Pgs,
    opts: SimOptions,
    t: f64,
    steps: u64,
    board_every: u64,
    stamp: f64,
}

impl Simulator {
    /// A simulator of `model` (any root) with the drives of `program`
    /// (gains, actuators; other actuated joints get `opts.default_drive`),
    /// `opts.perturbation` applied to the model, standing at rest with the
    /// joints at the program's start posture, the root turned so that the
    /// first phase's first stance foot is level ([`Simulator::level_link`];
    /// upright when that foot is a point) and the lowest contact point on
    /// the ground.
    pub fn new(mut model: Model, program: &Program, opts: SimOptions) -> Result<Self, SimError> {
        let ratio = 1.0 / (opts.pd_rate_hz * opts.dt);
        if !(opts.dt > 0.0 && (ratio - ratio.round()).abs() < 1e-9 && ratio >= 1.0) {
            return Err(SimError::Options(format!(
                "PD rate {} Hz is not a whole fraction of the physics rate {} Hz",
                opts.pd_rate_hz,
                1.0 / opts.dt
            )));
        }
        opts.perturbation
            .apply(&mut model)
            .map_err(SimError::Options)?;
        let mut joints = Vec::new();
        // The drives' reflected inertia on each driven joint
        // ([`joint_armature`]), carried by the model's own algorithms
        // (`Model::armature`).
        let mut armature = Vec::new();
        for j in &model.joints {
            let (Some(_), Some(id)) = (j.body, model.joint_id(&j.name)) else {
                continue;
            };
            let (Some(iq), Some(iv)) = (model.q_index(id), model.v_index(id)) else {
                continue;
            };
            let (gains, actuator) = program
                .joints
                .iter()
                .find(|p| p.name == j.name)
                .map_or(opts.default_drive, |p| (p.gains, p.actuator()));
            let a = joint_armature(program, &opts, &j.name);
            if a > 0.0 {
                armature.push((j.name.clone(), a));
            }
            let (backlash, stiffness) = opts.perturbation.compliance(&j.name);
            joints.push(Actuated {
                name: j.name.clone(),
                iq,
                iv,
                drive: Drive::new(gains, actuator),
                setpoint: 0.0,
                backlash,
                stiffness,
                tau: 0.0,
                q_enc: 0.0,
                dq_enc: 0.0,
            });
        }
        for (name, value) in &armature {
            if !model.set_armature(name, *value) {
                return Err(SimError::Options(format!(
                    "rotor inertia on joint {name}: not a driven revolute or prismatic joint"
                )));
            }
        }
        let mut contacts = Vec::new();
        for s in &opts.soles {
            let id = model
                .link_id(&s.link)
                .ok_or_else(|| SimError::Options(format!("unknown sole link {}", s.link)))?;
            if s.half_length == 0.0 && s.half_width == 0.0 {
                // A point foot: one contact point.
                contacts.push((id, Vector3::from(s.center)));
                continue;
            }
            for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                let c = Vector3::from(s.center);
                contacts.push((
                    id,
                    c + Vector3::new(sx * s.half_length, sy * s.half_width, 0.0),
                ));
            }
        }
        let nv = model.nv;
        let nc = contacts.len();
        let data = Data::new(&model);
        let q = model.neutral();
        let mut sim = Self {
            q_next: q.clone(),
            q,
            v: DVector::zeros(nv),
            tau: DVector::zeros(nv),
            joints,
            contacts,
            jac6: Matrix6xX::zeros(nv),
            pgs: Pgs::new(nc, nv),
            board_every: ratio.round() as u64,
            data,
            model,
            opts,
            t: 0.0,
            steps: 0,
            stamp: 0.0,
        };
        let start: Vec<(String, f64)> = program
            .joints
            .iter()
            .map(|j| (j.name.clone(), j.reference.eval(0.0).0))
            .collect();
        for (name, value) in start {
            sim.set_joint(&name, value);
        }
        // A sole levels the root; a point foot does not fix an orientation,
        // and the root stays upright.
        if let Some(link) = sim.first_stance_link(program)
            && !sim.is_point_foot(link)
        {
            sim.level_link(link);
        }
        sim.place_on_ground();
        Ok(sim)
    }

    /// Whether `link` is a point foot: its soles (at least one) all have
    /// zero size.
    fn is_point_foot(&self, link: LinkId) -> bool {
        let name = &self.model.links[link.0].name;
        let mut soles = self
            .opts
            .soles
            .iter()
            .filter(|s| s.link == *name)
            .peekable();
        soles.peek().is_some() && soles.all(|s| s.half_length == 0.0 && s.half_width == 0.0)
    }

    /// The first contact link of the program's first phase.
    fn first_stance_link(&self, program: &Program) -> Option<LinkId> {
        let name = program.phases.first()?.contacts.first()?;
        self.model.link_id(name)
    }

    /// Sets the robot in motion as the program starts: every program joint
    /// at the rate of its reference at t = 0, and the root velocity that
    /// keeps the first phase's first stance foot still (`J_root v_root =
    /// −J_joints q̇` for a sole's 6-D velocity, or for a planar root its
    /// x, z and pitch rates; a point foot's linear velocity, the root
    /// translating without turning). A phase-tracked program
    /// ([`Tracking::Phase`]) carries its planned root motion at the start:
    /// the root takes that orientation and angular velocity, and only its
    /// translation keeps the stance foot still. For a compiled gait, whose start is not a
    /// rest state, so that the walker can run it without first holding the
    /// start posture. Returns false (and leaves the robot at rest) when the
    /// program has no stance foot, the root is fixed, or the root block of
    /// the foot's Jacobian is singular.
    pub fn start_moving(&mut self, program: &Program) -> bool {
        let Some(link) = self.first_stance_link(program) else {
            return false;
        };
        let mut v = DVector::zeros(self.model.nv);
        let point = self.is_point_foot(link);
        if let (Tracking::Phase(p), true) = (&program.tracking, point) {
            let [w, x, y, z] = p.start_orientation;
            let pos = self.root_position();
            self.set_root([pos[0], pos[1], pos[2]], [x, y, z, w]);
            self.place_on_ground();
            let [wx, wy, wz] = p.start_angular_velocity;
            match self.model.root {
                RootJoint::Floating => {
                    v[3] = wx;
                    v[4] = wy;
                    v[5] = wz;
                }
                RootJoint::Planar => v[2] = wy,
                RootJoint::Fixed => {}
            }
        }
        for j in &self.joints {
            if let Some(p) = program.joints.iter().find(|p| p.name == j.name) {
                v[j.iv] = p.reference.eval(0.0).1;
            }
        }
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut self.data, &self.q);
        humanoid_dynamics::jacobian::frame_jacobian(
            &self.model,
            &self.data,
            link,
            &Vector3::zeros(),
            &mut self.jac6,
        );
        let rhs = -(&self.jac6 * &v);
        // The foot velocity rows the root moves and the root velocities
        // that move them: a sole's six (linear, angular) or, planar, its
        // sagittal three (x, z, pitch); a point foot's linear ones only,
        // by the root's translation, the root not turning.
        let sole = !point;
        let (rows, cols): (&[usize], &[usize]) = match (self.model.root, sole) {
            (RootJoint::Floating, true) => (&[0, 1, 2, 3, 4, 5], &[0, 1, 2, 3, 4, 5]),
            (RootJoint::Floating, false) => (&[0, 1, 2], &[0, 1, 2]),
            (RootJoint::Planar, true) => (&[0, 2, 4], &[0, 1, 2]),
            (RootJoint::Planar, false) => (&[0, 2], &[0, 1]),
            (RootJoint::Fixed, _) => return false,
        };
        let n = rows.len();
        let jb = DMatrix::from_fn(n, n, |r, c| self.jac6[(rows[r], cols[c])]);
        let b = DVector::from_fn(n, |r, _| rhs[rows[r]]);
        let Some(vb) = jb.lu().solve(&b) else {
            return false;
        };
        for (k, &c) in cols.iter().enumerate() {
            v[c] = vb[k];
        }
        self.v.copy_from(&v);
        for j in &mut self.joints {
            j.dq_enc = self.v[j.iv];
        }
        true
    }

    /// Turns the root so that `link` is level and points along the world
    /// axes (its world rotation becomes the identity; for a planar root its
    /// pitch becomes 0), keeping the joints: the stance foot of the
    /// program's first phase stands flat even when the solved gait's torso
    /// is not upright at the start. A fixed root is not turned.
    pub fn level_link(&mut self, link: LinkId) {
        match self.model.root {
            RootJoint::Floating => {
                for k in 3..6 {
                    self.q[k] = 0.0;
                }
                self.q[6] = 1.0;
            }
            RootJoint::Planar => self.q[2] = 0.0,
            RootJoint::Fixed => return,
        }
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut self.data, &self.q);
        humanoid_dynamics::kinematics::link_poses(&self.model, &mut self.data);
        let rel = self.data.link_pose[link.0].rot;
        if self.model.root == RootJoint::Planar {
            // R = R_y(θ): θ = atan2(R_02, R_00).
            self.q[2] = -rel[(0, 2)].atan2(rel[(0, 0)]);
            return;
        }
        let root = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&rel.transpose()));
        let p = [self.q[0], self.q[1], self.q[2]];
        self.set_root(p, [root.i, root.j, root.k, root.w]);
    }

    /// Sets the whole state: configuration `q` (nq) and velocity `v` (nv),
    /// the encoders reading it and the drives' setpoints at the joint
    /// positions.
    pub fn set_state(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        self.q.copy_from(q);
        self.v.copy_from(v);
        for j in &mut self.joints {
            j.q_enc = self.q[j.iq];
            j.dq_enc = self.v[j.iv];
            j.setpoint = j.q_enc;
            j.drive.feedforward = 0.0;
        }
        self.pgs.reset();
    }

    /// Tells each drive of a program joint that its previous board tick
    /// had the setpoint `setpoint − rate · period`, so that the next tick's
    /// desired rate is `rate` (rad/s, program joint order by `names`), as
    /// in a loop that has been running. For a closed loop restarted mid-motion.
    pub fn prime_setpoint_rates(&mut self, names: &[String], rates: &[f64], period: f64) {
        for (name, rate) in names.iter().zip(rates) {
            if let Some(j) = self.joints.iter_mut().find(|j| j.name == *name) {
                j.drive.prime(j.setpoint - rate * period);
            }
        }
    }

    /// Sets a joint's position (rad) and its drive's setpoint.
    pub fn set_joint(&mut self, name: &str, value: f64) {
        if let Some(j) = self.joints.iter_mut().find(|j| j.name == name) {
            self.q[j.iq] = value;
            j.setpoint = value;
            j.q_enc = value;
        }
    }

    /// Moves the root vertically so that the lowest contact point touches
    /// the ground (z = 0), at rest.
    pub fn place_on_ground(&mut self) {
        self.v.fill(0.0);
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut self.data, &self.q);
        let lowest = self
            .contacts
            .iter()
            .map(|(l, o)| {
                humanoid_dynamics::jacobian::point_position(&self.model, &self.data, *l, o)[2]
            })
            .fold(f64::INFINITY, f64::min);
        if lowest.is_finite() {
            match self.model.root {
                RootJoint::Floating => self.q[2] -= lowest,
                RootJoint::Planar => self.q[1] -= lowest,
                RootJoint::Fixed => {}
            }
        }
    }

    /// Sets the root pose: position (m) and quaternion `[x, y, z, w]`. A
    /// planar root takes x, z and the pitch of the rotation about y (the
    /// quaternion's other parts ignored); a fixed root does not move.
    pub fn set_root(&mut self, p: [f64; 3], quat_xyzw: [f64; 4]) {
        match self.model.root {
            RootJoint::Floating => {
                for (k, v) in p.iter().chain(&quat_xyzw).enumerate() {
                    self.q[k] = *v;
                }
                self.model.normalize(&mut self.q);
            }
            RootJoint::Planar => {
                self.q[0] = p[0];
                self.q[1] = p[2];
                self.q[2] = 2.0 * quat_xyzw[1].atan2(quat_xyzw[3]);
            }
            RootJoint::Fixed => {}
        }
    }

    /// Advances the simulation by one physics step.
    pub fn step(&mut self) {
        if self.steps.is_multiple_of(self.board_every) {
            let board_period = self.board_every as f64 * self.opts.dt;
            self.stamp = self.t;
            for j in &mut self.joints {
                let lag = perturb::compliance_lag(j.tau, j.backlash, j.stiffness);
                j.q_enc = self.q[j.iq] + lag;
                j.dq_enc = self.v[j.iv];
                j.drive
                    .board_tick(j.setpoint, j.q_enc, j.dq_enc, board_period);
            }
        }
        self.tau.fill(0.0);
        let dt = self.opts.dt;
        let a = (dt / perturb::LAG_TIME_CONSTANT).min(1.0);
        for j in &mut self.joints {
            let t = j.drive.torque(self.v[j.iv]);
            j.tau += a * (t - j.tau);
            self.tau[j.iv] = t;
        }
        humanoid_dynamics::crba::crba(&self.model, &mut self.data, &self.q);
        let m = self.data.mass_matrix.clone();
        // Contact Jacobians at q (crba left the body poses).
        let nc = self.contacts.len();
        let planar = self.model.root == RootJoint::Planar;
        let mut gaps = Vec::with_capacity(nc);
        let mut jc = DMatrix::zeros(3 * nc, self.model.nv);
        for (k, (l, o)) in self.contacts.iter().enumerate() {
            let p = humanoid_dynamics::jacobian::point_position(&self.model, &self.data, *l, o);
            humanoid_dynamics::jacobian::frame_jacobian(
                &self.model,
                &self.data,
                *l,
                o,
                &mut self.jac6,
            );
            for r in 0..3 {
                jc.row_mut(3 * k + r).copy_from(&self.jac6.row(r));
            }
            if planar {
                jc.row_mut(3 * k + 1).fill(0.0);
            }
            gaps.push(p[2]);
        }
        humanoid_dynamics::rnea::nonlinear_effects(&self.model, &mut self.data, &self.q, &self.v);
        let h = self.data.tau.clone();
        let Some(chol) = m.cholesky() else {
            return;
        };
        let mut v_star = &self.v + chol.solve(&(&self.tau - h)) * dt;
        let active: Vec<bool> = gaps.iter().map(|g| *g < self.opts.margin).collect();
        let mut depth = Vec::with_capacity(nc);
        if active.iter().any(|a| *a) {
            let minv_jt = chol.solve(&jc.transpose());
            let w = &jc * &minv_jt;
            let u0 = &jc * &v_star;
            let bias: Vec<f64> = gaps.iter().map(|g| -(g.max(0.0)) / dt).collect();
            let lambda = self.pgs.solve(
                &w,
                &u0,
                &bias,
                &active,
                self.opts.friction,
                self.opts.pgs_iterations,
            );
            v_star += &minv_jt * lambda;
            self.v.copy_from(&v_star);
            self.model.integrate(&self.q, &self.v, dt, &mut self.q_next);
            // Post-stabilisation of the remaining penetration.
            let predicted = &jc * &self.v * dt;
            for (k, g) in gaps.iter().enumerate() {
                let z = g + predicted[3 * k + 2];
                depth.push(if active[k] {
                    (-z - self.opts.slop).max(0.0)
                } else {
                    0.0
                });
            }
            if depth.iter().any(|d| *d > 0.0) {
                let mu = self
                    .pgs
                    .project(&w, &depth, &active, self.opts.pgs_iterations);
                let dv = &minv_jt * mu;
                let q1 = self.q_next.clone();
                self.model.integrate(&q1, &dv, 1.0, &mut self.q_next);
            }
        } else {
            self.pgs.reset();
            self.v.copy_from(&v_star);
            self.model.integrate(&self.q, &self.v, dt, &mut self.q_next);
        }
        std::mem::swap(&mut self.q, &mut self.q_next);
        self.t += dt;
        self.steps += 1;
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The (possibly perturbed) simulated model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Configuration `q` (nq, see `humanoid_dynamics::model`).
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// Velocity `v` (nv).
    pub fn v(&self) -> &DVector<f64> {
        &self.v
    }

    /// World position of the root (m); the origin for a fixed root.
    pub fn root_position(&self) -> Vector3<f64> {
        match self.model.root {
            RootJoint::Floating => Vector3::new(self.q[0], self.q[1], self.q[2]),
            RootJoint::Planar => Vector3::new(self.q[0], 0.0, self.q[1]),
            RootJoint::Fixed => Vector3::zeros(),
        }
    }

    /// Root rotation `R_WB`; the identity for a fixed root.
    pub fn root_rotation(&self) -> nalgebra::Matrix3<f64> {
        match self.model.root {
            RootJoint::Floating => humanoid_dynamics::spatial::quat_to_matrix(
                self.q[3], self.q[4], self.q[5], self.q[6],
            ),
            RootJoint::Planar => {
                let (s, c) = self.q[2].sin_cos();
                nalgebra::Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
            }
            RootJoint::Fixed => nalgebra::Matrix3::identity(),
        }
    }

    /// Root angular velocity in root coordinates (rad/s): `v[3..6]`, the
    /// pitch rate about y for a planar root, zero for a fixed root.
    pub fn root_angular_velocity(&self) -> Vector3<f64> {
        match self.model.root {
            RootJoint::Floating => Vector3::new(self.v[3], self.v[4], self.v[5]),
            RootJoint::Planar => Vector3::new(0.0, self.v[2], 0.0),
            RootJoint::Fixed => Vector3::zeros(),
        }
    }

    /// True link angle of actuated joint `name` (rad).
    pub fn joint_position(&self, name: &str) -> Option<f64> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| self.q[j.iq])
    }

    /// (current A, PWM ratio) of joint `name`'s drive (both 0 for an
    /// ideal torque source).
    pub fn drive_state(&self, name: &str) -> Option<(f64, f64)> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| (j.drive.current, j.drive.pwm()))
    }

    /// Joint torque (Nm) of joint `name`'s drive in the last physics step.
    pub fn drive_torque(&self, name: &str) -> Option<f64> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| j.drive.torque)
    }

    /// The actuator of joint `name`'s drive.
    pub fn actuator(&self, name: &str) -> Option<Actuator> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| j.drive.actuator)
    }

    /// Lowest world z (m) of the origins of links not in `exclude`
    /// (e.g. the feet), and that link's name.
    pub fn lowest_link(&mut self, exclude: &[LinkId]) -> (f64, String) {
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut self.data, &self.q);
        humanoid_dynamics::kinematics::link_poses(&self.model, &mut self.data);
        let mut best = (f64::INFINITY, String::new());
        for (i, l) in self.model.links.iter().enumerate() {
            if exclude.contains(&LinkId(i)) {
                continue;
            }
            let z = self.data.link_pose[i].trans[2];
            if z < best.0 {
                best = (z, l.name.clone());
            }
        }
        best
    }

    /// World heights (m) of the contact points.
    pub fn contact_heights(&mut self) -> Vec<f64> {
        self.contact_positions().iter().map(|p| p[2]).collect()
    }

    /// World positions (m) of the contact points (sole corners).
    pub fn contact_positions(&mut self) -> Vec<Vector3<f64>> {
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut self.data, &self.q);
        self.contacts
            .iter()
            .map(|(l, o)| {
                humanoid_dynamics::jacobian::point_position(&self.model, &self.data, *l, o)
            })
            .collect()
    }

    /// Total mechanical energy (J): kinetic of `M` (with rotors) plus
    /// potential.
    pub fn energy(&mut self) -> f64 {
        humanoid_dynamics::crba::crba(&self.model, &mut self.data, &self.q);
        let m = &self.data.mass_matrix;
        let ke = 0.5 * (self.v.transpose() * m * &self.v)[0];
        ke + humanoid_dynamics::energy::potential_energy(&self.model, &mut self.data, &self.q)
    }
}

impl Hardware for Simulator {
    fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    fn read_joints(&mut self, out: &mut [JointSample]) {
        for (o, j) in out.iter_mut().zip(&self.joints) {
            *o = JointSample {
                q: j.q_enc,
                dq: j.dq_enc,
                current: j.drive.current,
                pwm: j.drive.pwm(),
                stamp: self.stamp,
            };
        }
    }

    fn read_imu(&mut self) -> Option<Imu> {
        let r = self.root_rotation();
        let g_b = r.transpose() * Vector3::new(0.0, 0.0, 9.81);
        let orientation = match self.model.root {
            RootJoint::Floating => [self.q[6], self.q[3], self.q[4], self.q[5]],
            RootJoint::Planar => {
                let (s, c) = (0.5 * self.q[2]).sin_cos();
                [c, 0.0, s, 0.0]
            }
            RootJoint::Fixed => [1.0, 0.0, 0.0, 0.0],
        };
        let w = self.root_angular_velocity();
        Some(Imu {
            orientation,
            angular_velocity: [w[0], w[1], w[2]],
            linear_acceleration: [g_b[0], g_b[1], g_b[2]],
        })
    }

    fn write_positions(&mut self, q_d: &[f64]) {
        for (j, q) in self.joints.iter_mut().zip(q_d) {
            j.setpoint = *q;
            j.drive.torque_command = None;
        }
    }

    fn write_torques(&mut self, tau: &[f64]) -> bool {
        for (j, t) in self.joints.iter_mut().zip(tau) {
            j.drive.torque_command = Some(*t);
        }
        true
    }

    fn write_feedforward(&mut self, tau: &[f64]) -> bool {
        for (j, t) in self.joints.iter_mut().zip(tau) {
            j.drive.feedforward = *t;
        }
        true
    }
}
