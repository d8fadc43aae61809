#!/usr/bin/python3
"""scripts/analyze_protocol.py on synthetic, degenerate protocol outputs.

usage: test_analyze_protocol.py SOURCE_DIR WORK_DIR

Fixtures (no time series, no timing.csv, no run_info.txt: the script must cope):
  tiny      2 subjects, both tasks: every test must say "n too small" instead of a p-value;
  flat      4 subjects, every metric identical across controllers and conditions: the tests
            must say "no variance" / "no difference", not crash or print NaN p-values;
  effect    6 subjects, CB-MPC with 20 % less E_L in the corridor: the ANOVA must find it;
  one-ctrl  3 subjects, AC only: "one level only".
"""
import csv
import os
import re
import shutil
import subprocess
import sys

HEADER = ("trial_id,subject,controller,task,condition,world,direction,repetition,block,position,"
          "seed,E_L,E_A,J_mean,W_plus,W_minus,collisions,reached_goal,time_s,path_length_m,"
          "rotation_rad,min_clearance_m,max_slack,fallbacks,final_distance_m,error").split(",")


def fail(message):
    print("FAIL:", message)
    sys.exit(1)


def fixture(directory, subjects, controllers=("admittance", "cbmpc"), value=None):
    """value(subject, controller, condition, k) -> dict of metric overrides."""
    os.makedirs(directory)
    rows = []
    for s in range(1, subjects + 1):
        pos = 0
        for c in controllers:
            cells = [("corridor", "corridor", d, r) for d in ("forward", "reverse")
                     for r in (1, 2)]
            cells += [("obstacle", cond, "forward", 1) for cond in ("none", "front", "45r", "45l")]
            for k, (task, cond, direction, rep) in enumerate(cells):
                pos += 1
                m = {"E_L": 30.0, "E_A": 5.0, "J_mean": 7.0, "W_plus": 29.0, "W_minus": -0.5}
                if value:
                    m.update(value(s, c, cond, k))
                world = "u_corridor" if task == "corridor" else f"ab_{cond}"
                rows.append({
                    "trial_id": f"s{s:02d}_{c}_{cond}_{direction}_r{rep}", "subject": s,
                    "controller": c, "task": task, "condition": cond, "world": world,
                    "direction": direction, "repetition": rep, "block": 1, "position": pos,
                    "seed": 1000 * s + pos, **m,
                    "collisions": 1 if (c == "admittance" and cond == "front") else 0,
                    "reached_goal": 1, "time_s": 20.0, "path_length_m": 5.0,
                    "rotation_rad": 1.0, "min_clearance_m": "inf" if cond == "none" else 0.1,
                    "max_slack": 0, "fallbacks": 0, "final_distance_m": 0.1, "error": ""})
    with open(os.path.join(directory, "trials.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=HEADER)
        w.writeheader()
        w.writerows(rows)


def analyze(source, directory):
    p = subprocess.run(["/usr/bin/python3", os.path.join(source, "scripts", "analyze_protocol.py"),
                        directory], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=120)
    print(p.stdout)
    if p.returncode != 0:
        fail(f"analyze_protocol.py exited {p.returncode} on {directory}")
    with open(os.path.join(directory, "report.md")) as f:
        report = f.read()
    with open(os.path.join(directory, "stats.csv")) as f:
        stats = list(csv.DictReader(f))
    if "## Collisions (Table I)" not in report or "| AC |" not in report:
        fail(f"no collision table in {directory}/report.md")
    for name in ("fig_corridor_energy_jerk.png", "fig_corridor_work.png",
                 "fig_obstacle_metrics.png"):
        if not os.path.isfile(os.path.join(directory, name)):
            fail(f"{name} missing in {directory}")
    if re.search(r"\bnan\b", report, re.IGNORECASE):
        fail(f"NaN printed in {directory}/report.md")
    return report, stats


def main():
    source, work = sys.argv[1:3]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    d = os.path.join(work, "tiny")
    fixture(d, 2, value=lambda s, c, cond, k: {"E_L": 30.0 + s + (2.0 if c == "cbmpc" else 0.0)})
    report, stats = analyze(source, d)
    for r in stats:
        if r["status"] == "ok" or not r["status"].startswith("n too small"):
            fail(f"tiny: expected 'n too small', got {r}")
    if "n too small" not in report:
        fail("tiny: report lacks 'n too small'")

    d = os.path.join(work, "flat")
    fixture(d, 4)
    report, stats = analyze(source, d)
    for r in stats:
        if r["status"] == "ok" or r["p"] not in ("", None):
            fail(f"flat: a test on identical values gave a result: {r}")
    if "no variance" not in report or "n too small" not in report:  # Wilcoxon needs n >= 6
        fail("flat: report lacks 'no variance' / 'n too small'")

    d = os.path.join(work, "effect")
    fixture(d, 6, value=lambda s, c, cond, k: {
        "E_L": (24.0 if c == "cbmpc" else 30.0) * (1.0 + 0.03 * s + 0.01 * (k % 3))})
    report, stats = analyze(source, d)
    row = [r for r in stats if r["task"] == "corridor" and r["metric"] == "E_L"
           and r["effect"].startswith("controller (AnovaRM")][0]
    if row["status"] != "ok" or not float(row["p"]) < 0.01:
        fail(f"effect: the 20 % E_L reduction was not found: {row}")
    if "| -20.0 % |" not in report:
        fail("effect: the percent change of E_L is not about -20 %")
    with open(os.path.join(d, "effects.csv")) as f:
        effects = list(csv.DictReader(f))
    conds = sorted({r["condition"] for r in effects})
    if conds != ["45l", "45r", "corridor", "front", "none"]:
        fail(f"effect: effects.csv must have one block per condition, got {conds}")
    el = [r for r in effects if r["condition"] == "corridor" and r["metric"] == "E_L"][0]
    if not (float(el["ci_hi"]) < 0.0 and float(el["d_z_hi"]) < 0.0 and el["status"] == "ok"):
        fail(f"effect: the E_L reduction's interval must exclude 0: {el}")
    if not float(el["ci_lo"]) < float(el["diff"]) < float(el["ci_hi"]):
        fail(f"effect: the difference must lie inside its interval: {el}")
    if not float(el["within_sd"]) > 0.0:
        fail(f"effect: the corridor's repeated trials must give a within-subject SD: {el}")
    ea = [r for r in effects if r["condition"] == "front" and r["metric"] == "E_A"][0]
    if ea["status"] != "no variance":
        fail(f"effect: equal E_A at Front must say 'no variance': {ea}")
    if "## Effect sizes per condition" not in report:
        fail("effect: the report lacks the effect-size section")

    d = os.path.join(work, "one_controller")
    fixture(d, 3, controllers=("admittance",))
    report, stats = analyze(source, d)
    if not any(r["status"] == "one level only" for r in stats):
        fail("one controller: expected 'one level only'")
    print("OK")


if __name__ == "__main__":
    main()
