//! Spatial (6-D) algebra with fixed-size 3-D blocks, generic over the scalar.
//!
//! Conventions (used by every algorithm of the crate):
//! - A spatial motion (twist) `Motion { lin, ang }` and a spatial force
//!   (wrench) `Force { lin, ang }` are expressed in one frame's coordinates
//!   and, for the linear part of a motion and the angular part of a force,
//!   refer to that frame's origin. As 6-vectors they are ordered
//!   **[linear; angular]** (the order of the floating base velocity and of
//!   Jacobian rows).
//! - `Transform { rot, trans }` named `X_AB` is the pose of frame B in
//!   frame A: `rot = R_AB` (columns are B's axes in A), `trans = p_AB`
//!   (B's origin in A). A point maps as `p_A = R_AB p_B + p_AB`.
//! - Motions change frame as `ω_A = R ω_B`, `v_A = R v_B + p × ω_A`;
//!   forces as `f_A = R f_B`, `n_A = R n_B + p × f_A` (Featherstone,
//!   "Rigid Body Dynamics Algorithms", ch. 2).
//! - A spatial inertia is stored as mass `m`, first moment `h = m c` and the
//!   rotational inertia `I_O` about the frame origin, so that
//!   `f = m v − h × ω`, `n = I_O ω + h × v`; as a 6×6 matrix
//!   `[[m 1, −[h]×], [[h]×, I_O]]`. Moving it from frame B to A:
//!   `h_A = R h + m p`, `I_O,A = R I_O R^T − [R h]×[p]× − [p]×[R h]× − m [p]×²`
//!   (parallel-axis theorem without dividing by the mass, so massless bodies
//!   are fine).

use nalgebra::{Matrix3, Matrix6, RealField, Vector3, Vector6};

/// Skew-symmetric cross-product matrix: `skew(a) b = a × b`.
#[inline]
pub fn skew<T: RealField + Copy>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// `m v` for 3-D, written out so that it inlines (nalgebra's generic
/// matrix-vector product is an out-of-line call in the hot loops).
#[inline(always)]
pub fn mv<T: RealField + Copy>(m: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        m[(0, 0)] * v.x + m[(0, 1)] * v.y + m[(0, 2)] * v.z,
        m[(1, 0)] * v.x + m[(1, 1)] * v.y + m[(1, 2)] * v.z,
        m[(2, 0)] * v.x + m[(2, 1)] * v.y + m[(2, 2)] * v.z,
    )
}

/// `m^T v` for 3-D, written out (see [`mv`]).
#[inline(always)]
pub fn mtv<T: RealField + Copy>(m: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        m[(0, 0)] * v.x + m[(1, 0)] * v.y + m[(2, 0)] * v.z,
        m[(0, 1)] * v.x + m[(1, 1)] * v.y + m[(2, 1)] * v.z,
        m[(0, 2)] * v.x + m[(1, 2)] * v.y + m[(2, 2)] * v.z,
    )
}

/// `a b` for 3 × 3 (nalgebra's product, which inlines at this size).
#[inline(always)]
pub fn mm<T: RealField + Copy>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    a * b
}

/// A spatial motion vector (twist or spatial acceleration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion<T: RealField + Copy> {
    /// Linear part (velocity of the point at the frame origin), m/s.
    pub lin: Vector3<T>,
    /// Angular part, rad/s.
    pub ang: Vector3<T>,
}

/// A spatial force vector (wrench about the frame origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Force<T: RealField + Copy> {
    /// Force, N.
    pub lin: Vector3<T>,
    /// Torque about the frame origin, N m.
    pub ang: Vector3<T>,
}

impl<T: RealField + Copy> Motion<T> {
    /// `self × m` (spatial cross product of motions, `crm`).
    #[inline]
    pub fn cross_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }
    /// `self ×* f` (spatial cross product of a motion with a force, `crf`).
    #[inline]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        }
    }
    /// Power pairing `f · m`.
    #[inline]
    pub fn dot(&self, f: &Force<T>) -> T {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }
}

