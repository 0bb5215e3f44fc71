//! The runtime program: the only serialized hand-off from compiler to robot.
//!
//! A [`Program`] holds everything the walker needs and nothing of the
//! compiler: per-joint full-stride references as cubic Hermite splines (the
//! collocation states `q(t)` and `dq(t)` at the grid points, see
//! [`spline`]), the phase schedule, PD gains, joint limits, the motor data
//! the spec gives (a joint without is an ideal torque source, see
//! [`Actuator`]), the
//! Jacobi compensation configuration (paper Sect. 5, eqs. 7 and 8) with its
//! heuristic trajectory `Delta p_c(t)` (Sect. 6.2) and teach-in keyframes
//! (Sect. 6.3), and the control rate.
//!
//! A program is bound to the robot it was made for by the SHA-256 of the
//! robot model ([`model_hash`]: the URDF bytes and the model options, here
//! the [`Root`]) and carries that URDF's text, so that it runs without the
//! file ([`Program::robot_model`]), and the SHA-256 of the spec it came
//! from.
//!
//! Two encodings share one payload (the postcard encoding of the program):
//!
//! * binary: `MAGIC (8) | version u32 LE | payload length u64 LE |
//!   SHA-256(payload) (32) | payload`;
//! * JSON: `{"format": "humanoid-program", "version": V, "checksum": hex,
//!   "program": {...}}` where the checksum is the SHA-256 of the postcard
//!   encoding of `program`. Floats round-trip exactly through JSON, so any
//!   changed value changes the checksum while whitespace does not.
//!
//! [`Program::load`] checks, in this order: the envelope (magic or JSON
//! shape), the format version, the checksum, the model hash against the
//! robot at hand, then the program's internal consistency
//! ([`Program::validate`], which includes the model hash of the embedded
//! URDF); [`Program::load_embedded`] skips the robot at hand and runs the
//! program on the model it embeds. The format is described for users in
//! `docs/program.md`.
//!
//! A compiler solves half a stride; [`Program::from_half_stride`] unrolls it
//! into a full stride through a [`MirrorMap`]: for `t` in `[T/2, T]`,
//! `q_j(t) = s_j q_{m(j)}(t - T/2)` with `m` the left/right joint pairing
//! and `s_j` the sign of joint `j` under reflection in the sagittal plane.

pub mod spline;

use std::fmt;
use std::path::Path;

use humanoid_dynamics::{Model, ModelOptions, RootJoint};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

pub use spline::{HermiteSpline, Knot};

/// The program format version this runtime reads and writes.
pub const FORMAT_VERSION: u32 = 6;

/// First bytes of a binary program.
pub const MAGIC: [u8; 8] = *b"HUMPROG\0";

/// Value of the `format` field of a JSON program.
pub const JSON_FORMAT: &str = "humanoid-program";

const HEADER_LEN: usize = 8 + 4 + 8 + 32;

/// A SHA-256 digest; hexadecimal in JSON, 32 raw bytes in binary.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Sha256Digest(pub [u8; 32]);

impl Sha256Digest {
    /// SHA-256 of `bytes`.
    pub fn of(bytes: &[u8]) -> Self {
        Self(Sha256::digest(bytes).into())
    }

    /// Lower-case hexadecimal, 64 characters.
    pub fn to_hex(&self) -> String {
        let mut s = String::with_capacity(64);
        for b in self.0 {
            s.push(char::from(HEX[usize::from(b >> 4)]));
            s.push(char::from(HEX[usize::from(b & 15)]));
        }
        s
    }

    /// Parses 64 hexadecimal digits.
    pub fn from_hex(s: &str) -> Option<Self> {
        let b = s.as_bytes();
        if b.len() != 64 {
            return None;
        }
        let nib = |c: u8| match c {
            b'0'..=b'9' => Some(c - b'0'),
            b'a'..=b'f' => Some(c - b'a' + 10),
            b'A'..=b'F' => Some(c - b'A' + 10),
            _ => None,
        };
        let mut out = [0u8; 32];
        for (i, o) in out.iter_mut().enumerate() {
            *o = (nib(b[2 * i])? << 4) | nib(b[2 * i + 1])?;
        }
        Some(Self(out))
    }
}

const HEX: &[u8; 16] = b"0123456789abcdef";

impl fmt::Debug for Sha256Digest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.to_hex())
    }
}

impl fmt::Display for Sha256Digest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.to_hex())
    }
}

impl Serialize for Sha256Digest {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if s.is_human_readable() {
            s.serialize_str(&self.to_hex())
        } else {
            self.0.serialize(s)
        }
    }
}

impl<'de> Deserialize<'de> for Sha256Digest {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        if d.is_human_readable() {
            let s = String::deserialize(d)?;
            Self::from_hex(&s)
                .ok_or_else(|| serde::de::Error::custom("expected 64 hexadecimal digits"))
        } else {
            <[u8; 32]>::deserialize(d).map(Self)
        }
    }
}

/// SHA-256 identifying a robot model: a domain tag, then the URDF bytes and
/// the model options (e.g. `"root=floating"`), each prefixed by its length
/// so that no two (urdf, options) pairs collide by concatenation.
pub fn model_hash(urdf: &[u8], options: &str) -> Sha256Digest {
    let mut h = Sha256::new();
    h.update(b"humanoid-model-v1\0");
    h.update((urdf.len() as u64).to_le_bytes());
    h.update(urdf);
    h.update((options.len() as u64).to_le_bytes());
    h.update(options.as_bytes());
    Sha256Digest(h.finalize().into())
}

/// How the robot's root is attached to the world: the model option hashed
/// with the URDF ([`model_hash`]) and the root of the model the walker and
/// simulator build ([`Program::robot_model`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Root {
    /// A free 6-DoF root (a walking robot in 3-D).
    Floating,
    /// The sagittal plane: x, z and pitch (a planar walker).
    Planar,
    /// The root link welded to the world.
    Fixed,
}

