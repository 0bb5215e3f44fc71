//! The lowered NLP's evaluation and partition: the Jacobian with the node
//! dynamics shared between kernels equals the per-kernel dual-number
//! Jacobian; the element partition (`Nlp::elements`) adds up to the
//! objective gradient, gives every nonlinear row an owner, and an owned row
//! depends only on its element's variables.

use std::path::Path;

use humanoid_nlp::{Nlp, Structure};
use humanoidc::lower::GaitNlp;

mod common;

fn lower(spec: &str, nodes: Option<&[usize]>) -> GaitNlp {
    humanoidc::solve::run::lower_with_guess(&common::spec_problem(spec, nodes), None)
        .expect("lowers")
}

/// Checks the element contract of `nlp`; returns (elements, unowned rows).
fn check_partition(nlp: &GaitNlp) -> (usize, usize) {
    let st = Structure::of(nlp).expect("structure with elements is consistent");
    let elements = &st.elements;
    assert!(!elements.is_empty());
    let (n, m) = (st.n, st.m);
    let xa = common::perturbed(nlp, 0x5eed_0001, 0.02);
    let xb = common::perturbed(nlp, 0x5eed_0002, 0.02);

    // Objective parts sum to the gradient.
    for x in [&xa, &xb] {
        let mut grad = vec![0.0; n];
        nlp.gradient(x, &mut grad);
        let mut sum = vec![0.0; n];
        for (e, el) in elements.iter().enumerate() {
            if !el.objective {
                continue;
            }
            let mut loc = vec![0.0; el.vars.len()];
            nlp.element_objective_gradient(e, x, &mut loc);
            for (k, &j) in el.vars.iter().enumerate() {
                sum[j] += loc[k];
            }
        }
        let scale = grad.iter().fold(0.0f64, |a, g| a.max(g.abs()));
        assert!(scale > 0.0, "the objective has a gradient");
        for j in 0..n {
            assert!(
                (grad[j] - sum[j]).abs() <= 1e-12 * scale,
                "gradient entry {j}: {} vs element sum {}",
                grad[j],
                sum[j]
            );
        }
    }

    // Jacobian at two points; entries summed per (row, col).
    let js = nlp.jacobian_structure();
    let mut ja = vec![0.0; js.len()];
    let mut jb = vec![0.0; js.len()];
    nlp.jacobian_values(&xa, &mut ja);
    nlp.jacobian_values(&xb, &mut jb);
    let mut owner = vec![None; m];
    for (e, el) in elements.iter().enumerate() {
        for &r in &el.rows {
            owner[r] = Some(e);
        }
    }
    let mut sum_a = std::collections::BTreeMap::new();
    let mut sum_b = std::collections::BTreeMap::new();
    for (k, &(r, c)) in js.iter().enumerate() {
        *sum_a.entry((r, c)).or_insert(0.0) += ja[k];
        *sum_b.entry((r, c)).or_insert(0.0) += jb[k];
    }
    let mut changed_rows = vec![false; m];
    for (&(r, c), &va) in &sum_a {
        let vb = sum_b[&(r, c)];
        let constant = va == vb;
        changed_rows[r] |= !constant;
        if let Some(e) = owner[r] {
            assert!(
                constant || elements[e].vars.contains(&c),
                "row {r} (element {e}) varies in variable {c} outside the element"
            );
        }
    }
    let unowned = (0..m).filter(|&r| owner[r].is_none()).count();
    for r in 0..m {
        assert!(
            owner[r].is_some() || !changed_rows[r],
            "row {r} is nonlinear but owned by no element"
        );
    }
    // The partition is not trivial: the nonlinear rows do vary.
    assert!(changed_rows.iter().filter(|&&c| c).count() > m / 2);
    (elements.len(), unowned)
}

#[test]
fn five_link_walker_elements() {
    let nlp = lower("five_link_walker.gait", None);
    let (elements, unowned) = check_partition(&nlp);
    // 24 intervals + the periodicity (the foot placements have no variable
    // of their own in the plane and belong to the intervals at their
    // nodes); no linear rows (fixed period).
    assert_eq!(elements, 24 + 1);
    assert_eq!(unowned, 0);
}

