#!/usr/bin/env bash
# Builds the libFuzzer targets of the three file parsers (CSV, YAML configuration, model JSON) and of
# the real-time core (operation sequences on a Controller, checked against the safety envelope) in a
# separate clang build directory and runs each for a bounded time.
#
#   scripts/fuzz.sh [target] [seconds-per-target]      (target: csv, yaml, model or core; default all;
#                                                        seconds default 20)
#
# Environment: SHARC_FUZZ_BUILD (build directory, default build-fuzz), SHARC_FUZZ_JOBS (build jobs,
# default 2), CC/CXX (default clang-14/clang++-14, else clang/clang++).
# The seed corpora live in tests/fuzz/corpus/<parser>/; inputs the fuzzer finds go to
# $SHARC_FUZZ_BUILD/corpus/<parser>/ (the seeds stay untouched). A crash (for the core: also an
# envelope violation) leaves $SHARC_FUZZ_BUILD/artifacts/<parser>/crash-* and makes this script exit
# non-zero.
set -euo pipefail

targets=(csv yaml model core)
if [ $# -ge 1 ] && [[ "$1" =~ ^(csv|yaml|model|core)$ ]]; then
  targets=("$1")
  shift
fi
seconds="${1:-20}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "usage: $0 [csv|yaml|model|core] [seconds-per-target >= 1]" >&2
  exit 2
fi

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SHARC_FUZZ_BUILD:-$root/build-fuzz}"
jobs="${SHARC_FUZZ_JOBS:-2}"

pick() { for c in "$@"; do if command -v "$c" >/dev/null 2>&1; then echo "$c"; return; fi; done; }
cc="${CC:-$(pick clang-14 clang)}"
cxx="${CXX:-$(pick clang++-14 clang++)}"
if [ -z "$cxx" ] || ! "$cxx" --version 2>/dev/null | grep -qi clang; then
  echo "fuzz.sh: clang++ not found (Debian: apt-get install clang libfuzzer-14-dev)" >&2
  exit 1
fi

mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHARC_BUILD_FUZZERS=ON \
      -DSHARC_BUILD_TESTS=OFF -DSHARC_BUILD_BENCHMARKS=OFF -DSHARC_BUILD_EXAMPLES=OFF -DSHARC_BUILD_ROS=OFF \
      >"$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}"

# Stack traces for UBSan findings; ASan reports leaks too (a parser must not leak on a throw).
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"

status=0
for parser in "${targets[@]}"; do
  work="$build/corpus/$parser"
  artifacts="$build/artifacts/$parser"
  mkdir -p "$work" "$artifacts"
  log="$build/fuzz_$parser.log"
  echo "== fuzz_$parser: ${seconds} s (log: $log)"
  # -max_len: long enough for the seeds (default.yaml) and for the very-long-line CSV check (64 KiB);
  # -rss_limit_mb bounds what a hostile size field may allocate; -timeout flags inputs slower than 10 s.
  dict=()
  [ -f "$root/tests/fuzz/$parser.dict" ] && dict=(-dict="$root/tests/fuzz/$parser.dict")
  if "$build/bin/fuzz_$parser" "$work" "$root/tests/fuzz/corpus/$parser" \
        "${dict[@]}" -max_total_time="$seconds" -max_len=70000 \
        -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$artifacts/" -print_final_stats=1 \
        >"$log" 2>&1; then
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$log" | sed 's/^/   /'
    grep -E "^Done [0-9]+ runs" "$log" | sed 's/^/   /' || true
  else
    status=1
    echo "   FAILED: see $log and $artifacts/" >&2
    grep -E "ERROR|SUMMARY|runtime error|terminate|No such file" "$log" | head -n 20 >&2 || true
  fi
done
exit "$status"
