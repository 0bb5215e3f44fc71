//! The checker's case collection.
//!
//! - `tests/cases/errors/*.gait`: each exits 1 and reports the code named in
//!   its `// expect: E0xxx @ line N` header with the primary label on line
//!   N; the rendered diagnostics are snapshotted together with the source.
//!   A header ending in `only` asks for exactly that one diagnostic: one
//!   root cause, no cascade.
//! - `tests/cases/warnings/*.gait`: the same for warnings: each exits 0
//!   with the warning its header names.
//! - `tests/cases/ok/*.gait` and `specs/*.gait` check clean (exit 0).
//! - Misspelling any joint name in `specs/tud17_half_stride.gait` gives
//!   E0102 at that line with the right did-you-mean.

use humanoidc::check::{CheckOutput, check_file, check_source};
use humanoidc::diagnostic::Code;
use humanoidc::diagnostic::render_all;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The path as shown in diagnostics: relative to the repository root.
fn shown(path: &Path) -> PathBuf {
    let root = repo().canonicalize().expect("repository root");
    let abs = path.canonicalize().expect("case path");
    abs.strip_prefix(&root)
        .map(Path::to_path_buf)
        .unwrap_or(abs)
}

/// Checks `specs/NAME` with its first `from` replaced by `to` (which must be
/// there).
fn check_spec_with(name: &str, from: &str, to: &str) -> CheckOutput {
    let path = repo().join("specs").join(name);
    let text = std::fs::read_to_string(&path).expect("spec");
    assert!(text.contains(from), "{name} has no `{from}`");
    check_source(&path, text.replacen(from, to, 1))
}

/// The 1-based number of the first line of `text` that `is` picks.
fn line_where(text: &str, is: impl Fn(&str) -> bool) -> usize {
    text.lines().position(is).expect("the line") + 1
}

/// The line (1-based) of a diagnostic's primary label.
fn primary_line(out: &CheckOutput, d: &humanoidc::diagnostic::Diagnostic) -> usize {
    let p = d.primary.as_ref().expect("placed");
    out.sources.line_col(p.span.file, p.span.start).0
}

/// Checks `text` as the spec at `path`, which must check (exit 0) with
/// exactly one diagnostic, `code` at `line`.
fn one_warning(path: &Path, text: String, code: Code, line: usize) -> CheckOutput {
    let out = check_source(path, text);
    assert_eq!(out.exit_code(), 0, "{:?}", out.diagnostics);
    assert_eq!(out.diagnostics.len(), 1, "{:?}", out.diagnostics);
    let d = &out.diagnostics[0];
    assert_eq!(d.code, code);
    assert_eq!(primary_line(&out, d), line);
    out
}

/// Checks a file, showing it by its repository-relative path.
fn check_case(path: &Path) -> CheckOutput {
    let text = std::fs::read_to_string(path).expect("read case");
    // Resolve relative paths in the spec against the real location but show
    // the short path: check with the real path, then rename the root file.
    let mut out = check_source(path, text);
    if let Some(f) = out.sources.files.first_mut() {
        f.path = shown(path);
    }
    out
}

/// The case header `// expect: CODE @ line N`, or `// expect: CODE @ line
/// N only` for a case whose root cause must give exactly that one
/// diagnostic (no cascade).
fn expectation(text: &str) -> (String, usize, bool) {
    let first = text.lines().next().unwrap_or_default();
    let rest = first.strip_prefix("// expect: ").unwrap_or_else(|| {
        panic!("case must start with `// expect: CODE @ line N`, found {first:?}")
    });
    let (code, line) = rest.split_once(" @ line ").expect("`CODE @ line N`");
    let (line, only) = match line.trim().strip_suffix(" only") {
        Some(l) => (l, true),
        None => (line.trim(), false),
    };
    (
        code.trim().to_string(),
        line.trim().parse().expect("line number"),
        only,
    )
}

