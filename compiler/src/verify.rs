//! Verification of a solved gait between the grid nodes.
//!
//! The solver only sees the collocation conditions at the grid nodes and
//! the Hermite–Simpson midpoints. [`verify`] resamples the solution with the
//! collocation's own interpolants (cubic Hermite `q` and `v`, linear `τ`, see
//! [`crate::solve`]) at a fixed rate ([`DEFAULT_RATE_HZ`], 1 kHz: the
//! simulator's physics rate, four times the runtime's default control rate)
//! and measures, on every sample, how far the interpolated motion is from
//! the robot's model and from the spec's constraints.
//!
//! # Dynamics defects
//!
//! On interval `[t_k, t_{k+1}]` (length `h`, `s = (t − t_k)/h`), with the
//! node accelerations `a_k = FD_c(q_k, v_k, τ_k)` and `q̇_k = Q(q_k) v_k`
//! (`Q = I` except for the quaternion of a floating base):
//!
//! ```text
//!   q(s) = H00 q_k + H10 h q̇_k + H01 q_{k+1} + H11 h q̇_{k+1}
//!   v(s) = H00 v_k + H10 h a_k + H01 v_{k+1} + H11 h a_{k+1}
//!   τ(s) = (1 − s) τ_k + s τ_{k+1}
//!
//!   d_q(t) = ‖ dq/dt(s) − Q(q(s)) v(s) ‖∞                        [m/s, rad/s]
//!   d_v(t) = ‖ dv/dt(s) − FD_c(q(s), v(s), τ(s)) ‖∞             [m/s², rad/s²]
//! ```
//!
//! unscaled, in the SI units of the coordinates (`FD_c` is the
//! contact-constrained forward dynamics of the phase's contact set). Both
//! vanish at the nodes by construction. At the midpoint `s = ½` they are
//! exactly `3/(2h)` times the NLP's Hermite–Simpson defect rows, so a
//! solution that meets the collocation equations has `d = 0` at nodes and
//! midpoints, and the values in between are the interpolation error of the
//! transcription, which shrinks as `h³` on a smooth solution (the error of
//! the cubic's derivative, [`crate::solve::mesh::ASSUMED_ORDER`]). The
//! report gives the largest value per phase with its time and coordinate.
//!
//! # Path constraints
//!
//! Every path constraint of the spec is evaluated on every sample of the
//! phases it applies to, from the interpolated state, the contact wrenches
//! `FD_c` gives there and the forward kinematics; the violation is the
//! amount by which the inequality fails (0 when it holds), in the unit
//! noted per kind: bounds (rad, rad/s, N m of the joint), friction cone
//! `‖F_t‖ − μ_t F_z` \[N\], torsion `|T_z| − μ_d F_z` \[N m\], CoP/FRI/ZMP the
//! distance of the CoP outside its sole rectangle \[m\] (samples with
//! `F_z ≤ 10⁻⁶ m g` are counted as unloaded, not measured), normal force
//! `min − F_z` \[N\], swing height `profile(t) − z` \[m\] (phase interior),
//! swing and base orientation `‖(roll, pitch, yaw)‖ − U` \[rad\], leg
//! reach `‖p_hip − p_foot‖ − l` \[m\], foot placement the drift of a stance
//! foot from its position at the phase start \[m\], lift-off force `‖f_c‖`
//! at the phase's last node \[N\].
//!
//! # At the nodes
//!
//! Per phase: whether every FRI point (eq. 3) lies in its sole to within
//! [`FRI_NODE_TOLERANCE`] (and the largest distance outside, m), the least `F_z` of the feet in contact
//! \[N\] and the largest friction-cone violation `‖F_t‖ − μ_t F_z` \[N\].
//!
//! # Periodicity
//!
//! The infinity norm of the periodicity rows recomputed from the solution
//! values: `q_start[i] − σ_i q_end[j]`, `v_start[i] − σ_i v⁺_end[j]` over the
//! lowered mirror map (with the impact map at the end of the half stride).

use std::fmt::Write as _;

/// How far (m) an FRI point may lie outside its sole at a node and still
/// count as inside: the sole rows hold only to the solver's constraint
/// tolerance (the spec's `tolerance`, in units of the robot's weight: about
/// as many metres of CoP position under a foot that carries the weight).
pub const FRI_NODE_TOLERANCE: f64 = 1e-6;

