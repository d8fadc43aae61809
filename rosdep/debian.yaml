# rosdep keys of package.xml -> Debian 12 (bookworm) packages, in rosdep's YAML shape
# (key: {os: [packages]}). The public rosdep database is not reachable from the machines this
# package is built on, so scripts/install_deps.sh reads this map instead; with rosdep available,
# `rosdep install --from-paths . -r` with this file in a sources list does the same.
# Debian splits one ROS package into several Debian packages (C++ headers and manifest, Python
# module, executables): each key lists every part this package uses.
# One key per line, then its `debian:` list on one line (install_deps.sh reads it with awk).

# ---- build tools ------------------------------------------------------------------------------
build-essential:
  debian: [build-essential, gcc, g++]
cmake:
  debian: [cmake]
ninja-build:
  debian: [ninja-build]
pkg-config:
  debian: [pkgconf]
python3:
  debian: [python3, python3-minimal]

# ---- ROS-free libraries of the core, perception and simulator ------------------------------
eigen:
  debian: [libeigen3-dev]
nlopt:
  debian: [libnlopt-cxx-dev, libnlopt-dev]
nlohmann-json-dev:
  debian: [nlohmann-json3-dev]
libpcl-all-dev:
  debian: [libpcl-dev]
yaml-cpp:
  debian: [libyaml-cpp-dev]

# ---- ROS 1 -------------------------------------------------------------------------------------
roscpp:
  debian: [libroscpp-dev]
roscpp_serialization:
  debian: [libroscpp-core-dev]
rosout:
  debian: [rosout]
roslaunch:
  debian: [python3-roslaunch]
rosbash:
  debian: [rosbash]
rospack:
  debian: [rospack-tools]
rosnode:
  debian: [python3-rosnode]
catkin:
  debian: [catkin]
ros_environment:
  debian: [ros-environment]
rosbag:
  debian: [python3-rosbag]
rostopic:
  debian: [python3-rostopic]
xvfb:
  debian: [xvfb]
imagemagick:
  debian: [imagemagick, imagemagick-6.q16]
rospy:
  debian: [python3-rospy]
rostest:
  debian: [python3-rostest]
tf2_ros:
  debian: [libtf2-ros-dev, tf2-tools, python3-tf2-ros]
std_msgs:
  debian: [libstd-msgs-dev, python3-std-msgs]
rosgraph_msgs:
  debian: [libros-rosgraph-msgs-dev, python3-rosgraph-msgs]
geometry_msgs:
  debian: [libgeometry-msgs-dev, python3-geometry-msgs]
sensor_msgs:
  debian: [libsensor-msgs-dev, python3-sensor-msgs]
nav_msgs:
  debian: [libnav-msgs-dev, python3-nav-msgs]
visualization_msgs:
  debian: [libvisualization-msgs-dev, python3-visualization-msgs]
diagnostic_msgs:
  debian: [libdiagnostic-msgs-dev, python3-diagnostic-msgs]
diagnostic_updater:
  debian: [libdiagnostic-updater-dev]
rviz:
  debian: [rviz]

# ---- tests, fuzzing and the protocol analysis -----------------------------------------------------------
gtest:
  debian: [libgtest-dev]
python3-numpy:
  debian: [python3-numpy]
python3-scipy:
  debian: [python3-scipy]
python3-matplotlib:
  debian: [python3-matplotlib]
python3-pandas:
  debian: [python3-pandas]
python3-statsmodels:
  debian: [python3-statsmodels]
python3-yaml:
  debian: [python3-yaml]
clang:
  debian: [clang-14, libclang-rt-14-dev]  # libclang-rt: the libFuzzer and sanitizer runtimes
llvm:
  debian: [llvm-14]
