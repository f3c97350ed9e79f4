#!/usr/bin/env python3
"""The 1 kHz real-time loop idle and under load, with and without real-time scheduling
(issue 24), and the latency / miss rate of the paced loop (docs/realtime.md).

Each row is `fjr run scenarios/paper_r10.yaml --realtime` over DDS on loopback (h = 1 ms,
zero-order hold, deadline 500 us, watchdog 10 ms, on_miss hold) with T seconds, run --runs
times, for every combination of

  load        idle: nothing started here (the machine's other work still runs: see the load
              average printed per row);
              load: two busy processes (`while True: pass` in Python, unpinned) and a DDS
              flood on another domain (lock-step `fjr run` episodes of the same scenario back
              to back on --flood-domain, loopback only, as fast as their round trips go);
  scheduling  none:  the default (SCHED_OTHER, no affinity, no memory lock);
              fifo:  pacing.scheduling {policy: fifo, priority: --priority, cpu: [--cpu],
                     lock_memory: true} (the plant's paced thread and the receive threads of
                     the plant and the controller; docs/realtime.md);
              fifo-paced: fifo on the plant's paced thread only, the receive threads left
                     alone (FJR_SCHED_PACED_ONLY=1; only with --paced-only): is the receive
                     path the bottleneck?
              fifo+spin: the same with pacing.spin_us = --spin-us (only when --spin-us > 0).

It prints, per row: runs, steps, misses and the miss rate over all runs, watchdog firings, the
latency median (median over runs) and p99 / p99.9 / max (worst run), the wake-up lateness p99
of the paced thread (worst run) and the scheduling in force (or the warning); then the ratios
none / fifo side by side. Bounded: every run has a timeout of 3 T + 60 s, the load stops with
the bench. Defaults (--runs 3 --T 5) take about 2 minutes; the issue's targets are stated for
--runs 10 --T 10 (about 8 minutes). Usage:

  bench/bench_realtime.py [--fjr build/apps/fjr] [--runs 3] [--T 5] [--cpu N] [--priority 80]
                          [--spin-us 0] [--paced-only] [--domain-base 230] [--flood-domain 229]
                          [--no-load] [--no-idle]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def scenario_with(T, tmp, name, sched=None, spin_us=0, realtime=True):
    text = open(os.path.join(ROOT, "scenarios", "paper_r10.yaml")).read()
    text = re.sub(r"(?m)^T:.*$", f"T: {T}", text)
    if realtime:
        p = "mode: realtime, rtf: 1.0, deadline: 0.0005, watchdog: 0.01, on_miss: hold"
        if spin_us:
            p += f", spin_us: {spin_us}"
        if sched:
            p += ", scheduling: {" + sched + "}"
        text += "\npacing: {" + p + "}\n"
    path = os.path.join(tmp, name + ".yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def run(fjr, scen, out, domain, timeout, env=None):
    cmd = [fjr, "run", scen, "--out", out, "--no-plot", "--domain", str(domain)]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                           env=dict(os.environ, **(env or {})))
    except subprocess.TimeoutExpired:
        return None, None, "timeout"
    try:
        with open(os.path.join(out, "summary.json")) as f:
            return p.returncode, json.load(f), p.stderr
    except OSError:
        return p.returncode, None, p.stderr


class Load:
    """Two busy processes and a lock-step DDS flood on another domain; stop() ends them."""

    def __init__(self, fjr, tmp, flood_domain):
        self.procs = []
        busy = "while True:\n    pass\n"
        for _ in range(2):
            self.procs.append(subprocess.Popen([sys.executable, "-c", busy]))
        scen = scenario_with(7, tmp, "flood", realtime=False)
        out = os.path.join(tmp, "flood_out")
        # A shell loop of lock-step episodes: each one is bounded; the loop ends with stop().
        loop = (f'while :; do "{fjr}" run "{scen}" --out "{out}" --no-plot '
                f'--domain {flood_domain} >/dev/null 2>&1; done')
        self.procs.append(subprocess.Popen(["sh", "-c", loop], start_new_session=True))
        time.sleep(2.0)  # let the flood discover and start

    def stop(self):
        for p in self.procs[:2]:
            p.kill()
        flood = self.procs[2]
        try:
            os.killpg(flood.pid, 15)  # its own session: the loop and its fjr run (by pgid)
        except ProcessLookupError:
            pass
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def row(label, results):
    ok = [t for t in results if t]
    steps = sum(t["steps"] for t in ok)
    misses = sum(t["misses"] for t in ok)
    wd = sum(1 for t in ok if t["watchdog"]["fired"])
    failed = len(results) - len(ok)
    lat = [t["latency_us"] for t in ok]
    r = {
        "label": label, "runs": len(results), "failed": failed, "steps": steps, "misses": misses,
        "rate": misses / steps if steps else float("nan"), "watchdog": wd,
        "median": statistics.median(l["median"] for l in lat) if lat else float("nan"),
        "p99": max((l["p99"] for l in lat), default=float("nan")),
        "p999": max((l["p99.9"] for l in lat), default=float("nan")),
        "max": max((l["max"] for l in lat), default=float("nan")),
        "wake99": max((t.get("wake_late_us", {}).get("p99", float("nan")) for t in ok),
                      default=float("nan")),
    }
    sc = [t.get("scheduling", {}) for t in ok]
    if sc:
        s = sc[-1]
        if s.get("requested"):
            r["sched"] = (f"{s['policy']} {s['priority']} cpu {s['cpus']} "
                          f"lock {'yes' if s['memory_locked'] else 'no'}")
            warn = [x.get("warning") for x in sc if x.get("warning")]
            cw = [t.get("controller_scheduling", {}).get("warning") for t in ok]
            warn += [w for w in cw if w]
            if warn:
                r["sched"] += " WARNING: " + warn[0]
        else:
            r["sched"] = "default"
    else:
        r["sched"] = "-"
    return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fjr", default=os.path.join(ROOT, "build", "apps", "fjr"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--T", type=float, default=5.0)
    ap.add_argument("--cpu", type=int, default=(os.cpu_count() or 1) - 1)
    ap.add_argument("--priority", type=int, default=80)
    ap.add_argument("--spin-us", type=int, default=0)
    ap.add_argument("--domain-base", type=int, default=230)
    ap.add_argument("--flood-domain", type=int, default=229)
    ap.add_argument("--paced-only", action="store_true",
                    help="also fifo on the plant's paced thread only (FJR_SCHED_PACED_ONLY=1: "
                         "the receive threads keep SCHED_OTHER)")
    ap.add_argument("--no-load", action="store_true", help="only the idle rows")
    ap.add_argument("--no-idle", action="store_true", help="only the loaded rows")
    a = ap.parse_args()
    load = os.getloadavg()
    print(f"load average at start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          f"({os.cpu_count()} CPUs; other work shares this machine); euid {os.geteuid()}")
    print(f"h = 1 ms, deadline 500 us, watchdog 10 ms; {a.runs} runs of T = {a.T} s per row")
    fifo = f"policy: fifo, priority: {a.priority}, cpu: [{a.cpu}], lock_memory: true"
    configs = [("none", None, 0, None), ("fifo", fifo, 0, None)]
    if a.paced_only:
        configs.append(("fifo-paced", fifo, 0, {"FJR_SCHED_PACED_ONLY": "1"}))
    if a.spin_us > 0:
        configs.append((f"fifo+spin{a.spin_us}", fifo, a.spin_us, None))
    loads = ([] if a.no_idle else ["idle"]) + ([] if a.no_load else ["load"])
    rows = {}
    n = 0
    hdr = (f"{'load':<5} {'scheduling':<14} {'runs':>4} {'steps':>7} {'misses':>6} {'rate %':>7} "
           f"{'wdog':>4} {'med us':>7} {'p99 us':>8} {'p99.9':>8} {'max us':>8} {'wake99':>7} "
           f"{'loadavg':>7}  in force")
    with tempfile.TemporaryDirectory() as tmp:
        print(hdr)
        for ld in loads:
            bg = Load(a.fjr, tmp, a.flood_domain) if ld == "load" else None
            try:
                for name, sched, spin, env in configs:
                    scen = scenario_with(a.T, tmp, f"rt_{name}", sched, spin)
                    res = []
                    for _ in range(a.runs):
                        n += 1
                        out = os.path.join(tmp, f"out_{n}")
                        rc, s, err = run(a.fjr, scen, out, a.domain_base + n % 2, a.T * 3 + 60,
                                         env)
                        t = (s or {}).get("timing")
                        if not t:
                            sys.stderr.write(f"run {n} failed (exit {rc}): {err[-400:]}\n")
                        res.append(t)
                    r = row(name, res)
                    rows[(ld, name)] = r
                    print(f"{ld:<5} {name:<14} {r['runs']:>4} {r['steps']:>7} {r['misses']:>6} "
                          f"{100 * r['rate']:>7.3f} {r['watchdog']:>4} {r['median']:>7.1f} "
                          f"{r['p99']:>8.1f} {r['p999']:>8.1f} {r['max']:>8.1f} "
                          f"{r['wake99']:>7.1f} {os.getloadavg()[0]:>7.2f}  {r['sched']}"
                          + (f" ({r['failed']} runs failed)" if r["failed"] else ""), flush=True)
            finally:
                if bg:
                    bg.stop()
    print("\nratios none / fifo (same invocation; > 1: fifo better)")
    print(f"{'load':<5} {'miss rate':>10} {'p99':>8} {'p99.9':>8} {'max':>8}  watchdog none/fifo")
    for ld in loads:
        x, y = rows.get((ld, "none")), rows.get((ld, "fifo"))
        if not x or not y:
            continue

        def ratio(k):
            return f"{x[k] / y[k]:.2f}" if y[k] else ("inf" if x[k] else "1 (0/0)")

        print(f"{ld:<5} {ratio('rate'):>10} {ratio('p99'):>8} {ratio('p999'):>8} "
              f"{ratio('max'):>8}  {x['watchdog']}/{y['watchdog']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
