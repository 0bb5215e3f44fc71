//! Block by block: read the spec's blocks into the IR, reporting as it goes.
//!
//! [`build`] sorts the top-level blocks by kind, reports unknown kinds and
//! a second copy of any block a spec has at most once, and checks the
//! blocks in the order they depend on each other: `robot` (the URDF), the
//! feet, the gait's phase names, `mirror`, `gait`, `periodic`, the
//! constraints, `cost`, `discretization` (or its defaults), `solver` (or
//! its defaults) and `runtime`, each in its own module beside this one. It
//! then warns about feet that are never in contact and about swing-height
//! profiles that rise from a foot at rest (W0005), and builds the IR when
//! every essential block was read.
//!
//! The helpers the block modules share live here: the settings and nested
//! blocks of a block ([`Fields`], `Checker::fields`), single and required
//! settings, arity, keywords, references to joints (by name or pattern),
//! links, feet and phases, and the [`Ctx`] that earlier blocks leave for
//! later ones.

use super::Checker;
use super::constraint::constraint;
use super::costs::costs;
use super::discretization::discretization;
use super::feet::feet;
use super::gait::gait;
use super::keywords::TOP;
use super::mirror::mirror;
use super::periodic::periodic;
use super::robot::robot;
use super::runtime::runtime;
use super::solver::solver;
use super::suggest::similar;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, *};
use crate::source::{FileId, SrcSpan};
use humanoid_grammar::{Block, Entry, Expr as AExpr, Span, Stmt, Term};
use std::collections::BTreeMap;

/// The settings and nested blocks of one block, as `Checker::fields` sorted
/// them.
pub(super) struct Fields<'b> {
    f: FileId,
    entries: Vec<(&'b str, &'b Entry)>,
    /// The nested blocks of the kinds the block takes, in order.
    pub(super) blocks: Vec<&'b Block>,
}

impl Fields<'_> {
    /// Every entry `key`, in order.
    pub(super) fn all(&self, key: &str) -> Vec<&Entry> {
        self.entries
            .iter()
            .filter(|(k, _)| *k == key)
            .map(|(_, e)| *e)
            .collect()
    }
    /// Whether there is an entry `key`.
    pub(super) fn has(&self, key: &str) -> bool {
        self.entries.iter().any(|(k, _)| *k == key)
    }
}

/// The terms of an entry after its key.
pub(super) fn args(e: &Entry) -> &[Term] {
    &e.terms[1..]
}

/// The parts of `name` that the `*`s of `pattern` match, in order, if it
/// matches; each `*` takes the shortest part that lets the rest match.
pub(crate) fn glob(pattern: &str, name: &str) -> Option<Vec<String>> {
    let mut parts = pattern.split('*');
    let first = parts.next()?;
    let rest: Vec<&str> = parts.collect();
    if rest.is_empty() {
        return (pattern == name).then(Vec::new);
    }
    let mut caps = Vec::new();
    glob_from(name.strip_prefix(first)?, &rest, &mut caps).then_some(caps)
}

/// Matches `name` against `* rest[0] * rest[1] …`, pushing the captures.
fn glob_from(name: &str, rest: &[&str], caps: &mut Vec<String>) -> bool {
    let Some((lit, more)) = rest.split_first() else {
        return name.is_empty();
    };
    if more.is_empty() {
        return match name.strip_suffix(lit) {
            Some(cap) => {
                caps.push(cap.to_string());
                true
            }
            None => false,
        };
    }
    for (i, _) in name.match_indices(lit) {
        caps.push(name[..i].to_string());
        if glob_from(&name[i + lit.len()..], more, caps) {
            return true;
        }
        caps.pop();
    }
    false
}

/// `pattern` with its `*`s replaced by `caps`, in order (a `*` without a
/// capture stays).
pub(super) fn unglob(pattern: &str, caps: &[String]) -> String {
    let mut out = String::new();
    for (i, part) in pattern.split('*').enumerate() {
        if i > 0 {
            out.push_str(caps.get(i - 1).map_or("*", String::as_str));
        }
        out.push_str(part);
    }
    out
}

/// The span of a block's kind and name (its head).
pub(super) fn block_span(b: &Block) -> Span {
    b.name
        .as_ref()
        .map_or(b.kind.span, |n| b.kind.span.join(n.span()))
}

