#!/usr/bin/env python3
"""A Cyclone DDS observer (another vendor) records a whole distributed episode bit for bit.

Runs `fjr run` of the paper scenario with `dds.observers: 1` over DDS (loopback) and the
observer tests/interop/cyclone_observer.c beside it; the lane waits for the observer's
Ack(ready), so the observer must get every step from 0: each PlantState(k) of member 0 equals
row k of trace.csv (x1..x4), each ControlCommand(k) equals its u, and the trace rows that
crossed the trace topic equal trace.csv, all compared as 17-digit text. The per-step topics
are best effort, so a sample the observer itself dropped is not re-sent: up to 2 % of them may
be missing (the counts are printed); the reliable trace must be complete.

usage: test_cyclone_observer.py FJR OBSERVER SOURCE_ROOT DOMAIN
(OBSERVER empty: Cyclone DDS is not installed; the test prints why and is skipped.)
"""
import csv
import os
import subprocess
import sys
import tempfile
import time

SKIP = 77  # ctest SKIP_RETURN_CODE


def main():
    fjr, observer, src, domain = sys.argv[1:5]
    if not observer or not os.path.exists(observer):
        print("SKIPPED: Cyclone DDS (cyclonedds-dev) is not installed; scripts/setup installs it")
        return SKIP
    fails = []
    with tempfile.TemporaryDirectory(prefix="fjr_interop.") as tmp:
        scn = os.path.join(tmp, "observed.yaml")
        with open(os.path.join(src, "scenarios", "paper_r10.yaml")) as f:
            text = f.read()
        with open(scn, "w") as f:
            f.write(text.rstrip() + "\n" + f"dds: {{domain: {domain}, observers: 1}}\n")
        out, rec = os.path.join(tmp, "run"), os.path.join(tmp, "observed")
        os.makedirs(rec)
        run = subprocess.Popen([fjr, "run", scn, "--no-plot", "--out", out],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        obs = subprocess.Popen([observer, "--domain", domain, "--lane", "0", "--partition",
                                "fjr.lane.0*", "--out", rec, "--timeout", "60"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            rso, rse = run.communicate(timeout=120)
            oso, ose = obs.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            for p in (run, obs):
                p.kill()
            print("FAIL: timeout")
            return 1
        print(oso.strip())
        if run.returncode != 0:
            fails.append(f"fjr run exited {run.returncode}: {rse[-500:]}")
        if obs.returncode != 0:
            fails.append(f"observer exited {obs.returncode}: {oso} {ose[-300:]}")
        if not fails:
            with open(os.path.join(out, "trace.csv")) as f:
                trace = list(csv.reader(f))[1:]
            with open(os.path.join(rec, "observed_states.csv")) as f:
                states = list(csv.reader(f))[1:]
            with open(os.path.join(rec, "observed_commands.csv")) as f:
                cmds = list(csv.reader(f))[1:]
            with open(os.path.join(rec, "observed_trace.csv")) as f:
                otrace = list(csv.reader(f))[1:]
            # The per-step topics are best effort: a sample the observer's socket dropped is
            # not sent again when the loop's own peer got it. So: every sample that arrived
            # equals trace.csv, step 0 is there (the ready barrier waited for the observer),
            # and at most MAX_LOSS of either stream is missing; the reliable trace is complete.
            MAX_LOSS = 0.02
            if not states or states[0][0] != "0" or not cmds or cmds[0][0] != "0":
                fails.append("step 0 was not recorded: the lane did not wait for the observer")
            for name, got, want in (("states", len(states), len(trace)),
                                    ("commands", len(cmds), len(trace) - 1)):
                print(f"{name}: {got} of {want} recorded")
                if got < (1 - MAX_LOSS) * want:
                    fails.append(f"only {got} of {want} {name} recorded")
            bad = [s[0] for s in states if s[1:5] != trace[int(s[0])][1:5]]
            if bad:
                fails.append(f"{len(bad)} states differ from trace.csv, first at step {bad[0]}")
            bad = [c[0] for c in cmds if c[1] != trace[int(c[0])][10]]
            if bad:
                fails.append(f"{len(bad)} commands differ from trace.csv, first at step {bad[0]}")
            if otrace != trace:
                fails.append(f"observed trace ({len(otrace)} rows) differs from trace.csv "
                             f"({len(trace)} rows)")
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
