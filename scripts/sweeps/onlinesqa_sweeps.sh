#!/usr/bin/env bash
# The MASA paper's two onlinesqa sweeps (section "Online Speech Quality Assessment") with our
# pipeline on the `paper` scene, as docs/results/onlinesqa.md (printed on stdout; progress on
# stderr; runs kept in OUT_DIR):
#
#   1. t_i (demucs.input_length) in {0.064, 0.128, 0.256, 0.512, 1.024} s with the beamformer
#      fixed at 15° (target at 0°): SDR, SI-SDR and STOI of the enhanced output over the whole
#      120 s, against the target's reverberant image at mic0 (paper Table tab:ti);
#   2. t_w (onlinesqa.window) in {0.5, 1, 2, 3, 4, 5} s, t_h (onlinesqa.hop) 0.5 s, beamformer
#      fixed at the target's true DOA (0°), t_i 0.512 s: mean and standard deviation of the
#      onlinesqa estimates (SI-SDR and STOI, raw and smoothed) over the run (paper Table tab:tw).
#
# Both use the set configs/sets/FixedSteering.yaml (beamformphase at initial_doa, demucs,
# onlinesqa; nothing publishes /theta, so the steering never moves).
#
#   scripts/sweeps/onlinesqa_sweeps.sh [OUT_DIR] > docs/results/onlinesqa.md
#
# Environment: MASA (binary, default build/apps/masa/masa), DEMUCS_MODEL (default
# models/demucs-small.safetensors), QE_MODEL (default models/qe-small.safetensors), SCENE (an
# existing `masa sim --preset paper` directory; default OUT_DIR/scene, simulated when missing),
# MASA_SWEEP_NOTE (a status paragraph printed under the header). OUT_DIR defaults to
# runs/sweeps-onlinesqa. Needs ffmpeg (trimming) and python3 (JSON statistics, stdlib only).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
masa="${MASA:-$root/build/apps/masa/masa}"
out="${1:-$root/runs/sweeps-onlinesqa}"
demucs_model="${DEMUCS_MODEL:-$root/models/demucs-small.safetensors}"
qe_model="${QE_MODEL:-$root/models/qe-small.safetensors}"
scene="${SCENE:-$out/scene}"
tis=(0.064 0.128 0.256 0.512 1.024)
tws=(0.5 1 2 3 4 5)
ti_doa=15
tw_doa=0
tw_hop=0.5
# The beamformer's 48 kHz output is its input delayed by exactly 1024 samples and stream sample
# j is 48 kHz output sample 3j (masa agents: beamformphase latency), so /jackaudio sample
# j + 341 is input sample 3j; demucs stamps its output with its input's clock, so
# topics/jackaudio_filtered.wav is index-aligned with topics/jackaudio.wav for every t_i.
offset16=341

for f in "$masa" "$demucs_model" "$qe_model"; do
  [ -e "$f" ] || { echo "onlinesqa_sweeps: $f not found" >&2; exit 1; }
done
demucs_model="$(realpath "$demucs_model")"; qe_model="$(realpath "$qe_model")"
command -v ffmpeg >/dev/null || { echo "onlinesqa_sweeps: ffmpeg not found" >&2; exit 1; }
mkdir -p "$out"
log() { printf '[onlinesqa_sweeps %s] %s\n' "$(date -u +%H:%M:%S)" "$*" >&2; }

if [ ! -f "$scene/mixture.wav" ]; then
  log "simulating the paper scene into $scene"
  nice -n 10 "$masa" sim --preset paper --out "$scene" -q >&2
fi
ref="$scene/refs/target.image.16k.wav"
models=(--set "demucs.model=$demucs_model" --set "onlinesqa.model=$qe_model")

# score WAV [OFFSET]: "SDR SI-SDR STOI" of WAV (16 kHz, advanced by OFFSET samples, default
# offset16) against the target image.
score() {
  local trimmed="$out/.trimmed.wav"
  ffmpeg -loglevel error -y -i "$1" -af "atrim=start_sample=${2:-$offset16}" -c:a pcm_f32le "$trimmed"
  nice -n 10 "$masa" metrics --ref "$ref" --deg "$trimmed" --no-pesq --json 2>/dev/null |
    python3 -c 'import json,sys; d=json.load(sys.stdin); print("%.2f %.2f %.3f" % (d["sdr_db"], d["si_sdr_db"], d["stoi"]))'
  rm -f "$trimmed"
}
run_set() {  # run_set DIR --set ... : one FixedSteering run, its wall time on stdout
  local dir="$1"; shift
  local t0 t1
  t0=$(date +%s.%N)
  nice -n 10 "$masa" run FixedSteering --input "$scene/mixture.wav" --out "$dir" --overwrite \
    "${models[@]}" "$@" >/dev/null 2>"$dir.log" || { cat "$dir.log" >&2; exit 1; }
  t1=$(date +%s.%N)
  python3 -c "print('%.1f' % ($t1 - $t0))"
}

