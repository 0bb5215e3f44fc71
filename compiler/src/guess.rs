//! Initial guess: the heuristic of the paper's Sect. 4.3, or a previous
//! solution.
//!
//! 1. Nominal paths over the half stride `t ∈ [0, T]` (`σ = t/T`): the
//!    first stance foot stays at the origin; the foot that swings moves from
//!    `x = −s` to `x = +s` (`s` the step) with height `A sin(π σ_swing)`;
//!    the base moves from `x = −s/2` to `x = +s/2` at the height
//!    `0.97 sqrt(h₀² − (s/2)²)` (`h₀` the standing base height above the
//!    soles), laterally midway between the feet, upright.
//! 2. Leg inverse kinematics to joint angles: damped least-squares Newton
//!    `Δq = (JᵀJ + μI)⁻¹ Jᵀ r` on every foot's position (and, for flat
//!    feet, sole level and, in 3-D, heading along x), projected onto the
//!    joint bounds (which picks the knee branch), Jacobians by dual numbers
//!    through the model's kinematics.
//! 3. Velocities and accelerations by central differences of the node
//!    positions and velocities.
//! 4. Torques: a weighted least-squares split of the contact dynamics
//!    `M(q) a + h(q, v) = Sᵀ τ + J_cᵀ f`, `J_c a + J̇_c v = 0` over
//!    `[a; τ; f]`, keeping `a` near the differenced acceleration and `f` near
//!    `f_d`, the static split of the weight between the stance feet (a
//!    foot about to lift off unloads linearly over its last phase, a foot
//!    that has just landed loads); see `split_torques`.

use humanoid_dynamics::Data;
use nalgebra::{DMatrix, DVector, Vector3};
use num_dual::Dual64;

use crate::ir;
use crate::lower::{DurLayout, GaitNlp};
use crate::solve::SolvedGait;