/// The URDF as the checker needs it.
pub(crate) struct Urdf {
    /// The link names, by [`LinkId`].
    pub(super) links: Vec<String>,
    /// The joints as the URDF gives them, by [`JointId`].
    pub(super) joints: Vec<ir::Joint>,
    /// What the reader found, for the importer's checks
    /// ([`super::urdf`]).
    pub(super) raw: humanoid_dynamics::urdf::UrdfRobot,
    /// The URDF's path, its text, and its id among the sources once a
    /// diagnostic is placed in it.
    pub(super) file: super::urdf::UrdfFile,
    /// True when the URDF has a defect (E0118–E0122): the checks that
    /// build a model of it are skipped.
    pub(super) defective: bool,
}

/// What the blocks checked so far tell the later ones: the URDF, the
/// feet's and phases' names with their spans.
pub(crate) struct Ctx {
    pub(crate) urdf: Option<Urdf>,
    pub(crate) feet: Vec<(String, SrcSpan)>,
    pub(crate) phases: Vec<String>,
}

impl Checker {
    /// Sorts the lines of block `b` into settings `keys` and nested blocks
    /// `kinds`, reporting everything else.
    pub(super) fn fields<'b>(
        &mut self,
        f: FileId,
        b: &'b Block,
        keys: &[&str],
        kinds: &[&str],
    ) -> Fields<'b> {
        let mut out = Fields {
            f,
            entries: Vec::new(),
            blocks: Vec::new(),
        };
        let what = b.kind.name.as_str();
        for s in &b.body {
            match s {
                Stmt::Entry(e) => match e.key() {
                    Some(k) if keys.contains(&k.name.as_str()) => {
                        out.entries.push((k.name.as_str(), e))
                    }
                    Some(k) if kinds.contains(&k.name.as_str()) => self.push(
                        Diagnostic::error(
                            Code::BlockWithoutBody,
                            format!("`{}` needs a block `{{ … }}` here", k.name),
                            self.sp(f, k.span),
                            "expected `{` after this",
                        )
                        .with_hint(format!("write `{} NAME {{ … }}`", k.name)),
                    ),
                    Some(k) => {
                        let s = similar(&k.name, keys.iter().chain(kinds).copied());
                        self.push(
                            Diagnostic::error(
                                Code::UnknownSetting,
                                format!("unknown setting `{}` in `{what}`", k.name),
                                self.sp(f, k.span),
                                "not a setting of this block",
                            )
                            .with_suggestions(s)
                            .with_hint_if_none(&format!("`{what}` takes: {}", keys.join(", "))),
                        )
                    }
                    None => self.push(Diagnostic::error(
                        Code::NotASettingName,
                        format!("a line in `{what}` must start with the name of a setting"),
                        self.sp(f, e.terms[0].span()),
                        "expected a setting name",
                    )),
                },
                Stmt::Block(inner) => {
                    if kinds.contains(&inner.kind.name.as_str()) {
                        out.blocks.push(inner);
                    } else {
                        let s = similar(&inner.kind.name, kinds.iter().chain(keys).copied());
                        let d = Diagnostic::error(
                            Code::UnknownBlock,
                            format!("unknown block `{}` in `{what}`", inner.kind.name),
                            self.sp(f, inner.kind.span),
                            "not a block kind here",
                        )
                        .with_suggestions(s);
                        let d = if kinds.is_empty() {
                            d.with_hint_if_none(&format!("`{what}` has no nested blocks"))
                        } else {
                            d.with_hint_if_none(&format!(
                                "blocks in `{what}`: {}",
                                kinds.join(", ")
                            ))
                        };
                        self.push(d);
                    }
                }
            }
        }
        out
    }

    /// The single entry `key`; duplicates are reported.
    pub(super) fn one<'b>(&mut self, fl: &Fields<'b>, key: &str) -> Option<&'b Entry> {
        let all: Vec<&Entry> = fl
            .entries
            .iter()
            .filter(|(k, _)| *k == key)
            .map(|(_, e)| *e)
            .collect();
        for dup in all.iter().skip(1) {
            self.push(
                Diagnostic::error(
                    Code::GivenTwice,
                    format!("`{key}` is given twice"),
                    self.sp(fl.f, dup.span),
                    "given again here",
                )
                .with_label(self.sp(fl.f, all[0].span), "first given here"),
            );
        }
        all.first().copied()
    }

    /// Reports `what` `name` declared again at `again` after `first`.
    pub(super) fn declared_twice(
        &mut self,
        code: Code,
        what: &str,
        name: &str,
        again: SrcSpan,
        first: SrcSpan,
    ) {
        self.push(
            Diagnostic::error(
                code,
                format!("{what} `{name}` is declared twice"),
                again,
                "declared again here",
            )
            .with_label(first, "first declared here"),
        );
    }

    /// The single entry `key`, reported when missing (or given twice).
    pub(super) fn required<'b>(
        &mut self,
        fl: &Fields<'b>,
        key: &str,
        b: &Block,
    ) -> Option<&'b Entry> {
        let e = self.one(fl, key);
        if e.is_none() {
            self.push(
                Diagnostic::error(
                    Code::MissingSetting,
                    format!("`{}` needs `{key}`", b.kind.name),
                    self.sp(fl.f, block_span(b)),
                    format!("no `{key}` in this block"),
                )
                .with_hint(format!("add a line `{key} …`")),
            );
        }
        e
    }

    /// Checks that an entry has exactly `n` arguments.
    pub(crate) fn arity(&mut self, f: FileId, e: &Entry, n: usize, form: &str) -> bool {
        let got = e.terms.len() - 1;
        if got == n {
            return true;
        }
        let key = humanoid_grammar::print::term(&e.terms[0]);
        let (message, span, label) = if got > n {
            let s = e.terms[n + 1].span();
            (
                format!("too many values after `{key}`"),
                Span::new(s.start, e.span.end),
                "unexpected",
            )
        } else {
            (format!("missing value after `{key}`"), e.span, "incomplete")
        };
        self.push(
            Diagnostic::error(Code::WrongForm, message, self.sp(f, span), label)
                .with_hint(format!("write `{form}`")),
        );
        false
    }

    /// The index of keyword `t` among `options`; anything else is reported
    /// as an unknown `what`.
    pub(crate) fn keyword(
        &mut self,
        f: FileId,
        t: &Term,
        options: &[&str],
        what: &str,
    ) -> Option<usize> {
        let i = self.name(f, t, what)?;
        if let Some(k) = options.iter().position(|o| *o == i.name) {
            return Some(k);
        }
        let s = similar(&i.name, options.iter().copied());
        self.push(
            Diagnostic::error(
                Code::UnknownChoice,
                format!("unknown {what} `{}`", i.name),
                self.sp(f, i.span),
                format!("not a {what}"),
            )
            .with_suggestions(s)
            .with_hint_if_none(&format!("the choices are: {}", options.join(", "))),
        );
        None
    }

    /// Joints named by `id` (a name or a pattern). Reports unknown names.
    pub(super) fn joints_named(
        &mut self,
        f: FileId,
        ctx: &Ctx,
        name: &str,
        span: Span,
        pattern: bool,
    ) -> Vec<usize> {
        let Some(u) = &ctx.urdf else {
            return Vec::new();
        };
        if pattern {
            let m: Vec<usize> = (0..u.joints.len())
                .filter(|&i| {
                    u.joints[i].kind != JointKind::Fixed && glob(name, &u.joints[i].name).is_some()
                })
                .collect();
            if m.is_empty() {
                self.push(Diagnostic::error(
                    Code::PatternMatchesNothing,
                    format!("pattern `{name}` matches no movable joint of the URDF"),
                    self.sp(f, span),
                    "matches nothing",
                ));
            }
            return m;
        }
        if let Some(i) = u.joints.iter().position(|j| j.name == name) {
            return vec![i];
        }
        let s = similar(name, u.joints.iter().map(|j| j.name.as_str()));
        let links: Vec<&str> = u.links.iter().map(String::as_str).collect();
        let d = Diagnostic::error(
            Code::UnknownJoint,
            format!("unknown joint `{name}`"),
            self.sp(f, span),
            "no joint of this name in the URDF",
        )
        .with_suggestions(s);
        let d = if links.contains(&name) {
            d.with_hint_if_none(&format!("`{name}` is a link, not a joint"))
        } else {
            d
        };
        self.push(d);
        Vec::new()
    }

    /// Joints named by a term (a name or a pattern).
    pub(super) fn joint_term(&mut self, f: FileId, ctx: &Ctx, t: &Term) -> Vec<usize> {
        match t {
            Term::Expr(AExpr::Ident(i)) => self.joints_named(f, ctx, &i.name, i.span, false),
            Term::Expr(AExpr::Pattern(i)) => self.joints_named(f, ctx, &i.name, i.span, true),
            _ => {
                self.push(Diagnostic::error(
                    Code::NameExpected,
                    "expected a joint name or pattern",
                    self.sp(f, t.span()),
                    "expected a joint name",
                ));
                Vec::new()
            }
        }
    }

    /// The link a term names; unknown names are reported.
    pub(super) fn link(&mut self, f: FileId, ctx: &Ctx, t: &Term) -> Option<LinkId> {
        let i = self.name(f, t, "a link name")?;
        let u = ctx.urdf.as_ref()?;
        if let Some(k) = u.links.iter().position(|l| *l == i.name) {
            return Some(LinkId(k));
        }
        let s = similar(&i.name, u.links.iter().map(String::as_str));
        let d = Diagnostic::error(
            Code::UnknownLink,
            format!("unknown link `{}`", i.name),
            self.sp(f, i.span),
            "no link of this name in the URDF",
        )
        .with_suggestions(s);
        let d = if u.joints.iter().any(|j| j.name == i.name) {
            d.with_hint_if_none(&format!("`{}` is a joint, not a link", i.name))
        } else {
            d
        };
        self.push(d);
        None
    }

    /// The foot a term names; unknown names are reported.
    pub(crate) fn foot_ref(&mut self, f: FileId, ctx: &Ctx, t: &Term) -> Option<FootId> {
        let i = self.name(f, t, "a foot name")?;
        if let Some(k) = ctx.feet.iter().position(|(n, _)| *n == i.name) {
            return Some(FootId(k));
        }
        let s = similar(&i.name, ctx.feet.iter().map(|(n, _)| n.as_str()));
        self.push(
            Diagnostic::error(
                Code::UnknownFoot,
                format!("unknown foot `{}`", i.name),
                self.sp(f, i.span),
                "no foot of this name",
            )
            .with_suggestions(s)
            .with_hint_if_none("feet are declared with `foot NAME { link … }`"),
        );
        None
    }

    /// The phase a term names; unknown names are reported.
    pub(super) fn phase_ref(&mut self, f: FileId, ctx: &Ctx, t: &Term) -> Option<PhaseId> {
        let i = self.name(f, t, "a phase name")?;
        if let Some(k) = ctx.phases.iter().position(|n| *n == i.name) {
            return Some(PhaseId(k));
        }
        let s = similar(&i.name, ctx.phases.iter().map(String::as_str));
        self.push(
            Diagnostic::error(
                Code::UnknownPhase,
                format!("unknown phase `{}`", i.name),
                self.sp(f, i.span),
                "no phase of this name in `gait`",
            )
            .with_suggestions(s),
        );
        None
    }
}

