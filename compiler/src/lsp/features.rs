//! Hover, go-to-definition and completion, read off the syntax tree at the
//! cursor, the declarations of the document and its includes, the URDF
//! and the keyword registry ([`crate::check::keywords`]).

use super::docs;
use super::document::{Source, Urdf, path_uri};
use crate::check::build::glob;
use crate::check::keywords::{self, TOP};
use crate::check::units::unit;
use crate::cost::CostKind;
use humanoid_dynamics::urdf::{UrdfJoint, UrdfJointKind};
use humanoid_grammar::{Block, BlockName, Expr, File, Ident, Item, Span, Stmt, Str, Term, Unit};
use lsp_types::{
    CompletionItem, CompletionItemKind, Hover, HoverContents, Location, MarkupContent, MarkupKind,
    Range,
};

/// What the cursor is on.
#[derive(Debug, Clone, Copy)]
pub enum Token<'a> {
    /// A block's kind (`robot`, `phase`).
    Kind(&'a Ident),
    /// A block's name (`phase sls`, `joint l_*`).
    Name(&'a BlockName),
    /// The leading name of a line (a setting, a constraint kind).
    Key(&'a Ident),
    /// A name further in a line.
    Ident(&'a Ident),
    /// A name pattern in a line.
    Pattern(&'a Ident),
    /// A unit suffix.
    Unit(&'a Unit),
    /// A string, with the key of its line (`urdf`, `include`).
    Str(&'a Str, Option<&'a str>),
}

/// A token with the blocks around it, outermost first.
#[derive(Debug)]
pub struct At<'a> {
    /// The token.
    pub token: Token<'a>,
    /// Its span.
    pub span: Span,
    /// The enclosing blocks, outermost first (the token's own block for a
    /// kind or a name).
    pub blocks: Vec<&'a Block>,
}

impl At<'_> {
    /// The kind of the innermost enclosing block.
    fn block_kind(&self) -> Option<&str> {
        self.blocks.last().map(|b| b.kind.name.as_str())
    }
}

fn contains(s: Span, offset: usize) -> bool {
    s.start <= offset && offset <= s.end
}

/// The token of `file` at byte `offset`.
pub fn token_at(file: &File, offset: usize) -> Option<At<'_>> {
    for item in &file.items {
        match item {
            Item::Include(inc) if contains(inc.path.span, offset) => {
                return Some(At {
                    token: Token::Str(&inc.path, Some(keywords::INCLUDE)),
                    span: inc.path.span,
                    blocks: Vec::new(),
                });
            }
            Item::Block(b) if contains(b.span, offset) => {
                return in_block(b, offset, Vec::new());
            }
            _ => {}
        }
    }
    None
}

fn in_block<'a>(b: &'a Block, offset: usize, mut blocks: Vec<&'a Block>) -> Option<At<'a>> {
    blocks.push(b);
    if contains(b.kind.span, offset) {
        return Some(At {
            token: Token::Kind(&b.kind),
            span: b.kind.span,
            blocks,
        });
    }
    if let Some(n) = &b.name
        && contains(n.span(), offset)
    {
        return Some(At {
            token: Token::Name(n),
            span: n.span(),
            blocks,
        });
    }
    for s in &b.body {
        match s {
            Stmt::Block(inner) if contains(inner.span, offset) => {
                return in_block(inner, offset, blocks);
            }
            Stmt::Entry(e) if contains(e.span, offset) => {
                let key = e.key();
                for (i, t) in e.terms.iter().enumerate() {
                    if !contains(t.span(), offset) {
                        continue;
                    }
                    let token = match t {
                        Term::Expr(Expr::Ident(id)) if i == 0 => Some((Token::Key(id), id.span)),
                        Term::Expr(x) => in_expr(x, offset),
                        Term::Range(a, c, _) => in_expr(a, offset).or_else(|| in_expr(c, offset)),
                        Term::Str(s) => Some((Token::Str(s, key.map(|k| k.name.as_str())), s.span)),
                        Term::Op(..) => None,
                    };
                    if let Some((token, span)) = token {
                        return Some(At {
                            token,
                            span,
                            blocks,
                        });
                    }
                }
            }
            _ => {}
        }
    }
    None
}

fn in_expr(x: &Expr, offset: usize) -> Option<(Token<'_>, Span)> {
    if !contains(x.span(), offset) {
        return None;
    }
    match x {
        Expr::Ident(i) => Some((Token::Ident(i), i.span)),
        Expr::Pattern(i) => Some((Token::Pattern(i), i.span)),
        Expr::Quantity { unit: Some(u), .. } if contains(u.span, offset) => {
            Some((Token::Unit(u), u.span))
        }
        Expr::Quantity { .. } => None,
        Expr::Call { func, args, .. } => {
            if contains(func.span, offset) {
                return None;
            }
            args.iter().find_map(|a| in_expr(a, offset))
        }
        Expr::Vector(v, _) => v.iter().find_map(|a| in_expr(a, offset)),
        Expr::Paren(e, _) | Expr::Neg(e, _) => in_expr(e, offset),
        Expr::Binary { lhs, rhs, .. } => in_expr(lhs, offset).or_else(|| in_expr(rhs, offset)),
    }
}

/// The blocks around byte `offset`, outermost first.
pub fn blocks_at(file: &File, offset: usize) -> Vec<&Block> {
    let mut out = Vec::new();
    let mut body: Vec<&Block> = file
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Block(b) => Some(b),
            Item::Include(_) => None,
        })
        .collect();
    // Inside the braces: after the head, before the closing `}`.
    while let Some(b) = body
        .iter()
        .copied()
        .find(|b| b.span.start < offset && offset < b.span.end)
    {
        out.push(b);
        body = b
            .body
            .iter()
            .filter_map(|s| match s {
                Stmt::Block(b) => Some(b),
                Stmt::Entry(_) => None,
            })
            .collect();
    }
    out
}

