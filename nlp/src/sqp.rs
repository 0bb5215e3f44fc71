//! Sequential quadratic programming with Clarabel QP subproblems.
//!
//! **Scaling.** At the start point `x₀` the objective and every constraint
//! row are scaled by gradient size (Wächter & Biegler 2006, §3.8):
//! `s_f = min(1, 100/‖∇f(x₀)‖∞)`, `sᵢ = min(1, 100/‖∇gᵢ(x₀)‖∞)` (at least
//! 1e-8), one common factor (the smallest) per cone block so that the cone
//! is preserved. The solver works on `f̃ = s_f f`, `g̃ᵢ = sᵢ gᵢ` (sides
//! scaled alike).
//! Before that, a variable whose start value (projected onto the bounds)
//! exceeds 100 in magnitude is scaled by it, `xⱼ = |x₀ⱼ| x̃ⱼ`
//! (`sqp/scaling.rs`): the whole solve (QP, convexification shifts, step
//! and termination tests) runs in `x̃`, and the solution is reported in
//! `x`. Without it a variable of scale 1e8 in an objective of scale 1
//! (HS054) has curvature below Clarabel's regularisation and a gradient
//! below the termination tolerance long before it is optimal.
//!
//! **Iteration.** At `xₖ` with multipliers `λₖ` (QP multipliers of the
//! last step), each iteration takes these units in turn; each file states
//! its rule and the reason for it.
//!
//! 1. The Hessian model (`sqp/model.rs`): the exact `∇²L̃(xₖ, λₖ)` or the
//!    partitioned SR1 model, made convex by an inertia shift `δI`
//!    (`sqp/hessian.rs`) and an augmented-Lagrangian term `μ J̃_Aᵀ J̃_A` on
//!    the estimated active set; or a damped BFGS model.
//! 2. The QP step (`sqp/step.rs`, the QPs in `sqp/qp.rs`): the plain QP,
//!    the elastic QP where that fails, diagonal shifts where Clarabel fails
//!    on both, with the penalty ρ of the ℓ1 merit steered on the step
//!    (`sqp/penalty.rs`).
//! 3. The termination tests at `xₖ` with the QP's multipliers
//!    (`sqp/termination.rs`).
//! 4. The non-monotone line search on the ℓ1 merit with one second-order
//!    correction (`sqp/line_search.rs`), then the quasi-Newton update of
//!    the model and the penalty's way back down.
//!
//! Every step is O(nnz): Jacobian and Hessian values are copied into
//! fixed-pattern CSC matrices, the LDLᵀ inertia tests reuse one symbolic
//! analysis, and Clarabel keeps its KKT set-up through `update_P/A/q/b`.

mod hessian;
mod line_search;
mod model;
mod penalty;
mod qp;
mod scaling;
mod step;
mod termination;

use std::cell::Cell;
use std::time::Instant;

use crate::problem::{
    BlockKind, KktResiduals, Nlp, Options, ProblemError, Solution, SolveStatus, Structure,
    worst_violation,
};
use line_search::History;
use model::Model;
use penalty::Penalty;
use qp::{QpResult, Rows};
use scaling::VarScaled;
use step::Qps;
use termination::{Termination, failure_status};

/// Solves `nlp` by SQP. `Err` only for an inconsistent declaration (see
/// [`ProblemError`]); how the solve ended is in [`Solution::status`].
pub fn solve(nlp: &dyn Nlp, options: &Options) -> Result<Solution, ProblemError> {
    let st = Structure::of(nlp)?;
    let mut x0 = vec![0.0; st.n];
    nlp.initial_point(&mut x0);
    for (j, v) in x0.iter_mut().enumerate() {
        *v = v.max(st.x_lower[j]).min(st.x_upper[j]);
    }
    let d = scaling::variable_scale(&x0);
    if d.iter().all(|&v| v == 1.0) {
        return Ok(Sqp::new(nlp, st, options).run());
    }
    let (scaled, st) = VarScaled::new(nlp, d, &st);
    let mut sqp = Sqp::new(&scaled, st, options);
    sqp.var_scale = Some(&scaled);
    Ok(sqp.run())
}

