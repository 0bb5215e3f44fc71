//! `humanoidc teach PROGRAM --sim [--urdf URDF] -o teach.toml [--keys FILE]
//! [--pause-every S] [--steps N] [--perturb FILE]`: teach-in (paper
//! Sect. 6.3) on the simulated robot.
//!
//! The program walks in closed loop (as `humanoidc run`); every
//! `--pause-every` seconds of program time the simulation stops and the
//! operator nudges the offsets at that stride time with keys. The default
//! is 9/8 of the stride period, so that successive pauses fall an eighth of
//! the stride later each time and cover eight stride times; a value that
//! brings pauses back to stride times already paused at is warned about,
//! since the edits of such pauses merge into one keyframe.
//!
//! | key | effect |
//! |---|---|
//! | `a` / `d` | hip shift left (+y) / right (−y) by 2 mm |
//! | `w` / `s` | hip shift forward (+x) / back (−x) by 2 mm |
//! | `n` / `p` | select the next / previous program joint |
//! | `+` (or `=`) / `-` | selected joint offset +0.01 / −0.01 rad |
//! | Enter or space | resume |
//! | `q` | stop the session |
//!
//! A pause in which an offset changed records a keyframe (the whole offset
//! state at that stride time, `humanoid_runtime::teach`), which the walker
//! applies from then on. At the end the recording is written to the `-o`
//! file; `humanoidc run --teach FILE` applies it.
//!
//! Keys come from the terminal (raw mode, crossterm) or, with `--keys FILE`,
//! from a file: one line per pause, holding that pause's keys as the same
//! characters (spaces ignored; `#` starts a comment; the end of the line
//! resumes; an empty line resumes unchanged). Pauses after the last line
//! resume unchanged. Without a terminal on standard input and output and
//! without `--keys` the command refuses to start.

use std::collections::{BTreeMap, VecDeque};
use std::fmt::Write as _;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};

use humanoid_runtime::Program;
use humanoid_runtime::sim::run::run_model_paused;
use humanoid_runtime::sim::{PauseAction, PauseHandler, PauseState, RunReport};
use humanoid_runtime::teach::{TeachIn, prepare_hip_tasks};
use humanoid_runtime::walker::Walker;

use crate::emit::run::{RunArgs, load_inputs, summary};

/// Hip shift per key (m).
pub const HIP_STEP: f64 = 0.002;

/// Joint offset per key (rad).
pub const JOINT_STEP: f64 = 0.01;

/// An operator key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// Hip shift +y.
    HipLeft,
    /// Hip shift −y.
    HipRight,
    /// Hip shift +x.
    HipForward,
    /// Hip shift −x.
    HipBack,
    /// Select the next joint.
    NextJoint,
    /// Select the previous joint.
    PrevJoint,
    /// Selected joint +[`JOINT_STEP`].
    JointUp,
    /// Selected joint −[`JOINT_STEP`].
    JointDown,
    /// Resume walking.
    Resume,
    /// Stop the session.
    Quit,
}

impl Key {
    /// The key of character `c` (terminal and keys file alike).
    pub fn of(c: char) -> Option<Self> {
        Some(match c {
            'a' => Self::HipLeft,
            'd' => Self::HipRight,
            'w' => Self::HipForward,
            's' => Self::HipBack,
            'n' => Self::NextJoint,
            'p' => Self::PrevJoint,
            '+' | '=' => Self::JointUp,
            '-' => Self::JointDown,
            ' ' | '\n' | '\r' => Self::Resume,
            'q' => Self::Quit,
            _ => return None,
        })
    }
}

/// Parses a keys file: the keys of each pause (see the module docs).
pub fn parse_keys(text: &str) -> Result<Vec<Vec<Key>>, String> {
    let mut pauses = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let mut keys = Vec::new();
        for (col, c) in line.chars().enumerate() {
            if c.is_whitespace() {
                continue;
            }
            keys.push(Key::of(c).ok_or_else(|| {
                format!(
                    "line {}, column {}: unknown key {c:?} (keys: a d w s n p + - q)",
                    i + 1,
                    col + 1
                )
            })?);
        }
        pauses.push(keys);
    }
    Ok(pauses)
}

