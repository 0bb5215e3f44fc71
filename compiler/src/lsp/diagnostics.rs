//! The checker's diagnostics as LSP diagnostics: `check::check_source` on
//! the editor's text, each diagnostic with its code and its primary span
//! converted to a range of the file it lies in. One in another file (the
//! URDF, an include) is published to that file's URI, and a copy is
//! attached to the document at its label there (the `urdf` or `include`
//! line), so that it shows where the spec is edited.

use super::document::{Document, path_uri};
use super::position::LineIndex;
use crate::check::check_source;
use crate::diagnostic::{Diagnostic, Label, Severity};
use crate::source::{FileId, Sources};
use lsp_types::{
    DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Range, Uri,
};
use std::collections::BTreeMap;

/// The root file of a check run (`check_source` adds it first).
const ROOT: FileId = FileId(0);

/// The diagnostics of checking `doc`, by URI: the document's URI first
/// (always present, possibly empty), then the other files'.
pub fn check(doc: &Document, uri: &Uri) -> Vec<(Uri, Vec<lsp_types::Diagnostic>)> {
    let out = check_source(&doc.source.path, doc.source.text.clone());
    let files = Files::new(&out.sources, uri);
    let mut by_file: BTreeMap<usize, Vec<lsp_types::Diagnostic>> = BTreeMap::new();
    by_file.insert(ROOT.0, Vec::new());
    for d in &out.diagnostics {
        let (file, range) = match &d.primary {
            Some(l) => (l.span.file, files.range(l)),
            None => (ROOT, Range::default()),
        };
        let mut ld = lsp_diagnostic(d, range, &files);
        if file != ROOT
            && let Some(here) = d.secondary.iter().find(|l| l.span.file == ROOT)
            && let Some(loc) = files.location(d.primary.as_ref())
        {
            let name = out
                .sources
                .get(file)
                .and_then(|f| f.path.file_name())
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut copy = ld.clone();
            copy.range = files.range(here);
            copy.message = format!("{name}: {}", ld.message);
            copy.related_information
                .get_or_insert_with(Vec::new)
                .insert(
                    0,
                    DiagnosticRelatedInformation {
                        location: loc,
                        message: d
                            .primary
                            .as_ref()
                            .map(|l| l.text.clone())
                            .unwrap_or_default(),
                    },
                );
            by_file.entry(ROOT.0).or_default().push(copy);
        }
        ld.related_information = ld.related_information.filter(|r| !r.is_empty());
        by_file.entry(file.0).or_default().push(ld);
    }
    by_file
        .into_iter()
        .filter_map(|(f, ds)| Some((files.uri(FileId(f))?, ds)))
        .collect()
}

/// The files of a check run: URIs and line indexes.
struct Files<'a> {
    sources: &'a Sources,
    uris: Vec<Option<Uri>>,
    indexes: Vec<LineIndex>,
}

impl<'a> Files<'a> {
    fn new(sources: &'a Sources, root: &Uri) -> Self {
        let uris = sources
            .files
            .iter()
            .enumerate()
            .map(|(i, f)| {
                if i == ROOT.0 {
                    Some(root.clone())
                } else {
                    path_uri(&f.path)
                }
            })
            .collect();
        let indexes = sources
            .files
            .iter()
            .map(|f| LineIndex::new(&f.text))
            .collect();
        Files {
            sources,
            uris,
            indexes,
        }
    }

    fn uri(&self, f: FileId) -> Option<Uri> {
        self.uris.get(f.0).cloned().flatten()
    }

    fn range(&self, l: &Label) -> Range {
        match (
            self.sources.get(l.span.file),
            self.indexes.get(l.span.file.0),
        ) {
            (Some(f), Some(ix)) => ix.range(&f.text, l.span.start, l.span.end),
            _ => Range::default(),
        }
    }

    fn location(&self, l: Option<&Label>) -> Option<Location> {
        let l = l?;
        Some(Location::new(self.uri(l.span.file)?, self.range(l)))
    }
}

/// One diagnostic: its code, its message with the hint after it, its
/// secondary labels as related information.
fn lsp_diagnostic(d: &Diagnostic, range: Range, files: &Files<'_>) -> lsp_types::Diagnostic {
    let mut message = d.message.clone();
    if let Some(h) = &d.hint {
        message.push_str(&format!("\nhelp: {h}"));
    }
    let related: Vec<DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .filter_map(|l| {
            Some(DiagnosticRelatedInformation {
                location: files.location(Some(l))?,
                message: l.text.clone(),
            })
        })
        .collect();
    lsp_types::Diagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.id().to_string())),
        source: Some("humanoidc".into()),
        message,
        related_information: Some(related),
        ..lsp_types::Diagnostic::default()
    }
}
