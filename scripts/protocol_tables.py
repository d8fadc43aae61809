#!/usr/bin/python3
"""The tables of docs/protocol.md from protocol runs (scripts/run_protocol.sh), side by side.

usage: /usr/bin/python3 scripts/protocol_tables.py DIR [DIR ...]

Each DIR is one analysed run (trials.csv, effects.csv, collisions.csv, run_info.txt and
timeseries/, as written by run_protocol.sh); its seed and cost terms are read from its
run_info.txt. Prints Markdown to stdout: collisions per condition (the paper's Table I), the
corridor figures beside the paper's, the corridor's angular energy decomposed from the 40 Hz
series, and CB-MPC - AC per condition and metric with its 95 % interval, d_z, p and the
within-subject SD. Nothing is pooled across the obstacle conditions. Needs pandas (Debian:
python3-pandas).
"""
import os
import sys

import pandas as pd

# The paper's Table I: collision events per condition, AC and CB-MPC.
PAPER_COLLISIONS = {"AC": {"corridor": 3, "45l": 4, "45r": 5, "front": 12, "none": 0},
                    "CB-MPC": {"corridor": 1, "45l": 1, "45r": 0, "front": 0, "none": 0}}
# The paper's corridor results (Sec. V), CB-MPC against AC.
PAPER_CORRIDOR = {"E_L": "-27.1 % (significant)", "W_plus": "-20.93 % (p < 0.01)",
                  "E_A": "-14.1 % (significant)", "J_mean": "no significant change",
                  "W_minus": "no significant change"}
CONDITIONS = [("corridor", "corridor", "Corridor"), ("obstacle", "none", "No obstacle"),
              ("obstacle", "front", "Front"), ("obstacle", "45r", "45° R"),
              ("obstacle", "45l", "45° L")]
COLUMNS = [("corridor", "corridor"), ("45l", "45 deg L"), ("45r", "45 deg R"), ("front", "Front"),
           ("none", "no obstacle")]
METRICS = [("E_L", "E_L"), ("W_plus", "W+"), ("E_A", "E_A"), ("J_mean", "J_mean"),
           ("W_minus", "W-")]
COST_NAMES = {"reference_deviation": "deviation", "absolute": "literal"}
YAW_DAMPING = 20.0  # D_theta of Table II [N m s/rad]: E_A / D_theta is a yaw rate


class Run:
    def __init__(self, directory):
        self.directory = directory
        info = {}
        with open(os.path.join(directory, "run_info.txt")) as f:
            for line in f:
                key, _, value = line.strip().partition(" ")
                info[key] = value
        self.seed = info["seed"]
        self.cost = COST_NAMES.get(info.get("effort_term", "absolute"), info.get("effort_term"))
        self.trials = pd.read_csv(os.path.join(directory, "trials.csv"))
        self.effects = pd.read_csv(os.path.join(directory, "effects.csv"))
        path = os.path.join(directory, "collisions.csv")
        self.collisions = pd.read_csv(path) if os.path.exists(path) else pd.DataFrame()

    def collision_cell(self, controller, condition):
        t = self.trials[(self.trials.controller == controller) &
                        (self.trials.condition == condition)]
        events = int(t.collisions.sum())
        hit = int((t.collisions > 0).sum())
        return events, hit, len(t)


def fmt(v, spec=".4g"):
    return format(v, spec)


def fmt_p(p):
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def table_collisions(runs):
    out = ["| controller | cost terms | seed | " + " | ".join(c for _, c in COLUMNS) +
           " | total |", "|" + "---|" * (len(COLUMNS) + 4)]
    seen_ac = {}
    for run in runs:
        for controller, label in (("admittance", "AC"), ("cbmpc", "CB-MPC")):
            cells = []
            total = 0
            for condition, _ in COLUMNS:
                events, hit, n = run.collision_cell(controller, condition)
                total += events
                paper = PAPER_COLLISIONS[label][condition]
                extra = f" ({hit} of {n} trials)" if hit else ""
                cells.append(f"{events} [{paper}]{extra}")
            paper_total = sum(PAPER_COLLISIONS[label].values())
            row = f"| {label} | {run.cost if label == 'CB-MPC' else 'any'} | {run.seed} | " + \
                " | ".join(cells) + f" | **{total}** [{paper_total}] |"
            if label == "AC":
                # The AC does not depend on the CB-MPC's cost terms: one row per seed, and a
                # second only if two runs of one seed disagree.
                if seen_ac.get(run.seed) == row:
                    continue
                seen_ac[run.seed] = row
            out.append(row)
    return "\n".join(out)


def corridor_time_speed(run, controller):
    t = run.trials[(run.trials.controller == controller) & (run.trials.task == "corridor")]
    return t.time_s.mean(), (t.path_length_m / t.time_s).mean()


