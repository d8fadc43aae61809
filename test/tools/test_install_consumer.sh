#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, then configures, builds and runs a tiny
# downstream project that find_package()s it: proves the exported CMake config, the namespaced
# targets and the install rules. Usage: test_install_consumer.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"
source="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/share/iwander_cbmpc/package.xml"
test -x "$work/prefix/lib/iwander_cbmpc/cbmpc_solve_instances"
cmake -S "$source/test/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/consumer" > "$work/build.log"
LD_LIBRARY_PATH="$work/prefix/lib:${LD_LIBRARY_PATH:-}" "$work/consumer/consumer_c"
"$work/consumer/consumer_cpp"

# The ROS layout: roslaunch resolves the installed node from the install space alone.
if [ -x "$work/prefix/lib/iwander_cbmpc/cbmpc_controller_node" ]; then
  test -f "$work/prefix/.catkin"
  test -f "$work/prefix/share/iwander_cbmpc/launch/robot.launch"
  args="$(CMAKE_PREFIX_PATH="$work/prefix" ROS_PACKAGE_PATH="$work/prefix/share" \
    ROS_HOME="$work/ros_home" PATH="/usr/bin:$PATH" \
    roslaunch --args /cbmpc_controller iwander_cbmpc robot.launch)"
  echo "roslaunch from the install: $args"
  case "$args" in
    *"$work/prefix/lib/iwander_cbmpc/cbmpc_controller_node "*) ;;
    *) echo "roslaunch did not resolve the installed node"; exit 1 ;;
  esac
  # rosrun from the install space: both nodes resolve there and answer --help without a master.
  for node in cbmpc_controller_node cbmpc_simulator_node; do
    run() {
      CMAKE_PREFIX_PATH="$work/prefix" ROS_PACKAGE_PATH="$work/prefix/share" ROS_HOME="$work/ros_home" \
        ROS_MASTER_URI=http://127.0.0.1:1 PATH="/usr/bin:$PATH" rosrun "$@"
    }
    resolved="$(run --prefix echo iwander_cbmpc "$node")"
    [ "$resolved" = "$work/prefix/lib/iwander_cbmpc/$node" ] ||
      { echo "rosrun resolved $node to '$resolved'"; exit 1; }
    run iwander_cbmpc "$node" --help | grep -q "usage: $node" ||
      { echo "rosrun iwander_cbmpc $node --help gave no usage"; exit 1; }
    echo "rosrun from the install: $resolved --help ok"
  done
fi
