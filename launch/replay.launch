<?xml version="1.0"?>
<!-- A recorded run played back into the controller, with its simulated clock: the controller
     answers the recorded scans, wrench, odometry and tf, and replay_compare says how far its
     commands are from the recorded ones.

       roslaunch iwander_cbmpc sim.launch record:=/tmp/run.bag exit_when_done:=true
       roslaunch iwander_cbmpc replay.launch bag:=/tmp/run.bag
-->
<launch>
  <arg name="bag" doc="a bag recorded by sim.launch record:=... (or the robot's drivers' topics)"/>
  <arg name="controller" default="cbmpc" doc="cbmpc | admittance: as in the recorded run"/>
  <arg name="skip_s" default="2.0"
       doc="the first seconds after the first recorded command that the comparison leaves out [s]"/>
  <arg name="rate" default="1.0"
       doc="simulated seconds per wall-clock second: below 1 on a busy machine, so that each period's work fits"/>
  <arg name="rviz" default="false" doc="start RViz with rviz/iwander_cbmpc.rviz"/>
  <arg name="publish_mounts" default="true"
       doc="publish the static mounts as robot.launch does (false: the bag's /tf_static alone)"/>
  <arg name="compare" default="true" doc="run replay_compare (a test brings its own checker)"/>

  <param name="/use_sim_time" value="true"/>
  <!-- rosbag play with its clock, on a copy of the bag timed by the messages' stamps
       (replay_player.py says why). The recorded commands are kept apart from the controller's
       new ones. When the bag ends the clock stops; replay_compare then prints and ends the
       launch. -->
  <node pkg="iwander_cbmpc" type="replay_player.py" name="player"
        args="$(arg bag) --quiet --delay=2 --rate=$(arg rate) /cmd_vel:=/recorded/cmd_vel /cbmpc/period:=/recorded/cbmpc/period"/>
  <include file="$(find iwander_cbmpc)/launch/robot.launch">
    <arg name="controller" value="$(arg controller)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="publish_mounts" value="$(arg publish_mounts)"/>
  </include>
  <!-- As in sim.launch: a simulated run's settings. -->
  <rosparam ns="cbmpc_controller" command="load"
            file="$(find iwander_cbmpc)/config/sim_controller.yaml"/>
  <node if="$(arg compare)" pkg="iwander_cbmpc" type="replay_compare.py" name="replay_compare"
        output="screen" required="true">
    <param name="skip_s" value="$(arg skip_s)"/>
  </node>
</launch>
