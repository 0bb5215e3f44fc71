//! Program encoding, loading and refusal of wrong, tampered and mismatched
//! programs.

use humanoid_runtime::program::{
    FORMAT_VERSION, MAGIC, MirrorMap, Program, ProgramError, Sha256Digest, model_hash,
};
use humanoid_runtime::testing::{half_stride, sine_program, synthetic_model_hash};

fn program() -> Program {
    sine_program(&["l_knee", "r_knee"])
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("humanoid-runtime-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

#[test]
fn binary_and_json_round_trip_exactly() {
    let p = program();
    let h = synthetic_model_hash();
    let bin = p.to_binary().expect("encode");
    assert!(bin.starts_with(&MAGIC));
    assert_eq!(Program::from_bytes(&bin, &h).expect("binary"), p);
    let json = p.to_json().expect("encode");
    assert!(json.contains("\"format\": \"humanoid-program\""));
    assert_eq!(Program::from_bytes(json.as_bytes(), &h).expect("json"), p);
    // The binary is the compact form.
    assert!(
        bin.len() * 2 < json.len(),
        "{} vs {}",
        bin.len(),
        json.len()
    );
}

#[test]
fn save_and_load_by_extension() {
    let p = program();
    let h = synthetic_model_hash();
    for name in ["p.json", "p.hprog"] {
        let path = tmp(name);
        p.save(&path).expect("save");
        assert_eq!(Program::load(&path, &h).expect("load"), p);
    }
    let missing = Program::load(&tmp("missing.hprog"), &h);
    assert!(matches!(missing, Err(ProgramError::Io { .. })));
}

#[test]
fn model_hash_binds_urdf_and_options() {
    let a = model_hash(b"<robot/>", "root=floating");
    assert_eq!(a, model_hash(b"<robot/>", "root=floating"));
    assert_ne!(a, model_hash(b"<robot/>", "root=fixed"));
    assert_ne!(a, model_hash(b"<robot />", "root=floating"));
    // Length prefixes: moving bytes across the boundary changes the hash.
    assert_ne!(model_hash(b"ab", "c"), model_hash(b"a", "bc"));
    assert_eq!(Sha256Digest::from_hex(&a.to_hex()), Some(a));
    // Known SHA-256 of the empty string.
    assert_eq!(
        Sha256Digest::of(b"").to_hex(),
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
    );
}

#[test]
fn refuses_a_different_robot_model() {
    let p = program();
    let other = model_hash(b"<robot name=\"other\"/>", "root=fixed");
    for bytes in [
        p.to_binary().expect("bin"),
        p.to_json().expect("json").into_bytes(),
    ] {
        match Program::from_bytes(&bytes, &other) {
            Err(e @ ProgramError::ModelMismatch { .. }) => {
                let msg = e.to_string();
                assert!(msg.contains(&other.to_hex()), "{msg}");
                assert!(msg.contains(&synthetic_model_hash().to_hex()), "{msg}");
            }
            r => panic!("expected a model mismatch, got {r:?}"),
        }
    }
}

#[test]
fn refuses_a_wrong_version() {
    let p = program();
    let h = synthetic_model_hash();
    let mut bin = p.to_binary().expect("bin");
    bin[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    assert!(matches!(
        Program::from_bytes(&bin, &h),
        Err(ProgramError::Version { found, expected }) if found == FORMAT_VERSION + 1 && expected == FORMAT_VERSION
    ));
    let json = p.to_json().expect("json").replacen(
        &format!("\"version\": {FORMAT_VERSION}"),
        "\"version\": 7",
        1,
    );
    let e = Program::from_bytes(json.as_bytes(), &h).expect_err("version");
    assert!(matches!(e, ProgramError::Version { found: 7, .. }));
    assert!(e.to_string().contains("version 7 is not supported"), "{e}");
}

#[test]
fn refuses_every_single_byte_change_of_the_binary_payload() {
    let p = program();
    let h = synthetic_model_hash();
    let bin = p.to_binary().expect("bin");
    // Flip each byte after the version field in turn: length, checksum and
    // payload are all covered, and nothing panics.
    for i in 12..bin.len() {
        let mut t = bin.clone();
        t[i] ^= 0x5a;
        match Program::from_bytes(&t, &h) {
            Err(ProgramError::Corrupted { .. }) => {}
            r => panic!("byte {i}: expected corruption, got {r:?}"),
        }
    }
}

#[test]
fn refuses_truncated_and_garbage_input() {
    let h = synthetic_model_hash();
    let bin = program().to_binary().expect("bin");
    for n in [0, 5, 8, 30, 52, bin.len() - 1] {
        assert!(Program::from_bytes(&bin[..n], &h).is_err(), "length {n}");
    }
    assert!(matches!(
        Program::from_bytes(b"hello", &h),
        Err(ProgramError::NotAProgram(_))
    ));
    assert!(matches!(
        Program::from_bytes(br#"{"format":"other","version":1}"#, &h),
        Err(ProgramError::NotAProgram(_))
    ));
}

#[test]
fn refuses_an_edited_json_value_but_not_reformatting() {
    let p = program();
    let h = synthetic_model_hash();
    let json = p.to_json().expect("json");
    let edited = json.replacen("\"kp\": 100.0", "\"kp\": 150.0", 1);
    assert_ne!(edited, json);
    assert!(matches!(
        Program::from_bytes(edited.as_bytes(), &h),
        Err(ProgramError::Corrupted { .. })
    ));
    // Compact re-serialisation of the same document still loads.
    let v: serde_json::Value = serde_json::from_str(&json).expect("value");
    let compact = serde_json::to_string(&v).expect("compact");
    assert_eq!(
        Program::from_bytes(compact.as_bytes(), &h).expect("load"),
        p
    );
}

#[test]
fn refuses_an_inconsistent_program_even_with_a_valid_checksum() {
    let h = synthetic_model_hash();
    let mut p = program();
    p.joints[1].name = p.joints[0].name.clone();
    let e = Program::from_bytes(&p.to_binary().expect("bin"), &h).expect_err("dup");
    assert!(e.to_string().contains("appears twice"), "{e}");
    let mut p = program();
    p.joints[0].reference.knots[3].t = 0.0;
    assert!(matches!(
        Program::from_bytes(&p.to_binary().expect("bin"), &h),
        Err(ProgramError::Invalid(_))
    ));
}

fn mirror() -> MirrorMap {
    MirrorMap {
        joint_pairs: vec![
            ("l_hip_roll".into(), "r_hip_roll".into()),
            ("l_knee".into(), "r_knee".into()),
        ],
        signs: vec![("l_hip_roll".into(), -1.0), ("r_hip_roll".into(), -1.0)],
        link_pairs: vec![("l_foot".into(), "r_foot".into())],
    }
}

#[test]
fn unrolls_a_half_stride_through_the_mirror_map() {
    let half = half_stride();
    let first = half.program.clone();
    let full = Program::from_half_stride(half, &mirror(), 1e-9).expect("unroll");
    assert_eq!(full.stride_period, 1.0);
    let l = full.joint_index("l_hip_roll").expect("l");
    let r = full.joint_index("r_hip_roll").expect("r");
    let lk = full.joint_index("l_knee").expect("lk");
    let rk = full.joint_index("r_knee").expect("rk");
    for i in 0..=50 {
        let t = 0.5 * f64::from(i) / 50.0;
        let (ql, _) = first.joints[l].reference.eval(t);
        let (qr, _) = first.joints[r].reference.eval(t);
        let (qlk, _) = first.joints[lk].reference.eval(t);
        // First half unchanged, second half mirrored with signs.
        assert!((full.joints[l].reference.eval(t).0 - ql).abs() < 1e-12);
        assert!((full.joints[r].reference.eval(t + 0.5).0 + ql).abs() < 1e-12);
        assert!((full.joints[l].reference.eval(t + 0.5).0 + qr).abs() < 1e-12);
        assert!((full.joints[rk].reference.eval(t + 0.5).0 - qlk).abs() < 1e-12);
    }
    // Periodic: the stride ends where it starts.
    for j in &full.joints {
        let (a, b) = (j.reference.eval(0.0).0, j.reference.eval(1.0).0);
        assert!((a - b).abs() < 1e-12, "{}: {a} vs {b}", j.name);
    }
    assert_eq!(full.phases.len(), 2);
    assert_eq!(full.phases[1].step, 1);
    assert_eq!(full.phases[1].start, 0.5);
    assert_eq!(full.phases[1].contacts, vec!["r_foot".to_string()]);
    assert_eq!(full.phase_at(0.75).map(|p| p.step), Some(1));
    assert_eq!(full.phase_at(1.25).map(|p| p.step), Some(0));
}

#[test]
fn unrolling_refuses_a_non_periodic_half_stride() {
    let mut half = half_stride();
    if let Some(k) = half.program.joints[2].reference.knots.last_mut() {
        k.q += 0.01;
    }
    let e = Program::from_half_stride(half, &mirror(), 1e-6).expect_err("gap");
    assert!(e.to_string().contains("l_knee is not periodic"), "{e}");
    let mut m = mirror();
    m.joint_pairs.push(("l_ankle".into(), "r_ankle".into()));
    let e = Program::from_half_stride(half_stride(), &m, 1e-6).expect_err("unknown");
    assert!(e.to_string().contains("l_ankle"), "{e}");
}

/// The feed-forward torques interpolate linearly between knots, take the
/// later knot at a repeated time (the jump at an impact) and hold the end
/// values outside; a series per joint of the knots' length is required.
#[test]
fn feedforward_torques_interpolate_jump_and_are_checked() {
    use humanoid_runtime::program::FeedForward;
    let ff = FeedForward {
        t: vec![0.0, 0.2, 0.5, 0.5, 1.0],
        torque: vec![vec![0.0, 2.0, 1.0, -3.0, -1.0], vec![1.0; 5]],
    };
    assert!((ff.eval(0, 0.1) - 1.0).abs() < 1e-12);
    assert!((ff.eval(0, 0.35) - 1.5).abs() < 1e-12);
    assert_eq!(ff.eval(0, 0.5), -3.0);
    assert!((ff.eval(0, 0.75) + 2.0).abs() < 1e-12);
    assert_eq!((ff.eval(0, -1.0), ff.eval(0, 2.0)), (0.0, -1.0));
    assert_eq!(ff.eval(1, 0.3), 1.0);
    let mut p = program();
    p.balance.feedforward = Some(ff.clone());
    let bin = p.to_binary().expect("encode");
    assert_eq!(
        Program::from_bytes(&bin, &synthetic_model_hash()).expect("decode"),
        p
    );
    let mut short = ff;
    short.torque[1].pop();
    p.balance.feedforward = Some(short);
    assert!(matches!(p.validate(), Err(ProgramError::Invalid(_))));
}

/// Foot placement and torso balance need the planned root motion and a
/// moving root.
#[test]
fn balance_needs_the_plan_and_a_moving_root() {
    use humanoid_runtime::program::{TorsoBalance, plan_at};
    let mut p = program();
    p.balance.torso = Some(TorsoBalance { kp: 0.5, kd: 0.02 });
    assert!(matches!(p.validate(), Err(ProgramError::Invalid(_))));
    assert!(plan_at(&p.balance.plan, 0.1).is_none());
}
