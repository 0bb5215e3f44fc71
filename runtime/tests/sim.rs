//! The simulator: contact neither drifts nor explodes at 1 kHz.

use humanoid_dynamics::{Model, ModelOptions};
use humanoid_runtime::program::model_hash;
use humanoid_runtime::sim::{SimOptions, Simulator, Sole};
use humanoid_runtime::testing::{hold_program, sine_program, tud17_bent_knees};

fn model(path: &str) -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    Model::from_urdf_file(&p, &ModelOptions::default()).expect("model")
}

#[test]
fn dropped_box_comes_to_rest() {
    let m = model("tests/data/box.urdf");
    let mut opts = SimOptions::tud17();
    opts.soles = vec![Sole {
        link: "box".into(),
        center: [0.0, 0.0, -0.05],
        half_length: 0.1,
        half_width: 0.1,
    }];
    let mut sim = Simulator::new(m, &sine_program(&[]), opts).expect("sim");
    // 0.3 m up, tilted 0.4 rad about x and 0.2 about y: lands on a corner.
    let (a, b) = (0.2f64, 0.1f64);
    let q = [
        a.sin() * b.cos(),
        b.sin() * a.cos(),
        -a.sin() * b.sin(),
        a.cos() * b.cos(),
    ];
    sim.set_root([0.0, 0.0, 0.35], q);
    let e0 = sim.energy();
    let mut e_prev = e0;
    let mut rises = 0.0f64;
    for i in 0..3000 {
        sim.step();
        if i % 10 == 0 {
            let e = sim.energy();
            rises = rises.max(e - e_prev);
            e_prev = e;
        }
    }
    let speed = sim.v().norm();
    let heights = sim.contact_heights();
    println!(
        "box after 3 s: |v| = {speed:.2e}, corner heights {heights:?}, energy rise {rises:.2e} J"
    );
    assert!(speed < 1e-3, "still moving: {speed}");
    for h in &heights {
        assert!(h.abs() < 1e-3, "corner at {h}");
    }
    // Resting flat: 0.05 m above ground, upright.
    assert!((sim.root_position()[2] - 0.05).abs() < 1e-3);
    assert!(sim.root_rotation()[(2, 2)] > 1.0 - 1e-6);
    // Energy at rest = m g h of the centre; dissipative on the way.
    assert!((sim.energy() - 9.81 * 0.05).abs() < 2e-3);
    assert!(rises < 1e-3, "energy rose by {rises} J");
}

#[test]
fn standing_robot_does_not_drift() {
    let m = model("../specs/robots/tud17.urdf");
    let program = hold_program(&tud17_bent_knees(), "");
    let mut sim = Simulator::new(m, &program, SimOptions::tud17()).expect("sim");
    // The PD loops deflect under the gravity load (the knee sags by
    // tau / kp = 0.018 rad) within about 2 s; then measure 10 s of standing.
    for _ in 0..2000 {
        sim.step();
    }
    let p0 = sim.root_position();
    let c0 = sim.contact_positions();
    let mut worst = 0.0f64;
    for _ in 0..10_000 {
        sim.step();
        worst = worst.max((sim.root_position() - p0).norm());
    }
    let slide = sim
        .contact_positions()
        .iter()
        .zip(&c0)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    let p1 = sim.root_position();
    println!(
        "standing 10 s: root moved {:.3e} m (max {:.3e} m), z = {:.4} m, |v| = {:.2e}",
        (p1 - p0).norm(),
        worst,
        p1[2],
        sim.v().norm()
    );
    println!("sole corners moved at most {slide:.3e} m");
    assert!(worst < 1e-3, "drifted {worst} m");
    assert!(slide < 1e-5, "feet slid {slide} m");
    assert!(sim.v().norm() < 1e-2);
    let lowest = sim
        .contact_heights()
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert!(lowest.abs() < 1e-3, "sole corner at {lowest}");
}

