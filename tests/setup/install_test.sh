#!/usr/bin/env bash
# cmake --install into a temporary prefix gives a masa that runs from there: it finds its configs
# and models in PREFIX/share/masa without MASA_DATA_DIR or the source checkout, and `masa demo`
# runs (on the paper scene shortened to 10 s, so the test stays short).
#   install_test.sh BUILD_DIR
set -euo pipefail
build="${1:?usage: install_test.sh BUILD_DIR}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
masa="$tmp/prefix/bin/masa"
share="$tmp/prefix/share/masa"
[ -x "$masa" ] || { echo "FAIL: no $masa"; exit 1; }
for d in configs/sets configs/arrays configs/scenes models; do
  [ -d "$share/$d" ] || { echo "FAIL: no $share/$d"; exit 1; }
done
unset MASA_DATA_DIR
cd "$tmp"
sed 's/duration_s: 30/duration_s: 5/; s/repeat: 4/repeat: 2/' "$share/configs/scenes/paper.yaml" > paper-short.yaml
MASA_PESQ=off "$masa" demo --preset paper-short.yaml --out demo --window last:5 --no-figures > demo.txt 2> demo.err ||
  { echo "FAIL: masa demo from the prefix"; cat demo.err; exit 1; }
grep -q "| DOACorrection |" demo/table.md || { echo "FAIL: no DOACorrection row"; cat demo/table.md; exit 1; }
# The installed data is what it reads: a set removed from the prefix is missing, named there.
rm "$share/configs/sets/Linear.yaml"
if "$masa" run Linear --input demo/scene/mixture.wav --out run 2> run.err; then
  echo "FAIL: ran a set that is not in the prefix"; exit 1
fi
grep -q "$share/configs/sets" run.err || { echo "FAIL: the error does not name the prefix's sets"; cat run.err; exit 1; }
echo "installed masa ran the demo from $tmp/prefix"
