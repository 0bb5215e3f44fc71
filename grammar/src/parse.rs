//! Parsing: text -> [`File`] plus syntax errors.
//!
//! The pest grammar (`grammar/gait.pest`) is tried on the whole file first.
//! When it fails, the file is cut lexically into top-level items (brace
//! matching that skips strings and comments) and each item is parsed on its
//! own, so that one run reports a syntax error per broken item and keeps the
//! items that parse. Parsing never panics: numbers that do not fit an `f64`
//! become infinities and are the checker's problem.

use crate::ast::*;
use pest::Parser;
use pest::error::InputLocation;
use pest::iterators::Pair;

/// The pest-generated parser and its `Rule` enum, one variant per grammar
/// rule (documented in `gait.pest`, not here).
mod generated {
    #![allow(missing_docs)]
    #[derive(pest_derive::Parser)]
    #[grammar = "../gait.pest"]
    pub(super) struct GaitParser;
}
use generated::{GaitParser, Rule};

/// A syntax error in words a user knows.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxError {
    /// Where the parser stopped (one character, or empty at end of input).
    pub span: Span,
    /// What was found there, e.g. "`@`" or "end of file".
    pub found: String,
    /// What would have been accepted, in words ("a value", "`}`", …).
    pub expected: Vec<String>,
}

impl SyntaxError {
    /// One-line message: `expected X or Y, found Z`.
    pub fn message(&self) -> String {
        if self.expected.is_empty() {
            return format!("unexpected {}", self.found);
        }
        format!("expected {}, found {}", join_or(&self.expected), self.found)
    }
}

fn join_or(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        [init @ .., last] => format!("{} or {}", init.join(", "), last),
    }
}

/// The result of parsing one file: the tree of everything that parsed and
/// every syntax error found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Parsed {
    /// Items that parsed, in source order.
    pub file: File,
    /// Syntax errors, in source order.
    pub errors: Vec<SyntaxError>,
}

/// Parses `src`. Never panics; see [`Parsed`].
pub fn parse(src: &str) -> Parsed {
    let comments = scan_comments(src);
    match parse_rule(Rule::file, src, 0) {
        Ok(items) => Parsed {
            file: File { items, comments },
            errors: Vec::new(),
        },
        Err(whole) => {
            let mut items = Vec::new();
            let mut errors: Vec<SyntaxError> = Vec::new();
            let mut failed = false;
            for (start, end) in split_chunks(src) {
                // After a broken item, indented pieces and a lone `}` are
                // its remains: one error for them, not one per line.
                let at_line_start = start == 0 || src[..start].ends_with('\n');
                let remains = failed && (!at_line_start || src[start..end].trim() == "}");
                match parse_rule(Rule::chunk, &src[start..end], start) {
                    Ok(mut it) => {
                        items.append(&mut it);
                        failed = false;
                    }
                    Err(mut e) => {
                        if e.found == "end of file" && end < src.len() {
                            e.found = "end of line".to_string();
                        }
                        if !remains {
                            errors.push(e);
                        }
                        failed = true;
                    }
                }
            }
            if errors.is_empty() {
                errors.push(whole);
            }
            Parsed {
                file: File { items, comments },
                errors,
            }
        }
    }
}

fn parse_rule(rule: Rule, text: &str, offset: usize) -> Result<Vec<Item>, SyntaxError> {
    match GaitParser::parse(rule, text) {
        Ok(mut pairs) => {
            let b = Builder { offset };
            let top = pairs.next().map(|p| p.into_inner());
            Ok(top
                .into_iter()
                .flatten()
                .filter_map(|p| b.item(p))
                .collect())
        }
        Err(e) => Err(convert_error(&e, text, offset)),
    }
}

fn convert_error(e: &pest::error::Error<Rule>, text: &str, offset: usize) -> SyntaxError {
    let pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let pos = pos.min(text.len());
    let rest = &text[pos..];
    let (found, len) = describe_found(rest);
    let mut expected: Vec<String> = Vec::new();
    if let pest::error::ErrorVariant::ParsingError { positives, .. } = &e.variant {
        for r in positives {
            if let Some(w) = rule_words(*r) {
                let w = w.to_string();
                if !expected.contains(&w) {
                    expected.push(w);
                }
            }
        }
    }
    expected.sort();
    SyntaxError {
        span: Span::new(offset + pos, offset + pos + len),
        found,
        expected,
    }
}

