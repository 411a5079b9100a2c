#!/usr/bin/env python3
"""Plots training histories (the <model>.history.csv files `avin train` writes) as learning curves.

    /usr/bin/python3 scripts/plot_training.py models/avin2d_grid2d_32.pt models/hvin_grid2d_32.pt \\
        --out docs/img/training_grid2d_32.png [--x cpu|epoch]

Each argument is a model file (its history is <model>.history.csv) or a history file. The figure
has two panels over CPU hours of training (or epochs): validation success and training loss. A
history that starts late (the run began before histories were kept) is drawn from its first row.
The PNG is written atomically. Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = ["epoch", "cpu_seconds", "wall_seconds", "learning_rate", "loss", "train_accuracy",
           "val_success", "val_accuracy", "val_path_difference"]


def history_path(arg):
    return arg if arg.endswith(".history.csv") else arg + ".history.csv"


def label_for(path):
    """The model's architecture and feature width from its card, else the file name."""
    model = path[: -len(".history.csv")]
    name = os.path.basename(model)
    try:
        with open(model + ".json") as f:
            arch = json.load(f)["architecture"]
        return "%s (%s features) %s" % (arch.get("arch", "?"), arch.get("features", "?"), name)
    except (OSError, ValueError, KeyError, TypeError):
        return name


def load(path):
    try:
        with open(path, newline="", encoding="ascii") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        sys.exit("plot_training: %s: %s" % (path, e.strerror))
    except (UnicodeDecodeError, csv.Error):
        sys.exit("plot_training: %s: not a training history (not a CSV text file)" % path)
    if not rows or rows[0] != COLUMNS:
        sys.exit("plot_training: %s: not a training history (expected the header %s)" % (path, ",".join(COLUMNS)))
    out = {c: [] for c in COLUMNS}
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(COLUMNS):
            sys.exit("plot_training: %s line %d: %d fields, expected %d" % (path, n, len(row), len(COLUMNS)))
        try:
            values = [float(v) if v != "" else None for v in row]
        except ValueError:
            sys.exit("plot_training: %s line %d: a field is not a number" % (path, n))
        for c, v in zip(COLUMNS, values):
            out[c].append(v)
    if not out["epoch"]:
        sys.exit("plot_training: %s: no rows" % path)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("models", nargs="+", help="model files or .history.csv files")
    ap.add_argument("--out", required=True, help="PNG to write")
    ap.add_argument("--x", choices=["cpu", "epoch"], default="cpu", help="x axis: CPU hours (default) or epochs")
    args = ap.parse_args()

    fig, (ax_s, ax_l) = plt.subplots(1, 2, figsize=(11, 4.2))
    for arg in args.models:
        path = history_path(arg)
        h = load(path)
        xs = [v / 3600.0 for v in h["cpu_seconds"]] if args.x == "cpu" else h["epoch"]
        label = label_for(path)
        val = [(x, 100.0 * s) for x, s in zip(xs, h["val_success"]) if s is not None]
        line, = ax_l.plot(xs, h["loss"], lw=1.2, label=label)
        if val:
            ax_s.plot([v[0] for v in val], [v[1] for v in val], marker="o", ms=2.5, lw=1.2,
                      color=line.get_color(), label=label)
    xlabel = "training CPU time [h]" if args.x == "cpu" else "epoch"
    ax_s.set(xlabel=xlabel, ylabel="validation success [%]", title="validation success")
    ax_l.set(xlabel=xlabel, ylabel="weighted cross-entropy", title="training loss")
    for ax in (ax_s, ax_l):
        ax.grid(alpha=0.3)
    ax_s.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    tmp = args.out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, args.out)
    print("wrote %s" % args.out)


if __name__ == "__main__":
    main()
