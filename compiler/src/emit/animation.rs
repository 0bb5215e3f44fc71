//! `animation.html`: the robot walking two strides, as a stick figure
//! from the URDF's kinematics, in side (x–z), front (y–z) and top (x–y)
//! views, with play/pause and a time slider.
//!
//! The file is self-contained: the script, the style and the motion are
//! inline, nothing is fetched, so it opens offline in any browser. The
//! motion is precomputed here: at the control-rate samples of the solved
//! half stride ([`SolvedGait::resample`], the times of `trajectory.csv`'s
//! `control` rows) the forward kinematics of the spec's model
//! ([`RobotModel::kinematics`], held joints welded, a floating base's
//! quaternion normalised) gives every link's origin and every foot's sole
//! reference point; the four half strides are these points mapped through
//! [`Mirror::point`] (reflected and stepped forward in the odd halves, the
//! feet renamed through the mirror map). Points are rounded to 0.1 mm.
//!
//! A link is drawn as the segment from its parent link's origin to its
//! own, and, when its centre of mass lies more than 2 cm from its origin
//! (a torso above the hips), also from its origin to its centre of mass;
//! a foot is a circle at its sole reference point (the swing foot hollow)
//! and the robot's CoM a black dot. The player interpolates linearly
//! between samples, so at a sample's time it draws exactly that sample.
//! Each view is an inline `<svg>` whose group `g.world` carries world
//! coordinates (metres, y of the screen flipped), so a point's pixel is
//! the browser's own `getScreenCTM()` of that group; the feet's circles
//! have the ids `VIEW-foot-NAME` (e.g. `side-foot-left`).

use std::fmt::Write as _;

use nalgebra::DVector;

use super::EmitError;
use super::plot::HALVES;
use super::unroll::Mirror;
use crate::ir::Problem;
use crate::lower::RobotModel;
use crate::solve::SolvedGait;

/// The three views: id, title, and the world axes shown along the
/// screen's x and y (up).
const VIEWS: [(&str, &str, usize, usize); 3] = [
    ("side", "side (x–z)", 0, 2),
    ("front", "front (y–z)", 1, 2),
    ("top", "top (x–y)", 0, 1),
];

/// The motion the page plays (see the module docs).
struct Motion {
    /// Sample times \[s\].
    t: Vec<f64>,
    /// Link names (the model's link order).
    links: Vec<String>,
    /// The links whose centre of mass is drawn (see [`mass_links`]).
    masses: Vec<usize>,
    /// Point index pairs: `(parent link, child link)`, then `(link, its
    /// centre of mass)`.
    segments: Vec<(usize, usize)>,
    /// Foot names.
    feet: Vec<String>,
    /// Per sample: the link origins, the drawn links' centres of mass,
    /// the feet, then the robot's CoM \[m\].
    points: Vec<Vec<[f64; 3]>>,
    /// Per sample: which feet are in contact.
    contact: Vec<Vec<bool>>,
}

/// One sample of the solved half stride: link origins, soles, CoM, and
/// which feet are in contact.
type HalfSample = (Vec<[f64; 3]>, Vec<[f64; 3]>, [f64; 3], Vec<bool>);