#[test]
fn perturbation_changes_mass_and_com() {
    let nominal = model("../specs/robots/tud17.urdf");
    let mut m = nominal.clone();
    let p = humanoid_runtime::sim::Perturbation::from_toml(
        "[[link]]\nname = \"torso\"\nmass_scale = 1.5\ncom_offset = [0.0, 0.02, 0.0]\n",
    )
    .expect("toml");
    p.apply(&mut m).expect("apply");
    // Torso 3.6 kg: +1.8 kg.
    assert!((m.total_mass - nominal.total_mass - 1.8).abs() < 1e-9);
    let q = m.neutral::<f64>();
    let c0 = humanoid_dynamics::com::center_of_mass(
        &nominal,
        &mut humanoid_dynamics::Data::new(&nominal),
        &q,
    );
    let c1 = humanoid_dynamics::com::center_of_mass(&m, &mut humanoid_dynamics::Data::new(&m), &q);
    // Lateral CoM: 5.4 kg torso 2 cm to the left of a symmetric robot.
    assert!(c0[1].abs() < 1e-9);
    assert!(
        (c1[1] - 5.4 * 0.02 / m.total_mass).abs() < 1e-9,
        "{}",
        c1[1]
    );
    assert!(p.apply(&mut m.clone()).is_ok());
    let bad = humanoid_runtime::sim::Perturbation::from_toml("[[link]]\nname = \"nope\"\n")
        .expect("toml");
    assert!(bad.apply(&mut m).is_err());
}

#[test]
fn closed_loop_run_reports_a_standing_program() {
    use humanoid_runtime::sim::{RunOptions, run_closed_loop};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/robots/tud17.urdf");
    let urdf = std::fs::read_to_string(path).expect("urdf");
    let program = hold_program(&tud17_bent_knees(), &urdf);
    let mut opts = RunOptions::tud17();
    opts.steps = 1;
    opts.safety.min_ramp_time = 0.1;
    let r = run_closed_loop(&program, &opts).expect("run");
    println!(
        "standing run: {} step(s), distance {:.2e} m, knee max err {:.4} rad",
        r.steps_completed, r.distance, r.joints[3].max_error
    );
    assert_eq!(r.steps_completed, 1);
    assert!(r.fall.is_none() && !r.safe_hold);
    // The root settles back by the PD sag (about 7 mm, see
    // standing_robot_does_not_drift) and does not walk.
    assert!(r.distance.abs() < 1e-2, "{}", r.distance);
    // The PD sag of the knee under load: about tau / kp = 1.8 / 100 rad.
    assert!(r.joints[3].name == "l_knee" && r.joints[3].max_error < 0.03);
    assert_eq!(r.series.joint, "l_knee");
    // 0.5 s at 250 Hz.
    assert!(
        (r.series.t.len() as i64 - 125).abs() <= 1,
        "{}",
        r.series.t.len()
    );
    let peak = r.peak_current.expect("tud17's motors have a current");
    assert!(peak > 0.0 && peak < 3.0, "{peak}");
    // A moving start skips the activation hold: running from t = 0, and
    // the same walk otherwise (the standing program starts at rest).
    opts.moving_start = true;
    let m = run_closed_loop(&program, &opts).expect("run");
    assert_eq!(m.events[0], (0.0, "Activated { ramp: 0.0 }".to_string()));
    assert_eq!(m.events[1], (0.0, "Running".to_string()));
    assert_eq!(m.steps_completed, 1);
    assert!(m.fall.is_none() && !m.safe_hold);
}

