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
source "$(cd "$(dirname "$0")" && pwd)/private_jackd.bash"
private_jackd_session masa-control
start_private_jackd "$work/jackd.log" control
jack_metro --bpm 120 >/dev/null 2>&1 &
pids+=($!)
sleep 5  # the client joins; its activation is not what is measured
before_driver=$(grep -c "JackTimedDriver::Process XRun" "$work/jackd.log" || true)
before_client=$(grep -c "was not finished" "$work/jackd.log" || true)
echo "control: jackd $jackd_flag dummy + jack_metro for $minutes min (from $(date -u +%H:%M:%S) UTC)"
sleep $((minutes * 60))
driver=$(( $(grep -c "JackTimedDriver::Process XRun" "$work/jackd.log" || true) - before_driver ))
client=$(( $(grep -c "was not finished" "$work/jackd.log" || true) - before_client ))
late=$(grep "JackTimedDriver::Process XRun" "$work/jackd.log" | tail -n +$((before_driver + 1)) | awk '{print $4}' | tr '\n' ' ' || true)
echo "control: $minutes min: $driver late driver wake-ups (usec late: ${late:-none}), $client client periods not finished"
