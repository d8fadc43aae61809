#!/usr/bin/env python3
"""Checks the walker's answer to one injected fault, through the whole ROS stack.

The simulator (cbmpc_simulator_node, ~fault...) injects the fault into what the drivers would
publish and says on sim/fault when it starts and ends. This node records every command the
simulator received (sim/command_received) and every /diagnostics status of the controller,
then checks, from the test file's <param>s:

  expect_action      the safety action /diagnostics must report during the fault
                     ("degrade", "brake", "normal" for a fault that must not matter, or
                     "brake_or_normal" for a 50 ms spike the 10 Hz loop may not sample)
  max_time_to_act    [s] from the fault's start to the first period that takes the expected
                     action (cbmpc/period); its command must be no faster than the one before
                     (not checked for "normal")
  braking            bool: the walker must come to rest during the fault, decelerating and
                     jerking within the braking limits below
  decel_limit, jerk_limit   [m/s^2, m/s^3] planar limits of the braking profile (core/braking.h),
                     checked on the controller's per-period commands (cbmpc/period)
  min_speed_before   [m/s] the walker was moving when the fault began
  max_speed_rise     [m/s] for "normal" and spikes: no command during the fault and 1 s after
                     may be faster than the last one before it by more than this (0.15: the
                     walker may still be accelerating toward its cruise speed when the fault
                     starts; an unguarded 10x spike added 0.32 m/s)
  tolerated_reason   for "normal": a report that is not normal passes when its reason contains
                     this text (a cause the fault cannot produce, such as a scan delivered
                     late under CPU load: "stale"); every other reason fails, and each
                     tolerated one is logged
  resume_within      [s] after the fault ends a command faster than resume_speed must come
  resume_speed       [m/s]
  wall_limit         [s] wall clock to wait for the fault to end plus the resume window

Figures (time to act, peak deceleration and jerk) are logged for the README's fault table.
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped

PERIOD = 0.1  # the controller's period T [s]


def planar(c):
    return math.hypot(c[1], c[2])


class FaultChecker(unittest.TestCase):
    """Commands and the fault's start and end carry the simulator's stamps (the tick a
    command arrived in; simulated time without injected clock jumps), so the time to act is
    exact however late this process runs. /diagnostics reports are stamped on arrival on the
    same timeline: each advances it by the simulated time since the previous report, never
    backwards, so a clock that jumps back (one of the faults) neither reorders nor shortens
    the windows; they are only read with a one-second margin."""

    def setUp(self):
        self.lock = threading.Lock()
        self.last_sim = None
        self.mono = 0.0
        self.commands = []  # (monotonic sim time, vx, vy, wz)
        self.actions = []   # (monotonic sim time, action, reason)
        self.fault = []     # (monotonic sim time, active)
        self.periods = []   # (period stamp, safety action, (vx, vy, wz)) from cbmpc/period
        rospy.Subscriber("sim/command_received", TwistStamped, self.on_cmd, queue_size=100)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics, queue_size=100)
        rospy.Subscriber("sim/fault", DiagnosticArray, self.on_fault, queue_size=10)
        rospy.Subscriber("cbmpc/period", DiagnosticArray, self.on_period, queue_size=100)

    def now(self):
        """Monotonic simulated time of arrival [s]; call with the lock held."""
        t = rospy.get_time()
        if self.last_sim is None:
            self.mono = t
        else:
            self.mono += max(0.0, t - self.last_sim)
        self.last_sim = t
        return self.mono

    def on_cmd(self, m):
        with self.lock:
            self.commands.append((m.header.stamp.to_sec(), m.twist.linear.x, m.twist.linear.y,
                                  m.twist.angular.z))

    def on_diagnostics(self, msg):
        for status in msg.status:
            if "controller" in status.name:
                values = {kv.key: kv.value for kv in status.values}
                with self.lock:
                    self.actions.append((self.now(),
                                         values.get("worst action since last report", ""),
                                         values.get("worst action reason", status.message)))

    def on_period(self, m):
        values = {kv.key: kv.value for kv in m.status[0].values}
        try:
            command = tuple(float(v) for v in
                            values.get("command vx vy wz [m/s m/s rad/s]", "").split())
        except ValueError:
            command = ()
        if len(command) != 3:
            command = (math.nan, math.nan, math.nan)
        with self.lock:
            self.periods.append((m.header.stamp.to_sec(), values.get("safety action", ""),
                                 command))

    def on_fault(self, m):
        with self.lock:
            self.fault.append((m.header.stamp.to_sec(),
                               m.status[0].level != DiagnosticStatus.OK))

    def test_fault(self):
        expect = rospy.get_param("~expect_action")
        resume_within = rospy.get_param("~resume_within", 3.0)
        deadline = time.monotonic() + rospy.get_param("~wall_limit", 90.0)

        def window():
            with self.lock:
                starts = [t for t, a in self.fault if a]
                if not starts:
                    return None
                ends = [t for t, a in self.fault if not a and t >= starts[0]]
                return (starts[0], ends[0]) if ends else None

        while not rospy.is_shutdown() and time.monotonic() < deadline and window() is None:
            time.sleep(0.05)
        self.assertIsNotNone(window(), "the fault never started and ended: %s" % self.fault)
        t_start, t_end = window()
        # Wait for the resume window (simulated time) to pass.
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            with self.lock:
                if self.commands and self.commands[-1][0] >= t_end + resume_within + 0.5:
                    break
            time.sleep(0.05)
        with self.lock:
            commands = list(self.commands)
            actions = list(self.actions)
        for c in commands:
            self.assertTrue(all(math.isfinite(v) for v in c[1:]), "non-finite command %s" % (c,))

        before = [c for c in commands if c[0] <= t_start]
        during = [c for c in commands if t_start < c[0] <= t_end]
        after = [c for c in commands if c[0] > t_end]
        # A fault shorter than a period (the 50 ms spike) may see no command during it.
        self.assertTrue(before and after, "commands missing around the fault")
        if expect in ("degrade", "brake"):
            self.assertTrue(during, "no command during the fault")
        speed_before = planar(before[-1])
        self.assertGreater(speed_before, rospy.get_param("~min_speed_before", 0.1),
                           "the walker was not moving when the fault began")

        # /diagnostics reports once a second the worst action since its last report: the
        # first report after the fault's end still covers its last part.
        reported = [a for t, a, _ in actions if t_start < t <= t_end + 1.1]
        reasons = sorted({r for t, a, r in actions if t_start < t <= t_end + 1.1 and a != "normal"})
        rospy.loginfo("fault %s: actions reported during it %s; reasons %s",
                      rospy.get_param("~name", "?"), sorted(set(reported)), reasons)
        self.assertTrue(reported, "no /diagnostics report during the fault")
        if expect == "normal":
            tolerated = rospy.get_param("~tolerated_reason", "")
            caused = [(a, r) for t, a, r in actions
                      if t_start < t <= t_end + 1.1 and a != "normal"
                      and not (tolerated and tolerated in r)]
            if tolerated:
                rospy.loginfo("fault: %d report(s) not normal for a tolerated reason ('%s')",
                              sum(1 for t, a, r in actions if t_start < t <= t_end + 1.1
                                  and a != "normal" and tolerated in r), tolerated)
            self.assertFalse(caused, "reported %s: %s" % (reported, caused))
        elif expect == "brake_or_normal":
            self.assertTrue(all(a in ("normal", "brake") for a in reported), "reported %s" % reported)
        else:
            self.assertIn(expect, reported, "/diagnostics never reported %s" % expect)

        max_rise = rospy.get_param("~max_speed_rise", -1.0)
        if max_rise >= 0.0:
            window = [c for c in commands if t_start < c[0] <= t_end + 1.0]
            peak = max(planar(c) for c in window)
            rospy.loginfo("fault: speed before %.3f m/s, peak in and after the fault %.3f m/s",
                          speed_before, peak)
            self.assertLessEqual(peak, speed_before + max_rise,
                                 "the fault sped the walker up: %.3f -> %.3f" % (speed_before, peak))

        # The controller's answer is timed by its own per-period record (cbmpc/period, stamped
        # with the period's time, as are the simulator's stamps of the commands it received):
        # the first period of the fault that took the expected action. Read off the commands
        # alone, a chance dip of a cruise command (a few mm/s) would look like braking, and a
        # walker still accelerating brakes from above its speed before the fault.
        braking = rospy.get_param("~braking", False)
        with self.lock:
            periods = list(self.periods)
        acted = next((t for t, a, _ in periods if t_start < t <= t_end and a == expect), None)
        braking_run = None
        if expect in ("degrade", "brake"):
            self.assertIsNotNone(acted, "no period took the action %s during the fault" % expect)
            # The period's command reaches the simulator in the tick of its period, or later
            # if the simulator's lockstep gave up waiting for it (a starved machine).
            first = next((k for k, c in enumerate(during) if c[0] >= acted - 1e-3), None)
            self.assertIsNotNone(first, "no command received for the period at %.3f s" %
                                 (acted - t_start))
            # The first acting period's command against the period's before it, both as the
            # controller recorded them (cbmpc/period): under load the simulator can receive
            # every command a tick late, and pairing periods with received commands would then
            # compare the period before's command with the one before that.
            k_acted = next(k for k, p in enumerate(periods) if p[0] == acted)
            self.assertGreater(k_acted, 0, "no period recorded before the first acting one")
            own = periods[k_acted][2]
            previous_period = periods[k_acted - 1]
            self.assertLess(acted - previous_period[0], 0.15, "a period is missing before %.3f s"
                            % (acted - t_start))
            near = [(round(t - t_start, 3), a) + tuple(round(v, 4) for v in c)
                    for t, a, c in periods if abs(t - acted) <= 0.3]
            received = [tuple(round(v, 4) for v in (c[0] - t_start,) + c[1:])
                        for c in commands if abs(c[0] - acted) <= 0.3]
            self.assertLessEqual(planar((acted,) + own),
                                 planar((previous_period[0],) + previous_period[2]) + 1e-4,
                                 "the first %s command was faster than the one before; periods "
                                 "(t - start, action, vx, vy, wz) %s; commands received "
                                 "(t - start, vx, vy, wz) %s" % (expect, near, received))
            time_to_act = acted - t_start
            rospy.loginfo("fault: time to act %.3f s (limit %.3f s); commands from the last "
                          "before the fault [(t - start, vx, vy, wz)] %s", time_to_act,
                          rospy.get_param("~max_time_to_act"),
                          [tuple(round(v, 4) for v in (c[0] - t_start,) + c[1:])
                           for c in [before[-1]] + during[:first + 2]])
            self.assertLessEqual(time_to_act, rospy.get_param("~max_time_to_act"))
            if braking:
                rest = next((k for k in range(k_acted, len(periods))
                             if periods[k][0] <= t_end + 1e-3
                             and planar((0.0,) + periods[k][2]) < 1e-6
                             and abs(periods[k][2][2]) < 1e-6), None)
                self.assertIsNotNone(rest, "did not come to rest during the fault; periods "
                                     "(t - start, action, vx, vy, wz) %s" % near)
                braking_run = (k_acted, rest)

        if braking_run is not None:
            # The profile is read off the controller's own per-period record (cbmpc/period),
            # one command per period: the simulator's record of received commands is the same
            # sequence on an idle machine, but under load two commands can land in one tick
            # and only the later one is recorded, which would read as twice the deceleration.
            # What the simulator received is then checked to be made of those commands.
            # Checked per channel like the profile, with a small tolerance for the float round
            # trip of the message. The profile's first step may cut a positive acceleration at
            # once (braking never adds speed), so the jerk limit is checked from the step after
            # the first braking one.
            first, rest = braking_run
            series = [(t,) + c for t, _, c in periods[first - 1:rest + 1]]
            gaps = [series[k][0] - series[k - 1][0] for k in range(1, len(series))]
            self.assertTrue(all(g < 0.15 for g in gaps),
                            "a period is missing from the braking run: gaps %s" % gaps)
            rospy.loginfo("fault: braking series %s",
                          [tuple(round(v, 4) for v in c[1:]) for c in series])
            # A command can arrive a tick or two late: the received ones are looked up among
            # the periods from two before the run.
            commanded = [(t,) + c for t, _, c in periods[max(0, first - 3):rest + 1]]
            received = [c for c in commands if series[1][0] - 1e-3 <= c[0] <= series[-1][0] + 1e-3]
            for c in received:
                self.assertTrue(any(all(abs(c[d] - p[d]) <= 1e-4 for d in (1, 2, 3))
                                    for p in commanded),
                                "the simulator received %s, which no braking period commanded"
                                % (c,))
            decel = max([abs(series[k][d] - series[k - 1][d]) / PERIOD
                         for k in range(1, len(series)) for d in (1, 2)] + [0.0])
            jerk = max([abs(series[k][d] - 2 * series[k - 1][d] + series[k - 2][d]) / PERIOD ** 2
                        for k in range(3, len(series)) for d in (1, 2)] + [0.0])
            rospy.loginfo("fault: braking peak deceleration %.3f m/s^2, jerk %.3f m/s^3",
                          decel, jerk)
            self.assertLessEqual(decel, rospy.get_param("~decel_limit") * 1.02 + 1e-3)
            self.assertLessEqual(jerk, rospy.get_param("~jerk_limit") * 1.02 + 1e-2)
            rospy.loginfo("fault: at rest %.3f s after the fault began", series[-1][0] - t_start)

        resume_speed = rospy.get_param("~resume_speed", 0.1)
        resumed = [c for c in after if c[0] <= t_end + resume_within and planar(c) > resume_speed]
        self.assertTrue(resumed, "no motion within %.1f s after the fault ended" % resume_within)
        rospy.loginfo("fault: motion resumed %.3f s after the fault ended",
                      resumed[0][0] - t_end)


if __name__ == "__main__":
    rospy.init_node("fault_checker")
    rostest.rosrun("iwander_cbmpc", "fault_checker", FaultChecker, sys.argv)
