//! Analytic derivatives of inverse dynamics (RNEA) and of forward dynamics
//! (ABA) with respect to `q`, `v` and `τ`, in the spirit of Carpentier and
//! Mansard (RSS 2018), derived in world coordinates.
//!
//! Everything below is expressed in world coordinates at the world origin.
//! Body `k` has twist `v_k`, spatial acceleration `a_k` (with the gravity
//! offset `a_0 = −g`), inertia `I_k`, momentum `h_k = I_k v_k` and force
//! `f_k = I_k a_k + v_k ×* h_k`; `F_j = Σ_{k ⪰ j} f_k` and `τ_j = S_j^T F_j`.
//!
//! *Configuration.* Moving coordinate `i` (world axis `u = S_i`, a column of
//! the joint's motion subspace; for a free joint the tangent direction of
//! `q ⊕ δ`) rigidly turns the subtree of `i` about `u`: for `k ⪰ i`
//! `δS_k = u × S_k`, `δI_k = u ×* I_k − I_k u ×`, and, with `λ = λ(i)`,
//! `δv_k = u × (v_k − v_λ)`,
//! `δa_k = u × (a_k − a_λ) − (u × v_λ) × (v_k − v_λ)`.
//! Splitting off the covariant part (`δX = u × X`, which leaves `S^T F`
//! unchanged because `(u × s)·F + s·(u ×* F) = 0`) leaves
//! `Σ_{k ⪰ j} δf_k = u ×* F_j − I^C_j α_i − B^C_j c_i` for every `j ⪰ i`, with
//! `c_i = u × v_λ`, `α_i = u × a_λ − c_i × v_λ`, composite inertia
//! `I^C_j = Σ_{k⪰j} I_k` and composite
//! `B^C_j = Σ_{k⪰j} B_k`, `B_k c = I_k (c × v_k) + c ×* h_k + v_k ×* I_k c`.
//! Hence
//! - `∂τ_j/∂q_i = −S_j^T (I^C_j α_i + B^C_j c_i)` for `j ⪰ i`,
//! - `∂τ_j/∂q_i = S_j^T (u ×* F_i − I^C_i α_i − B^C_i c_i)` for `j ≺ i`.
//!
//! *Velocity.* `∂v_k/∂v_i = u` and `∂a_k/∂v_i = β_i + u × v_k` for
//! `k ⪰ i`, `β_i = (v_i + v_λ) × u`, so `Σ_{k⪰j} ∂f_k/∂v_i = I^C β_i + B^C u`
//! taken at `max(i, j)` (the deeper of the two), and
//! `∂τ_j/∂v_i = S_j^T (I^C β_i + B^C u)`.
//!
//! *Acceleration.* `∂τ/∂v̇ = M(q)`.
//!
//! *Forward dynamics.* From `τ = RNEA(q, v, ABA(q, v, τ))`:
//! `∂q̈/∂q = −M^{-1} ∂τ/∂q`, `∂q̈/∂v = −M^{-1} ∂τ/∂v`, `∂q̈/∂τ = M^{-1}`,
//! with the RNEA derivatives taken at `v̇ = q̈`.
//!
//! Per coordinate pair the work is one or two 6-vector dot products
//! (`P_j = I^C_j S_j` and `Q_j = B^C_j^T S_j` are formed once per
//! coordinate), so the partials cost O(n²) small operations beside the
//! O(n) passes.

use nalgebra::{DMatrix, DVector, Matrix6, RealField, Vector6};

use crate::model::{BodyJoint, Data, Model};
use crate::spatial::{Force, Inertia, Motion, mm, skew};

