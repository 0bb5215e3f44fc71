//! Emission: a solved half stride written out as files a robotics engineer
//! reads and a robot runs.
//!
//! [`write_all`] writes into one directory:
//!
//! | file | what | module |
//! |---|---|---|
//! | `solution.json` | the [`SolvedGait`] itself (serde); a spec's `initial_guess "solution.json"` restarts from it | here |
//! | `trajectory.csv` | time, `q`, `v`, `tau` by URDF name, contact wrenches, CoP, FRI per foot, ZMP, GCoM; rows at the grid nodes (`kind = node`) and resampled at the control rate (`kind = control`) | [`table`] |
//! | `report.md` | status, iterations, time, KKT residuals, cost terms, worst violation per constraint block with its spec line, NLP dimensions, grid, and the 1 kHz verification ([`crate::verify`]) | [`report`] |
//! | `joint_angles.svg`, `velocities.svg`, `torques.svg` | joint angles, velocities and torques over two strides (the half stride unrolled through the mirror map, [`unroll`]), one panel per joint pair, bounds dashed | [`plot`] |
//! | `ground.svg` | the ground plane over two steps: sole outlines, GCoM, ZMP and per-foot FRI where the foot's normal force is above 5 % of the weight (the paper's Fig. 2); for a planar robot the ground line against time | [`plot`] |
//! | `contact.svg` | over two strides: each cost term's integrand, each foot's friction-cone margin and normal force | [`plot`] |
//! | `report.html` | `report.md`'s headings and tables as HTML with the plots inline (self-contained) | [`report`] |
//! | `animation.html` | the robot as a stick figure from the URDF kinematics walking two strides in side, front and top views, with play/pause and a time slider (self-contained: inline script and style, nothing fetched) | [`animation`] |
//! | `program.json`, `program.bin` | the `humanoid_runtime::Program` (full stride unrolled through the mirror map) | [`program`] |
//!
//! # Derived quantities (paper Sect. 4.1)
//!
//! For a foot in contact with world-frame wrench `(F, T)` about its sole
//! reference point `p_r` the FRI point is (eq. 3)
//!
//! ```text
//!   p_f = [p_r,x − T_y/F_z,  p_r,y + T_x/F_z]
//! ```
//!
//! ([`crate::solve::fri`]). The CoP is the centre of the normal pressure and
//! therefore lies in the sole: it equals the FRI point while that point is
//! inside the sole, and is the nearest sole point otherwise (the foot is
//! then about to rotate about that edge, Goswami's FRI argument). Soles are
//! taken as axis-aligned rectangles `l_x × l_y` centred on `p_r` (the
//! solved gait keeps no offset of `p_r` in the sole; by default `p_r` is
//! the sole's centre): the foot-placement constraint keeps stance feet flat
//! and pointing along world x. A point foot's CoP is its contact point. The
//! ZMP is eq. 3 for the net wrench about the world origin; the GCoM is
//! `(c_x, c_y)`.
//!
//! # Determinism
//!
//! Every file is a function of its inputs only: no clocks, no hash-map
//! orders, floats printed by round-trip shortest formatting
//! ([`fmt_num`]). The same solved gait, problem and spec give the same bytes.

pub mod animation;
pub mod export;
pub mod plot;
pub mod program;
pub mod report;
pub mod run;
pub mod table;
pub mod unroll;

use std::path::{Path, PathBuf};

use crate::ir::Problem;
use crate::solve::{FootShape, SolvedGait};
use crate::verify::Verification;

pub use program::{DEFAULT_CONTROL_RATE_HZ, build_program, model_options};

/// Everything that can go wrong writing the outputs.
#[derive(Debug, thiserror::Error)]
pub enum EmitError {
    /// A file could not be read or written.
    #[error("cannot access `{path}`: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Serialising or parsing JSON failed.
    #[error("JSON of `{path}`: {message}")]
    Json {
        /// The file.
        path: PathBuf,
        /// What serde_json said.
        message: String,
    },
    /// Drawing a plot failed.
    #[error("cannot draw `{file}`: {message}")]
    Plot {
        /// The SVG file.
        file: String,
        /// What plotters said.
        message: String,
    },
    /// The solved gait does not fit the problem (a joint without a
    /// coordinate, a phase without nodes, ...).
    #[error("solved gait does not match the problem: {0}")]
    Mismatch(String),
    /// The spec asks for phase tracking, and the solved gait's phase
    /// variable does not increase strictly over the half stride.
    #[error("cannot index the references by phase: {0}")]
    Tracking(String),
    /// The runtime refused the program.
    #[error("cannot build the runtime program: {0}")]
    Program(#[from] humanoid_runtime::ProgramError),
}

/// The spec a solved gait came from, for the report and the program's
/// spec hash.
#[derive(Clone, Copy, Debug)]
pub struct SpecInput<'a> {
    /// Spec file as the user named it (shown in the report).
    pub path: &'a Path,
    /// Its source text (hashed into the program).
    pub source: &'a str,
}

