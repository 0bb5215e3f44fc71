//! Times the core algorithms on one random state.
//!
//! `cargo run --release -p humanoid-dynamics --example bench -- URDF [--fixed-base] [--contact LINK]...`
//! prints `fk_us`, `rnea_us`, `crba_us`, `aba_us` and `aba_derivatives_us`
//! (microseconds per call), one per line. The ABA derivatives are the full
//! Jacobian of `q̈ = ABA(q, v, τ)` with respect to q (tangent space), v and
//! τ, analytic ([`humanoid_dynamics::rnea_derivatives`]); for comparison
//! `aba_derivatives_ad_us` times the same Jacobian by forward-mode AD with
//! `num-dual` vector duals in chunks of `CHUNK` directions.
//! With `--contact LINK` (repeatable) it also times the contact-constrained
//! dynamics with those links' frames held flat (6 rows each) and its full
//! Jacobian, `constrained_derivatives_us` through the analytic RNEA
//! derivatives ([`humanoid_dynamics::contact_derivatives`]) and
//! `constrained_derivatives_ad_us` all-dual
//! ([`humanoid_dynamics::derivatives::contact_dynamics_derivatives`]).
//! With `--load-only` it prints the model's size and warnings and stops.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use humanoid_dynamics::contact::{Contact, ContactKind};
use humanoid_dynamics::contact_derivatives::{
    ConstrainedDerivativeData, constrained_dynamics_derivatives,
};
use humanoid_dynamics::derivatives::contact_dynamics_derivatives;
use humanoid_dynamics::rnea_derivatives::{DerivativeData, aba_derivatives};
use humanoid_dynamics::{Data, Model, ModelOptions, RootJoint, aba, crba, kinematics, rnea};
use nalgebra::{Const, DMatrix, DVector, U1, Vector3};
use num_dual::DualSVec64;
use rand::{Rng, SeedableRng};

const CHUNK: usize = 8;
type D = DualSVec64<CHUNK>;

/// Microseconds per call of `f`, measured over at least 0.3 s.
fn time<F: FnMut()>(mut f: F) -> f64 {
    for _ in 0..100 {
        f();
    }
    let mut n = 100usize;
    loop {
        let t = Instant::now();
        for _ in 0..n {
            f();
        }
        let dt = t.elapsed().as_secs_f64();
        if dt > 0.3 {
            return dt * 1e6 / n as f64;
        }
        n *= 2;
    }
}

/// Full ABA Jacobian by chunked forward-mode AD: `out` is nv × 3nv,
/// `[∂q̈/∂q | ∂q̈/∂v | ∂q̈/∂τ]` (q perturbed in the tangent space,
/// `q ⊕ δ`).
struct AbaDerivatives {
    data: Data<D>,
    q: DVector<D>,
    dq: DVector<D>,
    qd: DVector<D>,
    v: DVector<D>,
    tau: DVector<D>,
}

impl AbaDerivatives {
    fn new(model: &Model) -> Self {
        Self {
            data: Data::new(model),
            q: DVector::from_element(model.nq, D::from_re(0.0)),
            dq: DVector::from_element(model.nv, D::from_re(0.0)),
            qd: DVector::from_element(model.nq, D::from_re(0.0)),
            v: DVector::from_element(model.nv, D::from_re(0.0)),
            tau: DVector::from_element(model.nv, D::from_re(0.0)),
        }
    }