/// The zero, the 6-vector conversions and the linear operations of a
/// `{ lin, ang }` pair (`$zero` names the zero, `$order` the 6-vector's
/// halves in their documentation).
macro_rules! impl_spatial_vector {
    ($t:ident, $zero:literal, $order:literal) => {
        impl<T: RealField + Copy> $t<T> {
            #[doc = $zero]
            #[inline]
            pub fn zero() -> Self {
                Self {
                    lin: Vector3::zeros(),
                    ang: Vector3::zeros(),
                }
            }
            #[doc = concat!("From a `", $order, "` 6-vector.")]
            #[inline]
            pub fn from_vector(x: &Vector6<T>) -> Self {
                Self {
                    lin: x.fixed_rows::<3>(0).into_owned(),
                    ang: x.fixed_rows::<3>(3).into_owned(),
                }
            }
            #[doc = concat!("As a `", $order, "` 6-vector.")]
            #[inline]
            pub fn to_vector(&self) -> Vector6<T> {
                Vector6::new(
                    self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
                )
            }
        }
        impl<T: RealField + Copy> std::ops::Add for $t<T> {
            type Output = Self;
            #[inline]
            fn add(self, o: Self) -> Self {
                Self {
                    lin: self.lin + o.lin,
                    ang: self.ang + o.ang,
                }
            }
        }
        impl<T: RealField + Copy> std::ops::Sub for $t<T> {
            type Output = Self;
            #[inline]
            fn sub(self, o: Self) -> Self {
                Self {
                    lin: self.lin - o.lin,
                    ang: self.ang - o.ang,
                }
            }
        }
        impl<T: RealField + Copy> std::ops::AddAssign for $t<T> {
            #[inline]
            fn add_assign(&mut self, o: Self) {
                self.lin += o.lin;
                self.ang += o.ang;
            }
        }
        impl<T: RealField + Copy> std::ops::SubAssign for $t<T> {
            #[inline]
            fn sub_assign(&mut self, o: Self) {
                self.lin -= o.lin;
                self.ang -= o.ang;
            }
        }
        impl<T: RealField + Copy> std::ops::Neg for $t<T> {
            type Output = Self;
            #[inline]
            fn neg(self) -> Self {
                Self {
                    lin: -self.lin,
                    ang: -self.ang,
                }
            }
        }
        impl<T: RealField + Copy> std::ops::Mul<T> for $t<T> {
            type Output = Self;
            #[inline]
            fn mul(self, s: T) -> Self {
                Self {
                    lin: self.lin * s,
                    ang: self.ang * s,
                }
            }
        }
    };
}
impl_spatial_vector!(Motion, "Zero motion.", "[linear; angular]");
impl_spatial_vector!(Force, "Zero force.", "[force; torque]");

/// A rigid transform `X_AB` (pose of frame B in frame A).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform<T: RealField + Copy> {
    /// `R_AB`: columns are B's axes in A's coordinates.
    pub rot: Matrix3<T>,
    /// `p_AB`: B's origin in A's coordinates (m).
    pub trans: Vector3<T>,
}

