//! SVG plots (plotters, SVG backend, no fonts needed) of two whole
//! strides: the solved half stride unrolled through the mirror map
//! ([`super::unroll`]), sampled at the control rate.
//!
//! * `joint_angles.svg`, `velocities.svg`, `torques.svg`: `q_j(t)` \[rad\],
//!   `q̇_j(t)` \[rad/s\] and `τ_j(t)` \[N m\] over two strides (four half
//!   strides), one panel per joint pair of the mirror map (a joint in no
//!   pair has its own). The pair shares one colour of [`PALETTE`]; the
//!   first joint of the pair (URDF order, the spec's left) is drawn solid,
//!   its mirror joint dashed. Each panel draws the joints' bounds (the
//!   spec's `position`, `velocity` and `torque` ranges, a torque bound
//!   from the motor's current limit otherwise) as dashed grey lines and
//!   the half-stride boundaries as thin vertical lines.
//! * `ground.svg`: the ground plane over two steps seen from above (x
//!   forward, y left, equal scales), the paper's Fig. 2: the sole outline
//!   of every stance placement (a 1 cm square for a point foot), the GCoM
//!   path, the ZMP and each foot's FRI, the FRI drawn only where that
//!   foot's normal force is above [`FRI_FORCE_SHARE`] of the robot's
//!   weight and the ZMP where the net normal force is (both divide by
//!   `F_z`, and near lift-off they run off to infinity). A
//!   planar robot has no lateral extent; its ground plot is the ground
//!   line against time instead: x \[m\] of the GCoM, the ZMP, the FRI
//!   and each foot's sole over t, with each stance foot's sole as a box
//!   over its contact interval.
//! * `contact.svg`: over two strides, one panel per cost term of the spec
//!   with its integrand ([`cost_integrand`]: what the term integrates over
//!   time, the cost kernel's own function, unweighted),
//!   the friction-cone margin `μ_t F_z − ‖F_t‖` \[N\] of each foot in
//!   contact, and each foot's normal force `F_z` \[N\] with the FRI
//!   threshold dashed.
//!
//! Every figure has its legend in a column right of the panels, outside
//! every data area, with the key drawn in the series' own colour and line
//! style; each entry is an SVG `<text>`, so that a reader, and a test,
//! finds e.g. `l_knee` or `FRI right` in the file.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
/// The colour type of the plots' constants.
pub use plotters::style::RGBColor;

use super::EmitError;
use super::unroll::{Frame, Mirror, frames};
use crate::ir::Problem;
use crate::solve::{FootShape, SolvedGait};

/// Half strides in the time-series plots: two strides.
pub const HALVES: usize = 4;
/// Half strides in the ground plot: two steps.
pub const GROUND_HALVES: usize = 2;
/// A foot's FRI is drawn where its normal force exceeds this share of the
/// robot's weight `m g`.
pub const FRI_FORCE_SHARE: f64 = 0.05;
/// Width of the legend column right of the panels \[px\].
pub const LEGEND_WIDTH: u32 = 230;
/// Colour of the dashed bound lines.
pub const BOUND_COLOR: RGBColor = RGBColor(90, 90, 90);
/// Colour of the sole outlines.
pub const SOLE_COLOR: RGBColor = RGBColor(110, 110, 110);
/// Colour of the half-stride boundaries.
const STEP_COLOR: RGBColor = RGBColor(205, 205, 205);
/// One colour per joint pair (or foot pair): twelve hues far apart, none
/// of them grey (the bounds' and soles' colour).
pub const PALETTE: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 128),
    RGBColor(0, 128, 128),
    RGBColor(128, 0, 64),
];
/// Dash length and gap of dashed lines \[px\].
const DASH: (i32, i32) = (7, 4);
/// Width of the plot pages \[px\].
pub const WIDTH: u32 = 1280;
/// Height of one row of panels \[px\].
const ROW_HEIGHT: u32 = 250;
/// Height of the page title \[px\].
const TITLE_HEIGHT: u32 = 40;

fn err(file: &str) -> impl Fn(String) -> EmitError + '_ {
    move |message| EmitError::Plot {
        file: file.to_string(),
        message,
    }
}

