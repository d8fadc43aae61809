#!/usr/bin/env bash
# The whole CTest suite under AddressSanitizer + UndefinedBehaviorSanitizer.
#
#   scripts/run_sanitized_tests.sh [extra ctest arguments, e.g. -R capi]
#
# Installs what is missing (scripts/install_deps.sh), configures build-asan/ with GCC,
# RelWithDebInfo and -fsanitize=address,undefined -fno-omit-frame-pointer
# -fno-sanitize-recover=undefined (the ROS nodes too: the rostests launch them from this build
# tree), builds everything and runs CTest there with leak detection on and every UB fatal.
# Exits non-zero if the build fails, if a test fails, OR if any sanitizer report was written:
# a node that rostest launched can report a leak or an error at shutdown, after its test
# already passed. ASan and LSan write their reports to build-asan/sanitizer-logs/ (log_path)
# and any file there fails the run; GCC's UBSan runtime ignores log_path and prints to stderr,
# so the CTest logs and the nodes' ROS logs are searched for its reports too.
#
# The whole-stack simulator rostests (label simulator_stack: rostest_sim_*, rostest_fault_*)
# run after the others, and one that fails gets one more attempt (ctest --repeat
# until-pass:2). Under ASan the nodes start in about 5 s instead of well under 1 s, and now and
# then the simulator's lockstep with the controller stalls after that start: the simulated
# clock then advances one controller period per lockstep timeout (5 s), the fault never starts
# within the test's 60 s wall limit, and the test fails with "the fault never started and
# ended". Seen in 2 of 37 fault-test runs (pinned to one core), never twice in a row, with no
# sanitizer report and every node exiting 0: slowness, not a finding. The retry hides no
# sanitizer report (every attempt's reports count) and a test that fails twice fails the run.
#
# Not ours and handled here: the ctypes suite runs the library inside Debian's unsanitized
# /usr/bin/python3, which must preload the ASan runtime (test/CMakeLists.txt does that with
# IWANDER_SANITIZER_PRELOAD and turns leak detection off for that one process: the interpreter's
# own allocations at exit are not ours; the library's leaks are checked by the C and C++ C-API
# suites). Nothing is suppressed.
#
# Time from a clean build-asan/ on the 2-core machine: 25 min pinned to one core (build 12.5,
# tests 16.5); the last line prints the figures of each run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-asan"
start=$(date +%s)

"$root/scripts/install_deps.sh"

flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
link="-fsanitize=address,undefined"
libasan="$(gcc -print-file-name=libasan.so)"
[ -f "$libasan" ] || { echo "run_sanitized_tests: no libasan.so from gcc ($libasan)" >&2; exit 1; }
# The flags also go to the environment: test_install_consumer builds a downstream project
# against the installed (sanitized) libraries, and CMake takes CFLAGS/CXXFLAGS/LDFLAGS from there.
export CFLAGS="$flags" CXXFLAGS="$flags" LDFLAGS="$link"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIWANDER_BUILD_TESTS=ON -DIWANDER_WARNINGS_AS_ERRORS=OFF \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$link" -DCMAKE_SHARED_LINKER_FLAGS="$link" \
  -DCMAKE_MODULE_LINKER_FLAGS="$link" -DIWANDER_SANITIZER_PRELOAD="$libasan"
cmake --build "$build" --parallel "$(nproc)"
built=$(date +%s)

logs="$build/sanitizer-logs"
rm -rf "$logs" "$build/ros_home/log" "$build"/ctest-*.log
mkdir -p "$logs"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:log_path=$logs/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$logs/ubsan"
rc=0
ctest_run() {  # name, ctest arguments; keeps CTest's full log (every test's output) per run
  local name="$1"
  shift
  local status=0
  (cd "$build" && ctest --output-on-failure --timeout 600 --parallel "$(nproc)" "$@") || status=$?
  cp "$build/Testing/Temporary/LastTest.log" "$build/ctest-$name.log" 2>/dev/null || true
  return "$status"
}
ctest_run suite -LE "simulator_stack|catkin_workspace" "$@" || rc=1
ctest_run simulator_stack -L simulator_stack --repeat until-pass:2 "$@" || rc=1
end=$(date +%s)

pattern='runtime error:|ERROR: (AddressSanitizer|LeakSanitizer)|SUMMARY: (Address|UndefinedBehavior|Leak)Sanitizer'
reports=$( { find "$logs" -type f
             grep -rlE "$pattern" "$build"/ctest-*.log "$build/ros_home/log" 2>/dev/null || true
           } | sort -u)
count=0
if [ -n "$reports" ]; then
  count=$(echo "$reports" | wc -l)
  echo "run_sanitized_tests: sanitizer reports:"
  for f in $reports; do
    echo "---- $f"
    if [ "$(dirname "$f")" = "$logs" ]; then head -60 "$f"; else grep -E -A30 "$pattern" "$f" | head -60; fi
  done
  rc=1
fi
echo "run_sanitized_tests: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s;" \
  "$count sanitizer reports; exit $rc"
exit "$rc"
