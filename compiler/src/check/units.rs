//! Units and dimensions.
//!
//! A dimension is a vector of exponents over (length, mass, time, current,
//! angle). The angle is kept as its own base dimension (rather than SI's
//! dimensionless radian) so that `hold knee = 5 cm` is caught; a plain
//! number is accepted where an angle is expected (radians). Every unit
//! suffix has a scale to SI: `deg` = pi/180 rad, `%` = 0.01, `Nm` = kg m^2
//! s^-2, `ohm` = kg m^2 s^-3 A^-2, `V` = kg m^2 s^-3 A^-1.

/// Exponents of (m, kg, s, A, rad).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dim(pub [i8; 5]);

impl Dim {
    /// Dimensionless.
    pub const NONE: Dim = Dim([0, 0, 0, 0, 0]);
    /// m.
    pub const LENGTH: Dim = Dim([1, 0, 0, 0, 0]);
    /// s.
    pub const TIME: Dim = Dim([0, 0, 1, 0, 0]);
    /// rad.
    pub const ANGLE: Dim = Dim([0, 0, 0, 0, 1]);
    /// N.
    pub const FORCE: Dim = Dim([1, 1, -2, 0, 0]);
    /// N m.
    pub const TORQUE: Dim = Dim([2, 1, -2, 0, 0]);
    /// rad/s.
    pub const ANGULAR_VELOCITY: Dim = Dim([0, 0, -1, 0, 1]);
    /// m/s.
    pub const VELOCITY: Dim = Dim([1, 0, -1, 0, 0]);
    /// Hz = 1/s.
    pub const FREQUENCY: Dim = Dim([0, 0, -1, 0, 0]);
    /// ohm.
    pub const RESISTANCE: Dim = Dim([2, 1, -3, -2, 0]);
    /// V.
    pub const VOLTAGE: Dim = Dim([2, 1, -3, -1, 0]);
    /// A.
    pub const CURRENT: Dim = Dim([0, 0, 0, 1, 0]);
    /// N m / A.
    pub const TORQUE_CONSTANT: Dim = Dim([2, 1, -2, -1, 0]);
    /// Moment of inertia (kg m²).
    pub const INERTIA: Dim = Dim([2, 1, 0, 0, 0]);
    /// N m / rad.
    pub const ROT_STIFFNESS: Dim = Dim([2, 1, -2, 0, -1]);
    /// N m s / rad.
    pub const ROT_DAMPING: Dim = Dim([2, 1, -1, 0, -1]);
    /// N / m.
    pub const LIN_STIFFNESS: Dim = Dim([0, 1, -2, 0, 0]);
    /// N s / m.
    pub const LIN_DAMPING: Dim = Dim([0, 1, -1, 0, 0]);

    /// Product.
    pub fn times(self, o: Dim) -> Dim {
        let mut r = self.0;
        for (a, b) in r.iter_mut().zip(o.0) {
            *a = a.saturating_add(b);
        }
        Dim(r)
    }
    /// Quotient.
    pub fn over(self, o: Dim) -> Dim {
        let mut r = self.0;
        for (a, b) in r.iter_mut().zip(o.0) {
            *a = a.saturating_sub(b);
        }
        Dim(r)
    }
    /// Integer power.
    pub fn pow(self, n: i8) -> Dim {
        Dim(self.0.map(|a| a.saturating_mul(n)))
    }
    /// True if dimensionless or a pure angle (what sin/cos accept).
    pub fn is_angle_like(self) -> bool {
        self == Dim::NONE || self == Dim::ANGLE
    }

