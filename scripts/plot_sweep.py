#!/usr/bin/env python3
"""Plots the folder of `fjr sweep ... --out DIR`.

    scripts/plot_sweep.py [--] DIR [--out PNG]
    scripts/plot_sweep.py [--] DIR1 DIR2 ... --out PNG

(fjr passes "--" before DIR, so that a folder named like an option is still the folder.)
With several folders (sweeps of one and the same key, e.g. the paper's gains and --optimize),
one panel overlays their J, one line per folder, named by the folder.

Reads DIR/sweep.csv (header: the swept keys, then status,J,J_e,tube_e1..tube_e4,wall_s and,
with --optimize, l1..l4,evaluations) and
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



def as_number(text):
    try:
        return float(text)
    except ValueError:
        return None


def read_sweep(path):
    """The swept keys (the columns before `status`) and the points (values, status, J)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    keys = header[:header.index("status")]
    points = []
    for r in body:
        values = r[:len(keys)]
        rest = dict(zip(header[len(keys):], r[len(keys):]))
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


def overlay(plt, dirs, out):
    """One panel: J against the one swept key of every folder, one line per folder."""
    fig, ax = plt.subplots(figsize=(6, 4))
    key = None
    for n, d in enumerate(dirs):
        keys, points = read_sweep(os.path.join(d, "sweep.csv"))
        if len(keys) != 1 or (key is not None and keys[0] != key):
            print(f"plot_sweep.py: {d}: several folders need one and the same swept key",
                  file=sys.stderr)
            return 2
        key = keys[0]
        name = os.path.basename(os.path.abspath(d))
        ok = [(as_number(v[0]), J) for v, st, J in points if st == "ok" and J is not None]
        bad = [as_number(v[0]) for v, st, _ in points if st != "ok"]
        line = ax.plot([x for x, _ in ok], [J for _, J in ok], "o-", label=name)[0]
        if bad:
            ax.plot(bad, [0.03 + 0.05 * n] * len(bad), "x", color=line.get_color(),
                    transform=ax.get_xaxis_transform(), label=name + ": failed (diverged)")
    ax.set_xlabel(key)
    ax.set_ylabel("J")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    return 0


def main(argv):
    args = [a for a in argv[1:] if a != "--"]
    out = None
    if "--out" in args:
        i = args.index("--out")
        if i + 1 >= len(args):
            print("usage: plot_sweep.py [--] DIR [DIR ...] [--out PNG]", file=sys.stderr)
            return 2
        out = args[i + 1]
        del args[i:i + 2]
    if not args or (len(args) > 1 and out is None):
        print("usage: plot_sweep.py [--] DIR | DIR DIR ... --out PNG", file=sys.stderr)
        return 2
    plt = import_pyplot()
    if plt is None:
        print("plot_sweep.py: matplotlib is not installed (python3-matplotlib)", file=sys.stderr)
        return 3
    if len(args) > 1:
        return overlay(plt, args, out)
    d = args[0]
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
    fig.savefig(out or os.path.join(d, "sweep.png"), dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
