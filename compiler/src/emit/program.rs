//! The runtime program: the solved half stride as a `humanoid_runtime`
//! [`Program`], unrolled into a full stride by the runtime's own
//! [`Program::from_half_stride`].
//!
//! # References
//!
//! Each joint's reference is the cubic Hermite spline through the grid
//! nodes' `(t, q_j, v_j)`: the same cubic the collocation uses for the
//! states (see [`crate::solve`]), so the runtime interpolates exactly what
//! was optimised. Held joints are no program joints: the program lists
//! them with their values (`Program::held`), and the runtime welds them
//! into their parent body as the optimisation's model does.
//!
//! A phase boundary appears twice in the grid (end of one phase, start of
//! the next). Equal states merge into one knot. An inelastic impact
//! (paper Sect. 3.1 item 4) keeps `q` but makes `v` jump; a spline's knot
//! times must increase strictly, so the post-impact knot is placed
//! [`JUMP_DT`] after the pre-impact one, at `q + JUMP_DT v⁺`, which a
//! walker sampling at a few hundred hertz sees as a jump. When the half
//! stride itself ends in an impact, its last knot is the post-impact state
//! (the mirrored start, which is what periodicity imposes) and the
//! pre-impact state sits [`JUMP_DT`] before it.
//!
//! # Unrolling
//!
//! `q_j(t + T/2) = s_j q_{m(j)}(t)` with `m` the spec's left/right joint
//! pairing and `s_j` its sign (`ir::Mirror`: `(a, b, s)` means
//! `q_b ← s q_a`, so `s_b = s`), applied when the spec's periodicity maps
//! through the mirror; otherwise the second step repeats the first. The
//! runtime checks that the end of the half stride meets the mirrored start
//! within [`PERIODICITY_TOLERANCE`].
//!
//! # What the spec may leave out
//!
//! Without a `runtime` block the control rate is
//! [`DEFAULT_CONTROL_RATE_HZ`] (the paper's 250 Hz boards) and the gains
//! are [`DEFAULT_GAINS`]. A joint's motor data are the spec's `motor`
//! block as written: a supply voltage or current limit it leaves out stays
//! out of the program, and a joint without motor data is an ideal torque
//! source limited by its torque bound
//! (`humanoid_runtime::program::Actuator`); no motor is invented. A bound
//! the spec and URDF leave open becomes ±[`UNBOUNDED`]. Jacobi tasks may
//! move every actuated (not held) joint.
//!
//! # Phase tracking
//!
//! With `runtime { tracking phase hip_forward }` the program carries the
//! planned phase variable at the first half stride's nodes
//! (`humanoid_runtime::program::PhaseTracking`), computed on the
//! program's own robot model with the runtime's rule
//! (`PhaseVariable::value`) about the stance foot of the node's phase,
//! and the planned root orientation and angular velocity at `t = 0`. A
//! variable that does not increase strictly from node to node cannot index
//! the references, and the program is not written ([`EmitError::Tracking`]).
//!
//! # Balance
//!
//! With `feedforward torque` the program carries the solved joint torques
//! at the nodes over the full stride (`humanoid_runtime::program::FeedForward`;
//! the second half through the mirror map, `tau_j(t + T/2) = s_j
//! tau_{m(j)}(t)`, as the references); with `foot_placement` or `torso`
//! the planned root motion over the stance foot at the first half
//! stride's nodes (`RootSample`: heading-frame position and velocity,
//! roll, pitch and their rates about the root axes), from the same
//! kinematics as the phase variable.
//!
//! # Model binding
//!
//! The program embeds the URDF text and the spec's base kind as its root
//! ([`root`]); the model hash is `humanoid_runtime::program::model_hash(urdf
//! bytes, "root=<base>")` ([`model_options`]); the spec hash is the
//! SHA-256 of the spec source.

use humanoid_runtime::Program;
use humanoid_runtime::program::{
    Balance, CartesianKeyframe, Compensation, FeedForward, FootPlacement, HalfStride, HeldJoint,
    HermiteSpline, JacobiTask, JointLimits, JointProgram, Knot, MirrorMap, MotorData, PdGains,
    Phase, PhaseSample, PhaseTracking, PhaseVariable, Root, RootSample, Sha256Digest, TaskPoint,
    TorsoBalance, Tracking, model_hash, roll_pitch,
};

