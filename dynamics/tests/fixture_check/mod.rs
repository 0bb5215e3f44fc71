//! Checks a reference fixture (format `humanoid-dynamics-fixture/1`, see
//! `tests/data/fixtures/dynamics/README.md`) against this crate. Shared by
//! `tests/fixtures.rs` and `examples/verify_fixture.rs`.
//!
//! Error measure per quantity and case: `abs = max_k |x_k − ref_k|` over the
//! quantity's components and `rel = abs / max(max_k |ref_k|, 1e-300)`
//! (normwise relative error); a quantity's line reports the largest of each
//! over all cases. Poses pass when `abs <= 1e-10`, everything else when
//! `rel <= 1e-9`.

use std::path::Path;

use humanoid_dynamics::model::BodyJoint;
use humanoid_dynamics::{Data, Model, ModelOptions, RootJoint};
use humanoid_dynamics::{aba, com, crba, energy, kinematics, rnea};
use nalgebra::{DVector, Matrix3, Vector3};
use serde_json::Value;

/// Tolerance kind of a quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tolerance {
    /// `abs <= 1e-10`.
    Absolute,
    /// `rel <= 1e-9`.
    Relative,
}

/// One quantity's largest errors over all cases.
#[derive(Debug, Clone)]
pub struct Line {
    /// Quantity name.
    pub name: String,
    /// Largest absolute error.
    pub abs: f64,
    /// Largest normwise relative error.
    pub rel: f64,
    /// Which bound applies.
    pub tol: Tolerance,
    /// Number of compared values.
    pub count: usize,
}

impl Line {
    /// Whether the quantity is within tolerance.
    pub fn pass(&self) -> bool {
        match self.tol {
            Tolerance::Absolute => self.abs <= 1e-10,
            Tolerance::Relative => self.rel <= 1e-9,
        }
    }
}

#[derive(Default)]
struct Report {
    lines: Vec<Line>,
}

impl Report {
    fn add(&mut self, name: &str, tol: Tolerance, got: &[f64], want: &[f64]) {
        let abs = got
            .iter()
            .zip(want)
            .map(|(a, b)| (a - b).abs())
            .fold(
                0.0,
                |m: f64, e| if e.is_nan() { f64::INFINITY } else { m.max(e) },
            );
        let abs = if got.len() == want.len() {
            abs
        } else {
            f64::INFINITY
        };
        let scale = want.iter().fold(0.0f64, |m, b| m.max(b.abs())).max(1e-300);
        let rel = abs / scale;
        match self.lines.iter_mut().find(|l| l.name == name) {
            Some(l) => {
                l.abs = l.abs.max(abs);
                l.rel = l.rel.max(rel);
                l.count += want.len();
            }
            None => self.lines.push(Line {
                name: name.to_string(),
                abs,
                rel,
                tol,
                count: want.len(),
            }),
        }
    }
}

fn num(v: &Value, what: &str) -> Result<f64, String> {
    v.as_f64()
        .ok_or_else(|| format!("{what}: expected a number"))
}

/// The three entries of the array `v`, each read by `item` (`items` names
/// them in the message when `v` is not an array of three).
fn triple<T>(
    v: &Value,
    what: &str,
    items: &str,
    item: impl Fn(&Value, &str) -> Result<T, String>,
) -> Result<[T; 3], String> {
    match v.as_array().map(Vec::as_slice) {
        Some([a, b, c]) => Ok([item(a, what)?, item(b, what)?, item(c, what)?]),
        _ => Err(format!("{what}: expected an array of 3 {items}")),
    }
}

fn vec3(v: &Value, what: &str) -> Result<Vector3<f64>, String> {
    triple(v, what, "numbers", num).map(Vector3::from)
}

fn mat3(v: &Value, what: &str) -> Result<Matrix3<f64>, String> {
    let rows = triple(v, what, "rows", vec3)?;
    Ok(Matrix3::from_rows(&rows.map(|r| r.transpose())))
}