/// `[lo, hi]` of `xs` widened by 5 % (and to a unit interval around a
/// constant), so that every series stays inside the frame.
fn range(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = xs
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi - lo > 1e-9 {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stroke {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
    /// Dots at the points.
    Dots,
}

/// One series: runs of points (a gap between runs is not joined).
struct Series {
    runs: Vec<Vec<(f64, f64)>>,
    color: RGBColor,
    stroke: Stroke,
}

/// One legend entry.
struct Key {
    label: String,
    color: RGBColor,
    stroke: Stroke,
}

/// One panel: its title, axis names, series, dashed horizontal lines and
/// thin vertical lines.
struct Panel {
    title: String,
    axes: (String, String),
    series: Vec<Series>,
    hlines: Vec<f64>,
    vlines: Vec<f64>,
    /// A fixed frame (equal scales), or `None` to fit the data.
    frame: Option<(f64, f64, f64, f64)>,
}

impl Panel {
    fn new(title: impl Into<String>, x: &str, y: &str) -> Self {
        Panel {
            title: title.into(),
            axes: (x.into(), y.into()),
            series: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            frame: None,
        }
    }

    fn frame(&self) -> (f64, f64, f64, f64) {
        if let Some(f) = self.frame {
            return f;
        }
        let pts = || self.series.iter().flat_map(|s| s.runs.iter().flatten());
        let (x0, x1) = range(pts().map(|p| p.0).chain(self.vlines.iter().copied()));
        let (y0, y1) = range(pts().map(|p| p.1).chain(self.hlines.iter().copied()));
        (x0, x1, y0, y1)
    }
}

/// The SVG page of `panels` on a grid of `cols` columns with the legend
/// `keys` in the column right of them. Errors name `file`.
fn page_svg(
    file: &str,
    title: &str,
    panels: &[Panel],
    cols: usize,
    keys: &[Key],
    height: Option<u32>,
) -> Result<String, EmitError> {
    let e = err(file);
    let cols = cols.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(cols).max(1);
    let h = height.unwrap_or(TITLE_HEIGHT + ROW_HEIGHT * rows as u32);
    let h = h.max(TITLE_HEIGHT + 30 + 22 * keys.len() as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|x| e(x.to_string()))?;
        let (plots, legend) = root.split_horizontally(WIDTH - LEGEND_WIDTH);
        let cells = plots.split_evenly((rows, cols));
        for (cell, panel) in cells.iter().zip(panels) {
            draw_panel(cell, panel).map_err(&e)?;
        }
        draw_legend(&legend, keys).map_err(&e)?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    svg.push('\n');
    Ok(svg)
}

fn draw_panel(cell: &Area<'_>, p: &Panel) -> Result<(), String> {
    let s = |x: &dyn std::fmt::Display| x.to_string();
    let (x0, x1, y0, y1) = p.frame();
    let mut chart = ChartBuilder::on(cell)
        .caption(&p.title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| s(&x))?;
    chart
        .configure_mesh()
        .x_desc(p.axes.0.as_str())
        .y_desc(p.axes.1.as_str())
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|x| s(&x))?;
    for &x in &p.vlines {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x, y0), (x, y1)],
                STEP_COLOR.stroke_width(1),
            )))
            .map_err(|x| s(&x))?;
    }
    for &y in &p.hlines {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, y), (x1, y)],
                DASH.0 + 3,
                DASH.1 + 1,
                BOUND_COLOR.stroke_width(1),
            ))
            .map_err(|x| s(&x))?;
    }
    for series in &p.series {
        draw_series(&mut chart, series).map_err(|x| s(&x))?;
    }
    Ok(())
}

fn draw_series(chart: &mut Chart<'_, '_>, series: &Series) -> Result<(), String> {
    let s = |x: &dyn std::fmt::Display| x.to_string();
    let c = series.color;
    for run in &series.runs {
        match series.stroke {
            Stroke::Solid => {
                chart
                    .draw_series(LineSeries::new(run.clone(), c.stroke_width(2)))
                    .map_err(|x| s(&x))?;
            }
            Stroke::Dashed => {
                chart
                    .draw_series(DashedLineSeries::new(
                        run.clone(),
                        DASH.0,
                        DASH.1,
                        c.stroke_width(2),
                    ))
                    .map_err(|x| s(&x))?;
            }
            Stroke::Dots => {
                chart
                    .draw_series(run.iter().map(|p| Circle::new(*p, 2, c.filled())))
                    .map_err(|x| s(&x))?;
            }
        }
    }
    Ok(())
}

