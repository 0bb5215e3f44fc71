//! Reading values out of entries: names, strings, quantities of a given
//! dimension, ranges, vectors, counts, and time profiles.
//!
//! Expressions are lowered to [`ir::Expr`] with their dimension inferred
//! bottom-up: `+`/`-` need equal dimensions, `*`/`/` combine them, `^` needs
//! a plain-number exponent, `sin`/`cos` need an angle or a plain number.
//! A literal `0` fits every dimension and a plain number fits an angle,
//! also as a term of a sum with one (`pi - 1.5 rad`).

use super::Checker;
use super::units::{self, Dim};
use crate::diagnostic::{Code, Diagnostic};
use crate::ir;
use crate::source::{FileId, SrcSpan};
use humanoid_grammar::{BinOp, Entry, Expr, Ident, Term};

/// Names an expression may use besides constants.
pub(crate) struct ExprEnv<'a> {
    /// `t` and `T` are allowed (time profiles).
    pub time: bool,
    /// The phase `T` refers to.
    pub phase: Option<usize>,
    /// Phase names for `T_<name>`.
    pub phases: &'a [String],
}

impl ExprEnv<'_> {
    pub(crate) const CONST: ExprEnv<'static> = ExprEnv {
        time: false,
        phase: None,
        phases: &[],
    };
}

fn fits(found: Dim, want: Dim, value: f64) -> bool {
    found == want || value == 0.0 && found == Dim::NONE || want == Dim::ANGLE && found == Dim::NONE
}

impl Checker {
    /// Lowers an expression; `None` after reporting.
    pub(crate) fn expr(&mut self, f: FileId, e: &Expr, env: &ExprEnv) -> Option<(ir::Expr, Dim)> {
        use ir::Expr as X;
        Some(match e {
            Expr::Quantity { value, unit, .. } => match unit {
                None => (X::Const(*value), Dim::NONE),
                Some(u) => {
                    let (scale, dim) = units::unit(&u.text)?;
                    (X::Const(value * scale), dim)
                }
            },
            Expr::Ident(i) => self.expr_name(f, i, env)?,
            Expr::Pattern(i) => {
                self.push(Diagnostic::error(
                    Code::PatternInValue,
                    format!("a name pattern `{}` cannot be used in a value", i.name),
                    self.sp(f, i.span),
                    "expected a number or a name here",
                ));
                return None;
            }
            Expr::Paren(inner, _) => self.expr(f, inner, env)?,
            Expr::Neg(inner, _) => {
                let (x, d) = self.expr(f, inner, env)?;
                (X::Neg(Box::new(x)), d)
            }
            Expr::Vector(_, span) => {
                self.push(Diagnostic::error(
                    Code::WrongForm,
                    "a vector cannot be used here",
                    self.sp(f, *span),
                    "expected a single value",
                ));
                return None;
            }
            Expr::Binary { op, lhs, rhs, span } => {
                let l = self.expr(f, lhs, env);
                let r = self.expr(f, rhs, env);
                let ((lx, ld), (rx, rd)) = (l?, r?);
                let (bl, br) = (Box::new(lx), Box::new(rx));
                match op {
                    BinOp::Add | BinOp::Sub => {
                        let zero = |x: &X| matches!(x, X::Const(c) if *c == 0.0);
                        // A radian is a plain number: `pi - 1.5 rad` is
                        // an angle.
                        let angle = (ld == Dim::NONE && rd == Dim::ANGLE)
                            || (ld == Dim::ANGLE && rd == Dim::NONE);
                        if ld != rd && !zero(&bl) && !zero(&br) && !angle {
                            self.push(
                                Diagnostic::error(
                                    Code::WrongDimension,
                                    format!(
                                        "cannot {} {} and {}",
                                        if *op == BinOp::Add { "add" } else { "subtract" },
                                        ld.describe(),
                                        rd.describe()
                                    ),
                                    self.sp(f, *span),
                                    "operands of different dimensions",
                                )
                                .with_label(self.sp(f, lhs.span()), ld.describe())
                                .with_label(self.sp(f, rhs.span()), rd.describe()),
                            );
                            return None;
                        }
                        let d = if angle {
                            Dim::ANGLE
                        } else if zero(&bl) {
                            rd
                        } else {
                            ld
                        };
                        if *op == BinOp::Add {
                            (X::Add(bl, br), d)
                        } else {
                            (X::Sub(bl, br), d)
                        }
                    }
                    BinOp::Mul => (X::Mul(bl, br), ld.times(rd)),
                    BinOp::Div => (X::Div(bl, br), ld.over(rd)),
                    BinOp::Pow => {
                        let n = match (&*br, rd) {
                            (X::Const(c), Dim::NONE) if c.fract() == 0.0 && c.abs() < 16.0 => {
                                *c as i8
                            }
                            _ if ld == Dim::NONE && rd == Dim::NONE => 1,
                            _ => {
                                self.push(Diagnostic::error(
                                    Code::WrongDimension,
                                    "the exponent of a quantity must be a whole plain number",
                                    self.sp(f, rhs.span()),
                                    format!("this is {}", rd.describe()),
                                ));
                                return None;
                            }
                        };
                        let d = if ld == Dim::NONE {
                            Dim::NONE
                        } else {
                            ld.pow(n)
                        };
                        (X::Pow(bl, br), d)
                    }
                }
            }
            Expr::Call { func, args, span } => {
                if !["sin", "cos", "sqrt", "abs"].contains(&func.name.as_str()) {
                    let s = super::suggest::similar(&func.name, ["sin", "cos", "sqrt", "abs"]);
                    self.push(
                        Diagnostic::error(
                            Code::UnknownFunction,
                            format!("unknown function `{}`", func.name),
                            self.sp(f, func.span),
                            "not a function",
                        )
                        .with_suggestions(s)
                        .with_hint_if_none("the functions are sin, cos, sqrt and abs"),
                    );
                    return None;
                }
                if args.len() != 1 {
                    self.push(Diagnostic::error(
                        Code::WrongArgumentCount,
                        format!("`{}` takes one argument, found {}", func.name, args.len()),
                        self.sp(f, *span),
                        "wrong number of arguments",
                    ));
                    return None;
                }
                let (x, d) = self.expr(f, &args[0], env)?;
                let bx = Box::new(x);
                match func.name.as_str() {
                    "sin" | "cos" => {
                        if !d.is_angle_like() {
                            self.push(Diagnostic::error(
                                Code::WrongDimension,
                                format!(
                                    "`{}` needs an angle or a plain number, found {}",
                                    func.name,
                                    d.describe()
                                ),
                                self.sp(f, args[0].span()),
                                format!("this is {}", d.describe()),
                            ));
                            return None;
                        }
                        if func.name == "sin" {
                            (X::Sin(bx), Dim::NONE)
                        } else {
                            (X::Cos(bx), Dim::NONE)
                        }
                    }
                    "sqrt" => {
                        if d.0.iter().any(|e| e % 2 != 0) {
                            self.push(Diagnostic::error(
                                Code::WrongDimension,
                                format!("cannot take the square root of {}", d.describe()),
                                self.sp(f, args[0].span()),
                                "odd powers of units",
                            ));
                            return None;
                        }
                        (X::Sqrt(bx), Dim(d.0.map(|e| e / 2)))
                    }
                    _ => (X::Abs(bx), d),
                }
            }
        })
    }