fn field<'a>(v: &'a Value, key: &str, what: &str) -> Result<&'a Value, String> {
    v.get(key).ok_or_else(|| format!("{what}: missing `{key}`"))
}

fn obj<'a>(v: &'a Value, what: &str) -> Result<&'a serde_json::Map<String, Value>, String> {
    v.as_object()
        .ok_or_else(|| format!("{what}: expected an object"))
}

/// Fills `out[v_index(name)] = value` for every `name: value` of `map`.
fn by_name(
    model: &Model,
    map: &Value,
    what: &str,
    out: &mut DVector<f64>,
    use_q: bool,
) -> Result<(), String> {
    for (name, value) in obj(map, what)? {
        let j = model
            .joint_id(name)
            .ok_or_else(|| format!("{what}: unknown joint `{name}`"))?;
        let idx = if use_q {
            model.q_index(j)
        } else {
            model.v_index(j)
        }
        .ok_or_else(|| format!("{what}: joint `{name}` is not a coordinate"))?;
        out[idx] = num(value, what)?;
    }
    Ok(())
}

/// Values of `vec` at the v indices of the joints named in `map`, in the
/// map's order, and the reference values.
fn pick(
    model: &Model,
    map: &Value,
    what: &str,
    vec: &DVector<f64>,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut got = Vec::new();
    let mut want = Vec::new();
    for (name, value) in obj(map, what)? {
        let j = model
            .joint_id(name)
            .ok_or_else(|| format!("{what}: unknown joint `{name}`"))?;
        let idx = model
            .v_index(j)
            .ok_or_else(|| format!("{what}: joint `{name}` is not a coordinate"))?;
        got.push(vec[idx]);
        want.push(num(value, what)?);
    }
    Ok((got, want))
}

/// Runs every case of the fixture at `path`; returns the per-quantity lines.
pub fn check(path: &Path) -> Result<Vec<Line>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let fx: Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let urdf_rel = field(&fx, "urdf", "fixture")?
        .as_str()
        .ok_or("fixture: `urdf` is not a string")?;
    let urdf = path.parent().unwrap_or(Path::new(".")).join(urdf_rel);
    let root = match field(&fx, "root", "fixture")?.as_str() {
        Some("floating") => RootJoint::Floating,
        Some("fixed") => RootJoint::Fixed,
        other => return Err(format!("fixture: unsupported root {other:?}")),
    };
    let g = vec3(field(&fx, "gravity", "fixture")?, "gravity")?;
    let opts = ModelOptions {
        root,
        held: Vec::new(),
        gravity: [g.x, g.y, g.z],
    };
    let model = Model::from_urdf_file(&urdf, &opts).map_err(|e| e.to_string())?;
    let mut data = Data::<f64>::new(&model);
    let cases = field(&fx, "cases", "fixture")?
        .as_array()
        .ok_or("fixture: `cases` is not an array")?;
    let mut rep = Report::default();
    for (ci, case) in cases.iter().enumerate() {
        let what = format!("case {ci}");
        check_case(&model, &mut data, case, &what, &mut rep)?;
    }
    Ok(rep.lines)
}

/// A case's state: `q` (nq), `v` (nv) and the root rotation `R_WB`.
struct State {
    q: DVector<f64>,
    v: DVector<f64>,
    r_wb: Matrix3<f64>,
}

/// Reads the state of a case.
fn state(model: &Model, case: &Value, what: &str) -> Result<State, String> {
    let mut q = model.neutral::<f64>();
    let mut v = DVector::zeros(model.nv);
    by_name(model, field(case, "q", what)?, what, &mut q, true)?;
    by_name(model, field(case, "v", what)?, what, &mut v, false)?;
    let mut r = Matrix3::identity();
    if model.root == RootJoint::Floating {
        let p = vec3(field(case, "base_position", what)?, what)?;
        r = mat3(field(case, "base_rotation", what)?, what)?;
        model.set_floating_root(&mut q, &p, &r);
        let lv = r.transpose() * vec3(field(case, "base_linear_velocity", what)?, what)?;
        let av = r.transpose() * vec3(field(case, "base_angular_velocity", what)?, what)?;
        for k in 0..3 {
            v[k] = lv[k];
            v[3 + k] = av[k];
        }
    }
    Ok(State { q, v, r_wb: r })
}

