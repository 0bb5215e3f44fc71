//! MuJoCo export: the robot a program runs on as an MJCF model, and the
//! setpoints that replay the program on it (`humanoidc export --mjcf`,
//! `tests/mujoco/replay.py`). MuJoCo is a simulator nobody here wrote; a
//! program that walks in both is not walking on an artefact of
//! [`crate::sim`].
//!
//! # The model ([`export`])
//!
//! The MJCF is built from the same [`Model`] and [`SimOptions`] the project
//! simulator uses, so that both simulate one robot:
//!
//! * one `<body>` per [`Model`] body (links welded by fixed or held joints
//!   are merged, as in the dynamics), named after its first link, at the
//!   body's placement; its `<inertial>` is the body's mass, centre of mass
//!   and full inertia tensor about the centre of mass
//!   (`I_c = I_o − m (|c|² 1 − c cᵀ)`, from the first and second moments
//!   about the body origin; for a planar root the moments about x and z,
//!   which its dynamics ignore, are raised to at least `I_yy / 2` so that
//!   MuJoCo accepts a URDF that leaves them zero);
//! * the root joint: `<freejoint>` for a floating root, slide x, slide z and
//!   hinge y on the root body for a planar one (`q = [x, z, θ]`, the
//!   dynamics' order), none for a fixed one;
//! * each moving joint a hinge or slide with the URDF's position limits and
//!   the armature the simulator gives it ([`crate::sim::joint_armature`]:
//!   the program joint's `armature`), and a `<motor>` actuator of gear
//!   1 without a control range: the replay applies the drive's torque, which
//!   the drive model limits ([`crate::sim::motor`]);
//! * per sole of [`SimOptions::soles`] a 5 mm box on top of the sole (its
//!   bottom face is the sole, where the simulator's corner points are), or
//!   for a point foot (zero size) a 5 mm sphere touching the ground where
//!   the point does; soles collide with the floor plane only (not with each
//!   other, as in the simulator), with the simulator's Coulomb coefficient
//!   [`SimOptions::friction`] (the program's feet's `mu`) on MuJoCo's
//!   pyramidal cone (`condim` 3: no torsional term; as in the simulator,
//!   a sole resists turning through the friction at its corners), the
//!   floor's the same (MuJoCo takes the larger of two geoms');
//! * the contact as stiff as MuJoCo lets it be at this step
//!   ([`CONTACT_TIME_CONSTANT`], critically damped `solref` on the floor
//!   and the soles): the simulator's contact is rigid, and at MuJoCo's
//!   default 20 ms a landing sole slides and turns before it grips;
//! * a `<site>` at every URDF link frame (the replay's fall test reads the
//!   link origins), and massless capsules for the viewer (no contact) from
//!   each body to its children and welded links, or for a body without
//!   children to twice its centre of mass;
//! * `<option timestep>` 0.5 ms and the model's gravity;
//! * keyframes `standstill` and `moving`: the state [`Simulator::new`]
//!   starts in (start posture, first stance foot level, on the ground) and
//!   the one of [`Simulator::start_moving`] (none for a fixed root).
//!
//! # The replay ([`Replay`])
//!
//! The setpoints are those the [`Walker`] writes when every joint follows
//! its setpoint exactly: activation ramp, references, Jacobi offsets with
//! the task Jacobians at the planned posture, teach-in offsets, position
//! clamps and rate limits, one row per control tick. In the project's
//! closed loop the Jacobians are taken at the measured posture instead,
//! which differs by the tracking error (a few mrad). The replay applies
//! them through the same drive law as [`crate::sim::motor`]: the PD on a
//! board tick at the control rate; for a DC motor the back-EMF-cancelling
//! voltage clipped to the supply and the current clipped to its limit, for
//! an ideal torque source the PD torque clipped to its bound; and it
//! judges the run as [`crate::sim::run`] does (torso tilt, non-foot link
//! origins near the ground, steps counted from the program start).

use std::fmt::Write as _;

