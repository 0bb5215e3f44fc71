//! The period and the duration fractions: linear rows in the free phase
//! durations.
//!
//! The half stride lasts the sum of its phase durations. A fixed period
//! makes that sum an equality (written as an inequality with equal
//! bounds), a bounded one an inequality; the fixed durations enter as a
//! constant. A duration given as a fraction of the period is a plain range
//! in seconds when the period is fixed ([`Layout`]); otherwise it is two
//! rows, `T_i ≥ a Σ T` and `T_i ≤ b Σ T`, linear in the durations.

use super::kernel::Kernel;
use super::layout::{Layout, fixed_period};
use super::{Builder, DurLayout, GroupKind};
use crate::ir::{Duration, Period};

impl Builder<'_> {
    /// The period row and the duration-fraction rows, given the fixed
    /// `durations` (NaN where variable).
    pub(super) fn period(&mut self, l: &Layout, durations: &[f64]) {
        let p = self.p;
        let phases = &l.phases;
        let fixed_period = fixed_period(&p.gait);
        let var_durs: Vec<(usize, usize)> = phases
            .iter()
            .enumerate()
            .filter_map(|(i, ph)| match ph.dur {
                DurLayout::Var(v) => Some((i, v)),
                _ => None,
            })
            .collect();
        let fixed_sum: f64 = durations.iter().filter(|d| !d.is_nan()).sum();
        if !var_durs.is_empty() {
            let vars: Vec<usize> = var_durs.iter().map(|x| x.1).collect();
            let ones = vec![1.0; vars.len()];
            let row = match p.gait.period {
                Period::Fixed(t) => Some(("sum of durations = period", t, t)),
                Period::Between(lo, hi) => Some(("period bounds", lo, hi)),
                Period::Free => None,
            };
            if let Some((what, lo, hi)) = row {
                let tag = self.group("period", what, GroupKind::Inequality, p.spans.gait);
                self.push(
                    tag,
                    "period".into(),
                    Kernel::Linear { coef: ones },
                    vars.clone(),
                    lo - fixed_sum,
                    hi - fixed_sum,
                );
            }
            if fixed_period.is_none() {
                for (i, ph) in p.gait.phases.iter().enumerate() {
                    if let Duration::FractionOfPeriod(a, bb) = ph.duration {
                        let tag = self.group(
                            "duration",
                            "phase fraction of the period",
                            GroupKind::Inequality,
                            p.spans.phases.get(i).copied(),
                        );
                        for (frac, lo, hi) in
                            [(a, 0.0, f64::INFINITY), (bb, f64::NEG_INFINITY, 0.0)]
                        {
                            let coef: Vec<f64> = var_durs
                                .iter()
                                .map(|&(j, _)| if j == i { 1.0 - frac } else { -frac })
                                .collect();
                            self.push(
                                tag,
                                format!("duration[{}]", ph.name),
                                Kernel::Linear { coef },
                                vars.clone(),
                                lo + frac * fixed_sum,
                                hi + frac * fixed_sum,
                            );
                        }
                    }
                }
            }
        }
    }
}
