#!/usr/bin/env bash
# The two Debian packages the viewer tests need beside .venv: a Vulkan driver for rerun's
# headless renderer (software Vulkan, mesa-vulkan-drivers) and chromium for the web viewer
# test. Installed with apt-get when missing and this runs as root; otherwise it says what is
# missing and how to install it, and the tests that need it fail (or, for chromium, skip)
# naming it.
set -euo pipefail
missing=()
dpkg -s mesa-vulkan-drivers >/dev/null 2>&1 || missing+=(mesa-vulkan-drivers)
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing ${missing[*]} (the viewer tests need them)"
  if ! { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"; }; then
    echo "could not install ${missing[*]}: the viewer tests fail and the browser test is" \
         "skipped" >&2
  fi
else
  echo "missing: ${missing[*]}; install them (sudo apt-get install ${missing[*]}), else the" \
       "viewer tests fail and the browser test is skipped" >&2
fi
