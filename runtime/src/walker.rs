//! The real-time walker: executes a [`Program`] on a [`Hardware`].
//!
//! Lifecycle (as ros2_control's): [`Walker::configure`] allocates everything
//! and matches the program's joints against the hardware's;
//! [`Walker::activate`] starts a slow ramp from the measured posture to the
//! program's start posture; [`Walker::update`] runs once per control tick
//! (the paper: 250 Hz); [`Walker::deactivate`] holds the last setpoints and
//! stops.
//!
//! Per tick, with stride time `tau = (t - t_0) mod T` (time tracking, the
//! default) or `tau` from the measured phase variable (phase tracking,
//! below):
//!
//! 1. `q_t(tau)` from the joint splines; for the first
//!    [`SafetyConfig::start_ramp`] seconds after the activation ramp the
//!    walker blends in from the start posture (not after
//!    [`Walker::start_running`], which starts in motion),
//!    `q_t = q_t(0) + w (q_t(tau) - q_t(0))` with the smoothstep
//!    `w = 3 s² - 2 s³` of `s = (t - t_0) / start_ramp`, so that the
//!    reference starts at rest: a compiled gait starts in motion, and the
//!    jump of the setpoint's rate from standing to that motion would
//!    demand the PD's `kd dq` at once (a start-up current peak);
//! 2. Jacobi compensation (paper Sect. 5): for each task with point `p_c`
//!    (selected directions, root frame, m_c of them) and joints `a`,
//!    `J = d p_c / d q_a` at the measured posture (eq. 7) and
//!    `J# = J^T (J J^T)^-1` (eq. 8). The correction velocity is
//!    `dq_c = J# K e` with `e = Delta p_c(tau) - J Delta q_a`: the paper's
//!    `dp_c = K Delta p_c` with `Delta p_c` read as the remaining error of
//!    the task coordinates, estimated to first order by `J Delta q`. It is
//!    integrated (explicit Euler at the nominal period) into `Delta q`, so
//!    that `J Delta q -> Delta p_c(tau)` with time constant `K^-1`.
//!    `Delta p_c(tau)` is the heuristic trajectory (Sect. 6.2) plus the
//!    teach-in keyframes (Sect. 6.3), both linearly interpolated;
//! 3. per-joint teach-in offsets `Delta q_teach(tau)`, linearly interpolated;
//! 4. `q_d = q_t + Delta q + Delta q_teach`, clamped to the position limits
//!    and rate-limited to `dq_max` per tick;
//! 5. setpoints written to the hardware.
//!
//! # Phase tracking
//!
//! With [`Tracking::Phase`] (hybrid zero dynamics style, for point-foot
//! gaits) the references are indexed by the state, not by the clock. The
//! walker keeps the half stride it is in (`step`, 0 or 1; 0 at the start).
//! Each tick it computes the phase variable `theta` of the measured state
//! (the IMU's root orientation and the stance foot's contact point from the
//! encoders through [`TaskKinematics::stance_point`],
//! [`crate::program::PhaseVariable::value`]), and takes as reference time
//! `tau = step T/2 + t_p(theta)`, with `t_p` the planned time at which the
//! variable had that value ([`PhaseTracking::time_at`], clamped to the
//! half stride: a robot ahead of the plan holds the end posture until its
//! foot lands). A robot slower than planned is thus led through the same
//! postures more slowly, and the PD's rate term follows (its desired rate
//! is the setpoint's change per tick). The half stride ends at touchdown:
//! once `t_p >= T/4`, the swing foot's contact point at or below
//! [`TOUCHDOWN_HEIGHT`] above the stance foot's (root rotation and
//! encoders) switches `step` and the stance foot. Without an IMU reading
//! or stance-foot kinematics the walker falls back to time.
//!
//! # Balance
//!
//! The program's [`crate::program::Balance`] adds feedback on top of the
//! PD loops, each part off unless the program has it:
//!
//! - feed-forward: the plan's joint torques at the references' stride
//!   time `tau` (scaled by the gait initiation's weight), sent with
//!   [`Hardware::write_feedforward`] for the joint loops to add to their
//!   PD torque (zero in safe hold);
//! - foot placement (Raibert's rule): with `v` the root's velocity over
//!   the stance foot in the heading frame, from the IMU's rate and the
//!   encoders' (`v = −R (ω × p_f + J_f dq)`, `p_f` and `J_f` the stance
//!   contact point and its Jacobian, [`TaskKinematics::foot_jacobian`]),
//!   and `v_plan` the plan's at the same half-stride time, the swing foot's
//!   target moves by `Δp = w K (v − v_plan)` (forward, lateral; `K` the
//!   program's gains), `w` a smoothstep from 0 at [`PLACEMENT_FROM`] of the
//!   half stride to 1 at [`PLACEMENT_FULL`]; the swing leg's offsets are
//!   the damped least-squares inverse kinematics of `Δp` (root frame, the
//!   height kept), `Δq = J_sᵀ (J_s J_sᵀ + λ² I)⁻¹ Δp`. The velocity error
//!   is latched at [`PLACEMENT_FROM`] (the Poincaré section): the swing
//!   leg's motion shakes the measured velocity, and a target that
//!   followed it would feed that back at the control rate;
//! - the touchdown correction (with foot placement or torso balance): at
//!   each touchdown the measured joints' difference from the references
//!   (the landed leg's placement offsets, the new swing leg's lag behind
//!   a phase that jumped) is latched and fades out over the first
//!   [`CARRY_UNTIL`] of the half stride, as the transition correction of
//!   hybrid zero dynamics controllers, so that the setpoints start where
//!   the joints are;
//! - torso balance: with `e` the root's roll and pitch minus the plan's
//!   and `ė` the same of its rates, the stance leg's two hip joints (the
//!   first joints in program order whose axes span the root's x-y plane,
//!   [`HIP_AXIS`]) move by `Δ` solving `J_ω Δ = kp e + kd ė` on the x-y
//!   rows of the stance foot's angular Jacobian: with the foot on the
//!   ground, that turns the root back by `kp e + kd ė`.
//!
//! The second half stride is the mirror image of the first: lateral
//! quantities and the roll change sign against the plan. The half stride
//! is phase tracking's, or under time tracking the clock's. All of it
//! is a function of the measured state and the stride time, so the
//! Poincaré map ([`crate::sim::poincare`]) stays one of the state (the
//! latched offsets are gone at its section, mid half stride).
//!
//! Faults — a non-finite or stale sample, an encoder jump, a late tick, a
//! tracking error beyond its bound, a current held at its limit — switch to
//! safe hold: the last setpoints written before the fault are repeated on
//! every later tick. Every event is logged with its time in a preallocated
//! [`EventLog`].
//!
//! `update` is real-time safe: it allocates nothing, locks nothing and does
//! no IO (tested with a counting global allocator in
//! `tests/no_alloc.rs`).