/// Wall time per part of a solve (seconds), reported on the log's
/// summary line.
#[derive(Default)]
struct Timing {
    /// Problem callbacks: objective, constraints, gradient, Jacobian,
    /// Hessian.
    eval: Cell<f64>,
    /// Hessian model: inertia correction and convexification, or the
    /// quasi-Newton values and updates (element gradients included).
    model: Cell<f64>,
    /// QP set-up (`update_*`) and Clarabel solves.
    qp: Cell<f64>,
}

impl Timing {
    fn add(c: &Cell<f64>, since: Instant) {
        c.set(c.get() + since.elapsed().as_secs_f64());
    }
}

/// Values at one point of the scaled problem.
#[derive(Clone)]
struct Point {
    x: Vec<f64>,
    f: f64,
    /// Scaled constraint values.
    g: Vec<f64>,
    /// ℓ1 and max violation of the scaled constraints.
    v: f64,
    vmax: f64,
}

struct Sqp<'a> {
    nlp: &'a dyn Nlp,
    st: Structure,
    opt: &'a Options,
    n: usize,
    m: usize,
    sf: f64,
    row_scale: Vec<f64>,
    rows: Rows,
    start: Instant,
    log: Option<crate::problem::LogSink>,
    timing: Timing,
    /// The variable scaling `x = D x̃` when `nlp` is the scaled problem
    /// (`None`: `D = I`); [`Sqp::finish`] reports in the original
    /// variables.
    var_scale: Option<&'a VarScaled<'a>>,
}

impl<'a> Sqp<'a> {
    fn new(nlp: &'a dyn Nlp, st: Structure, opt: &'a Options) -> Self {
        let (n, m) = (st.n, st.m);
        Self {
            nlp,
            n,
            m,
            st,
            opt,
            sf: 1.0,
            row_scale: vec![1.0; m],
            rows: Rows {
                eq: Vec::new(),
                sides: Vec::new(),
                cones: Vec::new(),
            },
            start: Instant::now(),
            log: opt.log.clone(),
            timing: Timing::default(),
            var_scale: None,
        }
    }

    fn say(&self, line: std::fmt::Arguments<'_>) {
        if let Some(sink) = &self.log
            && let Ok(mut w) = sink.lock()
        {
            let _ = writeln!(w, "{line}");
        }
    }

    /// Scaled rows from the blocks and the row scaling.
    fn build_rows(&mut self) {
        let mut rows = Rows {
            eq: Vec::new(),
            sides: Vec::new(),
            cones: Vec::new(),
        };
        for (b, block) in self.st.blocks.iter().enumerate() {
            let o = self.st.block_offsets[b];
            match &block.kind {
                BlockKind::Equality { rhs } => {
                    for (r, &v) in rhs.iter().enumerate() {
                        rows.eq.push((o + r, v * self.row_scale[o + r]));
                    }
                }
                BlockKind::Inequality { lower, upper } => {
                    for r in 0..lower.len() {
                        let s = self.row_scale[o + r];
                        let (l, u) = (lower[r], upper[r]);
                        if l == u {
                            rows.eq.push((o + r, l * s));
                            continue;
                        }
                        if l.is_finite() {
                            rows.sides.push((o + r, l * s, false));
                        }
                        if u.is_finite() {
                            rows.sides.push((o + r, u * s, true));
                        }
                    }
                }
                BlockKind::SecondOrderCone { dim } => {
                    if *dim == 1 {
                        rows.sides.push((o, 0.0, false));
                    } else {
                        rows.cones.push((o, *dim));
                    }
                }
            }
        }
        self.rows = rows;
    }