/// Fills `nlp.x0` with the Sect. 4.3 heuristic.
pub fn heuristic(p: &ir::Problem, nlp: &mut GaitNlp) {
    let r = &nlp.robot;
    let nv = r.nv;
    let step = p.gait.step;
    let durations = p.gait.nominal_durations();
    let total: f64 = durations.iter().sum();
    let mut x = vec![0.0; nlp.num_vars()];

    // Standing geometry from the neutral configuration.
    let mut data = Data::<f64>::new(&r.model);
    let mut q_n: DVector<f64> = r.model.neutral();
    for (k, &iq) in r.act_q.iter().enumerate() {
        let (lo, hi) = nlp.bounds();
        let v = nlp.node_start(0, 0) + iq;
        let _ = k;
        if lo[v].is_finite() && lo[v] > 0.0 {
            q_n[iq] = lo[v];
        } else if hi[v].is_finite() && hi[v] < 0.0 {
            q_n[iq] = hi[v];
        }
    }
    r.kinematics(&mut data, &q_n);
    let feet_n: Vec<Vector3<f64>> = (0..r.feet.len()).map(|f| r.foot_pose(&data, f).0).collect();
    let base_n = base_position(r, &q_n);
    let h0 = feet_n
        .iter()
        .map(|p| base_n.z - p.z)
        .fold(0.0_f64, f64::max)
        .max(0.05);
    let height = 0.97 * (h0 * h0 - 0.25 * step * step).max(0.25 * h0 * h0).sqrt();

    // Which feet are in contact at the start, which swing, lateral offsets.
    let first = p.gait.phases[0].contacts.first().map(|f| f.0);
    let swing_amp = 0.05_f64.max(swing_amplitude(p));
    let lateral = |f: usize| feet_n[f].y - first.map_or(0.0, |s| feet_n[s].y);
    let mut t0 = 0.0;
    let mut q_prev = q_n.clone();
    for (pi, ph) in p.gait.phases.iter().enumerate() {
        let d = durations[pi];
        if let DurLayout::Var(i) = nlp.phases[pi].dur {
            x[i] = d;
        }
        let nodes = ph.nodes;
        let mesh = &nlp.phases[pi].mesh;
        let mut qs = Vec::with_capacity(nodes);
        for &at in mesh {
            let t = t0 + d * at;
            let sigma = if total > 0.0 { t / total } else { 0.0 };
            // Foot targets.
            let mut targets = Vec::new();
            for f in 0..r.feet.len() {
                let stance_start = p.gait.phases[0].contacts.iter().any(|c| c.0 == f);
                let y = lateral(f);
                let (px, pz) = if stance_start {
                    (0.0, 0.0)
                } else {
                    let s = swing_fraction(p, &durations, f, t);
                    (
                        -step + 2.0 * step * s,
                        swing_amp * (std::f64::consts::PI * s).sin(),
                    )
                };
                targets.push(Vector3::new(px, y, pz));
            }
            let mid_y = targets.iter().map(|t| t.y).sum::<f64>() / targets.len().max(1) as f64;
            let base = Vector3::new(-0.5 * step + step * sigma, mid_y, height);
            let q = leg_ik(nlp, &q_prev, &base, &targets);
            q_prev = q.clone();
            qs.push(q);
        }
        // Velocities and accelerations by differences, torques by the
        // least-squares split of the inverse dynamics.
        let diff = |xs: &[DVector<f64>], k: usize| -> Option<DVector<f64>> {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(nodes - 1));
            let span = (mesh[b] - mesh[a]) * d;
            (span > 0.0).then(|| (&xs[b] - &xs[a]) / span)
        };
        let vs: Vec<DVector<f64>> = (0..nodes)
            .map(|k| {
                let mut v = DVector::zeros(nv);
                if let Some(dq) = diff(&qs, k) {
                    if r.floating {
                        for i in 0..3 {
                            v[i] = dq[i];
                        }
                        for i in 6..nv {
                            v[i] = dq[i + 1];
                        }
                    } else {
                        v.copy_from(&dq);
                    }
                }
                v
            })
            .collect();
        let contacts = &nlp.phases[pi].contacts;
        let lifts: Vec<bool> = contacts
            .iter()
            .map(|&f| {
                p.gait.events.iter().any(|e| {
                    e.after.0 == pi
                        && matches!(e.kind, ir::EventKind::Liftoff { foot, .. } if foot.0 == f)
                })
            })
            .collect();
        let lands: Vec<bool> = contacts
            .iter()
            .map(|&f| {
                pi > 0 && p.gait.events.iter().any(|e| {
                    e.after.0 + 1 == pi
                        && matches!(e.kind, ir::EventKind::Touchdown { foot, .. } if foot.0 == f)
                })
            })
            .collect();
        for k in 0..nodes {
            let acc = diff(&vs, k).unwrap_or_else(|| DVector::zeros(nv));
            let sigma = mesh[k];
            // Static weight split: a foot about to lift off unloads
            // linearly over the phase, one that has just landed loads.
            let mut share: Vec<f64> = lifts
                .iter()
                .zip(&lands)
                .map(|(&l, &t)| (if l { 1.0 - sigma } else { 1.0 }) * (if t { sigma } else { 1.0 }))
                .collect();
            let sum: f64 = share.iter().sum();
            if sum > 0.0 {
                share.iter_mut().for_each(|a| *a /= sum);
            }
            let tau = split_torques(nlp, &qs[k], &vs[k], &acc, contacts, &share);
            set_node(nlp, &mut x, pi, k, qs[k].as_slice(), vs[k].as_slice(), &tau);
        }
        t0 += d;
    }
    finish(nlp, x);
}

