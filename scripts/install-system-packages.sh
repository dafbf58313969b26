#!/usr/bin/env bash
# Debian packages g1cc's demo and tests use, none of them a g1cc dependency: OpenSubdiv
# (libosd-dev) for the independent limit check, Mesa's EGL for offscreen renders (render,
# report, demo), chromium for the viewer and report tests (driven by playwright-core, never a
# downloaded browser). Installs what is missing when run as root; otherwise only warns.
set -u
packages="libosd-dev libegl1 libegl-mesa0 libgl1-mesa-dri chromium"
installed=$(dpkg-query -W -f='${Status}\n' $packages 2>/dev/null | grep -c "install ok installed" || true)
[ "$installed" = 5 ] && exit 0
if [ "$(id -u)" = 0 ]; then
  # Up to three tries: on a fresh machine the first `apt-get update` can meet mirrors mid-sync
  # (seen once: the install failed, the next identical try worked).
  for try in 1 2 3; do
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $packages) >/dev/null 2>&1 && break
    [ "$try" = 3 ] && echo "warning: could not install $packages; tests that need them will be skipped" >&2
    sleep 5
  done
else
  echo "note: not root, so not installing $packages; tests that need them will be skipped" >&2
fi
exit 0
