//! `humanoidc nlp SPEC`: a stable text report of the lowered NLP's
//! structure — variable blocks, constraint groups with their kinds, row
//! counts and spec lines, Jacobian and Hessian nonzeros, and an ASCII
//! picture of the Jacobian's sparsity for small problems.
//!
//! The report is deterministic: everything is iterated in lowering order
//! (no hash maps) and only integers are printed, so two runs give the same
//! bytes (the snapshot tests rely on it).

use std::fmt::Write;

use humanoid_nlp::{BlockKind, Nlp};

use crate::lower::{GaitNlp, GroupKind};
use crate::source::Sources;

/// Largest number of variables for which the sparsity picture is drawn.
pub const PICTURE_MAX_VARS: usize = 1000;
const PIC_COLS: usize = 96;
const PIC_ROWS: usize = 48;

/// Renders the report of `nlp` (spans resolved against `sources`).
pub fn report(nlp: &GaitNlp, sources: &Sources) -> String {
    let mut s = String::new();
    let r = &nlp.robot;
    let _ = writeln!(
        s,
        "robot: nq {}, nv {}, actuated {}, feet {}",
        r.nq,
        r.nv,
        r.nu(),
        r.feet.len()
    );
    let _ = writeln!(s, "phases:");
    for ph in &nlp.phases {
        let feet: Vec<&str> = ph
            .contacts
            .iter()
            .map(|&f| r.feet[f].name.as_str())
            .collect();
        let dur = match ph.dur {
            crate::lower::DurLayout::Fixed(_) => "fixed",
            crate::lower::DurLayout::Var(_) => "free",
        };
        let _ = writeln!(
            s,
            "  {:<20} nodes {:>3}  contacts [{}]  duration {dur}",
            ph.name,
            ph.nodes,
            feet.join(", ")
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "variables: {}", nlp.num_variables());
    for vb in &nlp.var_blocks {
        let _ = writeln!(s, "  {:<32} {:>6}", vb.name, vb.len);
    }
    let (lo, hi) = nlp.bounds();
    let bounded = lo
        .iter()
        .zip(hi)
        .filter(|(l, h)| l.is_finite() || h.is_finite())
        .count();
    let _ = writeln!(s, "  {:<32} {:>6}", "(with a finite bound)", bounded);
    let _ = writeln!(s);

    // Rows per group, in group order.
    let ng = nlp.groups.len();
    let mut rows = vec![0usize; ng];
    let mut blocks = vec![0usize; ng];
    let mut eq = 0;
    let mut ineq = 0;
    let mut cone_rows = 0;
    let mut cones = 0;
    for b in nlp.block_list() {
        let g = b.tag as usize;
        rows[g] += b.rows();
        blocks[g] += 1;
        match &b.kind {
            BlockKind::Equality { rhs } => eq += rhs.len(),
            BlockKind::Inequality { lower, upper } => {
                for (l, u) in lower.iter().zip(upper) {
                    if l == u {
                        eq += 1;
                    } else {
                        ineq += 1;
                    }
                }
            }
            BlockKind::SecondOrderCone { dim } => {
                cone_rows += dim;
                cones += 1;
            }
        }
    }
    let _ = writeln!(
        s,
        "constraints: {} rows in {} blocks",
        nlp.num_rows(),
        nlp.block_list().len()
    );
    let _ = writeln!(
        s,
        "  {:<10} {:>6} {:>6} {:>5}  group",
        "kind", "rows", "blocks", "line"
    );
    for (g, grp) in nlp.groups.iter().enumerate() {
        let line = grp
            .span
            .map(|sp| sources.line_col(sp.file, sp.start).0.to_string())
            .unwrap_or_else(|| "-".into());
        let (r_, b_) = if grp.kind == GroupKind::Bounds {
            ("-".to_string(), "-".to_string())
        } else {
            (rows[g].to_string(), blocks[g].to_string())
        };
        let _ = writeln!(
            s,
            "  {:<10} {:>6} {:>6} {:>5}  {} ({})",
            grp.kind.name(),
            r_,
            b_,
            line,
            grp.name,
            grp.what
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "totals:");
    let _ = writeln!(s, "  variables              {:>7}", nlp.num_variables());
    let _ = writeln!(s, "  equality rows          {:>7}", eq);
    let _ = writeln!(s, "  inequality rows        {:>7}", ineq);
    let _ = writeln!(
        s,
        "  cone rows              {:>7} ({} cones)",
        cone_rows, cones
    );
    let jac = nlp.jacobian_structure();
    let _ = writeln!(s, "  jacobian nonzeros      {:>7}", jac.len());
    let _ = writeln!(
        s,
        "  hessian nonzeros (low) {:>7}",
        nlp.hessian_structure().len()
    );
    let _ = writeln!(
        s,
        "  cost terms             {:>7} ({})",
        nlp.cost_terms.len(),
        nlp.cost_terms
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    if nlp.num_variables() <= PICTURE_MAX_VARS && nlp.num_rows() > 0 {
        let _ = writeln!(s);
        let n = nlp.num_variables();
        let m = nlp.num_rows();
        let cstep = n.div_ceil(PIC_COLS.min(n));
        let rstep = m.div_ceil(PIC_ROWS.min(m));
        let cols = n.div_ceil(cstep);
        let prow = m.div_ceil(rstep);
        let _ = writeln!(
            s,
            "jacobian sparsity ({m} x {n}, one character per {} rows x {} columns):",
            rstep, cstep
        );
        let mut grid = vec![vec![false; cols]; prow];
        for &(r, c) in &jac {
            grid[(r / rstep).min(prow - 1)][(c / cstep).min(cols - 1)] = true;
        }
        for row in grid {
            let line: String = row.iter().map(|&b| if b { '#' } else { '.' }).collect();
            let _ = writeln!(s, "  |{line}|");
        }
    }
    s
}
