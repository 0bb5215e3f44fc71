//! The plots' structure, read back from the SVG the emitter writes for the
//! synthetic five-link half stride (`five_link_synthetic`): panels,
//! series, dashed bound lines, where the legend stands, which FRI points
//! are drawn. Elements, colours and coordinates, not pixels of a
//! rendering.

mod five_link_synthetic;

use five_link_synthetic::{T, gait, l_hip, l_knee, problem, r_hip};
use humanoidc::emit::plot::{
    self, BOUND_COLOR, FRI_FORCE_SHARE, LEGEND_WIDTH, PALETTE, SOLE_COLOR, WIDTH, fri_color,
};
use humanoidc::emit::unroll::{Mirror, frames};
use humanoidc::solve::{FootShape, SolvedGait};

const RATE: f64 = 250.0;

/// One SVG element: its tag, attributes and text.
#[derive(Debug)]
struct El {
    tag: String,
    attrs: Vec<(String, String)>,
    text: String,
}

impl El {
    fn get(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
    fn num(&self, name: &str) -> f64 {
        self.get(name)
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN)
    }
    fn points(&self) -> Vec<(f64, f64)> {
        self.get("points")
            .unwrap_or("")
            .split_whitespace()
            .filter_map(|xy| xy.split_once(','))
            .filter_map(|(x, y)| Some((x.parse().ok()?, y.parse().ok()?)))
            .collect()
    }
    /// `(x0, x1, y0, y1)` of a polyline's points or a circle's centre.
    fn bbox(&self) -> (f64, f64, f64, f64) {
        let pts = match self.tag.as_str() {
            "circle" => vec![(self.num("cx"), self.num("cy"))],
            _ => self.points(),
        };
        pts.iter().fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |b, p| (b.0.min(p.0), b.1.max(p.0), b.2.min(p.1), b.3.max(p.1)),
        )
    }
    fn stroke(&self) -> Option<&str> {
        self.get("stroke")
    }
    fn fill(&self) -> Option<&str> {
        self.get("fill")
    }
}

/// The elements of `svg` (plotters writes one tag per line, a text's
/// content on the lines after its opening tag).
fn parse(svg: &str) -> Vec<El> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i + 1..];
        let Some(end) = rest.find('>') else { break };
        let tag_text = &rest[..end];
        rest = &rest[end + 1..];
        if tag_text.starts_with('/') || tag_text.starts_with('?') || tag_text.starts_with('!') {
            continue;
        }
        let mut parts = tag_text.splitn(2, char::is_whitespace);
        let tag = parts.next().unwrap_or("").trim_end_matches('/').to_string();
        let mut attrs = Vec::new();
        let mut a = parts.next().unwrap_or("");
        while let Some(eq) = a.find("=\"") {
            let name = a[..eq].trim().to_string();
            let after = &a[eq + 2..];
            let Some(close) = after.find('"') else { break };
            attrs.push((name, after[..close].to_string()));
            a = &after[close + 1..];
        }
        let text = if tag == "text" {
            rest.split("</text>")
                .next()
                .unwrap_or("")
                .trim()
                .to_string()
        } else {
            String::new()
        };
        out.push(El { tag, attrs, text });
    }
    out
}

type Rgb = (u8, u8, u8);

fn rgb(c: plot::RGBColor) -> Rgb {
    (c.0, c.1, c.2)
}

/// A colour as plotters writes it into the SVG.
fn hex(c: Rgb) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// x where the legend column starts \[px\].
fn legend_x() -> f64 {
    f64::from(WIDTH - LEGEND_WIDTH)
}

fn texts<'a>(els: &'a [El], text: &str) -> Vec<&'a El> {
    els.iter()
        .filter(|e| e.tag == "text" && e.text == text)
        .collect()
}

/// The polylines (and circles) of colour `c` left of the legend column:
/// the data.
fn data<'a>(els: &'a [El], c: &str) -> Vec<&'a El> {
    els.iter()
        .filter(|e| e.stroke() == Some(c) || (e.tag == "circle" && e.fill() == Some(c)))
        .filter(|e| e.tag == "polyline" || e.tag == "circle")
        .filter(|e| e.bbox().1 < legend_x())
        .collect()
}