/// Where the keys come from.
enum Source {
    File(VecDeque<Vec<Key>>),
    Terminal,
}

/// The teach-in session: the pause handler of the closed-loop run.
pub struct Session {
    program: Program,
    teach: TeachIn,
    selected: usize,
    source: Source,
    /// One line per pause (printed, and kept for the caller).
    pub log: Vec<String>,
    /// The first error (ends the session).
    pub error: Option<String>,
}

impl Session {
    /// A session on `program` (its foot tasks prepared) reading keys from
    /// `keys` (per pause), or from the terminal when `None`.
    pub fn new(program: Program, keys: Option<Vec<Vec<Key>>>) -> Self {
        Self {
            teach: TeachIn::new(&program),
            program,
            selected: 0,
            source: keys.map_or(Source::Terminal, |k| Source::File(k.into())),
            log: Vec::new(),
            error: None,
        }
    }

    /// The recording so far.
    pub fn teach_in(&self) -> &TeachIn {
        &self.teach
    }

    fn status(&self, s: &PauseState, hip: [f64; 2], joints: &BTreeMap<String, f64>) -> String {
        let name = &self.program.joints[self.selected].name;
        let mut o = String::new();
        let _ = write!(
            o,
            "pause t = {:.3} s (stride {:.3} s, {} steps): roll {:+.4} rad (mean {:+.4}), lateral {:+.4} m | hip [{:+.4}, {:+.4}] m | {} {:+.3} rad",
            s.t,
            s.stride_time,
            s.steps,
            s.roll,
            s.mean_roll,
            s.lateral,
            hip[0],
            hip[1],
            name,
            joints.get(name).copied().unwrap_or(0.0)
        );
        o
    }

    /// Applies `key` to the offsets; returns whether an offset changed.
    fn press(&mut self, key: Key, hip: &mut [f64; 2], joints: &mut BTreeMap<String, f64>) -> bool {
        let n = self.program.joints.len();
        let name = self.program.joints[self.selected].name.clone();
        match key {
            Key::HipLeft => hip[1] += HIP_STEP,
            Key::HipRight => hip[1] -= HIP_STEP,
            Key::HipForward => hip[0] += HIP_STEP,
            Key::HipBack => hip[0] -= HIP_STEP,
            Key::JointUp => *joints.entry(name).or_insert(0.0) += JOINT_STEP,
            Key::JointDown => *joints.entry(name).or_insert(0.0) -= JOINT_STEP,
            Key::NextJoint => {
                self.selected = (self.selected + 1) % n;
                return false;
            }
            Key::PrevJoint => {
                self.selected = (self.selected + n - 1) % n;
                return false;
            }
            Key::Resume | Key::Quit => return false,
        }
        true
    }

    /// Reads keys from the terminal until resume or quit, echoing the
    /// status after each.
    fn terminal_keys(
        &mut self,
        s: &PauseState,
        hip: &mut [f64; 2],
        joints: &mut BTreeMap<String, f64>,
    ) -> Result<(bool, bool), String> {
        use crossterm::event::{Event, KeyCode, KeyEventKind, read};
        use crossterm::terminal::{disable_raw_mode, enable_raw_mode};
        enable_raw_mode().map_err(|e| format!("cannot put the terminal in raw mode: {e}"))?;
        let mut changed = false;
        let mut out = std::io::stdout();
        let result = loop {
            let _ = write!(out, "\r{}\x1b[K", self.status(s, *hip, joints));
            let _ = out.flush();
            let ev = match read() {
                Ok(ev) => ev,
                Err(e) => break Err(format!("cannot read a key: {e}")),
            };
            let Event::Key(k) = ev else { continue };
            if k.kind != KeyEventKind::Press {
                continue;
            }
            let key = match k.code {
                KeyCode::Enter => Some(Key::Resume),
                KeyCode::Esc => Some(Key::Quit),
                KeyCode::Char(c) => Key::of(c),
                _ => None,
            };
            match key {
                Some(Key::Resume) => break Ok((changed, false)),
                Some(Key::Quit) => break Ok((changed, true)),
                Some(key) => changed |= self.press(key, hip, joints),
                None => {}
            }
        };
        let _ = disable_raw_mode();
        let _ = writeln!(out);
        result
    }
}

