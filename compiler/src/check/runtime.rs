//! The `runtime` block: the controller that plays the gait back.
//!
//! It reads the control rate (required, positive), the teach-in file and
//! `tracking time` (the default) or `tracking phase hip_forward` (the
//! references indexed by the root's forward position over the stance foot,
//! so every phase needs a foot in contact), and checks its blocks: `pd JOINT|PATTERN { kp …; kd … }` gains (not
//! negative; a later block overrides an earlier one for the same joint),
//! `task NAME { … }` task-space points (a link point or the centre of mass)
//! with their directions and a symmetric positive definite gain matrix, and
//! `compensation NAME { keyframe TIME [..] … }` for a task declared before
//! it, with keyframe times increasing; and the balance on top of the PD
//! loops: `feedforward torque` (or `none`, the default),
//! `foot_placement [FORWARD, LATERAL]` (gains in s) and
//! `torso { kp …; kd … }` (kp dimensionless, kd in s), none negative.

use super::Checker;
use super::build::{Ctx, Fields, args, block_name_text, block_span};
use super::keywords::{COMPENSATION, PD, RUNTIME, TASK, TORSO};
use super::suggest::similar;
use super::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::*;
use crate::source::FileId;
use humanoid_grammar::{Block, BlockName, Expr as AExpr, Term};

/// Checks the `runtime` block.
pub(super) fn runtime(
    c: &mut Checker,
    ctx: &Ctx,
    f: FileId,
    b: &Block,
    gait: Option<&Gait>,
    spans: &Spans,
) -> Option<Runtime> {
    let fl = c.fields(f, b, RUNTIME.settings, RUNTIME.blocks);
    let rate = c
        .required(&fl, "rate", b)
        .and_then(|e| c.positive(f, e, "rate FREQUENCY", Dim::FREQUENCY, "the control rate"));
    let teach_in = c.one(&fl, "teach_in").and_then(|e| match e.terms.get(1) {
        Some(Term::Str(s)) if e.terms.len() == 2 => Some(c.dir(f).join(&s.value)),
        _ => {
            c.arity(f, e, 1, "teach_in \"file.csv\"");
            None
        }
    });
    let mut ok = true;
    let tracking = match c.one(&fl, "tracking") {
        None => Some(Tracking::Time),
        Some(e) => tracking(c, f, e, gait, spans),
    };
    ok &= tracking.is_some();
    let feedforward = match c.one(&fl, "feedforward") {
        None => Some(false),
        Some(e) => c
            .arity(f, e, 1, "feedforward torque")
            .then(|| c.keyword(f, &e.terms[1], &["none", "torque"], "feed-forward"))
            .flatten()
            .map(|k| k == 1),
    };
    ok &= feedforward.is_some();
    let foot_placement = match c.one(&fl, "foot_placement") {
        None => Some(None),
        Some(e) => foot_placement(c, f, e).map(Some),
    };
    ok &= foot_placement.is_some();
    let mut torso = None;
    let mut pd = Vec::new();
    let mut tasks: Vec<Task> = Vec::new();
    let mut comps = Vec::new();
    for sb in &fl.blocks {
        match sb.kind.name.as_str() {
            "pd" => {
                let Some((ids, kp, kd)) = pd_gains(c, ctx, f, sb) else {
                    ok = false;
                    continue;
                };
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
            "task" => match task(c, ctx, f, sb) {
                Some(t) => tasks.push(t),
                None => ok = false,
            },
            "torso" => match torso_gains(c, f, sb) {
                // A later block overrides an earlier one.
                Some(g) => torso = Some(g),
                None => ok = false,
            },
            _ => match compensation(c, f, sb, &tasks) {
                Some(comp) => comps.push(comp),
                None => ok = false,
            },
        }
    }
    let rate = rate?;
    ok.then_some(Runtime {
        rate,
        pd,
        tasks,
        compensation: comps,
        teach_in,
        tracking: tracking.unwrap_or_default(),
        balance: Balance {
            feedforward: feedforward.unwrap_or_default(),
            foot_placement: foot_placement.flatten(),
            torso,
        },
    })
}

/// `foot_placement [FORWARD, LATERAL]`: the two gains (time, not
/// negative).
fn foot_placement(c: &mut Checker, f: FileId, e: &humanoid_grammar::Entry) -> Option<[f64; 2]> {
    if !c.arity(f, e, 1, "foot_placement [0.05 s, 0.2 s]") {
        return None;
    }
    let g = c.vector(f, &e.terms[1], 2, Dim::TIME, "the foot placement gains")?;
    if g.iter().any(|v| *v < 0.0) {
        c.push(Diagnostic::error(
            Code::NotPositive,
            "foot placement gains must not be negative",
            c.sp(f, e.terms[1].span()),
            "negative gain",
        ));
        return None;
    }
    Some([g[0], g[1]])
}

/// A `torso { kp …; kd … }` block: the torso balance gains (kp
/// dimensionless, kd a time; not negative).
fn torso_gains(c: &mut Checker, f: FileId, sb: &Block) -> Option<[f64; 2]> {
    let sub = c.fields(f, sb, TORSO.settings, TORSO.blocks);
    kp_kd(c, f, sb, &sub, (Dim::NONE, Dim::TIME), "torso").map(|(kp, kd)| [kp, kd])
}

/// The `kp` and `kd` lines (`sub`, the fields of block `sb`), of
/// dimensions `dims`, neither negative (`what` names the gains in the
/// error).
fn kp_kd(
    c: &mut Checker,
    f: FileId,
    sb: &Block,
    sub: &Fields,
    dims: (Dim, Dim),
    what: &str,
) -> Option<(f64, f64)> {
    let gain = |c: &mut Checker, key: &str, dim: Dim| {
        c.required(sub, key, sb).and_then(|e| {
            c.arity(f, e, 1, &format!("{key} VALUE"))
                .then(|| c.quantity(f, &e.terms[1], dim, key))
                .flatten()
        })
    };
    let kp = gain(c, "kp", dims.0);
    let kd = gain(c, "kd", dims.1);
    let (Some(kp), Some(kd)) = (kp, kd) else {
        return None;
    };
    if kp < 0.0 || kd < 0.0 {
        c.push(Diagnostic::error(
            Code::NotPositive,
            format!("{what} gains must not be negative"),
            c.sp(f, block_span(sb)),
            "negative gain",
        ));
        return None;
    }
    Some((kp, kd))
}

/// `tracking time` or `tracking phase VARIABLE`; phase tracking needs a
/// foot in contact in every phase of `gait`.
fn tracking(
    c: &mut Checker,
    f: FileId,
    e: &humanoid_grammar::Entry,
    gait: Option<&Gait>,
    spans: &Spans,
) -> Option<Tracking> {
    let Some(kind) = e.terms.get(1) else {
        c.arity(f, e, 1, "tracking time");
        return None;
    };
    match c.keyword(f, kind, &["time", "phase"], "tracking")? {
        0 => c.arity(f, e, 1, "tracking time").then_some(Tracking::Time),
        _ => {
            if !c.arity(f, e, 2, "tracking phase hip_forward") {
                return None;
            }
            c.keyword(f, &e.terms[2], &["hip_forward"], "phase variable")?;
            let phases = gait.map_or(&[][..], |g| &g.phases[..]);
            if let Some((i, p)) = phases
                .iter()
                .enumerate()
                .find(|(_, p)| p.contacts.is_empty())
            {
                let mut d = Diagnostic::error(
                    Code::PhaseTrackingWithoutStance,
                    format!(
                        "phase tracking measures the phase variable from the stance foot, but phase `{}` has no foot in contact",
                        p.name
                    ),
                    c.sp(f, e.terms[2].span()),
                    "needs a stance foot in every phase",
                );
                if let Some(span) = spans.phases.get(i) {
                    d = d.with_label(*span, "no foot in contact in this phase");
                }
                c.push(d);
                return None;
            }
            Some(Tracking::HipForward)
        }
    }
}

/// A `pd JOINT|PATTERN { kp …; kd … }` block: the joints and their gains
/// (not negative).
fn pd_gains(c: &mut Checker, ctx: &Ctx, f: FileId, sb: &Block) -> Option<(Vec<usize>, f64, f64)> {
    let sub = c.fields(f, sb, PD.settings, PD.blocks);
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
            return None;
        }
    };
    let (kp, kd) = kp_kd(c, f, sb, &sub, (Dim::ROT_STIFFNESS, Dim::ROT_DAMPING), "PD")?;
    Some((ids, kp, kd))
}

