# Sourced by scripts/soak.sh and scripts/jack_dummy_control.sh.
#
# private_jackd_session PREFIX: a scratch folder `work` and a list `pids`, both cleaned up at exit
# (every pid killed, the folder removed), and a JACK server name of this run's own.
private_jackd_session() {
  work="$(mktemp -d "${TMPDIR:-/tmp}/$1.XXXXXX")"
  pids=()
  trap private_jackd_cleanup EXIT
  export JACK_DEFAULT_SERVER="$1-$$" JACK_NO_AUDIO_RESERVATION=1
}
private_jackd_cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}

# start_private_jackd LOG WHO
# starts a JACK dummy server (48 kHz, 1024 frames; realtime scheduling where the system allows
# it, as a deployment runs jackd, else none) on the caller's JACK_DEFAULT_SERVER, appends its pid
# to the caller's `pids` array, and waits until a client can connect.
start_private_jackd() {
  local log="$1" who="$2" rt_flag=-r
  chrt -f 1 true 2>/dev/null && rt_flag=-R
  jackd "$rt_flag" -d dummy -r 48000 -p 1024 -C 2 -P 2 >"$log" 2>&1 &
  pids+=($!)
  local end=$((SECONDS + 10))
  until jack_lsp >/dev/null 2>&1; do
    [ $SECONDS -lt $end ] || { echo "$who: jackd did not start" >&2; cat "$log" >&2; exit 1; }
    sleep 0.1
  done
  jackd_flag="$rt_flag"
}
