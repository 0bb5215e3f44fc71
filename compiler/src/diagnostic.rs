//! Diagnostics as data, and the one place that renders them.
//!
//! A [`Diagnostic`] holds a code (`E0xxx` for errors, `W0xxx` for
//! warnings), a message, a primary label, secondary labels, a hint and
//! did-you-mean candidates. [`render`] prints
//!
//! ```text
//! error[E0102]: unknown joint `l_kne`
//!   --> spec.gait:12:10
//! <source snippet with labels, drawn by miette, never coloured>
//! ```
//!
//! and [`to_json`] gives the same content for `--message-format json`.
//! The codes are the [`Code`] enum; docs/diagnostics.md is generated from it.

pub mod code;

pub use code::Code;

use crate::source::{Sources, SrcSpan};
use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, NamedSource};
use std::fmt;

/// How bad.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The spec is wrong: exit 1.
    Error,
    /// Legal but suspicious.
    Warning,
}

/// A span with a message.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Label {
    /// Where.
    pub span: SrcSpan,
    /// What to say there.
    pub text: String,
}

/// One finding.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// `E0xxx` / `W0xxx` (see [`Code`]).
    pub code: Code,
    /// One line, lower case, no full stop.
    pub message: String,
    /// The main place; its line is the line reported.
    pub primary: Option<Label>,
    /// Other places that explain it.
    pub secondary: Vec<Label>,
    /// What to do about it.
    pub hint: Option<String>,
    /// Did-you-mean candidates (closest first).
    pub suggestions: Vec<String>,
}

impl Diagnostic {
    /// An error at `span`.
    pub fn error(
        code: Code,
        message: impl Into<String>,
        span: SrcSpan,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            primary: Some(Label {
                span,
                text: label.into(),
            }),
            ..Diagnostic::bare(code, message)
        }
    }
    /// A warning at `span`.
    pub fn warning(
        code: Code,
        message: impl Into<String>,
        span: SrcSpan,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message, span, label)
        }
    }
    /// An error with no source location (e.g. a missing spec file).
    pub fn bare(code: Code, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            primary: None,
            secondary: Vec::new(),
            hint: None,
            suggestions: Vec::new(),
        }
    }
    /// Adds a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }
    /// Adds a secondary label.
    pub fn with_label(mut self, span: SrcSpan, text: impl Into<String>) -> Self {
        self.secondary.push(Label {
            span,
            text: text.into(),
        });
        self
    }
    /// Adds did-you-mean candidates; the hint names them.
    pub fn with_suggestions(mut self, s: Vec<String>) -> Self {
        if !s.is_empty() && self.hint.is_none() {
            let list: Vec<String> = s.iter().map(|c| format!("`{c}`")).collect();
            self.hint = Some(format!("did you mean {}?", list.join(" or ")));
        }
        self.suggestions = s;
        self
    }
    /// True for errors.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

struct Snippet<'a> {
    d: &'a Diagnostic,
    src: NamedSource<String>,
    labels: Vec<LabeledSpan>,
}

impl fmt::Debug for Snippet<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.d.message)
    }
}
impl fmt::Display for Snippet<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.d.message)
    }
}
impl std::error::Error for Snippet<'_> {}
impl miette::Diagnostic for Snippet<'_> {
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.src)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(self.labels.iter().cloned()))
    }
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.d
            .hint
            .as_ref()
            .map(|h| Box::new(h.clone()) as Box<dyn fmt::Display>)
    }
}

/// `path:line:col` of a span.
pub fn location(sources: &Sources, span: SrcSpan) -> String {
    let (line, col) = sources.line_col(span.file, span.start);
    let path = sources
        .get(span.file)
        .map(|f| f.path.display().to_string())
        .unwrap_or_default();
    format!("{path}:{line}:{col}")
}

/// Renders one diagnostic as text (no colour).
pub fn render(sources: &Sources, d: &Diagnostic) -> String {
    let kind = match d.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    };
    let mut out = format!("{kind}[{}]: {}\n", d.code, d.message);
    let Some(primary) = &d.primary else {
        if let Some(h) = &d.hint {
            out.push_str(&format!("  = help: {h}\n"));
        }
        return out;
    };
    out.push_str(&format!("  --> {}\n", location(sources, primary.span)));
    let Some(file) = sources.get(primary.span.file) else {
        return out;
    };
    let mut labels = vec![LabeledSpan::new_primary_with_span(
        Some(primary.text.clone()),
        (
            primary.span.start,
            primary.span.end.saturating_sub(primary.span.start),
        ),
    )];
    let mut elsewhere = Vec::new();
    for l in &d.secondary {
        if l.span.file == primary.span.file {
            labels.push(LabeledSpan::new_with_span(
                Some(l.text.clone()),
                (l.span.start, l.span.end.saturating_sub(l.span.start)),
            ));
        } else {
            elsewhere.push(format!(
                "  = note: {}: {}\n",
                location(sources, l.span),
                l.text
            ));
        }
    }
    let snippet = Snippet {
        d,
        src: NamedSource::new(file.path.display().to_string(), file.text.clone()),
        labels,
    };
    let handler = GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
        .with_context_lines(1)
        .with_width(100);
    let mut drawn = String::new();
    if handler.render_report(&mut drawn, &snippet).is_ok() {
        // miette repeats the message above the snippet; the header above
        // already says it.
        let body: Vec<&str> = drawn.lines().skip_while(|l| !l.contains('╭')).collect();
        for l in body {
            out.push_str(l.trim_end());
            out.push('\n');
        }
    }
    for e in elsewhere {
        out.push_str(&e);
    }
    out
}

/// Renders every diagnostic, blank line between them.
pub fn render_all(sources: &Sources, ds: &[Diagnostic]) -> String {
    let parts: Vec<String> = ds.iter().map(|d| render(sources, d)).collect();
    parts.join("\n")
}

#[derive(serde::Serialize)]
struct JsonLabel {
    file: String,
    line: usize,
    column: usize,
    start: usize,
    end: usize,
    text: String,
}

#[derive(serde::Serialize)]
struct JsonDiagnostic<'a> {
    reason: &'static str,
    schema_version: u32,
    severity: Severity,
    code: &'a str,
    message: &'a str,
    primary: Option<JsonLabel>,
    secondary: Vec<JsonLabel>,
    hint: Option<&'a str>,
    suggestions: &'a [String],
}

fn json_label(sources: &Sources, l: &Label) -> JsonLabel {
    let (line, column) = sources.line_col(l.span.file, l.span.start);
    JsonLabel {
        file: sources
            .get(l.span.file)
            .map(|f| f.path.display().to_string())
            .unwrap_or_default(),
        line,
        column,
        start: l.span.start,
        end: l.span.end,
        text: l.text.clone(),
    }
}

/// One JSON object per diagnostic (one per line, for tools): the
/// `diagnostic` object of the message stream ([`crate::messages`]).
pub fn to_json(sources: &Sources, d: &Diagnostic) -> String {
    let j = JsonDiagnostic {
        reason: "diagnostic",
        schema_version: crate::messages::SCHEMA_VERSION,
        severity: d.severity,
        code: d.code.id(),
        message: &d.message,
        primary: d.primary.as_ref().map(|l| json_label(sources, l)),
        secondary: d.secondary.iter().map(|l| json_label(sources, l)).collect(),
        hint: d.hint.as_deref(),
        suggestions: &d.suggestions,
    };
    serde_json::to_string(&j).unwrap_or_default()
}
