//! Lenient URDF description reader.
//!
//! The reader turns a URDF document into a plain description ([`UrdfRobot`])
//! that keeps exactly what dynamics and name checking need: links with their
//! inertial parameters and `<collision>` geometry ([`UrdfCollision`]), joints with kind, parent, child, origin, axis, limits
//! and mimic tag, and the `<transmission>` elements' reductions and rotor
//! inertias ([`UrdfTransmission`]). It does not check the kinematic tree (that is
//! [`crate::model::Model`]'s job) so that a name checker can still work on a
//! broken robot.
//!
//! Parsing is delegated to `urdf-rs`. Real URDFs often carry elements that
//! `urdf-rs` rejects although they do not matter for its part of the
//! description (meshes given in unexpected forms, materials without
//! colours, `<gazebo>`, `<sensor>`, `<transmission>` blocks). When the first
//! parse fails, those elements are cut out of the text (located with
//! `roxmltree`) and the parse is retried; a warning records what was
//! dropped. The transmissions and the collision geometry are read from the
//! full text with `roxmltree` either way.
//!
//! Frames: `origin_xyz`/`origin_rpy` of a joint give the pose of the child
//! link frame in the parent link frame at zero joint value (URDF convention,
//! roll-pitch-yaw as fixed-axis X-Y-Z rotations, `R = Rz(yaw) Ry(pitch)
//! Rx(roll)`); the axis is expressed in the child (= joint) frame. The
//! inertial origin is the pose of the centre-of-mass frame in the link frame,
//! and the inertia tensor is expressed in that centre-of-mass frame.

use std::path::Path;

/// A robot as described by a URDF file, before any tree checks.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfRobot {
    /// `<robot name=…>`.
    pub name: String,
    /// Links in document order.
    pub links: Vec<UrdfLink>,
    /// Joints in document order.
    pub joints: Vec<UrdfJoint>,
    /// `<transmission>` elements in document order.
    pub transmissions: Vec<UrdfTransmission>,
    /// Things the reader dropped or tolerated (e.g. stripped geometry).
    pub warnings: Vec<String>,
}

/// A `<link>`.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfLink {
    /// Link name.
    pub name: String,
    /// `None` when the link has no `<inertial>` element (a massless frame).
    pub inertial: Option<UrdfInertial>,
    /// The `<collision>` elements, in document order.
    pub collisions: Vec<UrdfCollision>,
}

/// A `<collision>` element: a shape placed in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfCollision {
    /// Position of the shape's frame in the link frame (m).
    pub origin_xyz: [f64; 3],
    /// Orientation of the shape's frame in the link frame (rad, URDF rpy).
    pub origin_rpy: [f64; 3],
    /// The shape, in its own frame.
    pub geometry: UrdfGeometry,
}

/// The `<geometry>` of a [`UrdfCollision`], in the shape's frame (m).
#[derive(Debug, Clone, PartialEq)]
pub enum UrdfGeometry {
    /// `<box size>`: the side lengths along x, y, z, centred at the origin.
    Box {
        /// Side lengths.
        size: [f64; 3],
    },
    /// `<cylinder radius length>`: along z, centred at the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z.
        length: f64,
    },
    /// `<sphere radius>` at the origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// `<capsule radius length>`: a cylinder of `length` along z with
    /// hemispherical caps (the ROS convention: `length` without the caps).
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part along z.
        length: f64,
    },
    /// `<mesh filename>`: a shape this reader does not load.
    Mesh {
        /// The file name as written.
        filename: String,
    },
    /// A geometry that is missing, of another kind, or whose sizes are
    /// not finite positive numbers; the text names it.
    Other(String),
}

/// An `<inertial>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfInertial {
    /// Mass in kg.
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub origin_xyz: [f64; 3],
    /// Orientation of the inertia frame relative to the link frame (rad, URDF rpy).
    pub origin_rpy: [f64; 3],
    /// Rotational inertia about the centre of mass in the inertia frame
    /// (kg m²), ordered `ixx ixy ixz iyy iyz izz`.
    pub inertia: [f64; 6],
}

/// The `type` of a `<joint>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UrdfJointKind {
    /// Rotation about `axis`, with limits.
    Revolute,
    /// Rotation about `axis` without limits (a plain angle).
    Continuous,
    /// Translation along `axis`.
    Prismatic,
    /// Welds the child to the parent.
    Fixed,
    /// Six-DoF free joint.
    Floating,
    /// Planar joint (translation in the plane normal to `axis`, rotation about it).
    Planar,
}