#[test]
fn tud17_elements() {
    let nlp = lower("tud17_half_stride.gait", Some(&[5, 3]));
    let (elements, unowned) = check_partition(&nlp);
    // 4 + 2 intervals; the SLS->DLS event, the periodic state and wrench
    // rows, the landing foot's placement (with its lateral variable; the
    // first stance foot's belongs to the first interval). The period row
    // (the durations add up to the fixed 1 s) is linear and owned by none.
    assert_eq!(elements, 6 + 4);
    assert_eq!(unowned, 1);
}

/// [`common::assert_shared_jacobian`] at two perturbed points.
fn assert_shared_jacobian(label: &str, nlp: &GaitNlp) {
    let points = [0x0dd_0001, 0x0dd_0002].map(|seed| common::perturbed(nlp, seed, 0.05));
    common::assert_shared_jacobian(label, nlp, points);
}

#[test]
fn five_link_walker_shared_jacobian_matches_per_kernel_duals() {
    let nlp = lower("five_link_walker.gait", None);
    assert_shared_jacobian("five-link", &nlp);
}

#[test]
fn tud17_shared_jacobian_matches_per_kernel_duals() {
    let nlp = lower("tud17_half_stride.gait", Some(&[5, 3]));
    assert_shared_jacobian("tud17", &nlp);
}

/// The kinematic form adds the stance-hold rows (both knots' `q`), whose
/// Jacobian seeds only those columns: checked against the unmasked
/// per-kernel duals like the full NLP's.
#[test]
fn tud17_kinematic_form_jacobian_matches_per_kernel_duals() {
    let full = lower("tud17_half_stride.gait", Some(&[5, 3]));
    let p = common::spec_problem("tud17_half_stride.gait", Some(&[5, 3]));
    let robot = humanoidc::lower::RobotModel::from_ir(&p).expect("robot");
    let mut kin = GaitNlp::kinematic(&p, robot).expect("lowers");
    assert!(
        kin.num_rows() > full.num_rows(),
        "stance-hold rows appended"
    );
    kin.x0 = full.x0.clone();
    assert_shared_jacobian("tud17 kinematic form", &kin);
}

#[test]
fn tud17_guess_unloads_the_lifting_foot_and_keeps_interior_defects_small() {
    let nlp = lower("tud17_half_stride.gait", None);
    let st = Structure::of(&nlp).expect("consistent");
    let mut x = vec![0.0; st.n];
    nlp.initial_point(&mut x);
    let mut g = vec![0.0; st.m];
    nlp.constraints(&x, &mut g);
    let v = st.block_violations(&g);
    let worst = |pred: &dyn Fn(&str) -> bool| {
        v.iter()
            .filter(|b| pred(&b.name))
            .map(|b| b.max_violation)
            .fold(0.0f64, f64::max)
    };
    // Wrench rows are in units of the robot's weight: the static split puts
    // the weight on the leading foot by the end of the DLS, so the lifting
    // foot's lift-off wrench is a small share of it.
    let liftoff = worst(&|n| n.starts_with("liftoff_force"));
    assert!(liftoff < 0.05, "lift-off wrench {liftoff} of the weight");
    // Interior SLS intervals (away from the kinked start and the touchdown)
    // follow the contact dynamics of the guessed torques.
    let interior = worst(&|n| {
        n.strip_prefix("dynamics[sls][")
            .and_then(|r| r.trim_end_matches(']').parse::<usize>().ok())
            .is_some_and(|k| (5..25).contains(&k))
    });
    assert!(interior < 0.05, "interior defect {interior}");
}