use humanoid_dynamics::model::BodyJoint;
use humanoid_dynamics::{BodyId, LinkId, Model, RootJoint};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use crate::hardware::{Hardware, Imu, JointSample};
use crate::kinematics::ModelKinematics;
use crate::program::{Actuator, PdGains, Program};
use crate::sim::run::{RunError, RunOptions};
use crate::sim::{SimOptions, Simulator};
use crate::walker::{Mode, Walker};

/// MuJoCo physics step (s): 8 steps per 250 Hz board tick (the walk does
/// not hinge on it, docs/decisions.md).
pub const MUJOCO_TIMESTEP: f64 = 5e-4;
/// Time constant of MuJoCo's contact (s), the `solref` of the floor and
/// the soles (damping ratio 1): four physics steps. MuJoCo's contact is a
/// spring-damper that settles in about this time and must keep at least two
/// steps (its `refsafe` raises a smaller one); the simulator's is rigid. At
/// MuJoCo's default (20 ms) a landing sole keeps sliding and turning while
/// its normal force builds up, and the robot turns (docs/decisions.md).
pub const CONTACT_TIME_CONSTANT: f64 = 4.0 * MUJOCO_TIMESTEP;
/// Half thickness of a sole box (m).
pub const SOLE_HALF_THICKNESS: f64 = 0.0025;
/// Radius of a point foot's sphere (m).
pub const POINT_FOOT_RADIUS: f64 = 0.005;
/// Radius of the viewer's capsules (m).
const VISUAL_RADIUS: f64 = 0.012;

/// What [`export`] writes.
#[derive(Clone, Debug)]
pub struct Export {
    /// The MJCF document.
    pub mjcf: String,
    /// The setpoints and drives to replay the program with.
    pub replay: Replay,
}

/// A DC motor of a [`ReplayJoint`]: the motor data and the current limit
/// the drive applies ([`Actuator::DcMotor`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReplayMotor {
    /// Armature resistance R (ohm).
    pub resistance: f64,
    /// Torque constant K (Nm/A).
    pub torque_constant: f64,
    /// Gear ratio G.
    pub gear_ratio: f64,
    /// Supply voltage (V); `null` when the voltage is not limited.
    pub supply_voltage: Option<f64>,
    /// Current limit (A).
    pub current_limit: f64,
}

/// One joint's drive in a [`Replay`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplayJoint {
    /// URDF joint name (the MJCF joint and actuator name).
    pub name: String,
    /// PD gains.
    pub gains: PdGains,
    /// The DC motor, or `null` for an ideal torque source.
    pub motor: Option<ReplayMotor>,
    /// An ideal torque source's bound (Nm or N); for a DC motor what it
    /// gives at its current limit.
    pub tau_max: f64,
}

/// Everything `tests/mujoco/replay.py` needs besides the MJCF: the drives,
/// the walker's setpoints and the run's bounds, as `replay.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Replay {
    /// `"humanoid-mujoco-replay"`.
    pub format: &'static str,
    /// Format version of this file (1).
    pub version: u32,
    /// Robot name.
    pub robot: String,
    /// Keyframe of the MJCF the run starts from: `standstill` or `moving`.
    pub start_key: &'static str,
    /// Walker and board rate (Hz).
    pub control_rate_hz: f64,
    /// MuJoCo physics step (s).
    pub timestep: f64,
    /// Half a stride (s): one step.
    pub half_period: f64,
    /// Half strides asked for.
    pub steps: usize,
    /// Time the program starts running (s): the end of the activation
    /// ramp; steps and distance count from here.
    pub run_start: f64,
    /// The run ends when the simulated time reaches this (s).
    pub t_end: f64,
    /// Fall when the torso tilts more than this from upright (rad).
    pub tilt_bound: f64,
    /// Fall when the origin of a link not in `foot_links` comes below this
    /// height (m).
    pub ground_clearance: f64,
    /// Links on the feet's bodies.
    pub foot_links: Vec<String>,
    /// Driven joints, in the order of each setpoint row.
    pub joints: Vec<ReplayJoint>,
    /// One row per control tick, tick `k` at `k / control_rate_hz`: the
    /// position setpoint of each joint (rad or m).
    pub setpoints: Vec<Vec<f64>>,
}