impl Root {
    /// The model options text of [`model_hash`]: `root=floating`,
    /// `root=planar` or `root=fixed`.
    pub fn options(self) -> &'static str {
        match self {
            Self::Floating => "root=floating",
            Self::Planar => "root=planar",
            Self::Fixed => "root=fixed",
        }
    }

    /// The dynamics model's root joint.
    pub fn joint(self) -> RootJoint {
        match self {
            Self::Floating => RootJoint::Floating,
            Self::Planar => RootJoint::Planar,
            Self::Fixed => RootJoint::Fixed,
        }
    }
}

impl fmt::Display for Root {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Floating => "floating",
            Self::Planar => "planar",
            Self::Fixed => "fixed",
        })
    }
}

/// Everything that can go wrong building, saving or loading a program.
#[derive(Debug, thiserror::Error)]
pub enum ProgramError {
    /// Reading or writing the file failed.
    #[error("cannot access program file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The bytes are neither a binary program nor a JSON program.
    #[error("not a humanoid program: {0}")]
    NotAProgram(String),
    /// The file declares a format version this runtime does not read.
    #[error(
        "program format version {found} is not supported (this runtime reads version {expected}); recompile the program"
    )]
    Version {
        /// Version in the file.
        found: u32,
        /// [`FORMAT_VERSION`].
        expected: u32,
    },
    /// The payload does not match its checksum: the file was changed or
    /// damaged after it was written.
    #[error("program is corrupted: payload checksum {computed} does not match the stored {stored}")]
    Corrupted {
        /// Checksum stored in the file.
        stored: Sha256Digest,
        /// Checksum of the payload as read.
        computed: Sha256Digest,
    },
    /// The payload passed its checksum but cannot be decoded.
    #[error("program payload cannot be decoded: {0}")]
    Decode(String),
    /// The program was made for a different robot model.
    #[error(
        "program was made for robot model {found}, but this robot's model is {expected}; recompile the program for this robot"
    )]
    ModelMismatch {
        /// Model hash in the program.
        found: Sha256Digest,
        /// Model hash of the robot at hand.
        expected: Sha256Digest,
    },
    /// The program is internally inconsistent.
    #[error("invalid program: {0}")]
    Invalid(String),
    /// A half stride could not be unrolled into a full stride.
    #[error("cannot unroll half stride: {0}")]
    Unroll(String),
}

/// PD gains of one joint's position loop: `u = kp (q_d - q) + kd (dq_d - dq)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PdGains {
    /// Proportional gain (Nm/rad, or V/rad when the loop commands voltage).
    pub kp: f64,
    /// Derivative gain (Nm s/rad, or V s/rad).
    pub kd: f64,
}

/// Joint limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lower position limit (rad).
    pub q_min: f64,
    /// Upper position limit (rad).
    pub q_max: f64,
    /// Speed limit |dq| (rad/s).
    pub dq_max: f64,
    /// Joint torque limit |tau| (Nm).
    pub tau_max: f64,
}

/// DC motor and gear of one joint: `U = R i + K G dq`, `tau = G K i`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotorData {
    /// Armature resistance R (ohm).
    pub resistance: f64,
    /// Torque constant K (Nm/A), equal to the back-EMF constant (V s/rad).
    pub torque_constant: f64,
    /// Gear ratio G (motor turns per joint turn).
    pub gear_ratio: f64,
    /// Supply voltage (V), if the spec gives it; without it the drive's
    /// voltage is not limited. The paper's robot uses 42 V.
    pub supply_voltage: Option<f64>,
    /// Amplifier current limit (A), if the spec gives it; without it the
    /// current is limited by the joint's torque bound,
    /// `tau_max / (K G)` ([`JointProgram::actuator`]). 4 A for the
    /// paper's H-bridge.
    pub current_limit: Option<f64>,
}

impl MotorData {
    /// The tud17 motor (docs/robots.md): R 4 ohm, K 0.0385 Nm/A, G 150,
    /// 42 V, 3 A.
    pub const TUD17: Self = Self {
        resistance: 4.0,
        torque_constant: 0.0385,
        gear_ratio: 150.0,
        supply_voltage: Some(42.0),
        current_limit: Some(3.0),
    };

    /// `K G` (Nm/A): joint torque per ampere, and back-EMF per joint
    /// speed (V s/rad).
    pub fn torque_per_ampere(&self) -> f64 {
        self.torque_constant * self.gear_ratio
    }
}

/// What drives a joint, as the simulator models it and `humanoidc run`
/// prints it: the one rule that turns a joint's motor data and torque
/// bound into an actuator ([`JointProgram::actuator`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Actuator {
    /// A DC motor behind a gear (see [`MotorData`]): current, voltage and
    /// back-EMF, the current limited to `current_limit` (A).
    DcMotor {
        /// The motor.
        motor: MotorData,
        /// The amplifier's current limit, or the torque bound's
        /// `tau_max / (K G)` when the motor data give none (A).
        current_limit: f64,
    },
    /// An ideal torque source: the joint torque is the commanded one,
    /// saturating at `|tau| <= tau_max`; no current, voltage or back-EMF.
    TorqueSource {
        /// The joint's torque bound (Nm).
        tau_max: f64,
    },
}

impl Actuator {
    /// The current limit (A) of a DC motor; `None` for a torque source,
    /// which has no current.
    pub fn current_limit(&self) -> Option<f64> {
        match self {
            Self::DcMotor { current_limit, .. } => Some(*current_limit),
            Self::TorqueSource { .. } => None,
        }
    }
}

impl fmt::Display for Actuator {
    /// `DC motor R 4 Ω, K 0.0385 N m/A, G 150, U 42 V, I_max 3 A` or
    /// `ideal torque source, |τ| ≤ 100 N m`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DcMotor {
                motor,
                current_limit,
            } => {
                write!(
                    f,
                    "DC motor R {} Ω, K {} N m/A, G {}, ",
                    motor.resistance, motor.torque_constant, motor.gear_ratio
                )?;
                match motor.supply_voltage {
                    Some(u) => write!(f, "U {u} V, ")?,
                    None => write!(f, "U unlimited, ")?,
                }
                write!(f, "I_max {current_limit} A")?;
                if motor.current_limit.is_none() {
                    write!(f, " (from the torque bound)")?;
                }
                Ok(())
            }
            Self::TorqueSource { tau_max } => {
                write!(f, "ideal torque source, |τ| ≤ {tau_max} N m")
            }
        }
    }
}

