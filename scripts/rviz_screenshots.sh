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
# A display number nobody holds (X servers leave /tmp/.X<n>-lock).
n=90
while [ -e "/tmp/.X$n-lock" ] && [ "$n" -lt 120 ]; do n=$((n + 1)); done
screen=":$n"
export DISPLAY="$screen"
pids=()
# roslaunch runs in its own process group: stopping it stops every node it started (a node
# left over would register with the next run's master and fight its namesake).
cleanup() {
  for pid in "${pids[@]}"; do kill -INT -- "-$pid" 2> /dev/null || kill -INT "$pid" 2> /dev/null || true; done
  for _ in $(seq 1 100); do
    alive=0
    for pid in "${pids[@]}"; do if kill -0 -- "-$pid" 2> /dev/null; then alive=1; fi; done
    [ "$alive" -eq 0 ] && break
    sleep 0.1
  done
  for pid in "${pids[@]}"; do kill -KILL -- "-$pid" 2> /dev/null || true; done
}
trap cleanup EXIT
setsid Xvfb "$screen" -screen 0 1280x860x24 -nolisten tcp -noreset > "$out/xvfb.log" 2>&1 &
pids+=($!)
sleep 1
kill -0 "${pids[0]}" 2> /dev/null || { echo "rviz_screenshots: Xvfb did not start (see $out/xvfb.log)" >&2; exit 1; }
setsid roslaunch iwander_cbmpc sim.launch world:="$world" user:="$user" rviz:=true speed_up:=1 \
  timeout:=90 > "$out/launch.log" 2>&1 &
pids+=($!)
# RViz subscribes to the world when its displays are up; the trial starts then.
# (The output is taken whole: grep -q would stop reading early, and under pipefail the
# rostopic it cut off would fail the test.)
subscribed() { case "$(rostopic info /sim/world_markers 2> /dev/null || true)" in *rviz*) return 0 ;; esac; return 1; }
for _ in $(seq 1 600); do
  if subscribed; then break; fi
  sleep 0.1
done
if ! subscribed; then
  echo "rviz_screenshots: RViz never subscribed (see $out/launch.log)" >&2
  rostopic info /sim/world_markers >&2 || true
  pgrep -a rviz >&2 || echo "rviz_screenshots: no RViz process" >&2
  pgrep -a Xvfb >&2 || echo "rviz_screenshots: no Xvfb process" >&2
  exit 1
fi
start=$(date +%s.%N)
for shot in "$@"; do
  name="${shot%%:*}"
  at="${shot#*:}"
  wait_s=$(awk -v s="$start" -v a="$at" -v n="$(date +%s.%N)" 'BEGIN { w = s + a - n; print (w > 0 ? w : 0) }')
  sleep "$wait_s"
  import -window root "$out/$name.png"
  echo "rviz_screenshots: $out/$name.png at ${at} s"
done
