//! The printer: [`File`] -> canonical text.
//!
//! Layout: one item per paragraph, blocks as `kind name {` … `}` with four
//! spaces of indentation per level, one entry per line, terms separated by
//! one space, binary operators with spaces around them, `lo .. hi` ranges,
//! `[a, b]` vectors and units after a space (`16 cm`, but `80%`).
//!
//! Comments are re-inserted before the statement that follows them in the
//! source (a comment at the end of a line stays at the end of that line), so
//! that [`format()`] keeps them. `parse(print(parse(x))) == parse(x)` modulo
//! spans is the crate's round-trip property.

use crate::ast::*;

/// Prints a tree without its comments.
pub fn print(file: &File) -> String {
    let mut p = Printer {
        out: String::new(),
        comments: &[],
        next: 0,
        src: None,
    };
    p.file(file);
    p.out
}

/// Prints a tree parsed from `src`, keeping its comments (`humanoidc fmt`).
pub fn format(file: &File, src: &str) -> String {
    let mut p = Printer {
        out: String::new(),
        comments: &file.comments,
        next: 0,
        src: Some(src),
    };
    p.file(file);
    p.rest_comments(usize::MAX, 0);
    p.out
}

struct Printer<'a> {
    out: String,
    comments: &'a [Comment],
    next: usize,
    src: Option<&'a str>,
}

impl Printer<'_> {
    fn indent(&mut self, level: usize) {
        for _ in 0..level {
            self.out.push_str("    ");
        }
    }

    /// Own-line comments that start before `pos`.
    fn rest_comments(&mut self, pos: usize, level: usize) {
        while let Some(c) = self.comments.get(self.next) {
            if c.span.start >= pos {
                break;
            }
            self.indent(level);
            self.out.push_str(&c.text);
            self.out.push('\n');
            self.next += 1;
        }
    }

    /// A comment on the same source line after `end`, printed after the
    /// statement.
    fn trailing_comment(&mut self, end: usize) {
        let Some(src) = self.src else { return };
        if let Some(c) = self.comments.get(self.next) {
            // A statement's span may or may not reach over a comment that
            // ends its line (`1 ; // c` versus `1  // c`): both are trailing.
            let (from, to) = (end.min(c.span.start), end.max(c.span.start));
            let between = src.get(from..to).unwrap_or("\n");
            if !between.contains('\n') {
                self.out.push_str("  ");
                self.out.push_str(&c.text);
                self.next += 1;
            }
        }
    }

    fn file(&mut self, f: &File) {
        for (i, item) in f.items.iter().enumerate() {
            if i > 0 {
                self.out.push('\n');
            }
            match item {
                Item::Include(inc) => {
                    self.rest_comments(inc.span.start, 0);
                    self.out.push_str("include ");
                    self.out.push_str(&string(&inc.path.value));
                    self.trailing_comment(inc.span.end);
                    self.out.push('\n');
                }
                Item::Block(b) => self.block(b, 0),
            }
        }
    }

    fn block(&mut self, b: &Block, level: usize) {
        self.rest_comments(b.span.start, level);
        self.indent(level);
        self.out.push_str(&b.kind.name);
        if let Some(n) = &b.name {
            self.out.push(' ');
            match n {
                BlockName::Ident(i) | BlockName::Pattern(i) => self.out.push_str(&i.name),
                BlockName::Str(s) => self.out.push_str(&string(&s.value)),
            }
        }
        self.out.push_str(" {");
        let open_end = b
            .kind
            .span
            .end
            .max(b.name.as_ref().map_or(0, |n| n.span().end))
            + 2;
        self.trailing_comment(open_end.min(b.span.end));
        self.out.push('\n');
        for s in &b.body {
            match s {
                Stmt::Block(inner) => self.block(inner, level + 1),
                Stmt::Entry(e) => {
                    self.rest_comments(e.span.start, level + 1);
                    self.indent(level + 1);
                    let line = entry(e);
                    self.out.push_str(&line);
                    self.trailing_comment(e.span.end);
                    self.out.push('\n');
                }
            }
        }
        self.rest_comments(b.span.end, level + 1);
        self.indent(level);
        self.out.push('}');
        self.trailing_comment(b.span.end);
        self.out.push('\n');
    }
}

fn string(s: &str) -> String {
    format!("\"{s}\"")
}

/// One entry on one line.
pub fn entry(e: &Entry) -> String {
    let parts: Vec<String> = e.terms.iter().map(term).collect();
    parts.join(" ")
}

/// One term.
pub fn term(t: &Term) -> String {
    match t {
        Term::Expr(e) => expr(e),
        Term::Range(a, b, _) => format!("{} .. {}", expr(a), expr(b)),
        Term::Str(s) => string(&s.value),
        Term::Op(k, _) => k.as_str().to_string(),
    }
}

fn prec(e: &Expr) -> u8 {
    match e {
        Expr::Binary { op, .. } => match op {
            BinOp::Add | BinOp::Sub => 1,
            BinOp::Mul | BinOp::Div => 2,
            BinOp::Pow => 4,
        },
        Expr::Neg(..) => 3,
        _ => 5,
    }
}

/// One expression, parenthesised only where the tree needs it (explicit
/// parentheses are kept as [`Expr::Paren`]).
pub fn expr(e: &Expr) -> String {
    match e {
        Expr::Quantity { text, unit, .. } => match unit {
            Some(u) if u.text == "%" => format!("{text}%"),
            Some(u) => format!("{text} {}", u.text),
            None => text.clone(),
        },
        Expr::Ident(i) | Expr::Pattern(i) => i.name.clone(),
        Expr::Call { func, args, .. } => {
            let a: Vec<String> = args.iter().map(expr).collect();
            format!("{}({})", func.name, a.join(", "))
        }
        Expr::Vector(items, _) => {
            let a: Vec<String> = items.iter().map(expr).collect();
            format!("[{}]", a.join(", "))
        }
        Expr::Paren(inner, _) => format!("({})", expr(inner)),
        Expr::Neg(inner, _) => {
            let s = expr(inner);
            if prec(inner) < 3 {
                format!("-({s})")
            } else {
                format!("-{s}")
            }
        }
        Expr::Binary { op, lhs, rhs, .. } => {
            let p = prec(e);
            let l = expr(lhs);
            let r = expr(rhs);
            // Left-associative + - * /: the right operand needs brackets at
            // equal precedence; `^` is right-associative.
            let (lb, rb) = if *op == BinOp::Pow {
                (prec(lhs) <= p, prec(rhs) < 3)
            } else {
                (prec(lhs) < p, prec(rhs) <= p)
            };
            let l = if lb { format!("({l})") } else { l };
            let r = if rb { format!("({r})") } else { r };
            format!("{l} {} {r}", op.as_str())
        }
    }
}
