//! Emission from a small synthetic solved gait of the five-link walker
//! (specs/five_link_walker.gait, `five_link_synthetic`): every output file
//! is written and its contents are checked against the analytic
//! trajectory it came from.

mod five_link_synthetic;

use std::path::{Path, PathBuf};

use five_link_synthetic::{
    NODES, T, gait, l_hip, l_knee, problem, problem_as_written, r_hip, span,
};
use humanoid_runtime::Program;
use humanoid_runtime::program::model_hash;
use humanoidc::emit::{self, SpecInput, files};
use humanoidc::solve::{FootShape, SolvedGait};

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

/// [`out_dir`] `name`, holding every output of the point-foot gait.
fn point_foot_outputs(name: &str) -> PathBuf {
    let dir = out_dir(name);
    emit_into(&dir, &gait(FootShape::Point));
    dir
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
            files::VELOCITIES,
            files::TORQUES,
            files::GROUND,
            files::CONTACT,
            files::REPORT_HTML,
            files::ANIMATION,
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
    let dir = point_foot_outputs("emit_csv");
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
    // The outlines' geometry and the FRI's threshold: tests/plots.rs.
}

#[test]
fn report_lines_and_snapshot() {
    let dir = point_foot_outputs("emit_report");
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
    let dir = point_foot_outputs("emit_svg");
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
fn report_html_has_the_tables_and_the_plots_inline() {
    let dir = point_foot_outputs("emit_report_html");
    let md = std::fs::read_to_string(dir.join(files::REPORT)).expect("report.md");
    let html = std::fs::read_to_string(dir.join(files::REPORT_HTML)).expect("report.html");
    // One HTML table per Markdown table (each has one `|---|` rule row).
    let tables = md.lines().filter(|l| l.starts_with("|---")).count();
    assert!(tables >= 5, "{tables}");
    assert_eq!(html.matches("<table>").count(), tables);
    // Rows as report.md has them, cell by cell.
    assert!(html.contains("<tr><td>status</td><td>optimal</td></tr>"));
    assert!(html.contains(
        "<tr><td>torque_squared</td><td>1</td><td>1.234e3</td><td>1.234e3</td><td>79:1</td></tr>"
    ));
    assert!(html.contains("<h2>Cost terms</h2>"));
    assert!(html.contains("Largest violation: 1.500e-8 in <code>clearance</code>"));
    // The five plots inline, byte for byte as the SVG files.
    for name in [
        files::JOINT_ANGLES,
        files::VELOCITIES,
        files::TORQUES,
        files::GROUND,
        files::CONTACT,
    ] {
        let svg = std::fs::read_to_string(dir.join(name)).expect("svg");
        assert!(html.contains(svg.trim_end()), "{name} inline");
    }
    assert_eq!(html.matches("<svg").count(), 5);
    // Self-contained: nothing to fetch.
    for fetch in ["src=", "href=", "<link", "@import", "url("] {
        assert!(!html.contains(fetch), "{fetch} in report.html");
    }
}

#[test]
fn program_round_trips_through_the_runtime_loader() {
    let dir = point_foot_outputs("emit_program");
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
        clearances: vec![
            humanoidc::verify::Clearance {
                name: "self_collision".into(),
                what: "sole gap".into(),
                bound: 0.02,
                min: 0.0312,
                t: 0.25,
                at: "`left` – `right`".into(),
                note: String::new(),
            },
            humanoidc::verify::Clearance {
                name: "self_collision".into(),
                what: "leg-to-leg distance".into(),
                bound: 0.02,
                min: 0.0451,
                t: 0.5,
                at: "`l_shank` – `r_shank`".into(),
                note: "capsules fitted to the URDF's collision primitives on `l_shank`".into(),
            },
        ],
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
    // The capsules' note follows the table, once, for the measure that has one.
    assert!(section.contains(
        "\nself_collision (leg-to-leg distance): capsules fitted to the URDF's collision primitives on `l_shank`.\n"
    ));
    assert_eq!(section.matches("self_collision (").count(), 1);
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
