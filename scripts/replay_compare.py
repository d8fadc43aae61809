#!/usr/bin/python3
"""How far a replayed run's commands are from the recorded ones (launch/replay.launch).

Subscribes to cbmpc/period (the controller answering the bag: each period's command, stamped
with the period's time) and recorded/cbmpc/period (the same record of the recorded run,
remapped by the player). cmd_vel has no stamp: the time a recorder received it is not the
period it belongs to (on a loaded machine the pairs came out one period apart). Each replayed
command is paired with the recorded command nearest in time (within pair_window_s: the two
controllers' timers need not tick at the same instants); commands before skip_s after the
first recorded one are left out (the replayed controller starts cold: no warm start, no
history, the first scans still arriving). When the bag ends (no recorded command for
idle_s of wall time) it prints, per channel, the median, 95th percentile and largest
difference, and exits.

Parameters (private): skip_s (2.0), pair_window_s (0.05), idle_s (3.0), csv (a path: every
pair as t, replayed vx vy wz, recorded vx vy wz), and for a test
max_p95_planar (m/s), max_p95_yaw (rad/s), min_pairs: the exit status is 1 when a limit is
exceeded (no limit by default).
"""
import math
import sys
import threading
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray

COMMAND_KEY = "command vx vy wz [m/s m/s rad/s]"  # the controller's cbmpc/period value


def percentile(values, q):
    """The package's one percentile (include/iwander_cbmpc/core/percentile.h): numpy's "higher"
    method, the ascending sorted sample at index ceil((n - 1) q); NaN when empty."""
    if not values:
        return float("nan")
    ordered = sorted(values)
    last = len(ordered) - 1
    return ordered[min(last, max(0, math.ceil(last * min(max(q, 0.0), 1.0) - 1e-9)))]


class ReplayCompare:
    def __init__(self):
        self.lock = threading.Lock()
        self.replayed = []  # (t, vx, vy, wz)
        self.recorded = []
        self.last_recorded_wall = None
        rospy.Subscriber("cbmpc/period", DiagnosticArray, self.on_replayed, queue_size=100)
        rospy.Subscriber("recorded/cbmpc/period", DiagnosticArray, self.on_recorded,
                         queue_size=100)

    @staticmethod
    def sample(m):
        """(period stamp, vx, vy, wz), or None for a record without a command."""
        for status in m.status:
            for kv in status.values:
                if kv.key == COMMAND_KEY:
                    try:
                        vx, vy, wz = (float(v) for v in kv.value.split())
                    except ValueError:
                        return None
                    return (m.header.stamp.to_sec(), vx, vy, wz)
        return None

    def on_replayed(self, m):
        s = self.sample(m)
        if s is not None:
            with self.lock:
                self.replayed.append(s)

    def on_recorded(self, m):
        s = self.sample(m)
        with self.lock:
            if s is not None:
                self.recorded.append(s)
            self.last_recorded_wall = time.monotonic()

    def pairs(self, skip_s, window_s):
        with self.lock:
            replayed = list(self.replayed)
            recorded = list(self.recorded)
        if not recorded:
            return []
        start = recorded[0][0] + skip_s
        out = []
        recorded.sort()
        k = 0
        for r in sorted(replayed):
            if r[0] < start:
                continue
            while k + 1 < len(recorded) and abs(recorded[k + 1][0] - r[0]) <= abs(recorded[k][0] - r[0]):
                k += 1
            if abs(recorded[k][0] - r[0]) <= window_s:
                out.append((r, recorded[k]))
        return out


def wait_for_the_end(node, idle_s, wall_limit_s=float("inf")):
    """Until no recorded command came for idle_s of wall time (the bag ended), or the limit."""
    deadline = time.monotonic() + wall_limit_s
    while not rospy.is_shutdown() and time.monotonic() < deadline:
        time.sleep(0.2)
        with node.lock:
            last = node.last_recorded_wall
        if last is not None and time.monotonic() - last > idle_s:
            return True
    return False


def summarize(node, pairs, skip_s):
    """The figures of the comparison, as printed."""
    planar = [math.hypot(r[1] - c[1], r[2] - c[2]) for r, c in pairs]
    yaw = [abs(r[3] - c[3]) for r, c in pairs]
    figures = {
        "recorded": len(node.recorded), "replayed": len(node.replayed), "pairs": len(pairs),
        "peak_speed": max((math.hypot(c[1], c[2]) for _, c in pairs), default=0.0),
        "planar_p50": percentile(planar, 0.5), "planar_p95": percentile(planar, 0.95),
        "planar_max": max(planar, default=float("nan")),
        "yaw_p50": percentile(yaw, 0.5), "yaw_p95": percentile(yaw, 0.95),
        "yaw_max": max(yaw, default=float("nan")),
    }
    print("replay_compare: %(recorded)d recorded and %(replayed)d replayed commands, %(pairs)d "
          "pairs" % figures + " after the first %.1f s (recorded peak speed %.3f m/s)"
          % (skip_s, figures["peak_speed"]))
    print("replay_compare: planar speed difference p50 %(planar_p50).4f p95 %(planar_p95).4f "
          "max %(planar_max).4f m/s" % figures)
    print("replay_compare: yaw rate difference     p50 %(yaw_p50).4f p95 %(yaw_p95).4f "
          "max %(yaw_max).4f rad/s" % figures)
    sys.stdout.flush()
    return figures


def write_csv(path, pairs):
    if not path:
        return
    with open(path, "w") as out:
        out.write("t,vx,vy,wz,recorded_t,recorded_vx,recorded_vy,recorded_wz\n")
        for r, c in pairs:
            out.write(",".join("%.6f" % v for v in r + c) + "\n")


def csv_line(path):
    """The figures of a pairs file written by write_csv, as one line (test_replay.sh)."""
    with open(path) as f:
        rows = [[float(v) for v in line.split(",")] for line in list(f)[1:] if line.strip()]
    planar = [math.hypot(r[1] - r[5], r[2] - r[6]) for r in rows]
    yaw = [abs(r[3] - r[7]) for r in rows]
    return ("%d pairs; planar p50 %.4f p95 %.4f max %.4f m/s; yaw p50 %.4f p95 %.4f max %.4f rad/s"
            % (len(rows), percentile(planar, 0.5), percentile(planar, 0.95),
               max(planar, default=float("nan")), percentile(yaw, 0.5), percentile(yaw, 0.95),
               max(yaw, default=float("nan"))))


def main():
    rospy.init_node("replay_compare")
    node = ReplayCompare()
    skip_s = rospy.get_param("~skip_s", 2.0)
    window_s = rospy.get_param("~pair_window_s", 0.05)
    wait_for_the_end(node, rospy.get_param("~idle_s", 3.0))
    pairs = node.pairs(skip_s, window_s)
    figures = summarize(node, pairs, skip_s)
    write_csv(rospy.get_param("~csv", ""), pairs)
    failed = []
    min_pairs = rospy.get_param("~min_pairs", 0)
    if figures["pairs"] < min_pairs:
        failed.append("%d pairs, fewer than %d" % (figures["pairs"], min_pairs))
    for name, key in (("planar_p95", "~max_p95_planar"), ("yaw_p95", "~max_p95_yaw")):
        limit = rospy.get_param(key, -1.0)
        if limit >= 0.0 and not figures[name] <= limit:
            failed.append("%s %.4f above %.4f" % (name, figures[name], limit))
    if failed:
        print("replay_compare: FAILED: " + "; ".join(failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
