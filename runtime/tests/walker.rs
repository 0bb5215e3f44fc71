//! Walker lifecycle, reference tracking, Jacobi and teach-in compensation,
//! limits, and fault injection ending in safe hold.

use humanoid_runtime::program::{
    CartesianKeyframe, JacobiTask, JointKeyframe, JointTeachIn, TaskPoint,
};
use humanoid_runtime::testing::{ConstantJacobian, ScriptedHardware, sine_program};
use humanoid_runtime::walker::{EventKind, Mode, NoKinematics, SafetyConfig, WalkerError};
use humanoid_runtime::{Program, Walker};

const NAMES: [&str; 3] = ["hip", "knee", "ankle"];
const DT: f64 = 1.0 / 250.0;

fn hw_names() -> Vec<String> {
    NAMES.iter().map(|s| s.to_string()).collect()
}

/// The program's references at the start of the stride (rad).
fn start_posture(program: &Program) -> Vec<f64> {
    program
        .joints
        .iter()
        .map(|j| j.reference.eval(0.0).0)
        .collect()
}

/// Activates at t = 0 with the hardware at the program's start posture and
/// runs until the program starts; returns the walker, hardware and time of
/// the running start.
fn started(program: Program) -> (Walker, ScriptedHardware, f64) {
    let mut hw = ScriptedHardware::new(&NAMES, &start_posture(&program));
    let mut w =
        Walker::configure(program, &hw_names(), SafetyConfig::default()).expect("configure");
    w.activate(&mut hw, 0.0);
    let mut t = 0.0;
    for _ in 0..2000 {
        t += DT;
        hw.step(t);
        if let Mode::Running { t0 } = w.update(&mut hw, &mut NoKinematics, t) {
            return (w, hw, t0);
        }
    }
    panic!("never started running");
}

/// Runs `ticks` ticks after `t` without task kinematics; returns the time
/// of the last.
fn run(w: &mut Walker, hw: &mut ScriptedHardware, mut t: f64, ticks: usize) -> f64 {
    for _ in 0..ticks {
        t += DT;
        hw.step(t);
        w.update(hw, &mut NoKinematics, t);
    }
    t
}

#[test]
fn configure_checks_joints_against_the_hardware() {
    let p = sine_program(&["hip", "wrist"]);
    let e = Walker::configure(p, &hw_names(), SafetyConfig::default()).err();
    assert_eq!(e, Some(WalkerError::UnknownJoint("wrist".into())));
    // A subset of the hardware's joints is fine.
    assert!(
        Walker::configure(
            sine_program(&["knee"]),
            &hw_names(),
            SafetyConfig::default()
        )
        .is_ok()
    );
}

#[test]
fn activation_ramps_slowly_to_the_start_posture() {
    let p = sine_program(&NAMES);
    let start = start_posture(&p);
    let q0 = [0.5, -0.4, 0.3];
    let mut hw = ScriptedHardware::new(&NAMES, &q0);
    let mut w = Walker::configure(p, &hw_names(), SafetyConfig::default()).expect("configure");
    let ramp = w.activate(&mut hw, 0.0);
    // Largest distance 0.5 rad at 0.25 rad/s.
    let dist = start
        .iter()
        .zip(q0)
        .map(|(s, q)| (s - q).abs())
        .fold(0.0, f64::max);
    assert!((ramp - dist / 0.25).abs() < 1e-12, "ramp {ramp}");
    let n = (ramp / DT).round() as usize;
    let mut t;
    let mut prev = q0.to_vec();
    let mut fastest: f64 = 0.0;
    for k in 1..n {
        t = k as f64 * DT;
        hw.step(t);
        let m = w.update(&mut hw, &mut NoKinematics, t);
        assert!(
            matches!(m, Mode::Activating { .. }),
            "t {t}: {m:?} {:?}",
            w.events().iter().last()
        );
        for (p, s) in prev.iter_mut().zip(&hw.setpoints) {
            fastest = fastest.max((s - *p).abs() / DT);
            *p = *s;
        }
    }
    // Smoothstep peaks at 1.5 times the mean speed.
    assert!(fastest <= 1.5 * 0.25 + 1e-6, "fastest {fastest}");
    assert!(fastest >= 1.5 * 0.25 - 1e-3, "fastest {fastest}");
    t = n as f64 * DT;
    hw.step(t);
    assert!(matches!(
        w.update(&mut hw, &mut NoKinematics, t),
        Mode::Running { .. }
    ));
    for (s, q) in start.iter().zip(&hw.setpoints) {
        assert!((s - q).abs() < 1e-12);
    }
    assert!(w.events().iter().any(|e| e.kind == EventKind::Running));
}