#[test]
fn the_base_quaternion_is_unit_at_the_first_node() {
    // tud17 on a small grid: the unit_quaternion row is |q|² − 1 of node 0's
    // base quaternion, so it is 0 at the (unit) guess and s² − 1 when the
    // quaternion is scaled by s (equality rows are kernel(x) = 0, so the
    // kernel carries the − 1).
    let nlp = lower("tud17_half_stride.gait", Some(&[4, 3]));
    let blocks = nlp.block_list();
    let mut row = 0;
    let mut at = None;
    for b in blocks {
        if b.name == "unit_quaternion" {
            at = Some(row);
        }
        row += b.rows();
    }
    let at = at.expect("a unit_quaternion block");
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut x);
    let q0 = nlp.node_start(0, 0);
    let norm2: f64 = x[q0 + 3..q0 + 7].iter().map(|u| u * u).sum();
    assert!((norm2 - 1.0).abs() < 1e-12, "guess |q|² = {norm2}");
    let mut g = vec![0.0; nlp.num_rows()];
    nlp.constraints(&x, &mut g);
    assert!(g[at].abs() < 1e-12, "{}", g[at]);
    for u in &mut x[q0 + 3..q0 + 7] {
        *u *= 0.5;
    }
    nlp.constraints(&x, &mut g);
    assert!((g[at] + 0.75).abs() < 1e-12, "{}", g[at]);
}

/// The kinematic form the infeasibility diagnosis solves: the same NLP with
/// one `contact` group per phase appended, whose rows are the stance foot's
/// displacement between consecutive nodes. On five_link (one phase, right
/// foot in contact, 25 nodes, planar: x and z rows) that is 24 × 2 rows,
/// zero where the stance foot stands still and ±δ when one node's base is
/// moved by δ along x. The groups that read the node dynamics are exactly
/// the dynamics defects and the contact-force conditions.
#[test]
fn the_kinematic_form_holds_the_stance_foot_in_place() {
    let p = common::spec_problem("five_link_walker.gait", None);
    let robot = humanoidc::lower::RobotModel::from_ir(&p).expect("robot");
    let full = GaitNlp::new(&p, robot.clone()).expect("lowers");
    let kin = GaitNlp::kinematic(&p, robot).expect("lowers");
    assert_eq!(kin.num_variables(), full.num_variables());
    assert_eq!(kin.groups[..full.groups.len()], full.groups[..]);
    assert_eq!(kin.groups.len(), full.groups.len() + 1);
    let contact = kin.groups.len() - 1;
    assert_eq!(kin.groups[contact].name, "contact");
    let reads: Vec<&str> = (0..kin.groups.len())
        .filter(|&g| kin.group_reads_dynamics(g))
        .map(|g| kin.groups[g].name.as_str())
        .collect();
    assert_eq!(reads, ["dynamics", "friction", "push"]);
    let rows: Vec<(usize, usize)> = {
        let mut r = 0;
        let mut out = Vec::new();
        for b in kin.block_list() {
            if b.tag as usize == contact {
                out.push((r, b.rows()));
            }
            r += b.rows();
        }
        out
    };
    assert_eq!(rows.len(), 24);
    assert!(rows.iter().all(|&(_, n)| n == 2));

    // A still configuration: every node the same as node 0.
    let stride = kin.shape.per_node();
    let mut x = vec![0.0; kin.num_variables()];
    kin.initial_point(&mut x);
    let node0: Vec<f64> = x[..stride].to_vec();
    for k in 1..25 {
        x[k * stride..(k + 1) * stride].copy_from_slice(&node0);
    }
    let mut g = vec![0.0; kin.num_rows()];
    kin.constraints(&x, &mut g);
    for &(r, n) in &rows {
        for v in &g[r..r + n] {
            assert!(v.abs() < 1e-12, "still foot moved: {v}");
        }
    }
    // Node 3's base moved 1 cm forward: intervals 2 and 3 see ±1 cm in x.
    let delta = 0.01;
    x[3 * stride] += delta;
    kin.constraints(&x, &mut g);
    for (k, &(r, _)) in rows.iter().enumerate() {
        let want = match k {
            2 => delta,
            3 => -delta,
            _ => 0.0,
        };
        assert!(
            (g[r] - want).abs() < 1e-12,
            "interval {k}: {} vs {want}",
            g[r]
        );
        assert!(g[r + 1].abs() < 1e-12, "interval {k} z: {}", g[r + 1]);
    }
}

