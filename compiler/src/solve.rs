//! Solving a lowered gait problem, and the solved gait it produces.
//!
//! [`SolvedGait`] is the hand-off from the solver to `emit`: everything a
//! report, a plot or a runtime program needs, in SI units, with no reference
//! back to the NLP. It is self-contained on purpose (the CoM and each foot's
//! sole reference point are stored per node), so that the derived quantities
//! below need no dynamics model.
//!
//! # Interpolation between nodes
//!
//! Hermite–Simpson collocation (see `docs/transcription.md`) represents the
//! states by cubic Hermite polynomials and the controls by linear ones. On an
//! interval `[t_k, t_{k+1}]` of length `h` with `s = (t - t_k)/h`:
//!
//! ```text
//!   q(s) = H00(s) q_k + H10(s) h v_k + H01(s) q_{k+1} + H11(s) h v_{k+1}
//!   v(s) = H00(s) v_k + H10(s) h a_k + H01(s) v_{k+1} + H11(s) h a_{k+1}
//!   H00 = 2s³ − 3s² + 1,  H10 = s³ − 2s² + s,  H01 = −2s³ + 3s²,  H11 = s³ − s²
//! ```
//!
//! where `a_k = q̈(t_k)` is the dynamics' acceleration at the node. The
//! `q` cubic needs `q̇ = v`: with a floating base (quaternion coordinates,
//! `nq ≠ nv`) [`SolvedGait::sample`] interpolates `q` linearly instead.
//! Torques and contact wrenches are linear in `s`; the CoM uses the same
//! cubic with its velocity `J_com v` at the nodes.
//!
//! # Derived quantities (paper Sect. 4.1)
//!
//! For a foot in contact with the world-frame wrench `(F, T)` about the sole
//! reference point `p_r` (on the ground, `p_r,z = 0`):
//!
//! ```text
//!   FRI (eq. 3):  p_f = [p_r,x − T_y/F_z,  p_r,y + T_x/F_z,  0]
//! ```
//!
//! Because the contact wrench here is the one that keeps the foot
//! stationary (it comes from the contact-constrained dynamics), the FRI
//! formula gives the CoP whenever the point lies under the sole; the two are
//! reported by the same function and the constraint keeps them inside the
//! sole. The ZMP of the whole robot is the same formula applied to the sum of
//! the contact wrenches about the world origin; the GCoM is the CoM's ground
//! projection `(c_x, c_y, 0)`.

pub mod command;
pub mod mesh;
pub mod progress;
pub mod run;

pub use run::{SolveError, SolveOptions, Solved, solve_problem};

use serde::{Deserialize, Serialize};

/// A source location in the spec: byte range and 1-based line/column of its
/// start. Produced from the checker's span table.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct SpecSpan {
    /// Byte offset of the start in the spec source.
    pub start: usize,
    /// Byte offset one past the end.
    pub end: usize,
    /// 1-based line of `start`.
    pub line: u32,
    /// 1-based column of `start`.
    pub col: u32,
}

/// How the solve ended: the solver's status, which the solution files
/// carry by its snake_case name.
pub type GaitStatus = humanoid_nlp::SolveStatus;

/// Unscaled KKT residuals (infinity norms) of the final NLP iterate: the
/// solver's.
pub type Kkt = humanoid_nlp::KktResiduals;

/// Geometry of a foot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FootShape {
    /// Point contact: the wrench has a force only (`torque` is zero).
    Point,
    /// Flat rectangular sole, `length` along the sole frame's x, `width`
    /// along its y \[m\]. The outputs take it as centred on the reference
    /// point: the solved gait keeps no offset of `p_r` in the sole (zero by
    /// default).
    Flat {
        /// Sole length `l_x` \[m\].
        length: f64,
        /// Sole width `l_y` \[m\].
        width: f64,
    },
}

/// A foot of the robot as the solved gait refers to it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FootInfo {
    /// Spec name of the foot (e.g. `left`).
    pub name: String,
    /// URDF link carrying the sole frame.
    pub link: String,
    /// Sole geometry.
    pub shape: FootShape,
    /// Tangential friction coefficient `μ_t`.
    pub mu_t: f64,
}

/// The robot's coordinates as the solved gait orders them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotInfo {
    /// Robot name from the spec.
    pub name: String,
    /// Names of the `nq` position coordinates, in `q` order (base
    /// coordinates first, e.g. `base_x`, `base_z`, `base_pitch`, then URDF
    /// joint names).
    pub q_names: Vec<String>,
    /// Names of the `nv` velocity coordinates, in `v` order.
    pub v_names: Vec<String>,
    /// URDF names of the actuated joints, in `tau` order.
    pub tau_names: Vec<String>,
    /// Velocity index of each actuated joint (same order as `tau_names`).
    pub tau_v_index: Vec<usize>,
    /// Feet, in the order of [`NodeState::wrenches`].
    pub feet: Vec<FootInfo>,
    /// Total mass \[kg\].
    pub mass: f64,
}

