//! MuJoCo as an independent check of the project simulator: each committed
//! flat-foot program is exported (`humanoid_runtime::mjcf`, what
//! `humanoidc export --mjcf` writes), replayed in MuJoCo by
//! `tests/mujoco/replay.py` and walked in the project simulator; both must
//! walk every step and their distances must agree within 10 %.
//!
//! The `mujoco` package lives in the virtual environment that
//! `scripts/mujoco-venv.sh` sets up (`target/mujoco-venv`, or
//! `$MUJOCO_VENV`); `.ci/run` calls it first. Without that environment the
//! test says so and passes, except under `CI`, where it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

use humanoid_dynamics::{Data, Model, ModelOptions, RootJoint};
use humanoid_runtime::Program;
use humanoid_runtime::mjcf::export;
use humanoid_runtime::mjcf::{POINT_FOOT_RADIUS, keyframe};
use humanoid_runtime::program::Foot;
use humanoid_runtime::sim::run::{check_urdf, program_model};
use humanoid_runtime::sim::{RunOptions, run_closed_loop};
use humanoid_runtime::testing::sine_program;
use nalgebra::{DMatrix, DVector, Vector3};

/// A flat-foot program checked: a fixture in `tests/data`, the URDF it was
/// compiled for (relative to the repository), the knee whose tracking is
/// printed, and whether the run starts in the program's motion
/// (`RunOptions::moving_start`) rather than from standing.
struct Case {
    fixture: &'static str,
    urdf: &'static str,
    knee: &'static str,
    moving_start: bool,
}

/// The flat-foot programs checked. Talos and Alexander start in motion:
/// from standing, their time-indexed PD has no step-to-step balance
/// feedback to build up the momentum the gait starts with
/// (docs/runtime.md).
const PROGRAMS: &[Case] = &[
    Case {
        fixture: "tud17_compiled.program.bin",
        urdf: "specs/robots/tud17.urdf",
        knee: "l_knee",
        moving_start: false,
    },
    Case {
        fixture: "talos_compiled.program.bin",
        urdf: "specs/robots/talos_reduced.urdf",
        knee: "leg_left_4_joint",
        moving_start: true,
    },
    Case {
        fixture: "alexander_compiled.program.bin",
        urdf: "specs/robots/alexander_lower_body.urdf",
        knee: "LEFT_KNEE_Y",
        moving_start: true,
    },
];

/// Half strides walked.
const STEPS: usize = 20;

/// Centre of the soles of the exported-model checks (link frame, m): off
/// the link origin, so that the check sees where the export puts a sole.
const SOLE_CENTER: [f64; 3] = [0.03, -0.01, -0.02];

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the runtime crate sits in the repository")
        .to_path_buf()
}

