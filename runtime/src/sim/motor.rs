//! The joint drive: a PD position loop on a motion-control board at 250 Hz
//! (paper Appendix A) driving the joint's actuator
//! ([`crate::program::Actuator`]): a DC motor through an H-bridge, or an
//! ideal torque source.
//!
//! On each board tick `k` (period `T_b`), with setpoint `q_d`, encoder
//! reading `q_m` and joint speed `dq`, the board differentiates the error:
//! `tau_d = kp (q_d - q_m) + kd (dq_d - dq)` with the setpoint's rate
//! `dq_d = (q_d[k] - q_d[k-1]) / T_b` (0 on the first tick), so that the
//! damping acts on the tracking error and not against the motion the
//! walker asks for. A feed-forward torque `tau_ff` from the walker
//! (`Hardware::write_feedforward`) is added: `tau_d + tau_ff`.
//!
//! A DC motor: for `tau_d` the board wants the current
//! `i_d = tau_d / (K G)` and sets the PWM voltage
//! `U = R i_d + K G dq` (cancelling the back EMF), limited to the supply
//! when the motor data give one: `pwm = U / U_s` in [-1, 1]. The voltage is
//! held until the next tick. On each physics step the armature current
//! follows from the voltage balance (inductance neglected, the electrical
//! time constant being far below 1 ms) `i = (U - K G dq) / R`, limited by
//! the amplifier to `|i| <= i_max`, and the joint torque is `tau = G K i`.
//!
//! An ideal torque source: the joint torque is `tau_d` saturated at
//! `|tau| <= tau_max`, held until the next tick; it has no current,
//! voltage or PWM ratio (reported as 0).

use crate::program::{Actuator, PdGains};

/// One joint's board channel and actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// PD gains (Nm/rad, Nm s/rad).
    pub gains: PdGains,
    /// The actuator.
    pub actuator: Actuator,
    /// Held PWM voltage (V) of a DC motor; 0 for a torque source.
    pub voltage: f64,
    /// Torque mode: commanded joint torque (Nm) instead of the PD loop.
    pub torque_command: Option<f64>,
    /// Feed-forward torque (Nm) added to the PD torque.
    pub feedforward: f64,
    /// Armature current of the last physics step (A); 0 for a torque
    /// source.
    pub current: f64,
    /// Joint torque of the last physics step (Nm).
    pub torque: f64,
    /// Held torque of a torque source (Nm).
    held_torque: f64,
    /// Setpoint of the previous board tick (rad).
    prev_setpoint: Option<f64>,
}

impl Drive {
    /// A drive at rest.
    pub fn new(gains: PdGains, actuator: Actuator) -> Self {
        Self {
            gains,
            actuator,
            voltage: 0.0,
            torque_command: None,
            feedforward: 0.0,
            current: 0.0,
            torque: 0.0,
            held_torque: 0.0,
            prev_setpoint: None,
        }
    }

    /// Board tick: sets the held voltage (or torque) from the PD law plus
    /// the feed-forward (or the torque command) at encoder reading `q_meas` (rad) and speed `dq`
    /// (rad/s), `period` (s) after the previous tick.
    pub fn board_tick(&mut self, setpoint: f64, q_meas: f64, dq: f64, period: f64) {
        let dq_d = match self.prev_setpoint {
            Some(p) if period > 0.0 => (setpoint - p) / period,
            _ => 0.0,
        };
        self.prev_setpoint = Some(setpoint);
        let tau_d = self.torque_command.unwrap_or(
            self.gains.kp * (setpoint - q_meas) + self.gains.kd * (dq_d - dq) + self.feedforward,
        );
        match self.actuator {
            Actuator::DcMotor { motor: m, .. } => {
                let kg = m.torque_per_ampere();
                let u = m.resistance * tau_d / kg + kg * dq;
                self.voltage = match m.supply_voltage {
                    Some(s) => u.clamp(-s, s),
                    None => u,
                };
            }
            Actuator::TorqueSource { tau_max } => {
                self.held_torque = tau_d.clamp(-tau_max, tau_max);
            }
        }
    }

    /// Sets the setpoint of the previous board tick, from which the next
    /// tick's desired rate is taken.
    pub fn prime(&mut self, previous_setpoint: f64) {
        self.prev_setpoint = Some(previous_setpoint);
    }

    /// Physics step: current and joint torque (Nm) at joint speed `dq`.
    pub fn torque(&mut self, dq: f64) -> f64 {
        self.torque = match self.actuator {
            Actuator::DcMotor {
                motor: m,
                current_limit,
            } => {
                let kg = m.torque_per_ampere();
                let i =
                    ((self.voltage - kg * dq) / m.resistance).clamp(-current_limit, current_limit);
                self.current = i;
                kg * i
            }
            Actuator::TorqueSource { .. } => self.held_torque,
        };
        self.torque
    }

