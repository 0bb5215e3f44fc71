//! SVG plots (plotters, SVG backend, no fonts needed).
//!
//! * `joint_angles.svg`: `q_j(t)` \[rad\] of every actuated joint over the
//!   half stride, sampled at the control rate, with the grid nodes marked;
//! * `torques.svg`: `tau_j(t)` \[N m\], the same way;
//! * `ground.svg`: the ground plane seen from above (x forward, y left,
//!   equal scales), the paper's Fig. 2: the GCoM path, the ZMP path, each
//!   foot's FRI path while it is in contact, and the sole outline of every
//!   stance placement (a small square for point feet). A placement is drawn
//!   once per phase and foot in contact, at the foot's position at the
//!   phase start.
//!
//! Each series carries its name as a legend entry (SVG `<text>`), so a
//! reader, and a test, finds e.g. `l_knee` or `FRI right` in the file.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::EmitError;
use super::table::node_samples;
use crate::solve::{FootShape, Sample, SolvedGait};

const SIZE: (u32, u32) = (960, 600);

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

type Frame = (f64, f64, f64, f64);

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// How a plot lays out its frame: the width of the y labels \[px\] and the
/// legend's corner.
struct Style {
    y_labels: u32,
    legend: SeriesLabelPosition,
}

/// The time series and line plots.
const LINES: Style = Style {
    y_labels: 60,
    legend: SeriesLabelPosition::UpperRight,
};

/// The ground plane.
const GROUND: Style = Style {
    y_labels: 50,
    legend: SeriesLabelPosition::UpperLeft,
};

/// The SVG of one plot in the frame every plot shares: a white page, the
/// `title`, the axes `(x_desc, y_desc)` over `(x0, x1, y0, y1)` with their
/// mesh, the series `draw` adds, and their legend. Errors name `file`.
fn plot_svg(
    file: &str,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    (x0, x1, y0, y1): Frame,
    style: Style,
    draw: impl FnOnce(&mut Chart<'_, '_>) -> Result<(), EmitError>,
) -> Result<String, EmitError> {
    let e = err(file);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(style.y_labels)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(|x| e(x.to_string()))?;
        draw(&mut chart)?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(style.legend)
            .draw()
            .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    svg.push('\n');
    Ok(svg)
}

/// A line series' legend key: a 20 px stroke in `color`.
fn line_key<C: Color + Copy + 'static>(color: C) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color)
}

/// One time-series plot: a line per actuated joint of `value(sample, j)`.
fn series_svg(
    solved: &SolvedGait,
    rate: f64,
    file: &str,
    title: &str,
    y_desc: &str,
    value: impl Fn(&Sample, usize) -> Option<f64>,
) -> Result<String, EmitError> {
    let e = err(file);
    let samples = solved.resample(rate);
    let nodes = node_samples(solved);
    let n = solved.robot.tau_names.len();
    let (t0, t1) = range(samples.iter().map(|s| s.t));
    let (y0, y1) = range(
        samples
            .iter()
            .chain(&nodes)
            .flat_map(|s| (0..n).filter_map(|j| value(s, j)).collect::<Vec<_>>()),
    );
    plot_svg(
        file,
        title,
        ("t [s]", y_desc),
        (t0, t1, y0, y1),
        LINES,
        |chart| {
            for (j, name) in solved.robot.tau_names.iter().enumerate() {
                let color = Palette99::pick(j).to_rgba();
                let line: Vec<(f64, f64)> = samples
                    .iter()
                    .filter_map(|s| value(s, j).map(|y| (s.t, y)))
                    .collect();
                chart
                    .draw_series(LineSeries::new(line, color.stroke_width(2)))
                    .map_err(|x| e(x.to_string()))?
                    .label(name.as_str())
                    .legend(line_key(color));
                chart
                    .draw_series(nodes.iter().filter_map(|s| {
                        value(s, j).map(|y| Circle::new((s.t, y), 2, color.filled()))
                    }))
                    .map_err(|x| e(x.to_string()))?;
            }
            Ok(())
        },
    )
}

/// `joint_angles.svg` (see the module docs).
pub fn joint_angles_svg(solved: &SolvedGait, rate: f64) -> Result<String, EmitError> {
    let r = &solved.robot;
    let iq: Vec<Option<usize>> = r
        .tau_names
        .iter()
        .map(|n| r.q_names.iter().position(|q| q == n))
        .collect();
    series_svg(
        solved,
        rate,
        super::files::JOINT_ANGLES,
        "Joint angles",
        "q [rad]",
        |s, j| iq[j].and_then(|i| s.q.get(i).copied()),
    )
}

/// `torques.svg` (see the module docs).
pub fn torques_svg(solved: &SolvedGait, rate: f64) -> Result<String, EmitError> {
    series_svg(
        solved,
        rate,
        super::files::TORQUES,
        "Joint torques",
        "tau [N m]",
        |s, j| s.tau.get(j).copied(),
    )
}

/// One sole outline: closed rectangle corners in the ground plane \[m\].
fn outline(shape: &FootShape, c: [f64; 3]) -> Vec<(f64, f64)> {
    let (hx, hy) = match shape {
        FootShape::Flat { length, width } => (0.5 * length, 0.5 * width),
        FootShape::Point => (0.005, 0.005),
    };
    vec![
        (c[0] - hx, c[1] - hy),
        (c[0] + hx, c[1] - hy),
        (c[0] + hx, c[1] + hy),
        (c[0] - hx, c[1] + hy),
        (c[0] - hx, c[1] - hy),
    ]
}