/// Checks one case of `tests/cases/errors` or `tests/cases/warnings`: its
/// exit code, the code its header names at its line (for a diagnostic
/// placed in another file, a URDF's line, a secondary label there), and
/// with `only` that it is the one diagnostic. Returns the snapshot text
/// and whether the case has `only`.
fn run_case(path: &Path, exit: i32) -> (String, bool) {
    let text = std::fs::read_to_string(path).expect("read case");
    let (code, line, only) = expectation(&text);
    let out = check_case(path);
    // Paths the checker resolved are absolute: show them relative to the
    // workspace so that the snapshots hold on every checkout.
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../");
    let root = std::path::Path::new(root)
        .canonicalize()
        .expect("workspace root");
    let rendered = render_all(&out.sources, &out.diagnostics)
        .replace(&format!("{}/", root.display()), "<workspace>/");
    assert_eq!(
        out.exit_code(),
        exit,
        "{}: exit class\n{rendered}",
        path.display()
    );
    let at_line = |l: &humanoidc::diagnostic::Label| {
        l.span.file.0 == 0 && out.sources.line_col(l.span.file, l.span.start).0 == line
    };
    let hit = out.diagnostics.iter().any(|d| {
        d.code.id() == code
            && d.primary.as_ref().is_some_and(|p| {
                at_line(p) || (p.span.file.0 != 0 && d.secondary.iter().any(at_line))
            })
    });
    assert!(
        hit,
        "{}: expected {code} at line {line}, got:\n{rendered}",
        path.display()
    );
    if only {
        assert_eq!(
            out.diagnostics.len(),
            1,
            "{}: exactly one diagnostic expected, got:\n{rendered}",
            path.display()
        );
    }
    (
        format!("{text}\n---- humanoidc check ----\n{rendered}"),
        only,
    )
}

#[test]
fn error_cases() {
    let mut count = 0;
    let mut only_cases = 0;
    insta::glob!("../../tests/cases/errors", "*.gait", |path| {
        count += 1;
        let (snapshot, only) = run_case(path, 1);
        only_cases += usize::from(only);
        insta::assert_snapshot!(snapshot);
    });
    assert!(count >= 40, "only {count} error cases");
    assert!(only_cases >= 4, "{only_cases} no-cascade cases");
}

/// `tests/cases/warnings/*.gait`: each checks (exit 0) with the warning its
/// header names at its line.
#[test]
fn warning_cases() {
    let mut count = 0;
    insta::glob!("../../tests/cases/warnings", "*.gait", |path| {
        count += 1;
        insta::assert_snapshot!(run_case(path, 0).0);
    });
    assert!(count >= 4, "only {count} warning cases");
}