use humanoid_dynamics::Data;
use nalgebra::DVector;

use crate::ir::{self, ConstraintKind};
use crate::lower::GaitNlp;
pub(crate) use crate::solve::SpecSpan;
use crate::solve::run::spec_span;
use crate::solve::{hermite_basis, hermite_basis_ds};
use crate::source::Sources;

/// The default resampling rate \[Hz\].
pub const DEFAULT_RATE_HZ: f64 = 1000.0;

/// A largest value and where it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct Worst {
    /// The value (0 when nothing was measured or everything holds).
    pub value: f64,
    /// Time since the start of the half stride \[s\].
    pub t: f64,
    /// What it was measured on (a coordinate, a foot).
    pub at: String,
}

impl Default for Worst {
    fn default() -> Self {
        Worst {
            value: 0.0,
            t: 0.0,
            at: String::new(),
        }
    }
}

impl Worst {
    fn offer(&mut self, value: f64, t: f64, at: impl FnOnce() -> String) {
        if value > self.value || (value.is_nan() && !self.value.is_nan()) {
            self.value = value;
            self.t = t;
            self.at = at();
        }
    }
}

/// Dynamics defects of one phase on the resampled grid.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DefectScan {
    /// Samples taken.
    pub samples: usize,
    /// Largest `d_q` \[m/s or rad/s\].
    pub qdot: Worst,
    /// Largest `d_v` \[m/s² or rad/s²\].
    pub vdot: Worst,
    /// Per interval, the largest `d_q` or `d_v` on its samples.
    pub per_interval: Vec<f64>,
}

/// Node values of one phase for [`scan_defects`].
#[derive(Clone, Debug)]
pub struct PhaseNodes<'a> {
    /// Phase start \[s\] (absolute time of node 0).
    pub t0: f64,
    /// Phase duration \[s\].
    pub duration: f64,
    /// Node times as fractions of the duration, increasing from 0 to 1
    /// (one per node).
    pub mesh: &'a [f64],
    /// Positions per node.
    pub q: &'a [Vec<f64>],
    /// Velocities per node.
    pub v: &'a [Vec<f64>],
    /// Controls per node (linear in between).
    pub tau: &'a [Vec<f64>],
}

/// Interpolated sample of a phase (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct HermiteSample {
    /// Absolute time \[s\].
    pub t: f64,
    /// Interval index.
    pub interval: usize,
    /// Position in the interval, `s ∈ [0, 1]`.
    pub s: f64,
    /// `q(s)`.
    pub q: Vec<f64>,
    /// `dq/dt(s)` of the cubic.
    pub q_rate: Vec<f64>,
    /// `v(s)`.
    pub v: Vec<f64>,
    /// `dv/dt(s)` of the cubic.
    pub v_rate: Vec<f64>,
    /// `τ(s)`.
    pub tau: Vec<f64>,
}

/// Times at which a phase `[t0, t0 + d]` is sampled at `rate`: the global
/// instants `j / rate` inside it, plus both ends.
pub fn sample_times(t0: f64, d: f64, rate: f64) -> Vec<f64> {
    let mut ts = vec![t0];
    if rate.is_finite() && rate > 0.0 && d > 0.0 {
        let j0 = (t0 * rate).floor() as i64 + 1;
        let mut j = j0;
        loop {
            let t = j as f64 / rate;
            if t >= t0 + d - 1e-12 {
                break;
            }
            if t > t0 + 1e-12 {
                ts.push(t);
            }
            j += 1;
        }
        ts.push(t0 + d);
    }
    ts
}