/// A block's name as written (empty when it has none).
pub(super) fn block_name_text(b: &Block) -> String {
    b.name
        .as_ref()
        .map(|n| n.text().to_string())
        .unwrap_or_default()
}

/// The top-level blocks by kind, in order; unknown kinds and second copies
/// of a block a spec has once are reported.
fn by_kind<'a>(
    c: &mut Checker,
    blocks: &'a [(FileId, Block)],
) -> BTreeMap<&'a str, Vec<(FileId, &'a Block)>> {
    let mut by_kind: BTreeMap<&str, Vec<(FileId, &Block)>> = BTreeMap::new();
    for (f, b) in blocks {
        if TOP.contains(&b.kind.name.as_str()) {
            by_kind
                .entry(b.kind.name.as_str())
                .or_default()
                .push((*f, b));
        } else {
            let s = similar(&b.kind.name, TOP);
            c.push(
                Diagnostic::error(
                    Code::UnknownBlock,
                    format!("unknown block `{}`", b.kind.name),
                    c.sp(*f, b.kind.span),
                    "not a block kind",
                )
                .with_suggestions(s)
                .with_hint_if_none(&format!("top-level blocks are: {}", TOP.join(", "))),
            );
        }
    }
    for k in [
        "robot",
        "mirror",
        "periodic",
        "gait",
        "cost",
        "discretization",
        "solver",
        "runtime",
    ] {
        let list = by_kind.get(k).cloned().unwrap_or_default();
        for (f, b) in list.iter().skip(1) {
            let (f0, b0) = list[0];
            c.push(
                Diagnostic::error(
                    Code::GivenTwice,
                    format!("a second `{k}` block"),
                    c.sp(*f, block_span(b)),
                    "given again here",
                )
                .with_label(c.sp(f0, block_span(b0)), "first given here")
                .with_hint(format!("a spec has one `{k}` block")),
            );
        }
    }
    by_kind
}

