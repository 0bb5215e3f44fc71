//! `humanoidc run PROGRAM --sim --urdf URDF [--steps N] [--perturb FILE]
//! [--teach FILE] [--moving-start] [-o DIR]`: a closed-loop simulation of a
//! compiled program (`humanoid_runtime::sim::run_closed_loop`: floating-base
//! model with flat-foot contact, 250 Hz PD boards, DC motors) and what it
//! measured.
//!
//! Printed: steps completed, distance walked (root x), lateral drift, the
//! fall (torso tilt beyond 0.5 rad or a non-foot link at the ground) or
//! safe hold, per joint the max and RMS tracking error |q_d − q| and peak
//! current, the peak current overall and the torso tilt. Written into DIR:
//! `run.json` (the whole run report, serde), `knee.svg` (desired, measured
//! and true angle of the recorded joint: the paper's Fig. 4) and
//! `current_pwm.svg` (its motor current \[A\] and PWM ratio: Fig. 6).
//!
//! `--teach FILE` applies a teach-in recording (`humanoidc teach`,
//! `humanoid_runtime::teach`) to the program before the run.
//!
//! The program does not name its URDF, so the URDF is an argument; the
//! program's model hash must match it (with `root=floating`, the
//! simulator's model).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use humanoid_runtime::Program;
use humanoid_runtime::program::model_hash;
use humanoid_runtime::sim::run::{FLOATING_MODEL_OPTIONS, floating_model, run_model};
use humanoid_runtime::sim::{Perturbation, RunOptions, RunReport};
use humanoid_runtime::teach::TeachIn;

use super::{EmitError, plot};

/// Arguments of `humanoidc run`.
#[derive(Clone, Debug)]
pub struct RunArgs {
    /// Program file (`program.json` or `program.bin`).
    pub program: PathBuf,
    /// URDF of the robot the program was compiled for.
    pub urdf: PathBuf,
    /// Half strides to walk.
    pub steps: usize,
    /// TOML file of model errors (mass and CoM offsets, backlash,
    /// elasticity), see `humanoid_runtime::sim::perturb`.
    pub perturb: Option<PathBuf>,
    /// Output directory.
    pub out: Option<PathBuf>,
    /// Teach-in file (`humanoidc teach`) applied to the program.
    pub teach: Option<PathBuf>,
    /// Start in motion, without the activation hold
    /// (`RunOptions::moving_start`).
    pub moving_start: bool,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> EmitError + '_ {
    move |source| EmitError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The printed summary of a run.
pub fn summary(r: &RunReport) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "steps completed: {} of {}",
        r.steps_completed, r.steps_requested
    );
    let _ = writeln!(o, "simulated time: {:.3} s", r.duration);
    let _ = writeln!(
        o,
        "distance walked: {:.4} m (lateral {:.4} m)",
        r.distance, r.lateral
    );
    match &r.fall {
        Some(f) => {
            let _ = writeln!(o, "fall: at {:.3} s: {}", f.t, f.reason);
        }
        None => {
            let _ = writeln!(o, "fall: none");
        }
    }
    let _ = writeln!(o, "safe hold: {}", if r.safe_hold { "yes" } else { "no" });
    for (t, e) in &r.events {
        let _ = writeln!(o, "event at {t:.3} s: {e}");
    }
    let _ = writeln!(
        o,
        "torso tilt: max {:.4} rad, max roll {:.4} rad, RMS roll {:.4} rad",
        r.max_tilt, r.max_roll, r.rms_roll
    );
    let _ = writeln!(o, "peak current: {:.3} A", r.peak_current);
    let _ = writeln!(
        o,
        "joint            max err [rad]  RMS err [rad]  peak current [A]"
    );
    for j in &r.joints {
        let _ = writeln!(
            o,
            "{:<16} {:>13.5} {:>14.5} {:>17.3}",
            j.name, j.max_error, j.rms_error, j.peak_current
        );
    }
    o
}