    /// PWM ratio in [-1, 1] of a DC motor with a supply voltage; 0
    /// otherwise.
    pub fn pwm(&self) -> f64 {
        match self.actuator {
            Actuator::DcMotor {
                motor:
                    crate::program::MotorData {
                        supply_voltage: Some(s),
                        ..
                    },
                ..
            } => self.voltage / s,
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::paper_motor;

    fn motor() -> Actuator {
        Actuator::DcMotor {
            motor: paper_motor(),
            current_limit: 4.0,
        }
    }

    #[test]
    fn stalled_motor_current_and_torque() {
        // R 10 ohm, K 0.05 Nm/A, G 100: 1 Nm asks for 0.2 A at 2 V.
        let mut d = Drive::new(PdGains { kp: 10.0, kd: 0.0 }, motor());
        d.board_tick(0.1, 0.0, 0.0, 0.004);
        assert!((d.voltage - 2.0).abs() < 1e-12);
        assert!((d.pwm() - 2.0 / 42.0).abs() < 1e-12);
        assert!((d.torque(0.0) - 1.0).abs() < 1e-12);
        assert!((d.current - 0.2).abs() < 1e-12);
        // Back EMF at 2 rad/s is 10 V; the board adds it.
        d.board_tick(0.1, 0.0, 2.0, 0.004);
        assert!((d.voltage - 12.0).abs() < 1e-12);
        assert!((d.torque(2.0) - 1.0).abs() < 1e-12);
    }

    /// A setpoint moving at the joint's speed is not damped: only the
    /// position error drives the motor.
    #[test]
    fn damping_acts_on_the_error_rate() {
        let mut d = Drive::new(PdGains { kp: 10.0, kd: 2.0 }, motor());
        d.board_tick(0.0, 0.0, 1.0, 0.004);
        // First tick: no setpoint rate, kd damps the 1 rad/s: -2 Nm.
        let kg = 0.05 * 100.0;
        assert!((d.voltage - (10.0 * -2.0 / kg + kg)).abs() < 1e-12);
        d.board_tick(0.004, 0.0, 1.0, 0.004);
        // Setpoint rate 1 rad/s = joint speed: tau = kp e = 0.04 Nm.
        assert!((d.voltage - (10.0 * 0.04 / kg + kg)).abs() < 1e-12);
    }

    #[test]
    fn supply_and_current_limits() {
        let mut d = Drive::new(
            PdGains {
                kp: 1000.0,
                kd: 0.0,
            },
            motor(),
        );
        d.board_tick(1.0, 0.0, 0.0, 0.004);
        assert_eq!(d.voltage, 42.0);
        assert_eq!(d.pwm(), 1.0);
        // 42 V / 10 ohm = 4.2 A, limited to 4 A: 4 * 5 = 20 Nm.
        assert!((d.torque(0.0) - 20.0).abs() < 1e-12);
        assert_eq!(d.current, 4.0);
    }

    /// Without motor data the joint is an ideal torque source: the PD
    /// torque itself, whatever the speed (no back EMF), saturating at the
    /// torque bound, with no current.
    #[test]
    fn a_torque_source_gives_the_pd_torque_up_to_its_bound() {
        let mut d = Drive::new(
            PdGains { kp: 10.0, kd: 0.0 },
            Actuator::TorqueSource { tau_max: 5.0 },
        );
        d.board_tick(0.1, 0.0, 0.0, 0.004);
        assert!((d.torque(0.0) - 1.0).abs() < 1e-12);
        assert!((d.torque(30.0) - 1.0).abs() < 1e-12);
        d.board_tick(-1.0, 0.0, 0.0, 0.004);
        assert_eq!(d.torque(0.0), -5.0);
        assert_eq!((d.current, d.pwm(), d.voltage), (0.0, 0.0, 0.0));
    }

    /// The feed-forward torque adds to the PD torque, before the torque
    /// bound; the torque command replaces both.
    #[test]
    fn the_feedforward_adds_to_the_pd_torque() {
        let mut d = Drive::new(
            PdGains { kp: 10.0, kd: 0.0 },
            Actuator::TorqueSource { tau_max: 5.0 },
        );
        d.feedforward = 1.5;
        d.board_tick(0.1, 0.0, 0.0, 0.004);
        assert!((d.torque(0.0) - 2.5).abs() < 1e-12);
        d.feedforward = 4.5;
        d.board_tick(0.1, 0.0, 0.0, 0.004);
        assert_eq!(d.torque(0.0), 5.0);
        d.torque_command = Some(-0.5);
        d.board_tick(0.1, 0.0, 0.0, 0.004);
        assert_eq!(d.torque(0.0), -0.5);
    }

    /// A motor without a supply voltage is not voltage-limited: at 1000
    /// Nm/rad the tick asks for 100 V, which the 42 V supply would cut.
    #[test]
    fn a_motor_without_a_supply_is_not_voltage_limited() {
        let mut m = paper_motor();
        m.supply_voltage = None;
        let mut d = Drive::new(
            PdGains {
                kp: 1000.0,
                kd: 0.0,
            },
            Actuator::DcMotor {
                motor: m,
                current_limit: 4.0,
            },
        );
        d.board_tick(0.5, 0.0, 0.0, 0.004);
        assert!((d.voltage - 1000.0).abs() < 1e-9, "{}", d.voltage);
        assert_eq!(d.pwm(), 0.0);
        assert_eq!(d.torque(0.0), 20.0);
        assert_eq!(d.current, 4.0);
    }
}