    /// Evaluates objective and scaled constraints at `x`.
    fn point(&self, x: Vec<f64>) -> Point {
        let t = Instant::now();
        let f = self.nlp.objective(&x) * self.sf;
        let mut g = vec![0.0; self.m];
        self.nlp.constraints(&x, &mut g);
        Timing::add(&self.timing.eval, t);
        for (gi, s) in g.iter_mut().zip(&self.row_scale) {
            *gi *= s;
        }
        let (v, vmax) = self.rows.violation(&g);
        Point { x, f, g, v, vmax }
    }

    /// Raw Jacobian values at `x`.
    fn jacobian(&self, x: &[f64], jv: &mut [f64]) {
        let t = Instant::now();
        self.nlp.jacobian_values(x, jv);
        Timing::add(&self.timing.eval, t);
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        let t = Instant::now();
        self.nlp.gradient(x, grad);
        Timing::add(&self.timing.eval, t);
        for v in grad.iter_mut() {
            *v *= self.sf;
        }
    }

    /// `∇f̃ + J̃ᵀλ̃` (without the bound part) for raw Jacobian values `jv`.
    fn lagrangian_gradient(&self, grad: &[f64], jv: &[f64], lambda: &[f64]) -> Vec<f64> {
        let mut r = grad.to_vec();
        for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
            r[j] += jv[k] * self.row_scale[i] * lambda[i];
        }
        r
    }

    /// `‖H d + q + J̃ᵀλ̃ + z̃‖∞` relative to its largest term: the
    /// stationarity residual of a QP solution.
    fn qp_residual(
        &self,
        hv: &[f64],
        pat: &[(usize, usize)],
        grad: &[f64],
        jv: &[f64],
        r: &QpResult,
    ) -> f64 {
        let res = self.lagrangian_gradient(grad, jv, &r.lambda);
        let mut scale = res.iter().chain(&r.z).fold(0.0f64, |a, v| a.max(v.abs()));
        let mut hd = vec![0.0; self.n];
        for (t, &(i, j)) in pat.iter().enumerate() {
            hd[i] += hv[t] * r.d[j];
            if i != j {
                hd[j] += hv[t] * r.d[i];
            }
        }
        scale = hd.iter().fold(scale, |a, v| a.max(v.abs()));
        let worst = res
            .iter()
            .zip(&r.z)
            .zip(&hd)
            .fold(0.0f64, |a, ((v, z), h)| a.max((v + z + h).abs()));
        worst / (1.0 + scale)
    }
    /// Constraint rows in the inertia test (equality and one-sided rows, no
    /// cone rows) and whether each is an equality.
    fn inertia_rows(&self) -> (Vec<usize>, Vec<bool>) {
        let mut rows: Vec<(usize, bool)> = self.rows.eq.iter().map(|e| (e.0, true)).collect();
        rows.extend(self.rows.sides.iter().map(|s| (s.0, false)));
        rows.sort_unstable();
        rows.dedup_by_key(|r| r.0);
        rows.into_iter().unzip()
    }

    /// ℓ1 and max violation of the linearised constraints `g̃ + J̃ d`.
    fn linearised_violation(&self, g: &[f64], jv: &[f64], d: &[f64]) -> (f64, f64) {
        let mut gl = g.to_vec();
        for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
            gl[i] += jv[k] * self.row_scale[i] * d[j];
        }
        self.rows.violation(&gl)
    }
    fn clamp(&self, x: &mut [f64]) {
        for (j, v) in x.iter_mut().enumerate() {
            *v = v.max(self.st.x_lower[j]).min(self.st.x_upper[j]);
        }
    }
    /// Gradient-based scaling of objective and rows at the start point
    /// `x0` (module doc, **Scaling**); `grad` and `jv` take the raw
    /// gradient and Jacobian values there.
    fn scale_at_start(&mut self, x0: &[f64], grad: &mut [f64], jv: &mut [f64]) {
        self.nlp.gradient(x0, grad);
        self.nlp.jacobian_values(x0, jv);
        let gmax = grad.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        self.sf = if gmax.is_finite() && gmax > 100.0 {
            100.0 / gmax
        } else {
            1.0
        };
        let mut rmax = vec![0.0f64; self.m];
        for (k, &(i, _)) in self.st.jacobian.iter().enumerate() {
            rmax[i] = rmax[i].max(jv[k].abs());
        }
        for (s, &r) in self.row_scale.iter_mut().zip(&rmax) {
            *s = if r.is_finite() && r > 100.0 {
                (100.0 / r).max(1e-8)
            } else {
                1.0
            };
        }
        for (b, block) in self.st.blocks.iter().enumerate() {
            if let BlockKind::SecondOrderCone { .. } = block.kind {
                let (o, e) = (self.st.block_offsets[b], self.st.block_offsets[b + 1]);
                let s = self.row_scale[o..e].iter().fold(1.0f64, |a, &v| a.min(v));
                self.row_scale[o..e].fill(s);
            }
        }
    }

    /// The log's problem line and the iteration table's header.
    fn say_header(&self, model: &Model, qps: &Qps) {
        let (n, m, nj) = (self.n, self.m, self.st.jacobian.len());
        let (pnz, anz) = qps.plain.nnz();
        self.say(format_args!(
            "humanoid-nlp SQP: n = {n}, m = {m}, nnz(J) = {nj}, nnz(H) = {}, QP nnz(P) = {pnz}, nnz(A) = {anz}, Hessian {}",
            self.st.hessian.len(),
            model.describe(self.st.elements.len())
        ));
        self.say(format_args!(
            "{:>5} {:>15} {:>10} {:>10} {:>9} {:>15} {:>5} {:>9} {:>8} {:>8} {:>8}",
            "iter",
            "objective",
            "primal",
            "dual",
            "step",
            "merit",
            "qpit",
            "time",
            "delta",
            "mu",
            "rho"
        ));
    }

    /// Gradient and raw Jacobian values at `x`, `None` if any is not
    /// finite.
    fn derivatives(&self, x: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        let mut grad = vec![0.0; self.n];
        let mut jv = vec![0.0; self.st.jacobian.len()];
        self.gradient(x, &mut grad);
        self.jacobian(x, &mut jv);
        if grad.iter().chain(&jv).any(|v| !v.is_finite()) {
            return None;
        }
        Some((grad, jv))
    }

    /// The SQP iteration (module doc, **Iteration**) from the problem's
    /// start point.
    fn run(mut self) -> Solution {
        let (n, m) = (self.n, self.m);
        let mut x0 = vec![0.0; n];
        self.nlp.initial_point(&mut x0);
        self.clamp(&mut x0);
        let mut grad = vec![0.0; n];
        let mut jv = vec![0.0; self.st.jacobian.len()];
        self.scale_at_start(&x0, &mut grad, &mut jv);
        self.build_rows();
        let mut model = Model::new(&self);
        let mut qps = Qps::new(&self, &model.hpat);
        self.say_header(&model, &qps);

        let p = self.point(x0);
        self.gradient(&p.x, &mut grad);
        self.jacobian(&p.x, &mut jv);
        let (lambda, zb) = (vec![0.0; m], vec![0.0; n]);
        let mut it = Iterate {
            p,
            grad,
            jv,
            lambda,
            zb,
        };
        let mut penalty = Penalty::new();
        let mut termination = Termination::default();
        let mut history = History::new();
        let mut status = SolveStatus::MaxIterations;
        let mut iterations = 0;
        let mut last_kkt = (f64::INFINITY, f64::INFINITY);
        let mut alpha = 0.0;
        let mut qp_iters = 0u32;

        if !it.p.f.is_finite() || !it.p.v.is_finite() || it.grad.iter().any(|v| !v.is_finite()) {
            status = SolveStatus::NumericalError;
            return self.finish(status, &it.p, &it.lambda, &it.zb, 0, last_kkt);
        }

        for k in 0..=self.opt.max_iterations {
            iterations = k;
            if let Some(limit) = self.opt.time_limit
                && self.start.elapsed().as_secs_f64() > limit
            {
                status = SolveStatus::TimeLimit;
                break;
            }
            if self.opt.interrupted() {
                status = SolveStatus::Interrupted;
                break;
            }
            // Hessian model, then the QP step with the penalty steered on it.
            let Some(mut delta) = model.values(&self, &it) else {
                status = SolveStatus::NumericalError;
                break;
            };
            let step = self.qp_step(&mut model, &mut qps, &it, &mut penalty, &mut delta);
            let Some(mut step) = step else {
                if it.lambda.iter().chain(&it.zb).any(|&v| v != 0.0) {
                    self.say(format_args!(
                        "      every QP failed: multipliers reset to zero"
                    ));
                    it.lambda.fill(0.0);
                    it.zb.fill(0.0);
                    model.mu = 0.0;
                    continue;
                }
                status = SolveStatus::NumericalError;
                break;
            };
            if let Some(q) = step.qp_iterations {
                qp_iters = q;
            }
            model.correct_multipliers(&self, &it, &mut step.r);

            // Termination at the current point with the QP multipliers.
            let kkt = self.kkt(&it.p, &it.grad, &it.jv, &step.r);
            last_kkt = (kkt.dual, kkt.comp);
            self.say(format_args!(
                "{:>5} {:>15.8e} {:>10.3e} {:>10.3e} {:>9.2e} {:>15.8e} {:>5} {:>9.3} {:>8.1e} {:>8.1e} {:>8.1e}",
                k,
                it.p.f / self.sf,
                kkt.unscaled,
                kkt.dual,
                alpha,
                penalty.merit(it.p.f, it.p.v),
                qp_iters,
                self.start.elapsed().as_secs_f64(),
                delta,
                model.mu,
                penalty.rho
            ));
            if let Some(stop) = termination.at_point(&self, &kkt, &it.p, step.v_inf, k) {
                status = it.stop(stop, step.r);
                break;
            }
            let test = self.armijo(&model, &it, &step.r, &penalty, &history);
            let stop = termination.at_step(&self, &kkt, &test, &step.r.d, &it.p, step.v_inf);
            if let Some(stop) = stop {
                status = it.stop(stop, step.r);
                break;
            }

            // Line search on the ℓ1 merit.
            let soc_qp = if step.from_plain {
                &mut qps.plain
            } else {
                &mut qps.elastic
            };
            let Some((newp, a)) = self.line_search(&it, &step.r, &test, soc_qp) else {
                status = failure_status(&self, &kkt, &it.p, step.v_inf);
                it.take_multipliers(step.r);
                break;
            };
            // The new iterate: model update, penalty, merit history.
            alpha = a;
            let Some((grad_new, jv_new)) = self.derivatives(&newp.x) else {
                status = SolveStatus::NumericalError;
                break;
            };
            model.update(&self, &it, &newp, &grad_new, &jv_new, &step.r.lambda);
            if newp.f < -1e30 {
                it.p = newp;
                status = SolveStatus::Unbounded;
                break;
            }
            penalty.relax(newp.vmax, &step.r.lambda, self.opt.constraint_tolerance);
            history.push(it.p.f, it.p.v);
            it = Iterate {
                p: newp,
                grad: grad_new,
                jv: jv_new,
                lambda: step.r.lambda,
                zb: step.r.z,
            };
        }
        self.finish(status, &it.p, &it.lambda, &it.zb, iterations, last_kkt)
    }

    fn finish(
        &self,
        status: SolveStatus,
        p: &Point,
        lambda: &[f64],
        z: &[f64],
        iterations: usize,
        kkt: (f64, f64),
    ) -> Solution {
        let g: Vec<f64> =
            p.g.iter()
                .zip(&self.row_scale)
                .map(|(g, s)| g / s)
                .collect();
        let lam: Vec<f64> = lambda
            .iter()
            .zip(&self.row_scale)
            .map(|(l, s)| l * s / self.sf)
            .collect();
        let zz: Vec<f64> = z.iter().map(|v| v / self.sf).collect();
        // Unscaled dual residual at the final point.
        let mut grad = vec![0.0; self.n];
        let mut jv = vec![0.0; self.st.jacobian.len()];
        self.nlp.gradient(&p.x, &mut grad);
        self.nlp.jacobian_values(&p.x, &mut jv);
        for (k, &(i, j)) in self.st.jacobian.iter().enumerate() {
            grad[j] += jv[k] * lam[i];
        }
        // In the original variables: x = D x̃, z = z̃/D, ∇ₓL = ∇ₓ̃L / D.
        let (x, zz, dual) = match self.var_scale {
            None => {
                let dual = grad
                    .iter()
                    .zip(&zz)
                    .fold(0.0f64, |a, (r, z)| a.max((r + z).abs()));
                (p.x.clone(), zz, dual)
            }
            Some(s) => {
                let d = s.scale();
                let dual = grad
                    .iter()
                    .zip(&zz)
                    .zip(d)
                    .fold(0.0f64, |a, ((r, z), d)| a.max(((r + z) / d).abs()));
                let zz = zz.iter().zip(d).map(|(z, d)| z / d).collect();
                (s.unscale(&p.x), zz, dual)
            }
        };
        let block_violations = self.st.block_violations(&g);
        let primal = worst_violation(&block_violations, self.st.bound_violation(&p.x));
        let solution = Solution {
            status,
            objective: p.f / self.sf,
            x,
            constraints: g,
            constraint_multipliers: lam,
            bound_multipliers: zz,
            iterations,
            kkt: KktResiduals {
                primal,
                dual,
                complementarity: kkt.1 * self.sf.recip(),
            },
            block_violations,
            solve_time: self.start.elapsed().as_secs_f64(),
        };
        let (e, h, q) = (
            self.timing.eval.get(),
            self.timing.model.get(),
            self.timing.qp.get(),
        );
        self.say(format_args!(
            "SQP: {} after {} iterations, objective {:.10e}, primal {:.2e}, dual {:.2e}, {:.3} s \
             (evaluations {e:.4} s, Hessian model {h:.4} s, QP {q:.4} s)",
            status, iterations, solution.objective, primal, dual, solution.solve_time
        ));
        solution
    }
}
/// The current iterate: the point, its derivatives and the multipliers
/// of the step that led to it.
struct Iterate {
    p: Point,
    /// Scaled objective gradient.
    grad: Vec<f64>,
    /// Raw Jacobian values.
    jv: Vec<f64>,
    /// Scaled constraint multipliers.
    lambda: Vec<f64>,
    /// Scaled bound multipliers.
    zb: Vec<f64>,
}

impl Iterate {
    /// The QP's multipliers in place of the iterate's.
    fn take_multipliers(&mut self, r: QpResult) {
        self.lambda = r.lambda;
        self.zb = r.z;
    }

    /// The status of `stop`, with the QP's multipliers `r` taken where it
    /// reports them.
    fn stop(&mut self, stop: termination::Stop, r: QpResult) -> SolveStatus {
        if stop.with_qp_multipliers {
            self.take_multipliers(r);
        }
        stop.status
    }
}

/// `dᵀ H d` for upper-triangle model values `hv` on pattern `pat`.
fn quad(hv: &[f64], pat: &[(usize, usize)], d: &[f64]) -> f64 {
    pat.iter()
        .zip(hv)
        .map(|(&(r, c), &h)| {
            if r == c {
                h * d[r] * d[c]
            } else {
                2.0 * h * d[r] * d[c]
            }
        })
        .sum()
}
