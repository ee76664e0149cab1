#!/usr/bin/env bash
# The paper's α × η experiment (issue 26, item 4): the good-run protocol on `paper` with STOI as
# the quality, for onlinesqa's smoothing α (stoi_alpha: the weight of the newest estimate) and the
# optimizer's learning rate η, merge of soundloc's estimates on (the full pipeline). Prints a
# Markdown table of average good runs (of 10, over the initial errors 1–25°); JSON in OUT.
#   scripts/alpha_eta_grid.sh [SCENE_DIR [OUT [BUILD_DIR]]]
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-runs/demo-paper/scene}"
out="${2:-runs/alpha-eta}"
masa="${3:-build}/apps/masa/masa"
mkdir -p "$out"
[ -d "$scene" ] || "$masa" sim --preset paper --out "$scene" >/dev/null
alphas=(0.1 0.35 0.65)
etas=(0.1,0.3,1.0)
for a in "${alphas[@]}"; do
  "$masa" doa-protocol --scene "$scene" --set DOACorrection --quality stoi --eta "${etas[@]}" \
    --set-param onlinesqa.stoi_alpha="$a" -j 2 -q --json "$out/alpha-$a.json" > "$out/alpha-$a.md"
done
python3 - "$out" "${alphas[@]}" <<'PY'
import json, sys
out, alphas = sys.argv[1], sys.argv[2:]
rows = {}
etas = set()
for a in alphas:
    for c in json.load(open(f"{out}/alpha-{a}.json"))["combinations"]:
        good = [e["good"] for e in c["per_error"]]
        rows[(a, c["eta"])] = (sum(good) / len(good), good)
        etas.add(c["eta"])
etas = sorted(etas)
print("| α (stoi_alpha) | " + " | ".join(f"η = {e:g}" for e in etas) + " |")
print("|---|" + "---|" * len(etas))
for a in alphas:
    cells = []
    for e in etas:
        avg, good = rows[(a, e)]
        cells.append(f"{avg:.2f} ({'/'.join(str(g) for g in good)})")
    print(f"| {a} | " + " | ".join(cells) + " |")
PY
