//! `swing_height FOOT >= PROFILE`: the swing foot's sole stays above a
//! height profile of time, `z(t) ≥ profile(t)` (paper item 3), at the
//! phase's interior nodes (at its ends the foot touches the ground).
//! W0005 warns of a profile that rises where the foot leaves the ground at
//! rest.

use super::{
    ConstraintKind, Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule,
    Site, only,
};
use crate::check::Checker;
use crate::check::units::Dim;
use crate::check::values::ExprEnv;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, EventKind, Expr, FootId};
use crate::lower::kernel::{Dur, NodeShape, eval_expr};
use crate::lower::robot::{Real, RobotModel, c};
use humanoid_grammar::{OpKind, Term};

/// The swing foot and its profile.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingHeight {
    /// The swing foot.
    pub foot: FootId,
    /// Lower bound on the height (m) as a function of time.
    pub profile: Expr,
}

/// Row `z_foot − profile(t_node)` (≥ 0). Locals: the node, then the
/// duration if variable.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightKernel {
    /// Foot.
    pub foot: usize,
    /// Profile expression.
    pub profile: Expr,
    /// The node's time as a fraction of the phase duration.
    pub at: f64,
    /// Phase duration.
    pub dur: Dur,
    /// Durations of every phase for `Expr::Duration` (fixed ones; the own
    /// phase's comes from `dur`).
    pub durations: Vec<f64>,
    /// Index of the own phase.
    pub phase: usize,
}

impl Kind for SwingHeight {
    type Kernel = HeightKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("swing_height", "swing_height FOOT >= PROFILE")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let v = p.relation_at(OpKind::Ge, 1)?;
        let foot = p.foot(0)?;
        p.swing_foot(foot, 0);
        let Term::Expr(e) = &p.entry.terms[1 + v] else {
            p.error_at(
                v,
                Code::MalformedConstraint,
                "expected a height profile",
                "expected a value",
            );
            return None;
        };
        let env = ExprEnv {
            time: true,
            phase: (p.phases.len() == 1).then(|| p.phases[0].0),
            phases: &p.ctx.phases,
        };
        let (profile, d) = p.c.expr(p.f, e, &env)?;
        let zero = matches!(profile, ir::Expr::Const(x) if x == 0.0);
        if d != Dim::LENGTH && !zero {
            let d = Diagnostic::error(
                Code::WrongDimension,
                format!(
                    "a swing height must be a length (m), found {}",
                    d.describe()
                ),
                p.c.sp(p.f, e.span()),
                format!("this is {}", d.describe()),
            )
            .with_hint("for example `2 cm * sin(pi * t / T)`");
            p.c.push(d);
            return None;
        }
        // A profile that is not a number somewhere in its phases (the
        // square root of a negative, a division by zero) fails every solve.
        if let Some(g) = p.gait {
            let durations = g.nominal_durations();
            for &ph in p.phases {
                let d = durations.get(ph.0).copied().unwrap_or(f64::NAN);
                if !d.is_finite() {
                    continue;
                }
                let bad = (0..=100)
                    .map(|i| d * f64::from(i) / 100.0)
                    .find(|&t| !profile.eval(t, &durations).is_finite());
                if let Some(t) = bad {
                    let d = Diagnostic::error(
                        Code::NotFinite,
                        format!(
                            "the swing-height profile is not a finite number at t = {t:.3} s of phase `{}`",
                            p.ctx.phases[ph.0]
                        ),
                        p.c.sp(p.f, e.span()),
                        format!("{} there", profile.eval(t, &durations)),
                    )
                    .with_hint("a profile is a height at every instant of its phases");
                    p.c.push(d);
                    return None;
                }
            }
        }
        Some(SwingHeight { foot, profile })
    }

    fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
        Site::node_if(!(at.start || at.end || at.contacts.contains(&self.foot.0)))
    }

    fn lower(&self, l: &mut Lower<'_, '_>, _: Site) {
        let (vars, dur) = l.vars_with_duration();
        let k = PathKernel::SwingHeight(HeightKernel {
            foot: self.foot.0,
            profile: self.profile.clone(),
            at: l.at,
            dur,
            durations: l.durations.to_vec(),
            phase: l.phase.0,
        });
        let label = l.label("height", self.foot.0);
        l.push_ge_with("swing height >= profile(t)", label, k, vars, 0.0);
    }

    fn measure(&self, m: &mut Measure<'_>, _: Site) {
        let (pf, _) = m.robot.foot_pose(m.data, self.foot.0);
        let (pi, d) = m.phase;
        let z_min = eval_expr(&self.profile, m.t_phase, Some((pi, d)), m.durations);
        m.offer(
            "swing height profile(t) − z",
            "m",
            z_min - pf[2],
            m.foot_name(self.foot.0),
        );
    }
}

