#!/usr/bin/python3
"""Analysis of a simulated protocol run (tools/cbmpc_protocol), as in the paper Sec. IV-C/V.

usage: /usr/bin/python3 scripts/analyze_protocol.py DIR [--worlds-dir DIR] [--trajectory-subject N]

Reads DIR/trials.csv (and, when present, subjects.csv, timing.csv, collisions.csv, run_info.txt and
timeseries/<trial_id>.csv) and writes into DIR:
  report.md                      the results beside the paper's, linking the figures below
  subject_means.csv              per-subject means per controller, task and condition
  stats.csv                      every test: task, metric, effect, n, statistic, p, status
  effects.csv                    per task condition and metric: CB-MPC - AC with its 95 % CI,
                                 Cohen's d_z with its CI, paired t p, within-subject SD
  fig_corridor_energy_jerk.png   E_A, E_L, J_mean boxplots AC vs CB-MPC (the paper's Fig. 3,
                                 label fig:results)
  fig_corridor_work.png          W+, W- boxplots (the paper's Fig. 4, fig:results_2, without
                                 NASA-TLX, which has no simulated counterpart)
  fig_obstacle_metrics.png       the same five metrics per obstacle condition (no paper figure)
  fig_trajectories_corridor.png  corridor paths with footprints every ~1 s, both controllers
  fig_trajectories_obstacle.png  A-to-B paths per condition, both controllers (the paper's
                                 Fig. 2 b, c, label fig:exp set up)

Statistics, as in the paper: repeated-measures ANOVA with a within-subject design (statsmodels
AnovaRM) on the per-subject means; corridor: factor controller; obstacle task: controller x
condition. The paper used the Wilcoxon signed-rank test only for the NASA-TLX questionnaire,
which a simulation cannot answer; the Wilcoxon tests here (on the corridor per-subject means)
are a supplementary non-parametric check and are labelled so. A test that cannot run says why
("n too small", "no variance", ...) instead of giving a p-value. Needs numpy, scipy, pandas,
statsmodels and matplotlib (Debian: python3-numpy python3-scipy python3-pandas
python3-statsmodels python3-matplotlib); python3-yaml is used for the world files when present.
"""
import argparse
import math
import os
import re
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402
from scipy import stats  # noqa: E402

try:
    from statsmodels.stats.anova import AnovaRM
except ImportError:  # pragma: no cover - reported in the report instead
    AnovaRM = None

METRICS = [  # column, label, unit
    ("E_A", "Angular energy $E_A$", "N m"),
    ("E_L", "Linear energy $E_L$", "N"),
    ("J_mean", "Mean jerk $J_{mean}$", "m/s$^3$"),
    ("W_plus", "Positive work $W^+$", "N"),
    ("W_minus", "Negative work $W^-$", "N"),
]
PLAIN = {"E_A": "E_A", "E_L": "E_L", "J_mean": "J_mean", "W_plus": "W+", "W_minus": "W-"}
CONTROLLERS = ["admittance", "cbmpc"]
CONTROLLER_LABEL = {"admittance": "AC", "cbmpc": "CB-MPC"}
COLOURS = {"admittance": "#e8822a", "cbmpc": "#2a7ab8"}
CONDITIONS = ["none", "front", "45r", "45l"]
CONDITION_LABEL = {"corridor": "Corridor", "none": "No obstacle", "front": "Front",
                   "45r": "45° R", "45l": "45° L"}
# The paper's Table I (collisions) and Sec. V (corridor changes of CB-MPC w.r.t. AC).
PAPER_COLLISIONS = {"admittance": {"corridor": 3, "45l": 4, "45r": 5, "front": 12, "none": 0},
                    "cbmpc": {"corridor": 1, "45l": 1, "45r": 0, "front": 0, "none": 0}}
PAPER_CORRIDOR = {
    "E_A": "-14.1 % (significant)",
    "E_L": "-27.1 % (significant)",
    "J_mean": "no significant change",
    "W_plus": "-20.93 % (significant, p < 0.01)",
    "W_minus": "almost the same, non-significant increase",
}
MIN_N_ANOVA = 3      # below this the error term has < 2 degrees of freedom
MIN_N_WILCOXON = 6   # smallest n at which a two-sided exact p < 0.05 is possible
FOOTPRINT = (0.9, 0.8)  # L, W [m] (paper Sec. II)


# ---- input ---------------------------------------------------------------------------------
def read_run_info(directory):
    info = {}
    path = os.path.join(directory, "run_info.txt")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                parts = line.split(None, 1)
                if len(parts) == 2:
                    info[parts[0]] = parts[1].strip()
    return info


def read_optional_csv(directory, name):
    path = os.path.join(directory, name)
    if not os.path.exists(path):
        return None
    try:
        return pd.read_csv(path)
    except pd.errors.EmptyDataError:
        return None


def parse_world_yaml(path):
    """The world file as a dict: python3-yaml when installed, else a reader for the subset the
    world files use (top-level "key: value" lines, flow lists and "- {flow map}" entries)."""
    with open(path) as f:
        text = f.read()
    try:
        import yaml
        return yaml.safe_load(text)
    except ImportError:
        pass
    out, key = {}, None
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].rstrip()
        if not line.strip():
            continue
        if not raw.startswith(" ") and ":" in line:
            key, value = line.split(":", 1)
            key, value = key.strip(), value.strip()
            out[key] = _flow(value) if value else []
        elif line.strip().startswith("- ") and key is not None:
            out[key].append(_flow(line.strip()[2:]))
    return out


