//! The `mirror` block: the sagittal mirror map of joints and feet.
//!
//! It reads the sign rules (`sign rotational|linear [sx, sy, sz]`, each
//! sign +-1) and the map lines (`pair A <-> B`, `map A -> B`, `self
//! JOINT …`, joints by name or pattern, feet by name), and checks that the
//! map is an involution, that each mapped joint pair has mirrored axes and
//! limits (which give its sign), and, when the map lines themselves are
//! sound, that every movable joint that is not held and every foot has an
//! image (see the sign rule in [`super`]).

use super::Checker;
use super::build::{Ctx, Fields, Urdf, args, block_span, glob, unglob};
use super::keywords::MIRROR;
use super::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, *};
use crate::source::{FileId, SrcSpan};
use humanoid_grammar::{Block, Expr as AExpr, OpKind, Term};
use std::collections::BTreeMap;

/// A directed map, joint or foot -> (image, the line that maps it).
type Map = BTreeMap<usize, (usize, SrcSpan)>;

/// Checks the `mirror` block.
pub(super) fn mirror(
    c: &mut Checker,
    ctx: &Ctx,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
    feet: &Option<Vec<Foot>>,
    robot: Option<&ir::Robot>,
) -> Option<Mirror> {
    let errors_before = c.diags.iter().filter(|d| d.is_error()).count();
    let fl = c.fields(f, b, MIRROR.settings, MIRROR.blocks);
    spans.mirror = Some(c.sp(f, b.span));
    let (rotational, linear) = signs(c, f, &fl);
    let (jmap, fmap) = maps(c, ctx, f, &fl);
    involution(c, ctx, &jmap, &fmap);
    let u = ctx.urdf.as_ref()?;
    let joints = mirrored_joints(c, u, &jmap, rotational);
    // Every movable joint must be mapped, unless a line of the map itself
    // is wrong: then the joints it meant to map would each be reported
    // again as unmapped.
    if c.diags.iter().filter(|d| d.is_error()).count() > errors_before {
        return None;
    }
    unmapped(c, ctx, u, f, b, &jmap, &fmap, robot);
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

/// The `sign rotational|linear [sx, sy, sz]` lines: the rotational and the
/// linear sign rule (the paper's by default).
fn signs(c: &mut Checker, f: FileId, fl: &Fields) -> ([f64; 3], [f64; 3]) {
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
    (rotational, linear)
}

/// The names of the URDF's joints, by index (empty when unknown).
fn joint_names(ctx: &Ctx) -> impl Fn(usize) -> String {
    let jname = |u: &Option<Urdf>| {
        let names: Vec<String> = u
            .as_ref()
            .map(|u| u.joints.iter().map(|j| j.name.clone()).collect())
            .unwrap_or_default();
        move |i: usize| names.get(i).cloned().unwrap_or_default()
    };
    jname(&ctx.urdf)
}

/// The names of the feet, by index (empty when unknown).
fn foot_names(ctx: &Ctx) -> impl Fn(usize) -> String {
    let fnames: Vec<String> = ctx.feet.iter().map(|(n, _)| n.to_string()).collect();
    move |i: usize| fnames.get(i).cloned().unwrap_or_default()
}

/// Maps `a` to `bb` in `map`; a second, different image of `a` is
/// reported (`names` names the joints or feet, `what` says which).
fn add(
    c: &mut Checker,
    map: &mut Map,
    a: usize,
    bb: usize,
    span: SrcSpan,
    what: &str,
    names: &dyn Fn(usize) -> String,
) {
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
}

/// The `pair`, `map` and `self` lines: the directed joint and foot maps.
fn maps(c: &mut Checker, ctx: &Ctx, f: FileId, fl: &Fields) -> (Map, Map) {
    let mut jmap: Map = BTreeMap::new();
    let mut fmap: Map = BTreeMap::new();
    let feet_names: Vec<&str> = ctx.feet.iter().map(|(n, _)| n.as_str()).collect();
    let jn = joint_names(ctx);
    let fname = foot_names(ctx);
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
                        let caps = glob(&p.name, &u.joints[id].name).unwrap_or_default();
                        let target = unglob(&q.name, &caps);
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
    (jmap, fmap)
}

/// Involution: m(m(a)) = a, for joints and feet.
fn involution(c: &mut Checker, ctx: &Ctx, jmap: &Map, fmap: &Map) {
    let jn = joint_names(ctx);
    let fname = foot_names(ctx);
    for (&a, &(bb, span)) in jmap {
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
    for (&a, &(bb, span)) in fmap {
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
}

/// The mapped joint pairs with their signs: axes and limits must mirror
/// under the `rotational` rule, and the signs follow.
fn mirrored_joints(
    c: &mut Checker,
    u: &Urdf,
    jmap: &Map,
    rotational: [f64; 3],
) -> Vec<(JointId, JointId, f64)> {
    let mut joints = Vec::new();
    let fmt3 = |v: [f64; 3]| {
        let parts: Vec<String> = v.iter().map(|x| format!("{}", x + 0.0)).collect();
        format!("[{}]", parts.join(", "))
    };
    for (&a, &(bb, span)) in jmap {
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
    joints
}

/// Reports the movable joints (not held) and the feet (when there are
/// several) that the map leaves without an image.
#[allow(clippy::too_many_arguments)]
fn unmapped(
    c: &mut Checker,
    ctx: &Ctx,
    u: &Urdf,
    f: FileId,
    b: &Block,
    jmap: &Map,
    fmap: &Map,
    robot: Option<&ir::Robot>,
) {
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
}