/// Workspace and results of [`rnea_derivatives`] / [`aba_derivatives`].
#[derive(Debug, Clone)]
pub struct DerivativeData<T: RealField + Copy> {
    /// `∂τ/∂q` (nv × nv, q in the tangent space).
    pub dtau_dq: DMatrix<T>,
    /// `∂τ/∂v` (nv × nv).
    pub dtau_dv: DMatrix<T>,
    /// `∂q̈/∂q` (nv × nv) after [`aba_derivatives`].
    pub dqdd_dq: DMatrix<T>,
    /// `∂q̈/∂v` (nv × nv) after [`aba_derivatives`].
    pub dqdd_dv: DMatrix<T>,
    /// `∂q̈/∂τ = M^{-1}` (nv × nv) after [`aba_derivatives`].
    pub minv: DMatrix<T>,
    /// Per body: world twist.
    vw: Vec<Motion<T>>,
    /// Per body: world spatial acceleration (with `−g`).
    aw: Vec<Motion<T>>,
    /// Per body: composite inertia, world.
    ic: Vec<Inertia<T>>,
    /// Per body: composite `B^C`, world (6 × 6, `[linear; angular]`).
    bc: Vec<Matrix6<T>>,
    /// Per body: composite force `F`, world.
    fc: Vec<Force<T>>,
    /// Per coordinate: world axis `S`.
    s: Vec<Motion<T>>,
    /// Per coordinate: `P = I^C S`.
    p: Vec<Vector6<T>>,
    /// Per coordinate: `Q = B^C^T S`.
    q: Vec<Vector6<T>>,
    /// Cholesky factor scratch (nv × nv).
    chol: DMatrix<T>,
    /// Subtree end (exclusive) per body, bodies being in depth-first order.
    subtree_end: Vec<usize>,
}

impl<T: RealField + Copy> DerivativeData<T> {
    /// Allocates the workspace for `model`.
    pub fn new(model: &Model) -> Self {
        let (nb, nv) = (model.bodies.len(), model.nv);
        let mut subtree_end: Vec<usize> = (1..=nb).collect();
        for b in (0..nb).rev() {
            if let Some(p) = model.bodies[b].parent {
                subtree_end[p.0] = subtree_end[p.0].max(subtree_end[b]);
            }
        }
        let z = DMatrix::zeros(nv, nv);
        Self {
            dtau_dq: z.clone(),
            dtau_dv: z.clone(),
            dqdd_dq: z.clone(),
            dqdd_dv: z.clone(),
            minv: z.clone(),
            vw: vec![Motion::zero(); nb],
            aw: vec![Motion::zero(); nb],
            ic: vec![Inertia::zero(); nb],
            bc: vec![Matrix6::zeros(); nb],
            fc: vec![Force::zero(); nb],
            s: vec![Motion::zero(); nv],
            p: vec![Vector6::zeros(); nv],
            q: vec![Vector6::zeros(); nv],
            chol: z,
            subtree_end,
        }
    }
}

/// `m x` for 6 × 6, written out so that it inlines.
#[inline(always)]
fn m6v<T: RealField + Copy>(m: &Matrix6<T>, x: &Vector6<T>) -> Vector6<T> {
    let mut out = Vector6::zeros();
    for c in 0..6 {
        for r in 0..6 {
            out[r] += m[(r, c)] * x[c];
        }
    }
    out
}

/// `m^T x` for 6 × 6, written out so that it inlines.
#[inline(always)]
fn m6tv<T: RealField + Copy>(m: &Matrix6<T>, x: &Vector6<T>) -> Vector6<T> {
    let mut out = Vector6::zeros();
    for c in 0..6 {
        let mut acc = T::zero();
        for r in 0..6 {
            acc += m[(r, c)] * x[r];
        }
        out[c] = acc;
    }
    out
}

/// World axis of coordinate `c` of body `b`'s joint.
fn world_axis<T: RealField + Copy>(
    data: &Data<T>,
    joint: &BodyJoint,
    b: usize,
    c: usize,
) -> Motion<T> {
    let local = match joint {
        BodyJoint::Revolute(_) => Motion {
            lin: nalgebra::Vector3::zeros(),
            ang: data.axis[b],
        },
        BodyJoint::Prismatic(_) => Motion {
            lin: data.axis[b],
            ang: nalgebra::Vector3::zeros(),
        },
        _ => {
            let mut e = Vector6::zeros();
            e[c] = T::one();
            Motion::from_vector(&e)
        }
    };
    data.x_world[b].act_motion(&local)
}

