#!/usr/bin/env python3
"""What a new user sees, through the real `fjr` binary:
- no or an unknown subcommand: exit 2 and one line listing the subcommands;
- a sampled run also reports the continuous J of the same scenario and the relative difference
  (stdout and summary.json "continuous_reference"), and the continuous run's banner names CVODE;
- SIGINT during an --in-process run: summary.json with status "timeout" and "interrupted by
  signal 2", exit 130 = 128 + SIGINT (not a bare death by signal, and not the 3 of a lost node).

usage: test_cli_user_edges.py FJR_BINARY SOURCE_ROOT
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time


def main():
    fjr, src = sys.argv[1], sys.argv[2]
    scn = os.path.join(src, "scenarios", "paper_r10.yaml")
    fails = []

    for args, want in (([], "expected a subcommand (run, optimize"),
                       (["frobnicate"], "got 'frobnicate'")):
        p = subprocess.run([fjr] + args, capture_output=True, text=True, timeout=30)
        lines = p.stderr.strip().splitlines()
        if p.returncode != 2 or len(lines) != 1 or want not in lines[0]:
            fails.append(f"fjr {' '.join(args)}: exit {p.returncode}, stderr {p.stderr!r}")

    with tempfile.TemporaryDirectory(prefix="fjr_edges.") as tmp:
        out = os.path.join(tmp, "ip")
        p = subprocess.run([fjr, "run", scn, "--in-process", "--no-plot", "--out", out],
                           capture_output=True, text=True, timeout=60)
        s = json.load(open(os.path.join(out, "summary.json")))
        ref = s.get("continuous_reference") or {}
        jc = (ref.get("J") or [None])[0]
        rd = (ref.get("J_rel_diff") or [None])[0]
        js = s["members"][0]["J"]
        if p.returncode != 0 or jc is None or rd is None:
            fails.append(f"in-process run: exit {p.returncode}, continuous_reference {ref!r}")
        else:
            if abs(jc - 5.6160831238) > 1e-8:
                fails.append(f"continuous J {jc} is not the paper's 5.6160831238")
            if abs(rd - (js - jc) / jc) > 1e-15:
                fails.append(f"J_rel_diff {rd} != (J - J_cont)/J_cont")
            if f"continuous J = {jc:.10g}" not in p.stdout:
                fails.append(f"stdout does not print the continuous J: {p.stdout!r}")
        out = os.path.join(tmp, "cont")
        p = subprocess.run([fjr, "run", scn, "--continuous", "--no-plot", "--out", out],
                           capture_output=True, text=True, timeout=60)
        first = p.stdout.splitlines()[0] if p.stdout else ""
        if p.returncode != 0 or "CVODE" not in first or "zoh" in first:
            fails.append(f"continuous banner: {first!r}")

        # SIGINT in the middle of a long in-process run (9 members, h = 20 us: about 4 s).
        out = os.path.join(tmp, "sigint")
        ens = os.path.join(src, "scenarios", "ensemble9.yaml")
        proc = subprocess.Popen([fjr, "run", ens, "--in-process", "--no-plot", "--h", "0.00002",
                                 "--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True)
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        try:
            so, se = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            so, se = proc.communicate()
            fails.append("SIGINT: fjr did not stop within 60 s")
        rc = proc.returncode
        try:
            s = json.load(open(os.path.join(out, "summary.json")))
        except (OSError, ValueError):
            s = {}
        reason = ((s.get("members") or [{}])[0]).get("reason", "")
        if rc != 130 or s.get("status") != "timeout" or "interrupted by signal 2" not in reason:
            fails.append(f"SIGINT: exit {rc}, status {s.get('status')!r}, reason {reason!r}, "
                         f"stderr {se[-300:]!r}")

    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
