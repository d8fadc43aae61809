#!/bin/bash
# The controller node's cmd_vel period on the walker's steady clock (robot.launch, a scripted
# push into a wall), in four conditions, side by side in one run:
#   idle                  nothing else running
#   injected latency      30 % of the solves delayed by the seeded Pareto hook (x_m 20 ms,
#                         shape 1.2: 1 in 18 past the 80 ms deadline, some by seconds)
#   busy loops            one shell busy loop per core, at the node's priority
#   busy + injected       both
# Prints per condition the period p50 / p99 / max [ms], the periods counted, the deadline misses
# the node reported and its period-work p99 [ms], and the CPU model. A benchmark, not a test: it
# fails only if a run does not complete.
#   usage: bench/bench_cmd_vel_period.sh [DURATION_S (60) [HORIZON_STEPS (20)]]
#   (after scripts/run_tests.sh, or scripts/install_deps.sh and scripts/build.sh: it needs rostest)
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
duration="${1:-60}"
horizon="${2:-20}"
# shellcheck source=../scripts/ros_env.sh
source "$root/scripts/ros_env.sh"
# The test nodes (scripted_walker.py) live in the source tree, as in the CTest rostests.
export ROS_PACKAGE_PATH="$root"
out="$(mktemp -d)"
busy_pids=()
stop_busy() { for p in "${busy_pids[@]:-}"; do [[ -n "$p" ]] && kill "$p" 2>/dev/null || true; done; busy_pids=(); }
trap stop_busy EXIT
run() {
  local name="$1" probability="$2" busy="$3"
  if [[ "$busy" == 1 ]]; then
    for _ in $(seq "$(nproc)"); do (while :; do :; done) & busy_pids+=($!); done
  fi
  /usr/bin/rostest --pkgdir="$root" --package=iwander_cbmpc "$root/bench/cmd_vel_period.test" \
    probability:="$probability" duration:="$duration" horizon_steps:="$horizon" \
    report_file:="$out/$name" > "$out/$name.log" 2>&1 ||
    { stop_busy; echo "run '$name' failed:"; tail -20 "$out/$name.log"; exit 1; }
  stop_busy
}
conditions="${CONDITIONS:-idle injected busy busy_injected}"  # a subset: CONDITIONS="idle busy"
for name in $conditions; do
  case "$name" in
    idle) run idle 0.0 0 ;;
    injected) run injected 0.3 0 ;;
    busy) run busy 0.0 1 ;;
    busy_injected) run busy_injected 0.3 1 ;;
    *) echo "unknown condition $name"; exit 2 ;;
  esac
done
echo "cmd_vel period of cbmpc_controller_node, N = $horizon, ${duration} s per condition, $(nproc) cores,"
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
printf "%-16s %8s %8s %8s %8s %8s %12s\n" condition p50_ms p99_ms max_ms periods misses work_p99_ms
for name in $conditions; do
  read -r p50 p99 max n misses work < "$out/$name"
  printf "%-16s %8s %8s %8s %8s %8s %12s\n" "$name" "$p50" "$p99" "$max" "$n" "$misses" "$work"
done