fn motion(solved: &SolvedGait, ir: &Problem, rate: f64) -> Result<Motion, EmitError> {
    let robot = RobotModel::from_ir(ir).map_err(|e| EmitError::Mismatch(e.to_string()))?;
    let model = &robot.model;
    let mut data = humanoid_dynamics::Data::<f64>::new(model);
    let mirror = Mirror::of(solved, ir);
    let samples = solved.resample(rate);
    let links: Vec<String> = model.links.iter().map(|l| l.name.clone()).collect();
    let masses = mass_links(model);
    let mut segments: Vec<(usize, usize)> = model
        .links
        .iter()
        .enumerate()
        .filter_map(|(i, l)| {
            l.parent_joint
                .and_then(|j| model.joints.get(j.0))
                .map(|j| (j.parent.0, i))
        })
        .collect();
    segments.extend(
        masses
            .iter()
            .enumerate()
            .map(|(k, &l)| (l, links.len() + k)),
    );
    let feet: Vec<String> = solved.robot.feet.iter().map(|f| f.name.clone()).collect();
    if robot.feet.len() != feet.len() {
        return Err(EmitError::Mismatch(format!(
            "the model has {} feet, the solved gait {}",
            robot.feet.len(),
            feet.len()
        )));
    }
    // The solved half stride's points, once.
    let mut half: Vec<HalfSample> = Vec::new();
    for s in &samples {
        if s.q.len() != robot.nq {
            return Err(EmitError::Mismatch(format!(
                "a sample has {} positions, the model {}",
                s.q.len(),
                robot.nq
            )));
        }
        let q = robot.unit_base(&DVector::from_column_slice(&s.q));
        robot.kinematics(&mut data, &q);
        let mut origins: Vec<[f64; 3]> = data
            .link_pose
            .iter()
            .map(|x| [x.trans.x, x.trans.y, x.trans.z])
            .collect();
        for &l in &masses {
            let (x, i) = (&data.link_pose[l], &model.links[l].inertia);
            let c = x.rot * (i.h / i.mass) + x.trans;
            origins.push([c.x, c.y, c.z]);
        }
        let soles = (0..robot.feet.len())
            .map(|f| {
                let p = robot.foot_pose(&data, f).0;
                [p.x, p.y, p.z]
            })
            .collect();
        let contact = (0..feet.len())
            .map(|f| s.wrenches.get(f).is_some_and(Option::is_some))
            .collect();
        half.push((origins, soles, s.com, contact));
    }
    let mut m = Motion {
        t: Vec::new(),
        links,
        masses,
        segments,
        feet,
        points: Vec::new(),
        contact: Vec::new(),
    };
    for k in 0..HALVES {
        let t0 = k as f64 * solved.duration;
        for (s, (origins, soles, com, contact)) in samples.iter().zip(&half) {
            m.t.push(t0 + s.t);
            let mut p: Vec<[f64; 3]> = origins.iter().map(|x| mirror.point(*x, k)).collect();
            p.extend((0..soles.len()).map(|f| mirror.point(soles[mirror.foot(f, k)], k)));
            p.push(mirror.point(*com, k));
            m.points.push(p);
            m.contact.push(
                (0..contact.len())
                    .map(|f| contact[mirror.foot(f, k)])
                    .collect(),
            );
        }
    }
    Ok(m)
}

/// The links whose centre of mass lies more than [`MASS_OFFSET`] from
/// their origin, so that a link such as a torso, which has no child link
/// above it, still shows where it is.
fn mass_links(model: &humanoid_dynamics::Model) -> Vec<usize> {
    model
        .links
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            l.inertia.mass > 0.0 && (l.inertia.h / l.inertia.mass).norm() > MASS_OFFSET
        })
        .map(|(i, _)| i)
        .collect()
}

/// See [`mass_links`] \[m\].
const MASS_OFFSET: f64 = 0.02;

/// `x` rounded to 0.1 mm, as short text.
fn mm(x: f64) -> String {
    let r = (x * 1e4).round() / 1e4;
    if r == 0.0 { "0".into() } else { format!("{r}") }
}

/// The motion as the page's JSON.
fn motion_json(m: &Motion) -> String {
    let mut o = String::new();
    let names = |v: &[String]| {
        v.iter()
            .map(|n| serde_json::Value::String(n.clone()).to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    let _ = write!(
        o,
        "{{\"links\":[{}],\"masses\":{},\"feet\":[{}],\"segments\":[{}],\"t\":[{}],\"points\":[",
        names(&m.links),
        m.masses.len(),
        names(&m.feet),
        m.segments
            .iter()
            .map(|(a, b)| format!("[{a},{b}]"))
            .collect::<Vec<_>>()
            .join(","),
        m.t.iter()
            .map(|t| super::fmt_num(*t))
            .collect::<Vec<_>>()
            .join(","),
    );
    for (i, p) in m.points.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        o.push('[');
        let flat: Vec<String> = p.iter().flat_map(|x| x.iter().map(|c| mm(*c))).collect();
        o.push_str(&flat.join(","));
        o.push(']');
    }
    o.push_str("],\"contact\":[");
    for (i, c) in m.contact.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        let bits: Vec<&str> = c.iter().map(|&b| if b { "1" } else { "0" }).collect();
        let _ = write!(o, "[{}]", bits.join(","));
    }
    o.push_str("]}");
    o
}

