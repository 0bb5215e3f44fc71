//! The `gait` block: the step, the period and the phase sequence.
//!
//! It reads the step length and the period (free, fixed or a range, all
//! positive), then walks the phases and events in their order: each phase
//! is declared once and has a contact set, at least 2 nodes and a positive
//! duration (or a fraction of the period); a contact change between phases
//! needs its touchdown or lift-off event, and an event needs a phase before
//! it and a foot in the right contact state. Fractions of the period must
//! be able to sum to 100 %, and with a `periodic` block the contact set at
//! the end of the half-stride, mapped through the periodicity map, must be
//! the first phase's.

use super::Checker;
use super::build::{Ctx, Fields, args, block_name_text, block_span};
use super::keywords::{GAIT, PHASE};
use super::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::*;
use crate::source::{FileId, SrcSpan};
use humanoid_grammar::{Block, Entry, Expr as AExpr, Stmt, Term};

/// The walk through the gait's phases and events, in their order.
struct Walk {
    phases: Vec<Phase>,
    events: Vec<Event>,
    event_spans: Vec<SrcSpan>,
    /// Whether every phase and event so far is sound.
    ok: bool,
    /// The phase names declared so far, with their spans.
    seen: Vec<(String, SrcSpan)>,
    /// The contact set before the next phase (none before the first).
    current: Option<Vec<FootId>>,
    last_phase_span: Option<SrcSpan>,
    /// The sums of the lowest and highest fractions of the period.
    frac_lo: f64,
    frac_hi: f64,
    /// Whether any phase's duration is a fraction of the period.
    any_frac: bool,
    /// The last fraction's line (the block's head when there is none).
    frac_span: SrcSpan,
}

/// Checks the `gait` block (`periodic` are the `periodic` blocks).
#[allow(clippy::too_many_arguments)]
pub(super) fn gait(
    c: &mut Checker,
    ctx: &Ctx,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
    feet: &Option<Vec<Foot>>,
    mirror: Option<&Mirror>,
    periodic: &[(FileId, &Block)],
) -> Option<Gait> {
    let fl = c.fields(f, b, GAIT.settings, GAIT.blocks);
    spans.gait = Some(c.sp(f, b.span));
    let step = step(c, spans, f, b, &fl);
    let period = period(c, f, &fl);
    // Walk the statements in order: phases and events interleave.
    let mut w = Walk {
        phases: Vec::new(),
        events: Vec::new(),
        event_spans: Vec::new(),
        ok: true,
        seen: Vec::new(),
        current: None,
        last_phase_span: None,
        frac_lo: 0.0,
        frac_hi: 0.0,
        any_frac: false,
        frac_span: c.sp(f, block_span(b)),
    };
    for s in &b.body {
        match s {
            Stmt::Block(p) if p.kind.name == "phase" => phase(c, ctx, spans, f, p, &mut w),
            Stmt::Entry(e) if e.key().is_some_and(|k| k.name == "event") => {
                event(c, ctx, f, e, &mut w)
            }
            _ => {}
        }
    }
    if w.seen.is_empty() {
        c.push(
            Diagnostic::error(
                Code::MissingBlock,
                "`gait` needs at least one phase",
                c.sp(f, block_span(b)),
                "no phase",
            )
            .with_hint("add `phase NAME { contact …; nodes …; duration … }`"),
        );
        w.ok = false;
    }
    fractions_fit(c, &mut w);
    cycle_closes(c, ctx, &mut w, mirror, periodic);
    spans.events = w.event_spans;
    feet.as_ref()?;
    if !w.ok {
        return None;
    }
    Some(Gait {
        step: step?,
        period: period?,
        phases: w.phases,
        events: w.events,
    })
}

/// The `step LENGTH` line (positive).
fn step(c: &mut Checker, spans: &mut Spans, f: FileId, b: &Block, fl: &Fields) -> Option<f64> {
    c.required(fl, "step", b).and_then(|e| {
        spans.step = Some(c.sp(f, e.span));
        c.positive(f, e, "step LENGTH", Dim::LENGTH, "the step length")
    })
}

