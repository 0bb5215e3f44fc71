//! `humanoidc run` outputs: the printed summary and the files written for a
//! closed-loop run report, and the refusal of a program for another robot.

use std::path::{Path, PathBuf};

use humanoid_runtime::Program;
use humanoid_runtime::sim::RunReport;
use humanoid_runtime::sim::run::{Fall, JointStats, Series};
use humanoidc::emit::run::{RunArgs, actuators, load_inputs, run_command, summary, write_run};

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
            peak_current: Some(2.75),
            peak_torque: 4.0,
        }],
        peak_current: Some(2.75),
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
            torque: vec![0.7, 1.5, 4.0, 1.5, 0.7],
            roll: vec![0.0; 5],
            t,
        },
    }
}

/// The columns of the summary's `l_knee` row.
fn knee_row(summary: &str) -> Vec<&str> {
    let row = summary
        .lines()
        .find(|l| l.starts_with("l_knee"))
        .expect("knee row");
    row.split_whitespace().collect()
}

#[test]
fn summary_names_steps_fall_and_tracking() {
    let s = summary(&report());
    assert!(s.contains("steps completed: 7 of 20\n"), "{s}");
    assert!(s.contains("distance walked: 0.6100 m (lateral -0.0120 m)\n"));
    assert!(s.contains("fall: at 4.200 s: torso tilt 0.52 rad\n"));
    assert!(s.contains("peak current: 2.750 A\n"));
    let cols = knee_row(&s);
    assert_eq!(cols, ["l_knee", "0.02130", "0.00810", "4.000", "2.750"]);
}

/// A joint without a current (an ideal torque source) shows its peak
/// torque and no current; a run without any current prints no peak
/// current, and its drive plot is the torque.
#[test]
fn a_torque_source_reports_no_current() {
    let mut r = report();
    r.joints[0].peak_current = None;
    r.peak_current = None;
    let s = summary(&r);
    assert!(!s.contains("peak current:"), "{s}");
    let cols = knee_row(&s);
    assert_eq!(cols, ["l_knee", "0.02130", "0.00810", "4.000", "-"]);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("emit_run_torque_files");
    let files = write_run(&dir, &r).expect("written");
    assert_eq!(files.last(), Some(&dir.join("torque.svg")));
    let svg = std::fs::read_to_string(dir.join("torque.svg")).expect("svg");
    assert!(svg.lines().any(|l| l.trim() == "torque [N m]"));
}

/// `run` prints one actuator line per group of joints with the same
/// actuator: the spec's DC motor with its data, or an ideal torque source
/// with its bound.
#[test]
fn actuators_are_printed_per_joint_group() {
    use humanoid_runtime::program::MotorData;
    let mut p = humanoid_runtime::testing::sine_program(&["l_hip", "r_hip", "l_knee", "r_knee"]);
    for j in &mut p.joints[..2] {
        j.motor = None;
        j.limits.tau_max = 12.0;
    }
    for j in &mut p.joints[2..] {
        j.motor = Some(MotorData::TUD17);
    }
    assert_eq!(
        actuators(&p),
        "actuators:\n  l_hip, r_hip: ideal torque source, |τ| ≤ 12 N m\n  l_knee, r_knee: DC motor R 4 Ω, K 0.0385 N m/A, G 150, U 42 V, I_max 3 A\n"
    );
    // Without a current limit the torque bound sets it: 12 / (0.0385 * 150).
    p.joints[3].motor = Some(MotorData {
        current_limit: None,
        ..MotorData::TUD17
    });
    p.joints[3].limits.tau_max = 5.775;
    let lines = actuators(&p);
    assert!(
        lines.contains("  r_knee: DC motor R 4 Ω, K 0.0385 N m/A, G 150, U 42 V, I_max 1 A (from the torque bound)\n"),
        "{lines}"
    );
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
    let code = run_command(
        &RunArgs {
            program: path,
            urdf: Some(root().join("specs/robots/tud17.urdf")),
            steps,
            perturb: None,
            out: out.then(|| dir.join("out")),
            teach: None,
            moving_start: false,
        },
        false,
    );
    (code, dir)
}

/// A program run against another robot's URDF is refused (exit 2), and
/// the message names what differs; the same robot's URDF in another
/// layout is accepted.
#[test]
fn a_program_for_another_robot_is_refused() {
    let urdf = std::fs::read_to_string(root().join("specs/robots/tud17.urdf")).expect("urdf");
    let program = humanoid_runtime::testing::gait::tud17_walk(&urdf, &Default::default())
        .expect("synthetic walk");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("emit_run_refused");
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("program.bin");
    program.save(&path).expect("saved");
    let args = |urdf: PathBuf| RunArgs {
        program: path.clone(),
        urdf: Some(urdf),
        steps: 1,
        perturb: None,
        out: None,
        teach: None,
        moving_start: false,
    };
    let five_link = root().join("specs/robots/five_link_walker.urdf");
    let Err(e) = load_inputs(&args(five_link.clone())) else {
        panic!("another robot's URDF is accepted");
    };
    assert!(
        e.contains("is not the robot tud17 the program was compiled for"),
        "{e}"
    );
    for what in ["links missing: ", "l_sole", "joints missing: ", "l_knee"] {
        assert!(e.contains(what), "{what} in {e}");
    }
    assert_eq!(run_command(&args(five_link), false), 2);
    // tud17 with a heavier torso and a weaker knee: named as such.
    let changed = dir.join("tud17_changed.urdf");
    let torso = urdf.find("<link name=\"torso\"").expect("torso link");
    let mass = torso + urdf[torso..].find("<mass value=\"").expect("torso mass");
    let mut text = urdf.clone();
    let end = mass + text[mass..].find("/>").expect("mass end");
    text.replace_range(mass..end, "<mass value=\"9.0\"");
    std::fs::write(&changed, &text).expect("written");
    let Err(e) = load_inputs(&args(changed)) else {
        panic!("a heavier torso is accepted");
    };
    assert!(e.contains("link torso: mass 9 kg instead of "), "{e}");
    // The same robot with other whitespace and a comment: accepted.
    let layout = dir.join("tud17_layout.urdf");
    std::fs::write(
        &layout,
        format!("{}\n<!-- a copy -->\n", urdf.replace("  ", "\t")),
    )
    .expect("written");
    assert!(load_inputs(&args(layout)).is_ok());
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
