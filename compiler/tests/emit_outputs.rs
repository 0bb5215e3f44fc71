//! Emission from a small synthetic solved gait of the five-link walker
//! (specs/five_link_walker.gait): every output file is written and its
//! contents are checked against the analytic trajectory it came from.
//!
//! The synthetic half stride (T = 0.7 s, 8 nodes, s = t/T) is exactly
//! representable by the collocation's cubic Hermite interpolant:
//!
//! ```text
//!   l_hip = −0.3 + 0.6 s       r_hip = 0.3 − 0.6 s
//!   l_knee = 0.2 + 1.2 s(1−s)  r_knee = 0.2
//! ```
//!
//! and it is periodic under the leg swap in positions, with the velocity
//! jump of the touchdown impact at the end (post-impact velocity = mirrored
//! start). The right (stance) foot sits at x = 0.1 m with
//! `F = [20(1−2s), 0, 392.4]` N.

use std::path::{Path, PathBuf};

use humanoid_runtime::Program;
use humanoid_runtime::program::model_hash;
use humanoidc::check::check_file;
use humanoidc::emit::{self, SpecInput, files};
use humanoidc::ir::Problem;
use humanoidc::solve::{
    BlockReport, CostTermValue, FootInfo, FootShape, GaitStatus, Kkt, NlpDims, NodeState,
    PhaseTrajectory, RobotInfo, SolvedGait, SpecSpan, Wrench,
};

const T: f64 = 0.7;
const NODES: usize = 8;

fn spec_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_link_walker.gait")
}

/// The five-link spec, tracking by time: the synthetic gait below is no
/// walk (its hip moves backward over the stance foot), so the spec's
/// phase tracking cannot index it ([`phase_tracking_needs_the_hip_to_move_forward`]).
fn problem() -> (Problem, String) {
    let (mut ir, text) = problem_as_written();
    if let Some(rt) = ir.runtime.as_mut() {
        rt.tracking = humanoidc::ir::Tracking::Time;
    }
    (ir, text)
}

fn problem_as_written() -> (Problem, String) {
    let path = spec_path();
    let out = check_file(&path);
    let text = std::fs::read_to_string(&path).expect("spec readable");
    (out.ir.expect("five_link_walker.gait checks"), text)
}

/// `tracking phase hip_forward` needs the variable to increase over the
/// half stride; the synthetic gait's hip moves backward, and no program
/// is written.
#[test]
fn phase_tracking_needs_the_hip_to_move_forward() {
    let (ir, text) = problem_as_written();
    assert_eq!(
        ir.runtime.as_ref().map(|r| r.tracking),
        Some(humanoidc::ir::Tracking::HipForward)
    );
    let dir = out_dir("emit_phase_refused");
    let _ = std::fs::remove_dir_all(&dir);
    let Err(e) = emit::write_all(
        &dir,
        &gait(FootShape::Point),
        &ir,
        SpecInput {
            path: Path::new("specs/five_link_walker.gait"),
            source: &text,
        },
        None,
    ) else {
        panic!("a program was written");
    };
    assert!(matches!(e, emit::EmitError::Tracking(_)), "{e}");
    assert!(
        e.to_string().contains("hip_forward does not increase"),
        "{e}"
    );
    assert!(!dir.join(files::PROGRAM_BIN).exists());
}

fn l_hip(s: f64) -> (f64, f64) {
    (-0.3 + 0.6 * s, 0.6 / T)
}
fn r_hip(s: f64) -> (f64, f64) {
    (0.3 - 0.6 * s, -0.6 / T)
}
fn l_knee(s: f64) -> (f64, f64, f64) {
    (
        0.2 + 1.2 * s * (1.0 - s),
        1.2 * (1.0 - 2.0 * s) / T,
        -2.4 / (T * T),
    )
}

fn span(line: u32) -> Option<SpecSpan> {
    Some(SpecSpan {
        start: 0,
        end: 1,
        line,
        col: 1,
    })
}