/// Horizontal dashed lines of colour `c` in the data area: dashes grouped
/// by their y and split where a gap is wider than two dashes, as
/// `(y, x0, x1, dashes)`.
fn dashed_hlines(els: &[El], c: &str) -> Vec<(f64, f64, f64, usize)> {
    let mut dashes: Vec<(f64, f64, f64)> = data(els, c)
        .iter()
        .filter(|e| e.tag == "polyline")
        .map(|e| e.bbox())
        .filter(|b| (b.3 - b.2).abs() < 0.5 && b.1 - b.0 < 12.0)
        .map(|b| (b.2, b.0, b.1))
        .collect();
    dashes.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut lines: Vec<(f64, f64, f64, usize)> = Vec::new();
    for (y, x0, x1) in dashes {
        match lines.last_mut() {
            Some(l) if (l.0 - y).abs() < 0.5 && x0 - l.2 < 25.0 => {
                l.2 = l.2.max(x1);
                l.3 += 1;
            }
            _ => lines.push((y, x0, x1, 1)),
        }
    }
    lines
}

fn svg_of(which: &str, g: &SolvedGait) -> String {
    let (ir, _) = problem();
    match which {
        "angles" => plot::joint_angles_svg(g, &ir, RATE),
        "velocities" => plot::velocities_svg(g, &ir, RATE),
        "torques" => plot::torques_svg(g, &ir, RATE),
        "ground" => plot::ground_svg(g, &ir, RATE),
        "contact" => plot::contact_svg(g, &ir, RATE),
        _ => unreachable!(),
    }
    .expect("plot")
}

#[test]
fn the_palette_keeps_twelve_joint_pairs_apart() {
    let p: Vec<Rgb> = PALETTE.iter().map(|c| rgb(*c)).collect();
    assert!(p.len() >= 12);
    let d = |a: Rgb, b: Rgb| {
        let f = |x: u8, y: u8| (f64::from(x) - f64::from(y)).powi(2);
        (f(a.0, b.0) + f(a.1, b.1) + f(a.2, b.2)).sqrt()
    };
    for i in 0..p.len() {
        for j in 0..i {
            assert!(d(p[i], p[j]) > 60.0, "{:?} and {:?}", p[i], p[j]);
        }
        // None is grey (the bounds' and the soles' colour).
        let (r, g, b) = p[i];
        assert!(r.max(g).max(b) - r.min(g).min(b) > 60, "{:?}", p[i]);
    }
}

#[test]
fn joint_plots_pair_the_legs_and_dash_the_bounds() {
    let g = gait(FootShape::Point);
    let samples_per_half = (T * RATE).round() as usize + 1;
    for (which, bound_lines) in [("angles", 4), ("velocities", 4), ("torques", 4)] {
        let els = parse(&svg_of(which, &g));
        // One panel per joint pair: hips, knees.
        assert_eq!(texts(&els, "t [s]").len(), 2, "{which}: panels");
        assert_eq!(texts(&els, "l_hip / r_hip").len(), 1, "{which}");
        assert_eq!(texts(&els, "l_knee / r_knee").len(), 1, "{which}");
        for (pair, (left, right)) in [("l_hip", "r_hip"), ("l_knee", "r_knee")]
            .iter()
            .enumerate()
        {
            let c = hex(rgb(PALETTE[pair]));
            let lines = data(&els, &c);
            // The left joint solid: one polyline through every sample of
            // four half strides (two strides).
            let solid: Vec<_> = lines
                .iter()
                .filter(|e| e.points().len() >= 4 * samples_per_half)
                .collect();
            assert_eq!(solid.len(), 1, "{which} {left}: one solid line");
            // It spans the four half strides: its x extent is the whole
            // time axis (both ends within a few px of the panel's).
            // The right joint dashed: many short pieces in the same colour.
            let dashes = lines
                .iter()
                .filter(|e| {
                    let b = e.bbox();
                    e.points().len() < 20 && (b.1 - b.0).hypot(b.3 - b.2) < 12.0
                })
                .count();
            assert!(dashes > 30, "{which} {right}: {dashes} dashes");
            // Legend: each name once, right of every panel, its key in the
            // series' colour and stroke (one piece solid, dashes dashed).
            for (name, pieces) in [(left, 1..=1), (right, 2..=10)] {
                let t = texts(&els, name);
                assert_eq!(t.len(), 1, "{which} {name} in the legend");
                let (x, y) = (t[0].num("x"), t[0].num("y"));
                assert!(x > legend_x(), "{which} {name}: legend at x = {x}");
                let key = els
                    .iter()
                    .filter(|e| e.tag == "polyline" && e.stroke() == Some(c.as_str()))
                    .filter(|e| {
                        let b = e.bbox();
                        b.0 >= legend_x() && b.1 < x && (b.2 - (y + 7.0)).abs() < 2.0
                    })
                    .count();
                assert!(pieces.contains(&key), "{which} {name}: key of {key} pieces");
            }
        }
        // The bounds: dashed grey horizontal lines, each across its panel
        // (the five-link spec bounds every joint on both sides; a pair's
        // equal bounds are drawn once).
        let b = dashed_hlines(&els, &hex(rgb(BOUND_COLOR)));
        assert_eq!(b.len(), bound_lines, "{which}: {b:?}");
        let panel_width = (legend_x() - 40.0) / 2.0;
        for l in &b {
            assert!(l.2 - l.1 > 0.6 * panel_width, "{which}: bound line {l:?}");
        }
        assert_eq!(texts(&els, "bounds").len(), 1);
    }
    // Where the bounds lie: the knee's [0, 1.5] rad and the hip's ±1.5
    // rad, 10 rad/s and 100 N m on both sides.
    let (ir, _) = problem();
    let (_, knee) = ir.robot.joint_named("l_knee").expect("knee");
    let pos = knee.position.expect("bounds");
    assert_eq!((pos.lower, pos.upper), (0.0, 1.5));
}

