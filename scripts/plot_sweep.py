#!/usr/bin/env python3
"""Plots the folder of `fjr sweep ... --out DIR`.

    scripts/plot_sweep.py [--] DIR

(fjr passes "--" before DIR, so that a folder named like an option is still the folder.)

Reads DIR/sweep.csv (header: the swept keys, then status,J,J_e,tube_e1..tube_e4,wall_s) and
writes DIR/sweep.png: J against each swept key (one panel per key; with several keys, one line
per value of the other keys' first), failed points marked with an x at the bottom of the panel.
With two keys of numbers, a heat map of log10 J is added as a second panel row.

Needs matplotlib; without it the script says so on stderr and exits 3.
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_run import import_pyplot  # noqa: E402 (one copy: matplotlib or the system python3)

FIXED = ["status", "J", "J_e", "tube_e1", "tube_e2", "tube_e3", "tube_e4", "wall_s"]


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return None


def read_sweep(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    keys = header[:len(header) - len(FIXED)]
    points = []
    for r in body:
        values = r[:len(keys)]
        rest = dict(zip(FIXED, r[len(keys):]))
        J = as_number(rest["J"]) if rest["J"] else None
        points.append((values, rest["status"], J))
    return keys, points


def panel(ax, keys, points, k):
    """J against key k; one line per combination of the other keys' values."""
    groups = {}
    for values, status, J in points:
        other = tuple(v for i, v in enumerate(values) if i != k)
        groups.setdefault(other, []).append((values[k], status, J))
    for other, pts in groups.items():
        xs = [as_number(x) for x, _, _ in pts]
        numeric = all(x is not None for x in xs)
        pos = xs if numeric else list(range(len(pts)))
        ok = [(p, J) for p, (_, s, J) in zip(pos, pts) if s == "ok" and J is not None]
        label = ", ".join(f"{keys[i]}={v}" for i, v in
                          enumerate(o for o in other)) if other else None
        if ok:
            ax.plot([p for p, _ in ok], [J for _, J in ok], "o-", label=label)
        bad = [p for p, (_, s, _) in zip(pos, pts) if s != "ok"]
        if bad:
            ax.plot(bad, [0] * len(bad), "rx", transform=ax.get_xaxis_transform(),
                    label="failed" if label is None else label + " failed")
        if not numeric:
            ax.set_xticks(pos)
            ax.set_xticklabels([x for x, _, _ in pts], rotation=30)
    ax.set_xlabel(keys[k])
    ax.set_ylabel("J")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    if len(groups) > 1 or any(s != "ok" for _, s, _ in points):
        ax.legend(fontsize=7)


def main(argv):
    args = [a for a in argv[1:] if a != "--"]
    if len(args) != 1:
        print("usage: plot_sweep.py [--] DIR", file=sys.stderr)
        return 2
    d = args[0]
    plt = import_pyplot()
    if plt is None:
        print("plot_sweep.py: matplotlib is not installed (python3-matplotlib)", file=sys.stderr)
        return 3
    keys, points = read_sweep(os.path.join(d, "sweep.csv"))
    heat = len(keys) == 2 and all(as_number(v) is not None for p in points for v in p[0])
    rows = 2 if heat else 1
    fig, axes = plt.subplots(rows, len(keys), figsize=(5 * len(keys), 4 * rows), squeeze=False)
    for k in range(len(keys)):
        panel(axes[0][k], keys, points, k)
    if heat:
        xs = sorted({as_number(p[0][0]) for p in points})
        ys = sorted({as_number(p[0][1]) for p in points})
        grid = [[math.nan] * len(xs) for _ in ys]
        for values, status, J in points:
            if status == "ok" and J is not None and J > 0:
                grid[ys.index(as_number(values[1]))][xs.index(as_number(values[0]))] = math.log10(J)
        im = axes[1][0].imshow(grid, origin="lower", aspect="auto",
                               extent=[0, len(xs), 0, len(ys)])
        axes[1][0].set_xticks([i + 0.5 for i in range(len(xs))], [f"{x:g}" for x in xs])
        axes[1][0].set_yticks([i + 0.5 for i in range(len(ys))], [f"{y:g}" for y in ys])
        axes[1][0].set_xlabel(keys[0])
        axes[1][0].set_ylabel(keys[1])
        fig.colorbar(im, ax=axes[1][0], label="log10 J")
        axes[1][1].axis("off")
    fig.suptitle(f"fjr sweep: {os.path.basename(os.path.abspath(d))}")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "sweep.png"), dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
