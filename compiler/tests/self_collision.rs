//! `self_collision`, on by default for robots with a lateral dimension:
//! the leg capsules the models give (tud17, Bolt), the rows against an
//! independent computation, the default rule and its opt-out, and a solve
//! whose 1 kHz verification keeps the legs and soles apart.

use std::path::Path;

use humanoid_dynamics::Data;
use humanoidc::constraint::ConstraintKind;
use humanoidc::constraint::self_collision::{
    DEFAULT_CLEARANCE, leg_capsules, legs, segment_distance,
};
use humanoidc::diagnostic::Code;
use humanoidc::ir::Problem;
use humanoidc::lower::RobotModel;
use nalgebra::{DVector, Vector3};

mod common;

fn checked(name: &str) -> Problem {
    let out = humanoidc::check::check_file(&common::spec_path(name));
    assert!(
        out.diagnostics.iter().all(|d| !d.is_error()),
        "{:?}",
        out.diagnostics
    );
    out.ir.expect("checks")
}

/// The capsules' links and radii: `√(aᵀ I_c a / m)` from the URDF's
/// inertias (tud17: thigh 0.000381796 kg m² about its axis over 0.505975 kg).
#[test]
fn leg_capsules_follow_the_urdf() {
    let r = RobotModel::from_ir(&checked("tud17_half_stride.gait")).expect("model");
    let names = |l: &[humanoid_dynamics::LinkId]| -> Vec<String> {
        l.iter().map(|x| r.model.links[x.0].name.clone()).collect()
    };
    let leg = legs(&r);
    assert_eq!(
        names(&leg[0]),
        [
            "l_hip_x_link",
            "l_hip_z_link",
            "l_thigh",
            "l_shank",
            "l_ankle_link",
            "l_foot",
            "l_sole"
        ]
    );
    let caps = leg_capsules(&r);
    // l_hip_x_link and l_hip_z_link share their origin: no capsule there.
    let got: Vec<(String, f64, f64)> = caps[0]
        .iter()
        .map(|c| {
            (
                r.model.links[c.link.0].name.clone(),
                Vector3::from(c.b).norm(),
                c.r,
            )
        })
        .collect();
    let want = [
        ("l_hip_z_link", 0.045, (0.000333021_f64 / 0.4).sqrt()),
        ("l_thigh", 0.15, (0.000381796_f64 / 0.505975).sqrt()),
        ("l_shank", 0.15, (0.000381796_f64 / 0.505975).sqrt()),
        ("l_ankle_link", 0.025, (0.000328438_f64 / 0.4).sqrt()),
        ("l_foot", 0.04, (0.000672211_f64 / 0.28328).sqrt()),
    ];
    assert_eq!(got.len(), want.len(), "{got:?}");
    for ((n, len, rad), (wn, wl, wr)) in got.iter().zip(want) {
        assert_eq!(n, wn);
        assert!((len - wl).abs() < 1e-12, "{n}: {len}");
        assert!((rad - wr).abs() < 1e-9, "{n}: {rad} against {wr}");
    }
    // 2.75 cm for the thigh, 4.9 cm for the foot.
    assert!((caps[0][1].r - 0.02747).abs() < 1e-4);
    assert!((caps[0][4].r - 0.04871).abs() < 1e-4);

    // Bolt: shoulder, thigh and shank on each leg; the thigh's segment
    // (0, 3.74 cm, −20 cm) is not along a principal axis.
    let b = RobotModel::from_ir(&checked("bolt_half_stride.gait")).expect("model");
    let caps = leg_capsules(&b);
    let links: Vec<&str> = caps[1]
        .iter()
        .map(|c| b.model.links[c.link.0].name.as_str())
        .collect();
    assert_eq!(links, ["FR_SHOULDER", "FR_UPPER_LEG", "FR_LOWER_LEG"]);
    let a = Vector3::<f64>::new(0.0, -0.0374, -0.2).normalize();
    let i = nalgebra::Matrix3::<f64>::new(
        0.00041107, 0.0, -9e-08, 0.0, 0.00041193, 4.671e-05, -9e-08, 4.671e-05, 3.024e-05,
    );
    let want = (a.dot(&(i * a)) / 0.14853845).sqrt();
    assert!(
        (caps[1][1].r - want).abs() < 1e-9,
        "{} {want}",
        caps[1][1].r
    );
}

