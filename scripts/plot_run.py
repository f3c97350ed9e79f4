#!/usr/bin/env python3
"""Plots one run directory of `fjr run ... --out DIR`.

    scripts/plot_run.py [--] DIR [--trace FILE]

(fjr passes "--" before DIR, so that a folder named like an option, "-h", is still the folder.)

Reads DIR/trace.csv (header t,x1,x2,x3,x4,x_d,e1,e2,e3,e4,u,u_ss) and, for the titles and the
tube radius, DIR/summary.json and DIR/scenario.resolved.yaml when they exist. Writes
DIR/states.png (x1..x4 with x_d), DIR/errors.png (e1..e4 with the +-tube band, and |e_i| on a
log scale) and DIR/input.png (u and u_ss, and u - u_ss); with DIR/latency.csv (a real-time
run: step,latency_us) also DIR/latency.png (latency over time against the deadline).

Needs matplotlib; without it the script says so on stderr and exits 3.
"""
import csv
import json
import os
import re
import sys

COLUMNS = ["t", "x1", "x2", "x3", "x4", "x_d", "e1", "e2", "e3", "e4", "u", "u_ss"]


def import_pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        # A python3 from pyenv or a venv may shadow the system one that has matplotlib.
        system = "/usr/bin/python3"
        if (os.path.exists(system) and os.path.realpath(sys.executable) != os.path.realpath(system)
                and not os.environ.get("FJR_PLOT_REEXEC")):
            os.environ["FJR_PLOT_REEXEC"] = "1"
            os.execv(system, [system] + sys.argv)
        return None


