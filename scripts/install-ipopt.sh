#!/usr/bin/env bash
# Installs Debian's IPOPT (for the `ipopt` feature) when pkg-config cannot find it.
set -euo pipefail
if pkg-config --exists ipopt 2>/dev/null; then
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends coinor-libipopt-dev pkg-config
