//! `report.md`: how the solve ended and what the solution costs, in a form
//! that reads well as text and renders as Markdown tables.
//!
//! Sections: solve (status, backend, iterations, wall time, objective, KKT
//! residuals, periodicity error, step length, half-stride duration, control
//! rate), cost terms (weight, unweighted and weighted value, spec line),
//! constraint blocks (kind, rows, largest violation, spec line; the worst
//! block is named above the table), NLP dimensions, the grid (per phase:
//! nodes, times, contacts, largest collocation error estimate) followed by
//! the adaptive mesh refinement's rounds when it ran, and with a
//! [`Verification`] its section (per phase the worst dynamics defects on
//! the resampling and the node checks, per path constraint the worst
//! violation with its unit and spec line, the periodicity error).
//! Residuals and violations are printed with four significant digits in
//! scientific notation; the text is a function of its inputs (no clock
//! read, no hash-map order).

use std::fmt::Write as _;
use std::path::Path;

use crate::solve::{SolvedGait, SpecSpan};
use crate::verify::{Verification, Worst};

/// `x` in scientific notation with four significant digits (`0` for zero).
fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.3e}")
    }
}

fn line(span: &Option<SpecSpan>) -> String {
    span.as_ref()
        .map_or_else(|| "—".into(), |s| format!("{}:{}", s.line, s.col))
}

