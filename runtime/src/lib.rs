//! `humanoid-runtime`: what runs on the robot.
//!
//! * [`program`]: the versioned, checksummed, model-bound [`Program`] that
//!   the compiler emits.
//!
//! This crate never links the parser or the solver: a robot runs a program,
//! not a compiler.

pub mod program;
pub mod testing;

pub use program::{Program, ProgramError};
