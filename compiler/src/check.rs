//! The checker: spec text + URDF -> [`ir::Problem`] or coded diagnostics.
//!
//! One pass collects every problem it can find: syntax errors of every
//! top-level item (and then stops, as the missing items would only cause
//! follow-on errors), otherwise unknown and duplicate names (with did-you-mean), wrong
//! dimensions, values outside their domain, bounds that cross, held joints
//! outside their URDF limits, contact sequences that disagree with the
//! events, mirror maps that are not involutions or pair joints that cannot
//! mirror, and unmapped states. The IR is built only when no error was found.
//!
//! Mirror signs (paper Sect. 3.1 item 2): reflecting the robot through the
//! world x-z plane, `M = diag(1, -1, 1)`, maps a translation `p` to `M p`
//! and a rotation about unit axis `w` to a rotation about `-M w` (a rotation
//! axis is a pseudovector), hence the paper's rule: rotational quantities
//! keep their sign about y and flip it about x and z, linear ones flip it
//! along y. The spec may state the rule (`sign rotational [-1, 1, -1]`,
//! `sign linear [1, -1, 1]`). A joint pair `a <-> b` mirrors when the axis
//! of `b` is `s * R a` for `s = +-1`, with `R` the rotational rule applied
//! to the axis of `a` (both axes in frames aligned with the world at zero,
//! as in both shipped URDFs); then `q_b = s q_a`, and the limits must map:
//! `[lo_b, hi_b] = s [lo_a, hi_a]`.

pub(crate) mod build;
mod constraint;
mod costs;
mod discretization;
mod feet;
mod gait;
pub mod keywords;
mod mirror;
mod periodic;
mod robot;
mod runtime;
mod solver;
pub(crate) mod suggest;
pub mod units;
mod urdf;
pub(crate) mod values;

use crate::diagnostic::{Code, Diagnostic};
use crate::ir;
use crate::source::{FileId, Sources, SrcSpan};
use humanoid_grammar::{Block, Item, Span};
use std::path::{Path, PathBuf};

/// The result of checking one spec.
#[derive(Debug, Clone)]
pub struct CheckOutput {
    /// The checked problem; `None` when there is any error.
    pub ir: Option<ir::Problem>,
    /// Errors and warnings in source order of discovery.
    pub diagnostics: Vec<Diagnostic>,
    /// The files read (for rendering).
    pub sources: Sources,
}

impl CheckOutput {
    /// Process exit class: 0 clean (warnings allowed), 1 spec errors,
    /// 2 the spec file itself could not be read.
    pub fn exit_code(&self) -> i32 {
        if self
            .diagnostics
            .iter()
            .any(|d| d.code == Code::SpecUnreadable)
        {
            2
        } else if self.diagnostics.iter().any(Diagnostic::is_error) {
            1
        } else {
            0
        }
    }
    /// Number of errors.
    pub fn errors(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_error()).count()
    }
}

/// Checks the spec file at `path` (and the URDF and includes it names,
/// relative to it).
pub fn check_file(path: &Path) -> CheckOutput {
    match std::fs::read_to_string(path) {
        Ok(text) => check_source(path, text),
        Err(e) => CheckOutput {
            ir: None,
            diagnostics: vec![
                Diagnostic::bare(
                    Code::SpecUnreadable,
                    format!("cannot read spec file `{}`: {e}", path.display()),
                )
                .with_hint("check the path given on the command line"),
            ],
            sources: Sources::default(),
        },
    }
}

/// Checks spec text as if read from `path` (relative paths in it resolve
/// against `path`'s directory).
pub fn check_source(path: &Path, text: String) -> CheckOutput {
    let mut c = Checker::default();
    let root = c.sources.add(path, text);
    let mut blocks = Vec::new();
    c.load(root, &mut blocks, 0);
    // After a syntax error the items that did not parse are missing, and
    // checking the rest would report their absence as more errors: report
    // the syntax errors of every item and stop.
    if c.diags.iter().any(|d| d.code == Code::Syntax) {
        return CheckOutput {
            ir: None,
            diagnostics: c.diags,
            sources: c.sources,
        };
    }
    let ir = build::build(&mut c, &blocks);
    let ir = if c.diags.iter().any(Diagnostic::is_error) {
        None
    } else {
        ir
    };
    CheckOutput {
        ir,
        diagnostics: c.diags,
        sources: c.sources,
    }
}

/// State of one check run.
#[derive(Default)]
pub(crate) struct Checker {
    pub(crate) sources: Sources,
    pub(crate) diags: Vec<Diagnostic>,
}

impl Checker {
    pub(crate) fn push(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    pub(crate) fn sp(&self, f: FileId, s: Span) -> SrcSpan {
        SrcSpan::new(f, s)
    }

    /// Directory of a file, for resolving relative paths.
    pub(crate) fn dir(&self, f: FileId) -> PathBuf {
        self.sources
            .get(f)
            .and_then(|s| s.path.parent().map(Path::to_path_buf))
            .unwrap_or_default()
    }

    /// Parses file `f`, follows its includes and appends its blocks.
    fn load(&mut self, f: FileId, out: &mut Vec<(FileId, Block)>, depth: usize) {
        let text = self
            .sources
            .get(f)
            .map(|s| s.text.clone())
            .unwrap_or_default();
        let parsed = humanoid_grammar::parse(&text);
        for e in &parsed.errors {
            let d = Diagnostic::error(
                Code::Syntax,
                format!("syntax error: {}", e.message()),
                self.sp(f, e.span),
                {
                    if e.expected.is_empty() {
                        "unexpected here".to_string()
                    } else {
                        format!("expected {}", e.expected.join(", "))
                    }
                },
            );
            let d = if e.found == "end of file" {
                d.with_hint("a block may be missing its closing `}`")
            } else {
                d
            };
            self.push(d);
        }
        for item in parsed.file.items {
            match item {
                Item::Block(b) => out.push((f, b)),
                Item::Include(inc) => {
                    let path = self.dir(f).join(&inc.path.value);
                    let span = self.sp(f, inc.path.span);
                    if depth >= 8 || self.sources.files.iter().any(|s| s.path == path) {
                        self.push(Diagnostic::error(
                            Code::BadInclude,
                            format!(
                                "`{}` is included more than once (or includes itself)",
                                inc.path.value
                            ),
                            span,
                            "included again here",
                        ));
                        continue;
                    }
                    match std::fs::read_to_string(&path) {
                        Ok(t) => {
                            let id = self.sources.add(&path, t);
                            self.load(id, out, depth + 1);
                        }
                        Err(e) => self.push(
                            Diagnostic::error(
                                Code::BadInclude,
                                format!("cannot read included file `{}`: {e}", path.display()),
                                span,
                                "included here",
                            )
                            .with_hint("include paths are relative to the file that includes them"),
                        ),
                    }
                }
            }
        }
    }
}
