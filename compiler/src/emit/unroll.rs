//! The solved half stride unrolled into consecutive half strides through
//! the mirror map, for the plots and the animation.
//!
//! Half stride `k` (`k = 0, 1, …`) covers `[k T, (k+1) T]` with `T` the
//! half-stride duration. Even halves repeat the solved one; odd halves are
//! its mirror image, the same rule the runtime program unrolls by
//! ([`humanoid_runtime::Program::from_half_stride`]): joint `j` takes
//! `s_j q_{m(j)}` (velocities and torques alike), foot `f` takes the
//! quantities of its mirror foot, when the spec's periodicity maps through
//! the mirror; otherwise every half repeats the first. Points in the world
//! (soles, CoM, ZMP, FRI, link origins) of half `k + 1` are those of half
//! `k` mapped by `p ↦ M p + o`: `M = diag(linear signs)` of the spec's
//! mirror block (the identity without the mirror), and `o` the offset
//! that takes the first stance foot's place at the start to where its
//! mirror foot stands at the end, `o = p_m(f)(T) − M p_f(0)`. The lowering
//! has no periodicity rows on the base translations (the foot placements
//! imply them, `lower::periodic`), so the lateral offset between the feet
//! is the solver's, and the reflection is about the line midway between
//! them; `o_x` is the step. Without a stance foot at the start, `o` is
//! the spec's periodicity offset.

use crate::ir::Problem;
use crate::solve::{Sample, SolvedGait};

/// How one half stride maps to the next (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    /// Per actuated joint (`RobotInfo::tau_names` order): the joint whose
    /// value it takes in an odd half, and the sign.
    pub joints: Vec<(usize, f64)>,
    /// Per foot (`RobotInfo::feet` order): the foot whose quantities it
    /// takes in an odd half.
    pub feet: Vec<usize>,
    /// The linear signs `M` applied to world points.
    pub linear: [f64; 3],
    /// The offset `o` added to world points \[m\] (z: 0, the ground
    /// stays the ground).
    pub offset: [f64; 3],
}

impl Mirror {
    /// The map of `solved`'s half stride for the spec `ir`.
    pub fn of(solved: &SolvedGait, ir: &Problem) -> Self {
        let r = &solved.robot;
        let through = ir.periodic.as_ref().is_some_and(|p| p.mirror) && ir.mirror.is_some();
        let spec_offset = ir
            .periodic
            .as_ref()
            .map_or([solved.step_length, 0.0, 0.0], |p| p.offset);
        let map = super::program::mirror_map(ir, &r.tau_names);
        let joints = r
            .tau_names
            .iter()
            .enumerate()
            .map(|(j, name)| {
                let src = map.mirror_joint(name);
                let i = r.tau_names.iter().position(|n| n == src).unwrap_or(j);
                (i, map.sign(name))
            })
            .collect();
        let feet: Vec<usize> = (0..r.feet.len())
            .map(|f| match (&ir.mirror, through) {
                (Some(m), true) => {
                    let image = m.foot(crate::ir::FootId(f)).0;
                    if image < r.feet.len() { image } else { f }
                }
                _ => f,
            })
            .collect();
        let linear = match (&ir.mirror, through) {
            (Some(m), true) => m.linear,
            _ => [1.0; 3],
        };
        let first = solved.phases.first().and_then(|p| p.nodes.first());
        let last = solved.phases.last().and_then(|p| p.nodes.last());
        let stance = solved.phases.first().and_then(|p| p.contacts.first());
        let offset = match (first, last, stance) {
            (Some(a), Some(b), Some(&f)) => {
                let image = feet.get(f).copied().unwrap_or(f);
                match (a.feet.get(f), b.feet.get(image)) {
                    (Some(p0), Some(p1)) => [0, 1, 2].map(|i| {
                        if i == 2 {
                            0.0
                        } else {
                            p1[i] - linear[i] * p0[i]
                        }
                    }),
                    _ => spec_offset,
                }
            }
            _ => spec_offset,
        };
        Mirror {
            joints,
            feet,
            linear,
            offset,
        }
    }

    /// `p` of the solved half stride as it stands in half `half`.
    pub fn point(&self, p: [f64; 3], half: usize) -> [f64; 3] {
        let mut p = p;
        for _ in 0..half {
            for (i, x) in p.iter_mut().enumerate() {
                *x = self.linear[i] * *x + self.offset[i];
            }
        }
        p
    }