use super::EmitError;
use crate::ir::{self, BaseKind, EventKind, JointKind, Problem};
use crate::solve::SolvedGait;

/// Control rate when the spec has no `runtime` block \[Hz\].
pub const DEFAULT_CONTROL_RATE_HZ: f64 = 250.0;
/// `(kp, kd)` when the spec gives no PD gains for a joint \[N m/rad, N m s/rad\].
pub const DEFAULT_GAINS: (f64, f64) = (40.0, 0.4);
/// Stand-in for a bound that nothing gives (rad, rad/s or N m).
pub const UNBOUNDED: f64 = 1e6;
/// Time between the pre- and post-impact knots of a velocity jump \[s\].
pub const JUMP_DT: f64 = 1e-6;
/// Largest mismatch (rad, rad/s) between the end of the half stride and
/// its mirrored start that the unrolling accepts.
pub const PERIODICITY_TOLERANCE: f64 = 1e-4;

/// Two node times closer than this are the same instant \[s\].
const SAME_TIME: f64 = 1e-12;
/// Two velocities closer than this are the same (rad/s).
const SAME_VELOCITY: f64 = 1e-9;

/// The control rate of the spec's `runtime` block, or the default \[Hz\].
pub fn control_rate(ir: &Problem) -> f64 {
    ir.runtime
        .as_ref()
        .map_or(DEFAULT_CONTROL_RATE_HZ, |r| r.rate)
}

/// The program's root for the spec's base kind.
pub fn root(base: BaseKind) -> Root {
    match base {
        BaseKind::Floating => Root::Floating,
        BaseKind::Planar => Root::Planar,
        BaseKind::Fixed => Root::Fixed,
    }
}

/// Model options hashed with the URDF: `root=floating|planar|fixed`.
pub fn model_options(base: BaseKind) -> &'static str {
    root(base).options()
}

fn movable(j: &ir::Joint) -> bool {
    matches!(
        j.kind,
        JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
    )
}

/// Joints the program drives: every free movable joint, URDF order.
fn program_joints(ir: &Problem) -> Vec<(ir::JointId, &ir::Joint)> {
    ir.robot
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| movable(j) && j.is_free())
        .map(|(i, j)| (ir::JointId(i), j))
        .collect()
}

/// The held movable joints and their values, URDF order.
fn held_joints(ir: &Problem) -> Vec<HeldJoint> {
    ir.robot
        .joints
        .iter()
        .filter(|j| movable(j))
        .filter_map(|j| {
            j.held.map(|value| HeldJoint {
                name: j.name.clone(),
                value,
            })
        })
        .collect()
}

/// The runtime's mirror map for `ir`, restricted to the joints in `names`:
/// the spec's pairs and signs when periodicity maps through the mirror,
/// the identity otherwise.
pub fn mirror_map(ir: &Problem, names: &[String]) -> MirrorMap {
    let through_mirror = ir.periodic.as_ref().is_some_and(|p| p.mirror);
    let (Some(m), true) = (&ir.mirror, through_mirror) else {
        return MirrorMap::default();
    };
    let name = |j: ir::JointId| ir.robot.joints.get(j.0).map(|j| j.name.clone());
    let known = |n: &Option<String>| n.as_ref().is_some_and(|n| names.contains(n));
    let mut map = MirrorMap::default();
    for &(a, b, s) in &m.joints {
        let (na, nb) = (name(a), name(b));
        if !(known(&na) && known(&nb)) {
            continue;
        }
        let (Some(na), Some(nb)) = (na, nb) else {
            continue;
        };
        if a < b {
            map.joint_pairs.push((na, nb.clone()));
        }
        if s != 1.0 {
            map.signs.push((nb, s));
        }
    }
    let link = |f: ir::FootId| {
        ir.feet
            .get(f.0)
            .and_then(|f| ir.robot.links.get(f.link.0))
            .cloned()
    };
    for &(a, b) in &m.feet {
        if a < b
            && let (Some(la), Some(lb)) = (link(a), link(b))
        {
            map.link_pairs.push((la, lb));
        }
    }
    map
}

