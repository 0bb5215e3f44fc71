//! Block by block: read the spec's blocks into the IR, reporting as it goes.

use super::Checker;
use super::suggest::similar;
use super::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, *};
use crate::source::{FileId, SrcSpan};
use humanoid_grammar::{Block, BlockName, Entry, Expr as AExpr, Ident, OpKind, Span, Stmt, Term};
use std::collections::BTreeMap;

const TOP: [&str; 10] = [
    "robot",
    "foot",
    "mirror",
    "periodic",
    "gait",
    "constraint",
    "cost",
    "discretization",
    "solver",
    "runtime",
];

struct Fields<'b> {
    f: FileId,
    entries: Vec<(&'b str, &'b Entry)>,
    blocks: Vec<&'b Block>,
}

impl Fields<'_> {
    fn all(&self, key: &str) -> Vec<&Entry> {
        self.entries
            .iter()
            .filter(|(k, _)| *k == key)
            .map(|(_, e)| *e)
            .collect()
    }
    fn has(&self, key: &str) -> bool {
        self.entries.iter().any(|(k, _)| *k == key)
    }
}

fn args(e: &Entry) -> &[Term] {
    &e.terms[1..]
}

fn glob(pattern: &str, name: &str) -> Option<String> {
    let (pre, post) = pattern.split_once('*')?;
    if name.len() >= pre.len() + post.len() && name.starts_with(pre) && name.ends_with(post) {
        Some(name[pre.len()..name.len() - post.len()].to_string())
    } else {
        None
    }
}

fn block_span(b: &Block) -> Span {
    b.name
        .as_ref()
        .map_or(b.kind.span, |n| b.kind.span.join(n.span()))
}

/// The URDF as the checker needs it.
pub(crate) struct Urdf {
    links: Vec<String>,
    joints: Vec<ir::Joint>,
}

/// What the blocks checked so far tell the later ones: the URDF, the
/// feet's and phases' names with their spans.
pub(crate) struct Ctx {
    pub(crate) urdf: Option<Urdf>,
    pub(crate) feet: Vec<(String, SrcSpan)>,
    pub(crate) phases: Vec<String>,
}