/// A `<joint>`.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfJoint {
    /// Joint name.
    pub name: String,
    /// Joint type.
    pub kind: UrdfJointKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Position of the child (joint) frame in the parent link frame (m).
    pub origin_xyz: [f64; 3],
    /// Orientation of the child frame in the parent frame (rad, URDF rpy).
    pub origin_rpy: [f64; 3],
    /// Joint axis in the child frame, as written (not normalised); URDF
    /// default `[1, 0, 0]`.
    pub axis: [f64; 3],
    /// `<limit>` when present.
    pub limit: Option<UrdfLimit>,
    /// Name of the joint this one mimics, when a `<mimic>` tag is present.
    pub mimic: Option<String>,
}

/// A `<limit>` element (rad or m, N m or N, rad/s or m/s).
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfLimit {
    /// Lower position limit.
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Effort limit.
    pub effort: f64,
    /// Velocity limit.
    pub velocity: f64,
}

/// A `<transmission>`: which joints and actuators it couples, with the
/// reduction and the rotor inertia where the URDF gives them.
///
/// Three conventions are read. ROS `transmission_interface` writes
/// `<mechanicalReduction>` under `<actuator>` (and, for coupled
/// transmissions, under `<joint>`); the older `pr2_mechanism_model` form
/// writes it directly under `<transmission>`; Drake writes
/// `<drake:gear_ratio value=…/>` and `<drake:rotor_inertia value=…/>` under
/// `<actuator>`. ROS has no rotor inertia, so only a URDF with Drake's
/// element gives one. `mechanical_reduction` (the `ros2_control` spelling)
/// is read as `mechanicalReduction`.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfTransmission {
    /// `<transmission name=…>`.
    pub name: String,
    /// The `<joint name=…>` children, in document order.
    pub joints: Vec<String>,
    /// The number of `<actuator>` children.
    pub actuators: usize,
    /// The reduction G (joint speed × G = motor speed) and where it was
    /// written, the first of: `drake:gear_ratio` under `<actuator>`,
    /// `mechanicalReduction` under `<actuator>`, under `<joint>`, under
    /// `<transmission>`. `None` when none is given (G = 1 then).
    pub reduction: Option<(f64, &'static str)>,
    /// `drake:rotor_inertia` under `<actuator>` (kg m², at the motor side).
    pub rotor_inertia: Option<f64>,
}

impl UrdfTransmission {
    /// The reduction G, 1 where the URDF gives none.
    pub fn gear_ratio(&self) -> f64 {
        self.reduction.map_or(1.0, |(g, _)| g)
    }

    /// The rotor inertia reflected at the joint, `G² J_rotor` (kg m²), for
    /// a transmission of one joint and one actuator that gives a rotor
    /// inertia; `None` otherwise (a coupled transmission's reflected
    /// inertia is not diagonal in the joints).
    pub fn armature(&self) -> Option<f64> {
        let j = self.rotor_inertia?;
        (self.joints.len() == 1 && self.actuators == 1).then(|| self.gear_ratio().powi(2) * j)
    }
}

/// The element children of `n` named `tag` (local name: `drake:gear_ratio`
/// is `gear_ratio`).
fn named<'a, 'i>(
    n: roxmltree::Node<'a, 'i>,
    tag: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
    n.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == tag)
}

/// A number given as `value=…` or as the element's text.
fn number(n: roxmltree::Node<'_, '_>) -> Option<f64> {
    n.attribute("value")
        .or(n.text())
        .and_then(|t| t.trim().parse::<f64>().ok())
}