pub mod events;

pub use events::{Event, EventKind, EventLog};

use nalgebra::{Matrix6, Vector6};

use crate::hardware::{Hardware, Imu, JointSample};
use crate::program::{
    CartesianKeyframe, Compensation, JointKeyframe, PhaseTracking, Program, Tracking, plan_at,
    roll_pitch, spline::lerp_keyframes,
};

/// Phase tracking's touchdown: the swing foot's contact point at most this
/// high above the stance foot's (m), measured through the root rotation
/// and the encoders.
pub const TOUCHDOWN_HEIGHT: f64 = 1e-3;

/// Phase tracking looks for the touchdown from this fraction of the
/// planned half stride on, so that the lift-off does not count.
pub const TOUCHDOWN_FROM: f64 = 0.5;

/// Foot placement starts to move the swing foot at this fraction of the
/// half stride ...
pub const PLACEMENT_FROM: f64 = 0.5;

/// ... and moves it by the whole offset from this fraction on.
pub const PLACEMENT_FULL: f64 = 0.8;

/// The touchdown correction is gone at this fraction of the half stride
/// (the Poincaré section's, so that the map stays a function of the
/// state).
pub const CARRY_UNTIL: f64 = 0.5;

/// Damping (m) of the swing leg's least-squares inverse kinematics.
pub const PLACEMENT_DAMPING: f64 = 1e-3;

/// Torso balance takes as hip joints the stance leg's first joints whose
/// axes have at least this much in the root's x-y plane (and are this far
/// from parallel).
pub const HIP_AXIS: f64 = 0.3;

/// `3 x² − 2 x³` of `x` clamped to `[0, 1]`.
fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Fault bounds and activation ramp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyConfig {
    /// A sample older than this is stale (s).
    pub stale_timeout: f64,
    /// Largest credible encoder change in one tick (rad).
    pub encoder_jump: f64,
    /// A tick later than `late_factor` nominal periods is a fault.
    pub late_factor: f64,
    /// Largest tolerated |setpoint - measured| (rad).
    pub tracking_error: f64,
    /// |current| at or above this fraction of the limit counts as saturated.
    pub saturation_fraction: f64,
    /// Consecutive saturated ticks that make a fault.
    pub saturation_ticks: u32,
    /// Joint speed of the activation ramp (rad/s).
    pub ramp_speed: f64,
    /// Shortest activation ramp (s).
    pub min_ramp_time: f64,
    /// Gait initiation (s): the reference blends in from the start
    /// posture at rest over this time after the activation ramp (module
    /// docs); 0 starts the program's motion at once.
    pub start_ramp: f64,
    /// Bound on each joint's Jacobi offset |Delta q| (rad).
    pub max_compensation: f64,
    /// Capacity of the event log.
    pub log_capacity: usize,
}

/// [`SafetyConfig::start_ramp`]'s default (s).
pub const START_RAMP: f64 = 0.1;

impl Default for SafetyConfig {
    fn default() -> Self {
        Self {
            stale_timeout: 0.02,
            encoder_jump: 0.2,
            late_factor: 3.0,
            tracking_error: 0.3,
            saturation_fraction: 0.99,
            saturation_ticks: 50,
            ramp_speed: 0.25,
            min_ramp_time: 1.0,
            start_ramp: START_RAMP,
            max_compensation: 0.3,
            log_capacity: 1024,
        }
    }
}

/// The kinematics of Jacobi tasks: point Jacobians at the measured posture.
///
/// The walker's tasks are indexed as in `program.compensation.tasks`.
/// Implementations must be real-time safe (work in preallocated data).
pub trait TaskKinematics {
    /// Sets the measured joint positions `q` (rad, program joint order,
    /// length = number of program joints) for the following Jacobians.
    fn set_configuration(&mut self, q: &[f64]);

