//! The `foot` blocks: the feet, their contact geometry and friction.
//!
//! Each `foot NAME { … }` names its link (and optionally the hip link), a
//! contact geometry (exactly one of `sole LENGTH x WIDTH`, both positive,
//! with an optional `reference [x, y]`, or `point`), an optional contact
//! `offset [x, y, z]` and the friction coefficients, which must not be
//! negative: `mu_t`, and `mu_d` (required for a sole, optional for a
//! point). A foot name is declared once; the names go to the context for
//! the later blocks.

use super::Checker;
use super::build::{Ctx, Fields, args, block_name_text, block_span};
use super::keywords::FOOT;
use super::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::*;
use crate::source::FileId;
use humanoid_grammar::{Block, Expr as AExpr, Term};

/// Checks the `foot` blocks; their names go to `ctx.feet`.
pub(super) fn feet(
    c: &mut Checker,
    ctx: &mut Ctx,
    spans: &mut Spans,
    blocks: &[(FileId, &Block)],
) -> Option<Vec<Foot>> {
    let mut out = Vec::new();
    let mut ok = true;
    for (f, b) in blocks {
        let f = *f;
        let name = block_name_text(b);
        if let Some((_, first)) = ctx.feet.iter().find(|(n, _)| *n == name) {
            c.declared_twice(
                Code::FootTwice,
                "foot",
                &name,
                c.sp(f, block_span(b)),
                *first,
            );
            ok = false;
            continue;
        }
        ctx.feet.push((name.clone(), c.sp(f, block_span(b))));
        match foot(c, ctx, f, b, name) {
            Some(foot) => {
                out.push(foot);
                spans.feet.push(c.sp(f, b.span));
            }
            None => ok = false,
        }
    }
    ok.then_some(out)
}

/// One `foot NAME { … }` block.
fn foot(c: &mut Checker, ctx: &Ctx, f: FileId, b: &Block, name: String) -> Option<Foot> {
    let fl = c.fields(f, b, FOOT.settings, FOOT.blocks);
    let link = c.required(&fl, "link", b).and_then(|e| {
        if c.arity(f, e, 1, "link LINK") {
            c.link(f, ctx, &e.terms[1])
        } else {
            None
        }
    });
    let hip = c.one(&fl, "hip").and_then(|e| {
        if c.arity(f, e, 1, "hip LINK") {
            c.link(f, ctx, &e.terms[1])
        } else {
            None
        }
    });
    let offset = match c.one(&fl, "offset") {
        Some(e) if c.arity(f, e, 1, "offset [x, y, z]") => {
            c.vector(f, &e.terms[1], 3, Dim::LENGTH, "the sole offset")
        }
        Some(_) => None,
        None => Some(vec![0.0; 3]),
    };
    let offset = offset.map(|v| [v[0], v[1], v[2]]);
    let mu_t = friction(c, f, b, &fl, "mu_t", true).flatten();
    let shape = shape(c, f, b, &fl, &name, offset);
    match (link, shape, mu_t) {
        (Some(link), Some((shape, mu_d)), Some(mu_t)) => Some(Foot {
            name,
            link,
            shape,
            mu_t,
            mu_d,
            hip,
        }),
        _ => None,
    }
}

/// The friction coefficient `key`: `None` when it is wrong (or missing
/// though `need`ed), `Some(None)` when it is missing and not needed.
fn friction(
    c: &mut Checker,
    f: FileId,
    b: &Block,
    fl: &Fields,
    key: &str,
    need: bool,
) -> Option<Option<f64>> {
    let e = if need {
        c.required(fl, key, b)
    } else {
        c.one(fl, key)
    };
    let Some(e) = e else {
        return if need { None } else { Some(None) };
    };
    if !c.arity(f, e, 1, &format!("{key} VALUE")) {
        return None;
    }
    // A coefficient is a ratio of forces: `80%` reads as 0.8, but a
    // friction coefficient written as a share is almost always a slip.
    if let Term::Expr(humanoid_grammar::Expr::Quantity { unit: Some(u), .. }) = &e.terms[1]
        && u.text == "%"
    {
        c.push(
            Diagnostic::error(
                Code::FrictionAsPercentage,
                format!("friction coefficient `{key}` is written as a percentage"),
                c.sp(f, e.terms[1].span()),
                "a share, not a coefficient",
            )
            .with_hint("write the coefficient as a plain number, e.g. `mu_t 0.8`"),
        );
        return None;
    }
    let v = c.quantity(f, &e.terms[1], Dim::NONE, "a friction coefficient")?;
    if v < 0.0 {
        c.push(
            Diagnostic::error(
                Code::NegativeFriction,
                format!("friction coefficient `{key}` is negative"),
                c.sp(f, e.terms[1].span()),
                "must be >= 0",
            )
            .with_hint("friction coefficients are 0 or more (typically 0.3 to 1)"),
        );
        return None;
    }
    Some(Some(v))
}

