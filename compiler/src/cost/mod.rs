//! Cost terms (paper Sect. 4.2), one module each.
//!
//! A module holds everything about its term: its spec name, its checks
//! ([`Term::check`]), its IR form (the module's type, a variant of
//! [`CostKind`]), its normalisation ([`Term::normalisation`]), where its
//! instances lie in the quadrature ([`Term::lower`]: one per interval or
//! one per node), its integrand (what it integrates over time at one
//! instant: a function generic over the scalar that its kernel's
//! quadrature evaluates, and [`Term::integrand`] at `f64` for the plots)
//! and its kernel (an `eval` generic over the scalar, [`PathKernelRule`],
//! as the constraint kernels have; a kernel per interval gives its share
//! of the integral, [`IntervalKernel`]). The
//! `cost` block's line syntax, `WEIGHT * TERM per step`, is shared by
//! every term and is read by the checker (`check/costs.rs`); the
//! normalisation by the step (`per step`) and the weight apply to every
//! term alike in the lowering (`lower/costs.rs`).
//!
//! A term is registered by one line of the `cost_terms!` list below, which
//! generates [`CostKind`] (the IR enum) and [`CostKernel`] (the kernels'
//! enum) with exhaustive `match`es, so a term that misses a rule is a
//! compile error.

use crate::check::Checker;
use crate::constraint::{KernelInput, PathKernelRule};
use crate::ir;
use crate::lower::kernel::{Dur, NodeShape};
use crate::lower::robot::{Real, RobotModel, c};
use crate::lower::{CostLower, LowerError};
use crate::source::SrcSpan;