    /// Writes the 6 x n Jacobian (row-major; rows: linear x y z of the
    /// point, then angular x y z of its link, root-frame axes; columns the
    /// task's joints in `task.joints` order) of task `task` with respect to
    /// those joints, root held fixed, into `out` (length 6 n). Angular rows
    /// are zero for the centre of mass.
    fn point_jacobian(&mut self, task: usize, out: &mut [f64]);

    /// The contact point of the stance foot of half stride `step` (0 or 1,
    /// [`Program::stance_foot`]) in the root frame (m), at the
    /// configuration of the last [`Self::set_configuration`]: what phase
    /// tracking reads. `None` when the kinematics has no feet (the walker
    /// then indexes by time).
    fn stance_point(&mut self, step: usize) -> Option<[f64; 3]> {
        let _ = step;
        None
    }

    /// Writes the 6 x n Jacobian (row-major; rows: linear x y z of the
    /// contact point of the stance foot of half stride `step`, then angular
    /// x y z of its link, root-frame axes; columns every program joint in
    /// program order, root held fixed) into `out` (length 6 n), at the
    /// configuration of the last [`Self::set_configuration`]: what balance
    /// reads ([`crate::walker`], "Balance"). Returns `false` (and leaves
    /// `out` unspecified) when the kinematics has no feet.
    fn foot_jacobian(&mut self, step: usize, out: &mut [f64]) -> bool {
        let _ = (step, out);
        false
    }
}

/// Kinematics for programs without Jacobi tasks: every Jacobian is zero
/// (a task would then be singular and skipped).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoKinematics;

impl TaskKinematics for NoKinematics {
    fn set_configuration(&mut self, _q: &[f64]) {}
    fn point_jacobian(&mut self, _task: usize, out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// Why configuration failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum WalkerError {
    /// The program names a joint the hardware does not have.
    #[error("program joint {0} is not among the hardware's joints")]
    UnknownJoint(String),
    /// The program is inconsistent.
    #[error("invalid program: {0}")]
    Invalid(String),
}

/// The walker's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Configured, not active: `update` does nothing.
    Inactive,
    /// Ramping from the activation posture to the program's start.
    Activating {
        /// Activation time (s).
        t0: f64,
        /// Ramp duration (s).
        duration: f64,
    },
    /// Running the program, stride time 0 at `t0`.
    Running {
        /// Program start time (s).
        t0: f64,
    },
    /// Holding the last safe setpoints after a fault.
    SafeHold,
    /// Deactivated: holding, and `update` writes nothing more.
    Stopped,
}

struct Task {
    /// Program joint indices of the task's joints.
    joints: Vec<usize>,
    /// Selected rows of the 6 x n Jacobian.
    rows: [usize; 6],
    mc: usize,
    /// K, m_c x m_c in the top-left block.
    gain: Matrix6<f64>,
    heuristic: Vec<CartesianKeyframe>,
    teach: Vec<CartesianKeyframe>,
    /// 6 x n Jacobian scratch.
    jac: Vec<f64>,
}

/// The walker. See the module documentation.
pub struct Walker {
    program: Program,
    safety: SafetyConfig,
    period: f64,
    /// Hardware index of each program joint.
    hw_of: Vec<usize>,
    n_hw: usize,
    samples: Vec<JointSample>,
    prev_q: Vec<f64>,
    /// Setpoints in hardware order: the last written.
    setpoint_hw: Vec<f64>,
    /// Safe setpoints (hardware order) held in safe hold.
    hold_hw: Vec<f64>,
    /// Program-order buffers.
    q_meas: Vec<f64>,
    q_ref: Vec<f64>,
    q_des: Vec<f64>,
    dq_jacobi: Vec<f64>,
    dq_teach: Vec<f64>,
    q_start: Vec<f64>,
    q_act: Vec<f64>,
    saturated: Vec<u32>,
    /// Each program joint's current limit (A); `None` for a torque source.
    current_limit: Vec<Option<f64>>,
    teach: Vec<Vec<JointKeyframe>>,
    tasks: Vec<Task>,
    mode: Mode,
    /// Whether the running program blends in from the start posture
    /// ([`SafetyConfig::start_ramp`]): after [`Walker::activate`], not
    /// after [`Walker::start_running`].
    initiation: bool,
    last_t: f64,
    first_tick: bool,
    log: EventLog,
    /// The program's phase tracking, if it asks for it.
    phase: Option<PhaseTracking>,
    /// The IMU reading of this tick.
    imu: Option<Imu>,
    /// Phase tracking: the half stride (0 or 1) the robot is in.
    step: usize,
    /// Phase tracking: touchdowns since the program started.
    touchdowns: u64,
    /// Stride time of the last running tick (s).
    tau: f64,
    /// Feed-forward torques (hardware order) written on the last tick.
    ff_hw: Vec<f64>,
    /// Measured joint rates of the last tick (program order).
    dq_meas: Vec<f64>,
    /// Balance offsets of the last tick (rad, program order).
    dq_balance: Vec<f64>,
    /// The touchdown correction: measured joints minus references at the
    /// last touchdown, faded out over the first [`CARRY_UNTIL`] of the
    /// half stride (rad, program order).
    carry: Vec<f64>,
    /// Touchdown correction plus foot-placement offsets of the last tick
    /// (rad, program order).
    dq_place: Vec<f64>,
    /// 6 x n foot Jacobian scratch.
    foot_jac: Vec<f64>,
    /// The half stride of the last balance tick.
    balance_step: usize,
    /// Foot placement's velocity error (forward, lateral; m/s), latched
    /// at [`PLACEMENT_FROM`] of the half stride.
    place_error: Option<[f64; 2]>,
}