/// The report text for `solved`, solved from the spec at `spec`, with
/// control-rate samples at `rate` \[Hz\]; with a [`Verification`] it ends
/// with its section.
pub fn report_md(
    solved: &SolvedGait,
    spec: &Path,
    rate: f64,
    verification: Option<&Verification>,
) -> String {
    let mut o = String::new();
    let spec_name = spec.display();
    let _ = writeln!(o, "# Gait report: {} ({spec_name})\n", solved.robot.name);
    let _ = writeln!(o, "## Solve\n");
    let _ = writeln!(o, "| quantity | value |");
    let _ = writeln!(o, "|---|---|");
    let _ = writeln!(o, "| status | {} |", solved.status);
    let _ = writeln!(o, "| backend | {} |", solved.backend);
    let _ = writeln!(o, "| iterations | {} |", solved.iterations);
    let _ = writeln!(o, "| solve time | {:.3} s |", solved.solve_time);
    let _ = writeln!(o, "| objective | {} |", sci(solved.objective));
    let _ = writeln!(
        o,
        "| KKT primal (max violation) | {} |",
        sci(solved.kkt.primal)
    );
    let _ = writeln!(o, "| KKT dual (stationarity) | {} |", sci(solved.kkt.dual));
    let _ = writeln!(
        o,
        "| KKT complementarity | {} |",
        sci(solved.kkt.complementarity)
    );
    let _ = writeln!(
        o,
        "| periodicity error | {} |",
        sci(solved.periodicity_error)
    );
    let _ = writeln!(o, "| step length | {} m |", solved.step_length);
    let _ = writeln!(o, "| half-stride duration | {:.6} s |", solved.duration);
    let _ = writeln!(o, "| control rate | {rate} Hz |");

    let _ = writeln!(o, "\n## Cost terms\n");
    let _ = writeln!(o, "| term | weight | value | weighted | spec line |");
    let _ = writeln!(o, "|---|---|---|---|---|");
    for c in &solved.cost_terms {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            c.name,
            c.weight,
            sci(c.value),
            sci(c.weight * c.value),
            line(&c.span)
        );
    }
    let total: f64 = solved.cost_terms.iter().map(|c| c.weight * c.value).sum();
    let _ = writeln!(o, "| total | | | {} | |", sci(total));

    if !solved.impacts.is_empty() {
        let _ = writeln!(o, "\n## Impacts\n");
        let _ = writeln!(
            o,
            "The ground's impulse on each foot at each inelastic touchdown (pre-impact state). Admissible: Λ_n ≥ 0 and ‖Λ_t‖/Λ_n ≤ μ_t.\n"
        );
        let _ = writeln!(o, "| after phase | t | foot | Λ_n | ‖Λ_t‖/Λ_n | μ_t |");
        let _ = writeln!(o, "|---|---|---|---|---|---|");
        for i in &solved.impacts {
            for f in &i.feet {
                let mu = solved
                    .robot
                    .feet
                    .iter()
                    .find(|x| x.name == f.foot)
                    .map_or(f64::NAN, |x| x.mu_t);
                let _ = writeln!(
                    o,
                    "| {} | {:.4} s | {} | {} N s | {:.3} | {} |",
                    i.after_phase,
                    i.t,
                    f.foot,
                    sci(f.impulse[2]),
                    f.friction_ratio,
                    mu
                );
            }
        }
    }

    let _ = writeln!(o, "\n## Constraint blocks\n");
    let worst = solved
        .violations
        .iter()
        .enumerate()
        .max_by(|(ia, a), (ib, b)| a.max_violation.total_cmp(&b.max_violation).then(ib.cmp(ia)));
    match worst {
        Some((_, b)) => {
            let _ = writeln!(
                o,
                "Largest violation: {} in `{}` ({}, spec line {}).\n",
                sci(b.max_violation),
                b.name,
                b.kind,
                line(&b.span)
            );
        }
        None => {
            let _ = writeln!(o, "No constraint blocks.\n");
        }
    }
    let _ = writeln!(o, "| block | kind | rows | max violation | spec line |");
    let _ = writeln!(o, "|---|---|---|---|---|");
    for b in &solved.violations {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            b.name,
            b.kind,
            b.rows,
            sci(b.max_violation),
            line(&b.span)
        );
    }

    let d = &solved.dims;
    let _ = writeln!(o, "\n## NLP dimensions\n");
    let _ = writeln!(o, "| quantity | count |");
    let _ = writeln!(o, "|---|---|");
    let _ = writeln!(o, "| variables | {} |", d.variables);
    let _ = writeln!(o, "| equality rows | {} |", d.equalities);
    let _ = writeln!(o, "| inequality rows | {} |", d.inequalities);
    let _ = writeln!(o, "| cone rows | {} |", d.cone_rows);
    let _ = writeln!(o, "| Jacobian nonzeros | {} |", d.jacobian_nonzeros);
    let _ = writeln!(o, "| Hessian nonzeros (lower) | {} |", d.hessian_nonzeros);

    let _ = writeln!(o, "\n## Grid\n");
    let _ = writeln!(
        o,
        "| phase | nodes | start [s] | end [s] | contacts | max collocation error | in interval |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|");
    for p in &solved.phases {
        let contacts: Vec<&str> = p
            .contacts
            .iter()
            .filter_map(|&i| solved.robot.feet.get(i).map(|f| f.name.as_str()))
            .collect();
        // The worst interval, as its index and time span (first of ties).
        let worst = p.collocation_error.iter().enumerate().fold(
            None,
            |w: Option<(usize, f64)>, (k, &e)| match w {
                Some((_, we)) if we >= e => w,
                _ => Some((k, e)),
            },
        );
        let err = worst.map_or(0.0, |w| w.1);
        let interval = match worst {
            Some((k, e)) if e > 0.0 && k + 1 < p.nodes.len() => {
                format!("{k} ({:.4}..{:.4} s)", p.nodes[k].t, p.nodes[k + 1].t)
            }
            _ => "—".to_string(),
        };
        let _ = writeln!(
            o,
            "| {} | {} | {:.6} | {:.6} | {} | {} | {interval} |",
            p.name,
            p.nodes.len(),
            p.t_start(),
            p.t_end(),
            if contacts.is_empty() {
                "none".to_string()
            } else {
                contacts.join(" ")
            },
            sci(err)
        );
    }
    mesh_section(&mut o, solved);
    if let Some(v) = verification {
        verification_section(&mut o, v);
    }
    o
}