/// Why [`export`] could not write a model and replay.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The simulator or the walker refused the robot or program.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The walker stopped in safe hold although every joint followed its
    /// setpoints: the program asks for more than its own limits allow.
    #[error("the walker enters safe hold on a robot that follows its setpoints exactly: {0}")]
    Hold(String),
}

/// The MJCF model of `model` with `program`'s drives and the soles and
/// contact of `options.sim`, and the replay of `program` over
/// `options.steps` half strides (from a standstill, or in motion with
/// `options.moving_start`). See the module documentation.
pub fn export(
    model: &Model,
    program: &Program,
    options: &RunOptions,
) -> Result<Export, ExportError> {
    let mut sim =
        Simulator::new(model.clone(), program, options.sim.clone()).map_err(RunError::from)?;
    let standstill = keyframe(model, sim.q().as_slice(), sim.v().as_slice());
    let moving = sim
        .start_moving(program)
        .then(|| keyframe(model, sim.q().as_slice(), sim.v().as_slice()));
    let keys: Vec<(&str, &Keyframe)> = std::iter::once(("standstill", &standstill))
        .chain(moving.as_ref().map(|m| ("moving", m)))
        .collect();
    let mjcf = Writer::new(model, program, &options.sim).document(&keys);
    let moving_start = options.moving_start && moving.is_some();
    let replay = replay(model, program, options, sim.joint_names(), moving_start)?;
    Ok(Export { mjcf, replay })
}

/// A MuJoCo state: `qpos` and `qvel` in the MJCF's joint order.
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// MuJoCo's `qpos` (nq).
    pub qpos: Vec<f64>,
    /// MuJoCo's `qvel` (nv).
    pub qvel: Vec<f64>,
}

/// The MuJoCo state of the model state `(q, v)` (nq, nv). The MJCF lists
/// the bodies in the model's (depth-first) order, so the joint coordinates
/// keep their order; only the floating root differs: MuJoCo's quaternion
/// is `[w, x, y, z]` and its linear velocity world-aligned (the model's is
/// in the root frame), the angular one in the root frame in both.
pub fn keyframe(model: &Model, q: &[f64], v: &[f64]) -> Keyframe {
    let mut qpos = q.to_vec();
    let mut qvel = v.to_vec();
    if model.root == RootJoint::Floating {
        let (x, y, z, w) = (q[3], q[4], q[5], q[6]);
        qpos[3..7].copy_from_slice(&[w, x, y, z]);
        let r = humanoid_dynamics::spatial::quat_to_matrix(x, y, z, w);
        let lin = r * Vector3::new(v[0], v[1], v[2]);
        qvel[0..3].copy_from_slice(lin.as_slice());
    }
    Keyframe { qpos, qvel }
}

/// A robot that follows its setpoints exactly: each sample reads the last
/// setpoint written, stamped with the tick time.
struct Follower {
    names: Vec<String>,
    q: Vec<f64>,
    dq: Vec<f64>,
    written: Vec<f64>,
    now: f64,
    period: f64,
}

impl Follower {
    /// Moves every joint to its last setpoint, at time `t`.
    fn advance(&mut self, t: f64) {
        for ((q, dq), w) in self.q.iter_mut().zip(&mut self.dq).zip(&self.written) {
            *dq = (w - *q) / self.period;
            *q = *w;
        }
        self.now = t;
    }
}

impl Hardware for Follower {
    fn joint_names(&self) -> Vec<String> {
        self.names.clone()
    }

    fn read_joints(&mut self, out: &mut [JointSample]) {
        for ((o, q), dq) in out.iter_mut().zip(&self.q).zip(&self.dq) {
            *o = JointSample {
                q: *q,
                dq: *dq,
                current: 0.0,
                pwm: 0.0,
                stamp: self.now,
            };
        }
    }