impl<T: RealField + Copy> Transform<T> {
    /// Identity pose.
    #[inline]
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }
    /// From rotation and translation.
    #[inline]
    pub fn new(rot: Matrix3<T>, trans: Vector3<T>) -> Self {
        Self { rot, trans }
    }
    /// `X_AC = X_AB * X_BC` (with `self = X_AB`).
    #[inline]
    pub fn compose(&self, b: &Transform<T>) -> Transform<T> {
        Transform {
            rot: mm(&self.rot, &b.rot),
            trans: mv(&self.rot, &b.trans) + self.trans,
        }
    }
    /// `X_BA` from `X_AB`.
    #[inline]
    pub fn inverse(&self) -> Transform<T> {
        let rt = self.rot.transpose();
        Transform {
            rot: rt,
            trans: -mv(&rt, &self.trans),
        }
    }
    /// Point in B → point in A.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<T>) -> Vector3<T> {
        mv(&self.rot, p) + self.trans
    }
    /// Motion in B coordinates → A coordinates.
    #[inline]
    pub fn act_motion(&self, m: &Motion<T>) -> Motion<T> {
        let ang = mv(&self.rot, &m.ang);
        Motion {
            lin: mv(&self.rot, &m.lin) + self.trans.cross(&ang),
            ang,
        }
    }
    /// Motion in A coordinates → B coordinates.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion {
            lin: mtv(&self.rot, &(m.lin - self.trans.cross(&m.ang))),
            ang: mtv(&self.rot, &m.ang),
        }
    }
    /// Force in B coordinates → A coordinates.
    #[inline]
    pub fn act_force(&self, f: &Force<T>) -> Force<T> {
        let lin = mv(&self.rot, &f.lin);
        Force {
            lin,
            ang: mv(&self.rot, &f.ang) + self.trans.cross(&lin),
        }
    }
    /// Force in A coordinates → B coordinates.
    #[inline]
    pub fn inv_act_force(&self, f: &Force<T>) -> Force<T> {
        Force {
            lin: mtv(&self.rot, &f.lin),
            ang: mtv(&self.rot, &(f.ang - self.trans.cross(&f.lin))),
        }
    }
    /// Spatial inertia in B coordinates → A coordinates (see module docs).
    #[inline]
    pub fn act_inertia(&self, i: &Inertia<T>) -> Inertia<T> {
        // With [a]×[b]× = b a^T − (a·b) 1 the shift terms are outer
        // products: −(p y^T + y p^T) + 2 (y·p) 1 − m (p p^T − (p·p) 1).
        let y = mv(&self.rot, &i.h);
        let p = self.trans;
        let mut io = mm(&mm(&self.rot, &i.i_o), &self.rot.transpose());
        let diag = (y.dot(&p) + y.dot(&p)) + p.dot(&p) * i.mass;
        for r in 0..3 {
            for c in 0..3 {
                io[(r, c)] -= p[r] * y[c] + y[r] * p[c] + p[r] * p[c] * i.mass;
            }
            io[(r, r)] += diag;
        }
        Inertia {
            mass: i.mass,
            h: y + p * i.mass,
            i_o: io,
        }
    }
    /// A 6×6 spatial inertia (e.g. articulated) in B coordinates → A
    /// coordinates: `X_f I X_f^T` with `X_f = [[R, 0], [[p]× R, R]]`,
    /// computed blockwise.
    #[inline]
    pub fn act_matrix6(&self, m: &Matrix6<T>) -> Matrix6<T> {
        let r = self.rot;
        let rt = r.transpose();
        let a = m.fixed_view::<3, 3>(0, 0);
        let b = m.fixed_view::<3, 3>(0, 3);
        let d = m.fixed_view::<3, 3>(3, 3);
        // Rotate first: A' = R A R^T, B' = R B R^T, D' = R D R^T.
        let (a, b, d) = (a.into_owned(), b.into_owned(), d.into_owned());
        let a2 = mm(&mm(&r, &a), &rt);
        let b2 = mm(&mm(&r, &b), &rt);
        let d2 = mm(&mm(&r, &d), &rt);
        // Then shift by p: [[1,0],[P,1]] [[A,B],[B^T,D]] [[1,P^T],[0,1]].
        let sp = skew(&self.trans);
        let spt = sp.transpose();
        let pa = mm(&sp, &a2);
        let bb = b2 + mm(&a2, &spt);
        let pb = mm(&sp, &b2);
        let dd = d2 + pb + pb.transpose() + mm(&pa, &spt);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a2);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&bb);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&bb.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&dd);
        out
    }
    /// Converts an `f64` transform to scalar `T`.
    pub fn cast_from(x: &Transform<f64>) -> Self {
        Transform {
            rot: x.rot.map(nalgebra::convert),
            trans: x.trans.map(nalgebra::convert),
        }
    }
}

