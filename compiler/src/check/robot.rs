//! The `robot` block: the URDF, the base and the joints.
//!
//! It reads the URDF (reporting an unreadable or invalid file and the
//! warnings the reader tolerated) and records its links and joints for the
//! later blocks, reads the base kind, and checks `hold JOINT = VALUE` lines
//! (movable joints only, each held once, inside its URDF limits), `joint
//! NAME|PATTERN { position …; velocity …; torque … }` overrides (in the
//! joint's dimensions, warning when wider than the URDF) and `motor
//! NAME|PATTERN { … }` data (resistance, gear ratio and torque constant
//! required, every value positive). What the URDF import adds to the
//! joints (a transmission's armature) and its checks are
//! [`super::urdf`]'s.

use super::Checker;
use super::build::{Ctx, Fields, Urdf, args, block_name_text};
use super::keywords::{JOINT, MOTOR, ROBOT};
use super::units::Dim;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, *};
use crate::source::{FileId, SrcSpan};
use humanoid_grammar::{Block, BlockName, OpKind, Term};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The settings of a `joint` block.
const JOINT_KEYS: &[&str] = JOINT.settings;

/// The settings of a `motor` block; the first three are required.
const MOTOR_KEYS: &[&str] = MOTOR.settings;

/// Checks the `robot` block; the URDF's links and joints go to `ctx`.
pub(super) fn robot(
    c: &mut Checker,
    ctx: &mut Ctx,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
) -> Option<ir::Robot> {
    let fl = c.fields(f, b, ROBOT.settings, ROBOT.blocks);
    spans.robot = Some(c.sp(f, b.span));
    let path = urdf(c, ctx, spans, f, b, &fl);
    let base = base(c, f, &fl);
    let mut joints = ctx.urdf.as_ref().map(|u| u.joints.clone());
    let mut jspans: Vec<Vec<SrcSpan>> = vec![Vec::new(); joints.as_ref().map_or(0, Vec::len)];
    holds(c, ctx, f, &fl, &mut joints, &mut jspans);
    // Joint overrides: joint NAME|PATTERN { position lo .. hi; velocity …; torque … }
    for jb in &fl.blocks {
        let sub_keys: &[&str] = if jb.kind.name == "joint" {
            JOINT_KEYS
        } else {
            MOTOR_KEYS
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
        let block = JointBlock {
            f,
            jb,
            sub: &sub,
            ids: &ids,
            joints: &mut joints,
            jspans: &mut jspans,
        };
        if jb.kind.name == "joint" {
            joint_bounds(c, block);
        } else {
            motor(c, block);
        }
    }
    spans.joints = jspans;
    if let (Some(js), Some(u), Some(at)) = (&joints, &ctx.urdf, spans.urdf) {
        placeholder_limits(c, js, &u.joints, at);
    }
    if let (Some(js), Some(u)) = (joints.as_mut(), ctx.urdf.as_mut()) {
        super::urdf::transmissions(c, u, js);
        super::urdf::mimics(c, u, js);
        if !u.defective {
            super::urdf::thin_bodies(c, u, js, base);
        }
    }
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

/// W0008, once per kind of limit, for the URDF limits of free joints that
/// the spec keeps and that look like placeholders: an effort or a velocity
/// of 1000 or more, or a position range of 20 rad or more. Exporters write
/// such values where the real ones are unknown, and an optimum that leans
/// on them does not run on the hardware.
fn placeholder_limits(c: &mut Checker, joints: &[ir::Joint], urdf: &[ir::Joint], at: SrcSpan) {
    type Limit = fn(&ir::Joint) -> Option<Bounds>;
    let kinds: [(&str, &str, Limit, f64, &str); 3] = [
        (
            "effort",
            "N m",
            |j| j.torque,
            1000.0,
            "torque -T Nm .. T Nm",
        ),
        (
            "velocity",
            "rad/s",
            |j| j.velocity,
            1000.0,
            "velocity -V rad/s .. V rad/s",
        ),
        (
            "position",
            "rad",
            |j| j.position,
            20.0,
            "position LO rad .. HI rad",
        ),
    ];
    for (what, unit, limit, big, form) in kinds {
        let hits: Vec<String> = joints
            .iter()
            .zip(urdf)
            .filter(|(j, _)| j.is_free())
            .filter_map(|(j, u)| {
                let b = limit(j)?;
                let range = if what == "position" {
                    b.upper - b.lower
                } else {
                    b.upper
                };
                (limit(u) == Some(b) && range >= big).then(|| format!("{} ({range})", j.name))
            })
            .collect();
        if hits.is_empty() {
            continue;
        }
        c.push(
            Diagnostic::warning(
                Code::PlaceholderLimit,
                format!(
                    "the URDF's {what} limits of {} look like placeholders ({big} {unit} or more), and the spec keeps them",
                    hits.join(", ")
                ),
                at,
                "URDF read here",
            )
            .with_hint(format!(
                "give the real limits, e.g. `joint NAME {{ {form} }}`, and cite where they come from"
            )),
        );
    }
}

/// The `urdf` line: reads the URDF into `ctx.urdf` and returns its path
/// (`None` when the line is missing or not a string).
fn urdf(
    c: &mut Checker,
    ctx: &mut Ctx,
    spans: &mut Spans,
    f: FileId,
    b: &Block,
    fl: &Fields,
) -> Option<PathBuf> {
    let mut path = None;
    if let Some(e) = c.required(fl, "urdf", b)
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
                        let joints = urdf_joints(&u, &links);
                        let mut read = Urdf {
                            links,
                            joints,
                            raw: u,
                            file: super::urdf::UrdfFile::new(p.clone(), c.sp(f, s.span)),
                            defective: false,
                        };
                        read.defective = super::urdf::defects(c, &mut read);
                        ctx.urdf = Some(read);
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
    path
}

/// The URDF's joints as IR joints: unit axes, and the URDF limits as
/// position, velocity and torque bounds (none for fixed joints, no
/// position bounds for continuous ones).
fn urdf_joints(u: &humanoid_dynamics::urdf::UrdfRobot, links: &[String]) -> Vec<ir::Joint> {
    let link_id = |n: &str| LinkId(links.iter().position(|l| l == n).unwrap_or(0));
    u.joints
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
                position: lim
                    .filter(|_| kind != JointKind::Continuous)
                    .map(|l| Bounds {
                        lower: l.lower,
                        upper: l.upper,
                    }),
                velocity: lim.filter(|l| l.velocity > 0.0).map(|l| Bounds {
                    lower: -l.velocity,
                    upper: l.velocity,
                }),
                torque: lim.filter(|l| l.effort > 0.0).map(|l| Bounds {
                    lower: -l.effort,
                    upper: l.effort,
                }),
                motor: None,
                armature: None,
                urdf_armature: None,
            }
        })
        .collect()
}