    fn read_imu(&mut self) -> Option<Imu> {
        None
    }

    fn write_positions(&mut self, q_d: &[f64]) {
        self.written.copy_from_slice(q_d);
    }

    fn write_torques(&mut self, _tau: &[f64]) -> bool {
        false
    }
}

/// The walker's setpoints on a [`Follower`] standing in the program's start
/// posture, ticked at the control rate until the run's end, as
/// [`crate::sim::run`] ticks it.
fn replay(
    model: &Model,
    program: &Program,
    options: &RunOptions,
    names: Vec<String>,
    moving_start: bool,
) -> Result<Replay, ExportError> {
    let mut safety = options.safety;
    if moving_start {
        safety.min_ramp_time = 0.0;
    }
    let period = 1.0 / program.control_rate_hz;
    let q0: Vec<f64> = names
        .iter()
        .map(|n| {
            program
                .joints
                .iter()
                .find(|j| &j.name == n)
                .map_or(0.0, |j| j.reference.eval(0.0).0)
        })
        .collect();
    let mut hw = Follower {
        q: q0.clone(),
        dq: vec![0.0; names.len()],
        written: q0,
        names,
        now: 0.0,
        period,
    };
    let mut kin = ModelKinematics::new(model.clone(), program).map_err(RunError::from)?;
    let mut walker =
        Walker::configure(program.clone(), &hw.joint_names(), safety).map_err(RunError::from)?;
    let ramp = walker.activate(&mut hw, 0.0);
    let half = 0.5 * program.stride_period;
    let t_end = ramp + options.steps as f64 * half + 0.5 * MUJOCO_TIMESTEP;
    let mut setpoints = Vec::new();
    let mut run_start = None;
    let mut k = 0u64;
    loop {
        let t = k as f64 * period;
        if t >= t_end {
            break;
        }
        hw.advance(t);
        if let Mode::Running { t0 } = walker.update(&mut hw, &mut kin, t) {
            run_start.get_or_insert(t0);
        }
        if walker.mode() == Mode::SafeHold {
            let events: Vec<String> = walker
                .events()
                .iter()
                .map(|e| format!("{:.3} s: {:?}", e.t, e.kind))
                .collect();
            return Err(ExportError::Hold(events.join(", ")));
        }
        setpoints.push(hw.written.clone());
        k += 1;
    }
    let joints = hw
        .names
        .iter()
        .map(|n| {
            let (gains, actuator) = drive(program, &options.sim, n);
            let (motor, tau_max) = match actuator {
                Actuator::DcMotor {
                    motor,
                    current_limit,
                } => (
                    Some(ReplayMotor {
                        resistance: motor.resistance,
                        torque_constant: motor.torque_constant,
                        gear_ratio: motor.gear_ratio,
                        supply_voltage: motor.supply_voltage,
                        current_limit,
                    }),
                    motor.torque_per_ampere() * current_limit,
                ),
                Actuator::TorqueSource { tau_max } => (None, tau_max),
            };
            ReplayJoint {
                name: n.clone(),
                gains,
                motor,
                tau_max,
            }
        })
        .collect();
    Ok(Replay {
        format: "humanoid-mujoco-replay",
        version: 1,
        robot: program.robot.clone(),
        start_key: if moving_start { "moving" } else { "standstill" },
        control_rate_hz: program.control_rate_hz,
        timestep: MUJOCO_TIMESTEP,
        half_period: half,
        steps: options.steps,
        run_start: run_start.unwrap_or(ramp),
        t_end,
        tilt_bound: options.tilt_bound,
        ground_clearance: options.ground_clearance,
        foot_links: foot_links(model, &options.sim),
        joints,
        setpoints,
    })
}

/// The gains and actuator of joint `name`, as the simulator gives them: the
/// program's, else `sim.default_drive`.
fn drive(program: &Program, sim: &SimOptions, name: &str) -> (PdGains, Actuator) {
    program
        .joints
        .iter()
        .find(|j| j.name == name)
        .map_or(sim.default_drive, |j| (j.gains, j.actuator()))
}

