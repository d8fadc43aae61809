#!/usr/bin/env python3
"""An intruder on the master: once the walker moves (a cmd_vel faster than ~start_speed), it
publishes what a spoofing or misconfigured node would, until shut down.

  ~kind   scan       LaserScans on scan_front_right, 40 Hz, the driver's geometry and frame,
                     every beam +Inf: "open space", while the real LiDAR sees a wall
          tf_mount   /tf base_link -> lidar_front_right, 40 Hz, turned by pi: the LiDAR's
                     points thrown behind the walker
          tf_ft_mount  /tf base_link -> ft_sensor, 40 Hz, turned by pi about z: the user's
                     push read backwards
  ~start_speed  [m/s] (0.2)
"""
import math
import threading

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped, Twist
from sensor_msgs.msg import LaserScan

from scripted_walker import FOV_MAX, FOV_MIN, MOUNTS, STEP


def main():
    rospy.init_node("spoof_publisher")
    kind = rospy.get_param("~kind")
    start_speed = rospy.get_param("~start_speed", 0.2)
    moving = threading.Event()
    rospy.Subscriber("cmd_vel", Twist,
                     lambda m: moving.set() if math.hypot(m.linear.x, m.linear.y) > start_speed else None)
    scan_pub = rospy.Publisher("scan_front_right", LaserScan, queue_size=1) if kind == "scan" else None
    tf_pub = tf2_ros.TransformBroadcaster() if kind in ("tf_mount", "tf_ft_mount") else None
    while not moving.wait(0.05):
        if rospy.is_shutdown():
            return
    rospy.logwarn("spoof_publisher: %s starts", kind)
    rate = rospy.Rate(40)
    while not rospy.is_shutdown():
        now = rospy.Time.now()
        if scan_pub:
            msg = LaserScan()
            msg.header.stamp, msg.header.frame_id = now, "lidar_front_right"
            msg.angle_min, msg.angle_max, msg.angle_increment = FOV_MIN, FOV_MAX, STEP
            msg.range_min, msg.range_max = 0.05, 5.0
            msg.ranges = [math.inf] * (int(round((FOV_MAX - FOV_MIN) / STEP)) + 1)
            scan_pub.publish(msg)
        if tf_pub and kind == "tf_ft_mount":
            t = TransformStamped()
            t.header.stamp = now
            t.header.frame_id, t.child_frame_id = "base_link", "ft_sensor"
            t.transform.translation.z = 1.0
            t.transform.rotation.z, t.transform.rotation.w = 1.0, 0.0
            tf_pub.sendTransform(t)
        elif tf_pub:
            mx, my, myaw = MOUNTS["front_right"]
            t = TransformStamped()
            t.header.stamp = now
            t.header.frame_id, t.child_frame_id = "base_link", "lidar_front_right"
            t.transform.translation.x, t.transform.translation.y = mx, my
            t.transform.translation.z = 0.30
            yaw = myaw + math.pi
            t.transform.rotation.z, t.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            tf_pub.sendTransform(t)
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            return


if __name__ == "__main__":
    main()