def _flow(text):
    text = text.strip()
    if text.startswith("{") or text.startswith("["):
        # Quote the bare keys and words, then let Python read the literal.
        quoted = re.sub(r"([A-Za-z_][A-Za-z_0-9]*)", r'"\1"', text)
        quoted = quoted.replace(":", ": ")
        import ast
        return ast.literal_eval(quoted)
    try:
        return float(text)
    except ValueError:
        return text


def obstacle_patches(world):
    """Matplotlib artists (as (kind, data)) for the obstacles of a world dict."""
    shapes = []
    for o in world.get("obstacles") or []:
        kind = o.get("type")
        if kind == "box":
            cx, cy = o["center"]
            sx, sy = o["size"]
            yaw = float(o.get("yaw", 0.0))
            shapes.append(("poly", rectangle(cx, cy, yaw, sx, sy)))
        elif kind == "circle":
            shapes.append(("circle", (o["center"][0], o["center"][1], o["radius"])))
        elif kind == "polygon":
            shapes.append(("poly", np.array(o["points"], dtype=float)))
        elif kind == "wall":
            a, b = np.array(o["from"], float), np.array(o["to"], float)
            t = float(o.get("thickness", 0.0))
            if t > 0:
                d = b - a
                n = np.array([-d[1], d[0]]) / np.linalg.norm(d) * t / 2
                shapes.append(("poly", np.array([a + n, b + n, b - n, a - n])))
            else:
                shapes.append(("line", np.array([a, b])))
    return shapes


def rectangle(cx, cy, theta, length, width):
    c, s = math.cos(theta), math.sin(theta)
    a, b = length / 2, width / 2
    corners = np.array([[a, b], [-a, b], [-a, -b], [a, -b]])
    rot = np.array([[c, -s], [s, c]])
    return corners @ rot.T + np.array([cx, cy])


# ---- statistics ----------------------------------------------------------------------------
def fmt_p(p):
    if p is None or not np.isfinite(p):
        return "n/a"
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def stars(p):
    if p is None or not np.isfinite(p):
        return ""
    return "**" if p < 0.01 else ("*" if p < 0.05 else "n.s.")


def rm_anova(data, metric, within):
    """AnovaRM on one value per subject and cell; returns {effect: result dict}."""
    effects = within if len(within) == 1 else within + [":".join(within)]
    blank = {e: {"n": 0, "F": None, "p": None, "df": "", "status": ""} for e in effects}
    levels = [sorted(data[w].unique()) for w in within]
    if any(len(lv) < 2 for lv in levels):
        for e in effects:
            blank[e]["status"] = "one level only"
        return blank
    n_cells = int(np.prod([len(lv) for lv in levels]))
    counts = data.groupby("subject").size()
    complete = counts[counts == n_cells].index
    d = data[data.subject.isin(complete)]
    n = len(complete)
    for e in effects:
        blank[e]["n"] = n
    if n < MIN_N_ANOVA:
        for e in effects:
            blank[e]["status"] = f"n too small (n = {n}, needs >= {MIN_N_ANOVA})"
        return blank
    if AnovaRM is None:
        for e in effects:
            blank[e]["status"] = "statsmodels not installed"
        return blank
    if not np.all(np.isfinite(d[metric])):
        for e in effects:
            blank[e]["status"] = "non-finite values"
        return blank
    if np.ptp(d[metric].to_numpy()) == 0:
        for e in effects:
            blank[e]["status"] = "no variance (identical values)"
        return blank
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            table = AnovaRM(d, metric, "subject", within=within).fit().anova_table
    except Exception as exc:  # noqa: BLE001 - reported, not fatal
        for e in effects:
            blank[e]["status"] = f"AnovaRM failed: {exc}"
        return blank
    for e in effects:
        if e not in table.index:
            blank[e]["status"] = "not in the ANOVA table"
            continue
        row = table.loc[e]
        F, p = float(row["F Value"]), float(row["Pr > F"])
        blank[e]["df"] = f"{row['Num DF']:.0f}, {row['Den DF']:.0f}"
        if not (np.isfinite(F) and np.isfinite(p)):
            blank[e]["status"] = "no variance (F undefined)"
        else:
            blank[e].update(F=F, p=p, status="ok")
    return blank


def wilcoxon(a, b):
    diff = np.asarray(a, float) - np.asarray(b, float)
    n = len(diff)
    out = {"n": n, "W": None, "p": None, "status": ""}
    if n < MIN_N_WILCOXON:
        out["status"] = f"n too small (n = {n}, needs >= {MIN_N_WILCOXON})"
    elif not np.all(np.isfinite(diff)):
        out["status"] = "non-finite values"
    elif np.all(diff == 0):
        out["status"] = "no difference (all pairs equal)"
    else:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = stats.wilcoxon(a, b)
            out.update(W=float(r.statistic), p=float(r.pvalue), status="ok")
        except Exception as exc:  # noqa: BLE001
            out["status"] = f"wilcoxon failed: {exc}"
    return out


