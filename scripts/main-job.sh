#!/usr/bin/env bash
# The main job: check, lower and solve the five-link walker, writing the
# solution, trajectories, report, plots and runtime program to out/.
# It solves through the IPOPT backend: our SQP does not yet converge on this
# NLP (see the notes in docs/transcription.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-ipopt.sh
exec cargo run --release -p humanoidc --features ipopt -- \
  compile specs/five_link_walker.gait --backend ipopt -o out/five_link_walker "$@"
