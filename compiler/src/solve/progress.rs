//! The progress of a `compile` on stderr: which solve is running (a coarse
//! pass of `refine`, a round of the adaptive mesh refinement with its node
//! count, a relaxed solve of the failed-solve diagnosis), the backend's
//! latest iteration with the residuals it reports (IPOPT: `inf_pr`,
//! `inf_du` and the barrier parameter `mu`; the SQP: its primal and dual
//! infeasibility), and the time since the compile started.
//!
//! On a terminal it is an indicatif spinner line under the iteration log.
//! Where stderr is not a terminal, under `--quiet` or with `CI` set, it is
//! plain lines starting `progress: `: one as each solve starts, one with
//! its last iteration as it ends, and between the two one every
//! [`PLAIN_EVERY`] at most. Under `--message-format json` there is none:
//! the stream's `iteration` and `mesh-round` objects carry the figures.
//!
//! The iterations are read from the solvers' log lines, parsed by
//! [`crate::messages::iteration_fields`] as the message stream's are, so
//! the display and the stream cannot disagree about a column.

use std::io::{IsTerminal, Write};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use humanoid_nlp::LogSink;
use serde_json::Value;

use crate::messages::{iteration_fields, solver_header, split_lines};

/// Plain progress lines between a solve's first and last come at most
/// this often.
pub const PLAIN_EVERY: Duration = Duration::from_secs(5);

/// The solve a compile is running.
#[derive(Clone, Debug, PartialEq)]
pub enum Stage {
    /// Coarse pass `pass` of `of` (`refine`), before the spec's grid.
    Coarse {
        /// From 1.
        pass: usize,
        /// The spec's `refine`.
        of: usize,
        /// Nodes of its grid (all phases).
        nodes: usize,
    },
    /// The solve of mesh round `round` (0: the spec's grid, as the
    /// `mesh-round` objects count), of at most `last` (the spec has a
    /// `mesh_tolerance`; `None`: the spec's grid is the only one).
    Round {
        /// From 0.
        round: usize,
        /// The last round there may be.
        last: Option<usize>,
        /// Nodes of its grid (all phases).
        nodes: usize,
    },
    /// Relaxed solve `k` of `n` of the diagnosis (from 1), of the problem
    /// without `without`, from start `start` of `starts`.
    Relaxed {
        /// From 1.
        k: usize,
        /// Relaxed problems in this step of the diagnosis.
        n: usize,
        /// What the relaxed problem leaves out.
        without: String,
        /// From 1.
        start: usize,
        /// Starting points tried in turn.
        starts: usize,
    },
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Stage::Coarse { pass, of, nodes } => {
                write!(f, "coarse pass {pass} of {of}, {nodes} nodes")
            }
            Stage::Round {
                round,
                last: Some(last),
                nodes,
            } => write!(f, "mesh round {round} of at most {last}, {nodes} nodes"),
            Stage::Round {
                last: None, nodes, ..
            } => write!(f, "the spec's grid, {nodes} nodes"),
            Stage::Relaxed {
                k,
                n,
                without,
                start,
                starts,
            } => write!(
                f,
                "diagnosis: relaxed solve {k} of {n}, without {without}, start {start} of {starts}"
            ),
        }
    }
}

/// Called as each solve starts (see [`Stage`]).
pub type StageHook = Arc<dyn Fn(Stage) + Send + Sync>;

/// One iteration as the backend logged it.
#[derive(Clone, Debug, PartialEq)]
struct Iterate {
    backend: &'static str,
    iteration: u64,
    restoration: bool,
    primal: Option<f64>,
    dual: Option<f64>,
    /// IPOPT's barrier parameter.
    mu: Option<f64>,
}

impl Iterate {
    fn from_fields(backend: &'static str, v: &Value) -> Option<Self> {
        Some(Self {
            backend,
            iteration: v["iteration"].as_u64()?,
            restoration: v["restoration"].as_bool().unwrap_or(false),
            primal: v["primal"].as_f64(),
            dual: v["dual"].as_f64(),
            mu: v["log10_mu"].as_f64().map(|l| 10f64.powf(l)),
        })
    }
}

impl std::fmt::Display for Iterate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let e = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.2e}"));
        let r = if self.restoration {
            " (restoration)"
        } else {
            ""
        };
        write!(f, "iteration {}{r}, ", self.iteration)?;
        if self.backend == "ipopt" {
            write!(
                f,
                "inf_pr {}, inf_du {}, mu {}",
                e(self.primal),
                e(self.dual),
                e(self.mu)
            )
        } else {
            write!(f, "primal {}, dual {}", e(self.primal), e(self.dual))
        }
    }
}

struct State {
    /// Draw a bar (else plain lines).
    wants_bar: bool,
    /// The bar while solves run.
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
    stage: Option<Stage>,
    backend: Option<&'static str>,
    last: Option<Iterate>,
    /// `last` is printed (plain lines).
    shown: bool,
    /// When the next plain iteration line may come.
    next: Instant,
}

impl State {
    fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    fn plain(&self, text: &str) {
        eprintln!("progress: {text}; {:.1} s", self.elapsed());
    }

