//! Poincaré-map multipliers of the closed loop: the eigenvalues of the
//! step-to-step map linearised at its periodic fixed point.
//!
//! # The map
//!
//! The section is the middle of a half stride: the phase variable of a
//! phase-tracked program ([`PhaseTracking`]) at its planned value at
//! `T/4`, with the stance foot on the ground. A point `z` of the section is
//! the state relative to the stance foot without its continuous
//! symmetries: for a planar root the torso pitch, the program's joint
//! angles, the pitch rate and the joint rates (`2 n + 2` coordinates);
//! for a floating root its roll and pitch (the heading left out), the
//! joint angles, the root's angular velocity in its own frame and the
//! joint rates (`2 n + 5`). The root's position puts the stance foot's
//! contact point at the origin (the forward position left out), and its
//! linear velocity keeps that point still.
//!
//! `P(z)` starts the simulator in the state `z` with the walker running at
//! once ([`Walker::start_running`]; the drives primed with the planned
//! rates, [`Simulator::prime_setpoint_rates`]), runs the closed loop
//! through the touchdown to the section of the next half stride (the
//! crossing interpolated linearly between two physics steps), reads the
//! state there relative to the new stance foot and relabels it through the
//! mirror map, so that it is again a state of the first half stride: joint
//! `i` takes `s_{m(i)} q_{m(i)}`, and a floating root's roll and its
//! angular velocity about x and z change sign (the reflection through the
//! sagittal x-z plane). A fall, a safe hold or no crossing within three
//! half periods leave `P` undefined.
//!
//! # Fixed point and multipliers
//!
//! [`fixed_point`] iterates the map from a start (the planned start of the
//! half stride), then takes Newton steps on `P(z) − z = 0` with the Jacobian
//! from central differences; the multipliers are the eigenvalues of that
//! Jacobian at the last point. The section itself gives one multiplier near
//! 0 (a perturbation along the flow only moves the crossing time). The
//! restarted loop forgets the walker's and the drives' state between the
//! section and the last board tick, so the figures are those of the
//! continuous-state map; the sampled-data loop differs from it by a few
//! control ticks' worth of phase.

use humanoid_dynamics::{LinkId, Model, RootJoint};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::Serialize;

use super::{SimOptions, Simulator};
use crate::hardware::Hardware;
use crate::kinematics::ModelKinematics;
use crate::program::{PhaseTracking, Program, Tracking};
use crate::walker::{Mode, SafetyConfig, Walker};

/// Settings of [`fixed_point`].
#[derive(Clone, Debug, PartialEq)]
pub struct FixedPointOptions {
    /// Plain iterations `z ← P(z)` before the Newton steps.
    pub iterations: usize,
    /// Largest number of Newton steps.
    pub newton_steps: usize,
    /// The fixed point is accepted when `max_i |P(z)_i − z_i| / scale_i`
    /// is below this.
    pub tolerance: f64,
}

impl Default for FixedPointOptions {
    fn default() -> Self {
        Self {
            iterations: 4,
            newton_steps: 4,
            tolerance: 0.5,
        }
    }
}

/// Why no multipliers could be found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PoincareError {
    /// The map is undefined at an iterate (the robot fell or held safe).
    #[error("the return map is undefined (a fall, a safe hold or no return) {0}")]
    Undefined(String),
    /// The program does not use phase tracking, or its root is fixed.
    #[error("{0}")]
    Unsupported(String),
    /// The Newton system was singular.
    #[error("singular Newton system at step {0}")]
    Singular(usize),
}

/// A fixed point of a return map and its multipliers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FixedPoint {
    /// The fixed point `z*`.
    pub point: Vec<f64>,
    /// `max_i |P(z*)_i − z*_i| / scale_i`.
    pub residual: f64,
    /// Newton steps taken.
    pub newton_steps: usize,
    /// The multipliers `(re, im)`, largest magnitude first.
    pub multipliers: Vec<(f64, f64)>,
}

impl FixedPoint {
    /// The largest multiplier magnitude.
    pub fn spectral_radius(&self) -> f64 {
        self.multipliers
            .iter()
            .map(|(re, im)| re.hypot(*im))
            .fold(0.0, f64::max)
    }
}

/// Multiples of the scale at which the Jacobian of [`fixed_point`] takes central differences.
pub const DIFFERENCE_STEPS: [f64; 4] = [0.5, 1.0, 2.0, 4.0];

