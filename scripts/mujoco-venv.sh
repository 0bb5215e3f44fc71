#!/usr/bin/env bash
# Sets up the Python virtual environment of the MuJoCo cross-check
# (`tests/mujoco/replay.py`, run by `runtime/tests/mujoco.rs`): the `mujoco`
# package from PyPI at a pinned version, and numpy. The environment is
# `target/mujoco-venv` (or $MUJOCO_VENV); an existing one with the pinned
# version is kept. Installs Debian's python3-venv when `python3 -m venv`
# cannot run.
set -euo pipefail
cd "$(dirname "$0")/.."
MUJOCO_VERSION=4.2.0
NUMPY_VERSION=2.4.6
venv="${MUJOCO_VENV:-target/mujoco-venv}"
if [ -x "$venv/bin/python" ] &&
  "$venv/bin/python" -c "import mujoco, numpy, sys; sys.exit(mujoco.__version__ != '$MUJOCO_VERSION')" 2>/dev/null; then
  echo "mujoco venv: $venv (mujoco $MUJOCO_VERSION)"
  exit 0
fi
if ! python3 -c 'import venv, ensurepip' 2>/dev/null; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends python3-venv
fi
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install -q --disable-pip-version-check \
  "mujoco==$MUJOCO_VERSION" "numpy==$NUMPY_VERSION"
echo "mujoco venv: $venv (mujoco $("$venv/bin/python" -c 'import mujoco; print(mujoco.__version__)'))"
