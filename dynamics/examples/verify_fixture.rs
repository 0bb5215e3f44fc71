//! Checks a reference dynamics fixture against this crate.
//!
//! `cargo run --release -p humanoid-dynamics --example verify_fixture -- FILE.json`
//! prints one line per quantity with its largest absolute and normwise
//! relative error over all cases, then `PASS` or `FAIL`; exits 0 only when
//! poses are within 1e-10 absolute and everything else within 1e-9
//! relative.

#[path = "../tests/fixture_check/mod.rs"]
mod fixture_check;

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() {
        eprintln!("usage: verify_fixture FILE.json [FILE.json ...]");
        return ExitCode::from(2);
    }
    let mut ok = true;
    for file in &args {
        match fixture_check::check(Path::new(file)) {
            Ok(lines) => {
                println!("{file}");
                for l in &lines {
                    let bound = match l.tol {
                        fixture_check::Tolerance::Absolute => "abs<=1e-10",
                        fixture_check::Tolerance::Relative => "rel<=1e-9",
                    };
                    println!(
                        "  {:<44} max_abs {:>10.3e}  max_rel {:>10.3e}  {:>6} values  {bound:<10}  {}",
                        l.name,
                        l.abs,
                        l.rel,
                        l.count,
                        if l.pass() { "ok" } else { "FAIL" }
                    );
                    ok &= l.pass();
                }
            }
            Err(e) => {
                println!("{file}: error: {e}");
                ok = false;
            }
        }
    }
    println!("{}", if ok { "PASS" } else { "FAIL" });
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