/// The simulator's soles are the program's feet (the links its phases name
/// as contacts), not tud17's names.
#[test]
fn soles_come_from_the_program() {
    let p = sine_program(&["a"]);
    let opts = SimOptions::for_program(&p);
    let links: Vec<&str> = opts.soles.iter().map(|s| s.link.as_str()).collect();
    assert_eq!(links, ["l_foot", "r_foot"]);
    assert_eq!(
        (opts.soles[0].half_length, opts.soles[0].half_width),
        humanoid_runtime::sim::DEFAULT_SOLE_HALF_SIZE
    );
    let mut described = p.clone();
    described.feet.push(humanoid_runtime::program::Foot {
        link: "r_foot".into(),
        center: [0.01, 0.0, -0.04],
        size: [0.2, 0.1],
        mu: 0.7,
    });
    let soles = SimOptions::for_program(&described).soles;
    assert_eq!(soles[1].center, [0.01, 0.0, -0.04]);
    assert_eq!((soles[1].half_length, soles[1].half_width), (0.1, 0.05));
    assert_eq!(soles[0], opts.soles[0]);
    let mut none = p.clone();
    none.phases.clear();
    assert_eq!(
        SimOptions::for_program(&none).soles,
        SimOptions::tud17().soles
    );
}

/// The paper's heuristic compensation (Sect. 6.2) on the synthetic tud17
/// walk with a 4 s stride under `examples/data/tilt.toml` (heavier torso,
/// elastic links, backlash): without it the robot tilts toward the swing
/// leg in single support; a 1.5 cm lateral hip shift toward the support
/// foot reduces that tilt by a fifth or more, and both walk every step.
/// (20-step figures in docs/runtime.md.)
#[test]
fn hip_shift_reduces_the_tilt_toward_the_swing_leg() {
    use humanoid_runtime::sim::{Perturbation, RunOptions, run_closed_loop};
    use humanoid_runtime::testing::gait::{WalkParams, tud17_walk};
    use humanoid_runtime::testing::tud17_hip_shift_tasks;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(dir.join("../specs/robots/tud17.urdf")).expect("urdf");
    let tilt = std::fs::read_to_string(dir.join("examples/data/tilt.toml")).expect("tilt");
    let params = WalkParams {
        stride: 4.0,
        ..WalkParams::default()
    };
    let half = 0.5 * params.stride;
    let (a, b) = (params.swing.0 * half, params.swing.1 * half);
    let mut opts = RunOptions::for_program(&tud17_walk(&urdf, &params).expect("walk"));
    opts.steps = 6;
    opts.sim.perturbation = Perturbation::from_toml(&tilt).expect("perturbation");
    // Mean roll over the single-support windows of the left and right steps.
    let mean_roll = |shift: f64| {
        let mut p = tud17_walk(&urdf, &params).expect("walk");
        let keys = [(0.0, 0.0), (a, shift), (b, shift), (half, 0.0)];
        p.compensation.tasks = tud17_hip_shift_tasks(10.0, &keys, params.stride);
        let r = run_closed_loop(&p, &opts).expect("run");
        assert!(r.fall.is_none() && !r.safe_hold, "{:?}", r.fall);
        assert_eq!(r.steps_completed, 6);
        params.mean_single_support_roll(&r.series.t, &r.series.roll)
    };
    let without = mean_roll(0.0);
    let with = mean_roll(0.015);
    // + leans right: toward the swing leg in left support, and mirrored.
    assert!(without[0] > 0.01 && without[1] < -0.01, "{without:?}");
    for side in 0..2 {
        assert!(
            with[side].abs() < 0.8 * without[side].abs() && with[side] * without[side] > 0.0,
            "with {with:?}, without {without:?}"
        );
    }
}

#[test]
fn the_first_stance_foot_starts_flat_whatever_the_torso_pitch() {
    // Hip pitch -0.15 and knee 0.3 without the ankle's -0.15: with an
    // upright root the soles would be pitched by 0.15 rad (their corners
    // 2.4 cm apart in height). The simulator turns the root so that the
    // first phase's stance foot (l_foot) is level: every sole corner of
    // both (symmetric) legs touches the ground.
    let m = model("../specs/robots/tud17.urdf");
    let posture: Vec<(&str, f64)> = tud17_bent_knees()
        .into_iter()
        .map(|(n, q)| {
            if n.ends_with("ankle_y") {
                (n, 0.0)
            } else {
                (n, q)
            }
        })
        .collect();
    let program = hold_program(&posture, "");
    let mut sim = Simulator::new(m, &program, SimOptions::tud17()).expect("sim");
    let h = sim.contact_heights();
    let spread = h.iter().fold(0.0f64, |a, z| a.max(z.abs()));
    assert!(spread < 1e-9, "sole corners at {h:?}");
    // The root is pitched by the 0.15 rad the ankles do not take.
    let q = sim.q();
    let pitch = 2.0 * q[4].atan2(q[6]);
    assert!((pitch.abs() - 0.15).abs() < 1e-9, "root pitch {pitch}");
}