/// Scans the Hermite interpolant of one phase at `rate` against a model:
/// `model(q, v, τ)` returns `(q̇, v̇)` (`None` where the model is singular,
/// which counts as an infinite defect). Node rates come from the same model.
/// Also calls `visit` with every sample and the model's values there.
pub fn scan_defects<M, V>(
    ph: &PhaseNodes<'_>,
    rate: f64,
    names: &[String],
    mut model: M,
    mut visit: V,
) -> DefectScan
where
    M: FnMut(&[f64], &[f64], &[f64]) -> Option<(Vec<f64>, Vec<f64>)>,
    V: FnMut(&HermiteSample),
{
    let mut out = DefectScan::default();
    let n = ph.q.len();
    if n < 2 {
        return out;
    }
    let intervals = n - 1;
    out.per_interval = vec![0.0; intervals];
    let rates: Vec<Option<(Vec<f64>, Vec<f64>)>> = (0..n)
        .map(|k| model(&ph.q[k], &ph.v[k], &ph.tau[k]))
        .collect();
    let name = |i: usize| names.get(i).cloned().unwrap_or_else(|| format!("#{i}"));
    for t in sample_times(ph.t0, ph.duration, rate) {
        let u = if ph.duration > 0.0 {
            ((t - ph.t0) / ph.duration).clamp(0.0, 1.0)
        } else {
            0.0
        };
        // The interval holding `u` (the last one for `u = 1`).
        let k = ph.mesh[1..intervals].partition_point(|&m| m <= u);
        let w = ph.mesh[k + 1] - ph.mesh[k];
        let h = ph.duration * w;
        let s = if w > 0.0 {
            ((u - ph.mesh[k]) / w).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.samples += 1;
        let (Some((qd0, a0)), Some((qd1, a1))) = (&rates[k], &rates[k + 1]) else {
            out.per_interval[k] = f64::INFINITY;
            out.qdot.offer(f64::INFINITY, t, || "singular node".into());
            out.vdot.offer(f64::INFINITY, t, || "singular node".into());
            continue;
        };
        let b = hermite_basis(s);
        let db = hermite_basis_ds(s);
        let cubic = |w: &[f64; 4], x0: &[f64], d0: &[f64], x1: &[f64], d1: &[f64], scale: f64| {
            (0..x0.len())
                .map(|i| {
                    (w[0] * x0[i] + w[1] * h * d0[i] + w[2] * x1[i] + w[3] * h * d1[i]) * scale
                })
                .collect::<Vec<f64>>()
        };
        let (q0, q1, v0, v1) = (&ph.q[k], &ph.q[k + 1], &ph.v[k], &ph.v[k + 1]);
        let sample = HermiteSample {
            t,
            interval: k,
            s,
            q: cubic(&b, q0, qd0, q1, qd1, 1.0),
            q_rate: cubic(&db, q0, qd0, q1, qd1, 1.0 / h),
            v: cubic(&b, v0, a0, v1, a1, 1.0),
            v_rate: cubic(&db, v0, a0, v1, a1, 1.0 / h),
            tau: ph.tau[k]
                .iter()
                .zip(&ph.tau[k + 1])
                .map(|(a, b)| a + s * (b - a))
                .collect(),
        };
        match model(&sample.q, &sample.v, &sample.tau) {
            Some((qd, a)) => {
                let worst = &mut out.per_interval[k];
                for (i, (x, y)) in sample.q_rate.iter().zip(&qd).enumerate() {
                    *worst = worst.max((x - y).abs());
                    out.qdot.offer((x - y).abs(), t, || name(i));
                }
                for (i, (x, y)) in sample.v_rate.iter().zip(&a).enumerate() {
                    *worst = worst.max((x - y).abs());
                    out.vdot.offer((x - y).abs(), t, || name(i));
                }
            }
            None => {
                out.per_interval[k] = f64::INFINITY;
                out.qdot.offer(f64::INFINITY, t, || "singular".into());
                out.vdot.offer(f64::INFINITY, t, || "singular".into());
            }
        }
        visit(&sample);
    }
    out
}

/// Node checks of one phase (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeChecks {
    /// Loaded flat-foot nodes whose FRI was measured.
    pub fri_nodes: usize,
    /// Every measured FRI point lies in its sole.
    pub fri_inside: bool,
    /// Largest distance of an FRI point outside its sole \[m\].
    pub fri_outside: Worst,
    /// Least `F_z` over the feet in contact and the nodes \[N\]; `None`
    /// without contacts.
    pub min_fz: Option<f64>,
    /// Largest `‖F_t‖ − μ_t F_z`, clipped at 0 \[N\].
    pub friction: Worst,
}