def table_corridor(runs):
    costs = []
    for run in runs:
        if run.cost not in costs:
            costs.append(run.cost)
    out = ["| metric | " + " | ".join(f"{c} (seed " + " / ".join(
        r.seed for r in runs if r.cost == c) + ")" for c in costs) + " | paper |",
        "|" + "---|" * (len(costs) + 2)]
    for metric, label in METRICS:
        cells = []
        for cost in costs:
            values = []
            for run in runs:
                if run.cost != cost:
                    continue
                e = run.effects[(run.effects.task == "corridor") & (run.effects.metric == metric)]
                values.append(f"{e.change_pct.iloc[0]:+.1f} %")
            cells.append(" / ".join(values))
        name = "W- (magnitude)" if metric == "W_minus" else label
        out.append(f"| {name} | " + " | ".join(cells) + f" | {PAPER_CORRIDOR[metric]} |")
    cells = []
    for cost in costs:
        values = []
        for run in runs:
            if run.cost == cost:
                time_s, speed = corridor_time_speed(run, "cbmpc")
                values.append(f"{time_s:.1f} s, {speed:.2f} m/s")
        cells.append(" / ".join(values))
    ac = " / ".join("{:.1f} s, {:.2f} m/s".format(*corridor_time_speed(r, "admittance"))
                    for r in runs if r.cost == costs[0])
    out.append("| corridor time, mean speed (CB-MPC) | " + " | ".join(cells) + f" | AC: {ac} |")
    return "\n".join(out)


def rotation_figures(run, controller):
    """Per corridor trial: E_A, w = int omega^2 dt / int |omega| dt, int |omega| dt, time."""
    rows = []
    t = run.trials[(run.trials.controller == controller) & (run.trials.task == "corridor")]
    for _, trial in t.iterrows():
        path = os.path.join(run.directory, "timeseries", trial.trial_id + ".csv")
        s = pd.read_csv(path)
        dt = s.t.diff().fillna(0.0)
        rotation = (s.omega.abs() * dt).sum()
        w = (s.omega ** 2 * dt).sum() / rotation if rotation > 0 else float("nan")
        rows.append((trial.E_A, w, rotation, trial.time_s))
    df = pd.DataFrame(rows, columns=["E_A", "w", "rotation", "time"])
    return df.mean()


def table_rotation(runs):
    out = ["| controller | cost terms | seed | E_A [N m] | E_A / D_th [rad/s] | w [rad/s] | "
           "total rotation [rad] | trial time [s] |", "|---|---|---|---|---|---|---|---|"]
    done_ac = set()
    for run in runs:
        for controller, label in (("admittance", "AC"), ("cbmpc", "CB-MPC")):
            if label == "AC":
                if run.seed in done_ac:
                    continue
                done_ac.add(run.seed)
            m = rotation_figures(run, controller)
            cost = run.cost if label == "CB-MPC" else "any"
            out.append(f"| {label} | {cost} | {run.seed} | {m.E_A:.3f} | "
                       f"{m.E_A / YAW_DAMPING:.3f} | {m.w:.3f} | {m.rotation:.2f} | "
                       f"{m.time:.1f} |")
    return "\n".join(out)


def table_effects(runs, task, condition):
    out = ["| metric | cost terms | seed | AC | CB-MPC | change | diff [95 % CI] | "
           "d_z [95 % CI] | p | within-SD |", "|---|---|---|---|---|---|---|---|---|---|"]
    for metric, label in METRICS:
        for run in runs:
            e = run.effects[(run.effects.task == task) & (run.effects.condition == condition) &
                            (run.effects.metric == metric)]
            if e.empty:
                continue
            e = e.iloc[0]
            within = fmt(e.within_sd, ".3g") if pd.notna(e.within_sd) else ""
            out.append(
                f"| {label} | {run.cost} | {run.seed} | {fmt(e.AC)} | {fmt(e.CB_MPC)} | "
                f"{e.change_pct:+.1f} % | {fmt(e['diff'], '.3g')} [{fmt(e.ci_lo, '.3g')}, "
                f"{fmt(e.ci_hi, '.3g')}] | {e.d_z:.2f} [{e.d_z_lo:.2f}, {e.d_z_hi:.2f}] | "
                f"{fmt_p(e.p_paired_t)} | {within} |")
    return "\n".join(out)


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        sys.stdout.write(__doc__)
        return 0 if len(argv) >= 2 else 2
    runs = [Run(d) for d in argv[1:]]
    print("## Collisions (Table I)\n")
    print(table_collisions(runs))
    print("\n## Corridor figures beside the paper's\n")
    print(table_corridor(runs))
    print("\n## Corridor rotation, from the 40 Hz series\n")
    print(table_rotation(runs))
    print("\n## Effect sizes per condition\n")
    for task, condition, title in CONDITIONS:
        print(f"**{title}**\n")
        print(table_effects(runs, task, condition))
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
