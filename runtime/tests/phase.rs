//! Phase tracking on the compiled five-link walker: the committed program
//! `tests/data/five_link_compiled.program.bin` (the output of `humanoidc
//! compile specs/five_link_walker.gait`, whose `runtime` block asks for
//! `tracking phase hip_forward`) walks 20 half strides in the simulator,
//! and the closed loop's step-to-step map is stable.

use std::path::Path;

use humanoid_runtime::Program;
use humanoid_runtime::program::{Root, Sha256Digest, Tracking};
use humanoid_runtime::sim::poincare::{FixedPointOptions, multipliers};
use humanoid_runtime::sim::{RunOptions, run::program_model, run_closed_loop};

fn dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn five_link() -> Program {
    Program::load_embedded(&dir().join("tests/data/five_link_compiled.program.bin"))
        .expect("the compiled five-link program loads")
}

/// The fixture is the compile of the spec as it is: regenerate it
/// (`humanoidc compile specs/five_link_walker.gait -o DIR`, then copy
/// `DIR/program.bin`) when the spec changes.
#[test]
fn the_five_link_fixture_is_compiled_from_the_current_spec() {
    let p = five_link();
    let spec = std::fs::read(dir().join("../specs/five_link_walker.gait")).expect("spec");
    assert_eq!(
        p.spec_hash,
        Sha256Digest::of(&spec),
        "tests/data/five_link_compiled.program.bin is not the compile of specs/five_link_walker.gait"
    );
    assert_eq!(p.root, Root::Planar);
    let Tracking::Phase(phase) = &p.tracking else {
        panic!("the five-link program is time-tracked");
    };
    // The hip moves forward over the stance foot through the half stride:
    // from behind it to in front of it, about a step length in all.
    let (a, b) = (phase.samples[0].theta, phase.samples.last().unwrap().theta);
    assert!(
        a < 0.0 && b > 0.0 && (b - a - 0.5).abs() < 0.15,
        "{a} .. {b}"
    );
}

#[test]
fn the_five_link_walker_walks_twenty_half_strides_under_phase_tracking() {
    let p = five_link();
    let mut opts = RunOptions::for_program(&p);
    opts.steps = 20;
    opts.moving_start = true;
    let r = run_closed_loop(&p, &opts).expect("run");
    println!(
        "five-link, phase tracking: {} of 20 half strides, {:.3} m in {:.3} s, max tilt {:.3} rad",
        r.steps_completed, r.distance, r.duration, r.max_tilt
    );
    assert!(
        r.fall.is_none() && !r.safe_hold,
        "{:?} {:?}",
        r.fall,
        r.events
    );
    assert_eq!(r.steps_completed, 20);
    // 20 steps of 0.5 m: the feet stick, so the hip advances a step per
    // half stride once the walk has settled.
    assert!((r.distance - 10.0).abs() < 1.0, "{}", r.distance);

    let fp = multipliers(
        &p,
        program_model(&p).expect("model"),
        opts.sim.clone(),
        opts.safety,
        &FixedPointOptions::default(),
    )
    .expect("a periodic orbit");
    println!(
        "multipliers {:?}, residual {:.2e}",
        fp.multipliers, fp.residual
    );
    // Pitch, 4 joints and their rates: 10 coordinates, no forward position.
    assert_eq!(fp.point.len(), 10);
    // The fixed point holds to 2 mrad and 10 mrad/s per coordinate: the
    // sampled-data loop's jitter allows no less.
    assert!(fp.residual < 1.0, "{}", fp.residual);
    assert!(fp.spectral_radius() < 1.0, "{:?}", fp.multipliers);
}