/// One actuated joint of the program.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointProgram {
    /// URDF joint name.
    pub name: String,
    /// Full-stride reference q_t(t) (rad) over `[0, stride_period]`.
    pub reference: HermiteSpline,
    /// Position loop gains.
    pub gains: PdGains,
    /// Limits.
    pub limits: JointLimits,
    /// Motor data, if the spec gives them; a joint without is an ideal
    /// torque source limited by `limits.tau_max` ([`Self::actuator`]).
    pub motor: Option<MotorData>,
    /// The drive's inertia reflected at the joint, `G² J_rotor` (kg m²):
    /// the spec's `armature`, else its motor `rotor_inertia`, else the
    /// URDF transmission's; 0 without (version 5).
    pub armature: f64,
}

impl JointProgram {
    /// The joint's actuator: a DC motor with the current limit of its
    /// motor data (or, without one, the torque bound's `tau_max / (K G)`),
    /// or, without motor data, an ideal torque source limited by
    /// `limits.tau_max`.
    pub fn actuator(&self) -> Actuator {
        match self.motor {
            Some(motor) => Actuator::DcMotor {
                motor,
                current_limit: motor
                    .current_limit
                    .unwrap_or(self.limits.tau_max / motor.torque_per_ampere()),
            },
            None => Actuator::TorqueSource {
                tau_max: self.limits.tau_max,
            },
        }
    }
}

/// A phase of the stride.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Phase {
    /// Phase name from the spec.
    pub name: String,
    /// Which half stride (0 or 1) it belongs to.
    pub step: u8,
    /// Start time (s), in `[0, stride_period]`.
    pub start: f64,
    /// End time (s).
    pub end: f64,
    /// Links of the feet in ground contact during the phase.
    pub contacts: Vec<String>,
}

/// The point whose motion a Jacobi task modifies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TaskPoint {
    /// A point fixed on a link, at `offset` (m) in the link frame.
    Link {
        /// URDF link name.
        link: String,
        /// Offset in the link frame (m).
        offset: [f64; 3],
    },
    /// The centre of mass of the whole robot.
    CenterOfMass,
}

/// Linear interpolation keyframe of a Cartesian offset.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CartesianKeyframe {
    /// Time within the stride (s).
    pub t: f64,
    /// Offset Delta p_c (m) in x, y, z of the root (torso) frame; entries
    /// of unselected directions are ignored.
    pub dp: [f64; 3],
}

/// One Jacobi compensation task (paper Sect. 5).
///
/// The task coordinates `p_c` are the selected Cartesian directions of
/// `point` in the root (torso) frame, as functions of the task's joints with
/// the root held fixed. The walker drives `Delta q` so that the first-order
/// shift `J Delta q` follows `Delta p_c(t)`, the sum of the heuristic and
/// teach-in keyframes (see [`crate::walker`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JacobiTask {
    /// Name for logs.
    pub name: String,
    /// The moved point.
    pub point: TaskPoint,
    /// Selected directions x, y, z of the point's position.
    pub directions: [bool; 3],
    /// Selected axes x, y, z about which the link's orientation (relative
    /// to the root) is held: rows with target 0, so that e.g. a sole stays
    /// flat while the hip shifts. Not for the centre of mass. m_c is the
    /// number of `true` entries here and in `directions` (at least one).
    #[serde(default)]
    pub orientation: [bool; 3],
    /// Joints the task may move (URDF names; N >= m_c).
    pub joints: Vec<String>,
    /// Gain K (1/s), m_c x m_c, row-major, positive definite; rows in the
    /// order: selected directions, then selected orientation axes.
    pub gain: Vec<f64>,
    /// Heuristic compensation trajectory Delta p_c(t) (paper Fig. 5).
    pub heuristic: Vec<CartesianKeyframe>,
    /// Teach-in keyframes added to the heuristic trajectory.
    pub teach_in: Vec<CartesianKeyframe>,
}

/// Teach-in keyframe of one joint's offset Delta q.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointKeyframe {
    /// Time within the stride (s).
    pub t: f64,
    /// Offset (rad).
    pub dq: f64,
}

/// Teach-in keyframes of one joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointTeachIn {
    /// URDF joint name.
    pub joint: String,
    /// Keyframes, sorted by time, linearly interpolated.
    pub keyframes: Vec<JointKeyframe>,
}

/// A foot of the robot: the link named in the phases' contacts and its
/// sole, for the simulator's contact points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Foot {
    /// URDF link (as in [`Phase::contacts`]).
    pub link: String,
    /// Sole origin in the link frame (m): the centre of the sole's bottom.
    pub center: [f64; 3],
    /// Sole length along the link's x and width along its y (m); `[0, 0]`
    /// for a point foot.
    pub size: [f64; 2],
    /// The spec's static friction coefficient `mu_t` of the foot on the
    /// ground (version 5).
    pub mu: f64,
}

/// The compensation configuration.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Compensation {
    /// Jacobi tasks.
    pub tasks: Vec<JacobiTask>,
    /// Per-joint teach-in offsets.
    pub joint_teach_in: Vec<JointTeachIn>,
}

/// A runtime program. See the module documentation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Program {
    /// Robot name (for messages).
    pub robot: String,
    /// [`model_hash`] of the robot model the program was made for:
    /// [`Self::urdf`] with [`Self::root`]'s options.
    pub model_hash: Sha256Digest,
    /// How the robot's root is attached.
    pub root: Root,
    /// The text of the URDF the program was made for, so that a program
    /// runs without its URDF at hand ([`Self::robot_model`]).
    pub urdf: String,
    /// SHA-256 of the spec source the program came from.
    pub spec_hash: Sha256Digest,
    /// Control rate of the walker (Hz); the paper uses 250 Hz.
    pub control_rate_hz: f64,
    /// Duration of a full stride (two steps) T (s).
    pub stride_period: f64,
    /// Actuated joints, in the order the walker uses.
    pub joints: Vec<JointProgram>,
    /// Phase schedule over one stride.
    pub phases: Vec<Phase>,
    /// Compensation configuration.
    pub compensation: Compensation,
    /// The feet and their soles (from the spec).
    pub feet: Vec<Foot>,
    /// Joints the spec holds at a fixed value: welded in the robot model
    /// (merged into their parent body, [`Self::robot_model`]), so that
    /// neither the walker nor the simulator drives them.
    pub held: Vec<HeldJoint>,
    /// What indexes the references: time, or a phase variable of the
    /// measured state ([`Tracking`]).
    pub tracking: Tracking,
    /// The left/right map the second half stride was unrolled through
    /// ([`Self::from_half_stride`]): the walker's phase tracking and the
    /// Poincaré map relabel a state through it.
    pub mirror: MirrorMap,
    /// Feedback on top of the joint PD loops: the plan's torques as
    /// feed-forward, foot placement and torso balance ([`Balance`],
    /// version 6); all off by default.
    pub balance: Balance,
}

