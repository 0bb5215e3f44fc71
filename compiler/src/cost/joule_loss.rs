//! `joule_loss`: J_e1 of the paper's eq. (5), the motors' copper loss
//! `∫ Σ R_i (u_i / (G_i K_i))² dt`: the squared torques weighted by each
//! motor's `R / (G K)²`. It needs the motor data of every free joint.

use super::torque_squared::TorqueKernel;
use super::{CostCheck, CostKernel, Term};
use crate::diagnostic::{Code, Diagnostic};
use crate::lower::{CostLower, LowerError};

/// The motors' Joule loss.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct JouleLoss;

impl Term for JouleLoss {
    type Kernel = TorqueKernel;
    const NAME: &'static str = "joule_loss";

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
            let m = j
                .motor
                .ok_or_else(|| LowerError::MissingMotor(j.name.clone()))?;
            w[a] = m.resistance / (m.gear_ratio * m.torque_constant).powi(2);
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