/// The number of the first child of `n` named one of `tags`.
fn first(n: roxmltree::Node<'_, '_>, tags: &[&'static str]) -> Option<f64> {
    tags.iter()
        .find_map(|t| named(n, t).next().and_then(number))
}

/// Reads the `<transmission>` children of the robot element.
fn transmissions(root: roxmltree::Node<'_, '_>) -> Vec<UrdfTransmission> {
    const REDUCTION: [&str; 2] = ["mechanicalReduction", "mechanical_reduction"];
    named(root, "transmission")
        .map(|t| {
            let actuators: Vec<_> = named(t, "actuator").collect();
            let joints: Vec<_> = named(t, "joint").collect();
            let in_actuators =
                |tags: &[&'static str]| actuators.iter().find_map(|a| first(*a, tags));
            let reduction = in_actuators(&["gear_ratio"])
                .map(|g| (g, "drake:gear_ratio under <actuator>"))
                .or_else(|| {
                    in_actuators(&REDUCTION).map(|g| (g, "mechanicalReduction under <actuator>"))
                })
                .or_else(|| {
                    joints
                        .iter()
                        .find_map(|j| first(*j, &REDUCTION))
                        .map(|g| (g, "mechanicalReduction under <joint>"))
                })
                .or_else(|| {
                    first(t, &REDUCTION).map(|g| (g, "mechanicalReduction under <transmission>"))
                });
            UrdfTransmission {
                name: t.attribute("name").unwrap_or_default().to_string(),
                joints: joints
                    .iter()
                    .filter_map(|j| j.attribute("name").map(str::to_string))
                    .collect(),
                actuators: actuators.len(),
                reduction,
                rotor_inertia: in_actuators(&["rotor_inertia"]),
            }
        })
        .collect()
}

/// Three numbers separated by white space (`xyz`, `rpy`, `size`).
fn triple(t: Option<&str>) -> Option<[f64; 3]> {
    let v: Vec<f64> = t?
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    <[f64; 3]>::try_from(v).ok()
}

/// The `<collision>` children of each `<link>` element, by link name.
fn collisions(
    root: roxmltree::Node<'_, '_>,
) -> std::collections::HashMap<String, Vec<UrdfCollision>> {
    let mut out = std::collections::HashMap::<String, Vec<UrdfCollision>>::new();
    for l in named(root, "link") {
        let name = l.attribute("name").unwrap_or_default().to_string();
        let list = out.entry(name).or_default();
        for c in named(l, "collision") {
            let origin = named(c, "origin").next();
            let at = |a: &str| {
                origin
                    .and_then(|o| triple(o.attribute(a)))
                    .unwrap_or([0.0; 3])
            };
            let shape = named(c, "geometry")
                .next()
                .and_then(|g| g.children().find(roxmltree::Node::is_element));
            list.push(UrdfCollision {
                origin_xyz: at("xyz"),
                origin_rpy: at("rpy"),
                geometry: shape.map_or(UrdfGeometry::Other("no geometry".into()), geometry),
            });
        }
    }
    out
}

/// One `<geometry>` child.
fn geometry(g: roxmltree::Node<'_, '_>) -> UrdfGeometry {
    let size = |a: &str| {
        g.attribute(a)
            .and_then(|t| t.trim().parse::<f64>().ok())
            .filter(|x| x.is_finite() && *x > 0.0)
    };
    let tag = g.tag_name().name();
    let bad = || UrdfGeometry::Other(format!("<{tag}> without finite positive sizes"));
    match tag {
        "box" => match triple(g.attribute("size")) {
            Some(s) if s.iter().all(|x| x.is_finite() && *x > 0.0) => UrdfGeometry::Box { size: s },
            _ => bad(),
        },
        "cylinder" | "capsule" => match (size("radius"), size("length")) {
            (Some(radius), Some(length)) if tag == "cylinder" => {
                UrdfGeometry::Cylinder { radius, length }
            }
            (Some(radius), Some(length)) => UrdfGeometry::Capsule { radius, length },
            _ => bad(),
        },
        "sphere" => size("radius").map_or_else(bad, |radius| UrdfGeometry::Sphere { radius }),
        "mesh" => UrdfGeometry::Mesh {
            filename: g.attribute("filename").unwrap_or_default().to_string(),
        },
        _ => UrdfGeometry::Other(format!("<{tag}>")),
    }
}

/// Why a URDF could not be read. `path` is the file path, or `<string>` for
/// [`parse_urdf`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfError {
    /// The file could not be read.
    #[error("{path}: cannot read URDF: {message}")]
    Io {
        /// File path.
        path: String,
        /// Operating-system message.
        message: String,
    },
    /// The text is not well-formed XML.
    #[error("{path}: URDF is not well-formed XML: {message}")]
    Xml {
        /// File path.
        path: String,
        /// Parser message.
        message: String,
    },
    /// `urdf-rs` rejected the document (also after stripping geometry).
    #[error("{path}: invalid URDF: {message}")]
    Parse {
        /// File path.
        path: String,
        /// Parser message.
        message: String,
    },
    /// A joint of a type this reader does not model (e.g. `spherical`).
    #[error("{path}: joint `{joint}` has unsupported type `{kind}`")]
    UnsupportedJoint {
        /// File path.
        path: String,
        /// Joint name.
        joint: String,
        /// The type as written.
        kind: String,
    },
}

const STRING_PATH: &str = "<string>";

/// Elements that never matter for dynamics and that the reader may drop.
const IGNORABLE: [&str; 6] = [
    "visual",
    "collision",
    "material",
    "gazebo",
    "transmission",
    "sensor",
];

/// Parses URDF text. Errors carry the path `<string>`.
pub fn parse_urdf(xml: &str) -> Result<UrdfRobot, UrdfError> {
    parse_with_path(xml, STRING_PATH)
}

/// Reads and parses a URDF file. Errors carry the file path.
pub fn read_urdf(path: &Path) -> Result<UrdfRobot, UrdfError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| UrdfError::Io {
        path: shown.clone(),
        message: e.to_string(),
    })?;
    parse_with_path(&text, &shown)
}

