//! What differs between two robot descriptions: the message of a program
//! run against a URDF that is not the one it was compiled for.
//!
//! The comparison is physical, on the parsed URDFs: links (by name),
//! joints (by name: type, parent and child, origin, axis), the links'
//! masses, centres of mass and inertias, and the joints' limits. Two texts
//! that differ only in layout, comments or geometry describe the same robot
//! and give no difference.

use humanoid_dynamics::urdf::{UrdfInertial, UrdfLimit, UrdfRobot};

/// Relative tolerance of two numbers that are the same (the URDF's
/// decimal text read twice gives the same bits; this only forgives the
/// last digits of a reformatted file).
const SAME: f64 = 1e-9;

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME * a.abs().max(b.abs()).max(1.0)
}

fn same_all(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| same(*x, *y))
}

fn list(xs: &[&str]) -> String {
    xs.join(", ")
}

/// The lines for the `what` (links or joints) of one robot that the other
/// lacks: `expected`'s missing from `given`, then `given`'s extra.
fn missing_and_extra<'a>(
    out: &mut Vec<String>,
    what: &str,
    expected: impl Iterator<Item = &'a str>,
    given: impl Iterator<Item = &'a str>,
) {
    let (expected, given): (Vec<&str>, Vec<&str>) = (expected.collect(), given.collect());
    let absent = |xs: &[&'a str], from: &[&str]| -> Vec<&'a str> {
        xs.iter().copied().filter(|n| !from.contains(n)).collect()
    };
    let (missing, extra) = (absent(&expected, &given), absent(&given, &expected));
    if !missing.is_empty() {
        out.push(format!("{what} missing: {}", list(&missing)));
    }
    if !extra.is_empty() {
        out.push(format!(
            "{what} not in the program's robot: {}",
            list(&extra)
        ));
    }
}

/// The differences of `given` from `expected` (the robot the program was
/// made for), one readable line each, in the order links, joints, masses
/// and inertias, limits. Empty when both describe the same robot.
pub fn urdf_differences(expected: &UrdfRobot, given: &UrdfRobot) -> Vec<String> {
    let mut out = Vec::new();
    if expected.name != given.name {
        out.push(format!(
            "robot name {:?} instead of {:?}",
            given.name, expected.name
        ));
    }
    missing_and_extra(
        &mut out,
        "links",
        expected.links.iter().map(|l| l.name.as_str()),
        given.links.iter().map(|l| l.name.as_str()),
    );
    missing_and_extra(
        &mut out,
        "joints",
        expected.joints.iter().map(|j| j.name.as_str()),
        given.joints.iter().map(|j| j.name.as_str()),
    );
    for e in &expected.joints {
        let Some(g) = given.joints.iter().find(|g| g.name == e.name) else {
            continue;
        };
        if e.kind != g.kind {
            out.push(format!(
                "joint {}: type {:?} instead of {:?}",
                e.name, g.kind, e.kind
            ));
        }
        if (e.parent.as_str(), e.child.as_str()) != (g.parent.as_str(), g.child.as_str()) {
            out.push(format!(
                "joint {}: connects {} -> {} instead of {} -> {}",
                e.name, g.parent, g.child, e.parent, e.child
            ));
        }
        if !same_all(&e.origin_xyz, &g.origin_xyz) || !same_all(&e.origin_rpy, &g.origin_rpy) {
            out.push(format!(
                "joint {}: origin xyz {:?} rpy {:?} instead of xyz {:?} rpy {:?}",
                e.name, g.origin_xyz, g.origin_rpy, e.origin_xyz, e.origin_rpy
            ));
        }
        if !same_all(&e.axis, &g.axis) {
            out.push(format!(
                "joint {}: axis {:?} instead of {:?}",
                e.name, g.axis, e.axis
            ));
        }
    }
    for e in &expected.links {
        let Some(g) = given.links.iter().find(|g| g.name == e.name) else {
            continue;
        };
        let mass = |i: &Option<UrdfInertial>| i.as_ref().map_or(0.0, |i| i.mass);
        let (me, mg) = (mass(&e.inertial), mass(&g.inertial));
        if !same(me, mg) {
            out.push(format!("link {}: mass {mg} kg instead of {me} kg", e.name));
            continue;
        }
        if let (Some(a), Some(b)) = (&e.inertial, &g.inertial)
            && !(same_all(&a.origin_xyz, &b.origin_xyz)
                && same_all(&a.origin_rpy, &b.origin_rpy)
                && same_all(&a.inertia, &b.inertia))
        {
            out.push(format!(
                "link {}: centre of mass or inertia differs (CoM {:?} instead of {:?})",
                e.name, b.origin_xyz, a.origin_xyz
            ));
        }
    }
    let limit =
        |l: &Option<UrdfLimit>| l.as_ref().map(|l| [l.lower, l.upper, l.effort, l.velocity]);
    for e in &expected.joints {
        let Some(g) = given.joints.iter().find(|g| g.name == e.name) else {
            continue;
        };
        let (le, lg) = (limit(&e.limit), limit(&g.limit));
        let differ = match (le, lg) {
            (Some(a), Some(b)) => !same_all(&a, &b),
            (None, None) => false,
            _ => true,
        };
        if differ {
            let show = |l: Option<[f64; 4]>| {
                l.map_or("none".to_string(), |l| {
                    format!("[{}, {}], effort {}, velocity {}", l[0], l[1], l[2], l[3])
                })
            };
            out.push(format!(
                "joint {}: limits {} instead of {}",
                e.name,
                show(lg),
                show(le)
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use humanoid_dynamics::urdf::parse_urdf;

    const ARM: &str = r#"<robot name="arm">
  <link name="base"><inertial><mass value="2.0"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="upper"><inertial><mass value="1.0"/><origin xyz="0 0 0.2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
</robot>"#;

    fn robot(text: &str) -> UrdfRobot {
        parse_urdf(text).expect("urdf")
    }

    #[test]
    fn the_same_robot_in_another_layout_has_no_difference() {
        let other = ARM.replace("\n  ", "\n\t\t").replace("0.3", "0.30");
        assert_ne!(other, ARM);
        assert!(urdf_differences(&robot(ARM), &robot(&other)).is_empty());
    }

    #[test]
    fn names_the_mass_limit_and_link_that_differ() {
        let heavier = ARM.replace("mass value=\"1.0\"", "mass value=\"1.5\"");
        assert_eq!(
            urdf_differences(&robot(ARM), &robot(&heavier)),
            ["link upper: mass 1.5 kg instead of 1 kg"]
        );
        let limits = ARM.replace("effort=\"10\"", "effort=\"20\"");
        assert_eq!(
            urdf_differences(&robot(ARM), &robot(&limits)),
            [
                "joint shoulder: limits [-1, 1], effort 20, velocity 5 instead of [-1, 1], effort 10, velocity 5"
            ]
        );
        let renamed = ARM.replace("upper", "forearm");
        let d = urdf_differences(&robot(ARM), &robot(&renamed));
        assert!(d.contains(&"links missing: upper".to_string()), "{d:?}");
        assert!(
            d.contains(&"links not in the program's robot: forearm".to_string()),
            "{d:?}"
        );
        assert!(
            d.contains(&"joint shoulder: connects base -> forearm instead of base -> upper".into()),
            "{d:?}"
        );
    }
}
