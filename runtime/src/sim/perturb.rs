//! Model errors for the simulator, read from a TOML file:
//!
//! ```toml
//! [[link]]
//! name = "torso"
//! mass_scale = 1.2            # multiplies mass and rotational inertia
//! com_offset = [0.0, 0.02, 0.0]  # shifts the CoM (m, link frame)
//!
//! [joints]                    # defaults for every joint
//! backlash = 0.01             # total gear play (rad)
//! stiffness = 300.0           # link elasticity (Nm/rad); absent = rigid
//!
//! [[joint]]                   # per-joint values override the defaults
//! name = "l_hip_x"
//! backlash = 0.02
//! ```
//!
//! The paper (Sect. 6.1, 6.2) names these as the causes of the robot tilting
//! toward the swing leg: uncertain masses and centres of mass, gear
//! backlash and link elasticity. Mass and CoM errors change the simulated
//! model only (the walker keeps the nominal one). Backlash and elasticity
//! sit between the motor-side encoder and the link: under a joint torque
//! `tau` the link lags the encoder by `b/2 tanh(tau / tau_b) + tau / k`
//! (`tau_b` = 0.5 Nm smooths the play's reversal), so the PD loop sees the
//! setpoint reached while the link sags against the load. The motor side
//! is massless here, so `tau` is the joint torque low-passed with a 20 ms
//! time constant, which stands in for the rotor's dynamics; the loop
//! `tau -> lag -> PD` is stable for `kp / k < 1` and `kp b / (2 tau_b)`
//! of order one or less (use a stiffness above the PD gain).

use humanoid_dynamics::Model;
use humanoid_dynamics::spatial::skew;
use nalgebra::Vector3;
use serde::Deserialize;

/// Mass and CoM error of one link.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkError {
    /// URDF link name.
    pub name: String,
    /// Factor on mass and rotational inertia (1 = nominal).
    #[serde(default = "one")]
    pub mass_scale: f64,
    /// CoM shift in the link frame (m).
    #[serde(default)]
    pub com_offset: [f64; 3],
}

fn one() -> f64 {
    1.0
}

/// Gear and link compliance of a joint.
#[derive(Clone, Debug, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointError {
    /// URDF joint name (ignored in the `[joints]` defaults).
    #[serde(default)]
    pub name: String,
    /// Total backlash (rad).
    pub backlash: Option<f64>,
    /// Link elasticity (Nm/rad).
    pub stiffness: Option<f64>,
}

/// A perturbation file.
#[derive(Clone, Debug, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Perturbation {
    /// Link mass and CoM errors.
    #[serde(default)]
    pub link: Vec<LinkError>,
    /// Defaults for every joint.
    #[serde(default)]
    pub joints: JointError,
    /// Per-joint values.
    #[serde(default)]
    pub joint: Vec<JointError>,
}

/// Smoothing torque of the backlash reversal (Nm).
pub const BACKLASH_SMOOTHING: f64 = 0.5;

/// Time constant of the torque filter driving the encoder lag (s).
pub const LAG_TIME_CONSTANT: f64 = 0.02;

impl Perturbation {
    /// Parses a perturbation file's text.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let p: Self = toml::from_str(text).map_err(|e| e.to_string())?;
        for l in &p.link {
            let finite = l.mass_scale.is_finite() && l.com_offset.iter().all(|c| c.is_finite());
            if !finite || l.mass_scale <= 0.0 {
                return Err(format!("link {}: invalid mass_scale or com_offset", l.name));
            }
        }
        for j in p.joint.iter().chain(std::iter::once(&p.joints)) {
            if j.backlash.is_some_and(|b| !(b.is_finite() && b >= 0.0))
                || j.stiffness.is_some_and(|k| !(k.is_finite() && k > 0.0))
            {
                return Err(format!("joint {:?}: invalid backlash or stiffness", j.name));
            }
        }
        Ok(p)
    }

    /// (backlash rad, stiffness Nm/rad or infinity) of joint `name`.
    pub fn compliance(&self, name: &str) -> (f64, f64) {
        let j = self.joint.iter().find(|j| j.name == name);
        let b = j
            .and_then(|j| j.backlash)
            .or(self.joints.backlash)
            .unwrap_or(0.0);
        let k = j
            .and_then(|j| j.stiffness)
            .or(self.joints.stiffness)
            .unwrap_or(f64::INFINITY);
        (b, k)
    }

    /// Applies the link errors to `model` (body inertias and total mass).
    pub fn apply(&self, model: &mut Model) -> Result<(), String> {
        for e in &self.link {
            let id = model
                .link_id(&e.name)
                .ok_or_else(|| format!("perturbation names unknown link {}", e.name))?;
            let link = model.links[id.0].clone();
            let old = link.inertia;
            if old.mass <= 0.0 {
                return Err(format!("link {} has no mass to perturb", e.name));
            }
            let c = old.h / old.mass;
            let sc = skew(&c);
            let i_c = old.i_o + sc * sc * old.mass;
            let mass = old.mass * e.mass_scale;
            let c2 = c + Vector3::from(e.com_offset);
            let sc2 = skew(&c2);
            let new = humanoid_dynamics::spatial::Inertia {
                mass,
                h: c2 * mass,
                i_o: i_c * e.mass_scale - sc2 * sc2 * mass,
            };
            let d_old = link.placement.act_inertia(&old);
            let d_new = link.placement.act_inertia(&new);
            let body = &mut model.bodies[link.body.0].inertia;
            body.mass += d_new.mass - d_old.mass;
            body.h += d_new.h - d_old.h;
            body.i_o += d_new.i_o - d_old.i_o;
            model.links[id.0].inertia = new;
            model.total_mass += mass - old.mass;
        }
        Ok(())
    }
}

/// Link lag behind the encoder (rad) under joint torque `tau` (Nm) for
/// backlash `b` (rad) and stiffness `k` (Nm/rad).
pub fn compliance_lag(tau: f64, backlash: f64, stiffness: f64) -> f64 {
    0.5 * backlash * (tau / BACKLASH_SMOOTHING).tanh() + tau / stiffness
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_defaults_and_overrides() {
        let p = Perturbation::from_toml(
            "[[link]]\nname = \"torso\"\nmass_scale = 1.5\n[joints]\nbacklash = 0.01\n[[joint]]\nname = \"k\"\nbacklash = 0.03\nstiffness = 100.0\n",
        )
        .expect("parse");
        assert_eq!(p.compliance("k"), (0.03, 100.0));
        assert_eq!(p.compliance("other"), (0.01, f64::INFINITY));
        assert_eq!(p.link[0].com_offset, [0.0; 3]);
        assert!(Perturbation::from_toml("[[link]]\nname = \"a\"\nmass_scale = -1.0\n").is_err());
        assert!(Perturbation::from_toml("bogus = 1\n").is_err());
    }

    #[test]
    fn lag_is_half_the_play_plus_the_spring() {
        assert!((compliance_lag(20.0, 0.02, 200.0) - (0.01 + 0.1)).abs() < 1e-9);
        assert_eq!(compliance_lag(0.0, 0.02, f64::INFINITY), 0.0);
    }
}