    fn expr_name(&mut self, f: FileId, i: &Ident, env: &ExprEnv) -> Option<(ir::Expr, Dim)> {
        match i.name.as_str() {
            "pi" => return Some((ir::Expr::Const(std::f64::consts::PI), Dim::NONE)),
            "t" if env.time => return Some((ir::Expr::Time, Dim::TIME)),
            "T" if env.time => {
                if let Some(p) = env.phase {
                    return Some((ir::Expr::Duration(ir::PhaseId(p)), Dim::TIME));
                }
            }
            n if env.time && n.starts_with("T_") => {
                if let Some(p) = env.phases.iter().position(|p| *p == n[2..]) {
                    return Some((ir::Expr::Duration(ir::PhaseId(p)), Dim::TIME));
                }
            }
            _ => {}
        }
        let mut names: Vec<String> = vec!["pi".into()];
        if env.time {
            names.push("t".into());
            if env.phase.is_some() {
                names.push("T".into());
            }
            names.extend(env.phases.iter().map(|p| format!("T_{p}")));
        }
        let s = super::suggest::similar(&i.name, names.iter().map(String::as_str));
        let hint = if env.time {
            "a profile may use t (time in the phase), T (the phase's duration), T_<phase> and pi"
        } else {
            "a value here is a number with a unit; the only name is pi"
        };
        self.push(
            Diagnostic::error(
                Code::UnknownName,
                format!("unknown name `{}` in a value", i.name),
                self.sp(f, i.span),
                "not known here",
            )
            .with_suggestions(s)
            .with_hint_if_none(hint),
        );
        None
    }

    /// A constant of dimension `want` (SI value).
    pub(crate) fn quantity(&mut self, f: FileId, t: &Term, want: Dim, what: &str) -> Option<f64> {
        let Term::Expr(e) = t else {
            self.push(Diagnostic::error(
                Code::WrongForm,
                format!("expected {what}"),
                self.sp(f, t.span()),
                format!("expected {}", want.describe()),
            ));
            return None;
        };
        let (x, d) = self.expr(f, e, &ExprEnv::CONST)?;
        let v = x.eval(0.0, &[]);
        if !fits(d, want, v) {
            self.push(
                Diagnostic::error(
                    Code::WrongDimension,
                    format!("{what} must be {}, found {}", want.describe(), d.describe()),
                    self.sp(f, e.span()),
                    format!("this is {}", d.describe()),
                )
                .with_hint(format!("write it with a unit of {}", want.describe())),
            );
            return None;
        }
        if !v.is_finite() {
            self.push(Diagnostic::error(
                Code::NotFinite,
                format!("{what} is not a finite number"),
                self.sp(f, e.span()),
                "not finite",
            ));
            return None;
        }
        Some(v)
    }