/// The links on the bodies of the soles, which the fall test ignores
/// (`crate::sim::run` does the same).
fn foot_links(model: &Model, sim: &SimOptions) -> Vec<String> {
    let bodies: Vec<BodyId> = sim
        .soles
        .iter()
        .filter_map(|s| model.link_id(&s.link))
        .map(|l| model.links[l.0].body)
        .collect();
    model
        .links
        .iter()
        .filter(|l| bodies.contains(&l.body))
        .map(|l| l.name.clone())
        .collect()
}

/// Writes the MJCF document.
struct Writer<'a> {
    model: &'a Model,
    program: &'a Program,
    sim: &'a SimOptions,
    out: String,
}

impl<'a> Writer<'a> {
    fn new(model: &'a Model, program: &'a Program, sim: &'a SimOptions) -> Self {
        Self {
            model,
            program,
            sim,
            out: String::new(),
        }
    }

    fn document(mut self, keys: &[(&str, &Keyframe)]) -> String {
        let m = self.model;
        let g = m.gravity;
        let mu = self.sim.friction;
        let _ = writeln!(
            self.out,
            "<mujoco model=\"{}\">\n  \
             <!-- Written by humanoidc export --mjcf for program {} (robot model {}). -->\n  \
             <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>\n  \
             <option timestep=\"{MUJOCO_TIMESTEP}\" gravity=\"{} {} {}\" cone=\"pyramidal\"/>\n  \
             <visual><headlight diffuse=\"0.7 0.7 0.7\"/></visual>\n  \
             <asset>\n    \
             <texture name=\"grid\" type=\"2d\" builtin=\"checker\" rgb1=\"0.85 0.85 0.85\" rgb2=\"0.7 0.7 0.7\" width=\"256\" height=\"256\"/>\n    \
             <material name=\"grid\" texture=\"grid\" texrepeat=\"8 8\" texuniform=\"true\"/>\n  \
             </asset>\n  \
             <default>\n    \
             <geom contype=\"0\" conaffinity=\"0\" rgba=\"0.55 0.6 0.7 1\"/>\n  \
             </default>\n  \
             <worldbody>\n    \
             <light pos=\"0 0 3\" dir=\"0 0 -1\" directional=\"true\"/>\n    \
             <geom name=\"floor\" type=\"plane\" size=\"0 0 0.05\" material=\"grid\" contype=\"1\" conaffinity=\"1\" condim=\"3\" friction=\"{mu} 0.005 0.0001\" solref=\"{CONTACT_TIME_CONSTANT} 1\"/>",
            escape(&m.name),
            escape(&self.program.robot),
            self.program.model_hash,
            g[0],
            g[1],
            g[2],
        );
        if let Some(root) = m.bodies.iter().position(|b| b.parent.is_none()) {
            self.body(BodyId(root), 2);
        }
        self.out.push_str("  </worldbody>\n  <actuator>\n");
        for b in &m.bodies {
            if let (Some(j), BodyJoint::Revolute(_) | BodyJoint::Prismatic(_)) =
                (b.urdf_joint, b.joint)
            {
                let name = escape(&m.joints[j.0].name);
                let _ = writeln!(
                    self.out,
                    "    <motor name=\"{name}\" joint=\"{name}\" gear=\"1\"/>"
                );
            }
        }
        self.out.push_str("  </actuator>\n");
        if !keys.is_empty() {
            self.out.push_str("  <keyframe>\n");
            for (name, k) in keys {
                let _ = writeln!(
                    self.out,
                    "    <key name=\"{name}\" qpos=\"{}\" qvel=\"{}\"/>",
                    list(&k.qpos),
                    list(&k.qvel)
                );
            }
            self.out.push_str("  </keyframe>\n");
        }
        self.out.push_str("</mujoco>\n");
        self.out
    }

