#!/usr/bin/env bash
# Builds fuzz/ with clang as libFuzzer programs (ASan + UBSan, in build-fuzz/) and runs each
# target for SECONDS (default 600) from its seeds (fuzz/seeds/TARGET) and its corpus so far
# (build-fuzz/corpus/TARGET, kept between runs). A crash leaves its input in
# build-fuzz/crashes/TARGET/; once fixed, copy that input into fuzz/regressions/TARGET/ so the
# regular test suite replays it. Exits 1 if any target crashed.
#   scripts/fuzz.sh [SECONDS] [TARGET...]      (targets: the fuzz_*.cpp names without fuzz_)
#   MASA_FUZZ_BUILD   build folder (default: build-fuzz)
#   MASA_FUZZ_SEED    libFuzzer's -seed (default: from the clock); with a fresh corpus the run repeats
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-600}"
shift || true
build="${MASA_FUZZ_BUILD:-build-fuzz}"
seed_flag=()
[ -n "${MASA_FUZZ_SEED:-}" ] && seed_flag=(-seed="$MASA_FUZZ_SEED")
command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (scripts/setup.sh installs clang)" >&2; exit 2; }
# Both compilers are clang (the DDS types are C): the sanitizer flags are clang's.

targets=("$@")
if ((${#targets[@]} == 0)); then
  for f in fuzz/fuzz_*.cpp; do
    t="$(basename "$f" .cpp)"
    targets+=("${t#fuzz_}")
  done
fi

CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMASA_FUZZ=ON -DMASA_BUILD_TESTS=OFF \
  -DMASA_BUILD_BENCHMARKS=OFF -DMASA_BUILD_TRAINING=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"

failed=()
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t" crashes="$build/crashes/$t"
  mkdir -p "$corpus" "$crashes"
  seeds=(fuzz/seeds/"$t")
  [ -d "fuzz/regressions/$t" ] && seeds+=("fuzz/regressions/$t")
  echo "fuzz: $t for $seconds s"
  log="$build/fuzz_$t.log"
  if "$build/fuzz/fuzz_$t" "$corpus" "${seeds[@]}" -max_total_time="$seconds" -max_len=65536 -timeout=20 \
       ${seed_flag[@]+"${seed_flag[@]}"} -print_final_stats=1 -artifact_prefix="$crashes/" >"$log" 2>&1; then
    runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
    echo "fuzz: $t: no crash in $runs runs, corpus $(find "$corpus" -type f | wc -l) inputs"
  else
    echo "fuzz: $t CRASHED; input in $crashes/, log $log:" >&2
    grep -E "ERROR|SUMMARY|==[0-9]+==" "$log" | head -n 8 >&2 || tail -n 20 "$log" >&2
    failed+=("$t")
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: crashes in ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: ${#targets[@]} targets, $seconds s each, no crash"
