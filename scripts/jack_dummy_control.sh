#!/usr/bin/env bash
# The soak's control: the same private JACK dummy server as scripts/soak.sh (realtime where
# allowed, 48 kHz / 1024) with one trivial client (jack_metro, a click) and nothing of ours, for
# MINUTES (default 10). Counts the xruns the server logs: late wake-ups of the dummy driver's
# own timer ("JackTimedDriver::Process XRun") and periods a client did not finish. What this
# finds on a quiet machine is the machine's, not the agents'.
#   scripts/jack_dummy_control.sh [MINUTES]
set -euo pipefail
minutes="${1:-10}"
command -v jack_metro >/dev/null || { echo "control: jack_metro not found (package jackd2)" >&2; exit 2; }
work="$(mktemp -d "${TMPDIR:-/tmp}/masa-jack-control.XXXXXX")"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export JACK_DEFAULT_SERVER="masa-control-$$" JACK_NO_AUDIO_RESERVATION=1
rt_flag=-r
chrt -f 1 true 2>/dev/null && rt_flag=-R
jackd "$rt_flag" -d dummy -r 48000 -p 1024 -C 2 -P 2 >"$work/jackd.log" 2>&1 &
pids+=($!)
end=$((SECONDS + 10))
until jack_lsp >/dev/null 2>&1; do
  [ $SECONDS -lt $end ] || { echo "control: jackd did not start" >&2; cat "$work/jackd.log" >&2; exit 1; }
  sleep 0.1
done
jack_metro --bpm 120 >/dev/null 2>&1 &
pids+=($!)
sleep 5  # the client joins; its activation is not what is measured
before_driver=$(grep -c "JackTimedDriver::Process XRun" "$work/jackd.log" || true)
before_client=$(grep -c "was not finished" "$work/jackd.log" || true)
echo "control: jackd $rt_flag dummy + jack_metro for $minutes min (from $(date -u +%H:%M:%S) UTC)"
sleep $((minutes * 60))
driver=$(( $(grep -c "JackTimedDriver::Process XRun" "$work/jackd.log" || true) - before_driver ))
client=$(( $(grep -c "was not finished" "$work/jackd.log" || true) - before_client ))
late=$(grep "JackTimedDriver::Process XRun" "$work/jackd.log" | tail -n +$((before_driver + 1)) | awk '{print $4}' | tr '\n' ' ')
echo "control: $minutes min: $driver late driver wake-ups (usec late: ${late:-none}), $client client periods not finished"
