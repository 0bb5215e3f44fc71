//! Seeded random URDF trees shared by the identity and derivative tests.

use humanoid_dynamics::{Model, ModelOptions, RootJoint};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The model of a random tree of `n` links (seeded by `seed`) on `root`
/// under `gravity`, and the generator, for drawing states after it.
pub fn random_model(
    seed: u64,
    n: usize,
    root: RootJoint,
    gravity: [f64; 3],
) -> (Model, ChaCha8Rng) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let xml = random_urdf(&mut rng, n);
    let robot = humanoid_dynamics::urdf::parse_urdf(&xml).expect("generated URDF parses");
    let opts = ModelOptions {
        root,
        held: Vec::new(),
        gravity,
    };
    let model = Model::from_urdf(&robot, &opts).expect("generated tree is valid");
    (model, rng)
}

/// A random URDF tree of `n` links: random parents, joint kinds
/// (revolute, continuous, prismatic, some fixed), origins, axes and
/// physically consistent inertias (principal moments obeying the triangle
/// inequality, rotated).
pub fn random_urdf(rng: &mut ChaCha8Rng, n: usize) -> String {
    let mut s = String::from("<robot name=\"random\">\n");
    for i in 0..n {
        let m: f64 = rng.random_range(0.3..3.0);
        let (a, b): (f64, f64) = (rng.random_range(0.01..0.1), rng.random_range(0.01..0.1));
        let c = rng.random_range((a - b).abs() + 0.005..a + b);
        let rot = nalgebra::Rotation3::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        );
        let i_c = rot.matrix()
            * nalgebra::Matrix3::from_diagonal(&Vector3::new(a, b, c))
            * rot.matrix().transpose();
        let com: [f64; 3] = core::array::from_fn(|_| rng.random_range(-0.1..0.1));
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/><mass value=\"{m}\"/>\
             <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/></inertial></link>\n",
            com[0],
            com[1],
            com[2],
            i_c[(0, 0)],
            i_c[(0, 1)],
            i_c[(0, 2)],
            i_c[(1, 1)],
            i_c[(1, 2)],
            i_c[(2, 2)]
        );
    }
    for i in 1..n {
        let parent = rng.random_range(0..i);
        let kind = match rng.random_range(0..10) {
            0..=4 => "revolute",
            5 => "continuous",
            6..=7 => "prismatic",
            _ => "fixed",
        };
        let xyz: [f64; 3] = core::array::from_fn(|_| rng.random_range(-0.3..0.3));
        let rpy: [f64; 3] = core::array::from_fn(|_| rng.random_range(-1.5..1.5));
        let axis = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize();
        s += &format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{parent}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"10\"/></joint>\n",
            xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2], axis.x, axis.y, axis.z
        );
    }
    s + "</robot>\n"
}
