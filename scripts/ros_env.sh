# Sourced by the scripts, and by a user who runs roslaunch or rosrun by hand from a built tree
# (`source scripts/ros_env.sh`): makes build/ a ROS workspace without catkin. The nodes are in
# build/lib/iwander_cbmpc (found through CMAKE_PREFIX_PATH and build/.catkin), the package in
# build/share/iwander_cbmpc (manifest and links to launch/, config/, rviz/).
# Nodes talk to each other through localhost, so a machine whose hostname does not resolve
# works; ROS_HOSTNAME and ROS_MASTER_URI already set are kept. IWANDER_BUILD_DIR: another build
# folder (default build/).
root="${root:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
build="${IWANDER_BUILD_DIR:-$root/build}"
export CMAKE_PREFIX_PATH="$build${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export ROS_PACKAGE_PATH="$build/share${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}"
export ROS_HOME="${ROS_HOME:-$build/ros_home}"
if [ -z "${ROS_IP:-}" ]; then export ROS_HOSTNAME="${ROS_HOSTNAME:-localhost}"; fi
# Debian's ROS tools run under the system interpreter, whatever python3 comes first on PATH.
export PATH="/usr/bin:$PATH"
