#!/usr/bin/env bash
# Fuzzes the ROS input path and the C API with libFuzzer + ASan + UBSan.
#
#   scripts/run_fuzz.sh [SECONDS_PER_HARNESS] [--runs N] [--harness NAME] [--work DIR] [--ci]
#
# Installs clang and libFuzzer only if missing (dpkg-query; `apt-get update` once), configures
# build-fuzz/ with clang 14 and IWANDER_BUILD_FUZZERS=ON (warnings are errors), builds the
# harnesses, then runs each, one after the other, for SECONDS (default 30; with --runs alone:
# until N executions; with both: whichever comes first) from a copy of its seed corpus
# fuzz/corpus/<harness>/ (read-only). Prints executions, exec/s, coverage and peak RSS per
# harness; exits 1 on any crash, timeout, out-of-memory, leak, sanitizer report or failed check
# of a harness, 2 on a usage error. Crash inputs and logs stay in build-fuzz/fuzz-results/<harness>/;
# reproduce with build-fuzz/fuzz/<harness> <input> (IWANDER_FUZZ_VERBOSE=1 prints each step).
#   --ci            the CI run: 60 s per harness (3 min in all on one core of the 2-core machine
#                   from a clean build-fuzz/; SECONDS still overrides)
#   --runs N        stop each harness after N executions (the long run: --runs 1000000)
#   --harness NAME  only this harness (fuzz_ros_inputs or fuzz_capi); repeatable
#   --work DIR      keep the working corpora in DIR/<harness> across runs (default: a temp dir)
# The harnesses run with the CPU affinity this script got (taskset works), one process each.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
start=$(date +%s)

seconds=""
runs=""
work=""
ci=0
harnesses=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) [ $# -ge 2 ] || { echo "run_fuzz: --runs needs a count" >&2; exit 2; }
      runs="$2"; shift 2 ;;
    --harness) [ $# -ge 2 ] || { echo "run_fuzz: --harness needs a name" >&2; exit 2; }
      harnesses+=("$2"); shift 2 ;;
    --work) [ $# -ge 2 ] || { echo "run_fuzz: --work needs a folder" >&2; exit 2; }
      work="$2"; shift 2 ;;
    --ci) ci=1; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *)
      if [[ "$1" =~ ^[0-9]+$ ]] && [ -z "$seconds" ]; then seconds="$1"; shift
      else echo "run_fuzz: unknown argument '$1'" >&2; exit 2; fi ;;
  esac
done
if [ -n "$runs" ] && ! [[ "$runs" =~ ^[0-9]+$ ]]; then
  echo "run_fuzz: --runs '$runs' is not a count" >&2; exit 2
fi
if [ -z "$seconds" ]; then
  if [ "$ci" -eq 1 ]; then seconds=60
  elif [ -n "$runs" ]; then seconds=0  # 0: no time limit
  else seconds=30; fi
fi
[ ${#harnesses[@]} -gt 0 ] || harnesses=(fuzz_ros_inputs fuzz_capi)
for h in "${harnesses[@]}"; do
  case "$h" in
    fuzz_ros_inputs|fuzz_capi) ;;
    *) echo "run_fuzz: unknown harness '$h'" >&2; exit 2 ;;
  esac
done

# ---- dependencies: the project's, then clang + libFuzzer (+ llvm-symbolizer) -----------------
"$root/scripts/install_deps.sh"

# ---- build ----------------------------------------------------------------------------------
build="$root/build-fuzz"
mkdir -p "$build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIWANDER_BUILD_FUZZERS=ON -DIWANDER_BUILD_TESTS=OFF \
  -DIWANDER_BUILD_ROS=OFF -DIWANDER_WARNINGS_AS_ERRORS=ON > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target "${harnesses[@]}" --parallel "$(nproc)"
built=$(date +%s)

# ---- run --------------------------------------------------------------------------------------
# Leaks are checked per input by libFuzzer itself (-detect_leaks, on with ASan); every UBSan
# finding is fatal (the harnesses are built with -fno-sanitize-recover=undefined).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-/usr/lib/llvm-14/bin/llvm-symbolizer}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failed=0
summary=()
for h in "${harnesses[@]}"; do
  seeds="$root/fuzz/corpus/$h"
  [ -d "$seeds" ] || { echo "run_fuzz: no seed corpus $seeds" >&2; exit 2; }
  corpus="${work:+$work/$h}"
  corpus="${corpus:-$tmp/$h}"
  mkdir -p "$corpus"
  cp -n "$seeds"/* "$corpus"/  # the seeds stay untouched; libFuzzer writes only here
  results="$build/fuzz-results/$h"
  rm -rf "$results"
  mkdir -p "$results"
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$results/")
  [ -z "$runs" ] || args+=(-runs="$runs")
  echo "run_fuzz: $h ${args[*]} ($(ls "$corpus" | wc -l) inputs in the working corpus)"
  t0=$(date +%s)
  rc=0
  "$build/fuzz/$h" "${args[@]}" "$corpus" > "$results/log" 2>&1 || rc=$?
  wall=$(( $(date +%s) - t0 ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$results/log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$results/log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$results/log" | tail -1)
  # The last status line: "#N DONE cov: C ft: F corp: K/S ...".
  status_line=$(grep -E '^#[0-9]+' "$results/log" | tail -1 || true)
  cov=$(echo "$status_line" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
  ft=$(echo "$status_line" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
  corp=$(echo "$status_line" | sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p')
  findings=$(grep -c -E "ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|check failed:|SUMMARY: (Address|UndefinedBehavior|Leak)Sanitizer" "$results/log" || true)
  artifacts=$(ls "$results" | grep -c -E '^(crash|timeout|oom|leak|slow-unit)-' || true)
  line="$h: ${execs:-?} executions in ${wall} s, ${rate:-?} exec/s, cov ${cov:-?} ft ${ft:-?},"
  line+=" corpus ${corp:-?}, peak RSS ${rss:-?} MB, exit $rc, $findings reports, $artifacts crash inputs"
  summary+=("$line")
  if [ "$rc" -ne 0 ] || [ "$findings" -ne 0 ] || [ "$artifacts" -ne 0 ] || [ -z "$execs" ]; then
    failed=1
    echo "run_fuzz: FAILED $line"
    grep -E -A40 "ERROR: |runtime error:|check failed:" "$results/log" | head -80 || tail -40 "$results/log"
    ls "$results" | grep -E '^(crash|timeout|oom|leak|slow-unit)-' | sed "s|^|run_fuzz: reproducer $results/|" || true
  fi
done
end=$(date +%s)
echo "run_fuzz: summary (build $((built - start)) s, fuzzing $((end - built)) s)"
printf '  %s\n' "${summary[@]}"
exit "$failed"