fn abs_max(b: Option<ir::Bounds>) -> Option<f64> {
    b.map(|b| b.lower.abs().max(b.upper.abs()))
        .filter(|x| x.is_finite() && *x > 0.0)
}

fn limits_and_motor(j: &ir::Joint) -> (JointLimits, Option<MotorData>) {
    let (q_min, q_max) = j
        .position
        .map_or((-UNBOUNDED, UNBOUNDED), |b| (b.lower, b.upper));
    let clamp = |x: f64| x.clamp(-UNBOUNDED, UNBOUNDED);
    let motor_tau = j.motor.and_then(|m| {
        m.current_limit
            .map(|i| i * m.gear_ratio * m.torque_constant)
    });
    let tau_max = abs_max(j.torque).or(motor_tau).unwrap_or(UNBOUNDED);
    let limits = JointLimits {
        q_min: clamp(q_min),
        q_max: clamp(q_max),
        dq_max: abs_max(j.velocity).unwrap_or(UNBOUNDED),
        tau_max,
    };
    let motor = j.motor.map(|m| MotorData {
        resistance: m.resistance,
        torque_constant: m.torque_constant,
        gear_ratio: m.gear_ratio,
        supply_voltage: m.voltage,
        current_limit: m.current_limit,
    });
    (limits, motor)
}

/// Knots of a free joint over the half stride (see the module docs);
/// `end_dq` is the post-impact velocity when the half stride ends in an
/// impact.
fn knots(
    solved: &SolvedGait,
    iq: usize,
    iv: usize,
    end_dq: Option<f64>,
) -> Result<Vec<Knot>, EmitError> {
    let mut out: Vec<Knot> = Vec::new();
    for p in &solved.phases {
        for n in &p.nodes {
            let (Some(&q), Some(&dq)) = (n.q.get(iq), n.v.get(iv)) else {
                return Err(EmitError::Mismatch(format!(
                    "a node of phase {} has {} positions and {} velocities",
                    p.name,
                    n.q.len(),
                    n.v.len()
                )));
            };
            match out.last() {
                Some(last) if n.t - last.t <= SAME_TIME => {
                    if (dq - last.dq).abs() > SAME_VELOCITY {
                        let t = last.t + JUMP_DT;
                        out.push(Knot {
                            t,
                            q: q + JUMP_DT * dq,
                            dq,
                        });
                    }
                }
                Some(last) if n.t <= last.t => {
                    return Err(EmitError::Mismatch(format!(
                        "node times of phase {} go back from {} s to {} s",
                        p.name, last.t, n.t
                    )));
                }
                _ => out.push(Knot { t: n.t, q, dq }),
            }
        }
    }
    end_with_jump(&mut out, end_dq);
    Ok(out)
}

/// With `end_dq = Some(v⁺)` (a half stride that ends in an impact), the
/// last knot becomes the pre-impact knot [`JUMP_DT`] earlier and a knot at
/// the end time with the post-impact velocity; with `None` the knots stay
/// as they are.
fn end_with_jump(out: &mut Vec<Knot>, end_dq: Option<f64>) {
    let Some(dq_plus) = end_dq else {
        return;
    };
    let Some(last) = out.pop() else {
        return;
    };
    out.push(Knot {
        t: last.t - JUMP_DT,
        q: last.q - JUMP_DT * last.dq,
        dq: last.dq,
    });
    out.push(Knot {
        t: last.t,
        q: last.q,
        dq: dq_plus,
    });
}

