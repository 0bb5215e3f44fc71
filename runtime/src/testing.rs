//! Test doubles the crate ships: synthetic programs, a manual clock and a
//! scripted hardware (see [`crate::hardware`]), for tests of code that uses
//! the runtime and for the crate's own tests.

use crate::program::{
    Compensation, HalfStride, HermiteSpline, JointLimits, JointProgram, Knot, MotorData, PdGains,
    Phase, Program, Sha256Digest, model_hash,
};

/// Motor data of the paper's robot class: 20 W, 42 V motors, 4 A H-bridge.
/// R = 10 ohm, K = 0.05 Nm/A, G = 100.
pub fn paper_motor() -> MotorData {
    MotorData {
        resistance: 10.0,
        torque_constant: 0.05,
        gear_ratio: 100.0,
        supply_voltage: 42.0,
        current_limit: 4.0,
    }
}

/// A joint with reference `q(t) = offset + amplitude sin(2 pi t / period)`
/// sampled at `n` + 1 knots over `[0, period]`, limits +-2 rad, 10 rad/s,
/// 20 Nm, gains kp = 100, kd = 2, [`paper_motor`].
pub fn sine_joint(name: &str, offset: f64, amplitude: f64, period: f64, n: usize) -> JointProgram {
    let w = 2.0 * std::f64::consts::PI / period;
    let knots = (0..=n)
        .map(|i| {
            let t = period * i as f64 / n as f64;
            Knot {
                t,
                q: offset + amplitude * (w * t).sin(),
                dq: amplitude * w * (w * t).cos(),
            }
        })
        .collect();
    JointProgram {
        name: name.to_string(),
        reference: HermiteSpline::new(knots),
        gains: PdGains { kp: 100.0, kd: 2.0 },
        limits: JointLimits {
            q_min: -2.0,
            q_max: 2.0,
            dq_max: 10.0,
            tau_max: 20.0,
        },
        motor: paper_motor(),
    }
}

/// The model hash of the synthetic robot used by [`sine_program`].
pub fn synthetic_model_hash() -> Sha256Digest {
    model_hash(b"<robot name=\"synthetic\"/>", "root=fixed")
}

/// A program over `joints` with sine references (amplitude 0.1 rad, stride
/// 1 s, 250 Hz), two phases, no compensation, bound to
/// [`synthetic_model_hash`].
pub fn sine_program(joints: &[&str]) -> Program {
    let period = 1.0;
    Program {
        robot: "synthetic".into(),
        model_hash: synthetic_model_hash(),
        spec_hash: Sha256Digest::of(b"synthetic spec"),
        control_rate_hz: 250.0,
        stride_period: period,
        joints: joints
            .iter()
            .enumerate()
            .map(|(i, n)| sine_joint(n, 0.05 * i as f64, 0.1, period, 20))
            .collect(),
        phases: vec![
            Phase {
                name: "left_support".into(),
                step: 0,
                start: 0.0,
                end: 0.5,
                contacts: vec!["l_foot".into()],
            },
            Phase {
                name: "right_support".into(),
                step: 1,
                start: 0.5,
                end: 1.0,
                contacts: vec!["r_foot".into()],
            },
        ],
        compensation: Compensation::default(),
    }
}

/// A half stride of a two-legged synthetic robot with joints `l_hip_roll`,
/// `r_hip_roll`, `l_knee`, `r_knee` over `[0, 0.5]`, chosen periodic under
/// the mirror map (pairs l/r, sign -1 on hip rolls): the left hip roll goes
/// from a to -b, the right one from b to -a; knees from c to d and d to c.
pub fn half_stride() -> HalfStride {
    let h = 0.5;
    let lin = |q0: f64, q1: f64| {
        HermiteSpline::new(vec![
            Knot {
                t: 0.0,
                q: q0,
                dq: 0.0,
            },
            Knot {
                t: h / 2.0,
                q: 0.5 * (q0 + q1),
                dq: (q1 - q0) / h * 1.5,
            },
            Knot {
                t: h,
                q: q1,
                dq: 0.0,
            },
        ])
    };
    let mut program = sine_program(&["l_hip_roll", "r_hip_roll", "l_knee", "r_knee"]);
    let refs = [lin(0.1, -0.2), lin(0.2, -0.1), lin(0.3, 0.6), lin(0.6, 0.3)];
    for (j, r) in program.joints.iter_mut().zip(refs) {
        j.reference = r;
    }
    program.phases = vec![Phase {
        name: "single_support".into(),
        step: 0,
        start: 0.0,
        end: h,
        contacts: vec!["l_foot".into()],
    }];
    HalfStride {
        program,
        half_period: h,
    }
}