def read_trace(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            raise ValueError(f"{path}: empty file")
        header = [h.strip() for h in header]
        missing = [c for c in COLUMNS if c not in header]
        if missing:
            raise ValueError(f"{path}: missing columns {', '.join(missing)}")
        idx = {c: header.index(c) for c in COLUMNS}
        data = {c: [] for c in COLUMNS}
        for row in reader:
            if not row:
                continue
            for c in COLUMNS:
                data[c].append(float(row[idx[c]]))
    if not data["t"]:
        raise ValueError(f"{path}: no rows")
    return data


def read_summary(run_dir):
    path = os.path.join(run_dir, "summary.json")
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def read_tube_radius(run_dir, default=0.01):
    """tube_radius from scenario.resolved.yaml (a flow mapping line `metrics: {...}`)."""
    path = os.path.join(run_dir, "scenario.resolved.yaml")
    try:
        with open(path) as f:
            for line in f:
                m = re.search(r"tube_radius:\s*([-+0-9.eE]+)", line)
                if m:
                    return float(m.group(1))
    except (OSError, ValueError):
        pass
    return default


def title_of(summary, run_dir):
    if not summary:
        return os.path.basename(os.path.normpath(run_dir))
    parts = [summary.get("scenario") or os.path.basename(os.path.normpath(run_dir))]
    if "mode" in summary:
        parts.append(summary["mode"])
    if summary.get("hold") == "none" and "h_s" in summary:  # continuous: the output grid
        parts.append(f"traced every {summary['h_s'] * 1e3:g} ms")
    elif "hold" in summary and "h_s" in summary:
        parts.append(f"{summary['hold']}, h = {summary['h_s'] * 1e3:g} ms")
    members = summary.get("members") or []
    if members:
        j = members[0].get("J")
        parts.append("J = " + (f"{j:.10g}" if isinstance(j, (int, float)) else
                               f"null ({members[0].get('reason', members[0].get('status', ''))})"))
    return " | ".join(parts)


def literal(text):
    """text as matplotlib shows it literally: a scenario name or a folder such as "$\\frac{$" is
    no mathtext (an unescaped pair of "$" is, and a bad one makes savefig fail)."""
    return str(text).replace("$", r"\$")


def save_figure(plt, fig, run_dir, name, title=None):
    """Writes fig to run_dir/name (120 dpi) under the title (shown literally), closes it,
    returns the path."""
    if title is not None:
        fig.suptitle(literal(title))
    fig.tight_layout()
    path = os.path.join(run_dir, name)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv):
    args = argv[1:]
    folder_follows = bool(args) and args[0] == "--"
    if folder_follows:
        args = args[1:]
    if not args or (not folder_follows and args[0] in ("-h", "--help")):
        print(__doc__.strip())
        return 0 if args else 2
    run_dir = args[0]
    trace = os.path.join(run_dir, "trace.csv")
    if len(args) >= 3 and args[1] == "--trace":
        trace = args[2]

    plt = import_pyplot()
    if plt is None:
        print("plot_run.py: matplotlib is not installed; no plots written "
              "(Debian: apt-get install python3-matplotlib)", file=sys.stderr)
        return 3

    try:
        d = read_trace(trace)
    except (OSError, ValueError) as e:
        print(f"plot_run.py: {e}", file=sys.stderr)
        return 1
    summary = read_summary(run_dir)
    title = title_of(summary, run_dir)
    radius = read_tube_radius(run_dir)
    t = d["t"]
    written = []

    # States with the reference.
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(9, 9))
    labels = ["x1 link angle [rad]", "x2 link rate [rad/s]", "x3 motor angle [rad]",
              "x4 motor rate [rad/s]"]
    for i, ax in enumerate(axes):
        ax.plot(t, d[f"x{i + 1}"], label=f"x{i + 1}")
        if i == 0:
            ax.plot(t, d["x_d"], "--", label="x_d")
            ax.legend(loc="best")
        ax.set_ylabel(labels[i])
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    written.append(save_figure(plt, fig, run_dir, "states.png", title))

    # Errors with the tube band, and |e| on a log scale.
    fig, axes = plt.subplots(5, 1, sharex=True, figsize=(9, 11),
                             gridspec_kw={"height_ratios": [1, 1, 1, 1, 1.6]})
    for i in range(4):
        ax = axes[i]
        e = d[f"e{i + 1}"]
        ax.axhspan(-radius, radius, color="tab:green", alpha=0.15, label=f"±{radius:g}")
        ax.plot(t, e, color=f"C{i}", label=f"e{i + 1}")
        # Linear inside the tube, logarithmic outside: the band and the transient both show.
        ax.set_yscale("symlog", linthresh=radius)
        ax.set_ylabel(f"e{i + 1}")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right")
    ax = axes[4]
    for i in range(4):
        mag = [abs(v) if abs(v) > 0 else float("nan") for v in d[f"e{i + 1}"]]
        ax.semilogy(t, mag, color=f"C{i}", label=f"|e{i + 1}|")
    ax.axhline(radius, color="tab:green", linestyle="--", label=f"tube {radius:g}")
    ax.set_ylabel("|e_i|")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right", ncol=5)
    axes[-1].set_xlabel("t [s]")
    written.append(save_figure(plt, fig, run_dir, "errors.png", title))

    # Input and its steady-state value.
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    axes[0].plot(t, d["u"], label="u")
    axes[0].plot(t, d["u_ss"], "--", label="u_ss")
    axes[0].set_ylabel("input [N m]")
    axes[0].legend(loc="best")
    axes[0].grid(True, alpha=0.3)
    axes[1].plot(t, [a - b for a, b in zip(d["u"], d["u_ss"])], color="C2", label="u - u_ss")
    axes[1].set_ylabel("u - u_ss [N m]")
    axes[1].legend(loc="best")
    axes[1].grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    written.append(save_figure(plt, fig, run_dir, "input.png", title))

    hist = os.path.join(run_dir, "history.csv")
    if os.path.exists(hist):
        written.append(plot_convergence(plt, hist, run_dir, title))
    lat = os.path.join(run_dir, "latency.csv")
    if os.path.exists(lat):
        written.append(plot_latency(plt, lat, run_dir, title, summary))
    robust = os.path.join(run_dir, "robust.csv")
    if os.path.exists(robust):
        written.append(plot_robust(plt, robust, run_dir, title))

    for p in written:
        print(f"wrote {p}")
    return 0


