//! `joule_loss`: J_e1 of the paper's eq. (5), the motors' copper loss
//! `∫ Σ R_i (u_i / (G_i K_i))² dt`: the squared torques weighted by each
//! motor's `R / (G K)²`. It needs the motor data of every free joint.

use super::torque_squared::{TorqueKernel, integrand};
use super::{CostCheck, CostKernel, Instant, Term};
use crate::diagnostic::{Code, Diagnostic};
use crate::ir;
use crate::lower::{CostLower, LowerError};

/// A joint's weight in the loss, `R / (G K)²` of its motor; `None`
/// without motor data.
pub fn weight(j: &ir::Joint) -> Option<f64> {
    j.motor
        .map(|m| m.resistance / (m.gear_ratio * m.torque_constant).powi(2))
}

/// The motors' Joule loss.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct JouleLoss;

impl Term for JouleLoss {
    type Kernel = TorqueKernel;
    const NAME: &'static str = "joule_loss";
    const INTEGRAND: (&'static str, &'static str) = ("sum R (tau/(G K))^2", "W");

    /// NaN for a joint without motor data (which the check rejects).
    fn integrand(&self, at: &Instant<'_>) -> f64 {
        let w: Vec<f64> = at
            .joints
            .iter()
            .map(|j| weight(j).unwrap_or(f64::NAN))
            .collect();
        integrand(&w, at.tau.iter().copied())
    }

    fn check(&self, p: &mut CostCheck<'_>) -> bool {
        let Some(r) = p.robot else {
            return true;
        };
        let missing: Vec<&str> = r
            .free_joints()
            .filter(|(_, j)| j.motor.is_none())
            .map(|(_, j)| j.name.as_str())
            .collect();
        if missing.is_empty() {
            return true;
        }
        p.c.push(
            Diagnostic::error(
                Code::JouleLossWithoutMotors,
                format!(
                    "`joule_loss` needs motor data for every free joint; missing for {}",
                    missing.join(", ")
                ),
                p.span,
                "needs R, G and K per joint",
            )
            .with_hint(
                "add `motor PATTERN { resistance …; gear_ratio …; torque_constant … }` to the robot",
            ),
        );
        false
    }

    fn lower(&self, l: &mut CostLower<'_>) -> Result<(), LowerError> {
        let mut w = vec![1.0; l.shape().nu];
        for (a, id) in l.robot().act_ir.iter().enumerate() {
            let j = &l.problem().robot.joints[id.0];
            w[a] = weight(j).ok_or_else(|| LowerError::MissingMotor(j.name.clone()))?;
        }
        l.per_interval(|dur, frac| {
            CostKernel::JouleLoss(TorqueKernel {
                w: w.clone(),
                dur,
                frac,
            })
        });
        Ok(())
    }
}
