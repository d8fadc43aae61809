#!/usr/bin/env python3
"""Every executable answers --help and -h with its usage and rejects an unknown option.

usage: check_cli_help.py EXECUTABLE...

For each EXECUTABLE: `--help` and `-h` exit 0 with "usage" and the executable's name on stdout;
`--definitely-not-a-flag` exits 2 with "usage" on stderr. A ROS node (name ending in _node)
must also answer `--help __name:=x foo:=bar` (ROS remapping arguments do not get in the way).
ROS_MASTER_URI points at a closed port, so a node that contacts a master before answering
hangs into the timeout or fails. Prints one line per check; exit status 1 if any failed.
"""
import os
import subprocess
import sys

TIMEOUT_S = 20
UNKNOWN_OPTION = "--definitely-not-a-flag"


def run(exe, args, env):
    """(exit status or a description of why there is none, stdout, stderr)."""
    try:
        p = subprocess.run([exe] + args, env=env, stdin=subprocess.DEVNULL, capture_output=True,
                           text=True, errors="replace", timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return f"no exit within {TIMEOUT_S} s", "", ""
    except OSError as e:
        return f"not started ({e})", "", ""
    return p.returncode, p.stdout, p.stderr


def check(exe, args, env, status, stream, words):
    """Problems of `exe args`: exit status other than `status`, `words` missing in `stream`."""
    got, out, err = run(exe, args, env)
    if isinstance(got, str):
        return [f"expected exit status {status}, got {got}"]
    problems = []
    if got != status:
        problems.append(f"expected exit status {status}, got {got}")
    text = out if stream == "stdout" else err
    for word in words:
        if word.lower() not in text.lower():
            problems.append(f"expected {word!r} on {stream}, got {text.strip()[:200]!r}")
    return problems


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:1")
    failed = 0
    total = 0
    for exe in argv[1:]:
        name = os.path.basename(exe)
        checks = [
            (["--help"], 0, "stdout", ["usage", name]),
            (["-h"], 0, "stdout", ["usage", name]),
            ([UNKNOWN_OPTION], 2, "stderr", ["usage"]),
        ]
        if name.endswith("_node"):
            checks.append((["--help", "__name:=x", "foo:=bar"], 0, "stdout", ["usage", name]))
        for args, status, stream, words in checks:
            total += 1
            problems = check(exe, args, env, status, stream, words)
            command = " ".join([name] + args)
            if problems:
                failed += 1
                print(f"FAIL {command}: " + "; ".join(problems))
            else:
                print(f"ok   {command}: exit {status}, usage on {stream}")
    print(f"{total - failed}/{total} checks passed" + (f", {failed} FAILED" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