/// Feedback on top of the joint PD loops (the spec's `runtime` block,
/// `docs/runtime.md`): each part is off when absent. The walker applies
/// it ([`crate::walker`], "Balance").
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Balance {
    /// The plan's joint torques, added to the PD torque at the
    /// references' stride time.
    pub feedforward: Option<FeedForward>,
    /// The planned motion of the root over the stance foot at the first
    /// half stride's nodes (the second half is its mirror image): what
    /// foot placement and torso balance compare the measured state with.
    /// Empty when neither is on.
    pub plan: Vec<RootSample>,
    /// Step-to-step foot placement: the swing foot's touchdown point
    /// shifted by `gain * (v - v_plan)`.
    pub foot_placement: Option<FootPlacement>,
    /// Torso balance through the stance hip.
    pub torso: Option<TorsoBalance>,
}

/// The plan's joint torques over the full stride: knots `(t, tau_j)`,
/// interpolated linearly (the torque jumps at an impact, so the knot
/// times are non-decreasing and a repeated time is a jump).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeedForward {
    /// Knot times (s) in `[0, stride_period]`, non-decreasing.
    pub t: Vec<f64>,
    /// Per program joint (program order), the torque at each knot (N m).
    pub torque: Vec<Vec<f64>>,
}

impl FeedForward {
    /// Joint `j`'s planned torque (N m) at stride time `t`: linear between
    /// knots, the end values outside; at a jump the later knot's value.
    pub fn eval(&self, j: usize, t: f64) -> f64 {
        let Some(tau) = self.torque.get(j) else {
            return 0.0;
        };
        let n = self.t.len().min(tau.len());
        if n == 0 {
            return 0.0;
        }
        if t <= self.t[0] {
            return tau[0];
        }
        if t >= self.t[n - 1] {
            return tau[n - 1];
        }
        let i = self.t[..n].partition_point(|&k| k <= t).clamp(1, n - 1);
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        if t1 <= t0 {
            return tau[i];
        }
        tau[i - 1] + (tau[i] - tau[i - 1]) * (t - t0) / (t1 - t0)
    }
}

/// The planned root motion over the stance foot at one node of the first
/// half stride, in the heading frame (the world frame turned by the
/// root's yaw).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RootSample {
    /// Time in the first half stride (s).
    pub t: f64,
    /// Root origin minus the stance foot's contact point, forward and
    /// lateral (m).
    pub position: [f64; 2],
    /// Its rate (m/s).
    pub velocity: [f64; 2],
    /// Root roll and pitch (rad, [`roll_pitch`]).
    pub roll_pitch: [f64; 2],
    /// Root angular velocity about its own x and y axes (rad/s).
    pub rate: [f64; 2],
}

/// Roll (about x) and pitch (about y) of a root rotation `r_wb`, as
/// z-y-x Euler angles: `roll = atan2(R_21, R_22)`, `pitch = -asin(R_20)`.
pub fn roll_pitch(r_wb: &nalgebra::Matrix3<f64>) -> [f64; 2] {
    [
        r_wb[(2, 1)].atan2(r_wb[(2, 2)]),
        (-r_wb[(2, 0)]).clamp(-1.0, 1.0).asin(),
    ]
}

/// Interpolates the plan at half-stride time `t` (linear, the end samples
/// outside).
pub fn plan_at(plan: &[RootSample], t: f64) -> Option<RootSample> {
    let (first, last) = (plan.first()?, plan.last()?);
    if t <= first.t {
        return Some(*first);
    }
    if t >= last.t {
        return Some(*last);
    }
    let i = plan.partition_point(|p| p.t <= t).clamp(1, plan.len() - 1);
    let (a, b) = (plan[i - 1], plan[i]);
    let w = if b.t > a.t {
        (t - a.t) / (b.t - a.t)
    } else {
        1.0
    };
    let mix = |x: [f64; 2], y: [f64; 2]| [x[0] + w * (y[0] - x[0]), x[1] + w * (y[1] - x[1])];
    Some(RootSample {
        t,
        position: mix(a.position, b.position),
        velocity: mix(a.velocity, b.velocity),
        roll_pitch: mix(a.roll_pitch, b.roll_pitch),
        rate: mix(a.rate, b.rate),
    })
}

/// Step-to-step foot placement (Raibert's rule, in the heading frame):
/// over the late swing the swing foot's target moves by
/// `gain ⊙ (v − v_plan)`, `v` the root's velocity over the stance foot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FootPlacement {
    /// Forward and lateral gain (s).
    pub gain: [f64; 2],
}

/// Torso balance: the stance leg's hip joints turn the root back toward
/// its planned roll and pitch, `Delta = kp e + kd de/dt` (rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TorsoBalance {
    /// Proportional gain (rad/rad).
    pub kp: f64,
    /// Rate gain (s).
    pub kd: f64,
}

/// What the walker indexes the references by.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tracking {
    /// Stride time since the program started (the paper's walker).
    #[default]
    Time,
    /// A monotone phase variable of the measured state (hybrid zero
    /// dynamics style): the reference time of a half stride is the planned
    /// time at which the phase variable had its measured value.
    Phase(PhaseTracking),
}

/// The phase variable a [`PhaseTracking`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PhaseVariable {
    /// The forward position of the root origin relative to the stance
    /// foot (m): `x` of `p_root − p_foot` in the heading frame (the world
    /// frame turned by the root's yaw; the world frame for a planar root).
    HipForward,
}