load_start="$(cut -d' ' -f1-3 /proc/loadavg)"
sweep_t0=$(date +%s)

# ---- sweep 1: t_i at a fixed 15° ----
ti_rows=""
beam_row=""
for ti in "${tis[@]}"; do
  log "t_i = $ti s, steering $ti_doa°"
  dir="$out/ti-$ti"
  wall=$(run_set "$dir" --set "beamformphase.initial_doa=$ti_doa" --set "demucs.input_length=$ti")
  read -r sdr sisdr stoi <<<"$(score "$dir/topics/jackaudio_filtered.wav")"
  ti_rows+="$ti $sdr $sisdr $stoi $wall"$'\n'
  if [ -z "$beam_row" ]; then
    beam_row="$(score "$dir/topics/jackaudio.wav")"
    # the alignment check: the beam's SI-SDR must peak at offset16
    for o in $((offset16 - 10)) $((offset16 + 10)); do
      other=$(score "$dir/topics/jackaudio.wav" "$o" | cut -d' ' -f2)
      python3 -c "import sys; sys.exit(0 if $other < $(echo "$beam_row" | cut -d' ' -f2) else 1)" ||
        { echo "onlinesqa_sweeps: the beam's SI-SDR at offset $o ($other dB) is not below offset $offset16's: alignment broken" >&2; exit 1; }
    done
  fi
done

# ---- sweep 2: t_w at the true DOA ----
ffmpeg -loglevel error -y -i "$ref" -f f32le -c:a pcm_f32le "$out/.ref.f32"
tw_rows=""
enh_row=""
for tw in "${tws[@]}"; do
  log "t_w = $tw s, t_h $tw_hop s, steering $tw_doa°"
  dir="$out/tw-$tw"
  wall=$(run_set "$dir" --set "beamformphase.initial_doa=$tw_doa" --set "demucs.input_length=0.512" \
    --set "onlinesqa.window=$tw" --set "onlinesqa.hop=$tw_hop")
  ffmpeg -loglevel error -y -i "$dir/topics/jackaudio_filtered.wav" -f f32le -c:a pcm_f32le "$out/.enh.f32"
  stats=$(python3 - "$dir" "$out/.ref.f32" "$out/.enh.f32" "$offset16" <<'PY'
import array, json, math, operator, statistics, sys
run, ref_raw, enh_raw, offset = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
q = [json.loads(l)["msg"] for l in open(run + "/topics/masa_quality.jsonl") if l.strip()]
def sd(v): return statistics.stdev(v) if len(v) > 1 else float("nan")
def mean(v): return statistics.fmean(v) if v else float("nan")
# windows the gate refused, from the run's counters
c = json.load(open(run + "/manifest.json"))["statistics"]["onlinesqa"]["counters"]
skipped = sum(c["windows_" + k] for k in ("low_speech", "silent", "clipped", "non_finite"))
# The intrusive SI-SDR of each assessed window, as QE-S' training labels are made (zero-mean,
# against the target image, clipped to [-20, 40] dB). A window's stamp is the stream clock just
# after its last sample; stream sample j is stamped t0 + j/16000 (t0: the stream's first stamp)
# and lines up with reference sample j - offset.
def stamp(h): return h["stamp"]["sec"] + h["stamp"]["nanosec"] * 1e-9
with open(run + "/topics/jackaudio_filtered.jsonl") as f:
    t0 = stamp(json.loads(f.readline())["msg"]["header"])
ref, enh = array.array("f"), array.array("f")
ref.frombytes(open(ref_raw, "rb").read()); enh.frombytes(open(enh_raw, "rb").read())
def si_sdr(s, e):
    n = len(s); ms = math.fsum(s) / n; me = math.fsum(e) / n
    s = [x - ms for x in s]; e = [x - me for x in e]
    ss = math.fsum(map(operator.mul, s, s)); se = math.fsum(map(operator.mul, s, e))
    if ss <= 0: return -20.0
    a = se / ss
    t = a * a * ss
    r = math.fsum((a * x - y) ** 2 for x, y in zip(s, e))
    v = 10 * math.log10(t / r) if t > 0 and r > 0 else (40.0 if r <= 0 else -20.0)
    return min(40.0, max(-20.0, v))
est, true = [], []
for m in q:
    end = round((stamp(m["header"]) - t0) * 16000)
    n = round(m["window_seconds"] * 16000)
    lo = end - n - offset
    if lo < 0 or end - offset > len(ref) or end > len(enh): continue
    true.append(si_sdr(ref[lo:end - offset], enh[end - n:end]))
    est.append(m["si_sdr"])
r = statistics.correlation(est, true) if len(est) > 2 else float("nan")
rmse = math.sqrt(statistics.fmean([(a - b) ** 2 for a, b in zip(est, true)])) if est else float("nan")
print("%d %d %.2f %.2f %.2f %.2f %.2f %.2f %.2f %.3f %.3f %.3f" % (len(q), skipped,
      mean([m["si_sdr"] for m in q]), sd([m["si_sdr"] for m in q]), sd([m["si_sdr_smoothed"] for m in q]),
      mean(true), sd(true), r, rmse,
      mean([m["stoi"] for m in q]), sd([m["stoi"] for m in q]), sd([m["stoi_smoothed"] for m in q])))
PY
)
  tw_rows+="$tw $stats $wall"$'\n'
  if [ -z "$enh_row" ]; then
    enh_row="$(score "$dir/topics/jackaudio_filtered.wav")"
    beam0_row="$(score "$dir/topics/jackaudio.wav")"
  fi