#[test]
fn tud17_motors_put_their_reflected_rotor_inertia_on_the_joints() {
    // `rotor_inertia 1.1e-6 kg*m^2` with gear ratio 150 on every motor:
    // armature 150² · 1.1e-6 = 0.02475 kg m² on each actuated joint's
    // velocity, none on the floating base; the node dynamics sees it (M's
    // diagonal at a joint is at least the armature).
    let nlp = lower("tud17_half_stride.gait", None);
    let r = &nlp.robot;
    let arm = 150.0 * 150.0 * 1.1e-6;
    assert_eq!(r.act_v.len(), 12);
    for (i, &a) in r.model.armature.iter().enumerate() {
        let want = if r.act_v.contains(&i) { arm } else { 0.0 };
        assert!((a - want).abs() < 1e-15, "velocity {i}: {a}");
    }
    let mut data = humanoid_dynamics::Data::<f64>::new(&r.model);
    let q = r.model.neutral::<f64>();
    let m = humanoid_dynamics::crba::crba(&r.model, &mut data, &q);
    for &iv in &r.act_v {
        assert!(m[(iv, iv)] > arm, "M[{iv}, {iv}] = {}", m[(iv, iv)]);
    }
}

/// The last bracketed index of a block label (`dynamics[sls][7]` → 7) and
/// the label without it, when the index is a number.
fn split_index(label: &str) -> Option<(&str, usize)> {
    let open = label.rfind('[')?;
    let k = label[open + 1..].strip_suffix(']')?.parse().ok()?;
    Some((&label[..open], k))
}

#[test]
fn multipliers_carry_over_to_a_grid_with_every_interval_halved() {
    let spec = "five_link_walker.gait";
    let coarse = lower(spec, None);
    let nodes: Vec<usize> = coarse.phases.iter().map(|ph| 2 * ph.nodes - 1).collect();
    let fine = lower(spec, Some(&nodes));
    let (sc, sf) = (
        Structure::of(&coarse).expect("consistent"),
        Structure::of(&fine).expect("consistent"),
    );
    // Distinct values, so that a row or variable taken from the wrong site
    // shows.
    let lambda: Vec<f64> = (0..sc.m).map(|r| 1.0 + r as f64).collect();
    let z: Vec<f64> = (0..sc.n).map(|j| -1.0 - j as f64).collect();

    // Onto its own grid: the identity.
    let same = coarse.carry_multipliers(&coarse, &lambda, &z);
    assert_eq!(same.constraint_multipliers, lambda);
    assert_eq!(same.bound_multipliers, z);

    let w = fine.carry_multipliers(&coarse, &lambda, &z);
    assert_eq!(w.constraint_multipliers.len(), sf.m);
    assert_eq!(w.bound_multipliers.len(), sf.n);
    let rows_of = |st: &Structure, b: usize| st.block_offsets[b]..st.block_offsets[b + 1];
    let old: std::collections::HashMap<&str, usize> = sc
        .blocks
        .iter()
        .enumerate()
        .map(|(b, blk)| (blk.name.as_str(), b))
        .collect();
    let (mut nodes_checked, mut defects_checked) = (0, 0);
    for (b, blk) in sf.blocks.iter().enumerate() {
        // New node 2k is old node k; new interval j lies in old interval
        // j / 2. Blocks without a node index (events, periodicity) keep
        // their label.
        let want = match split_index(&blk.name) {
            Some((stem, j)) if stem.starts_with("dynamics") => {
                defects_checked += 1;
                Some(format!("{stem}[{}]", j / 2))
            }
            Some((stem, k)) if stem.contains('[') => (k % 2 == 0).then(|| {
                nodes_checked += 1;
                format!("{stem}[{}]", k / 2)
            }),
            _ => Some(blk.name.clone()),
        };
        let Some(want) = want else { continue };
        let ob = *old
            .get(want.as_str())
            .unwrap_or_else(|| panic!("{} has no counterpart {want}", blk.name));
        assert_eq!(
            &w.constraint_multipliers[rows_of(&sf, b)],
            &lambda[rows_of(&sc, ob)],
            "{} from {want}",
            blk.name
        );
    }
    assert!(nodes_checked > 20 && defects_checked > 20);
    // Bound multipliers: node 2k of the fine grid is node k of the coarse.
    let per = fine.shape.per_node();
    for (p, ph) in coarse.phases.iter().enumerate() {
        for k in 0..ph.nodes {
            let (a, b) = (coarse.node_start(p, k), fine.node_start(p, 2 * k));
            assert_eq!(&w.bound_multipliers[b..b + per], &z[a..a + per]);
        }
    }
}