impl Checker {
    fn fields<'b>(&mut self, f: FileId, b: &'b Block, keys: &[&str], kinds: &[&str]) -> Fields<'b> {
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
    fn one<'b>(&mut self, fl: &Fields<'b>, key: &str) -> Option<&'b Entry> {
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

    fn required<'b>(&mut self, fl: &Fields<'b>, key: &str, b: &Block) -> Option<&'b Entry> {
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
    fn joints_named(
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

    fn joint_term(&mut self, f: FileId, ctx: &Ctx, t: &Term) -> Vec<usize> {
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

    fn link(&mut self, f: FileId, ctx: &Ctx, t: &Term) -> Option<LinkId> {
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

    fn phase_ref(&mut self, f: FileId, ctx: &Ctx, t: &Term) -> Option<PhaseId> {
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

fn block_name_text(b: &Block) -> String {
    b.name
        .as_ref()
        .map(|n| n.text().to_string())
        .unwrap_or_default()
}

/// Builds the IR from the top-level blocks; `None` when something essential
/// is missing (errors are in `c.diags`).
pub(super) fn build(c: &mut Checker, blocks: &[(FileId, Block)]) -> Option<ir::Problem> {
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
    let get = |k: &str| by_kind.get(k).cloned().unwrap_or_default();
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
        let list = get(k);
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
    let mut constraints = Vec::new();
    let mut seen: Vec<(String, SrcSpan)> = Vec::new();
    for (f, b) in get("constraint") {
        let name = block_name_text(b);
        if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
            c.push(
                Diagnostic::error(
                    Code::ConstraintTwice,
                    format!("constraint `{name}` is declared twice"),
                    c.sp(f, block_span(b)),
                    "declared again here",
                )
                .with_label(*first, "first declared here"),
            );
            continue;
        }
        seen.push((name, c.sp(f, block_span(b))));
        if let Some(k) = constraint(c, &ctx, f, b, &feet, gait.as_ref(), robot.as_ref()) {
            constraints.push(k);
            spans.constraints.push(c.sp(f, b.span));
        }
    }
    let costs = get("cost")
        .first()
        .map(|(f, b)| costs(c, &mut spans, *f, b, robot.as_ref()))
        .unwrap_or_default();
    let discretization = get("discretization").first().map_or(
        Some(Discretization {
            scheme: Scheme::HermiteSimpson,
            refine: 0,
            mesh_tolerance: None,
            max_nodes: None,
        }),
        |(f, b)| discretization(c, *f, b),
    );
    let solver = get("solver").first().map_or(
        Some(SolverOptions {
            backend: Backend::Sqp,
            tolerance: 1e-6,
            max_iterations: 200,
            initial_guess: InitialGuess::Ik,
        }),
        |(f, b)| solver(c, *f, b),
    );
    let runtime = get("runtime")
        .first()
        .and_then(|(f, b)| runtime(c, &ctx, *f, b));
    // Warnings: feet never in contact.
    if let Some(g) = &gait {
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

fn robot(
    c: &mut Checker,
    ctx: &mut Ctx,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
) -> Option<ir::Robot> {
    let fl = c.fields(f, b, &["urdf", "base", "hold"], &["joint", "motor"]);
    spans.robot = Some(c.sp(f, b.span));
    let mut path = None;
    if let Some(e) = c.required(&fl, "urdf", b)
        && c.arity(f, e, 1, "urdf \"path/to/robot.urdf\"")
    {
        match &e.terms[1] {
            Term::Str(s) => {
                let p = c.dir(f).join(&s.value);
                spans.urdf = Some(c.sp(f, s.span));
                match humanoid_dynamics::urdf::read_urdf(&p) {
                    Ok(u) => {
                        for w in &u.warnings {
                            c.push(Diagnostic::warning(
                                Code::UrdfTolerated,
                                format!("URDF: {w}"),
                                c.sp(f, s.span),
                                "read with a warning",
                            ));
                        }
                        let links: Vec<String> = u.links.iter().map(|l| l.name.clone()).collect();
                        let link_id =
                            |n: &str| LinkId(links.iter().position(|l| l == n).unwrap_or(0));
                        let joints = u
                            .joints
                            .iter()
                            .map(|j| {
                                use humanoid_dynamics::urdf::UrdfJointKind as K;
                                let kind = match j.kind {
                                    K::Revolute => JointKind::Revolute,
                                    K::Continuous => JointKind::Continuous,
                                    K::Prismatic => JointKind::Prismatic,
                                    K::Fixed => JointKind::Fixed,
                                    _ => JointKind::Other,
                                };
                                let n = j.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
                                let axis = if n > 0.0 {
                                    j.axis.map(|a| a / n)
                                } else {
                                    [1.0, 0.0, 0.0]
                                };
                                let lim = j.limit.as_ref().filter(|_| kind != JointKind::Fixed);
                                ir::Joint {
                                    name: j.name.clone(),
                                    kind,
                                    parent: link_id(&j.parent),
                                    child: link_id(&j.child),
                                    axis,
                                    held: None,
                                    position: lim.filter(|_| kind != JointKind::Continuous).map(
                                        |l| Bounds {
                                            lower: l.lower,
                                            upper: l.upper,
                                        },
                                    ),
                                    velocity: lim.filter(|l| l.velocity > 0.0).map(|l| Bounds {
                                        lower: -l.velocity,
                                        upper: l.velocity,
                                    }),
                                    torque: lim.filter(|l| l.effort > 0.0).map(|l| Bounds {
                                        lower: -l.effort,
                                        upper: l.effort,
                                    }),
                                    motor: None,
                                }
                            })
                            .collect();
                        ctx.urdf = Some(Urdf { links, joints });
                    }
                    Err(err) => {
                        use humanoid_dynamics::urdf::UrdfError;
                        let (code, what) = match &err {
                            UrdfError::Io { .. } => (Code::UrdfUnreadable, "cannot read URDF"),
                            _ => (Code::UrdfInvalid, "invalid URDF"),
                        };
                        c.push(
                            Diagnostic::error(
                                code,
                                format!("{what} `{}`", p.display()),
                                c.sp(f, s.span),
                                err.to_string(),
                            )
                            .with_hint("the URDF path is relative to the spec file"),
                        );
                    }
                }
                path = Some(p);
            }
            t => {
                c.push(Diagnostic::error(
                    Code::StringExpected,
                    "the URDF path must be a quoted string",
                    c.sp(f, t.span()),
                    "expected \"path\"",
                ));
            }
        }
    }
    let mut base = BaseKind::Floating;
    if let Some(e) = c.one(&fl, "base")
        && c.arity(f, e, 1, "base floating | planar | fixed")
    {
        match c.keyword(
            f,
            &e.terms[1],
            &["floating", "planar", "fixed"],
            "base kind",
        ) {
            Some(0) => base = BaseKind::Floating,
            Some(1) => base = BaseKind::Planar,
            Some(_) => base = BaseKind::Fixed,
            None => {}
        }
    }
    let mut joints = ctx.urdf.as_ref().map(|u| u.joints.clone());
    let mut jspans: Vec<Vec<SrcSpan>> = vec![Vec::new(); joints.as_ref().map_or(0, Vec::len)];
    let mut held_at: BTreeMap<usize, SrcSpan> = BTreeMap::new();
    for e in fl.all("hold") {
        // hold NAME = VALUE
        let a = args(e);
        if a.len() != 3 || !matches!(a[1], Term::Op(OpKind::Eq, _)) {
            c.push(
                Diagnostic::error(
                    Code::MalformedHold,
                    "expected `hold JOINT = VALUE`",
                    c.sp(f, e.span),
                    "malformed hold",
                )
                .with_hint("for example `hold waist_z = 0 deg`"),
            );
            continue;
        }
        let ids = c.joint_term(f, ctx, &a[0]);
        let Some(js) = joints.as_mut() else { continue };
        for id in ids {
            let j = &js[id];
            let want = if j.kind == JointKind::Prismatic {
                Dim::LENGTH
            } else {
                Dim::ANGLE
            };
            if matches!(j.kind, JointKind::Fixed | JointKind::Other) {
                c.push(Diagnostic::error(
                    Code::HoldFixedJoint,
                    format!(
                        "joint `{}` is not a movable joint and cannot be held",
                        j.name
                    ),
                    c.sp(f, a[0].span()),
                    "fixed in the URDF",
                ));
                continue;
            }
            if let Some(prev) = held_at.get(&id) {
                c.push(
                    Diagnostic::error(
                        Code::JointHeldTwice,
                        format!("joint `{}` is held twice", j.name),
                        c.sp(f, e.span),
                        "held again here",
                    )
                    .with_label(*prev, "first held here"),
                );
                continue;
            }
            held_at.insert(id, c.sp(f, e.span));
            let Some(v) = c.quantity(f, &a[2], want, "a held joint value") else {
                continue;
            };
            if let Some(lim) = js[id].position
                && (v < lim.lower - 1e-12 || v > lim.upper + 1e-12)
            {
                c.push(
                    Diagnostic::error(
                        Code::HeldOutsideLimits,
                        format!("joint `{}` is held outside its URDF limits", js[id].name),
                        c.sp(f, a[2].span()),
                        format!("{v:.4} is outside [{}, {}]", lim.lower, lim.upper),
                    )
                    .with_hint("hold it at a value inside the URDF <limit>"),
                );
                continue;
            }
            js[id].held = Some(v);
            jspans[id].push(c.sp(f, e.span));
        }
    }
    // Joint overrides: joint NAME|PATTERN { position lo .. hi; velocity …; torque … }
    for jb in &fl.blocks {
        let sub_keys: &[&str] = if jb.kind.name == "joint" {
            &["position", "velocity", "torque"]
        } else {
            &[
                "resistance",
                "gear_ratio",
                "torque_constant",
                "voltage",
                "current_limit",
                "rotor_inertia",
            ]
        };
        let sub = c.fields(f, jb, sub_keys, &[]);
        let ids = match &jb.name {
            Some(BlockName::Ident(i)) => c.joints_named(f, ctx, &i.name, i.span, false),
            Some(BlockName::Pattern(i)) => c.joints_named(f, ctx, &i.name, i.span, true),
            _ => {
                c.push(Diagnostic::error(
                    Code::NameExpected,
                    format!("`{}` needs a joint name or pattern", jb.kind.name),
                    c.sp(f, jb.kind.span),
                    "expected a joint name after this",
                ));
                continue;
            }
        };
        if jb.kind.name == "joint" {
            let mut vals: [Option<(f64, f64)>; 3] = [None; 3];
            for (k, key) in ["position", "velocity", "torque"].iter().enumerate() {
                if let Some(e) = c.one(&sub, key)
                    && c.arity(f, e, 1, &format!("{key} LOWER .. UPPER"))
                {
                    let prismatic = ids.first().is_some_and(|&i| {
                        joints
                            .as_ref()
                            .is_some_and(|j| j[i].kind == JointKind::Prismatic)
                    });
                    let dim = match (k, prismatic) {
                        (0, false) => Dim::ANGLE,
                        (0, true) => Dim::LENGTH,
                        (1, false) => Dim::ANGULAR_VELOCITY,
                        (1, true) => Dim::VELOCITY,
                        (_, false) => Dim::TORQUE,
                        (_, true) => Dim::FORCE,
                    };
                    vals[k] = c.range(f, &e.terms[1], dim, &format!("the {key} bounds"));
                }
            }
            let Some(js) = joints.as_mut() else { continue };
            for &id in &ids {
                if let (Some((lo, hi)), Some(u)) = (vals[0], js[id].position)
                    && (lo < u.lower - 1e-9 || hi > u.upper + 1e-9)
                {
                    let e = sub.all("position")[0];
                    c.push(
                        Diagnostic::warning(
                            Code::BoundsWiderThanUrdf,
                            format!(
                                "position bounds of `{}` are wider than its URDF limits",
                                js[id].name
                            ),
                            c.sp(f, e.span),
                            format!("URDF: [{}, {}]", u.lower, u.upper),
                        )
                        .with_hint("the robot cannot reach beyond its URDF limits"),
                    );
                }
                let j = &mut js[id];
                if let Some((lower, upper)) = vals[0] {
                    j.position = Some(Bounds { lower, upper });
                }
                if let Some((lower, upper)) = vals[1] {
                    j.velocity = Some(Bounds { lower, upper });
                }
                if let Some((lower, upper)) = vals[2] {
                    j.torque = Some(Bounds { lower, upper });
                }
                jspans[id].push(c.sp(f, jb.span));
            }
        } else {
            let dims = [
                Dim::RESISTANCE,
                Dim::NONE,
                Dim::TORQUE_CONSTANT,
                Dim::VOLTAGE,
                Dim::CURRENT,
                Dim::INERTIA,
            ];
            let mut vals: [Option<f64>; 6] = [None; 6];
            for (k, key) in sub_keys.iter().enumerate() {
                let e = if k < 3 {
                    c.required(&sub, key, jb)
                } else {
                    c.one(&sub, key)
                };
                if let Some(e) = e
                    && c.arity(f, e, 1, &format!("{key} VALUE"))
                {
                    vals[k] = c.quantity(f, &e.terms[1], dims[k], key);
                    if let Some(v) = vals[k]
                        && v <= 0.0
                    {
                        c.push(Diagnostic::error(
                            Code::NotPositive,
                            format!("{key} must be positive"),
                            c.sp(f, e.terms[1].span()),
                            "not positive",
                        ));
                        vals[k] = None;
                    }
                }
            }
            let (Some(r), Some(g), Some(k)) = (vals[0], vals[1], vals[2]) else {
                continue;
            };
            let Some(js) = joints.as_mut() else { continue };
            for &id in &ids {
                js[id].motor = Some(Motor {
                    resistance: r,
                    gear_ratio: g,
                    torque_constant: k,
                    voltage: vals[3],
                    current_limit: vals[4],
                    rotor_inertia: vals[5],
                });
                jspans[id].push(c.sp(f, jb.span));
            }
        }
    }
    spans.joints = jspans;
    let joints = joints?;
    Some(ir::Robot {
        name: block_name_text(b),
        urdf: path?,
        base,
        links: ctx
            .urdf
            .as_ref()
            .map(|u| u.links.clone())
            .unwrap_or_default(),
        joints,
    })
}

fn feet(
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
            c.push(
                Diagnostic::error(
                    Code::FootTwice,
                    format!("foot `{name}` is declared twice"),
                    c.sp(f, block_span(b)),
                    "declared again here",
                )
                .with_label(*first, "first declared here"),
            );
            ok = false;
            continue;
        }
        ctx.feet.push((name.clone(), c.sp(f, block_span(b))));
        let fl = c.fields(
            f,
            b,
            &[
                "link",
                "sole",
                "point",
                "offset",
                "reference",
                "mu_t",
                "mu_d",
                "hip",
            ],
            &[],
        );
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
        let mu = |c: &mut Checker, key: &str, need: bool| -> Option<Option<f64>> {
            let e = if need {
                c.required(&fl, key, b)
            } else {
                c.one(&fl, key)
            };
            let Some(e) = e else {
                return if need { None } else { Some(None) };
            };
            if !c.arity(f, e, 1, &format!("{key} VALUE")) {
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
        };
        let mu_t = mu(c, "mu_t", true).flatten();
        let shape = match (fl.has("sole"), fl.has("point")) {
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
            (true, false) => {
                let e = c.one(&fl, "sole")?;
                let a = args(e);
                let dims = if a.len() == 3
                    && matches!(&a[1], Term::Expr(AExpr::Ident(i)) if i.name == "x")
                {
                    let l = c.quantity(f, &a[0], Dim::LENGTH, "the sole length");
                    let w = c.quantity(f, &a[2], Dim::LENGTH, "the sole width");
                    match (l, w) {
                        (Some(l), Some(w)) if l > 0.0 && w > 0.0 => Some((l, w)),
                        (Some(_), Some(_)) => {
                            c.push(Diagnostic::error(
                                Code::NotPositive,
                                "sole length and width must be positive",
                                c.sp(f, e.span),
                                "not positive",
                            ));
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
                let reference = match c.one(&fl, "reference") {
                    Some(e) if c.arity(f, e, 1, "reference [x, y]") => {
                        c.vector(f, &e.terms[1], 2, Dim::LENGTH, "the reference point")
                    }
                    Some(_) => None,
                    None => Some(vec![0.0; 2]),
                };
                mu(c, "mu_d", true).flatten().and_then(|mu_d| {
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
            (false, true) => {
                let e = c.one(&fl, "point")?;
                c.arity(f, e, 0, "point");
                if let Some(r) = c.one(&fl, "reference") {
                    c.push(Diagnostic::error(
                        Code::UnknownSetting,
                        "a point foot has no reference point",
                        c.sp(f, r.span),
                        "only for soles",
                    ));
                }
                let mu_d = mu(c, "mu_d", false).flatten();
                offset.map(|o| (FootShape::Point { offset: o }, mu_d))
            }
        };
        match (link, shape, mu_t) {
            (Some(link), Some((shape, mu_d)), Some(mu_t)) => {
                out.push(Foot {
                    name,
                    link,
                    shape,
                    mu_t,
                    mu_d,
                    hip,
                });
                spans.feet.push(c.sp(f, b.span));
            }
            _ => ok = false,
        }
    }
    ok.then_some(out)
}

fn mirror(
    c: &mut Checker,
    ctx: &Ctx,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
    feet: &Option<Vec<Foot>>,
    robot: Option<&ir::Robot>,
) -> Option<Mirror> {
    let errors_before = c.diags.iter().filter(|d| d.is_error()).count();
    let fl = c.fields(f, b, &["pair", "map", "self", "sign"], &[]);
    spans.mirror = Some(c.sp(f, b.span));
    let mut rotational = [-1.0, 1.0, -1.0];
    let mut linear = [1.0, -1.0, 1.0];
    for e in fl.all("sign") {
        let a = args(e);
        if a.len() != 2 {
            c.arity(f, e, 2, "sign rotational|linear [sx, sy, sz]");
            continue;
        }
        let which = c.keyword(f, &a[0], &["rotational", "linear"], "sign class");
        let v = c.vector(f, &a[1], 3, Dim::NONE, "the signs");
        if let (Some(w), Some(v)) = (which, v) {
            if v.iter().any(|s| s.abs() != 1.0) {
                c.push(Diagnostic::error(
                    Code::MirrorSignNotUnit,
                    "mirror signs must be 1 or -1",
                    c.sp(f, a[1].span()),
                    "not +-1",
                ));
                continue;
            }
            let v = [v[0], v[1], v[2]];
            if w == 0 { rotational = v } else { linear = v }
        }
    }
    // Directed map joint -> (image, span).
    let mut jmap: BTreeMap<usize, (usize, SrcSpan)> = BTreeMap::new();
    let mut fmap: BTreeMap<usize, (usize, SrcSpan)> = BTreeMap::new();
    let feet_names: Vec<&str> = ctx.feet.iter().map(|(n, _)| n.as_str()).collect();
    let add = |c: &mut Checker,
               map: &mut BTreeMap<usize, (usize, SrcSpan)>,
               a: usize,
               bb: usize,
               span: SrcSpan,
               what: &str,
               names: &dyn Fn(usize) -> String| {
        if let Some((prev, first)) = map.get(&a) {
            if *prev != bb {
                c.push(
                    Diagnostic::error(
                        Code::MirrorNotInvolution,
                        format!("the mirror map is not an involution: {what} `{}` is mapped to both `{}` and `{}`", names(a), names(*prev), names(bb)),
                        span,
                        format!("maps `{}` again", names(a)),
                    )
                    .with_label(*first, "first mapped here")
                    .with_hint("each joint and foot has exactly one mirror image"),
                );
            }
            return;
        }
        map.insert(a, (bb, span));
    };
    let jname = |u: &Option<Urdf>| {
        let names: Vec<String> = u
            .as_ref()
            .map(|u| u.joints.iter().map(|j| j.name.clone()).collect())
            .unwrap_or_default();
        move |i: usize| names.get(i).cloned().unwrap_or_default()
    };
    let jn = jname(&ctx.urdf);
    let fnames: Vec<String> = feet_names.iter().map(|s| s.to_string()).collect();
    let fname = |i: usize| fnames.get(i).cloned().unwrap_or_default();
    for (key, directed) in [("pair", false), ("map", true)] {
        for e in fl.all(key) {
            let a = args(e);
            let op = if directed { OpKind::Maps } else { OpKind::Pair };
            if a.len() != 3 || !matches!(a[1], Term::Op(k, _) if k == op) {
                c.push(
                    Diagnostic::error(
                        Code::MalformedMirrorPair,
                        format!("expected `{key} A {} B`", op.as_str()),
                        c.sp(f, e.span),
                        "malformed",
                    )
                    .with_hint(format!("for example `{key} l_* {} r_*`", op.as_str())),
                );
                continue;
            }
            let span = c.sp(f, e.span);
            // Feet by name.
            let is_foot = |t: &Term| matches!(t, Term::Expr(AExpr::Ident(i)) if feet_names.contains(&i.name.as_str()));
            if is_foot(&a[0]) || is_foot(&a[2]) {
                let x = c.foot_ref(f, ctx, &a[0]);
                let y = c.foot_ref(f, ctx, &a[2]);
                if let (Some(x), Some(y)) = (x, y) {
                    add(c, &mut fmap, x.0, y.0, span, "foot", &fname);
                    if !directed {
                        add(c, &mut fmap, y.0, x.0, span, "foot", &fname);
                    }
                }
                continue;
            }
            match (&a[0], &a[2]) {
                (Term::Expr(AExpr::Pattern(p)), Term::Expr(AExpr::Pattern(q))) => {
                    let ids = c.joints_named(f, ctx, &p.name, p.span, true);
                    let Some(u) = &ctx.urdf else { continue };
                    for id in ids {
                        let cap = glob(&p.name, &u.joints[id].name).unwrap_or_default();
                        let target = q.name.replacen('*', &cap, 1);
                        match u.joints.iter().position(|j| j.name == target) {
                            Some(t) => {
                                add(c, &mut jmap, id, t, span, "joint", &jn);
                                if !directed {
                                    add(c, &mut jmap, t, id, span, "joint", &jn);
                                }
                            }
                            None => c.push(
                                Diagnostic::error(
                                    Code::MirrorNoCounterpart,
                                    format!("joint `{}` has no counterpart `{target}`", u.joints[id].name),
                                    c.sp(f, q.span),
                                    format!("`{}` maps to `{target}`, which the URDF does not have", u.joints[id].name),
                                )
                                .with_hint("pair such joints explicitly or map them to themselves with `self`"),
                            ),
                        }
                    }
                }
                (x, y) => {
                    let xs = c.joint_term(f, ctx, x);
                    let ys = c.joint_term(f, ctx, y);
                    if let (Some(&x), Some(&y)) = (xs.first(), ys.first()) {
                        add(c, &mut jmap, x, y, span, "joint", &jn);
                        if !directed {
                            add(c, &mut jmap, y, x, span, "joint", &jn);
                        }
                    }
                }
            }
        }
    }
    for e in fl.all("self") {
        for t in args(e) {
            for id in c.joint_term(f, ctx, t) {
                add(c, &mut jmap, id, id, c.sp(f, t.span()), "joint", &jn);
            }
        }
    }
    // Involution: m(m(a)) = a.
    for (&a, &(bb, span)) in &jmap {
        if jmap.get(&bb).map(|x| x.0) != Some(a) {
            c.push(
                Diagnostic::error(
                    Code::MirrorNotInvolution,
                    format!("the mirror map is not an involution: `{}` maps to `{}` but `{}` does not map back", jn(a), jn(bb), jn(bb)),
                    span,
                    "one-way map",
                )
                .with_hint(format!("add `map {} -> {}` or use `pair … <-> …`", jn(bb), jn(a))),
            );
        }
    }
    for (&a, &(bb, span)) in &fmap {
        if fmap.get(&bb).map(|x| x.0) != Some(a) {
            c.push(Diagnostic::error(
                Code::MirrorNotInvolution,
                format!(
                    "the mirror map is not an involution: foot `{}` maps to `{}` but not back",
                    fname(a),
                    fname(bb)
                ),
                span,
                "one-way map",
            ));
        }
    }
    let u = ctx.urdf.as_ref()?;
    // Axes and limits must mirror; signs follow.
    let mut joints = Vec::new();
    let fmt3 = |v: [f64; 3]| {
        let parts: Vec<String> = v.iter().map(|x| format!("{}", x + 0.0)).collect();
        format!("[{}]", parts.join(", "))
    };
    for (&a, &(bb, span)) in &jmap {
        let (ja, jb) = (&u.joints[a], &u.joints[bb]);
        // A pair is reported once, from its first joint.
        let report = a <= bb || jmap.get(&bb).map(|x| x.0) != Some(a);
        let image = [
            rotational[0] * ja.axis[0],
            rotational[1] * ja.axis[1],
            rotational[2] * ja.axis[2],
        ];
        let dot: f64 = image.iter().zip(jb.axis).map(|(x, y)| x * y).sum();
        if ja.kind != jb.kind || (dot.abs() - 1.0).abs() > 1e-6 {
            if !report {
                continue;
            }
            c.push(
                Diagnostic::error(
                    Code::MirrorAxesDiffer,
                    format!(
                        "joints `{}` and `{}` cannot mirror: their axes differ",
                        ja.name, jb.name
                    ),
                    span,
                    format!(
                        "axis {} mirrors to {}, but `{}` has {}",
                        fmt3(ja.axis),
                        fmt3(image),
                        jb.name,
                        fmt3(jb.axis)
                    ),
                )
                .with_hint("pair joints that rotate about mirrored axes"),
            );
            continue;
        }
        let s = dot.signum();
        if let (Some(la), Some(lb)) = (ja.position, jb.position) {
            let (lo, hi) = if s > 0.0 {
                (la.lower, la.upper)
            } else {
                (-la.upper, -la.lower)
            };
            if (lo - lb.lower).abs() > 1e-6 || (hi - lb.upper).abs() > 1e-6 {
                if !report {
                    continue;
                }
                c.push(
                    Diagnostic::error(
                        Code::MirrorLimitsDiffer,
                        format!(
                            "joints `{}` and `{}` cannot mirror: their limits do not match",
                            ja.name, jb.name
                        ),
                        span,
                        format!(
                            "[{}, {}] mirrors to [{lo}, {hi}], but `{}` has [{}, {}]",
                            la.lower, la.upper, jb.name, lb.lower, lb.upper
                        ),
                    )
                    .with_hint("mirrored joints need mirrored limits in the URDF"),
                );
                continue;
            }
        }
        joints.push((JointId(a), JointId(bb), s));
    }
    // Every movable joint must be mapped, unless a line of the map itself
    // is wrong: then the joints it meant to map would each be reported
    // again as unmapped.
    if c.diags.iter().filter(|d| d.is_error()).count() > errors_before {
        return None;
    }
    let mapped: Vec<usize> = jmap.keys().copied().collect();
    for (i, j) in u.joints.iter().enumerate() {
        // Held joints are not states and need no image.
        let held = robot.is_some_and(|r| r.joints.get(i).is_some_and(|j| j.held.is_some()));
        if matches!(
            j.kind,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
        ) && !held
            && !mapped.contains(&i)
        {
            c.push(
                Diagnostic::error(
                    Code::MirrorUnmapped,
                    format!("joint `{}` is left unmapped by the mirror map", j.name),
                    c.sp(f, block_span(b)),
                    format!("`{}` has no image", j.name),
                )
                .with_hint(format!(
                    "pair it with its counterpart, or write `self {}`",
                    j.name
                )),
            );
        }
    }
    for (i, (n, _)) in ctx.feet.iter().enumerate() {
        if !fmap.contains_key(&i) && ctx.feet.len() > 1 {
            c.push(
                Diagnostic::error(
                    Code::MirrorUnmapped,
                    format!("foot `{n}` is left unmapped by the mirror map"),
                    c.sp(f, block_span(b)),
                    "no image",
                )
                .with_hint("pair the feet, e.g. `pair left <-> right`"),
            );
        }
    }
    feet.as_ref()?;
    Some(Mirror {
        joints,
        feet: fmap
            .iter()
            .map(|(a, (bb, _))| (FootId(*a), FootId(*bb)))
            .collect(),
        rotational,
        linear,
    })
}

#[allow(clippy::too_many_arguments)]
fn gait(
    c: &mut Checker,
    ctx: &Ctx,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
    feet: &Option<Vec<Foot>>,
    mirror: Option<&Mirror>,
    periodic: &[(FileId, &Block)],
) -> Option<Gait> {
    let fl = c.fields(f, b, &["step", "period", "event"], &["phase"]);
    spans.gait = Some(c.sp(f, b.span));
    let step = c.required(&fl, "step", b).and_then(|e| {
        spans.step = Some(c.sp(f, e.span));
        if !c.arity(f, e, 1, "step LENGTH") {
            return None;
        }
        let v = c.quantity(f, &e.terms[1], Dim::LENGTH, "the step length")?;
        if v <= 0.0 {
            c.push(Diagnostic::error(
                Code::NotPositive,
                "the step length must be positive",
                c.sp(f, e.terms[1].span()),
                "not positive",
            ));
            return None;
        }
        Some(v)
    });
    let period = match c.one(&fl, "period") {
        None => Some(Period::Free),
        Some(e) if c.arity(f, e, 1, "period TIME  or  period MIN .. MAX") => match &e.terms[1] {
            t @ Term::Range(..) => c
                .range(f, t, Dim::TIME, "the period")
                .map(|(a, bb)| Period::Between(a, bb)),
            t => c.quantity(f, t, Dim::TIME, "the period").map(Period::Fixed),
        }
        .filter(|p| match p {
            Period::Fixed(v) | Period::Between(v, _) if *v <= 0.0 => {
                c.push(Diagnostic::error(
                    Code::NotPositive,
                    "the period must be positive",
                    c.sp(f, e.terms[1].span()),
                    "not positive",
                ));
                false
            }
            _ => true,
        }),
        Some(_) => None,
    };
    // Walk the statements in order: phases and events interleave.
    let mut phases: Vec<Phase> = Vec::new();
    let mut events: Vec<Event> = Vec::new();
    let mut event_spans: Vec<SrcSpan> = Vec::new();
    let mut ok = true;
    let mut seen: Vec<(String, SrcSpan)> = Vec::new();
    let mut current: Option<Vec<FootId>> = None; // contact set before the next phase
    let mut last_phase_span: Option<SrcSpan> = None;
    let mut frac_lo = 0.0;
    let mut frac_hi = 0.0;
    let mut any_frac = false;
    let mut frac_span = c.sp(f, block_span(b));
    for s in &b.body {
        match s {
            Stmt::Block(p) if p.kind.name == "phase" => {
                let name = block_name_text(p);
                if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
                    c.push(
                        Diagnostic::error(
                            Code::PhaseTwice,
                            format!("phase `{name}` is declared twice"),
                            c.sp(f, block_span(p)),
                            "declared again here",
                        )
                        .with_label(*first, "first declared here"),
                    );
                    ok = false;
                    continue;
                }
                seen.push((name.clone(), c.sp(f, block_span(p))));
                let pf = c.fields(f, p, &["contact", "nodes", "duration"], &[]);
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
                                None => ok = false,
                            }
                        }
                    }
                }
                contacts.sort();
                let nodes = c.required(&pf, "nodes", p).and_then(|e| {
                    if !c.arity(f, e, 1, "nodes N") {
                        return None;
                    }
                    let v = c.quantity(f, &e.terms[1], Dim::NONE, "the number of nodes")?;
                    if v < 2.0 || v.fract() != 0.0 {
                        c.push(
                            Diagnostic::error(
                                Code::TooFewNodes,
                                format!(
                                    "a phase needs a whole number of at least 2 nodes, found {v}"
                                ),
                                c.sp(f, e.terms[1].span()),
                                "must be >= 2",
                            )
                            .with_hint("a phase needs a start and an end node"),
                        );
                        return None;
                    }
                    Some(v as usize)
                });
                let duration = c.required(&pf, "duration", p).and_then(|e| {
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
                        frac_lo += lo;
                        frac_hi += hi;
                        any_frac = true;
                        frac_span = c.sp(f, e.span);
                        return Some(Duration::FractionOfPeriod(lo, hi));
                    }
                    if !c.arity(f, e, 1, "duration TIME | MIN .. MAX | A% .. B% of period") {
                        return None;
                    }
                    let d = match &a[0] {
                        t @ Term::Range(..) => c.range(f, t, Dim::TIME, "the phase duration").map(|(x, y)| Duration::Between(x, y))?,
                        t => Duration::Fixed(c.quantity(f, t, Dim::TIME, "the phase duration")?),
                    };
                    if let Duration::Fixed(v) | Duration::Between(v, _) = d
                        && v <= 0.0 {
                            c.push(Diagnostic::error(Code::NotPositive, "a phase duration must be positive", c.sp(f, a[0].span()), "not positive"));
                            return None;
                        }
                    Some(d)
                });
                // Contact changes into this phase need events.
                if let Some(before) = &current {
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
                current = Some(contacts.clone());
                last_phase_span = Some(c.sp(f, block_span(p)));
                match (nodes, duration) {
                    (Some(nodes), Some(duration)) => {
                        spans.phases.push(c.sp(f, p.span));
                        phases.push(Phase {
                            name,
                            contacts,
                            nodes,
                            mesh: None,
                            duration,
                        })
                    }
                    _ => ok = false,
                }
            }
            Stmt::Entry(e) if e.key().is_some_and(|k| k.name == "event") => {
                let a = args(e);
                let Some(cur) = current.as_mut() else {
                    c.push(
                        Diagnostic::error(
                            Code::EventBeforePhase,
                            "an event before the first phase",
                            c.sp(f, e.span),
                            "no phase before this event",
                        )
                        .with_hint("events follow the phase they end"),
                    );
                    ok = false;
                    continue;
                };
                let Some(kind) = a
                    .first()
                    .and_then(|t| c.keyword(f, t, &["touchdown", "liftoff"], "event"))
                else {
                    if a.is_empty() {
                        c.arity(f, e, 2, "event touchdown|liftoff FOOT");
                    }
                    ok = false;
                    continue;
                };
                let Some(foot) = a.get(1).and_then(|t| c.foot_ref(f, ctx, t)) else {
                    if a.len() < 2 {
                        c.arity(f, e, 2, "event touchdown|liftoff FOOT");
                    }
                    ok = false;
                    continue;
                };
                let rest: Vec<String> = a[2..].iter().map(humanoid_grammar::print::term).collect();
                let rest = rest.join(" ");
                let n = ctx.feet[foot.0].0.clone();
                let after = PhaseId(phases.len().saturating_sub(1));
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
                                last_phase_span.unwrap_or(c.sp(f, e.span)),
                                "in contact in this phase",
                            ),
                        );
                        ok = false;
                    } else {
                        cur.push(foot);
                        cur.sort();
                    }
                    events.push(Event {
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
                                last_phase_span.unwrap_or(c.sp(f, e.span)),
                                "not in contact in this phase",
                            ),
                        );
                        ok = false;
                    } else {
                        cur.retain(|x| *x != foot);
                    }
                    events.push(Event {
                        after,
                        kind: EventKind::Liftoff {
                            foot,
                            zero_force: rest == "force zero",
                        },
                    });
                }
                event_spans.push(c.sp(f, e.span));
            }
            _ => {}
        }
    }
    if seen.is_empty() {
        c.push(
            Diagnostic::error(
                Code::MissingBlock,
                "`gait` needs at least one phase",
                c.sp(f, block_span(b)),
                "no phase",
            )
            .with_hint("add `phase NAME { contact …; nodes …; duration … }`"),
        );
        ok = false;
    }
    if any_frac
        && (frac_lo > 1.0 + 1e-9 || frac_hi < 1.0 - 1e-9)
        && phases
            .iter()
            .all(|p| matches!(p.duration, Duration::FractionOfPeriod(..)))
    {
        c.push(
            Diagnostic::error(
                Code::FractionsDoNotFit,
                format!("the phases' fractions cannot add up to 100 % of the period ({:.0} % .. {:.0} %)", frac_lo * 100.0, frac_hi * 100.0),
                frac_span,
                "fractions do not fit",
            )
            .with_hint("the fractions of all phases must be able to sum to 100 %"),
        );
        ok = false;
    }
    // Wrap-around: the end of the half-stride, mapped through the
    // periodicity map, must be the contact set of the first phase.
    if let (Some(end), Some(first), Some(last_span)) = (&current, phases.first(), last_phase_span) {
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
                ok = false;
            }
        }
    }
    spans.events = event_spans;
    feet.as_ref()?;
    if !ok {
        return None;
    }
    Some(Gait {
        step: step?,
        period: period?,
        phases,
        events,
    })
}

