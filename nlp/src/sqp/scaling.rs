//! Variable scaling `x = D x̃` (D diagonal, positive).
//!
//! [`VarScaled`] presents an [`Nlp`] in the scaled variables `x̃`: bounds
//! and start divided by `D`, gradient, Jacobian columns and element
//! gradients times `D`, Hessian entries times `dᵢ dⱼ`. The SQP runs on it
//! unchanged, so the QP (Hessian, Jacobian, bounds), the convexification
//! shifts `δI`, the step tests and the termination test all see the same
//! scaled variables; `Sqp::finish` reports the solution in the original
//! variables (`x = D x̃`, bound multipliers `z̃/D`, dual residual `/D`).

use crate::problem::{ConstraintBlock, Element, Nlp, Structure};

/// Start magnitude above which a variable is scaled: the bound of the
/// gradient-based scaling of objective and rows (`sqp.rs`), so that only
/// variables two orders of magnitude off unit scale are touched and the
/// moderately scaled problems (most of them) keep their unscaled path.
pub const SCALE_ABOVE: f64 = 100.0;

/// Scale factors `D` for `nlp` from its start point `x0` (after projection
/// onto the bounds): `d_j = |x₀ⱼ|` where that exceeds [`SCALE_ABOVE`],
/// else 1, so that a variable starting at 5e7 moves in units of 5e7 (the
/// "typical size" scaling of Dennis & Schnabel, §7.1, fixed at the
/// start). Without it the curvature of a variable of scale 1e8 in an
/// objective of scale 1 (HS054: ∂²f/∂x₆² ≈ 4e-18) sits below Clarabel's
/// static regularisation (1e-8), and its gradient (1e-10) below the
/// termination tolerance long before the variable is optimal.
pub fn variable_scale(x0: &[f64]) -> Vec<f64> {
    x0.iter()
        .map(|v| if v.abs() > SCALE_ABOVE { v.abs() } else { 1.0 })
        .collect()
}

/// `nlp` in the variables `x̃ = D⁻¹ x`.
pub struct VarScaled<'a> {
    inner: &'a dyn Nlp,
    d: Vec<f64>,
    /// The original bounds: `D x̃` is projected onto them, so that rounding
    /// in `(l/d)·d` never evaluates the problem outside its bounds.
    lower: Vec<f64>,
    upper: Vec<f64>,
    blocks: Vec<ConstraintBlock>,
    jac: Vec<(usize, usize)>,
    hess: Vec<(usize, usize)>,
    elements: Vec<Element>,
}

impl<'a> VarScaled<'a> {
    /// `inner` in the variables `x̃ = D⁻¹ x`, with `st` the structure of
    /// `inner` (its patterns and bounds are reused, so that the structure
    /// methods of `inner` are still called once per solve); returns the
    /// problem and its structure (bounds divided by `D`).
    pub fn new(inner: &'a dyn Nlp, d: Vec<f64>, st: &Structure) -> (Self, Structure) {
        let mut scaled = st.clone();
        for ((l, u), d) in scaled
            .x_lower
            .iter_mut()
            .zip(scaled.x_upper.iter_mut())
            .zip(&d)
        {
            *l /= d;
            *u /= d;
        }
        let s = Self {
            inner,
            d,
            lower: st.x_lower.clone(),
            upper: st.x_upper.clone(),
            blocks: st.blocks.clone(),
            jac: st.jacobian.clone(),
            hess: st.hessian.clone(),
            elements: st.elements.clone(),
        };
        (s, scaled)
    }

    /// The scale factors `D`.
    pub fn scale(&self) -> &[f64] {
        &self.d
    }

    /// `x = D x̃`, projected onto the original bounds.
    pub fn unscale(&self, xs: &[f64]) -> Vec<f64> {
        xs.iter()
            .zip(&self.d)
            .zip(self.lower.iter().zip(&self.upper))
            .map(|((x, d), (l, u))| (x * d).max(*l).min(*u))
            .collect()
    }
}

impl Nlp for VarScaled<'_> {
    fn num_variables(&self) -> usize {
        self.d.len()
    }

    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for (((l, u), (lo, up)), d) in lower
            .iter_mut()
            .zip(upper.iter_mut())
            .zip(self.lower.iter().zip(&self.upper))
            .zip(&self.d)
        {
            *l = lo / d;
            *u = up / d;
        }
    }

    fn initial_point(&self, x0: &mut [f64]) {
        self.inner.initial_point(x0);
        for (x, d) in x0.iter_mut().zip(&self.d) {
            *x /= d;
        }
    }

    fn blocks(&self) -> Vec<ConstraintBlock> {
        self.blocks.clone()
    }

    fn objective(&self, x: &[f64]) -> f64 {
        self.inner.objective(&self.unscale(x))
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        self.inner.gradient(&self.unscale(x), grad);
        for (g, d) in grad.iter_mut().zip(&self.d) {
            *g *= d;
        }
    }

    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        self.inner.constraints(&self.unscale(x), g);
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac.clone()
    }

    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.inner.jacobian_values(&self.unscale(x), values);
        for (v, &(_, j)) in values.iter_mut().zip(&self.jac) {
            *v *= self.d[j];
        }
    }

    fn has_hessian(&self) -> bool {
        self.inner.has_hessian()
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess.clone()
    }

    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) {
        self.inner
            .hessian_values(&self.unscale(x), sigma, lambda, values);
        for (v, &(i, j)) in values.iter_mut().zip(&self.hess) {
            *v *= self.d[i] * self.d[j];
        }
    }

    fn elements(&self) -> Vec<Element> {
        self.elements.clone()
    }

    fn element_objective_gradient(&self, element: usize, x: &[f64], grad_local: &mut [f64]) {
        self.inner
            .element_objective_gradient(element, &self.unscale(x), grad_local);
        for (g, &j) in grad_local.iter_mut().zip(&self.elements[element].vars) {
            *g *= self.d[j];
        }
    }
}
