#!/usr/bin/env python3
"""The replay of a recorded run reproduces its commands (replay.test).

Runs scripts/replay_compare.py's comparison as a rostest case: after the bag ends, at least
min_pairs commands were paired, and the 95th percentile of the planar speed and yaw rate
differences is within max_p95_planar [m/s] and max_p95_yaw [rad/s]. wall_limit [s] bounds the
wait for the bag's end.
"""
import os
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "scripts"))
import replay_compare  # noqa: E402


class ReplayChecker(unittest.TestCase):
    def test_replay(self):
        node = replay_compare.ReplayCompare()
        skip_s = rospy.get_param("~skip_s", 2.0)
        ended = replay_compare.wait_for_the_end(node, rospy.get_param("~idle_s", 3.0),
                                                rospy.get_param("~wall_limit", 120.0))
        self.assertTrue(ended, "the bag did not end within the wall-clock limit")
        figures = replay_compare.summarize(
            node, node.pairs(skip_s, rospy.get_param("~pair_window_s", 0.05)), skip_s)
        replay_compare.write_csv(rospy.get_param("~csv", ""), node.pairs(
            skip_s, rospy.get_param("~pair_window_s", 0.05)))
        rospy.loginfo("replay: %s", figures)
        self.assertGreaterEqual(figures["pairs"], rospy.get_param("~min_pairs"), figures)
        self.assertGreater(figures["peak_speed"], 0.2, "the recorded run never moved")
        self.assertLessEqual(figures["planar_p95"], rospy.get_param("~max_p95_planar"), figures)
        self.assertLessEqual(figures["yaw_p95"], rospy.get_param("~max_p95_yaw"), figures)


if __name__ == "__main__":
    rospy.init_node("replay_checker")
    rostest.rosrun("iwander_cbmpc", "replay_checker", ReplayChecker, sys.argv)
