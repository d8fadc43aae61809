<?xml version="1.0"?>
<!-- The CB-MPC controller on the walker. Drivers (LiDARs, FT sensor, base) come from the robot's
     own launch; this file only wires topics, frames and the static mounts. -->
<launch>
  <arg name="scan_front_right" default="scan_front_right" doc="LaserScan of the front-right LiDAR"/>
  <arg name="scan_rear_left" default="scan_rear_left" doc="LaserScan of the rear-left LiDAR"/>
  <arg name="wrench" default="ft_sensor/wrench" doc="WrenchStamped of the trunk-support FT sensor"/>
  <arg name="odom" default="odom" doc="nav_msgs/Odometry of the base (optional)"/>
  <arg name="cmd_vel" default="cmd_vel" doc="geometry_msgs/Twist to the base"/>
  <arg name="base_frame" default="base_link" doc="the footprint's centre, x forward (REP 105)"/>
  <arg name="odom_frame" default="odom" doc="the odometry frame RViz and the plan are drawn in"/>
  <arg name="lidar_front_right_frame" default="lidar_front_right"
       doc="frame_id of the front-right LiDAR's scans"/>
  <arg name="lidar_rear_left_frame" default="lidar_rear_left"
       doc="frame_id of the rear-left LiDAR's scans"/>
  <arg name="ft_frame" default="ft_sensor" doc="frame_id of the FT sensor's wrench"/>
  <arg name="controller" default="cbmpc" doc="cbmpc | admittance"/>
  <arg name="config" default="$(find iwander_cbmpc)/config/cbmpc_controller.yaml"
       doc="the controller's parameters (README: parameters)"/>
  <arg name="publish_mounts" default="true" doc="publish the static LiDAR and FT mounts"/>
  <arg name="rviz" default="false" doc="start RViz with rviz/iwander_cbmpc.rviz"/>

  <!-- Mounts (paper Sec. II-A): LiDARs at the front-right and rear-left corners of the
       0.9 m x 0.8 m footprint, 0.30 m high, yawed so that each 270 deg field looks outward;
       the FT sensor at the centre of the trunk support. x y z yaw pitch roll parent child. -->
  <group if="$(arg publish_mounts)">
    <node pkg="tf2_ros" type="static_transform_publisher" name="mount_lidar_front_right"
          args="0.45 -0.40 0.30 -1.5707963 0 0 $(arg base_frame) $(arg lidar_front_right_frame)"/>
    <node pkg="tf2_ros" type="static_transform_publisher" name="mount_lidar_rear_left"
          args="-0.45 0.40 0.30 1.5707963 0 0 $(arg base_frame) $(arg lidar_rear_left_frame)"/>
    <node pkg="tf2_ros" type="static_transform_publisher" name="mount_ft_sensor"
          args="0 0 1.0 0 0 0 $(arg base_frame) $(arg ft_frame)"/>
  </group>

  <node pkg="iwander_cbmpc" type="cbmpc_controller_node" name="cbmpc_controller" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="controller" value="$(arg controller)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="lidar_front_right_frame" value="$(arg lidar_front_right_frame)"/>
    <param name="lidar_rear_left_frame" value="$(arg lidar_rear_left_frame)"/>
    <remap from="scan_front_right" to="$(arg scan_front_right)"/>
    <remap from="scan_rear_left" to="$(arg scan_rear_left)"/>
    <remap from="wrench" to="$(arg wrench)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find iwander_cbmpc)/rviz/iwander_cbmpc.rviz"/>
</launch>
