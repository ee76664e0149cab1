#!/usr/bin/env bash
# The classification loop where it matters (issue 26, item 1): Linear and FrequencySelection on
# the horncapture preset (a sustained car horn, +6 dB, at 90°, no interfering talker) and on
# paper, with our soundloc and with a reference-like one, and with the mask's notch at the
# default ±2 bins and at ±4. Prints Markdown (docs/results/freqselect.md); runs stay in
# runs/horn-capture/.
#
#   scripts/horn_capture_results.sh [BUILD_DIR]
#
# The reference-like soundloc: the reference's history of 15 DOAs (ours keeps 200 over 4 s),
# clusters from 2 members, its band 1–4 kHz (ours 0.5–8 kHz).
set -euo pipefail
cd "$(dirname "$0")/.."
masa="${1:-build}/apps/masa/masa"
out=runs/horn-capture
mkdir -p "$out"
reference=(--set soundloc.history_length=15 --set soundloc.min_cluster_size=2
           --set soundloc.freq_min=1000 --set soundloc.freq_max=4000)

# One row per (scene, soundloc, notch): the two sets' average DOA error, STOI and SDR.
row() {
  local scene="$1" mode="$2" notch="$3"
  shift 3
  local json="$out/$scene-$mode-notch$notch.json"
  "$masa" demo --preset "$scene" --out "$out/demo-$scene" --sets Linear,FrequencySelection \
    --set soundloc.mask_range="$notch" "$@" --no-pesq --no-figures --json > "$json" 2>/dev/null
  python3 - "$json" "$scene" "$mode" "$notch" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
rows = {r["set"]: r for r in t["sets"]}
def cell(s):
    r = rows[s]
    return f"{r['doa']['mean_abs_deg']:.2f}° / {r['stoi']:.3f} / {r['sdr_db']:.2f}"
print(f"| {sys.argv[2]} | {sys.argv[3]} | ±{sys.argv[4]} | {cell('Linear')} | {cell('FrequencySelection')} |")
PY
}

echo "| scene | soundloc | notch (bins of 23.4 Hz) | Linear: avg DOA error / STOI / SDR (dB) | FrequencySelection |"
echo "|---|---|---|---|---|"
for scene in horncapture paper; do
  for notch in 2 4; do
    row "$scene" ours "$notch"
    row "$scene" reference-like "$notch" "${reference[@]}"
  done
done
