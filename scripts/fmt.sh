#!/usr/bin/env bash
# cargo fmt over the workspace and over the modules that the constraint and
# cost registries declare inside their macros (cargo fmt follows `mod`
# items only). Arguments go to cargo fmt, e.g. `--check`.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all "$@" -- compiler/src/constraint/*.rs compiler/src/cost/*.rs
