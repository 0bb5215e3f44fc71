//! The machine-readable message stream of `--message-format json`
//! (`check`, `nlp`, `compile`, `run`): one JSON object per line on stdout,
//! cargo's convention. Every object has a `reason` (what it is) and the
//! [`SCHEMA_VERSION`]; the reasons and their fields are documented in
//! `docs/messages.md` and checked against `docs/messages.schema.json`.
//! Under json nothing else goes to stdout: the human lines of a command go
//! to stderr.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};

use crate::diagnostic::{Diagnostic, render_all, to_json};
use crate::source::Sources;

/// The version every object carries as `schema_version`. It changes when
/// a field is removed, renamed or changes its type or meaning; adding a
/// field or a reason keeps it (consumers ignore what they do not know).
pub const SCHEMA_VERSION: u32 = 1;

/// The object of `reason` with `fields` (an object; other values add
/// nothing), as one line of JSON.
pub fn line(reason: &str, fields: Value) -> String {
    let mut m = Map::new();
    m.insert("reason".into(), reason.into());
    m.insert("schema_version".into(), SCHEMA_VERSION.into());
    if let Value::Object(f) = fields {
        m.extend(f);
    }
    Value::Object(m).to_string()
}

/// Prints the object of `reason` with `fields` on stdout.
pub fn emit(reason: &str, fields: Value) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{}", line(reason, fields));
    let _ = out.flush();
}

/// Where a command's output goes: human text on stdout and rendered
/// diagnostics on stderr, or under json the message stream on stdout and
/// the human text on stderr.
pub struct Printer {
    /// Whether the output is the message stream.
    pub json: bool,
    /// The files the command wrote, in order.
    pub files: Vec<PathBuf>,
}

impl Printer {
    /// A printer for `json` or human output.
    pub fn new(json: bool) -> Self {
        Self {
            json,
            files: Vec::new(),
        }
    }

    /// A line of human text.
    pub fn say(&self, text: &str) {
        if self.json {
            eprintln!("{text}");
        } else {
            println!("{text}");
        }
    }

    /// Diagnostics: rendered on stderr, or one `diagnostic` object each.
    pub fn diagnostics(&self, sources: &Sources, ds: &[Diagnostic]) {
        if ds.is_empty() {
            return;
        }
        if self.json {
            let mut out = std::io::stdout().lock();
            for d in ds {
                let _ = writeln!(out, "{}", to_json(sources, d));
            }
            let _ = out.flush();
        } else {
            eprintln!("{}", render_all(sources, ds));
        }
    }

    /// A written file: remembered for the final object and said as
    /// `  wrote PATH`.
    pub fn wrote(&mut self, path: &Path) {
        self.say(&format!("  wrote {}", path.display()));
        self.files.push(path.to_path_buf());
    }

    /// The written files as JSON strings.
    pub fn files_json(&self) -> Value {
        self.files
            .iter()
            .map(|f| Value::from(f.display().to_string()))
            .collect()
    }
}

/// A log sink that turns the solvers' iteration lines into `iteration`
/// objects on stdout. A solver's header line (`humanoid-nlp SQP: …`,
/// `ipopt: …`) starts the next solve of the compile (`solve` counts from
/// 0) and names the backend whose columns the following lines have; the
/// other lines (headers, summaries, QP notes) are dropped.
pub struct IterationSink {
    buf: Vec<u8>,
    solve: Option<usize>,
    backend: Option<&'static str>,
}

impl Default for IterationSink {
    fn default() -> Self {
        Self::new()
    }
}

impl IterationSink {
    /// A sink before any solve.
    pub fn new() -> Self {
        Self {
            buf: Vec::new(),
            solve: None,
            backend: None,
        }
    }

    fn take_line(&mut self, text: &str) {
        let text = text.trim_end();
        if let Some(b) = solver_header(text) {
            self.backend = Some(b);
            self.solve = Some(self.solve.map_or(0, |s| s + 1));
            return;
        }
        if let (Some(b), Some(solve)) = (self.backend, self.solve)
            && let Some(fields) = iteration_fields(b, text)
        {
            let mut m = Map::new();
            m.insert("solve".into(), solve.into());
            m.insert("backend".into(), b.into());
            if let Value::Object(f) = fields {
                m.extend(f);
            }
            emit("iteration", Value::Object(m));
        }
    }
}