    /// The bar's message, or a plain line of the stage and its last
    /// iteration.
    fn show(&mut self) {
        let stage = self.stage.as_ref().map_or(String::new(), Stage::to_string);
        let text = match &self.last {
            Some(it) => format!("{stage}: {it}"),
            None => stage,
        };
        if self.wants_bar && self.bar.is_none() {
            self.bar = Some(new_bar(self.start.elapsed()));
        }
        match &self.bar {
            Some(b) => b.set_message(text),
            None => {
                self.plain(&text);
                self.shown = true;
                self.next = Instant::now() + PLAIN_EVERY;
            }
        }
    }

    /// Plain lines: the last iteration of the solve that ends.
    fn flush(&mut self) {
        if !self.wants_bar && self.last.is_some() && !self.shown {
            self.show();
        }
    }

    fn line(&mut self, text: &str, forward: bool) {
        if forward {
            match &self.bar {
                Some(b) => b.println(text),
                None => eprintln!("{text}"),
            }
        }
        if let Some(b) = solver_header(text) {
            self.backend = Some(b);
            return;
        }
        let Some(b) = self.backend else { return };
        if let Some(it) = iteration_fields(b, text)
            .as_ref()
            .and_then(|v| Iterate::from_fields(b, v))
        {
            self.last = Some(it);
            self.shown = false;
            if self.wants_bar || Instant::now() >= self.next {
                self.show();
            }
        }
    }
}

/// A spinner whose clock starts at `elapsed`.
fn new_bar(elapsed: Duration) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new_spinner().with_elapsed(elapsed);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg} [{elapsed}]") {
        b.set_style(style);
    }
    b.enable_steady_tick(Duration::from_millis(120));
    b
}

/// The progress display of one compile (see the module docs). Clones
/// share it.
#[derive(Clone)]
pub struct Progress {
    state: Arc<Mutex<State>>,
}

impl Progress {
    /// A display that is a bar when `bar` holds and stderr is a terminal
    /// outside CI, plain lines otherwise.
    pub fn new(bar: bool) -> Self {
        let now = Instant::now();
        Self {
            state: Arc::new(Mutex::new(State {
                wants_bar: bar
                    && std::io::stderr().is_terminal()
                    && std::env::var_os("CI").is_none(),
                bar: None,
                start: now,
                stage: None,
                backend: None,
                last: None,
                shown: true,
                next: now,
            })),
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A log sink for the solvers: it reads their iteration lines and,
    /// when `forward` holds, prints them (above the bar).
    pub fn log(&self, forward: bool) -> LogSink {
        Arc::new(Mutex::new(Reader {
            progress: self.clone(),
            buf: Vec::new(),
            forward,
        }))
    }

    /// A solve starts: the last iteration of the one before (plain lines),
    /// then the new stage.
    pub fn stage(&self, stage: Stage) {
        let mut s = self.lock();
        s.flush();
        s.stage = Some(stage);
        s.last = None;
        s.show();
    }

    /// [`Progress::stage`] as a hook for the solves.
    pub fn hook(&self) -> StageHook {
        let p = self.clone();
        Arc::new(move |stage| p.stage(stage))
    }

    /// The solves ended: the last iteration (plain lines); the bar is
    /// cleared, and the next stage draws a new one.
    pub fn finish(&self) {
        let mut s = self.lock();
        s.flush();
        if let Some(b) = s.bar.take() {
            b.finish_and_clear();
        }
        s.stage = None;
        s.last = None;
    }
}

/// The log sink of [`Progress::log`].
struct Reader {
    progress: Progress,
    buf: Vec<u8>,
    forward: bool,
}

impl Write for Reader {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        let forward = self.forward;
        let progress = &self.progress;
        split_lines(&mut self.buf, data, |line| {
            progress.lock().line(line, forward)
        });
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stages read as the progress lines print them; an IPOPT line's
    /// residuals and barrier parameter land in the iterate.
    #[test]
    fn stages_and_iterates_read_as_printed() {
        let round = Stage::Round {
            round: 2,
            last: Some(6),
            nodes: 46,
        };
        assert_eq!(round.to_string(), "mesh round 2 of at most 6, 46 nodes");
        let relaxed = Stage::Relaxed {
            k: 3,
            n: 9,
            without: "`reach` (leg reach)".into(),
            start: 1,
            starts: 3,
        };
        assert_eq!(
            relaxed.to_string(),
            "diagnosis: relaxed solve 3 of 9, without `reach` (leg reach), start 1 of 3"
        );
        let line = "  7r  2.81057376e3  1.117e1  5.750e0   -9.00  2.856e1  6.285e-2  4.589e-2   1    0.1454";
        let v = iteration_fields("ipopt", line).expect("an IPOPT line");
        let it = Iterate::from_fields("ipopt", &v).expect("an iterate");
        assert_eq!(
            it.to_string(),
            "iteration 7 (restoration), inf_pr 1.12e1, inf_du 5.75e0, mu 1.00e-9"
        );
    }
}