/// The adaptive mesh refinement's rounds, if it ran.
fn mesh_section(o: &mut String, solved: &SolvedGait) {
    if solved.mesh_rounds.is_empty() {
        return;
    }
    let _ = writeln!(
        o,
        "\nAdaptive mesh refinement (`mesh_tolerance`): each round solves on the grid shown, verifies it at 1 kHz and splits the intervals above the tolerance.\n"
    );
    let _ = writeln!(
        o,
        "| round | nodes | iterations | solve time | worst interval error | at | intervals above |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|");
    for (i, r) in solved.mesh_rounds.iter().enumerate() {
        let nodes: Vec<String> = r.nodes.iter().map(usize::to_string).collect();
        if let Some(status) = &r.failed {
            let _ = writeln!(
                o,
                "| {i} | {} | {} | {:.2} s | — | the solve ended {status}: the previous grid is the result | — |",
                nodes.join("+"),
                r.iterations,
                r.seconds
            );
            continue;
        }
        let phase = solved.phases.get(r.at.0).map_or("?", |p| p.name.as_str());
        let _ = writeln!(
            o,
            "| {i} | {} | {} | {:.2} s | {} | {phase} interval {} | {} |",
            nodes.join("+"),
            r.iterations,
            r.seconds,
            sci(r.worst),
            r.at.1,
            r.above
        );
    }
}

/// Where a worst value was found (`—` when nothing is violated).
fn at(w: &Worst) -> String {
    if w.value > 0.0 || w.value.is_nan() {
        format!("{} t={:.4} s", w.at, w.t)
    } else {
        "—".into()
    }
}

/// The "Verification" section (see [`crate::verify`] for the measures).
fn verification_section(o: &mut String, v: &Verification) {
    let _ = writeln!(o, "\n## Verification\n");
    let _ = writeln!(
        o,
        "The solution resampled at {} Hz with the collocation's interpolants \
         (cubic Hermite states, linear torques); measures as defined in \
         `compiler/src/verify.rs`.\n",
        v.rate
    );
    let _ = writeln!(
        o,
        "| phase | samples | max \\|dq/dt − Q v\\| | at | max \\|dv/dt − FD_c\\| | at | FRI in soles (nodes) | max FRI outside [m] | min F_z [N] | max friction violation [N] |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|---|---|");
    for p in &v.phases {
        let d = &p.defects;
        let n = &p.nodes;
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            p.name,
            d.samples,
            sci(d.qdot.value),
            at(&d.qdot),
            sci(d.vdot.value),
            at(&d.vdot),
            if n.fri_nodes == 0 {
                "—".to_string()
            } else if n.fri_inside {
                format!("yes ({})", n.fri_nodes)
            } else {
                format!("NO ({})", n.fri_nodes)
            },
            sci(n.fri_outside.value),
            n.min_fz
                .map_or_else(|| "—".to_string(), |f| format!("{f:.3}")),
            sci(n.friction.value),
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "| constraint | measure | unit | evaluations | max violation | at | spec line |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|");
    for c in &v.constraints {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} | {} |",
            c.name,
            c.what.replace('|', "\\|"),
            c.unit,
            c.samples,
            sci(c.worst.value),
            at(&c.worst),
            line(&c.span)
        );
    }
    if !v.clearances.is_empty() {
        let _ = writeln!(
            o,
            "\nLeast distances over the samples (m; each must be at least its bound):\n"
        );
        let _ = writeln!(o, "| constraint | measure | least | bound | at | t |");
        let _ = writeln!(o, "|---|---|---|---|---|---|");
        for c in &v.clearances {
            let _ = writeln!(
                o,
                "| {} | {} | {:.4} | {:.4} | {} | {:.4} s |",
                c.name, c.what, c.min, c.bound, c.at, c.t
            );
        }
        for c in v.clearances.iter().filter(|c| !c.note.is_empty()) {
            let _ = writeln!(o, "\n{} ({}): {}.", c.name, c.what, c.note);
        }
    }
    if let Some(p) = v.periodicity {
        let _ = writeln!(
            o,
            "\nPeriodicity error (from the solution values): {}.",
            sci(p)
        );
    }
}

