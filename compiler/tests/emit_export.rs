//! `humanoidc export --mjcf`: the files written for the committed tud17
//! program, and the refusal of a program for another robot. MuJoCo itself
//! runs them in `runtime/tests/mujoco.rs`.

use std::path::{Path, PathBuf};

use humanoid_runtime::Program;
use humanoidc::emit::export::{ExportArgs, export_command, replay_path};
use humanoidc::emit::run::RunArgs;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn export(name: &str, program: &Path, steps: usize) -> (i32, PathBuf) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    // The output's directory does not exist: export makes it.
    let out = dir.join("mjcf").join("tud17.xml");
    let code = export_command(&ExportArgs {
        run: RunArgs {
            program: program.to_path_buf(),
            urdf: Some(root().join("specs/robots/tud17.urdf")),
            steps,
            perturb: None,
            out: None,
            teach: None,
            moving_start: false,
        },
        out: out.clone(),
    });
    (code, out)
}

/// The MJCF has the free root, a joint and an actuator per driven joint,
/// the two 16 x 9 cm soles and the start keyframes; the replay's rows are
/// the control ticks of the 1 s hold and two 1 s steps, holding the start
/// posture until the program runs.
#[test]
fn the_tud17_program_exports_a_model_and_a_replay() {
    let fixture = root().join("runtime/tests/data/tud17_compiled.program.bin");
    let (code, xml) = export("emit_export_tud17", &fixture, 2);
    assert_eq!(code, 0);
    let mjcf = std::fs::read_to_string(&xml).expect("mjcf");
    let count = |s: &str| mjcf.matches(s).count();
    assert_eq!(count("<freejoint"), 1);
    assert_eq!(
        count("<joint "),
        12,
        "tud17's 12 leg joints (the held waist and shoulders are welded)"
    );
    assert_eq!(count("<motor "), 12);
    assert_eq!(count("type=\"box\" size=\"0.08 0.045 "), 2, "two soles");
    assert_eq!(count("<key name=\"standstill\""), 1);
    assert_eq!(count("<key name=\"moving\""), 1);
    // The spec's mu_t of the soles, which the program carries.
    assert!(mjcf.contains("friction=\"0.6 "), "the simulator's mu");
    assert!(!mjcf.contains("friction=\"0.8 "), "no fixed mu");
    // G² J = 150² × 1.1e-6 kg m².
    assert_eq!(count("armature=\"0.02475\""), 12);

    let replay: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(replay_path(&xml)).expect("replay"))
            .expect("parses");
    assert_eq!(replay["format"], "humanoid-mujoco-replay");
    assert_eq!(replay["start_key"], "standstill");
    assert_eq!(replay["run_start"], 1.0);
    let rows = replay["setpoints"].as_array().expect("setpoints");
    // Ticks at k × 4 ms below 1 s + 2 × 1 s + 0.25 ms: k = 0 ..= 750.
    assert_eq!(rows.len(), 751);
    let program = Program::load_embedded(&fixture).expect("program");
    let joints = replay["joints"].as_array().expect("joints");
    assert_eq!(joints.len(), program.joints.len());
    for (i, j) in joints.iter().enumerate() {
        let p = program
            .joints
            .iter()
            .find(|p| p.name == j["name"].as_str().expect("name"))
            .expect("a program joint");
        assert_eq!(j["gains"]["kp"], p.gains.kp);
        assert!(j["motor"].is_object(), "tud17's joints have DC motors");
        let start = p.reference.eval(0.0).0;
        for row in &rows[..=250] {
            assert_eq!(row[i].as_f64(), Some(start), "{} held at its start", p.name);
        }
    }
}

#[test]
fn a_program_for_another_robot_is_refused() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("emit_export_refused");
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("program.bin");
    humanoid_runtime::testing::sine_program(&["l_knee"])
        .save(&path)
        .expect("saved");
    let (code, xml) = export("emit_export_refused_out", &path, 1);
    assert_eq!(code, 2);
    assert!(!xml.exists());
}