done
rm -f "$out/.ref.f32" "$out/.enh.f32"
sweep_wall=$(( $(date +%s) - sweep_t0 ))
load_end="$(cut -d' ' -f1-3 /proc/loadavg)"

# ---- the document ----
sha() { sha256sum "$1" | cut -c1-12; }
paper_ti() { case "$1" in 0.064) echo "-14.29";; 0.128) echo "-14.14";; 0.256) echo "-13.80";; 0.512) echo "**-13.68**";; 1.024) echo "-14.37";; esac; }
paper_tw() { case "$1" in 0.5) echo "1.67";; 1) echo "1.01";; 2) echo "1.19";; 3) echo "**0.89**";; 4) echo "1.11";; 5) echo "1.10";; esac; }
cat <<HEAD
# onlinesqa: the paper's t_i and t_w sweeps

Generated by \`scripts/sweeps/onlinesqa_sweeps.sh\` (do not edit the tables by hand):

    scripts/sweeps/onlinesqa_sweeps.sh runs/sweeps-onlinesqa > docs/results/onlinesqa.md

(\`DEMUCS_MODEL=… QE_MODEL=…\` select other weight files; \`SCENE=DIR\` reuses a simulated paper
scene.) The set is \`configs/sets/FixedSteering.yaml\`: beamformphase steered at a fixed
\`initial_doa\` (nothing publishes \`/theta\`), demucs, onlinesqa; offline executor, so the runs are
deterministic. Scene: \`masa sim --preset paper\` (120 s, aira3, target talker at 0°, interfering
talker at 90°, car horn at −135°, RT60 0.25 s, held-out ru voice). The paper's numbers are its
Tables \`tab:ti\` and \`tab:tw\` (section "Online Speech Quality Assessment", subsections "Input
window length (t_i)" and "Capture window length (t_w)"), measured on its own AIRA recording
(30 s × 4) with the original Demucs and Squim; they are printed beside ours for shape only.

HEAD
if [ -n "${MASA_SWEEP_NOTE:-}" ]; then printf '%s\n\n' "$MASA_SWEEP_NOTE"; fi
printf 'Models: demucs `%s` (sha256 %s), quality estimator `%s` (sha256 %s). Build: `%s`, commit %s.\n' \
  "${demucs_model#"$root/"}" "$(sha "$demucs_model")" "${qe_model#"$root/"}" "$(sha "$qe_model")" \
  "$("$masa" --version)" "$(git -C "$root" rev-parse --short=12 HEAD)"
printf 'Machine: %s, %s cores (%s), shared with training jobs; load average (1/5/15 min) %s at start, %s at end; both sweeps %d s wall.\n\n' \
  "$(uname -sr)" "$(nproc)" "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')" \
  "$load_start" "$load_end" "$sweep_wall"

cat <<'T1'
## 1. Enhanced-output SDR vs the demucs input length t_i (beamformer fixed at 15°)

Scored over the whole 120 s: `masa metrics` (BSS-eval v3 SDR with 512-tap filter as mir_eval,
SI-SDR, STOI) of `topics/jackaudio_filtered.wav` against `refs/target.image.16k.wav`, the
enhanced stream advanced by 341 samples (the beamformer's 1024-sample 48 kHz delay / 3; checked:
the beam's SI-SDR peaks at that offset, and demucs stamps its output with its input's clock).
The offset is the same for every run, so the t_i rows differ by the enhancement only (`masa eval`
measures each run's delay by cross-correlation instead). demucs enhances each t_i block by one
offline pass with no state carried between blocks (as the reference runs it), so t_i changes the
output.

| t_i (s) | SDR (dB) | paper SDR (dB) | SI-SDR (dB) | STOI | run wall (s) |
|---|---|---|---|---|---|
T1
while read -r ti sdr sisdr stoi wall; do
  [ -n "$ti" ] || continue
  printf '| %s | %s | %s | %s | %s | %s |\n' "$ti" "$sdr" "$(paper_ti "$ti")" "$sisdr" "$stoi" "$wall"
done <<<"$ti_rows"
read -r bsdr bsisdr bstoi <<<"$beam_row"
printf '| beam only (no demucs) | %s | — | %s | %s | — |\n\n' "$bsdr" "$bsisdr" "$bstoi"
best=$(printf '%s' "$ti_rows" | sort -k2,2 -g | tail -1 | cut -d' ' -f1)
printf 'Best SDR here at t_i = %s s; the paper'"'"'s best is 0.512 s (the value the sets use).\n\n' "$best"

cat <<T2
## 2. Spread of the quality estimate Q vs the capture window t_w (beamformer fixed at 0°)

t_h = $tw_hop s (as the paper), t_i 0.512 s, the set's gate (min_speech_share 0.75, WebRTC VAD
"low") and smoothing (stoi_alpha 0.65, sdr_alpha 0.1). Statistics over every estimate the run
published (\`topics/masa_quality.jsonl\`): *raw* is the estimator's value per window, *smoothed* is
what \`/SDR\` and \`/STOI\` carry. Standard deviations are sample standard deviations (n − 1). The
paper's column is the standard deviation of Squim's SDR estimate (its table header says
"variance", its text "standard deviation"; the numbers are in dB, so a standard deviation);
ours is QE-S' SI-SDR estimate. "true" is the intrusive SI-SDR of the same windows against the
target image (zero-mean, clipped to [-20, 40] dB like QE-S' training labels; aligned as in table 1):
its spread is what the quality really does, the rest of the estimate's spread is estimator noise;
r is the Pearson correlation of estimate and truth over the windows. "skipped" counts windows
the gate refused (silent, clipped, too little speech, non-finite).

| t_w (s) | estimates | skipped | mean SI-SDR (dB) | std SI-SDR raw (dB) | paper std SDR (dB) | std SI-SDR smoothed (dB) | true SI-SDR mean / std (dB) | estimate vs true: r / RMSE (dB) | mean STOI | std STOI raw | std STOI smoothed | run wall (s) |
|---|---|---|---|---|---|---|---|---|---|---|---|---|
T2
while read -r tw n skipped msisdr sdsisdr sdsisdrs mtrue sdtrue corr rmse mstoi sdstoi sdstois wall; do
  [ -n "$tw" ] || continue
  printf '| %s | %s | %s | %s | %s | %s | %s | %s / %s | %s / %s | %s | %s | %s | %s |\n' "$tw" "$n" "$skipped" "$msisdr" "$sdsisdr" \
    "$(paper_tw "$tw")" "$sdsisdrs" "$mtrue" "$sdtrue" "$corr" "$rmse" "$mstoi" "$sdstoi" "$sdstois" "$wall"
done <<<"$tw_rows"
read -r esdr esisdr estoi <<<"$enh_row"
read -r b0sdr b0sisdr b0stoi <<<"$beam0_row"
printf '\nThe intrusive metrics of these runs (steered at 0°, whole 120 s, scored as table 1): enhanced\noutput (t_i 0.512 s) SDR %s dB, SI-SDR %s dB, STOI %s; the beam alone SDR %s dB, SI-SDR %s dB,\nSTOI %s.\n' \
  "$esdr" "$esisdr" "$estoi" "$b0sdr" "$b0sisdr" "$b0stoi"
best=$(printf '%s' "$tw_rows" | sort -k5,5 -g | head -1 | cut -d' ' -f1)
printf 'Smallest raw SI-SDR spread here at t_w = %s s; the paper'"'"'s smallest is at 3.0 s (the value the sets use).\n' "$best"
log "done in ${sweep_wall} s; runs in $out"
