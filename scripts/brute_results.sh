#!/usr/bin/env bash
# docs/results/brute.md: the Brute and BruteMix sets beside DOACorrection and DOACorrectionMix on
# `paper`, `moving` and the five steering scenes of configs/scenes/steering/ (the target at −40,
# −10, 25, 55, 70°): `masa eval` (window last:60) for DOA error, STOI, PESQ and SDR, and each run's
# CPU per audio second (its agents' process and callback time, from the run manifest).
#   scripts/brute_results.sh [OUT [BUILD_DIR]]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/brute}"
build="${2:-build}"
M="$build/apps/masa/masa"
sets=Brute,BruteMix,DOACorrection,DOACorrectionMix
mkdir -p "$out/scenes"
[ -d "$out/scenes/paper" ] || "$M" sim --preset paper --out "$out/scenes/paper" >/dev/null
[ -d "$out/scenes/moving" ] || "$M" sim --preset moving --out "$out/scenes/moving" >/dev/null
for f in configs/scenes/steering/*.yaml; do
  n=$(basename "$f" .yaml)
  [ -d "$out/scenes/$n" ] || "$M" sim --spec "$f" --out "$out/scenes/$n" >/dev/null
done
for d in "$out"/scenes/*/; do
  n=$(basename "$d")
  [ -f "$out/eval-$n/table.json" ] && continue
  "$M" eval --scene "$d" --sets "$sets" --window last:60 --out "$out/eval-$n" --overwrite >/dev/null 2>"$out/eval-$n.err"
done
python3 - "$out" <<'PY'
import json, sys, glob, os
out = sys.argv[1]
def cpu(run_dir):
    m = json.load(open(os.path.join(run_dir, "manifest.json")))
    s = sum(a.get("process_total_s", 0) + a.get("callbacks_total_s", 0) for a in m["statistics"].values())
    return s / (m["blocks"] * 1024 / 48000)
rows = {}
for f in sorted(glob.glob(f"{out}/eval-*/table.json")):
    scene = os.path.basename(os.path.dirname(f))[5:]
    t = json.load(open(f))
    for s in t["sets"]:
        rows.setdefault(s["set"], {})[scene] = s | {"cpu": cpu(s["run_dir"].replace(os.path.dirname(s["run_dir"]), os.path.join(os.path.dirname(f), "runs")))}
scenes = sorted({sc for r in rows.values() for sc in r}, key=lambda s: (s != "paper", s != "moving", s))
def fmt(v, d):
    return "n/a" if v is None else f"{v:.{d}f}"
for scene in scenes:
    print(f"\n**{scene}** (last 60 s)\n")
    print("| set | avg DOA error (°) | STOI | PESQ | SDR (dB) | SI-SDR (dB) | CPU-s per audio s |")
    print("|---|---|---|---|---|---|---|")
    for name in ["Brute", "BruteMix", "DOACorrection", "DOACorrectionMix"]:
        s = rows.get(name, {}).get(scene)
        if not s: continue
        doa = s["doa"]["mean_abs_deg"] if s.get("doa") else None
        pesq = s["pesq"]["mos_lqo"] if s["pesq"].get("available") else None
        print(f"| {name} | {fmt(doa,2)} | {fmt(s['stoi'],3)} | {fmt(pesq,2)} | {fmt(s['sdr_db'],2)} | {fmt(s['si_sdr_db'],2)} | {s['cpu']:.4f} |")
print("\nMean over the scenes:\n")
print("| set | avg DOA error (°) | STOI | PESQ | SDR (dB) |")
print("|---|---|---|---|---|")
for name in ["Brute", "BruteMix", "DOACorrection", "DOACorrectionMix"]:
    r = rows.get(name, {})
    if not r: continue
    def mean(k):
        v = [k(s) for s in r.values() if k(s) is not None]
        return sum(v) / len(v) if v else None
    print(f"| {name} | {fmt(mean(lambda s: s['doa']['mean_abs_deg'] if s.get('doa') else None),2)} | {fmt(mean(lambda s: s['stoi']),3)} | "
          f"{fmt(mean(lambda s: s['pesq']['mos_lqo'] if s['pesq'].get('available') else None),2)} | {fmt(mean(lambda s: s['sdr_db']),2)} |")
PY