impl PhaseVariable {
    /// The spec's name of the variable.
    pub fn name(self) -> &'static str {
        match self {
            Self::HipForward => "hip_forward",
        }
    }

    /// The variable's value for a root rotation `r_wb` (root to world) and
    /// the stance foot's contact point `foot` in the root frame (m). One
    /// rule for the compiler's planned samples and the walker's measured
    /// value.
    pub fn value(self, r_wb: &nalgebra::Matrix3<f64>, foot: &nalgebra::Vector3<f64>) -> f64 {
        match self {
            Self::HipForward => {
                // p_root − p_foot in the world frame, then along the heading.
                let d = -(r_wb * foot);
                let yaw = r_wb[(1, 0)].atan2(r_wb[(0, 0)]);
                yaw.cos() * d[0] + yaw.sin() * d[1]
            }
        }
    }
}

/// One sample of the planned phase variable.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseSample {
    /// Time in the first half stride (s).
    pub t: f64,
    /// The phase variable's planned value then.
    pub theta: f64,
}

/// Phase-indexed tracking: the planned phase variable over the first half
/// stride (the second is its mirror image, about the other stance foot)
/// and the planned root motion at its start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseTracking {
    /// The phase variable.
    pub variable: PhaseVariable,
    /// Its planned values at the grid nodes of the first half stride,
    /// time and value both strictly increasing, from `t = 0` to `T/2`.
    pub samples: Vec<PhaseSample>,
    /// Planned root orientation at `t = 0`, quaternion `[w, x, y, z]`
    /// (the IMU's convention).
    pub start_orientation: [f64; 4],
    /// Planned root angular velocity at `t = 0`, root frame (rad/s).
    pub start_angular_velocity: [f64; 3],
}

impl PhaseTracking {
    /// The planned time in the half stride at which the phase variable
    /// is `theta`: the samples interpolated linearly, clamped to
    /// `[0, T/2]` outside them.
    pub fn time_at(&self, theta: f64) -> f64 {
        let s = &self.samples;
        let (Some(first), Some(last)) = (s.first(), s.last()) else {
            return 0.0;
        };
        if theta.is_nan() || theta <= first.theta {
            return first.t;
        }
        if theta >= last.theta {
            return last.t;
        }
        // First sample above theta; samples increase strictly.
        let i = s.partition_point(|p| p.theta <= theta).max(1);
        let (a, b) = (s[i - 1], s[i]);
        a.t + (b.t - a.t) * (theta - a.theta) / (b.theta - a.theta)
    }

    /// The planned value of the phase variable at half-stride time `t`.
    pub fn theta_at(&self, t: f64) -> f64 {
        let s = &self.samples;
        let (Some(first), Some(last)) = (s.first(), s.last()) else {
            return 0.0;
        };
        if t <= first.t {
            return first.theta;
        }
        if t >= last.t {
            return last.theta;
        }
        let i = s.partition_point(|p| p.t <= t).max(1);
        let (a, b) = (s[i - 1], s[i]);
        a.theta + (b.theta - a.theta) * (t - a.t) / (b.t - a.t)
    }
}

/// A joint held at a fixed value (the spec's `hold`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeldJoint {
    /// URDF joint name.
    pub name: String,
    /// The held value (rad, or m for a prismatic joint).
    pub value: f64,
}

/// Left/right pairing of joints and feet for unrolling a half stride.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct MirrorMap {
    /// Joint pairs (left, right); a joint in no pair maps to itself.
    pub joint_pairs: Vec<(String, String)>,
    /// Sign of each joint under reflection in the sagittal plane (joint name,
    /// +1 or -1); joints not listed have sign +1. The sign of `j` applies to
    /// the value taken from its mirror joint.
    pub signs: Vec<(String, f64)>,
    /// Foot link pairs (left, right) for the contacts of mirrored phases.
    pub link_pairs: Vec<(String, String)>,
}

impl MirrorMap {
    fn mirror<'a>(pairs: &'a [(String, String)], name: &'a str) -> &'a str {
        for (l, r) in pairs {
            if l == name {
                return r;
            }
            if r == name {
                return l;
            }
        }
        name
    }

    /// The joint `name` takes its second-half value from.
    pub fn mirror_joint<'a>(&'a self, name: &'a str) -> &'a str {
        Self::mirror(&self.joint_pairs, name)
    }

    /// The mirror of foot link `name`.
    pub fn mirror_link<'a>(&'a self, name: &'a str) -> &'a str {
        Self::mirror(&self.link_pairs, name)
    }

    /// Sign of joint `name` (+1 unless listed).
    pub fn sign(&self, name: &str) -> f64 {
        self.signs
            .iter()
            .find(|(n, _)| n == name)
            .map_or(1.0, |(_, s)| *s)
    }
}

/// What a compiler produces for half a stride: the program with `joints`
/// references and `phases` covering `[0, half_period]` only.
#[derive(Clone, Debug, PartialEq)]
pub struct HalfStride {
    /// The program; `stride_period` is ignored and set to `2 half_period`,
    /// every `phases[i].step` is set to 0 in the first half.
    pub program: Program,
    /// Duration of the half stride (s).
    pub half_period: f64,
}