fn draw_legend(area: &Area<'_>, keys: &[Key]) -> Result<(), String> {
    let s = |x: &dyn std::fmt::Display| x.to_string();
    for (i, k) in keys.iter().enumerate() {
        let y = 40 + 22 * i as i32;
        let (x0, x1) = (12, 44);
        match k.stroke {
            Stroke::Solid => area
                .draw(&PathElement::new(
                    vec![(x0, y), (x1, y)],
                    k.color.stroke_width(2),
                ))
                .map_err(|x| s(&x))?,
            Stroke::Dashed => area
                .draw(&DashedPathElement::new(
                    vec![(x0, y), (x1, y)],
                    DASH.0,
                    DASH.1,
                    k.color.stroke_width(2),
                ))
                .map_err(|x| s(&x))?,
            Stroke::Dots => area
                .draw(&Circle::new((x0 + 16, y), 3, k.color.filled()))
                .map_err(|x| s(&x))?,
        }
        area.draw(&Text::new(
            k.label.clone(),
            (x1 + 10, y - 7),
            ("sans-serif", 14),
        ))
        .map_err(|x| s(&x))?;
    }
    Ok(())
}

/// The joint panels: each pair of the mirror map (first joint solid, its
/// mirror dashed) and each unpaired joint, with one colour each, as
/// `(tau indices with their stroke, colour)`.
fn joint_groups(solved: &SolvedGait, ir: &Problem) -> Vec<Vec<(usize, Stroke)>> {
    let names = &solved.robot.tau_names;
    let index = |j: crate::ir::JointId| {
        ir.robot
            .joints
            .get(j.0)
            .and_then(|j| names.iter().position(|n| *n == j.name))
    };
    let mut partner: Vec<Option<usize>> = vec![None; names.len()];
    if let Some(m) = &ir.mirror {
        for &(a, b, _) in &m.joints {
            if let (Some(ia), Some(ib)) = (index(a), index(b))
                && ia != ib
            {
                partner[ia] = Some(ib);
            }
        }
    }
    let mut seen = vec![false; names.len()];
    let mut groups = Vec::new();
    for j in 0..names.len() {
        if seen[j] {
            continue;
        }
        seen[j] = true;
        let mut g = vec![(j, Stroke::Solid)];
        if let Some(m) = partner[j].filter(|&m| !seen[m]) {
            seen[m] = true;
            g.push((m, Stroke::Dashed));
        }
        groups.push(g);
    }
    groups
}

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// What a joint plot shows.
#[derive(Clone, Copy)]
enum Quantity {
    Angle,
    Velocity,
    Torque,
}

/// The finite bounds of actuated joint `name` for `what` (see the module
/// docs).
fn bounds(ir: &Problem, name: &str, what: Quantity) -> Vec<f64> {
    let Some(j) = ir.robot.joints.iter().find(|j| j.name == name) else {
        return Vec::new();
    };
    let b = match what {
        Quantity::Angle => j.position,
        Quantity::Velocity => j.velocity,
        Quantity::Torque => j.torque.or_else(|| {
            j.motor
                .and_then(|m| m.current_limit)
                .zip(j.motor)
                .map(|(i, m)| {
                    let t = i * m.gear_ratio * m.torque_constant;
                    crate::ir::Bounds {
                        lower: -t,
                        upper: t,
                    }
                })
        }),
    };
    b.map(|b| vec![b.lower, b.upper])
        .unwrap_or_default()
        .into_iter()
        .filter(|x| x.is_finite() && x.abs() < super::program::UNBOUNDED)
        .collect()
}

/// Vertical lines at the half-stride boundaries inside `halves` halves.
fn boundaries(solved: &SolvedGait, halves: usize) -> Vec<f64> {
    (1..halves).map(|k| k as f64 * solved.duration).collect()
}

