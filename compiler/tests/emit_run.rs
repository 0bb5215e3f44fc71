//! `humanoidc run` outputs: the printed summary and the files written for a
//! closed-loop run report, and the refusal of a program for another robot.

use std::path::{Path, PathBuf};

use humanoid_runtime::Program;
use humanoid_runtime::sim::RunReport;
use humanoid_runtime::sim::run::{Fall, JointStats, Series};
use humanoidc::emit::run::{RunArgs, run_command, summary, write_run};

fn report() -> RunReport {
    let t: Vec<f64> = (0..5).map(|k| 0.004 * k as f64).collect();
    RunReport {
        steps_requested: 20,
        steps_completed: 7,
        duration: 4.2,
        distance: 0.61,
        lateral: -0.012,
        fall: Some(Fall {
            t: 4.2,
            reason: "torso tilt 0.52 rad".into(),
        }),
        safe_hold: false,
        events: vec![(4.2, "fall".into())],
        joints: vec![JointStats {
            name: "l_knee".into(),
            max_error: 0.0213,
            rms_error: 0.0081,
            peak_current: 2.75,
        }],
        peak_current: 2.75,
        max_tilt: 0.52,
        max_roll: 0.31,
        rms_roll: 0.11,
        series: Series {
            joint: "l_knee".into(),
            desired: t.iter().map(|x| 0.3 + x).collect(),
            measured: t.iter().map(|x| 0.29 + x).collect(),
            actual: t.iter().map(|x| 0.295 + x).collect(),
            current: vec![0.5, 1.0, 2.75, 1.0, 0.5],
            pwm: vec![0.1, 0.2, 0.5, 0.2, 0.1],
            roll: vec![0.0; 5],
            t,
        },
    }
}

#[test]
fn summary_names_steps_fall_and_tracking() {
    let s = summary(&report());
    assert!(s.contains("steps completed: 7 of 20\n"), "{s}");
    assert!(s.contains("distance walked: 0.6100 m (lateral -0.0120 m)\n"));
    assert!(s.contains("fall: at 4.200 s: torso tilt 0.52 rad\n"));
    assert!(s.contains("peak current: 2.750 A\n"));
    let row = s
        .lines()
        .find(|l| l.starts_with("l_knee"))
        .expect("knee row");
    let cols: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cols, ["l_knee", "0.02130", "0.00810", "2.750"]);
}

#[test]
fn run_files_carry_the_series() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("emit_run_files");
    let files = write_run(&dir, &report()).expect("written");
    assert_eq!(files.len(), 3);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).expect("json"))
            .expect("parses");
    assert_eq!(json["steps_completed"], 7);
    assert_eq!(json["series"]["current"][2], 2.75);
    let knee = std::fs::read_to_string(dir.join("knee.svg")).expect("svg");
    let has = |svg: &str, t: &str| svg.lines().any(|l| l.trim() == t);
    for s in ["desired", "measured (encoder)", "true"] {
        assert!(has(&knee, s), "{s}");
    }
    let cur = std::fs::read_to_string(dir.join("current_pwm.svg")).expect("svg");
    assert!(has(&cur, "current [A]") && has(&cur, "PWM ratio"));
}

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `humanoidc run` of `program`, saved in the test directory `name`, on
/// tud17 for `steps` steps, with its outputs in `name/out` when `out`:
/// the exit code and the directory.
fn run_on_tud17(name: &str, program: &Program, steps: usize, out: bool) -> (i32, PathBuf) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("program.bin");
    program.save(&path).expect("saved");
    let code = run_command(&RunArgs {
        program: path,
        urdf: root().join("specs/robots/tud17.urdf"),
        steps,
        perturb: None,
        out: out.then(|| dir.join("out")),
        teach: None,
        moving_start: false,
    });
    (code, dir)
}

#[test]
fn a_program_for_another_robot_is_refused() {
    let program = humanoid_runtime::testing::sine_program(&["l_knee"]);
    let (code, _) = run_on_tud17("emit_run_refused", &program, 1, false);
    assert_eq!(code, 2);
}

/// The whole `humanoidc run` path on the synthetic tud17 walk: two steps
/// walked, exit 0, the report's figures in run.json.
#[test]
fn the_synthetic_tud17_walk_runs_two_steps() {
    let urdf = std::fs::read_to_string(root().join("specs/robots/tud17.urdf")).expect("urdf");
    let program = humanoid_runtime::testing::gait::tud17_walk(&urdf, &Default::default())
        .expect("synthetic walk");
    let (code, dir) = run_on_tud17("emit_run_walk", &program, 2, true);
    assert_eq!(code, 0);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/run.json")).expect("run.json"))
            .expect("parses");
    assert_eq!(json["steps_completed"], 2);
    assert!(json["fall"].is_null());
    // Two steps of 4 cm.
    let d = json["distance"].as_f64().expect("distance");
    assert!((0.05..0.11).contains(&d), "walked {d} m");
    let knee = json["joints"]
        .as_array()
        .expect("joints")
        .iter()
        .find(|j| j["name"] == "l_knee")
        .expect("knee");
    assert!(knee["rms_error"].as_f64().expect("rms") < 0.05);
}
