//! The `constraint` blocks: one named constraint each.
//!
//! A block holds one constraint line of a kind from the registry in
//! [`crate::constraint`] and a `phases all | P1 P2 …` line naming the
//! phases it applies to. Unknown kinds, nested blocks, a second constraint
//! line and missing lines are reported here; the line itself is checked by
//! its kind's parser ([`ConstraintKind::parse`]).

use super::Checker;
use super::build::{Ctx, args, block_name_text, block_span};
use super::keywords::{CONSTRAINT, constraint_kinds, line_starts};
use super::suggest::similar;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, *};
use crate::source::FileId;
use humanoid_grammar::{Block, Entry, Expr as AExpr, Stmt, Term};

pub(super) fn constraint(
    c: &mut Checker,
    ctx: &Ctx,
    f: FileId,
    b: &Block,
    feet: &Option<Vec<Foot>>,
    gait: Option<&Gait>,
    robot: Option<&ir::Robot>,
) -> Option<Constraint> {
    let kinds = constraint_kinds();
    let keys = line_starts(CONSTRAINT.kind);
    let mut kind_entry: Option<&Entry> = None;
    let mut phases_entry: Option<&Entry> = None;
    for s in &b.body {
        match s {
            Stmt::Entry(e) => match e.key() {
                Some(k) if k.name == "phases" => phases_entry = Some(e),
                Some(k) if kinds.contains(&k.name.as_str()) => {
                    if let Some(first) = kind_entry {
                        c.push(
                            Diagnostic::error(
                                Code::GivenTwice,
                                "a constraint block holds one constraint",
                                c.sp(f, e.span),
                                "a second constraint",
                            )
                            .with_label(c.sp(f, first.span), "first one")
                            .with_hint("write one `constraint NAME { … }` per constraint"),
                        );
                    } else {
                        kind_entry = Some(e);
                    }
                }
                Some(k) => {
                    let s = similar(&k.name, keys.iter().copied());
                    c.push(
                        Diagnostic::error(
                            Code::UnknownConstraint,
                            format!("unknown constraint `{}`", k.name),
                            c.sp(f, k.span),
                            "not a constraint kind",
                        )
                        .with_suggestions(s)
                        .with_hint_if_none(&format!("constraints: {}", kinds.join(", "))),
                    );
                    return None;
                }
                None => {
                    c.push(Diagnostic::error(
                        Code::NotASettingName,
                        "a line in `constraint` must start with a name",
                        c.sp(f, e.span),
                        "expected a name",
                    ));
                    return None;
                }
            },
            Stmt::Block(inner) => {
                c.push(Diagnostic::error(
                    Code::UnknownBlock,
                    format!("unknown block `{}` in `constraint`", inner.kind.name),
                    c.sp(f, inner.kind.span),
                    "not allowed here",
                ));
                return None;
            }
        }
    }
    let name = block_name_text(b);
    let Some(pe) = phases_entry else {
        c.push(
            Diagnostic::error(
                Code::MissingSetting,
                format!("constraint `{name}` needs `phases`"),
                c.sp(f, block_span(b)),
                "no `phases`",
            )
            .with_hint("write `phases all` or name the phases"),
        );
        return None;
    };
    let Some(ke) = kind_entry else {
        c.push(
            Diagnostic::error(
                Code::MissingSetting,
                format!("constraint `{name}` says nothing to constrain"),
                c.sp(f, block_span(b)),
                "no constraint",
            )
            .with_hint(format!("constraints: {}", kinds.join(", "))),
        );
        return None;
    };
    let mut phases = Vec::new();
    for t in args(pe) {
        if matches!(t, Term::Expr(AExpr::Ident(i)) if i.name == "all") {
            phases.extend((0..ctx.phases.len()).map(PhaseId));
        } else if let Some(p) = c.phase_ref(f, ctx, t) {
            phases.push(p);
        }
    }
    if args(pe).is_empty() {
        c.arity(f, pe, 1, "phases all | phases P1 P2 …");
    }
    let kname = ke.key().map(|k| k.name.as_str()).unwrap_or_default();
    let mut parse = crate::constraint::Parse {
        c,
        ctx,
        f,
        entry: ke,
        phases_entry: pe,
        phases: &phases,
        feet,
        gait,
        robot,
        form: "",
    };
    let kind = ConstraintKind::parse(kname, &mut parse)?;
    Some(Constraint { name, phases, kind })
}