/// `joint_angles.svg`, `velocities.svg` or `torques.svg`.
fn joints_svg(
    solved: &SolvedGait,
    ir: &Problem,
    rate: f64,
    what: Quantity,
) -> Result<String, EmitError> {
    let (file, title, unit) = match what {
        Quantity::Angle => (
            super::files::JOINT_ANGLES,
            "Joint angles over two strides",
            "q [rad]",
        ),
        Quantity::Velocity => (
            super::files::VELOCITIES,
            "Joint velocities over two strides",
            "dq/dt [rad/s]",
        ),
        Quantity::Torque => (
            super::files::TORQUES,
            "Joint torques over two strides",
            "tau [N m]",
        ),
    };
    let mirror = Mirror::of(solved, ir);
    let fr = frames(solved, &mirror, rate, HALVES);
    let names = &solved.robot.tau_names;
    let value = |f: &Frame, j: usize| match what {
        Quantity::Angle => f.q.get(j).copied(),
        Quantity::Velocity => f.v.get(j).copied(),
        Quantity::Torque => f.tau.get(j).copied(),
    };
    let mut panels = Vec::new();
    let mut keys = Vec::new();
    for (g, members) in joint_groups(solved, ir).iter().enumerate() {
        let title: Vec<&str> = members.iter().map(|&(j, _)| names[j].as_str()).collect();
        let mut p = Panel::new(title.join(" / "), "t [s]", unit);
        p.vlines = boundaries(solved, HALVES);
        for &(j, stroke) in members {
            let run: Vec<(f64, f64)> = fr
                .iter()
                .filter_map(|f| value(f, j).filter(|y| y.is_finite()).map(|y| (f.t, y)))
                .collect();
            p.series.push(Series {
                runs: vec![run],
                color: color(g),
                stroke,
            });
            keys.push(Key {
                label: names[j].clone(),
                color: color(g),
                stroke,
            });
            for b in bounds(ir, &names[j], what) {
                if !p.hlines.iter().any(|h| (h - b).abs() < 1e-12) {
                    p.hlines.push(b);
                }
            }
        }
        panels.push(p);
    }
    keys.push(Key {
        label: "bounds".into(),
        color: BOUND_COLOR,
        stroke: Stroke::Dashed,
    });
    page_svg(file, title, &panels, 2, &keys, None)
}

/// `joint_angles.svg` (see the module docs).
pub fn joint_angles_svg(solved: &SolvedGait, ir: &Problem, rate: f64) -> Result<String, EmitError> {
    joints_svg(solved, ir, rate, Quantity::Angle)
}

/// `velocities.svg` (see the module docs).
pub fn velocities_svg(solved: &SolvedGait, ir: &Problem, rate: f64) -> Result<String, EmitError> {
    joints_svg(solved, ir, rate, Quantity::Velocity)
}

/// `torques.svg` (see the module docs).
pub fn torques_svg(solved: &SolvedGait, ir: &Problem, rate: f64) -> Result<String, EmitError> {
    joints_svg(solved, ir, rate, Quantity::Torque)
}

/// Half extents of a foot's sole outline \[m\] (a point foot: 5 mm).
fn half_extents(shape: &FootShape) -> (f64, f64) {
    match shape {
        FootShape::Flat { length, width } => (0.5 * length, 0.5 * width),
        FootShape::Point => (0.005, 0.005),
    }
}

/// A closed rectangle `[x0, x1] × [y0, y1]`.
fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<(f64, f64)> {
    vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
}

/// The feet's colours and strokes: a mirror pair shares a colour, the
/// first foot solid and its mirror dashed.
fn foot_styles(mirror: &Mirror, n: usize) -> Vec<(RGBColor, Stroke)> {
    let mut out: Vec<Option<(RGBColor, Stroke)>> = vec![None; n];
    let mut pair = 0;
    for f in 0..n {
        if out[f].is_some() {
            continue;
        }
        out[f] = Some((color(pair), Stroke::Solid));
        let m = mirror.feet.get(f).copied().unwrap_or(f);
        if m != f && m < n && out[m].is_none() {
            out[m] = Some((color(pair), Stroke::Dashed));
        }
        pair += 1;
    }
    out.into_iter()
        .map(|s| s.unwrap_or((color(0), Stroke::Solid)))
        .collect()
}

/// A stance placement: foot, half stride, phase, position and times.
struct Stance {
    foot: usize,
    p: [f64; 3],
    t: (f64, f64),
}

