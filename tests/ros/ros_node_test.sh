#!/usr/bin/env bash
# The ROS node against a real roscore (issue 19): a master on a free port,
# agronav_ros on the default model, and frame_publisher_check publishing 30
# real field frames, each once the record of the one before came back (and
# two malformed messages first); every frame must give a record and the node
# must still run at the end.
#   ros_node_test.sh AGRONAV_ROS FRAME_PUBLISHER_CHECK FRAMES_DIR
set -euo pipefail
node_bin=$1 check_bin=$2 frames=$3
if [ ! -d "$frames" ]; then
  echo "SKIP: no field frames at $frames"
  exit 77
fi
work=$(mktemp -d)
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_HOSTNAME=127.0.0.1 ROS_HOME=$work ROS_LOG_DIR=$work/log
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
roscore -p "$port" >"$work/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do rostopic list >/dev/null 2>&1 && break; sleep 0.2; done
rostopic list >/dev/null 2>&1 || { echo "roscore did not start"; cat "$work/roscore.log"; exit 1; }
"$node_bin" _threads:=2 _tracking/mode:=on >"$work/node.log" 2>&1 &
node_pid=$!
pids+=($node_pid)
status=0
"$check_bin" "$frames" 30 || status=$?
if ! kill -0 "$node_pid" 2>/dev/null; then
  echo "agronav_ros is gone:"; cat "$work/node.log"; exit 1
fi
grep "image skipped" "$work/node.log" || { echo "the malformed messages were not logged:"; cat "$work/node.log"; status=1; }
[ "$status" -eq 0 ] || cat "$work/node.log"
exit "$status"
