#!/usr/bin/env python3
"""Per-problem comparison of every planner with a baseline planner in an avin_benchmark database.

For each problem instance (experiment) and planner: the median over its runs of expansions, path
length (exact solutions) and time, divided by the baseline's on the same instance; then, per problem
set (the experiment name without its _NN instance suffix), the median of those ratios and how many
instances meet a target (expansions <= --max-expansions x baseline and length <= --max-cost x
baseline, solved in every run).

    scripts/compare_to_baseline.py out/benchmarks/performance.db --baseline LatticeAStar
"""
import argparse
import re
import sqlite3
import statistics
import sys


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("database", help="SQLite database written by avin_benchmark (ompl_benchmark_statistics)")
    ap.add_argument("--baseline", default="LatticeAStar", help="planner name to divide by (default LatticeAStar)")
    ap.add_argument("--max-expansions", type=float, default=0.5, help="target: expansions ratio (default 0.5)")
    ap.add_argument("--max-cost", type=float, default=1.05, help="target: path length ratio (default 1.05)")
    a = ap.parse_args()
    try:
        db = sqlite3.connect(f"file:{a.database}?mode=ro", uri=True)
        rows = db.execute(
            "select e.name, p.name, r.solved, r.expansions, r.solution_length, r.time from runs r "
            "join experiments e on r.experimentid = e.id join plannerConfigs p on r.plannerid = p.id").fetchall()
    except sqlite3.Error as e:
        sys.exit(f"{a.database}: not an avin_benchmark database ({e})")
    runs = {}
    for exp, planner, solved, expansions, length, time in rows:
        planner = planner.split("_", 1)[1] if planner.startswith("geometric_") else planner
        runs.setdefault((exp, planner), []).append((solved, expansions, length if solved else None, time))
    planners = sorted({p for _, p in runs}, key=lambda p: (p != a.baseline, p))
    if a.baseline not in planners:
        sys.exit(f"{a.database}: no planner named {a.baseline!r} (have: {', '.join(planners)})")
    sets = {}
    for (exp, planner), rs in runs.items():
        sets.setdefault(re.sub(r"_\d+$", "", exp), set()).add(exp)
    print(f"{'problem set':<14}{'planner':<18}{'expansions':>12}{'length':>9}{'time':>9}   "
          f"meets <= {a.max_expansions:g}x expansions at <= {a.max_cost:g}x length")
    for name in sorted(sets, key=lambda n: min(sets[n])):
        for planner in planners:
            if planner == a.baseline:
                continue
            ex, ln, tm, meets, n = [], [], [], 0, 0
            for exp in sorted(sets[name]):
                base, mine = runs.get((exp, a.baseline)), runs.get((exp, planner))
                if not base or not mine:
                    continue
                n += 1
                bex, bln, btm = (median([r[i] for r in base]) for i in (1, 2, 3))
                mex, mln, mtm = (median([r[i] for r in mine]) for i in (1, 2, 3))
                solved_all = all(r[0] for r in mine)
                rex = mex / bex if mex is not None and bex else None
                rln = mln / bln if mln is not None and bln else None
                ex.append(rex)
                ln.append(rln)
                tm.append(mtm / btm if mtm is not None and btm else None)
                meets += bool(solved_all and rex is not None and rln is not None and rex <= a.max_expansions
                              and rln <= a.max_cost)
            fmt = lambda v: "-" if v is None else f"{v:.3f}"
            print(f"{name:<14}{planner:<18}{fmt(median(ex)):>12}{fmt(median(ln)):>9}{fmt(median(tm)):>9}   "
                  f"{meets} of {n}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