/// World-frame contact wrench of one foot, about the sole reference point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    /// Force `[F_x, F_y, F_z]` exerted by the ground on the foot \[N\],
    /// world frame.
    pub force: [f64; 3],
    /// Torque `[T_x, T_y, T_z]` about the reference point \[N m\], world
    /// frame (zero for point feet).
    pub torque: [f64; 3],
}

/// State of the robot at one grid node.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeState {
    /// Time since the start of the half stride \[s\].
    pub t: f64,
    /// Generalised positions (length `nq`, order of `RobotInfo::q_names`).
    pub q: Vec<f64>,
    /// Generalised velocities (length `nv`).
    pub v: Vec<f64>,
    /// Generalised accelerations `q̈` from the dynamics (length `nv`).
    pub a: Vec<f64>,
    /// Actuated joint torques \[N m\] (length = number of actuated joints).
    pub tau: Vec<f64>,
    /// Contact wrench per foot (`RobotInfo::feet` order); `None` when the
    /// foot is not in contact in this phase.
    pub wrenches: Vec<Option<Wrench>>,
    /// Position of each foot's sole reference point in the world \[m\].
    pub feet: Vec<[f64; 3]>,
    /// Centre of mass in the world \[m\].
    pub com: [f64; 3],
    /// CoM velocity in the world \[m/s\].
    pub com_vel: [f64; 3],
}

/// One phase of the solved half stride.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseTrajectory {
    /// Spec name of the phase.
    pub name: String,
    /// Indices into `RobotInfo::feet` of the feet in contact.
    pub contacts: Vec<usize>,
    /// Grid nodes, times increasing; the first node is at the phase start,
    /// the last at its end (before any impact).
    pub nodes: Vec<NodeState>,
    /// Collocation error estimate per interval (length `nodes.len() - 1`):
    /// the infinity norm of the difference between node k+1 and an RK4
    /// integration (8 steps) of the contact dynamics from node k with the
    /// interval's linear torque (see `docs/transcription.md`).
    pub collocation_error: Vec<f64>,
}

impl PhaseTrajectory {
    /// Start time \[s\].
    pub fn t_start(&self) -> f64 {
        self.nodes.first().map_or(0.0, |n| n.t)
    }
    /// End time \[s\].
    pub fn t_end(&self) -> f64 {
        self.nodes.last().map_or(0.0, |n| n.t)
    }
}

/// Value of one cost term at the solution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CostTermValue {
    /// Term name as written in the spec (`torque_squared`, `joule_loss`, ...).
    pub name: String,
    /// Weight from the spec.
    pub weight: f64,
    /// Unweighted value of the term.
    pub value: f64,
    /// Where the term was written.
    pub span: Option<SpecSpan>,
}

/// Largest violation of one group of NLP constraint blocks that came from
/// one spec item.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlockReport {
    /// The group's name and what its rows are, as `name (what)` (e.g.
    /// `dynamics (Hermite-Simpson defects)`).
    pub name: String,
    /// Group kind: `equality`, `inequality`, `cone` or `bounds`.
    pub kind: String,
    /// Number of constraint rows in the group.
    pub rows: usize,
    /// Largest violation over the rows (≥ 0); for a bounds group, the
    /// largest bound violation of the whole problem.
    pub max_violation: f64,
    /// The spec item it came from (`None` for structural blocks such as
    /// dynamics defects without a spec line).
    pub span: Option<SpecSpan>,
}

/// Dimensions of the NLP that was solved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NlpDims {
    /// Variables.
    pub variables: usize,
    /// Equality rows.
    pub equalities: usize,
    /// Inequality rows (two-sided counted once).
    pub inequalities: usize,
    /// Second-order-cone rows.
    pub cone_rows: usize,
    /// Structural Jacobian nonzeros.
    pub jacobian_nonzeros: usize,
    /// Structural Hessian nonzeros (lower triangle).
    pub hessian_nonzeros: usize,
}