impl PauseHandler for Session {
    fn pause(&mut self, s: &PauseState, walker: &mut Walker) -> PauseAction {
        // The recording's stride time (a pause at t = T reads 0, not T).
        let s = &PauseState {
            stride_time: self.teach.stride_time(s.t),
            ..*s
        };
        let (mut hip, mut joints) = self.teach.offsets_at(s.stride_time);
        let (changed, quit) = match &mut self.source {
            Source::File(lines) => {
                let keys = lines.pop_front().unwrap_or_default();
                let mut changed = false;
                let mut quit = false;
                for key in keys {
                    if key == Key::Quit {
                        quit = true;
                        break;
                    }
                    if key == Key::Resume {
                        break;
                    }
                    changed |= self.press(key, &mut hip, &mut joints);
                }
                (changed, quit)
            }
            Source::Terminal => match self.terminal_keys(s, &mut hip, &mut joints) {
                Ok(r) => r,
                Err(e) => {
                    self.error = Some(e);
                    return PauseAction::Stop;
                }
            },
        };
        if changed {
            self.teach.record(s.t, hip, &joints);
            let mut p = self.program.clone();
            let applied = self
                .teach
                .apply(&mut p, None)
                .map_err(|e| e.to_string())
                .and_then(|()| {
                    walker
                        .set_teach_in(&p.compensation)
                        .map_err(|e| e.to_string())
                });
            if let Err(e) = applied {
                self.error = Some(e);
                return PauseAction::Stop;
            }
        }
        let line = format!(
            "{}{}",
            self.status(s, hip, &joints),
            if changed { " (recorded)" } else { "" }
        );
        if matches!(self.source, Source::File(_)) {
            println!("{line}");
        }
        self.log.push(line);
        if quit {
            PauseAction::Stop
        } else {
            PauseAction::Resume
        }
    }
}

/// Arguments of `humanoidc teach`.
#[derive(Clone, Debug)]
pub struct TeachArgs {
    /// Program, URDF, steps, perturbation (as `humanoidc run`; its
    /// `teach` must be `None`: a session records from no offsets).
    pub run: RunArgs,
    /// Where the recording is written.
    pub out: PathBuf,
    /// Keys file (instead of the terminal).
    pub keys: Option<PathBuf>,
    /// Program time between pauses (s); `None`: [`default_pause_every`].
    pub pause_every: Option<f64>,
}

/// The default time between pauses: 9/8 of the stride period.
pub fn default_pause_every(stride_period: f64) -> f64 {
    stride_period * 9.0 / 8.0
}

/// The stride times (s, to the millisecond) of the pauses every `every`
/// seconds over `duration`, and how many of the pauses fall at a stride
/// time an earlier pause had.
pub fn pause_phases(stride_period: f64, duration: f64, every: f64) -> (Vec<f64>, usize) {
    let mut seen: Vec<i64> = Vec::new();
    let mut repeats = 0;
    let mut t = every;
    while t <= duration + 1e-9 {
        let ms = (t.rem_euclid(stride_period) * 1000.0).round() as i64
            % (stride_period * 1000.0).round().max(1.0) as i64;
        if seen.contains(&ms) {
            repeats += 1;
        } else {
            seen.push(ms);
        }
        t += every;
    }
    let mut phases: Vec<f64> = seen.iter().map(|&ms| ms as f64 / 1000.0).collect();
    phases.sort_by(f64::total_cmp);
    (phases, repeats)
}