impl Program {
    /// Unrolls a half stride into a full stride through `mirror`.
    ///
    /// Every joint's reference must start at 0 and end at `half_period`.
    /// The second half of joint `j` is `s_j q_{m(j)}(t - T/2)`; its first
    /// knot coincides with the last knot of the first half, so the value and
    /// derivative there must agree within `tolerance` (rad, rad/s) — the
    /// periodicity constraint of the gait. The merged knot takes the mean.
    /// Phases are repeated with `step = 1` and mirrored contacts.
    pub fn from_half_stride(
        half: HalfStride,
        mirror: &MirrorMap,
        tolerance: f64,
    ) -> Result<Self, ProgramError> {
        let HalfStride {
            mut program,
            half_period: h,
        } = half;
        if !(h.is_finite() && h > 0.0) {
            return Err(ProgramError::Unroll(format!(
                "half period {h} is not positive"
            )));
        }
        for j in &program.joints {
            j.reference
                .validate()
                .map_err(|e| ProgramError::Unroll(format!("joint {}: {e}", j.name)))?;
            let (a, b) = (j.reference.start(), j.reference.end());
            if a.abs() > 1e-9 || (b - h).abs() > 1e-9 {
                return Err(ProgramError::Unroll(format!(
                    "joint {} reference spans [{a}, {b}], expected [0, {h}]",
                    j.name
                )));
            }
        }
        for (l, r) in &mirror.joint_pairs {
            for n in [l, r] {
                if !program.joints.iter().any(|j| &j.name == n) {
                    return Err(ProgramError::Unroll(format!(
                        "mirror map names joint {n}, which the program does not have"
                    )));
                }
            }
        }
        let first: Vec<(String, HermiteSpline)> = program
            .joints
            .iter()
            .map(|j| (j.name.clone(), j.reference.clone()))
            .collect();
        for (idx, joint) in program.joints.iter_mut().enumerate() {
            let src_name = mirror.mirror_joint(&joint.name);
            let src = first.iter().position(|(n, _)| n == src_name).unwrap_or(idx);
            let s = mirror.sign(&joint.name);
            let second = &first[src].1.knots;
            let knots = &mut joint.reference.knots;
            let (Some(last), Some(head)) = (knots.last_mut(), second.first()) else {
                continue;
            };
            let (q2, dq2) = (s * head.q, s * head.dq);
            if (last.q - q2).abs() > tolerance || (last.dq - dq2).abs() > tolerance {
                return Err(ProgramError::Unroll(format!(
                    "joint {} is not periodic: q(T/2) = {} but the mirrored start is {} (derivatives {} vs {})",
                    joint.name, last.q, q2, last.dq, dq2
                )));
            }
            last.q = 0.5 * (last.q + q2);
            last.dq = 0.5 * (last.dq + dq2);
            knots.extend(second.iter().skip(1).map(|k| Knot {
                t: k.t + h,
                q: s * k.q,
                dq: s * k.dq,
            }));
        }
        let mirrored: Vec<Phase> = program
            .phases
            .iter()
            .map(|p| Phase {
                name: p.name.clone(),
                step: 1,
                start: p.start + h,
                end: p.end + h,
                contacts: p
                    .contacts
                    .iter()
                    .map(|c| mirror.mirror_link(c).to_string())
                    .collect(),
            })
            .collect();
        for p in &mut program.phases {
            p.step = 0;
        }
        program.phases.extend(mirrored);
        program.stride_period = 2.0 * h;
        program.mirror = mirror.clone();
        program.validate()?;
        Ok(program)
    }