/// A spatial inertia: mass, first moment and rotational inertia about the
/// frame origin (see module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia<T: RealField + Copy> {
    /// Mass, kg.
    pub mass: T,
    /// First moment `m c` (c: centre of mass in this frame), kg m.
    pub h: Vector3<T>,
    /// Rotational inertia about the frame origin, kg m².
    pub i_o: Matrix3<T>,
}

impl<T: RealField + Copy> Inertia<T> {
    /// Zero inertia.
    #[inline]
    pub fn zero() -> Self {
        Self {
            mass: T::zero(),
            h: Vector3::zeros(),
            i_o: Matrix3::zeros(),
        }
    }
    /// From mass, centre of mass `c` and rotational inertia about the centre
    /// of mass `i_c`, all in this frame.
    pub fn from_com(mass: T, c: Vector3<T>, i_c: Matrix3<T>) -> Self {
        let sc = skew(&c);
        Self {
            mass,
            h: c * mass,
            i_o: i_c - sc * sc * mass,
        }
    }
    /// `I v` (momentum of a body moving with twist `v`).
    #[inline]
    pub fn apply(&self, v: &Motion<T>) -> Force<T> {
        Force {
            lin: v.lin * self.mass - self.h.cross(&v.ang),
            ang: mv(&self.i_o, &v.ang) + self.h.cross(&v.lin),
        }
    }
    /// The 6×6 matrix in `[linear; angular]` order.
    pub fn to_matrix6(&self) -> Matrix6<T> {
        let sh = skew(&self.h);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sh));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&sh);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.i_o);
        m
    }
    /// Converts an `f64` inertia to scalar `T`.
    pub fn cast_from(x: &Inertia<f64>) -> Self {
        Inertia {
            mass: nalgebra::convert(x.mass),
            h: x.h.map(nalgebra::convert),
            i_o: x.i_o.map(nalgebra::convert),
        }
    }
}

impl<T: RealField + Copy> std::ops::Add for Inertia<T> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            i_o: self.i_o + o.i_o,
        }
    }
}

impl<T: RealField + Copy> std::ops::AddAssign for Inertia<T> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.mass += o.mass;
        self.h += o.h;
        self.i_o += o.i_o;
    }
}

/// Rotation about a unit axis by `angle` (Rodrigues).
#[inline]
pub fn axis_angle<T: RealField + Copy>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Matrix3::identity() + k * s + k * k * (T::one() - c)
}

/// URDF roll-pitch-yaw to a rotation matrix: `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_to_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rotation matrix of a unit quaternion `[x, y, z, w]`.
#[inline]
pub fn quat_to_matrix<T: RealField + Copy>(x: T, y: T, z: T, w: T) -> Matrix3<T> {
    let one = T::one();
    let two = one + one;
    Matrix3::new(
        one - two * (y * y + z * z),
        two * (x * y - w * z),
        two * (x * z + w * y),
        two * (x * y + w * z),
        one - two * (x * x + z * z),
        two * (y * z - w * x),
        two * (x * z - w * y),
        two * (y * z + w * x),
        one - two * (x * x + y * y),
    )
}