    /// `lo .. hi` of dimension `want`, lower <= upper.
    pub(crate) fn range(
        &mut self,
        f: FileId,
        t: &Term,
        want: Dim,
        what: &str,
    ) -> Option<(f64, f64)> {
        let Term::Range(a, b, span) = t else {
            self.push(Diagnostic::error(
                Code::WrongForm,
                format!("expected a range `lower .. upper` for {what}"),
                self.sp(f, t.span()),
                "expected `lower .. upper`",
            ));
            return None;
        };
        let lo = self.quantity(f, &Term::Expr(a.clone()), want, what);
        let hi = self.quantity(f, &Term::Expr(b.clone()), want, what);
        let (lo, hi) = (lo?, hi?);
        if lo > hi {
            self.push(
                Diagnostic::error(
                    Code::LowerAboveUpper,
                    format!("lower bound above upper bound in {what}"),
                    self.sp(f, *span),
                    "lower > upper",
                )
                .with_hint("write the smaller value first"),
            );
            return None;
        }
        Some((lo, hi))
    }

    /// A vector of `n` quantities of dimension `want`; a literal `0` means
    /// the zero vector.
    pub(crate) fn vector(
        &mut self,
        f: FileId,
        t: &Term,
        n: usize,
        want: Dim,
        what: &str,
    ) -> Option<Vec<f64>> {
        match t {
            Term::Expr(Expr::Vector(items, span)) => {
                if items.len() != n {
                    self.push(Diagnostic::error(
                        Code::WrongVectorLength,
                        format!("{what} needs {n} components, found {}", items.len()),
                        self.sp(f, *span),
                        format!("expected {n} components"),
                    ));
                    return None;
                }
                let vals: Vec<Option<f64>> = items
                    .iter()
                    .map(|x| self.quantity(f, &Term::Expr(x.clone()), want, what))
                    .collect();
                vals.into_iter().collect()
            }
            Term::Expr(Expr::Quantity {
                value, unit: None, ..
            }) if *value == 0.0 => Some(vec![0.0; n]),
            _ => {
                self.push(Diagnostic::error(
                    Code::WrongForm,
                    format!("expected a vector `[…]` of {n} values for {what}"),
                    self.sp(f, t.span()),
                    "expected `[a, b, …]`",
                ));
                None
            }
        }
    }

    /// A name.
    pub(crate) fn name<'t>(&mut self, f: FileId, t: &'t Term, what: &str) -> Option<&'t Ident> {
        match t {
            Term::Expr(Expr::Ident(i)) => Some(i),
            _ => {
                self.push(Diagnostic::error(
                    Code::WrongForm,
                    format!("expected {what}"),
                    self.sp(f, t.span()),
                    format!("expected {what}"),
                ));
                None
            }
        }
    }

    /// Reports that `what` must be positive, at `span`.
    pub(crate) fn not_positive(&mut self, what: &str, span: SrcSpan) {
        self.push(Diagnostic::error(
            Code::NotPositive,
            format!("{what} must be positive"),
            span,
            "not positive",
        ));
    }

    /// The one value of entry `e` (written `form`): `what`, a positive
    /// quantity of dimension `want`.
    pub(crate) fn positive(
        &mut self,
        f: FileId,
        e: &Entry,
        form: &str,
        want: Dim,
        what: &str,
    ) -> Option<f64> {
        if !self.arity(f, e, 1, form) {
            return None;
        }
        let v = self.quantity(f, &e.terms[1], want, what)?;
        if v <= 0.0 {
            self.not_positive(what, self.sp(f, e.terms[1].span()));
            return None;
        }
        Some(v)
    }

    /// A whole number >= 0.
    pub(crate) fn count(&mut self, f: FileId, t: &Term, what: &str) -> Option<usize> {
        let v = self.quantity(f, t, Dim::NONE, what)?;
        if v < 0.0 || v.fract() != 0.0 || v > 1e9 {
            self.push(Diagnostic::error(
                Code::NotWholeNumber,
                format!("{what} must be a whole number, found {v}"),
                self.sp(f, t.span()),
                "not a whole number",
            ));
            return None;
        }
        Some(v as usize)
    }
}

impl Diagnostic {
    /// Sets the hint unless one is set already.
    pub fn with_hint_if_none(self, hint: &str) -> Self {
        if self.hint.is_some() {
            self
        } else {
            self.with_hint(hint)
        }
    }
}
