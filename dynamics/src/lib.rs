//! Rigid-body dynamics of legged robots from URDF, generic over the scalar.
//!
//! See ARCHITECTURE.md for where this crate sits. Modules, one per stage:
//! `urdf` reads a URDF description.

pub mod urdf;
pub mod ik;
pub mod stability;