impl Write for IterationSink {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        let mut buf = std::mem::take(&mut self.buf);
        split_lines(&mut buf, data, |line| self.take_line(line));
        self.buf = buf;
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Appends `data` to `buf` and hands every complete line (without its
/// newline) to `line`; the unfinished rest stays in `buf`. Log sinks get
/// their text in pieces of any size.
pub fn split_lines(buf: &mut Vec<u8>, data: &[u8], mut line: impl FnMut(&str)) {
    buf.extend_from_slice(data);
    while let Some(i) = buf.iter().position(|&b| b == b'\n') {
        let l: Vec<u8> = buf.drain(..=i).collect();
        line(&String::from_utf8_lossy(&l[..l.len() - 1]));
    }
}

/// The backend whose iteration table a solver's header line starts
/// (`humanoid-nlp SQP: …`, `ipopt: …`), `None` for any other line.
pub fn solver_header(text: &str) -> Option<&'static str> {
    if text.starts_with("humanoid-nlp SQP:") {
        Some("sqp")
    } else if text.starts_with("ipopt:") {
        Some("ipopt")
    } else {
        None
    }
}

/// The fields of an iteration line of `backend`'s table, `None` for a line
/// that is not one. The columns are those of the SQP's table (`iter
/// objective primal dual step merit qpit time delta mu rho`) and of the
/// IPOPT backend's (`iter[r] objective inf_pr inf_du lg(mu) ||d|| alpha_du
/// alpha_pr ls time`, `r` marking the restoration phase).
pub fn iteration_fields(backend: &str, text: &str) -> Option<Value> {
    let cols: Vec<&str> = text.split_whitespace().collect();
    let num = |i: usize| -> Option<f64> { cols.get(i)?.parse::<f64>().ok() };
    let int = |i: usize| -> Option<u64> { cols.get(i)?.parse::<u64>().ok() };
    match backend {
        "sqp" if cols.len() == 11 => Some(json!({
            "iteration": int(0)?,
            "objective": num(1)?,
            "primal": num(2)?,
            "dual": num(3)?,
            "step": num(4)?,
            "merit": num(5)?,
            "qp_iterations": int(6)?,
            "time": num(7)?,
            "delta": num(8)?,
            "mu": num(9)?,
            "rho": num(10)?,
        })),
        "ipopt" if cols.len() == 10 => {
            let (it, restoration) = match cols[0].strip_suffix('r') {
                Some(n) => (n, true),
                None => (cols[0], false),
            };
            Some(json!({
                "iteration": it.parse::<u64>().ok()?,
                "restoration": restoration,
                "objective": num(1)?,
                "primal": num(2)?,
                "dual": num(3)?,
                "log10_mu": num(4)?,
                "step_norm": num(5)?,
                "alpha_dual": num(6)?,
                "alpha_primal": num(7)?,
                "line_search_trials": int(8)?,
                "time": num(9)?,
            }))
        }
        _ => None,
    }
}

/// The `mesh-round` object of round `index` of the adaptive mesh
/// refinement, on the grid of phases `phases` with tolerance `tolerance`.
pub fn mesh_round(
    index: usize,
    round: &crate::solve::mesh::MeshRound,
    phases: &[String],
    tolerance: f64,
) -> Value {
    let measured = round.failed.is_none();
    json!({
        "round": index,
        "nodes": round.nodes,
        "total_nodes": round.nodes.iter().sum::<usize>(),
        "iterations": round.iterations,
        "seconds": round.seconds,
        "worst": measured.then_some(round.worst),
        "worst_phase": measured.then(|| phases.get(round.at.0).cloned()).flatten(),
        "worst_interval": measured.then_some(round.at.1),
        "above": measured.then_some(round.above),
        "tolerance": tolerance,
        "failed": round.failed,
    })
}

/// The fields of `run-finished`: the program, the exit code, what the
/// closed-loop run measured (`null` when it could not run) and the files
/// written.
pub fn run_finished(
    args: &crate::emit::run::RunArgs,
    code: i32,
    report: Option<&humanoid_runtime::sim::RunReport>,
    pr: &Printer,
) -> Value {
    let run = report.map(|r| {
        json!({
            "steps_requested": r.steps_requested,
            "steps_completed": r.steps_completed,
            "duration": r.duration,
            "distance": r.distance,
            "lateral": r.lateral,
            "fall": r.fall.as_ref().map(|f| json!({"t": f.t, "reason": f.reason})),
            "safe_hold": r.safe_hold,
            "events": r.events.iter().map(|(t, e)| json!({"t": t, "text": e})).collect::<Vec<_>>(),
            "joints": r.joints.iter().map(|j| json!({
                "name": j.name,
                "max_error": j.max_error,
                "rms_error": j.rms_error,
                "peak_current": j.peak_current,
                "peak_torque": j.peak_torque,
            })).collect::<Vec<_>>(),
            "peak_current": r.peak_current,
            "max_tilt": r.max_tilt,
            "max_roll": r.max_roll,
            "rms_roll": r.rms_roll,
        })
    });
    json!({
        "program": args.program.display().to_string(),
        "success": code == 0,
        "exit_code": code,
        "out_dir": args.out.as_ref().map(|d| d.display().to_string()),
        "files": pr.files_json(),
        "run": run,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lines as the SQP and IPOPT backends print them: every column lands
    /// in its field, the restoration mark included; headers and notes are
    /// not iterations.
    #[test]
    fn iteration_lines_parse_into_their_fields() {
        let sqp = "   12  4.32131345e2  1.234e-5  6.000e-7  1.00e0  4.40000000e2     9     0.512  1.0e1  2.0e-3  1.0e2";
        let v = iteration_fields("sqp", sqp).expect("an SQP iteration");
        assert_eq!(v["iteration"], 12);
        assert_eq!(v["objective"], 432.131345);
        assert_eq!(v["primal"], 1.234e-5);
        assert_eq!(v["qp_iterations"], 9);
        assert_eq!(v["rho"], 100.0);
        let ipopt = "  7r  2.81057376e3  1.117e1  5.775e0   -1.00  2.856e1  6.285e-2  4.589e-2   1    0.1454";
        let v = iteration_fields("ipopt", ipopt).expect("an IPOPT iteration");
        assert_eq!(v["iteration"], 7);
        assert_eq!(v["restoration"], true);
        assert_eq!(v["log10_mu"], -1.0);
        assert_eq!(v["line_search_trials"], 1);
        assert_eq!(v["time"], 0.1454);
        assert!(
            iteration_fields(
                "sqp",
                " iter objective primal dual step merit qpit time delta mu rho"
            )
            .is_none()
        );
        assert!(iteration_fields("sqp", "      QP failed (MaxIterations)").is_none());
        assert!(iteration_fields("ipopt", sqp).is_none());
    }

    /// Every object starts from its reason and the schema version.
    #[test]
    fn every_line_carries_its_reason_and_the_schema_version() {
        let v: Value = serde_json::from_str(&line("mesh-round", json!({"round": 2}))).unwrap();
        assert_eq!(v["reason"], "mesh-round");
        assert_eq!(v["schema_version"], SCHEMA_VERSION);
        assert_eq!(v["round"], 2);
    }
}
