//! The `discretization` block: the collocation scheme and mesh refinement.
//!
//! It reads the scheme (`hermite_simpson` by default, or `trapezoidal`),
//! the formulation (`forward` by default, or `inverse`), the number of refinement passes, a positive mesh tolerance and a node
//! limit; every setting is optional.

use super::Checker;
use super::keywords::DISCRETIZATION;
use super::units::Dim;
use crate::ir::*;
use crate::source::FileId;
use humanoid_grammar::Block;

pub(super) fn discretization(c: &mut Checker, f: FileId, b: &Block) -> Option<Discretization> {
    let fl = c.fields(f, b, DISCRETIZATION.settings, DISCRETIZATION.blocks);
    let mut d = Discretization {
        scheme: Scheme::HermiteSimpson,
        formulation: Formulation::Forward,
        refine: 0,
        mesh_tolerance: None,
        max_nodes: None,
    };
    if let Some(e) = c.one(&fl, "scheme")
        && c.arity(f, e, 1, "scheme hermite_simpson | trapezoidal")
    {
        match c.keyword(
            f,
            &e.terms[1],
            &["hermite_simpson", "trapezoidal"],
            "scheme",
        )? {
            0 => d.scheme = Scheme::HermiteSimpson,
            _ => d.scheme = Scheme::Trapezoidal,
        }
    }
    if let Some(e) = c.one(&fl, "formulation")
        && c.arity(f, e, 1, "formulation forward | inverse")
    {
        match c.keyword(f, &e.terms[1], &["forward", "inverse"], "formulation")? {
            0 => d.formulation = Formulation::Forward,
            _ => d.formulation = Formulation::Inverse,
        }
    }
    if let Some(e) = c.one(&fl, "refine")
        && c.arity(f, e, 1, "refine N")
    {
        d.refine = c.count(f, &e.terms[1], "the number of refinement passes")?;
    }
    if let Some(e) = c.one(&fl, "mesh_tolerance")
        && c.arity(f, e, 1, "mesh_tolerance VALUE")
    {
        let v = c.quantity(f, &e.terms[1], Dim::NONE, "the mesh tolerance")?;
        if !(v > 0.0 && v.is_finite()) {
            c.not_positive("the mesh tolerance", c.sp(f, e.terms[1].span()));
            return None;
        }
        d.mesh_tolerance = Some(v);
    }
    if let Some(e) = c.one(&fl, "max_nodes")
        && c.arity(f, e, 1, "max_nodes N")
    {
        d.max_nodes = Some(c.count(f, &e.terms[1], "the node limit")?);
    }
    Some(d)
}