impl PathKernelRule for HeightKernel {
    fn rows(&self, _: &RobotModel) -> usize {
        1
    }

    /// The node's q, then the duration after it.
    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        let mut m = only(locals, 0..s.nq);
        m[s.per_node().min(locals)..].fill(true);
        m
    }

    fn eval<T: Real>(&self, mut k: KernelInput<'_, T>, out: &mut [T]) {
        let (p, _) = k.foot_pose(self.foot, None);
        let d = self.dur.get(k.x);
        let t = d * c(self.at);
        out[0] = p[2] - eval_expr(&self.profile, t, Some((self.phase, d)), &self.durations);
    }
}

/// W0005: a swing-height profile that rises with a positive slope at the
/// start of a phase whose swing foot was in contact just before, with no
/// impact in between (so it leaves the ground at rest). `z(t) ≥
/// profile(t)` then asks for an unbounded acceleration as `t → 0`: a grid
/// meets it only at its nodes, with an acceleration that grows as the
/// first interval shrinks.
pub(crate) fn slope_warnings(
    c: &mut Checker,
    g: &ir::Gait,
    periodic: Option<&ir::Periodic>,
    mirror: Option<&ir::Mirror>,
    constraints: &[ir::Constraint],
    spans: &ir::Spans,
) {
    let durations = g.nominal_durations();
    for (ci, con) in constraints.iter().enumerate() {
        let ConstraintKind::SwingHeight(SwingHeight { foot, profile }) = &con.kind else {
            continue;
        };
        for ph in &con.phases {
            let p = ph.0;
            if g.phases[p].contacts.contains(foot) {
                continue;
            }
            // In contact just before: the previous phase, or for the first
            // phase the last one through the periodicity map.
            let before = if p > 0 {
                g.phases[p - 1].contacts.contains(foot)
            } else if let (Some(per), Some(last)) = (periodic, g.phases.last()) {
                let img = if per.mirror {
                    mirror.map_or(*foot, |m| m.foot(*foot))
                } else {
                    *foot
                };
                last.contacts.contains(&img)
            } else {
                false
            };
            // An impact at the boundary gives the lifting foot a velocity.
            let prev = if p > 0 { p - 1 } else { g.phases.len() - 1 };
            let impact = g.events.iter().any(|e| {
                e.after.0 == prev
                    && matches!(
                        e.kind,
                        EventKind::Touchdown {
                            inelastic: true,
                            ..
                        }
                    )
            });
            let d = durations[p];
            if !before || impact || d.is_nan() || d <= 0.0 {
                continue;
            }
            let eps = 1e-6 * d;
            let slope = (profile.eval(eps, &durations) - profile.eval(0.0, &durations)) / eps;
            if slope > 1e-3
                && let Some(span) = spans.constraints.get(ci)
            {
                c.push(
                    Diagnostic::warning(
                        Code::SwingProfileCorner,
                        format!(
                            "the swing-height profile of `{}` rises at {:.3} m/s at the start of phase `{}`, where the foot leaves the ground at rest",
                            con.name, slope, g.phases[p].name
                        ),
                        *span,
                        "a profile with a slope at the lift-off",
                    )
                    .with_hint("no finite acceleration follows it just after the lift-off: the grid meets it only at its nodes, harder the finer the grid; use a profile with zero slope there, e.g. `A * sin(pi * t / T)^2`"),
                );
            }
        }
    }
}
