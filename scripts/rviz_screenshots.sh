#!/usr/bin/env bash
# Screenshots of RViz on one simulator run, under Xvfb (a virtual display: no screen needed),
# for the README: sim.launch with rviz:=true at real time; the simulated user starts pushing once
# RViz has subscribed (sim.launch), and each shot is taken that many seconds after it did.
#   scripts/rviz_screenshots.sh OUT_DIR WORLD USER NAME:SECONDS [NAME:SECONDS ...]
#   scripts/rviz_screenshots.sh /tmp/shots ab_front blindfolded start:1 approach:5 held:8
# Writes OUT_DIR/NAME.png per shot and OUT_DIR/launch.log.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ $# -lt 4 ]; then
  awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2
  exit 2
fi
out="$1"
world="$2"
user="$3"
shift 3
for tool in Xvfb import; do
  command -v "$tool" > /dev/null || { echo "rviz_screenshots: $tool missing (scripts/install_deps.sh)" >&2; exit 1; }
done
mkdir -p "$out"
# shellcheck source=ros_env.sh
source "$root/scripts/ros_env.sh"
screen=":$((90 + RANDOM % 9))"
export DISPLAY="$screen"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2> /dev/null || true; done
  sleep 2
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2> /dev/null || true; done
}
trap cleanup EXIT
Xvfb "$screen" -screen 0 1280x860x24 -nolisten tcp > "$out/xvfb.log" 2>&1 &
pids+=($!)
sleep 1
roslaunch iwander_cbmpc sim.launch world:="$world" user:="$user" rviz:=true speed_up:=1 \
  timeout:=90 > "$out/launch.log" 2>&1 &
pids+=($!)
# RViz subscribes to the world when its displays are up; the trial starts then.
for _ in $(seq 1 600); do
  if rostopic info /sim/world_markers 2> /dev/null | grep -q "rviz"; then break; fi
  sleep 0.1
done
rostopic info /sim/world_markers 2> /dev/null | grep -q "rviz" ||
  { echo "rviz_screenshots: RViz never subscribed (see $out/launch.log)" >&2; exit 1; }
start=$(date +%s.%N)
for shot in "$@"; do
  name="${shot%%:*}"
  at="${shot#*:}"
  wait_s=$(awk -v s="$start" -v a="$at" -v n="$(date +%s.%N)" 'BEGIN { w = s + a - n; print (w > 0 ? w : 0) }')
  sleep "$wait_s"
  import -window root "$out/$name.png"
  echo "rviz_screenshots: $out/$name.png at ${at} s"
done