/// With `<collision>` primitives on the legs (`tests/cases/robots/mini_collision.urdf`),
/// each link carries the capsules fitted to them; a link with a mesh falls
/// back to its link-frame capsule from the inertia, and the note names it;
/// the last link without geometry carries none.
#[test]
fn leg_capsules_fit_the_urdf_collision_geometry() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/cases/ok/mini.gait");
    let text = std::fs::read_to_string(&path)
        .expect("spec")
        .replace("../robots/mini.urdf", "../robots/mini_collision.urdf");
    assert!(text.contains("mini_collision.urdf"));
    let out = humanoidc::check::check_source(&path, text);
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    let r = RobotModel::from_ir(&out.ir.expect("checks")).expect("model");
    let caps = leg_capsules(&r);
    // (link, segment start, segment end, radius) per capsule.
    type Fit<'a> = (&'a str, [f64; 3], [f64; 3], f64);
    let got: Vec<Vec<Fit>> = caps
        .iter()
        .map(|leg| {
            leg.iter()
                .map(|c| (r.model.links[c.link.0].name.as_str(), c.a, c.b, c.r))
                .collect()
        })
        .collect();
    let h = std::f64::consts::FRAC_PI_2;
    let want: [&[Fit]; 2] = [
        &[
            // Cylinder r 3 cm, 20 cm long, centred 10 cm down.
            ("l_thigh", [0.0, 0.0, -0.2], [0.0, 0.0, 0.0], 0.03),
            // Capsule r 2.5 cm, 15 cm between the caps' centres.
            ("l_shank", [0.0, 0.0, -0.175], [0.0, 0.0, -0.025], 0.025),
            // Box 10 x 6 x 2 cm: along x, radius the half diagonal of 6 x 2 cm.
            (
                "l_foot",
                [-0.05, 0.0, -0.01],
                [0.05, 0.0, -0.01],
                0.01 * 10f64.sqrt(),
            ),
        ],
        &[
            // A mesh: the link-frame capsule to the knee, r = √(0.01 / 1).
            ("r_thigh", [0.0; 3], [0.0, 0.0, -0.2], 0.1),
            // Cylinder turned by 90° about x: its axis along −y.
            (
                "r_shank",
                [0.0, 0.05 * h.sin(), -0.1 - 0.05 * h.cos()],
                [0.0, -0.05 * h.sin(), -0.1 + 0.05 * h.cos()],
                0.02,
            ),
            ("r_shank", [0.0, 0.0, -0.2], [0.0, 0.0, -0.2], 0.04),
        ],
    ];
    for (leg, want) in got.iter().zip(want) {
        assert_eq!(leg.len(), want.len(), "{got:?}");
        for ((n, a, b, rad), (wn, wa, wb, wr)) in leg.iter().zip(want) {
            assert_eq!(n, wn);
            let close =
                |x: &[f64; 3], y: &[f64; 3]| x.iter().zip(y).all(|(p, q)| (p - q).abs() < 1e-12);
            assert!(close(a, wa) && close(b, wb), "{n}: {a:?} {b:?}");
            assert!((rad - wr).abs() < 1e-12, "{n}: {rad} against {wr}");
        }
    }
    let note = humanoidc::constraint::self_collision::capsule_note(&r).expect("a note");
    assert_eq!(
        note,
        "capsules fitted to the URDF's collision primitives on `l_thigh`, `l_shank`, `l_foot`, `r_shank`; \
         collision meshes (not fitted) on `r_thigh`: these links carry the capsule from their inertia"
    );
    // tud17's URDF has no collision geometry: no note, its capsules as before.
    let t = RobotModel::from_ir(&checked("tud17_half_stride.gait")).expect("model");
    assert_eq!(
        humanoidc::constraint::self_collision::capsule_note(&t),
        None
    );
}

