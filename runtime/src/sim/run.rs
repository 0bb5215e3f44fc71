//! Closed-loop runs: a [`Walker`] executing a program on the [`Simulator`],
//! the library entry of `humanoidc run PROGRAM --sim`.
//!
//! The walker is activated at t = 0 (the simulated robot stands in the
//! program's start posture, so the ramp just holds it for
//! `min_ramp_time`, and the gait starts from rest over `start_ramp`; with
//! [`RunOptions::moving_start`] the robot starts in motion and neither
//! ramp takes time), then runs `steps` half strides.
//! The physics runs at `1 / dt`, the walker at the program's control rate.
//! Under phase tracking ([`Tracking::Phase`]) a half stride is a touchdown
//! the walker saw ([`Walker::touchdowns`]), not a half period of time: the
//! run ends after `steps` touchdowns, or after twice the planned time.
//! The run stops early on a fall (torso tilt beyond `tilt_bound`, or the
//! origin of a link other than a foot's below `ground_clearance`) or on a
//! safe hold.
//!
//! Tracking errors compare the setpoint written at a tick with the true
//! link angle at that tick; the time series of the plotted joint (the left
//! knee by default, as the paper's Figs. 4 and 6) holds the setpoint, the
//! measured (encoder) and true angles, the motor current and the PWM ratio.

use humanoid_dynamics::{LinkId, Model};
use serde::Serialize;

use crate::hardware::Hardware;
use crate::kinematics::ModelKinematics;
use crate::program::{Program, ProgramError, Tracking, model_hash};
use crate::walker::{Mode, SafetyConfig, Walker};

use super::{SimError, SimOptions, Simulator};

/// Settings of a closed-loop run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Half strides (steps) to run.
    pub steps: usize,
    /// Simulator settings (soles, perturbation, ...).
    pub sim: SimOptions,
    /// Walker fault bounds.
    pub safety: SafetyConfig,
    /// Fall when the torso tilts more than this from upright (rad).
    pub tilt_bound: f64,
    /// Fall when a non-foot link origin comes below this height (m).
    pub ground_clearance: f64,
    /// Joint whose time series is recorded (default: `l_knee` if present,
    /// else the first program joint).
    pub plot_joint: Option<String>,
    /// Start in motion ([`Simulator::start_moving`]) and run the program at
    /// once, without the activation ramp's hold of the start posture: for
    /// compiled gaits, whose start state is not a rest state.
    pub moving_start: bool,
}

impl RunOptions {
    /// 20 steps on [`SimOptions::tud17`], default safety, 0.5 rad tilt
    /// bound, 2 cm clearance.
    pub fn tud17() -> Self {
        Self {
            steps: 20,
            sim: SimOptions::tud17(),
            safety: SafetyConfig::default(),
            tilt_bound: 0.5,
            ground_clearance: 0.02,
            plot_joint: None,
            moving_start: false,
        }
    }
}

impl RunOptions {
    /// [`Self::tud17`] with the soles and the friction of `program`'s feet
    /// ([`SimOptions::for_program`]).
    pub fn for_program(program: &Program) -> Self {
        Self {
            sim: SimOptions::for_program(program),
            ..Self::tud17()
        }
    }
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The URDF given describes another robot than the one the program
    /// was made for (and embeds).
    #[error(
        "this URDF is not the robot {robot} the program was compiled for: {}; recompile the program for this robot",
        shown(differences)
    )]
    UrdfMismatch {
        /// The program's robot.
        robot: String,
        /// What differs ([`crate::urdf_diff::urdf_differences`]).
        differences: Vec<String>,
    },
    /// A URDF cannot be read, or the program's model cannot be built.
    #[error("cannot build the robot model: {0}")]
    Model(String),
    /// The simulator refused its options.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The walker refused the program.
    #[error(transparent)]
    Walker(#[from] crate::walker::WalkerError),
}

/// The first [`SHOWN_DIFFERENCES`] of `differences`, then how many more.
fn shown(differences: &[String]) -> String {
    let mut s = differences
        .iter()
        .take(SHOWN_DIFFERENCES)
        .cloned()
        .collect::<Vec<_>>()
        .join("; ");
    if differences.len() > SHOWN_DIFFERENCES {
        s.push_str(&format!(
            "; and {} more",
            differences.len() - SHOWN_DIFFERENCES
        ));
    }
    s
}

/// How many differences a [`RunError::UrdfMismatch`] message names.
pub const SHOWN_DIFFERENCES: usize = 6;

/// How a run fell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fall {
    /// Time (s).
    pub t: f64,
    /// What happened.
    pub reason: String,
}

