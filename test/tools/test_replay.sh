#!/usr/bin/env bash
# Replay as a feature, end to end: records a simulator run into a bag (record_sim_run.test,
# sim.launch record:=), then plays it back into the controller with its clock (replay.test,
# replay.launch), whose checker compares the replayed commands with the recorded ones.
#   test_replay.sh SOURCE_DIR OUTPUT_DIR
set -euo pipefail
root="$1"
out="$2"
mkdir -p "$out"
bag="$out/run.bag"
rm -f "$bag" "$bag.active"
run_rostest() {
  /usr/bin/rostest --pkgdir="$root" --package=iwander_cbmpc --results-base-dir "$out/results" "$@"
}
run_rostest "$root/test/ros/record_sim_run.test" bag:="$bag"
# rostest stops rosbag record with SIGINT; it closes the bag (renames .active) as it exits.
for _ in $(seq 1 100); do
  if [ -f "$bag" ] && [ ! -f "$bag.active" ]; then break; fi
  sleep 0.1
done
if [ ! -f "$bag" ]; then
  echo "test_replay: no bag at $bag" >&2
  ls -la "$out" >&2
  exit 1
fi
rosbag info "$bag"
status=0
run_rostest "$root/test/ros/replay.test" bag:="$bag" csv:="$out/pairs.csv" || status=$?
# The figures, pass or fail: every pair the checker compared, summed up by replay_compare.
/usr/bin/python3 -c 'import sys; sys.path.insert(0, sys.argv[1]); import replay_compare; print("test_replay: " + replay_compare.csv_line(sys.argv[2]))' \
  "$root/scripts" "$out/pairs.csv" || true
exit "$status"
