//! The variables of the NLP, in order, and their bounds.
//!
//! The nodes come first, phase by phase and node by node, each node one
//! contiguous run `[q; v; τ]` ([`NodeShape::per_node`]; in the inverse
//! formulation `[q; v; τ; a; f; a_m; f_m]`): a kernel over
//! one node or one interval reads one run or two adjacent ones, a
//! contiguous slice of `x`. Then one variable per phase duration the spec
//! leaves free, then the foot placements, which the placement rows append
//! as they are written (`placement`).
//!
//! A bound on a variable is a bound, not a row: a free duration stays
//! within its range (a fraction of a fixed period is a range in seconds,
//! and every duration is at least 1 ms, so that every interval has a
//! positive length), a `bounds` constraint narrows the joint limits it
//! names at every node of its phases, and a floating base's quaternion
//! components stay within [−1, 1].

use std::ops::Range;

use super::kernel::{Dur, NodeShape};
use super::{Builder, DurLayout, GroupKind, PhaseLayout, RobotModel, VarBlock};
use crate::ir::{self, Duration, Period};
use crate::source::SrcSpan;

/// The period when the spec fixes it.
pub(super) fn fixed_period(gait: &ir::Gait) -> Option<f64> {
    match gait.period {
        Period::Fixed(t) => Some(t),
        _ => None,
    }
}

/// Where the variables are.
pub(super) struct Layout {
    /// Node layout.
    pub(super) shape: NodeShape,
    /// Variables per node.
    pub(super) stride: usize,
    /// Phases.
    pub(super) phases: Vec<PhaseLayout>,
    /// Variable blocks.
    pub(super) var_blocks: Vec<VarBlock>,
    /// Variables so far.
    pub(super) n: usize,
    /// Bounds `(variable, lower, upper)` of the free durations.
    pub(super) dur_bounds: Vec<(usize, f64, f64)>,
}

impl Layout {
    /// The nodes of every phase, then the free durations.
    pub(super) fn of(p: &ir::Problem, robot: &RobotModel) -> Self {
        let inverse = p.discretization.formulation == ir::Formulation::Inverse;
        let hs = p.discretization.scheme == ir::Scheme::HermiteSimpson;
        let (na, nf) = if inverse {
            (robot.nv, robot.all_contact_rows())
        } else {
            (0, 0)
        };
        let shape = NodeShape {
            nq: robot.nq,
            nv: robot.nv,
            nu: robot.nu(),
            na,
            nf,
            nm: if hs { na + nf } else { 0 },
        };
        let stride = shape.per_node();
        let fixed_period = fixed_period(&p.gait);
        // Variables: nodes of every phase, then durations, then placements.
        let mut phases = Vec::new();
        let mut var_blocks = Vec::new();
        let mut n = 0;
        for ph in &p.gait.phases {
            phases.push(PhaseLayout {
                name: ph.name.clone(),
                contacts: ph.contacts.iter().map(|f| f.0).collect(),
                nodes: ph.nodes,
                mesh: ph.node_fractions(),
                first_var: n,
                dur: DurLayout::Fixed(0.0),
            });
            for (what, len) in [
                ("q", shape.nq),
                ("v", shape.nv),
                ("tau", shape.nu),
                ("a", shape.na),
                ("f", shape.nf),
                ("mid", shape.nm),
            ] {
                if len == 0 {
                    continue;
                }
                var_blocks.push(VarBlock {
                    name: format!("{}.{what}", ph.name),
                    start: n,
                    len: len * ph.nodes,
                });
            }
            n += stride * ph.nodes;
        }
        let mut dur_bounds = Vec::new();
        let dur_start = n;
        for (i, ph) in p.gait.phases.iter().enumerate() {
            let (lo, hi) = match ph.duration {
                Duration::Fixed(d) => {
                    phases[i].dur = DurLayout::Fixed(d);
                    continue;
                }
                Duration::Between(a, b) => (a, b),
                Duration::FractionOfPeriod(a, b) => match fixed_period {
                    Some(t) => (a * t, b * t),
                    None => (1e-3, f64::INFINITY),
                },
            };
            phases[i].dur = DurLayout::Var(n);
            dur_bounds.push((n, lo.max(1e-3), hi));
            n += 1;
        }
        if n > dur_start {
            var_blocks.push(VarBlock {
                name: "durations".into(),
                start: dur_start,
                len: n - dur_start,
            });
        }
        Layout {
            shape,
            stride,
            phases,
            var_blocks,
            n,
            dur_bounds,
        }
    }

    /// The variables of node `k` of phase `ph`.
    pub(super) fn node_vars(&self, ph: usize, k: usize) -> Range<usize> {
        let s = self.phases[ph].first_var + k * self.stride;
        s..s + self.stride
    }