/// What one phase's verification found.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseVerification {
    /// Spec name of the phase.
    pub name: String,
    /// Dynamics defects on the resampled grid.
    pub defects: DefectScan,
    /// Checks at the grid nodes.
    pub nodes: NodeChecks,
    /// Per interval, the largest dynamics defect or path-constraint
    /// violation on its samples, each in its own unit: what the adaptive
    /// mesh refinement compares with `mesh_tolerance`.
    pub interval_worst: Vec<f64>,
}

/// The worst violation of one path-constraint block.
#[derive(Clone, Debug, PartialEq)]
pub struct PathCheck {
    /// Spec name of the constraint.
    pub name: String,
    /// What is measured.
    pub what: String,
    /// Unit of the violation.
    pub unit: &'static str,
    /// Where the constraint was written.
    pub span: Option<SpecSpan>,
    /// Evaluations: samples (or nodes) times the joints or feet measured
    /// at each.
    pub samples: usize,
    /// Largest violation (0: holds everywhere).
    pub worst: Worst,
}

/// The verification of a solved gait (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Verification {
    /// Resampling rate \[Hz\].
    pub rate: f64,
    /// Per phase.
    pub phases: Vec<PhaseVerification>,
    /// Per path-constraint block, in spec order.
    pub constraints: Vec<PathCheck>,
    /// Periodicity error recomputed from the solution; `None` without a
    /// `periodic` block.
    pub periodicity: Option<f64>,
    /// The lowest point of the robot over the samples
    /// ([`crate::lower::RobotModel::lowest_point`]).
    pub lowest: Lowest,
    /// The least distances the constraints keep (self-collision: the
    /// leg-to-leg distance and the sole gap), over the samples.
    pub clearances: Vec<Clearance>,
}

/// The least value over the samples of a distance a constraint keeps at
/// least `bound`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Clearance {
    /// Spec name of the constraint.
    pub name: String,
    /// What is measured (e.g. `leg-to-leg distance`, `sole gap`).
    pub what: String,
    /// The least value the constraint allows \[m\].
    pub bound: f64,
    /// The least value over the samples \[m\].
    pub min: f64,
    /// Time of that sample \[s\].
    pub t: f64,
    /// Where: the two links or feet.
    pub at: String,
    /// How the distance is measured, when the constraint says (the
    /// self-collision capsules' sources); empty otherwise.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// The lowest point of the robot over the verification's samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Lowest {
    /// Height above the ground \[m\] (negative: below it).
    pub z: f64,
    /// What is lowest: a link's origin or a sole corner.
    pub what: String,
    /// Time of the sample \[s\].
    pub t: f64,
}

/// How far below the ground (m) a point may lie and the motion still count
/// as above it: the stance soles lie on the ground to the solver's
/// tolerance, and the interpolation between nodes adds its error.
pub const GROUND_TOLERANCE: f64 = 1e-3;

impl Verification {
    /// Largest `d_q` over the phases.
    pub fn max_qdot_defect(&self) -> f64 {
        self.phases
            .iter()
            .map(|p| p.defects.qdot.value)
            .fold(0.0, f64::max)
    }

    /// Largest `d_v` over the phases.
    pub fn max_vdot_defect(&self) -> f64 {
        self.phases
            .iter()
            .map(|p| p.defects.vdot.value)
            .fold(0.0, f64::max)
    }

    /// The path check with the largest violation.
    pub fn worst_constraint(&self) -> Option<&PathCheck> {
        self.constraints
            .iter()
            .max_by(|a, b| a.worst.value.total_cmp(&b.worst.value))
    }