/// A declared name: a foot, a phase, a task or a constraint.
#[derive(Debug, Clone)]
pub struct Decl<'a> {
    /// `foot`, `phase`, `task` or `constraint`.
    pub kind: &'a str,
    /// The name.
    pub name: &'a str,
    /// Which of the sources it is declared in.
    pub source: usize,
    /// The name's span there.
    pub span: Span,
}

/// The declarations of `sources`, feet first, then phases, tasks and
/// constraints (the order a name resolves in).
pub fn decls<'a>(sources: &[&'a Source]) -> Vec<Decl<'a>> {
    let mut out = Vec::new();
    for (parent, kind) in [
        (None, "foot"),
        (Some("gait"), "phase"),
        (Some("runtime"), "task"),
        (None, "constraint"),
    ] {
        for (i, s) in sources.iter().enumerate() {
            for b in s.blocks() {
                match parent {
                    None if b.kind.name == kind => out.extend(decl(kind, b, i)),
                    Some(p) if b.kind.name == p => {
                        for st in &b.body {
                            if let Stmt::Block(inner) = st
                                && inner.kind.name == kind
                            {
                                out.extend(decl(kind, inner, i));
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    out
}

/// Block `b` of source `source` as a declaration of a `kind`, when it has
/// a plain name.
fn decl<'a>(kind: &'a str, b: &'a Block, source: usize) -> Option<Decl<'a>> {
    match &b.name {
        Some(n @ (BlockName::Ident(_) | BlockName::Str(_))) => Some(Decl {
            kind,
            name: n.text(),
            source,
            span: n.span(),
        }),
        _ => None,
    }
}

/// The declaration a name at `at` refers to: a foot, phase, task or
/// constraint of that name (`T_sls` names phase `sls`); a block's own name
/// is its declaration, and a `compensation`'s names its task.
fn resolve<'a>(at: &At<'_>, decls: &'a [Decl<'a>]) -> Option<&'a Decl<'a>> {
    let (name, only) = match at.token {
        Token::Ident(i) => (i.name.as_str(), None),
        Token::Name(BlockName::Ident(i)) => {
            let kind = at.block_kind().unwrap_or("");
            let only = if kind == "compensation" { "task" } else { kind };
            (i.name.as_str(), Some(only))
        }
        _ => return None,
    };
    let matching = |n: &str| {
        decls
            .iter()
            .find(|d| d.name == n && only.is_none_or(|k| d.kind == k))
    };
    matching(name).or_else(|| {
        let phase = name.strip_prefix("T_")?;
        decls.iter().find(|d| d.kind == "phase" && d.name == phase)
    })
}

/// The document, its includes and its URDF, as the features read them.
pub struct View<'a> {
    /// The document first, then its includes.
    pub sources: Vec<&'a Source>,
    /// The URDF its robot names, when it reads.
    pub urdf: Option<&'a Urdf>,
}

impl View<'_> {
    fn joint(&self, name: &str) -> Option<&UrdfJoint> {
        self.urdf?.robot.joints.iter().find(|j| j.name == name)
    }

    fn link_mass(&self, name: &str) -> Option<Option<f64>> {
        self.urdf?
            .robot
            .links
            .iter()
            .find(|l| l.name == name)
            .map(|l| l.inertial.as_ref().map(|i| i.mass))
    }

    fn location(&self, source: usize, span: Span) -> Option<Location> {
        let s = self.sources.get(source)?;
        Some(Location::new(
            path_uri(&s.path)?,
            s.index.range(&s.text, span.start, span.end),
        ))
    }

    /// Hover text at byte `offset` of the document.
    pub fn hover(&self, offset: usize) -> Option<Hover> {
        let doc = self.sources.first()?;
        let at = token_at(&doc.file, offset)?;
        let text = self.hover_text(&at)?;
        Some(Hover {
            contents: HoverContents::Markup(MarkupContent {
                kind: MarkupKind::Markdown,
                value: text,
            }),
            range: Some(doc.index.range(&doc.text, at.span.start, at.span.end)),
        })
    }

    fn hover_text(&self, at: &At<'_>) -> Option<String> {
        let parent = at.blocks.len().checked_sub(2).map(|i| at.blocks[i]);
        match at.token {
            Token::Kind(k) => keyword_text(parent.map(|b| b.kind.name.as_str()), &k.name),
            Token::Key(k) => {
                keyword_text(at.block_kind(), &k.name).or_else(|| self.name_text(at, &k.name))
            }
            Token::Ident(i) => self
                .name_text(at, &i.name)
                .or_else(|| keyword_text(at.block_kind(), &i.name)),
            Token::Name(BlockName::Pattern(p)) | Token::Pattern(p) => self.pattern_text(&p.name),
            Token::Name(n) => self.name_text(at, n.text()),
            Token::Unit(u) => unit_text(&u.text),
            Token::Str(..) => None,
        }
    }

    /// A joint, a link or a declared name.
    fn name_text(&self, at: &At<'_>, name: &str) -> Option<String> {
        if let Some(j) = self.joint(name) {
            return Some(joint_text(j));
        }
        if let Some(mass) = self.link_mass(name) {
            let mass = mass.map_or("no inertial".to_string(), |m| format!("mass {m} kg"));
            return Some(format!("**link** `{name}`: {mass}"));
        }
        let decls = decls(&self.sources);
        let d = resolve(at, &decls)?;
        let s = self.sources.get(d.source)?;
        let line = s.index.position(&s.text, d.span.start).line + 1;
        let file = s.path.file_name()?.to_string_lossy();
        Some(format!(
            "**{}** `{}`, declared at {file}:{line}",
            d.kind, d.name
        ))
    }

    fn pattern_text(&self, pattern: &str) -> Option<String> {
        let urdf = self.urdf?;
        let names: Vec<String> = urdf
            .robot
            .joints
            .iter()
            .filter(|j| glob(pattern, &j.name).is_some())
            .map(|j| format!("`{}`", j.name))
            .collect();
        Some(format!(
            "pattern `{pattern}`: {} joints of the URDF: {}",
            names.len(),
            names.join(", ")
        ))
    }

    /// Where the name at byte `offset` is declared: a foot, phase, task or
    /// constraint in the spec, a joint or link in the URDF, the file of a
    /// `urdf` or `include` string.
    pub fn definition(&self, offset: usize) -> Option<Location> {
        let doc = self.sources.first()?;
        let at = token_at(&doc.file, offset)?;
        let decls = decls(&self.sources);
        if let Some(d) = resolve(&at, &decls) {
            return self.location(d.source, d.span);
        }
        let name = match at.token {
            Token::Ident(i) | Token::Key(i) => i.name.as_str(),
            Token::Name(n) => n.text(),
            Token::Str(s, Some("urdf" | "include")) => {
                let uri = path_uri(&doc.dir().join(&s.value))?;
                return Some(Location::new(uri, Range::default()));
            }
            _ => return None,
        };
        let urdf = self.urdf?;
        let (start, end) = urdf
            .element("joint", name)
            .or_else(|| urdf.element("link", name))?;
        let index = super::position::LineIndex::new(&urdf.text);
        Some(Location::new(
            path_uri(&urdf.path)?,
            index.range(&urdf.text, start, end),
        ))
    }

    /// Completions at byte `offset`: at the start of a line the keywords
    /// of the block it stands in, elsewhere the URDF's joints and links,
    /// the declared names, and in `cost` the cost terms.
    pub fn completion(&self, offset: usize) -> Vec<CompletionItem> {
        let Some(doc) = self.sources.first() else {
            return Vec::new();
        };
        let offset = offset.min(doc.text.len());
        let line_start = doc.text[..offset].rfind('\n').map_or(0, |i| i + 1);
        let typed = doc.text[line_start..offset].trim_start();
        let first_word = typed.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        let blocks = blocks_at(&doc.file, offset);
        let kind = blocks.last().map(|b| b.kind.name.as_str());
        if first_word {
            let words: Vec<&str> = match kind {
                None => std::iter::once(keywords::INCLUDE).chain(TOP).collect(),
                Some(k) => keywords::line_starts(k),
            };
            return words
                .into_iter()
                .map(|w| CompletionItem {
                    label: w.to_string(),
                    kind: Some(CompletionItemKind::KEYWORD),
                    detail: keyword_detail(kind, w),
                    ..CompletionItem::default()
                })
                .collect();
        }
        let mut out = Vec::new();
        if let Some(urdf) = self.urdf {
            for j in &urdf.robot.joints {
                out.push(CompletionItem {
                    label: j.name.clone(),
                    kind: Some(CompletionItemKind::FIELD),
                    detail: Some(format!("{} joint", kind_name(&j.kind))),
                    ..CompletionItem::default()
                });
            }
            for l in &urdf.robot.links {
                out.push(CompletionItem {
                    label: l.name.clone(),
                    kind: Some(CompletionItemKind::STRUCT),
                    detail: Some("link".into()),
                    ..CompletionItem::default()
                });
            }
        }
        for d in decls(&self.sources) {
            out.push(CompletionItem {
                label: d.name.to_string(),
                kind: Some(CompletionItemKind::REFERENCE),
                detail: Some(d.kind.to_string()),
                ..CompletionItem::default()
            });
        }
        if kind == Some("cost") {
            for t in CostKind::names() {
                out.push(CompletionItem {
                    label: t.to_string(),
                    kind: Some(CompletionItemKind::KEYWORD),
                    detail: keyword_detail(kind, t),
                    ..CompletionItem::default()
                });
            }
        }
        out
    }
}

/// A keyword's one-line description, for completion.
fn keyword_detail(block: Option<&str>, word: &str) -> Option<String> {
    if let Some((syntax, _)) = docs::entry(word) {
        return Some(syntax);
    }
    if keywords::block(word).is_some() && block.is_none() {
        return docs::block_sentence(word);
    }
    docs::setting_comment(block, word)
}

/// Hover text of keyword `word` in a block of kind `block` (`None` at the
/// top level).
fn keyword_text(block: Option<&str>, word: &str) -> Option<String> {
    let in_block = block.is_none_or(|k| keywords::line_starts(k).contains(&word));
    if word == keywords::INCLUDE && block.is_none() {
        return docs::block_sentence(word).map(|s| format!("**`include`**: {s}"));
    }
    if let Some((syntax, text)) = docs::entry(word)
        && in_block
    {
        return Some(format!("`{syntax}`: {text}"));
    }
    if let Some(b) = keywords::block(word)
        && b.parent == block
    {
        let mut out = format!("**`{word}`** block");
        if let Some(s) = docs::block_sentence(word).or_else(|| docs::setting_comment(block, word)) {
            out.push_str(&format!(": {s}"));
        }
        let lines = keywords::line_starts(word);
        if !lines.is_empty() {
            out.push_str(&format!("\n\nlines: {}", lines.join(", ")));
        }
        return Some(out);
    }
    if block.is_some() && in_block {
        let comment = docs::setting_comment(block, word);
        return Some(match comment {
            Some(c) => format!("`{word}` (in `{}`): {c}", block.unwrap_or("")),
            None => format!("`{word}`: a setting of `{}`", block.unwrap_or("")),
        });
    }
    None
}

fn kind_name(k: &UrdfJointKind) -> &'static str {
    match k {
        UrdfJointKind::Revolute => "revolute",
        UrdfJointKind::Continuous => "continuous",
        UrdfJointKind::Prismatic => "prismatic",
        UrdfJointKind::Fixed => "fixed",
        UrdfJointKind::Floating => "floating",
        UrdfJointKind::Planar => "planar",
    }
}

/// A joint's type, axis, links and limits.
fn joint_text(j: &UrdfJoint) -> String {
    let [x, y, z] = j.axis;
    let mut out = format!(
        "**joint** `{}` ({}), axis [{x}, {y}, {z}], `{}` → `{}`",
        j.name,
        kind_name(&j.kind),
        j.parent,
        j.child
    );
    let prismatic = j.kind == UrdfJointKind::Prismatic;
    let (pos, vel, eff) = if prismatic {
        ("m", "m/s", "N")
    } else {
        ("rad", "rad/s", "Nm")
    };
    match &j.limit {
        Some(l) if j.kind != UrdfJointKind::Fixed => {
            out.push_str("\n\n");
            if j.kind != UrdfJointKind::Continuous {
                out.push_str(&format!("position {} .. {} {pos}", l.lower, l.upper));
                if !prismatic {
                    out.push_str(&format!(
                        " ({:.1}° .. {:.1}°)",
                        l.lower.to_degrees(),
                        l.upper.to_degrees()
                    ));
                }
                out.push_str(", ");
            }
            out.push_str(&format!(
                "velocity ±{} {vel}, effort ±{} {eff}",
                l.velocity, l.effort
            ));
        }
        _ => {}
    }
    out
}

/// A unit's dimension and its scale to SI.
fn unit_text(text: &str) -> Option<String> {
    let (scale, dim) = unit(text)?;
    let what = dim.describe();
    let si = what
        .rsplit_once('(')
        .and_then(|(_, u)| u.strip_suffix(')'))
        .map(str::to_string);
    Some(match si {
        Some(si) if scale != 1.0 || si != text => {
            format!("`{text}`: {what}; 1 {text} = {scale} {si}")
        }
        _ => format!("`{text}`: {what}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_say_their_dimension_and_scale() {
        assert_eq!(
            unit_text("cm").as_deref(),
            Some("`cm`: a length (m); 1 cm = 0.01 m")
        );
        assert_eq!(
            unit_text("Nm/A").as_deref(),
            Some("`Nm/A`: a torque constant (Nm/A)")
        );
        assert_eq!(unit_text("furlong"), None);
    }

    #[test]
    fn the_token_under_the_cursor_knows_its_blocks() {
        let text = "gait {\n    phase sls { contact right; nodes 3 }\n}\nconstraint c { phases sls; swing_height left >= 2 cm * sin(pi * t / T_sls) }\n";
        let file = humanoid_grammar::parse(text).file;
        let at = token_at(&file, text.find("right").unwrap() + 2).unwrap();
        assert!(matches!(at.token, Token::Ident(i) if i.name == "right"));
        let kinds: Vec<&str> = at.blocks.iter().map(|b| b.kind.name.as_str()).collect();
        assert_eq!(kinds, ["gait", "phase"]);
        let at = token_at(&file, text.find("cm").unwrap() + 1).unwrap();
        assert!(matches!(at.token, Token::Unit(u) if u.text == "cm"));
        let at = token_at(&file, text.find("contact").unwrap()).unwrap();
        assert!(matches!(at.token, Token::Key(k) if k.name == "contact"));
        let src = Source::new("x.gait".into(), text.to_string());
        let decls = decls(&[&src]);
        let at = token_at(&src.file, text.find("T_sls").unwrap()).unwrap();
        let d = resolve(&at, &decls).unwrap();
        assert_eq!((d.kind, d.name), ("phase", "sls"));
        assert_eq!(&text[d.span.start..d.span.end], "sls");
        assert_eq!(d.span.start, text.find("sls").unwrap());
    }
}
