//! Lenient URDF description reader.
//!
//! The reader turns a URDF document into a plain description ([`UrdfRobot`])
//! that keeps exactly what dynamics and name checking need: links with their
//! inertial parameters, joints with kind, parent, child, origin, axis, limits
//! and mimic tag. It does not check the kinematic tree (that is
//! [`crate::model::Model`]'s job) so that a name checker can still work on a
//! broken robot.
//!
//! Parsing is delegated to `urdf-rs`. Real URDFs often carry elements that
//! `urdf-rs` rejects although they do not matter for dynamics (meshes given in
//! unexpected forms, materials without colours, `<gazebo>`, `<sensor>`,
//! `<transmission>` blocks). When the first parse fails, those elements are
//! cut out of the text (located with `roxmltree`) and the parse is retried; a
//! warning records what was dropped.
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

    let links = robot
        .links
        .iter()
        .map(|l| UrdfLink {
            name: l.name.clone(),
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
    /// An effort or velocity limit that is negative, infinite or not a
    /// number.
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
        if positional && (lim.lower.is_nan() || lim.upper.is_nan()) {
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
        for (what, v) in [("effort", lim.effort), ("velocity", lim.velocity)] {
            if !(v.is_finite() && v >= 0.0) {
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
                ("1", "1", "-1", "-5"),
                UrdfDefectKind::DriveLimit,
                "effort limit -5",
            ),
        ] {
            let d = defects(&two(mass, ixx, "leg", lower, effort));
            assert_eq!(d.len(), 1, "{d:?}");
            assert_eq!(d[0].0, kind);
            assert!(d[0].1.contains(needle), "{}", d[0].1);
        }
        // A dangling child: the joint names a link that is not there, and
        // `leg` becomes a second root.
        let d = defects(&two("1", "1", "foot", "-1", "5"));
        assert!(
            d.iter()
                .any(|x| x.0 == UrdfDefectKind::Tree && x.1.contains("`foot`")),
            "{d:?}"
        );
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