/// The `base` line (floating when there is none).
fn base(c: &mut Checker, f: FileId, fl: &Fields) -> BaseKind {
    let mut base = BaseKind::Floating;
    if let Some(e) = c.one(fl, "base")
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
    base
}

/// The `hold JOINT = VALUE` lines: sets `held` of the joints they name.
fn holds(
    c: &mut Checker,
    ctx: &Ctx,
    f: FileId,
    fl: &Fields,
    joints: &mut Option<Vec<ir::Joint>>,
    jspans: &mut [Vec<SrcSpan>],
) {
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
}

/// A `joint` or `motor` block of the robot and the joints it sets.
struct JointBlock<'a> {
    /// The spec file.
    f: FileId,
    /// The block.
    jb: &'a Block,
    /// Its fields.
    sub: &'a Fields<'a>,
    /// The joints its name or pattern names.
    ids: &'a [usize],
    /// The robot's joints (`None` without a URDF).
    joints: &'a mut Option<Vec<ir::Joint>>,
    /// The spec lines of each joint.
    jspans: &'a mut [Vec<SrcSpan>],
}

impl JointBlock<'_> {
    /// Calls `set` on each joint the block names and adds the block to the
    /// joint's spec lines (nothing without the URDF's joints).
    fn set_each(self, c: &mut Checker, mut set: impl FnMut(&mut Checker, &mut ir::Joint)) {
        let Some(js) = self.joints.as_mut() else {
            return;
        };
        for &id in self.ids {
            set(c, &mut js[id]);
            self.jspans[id].push(c.sp(self.f, self.jb.span));
        }
    }
}