/// The solved half stride: the hand-off from `solve` to `emit`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolvedGait {
    /// Robot coordinates and feet.
    pub robot: RobotInfo,
    /// Phases in time order.
    pub phases: Vec<PhaseTrajectory>,
    /// Step length \[m\].
    pub step_length: f64,
    /// Half-stride duration \[s\] (sum of the phase durations).
    pub duration: f64,
    /// How the solve ended.
    pub status: GaitStatus,
    /// Major iterations of the final solve.
    pub iterations: usize,
    /// Wall time of all solves (including refinement passes) \[s\].
    pub solve_time: f64,
    /// Backend used (`sqp` or `ipopt`).
    pub backend: String,
    /// KKT residuals of the final iterate.
    pub kkt: Kkt,
    /// Weighted objective value.
    pub objective: f64,
    /// Each cost term.
    pub cost_terms: Vec<CostTermValue>,
    /// Largest violation per constraint group, in lowering order.
    pub violations: Vec<BlockReport>,
    /// NLP dimensions.
    pub dims: NlpDims,
    /// Periodicity error: infinity norm of the mirrored-state mismatch
    /// between the end of the half stride (after the impact) and its start.
    pub periodicity_error: f64,
    /// The adaptive mesh refinement's rounds (empty without
    /// `mesh_tolerance` or when the solve on the spec's grid does not
    /// succeed): the grid of each solve and its worst interval.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub mesh_rounds: Vec<mesh::MeshRound>,
    /// Each inelastic impact with the ground's impulses (empty without
    /// one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub impacts: Vec<ImpactReport>,
    /// The least distances the constraints keep, from the 1 kHz
    /// verification (self-collision: the leg-to-leg distance and the sole
    /// gap; empty without one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub clearances: Vec<crate::verify::Clearance>,
}

/// One inelastic impact: the ground's impulse on each foot of the
/// post-impact contact set, at the pre-impact state (the last node of the
/// phase the impact ends).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImpactReport {
    /// The phase the impact ends.
    pub after_phase: String,
    /// Time from the half stride's start \[s\].
    pub t: f64,
    /// One entry per foot of the post-impact contact set.
    pub feet: Vec<FootImpulse>,
}

/// The ground's impulse on one foot at an impact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FootImpulse {
    /// Foot name.
    pub foot: String,
    /// Impulse \[N s\], world axes (`[2]` is the normal one, `Λ_n`).
    pub impulse: [f64; 3],
    /// Angular impulse about the foot's contact point \[N m s\], world
    /// axes.
    pub moment: [f64; 3],
    /// `‖Λ_t‖ / Λ_n`, to hold against the foot's `mu_t` (infinite when
    /// `Λ_n ≤ 0`).
    pub friction_ratio: f64,
}

/// A sample of the trajectory at an arbitrary time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// Index of the phase it falls in.
    pub phase: usize,
    /// Positions (length `nq`).
    pub q: Vec<f64>,
    /// Velocities (length `nv`).
    pub v: Vec<f64>,
    /// Torques of the actuated joints.
    pub tau: Vec<f64>,
    /// Contact wrench per foot (`None` out of contact).
    pub wrenches: Vec<Option<Wrench>>,
    /// Sole reference point per foot \[m\] (linear between nodes).
    pub feet: Vec<[f64; 3]>,
    /// CoM \[m\].
    pub com: [f64; 3],
}

impl Sample {
    /// Node `n` of phase `phase`, as the sample at time `t`.
    pub fn at_node(n: &NodeState, phase: usize, t: f64) -> Sample {
        Sample {
            t,
            phase,
            q: n.q.clone(),
            v: n.v.clone(),
            tau: n.tau.clone(),
            wrenches: n.wrenches.clone(),
            feet: n.feet.clone(),
            com: n.com,
        }
    }
}

/// CoP, ZMP, FRI and GCoM of a sample (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Derived {
    /// FRI (= CoP under the sole) per foot, `None` out of contact or when
    /// `F_z ≤ 0` \[m\], world frame, on the ground.
    pub fri: Vec<Option<[f64; 3]>>,
    /// ZMP of the net contact wrench, `None` when the net `F_z ≤ 0`.
    pub zmp: Option<[f64; 3]>,
    /// Ground projection of the CoM.
    pub gcom: [f64; 3],
}

/// Cubic Hermite basis `(H00, H10, H01, H11)` at `s ∈ [0, 1]`.
pub fn hermite_basis(s: f64) -> [f64; 4] {
    let s2 = s * s;
    let s3 = s2 * s;
    [
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    ]
}

/// Derivative of the Hermite basis with respect to `s`.
pub fn hermite_basis_ds(s: f64) -> [f64; 4] {
    let s2 = s * s;
    [
        6.0 * s2 - 6.0 * s,
        3.0 * s2 - 4.0 * s + 1.0,
        -6.0 * s2 + 6.0 * s,
        3.0 * s2 - 2.0 * s,
    ]
}

