//! `motor_envelope [margin SHARE]`: each actuated joint whose motor has a
//! supply voltage or a current limit stays inside its motor's envelope at
//! every node, with a share of it kept back for feedback on hardware.
//!
//! The motor model is the one of the Joule loss (paper eq. 5): the joint
//! torque is `τ = K G I` and the rotor turns at `G q̇`, so the current is
//! `I = τ / (K G)` and the terminal voltage `V = R I + K G q̇`. Signs: `τ`,
//! `q̇`, `I` and `V` are all positive about the joint's axis, so the
//! back-EMF adds to the voltage when the joint is driven along its motion
//! and subtracts when it brakes. The rows are `|I| ≤ (1 − m) I_max` and
//! `|V| ≤ (1 − m) U` (an H bridge drives either sign), each scaled by its
//! limit. Between the nodes the 1 kHz verification measures both, so the
//! mesh refinement refines where the interpolated motion leaves the
//! envelope.

use super::{
    Instant, KernelInput, Kind, Lower, Measure, Parse, PathKernel, PathKernelRule, Site, only,
};
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::JointId;
use crate::lower::kernel::NodeShape;
use crate::lower::robot::{Real, RobotModel, c};

/// The envelope of every joint with motor limits, and the margin.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorEnvelope {
    /// Share of each limit kept back (0 ≤ m < 1).
    pub margin: f64,
    /// The joints with a current limit or a supply voltage.
    pub joints: Vec<JointEnvelope>,
}

/// One joint's motor limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointEnvelope {
    /// The joint.
    pub joint: JointId,
    /// `K G` (N m / A).
    pub kg: f64,
    /// Armature resistance `R` (ohm).
    pub resistance: f64,
    /// Current limit `I_max` (A).
    pub current: Option<f64>,
    /// Supply voltage `U` (V).
    pub voltage: Option<f64>,
}

/// Rows `(1 − m) ∓ I / I_max` and `(1 − m) ∓ V / U` (≥ 0) of each joint at
/// one node.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeKernel {
    /// `1 − m`.
    pub keep: f64,
    /// Per joint: actuated index, velocity index and limits.
    pub joints: Vec<(usize, usize, JointEnvelope)>,
}

impl Kind for MotorEnvelope {
    type Kernel = EnvelopeKernel;
    const SYNTAX: &'static [(&'static str, &'static str)] =
        &[("motor_envelope", "motor_envelope [margin SHARE]")];

    fn parse(_: &str, p: &mut Parse<'_, '_>) -> Option<Self> {
        let margin = p.margin()?;
        let robot = p.robot?;
        let joints: Vec<JointEnvelope> = robot
            .free_joints()
            .filter_map(|(id, j)| {
                let m = j.motor?;
                (m.current_limit.is_some() || m.voltage.is_some()).then_some(JointEnvelope {
                    joint: id,
                    kg: m.torque_constant * m.gear_ratio,
                    resistance: m.resistance,
                    current: m.current_limit,
                    voltage: m.voltage,
                })
            })
            .collect();
        if joints.is_empty() {
            let d = Diagnostic::error(
                Code::MotorEnvelopeWithoutLimits,
                "`motor_envelope` needs a motor with `voltage` or `current_limit` on a free joint",
                p.line_span(),
                "no motor limits",
            )
            .with_hint("add `voltage …` and `current_limit …` to the robot's `motor` block");
            p.c.push(d);
            return None;
        }
        Some(MotorEnvelope { margin, joints })
    }

    fn sites(&self, _: &Instant<'_>) -> Vec<Site> {
        vec![Site::Node]
    }

    fn lower(&self, l: &mut Lower<'_, '_>, _: Site) {
        let r = l.robot;
        let joints = self
            .joints
            .iter()
            .filter_map(|e| {
                let a = r.act_ir.iter().position(|&id| id == e.joint)?;
                Some((a, r.act_v[a], *e))
            })
            .collect();
        let k = PathKernel::MotorEnvelope(EnvelopeKernel {
            keep: 1.0 - self.margin,
            joints,
        });
        let label = format!("{}.envelope[{}][{}]", l.name, l.phase.1, l.k);
        l.push_ge("motor envelope |I|, |V| within limits", label, k, 0.0);
    }

    fn measure(&self, m: &mut Measure<'_>, _: Site) {
        let r = m.robot;
        let keep = 1.0 - self.margin;
        for e in &self.joints {
            let Some(a) = r.act_ir.iter().position(|&id| id == e.joint) else {
                continue;
            };
            let current = m.tau[a] / e.kg;
            let name = &m.problem.robot.joints[e.joint.0].name;
            let volts = e.resistance * current + e.kg * m.v[r.act_v[a]];
            let limits = [
                e.current.map(|imax| {
                    let excess = current.abs() - keep * imax;
                    ("motor current |I| − (1 − m) I_max", "A", excess)
                }),
                e.voltage.map(|u| {
                    let excess = volts.abs() - keep * u;
                    ("motor voltage |R I + K G q̇| − (1 − m) U", "V", excess)
                }),
            ];
            for (what, unit, excess) in limits.into_iter().flatten() {
                let n = name.clone();
                m.offer(what, unit, excess, move || n);
            }
        }
    }
}

impl PathKernelRule for EnvelopeKernel {
    fn rows(&self, _: &RobotModel) -> usize {
        self.joints
            .iter()
            .map(|(_, _, e)| {
                2 * (usize::from(e.current.is_some()) + usize::from(e.voltage.is_some()))
            })
            .sum()
    }

    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
        only(locals, s.nq..s.tau().end)
    }

    fn eval<T: Real>(&self, k: KernelInput<'_, T>, out: &mut [T]) {
        let KernelInput { s, x, .. } = k;
        let keep: T = c(self.keep);
        let mut o = 0;
        for &(a, iv, e) in &self.joints {
            let tau = x[s.nq + s.nv + a];
            let current = tau / c(e.kg);
            if let Some(imax) = e.current {
                let i = current / c(imax);
                out[o] = keep - i;
                out[o + 1] = keep + i;
                o += 2;
            }
            if let Some(u) = e.voltage {
                let volts = current * c(e.resistance) + x[s.nq + iv] * c(e.kg);
                let v = volts / c(u);
                out[o] = keep - v;
                out[o + 1] = keep + v;
                o += 2;
            }
        }
    }
}
