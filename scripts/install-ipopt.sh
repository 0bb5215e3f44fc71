#!/usr/bin/env bash
# Installs Debian's IPOPT (for the `ipopt` feature) when pkg-config cannot
# find it, and the single-threaded OpenBLAS when it is missing: Debian's
# MUMPS (IPOPT's linear solver) links libblas.so.3, which is the reference
# BLAS unless an optimised one is installed, and MUMPS's dense frontal
# updates (dgemm) then take a third of a tud17 solve.
set -euo pipefail
need=()
pkg-config --exists ipopt 2>/dev/null || need+=(coinor-libipopt-dev pkg-config)
dpkg -s libopenblas0-serial >/dev/null 2>&1 || need+=(libopenblas0-serial)
if [ "${#need[@]}" -eq 0 ]; then
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${need[@]}"