impl Walker {
    /// Allocates everything for `program` on hardware whose joints are
    /// `hardware_joints` (in hardware order). Every program joint must be a
    /// hardware joint; hardware joints the program does not drive are held
    /// at their position at activation.
    pub fn configure(
        program: Program,
        hardware_joints: &[String],
        safety: SafetyConfig,
    ) -> Result<Self, WalkerError> {
        program
            .validate()
            .map_err(|e| WalkerError::Invalid(e.to_string()))?;
        let n = program.joints.len();
        let mut hw_of = Vec::with_capacity(n);
        for j in &program.joints {
            let i = hardware_joints
                .iter()
                .position(|h| *h == j.name)
                .ok_or_else(|| WalkerError::UnknownJoint(j.name.clone()))?;
            hw_of.push(i);
        }
        let mut tasks = Vec::with_capacity(program.compensation.tasks.len());
        for t in &program.compensation.tasks {
            let joints: Vec<usize> = t
                .joints
                .iter()
                .map(|n| {
                    program
                        .joint_index(n)
                        .ok_or_else(|| WalkerError::UnknownJoint(n.clone()))
                })
                .collect::<Result<_, _>>()?;
            let mut rows = [0usize; 6];
            let mut mc = 0;
            for (r, sel) in t.directions.iter().chain(&t.orientation).enumerate() {
                if *sel {
                    rows[mc] = r;
                    mc += 1;
                }
            }
            let mut gain = Matrix6::zeros();
            for a in 0..mc {
                for b in 0..mc {
                    gain[(a, b)] = t.gain[a * mc + b];
                }
            }
            tasks.push(Task {
                jac: vec![0.0; 6 * joints.len()],
                joints,
                rows,
                mc,
                gain,
                heuristic: t.heuristic.clone(),
                teach: t.teach_in.clone(),
            });
        }
        let mut teach = vec![Vec::new(); n];
        for t in &program.compensation.joint_teach_in {
            if let Some(i) = program.joint_index(&t.joint) {
                teach[i].extend_from_slice(&t.keyframes);
            }
        }
        let q_start: Vec<f64> = program
            .joints
            .iter()
            .map(|j| j.reference.eval(0.0).0)
            .collect();
        let n_hw = hardware_joints.len();
        let phase = match &program.tracking {
            Tracking::Time => None,
            Tracking::Phase(p) => Some(p.clone()),
        };
        Ok(Self {
            phase,
            imu: None,
            step: 0,
            touchdowns: 0,
            tau: 0.0,
            ff_hw: vec![0.0; n_hw],
            dq_meas: vec![0.0; n],
            dq_balance: vec![0.0; n],
            carry: vec![0.0; n],
            dq_place: vec![0.0; n],
            foot_jac: vec![0.0; 6 * n],
            balance_step: 0,
            place_error: None,
            period: 1.0 / program.control_rate_hz,
            hw_of,
            n_hw,
            samples: vec![JointSample::default(); n_hw],
            prev_q: vec![0.0; n_hw],
            setpoint_hw: vec![0.0; n_hw],
            hold_hw: vec![0.0; n_hw],
            q_meas: vec![0.0; n],
            q_ref: q_start.clone(),
            q_des: q_start.clone(),
            dq_jacobi: vec![0.0; n],
            dq_teach: vec![0.0; n],
            q_act: vec![0.0; n],
            q_start,
            saturated: vec![0; n],
            current_limit: program
                .joints
                .iter()
                .map(|j| j.actuator().current_limit())
                .collect(),
            teach,
            tasks,
            mode: Mode::Inactive,
            initiation: false,
            last_t: 0.0,
            first_tick: true,
            log: EventLog::with_capacity(safety.log_capacity),
            safety,
            program,
        })
    }

    /// Reads the joints and takes their positions (0 where not finite) as
    /// the last measurement, the setpoint and the safe-hold posture: the
    /// state both starts of the walker begin from.
    fn latch_measured<H: Hardware>(&mut self, hw: &mut H) {
        hw.read_joints(&mut self.samples);
        for (h, s) in self.samples.iter().enumerate() {
            let q = if s.q.is_finite() { s.q } else { 0.0 };
            self.prev_q[h] = q;
            self.setpoint_hw[h] = q;
            self.hold_hw[h] = q;
        }
    }

    /// Reads the current posture and starts the ramp to the program's start
    /// posture, taking `max(min_ramp_time, max_i |dq_i| / ramp_speed)`.
    /// Returns the ramp duration (s).
    pub fn activate<H: Hardware>(&mut self, hw: &mut H, t: f64) -> f64 {
        self.latch_measured(hw);
        let mut dist: f64 = 0.0;
        for (i, &h) in self.hw_of.iter().enumerate() {
            self.q_act[i] = self.prev_q[h];
            dist = dist.max((self.q_start[i] - self.q_act[i]).abs());
        }
        let duration = self
            .safety
            .min_ramp_time
            .max(dist / self.safety.ramp_speed.max(1e-9));
        self.reset_feedback();
        self.mode = Mode::Activating { t0: t, duration };
        self.last_t = t;
        self.first_tick = true;
        self.initiation = true;
        self.log.push(t, EventKind::Activated { ramp: duration });
        duration
    }

