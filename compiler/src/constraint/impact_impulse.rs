//! `impact_impulse`: at an inelastic touchdown the ground gives each foot
//! of the post-impact contact set an impulse Λ that it can give: a push,
//! `Λ_n ≥ 0`, inside the friction cone, `‖Λ_t‖ ≤ μ_t Λ_n`, and for a sole
//! with its centre of pressure inside the sole (the rows of
//! `cop_in_sole` on the impulse). The impulses are those of the impact map
//! at the last node of the phase before the event (the pre-impact state),
//! or in the inverse formulation the impulse variables of that node
//! (`lower::kernel::Kernel::ImpactMap`).
//!
//! The checker adds it, over all phases, to every spec with an inelastic
//! touchdown that does not name it; `impact_impulse off` leaves the
//! impulses free (warning W0007). Where holding the trailing foot needs a
//! pull, the spec lets that foot leave at the impact: a `liftoff` event
//! after the same phase takes it out of the post-impact contact set.

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
};
use crate::diagnostic::{Code, Diagnostic};
use crate::ir;
use crate::lower::kernel::{NodeShape, impulse_variables, node};
use crate::lower::robot::{Real, RobotModel, c};
use humanoid_dynamics::Data;
use humanoid_grammar::{Expr, Term};
use nalgebra::DVector;

/// Admissible impact impulses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImpactImpulse {
    /// `false` for `impact_impulse off`: no rows.
    pub on: bool,
}

/// Rows on the impulse of the foot at `slot` of the post-impact contact set
/// `impact`, in units of the robot's mass (a velocity change, m/s).
#[derive(Debug, Clone, PartialEq)]
pub enum ImpulseKernel {
    /// `μ Λ_n ∓ Λ_x`, then `μ Λ_n ∓ Λ_y` (≥ 0) with `μ = μ_t/√2`
    /// (planar: the first two, `μ = μ_t`).
    Friction {
        /// Post-impact contact set.
        impact: Vec<usize>,
        /// Position of the foot in `impact`.
        slot: usize,
    },
    /// The impulse's centre of pressure in the sole (the rows of
    /// `cop_in_sole`, ≥ 0).
    Sole {
        /// Post-impact contact set.
        impact: Vec<usize>,
        /// Position of the foot in `impact`.
        slot: usize,
    },
}

impl Kind for ImpactImpulse {
    type Kernel = ImpulseKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("impact_impulse", "impact_impulse [off]")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        match p.args() {
            [] => Some(ImpactImpulse { on: true }),
            [Term::Expr(Expr::Ident(i))] if i.name == "off" => {
                let d = Diagnostic::warning(
                    Code::ImpactImpulseOff,
                    "`impact_impulse off`: the ground may pull on a foot at the impact",
                    p.line_span(),
                    "impulses left free",
                )
                .with_hint(
                    "keep the impulses admissible, and let a foot that would need a pull leave at the impact (a `liftoff` event after the same phase)",
                );
                p.c.push(d);
                Some(ImpactImpulse { on: false })
            }
            _ => {
                p.malformed_as(
                    "`impact_impulse` or `impact_impulse off`",
                    "malformed constraint",
                );
                None
            }
        }
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        if !self.on || !at.end {
            return Vec::new();
        }
        at.impact
            .iter()
            .enumerate()
            .map(|(slot, &foot)| Site::Foot { slot, foot })
            .collect()
    }

    fn lower(&self, l: &mut Lower<'_, '_>, site: Site) {
        let Site::Foot { slot, foot } = site else {
            return;
        };
        let impact = l.impact.to_vec();
        let k = PathKernel::ImpactImpulse(ImpulseKernel::Friction {
            impact: impact.clone(),
            slot,
        });
        l.push_ge(
            "impact impulse pushes, inside the friction pyramid",
            l.label("impulse", foot),
            k,
            0.0,
        );
        if l.robot.feet[foot].sole.is_some() {
            let k = PathKernel::ImpactImpulse(ImpulseKernel::Sole { impact, slot });
            l.push_ge(
                "impact impulse's CoP in the sole",
                l.label("impulse_sole", foot),
                k,
                0.0,
            );
        }
    }

    fn measure(&self, m: &mut Measure<'_>, site: Site) {
        let Site::Foot { slot, foot } = site else {
            return;
        };
        let r = m.robot;
        let mut data = Data::<f64>::new(&r.model);
        let v = DVector::from_column_slice(m.v);
        let Some(imp) = r.impact(&mut data, m.q, &v, m.impact).map(|i| i.impulses) else {
            m.offer("impact impulse", "N s", f64::INFINITY, || {
                "singular impact".into()
            });
            return;
        };
        let w = r.wrenches(m.impact, &imp)[slot];
        let at = m.foot_name(foot);
        m.offer("impact impulse −Λ_n", "N s", -w[2], at);
        let cone = super::friction_cone::violation(r, foot, &w);
        m.offer(
            "impact impulse ‖Λ_t‖ − μ_t Λ_n",
            "N s",
            cone,
            m.foot_name(foot),
        );
        if w[2] > 1e-9 {
            r.kinematics(&mut data, m.q);
            let (_, rot) = r.foot_pose(&data, foot);
            if let Some(d) = super::sole::outside(r, foot, &w, &rot, 1.0) {
                m.offer(
                    "impact impulse's CoP outside the sole",
                    "m",
                    d,
                    m.foot_name(foot),
                );
            }
        }
    }
}