#[test]
fn a_moving_start_keeps_the_stance_foot_still() {
    use humanoid_dynamics::{Data, jacobian, kinematics};
    use humanoid_runtime::testing::gait::{WalkParams, tud17_walk};
    use nalgebra::{DVector, Matrix6xX, Vector3};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(dir.join("../specs/robots/tud17.urdf")).expect("urdf");
    // Start the synthetic walk in the middle of its single support, where
    // the joints move (references shifted in time; the phase before it is
    // dropped so that the stance foot is the single-support one).
    let mut p = tud17_walk(&urdf, &WalkParams::default()).expect("walk");
    let t0 = 0.5 * (p.phases[1].start + p.phases[1].end);
    for j in &mut p.joints {
        for k in &mut j.reference.knots {
            k.t -= t0;
        }
    }
    p.phases.remove(0);
    let m = model("../specs/robots/tud17.urdf");
    let mut sim = Simulator::new(m.clone(), &p, SimOptions::for_program(&p)).expect("sim");
    assert!(sim.start_moving(&p));
    // Joint rates are the references' at t = 0.
    let mut fastest = 0.0f64;
    for j in &p.joints {
        let want = j.reference.eval(0.0).1;
        let id = m.joint_id(&j.name).expect("joint");
        let iv = m.v_index(id).expect("joint v");
        assert!((sim.v()[iv] - want).abs() < 1e-12, "{}", j.name);
        fastest = fastest.max(want.abs());
    }
    assert!(fastest > 1e-2, "the joints move at the start: {fastest}");
    // The stance sole's 6-D velocity is zero.
    let stance = m.link_id(&p.phases[0].contacts[0]).expect("stance link");
    let mut data = Data::new(&m);
    let q: DVector<f64> = sim.q().clone();
    kinematics::forward_kinematics(&m, &mut data, &q);
    let mut jac = Matrix6xX::zeros(m.nv);
    jacobian::frame_jacobian(&m, &data, stance, &Vector3::zeros(), &mut jac);
    let vel = &jac * sim.v();
    assert!(vel.norm() < 1e-10, "stance foot velocity {vel}");
    assert!(sim.v().rows(0, 6).norm() > 1e-3, "the root moves");
}

