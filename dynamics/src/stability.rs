//! Postural stability points: ZMP, per-foot centre of pressure, FRI.
//!
//! All three are the point of a ground plane at which a given contact wrench
//! has no moment about the in-plane axes. A wrench `(f, n_O)` (force `f`,
//! moment `n_O` about a point `O`) has the moment `n_P = n_O + (O - P) x f`
//! about another point `P`. With the plane through `P0` with unit normal `e`
//! and in-plane axes `e1`, `e2`, the point `P = P0 + s e1 + t e2` with
//! `e1 . n_P = e2 . n_P = 0` is, writing `r = O - P0` and `f_n = e . f`:
//!
//! ```text
//! s = -(e2 . n_P0) / f_n,   t = (e1 . n_P0) / f_n,   n_P0 = n_O + r x f.
//! ```
//!
//! For the world ground (`e = z`, `P0 = 0`) and a wrench taken at a point
//! `p_r = [p_rx, p_ry, 0]` this is the paper's eq. (3),
//!
//! ```text
//! p_f = [p_rx - N_y / F_z,  p_ry + N_x / F_z,  0],
//! ```
//!
//! which is the foot-rotation indicator when `(N, F)` is the wrench the
//! ground must exert to keep the foot stationary (the contact wrench that
//! [`crate::contact`] computes with the foot held), and the centre of
//! pressure when `(N, F)` is the wrench the ground actually exerts. The two
//! coincide while the point lies under the sole; the CoP can never leave
//! the sole, the FRI can, and how far it leaves tells how strongly the foot
//! tends to tip ([`fri_margin`]). The ZMP is the same construction applied to
//! the net wrench of all contacts (with several feet it lies in the convex
//! hull of the supports; a foot's FRI may leave its sole while the ZMP does
//! not, which is why the paper constrains the FRI per foot).
//!
//! Forces and moments are in world axes (z up) and in newtons and newton
//! metres. A vanishing normal force (`|f_n| <= eps`) has no pressure point;
//! the functions return `None` then rather than dividing by zero.

use nalgebra::{RealField, Vector2, Vector3};

/// A contact wrench: force and moment about a stated point, world axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench<T: RealField + Copy> {
    /// Force (N), world axes.
    pub force: Vector3<T>,
    /// Moment (N m) about [`Wrench::point`], world axes.
    pub moment: Vector3<T>,
    /// Point the moment is taken about (m), world frame.
    pub point: Vector3<T>,
}

impl<T: RealField + Copy> Wrench<T> {
    /// A wrench `force`, `moment` with the moment taken about `point` (all
    /// world frame).
    pub fn new(force: Vector3<T>, moment: Vector3<T>, point: Vector3<T>) -> Self {
        Self {
            force,
            moment,
            point,
        }
    }

    /// The same wrench with its moment taken about `p` (world frame):
    /// `n_p = n_O + (O - p) x f`.
    pub fn at(&self, p: Vector3<T>) -> Self {
        Self {
            force: self.force,
            moment: self.moment + (self.point - p).cross(&self.force),
            point: p,
        }
    }

    /// Sum of wrenches, with the moment about `p` (world frame). An empty
    /// iterator gives the zero wrench.
    pub fn sum<'a>(wrenches: impl IntoIterator<Item = &'a Self>, p: Vector3<T>) -> Self
    where
        T: 'a,
    {
        let mut total = Self::new(Vector3::zeros(), Vector3::zeros(), p);
        for w in wrenches {
            let wp = w.at(p);
            total.force += wp.force;
            total.moment += wp.moment;
        }
        total
    }
}