/// Fills `nlp.x0` from a previous solution: node states where the grids
/// match in phase names, otherwise by Hermite resampling at the new node
/// times.
pub fn from_solution(nlp: &mut GaitNlp, prev: &SolvedGait) {
    let mut x = nlp.x0.clone();
    let nq = nlp.robot.nq;
    let nv = nlp.robot.nv;
    let mut t0 = 0.0;
    for pi in 0..nlp.phases.len() {
        let prev_phase = prev.phases.get(pi);
        let d = prev_phase.map_or(nlp.duration(pi, &x), |ph| ph.t_end() - ph.t_start());
        if let DurLayout::Var(i) = nlp.phases[pi].dur {
            x[i] = d;
        }
        let nodes = nlp.phases[pi].nodes;
        for k in 0..nodes {
            let t = t0 + d * nlp.phases[pi].mesh[k];
            let sample = if k == 0 {
                prev_phase
                    .and_then(|ph| ph.nodes.first())
                    .map(|n| (n.q.clone(), n.v.clone(), n.tau.clone()))
            } else if k + 1 == nodes {
                prev_phase
                    .and_then(|ph| ph.nodes.last())
                    .map(|n| (n.q.clone(), n.v.clone(), n.tau.clone()))
            } else {
                prev.sample(t).map(|s| (s.q, s.v, s.tau))
            };
            if let Some((q, v, tau)) = sample
                && q.len() == nq
                && v.len() == nv
                && tau.len() == nlp.robot.nu()
            {
                set_node(nlp, &mut x, pi, k, &q, &v, &tau);
            }
        }
        t0 += d;
    }
    finish(nlp, x);
}

/// Writes `[q; v; τ]` into node `k` of phase `pi` of `x`.
fn set_node(nlp: &GaitNlp, x: &mut [f64], pi: usize, k: usize, q: &[f64], v: &[f64], tau: &[f64]) {
    let s0 = nlp.node_start(pi, k);
    let (nq, nv) = (q.len(), v.len());
    x[s0..s0 + nq].copy_from_slice(q);
    x[s0 + nq..s0 + nq + nv].copy_from_slice(v);
    x[s0 + nq + nv..s0 + nq + nv + tau.len()].copy_from_slice(tau);
}

/// Makes `x` (clamped to the bounds) the initial point of `nlp`, with the
/// node dynamics and the foot placements that follow from it.
fn finish(nlp: &mut GaitNlp, mut x: Vec<f64>) {
    clamp(nlp, &mut x);
    nlp.x0 = x;
    nlp.fill_node_dynamics();
    nlp.place_feet_at_nodes();
}

fn clamp(nlp: &GaitNlp, x: &mut [f64]) {
    let (lo, hi) = nlp.bounds();
    for (j, v) in x.iter_mut().enumerate() {
        *v = v.max(lo[j]).min(hi[j]);
    }
}

/// Largest amplitude of the swing-height profiles (sampled over each
/// phase's nominal duration), for the nominal swing path.
fn swing_amplitude(p: &ir::Problem) -> f64 {
    let durs = p.gait.nominal_durations();
    let mut amp: f64 = 0.0;
    for c in &p.constraints {
        if let ir::ConstraintKind::SwingHeight(crate::constraint::swing_height::SwingHeight {
            profile,
            ..
        }) = &c.kind
        {
            for ph in &c.phases {
                let d = durs[ph.0];
                for i in 0..=20 {
                    amp = amp.max(profile.eval(d * i as f64 / 20.0, &durs));
                }
            }
        }
    }
    1.5 * amp
}

/// Fraction of foot `f`'s swing completed at time `t` (0 before it lifts,
/// 1 after it lands), from the phases in which it is not in contact.
fn swing_fraction(p: &ir::Problem, durations: &[f64], f: usize, t: f64) -> f64 {
    let mut start = None;
    let mut end = None;
    let mut t0 = 0.0;
    for (pi, ph) in p.gait.phases.iter().enumerate() {
        let off = !ph.contacts.iter().any(|c| c.0 == f);
        if off && start.is_none() {
            start = Some(t0);
        }
        if off {
            end = Some(t0 + durations[pi]);
        }
        t0 += durations[pi];
    }
    match (start, end) {
        (Some(a), Some(b)) if b > a => ((t - a) / (b - a)).clamp(0.0, 1.0),
        _ => 0.0,
    }
}

fn base_position(r: &crate::lower::RobotModel, q: &DVector<f64>) -> Vector3<f64> {
    if r.floating {
        Vector3::new(q[0], q[1], q[2])
    } else if r.planar {
        Vector3::new(q[0], 0.0, q[1])
    } else {
        Vector3::zeros()
    }
}