/// The program `humanoidc compile specs/tud17_half_stride.gait --backend
/// ipopt` writes (`program.bin`, kept in `tests/data`; regenerate it when
/// the spec or the lowering changes): the paper's half stride, 1 s period,
/// 10 cm steps, walks 20 steps on the nominal model.
#[test]
fn the_compiled_tud17_program_walks_twenty_steps() {
    use humanoid_runtime::Program;
    use humanoid_runtime::program::Root;
    use humanoid_runtime::sim::{RunOptions, run_closed_loop};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(dir.join("../specs/robots/tud17.urdf")).expect("urdf");
    let hash = model_hash(urdf.as_bytes(), Root::Floating.options());
    let program = Program::load(&dir.join("tests/data/tud17_compiled.program.bin"), &hash)
        .expect("the compiled program loads for this URDF");
    assert_eq!(program.urdf, urdf, "the program embeds its URDF");
    // The spec's held waist and shoulders are welded, not driven.
    let held: Vec<&str> = program.held.iter().map(|h| h.name.as_str()).collect();
    assert_eq!(
        held,
        [
            "waist_z",
            "l_shoulder_y",
            "l_shoulder_x",
            "r_shoulder_y",
            "r_shoulder_x"
        ]
    );
    assert_eq!(program.joints.len(), 12);
    assert!((program.stride_period - 2.0).abs() < 1e-6);
    let mut opts = RunOptions::for_program(&program);
    opts.steps = 20;
    let r = run_closed_loop(&program, &opts).expect("run");
    let knee = r.joints.iter().find(|j| j.name == "l_knee").expect("knee");
    println!(
        "compiled tud17: {} steps, {:.3} m, knee max {:.4} RMS {:.4} rad, RMS roll {:.4} rad",
        r.steps_completed, r.distance, knee.max_error, knee.rms_error, r.rms_roll
    );
    assert!(
        r.fall.is_none() && !r.safe_hold,
        "{:?} {:?}",
        r.fall,
        r.events
    );
    assert_eq!(r.steps_completed, 20);
    // 20 steps of 10 cm.
    assert!((r.distance - 2.0).abs() < 0.2, "{}", r.distance);
    // The plan carries the rotors' inertia the simulator has (the
    // program's `armature`, from the spec's `rotor_inertia`): the knee
    // follows it to 0.0065 rad RMS (0.013 without).
    assert!(knee.rms_error < 0.01, "{}", knee.rms_error);
    let g = 150.0_f64;
    for j in &program.joints {
        assert!(
            (j.armature - g * g * 1.1e-6).abs() < 1e-12,
            "{}",
            j.armature
        );
    }
    // The simulator's friction is the spec's mu_t of the soles.
    assert!(program.feet.iter().all(|f| f.mu == 0.6));
    assert_eq!(opts.sim.friction, 0.6);
    // Every drive stays below its 3 A limit over the whole run, the start
    // from standing included (the gait initiation ramps the reference in;
    // without it the left knee's PD saturates at 3 A there). A drive held
    // at its limit reads exactly 3 A.
    for j in &r.joints {
        let peak = j.peak_current.expect("a DC motor");
        println!("{}: peak current {peak:.3} A", j.name);
        assert!(peak < 3.0, "{}: {peak} A", j.name);
    }
}

/// Loads the committed fixture `tests/data/{name}_compiled.program.bin`
/// (the output of `humanoidc compile specs/{name}_half_stride.gait`;
/// regenerate it when the spec or the lowering changes) for the URDF
/// `specs/robots/{urdf}`, and walks it 20 half strides of 15 cm from a
/// moving start: no fall, no safe hold, 3 m within 15 cm, less than 10 cm of
/// lateral drift and the knee `knee` tracked to 0.01 rad RMS. From
/// standing, time-indexed PD has no step-to-step balance feedback to build
/// up the momentum these gaits start with (docs/runtime.md). Returns the
/// program.
fn walks_twenty_from_a_moving_start(
    name: &str,
    urdf: &str,
    knee: &str,
) -> humanoid_runtime::Program {
    use humanoid_runtime::Program;
    use humanoid_runtime::program::Root;
    use humanoid_runtime::sim::{RunOptions, run_closed_loop};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(dir.join("../specs/robots").join(urdf)).expect("urdf");
    let hash = model_hash(text.as_bytes(), Root::Floating.options());
    let program = Program::load(
        &dir.join(format!("tests/data/{name}_compiled.program.bin")),
        &hash,
    )
    .expect("the compiled program loads for this URDF");
    let mut opts = RunOptions::for_program(&program);
    opts.steps = 20;
    opts.moving_start = true;
    let r = run_closed_loop(&program, &opts).expect("run");
    let k = r.joints.iter().find(|j| j.name == knee).expect("knee");
    println!(
        "compiled {name}: {} steps, {:.3} m (lateral {:.3} m), knee max {:.4} RMS {:.4} rad, RMS roll {:.4} rad",
        r.steps_completed, r.distance, r.lateral, k.max_error, k.rms_error, r.rms_roll
    );
    assert_eq!(r.shortfall(), None);
    assert!((r.distance - 3.0).abs() < 0.15, "{}", r.distance);
    assert!(r.lateral.abs() < 0.1, "{}", r.lateral);
    assert!(k.rms_error < 0.01, "{}", k.rms_error);
    program
}

