//! `humanoidc export --mjcf PROGRAM [--urdf URDF] -o FILE.xml [--steps N]
//! [--moving-start]`: the robot a program runs on as a MuJoCo model, and
//! the walker's setpoints to replay the program in MuJoCo with
//! (`humanoid_runtime::mjcf`).
//!
//! Written: `FILE.xml` (the MJCF: bodies, full inertias, armature, joint
//! limits, soles or foot spheres, floor, friction, start keyframes) and
//! `FILE.replay.json` (drives, setpoints at the control rate for `--steps`
//! half strides, the run's bounds) beside it, which
//! `tests/mujoco/replay.py FILE.xml` plays. The robot is the URDF the
//! program embeds, with its root; `--urdf` checks a URDF against it, as
//! for `humanoidc run` ([`super::run::load_inputs`]).

use std::path::PathBuf;

use super::run::{RunArgs, load_inputs};

/// Arguments of `humanoidc export`.
#[derive(Clone, Debug)]
pub struct ExportArgs {
    /// The program, URDF, steps and start (the fields `humanoidc run`
    /// shares; no output directory, perturbation or teach-in file).
    pub run: RunArgs,
    /// The MJCF file to write.
    pub out: PathBuf,
}

/// The replay file written beside the MJCF `xml`: `X.xml` -> `X.replay.json`.
pub fn replay_path(xml: &std::path::Path) -> PathBuf {
    xml.with_extension("replay.json")
}

/// Runs the command; returns the exit code: 0 when written, 2 for
/// unreadable or refused inputs and unwritable outputs.
pub fn export_command(args: &ExportArgs) -> i32 {
    match export(args) {
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn export(args: &ExportArgs) -> Result<Vec<PathBuf>, String> {
    let i = load_inputs(&args.run)?;
    let e = humanoid_runtime::mjcf::export(&i.model, &i.program, &i.options)
        .map_err(|e| e.to_string())?;
    let write = |path: &PathBuf, text: &str| {
        std::fs::write(path, text).map_err(|e| format!("cannot write `{}`: {e}", path.display()))
    };
    // As `compile -o` does for its directory, the output's directory is
    // made when missing.
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    }
    write(&args.out, &e.mjcf)?;
    let path = replay_path(&args.out);
    let json = serde_json::to_string(&e.replay).map_err(|e| e.to_string())?;
    write(&path, &json)?;
    Ok(vec![args.out.clone(), path])
}