    /// Starts the program at once from the measured state, without the
    /// activation ramp or the gait initiation: the first tick's setpoints (the references at the
    /// measured phase under phase tracking, at stride time 0 under time
    /// tracking) are written without the rate limit, as if the walker had
    /// been running. For the Poincaré map ([`crate::sim::poincare`]), which
    /// restarts the closed loop at states on its section.
    pub fn start_running<H: Hardware, K: TaskKinematics>(
        &mut self,
        hw: &mut H,
        kin: &mut K,
        t: f64,
    ) -> Mode {
        self.latch_measured(hw);
        for (i, &h) in self.hw_of.iter().enumerate() {
            self.q_meas[i] = self.prev_q[h];
        }
        for (i, &h) in self.hw_of.iter().enumerate() {
            self.dq_meas[i] = self.samples[h].dq;
        }
        self.imu = hw.read_imu();
        self.reset_feedback();
        self.mode = Mode::Running { t0: t };
        // Already in motion: no gait initiation.
        self.initiation = false;
        self.last_t = t;
        self.first_tick = true;
        self.log.push(t, EventKind::Running);
        self.running_tick(kin, 0.0);
        for (i, j) in self.program.joints.iter().enumerate() {
            let q = self.q_des[i].clamp(j.limits.q_min, j.limits.q_max);
            self.q_des[i] = q;
            self.setpoint_hw[self.hw_of[i]] = q;
        }
        hw.write_positions(&self.setpoint_hw);
        self.write_feedforward(hw);
        self.mode
    }

    /// Clears the state of the Jacobi compensation, the saturation counts,
    /// phase tracking and balance, for a start.
    fn reset_feedback(&mut self) {
        self.dq_jacobi.fill(0.0);
        self.saturated.fill(0);
        self.step = 0;
        self.touchdowns = 0;
        self.ff_hw.fill(0.0);
        self.dq_balance.fill(0.0);
        self.carry.fill(0.0);
        self.dq_place.fill(0.0);
        self.balance_step = 0;
        self.place_error = None;
    }

    /// Writes the feed-forward torques of the last tick, if the program
    /// has any (hardware without feed-forward plays PD alone).
    fn write_feedforward<H: Hardware>(&mut self, hw: &mut H) {
        if self.program.balance.feedforward.is_some() {
            hw.write_feedforward(&self.ff_hw);
        }
    }

    /// Safe stop: holds the last setpoints (written once) and stops.
    pub fn deactivate<H: Hardware>(&mut self, hw: &mut H, t: f64) {
        if !matches!(self.mode, Mode::Inactive | Mode::Stopped) {
            if !matches!(self.mode, Mode::SafeHold) {
                self.hold_hw.copy_from_slice(&self.setpoint_hw);
            }
            hw.write_positions(&self.hold_hw);
            self.ff_hw.fill(0.0);
            self.write_feedforward(hw);
        }
        self.mode = Mode::Stopped;
        self.log.push(t, EventKind::Deactivated);
    }

