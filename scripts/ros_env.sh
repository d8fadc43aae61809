# Sourced by the scripts: makes the build tree a ROS workspace for roslaunch and rostest
# (nodes under build/lib/iwander_cbmpc, the package in the source tree), no catkin needed.
root="${root:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
export CMAKE_PREFIX_PATH="$root/build${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export ROS_PACKAGE_PATH="$root${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}"
export ROS_HOME="${ROS_HOME:-$root/build/ros_home}"
# Debian's ROS tools run under the system interpreter, whatever python3 comes first on PATH.
export PATH="/usr/bin:$PATH"