    /// The duration of phase `ph` as a kernel reads it, pushing its
    /// variable onto `vars` when it is one.
    pub(super) fn dur_of(&self, ph: usize, vars: &mut Vec<usize>) -> Dur {
        match self.phases[ph].dur {
            DurLayout::Fixed(d) => Dur::Fixed(d),
            DurLayout::Var(i) => {
                vars.push(i);
                Dur::Var(vars.len() - 1)
            }
        }
    }

    /// The fixed phase durations (NaN where variable).
    pub(super) fn fixed_durations(&self) -> Vec<f64> {
        self.phases
            .iter()
            .map(|ph| match ph.dur {
                DurLayout::Fixed(d) => d,
                DurLayout::Var(_) => f64::NAN,
            })
            .collect()
    }
}

impl Builder<'_> {
    /// The variable bounds `(lower, upper)`: the free durations', the
    /// joint limits of every `bounds` constraint in `bounds_spans`
    /// (`(phase, set, span)`, one group each) and the base quaternion's.
    pub(super) fn variable_bounds(
        &mut self,
        l: &Layout,
        bounds_spans: &[(usize, ir::BoundSet, Option<SrcSpan>)],
    ) -> (Vec<f64>, Vec<f64>) {
        let (p, robot) = (self.p, self.r);
        let (n, shape) = (l.n, &l.shape);
        let mut x_lower = vec![f64::NEG_INFINITY; n];
        let mut x_upper = vec![f64::INFINITY; n];
        for &(v, lo, hi) in &l.dur_bounds {
            x_lower[v] = lo;
            x_upper[v] = hi;
        }
        for (pi, set, span) in bounds_spans {
            let what = format!(
                "{}{}{}",
                if set.position { "q " } else { "" },
                if set.velocity { "v " } else { "" },
                if set.torque { "tau" } else { "" }
            );
            let con_name = p
                .constraints
                .iter()
                .zip(&p.spans.constraints)
                .find(|(_, s)| Some(**s) == *span)
                .map_or("bounds".to_string(), |(c, _)| c.name.clone());
            self.group(&con_name, what.trim(), GroupKind::Bounds, *span);
            for k in 0..l.phases[*pi].nodes {
                let base = l.node_vars(*pi, k).start;
                for (a, id) in robot.act_ir.iter().enumerate() {
                    let j = &p.robot.joints[id.0];
                    let mut set_b = |idx: usize, bd: Option<ir::Bounds>| {
                        if let Some(bd) = bd {
                            x_lower[idx] = x_lower[idx].max(bd.lower);
                            x_upper[idx] = x_upper[idx].min(bd.upper);
                        }
                    };
                    if set.position {
                        set_b(base + robot.act_q[a], j.position);
                    }
                    if set.velocity {
                        set_b(base + shape.nq + robot.act_v[a], j.velocity);
                    }
                    if set.torque {
                        set_b(base + shape.tau().start + a, j.torque);
                    }
                }
            }
        }
        if shape.inverse() {
            // The forces of the feet not in contact, and the midpoint block
            // of a phase's last node (no interval starts there), are zero.
            for (pi, ph) in l.phases.iter().enumerate() {
                for k in 0..ph.nodes {
                    let base = l.node_vars(pi, k).start;
                    let mut zero = |i: usize| {
                        x_lower[i] = 0.0;
                        x_upper[i] = 0.0;
                    };
                    let blocks: &[usize] = if shape.nm == 0 {
                        &[0]
                    } else if k + 1 == ph.nodes {
                        (shape.mid()..shape.per_node()).for_each(|i| zero(base + i));
                        &[0]
                    } else {
                        &[0, 1]
                    };
                    for &b in blocks {
                        let o = base
                            + if b == 0 {
                                shape.force()
                            } else {
                                shape.mid() + shape.na
                            };
                        for f in (0..robot.feet.len()).filter(|f| !ph.contacts.contains(f)) {
                            let at = o + robot.force_slot(f);
                            (at..at + robot.feet[f].rows.len()).for_each(&mut zero);
                        }
                    }
                }
                // An impact after the phase: its last node's midpoint block
                // holds v⁺ and the impulses of the feet it closes.
                let set = super::impact_set(p, &l.phases, pi);
                if shape.nm > 0 && !set.is_empty() {
                    let base = l.node_vars(pi, ph.nodes - 1).start + shape.mid();
                    let mut free = |i: usize| {
                        x_lower[i] = f64::NEG_INFINITY;
                        x_upper[i] = f64::INFINITY;
                    };
                    (base..base + shape.nv).for_each(&mut free);
                    for &f in &set {
                        let at = base + shape.na + robot.force_slot(f);
                        (at..at + robot.feet[f].rows.len()).for_each(&mut free);
                    }
                }
            }
        }
        if robot.floating {
            for (pi, ph) in l.phases.iter().enumerate() {
                for k in 0..ph.nodes {
                    let base = l.node_vars(pi, k).start;
                    for i in 3..7 {
                        x_lower[base + i] = -1.0;
                        x_upper[base + i] = 1.0;
                    }
                }
            }
        }
        (x_lower, x_upper)
    }
}
