//! `trajectory.csv`: one row per grid node and per control tick.
//!
//! Columns, in order (names are the spec's and the URDF's):
//!
//! * `kind`: `node` for a grid node of the collocation (both nodes of a
//!   phase boundary appear: the one ending a phase, before any impact, and
//!   the one starting the next), `control` for a sample of the Hermite
//!   interpolant (see [`crate::solve`]) at `k / rate` s, `rate` the runtime's
//!   control rate, plus the final instant;
//! * `phase`: the phase name; `t` \[s\] since the start of the half stride;
//! * `q.<name>` for every position coordinate (base first, then URDF
//!   joints), `v.<name>` for every velocity coordinate, `tau.<joint>` \[N m\]
//!   for every actuated joint;
//! * per foot `<f>`: `F.<f>.x|y|z` \[N\] and `T.<f>.x|y|z` \[N m\], the
//!   world-frame contact wrench about the sole reference point, then
//!   `cop.<f>.x|y` and `fri.<f>.x|y` \[m\] (eq. 3); empty while the foot is
//!   off the ground (or carries no normal force);
//! * `zmp.x|y` \[m\] of the net contact wrench, `gcom.x|y` \[m\], the CoM's
//!   ground projection, and `com.z` \[m\].

use std::fmt::Write as _;

use super::{cop, fmt_num};
use crate::solve::{Sample, SolvedGait};

/// The header line's fields (see the module docs).
pub fn header(solved: &SolvedGait) -> Vec<String> {
    let r = &solved.robot;
    let mut h: Vec<String> = vec!["kind".into(), "phase".into(), "t".into()];
    h.extend(r.q_names.iter().map(|n| format!("q.{n}")));
    h.extend(r.v_names.iter().map(|n| format!("v.{n}")));
    h.extend(r.tau_names.iter().map(|n| format!("tau.{n}")));
    for f in &r.feet {
        for a in ["x", "y", "z"] {
            h.push(format!("F.{}.{a}", f.name));
        }
        for a in ["x", "y", "z"] {
            h.push(format!("T.{}.{a}", f.name));
        }
        for what in ["cop", "fri"] {
            for a in ["x", "y"] {
                h.push(format!("{what}.{}.{a}", f.name));
            }
        }
    }
    h.extend(["zmp.x", "zmp.y", "gcom.x", "gcom.y", "com.z"].map(String::from));
    h
}

/// The samples at the grid nodes, in time order, with their phase index.
pub fn node_samples(solved: &SolvedGait) -> Vec<Sample> {
    solved
        .phases
        .iter()
        .enumerate()
        .flat_map(|(pi, p)| p.nodes.iter().map(move |n| Sample::at_node(n, pi, n.t)))
        .collect()
}

fn row(out: &mut String, solved: &SolvedGait, kind: &str, s: &Sample) {
    let mut cells: Vec<String> = vec![
        kind.to_string(),
        solved
            .phases
            .get(s.phase)
            .map_or_else(String::new, |p| csv_field(&p.name)),
        fmt_num(s.t),
    ];
    cells.extend(s.q.iter().chain(&s.v).chain(&s.tau).map(|x| fmt_num(*x)));
    let d = solved.derived(s);
    for fi in 0..solved.robot.feet.len() {
        let w = s.wrenches.get(fi).copied().flatten();
        match w {
            Some(w) => cells.extend(w.force.iter().chain(&w.torque).map(|x| fmt_num(*x))),
            None => cells.extend(std::iter::repeat_n(String::new(), 6)),
        }
        match (d.fri.get(fi).copied().flatten(), s.feet.get(fi)) {
            (Some(p), Some(p_r)) => {
                let c = cop(solved, fi, *p_r, p);
                cells.extend([c[0], c[1], p[0], p[1]].map(fmt_num));
            }
            _ => cells.extend(std::iter::repeat_n(String::new(), 4)),
        }
    }
    match d.zmp {
        Some(z) => cells.extend([z[0], z[1]].map(fmt_num)),
        None => cells.extend([String::new(), String::new()]),
    }
    cells.extend([d.gcom[0], d.gcom[1], s.com[2]].map(fmt_num));
    let _ = writeln!(out, "{}", cells.join(","));
}

/// Quotes a field that holds a comma, quote or newline (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The whole `trajectory.csv`: header, node rows, then control-rate rows at
/// `rate` \[Hz\].
pub fn trajectory_csv(solved: &SolvedGait, rate: f64) -> String {
    let mut out = String::new();
    let h: Vec<String> = header(solved).iter().map(|f| csv_field(f)).collect();
    let _ = writeln!(out, "{}", h.join(","));
    for s in node_samples(solved) {
        row(&mut out, solved, "node", &s);
    }
    for s in solved.resample(rate) {
        row(&mut out, solved, "control", &s);
    }
    out
}