fn gait(shape: FootShape) -> SolvedGait {
    let nodes = (0..NODES)
        .map(|k| {
            let t = T * k as f64 / (NODES - 1) as f64;
            let s = t / T;
            let (lh, dlh) = l_hip(s);
            let (rh, drh) = r_hip(s);
            let (lk, dlk, alk) = l_knee(s);
            NodeState {
                t,
                q: vec![-0.25 + 0.5 * s, 0.8, 0.05, lh, lk, rh, 0.2],
                v: vec![0.5 / T, 0.0, 0.0, dlh, dlk, drh, 0.0],
                a: vec![0.0, 0.0, 0.0, 0.0, alk, 0.0, 0.0],
                tau: vec![10.0 * s, -5.0, 3.0, 20.0 * (1.0 - s)],
                wrenches: vec![
                    None,
                    Some(Wrench {
                        force: [20.0 * (1.0 - 2.0 * s), 0.0, 392.4],
                        torque: [39.24, -78.48 * s, 0.0],
                    }),
                ],
                feet: vec![[-0.4 + 0.8 * s, 0.0, 0.1 * s * (1.0 - s)], [0.1, 0.0, 0.0]],
                com: [-0.25 + 0.5 * s, 0.0, 0.75],
                com_vel: [0.5 / T, 0.0, 0.0],
            }
        })
        .collect();
    let foot = |name: &str, link: &str| FootInfo {
        name: name.into(),
        link: link.into(),
        shape: shape.clone(),
        mu_t: 0.8,
    };
    // The planar base's coordinates, then the joints': one velocity per
    // position.
    let coords: Vec<String> = [
        "base_x",
        "base_z",
        "base_pitch",
        "l_hip",
        "l_knee",
        "r_hip",
        "r_knee",
    ]
    .map(String::from)
    .to_vec();
    SolvedGait {
        robot: RobotInfo {
            name: "five_link_walker".into(),
            q_names: coords.clone(),
            v_names: coords,
            tau_names: ["l_hip", "l_knee", "r_hip", "r_knee"]
                .map(String::from)
                .to_vec(),
            tau_v_index: vec![3, 4, 5, 6],
            feet: vec![foot("left", "l_foot"), foot("right", "r_foot")],
            mass: 40.0,
        },
        phases: vec![PhaseTrajectory {
            name: "single_support".into(),
            contacts: vec![1],
            nodes,
            collocation_error: vec![1e-9, 2.5e-8, 3e-9, 0.0, 0.0, 4e-10, 1e-12],
        }],
        step_length: 0.5,
        duration: T,
        status: GaitStatus::Optimal,
        iterations: 17,
        solve_time: 0.25,
        backend: "sqp".into(),
        kkt: Kkt {
            primal: 3.2e-9,
            dual: 4.5e-7,
            complementarity: 1e-10,
        },
        objective: 1234.5,
        cost_terms: vec![CostTermValue {
            name: "torque_squared".into(),
            weight: 1.0,
            value: 1234.5,
            span: span(79),
        }],
        violations: vec![
            BlockReport {
                name: "dynamics".into(),
                kind: "equality".into(),
                rows: 84,
                max_violation: 3.2e-9,
                span: None,
            },
            BlockReport {
                name: "friction".into(),
                kind: "cone".into(),
                rows: 16,
                max_violation: 0.0,
                span: span(60),
            },
            BlockReport {
                name: "clearance".into(),
                kind: "inequality".into(),
                rows: 8,
                max_violation: 1.5e-8,
                span: span(70),
            },
        ],
        dims: NlpDims {
            variables: 190,
            equalities: 150,
            inequalities: 60,
            cone_rows: 24,
            jacobian_nonzeros: 2100,
            hessian_nonzeros: 900,
        },
        periodicity_error: 2e-10,
        mesh_rounds: Vec::new(),
        impacts: Vec::new(),
        clearances: Vec::new(),
    }
}

/// True if `svg` has a text element whose content is exactly `text`.
fn has_text(svg: &str, text: &str) -> bool {
    svg.lines().any(|l| l.trim() == text)
}

fn emit_into(dir: &Path, g: &SolvedGait) -> emit::Emitted {
    let (ir, text) = problem();
    let _ = std::fs::remove_dir_all(dir);
    emit::write_all(
        dir,
        g,
        &ir,
        SpecInput {
            path: Path::new("specs/five_link_walker.gait"),
            source: &text,
        },
        None,
    )
    .expect("write_all")
}

fn out_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> Self {
        let text = std::fs::read_to_string(path).expect("csv");
        let mut lines = text.lines();
        let header = lines
            .next()
            .expect("header")
            .split(',')
            .map(String::from)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        Self { header, rows }
    }
    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
    fn num(&self, row: &[String], name: &str) -> f64 {
        row[self.col(name)].parse().expect("number")
    }
    fn kind<'a>(&'a self, kind: &'a str) -> impl Iterator<Item = &'a Vec<String>> + 'a {
        self.rows.iter().filter(move |r| r[0] == kind)
    }
}

