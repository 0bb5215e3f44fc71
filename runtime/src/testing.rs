//! Test doubles the crate ships: synthetic programs, a manual clock and a
//! scripted hardware (see [`crate::hardware`]), for tests of code that uses
//! the runtime and for the crate's own tests; [`gait`] builds a synthetic
//! tud17 walk.

pub mod gait;

use crate::hardware::{Clock, Hardware, Imu, JointSample};
use crate::program::{
    CartesianKeyframe, Compensation, HalfStride, HermiteSpline, JacobiTask, JointLimits,
    JointProgram, Knot, MotorData, PdGains, Phase, Program, Root, Sha256Digest, TaskPoint,
    model_hash,
};
use crate::walker::TaskKinematics;

/// Motor data of the paper's robot class: 20 W, 42 V motors, 4 A H-bridge.
/// R = 10 ohm, K = 0.05 Nm/A, G = 100.
pub fn paper_motor() -> MotorData {
    MotorData {
        resistance: 10.0,
        torque_constant: 0.05,
        gear_ratio: 100.0,
        supply_voltage: Some(42.0),
        current_limit: Some(4.0),
    }
}

/// Cartesian keyframes from no offset at `t = 0` to `dp` at `t` (m).
pub fn ramp_keyframes(t: f64, dp: [f64; 3]) -> Vec<CartesianKeyframe> {
    vec![
        CartesianKeyframe {
            t: 0.0,
            dp: [0.0; 3],
        },
        CartesianKeyframe { t, dp },
    ]
}

/// The reflected rotor inertia of [`paper_motor`]'s drive, `G² J` with
/// tud17's 1.1e-6 kg m² rotor (kg m²).
pub const PAPER_ARMATURE: f64 = 100.0 * 100.0 * 1.1e-6;

/// A joint with reference `q(t) = offset + amplitude sin(2 pi t / period)`
/// sampled at `n` + 1 knots over `[0, period]`, limits +-2 rad, 10 rad/s,
/// 20 Nm, gains kp = 100, kd = 2, [`paper_motor`] with [`PAPER_ARMATURE`].
pub fn sine_joint(name: &str, offset: f64, amplitude: f64, period: f64, n: usize) -> JointProgram {
    let w = 2.0 * std::f64::consts::PI / period;
    let knots = (0..=n)
        .map(|i| {
            let t = period * i as f64 / n as f64;
            Knot {
                t,
                q: offset + amplitude * (w * t).sin(),
                dq: amplitude * w * (w * t).cos(),
            }
        })
        .collect();
    JointProgram {
        name: name.to_string(),
        reference: HermiteSpline::new(knots),
        gains: PdGains { kp: 100.0, kd: 2.0 },
        limits: JointLimits {
            q_min: -2.0,
            q_max: 2.0,
            dq_max: 10.0,
            tau_max: 20.0,
        },
        motor: Some(paper_motor()),
        armature: PAPER_ARMATURE,
    }
}

/// The URDF text [`sine_program`] embeds.
pub const SYNTHETIC_URDF: &str = "<robot name=\"synthetic\"/>";

/// The model hash of the synthetic robot used by [`sine_program`]:
/// [`SYNTHETIC_URDF`] with a fixed root.
pub fn synthetic_model_hash() -> Sha256Digest {
    model_hash(SYNTHETIC_URDF.as_bytes(), Root::Fixed.options())
}