/// `report.html`: the text of `report.md` (`md`) as HTML, the same
/// headings, paragraphs and tables, followed by the `plots` (file name,
/// SVG text) inline, so that the page needs no other file. It reads the
/// Markdown subset [`report_md`] writes: `#` headings, `|` tables with a
/// `|---|` rule under the header (`\|` for a literal bar), paragraphs,
/// `` `code` `` and `**bold**`.
pub fn report_html(md: &str, plots: &[(&str, &str)]) -> String {
    let mut o = String::new();
    let title = md
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("# "))
        .unwrap_or("Gait report");
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\
         <style>{REPORT_STYLE}</style></head><body>\n",
        super::animation::html_escape(title)
    );
    let mut table: Vec<Vec<String>> = Vec::new();
    let mut para: Vec<&str> = Vec::new();
    let flush_para = |o: &mut String, para: &mut Vec<&str>| {
        if !para.is_empty() {
            let _ = writeln!(o, "<p>{}</p>", inline(&para.join(" ")));
            para.clear();
        }
    };
    for l in md.lines() {
        let t = l.trim();
        if t.starts_with('|') {
            flush_para(&mut o, &mut para);
            table.push(cells(t));
            continue;
        }
        if !table.is_empty() {
            html_table(&mut o, &table);
            table.clear();
        }
        if let Some(h) = t.strip_prefix("## ") {
            flush_para(&mut o, &mut para);
            let _ = writeln!(o, "<h2>{}</h2>", inline(h));
        } else if let Some(h) = t.strip_prefix("# ") {
            flush_para(&mut o, &mut para);
            let _ = writeln!(o, "<h1>{}</h1>", inline(h));
        } else if t.is_empty() {
            flush_para(&mut o, &mut para);
        } else {
            para.push(t);
        }
    }
    flush_para(&mut o, &mut para);
    if !table.is_empty() {
        html_table(&mut o, &table);
    }
    if !plots.is_empty() {
        let _ = writeln!(o, "<h2>Plots</h2>");
        for (name, svg) in plots {
            let _ = writeln!(
                o,
                "<figure id=\"{name}\">{}<figcaption>{name}</figcaption></figure>",
                svg.trim_end()
            );
        }
    }
    o.push_str("</body></html>\n");
    o
}

const REPORT_STYLE: &str = "body{font-family:sans-serif;margin:24px;color:#222;max-width:1320px}\
table{border-collapse:collapse;margin:8px 0}th,td{border:1px solid #bbb;padding:3px 8px;\
text-align:left;font-size:14px}th{background:#eee}code{background:#f3f3f3;padding:0 3px}\
figure{margin:16px 0}figure svg{max-width:100%;height:auto}figcaption{font-size:13px;color:#555}";

/// The cells of a Markdown table row (`\|` is a bar inside a cell).
fn cells(row: &str) -> Vec<String> {
    let inner = row.trim().trim_start_matches('|');
    let inner = inner.strip_suffix('|').unwrap_or(inner);
    let mut out = vec![String::new()];
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                chars.next();
                if let Some(last) = out.last_mut() {
                    last.push('|');
                }
            }
            '|' => out.push(String::new()),
            _ => {
                if let Some(last) = out.last_mut() {
                    last.push(c);
                }
            }
        }
    }
    out.into_iter().map(|c| c.trim().to_string()).collect()
}

/// A table from its rows: the first is the header, a `---` rule row is
/// dropped.
fn html_table(o: &mut String, rows: &[Vec<String>]) {
    let rule = |r: &Vec<String>| {
        r.iter()
            .all(|c| !c.is_empty() && c.chars().all(|x| x == '-'))
    };
    o.push_str("<table>\n");
    for (i, r) in rows.iter().filter(|r| !rule(r)).enumerate() {
        let tag = if i == 0 { "th" } else { "td" };
        o.push_str("<tr>");
        for c in r {
            let _ = write!(o, "<{tag}>{}</{tag}>", inline(c));
        }
        o.push_str("</tr>\n");
    }
    o.push_str("</table>\n");
}

/// Inline Markdown: HTML-escaped text with `` `code` `` and `**bold**`.
fn inline(s: &str) -> String {
    let s = super::animation::html_escape(s);
    let mut o = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(o, "<code>{part}</code>");
        } else {
            for (k, b) in part.split("**").enumerate() {
                if k % 2 == 1 {
                    let _ = write!(o, "<strong>{b}</strong>");
                } else {
                    o.push_str(b);
                }
            }
        }
    }
    o
}
