//! A synthetic quasi-static walk for tud17, built by the leg IK of
//! `humanoid-dynamics` (paper Sect. 2.1), for exercising the walker and the
//! simulator without a compiled gait. It is not an optimised gait.
//!
//! Half stride `[0, T/2]`, left foot in support, the pelvis upright at
//! constant height `z_p` above the foot frames:
//!
//! ```text
//! pelvis x(t) = s t / (T/2)                         (one step length s per half stride)
//! pelvis y(t) = y_s sin(2 pi t / T)                  (lateral sway over the support foot)
//! left foot   = (s/2, +w, 0)                         (support)
//! right foot  = (-s/2 + 2 s phi(t), -w, h sin(pi sigma))  during the swing window
//!               [t_a, t_b], sigma = (t - t_a)/(t_b - t_a), phi = (1 - cos(pi sigma)) / 2
//! ```
//!
//! Feet positions are relative to the pelvis position at t = 0. Joint
//! angles come from the analytic leg IK at knots every `knot_dt`, their
//! derivatives from central differences of the IK; the half stride is
//! unrolled through the left/right mirror map (roll and yaw joints change
//! sign) into the full stride.

use humanoid_dynamics::ik::{KneeBend, LateralRoot, ModelLeg};
use humanoid_dynamics::{Model, ModelOptions};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::program::{
    Foot, HalfStride, HermiteSpline, JointLimits, Knot, MirrorMap, PdGains, Phase, Program, Root,
    Sha256Digest, model_hash,
};

use super::{sine_joint, tud17_motor};

/// Parameters of the synthetic walk.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkParams {
    /// Stride period T (s).
    pub stride: f64,
    /// Step length s (m).
    pub step_length: f64,
    /// Lateral sway amplitude y_s (m).
    pub sway: f64,
    /// Swing foot lift h (m).
    pub lift: f64,
    /// Swing window within the half stride, as fractions of T/2.
    pub swing: (f64, f64),
    /// Pelvis height above the foot frames z_p (m).
    pub pelvis_height: f64,
    /// Knot spacing (s).
    pub knot_dt: f64,
    /// PD gains of every joint.
    pub gains: PdGains,
}

impl WalkParams {
    /// Mean of `roll` \[rad\] over the single-support (swing) windows of
    /// the first and the second half stride, `[left, right]` support, for
    /// samples at times `t` whose first one is stride time 0; 0 for a side
    /// without samples.
    pub fn mean_single_support_roll(&self, t: &[f64], roll: &[f64]) -> [f64; 2] {
        let half = 0.5 * self.stride;
        let (a, b) = (self.swing.0 * half, self.swing.1 * half);
        let t0 = t.first().copied().unwrap_or(0.0);
        let mut sums = [(0.0, 0usize); 2];
        for (t, roll) in t.iter().zip(roll) {
            let tau = (t - t0).rem_euclid(self.stride);
            let side = usize::from(tau >= half);
            let s = tau - side as f64 * half;
            if s > a && s < b {
                sums[side].0 += roll;
                sums[side].1 += 1;
            }
        }
        sums.map(|(s, n)| s / n.max(1) as f64)
    }
}

impl Default for WalkParams {
    /// T = 3 s, s = 4 cm, y_s = 6 cm, h = 3 cm, swing over 30..70 % of the
    /// step, z_p = 0.35 m, knots every 50 ms, kp = 400 Nm/rad, kd = 6 Nm s/rad.
    fn default() -> Self {
        Self {
            stride: 3.0,
            step_length: 0.04,
            sway: 0.06,
            lift: 0.03,
            swing: (0.3, 0.7),
            pelvis_height: 0.35,
            knot_dt: 0.05,
            gains: PdGains { kp: 400.0, kd: 6.0 },
        }
    }
}

const LEG: [&str; 6] = ["hip_x", "hip_z", "hip_y", "knee", "ankle_y", "ankle_x"];
const OTHER: [&str; 5] = [
    "waist_z",
    "l_shoulder_y",
    "l_shoulder_x",
    "r_shoulder_y",
    "r_shoulder_x",
];

/// The tud17 left/right mirror map: `l_*` with `r_*`, sign -1 on roll (x)
/// and yaw (z) joints, soles paired.
pub fn tud17_mirror() -> MirrorMap {
    let mut m = MirrorMap::default();
    for j in LEG.iter().chain(&["shoulder_y", "shoulder_x"]) {
        m.joint_pairs.push((format!("l_{j}"), format!("r_{j}")));
    }
    for s in ["l", "r"] {
        for j in ["hip_x", "hip_z", "ankle_x", "shoulder_x"] {
            m.signs.push((format!("{s}_{j}"), -1.0));
        }
    }
    m.signs.push(("waist_z".into(), -1.0));
    m.link_pairs.push(("l_sole".into(), "r_sole".into()));
    m
}

