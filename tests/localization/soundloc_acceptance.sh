#!/usr/bin/env bash
# soundloc acceptance on simulator scenes (docs/results/soundloc.md). Usage:
#   tests/localization/soundloc_acceptance.sh BUILD_DIR WORK_DIR
# Makes the scenes with `masa sim`, scores them with soundloc_eval, prints the figures and
# exits non-zero when a target is missed.
set -euo pipefail
build=${1:?build dir}
work=${2:?work dir}
masa="$build/apps/masa/masa"
eval="$build/tests/localization/soundloc_eval"
horn=999,1229,1485,1630,2005,2478,2844,2985,3257,3486,3670,3976
mkdir -p "$work"
for p in paper moving four; do
  [ -d "$work/$p" ] || "$masa" sim --preset "$p" --out "$work/$p"
done
"$eval" "$work/paper" --from -30 > "$work/paper.json"
"$eval" "$work/paper" > "$work/paper_full.json"
"$eval" "$work/paper" --mask "$horn" > "$work/paper_masked.json"
"$eval" "$work/moving" > "$work/moving.json"
"$eval" "$work/four" --param soundloc.max_sources=4 > "$work/four.json"
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
def load(n): return json.load(open(f"{w}/{n}.json"))
ok = True
def check(name, value, good):
    global ok
    ok &= good
    print(f"{'PASS' if good else 'MISS'}  {name}: {value:.3f}")
p = load("paper")
src = {s["role"] if s["class"] == "speech" else s["class"]: s for s in p["sources"]}
check("paper last 30 s: target mean error (deg) <= 2.0", src["target"]["mean_error_deg"], src["target"]["mean_error_deg"] <= 2.0)
check("paper last 30 s: target detected >= 0.90", src["target"]["detection_rate"], src["target"]["detection_rate"] >= 0.9)
check("paper last 30 s: interferer detected >= 0.90", src["interferer"]["detection_rate"], src["interferer"]["detection_rate"] >= 0.9)
hf = [s for s in load("paper_full")["sources"] if s["class"] == "car_horn"][0]["seconds_tracked"]
hm = [s for s in load("paper_masked")["sources"] if s["class"] == "car_horn"][0]["seconds_tracked"]
check(f"paper: time on horn masked / unmasked <= 0.5 ({hm:.1f} s / {hf:.1f} s)", hm / max(hf, 1e-9), hm <= 0.5 * hf)
m = load("moving")["sources"][0]
check("moving: median error (deg) <= 3.0", m["median_error_deg"], m["median_error_deg"] <= 3.0)
for s in load("four")["sources"]:
    check(f"four: {s['id']} detected >= 0.80", s["detection_rate"], s["detection_rate"] >= 0.8)
sys.exit(0 if ok else 1)
PY
