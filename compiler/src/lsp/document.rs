//! The open documents: each one's text as the editor has it, its syntax
//! tree (re-parsed on every change; the parser recovers, so a document
//! with a syntax error still has the trees of its other items), the files
//! it includes and the URDF its `robot` block names (both read from disk,
//! relative to the file that names them, as `check` reads them).

use super::position::LineIndex;
use humanoid_dynamics::urdf::{UrdfRobot, parse_urdf};
use humanoid_grammar::{Block, File, Item, Span, Stmt, Term};
use lsp_types::Uri;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::SystemTime;

/// One `.gait` text with its line index and syntax tree.
#[derive(Debug, Clone)]
pub struct Source {
    /// Where it lives (the editor's file, or an included file).
    pub path: PathBuf,
    /// The text.
    pub text: String,
    /// Its line starts.
    pub index: LineIndex,
    /// What parsed of it.
    pub file: File,
}

impl Source {
    /// Parses `text` as the file at `path`.
    pub fn new(path: PathBuf, text: String) -> Self {
        let file = humanoid_grammar::parse(&text).file;
        Source {
            path,
            index: LineIndex::new(&text),
            text,
            file,
        }
    }

    /// The directory relative paths in it resolve against.
    pub fn dir(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
    }

    /// Its top-level blocks.
    pub fn blocks(&self) -> impl Iterator<Item = &Block> {
        self.file.items.iter().filter_map(|i| match i {
            Item::Block(b) => Some(b),
            Item::Include(_) => None,
        })
    }
}

/// An open document.
#[derive(Debug)]
pub struct Document {
    /// The editor's text.
    pub source: Source,
    /// Its diagnostics are stale.
    pub dirty: bool,
    /// The other files (URDF, includes) its last check published
    /// diagnostics to, to be cleared when they go away.
    pub published: Vec<Uri>,
}

impl Document {
    /// A document at `path` with `text`, to be checked.
    pub fn new(path: PathBuf, text: String) -> Self {
        Document {
            source: Source::new(path, text),
            dirty: true,
            published: Vec::new(),
        }
    }

    /// Replaces the text (full sync).
    pub fn set_text(&mut self, text: String) {
        self.source = Source::new(self.source.path.clone(), text);
        self.dirty = true;
    }

    /// The files the document includes, transitively, read from disk
    /// (each once; a file that cannot be read is left out, `check` reports
    /// it).
    pub fn includes(&self) -> Vec<Source> {
        let mut out: Vec<Source> = Vec::new();
        let mut todo = vec![(self.source.dir(), self.source.file.clone(), 0usize)];
        while let Some((dir, file, depth)) = todo.pop() {
            for item in &file.items {
                let Item::Include(inc) = item else { continue };
                let path = dir.join(&inc.path.value);
                if depth >= 8 || path == self.source.path || out.iter().any(|s| s.path == path) {
                    continue;
                }
                let Ok(text) = std::fs::read_to_string(&path) else {
                    continue;
                };
                let s = Source::new(path, text);
                todo.push((s.dir(), s.file.clone(), depth + 1));
                out.push(s);
            }
        }
        out
    }
}

/// The `urdf "PATH"` line of the first `robot` block of `sources`: the
/// resolved path, the source it stands in and the string's span.
pub fn urdf_line(sources: &[&Source]) -> Option<(PathBuf, usize, Span)> {
    for (i, s) in sources.iter().enumerate() {
        for b in s.blocks().filter(|b| b.kind.name == "robot") {
            for st in &b.body {
                let Stmt::Entry(e) = st else { continue };
                if e.key().is_some_and(|k| k.name == "urdf")
                    && let Some(Term::Str(path)) = e.terms.get(1)
                {
                    return Some((s.dir().join(&path.value), i, path.span));
                }
            }
        }
    }
    None
}

/// A URDF as the editor features read it: its text (for locating its
/// elements) and what the reader made of it.
#[derive(Debug)]
pub struct Urdf {
    /// The file.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
    /// The parsed robot.
    pub robot: UrdfRobot,
}

impl Urdf {
    /// The byte range of the opening tag `<tag name="name"…>`.
    pub fn element(&self, tag: &str, name: &str) -> Option<(usize, usize)> {
        let start = [
            format!("<{tag} name=\"{name}\""),
            format!("<{tag} name='{name}'"),
        ]
        .iter()
        .find_map(|needle| self.text.find(needle.as_str()))?;
        let end = self.text[start..]
            .find('>')
            .map_or(start, |i| start + i + 1);
        Some((start, end))
    }
}

/// Parsed URDFs by path, re-read when the file's modification time
/// changes.
#[derive(Debug, Default)]
pub struct UrdfCache {
    entries: HashMap<PathBuf, (Option<SystemTime>, Option<Arc<Urdf>>)>,
}

impl UrdfCache {
    /// The URDF at `path`, `None` when it cannot be read or parsed.
    pub fn get(&mut self, path: &Path) -> Option<Arc<Urdf>> {
        let mtime = std::fs::metadata(path).and_then(|m| m.modified()).ok();
        if let Some((t, u)) = self.entries.get(path)
            && *t == mtime
            && mtime.is_some()
        {
            return u.clone();
        }
        let urdf = std::fs::read_to_string(path).ok().and_then(|text| {
            parse_urdf(&text).ok().map(|robot| {
                Arc::new(Urdf {
                    path: path.to_path_buf(),
                    text,
                    robot,
                })
            })
        });
        self.entries
            .insert(path.to_path_buf(), (mtime, urdf.clone()));
        urdf
    }
}

/// The file path of a `file:` URI (percent-decoded), `None` for another
/// scheme.
pub fn uri_path(uri: &Uri) -> Option<PathBuf> {
    let rest = uri.as_str().strip_prefix("file://")?;
    // Skip the authority (empty, or `localhost`).
    let path = &rest[rest.find('/')?..];
    let mut bytes = Vec::with_capacity(path.len());
    let raw = path.as_bytes();
    let mut i = 0;
    while i < raw.len() {
        if raw[i] == b'%'
            && let Some(b) = raw
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        {
            bytes.push(b);
            i += 3;
        } else {
            bytes.push(raw[i]);
            i += 1;
        }
    }
    let path = String::from_utf8(bytes).ok()?;
    // `file:///C:/x` names `C:/x` on Windows.
    let path = match path.as_bytes() {
        [b'/', d, b':', ..] if cfg!(windows) && d.is_ascii_alphabetic() => path[1..].to_string(),
        _ => path,
    };
    Some(PathBuf::from(path))
}

/// The `file:` URI of `path` (made absolute against the working
/// directory), with every byte outside the unreserved set and `/`
/// percent-encoded.
pub fn path_uri(path: &Path) -> Option<Uri> {
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(path)
    };
    let text = abs.to_str()?.replace('\\', "/");
    let mut out = String::from("file://");
    if !text.starts_with('/') {
        out.push('/');
    }
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_round_trip_with_escapes() {
        let p = Path::new("/tmp/a dir/spé.gait");
        let uri = path_uri(p).unwrap();
        assert_eq!(uri.as_str(), "file:///tmp/a%20dir/sp%C3%A9.gait");
        assert_eq!(uri_path(&uri).unwrap(), p);
        let host: Uri = "file://localhost/x/y.gait".parse().unwrap();
        assert_eq!(uri_path(&host).unwrap(), Path::new("/x/y.gait"));
        let other: Uri = "untitled:Untitled-1".parse().unwrap();
        assert_eq!(uri_path(&other), None);
    }
}
