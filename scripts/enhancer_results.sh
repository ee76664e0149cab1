#!/usr/bin/env bash
# Regenerates the enhancers' evaluation figures of docs/results/models.md: every shipped enhancer
# on the 24 held-out ru scenes (the engine, as the agents run it: streaming), the Demucs models
# also in the reference's independent blocks, the oracle-gain ceilings, mic 0 unprocessed, and the
# dry sweeps. Writes models/*.evaluation.json and runs/enhancer-results/.
#   scripts/enhancer_results.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
T="$build/training/masa_train/masa-train"
out=runs/enhancer-results
mkdir -p "$out"
for m in lstmmask-small lstmmaskmix-small demucs-small demucsmix-small; do
  "$T" eval-enhancer --model "models/$m.safetensors" --scenes 24 --json "models/$m.evaluation.json"
done
for m in demucs-small demucsmix-small; do
  "$T" eval-enhancer --model "models/$m.safetensors" --scenes 24 --independent-blocks --json "$out/$m-blocks.json"
  "$T" eval-enhancer --model "models/$m.safetensors" --scenes 24 --dry 0.5 --json "$out/$m-dry-0.5.json"
done
for g in 1 10; do
  "$T" eval-enhancer --model models/lstmmask-small.safetensors --oracle-gain "$g" --scenes 24 --json "$out/oracle-gain-$g.json"
done
# Mic 0 as it is: what the beam costs against the metric's reference (the target's image at mic 0).
"$T" eval-enhancer --model models/lstmmask-small.safetensors --reference-mic --scenes 24 --json "$out/reference-mic.json"
for m in lstmmask-small lstmmaskmix-small; do
  for d in 0.1 0.2 0.3 0.4 0.5; do
    "$T" eval-enhancer --model "models/$m.safetensors" --scenes 24 --dry "$d" --json "$out/$m-dry-$d.json"
  done
done
echo "results in models/*.evaluation.json and $out/"
