#!/usr/bin/env bash
# The main job: check, lower and solve the five-link walker, writing the
# solution, trajectories, report, plots and runtime program to out/.
# It solves through IPOPT, the default backend of a default build (the
# `ipopt` feature): our SQP does not yet converge on this NLP.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-ipopt.sh
exec cargo run --release -p humanoidc -- \
  compile specs/five_link_walker.gait -o out/five_link_walker "$@"