/// What a closed-loop run (or teach-in session) starts from.
pub struct Inputs {
    /// The program, checked against the URDF's model hash, with the
    /// teach-in file applied if one was given.
    pub program: Program,
    /// The URDF text.
    pub urdf: String,
    /// Its floating-root model.
    pub model: humanoid_dynamics::Model,
    /// Run settings (steps, perturbation).
    pub options: RunOptions,
}

/// Reads and checks the program, URDF, perturbation and teach-in files of
/// `args`; errors are the messages printed for exit code 2.
pub fn load_inputs(args: &RunArgs) -> Result<Inputs, String> {
    let urdf = std::fs::read_to_string(&args.urdf)
        .map_err(|e| format!("cannot read URDF `{}`: {e}", args.urdf.display()))?;
    let hash = model_hash(urdf.as_bytes(), FLOATING_MODEL_OPTIONS);
    let mut program = Program::load(&args.program, &hash).map_err(|e| e.to_string())?;
    let model = floating_model(&urdf).map_err(|e| e.to_string())?;
    let mut options = RunOptions::for_program(&program);
    options.steps = args.steps;
    options.moving_start = args.moving_start;
    if let Some(p) = &args.perturb {
        let text = std::fs::read_to_string(p)
            .map_err(|e| format!("cannot read perturbation file `{}`: {e}", p.display()))?;
        options.sim.perturbation =
            Perturbation::from_toml(&text).map_err(|e| format!("`{}`: {e}", p.display()))?;
    }
    if let Some(p) = &args.teach {
        let text = std::fs::read_to_string(p)
            .map_err(|e| format!("cannot read teach-in file `{}`: {e}", p.display()))?;
        TeachIn::from_toml(&text)
            .and_then(|t| t.apply(&mut program, Some(&model)))
            .map_err(|e| format!("`{}`: {e}", p.display()))?;
    }
    Ok(Inputs {
        program,
        urdf,
        model,
        options,
    })
}

fn run(args: &RunArgs) -> Result<RunReport, String> {
    let i = load_inputs(args)?;
    run_model(&i.program, i.model, &i.options).map_err(|e| e.to_string())
}

/// Writes `run.json`, `knee.svg` and `current_pwm.svg` into `dir`.
pub fn write_run(dir: &Path, r: &RunReport) -> Result<Vec<PathBuf>, EmitError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let s = &r.series;
    let pts =
        |ys: &[f64]| -> Vec<(f64, f64)> { s.t.iter().copied().zip(ys.iter().copied()).collect() };
    let mut json = serde_json::to_string_pretty(r).map_err(|e| EmitError::Json {
        path: dir.join("run.json"),
        message: e.to_string(),
    })?;
    json.push('\n');
    let knee = plot::lines_svg(
        "knee.svg",
        &format!("{}: desired and measured angle", s.joint),
        ("t [s]", "q [rad]"),
        &[
            ("desired".into(), pts(&s.desired)),
            ("measured (encoder)".into(), pts(&s.measured)),
            ("true".into(), pts(&s.actual)),
        ],
    )?;
    let current = plot::lines_svg(
        "current_pwm.svg",
        &format!("{}: motor current and PWM ratio", s.joint),
        ("t [s]", "current [A] / PWM ratio [1]"),
        &[
            ("current [A]".into(), pts(&s.current)),
            ("PWM ratio".into(), pts(&s.pwm)),
        ],
    )?;
    let mut out = Vec::new();
    for (name, text) in [
        ("run.json", json),
        ("knee.svg", knee),
        ("current_pwm.svg", current),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(io(&path))?;
        out.push(path);
    }
    Ok(out)
}

/// Runs the command; returns the exit code: 0 when every step was walked
/// without a fall or safe hold, 1 when the robot fell or held, 2 for
/// unreadable or refused inputs.
pub fn run_command(args: &RunArgs) -> i32 {
    let report = match run(args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    print!("{}", summary(&report));
    if let Some(dir) = &args.out {
        match write_run(dir, &report) {
            Ok(files) => {
                for f in files {
                    println!("  wrote {}", f.display());
                }
            }
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        }
    }
    if report.fall.is_some() || report.safe_hold {
        1
    } else {
        0
    }
}
