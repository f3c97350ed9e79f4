#!/usr/bin/env python3
"""Writes the paper report from the run folders that `fjr paper --out DIR` made.

    scripts/paper_report.py [--] DIR

Reads DIR/<case>/summary.json and DIR/<case>/trace.csv for the cases r10_continuous,
r01_continuous, noise_continuous, r10_in_process, r10_distributed, r10_optimum and r01_optimum
(missing ones are reported as missing), redraws the paper's Figs. 2-11 as DIR/fig02_states.png ..
DIR/fig11_input_noise.png, and writes DIR/report.md and its HTML twin DIR/report.html: the
paper's printed numbers beside fjr continuous, fjr distributed and the optimum found from the
paper's gains, with relative differences.

Camino, J. F. and Fioravanti, A. R., "Control of a single-link flexible-joint robot via
backstepping" (School of Mechanical Engineering, University of Campinas). The printed numbers
below are the ones of its Sec. 4 (they are rounded to two digits there).

Exit codes: 0 written, 1 a case folder unreadable, 2 bad arguments. Without matplotlib the report
is written without figures.
"""
import csv
import html
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_run import import_pyplot  # noqa: E402  (beside this file, installed or in scripts/)

# The numbers printed in the paper's Sec. 4 (rounded there), per case.
PAPER = {
    "r10": {"gains": [3.28, -703.66, 1416.4, 25.2], "u0": 1.24, "int_du2": 0.42,
            "tube_e1": 1.7, "tube_e2": 1.7, "tube_e3": 1.6, "tube_e4": 0.5},
    "r01": {"gains": [4.16, -979.04, 1020.5, 146.99], "u0": 5.11, "int_du2": 1.39,
            "tube_e1": 0.9, "tube_e2": 0.9},
}
CASES = ["r10_continuous", "r01_continuous", "noise_continuous", "r10_in_process",
         "r10_distributed", "r10_optimum", "r01_optimum"]


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_trace(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError:
        return None
    if len(rows) < 2:
        return None
    head = [h.strip() for h in rows[0]]
    cols = {h: [] for h in head}
    for r in rows[1:]:
        if len(r) != len(head):
            continue
        for h, v in zip(head, r):
            cols[h].append(float(v))
    return cols


def member0(summary):
    if not summary or not summary.get("members"):
        return {}
    return summary["members"][0]


def rel(a, b):
    """(a - b) / |b| as text, or '' when either is missing."""
    if not isinstance(a, (int, float)) or not isinstance(b, (int, float)) or b == 0:
        return ""
    return f"{(a - b) / abs(b):+.2e}"


def num(v, digits=10):
    if v is None:
        return "–"
    if isinstance(v, (int, float)):
        return f"{v:.{digits}g}"
    return str(v)


def xd_dot(t):
    """x_d = 1 + 0.5 cos t + 0.5 cos 5t (the paper's reference)  =>  x_d' = -0.5 sin t - 2.5 sin 5t."""
    return [-0.5 * math.sin(s) - 2.5 * math.sin(5 * s) for s in t]


def figures(plt, out, traces, radius):
    """The paper's Figs. 2-11 redrawn from the continuous runs; returns [(file, caption)]."""
    made = []

    def save(fig, name, caption):
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)
        made.append((name, caption))

    def errors(d, which, name, caption):
        fig, ax = plt.subplots(figsize=(8, 3.6))
        for i in which:
            ax.plot(d["t"], d[f"e{i}"], label=f"e{i}")
        ax.axhspan(-radius, radius, color="tab:green", alpha=0.2, label=f"tube ±{radius:g}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("tracking error")
        ax.grid(True, alpha=0.3)
        ax.legend()
        save(fig, name, caption)

    def inputs(d, name, caption):
        fig, ax = plt.subplots(figsize=(8, 3.6))
        ax.plot(d["t"], d["u"], label="u")
        ax.plot(d["t"], d["u_ss"], "--", label="u_ss")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("torque [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend()
        save(fig, name, caption)

    def positions_velocities(top, bottom, t, name, caption):
        """Positions above velocities against t; each a list of (values, line style, label)."""
        fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5.5))
        for a, series, ylabel in ((ax[0], top, "position [rad]"),
                                  (ax[1], bottom, "velocity [rad/s]")):
            for y, style, label in series:
                a.plot(t, y, style, label=label)
            a.set_ylabel(ylabel)
            a.grid(True, alpha=0.3)
            a.legend()
        ax[1].set_xlabel("t [s]")
        save(fig, name, caption)

    d = traces.get("r10_continuous")
    if d:
        t = d["t"]
        positions_velocities([(d["x1"], "-", "x1 (link)"), (d["x3"], "--", "x3 (motor)")],
                             [(d["x2"], "-", "x2 (link)"), (d["x4"], "--", "x4 (motor)")],
                             t, "fig02_states.png",
                             "Fig. 2: link and motor positions and velocities (R = 10)")
        positions_velocities([(d["x1"], "-", "x1"), (d["x_d"], "--", "x_d")],
                             [(d["x2"], "-", "x2"), (xd_dot(t), "--", "x_d'")],
                             t, "fig03_link_vs_reference.png",
                             "Fig. 3: link and reference trajectory (R = 10)")
        errors(d, [1, 2], "fig04_e1_e2_r10.png", "Fig. 4: tracking errors e1, e2 (R = 10)")
        errors(d, [3], "fig05_e3_r10.png", "Fig. 5: tracking error e3 (R = 10)")
        errors(d, [4], "fig06_e4_r10.png", "Fig. 6: tracking error e4 (R = 10)")
        inputs(d, "fig07_input_r10.png", "Fig. 7: control law u and u_ss (R = 10)")
    d = traces.get("r01_continuous")
    if d:
        inputs(d, "fig08_input_r01.png", "Fig. 8: control law u and u_ss (R = 0.1)")
        errors(d, [1, 2], "fig09_e1_e2_r01.png", "Fig. 9: tracking errors e1, e2 (R = 0.1)")
    d = traces.get("noise_continuous")
    if d:
        errors(d, [1, 2, 3, 4], "fig10_errors_noise.png",
               "Fig. 10: tracking error e(t) under Gaussian motor-torque noise (R = 10)")
        inputs(d, "fig11_input_noise.png", "Fig. 11: control law u under the disturbance (R = 10)")
    return made