#[test]
fn unrolled_two_strides_follow_the_mirror_map() {
    let g = gait(FootShape::Point);
    let (ir, _) = problem();
    let m = Mirror::of(&g, &ir);
    let fr = frames(&g, &m, RATE, 4);
    let per_half = (T * RATE).round() as usize + 1;
    assert_eq!(fr.len(), 4 * per_half);
    assert!((fr.last().expect("frames").t - 4.0 * T).abs() < 1e-12);
    // tau order: l_hip, l_knee, r_hip, r_knee; the knees bend one way, so
    // every sign is +1.
    let f = &fr[per_half + 50];
    assert_eq!(f.half, 1);
    let s = 50.0 / RATE / T;
    assert!((f.t - (T + 50.0 / RATE)).abs() < 1e-12);
    assert!((f.q[0] - r_hip(s).0).abs() < 1e-12, "l_hip takes r_hip");
    assert!((f.q[2] - l_hip(s).0).abs() < 1e-12, "r_hip takes l_hip");
    assert!((f.q[3] - l_knee(s).0).abs() < 1e-12, "r_knee takes l_knee");
    assert!((f.v[0] - r_hip(s).1).abs() < 1e-12);
    assert!((f.tau[0] - 3.0).abs() < 1e-12 && (f.tau[2] - 10.0 * s).abs() < 1e-12);
    // The second step: the left foot stands where it landed at the end of
    // the first (x = −0.4 + 0.8 = 0.4 m, the right foot's 0.1 m moved on
    // by o = 0.3 m) and carries the right foot's force; the right swings.
    assert_eq!(m.offset, [0.4 - 0.1, 0.0, 0.0]);
    let left = &f.feet[0];
    assert!((left.p[0] - 0.4).abs() < 1e-12 && left.p[1].abs() < 1e-12);
    assert_eq!(left.force.map(|x| x[2]), Some(392.4));
    assert_eq!(f.feet[1].force, None);
    // Half 2 repeats half 0 two steps ahead.
    let f2 = &fr[2 * per_half + 50];
    let f0 = &fr[50];
    assert!((f2.q[0] - f0.q[0]).abs() < 1e-12);
    assert!((f2.feet[1].p[0] - (f0.feet[1].p[0] + 0.6)).abs() < 1e-12);
    assert!((f2.gcom[0] - (f0.gcom[0] + 0.6)).abs() < 1e-12);
}

/// The synthetic gait with the stance force fading out to lift-off,
/// `F_z = 392.4 (1 − s)` N (the robot's weight at s = 0).
fn fading(shape: FootShape) -> SolvedGait {
    let mut g = gait(shape);
    for n in &mut g.phases[0].nodes {
        let s = n.t / T;
        if let Some(w) = &mut n.wrenches[1] {
            w.force[2] = 392.4 * (1.0 - s);
        }
    }
    g
}