/// Partial derivatives of `τ = RNEA(q, v, a)` (all nv) with respect to `q`
/// (tangent space) and `v`, in `dd.dtau_dq` and `dd.dtau_dv`; `τ` itself is
/// left in `data.tau`. (`∂τ/∂a` is the mass matrix, see [`crate::crba`].)
pub fn rnea_derivatives<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    dd: &mut DerivativeData<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    a: &DVector<T>,
) {
    crate::rnea::rnea(model, data, q, v, a);
    let nb = model.bodies.len();
    // World quantities per body; data.f holds the composite forces.
    for i in 0..nb {
        let x = data.x_world[i];
        let vw = x.act_motion(&data.v[i]);
        let iw = x.act_inertia(&data.inertia[i]);
        let h = iw.apply(&vw);
        // B = crf(v) I − I crm(v) + H̄(h), with crf(v) = −crm(v)^T, so
        // B = −X − X^T + H̄(h) for X = I crm(v), formed blockwise:
        // I = [[m 1, −[c]×], [[c]×, I_O]] (c = first moment),
        // crm(v) = [[W, L], [0, W]], W = [ω]×, L = [v_lin]×.
        let w = skew(&vw.ang);
        let l = skew(&vw.lin);
        let sc = skew(&iw.h);
        let x00 = w * iw.mass;
        let x01 = l * iw.mass - mm(&sc, &w);
        let x10 = mm(&sc, &w);
        let x11 = mm(&sc, &l) + mm(&iw.i_o, &w);
        let hl = skew(&h.lin);
        let ha = skew(&h.ang);
        let mut b = Matrix6::zeros();
        b.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(-x00 - x00.transpose()));
        b.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-x01 - x10.transpose() - hl));
        b.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(-x10 - x01.transpose() - hl));
        b.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-x11 - x11.transpose() - ha));
        dd.vw[i] = vw;
        dd.aw[i] = x.act_motion(&data.a[i]);
        dd.ic[i] = iw;
        dd.bc[i] = b;
        dd.fc[i] = x.act_force(&data.f[i]);
    }
    for i in (0..nb).rev() {
        if let Some(p) = model.bodies[i].parent {
            let (ic, bc) = (dd.ic[i], dd.bc[i]);
            dd.ic[p.0] += ic;
            dd.bc[p.0] += bc;
        }
    }
    for (i, body) in model.bodies.iter().enumerate() {
        for c in 0..body.joint.nv() {
            let k = body.v_index + c;
            let s = world_axis(data, &body.joint, i, c);
            dd.s[k] = s;
            dd.p[k] = dd.ic[i].apply(&s).to_vector();
            dd.q[k] = m6tv(&dd.bc[i], &s.to_vector());
        }
    }
    let a0 = Motion {
        lin: -data.gravity,
        ang: nalgebra::Vector3::zeros(),
    };
    for (i, body) in model.bodies.iter().enumerate() {
        let (v_par, a_par) = match body.parent {
            Some(p) => (dd.vw[p.0], dd.aw[p.0]),
            None => (Motion::zero(), a0),
        };
        let end = dd.subtree_end[i];
        let first_v = body.v_index;
        let last_v = model.bodies[end - 1].v_index + model.bodies[end - 1].joint.nv();
        for c in 0..body.joint.nv() {
            let col = body.v_index + c;
            let u = dd.s[col];
            let cv = u.cross_motion(&v_par);
            let alpha = u.cross_motion(&a_par) - cv.cross_motion(&v_par);
            let beta = (dd.vw[i] + v_par).cross_motion(&u);
            let (alpha6, cv6, beta6, u6) = (
                alpha.to_vector(),
                cv.to_vector(),
                beta.to_vector(),
                u.to_vector(),
            );
            // Rows of the subtree (j ⪰ i), contiguous in depth-first order.
            for row in first_v..last_v {
                let (p, qv) = (&dd.p[row], &dd.q[row]);
                dd.dtau_dq[(row, col)] = -(p.dot(&alpha6) + qv.dot(&cv6));
                dd.dtau_dv[(row, col)] = p.dot(&beta6) + qv.dot(&u6);
            }
            // Rows of strict ancestors (j ≺ i).
            let ic = &dd.ic[i];
            let g = u.cross_force(&dd.fc[i]).to_vector()
                - ic.apply(&alpha).to_vector()
                - m6v(&dd.bc[i], &cv6);
            let hh = ic.apply(&beta).to_vector() + m6v(&dd.bc[i], &u6);
            let mut anc = body.parent;
            while let Some(j) = anc {
                let bj = &model.bodies[j.0];
                for cj in 0..bj.joint.nv() {
                    let row = bj.v_index + cj;
                    let sj = dd.s[row].to_vector();
                    dd.dtau_dq[(row, col)] = sj.dot(&g);
                    dd.dtau_dv[(row, col)] = sj.dot(&hh);
                }
                anc = bj.parent;
            }
        }
    }
}

