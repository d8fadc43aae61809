#!/usr/bin/env python3
"""Watches one simulator trial through ROS and checks its outcome.

The simulator publishes one summary line, latched, on sim/trial_summary when the trial ends
("controller=cbmpc world=ab_front ... reached=yes time_s=17.8 collisions=0 ..."). Expectations
come from the test file's <param>s: must_reach (bool), max_collisions (int, -1: any),
min_collisions (int, default 0: the trial must have had at least that many), min_clearance (m, the exact footprint-to-world distance may not go below it) and wall_limit
(s of wall clock to wait for the summary).
"""
import sys
import time
import unittest

import rospy
import rostest
from std_msgs.msg import String


def parse_summary(line):
    """'k=v k=v ...' -> dict of str."""
    return dict(item.split("=", 1) for item in line.split() if "=" in item)


class SimChecker(unittest.TestCase):
    def test_trial(self):
        summary = {}
        rospy.Subscriber("sim/trial_summary", String,
                         lambda m: summary.update(parse_summary(m.data)))
        deadline = time.monotonic() + rospy.get_param("~wall_limit", 60.0)
        while not summary and time.monotonic() < deadline and not rospy.is_shutdown():
            time.sleep(0.1)
        self.assertTrue(summary, "no sim/trial_summary within the wall-clock limit")
        rospy.loginfo("sim check: %s", summary)
        if rospy.get_param("~must_reach", True):
            self.assertEqual(summary["reached"], "yes", summary)
        max_collisions = rospy.get_param("~max_collisions", 0)
        if max_collisions >= 0:
            self.assertLessEqual(int(summary["collisions"]), max_collisions, summary)
        self.assertGreaterEqual(int(summary["collisions"]), rospy.get_param("~min_collisions", 0),
                                summary)
        self.assertGreaterEqual(float(summary["min_clearance_m"]),
                                rospy.get_param("~min_clearance", 0.0), summary)
        self.assertEqual(float(summary["max_slack"]) >= 0.0, True, summary)


if __name__ == "__main__":
    rospy.init_node("sim_checker")
    rostest.rosrun("iwander_cbmpc", "sim_checker", SimChecker, sys.argv)