/// The Jacobian of `map` at `z`: per coordinate `c`, the least-squares
/// slope through the central differences `P(z + h e_c) − P(z − h e_c)`
/// over `2 h` for `h` at [`DIFFERENCE_STEPS`] times `scale_c`. One step
/// would do for a smooth map; the sampled-data closed loop is smooth only
/// between control ticks (a touchdown seen one tick later shifts the
/// return a little), and the fit over several steps averages that jitter.
fn jacobian<F>(map: &mut F, z: &DVector<f64>, scale: &DVector<f64>) -> Result<DMatrix<f64>, String>
where
    F: FnMut(&DVector<f64>) -> Option<DVector<f64>>,
{
    let n = z.len();
    let mut j = DMatrix::zeros(n, n);
    for c in 0..n {
        let mut num = DVector::zeros(n);
        let mut den = 0.0;
        for f in DIFFERENCE_STEPS {
            let h = f * scale[c];
            let mut zp = z.clone();
            let mut zm = z.clone();
            zp[c] += h;
            zm[c] -= h;
            let (Some(p), Some(m)) = (map(&zp), map(&zm)) else {
                return Err(format!("at a perturbation of coordinate {c}"));
            };
            num += (p - m) * (2.0 * h);
            den += 4.0 * h * h;
        }
        j.set_column(c, &(num / den));
    }
    Ok(j)
}

/// Finds a fixed point of `map` from `start` and its multipliers (module
/// docs): `options.iterations` plain iterations, then Newton steps with
/// the central-difference Jacobian (steps `scale`, also the residual's
/// scale) until the residual is below `options.tolerance`.
pub fn fixed_point<F>(
    mut map: F,
    start: DVector<f64>,
    scale: &DVector<f64>,
    options: &FixedPointOptions,
) -> Result<FixedPoint, PoincareError>
where
    F: FnMut(&DVector<f64>) -> Option<DVector<f64>>,
{
    let n = start.len();
    let mut z = start;
    for k in 0..options.iterations {
        z = map(&z).ok_or_else(|| PoincareError::Undefined(format!("at iteration {k}")))?;
    }
    let scaled = |r: &DVector<f64>| {
        r.iter()
            .zip(scale.iter())
            .map(|(r, s)| (r / s).abs())
            .fold(0.0, f64::max)
    };
    let mut steps = 0;
    loop {
        let pz = map(&z).ok_or_else(|| PoincareError::Undefined("at the fixed point".into()))?;
        let r = &pz - &z;
        let j = jacobian(&mut map, &z, scale).map_err(PoincareError::Undefined)?;
        let residual = scaled(&r);
        if residual <= options.tolerance || steps >= options.newton_steps {
            let mut multipliers: Vec<(f64, f64)> = j
                .complex_eigenvalues()
                .iter()
                .map(|c| (c.re, c.im))
                .collect();
            multipliers.sort_by(|a, b| b.0.hypot(b.1).total_cmp(&a.0.hypot(a.1)));
            return Ok(FixedPoint {
                point: z.iter().copied().collect(),
                residual,
                newton_steps: steps,
                multipliers,
            });
        }
        let a = j - DMatrix::identity(n, n);
        let dz = a.lu().solve(&(-r)).ok_or(PoincareError::Singular(steps))?;
        z += dz;
        steps += 1;
    }
}

/// The step-to-step map of a phase-tracked program in the simulator
/// (module docs).
pub struct StepMap<'a> {
    program: &'a Program,
    phase: &'a PhaseTracking,
    model: Model,
    sim: SimOptions,
    safety: SafetyConfig,
    /// Stance link and contact point of half strides 0 and 1.
    stance: [(LinkId, Vector3<f64>); 2],
    /// Velocity and configuration index of each program joint.
    joints: Vec<(usize, usize)>,
    /// For each program joint, the joint it is relabelled from and its sign.
    mirror: Vec<(usize, f64)>,
    /// Whether the map reflects the root (a mirror map is given).
    reflect: bool,
    /// The phase variable's value on the section.
    section: f64,
    /// Largest torso tilt before the map calls it a fall (rad).
    pub tilt_bound: f64,
}

