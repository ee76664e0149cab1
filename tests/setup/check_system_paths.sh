#!/usr/bin/env bash
# Every absolute system path the project's code names (/usr/share/..., /usr/lib/..., /etc/...,
# /opt/...) must be installed by a package that scripts/setup.sh installs — not by a recommended
# package, an earlier session or a hand install. A fresh Debian 12 machine that ran only
# setup.sh has exactly those packages, so a path that fails here would fail there.
#   check_system_paths.sh SOURCE_DIR
set -euo pipefail
src="${1:?usage: check_system_paths.sh SOURCE_DIR}"
cd "$src"
# The package list of setup.sh's development profile (the one the tests run under): the words of
# its packages=( ... ) and dev_packages=( ... ) arrays, comments removed.
mapfile -t setup_pkgs < <(sed -n '/^packages=(/,/^)/p; /^dev_packages=(/,/^)/p' scripts/setup.sh |
  sed 's/#.*//; s/^dev_packages=(//; s/^packages=(//; s/)//' | tr ' ' '\n' | sed '/^$/d')
[ "${#setup_pkgs[@]}" -gt 10 ] || { echo "could not read the package list of scripts/setup.sh"; exit 1; }
is_setup_pkg() {
  local p
  for p in "${setup_pkgs[@]}"; do [ "$p" = "$1" ] && return 0; done
  return 1
}
mapfile -t paths < <(grep -rhoE '"/(usr/share|usr/lib|etc|opt)/[A-Za-z0-9_./+@-]+' \
  libs runtime agents apps training tests --include='*.cpp' --include='*.hpp' --include='*.inc' 2>/dev/null |
  tr -d '"' | sort -u)
fail=0
for p in "${paths[@]}"; do
  if [ ! -e "$p" ]; then
    echo "MISSING  $p: named in the code but not on this machine (which package of setup.sh installs it?)"
    fail=1
    continue
  fi
  owners=$(dpkg-query -S "$p" 2>/dev/null | sed 's/: .*//' | tr ',' '\n' | sed 's/^ *//; s/:.*//' | sort -u || true)
  ok=0
  for o in $owners; do is_setup_pkg "$o" && ok=1; done
  if [ "$ok" = 1 ]; then
    echo "ok       $p ($(echo $owners | tr '\n' ' '))"
  else
    echo "UNOWNED  $p: owned by '${owners:-no package}', none of them in scripts/setup.sh"
    fail=1
  fi
done
echo "${#paths[@]} system paths checked"
exit "$fail"