fn describe_found(rest: &str) -> (String, usize) {
    let Some(c) = rest.chars().next() else {
        return ("end of file".to_string(), 0);
    };
    match c {
        '\n' | '\r' => ("end of line".to_string(), 0),
        c if c.is_alphanumeric() || c == '_' => {
            let len: usize = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.')
                .map(char::len_utf8)
                .sum();
            (format!("`{}`", &rest[..len]), len)
        }
        '"' => ("a string".to_string(), 1),
        c => (format!("`{c}`"), c.len_utf8()),
    }
}

/// Pest rule names in words a user knows; `None` for rules that are only
/// noise in an error message.
fn rule_words(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::block | Rule::ident | Rule::key => "a name",
        Rule::include | Rule::kw_include => "`include`",
        Rule::block_name | Rule::pattern => "a name",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::entry | Rule::expr | Rule::range | Rule::quantity | Rule::number => "a value",
        Rule::prod | Rule::unary | Rule::power | Rule::call | Rule::vector | Rule::paren => {
            "a value"
        }
        Rule::op => "an operator",
        Rule::add_op | Rule::mul_op => "an operator",
        Rule::unit | Rule::unit_factor | Rule::unit_atom => "a unit",
        Rule::string | Rule::string_body => "a quoted string",
        Rule::EOI => "end of file",
        _ => return None,
    })
}

/// Cuts `src` into top-level items: a chunk ends at the `}` that closes its
/// first `{`, or at the end of its line when no `{` opened on it.
fn split_chunks(src: &str) -> Vec<(usize, usize)> {
    let bytes = src.as_bytes();
    let mut chunks = Vec::new();
    let mut i = 0;
    let mut depth = 0usize;
    let mut start: Option<usize> = None;
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'"' {
            start.get_or_insert(i);
            i += 1;
            while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                i += 1;
            }
            if i < bytes.len() && bytes[i] == b'"' {
                i += 1;
            }
            continue;
        }
        if c == b'#' || (c == b'/' && bytes.get(i + 1) == Some(&b'/')) {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        match c {
            b'{' => {
                start.get_or_insert(i);
                depth += 1;
            }
            b'}' => {
                start.get_or_insert(i);
                depth = depth.saturating_sub(1);
                if depth == 0
                    && let Some(s) = start.take()
                {
                    chunks.push((s, i + 1));
                }
            }
            b'\n' if depth == 0 => {
                if let Some(s) = start.take() {
                    chunks.push((s, i));
                }
            }
            c if c.is_ascii_whitespace() => {}
            _ => {
                start.get_or_insert(i);
            }
        }
        i += 1;
    }
    if let Some(s) = start {
        chunks.push((s, src.len()));
    }
    chunks
}

/// Comments outside strings, in order.
fn scan_comments(src: &str) -> Vec<Comment> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    i += 1;
                }
                i += 1;
            }
            b'#' | b'/' if bytes[i] == b'#' || bytes.get(i + 1) == Some(&b'/') => {
                let s = i;
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                let text = src[s..i].trim_end().to_string();
                out.push(Comment {
                    text,
                    span: Span::new(s, i),
                });
            }
            _ => i += 1,
        }
    }
    out
}

struct Builder {
    offset: usize,
}

impl Builder {
    fn span(&self, p: &Pair<Rule>) -> Span {
        let s = p.as_span();
        Span::new(s.start() + self.offset, s.end() + self.offset)
    }

