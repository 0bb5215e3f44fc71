//! The robots of `tests/data/robots`, loaded for the tests.
#![allow(dead_code)]

use std::path::PathBuf;

use humanoid_dynamics::{Model, ModelOptions, RootJoint};

/// Path of the shipped robot file `name`.
pub fn path(name: &str) -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/robots")
        .join(name)
}

/// The shipped robot `name` with `opts`; panics with the file name and the
/// error when it does not load.
pub fn load(name: &str, opts: &ModelOptions) -> Model {
    match Model::from_urdf_file(&path(name), opts) {
        Ok(m) => m,
        Err(e) => panic!("{name}: {e}"),
    }
}

/// The shipped robot `name` on `root`, with the other options at their
/// defaults.
pub fn robot(name: &str, root: RootJoint) -> Model {
    let opts = ModelOptions {
        root,
        ..ModelOptions::default()
    };
    load(name, &opts)
}