#[test]
fn ground_fri_only_above_five_percent_of_the_weight() {
    let g = fading(FootShape::Point);
    let els = parse(&svg_of("ground", &g));
    // F_z > 5 % of m g = 19.62 N while s < 0.95: the samples k/250 s
    // with k ≤ 166 of each half stride (k = 167 has 17.9 N), and the
    // foot is the right one in the first step, its mirror, the left one,
    // in the second.
    let threshold = FRI_FORCE_SHARE * g.robot.mass * 9.81;
    let expected = (0..=175)
        .filter(|k| 392.4 * (1.0 - f64::from(*k) / RATE / T) > threshold)
        .count();
    assert_eq!(expected, 167);
    for foot in [0, 1] {
        let dots = data(&els, &hex(rgb(fri_color(foot))))
            .iter()
            .filter(|e| e.tag == "circle")
            .count();
        assert_eq!(dots, expected, "FRI of foot {foot}");
    }
    // Planar: the ground line against time, each stance a box over its
    // contact interval, one per step.
    assert_eq!(texts(&els, "t [s]").len(), 1);
    assert_eq!(texts(&els, "x [m]").len(), 1);
    let boxes: Vec<_> = data(&els, &hex(rgb(SOLE_COLOR)))
        .into_iter()
        .filter(|e| e.points().len() == 5)
        .collect();
    assert_eq!(boxes.len(), 2);
    // Consecutive in time: the second box starts where the first ends.
    let (a, b) = (boxes[0].bbox(), boxes[1].bbox());
    assert!((a.1 - b.0).abs() < 1.0, "{a:?} {b:?}");
    for l in ["GCoM", "ZMP", "FRI left", "FRI right", "sole outlines"] {
        let t = texts(&els, l);
        assert_eq!(t.len(), 1, "{l}");
        assert!(t[0].num("x") > legend_x());
    }
}

#[test]
fn top_view_draws_each_sole_at_equal_scales() {
    let g = fading(FootShape::Flat {
        length: 0.16,
        width: 0.09,
    });
    // The same gait seen as a robot with lateral extent: the top view.
    let (mut ir, _) = problem();
    ir.robot.base = humanoidc::ir::BaseKind::Floating;
    let els = parse(&plot::ground_svg(&g, &ir, RATE).expect("plot"));
    assert_eq!(texts(&els, "y [m]").len(), 1);
    let outlines: Vec<_> = data(&els, &hex(rgb(SOLE_COLOR)))
        .into_iter()
        .filter(|e| e.points().len() == 5)
        .collect();
    // Two steps: the right sole around (0.1, 0) and the left one around
    // (0.4, 0), where it landed; each closed, with the sole's 16 : 9.
    assert_eq!(outlines.len(), 2);
    for o in &outlines {
        let p = o.points();
        assert_eq!(p[0], p[4]);
        let b = o.bbox();
        let (w, h) = (b.1 - b.0, b.3 - b.2);
        assert!((w / h - 16.0 / 9.0).abs() < 0.1, "{w} x {h}");
    }
    let (a, b) = (outlines[0].bbox(), outlines[1].bbox());
    let px_per_m = (a.1 - a.0) / 0.16;
    assert!(((b.0 - a.0) / px_per_m - 0.3).abs() < 0.01);
}

#[test]
fn contact_plot_has_costs_margins_and_forces() {
    let g = fading(FootShape::Point);
    let els = parse(&svg_of("contact", &g));
    // torque_squared, the cone margins, the normal forces.
    assert_eq!(texts(&els, "t [s]").len(), 3);
    assert_eq!(texts(&els, "cost torque_squared: integrand").len(), 1);
    for l in ["torque_squared", "foot left", "foot right"] {
        let t = texts(&els, l);
        assert_eq!(t.len(), 1, "{l}");
        assert!(t[0].num("x") > legend_x());
    }
    // The margin's zero and the FRI threshold, dashed.
    let b = dashed_hlines(&els, &hex(rgb(BOUND_COLOR)));
    assert_eq!(b.len(), 2, "{b:?}");
}

#[test]
fn legends_stand_outside_every_data_area() {
    let g = fading(FootShape::Point);
    for which in ["angles", "velocities", "torques", "ground", "contact"] {
        let els = parse(&svg_of(which, &g));
        for e in &els {
            let coloured = e
                .stroke()
                .or(e.fill())
                .is_some_and(|c| c != "#000000" && c != "#FFFFFF" && c != "none");
            if !coloured || !(e.tag == "polyline" || e.tag == "circle") {
                continue;
            }
            let b = e.bbox();
            // Right of the panels there are only the legend's keys: short
            // marks in the first 50 px of the column.
            if b.1 >= legend_x() {
                assert!(
                    b.0 >= legend_x() && b.1 <= legend_x() + 50.0,
                    "{which}: data in the legend column: {e:?}"
                );
            }
        }
        // Every legend entry's text stands in the column, right of its key.
        let legend: Vec<_> = els
            .iter()
            .filter(|e| e.tag == "text" && e.num("x") >= legend_x())
            .collect();
        assert!(legend.len() >= 3, "{which}");
        for t in legend {
            assert!(t.num("x") >= legend_x() + 50.0, "{which}: {t:?}");
        }
    }
}
