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
  <arg name="rviz" default="false" doc="start RViz with rviz/iwander_cbmpc.rviz"/>
  <arg name="exit_when_done" default="false" doc="end the launch when the trial ends"/>
  <arg name="summary_file" default="none" doc="write the one-line trial summary here (none: no file)"/>
  <arg name="record" default="none"
       doc="record the run into this rosbag (the drivers' topics, tf, odom and the commands) for replay.launch (none: no recording)"/>

  <param name="/use_sim_time" value="true"/>

  <!-- What the robot's drivers would publish, and the commands (cmd_vel, and cbmpc/period,
       which carries each period's command stamped with its time): replay.launch plays it back
       into the controller and compares the commands. -->
  <node if="$(eval arg('record') != 'none')" pkg="rosbag" type="record" name="recorder"
        args="--output-name=$(arg record) /scan_front_right /scan_rear_left /ft_sensor/wrench /odom /cmd_vel /cbmpc/period /tf /tf_static"/>

  <node pkg="iwander_cbmpc" type="cbmpc_simulator_node" name="cbmpc_simulator" output="screen"
        required="true">
    <param name="world" value="$(arg world_file)"/>
    <param name="user" value="$(arg user)"/>
    <param name="reverse" value="$(arg reverse)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="speed_up" value="$(arg speed_up)"/>
    <param name="timeout_s" value="$(arg timeout)"/>
    <param name="exit_when_done" value="$(arg exit_when_done)"/>
    <param name="summary_file" value="$(eval '' if arg('summary_file') == 'none' else arg('summary_file'))"/>
    <param name="controller_label" value="$(arg controller)"/>
  </node>

  <!-- With RViz the user starts pushing only once RViz has subscribed to the world (it does so
       when its displays are up, 8-10 s after the simulator on a small machine), so that the run
       is seen from its first step. -->
  <rosparam if="$(eval arg('rviz') and not arg('headless'))"
            param="cbmpc_simulator/hold_start_until_subscribed">[sim/world_markers]</rosparam>

  <include file="$(find iwander_cbmpc)/launch/robot.launch">
    <arg name="controller" value="$(arg controller)"/>
    <arg name="rviz" value="$(eval arg('rviz') and not arg('headless'))"/>
  </include>
  <rosparam ns="cbmpc_controller" command="load"
            file="$(find iwander_cbmpc)/config/sim_controller.yaml"/>
</launch>
