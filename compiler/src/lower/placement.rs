//! Foot placement: where the feet in contact are on the ground.
//!
//! The first foot in contact at the start stands at the origin: that fixes
//! the translation gauge of the problem. Every
//! other foot in contact at the start stands at a free placement (forward,
//! and lateral in 3-D), and every foot put down stands at `x = step` with a
//! free lateral placement (3-D): the step is the distance a half stride
//! travels. Every placed foot is on the ground (`z = 0`) and, with a sole,
//! level (and, in 3-D, at zero yaw).
//!
//! The placement variables follow the durations: the lateral ones of the
//! initial feet and of the touchdowns in that order, then the forward
//! ones of the initial feet, as their rows are written.

use super::kernel::{Kernel, Target};
use super::layout::Layout;
use super::{Builder, GroupKind, VarBlock};
use crate::ir::{self, ConstraintKind, EventKind};
use crate::source::SrcSpan;

/// A foot placement row set: `(phase, node, foot, lateral variable, x)`
/// with `x` NaN for a free forward placement.
type Placement = (usize, usize, usize, Option<usize>, f64);

/// The gait's `step` entry with its label, for the groups whose rows
/// depend on it (diagnostics).
pub(super) fn step_label(p: &ir::Problem) -> Option<(SrcSpan, String)> {
    p.spans
        .step
        .map(|sp| (sp, format!("the step, {} m, set here", p.gait.step)))
}

impl Builder<'_> {
    /// The foot-placement rows and their variables (appended to `l`).
    pub(super) fn foot_placements(&mut self, l: &mut Layout) {
        let (p, robot) = (self.p, self.r);
        let planar = robot.planar;
        let place_span = self
            .constraint_span(|k| matches!(k, ConstraintKind::FootPlacement(_)))
            .or(p.spans.gait);
        let mut place_vars = Vec::new();
        let place_tag = self.group(
            "foot_placement",
            "stance feet at fp_d, soles level",
            GroupKind::Equality,
            place_span,
        );
        let step_label = step_label(p);
        // A foot put down goes to x = step.
        if let Some(sl) = &step_label
            && p.gait
                .events
                .iter()
                .any(|e| matches!(e.kind, EventKind::Touchdown { .. }))
        {
            self.groups[place_tag as usize].related.push(sl.clone());
        }
        let lateral = |n: &mut usize, place_vars: &mut Vec<usize>| -> usize {
            place_vars.push(*n);
            *n += 1;
            *n - 1
        };
        let mut placements: Vec<Placement> = Vec::new();
        for (slot, &f) in l.phases[0].contacts.iter().enumerate() {
            let y = if slot == 0 || planar {
                None
            } else {
                Some(lateral(&mut l.n, &mut place_vars))
            };
            let x = if slot == 0 { 0.0 } else { f64::NAN };
            placements.push((0, 0, f, y, x));
        }
        for (pi, ph) in l.phases.iter().enumerate() {
            for (_, e) in super::events::events_after(p, pi) {
                if let EventKind::Touchdown { foot, .. } = e.kind {
                    let y = if planar {
                        None
                    } else {
                        Some(lateral(&mut l.n, &mut place_vars))
                    };
                    placements.push((pi, ph.nodes - 1, foot.0, y, p.gait.step));
                }
            }
        }
        for (pi, k, f, y, x) in placements {
            let mut vars: Vec<usize> = l.node_vars(pi, k).collect();
            let mut axes = Vec::new();
            if x.is_nan() {
                vars.push(lateral(&mut l.n, &mut place_vars));
                axes.push((0, Target::Var(vars.len() - 1)));
            } else {
                axes.push((0, Target::Const(x)));
            }
            if !planar {
                match y {
                    Some(iy) => {
                        vars.push(iy);
                        axes.push((1, Target::Var(vars.len() - 1)));
                    }
                    None => axes.push((1, Target::Const(0.0))),
                }
            }
            axes.push((2, Target::Const(0.0)));
            let flat = robot.feet[f].sole.is_some();
            self.push(
                place_tag,
                format!(
                    "foot_placement[{}][{}][{k}]",
                    robot.feet[f].name, l.phases[pi].name
                ),
                Kernel::FootPlace {
                    foot: f,
                    axes,
                    flat,
                    planar,
                    yaw: flat && !planar,
                },
                vars,
                0.0,
                0.0,
            );
        }
        if !place_vars.is_empty() {
            l.var_blocks.push(VarBlock {
                name: "foot placements".into(),
                start: place_vars[0],
                len: place_vars.len(),
            });
        }
    }
}