fn periodic(
    c: &mut Checker,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
    mirror: Option<&Mirror>,
    gait: Option<&Gait>,
) -> Option<Periodic> {
    let fl = c.fields(f, b, &["map", "offset", "apply"], &[]);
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

/// The constraint keywords, in registry order (`crate::constraint`).
fn constraint_keywords() -> Vec<&'static str> {
    ConstraintKind::syntax()
        .into_iter()
        .map(|(k, _)| k)
        .collect()
}

fn constraint(
    c: &mut Checker,
    ctx: &Ctx,
    f: FileId,
    b: &Block,
    feet: &Option<Vec<Foot>>,
    gait: Option<&Gait>,
    robot: Option<&ir::Robot>,
) -> Option<Constraint> {
    let kinds = constraint_keywords();
    let mut keys = vec!["phases"];
    keys.extend(&kinds);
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
    };
    let kind = ConstraintKind::parse(kname, &mut parse)?;
    Some(Constraint { name, phases, kind })
}

const COST_TERMS: [&str; 4] = [
    "fri_deviation",
    "joule_loss",
    "specific_resistance",
    "torque_squared",
];

fn costs(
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
        let kind = match term.name.as_str() {
            "fri_deviation" => CostKind::FriDeviation,
            "joule_loss" => CostKind::JouleLoss,
            "specific_resistance" => CostKind::SpecificResistance,
            "torque_squared" => CostKind::TorqueSquared,
            _ => {
                let s = similar(&term.name, COST_TERMS);
                c.push(
                    Diagnostic::error(
                        Code::UnknownCostTerm,
                        format!("unknown cost term `{}`", term.name),
                        c.sp(f, term.span),
                        "not a cost term",
                    )
                    .with_suggestions(s)
                    .with_hint_if_none(&format!("cost terms: {}", COST_TERMS.join(", "))),
                );
                continue;
            }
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
        if kind == CostKind::JouleLoss
            && let Some(r) = robot
        {
            let missing: Vec<&str> = r
                .free_joints()
                .filter(|(_, j)| j.motor.is_none())
                .map(|(_, j)| j.name.as_str())
                .collect();
            if !missing.is_empty() {
                c.push(
                        Diagnostic::error(
                            Code::JouleLossWithoutMotors,
                            format!("`joule_loss` needs motor data for every free joint; missing for {}", missing.join(", ")),
                            c.sp(f, term.span),
                            "needs R, G and K per joint",
                        )
                        .with_hint("add `motor PATTERN { resistance …; gear_ratio …; torque_constant … }` to the robot"),
                    );
                continue;
            }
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

fn discretization(c: &mut Checker, f: FileId, b: &Block) -> Option<Discretization> {
    let fl = c.fields(
        f,
        b,
        &["scheme", "refine", "mesh_tolerance", "max_nodes"],
        &[],
    );
    let mut d = Discretization {
        scheme: Scheme::HermiteSimpson,
        refine: 0,
        mesh_tolerance: None,
        max_nodes: None,
    };
    if let Some(e) = c.one(&fl, "scheme")
        && c.arity(f, e, 1, "scheme hermite_simpson | trapezoidal")
    {
        match c.keyword(
            f,
            &e.terms[1],
            &["hermite_simpson", "trapezoidal"],
            "scheme",
        )? {
            0 => d.scheme = Scheme::HermiteSimpson,
            _ => d.scheme = Scheme::Trapezoidal,
        }
    }
    if let Some(e) = c.one(&fl, "refine")
        && c.arity(f, e, 1, "refine N")
    {
        d.refine = c.count(f, &e.terms[1], "the number of refinement passes")?;
    }
    if let Some(e) = c.one(&fl, "mesh_tolerance")
        && c.arity(f, e, 1, "mesh_tolerance VALUE")
    {
        let v = c.quantity(f, &e.terms[1], Dim::NONE, "the mesh tolerance")?;
        if !(v > 0.0 && v.is_finite()) {
            c.push(Diagnostic::error(
                Code::NotPositive,
                "the mesh tolerance must be positive",
                c.sp(f, e.terms[1].span()),
                "not positive",
            ));
            return None;
        }
        d.mesh_tolerance = Some(v);
    }
    if let Some(e) = c.one(&fl, "max_nodes")
        && c.arity(f, e, 1, "max_nodes N")
    {
        d.max_nodes = Some(c.count(f, &e.terms[1], "the node limit")?);
    }
    Some(d)
}

fn solver(c: &mut Checker, f: FileId, b: &Block) -> Option<SolverOptions> {
    let fl = c.fields(
        f,
        b,
        &["backend", "tolerance", "max_iterations", "initial_guess"],
        &[],
    );
    let mut s = SolverOptions {
        backend: Backend::Sqp,
        tolerance: 1e-6,
        max_iterations: 200,
        initial_guess: InitialGuess::Ik,
    };
    let mut ok = true;
    if let Some(e) = c.one(&fl, "backend")
        && c.arity(f, e, 1, "backend sqp | ipopt")
    {
        match c.keyword(f, &e.terms[1], &["sqp", "ipopt"], "backend") {
            Some(0) => s.backend = Backend::Sqp,
            Some(_) => s.backend = Backend::Ipopt,
            None => ok = false,
        }
    }
    if let Some(e) = c.one(&fl, "tolerance")
        && c.arity(f, e, 1, "tolerance VALUE")
    {
        match c.quantity(f, &e.terms[1], Dim::NONE, "the tolerance") {
            Some(v) if v > 0.0 => s.tolerance = v,
            Some(_) => {
                c.push(Diagnostic::error(
                    Code::NotPositive,
                    "the tolerance must be positive",
                    c.sp(f, e.terms[1].span()),
                    "not positive",
                ));
                ok = false;
            }
            None => ok = false,
        }
    }
    if let Some(e) = c.one(&fl, "max_iterations")
        && c.arity(f, e, 1, "max_iterations N")
    {
        match c.count(f, &e.terms[1], "the iteration limit") {
            Some(n) => s.max_iterations = n,
            None => ok = false,
        }
    }
    if let Some(e) = c.one(&fl, "initial_guess")
        && c.arity(f, e, 1, "initial_guess ik | \"solution.json\"")
    {
        match &e.terms[1] {
            Term::Str(p) => s.initial_guess = InitialGuess::File(c.dir(f).join(&p.value)),
            t => {
                if c.keyword(f, t, &["ik"], "initial guess").is_none() {
                    ok = false;
                }
            }
        }
    }
    ok.then_some(s)
}

fn runtime(c: &mut Checker, ctx: &Ctx, f: FileId, b: &Block) -> Option<Runtime> {
    let fl = c.fields(f, b, &["rate", "teach_in"], &["pd", "task", "compensation"]);
    let rate = c.required(&fl, "rate", b).and_then(|e| {
        if !c.arity(f, e, 1, "rate FREQUENCY") {
            return None;
        }
        let v = c.quantity(f, &e.terms[1], Dim::FREQUENCY, "the control rate")?;
        if v <= 0.0 {
            c.push(Diagnostic::error(
                Code::NotPositive,
                "the control rate must be positive",
                c.sp(f, e.terms[1].span()),
                "not positive",
            ));
            return None;
        }
        Some(v)
    });
    let teach_in = c.one(&fl, "teach_in").and_then(|e| match e.terms.get(1) {
        Some(Term::Str(s)) if e.terms.len() == 2 => Some(c.dir(f).join(&s.value)),
        _ => {
            c.arity(f, e, 1, "teach_in \"file.csv\"");
            None
        }
    });
    let mut ok = true;
    let mut pd = Vec::new();
    let mut tasks: Vec<Task> = Vec::new();
    let mut comps = Vec::new();
    for sb in &fl.blocks {
        match sb.kind.name.as_str() {
            "pd" => {
                let sub = c.fields(f, sb, &["kp", "kd"], &[]);
                let ids = match &sb.name {
                    Some(BlockName::Ident(i)) => c.joints_named(f, ctx, &i.name, i.span, false),
                    Some(BlockName::Pattern(i)) => c.joints_named(f, ctx, &i.name, i.span, true),
                    _ => {
                        c.push(Diagnostic::error(
                            Code::NameExpected,
                            "`pd` needs a joint name or pattern",
                            c.sp(f, sb.kind.span),
                            "expected a joint name",
                        ));
                        ok = false;
                        continue;
                    }
                };
                let kp = c.required(&sub, "kp", sb).and_then(|e| {
                    c.arity(f, e, 1, "kp VALUE")
                        .then(|| c.quantity(f, &e.terms[1], Dim::ROT_STIFFNESS, "kp"))
                        .flatten()
                });
                let kd = c.required(&sub, "kd", sb).and_then(|e| {
                    c.arity(f, e, 1, "kd VALUE")
                        .then(|| c.quantity(f, &e.terms[1], Dim::ROT_DAMPING, "kd"))
                        .flatten()
                });
                let (Some(kp), Some(kd)) = (kp, kd) else {
                    ok = false;
                    continue;
                };
                if kp < 0.0 || kd < 0.0 {
                    c.push(Diagnostic::error(
                        Code::NotPositive,
                        "PD gains must not be negative",
                        c.sp(f, block_span(sb)),
                        "negative gain",
                    ));
                    ok = false;
                    continue;
                }
                for id in ids {
                    // A later block (e.g. one joint after `pd *`) overrides.
                    pd.retain(|g: &PdGains| g.joint.0 != id);
                    pd.push(PdGains {
                        joint: JointId(id),
                        kp,
                        kd,
                    });
                }
            }
            "task" => {
                let sub = c.fields(f, sb, &["link", "com", "point", "directions", "gain"], &[]);
                let name = block_name_text(sb);
                let point = if sub.has("com") {
                    Some(TaskPoint::Com)
                } else {
                    let link = c.required(&sub, "link", sb).and_then(|e| {
                        c.arity(f, e, 1, "link LINK")
                            .then(|| c.link(f, ctx, &e.terms[1]))
                            .flatten()
                    });
                    let p = match c.one(&sub, "point") {
                        Some(e) if c.arity(f, e, 1, "point [x, y, z]") => {
                            c.vector(f, &e.terms[1], 3, Dim::LENGTH, "the task point")
                        }
                        Some(_) => None,
                        None => Some(vec![0.0; 3]),
                    };
                    match (link, p) {
                        (Some(l), Some(p)) => Some(TaskPoint::Link(l, [p[0], p[1], p[2]])),
                        _ => None,
                    }
                };
                let mut dirs = Vec::new();
                if let Some(e) = c.required(&sub, "directions", sb) {
                    for t in args(e) {
                        if let Some(k) = c.keyword(f, t, &["x", "y", "z"], "direction") {
                            dirs.push(k);
                        }
                    }
                }
                let n = dirs.len();
                let gain = c.required(&sub, "gain", sb).and_then(|e| {
                    if !c.arity(f, e, 1, "gain [k1, k2, …]  or  gain [[…], […]]") {
                        return None;
                    }
                    let t = &e.terms[1];
                    let full = matches!(t, Term::Expr(AExpr::Vector(rows, _)) if rows.iter().all(|r| matches!(r, AExpr::Vector(..))) && !rows.is_empty());
                    let k: Vec<f64> = if full {
                        let Term::Expr(AExpr::Vector(rows, span)) = t else { return None };
                        if rows.len() != n {
                            c.push(Diagnostic::error(Code::BadGainMatrix, format!("the gain matrix needs {n} rows (one per direction), found {}", rows.len()), c.sp(f, *span), "wrong size"));
                            return None;
                        }
                        let mut k = Vec::new();
                        for r in rows {
                            k.extend(c.vector(f, &Term::Expr(r.clone()), n, Dim::FREQUENCY, "a gain row")?);
                        }
                        k
                    } else {
                        let d = c.vector(f, t, n, Dim::FREQUENCY, "the gain diagonal")?;
                        let mut k = vec![0.0; n * n];
                        for (i, v) in d.iter().enumerate() {
                            k[i * n + i] = *v;
                        }
                        k
                    };
                    if !positive_definite(&k, n) {
                        c.push(
                            Diagnostic::error(Code::BadGainMatrix, "the gain matrix K must be symmetric positive definite", c.sp(f, t.span()), "not positive definite")
                                .with_hint("Jacobi compensation needs K > 0 (paper Sect. 5); use positive diagonal gains"),
                        );
                        return None;
                    }
                    Some(k)
                });
                match (point, gain) {
                    (Some(point), Some(gain)) => tasks.push(Task {
                        name,
                        point,
                        directions: dirs,
                        gain,
                    }),
                    _ => ok = false,
                }
            }
            _ => {
                let sub = c.fields(f, sb, &["keyframe"], &[]);
                let name = block_name_text(sb);
                let Some(ti) = tasks.iter().position(|t| t.name == name) else {
                    let s = similar(&name, tasks.iter().map(|t| t.name.as_str()));
                    c.push(
                        Diagnostic::error(
                            Code::UnknownTask,
                            format!("compensation for unknown task `{name}`"),
                            c.sp(f, block_span(sb)),
                            "no task of this name before it",
                        )
                        .with_suggestions(s)
                        .with_hint_if_none("declare `task NAME { … }` before its compensation"),
                    );
                    ok = false;
                    continue;
                };
                let n = tasks[ti].directions.len();
                let mut keys: Vec<(f64, Vec<f64>)> = Vec::new();
                for e in sub.all("keyframe") {
                    if !c.arity(f, e, 2, "keyframe TIME [dx, dy, …]") {
                        ok = false;
                        continue;
                    }
                    let t = c.quantity(f, &e.terms[1], Dim::TIME, "the keyframe time");
                    let v = c.vector(f, &e.terms[2], n, Dim::LENGTH, "the keyframe offset");
                    let (Some(t), Some(v)) = (t, v) else {
                        ok = false;
                        continue;
                    };
                    if keys.last().is_some_and(|(t0, _)| *t0 >= t) {
                        c.push(
                            Diagnostic::error(
                                Code::KeyframesOutOfOrder,
                                "keyframe times must increase",
                                c.sp(f, e.terms[1].span()),
                                "not after the previous keyframe",
                            )
                            .with_hint("list keyframes in time order"),
                        );
                        ok = false;
                        continue;
                    }
                    keys.push((t, v));
                }
                comps.push(Compensation {
                    task: ti,
                    keyframes: keys,
                });
            }
        }
    }
    let rate = rate?;
    ok.then_some(Runtime {
        rate,
        pd,
        tasks,
        compensation: comps,
        teach_in,
    })
}

/// Cholesky test of a row-major `n x n` matrix (and symmetry).
fn positive_definite(k: &[f64], n: usize) -> bool {
    if n == 0 {
        return false;
    }
    for i in 0..n {
        for j in 0..n {
            if (k[i * n + j] - k[j * n + i]).abs() > 1e-12 {
                return false;
            }
        }
    }
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|m| l[i * n + m] * l[j * n + m]).sum();
            if i == j {
                let d = k[i * n + i] - s;
                if d <= 0.0 {
                    return false;
                }
                l[i * n + i] = d.sqrt();
            } else {
                l[i * n + j] = (k[i * n + j] - s) / l[j * n + j];
            }
        }
    }
    true
}