    /// One control tick at time `t` (s, the same monotonic clock as the
    /// hardware's sample stamps). Returns the mode after the tick.
    ///
    /// Real-time safe: allocates nothing, locks nothing, does no IO; its
    /// cost is O(joints + task joints) plus `kin`'s Jacobians.
    pub fn update<H: Hardware, K: TaskKinematics>(
        &mut self,
        hw: &mut H,
        kin: &mut K,
        t: f64,
    ) -> Mode {
        match self.mode {
            Mode::Inactive | Mode::Stopped => return self.mode,
            Mode::SafeHold => {
                hw.read_joints(&mut self.samples);
                hw.write_positions(&self.hold_hw);
                return self.mode;
            }
            _ => {}
        }
        hw.read_joints(&mut self.samples);
        if let Some(fault) = self.check_faults(t) {
            self.log.push(t, fault);
            self.enter_hold(hw, t);
            return self.mode;
        }
        self.last_t = t;
        for (i, &h) in self.hw_of.iter().enumerate() {
            self.q_meas[i] = self.samples[h].q;
            self.dq_meas[i] = self.samples[h].dq;
        }
        for (h, s) in self.samples.iter().enumerate() {
            self.prev_q[h] = s.q;
        }
        if self.phase.is_some() || self.balances() {
            self.imu = hw.read_imu();
        }
        match self.mode {
            Mode::Activating { t0, duration } => {
                let s = if duration > 0.0 {
                    ((t - t0) / duration).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let w = s * s * (3.0 - 2.0 * s);
                for i in 0..self.q_des.len() {
                    self.q_ref[i] = self.q_act[i] + w * (self.q_start[i] - self.q_act[i]);
                    self.q_des[i] = self.q_ref[i];
                }
                if s >= 1.0 {
                    self.mode = Mode::Running { t0: t };
                    self.log.push(t, EventKind::Running);
                }
            }
            Mode::Running { t0 } => self.running_tick(kin, t - t0),
            _ => {}
        }
        self.clamp_and_write(hw);
        self.write_feedforward(hw);
        self.mode
    }

    /// Whether the program asks for foot placement or torso balance.
    fn balances(&self) -> bool {
        let b = &self.program.balance;
        b.foot_placement.is_some() || b.torso.is_some()
    }

    fn check_faults(&mut self, t: f64) -> Option<EventKind> {
        let dt = t - self.last_t;
        let late = !(dt.is_finite() && dt >= 0.0 && dt <= self.safety.late_factor * self.period);
        if late && !self.first_tick {
            return Some(EventKind::LateTick { dt });
        }
        self.first_tick = false;
        let mut fault = None;
        for (i, &h) in self.hw_of.iter().enumerate() {
            let s = self.samples[h];
            if !(s.q.is_finite()
                && s.dq.is_finite()
                && s.current.is_finite()
                && s.stamp.is_finite())
            {
                return Some(EventKind::NonFinite { joint: i });
            }
            let age = t - s.stamp;
            if age > self.safety.stale_timeout {
                return Some(EventKind::Stale { joint: i, age });
            }
            let jump = s.q - self.prev_q[h];
            if jump.abs() > self.safety.encoder_jump {
                return Some(EventKind::EncoderJump { joint: i, jump });
            }
            let error = self.setpoint_hw[h] - s.q;
            if fault.is_none() && error.abs() > self.safety.tracking_error {
                fault = Some(EventKind::TrackingError { joint: i, error });
            }
            // A torque source has no current to saturate.
            let Some(limit) = self.current_limit[i] else {
                continue;
            };
            if s.current.abs() >= self.safety.saturation_fraction * limit {
                self.saturated[i] += 1;
                if fault.is_none() && self.saturated[i] >= self.safety.saturation_ticks {
                    fault = Some(EventKind::CurrentSaturation {
                        joint: i,
                        current: s.current,
                    });
                }
            } else {
                self.saturated[i] = 0;
            }
        }
        fault
    }

    fn enter_hold<H: Hardware>(&mut self, hw: &mut H, t: f64) {
        self.hold_hw.copy_from_slice(&self.setpoint_hw);
        self.mode = Mode::SafeHold;
        self.log.push(t, EventKind::SafeHold);
        hw.write_positions(&self.hold_hw);
        // The hold is the PD's alone.
        self.ff_hw.fill(0.0);
        self.write_feedforward(hw);
    }

    /// The stride time of phase tracking (module docs), switching the half
    /// stride at touchdown; `None` without an IMU reading or stance-foot
    /// kinematics. Expects `kin` at the measured configuration.
    fn phase_time<K: TaskKinematics>(&mut self, kin: &mut K) -> Option<f64> {
        let p = self.phase.as_ref()?;
        let imu = self.imu?;
        let [w, x, y, z] = imu.orientation;
        let r = *nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z))
            .to_rotation_matrix()
            .matrix();
        let half = 0.5 * self.program.stride_period;
        let stance = nalgebra::Vector3::from(kin.stance_point(self.step)?);
        let swing = nalgebra::Vector3::from(kin.stance_point(1 - self.step)?);
        let mut s = p.time_at(p.variable.value(&r, &stance));
        let height = (r * (swing - stance))[2];
        if s >= TOUCHDOWN_FROM * half && height <= TOUCHDOWN_HEIGHT {
            self.step = 1 - self.step;
            self.touchdowns += 1;
            s = p.time_at(p.variable.value(&r, &swing));
        }
        Some(self.step as f64 * half + s)
    }

    fn running_tick<K: TaskKinematics>(&mut self, kin: &mut K, elapsed: f64) {
        if !self.tasks.is_empty() || self.phase.is_some() || self.balances() {
            kin.set_configuration(&self.q_meas);
        }
        let tau = match self.phase_time(kin) {
            Some(tau) => tau,
            None => elapsed.rem_euclid(self.program.stride_period),
        };
        self.tau = tau;
        let ramp = if self.initiation {
            self.safety.start_ramp
        } else {
            0.0
        };
        let w = if ramp > 0.0 && elapsed < ramp {
            let s = (elapsed / ramp).max(0.0);
            s * s * (3.0 - 2.0 * s)
        } else {
            1.0
        };
        for (i, j) in self.program.joints.iter().enumerate() {
            let q = j.reference.eval(tau).0;
            self.q_ref[i] = self.q_start[i] + w * (q - self.q_start[i]);
            self.dq_teach[i] = lerp_keyframes(&self.teach[i], |k| (k.t, [k.dq]), tau)[0];
        }
        if let Some(ff) = &self.program.balance.feedforward {
            for (i, &h) in self.hw_of.iter().enumerate() {
                self.ff_hw[h] = w * ff.eval(i, tau);
            }
        }
        if self.balances() {
            self.balance_tick(kin, tau, w);
        }
        let dt = self.period;
        let bound = self.safety.max_compensation;
        for (k, task) in self.tasks.iter_mut().enumerate() {
            kin.point_jacobian(k, &mut task.jac);
            let n = task.joints.len();
            let key = |c: &CartesianKeyframe| (c.t, c.dp);
            let h = lerp_keyframes(&task.heuristic, key, tau);
            let th = lerp_keyframes(&task.teach, key, tau);
            // e = Delta p_c - J Delta q, selected rows (orientation rows
            // have target 0).
            let mut e = Vector6::zeros();
            let mut jjt = Matrix6::identity();
            for a in 0..task.mc {
                let ra = task.rows[a];
                let mut jdq = 0.0;
                for (c, &j) in task.joints.iter().enumerate() {
                    jdq += task.jac[ra * n + c] * self.dq_jacobi[j];
                }
                let target = if ra < 3 { h[ra] + th[ra] } else { 0.0 };
                e[a] = target - jdq;
                for b in 0..task.mc {
                    let rb = task.rows[b];
                    let mut s = 0.0;
                    for c in 0..n {
                        s += task.jac[ra * n + c] * task.jac[rb * n + c];
                    }
                    jjt[(a, b)] = s;
                }
            }
            let y = match jjt.cholesky() {
                Some(c) if jjt.determinant().abs() > 1e-16 => c.solve(&(task.gain * e)),
                _ => {
                    self.log
                        .push(self.last_t, EventKind::JacobiSingular { task: k });
                    continue;
                }
            };
            for (c, &j) in task.joints.iter().enumerate() {
                let mut v = 0.0;
                for a in 0..task.mc {
                    v += task.jac[task.rows[a] * n + c] * y[a];
                }
                self.dq_jacobi[j] = (self.dq_jacobi[j] + dt * v).clamp(-bound, bound);
            }
        }
        for i in 0..self.q_des.len() {
            self.q_des[i] =
                self.q_ref[i] + self.dq_jacobi[i] + self.dq_teach[i] + self.dq_balance[i];
        }
    }

    /// Foot placement and torso balance at stride time `tau` (module docs,
    /// "Balance"), scaled by the gait initiation's weight `w`, into
    /// `dq_balance`. Expects `kin` at the measured configuration; without
    /// an IMU reading or foot kinematics the offsets are 0.
    fn balance_tick<K: TaskKinematics>(&mut self, kin: &mut K, tau: f64, w: f64) {
        use nalgebra::{Matrix2, Matrix3, Rotation3, Vector2, Vector3};
        self.dq_balance.fill(0.0);
        let half = 0.5 * self.program.stride_period;
        let step = match self.phase {
            Some(_) => self.step,
            None => usize::from(tau >= half),
        };
        let s = (tau - step as f64 * half).clamp(0.0, half);
        let frac = s / half;
        if step != self.balance_step {
            // Touchdown: the setpoints start at the measured joints.
            for i in 0..self.carry.len() {
                self.carry[i] =
                    self.q_meas[i] - (self.q_ref[i] + self.dq_jacobi[i] + self.dq_teach[i]);
            }
            self.balance_step = step;
        }
        let n = self.q_des.len();
        let fade = 1.0 - smoothstep(frac / CARRY_UNTIL);
        for i in 0..n {
            self.dq_place[i] = fade * self.carry[i];
        }
        let (Some(imu), Some(plan)) = (self.imu, plan_at(&self.program.balance.plan, s)) else {
            self.dq_balance.copy_from_slice(&self.dq_place);
            return;
        };
        let [qw, qx, qy, qz] = imu.orientation;
        let r =
            *nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(qw, qx, qy, qz))
                .to_rotation_matrix()
                .matrix();
        let yaw = r[(1, 0)].atan2(r[(0, 0)]);
        let r_h = *Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).matrix();
        // The second half stride is the mirror image of the first: lateral
        // quantities and the roll change sign.
        let m = if step == 1 { -1.0 } else { 1.0 };
        let Some(p_f) = kin.stance_point(step).map(Vector3::from) else {
            self.dq_balance.copy_from_slice(&self.dq_place);
            return;
        };
        if !kin.foot_jacobian(step, &mut self.foot_jac) {
            self.dq_balance.copy_from_slice(&self.dq_place);
            return;
        }
        let jac = &self.foot_jac;
        let mut jdq = Vector3::zeros();
        for c in 0..n {
            for a in 0..3 {
                jdq[a] += jac[a * n + c] * self.dq_meas[c];
            }
        }
        let omega = Vector3::from(imu.angular_velocity);
        // Root velocity over the stance point, heading frame.
        let v_h = r_h.transpose() * (-(r * (omega.cross(&p_f) + jdq)));
        if let Some(fp) = self.program.balance.foot_placement {
            let now = [v_h[0] - plan.velocity[0], m * v_h[1] - plan.velocity[1]];
            if frac < PLACEMENT_FROM {
                self.place_error = None;
            } else if self.place_error.is_none() {
                self.place_error = Some(now);
            }
            let e = Vector2::from(self.place_error.unwrap_or([0.0; 2]));
            let wp = w * smoothstep((frac - PLACEMENT_FROM) / (PLACEMENT_FULL - PLACEMENT_FROM));
            let dp_h = Vector3::new(wp * fp.gain[0] * e[0], wp * m * fp.gain[1] * e[1], 0.0);
            let dp = r.transpose() * (r_h * dp_h);
            if wp > 0.0 && kin.foot_jacobian(1 - step, &mut self.foot_jac) {
                let jac = &self.foot_jac;
                let mut jjt = Matrix3::identity() * PLACEMENT_DAMPING * PLACEMENT_DAMPING;
                for a in 0..3 {
                    for b in 0..3 {
                        jjt[(a, b)] += (0..n).map(|c| jac[a * n + c] * jac[b * n + c]).sum::<f64>();
                    }
                }
                if let Some(y) = jjt.cholesky().map(|ch| ch.solve(&dp)) {
                    for c in 0..n {
                        self.dq_place[c] += (0..3).map(|a| jac[a * n + c] * y[a]).sum::<f64>();
                    }
                }
                // The stance Jacobian again, for the torso.
                kin.foot_jacobian(step, &mut self.foot_jac);
            }
        }
        self.dq_balance.copy_from_slice(&self.dq_place);
        if let Some(tb) = self.program.balance.torso {
            let rp = roll_pitch(&r);
            let e = Vector2::new(rp[0] - m * plan.roll_pitch[0], rp[1] - plan.roll_pitch[1]);
            let de = Vector2::new(omega[0] - m * plan.rate[0], omega[1] - plan.rate[1]);
            let c = w * (tb.kp * e + tb.kd * de);
            // The stance leg's hip: the first two joints (program order)
            // whose axes span the root's x-y plane.
            let jac = &self.foot_jac;
            let col = |k: usize| Vector2::new(jac[3 * n + k], jac[4 * n + k]);
            let first = (0..n).find(|&k| col(k).norm() > HIP_AXIS);
            let second = first.and_then(|a| {
                (a + 1..n).find(|&k| {
                    let (u, v) = (col(a), col(k));
                    (u[0] * v[1] - u[1] * v[0]).abs() > HIP_AXIS * u.norm() * v.norm()
                })
            });
            if let (Some(a), Some(b)) = (first, second) {
                let j2 = Matrix2::from_columns(&[col(a), col(b)]);
                if let Some(x) = j2.try_inverse().map(|inv| inv * c) {
                    self.dq_balance[a] += x[0];
                    self.dq_balance[b] += x[1];
                }
            }
        }
    }

    fn clamp_and_write<H: Hardware>(&mut self, hw: &mut H) {
        for (i, j) in self.program.joints.iter().enumerate() {
            let h = self.hw_of[i];
            let l = &j.limits;
            let step = l.dq_max * self.period;
            let prev = self.setpoint_hw[h];
            let q = self.q_des[i].clamp(l.q_min, l.q_max);
            let q = q.clamp(prev - step, prev + step);
            self.q_des[i] = q;
            self.setpoint_hw[h] = q;
        }
        hw.write_positions(&self.setpoint_hw);
    }

    /// Replaces the teach-in keyframes (the Jacobi tasks' `teach_in`, by
    /// task index, and the per-joint teach-in) with those of
    /// `compensation`, whose tasks must be the program's. For the pauses
    /// of a teach-in session: not real-time safe (it allocates), call it
    /// between ticks.
    pub fn set_teach_in(&mut self, compensation: &Compensation) -> Result<(), WalkerError> {
        if compensation.tasks.len() != self.tasks.len() {
            return Err(WalkerError::Invalid(format!(
                "{} teach-in tasks for {} Jacobi tasks",
                compensation.tasks.len(),
                self.tasks.len()
            )));
        }
        let mut teach = vec![Vec::new(); self.program.joints.len()];
        for t in &compensation.joint_teach_in {
            let i = self
                .program
                .joint_index(&t.joint)
                .ok_or_else(|| WalkerError::UnknownJoint(t.joint.clone()))?;
            teach[i].extend_from_slice(&t.keyframes);
        }
        for (task, new) in self.tasks.iter_mut().zip(&compensation.tasks) {
            task.teach.clone_from(&new.teach_in);
        }
        self.teach = teach;
        for (task, new) in self
            .program
            .compensation
            .tasks
            .iter_mut()
            .zip(&compensation.tasks)
        {
            task.teach_in.clone_from(&new.teach_in);
        }
        self.program
            .compensation
            .joint_teach_in
            .clone_from(&compensation.joint_teach_in);
        Ok(())
    }

    /// Touchdowns (half strides completed) under phase tracking since the
    /// program started; 0 under time tracking.
    pub fn touchdowns(&self) -> u64 {
        self.touchdowns
    }

    /// The half stride (0 or 1) phase tracking is in.
    pub fn step(&self) -> usize {
        self.step
    }

    /// Stride time (s) the references were taken at on the last running
    /// tick.
    pub fn stride_time(&self) -> f64 {
        self.tau
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The event log.
    pub fn events(&self) -> &EventLog {
        &self.log
    }

    /// The program being run.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// Reference `q_t` of the last tick (rad, program joint order).
    pub fn reference(&self) -> &[f64] {
        &self.q_ref
    }

    /// Setpoints `q_d` written on the last tick (rad, program joint order).
    pub fn desired(&self) -> &[f64] {
        &self.q_des
    }

    /// Jacobi offsets `Delta q` (rad, program joint order).
    pub fn jacobi_offsets(&self) -> &[f64] {
        &self.dq_jacobi
    }

    /// Teach-in offsets of the last tick (rad, program joint order).
    pub fn teach_offsets(&self) -> &[f64] {
        &self.dq_teach
    }

    /// Measured joint positions of the last tick (rad, program joint order).
    pub fn measured(&self) -> &[f64] {
        &self.q_meas
    }

    /// Setpoints (rad) in hardware order, as last written.
    pub fn setpoints(&self) -> &[f64] {
        &self.setpoint_hw
    }

    /// Number of hardware joints.
    pub fn hardware_joints(&self) -> usize {
        self.n_hw
    }
}