/// Talos's 12 leg joints, the rest welded, 1 kHz PD, ideal torque sources
/// with the spec's armature.
#[test]
fn the_compiled_talos_program_walks_twenty_steps_from_a_moving_start() {
    let program =
        walks_twenty_from_a_moving_start("talos", "talos_reduced.urdf", "leg_left_4_joint");
    assert_eq!(program.joints.len(), 12);
    assert_eq!(program.held.len(), 20);
}

/// The 49 kg Alexander lower body, 1 kHz PD, ideal torque sources with the
/// spec's armature.
#[test]
fn the_compiled_alexander_program_walks_twenty_steps_from_a_moving_start() {
    let program =
        walks_twenty_from_a_moving_start("alexander", "alexander_lower_body.urdf", "LEFT_KNEE_Y");
    assert_eq!(program.joints.len(), 12);
    assert!(program.joints.iter().all(|j| j.armature == 0.05));
}

/// A program holding the planar five-link walker (RABBIT parameters, point
/// feet) with its legs spread by `spread` rad each way, ideal torque
/// sources at 100 N m, kp 400 N m/rad, kd 20 N m s/rad.
fn five_link_stance(spread: f64) -> humanoid_runtime::Program {
    use humanoid_runtime::program::{Foot, PdGains, Root};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let urdf =
        std::fs::read_to_string(dir.join("../specs/robots/five_link_walker.urdf")).expect("urdf");
    let posture = [
        ("l_hip", spread),
        ("l_knee", 0.0),
        ("r_hip", -spread),
        ("r_knee", 0.0),
    ];
    let mut p = hold_program(&posture, &urdf);
    p.robot = "five_link_walker".into();
    p.root = Root::Planar;
    p.model_hash = model_hash(urdf.as_bytes(), Root::Planar.options());
    for j in &mut p.joints {
        j.motor = None;
        j.armature = 0.0;
        j.limits.tau_max = 100.0;
        j.gains = PdGains {
            kp: 400.0,
            kd: 20.0,
        };
    }
    p.feet = ["l_foot", "r_foot"]
        .map(|l| Foot {
            link: l.into(),
            center: [0.0; 3],
            size: [0.0; 2],
            mu: 0.8,
        })
        .to_vec();
    p
}

/// The planar walker stands on its two point feet: dropped 2 cm, it comes
/// to rest with both feet on the ground, its torso upright (a point foot
/// does not level the root: it starts upright), its hips above the middle
/// of its feet, and its motion in the sagittal plane (the root's y stays
/// 0).
#[test]
fn a_planar_walker_comes_to_rest_on_its_point_feet() {
    let p = five_link_stance(0.2);
    let m = p.robot_model().expect("model");
    assert_eq!(m.root, humanoid_dynamics::RootJoint::Planar);
    let mut sim = Simulator::new(m, &p, SimOptions::for_program(&p)).expect("sim");
    // Two point feet: one contact point each.
    assert_eq!(sim.contact_heights().len(), 2);
    let z0 = sim.root_position()[2];
    sim.set_root([0.0, 0.0, z0 + 0.02], [0.0, 0.0, 0.0, 1.0]);
    for _ in 0..3000 {
        sim.step();
    }
    let heights = sim.contact_heights();
    let r = sim.root_rotation();
    println!(
        "planar walker after 3 s: |v| = {:.2e}, feet at {heights:?}, root {:?}, pitch {:.4} rad",
        sim.v().norm(),
        sim.root_position(),
        r[(0, 2)].atan2(r[(0, 0)])
    );
    assert!(sim.v().norm() < 1e-3, "still moving: {}", sim.v().norm());
    for h in &heights {
        assert!(h.abs() < 1e-3, "foot at {h}");
    }
    assert_eq!(sim.root_position()[1], 0.0);
    // Symmetric stance: the torso stays upright and the hips above the
    // middle of the feet.
    assert!(r[(0, 2)].atan2(r[(0, 0)]).abs() < 0.02);
    assert!(sim.root_position()[0].abs() < 0.01);
    // The IMU sees a pure pitch.
    use humanoid_runtime::hardware::Hardware;
    let imu = sim.read_imu().expect("imu");
    assert_eq!([imu.orientation[1], imu.orientation[3]], [0.0, 0.0]);
    assert_eq!(
        [imu.angular_velocity[0], imu.angular_velocity[2]],
        [0.0, 0.0]
    );
}

