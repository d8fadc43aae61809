#!/usr/bin/env python3
"""Every argument a launch file declares (an <arg> with a default, the ones a user may set)
carries a doc= that `roslaunch --ros-args` prints; an <arg> passed into an <include> is a
value, not a declaration, and is not checked.

    check_launch_docs.py PACKAGE_ROOT
"""
import pathlib
import sys
import xml.etree.ElementTree as ET


def undocumented(path):
    root = ET.parse(path).getroot()
    return [arg.get("name") for arg in root.findall("arg")
            if arg.get("default") is not None and not (arg.get("doc") or "").strip()]


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    launch_files = sorted(pathlib.Path(sys.argv[1], "launch").glob("*.launch"))
    if not launch_files:
        print("no launch files under %s/launch" % sys.argv[1])
        return 1
    failed = 0
    for path in launch_files:
        missing = undocumented(path)
        for name in missing:
            print("%s: <arg name=\"%s\"> has no doc=" % (path.name, name))
        failed += len(missing)
        print("%s: %d argument(s) checked" % (path.name, len(ET.parse(path).getroot().findall("arg"))))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