/// The `period TIME | MIN .. MAX` line (positive; free when there is none).
fn period(c: &mut Checker, f: FileId, fl: &Fields) -> Option<Period> {
    match c.one(fl, "period") {
        None => Some(Period::Free),
        Some(e) if c.arity(f, e, 1, "period TIME  or  period MIN .. MAX") => match &e.terms[1] {
            t @ Term::Range(..) => c
                .range(f, t, Dim::TIME, "the period")
                .map(|(a, bb)| Period::Between(a, bb)),
            t => c.quantity(f, t, Dim::TIME, "the period").map(Period::Fixed),
        }
        .filter(|p| match p {
            Period::Fixed(v) | Period::Between(v, _) if *v <= 0.0 => {
                c.not_positive("the period", c.sp(f, e.terms[1].span()));
                false
            }
            _ => true,
        }),
        Some(_) => None,
    }
}

/// One `phase NAME { contact …; nodes …; duration … }` block.
fn phase(c: &mut Checker, ctx: &Ctx, spans: &mut Spans, f: FileId, p: &Block, w: &mut Walk) {
    let name = block_name_text(p);
    if let Some((_, first)) = w.seen.iter().find(|(n, _)| *n == name) {
        c.declared_twice(
            Code::PhaseTwice,
            "phase",
            &name,
            c.sp(f, block_span(p)),
            *first,
        );
        w.ok = false;
        return;
    }
    w.seen.push((name.clone(), c.sp(f, block_span(p))));
    let pf = c.fields(f, p, PHASE.settings, PHASE.blocks);
    let mut contacts: Vec<FootId> = Vec::new();
    if let Some(e) = c.required(&pf, "contact", p) {
        let a = args(e);
        let none = matches!(a, [Term::Expr(AExpr::Ident(i))] if i.name == "none");
        if !none {
            for t in a {
                match c.foot_ref(f, ctx, t) {
                    Some(id) if contacts.contains(&id) => c.push(Diagnostic::error(
                        Code::FootTwice,
                        "a foot is listed twice in `contact`",
                        c.sp(f, t.span()),
                        "listed again",
                    )),
                    Some(id) => contacts.push(id),
                    None => w.ok = false,
                }
            }
        }
    }
    contacts.sort();
    let nodes = nodes(c, f, p, &pf);
    let duration = duration(c, f, p, &pf, w);
    // Contact changes into this phase need events.
    if let Some(before) = &w.current {
        for foot in &contacts {
            if !before.contains(foot) {
                let n = &ctx.feet[foot.0].0;
                c.push(
                    Diagnostic::error(
                        Code::ContactWithoutTouchdown,
                        format!("foot `{n}` comes into contact in phase `{name}` without a touchdown event"),
                        c.sp(f, block_span(p)),
                        format!("`{n}` is in contact here but not in the phase before"),
                    )
                    .with_hint(format!("add `event touchdown {n} impact inelastic` before this phase")),
                );
            }
        }
        for foot in before {
            if !contacts.contains(foot) {
                let n = &ctx.feet[foot.0].0;
                c.push(
                    Diagnostic::error(
                        Code::LeavesWithoutLiftoff,
                        format!("foot `{n}` leaves contact before phase `{name}` without a lift-off event"),
                        c.sp(f, block_span(p)),
                        format!("`{n}` is not in contact here"),
                    )
                    .with_hint(format!("add `event liftoff {n}` before this phase")),
                );
            }
        }
    }
    w.current = Some(contacts.clone());
    w.last_phase_span = Some(c.sp(f, block_span(p)));
    match (nodes, duration) {
        (Some(nodes), Some(duration)) => {
            spans.phases.push(c.sp(f, p.span));
            w.phases.push(Phase {
                name,
                contacts,
                nodes,
                mesh: None,
                duration,
            })
        }
        _ => w.ok = false,
    }
}

/// A phase's `nodes N` line (a whole number, at least 2).
fn nodes(c: &mut Checker, f: FileId, p: &Block, pf: &Fields) -> Option<usize> {
    c.required(pf, "nodes", p).and_then(|e| {
        if !c.arity(f, e, 1, "nodes N") {
            return None;
        }
        let v = c.quantity(f, &e.terms[1], Dim::NONE, "the number of nodes")?;
        if v < 2.0 || v.fract() != 0.0 {
            c.push(
                Diagnostic::error(
                    Code::TooFewNodes,
                    format!("a phase needs a whole number of at least 2 nodes, found {v}"),
                    c.sp(f, e.terms[1].span()),
                    "must be >= 2",
                )
                .with_hint("a phase needs a start and an end node"),
            );
            return None;
        }
        Some(v as usize)
    })
}

