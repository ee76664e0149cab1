#!/usr/bin/env bash
# Live soak: DOACorrection as one process per agent (masa coord) on a private JACK dummy server,
# fed by `masa play --loop` with the paper scene, for MINUTES (default 60). Reports per process:
# xruns, RSS after the first minute and at the end (VmRSS, sampled every SAMPLE_S seconds), and
# the growth between them — the leak check: a process that leaks grows steadily while the same
# audio loops. Writes OUT (default docs/results/soak.json) and prints a table; exits 1 if any
# process had an xrun, grew by more than 2 MiB, or an agent restarted.
#   scripts/soak.sh [MINUTES] [OUT]     MASA=path/to/masa (default build/apps/masa/masa)
set -euo pipefail
cd "$(dirname "$0")/.."

minutes="${1:-60}"
out="${2:-docs/results/soak.json}"
masa="${MASA:-build/apps/masa/masa}"
sample_s="${SAMPLE_S:-60}"
[ -x "$masa" ] || { echo "soak: $masa not found (build first, or set MASA)" >&2; exit 2; }
command -v jackd >/dev/null || { echo "soak: jackd not found (scripts/setup.sh installs jackd2)" >&2; exit 2; }

# A scratch folder, a JACK server and a DDS domain of this run's own, on loopback only.
source scripts/private_jackd.bash
private_jackd_session masa-soak
export ROS_DOMAIN_ID=$((1 + $$ % 200))
export CYCLONEDDS_URI='<CycloneDDS><Domain><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'

wait_for() {  # FILE PATTERN SECONDS
  local end=$((SECONDS + $3))
  until grep -q -- "$2" "$1" 2>/dev/null; do
    [ $SECONDS -lt $end ] || { echo "soak: no '$2' in $1 within $3 s:" >&2; tail -n 20 "$1" >&2; exit 1; }
    sleep 0.2
  done
}

echo "soak: scene"
"$masa" sim --preset paper --out "$work/scene" -q
start_private_jackd "$work/jackd.log" soak
"$masa" play "$work/scene/mixture.wav" --loop --client masa_play >"$work/play.log" 2>&1 &
play_pid=$!
pids+=("$play_pid")
wait_for "$work/play.log" MASA_READY 30
duration_s=$((minutes * 60))
"$masa" coord DOACorrection --capture '^masa_play:' --control "$work/coord.fifo" --duration "$duration_s" \
  >"$work/coord.log" 2>&1 &
coord_pid=$!
pids+=("$coord_pid")
wait_for "$work/coord.log" "\[coord\] all agents ready" 120
echo "soak: running $minutes min (started $(date -u +%H:%M:%S) UTC)"

# RSS of every agent process (children of the coordinator) and of the player, every sample_s.
rss_log="$work/rss.tsv"
t0=$SECONDS
while kill -0 "$coord_pid" 2>/dev/null; do
  t=$((SECONDS - t0))
  for p in $(pgrep -P "$coord_pid") "$play_pid"; do
    kb=$(awk '/^VmRSS:/ {print $2}' "/proc/$p/status" 2>/dev/null || true)
    [ -n "$kb" ] && printf '%s\t%s\t%s\n' "$t" "$p" "$kb" >>"$rss_log"
  done
  # Sleep in short steps so the end of the run is noticed at once.
  for _ in $(seq 1 $((sample_s * 5))); do
    kill -0 "$coord_pid" 2>/dev/null || break
    sleep 0.2
  done
done
set +e
wait "$coord_pid"
coord_rc=$?
set -e
kill -TERM "$play_pid" 2>/dev/null || true
wait "$play_pid" 2>/dev/null || true

python3 - "$work" "$out" "$minutes" "$coord_rc" <<'PY'
import json, re, sys, collections, platform, datetime
work, out, minutes, coord_rc = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
coord = open(f"{work}/coord.log").read()
play = open(f"{work}/play.log").read()
names = {int(p): n for n, p in re.findall(r"\[coord\] (\w+) ready \(pid (\d+)", coord)}
restarts = len(re.findall(r"\[coord\] restart(ing|ed) ", coord))
xruns = {n: int(x) for n, x in re.findall(r"\[(\w+)\] .*: stopped[^;]*; periods \d+, xruns (\d+)", coord)}
m = re.search(r", (\d+) xruns", play)
play_pid = None
series = collections.defaultdict(list)
for line in open(f"{work}/rss.tsv"):
    t, p, kb = (int(v) for v in line.split())
    series[p].append((t, kb))
rows = []
for p, s in series.items():
    name = names.get(p, "play")
    # Start after the first minute (buffers, DDS discovery and caches settle), end at the last sample.
    start = next(((t, kb) for t, kb in s if t >= 60), s[0])
    end = s[-1]
    rows.append({"process": name, "pid": p, "rss_start_kib": start[1], "rss_end_kib": end[1],
                 "growth_kib": end[1] - start[1], "samples": len(s), "span_s": end[0] - start[0],
                 "xruns": xruns.get(name, int(m.group(1)) if (name == "play" and m) else None)})
rows.sort(key=lambda r: r["process"])
ok = coord_rc == 0 and restarts == 0 and all(r["xruns"] == 0 for r in rows) and all(r["growth_kib"] <= 2048 for r in rows)
result = {"what": "scripts/soak.sh: DOACorrection under masa coord, JACK dummy driver 48 kHz / 1024, paper scene looped by masa play",
          "minutes": minutes, "date": datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M UTC"),
          "machine": platform.processor() or platform.machine(), "coordinator_exit": coord_rc,
          "agent_restarts": restarts, "pass": ok, "processes": rows}
with open(out, "w") as f:
    json.dump(result, f, indent=2)
    f.write("\n")
print(f"{'process':<14} {'xruns':>6} {'RSS start':>10} {'RSS end':>10} {'growth':>9}")
for r in rows:
    print(f"{r['process']:<14} {str(r['xruns']):>6} {r['rss_start_kib']/1024:>8.1f} M {r['rss_end_kib']/1024:>8.1f} M {r['growth_kib']/1024:>+7.2f} M")
print(f"soak: {minutes:g} min, coordinator exit {coord_rc}, {restarts} restarts: {'PASS' if ok else 'FAIL'} -> {out}")
sys.exit(0 if ok else 1)
PY