/// The point of the plane through `plane_point` with unit normal `normal`
/// where `w` has no moment about the in-plane axes (world frame, m). `None`
/// when `|normal . f| <= eps`.
pub fn pressure_point_on_plane<T: RealField + Copy>(
    w: &Wrench<T>,
    plane_point: Vector3<T>,
    normal: Vector3<T>,
    eps: T,
) -> Option<Vector3<T>> {
    let e = normal.normalize();
    let f_n = e.dot(&w.force);
    if f_n.abs() <= eps {
        return None;
    }
    // In-plane axes: any orthonormal pair with e1 x e2 = e.
    let helper = if e.x.abs() < convert(0.9) {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = e.cross(&helper).normalize();
    let e2 = e.cross(&e1);
    let n0 = w.at(plane_point).moment;
    let s = -e2.dot(&n0) / f_n;
    let t = e1.dot(&n0) / f_n;
    Some(plane_point + e1 * s + e2 * t)
}

/// Paper eq. (3): FRI (or CoP) of one foot on the ground plane `z = 0`.
///
/// `n` and `f` are the moment (N m) and force (N) of the foot's contact
/// wrench, world axes, with the moment about `p_r = [p_rx, p_ry, 0]` (m);
/// only `p_r.x`, `p_r.y` are read. Returns `[p_rx - N_y/F_z, p_ry + N_x/F_z,
/// 0]`, or `None` when `|F_z| <= eps`.
pub fn fri<T: RealField + Copy>(
    n: &Vector3<T>,
    f: &Vector3<T>,
    p_r: &Vector3<T>,
    eps: T,
) -> Option<Vector3<T>> {
    if f.z.abs() <= eps {
        return None;
    }
    Some(Vector3::new(
        p_r.x - n.y / f.z,
        p_r.y + n.x / f.z,
        T::zero(),
    ))
}

/// Eq. (3) for a foot wrench taken about any point (e.g. a contact origin
/// of [`crate::contact::contact_wrenches`]): the moment is first moved to
/// the reference point `p_r` below that point on the ground `z = ground_z`,
/// then `p_f = [p_rx - N_y/F_z, p_ry + N_x/F_z, ground_z]` (world frame, m).
/// `None` when `|F_z| <= eps`.
pub fn fri_of_wrench<T: RealField + Copy>(
    w: &Wrench<T>,
    ground_z: T,
    eps: T,
) -> Option<Vector3<T>> {
    let p_r = Vector3::new(w.point.x, w.point.y, ground_z);
    let at = w.at(p_r);
    fri(&at.moment, &at.force, &p_r, eps).map(|p| Vector3::new(p.x, p.y, ground_z))
}

/// Zero-moment point of the net contact wrench on the horizontal plane
/// `z = ground_z` (world frame, m): the sum of `wrenches` (world axes, each
/// about its own point) reduced to the point where its horizontal moment
/// vanishes. `None` when the net vertical force is within `eps` of zero.
pub fn zmp<T: RealField + Copy>(wrenches: &[Wrench<T>], ground_z: T, eps: T) -> Option<Vector3<T>> {
    let origin = Vector3::new(T::zero(), T::zero(), ground_z);
    let net = Wrench::sum(wrenches.iter(), origin);
    pressure_point_on_plane(&net, origin, Vector3::z(), eps)
}

/// Zero-moment point from the motion instead of the contact forces: with
/// total mass `mass` (kg), CoM `c` (m, world), rate of linear momentum
/// `dl` (N), rate of angular momentum about the CoM `dk` (N m) and gravity
/// `g` (m/s², e.g. the model's `[0, 0, -9.81]`), world axes, the ground must
/// supply `f = dl - m g`, `n_c = dk`. Returns the ZMP of that wrench on
/// `z = ground_z`, or `None` when its vertical force is within `eps` of zero
/// (free fall).
pub fn zmp_from_momentum_rate<T: RealField + Copy>(
    mass: T,
    c: &Vector3<T>,
    dl: &Vector3<T>,
    dk: &Vector3<T>,
    g: &Vector3<T>,
    ground_z: T,
    eps: T,
) -> Option<Vector3<T>> {
    let w = Wrench::new(dl - g * mass, *dk, *c);
    zmp(&[w], ground_z, eps)
}

/// Centre of pressure of one foot on its own sole plane: the sole passes
/// through `sole_point` with unit normal `sole_normal` (world frame; the
/// normal points out of the ground, into the foot). `w` is the wrench the
/// ground exerts on the foot. `None` when the normal force is within `eps`
/// of zero (the foot is unloaded).
pub fn foot_cop<T: RealField + Copy>(
    w: &Wrench<T>,
    sole_point: Vector3<T>,
    sole_normal: Vector3<T>,
    eps: T,
) -> Option<Vector3<T>> {
    pressure_point_on_plane(w, sole_point, sole_normal, eps)
}

/// Signed distance (m) from a point `p` of the ground plane to the boundary
/// of a rectangular sole centred at `centre` (x, y), with half-lengths
/// `half_x`, `half_y` along axes rotated by `yaw` (rad) about z: negative
/// inside, zero on the boundary, positive outside. Used with [`fri`] as the
/// paper's FRI constraint (the FRI under the foot surface) and its
/// postural-stability measure.
pub fn fri_margin<T: RealField + Copy>(
    p: &Vector3<T>,
    centre: &Vector2<T>,
    yaw: T,
    half_x: T,
    half_y: T,
) -> T {
    let (s, c) = yaw.sin_cos();
    let dx = p.x - centre.x;
    let dy = p.y - centre.y;
    // Point in sole axes.
    let u = (c * dx + s * dy).abs() - half_x;
    let v = (-s * dx + c * dy).abs() - half_y;
    let zero = T::zero();
    if u <= zero && v <= zero {
        u.max(v)
    } else {
        let uo = u.max(zero);
        let vo = v.max(zero);
        (uo * uo + vo * vo).sqrt()
    }
}

fn convert<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}
