#!/usr/bin/python3
"""End to end: cbmpc_protocol --quick, then scripts/analyze_protocol.py on its output.

usage: test_protocol_quick.py CBMPC_PROTOCOL SOURCE_DIR WORK_DIR

Runs the quick fixture (2 subjects, obstacle task: 16 trials) twice, with 2 jobs and with 1 job,
and checks that
  - the tool exits 0, prints progress lines and the Table I layout;
  - subjects.csv, trials.csv, timing.csv and one time series per trial exist;
  - trials.csv of both runs agree row by row, except rows of trials in which a CB-MPC solve ran
    into the wall-clock budget in either run (timing.csv budget_steps > 0: the clock, not the
    plan, decided those; see sim/protocol.h);
  - the analysis exits 0 and writes report.md with the collision table and the PNG figures.
"""
import csv
import os
import shutil
import subprocess
import sys


def fail(message):
    print("FAIL:", message)
    sys.exit(1)


def run(cmd, timeout=120):
    print("+", " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout)
    print(p.stdout)
    if p.returncode != 0:
        fail(f"exit status {p.returncode}: {' '.join(cmd)}")
    return p.stdout


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    tool, source, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    one, two = os.path.join(work, "jobs2"), os.path.join(work, "jobs1")
    out = run([tool, "--quick", "--jobs", "2", "--out", one])
    if "[ 16/16]" not in out:
        fail("no progress line for the last of the 16 trials")
    if "ETA" not in out or "Collisions per condition" not in out or "45 L" not in out:
        fail("progress or the collision table is missing from the output")
    run([tool, "--quick", "--jobs", "1", "--out", two])

    for d in (one, two):
        for name in ("subjects.csv", "trials.csv", "timing.csv", "collisions.csv",
                     "run_info.txt"):
            if not os.path.isfile(os.path.join(d, name)):
                fail(f"{name} missing in {d}")
    trials = read_rows(os.path.join(one, "trials.csv"))
    if len(trials) != 16:
        fail(f"{len(trials)} trials, expected 16")
    if len(read_rows(os.path.join(one, "subjects.csv"))) != 2:
        fail("subjects.csv should have 2 subjects")
    for t in trials:
        series = os.path.join(one, "timeseries", t["trial_id"] + ".csv")
        if not os.path.isfile(series):
            fail(f"time series missing: {series}")
        if t["error"]:
            fail(f"trial {t['trial_id']} failed: {t['error']}")
    with open(os.path.join(one, "timeseries", trials[0]["trial_id"] + ".csv")) as f:
        header = f.readline().strip()
    if header != ("t,x,y,theta,vx,vy,omega,cmd_vx,cmd_vy,cmd_omega,fx,fy,tau,clearance,slack,"
                  "active_faces,solve_ms,fallback,guard"):
        fail(f"time series header: {header}")

    # Reproducibility: 1 vs 2 jobs, row by row, trials cut by the clock excepted.
    def clock_cut(d):
        return {r["trial_id"] for r in read_rows(os.path.join(d, "timing.csv"))
                if int(r["budget_steps"]) > 0}
    excluded = clock_cut(one) | clock_cut(two)
    with open(os.path.join(one, "trials.csv")) as f:
        lines_one = f.read().splitlines()
    with open(os.path.join(two, "trials.csv")) as f:
        lines_two = f.read().splitlines()
    if len(lines_one) != len(lines_two) or lines_one[0] != lines_two[0]:
        fail("trials.csv of the two runs differ in shape")
    compared = 0
    for a, b in zip(lines_one[1:], lines_two[1:]):
        tid = a.split(",", 1)[0]
        if tid in excluded:
            continue
        compared += 1
        if a != b:
            fail(f"trials.csv differs for {tid}:\n  {a}\n  {b}")
    print(f"reproducible: {compared} rows identical, {len(excluded)} clock-cut rows skipped")
    if compared < 8:
        fail("fewer than 8 rows could be compared (every AC row is clock-free)")

    run(["/usr/bin/python3", os.path.join(source, "scripts", "analyze_protocol.py"), one])
    report = os.path.join(one, "report.md")
    if not os.path.isfile(report):
        fail("report.md missing")
    with open(report) as f:
        text = f.read()
    for needle in ("## Collisions (Table I)", "| Controller | Corridor | 45° L | 45° R | Front |",
                   "| AC |", "| CB-MPC |", "[24]", "n too small"):
        if needle not in text:
            fail(f"report.md lacks {needle!r}")
    pngs = [n for n in os.listdir(one) if n.endswith(".png")]
    for name in ("fig_obstacle_metrics.png", "fig_trajectories_obstacle.png"):
        if name not in pngs:
            fail(f"{name} missing (have {pngs})")
    for name in pngs:
        with open(os.path.join(one, name), "rb") as f:
            if f.read(8) != b"\x89PNG\r\n\x1a\n":
                fail(f"{name} is not a PNG")
        if f"]({name})" not in text:
            fail(f"report.md does not link {name}")
    print("OK")


if __name__ == "__main__":
    main()
