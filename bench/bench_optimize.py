#!/usr/bin/env python3
"""Wall time and episode count of the R = 10 optimisation, in-process and over DDS.

Runs `fjr optimize scenarios/paper_r10.yaml` (LD_LBFGS, central finite differences, affine hold
at h = 10 ms) in these configurations and prints a table:

  in-process, ensemble gradients    one episode of 9 members per gradient (the default)
  DDS 1 lane, ensemble gradients
  DDS 2 lanes, ensemble gradients   whole episodes, round robin over the lanes (the default;
                                    the optimiser asks for one episode at a time, so one idles)
  DDS 2 lanes, split                each 9-member episode spread over both lanes, 5 + 4
                                    (--split)
  DDS 1 / 2 lanes, B = 1            every member its own episode (--max-members 1): the same
                                    optimisation, nine times the episodes
  ... LN_NELDERMEAD                 a derivative-free search, B = 1 by nature

All DDS runs are loopback-only (the nodes' default participant), each on its own domain id
(--domain-base, default 200 + n). Usage:

  bench/bench_optimize.py [--fjr build/apps/fjr] [--quick] [--domain-base N] [--keep DIR]

--quick skips the B = 1 and Nelder-Mead rows (they take minutes).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
R10_OPTIMUM = 5.222066886061166


SCENARIO = "paper_r10.yaml"


def run(fjr, out, extra, env_extra, timeout):
    env = dict(os.environ)
    env.update(env_extra)
    cmd = [fjr, "optimize", os.path.join(ROOT, "scenarios", SCENARIO), "--no-plot",
           "--out", out] + extra
    t0 = time.monotonic()
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    wall = time.monotonic() - t0
    summary = {}
    try:
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    except OSError:
        pass
    runs = None
    m = re.search(r"fjr-optimizer: (\d+) episode run\(s\) on lanes", p.stderr)
    if m:
        runs = int(m.group(1))
    return p.returncode, wall, summary, runs, cmd, p.stderr


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fjr", default=None, help="the fjr binary (default: build-opt, build)")
    ap.add_argument("--quick", action="store_true", help="skip the B = 1 rows")
    ap.add_argument("--domain-base", type=int, default=200)
    ap.add_argument("--keep", default=None, help="keep the output directories here")
    ap.add_argument("--timeout", type=float, default=900.0, help="per run, seconds")
    ap.add_argument("--robust", action="store_true",
                    help="instead: the robust optimisation of scenarios/robust_r10.yaml (worst J "
                         "over 16 plants: 3 episodes per evaluation) in-process and over DDS, "
                         "1 and 2 lanes")
    ap.add_argument("--no-scipy", action="store_true",
                    help="skip the SciPy baseline (bench/scipy_baseline.py, about 2-3 minutes)")
    a = ap.parse_args()
    fjr = a.fjr
    if fjr is None:
        for b in ("build-opt", "build"):
            c = os.path.join(ROOT, b, "apps", "fjr")
            if os.access(c, os.X_OK):
                fjr = c
                break
    if not fjr or not os.access(fjr, os.X_OK):
        sys.exit("bench_optimize: no fjr binary (pass --fjr)")

    rows = [
        ("in-process", "ensemble (B=9)", ["--in-process"], {}),
        ("in-process", "2 lanes (threads)", ["--in-process", "--lanes", "2"], {}),
        ("DDS 1 lane", "ensemble (B=9)", ["--lanes", "1"], {}),
        ("DDS 2 lanes", "ensemble (B=9)", ["--lanes", "2"], {}),
        ("DDS 2 lanes", "ensemble, split 5+4", ["--lanes", "2", "--split"], {}),
    ]
    if a.robust:
        rows = [
            ("in-process", "robust, 1 lane", ["--in-process"], {}),
            ("in-process", "robust, 2 lanes (threads)", ["--in-process", "--lanes", "2"], {}),
            ("DDS 1 lane", "robust", ["--lanes", "1"], {}),
            ("DDS 2 lanes", "robust", ["--lanes", "2"], {}),
        ]
        a.quick = True
        a.no_scipy = True
    if not a.quick:
        rows += [
            ("in-process", "LN_NELDERMEAD (B=1)", ["--in-process", "--algorithm", "LN_NELDERMEAD"], {}),
            ("DDS 1 lane", "B=1 (FD members 1/episode)", ["--lanes", "1", "--max-members", "1"], {}),
            ("DDS 2 lanes", "B=1 (FD members 1/episode)", ["--lanes", "2", "--max-members", "1"], {}),
            ("DDS 1 lane", "LN_NELDERMEAD (B=1)", ["--lanes", "1", "--algorithm", "LN_NELDERMEAD"], {}),
        ]
    global SCENARIO
    if a.robust:
        SCENARIO = "robust_r10.yaml"
    base = a.keep or tempfile.mkdtemp(prefix="fjr-bench-optimize-")
    os.makedirs(base, exist_ok=True)
    print(f"fjr: {fjr}\nscenario: scenarios/{SCENARIO} (LD_LBFGS unless named; affine hold, h = 10 ms)")
    hdr = f"{'mode':<12} {'gradients':<28} {'wall [s]':>9} {'optimiser':>9} {'episodes':>9} {'lane runs':>9} {'evals':>6} {'best J (continuous)':>20} {'rel. err':>9} {'status':>8}"
    print(hdr)
    print("-" * len(hdr))
    walls = {}
    for i, (mode, grad, extra, env) in enumerate(rows):
        out = os.path.join(base, f"run{i}")
        shutil.rmtree(out, ignore_errors=True)
        if not extra or extra[0] != "--in-process":
            extra = extra + ["--domain", str(a.domain_base + i)]
        try:
            rc, wall, s, runs, cmd, err = run(fjr, out, extra, env, a.timeout)
        except subprocess.TimeoutExpired:
            print(f"{mode:<12} {grad:<28} timed out after {a.timeout} s")
            continue
        o = s.get("optimizer", {})
        Jc = o.get("best_J_continuous")
        rel = (abs(Jc - R10_OPTIMUM) / R10_OPTIMUM if isinstance(Jc, (int, float)) and not a.robust
               else float("nan"))
        runs_s = str(runs) if runs is not None else str(o.get("episodes", "-"))
        if rc == 0:
            walls[(mode, grad)] = wall
        print(f"{mode:<12} {grad:<28} {wall:9.1f} {o.get('wall_s', float('nan')):9.1f} {o.get('episodes', '-'):>9} "
              f"{runs_s:>9} {o.get('evaluations', '-'):>6} {Jc if Jc is not None else float('nan'):20.10f} "
              f"{rel:9.1e} {s.get('status', 'rc=' + str(rc)):>8}", flush=True)
        if rc != 0:
            print("   " + " ".join(cmd) + "\n   " + "\n   ".join(err.replace("\r", "\n").splitlines()[-5:]))
    print("wall: the whole command (lanes and optimiser start-up included); optimiser: GainOptimizer's own time;")
    print("episodes: the optimiser's ensemble episodes; lane runs: episodes the lanes ran (split parts, B = 1 members).")
    ip = walls.get(("in-process", "ensemble (B=9)"))
    d1 = walls.get(("DDS 1 lane", "ensemble (B=9)"))
    if ip and d1:
        print(f"ratio DDS 1 lane / in-process: {d1 / ip:.2f}")
    ip2 = walls.get(("in-process", "2 lanes (threads)"))
    if ip and ip2:
        print(f"speed-up of 2 in-process lanes (threads) over 1: {ip / ip2:.2f}")
    d2 = walls.get(("DDS 2 lanes", "ensemble (B=9)"))
    if d1 and d2:
        print(f"speed-up of 2 DDS lanes over 1: {d1 / d2:.2f}")
    if not a.no_scipy:
        # The peer, in the same invocation: SciPy's BFGS over solve_ivp (LSODA, rtol 1e-10).
        t0 = time.monotonic()
        # Debian's python3 (python3-scipy), whatever interpreter runs this script.
        py = "/usr/bin/python3" if os.access("/usr/bin/python3", os.X_OK) else sys.executable
        p = subprocess.run([py, os.path.join(HERE, "scipy_baseline.py"), "--json"],
                           capture_output=True, text=True, timeout=a.timeout)
        sw = time.monotonic() - t0
        try:
            sj = json.loads(p.stdout.strip().splitlines()[-1])
        except (ValueError, IndexError):
            sj = {}
        if p.returncode != 0:
            print("   " + "\n   ".join(p.stderr.splitlines()[-3:]))
        print(f"SciPy baseline: {sw:.1f} s wall, J {sj.get('best_J', float('nan')):.10f}, "
              f"{sj.get('J_evaluations', '-')} J evaluations (rc {p.returncode})")
        if ip:
            print(f"ratio in-process / SciPy: {ip / sw:.4f} (fjr {sw / ip:.0f}x faster)")
        if d1:
            print(f"ratio DDS 1 lane / SciPy: {d1 / sw:.4f} (fjr {sw / d1:.0f}x faster)")
    if not a.keep:
        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