    /// The solved foot whose quantities foot `f` shows in half `half`.
    pub fn foot(&self, f: usize, half: usize) -> usize {
        if half % 2 == 1 {
            self.feet.get(f).copied().unwrap_or(f)
        } else {
            f
        }
    }

    /// Actuated joint values `x` (tau order) of the solved half as they
    /// read in half `half`.
    pub fn joints(&self, x: &[f64], half: usize) -> Vec<f64> {
        if half.is_multiple_of(2) {
            return x.to_vec();
        }
        self.joints
            .iter()
            .map(|&(i, s)| s * x.get(i).copied().unwrap_or(f64::NAN))
            .collect()
    }
}

/// One foot at one instant of an unrolled half stride.
#[derive(Clone, Debug, PartialEq)]
pub struct FootAt {
    /// Sole reference point in the world \[m\].
    pub p: [f64; 3],
    /// Ground force on the foot \[N\] (world frame), `None` off the ground.
    pub force: Option<[f64; 3]>,
    /// FRI point on the ground \[m\], `None` off the ground or without
    /// normal force.
    pub fri: Option<[f64; 3]>,
}

/// One instant of the unrolled motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Time since the start of the first half \[s\].
    pub t: f64,
    /// Which half stride.
    pub half: usize,
    /// The solved sample it maps (time within the half stride).
    pub sample: Sample,
    /// Actuated joint positions (tau order) \[rad or m\].
    pub q: Vec<f64>,
    /// Actuated joint velocities (tau order).
    pub v: Vec<f64>,
    /// Joint torques (tau order) \[N m\].
    pub tau: Vec<f64>,
    /// Each foot (`RobotInfo::feet` order).
    pub feet: Vec<FootAt>,
    /// Ground projection of the CoM \[m\].
    pub gcom: [f64; 3],
    /// ZMP \[m\], `None` without net normal force.
    pub zmp: Option<[f64; 3]>,
}

/// The samples of `halves` consecutive half strides at `rate` \[Hz\]: each
/// half is [`SolvedGait::resample`] shifted by `k T` and mapped through
/// `mirror`. A half's first instant follows the previous half's last, so
/// an impact's velocity jump shows as two samples at the same time.
pub fn frames(solved: &SolvedGait, mirror: &Mirror, rate: f64, halves: usize) -> Vec<Frame> {
    let r = &solved.robot;
    let iq: Vec<Option<usize>> = r
        .tau_names
        .iter()
        .map(|n| r.q_names.iter().position(|q| q == n))
        .collect();
    let samples = solved.resample(rate);
    let mut out = Vec::with_capacity(samples.len() * halves);
    for half in 0..halves {
        let t0 = half as f64 * solved.duration;
        for s in &samples {
            let d = solved.derived(s);
            let q: Vec<f64> = iq
                .iter()
                .map(|i| i.and_then(|i| s.q.get(i).copied()).unwrap_or(f64::NAN))
                .collect();
            let v: Vec<f64> = r
                .tau_v_index
                .iter()
                .map(|&i| s.v.get(i).copied().unwrap_or(f64::NAN))
                .collect();
            let feet = (0..r.feet.len())
                .map(|f| {
                    let src = mirror.foot(f, half);
                    let p = s.feet.get(src).copied().unwrap_or([f64::NAN; 3]);
                    let force = s.wrenches.get(src).copied().flatten().map(|w| {
                        let mut x = w.force;
                        for _ in 0..half {
                            for (i, c) in x.iter_mut().enumerate() {
                                *c *= mirror.linear[i];
                            }
                        }
                        x
                    });
                    FootAt {
                        p: mirror.point(p, half),
                        force,
                        fri: d
                            .fri
                            .get(src)
                            .copied()
                            .flatten()
                            .map(|x| mirror.point(x, half)),
                    }
                })
                .collect();
            out.push(Frame {
                t: t0 + s.t,
                half,
                q: mirror.joints(&q, half),
                v: mirror.joints(&v, half),
                tau: mirror.joints(&s.tau, half),
                feet,
                gcom: mirror.point(d.gcom, half),
                zmp: d.zmp.map(|z| mirror.point(z, half)),
                sample: s.clone(),
            });
        }
    }
    out
}