/// The setpoints are the splines, blended in from the start posture over
/// the gait initiation (`start_ramp`): at rest at the start, where the
/// sine references move at their top speed, and exactly the splines after.
#[test]
fn running_writes_the_spline_reference() {
    let p = sine_program(&NAMES);
    let refs = p.clone();
    let ramp = SafetyConfig::default().start_ramp;
    assert!(ramp > 0.0 && ramp < 600.0 * DT);
    let (mut w, mut hw, t0) = started(p);
    let mut t = t0;
    let mut prev: Vec<f64> = refs
        .joints
        .iter()
        .map(|j| j.reference.eval(0.0).0)
        .collect();
    for k in 0..600 {
        t += DT;
        hw.step(t);
        assert!(matches!(
            w.update(&mut hw, &mut NoKinematics, t),
            Mode::Running { .. }
        ));
        let tau = (t - t0).rem_euclid(1.0);
        let s = ((t - t0) / ramp).min(1.0);
        let blend = s * s * (3.0 - 2.0 * s);
        for ((j, q), p) in refs.joints.iter().zip(&hw.setpoints).zip(&mut prev) {
            let (q_t, dq_t) = j.reference.eval(tau);
            let q0 = j.reference.eval(0.0).0;
            assert!((q0 + blend * (q_t - q0) - q).abs() < 1e-12);
            if t - t0 >= ramp {
                assert!((q_t - q).abs() < 1e-12);
            }
            // The first tick's setpoint rate: a small fraction of the
            // spline's (3 (dt / ramp)² of it), not a jump to it.
            if k == 0 && dq_t.abs() > 0.1 {
                let rate = (q - *p) / DT;
                assert!(rate.abs() < 0.05 * dq_t.abs(), "{rate} against {dq_t}");
            }
            *p = *q;
        }
    }
    assert_eq!(w.events().iter().filter(|e| e.kind.is_fault()).count(), 0);
}

#[test]
fn setpoints_are_clamped_to_the_joint_limits() {
    let mut p = sine_program(&NAMES);
    p.joints[1].limits.q_max = 0.1;
    let (mut w, mut hw, t0) = started(p);
    let mut t = t0;
    let mut top: f64 = f64::NEG_INFINITY;
    for _ in 0..250 {
        t += DT;
        hw.step(t);
        w.update(&mut hw, &mut NoKinematics, t);
        top = top.max(hw.setpoints[1]);
    }
    // Reference peaks at 0.05 + 0.1 = 0.15 rad; the limit holds it at 0.1.
    assert_eq!(top, 0.1);
}

/// A task on all three joints with J = [[1, 1, 0], [0, 1, 1], 0-row] moving
/// x and y by a constant Delta p_c = (0.01, -0.02) m, K = 20/s.
fn jacobi_program() -> (Program, ConstantJacobian) {
    let mut p = sine_program(&NAMES);
    p.compensation.tasks.push(JacobiTask {
        name: "hip_shift".into(),
        point: TaskPoint::Link {
            link: "foot".into(),
            offset: [0.0; 3],
        },
        directions: [true, true, false],
        orientation: [false; 3],
        joints: NAMES.iter().map(|s| s.to_string()).collect(),
        gain: vec![20.0, 0.0, 0.0, 20.0],
        heuristic: vec![CartesianKeyframe {
            t: 0.0,
            dp: [0.01, -0.02, 0.5],
        }],
        teach_in: vec![],
    });
    let kin = ConstantJacobian {
        jacobians: vec![
            [
                [1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 7.0, 7.0, 7.0].as_slice(),
                &[0.0; 9],
            ]
            .concat(),
        ],
    };
    (p, kin)
}

#[test]
fn jacobi_compensation_converges_to_the_minimum_norm_offset() {
    let (p, mut kin) = jacobi_program();
    let (mut w, mut hw, t0) = started(p);
    let mut t = t0;
    let mut trace = Vec::new();
    for _ in 0..500 {
        t += DT;
        hw.step(t);
        w.update(&mut hw, &mut kin, t);
        trace.push(w.jacobi_offsets()[0] + w.jacobi_offsets()[1]);
    }
    // J# dp with J = [[1,1,0],[0,1,1]]: J J^T = [[2,1],[1,2]],
    // (J J^T)^-1 dp = (1/3)[[2,-1],[-1,2]] (0.01, -0.02) = (0.04/3, -0.05/3),
    // J^T y = (0.04, -0.01, -0.05)/3.
    let expect = [0.04 / 3.0, -0.01 / 3.0, -0.05 / 3.0];
    for (d, e) in w.jacobi_offsets().iter().zip(expect) {
        assert!((d - e).abs() < 1e-9, "{d} vs {e}");
    }
    // First order in K: after one tick J dq = K dt dp.
    assert!((trace[0] - 20.0 * DT * 0.01).abs() < 1e-12, "{}", trace[0]);
    // The setpoints carry the offset on top of the reference.
    for (i, e) in expect.iter().enumerate() {
        let d = w.desired()[i] - w.reference()[i];
        assert!((d - e).abs() < 1e-9);
    }
}

#[test]
fn teach_in_offsets_interpolate_linearly() {
    let mut p = sine_program(&NAMES);
    p.compensation.joint_teach_in.push(JointTeachIn {
        joint: "knee".into(),
        keyframes: vec![
            JointKeyframe { t: 0.2, dq: 0.0 },
            JointKeyframe { t: 0.6, dq: 0.04 },
        ],
    });
    let (mut w, mut hw, t0) = started(p);
    let mut t = t0;
    for _ in 0..250 {
        t += DT;
        hw.step(t);
        w.update(&mut hw, &mut NoKinematics, t);
        let tau = (t - t0).rem_euclid(1.0);
        let expect = if tau <= 0.2 {
            0.0
        } else if tau >= 0.6 {
            0.04
        } else {
            0.04 * (tau - 0.2) / 0.4
        };
        assert!((w.teach_offsets()[1] - expect).abs() < 1e-12, "tau {tau}");
        assert!((w.desired()[1] - w.reference()[1] - expect).abs() < 1e-12);
    }
}

