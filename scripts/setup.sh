#!/usr/bin/env bash
# Installs every Debian package lsps needs (scripts/packages.txt). Used by both README commands and CI.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
mapfile -t pkgs < <(grep -vE '^\s*(#|$)' "$here/packages.txt")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The VM test bench needs Debian's own kernel (it has vcan); fetched as a Debian package, never from elsewhere.
if [ -x "$here/../tests/vm/fetch-kernel.sh" ]; then bash "$here/../tests/vm/fetch-kernel.sh"; fi
echo "setup: all packages present"