    /// A name a user knows.
    pub fn describe(self) -> String {
        let named = [
            (Dim::NONE, "a plain number"),
            (Dim::LENGTH, "a length (m)"),
            (Dim::TIME, "a time (s)"),
            (Dim::ANGLE, "an angle (rad)"),
            (Dim::FORCE, "a force (N)"),
            (Dim::TORQUE, "a torque (Nm)"),
            (Dim::ANGULAR_VELOCITY, "an angular velocity (rad/s)"),
            (Dim::VELOCITY, "a velocity (m/s)"),
            (Dim::FREQUENCY, "a frequency (Hz)"),
            (Dim::RESISTANCE, "a resistance (ohm)"),
            (Dim::VOLTAGE, "a voltage (V)"),
            (Dim::CURRENT, "a current (A)"),
            (Dim::TORQUE_CONSTANT, "a torque constant (Nm/A)"),
            (Dim::INERTIA, "a moment of inertia (kg*m^2)"),
            (Dim::ROT_STIFFNESS, "a stiffness (Nm/rad)"),
            (Dim::ROT_DAMPING, "a damping (Nm*s/rad)"),
            (Dim::LIN_STIFFNESS, "a stiffness (N/m)"),
            (Dim::LIN_DAMPING, "a damping (N*s/m)"),
            (Dim([0, 1, 0, 0, 0]), "a mass (kg)"),
            (Dim([2, 1, -3, 0, 0]), "a power (W)"),
        ];
        if let Some((_, n)) = named.iter().find(|(d, _)| *d == self) {
            return n.to_string();
        }
        let names = ["m", "kg", "s", "A", "rad"];
        let parts: Vec<String> = self
            .0
            .iter()
            .zip(names)
            .filter(|(e, _)| **e != 0)
            .map(|(e, n)| {
                if *e == 1 {
                    n.to_string()
                } else {
                    format!("{n}^{e}")
                }
            })
            .collect();
        format!("a quantity in {}", parts.join(" "))
    }
}

/// Scale to SI and dimension of one unit atom.
fn atom(name: &str) -> Option<(f64, Dim)> {
    Some(match name {
        "m" => (1.0, Dim::LENGTH),
        "cm" => (0.01, Dim::LENGTH),
        "mm" => (0.001, Dim::LENGTH),
        "rad" => (1.0, Dim::ANGLE),
        "deg" => (std::f64::consts::PI / 180.0, Dim::ANGLE),
        "s" => (1.0, Dim::TIME),
        "ms" => (0.001, Dim::TIME),
        "Hz" => (1.0, Dim::FREQUENCY),
        "N" => (1.0, Dim::FORCE),
        "Nm" => (1.0, Dim::TORQUE),
        "kg" => (1.0, Dim([0, 1, 0, 0, 0])),
        "g" => (0.001, Dim([0, 1, 0, 0, 0])),
        "ohm" => (1.0, Dim::RESISTANCE),
        "V" => (1.0, Dim::VOLTAGE),
        "A" => (1.0, Dim::CURRENT),
        "mA" => (0.001, Dim::CURRENT),
        "W" => (1.0, Dim([2, 1, -3, 0, 0])),
        "J" => (1.0, Dim::TORQUE),
        "%" => (0.01, Dim::NONE),
        _ => return None,
    })
}

/// Scale and dimension of a unit as the grammar accepts it
/// (`atom(^n)? ((*|/) atom(^n)?)*`).
pub fn unit(text: &str) -> Option<(f64, Dim)> {
    let mut scale = 1.0;
    let mut dim = Dim::NONE;
    let mut rest = text;
    let mut divide = false;
    loop {
        let end = rest.find(['*', '/']).unwrap_or(rest.len());
        let factor = &rest[..end];
        let (name, power) = match factor.split_once('^') {
            Some((n, p)) => (n, p.parse::<i8>().ok()?),
            None => (factor, 1),
        };
        let (s, d) = atom(name)?;
        let (s, d) = (s.powi(i32::from(power)), d.pow(power));
        if divide {
            scale /= s;
            dim = dim.over(d);
        } else {
            scale *= s;
            dim = dim.times(d);
        }
        if end == rest.len() {
            return Some((scale, dim));
        }
        divide = rest.as_bytes()[end] == b'/';
        rest = &rest[end + 1..];
    }
}
