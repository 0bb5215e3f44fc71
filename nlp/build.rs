//! Links Debian's `libipopt` (package `coinor-libipopt-dev`) when the `ipopt`
//! feature is on; does nothing otherwise.
//!
//! Only the library directories come from `pkg-config --libs-only-L ipopt`.
//! `libipopt.so` records its own dependencies (MUMPS, LAPACK, BLAS, libstdc++)
//! as `DT_NEEDED` entries, so linking `-lipopt` alone is enough and avoids
//! requiring the `.so` development links of every transitive library.

use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=IPOPT_LIB_DIR");
    if std::env::var_os("CARGO_FEATURE_IPOPT").is_none() {
        return;
    }
    if let Some(dir) = std::env::var_os("IPOPT_LIB_DIR") {
        println!("cargo:rustc-link-search=native={}", dir.to_string_lossy());
    } else {
        match Command::new("pkg-config")
            .args(["--libs-only-L", "ipopt"])
            .output()
        {
            Ok(out) if out.status.success() => {
                let text = String::from_utf8_lossy(&out.stdout);
                for dir in text.split_whitespace().filter_map(|t| t.strip_prefix("-L")) {
                    println!("cargo:rustc-link-search=native={dir}");
                }
            }
            Ok(out) => panic!(
                "feature `ipopt`: `pkg-config --libs-only-L ipopt` failed ({}); \
                 install coinor-libipopt-dev and pkg-config, or set IPOPT_LIB_DIR",
                String::from_utf8_lossy(&out.stderr).trim()
            ),
            Err(e) => panic!(
                "feature `ipopt`: cannot run pkg-config ({e}); \
                 install pkg-config and coinor-libipopt-dev, or set IPOPT_LIB_DIR"
            ),
        }
    }
    println!("cargo:rustc-link-lib=dylib=ipopt");
}