    fn ident(&self, p: Pair<Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span(&p),
        }
    }

    fn item(&self, p: Pair<Rule>) -> Option<Item> {
        match p.as_rule() {
            Rule::include => {
                let span = self.span(&p);
                let s = p.into_inner().find(|q| q.as_rule() == Rule::string)?;
                Some(Item::Include(Include {
                    path: self.string(s),
                    span,
                }))
            }
            Rule::block => Some(Item::Block(self.block(p))),
            _ => None,
        }
    }

    fn string(&self, p: Pair<Rule>) -> Str {
        let span = self.span(&p);
        let value = p
            .into_inner()
            .next()
            .map(|q| q.as_str().to_string())
            .unwrap_or_default();
        Str { value, span }
    }

    fn block(&self, p: Pair<Rule>) -> Block {
        let span = self.span(&p);
        let mut kind = Ident {
            name: String::new(),
            span,
        };
        let mut name = None;
        let mut body = Vec::new();
        for q in p.into_inner() {
            match q.as_rule() {
                Rule::ident => kind = self.ident(q),
                Rule::block_name => {
                    if let Some(n) = q.into_inner().next() {
                        name = Some(match n.as_rule() {
                            Rule::pattern => BlockName::Pattern(self.ident(n)),
                            Rule::string => BlockName::Str(self.string(n)),
                            _ => BlockName::Ident(self.ident(n)),
                        });
                    }
                }
                Rule::block => body.push(Stmt::Block(self.block(q))),
                Rule::entry => body.push(Stmt::Entry(self.entry(q))),
                _ => {}
            }
        }
        Block {
            kind,
            name,
            body,
            span,
        }
    }

    fn entry(&self, p: Pair<Rule>) -> Entry {
        let whole = self.span(&p);
        let terms: Vec<Term> = p.into_inner().filter_map(|q| self.term(q)).collect();
        // The key's lookahead makes pest swallow trailing blanks and a
        // trailing comment; the entry is exactly its terms.
        let span = match (terms.first(), terms.last()) {
            (Some(a), Some(b)) => a.span().join(b.span()),
            _ => whole,
        };
        Entry { terms, span }
    }

    fn term(&self, p: Pair<Rule>) -> Option<Term> {
        let span = self.span(&p);
        Some(match p.as_rule() {
            Rule::range => {
                let mut it = p.into_inner();
                let a = self.expr(it.next()?)?;
                let b = self.expr(it.next()?)?;
                Term::Range(a, b, span)
            }
            Rule::expr => Term::Expr(self.expr(p)?),
            Rule::key => Term::Expr(Expr::Ident(self.ident(p.into_inner().next()?))),
            Rule::string => Term::Str(self.string(p)),
            Rule::op => {
                let k = match p.as_str() {
                    "<->" => OpKind::Pair,
                    "->" => OpKind::Maps,
                    ">=" => OpKind::Ge,
                    "<=" => OpKind::Le,
                    "+=" => OpKind::AddAssign,
                    "=" => OpKind::Eq,
                    "<" => OpKind::Lt,
                    _ => OpKind::Gt,
                };
                Term::Op(k, span)
            }
            _ => return None,
        })
    }

    fn expr(&self, p: Pair<Rule>) -> Option<Expr> {
        let span = self.span(&p);
        match p.as_rule() {
            Rule::expr | Rule::prod => {
                let mut it = p.into_inner();
                let mut lhs = self.expr(it.next()?)?;
                while let Some(op) = it.next() {
                    let op = match op.as_str().trim() {
                        "+" => BinOp::Add,
                        "-" => BinOp::Sub,
                        "*" => BinOp::Mul,
                        _ => BinOp::Div,
                    };
                    let rhs = self.expr(it.next()?)?;
                    let s = lhs.span().join(rhs.span());
                    lhs = Expr::Binary {
                        op,
                        lhs: Box::new(lhs),
                        rhs: Box::new(rhs),
                        span: s,
                    };
                }
                Some(lhs)
            }
            Rule::unary => {
                let mut negs = Vec::new();
                let mut inner = None;
                for q in p.into_inner() {
                    if q.as_rule() == Rule::neg {
                        negs.push(self.span(&q).start);
                    } else {
                        inner = self.expr(q);
                    }
                }
                let mut e = inner?;
                for start in negs.into_iter().rev() {
                    let s = Span::new(start, e.span().end);
                    e = Expr::Neg(Box::new(e), s);
                }
                Some(e)
            }
            Rule::power => {
                let mut it = p.into_inner();
                let base = self.expr(it.next()?)?;
                match it.next() {
                    Some(exp) => {
                        let exp = self.expr(exp)?;
                        Some(Expr::Binary {
                            op: BinOp::Pow,
                            lhs: Box::new(base),
                            rhs: Box::new(exp),
                            span,
                        })
                    }
                    None => Some(base),
                }
            }
            Rule::quantity => {
                let mut it = p.into_inner();
                let num = it.next()?;
                let text = num.as_str().to_string();
                let value = text.parse::<f64>().unwrap_or(f64::INFINITY);
                let unit = it.next().map(|u| Unit {
                    text: u.as_str().to_string(),
                    span: self.span(&u),
                });
                Some(Expr::Quantity {
                    text,
                    value,
                    unit,
                    span,
                })
            }
            Rule::ident => Some(Expr::Ident(self.ident(p))),
            Rule::pattern => Some(Expr::Pattern(self.ident(p))),
            Rule::paren => {
                let inner = self.expr(p.into_inner().next()?)?;
                Some(Expr::Paren(Box::new(inner), span))
            }
            Rule::vector => {
                let items = p.into_inner().filter_map(|q| self.expr(q)).collect();
                Some(Expr::Vector(items, span))
            }
            Rule::call => {
                let mut it = p.into_inner();
                let func = self.ident(it.next()?);
                let args = it.filter_map(|q| self.expr(q)).collect();
                Some(Expr::Call { func, args, span })
            }
            _ => None,
        }
    }
}