/// Partial derivatives of `q̈ = ABA(q, v, τ)` (all nv × nv): `dd.dqdd_dq`
/// (q in the tangent space), `dd.dqdd_dv` and `dd.minv = ∂q̈/∂τ`; `q̈` is
/// left in `data.qdd` and `M(q)` in `data.mass_matrix`. Returns `false`
/// (and leaves the outputs unspecified) when `M(q)` is not positive
/// definite.
pub fn aba_derivatives<T: RealField + Copy>(
    model: &Model,
    data: &mut Data<T>,
    dd: &mut DerivativeData<T>,
    q: &DVector<T>,
    v: &DVector<T>,
    tau: &DVector<T>,
) -> bool {
    crate::aba::aba(model, data, q, v, tau);
    let qdd = std::mem::replace(&mut data.qdd, DVector::zeros(0));
    rnea_derivatives(model, data, dd, q, v, &qdd);
    data.qdd = qdd;
    crate::crba::crba(model, data, q);
    if !cholesky_inverse(&data.mass_matrix, &mut dd.chol, &mut dd.minv) {
        return false;
    }
    dd.minv.mul_to(&dd.dtau_dq, &mut dd.dqdd_dq);
    dd.dqdd_dq.neg_mut();
    dd.minv.mul_to(&dd.dtau_dv, &mut dd.dqdd_dv);
    dd.dqdd_dv.neg_mut();
    true
}

/// `inv = m^{-1}` for symmetric positive definite `m` through the lower
/// Cholesky factor in `l` (both preallocated n × n). False if not SPD.
fn cholesky_inverse<T: RealField + Copy>(
    m: &DMatrix<T>,
    l: &mut DMatrix<T>,
    inv: &mut DMatrix<T>,
) -> bool {
    let n = m.nrows();
    l.copy_from(m);
    for j in 0..n {
        let mut d = l[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if d <= T::zero() {
            return false;
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = l[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    // inv = L^{-T} L^{-1}: first W = L^{-1} (lower), then inv = W^T W.
    inv.fill(T::zero());
    for c in 0..n {
        inv[(c, c)] = T::one() / l[(c, c)];
        for i in (c + 1)..n {
            let mut s = T::zero();
            for k in c..i {
                s -= l[(i, k)] * inv[(k, c)];
            }
            inv[(i, c)] = s / l[(i, i)];
        }
    }
    // inv currently holds W (lower); form W^T W in place column by column
    // using the upper triangle as output (W^T W is symmetric).
    for c in 0..n {
        for r in 0..=c {
            let mut s = T::zero();
            for k in c..n {
                s += inv[(k, r)] * inv[(k, c)];
            }
            // (r, c) with r <= c lies in the strict upper part or diagonal;
            // the diagonal is still needed by later columns, so park it in l.
            if r == c {
                l[(c, c)] = s;
            } else {
                inv[(r, c)] = s;
            }
        }
    }
    for c in 0..n {
        inv[(c, c)] = l[(c, c)];
        for r in (c + 1)..n {
            inv[(r, c)] = inv[(c, r)];
        }
    }
    true
}