def comparison_rows(cont, dist, paper):
    """(quantity, paper, fjr continuous, rel. diff, fjr distributed, rel. diff) rows."""
    rows = []
    c, d = member0(cont), member0(dist)
    ct, dt = c.get("tube_s") or {}, d.get("tube_s") or {}
    for key, label, cv, dv in [
            ("u0", "u(0) [N m]", c.get("u0"), d.get("u0")),
            ("int_du2", "∫(u − u_ss)² dt", c.get("int_du2"), d.get("int_du2")),
            ("tube_e1", "tube time e1 [s]", ct.get("e1"), dt.get("e1")),
            ("tube_e2", "tube time e2 [s]", ct.get("e2"), dt.get("e2")),
            ("tube_e3", "tube time e3 [s]", ct.get("e3"), dt.get("e3")),
            ("tube_e4", "tube time e4 [s]", ct.get("e4"), dt.get("e4"))]:
        if key not in paper:
            continue
        p = paper[key]
        rows.append((label, num(p), num(cv, 8), rel(cv, p), num(dv, 8), rel(dv, p)))
    rows.append(("J", "(not printed)", num(c.get("J")), "", num(d.get("J")), rel(d.get("J"), c.get("J"))
                 + (" vs continuous" if d.get("J") is not None else "")))
    return rows


def md_table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(x) for x in r) + " |" for r in rows]
    return "\n".join(out)


def html_table(head, rows):
    h = "".join(f"<th>{html.escape(x)}</th>" for x in head)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{b}</tbody></table>"