#[test]
fn the_guess_puts_the_placement_variables_where_the_feet_are() {
    // tud17's placement variable (where the foot put down lands
    // laterally) is set by the heuristic guess from that foot at its node,
    // so its row holds there.
    let nlp = lower("tud17_half_stride.gait", None);
    let st = Structure::of(&nlp).expect("consistent");
    let place = nlp
        .var_blocks
        .iter()
        .find(|b| b.name == "foot placements")
        .expect("placement variables");
    let cols = place.start..place.start + place.len;
    let mut x = vec![0.0; st.n];
    nlp.initial_point(&mut x);
    let mut g = vec![0.0; st.m];
    nlp.constraints(&x, &mut g);
    let mut jac = vec![0.0; st.jacobian.len()];
    nlp.jacobian_values(&x, &mut jac);
    // The rows `p_axis(q) − target` of the placement blocks (others, such
    // as the periodicity with the step offset, read the variables too).
    let block_of = |r: usize| st.block_offsets.partition_point(|&o| o <= r) - 1;
    let rows: Vec<usize> = st
        .jacobian
        .iter()
        .zip(&jac)
        .filter(|&(&(r, c), &d)| {
            cols.contains(&c)
                && d == -1.0
                && st.blocks[block_of(r)].name.starts_with("foot_placement")
        })
        .map(|(&(r, _), _)| r)
        .collect();
    assert_eq!(rows.len(), place.len);
    for r in rows {
        assert!(g[r].abs() < 1e-12, "placement row {r}: {}", g[r]);
    }
}

#[test]
fn specific_resistance_takes_its_speed_at_the_middle_of_a_ranged_period() {
    // J_e2 divides by m g v with v = s / T at the nominal period. Shares of
    // a period of 1 s .. 2 s last as long as shares of a fixed 1.5 s (the
    // range's middle), so at the same point the two NLPs have the same
    // cost.
    use humanoidc::ir::{CostKind, CostTerm, Period};
    let base = common::spec_problem("tud17_half_stride.gait", None);
    let with_period = |period| {
        let mut p = base.clone();
        p.gait.period = period;
        p.costs = vec![CostTerm {
            kind: CostKind::SpecificResistance(Default::default()),
            weight: 1.0,
            per_step: false,
        }];
        humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers")
    };
    let ranged = with_period(Period::Between(1.0, 2.0));
    let fixed = with_period(Period::Fixed(1.5));
    assert_eq!(ranged.num_variables(), fixed.num_variables());
    let x = common::perturbed(&fixed, 7, 0.05);
    let (a, b) = (ranged.objective(&x), fixed.objective(&x));
    assert!(b > 1e-3, "cost {b}");
    assert!((a - b).abs() <= 1e-12 * b, "ranged {a} against fixed {b}");
}

