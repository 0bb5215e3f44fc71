//! Closed-loop run of the synthetic tud17 walk in the simulator:
//! `cargo run --release -p humanoid-runtime --example walk_sim -- [STEPS] [PERTURB.toml|-] [SHIFT_M] [KP] [KD] [SWAY_M] [STRIDE_S] [GAIN]`.
//! SHIFT_M != 0 turns on the heuristic lateral hip-shift compensation with
//! gain K = GAIN (1/s, default 10).
use humanoid_runtime::sim::{Perturbation, RunOptions, run_closed_loop};
use humanoid_runtime::testing::gait::{WalkParams, tud17_walk};
use humanoid_runtime::testing::tud17_hip_shift_tasks;

fn main() {
    let urdf_path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/robots/tud17.urdf");
    let Ok(urdf) = std::fs::read_to_string(&urdf_path) else {
        eprintln!("cannot read {}", urdf_path.display());
        std::process::exit(2);
    };
    let args: Vec<String> = std::env::args().collect();
    let steps: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let mut params = WalkParams::default();
    let num = |i: usize| args.get(i).and_then(|s| s.parse::<f64>().ok());
    if let Some(kp) = num(4) {
        params.gains.kp = kp;
    }
    if let Some(kd) = num(5) {
        params.gains.kd = kd;
    }
    if let Some(s) = num(6) {
        params.sway = s;
    }
    if let Some(t) = num(7) {
        params.stride = t;
    }
    let mut program = match tud17_walk(&urdf, &params) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let mut opts = RunOptions::tud17();
    opts.steps = steps;
    if let Some(path) = args.get(2).filter(|s| !s.is_empty() && *s != "-") {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        match Perturbation::from_toml(&text) {
            Ok(p) => opts.sim.perturbation = p,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(2);
            }
        }
    }
    let shift: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.0);
    if shift != 0.0 {
        let half = 0.5 * params.stride;
        let (a, b) = (params.swing.0 * half, params.swing.1 * half);
        let keys = [(0.0, 0.0), (a, shift), (b, shift), (half, 0.0)];
        program.compensation.tasks =
            tud17_hip_shift_tasks(num(8).unwrap_or(10.0), &keys, params.stride);
    }
    match run_closed_loop(&program, &opts) {
        Ok(r) => {
            println!(
                "steps {}/{}  distance {:.3} m  lateral {:.3} m  fall {:?}  safe hold {}",
                r.steps_completed, r.steps_requested, r.distance, r.lateral, r.fall, r.safe_hold
            );
            println!(
                "max tilt {:.4} rad  max roll {:.4} rad  rms roll {:.4} rad  peak current {}",
                r.max_tilt,
                r.max_roll,
                r.rms_roll,
                amperes(r.peak_current)
            );
            // Mean torso roll over the single-support windows of each side
            // (+ = leaning toward -y, the right).
            let mean = params.mean_single_support_roll(&r.series.t, &r.series.roll);
            println!(
                "mean roll in left support {:+.4} rad, in right support {:+.4} rad",
                mean[0], mean[1]
            );
            for j in &r.joints {
                println!(
                    "  {:14} max err {:.4} rad  rms {:.4} rad  peak {}",
                    j.name,
                    j.max_error,
                    j.rms_error,
                    amperes(j.peak_current)
                );
            }
            for e in r
                .events
                .iter()
                .filter(|e| !e.1.starts_with("JacobiSingular"))
            {
                println!("  event t={:.3}: {}", e.0, e.1);
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}

/// A current (A), or "-" for a joint without one (an ideal torque source).
fn amperes(i: Option<f64>) -> String {
    i.map_or_else(|| "-".to_string(), |i| format!("{i:.2} A"))
}
