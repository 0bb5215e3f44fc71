//! Times `check` of specs/tud17_half_stride.gait, URDF read included.
//!
//!     cargo run --release -p humanoidc --example check_bench
//!
//! Prints the median, minimum and maximum over repeated runs; the goal is
//! < 10 ms.

use std::path::Path;
use std::time::Instant;

fn main() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/tud17_half_stride.gait");
    let runs = 200;
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t0 = Instant::now();
        let out = humanoidc::check::check_file(&spec);
        let dt = t0.elapsed();
        if out.ir.is_none() {
            eprintln!("the spec does not check; run `humanoidc check` on it");
            std::process::exit(1);
        }
        times.push(dt.as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "check specs/tud17_half_stride.gait (incl. URDF read): median {:.3} ms, min {:.3} ms, max {:.3} ms over {runs} runs (goal < 10 ms)",
        times[runs / 2],
        times[0],
        times[runs - 1]
    );
}
