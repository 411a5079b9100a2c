#!/usr/bin/env python3
"""Plots an OMPL benchmark database (made by ompl_benchmark_statistics) per planner.

    /usr/bin/python3 scripts/plot_benchmark.py results/default.db --prefix results/default

writes <prefix>_time.png, <prefix>_length.png, <prefix>_success.png and <prefix>_expansions.png
(the last one only when some planner reports an `expansions` column, e.g. LatticeAStar). Each
figure groups the runs by problem: a [problem] section with a world is one group, a generated set
(experiments with a generate_index) is one group over all its environments. Within a group there is
one box (or bar) per planner. Every file is written atomically; one "wrote <file>" line per plot.
Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import math
import os
import re
import sqlite3
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# (file suffix, runs column, axis label, kind, which runs)
METRICS = [
    ("time", "time", "planning time [s]", "box", "all"),
    ("length", "solution_length", "solution length [m] (exact solutions)", "box", "solved"),
    ("success", "solved", "success [%] (exact solutions)", "bar", "all"),
    ("expansions", "expansions", "expansions", "box", "all"),
]


def columns(cur, table):
    cur.execute("PRAGMA table_info(%s)" % table)
    return {row[1] for row in cur.fetchall()}


def load(db):
    con = sqlite3.connect(db)
    cur = con.cursor()
    run_cols = columns(cur, "runs")
    exp_cols = columns(cur, "experiments")
    gen = "generate_index" in exp_cols
    cur.execute("SELECT id, name%s FROM experiments ORDER BY id" % (", generate_index" if gen else ""))
    groups = {}
    order = []
    for row in cur.fetchall():
        exp_id, name = row[0], row[1]
        group = name
        if gen and row[2] is not None:
            group = re.sub(r"_\d+$", "", name)
        groups[exp_id] = group
        if group not in order:
            order.append(group)
    wanted = [m[1] for m in METRICS if m[1] in run_cols]
    cur.execute(
        "SELECT runs.experimentid, plannerConfigs.name, %s FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id"
        % ", ".join("runs." + c for c in wanted)
    )
    rows = []
    for r in cur.fetchall():
        rec = {"group": groups.get(r[0], str(r[0])), "planner": re.sub(r"^(geometric|control)_", "", r[1])}
        for c, v in zip(wanted, r[2:]):
            rec[c] = v
        rows.append(rec)
    con.close()
    planners = []
    for r in rows:
        if r["planner"] not in planners:
            planners.append(r["planner"])
    return rows, order, planners, set(wanted)


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)
    print("wrote " + path)


def plot(rows, groups, planners, metric, prefix):
    suffix, col, label, kind, which = metric
    data = {}
    for g in groups:
        for p in planners:
            vals = []
            for r in rows:
                if r["group"] != g or r["planner"] != p:
                    continue
                if which == "solved" and not r.get("solved"):
                    continue
                v = r.get(col)
                if v is None:
                    continue
                try:
                    v = float(v)
                except (TypeError, ValueError):
                    continue
                if math.isfinite(v):
                    vals.append(v)
            data[(g, p)] = vals
    if not any(data.values()):
        return None
    shown = [p for p in planners if any(data[(g, p)] for g in groups)] if kind == "box" else planners
    n = max(1, len(shown))
    width = 0.8 / n
    cmap = plt.get_cmap("tab10")
    fig, ax = plt.subplots(figsize=(max(6.0, 1.2 + 1.6 * len(groups) * max(1, n) * 0.45), 4.2))
    for j, p in enumerate(shown):
        pos = [i + (j - (n - 1) / 2.0) * width for i in range(len(groups))]
        colour = cmap(j % 10)
        if kind == "bar":
            vals = [100.0 * sum(1 for v in data[(g, p)] if v > 0) / len(data[(g, p)]) if data[(g, p)] else 0.0 for g in groups]
            ax.bar(pos, vals, width=width * 0.9, color=colour, label=p)
        else:
            for x, g in zip(pos, groups):
                vals = data[(g, p)]
                if not vals:
                    continue
                bp = ax.boxplot([vals], positions=[x], widths=width * 0.8, patch_artist=True, showfliers=True)
                for box in bp["boxes"]:
                    box.set_facecolor(colour)
                    box.set_alpha(0.8)
                for med in bp["medians"]:
                    med.set_color("black")
            ax.plot([], [], color=colour, linewidth=8, label=p)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(groups, rotation=20 if len(groups) > 3 else 0, ha="right" if len(groups) > 3 else "center")
    ax.set_xlim(-0.6, len(groups) - 0.4)
    ax.set_ylabel(label)
    if kind == "bar":
        ax.set_ylim(0, 105)
    elif suffix in ("time", "expansions"):
        vals = [v for vs in data.values() for v in vs if v > 0]
        if vals and max(vals) / min(vals) > 100:
            ax.set_yscale("log")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize="small", loc="best")
    ax.set_title("%s per planner" % suffix)
    path = "%s_%s.png" % (prefix, suffix)
    save(fig, path)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("database", help="SQLite database from ompl_benchmark_statistics")
    ap.add_argument("--prefix", help="output prefix (default: the database path without .db)")
    args = ap.parse_args()
    if not os.path.isfile(args.database):
        sys.exit("plot_benchmark.py: %s: no such file" % args.database)
    prefix = args.prefix or re.sub(r"\.db$", "", args.database)
    try:
        rows, groups, planners, cols = load(args.database)
    except sqlite3.Error as e:
        sys.exit("plot_benchmark.py: %s: not a benchmark database (%s)" % (args.database, e))
    if not rows:
        sys.exit("plot_benchmark.py: %s: no runs" % args.database)
    for m in METRICS:
        if m[1] in cols:
            plot(rows, groups, planners, m, prefix)


if __name__ == "__main__":
    main()
