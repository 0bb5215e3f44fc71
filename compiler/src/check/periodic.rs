//! The `periodic` block: how the end of the half-stride meets its start.
//!
//! It reads the periodicity map (`map mirror`, which needs a `mirror`
//! block, or `map identity`), the offsets `offset x|y|z += LENGTH` (`step`
//! is the gait's step length) and the quantities the required `apply` line
//! makes periodic; it warns and drops `forces` when positions, velocities
//! and torques already imply it.

use super::Checker;
use super::build::args;
use super::keywords::PERIODIC;
use super::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::*;
use crate::source::FileId;
use humanoid_grammar::{Block, Expr as AExpr, OpKind, Term};

pub(super) fn periodic(
    c: &mut Checker,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
    mirror: Option<&Mirror>,
    gait: Option<&Gait>,
) -> Option<Periodic> {
    let fl = c.fields(f, b, PERIODIC.settings, PERIODIC.blocks);
    spans.periodic = Some(c.sp(f, b.span));
    let mut use_mirror = false;
    if let Some(e) = c.one(&fl, "map")
        && c.arity(f, e, 1, "map mirror")
        && c.keyword(f, &e.terms[1], &["mirror", "identity"], "periodicity map") == Some(0)
    {
        use_mirror = true;
        // Only a spec without a `mirror` block gets this: a block that
        // failed has its own diagnostics, and the map it meant stands.
        if mirror.is_none() && spans.mirror.is_none() {
            c.push(
                Diagnostic::error(
                    Code::PeriodicWithoutMirror,
                    "periodicity uses the mirror map, but there is no `mirror` block",
                    c.sp(f, e.span),
                    "no mirror map",
                )
                .with_hint("add `mirror { pair l_* <-> r_* … }`"),
            );
        }
    }
    let mut offset = [0.0; 3];
    for e in fl.all("offset") {
        let a = args(e);
        if a.len() != 3 || !matches!(a[1], Term::Op(OpKind::AddAssign, _)) {
            c.push(
                Diagnostic::error(
                    Code::MalformedOffset,
                    "expected `offset x|y|z += LENGTH`",
                    c.sp(f, e.span),
                    "malformed",
                )
                .with_hint("for example `offset x += step`"),
            );
            continue;
        }
        let Some(axis) = c.keyword(f, &a[0], &["x", "y", "z"], "axis") else {
            continue;
        };
        let v = match &a[2] {
            Term::Expr(AExpr::Ident(i)) if i.name == "step" => gait.map(|g| g.step),
            t => c.quantity(f, t, Dim::LENGTH, "the offset"),
        };
        if let Some(v) = v {
            offset[axis] += v;
        }
    }
    let mut apply = PeriodicApply::default();
    let mut forces_span = None;
    match c.required(&fl, "apply", b) {
        Some(e) => {
            for t in args(e) {
                match c.keyword(
                    f,
                    t,
                    &["positions", "velocities", "forces", "torques"],
                    "periodic quantity",
                ) {
                    Some(0) => apply.positions = true,
                    Some(1) => apply.velocities = true,
                    Some(2) => {
                        apply.forces = true;
                        forces_span = Some(t.span());
                    }
                    Some(_) => apply.torques = true,
                    None => {}
                }
            }
        }
        None => return None,
    }
    if apply.positions
        && apply.velocities
        && apply.torques
        && let Some(sp) = forces_span
    {
        // The contact wrenches are a function of (q, v, τ) through the
        // contact-constrained dynamics; their rows would repeat the others
        // and make the constraint Jacobian rank-deficient.
        c.push(
            Diagnostic::warning(
                Code::ForcesPeriodicityDropped,
                "`forces` follows from `positions`, `velocities` and `torques`; its rows are left out",
                c.sp(f, sp),
                "implied by the others",
            )
            .with_hint("the contact wrenches are a function of the state and the torques: the same rows twice make the constraint Jacobian rank-deficient"),
        );
        apply.forces = false;
    }
    if use_mirror && mirror.is_none() {
        return None;
    }
    Some(Periodic {
        mirror: use_mirror,
        offset,
        apply,
    })
}