def paired_effect(wide):
    """CB-MPC - AC on per-subject means (a DataFrame with both controller columns): mean
    difference with its 95 % t interval, Cohen's d_z (mean / sd of the differences) with an
    approximate 95 % interval (normal, SE = sqrt(1/n + d_z^2 / (2 n))), and the paired t test."""
    out = {"n": 0, "diff": np.nan, "lo": np.nan, "hi": np.nan, "dz": np.nan, "dz_lo": np.nan,
           "dz_hi": np.nan, "p": np.nan, "status": "n too small"}
    if not all(c in wide.columns for c in CONTROLLERS):
        out["status"] = "one level only"
        return out
    d = (wide["cbmpc"] - wide["admittance"]).dropna().to_numpy(dtype=float)
    n = len(d)
    out["n"] = n
    if n < 2:
        return out
    mean = float(d.mean())
    sd = float(d.std(ddof=1))
    out["diff"] = mean
    if not sd > 0.0:
        out["status"] = "no variance"
        out["lo"] = out["hi"] = mean
        return out
    half = float(stats.t.ppf(0.975, n - 1)) * sd / math.sqrt(n)
    dz = mean / sd
    se_dz = math.sqrt(1.0 / n + dz * dz / (2.0 * n))
    out.update({"lo": mean - half, "hi": mean + half, "dz": dz, "dz_lo": dz - 1.96 * se_dz,
                "dz_hi": dz + 1.96 * se_dz,
                "p": float(stats.ttest_rel(wide["cbmpc"], wide["admittance"]).pvalue),
                "status": "ok"})
    return out


def within_subject_sd(trials, metric):
    """Pooled within-subject standard deviation of a metric over the repeated trials of one
    subject, controller and condition (the corridor's 4 trials): sqrt(mean of the cells'
    variances); nan when no cell has two trials."""
    groups = trials.groupby(["subject", "controller", "condition"])[metric]
    var = groups.var(ddof=1).dropna()
    return float(math.sqrt(var.mean())) if len(var) else float("nan")


def percent_change(cb, ac, metric):
    """Change of CB-MPC w.r.t. AC in %, of the magnitude for W- (more braking work = +)."""
    if metric == "W_minus":
        cb, ac = abs(cb), abs(ac)
    if not (np.isfinite(cb) and np.isfinite(ac)) or ac == 0:
        return None
    return 100.0 * (cb - ac) / abs(ac)


def fmt_pct(v):
    return "n/a" if v is None else f"{v:+.1f} %"


# ---- figures -------------------------------------------------------------------------------
def boxplot_panel(ax, values_by_controller, label, unit, p):
    data = [values_by_controller.get(c, np.array([])) for c in CONTROLLERS]
    positions = [1, 2]
    nonempty = [(pos, d, c) for pos, d, c in zip(positions, data, CONTROLLERS) if len(d) > 0]
    if nonempty:
        bp = ax.boxplot([d for _, d, _ in nonempty], positions=[pos for pos, _, _ in nonempty],
                        widths=0.5, patch_artist=True, showfliers=True)
        for patch, (_, _, c) in zip(bp["boxes"], nonempty):
            patch.set_facecolor(COLOURS[c])
            patch.set_alpha(0.55)
        for pos, d, c in nonempty:
            jitter = np.linspace(-0.08, 0.08, len(d)) if len(d) > 1 else np.zeros(1)
            ax.plot(pos + jitter, d, "o", ms=3, color="k", alpha=0.6)
    ax.set_xticks(positions)
    ax.set_xticklabels([CONTROLLER_LABEL[c] for c in CONTROLLERS])
    ax.set_xlim(0.4, 2.6)
    ax.set_title(label)
    ax.set_ylabel(f"[{unit}]")
    ax.grid(axis="y", alpha=0.3)
    s = stars(p)
    if s and nonempty:
        top = max(np.max(d) for _, d, _ in nonempty)
        bottom = min(np.min(d) for _, d, _ in nonempty)
        span = (top - bottom) or (abs(top) or 1.0)
        y = top + 0.08 * span
        ax.plot([1, 1, 2, 2], [y, y + 0.03 * span, y + 0.03 * span, y], color="k", lw=1)
        ax.text(1.5, y + 0.05 * span, s, ha="center", va="bottom")
        ax.set_ylim(top=y + 0.2 * span)


