#!/usr/bin/env python3
"""Scripted inputs for the controller node's rostests, and the checks on what it publishes.

A tiny kinematic world runs inside this test node: the walker's pose is integrated from the
cmd_vel the node publishes, both LiDAR scans are ray-cast from that pose against wall segments,
and the user's push is published as a WrenchStamped in the FT sensor frame. Scenario and
expectations come from the test file's <param>s; waits are on conditions with timeouts.
"""
import collections
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped, Twist, WrenchStamped
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

A, B = 0.45, 0.40  # footprint half-length, half-width [m]
# (x, y, yaw) of the LiDAR mounts in the base frame, as robot.launch publishes them.
MOUNTS = {"front_right": (0.45, -0.40, -math.pi / 2), "rear_left": (-0.45, 0.40, math.pi / 2)}
FOV_MIN, FOV_MAX, STEP = -math.pi / 2, math.pi, math.radians(0.25)


def ray_segment(ox, oy, dx, dy, ax, ay, bx, by):
    """Distance along the ray (o, d) to segment ab, or None."""
    ex, ey = bx - ax, by - ay
    den = dx * ey - dy * ex
    if abs(den) < 1e-12:
        return None
    t = ((ax - ox) * ey - (ay - oy) * ex) / den
    s = ((ax - ox) * dy - (ay - oy) * dx) / den
    return t if t > 0.0 and 0.0 <= s <= 1.0 else None


def clearance(pose, walls, samples=200):
    """Smallest distance from the footprint at `pose` to points along the walls [m]."""
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    best = math.inf
    for ax, ay, bx, by in walls:
        for i in range(samples + 1):
            px, py = ax + (bx - ax) * i / samples, ay + (by - ay) * i / samples
            ox, oy = c * (px - x) + s * (py - y), -s * (px - x) + c * (py - y)
            ex, ey = abs(ox) - A, abs(oy) - B
            d = max(ex, ey) if ex <= 0 and ey <= 0 else math.hypot(max(ex, 0), max(ey, 0))
            best = min(best, d)
    return best


