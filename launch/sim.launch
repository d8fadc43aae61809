<?xml version="1.0"?>
<!-- The walker in the built-in simulator: the simulator node (world, two LiDARs, the simulated
     user, the base, /clock) plus the same controller launch as on the robot.

       roslaunch iwander_cbmpc sim.launch world:=u_corridor user:=sighted rviz:=true
-->
<launch>
  <arg name="world" default="ab_front" doc="a file name in config/worlds without .yaml"/>
  <arg name="world_file" default="$(find iwander_cbmpc)/config/worlds/$(arg world).yaml"
       doc="or any world file (README: world format)"/>
  <arg name="controller" default="cbmpc" doc="cbmpc | admittance"/>
  <arg name="user" default="blindfolded" doc="blindfolded (pushes toward B) | sighted (walks the route)"/>
  <arg name="reverse" default="false" doc="walk the task from B back to A"/>
  <arg name="seed" default="1" doc="LiDAR and user noise"/>
  <arg name="speed_up" default="1.0" doc="simulated seconds per wall-clock second, at most 10"/>
  <arg name="timeout" default="120" doc="the trial ends after this much simulated time [s]"/>
  <arg name="headless" default="false" doc="no RViz, whatever rviz says"/>
  <arg name="rviz" default="false"/>
  <arg name="exit_when_done" default="false" doc="end the launch when the trial ends"/>
  <arg name="summary_file" default="" doc="write the one-line trial summary here"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="iwander_cbmpc" type="cbmpc_simulator_node" name="cbmpc_simulator" output="screen"
        required="true">
    <param name="world" value="$(arg world_file)"/>
    <param name="user" value="$(arg user)"/>
    <param name="reverse" value="$(arg reverse)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="speed_up" value="$(arg speed_up)"/>
    <param name="timeout_s" value="$(arg timeout)"/>
    <param name="exit_when_done" value="$(arg exit_when_done)"/>
    <param name="summary_file" value="$(arg summary_file)"/>
    <param name="controller_label" value="$(arg controller)"/>
  </node>

  <include file="$(find iwander_cbmpc)/launch/robot.launch">
    <arg name="controller" value="$(arg controller)"/>
    <arg name="rviz" value="$(eval arg('rviz') and not arg('headless'))"/>
  </include>
  <!-- The simulated user's legs stand inside the frame near its rear: they move with the
       walker and are self hits, not obstacles (the box must lie inside the footprint). -->
  <rosparam param="cbmpc_controller/fusion/self_hit_box">[-0.41, -0.23, -0.25, 0.23]</rosparam>
  <!-- The simulator publishes each 40 Hz tick's scans and then its /clock; on a loaded machine
       the controller's timer can run before the last four ticks' scans are delivered, which
       reads as a scan exactly one period (0.100 s) old, at the robot's 0.1 s limit. A fifth
       tick (0.125 s) absorbs that; a LiDAR that misses two controller ticks is still stale. -->
  <param name="cbmpc_controller/watchdog/scan_timeout_s" value="0.125"/>
</launch>