    /// Writes body `id` (the root one with its root joints, or a chain of
    /// planar root bodies collapsed into one) and its subtree.
    fn body(&mut self, id: BodyId, depth: usize) {
        let m = self.model;
        let pad = "  ".repeat(depth);
        // A planar root is three bodies in the dynamics (slide x, slide z,
        // hinge y); MuJoCo puts the three joints on one body.
        let mut root_joints = String::new();
        let mut b = &m.bodies[id.0];
        let mut bid = id;
        if b.parent.is_none() {
            match m.root {
                RootJoint::Floating => {
                    let _ = writeln!(root_joints, "{pad}  <freejoint name=\"root\"/>");
                }
                RootJoint::Planar => {
                    for (name, kind, axis) in [
                        ("root_x", "slide", "1 0 0"),
                        ("root_z", "slide", "0 0 1"),
                        ("root_pitch", "hinge", "0 1 0"),
                    ] {
                        let _ = writeln!(
                            root_joints,
                            "{pad}  <joint name=\"{name}\" type=\"{kind}\" axis=\"{axis}\" limited=\"false\"/>"
                        );
                    }
                    while b.links.is_empty() {
                        let [child] = b.children[..] else { break };
                        bid = child;
                        b = &m.bodies[child.0];
                    }
                }
                RootJoint::Fixed => {}
            }
        }
        let name = b
            .links
            .first()
            .map_or_else(|| b.name.clone(), |l| m.links[l.0].name.clone());
        let p = &b.placement;
        let _ = writeln!(
            self.out,
            "{pad}<body name=\"{}\" pos=\"{}\" quat=\"{}\">",
            escape(&name),
            vec3(&p.trans),
            quat(&p.rot)
        );
        self.out.push_str(&root_joints);
        self.inertial(bid, &pad);
        self.joint(bid, &pad);
        for &l in &b.links {
            self.link(l, &pad);
        }
        for &c in &b.children {
            let to = m.bodies[c.0].placement.trans;
            self.capsule(&Vector3::zeros(), &to, &pad);
        }
        if b.children.is_empty() && b.inertia.mass > 0.0 {
            // A limb's end (an arm): to twice its centre of mass.
            self.capsule(
                &Vector3::zeros(),
                &(b.inertia.h * (2.0 / b.inertia.mass)),
                &pad,
            );
        }
        for &c in &b.children.clone() {
            self.body(c, depth + 1);
        }
        let _ = writeln!(self.out, "{pad}</body>");
    }

