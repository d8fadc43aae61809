<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>iwander_cbmpc</name>
  <version>1.0.0</version>
  <description>
    Safety-constrained MPC for the I-WANDER omnidirectional trunk-support walker: an admittance
    reference from the user's wrench, tracked by an MPC whose control barrier functions on the
    four footprint faces keep every LiDAR point outside the robot over a 2 s horizon.
    ROS-free core (Eigen, NLopt SLSQP), C API, ROS 1 nodes, a kinematic simulator.
  </description>
  <maintainer email="iwander-cbmpc@example.org">iwander_cbmpc developers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- The one list of what the package needs. Keys are rosdep keys; rosdep/debian.yaml maps
       each to its Debian 12 packages and scripts/install_deps.sh installs them. The test
       test_dependency_closure fails when the code uses something not declared here. -->

  <!-- Build tools -->
  <buildtool_depend>cmake</buildtool_depend>
  <buildtool_depend>build-essential</buildtool_depend>
  <buildtool_depend>ninja-build</buildtool_depend>
  <buildtool_depend>pkg-config</buildtool_depend>

  <!-- ROS-free core, perception and simulator; exported by the installed CMake config -->
  <depend>eigen</depend>
  <depend>nlopt</depend>
  <depend>libpcl-all-dev</depend>
  <depend>yaml-cpp</depend>
  <build_depend>nlohmann-json-dev</build_depend>

  <!-- The controller and simulator nodes -->
  <depend>roscpp</depend>
  <depend>tf2_ros</depend>
  <depend>std_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>

  <!-- Launching: roslaunch, rosout, rosrun, RViz (robot.launch rviz:=true, run_demo.sh rviz) -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosout</exec_depend>
  <exec_depend>rosbash</exec_depend>
  <exec_depend>rviz</exec_depend>
  <!-- Recording and replaying a run (sim.launch record:=, replay.launch, scripts/replay_compare.py) -->
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rospy</exec_depend>
  <!-- RViz screenshots under a virtual display (scripts/rviz_screenshots.sh) -->
  <exec_depend>xvfb</exec_depend>
  <exec_depend>imagemagick</exec_depend>
  <exec_depend>rostopic</exec_depend>
  <!-- In a catkin workspace (README): catkin_make_isolated and the ROS_PACKAGE_PATH hook -->
  <exec_depend>catkin</exec_depend>
  <exec_depend>ros_environment</exec_depend>
  <!-- The protocol analysis (scripts/analyze_protocol.py, run by scripts/run_protocol.sh) -->
  <exec_depend>python3</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pandas</exec_depend>
  <exec_depend>python3-statsmodels</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <!-- Tests: GoogleTest, rostest and its Python nodes, the fuzz harnesses (clang + libFuzzer) -->
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>roscpp_serialization</test_depend>
  <!-- The workspace tests: a foreign roscore and rosnode, rospack -->
  <test_depend>rosnode</test_depend>
  <test_depend>rospack</test_depend>
  <test_depend>clang</test_depend>
  <test_depend>llvm</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
