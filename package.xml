<?xml version="1.0"?>
<package format="3">
  <name>iwander_cbmpc</name>
  <version>0.2.0</version>
  <description>
    Safety-constrained MPC for the I-WANDER omnidirectional trunk-support walker: an admittance
    reference from the user's wrench, tracked by an MPC whose control barrier functions on the
    four footprint faces keep every LiDAR point outside the robot over a 2 s horizon.
    ROS-free core (Eigen, NLopt SLSQP), C API, ROS 1 nodes.
  </description>
  <maintainer email="iwander-cbmpc@example.org">iwander_cbmpc developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>cmake</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_depend>nlopt</build_depend>
  <build_depend>nlohmann-json-dev</build_depend>
  <test_depend>gtest</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
