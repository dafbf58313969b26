#!/usr/bin/env bash
# Debian packages g1cc's demo and tests use, none of them a g1cc dependency: OpenSubdiv
# (libosd-dev) for the independent limit check, Mesa's EGL for offscreen renders (render,
# report, demo), chromium for the viewer and report tests (driven by playwright-core, never a
# downloaded browser), Blender for the add-on's headless test (Debian's, on the system Python
# 3.11 the add-on shares g1cc's packages with), and node with npm for the browser driver and the Khronos glTF validator
# (only when the machine has no node of its own: a NodeSource node carries its npm).
# Installs what is missing when run as root; otherwise only warns. Under CI (the variable CI
# set, as .ci/run does) a package it cannot install is an error, exit 1: the tests that need it
# would fail anyway, and this says why first.
set -u
packages="libosd-dev libegl1 libegl-mesa0 libgl1-mesa-dri chromium blender"
command -v node >/dev/null && command -v npm >/dev/null || packages="$packages nodejs npm"
under_ci() { local ci="${CI:-}"; case "${ci,,}" in ""|0|false|no) return 1 ;; *) return 0 ;; esac; }  # as tests/conftest.py reads it
missing() {
  local package
  for package in $packages; do
    dpkg-query -W -f='${Status}\n' "$package" 2>/dev/null | grep -q "install ok installed" || echo "$package"
  done
}
[ -z "$(missing)" ] && exit 0
if [ "$(id -u)" = 0 ]; then
  # Up to three tries: on a fresh machine the first `apt-get update` can meet mirrors mid-sync
  # (seen once: the install failed, the next identical try worked).
  for try in 1 2 3; do
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(missing)) >/dev/null 2>&1 && break
    sleep 5
  done
fi
left=$(missing | tr '\n' ' ')
[ -z "$left" ] && exit 0
if under_ci; then
  echo "error: could not install $left(needed by the tests; run as root with apt-get reachable)" >&2
  exit 1
fi
echo "warning: $left not installed (run this script as root); the tests that need them will be skipped" >&2
exit 0