/// Builds the full-stride runtime program of `solved` (see the module
/// docs). `spec_source` and `urdf` are the bytes hashed into the program;
/// `urdf` is embedded and must be UTF-8 text.
pub fn build_program(
    solved: &SolvedGait,
    ir: &Problem,
    spec_source: &[u8],
    urdf: &[u8],
) -> Result<Program, EmitError> {
    let r = &solved.robot;
    let half = solved
        .phases
        .last()
        .and_then(|p| p.nodes.last())
        .map(|n| n.t)
        .ok_or_else(|| EmitError::Mismatch("the solved gait has no nodes".into()))?;
    let first = solved
        .phases
        .first()
        .and_then(|p| p.nodes.first())
        .ok_or_else(|| EmitError::Mismatch("the solved gait has no nodes".into()))?;
    let joints = program_joints(ir);
    let names: Vec<String> = joints.iter().map(|(_, j)| j.name.clone()).collect();
    let mirror = mirror_map(ir, &names);
    let last = ir.gait.phases.len().saturating_sub(1);
    let ends_in_impact = ir.gait.events.iter().any(|e| {
        e.after.0 == last
            && matches!(
                e.kind,
                EventKind::Touchdown {
                    inelastic: true,
                    ..
                }
            )
    });
    let v_index = |n: &str| r.v_names.iter().position(|v| v == n);
    let mut programs = Vec::with_capacity(joints.len());
    for (jid, j) in &joints {
        let (Some(iq), Some(iv)) = (
            r.q_names.iter().position(|q| *q == j.name),
            v_index(&j.name),
        ) else {
            return Err(EmitError::Mismatch(format!(
                "joint {} has no coordinate in the solved gait",
                j.name
            )));
        };
        let end_dq = if ends_in_impact {
            let src = mirror.mirror_joint(&j.name);
            let start = v_index(src).and_then(|i| first.v.get(i)).copied();
            start.map(|dq| mirror.sign(&j.name) * dq)
        } else {
            None
        };
        let reference = knots(solved, iq, iv, end_dq)?;
        let (kp, kd) = ir
            .runtime
            .as_ref()
            .and_then(|rt| rt.pd.iter().rev().find(|g| g.joint == *jid))
            .map_or(DEFAULT_GAINS, |g| (g.kp, g.kd));
        let (limits, motor) = limits_and_motor(j);
        programs.push(JointProgram {
            name: j.name.clone(),
            reference: HermiteSpline::new(reference),
            gains: PdGains { kp, kd },
            limits,
            motor,
            armature: j.armature(),
        });
    }
    let phases = solved
        .phases
        .iter()
        .map(|p| Phase {
            name: p.name.clone(),
            step: 0,
            start: p.t_start(),
            end: p.t_end(),
            contacts: p
                .contacts
                .iter()
                .filter_map(|&i| r.feet.get(i).map(|f| f.link.clone()))
                .collect(),
        })
        .collect();
    let urdf_text = std::str::from_utf8(urdf)
        .map_err(|e| EmitError::Mismatch(format!("the URDF is not UTF-8 text: {e}")))?;
    let program = Program {
        robot: ir.robot.name.clone(),
        model_hash: model_hash(urdf, model_options(ir.robot.base)),
        root: root(ir.robot.base),
        urdf: urdf_text.to_string(),
        spec_hash: Sha256Digest::of(spec_source),
        control_rate_hz: control_rate(ir),
        stride_period: 2.0 * half,
        joints: programs,
        phases,
        compensation: compensation(ir),
        feet: feet(ir),
        held: held_joints(ir),
        tracking: Tracking::Time,
        mirror: MirrorMap::default(),
        balance: Balance::default(),
    };
    let mut program = Program::from_half_stride(
        HalfStride {
            program,
            half_period: half,
        },
        &mirror,
        PERIODICITY_TOLERANCE,
    )?;
    let variable = match ir.runtime.as_ref().map(|rt| rt.tracking) {
        Some(ir::Tracking::HipForward) => Some(PhaseVariable::HipForward),
        _ => None,
    };
    if let Some(variable) = variable {
        program.tracking = Tracking::Phase(phase_tracking(solved, &program, variable)?);
    }
    program.balance = balance(ir, solved, &program)?;
    program.validate()?;
    Ok(program)
}

/// The planned state at one node of the first half stride, about the
/// stance foot of the node's phase.
struct StanceState {
    /// Time in the half stride (s).
    t: f64,
    /// Root rotation `R_WB`.
    r_wb: nalgebra::Matrix3<f64>,
    /// The stance foot's contact point in the root frame (m).
    foot: nalgebra::Vector3<f64>,
    /// World velocity of the root origin (m/s): its velocity over the
    /// stance foot, which the plan holds still.
    velocity: nalgebra::Vector3<f64>,
    /// Root orientation (`[w, x, y, z]`) and angular velocity (root frame).
    motion: ([f64; 4], [f64; 3]),
}

