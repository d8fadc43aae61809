#!/usr/bin/env python3
"""Fails if a ROS header is included anywhere in the ROS-free trees (core, sim, perception,
supervisor, C API, tools).

Debian installs ROS headers into /usr/include, so a stray include would compile silently; this
test is what keeps the algorithm core free of ROS. Usage: check_ros_free.py SOURCE_DIR
"""
import pathlib
import re
import sys

ROS_FREE = ["include/iwander_cbmpc/core", "include/iwander_cbmpc/sim", "include/iwander_cbmpc/cbmpc.h",
            "include/iwander_cbmpc/perception", "include/iwander_cbmpc/supervisor", "src/core",
            "src/supervisor", "src/sim", "src/perception", "src/capi",
            "tools", "bench"]
# Headers of ROS 1 packages as Debian ships them.
ROS_INCLUDE = re.compile(
    r'^\s*#\s*include\s*[<"](ros/|roscpp|rosconsole|tf2|tf2_ros|tf/|sensor_msgs/|geometry_msgs/|'
    r'nav_msgs/|std_msgs/|visualization_msgs/|diagnostic_|pcl_conversions|pcl_ros|'
    r'laser_geometry|message_filters|rosbag|dynamic_reconfigure|actionlib)')


def main():
    root = pathlib.Path(sys.argv[1])
    files = []
    for entry in ROS_FREE:
        path = root / entry
        if path.is_file():
            files.append(path)
        elif path.is_dir():
            files += [p for p in path.rglob("*") if p.suffix in (".h", ".hpp", ".c", ".cc", ".cpp")]
    if not files:
        print("check_ros_free: no files found under", root)
        return 1
    bad = []
    for f in files:
        for n, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
            if ROS_INCLUDE.search(line):
                bad.append(f"{f.relative_to(root)}:{n}: {line.strip()}")
    if bad:
        print("ROS includes in ROS-free code:\n  " + "\n  ".join(bad))
        return 1
    print(f"check_ros_free: {len(files)} files, no ROS include")
    return 0


if __name__ == "__main__":
    sys.exit(main())
