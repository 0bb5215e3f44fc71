//! The `solver` block: the NLP backend and its limits.
//!
//! It reads the backend (`ipopt` by default in a build with IPOPT, else
//! `sqp`), a positive tolerance, the iteration limit, the initial guess
//! (`ik` or a solution file relative to the spec) and the Hessian
//! (`exact` or `lbfgs`, by default exact in the inverse formulation and
//! lbfgs in the forward one); every setting is optional.

use super::Checker;
use super::keywords::SOLVER;
use super::units::Dim;
use crate::ir::*;
use crate::source::FileId;
use humanoid_grammar::{Block, Term};

pub(super) fn solver(c: &mut Checker, f: FileId, b: &Block) -> Option<SolverOptions> {
    let fl = c.fields(f, b, SOLVER.settings, SOLVER.blocks);
    let mut s = SolverOptions {
        backend: Backend::DEFAULT,
        tolerance: 1e-6,
        max_iterations: 200,
        initial_guess: InitialGuess::Ik,
        hessian: None,
    };
    let mut ok = true;
    if let Some(e) = c.one(&fl, "backend")
        && c.arity(f, e, 1, "backend sqp | ipopt")
    {
        match c.keyword(f, &e.terms[1], &["sqp", "ipopt"], "backend") {
            Some(0) => s.backend = Backend::Sqp,
            Some(_) => s.backend = Backend::Ipopt,
            None => ok = false,
        }
    }
    if let Some(e) = c.one(&fl, "hessian")
        && c.arity(f, e, 1, "hessian exact | lbfgs")
    {
        match c.keyword(f, &e.terms[1], &["exact", "lbfgs"], "hessian") {
            Some(0) => s.hessian = Some(Hessian::Exact),
            Some(_) => s.hessian = Some(Hessian::Lbfgs),
            None => ok = false,
        }
    }
    if let Some(e) = c.one(&fl, "tolerance")
        && c.arity(f, e, 1, "tolerance VALUE")
    {
        match c.quantity(f, &e.terms[1], Dim::NONE, "the tolerance") {
            Some(v) if v > 0.0 => s.tolerance = v,
            Some(_) => {
                c.not_positive("the tolerance", c.sp(f, e.terms[1].span()));
                ok = false;
            }
            None => ok = false,
        }
    }
    if let Some(e) = c.one(&fl, "max_iterations")
        && c.arity(f, e, 1, "max_iterations N")
    {
        match c.count(f, &e.terms[1], "the iteration limit") {
            Some(n) => s.max_iterations = n,
            None => ok = false,
        }
    }
    if let Some(e) = c.one(&fl, "initial_guess")
        && c.arity(f, e, 1, "initial_guess ik | \"solution.json\"")
    {
        match &e.terms[1] {
            Term::Str(p) => s.initial_guess = InitialGuess::File(c.dir(f).join(&p.value)),
            t => {
                if c.keyword(f, t, &["ik"], "initial guess").is_none() {
                    ok = false;
                }
            }
        }
    }
    ok.then_some(s)
}