/// Declares the registry: one line per term, `Variant(module::Type)`, in
/// the order the spec's terms are listed to users. The line also declares
/// the module (`compiler/src/cost/module.rs`).
macro_rules! cost_terms {
    ($( $(#[doc = $doc:literal])+ $name:ident($module:ident :: $term:ident), )+) => {
        $( pub mod $module; )+

        /// A cost term in the IR: one variant per registered term.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum CostKind {
            $( $(#[doc = $doc])+ $name($module::$term), )+
        }

        /// The kernel of a cost instance: one variant per registered term
        /// (its [`Term::Kernel`]).
        #[derive(Debug, Clone, PartialEq)]
        pub enum CostKernel {
            $( $(#[doc = $doc])+ $name(<$module::$term as Term>::Kernel), )+
        }

        impl CostKind {
            /// Every term's spec name, in registry order.
            pub fn names() -> Vec<&'static str> {
                vec![$( <$module::$term as Term>::NAME, )+]
            }

            /// The term named `name`.
            pub fn from_name(name: &str) -> Option<CostKind> {
                $(
                    if name == <$module::$term as Term>::NAME {
                        return Some(CostKind::$name($module::$term::default()));
                    }
                )+
                None
            }

            /// The term's spec name.
            pub fn name(&self) -> &'static str {
                match self { $( CostKind::$name(_) => <$module::$term as Term>::NAME, )+ }
            }

            /// Checks what the term needs of the robot (see [`Term::check`]).
            pub(crate) fn check(&self, p: &mut CostCheck<'_>) -> bool {
                match self { $( CostKind::$name(t) => t.check(p), )+ }
            }

            /// The term's own normalisation (see [`Term::normalisation`]).
            pub fn normalisation(&self, p: &ir::Problem, mass: f64) -> f64 {
                match self { $( CostKind::$name(t) => t.normalisation(p, mass), )+ }
            }

            /// The term's integrand at one instant (see [`Term::integrand`]).
            pub fn integrand(&self, at: &Instant<'_>) -> f64 {
                match self { $( CostKind::$name(t) => t.integrand(at), )+ }
            }

            /// The integrand's formula and unit (see [`Term::INTEGRAND`]).
            pub fn integrand_label(&self) -> (&'static str, &'static str) {
                match self { $( CostKind::$name(_) => <$module::$term as Term>::INTEGRAND, )+ }
            }

            /// Pushes the term's instances (see [`Term::lower`]).
            pub(crate) fn lower(&self, l: &mut CostLower<'_>) -> Result<(), LowerError> {
                match self { $( CostKind::$name(t) => t.lower(l), )+ }
            }
        }

        impl CostKernel {
            /// Number of rows (a cost instance has one).
            pub fn rows(&self, r: &RobotModel) -> usize {
                match self { $( CostKernel::$name(k) => k.rows(r), )+ }
            }

            /// The locals the kernel reads directly (see
            /// [`PathKernelRule::direct_locals`]).
            pub fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
                match self { $( CostKernel::$name(k) => k.direct_locals(s, locals), )+ }
            }

            /// The contacts of the node dynamics at the instance's node, if
            /// the kernel reads them.
            pub fn dyn_contacts(&self) -> Option<&[usize]> {
                match self { $( CostKernel::$name(k) => k.dyn_contacts(), )+ }
            }

            /// Evaluates the instance's value (see [`PathKernelRule::eval`]).
            pub fn eval<T: Real>(&self, input: KernelInput<'_, T>, out: &mut [T]) {
                match self { $( CostKernel::$name(k) => k.eval(input, out), )+ }
            }
        }
    };
}

cost_terms! {
    /// J_s1, eq. (4): the integral of Σ (N_x² + N_y²) / F_z² over the feet
    /// in contact.
    FriDeviation(fri_deviation::FriDeviation),
    /// J_e1, eq. (5): the integral of Σ R_i (u_i / (G_i K_i))².
    JouleLoss(joule_loss::JouleLoss),
    /// J_e2, eq. (6): the integral of Σ |u_i q̇_i| over m g v.
    SpecificResistance(specific_resistance::SpecificResistance),
    /// The integral of Σ u_i².
    TorqueSquared(torque_squared::TorqueSquared),
}

/// One cost term's rules (see the module docs).
pub trait Term: Sized + Default + Copy {
    /// The kernel its instances evaluate (one row each: the instance's
    /// share of the integral).
    type Kernel: PathKernelRule + Clone + std::fmt::Debug + PartialEq;

    /// Its spec name.
    const NAME: &'static str;

    /// Its integrand's formula and unit, as the plots label them (before
    /// the normalisations, which the plots apply).
    const INTEGRAND: (&'static str, &'static str);

    /// Checks what the term needs of the robot, reporting what is missing;
    /// `false` drops the term.
    fn check(&self, _: &mut CostCheck<'_>) -> bool {
        true
    }

    /// The factor the integral is divided by besides the step of
    /// `per step` (1 unless the term has its own normalisation), for a
    /// robot of total mass `mass` \[kg\].
    fn normalisation(&self, _: &ir::Problem, _mass: f64) -> f64 {
        1.0
    }

    /// What the term integrates over time at the instant `at`, unweighted
    /// and before its normalisations: the module's integrand function,
    /// which its kernel's quadrature evaluates at the knots, at `f64`.
    fn integrand(&self, at: &Instant<'_>) -> f64;

    /// Pushes its instances over the half stride, through
    /// `CostLower::per_interval` or `CostLower::per_node`.
    fn lower(&self, l: &mut CostLower<'_>) -> Result<(), LowerError>;
}

/// The kernel of a term with one instance per interval
/// (`CostLower::per_interval`): the instance's locals are node k, node k+1
/// and the phase duration when it is variable, it reads the knots'
/// velocities and torques and the duration, and its one row is
/// [`IntervalKernel::integral`].
pub trait IntervalKernel {
    /// The phase duration and the interval's share of it.
    fn interval(&self) -> (Dur, f64);

    /// The interval's share of the integral, of the locals `x` and the
    /// interval's length `h`.
    fn integral<T: Real>(&self, s: &NodeShape, x: &[T], h: T) -> T;
}

impl<K: IntervalKernel> PathKernelRule for K {
    fn rows(&self, _: &RobotModel) -> usize {
        1
    }

    /// Both knots' velocities and torques and the duration.
    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        let n = s.per_node();
        (0..locals)
            .map(|j| j >= 2 * n || (s.nq..s.tau().end).contains(&(j % n)))
            .collect()
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let (dur, frac) = self.interval();
        let h = dur.get(k.x) * c(frac);
        out[0] = self.integral(k.s, k.x, h);
    }
}

/// One instant of a motion as [`Term::integrand`] reads it: the solved
/// gait's quantities, for the plots.
#[derive(Clone, Copy, Debug)]
pub struct Instant<'a> {
    /// The spec's joint of each torque (the actuated joints in order).
    pub joints: &'a [&'a ir::Joint],
    /// The torques \[N m\].
    pub tau: &'a [f64],
    /// The actuated joints' velocities.
    pub v: &'a [f64],
    /// `(N_x, N_y, F_z)` of each foot in contact: the moment about the
    /// sole reference point and the normal force.
    pub contacts: &'a [(f64, f64, f64)],
}

/// What a term's unweighted integral over the half stride is multiplied
/// by before its weight: `1/s` for `per step` (eq. 5) over the term's own
/// normalisation, for a robot of total mass `mass` \[kg\]. The
/// lowering's cost factor and the plots' integrands both apply it.
pub fn factor(p: &ir::Problem, term: &ir::CostTerm, mass: f64) -> f64 {
    let per_step = if term.per_step && p.gait.step > 0.0 {
        1.0 / p.gait.step
    } else {
        1.0
    };
    per_step / term.kind.normalisation(p, mass)
}

/// Knot `k` of a per-interval instance's locals `x` (0: node k, 1: node
/// k+1): its velocities and its torques.
pub(crate) fn knot<'a, T>(s: &NodeShape, x: &'a [T], k: usize) -> (&'a [T], &'a [T]) {
    let o = k * s.per_node();
    (
        &x[o + s.nq..o + s.nq + s.nv],
        &x[o + s.tau().start..o + s.tau().end],
    )
}

/// What a term's check reads: the checker, the term's span and the robot.
pub struct CostCheck<'a> {
    /// The checker (diagnostics).
    pub(crate) c: &'a mut Checker,
    /// The term's name in the spec.
    pub(crate) span: SrcSpan,
    /// The robot, when it checked.
    pub(crate) robot: Option<&'a ir::Robot>,
}

#[cfg(test)]
mod tests {
    use super::CostKind;

    /// Each term is listed, with its meaning, in `docs/language.md`'s cost
    /// section.
    #[test]
    fn every_term_is_in_the_language_reference() {
        let doc = include_str!("../../../docs/language.md");
        let section = doc
            .split("## cost\n")
            .nth(1)
            .and_then(|s| s.split("\n## ").next())
            .expect("a cost section");
        for name in CostKind::names() {
            assert!(
                section
                    .lines()
                    .any(|l| l.trim_start().starts_with(&format!("- `{name}`: "))),
                "docs/language.md's cost section has no line `- `{name}`: …`"
            );
            assert_eq!(CostKind::from_name(name).map(|k| k.name()), Some(name));
        }
    }
}
