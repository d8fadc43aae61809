#!/usr/bin/env bash
# The package in an ordinary catkin workspace, as a ROS 1 user puts it there: linked into
# WS/src, built and installed with Debian's `catkin_make_isolated --install` (build_type cmake in
# package.xml), then used from the install space alone: rospack finds it, rosrun runs both nodes,
# and sim.launch runs a whole trial (simulator node + controller node) to its summary.
#   test_catkin_workspace.sh SOURCE_DIR [WORKSPACE]   (default: a temporary folder, removed)
# catkin's setup.bash of a cmake-only workspace sets CMAKE_PREFIX_PATH but not
# ROS_PACKAGE_PATH; Debian's ros-environment hook derives it from the workspaces, as the ROS
# setup of a catkin workspace does.
set -euo pipefail
source_dir="$(cd "$1" && pwd)"
ws="${2:-}"
if [ -z "$ws" ]; then
  ws="$(mktemp -d)"
  trap 'rm -rf "$ws"' EXIT
fi
mkdir -p "$ws/src"
ln -sfn "$source_dir" "$ws/src/iwander_cbmpc"
export PATH="/usr/bin:$PATH"
t0=$(date +%s)
(cd "$ws" && catkin_make_isolated --install --use-ninja -q --cmake-args -DCMAKE_BUILD_TYPE=Release \
  -DIWANDER_BUILD_TESTS=OFF) > "$ws/catkin_make_isolated.log" 2>&1 ||
  { tail -40 "$ws/catkin_make_isolated.log"; echo "catkin_make_isolated failed" >&2; exit 1; }
echo "catkin_make_isolated --install: $(( $(date +%s) - t0 )) s"

install="$ws/install_isolated"
# A fresh shell with only the workspace's setup, as a user's terminal would have.
env -i HOME="$ws" PATH=/usr/bin:/bin TERM=dumb INSTALL="$install" bash -c '
  set -eo pipefail
  source "$INSTALL/setup.bash"  # reads unset variables: -u only after it
  source /etc/catkin/profile.d/1.ros_package_path.sh
  set -u
  export ROS_HOSTNAME=localhost ROS_HOME="$HOME/ros_home"
  found="$(rospack find iwander_cbmpc)"
  [ "$found" = "$INSTALL/share/iwander_cbmpc" ] || { echo "rospack found $found" >&2; exit 1; }
  for node in cbmpc_controller_node cbmpc_simulator_node; do
    resolved="$(rosrun --prefix echo iwander_cbmpc "$node")"
    [ "$resolved" = "$INSTALL/lib/iwander_cbmpc/$node" ] || { echo "rosrun: $resolved" >&2; exit 1; }
    rosrun iwander_cbmpc "$node" --help | grep -q "usage: $node"
    echo "rosrun iwander_cbmpc $node: $resolved"
  done
  port=$(python3 -c "import socket; s = socket.socket(); s.bind((\"127.0.0.1\", 0)); print(s.getsockname()[1])")
  summary="$HOME/summary.txt"
  roslaunch -p "$port" iwander_cbmpc sim.launch world:=ab_front speed_up:=2 \
    headless:=true exit_when_done:=true timeout:=60 summary_file:="$summary" > "$HOME/sim.log" 2>&1 ||
    { tail -30 "$HOME/sim.log"; exit 1; }
  [ -s "$summary" ] || { echo "sim.launch wrote no summary" >&2; tail -30 "$HOME/sim.log"; exit 1; }
  echo "sim.launch from the install space: $(cat "$summary")"
  grep -q "reached=yes" "$summary" && grep -q "collisions=0 " "$summary"
'
