//! `humanoidc teach` and `humanoidc run --teach`: a keys file gives the
//! expected recording, and the recording moves the walking robot's trunk
//! the way it says.

use std::path::{Path, PathBuf};

use humanoid_runtime::teach::TeachIn;
use humanoid_runtime::testing::gait::{WalkParams, tud17_walk};
use humanoidc::emit::run::{RunArgs, load_inputs};
use humanoidc::teach::{HIP_STEP, JOINT_STEP, Key, TeachArgs, key_source, parse_keys, teach};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The synthetic tud17 walk (T = 3 s) written as a JSON program.
fn walk_program(name: &str) -> PathBuf {
    let urdf = std::fs::read_to_string(root().join("specs/robots/tud17.urdf")).expect("urdf");
    let program = tud17_walk(&urdf, &WalkParams::default()).expect("walk");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("program.json");
    program.save(&path).expect("saved");
    path
}

fn run_args(program: &Path, steps: usize, teach: Option<PathBuf>) -> RunArgs {
    RunArgs {
        program: program.to_path_buf(),
        urdf: Some(root().join("specs/robots/tud17.urdf")),
        steps,
        perturb: None,
        out: None,
        teach,
        moving_start: false,
    }
}

#[test]
fn keys_files_parse_per_pause() {
    let keys = parse_keys("aa d # two left, one right\n\nn+\nq\n").expect("keys");
    assert_eq!(
        keys,
        vec![
            vec![Key::HipLeft, Key::HipLeft, Key::HipRight],
            vec![],
            vec![Key::NextJoint, Key::JointUp],
            vec![Key::Quit],
        ]
    );
    let err = parse_keys("aa\n ax\n").expect_err("x is no key");
    assert!(
        err.starts_with("line 2, column 3: unknown key 'x'"),
        "{err}"
    );
    let err = key_source(None, false).expect_err("no terminal");
    assert!(err.contains("--keys FILE"), "{err}");
}

/// Pauses every 1 s of program time over 3 steps (4.5 s): at t = 1 s three
/// `a` (hip +6 mm); at 2 s nothing; at 3 s (stride time 0) the fourth joint
/// (`l_knee`) +0.01 rad and one `d`; then `q` at 4 s ends the session.
#[test]
fn keys_file_gives_the_expected_recording() {
    let program = walk_program("teach_keys");
    let dir = program.parent().expect("dir").to_path_buf();
    let keys = dir.join("keys.txt");
    std::fs::write(&keys, "aaa\n\nnnn+ d\nq\naaaa\n").expect("keys");
    let out = dir.join("teach.toml");
    let (recorded, report, log) = teach(&TeachArgs {
        run: run_args(&program, 3, None),
        out: out.clone(),
        keys: Some(keys),
        pause_every: Some(1.0),
    })
    .expect("session");
    assert_eq!(log.len(), 4, "{log:#?}");
    assert!(log[0].ends_with("(recorded)") && !log[1].ends_with("(recorded)"));
    assert!(report.fall.is_none(), "{:?}", report.fall);
    // Stopped at the fourth pause, t = 4 s of program time: 2 steps done.
    assert_eq!(report.steps_completed, 2);
    let k = &recorded.keyframes;
    assert_eq!(k.len(), 2, "{k:#?}");
    assert!(k[0].t.abs() < 1e-6 && (k[1].t - 1.0).abs() < 1e-6);
    // Before the first keyframe (t = 1 s) its hip value is held, so the
    // pause at stride time 0 starts from +6 mm and takes one step right.
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(k[0].hip[0], 0.0) && close(k[0].hip[1], 2.0 * HIP_STEP));
    assert!(close(k[1].hip[1], 3.0 * HIP_STEP));
    assert_eq!(k[0].joints.keys().collect::<Vec<_>>(), ["l_knee"]);
    assert!(close(k[0].joints["l_knee"], JOINT_STEP));
    assert!(k[1].joints.is_empty());
    // What `teach_command` writes reads back as the same recording.
    std::fs::write(&out, recorded.to_toml()).expect("write");
    let back = TeachIn::from_toml(&std::fs::read_to_string(&out).expect("read")).expect("parse");
    assert_eq!(back, recorded);
}

/// A recording holding the hip 1 cm to the left over the whole stride
/// moves the trunk about 1 cm left of where the same walk ends without it
/// (both runs end after two strides, in double support), a little more
/// than 1 cm: the PD loops of the support leg sag a little more under the
/// shifted load (kp = 400 Nm/rad), which leans the trunk further left. The
/// test accepts 0.8 to 1.5 cm.
#[test]
fn teach_file_shifts_the_trunk() {
    let program = walk_program("teach_run");
    let dir = program.parent().expect("dir").to_path_buf();
    let base = load_inputs(&run_args(&program, 4, None)).expect("inputs");
    let mut teach = TeachIn::new(&base.program);
    teach.record(0.0, [0.0, 0.01], &Default::default());
    let file = dir.join("teach.toml");
    std::fs::write(&file, teach.to_toml()).expect("write");
    let taught = load_inputs(&run_args(&program, 4, Some(file))).expect("inputs");
    let tasks = &taught.program.compensation.tasks;
    assert_eq!(tasks.len(), 2, "one hip task per foot");
    assert_eq!(tasks[0].teach_in[0].dp, [-0.0, -0.01, 0.0]);
    let run = |i: humanoidc::emit::run::Inputs| {
        humanoid_runtime::sim::run::run_model(&i.program, i.model, &i.options).expect("run")
    };
    let without = run(base);
    let with = run(taught);
    for r in [&without, &with] {
        assert!(r.fall.is_none() && !r.safe_hold, "{:?}", r.fall);
        assert_eq!(r.steps_completed, 4);
    }
    let shift = with.lateral - without.lateral;
    assert!(
        (0.008..0.015).contains(&shift),
        "trunk moved {shift} m (without {} m, with {} m)",
        without.lateral,
        with.lateral
    );
}