def corridor_figure(means, metrics, anova, path, title):
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.2 * len(metrics), 4.0))
    axes = np.atleast_1d(axes)
    for ax, (col, label, unit) in zip(axes, metrics):
        values = {c: means[(means.controller == c)][col].to_numpy() for c in CONTROLLERS}
        boxplot_panel(ax, values, label, unit, anova.get(col, {}).get("p"))
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def obstacle_figure(trials, path):
    fig, axes = plt.subplots(1, len(METRICS), figsize=(4.2 * len(METRICS), 4.0))
    for ax, (col, label, unit) in zip(axes, METRICS):
        for k, c in enumerate(CONTROLLERS):
            data, pos = [], []
            for j, cond in enumerate(CONDITIONS):
                v = trials[(trials.controller == c) & (trials.condition == cond)][col].to_numpy()
                v = v[np.isfinite(v)]
                if len(v):
                    data.append(v)
                    pos.append(j * 3 + k + 1)
            if data:
                bp = ax.boxplot(data, positions=pos, widths=0.7, patch_artist=True)
                for patch in bp["boxes"]:
                    patch.set_facecolor(COLOURS[c])
                    patch.set_alpha(0.55)
        ax.set_xticks([j * 3 + 1.5 for j in range(len(CONDITIONS))])
        ax.set_xticklabels([CONDITION_LABEL[c] for c in CONDITIONS], fontsize=8)
        ax.set_title(label)
        ax.set_ylabel(f"[{unit}]")
        ax.grid(axis="y", alpha=0.3)
    handles = [plt.Rectangle((0, 0), 1, 1, color=COLOURS[c], alpha=0.55) for c in CONTROLLERS]
    fig.legend(handles, [CONTROLLER_LABEL[c] for c in CONTROLLERS], loc="upper right")
    fig.suptitle("Unforeseen obstacle task: per-trial metrics (simulated)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_world(ax, world):
    for kind, data in obstacle_patches(world):
        if kind == "poly":
            ax.add_patch(PolygonPatch(data, closed=True, color="0.45"))
        elif kind == "circle":
            ax.add_patch(plt.Circle(data[:2], data[2], color="0.45"))
        else:
            ax.plot(data[:, 0], data[:, 1], color="0.3", lw=2.5)
    start = world.get("start")
    goal = world.get("goal")
    if start:
        ax.plot(start[0], start[1], "k^", ms=7)
    if goal:
        ax.plot(goal[0], goal[1], "k*", ms=10)


def draw_trial(ax, series, colour, footprints=True, label=None, alpha=1.0):
    ax.plot(series.x, series.y, color=colour, lw=1.4, alpha=alpha, label=label)
    if footprints and len(series) > 0:
        t = series.t.to_numpy()
        marks = np.searchsorted(t, np.arange(0.0, t[-1] + 1e-9, 1.0))
        marks = np.unique(np.clip(np.append(marks, len(t) - 1), 0, len(t) - 1))
        for i in marks:
            corners = rectangle(series.x.iloc[i], series.y.iloc[i], series.theta.iloc[i],
                                *FOOTPRINT)
            ax.add_patch(PolygonPatch(corners, closed=True, fill=False, ec=colour, lw=0.6,
                                      alpha=0.55 * alpha))


def load_series(directory, trial_id):
    path = os.path.join(directory, "timeseries", f"{trial_id}.csv")
    if not os.path.exists(path):
        return None
    try:
        return pd.read_csv(path)
    except Exception:  # noqa: BLE001
        return None


def mark_collisions(ax, collisions, trial_id):
    if collisions is None or collisions.empty:
        return
    hits = collisions[collisions.trial_id == trial_id]
    if len(hits):
        ax.plot(hits.x, hits.y, "rx", ms=9, mew=2)


def trajectory_figures(directory, trials, collisions, worlds_dir, subject, notes):
    made = {}
    ok = trials[trials.error.isna() | (trials.error == "")]
    # Corridor: forward and reversed repetition 1 of one subject, one panel per controller.
    corridor = ok[ok.task == "corridor"]
    world_path = os.path.join(worlds_dir, "u_corridor.yaml")
    if len(corridor) and os.path.exists(world_path):
        world = parse_world_yaml(world_path)
        fig, axes = plt.subplots(1, 2, figsize=(13, 4.6))
        drawn = 0
        for ax, c in zip(axes, CONTROLLERS):
            draw_world(ax, world)
            for direction, colour in (("forward", COLOURS[c]), ("reverse", "#6a3d9a")):
                rows = corridor[(corridor.subject == subject) & (corridor.controller == c) &
                                (corridor.direction == direction) & (corridor.repetition == 1)]
                if rows.empty:
                    continue
                tid = rows.trial_id.iloc[0]
                series = load_series(directory, tid)
                if series is None:
                    continue
                draw_trial(ax, series, colour, label=f"{direction} ({tid})")
                mark_collisions(ax, collisions, tid)
                drawn += 1
            ax.set_aspect("equal")
            ax.set_title(f"{CONTROLLER_LABEL[c]}: U corridor, subject {subject}")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7, loc="lower left")
        fig.tight_layout()
        if drawn:
            name = "fig_trajectories_corridor.png"
            fig.savefig(os.path.join(directory, name), dpi=110)
            made["corridor"] = name
        else:
            notes.append("No corridor time series found: corridor trajectory figure skipped.")
        plt.close(fig)
    # Obstacle: one column per condition, one row per controller; every subject's path thin,
    # the chosen subject's with footprints.
    obstacle = ok[ok.task == "obstacle"]
    conds = [c for c in CONDITIONS if c in set(obstacle.condition)]
    if len(obstacle) and conds:
        fig, axes = plt.subplots(2, len(conds), figsize=(4.2 * len(conds), 6.0), squeeze=False)
        drawn = 0
        for r, c in enumerate(CONTROLLERS):
            for k, cond in enumerate(conds):
                ax = axes[r][k]
                rows = obstacle[(obstacle.controller == c) & (obstacle.condition == cond)]
                world_path = os.path.join(worlds_dir, f"ab_{cond}.yaml")
                if os.path.exists(world_path):
                    draw_world(ax, parse_world_yaml(world_path))
                for _, row in rows.iterrows():
                    series = load_series(directory, row.trial_id)
                    if series is None:
                        continue
                    mine = row.subject == subject
                    draw_trial(ax, series, COLOURS[c], footprints=mine, alpha=1.0 if mine else 0.3)
                    mark_collisions(ax, collisions, row.trial_id)
                    drawn += 1
                ax.set_aspect("equal")
                ax.autoscale()
                x0, x1 = ax.get_xlim()
                y0, y1 = ax.get_ylim()
                ax.set_xlim(min(x0, -0.8), max(x1, 5.8))
                ax.set_ylim(min(y0, -1.8), max(y1, 1.8))
                ax.set_title(f"{CONTROLLER_LABEL[c]}: {CONDITION_LABEL[cond]}", fontsize=10)
                ax.set_xlabel("x [m]")
        fig.suptitle(f"A to B, blindfolded: all subjects (thin), subject {subject} with its "
                     "footprint every 1 s; red x = collision")
        fig.tight_layout()
        if drawn:
            name = "fig_trajectories_obstacle.png"
            fig.savefig(os.path.join(directory, name), dpi=110)
            made["obstacle"] = name
        else:
            notes.append("No obstacle-task time series found: trajectory figure skipped.")
        plt.close(fig)
    return made