/// A `joint` block's `armature` puts a reflected inertia on the joint
/// without any motor data (the five-link walker has none): M grows by
/// exactly that much on the joints it names, and nowhere else.
#[test]
fn a_joint_armature_needs_no_motor_data() {
    let path = common::spec_path("five_link_walker.gait");
    let text = std::fs::read_to_string(&path).expect("spec").replacen(
        "    joint *_knee {",
        "    joint *_hip { armature 0.83 kg*m^2 }\n    joint *_knee {",
        1,
    );
    let out = humanoidc::check::check_source(&path, text);
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    let with =
        humanoidc::solve::run::lower_with_guess(&out.ir.expect("checks"), None).expect("lowers");
    let without = lower("five_link_walker.gait", None);
    let mass = |nlp: &GaitNlp| {
        let r = &nlp.robot;
        let mut data = humanoid_dynamics::Data::<f64>::new(&r.model);
        let q = r.model.neutral::<f64>();
        humanoid_dynamics::crba::crba(&r.model, &mut data, &q).clone()
    };
    let d = mass(&with) - mass(&without);
    let hips: Vec<usize> = with
        .robot
        .v_names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.ends_with("_hip"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(hips.len(), 2, "{:?}", with.robot.v_names);
    for i in 0..d.nrows() {
        for j in 0..d.ncols() {
            let want = if i == j && hips.contains(&i) {
                0.83
            } else {
                0.0
            };
            assert!(
                (d[(i, j)] - want).abs() < 1e-12,
                "M[{i}, {j}] grew by {}",
                d[(i, j)]
            );
        }
    }
}

/// The URDF's transmissions carry the drives' reflected inertia: the
/// five-link walker from `tests/cases/robots/five_link_transmissions.urdf`
/// (each joint G = 50, J_rotor = 3.32e-4 kg m², in four conventions) gets
/// `G² J_rotor = 0.83 kg m²` on the diagonal of M at each of its four
/// joints. At the neutral pose (legs straight below the hip) the hand
/// computation from the RABBIT parameters is, about the pitch axis,
/// `M_knee = I_tibia + m_tibia 0.272² + 0.83` and `M_hip = I_femur +
/// m_femur 0.237² + I_tibia + m_tibia (0.4 + 0.272)² + 0.83`. A spec's
/// `joint … { armature … }` takes the transmission's place on that joint.
#[test]
fn urdf_transmissions_enter_the_mass_matrix() {
    let case = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/cases/warnings/five_link_transmissions.gait");
    let text = std::fs::read_to_string(&case).expect("case");
    let mass = |text: String| {
        let out = humanoidc::check::check_source(&case, text);
        let p = out.ir.expect("checks");
        let nlp = humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers");
        let r = &nlp.robot;
        let mut data = humanoid_dynamics::Data::<f64>::new(&r.model);
        let q = r.model.neutral::<f64>();
        let m = humanoid_dynamics::crba::crba(&r.model, &mut data, &q).clone();
        let at = |name: &str| {
            let i = r.v_names.iter().position(|n| n == name).expect(name);
            m[(i, i)]
        };
        [at("l_hip"), at("r_hip"), at("l_knee"), at("r_knee")]
    };
    let (i_femur, m_femur, i_tibia, m_tibia) = (1.08, 6.8, 0.93, 3.2);
    let armature = 50.0_f64.powi(2) * 3.32e-4;
    assert!((armature - 0.83).abs() < 1e-12);
    let knee = i_tibia + m_tibia * 0.272_f64.powi(2) + armature;
    let hip = i_femur
        + m_femur * 0.237_f64.powi(2)
        + i_tibia
        + m_tibia * (0.4_f64 + 0.272).powi(2)
        + armature;
    let got = mass(text.clone());
    for (g, want) in got.iter().zip([hip, hip, knee, knee]) {
        assert!((g - want).abs() < 1e-12, "{got:?} against {hip}, {knee}");
    }
    // The spec's armature on the left hip replaces the imported 0.83.
    let spec = text.replacen(
        "    joint *_knee {",
        "    joint l_hip { armature 0.1 kg*m^2 }\n    joint *_knee {",
        1,
    );
    assert_ne!(spec, text, "the case's joint blocks moved");
    let got = mass(spec);
    assert!((got[0] - (hip - armature + 0.1)).abs() < 1e-12, "{got:?}");
    assert!((got[1] - hip).abs() < 1e-12, "{got:?}");
}