impl<'a> StepMap<'a> {
    /// The map of `program` on `model` (its robot model) with the
    /// simulator `sim` and the walker's `safety`.
    pub fn new(
        program: &'a Program,
        model: Model,
        sim: SimOptions,
        safety: SafetyConfig,
    ) -> Result<Self, PoincareError> {
        let Tracking::Phase(phase) = &program.tracking else {
            return Err(PoincareError::Unsupported(
                "the program indexes its references by time: the closed loop is not autonomous, \
                 and its step-to-step map is not a function of the state"
                    .into(),
            ));
        };
        if model.root == RootJoint::Fixed {
            return Err(PoincareError::Unsupported(
                "a fixed root does not walk".into(),
            ));
        }
        let mut stance = [(LinkId(0), Vector3::zeros()); 2];
        for (step, slot) in stance.iter_mut().enumerate() {
            let name = program.stance_foot(step as u8).ok_or_else(|| {
                PoincareError::Unsupported(format!("no stance foot in half stride {step}"))
            })?;
            let link = model
                .link_id(name)
                .ok_or_else(|| PoincareError::Unsupported(format!("unknown foot link {name}")))?;
            let center = program
                .feet
                .iter()
                .find(|f| f.link == name)
                .map_or([0.0; 3], |f| f.center);
            *slot = (link, Vector3::from(center));
        }
        let mut joints = Vec::new();
        for j in &program.joints {
            let id = model
                .joint_id(&j.name)
                .ok_or_else(|| PoincareError::Unsupported(format!("unknown joint {}", j.name)))?;
            let (Some(iq), Some(iv)) = (model.q_index(id), model.v_index(id)) else {
                return Err(PoincareError::Unsupported(format!(
                    "joint {} does not move",
                    j.name
                )));
            };
            joints.push((iq, iv));
        }
        let mirror = program
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let src = program.mirror.mirror_joint(&j.name);
                let k = program.joint_index(src).unwrap_or(i);
                (k, program.mirror.sign(src))
            })
            .collect();
        let reflect = !program.mirror.link_pairs.is_empty();
        Ok(Self {
            section: phase.theta_at(0.25 * program.stride_period),
            program,
            phase,
            model,
            sim,
            safety,
            stance,
            joints,
            mirror,
            reflect,
            tilt_bound: 0.5,
        })
    }

    /// Root orientation coordinates: pitch (planar) or roll and pitch
    /// (floating).
    fn n_root(&self) -> usize {
        if self.model.root == RootJoint::Planar {
            1
        } else {
            2
        }
    }

    /// Number of angular-velocity coordinates of the root.
    fn n_rate(&self) -> usize {
        if self.model.root == RootJoint::Planar {
            1
        } else {
            3
        }
    }

    /// Dimension of the section's coordinates.
    pub fn dimension(&self) -> usize {
        self.n_root() + self.n_rate() + 2 * self.joints.len()
    }

    /// Finite-difference steps (and residual scales) per coordinate: 2 mrad
    /// for angles, 10 mrad/s for rates.
    pub fn scales(&self) -> DVector<f64> {
        let nq = self.n_root() + self.joints.len();
        DVector::from_fn(self.dimension(), |i, _| if i < nq { 2e-3 } else { 1e-2 })
    }

    /// The planned state at the start of the half stride in section
    /// coordinates: the references at t = 0 and the planned root motion.
    pub fn planned_start(&self) -> DVector<f64> {
        let mut z = DVector::zeros(self.dimension());
        let [w, x, y, zq] = self.phase.start_orientation;
        let r = *nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, zq))
            .to_rotation_matrix()
            .matrix();
        let (nr, nj) = (self.n_root(), self.joints.len());
        let (roll, pitch) = roll_pitch(&r);
        if nr == 1 {
            z[0] = pitch;
        } else {
            z[0] = roll;
            z[1] = pitch;
        }
        let wv = self.phase.start_angular_velocity;
        for (i, j) in self.program.joints.iter().enumerate() {
            let (q, dq) = j.reference.eval(0.0);
            z[nr + i] = q;
            z[nr + nj + self.n_rate() + i] = dq;
        }
        if self.n_rate() == 1 {
            z[nr + nj] = wv[1];
        } else {
            for k in 0..3 {
                z[nr + nj + k] = wv[k];
            }
        }
        z
    }

    /// Puts the simulator in the section state `z`, standing on the stance
    /// foot of half stride 0.
    fn set(&self, sim: &mut Simulator, z: &DVector<f64>) {
        let (nr, nj) = (self.n_root(), self.joints.len());
        let mut q = self.model.neutral();
        let mut v = DVector::zeros(self.model.nv);
        for (i, &(iq, iv)) in self.joints.iter().enumerate() {
            q[iq] = z[nr + i];
            v[iv] = z[nr + nj + self.n_rate() + i];
        }
        match self.model.root {
            RootJoint::Planar => {
                q[2] = z[0];
                v[2] = z[nr + nj];
            }
            _ => {
                let quat = nalgebra::UnitQuaternion::from_euler_angles(z[0], z[1], 0.0);
                q[3] = quat.i;
                q[4] = quat.j;
                q[5] = quat.k;
                q[6] = quat.w;
                for k in 0..3 {
                    v[3 + k] = z[nr + nj + k];
                }
            }
        }
        let (link, offset) = self.stance[0];
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut sim.data, &q);
        let p = humanoid_dynamics::jacobian::point_position(&self.model, &sim.data, link, &offset);
        let (pos_cols, rows): (&[usize], &[usize]) = match self.model.root {
            RootJoint::Planar => {
                q[0] -= p[0];
                q[1] -= p[2];
                (&[0, 1], &[0, 2])
            }
            _ => {
                for k in 0..3 {
                    q[k] -= p[k];
                }
                (&[0, 1, 2], &[0, 1, 2])
            }
        };
        // The root's linear velocity that keeps the stance point still.
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut sim.data, &q);
        humanoid_dynamics::jacobian::frame_jacobian(
            &self.model,
            &sim.data,
            link,
            &offset,
            &mut sim.jac6,
        );
        let rhs = -(&sim.jac6 * &v);
        let n = rows.len();
        let jb = DMatrix::from_fn(n, n, |r, c| sim.jac6[(rows[r], pos_cols[c])]);
        let b = DVector::from_fn(n, |r, _| rhs[rows[r]]);
        if let Some(vb) = jb.lu().solve(&b) {
            for (k, &c) in pos_cols.iter().enumerate() {
                v[c] = vb[k];
            }
        }
        sim.set_state(&q, &v);
    }

    /// The phase variable of the simulated state about the stance foot of
    /// half stride `step`.
    fn theta(&self, sim: &mut Simulator, step: usize) -> f64 {
        let (link, offset) = self.stance[step];
        humanoid_dynamics::kinematics::forward_kinematics(&self.model, &mut sim.data, &sim.q);
        let p = humanoid_dynamics::jacobian::point_position(&self.model, &sim.data, link, &offset);
        let r = sim.root_rotation();
        let foot = r.transpose() * (p - sim.root_position());
        self.phase.variable.value(&r, &foot)
    }

    /// The simulated state in section coordinates, relabelled from half
    /// stride 1 into half stride 0 through the mirror map.
    fn read_mirrored(&self, sim: &Simulator) -> DVector<f64> {
        let (nr, nj, nw) = (self.n_root(), self.joints.len(), self.n_rate());
        let mut z = DVector::zeros(self.dimension());
        let q = &sim.q;
        let v = &sim.v;
        for (i, &(k, s)) in self.mirror.iter().enumerate() {
            let (iq, iv) = self.joints[k];
            z[nr + i] = s * q[iq];
            z[nr + nj + nw + i] = s * v[iv];
        }
        let flip = if self.reflect { -1.0 } else { 1.0 };
        if self.model.root == RootJoint::Planar {
            z[0] = q[2];
            z[nr + nj] = v[2];
        } else {
            let (roll, pitch) = roll_pitch(&sim.root_rotation());
            z[0] = flip * roll;
            z[1] = pitch;
            z[nr + nj] = flip * v[3];
            z[nr + nj + 1] = v[4];
            z[nr + nj + 2] = flip * v[5];
        }
        z
    }

    /// `P(z)` (module docs); `None` on a fall, a safe hold or no return.
    pub fn eval(&self, z: &DVector<f64>) -> Option<DVector<f64>> {
        let mut sim = Simulator::new(self.model.clone(), self.program, self.sim.clone()).ok()?;
        self.set(&mut sim, z);
        let mut kin = ModelKinematics::new(self.model.clone(), self.program).ok()?;
        let mut walker =
            Walker::configure(self.program.clone(), &sim.joint_names(), self.safety).ok()?;
        walker.start_running(&mut sim, &mut kin, 0.0);
        let names: Vec<String> = self.program.joints.iter().map(|j| j.name.clone()).collect();
        let tau = walker.stride_time();
        let rates: Vec<f64> = self
            .program
            .joints
            .iter()
            .map(|j| j.reference.eval(tau).1)
            .collect();
        let period = 1.0 / self.program.control_rate_hz;
        sim.prime_setpoint_rates(&names, &rates, period);
        let dt = self.sim.dt;
        let every = (period / dt).round().max(1.0) as u64;
        let t_end = 1.5 * self.program.stride_period;
        let mut prev: Option<(f64, DVector<f64>)> = None;
        let mut k: u64 = 0;
        while sim.time() < t_end {
            if k > 0 && k.is_multiple_of(every) {
                let t = sim.time();
                let mode = walker.update(&mut sim, &mut kin, t);
                if mode == Mode::SafeHold {
                    return None;
                }
            }
            sim.step();
            k += 1;
            let tilt = sim.root_rotation()[(2, 2)].clamp(-1.0, 1.0).acos();
            if tilt > self.tilt_bound {
                return None;
            }
            if walker.touchdowns() == 0 {
                continue;
            }
            let theta = self.theta(&mut sim, 1);
            let z_now = self.read_mirrored(&sim);
            if let Some((theta0, z0)) = &prev
                && *theta0 < self.section
                && theta >= self.section
            {
                let w = (self.section - theta0) / (theta - theta0);
                return Some(z0 + (&z_now - z0) * w);
            }
            prev = Some((theta, z_now));
        }
        None
    }
}

