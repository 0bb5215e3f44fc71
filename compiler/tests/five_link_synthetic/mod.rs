//! The small synthetic solved gait of the five-link walker
//! (specs/five_link_walker.gait) that the emission tests write out, shared
//! by the test crates that include this module.
//!
//! The synthetic half stride (T = 0.7 s, 8 nodes, s = t/T) is exactly
//! representable by the collocation's cubic Hermite interpolant:
//!
//! ```text
//!   l_hip = −0.3 + 0.6 s       r_hip = 0.3 − 0.6 s
//!   l_knee = 0.2 + 1.2 s(1−s)  r_knee = 0.2
//! ```
//!
//! and it is periodic under the leg swap in positions, with the velocity
//! jump of the touchdown impact at the end (post-impact velocity = mirrored
//! start). The right (stance) foot sits at x = 0.1 m with
//! `F = [20(1−2s), 0, 392.4]` N.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use humanoidc::check::check_file;
use humanoidc::ir::Problem;
use humanoidc::solve::{
    BlockReport, CostTermValue, FootInfo, FootShape, GaitStatus, Kkt, NlpDims, NodeState,
    PhaseTrajectory, RobotInfo, SolvedGait, SpecSpan, Wrench,
};

pub const T: f64 = 0.7;
pub const NODES: usize = 8;

pub fn spec_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_link_walker.gait")
}

/// The five-link spec, tracking by time: the synthetic gait below is no
/// walk (its hip moves backward over the stance foot), so the spec's
/// phase tracking cannot index it (emit_outputs.rs,
/// `phase_tracking_needs_the_hip_to_move_forward`).
pub fn problem() -> (Problem, String) {
    let (mut ir, text) = problem_as_written();
    if let Some(rt) = ir.runtime.as_mut() {
        rt.tracking = humanoidc::ir::Tracking::Time;
    }
    (ir, text)
}

/// The five-link spec as written.
pub fn problem_as_written() -> (Problem, String) {
    let path = spec_path();
    let out = check_file(&path);
    let text = std::fs::read_to_string(&path).expect("spec readable");
    (out.ir.expect("five_link_walker.gait checks"), text)
}

pub fn l_hip(s: f64) -> (f64, f64) {
    (-0.3 + 0.6 * s, 0.6 / T)
}
pub fn r_hip(s: f64) -> (f64, f64) {
    (0.3 - 0.6 * s, -0.6 / T)
}
pub fn l_knee(s: f64) -> (f64, f64, f64) {
    (
        0.2 + 1.2 * s * (1.0 - s),
        1.2 * (1.0 - 2.0 * s) / T,
        -2.4 / (T * T),
    )
}

pub fn span(line: u32) -> Option<SpecSpan> {
    Some(SpecSpan {
        start: 0,
        end: 1,
        line,
        col: 1,
    })
}

pub fn gait(shape: FootShape) -> SolvedGait {
    let nodes = (0..NODES)
        .map(|k| {
            let t = T * k as f64 / (NODES - 1) as f64;
            let s = t / T;
            let (lh, dlh) = l_hip(s);
            let (rh, drh) = r_hip(s);
            let (lk, dlk, alk) = l_knee(s);
            NodeState {
                t,
                q: vec![-0.25 + 0.5 * s, 0.8, 0.05, lh, lk, rh, 0.2],
                v: vec![0.5 / T, 0.0, 0.0, dlh, dlk, drh, 0.0],
                a: vec![0.0, 0.0, 0.0, 0.0, alk, 0.0, 0.0],
                tau: vec![10.0 * s, -5.0, 3.0, 20.0 * (1.0 - s)],
                wrenches: vec![
                    None,
                    Some(Wrench {
                        force: [20.0 * (1.0 - 2.0 * s), 0.0, 392.4],
                        torque: [39.24, -78.48 * s, 0.0],
                    }),
                ],
                feet: vec![[-0.4 + 0.8 * s, 0.0, 0.1 * s * (1.0 - s)], [0.1, 0.0, 0.0]],
                com: [-0.25 + 0.5 * s, 0.0, 0.75],
                com_vel: [0.5 / T, 0.0, 0.0],
            }
        })
        .collect();
    let foot = |name: &str, link: &str| FootInfo {
        name: name.into(),
        link: link.into(),
        shape: shape.clone(),
        mu_t: 0.8,
    };
    // The planar base's coordinates, then the joints': one velocity per
    // position.
    let coords: Vec<String> = [
        "base_x",
        "base_z",
        "base_pitch",
        "l_hip",
        "l_knee",
        "r_hip",
        "r_knee",
    ]
    .map(String::from)
    .to_vec();
    SolvedGait {
        robot: RobotInfo {
            name: "five_link_walker".into(),
            q_names: coords.clone(),
            v_names: coords,
            tau_names: ["l_hip", "l_knee", "r_hip", "r_knee"]
                .map(String::from)
                .to_vec(),
            tau_v_index: vec![3, 4, 5, 6],
            feet: vec![foot("left", "l_foot"), foot("right", "r_foot")],
            mass: 40.0,
        },
        phases: vec![PhaseTrajectory {
            name: "single_support".into(),
            contacts: vec![1],
            nodes,
            collocation_error: vec![1e-9, 2.5e-8, 3e-9, 0.0, 0.0, 4e-10, 1e-12],
        }],
        step_length: 0.5,
        duration: T,
        status: GaitStatus::Optimal,
        iterations: 17,
        solve_time: 0.25,
        backend: "sqp".into(),
        kkt: Kkt {
            primal: 3.2e-9,
            dual: 4.5e-7,
            complementarity: 1e-10,
        },
        objective: 1234.5,
        cost_terms: vec![CostTermValue {
            name: "torque_squared".into(),
            weight: 1.0,
            value: 1234.5,
            span: span(79),
        }],
        violations: vec![
            BlockReport {
                name: "dynamics".into(),
                kind: "equality".into(),
                rows: 84,
                max_violation: 3.2e-9,
                span: None,
            },
            BlockReport {
                name: "friction".into(),
                kind: "cone".into(),
                rows: 16,
                max_violation: 0.0,
                span: span(60),
            },
            BlockReport {
                name: "clearance".into(),
                kind: "inequality".into(),
                rows: 8,
                max_violation: 1.5e-8,
                span: span(70),
            },
        ],
        dims: NlpDims {
            variables: 190,
            equalities: 150,
            inequalities: 60,
            cone_rows: 24,
            jacobian_nonzeros: 2100,
            hessian_nonzeros: 900,
        },
        periodicity_error: 2e-10,
        mesh_rounds: Vec::new(),
        impacts: Vec::new(),
        clearances: Vec::new(),
    }
}
