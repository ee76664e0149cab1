#!/usr/bin/env bash
# The sanitizer tiers: the test suites built and run under ASan + UBSan (address) or TSan
# (thread), in a build directory of their own. The allocation-counting tests are left out (the
# sanitizer's runtime owns malloc, so the counter cannot replace it).
#   scripts/sanitizers.sh address   # unit and integration tests         → build-asan
#   scripts/sanitizers.sh thread    # live, DDS and training-data tests  → build-tsan
# Environment: JOBS (default 2), LABELS (ctest -L regex; default per tier).
set -euo pipefail
cd "$(dirname "$0")/.."
tier="${1:?usage: scripts/sanitizers.sh address|thread}"
case "$tier" in
  address) dir=build-asan; labels="${LABELS:-unit|integration}" ;;
  thread) dir=build-tsan; labels="${LABELS:-needs_jack|integration}" ;;
  *) echo "sanitizers: unknown tier '$tier' (address or thread)" >&2; exit 2 ;;
esac
jobs="${JOBS:-2}"
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DMASA_SANITIZE="$tier" -DMASA_BUILD_TRAINING=OFF -DMASA_BUILD_BENCHMARKS=OFF
cmake --build "$dir" -j "$jobs"
# new_delete_type_mismatch=0: Debian's Fast-DDS 2.9 (libfastrtps, used only by the tests'
# interoperability probe) deletes its RTPS endpoints through a base type of another size.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:new_delete_type_mismatch=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# Races inside Debian's uninstrumented DDS and HTTP libraries are suppressed (scripts/tsan.supp says why).
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp}"
# UrbanTrainingSet.Labelled… (the seeded training set) needs more than its 300-s timeout under ASan.
ctest --test-dir "$dir" -L "$labels" -E "Allocation|AllocTests|CounterSees|CounterIsArmed|UrbanTrainingSet.Labelled" -j "$jobs" --output-on-failure