fn herm(b: &[f64; 4], h: f64, x0: &[f64], d0: &[f64], x1: &[f64], d1: &[f64]) -> Vec<f64> {
    (0..x0.len())
        .map(|i| b[0] * x0[i] + b[1] * h * d0[i] + b[2] * x1[i] + b[3] * h * d1[i])
        .collect()
}

fn lerp(s: f64, a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect()
}

fn lerp3(s: f64, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[0] + s * (b[0] - a[0]),
        a[1] + s * (b[1] - a[1]),
        a[2] + s * (b[2] - a[2]),
    ]
}

fn lerp_wrench(s: f64, a: &Option<Wrench>, b: &Option<Wrench>) -> Option<Wrench> {
    match (a, b) {
        (Some(a), Some(b)) => Some(Wrench {
            force: lerp3(s, a.force, b.force),
            torque: lerp3(s, a.torque, b.torque),
        }),
        _ => None,
    }
}

/// FRI (paper eq. 3) of a wrench about `p_r`; `None` if `F_z ≤ 0`.
pub fn fri(p_r: [f64; 3], w: &Wrench) -> Option<[f64; 3]> {
    let fz = w.force[2];
    (fz > 0.0).then(|| [p_r[0] - w.torque[1] / fz, p_r[1] + w.torque[0] / fz, 0.0])
}

