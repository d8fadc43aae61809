#!/usr/bin/env bash
# The ROS tests on a machine whose hostname does not resolve, beside a ROS master that is already
# running on the default port (11311) and named by ROS_MASTER_URI: runs the given CTest entries
# of BUILD_DIR again (the same commands and environment CTest gives them) inside a UTS namespace
# with an unresolvable hostname, with a foreign roscore up; they must pass, and the foreign
# master must end with no node of theirs on it.
#   test_network_independence.sh BUILD_DIR CTEST_REGEX
# Needs root (unshare --uts) and must not itself run inside the namespace it makes.
set -euo pipefail
build="$1"
regex="$2"
if [ "${IWANDER_IN_NAMESPACE:-0}" != 1 ]; then
  exec unshare --uts env IWANDER_IN_NAMESPACE=1 "$0" "$@"
fi

hostname "iwander-unresolvable-$$"
if getent hosts "$(hostname)" > /dev/null; then
  echo "test_network_independence: $(hostname) resolves; this test would prove nothing" >&2
  exit 1
fi
echo "hostname $(hostname): does not resolve"

export PATH="/usr/bin:$PATH" ROS_HOME
ROS_HOME="$(mktemp -d)"
trap 'kill "$roscore_pid" 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$ROS_HOME"' EXIT
# The foreign master: reachable through localhost only, as another user's roscore would be.
ROS_HOSTNAME=localhost roscore -p 11311 > "$ROS_HOME/roscore.log" 2>&1 &
roscore_pid=$!
export ROS_MASTER_URI=http://localhost:11311
unset ROS_HOSTNAME ROS_IP
for _ in $(seq 100); do
  ROS_HOSTNAME=localhost rosnode list > /dev/null 2>&1 && break
  sleep 0.2
done
ROS_HOSTNAME=localhost rosnode list > /dev/null || { echo "the foreign roscore did not start" >&2; exit 1; }

status=0
(cd "$build" && ctest --output-on-failure -R "$regex") || status=1
nodes="$(ROS_HOSTNAME=localhost rosnode list)"
echo "nodes on the foreign master afterwards: $nodes"
if [ "$nodes" != "/rosout" ]; then
  echo "test_network_independence: a test used the foreign master" >&2
  status=1
fi
exit "$status"