/// The files written by [`write_all`], in writing order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Emitted {
    /// Paths of the files written.
    pub files: Vec<PathBuf>,
}

/// File names inside the output directory.
pub mod files {
    /// The solved gait (JSON).
    pub const SOLUTION: &str = "solution.json";
    /// Node and control-rate samples (CSV).
    pub const TRAJECTORY: &str = "trajectory.csv";
    /// The solve report (Markdown).
    pub const REPORT: &str = "report.md";
    /// Joint angles over time.
    pub const JOINT_ANGLES: &str = "joint_angles.svg";
    /// Joint velocities over time.
    pub const VELOCITIES: &str = "velocities.svg";
    /// Joint torques over time.
    pub const TORQUES: &str = "torques.svg";
    /// Ground-plane picture (paper Fig. 2).
    pub const GROUND: &str = "ground.svg";
    /// Cost integrands, friction-cone margins and normal forces over time.
    pub const CONTACT: &str = "contact.svg";
    /// The report as a self-contained HTML page with the plots inline.
    pub const REPORT_HTML: &str = "report.html";
    /// The robot walking two strides (self-contained HTML).
    pub const ANIMATION: &str = "animation.html";
    /// Runtime program, readable form.
    pub const PROGRAM_JSON: &str = "program.json";
    /// Runtime program, compact binary.
    pub const PROGRAM_BIN: &str = "program.bin";
}

/// Writes every output of `solved` (for the checked problem `ir` and its
/// spec) into `dir`, creating it if needed.
///
/// The URDF is read from `ir.robot.urdf` for the program's model hash. The
/// files are written in the order of the module table; the program comes
/// last, so that when the runtime refuses it (e.g. a half stride that is
/// not periodic within [`program::PERIODICITY_TOLERANCE`]) the solution,
/// trajectory, report and plots are already on disk and the error says why.
/// With a [`Verification`], `report.md` ends with its section.
pub fn write_all(
    dir: &Path,
    solved: &SolvedGait,
    ir: &Problem,
    spec: SpecInput<'_>,
    verification: Option<&Verification>,
) -> Result<Emitted, EmitError> {
    let mut out = Emitted::open(dir)?;
    let rate = program::control_rate(ir);
    let mut put = |name: &str, bytes: &[u8]| out.put(dir, name, bytes);
    put(
        files::SOLUTION,
        solution_json(&verified(solved, verification))?.as_bytes(),
    )?;
    put(
        files::TRAJECTORY,
        table::trajectory_csv(solved, rate).as_bytes(),
    )?;
    let md = report::report_md(solved, spec.path, rate, verification);
    put(files::REPORT, md.as_bytes())?;
    let plots = [
        (
            files::JOINT_ANGLES,
            plot::joint_angles_svg(solved, ir, rate)?,
        ),
        (files::VELOCITIES, plot::velocities_svg(solved, ir, rate)?),
        (files::TORQUES, plot::torques_svg(solved, ir, rate)?),
        (files::GROUND, plot::ground_svg(solved, ir, rate)?),
        (files::CONTACT, plot::contact_svg(solved, ir, rate)?),
    ];
    for (name, svg) in &plots {
        put(name, svg.as_bytes())?;
    }
    let inline: Vec<(&str, &str)> = plots.iter().map(|(n, s)| (*n, s.as_str())).collect();
    put(
        files::REPORT_HTML,
        report::report_html(&md, &inline).as_bytes(),
    )?;
    put(
        files::ANIMATION,
        animation::animation_html(solved, ir, rate)?.as_bytes(),
    )?;
    let urdf = std::fs::read(&ir.robot.urdf).map_err(|source| EmitError::Io {
        path: ir.robot.urdf.clone(),
        source,
    })?;
    let prog = build_program(solved, ir, spec.source.as_bytes(), &urdf)?;
    put(files::PROGRAM_JSON, prog.to_json()?.as_bytes())?;
    put(files::PROGRAM_BIN, &prog.to_binary()?)?;
    Ok(out)
}

