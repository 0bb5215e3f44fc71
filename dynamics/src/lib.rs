//! Rigid-body dynamics of legged robots from URDF, generic over the scalar.
//!
//! See ARCHITECTURE.md for where this crate sits. Modules, one per stage:
//! `urdf` reads a URDF description, `model` builds the immutable `Model`
//! and the preallocated `Data`, `spatial` holds the 6-D algebra, and each
//! algorithm has its own file.

#![warn(missing_docs)]

pub mod aba;
pub mod centroidal;
pub mod com;
pub mod contact;
pub mod contact_derivatives;
pub mod crba;
pub mod derivatives;
pub mod energy;
pub mod ik;
pub mod impact;
pub mod jacobian;
pub mod kinematics;
pub mod model;
pub mod rnea;
pub mod rnea_derivatives;
pub mod spatial;
pub mod stability;
pub mod urdf;

pub use model::{BodyId, Data, JointId, LinkId, Model, ModelError, ModelOptions, RootJoint};