#[test]
fn writes_every_file() {
    let dir = out_dir("emit_every_file");
    let e = emit_into(&dir, &gait(FootShape::Point));
    let names: Vec<String> = e
        .files
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            files::SOLUTION,
            files::TRAJECTORY,
            files::REPORT,
            files::JOINT_ANGLES,
            files::TORQUES,
            files::GROUND,
            files::PROGRAM_JSON,
            files::PROGRAM_BIN
        ]
    );
    for p in &e.files {
        assert!(std::fs::metadata(p).expect("exists").len() > 100, "{p:?}");
    }
}

#[test]
fn csv_header_and_values() {
    let dir = out_dir("emit_csv");
    emit_into(&dir, &gait(FootShape::Point));
    let csv = Csv::read(&dir.join(files::TRAJECTORY));
    assert_eq!(
        csv.header[..10],
        [
            "kind",
            "phase",
            "t",
            "q.base_x",
            "q.base_z",
            "q.base_pitch",
            "q.l_hip",
            "q.l_knee",
            "q.r_hip",
            "q.r_knee"
        ]
    );
    for c in [
        "v.l_knee",
        "tau.r_knee",
        "F.left.x",
        "T.right.z",
        "cop.right.y",
        "fri.left.x",
        "zmp.x",
        "zmp.y",
        "gcom.x",
        "gcom.y",
        "com.z",
    ] {
        csv.col(c);
    }
    // 3 + 7 + 7 + 4 + 2 feet × 10 + 5 columns.
    assert_eq!(csv.header.len(), 46);
    let nodes: Vec<_> = csv.kind("node").collect();
    let control: Vec<_> = csv.kind("control").collect();
    assert_eq!(nodes.len(), NODES);
    // 0.7 s at 250 Hz: ticks 0..=175.
    assert_eq!(control.len(), 176);
    assert!(csv.rows.iter().all(|r| r.len() == csv.header.len()));

    let n3 = nodes[3];
    let s3 = 3.0 / 7.0;
    assert_eq!(n3[1], "single_support");
    assert!((csv.num(n3, "t") - 0.3).abs() < 1e-15);
    assert!((csv.num(n3, "q.l_hip") - l_hip(s3).0).abs() < 1e-15);
    assert!((csv.num(n3, "tau.l_hip") - 10.0 * s3).abs() < 1e-14);
    assert_eq!(csv.num(n3, "F.right.z"), 392.4);
    // The swing foot carries no wrench: empty cells.
    assert_eq!(n3[csv.col("F.left.z")], "");
    assert_eq!(n3[csv.col("fri.left.x")], "");
    // Eq. 3: p_f = p_r + [−T_y, T_x] / F_z = (0.1 + 0.2 s, 0.1).
    let fx = csv.num(n3, "fri.right.x");
    assert!((fx - (0.1 + 0.2 * s3)).abs() < 1e-12, "{fx}");
    assert!((csv.num(n3, "fri.right.y") - 0.1).abs() < 1e-12);
    // A point foot's CoP is its contact point; one foot: ZMP = FRI.
    assert_eq!(csv.num(n3, "cop.right.x"), 0.1);
    assert!((csv.num(n3, "zmp.x") - fx).abs() < 1e-12);
    assert!((csv.num(n3, "gcom.x") - (-0.25 + 0.5 * s3)).abs() < 1e-15);

    // Control rows: the Hermite interpolant reproduces the quadratic knee.
    let c25 = control[25];
    let t = csv.num(c25, "t");
    assert!((t - 0.1).abs() < 1e-15);
    let (q, dq, _) = l_knee(t / T);
    assert!((csv.num(c25, "q.l_knee") - q).abs() < 1e-12);
    assert!((csv.num(c25, "v.l_knee") - dq).abs() < 1e-12);
    assert!((csv.num(control[175], "t") - T).abs() < 1e-15);
}