/// The rows at the guess: the leg rows are the capsule distances (the
/// thigh pair against the segments' distance recomputed from the link
/// poses), the sole row the lateral gap of the 9 cm soles.
#[test]
fn rows_are_the_distances() {
    let p = common::tud17(Some(4));
    let (nlp, x, g) = common::rows_at_guess(&p);
    let r = &nlp.robot;
    let mut data = Data::<f64>::new(&r.model);
    let caps = leg_capsules(r);
    let legs = common::node_blocks(&nlp, "legs.legs[");
    let soles = common::node_blocks(&nlp, "legs.soles[left][");
    assert_eq!(legs.len(), 8);
    assert_eq!(soles.len(), 8);
    // Pair (i, j) of the two legs is row i n_right + j: the thighs are 1, 1.
    let thigh = caps[1].len() + 1;
    for (b, s) in legs.iter().zip(&soles) {
        assert_eq!(b.rows, 25);
        let st = nlp.node_start(b.phase, b.k);
        let q = DVector::from_column_slice(&x[st..st + r.nq]);
        r.kinematics(&mut data, &q);
        let seg = |c: &humanoidc::constraint::self_collision::Capsule| {
            let x = &data.link_pose[c.link.0];
            (
                x.rot * Vector3::from(c.a) + x.trans,
                x.rot * Vector3::from(c.b) + x.trans,
            )
        };
        let (l, rr) = (seg(&caps[0][1]), seg(&caps[1][1]));
        let d = segment_distance(&l.0, &l.1, &rr.0, &rr.1, 0.0) - caps[0][1].r - caps[1][1].r;
        assert!(
            (g[b.row + thigh] - d).abs() < 1e-5,
            "{}: {} {d}",
            b.name,
            g[b.row + thigh]
        );
        // The soles: centres' lateral distance less two half widths when
        // the feet are level and face the heading.
        let (pl, rl) = r.foot_pose(&data, 0);
        let (pr, _) = r.foot_pose(&data, 1);
        let yaw = r.base_rpy(&q)[2];
        let lateral = (pl[1] - pr[1]) * yaw.cos() - (pl[0] - pr[0]) * yaw.sin();
        let level = (rl.column(0).dot(&Vector3::new(-yaw.sin(), yaw.cos(), 0.0))).abs() < 1e-6;
        // The smoothed |u| adds at most 1 mm times the half length and width.
        if level {
            let d = lateral - 0.09 - g[s.row];
            assert!(
                (0.0..=2.0 * (0.08 + 0.045) * 1e-3).contains(&d),
                "{}: {d}",
                s.name
            );
        }
        assert!(g[s.row] <= lateral - 0.09 + 1e-12);
    }
}

/// Default on for 3-D robots, off for the planar five-link walker;
/// `self_collision off` warns (W0009) and writes no rows.
#[test]
fn on_by_default_for_a_lateral_dimension() {
    let find = |p: &Problem| {
        p.constraints.iter().find_map(|c| match &c.kind {
            ConstraintKind::SelfCollision(s) => Some(s.clone()),
            _ => None,
        })
    };
    for name in ["bolt_half_stride.gait", "talos_half_stride.gait"] {
        let s = find(&checked(name)).expect(name);
        assert!(s.on && s.clearance == DEFAULT_CLEARANCE, "{name}");
        assert_eq!(s.pairs.len(), 1, "{name}");
    }
    // tud17 names it, with 1 cm, and gets no default beside it.
    let p = checked("tud17_half_stride.gait");
    let named: Vec<&str> = p
        .constraints
        .iter()
        .filter(|c| matches!(c.kind, ConstraintKind::SelfCollision(_)))
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(named, ["legs"]);
    let s = find(&p).expect("tud17");
    assert!(s.on && s.clearance == 0.01 && s.pairs.len() == 1);
    assert!(find(&checked("five_link_walker.gait")).is_none());

    let text = std::fs::read_to_string(common::spec_path("bolt_half_stride.gait")).expect("spec")
        + "\nconstraint loose {\n    phases all\n    self_collision off\n}\n";
    let out = humanoidc::check::check_source(&common::spec_path("bolt_half_stride.gait"), text);
    let w: Vec<Code> = out.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(w, [Code::SelfCollisionOff]);
    let p = out.ir.expect("checks");
    assert!(!find(&p).expect("named").on);
    let nlp = humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers");
    assert!(
        nlp.block_list()
            .iter()
            .all(|b| !b.name.starts_with("loose."))
    );
}

/// A solve of Bolt on its spec's grid: Optimal, and at every 1 kHz sample
/// the legs keep the clearance (to 1 mm between the nodes) and the feet
/// the sole gap.
#[cfg(feature = "ipopt")]
#[test]
fn a_solved_bolt_keeps_its_legs_apart() {
    use humanoidc::solve::GaitStatus;
    use humanoidc::solve::run::{SolveOptions, solve_problem};
    let mut p = checked("bolt_half_stride.gait");
    p.discretization.mesh_tolerance = None;
    let solved = solve_problem(&p, None, &SolveOptions::default()).expect("solves");
    assert_eq!(solved.gait.status, GaitStatus::Optimal);
    let v = common::verify_solved(&solved);
    assert_eq!(v.clearances.len(), 2, "{:?}", v.clearances);
    for c in &v.clearances {
        println!(
            "{}: least {:.4} m ({} at {:.3} s), bound {}",
            c.what, c.min, c.at, c.t, c.bound
        );
        assert!(c.min >= c.bound - 1e-3, "{c:?}");
    }
}
