#!/usr/bin/env python3
"""`fjr paper --out DIR` through the real binary: every case runs, the report states the
paper's numbers beside fjr's, the distributed J equals the in-process J bit for bit, the
optimum found from the paper's gains is below the paper's J, and Figs. 2-11 are written when
matplotlib is there.

usage: test_paper_report.py FJR_BINARY DOMAIN
"""
import json
import os
import subprocess
import sys
import tempfile

FIGS = ["fig02_states.png", "fig03_link_vs_reference.png", "fig04_e1_e2_r10.png",
        "fig05_e3_r10.png", "fig06_e4_r10.png", "fig07_input_r10.png", "fig08_input_r01.png",
        "fig09_e1_e2_r01.png", "fig10_errors_noise.png", "fig11_input_noise.png"]


def has_matplotlib():
    for py in ("/usr/bin/python3", sys.executable):
        if os.path.exists(py) and subprocess.run([py, "-c", "import matplotlib"],
                                                 capture_output=True).returncode == 0:
            return True
    return False


def main():
    fjr, domain = sys.argv[1], sys.argv[2]
    failures = []
    with tempfile.TemporaryDirectory(prefix="fjr_paper.") as tmp:
        out = os.path.join(tmp, "report dir")  # a space in the path on purpose
        p = subprocess.run([fjr, "paper", "--out", out, "--domain", domain],
                           capture_output=True, text=True, timeout=240)
        sys.stderr.write(p.stderr)
        if p.returncode != 0:
            print(f"FAIL: fjr paper exited {p.returncode}")
            return 1
        md = open(os.path.join(out, "report.md")).read()
        html = open(os.path.join(out, "report.html")).read()

        def summary(case):
            with open(os.path.join(out, case, "summary.json")) as f:
                return json.load(f)

        cont = summary("r10_continuous")["members"][0]
        ip = summary("r10_in_process")["members"][0]
        dist = summary("r10_distributed")["members"][0]
        opt = summary("r10_optimum")["optimizer"]
        if f"{cont['J']:.10g}" not in md:
            failures.append(f"continuous J {cont['J']:.10g} not in report.md")
        if f"{cont['u0']:.8g}" not in md:
            failures.append("u(0) of the continuous run not in report.md")
        if ip["J"] != dist["J"]:
            failures.append(f"distributed J {dist['J']!r} != in-process {ip['J']!r}")
        if "bit-identical." not in md or "NOT identical" in md:
            failures.append("report.md does not state that distributed == in-process")
        if not opt["best_J_continuous"] < cont["J"]:
            failures.append("the optimum is not below the paper's J")
        if "are not optimal" not in md or "are not optimal" not in html:
            failures.append("the finding that the paper's gains are not optimal is missing")
        if has_matplotlib():
            for f in FIGS:
                if not os.path.getsize(os.path.join(out, f)) > 10000:
                    failures.append(f"{f} missing or empty")
                if f not in md or f not in html:
                    failures.append(f"{f} not referenced by the report")
        else:
            print("matplotlib not installed: figures not checked")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
