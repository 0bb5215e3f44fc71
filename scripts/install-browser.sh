#!/usr/bin/env bash
# Installs Debian's Chromium and its WebDriver (chromedriver) when missing:
# compiler/tests/animation_browser.rs loads the emitted animation.html in
# a real headless browser.
set -euo pipefail
if command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1; then
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends chromium chromium-driver