/// Roll and pitch of `r` (`R = R_z(yaw) R_y(pitch) R_x(roll)`), from its
/// last row, which the heading does not change.
fn roll_pitch(r: &Matrix3<f64>) -> (f64, f64) {
    (
        r[(2, 1)].atan2(r[(2, 2)]),
        (-r[(2, 0)]).clamp(-1.0, 1.0).asin(),
    )
}

/// The fixed point and multipliers of `program`'s step-to-step map in the
/// simulator, from its planned start.
pub fn multipliers(
    program: &Program,
    model: Model,
    sim: SimOptions,
    safety: SafetyConfig,
    options: &FixedPointOptions,
) -> Result<FixedPoint, PoincareError> {
    let map = StepMap::new(program, model, sim, safety)?;
    let scale = map.scales();
    fixed_point(|z| map.eval(z), map.planned_start(), &scale, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn radius(m: &[(f64, f64)]) -> Vec<f64> {
        m.iter().map(|(a, b)| a.hypot(*b)).collect()
    }

    #[test]
    fn an_affine_map_has_the_eigenvalues_of_its_matrix() {
        // A rotation by 0.6 rad scaled by 0.8 (multipliers 0.8 e^{±0.6i})
        // and a decay by 0.3, about the fixed point (1, -2, 0.5).
        let (c, s) = (0.8 * 0.6f64.cos(), 0.8 * 0.6f64.sin());
        let a = DMatrix::from_row_slice(3, 3, &[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 0.3]);
        let star = DVector::from_vec(vec![1.0, -2.0, 0.5]);
        let map = |z: &DVector<f64>| Some(&star + &a * (z - &star));
        let scale = DVector::from_element(3, 1e-3);
        let fp = fixed_point(
            map,
            DVector::from_vec(vec![3.0, 0.0, 0.0]),
            &scale,
            &FixedPointOptions {
                iterations: 0,
                newton_steps: 3,
                tolerance: 1e-9,
            },
        )
        .unwrap();
        for (p, e) in fp.point.iter().zip(star.iter()) {
            assert!((p - e).abs() < 1e-9, "{:?}", fp.point);
        }
        let r = radius(&fp.multipliers);
        assert!(
            (r[0] - 0.8).abs() < 1e-9 && (r[1] - 0.8).abs() < 1e-9,
            "{r:?}"
        );
        assert!((r[2] - 0.3).abs() < 1e-9, "{r:?}");
        let im = fp.multipliers[0].1.abs();
        assert!(
            (im - 0.8 * 0.6f64.sin()).abs() < 1e-9,
            "{:?}",
            fp.multipliers
        );
        assert!((fp.spectral_radius() - 0.8).abs() < 1e-9);
    }

    #[test]
    fn newton_finds_the_unstable_fixed_point_of_the_logistic_map() {
        // x -> r x (1 - x) has the fixed point 1 - 1/r with multiplier
        // 2 - r: at r = 3.2 it is unstable (|-1.2| > 1), so iterating
        // alone would leave it; Newton converges to it.
        let rr = 3.2;
        let map = |z: &DVector<f64>| Some(z.map(|x| rr * x * (1.0 - x)));
        let fp = fixed_point(
            map,
            DVector::from_element(1, 0.7),
            &DVector::from_element(1, 1e-5),
            &FixedPointOptions {
                iterations: 0,
                newton_steps: 20,
                tolerance: 1e-6,
            },
        )
        .unwrap();
        assert!(
            (fp.point[0] - (1.0 - 1.0 / rr)).abs() < 1e-9,
            "{:?}",
            fp.point
        );
        assert!(
            (fp.multipliers[0].0 - (2.0 - rr)).abs() < 1e-6,
            "{:?}",
            fp.multipliers
        );
        assert!(fp.spectral_radius() > 1.0);
    }

    #[test]
    fn an_undefined_map_is_an_error() {
        let map = |_: &DVector<f64>| None;
        let e = fixed_point(
            map,
            DVector::zeros(2),
            &DVector::from_element(2, 1e-3),
            &FixedPointOptions::default(),
        );
        assert!(matches!(e, Err(PoincareError::Undefined(_))));
    }
}