/// A program over `joints` with sine references (amplitude 0.1 rad, stride
/// 1 s, 250 Hz), two phases, no compensation, bound to
/// [`synthetic_model_hash`].
pub fn sine_program(joints: &[&str]) -> Program {
    let period = 1.0;
    Program {
        robot: "synthetic".into(),
        model_hash: synthetic_model_hash(),
        root: Root::Fixed,
        urdf: SYNTHETIC_URDF.into(),
        spec_hash: Sha256Digest::of(b"synthetic spec"),
        control_rate_hz: 250.0,
        stride_period: period,
        joints: joints
            .iter()
            .enumerate()
            .map(|(i, n)| sine_joint(n, 0.05 * i as f64, 0.1, period, 20))
            .collect(),
        phases: vec![
            Phase {
                name: "left_support".into(),
                step: 0,
                start: 0.0,
                end: 0.5,
                contacts: vec!["l_foot".into()],
            },
            Phase {
                name: "right_support".into(),
                step: 1,
                start: 0.5,
                end: 1.0,
                contacts: vec!["r_foot".into()],
            },
        ],
        compensation: Compensation::default(),
        feet: Vec::new(),
        held: Vec::new(),
        tracking: Default::default(),
        mirror: Default::default(),
        balance: Default::default(),
    }
}

/// A half stride of a two-legged synthetic robot with joints `l_hip_roll`,
/// `r_hip_roll`, `l_knee`, `r_knee` over `[0, 0.5]`, chosen periodic under
/// the mirror map (pairs l/r, sign -1 on hip rolls): the left hip roll goes
/// from a to -b, the right one from b to -a; knees from c to d and d to c.
pub fn half_stride() -> HalfStride {
    let h = 0.5;
    let lin = |q0: f64, q1: f64| {
        HermiteSpline::new(vec![
            Knot {
                t: 0.0,
                q: q0,
                dq: 0.0,
            },
            Knot {
                t: h / 2.0,
                q: 0.5 * (q0 + q1),
                dq: (q1 - q0) / h * 1.5,
            },
            Knot {
                t: h,
                q: q1,
                dq: 0.0,
            },
        ])
    };
    let mut program = sine_program(&["l_hip_roll", "r_hip_roll", "l_knee", "r_knee"]);
    let refs = [lin(0.1, -0.2), lin(0.2, -0.1), lin(0.3, 0.6), lin(0.6, 0.3)];
    for (j, r) in program.joints.iter_mut().zip(refs) {
        j.reference = r;
    }
    program.phases = vec![Phase {
        name: "single_support".into(),
        step: 0,
        start: 0.0,
        end: h,
        contacts: vec!["l_foot".into()],
    }];
    HalfStride {
        program,
        half_period: h,
    }
}

/// A clock the test sets by hand.
#[derive(Debug, Default)]
pub struct ManualClock {
    t: std::cell::Cell<f64>,
}

impl ManualClock {
    /// A clock at time `t` (s).
    pub fn at(t: f64) -> Self {
        Self {
            t: std::cell::Cell::new(t),
        }
    }

    /// Moves the clock to `t` (s); a clock never goes back, so earlier
    /// times are ignored.
    pub fn set(&self, t: f64) {
        if t > self.t.get() {
            self.t.set(t);
        }
    }
}

impl Clock for ManualClock {
    fn now(&self) -> f64 {
        self.t.get()
    }
}

/// A scripted hardware: each joint follows its setpoint as a first-order
/// lag (`q += alpha (q_d - q)` per [`Self::step`]), the current is
/// proportional to the tracking error, and faults can be injected per
/// joint. Sample stamps are the time given to [`Self::step`].
#[derive(Clone, Debug)]
pub struct ScriptedHardware {
    /// Joint names.
    pub names: Vec<String>,
    /// Joint positions (rad).
    pub q: Vec<f64>,
    /// Last setpoints received (rad).
    pub setpoints: Vec<f64>,
    /// Number of `write_positions` calls.
    pub writes: usize,
    /// Lag factor per step, in (0, 1].
    pub alpha: f64,
    /// Current per rad of tracking error (A/rad).
    pub amps_per_rad: f64,
    /// Time of the latest sample (s).
    pub now: f64,
    /// Injected: joint whose position reads NaN.
    pub nan_joint: Option<usize>,
    /// Injected: joint whose stamp is frozen at this time.
    pub stale_joint: Option<(usize, f64)>,
    /// Injected: offset added to one joint's reading (rad).
    pub jump: Option<(usize, f64)>,
    /// Injected: joint whose current reads this value (A).
    pub forced_current: Option<(usize, f64)>,
    /// Injected: joint that drifts away from its setpoint by this much (rad)
    /// per [`Self::step`].
    pub drift: Option<(usize, f64)>,
    drifted: f64,
}

