//! The hardware abstraction the walker drives: a robot's motion-control
//! boards or the simulator ([`crate::sim`]).
//!
//! The paper's robot (Appendix A) has microcontroller boards that run the
//! joint PD position loops at 250 Hz and exchange, per transfer, new
//! setpoints for the measured encoder positions and motor currents. The
//! trait mirrors that: [`Hardware::read_joints`] fills one [`JointSample`]
//! per joint, [`Hardware::write_positions`] sends position setpoints (or
//! [`Hardware::write_torques`] torques where the hardware allows it), and
//! [`Hardware::write_feedforward`] torques the loops add to their PD
//! torque where the boards take them.
//!
//! Every method called from the control loop takes preallocated slices and
//! must not allocate, lock or block for long: it runs inside
//! [`crate::walker::Walker::update`].

/// One joint's measurement.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointSample {
    /// Joint position (rad).
    pub q: f64,
    /// Joint velocity (rad/s).
    pub dq: f64,
    /// Motor current (A), signed.
    pub current: f64,
    /// PWM duty ratio in [-1, 1] (the commanded voltage over the supply).
    pub pwm: f64,
    /// Time (s, on the hardware's monotonic clock) at which this joint's
    /// encoder was last sampled; a value that stops advancing is stale.
    pub stamp: f64,
}

/// An inertial measurement of the root (torso) link.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Imu {
    /// Orientation of the root in the world, quaternion `[w, x, y, z]`.
    pub orientation: [f64; 4],
    /// Angular velocity of the root in the root frame (rad/s).
    pub angular_velocity: [f64; 3],
    /// Specific force (acceleration minus gravity) in the root frame (m/s^2).
    pub linear_acceleration: [f64; 3],
}

/// A robot's joint-level interface.
pub trait Hardware {
    /// Names of the joints in the order of every slice below. Called at
    /// configuration time only (it may allocate).
    fn joint_names(&self) -> Vec<String>;

    /// Fills `out[i]` with joint `i`'s latest sample; `out.len()` equals the
    /// number of joints. Real-time safe.
    fn read_joints(&mut self, out: &mut [JointSample]);

    /// The latest IMU reading, if the robot has an IMU. Real-time safe.
    fn read_imu(&mut self) -> Option<Imu>;

    /// Sends position setpoints (rad), one per joint, to the joint PD loops.
    /// Real-time safe.
    fn write_positions(&mut self, q_d: &[f64]);

    /// Sends joint torques (Nm), one per joint, where the hardware supports
    /// torque control; returns `false` (and does nothing) otherwise.
    /// Real-time safe.
    fn write_torques(&mut self, tau: &[f64]) -> bool;

    /// Sends feed-forward torques (Nm), one per joint, that the joint loops
    /// add to their PD torque until the next call (as the ODRI and most
    /// torque-controlled boards take `tau_ff` beside the position
    /// setpoint); returns `false` (and does nothing) where the hardware
    /// runs PD alone. Real-time safe.
    fn write_feedforward(&mut self, tau: &[f64]) -> bool {
        let _ = tau;
        false
    }
}

/// A monotonic clock (s). Real-time safe.
pub trait Clock {
    /// Seconds since an arbitrary fixed origin; never decreases.
    fn now(&self) -> f64;
}

/// The operating system's monotonic clock.
#[derive(Clone, Copy, Debug)]
pub struct SystemClock {
    origin: std::time::Instant,
}

impl SystemClock {
    /// A clock whose origin is now.
    pub fn new() -> Self {
        Self {
            origin: std::time::Instant::now(),
        }
    }
}

impl Default for SystemClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for SystemClock {
    fn now(&self) -> f64 {
        self.origin.elapsed().as_secs_f64()
    }
}