#[test]
fn flat_sole_cop_is_clamped_fri_is_not() {
    let dir = out_dir("emit_flat");
    let g = gait(FootShape::Flat {
        length: 0.16,
        width: 0.09,
    });
    emit_into(&dir, &g);
    let csv = Csv::read(&dir.join(files::TRAJECTORY));
    let last = csv.kind("node").last().expect("rows");
    // FRI at (0.3, 0.1): outside the 16 × 9 cm sole around (0.1, 0);
    // the CoP sits on its corner (0.18, 0.045).
    assert!((csv.num(last, "fri.right.x") - 0.3).abs() < 1e-12);
    assert!((csv.num(last, "cop.right.x") - 0.18).abs() < 1e-12);
    assert!((csv.num(last, "cop.right.y") - 0.045).abs() < 1e-12);
    let svg = std::fs::read_to_string(dir.join(files::GROUND)).expect("svg");
    // The legend names the sole outlines and the stance foot's FRI path.
    assert!(has_text(&svg, "sole outlines"));
    assert!(has_text(&svg, "FRI right"));
    // The one stance placement: a closed grey outline of 5 points whose
    // pixel extents have the sole's 16 : 9 aspect (equal axis scales).
    let outlines: Vec<Vec<(f64, f64)>> = svg
        .lines()
        .filter(|l| l.starts_with("<polyline") && l.contains("stroke=\"#6E6E6E\""))
        .filter_map(|l| l.split("points=\"").nth(1))
        .map(|p| {
            p.split_whitespace()
                .filter_map(|xy| xy.split_once(','))
                .filter_map(|(x, y)| Some((x.parse().ok()?, y.trim_end_matches('"').parse().ok()?)))
                .collect()
        })
        .filter(|pts: &Vec<(f64, f64)>| pts.len() == 5)
        .collect();
    assert_eq!(outlines.len(), 1);
    let o = &outlines[0];
    assert_eq!(o[0], o[4]);
    let w = o.iter().map(|p| p.0).fold(f64::MIN, f64::max)
        - o.iter().map(|p| p.0).fold(f64::MAX, f64::min);
    let h = o.iter().map(|p| p.1).fold(f64::MIN, f64::max)
        - o.iter().map(|p| p.1).fold(f64::MAX, f64::min);
    assert!((w / h - 16.0 / 9.0).abs() < 0.1, "{w} x {h}");
}

#[test]
fn report_lines_and_snapshot() {
    let dir = out_dir("emit_report");
    emit_into(&dir, &gait(FootShape::Point));
    let report = std::fs::read_to_string(dir.join(files::REPORT)).expect("report");
    assert!(report.contains("| status | optimal |"));
    assert!(report.contains("| iterations | 17 |"));
    assert!(report.contains("| KKT dual (stationarity) | 4.500e-7 |"));
    assert!(report.contains("| torque_squared | 1 | 1.234e3 | 1.234e3 | 79:1 |"));
    assert!(
        report.contains("Largest violation: 1.500e-8 in `clearance` (inequality, spec line 70:1).")
    );
    assert!(report.contains("| friction | cone | 16 | 0 | 60:1 |"));
    assert!(report.contains("| variables | 190 |"));
    assert!(report.contains("| single_support | 8 | 0.000000 | 0.700000 | right | 2.500e-8 |"));
    insta::assert_snapshot!("five_link_synthetic_report", report);
}

#[test]
fn svgs_contain_their_series() {
    let dir = out_dir("emit_svg");
    emit_into(&dir, &gait(FootShape::Point));
    let angles = std::fs::read_to_string(dir.join(files::JOINT_ANGLES)).expect("svg");
    let torques = std::fs::read_to_string(dir.join(files::TORQUES)).expect("svg");
    let ground = std::fs::read_to_string(dir.join(files::GROUND)).expect("svg");
    for svg in [&angles, &torques, &ground] {
        assert!(svg.starts_with("<svg"), "{}", &svg[..40]);
        assert!(svg.trim_end().ends_with("</svg>"));
    }
    for j in ["l_hip", "l_knee", "r_hip", "r_knee"] {
        assert!(has_text(&angles, j), "{j} in joint_angles.svg");
        assert!(has_text(&torques, j), "{j} in torques.svg");
    }
    assert!(has_text(&angles, "q [rad]") && has_text(&torques, "tau [N m]"));
    for s in ["GCoM", "ZMP", "FRI left", "FRI right", "sole outlines"] {
        assert!(has_text(&ground, s), "{s} in ground.svg");
    }
    // One line per joint plus the legend samples: at least 4 polylines.
    assert!(angles.matches("<polyline").count() >= 4);
}