/// The synthetic walk for the tud17 URDF text `urdf` (its model hash is
/// bound with the floating-root options of the simulator).
pub fn tud17_walk(urdf: &str, p: &WalkParams) -> Result<Program, String> {
    let robot = humanoid_dynamics::urdf::parse_urdf(urdf).map_err(|e| e.to_string())?;
    let model = Model::from_urdf(&robot, &ModelOptions::default()).map_err(|e| e.to_string())?;
    let link = |n: &str| {
        model
            .link_id(n)
            .ok_or_else(|| format!("tud17 has no link {n}"))
    };
    let pelvis = link("pelvis")?;
    let legs = [
        ModelLeg::new(&model, pelvis, link("l_foot")?).map_err(|e| e.to_string())?,
        ModelLeg::new(&model, pelvis, link("r_foot")?).map_err(|e| e.to_string())?,
    ];
    let half = 0.5 * p.stride;
    let w = 0.05;
    let s = p.step_length;
    let angles = |t: f64| -> Result<[[f64; 6]; 2], String> {
        let px = s * t / half;
        let py = p.sway * (2.0 * std::f64::consts::PI * t / p.stride).sin();
        let (ta, tb) = (p.swing.0 * half, p.swing.1 * half);
        let sigma = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
        let phi = 0.5 * (1.0 - (std::f64::consts::PI * sigma).cos());
        let lift = if t > ta && t < tb {
            p.lift * (std::f64::consts::PI * sigma).sin()
        } else {
            0.0
        };
        let feet = [
            Vector3::new(0.5 * s, w, 0.0),
            Vector3::new(-0.5 * s + 2.0 * s * phi, -w, lift),
        ];
        let mut out = [[0.0; 6]; 2];
        for (k, (leg, f)) in legs.iter().zip(feet).enumerate() {
            let rel = f - Vector3::new(px, py, p.pelvis_height);
            let x_bf = Isometry3::from_parts(Translation3::from(rel), UnitQuaternion::identity());
            out[k] = leg
                .geometry
                .solve(&x_bf, KneeBend::Positive, LateralRoot::Near)
                .map_err(|e| format!("IK at t = {t}: {e}"))?;
        }
        Ok(out)
    };
    let n = (half / p.knot_dt).round().max(2.0) as usize;
    let mut knots: Vec<Vec<Knot>> = (0..12).map(|_| Vec::with_capacity(n + 1)).collect();
    let h = 1e-5;
    for i in 0..=n {
        let t = half * i as f64 / n as f64;
        let q = angles(t)?;
        let qp = angles(t + h)?;
        let qm = angles(t - h)?;
        for leg in 0..2 {
            for j in 0..6 {
                knots[6 * leg + j].push(Knot {
                    t,
                    q: q[leg][j],
                    dq: (qp[leg][j] - qm[leg][j]) / (2.0 * h),
                });
            }
        }
    }
    let limits = |name: &str| {
        let (lo, hi) = model
            .joint_id(name)
            .and_then(|id| model.joints[id.0].limit.as_ref())
            .map_or((-2.0, 2.0), |l| (l.lower, l.upper));
        JointLimits {
            q_min: lo,
            q_max: hi,
            dq_max: 6.5,
            tau_max: 12.0,
        }
    };
    let mut joints = Vec::new();
    for (leg, side) in ["l", "r"].iter().enumerate() {
        for (j, name) in LEG.iter().enumerate() {
            let name = format!("{side}_{name}");
            let mut jp = sine_joint(&name, 0.0, 0.0, half, 1);
            jp.reference = HermiteSpline::new(knots[6 * leg + j].clone());
            jp.limits = limits(&name);
            jp.gains = p.gains;
            jp.motor = Some(tud17_motor());
            jp.armature = super::TUD17_ARMATURE;
            joints.push(jp);
        }
    }
    for name in OTHER {
        let mut jp = sine_joint(name, 0.0, 0.0, half, 1);
        jp.limits = limits(name);
        jp.gains = p.gains;
        jp.motor = Some(tud17_motor());
        jp.armature = super::TUD17_ARMATURE;
        joints.push(jp);
    }
    let (ta, tb) = (p.swing.0 * half, p.swing.1 * half);
    let both = vec!["l_sole".to_string(), "r_sole".to_string()];
    let program = Program {
        robot: "tud17".into(),
        model_hash: model_hash(urdf.as_bytes(), Root::Floating.options()),
        root: Root::Floating,
        urdf: urdf.into(),
        spec_hash: Sha256Digest::of(format!("synthetic tud17 walk {p:?}").as_bytes()),
        control_rate_hz: 250.0,
        stride_period: p.stride,
        joints,
        phases: vec![
            Phase {
                name: "double_support".into(),
                step: 0,
                start: 0.0,
                end: ta,
                contacts: both.clone(),
            },
            Phase {
                name: "single_support".into(),
                step: 0,
                start: ta,
                end: tb,
                contacts: vec!["l_sole".into()],
            },
            Phase {
                name: "double_support".into(),
                step: 0,
                start: tb,
                end: half,
                contacts: both,
            },
        ],
        compensation: Default::default(),
        feet: ["l_sole", "r_sole"]
            .iter()
            .map(|l| Foot {
                link: (*l).into(),
                center: [0.0; 3],
                size: [0.16, 0.09],
                mu: 0.8,
            })
            .collect(),
        held: Vec::new(),
        tracking: Default::default(),
        mirror: Default::default(),
        balance: Default::default(),
    };
    Program::from_half_stride(
        HalfStride {
            program,
            half_period: half,
        },
        &tud17_mirror(),
        1e-6,
    )
    .map_err(|e| e.to_string())
}