/// A `task NAME { link …; point …  or  com; directions …; gain … }` block.
fn task(c: &mut Checker, ctx: &Ctx, f: FileId, sb: &Block) -> Option<Task> {
    let sub = c.fields(f, sb, TASK.settings, TASK.blocks);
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
    let gain = gain(c, f, sb, &sub, dirs.len());
    match (point, gain) {
        (Some(point), Some(gain)) => Some(Task {
            name,
            point,
            directions: dirs,
            gain,
        }),
        _ => None,
    }
}

/// A task's `gain` line for `n` directions: a diagonal or a full `n x n`
/// matrix, symmetric positive definite, row-major.
fn gain(c: &mut Checker, f: FileId, sb: &Block, sub: &Fields, n: usize) -> Option<Vec<f64>> {
    c.required(sub, "gain", sb).and_then(|e| {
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
    })
}

/// A `compensation TASK { keyframe TIME [dx, dy, …] … }` block, for a task
/// declared before it; keyframe times increase.
fn compensation(c: &mut Checker, f: FileId, sb: &Block, tasks: &[Task]) -> Option<Compensation> {
    let sub = c.fields(f, sb, COMPENSATION.settings, COMPENSATION.blocks);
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
        return None;
    };
    let n = tasks[ti].directions.len();
    let mut ok = true;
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
    ok.then_some(Compensation {
        task: ti,
        keyframes: keys,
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
