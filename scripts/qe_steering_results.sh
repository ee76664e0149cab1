#!/usr/bin/env bash
# The quality estimator's steering figures of docs/results/models.md (issue: a quality estimator
# that steers): eval-qe on 30 held-out ru scenes (pooled and within-window Spearman), and the
# steering sweeps (offsets -30..30 deg in 2.5-deg steps, the enhancer the DOACorrection set runs
# between beam and estimator) on `paper` and on the five scenes of configs/scenes/steering/; then
# the closed loop on `paper` with that estimator in onlinesqa: DOACorrection over 10 sensor-noise
# seeds (θ_corr's RMS error over the last half of each 120-s run, good within 3°), and the
# paper's good-run protocol with the merge of soundloc's estimates off (the loop alone).
# Prints Markdown; JSON in OUT.
#   scripts/qe_steering_results.sh [QE_MODEL [OUT [BUILD_DIR]]]
set -euo pipefail
cd "$(dirname "$0")/.."
model="${1:-models/qe-small.safetensors}"
out="${2:-runs/qe-steering}"
build="${3:-build}"
T="$build/training/masa_train/masa-train"
M="$build/apps/masa/masa"
enh=models/lstmmask-small.safetensors
mkdir -p "$out/scenes"
[ -d "$out/scenes/paper" ] || "$M" sim --preset paper --out "$out/scenes/paper" >/dev/null
for f in configs/scenes/steering/*.yaml; do
  n=$(basename "$f" .yaml)
  [ -d "$out/scenes/$n" ] || "$M" sim --spec "$f" --out "$out/scenes/$n" >/dev/null
done
"$T" eval-qe --model "$model" --enhancer "$enh" --enhancer models/lstmmaskmix-small.safetensors --scenes 30 \
  --json "$out/eval.json" >/dev/null
for d in "$out"/scenes/*/; do
  n=$(basename "$d")
  "$T" sweep-qe --scene-dir "$d" --model "$model" --enhancer "$enh" --span 30 --step 2.5 --json "$out/sweep-$n.json" >/dev/null
done
qe="--set-param onlinesqa.model=$(realpath "$model")"
"$M" doa-protocol --scene "$out/scenes/paper" --set DOACorrection --quality stoi --errors 0 --runs 10 --offset-step 0 \
  --good-within 3 --converge-share 0.5 --set-param doaoptimizer.initial_doa=1000 $qe -j 2 -q \
  --json "$out/ten-runs.json" > "$out/ten-runs.md"
for q in stoi sdr; do
  "$M" doa-protocol --scene "$out/scenes/paper" --set DOACorrection --quality "$q" --set-param doaoptimizer.merge_doas=false \
    $qe -j 2 -q --json "$out/protocol-nomerge-$q.json" > "$out/protocol-nomerge-$q.md"
done
python3 - "$out" "$model" <<'PY'
import json, sys, glob, os
out, model = sys.argv[1], sys.argv[2]
e = json.load(open(f"{out}/eval.json"))
s, g = e["steered_0_30"], e.get("within_steering_groups", {})
print(f"Model `{model}`; eval-qe on 30 held-out ru scenes (beam, lstmmask, lstmmaskmix at 0° and three random errors in ±30°):\n")
print("| windows | n | STOI Spearman | SI-SDR Spearman |")
print("|---|---|---|---|")
print(f"| steered 0–30° (pooled) | {s['windows']} | {s['stoi']['spearman']:.3f} | {s['si_sdr']['spearman']:.3f} |")
if g:
    print(f"| within one window's steerings (mean over {g['groups']} groups) | | {g['stoi_spearman']:.3f} | {g['si_sdr_spearman']:.3f} |")
print(f"| all kinds | {e['overall']['windows']} | {e['overall']['stoi']['spearman']:.3f} | {e['overall']['si_sdr']['spearman']:.3f} |")
print("\nSteering sweeps (estimate's peak, offset from the target; the true metrics' peak beside it):\n")
print("| scene | target (deg) | STOI estimate peak | true STOI peak | SI-SDR estimate peak | true SI-SDR peak |")
print("|---|---|---|---|---|---|")
for f in sorted(glob.glob(f"{out}/sweep-*.json"), key=lambda p: (not p.endswith("paper.json"), p)):
    j = json.load(open(f))
    rows = j["rows"]
    ts = max(rows, key=lambda r: r["stoi_true"])["offset_deg"]
    td = max(rows, key=lambda r: r["si_sdr_true_db"])["offset_deg"]
    n = os.path.basename(f)[6:-5]
    print(f"| {n} | {j['target_doa_deg']:.0f} | {j['stoi_peak_offset_deg']:+.1f} | {ts:+.1f} | {j['si_sdr_peak_offset_deg']:+.1f} | {td:+.1f} |")
t = json.load(open(f"{out}/ten-runs.json"))
runs = t["combinations"][0]["per_error"][0]
print(f"\nDOACorrection on `paper`, 10 sensor-noise seeds (quality stoi, start at soundloc's first DOA): "
      f"**{runs['good']} of 10** runs with θ_corr's RMS error over the last half (60 s) within 3°; RMS per run (°): "
      + ", ".join("–" if r is None else f"{r:.1f}" for r in runs["rms"]))
for q in ("stoi", "sdr"):
    print(f"\nGood-run protocol, merge of θ_est off, quality {q}:\n")
    print(open(f"{out}/protocol-nomerge-{q}.md").read().split("\n\n", 1)[1].strip())
PY