fn parse_with_path(xml: &str, path: &str) -> Result<UrdfRobot, UrdfError> {
    let doc = roxmltree::Document::parse_with_options(
        xml,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .map_err(|e| UrdfError::Xml {
        path: path.to_string(),
        message: e.to_string(),
    })?;
    let mut warnings = Vec::new();
    let robot = match urdf_rs::read_from_string(xml) {
        Ok(r) => r,
        Err(first) => {
            let (stripped, dropped) = strip_ignorable(xml, &doc);
            if dropped.is_empty() {
                return Err(UrdfError::Parse {
                    path: path.to_string(),
                    message: first.to_string(),
                });
            }
            let r = urdf_rs::read_from_string(&stripped).map_err(|e| UrdfError::Parse {
                path: path.to_string(),
                message: e.to_string(),
            })?;
            warnings.push(format!(
                "urdf-rs rejected the file ({first}); dropped {} and read it again",
                dropped.join(", ")
            ));
            r
        }
    };
    let root = doc.root_element();
    let presence = |elem: &str, name: &str, child: &str| {
        root.children()
            .filter(|n| n.has_tag_name(elem) && n.attribute("name") == Some(name))
            .any(|n| n.children().any(|c| c.has_tag_name(child)))
    };

    let mut shapes = collisions(root);
    let links = robot
        .links
        .iter()
        .map(|l| UrdfLink {
            name: l.name.clone(),
            collisions: shapes.remove(&l.name).unwrap_or_default(),
            inertial: presence("link", &l.name, "inertial").then(|| {
                let i = &l.inertial;
                UrdfInertial {
                    mass: i.mass.value,
                    origin_xyz: i.origin.xyz.0,
                    origin_rpy: i.origin.rpy.0,
                    inertia: [
                        i.inertia.ixx,
                        i.inertia.ixy,
                        i.inertia.ixz,
                        i.inertia.iyy,
                        i.inertia.iyz,
                        i.inertia.izz,
                    ],
                }
            }),
        })
        .collect();

    let mut joints = Vec::with_capacity(robot.joints.len());
    for j in &robot.joints {
        use urdf_rs::JointType as J;
        let kind = match j.joint_type {
            J::Revolute => UrdfJointKind::Revolute,
            J::Continuous => UrdfJointKind::Continuous,
            J::Prismatic => UrdfJointKind::Prismatic,
            J::Fixed => UrdfJointKind::Fixed,
            J::Floating => UrdfJointKind::Floating,
            J::Planar => UrdfJointKind::Planar,
            J::Spherical => {
                return Err(UrdfError::UnsupportedJoint {
                    path: path.to_string(),
                    joint: j.name.clone(),
                    kind: "spherical".to_string(),
                });
            }
        };
        let limit = presence("joint", &j.name, "limit").then_some(UrdfLimit {
            lower: j.limit.lower,
            upper: j.limit.upper,
            effort: j.limit.effort,
            velocity: j.limit.velocity,
        });
        joints.push(UrdfJoint {
            name: j.name.clone(),
            kind,
            parent: j.parent.link.clone(),
            child: j.child.link.clone(),
            origin_xyz: j.origin.xyz.0,
            origin_rpy: j.origin.rpy.0,
            axis: j.axis.xyz.0,
            limit,
            mimic: j.mimic.as_ref().map(|m| m.joint.clone()),
        });
    }

    Ok(UrdfRobot {
        name: robot.name,
        links,
        joints,
        transmissions: transmissions(root),
        warnings,
    })
}

/// Cuts every ignorable element (outermost occurrences only) out of `xml`.
/// Returns the new text and a sorted list of `count × tag` descriptions.
fn strip_ignorable(xml: &str, doc: &roxmltree::Document<'_>) -> (String, Vec<String>) {
    let mut ranges = Vec::new();
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    for node in doc.descendants().filter(|n| n.is_element()) {
        let tag = node.tag_name().name();
        let Some(&t) = IGNORABLE.iter().find(|&&t| t == tag) else {
            continue;
        };
        let inside_dropped = node
            .ancestors()
            .skip(1)
            .any(|a| a.is_element() && IGNORABLE.iter().any(|&t| t == a.tag_name().name()));
        if !inside_dropped {
            ranges.push(node.range());
            *counts.entry(t).or_default() += 1;
        }
    }
    ranges.sort_by_key(|r| r.start);
    let mut out = String::with_capacity(xml.len());
    let mut at = 0;
    for r in ranges {
        out.push_str(&xml[at..r.start]);
        at = r.end;
    }
    out.push_str(&xml[at..]);
    let dropped = counts
        .into_iter()
        .map(|(t, n)| format!("{n} <{t}>"))
        .collect();
    (out, dropped)
}

/// What part of a URDF a [`UrdfDefect`] is about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum UrdfElement {
    /// A `<link>`, by name.
    Link(String),
    /// A `<joint>`, by name.
    Joint(String),
}

