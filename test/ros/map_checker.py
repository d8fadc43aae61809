#!/usr/bin/env python3
"""Checks the simulator's latched sim/map against the world's map file.

Params: width, height (cells), resolution (m), and cells: a list of [x, y, value] world points
with the nav_msgs value the cell under each must hold (0 free, 100 occupied, -1 unknown);
wall_limit (s of wall clock to wait for the message).
"""
import math
import sys
import time
import unittest

import rospy
import rostest
from nav_msgs.msg import OccupancyGrid


class MapChecker(unittest.TestCase):
    def test_map(self):
        got = []
        rospy.Subscriber("sim/map", OccupancyGrid, got.append)
        deadline = time.monotonic() + rospy.get_param("~wall_limit", 30.0)
        while not got and time.monotonic() < deadline and not rospy.is_shutdown():
            time.sleep(0.1)
        self.assertTrue(got, "no sim/map within the wall-clock limit")
        m = got[0]
        self.assertEqual(m.header.frame_id, "odom")
        self.assertEqual(m.info.width, rospy.get_param("~width"))
        self.assertEqual(m.info.height, rospy.get_param("~height"))
        self.assertAlmostEqual(m.info.resolution, rospy.get_param("~resolution"), places=6)
        self.assertEqual(len(m.data), m.info.width * m.info.height)
        yaw = 2.0 * math.atan2(m.info.origin.orientation.z, m.info.origin.orientation.w)
        for x, y, value in rospy.get_param("~cells"):
            dx, dy = x - m.info.origin.position.x, y - m.info.origin.position.y
            gx = (math.cos(yaw) * dx + math.sin(yaw) * dy) / m.info.resolution
            gy = (-math.sin(yaw) * dx + math.cos(yaw) * dy) / m.info.resolution
            index = int(math.floor(gy)) * m.info.width + int(math.floor(gx))
            self.assertEqual(m.data[index], value, "cell under (%g, %g)" % (x, y))


if __name__ == "__main__":
    rospy.init_node("map_checker")
    rostest.rosrun("iwander_cbmpc", "map_checker", MapChecker, sys.argv)
