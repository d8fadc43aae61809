<?xml version="1.0"?>
<!-- The walker in the built-in simulator: the simulator node (world, two LiDARs, a blindfolded
     user, the base) plus the same controller launch as on the robot. -->
<launch>
  <arg name="world" default="ab_front" doc="a file name in config/worlds without .yaml"/>
  <arg name="controller" default="cbmpc" doc="cbmpc | admittance"/>
  <arg name="seed" default="1"/>
  <arg name="rviz" default="false"/>

  <node pkg="iwander_cbmpc" type="cbmpc_simulator_node" name="cbmpc_simulator" output="screen"
        required="true">
    <param name="world" value="$(find iwander_cbmpc)/config/worlds/$(arg world).yaml"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <include file="$(find iwander_cbmpc)/launch/robot.launch">
    <arg name="controller" value="$(arg controller)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
  <!-- The simulated user's legs stand inside the frame near its rear: they move with the
       walker and are self hits, not obstacles (the box must lie inside the footprint). -->
  <rosparam param="cbmpc_controller/fusion/self_hit_box">[-0.41, -0.23, -0.25, 0.23]</rosparam>
</launch>
