//! Source files of one check run: the spec, its includes, and (for spans in
//! diagnostics) their text. A [`SrcSpan`] names a file and a byte range in it.

use humanoid_grammar::Span;
use std::path::{Path, PathBuf};

/// Index of a file in a [`Sources`] table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct FileId(pub usize);

/// A byte range in one source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct SrcSpan {
    /// Which file.
    pub file: FileId,
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl SrcSpan {
    /// `span` in `file`.
    pub fn new(file: FileId, span: Span) -> Self {
        SrcSpan {
            file,
            start: span.start,
            end: span.end,
        }
    }
}

/// One source file: the path as the user named it, and its text.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// Path as given on the command line or resolved from an include.
    pub path: PathBuf,
    /// Full text.
    pub text: String,
}

/// Every file read in one run.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    /// Files by [`FileId`].
    pub files: Vec<SourceFile>,
}

impl Sources {
    /// Adds a file and returns its id.
    pub fn add(&mut self, path: &Path, text: String) -> FileId {
        self.files.push(SourceFile {
            path: path.to_path_buf(),
            text,
        });
        FileId(self.files.len() - 1)
    }

    /// The file with this id.
    pub fn get(&self, id: FileId) -> Option<&SourceFile> {
        self.files.get(id.0)
    }

    /// 1-based line and column (in characters) of byte `offset` in `file`.
    pub fn line_col(&self, file: FileId, offset: usize) -> (usize, usize) {
        let Some(f) = self.get(file) else {
            return (1, 1);
        };
        let offset = offset.min(f.text.len());
        let before = f.text.get(..offset).unwrap_or("");
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = before[line_start..].chars().count() + 1;
        (line, col)
    }
}
