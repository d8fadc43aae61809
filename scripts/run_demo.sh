#!/usr/bin/env bash
# The demo of README.md: builds, then runs the walker in the built-in simulator through the
# full ROS stack (simulator node + controller node, as on the robot) on the Front obstacle
# world with a blindfolded user, once with the CB-MPC and once with the admittance baseline,
# and prints per controller: B reached, time, collisions, minimum clearance and slack use.
#
#   scripts/run_demo.sh            headless at 2x real time (RViz too when a display is set)
#   scripts/run_demo.sh --rviz     opens RViz on the same runs, at real time
#   scripts/run_demo.sh --headless never RViz
# Other worlds: WORLD=u_corridor USER_MODEL=sighted scripts/run_demo.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rviz=false
if [ -n "${DISPLAY:-}" ]; then rviz=true; fi
for arg in "$@"; do
  case "$arg" in
    --rviz) rviz=true ;;
    --headless) rviz=false ;;
    *) echo "usage: $0 [--rviz | --headless]" >&2; exit 2 ;;
  esac
done
world="${WORLD:-ab_front}"
user="${USER_MODEL:-blindfolded}"
speed_up=2
if [ "$rviz" = true ]; then speed_up=1; fi

"$root/scripts/build.sh" --no-tests
# shellcheck source=ros_env.sh
source "$root/scripts/ros_env.sh"

out="$root/build/demo"
mkdir -p "$out"
# Its own master on a port free now, so a running roscore (on 11311 or elsewhere) is left alone.
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
for controller in cbmpc admittance; do
  echo "== $controller: world $world, $user user, speed-up ${speed_up}x =="
  rm -f "$out/$controller.txt"
  roslaunch -p "$port" iwander_cbmpc sim.launch world:="$world" user:="$user" \
    controller:="$controller" speed_up:="$speed_up" rviz:="$rviz" headless:="$([ "$rviz" = true ] && echo false || echo true)" \
    exit_when_done:=true summary_file:="$out/$controller.txt" timeout:=120 \
    > "$out/$controller.log" 2>&1 || true
  if [ ! -s "$out/$controller.txt" ]; then
    echo "the $controller run gave no summary; its log: $out/$controller.log" >&2
    tail -20 "$out/$controller.log" >&2
    exit 1
  fi
done

echo
printf "%-11s %-8s %8s %11s %14s %10s\n" controller reached "time s" collisions "min clear m" "max slack"
for controller in cbmpc admittance; do
  line="$(cat "$out/$controller.txt")"
  get() { echo "$line" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
  printf "%-11s %-8s %8s %11s %14s %10s\n" "$controller" "$(get reached)" "$(get time_s)" \
    "$(get collisions)" "$(get min_clearance_m)" "$(get max_slack)"
done
echo "(logs and summaries in $out)"