/// The venv's python, or `None` (with the reason printed) outside CI.
fn python() -> Option<PathBuf> {
    let venv = std::env::var_os("MUJOCO_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("target/mujoco-venv"));
    let venv = if venv.is_absolute() {
        venv
    } else {
        repo().join(venv)
    };
    let python = venv.join("bin/python");
    let ok = python.is_file()
        && Command::new(&python)
            .args(["-c", "import mujoco, numpy"])
            .status()
            .is_ok_and(|s| s.success());
    if ok {
        return Some(python);
    }
    let ci = std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0");
    assert!(
        !ci,
        "CI is set but {} cannot import mujoco: run scripts/mujoco-venv.sh first",
        python.display()
    );
    println!(
        "skipped: no MuJoCo environment at {} (run scripts/mujoco-venv.sh; CI requires it)",
        venv.display()
    );
    None
}

#[test]
fn flat_foot_programs_walk_in_mujoco_as_in_the_project_simulator() {
    let Some(python) = python() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("humanoid-mujoco-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    println!("files in {} (removed when the test passes)", dir.display());
    for case in PROGRAMS {
        let (fixture, urdf_path) = (case.fixture, case.urdf);
        let name = fixture.split('_').next().unwrap_or(fixture);
        let program = Program::load_embedded(&repo().join("runtime/tests/data").join(fixture))
            .expect("the program loads");
        let urdf = std::fs::read_to_string(repo().join(urdf_path)).expect("urdf");
        check_urdf(&program, &urdf).expect("the program was compiled for this URDF");
        let model = program_model(&program).expect("model");
        let mut options = RunOptions::for_program(&program);
        options.steps = STEPS;
        options.moving_start = case.moving_start;
        let exported = export(&model, &program, &options).expect("export");
        let replay = exported.replay;
        let xml = dir.join(format!("{name}.xml"));
        std::fs::write(&xml, &exported.mjcf).expect("write mjcf");
        std::fs::write(
            dir.join(format!("{name}.replay.json")),
            serde_json::to_string(&replay).expect("replay json"),
        )
        .expect("write replay");
        let out = dir.join(format!("{name}.mujoco.json"));
        // MuJoCo runs while the project simulator walks.
        let child = Command::new(&python)
            .arg(repo().join("tests/mujoco/replay.py"))
            .arg(&xml)
            .arg("--json")
            .arg(&out)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("start replay.py");
        let ours = run_closed_loop(&program, &options).expect("project simulator run");
        let done = child.wait_with_output().expect("replay.py");
        println!("{name}:\n{}", String::from_utf8_lossy(&done.stdout));
        let text = std::fs::read_to_string(&out).unwrap_or_else(|e| {
            panic!(
                "replay.py wrote no figures ({e}); stderr:\n{}",
                String::from_utf8_lossy(&done.stderr)
            )
        });
        let mj: serde_json::Value = serde_json::from_str(&text).expect("figures");
        let knee = |joints: Vec<(String, f64)>| {
            joints
                .into_iter()
                .find(|(n, _)| n == case.knee)
                .map_or(f64::NAN, |(_, e)| e)
        };
        let mj_knee = knee(
            mj["joints"]
                .as_array()
                .expect("joints")
                .iter()
                .map(|j| {
                    (
                        j["name"].as_str().unwrap_or_default().to_string(),
                        j["rms_error"].as_f64().unwrap_or(f64::NAN),
                    )
                })
                .collect(),
        );
        let our_knee = knee(
            ours.joints
                .iter()
                .map(|j| (j.name.clone(), j.rms_error))
                .collect(),
        );
        let mj_steps = mj["steps_completed"].as_u64().expect("steps") as usize;
        let mj_distance = mj["distance"].as_f64().expect("distance");
        println!(
            "{name}: {} | MuJoCo {mj_steps}/{STEPS} steps, {mj_distance:.3} m, {} RMS {mj_knee:.4} rad | \
             project simulator {}/{STEPS} steps, {:.3} m, {} RMS {our_knee:.4} rad",
            mj["simulator"].as_str().unwrap_or("?"),
            case.knee,
            ours.steps_completed,
            ours.distance,
            case.knee
        );
        assert!(
            ours.fall.is_none() && !ours.safe_hold && ours.steps_completed == STEPS,
            "{name} in the project simulator: {:?} {:?}",
            ours.fall,
            ours.events
        );
        assert!(
            mj["fall"].is_null() && mj_steps == STEPS,
            "{name} in MuJoCo: {mj_steps} steps, fall {}",
            mj["fall"]
        );
        assert!(
            done.status.success(),
            "replay.py exit status {}",
            done.status
        );
        let gap = (mj_distance - ours.distance).abs() / ours.distance.abs();
        assert!(
            gap <= 0.10,
            "{name}: MuJoCo walks {mj_distance:.3} m, the project simulator {:.3} m ({:.1} % apart)",
            ours.distance,
            100.0 * gap
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The exported MJCF is the dynamics model: at a configuration away from
/// the neutral one (root moved and turned, every joint bent), MuJoCo's
/// total mass, joint-space mass matrix (armature included) and link frame
/// origins equal the model's CRBA (with the armature the export gives) and
/// forward kinematics, for a floating, a fixed and a planar root.
/// `M_mj = Tᵀ M T`, `T` taking MuJoCo's world-aligned linear root velocity
/// to the model's root-frame one.
#[test]
fn exported_models_are_the_dynamics_models() {
    let Some(python) = python() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("humanoid-mjcf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    // (URDF, root, foot links, sole size): tud17's 16 x 9 cm soles, the
    // five-link walker's point feet.
    let cases = [
        (
            "specs/robots/tud17.urdf",
            RootJoint::Floating,
            ["l_sole", "r_sole"],
            [0.16, 0.09],
        ),
        (
            "specs/robots/tud17.urdf",
            RootJoint::Fixed,
            ["l_sole", "r_sole"],
            [0.16, 0.09],
        ),
        (
            "specs/robots/five_link_walker.urdf",
            RootJoint::Planar,
            ["l_foot", "r_foot"],
            [0.0, 0.0],
        ),
    ];
    for (urdf, root, feet, size) in cases {
        let mut model = Model::from_urdf_file(
            &repo().join(urdf),
            &ModelOptions {
                root,
                ..ModelOptions::default()
            },
        )
        .expect("model");
        let names: Vec<String> = model
            .moving_joint_names()
            .into_iter()
            .map(String::from)
            .collect();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut program = sine_program(&refs);
        for (phase, foot) in program.phases.iter_mut().zip(feet) {
            phase.contacts = vec![foot.into()];
        }
        program.feet = feet
            .iter()
            .map(|l| Foot {
                link: (*l).into(),
                center: SOLE_CENTER,
                size,
                mu: 0.8,
            })
            .collect();
        let options = RunOptions::for_program(&program);
        let mjcf = export(&model, &program, &options).expect("export").mjcf;
        let xml = dir.join(format!("{}-{root:?}.xml", model.name));
        std::fs::write(&xml, &mjcf).expect("write");
        // The armature the export writes: each program joint's (G² J of
        // the paper motor's drive).
        for n in &names {
            let j = program
                .joints
                .iter()
                .find(|j| &j.name == n)
                .expect("a program joint");
            assert!(j.armature > 0.0);
            assert!(model.set_armature(n, j.armature));
        }
        let mut q: DVector<f64> = model.neutral();
        let nr = model.root_nq();
        for (k, x) in q.iter_mut().enumerate().skip(nr) {
            *x = 0.3 * ((k + 1) as f64).sin();
        }
        match root {
            RootJoint::Floating => {
                q[0] = 0.2;
                q[1] = -0.1;
                q[2] = 0.5;
                let (h, a) = (0.5f64 * 0.4, [0.6f64, -0.3, 0.74]);
                let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                for i in 0..3 {
                    q[3 + i] = h.sin() * a[i] / n;
                }
                q[6] = h.cos();
            }
            RootJoint::Planar => {
                q[0] = 0.2;
                q[1] = 0.7;
                q[2] = 0.3;
            }
            RootJoint::Fixed => {}
        }
        let v = DVector::zeros(model.nv);
        let state = keyframe(&model, q.as_slice(), v.as_slice());
        let qpos = serde_json::to_string(&state.qpos).expect("qpos");
        let out = Command::new(&python)
            .arg(repo().join("tests/mujoco/model_check.py"))
            .arg(&xml)
            .arg(&qpos)
            .output()
            .expect("model_check.py");
        assert!(
            out.status.success(),
            "model_check.py on {}: {}",
            xml.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let mj: serde_json::Value = serde_json::from_slice(&out.stdout).expect("figures");
        let mut data = Data::new(&model);
        humanoid_dynamics::crba::crba(&model, &mut data, &q);
        let mut t = DMatrix::<f64>::identity(model.nv, model.nv);
        if root == RootJoint::Floating {
            let r = humanoid_dynamics::spatial::quat_to_matrix(q[3], q[4], q[5], q[6]);
            t.view_mut((0, 0), (3, 3)).copy_from(&r.transpose());
        }
        let expected = t.transpose() * &data.mass_matrix * &t;
        let rows = mj["mass_matrix"].as_array().expect("mass matrix");
        assert_eq!(rows.len(), model.nv, "MuJoCo's nv");
        let mut worst = 0.0f64;
        for (i, row) in rows.iter().enumerate() {
            for (j, x) in row.as_array().expect("row").iter().enumerate() {
                worst = worst.max((x.as_f64().expect("number") - expected[(i, j)]).abs());
            }
        }
        humanoid_dynamics::kinematics::forward_kinematics(&model, &mut data, &q);
        humanoid_dynamics::kinematics::link_poses(&model, &mut data);
        let mut worst_site = 0.0f64;
        for (l, link) in model.links.iter().enumerate() {
            let p = mj["sites"][&link.name].as_array().expect("a site per link");
            for (x, y) in p.iter().zip(data.link_pose[l].trans.iter()) {
                worst_site = worst_site.max((x.as_f64().expect("number") - y).abs());
            }
        }
        // The soles lie where the simulator's contact points are: a box's
        // bottom corners on the sole's corners, a point foot's sphere one
        // radius above its point along the link's z.
        let mut worst_sole = 0.0f64;
        for s in &options.sim.soles {
            let x = &data.link_pose[model.link_id(&s.link).expect("sole link").0];
            let c = Vector3::from(s.center);
            let expected: Vec<Vector3<f64>> = if s.half_length > 0.0 {
                [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                    .iter()
                    .map(|(a, b)| {
                        x.transform_point(
                            &(c + Vector3::new(a * s.half_length, b * s.half_width, 0.0)),
                        )
                    })
                    .collect()
            } else {
                vec![x.transform_point(&(c + Vector3::z() * POINT_FOOT_RADIUS))]
            };
            let got = mj["soles"][&s.link]
                .as_array()
                .expect("a sole geom per sole");
            assert_eq!(got.len(), expected.len(), "sole {}", s.link);
            for (g, e) in got.iter().zip(&expected) {
                for (a, b) in g.as_array().expect("a point").iter().zip(e.iter()) {
                    worst_sole = worst_sole.max((a.as_f64().expect("number") - b).abs());
                }
            }
        }
        assert!(worst_sole < 1e-9, "soles differ by {worst_sole} m");
        let mass = mj["total_mass"].as_f64().expect("total mass");
        println!(
            "{} {root:?}: mass {mass:.6} kg (model {:.6}), max |M_mj - M| = {worst:.2e} \
             (max |M| {:.3}), max link origin gap {worst_site:.2e} m, max sole gap {worst_sole:.2e} m",
            model.name,
            model.total_mass,
            expected.amax()
        );
        assert!((mass - model.total_mass).abs() < 1e-9 * model.total_mass);
        assert!(
            worst < 1e-9 * expected.amax(),
            "mass matrices differ by {worst}"
        );
        assert!(worst_site < 1e-9, "link origins differ by {worst_site} m");
        let soles = mjcf.matches("name=\"sole:").count();
        let spheres = mjcf.matches("type=\"sphere\"").count();
        let boxes = if size[0] > 0.0 { 2 } else { 0 };
        assert_eq!((soles, spheres), (2, 2 - boxes), "a sole per foot");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