/// The keys of each pause from the keys file `keys`, or `None` for the
/// terminal; an error without a keys file when `terminal` is false (no
/// terminal on standard input and output).
pub fn key_source(keys: Option<&Path>, terminal: bool) -> Result<Option<Vec<Vec<Key>>>, String> {
    match keys {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read keys file `{}`: {e}", p.display()))?;
            Ok(Some(
                parse_keys(&text).map_err(|e| format!("`{}`: {e}", p.display()))?,
            ))
        }
        None if terminal => Ok(None),
        None => Err(
            "teach-in reads keys from a terminal, and standard input or output is not one: give a keys file (--keys FILE)"
                .into(),
        ),
    }
}

/// Runs the session; returns the recording, the run report and the
/// pause log.
pub fn teach(args: &TeachArgs) -> Result<(TeachIn, RunReport, Vec<String>), String> {
    if let Some(every) = args.pause_every
        && !(every.is_finite() && every > 0.0)
    {
        return Err(format!("--pause-every {every} is not a positive time"));
    }
    let terminal = std::io::stdin().is_terminal() && std::io::stdout().is_terminal();
    let keys = key_source(args.keys.as_deref(), terminal)?;
    let mut inputs = load_inputs(&args.run)?;
    let stride = inputs.program.stride_period;
    let every = args
        .pause_every
        .unwrap_or_else(|| default_pause_every(stride));
    let duration = args.run.steps as f64 * stride / 2.0;
    let (phases, repeats) = pause_phases(stride, duration, every);
    if repeats > 0 {
        eprintln!(
            "warning: pauses every {every} s fall at only {} stride time(s) of the {stride} s stride ({}); {repeats} pause(s) come back to a stride time already paused at, and edits there merge into one keyframe (the default, 9/8 of the stride, spreads them)",
            phases.len(),
            phases
                .iter()
                .map(|t| format!("{t:.3} s"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    prepare_hip_tasks(&mut inputs.program, Some(&inputs.model), [true, true])
        .map_err(|e| e.to_string())?;
    let mut session = Session::new(inputs.program.clone(), keys);
    let report = run_model_paused(
        &inputs.program,
        inputs.model,
        &inputs.options,
        Some((every, &mut session)),
    )
    .map_err(|e| e.to_string())?;
    if let Some(e) = session.error {
        return Err(e);
    }
    Ok((session.teach, report, session.log))
}

/// Runs the command; returns the exit code: 0 when the recording was
/// written and the robot did not fall, 1 when it fell or held (the
/// recording is still written), 2 for unreadable or refused inputs.
pub fn teach_command(args: &TeachArgs) -> i32 {
    let (teach, report, _) = match teach(args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    print!("{}", summary(&report));
    if let Err(e) = std::fs::write(&args.out, teach.to_toml()) {
        eprintln!("error: cannot write `{}`: {e}", args.out.display());
        return 2;
    }
    println!(
        "  wrote {} ({} keyframes)",
        args.out.display(),
        teach.keyframes.len()
    );
    if report.fall.is_some() || report.safe_hold {
        1
    } else {
        0
    }
}

#[cfg(test)]
mod pause_tests {
    use super::{default_pause_every, pause_phases};

    /// Pausing every stride period comes back to one stride time; the
    /// default spreads ten pauses over eight stride times (9/8 stride).
    #[test]
    fn pauses_every_stride_repeat_and_the_default_spreads_them() {
        let (phases, repeats) = pause_phases(2.0, 20.0, 2.0);
        assert_eq!((phases, repeats), (vec![0.0], 9));
        let every = default_pause_every(2.0);
        assert_eq!(every, 2.25);
        let (phases, repeats) = pause_phases(2.0, 20.0, every);
        assert_eq!(phases.len(), 8, "{phases:?}");
        assert_eq!(repeats, 0);
        assert_eq!(phases[0], 0.0);
        assert_eq!(phases[1], 0.25);
    }
}
