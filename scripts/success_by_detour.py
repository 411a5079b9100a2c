#!/usr/bin/env python3
"""Success by detour: where a learned 2D planner fails, from `avin eval --tasks-csv` files.

    build/src/avin eval --model models/avin2d_grid2d_32_f64.pt --data data/grid2d_32_test.avds \\
        --timed 0 --tasks-csv /tmp/tasks.csv
    python3 scripts/success_by_detour.py /tmp/tasks.csv [more.csv ...]

A task's detour is its optimal cost over the octile distance from start to goal, minus 1: 0 when
the straight line is free, large when obstacles force the path around. For every model in every
file it prints the tasks per detour band (the band's share of the task set) and the success rate
in that band. The share depends only on the task set, not on the model, so the same table tells
how hard two task sets are (for example with and without corner cutting).
"""
import argparse
import csv
import math
import sys

COLUMNS = ["model", "environment", "task", "start_x", "start_y", "start_h", "goal_x", "goal_y", "goal_h",
           "expert_actions", "optimal_cost", "expert_first_action", "network_first_action", "outcome",
           "steps", "cost", "collision"]
COLUMNS_BEFORE_COLLISION = COLUMNS[:-1]  # files written before the collision column
OUTCOMES = {"success", "collision", "step_limit", "oscillation"}
BANDS = [(0.0, 0.05, "< 5 %"), (0.05, 0.2, "5-20 %"), (0.2, 0.5, "20-50 %"), (0.5, math.inf, ">= 50 %")]


class InputError(Exception):
    pass


def read_tasks(path):
    """Rows of a tasks CSV as (model, detour, success); raises InputError naming the file and line."""
    try:
        with open(path, newline="") as f:
            text = f.read()
    except OSError as e:
        raise InputError("%s: cannot read (%s)" % (path, e.strerror))
    except UnicodeDecodeError:
        raise InputError("%s: not a tasks CSV of avin eval --tasks-csv (not text)" % path)
    lines = text.splitlines()
    columns = lines[0].split(",") if lines else []
    if columns not in (COLUMNS, COLUMNS_BEFORE_COLLISION):
        raise InputError("%s: not a tasks CSV of avin eval --tasks-csv (expected header %s)"
                         % (path, ",".join(COLUMNS)))
    rows = []
    for number, fields in enumerate(csv.reader(lines[1:]), start=2):
        if len(fields) != len(columns):
            raise InputError("%s: line %d: %d fields, expected %d" % (path, number, len(fields), len(columns)))
        row = dict(zip(columns, fields))
        try:
            dx = abs(int(row["goal_x"]) - int(row["start_x"]))
            dy = abs(int(row["goal_y"]) - int(row["start_y"]))
            optimal = float(row["optimal_cost"])
        except ValueError:
            raise InputError("%s: line %d: a coordinate or the optimal cost is not a number" % (path, number))
        if row["outcome"] not in OUTCOMES:
            raise InputError("%s: line %d: unknown outcome '%s'" % (path, number, row["outcome"]))
        octile = max(dx, dy) + (math.sqrt(2.0) - 1.0) * min(dx, dy)
        if octile == 0 or not math.isfinite(optimal) or optimal < octile * (1 - 1e-5):
            raise InputError("%s: line %d: optimal cost %s is not at least the octile distance %.4f (start = goal?)"
                             % (path, number, row["optimal_cost"], octile))
        rows.append((row["model"], max(0.0, optimal / octile - 1.0), row["outcome"] == "success"))  # rounding
    if not rows:
        raise InputError("%s: no task rows" % path)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("csv", nargs="+", help="tasks CSV files written by avin eval --tasks-csv")
    args = parser.parse_args()
    try:
        tables = [(path, read_tasks(path)) for path in args.csv]
    except InputError as e:
        print("success_by_detour.py: error: %s" % e, file=sys.stderr)
        return 2
    print("%-44s %-9s %7s %7s %8s" % ("tasks file / model", "detour", "tasks", "share", "success"))
    for path, rows in tables:
        for model in sorted({m for m, _, _ in rows}):
            mine = [(d, s) for m, d, s in rows if m == model]
            print("%s / %s (%d tasks, success %.1f %%)" % (path, model, len(mine),
                                                          100.0 * sum(s for _, s in mine) / len(mine)))
            for lo, hi, name in BANDS:
                band = [s for d, s in mine if lo <= d < hi]
                share = 100.0 * len(band) / len(mine)
                success = "%7.1f %%" % (100.0 * sum(band) / len(band)) if band else "       -"
                print("%-44s %-9s %7d %6.1f%% %s" % ("", name, len(band), share, success))
    return 0


if __name__ == "__main__":
    sys.exit(main())