/// The class of a [`UrdfDefect`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UrdfDefectKind {
    /// The links and joints do not form one tree: a joint names a link
    /// that does not exist, a link has two parent joints, or there is not
    /// exactly one root.
    Tree,
    /// A mass that is negative, infinite or not a number.
    Mass,
    /// A rotational inertia with a non-finite entry or that is not
    /// positive semi-definite.
    Inertia,
    /// A position limit that is not a number, or a lower limit above the
    /// upper one.
    PositionLimit,
    /// An effort or velocity limit that is infinite or not a number.
    DriveLimit,
}

/// One reason a URDF cannot describe a physical robot.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfDefect {
    /// The link or joint.
    pub element: UrdfElement,
    /// The class.
    pub kind: UrdfDefectKind,
    /// What is wrong, in words (names the value).
    pub message: String,
}

/// The defects of a URDF that reads but cannot describe a physical robot,
/// in document order (links, then joints, then the tree). Massless links
/// (mass 0, or no `<inertial>`) are frames and no defect.
pub fn audit(r: &UrdfRobot) -> Vec<UrdfDefect> {
    let mut out = Vec::new();
    let put = |out: &mut Vec<UrdfDefect>, element, kind, message| {
        out.push(UrdfDefect {
            element,
            kind,
            message,
        })
    };
    let link = |n: &str| UrdfElement::Link(n.to_string());
    let joint = |n: &str| UrdfElement::Joint(n.to_string());
    for l in &r.links {
        let Some(i) = &l.inertial else { continue };
        if !(i.mass.is_finite() && i.mass >= 0.0) {
            put(
                &mut out,
                link(&l.name),
                UrdfDefectKind::Mass,
                format!("link `{}` has mass {}", l.name, i.mass),
            );
        }
        let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
        if i.inertia.iter().any(|x| !x.is_finite()) {
            put(
                &mut out,
                link(&l.name),
                UrdfDefectKind::Inertia,
                format!(
                    "link `{}` has a non-finite inertia entry {:?}",
                    l.name, i.inertia
                ),
            );
        } else {
            let m = nalgebra::Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
            let scale = i.inertia.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
            let least = m.symmetric_eigenvalues().min();
            if least < -1e-9 * scale.max(1e-12) {
                put(
                    &mut out,
                    link(&l.name),
                    UrdfDefectKind::Inertia,
                    format!(
                        "link `{}` has an inertia that is not positive semi-definite (least eigenvalue {least:e} kg m²)",
                        l.name
                    ),
                );
            }
        }
    }
    for j in &r.joints {
        let Some(lim) = &j.limit else { continue };
        let positional = matches!(j.kind, UrdfJointKind::Revolute | UrdfJointKind::Prismatic);
        if positional && !(lim.lower.is_finite() && lim.upper.is_finite()) {
            put(
                &mut out,
                joint(&j.name),
                UrdfDefectKind::PositionLimit,
                format!(
                    "joint `{}` has position limits {} .. {}",
                    j.name, lim.lower, lim.upper
                ),
            );
        } else if positional && lim.lower > lim.upper {
            put(
                &mut out,
                joint(&j.name),
                UrdfDefectKind::PositionLimit,
                format!(
                    "joint `{}` has its lower limit {} above its upper limit {}",
                    j.name, lim.lower, lim.upper
                ),
            );
        }
        // A zero or negative drive limit is a defect only where a spec
        // uses it (the checker decides); a non-finite one never describes
        // a drive.
        for (what, v) in [("effort", lim.effort), ("velocity", lim.velocity)] {
            if !v.is_finite() {
                put(
                    &mut out,
                    joint(&j.name),
                    UrdfDefectKind::DriveLimit,
                    format!("joint `{}` has {what} limit {v}", j.name),
                );
            }
        }
    }
    // One tree: every joint joins two existing links, no link has two
    // parents, exactly one link has none.
    let known = |n: &str| r.links.iter().any(|l| l.name == n);
    for j in &r.joints {
        for (end, n) in [("parent", &j.parent), ("child", &j.child)] {
            if !known(n) {
                put(
                    &mut out,
                    joint(&j.name),
                    UrdfDefectKind::Tree,
                    format!(
                        "joint `{}` names a {end} link `{n}` that the URDF does not have",
                        j.name
                    ),
                );
            }
        }
    }
    for l in &r.links {
        let parents: Vec<&str> = r
            .joints
            .iter()
            .filter(|j| j.child == l.name)
            .map(|j| j.name.as_str())
            .collect();
        if parents.len() > 1 {
            put(
                &mut out,
                link(&l.name),
                UrdfDefectKind::Tree,
                format!(
                    "link `{}` is the child of several joints: {}",
                    l.name,
                    parents.join(", ")
                ),
            );
        }
    }
    let roots: Vec<&str> = r
        .links
        .iter()
        .filter(|l| !r.joints.iter().any(|j| j.child == l.name))
        .map(|l| l.name.as_str())
        .collect();
    // A joint to a missing link already explains the extra root.
    let dangling = out.iter().any(|d| d.kind == UrdfDefectKind::Tree);
    if roots.len() != 1 && !r.links.is_empty() && !dangling {
        let element = link(
            roots
                .get(1)
                .or(roots.first())
                .copied()
                .unwrap_or(&r.links[0].name),
        );
        out.push(UrdfDefect {
            element,
            kind: UrdfDefectKind::Tree,
            message: if roots.is_empty() {
                "no link is the root: the joints form a cycle".to_string()
            } else {
                format!(
                    "the URDF has {} roots ({}); a robot has one",
                    roots.len(),
                    roots.join(", ")
                )
            },
        });
    }
    // With one root and no other tree defect, every link must hang from
    // it: links that do not are joined in a cycle among themselves.
    if roots.len() == 1 && !out.iter().any(|d| d.kind == UrdfDefectKind::Tree) {
        let mut reached = vec![roots[0]];
        let mut at = 0;
        while at < reached.len() {
            let parent = reached[at];
            reached.extend(
                r.joints
                    .iter()
                    .filter(|j| j.parent == parent)
                    .map(|j| j.child.as_str()),
            );
            at += 1;
        }
        let cut: Vec<&str> = r
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !reached.contains(n))
            .collect();
        if let Some(first) = cut.first() {
            out.push(UrdfDefect {
                element: link(first),
                kind: UrdfDefectKind::Tree,
                message: format!(
                    "links {} do not hang from the root `{}`: their joints form a cycle",
                    cut.iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    roots[0]
                ),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
    <visual><geometry><mesh/></geometry></visual>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.5" rpy="0.1 0 0"/>
    <parent link="base"/>
    <child link="tip"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="2" effort="30" velocity="4"/>
    <mimic joint="j0"/>
  </joint>
  <gazebo reference="tip"><sensor name="s" type="imu"/></gazebo>
</robot>"#;

    /// `<collision>` shapes of every kind, with their origins, in document
    /// order; a mesh keeps its file name; a shape without sizes is `Other`.
    #[test]
    fn reads_collision_geometry() {
        let xml = r#"<robot name="c">
  <link name="a">
    <collision><origin xyz="0 0 -0.1" rpy="1.5 0 0"/><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision>
    <collision><geometry><box size="0.1 0.06 0.02"/></geometry></collision>
    <collision><geometry><sphere radius="0.04"/></geometry></collision>
    <collision><geometry><capsule radius="0.02" length="0.1"/></geometry></collision>
    <collision><geometry><mesh filename="package://x/a.stl"/></geometry></collision>
    <collision><geometry><cylinder radius="0.02"/></geometry></collision>
  </link>
  <link name="b"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
</robot>"#;
        let r = parse_urdf(xml).expect("parses");
        let c = &r.links[0].collisions;
        assert_eq!(c.len(), 6);
        assert_eq!(c[0].origin_xyz, [0.0, 0.0, -0.1]);
        assert_eq!(c[0].origin_rpy, [1.5, 0.0, 0.0]);
        assert_eq!(
            c[0].geometry,
            UrdfGeometry::Cylinder {
                radius: 0.03,
                length: 0.2
            }
        );
        assert_eq!(c[1].origin_xyz, [0.0; 3]);
        assert_eq!(
            c[1].geometry,
            UrdfGeometry::Box {
                size: [0.1, 0.06, 0.02]
            }
        );
        assert_eq!(c[2].geometry, UrdfGeometry::Sphere { radius: 0.04 });
        assert_eq!(
            c[3].geometry,
            UrdfGeometry::Capsule {
                radius: 0.02,
                length: 0.1
            }
        );
        assert_eq!(
            c[4].geometry,
            UrdfGeometry::Mesh {
                filename: "package://x/a.stl".into()
            }
        );
        assert!(matches!(&c[5].geometry, UrdfGeometry::Other(w) if w.contains("cylinder")));
        assert!(r.links[1].collisions.is_empty());
    }

    #[test]
    fn reads_small_robot_after_stripping_geometry() {
        let r = parse_urdf(SMALL).expect("small robot parses");
        assert_eq!(r.name, "two");
        assert_eq!(r.links.len(), 2);
        let inertial = r.links[0].inertial.as_ref().expect("base has inertial");
        assert_eq!(inertial.mass, 2.5);
        assert_eq!(inertial.origin_xyz, [0.0, 0.0, 0.1]);
        assert_eq!(inertial.inertia, [0.1, 0.01, 0.0, 0.2, 0.0, 0.3]);
        assert_eq!(r.links[1].inertial, None);
        let j = &r.joints[0];
        assert_eq!(j.kind, UrdfJointKind::Revolute);
        assert_eq!((j.parent.as_str(), j.child.as_str()), ("base", "tip"));
        assert_eq!(j.origin_rpy, [0.1, 0.0, 0.0]);
        assert_eq!(j.axis, [0.0, 1.0, 0.0]);
        assert_eq!(
            j.limit,
            Some(UrdfLimit {
                lower: -1.0,
                upper: 2.0,
                effort: 30.0,
                velocity: 4.0
            })
        );
        assert_eq!(j.mimic.as_deref(), Some("j0"));
        assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
        assert!(r.warnings[0].contains("1 <visual>"), "{:?}", r.warnings);
    }

    #[test]
    fn errors_carry_path_and_message() {
        let e = parse_urdf("<robot><link></robot>").expect_err("malformed");
        let shown = e.to_string();
        assert!(
            shown.starts_with("<string>: URDF is not well-formed XML"),
            "{shown}"
        );
        let e = read_urdf(Path::new("/nonexistent/robot.urdf")).expect_err("missing");
        assert!(
            e.to_string()
                .starts_with("/nonexistent/robot.urdf: cannot read URDF")
        );
    }

    #[test]
    fn reads_the_shipped_robots() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/robots");
        let expect = [
            ("bolt.urdf", 9, 8),
            ("human.urdf", 37, 36),
            ("ur5_robot.urdf", 11, 10),
            ("alexander_v1.lowerBodyOnly.urdf", 23, 22),
        ];
        for (file, links, joints) in expect {
            let r = read_urdf(&dir.join(file)).expect("shipped robot reads");
            assert_eq!((r.links.len(), r.joints.len()), (links, joints), "{file}");
            assert!(r.warnings.is_empty(), "{file}: {:?}", r.warnings);
        }
    }

    #[test]
    fn spherical_joint_is_named() {
        let xml = r#"<robot name="s"><link name="a"/><link name="b"/>
          <joint name="ball" type="spherical"><parent link="a"/><child link="b"/></joint></robot>"#;
        let e = parse_urdf(xml).expect_err("spherical unsupported");
        assert_eq!(
            e,
            UrdfError::UnsupportedJoint {
                path: "<string>".into(),
                joint: "ball".into(),
                kind: "spherical".into()
            }
        );
    }

    fn defects(xml: &str) -> Vec<(UrdfDefectKind, String)> {
        audit(&parse_urdf(xml).expect("reads"))
            .into_iter()
            .map(|d| (d.kind, d.message))
            .collect()
    }

    const TWO: &str = r#"<robot name="r">
      <link name="base"><inertial><mass value="MASS"/><inertia ixx="IXX" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="leg"/>
      <joint name="hip" type="revolute"><parent link="base"/><child link="CHILD"/>
        <limit lower="LOWER" upper="1" effort="EFFORT" velocity="2"/></joint>
    </robot>"#;

    fn two(mass: &str, ixx: &str, child: &str, lower: &str, effort: &str) -> String {
        TWO.replace("MASS", mass)
            .replace("IXX", ixx)
            .replace("CHILD", child)
            .replace("LOWER", lower)
            .replace("EFFORT", effort)
    }

    #[test]
    fn audit_names_each_broken_value() {
        assert!(defects(&two("1", "1", "leg", "-1", "5")).is_empty());
        // A massless frame is no defect.
        assert!(defects(&two("0", "0", "leg", "-1", "5")).is_empty());
        // One broken value each: `(mass, ixx, lower, effort)`, the one
        // defect it gives and a part of its message.
        for ((mass, ixx, lower, effort), kind, needle) in [
            (("-1", "1", "-1", "5"), UrdfDefectKind::Mass, "mass -1"),
            (("nan", "1", "-1", "5"), UrdfDefectKind::Mass, "mass NaN"),
            (
                ("1", "nan", "-1", "5"),
                UrdfDefectKind::Inertia,
                "non-finite",
            ),
            (
                ("1", "-1", "-1", "5"),
                UrdfDefectKind::Inertia,
                "positive semi-definite",
            ),
            (("1", "1", "nan", "5"), UrdfDefectKind::PositionLimit, "NaN"),
            (("1", "1", "2", "5"), UrdfDefectKind::PositionLimit, "above"),
            (
                ("1", "1", "-1", "inf"),
                UrdfDefectKind::DriveLimit,
                "effort limit inf",
            ),
        ] {
            let d = defects(&two(mass, ixx, "leg", lower, effort));
            assert_eq!(d.len(), 1, "{d:?}");
            assert_eq!(d[0].0, kind);
            assert!(d[0].1.contains(needle), "{}", d[0].1);
        }
        // A dangling child: the joint names a link that is not there, and
        // `leg` becomes a second root.
        // A negative effort is the checker's to judge (an error only where
        // the spec uses it).
        assert!(defects(&two("1", "1", "leg", "-1", "-5")).is_empty());
        let d = defects(&two("1", "1", "foot", "-1", "5"));
        assert!(
            d.iter()
                .any(|x| x.0 == UrdfDefectKind::Tree && x.1.contains("`foot`")),
            "{d:?}"
        );
    }

    #[test]
    fn a_cycle_apart_from_the_root_is_a_tree_defect() {
        let xml = r#"<robot name="r"><link name="base"/><link name="a"/><link name="b"/>
          <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
          <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
        let d = defects(xml);
        assert_eq!(d.len(), 1, "{d:?}");
        assert_eq!(d[0].0, UrdfDefectKind::Tree);
        assert!(
            d[0].1.contains("`a`, `b` do not hang from the root `base`"),
            "{}",
            d[0].1
        );
    }

    /// The three conventions of a transmission's reduction, and Drake's
    /// rotor inertia: `G² J` is the armature of a one-joint, one-actuator
    /// transmission only.
    #[test]
    fn transmissions_give_reduction_and_rotor_inertia() {
        let xml = r#"<robot name="t" xmlns:drake="http://drake.mit.edu"><link name="a"/>
          <transmission name="drake"><type>transmission_interface/SimpleTransmission</type>
            <joint name="j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
            <actuator name="m1"><mechanicalReduction>7</mechanicalReduction>
              <drake:gear_ratio value="50"/><drake:rotor_inertia value="3.32e-4"/></actuator>
          </transmission>
          <transmission name="ros"><type>transmission_interface/SimpleTransmission</type>
            <joint name="j2"><mechanicalReduction>9</mechanicalReduction></joint>
            <actuator name="m2"><mechanicalReduction>-40</mechanicalReduction></actuator>
          </transmission>
          <transmission name="under_joint">
            <joint name="j3"><mechanicalReduction>30</mechanicalReduction></joint>
            <actuator name="m3"><drake:rotor_inertia value="1e-4"/></actuator>
          </transmission>
          <transmission name="old" type="pr2_mechanism_model/SimpleTransmission">
            <actuator name="m4"/><joint name="j4"/><mechanicalReduction>20</mechanicalReduction>
          </transmission>
          <transmission name="coupled">
            <joint name="j5"/><joint name="j6"/>
            <actuator name="m5"><drake:rotor_inertia value="1e-4"/></actuator><actuator name="m6"/>
          </transmission>
        </robot>"#;
        let t = parse_urdf(xml).expect("reads").transmissions;
        assert_eq!(t.len(), 5);
        assert_eq!(t[0].joints, ["j1"]);
        assert_eq!(
            t[0].reduction,
            Some((50.0, "drake:gear_ratio under <actuator>"))
        );
        assert!((t[0].armature().expect("simple") - 0.83).abs() < 1e-12);
        assert_eq!(
            t[1].reduction,
            Some((-40.0, "mechanicalReduction under <actuator>"))
        );
        assert_eq!(t[1].armature(), None);
        assert_eq!(
            t[2].reduction,
            Some((30.0, "mechanicalReduction under <joint>"))
        );
        assert!((t[2].armature().expect("simple") - 0.09).abs() < 1e-12);
        assert_eq!(
            t[3].reduction,
            Some((20.0, "mechanicalReduction under <transmission>"))
        );
        assert_eq!((t[4].joints.len(), t[4].actuators), (2, 2));
        assert_eq!(t[4].rotor_inertia, Some(1e-4));
        assert_eq!(t[4].armature(), None);
    }

    #[test]
    fn the_shipped_robots_have_no_defects() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/robots");
        for e in std::fs::read_dir(&dir).expect("robots") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == "urdf") {
                let r = read_urdf(&p).expect("reads");
                assert!(audit(&r).is_empty(), "{}: {:?}", p.display(), audit(&r));
            }
        }
    }
}