    fn inertial(&mut self, id: BodyId, pad: &str) {
        let i = &self.model.bodies[id.0].inertia;
        if i.mass <= 0.0 {
            return;
        }
        let c = i.h / i.mass;
        let mut ic: Matrix3<f64> =
            i.i_o - (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * i.mass;
        if self.model.root == RootJoint::Planar {
            // Rotation stays about y: the moments about x and z do not
            // enter the motion, and planar URDFs leave them zero, which
            // MuJoCo refuses. Raised to half of I_yy plus the products in
            // their row, the tensor is positive definite and satisfies the
            // triangle inequality.
            let iy = ic[(1, 1)];
            ic[(0, 0)] = ic[(0, 0)].max(0.5 * iy + ic[(0, 1)].abs() + ic[(0, 2)].abs());
            ic[(2, 2)] = ic[(2, 2)].max(0.5 * iy + ic[(0, 2)].abs() + ic[(1, 2)].abs());
        }
        let _ = writeln!(
            self.out,
            "{pad}  <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>",
            vec3(&c),
            i.mass,
            ic[(0, 0)],
            ic[(1, 1)],
            ic[(2, 2)],
            ic[(0, 1)],
            ic[(0, 2)],
            ic[(1, 2)]
        );
    }

    fn joint(&mut self, id: BodyId, pad: &str) {
        let m = self.model;
        let b = &m.bodies[id.0];
        let (kind, axis) = match b.joint {
            BodyJoint::Revolute(a) => ("hinge", a),
            BodyJoint::Prismatic(a) => ("slide", a),
            _ => return,
        };
        let Some(j) = b.urdf_joint.map(|j| &m.joints[j.0]) else {
            return;
        };
        let armature = crate::sim::joint_armature(self.program, self.sim, &j.name);
        let range = match (&j.limit, j.kind) {
            (Some(l), humanoid_dynamics::urdf::UrdfJointKind::Revolute)
            | (Some(l), humanoid_dynamics::urdf::UrdfJointKind::Prismatic)
                if l.lower < l.upper =>
            {
                format!(" range=\"{} {}\"", l.lower, l.upper)
            }
            _ => String::new(),
        };
        let _ = writeln!(
            self.out,
            "{pad}  <joint name=\"{}\" type=\"{kind}\" axis=\"{}\"{range} armature=\"{armature}\"/>",
            escape(&j.name),
            vec3(&axis)
        );
    }

    /// A site at link `l`'s frame, its sole if it has one, and a capsule to
    /// it from the body origin.
    fn link(&mut self, l: LinkId, pad: &str) {
        let link = &self.model.links[l.0];
        let x = link.placement;
        let _ = writeln!(
            self.out,
            "{pad}  <site name=\"{}\" pos=\"{}\" quat=\"{}\" size=\"0.005\"/>",
            escape(&link.name),
            vec3(&x.trans),
            quat(&x.rot)
        );
        if x.trans.norm() > 1e-9 {
            self.capsule(&Vector3::zeros(), &x.trans, pad);
        }
        for s in self.sim.soles.iter().filter(|s| s.link == link.name) {
            let c = Vector3::from(s.center);
            let contact = format!(
                "contype=\"2\" conaffinity=\"1\" condim=\"3\" solref=\"{CONTACT_TIME_CONSTANT} 1\""
            );
            let mu = self.sim.friction;
            let name = escape(&s.link);
            if s.half_length > 0.0 || s.half_width > 0.0 {
                // The box lies on the sole: its bottom face is the contact
                // plane of the simulator's corners.
                let centre = x.transform_point(&(c + Vector3::z() * SOLE_HALF_THICKNESS));
                let _ = writeln!(
                    self.out,
                    "{pad}  <geom name=\"sole:{name}\" type=\"box\" size=\"{} {} {SOLE_HALF_THICKNESS}\" pos=\"{}\" quat=\"{}\" {contact} friction=\"{mu} 0.005 0.0001\" rgba=\"0.3 0.3 0.35 1\"/>",
                    s.half_length,
                    s.half_width,
                    vec3(&centre),
                    quat(&x.rot)
                );
            } else {
                let centre = x.transform_point(&(c + Vector3::z() * POINT_FOOT_RADIUS));
                let _ = writeln!(
                    self.out,
                    "{pad}  <geom name=\"sole:{name}\" type=\"sphere\" size=\"{POINT_FOOT_RADIUS}\" pos=\"{}\" {contact} friction=\"{mu} 0.005 0.0001\" rgba=\"0.3 0.3 0.35 1\"/>",
                    vec3(&centre)
                );
            }
        }
    }

    fn capsule(&mut self, from: &Vector3<f64>, to: &Vector3<f64>, pad: &str) {
        if (to - from).norm() < 1e-6 {
            return;
        }
        let _ = writeln!(
            self.out,
            "{pad}  <geom type=\"capsule\" fromto=\"{} {}\" size=\"{VISUAL_RADIUS}\" group=\"1\"/>",
            vec3(from),
            vec3(to)
        );
    }
}

fn vec3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

/// MuJoCo's `[w, x, y, z]` of a rotation matrix.
fn quat(r: &Matrix3<f64>) -> String {
    let [x, y, z, w] = humanoid_dynamics::spatial::matrix_to_quat(r);
    format!("{w} {x} {y} {z}")
}

fn list(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    parts.join(" ")
}

/// Escapes text for an XML attribute or comment.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace("--", "&#45;&#45;")
}