/// Every stance placement of `halves` halves: once per phase, half and
/// foot in contact, at the foot's position at the phase start.
fn stances(solved: &SolvedGait, mirror: &Mirror, halves: usize) -> Vec<Stance> {
    let mut out = Vec::new();
    for half in 0..halves {
        let t0 = half as f64 * solved.duration;
        for p in &solved.phases {
            let Some(first) = p.nodes.first() else {
                continue;
            };
            for f in 0..solved.robot.feet.len() {
                let src = mirror.foot(f, half);
                if let (true, Some(x)) = (p.contacts.contains(&src), first.feet.get(src)) {
                    out.push(Stance {
                        foot: f,
                        p: mirror.point(*x, half),
                        t: (t0 + p.t_start(), t0 + p.t_end()),
                    });
                }
            }
        }
    }
    out
}

/// `ground.svg` (see the module docs).
pub fn ground_svg(solved: &SolvedGait, ir: &Problem, rate: f64) -> Result<String, EmitError> {
    let file = super::files::GROUND;
    let mirror = Mirror::of(solved, ir);
    let fr = frames(solved, &mirror, rate, GROUND_HALVES);
    let feet = &solved.robot.feet;
    let fz_min = FRI_FORCE_SHARE * solved.robot.mass * 9.81;
    let fri = |f: usize| -> Vec<(f64, [f64; 3])> {
        fr.iter()
            .filter_map(|x| {
                let foot = x.feet.get(f)?;
                let fz = foot.force?[2];
                (fz > fz_min).then_some((x.t, foot.fri?))
            })
            .collect()
    };
    // The ZMP divides by the net normal force: the same threshold.
    let zmp = |f: &Frame| {
        let fz: f64 = f.feet.iter().filter_map(|x| x.force).map(|w| w[2]).sum();
        f.zmp.filter(|_| fz > fz_min)
    };
    let st = stances(solved, &mirror, GROUND_HALVES);
    let planar = ir.robot.base == crate::ir::BaseKind::Planar;
    let mut keys = vec![
        Key {
            label: "sole outlines".into(),
            color: SOLE_COLOR,
            stroke: Stroke::Solid,
        },
        Key {
            label: "GCoM".into(),
            color: BLACK,
            stroke: Stroke::Solid,
        },
        Key {
            label: "ZMP".into(),
            color: ZMP_COLOR,
            stroke: Stroke::Dots,
        },
    ];
    let mut panel;
    let mut soles = Series {
        runs: Vec::new(),
        color: SOLE_COLOR,
        stroke: Stroke::Solid,
    };
    let mut fri_series = Vec::new();
    if planar {
        panel = Panel::new(
            "Ground line over two steps (planar robot): x against time",
            "t [s]",
            "x [m]",
        );
        for s in &st {
            let (hx, _) = feet
                .get(s.foot)
                .map_or((0.005, 0.0), |f| half_extents(&f.shape));
            soles
                .runs
                .push(rect(s.t.0, s.t.1, s.p[0] - hx, s.p[0] + hx));
        }
        panel.series.push(soles);
        panel.series.push(Series {
            runs: vec![fr.iter().map(|f| (f.t, f.gcom[0])).collect()],
            color: BLACK,
            stroke: Stroke::Solid,
        });
        panel.series.push(Series {
            runs: vec![
                fr.iter()
                    .filter_map(|f| zmp(f).map(|z| (f.t, z[0])))
                    .collect(),
            ],
            color: ZMP_COLOR,
            stroke: Stroke::Dots,
        });
        for (f, foot) in feet.iter().enumerate() {
            fri_series.push(fri(f).iter().map(|(t, p)| (*t, p[0])).collect());
            // Where each foot is, stance and swing: x of its sole.
            panel.series.push(Series {
                runs: vec![fr.iter().map(|x| (x.t, x.feet[f].p[0])).collect()],
                color: fri_color(f),
                stroke: Stroke::Solid,
            });
            keys.push(Key {
                label: format!("{} foot x", foot.name),
                color: fri_color(f),
                stroke: Stroke::Solid,
            });
        }
        panel.vlines = boundaries(solved, GROUND_HALVES);
    } else {
        panel = Panel::new(
            "Ground plane over two steps: GCoM, ZMP, FRI, sole outlines",
            "x [m]",
            "y [m]",
        );
        for s in &st {
            let (hx, hy) = feet
                .get(s.foot)
                .map_or((0.005, 0.005), |f| half_extents(&f.shape));
            soles
                .runs
                .push(rect(s.p[0] - hx, s.p[0] + hx, s.p[1] - hy, s.p[1] + hy));
        }
        panel.series.push(soles);
        panel.series.push(Series {
            runs: vec![fr.iter().map(|f| (f.gcom[0], f.gcom[1])).collect()],
            color: BLACK,
            stroke: Stroke::Solid,
        });
        panel.series.push(Series {
            runs: vec![
                fr.iter()
                    .filter_map(|f| zmp(f).map(|z| (z[0], z[1])))
                    .collect(),
            ],
            color: ZMP_COLOR,
            stroke: Stroke::Dots,
        });
        for f in 0..feet.len() {
            fri_series.push(fri(f).iter().map(|(_, p)| (p[0], p[1])).collect());
        }
    }
    for (f, run) in fri_series.into_iter().enumerate() {
        let name = feet.get(f).map_or("?", |x| x.name.as_str());
        let c = fri_color(f);
        keys.push(Key {
            label: format!("FRI {name}"),
            color: c,
            stroke: Stroke::Dots,
        });
        panel.series.push(Series {
            runs: vec![run],
            color: c,
            stroke: Stroke::Dots,
        });
    }
    let height = 640;
    if !planar {
        panel.frame = Some(equal_scales(&panel, height));
    }
    let title = format!(
        "Ground plot (FRI where the foot's F_z > {:.0} % of m g)",
        100.0 * FRI_FORCE_SHARE
    );
    page_svg(
        file,
        &title,
        std::slice::from_ref(&panel),
        1,
        &keys,
        Some(height),
    )
}