/// Tracking statistics of one joint over the running part.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointStats {
    /// URDF joint name.
    pub name: String,
    /// Largest |setpoint - true angle| (rad).
    pub max_error: f64,
    /// RMS of the same (rad).
    pub rms_error: f64,
    /// Largest |motor current| (A); `None` for an ideal torque source,
    /// which has no current.
    pub peak_current: Option<f64>,
    /// Largest |joint torque| of the drive (Nm).
    pub peak_torque: f64,
}

/// Time series of one joint at the walker's rate.
#[derive(Clone, Debug, PartialEq, Default, Serialize)]
pub struct Series {
    /// Joint name.
    pub joint: String,
    /// Time (s).
    pub t: Vec<f64>,
    /// Setpoint q_d (rad).
    pub desired: Vec<f64>,
    /// Encoder reading (rad).
    pub measured: Vec<f64>,
    /// True link angle (rad).
    pub actual: Vec<f64>,
    /// Motor current (A); 0 for an ideal torque source.
    pub current: Vec<f64>,
    /// PWM ratio in [-1, 1]; 0 for an ideal torque source.
    pub pwm: Vec<f64>,
    /// Joint torque of the drive (Nm).
    pub torque: Vec<f64>,
    /// Torso roll about world x (rad; + leans the torso toward -y, the
    /// robot's right).
    pub roll: Vec<f64>,
}

/// What a closed-loop run measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunReport {
    /// Half strides asked for.
    pub steps_requested: usize,
    /// Half strides completed before the end, a fall or a safe hold.
    pub steps_completed: usize,
    /// Simulated time (s).
    pub duration: f64,
    /// Forward (x) displacement of the root from the program start (m).
    pub distance: f64,
    /// Lateral (y) displacement of the root (m).
    pub lateral: f64,
    /// The fall, if any.
    pub fall: Option<Fall>,
    /// Whether the walker ended in safe hold.
    pub safe_hold: bool,
    /// Walker events (time s, description).
    pub events: Vec<(f64, String)>,
    /// Per-joint tracking and current.
    pub joints: Vec<JointStats>,
    /// Largest motor current of any joint (A); `None` when no joint has a
    /// DC motor.
    pub peak_current: Option<f64>,
    /// Largest torso tilt from upright (rad).
    pub max_tilt: f64,
    /// Largest |torso roll| (rad): the tilt toward the swing leg.
    pub max_roll: f64,
    /// RMS torso roll (rad).
    pub rms_roll: f64,
    /// Time series of the plotted joint.
    pub series: Series,
}

impl RunReport {
    /// Why the run did not walk every half stride asked for: its fall, its
    /// safe hold (with the walker's events) or the steps it stopped at;
    /// `None` when it walked them all.
    pub fn shortfall(&self) -> Option<String> {
        if let Some(f) = &self.fall {
            return Some(format!("fell at {:.3} s: {}", f.t, f.reason));
        }
        if self.safe_hold {
            return Some(format!("held safe: {:?}", self.events));
        }
        (self.steps_completed < self.steps_requested).then(|| {
            format!(
                "{} of {} half strides",
                self.steps_completed, self.steps_requested
            )
        })
    }
}

/// Runs `program` in closed loop on the simulated robot of the URDF it
/// embeds, with its root ([`Program::robot_model`]).
pub fn run_closed_loop(program: &Program, options: &RunOptions) -> Result<RunReport, RunError> {
    run_closed_loop_paused(program, options, None)
}

/// [`run_closed_loop`] with teach-in pauses (see [`run_model_paused`]).
pub fn run_closed_loop_paused(
    program: &Program,
    options: &RunOptions,
    pause: Option<(f64, &mut dyn PauseHandler)>,
) -> Result<RunReport, RunError> {
    run_model_paused(program, program_model(program)?, options, pause)
}

/// The model the program runs on: its embedded URDF with its root.
pub fn program_model(program: &Program) -> Result<Model, RunError> {
    program
        .robot_model()
        .map_err(|e: ProgramError| RunError::Model(e.to_string()))
}

/// Checks URDF text `urdf` against the robot the program was made for: the
/// same text (the program's model hash), or a text describing the same
/// robot (no difference in links, joints, masses, inertias or limits,
/// [`crate::urdf_diff`]). Otherwise [`RunError::UrdfMismatch`] names what
/// differs.
pub fn check_urdf(program: &Program, urdf: &str) -> Result<(), RunError> {
    if model_hash(urdf.as_bytes(), program.root.options()) == program.model_hash {
        return Ok(());
    }
    let parse = |text: &str| {
        humanoid_dynamics::urdf::parse_urdf(text).map_err(|e| RunError::Model(e.to_string()))
    };
    let differences = crate::urdf_diff::urdf_differences(&parse(&program.urdf)?, &parse(urdf)?);
    if differences.is_empty() {
        Ok(())
    } else {
        Err(RunError::UrdfMismatch {
            robot: program.robot.clone(),
            differences,
        })
    }
}

