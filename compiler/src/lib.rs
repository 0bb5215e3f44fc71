//! humanoidc: `.gait` specs checked against a URDF robot, lowered to
//! collocation NLPs, solved and emitted as runtime programs.
//!
//! Stages (see ARCHITECTURE.md): [`check`] turns a spec into the
//! [`ir::Problem`] or coded [`diagnostic::Diagnostic`]s; [`cli`] is the
//! command line.

#![warn(missing_docs)]

pub mod check;
pub mod cli;
pub mod constraint;
pub mod cost;
pub mod diagnose;
pub mod diagnostic;
pub mod emit;
pub mod guess;
pub mod ir;
pub mod lower;
pub mod lsp;
pub mod messages;
pub mod nlp_report;
pub mod solve;
pub mod source;
pub mod teach;
pub mod verify;