def plot_convergence(plt, hist, run_dir, title):
    """convergence.png: J of every evaluated point and the best J so far (fjr optimize)."""
    import csv
    evals, J = [], []
    with open(hist) as f:
        for row in csv.DictReader(f):
            if row["kind"] not in ("point", "start") or row["status"] != "ok":
                continue
            evals.append(int(row["evaluation"]))
            J.append(float(row["J"]))
    best, b = [], float("inf")
    for v in J:
        b = min(b, v)
        best.append(b)
    fig, ax = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    ax[0].plot(evals, J, ".", ms=3, label="J at the evaluated point")
    ax[0].plot(evals, best, "-", label="best J")
    ax[0].set_ylabel("J")
    ax[0].set_yscale("log")
    ax[0].legend()
    if best:
        gap = [max(v - best[-1], 1e-16) for v in best]
        ax[1].semilogy(evals, gap, "-")
    ax[1].set_ylabel("best J - final best J")
    ax[1].set_xlabel("evaluation")
    for a in ax:
        a.grid(True, alpha=0.3)
    return save_figure(plt, fig, run_dir, "convergence.png", title)


def plot_latency(plt, lat, run_dir, title, summary):
    """latency.png: PlantState(k) sent to ControlCommand(k) received, measured by the plant."""
    steps, us, missing = [], [], []
    with open(lat) as f:
        for row in csv.DictReader(f):
            if row["latency_us"] == "":
                missing.append(int(row["step"]))
                continue
            steps.append(int(row["step"]))
            us.append(float(row["latency_us"]))
    timing = (summary or {}).get("timing", {})
    h = (summary or {}).get("h_s", 0.0) or 0.0
    fig, ax = plt.subplots(figsize=(9, 4.5))
    x = [k * h for k in steps] if h else steps
    ax.semilogy(x, [max(v, 1e-3) for v in us], ".", ms=2, label="latency (max per stride)")
    if "deadline_us" in timing:
        ax.axhline(timing["deadline_us"], color="tab:red", linestyle="--",
                   label=f"deadline {timing['deadline_us']:g} us")
    if missing:
        xm = [k * h for k in missing] if h else missing
        ax.plot(xm, [timing.get("deadline_us", 1.0)] * len(xm), "x", color="tab:red",
                label="no command")
    ax.set_xlabel("t [s]" if h else "step")
    ax.set_ylabel("latency [us]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right")
    lat_s = timing.get("latency_us", {})
    ax.set_title(f"{literal(title)}\nmedian {lat_s.get('median', 0):.1f} us, p99 {lat_s.get('p99', 0):.1f} us, "
                 f"max {lat_s.get('max', 0):.1f} us, {timing.get('misses', 0)} misses")
    return save_figure(plt, fig, run_dir, "latency.png")


def plot_robust(plt, path, run_dir, title):
    """robust.png: J of the nominal and the robust optimum on every held-out plant (fjr optimize
    with a robust objective): the empirical distribution functions and J per plant."""
    nominal, robust = [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            nominal.append(float(row["J_nominal_optimum"]))
            robust.append(float(row["J_robust_optimum"]))
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    for values, label in ((nominal, "nominal optimum"), (robust, "robust optimum")):
        v = sorted(x for x in values if x == x)
        if v:
            ax[0].step(v, [(i + 1) / len(v) for i in range(len(v))], where="post",
                       label=f"{label}: mean {sum(v) / len(v):.6g}, worst {v[-1]:.6g}")
    ax[0].set_xlabel("J on a held-out plant")
    ax[0].set_ylabel("fraction of plants with J below")
    ax[0].legend(loc="lower right", fontsize=8)
    ax[1].plot(nominal, robust, ".", ms=5)
    lo = min(nominal + robust)
    hi = max(nominal + robust)
    ax[1].plot([lo, hi], [lo, hi], "--", color="gray", label="equal J")
    ax[1].set_xlabel("J, nominal optimum")
    ax[1].set_ylabel("J, robust optimum")
    ax[1].legend(loc="upper left", fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
    return save_figure(plt, fig, run_dir, "robust.png", title + " (held-out plants)")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