/// Writes what a compile that has not finished leaves: `solution.json`
/// (an `initial_guess` for the next compile) and `report.md`, headed by
/// `why` (what happened; no program is written).
pub fn write_partial(
    dir: &Path,
    solved: &SolvedGait,
    ir: &Problem,
    spec: &Path,
    verification: Option<&Verification>,
    why: &str,
) -> Result<Emitted, EmitError> {
    let mut out = Emitted::open(dir)?;
    let rate = program::control_rate(ir);
    let report = report::report_md(solved, spec, rate, verification);
    let report = match report.split_once('\n') {
        Some((title, rest)) => {
            format!("{title}\n\n**Partial result.** {why} No program was written.\n{rest}")
        }
        None => report,
    };
    out.put(
        dir,
        files::SOLUTION,
        solution_json(&verified(solved, verification))?.as_bytes(),
    )?;
    out.put(dir, files::REPORT, report.as_bytes())?;
    Ok(out)
}

impl Emitted {
    /// Creates `dir` (and its parents) for the files to come.
    fn open(dir: &Path) -> Result<Self, EmitError> {
        std::fs::create_dir_all(dir).map_err(|source| EmitError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        Ok(Emitted { files: Vec::new() })
    }

    /// Writes `bytes` to `dir/name` and records the path.
    fn put(&mut self, dir: &Path, name: &str, bytes: &[u8]) -> Result<(), EmitError> {
        let path = dir.join(name);
        std::fs::write(&path, bytes).map_err(|source| EmitError::Io {
            path: path.clone(),
            source,
        })?;
        self.files.push(path);
        Ok(())
    }
}

/// `solved` with the verification's least distances
/// ([`SolvedGait::clearances`]), for `solution.json`.
fn verified<'a>(
    solved: &'a SolvedGait,
    verification: Option<&Verification>,
) -> std::borrow::Cow<'a, SolvedGait> {
    match verification {
        Some(v) if !v.clearances.is_empty() => {
            let mut s = solved.clone();
            s.clearances = v.clearances.clone();
            std::borrow::Cow::Owned(s)
        }
        _ => std::borrow::Cow::Borrowed(solved),
    }
}

/// `solution.json`: the solved gait, pretty-printed, newline-terminated.
pub fn solution_json(solved: &SolvedGait) -> Result<String, EmitError> {
    let mut s = serde_json::to_string_pretty(solved).map_err(|e| EmitError::Json {
        path: PathBuf::from(files::SOLUTION),
        message: e.to_string(),
    })?;
    s.push('\n');
    Ok(s)
}

/// Reads a `solution.json` written by [`write_all`].
pub fn read_solution(path: &Path) -> Result<SolvedGait, EmitError> {
    let text = std::fs::read_to_string(path).map_err(|source| EmitError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| EmitError::Json {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// A float as text that parses back to the same value: shortest
/// round-trip decimal for `1e-4 ≤ |x| < 1e7` (and zero, without a sign),
/// shortest round-trip scientific otherwise; `nan`, `inf`, `-inf` for the
/// non-finite.
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else if (1e-4..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// CoP of foot `foot` (index into `solved.robot.feet`) for the FRI point
/// `fri` and sole reference point `p_r` (see the module docs): the FRI point
/// clamped to the sole rectangle, or the contact point of a point foot.
/// World frame, on the ground \[m\].
pub fn cop(solved: &SolvedGait, foot: usize, p_r: [f64; 3], fri: [f64; 3]) -> [f64; 2] {
    match solved.robot.feet.get(foot).map(|f| &f.shape) {
        Some(FootShape::Flat { length, width }) => [
            fri[0].clamp(p_r[0] - 0.5 * length, p_r[0] + 0.5 * length),
            fri[1].clamp(p_r[1] - 0.5 * width, p_r[1] + 0.5 * width),
        ],
        _ => [p_r[0], p_r[1]],
    }
}