# ---- the report ----------------------------------------------------------------------------
def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("directory")
    parser.add_argument("--worlds-dir", default=os.path.join(here, "..", "config", "worlds"))
    parser.add_argument("--trajectory-subject", type=int, default=None)
    args = parser.parse_args(argv)
    directory = args.directory
    trials_path = os.path.join(directory, "trials.csv")
    if not os.path.exists(trials_path):
        print(f"analyze_protocol: no {trials_path}", file=sys.stderr)
        return 2
    trials = pd.read_csv(trials_path, keep_default_na=False, na_values=[""])
    if "error" not in trials.columns:
        trials["error"] = np.nan
    for col in ["E_L", "E_A", "J_mean", "W_plus", "W_minus", "min_clearance_m", "time_s",
                "path_length_m", "max_slack"]:
        if col in trials.columns:
            trials[col] = pd.to_numeric(trials[col], errors="coerce")
    subjects = read_optional_csv(directory, "subjects.csv")
    timing = read_optional_csv(directory, "timing.csv")
    collisions = read_optional_csv(directory, "collisions.csv")
    info = read_run_info(directory)
    notes = []

    failed = trials[trials.error.notna() & (trials.error != "")]
    ok = trials.drop(failed.index)
    if len(failed):
        notes.append(f"{len(failed)} trial(s) failed and are left out: "
                     + ", ".join(failed.trial_id))

    # Per-subject means per controller, task and condition.
    keys = ["subject", "controller", "task", "condition"]
    metric_cols = [m for m, _, _ in METRICS]
    means = ok.groupby(keys, as_index=False)[metric_cols + ["collisions", "time_s"]].mean()
    means.to_csv(os.path.join(directory, "subject_means.csv"), index=False)

    stat_rows = []
    # Corridor: controller (per-subject mean of 4 trials).
    corridor_means = means[means.task == "corridor"]
    corridor_anova, corridor_wilcoxon, corridor_change = {}, {}, {}
    for m in metric_cols:
        res = rm_anova(corridor_means[["subject", "controller", m]], m, ["controller"])
        corridor_anova[m] = res["controller"]
        r = res["controller"]
        stat_rows.append(["corridor", m, "controller (AnovaRM)", r["n"], r["df"],
                          r["F"], r["p"], r["status"]])
        wide = corridor_means.pivot(index="subject", columns="controller", values=m)
        wide = wide.dropna() if all(c in wide.columns for c in CONTROLLERS) else wide.iloc[0:0]
        if all(c in wide.columns for c in CONTROLLERS):
            w = wilcoxon(wide["cbmpc"], wide["admittance"])
            corridor_change[m] = (wide["cbmpc"].mean(), wide["admittance"].mean(),
                                  percent_change(wide["cbmpc"].mean(),
                                                 wide["admittance"].mean(), m))
        else:
            w = wilcoxon([], [])
            corridor_change[m] = (np.nan, np.nan, None)
        corridor_wilcoxon[m] = w
        stat_rows.append(["corridor", m, "controller (Wilcoxon, supplementary)", w["n"], "",
                          w["W"], w["p"], w["status"]])
    # Obstacle task: controller x condition (one trial per subject and cell).
    obstacle_means = means[means.task == "obstacle"]
    obstacle_anova, obstacle_change = {}, {}
    for m in metric_cols:
        res = rm_anova(obstacle_means[["subject", "controller", "condition", m]], m,
                       ["controller", "condition"])
        obstacle_anova[m] = res
        for effect, r in res.items():
            stat_rows.append(["obstacle", m, f"{effect} (AnovaRM)", r["n"], r["df"], r["F"],
                              r["p"], r["status"]])
        by_c = {c: obstacle_means[obstacle_means.controller == c][m].mean() for c in CONTROLLERS}
        obstacle_change[m] = (by_c["cbmpc"], by_c["admittance"],
                              percent_change(by_c["cbmpc"], by_c["admittance"], m))
    # Effect sizes per cell, never pooled across the obstacle conditions: their effects can
    # have opposite signs.
    effect_rows = []
    for task, cond in [("corridor", "corridor")] + [("obstacle", c) for c in CONDITIONS]:
        cell = means[(means.task == task) & (means.condition == cond)]
        if not len(cell):
            continue
        for m in metric_cols:
            wide = cell.pivot(index="subject", columns="controller", values=m)
            e = paired_effect(wide)
            ac = wide["admittance"].mean() if "admittance" in wide.columns else np.nan
            cb = wide["cbmpc"].mean() if "cbmpc" in wide.columns else np.nan
            raw = ok[(ok.task == task) & (ok.condition == cond)]
            effect_rows.append({"task": task, "condition": cond, "metric": m, "n": e["n"],
                                "AC": ac, "CB_MPC": cb, "change_pct": percent_change(cb, ac, m),
                                "diff": e["diff"], "ci_lo": e["lo"], "ci_hi": e["hi"],
                                "d_z": e["dz"], "d_z_lo": e["dz_lo"], "d_z_hi": e["dz_hi"],
                                "p_paired_t": e["p"], "within_sd": within_subject_sd(raw, m),
                                "status": e["status"]})
    effects = pd.DataFrame(effect_rows)
    effects.to_csv(os.path.join(directory, "effects.csv"), index=False)
    pd.DataFrame(stat_rows, columns=["task", "metric", "effect", "n", "df", "statistic", "p",
                                     "status"]).to_csv(os.path.join(directory, "stats.csv"),
                                                       index=False)

    # Collisions like Table I.
    columns = ["corridor", "45l", "45r", "front", "none"]
    col_label = {"corridor": "Corridor", "45l": "45° L", "45r": "45° R", "front": "Front",
                 "none": "No obstacle"}
    coll_rows = []
    coll_summary = {}
    for c in CONTROLLERS:
        row = [CONTROLLER_LABEL[c]]
        total = paper_total = 0
        for cond in columns:
            cell = ok[(ok.controller == c) & (ok.condition == cond)]
            n = int(cell.collisions.sum())
            hit = int((cell.collisions > 0).sum())
            p = PAPER_COLLISIONS[c][cond]
            total += n
            paper_total += p
            coll_summary[(c, cond)] = (n, hit, len(cell))
            row.append(f"{n} [{p}] ({hit}/{len(cell)})" if len(cell) else f"– [{p}]")
        coll_summary[(c, "total")] = (total, paper_total)
        row.append(f"**{total}** [{paper_total}]")
        coll_rows.append(row)
    collision_table = md_table(["Controller"] + [col_label[c] for c in columns] + ["Total"],
                               coll_rows)

    # Figures.
    figures = {}
    if len(corridor_means):
        corridor_figure(corridor_means, METRICS[:3], corridor_anova,
                        os.path.join(directory, "fig_corridor_energy_jerk.png"),
                        "Structured navigation (U corridor): per-subject means (simulated)")
        corridor_figure(corridor_means, METRICS[3:], corridor_anova,
                        os.path.join(directory, "fig_corridor_work.png"),
                        "Structured navigation (U corridor): per-subject means (simulated)")
        figures["energy"] = "fig_corridor_energy_jerk.png"
        figures["work"] = "fig_corridor_work.png"
    else:
        notes.append("No corridor trials: corridor statistics and boxplots skipped.")
    if len(obstacle_means):
        obstacle_figure(ok[ok.task == "obstacle"],
                        os.path.join(directory, "fig_obstacle_metrics.png"))
        figures["obstacle"] = "fig_obstacle_metrics.png"
    else:
        notes.append("No obstacle-task trials: obstacle statistics skipped.")
    subject = args.trajectory_subject
    if subject is None:
        subject = int(ok.subject.min()) if len(ok) else 1
    figures.update({f"traj_{k}": v for k, v in trajectory_figures(
        directory, trials, collisions, args.worlds_dir, subject, notes).items()})

    # report.md
    L = []
    L.append("# Simulated reproduction of the paper's experiments (Sec. IV)\n")
    n_subjects = trials.subject.nunique()
    L.append(f"Run: seed {info.get('seed', '?')}, {n_subjects} simulated subjects, tasks "
             f"{info.get('tasks', ', '.join(sorted(trials.task.unique())))}, {len(trials)} trials "
             f"({len(failed)} failed, {int((~ok.reached_goal.astype(bool)).sum())} did not reach "
             f"the goal within the timeout), CB-MPC solve budget "
             f"{info.get('max_solve_time_s', '?')} s, {info.get('jobs', '?')} worker threads, wall "
             f"time {float(info['wall_s']):.0f} s.\n" if "wall_s" in info else
             f"Run: {n_subjects} simulated subjects, {len(trials)} trials.\n")
    if "effort_term" in info:
        L.append(f"CB-MPC cost terms: `ocp.effort_term` {info['effort_term']}, `ocp.jerk_term` "
                 f"{info.get('jerk_term', '?')} (docs/transparency.md).\n")
    L.append("**Simulated subjects test the software, not people.** ")
    L.append("Simulated subjects are drawn from the distributions of "
             "`include/iwander_cbmpc/sim/protocol.h` (only the mass distribution is the paper's "
             "cohort statistic); the user model is `sim/simulated_user.h`. Numbers in [brackets] "
             "are the paper's. The simulation reproduces the protocol, not the people: agreement "
             "or disagreement with the paper says something about the simulated user and the "
             "controllers' tuning, not about human subjects.\n")
    if subjects is not None and len(subjects):
        order = subjects.controller_order.value_counts().to_dict() \
            if "controller_order" in subjects.columns else {}
        L.append("Controller order across subjects: " +
                 ", ".join(f"{k}: {v}" for k, v in sorted(order.items())) + ".\n")

    L.append("## Collisions (Table I)\n")
    L.append("Collision events per controller and condition; [paper]; (trials with at least one "
             "collision / trials). The paper's Table I has no no-obstacle column (no collision "
             "there).\n")
    L.append(collision_table + "\n")
    ac_total = coll_summary[("admittance", "total")][0]
    cb_total = coll_summary[("cbmpc", "total")][0]
    L.append(f"Simulated total: AC {ac_total} vs CB-MPC {cb_total} [paper: 24 vs 2].\n")
    if collisions is not None and len(collisions):
        ev = collisions.merge(trials[["trial_id", "controller", "condition", "direction"]],
                              on="trial_id", how="left")
        groups = ev.groupby(["controller", "condition", "direction", "obstacle"]).agg(
            events=("trial_id", "size"), trials=("trial_id", "nunique"),
            t_first=("t", "min"), t_last=("t", "max")).reset_index()
        L.append("Where the collisions happened (obstacle = index in the world file's "
                 "`obstacles`; t = time into the trial):\n")
        L.append(md_table(["Controller", "Condition", "Direction", "Obstacle", "Events",
                           "Trials", "t [s]"],
                          [[CONTROLLER_LABEL.get(r.controller, r.controller),
                            CONDITION_LABEL.get(r.condition, r.condition), r.direction,
                            int(r.obstacle), int(r.events), int(r.trials),
                            f"{r.t_first:.1f} .. {r.t_last:.1f}"]
                           for r in groups.itertuples()]) + "\n")

    L.append("## Structured navigation (U corridor)\n")
    if len(corridor_means):
        rows = []
        for m, label, unit in METRICS:
            cb, ac, pct = corridor_change[m]
            a = corridor_anova[m]
            w = corridor_wilcoxon[m]
            anova_txt = (f"F({a['df']}) = {a['F']:.2f}, {fmt_p(a['p'])} {stars(a['p'])}"
                         if a["status"] == "ok" else a["status"])
            wil_txt = (f"W = {w['W']:.1f}, {fmt_p(w['p'])}" if w["status"] == "ok"
                       else w["status"])
            rows.append([PLAIN[m] + f" [{unit.replace('$', '').replace('^', '')}]",
                         f"{ac:.4g}" if np.isfinite(ac) else "n/a",
                         f"{cb:.4g}" if np.isfinite(cb) else "n/a", fmt_pct(pct), anova_txt,
                         wil_txt, PAPER_CORRIDOR[m]])
        L.append("Means over subjects of the per-subject means (4 trials each). Change = "
                 "(CB-MPC - AC) / |AC|; for W- the change of its magnitude (+ = more braking "
                 "work). Repeated-measures ANOVA, factor controller (as in the paper); the "
                 "Wilcoxon signed-rank column is a supplementary check (the paper used Wilcoxon "
                 "only for the NASA-TLX).\n")
        L.append(md_table(["Metric", "AC", "CB-MPC", "Change", "RM-ANOVA", "Wilcoxon (suppl.)",
                           "Paper"], rows) + "\n")
        if "energy" in figures:
            L.append(f"![E_A, E_L, J_mean]({figures['energy']})\n")
            L.append(f"![W+, W-]({figures['work']})\n")
            L.append("Boxplots of the per-subject means, as the paper's Fig. 3 (E_A, E_L, J_mean) "
                     "and Fig. 4 (W+, W-; NASA-TLX has no simulated counterpart). ** p < 0.01, "
                     "* p < 0.05 (RM-ANOVA).\n")
        cor = ok[ok.task == "corridor"]
        dur = cor.groupby("controller").time_s.mean().to_dict()
        speed = (cor.path_length_m / cor.time_s).groupby(cor.controller).mean().to_dict()
        L.append("Mean corridor trial duration and mean speed (path length / duration): " +
                 ", ".join(f"{CONTROLLER_LABEL[c]} {dur[c]:.1f} s, {speed[c]:.3f} m/s"
                           for c in CONTROLLERS if c in dur) +
                 (f"; the subjects' preferred speeds are {subjects.preferred_speed_mps.min():.2f}"
                  f" .. {subjects.preferred_speed_mps.max():.2f} m/s"
                  if subjects is not None and "preferred_speed_mps" in subjects.columns
                  else "") + ".\n")
        wp = corridor_change["W_plus"]
        wm = corridor_change["W_minus"]
        if all(np.isfinite(v) for v in (wp[0], wp[1], wm[0], wm[1])) and \
                max(abs(wm[0]), abs(wm[1])) < 0.01 * max(abs(wp[0]), abs(wp[1]), 1e-12):
            L.append("W- is below 1 % of W+ for both controllers (the simulated user hardly "
                     "ever pushes against the motion), so its percent change is not "
                     "meaningful.\n")
    else:
        L.append("Not run.\n")

    L.append("## Unforeseen obstacle (A to B, blindfolded)\n")
    if len(obstacle_means):
        rows = []
        for m, label, unit in METRICS:
            cb, ac, pct = obstacle_change[m]
            cells = []
            for effect in ["controller", "condition", "controller:condition"]:
                a = obstacle_anova[m][effect]
                cells.append(f"F({a['df']}) = {a['F']:.2f}, {fmt_p(a['p'])}"
                             if a["status"] == "ok" else a["status"])
            rows.append([PLAIN[m], f"{ac:.4g}" if np.isfinite(ac) else "n/a",
                         f"{cb:.4g}" if np.isfinite(cb) else "n/a", fmt_pct(pct)] + cells)
        L.append("Means over subjects and conditions; RM-ANOVA controller x condition (one "
                 "trial per subject and cell). The paper: no statistically significant "
                 "differences in these metrics.\n")
        L.append(md_table(["Metric", "AC", "CB-MPC", "Change", "controller", "condition",
                           "interaction"], rows) + "\n")
        if "obstacle" in figures:
            L.append(f"![obstacle metrics]({figures['obstacle']})\n")
        ob = ok[ok.task == "obstacle"]
        dur = ob.groupby(["controller", "condition"]).time_s.mean()
        L.append("Mean A-to-B duration [s]: " + "; ".join(
            f"{CONTROLLER_LABEL[c]} " + ", ".join(
                f"{CONDITION_LABEL[k]} {dur[(c, k)]:.1f}" for k in CONDITIONS if (c, k) in dur)
            for c in CONTROLLERS) + ".\n")
        clear = ob.groupby(["controller", "condition"]).min_clearance_m.min()
        L.append("Smallest clearance [m]: " + "; ".join(
            f"{CONTROLLER_LABEL[c]} " + ", ".join(
                f"{CONDITION_LABEL[k]} {clear[(c, k)]:.3f}" for k in CONDITIONS
                if (c, k) in clear and np.isfinite(clear[(c, k)]))
            for c in CONTROLLERS) + ".\n")
    else:
        L.append("Not run.\n")

    L.append("## Effect sizes per condition\n")
    if len(effects):
        L.append("CB-MPC - AC on the per-subject means, one row per task condition (the "
                 "obstacle conditions are never pooled: their effects can have opposite "
                 "signs). Difference with its 95 % t interval; Cohen's d_z (mean / sd of the "
                 "paired differences) with an approximate 95 % interval; paired t test; "
                 "within-SD = pooled within-subject SD of single trials (corridor: 4 trials per "
                 "subject and controller; one trial per cell in the obstacle task, so none). "
                 "With simulated subjects a tiny within-subject spread makes any difference "
                 "'significant': read the interval and d_z, not the p-value.\n")
        rows = []
        for r in effects.itertuples():
            def f(v, spec=".3g"):
                return format(v, spec) if np.isfinite(v) else "n/a"
            rows.append([CONDITION_LABEL.get(r.condition, r.condition), PLAIN[r.metric],
                         str(r.n), f(r.AC, ".4g"), f(r.CB_MPC, ".4g"), fmt_pct(r.change_pct),
                         f"{f(r.diff)} [{f(r.ci_lo)}, {f(r.ci_hi)}]",
                         f"{f(r.d_z, '.2f')} [{f(r.d_z_lo, '.2f')}, {f(r.d_z_hi, '.2f')}]",
                         fmt_p(r.p_paired_t) if r.status == "ok" else r.status,
                         f(r.within_sd)])
        L.append(md_table(["Condition", "Metric", "n", "AC", "CB-MPC", "Change",
                           "Diff [95 % CI]", "d_z [95 % CI]", "paired t", "within-SD"],
                          rows) + "\n")
    else:
        L.append("No trials.\n")

    L.append("## Trajectories\n")
    if "traj_corridor" in figures:
        L.append(f"![corridor trajectories]({figures['traj_corridor']})\n")
    if "traj_obstacle" in figures:
        L.append(f"![obstacle trajectories]({figures['traj_obstacle']})\n")
    L.append("As the paper's Fig. 2 (fig:exp set up): walls / obstacles from the world files in "
             "grey, footprint (0.9 m x 0.8 m) outlines every ~1 s.\n")

    L.append("## Controller diagnostics\n")
    cbm = ok[ok.controller == "cbmpc"]
    L.append(f"CB-MPC: max slack {cbm.max_slack.max():.3g}, braking fallbacks "
             f"{int(cbm.fallbacks.sum())} in {int((cbm.fallbacks > 0).sum())} trials.\n"
             if len(cbm) else "No CB-MPC trials.\n")
    if timing is not None and len(timing):
        t = timing.merge(trials[["trial_id", "controller", "task"]], on="trial_id")
        tc = t[t.controller == "cbmpc"]
        if len(tc):
            L.append(f"CB-MPC solve time (per-trial percentiles, wall clock, this machine): "
                     f"median of p50 {tc.solve_p50_ms.median():.2f} ms, max of p99 "
                     f"{tc.solve_p99_ms.max():.2f} ms, max {tc.solve_max_ms.max():.2f} ms; "
                     f"{int(tc.budget_steps.sum())} steps in {int((tc.budget_steps > 0).sum())} "
                     "trials at >= 95 % of the solve budget (those trials are not bit-for-bit "
                     "reproducible: the clock cut their solves).\n")
            if "last_fallback" in tc.columns:
                reasons = tc.last_fallback.dropna().astype(str).str.split(":").str[0]
                if len(reasons):
                    L.append("Reason of the last braking fallback per trial: " + ", ".join(
                        f"{k} ({v} trials)" for k, v in reasons.value_counts().items()) + ".\n")
    L.append("## Notes\n")
    notes.append("trials.csv holds only deterministic columns; solve times, wall time and the "
                 "last fallback reason are in timing.csv. Two runs with the same seed give "
                 "identical trials.csv rows for every trial whose timing.csv budget_steps is 0 in "
                 "both runs; with a budget the solver never reaches (cbmpc_protocol "
                 "--max-solve-time 2) the whole file is byte-identical.")
    L += [f"- {n}" for n in notes]
    L.append("")
    with open(os.path.join(directory, "report.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    print(f"analyze_protocol: wrote {os.path.join(directory, 'report.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
