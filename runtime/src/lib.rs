//! `humanoid-runtime`: what runs on the robot.
//!
//! * [`program`]: the versioned, checksummed, model-bound [`Program`] that
//!   the compiler emits;
//! * [`hardware`]: the [`hardware::Hardware`] and [`hardware::Clock`] traits;
//! * [`walker`]: the real-time [`walker::Walker`] (configure / activate /
//!   update / deactivate, Jacobi and teach-in compensation, faults);
//! * [`kinematics`]: Jacobi-task Jacobians from a `humanoid-dynamics` model;
//! * [`sim`]: the simulator (floating base, flat-foot contact, DC motors
//!   or ideal torque sources, 250 Hz PD boards, model errors) and
//!   closed-loop runs;
//! * [`mjcf`]: the robot as a MuJoCo model and the setpoints that replay a
//!   program on it (`humanoidc export --mjcf`), the independent check;
//! * [`teach`]: teach-in recordings (keyframes of hip and joint offsets);
//! * [`urdf_diff`]: what differs between two robot descriptions;
//! * [`testing`]: test doubles (scripted hardware, manual clock, synthetic
//!   programs).
//!
//! This crate never links the parser or the solver: a robot runs a program,
//! not a compiler.

#![warn(missing_docs)]

pub mod hardware;
pub mod kinematics;
pub mod mjcf;
pub mod program;
pub mod sim;
pub mod teach;
pub mod testing;
pub mod urdf_diff;
pub mod walker;

pub use program::{Program, ProgramError};
pub use walker::{Mode, Walker};