impl SolvedGait {
    /// Interpolates the solution at time `t` (clamped to `[0, duration]`).
    /// At a phase boundary the later phase is used.
    pub fn sample(&self, t: f64) -> Option<Sample> {
        let t = t.clamp(0.0, self.duration);
        let (pi, phase) = self
            .phases
            .iter()
            .enumerate()
            .rev()
            .find(|(_, p)| t >= p.t_start() - 1e-12)
            .or_else(|| self.phases.first().map(|p| (0, p)))?;
        let nodes = &phase.nodes;
        if nodes.len() < 2 {
            let n = nodes.first()?;
            return Some(Sample::at_node(n, pi, t));
        }
        let k = nodes
            .windows(2)
            .position(|w| t <= w[1].t)
            .unwrap_or(nodes.len() - 2);
        let (n0, n1) = (&nodes[k], &nodes[k + 1]);
        let h = n1.t - n0.t;
        let s = if h > 0.0 {
            ((t - n0.t) / h).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let b = hermite_basis(s);
        let nv = n0.v.len();
        let q = if n0.q.len() == nv {
            herm(&b, h, &n0.q, &n0.v, &n1.q, &n1.v)
        } else {
            // Quaternion coordinates: positions linear, renormalised by
            // the caller's model where needed.
            lerp(s, &n0.q, &n1.q)
        };
        let v = herm(&b, h, &n0.v, &n0.a, &n1.v, &n1.a);
        let com_v = herm(&b, h, &n0.com, &n0.com_vel, &n1.com, &n1.com_vel);
        Some(Sample {
            t,
            phase: pi,
            q,
            v,
            tau: lerp(s, &n0.tau, &n1.tau),
            wrenches: n0
                .wrenches
                .iter()
                .zip(&n1.wrenches)
                .map(|(a, b)| lerp_wrench(s, a, b))
                .collect(),
            feet: n0
                .feet
                .iter()
                .zip(&n1.feet)
                .map(|(a, b)| lerp3(s, *a, *b))
                .collect(),
            com: [com_v[0], com_v[1], com_v[2]],
        })
    }

    /// Resamples the whole half stride at `rate` \[Hz\]: times `k / rate`
    /// for `k = 0, 1, …` up to the duration, plus the final instant.
    pub fn resample(&self, rate: f64) -> Vec<Sample> {
        if rate.is_nan() || rate <= 0.0 || !self.duration.is_finite() {
            return Vec::new();
        }
        let count = (self.duration * rate).floor() as usize;
        let mut out: Vec<Sample> = (0..=count)
            .filter_map(|k| self.sample(k as f64 / rate))
            .collect();
        if out
            .last()
            .is_some_and(|s| (self.duration - s.t).abs() > 1e-9)
        {
            out.extend(self.sample(self.duration));
        }
        out
    }

    /// CoP/FRI per foot, ZMP and GCoM of a sample.
    pub fn derived(&self, s: &Sample) -> Derived {
        let fri_feet = s
            .wrenches
            .iter()
            .zip(&s.feet)
            .map(|(w, p)| w.as_ref().and_then(|w| fri([p[0], p[1], 0.0], w)))
            .collect();
        // Net wrench about the world origin: T_O = Σ (p × F + T).
        let mut f = [0.0; 3];
        let mut tq = [0.0; 3];
        for (w, p) in s.wrenches.iter().zip(&s.feet) {
            if let Some(w) = w {
                let p = [p[0], p[1], 0.0];
                let c = [
                    p[1] * w.force[2] - p[2] * w.force[1],
                    p[2] * w.force[0] - p[0] * w.force[2],
                    p[0] * w.force[1] - p[1] * w.force[0],
                ];
                for i in 0..3 {
                    f[i] += w.force[i];
                    tq[i] += w.torque[i] + c[i];
                }
            }
        }
        let zmp = fri(
            [0.0; 3],
            &Wrench {
                force: f,
                torque: tq,
            },
        );
        Derived {
            fri: fri_feet,
            zmp,
            gcom: [s.com[0], s.com[1], 0.0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(t: f64, q: f64, v: f64, a: f64) -> NodeState {
        NodeState {
            t,
            q: vec![q],
            v: vec![v],
            a: vec![a],
            tau: vec![t],
            wrenches: vec![Some(Wrench {
                force: [0.0, 0.0, 10.0],
                torque: [1.0, -2.0, 0.0],
            })],
            feet: vec![[0.5, 0.1, 0.0]],
            com: [0.0; 3],
            com_vel: [0.0; 3],
        }
    }

    fn gait(nodes: Vec<NodeState>) -> SolvedGait {
        let duration = nodes.last().map_or(0.0, |n| n.t);
        SolvedGait {
            robot: RobotInfo {
                name: "r".into(),
                q_names: vec!["j".into()],
                v_names: vec!["j".into()],
                tau_names: vec!["j".into()],
                tau_v_index: vec![0],
                feet: vec![FootInfo {
                    name: "f".into(),
                    link: "l".into(),
                    shape: FootShape::Point,
                    mu_t: 1.0,
                }],
                mass: 1.0,
            },
            phases: vec![PhaseTrajectory {
                name: "p".into(),
                contacts: vec![0],
                collocation_error: vec![0.0; nodes.len() - 1],
                nodes,
            }],
            step_length: 0.0,
            duration,
            status: GaitStatus::Optimal,
            iterations: 0,
            solve_time: 0.0,
            backend: "sqp".into(),
            kkt: Kkt::default(),
            objective: 0.0,
            cost_terms: vec![],
            violations: vec![],
            dims: NlpDims::default(),
            periodicity_error: 0.0,
            mesh_rounds: Vec::new(),
            impacts: Vec::new(),
            clearances: Vec::new(),
        }
    }

    #[test]
    fn hermite_reproduces_a_cubic() {
        // q(t) = t³ − t, v = 3t² − 1, a = 6t, sampled at t = 0 and 2.
        let q = |t: f64| t * t * t - t;
        let v = |t: f64| 3.0 * t * t - 1.0;
        let g = gait(vec![
            node(0.0, q(0.0), v(0.0), 0.0),
            node(2.0, q(2.0), v(2.0), 12.0),
        ]);
        for &t in &[0.3, 1.0, 1.7] {
            let s = g.sample(t).expect("sample");
            assert!((s.q[0] - q(t)).abs() < 1e-12, "q at {t}");
            // v is cubic-interpolated from (v, a): exact for a quadratic v.
            assert!((s.v[0] - v(t)).abs() < 1e-12, "v at {t}");
            assert!((s.tau[0] - t).abs() < 1e-12);
        }
    }

    #[test]
    fn resample_hits_rate_and_end() {
        let g = gait(vec![node(0.0, 0.0, 0.0, 0.0), node(0.0105, 0.0, 0.0, 0.0)]);
        let s = g.resample(1000.0);
        assert_eq!(s.len(), 12);
        assert!((s[11].t - 0.0105).abs() < 1e-15);
        assert!((s[3].t - 0.003).abs() < 1e-15);
    }

    #[test]
    fn fri_formula_of_eq3() {
        let g = gait(vec![node(0.0, 0.0, 0.0, 0.0), node(1.0, 0.0, 0.0, 0.0)]);
        let s = g.sample(0.5).expect("sample");
        let d = g.derived(&s);
        // p_r = (0.5, 0.1), T = (1, −2), F_z = 10: p_f = (0.5 + 0.2, 0.1 + 0.1).
        let p = d.fri[0].expect("fri");
        assert!((p[0] - 0.7).abs() < 1e-12 && (p[1] - 0.2).abs() < 1e-12);
        // One foot: the ZMP equals its FRI.
        let z = d.zmp.expect("zmp");
        assert!((z[0] - 0.7).abs() < 1e-12 && (z[1] - 0.2).abs() < 1e-12);
    }
}