/// `ground.svg` (see the module docs).
pub fn ground_svg(solved: &SolvedGait, rate: f64) -> Result<String, EmitError> {
    let file = super::files::GROUND;
    let e = err(file);
    let samples = solved.resample(rate);
    let derived: Vec<_> = samples.iter().map(|s| solved.derived(s)).collect();
    let feet = &solved.robot.feet;
    let mut soles: Vec<(usize, Vec<(f64, f64)>)> = Vec::new();
    for p in &solved.phases {
        let Some(first) = p.nodes.first() else {
            continue;
        };
        for &fi in &p.contacts {
            if let (Some(f), Some(c)) = (feet.get(fi), first.feet.get(fi)) {
                soles.push((fi, outline(&f.shape, *c)));
            }
        }
    }
    let gcom: Vec<(f64, f64)> = derived.iter().map(|d| (d.gcom[0], d.gcom[1])).collect();
    let zmp: Vec<(f64, f64)> = derived
        .iter()
        .filter_map(|d| d.zmp.map(|z| (z[0], z[1])))
        .collect();
    let fri: Vec<Vec<(f64, f64)>> = (0..feet.len())
        .map(|fi| {
            derived
                .iter()
                .filter_map(|d| d.fri.get(fi).copied().flatten().map(|p| (p[0], p[1])))
                .collect()
        })
        .collect();
    let all = || {
        gcom.iter()
            .chain(&zmp)
            .chain(fri.iter().flatten())
            .chain(soles.iter().flat_map(|(_, o)| o))
    };
    let (mut x0, mut x1) = range(all().map(|p| p.0));
    let (mut y0, mut y1) = range(all().map(|p| p.1));
    // Equal scales: widen the narrower axis to the frame's aspect ratio.
    let (w, h) = (f64::from(SIZE.0 - 90), f64::from(SIZE.1 - 90));
    let (sx, sy) = ((x1 - x0) / w, (y1 - y0) / h);
    if sx > sy {
        let c = 0.5 * (y0 + y1);
        (y0, y1) = (c - 0.5 * sx * h, c + 0.5 * sx * h);
    } else {
        let c = 0.5 * (x0 + x1);
        (x0, x1) = (c - 0.5 * sy * w, c + 0.5 * sy * w);
    }
    plot_svg(
        file,
        "Ground plane: GCoM, ZMP and FRI paths, sole outlines",
        ("x [m]", "y [m]"),
        (x0, x1, y0, y1),
        GROUND,
        |chart| draw_ground(chart, &soles, &gcom, &zmp, &fri, solved).map_err(e),
    )
}

/// The ground plane's series (see the module docs).
fn draw_ground(
    chart: &mut Chart<'_, '_>,
    soles: &[(usize, Vec<(f64, f64)>)],
    gcom: &[(f64, f64)],
    zmp: &[(f64, f64)],
    fri: &[Vec<(f64, f64)>],
    solved: &SolvedGait,
) -> Result<(), String> {
    let s = |x: &dyn std::fmt::Display| x.to_string();
    let grey = RGBColor(110, 110, 110);
    for (k, (_, o)) in soles.iter().enumerate() {
        let series = chart
            .draw_series(std::iter::once(PathElement::new(
                o.clone(),
                grey.stroke_width(1),
            )))
            .map_err(|x| s(&x))?;
        if k == 0 {
            series.label("sole outlines").legend(line_key(grey));
        }
    }
    chart
        .draw_series(LineSeries::new(gcom.to_vec(), BLACK.stroke_width(2)))
        .map_err(|x| s(&x))?
        .label("GCoM")
        .legend(line_key(BLACK));
    let zc = RGBColor(200, 120, 0);
    chart
        .draw_series(zmp.iter().map(|p| Circle::new(*p, 1, zc.filled())))
        .map_err(|x| s(&x))?
        .label("ZMP")
        .legend(move |(x, y)| Circle::new((x + 10, y), 3, zc.filled()));
    for (fi, path) in fri.iter().enumerate() {
        let name = solved.robot.feet.get(fi).map_or("?", |f| f.name.as_str());
        let c = Palette99::pick(fi + 1).to_rgba();
        chart
            .draw_series(path.iter().map(|p| Circle::new(*p, 2, c.filled())))
            .map_err(|x| s(&x))?
            .label(format!("FRI {name}"))
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
    }
    Ok(())
}

/// A plot of named `(x, y)` polylines with a legend, for time series that
/// do not come from a solved gait (e.g. a closed-loop run).
pub fn lines_svg(
    file: &str,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<String, EmitError> {
    let e = err(file);
    let (x0, x1) = range(series.iter().flat_map(|(_, p)| p.iter().map(|q| q.0)));
    let (y0, y1) = range(series.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)));
    plot_svg(
        file,
        title,
        (x_desc, y_desc),
        (x0, x1, y0, y1),
        LINES,
        |chart| {
            for (i, (name, pts)) in series.iter().enumerate() {
                let color = Palette99::pick(i).to_rgba();
                chart
                    .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                    .map_err(|x| e(x.to_string()))?
                    .label(name.as_str())
                    .legend(line_key(color));
            }
            Ok(())
        },
    )
}