/// The planned states of the first half stride's nodes on the program's
/// own robot model ([`StanceState`]); `what` names the feature that needs
/// them in the error of a phase without a stance foot.
fn stance_states(
    solved: &SolvedGait,
    program: &Program,
    what: &str,
) -> Result<Vec<StanceState>, EmitError> {
    let model = program.robot_model()?;
    let mut data = humanoid_dynamics::Data::new(&model);
    let r = &solved.robot;
    let root_nq = root_nq(&model);
    // Model configuration index of each solved coordinate after the root's.
    let joint_q: Vec<(usize, usize)> = r
        .q_names
        .iter()
        .enumerate()
        .skip(root_nq)
        .filter_map(|(i, n)| {
            let id = model.joint_id(n)?;
            Some((i, model.q_index(id)?))
        })
        .collect();
    let mut states = Vec::new();
    for p in &solved.phases {
        let Some(&foot) = p.contacts.first() else {
            return Err(EmitError::Tracking(format!(
                "phase {} has no stance foot to measure {what} from",
                p.name,
            )));
        };
        let foot = r.feet.get(foot).map(|f| f.link.clone()).unwrap_or_default();
        let link = model
            .link_id(&foot)
            .ok_or_else(|| EmitError::Mismatch(format!("unknown foot link {foot}")))?;
        let center = program
            .feet
            .iter()
            .find(|f| f.link == foot)
            .map_or([0.0; 3], |f| f.center);
        for n in &p.nodes {
            let mut q = model.neutral();
            for k in 0..root_nq {
                q[k] = n.q.get(k).copied().unwrap_or(q[k]);
            }
            for &(i, iq) in &joint_q {
                q[iq] = n.q.get(i).copied().unwrap_or(0.0);
            }
            model.normalize(&mut q);
            humanoid_dynamics::kinematics::forward_kinematics(&model, &mut data, &q);
            let c = nalgebra::Vector3::from(center);
            let pf = humanoid_dynamics::jacobian::point_position(&model, &data, link, &c);
            let (p_root, r_wb) = root_pose(&model, &q);
            let at = |i: usize| n.v.get(i).copied().unwrap_or(0.0);
            let velocity = match model.root {
                humanoid_dynamics::RootJoint::Floating => {
                    r_wb * nalgebra::Vector3::new(at(0), at(1), at(2))
                }
                humanoid_dynamics::RootJoint::Planar => nalgebra::Vector3::new(at(0), 0.0, at(1)),
                humanoid_dynamics::RootJoint::Fixed => nalgebra::Vector3::zeros(),
            };
            states.push(StanceState {
                t: n.t,
                r_wb,
                foot: r_wb.transpose() * (pf - p_root),
                velocity,
                motion: root_motion(&model, &r_wb, &n.v),
            });
        }
    }
    Ok(states)
}

/// The planned phase variable over the first half stride and the root's
/// planned motion at its start (module docs).
fn phase_tracking(
    solved: &SolvedGait,
    program: &Program,
    variable: PhaseVariable,
) -> Result<PhaseTracking, EmitError> {
    let states = stance_states(solved, program, variable.name())?;
    let mut samples: Vec<PhaseSample> = Vec::new();
    for n in &states {
        let theta = variable.value(&n.r_wb, &n.foot);
        match samples.last() {
            Some(last) if n.t - last.t <= SAME_TIME => {}
            Some(last) if theta <= last.theta => {
                return Err(EmitError::Tracking(format!(
                    "{} does not increase over the half stride: {:.4} m at {:.4} s after {:.4} m at {:.4} s",
                    variable.name(),
                    theta,
                    n.t,
                    last.theta,
                    last.t
                )));
            }
            _ => samples.push(PhaseSample { t: n.t, theta }),
        }
    }
    let (start_orientation, start_angular_velocity) = states
        .first()
        .map(|n| n.motion)
        .ok_or_else(|| EmitError::Mismatch("the solved gait has no nodes".into()))?;
    Ok(PhaseTracking {
        variable,
        samples,
        start_orientation,
        start_angular_velocity,
    })
}