fn set_base(r: &crate::lower::RobotModel, q: &mut DVector<f64>, base: &Vector3<f64>) {
    if r.floating {
        q[0] = base.x;
        q[1] = base.y;
        q[2] = base.z;
        q[3] = 0.0;
        q[4] = 0.0;
        q[5] = 0.0;
        q[6] = 1.0;
    } else if r.planar {
        q[0] = base.x;
        q[1] = base.z;
        q[2] = 0.0;
    }
}

/// Damped least-squares IK of the actuated joints for the foot targets
/// with the base pose given (see the module docs).
fn leg_ik(
    nlp: &GaitNlp,
    q_start: &DVector<f64>,
    base: &Vector3<f64>,
    targets: &[Vector3<f64>],
) -> DVector<f64> {
    let r = &nlp.robot;
    let (lo, hi) = nlp.bounds();
    let s0 = nlp.node_start(0, 0);
    let mut q = q_start.clone();
    set_base(r, &mut q, base);
    let residual = |q: &DVector<Dual64>, data: &mut Data<Dual64>| -> Vec<Dual64> {
        r.kinematics(data, q);
        let mut res = Vec::new();
        for (f, t) in targets.iter().enumerate() {
            let (p, rot) = r.foot_pose(data, f);
            if r.planar {
                res.push(p[0] - t.x);
                res.push(p[2] - t.z);
            } else {
                for i in 0..3 {
                    res.push(p[i] - t[i]);
                }
            }
            if r.feet[f].sole.is_some() {
                res.push(rot[(2, 0)]);
                if !r.planar {
                    res.push(rot[(2, 1)]);
                    res.push(rot[(1, 0)]);
                }
            }
        }
        res
    };
    let mut data = Data::<Dual64>::new(&r.model);
    let nu = r.nu();
    for _ in 0..40 {
        let mut qd: DVector<Dual64> = q.map(Dual64::from_re);
        let mut jac: Option<DMatrix<f64>> = None;
        let mut res0 = Vec::new();
        for a in 0..nu {
            qd[r.act_q[a]].eps = 1.0;
            let res = residual(&qd, &mut data);
            qd[r.act_q[a]].eps = 0.0;
            let jm = jac.get_or_insert_with(|| DMatrix::zeros(res.len(), nu));
            for (i, v) in res.iter().enumerate() {
                jm[(i, a)] = v.eps;
            }
            res0 = res.iter().map(|v| v.re).collect();
        }
        let Some(jm) = jac else { break };
        let rv = DVector::from_vec(res0);
        if rv.amax() < 1e-10 {
            break;
        }
        let jt = jm.transpose();
        let mut a = &jt * &jm;
        for i in 0..nu {
            a[(i, i)] += 1e-6 + 1e-3 * a[(i, i)];
        }
        let Some(ch) = a.cholesky() else { break };
        let dq = ch.solve(&(&jt * -&rv));
        for k in 0..nu {
            let iq = r.act_q[k];
            let v = (q[iq] + dq[k].clamp(-0.5, 0.5))
                .max(lo[s0 + iq])
                .min(hi[s0 + iq]);
            q[iq] = v;
        }
    }
    q
}