#[test]
fn ok_cases_and_shipped_specs_check_clean() {
    let mut files: Vec<PathBuf> = Vec::new();
    for dir in ["tests/cases/ok", "specs"] {
        for e in std::fs::read_dir(repo().join(dir)).expect("read dir") {
            let p = e.expect("dir entry").path();
            if p.extension().is_some_and(|x| x == "gait") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 3);
    for f in files {
        let out = check_file(&f);
        let rendered = render_all(&out.sources, &out.diagnostics);
        assert_eq!(out.exit_code(), 0, "{}:\n{rendered}", f.display());
        assert!(out.ir.is_some());
    }
}

#[test]
fn shipped_specs_have_the_papers_shape() {
    let out = check_file(&repo().join("specs/tud17_half_stride.gait"));
    let p = out.ir.expect("tud17 checks");
    assert_eq!(p.gait.nodes(), 44);
    assert_eq!(p.robot.free_joints().count(), 12);
    assert_eq!(
        p.robot.joints.iter().filter(|j| j.held.is_some()).count(),
        5
    );
    assert_eq!(
        p.gait.phases[0].duration,
        humanoidc::ir::Duration::FractionOfPeriod(0.8, 0.85)
    );
    // Mirror signs from the URDF axes: hip roll flips, knee pitch keeps.
    let m = p.mirror.expect("mirror");
    let id = |n: &str| p.robot.joint_named(n).expect("joint").0;
    assert_eq!(m.joint(id("l_hip_x")), Some((id("r_hip_x"), -1.0)));
    assert_eq!(m.joint(id("l_hip_z")), Some((id("r_hip_z"), -1.0)));
    assert_eq!(m.joint(id("r_knee")), Some((id("l_knee"), 1.0)));
    // Eq. (5) motor data in SI.
    let knee = &p.robot.joints[id("l_knee").0];
    let motor = knee.motor.expect("motor");
    assert_eq!(
        (motor.resistance, motor.gear_ratio, motor.torque_constant),
        (4.0, 150.0, 0.0385)
    );
    assert!((knee.position.expect("bounds").upper - 120f64.to_radians()).abs() < 1e-12);
    // Swing height profile 2 cm * sin(pi t / T_sls) at mid-phase.
    let prof = p
        .constraints
        .iter()
        .find_map(|c| match &c.kind {
            humanoidc::ir::ConstraintKind::SwingHeight(h) => Some(h.profile.clone()),
            _ => None,
        })
        .expect("swing height");
    assert!((prof.eval(0.3, &[0.6, 0.1]) - 0.02).abs() < 1e-12);

    let out = check_file(&repo().join("specs/five_link_walker.gait"));
    let p = out.ir.expect("walker checks");
    assert_eq!(p.gait.nodes(), 25);
    assert_eq!(p.robot.free_joints().count(), 4);
    assert_eq!(p.gait.step, 0.5);
    assert_eq!(
        p.gait.phases[0].duration,
        humanoidc::ir::Duration::Fixed(0.7)
    );
}

#[test]
fn missing_spec_file_is_an_io_error() {
    let out = check_file(Path::new("no/such/spec.gait"));
    assert_eq!(out.exit_code(), 2);
    assert_eq!(out.diagnostics[0].code, Code::SpecUnreadable);
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

#[test]
fn every_misspelt_joint_name_is_caught_at_its_line() {
    let path = repo().join("specs/tud17_half_stride.gait");
    let text = std::fs::read_to_string(&path).expect("spec");
    let urdf =
        humanoid_dynamics::urdf::read_urdf(&repo().join("specs/robots/tud17.urdf")).expect("urdf");
    let joints: Vec<String> = urdf.joints.iter().map(|j| j.name.clone()).collect();
    let mut tried = 0;
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or_default();
        let mut i = 0;
        let chars: Vec<(usize, char)> = code.char_indices().collect();
        while i < chars.len() {
            let (start, c) = chars[i];
            if is_ident_char(c) && (i == 0 || !is_ident_char(chars[i - 1].1)) {
                let mut j = i;
                while j < chars.len() && is_ident_char(chars[j].1) {
                    j += 1;
                }
                let end = chars.get(j).map_or(code.len(), |x| x.0);
                let word = &code[start..end];
                if joints.iter().any(|n| n == word) {
                    // Drop one interior character: edit distance 1.
                    let cut = word.len() / 2;
                    let typo = format!("{}{}", &word[..cut], &word[cut + 1..]);
                    let at = offset + start;
                    let mutated = format!("{}{}{}", &text[..at], typo, &text[at + word.len()..]);
                    let out = check_source(&path, mutated);
                    let line_no = text[..at].matches('\n').count() + 1;
                    let found = out.diagnostics.iter().any(|d| {
                        d.code == Code::UnknownJoint
                            && d.suggestions.first().is_some_and(|s| s == word)
                            && d.primary.as_ref().is_some_and(|p| {
                                out.sources.line_col(p.span.file, p.span.start).0 == line_no
                            })
                    });
                    assert!(
                        found,
                        "misspelling `{word}` as `{typo}` on line {line_no}:\n{}",
                        render_all(&out.sources, &out.diagnostics)
                    );
                    assert_eq!(out.exit_code(), 1);
                    tried += 1;
                }
                i = j;
            } else {
                i += 1;
            }
        }
        offset += line.len();
    }
    assert!(tried >= 8, "only {tried} joint names found in the spec");
}

#[test]
fn periodic_forces_with_torques_warn_and_are_left_out() {
    // With positions, velocities and torques periodic, the contact wrenches
    // follow (they are a function of q, v, τ): W0004 at `forces`, and the
    // lowering has no wrench-periodicity rows, only the torque rows.
    let path = repo().join("specs/five_link_walker.gait");
    let text = std::fs::read_to_string(&path).expect("spec readable");
    let both = text.replace(
        "apply positions velocities\n",
        "apply positions velocities forces torques\n",
    );
    assert_ne!(both, text, "the spec's apply line moved");
    let out = check_source(&path, both.clone());
    assert_eq!(out.exit_code(), 0);
    let w = out
        .diagnostics
        .iter()
        .find(|d| d.code == Code::ForcesPeriodicityDropped)
        .expect("the forces-periodicity warning");
    let span = w.primary.as_ref().expect("span").span;
    assert_eq!(&both[span.start..span.end], "forces");
    let p = out.ir.expect("ir");
    assert!(
        p.periodic
            .as_ref()
            .is_some_and(|per| per.apply.torques && !per.apply.forces)
    );
    let nlp = humanoidc::solve::run::lower_with_guess(&p, None).expect("lowers");
    let names: Vec<&str> = nlp.block_list().iter().map(|b| b.name.as_str()).collect();
    assert!(
        !names.iter().any(|n| n.starts_with("periodic[wrench")),
        "{names:?}"
    );
    // One torque row per actuated joint (four on the five-link walker).
    assert_eq!(
        names
            .iter()
            .filter(|n| n.starts_with("periodic[torque"))
            .count(),
        4,
        "{names:?}"
    );
}

#[test]
fn a_swing_profile_rising_at_a_lift_off_from_rest_warns() {
    // tud17's swing foot leaves the ground from rest (a lift-off after the
    // DLS, no impact): the paper's `sin` profile rises at π · 2 cm / 0.825 s =
    // 0.076 m/s there (W0005 at the constraint); the shipped `sin²` does
    // not. The five-link walker's swing foot leaves with the touchdown
    // impact's velocity, so its `sin` profile is fine.
    let path = repo().join("specs/tud17_half_stride.gait");
    let text = std::fs::read_to_string(&path).expect("spec readable");
    let shipped = "swing_height left >= 2 cm * sin(pi * t / T_sls) * sin(pi * t / T_sls)";
    assert!(text.contains(shipped), "the spec's profile moved");
    let paper = text.replace(shipped, "swing_height left >= 2 cm * sin(pi * t / T_sls)");
    // The one W0005 of a checked variant of the spec.
    let w0005 = |text: String| {
        let out = check_source(&path, text);
        assert_eq!(out.exit_code(), 0);
        let mut w: Vec<_> = out
            .diagnostics
            .into_iter()
            .filter(|d| d.code == Code::SwingProfileCorner)
            .collect();
        assert_eq!(w.len(), 1, "{w:?}");
        w.remove(0)
    };
    let w = w0005(paper.clone());
    assert!(w.message.contains("rises at 0.076 m/s"), "{}", w.message);
    let span = w.primary.as_ref().expect("span").span;
    assert!(paper[span.start..].starts_with("constraint swing_height {"));
    // With a ranged period the SLS lasts 82.5 % of the period's middle,
    // 1.5 s here: π · 2 cm / 1.2375 s = 0.051 m/s.
    let ranged = paper.replace("    period 1 s\n", "    period 1 s .. 2 s\n");
    assert_ne!(ranged, paper, "the spec's period moved");
    let w = w0005(ranged);
    assert!(w.message.contains("rises at 0.051 m/s"), "{}", w.message);
    for spec in [
        "specs/tud17_half_stride.gait",
        "specs/five_link_walker.gait",
    ] {
        let out = check_file(&repo().join(spec));
        assert!(
            out.diagnostics
                .iter()
                .all(|d| d.code != Code::SwingProfileCorner),
            "{spec}: {:?}",
            out.diagnostics
        );
    }
}

/// `zmp_in_hull` on a point foot writes no rows: W0006 at its line, the
/// spec still checks (the case is `cop_on_point_foot` with the ZMP
/// constraint instead of the CoP one).
#[test]
fn zmp_on_point_feet_is_a_warning() {
    let path = repo().join("tests/cases/errors/cop_on_point_foot.gait");
    let text = std::fs::read_to_string(&path)
        .expect("case")
        .replace("cop_in_sole", "zmp_in_hull");
    let line = line_where(&text, |l| l.contains("zmp_in_hull"));
    one_warning(&path, text, Code::ZmpOnPointFeet, line);
}

/// `impact_impulse off` leaves the impulses free: W0007 at its line, the
/// spec still checks and lowers no impulse rows; without the line the
/// checker adds the constraint at the touchdown's line.
#[test]
fn impact_impulse_is_on_by_default_and_off_is_a_warning() {
    use humanoidc::constraint::ConstraintKind;
    let path = repo().join("specs/five_link_walker.gait");
    let text = std::fs::read_to_string(&path).expect("spec");
    let on = check_source(&path, text.clone());
    let p = on.ir.as_ref().expect("the spec checks");
    let i = p
        .constraints
        .iter()
        .position(|c| matches!(c.kind, ConstraintKind::ImpactImpulse(k) if k.on))
        .expect("a default impact_impulse");
    let touchdown = line_where(&text, |l| l.trim_start().starts_with("event touchdown"));
    let span = p.spans.constraints[i];
    assert_eq!(on.sources.line_col(span.file, span.start).0, touchdown);

    let off = text.replace(
        "constraint limits {",
        "constraint free_impact {\n    phases all\n    impact_impulse off\n}\n\nconstraint limits {",
    );
    assert_ne!(off, text, "the spec has a `constraint limits` block");
    let line = line_where(&off, |l| l.contains("impact_impulse off"));
    let out = one_warning(&path, off, Code::ImpactImpulseOff, line);
    let p = out.ir.expect("checks");
    let kinds: Vec<_> = p
        .constraints
        .iter()
        .filter_map(|c| match c.kind {
            ConstraintKind::ImpactImpulse(k) => Some(k.on),
            _ => None,
        })
        .collect();
    assert_eq!(kinds, [false]);
}

/// Bolt's URDF limits are placeholders (effort and velocity 1000, position
/// +-10 rad): the shipped spec replaces them and checks clean; without its
/// `joint` blocks each kind of limit is one W0008 at the `urdf` line.
#[test]
fn placeholder_urdf_limits_are_a_warning_until_the_spec_replaces_them() {
    let path = repo().join("specs/bolt_half_stride.gait");
    let text = std::fs::read_to_string(&path).expect("spec");
    let clean = check_source(&path, text.clone());
    assert!(clean.diagnostics.is_empty(), "{:?}", clean.diagnostics);
    let mut kept = String::new();
    let mut skip = false;
    for l in text.lines() {
        let t = l.trim_start();
        if t.starts_with("joint *") {
            skip = !t.ends_with('}');
            continue;
        }
        if skip {
            skip = t != "}";
            continue;
        }
        kept.push_str(l);
        kept.push('\n');
    }
    let urdf_line = line_where(&kept, |l| l.trim_start().starts_with("urdf "));
    let out = check_source(&path, kept);
    assert_eq!(out.exit_code(), 0, "{:?}", out.diagnostics);
    let kinds: Vec<&str> = out
        .diagnostics
        .iter()
        .map(|d| {
            assert_eq!(d.code, Code::PlaceholderLimit, "{d:?}");
            assert_eq!(primary_line(&out, d), urdf_line);
            assert!(
                d.message.contains("FL_HAA") && d.message.contains("FR_KFE"),
                "{}",
                d.message
            );
            ["effort", "velocity", "position"]
                .into_iter()
                .find(|k| d.message.contains(&format!("URDF's {k} limits")))
                .expect("a kind")
        })
        .collect();
    assert_eq!(kinds, ["effort", "velocity", "position"]);
}

/// A joint pattern with two `*` (`*_hip_*`) names every hip joint of
/// tud17 and nothing else.
#[test]
fn a_pattern_with_two_stars_names_the_joints_it_matches() {
    let out = check_spec_with(
        "tud17_half_stride.gait",
        "    joint l_knee {",
        "    joint *_hip_* { velocity -5 rad/s .. 5 rad/s }\n    joint l_knee {",
    );
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    let p = out.ir.expect("checks");
    let mut hips = Vec::new();
    for (_, j) in p.robot.free_joints() {
        let v = j.velocity.expect("velocity bounds").upper;
        if j.name.contains("_hip_") {
            assert_eq!(v, 5.0, "{}", j.name);
            hips.push(j.name.as_str());
        } else {
            assert_eq!(v, 6.5, "{}", j.name);
        }
    }
    assert_eq!(hips.len(), 6, "{hips:?}");
}

/// `tests/cases/ok/patterns.gait` writes every documented pattern form;
/// each names the joints it matches, later blocks win, and the mirror
/// pairs of patterns with two `*` map the hips and nothing else.
#[test]
fn every_documented_pattern_form_names_its_joints() {
    let out = check_file(&repo().join("tests/cases/ok/patterns.gait"));
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    let p = out.ir.expect("checks");
    let named = |n: &str| p.robot.joint_named(n).unwrap_or_else(|| panic!("{n}"));
    let joint = |n: &str| named(n).1;
    let id = |n: &str| named(n).0;
    let pi = std::f64::consts::PI;
    for side in ["l", "r"] {
        let knee = joint(&format!("{side}_knee"));
        let hip = joint(&format!("{side}_hip_x"));
        // `*`: every free joint's velocity.
        for j in [knee, hip] {
            assert_eq!(j.velocity.expect("velocity").upper, 8.0, "{}", j.name);
        }
        // `*_knee`, with a bound that mixes a plain number and radians.
        let upper = knee.position.expect("knee bounds").upper;
        assert!((upper - (pi / 2.0 - 0.1)).abs() < 1e-12, "{upper}");
        // `*_hip_*`.
        let h = hip.position.expect("hip bounds");
        assert!((h.lower + pi / 8.0).abs() < 1e-12 && (h.upper - pi / 8.0).abs() < 1e-12);
        // `l_*_*` / `r_*_*`: the hips only.
        assert_eq!(hip.torque.expect("hip torque").upper, 15.0);
        assert!(
            knee.torque.is_none_or(|t| t.upper != 15.0),
            "{:?}",
            knee.torque
        );
        // `motor *_knee` after `motor *`.
        assert_eq!(knee.motor.expect("motor").gear_ratio, 120.0);
        assert_eq!(hip.motor.expect("motor").gear_ratio, 100.0);
    }
    // `pd`: the last block naming a joint wins.
    let rt = p.runtime.as_ref().expect("runtime");
    let kp = |n: &str| {
        rt.pd
            .iter()
            .rev()
            .find(|g| g.joint == id(n))
            .map(|g| g.kp)
            .unwrap_or_else(|| panic!("{n}"))
    };
    assert_eq!(
        [kp("l_hip_x"), kp("r_hip_x"), kp("l_knee"), kp("r_knee")],
        [35.0, 40.0, 35.0, 30.0]
    );
    // `pair l_*_* <-> r_*_*` maps the hips, `pair l_knee <-> r_knee` the knees.
    let m = p.mirror.as_ref().expect("mirror");
    let image = |n: &str| {
        m.joints
            .iter()
            .find(|(a, _, _)| *a == id(n))
            .map(|(_, b, _)| p.robot.joints[b.0].name.clone())
    };
    assert_eq!(image("l_hip_x").as_deref(), Some("r_hip_x"));
    assert_eq!(image("r_knee").as_deref(), Some("l_knee"));
}

/// A radian is a plain number: `pi - 1.5 rad` is an angle, and bounds the
/// knee at pi - 1.5 rad.
#[test]
fn a_plain_number_and_an_angle_add_up_to_an_angle() {
    let out = check_spec_with(
        "tud17_half_stride.gait",
        "joint l_knee { position 0 deg .. 120 deg }",
        "joint l_knee { position 0 deg .. pi - 1.5 rad }",
    );
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
    let p = out.ir.expect("checks");
    let (_, knee) = p.robot.joint_named("l_knee").expect("knee");
    let upper = knee.position.expect("bounds").upper;
    assert!(
        (upper - (std::f64::consts::PI - 1.5)).abs() < 1e-12,
        "{upper}"
    );
}

/// The five-link URDF's four transmissions (one per reduction convention)
/// each give W0101 at the transmission's line, naming the joint, the
/// armature 50² × 3.32e-4 = 0.83 kg m² and where G came from; the IR
/// carries it on the joint. A spec `armature` on a joint silences its
/// warning and takes its place.
#[test]
fn urdf_transmissions_are_imported_and_said() {
    let path = repo().join("tests/cases/warnings/five_link_transmissions.gait");
    let text = std::fs::read_to_string(&path).expect("case");
    let out = check_source(&path, text.clone());
    assert_eq!(out.exit_code(), 0);
    let w: Vec<_> = out
        .diagnostics
        .iter()
        .filter(|d| d.code == Code::UrdfArmature)
        .collect();
    assert_eq!(w.len(), 4, "{:?}", out.diagnostics);
    for (d, (joint, from)) in w.iter().zip([
        ("l_hip", "drake:gear_ratio under <actuator>"),
        ("r_hip", "mechanicalReduction under <actuator>"),
        ("l_knee", "mechanicalReduction under <joint>"),
        ("r_knee", "mechanicalReduction under <transmission>"),
    ]) {
        let want = format!(
            "joint `{joint}` gets the armature 0.8300 kg m² from the URDF's transmission `{joint}_trans`: G² J_rotor with G = 50 ({from}) and J_rotor = 0.000332 kg m²"
        );
        assert_eq!(d.message, want);
        let p = d.primary.as_ref().expect("placed").span;
        let file = out.sources.get(p.file).expect("the URDF");
        assert!(
            file.text[p.start..].starts_with(&format!("<transmission name=\"{joint}_trans\"")),
            "{}",
            &file.text[p.start..p.end]
        );
    }
    let p = out.ir.expect("ir");
    for j in p.robot.free_joints().map(|(_, j)| j) {
        assert!(
            (j.armature() - 0.83).abs() < 1e-12,
            "{}: {}",
            j.name,
            j.armature()
        );
    }
    let spec = text.replacen(
        "    joint *_knee {",
        "    joint l_hip { armature 0.1 kg*m^2 }\n    joint *_knee {",
        1,
    );
    let out = check_source(&path, spec);
    let named: Vec<&str> = out
        .diagnostics
        .iter()
        .filter(|d| d.code == Code::UrdfArmature)
        .map(|d| d.message.split('`').nth(1).unwrap_or_default())
        .collect();
    assert_eq!(named, ["r_hip", "l_knee", "r_knee"]);
    let p = out.ir.expect("ir");
    let (_, hip) = p.robot.joint_named("l_hip").expect("l_hip");
    assert_eq!(hip.armature(), 0.1);
}

/// What the importer does not import is said too: transmissions with a
/// reduction but no rotor inertia (one W0101 listing the joints and their
/// G), and a coupled transmission's rotor inertia (a W0101 at it); neither
/// puts an armature on a joint. A mimic tag on a held joint and a zero
/// effort on a held joint bound nothing: no W0102, and W0104 rather than
/// E0122.
#[test]
fn what_the_importer_leaves_out_is_said() {
    let dir = std::env::temp_dir().join(format!("humanoidc-importer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let urdf =
        std::fs::read_to_string(repo().join("tests/cases/robots/five_link_transmissions.urdf"))
            .expect("urdf");
    let start = urdf
        .find("  <transmission name=\"l_hip_trans\">")
        .expect("transmissions");
    let end = urdf.rfind("</robot>").expect("end");
    let transmissions = r#"  <transmission name="hips">
    <joint name="l_hip"/><joint name="r_hip"/>
    <actuator name="a"><drake:rotor_inertia value="3.32e-4"/></actuator><actuator name="b"/>
  </transmission>
  <transmission name="l_knee_trans">
    <joint name="l_knee"/><actuator name="l_knee_motor"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_knee_trans">
    <joint name="r_knee"/><actuator name="r_knee_motor"><mechanicalReduction>-1</mechanicalReduction></actuator>
  </transmission>
"#;
    let left_out = format!("{}{transmissions}{}", &urdf[..start], &urdf[end..]);
    std::fs::write(dir.join("robot.urdf"), left_out).expect("write urdf");
    let spec =
        std::fs::read_to_string(repo().join("tests/cases/warnings/five_link_transmissions.gait"))
            .expect("case")
            .replace(
                "\"../robots/five_link_transmissions.urdf\"",
                "\"robot.urdf\"",
            );
    let out = check_source(&dir.join("spec.gait"), spec);
    assert_eq!(out.exit_code(), 0);
    let messages: Vec<&str> = out.diagnostics.iter().map(|d| d.message.as_str()).collect();
    assert_eq!(
        messages,
        [
            "the rotor inertia 0.000332 kg m² of the URDF's transmission `hips` is not imported: it couples 2 joints and 2 actuators, and its reflected inertia is not one per joint",
            "the URDF's transmissions give reductions but no rotor inertia for l_knee (G 50): their reflected inertia G² J_rotor is unknown and left out",
        ]
    );
    assert!(out.diagnostics.iter().all(|d| d.code == Code::UrdfArmature));
    let p = out.ir.expect("ir");
    assert!(p.robot.joints.iter().all(|j| j.armature() == 0.0));

    // The mini robot's waist is held: its mimic tag and zero effort bound
    // nothing.
    let mini = std::fs::read_to_string(repo().join("tests/cases/robots/mini.urdf"))
        .expect("mini")
        .replace(
            "<limit lower=\"-1\" upper=\"1\" effort=\"20\" velocity=\"8\"/></joint>",
            "<limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"8\"/><mimic joint=\"l_knee\"/></joint>",
        );
    std::fs::write(dir.join("mini.urdf"), mini).expect("write mini");
    let spec = std::fs::read_to_string(repo().join("tests/cases/ok/mini.gait"))
        .expect("mini spec")
        .replace("\"../robots/mini.urdf\"", "\"mini.urdf\"");
    let out = check_source(&dir.join("mini.gait"), spec);
    let codes: Vec<Code> = out.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, [Code::UrdfDriveLimitUnused], "{:?}", out.diagnostics);
    assert!(
        out.diagnostics[0]
            .message
            .contains("`waist_z` has effort limit 0")
    );
    std::fs::remove_dir_all(&dir).ok();
}