/// The contact geometry (exactly one of `sole` and `point`) with its
/// `mu_d`.
fn shape(
    c: &mut Checker,
    f: FileId,
    b: &Block,
    fl: &Fields,
    name: &str,
    offset: Option<[f64; 3]>,
) -> Option<(FootShape, Option<f64>)> {
    match (fl.has("sole"), fl.has("point")) {
        (true, true) => {
            c.push(Diagnostic::error(
                Code::GivenTwice,
                format!("foot `{name}` is given both a sole and a point contact"),
                c.sp(f, block_span(b)),
                "choose one",
            ));
            None
        }
        (false, false) => {
            c.push(
                Diagnostic::error(
                    Code::MissingSetting,
                    format!("foot `{name}` needs `sole` or `point`"),
                    c.sp(f, block_span(b)),
                    "no contact geometry",
                )
                .with_hint("write `sole 16 cm x 9 cm` or `point`"),
            );
            None
        }
        (true, false) => sole(c, f, b, fl, offset),
        (false, true) => {
            let e = c.one(fl, "point")?;
            c.arity(f, e, 0, "point");
            if let Some(r) = c.one(fl, "reference") {
                c.push(Diagnostic::error(
                    Code::UnknownSetting,
                    "a point foot has no reference point",
                    c.sp(f, r.span),
                    "only for soles",
                ));
            }
            let mu_d = friction(c, f, b, fl, "mu_d", false).flatten();
            offset.map(|o| (FootShape::Point { offset: o }, mu_d))
        }
    }
}

/// A sole: `sole LENGTH x WIDTH` (both positive), the `reference` point and
/// the required `mu_d`.
fn sole(
    c: &mut Checker,
    f: FileId,
    b: &Block,
    fl: &Fields,
    offset: Option<[f64; 3]>,
) -> Option<(FootShape, Option<f64>)> {
    let e = c.one(fl, "sole")?;
    let a = args(e);
    let dims = if a.len() == 3 && matches!(&a[1], Term::Expr(AExpr::Ident(i)) if i.name == "x") {
        let l = c.quantity(f, &a[0], Dim::LENGTH, "the sole length");
        let w = c.quantity(f, &a[2], Dim::LENGTH, "the sole width");
        match (l, w) {
            (Some(l), Some(w)) if l > 0.0 && w > 0.0 => Some((l, w)),
            (Some(_), Some(_)) => {
                c.not_positive("sole length and width", c.sp(f, e.span));
                None
            }
            _ => None,
        }
    } else {
        c.push(
            Diagnostic::error(
                Code::MalformedSole,
                "expected `sole LENGTH x WIDTH`",
                c.sp(f, e.span),
                "malformed sole",
            )
            .with_hint("for example `sole 16 cm x 9 cm`"),
        );
        None
    };
    let reference = match c.one(fl, "reference") {
        Some(e) if c.arity(f, e, 1, "reference [x, y]") => {
            c.vector(f, &e.terms[1], 2, Dim::LENGTH, "the reference point")
        }
        Some(_) => None,
        None => Some(vec![0.0; 2]),
    };
    friction(c, f, b, fl, "mu_d", true)
        .flatten()
        .and_then(|mu_d| {
            let (l, w) = dims?;
            let r = reference?;
            Some((
                FootShape::Sole {
                    length: l,
                    width: w,
                    offset: offset?,
                    reference: [r[0], r[1]],
                },
                Some(mu_d),
            ))
        })
}
