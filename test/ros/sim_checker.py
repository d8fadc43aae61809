#!/usr/bin/env python3
"""Watches a simulator run: does the walker reach B, and how often does it collide?

Expectations come from the test file's <param>s: goal [x, y], tolerance, time limit,
max_collisions, and whether B must be reached.
"""
import math
import sys
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from std_msgs.msg import Int32


class SimChecker(unittest.TestCase):
    def test_trial(self):
        goal = rospy.get_param("~goal")
        tolerance = rospy.get_param("~tolerance", 0.3)
        limit = rospy.get_param("~time_limit", 45.0)
        state = {"pose": None, "collisions": 0}
        rospy.Subscriber("odom", Odometry, lambda m: state.__setitem__(
            "pose", (m.pose.pose.position.x, m.pose.pose.position.y)))
        rospy.Subscriber("sim/collisions", Int32, lambda m: state.__setitem__(
            "collisions", m.data))
        deadline = rospy.get_time() + limit
        reached = False
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            p = state["pose"]
            if p is not None and math.hypot(p[0] - goal[0], p[1] - goal[1]) <= tolerance:
                reached = True
                break
            rospy.sleep(0.1)
        rospy.loginfo("sim check: reached %s, collisions %d, pose %s", reached,
                      state["collisions"], state["pose"])
        if rospy.get_param("~must_reach", True):
            self.assertTrue(reached, "B not reached in %.0f s, pose %s" % (limit, state["pose"]))
        self.assertLessEqual(state["collisions"], rospy.get_param("~max_collisions", 0))


if __name__ == "__main__":
    rospy.init_node("sim_checker")
    rostest.rosrun("iwander_cbmpc", "sim_checker", SimChecker, sys.argv)