impl ScriptedHardware {
    /// Joints `names` at positions `q0`.
    pub fn new(names: &[&str], q0: &[f64]) -> Self {
        Self {
            names: names.iter().map(|s| s.to_string()).collect(),
            q: q0.to_vec(),
            setpoints: q0.to_vec(),
            writes: 0,
            alpha: 1.0,
            amps_per_rad: 5.0,
            now: 0.0,
            nan_joint: None,
            stale_joint: None,
            jump: None,
            forced_current: None,
            drift: None,
            drifted: 0.0,
        }
    }

    /// Advances to time `t`: every joint moves toward its setpoint.
    pub fn step(&mut self, t: f64) {
        self.now = t;
        for (q, s) in self.q.iter_mut().zip(&self.setpoints) {
            *q += self.alpha * (s - *q);
        }
        if let Some((j, d)) = self.drift {
            self.drifted += d;
            self.q[j] = self.setpoints[j] + self.drifted;
        }
    }
}

impl Hardware for ScriptedHardware {
    fn joint_names(&self) -> Vec<String> {
        self.names.clone()
    }

    fn read_joints(&mut self, out: &mut [JointSample]) {
        for (i, o) in out.iter_mut().enumerate() {
            let q = self.q[i] + self.jump.filter(|j| j.0 == i).map_or(0.0, |j| j.1);
            let current = self
                .forced_current
                .filter(|c| c.0 == i)
                .map_or(self.amps_per_rad * (self.setpoints[i] - self.q[i]), |c| c.1);
            *o = JointSample {
                q: if self.nan_joint == Some(i) {
                    f64::NAN
                } else {
                    q
                },
                dq: 0.0,
                current,
                pwm: current / 4.0,
                stamp: self
                    .stale_joint
                    .filter(|s| s.0 == i)
                    .map_or(self.now, |s| s.1),
            };
        }
    }

    fn read_imu(&mut self) -> Option<Imu> {
        None
    }

    fn write_positions(&mut self, q_d: &[f64]) {
        self.setpoints.copy_from_slice(q_d);
        self.writes += 1;
    }

    fn write_torques(&mut self, _tau: &[f64]) -> bool {
        false
    }
}

/// Task kinematics with a constant Jacobian per task (6 x n, row-major),
/// for testing the compensation law against known linear maps.
#[derive(Clone, Debug)]
pub struct ConstantJacobian {
    /// One 6 x n row-major Jacobian per task.
    pub jacobians: Vec<Vec<f64>>,
}

impl TaskKinematics for ConstantJacobian {
    fn set_configuration(&mut self, _q: &[f64]) {}

    fn point_jacobian(&mut self, task: usize, out: &mut [f64]) {
        match self.jacobians.get(task) {
            Some(j) if j.len() == out.len() => out.copy_from_slice(j),
            _ => out.fill(0.0),
        }
    }
}

/// The tud17 motor, [`MotorData::TUD17`].
pub fn tud17_motor() -> MotorData {
    MotorData::TUD17
}

/// The reflected rotor inertia of [`tud17_motor`]'s drive, `G² J` with the
/// 1.1e-6 kg m² rotor of `specs/tud17_half_stride.gait` (kg m²).
pub const TUD17_ARMATURE: f64 = 150.0 * 150.0 * 1.1e-6;