/// The spec's balance (module docs, "Balance"): the plan's torques over
/// the full stride (the second half through the mirror map, as the
/// references) and, for foot placement or torso balance, the planned
/// root motion over the stance foot at the first half stride's nodes.
fn balance(ir: &Problem, solved: &SolvedGait, program: &Program) -> Result<Balance, EmitError> {
    let Some(rt) = &ir.runtime else {
        return Ok(Balance::default());
    };
    let b = &rt.balance;
    let half = 0.5 * program.stride_period;
    let feedforward = if b.feedforward {
        let r = &solved.robot;
        let nodes = || solved.phases.iter().flat_map(|p| &p.nodes);
        let mut t: Vec<f64> = nodes().map(|n| n.t).collect();
        t.extend(nodes().map(|n| n.t + half));
        let first = |name: &str| -> Result<Vec<f64>, EmitError> {
            let k = r.tau_names.iter().position(|n| n == name).ok_or_else(|| {
                EmitError::Mismatch(format!("joint {name} has no torque in the solved gait"))
            })?;
            Ok(nodes()
                .map(|n| n.tau.get(k).copied().unwrap_or(0.0))
                .collect())
        };
        let mirror = &program.mirror;
        let mut torque = Vec::with_capacity(program.joints.len());
        for j in &program.joints {
            let mut tau = first(&j.name)?;
            let s = mirror.sign(&j.name);
            tau.extend(first(mirror.mirror_joint(&j.name))?.iter().map(|v| s * v));
            torque.push(tau);
        }
        Some(FeedForward { t, torque })
    } else {
        None
    };
    let foot_placement = b.foot_placement.map(|gain| FootPlacement { gain });
    let torso = b.torso.map(|[kp, kd]| TorsoBalance { kp, kd });
    let mut plan: Vec<RootSample> = Vec::new();
    if foot_placement.is_some() || torso.is_some() {
        for n in stance_states(solved, program, "the balance")? {
            if plan.last().is_some_and(|last| n.t - last.t <= SAME_TIME) {
                continue;
            }
            let yaw = n.r_wb[(1, 0)].atan2(n.r_wb[(0, 0)]);
            let (s, c) = yaw.sin_cos();
            let heading = |v: nalgebra::Vector3<f64>| [c * v[0] + s * v[1], -s * v[0] + c * v[1]];
            let w = n.motion.1;
            plan.push(RootSample {
                t: n.t,
                position: heading(-(n.r_wb * n.foot)),
                velocity: heading(n.velocity),
                roll_pitch: roll_pitch(&n.r_wb),
                rate: [w[0], w[1]],
            });
        }
    }
    Ok(Balance {
        feedforward,
        plan,
        foot_placement,
        torso,
    })
}

/// Configuration coordinates of the model's root: 7 floating (position
/// and quaternion), 3 planar, 0 fixed.
fn root_nq(model: &humanoid_dynamics::Model) -> usize {
    match model.root {
        humanoid_dynamics::RootJoint::Floating => 7,
        humanoid_dynamics::RootJoint::Planar => 3,
        humanoid_dynamics::RootJoint::Fixed => 0,
    }
}

/// The root's world position and rotation in configuration `q`.
fn root_pose(
    model: &humanoid_dynamics::Model,
    q: &nalgebra::DVector<f64>,
) -> (nalgebra::Vector3<f64>, nalgebra::Matrix3<f64>) {
    match model.root {
        humanoid_dynamics::RootJoint::Floating => (
            nalgebra::Vector3::new(q[0], q[1], q[2]),
            humanoid_dynamics::spatial::quat_to_matrix(q[3], q[4], q[5], q[6]),
        ),
        humanoid_dynamics::RootJoint::Planar => {
            let (s, c) = q[2].sin_cos();
            (
                nalgebra::Vector3::new(q[0], 0.0, q[1]),
                nalgebra::Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            )
        }
        humanoid_dynamics::RootJoint::Fixed => {
            (nalgebra::Vector3::zeros(), nalgebra::Matrix3::identity())
        }
    }
}

/// The root's orientation (`[w, x, y, z]`) and angular velocity (root
/// frame) for rotation `r_wb` and velocity `v`.
fn root_motion(
    model: &humanoid_dynamics::Model,
    r_wb: &nalgebra::Matrix3<f64>,
    v: &[f64],
) -> ([f64; 4], [f64; 3]) {
    let quat = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*r_wb),
    );
    let at = |i: usize| v.get(i).copied().unwrap_or(0.0);
    let w = match model.root {
        humanoid_dynamics::RootJoint::Floating => [at(3), at(4), at(5)],
        humanoid_dynamics::RootJoint::Planar => [0.0, at(2), 0.0],
        humanoid_dynamics::RootJoint::Fixed => [0.0; 3],
    };
    ([quat.w, quat.i, quat.j, quat.k], w)
}