/// The colour of foot `f`'s FRI points: one per foot, none of them the
/// ZMP's or the GCoM's.
pub fn fri_color(f: usize) -> RGBColor {
    color(3 + f)
}

/// The ZMP's colour.
const ZMP_COLOR: RGBColor = RGBColor(200, 120, 0);

/// `panel`'s data frame widened on its narrower axis to the aspect ratio
/// of the area it is drawn in on a page `height` px high, so that one
/// metre is as long along x as along y.
fn equal_scales(panel: &Panel, height: u32) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = panel.frame();
    // The chart's own margins, label areas and caption.
    let w = f64::from(WIDTH - LEGEND_WIDTH - 2 * 10 - 62);
    let h = f64::from(height - TITLE_HEIGHT - 2 * 10 - 38 - 26);
    let (sx, sy) = ((x1 - x0) / w, (y1 - y0) / h);
    if sx > sy {
        let c = 0.5 * (y0 + y1);
        (y0, y1) = (c - 0.5 * sx * h, c + 0.5 * sx * h);
    } else {
        let c = 0.5 * (x0 + x1);
        (x0, x1) = (c - 0.5 * sy * w, c + 0.5 * sy * w);
    }
    (x0, x1, y0, y1)
}

/// A cost term's integrand at a frame.
pub type Integrand<'a> = Box<dyn Fn(&Frame) -> f64 + 'a>;

/// The integrand of the spec's cost term `term` at a frame, as
/// `contact.svg` draws it, with its axis label: the term's own integrand
/// ([`crate::cost::Term::integrand`], the function its kernel's
/// quadrature evaluates) times its factor ([`crate::cost::factor`]: `per
/// step` and its normalisation), unweighted. Over the half stride it
/// integrates to the term's value in the solution's cost terms.
pub fn cost_integrand<'a>(
    term: &'a crate::ir::CostTerm,
    solved: &'a SolvedGait,
    ir: &'a Problem,
) -> (String, Integrand<'a>) {
    let r = &solved.robot;
    let joints: Vec<&crate::ir::Joint> = r
        .tau_names
        .iter()
        .filter_map(|n| ir.robot.joints.iter().find(|j| j.name == *n))
        .collect();
    let factor = crate::cost::factor(ir, term, r.mass);
    let (expr, unit) = term.kind.integrand_label();
    let label = if term.per_step {
        format!("{expr} / step [{unit}/m]")
    } else {
        format!("{expr} [{unit}]")
    };
    let f = move |f: &Frame| {
        let contacts: Vec<(f64, f64, f64)> = f
            .sample
            .wrenches
            .iter()
            .flatten()
            .map(|w| (w.torque[0], w.torque[1], w.force[2]))
            .collect();
        let at = crate::cost::Instant {
            joints: &joints,
            tau: &f.tau,
            v: &f.v,
            contacts: &contacts,
        };
        factor * term.kind.integrand(&at)
    };
    (label, Box::new(f))
}

