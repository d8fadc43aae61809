#!/usr/bin/python3
"""Plays a recorded run back on its own clock for replay.launch: rosbag play --clock, on a copy
of the bag whose messages are timed by their header stamps.

A bag stores each message at the time the recorder received it. In the simulator the scans of
a tick are published before the clock reaches the tick, and a recorder on a busy machine
receives them in bursts: played back on those receipt times, the controller saw scans 0.15 to
0.26 s old and stamps 0.07 s in the future, and braked on its watchdog where the recorded run
had planned. Timed by their stamps, the messages reach the replayed controller when they were
measured, as on the walker. Messages without a header (cmd_vel) and /tf_static keep their
receipt times; /tf takes its first transform's stamp.

    replay_player.py BAG [rosbag play arguments ...]
"""
import os
import subprocess
import sys
import tempfile

import rosbag


def stamp_of(topic, msg, received):
    if topic == "/tf_static":
        return received
    if topic == "/tf":
        return msg.transforms[0].header.stamp if msg.transforms else received
    header = getattr(msg, "header", None)
    if header is not None and header.stamp.to_sec() > 0.0:
        return header.stamp
    return received


def restamp(source, target):
    with rosbag.Bag(source) as bag, rosbag.Bag(target, "w") as out:
        for topic, msg, received in bag.read_messages():
            out.write(topic, msg, stamp_of(topic, msg, received))


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("__")]  # roslaunch's __name:=, __log:=
    if not args:
        print(__doc__)
        return 2
    source, play_args = args[0], args[1:]
    folder = tempfile.mkdtemp(prefix="replay_")
    target = os.path.join(folder, "restamped.bag")
    restamp(source, target)
    try:
        return subprocess.call(["rosbag", "play", "--clock"] + play_args + [target] +
                               [a for a in sys.argv[1:] if a.startswith("__name")])
    finally:
        os.remove(target)
        os.rmdir(folder)


if __name__ == "__main__":
    sys.exit(main())