/// Builds the IR from the top-level blocks; `None` when something essential
/// is missing (errors are in `c.diags`).
pub(super) fn build(c: &mut Checker, blocks: &[(FileId, Block)]) -> Option<ir::Problem> {
    let by_kind = by_kind(c, blocks);
    let get = |k: &str| by_kind.get(k).cloned().unwrap_or_default();
    let mut spans = Spans::default();
    let mut ctx = Ctx {
        urdf: None,
        feet: Vec::new(),
        phases: Vec::new(),
    };
    let robot = match get("robot").first() {
        Some((f, b)) => robot(c, &mut ctx, &mut spans, *f, b),
        None => {
            let (f, span) = blocks
                .first()
                .map_or((FileId(0), Span::new(0, 0)), |(f, b)| (*f, block_span(b)));
            if c.diags.iter().all(|d| d.code != Code::Syntax) {
                c.push(
                    Diagnostic::error(
                        Code::MissingBlock,
                        "the spec has no `robot` block",
                        c.sp(f, span),
                        "expected a `robot` block",
                    )
                    .with_hint("add `robot NAME { urdf \"robot.urdf\" … }` or include one"),
                );
            }
            None
        }
    };
    let feet = feet(c, &mut ctx, &mut spans, &get("foot"));
    let gait_blocks = get("gait");
    // Phase names first: constraints and profiles refer to them.
    if let Some((_, g)) = gait_blocks.first() {
        for s in &g.body {
            if let Stmt::Block(p) = s
                && p.kind.name == "phase"
            {
                ctx.phases.push(block_name_text(p));
            }
        }
    }
    let mirror = get("mirror")
        .first()
        .and_then(|(f, b)| mirror(c, &ctx, &mut spans, *f, b, &feet, robot.as_ref()));
    let gait = match gait_blocks.first() {
        Some((f, b)) => gait(
            c,
            &ctx,
            &mut spans,
            *f,
            b,
            &feet,
            mirror.as_ref(),
            &get("periodic"),
        ),
        None => {
            if let Some((f, b)) = get("robot").first() {
                c.push(
                    Diagnostic::error(
                        Code::MissingBlock,
                        "the spec has no `gait` block",
                        c.sp(*f, block_span(b)),
                        "this robot has no gait",
                    )
                    .with_hint("add `gait { step …  phase NAME { … } }`"),
                );
            }
            None
        }
    };
    let periodic = get("periodic")
        .first()
        .and_then(|(f, b)| periodic(c, &mut spans, *f, b, mirror.as_ref(), gait.as_ref()));
    let mut constraints = constraints(
        c,
        &ctx,
        &mut spans,
        &get("constraint"),
        &feet,
        gait.as_ref(),
        robot.as_ref(),
    );
    if let (Some(u), Some(r)) = (ctx.urdf.as_mut(), robot.as_ref()) {
        super::urdf::drive_limits(c, u, r, &constraints, &spans.constraints);
    }
    if let Some(g) = &gait {
        crate::constraint::impact_impulse::by_default(g, &mut constraints, &mut spans);
        crate::constraint::ground_clearance::by_default(g, &mut constraints, &mut spans);
        let n_feet = feet.as_ref().map_or(0, Vec::len);
        let (robot, mirror) = (robot.as_ref(), mirror.as_ref());
        crate::constraint::self_collision::by_default(
            c,
            g,
            robot,
            n_feet,
            mirror,
            &mut constraints,
            &mut spans,
        );
    }
    let costs = get("cost")
        .first()
        .map(|(f, b)| costs(c, &mut spans, *f, b, robot.as_ref()))
        .unwrap_or_default();
    let discretization = get("discretization").first().map_or(
        Some(Discretization {
            scheme: Scheme::HermiteSimpson,
            formulation: Formulation::Forward,
            refine: 0,
            mesh_tolerance: None,
            max_nodes: None,
        }),
        |(f, b)| discretization(c, *f, b),
    );
    let solver = get("solver").first().map_or(
        Some(SolverOptions {
            backend: Backend::DEFAULT,
            tolerance: 1e-6,
            max_iterations: 200,
            initial_guess: InitialGuess::Ik,
            hessian: None,
        }),
        |(f, b)| solver(c, *f, b),
    );
    let runtime = get("runtime")
        .first()
        .and_then(|(f, b)| runtime(c, &ctx, *f, b, gait.as_ref(), &spans));
    if let Some(g) = &gait {
        unused_feet(c, &ctx, g);
        crate::constraint::swing_height::slope_warnings(
            c,
            g,
            periodic.as_ref(),
            mirror.as_ref(),
            &constraints,
            &spans,
        );
    }
    Some(ir::Problem {
        robot: robot?,
        feet: feet?,
        mirror,
        gait: gait?,
        periodic,
        constraints,
        costs,
        discretization: discretization?,
        solver: solver?,
        runtime,
        spans,
    })
}

