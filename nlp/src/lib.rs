//! `humanoid-nlp`: a sparse nonlinear-programming interface ([`Nlp`]) and
//! solvers for it. It knows nothing about robots: collocation problems from
//! the compiler and textbook test problems look the same here.
//!
//! * [`problem`]: the [`Nlp`] trait, constraint blocks (equalities,
//!   inequalities, second-order cones), [`Options`], [`Solution`] and
//!   [`SolveStatus`].
//! * [`sqp`]: the SQP solver with Clarabel QP subproblems ([`sqp::solve`]).
//! * [`quasi_newton`]: the partitioned SR1 model over [`Nlp::elements`],
//!   used by the SQP and (with `HessianMode::Partitioned`) by IPOPT.
//! * `ipopt` (cargo feature `ipopt`): the IPOPT backend (`ipopt::solve`).

#![warn(missing_docs)]

pub mod problem;
pub mod quasi_newton;
pub mod sqp;

pub use problem::{
    BlockKind, BlockViolation, ConstraintBlock, Element, HessianMode, KktResiduals, LogSink, Nlp,
    Options, ProblemError, Solution, SolveStatus, Structure,
};

#[cfg(feature = "ipopt")]
pub mod ipopt;
