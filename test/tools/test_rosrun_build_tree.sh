#!/usr/bin/env bash
# rosrun and roslaunch from the build tree, as scripts/ros_env.sh sets it up for a user: both
# nodes resolve to BUILD_DIR/lib/iwander_cbmpc and answer --help through rosrun, and roslaunch
# resolves the same node (no master needed for these). Then, with a master of its own, the
# simulator started through rosrun with a bad parameter exits 1 and says why on stderr.
#   test_rosrun_build_tree.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
export IWANDER_BUILD_DIR="$1"
root="$2"
# shellcheck source=../../scripts/ros_env.sh
source "$root/scripts/ros_env.sh"
ROS_HOME="$(mktemp -d)"
trap 'kill "${roscore_pid:-}" 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$ROS_HOME"' EXIT
export ROS_MASTER_URI=http://127.0.0.1:1  # nothing listens: --help must not need a master

for node in cbmpc_controller_node cbmpc_simulator_node; do
  expected="$IWANDER_BUILD_DIR/lib/iwander_cbmpc/$node"
  resolved="$(rosrun --prefix echo iwander_cbmpc "$node")"
  if [ "$resolved" != "$expected" ]; then
    echo "rosrun resolved $node to '$resolved', expected $expected" >&2
    exit 1
  fi
  help="$(rosrun iwander_cbmpc "$node" --help)"
  case "$help" in
    *"usage: $node"*) echo "rosrun iwander_cbmpc $node --help: ok" ;;
    *) echo "rosrun iwander_cbmpc $node --help printed: $help" >&2; exit 1 ;;
  esac
done
args="$(roslaunch --args /cbmpc_controller iwander_cbmpc robot.launch)"
case "$args" in
  "$IWANDER_BUILD_DIR/lib/iwander_cbmpc/cbmpc_controller_node "*) echo "roslaunch: $args" ;;
  *) echo "roslaunch resolved the controller to: $args" >&2; exit 1 ;;
esac

port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://localhost:$port"
roscore -p "$port" > "$ROS_HOME/roscore.log" 2>&1 &
roscore_pid=$!
for _ in $(seq 100); do rosnode list > /dev/null 2>&1 && break; sleep 0.2; done
status=0
err="$(rosrun iwander_cbmpc cbmpc_simulator_node _world:="$root/config/worlds/ab_front.yaml" \
  _user:=nonsense 2>&1 > /dev/null)" || status=$?
case "$status:$err" in
  "1:"*"~user must be blindfolded or sighted, got 'nonsense'"*) echo "bad parameter: exit 1, $err" ;;
  *) echo "simulator with ~user nonsense: exit $status, stderr '$err'" >&2; exit 1 ;;
esac
# A typo and a wrong type are refused too, by name (parameter_table.h), not silently defaulted.
for case in "_speedup:=2|~speedup: unknown parameter" "_timeout_s:=soon|~timeout_s: expected a number" \
            "_footprint/half_width:=-0.4|~footprint.half_width: is -0.4"; do
  arg="${case%%|*}"; expected="${case#*|}"
  # Each run under its own name: rosrun's _key:= parameters stay on the master after it exits.
  run=$((${run:-0} + 1))
  status=0
  err="$(rosrun iwander_cbmpc cbmpc_simulator_node __name:=bad_parameter_$run \
    _world:="$root/config/worlds/ab_front.yaml" "$arg" 2>&1 > /dev/null)" || status=$?
  case "$status:$err" in
    "1:"*"$expected"*) echo "simulator $arg: exit 1, $expected" ;;
    *) echo "simulator with $arg: exit $status, stderr '$err'" >&2; exit 1 ;;
  esac
done
