//! The URDF import judged against the spec: what the reader
//! (`humanoid_dynamics::urdf`) found that the spec's problem depends on.
//! Each diagnostic is placed at the line of the URDF element it names,
//! with the spec's `urdf` line as a second label.
//!
//! - Defects (E0118–E0122, `humanoid_dynamics::urdf::audit`): a URDF that
//!   is not one tree, a mass, inertia or position limit no body or joint
//!   has, a non-finite drive limit. They are errors, one per defect; the
//!   checks below that build a model of the URDF are then skipped.
//! - Transmissions (W0101): a one-joint, one-actuator `<transmission>` that
//!   gives a rotor inertia puts the armature `G² J_rotor` on its joint,
//!   unless the spec gives the joint an `armature` or its motor a
//!   `rotor_inertia`; what cannot be imported is said too.
//! - Mimic tags (W0102): not enforced; a mimic joint that is not held is
//!   a coordinate of its own.
//! - Thin bodies (W0103): a moving body (a link with the links welded to
//!   it) whose least principal moment about its centre of mass is below
//!   `m (1 mm)²`, a radius of gyration under 1 mm that no solid part has:
//!   exporters write such values for point masses and placeholders, and a
//!   joint turning the body about that axis sees almost no inertia. A
//!   planar model moves about the plane's normal only, so there only the
//!   moment about y counts (the five-link walker's `ixx = izz = 0` are
//!   fine). A moving joint that carries no mass at all and no armature
//!   makes the mass matrix singular, and says so.
//! - Drive limits (E0122, W0104): a zero or negative effort or velocity
//!   limit is an error where the spec uses it (a `bounds` constraint on
//!   torques or velocities, on a free joint whose bound the spec does not
//!   give) and a warning otherwise.

use super::Checker;
use super::build::Urdf;
use crate::constraint::ConstraintKind;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, BaseKind};
use crate::source::{FileId, SrcSpan};
use humanoid_dynamics::urdf::{UrdfDefectKind, UrdfElement};
use std::path::PathBuf;

/// The smallest radius of gyration of a moving body's least principal
/// axis that is not a warning (m): W0103 below it.
const MIN_GYRATION: f64 = 1e-3;

/// A URDF file as a place for diagnostics: added to the sources the first
/// time one is placed in it.
pub(crate) struct UrdfFile {
    /// The path as resolved from the spec.
    path: PathBuf,
    /// Its text.
    text: String,
    /// Its id among the sources, once added.
    id: Option<FileId>,
    /// The spec's `urdf` string, the second label of every diagnostic.
    named_at: SrcSpan,
}

impl UrdfFile {
    /// The file at `path`, named by the spec at `named_at`.
    pub(super) fn new(path: PathBuf, named_at: SrcSpan) -> Self {
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        Self {
            path,
            text,
            id: None,
            named_at,
        }
    }

    /// The opening tag of `<tag name="name"…>` (the file's start when it
    /// cannot be found, a name written with entities say).
    fn span(&mut self, c: &mut Checker, tag: &str, name: &str) -> SrcSpan {
        let file = *self
            .id
            .get_or_insert_with(|| c.sources.add(&self.path, self.text.clone()));
        let text = &self.text;
        let start = [
            format!("<{tag} name=\"{name}\""),
            format!("<{tag} name='{name}'"),
        ]
        .iter()
        .find_map(|needle| text.find(needle.as_str()))
        .unwrap_or(0);
        let end = text[start..].find('>').map_or(start, |i| start + i + 1);
        SrcSpan { file, start, end }
    }

    /// A diagnostic at the URDF's `<tag name="name">`, labelled `label`,
    /// with the spec's `urdf` line as its second label.
    fn at(&mut self, c: &mut Checker, d: Placed<'_>) -> Diagnostic {
        let span = self.span(c, d.tag, d.name);
        let diag = if d.code.is_warning() {
            Diagnostic::warning(d.code, d.message, span, d.label)
        } else {
            Diagnostic::error(d.code, d.message, span, d.label)
        };
        diag.with_label(self.named_at, "the URDF named here")
    }
}

