#!/usr/bin/env bash
# The test command of README.md and CI. Installs what is missing (Debian packages, apt-get),
# then runs three stages and fails if any of them fails:
#   1. build/ (Release, warnings as errors) and the whole CTest suite;
#   2. the same suite under AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/
#      (scripts/run_sanitized_tests.sh: any sanitizer report fails it);
#   3. a short fuzz run, 60 s per libFuzzer harness (scripts/run_fuzz.sh --ci).
# Every stage runs even if an earlier one failed, so one CI run shows all failures.
#   IWANDER_TESTS_QUICK=1   stage 1 only (a quick local check; CI runs all three)
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
status=0
summary=()

stage() {  # name, command...
  local name="$1"
  shift
  local t0 rc
  t0=$(date +%s)
  echo "run_tests: == $name =="
  "$@"
  rc=$?
  summary+=("$name: $([ "$rc" -eq 0 ] && echo passed || echo "FAILED (exit $rc)") in $(( $(date +%s) - t0 )) s")
  [ "$rc" -eq 0 ] || status=1
}

suite() {
  "$root/scripts/build.sh" || return 1
  (cd "$root/build" && ctest --output-on-failure --timeout 600 --parallel "$(nproc)")
}

stage "suite" suite
if [ "${IWANDER_TESTS_QUICK:-0}" != "1" ]; then
  stage "sanitized suite (ASan + UBSan)" "$root/scripts/run_sanitized_tests.sh"
  stage "fuzzing (60 s per harness)" "$root/scripts/run_fuzz.sh" --ci
fi
echo "run_tests: summary"
printf '  %s\n' "${summary[@]}"
exit "$status"