    /// Index of joint `name` in [`Self::joints`].
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Checks internal consistency: the model hash of the embedded URDF and
    /// root, held joints finite, listed once and not driven, finite
    /// positive rate and period, unique
    /// joint names, valid splines within the stride, ordered limits,
    /// positive motor data, phases inside the stride, Jacobi tasks naming
    /// known joints with m_c <= N and a K of size m_c x m_c, keyframes
    /// sorted by time.
    pub fn validate(&self) -> Result<(), ProgramError> {
        let bad = |m: String| Err(ProgramError::Invalid(m));
        if model_hash(self.urdf.as_bytes(), self.root.options()) != self.model_hash {
            return bad(format!(
                "model hash {} is not that of the embedded URDF with {}",
                self.model_hash,
                self.root.options()
            ));
        }
        if !(self.control_rate_hz.is_finite() && self.control_rate_hz > 0.0) {
            return bad(format!("control rate {} Hz", self.control_rate_hz));
        }
        if !(self.stride_period.is_finite() && self.stride_period > 0.0) {
            return bad(format!("stride period {} s", self.stride_period));
        }
        if self.joints.is_empty() {
            return bad("no joints".into());
        }
        for (i, j) in self.joints.iter().enumerate() {
            if self.joints[..i].iter().any(|o| o.name == j.name) {
                return bad(format!("joint {} appears twice", j.name));
            }
            if let Err(e) = j.reference.validate() {
                return bad(format!("joint {}: {e}", j.name));
            }
            if j.reference.start() < -1e-9 || j.reference.end() > self.stride_period + 1e-9 {
                return bad(format!("joint {} reference leaves the stride", j.name));
            }
            let l = &j.limits;
            let finite = [
                l.q_min, l.q_max, l.dq_max, l.tau_max, j.gains.kp, j.gains.kd,
            ]
            .iter()
            .all(|v| v.is_finite());
            if !finite || l.q_min > l.q_max || l.dq_max <= 0.0 || l.tau_max <= 0.0 {
                return bad(format!("joint {} has invalid limits", j.name));
            }
            if j.gains.kp < 0.0 || j.gains.kd < 0.0 {
                return bad(format!("joint {} has negative gains", j.name));
            }
            if !(j.armature.is_finite() && j.armature >= 0.0) {
                return bad(format!("joint {} has armature {}", j.name, j.armature));
            }
            if let Some(m) = &j.motor {
                let given = [m.resistance, m.torque_constant, m.gear_ratio];
                let optional = [m.supply_voltage, m.current_limit];
                if !given
                    .iter()
                    .chain(optional.iter().flatten())
                    .all(|v| v.is_finite() && *v > 0.0)
                {
                    return bad(format!("joint {} has invalid motor data", j.name));
                }
            }
        }
        for (i, h) in self.held.iter().enumerate() {
            if !h.value.is_finite()
                || self.joint_index(&h.name).is_some()
                || self.held[..i].iter().any(|o| o.name == h.name)
            {
                return bad(format!(
                    "held joint {} is driven, listed twice or not finite",
                    h.name
                ));
            }
        }
        for p in &self.phases {
            if !(p.start >= -1e-9 && p.end >= p.start && p.end <= self.stride_period + 1e-9) {
                return bad(format!("phase {} [{}, {}]", p.name, p.start, p.end));
            }
        }
        for f in &self.feet {
            let finite = f.center.iter().chain(&f.size).all(|v| v.is_finite());
            if !finite || f.size.iter().any(|v| *v < 0.0) {
                return bad(format!("foot {} has an invalid sole", f.link));
            }
            if !(f.mu.is_finite() && f.mu > 0.0) {
                return bad(format!("foot {} has friction coefficient {}", f.link, f.mu));
            }
        }
        let sorted = |ts: &mut dyn Iterator<Item = f64>| {
            let mut prev = f64::NEG_INFINITY;
            for t in ts {
                if !(t.is_finite() && t >= prev) {
                    return false;
                }
                prev = t;
            }
            true
        };
        for task in &self.compensation.tasks {
            let mc = task
                .directions
                .iter()
                .chain(&task.orientation)
                .filter(|d| **d)
                .count();
            if task.point == TaskPoint::CenterOfMass && task.orientation.iter().any(|o| *o) {
                return bad(format!(
                    "task {} holds an orientation of the CoM",
                    task.name
                ));
            }
            if mc == 0 {
                return bad(format!("task {} selects no direction", task.name));
            }
            if task.joints.len() < mc {
                return bad(format!(
                    "task {} has {} joints for {mc} directions",
                    task.name,
                    task.joints.len()
                ));
            }
            for n in &task.joints {
                if self.joint_index(n).is_none() {
                    return bad(format!("task {} names unknown joint {n}", task.name));
                }
            }
            if task.gain.len() != mc * mc || !task.gain.iter().all(|g| g.is_finite()) {
                return bad(format!("task {} gain is not {mc} x {mc}", task.name));
            }
            for keys in [&task.heuristic, &task.teach_in] {
                let finite = keys.iter().all(|k| k.dp.iter().all(|v| v.is_finite()));
                if !finite || !sorted(&mut keys.iter().map(|k| k.t)) {
                    return bad(format!("task {} keyframes", task.name));
                }
            }
        }
        if let Tracking::Phase(p) = &self.tracking {
            let half = 0.5 * self.stride_period;
            let finite = p
                .samples
                .iter()
                .all(|s| s.t.is_finite() && s.theta.is_finite())
                && p.start_orientation.iter().all(|v| v.is_finite())
                && p.start_angular_velocity.iter().all(|v| v.is_finite());
            let increasing = p
                .samples
                .windows(2)
                .all(|w| w[1].t > w[0].t && w[1].theta > w[0].theta);
            let spans = matches!(
                (p.samples.first(), p.samples.last()),
                (Some(a), Some(b)) if a.t.abs() < 1e-9 && (b.t - half).abs() < 1e-9
            );
            if !(finite && increasing && spans && p.samples.len() >= 2) {
                return bad(format!(
                    "the phase variable {} is not sampled strictly increasing over [0, T/2]",
                    p.variable.name()
                ));
            }
            for step in 0..2u8 {
                if !self
                    .phases
                    .iter()
                    .any(|ph| ph.step == step && !ph.contacts.is_empty())
                {
                    return bad(format!(
                        "phase tracking needs a stance foot in half stride {step}"
                    ));
                }
            }
            if self.root == Root::Fixed {
                return bad("phase tracking needs a moving root".into());
            }
        }
        let b = &self.balance;
        if let Some(ff) = &b.feedforward {
            let shaped = ff.torque.len() == self.joints.len()
                && ff.torque.iter().all(|tau| tau.len() == ff.t.len())
                && !ff.t.is_empty();
            let finite = ff.torque.iter().flatten().all(|v| v.is_finite());
            let inside =
                ff.t.iter()
                    .all(|t| *t >= -1e-9 && *t <= self.stride_period + 1e-9);
            if !(shaped && finite && inside && sorted(&mut ff.t.iter().copied())) {
                return bad(
                    "the feed-forward torques are not one sorted knot series per joint".into(),
                );
            }
        }
        let gains = b
            .foot_placement
            .iter()
            .flat_map(|f| f.gain)
            .chain(b.torso.iter().flat_map(|t| [t.kp, t.kd]));
        if !gains.into_iter().all(|g| g.is_finite() && g >= 0.0) {
            return bad("a balance gain is negative or not finite".into());
        }
        if b.foot_placement.is_some() || b.torso.is_some() {
            let half = 0.5 * self.stride_period;
            let finite = b.plan.iter().all(|s| {
                [s.t]
                    .iter()
                    .chain(&s.position)
                    .chain(&s.velocity)
                    .chain(&s.roll_pitch)
                    .chain(&s.rate)
                    .all(|v| v.is_finite())
            });
            let inside = b.plan.iter().all(|s| s.t >= -1e-9 && s.t <= half + 1e-9);
            if b.plan.is_empty() || !(finite && inside && sorted(&mut b.plan.iter().map(|s| s.t))) {
                return bad(
                    "balance needs the planned root motion, sorted in the first half stride".into(),
                );
            }
            if self.root == Root::Fixed {
                return bad("foot placement and torso balance need a moving root".into());
            }
            for step in 0..2u8 {
                if self.stance_foot(step).is_none() {
                    return bad(format!("balance needs a stance foot in half stride {step}"));
                }
            }
        }
        for t in &self.compensation.joint_teach_in {
            if self.joint_index(&t.joint).is_none() {
                return bad(format!("teach-in names unknown joint {}", t.joint));
            }
            let finite = t.keyframes.iter().all(|k| k.dq.is_finite());
            if !finite || !sorted(&mut t.keyframes.iter().map(|k| k.t)) {
                return bad(format!("teach-in keyframes of {}", t.joint));
            }
        }
        Ok(())
    }

    /// The payload: postcard encoding of the program.
    fn payload(&self) -> Result<Vec<u8>, ProgramError> {
        postcard::to_allocvec(self).map_err(|e| ProgramError::Decode(e.to_string()))
    }