/// The `constraint` blocks, each name declared once.
fn constraints(
    c: &mut Checker,
    ctx: &Ctx,
    spans: &mut Spans,
    blocks: &[(FileId, &Block)],
    feet: &Option<Vec<Foot>>,
    gait: Option<&Gait>,
    robot: Option<&ir::Robot>,
) -> Vec<Constraint> {
    let mut constraints = Vec::new();
    let mut seen: Vec<(String, SrcSpan)> = Vec::new();
    for &(f, b) in blocks {
        let name = block_name_text(b);
        if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
            c.declared_twice(
                Code::ConstraintTwice,
                "constraint",
                &name,
                c.sp(f, block_span(b)),
                *first,
            );
            continue;
        }
        seen.push((name, c.sp(f, block_span(b))));
        if let Some(k) = constraint(c, ctx, f, b, feet, gait, robot) {
            constraints.push(k);
            spans.constraints.push(c.sp(f, b.span));
        }
    }
    constraints
}

/// Warnings: feet never in contact (in no phase's contact set and no
/// event).
fn unused_feet(c: &mut Checker, ctx: &Ctx, g: &Gait) {
    for (k, (name, span)) in ctx.feet.iter().enumerate() {
        let in_event = g.events.iter().any(|e| match e.kind {
            EventKind::Touchdown { foot, .. } | EventKind::Liftoff { foot, .. } => {
                foot == FootId(k)
            }
        });
        if !in_event && !g.phases.iter().any(|p| p.contacts.contains(&FootId(k))) {
            c.push(
                Diagnostic::warning(
                    Code::FootNeverInContact,
                    format!("foot `{name}` is never in contact"),
                    *span,
                    "unused foot",
                )
                .with_hint("no phase lists it in `contact` and no event names it"),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{glob, unglob};

    /// Patterns with one or several `*`, leading, trailing or inside, and
    /// the counterpart a mirror pair builds from the captures.
    #[test]
    fn glob_captures_each_star() {
        let caps = |p, n| glob(p, n).map(|c| c.join("|"));
        assert_eq!(caps("l_*", "l_knee").as_deref(), Some("knee"));
        assert_eq!(caps("*_knee", "l_knee").as_deref(), Some("l"));
        assert_eq!(caps("*", "waist_z").as_deref(), Some("waist_z"));
        assert_eq!(caps("*_hip_*", "l_hip_y").as_deref(), Some("l|y"));
        assert_eq!(caps("*_hip_*", "r_hip_x_link").as_deref(), Some("r|x_link"));
        assert_eq!(caps("FL_*_*", "FL_H_FE").as_deref(), Some("H|FE"));
        assert_eq!(caps("*_hip_*", "l_knee"), None);
        assert_eq!(caps("l_*", "r_knee"), None);
        assert_eq!(caps("knee", "knee").as_deref(), Some(""));
        let c = glob("*_left_*", "hip_left_y").expect("matches");
        assert_eq!(unglob("*_right_*", &c), "hip_right_y");
        assert_eq!(unglob("r_*", &["knee".to_string()]), "r_knee");
    }
}
