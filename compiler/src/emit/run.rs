//! `humanoidc run PROGRAM --sim [--urdf URDF] [--steps N] [--perturb FILE]
//! [--teach FILE] [--moving-start] [-o DIR]`: a closed-loop simulation of a
//! compiled program (`humanoid_runtime::sim::run_closed_loop`: the model of
//! the URDF the program embeds, with its root, flat-foot contact, 250 Hz PD
//! boards, DC motors or ideal torque sources) and what it measured.
//!
//! Printed: the actuator model per joint group (joints with the same
//! actuator), steps completed, distance walked (root x), lateral drift, the
//! fall (torso tilt beyond 0.5 rad or a non-foot link at the ground) or
//! safe hold, per joint the max and RMS tracking error |q_d − q|, the peak
//! drive torque and, for a DC motor, the peak current, the peak current
//! overall (when a joint has a current) and the torso tilt. Written into
//! DIR: `run.json` (the whole run report, serde), `knee.svg` (desired,
//! measured and true angle of the recorded joint: the paper's Fig. 4) and,
//! when that joint has a DC motor, `current_pwm.svg` (its motor current
//! \[A\] and PWM ratio: Fig. 6), else `torque.svg` (its drive torque).
//!
//! A phase-tracked program (`runtime { tracking phase … }`) also gets its
//! Poincaré-map multipliers (`humanoid_runtime::sim::poincare`): the fixed
//! point of the step-to-step map found from the planned start, its
//! residual, and the eigenvalues of the map's Jacobian there, largest
//! magnitude first.
//!
//! `--teach FILE` applies a teach-in recording (`humanoidc teach`,
//! `humanoid_runtime::teach`) to the program before the run.
//!
//! The program embeds the URDF it was compiled for, so the run needs no
//! URDF. `--urdf URDF` checks a URDF against it
//! (`humanoid_runtime::sim::run::check_urdf`): another robot is refused
//! with what differs (links, joints, masses, limits).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use humanoid_runtime::Program;
use humanoid_runtime::program::{Actuator, Tracking};
use humanoid_runtime::sim::poincare::{self, FixedPoint, FixedPointOptions, PoincareError};
use humanoid_runtime::sim::run::{check_urdf, program_model, run_model};
use humanoid_runtime::sim::{Perturbation, RunOptions, RunReport};
use humanoid_runtime::teach::TeachIn;

use super::{EmitError, plot};

/// Arguments of `humanoidc run`.
#[derive(Clone, Debug)]
pub struct RunArgs {
    /// Program file (`program.json` or `program.bin`).
    pub program: PathBuf,
    /// A URDF to check against the one the program embeds.
    pub urdf: Option<PathBuf>,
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

/// The joints of `program` grouped by actuator (program order, a group
/// where its first joint is), each group with its actuator.
pub fn actuator_groups(program: &Program) -> Vec<(Vec<&str>, Actuator)> {
    let mut groups: Vec<(Vec<&str>, Actuator)> = Vec::new();
    for j in &program.joints {
        let a = j.actuator();
        match groups.iter_mut().find(|(_, g)| *g == a) {
            Some((names, _)) => names.push(&j.name),
            None => groups.push((vec![&j.name], a)),
        }
    }
    groups
}

/// The printed actuator models of `program`, one line per joint group:
/// `l_hip, r_hip: ideal torque source, |τ| ≤ 100 N m`.
pub fn actuators(program: &Program) -> String {
    let mut o = String::from("actuators:\n");
    for (names, a) in actuator_groups(program) {
        let _ = writeln!(o, "  {}: {a}", names.join(", "));
    }
    o
}

/// The printed balance on top of the PD loops (`docs/runtime.md`,
/// "Balance"), one line; empty when the program has none.
pub fn balance(program: &Program) -> String {
    let b = &program.balance;
    let mut parts = Vec::new();
    if b.feedforward.is_some() {
        parts.push("feed-forward of the planned torques".to_string());
    }
    if let Some(f) = b.foot_placement {
        parts.push(format!(
            "foot placement, gains {} s forward, {} s lateral",
            f.gain[0], f.gain[1]
        ));
    }
    if let Some(t) = b.torso {
        parts.push(format!("torso balance, kp {}, kd {} s", t.kp, t.kd));
    }
    if parts.is_empty() {
        String::new()
    } else {
        format!("balance: {}\n", parts.join("; "))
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
    if let Some(peak) = r.peak_current {
        let _ = writeln!(o, "peak current: {peak:.3} A");
    }
    let _ = writeln!(
        o,
        "joint            max err [rad]  RMS err [rad]  peak torque [N m]  peak current [A]"
    );
    for j in &r.joints {
        let current = j
            .peak_current
            .map_or_else(|| "-".to_string(), |c| format!("{c:.3}"));
        let _ = writeln!(
            o,
            "{:<16} {:>13.5} {:>14.5} {:>18.3} {:>17}",
            j.name, j.max_error, j.rms_error, j.peak_torque, current
        );
    }
    o
}

/// What a closed-loop run (or teach-in session) starts from.
pub struct Inputs {
    /// The program (checked against `--urdf` if one was given), with the
    /// teach-in file applied if one was given.
    pub program: Program,
    /// The model of the URDF it embeds, with its root.
    pub model: humanoid_dynamics::Model,
    /// Run settings (steps, perturbation).
    pub options: RunOptions,
}

/// Reads and checks the program, URDF, perturbation and teach-in files of
/// `args`; errors are the messages printed for exit code 2.
pub fn load_inputs(args: &RunArgs) -> Result<Inputs, String> {
    let mut program = Program::load_embedded(&args.program).map_err(|e| e.to_string())?;
    if let Some(path) = &args.urdf {
        let urdf = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read URDF `{}`: {e}", path.display()))?;
        check_urdf(&program, &urdf).map_err(|e| format!("`{}`: {e}", path.display()))?;
    }
    let model = program_model(&program).map_err(|e| e.to_string())?;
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
        model,
        options,
    })
}