#[test]
fn program_round_trips_through_the_runtime_loader() {
    let dir = out_dir("emit_program");
    emit_into(&dir, &gait(FootShape::Point));
    let (ir, text) = problem();
    let urdf = std::fs::read(&ir.robot.urdf).expect("urdf");
    let hash = model_hash(&urdf, "root=planar");
    let json = Program::load(&dir.join(files::PROGRAM_JSON), &hash).expect("json loads");
    let bin = Program::load(&dir.join(files::PROGRAM_BIN), &hash).expect("bin loads");
    assert_eq!(json, bin);
    assert_eq!(
        json.spec_hash,
        humanoid_runtime::program::Sha256Digest::of(text.as_bytes())
    );
    assert_eq!(json.control_rate_hz, 250.0);
    assert!((json.stride_period - 2.0 * T).abs() < 1e-15);
    let names: Vec<&str> = json.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["l_hip", "l_knee", "r_hip", "r_knee"]);
    let phases: Vec<(&str, u8, Vec<String>)> = json
        .phases
        .iter()
        .map(|p| (p.name.as_str(), p.step, p.contacts.clone()))
        .collect();
    assert_eq!(
        phases,
        [
            ("single_support", 0, vec!["r_foot".to_string()]),
            ("single_support", 1, vec!["l_foot".to_string()])
        ]
    );
    let at = |name: &str, t: f64| {
        let i = json.joint_index(name).expect("joint");
        json.joints[i].reference.eval(t)
    };
    // First step: the solved references; second step: the mirror image.
    let (q, _) = at("l_hip", 0.2);
    assert!((q - l_hip(0.2 / T).0).abs() < 1e-12);
    let (q, _) = at("l_hip", T + 0.2);
    assert!((q - r_hip(0.2 / T).0).abs() < 1e-12);
    let (q, _) = at("r_knee", T + 0.3);
    assert!((q - l_knee(0.3 / T).0).abs() < 1e-12);
    // The touchdown impact: pre-impact hip velocity just before T, the
    // mirrored (post-impact) one just after.
    let (_, dq) = at("l_hip", T - 2e-6);
    assert!((dq - 0.6 / T).abs() < 1e-6, "{dq}");
    let (_, dq) = at("l_hip", T + 1e-4);
    assert!((dq + 0.6 / T).abs() < 1e-6, "{dq}");
    // Limits and drives from the spec. No motor block: an ideal torque
    // source at the spec's 100 N m, not an invented motor; the runtime
    // block's gains.
    let k = &json.joints[json.joint_index("l_knee").expect("knee")];
    assert_eq!((k.limits.q_min, k.limits.q_max), (0.0, 1.5));
    assert_eq!((k.limits.dq_max, k.limits.tau_max), (10.0, 100.0));
    assert_eq!(k.motor, None);
    assert_eq!(
        k.actuator(),
        humanoid_runtime::program::Actuator::TorqueSource { tau_max: 100.0 }
    );
    // The program carries its URDF and root: it builds its own model.
    assert_eq!(json.urdf.as_bytes(), urdf.as_slice());
    assert_eq!(json.root, humanoid_runtime::program::Root::Planar);
    assert_eq!(json.robot_model().expect("model").nv, 3 + 4);
    assert_eq!((k.gains.kp, k.gains.kd), (3000.0, 100.0));
    // Tracking by time (see `problem`); the program keeps the mirror map
    // its second step was unrolled through.
    assert_eq!(json.tracking, humanoid_runtime::program::Tracking::Time);
    assert_eq!(
        json.mirror.joint_pairs,
        [
            ("l_hip".to_string(), "r_hip".to_string()),
            ("l_knee".to_string(), "r_knee".to_string())
        ]
    );
    // Bound to this robot model: a floating-root model is refused.
    let other = model_hash(&urdf, "root=floating");
    let e = Program::load(&dir.join(files::PROGRAM_BIN), &other).expect_err("mismatch");
    assert!(
        e.to_string().contains("different") || e.to_string().contains("made for"),
        "{e}"
    );
}

#[test]
fn solution_json_restarts_the_same_gait() {
    let dir = out_dir("emit_solution");
    let g = gait(FootShape::Point);
    emit_into(&dir, &g);
    let back = emit::read_solution(&dir.join(files::SOLUTION)).expect("reads");
    assert_eq!(back, g);
}

