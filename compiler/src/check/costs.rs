//! The `cost` block: the weighted terms of the objective.
//!
//! Each line is `WEIGHT * TERM` or `TERM` (weight 1), optionally followed
//! by `per step`. The term must be a known cost term given once, the weight
//! must not be negative, and the term's own checks
//! ([`crate::cost::Term::check`]) must hold.

use super::Checker;
use super::suggest::similar;
use super::units::Dim;
use crate::cost::CostCheck;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, *};
use crate::source::{FileId, SrcSpan};
use humanoid_grammar::{Block, Expr as AExpr, Ident, Stmt, Term};

pub(super) fn costs(
    c: &mut Checker,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
    robot: Option<&ir::Robot>,
) -> Vec<CostTerm> {
    let mut out = Vec::new();
    let mut seen: Vec<(CostKind, SrcSpan)> = Vec::new();
    for s in &b.body {
        let Stmt::Entry(e) = s else {
            if let Stmt::Block(inner) = s {
                c.push(Diagnostic::error(
                    Code::UnknownBlock,
                    format!("unknown block `{}` in `cost`", inner.kind.name),
                    c.sp(f, inner.kind.span),
                    "not allowed here",
                ));
            }
            continue;
        };
        // WEIGHT * TERM (per step)?  |  TERM (per step)?
        let (weight_expr, term): (Option<&AExpr>, Option<&Ident>) = match e.terms.first() {
            Some(Term::Expr(AExpr::Ident(i))) => (None, Some(i)),
            Some(Term::Expr(AExpr::Binary {
                op: humanoid_grammar::BinOp::Mul,
                lhs,
                rhs,
                ..
            })) => match &**rhs {
                AExpr::Ident(i) => (Some(&**lhs), Some(i)),
                _ => (None, None),
            },
            _ => (None, None),
        };
        let Some(term) = term else {
            c.push(
                Diagnostic::error(
                    Code::MalformedCostTerm,
                    "expected `WEIGHT * TERM` or `TERM`",
                    c.sp(f, e.span),
                    "malformed cost term",
                )
                .with_hint("for example `1.0 * joule_loss per step`"),
            );
            continue;
        };
        let rest: Vec<String> = e.terms[1..]
            .iter()
            .map(humanoid_grammar::print::term)
            .collect();
        let per_step = match rest.join(" ").as_str() {
            "" => false,
            "per step" => true,
            other => {
                c.push(
                    Diagnostic::error(
                        Code::UnknownChoice,
                        format!("unknown cost option `{other}`"),
                        c.sp(f, e.terms[1].span().join(e.span)),
                        "not an option",
                    )
                    .with_hint("the only option is `per step` (divide by the step length)"),
                );
                continue;
            }
        };
        let Some(kind) = CostKind::from_name(&term.name) else {
            let names = CostKind::names();
            let s = similar(&term.name, names.iter().copied());
            c.push(
                Diagnostic::error(
                    Code::UnknownCostTerm,
                    format!("unknown cost term `{}`", term.name),
                    c.sp(f, term.span),
                    "not a cost term",
                )
                .with_suggestions(s)
                .with_hint_if_none(&format!("cost terms: {}", names.join(", "))),
            );
            continue;
        };
        let weight = match weight_expr {
            None => Some(1.0),
            Some(w) => c.quantity(f, &Term::Expr(w.clone()), Dim::NONE, "a cost weight"),
        };
        let Some(weight) = weight else { continue };
        if weight < 0.0 {
            c.push(
                Diagnostic::error(
                    Code::NegativeWeight,
                    format!("the weight of `{}` is negative", term.name),
                    c.sp(f, weight_expr.map_or(term.span, |w| w.span())),
                    "must be >= 0",
                )
                .with_hint("a negative weight would reward the term; weights are 0 or more"),
            );
            continue;
        }
        if let Some((_, first)) = seen.iter().find(|(k, _)| *k == kind) {
            c.push(
                Diagnostic::error(
                    Code::CostTermTwice,
                    format!("cost term `{}` is given twice", term.name),
                    c.sp(f, term.span),
                    "given again here",
                )
                .with_label(*first, "first given here")
                .with_hint("combine the weights into one term"),
            );
            continue;
        }
        let span = c.sp(f, term.span);
        if !kind.check(&mut CostCheck { c, span, robot }) {
            continue;
        }
        seen.push((kind, c.sp(f, term.span)));
        spans.costs.push(c.sp(f, e.span));
        out.push(CostTerm {
            kind,
            weight,
            per_step,
        });
    }
    out
}