impl ImpulseKernel {
    fn at(&self) -> (&[usize], usize) {
        match self {
            ImpulseKernel::Friction { impact, slot } | ImpulseKernel::Sole { impact, slot } => {
                (impact, *slot)
            }
        }
    }
}

impl PathKernelRule for ImpulseKernel {
    fn rows(&self, r: &RobotModel) -> usize {
        match self {
            ImpulseKernel::Friction { .. } | ImpulseKernel::Sole { .. } if r.planar => 2,
            ImpulseKernel::Friction { .. } | ImpulseKernel::Sole { .. } => 4,
        }
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        let mut m = only(locals, 0..s.nq + s.nv);
        // The inverse formulation's impulse variables.
        if s.inverse() && s.nm > 0 {
            m[s.mid()..s.per_node().min(locals)].fill(true);
        }
        m
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { r, s, data, x, .. } = k;
        let (impact, slot) = self.at();
        let (q, v, _) = node(s, x, 0);
        let imp = impulse_variables(r, s, x, impact)
            .or_else(|| r.impact(data, &q, &v, impact).map(|i| i.impulses));
        let Some(imp) = imp else {
            out.fill(c(f64::NAN));
            return;
        };
        let scale: T = c(1.0 / r.model.total_mass.max(1e-9));
        let w = r.wrenches(impact, &imp)[slot].map(|w| w * scale);
        let f = impact[slot];
        match self {
            ImpulseKernel::Friction { .. } => {
                let mu = if r.planar {
                    r.feet[f].mu_t
                } else {
                    r.feet[f].mu_t / std::f64::consts::SQRT_2
                };
                let n = c::<T>(mu) * w[2];
                out[0] = n - w[0];
                out[1] = n + w[0];
                if !r.planar {
                    out[2] = n - w[1];
                    out[3] = n + w[1];
                }
            }
            ImpulseKernel::Sole { .. } => super::sole::cop_rows(r, data, &q, f, &w, 1.0, out),
        }
    }
}

/// Adds `impact_impulse` over all phases when the gait has an inelastic
/// touchdown (and no constraint of the spec is of this kind,
/// [`super::add_default`]); its span is the first such touchdown's.
pub(crate) fn by_default(
    g: &ir::Gait,
    constraints: &mut Vec<ir::Constraint>,
    spans: &mut ir::Spans,
) {
    let touchdown = g.events.iter().position(|e| {
        matches!(
            e.kind,
            ir::EventKind::Touchdown {
                inelastic: true,
                ..
            }
        )
    });
    let Some(ei) = touchdown else {
        return;
    };
    let Some(&span) = spans.events.get(ei) else {
        return;
    };
    let kind = super::ConstraintKind::ImpactImpulse(ImpactImpulse { on: true });
    super::add_default(g, constraints, spans, "impact_impulse", kind, span);
}