/// A phase's `duration` line: a positive time or range, or a fraction of
/// the period (above 0 % and at most 100 %, added to the walk's sums).
fn duration(c: &mut Checker, f: FileId, p: &Block, pf: &Fields, w: &mut Walk) -> Option<Duration> {
    c.required(pf, "duration", p).and_then(|e| {
        let a = args(e);
        let of_period = a.len() == 3
            && matches!(&a[1], Term::Expr(AExpr::Ident(i)) if i.name == "of")
            && matches!(&a[2], Term::Expr(AExpr::Ident(i)) if i.name == "period");
        if of_period {
            let (lo, hi) = match &a[0] {
                t @ Term::Range(..) => c.range(f, t, Dim::NONE, "the fraction of the period")?,
                t => {
                    let v = c.quantity(f, t, Dim::NONE, "the fraction of the period")?;
                    (v, v)
                }
            };
            if lo <= 0.0 || hi > 1.0 + 1e-12 {
                c.push(
                    Diagnostic::error(
                        Code::FractionOutOfRange,
                        "a phase's fraction of the period must be above 0 % and at most 100 %",
                        c.sp(f, a[0].span()),
                        format!("{} % .. {} %", lo * 100.0, hi * 100.0),
                    )
                    .with_hint("fractions are written like `80% .. 85% of period`"),
                );
                return None;
            }
            w.frac_lo += lo;
            w.frac_hi += hi;
            w.any_frac = true;
            w.frac_span = c.sp(f, e.span);
            return Some(Duration::FractionOfPeriod(lo, hi));
        }
        if !c.arity(f, e, 1, "duration TIME | MIN .. MAX | A% .. B% of period") {
            return None;
        }
        let d = match &a[0] {
            t @ Term::Range(..) => c
                .range(f, t, Dim::TIME, "the phase duration")
                .map(|(x, y)| Duration::Between(x, y))?,
            t => Duration::Fixed(c.quantity(f, t, Dim::TIME, "the phase duration")?),
        };
        if let Duration::Fixed(v) | Duration::Between(v, _) = d
            && v <= 0.0
        {
            c.not_positive("a phase duration", c.sp(f, a[0].span()));
            return None;
        }
        Some(d)
    })
}

/// One `event touchdown|liftoff FOOT …` line: checks it against the contact
/// set and changes the set.
fn event(c: &mut Checker, ctx: &Ctx, f: FileId, e: &Entry, w: &mut Walk) {
    let a = args(e);
    let Some(cur) = w.current.as_mut() else {
        c.push(
            Diagnostic::error(
                Code::EventBeforePhase,
                "an event before the first phase",
                c.sp(f, e.span),
                "no phase before this event",
            )
            .with_hint("events follow the phase they end"),
        );
        w.ok = false;
        return;
    };
    let Some(kind) = a
        .first()
        .and_then(|t| c.keyword(f, t, &["touchdown", "liftoff"], "event"))
    else {
        if a.is_empty() {
            c.arity(f, e, 2, "event touchdown|liftoff FOOT");
        }
        w.ok = false;
        return;
    };
    let Some(foot) = a.get(1).and_then(|t| c.foot_ref(f, ctx, t)) else {
        if a.len() < 2 {
            c.arity(f, e, 2, "event touchdown|liftoff FOOT");
        }
        w.ok = false;
        return;
    };
    let rest: Vec<String> = a[2..].iter().map(humanoid_grammar::print::term).collect();
    let rest = rest.join(" ");
    let n = ctx.feet[foot.0].0.clone();
    let after = PhaseId(w.phases.len().saturating_sub(1));
    if kind == 0 {
        if !(rest.is_empty() || rest == "impact inelastic") {
            c.push(
                Diagnostic::error(
                    Code::UnknownChoice,
                    format!("unknown touchdown option `{rest}`"),
                    c.sp(f, a[2].span().join(e.span)),
                    "not an option",
                )
                .with_hint("the impact model is `impact inelastic`"),
            );
        }
        if cur.contains(&foot) {
            c.push(
                Diagnostic::error(
                    Code::TouchdownInContact,
                    format!("foot `{n}` touches down while already in contact"),
                    c.sp(f, a[1].span()),
                    "already in contact",
                )
                .with_label(
                    w.last_phase_span.unwrap_or(c.sp(f, e.span)),
                    "in contact in this phase",
                ),
            );
            w.ok = false;
        } else {
            cur.push(foot);
            cur.sort();
        }
        w.events.push(Event {
            after,
            kind: EventKind::Touchdown {
                foot,
                inelastic: true,
            },
        });
    } else {
        if !(rest.is_empty() || rest == "force zero") {
            c.push(
                Diagnostic::error(
                    Code::UnknownChoice,
                    format!("unknown lift-off option `{rest}`"),
                    c.sp(f, a[2].span().join(e.span)),
                    "not an option",
                )
                .with_hint("the lift-off condition is `force zero`"),
            );
        }
        if !cur.contains(&foot) {
            c.push(
                Diagnostic::error(
                    Code::LiftoffNotInContact,
                    format!("foot `{n}` lifts off but is not in contact"),
                    c.sp(f, a[1].span()),
                    "not in contact",
                )
                .with_label(
                    w.last_phase_span.unwrap_or(c.sp(f, e.span)),
                    "not in contact in this phase",
                ),
            );
            w.ok = false;
        } else {
            cur.retain(|x| *x != foot);
        }
        w.events.push(Event {
            after,
            kind: EventKind::Liftoff {
                foot,
                zero_force: rest == "force zero",
            },
        });
    }
    w.event_spans.push(c.sp(f, e.span));
}

