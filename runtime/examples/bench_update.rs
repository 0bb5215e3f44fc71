//! Cost of one `Walker::update` tick with Jacobi compensation on a real
//! model: `cargo run --release -p humanoid-runtime --example bench_update -- URDF`.
//!
//! Holds every moving joint of the URDF (the tud17 posture where names
//! match, else 0) and runs two lateral hip-shift tasks (each the sole of a
//! leg against its six joints, as the paper's heuristic compensation) when
//! the URDF has tud17's leg joints, or one CoM task on all joints
//! otherwise. The hardware is the scripted double (no physics), so the
//! figures are the walker's own.

use std::time::Instant;

use humanoid_dynamics::{Model, ModelOptions};
use humanoid_runtime::Walker;
use humanoid_runtime::kinematics::ModelKinematics;
use humanoid_runtime::program::{JacobiTask, TaskPoint};
use humanoid_runtime::testing::{
    ScriptedHardware, hold_program, ramp_keyframes, tud17_bent_knees, tud17_hip_shift_tasks,
};
use humanoid_runtime::walker::{Mode, SafetyConfig};

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: bench_update URDF");
        std::process::exit(2);
    };
    let model = match Model::from_urdf_file(std::path::Path::new(&path), &ModelOptions::default()) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(2);
        }
    };
    let names: Vec<String> = model
        .moving_joint_names()
        .into_iter()
        .map(str::to_string)
        .collect();
    let tud = tud17_bent_knees();
    let posture: Vec<(&str, f64)> = names
        .iter()
        .map(|n| {
            let q = tud.iter().find(|(t, _)| t == n).map_or(0.0, |(_, q)| *q);
            (n.as_str(), q)
        })
        .collect();
    let mut program = hold_program(&posture, "");
    let keys = [(0.0, 0.0), (0.25, 0.01), (0.5, 0.0)];
    let tasks = if names.iter().any(|n| n == "l_ankle_x") {
        tud17_hip_shift_tasks(10.0, &keys, 1.0)
    } else {
        vec![JacobiTask {
            name: "com".into(),
            point: TaskPoint::CenterOfMass,
            directions: [true, true, false],
            orientation: [false; 3],
            joints: names.clone(),
            gain: vec![10.0, 0.0, 0.0, 10.0],
            heuristic: ramp_keyframes(0.5, [0.005, 0.01, 0.0]),
            teach_in: Vec::new(),
        }]
    };
    let n_tasks = tasks.len();
    program.compensation.tasks = tasks;
    let mut kin = match ModelKinematics::new(model, &program) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let q0: Vec<f64> = posture.iter().map(|p| p.1).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut hw = ScriptedHardware::new(&refs, &q0);
    let safety = SafetyConfig {
        min_ramp_time: 0.004,
        ..SafetyConfig::default()
    };
    let mut walker = match Walker::configure(program, &names, safety) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    walker.activate(&mut hw, 0.0);
    let dt = 1.0 / 250.0;
    let ticks = 50_000;
    let mut times = Vec::with_capacity(ticks);
    let mut t = 0.0;
    for _ in 0..ticks {
        t += dt;
        hw.step(t);
        let start = Instant::now();
        let mode = walker.update(&mut hw, &mut kin, t);
        times.push(start.elapsed().as_secs_f64() * 1e6);
        if !matches!(mode, Mode::Running { .. } | Mode::Activating { .. }) {
            eprintln!("walker left running: {mode:?}");
            std::process::exit(1);
        }
    }
    times.sort_by(f64::total_cmp);
    let pct = |p: f64| times[((times.len() - 1) as f64 * p) as usize];
    println!(
        "update() on {path}: {} joints, {n_tasks} Jacobi task(s), {ticks} ticks",
        names.len()
    );
    println!(
        "p50 {:.2} us  p99 {:.2} us  max {:.2} us",
        pct(0.5),
        pct(0.99),
        pct(1.0)
    );
}