/// Runs 50 good ticks, then injects `inject` and runs 50 more; checks the
/// walker ends in safe hold with the expected fault logged at the injection
/// tick (or within `within` ticks after it), and that the setpoints stay at
/// the last safe values.
fn fault_case(
    inject: impl Fn(&mut ScriptedHardware),
    late: bool,
    within: std::ops::RangeInclusive<usize>,
    is_expected: impl Fn(&EventKind) -> bool,
) {
    let p = sine_program(&NAMES);
    let (mut w, mut hw, t0) = started(p);
    let mut t = run(&mut w, &mut hw, t0, 50);
    let safe = hw.setpoints.clone();
    let t_inject = t + DT;
    inject(&mut hw);
    let mut held_at = None;
    for k in 0..50 {
        t += if late && k == 0 { 10.0 * DT } else { DT };
        hw.step(t);
        let before = hw.setpoints.clone();
        if w.update(&mut hw, &mut NoKinematics, t) == Mode::SafeHold && held_at.is_none() {
            held_at = Some((k, before));
        }
    }
    let (k, hold) = held_at.expect("safe hold reached");
    assert!(within.contains(&k), "fault after {k} ticks");
    assert_eq!(w.mode(), Mode::SafeHold);
    // Held at the setpoints written before the faulty tick.
    assert_eq!(hw.setpoints, hold);
    if *within.end() == 0 {
        assert_eq!(hold, safe);
    }
    let ev: Vec<_> = w.events().iter().collect();
    let fault = ev.iter().find(|e| e.kind.is_fault()).expect("fault logged");
    assert!(is_expected(&fault.kind), "{:?}", fault.kind);
    assert!(fault.t >= t_inject - 1e-12, "logged at {}", fault.t);
    assert!(
        ev.iter()
            .any(|e| e.kind == EventKind::SafeHold && e.t == fault.t)
    );
}

#[test]
fn nan_sensor_value_goes_to_safe_hold() {
    fault_case(
        |hw| hw.nan_joint = Some(1),
        false,
        0..=0,
        |k| *k == EventKind::NonFinite { joint: 1 },
    );
}

#[test]
fn stale_encoder_goes_to_safe_hold() {
    // The ankle's stamp freezes; on the 5th tick (k = 4) its age reaches
    // the 20 ms timeout (5 x 4 ms; the strict > may need one tick more).
    fault_case(
        |hw| hw.stale_joint = Some((2, hw.now)),
        false,
        4..=5,
        |k| matches!(k, EventKind::Stale { joint: 2, age } if *age > 0.02),
    );
}

#[test]
fn encoder_jump_goes_to_safe_hold() {
    fault_case(
        |hw| hw.jump = Some((0, 0.5)),
        false,
        0..=0,
        |k| matches!(k, EventKind::EncoderJump { joint: 0, jump } if (*jump - 0.5).abs() < 0.05),
    );
}

#[test]
fn late_tick_goes_to_safe_hold() {
    fault_case(
        |_| {},
        true,
        0..=0,
        |k| matches!(k, EventKind::LateTick { dt } if (*dt - 10.0 * DT).abs() < 1e-9),
    );
}

#[test]
fn current_saturation_goes_to_safe_hold() {
    // 4 A limit, held for 50 ticks: the 50th saturated tick (k = 49).
    fault_case(
        |hw| hw.forced_current = Some((1, -4.0)),
        false,
        49..=49,
        |k| matches!(k, EventKind::CurrentSaturation { joint: 1, current } if *current == -4.0),
    );
}

#[test]
fn tracking_error_goes_to_safe_hold() {
    // The knee stops following: it drifts 0.01 rad per tick from its
    // setpoint, past the 0.3 rad bound after about 30 ticks (k = 29 measured:
    // the moving setpoint adds to the drift).
    fault_case(
        |hw| hw.drift = Some((1, -0.01)),
        false,
        28..=30,
        |k| matches!(k, EventKind::TrackingError { joint: 1, .. }),
    );
}

#[test]
fn deactivate_holds_and_stops() {
    let p = sine_program(&NAMES);
    let (mut w, mut hw, t0) = started(p);
    let mut t = run(&mut w, &mut hw, t0, 30);
    let last = hw.setpoints.clone();
    w.deactivate(&mut hw, t);
    assert_eq!(hw.setpoints, last);
    let writes = hw.writes;
    t += DT;
    assert_eq!(w.update(&mut hw, &mut NoKinematics, t), Mode::Stopped);
    assert_eq!(hw.writes, writes);
    assert_eq!(
        w.events().iter().last().map(|e| e.kind),
        Some(EventKind::Deactivated)
    );
}
