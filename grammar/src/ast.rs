//! The spanned syntax tree of a `.gait` file.
//!
//! Every node carries the byte range ([`Span`]) it was parsed from, relative
//! to the start of its source file. The tree is deliberately generic: a file
//! is a list of includes and blocks, a block holds nested blocks and entries,
//! an entry is a line of [`Term`]s. Meaning is given by the checker.
//!
//! [`File::clear_spans`] zeroes every span so that two trees can be compared
//! "modulo spans" (the printer round-trip property).

/// A byte range `start..end` in one source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// A span from `start` to `end` (bytes).
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }
    /// The smallest span covering both.
    pub fn join(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
    /// Length in bytes.
    pub fn len(self) -> usize {
        self.end - self.start
    }
    /// True for an empty range.
    pub fn is_empty(self) -> bool {
        self.start == self.end
    }
}

/// A name with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The name as written.
    pub name: String,
    /// Where.
    pub span: Span,
}

/// A parsed file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    /// Top-level items in source order.
    pub items: Vec<Item>,
    /// Comments in source order (kept for the formatter; not part of the
    /// meaning).
    pub comments: Vec<Comment>,
}

/// A comment, `// …` or `# …`, with its text (marker included).
#[derive(Debug, Clone, PartialEq)]
pub struct Comment {
    /// The comment text, from the marker to the end of the line.
    pub text: String,
    /// Where.
    pub span: Span,
}

/// A top-level item.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `include "path"`.
    Include(Include),
    /// `kind name? { … }`.
    Block(Block),
}

/// `include "path"`: the items of another file, path relative to this one.
#[derive(Debug, Clone, PartialEq)]
pub struct Include {
    /// The quoted path.
    pub path: Str,
    /// The whole item.
    pub span: Span,
}

/// A quoted string (no escapes).
#[derive(Debug, Clone, PartialEq)]
pub struct Str {
    /// Text between the quotes.
    pub value: String,
    /// Span including the quotes.
    pub span: Span,
}

/// The name after a block's kind.
#[derive(Debug, Clone, PartialEq)]
pub enum BlockName {
    /// A plain name: `phase sls {`.
    Ident(Ident),
    /// A name pattern: `motor knee_* {`.
    Pattern(Ident),
    /// A string: `robot "TUD 17" {`.
    Str(Str),
}

impl BlockName {
    /// The name as text.
    pub fn text(&self) -> &str {
        match self {
            BlockName::Ident(i) | BlockName::Pattern(i) => &i.name,
            BlockName::Str(s) => &s.value,
        }
    }
    /// Where.
    pub fn span(&self) -> Span {
        match self {
            BlockName::Ident(i) | BlockName::Pattern(i) => i.span,
            BlockName::Str(s) => s.span,
        }
    }
}

/// `kind name? { statements }`.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// The block kind (`robot`, `foot`, `phase`, …).
    pub kind: Ident,
    /// Optional name.
    pub name: Option<BlockName>,
    /// Statements in order.
    pub body: Vec<Stmt>,
    /// The whole block, `kind` to `}`.
    pub span: Span,
}

/// A statement inside a block.
#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    /// A nested block.
    Block(Block),
    /// A line of terms.
    Entry(Entry),
}

/// A line of terms, e.g. `duration 80% .. 85% of period`.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The terms, at least one.
    pub terms: Vec<Term>,
    /// The whole line (without the terminator).
    pub span: Span,
}

impl Entry {
    /// The leading name when the first term is a bare identifier.
    pub fn key(&self) -> Option<&Ident> {
        match self.terms.first() {
            Some(Term::Expr(Expr::Ident(i))) => Some(i),
            _ => None,
        }
    }
}

/// Operators that may stand between terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpKind {
    /// `<->`
    Pair,
    /// `->`
    Maps,
    /// `>=`
    Ge,
    /// `<=`
    Le,
    /// `+=`
    AddAssign,
    /// `=`
    Eq,
    /// `<`
    Lt,
    /// `>`
    Gt,
}

impl OpKind {
    /// The operator as written.
    pub fn as_str(self) -> &'static str {
        match self {
            OpKind::Pair => "<->",
            OpKind::Maps => "->",
            OpKind::Ge => ">=",
            OpKind::Le => "<=",
            OpKind::AddAssign => "+=",
            OpKind::Eq => "=",
            OpKind::Lt => "<",
            OpKind::Gt => ">",
        }
    }
}