/// A run's report and, for a phase-tracked program, its Poincaré
/// multipliers.
type Ran = (RunReport, Option<Result<FixedPoint, PoincareError>>);

/// Runs `args`; the actuator table goes to stdout, or to stderr under
/// `json`.
fn run(args: &RunArgs, json: bool) -> Result<Ran, String> {
    let i = load_inputs(args)?;
    let head = format!("{}{}", actuators(&i.program), balance(&i.program));
    if json {
        eprint!("{head}");
    } else {
        print!("{head}");
    }
    let report = run_model(&i.program, i.model.clone(), &i.options).map_err(|e| e.to_string())?;
    let map = matches!(i.program.tracking, Tracking::Phase(_)).then(|| {
        poincare::multipliers(
            &i.program,
            i.model,
            i.options.sim.clone(),
            i.options.safety,
            &FixedPointOptions::default(),
        )
    });
    Ok((report, map))
}

/// The printed Poincaré multipliers of a phase-tracked program.
pub fn multipliers(map: &Result<FixedPoint, PoincareError>) -> String {
    let fp = match map {
        Ok(fp) => fp,
        Err(e) => return format!("Poincaré map: {e}\n"),
    };
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Poincaré map ({} coordinates, section at mid half stride): fixed point residual {:.2e} after {} Newton steps",
        fp.point.len(),
        fp.residual,
        fp.newton_steps
    );
    let shown: Vec<String> = fp
        .multipliers
        .iter()
        .map(|&(re, im)| {
            if im.abs() > 1e-9 {
                format!("{re:.4}{:+.4}i", im)
            } else {
                format!("{re:.4}")
            }
        })
        .collect();
    let _ = writeln!(o, "multipliers: {}", shown.join(", "));
    let rho = fp.spectral_radius();
    let _ = writeln!(
        o,
        "largest |multiplier|: {rho:.4} ({})",
        if rho < 1.0 { "stable" } else { "unstable" }
    );
    o
}

/// Writes `run.json`, `knee.svg` and `current_pwm.svg` (the recorded
/// joint has a current) or `torque.svg` (it has none) into `dir`.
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
    let has_current = r
        .joints
        .iter()
        .find(|j| j.name == s.joint)
        .is_some_and(|j| j.peak_current.is_some());
    let drive = if has_current {
        (
            "current_pwm.svg",
            plot::lines_svg(
                "current_pwm.svg",
                &format!("{}: motor current and PWM ratio", s.joint),
                ("t [s]", "current [A] / PWM ratio [1]"),
                &[
                    ("current [A]".into(), pts(&s.current)),
                    ("PWM ratio".into(), pts(&s.pwm)),
                ],
            )?,
        )
    } else {
        (
            "torque.svg",
            plot::lines_svg(
                "torque.svg",
                &format!("{}: drive torque", s.joint),
                ("t [s]", "tau [N m]"),
                &[("torque [N m]".into(), pts(&s.torque))],
            )?,
        )
    };
    let mut out = Vec::new();
    for (name, text) in [("run.json", json), ("knee.svg", knee), drive] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(io(&path))?;
        out.push(path);
    }
    Ok(out)
}

/// Runs the command; returns the exit code: 0 when every step was walked
/// without a fall or safe hold, 1 when the robot fell or held, 2 for
/// unreadable or refused inputs.
///
/// Under `json` the text goes to stderr and stdout has one `run-finished`
/// object ([`crate::messages`]).
pub fn run_command(args: &RunArgs, json: bool) -> i32 {
    let mut pr = crate::messages::Printer::new(json);
    let mut report = None;
    let code = run_printed(args, &mut pr, &mut report);
    if json {
        crate::messages::emit(
            "run-finished",
            crate::messages::run_finished(args, code, report.as_ref(), &pr),
        );
    }
    code
}

fn run_printed(
    args: &RunArgs,
    pr: &mut crate::messages::Printer,
    out: &mut Option<RunReport>,
) -> i32 {
    let (report, map) = match run(args, pr.json) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    pr.say(summary(&report).trim_end());
    if let Some(map) = &map {
        pr.say(multipliers(map).trim_end());
    }
    let code = if report.fall.is_some() || report.safe_hold {
        1
    } else {
        0
    };
    let written = args.out.as_ref().map(|dir| write_run(dir, &report));
    *out = Some(report);
    match written {
        Some(Ok(files)) => {
            for f in files {
                pr.wrote(&f);
            }
        }
        Some(Err(e)) => {
            eprintln!("error: {e}");
            return 2;
        }
        None => {}
    }
    code
}