/// Torques of a weighted least-squares split of the contact dynamics:
/// `z = [a; τ; f]` minimising `‖a − a_d‖² + ‖τ/10‖² + ‖(f − f_d)/10‖²`
/// subject to `M(q) a + h(q, v) = Sᵀ τ + J_cᵀ f` and `J_c a + J̇_c v = 0`,
/// with `a_d` the differenced acceleration and `f_d` the fraction
/// `share[i]` of the weight on foot `i` of `contacts` (vertical force only).
/// Because `(a, f)` satisfy the contact dynamics exactly, the lowered
/// dynamics reproduces them from `(q, v, τ)`.
fn split_torques(
    nlp: &GaitNlp,
    q: &DVector<f64>,
    v: &DVector<f64>,
    acc: &DVector<f64>,
    contacts: &[usize],
    share: &[f64],
) -> Vec<f64> {
    let r = &nlp.robot;
    let (nu, nv) = (r.nu(), r.nv);
    let mut data = Data::<f64>::new(&r.model);
    let cs: Vec<_> = contacts.iter().map(|&f| r.feet[f].contact).collect();
    let (jc, gamma) = humanoid_dynamics::contact::contact_jacobian(&r.model, &mut data, q, v, &cs);
    humanoid_dynamics::crba::crba(&r.model, &mut data, q);
    let mass = data.mass_matrix.clone();
    let h = humanoid_dynamics::rnea::nonlinear_effects(&r.model, &mut data, q, v).clone();
    let nc = jc.nrows();
    let weight = r.model.total_mass * 9.81;
    let nz = nv + nu + nc;
    let mut z_d = DVector::zeros(nz);
    z_d.rows_mut(0, nv).copy_from(acc);
    let mut row = 0;
    for (slot, &f) in contacts.iter().enumerate() {
        for &i in &r.feet[f].rows {
            if i == 2 {
                z_d[nv + nu + row] = share.get(slot).copied().unwrap_or(0.0) * weight;
            }
            row += 1;
        }
    }
    let mut w = DVector::from_element(nz, 1.0);
    w.rows_mut(nv, nu + nc).fill(0.01);
    // KKT of the equality-constrained least squares.
    let ne = nv + nc;
    let mut k = DMatrix::zeros(nz + ne, nz + ne);
    let mut rhs = DVector::zeros(nz + ne);
    for i in 0..nz {
        k[(i, i)] = w[i];
        rhs[i] = w[i] * z_d[i];
    }
    let mut c = DMatrix::zeros(ne, nz);
    c.view_mut((0, 0), (nv, nv)).copy_from(&mass);
    for (a, &iv) in r.act_v.iter().enumerate() {
        c[(iv, nv + a)] = -1.0;
    }
    c.view_mut((0, nv + nu), (nv, nc))
        .copy_from(&(-jc.transpose()));
    c.view_mut((nv, 0), (nc, nv)).copy_from(&jc);
    k.view_mut((nz, 0), (ne, nz)).copy_from(&c);
    k.view_mut((0, nz), (nz, ne)).copy_from(&c.transpose());
    rhs.rows_mut(nz, nv).copy_from(&(-h));
    rhs.rows_mut(nz + nv, nc).copy_from(&(-gamma));
    match k.lu().solve(&rhs) {
        Some(sol) => (0..nu).map(|a| sol[nv + a]).collect(),
        None => vec![0.0; nu],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// tud17's spec with every `(from, to)` of `edits` applied, checked.
    fn tud17_with(edits: &[(&str, &str)]) -> ir::Problem {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../specs/tud17_half_stride.gait");
        let mut text = std::fs::read_to_string(&path).expect("spec");
        for (from, to) in edits {
            assert!(text.contains(from), "{from}");
            text = text.replace(from, to);
        }
        crate::check::check_source(&path, text)
            .ir
            .expect("edited spec checks")
    }

    #[test]
    fn shares_of_the_period_are_durations_in_seconds() {
        // SLS 80..85 % and DLS 15..20 % of a 2 s period: 1.65 s and 0.35 s.
        let p = tud17_with(&[
            ("period 1 s", "period 2 s"),
            (
                "2 cm * sin(pi * t / T_sls) * sin(pi * t / T_sls)",
                "10 cm * t / 1 s",
            ),
        ]);
        let d = p.gait.nominal_durations();
        assert!(
            (d[0] - 1.65).abs() < 1e-12 && (d[1] - 0.35).abs() < 1e-12,
            "{d:?}"
        );
        // A profile rising at 10 cm/s peaks at the end of the 1.65 s SLS
        // (16.5 cm); the nominal path takes 1.5 times that: the share is a
        // share of the 2 s period, not 0.825 s.
        assert!(
            (swing_amplitude(&p) - 1.5 * 0.165).abs() < 1e-9,
            "{}",
            swing_amplitude(&p)
        );
    }
}