/// What a pause of a teach-in run ([`run_model_paused`]) sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PauseState {
    /// Program time since the program started running (s).
    pub t: f64,
    /// Stride time `t mod T` (s).
    pub stride_time: f64,
    /// Half strides completed.
    pub steps: usize,
    /// Torso roll now (rad, + toward the robot's right).
    pub roll: f64,
    /// Mean torso roll since the previous pause (rad).
    pub mean_roll: f64,
    /// Lateral root displacement since the start (m).
    pub lateral: f64,
}

/// What a pause handler decides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PauseAction {
    /// Go on walking.
    Resume,
    /// End the run here (not a fall).
    Stop,
}

/// Called at each pause of a teach-in run, with the walker between two
/// ticks (so that it may change its teach-in keyframes,
/// [`Walker::set_teach_in`]).
pub trait PauseHandler {
    /// Handles one pause.
    fn pause(&mut self, state: &PauseState, walker: &mut Walker) -> PauseAction;
}

/// [`run_closed_loop`] on an already built model (the program's, or one
/// changed from it).
pub fn run_model(
    program: &Program,
    model: Model,
    options: &RunOptions,
) -> Result<RunReport, RunError> {
    run_model_paused(program, model, options, None)
}

/// [`run_model`] that stops the simulated time every `pause.0` seconds of
/// program time (the first pause `pause.0` after the program starts
/// running) and calls `pause.1`: the teach-in session of
/// `humanoidc teach`.
pub fn run_model_paused(
    program: &Program,
    model: Model,
    options: &RunOptions,
    mut pause: Option<(f64, &mut dyn PauseHandler)>,
) -> Result<RunReport, RunError> {
    let feet: Vec<LinkId> = {
        let bodies: Vec<_> = options
            .sim
            .soles
            .iter()
            .filter_map(|s| model.link_id(&s.link))
            .map(|l| model.links[l.0].body)
            .collect();
        (0..model.links.len())
            .filter(|&i| bodies.contains(&model.links[i].body))
            .map(LinkId)
            .collect()
    };
    let mut sim = Simulator::new(model.clone(), program, options.sim.clone())?;
    let mut safety = options.safety;
    if options.moving_start && sim.start_moving(program) {
        // Already in the program's motion: no ramp to it, no initiation.
        safety.min_ramp_time = 0.0;
        safety.start_ramp = 0.0;
    }
    let mut kin = ModelKinematics::new(model, program)?;
    let mut walker = Walker::configure(program.clone(), &sim.joint_names(), safety)?;
    let dt = options.sim.dt;
    let every = (1.0 / (program.control_rate_hz * dt)).round().max(1.0) as u64;
    let ramp = walker.activate(&mut sim, 0.0);
    let half = 0.5 * program.stride_period;
    let phase = matches!(program.tracking, Tracking::Phase(_));
    let budget = if phase { 2.0 } else { 1.0 };
    let t_end = ramp + budget * options.steps as f64 * half + 0.5 * dt;
    let n = program.joints.len();
    let names: Vec<String> = program.joints.iter().map(|j| j.name.clone()).collect();
    let plot = options
        .plot_joint
        .clone()
        .filter(|p| names.contains(p))
        .or_else(|| names.iter().find(|n| *n == "l_knee").cloned())
        .unwrap_or_else(|| names[0].clone());
    let plot_i = names.iter().position(|n| *n == plot).unwrap_or(0);
    let mut max_err = vec![0.0f64; n];
    let mut sq_err = vec![0.0f64; n];
    let mut peak = vec![0.0f64; n];
    let mut peak_tau = vec![0.0f64; n];
    let has_current: Vec<bool> = program
        .joints
        .iter()
        .map(|j| j.actuator().current_limit().is_some())
        .collect();
    let mut samples = 0usize;
    let mut series = Series {
        joint: plot.clone(),
        ..Series::default()
    };
    let (mut max_tilt, mut max_roll, mut sq_roll) = (0.0f64, 0.0f64, 0.0f64);
    let mut t0_run: Option<f64> = None;
    let mut x0 = sim.root_position();
    let mut fall = None;
    let mut k: u64 = 0;
    let mut t_stop = 0.0;
    let (mut next_pause, mut roll_sum, mut roll_n) = (f64::INFINITY, 0.0, 0usize);
    if let Some((every, _)) = &pause
        && every.is_finite()
        && *every > 0.0
    {
        next_pause = *every;
    }
    'ticks: while sim.time() < t_end {
        if k.is_multiple_of(every) {
            let t = sim.time();
            if let (Some(t0), Some((period, handler))) = (t0_run, pause.as_mut())
                && t - t0 >= next_pause - 1e-9
            {
                let r = sim.root_rotation();
                let state = PauseState {
                    t: t - t0,
                    stride_time: (t - t0).rem_euclid(program.stride_period),
                    steps: ((t - t0) / half + 1e-9).floor().max(0.0) as usize,
                    roll: r[(2, 1)].atan2(r[(2, 2)]),
                    mean_roll: roll_sum / roll_n.max(1) as f64,
                    lateral: sim.root_position()[1] - x0[1],
                };
                next_pause += *period;
                roll_sum = 0.0;
                roll_n = 0;
                if handler.pause(&state, &mut walker) == PauseAction::Stop {
                    t_stop = t;
                    break 'ticks;
                }
            }
            let mode = walker.update(&mut sim, &mut kin, t);
            if let Mode::Running { t0 } = mode {
                if t0_run.is_none() {
                    t0_run = Some(t0);
                    x0 = sim.root_position();
                }
                for i in 0..n {
                    let actual = sim.joint_position(&names[i]).unwrap_or(f64::NAN);
                    let e = (walker.desired()[i] - actual).abs();
                    max_err[i] = max_err[i].max(e);
                    sq_err[i] += e * e;
                    let (c, _) = sim.drive_state(&names[i]).unwrap_or((0.0, 0.0));
                    peak[i] = peak[i].max(c.abs());
                    let tau = sim.drive_torque(&names[i]).unwrap_or(0.0);
                    peak_tau[i] = peak_tau[i].max(tau.abs());
                }
                samples += 1;
                let r = sim.root_rotation();
                let roll = r[(2, 1)].atan2(r[(2, 2)]);
                max_roll = max_roll.max(roll.abs());
                sq_roll += roll * roll;
                roll_sum += roll;
                roll_n += 1;
                let (c, p) = sim.drive_state(&plot).unwrap_or((0.0, 0.0));
                series.t.push(t);
                series.desired.push(walker.desired()[plot_i]);
                series.measured.push(walker.measured()[plot_i]);
                series
                    .actual
                    .push(sim.joint_position(&plot).unwrap_or(f64::NAN));
                series.current.push(c);
                series.pwm.push(p);
                series
                    .torque
                    .push(sim.drive_torque(&plot).unwrap_or(f64::NAN));
                series.roll.push(roll);
                if phase && walker.touchdowns() >= options.steps as u64 {
                    t_stop = t;
                    break;
                }
            }
            if mode == Mode::SafeHold {
                t_stop = t;
                break;
            }
            let r = sim.root_rotation();
            let tilt = r[(2, 2)].clamp(-1.0, 1.0).acos();
            max_tilt = max_tilt.max(tilt);
            if tilt > options.tilt_bound {
                fall = Some(Fall {
                    t,
                    reason: format!("torso tilt {tilt:.3} rad beyond {:.3}", options.tilt_bound),
                });
            } else {
                let (z, link) = sim.lowest_link(&feet);
                if z < options.ground_clearance {
                    fall = Some(Fall {
                        t,
                        reason: format!("link {link} touched the ground (z = {z:.4} m)"),
                    });
                }
            }
            if fall.is_some() {
                t_stop = t;
                break;
            }
        }
        sim.step();
        k += 1;
        t_stop = sim.time();
    }
    let steps_completed = if phase {
        (walker.touchdowns() as usize).min(options.steps)
    } else {
        t0_run.map_or(0, |t0| {
            (((t_stop - t0) / half + 1e-9).floor().max(0.0) as usize).min(options.steps)
        })
    };
    let p = sim.root_position();
    let joints = (0..n)
        .map(|i| JointStats {
            name: names[i].clone(),
            max_error: max_err[i],
            rms_error: (sq_err[i] / samples.max(1) as f64).sqrt(),
            peak_current: has_current[i].then_some(peak[i]),
            peak_torque: peak_tau[i],
        })
        .collect();
    Ok(RunReport {
        steps_requested: options.steps,
        steps_completed,
        duration: sim.time(),
        distance: p[0] - x0[0],
        lateral: p[1] - x0[1],
        fall,
        safe_hold: walker.mode() == Mode::SafeHold,
        events: walker
            .events()
            .iter()
            .map(|e| (e.t, format!("{:?}", e.kind)))
            .collect(),
        joints,
        peak_current: has_current.iter().any(|h| *h).then(|| {
            peak.iter()
                .zip(&has_current)
                .filter(|(_, h)| **h)
                .map(|(p, _)| *p)
                .fold(0.0, f64::max)
        }),
        max_tilt,
        max_roll,
        rms_roll: (sq_roll / samples.max(1) as f64).sqrt(),
        series,
    })
}
