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
}