    /// One line for the terminal.
    pub fn summary(&self) -> String {
        let mut o = format!(
            "verify at {} Hz: dynamics defect max {:.1e} (q rate) / {:.1e} (v rate)",
            self.rate,
            self.max_qdot_defect(),
            self.max_vdot_defect()
        );
        match self.worst_constraint() {
            Some(c) => {
                let _ = write!(
                    o,
                    "; worst path violation {:.1e} {} ({} {}, line {})",
                    c.worst.value,
                    c.unit,
                    c.name,
                    c.what,
                    c.span.as_ref().map_or(0, |s| s.line)
                );
            }
            None => o.push_str("; no path constraints"),
        }
        let fri_ok = self.phases.iter().all(|p| p.nodes.fri_inside);
        let fri_n: usize = self.phases.iter().map(|p| p.nodes.fri_nodes).sum();
        if fri_n > 0 {
            let _ = write!(
                o,
                "; FRI {} at {fri_n} nodes",
                if fri_ok { "in soles" } else { "OUTSIDE a sole" }
            );
        }
        if let Some(fz) = self
            .phases
            .iter()
            .filter_map(|p| p.nodes.min_fz)
            .reduce(f64::min)
        {
            let _ = write!(o, "; min F_z {fz:.3} N");
        }
        let fr = self
            .phases
            .iter()
            .map(|p| p.nodes.friction.value)
            .fold(0.0, f64::max);
        let _ = write!(o, "; friction-cone violation {fr:.1e} N");
        if let Some(p) = self.periodicity {
            let _ = write!(o, "; periodicity {p:.1e}");
        }
        let _ = write!(
            o,
            "; lowest point {:.4} m ({} at {:.3} s)",
            self.lowest.z, self.lowest.what, self.lowest.t
        );
        for c in &self.clearances {
            let _ = write!(
                o,
                "; min {} {:.4} m ({} at {:.3} s)",
                c.what, c.min, c.at, c.t
            );
        }
        o
    }
}

/// Sole-relative CoP distance outside the rectangle \[m\] of a flat foot
/// with world wrench `w` (about `p_r`) and link rotation `rot`; `None`
/// for point feet.
use crate::constraint::liftoff_force::zero_force_feet;

/// A path-check slot: `(constraint index, sub-kind)` → index in the list.
pub(crate) struct Checks {
    list: Vec<PathCheck>,
    /// Least distances per constraint and measure.
    minima: Vec<Clearance>,
    /// Largest violation offered since the last reset.
    current: f64,
}

impl Checks {
    pub(crate) fn slot(
        &mut self,
        name: &str,
        what: &str,
        unit: &'static str,
        span: Option<SpecSpan>,
    ) -> usize {
        if let Some(i) = self
            .list
            .iter()
            .position(|c| c.name == name && c.what == what && c.span == span)
        {
            return i;
        }
        self.list.push(PathCheck {
            name: name.to_string(),
            what: what.to_string(),
            unit,
            span,
            samples: 0,
            worst: Worst::default(),
        });
        self.list.len() - 1
    }

    /// Keeps the least `value` of the measure `what` of constraint `name`.
    pub(crate) fn record_min(
        &mut self,
        name: &str,
        what: &'static str,
        bound: f64,
        value: f64,
        t: f64,
        at: String,
    ) {
        match self
            .minima
            .iter_mut()
            .find(|c| c.name == name && c.what == what)
        {
            Some(c) => {
                if value < c.min || value.is_nan() {
                    c.min = value;
                    c.t = t;
                    c.at = at;
                }
            }
            None => self.minima.push(Clearance {
                name: name.to_string(),
                what: what.to_string(),
                bound,
                min: value,
                t,
                at,
                note: String::new(),
            }),
        }
    }

    /// Sets the note of the least value of `what` of constraint `name`.
    pub(crate) fn note(&mut self, name: &str, what: &str, note: String) {
        if let Some(c) = self
            .minima
            .iter_mut()
            .find(|c| c.name == name && c.what == what)
        {
            c.note = note;
        }
    }

    pub(crate) fn offer(&mut self, i: usize, value: f64, t: f64, at: impl FnOnce() -> String) {
        let c = &mut self.list[i];
        c.samples += 1;
        c.worst.offer(value.max(0.0), t, at);
        // NaN wins: a sample the model cannot evaluate is the worst.
        if value > self.current || value.is_nan() {
            self.current = value;
        }
    }
}