    /// The compact binary encoding (see the module documentation).
    pub fn to_binary(&self) -> Result<Vec<u8>, ProgramError> {
        let payload = self.payload()?;
        let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&Sha256Digest::of(&payload).0);
        out.extend_from_slice(&payload);
        Ok(out)
    }

    /// The readable JSON encoding (see the module documentation).
    pub fn to_json(&self) -> Result<String, ProgramError> {
        let env = JsonEnvelopeRef {
            format: JSON_FORMAT,
            version: FORMAT_VERSION,
            checksum: Sha256Digest::of(&self.payload()?),
            program: self,
        };
        serde_json::to_string_pretty(&env).map_err(|e| ProgramError::Decode(e.to_string()))
    }

    /// Decodes a binary or JSON program (told apart by the magic) and checks
    /// version, checksum, model hash and consistency.
    pub fn from_bytes(bytes: &[u8], expected_model: &Sha256Digest) -> Result<Self, ProgramError> {
        let program = Self::decode(bytes)?;
        if program.model_hash != *expected_model {
            return Err(ProgramError::ModelMismatch {
                found: program.model_hash,
                expected: *expected_model,
            });
        }
        program.validate()?;
        Ok(program)
    }

    /// Decodes a binary or JSON program and checks version, checksum and
    /// consistency (which includes that the model hash is that of the
    /// embedded URDF): the program for the robot model it carries.
    pub fn from_bytes_embedded(bytes: &[u8]) -> Result<Self, ProgramError> {
        let program = Self::decode(bytes)?;
        program.validate()?;
        Ok(program)
    }

    fn decode(bytes: &[u8]) -> Result<Self, ProgramError> {
        if bytes.starts_with(&MAGIC) {
            Self::decode_binary(bytes)
        } else {
            Self::decode_json(bytes)
        }
    }

    fn decode_binary(bytes: &[u8]) -> Result<Self, ProgramError> {
        if bytes.len() < HEADER_LEN {
            return Err(ProgramError::NotAProgram(format!(
                "binary program of {} bytes is shorter than its {HEADER_LEN}-byte header",
                bytes.len()
            )));
        }
        let (head, payload) = bytes.split_at(HEADER_LEN);
        let mut v = [0u8; 4];
        v.copy_from_slice(&head[8..12]);
        let version = u32::from_le_bytes(v);
        if version != FORMAT_VERSION {
            return Err(ProgramError::Version {
                found: version,
                expected: FORMAT_VERSION,
            });
        }
        let mut l = [0u8; 8];
        l.copy_from_slice(&head[12..20]);
        let mut stored = [0u8; 32];
        stored.copy_from_slice(&head[20..52]);
        let stored = Sha256Digest(stored);
        let computed = Sha256Digest::of(payload);
        if u64::from_le_bytes(l) != payload.len() as u64 || computed != stored {
            return Err(ProgramError::Corrupted { stored, computed });
        }
        postcard::from_bytes(payload).map_err(|e| ProgramError::Decode(e.to_string()))
    }

    fn decode_json(bytes: &[u8]) -> Result<Self, ProgramError> {
        let head: JsonHead = serde_json::from_slice(bytes)
            .map_err(|e| ProgramError::NotAProgram(format!("neither binary nor JSON: {e}")))?;
        if head.format != JSON_FORMAT {
            return Err(ProgramError::NotAProgram(format!(
                "JSON format is {:?}, expected {JSON_FORMAT:?}",
                head.format
            )));
        }
        if head.version != FORMAT_VERSION {
            return Err(ProgramError::Version {
                found: head.version,
                expected: FORMAT_VERSION,
            });
        }
        let env: JsonEnvelope =
            serde_json::from_slice(bytes).map_err(|e| ProgramError::Decode(e.to_string()))?;
        let computed = Sha256Digest::of(&env.program.payload()?);
        if computed != env.checksum {
            return Err(ProgramError::Corrupted {
                stored: env.checksum,
                computed,
            });
        }
        Ok(env.program)
    }

    /// Loads a program from `path` (binary or JSON) and checks it against
    /// the robot at hand (see [`Self::from_bytes`]).
    pub fn load(path: &Path, expected_model: &Sha256Digest) -> Result<Self, ProgramError> {
        Self::from_bytes(&Self::read_file(path)?, expected_model)
    }

    /// Loads a program from `path` for the robot model it embeds (see
    /// [`Self::from_bytes_embedded`]); [`Self::robot_model`] builds that
    /// model.
    pub fn load_embedded(path: &Path) -> Result<Self, ProgramError> {
        Self::from_bytes_embedded(&Self::read_file(path)?)
    }

    fn read_file(path: &Path) -> Result<Vec<u8>, ProgramError> {
        std::fs::read(path).map_err(|source| ProgramError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// The robot model of the embedded URDF with the program's root and its
    /// held joints welded, as the walker and the simulator use it.
    pub fn robot_model(&self) -> Result<Model, ProgramError> {
        let robot = humanoid_dynamics::urdf::parse_urdf(&self.urdf)
            .map_err(|e| ProgramError::Invalid(format!("embedded URDF: {e}")))?;
        let options = ModelOptions {
            root: self.root.joint(),
            held: self
                .held
                .iter()
                .map(|h| (h.name.clone(), h.value))
                .collect(),
            ..ModelOptions::default()
        };
        Model::from_urdf(&robot, &options)
            .map_err(|e| ProgramError::Invalid(format!("embedded URDF: {e}")))
    }

    /// Writes the program to `path`: JSON if the extension is `json`,
    /// binary otherwise.
    pub fn save(&self, path: &Path) -> Result<(), ProgramError> {
        let bytes = if path.extension().is_some_and(|e| e == "json") {
            self.to_json()?.into_bytes()
        } else {
            self.to_binary()?
        };
        std::fs::write(path, bytes).map_err(|source| ProgramError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// The stance foot of half stride `step` (0 or 1) for phase tracking:
    /// the first contact of its first phase with one.
    pub fn stance_foot(&self, step: u8) -> Option<&str> {
        self.phases
            .iter()
            .filter(|p| p.step == step)
            .find_map(|p| p.contacts.first())
            .map(String::as_str)
    }

    /// The phase active at stride time `t` (s, wrapped into the stride), the
    /// first one listed if phases touch.
    pub fn phase_at(&self, t: f64) -> Option<&Phase> {
        let t = t.rem_euclid(self.stride_period);
        self.phases.iter().find(|p| p.start <= t && t <= p.end)
    }
}

#[derive(Serialize)]
struct JsonEnvelopeRef<'a> {
    format: &'a str,
    version: u32,
    checksum: Sha256Digest,
    program: &'a Program,
}

#[derive(Deserialize)]
struct JsonHead {
    format: String,
    version: u32,
}

#[derive(Deserialize)]
struct JsonEnvelope {
    checksum: Sha256Digest,
    program: Program,
}