class ScriptedWalker(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.pose = [0.0, 0.0, 0.0]
        self.commands = []  # (time, vx, vy, wz)
        self.last_cmd = (0.0, 0.0, 0.0)
        self.last_cmd_time = -1.0
        # Like a real base driver: without a fresh cmd_vel the wheels stop.
        self.cmd_timeout = rospy.get_param("~cmd_timeout", 0.25)
        self.walls = [tuple(w) for w in rospy.get_param("~walls", [])]
        self.force = rospy.get_param("~force", [30.0, 0.0, 0.0])
        self.silent = set(rospy.get_param("~silent_lidars", []))
        self.silence_after = rospy.get_param("~silence_after", -1.0)
        # From silence_after on, scans of the "silent" LiDARs carry this stamp offset instead of
        # going silent (0: really silent). A stamp from the future must brake like a lost scan.
        self.future_stamp = rospy.get_param("~future_stamp", 0.0)
        # From silence_after on, scans of the "silent" LiDARs keep coming but name this frame
        # instead of their own ("": really silent): a scan from elsewhere is no view at all.
        self.wrong_frame = rospy.get_param("~wrong_frame", "")
        # Odometry of the integrated pose (twist: the command followed), if publish_odom; from
        # silence_after on stamped odom_future_stamp ahead.
        self.publish_odom = rospy.get_param("~publish_odom", False)
        self.odom_future_stamp = rospy.get_param("~odom_future_stamp", 0.0)
        self.odom_pub = rospy.Publisher("odom", Odometry, queue_size=1)
        # From silence_after on, the wrench arrives in a frame with no transform (TF lost).
        self.lose_wrench_tf = rospy.get_param("~lose_wrench_tf", False)
        self.pubs = {name: rospy.Publisher("scan_" + name, LaserScan, queue_size=1) for name in MOUNTS}
        self.wrench_pub = rospy.Publisher("ft_sensor/wrench", WrenchStamped, queue_size=1)
        self.tf = tf2_ros.TransformBroadcaster()  # odom -> base_link from the integrated pose
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd)
        self.diagnostics = {}
        # The front-right scans this harness really published (steady clock), over the node's
        # RateMeter window of 50 receipts: on a loaded machine this Python ray caster falls
        # below 40 Hz, and the node is right to report that.
        self.front_right_published = collections.deque(maxlen=50)
        self.published_rate_at_diagnostics = float("nan")
        self.reasons_seen = set()  # every summary /diagnostics gave for the controller
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics)
        self.start = rospy.get_time()
        self.timer = rospy.Timer(rospy.Duration(0.025), self.tick)  # 40 Hz, the LiDAR rate

    def tearDown(self):
        self.timer.shutdown()

    def on_cmd(self, msg):
        with self.lock:
            self.last_cmd = (msg.linear.x, msg.linear.y, msg.angular.z)
            self.last_cmd_time = rospy.get_time()
            self.commands.append((rospy.get_time(), *self.last_cmd))

    def on_diagnostics(self, msg):
        for status in msg.status:
            if "controller" in status.name:
                self.diagnostics = {kv.key: kv.value for kv in status.values}
                self.reasons_seen.add(status.message)
                with self.lock:
                    times = list(self.front_right_published)
                span = times[-1] - times[0] if len(times) >= 2 else 0.0
                self.published_rate_at_diagnostics = (len(times) - 1) / span if span > 0 else 0.0

    def tick(self, event):
        # Integrate over the time that really passed (a starved test process must not move the
        # walker in bursts the controller never saw), capped like a base driver's watchdog.
        now_s = rospy.get_time()
        dt = min(max(now_s - getattr(self, "last_tick", now_s - 0.025), 0.0), self.cmd_timeout)
        self.last_tick = now_s
        with self.lock:
            fresh = rospy.get_time() - self.last_cmd_time <= self.cmd_timeout
            vx, vy, wz = self.last_cmd if fresh else (0.0, 0.0, 0.0)
            x, y, th = self.pose
            self.pose = [x + dt * (math.cos(th) * vx - math.sin(th) * vy),
                         y + dt * (math.sin(th) * vx + math.cos(th) * vy), th + dt * wz]
            pose = list(self.pose)
        now = rospy.Time.now()
        elapsed = rospy.get_time() - self.start
        t = TransformStamped()
        t.header.stamp = now
        t.header.frame_id, t.child_frame_id = "odom", "base_link"
        t.transform.translation.x, t.transform.translation.y = pose[0], pose[1]
        t.transform.rotation.z, t.transform.rotation.w = math.sin(pose[2] / 2), math.cos(pose[2] / 2)
        self.tf.sendTransform(t)
        if self.publish_odom:
            odom = Odometry()
            odom.header.stamp = now
            if elapsed >= self.silence_after >= 0.0:
                odom.header.stamp = now + rospy.Duration(self.odom_future_stamp)
            odom.header.frame_id, odom.child_frame_id = "odom", "base_link"
            odom.pose.pose.position.x, odom.pose.pose.position.y = pose[0], pose[1]
            odom.pose.pose.orientation = t.transform.rotation
            odom.twist.twist.linear.x, odom.twist.twist.linear.y = vx, vy
            odom.twist.twist.angular.z = wz
            self.odom_pub.publish(odom)
        for name, mount in MOUNTS.items():
            stamp = now
            frame = None
            if name in self.silent and elapsed >= self.silence_after >= 0.0:
                if self.future_stamp == 0.0 and not self.wrong_frame:
                    continue
                stamp = now + rospy.Duration(self.future_stamp)
                frame = self.wrong_frame or None
            msg = self.scan(name, mount, pose, stamp)
            if frame:
                msg.header.frame_id = frame
            self.pubs[name].publish(msg)
            if name == "front_right":
                with self.lock:
                    self.front_right_published.append(time.monotonic())
        w = WrenchStamped()
        w.header.stamp = now
        lost = self.lose_wrench_tf and elapsed >= self.silence_after >= 0.0
        w.header.frame_id = "ft_sensor_unknown" if lost else "ft_sensor"
        w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z = self.force
        self.wrench_pub.publish(w)

    def scan(self, name, mount, pose, stamp):
        x, y, th = pose
        mx, my, myaw = mount
        ox = x + math.cos(th) * mx - math.sin(th) * my
        oy = y + math.sin(th) * mx + math.cos(th) * my
        msg = LaserScan()
        msg.header.stamp = stamp
        msg.header.frame_id = "lidar_" + name
        msg.angle_min, msg.angle_max, msg.angle_increment = FOV_MIN, FOV_MAX, STEP
        msg.range_min, msg.range_max = 0.05, 5.0
        n = int(round((FOV_MAX - FOV_MIN) / STEP)) + 1
        ranges = []
        for i in range(n):
            a = th + myaw + FOV_MIN + i * STEP
            hits = [ray_segment(ox, oy, math.cos(a), math.sin(a), *w) for w in self.walls]
            hits = [h for h in hits if h is not None and h <= msg.range_max]
            # REP 117: a return closer than range_min is reported as -Inf ("too close"), not
            # dropped; a LiDAR on a footprint corner would otherwise be blind right at it.
            r = min(hits) if hits else math.inf
            ranges.append(-math.inf if r < msg.range_min else r)
        msg.ranges = ranges
        return msg

    def wait_for(self, condition, timeout):
        deadline = rospy.get_time() + timeout
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            if condition():
                return True
            rospy.sleep(0.02)
        return condition()

    def test_scenario(self):
        scenario = rospy.get_param("~scenario")
        duration = rospy.get_param("~duration", 6.0)
        self.assertTrue(self.wait_for(lambda: len(self.commands) > 5, 10.0), "no cmd_vel")
        rospy.sleep(duration)
        with self.lock:
            commands = list(self.commands)
            pose = list(self.pose)
        # Figures for the README and the notes (the node's own diagnostics).
        for key in ("lidar_front_right scan rate [Hz]", "wrench rate [Hz]",
                    "solve time p50 [ms]", "solve time p99 [ms]",
                    "wrench-to-command latency p50 [ms]", "wrench-to-command latency p99 [ms]"):
            rospy.loginfo("%s: %s", key, self.diagnostics.get(key, "n/a"))
        for c in commands:
            self.assertTrue(all(math.isfinite(v) for v in c[1:]), "non-finite command %s" % (c,))
        vx_final = commands[-1][1]
        expected_rate = rospy.get_param("~expect_scan_rate", 0.0)
        if expected_rate > 0.0:
            # /diagnostics reports the input rate the node sees: the rate this harness published
            # at (40 Hz when the machine keeps up; below it under load, and then so is the
            # node's figure), and the harness did publish near the LiDAR rate.
            reported = float(self.diagnostics.get("lidar_front_right scan rate [Hz]", "nan"))
            published = self.published_rate_at_diagnostics
            rospy.loginfo("front_right scans published at %.1f Hz, reported %.1f Hz", published,
                          reported)
            self.assertLess(abs(reported - published), 5.0,
                            "scan rate reported %s, published %s" % (reported, published))
            self.assertGreater(published, 0.5 * expected_rate, "the harness could not publish")
            self.assertEqual(self.diagnostics.get("safety action"), "normal")
        # Whatever the scenario: the footprint never entered a wall, and /diagnostics named
        # the expected reason.
        if self.walls:
            self.assertGreaterEqual(clearance(pose, self.walls), 0.0, "pose %s" % (pose,))
        expect_reason = rospy.get_param("~expect_reason", "")
        if expect_reason:
            reasons = " | ".join(self.reasons_seen)
            self.assertIn(expect_reason, reasons, "/diagnostics reasons: %s" % reasons)
        if rospy.get_param("~expect_no_plan", False):
            # Nothing was planned, so there is no clearance to report (0 would read as contact).
            self.assertTrue(self.diagnostics, "no /diagnostics report")
            self.assertTrue(self.diagnostics.get("min clearance [m]", "").startswith("n/a"),
                            "min clearance before any plan: %s" % self.diagnostics)
        if rospy.get_param("~expect_deadline_misses", False):
            # The supervisor reports its deadline misses as their own outcome and counter.
            misses = int(self.diagnostics.get("deadline misses", "0"))
            self.assertGreater(misses, 0, "no deadline miss reported: %s" % self.diagnostics)
        periods = [b[0] - a[0] for a, b in zip(commands, commands[1:])]
        if periods:
            periods.sort()
            pick = lambda q: periods[min(len(periods) - 1, int(math.ceil(q * len(periods))) - 1)]
            rospy.loginfo("cmd_vel period p50 %.1f ms p99 %.1f ms max %.1f ms over %d periods",
                          1e3 * pick(0.5), 1e3 * pick(0.99), 1e3 * periods[-1], len(periods))
            report = rospy.get_param("~report_file", "")
            if report:
                # One line per run for bench/bench_cmd_vel_period.sh.
                with open(report, "a") as f:
                    f.write("%.2f %.2f %.2f %d %s %s\n" % (
                        1e3 * pick(0.5), 1e3 * pick(0.99), 1e3 * periods[-1], len(periods),
                        self.diagnostics.get("deadline misses", "n/a"),
                        self.diagnostics.get("period work p99 [ms]", "n/a")))
        if scenario == "forward_push":
            self.assertGreater(max(c[1] for c in commands), rospy.get_param("~min_peak_vx"))
            self.assertGreater(pose[0], rospy.get_param("~min_travel"))
        elif scenario == "wall":
            # The controller keeps ocp/safety_margin (1 cm) from every point it sees: the
            # footprint must stay outside the wall itself, and come to rest near it.
            final = clearance(pose, self.walls)
            self.assertGreaterEqual(final, 0.0, "pose %s" % (pose,))
            self.assertLess(final, rospy.get_param("~max_final_clearance", 0.05), "stopped far")
            self.assertLess(abs(vx_final), rospy.get_param("~max_final_speed"))
            self.assertGreater(pose[0], rospy.get_param("~min_travel"))
        elif scenario == "silence":
            # After the scans go silent the command must fall within timeout + one period and
            # then keep falling to zero.
            t_silent = self.start + self.silence_after
            limit = t_silent + rospy.get_param("~scan_timeout") + rospy.get_param("~period") + 0.05
            speed = lambda c: math.hypot(c[1], c[2])  # planar speed of a command
            before = [c for c in commands if c[0] < t_silent]
            after = [c for c in commands if c[0] > limit]
            self.assertTrue(before and after, "no commands around the silence")
            last_before = speed(before[-1])
            self.assertGreater(last_before, 0.1, "walker never moved before the silence")
            self.assertLess(speed(after[0]), last_before, "no braking within timeout + one period")
            self.assertLess(speed(commands[-1]), 1e-6, "did not come to rest")
        elif scenario == "spoofed":
            # An intruder (spoof_publisher.py) starts once the walker moves: it must brake to rest.
            speed = lambda c: math.hypot(c[1], c[2])
            self.assertGreater(max(speed(c) for c in commands), 0.2, "walker never moved")
            self.assertLess(speed(commands[-1]), 1e-6, "did not come to rest")
        elif scenario == "bench":
            pass  # bench/bench_cmd_vel_period.sh: the figures above, no contact, nothing else
        elif scenario == "unarmed":
            self.assertTrue(all(c[1:] == (0.0, 0.0, 0.0) for c in commands), "moved while unarmed")
        else:
            self.fail("unknown scenario " + scenario)


if __name__ == "__main__":
    rospy.init_node("scripted_walker")
    rostest.rosrun("iwander_cbmpc", "scripted_walker", ScriptedWalker, sys.argv)