/// A `joint NAME|PATTERN { … }` block: overrides the position, velocity
/// and torque bounds of the joints it names.
fn joint_bounds(c: &mut Checker, b: JointBlock<'_>) {
    let (f, sub) = (b.f, b.sub);
    let mut armature = None;
    if let Some(e) = c.one(sub, "armature")
        && c.arity(f, e, 1, "armature INERTIA")
    {
        armature = c.quantity(f, &e.terms[1], Dim::INERTIA, "the armature");
        if armature.is_some_and(|a| a < 0.0) {
            c.push(Diagnostic::error(
                Code::NotPositive,
                "the armature must not be negative",
                c.sp(f, e.terms[1].span()),
                "negative",
            ));
            armature = None;
        }
    }
    let mut vals: [Option<(f64, f64)>; 3] = [None; 3];
    for (k, key) in JOINT_KEYS[..3].iter().enumerate() {
        if let Some(e) = c.one(sub, key)
            && c.arity(f, e, 1, &format!("{key} LOWER .. UPPER"))
        {
            let prismatic = b.ids.first().is_some_and(|&i| {
                b.joints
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
    b.set_each(c, |c, j| {
        if let (Some((lo, hi)), Some(u)) = (vals[0], j.position)
            && (lo < u.lower - 1e-9 || hi > u.upper + 1e-9)
        {
            let e = sub.all("position")[0];
            c.push(
                Diagnostic::warning(
                    Code::BoundsWiderThanUrdf,
                    format!(
                        "position bounds of `{}` are wider than its URDF limits",
                        j.name
                    ),
                    c.sp(f, e.span),
                    format!("URDF: [{}, {}]", u.lower, u.upper),
                )
                .with_hint("the robot cannot reach beyond its URDF limits"),
            );
        }
        if let Some((lower, upper)) = vals[0] {
            j.position = Some(Bounds { lower, upper });
        }
        if let Some((lower, upper)) = vals[1] {
            j.velocity = Some(Bounds { lower, upper });
        }
        if let Some((lower, upper)) = vals[2] {
            j.torque = Some(Bounds { lower, upper });
        }
        if armature.is_some() {
            j.armature = armature;
        }
    });
}

/// A `motor NAME|PATTERN { … }` block: sets the motor data of the joints
/// it names.
fn motor(c: &mut Checker, b: JointBlock<'_>) {
    let (f, jb, sub) = (b.f, b.jb, b.sub);
    let dims = [
        Dim::RESISTANCE,
        Dim::NONE,
        Dim::TORQUE_CONSTANT,
        Dim::VOLTAGE,
        Dim::CURRENT,
        Dim::INERTIA,
    ];
    let mut vals: [Option<f64>; 6] = [None; 6];
    for (k, key) in MOTOR_KEYS.iter().enumerate() {
        let e = if k < 3 {
            c.required(sub, key, jb)
        } else {
            c.one(sub, key)
        };
        if let Some(e) = e
            && c.arity(f, e, 1, &format!("{key} VALUE"))
        {
            vals[k] = c.quantity(f, &e.terms[1], dims[k], key);
            if let Some(v) = vals[k]
                && v <= 0.0
            {
                c.not_positive(key, c.sp(f, e.terms[1].span()));
                vals[k] = None;
            }
        }
    }
    let (Some(r), Some(g), Some(k)) = (vals[0], vals[1], vals[2]) else {
        return;
    };
    b.set_each(c, |_, j| {
        j.motor = Some(Motor {
            resistance: r,
            gear_ratio: g,
            torque_constant: k,
            voltage: vals[3],
            current_limit: vals[4],
            rotor_inertia: vals[5],
        });
    });
}