/// A moving start of a planar program keeps the stance (point) foot still
/// in the sagittal plane, its x and z velocity zero, the root translating
/// without turning.
#[test]
fn a_planar_moving_start_keeps_the_stance_foot_still() {
    use humanoid_runtime::program::Knot;
    let mut p = five_link_stance(0.2);
    // The stance (first phase: l_foot) leg swings forward at 0.5 rad/s.
    let hip = p.joint_index("l_hip").expect("hip");
    // Knots at -0.5 s and 0.5 s: t = 0 inside the spline, where it moves.
    for k in &mut p.joints[hip].reference.knots {
        k.t -= 0.5;
        *k = Knot {
            dq: 0.5,
            q: 0.2 + 0.5 * k.t,
            ..*k
        };
    }
    let m = p.robot_model().expect("model");
    let mut sim = Simulator::new(m.clone(), &p, SimOptions::for_program(&p)).expect("sim");
    assert!(sim.start_moving(&p));
    let stance = m.link_id("l_foot").expect("stance link");
    let mut data = humanoid_dynamics::Data::new(&m);
    let q: nalgebra::DVector<f64> = sim.q().clone();
    humanoid_dynamics::kinematics::forward_kinematics(&m, &mut data, &q);
    let mut jac = nalgebra::Matrix6xX::zeros(m.nv);
    humanoid_dynamics::jacobian::frame_jacobian(
        &m,
        &data,
        stance,
        &nalgebra::Vector3::zeros(),
        &mut jac,
    );
    let vel = &jac * sim.v();
    // Linear x and z of the stance foot (y is out of the plane).
    for r in [0, 1, 2] {
        assert!(vel[r].abs() < 1e-10, "stance foot velocity {vel}");
    }
    assert_eq!(sim.v()[2], 0.0, "the root does not turn");
    let iv = m.joint_id("l_hip").and_then(|j| m.v_index(j)).expect("hip");
    assert_eq!(sim.v()[iv], 0.5);
    assert!(sim.v().rows(0, 2).norm() > 1e-2, "the root moves");
}

/// A fixed base stays where its URDF puts it: the root does not move and
/// the joints hold their posture under the PD loops.
#[test]
fn a_fixed_base_holds_its_posture() {
    use humanoid_runtime::program::Root;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(dir.join("../specs/robots/tud17.urdf")).expect("urdf");
    let mut p = hold_program(&tud17_bent_knees(), &urdf);
    p.root = Root::Fixed;
    p.model_hash = model_hash(urdf.as_bytes(), Root::Fixed.options());
    let m = p.robot_model().expect("model");
    assert_eq!(m.nv, m.moving_joint_names().len());
    // Without soles: the base hangs in the air.
    let mut opts = SimOptions::tud17();
    opts.soles.clear();
    let mut sim = Simulator::new(m, &p, opts).expect("sim");
    for _ in 0..2000 {
        sim.step();
    }
    assert_eq!(sim.root_position(), nalgebra::Vector3::zeros());
    assert_eq!(sim.root_rotation(), nalgebra::Matrix3::identity());
    for (name, q) in tud17_bent_knees() {
        let e = (sim.joint_position(name).expect("joint") - q).abs();
        // The legs hang: at most the PD sag of a lower leg's weight.
        assert!(e < 0.02, "{name} off by {e} rad");
    }
}