/// The spec's feet for the simulator's contacts: link, the reference point
/// in the link frame as the simulated sole's centre (the sole frame's origin
/// plus `p_r`: the sole's own centre while `p_r` is at its default, the
/// sole-frame origin), sole size (a point foot has size 0), and its
/// friction coefficient `mu_t`.
fn feet(ir: &Problem) -> Vec<humanoid_runtime::program::Foot> {
    ir.feet
        .iter()
        .filter_map(|f| {
            let link = ir.robot.links.get(f.link.0)?.clone();
            let center = f.shape.contact_point();
            let size = match f.shape {
                ir::FootShape::Sole { length, width, .. } => [length, width],
                ir::FootShape::Point { .. } => [0.0; 2],
            };
            Some(humanoid_runtime::program::Foot {
                link,
                center,
                size,
                mu: f.mu_t,
            })
        })
        .collect()
}

/// The spec's Jacobi tasks and heuristic keyframes (paper Sect. 5, 6.2).
fn compensation(ir: &Problem) -> Compensation {
    let Some(rt) = &ir.runtime else {
        return Compensation::default();
    };
    let free: Vec<String> = ir
        .robot
        .free_joints()
        .filter(|(_, j)| movable(j))
        .map(|(_, j)| j.name.clone())
        .collect();
    let tasks = rt
        .tasks
        .iter()
        .enumerate()
        .map(|(ti, t)| {
            let mut directions = [false; 3];
            for &d in &t.directions {
                if let Some(slot) = directions.get_mut(d) {
                    *slot = true;
                }
            }
            let point = match t.point {
                ir::TaskPoint::Link(l, offset) => TaskPoint::Link {
                    link: ir.robot.links.get(l.0).cloned().unwrap_or_default(),
                    offset,
                },
                ir::TaskPoint::Com => TaskPoint::CenterOfMass,
            };
            let heuristic = rt
                .compensation
                .iter()
                .filter(|c| c.task == ti)
                .flat_map(|c| &c.keyframes)
                .map(|(time, dp_dirs)| {
                    let mut dp = [0.0; 3];
                    for (&d, &v) in t.directions.iter().zip(dp_dirs) {
                        if let Some(slot) = dp.get_mut(d) {
                            *slot = v;
                        }
                    }
                    CartesianKeyframe { t: *time, dp }
                })
                .collect();
            JacobiTask {
                name: t.name.clone(),
                point,
                directions,
                // The spec language has no orientation rows for a task.
                orientation: [false; 3],
                joints: free.clone(),
                gain: t.gain.clone(),
                heuristic,
                teach_in: Vec::new(),
            }
        })
        .collect();
    Compensation {
        tasks,
        joint_teach_in: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knot(t: f64, q: f64, dq: f64) -> Knot {
        Knot { t, q, dq }
    }

    #[test]
    fn a_half_stride_without_an_end_impact_keeps_its_last_knot() {
        // tud17 ends with a lift-off, not a touchdown: the reference keeps
        // its last knot and reaches the end of the half stride (the
        // unrolling refuses a reference that stops short of it).
        let mut k = vec![
            knot(0.0, 0.1, 0.2),
            knot(1.8, 0.3, 0.4),
            knot(2.0, 0.5, 0.6),
        ];
        end_with_jump(&mut k, None);
        assert_eq!(
            k,
            [
                knot(0.0, 0.1, 0.2),
                knot(1.8, 0.3, 0.4),
                knot(2.0, 0.5, 0.6)
            ]
        );
    }

    #[test]
    fn an_end_impact_splits_the_last_knot_into_pre_and_post_impact() {
        let mut k = vec![knot(0.0, 0.1, 0.2), knot(0.7, 0.5, 2.0)];
        end_with_jump(&mut k, Some(-1.0));
        assert_eq!(k.len(), 3);
        assert_eq!(k[1], knot(0.7 - JUMP_DT, 0.5 - JUMP_DT * 2.0, 2.0));
        assert_eq!(k[2], knot(0.7, 0.5, -1.0));
    }
}