/// Verifies the solution `x` of `nlp` (lowered from `p`) at `rate` \[Hz\];
/// `sources` resolves the constraints' spec lines.
pub fn verify(
    p: &ir::Problem,
    nlp: &GaitNlp,
    x: &[f64],
    sources: Option<&Sources>,
    rate: f64,
) -> Verification {
    let r = &nlp.robot;
    let (nq, nv, nu) = (r.nq, r.nv, r.nu());
    let mut data = Data::<f64>::new(&r.model);
    let mut checks = Checks {
        list: Vec::new(),
        minima: Vec::new(),
        current: 0.0,
    };
    let mg = r.model.total_mass * 9.81;
    let has_cop = crate::constraint::has_cop(p);
    let durations: Vec<f64> = (0..nlp.phases.len()).map(|i| nlp.duration(i, x)).collect();
    let mut phases = Vec::new();
    let mut lowest = Lowest {
        z: f64::INFINITY,
        what: String::new(),
        t: 0.0,
    };
    let mut t0 = 0.0;
    for (pi, ph) in nlp.phases.iter().enumerate() {
        let d = durations[pi];
        let node = |k: usize| {
            let s0 = nlp.node_start(pi, k);
            (
                x[s0..s0 + nq].to_vec(),
                x[s0 + nq..s0 + nq + nv].to_vec(),
                x[s0 + nq + nv..s0 + nq + nv + nu].to_vec(),
            )
        };
        let (mut qs, mut vs, mut us) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..ph.nodes {
            let (q, v, u) = node(k);
            qs.push(q);
            vs.push(v);
            us.push(u);
        }
        let contacts = ph.contacts.clone();
        let zero = zero_force_feet(p, pi);
        let impact = crate::lower::impact_set(p, &nlp.phases, pi);
        // Constraints of this phase, with their spec spans.
        let cons: Vec<(usize, &ir::Constraint, Option<SpecSpan>)> = p
            .constraints
            .iter()
            .enumerate()
            .filter(|(_, c)| c.phases.iter().any(|x| x.0 == pi))
            .map(|(i, c)| {
                (
                    i,
                    c,
                    spec_span(sources, p.spans.constraints.get(i).copied()),
                )
            })
            .collect();
        // Stance-foot positions at the phase start, for the drift check.
        let start_feet: Vec<nalgebra::Vector3<f64>> = {
            r.kinematics(&mut data, &DVector::from_column_slice(&qs[0]));
            (0..r.feet.len()).map(|f| r.foot_pose(&data, f).0).collect()
        };
        let mut data_m = Data::<f64>::new(&r.model);
        let model = |q: &[f64], v: &[f64], u: &[f64]| {
            let qv = DVector::from_column_slice(q);
            let vv = DVector::from_column_slice(v);
            let (a, _) = r.dynamics(&mut data_m, &qv, &vv, u, &contacts)?;
            Some((r.qdot(&qv, &vv).as_slice().to_vec(), a.as_slice().to_vec()))
        };
        let nodes_view = PhaseNodes {
            t0,
            duration: d,
            mesh: &ph.mesh,
            q: &qs,
            v: &vs,
            tau: &us,
        };
        let mut path_worst = vec![0.0_f64; ph.nodes.saturating_sub(1)];
        let visit = |smp: &HermiteSample| {
            checks.current = 0.0;
            let q = DVector::from_column_slice(&smp.q);
            let v = DVector::from_column_slice(&smp.v);
            let wrenches = r
                .dynamics(&mut data, &q, &v, &smp.tau, &contacts)
                .map(|(_, f)| r.wrenches(&contacts, &f));
            r.kinematics(&mut data, &q);
            let t_phase = smp.t - t0;
            let interior = t_phase > 1e-9 && t_phase < d - 1e-9;
            let at = crate::constraint::Instant {
                robot: r,
                contacts: &contacts,
                start: !interior && t_phase <= 1e-9,
                end: !interior && t_phase > 1e-9,
                zero_at_end: &zero,
                has_cop,
                impact: &impact,
            };
            for &(_, con, ref span) in &cons {
                let sites = con.kind.sites(&at);
                if sites.is_empty() {
                    continue;
                }
                let mut m = crate::constraint::Measure {
                    robot: r,
                    problem: p,
                    data: &data,
                    q: &q,
                    v: &smp.v,
                    tau: &smp.tau,
                    wrenches: wrenches.as_deref(),
                    t: smp.t,
                    t_phase,
                    phase: (pi, d),
                    durations: &durations,
                    mg,
                    start_feet: &start_feet,
                    impact: &impact,
                    checks: &mut checks,
                    name: &con.name,
                    span: span.clone(),
                };
                for site in sites {
                    con.kind.measure(&mut m, site);
                }
            }
            let (z, what) = r.lowest_point(&data);
            if z < lowest.z || lowest.what.is_empty() {
                lowest = Lowest { z, what, t: smp.t };
            }
            if let Some(w) = path_worst.get_mut(smp.interval)
                && (checks.current > *w || checks.current.is_nan())
            {
                *w = checks.current;
            }
        };
        let defects = scan_defects(&nodes_view, rate, &r.v_names, model, visit);
        let interval_worst = defects
            .per_interval
            .iter()
            .zip(&path_worst)
            .map(|(a, b)| {
                if a.is_nan() || b.is_nan() {
                    f64::NAN
                } else {
                    a.max(*b)
                }
            })
            .collect();

        // Node checks, and lift-off forces at the last node.
        let mut nc = NodeChecks {
            fri_inside: true,
            ..NodeChecks::default()
        };
        for k in 0..ph.nodes {
            let t = t0 + d * ph.mesh[k];
            let q = DVector::from_column_slice(&qs[k]);
            let v = DVector::from_column_slice(&vs[k]);
            let Some((_, f)) = r.dynamics(&mut data, &q, &v, &us[k], &contacts) else {
                nc.friction.offer(f64::INFINITY, t, || "singular".into());
                continue;
            };
            let ws = r.wrenches(&contacts, &f);
            r.kinematics(&mut data, &q);
            for (slot, &fi) in contacts.iter().enumerate() {
                let w = &ws[slot];
                let fname = || r.feet[fi].name.clone();
                let last_zero = k + 1 == ph.nodes && zero.contains(&fi);
                if last_zero {
                    let (name, span) = cons
                        .iter()
                        .find(|(_, c, _)| matches!(c.kind, ConstraintKind::LiftoffForce(_)))
                        .map_or(("liftoff".to_string(), None), |(_, c, s)| {
                            (c.name.clone(), s.clone())
                        });
                    let what = "lift-off force ‖f_c‖ at the last node";
                    let i = checks.slot(&name, what, "N", span);
                    let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
                    checks.offer(i, norm, t, fname);
                    continue;
                }
                nc.min_fz = Some(nc.min_fz.map_or(w[2], |m: f64| m.min(w[2])));
                nc.friction.offer(
                    crate::constraint::friction_cone::violation(r, fi, w),
                    t,
                    fname,
                );
                if w[2] > 1e-6 * mg {
                    let (_, rot) = r.foot_pose(&data, fi);
                    if let Some(dist) = crate::constraint::sole::outside(r, fi, w, &rot, 1.0) {
                        nc.fri_nodes += 1;
                        if dist > FRI_NODE_TOLERANCE {
                            nc.fri_inside = false;
                        }
                        nc.fri_outside.offer(dist, t, fname);
                    }
                }
            }
        }
        phases.push(PhaseVerification {
            name: ph.name.clone(),
            defects,
            nodes: nc,
            interval_worst,
        });
        t0 += d;
    }

    // Periodicity from the solution values.
    let periodicity = nlp.periodic_map.as_ref().map(|(q_map, v_map, impact)| {
        let lp = nlp.phases.len() - 1;
        let e = nlp.node_start(lp, nlp.phases[lp].nodes - 1);
        let b = nlp.node_start(0, 0);
        let qa = DVector::from_column_slice(&x[e..e + nq]);
        let va = DVector::from_column_slice(&x[e + nq..e + nq + nv]);
        let vp = if impact.is_empty() {
            Some(va)
        } else {
            r.impact(&mut data, &qa, &va, impact).map(|i| i.v_plus)
        };
        let Some(vp) = vp else { return f64::INFINITY };
        let mut err: f64 = 0.0;
        for &(i, src, sign) in q_map {
            err = err.max((x[b + i] - sign * qa[src]).abs());
        }
        for &(i, src, sign) in v_map {
            err = err.max((x[b + nq + i] - sign * vp[src]).abs());
        }
        err
    });

    Verification {
        rate,
        phases,
        constraints: checks.list,
        periodicity,
        lowest,
        clearances: checks.minima,
    }
}