/// One term of an entry.
#[derive(Debug, Clone, PartialEq)]
pub enum Term {
    /// A value, name, pattern, call or vector.
    Expr(Expr),
    /// `lo .. hi`.
    Range(Expr, Expr, Span),
    /// A quoted string.
    Str(Str),
    /// An operator.
    Op(OpKind, Span),
}

impl Term {
    /// Where.
    pub fn span(&self) -> Span {
        match self {
            Term::Expr(e) => e.span(),
            Term::Range(_, _, s) | Term::Op(_, s) => *s,
            Term::Str(s) => s.span,
        }
    }
}

/// Binary operators of expressions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^`
    Pow,
}

impl BinOp {
    /// The operator as written.
    pub fn as_str(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }
}

/// A unit suffix as written, e.g. `Nm/A`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The unit text.
    pub text: String,
    /// Where.
    pub span: Span,
}

/// An expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number with an optional unit: `16 cm`, `80%`, `0.6`.
    Quantity {
        /// The number as written (kept for exact printing).
        text: String,
        /// Its value.
        value: f64,
        /// The unit, if any.
        unit: Option<Unit>,
        /// Number and unit.
        span: Span,
    },
    /// A name.
    Ident(Ident),
    /// A name pattern with `*`.
    Pattern(Ident),
    /// `f(args)`.
    Call {
        /// Function name.
        func: Ident,
        /// Arguments.
        args: Vec<Expr>,
        /// Whole call.
        span: Span,
    },
    /// `[a, b, c]`.
    Vector(Vec<Expr>, Span),
    /// `(e)`.
    Paren(Box<Expr>, Span),
    /// `-e`.
    Neg(Box<Expr>, Span),
    /// `a op b`.
    Binary {
        /// Operator.
        op: BinOp,
        /// Left operand.
        lhs: Box<Expr>,
        /// Right operand.
        rhs: Box<Expr>,
        /// Whole expression.
        span: Span,
    },
}

impl Expr {
    /// Where.
    pub fn span(&self) -> Span {
        match self {
            Expr::Quantity { span, .. }
            | Expr::Call { span, .. }
            | Expr::Vector(_, span)
            | Expr::Paren(_, span)
            | Expr::Neg(_, span)
            | Expr::Binary { span, .. } => *span,
            Expr::Ident(i) | Expr::Pattern(i) => i.span,
        }
    }

    fn clear_spans(&mut self) {
        match self {
            Expr::Quantity { span, unit, .. } => {
                *span = Span::default();
                if let Some(u) = unit {
                    u.span = Span::default();
                }
            }
            Expr::Ident(i) | Expr::Pattern(i) => i.span = Span::default(),
            Expr::Call { func, args, span } => {
                func.span = Span::default();
                *span = Span::default();
                args.iter_mut().for_each(Expr::clear_spans);
            }
            Expr::Vector(v, span) => {
                *span = Span::default();
                v.iter_mut().for_each(Expr::clear_spans);
            }
            Expr::Paren(e, span) | Expr::Neg(e, span) => {
                *span = Span::default();
                e.clear_spans();
            }
            Expr::Binary { lhs, rhs, span, .. } => {
                *span = Span::default();
                lhs.clear_spans();
                rhs.clear_spans();
            }
        }
    }
}

impl File {
    /// Zeroes every span and drops comments: what remains is the meaning.
    pub fn clear_spans(&mut self) {
        self.comments.clear();
        for item in &mut self.items {
            match item {
                Item::Include(i) => {
                    i.span = Span::default();
                    i.path.span = Span::default();
                }
                Item::Block(b) => b.clear_spans(),
            }
        }
    }
}

impl Block {
    fn clear_spans(&mut self) {
        self.span = Span::default();
        self.kind.span = Span::default();
        match &mut self.name {
            Some(BlockName::Ident(i)) | Some(BlockName::Pattern(i)) => i.span = Span::default(),
            Some(BlockName::Str(s)) => s.span = Span::default(),
            None => {}
        }
        for stmt in &mut self.body {
            match stmt {
                Stmt::Block(b) => b.clear_spans(),
                Stmt::Entry(e) => {
                    e.span = Span::default();
                    for t in &mut e.terms {
                        match t {
                            Term::Expr(x) => x.clear_spans(),
                            Term::Range(a, b, s) => {
                                *s = Span::default();
                                a.clear_spans();
                                b.clear_spans();
                            }
                            Term::Str(s) => s.span = Span::default(),
                            Term::Op(_, s) => *s = Span::default(),
                        }
                    }
                }
            }
        }
    }
}