/// The world box of `m` on axes `(a, b)`, with a margin: `(a0, a1, b0, b1)`.
fn extent(m: &Motion, a: usize, b: usize) -> (f64, f64, f64, f64) {
    let mut e = (f64::INFINITY, f64::NEG_INFINITY, 0.0_f64, f64::NEG_INFINITY);
    for p in m.points.iter().flatten() {
        e.0 = e.0.min(p[a]);
        e.1 = e.1.max(p[a]);
        e.2 = e.2.min(p[b]);
        e.3 = e.3.max(p[b]);
    }
    if !e.0.is_finite() {
        return (-1.0, 1.0, -1.0, 1.0);
    }
    let pad = 0.08 * (e.1 - e.0).max(e.3 - e.2).max(0.2);
    (e.0 - pad, e.1 + pad, e.2 - pad, e.3 + pad)
}

/// `animation.html` (see the module docs).
pub fn animation_html(solved: &SolvedGait, ir: &Problem, rate: f64) -> Result<String, EmitError> {
    let m = motion(solved, ir, rate)?;
    let total = m.t.last().copied().unwrap_or(0.0);
    let mut views = String::new();
    for (id, title, a, b) in VIEWS {
        let (a0, a1, b0, b1) = extent(&m, a, b);
        // Screen y is world b flipped: the group scales y by −1.
        let (w, h) = (a1 - a0, b1 - b0);
        let r = 0.012 * w.max(h);
        let _ = write!(
            views,
            "<figure><figcaption>{title}</figcaption>\
             <svg id=\"{id}\" class=\"view\" data-a=\"{a}\" data-b=\"{b}\" viewBox=\"{} {} {} {}\" \
             preserveAspectRatio=\"xMidYMid meet\"><g class=\"world\" transform=\"scale(1,-1)\">",
            mm(a0),
            mm(-b1),
            mm(w),
            mm(h)
        );
        if b == 2 {
            let _ = write!(
                views,
                "<line class=\"ground\" x1=\"{}\" y1=\"0\" x2=\"{}\" y2=\"0\"/>",
                mm(a0),
                mm(a1)
            );
        }
        for k in 0..m.segments.len() {
            let _ = write!(views, "<line class=\"seg\" data-k=\"{k}\"/>");
        }
        for f in &m.feet {
            let _ = write!(
                views,
                "<circle class=\"foot\" id=\"{id}-foot-{f}\" r=\"{}\"/>",
                mm(r)
            );
        }
        let _ = write!(
            views,
            "<circle class=\"com\" id=\"{id}-com\" r=\"{}\"/></g></svg></figure>",
            mm(0.8 * r)
        );
    }
    let mut o = String::new();
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{robot}: two strides</title><style>{STYLE}</style></head><body>\
         <h1>{robot}: two strides ({halves} half strides of {dur} s)</h1>\
         <div class=\"controls\"><button id=\"play\" type=\"button\">Play</button> \
         <input id=\"slider\" type=\"range\" min=\"0\" max=\"{max}\" step=\"any\" value=\"0\"> \
         <span id=\"time\">0.000 s</span></div><div class=\"views\">{views}</div>\
         <p class=\"note\">Stick figure from the URDF kinematics: each link from its parent's origin \
         to its own (and to its centre of mass where that lies off its origin); feet at their sole reference points (filled in contact, hollow in swing); \
         black dot: centre of mass.</p>\
         <script type=\"application/json\" id=\"motion\">{json}</script>\
         <script>{SCRIPT}</script></body></html>\n",
        robot = html_escape(&solved.robot.name),
        halves = HALVES,
        dur = super::fmt_num(solved.duration),
        max = super::fmt_num(total),
        json = motion_json(&m),
    );
    Ok(o)
}