/// One step of `p` in closed loop with its own run options and a 0.1 s
/// ramp, which neither falls nor holds safe.
fn one_step_standing(p: &humanoid_runtime::Program) -> humanoid_runtime::sim::RunReport {
    let mut opts = humanoid_runtime::sim::RunOptions::for_program(p);
    opts.steps = 1;
    opts.safety.min_ramp_time = 0.1;
    let r = humanoid_runtime::sim::run_closed_loop(p, &opts).expect("run");
    assert!(
        r.fall.is_none() && !r.safe_hold,
        "{:?} {:?}",
        r.fall,
        r.events
    );
    r
}

/// A planar program runs in closed loop on the model it embeds: the
/// five-link walker standing on both point feet for one step, neither
/// falling nor moving off, its ideal torque sources without a current.
#[test]
fn a_planar_program_runs_in_closed_loop() {
    let p = five_link_stance(0.2);
    let r = one_step_standing(&p);
    assert_eq!(r.steps_completed, 1);
    assert!(
        r.distance.abs() < 1e-3 && r.lateral == 0.0,
        "{}",
        r.distance
    );
    assert_eq!(r.peak_current, None);
    for j in &r.joints {
        assert_eq!(j.peak_current, None);
        // Standing: the hips carry the legs' share of the torso (a few
        // N m), far from the 100 N m bound.
        assert!(j.peak_torque > 0.0 && j.peak_torque < 100.0, "{j:?}");
    }
}

/// Held joints are welded into their parent body in the model the walker
/// and the simulator use: tud17 standing with its waist and shoulders held
/// (the arms at 0.3 rad) has no drives and no coordinates for them, the
/// same mass, and so no fault events on them.
#[test]
fn held_joints_are_welded() {
    use humanoid_runtime::program::HeldJoint;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(dir.join("../specs/robots/tud17.urdf")).expect("urdf");
    let mut p = hold_program(&tud17_bent_knees(), &urdf);
    let held = [
        "waist_z",
        "l_shoulder_y",
        "l_shoulder_x",
        "r_shoulder_y",
        "r_shoulder_x",
    ];
    p.joints.retain(|j| !held.contains(&j.name.as_str()));
    p.held = held
        .iter()
        .map(|n| HeldJoint {
            name: (*n).into(),
            value: if n.ends_with("_x") { 0.3 } else { 0.0 },
        })
        .collect();
    p.validate().expect("valid");
    let m = p.robot_model().expect("model");
    let free = Model::from_urdf(
        &humanoid_dynamics::urdf::parse_urdf(&urdf).expect("urdf"),
        &ModelOptions::default(),
    )
    .expect("model");
    assert_eq!(free.nv - m.nv, held.len());
    for n in held {
        let id = m.joint_id(n).expect("joint");
        assert_eq!(m.v_index(id), None, "{n} has no coordinate");
    }
    // Same mass, and the held arms' angle is in the link placement.
    assert!((m.total_mass - free.total_mass).abs() < 1e-12);
    let sim = Simulator::new(m.clone(), &p, SimOptions::for_program(&p)).expect("sim");
    use humanoid_runtime::hardware::Hardware;
    let names = sim.joint_names();
    assert_eq!(names.len(), 12);
    assert!(held.iter().all(|h| !names.iter().any(|n| n == h)));
    let r = one_step_standing(&p);
    // Activation and running only: no fault on any joint.
    assert_eq!(r.events.len(), 2, "{:?}", r.events);
    assert_eq!(r.joints.len(), 12);
    // A program driving a joint it also holds is refused.
    let mut both = p.clone();
    both.held.push(HeldJoint {
        name: "l_knee".into(),
        value: 0.3,
    });
    assert!(both.validate().is_err());
}
