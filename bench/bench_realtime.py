#!/usr/bin/env python3
"""Latency distribution and miss rate of real-time paced episodes (issue: real-time runs).

Runs `fjr run SCENARIO --realtime --rtf 1` over DDS on loopback (the nodes' default participant) and,
as the baseline in the same process tree, `--in-process --realtime --rtf 1`, for

  h = 1 ms,  zero-order hold, deadline 0.5 ms   (scenarios/paper_r10.yaml)
  h = 10 ms, affine hold,     deadline 0.5 ms   (scenarios/paper_r10_affine_10ms.yaml)

with B = 1 and T seconds (default 7, the paper's horizon), and prints per row: wall time,
achieved real-time factor, latency median / p99 / p99.9 / max (PlantState(k) sent to
ControlCommand(k) received, measured in the plant), misses and the miss rate, and the machine's
load average at the start (other builds and tests share this machine). Usage:

  bench/bench_realtime.py [--fjr build/apps/fjr] [--T 7] [--domain-base 230] [--repeat 1]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

CASES = [("h = 1 ms, zoh", "paper_r10.yaml", 0.001), ("h = 10 ms, affine", "paper_r10_affine_10ms.yaml", 0.01)]


def scenario_with(src, T, tmp, name):
    text = open(os.path.join(ROOT, "scenarios", src)).read()
    text = re.sub(r"(?m)^T:.*$", f"T: {T}", text)
    text += "\npacing: {mode: realtime, rtf: 1.0, deadline: 0.0005, on_miss: hold}\n"
    path = os.path.join(tmp, name + ".yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def run(fjr, scen, out, extra, timeout):
    cmd = [fjr, "run", scen, "--out", out, "--no-plot"] + extra
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    try:
        with open(os.path.join(out, "summary.json")) as f:
            return p.returncode, json.load(f)
    except OSError:
        sys.stderr.write(p.stderr)
        return p.returncode, None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fjr", default=os.path.join(ROOT, "build", "apps", "fjr"))
    ap.add_argument("--T", type=float, default=7.0)
    ap.add_argument("--domain-base", type=int, default=230)
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    load = os.getloadavg()
    print(f"load average at start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          f"({os.cpu_count()} CPUs; other work shares this machine)")
    print(f"{'case':<20} {'mode':<12} {'wall s':>7} {'rtf':>7} {'med us':>8} {'p99 us':>8} "
          f"{'p99.9 us':>9} {'max us':>9} {'misses':>7} {'rate':>8}")
    n = 0
    with tempfile.TemporaryDirectory() as tmp:
        for label, src, h in CASES:
            scen = scenario_with(src, a.T, tmp, f"rt_{n}")
            for rep in range(a.repeat):
                for mode, extra in (("in-process", ["--in-process"]),
                                    ("DDS", ["--domain", str(a.domain_base + n)])):
                    n += 1
                    out = os.path.join(tmp, f"out_{n}")
                    rc, s = run(a.fjr, scen, out, extra, timeout=a.T * 3 + 60)
                    t = (s or {}).get("timing")
                    if not t:
                        print(f"{label:<20} {mode:<12} failed (exit {rc})")
                        continue
                    lat = t["latency_us"]
                    print(f"{label:<20} {mode:<12} {t['wall_s']:7.3f} {t['rtf_achieved']:7.4f} "
                          f"{lat['median']:8.1f} {lat['p99']:8.1f} {lat['p99.9']:9.1f} "
                          f"{lat['max']:9.1f} {t['misses']:7d} {t['miss_rate']:8.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