fn check_case(
    model: &Model,
    data: &mut Data<f64>,
    case: &Value,
    what: &str,
    rep: &mut Report,
) -> Result<(), String> {
    let State { q, v, r_wb } = state(model, case, what)?;
    let exp = field(case, "expected", what)?;

    kinematics::forward_kinematics_velocity(model, data, &q, &v);
    kinematics::link_poses(model, data);
    for (name, pose) in obj(field(exp, "link_poses", what)?, what)? {
        let l = model
            .link_id(name)
            .ok_or_else(|| format!("{what}: unknown link `{name}`"))?;
        let x = &data.link_pose[l.0];
        let p = vec3(field(pose, "position", what)?, what)?;
        let r = mat3(field(pose, "rotation", what)?, what)?;
        rep.add(
            "link_position",
            Tolerance::Absolute,
            x.trans.as_slice(),
            p.as_slice(),
        );
        rep.add(
            "link_rotation",
            Tolerance::Absolute,
            x.rot.as_slice(),
            r.as_slice(),
        );
    }
    for (name, vel) in obj(field(exp, "link_velocities", what)?, what)? {
        let l = model
            .link_id(name)
            .ok_or_else(|| format!("{what}: unknown link `{name}`"))?;
        let (lin, ang) = kinematics::link_velocity(model, data, l);
        let wl = vec3(field(vel, "linear", what)?, what)?;
        let wa = vec3(field(vel, "angular", what)?, what)?;
        rep.add(
            "link_linear_velocity",
            Tolerance::Relative,
            lin.as_slice(),
            wl.as_slice(),
        );
        rep.add(
            "link_angular_velocity",
            Tolerance::Relative,
            ang.as_slice(),
            wa.as_slice(),
        );
    }

    // The fixtures' fixed root "is the world": its centre of mass is that
    // of the links moving relative to it (their `mass` is the total).
    let c = com::moving_center_of_mass(model, data, &q);
    let want = vec3(field(exp, "com", what)?, what)?;
    rep.add("com", Tolerance::Relative, c.as_slice(), want.as_slice());
    let want = num(field(exp, "mass", what)?, what)?;
    rep.add("mass", Tolerance::Relative, &[model.total_mass], &[want]);
    let ke = energy::kinetic_energy(model, data, &q, &v);
    rep.add(
        "kinetic_energy",
        Tolerance::Relative,
        &[ke],
        &[num(field(exp, "kinetic_energy", what)?, what)?],
    );
    // Likewise the potential energy of a fixed root counts the moving
    // links only (the world-welded ones add a constant).
    let mut pe = energy::potential_energy(model, data, &q);
    if model.root == RootJoint::Fixed {
        let welded: f64 = model
            .bodies
            .iter()
            .filter(|b| b.joint == BodyJoint::Fixed)
            .map(|b| b.inertia.mass)
            .sum();
        pe = -(model.total_mass - welded) * model.gravity.dot(&c);
    }
    rep.add(
        "potential_energy",
        Tolerance::Relative,
        &[pe],
        &[num(field(exp, "potential_energy", what)?, what)?],
    );

    let jm = field(exp, "joint_mass_matrix", what)?;
    let names = field(jm, "joints", what)?
        .as_array()
        .ok_or_else(|| format!("{what}: joint_mass_matrix.joints is not an array"))?;
    let mut idx = Vec::with_capacity(names.len());
    for n in names {
        let n = n
            .as_str()
            .ok_or_else(|| format!("{what}: joint name is not a string"))?;
        let j = model
            .joint_id(n)
            .ok_or_else(|| format!("{what}: unknown joint `{n}`"))?;
        idx.push(
            model
                .v_index(j)
                .ok_or_else(|| format!("{what}: joint `{n}` is not a coordinate"))?,
        );
    }
    let m = crba::crba(model, data, &q);
    let rows = field(jm, "matrix", what)?
        .as_array()
        .ok_or_else(|| format!("{what}: joint_mass_matrix.matrix is not an array"))?;
    let (mut got, mut want) = (Vec::new(), Vec::new());
    for (r, row) in rows.iter().enumerate() {
        let row = row
            .as_array()
            .ok_or_else(|| format!("{what}: matrix row is not an array"))?;
        for (c, x) in row.iter().enumerate() {
            let (Some(&ri), Some(&ci)) = (idx.get(r), idx.get(c)) else {
                return Err(format!(
                    "{what}: joint_mass_matrix has more rows/columns than joints"
                ));
            };
            got.push(m[(ri, ci)]);
            want.push(num(x, what)?);
        }
    }
    rep.add("joint_mass_matrix", Tolerance::Relative, &got, &want);

    let floating = model.root == RootJoint::Floating;
    let nu = Vector3::new(v[0], v[1], v[2]);
    let om = Vector3::new(v[3], v[4], v[5]);

    let fd = field(exp, "forward_dynamics", what)?;
    let mut tau = DVector::zeros(model.nv);
    by_name(model, field(fd, "tau", what)?, what, &mut tau, false)?;
    let qdd = aba::aba(model, data, &q, &v, &tau).clone();
    let (got, want) = pick(model, field(fd, "qdd", what)?, what, &qdd)?;
    rep.add("forward_dynamics.qdd", Tolerance::Relative, &got, &want);
    if floating {
        // Classical world accelerations from body-coordinate v̇:
        // p̈ = R (ν̇ + ω × ν), ω̇_W = R ω̇_B.
        let nud = Vector3::new(qdd[0], qdd[1], qdd[2]);
        let omd = Vector3::new(qdd[3], qdd[4], qdd[5]);
        let lin = r_wb * (nud + om.cross(&nu));
        let ang = r_wb * omd;
        let wl = vec3(field(fd, "base_linear_acceleration", what)?, what)?;
        let wa = vec3(field(fd, "base_angular_acceleration", what)?, what)?;
        rep.add(
            "forward_dynamics.base_linear_acceleration",
            Tolerance::Relative,
            lin.as_slice(),
            wl.as_slice(),
        );
        rep.add(
            "forward_dynamics.base_angular_acceleration",
            Tolerance::Relative,
            ang.as_slice(),
            wa.as_slice(),
        );
    }

    let id = field(exp, "inverse_dynamics", what)?;
    let mut a = DVector::zeros(model.nv);
    by_name(model, field(id, "qdd", what)?, what, &mut a, false)?;
    if floating {
        let pdd = vec3(field(id, "base_linear_acceleration", what)?, what)?;
        let wd = vec3(field(id, "base_angular_acceleration", what)?, what)?;
        let nud = r_wb.transpose() * pdd - om.cross(&nu);
        let omd = r_wb.transpose() * wd;
        for k in 0..3 {
            a[k] = nud[k];
            a[3 + k] = omd[k];
        }
    }
    let tau = rnea::rnea(model, data, &q, &v, &a).clone();
    let (got, want) = pick(model, field(id, "tau", what)?, what, &tau)?;
    rep.add("inverse_dynamics.tau", Tolerance::Relative, &got, &want);
    if floating {
        let f = r_wb * Vector3::new(tau[0], tau[1], tau[2]);
        let n = r_wb * Vector3::new(tau[3], tau[4], tau[5]);
        let wf = vec3(field(id, "base_force", what)?, what)?;
        let wn = vec3(field(id, "base_torque", what)?, what)?;
        rep.add(
            "inverse_dynamics.base_force",
            Tolerance::Relative,
            f.as_slice(),
            wf.as_slice(),
        );
        rep.add(
            "inverse_dynamics.base_torque",
            Tolerance::Relative,
            n.as_slice(),
            wn.as_slice(),
        );
    }
    Ok(())
}