/// What [`UrdfFile::at`] places.
struct Placed<'a> {
    code: Code,
    tag: &'a str,
    name: &'a str,
    message: String,
    label: String,
}

/// The URDF's defects as errors; true when there is one. A joint's
/// broken position limits are dropped from its bounds, so that no later
/// check (the mirror's limits, a spec's bounds against them) reports them
/// again.
pub(super) fn defects(c: &mut Checker, u: &mut Urdf) -> bool {
    let defects = humanoid_dynamics::urdf::audit(&u.raw);
    for d in &defects {
        let (tag, name) = match &d.element {
            UrdfElement::Link(n) => ("link", n),
            UrdfElement::Joint(n) => ("joint", n),
        };
        if d.kind == UrdfDefectKind::PositionLimit
            && let Some(j) = u.joints.iter_mut().find(|j| &j.name == name)
        {
            j.position = None;
        }
        let code = match d.kind {
            UrdfDefectKind::Tree => Code::UrdfNotATree,
            UrdfDefectKind::Mass => Code::UrdfBadMass,
            UrdfDefectKind::Inertia => Code::UrdfBadInertia,
            UrdfDefectKind::PositionLimit => Code::UrdfBadPositionLimit,
            UrdfDefectKind::DriveLimit => Code::UrdfBadDriveLimit,
        };
        let diag = u.file.at(
            c,
            Placed {
                code,
                tag,
                name,
                message: d.message.clone(),
                label: format!("this {tag}"),
            },
        );
        c.push(diag);
    }
    !defects.is_empty()
}

/// W0101: the transmissions' rotor inertias as the armature of their
/// joints (`urdf_armature`), where the spec gives none, and what could not
/// be imported.
pub(super) fn transmissions(c: &mut Checker, u: &mut Urdf, joints: &mut [ir::Joint]) {
    let mut unknown = Vec::new();
    for t in u.raw.transmissions.clone() {
        let ids: Vec<usize> = t
            .joints
            .iter()
            .filter_map(|n| joints.iter().position(|j| &j.name == n))
            .filter(|&i| joints[i].is_free())
            .collect();
        let set_by_spec = |j: &ir::Joint| {
            j.armature.is_some() || j.motor.is_some_and(|m| m.rotor_inertia.is_some())
        };
        if ids.is_empty() || ids.iter().all(|&i| set_by_spec(&joints[i])) {
            continue;
        }
        let g = t.gear_ratio();
        let Some(rotor) = t.rotor_inertia else {
            if g.abs() != 1.0 {
                unknown.extend(ids.iter().map(|&i| format!("{} (G {g})", joints[i].name)));
            }
            continue;
        };
        let from = t
            .reduction
            .map_or("no reduction: G = 1".to_string(), |(_, w)| w.to_string());
        let not_imported = |why: String| Placed {
            code: Code::UrdfArmature,
            tag: "transmission",
            name: &t.name,
            message: format!(
                "the rotor inertia {rotor} kg m² of the URDF's transmission `{}` is not imported: {why}",
                t.name
            ),
            label: "this transmission".to_string(),
        };
        let Some(armature) = t.armature() else {
            let why = format!(
                "it couples {} joints and {} actuators, and its reflected inertia is not one per joint",
                t.joints.len(),
                t.actuators
            );
            let d = u.file.at(c, not_imported(why)).with_hint(
                "give each joint its reflected inertia: `joint NAME { armature INERTIA }`",
            );
            c.push(d);
            continue;
        };
        if !(rotor.is_finite() && rotor >= 0.0 && g.is_finite() && g != 0.0) {
            let why = format!(
                "the rotor inertia must be finite and >= 0, and the reduction ({g}) finite and not 0"
            );
            let d = u.file.at(c, not_imported(why));
            c.push(d);
            continue;
        }
        let j = &mut joints[ids[0]];
        j.urdf_armature = Some(armature);
        let message = format!(
            "joint `{}` gets the armature {armature:.4} kg m² from the URDF's transmission `{}`: G² J_rotor with G = {g} ({from}) and J_rotor = {rotor} kg m²",
            j.name, t.name
        );
        let hint = format!(
            "the dynamics carries it on the joint; `joint {} {{ armature INERTIA }}` or a motor `rotor_inertia` in the spec takes its place",
            j.name
        );
        let d = u.file.at(
            c,
            Placed {
                code: Code::UrdfArmature,
                tag: "transmission",
                name: &t.name,
                message,
                label: "imported from here".to_string(),
            },
        );
        c.push(d.with_hint(hint));
    }
    if !unknown.is_empty() {
        let d = Diagnostic::warning(
            Code::UrdfArmature,
            format!(
                "the URDF's transmissions give reductions but no rotor inertia for {}: their reflected inertia G² J_rotor is unknown and left out",
                unknown.join(", ")
            ),
            u.file.named_at,
            "URDF read here",
        )
        .with_hint("give the drive's reflected inertia: `joint NAME { armature INERTIA }`, or a motor `rotor_inertia`");
        c.push(d);
    }
}

