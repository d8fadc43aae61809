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
# The figures, pass or fail: every pair the checker compared.
/usr/bin/python3 - "$out/pairs.csv" <<'PY' || true
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def q(values, p):
    values = sorted(values)
    return values[max(1, math.ceil(p * len(values))) - 1] if values else float("nan")
planar = [math.hypot(float(r["vx"]) - float(r["recorded_vx"]), float(r["vy"]) - float(r["recorded_vy"])) for r in rows]
yaw = [abs(float(r["wz"]) - float(r["recorded_wz"])) for r in rows]
print("test_replay: %d pairs; planar p50 %.4f p95 %.4f max %.4f m/s; yaw p50 %.4f p95 %.4f max %.4f rad/s"
      % (len(rows), q(planar, 0.5), q(planar, 0.95), max(planar, default=float("nan")),
         q(yaw, 0.5), q(yaw, 0.95), max(yaw, default=float("nan"))))
PY
exit "$status"