def main(argv):
    folder_follows = len(argv) == 3 and argv[1] == "--"  # fjr paper passes "--" before DIR
    if folder_follows:
        argv = [argv[0], argv[2]]
    if len(argv) != 2 or (not folder_follows and argv[1] in ("-h", "--help")):
        print(__doc__.strip())
        return 0 if len(argv) == 2 else 2
    out = argv[1]
    if not os.path.isdir(out):
        print(f"paper_report.py: {out}: not a directory", file=sys.stderr)
        return 2
    summaries = {c: read_json(os.path.join(out, c, "summary.json")) for c in CASES}
    traces = {c: read_trace(os.path.join(out, c, "trace.csv"))
              for c in ("r10_continuous", "r01_continuous", "noise_continuous")}
    missing = [c for c in CASES if summaries[c] is None]

    plt = import_pyplot()
    figs = figures(plt, out, traces, 0.01) if plt else []

    # Sections: (title, paragraphs, tables as (head, rows)).
    sections = []
    head = ["quantity", "paper", "fjr continuous", "rel. diff", "fjr distributed (zoh, h = 1 ms)",
            "rel. diff"]
    sections.append(("R = 10: the paper's numbers against fjr", [
        "The paper prints its figures rounded to two digits; fjr continuous evaluates the control "
        "law inside CVODE (the paper's mathematics), fjr distributed is the sampled loop over "
        "Fast DDS with a zero-order hold at h = 1 ms."],
        [(head, comparison_rows(summaries["r10_continuous"], summaries["r10_distributed"],
                                PAPER["r10"]))]))
    sections.append(("R = 0.1: the paper's numbers against fjr continuous", [],
                     [(head[:4], [r[:4] for r in comparison_rows(summaries["r01_continuous"], None,
                                                                 PAPER["r01"])])]))
    ip, di = member0(summaries["r10_in_process"]), member0(summaries["r10_distributed"])
    same = (ip.get("J") is not None and ip.get("J") == di.get("J")
            and ip.get("int_du2") == di.get("int_du2"))
    sections.append(("Distributed against in-process", [
        f"J in process {num(ip.get('J'), 17)}, distributed over DDS {num(di.get('J'), 17)}: "
        + ("bit-identical." if same else "NOT identical.")], []))

    opt_rows, opt_text = [], []
    for case, cont, name in (("r10_optimum", "r10_continuous", "R = 10"),
                             ("r01_optimum", "r01_continuous", "R = 0.1")):
        o = (summaries[case] or {}).get("optimizer") or {}
        jp = member0(summaries[cont]).get("J")
        jo = o.get("best_J_continuous")
        opt_rows.append((name, num(PAPER[case[:3]]["gains"]), num(jp),
                         "[" + ", ".join(num(g, 8) for g in o.get("best_gains", [])) + "]",
                         num(jo), rel(jp, jo)))
        if isinstance(jp, (int, float)) and isinstance(jo, (int, float)) and jo < jp:
            opt_text.append(f"{name}: the paper's gains give J = {jp:.8g}, "
                            f"{100 * (jp - jo) / jo:.2f} % above the optimum {jo:.8g} that "
                            f"`fjr optimize` finds from them in {o.get('episodes', '?')} episodes.")
    sections.append(("The paper's gains are not optimal", opt_text + [
        "J is the continuous-time cost of Sec. 3 (the law inside CVODE) at both gain vectors."],
        [(["case", "paper gains", "J (paper gains)", "optimum gains", "J (optimum)",
           "paper above optimum"], opt_rows)]))
    if missing:
        sections.append(("Missing cases", [", ".join(missing) + ": no summary.json (see the log of "
                                           "`fjr paper`)."], []))

    md = ["# The paper, reproduced by fjr", "",
          "Camino & Fioravanti, *Control of a single-link flexible-joint robot via backstepping*. "
          "Written by `fjr paper`; every number below comes from the run folders beside this file.",
          ""]
    hd = ["<!doctype html><html><head><meta charset='utf-8'><title>fjr: the paper, reproduced"
          "</title><style>body{font-family:sans-serif;max-width:60em;margin:auto}"
          "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 6px}"
          "img{max-width:100%}</style></head><body>",
          "<h1>The paper, reproduced by fjr</h1>",
          "<p>Camino &amp; Fioravanti, <i>Control of a single-link flexible-joint robot via "
          "backstepping</i>. Written by <code>fjr paper</code>; every number below comes from the "
          "run folders beside this file.</p>"]
    for title, paras, tables in sections:
        md += [f"## {title}", ""]
        hd.append(f"<h2>{html.escape(title)}</h2>")
        for p in paras:
            md += [p, ""]
            hd.append(f"<p>{html.escape(p)}</p>")
        for th, rows in tables:
            md += [md_table(th, rows), ""]
            hd.append(html_table(th, rows))
    md += ["## Figures", ""]
    hd.append("<h2>Figures</h2>")
    if not figs:
        md += ["(matplotlib is not installed: no figures)", ""]
        hd.append("<p>(matplotlib is not installed: no figures)</p>")
    for name, caption in figs:
        md += [f"![{caption}]({name})", "", f"*{caption}*", ""]
        hd.append(f"<figure><img src='{html.escape(name)}' alt='{html.escape(caption)}'>"
                  f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    hd.append("</body></html>")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(md))
    with open(os.path.join(out, "report.html"), "w") as f:
        f.write("\n".join(hd) + "\n")
    print(f"wrote {os.path.join(out, 'report.md')}, report.html and {len(figs)} figures")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
