#!/usr/bin/env python3
"""Every argument a launch file declares (an <arg> with a default, the ones a user may set)
carries a doc= that `roslaunch --ros-args` prints, and none has an empty default, which
`roslaunch --ros-args` lists under "Required Arguments" (say "none" and map it in the file). An
<arg> passed into an <include> is a value, not a declaration, and is not checked.

    check_launch_docs.py PACKAGE_ROOT
"""
import pathlib
import sys
import xml.etree.ElementTree as ET


def problems(path):
    root = ET.parse(path).getroot()
    found = []
    for arg in root.findall("arg"):
        default = arg.get("default")
        if default is None:
            continue
        if not (arg.get("doc") or "").strip():
            found.append("<arg name=\"%s\"> has no doc=" % arg.get("name"))
        if default == "":
            found.append("<arg name=\"%s\"> has an empty default (listed as required)"
                         % arg.get("name"))
    return found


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
        found = problems(path)
        for problem in found:
            print("%s: %s" % (path.name, problem))
        failed += len(found)
        print("%s: %d argument(s) checked" % (path.name, len(ET.parse(path).getroot().findall("arg"))))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