/// `s` with `&`, `<`, `>` and `"` escaped for HTML text and attributes.
pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str = "body{font-family:sans-serif;margin:16px;color:#222}\
h1{font-size:20px}.controls{margin:8px 0}#slider{width:60%;vertical-align:middle}\
#time{font-family:monospace}.views{display:flex;flex-wrap:wrap;gap:12px}\
figure{margin:0;border:1px solid #ccc}figcaption{text-align:center;font-size:14px}\
svg.view{width:560px;height:360px;display:block}\
.seg{stroke:#1f77b4;stroke-width:3px;vector-effect:non-scaling-stroke;stroke-linecap:round}\
.ground{stroke:#888;stroke-width:1px;vector-effect:non-scaling-stroke}\
.foot{fill:#d62728;stroke:#d62728;stroke-width:2px;vector-effect:non-scaling-stroke}\
.foot.swing{fill:#fff}.com{fill:#000}.note{font-size:13px;color:#555}";

/// The player: reads the motion, draws the frame at the slider's time,
/// and advances the time by the wall clock while playing (looping).
const SCRIPT: &str = r#"
"use strict";
const M = JSON.parse(document.getElementById("motion").textContent);
const nl = M.links.length + M.masses, nf = M.feet.length;
const slider = document.getElementById("slider");
const play = document.getElementById("play");
const label = document.getElementById("time");
const total = M.t[M.t.length - 1];
const views = Array.from(document.querySelectorAll("svg.view")).map(function (svg) {
  return {
    a: Number(svg.dataset.a), b: Number(svg.dataset.b),
    segs: Array.from(svg.querySelectorAll(".seg")),
    feet: M.feet.map(function (f) { return document.getElementById(svg.id + "-foot-" + f); }),
    com: svg.querySelector(".com")
  };
});
function at(t) {
  let lo = 0, hi = M.t.length - 1;
  if (t <= M.t[0]) return { i: 0, j: 0, s: 0 };
  if (t >= M.t[hi]) return { i: hi, j: hi, s: 0 };
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (M.t[mid] <= t) lo = mid; else hi = mid; }
  const h = M.t[hi] - M.t[lo];
  return { i: lo, j: hi, s: h > 0 ? (t - M.t[lo]) / h : 0 };
}
function point(f, k, c) {
  const p = M.points[f.i][3 * k + c], q = M.points[f.j][3 * k + c];
  return p + f.s * (q - p);
}
function draw(t) {
  const f = at(t);
  const contact = M.contact[f.s < 0.5 ? f.i : f.j];
  for (const v of views) {
    M.segments.forEach(function (sg, k) {
      const e = v.segs[k];
      e.setAttribute("x1", point(f, sg[0], v.a)); e.setAttribute("y1", point(f, sg[0], v.b));
      e.setAttribute("x2", point(f, sg[1], v.a)); e.setAttribute("y2", point(f, sg[1], v.b));
    });
    v.feet.forEach(function (e, k) {
      e.setAttribute("cx", point(f, nl + k, v.a)); e.setAttribute("cy", point(f, nl + k, v.b));
      e.classList.toggle("swing", !contact[k]);
    });
    v.com.setAttribute("cx", point(f, nl + nf, v.a)); v.com.setAttribute("cy", point(f, nl + nf, v.b));
  }
  label.textContent = t.toFixed(3) + " s";
}
let playing = false, last = null;
function tick(now) {
  if (!playing) return;
  if (last !== null) {
    let t = Number(slider.value) + (now - last) / 1000;
    if (t > total) t = 0;
    slider.value = t;
    draw(t);
  }
  last = now;
  requestAnimationFrame(tick);
}
play.addEventListener("click", function () {
  playing = !playing; last = null;
  play.textContent = playing ? "Pause" : "Play";
  if (playing) requestAnimationFrame(tick);
});
slider.addEventListener("input", function () { draw(Number(slider.value)); });
draw(0);
"#;