/// A program holding every joint of `posture` (name, rad) constant over a
/// 1 s stride at 250 Hz, gains kp = 100 Nm/rad, kd = 8 Nm s/rad,
/// [`tud17_motor`] with [`TUD17_ARMATURE`], limits +-2.2 rad, 6.5 rad/s, 12 Nm, for the robot of
/// URDF text `urdf` with a floating root.
pub fn hold_program(posture: &[(&str, f64)], urdf: &str) -> Program {
    let mut p = sine_program(&[]);
    p.root = Root::Floating;
    p.urdf = urdf.into();
    p.model_hash = model_hash(urdf.as_bytes(), Root::Floating.options());
    p.robot = "tud17".into();
    p.joints = posture
        .iter()
        .map(|(n, q)| {
            let mut j = sine_joint(n, *q, 0.0, 1.0, 1);
            j.gains = PdGains { kp: 100.0, kd: 8.0 };
            j.motor = Some(tud17_motor());
            j.armature = TUD17_ARMATURE;
            j.limits = JointLimits {
                q_min: -2.2,
                q_max: 2.2,
                dq_max: 6.5,
                tau_max: 12.0,
            };
            j
        })
        .collect();
    p
}

/// A tud17 standing posture with slightly bent knees and flat feet:
/// hip pitch -0.15, knee 0.3, ankle pitch -0.15 rad on both legs, every
/// other joint 0.
pub fn tud17_bent_knees() -> Vec<(&'static str, f64)> {
    vec![
        ("l_hip_x", 0.0),
        ("l_hip_z", 0.0),
        ("l_hip_y", -0.15),
        ("l_knee", 0.3),
        ("l_ankle_y", -0.15),
        ("l_ankle_x", 0.0),
        ("r_hip_x", 0.0),
        ("r_hip_z", 0.0),
        ("r_hip_y", -0.15),
        ("r_knee", 0.3),
        ("r_ankle_y", -0.15),
        ("r_ankle_x", 0.0),
        ("waist_z", 0.0),
        ("l_shoulder_y", 0.0),
        ("l_shoulder_x", 0.0),
        ("r_shoulder_y", 0.0),
        ("r_shoulder_x", 0.0),
    ]
}

/// Jacobi tasks of the paper's heuristic compensation (Sect. 6.2) for
/// tud17: for each leg, the sole centre in the pelvis frame, lateral (y)
/// direction, the leg's six joints, K = `gain` (1/s). `keys` (time s,
/// shift m, over the first half stride) give the lateral shift `d(t)` of
/// the pelvis toward the left foot during the left support; the second half
/// stride repeats them toward the right foot (`-d`). Both soles move by
/// `-d(t)` relative to the pelvis, which keeps the legs consistent in
/// double support and moves the pelvis by `+d` over the feet; each sole's
/// orientation relative to the pelvis is held (m_c = 4), so the shift does
/// not roll the torso over a flat foot.
pub fn tud17_hip_shift_tasks(gain: f64, keys: &[(f64, f64)], stride: f64) -> Vec<JacobiTask> {
    let leg = |s: &str| {
        ["hip_x", "hip_z", "hip_y", "knee", "ankle_y", "ankle_x"]
            .iter()
            .map(|j| format!("{s}_{j}"))
            .collect::<Vec<_>>()
    };
    let half = 0.5 * stride;
    let mut frames: Vec<CartesianKeyframe> = Vec::with_capacity(2 * keys.len());
    for (offset, sign) in [(0.0, 1.0), (half, -1.0)] {
        for (t, d) in keys {
            let t = (t + offset).clamp(0.0, stride);
            if frames.last().is_some_and(|k| k.t >= t) {
                continue;
            }
            frames.push(CartesianKeyframe {
                t,
                dp: [0.0, -sign * d, 0.0],
            });
        }
    }
    ["l", "r"]
        .iter()
        .map(|s| JacobiTask {
            name: format!("{s}_hip_shift"),
            point: TaskPoint::Link {
                link: format!("{s}_sole"),
                offset: [0.0; 3],
            },
            directions: [false, true, false],
            orientation: [true, true, true],
            joints: leg(s),
            gain: (0..16)
                .map(|i| if i % 5 == 0 { gain } else { 0.0 })
                .collect(),
            heuristic: frames.clone(),
            teach_in: Vec::new(),
        })
        .collect()
}