/// When every phase's duration is a fraction of the period, the fractions
/// must be able to add up to 100 %.
fn fractions_fit(c: &mut Checker, w: &mut Walk) {
    if w.any_frac
        && (w.frac_lo > 1.0 + 1e-9 || w.frac_hi < 1.0 - 1e-9)
        && w.phases
            .iter()
            .all(|p| matches!(p.duration, Duration::FractionOfPeriod(..)))
    {
        c.push(
            Diagnostic::error(
                Code::FractionsDoNotFit,
                format!("the phases' fractions cannot add up to 100 % of the period ({:.0} % .. {:.0} %)", w.frac_lo * 100.0, w.frac_hi * 100.0),
                w.frac_span,
                "fractions do not fit",
            )
            .with_hint("the fractions of all phases must be able to sum to 100 %"),
        );
        w.ok = false;
    }
}

/// Wrap-around: with a `periodic` block, the contact set at the end of the
/// half-stride, mapped through the periodicity map, must be the first
/// phase's.
fn cycle_closes(
    c: &mut Checker,
    ctx: &Ctx,
    w: &mut Walk,
    mirror: Option<&Mirror>,
    periodic: &[(FileId, &Block)],
) {
    if let (Some(end), Some(first), Some(last_span)) =
        (&w.current, w.phases.first(), w.last_phase_span)
    {
        let uses_mirror = periodic.first().is_some_and(|(_, pb)| {
            pb.body
                .iter()
                .any(|s| matches!(s, Stmt::Entry(e) if e.key().is_some_and(|k| k.name == "map")))
        });
        if !periodic.is_empty() {
            let mut mapped: Vec<FootId> = if uses_mirror {
                match mirror {
                    Some(m) => end.iter().map(|x| m.foot(*x)).collect(),
                    None => end.clone(),
                }
            } else {
                end.clone()
            };
            mapped.sort();
            if (mirror.is_some() || !uses_mirror) && mapped != first.contacts {
                let names = |v: &[FootId]| {
                    let n: Vec<&str> = v.iter().map(|x| ctx.feet[x.0].0.as_str()).collect();
                    if n.is_empty() {
                        "no foot".to_string()
                    } else {
                        n.join(", ")
                    }
                };
                c.push(
                    Diagnostic::error(
                        Code::CycleDoesNotClose,
                        format!(
                            "the half-stride ends with {} in contact, which maps to {} but the first phase starts with {}",
                            names(end),
                            names(&mapped),
                            names(&first.contacts)
                        ),
                        last_span,
                        "contact set at the end",
                    )
                    .with_hint("add the touchdown/lift-off events that close the cycle after the last phase"),
                );
                w.ok = false;
            }
        }
    }
}