/// Unit quaternion `[x, y, z, w]` (with `w >= 0`) of a rotation matrix
/// (Shepperd's method).
pub fn matrix_to_quat<T: RealField + Copy>(r: &Matrix3<T>) -> [T; 4] {
    let one = T::one();
    let half: T = nalgebra::convert(0.5);
    let quarter: T = nalgebra::convert(0.25);
    let tr = r[(0, 0)] + r[(1, 1)] + r[(2, 2)];
    let q = if tr > r[(0, 0)] && tr > r[(1, 1)] && tr > r[(2, 2)] {
        let s = (one + tr).sqrt() * half;
        let k = quarter / s;
        [
            (r[(2, 1)] - r[(1, 2)]) * k,
            (r[(0, 2)] - r[(2, 0)]) * k,
            (r[(1, 0)] - r[(0, 1)]) * k,
            s,
        ]
    } else if r[(0, 0)] >= r[(1, 1)] && r[(0, 0)] >= r[(2, 2)] {
        let s = (one + r[(0, 0)] - r[(1, 1)] - r[(2, 2)]).sqrt() * half;
        let k = quarter / s;
        [
            s,
            (r[(0, 1)] + r[(1, 0)]) * k,
            (r[(0, 2)] + r[(2, 0)]) * k,
            (r[(2, 1)] - r[(1, 2)]) * k,
        ]
    } else if r[(1, 1)] >= r[(2, 2)] {
        let s = (one - r[(0, 0)] + r[(1, 1)] - r[(2, 2)]).sqrt() * half;
        let k = quarter / s;
        [
            (r[(0, 1)] + r[(1, 0)]) * k,
            s,
            (r[(1, 2)] + r[(2, 1)]) * k,
            (r[(0, 2)] - r[(2, 0)]) * k,
        ]
    } else {
        let s = (one - r[(0, 0)] - r[(1, 1)] + r[(2, 2)]).sqrt() * half;
        let k = quarter / s;
        [
            (r[(0, 2)] + r[(2, 0)]) * k,
            (r[(1, 2)] + r[(2, 1)]) * k,
            s,
            (r[(1, 0)] - r[(0, 1)]) * k,
        ]
    };
    if q[3] < T::zero() {
        [-q[0], -q[1], -q[2], -q[3]]
    } else {
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Transform<f64> {
        Transform::new(
            rpy_to_matrix([0.3, -0.7, 1.1]),
            Vector3::new(0.2, -0.5, 0.9),
        )
    }

    #[test]
    fn motion_and_force_transforms_match_6x6_matrices() {
        let x = sample();
        let m = Motion {
            lin: Vector3::new(1.0, 2.0, -3.0),
            ang: Vector3::new(-0.5, 0.4, 0.8),
        };
        let f = Force {
            lin: Vector3::new(0.3, -1.0, 2.0),
            ang: Vector3::new(1.5, 0.1, -0.2),
        };
        // Power is frame independent.
        let pa = x.act_motion(&m).dot(&x.act_force(&f));
        assert!((pa - m.dot(&f)).abs() < 1e-12);
        let back = x.inv_act_motion(&x.act_motion(&m));
        assert!((back.to_vector() - m.to_vector()).norm() < 1e-12);
        let back = x.inv_act_force(&x.act_force(&f));
        assert!((back.to_vector() - f.to_vector()).norm() < 1e-12);
    }

    #[test]
    fn inertia_transform_agrees_with_matrix_form() {
        let x = sample();
        let i = Inertia::from_com(
            2.0,
            Vector3::new(0.1, 0.2, -0.3),
            Matrix3::new(0.5, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.3),
        );
        let moved = x.act_inertia(&i).to_matrix6();
        let by_matrix = x.act_matrix6(&i.to_matrix6());
        assert!((moved - by_matrix).norm() < 1e-12, "{moved} {by_matrix}");
        // Momentum transforms as a force: X* (I v) = (X I) (X v).
        let v = Motion {
            lin: Vector3::new(0.3, 0.2, 0.1),
            ang: Vector3::new(-1.0, 0.5, 2.0),
        };
        let lhs = x.act_force(&i.apply(&v));
        let rhs = x.act_inertia(&i).apply(&x.act_motion(&v));
        assert!((lhs.to_vector() - rhs.to_vector()).norm() < 1e-12);
    }

    #[test]
    fn quaternion_round_trip() {
        for rpy in [[0.3, -0.7, 1.1], [3.1, 0.2, -3.0], [0.0, 1.5, 0.0]] {
            let r = rpy_to_matrix(rpy);
            let [x, y, z, w] = matrix_to_quat(&r);
            assert!((x * x + y * y + z * z + w * w - 1.0).abs() < 1e-14);
            assert!((quat_to_matrix(x, y, z, w) - r).norm() < 1e-14);
        }
    }
}