/// W0102: the `<mimic>` tags of joints that move, which the compiler does
/// not enforce.
pub(super) fn mimics(c: &mut Checker, u: &mut Urdf, joints: &[ir::Joint]) {
    for (j, raw) in joints.iter().zip(u.raw.joints.clone()) {
        let Some(of) = &raw.mimic else { continue };
        if !j.is_free() {
            continue;
        }
        let d = u.file.at(
            c,
            Placed {
                code: Code::UrdfMimicIgnored,
                tag: "joint",
                name: &j.name,
                message: format!(
                    "joint `{}` mimics `{of}` in the URDF, and the compiler does not enforce it: `{}` moves on its own",
                    j.name, j.name
                ),
                label: "this joint's <mimic>".to_string(),
            },
        );
        c.push(d.with_hint(format!(
            "hold `{}` (`hold {} = VALUE`), or drive it as a joint of its own",
            j.name, j.name
        )));
    }
}

/// W0103: the moving bodies of the model the spec's base and holds make
/// whose inertia is (nearly) singular, and the joints that move no mass.
pub(super) fn thin_bodies(c: &mut Checker, u: &mut Urdf, joints: &[ir::Joint], base: BaseKind) {
    use humanoid_dynamics::{Model, ModelOptions, RootJoint};
    let root = match base {
        BaseKind::Floating => RootJoint::Floating,
        BaseKind::Planar => RootJoint::Planar,
        BaseKind::Fixed => RootJoint::Fixed,
    };
    let opts = ModelOptions {
        root,
        held: joints
            .iter()
            .filter_map(|j| j.held.map(|v| (j.name.clone(), v)))
            .collect(),
        ..ModelOptions::default()
    };
    let Ok(model) = Model::from_urdf(&u.raw, &opts) else {
        return;
    };
    let mut subtree = vec![0.0; model.bodies.len()];
    for (b, body) in model.bodies.iter().enumerate().rev() {
        subtree[b] += body.inertia.mass;
        if let Some(p) = body.parent {
            subtree[p.0] += subtree[b];
        }
    }
    for (b, body) in model.bodies.iter().enumerate() {
        let (Some(&first), true) = (body.links.first(), body.joint.nv() > 0) else {
            continue;
        };
        let link = model.links[first.0].name.clone();
        let joint = body.urdf_joint.map(|j| model.joints[j.0].name.clone());
        let armature = joint
            .as_ref()
            .and_then(|n| joints.iter().find(|j| &j.name == n))
            .map_or(0.0, ir::Joint::armature);
        let m = body.inertia.mass;
        if subtree[b] <= 0.0 && armature <= 0.0 {
            let (tag, name) = joint.as_ref().map_or(("link", &link), |n| ("joint", n));
            let d = u.file.at(
                c,
                Placed {
                    code: Code::UrdfThinInertia,
                    tag,
                    name,
                    message: format!(
                        "`{name}` moves no mass (link `{link}` and the links beyond it are massless): the mass matrix is singular"
                    ),
                    label: format!("this {tag}"),
                },
            );
            c.push(d.with_hint(
                "give the link its mass and inertia, or the joint an armature (`joint NAME { armature INERTIA }`)",
            ));
            continue;
        }
        if m <= 0.0 {
            continue;
        }
        let com = body.inertia.h / m;
        let i_c = body.inertia.i_o
            - (nalgebra::Matrix3::identity() * com.norm_squared() - com * com.transpose()) * m;
        let moments: Vec<f64> = if base == BaseKind::Planar {
            vec![i_c[(1, 1)]]
        } else {
            let mut e: Vec<f64> = i_c.symmetric_eigenvalues().iter().copied().collect();
            e.sort_by(f64::total_cmp);
            e
        };
        let least = moments.iter().copied().fold(f64::INFINITY, f64::min);
        let floor = m * MIN_GYRATION * MIN_GYRATION;
        if least >= floor {
            continue;
        }
        let welded = body.links.len() - 1;
        let what = if base == BaseKind::Planar {
            format!("a moment of inertia about y of {least:.3e} kg m²")
        } else {
            format!(
                "principal moments {} kg m²",
                moments
                    .iter()
                    .map(|x| format!("{x:.3e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        let with = if welded > 0 {
            format!(" (with the {welded} links welded to it)")
        } else {
            String::new()
        };
        let d = u.file.at(
            c,
            Placed {
                code: Code::UrdfThinInertia,
                tag: "link",
                name: &link,
                message: format!(
                    "link `{link}`{with} has mass {m} kg and {what}: below m (1 mm)² = {floor:.3e} kg m², a radius of gyration under 1 mm that no solid part has"
                ),
                label: "this link".to_string(),
            },
        );
        c.push(d.with_hint(
            "give the link the inertia tensor of its real shape about its centre of mass",
        ));
    }
}

/// E0122 where a `bounds` constraint uses a zero or negative URDF effort
/// or velocity limit of a free joint whose bound the spec does not give,
/// W0104 for the others.
pub(super) fn drive_limits(
    c: &mut Checker,
    u: &mut Urdf,
    robot: &ir::Robot,
    constraints: &[ir::Constraint],
    constraint_spans: &[SrcSpan],
) {
    let uses = |torque: bool| {
        constraints
            .iter()
            .zip(constraint_spans)
            .find_map(|(k, s)| match &k.kind {
                ConstraintKind::Bounds(b) if (if torque { b.0.torque } else { b.0.velocity }) => {
                    Some(*s)
                }
                _ => None,
            })
    };
    for (j, raw) in robot.joints.iter().zip(u.raw.joints.clone()) {
        let Some(lim) = &raw.limit else { continue };
        for (what, v, torque, given) in [
            ("effort", lim.effort, true, j.torque.is_some()),
            ("velocity", lim.velocity, false, j.velocity.is_some()),
        ] {
            let movable = matches!(
                j.kind,
                ir::JointKind::Revolute | ir::JointKind::Continuous | ir::JointKind::Prismatic
            );
            if !(movable && v.is_finite() && v <= 0.0) {
                continue;
            }
            let used = (j.is_free() && !given).then(|| uses(torque)).flatten();
            let message = format!("joint `{}` has {what} limit {v}", j.name);
            let d = u.file.at(
                c,
                Placed {
                    code: if used.is_some() {
                        Code::UrdfBadDriveLimit
                    } else {
                        Code::UrdfDriveLimitUnused
                    },
                    tag: "joint",
                    name: &j.name,
                    message,
                    label: "this joint".to_string(),
                },
            );
            let bound = if torque { "torque" } else { "velocity" };
            let d = match used {
                Some(at) => d
                    .with_label(at, format!("the {bound} bounds use it here"))
                    .with_hint(format!(
                        "give the real limit in the URDF, or `joint {} {{ {bound} LOWER .. UPPER }}` in the spec",
                        j.name
                    )),
                None => d.with_hint(format!(
                    "the spec does not bound this joint's {bound} by it; a spec that does is an error ({})",
                    Code::UrdfBadDriveLimit
                )),
            };
            c.push(d);
        }
    }
}