#[test]
fn same_input_same_bytes() {
    let (a, b) = (out_dir("emit_det_a"), out_dir("emit_det_b"));
    let g = gait(FootShape::Flat {
        length: 0.16,
        width: 0.09,
    });
    let ea = emit_into(&a, &g);
    let eb = emit_into(&b, &g);
    for (pa, pb) in ea.files.iter().zip(&eb.files) {
        let (x, y) = (std::fs::read(pa).expect("a"), std::fs::read(pb).expect("b"));
        assert!(x == y, "{pa:?} differs between runs");
    }
}

#[test]
fn numbers_round_trip() {
    for x in [
        0.0,
        -0.0,
        1e-17,
        -2.5e-5,
        1e-4,
        0.1,
        392.4,
        1.0 / 3.0,
        9.99e6,
        1e7,
        6.02e23,
    ] {
        let s = emit::fmt_num(x);
        assert_eq!(s.parse::<f64>().expect("parses"), x, "{s}");
    }
    assert_eq!(emit::fmt_num(-0.0), "0");
    assert_eq!(emit::fmt_num(1e-17), "1e-17");
    assert_eq!(emit::fmt_num(0.25), "0.25");
}

#[test]
fn report_has_the_verification_section() {
    use humanoidc::verify::{
        DefectScan, NodeChecks, PathCheck, PhaseVerification, Verification, Worst,
    };
    let w = |value: f64, t: f64, at: &str| Worst {
        value,
        t,
        at: at.into(),
    };
    let v = Verification {
        rate: 1000.0,
        phases: vec![PhaseVerification {
            name: "single_support".into(),
            defects: DefectScan {
                samples: 701,
                qdot: w(2.5e-4, 0.023, "r_knee"),
                vdot: w(9.75e-3, 0.006, "r_knee"),
                per_interval: vec![9.75e-3; 24],
            },
            nodes: NodeChecks {
                fri_nodes: 8,
                fri_inside: true,
                fri_outside: Worst::default(),
                min_fz: Some(198.6125),
                friction: Worst::default(),
            },
            interval_worst: vec![9.75e-3; 24],
        }],
        constraints: vec![
            PathCheck {
                name: "limits".into(),
                what: "position bounds".into(),
                unit: "rad",
                span: span(55),
                samples: 2804,
                worst: w(2.49e-4, 0.65, "r_knee"),
            },
            PathCheck {
                name: "friction".into(),
                what: "friction cone ‖F_t‖ − μ_t F_z".into(),
                unit: "N",
                span: span(60),
                samples: 701,
                worst: Worst::default(),
            },
        ],
        periodicity: Some(1.5e-11),
        lowest: humanoidc::verify::Lowest {
            z: 0.0,
            what: "the contact point of `right`".into(),
            t: 0.0,
        },
        clearances: vec![humanoidc::verify::Clearance {
            name: "self_collision".into(),
            what: "sole gap".into(),
            bound: 0.02,
            min: 0.0312,
            t: 0.25,
            at: "`left` – `right`".into(),
        }],
    };
    let report = emit::report::report_md(
        &gait(FootShape::Point),
        Path::new("specs/five_link_walker.gait"),
        200.0,
        Some(&v),
    );
    let section = report
        .split("\n## Verification\n")
        .nth(1)
        .expect("verification section");
    assert!(section.contains(
        "| single_support | 701 | 2.500e-4 | r_knee t=0.0230 s | 9.750e-3 | r_knee t=0.0060 s | yes (8) | 0 | 198.613 | 0 |"
    ));
    assert!(section.contains(
        "| limits | position bounds | rad | 2804 | 2.490e-4 | r_knee t=0.6500 s | 55:1 |"
    ));
    assert!(
        section.contains("| friction | friction cone ‖F_t‖ − μ_t F_z | N | 701 | 0 | — | 60:1 |")
    );
    assert!(section.contains("Periodicity error (from the solution values): 1.500e-11."));
    assert!(
        section.contains(
            "| self_collision | sole gap | 0.0312 | 0.0200 | `left` – `right` | 0.2500 s |"
        )
    );
    assert!(
        v.summary()
            .contains("min sole gap 0.0312 m (`left` – `right` at 0.250 s)")
    );
    assert!(
        v.summary()
            .contains("worst path violation 2.5e-4 rad (limits position bounds, line 55)")
    );
    // Without a verification the report ends with the grid.
    let plain = emit::report::report_md(
        &gait(FootShape::Point),
        Path::new("specs/five_link_walker.gait"),
        200.0,
        None,
    );
    assert!(!plain.contains("## Verification"));
}