    fn run(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        v: &DVector<f64>,
        tau: &DVector<f64>,
        out: &mut DMatrix<f64>,
    ) {
        let nv = model.nv;
        for k in 0..model.nq {
            self.q[k] = D::from_re(q[k]);
        }
        let mut start = 0;
        while start < 3 * nv {
            for k in 0..nv {
                self.dq[k] = D::from_re(0.0);
                self.v[k] = D::from_re(v[k]);
                self.tau[k] = D::from_re(tau[k]);
            }
            let end = (start + CHUNK).min(3 * nv);
            for dir in start..end {
                let (block, k) = (dir / nv, dir % nv);
                let slot = dir - start;
                match block {
                    0 => self.dq[k] = self.dq[k].derivative(slot),
                    1 => self.v[k] = self.v[k].derivative(slot),
                    _ => self.tau[k] = self.tau[k].derivative(slot),
                }
            }
            model.integrate(&self.q, &self.dq, D::from_re(1.0), &mut self.qd);
            let qdd = aba::aba(model, &mut self.data, &self.qd, &self.v, &self.tau);
            for r in 0..nv {
                let e = qdd[r].eps.unwrap_generic(Const::<CHUNK>, U1);
                for dir in start..end {
                    out[(r, dir)] = e[dir - start];
                }
            }
            start = end;
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let contact_links: Vec<&String> = args
        .iter()
        .zip(args.iter().skip(1))
        .filter(|(a, _)| *a == "--contact")
        .map(|(_, l)| l)
        .collect();
    let Some(urdf) = args
        .iter()
        .enumerate()
        .find(|(i, a)| !a.starts_with("--") && (*i == 0 || args[i - 1] != "--contact"))
        .map(|(_, a)| a)
    else {
        eprintln!("usage: bench URDF [--fixed-base] [--contact LINK]...");
        std::process::exit(2);
    };
    let root = if args.iter().any(|a| a == "--fixed-base") {
        RootJoint::Fixed
    } else {
        RootJoint::Floating
    };
    let opts = ModelOptions {
        root,
        ..ModelOptions::default()
    };
    let model = match Model::from_urdf_file(Path::new(urdf), &opts) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    if args.iter().any(|a| a == "--load-only") {
        println!(
            "{urdf}: nq={} nv={} bodies={} links={} mass={:.3}",
            model.nq,
            model.nv,
            model.bodies.len(),
            model.links.len(),
            model.total_mass
        );
        for w in &model.warnings {
            println!("  warning: {w}");
        }
        return;
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut q = model.neutral::<f64>();
    for k in model.root_nq()..model.nq {
        q[k] = rng.random_range(-1.0..1.0);
    }
    if root == RootJoint::Floating {
        for k in 0..7 {
            q[k] = rng.random_range(-1.0..1.0);
        }
        model.normalize(&mut q);
    }
    let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
    let tau = DVector::from_fn(model.nv, |_, _| rng.random_range(-1.0..1.0));
    let mut data = Data::<f64>::new(&model);
    println!(
        "# {urdf} nq={} nv={} bodies={} links={}",
        model.nq,
        model.nv,
        model.bodies.len(),
        model.links.len()
    );

    let fk = time(|| kinematics::forward_kinematics(&model, &mut data, black_box(&q)));
    println!("fk_us {fk:.3}");
    let t = time(|| {
        black_box(rnea::rnea(&model, &mut data, black_box(&q), &v, &tau));
    });
    println!("rnea_us {t:.3}");
    let t = time(|| {
        black_box(crba::crba(&model, &mut data, black_box(&q)));
    });
    println!("crba_us {t:.3}");
    let t = time(|| {
        black_box(aba::aba(&model, &mut data, black_box(&q), &v, &tau));
    });
    println!("aba_us {t:.3}");
    let mut dd = DerivativeData::new(&model);
    let t = time(|| {
        black_box(aba_derivatives(
            &model,
            &mut data,
            &mut dd,
            black_box(&q),
            &v,
            &tau,
        ));
    });
    println!("aba_derivatives_us {t:.3}");
    let mut ad = AbaDerivatives::new(&model);
    let mut jac = DMatrix::zeros(model.nv, 3 * model.nv);
    let t = time(|| ad.run(&model, black_box(&q), &v, &tau, &mut jac));
    println!("aba_derivatives_ad_us {t:.3}");
    let diff = (jac.columns(0, model.nv) - &dd.dqdd_dq).amax()
        + (jac.columns(model.nv, model.nv) - &dd.dqdd_dv).amax()
        + (jac.columns(2 * model.nv, model.nv) - &dd.minv).amax();
    println!("# analytic vs AD max abs difference {diff:.3e}");

    if contact_links.is_empty() {
        return;
    }
    let mut contacts = Vec::new();
    for l in &contact_links {
        let Some(id) = model.link_id(l) else {
            eprintln!("no link `{l}` in {urdf}");
            std::process::exit(2);
        };
        contacts.push(Contact::new(id, Vector3::zeros(), ContactKind::Flat));
    }
    let mut buf = ConstrainedDerivativeData::new(&model, &contacts);
    let run = |buf: &mut ConstrainedDerivativeData| {
        constrained_dynamics_derivatives(&model, buf, black_box(&q), &v, &tau, &contacts)
    };
    let Ok(an) = run(&mut buf) else {
        eprintln!("the contact problem is singular at the sampled state");
        std::process::exit(2);
    };
    let t_an = time(|| {
        let _ = black_box(run(&mut buf));
    });
    let ad_run = || contact_dynamics_derivatives(&model, black_box(&q), &v, &tau, &contacts);
    let (acc, frc) = ad_run().expect("regular contacts");
    let t_ad = time(|| {
        let _ = black_box(ad_run());
    });
    println!(
        "# {} flat contacts ({} rows)",
        contacts.len(),
        an.forces.len()
    );
    println!("constrained_derivatives_us {t_an:.3}");
    println!("constrained_derivatives_ad_us {t_ad:.3}");
    println!("# AD / analytic {:.2}", t_ad / t_an);
    let ad = acc.jacobians().into_iter().chain(frc.jacobians());
    let diff = an
        .jacobians()
        .into_iter()
        .zip(ad)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    println!("# analytic vs AD max abs difference {diff:.3e}");
}