/// Runs of `(t, y)` where `y` is defined, split where it is not and at
/// the half-stride boundaries.
fn runs(fr: &[Frame], y: impl Fn(&Frame) -> Option<f64>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut half = 0;
    for f in fr {
        let v = y(f).filter(|v| v.is_finite());
        if (v.is_none() || f.half != half) && !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
        half = f.half;
        if let Some(v) = v {
            cur.push((f.t, v));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// `contact.svg` (see the module docs).
pub fn contact_svg(solved: &SolvedGait, ir: &Problem, rate: f64) -> Result<String, EmitError> {
    let file = super::files::CONTACT;
    let mirror = Mirror::of(solved, ir);
    let fr = frames(solved, &mirror, rate, HALVES);
    let feet = &solved.robot.feet;
    let styles = foot_styles(&mirror, feet.len());
    let vlines = boundaries(solved, HALVES);
    let mut panels = Vec::new();
    let mut keys = Vec::new();
    for (i, term) in ir.costs.iter().enumerate() {
        let name = term.kind.name();
        let (label, integrand) = cost_integrand(term, solved, ir);
        let mut p = Panel::new(format!("cost {name}: integrand"), "t [s]", &label);
        let col = color(PALETTE.len() - 1 - i);
        p.series.push(Series {
            runs: runs(&fr, |f| Some(integrand(f))),
            color: col,
            stroke: Stroke::Solid,
        });
        p.vlines = vlines.clone();
        keys.push(Key {
            label: name.to_string(),
            color: col,
            stroke: Stroke::Solid,
        });
        panels.push(p);
    }
    let mut margin = Panel::new(
        "friction cone margin mu_t F_z - |F_t|",
        "t [s]",
        "margin [N]",
    );
    let mut normal = Panel::new("normal force F_z", "t [s]", "F_z [N]");
    for (f, foot) in feet.iter().enumerate() {
        let (col, stroke) = styles[f];
        let force = |x: &Frame| x.feet.get(f).and_then(|a| a.force);
        margin.series.push(Series {
            runs: runs(&fr, |x| {
                force(x).map(|w| foot.mu_t * w[2] - w[0].hypot(w[1]))
            }),
            color: col,
            stroke,
        });
        normal.series.push(Series {
            runs: runs(&fr, |x| force(x).map(|w| w[2])),
            color: col,
            stroke,
        });
        keys.push(Key {
            label: format!("foot {}", foot.name),
            color: col,
            stroke,
        });
    }
    margin.hlines.push(0.0);
    normal
        .hlines
        .push(FRI_FORCE_SHARE * solved.robot.mass * 9.81);
    margin.vlines = vlines.clone();
    normal.vlines = vlines;
    panels.push(margin);
    panels.push(normal);
    keys.push(Key {
        label: format!("0 N; {:.0} % of m g", 100.0 * FRI_FORCE_SHARE),
        color: BOUND_COLOR,
        stroke: Stroke::Dashed,
    });
    page_svg(
        file,
        "Costs, friction cone margins and normal forces over two strides",
        &panels,
        2,
        &keys,
        None,
    )
}

/// A plot of named `(x, y)` polylines with a legend, for time series that
/// do not come from a solved gait (e.g. a closed-loop run).
pub fn lines_svg(
    file: &str,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<String, EmitError> {
    let mut p = Panel::new("", x_desc, y_desc);
    let mut keys = Vec::new();
    for (i, (name, pts)) in series.iter().enumerate() {
        p.series.push(Series {
            runs: vec![pts.clone()],
            color: color(i),
            stroke: Stroke::Solid,
        });
        keys.push(Key {
            label: name.clone(),
            color: color(i),
            stroke: Stroke::Solid,
        });
    }
    page_svg(file, title, std::slice::from_ref(&p), 1, &keys, Some(600))
}
